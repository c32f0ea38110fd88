"""A whole campaign fit with stage 0 (friction) on a synthetic truth with friction (issue 11, part 5).

Truth: tfx-baseline-thesis (the thesis' correlations, which the estimation fits) with the estimation tests'
known truth (C1 x 1.3, k x 0.7) plus seal friction F_f = 60 N, F_s = 100 N, v_s = 10 mm/s, c_f = 300 N*s/m.
Campaign: the quick standard design, the six slow friction triangles (2 mm/s to 0.1 m/s, bleed open) and
held-out sines down to 0.1 Hz. Two designs of stage 0, each followed by the valve and bleed stages:

- ``force``: the friction runs' force only (fit.friction): the viscous c_f v trades against the laminar
  loss terms k of (4.38), which are fitted (bleed) or not identifiable (valves), so c_f is off;
- ``pressure``: the same runs with the chamber pressures p_r, p_c recorded (fit.friction_pressure): the load
  cell's force less (4.5) is the friction itself, free of every loss constant; stages 1-2 keep it fixed.

Prints the fitted friction against the truth and E_NRMS (5.7) of every validation run, per design.
Run: python benchmarks/fit_friction_campaign.py [--design force|pressure|both]  (a few minutes each)
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from _fit_truth import truth_damper  # noqa: E402

from damperlab.fit.campaign import load_campaign  # noqa: E402
from damperlab.fit.friction_pressure import friction_from_pressures, synthesize_pressure_run  # noqa: E402
from damperlab.fit.pipeline import fit_campaign  # noqa: E402
from damperlab.fit.synth import RunSpec, friction_design, sine_amplitude, standard_design, write_campaign  # noqa: E402
from damperlab.params import load_damper  # noqa: E402

TRUTH_FRICTION = {"F_f": 60.0, "F_s": 100.0, "v_s": 0.01, "c_f": 300.0}


def run(design_name: str, base, truth) -> None:
    validation = [RunSpec("validation", n, "sine", 0.1, sine_amplitude(0.1, n), 1.0) for n in (0, 15, 35)]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        if design_name == "force":
            design = standard_design(quick=True, friction=True) + validation
            fit = fit_campaign(load_campaign(write_campaign(truth, tmp, design, seed=3)), base)
        else:
            design = standard_design(quick=True) + validation
            runs = [synthesize_pressure_run(truth, spec, seed=100 + k) for k, spec in enumerate(friction_design())]
            friction = friction_from_pressures(base, runs)
            fit = fit_campaign(load_campaign(write_campaign(truth, tmp, design, seed=3)), base, friction=friction)
    extra = "6 of them friction runs" if design_name == "force" else "+ 6 friction runs with pressures"
    print(f"[{design_name}] campaign of {len(design)} runs ({extra}) fitted in {time.perf_counter() - t0:.0f} s")
    for k, want in TRUTH_FRICTION.items():
        got = float(getattr(fit.fitted, k))
        print(f"[{design_name}] {k}: fitted {got:.4g}, truth {want:.4g} ({100 * (got / want - 1):+.1f} %)")
    for v in fit.validation:
        print(f"[{design_name}] validation {v.run}: E_NRMS {100 * v.e_nrms:.2f} %")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--design", choices=("force", "pressure", "both"), default="both")
    a = ap.parse_args()
    base = load_damper("tfx-baseline-thesis")
    truth = truth_damper(base).replace(**TRUTH_FRICTION)
    for name in (("pressure", "force") if a.design == "both" else (a.design,)):
        run(name, base, truth)


if __name__ == "__main__":
    main()
