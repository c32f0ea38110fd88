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
# (physics.valves.passage.BLOCK, 13 floats since issue 11's crossover) or of .piston_core needs an edit here
import sys
from enum import auto

import numba
import numpy as np

from ..params.schemas import TWIN_TUBE_SCHEMA
from ..physics._fast import FASTMATH
from ..physics.valves import CheckValve, ShimStackValve
from ..physics.valves.passage import passage_flow, passage_reynolds
from .base import Constants, DamperModel, FitStage, Layout, LossCorrelation
from .piston_core import (
    BLEED_C,
    BLEED_R,
    PC,
    VALVE_R,
    ModelSlots,
    bleed,
    fill_piston,
    friction,
    oil,
    piston_areas,
    piston_shims,
    piston_valves,
    pressure_force,
    static_pressure,
)
from .piston_core import rod_force as piston_rod_force
from .slots import column_slots

TYPE = "twin-tube"


class C(ModelSlots):
    V_RES = auto()
    V_GAS0 = auto()
    Y_DP_BV = auto()
    A_T_B = auto()
    DP_OPEN_CHK = auto()


PASSAGES = ("v_c", "v_r", "b_c", "b_r", "bv_c", "chk_r")
LAYOUT = Layout((PC, C), PASSAGES)
V_C, V_R, B_C, B_R, BV_C, CHK_R = (LAYOUT.block[n] for n in PASSAGES)

COLUMNS = ("t_s", "x_m", "v_mps", "a_mps2", "F_N", "F_rod_N", "p_r_Pa", "p_c_Pa", "p_res_Pa", "y_c_m", "y_r_m",
           "y_bv_m", "y_chk_m", "Q_v_c_m3ps", "Q_v_r_m3ps", "Q_b_c_m3ps", "Q_b_r_m3ps", "Q_bv_c_m3ps", "Q_chk_r_m3ps",
           "Re_v_c", "Re_v_r", "Re_b_c", "Re_b_r", "Re_bv_c", "Re_chk_r", "V_gas_m3", "m_oil_kg")
COL = column_slots(COLUMNS)

def base_valves(p) -> tuple[ShimStackValve, CheckValve]:
    """The base valve's compression stack and intake check valve."""
    bv = ShimStackValve(p.n_bv, p.D_bv, p.L_bv, p.D_v_bv, 1.0, p.k_s_bv, p.k_bv, p.C1_bv, p.C2_bv)
    chk = CheckValve(p.n_chk, p.D_chk, p.L_bv, p.D_seat_chk, p.k_chk, p.dp_open_chk, p.y_max_chk)
    return bv, chk


def build_constants(p) -> Constants:
    c = LAYOUT.new()
    vc, vr = piston_valves(p)
    bv, chk = base_valves(p)
    fill_piston(c, p, vc, vr)                             # gas-free oil: f_m = 0 in (A.12)
    c[PC.V_0] = c[PC.A_C] * (p.L_0 - p.L_wp)
    c[C.V_RES], c[C.V_GAS0] = p.V_res, p.V_gas0
    c[C.Y_DP_BV] = bv.a_v / bv.k_s
    c[C.DP_OPEN_CHK] = p.dp_open_chk
    bc, br = bleed(p, "compression"), bleed(p, "rebound")
    c[C.A_T_B] = bc.throttle_area
    const = Constants(MODEL, c, LAYOUT)
    for name, comp in (("v_c", vc), ("v_r", vr), ("b_c", bc), ("b_r", br), ("bv_c", bv), ("chk_r", chk)):
        const.set_block(name, comp.block(p.mu))
    return const


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _flows(p_r: float, p_c: float, p_res: float, c: np.ndarray):
    pmin = c[PC.P_MIN]
    pr, pc, pq = max(p_r, pmin), max(p_c, pmin), max(p_res, pmin)
    rho_r, beta_r, _, spec_r, _ = oil(pr, c)
    rho_c, beta_c, _, spec_c, _ = oil(pc, c)
    rho_q, beta_q, _, spec_q, _ = oil(pq, c)
    q_vc = q_bc = q_vr = q_br = y_c = y_r = q_bv = q_chk = y_bv = y_chk = 0.0
    if pc > pr:
        dp = pc - pr
        y_c = dp * c[PC.Y_DP_C]
        q_vc = passage_flow(dp, rho_c, spec_c, c, V_C)[0]
        q_bc = passage_flow(dp, rho_c, spec_c, c, B_C)[0]
    elif pr > pc:
        dp = pr - pc
        y_r = dp * c[PC.Y_DP_R]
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
    return c[C.V_GAS0] * (c[PC.P_GAS0] / max(p_res, c[PC.P_MIN])) ** c[PC.INV_KAPPA]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rhs(x: float, v: float, p_r: float, p_c: float, p_res: float, c: np.ndarray):
    """(dp_r/dt, dp_c/dt, dp_res/dt): see the module docstring."""
    (q_vc, q_bc, q_vr, q_br, q_bv, q_chk, y_c, y_r, y_bv, y_chk, rho_r, beta_r, spec_r, rho_c, beta_c, spec_c,
     rho_q, beta_q, spec_q) = _flows(p_r, p_c, p_res, c)
    m_piston = rho_r * (q_vr + q_br) - rho_c * (q_vc + q_bc)     # into the compression chamber through the piston
    m_base = rho_q * q_chk - rho_c * q_bv                         # into it through the base valve
    v_r = c[PC.A_R] * x + c[PC.V_R_DEAD]
    v_c = c[PC.V_0] - v_r - c[PC.A_ROD] * x
    dp_r = beta_r / v_r * (-m_piston * spec_r - c[PC.A_R] * v)
    dp_c = beta_c / v_c * ((m_piston + m_base) * spec_c + c[PC.A_C] * v)
    pq = max(p_res, c[PC.P_MIN])
    v_gas = gas_volume(pq, c)
    dp_q = -m_base * spec_q / ((c[C.V_RES] - v_gas) / beta_q + v_gas * c[PC.INV_KAPPA] / pq)
    return dp_r, dp_c, dp_q


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def force(x: float, v: float, p_r: float, p_c: float, p_res: float, c: np.ndarray) -> float:
    """(4.5): the body receives the main piston's reaction only; plus the rod friction of Section 7.2."""
    return pressure_force(p_r, p_c, c) + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rod_force(x: float, v: float, a: float, p_r: float, p_c: float, p_res: float, c: np.ndarray) -> float:
    return piston_rod_force(x, v, a, p_r, p_c, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def clamp(p_r: float, p_c: float, p_res: float, c: np.ndarray):
    pmin = c[PC.P_MIN]
    if p_r < pmin or p_c < pmin or p_res < pmin:
        which = 1 if p_r < pmin else (2 if p_c < pmin else 3)
        return max(p_r, pmin), max(p_c, pmin), max(p_res, pmin), which
    return p_r, p_c, p_res, 0


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def mass(x: float, p_r: float, p_c: float, p_res: float, c: np.ndarray) -> float:
    """Oil mass in the inner tube and the reservoir, (A.5) in each volume."""
    pmin = c[PC.P_MIN]
    v_r = c[PC.A_R] * x + c[PC.V_R_DEAD]
    v_c = c[PC.V_0] - v_r - c[PC.A_ROD] * x
    v_oil = c[C.V_RES] - gas_volume(p_res, c)
    rho0, p0, b = c[PC.RHO_L0], c[PC.P_0], c[PC.BETA_L]
    return (rho0 * (1.0 + (max(p_r, pmin) - p0) / b) * v_r + rho0 * (1.0 + (max(p_c, pmin) - p0) / b) * v_c
            + rho0 * (1.0 + (max(p_res, pmin) - p0) / b) * v_oil)


@numba.njit(cache=True, error_model="numpy")
def record(out: np.ndarray, row: int, x: float, v: float, a: float, p_r: float, p_c: float, p_res: float,
           c: np.ndarray) -> None:
    (q_vc, q_bc, q_vr, q_br, q_bv, q_chk, y_c, y_r, y_bv, y_chk, rho_r, beta_r, spec_r, rho_c, beta_c, spec_c,
     rho_q, beta_q, spec_q) = _flows(p_r, p_c, p_res, c)
    mu = c[PC.MU]
    out[row, COL.x_m] = x
    out[row, COL.v_mps] = v
    out[row, COL.a_mps2] = a
    out[row, COL.F_N] = force(x, v, p_r, p_c, p_res, c)
    out[row, COL.F_rod_N] = rod_force(x, v, a, p_r, p_c, p_res, c)
    out[row, COL.p_r_Pa] = p_r
    out[row, COL.p_c_Pa] = p_c
    out[row, COL.p_res_Pa] = p_res
    out[row, COL.y_c_m] = y_c
    out[row, COL.y_r_m] = y_r
    out[row, COL.y_bv_m] = y_bv
    out[row, COL.y_chk_m] = y_chk
    out[row, COL.Q_v_c_m3ps] = q_vc
    out[row, COL.Q_v_r_m3ps] = q_vr
    out[row, COL.Q_b_c_m3ps] = q_bc
    out[row, COL.Q_b_r_m3ps] = q_br
    out[row, COL.Q_bv_c_m3ps] = q_bv
    out[row, COL.Q_chk_r_m3ps] = q_chk
    out[row, COL.Re_v_c] = passage_reynolds(q_vc, rho_c, mu, c, V_C)
    out[row, COL.Re_v_r] = passage_reynolds(q_vr, rho_r, mu, c, V_R)
    out[row, COL.Re_b_c] = passage_reynolds(q_bc, rho_c, mu, c, B_C)
    out[row, COL.Re_b_r] = passage_reynolds(q_br, rho_r, mu, c, B_R)
    out[row, COL.Re_bv_c] = passage_reynolds(q_bv, rho_c, mu, c, BV_C)
    out[row, COL.Re_chk_r] = passage_reynolds(q_chk, rho_q, mu, c, CHK_R)
    out[row, COL.V_gas_m3] = gas_volume(p_res, c)
    out[row, COL.m_oil_kg] = mass(x, p_r, p_c, p_res, c)


def initial_state(const: Constants, x0: float) -> tuple[float, float, float]:
    """At rest at x0: all three pressures equal, holding the charged oil mass."""
    c = const.array
    p = static_pressure(c, x0, lambda x, q: mass(x, q, q, q, c), c[PC.P_GAS0], c[PC.P_MIN])
    return p, p, p


def derived(params, const: Constants) -> dict[str, float]:
    c = const.array
    return {**piston_areas(const), "a_b": float(const.block("b_c")[1]), "a_t_b": float(c[C.A_T_B]),
            "a_bv": float(const.block("bv_c")[1]), "a_chk": float(const.block("chk_r")[1]), **piston_shims(const),
            "frac_bv": 1.0, "D_v_bv": float(params.D_v_bv)}


#: the base valve's loss correlation (4.38)/(4.39) with its own constants k_bv, C1_bv, C2_bv (all its ports lift
#: one shim: frac = 1)
BASE_VALVE = LossCorrelation("bv", "base valve, compression", "(4.38)-(4.39)", lambda p: p.L_bv / p.D_bv,
                             ("lift", "a_bv", "frac_bv", "D_v_bv", "y_bv_m"))


MODEL = DamperModel(
    type=TYPE,
    description="twin-tube: inner tube with the piston valves, base valve (compression stack and intake check "
                "valve), outer reservoir with oil and gas",
    module=sys.modules[__name__],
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
