"""``monotube-emulsion``: the thesis' damper, an emulsion mono-tube (Sections 4.2-4.3, Appendix C).

States y = (p_r, p_c), absolute chamber pressures. The right-hand side :func:`rhs` is Algorithm 1 of
Appendix C, a pure function of the rod position x, velocity v, the state and the constants vector
built once from the parameters by :func:`build_constants`. Passages: the piston's shim-stack valves
``v_c``, ``v_r`` (4.37)-(4.41) and the bleed needle ``b_c``, ``b_r`` (4.34)-(4.36), both directions.

Deviations from the printed equations, each documented:
- V_r = A_r x + V_r_dead instead of (4.16) V_r = A_r x, which is singular at full extension (x = 0).
- Cavitation, mass-conserving (issue 11): p_min is the vapour / air-release pressure. A chamber state
  below p_min is not a pressure but a pseudo-pressure psi in (0, p_min): the chamber's pressure is held
  at p_min and a void of volume V_void = V (1 - (psi / p_min)^n) opens, i.e. the chamber's mixture density
  is rho(p_min) (psi / p_min)^n and its effective bulk modulus rho / (d rho / d psi) = psi / n, with
  n = p_min / beta(p_min) so that the modulus is continuous at p_min. The state obeys
  the same mass balance (4.7)-(4.10) as above p_min, so the void opens when the chamber is drawn below
  the vapour pressure and collapses when the inflow refills it, and the mixture mass is conserved to the
  integrator's accuracy (``mass_drift_rel``), where the former clamp (hold at p_min) created mass. psi
  stays > 0 (d ln psi / dt is bounded), so no NaN; the recorded p_r_Pa/p_c_Pa are the physical pressures
  max(psi, p_min), V_void_r_m3/V_void_c_m3 the voids. This is the homogeneous (barotropic) cavitation
  model of, e.g., Brennen, *Cavitation and Bubble Dynamics* (1995), Ch. 9, with a power void law.
- Friction: the thesis' model has F_f = 0 (Section 4.2). Section 7.2 recommends friction; :func:`friction`
  adds the Stribeck curve -(F_f + (F_s - F_f) exp(-(v/v_s)^2)) tanh(v / v_f) - c_f v (Coulomb F_f,
  breakaway F_s, Stribeck velocity v_s, viscous c_f; the sign(x_dot) term of (4.2) smoothed over
  v_f = 1 mm/s), parameters in the set.
- Valve law: ``loss_model = "thesis-correlations"`` (default) is (4.37)-(4.41) with (5.3)-(5.4);
  ``"orifice-gap"`` the physically bounded law of :mod:`damperlab.physics.valves.orifice_gap`.
  Every run records the effective discharge coefficient Cd = Q / (a sqrt(2 dp / rho)) of each passage.

Static balance at rest at x0: p_r = p_c = p with rho(p) (V_0 - V_gas(p) - A_rod x0) = the charged mass,
and F = -(p - p_0) A_rod + m_t g by (4.5).
"""
from __future__ import annotations

import math
from enum import auto

import numba
import numpy as np
from scipy.optimize import brentq

from ..errors import DamperlabError
from ..params.laws import valve_law
from ..params.schemas import EMULSION_SCHEMA
from ..params.stack import params_stack
from ..physics._fast import FASTMATH
from ..physics.fluid import chamber_state, mixture_density
from ..physics.shimstack import preload_pressure, resolve_stiffness
from ..physics.shimstack_contact import crossover_indices, two_stage_lift
from ..physics.valves import BleedNeedle, OrificeGapValve, ShimStackValve, port_area
from ..physics.valves.passage import discharge_coefficient, passage_flow, passage_reynolds
from .base import Constants, DamperModel, FitStage, Layout, LossCorrelation
from .slots import Slots, passage_offsets

TYPE = "monotube-emulsion"
FRICTION_V_SMOOTH = 1e-3      # m/s, velocity over which the Coulomb friction is smoothed
PSI_FLOOR = 1e-9              # lowest void-law state, in units of p_min (see clamp)


class C(Slots):
    """Slots of the constants vector (private to this model)."""
    A_R = auto()
    A_C = auto()
    A_ROD = auto()
    V_0 = auto()
    V_R_DEAD = auto()
    V_GAS0 = auto()
    P_GAS0 = auto()
    KAPPA = auto()
    RHO_L0 = auto()
    BETA_L = auto()
    RHO_GAS0 = auto()
    F_M = auto()
    P_0 = auto()
    MU = auto()
    G = auto()
    M_T = auto()
    M_WP = auto()
    P_MIN = auto()
    F_F = auto()
    S_GAS0 = auto()
    INV_P_0 = auto()
    NEG_INV_KAPPA = auto()
    INV_KAPPA = auto()
    GAS_K = auto()
    LIQ_K = auto()
    BETA_L_M_P0 = auto()
    Y_DP_C = auto()
    Y_DP_R = auto()
    K_S_C = auto()
    K_S_R = auto()
    A_T_B = auto()
    FRAC_C = auto()
    FRAC_R = auto()
    D_V_C = auto()
    D_V_R = auto()
    F_S = auto()
    V_S = auto()
    C_F = auto()
    N_VOID = auto()


PASSAGES = ("v_c", "v_r", "b_c", "b_r")
_OFF = passage_offsets(C, PASSAGES)
V_C, V_R, B_C, B_R = _OFF["v_c"], _OFF["v_r"], _OFF["b_c"], _OFF["b_r"]
LAYOUT = Layout(C, PASSAGES)

COLUMNS = ("t_s", "x_m", "v_mps", "a_mps2", "F_N", "F_rod_N", "p_r_Pa", "p_c_Pa", "y_c_m", "y_r_m",
           "Q_v_c_m3ps", "Q_v_r_m3ps", "Q_b_c_m3ps", "Q_b_r_m3ps", "Re_v_c", "Re_v_r", "Re_b_c", "Re_b_r",
           "V_gas_m3", "m_mix_kg", "Cd_v_c", "Cd_v_r", "Cd_b_c", "Cd_b_r", "V_void_r_m3", "V_void_c_m3")
#: the discharge-coefficient columns and the passage each names (simulate warns when one exceeds 1)
CD_COLUMNS = {"Cd_v_c": "compression valve", "Cd_v_r": "rebound valve", "Cd_b_c": "bleed (compression)",
              "Cd_b_r": "bleed (rebound)"}
#: cavitation opens a mass-conserving void (see the module docstring), it does not clamp
CAVITATION_VOID = True


def piston_valves(p, mu_check: bool = True):
    """The compression and rebound shim-stack valves of the piston, (4.37)-(4.41), Appendix B.

    With ``loss_model = "orifice-gap"`` the two valves are :class:`OrificeGapValve` (same ports, shims and
    stiffness, the bounded law); otherwise :class:`ShimStackValve` with the thesis' correlations.
    """
    n_all = p.n_v_c + p.n_v_r
    a_vc, a_vr = port_area(p.n_v_c, p.D_wp), port_area(p.n_v_r, p.D_wp_r)
    if valve_law(p) == "orifice-gap":
        common = dict(Cd_inf=p.Cd_orifice, delta=p.delta_orifice, Cd_gap=p.Cd_gap, w_land=p.w_land)
        valves = []
        for d, n, D, D_v, a_v, pre, stop in (("compression", p.n_v_c, p.D_wp, p.D_v_c, a_vc, p.dp_pre_c, p.y_max_c),
                                             ("rebound", p.n_v_r, p.D_wp_r, p.D_v_r, a_vr, p.dp_pre_r, p.y_max_r)):
            stack = params_stack(p, d)          # a stack's dished seat and stop add to the set's values
            knee: dict = {}
            if stack is not None:
                pre += preload_pressure(stack)
                stop = min(stop or math.inf, stack.stop or math.inf)
                if stack.contact == "distributed" and crossover_indices(stack):
                    # two stages (physics.shimstack_contact); the dished seat's pre-bend counts against the gap
                    ts = two_stage_lift(stack)
                    knee = dict(y_knee=max(ts.y_knee - stack.preload, 0.0), knee_ratio=ts.u2 / ts.u1)
            valves.append(OrificeGapValve(n, D, p.L_wp, D_v, resolve_stiffness(p, d, a_v), dp_pre=pre,
                                          y_max=stop or math.inf, **knee, **common))
        return valves[0], valves[1]
    for d in ("compression", "rebound"):
        st = params_stack(p, d)
        if st is not None and st.contact == "distributed" and crossover_indices(st):
            raise DamperlabError(f"{p.name}: the {d} stack has a crossover shim, whose two-stage lift only the "
                                 "bounded valve law models; set loss_model = \"orifice-gap\"")
    vc = ShimStackValve(p.n_v_c, p.D_wp, p.L_wp, p.D_v_c, p.n_v_c / n_all, resolve_stiffness(p, "compression", a_vc),
                        p.k_v_c, p.C1_v_c, p.C2_v_c)
    vr = ShimStackValve(p.n_v_r, p.D_wp_r, p.L_wp, p.D_v_r, p.n_v_r / n_all, resolve_stiffness(p, "rebound", a_vr),
                        p.k_v_r, p.C1_v_r, p.C2_v_r)
    return vc, vr


def bleed(p, direction: str) -> BleedNeedle:
    """The bleed needle of Table 4.1 with the loss constants of one direction, (5.5) or (5.6)."""
    d = "c" if direction == "compression" else "r"
    return BleedNeedle(p.D_b, p.L_b, p.theta, p.P, p.n_c, getattr(p, f"k_b_{d}"), getattr(p, f"C1_b_{d}"),
                       getattr(p, f"C2_b_{d}"))


def fill_fluid(c: np.ndarray, p, f_m: float, rho_gas0: float) -> None:
    """The fluid slots (A.12), (A.16) and their hot-loop factors, shared by the mono-tube types."""
    c[C.KAPPA], c[C.RHO_L0], c[C.BETA_L], c[C.RHO_GAS0], c[C.F_M], c[C.P_0] = (p.kappa, p.rho_l0, p.beta_l,
                                                                               rho_gas0, f_m, p.p_0)
    c[C.INV_P_0], c[C.NEG_INV_KAPPA], c[C.INV_KAPPA] = 1.0 / p.p_0, -1.0 / p.kappa, 1.0 / p.kappa
    c[C.GAS_K] = f_m / rho_gas0                        # gas specific volume at p_0
    c[C.LIQ_K] = (1.0 - f_m) * p.beta_l / p.rho_l0      # liquid specific volume * (beta_l + p - p_0)
    c[C.BETA_L_M_P0] = p.beta_l - p.p_0


def build_constants(p) -> Constants:
    """The constants of an emulsion mono-tube parameter set (Section 4.3 volumes, Table 4.1, (4.41))."""
    c = LAYOUT.new()
    A_c = math.pi * p.D_c ** 2 / 4.0                      # (4.3)
    A_rod = math.pi * p.D_rod ** 2 / 4.0
    c[C.A_C], c[C.A_ROD], c[C.A_R] = A_c, A_rod, A_c - A_rod    # A_r = A_c - A_rod, (4.3)
    c[C.V_0] = A_c * (p.L_0 - p.L_wp)                    # oil + gas volume at x = 0 (incl. V_r_dead)
    c[C.V_R_DEAD] = p.V_r_dead
    c[C.V_GAS0] = A_c * p.L_gas0
    c[C.P_GAS0] = p.p_gas0
    fill_fluid(c, p, p.f_m, p.rho_gas0)
    c[C.MU], c[C.G], c[C.M_T], c[C.M_WP] = p.mu, p.g, p.m_t, p.m_wp
    c[C.P_MIN] = p.p_min
    c[C.F_F] = p.F_f
    c[C.S_GAS0] = (p.p_gas0 / p.p_0) ** (1.0 / p.kappa)
    vc, vr = piston_valves(p)
    c[C.K_S_C], c[C.K_S_R] = vc.k_s, vr.k_s
    c[C.Y_DP_C], c[C.Y_DP_R] = vc.a_v / vc.k_s, vr.a_v / vr.k_s     # lift per pascal, (B.6)
    n_all = p.n_v_c + p.n_v_r
    c[C.FRAC_C], c[C.FRAC_R] = p.n_v_c / n_all, p.n_v_r / n_all
    c[C.F_S] = p.F_f if p.F_s is None else p.F_s
    c[C.V_S], c[C.C_F] = p.v_s, p.c_f
    # void law exponent: rho = rho(p_min) (psi/p_min)^n with n = p_min / beta(p_min), so that the effective
    # modulus psi/n is continuous at p_min (a kink there costs the integrator an order, and mass)
    c[C.N_VOID] = p.p_min / _chamber(p.p_min, c)[1]
    c[C.D_V_C], c[C.D_V_R] = p.D_v_c, p.D_v_r
    bc, br = bleed(p, "compression"), bleed(p, "rebound")
    c[C.A_T_B] = bc.throttle_area
    const = Constants(MODEL, c, LAYOUT)
    for name, comp in (("v_c", vc), ("v_r", vr), ("b_c", bc), ("b_r", br)):
        const.set_block(name, comp.block(p.mu))
    return const


# ---------------------------------------------------------------- compiled model

@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _chamber(p: float, c: np.ndarray) -> tuple[float, float, float, float, float]:
    """(rho, beta, (p_0/p)^(1/kappa), 1/rho, 1/p) of a chamber at pressure p, (A.12), (A.16)."""
    return chamber_state(p, c[C.INV_P_0], c[C.NEG_INV_KAPPA], c[C.INV_KAPPA], c[C.GAS_K], c[C.LIQ_K],
                         c[C.BETA_L_M_P0])


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def void_factor(psi: float, c: np.ndarray) -> float:
    """Liquid share 1 - V_void/V of a chamber whose state psi is below p_min: (psi/p_min)^n (1 above p_min)."""
    if psi >= c[C.P_MIN]:
        return 1.0
    return (max(psi, PSI_FLOOR * c[C.P_MIN]) / c[C.P_MIN]) ** c[C.N_VOID]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _flows(p_r: float, p_c: float, c: np.ndarray):
    """Valve and bleed flows of Algorithm 1, lines 9-38, plus the chamber factors :func:`rhs` reuses.

    Returns (Q_v_c, Q_b_c, Q_v_r, Q_b_r, y_c, y_r, rho_r, beta_r, rho_c, beta_c, (p_0/p_c)^(1/kappa),
    1/rho_r, 1/rho_c, 1/p_c); flows are >= 0 and only those of the open direction are non-zero.
    """
    pmin = c[C.P_MIN]
    pr = max(p_r, pmin)
    pc = max(p_c, pmin)
    rho_r, beta_r, _, spec_r, _ = _chamber(pr, c)
    rho_c, beta_c, inv_s_c, spec_c, inv_pc = _chamber(pc, c)
    if p_r < pmin:                      # a void opens: density rho(p_min) (psi/p_min)^n, modulus psi/n (module doc)
        f = void_factor(p_r, c)
        rho_r, spec_r, beta_r = rho_r * f, spec_r / f, max(p_r, PSI_FLOOR * pmin) / c[C.N_VOID]
    if p_c < pmin:
        f = void_factor(p_c, c)
        rho_c, spec_c, beta_c, inv_pc = (rho_c * f, spec_c / f, max(p_c, PSI_FLOOR * pmin) / c[C.N_VOID],
                                         0.0)   # the gas volume is frozen at p_min
    q_vc = q_bc = q_vr = q_br = y_c = y_r = 0.0
    open_bleed = c[C.A_T_B] > 0.0                       # a closed needle passes nothing, whatever its law
    if pc > pr:                                         # compression stroke, lines 9-21
        dp = pc - pr
        y_c = dp * c[C.Y_DP_C]                           # (B.6)
        q_vc = passage_flow(dp, rho_c, spec_c, c, V_C)[0]
        if open_bleed:
            q_bc = passage_flow(dp, rho_c, spec_c, c, B_C)[0]
    elif pr > pc:                                       # rebound stroke, lines 22-34
        dp = pr - pc
        y_r = dp * c[C.Y_DP_R]
        q_vr = passage_flow(dp, rho_r, spec_r, c, V_R)[0]
        if open_bleed:
            q_br = passage_flow(dp, rho_r, spec_r, c, B_R)[0]
    return q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c, inv_s_c, spec_r, spec_c, inv_pc


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def flows(p_r: float, p_c: float, c: np.ndarray):
    """(Q_v_c, Q_b_c, Q_v_r, Q_b_r, y_c, y_r, rho_r, beta_r, rho_c, beta_c) of Algorithm 1, lines 9-38."""
    q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c, _, _, _, _ = _flows(p_r, p_c, c)
    return q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def gas_volume(p_c: float, c: np.ndarray) -> float:
    """Gas-chamber volume from the polytropic law (4.20)."""
    return c[C.V_GAS0] * (c[C.P_GAS0] / max(p_c, c[C.P_MIN])) ** (1.0 / c[C.KAPPA])


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def volumes(x: float, p_c: float, c: np.ndarray) -> tuple[float, float, float]:
    """(V_r, V_c, V_gas): V_r = A_r x + V_r_dead, (4.18) and (4.20)."""
    v_r = c[C.A_R] * x + c[C.V_R_DEAD]
    v_gas = gas_volume(p_c, c)
    return v_r, c[C.V_0] - v_r - v_gas - c[C.A_ROD] * x, v_gas


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rhs(x: float, v: float, p_r: float, p_c: float, c: np.ndarray) -> tuple[float, float]:
    """Time derivatives (dp_r/dt, dp_c/dt): Algorithm 1 of Appendix C, (4.10), (4.22), (4.23)."""
    (q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c,
     inv_s_c, spec_r, spec_c, inv_pc) = _flows(p_r, p_c, c)
    q_rc = q_vr + q_br                                  # (4.28)
    q_cr = q_vc + q_bc
    mdot_c = rho_r * q_rc - rho_c * q_cr                # (4.10)
    mdot_r = -mdot_c
    v_r = c[C.A_R] * x + c[C.V_R_DEAD]
    v_gas = c[C.V_GAS0] * c[C.S_GAS0] * inv_s_c         # (4.20), (p_gas0/p_c)^(1/kappa) = s_gas0 / s_c
    v_c = c[C.V_0] - v_r - v_gas - c[C.A_ROD] * x       # (4.18)
    dp_r = beta_r / v_r * (mdot_r * spec_r - c[C.A_R] * v)                        # (4.22)
    # (4.23) written as beta_c [mdot_c/rho_c + A_c v] / (V_c + beta_c V_gas / (kappa p_c)); inv_pc is
    # 1/max(p_c, p_min), the pressure the chamber properties were evaluated at
    dp_c = beta_c * (mdot_c * spec_c + c[C.A_C] * v) / (v_c + beta_c * v_gas * c[C.INV_KAPPA] * inv_pc)
    return dp_r, dp_c


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def friction(v: float, c: np.ndarray) -> float:
    """Seal and band friction of (4.1)/(4.2): Coulomb + Stribeck + viscous (zero in the thesis' model).

    -(F_f + (F_s - F_f) exp(-(v/v_s)^2)) tanh(v / v_f) - c_f v: at |v| >> v_f it opposes the motion with
    F_s just after breakaway (|v| << v_s), falling to the Coulomb level F_f for |v| >> v_s, plus c_f |v|.
    """
    if c[C.F_F] == 0.0 and c[C.F_S] == 0.0 and c[C.C_F] == 0.0:
        return 0.0
    u = v / c[C.V_S]
    level = c[C.F_F] + (c[C.F_S] - c[C.F_F]) * math.exp(-u * u)
    return -level * math.tanh(v / FRICTION_V_SMOOTH) - c[C.C_F] * v


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def pressure_force(p_r: float, p_c: float, c: np.ndarray) -> float:
    """Damper force at the tube's top end, as the load cell measures it, (4.5)."""
    return p_r * c[C.A_R] - p_c * c[C.A_C] + c[C.P_0] * c[C.A_ROD] + c[C.M_T] * c[C.G]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def force(x: float, v: float, p_r: float, p_c: float, c: np.ndarray) -> float:
    """Measured force (4.2)/(4.5) including the optional friction of Section 7.2."""
    return pressure_force(p_r, p_c, c) + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rod_force(x: float, v: float, a: float, p_r: float, p_c: float, c: np.ndarray) -> float:
    """Force on the piston rod, (4.1)."""
    return (p_r * c[C.A_R] + c[C.P_0] * c[C.A_ROD] - c[C.M_WP] * (a + c[C.G]) - p_c * c[C.A_C]) + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def clamp(p_r: float, p_c: float, c: np.ndarray) -> tuple[float, float, int]:
    """Report a chamber below p_min (a void is open); which = 1 (rebound) or 2 (compression), 0 none.

    Nothing is held: the mass-conserving void model (module docstring) carries the state below p_min. Only
    a state a far too coarse step drove below PSI_FLOOR p_min (a void of all but 1e-9 of the chamber; never
    in a resolved run) is held there, so that such a run stays finite and is refused by its result.
    """
    pmin = c[C.P_MIN]
    if p_r < pmin or p_c < pmin:
        floor = PSI_FLOOR * pmin
        return max(p_r, floor), max(p_c, floor), 1 if p_r < pmin else 2
    return p_r, p_c, 0


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def mass(x: float, p_r: float, p_c: float, c: np.ndarray) -> float:
    """Mixture mass in the two chambers, rho_r V_r + rho_c V_c: conserved by (4.7)-(4.10)."""
    v_r, v_c, _ = volumes(x, p_c, c)
    pmin = c[C.P_MIN]
    rho_r = mixture_density(max(p_r, pmin), c[C.RHO_L0], c[C.BETA_L], c[C.RHO_GAS0], c[C.F_M], c[C.KAPPA],
                            c[C.P_0]) * void_factor(p_r, c)
    rho_c = mixture_density(max(p_c, pmin), c[C.RHO_L0], c[C.BETA_L], c[C.RHO_GAS0], c[C.F_M], c[C.KAPPA],
                            c[C.P_0]) * void_factor(p_c, c)
    return rho_r * v_r + rho_c * v_c


@numba.njit(cache=True, error_model="numpy")
def record(out: np.ndarray, row: int, x: float, v: float, a: float, p_r: float, p_c: float, c: np.ndarray) -> None:
    """One output row (columns 1..): pressures, forces, lifts, flows, Reynolds numbers (4.30), Cd, voids."""
    q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c = flows(p_r, p_c, c)
    v_r, v_c, v_gas = volumes(x, p_c, c)
    mu = c[C.MU]
    pmin = c[C.P_MIN]
    pr, pc = max(p_r, pmin), max(p_c, pmin)
    out[row, 20] = discharge_coefficient(q_vc, pc - pr, rho_c, c, V_C)
    out[row, 21] = discharge_coefficient(q_vr, pr - pc, rho_r, c, V_R)
    out[row, 22] = discharge_coefficient(q_bc, pc - pr, rho_c, c, B_C)
    out[row, 23] = discharge_coefficient(q_br, pr - pc, rho_r, c, B_R)
    out[row, 24] = v_r * (1.0 - void_factor(p_r, c))
    out[row, 25] = v_c * (1.0 - void_factor(p_c, c))
    out[row, 19] = mass(x, p_r, p_c, c)
    out[row, 1] = x
    out[row, 2] = v
    out[row, 3] = a
    out[row, 4] = force(x, v, p_r, p_c, c)
    out[row, 5] = rod_force(x, v, a, p_r, p_c, c)
    out[row, 6] = pr                     # the physical pressures (a state below p_min is a void, see above)
    out[row, 7] = pc
    out[row, 8] = y_c
    out[row, 9] = y_r
    out[row, 10] = q_vc
    out[row, 11] = q_vr
    out[row, 12] = q_bc
    out[row, 13] = q_br
    out[row, 14] = passage_reynolds(q_vc, rho_c, mu, c, V_C)
    out[row, 15] = passage_reynolds(q_vr, rho_r, mu, c, V_R)
    out[row, 16] = passage_reynolds(q_bc, rho_c, mu, c, B_C)
    out[row, 17] = passage_reynolds(q_br, rho_r, mu, c, B_R)
    out[row, 18] = v_gas


# ---------------------------------------------------------------- static state

def charged_mass(c: np.ndarray) -> float:
    """Mixture mass of the charged state: at rest at x = 0, p_r = p_c = p_gas0, V_gas = V_gas0."""
    return mass(0.0, c[C.P_GAS0], c[C.P_GAS0], c)


def static_pressure(c: np.ndarray, x0: float, mass_fn, p_charge: float, p_min: float) -> float:
    """The pressure p of a damper at rest at x0 (all chambers at p) that holds the charged mass.

    *mass_fn(x, p)* is the damper's oil mass at rest at x with every chamber at p, *p_charge* the
    pressure at x = 0. Solved by Brent's method.
    """
    if x0 == 0.0:
        return float(p_charge)
    m = mass_fn(0.0, p_charge)

    def residual(p: float) -> float:
        return mass_fn(x0, p) - m

    lo, hi = p_min * 1.0001, p_charge * 1.5
    while residual(hi) < 0.0:
        hi *= 2.0
        if hi > 1e10:
            raise DamperlabError(f"x0 = {x0:g} m: no static equilibrium below 10 GPa; the damper cannot reach this position")
    if residual(lo) > 0.0:
        raise DamperlabError(f"x0 = {x0:g} m: the static pressure would fall below p_min = {p_min:g} Pa")
    return float(brentq(residual, lo, hi, xtol=1e-9, rtol=1e-14))


def initial_state(const: Constants, x0: float) -> tuple[float, float]:
    """Static equilibrium at rest at position x0 holding the charged state's mixture mass.

    At rest no flow passes, so p_r = p_c = p, and p solves
    rho(p) (V_0 - V_gas(p) - A_rod x0) = m_charged (Section 4.3 volumes).
    """
    c = const.array
    p = static_pressure(c, x0, lambda x, q: mass(x, q, q, c), c[C.P_GAS0], c[C.P_MIN])
    return p, p


def derived(params, const: Constants) -> dict[str, float]:
    """Values that follow from the parameters (for `params show` and the reports)."""
    c = const.array
    vc, vr = const.block("v_c"), const.block("v_r")
    return {"k_s_c": float(c[C.K_S_C]), "k_s_r": float(c[C.K_S_R]), "A_c": float(c[C.A_C]), "A_rod": float(c[C.A_ROD]),
            "A_r": float(c[C.A_R]), "a_v_c": float(vc[1]), "a_v_r": float(vr[1]), "a_b": float(const.block("b_c")[1]),
            "a_t_b": float(c[C.A_T_B]), "V_gas0": float(c[C.V_GAS0]), "frac_c": float(c[C.FRAC_C]),
            "frac_r": float(c[C.FRAC_R]), "D_v_c": float(c[C.D_V_C]), "D_v_r": float(c[C.D_V_R])}


#: the loss correlations of the piston valves (5.3)/(5.4) and of the bleed (5.5)/(5.6), shared by the types with them
VALVE_C = LossCorrelation("v_c", "valve, compression", "(5.3)", lambda p: p.L_wp / p.D_wp,
                          ("lift", "a_v_c", "frac_c", "D_v_c", "y_c_m"))
VALVE_R = LossCorrelation("v_r", "valve, rebound", "(5.4)", lambda p: p.L_wp / p.D_wp_r,
                          ("lift", "a_v_r", "frac_r", "D_v_r", "y_r_m"))
BLEED_C = LossCorrelation("b_c", "bleed, compression", "(5.5)", lambda p: p.L_b / p.D_b, ("throttle", "a_b", "a_t_b"))
BLEED_R = LossCorrelation("b_r", "bleed, rebound", "(5.6)", lambda p: p.L_b / p.D_b, ("throttle", "a_b", "a_t_b"))


MODEL = DamperModel(
    type=TYPE,
    description="emulsion mono-tube: nitrogen dissolved in the oil, gas chamber without separating piston (thesis)",
    module=__name__,
    states=("p_r", "p_c"),
    state_labels=("rebound chamber pressure", "compression chamber pressure"),
    columns=COLUMNS,
    schema=EMULSION_SCHEMA,
    build_constants=build_constants,
    initial_state=initial_state,
    fit_stages={
        "valve": FitStage({"zeta_v_r": "v_r", "zeta_v_c": "v_c"}, ("n_c", False), 0.15,
                          "piston valves (5.3)-(5.4), bleed closed",
                          correlations={"zeta_v_c": VALVE_C, "zeta_v_r": VALVE_R}),
        "bleed": FitStage({"zeta_b_r": "b_r", "zeta_b_c": "b_c"}, ("n_c", True), 0.3,
                          "bleed (5.5)-(5.6), valves on their correlations",
                          correlations={"zeta_b_c": BLEED_C, "zeta_b_r": BLEED_R}, min_settings=2),
    },
    dt=1e-4,
    figure_panels=(("pressure [MPa]", ("p_r_Pa", "p_c_Pa")), ("shim tip lift [mm]", ("y_c_m", "y_r_m")),
                   ("valve flow [L/min]", ("Q_v_c_m3ps", "Q_v_r_m3ps")), ("bleed flow [L/min]", ("Q_b_c_m3ps", "Q_b_r_m3ps"))),
    derived=derived,
    static_balance="F = -(p - p_0) A_rod + m_t g, p the static pressure holding the charged mass (4.5)",
    passages=PASSAGES,
)
