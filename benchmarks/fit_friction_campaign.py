"""A whole campaign fit with stage 0 (friction) on a synthetic truth with friction (issue 11).

Truth: tfx-baseline with the estimation tests' known truth (C1 x 1.3, k x 0.7) plus seal friction
F_f = 60 N, F_s = 100 N, v_s = 10 mm/s, c_f = 300 N*s/m. Campaign: the quick standard design with the
six friction runs, and held-out sines down to 0.1 Hz. Prints the fitted friction against the truth and
E_NRMS (5.7) of every validation run. Run: python benchmarks/fit_friction_campaign.py (a few minutes).
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from _fit_truth import truth_damper  # noqa: E402

from damperlab.fit.campaign import load_campaign  # noqa: E402
from damperlab.fit.pipeline import fit_campaign  # noqa: E402
from damperlab.fit.synth import RunSpec, sine_amplitude, standard_design, write_campaign  # noqa: E402
from damperlab.params import load_damper  # noqa: E402

TRUTH_FRICTION = {"F_f": 60.0, "F_s": 100.0, "v_s": 0.01, "c_f": 300.0}


def main() -> None:
    base = load_damper("tfx-baseline")
    truth = truth_damper(base).replace(**TRUTH_FRICTION)
    design = standard_design(quick=True, friction=True)
    design += [RunSpec("validation", n, "sine", 0.1, sine_amplitude(0.1, n), 1.0) for n in (0, 15, 35)]
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        manifest = write_campaign(truth, tmp, design, seed=3)
        fit = fit_campaign(load_campaign(manifest), base)
        print(f"campaign of {len(design)} runs fitted in {time.perf_counter() - t0:.0f} s")
    for k, want in TRUTH_FRICTION.items():
        got = float(getattr(fit.fitted, k))
        print(f"{k}: fitted {got:.4g}, truth {want:.4g} ({100 * (got / want - 1):+.1f} %)")
    for v in fit.validation:
        print(f"validation {v.run}: E_NRMS {100 * v.e_nrms:.2f} %")


if __name__ == "__main__":
    main()
