"""``remote-reservoir``: a piggyback mono-tube whose gas sits in an outside reservoir behind a floating piston.

The main tube is full of gas-free oil (Section 2.1.2's piggyback variant, Fig. 1.1b). The rod's
volume goes through a compression adjuster block into the reservoir, whose floating piston (mass m_fp,
seal friction F_fp) separates its oil from the nitrogen. The adjusters race and motorcycle dampers
carry (HSC/LSC/HSR/LSR), each a valve-library component, set in clicks out from full stiff (0 = firmest):

- compression block (compression chamber <-> reservoir): ``lsc`` low-speed needle (both ways, n_lsc),
  ``hsc_c`` high-speed preloaded blow-off (n_hsc), ``chk_r`` refill check valve (reservoir -> chamber);
- piston: shim stacks ``v_c``, ``v_r`` (4.37)-(4.41); rebound adjuster in the rod: ``lsr`` low-speed
  needle (both ways, n_lsr) and ``hsr_r`` high-speed blow-off in parallel to the rebound stack (n_hsr).

States (p_r, p_c, p_res, s, w): chamber pressures, the reservoir's oil pressure, the floating piston's
displacement towards the gas and its speed.

- Chambers: (4.22) with V_r = A_r x + V_r_dead, V_c = A_c (L_0 - L_wp) - V_r - A_rod x.
- Reservoir oil: V_q = V_res_oil0 + A_fp s; dp_res/dt = beta / V_q (mdot_res / rho - A_fp w).
- Gas: p_gas = p_gas0 (L_gas0 / (L_gas0 - s))^kappa (4.20); piston: m_fp dw/dt = A_fp (p_res - p_gas) -
  F_fp tanh(w / w_f), w_f = 10 mm/s.
- Force at the body: (4.5), F = p_r A_r - p_c A_c + p_0 A_rod + m_t g; the reservoir is part of the body,
  and its piston's inertia reaction (m_fp dw/dt along the reservoir's axis, below 1 N here) is left out.

Static balance at rest: p_r = p_c = p_res = p_gas = p holding the charged oil mass,
F = -(p - p_0) A_rod + m_t g.
"""
from __future__ import annotations

# numba caches this module's compiled code keyed on this file alone: a change of the passage blocks
# (physics.valves.passage.BLOCK, 13 floats since issue 11's crossover) or of .piston_core needs an edit here
import math
import sys
from enum import auto

import numba
import numpy as np

from ..params.schemas import REMOTE_RESERVOIR_SCHEMA
from ..physics._fast import FASTMATH
from ..physics.valves import CheckValve, HighSpeedBlowOff, LowSpeedNeedle
from ..physics.valves.passage import passage_flow, passage_reynolds
from .base import Constants, DamperModel, FitStage, Layout, LossCorrelation
from .piston_core import (
    PC,
    VALVE_R,
    ModelSlots,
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

TYPE = "remote-reservoir"


class C(ModelSlots):
    A_FP = auto()
    V_Q0 = auto()
    L_GAS0 = auto()
    M_FP = auto()
    F_FP = auto()


PASSAGES = ("v_c", "v_r", "lsr_c", "lsr_r", "hsr_r", "lsc_c", "lsc_r", "hsc_c", "chk_r")
LAYOUT = Layout((PC, C), PASSAGES)
V_C, V_R, LSR_C, LSR_R, HSR_R, LSC_C, LSC_R, HSC_C, CHK_R = (LAYOUT.block[n] for n in PASSAGES)

COLUMNS = ("t_s", "x_m", "v_mps", "a_mps2", "F_N", "F_rod_N", "p_r_Pa", "p_c_Pa", "p_res_Pa", "s_fp_m", "w_fp_mps",
           "p_gas_Pa", "y_c_m", "y_r_m", "Q_v_c_m3ps", "Q_v_r_m3ps", "Q_lsr_c_m3ps", "Q_lsr_r_m3ps", "Q_hsr_r_m3ps",
           "Q_lsc_c_m3ps", "Q_lsc_r_m3ps", "Q_hsc_c_m3ps", "Q_chk_r_m3ps", "Re_v_c", "Re_v_r", "Re_lsc_c",
           "Re_hsc_c", "Re_lsr_r", "Re_hsr_r", "V_gas_m3", "m_oil_kg")
COL = column_slots(COLUMNS)

def adjusters(p) -> dict[str, object]:
    """The adjuster components of a parameter set, by passage name."""
    def needle(tag: str) -> LowSpeedNeedle:
        return LowSpeedNeedle(getattr(p, f"D_{tag}"), getattr(p, f"L_{tag}"), getattr(p, f"theta_{tag}"),
                              getattr(p, f"P_{tag}"), getattr(p, f"n_{tag}"), getattr(p, f"k_{tag}"),
                              getattr(p, f"C1_{tag}"), getattr(p, f"C2_{tag}"))

    def blowoff(tag: str, L: float) -> HighSpeedBlowOff:
        return HighSpeedBlowOff(getattr(p, f"n_ports_{tag}"), getattr(p, f"D_ports_{tag}"), L, getattr(p, f"D_seat_{tag}"),
                                getattr(p, f"k_spring_{tag}"), getattr(p, f"F_0_{tag}"), getattr(p, f"P_{tag}"),
                                getattr(p, f"n_{tag}"), getattr(p, f"y_max_{tag}"))
    lsc, lsr = needle("lsc"), needle("lsr")
    return {"lsr_c": lsr, "lsr_r": lsr, "hsr_r": blowoff("hsr", p.L_wp), "lsc_c": lsc, "lsc_r": lsc,
            "hsc_c": blowoff("hsc", p.L_block),
            "chk_r": CheckValve(p.n_chk, p.D_chk, p.L_block, p.D_seat_chk, p.k_chk, p.dp_open_chk, p.y_max_chk)}


def build_constants(p) -> Constants:
    c = LAYOUT.new()
    vc, vr = piston_valves(p)
    fill_piston(c, p, vc, vr)                             # gas-free oil: f_m = 0 in (A.12)
    c[PC.V_0] = c[PC.A_C] * (p.L_0 - p.L_wp)
    c[C.A_FP] = math.pi * p.D_res ** 2 / 4.0
    c[C.V_Q0], c[C.L_GAS0], c[C.M_FP], c[C.F_FP] = p.V_res_oil0, p.L_gas0, p.m_fp, p.F_fp
    const = Constants(MODEL, c, LAYOUT)
    const.set_block("v_c", vc.block(p.mu))
    const.set_block("v_r", vr.block(p.mu))
    for name, comp in adjusters(p).items():
        const.set_block(name, comp.block(p.mu))   # type: ignore[attr-defined]
    return const


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def gas_pressure(s: float, c: np.ndarray) -> float:
    return gas_column_pressure(s, c[C.L_GAS0], c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _flows(p_r: float, p_c: float, p_res: float, c: np.ndarray):
    pmin = c[PC.P_MIN]
    pr, pc, pq = max(p_r, pmin), max(p_c, pmin), max(p_res, pmin)
    rho_r, beta_r, _, spec_r, _ = oil(pr, c)
    rho_c, beta_c, _, spec_c, _ = oil(pc, c)
    rho_q, beta_q, _, spec_q, _ = oil(pq, c)
    q_vc = q_vr = q_lsrc = q_lsrr = q_hsr = q_lscc = q_lscr = q_hsc = q_chk = y_c = y_r = 0.0
    if pc > pr:
        dp = pc - pr
        y_c = dp * c[PC.Y_DP_C]
        q_vc = passage_flow(dp, rho_c, spec_c, c, V_C)[0]
        q_lsrc = passage_flow(dp, rho_c, spec_c, c, LSR_C)[0]
    elif pr > pc:
        dp = pr - pc
        y_r = dp * c[PC.Y_DP_R]
        q_vr = passage_flow(dp, rho_r, spec_r, c, V_R)[0]
        q_lsrr = passage_flow(dp, rho_r, spec_r, c, LSR_R)[0]
        q_hsr = passage_flow(dp, rho_r, spec_r, c, HSR_R)[0]
    if pc > pq:
        dp = pc - pq
        q_lscc = passage_flow(dp, rho_c, spec_c, c, LSC_C)[0]
        q_hsc = passage_flow(dp, rho_c, spec_c, c, HSC_C)[0]
    elif pq > pc:
        dp = pq - pc
        q_lscr = passage_flow(dp, rho_q, spec_q, c, LSC_R)[0]
        q_chk = passage_flow(dp, rho_q, spec_q, c, CHK_R)[0]
    return (q_vc, q_vr, q_lsrc, q_lsrr, q_hsr, q_lscc, q_lscr, q_hsc, q_chk, y_c, y_r,
            rho_r, beta_r, spec_r, rho_c, beta_c, spec_c, rho_q, beta_q, spec_q)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _piston_accel(p_res: float, s: float, w: float, c: np.ndarray) -> float:
    return (c[C.A_FP] * (max(p_res, c[PC.P_MIN]) - gas_pressure(s, c)) - seal_friction(w, c[C.F_FP])) / c[C.M_FP]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rhs(x: float, v: float, p_r: float, p_c: float, p_res: float, s: float, w: float, c: np.ndarray):
    """(dp_r/dt, dp_c/dt, dp_res/dt, ds/dt, dw/dt): see the module docstring."""
    (q_vc, q_vr, q_lsrc, q_lsrr, q_hsr, q_lscc, q_lscr, q_hsc, q_chk, y_c, y_r,
     rho_r, beta_r, spec_r, rho_c, beta_c, spec_c, rho_q, beta_q, spec_q) = _flows(p_r, p_c, p_res, c)
    m_piston = rho_r * (q_vr + q_lsrr + q_hsr) - rho_c * (q_vc + q_lsrc)     # into the compression chamber
    m_block = rho_q * (q_lscr + q_chk) - rho_c * (q_lscc + q_hsc)           # into it from the reservoir
    v_r = c[PC.A_R] * x + c[PC.V_R_DEAD]
    v_c = c[PC.V_0] - v_r - c[PC.A_ROD] * x
    v_q = c[C.V_Q0] + c[C.A_FP] * s
    dp_r = beta_r / v_r * (-m_piston * spec_r - c[PC.A_R] * v)
    dp_c = beta_c / v_c * ((m_piston + m_block) * spec_c + c[PC.A_C] * v)
    dp_q = beta_q / v_q * (-m_block * spec_q - c[C.A_FP] * w)
    return dp_r, dp_c, dp_q, w, _piston_accel(p_res, s, w, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def force(x: float, v: float, p_r: float, p_c: float, p_res: float, s: float, w: float, c: np.ndarray) -> float:
    """(4.5) and the rod friction; the reservoir's floating piston's inertia is left out (module docstring)."""
    return pressure_force(p_r, p_c, c) + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rod_force(x: float, v: float, a: float, p_r: float, p_c: float, p_res: float, s: float, w: float,
              c: np.ndarray) -> float:
    return piston_rod_force(x, v, a, p_r, p_c, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def clamp(p_r: float, p_c: float, p_res: float, s: float, w: float, c: np.ndarray):
    pmin = c[PC.P_MIN]
    if p_r < pmin or p_c < pmin or p_res < pmin:
        which = 1 if p_r < pmin else (2 if p_c < pmin else 3)
        return max(p_r, pmin), max(p_c, pmin), max(p_res, pmin), s, w, which
    return p_r, p_c, p_res, s, w, 0


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def mass(x: float, p_r: float, p_c: float, p_res: float, s: float, w: float, c: np.ndarray) -> float:
    """Oil mass in the chambers and the reservoir, (A.5) in each volume."""
    pmin = c[PC.P_MIN]
    v_r = c[PC.A_R] * x + c[PC.V_R_DEAD]
    v_c = c[PC.V_0] - v_r - c[PC.A_ROD] * x
    v_q = c[C.V_Q0] + c[C.A_FP] * s
    rho0, p0, b = c[PC.RHO_L0], c[PC.P_0], c[PC.BETA_L]
    return (rho0 * (1.0 + (max(p_r, pmin) - p0) / b) * v_r + rho0 * (1.0 + (max(p_c, pmin) - p0) / b) * v_c
            + rho0 * (1.0 + (max(p_res, pmin) - p0) / b) * v_q)


@numba.njit(cache=True, error_model="numpy")
def record(out: np.ndarray, row: int, x: float, v: float, a: float, p_r: float, p_c: float, p_res: float, s: float,
           w: float, c: np.ndarray) -> None:
    (q_vc, q_vr, q_lsrc, q_lsrr, q_hsr, q_lscc, q_lscr, q_hsc, q_chk, y_c, y_r,
     rho_r, beta_r, spec_r, rho_c, beta_c, spec_c, rho_q, beta_q, spec_q) = _flows(p_r, p_c, p_res, c)
    mu = c[PC.MU]
    out[row, COL.x_m] = x
    out[row, COL.v_mps] = v
    out[row, COL.a_mps2] = a
    out[row, COL.F_N] = force(x, v, p_r, p_c, p_res, s, w, c)
    out[row, COL.F_rod_N] = rod_force(x, v, a, p_r, p_c, p_res, s, w, c)
    out[row, COL.p_r_Pa] = p_r
    out[row, COL.p_c_Pa] = p_c
    out[row, COL.p_res_Pa] = p_res
    out[row, COL.s_fp_m] = s
    out[row, COL.w_fp_mps] = w
    out[row, COL.p_gas_Pa] = gas_pressure(s, c)
    out[row, COL.y_c_m] = y_c
    out[row, COL.y_r_m] = y_r
    out[row, COL.Q_v_c_m3ps] = q_vc
    out[row, COL.Q_v_r_m3ps] = q_vr
    out[row, COL.Q_lsr_c_m3ps] = q_lsrc
    out[row, COL.Q_lsr_r_m3ps] = q_lsrr
    out[row, COL.Q_hsr_r_m3ps] = q_hsr
    out[row, COL.Q_lsc_c_m3ps] = q_lscc
    out[row, COL.Q_lsc_r_m3ps] = q_lscr
    out[row, COL.Q_hsc_c_m3ps] = q_hsc
    out[row, COL.Q_chk_r_m3ps] = q_chk
    out[row, COL.Re_v_c] = passage_reynolds(q_vc, rho_c, mu, c, V_C)
    out[row, COL.Re_v_r] = passage_reynolds(q_vr, rho_r, mu, c, V_R)
    out[row, COL.Re_lsc_c] = passage_reynolds(q_lscc, rho_c, mu, c, LSC_C)
    out[row, COL.Re_hsc_c] = passage_reynolds(q_hsc, rho_c, mu, c, HSC_C)
    out[row, COL.Re_lsr_r] = passage_reynolds(q_lsrr, rho_r, mu, c, LSR_R)
    out[row, COL.Re_hsr_r] = passage_reynolds(q_hsr, rho_r, mu, c, HSR_R)
    out[row, COL.V_gas_m3] = c[C.A_FP] * (c[C.L_GAS0] - s)
    out[row, COL.m_oil_kg] = mass(x, p_r, p_c, p_res, s, w, c)


def _s_of(p: float, c: np.ndarray) -> float:
    return gas_column_travel(p, c[C.L_GAS0], c)


def initial_state(const: Constants, x0: float) -> tuple[float, float, float, float, float]:
    c = const.array
    p = static_pressure(c, x0, lambda x, q: mass(x, q, q, q, _s_of(q, c), 0.0, c), c[PC.P_GAS0], c[PC.P_MIN])
    return p, p, p, _s_of(p, c), 0.0


def derived(params, const: Constants) -> dict[str, float]:
    c = const.array
    adj = adjusters(params)
    out = {**piston_areas(const), "A_fp": float(c[C.A_FP]), **piston_shims(const),
           "a_t_lsc": float(adj["lsc_c"].throttle_area), "a_t_lsr": float(adj["lsr_r"].throttle_area),  # type: ignore[attr-defined]
           "dp_open_hsc": float(adj["hsc_c"].dp_open), "dp_open_hsr": float(adj["hsr_r"].dp_open),  # type: ignore[attr-defined]
           "a_lsc": float(adj["lsc_c"].area), "a_lsr": float(adj["lsr_r"].area)}  # type: ignore[attr-defined]
    return out


#: the needles' loss correlations (4.35)/(4.36) with their own constants k_lsc, C1_lsc, C2_lsc (and _lsr); the HSC
#: blow-off has no loss-constant keys, so its per-run coefficient is reported only
LSC_NEEDLE = LossCorrelation("lsc", "LSC needle, compression", "(4.35)-(4.36)", lambda p: p.L_lsc / p.D_lsc,
                             ("throttle", "a_lsc", "a_t_lsc"))
LSR_NEEDLE = LossCorrelation("lsr", "LSR needle, rebound", "(4.35)-(4.36)", lambda p: p.L_lsr / p.D_lsr,
                             ("throttle", "a_lsr", "a_t_lsr"))


MODEL = DamperModel(
    type=TYPE,
    description="remote-reservoir (piggyback) mono-tube: gas behind a floating piston in an outside reservoir, "
                "compression adjuster block (LSC, HSC, refill check), rebound adjusters (LSR, HSR)",
    module=sys.modules[__name__],
    states=("p_r", "p_c", "p_res", "s_fp", "w_fp"),
    state_labels=("rebound chamber pressure", "compression chamber pressure", "reservoir oil pressure",
                  "floating piston displacement", "floating piston speed"),
    state_units=("Pa", "Pa", "Pa", "m", "mps"),
    state_atol=(100.0, 100.0, 100.0, 1e-8, 1e-5),
    state_scale=(1e4, 1e4, 1e4, 1e-4, 1e-3),
    state_positive=(True, True, True, False, False),
    columns=COLUMNS,
    schema=REMOTE_RESERVOIR_SCHEMA,
    build_constants=build_constants,
    initial_state=initial_state,
    fit_stages={
        "valve": FitStage({"zeta_v_r": "v_r", "zeta_hsc_c": "hsc_c"}, None, 0.15,
                          "rebound piston valve and the high-speed compression blow-off (the other adjusters on "
                          "their laws)", correlations={"zeta_v_r": VALVE_R}),
        "low-speed": FitStage({"zeta_lsr_r": "lsr_r", "zeta_lsc_c": "lsc_c"}, None, 0.3,
                              "low-speed rebound and compression needles",
                              correlations={"zeta_lsr_r": LSR_NEEDLE, "zeta_lsc_c": LSC_NEEDLE}, role="bleed"),
    },
    dt=1e-5,
    settings=REMOTE_RESERVOIR_SCHEMA.settings,    # its four adjusters (params.schemas: their ranges)
    figure_panels=(("pressure [MPa]", ("p_r_Pa", "p_c_Pa", "p_res_Pa", "p_gas_Pa")),
                   ("piston flow [L/min]", ("Q_v_c_m3ps", "Q_v_r_m3ps", "Q_lsr_r_m3ps", "Q_hsr_r_m3ps")),
                   ("adjuster-block flow [L/min]", ("Q_lsc_c_m3ps", "Q_hsc_c_m3ps", "Q_chk_r_m3ps", "Q_lsc_r_m3ps")),
                   ("floating piston [mm]", ("s_fp_m",))),
    derived=derived,
    static_balance="F = -(p - p_0) A_rod + m_t g with p_r = p_c = p_res = p_gas = p",
    passages=PASSAGES,
)
