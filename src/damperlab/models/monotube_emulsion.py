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
- Friction: the thesis' model has F_f = 0 (Section 4.2). Section 7.2 recommends friction; the piston core's
  :func:`~.piston_core.friction` (every type's) adds the Stribeck curve -(F_f + (F_s - F_f) exp(-(v/v_s)^2)) tanh(v / v_f) - c_f v (Coulomb F_f,
  breakaway F_s, Stribeck velocity v_s, viscous c_f; the sign(x_dot) term of (4.2) smoothed over
  v_f = 1 mm/s), parameters in the set.
- Valve law: ``loss_model = "thesis-correlations"`` (default) is (4.37)-(4.41) with (5.3)-(5.4);
  ``"orifice-gap"`` the physically bounded law of :mod:`damperlab.physics.valves.orifice_gap`.
  Every run records the effective discharge coefficient Cd = Q / (a sqrt(2 dp / rho)) of each passage.

Static balance at rest at x0: p_r = p_c = p with rho(p) (V_0 - V_gas(p) - A_rod x0) = the charged mass,
and F = -(p - p_0) A_rod + m_t g by (4.5).
"""
from __future__ import annotations

# numba caches this module's compiled code keyed on this file alone: a change of the passage blocks
# (physics.valves.passage.BLOCK) or of .piston_core needs an edit here (or a clean numba cache) to rebuild it
import sys
from enum import auto

import numba
import numpy as np

from ..params.schemas import EMULSION_SCHEMA
from ..physics._fast import FASTMATH
from ..physics.fluid import chamber_state, mixture_density
from ..physics.valves.passage import discharge_coefficient, passage_flow, passage_reynolds
from .base import Constants, DamperModel, FitStage, Layout
from .piston_core import (
    BLEED_C,
    BLEED_R,
    PC,
    VALVE_C,
    VALVE_R,
    ModelSlots,
    bleed,
    fill_piston,
    friction,
    piston_areas,
    piston_shims,
    piston_valves,
    pressure_force,
    rod_force,
    static_pressure,
)
from .slots import column_slots

TYPE = "monotube-emulsion"
PSI_FLOOR = 1e-9              # lowest void-law state, in units of p_min (see clamp)


class C(ModelSlots):
    """The type's own slots of the constants vector, after the piston core's (private to this model)."""
    V_GAS0 = auto()
    RHO_GAS0 = auto()
    F_M = auto()
    S_GAS0 = auto()
    GAS_K = auto()
    A_T_B = auto()
    N_VOID = auto()


PASSAGES = ("v_c", "v_r", "b_c", "b_r")
LAYOUT = Layout((PC, C), PASSAGES)
V_C, V_R, B_C, B_R = (LAYOUT.block[n] for n in PASSAGES)

COLUMNS = ("t_s", "x_m", "v_mps", "a_mps2", "F_N", "F_rod_N", "p_r_Pa", "p_c_Pa", "y_c_m", "y_r_m",
           "Q_v_c_m3ps", "Q_v_r_m3ps", "Q_b_c_m3ps", "Q_b_r_m3ps", "Re_v_c", "Re_v_r", "Re_b_c", "Re_b_r",
           "V_gas_m3", "m_mix_kg", "Cd_v_c", "Cd_v_r", "Cd_b_c", "Cd_b_r", "V_void_r_m3", "V_void_c_m3")
COL = column_slots(COLUMNS)


def build_constants(p) -> Constants:
    """The constants of an emulsion mono-tube parameter set (Section 4.3 volumes, Table 4.1, (4.41))."""
    c = LAYOUT.new()
    vc, vr = piston_valves(p)
    fill_piston(c, p, vc, vr, p.f_m)
    A_c = c[PC.A_C]
    c[PC.V_0] = A_c * (p.L_0 - p.L_wp)                    # oil + gas volume at x = 0 (incl. V_r_dead)
    c[C.V_GAS0] = A_c * p.L_gas0
    c[C.RHO_GAS0], c[C.F_M] = p.rho_gas0, p.f_m
    c[C.GAS_K] = p.f_m / p.rho_gas0                        # gas specific volume at p_0
    c[C.S_GAS0] = (p.p_gas0 / p.p_0) ** (1.0 / p.kappa)
    # void law exponent: rho = rho(p_min) (psi/p_min)^n with n = p_min / beta(p_min), so that the effective
    # modulus psi/n is continuous at p_min (a kink there costs the integrator an order, and mass)
    c[C.N_VOID] = p.p_min / _chamber(p.p_min, c)[1]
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
    return chamber_state(p, c[PC.INV_P_0], c[PC.NEG_INV_KAPPA], c[PC.INV_KAPPA], c[C.GAS_K], c[PC.LIQ_K],
                         c[PC.BETA_L_M_P0])


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def void_factor(psi: float, c: np.ndarray) -> float:
    """Liquid share 1 - V_void/V of a chamber whose state psi is below p_min: (psi/p_min)^n (1 above p_min)."""
    if psi >= c[PC.P_MIN]:
        return 1.0
    return (max(psi, PSI_FLOOR * c[PC.P_MIN]) / c[PC.P_MIN]) ** c[C.N_VOID]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _flows(p_r: float, p_c: float, c: np.ndarray):
    """Valve and bleed flows of Algorithm 1, lines 9-38, plus the chamber factors :func:`rhs` reuses.

    Returns (Q_v_c, Q_b_c, Q_v_r, Q_b_r, y_c, y_r, rho_r, beta_r, rho_c, beta_c, (p_0/p_c)^(1/kappa),
    1/rho_r, 1/rho_c, 1/p_c); flows are >= 0 and only those of the open direction are non-zero.
    """
    pmin = c[PC.P_MIN]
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
        y_c = dp * c[PC.Y_DP_C]                           # (B.6)
        q_vc = passage_flow(dp, rho_c, spec_c, c, V_C)[0]
        if open_bleed:
            q_bc = passage_flow(dp, rho_c, spec_c, c, B_C)[0]
    elif pr > pc:                                       # rebound stroke, lines 22-34
        dp = pr - pc
        y_r = dp * c[PC.Y_DP_R]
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
    return c[C.V_GAS0] * (c[PC.P_GAS0] / max(p_c, c[PC.P_MIN])) ** (1.0 / c[PC.KAPPA])


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def volumes(x: float, p_c: float, c: np.ndarray) -> tuple[float, float, float]:
    """(V_r, V_c, V_gas): V_r = A_r x + V_r_dead, (4.18) and (4.20)."""
    v_r = c[PC.A_R] * x + c[PC.V_R_DEAD]
    v_gas = gas_volume(p_c, c)
    return v_r, c[PC.V_0] - v_r - v_gas - c[PC.A_ROD] * x, v_gas


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rhs(x: float, v: float, p_r: float, p_c: float, c: np.ndarray) -> tuple[float, float]:
    """Time derivatives (dp_r/dt, dp_c/dt): Algorithm 1 of Appendix C, (4.10), (4.22), (4.23)."""
    (q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c,
     inv_s_c, spec_r, spec_c, inv_pc) = _flows(p_r, p_c, c)
    q_rc = q_vr + q_br                                  # (4.28)
    q_cr = q_vc + q_bc
    mdot_c = rho_r * q_rc - rho_c * q_cr                # (4.10)
    mdot_r = -mdot_c
    v_r = c[PC.A_R] * x + c[PC.V_R_DEAD]
    v_gas = c[C.V_GAS0] * c[C.S_GAS0] * inv_s_c         # (4.20), (p_gas0/p_c)^(1/kappa) = s_gas0 / s_c
    v_c = c[PC.V_0] - v_r - v_gas - c[PC.A_ROD] * x       # (4.18)
    dp_r = beta_r / v_r * (mdot_r * spec_r - c[PC.A_R] * v)                        # (4.22)
    # (4.23) written as beta_c [mdot_c/rho_c + A_c v] / (V_c + beta_c V_gas / (kappa p_c)); inv_pc is
    # 1/max(p_c, p_min), the pressure the chamber properties were evaluated at
    dp_c = beta_c * (mdot_c * spec_c + c[PC.A_C] * v) / (v_c + beta_c * v_gas * c[PC.INV_KAPPA] * inv_pc)
    return dp_r, dp_c


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def force(x: float, v: float, p_r: float, p_c: float, c: np.ndarray) -> float:
    """Measured force (4.2)/(4.5) including the optional friction of Section 7.2."""
    return pressure_force(p_r, p_c, c) + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def clamp(p_r: float, p_c: float, c: np.ndarray) -> tuple[float, float, int]:
    """Report a chamber below p_min (a void is open); which = 1 (rebound) or 2 (compression), 0 none.

    Nothing is held: the mass-conserving void model (module docstring) carries the state below p_min. Only
    a state a far too coarse step drove below PSI_FLOOR p_min (a void of all but 1e-9 of the chamber; never
    in a resolved run) is held there, so that such a run stays finite and is refused by its result.
    """
    pmin = c[PC.P_MIN]
    if p_r < pmin or p_c < pmin:
        floor = PSI_FLOOR * pmin
        return max(p_r, floor), max(p_c, floor), 1 if p_r < pmin else 2
    return p_r, p_c, 0


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def mass(x: float, p_r: float, p_c: float, c: np.ndarray) -> float:
    """Mixture mass in the two chambers, rho_r V_r + rho_c V_c: conserved by (4.7)-(4.10)."""
    v_r, v_c, _ = volumes(x, p_c, c)
    pmin = c[PC.P_MIN]
    rho_r = mixture_density(max(p_r, pmin), c[PC.RHO_L0], c[PC.BETA_L], c[C.RHO_GAS0], c[C.F_M], c[PC.KAPPA],
                            c[PC.P_0]) * void_factor(p_r, c)
    rho_c = mixture_density(max(p_c, pmin), c[PC.RHO_L0], c[PC.BETA_L], c[C.RHO_GAS0], c[C.F_M], c[PC.KAPPA],
                            c[PC.P_0]) * void_factor(p_c, c)
    return rho_r * v_r + rho_c * v_c


@numba.njit(cache=True, error_model="numpy")
def record(out: np.ndarray, row: int, x: float, v: float, a: float, p_r: float, p_c: float, c: np.ndarray) -> None:
    """One output row (columns 1..): pressures, forces, lifts, flows, Reynolds numbers (4.30), Cd, voids."""
    (q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, rho_c, beta_c,
     inv_s_c, _, _, _) = _flows(p_r, p_c, c)
    # the volumes as rhs takes them: (p_gas0/p_c)^(1/kappa) = s_gas0 / s_c from the chamber state, no second power
    v_r = c[PC.A_R] * x + c[PC.V_R_DEAD]
    v_gas = c[C.V_GAS0] * c[C.S_GAS0] * inv_s_c                         # (4.20)
    v_c = c[PC.V_0] - v_r - v_gas - c[PC.A_ROD] * x                        # (4.18)
    mu = c[PC.MU]
    pmin = c[PC.P_MIN]
    pr, pc = max(p_r, pmin), max(p_c, pmin)
    out[row, COL.Cd_v_c] = discharge_coefficient(q_vc, pc - pr, rho_c, c, V_C)
    out[row, COL.Cd_v_r] = discharge_coefficient(q_vr, pr - pc, rho_r, c, V_R)
    out[row, COL.Cd_b_c] = discharge_coefficient(q_bc, pc - pr, rho_c, c, B_C)
    out[row, COL.Cd_b_r] = discharge_coefficient(q_br, pr - pc, rho_r, c, B_R)
    out[row, COL.V_void_r_m3] = v_r * (1.0 - void_factor(p_r, c))
    out[row, COL.V_void_c_m3] = v_c * (1.0 - void_factor(p_c, c))
    # rho_r V_r + rho_c V_c, the densities of _flows (void factor included): :func:`mass` with the chamber
    # state's form of (A.12), equal to its mixture_density to round-off (tests/test_model_emulsion...)
    out[row, COL.m_mix_kg] = rho_r * v_r + rho_c * v_c
    out[row, COL.x_m] = x
    out[row, COL.v_mps] = v
    out[row, COL.a_mps2] = a
    out[row, COL.F_N] = force(x, v, p_r, p_c, c)
    out[row, COL.F_rod_N] = rod_force(x, v, a, p_r, p_c, c)
    out[row, COL.p_r_Pa] = pr                     # the physical pressures (a state below p_min is a void, see above)
    out[row, COL.p_c_Pa] = pc
    out[row, COL.y_c_m] = y_c
    out[row, COL.y_r_m] = y_r
    out[row, COL.Q_v_c_m3ps] = q_vc
    out[row, COL.Q_v_r_m3ps] = q_vr
    out[row, COL.Q_b_c_m3ps] = q_bc
    out[row, COL.Q_b_r_m3ps] = q_br
    out[row, COL.Re_v_c] = passage_reynolds(q_vc, rho_c, mu, c, V_C)
    out[row, COL.Re_v_r] = passage_reynolds(q_vr, rho_r, mu, c, V_R)
    out[row, COL.Re_b_c] = passage_reynolds(q_bc, rho_c, mu, c, B_C)
    out[row, COL.Re_b_r] = passage_reynolds(q_br, rho_r, mu, c, B_R)
    out[row, COL.V_gas_m3] = v_gas


# ---------------------------------------------------------------- static state

def charged_mass(c: np.ndarray) -> float:
    """Mixture mass of the charged state: at rest at x = 0, p_r = p_c = p_gas0, V_gas = V_gas0."""
    return mass(0.0, c[PC.P_GAS0], c[PC.P_GAS0], c)


def initial_state(const: Constants, x0: float) -> tuple[float, float]:
    """Static equilibrium at rest at position x0 holding the charged state's mixture mass.

    At rest no flow passes, so p_r = p_c = p, and p solves
    rho(p) (V_0 - V_gas(p) - A_rod x0) = m_charged (Section 4.3 volumes).
    """
    c = const.array
    p = static_pressure(c, x0, lambda x, q: mass(x, q, q, c), c[PC.P_GAS0], c[PC.P_MIN])
    return p, p


def derived(params, const: Constants) -> dict[str, float]:
    """Values that follow from the parameters (for `params show` and the reports)."""
    c = const.array
    return {**piston_areas(const), "a_b": float(const.block("b_c")[1]), "a_t_b": float(c[C.A_T_B]),
            "V_gas0": float(c[C.V_GAS0]), **piston_shims(const)}


MODEL = DamperModel(
    type=TYPE,
    description="emulsion mono-tube: nitrogen dissolved in the oil, gas chamber without separating piston (thesis)",
    module=sys.modules[__name__],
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
    void=True,             # cavitation opens a mass-conserving void (see the module docstring), it does not clamp
    cd_columns={"Cd_v_c": "compression valve", "Cd_v_r": "rebound valve", "Cd_b_c": "bleed (compression)",
                "Cd_b_r": "bleed (rebound)"},
)
