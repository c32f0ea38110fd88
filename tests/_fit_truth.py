"""Shared helpers of the estimation tests: the known-truth damper and per-run coefficients from its own flows.

The truth coefficient of a run is computed from the truth model's flows on its
constant-velocity plateau, zeta = Q / (a sqrt(2 dp / rho)) of (4.33), without
going through the correlation formula the estimation fits.
"""
from __future__ import annotations

import numpy as np

from damperlab.fit.perrun import plateau_masks
from damperlab.physics.fluid import density_and_modulus
from damperlab.models.monotube_emulsion import MODEL
from damperlab.solve import simulate

#: the campaign's known truth: C1 scaled by 1.3 and k by 0.7 in all four correlations (issue 6)
C1_SCALE, K_SCALE = 1.3, 0.7


def truth_damper(base):
    ch = {}
    for s in ("v_c", "v_r", "b_c", "b_r"):
        ch[f"C1_{s}"] = getattr(base, f"C1_{s}") * C1_SCALE
        ch[f"k_{s}"] = getattr(base, f"k_{s}") * K_SCALE
    return base.replace(**ch)


def truth_zetas(truth, spec) -> dict[str, float]:
    """Plateau medians of zeta_v_c, zeta_v_r (and zeta_b_c, zeta_b_r with the bleed open) of the noise-free truth."""
    p = truth.replace(n_c=spec.n_c)
    r = simulate(p, spec.excitation(), out_dt=5e-4)
    mc, mr, _, _ = plateau_masks(r.t, r.v)
    c = MODEL.derived(p, MODEL.constants(p))

    def rho(pr):
        return np.array([density_and_modulus(x, p.rho_l0, p.beta_l, p.rho_gas0, p.f_m, p.kappa, p.p_0)[0] for x in pr])

    dp_c = (r.p_c - r.p_r)[mc]
    dp_r = (r.p_r - r.p_c)[mr]
    rho_c, rho_r = rho(r.p_c[mc]), rho(r.p_r[mr])
    out = {"zeta_v_c": np.median(r.Q_v_c[mc] / (c["a_v_c"] * np.sqrt(2 * dp_c / rho_c))),
           "zeta_v_r": np.median(r.Q_v_r[mr] / (c["a_v_r"] * np.sqrt(2 * dp_r / rho_r)))}
    if spec.n_c > 0:
        out["zeta_b_c"] = np.median(r.Q_b_c[mc] / (c["a_b"] * np.sqrt(2 * dp_c / rho_c)))
        out["zeta_b_r"] = np.median(r.Q_b_r[mr] / (c["a_b"] * np.sqrt(2 * dp_r / rho_r)))
    return {k: float(v) for k, v in out.items()}
