"""Calibrate the representative orifice diameters of tfx-baseline-thesis to Section 5.4.

Section 5.4 of the thesis: a 1 Hz sine over the full stroke with the bleed
closed (n_c = 0) makes the rebound-chamber pressure swing from about 4.8 MPa
down to about 0.4 MPa, while the compression-chamber pressure stays almost
constant. The confidential geometry (Table E.3) is blank, so damperlab fits
the two orifice diameters D_wp (compression) and D_wp_r (rebound) to those two
numbers, with the shim diameters D_v_c and D_v_r fixed at plausible values, with every other value fixed at its representative
value. Run: python scripts/calibrate_baseline.py [--damper NAME]
"""
from __future__ import annotations

import argparse

import numpy as np
from scipy.optimize import least_squares

from damperlab.excitation import Sine
from damperlab.params import load_damper
from damperlab.solve import simulate

TARGET_P_R_MAX = 4.8e6   # Pa, Section 5.4
TARGET_P_R_MIN = 0.4e6   # Pa, Section 5.4


def pressures(params):
    res = simulate(params.replace(n_c=0.0), Sine(1.0, params.x_max / 2, cycles=2)).last_cycle()
    return res.p_r.max(), res.p_r.min(), res.p_c.min(), res.p_c.max()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--damper", default="tfx-baseline-thesis")
    args = ap.parse_args()
    base = load_damper(args.damper)

    def resid(logd):
        d_c, d_r = np.exp(logd)
        pmax, pmin, *_ = pressures(base.replace(D_wp=d_c, D_wp_r=d_r))
        return [np.log(pmax / TARGET_P_R_MAX), np.log(pmin / TARGET_P_R_MIN)]

    sol = least_squares(resid, np.log([base.D_wp, base.D_wp_r]), diff_step=1e-3, xtol=1e-6)
    d_c, d_r = np.exp(sol.x)
    pmax, pmin, pcmin, pcmax = pressures(base.replace(D_wp=d_c, D_wp_r=d_r))
    print(f"D_wp = {d_c * 1e3:.3f} mm, D_wp_r = {d_r * 1e3:.3f} mm")
    print(f"p_r: {pmax / 1e6:.3f} MPa max, {pmin / 1e6:.3f} MPa min (targets 4.8 / 0.4)")
    print(f"p_c: {pcmin / 1e6:.3f} .. {pcmax / 1e6:.3f} MPa")


if __name__ == "__main__":
    main()
