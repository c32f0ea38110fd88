"""FROZEN copy of the emulsion mono-tube kernel as it was before issue 10 (commit d8a16d7), for the benchmark only.

benchmarks/bench_model.py times this "before" RK4 against the model-interface kernel "after" in one run;
tests/test_models_emulsion.py checks the new interface against values recorded from this code path.
Do not edit: it is the baseline. Only the imports were made absolute and the compiled helpers it
called (valves, fluid) copied in, so that later changes to the library cannot move the baseline.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from scipy.optimize import brentq

from damperlab.errors import DamperlabError
from damperlab.excitation import KIND_SINE, evaluate
from damperlab.physics.valves import bleed_loss_sum, needle_throttle_area, passage_constants, port_area

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def quadratic_flow(dp: float, inv_rho: float, B: float, A2: float, sum_K: float) -> float:
    """Q >= 0 of (4.32) with the passage constants B = 64 k mu a L / D^2 and A2 = 2 a^2.

    The hot-loop form of :func:`flow_from_dp`: B and A2 are computed once per
    passage (:func:`passage_constants`), so a call costs one root and one division.
    """
    if dp <= 0.0:
        return 0.0
    b = B * inv_rho
    q2 = A2 * dp * inv_rho                      # 2 a^2 dp / rho
    return 2.0 * q2 / (b + math.sqrt(b * b + 4.0 * sum_K * q2))


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def valve_loss_sum(dp: float, G: float, C1: float, C2: float) -> float:
    """sum K = C1 + C2 (a_v / a_t,v)^2 of (4.39).

    With y = dp a_v / k_s (B.6) and a_t,v = frac pi D_v y (4.40), the area ratio is
    a_v / a_t,v = k_s / (frac pi D_v dp) = G / dp, G = k_s / (frac pi D_v).
    """
    ratio = G / dp
    return C1 + C2 * ratio * ratio


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def constant_zeta_flow(dp: float, a: float, rho: float, zeta: float, dp_lin: float) -> float:
    """Flow with a constant resistance coefficient, Q = a zeta sqrt(2/rho) sqrt(dp) (4.33).

    Used for per-run estimation (Section 5.2). Below ``dp_lin`` the root is
    replaced by its secant through the origin, Q ~ dp/sqrt(dp_lin), a laminar
    limit that removes the infinite slope at dp = 0 (which no real orifice has
    and which would make the ODE infinitely stiff there).
    """
    if dp <= 0.0 or zeta <= 0.0:
        return 0.0
    s = math.sqrt(dp) if dp >= dp_lin else dp / math.sqrt(dp_lin)
    return a * zeta * math.sqrt(2.0 / rho) * s


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def chamber_state(p: float, inv_p0: float, neg_inv_kappa: float, inv_kappa: float, gas_k: float,
                  liq_k: float, beta_l_m_p0: float) -> tuple[float, float, float, float, float]:
    """(rho, beta, (p_0/p)^(1/kappa), 1/rho, 1/p): the hot-loop form of (A.12) and (A.16).

    With gas = f_m / rho_gas and liq = (1 - f_m) / rho_l the specific volumes of (A.11),
    -d(1/rho)/dp = gas / (kappa p) + liq / (beta_l + p - p_0), which is the denominator of (A.16);
    liq = (1 - f_m) beta_l / rho_l0 * r with r = 1 / (beta_l + p - p_0). The constant factors
    (1/p_0, -1/kappa, 1/kappa, gas_k = f_m/rho_gas0, liq_k = (1 - f_m) beta_l/rho_l0,
    beta_l - p_0) are computed once by the caller, and the chain of dependent divisions is short:
    the RK4 stages are latency-bound, so this is what a step costs.
    """
    inv_p = 1.0 / p
    inv_s = math.exp(math.log(p * inv_p0) * neg_inv_kappa)   # (p_0/p)^(1/kappa); exp-log is cheaper than pow
    gas = gas_k * inv_s
    r = 1.0 / (beta_l_m_p0 + p)
    liq = liq_k * r
    spec = gas + liq
    dspec = gas * (inv_p * inv_kappa) + liq * r
    return 1.0 / spec, spec / dspec, inv_s, spec, inv_p


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def mixture_density(p: float, rho_l0: float, beta_l: float, rho_gas0: float,
                    f_m: float, kappa: float, p_0: float) -> float:
    """Mixture density, (4.24) with (4.25)-(4.26), i.e. (A.12)."""
    rho_g = rho_gas0 * (p / p_0) ** (1.0 / kappa)
    rho_l = rho_l0 * (1.0 + (p - p_0) / beta_l)
    return 1.0 / (f_m / rho_g + (1.0 - f_m) / rho_l)


# indices into the constants vector c
(A_R, A_C, A_ROD, V_0, V_R_DEAD, V_GAS0, P_GAS0, KAPPA, RHO_L0, BETA_L, RHO_GAS0, F_M, P_0, MU, G,
 M_T, M_WP, A_V_C, A_V_R, D_WP, D_WP_R, L_WP, D_V_C, D_V_R, K_S_C, K_S_R, FRAC_C, FRAC_R, A_B, A_T_B, D_B, L_B,
 K_V_C, C1_V_C, C2_V_C, K_V_R, C1_V_R, C2_V_R, K_B_C, C1_B_C, C2_B_C, K_B_R, C1_B_R, C2_B_R,
 ZETA_MODE, ZETA_B_R, ZETA_B_C, ZETA_V_R, ZETA_V_C, DP_LIN, P_MIN, F_F, S_GAS0,
 B_V_C, A2_V_C, G_V_C, B_V_R, A2_V_R, G_V_R, B_B_C, B_B_R, A2_B, SK_B_C, SK_B_R,
 INV_P_0, NEG_INV_KAPPA, INV_KAPPA, GAS_K, LIQ_K, BETA_L_M_P0, Y_DP_C, Y_DP_R, N_CONST) = range(73)

FRICTION_V_SMOOTH = 1e-3      # m/s, velocity over which the Coulomb friction is smoothed
ZETA_DP_LIN = 1.0e3           # Pa, see valves.constant_zeta_flow


def damper_constants(params, zeta: tuple[float, float, float, float] | None = None,
                     zeta_bleed: tuple[float, float] | None = None) -> np.ndarray:
    """Derive the constants vector of the right-hand side from a parameter set.

    *zeta* = (zeta_b_r, zeta_b_c, zeta_v_r, zeta_v_c) switches the flow law to
    constant resistance coefficients (4.33), as the per-run estimation of
    Section 5.2 needs; None uses the loss correlations (5.3)-(5.6).
    *zeta_bleed* = (zeta_b_r, zeta_b_c) puts only the bleed on constant
    coefficients and keeps the valves on (5.3)/(5.4): stage 2 of Section 5.2.
    """
    from damperlab.physics.shimstack import resolve_stiffness   # the stack (Appendix B) may define k_s
    p = params
    c = np.zeros(N_CONST)
    A_c = math.pi * p.D_c ** 2 / 4.0                      # (4.3)
    A_rod = math.pi * p.D_rod ** 2 / 4.0
    c[A_C], c[A_ROD], c[A_R] = A_c, A_rod, A_c - A_rod     # A_r = A_c - A_rod, (4.3)
    c[V_0] = A_c * (p.L_0 - p.L_wp)                        # oil + gas volume at x = 0 (incl. V_r_dead)
    c[V_R_DEAD] = p.V_r_dead
    c[V_GAS0] = A_c * p.L_gas0
    c[P_GAS0], c[KAPPA] = p.p_gas0, p.kappa
    c[RHO_L0], c[BETA_L], c[RHO_GAS0], c[F_M], c[P_0] = p.rho_l0, p.beta_l, p.rho_gas0, p.f_m, p.p_0
    c[MU], c[G], c[M_T], c[M_WP] = p.mu, p.g, p.m_t, p.m_wp
    c[A_V_C] = port_area(p.n_v_c, p.D_wp)                  # (4.41)
    c[A_V_R] = port_area(p.n_v_r, p.D_wp_r)
    c[D_WP], c[D_WP_R], c[L_WP], c[D_V_C], c[D_V_R] = p.D_wp, p.D_wp_r, p.L_wp, p.D_v_c, p.D_v_r
    c[K_S_C] = resolve_stiffness(p, "compression", c[A_V_C])
    c[K_S_R] = resolve_stiffness(p, "rebound", c[A_V_R])
    n_all = p.n_v_c + p.n_v_r
    c[FRAC_C], c[FRAC_R] = p.n_v_c / n_all, p.n_v_r / n_all    # 6/9 and 3/9 in (4.40)
    c[A_B] = math.pi * p.D_b ** 2 / 4.0
    c[A_T_B] = needle_throttle_area(p.n_c, p.P, p.theta, p.D_b)
    c[D_B], c[L_B] = p.D_b, p.L_b
    for i, key in zip(range(K_V_C, C2_B_R + 1),
                      ("k_v_c", "C1_v_c", "C2_v_c", "k_v_r", "C1_v_r", "C2_v_r",
                       "k_b_c", "C1_b_c", "C2_b_c", "k_b_r", "C1_b_r", "C2_b_r")):
        c[i] = getattr(p, key)
    if zeta is not None:
        if len(zeta) != 4 or not all(math.isfinite(z) and z >= 0 for z in zeta):
            raise DamperlabError(f"zeta = {zeta!r}: expected four finite coefficients >= 0 "
                                 "(zeta_b_r, zeta_b_c, zeta_v_r, zeta_v_c)")
        c[ZETA_MODE] = 1.0
        c[ZETA_B_R], c[ZETA_B_C], c[ZETA_V_R], c[ZETA_V_C] = zeta
    if zeta_bleed is not None:
        if zeta is not None:
            raise DamperlabError("give either zeta (all four coefficients) or zeta_bleed, not both")
        if len(zeta_bleed) != 2 or not all(math.isfinite(z) and z >= 0 for z in zeta_bleed):
            raise DamperlabError(f"zeta_bleed = {zeta_bleed!r}: expected two finite coefficients >= 0 "
                                 "(zeta_b_r, zeta_b_c)")
        c[ZETA_MODE] = 2.0
        c[ZETA_B_R], c[ZETA_B_C] = zeta_bleed
    c[DP_LIN] = ZETA_DP_LIN
    c[P_MIN] = p.p_min
    c[F_F] = p.F_f
    c[S_GAS0] = (p.p_gas0 / p.p_0) ** (1.0 / p.kappa)
    # hot-loop forms of (A.12)/(A.16) and (B.6), see _chamber: reciprocals and products computed once
    c[INV_P_0], c[NEG_INV_KAPPA], c[INV_KAPPA] = 1.0 / p.p_0, -1.0 / p.kappa, 1.0 / p.kappa
    c[GAS_K] = p.f_m / p.rho_gas0                        # gas specific volume at p_0
    c[LIQ_K] = (1.0 - p.f_m) * p.beta_l / p.rho_l0        # liquid specific volume * (beta_l + p - p_0)
    c[BETA_L_M_P0] = p.beta_l - p.p_0
    # per-passage constants of the loss law (4.32), see valves.quadratic_flow / valve_loss_sum
    c[B_V_C], c[A2_V_C] = passage_constants(c[A_V_C], p.mu, p.D_wp, p.L_wp, p.k_v_c)
    c[B_V_R], c[A2_V_R] = passage_constants(c[A_V_R], p.mu, p.D_wp_r, p.L_wp, p.k_v_r)
    c[Y_DP_C], c[Y_DP_R] = c[A_V_C] / c[K_S_C], c[A_V_R] / c[K_S_R]     # lift per pascal, (B.6)
    c[G_V_C] = c[K_S_C] / (c[FRAC_C] * math.pi * p.D_v_c)
    c[G_V_R] = c[K_S_R] / (c[FRAC_R] * math.pi * p.D_v_r)
    c[B_B_C], c[A2_B] = passage_constants(c[A_B], p.mu, p.D_b, p.L_b, p.k_b_c)
    c[B_B_R], _ = passage_constants(c[A_B], p.mu, p.D_b, p.L_b, p.k_b_r)
    c[SK_B_C] = bleed_loss_sum(c[A_B], c[A_T_B], p.C1_b_c, p.C2_b_c)
    c[SK_B_R] = bleed_loss_sum(c[A_B], c[A_T_B], p.C1_b_r, p.C2_b_r)
    return c


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def flows(p_r: float, p_c: float, c: np.ndarray):
    """Valve and bleed flows of Algorithm 1, lines 9-38.

    Returns (Q_v_c, Q_b_c, Q_v_r, Q_b_r, y_c, y_r, rho_r, beta_r, rho_c, beta_c);
    flows are >= 0 and only those of the open direction are non-zero.
    """
    q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c, _, _, _, _ = _flows(p_r, p_c, c)
    return q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _chamber(p: float, c: np.ndarray) -> tuple[float, float, float, float, float]:
    """(rho, beta, (p_0/p)^(1/kappa), 1/rho, 1/p) of a chamber at pressure p, (A.12), (A.16)."""
    return chamber_state(p, c[INV_P_0], c[NEG_INV_KAPPA], c[INV_KAPPA], c[GAS_K], c[LIQ_K], c[BETA_L_M_P0])


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _flows(p_r: float, p_c: float, c: np.ndarray):
    """:func:`flows` plus inv_s_c = (p_0/p_c)^(1/kappa), 1/rho of both chambers and 1/p_c, which
    :func:`rhs` reuses."""
    pr = max(p_r, c[P_MIN])
    pc = max(p_c, c[P_MIN])
    rho_r, beta_r, _, spec_r, _ = _chamber(pr, c)
    rho_c, beta_c, inv_s_c, spec_c, inv_pc = _chamber(pc, c)
    q_vc = q_bc = q_vr = q_br = y_c = y_r = 0.0
    open_bleed = c[A_T_B] > 0.0
    if pc > pr:                                         # compression stroke, lines 9-21
        dp = pc - pr
        y_c = dp * c[Y_DP_C]                             # (B.6)
        inv_rho = spec_c
        if c[ZETA_MODE] == 1.0:
            q_vc = constant_zeta_flow(dp, c[A_V_C], rho_c, c[ZETA_V_C], c[DP_LIN])
        else:
            q_vc = quadratic_flow(dp, inv_rho, c[B_V_C], c[A2_V_C], valve_loss_sum(dp, c[G_V_C], c[C1_V_C], c[C2_V_C]))
        if open_bleed:
            if c[ZETA_MODE] > 0.0:
                q_bc = constant_zeta_flow(dp, c[A_B], rho_c, c[ZETA_B_C], c[DP_LIN])
            else:
                q_bc = quadratic_flow(dp, inv_rho, c[B_B_C], c[A2_B], c[SK_B_C])
    elif pr > pc:                                       # rebound stroke, lines 22-34
        dp = pr - pc
        y_r = dp * c[Y_DP_R]
        inv_rho = spec_r
        if c[ZETA_MODE] == 1.0:
            q_vr = constant_zeta_flow(dp, c[A_V_R], rho_r, c[ZETA_V_R], c[DP_LIN])
        else:
            q_vr = quadratic_flow(dp, inv_rho, c[B_V_R], c[A2_V_R], valve_loss_sum(dp, c[G_V_R], c[C1_V_R], c[C2_V_R]))
        if open_bleed:
            if c[ZETA_MODE] > 0.0:
                q_br = constant_zeta_flow(dp, c[A_B], rho_r, c[ZETA_B_R], c[DP_LIN])
            else:
                q_br = quadratic_flow(dp, inv_rho, c[B_B_R], c[A2_B], c[SK_B_R])
    return q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c, inv_s_c, spec_r, spec_c, inv_pc


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def gas_volume(p_c: float, c: np.ndarray) -> float:
    """Gas-chamber volume from the polytropic law (4.20)."""
    return c[V_GAS0] * (c[P_GAS0] / max(p_c, c[P_MIN])) ** (1.0 / c[KAPPA])


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def volumes(x: float, p_c: float, c: np.ndarray) -> tuple[float, float, float]:
    """(V_r, V_c, V_gas): V_r = A_r x + V_r_dead, (4.18) and (4.20)."""
    v_r = c[A_R] * x + c[V_R_DEAD]
    v_gas = gas_volume(p_c, c)
    return v_r, c[V_0] - v_r - v_gas - c[A_ROD] * x, v_gas


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rhs(x: float, v: float, p_r: float, p_c: float, c: np.ndarray) -> tuple[float, float]:
    """Time derivatives (dp_r/dt, dp_c/dt): Algorithm 1 of Appendix C, (4.10), (4.22), (4.23)."""
    (q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c,
     inv_s_c, spec_r, spec_c, inv_pc) = _flows(p_r, p_c, c)
    q_rc = q_vr + q_br                                  # (4.28)
    q_cr = q_vc + q_bc
    mdot_c = rho_r * q_rc - rho_c * q_cr                # (4.10)
    mdot_r = -mdot_c
    v_r = c[A_R] * x + c[V_R_DEAD]
    v_gas = c[V_GAS0] * c[S_GAS0] * inv_s_c             # (4.20), (p_gas0/p_c)^(1/kappa) = s_gas0 / s_c
    v_c = c[V_0] - v_r - v_gas - c[A_ROD] * x           # (4.18)
    dp_r = beta_r / v_r * (mdot_r * spec_r - c[A_R] * v)                        # (4.22)
    # (4.23) written as beta_c [mdot_c/rho_c + A_c v] / (V_c + beta_c V_gas / (kappa p_c)); inv_pc is
    # 1/max(p_c, p_min), the pressure the chamber properties were evaluated at
    dp_c = beta_c * (mdot_c * spec_c + c[A_C] * v) / (v_c + beta_c * v_gas * c[INV_KAPPA] * inv_pc)
    return dp_r, dp_c


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def force(p_r: float, p_c: float, c: np.ndarray) -> float:
    """Damper force at the tube's top end, as the load cell measures it, (4.5)."""
    return p_r * c[A_R] - p_c * c[A_C] + c[P_0] * c[A_ROD] + c[M_T] * c[G]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def friction(v: float, c: np.ndarray) -> float:
    """Smoothed Coulomb friction term -sign(v) F_f of (4.1)/(4.2) (zero in the thesis' model)."""
    if c[F_F] == 0.0:
        return 0.0
    return -c[F_F] * math.tanh(v / FRICTION_V_SMOOTH)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def total_force(p_r: float, p_c: float, v: float, c: np.ndarray) -> float:
    """Measured force (4.2)/(4.5) including the optional friction of Section 7.2."""
    return force(p_r, p_c, c) + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rod_force(p_r: float, p_c: float, v: float, a: float, c: np.ndarray) -> float:
    """Force on the piston rod, (4.1)."""
    return (p_r * c[A_R] + c[P_0] * c[A_ROD] - c[M_WP] * (a + c[G]) - p_c * c[A_C]) + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def mixture_mass(x: float, p_r: float, p_c: float, c: np.ndarray) -> float:
    """Mixture mass in the two chambers, rho_r V_r + rho_c V_c: conserved by (4.7)-(4.10)."""
    v_r, v_c, _ = volumes(x, p_c, c)
    rho_r = mixture_density(max(p_r, c[P_MIN]), c[RHO_L0], c[BETA_L], c[RHO_GAS0], c[F_M], c[KAPPA], c[P_0])
    rho_c = mixture_density(max(p_c, c[P_MIN]), c[RHO_L0], c[BETA_L], c[RHO_GAS0], c[F_M], c[KAPPA], c[P_0])
    return rho_r * v_r + rho_c * v_c


def charged_mass(c: np.ndarray) -> float:
    """Mixture mass of the charged state: at rest at x = 0, p_r = p_c = p_gas0, V_gas = V_gas0."""
    return mixture_mass(0.0, c[P_GAS0], c[P_GAS0], c)


def initial_pressures(params_or_c, x0: float) -> tuple[float, float]:
    """Static equilibrium at rest at position x0 holding the charged state's mixture mass.

    At rest no flow passes, so p_r = p_c = p, and p solves
    rho(p) (V_0 - V_gas(p) - A_rod x0) = m_charged (Section 4.3 volumes).
    """
    c = params_or_c if isinstance(params_or_c, np.ndarray) else damper_constants(params_or_c)
    if x0 == 0.0:
        return float(c[P_GAS0]), float(c[P_GAS0])
    m = charged_mass(c)

    def residual(p: float) -> float:
        return mixture_mass(x0, p, p, c) - m

    lo, hi = c[P_MIN] * 1.0001, c[P_GAS0] * 1.5
    while residual(hi) < 0.0:
        hi *= 2.0
        if hi > 1e10:
            raise DamperlabError(f"x0 = {x0:g} m: no static equilibrium below 10 GPa; the damper cannot reach this position")
    if residual(lo) > 0.0:
        raise DamperlabError(f"x0 = {x0:g} m: the static pressure would fall below p_min = {c[P_MIN]:g} Pa")
    p = brentq(residual, lo, hi, xtol=1e-9, rtol=1e-14)
    return float(p), float(p)


SINE_RESYNC = 256               # steps between exact sin/cos evaluations of a sine excitation

OK, NONFINITE = 0, 1


@numba.njit(cache=True, error_model="numpy")
def record(out: np.ndarray, row: int, t: float, x: float, v: float, a: float,
           p_r: float, p_c: float, c: np.ndarray) -> None:
    """Write one output row: states, forces, shim lifts, flows, Reynolds numbers (4.30)."""
    q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c = flows(p_r, p_c, c)
    v_r, v_c, v_gas = volumes(x, p_c, c)
    out[row, 0] = t
    out[row, 1] = x
    out[row, 2] = v
    out[row, 3] = a
    out[row, 4] = total_force(p_r, p_c, v, c)
    out[row, 5] = rod_force(p_r, p_c, v, a, c)
    out[row, 6] = p_r
    out[row, 7] = p_c
    out[row, 8] = y_c
    out[row, 9] = y_r
    out[row, 10] = q_vc
    out[row, 11] = q_vr
    out[row, 12] = q_bc
    out[row, 13] = q_br
    out[row, 14] = rho_c * q_vc / c[A_V_C] * c[D_WP] / c[MU]
    out[row, 15] = rho_r * q_vr / c[A_V_R] * c[D_WP_R] / c[MU]
    out[row, 16] = rho_c * q_bc / c[A_B] * c[D_B] / c[MU]
    out[row, 17] = rho_r * q_br / c[A_B] * c[D_B] / c[MU]
    out[row, 18] = v_gas
    out[row, 19] = mixture_mass(x, p_r, p_c, c)


@numba.njit(cache=True, error_model="numpy")
def rk4_kernel(c, kind, prm, breaks, coefs, dt, nsteps, every, p_r, p_c, out, cav):
    """Fixed-step RK4 from t = 0; writes every *every*-th step into *out*.

    cav[0] = first time a pressure was held at p_min (-1 if never), cav[1] = chamber
    (1 rebound, 2 compression), cav[2] = number of steps held. Returns (status, rows, t).
    """
    hint = 0
    x0, v0, a0, hint = evaluate(kind, prm, breaks, coefs, 0.0, hint)
    record(out, 0, 0.0, x0, v0, a0, p_r, p_c, c)
    row = 1
    pmin = c[P_MIN]
    countdown = every
    # A sine is advanced by exact rotations of (cos wt, sin wt) instead of two sin/cos pairs per
    # step, re-synchronised with the library functions every SINE_RESYNC steps (round-off < 1e-13).
    sine = kind == KIND_SINE
    w = 2.0 * math.pi * prm[0] if sine else 0.0
    amp = prm[1] if sine else 0.0
    x_mid = prm[2] if sine else 0.0
    ch, sh = math.cos(0.5 * w * dt), math.sin(0.5 * w * dt)
    c1, s1 = math.cos(w * dt), math.sin(w * dt)
    cw, sw = 1.0, 0.0
    for n in range(nsteps):
        t = n * dt
        if sine:
            if n % SINE_RESYNC == 0:
                cw, sw = math.cos(w * t), math.sin(w * t)
            cm, sm = cw * ch - sw * sh, sw * ch + cw * sh
            cw, sw = cw * c1 - sw * s1, sw * c1 + cw * s1
            xm, vm, am = x_mid - amp * cm, amp * w * sm, amp * w * w * cm
            x1, v1, a1 = x_mid - amp * cw, amp * w * sw, amp * w * w * cw
        else:
            xm, vm, am, hint = evaluate(kind, prm, breaks, coefs, t + 0.5 * dt, hint)
            x1, v1, a1, hint = evaluate(kind, prm, breaks, coefs, t + dt, hint)
        k1r, k1c = rhs(x0, v0, p_r, p_c, c)
        k2r, k2c = rhs(xm, vm, p_r + 0.5 * dt * k1r, p_c + 0.5 * dt * k1c, c)
        k3r, k3c = rhs(xm, vm, p_r + 0.5 * dt * k2r, p_c + 0.5 * dt * k2c, c)
        k4r, k4c = rhs(x1, v1, p_r + dt * k3r, p_c + dt * k3c, c)
        p_r += dt / 6.0 * (k1r + 2.0 * k2r + 2.0 * k3r + k4r)
        p_c += dt / 6.0 * (k1c + 2.0 * k2c + 2.0 * k3c + k4c)
        if not (math.isfinite(p_r) and math.isfinite(p_c)):
            return NONFINITE, row, t + dt
        if p_r < pmin or p_c < pmin:
            if cav[0] < 0.0:
                cav[0] = t + dt
                cav[1] = 1.0 if p_r < pmin else 2.0
            cav[2] += 1.0
            p_r = max(p_r, pmin)
            p_c = max(p_c, pmin)
        x0, v0, a0 = x1, v1, a1
        countdown -= 1
        if countdown == 0:
            countdown = every
            if row < out.shape[0]:
                record(out, row, t + dt, x1, v1, a1, p_r, p_c, c)
                row += 1
    return OK, row, nsteps * dt
