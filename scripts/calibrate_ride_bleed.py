"""Calibrate the representative bleed bore of tfx-baseline-thesis to the thesis' ride (Section 6.2.2).

The thesis' physical damper dissipates, on a B-class road at 50 km/h, as much
energy as a linear damper of d_s = 4.34 kN*s/m ((6.20)-(6.21)). The bundled
representative set, calibrated to Section 5.4 with the bleed closed, gives
about 15.7 kN*s/m there at its default n_c = 0, and still 7.0 kN*s/m with the
bleed fully open (n_c = 43): the B road's damper velocities (RMS about
0.03-0.05 m/s) sit where the fitted valve law (5.3)/(5.4) behaves like a
preload (the area ratio term C2 (a_v/a_t,v)^2 ~ 1/dp^2 makes Q ~ dp^1.5, so the
force rises like v^(2/3) from zero), so below ~0.1 m/s only the bleed can make
the damper soft, and the first representative 2.5 mm bore (needle cone 70 deg)
was too small for 4.34.

The bleed bore D_b (and the needle cone theta, tied to it so that n_c = 43
still opens the needle to the full bore area as Section 4.5 states) is free
of the Section 5.4 calibration, which runs with the bleed closed (n_c = 0:
no bleed flow, so p_r, p_c there do not depend on D_b; checked below). This
script fits D_b so that the ride at n_c = RIDE_N_C clicks (the thesis does not
state its ride setting; 20 clicks is the middle of the settings 10-40 of its
stage-2 estimation, Section 5.2) gives 4.34 kN*s/m averaged over seeds 1-3 of
1 km roads, and prints the Section 5.4 check before and after. Its result,
D_b = 3.35 mm and theta = 86.14 deg, is stored in tfx-baseline-thesis.toml and
tfx-modified-thesis.toml (same damper body); ride them with `--set n_c=20` for that
ride (the sets' own [settings] keep the bleed closed, issue 27).

Run: python scripts/calibrate_ride_bleed.py [--damper NAME] [--n-c 20] [--seeds 3]
"""
from __future__ import annotations

import argparse
import math

import numpy as np
from scipy.optimize import brentq

from damperlab.params import load_damper
from damperlab.vehicle.dampers import PhysicalDamper
from damperlab.vehicle.halfbike import HalfBike
from damperlab.params.vehicle import load_vehicle
from damperlab.vehicle.ride import ride
from damperlab.vehicle.roads import IsoRoad

TARGET_D_S = 4340.0          # N*s/m, Section 6.2.2
RIDE_N_C = 20.0
FULL_OPEN_CLICKS = 43.0      # Section 4.5: n_c = 43 is fully open


def tied_theta(D_b: float, pitch: float) -> float:
    """Needle cone angle whose throttle area reaches the bore area a_b at n_c = 43 (Table 4.1 / (4.36))."""
    z = FULL_OPEN_CLICKS / 12.0 * pitch
    return 2.0 * math.atan(D_b / (2.0 * z))


def section_54(params) -> tuple[float, float, float, float]:
    """p_r max, p_r min, p_c min, p_c max of the 1 Hz full-stroke sine with the bleed closed (Section 5.4)."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from calibrate_baseline import pressures
    return pressures(params)


def d_eq(params, bike: HalfBike, seeds, length: float) -> float:
    dmp = PhysicalDamper(params)
    return float(np.mean([ride(bike, IsoRoad("B", length, s), 50 / 3.6, dmp, progress=False)
                          .metrics["equivalent_damping_nspm"] for s in seeds]))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--damper", default="tfx-baseline-thesis")
    ap.add_argument("--n-c", type=float, default=RIDE_N_C)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--length", type=float, default=1000.0)
    args = ap.parse_args()
    base = load_damper(args.damper)
    bike = HalfBike(load_vehicle("bmw-r1200gs-adventure"))
    seeds = range(1, args.seeds + 1)

    def setup(D_b: float):
        return base.replace(D_b=D_b, theta=tied_theta(D_b, base.P), n_c=args.n_c)

    print(f"{base.name}: D_b = {base.D_b * 1e3:.2f} mm, theta = {math.degrees(base.theta):.1f} deg")
    for nc in (0.0, args.n_c, FULL_OPEN_CLICKS):
        print(f"  B road 50 km/h, n_c = {nc:g}: d_eq = {d_eq(base.replace(n_c=nc), bike, seeds, args.length):.0f} N*s/m")
    D_b = brentq(lambda d: math.log(d_eq(setup(d), bike, seeds, args.length) / TARGET_D_S), 2.5e-3, 5.0e-3,
                 xtol=1e-6)
    new = setup(D_b)
    print(f"fit at n_c = {args.n_c:g}: D_b = {D_b * 1e3:.3f} mm, theta = {math.degrees(new.theta):.2f} deg "
          f"-> d_eq = {d_eq(new, bike, seeds, args.length):.0f} N*s/m (target {TARGET_D_S:.0f})")
    old54, new54 = section_54(base), section_54(new.replace(n_c=base.n_c))
    print("Section 5.4 check (1 Hz full stroke, n_c = 0): p_r max/min, p_c min/max [MPa]")
    print("  before: " + " / ".join(f"{p / 1e6:.4f}" for p in old54))
    print("  after:  " + " / ".join(f"{p / 1e6:.4f}" for p in new54))


if __name__ == "__main__":
    main()
