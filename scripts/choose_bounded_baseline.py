"""Choose the shim-stack stiffness and preload of a physically bounded baseline (issue 11).

The baseline's geometry is kept (bore, rod, gas, ports of 6 x D_wp compression / 3 x D_wp_r rebound, shim
diameters D_v_c, D_v_r); the piston valves run on ``loss_model = "orifice-gap"`` (Merritt's orifice + the
radial gap under the shim, Cd <= 0.61 by construction), and four values are solved for, four targets:

- Section 5.4: p_r from 4.8 MPa down to 0.4 MPa at 1 Hz over the full stroke, bleed closed;
- the full stroke at 4 Hz (0.98 m/s, Section 5.3) peaks at +9 kN in rebound and -5 kN in compression,
  inside the thesis' +-10 kN load cell (Table 3.1), with the compression softer than the rebound as on
  real rear dampers;

unknowns: the stacks' stiffness k_s_c, k_s_r (B.6) and preloads dp_pre_c, dp_pre_r (a dished seat: the
knee above which the curve is digressive); the four targets cannot all be met with a preload >= 0 (the
compression side then settles on a least-squares compromise, printed). The rebound ports are widened to D_WP_R and the
compression ports narrowed to D_WP so that the gap, not the ports, limits the flow up to 1 m/s (ports that
limit it make the curve progressive again).
Prints the values and the checks, then the bundled tfx-baseline beside them: it holds the result as shim-stack
files (stacks/tfx-baseline-*.toml) whose plate-theory stiffness and dished seat give these values within 0.3 %.
Run: python scripts/choose_bounded_baseline.py  (about 2 minutes on one core)
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from damperlab.excitation import Sine
from damperlab.params import load_damper
from damperlab.solve import simulate

TARGET_P_R_MAX, TARGET_P_R_MIN = 4.8e6, 0.4e6      # Pa, Section 5.4
TARGET_F4_MAX, TARGET_F4_MIN = 9.0e3, -4.0e3       # N at 4 Hz full stroke (inside the 10 kN load cell)
D_WP_R = 4.0e-3                                    # m, rebound ports: 3 x 4 mm
D_WP = 2.6e-3                                      # m, compression ports: 6 x 2.6 mm


def bounded(base, z):
    k_c, k_r, pre_c, pre_r = np.exp(z)
    return base.replace(loss_model="orifice-gap", D_wp=D_WP, D_wp_r=D_WP_R, k_s_c=k_c, k_s_r=k_r,
                        dp_pre_c=pre_c, dp_pre_r=pre_r, n_c=0.0)


def runs(p):
    r1 = simulate(p, Sine(1.0, p.x_max / 2, cycles=2)).last_cycle()
    r4 = simulate(p, Sine(4.0, p.x_max / 2, cycles=2)).last_cycle()
    return r1, r4


def main() -> None:
    base = load_damper("tfx-baseline-thesis")      # the thesis' geometry; valves, ports and stacks replaced

    def resid(z):
        r1, r4 = runs(bounded(base, z))
        out = [np.log(r1.p_r.max() / TARGET_P_R_MAX), np.log(r1.p_r.min() / TARGET_P_R_MIN),
               np.log(r4.F.max() / TARGET_F4_MAX), np.log(r4.F.min() / TARGET_F4_MIN)]
        print(" ".join(f"{v:.4g}" for v in np.exp(z)), " ".join(f"{v:+.4f}" for v in out), flush=True)
        return out

    z0 = np.log([1.2e5, 3.8e5, 0.3e6, 2.5e6])
    sol = least_squares(resid, z0, diff_step=1e-3, xtol=1e-6, ftol=1e-8, max_nfev=60)
    p = bounded(base, sol.x)
    r1, r4 = runs(p)
    print(f"k_s_c = {p.k_s_c:.4g} N/m, k_s_r = {p.k_s_r:.4g} N/m, dp_pre_c = {p.dp_pre_c:.4g} Pa, "
          f"dp_pre_r = {p.dp_pre_r:.4g} Pa; lifts at 4 Hz: y_c <= {r4.y_c.max() * 1e3:.3f} mm, "
          f"y_r <= {r4.y_r.max() * 1e3:.3f} mm")
    for n_c in (0, 10, 20, 30, 40):
        q = p.replace(n_c=float(n_c))
        lo = [simulate(q, Sine(0.05 / (2 * np.pi * q.x_max / 2), q.x_max / 2, cycles=1.25)).last_cycle()]
        print(f"n_c = {n_c}: 0.05 m/s F {lo[0].F.min():.0f} .. {lo[0].F.max():.0f} N")
    for v in (0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0):
        r = simulate(p, Sine(v / (2 * np.pi * p.x_max / 2), p.x_max / 2, cycles=2)).last_cycle()
        print(f"peak speed {v:.2f} m/s: F {r.F.min():.0f} .. {r.F.max():.0f} N")
    print(f"1 Hz: p_r {r1.p_r.max() / 1e6:.3f} .. {r1.p_r.min() / 1e6:.3f} MPa, p_c {r1.p_c.min() / 1e6:.3f} .. "
          f"{r1.p_c.max() / 1e6:.3f} MPa; 4 Hz: F {r4.F.min():.0f} .. {r4.F.max():.0f} N; "
          f"cd_max {max(r1.summary()['cd_max'], r4.summary()['cd_max']):.3f}")
    from damperlab.models.piston_core import piston_valves
    vc, vr = piston_valves(load_damper("tfx-baseline"))
    print(f"bundled tfx-baseline (its stack files): k_s_c = {vc.k_s:.4g} N/m ({100 * (vc.k_s / p.k_s_c - 1):+.2f} %), "
          f"k_s_r = {vr.k_s:.4g} N/m ({100 * (vr.k_s / p.k_s_r - 1):+.2f} %), dp_pre_c = {vc.dp_pre:.4g} Pa, "
          f"dp_pre_r = {vr.dp_pre:.4g} Pa ({100 * (vr.dp_pre / p.dp_pre_r - 1):+.2f} %)")


if __name__ == "__main__":
    main()
