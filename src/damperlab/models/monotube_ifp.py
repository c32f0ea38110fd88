"""``monotube-ifp``: a mono-tube with a free floating piston between the oil and the gas (Section 2.1.1).

The thesis' mono-tube (Sections 4.2-4.6) with the nitrogen kept out of the oil by a separating piston
of mass m_fp and seal friction F_fp (Section 7.2 names this type). States (p_r, p_c, s, w): the rebound
and compression chamber pressures, the floating piston's displacement s towards the gas and its
speed w = ds/dt. The oil holds no gas (f_m = 0), so both chambers follow the liquid law (A.5) and the
bulk modulus (A.3) with (A.16) at f_m = 0.

- Rebound chamber: (4.22) unchanged, V_r = A_r x + V_r_dead.
- Compression chamber: V_c = V_0 - V_r - A_rod x - A_c (L_gas0 - s), V_0 = A_c (L_0 - L_wp - L_fp);
  dV_c/dt = -A_c v + A_c w, so dp_c/dt = beta_c / V_c (mdot_c / rho_c + A_c v - A_c w), the form of (4.22).
- Gas: p_gas = p_gas0 (L_gas0 / (L_gas0 - s))^kappa, the polytropic law of (4.20) for the gas column.
- Floating piston: m_fp dw/dt = A_c (p_c - p_gas) - F_fp tanh(w / w_f) (its O-ring's Coulomb friction,
  smoothed over w_f = 10 mm/s so that the seal stays stable at the model's step).
- Force at the tube end (the load cell): the body, the oil and the floating piston together receive
  -(p_c A_c - p_r A_r) from the main piston and accelerate the floating piston, so
  F = p_r A_r - p_c A_c + p_0 A_rod + m_t g + m_fp dw/dt  (+ the rod friction of Section 7.2),
  which is (4.5) plus the floating piston's inertia (equal to -p_gas A_c + its seal force on the tube).

With m_fp -> 0 and F_fp = 0 the gas pressure equals p_c and the model is the emulsion mono-tube with
f_v = 0 (tested: within 1 % NRMS). Static balance at rest: p_r = p_c = p_gas = p holding the charged
oil mass, F = -(p - p_0) A_rod + m_t g.
"""
from __future__ import annotations

# numba caches this module's compiled code keyed on this file alone: a change of the passage blocks
# (physics.valves.passage.BLOCK, 13 floats since issue 11's crossover) needs an edit here to rebuild it
import math
from enum import auto

import numba
import numpy as np

from ..params.schemas import IFP_SCHEMA
from ..physics._fast import FASTMATH
from ..physics.fluid import chamber_state
from ..physics.valves.passage import passage_flow, passage_reynolds
from .base import Constants, DamperModel, FitStage, Layout
from .monotube_emulsion import BLEED_C, BLEED_R, VALVE_C, VALVE_R, bleed, piston_valves, static_pressure
from .slots import Slots, passage_offsets

TYPE = "monotube-ifp"
FRICTION_V_SMOOTH = 1e-3      # m/s, rod friction smoothing (as the emulsion model)
FP_V_SMOOTH = 1e-2            # m/s, floating-piston seal friction smoothing


class C(Slots):
    A_R = auto()
    A_C = auto()
    A_ROD = auto()
    V_0 = auto()
    V_R_DEAD = auto()
    L_GAS0 = auto()
    P_GAS0 = auto()
    KAPPA = auto()
    P_0 = auto()
    MU = auto()
    G = auto()
    M_T = auto()
    M_WP = auto()
    M_FP = auto()
    F_FP = auto()
    P_MIN = auto()
    F_F = auto()
    RHO_L0 = auto()
    BETA_L = auto()
    INV_P_0 = auto()
    NEG_INV_KAPPA = auto()
    INV_KAPPA = auto()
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


PASSAGES = ("v_c", "v_r", "b_c", "b_r")
_OFF = passage_offsets(C, PASSAGES)
V_C, V_R, B_C, B_R = _OFF["v_c"], _OFF["v_r"], _OFF["b_c"], _OFF["b_r"]
LAYOUT = Layout(C, PASSAGES)

COLUMNS = ("t_s", "x_m", "v_mps", "a_mps2", "F_N", "F_rod_N", "p_r_Pa", "p_c_Pa", "s_fp_m", "w_fp_mps", "p_gas_Pa",
           "y_c_m", "y_r_m", "Q_v_c_m3ps", "Q_v_r_m3ps", "Q_b_c_m3ps", "Q_b_r_m3ps", "Re_v_c", "Re_v_r", "Re_b_c",
           "Re_b_r", "V_gas_m3", "m_oil_kg")

def build_constants(p) -> Constants:
    c = LAYOUT.new()
    A_c = math.pi * p.D_c ** 2 / 4.0
    A_rod = math.pi * p.D_rod ** 2 / 4.0
    c[C.A_C], c[C.A_ROD], c[C.A_R] = A_c, A_rod, A_c - A_rod
    c[C.V_0] = A_c * (p.L_0 - p.L_wp - p.L_fp)
    c[C.V_R_DEAD], c[C.L_GAS0], c[C.P_GAS0], c[C.KAPPA], c[C.P_0] = p.V_r_dead, p.L_gas0, p.p_gas0, p.kappa, p.p_0
    c[C.MU], c[C.G], c[C.M_T], c[C.M_WP], c[C.M_FP], c[C.F_FP] = p.mu, p.g, p.m_t, p.m_wp, p.m_fp, p.F_fp
    c[C.P_MIN], c[C.F_F], c[C.RHO_L0], c[C.BETA_L] = p.p_min, p.F_f, p.rho_l0, p.beta_l
    c[C.INV_P_0], c[C.NEG_INV_KAPPA], c[C.INV_KAPPA] = 1.0 / p.p_0, -1.0 / p.kappa, 1.0 / p.kappa
    c[C.LIQ_K] = p.beta_l / p.rho_l0                      # no gas in the oil: f_m = 0 in (A.12)
    c[C.BETA_L_M_P0] = p.beta_l - p.p_0
    vc, vr = piston_valves(p)
    c[C.K_S_C], c[C.K_S_R] = vc.k_s, vr.k_s
    c[C.Y_DP_C], c[C.Y_DP_R] = vc.a_v / vc.k_s, vr.a_v / vr.k_s
    c[C.FRAC_C], c[C.FRAC_R], c[C.D_V_C], c[C.D_V_R] = vc.frac, vr.frac, p.D_v_c, p.D_v_r
    bc, br = bleed(p, "compression"), bleed(p, "rebound")
    c[C.A_T_B] = bc.throttle_area
    const = Constants(MODEL, c, LAYOUT)
    for name, comp in (("v_c", vc), ("v_r", vr), ("b_c", bc), ("b_r", br)):
        const.set_block(name, comp.block(p.mu))
    return const


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _oil(p: float, c: np.ndarray) -> tuple[float, float, float, float, float]:
    """(rho, beta, -, 1/rho, 1/p) of gas-free oil at p: (A.5), (A.16) with f_m = 0."""
    return chamber_state(p, c[C.INV_P_0], c[C.NEG_INV_KAPPA], c[C.INV_KAPPA], 0.0, c[C.LIQ_K], c[C.BETA_L_M_P0])


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def gas_pressure(s: float, c: np.ndarray) -> float:
    """p_gas = p_gas0 (L_gas0 / (L_gas0 - s))^kappa, the polytropic gas column (4.20)."""
    return c[C.P_GAS0] * (c[C.L_GAS0] / (c[C.L_GAS0] - s)) ** c[C.KAPPA]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _flows(p_r: float, p_c: float, c: np.ndarray):
    pr = max(p_r, c[C.P_MIN])
    pc = max(p_c, c[C.P_MIN])
    rho_r, beta_r, _, spec_r, _ = _oil(pr, c)
    rho_c, beta_c, _, spec_c, _ = _oil(pc, c)
    q_vc = q_bc = q_vr = q_br = y_c = y_r = 0.0
    if pc > pr:
        dp = pc - pr
        y_c = dp * c[C.Y_DP_C]
        q_vc = passage_flow(dp, rho_c, spec_c, c, V_C)[0]
        q_bc = passage_flow(dp, rho_c, spec_c, c, B_C)[0]
    elif pr > pc:
        dp = pr - pc
        y_r = dp * c[C.Y_DP_R]
        q_vr = passage_flow(dp, rho_r, spec_r, c, V_R)[0]
        q_br = passage_flow(dp, rho_r, spec_r, c, B_R)[0]
    return q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, spec_r, rho_c, beta_c, spec_c


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _piston_accel(p_c: float, s: float, w: float, c: np.ndarray) -> float:
    """dw/dt of the floating piston: A_c (p_c - p_gas) minus its smoothed seal friction, over m_fp."""
    fr = c[C.F_FP] * math.tanh(w / FP_V_SMOOTH) if c[C.F_FP] > 0.0 else 0.0
    return (c[C.A_C] * (max(p_c, c[C.P_MIN]) - gas_pressure(s, c)) - fr) / c[C.M_FP]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rhs(x: float, v: float, p_r: float, p_c: float, s: float, w: float, c: np.ndarray):
    """(dp_r/dt, dp_c/dt, ds/dt, dw/dt): (4.22) for both chambers, the floating piston's motion."""
    q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, spec_r, rho_c, beta_c, spec_c = _flows(p_r, p_c, c)
    mdot_c = rho_r * (q_vr + q_br) - rho_c * (q_vc + q_bc)          # (4.10)
    v_r = c[C.A_R] * x + c[C.V_R_DEAD]
    v_c = c[C.V_0] - v_r - c[C.A_ROD] * x - c[C.A_C] * (c[C.L_GAS0] - s)
    dp_r = beta_r / v_r * (-mdot_c * spec_r - c[C.A_R] * v)
    dp_c = beta_c / v_c * (mdot_c * spec_c + c[C.A_C] * v - c[C.A_C] * w)
    return dp_r, dp_c, w, _piston_accel(p_c, s, w, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def friction(v: float, c: np.ndarray) -> float:
    if c[C.F_F] == 0.0:
        return 0.0
    return -c[C.F_F] * math.tanh(v / FRICTION_V_SMOOTH)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def force(x: float, v: float, p_r: float, p_c: float, s: float, w: float, c: np.ndarray) -> float:
    """(4.5) plus the floating piston's inertia m_fp dw/dt (module docstring) and the rod friction."""
    return (p_r * c[C.A_R] - p_c * c[C.A_C] + c[C.P_0] * c[C.A_ROD] + c[C.M_T] * c[C.G]
            + c[C.M_FP] * _piston_accel(p_c, s, w, c) + friction(v, c))


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rod_force(x: float, v: float, a: float, p_r: float, p_c: float, s: float, w: float, c: np.ndarray) -> float:
    return (p_r * c[C.A_R] + c[C.P_0] * c[C.A_ROD] - c[C.M_WP] * (a + c[C.G]) - p_c * c[C.A_C]) + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def clamp(p_r: float, p_c: float, s: float, w: float, c: np.ndarray):
    pmin = c[C.P_MIN]
    if p_r < pmin or p_c < pmin:
        return max(p_r, pmin), max(p_c, pmin), s, w, 1 if p_r < pmin else 2
    return p_r, p_c, s, w, 0


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def mass(x: float, p_r: float, p_c: float, s: float, w: float, c: np.ndarray) -> float:
    """Oil mass in both chambers, rho_r V_r + rho_c V_c, with the liquid density (A.5)."""
    v_r = c[C.A_R] * x + c[C.V_R_DEAD]
    v_c = c[C.V_0] - v_r - c[C.A_ROD] * x - c[C.A_C] * (c[C.L_GAS0] - s)
    rho_r = c[C.RHO_L0] * (1.0 + (max(p_r, c[C.P_MIN]) - c[C.P_0]) / c[C.BETA_L])
    rho_c = c[C.RHO_L0] * (1.0 + (max(p_c, c[C.P_MIN]) - c[C.P_0]) / c[C.BETA_L])
    return rho_r * v_r + rho_c * v_c


@numba.njit(cache=True, error_model="numpy")
def record(out: np.ndarray, row: int, x: float, v: float, a: float, p_r: float, p_c: float, s: float, w: float,
           c: np.ndarray) -> None:
    q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, spec_r, rho_c, beta_c, spec_c = _flows(p_r, p_c, c)
    mu = c[C.MU]
    out[row, 1] = x
    out[row, 2] = v
    out[row, 3] = a
    out[row, 4] = force(x, v, p_r, p_c, s, w, c)
    out[row, 5] = rod_force(x, v, a, p_r, p_c, s, w, c)
    out[row, 6] = p_r
    out[row, 7] = p_c
    out[row, 8] = s
    out[row, 9] = w
    out[row, 10] = gas_pressure(s, c)
    out[row, 11] = y_c
    out[row, 12] = y_r
    out[row, 13] = q_vc
    out[row, 14] = q_vr
    out[row, 15] = q_bc
    out[row, 16] = q_br
    out[row, 17] = passage_reynolds(q_vc, rho_c, mu, c, V_C)
    out[row, 18] = passage_reynolds(q_vr, rho_r, mu, c, V_R)
    out[row, 19] = passage_reynolds(q_bc, rho_c, mu, c, B_C)
    out[row, 20] = passage_reynolds(q_br, rho_r, mu, c, B_R)
    out[row, 21] = c[C.A_C] * (c[C.L_GAS0] - s)
    out[row, 22] = mass(x, p_r, p_c, s, w, c)


def _s_of(p: float, c: np.ndarray) -> float:
    """Floating-piston displacement at which the gas column is at p (inverse of :func:`gas_pressure`)."""
    return float(c[C.L_GAS0] * (1.0 - (c[C.P_GAS0] / p) ** (1.0 / c[C.KAPPA])))


def initial_state(const: Constants, x0: float) -> tuple[float, float, float, float]:
    """At rest at x0: p_r = p_c = p_gas = p, the floating piston where the gas is at p, the charged oil mass."""
    c = const.array
    p = static_pressure(c, x0, lambda x, q: mass(x, q, q, _s_of(q, c), 0.0, c), c[C.P_GAS0], c[C.P_MIN])
    return p, p, _s_of(p, c), 0.0


def derived(params, const: Constants) -> dict[str, float]:
    c = const.array
    return {"k_s_c": float(c[C.K_S_C]), "k_s_r": float(c[C.K_S_R]), "A_c": float(c[C.A_C]), "A_rod": float(c[C.A_ROD]),
            "A_r": float(c[C.A_R]), "a_v_c": float(const.block("v_c")[1]), "a_v_r": float(const.block("v_r")[1]),
            "a_b": float(const.block("b_c")[1]), "a_t_b": float(c[C.A_T_B]), "V_gas0": float(c[C.A_C] * c[C.L_GAS0]),
            "frac_c": float(c[C.FRAC_C]), "frac_r": float(c[C.FRAC_R]), "D_v_c": float(c[C.D_V_C]),
            "D_v_r": float(c[C.D_V_R])}


MODEL = DamperModel(
    type=TYPE,
    description="mono-tube with a free floating piston (mass, seal friction) between gas-free oil and the gas",
    module=__name__,
    states=("p_r", "p_c", "s_fp", "w_fp"),
    state_labels=("rebound chamber pressure", "compression chamber pressure", "floating piston displacement",
                  "floating piston speed"),
    state_units=("Pa", "Pa", "m", "mps"),
    state_atol=(100.0, 100.0, 1e-8, 1e-5),
    state_scale=(1e4, 1e4, 1e-4, 1e-3),
    state_positive=(True, True, False, False),
    columns=COLUMNS,
    schema=IFP_SCHEMA,
    build_constants=build_constants,
    initial_state=initial_state,
    fit_stages={
        "valve": FitStage({"zeta_v_r": "v_r", "zeta_v_c": "v_c"}, ("n_c", False), 0.15, "piston valves, bleed closed",
                          correlations={"zeta_v_c": VALVE_C, "zeta_v_r": VALVE_R}),
        "bleed": FitStage({"zeta_b_r": "b_r", "zeta_b_c": "b_c"}, ("n_c", True), 0.3, "bleed, valves on their laws",
                          correlations={"zeta_b_c": BLEED_C, "zeta_b_r": BLEED_R}, min_settings=2),
    },
    dt=2e-5,
    figure_panels=(("pressure [MPa]", ("p_r_Pa", "p_c_Pa", "p_gas_Pa")),
                   ("floating piston [mm]", ("s_fp_m",)),
                   ("shim lift [mm]", ("y_c_m", "y_r_m")),
                   ("valve flow [L/min]", ("Q_v_c_m3ps", "Q_v_r_m3ps", "Q_b_c_m3ps", "Q_b_r_m3ps"))),
    derived=derived,
    static_balance="F = -(p - p_0) A_rod + m_t g with p_r = p_c = p_gas = p (the floating piston at rest)",
    passages=PASSAGES,
)
