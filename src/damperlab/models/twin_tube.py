"""``twin-tube``: the dual-tube damper of Section 2.1.2: inner tube, base valve, outer reservoir with oil and gas.

States (p_r, p_c, p_res): the rebound and compression chamber pressures of the inner tube and the
reservoir's pressure (its oil and its gas touch, so they share it). The inner tube is full of
gas-free oil; the reservoir (the annulus between the tubes) holds V_res of oil and gas, the gas
charged to p_gas0 at full extension (an "open" twin-tube has p_gas0 = p_0, a pressurised one more).

Passages (Section 2.1.2): the piston's shim-stack valves v_c, v_r (4.37)-(4.41) and bleed needle
b_c, b_r (4.34)-(4.36), as in the mono-tube; the base valve between the compression chamber and the
reservoir: a compression shim stack bv_c (4.37)-(4.41) and an intake check valve chk_r (a light plate
with an opening pressure, :class:`~damperlab.physics.valves.CheckValve`).

- Rebound chamber: (4.22), V_r = A_r x + V_r_dead.
- Compression chamber: V_c = V_0 - V_r - A_rod x, V_0 = A_c (L_0 - L_wp); mdot_c collects the piston
  and base-valve flows (4.10); dp_c/dt = beta_c / V_c (mdot_c / rho_c + A_c v).
- Reservoir: V_gas = V_gas0 (p_gas0 / p_res)^(1/kappa) (4.20), V_oil = V_res - V_gas; with the oil's
  rho' = rho / beta p' and V_oil' = -V_gas' = V_gas / (kappa p) p', the mass balance gives
  dp_res/dt = (mdot_res / rho_res) / (V_oil / beta_res + V_gas / (kappa p_res)).
- Force at the body (the load cell): the base valve is inside the body, so the body receives only the
  main piston's reaction: F = p_r A_r - p_c A_c + p_0 A_rod + m_t g (4.5), as the mono-tube.

In compression the rod's volume A_rod v leaves through the base valve into the reservoir; in rebound it
returns through the intake check valve, which refills the compression chamber: p_c stays near
p_res - dp_open - (its flow loss), far above the vapour limit on sound settings: that is what the base
valve is for. Static balance at rest: p_r = p_c = p_res = p holding the charged oil mass,
F = -(p - p_0) A_rod + m_t g.
"""
from __future__ import annotations

# numba caches this module's compiled code keyed on this file alone: a change of the passage blocks
# (physics.valves.passage.BLOCK, 13 floats since issue 11's crossover) needs an edit here to rebuild it
import math
from enum import auto

import numba
import numpy as np

from ..params.schemas import TWIN_TUBE_SCHEMA
from ..physics._fast import FASTMATH
from ..physics.fluid import chamber_state
from ..physics.valves import CheckValve, ShimStackValve
from ..physics.valves.passage import passage_flow, passage_reynolds
from .base import Constants, DamperModel, FitStage, Layout, LossCorrelation
from .monotube_emulsion import BLEED_C, BLEED_R, VALVE_R, bleed, piston_valves, static_pressure
from .slots import Slots, passage_offsets

TYPE = "twin-tube"
FRICTION_V_SMOOTH = 1e-3


class C(Slots):
    A_R = auto()
    A_C = auto()
    A_ROD = auto()
    V_0 = auto()
    V_R_DEAD = auto()
    V_RES = auto()
    V_GAS0 = auto()
    P_GAS0 = auto()
    KAPPA = auto()
    P_0 = auto()
    MU = auto()
    G = auto()
    M_T = auto()
    M_WP = auto()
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
    Y_DP_BV = auto()
    K_S_C = auto()
    K_S_R = auto()
    A_T_B = auto()
    FRAC_C = auto()
    FRAC_R = auto()
    D_V_C = auto()
    D_V_R = auto()
    DP_OPEN_CHK = auto()


PASSAGES = ("v_c", "v_r", "b_c", "b_r", "bv_c", "chk_r")
_OFF = passage_offsets(C, PASSAGES)
V_C, V_R, B_C, B_R, BV_C, CHK_R = (_OFF[n] for n in PASSAGES)
LAYOUT = Layout(C, PASSAGES)

COLUMNS = ("t_s", "x_m", "v_mps", "a_mps2", "F_N", "F_rod_N", "p_r_Pa", "p_c_Pa", "p_res_Pa", "y_c_m", "y_r_m",
           "y_bv_m", "y_chk_m", "Q_v_c_m3ps", "Q_v_r_m3ps", "Q_b_c_m3ps", "Q_b_r_m3ps", "Q_bv_c_m3ps", "Q_chk_r_m3ps",
           "Re_v_c", "Re_v_r", "Re_b_c", "Re_b_r", "Re_bv_c", "Re_chk_r", "V_gas_m3", "m_oil_kg")

def base_valves(p) -> tuple[ShimStackValve, CheckValve]:
    """The base valve's compression stack and intake check valve."""
    bv = ShimStackValve(p.n_bv, p.D_bv, p.L_bv, p.D_v_bv, 1.0, p.k_s_bv, p.k_bv, p.C1_bv, p.C2_bv)
    chk = CheckValve(p.n_chk, p.D_chk, p.L_bv, p.D_seat_chk, p.k_chk, p.dp_open_chk, p.y_max_chk)
    return bv, chk


def build_constants(p) -> Constants:
    c = LAYOUT.new()
    A_c = math.pi * p.D_c ** 2 / 4.0
    A_rod = math.pi * p.D_rod ** 2 / 4.0
    c[C.A_C], c[C.A_ROD], c[C.A_R] = A_c, A_rod, A_c - A_rod
    c[C.V_0] = A_c * (p.L_0 - p.L_wp)
    c[C.V_R_DEAD], c[C.V_RES], c[C.V_GAS0], c[C.P_GAS0] = p.V_r_dead, p.V_res, p.V_gas0, p.p_gas0
    c[C.KAPPA], c[C.P_0], c[C.MU], c[C.G], c[C.M_T], c[C.M_WP] = p.kappa, p.p_0, p.mu, p.g, p.m_t, p.m_wp
    c[C.P_MIN], c[C.F_F], c[C.RHO_L0], c[C.BETA_L] = p.p_min, p.F_f, p.rho_l0, p.beta_l
    c[C.INV_P_0], c[C.NEG_INV_KAPPA], c[C.INV_KAPPA] = 1.0 / p.p_0, -1.0 / p.kappa, 1.0 / p.kappa
    c[C.LIQ_K] = p.beta_l / p.rho_l0
    c[C.BETA_L_M_P0] = p.beta_l - p.p_0
    vc, vr = piston_valves(p)
    bv, chk = base_valves(p)
    c[C.K_S_C], c[C.K_S_R] = vc.k_s, vr.k_s
    c[C.Y_DP_C], c[C.Y_DP_R], c[C.Y_DP_BV] = vc.a_v / vc.k_s, vr.a_v / vr.k_s, bv.a_v / bv.k_s
    c[C.FRAC_C], c[C.FRAC_R], c[C.D_V_C], c[C.D_V_R] = vc.frac, vr.frac, p.D_v_c, p.D_v_r
    c[C.DP_OPEN_CHK] = p.dp_open_chk
    bc, br = bleed(p, "compression"), bleed(p, "rebound")
    c[C.A_T_B] = bc.throttle_area
    const = Constants(MODEL, c, LAYOUT)
    for name, comp in (("v_c", vc), ("v_r", vr), ("b_c", bc), ("b_r", br), ("bv_c", bv), ("chk_r", chk)):
        const.set_block(name, comp.block(p.mu))
    return const


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _oil(p: float, c: np.ndarray) -> tuple[float, float, float, float, float]:
    return chamber_state(p, c[C.INV_P_0], c[C.NEG_INV_KAPPA], c[C.INV_KAPPA], 0.0, c[C.LIQ_K], c[C.BETA_L_M_P0])


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _flows(p_r: float, p_c: float, p_res: float, c: np.ndarray):
    pmin = c[C.P_MIN]
    pr, pc, pq = max(p_r, pmin), max(p_c, pmin), max(p_res, pmin)
    rho_r, beta_r, _, spec_r, _ = _oil(pr, c)
    rho_c, beta_c, _, spec_c, _ = _oil(pc, c)
    rho_q, beta_q, _, spec_q, _ = _oil(pq, c)
    q_vc = q_bc = q_vr = q_br = y_c = y_r = q_bv = q_chk = y_bv = y_chk = 0.0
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
    if pc > pq:                                   # base valve, compression: chamber -> reservoir
        dp = pc - pq
        y_bv = dp * c[C.Y_DP_BV]
        q_bv = passage_flow(dp, rho_c, spec_c, c, BV_C)[0]
    elif pq > pc:                                 # intake: reservoir -> chamber through the check valve
        q_chk, y_chk = passage_flow(pq - pc, rho_q, spec_q, c, CHK_R)
    return (q_vc, q_bc, q_vr, q_br, q_bv, q_chk, y_c, y_r, y_bv, y_chk, rho_r, beta_r, spec_r, rho_c, beta_c, spec_c,
            rho_q, beta_q, spec_q)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def gas_volume(p_res: float, c: np.ndarray) -> float:
    """Reservoir gas volume, (4.20)."""
    return c[C.V_GAS0] * (c[C.P_GAS0] / max(p_res, c[C.P_MIN])) ** c[C.INV_KAPPA]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rhs(x: float, v: float, p_r: float, p_c: float, p_res: float, c: np.ndarray):
    """(dp_r/dt, dp_c/dt, dp_res/dt): see the module docstring."""
    (q_vc, q_bc, q_vr, q_br, q_bv, q_chk, y_c, y_r, y_bv, y_chk, rho_r, beta_r, spec_r, rho_c, beta_c, spec_c,
     rho_q, beta_q, spec_q) = _flows(p_r, p_c, p_res, c)
    m_piston = rho_r * (q_vr + q_br) - rho_c * (q_vc + q_bc)     # into the compression chamber through the piston
    m_base = rho_q * q_chk - rho_c * q_bv                         # into it through the base valve
    v_r = c[C.A_R] * x + c[C.V_R_DEAD]
    v_c = c[C.V_0] - v_r - c[C.A_ROD] * x
    dp_r = beta_r / v_r * (-m_piston * spec_r - c[C.A_R] * v)
    dp_c = beta_c / v_c * ((m_piston + m_base) * spec_c + c[C.A_C] * v)
    pq = max(p_res, c[C.P_MIN])
    v_gas = gas_volume(pq, c)
    dp_q = -m_base * spec_q / ((c[C.V_RES] - v_gas) / beta_q + v_gas * c[C.INV_KAPPA] / pq)
    return dp_r, dp_c, dp_q


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def friction(v: float, c: np.ndarray) -> float:
    if c[C.F_F] == 0.0:
        return 0.0
    return -c[C.F_F] * math.tanh(v / FRICTION_V_SMOOTH)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def force(x: float, v: float, p_r: float, p_c: float, p_res: float, c: np.ndarray) -> float:
    """(4.5): the body receives the main piston's reaction only; plus the rod friction of Section 7.2."""
    return p_r * c[C.A_R] - p_c * c[C.A_C] + c[C.P_0] * c[C.A_ROD] + c[C.M_T] * c[C.G] + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rod_force(x: float, v: float, a: float, p_r: float, p_c: float, p_res: float, c: np.ndarray) -> float:
    return (p_r * c[C.A_R] + c[C.P_0] * c[C.A_ROD] - c[C.M_WP] * (a + c[C.G]) - p_c * c[C.A_C]) + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def clamp(p_r: float, p_c: float, p_res: float, c: np.ndarray):
    pmin = c[C.P_MIN]
    if p_r < pmin or p_c < pmin or p_res < pmin:
        which = 1 if p_r < pmin else (2 if p_c < pmin else 3)
        return max(p_r, pmin), max(p_c, pmin), max(p_res, pmin), which
    return p_r, p_c, p_res, 0


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def mass(x: float, p_r: float, p_c: float, p_res: float, c: np.ndarray) -> float:
    """Oil mass in the inner tube and the reservoir, (A.5) in each volume."""
    pmin = c[C.P_MIN]
    v_r = c[C.A_R] * x + c[C.V_R_DEAD]
    v_c = c[C.V_0] - v_r - c[C.A_ROD] * x
    v_oil = c[C.V_RES] - gas_volume(p_res, c)
    rho0, p0, b = c[C.RHO_L0], c[C.P_0], c[C.BETA_L]
    return (rho0 * (1.0 + (max(p_r, pmin) - p0) / b) * v_r + rho0 * (1.0 + (max(p_c, pmin) - p0) / b) * v_c
            + rho0 * (1.0 + (max(p_res, pmin) - p0) / b) * v_oil)


@numba.njit(cache=True, error_model="numpy")
def record(out: np.ndarray, row: int, x: float, v: float, a: float, p_r: float, p_c: float, p_res: float,
           c: np.ndarray) -> None:
    (q_vc, q_bc, q_vr, q_br, q_bv, q_chk, y_c, y_r, y_bv, y_chk, rho_r, beta_r, spec_r, rho_c, beta_c, spec_c,
     rho_q, beta_q, spec_q) = _flows(p_r, p_c, p_res, c)
    mu = c[C.MU]
    out[row, 1] = x
    out[row, 2] = v
    out[row, 3] = a
    out[row, 4] = force(x, v, p_r, p_c, p_res, c)
    out[row, 5] = rod_force(x, v, a, p_r, p_c, p_res, c)
    out[row, 6] = p_r
    out[row, 7] = p_c
    out[row, 8] = p_res
    out[row, 9] = y_c
    out[row, 10] = y_r
    out[row, 11] = y_bv
    out[row, 12] = y_chk
    out[row, 13] = q_vc
    out[row, 14] = q_vr
    out[row, 15] = q_bc
    out[row, 16] = q_br
    out[row, 17] = q_bv
    out[row, 18] = q_chk
    out[row, 19] = passage_reynolds(q_vc, rho_c, mu, c, V_C)
    out[row, 20] = passage_reynolds(q_vr, rho_r, mu, c, V_R)
    out[row, 21] = passage_reynolds(q_bc, rho_c, mu, c, B_C)
    out[row, 22] = passage_reynolds(q_br, rho_r, mu, c, B_R)
    out[row, 23] = passage_reynolds(q_bv, rho_c, mu, c, BV_C)
    out[row, 24] = passage_reynolds(q_chk, rho_q, mu, c, CHK_R)
    out[row, 25] = gas_volume(p_res, c)
    out[row, 26] = mass(x, p_r, p_c, p_res, c)


def initial_state(const: Constants, x0: float) -> tuple[float, float, float]:
    """At rest at x0: all three pressures equal, holding the charged oil mass."""
    c = const.array
    p = static_pressure(c, x0, lambda x, q: mass(x, q, q, q, c), c[C.P_GAS0], c[C.P_MIN])
    return p, p, p


def derived(params, const: Constants) -> dict[str, float]:
    c = const.array
    return {"k_s_c": float(c[C.K_S_C]), "k_s_r": float(c[C.K_S_R]), "A_c": float(c[C.A_C]), "A_rod": float(c[C.A_ROD]),
            "A_r": float(c[C.A_R]), "a_v_c": float(const.block("v_c")[1]), "a_v_r": float(const.block("v_r")[1]),
            "a_b": float(const.block("b_c")[1]), "a_t_b": float(c[C.A_T_B]), "a_bv": float(const.block("bv_c")[1]),
            "a_chk": float(const.block("chk_r")[1]), "frac_c": float(c[C.FRAC_C]), "frac_r": float(c[C.FRAC_R]),
            "D_v_c": float(c[C.D_V_C]), "D_v_r": float(c[C.D_V_R]), "frac_bv": 1.0, "D_v_bv": float(params.D_v_bv)}


#: the base valve's loss correlation (4.38)/(4.39) with its own constants k_bv, C1_bv, C2_bv (all its ports lift
#: one shim: frac = 1)
BASE_VALVE = LossCorrelation("bv", "base valve, compression", "(4.38)-(4.39)", lambda p: p.L_bv / p.D_bv,
                             ("lift", "a_bv", "frac_bv", "D_v_bv", "y_bv_m"))


MODEL = DamperModel(
    type=TYPE,
    description="twin-tube: inner tube with the piston valves, base valve (compression stack and intake check "
                "valve), outer reservoir with oil and gas",
    module=__name__,
    states=("p_r", "p_c", "p_res"),
    state_labels=("rebound chamber pressure", "compression chamber pressure", "reservoir pressure"),
    columns=COLUMNS,
    schema=TWIN_TUBE_SCHEMA,
    build_constants=build_constants,
    initial_state=initial_state,
    fit_stages={
        "valve": FitStage({"zeta_v_r": "v_r", "zeta_bv_c": "bv_c"}, ("n_c", False), 0.15,
                          "rebound piston valve and base compression valve, bleed closed (the piston's compression "
                          "valve and the intake stay on their laws: the force alone cannot separate them)",
                          correlations={"zeta_v_r": VALVE_R, "zeta_bv_c": BASE_VALVE}),
        "bleed": FitStage({"zeta_b_r": "b_r", "zeta_b_c": "b_c"}, ("n_c", True), 0.3, "bleed, valves on their laws",
                          correlations={"zeta_b_c": BLEED_C, "zeta_b_r": BLEED_R}, min_settings=2),
    },
    dt=1e-5,
    figure_panels=(("pressure [MPa]", ("p_r_Pa", "p_c_Pa", "p_res_Pa")),
                   ("lift [mm]", ("y_c_m", "y_r_m", "y_bv_m", "y_chk_m")),
                   ("piston flow [L/min]", ("Q_v_c_m3ps", "Q_v_r_m3ps", "Q_b_c_m3ps", "Q_b_r_m3ps")),
                   ("base-valve flow [L/min]", ("Q_bv_c_m3ps", "Q_chk_r_m3ps"))),
    derived=derived,
    static_balance="F = -(p - p_0) A_rod + m_t g with p_r = p_c = p_res = p",
    passages=PASSAGES,
)
