"""The adaptive solver against RK4 at h = 1e-5 s on every bundled set at both ends of every adjuster (issue 23, 9).

Run by hand: python benchmarks/check_rosenbrock.py [--rtol 1e-3] [--cycles 2]

Each run: a 1 Hz full-stroke sine and a 1 m/s sine (4.08 Hz, 39 mm), from rest, recorded every 1e-4 s. Prints one
row per set x setting x excitation: NRMS of the force, (rosenbrock - RK4 at h = 1e-5 s) / the RK4 force range, the
largest force difference [N], and the adaptive solver's accepted / rejected steps. The target is NRMS < 1 %.
"""
from __future__ import annotations

import argparse
import warnings

import numpy as np

from damperlab.errors import DamperlabWarning
from damperlab.excitation import Sine
from damperlab.models import model_of
from damperlab.params import load_damper
from damperlab.params.loader import list_dampers
from damperlab.params.schemas import schema_for
from damperlab.solve import DEFAULT_RTOL, simulate


def adjuster_ends(p):
    """(label, overrides) for both ends of every adjuster of *p* (the others at the set's own settings)."""
    schema_keys = schema_for(p.type).by_name
    out = [("default", {})]
    for k in model_of(p).settings:
        key = schema_keys.get(k)
        lo = 0 if key is None or key.lo is None else int(key.lo)
        hi = 43 if key is None or key.hi is None else int(key.hi)
        out += [(f"{k}={lo}", {k: lo}), (f"{k}={hi}", {k: hi})]
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rtol", type=float, default=DEFAULT_RTOL)
    ap.add_argument("--cycles", type=float, default=2.0)
    ap.add_argument("--sets", default="")
    args = ap.parse_args()
    warnings.simplefilter("ignore", DamperlabWarning)
    names = args.sets.split(",") if args.sets else list_dampers()
    worst = 0.0
    print(f"rtol = {args.rtol:g}; NRMS of F against RK4 at h = 1e-5 s (target < 1e-2)")
    print(f"{'set':34s} {'setting':10s} {'excitation':14s} {'NRMS':>9s} {'max |dF| N':>10s} {'steps':>12s}")
    for name in names:
        base = load_damper(name)
        for label, over in adjuster_ends(base):
            p = load_damper(name, over) if over else base
            for ex_label, exc in (("1 Hz full", Sine(1.0, p.x_max / 2, cycles=args.cycles)),
                                  ("1 m/s 4.08 Hz", Sine(4.08, 0.039, cycles=args.cycles * 2))):
                if 2 * exc.amplitude > p.x_max:
                    continue
                ref = simulate(p, exc, dt=1e-5, out_dt=1e-4)
                ada = simulate(p, exc, solver="rosenbrock", out_dt=1e-4, rtol=args.rtol)
                span = float(ref.F.max() - ref.F.min())
                d = np.interp(ref.t, ada.t, ada.F) - ref.F    # the grids may differ by their last row
                nrms = float(np.sqrt(np.mean(d ** 2)) / span)
                worst = max(worst, nrms)
                print(f"{name:34s} {label:10s} {ex_label:14s} {nrms:9.2e} {np.max(np.abs(d)):10.1f} "
                      f"{ada.steps:>12}", flush=True)
    print(f"worst NRMS {worst:.2e} ({'within' if worst < 1e-2 else 'BEYOND'} 1 %)")


if __name__ == "__main__":
    main()
