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
# (physics.valves.passage.BLOCK, 13 floats since issue 11's crossover) or of .piston_core needs an edit here
import sys
from enum import auto

import numba
import numpy as np

from ..params.schemas import IFP_SCHEMA
from ..physics._fast import FASTMATH
from ..physics.valves.passage import passage_flow, passage_reynolds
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
    gas_column_pressure,
    gas_column_travel,
    oil,
    piston_areas,
    piston_shims,
    piston_valves,
    pressure_force,
    seal_friction,
    static_pressure,
)
from .piston_core import rod_force as piston_rod_force
from .slots import column_slots

TYPE = "monotube-ifp"


class C(ModelSlots):
    L_GAS0 = auto()
    M_FP = auto()
    F_FP = auto()
    A_T_B = auto()


PASSAGES = ("v_c", "v_r", "b_c", "b_r")
LAYOUT = Layout((PC, C), PASSAGES)
V_C, V_R, B_C, B_R = (LAYOUT.block[n] for n in PASSAGES)

COLUMNS = ("t_s", "x_m", "v_mps", "a_mps2", "F_N", "F_rod_N", "p_r_Pa", "p_c_Pa", "s_fp_m", "w_fp_mps", "p_gas_Pa",
           "y_c_m", "y_r_m", "Q_v_c_m3ps", "Q_v_r_m3ps", "Q_b_c_m3ps", "Q_b_r_m3ps", "Re_v_c", "Re_v_r", "Re_b_c",
           "Re_b_r", "V_gas_m3", "m_oil_kg")
COL = column_slots(COLUMNS)

def build_constants(p) -> Constants:
    c = LAYOUT.new()
    vc, vr = piston_valves(p)
    fill_piston(c, p, vc, vr)                             # no gas in the oil: f_m = 0 in (A.12)
    c[PC.V_0] = c[PC.A_C] * (p.L_0 - p.L_wp - p.L_fp)
    c[C.L_GAS0], c[C.M_FP], c[C.F_FP] = p.L_gas0, p.m_fp, p.F_fp
    bc, br = bleed(p, "compression"), bleed(p, "rebound")
    c[C.A_T_B] = bc.throttle_area
    const = Constants(MODEL, c, LAYOUT)
    for name, comp in (("v_c", vc), ("v_r", vr), ("b_c", bc), ("b_r", br)):
        const.set_block(name, comp.block(p.mu))
    return const


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def gas_pressure(s: float, c: np.ndarray) -> float:
    """p_gas = p_gas0 (L_gas0 / (L_gas0 - s))^kappa, the polytropic gas column (4.20)."""
    return gas_column_pressure(s, c[C.L_GAS0], c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _flows(p_r: float, p_c: float, c: np.ndarray):
    pr = max(p_r, c[PC.P_MIN])
    pc = max(p_c, c[PC.P_MIN])
    rho_r, beta_r, _, spec_r, _ = oil(pr, c)
    rho_c, beta_c, _, spec_c, _ = oil(pc, c)
    q_vc = q_bc = q_vr = q_br = y_c = y_r = 0.0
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
    return q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, spec_r, rho_c, beta_c, spec_c


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _piston_accel(p_c: float, s: float, w: float, c: np.ndarray) -> float:
    """dw/dt of the floating piston: A_c (p_c - p_gas) minus its smoothed seal friction, over m_fp."""
    return (c[PC.A_C] * (max(p_c, c[PC.P_MIN]) - gas_pressure(s, c)) - seal_friction(w, c[C.F_FP])) / c[C.M_FP]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rhs(x: float, v: float, p_r: float, p_c: float, s: float, w: float, c: np.ndarray):
    """(dp_r/dt, dp_c/dt, ds/dt, dw/dt): (4.22) for both chambers, the floating piston's motion."""
    q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, spec_r, rho_c, beta_c, spec_c = _flows(p_r, p_c, c)
    mdot_c = rho_r * (q_vr + q_br) - rho_c * (q_vc + q_bc)          # (4.10)
    v_r = c[PC.A_R] * x + c[PC.V_R_DEAD]
    v_c = c[PC.V_0] - v_r - c[PC.A_ROD] * x - c[PC.A_C] * (c[C.L_GAS0] - s)
    dp_r = beta_r / v_r * (-mdot_c * spec_r - c[PC.A_R] * v)
    dp_c = beta_c / v_c * (mdot_c * spec_c + c[PC.A_C] * v - c[PC.A_C] * w)
    return dp_r, dp_c, w, _piston_accel(p_c, s, w, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def force(x: float, v: float, p_r: float, p_c: float, s: float, w: float, c: np.ndarray) -> float:
    """(4.5) plus the floating piston's inertia m_fp dw/dt (module docstring) and the rod friction."""
    return pressure_force(p_r, p_c, c) + c[C.M_FP] * _piston_accel(p_c, s, w, c) + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rod_force(x: float, v: float, a: float, p_r: float, p_c: float, s: float, w: float, c: np.ndarray) -> float:
    return piston_rod_force(x, v, a, p_r, p_c, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def clamp(p_r: float, p_c: float, s: float, w: float, c: np.ndarray):
    pmin = c[PC.P_MIN]
    if p_r < pmin or p_c < pmin:
        return max(p_r, pmin), max(p_c, pmin), s, w, 1 if p_r < pmin else 2
    return p_r, p_c, s, w, 0


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def mass(x: float, p_r: float, p_c: float, s: float, w: float, c: np.ndarray) -> float:
    """Oil mass in both chambers, rho_r V_r + rho_c V_c, with the liquid density (A.5)."""
    v_r = c[PC.A_R] * x + c[PC.V_R_DEAD]
    v_c = c[PC.V_0] - v_r - c[PC.A_ROD] * x - c[PC.A_C] * (c[C.L_GAS0] - s)
    rho_r = c[PC.RHO_L0] * (1.0 + (max(p_r, c[PC.P_MIN]) - c[PC.P_0]) / c[PC.BETA_L])
    rho_c = c[PC.RHO_L0] * (1.0 + (max(p_c, c[PC.P_MIN]) - c[PC.P_0]) / c[PC.BETA_L])
    return rho_r * v_r + rho_c * v_c


@numba.njit(cache=True, error_model="numpy")
def record(out: np.ndarray, row: int, x: float, v: float, a: float, p_r: float, p_c: float, s: float, w: float,
           c: np.ndarray) -> None:
    q_vc, q_bc, q_vr, q_br, y_c, y_r, rho_r, beta_r, spec_r, rho_c, beta_c, spec_c = _flows(p_r, p_c, c)
    mu = c[PC.MU]
    out[row, COL.x_m] = x
    out[row, COL.v_mps] = v
    out[row, COL.a_mps2] = a
    out[row, COL.F_N] = force(x, v, p_r, p_c, s, w, c)
    out[row, COL.F_rod_N] = rod_force(x, v, a, p_r, p_c, s, w, c)
    out[row, COL.p_r_Pa] = p_r
    out[row, COL.p_c_Pa] = p_c
    out[row, COL.s_fp_m] = s
    out[row, COL.w_fp_mps] = w
    out[row, COL.p_gas_Pa] = gas_pressure(s, c)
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
    out[row, COL.V_gas_m3] = c[PC.A_C] * (c[C.L_GAS0] - s)
    out[row, COL.m_oil_kg] = mass(x, p_r, p_c, s, w, c)


def _s_of(p: float, c: np.ndarray) -> float:
    """Floating-piston displacement at which the gas column is at p (inverse of :func:`gas_pressure`)."""
    return gas_column_travel(p, c[C.L_GAS0], c)


def initial_state(const: Constants, x0: float) -> tuple[float, float, float, float]:
    """At rest at x0: p_r = p_c = p_gas = p, the floating piston where the gas is at p, the charged oil mass."""
    c = const.array
    p = static_pressure(c, x0, lambda x, q: mass(x, q, q, _s_of(q, c), 0.0, c), c[PC.P_GAS0], c[PC.P_MIN])
    return p, p, _s_of(p, c), 0.0


def derived(params, const: Constants) -> dict[str, float]:
    c = const.array
    return {**piston_areas(const), "a_b": float(const.block("b_c")[1]), "a_t_b": float(c[C.A_T_B]),
            "V_gas0": float(c[PC.A_C] * c[C.L_GAS0]), **piston_shims(const)}


MODEL = DamperModel(
    type=TYPE,
    description="mono-tube with a free floating piston (mass, seal friction) between gas-free oil and the gas",
    module=sys.modules[__name__],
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
