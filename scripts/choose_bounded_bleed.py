"""Choose the bleed of tfx-baseline (the bounded representative damper) so that it acts over its whole range and the ride keeps 4.34 kN*s/m.

The thesis' bleed constants (5.5)-(5.6) with a needle that reaches the bore area at 43 clicks put 80 % of
the adjustment into the first 10 clicks: the fixed bore loss C1 dominates once the needle area nears the
bore's, and the fitted C2 gives an effective discharge coefficient up to 1/sqrt(C2) = 1.5 at small openings.
The bounded set uses, for both directions:

- C2 = 1/Cd^2 with Cd = 0.61 (Merritt's sharp-edged orifice) for the needle's annular throttle, so that
  sum K = C1 + (a_b / (Cd a_t,b))^2 (4.36) keeps the effective discharge coefficient below 0.61;
- C1 = 1.5: the bore's entrance (0.5) and exit (1.0) losses (Idelchik, Handbook of Hydraulic Resistance,
  sudden contraction / expansion), k = 1 (Hagen-Poiseuille along the bore);
- a needle cone that opens to half the bore area at 43 clicks, a_t,b(43) = a_b / 2, so that the needle,
  not the bore, throttles over the whole range;

and solves the bore D_b for the thesis' ride: equivalent damping (6.21) of 4.34 kN*s/m on a B road at
50 km/h with n_c = 20 (seeds 1-3, 1 km). Run: python scripts/choose_bounded_bleed.py (about a minute).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from damperlab.params import load_damper
from damperlab.vehicle.dampers import PhysicalDamper
from damperlab.vehicle.halfbike import HalfBike
from damperlab.params.vehicle import load_vehicle
from damperlab.vehicle.ride import ride
from damperlab.vehicle.roads import IsoRoad

TARGET_D_S = 4340.0
CD_NEEDLE = 0.61
C1_BORE = 1.5
OPEN_SHARE = 0.5          # a_t,b(43) / a_b


def needle_theta(D_b: float, pitch: float) -> float:
    """Cone angle with a_t,b(43 clicks) = OPEN_SHARE * a_b: pi (D_b s - s^2) = OPEN_SHARE pi D_b^2 / 4."""
    s = D_b * (1 - math.sqrt(1 - OPEN_SHARE)) / 2
    z = 43 / 12 * pitch
    return 2 * math.atan(s / z)


def bleed_set(base, D_b: float, n_c: float = 20.0):
    c2 = 1 / CD_NEEDLE ** 2
    return base.replace(D_b=D_b, theta=needle_theta(D_b, base.P), n_c=n_c, C1_b_c=C1_BORE, C1_b_r=C1_BORE,
                        C2_b_c=c2, C2_b_r=c2, k_b_c=1.0, k_b_r=1.0)


def d_eq(p) -> float:
    bike = HalfBike(load_vehicle("bmw-r1200gs-adventure"))
    return float(np.mean([ride(bike, IsoRoad("B", 1000.0, s), 50 / 3.6, PhysicalDamper(p), progress=False)
                          .metrics["equivalent_damping_nspm"] for s in (1, 2, 3)]))


def main() -> None:
    base = load_damper("tfx-baseline")
    D_b = brentq(lambda d: math.log(d_eq(bleed_set(base, d)) / TARGET_D_S), 3.0e-3, 9.0e-3, xtol=1e-6)
    p = bleed_set(base, D_b)
    print(f"D_b = {D_b * 1e3:.3f} mm, theta = {math.degrees(p.theta):.2f} deg, C1_b = {C1_BORE}, "
          f"C2_b = {1 / CD_NEEDLE ** 2:.4f}, k_b = 1: ride d_eq = {d_eq(p):.0f} N*s/m")


if __name__ == "__main__":
    main()
