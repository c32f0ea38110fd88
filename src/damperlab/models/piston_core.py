"""The piston core every damper type shares: the main piston in its tube, written once (Sections 4.1-4.5).

Every bundled type is a piston of area A_c on a rod of area A_rod between a rebound chamber (p_r) and a
compression chamber (p_c), with the shim-stack valves ``v_c``, ``v_r`` of (4.37)-(4.41) in the piston; what
differs is what lies behind the compression chamber (an emulsion's gas, a floating piston, a base valve, a
reservoir). This module holds what they share:

- :class:`PC`: the scalar constant slots of the piston core, the first slots of every type's constants vector
  (so one compiled function reads them for every type); a type numbers its own slots after them
  (:class:`ModelSlots`);
- :func:`fill_piston`: those slots from a parameter set;
- the compiled forces: :func:`friction` (the Stribeck curve of (4.1)/(4.2), Section 7.2), :func:`pressure_force`
  (the load cell's force (4.5)) and :func:`rod_force` (4.1); :func:`oil`, the gas-free oil's state (A.5), (A.16);
  :func:`seal_friction`, a floating piston's smoothed O-ring friction;
- the piston's valves and bleed needle (:func:`piston_valves`, :func:`bleed`), their loss correlations
  (:data:`VALVE_C`, ... (5.3)-(5.6)), the static pressure at rest (:func:`static_pressure`) and the derived
  values every type shows (:func:`piston_derived`).

numba caches a model module's compiled code keyed on that module's file alone: a change of the compiled
functions here needs an edit of the model modules (or a clean numba cache) to rebuild them.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from enum import auto
from typing import Any

import numba
import numpy as np

from ..errors import DamperlabError
from ..params.laws import valve_law
from ..params.stack import params_stack
from ..physics._fast import FASTMATH
from ..physics.fluid import chamber_state
from ..physics.shimstack import preload_pressure, resolve_stiffness
from ..physics.shimstack_contact import crossover_indices, two_stage_lift
from ..physics.valves import BleedNeedle, OrificeGapValve, ShimStackValve, port_area
from .base import Constants, LossCorrelation
from .slots import Slots

FRICTION_V_SMOOTH = 1e-3      # m/s, velocity over which the Coulomb friction's sign is smoothed
FP_V_SMOOTH = 1e-2            # m/s, a floating piston's seal friction smoothing (stable at the models' steps)


class PC(Slots):
    """The piston core's constant slots, the first of every type's constants vector (SI values)."""
    A_R = auto()              # annulus area A_c - A_rod (4.3)
    A_C = auto()              # piston area
    A_ROD = auto()            # rod area
    V_0 = auto()              # the volume at x = 0 the compression chamber's volume is taken from (type's own)
    V_R_DEAD = auto()         # rebound chamber's dead volume at full extension
    P_GAS0 = auto()           # gas charge pressure at full extension
    KAPPA = auto()            # polytropic exponent
    P_0 = auto()              # ambient pressure
    MU = auto()               # dynamic viscosity
    G = auto()
    M_T = auto()              # tube (body) mass
    M_WP = auto()             # rod and piston mass
    P_MIN = auto()            # cavitation (vapour) pressure
    F_F = auto()              # Coulomb friction
    F_S = auto()              # breakaway friction of the Stribeck curve
    V_S = auto()              # Stribeck velocity
    C_F = auto()              # viscous friction coefficient
    RHO_L0 = auto()
    BETA_L = auto()
    INV_P_0 = auto()          # hot-loop factors of (A.12), (A.16)
    NEG_INV_KAPPA = auto()
    INV_KAPPA = auto()
    LIQ_K = auto()            # liquid specific volume * (beta_l + p - p_0): (1 - f_m) beta_l / rho_l0
    BETA_L_M_P0 = auto()
    Y_DP_C = auto()           # shim lift per pascal (B.6), compression and rebound
    Y_DP_R = auto()
    K_S_C = auto()            # shim-stack stiffnesses (B.6)
    K_S_R = auto()
    FRAC_C = auto()           # share of the piston's ports each stack covers (4.40)
    FRAC_R = auto()
    D_V_C = auto()            # shim diameters on the seat (4.40)
    D_V_R = auto()


N_CORE = len(PC)


class ModelSlots(Slots):
    """A type's own constant slots: numbered after the piston core's (``class C(ModelSlots): V_GAS0 = auto()``)."""
    @staticmethod
    def _generate_next_value_(name: str, start: int, count: int, last_values: list[Any]) -> int:
        return N_CORE + count


# ---------------------------------------------------------------- the slots from a parameter set

def fill_piston(c: np.ndarray, p, vc, vr, f_m: float = 0.0) -> None:
    """Fill the piston core's slots of *c* (all but ``V_0``, the type's own) from the set *p*.

    Parameters
    ----------
    c : numpy.ndarray
        The constants vector (:meth:`~.base.Layout.new`).
    p : DamperParams
        The parameter set.
    vc, vr : valve
        The piston's compression and rebound valves (:func:`piston_valves`).
    f_m : float
        Mass fraction of gas in the oil (the emulsion's; 0 for gas-free oil) [-].
    """
    A_c = math.pi * p.D_c ** 2 / 4.0                      # (4.3)
    A_rod = math.pi * p.D_rod ** 2 / 4.0
    c[PC.A_C], c[PC.A_ROD], c[PC.A_R] = A_c, A_rod, A_c - A_rod
    c[PC.V_R_DEAD], c[PC.P_GAS0], c[PC.KAPPA], c[PC.P_0] = p.V_r_dead, p.p_gas0, p.kappa, p.p_0
    c[PC.MU], c[PC.G], c[PC.M_T], c[PC.M_WP], c[PC.P_MIN] = p.mu, p.g, p.m_t, p.m_wp, p.p_min
    c[PC.F_F] = p.F_f
    c[PC.F_S] = p.F_f if p.F_s is None else p.F_s
    c[PC.V_S], c[PC.C_F] = p.v_s, p.c_f
    c[PC.RHO_L0], c[PC.BETA_L] = p.rho_l0, p.beta_l
    c[PC.INV_P_0], c[PC.NEG_INV_KAPPA], c[PC.INV_KAPPA] = 1.0 / p.p_0, -1.0 / p.kappa, 1.0 / p.kappa
    c[PC.LIQ_K] = (1.0 - f_m) * p.beta_l / p.rho_l0
    c[PC.BETA_L_M_P0] = p.beta_l - p.p_0
    c[PC.K_S_C], c[PC.K_S_R] = vc.k_s, vr.k_s
    c[PC.Y_DP_C], c[PC.Y_DP_R] = vc.a_v / vc.k_s, vr.a_v / vr.k_s     # lift per pascal, (B.6)
    n_all = p.n_v_c + p.n_v_r
    c[PC.FRAC_C], c[PC.FRAC_R] = p.n_v_c / n_all, p.n_v_r / n_all
    c[PC.D_V_C], c[PC.D_V_R] = p.D_v_c, p.D_v_r


# ---------------------------------------------------------------- compiled: forces and the oil

@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def friction(v: float, c: np.ndarray) -> float:
    """Seal and band friction of (4.1)/(4.2): Coulomb + Stribeck + viscous (zero in the thesis' model).

    -(F_f + (F_s - F_f) exp(-(v/v_s)^2)) tanh(v / v_f) - c_f v: at |v| >> v_f it opposes the motion with
    F_s just after breakaway (|v| << v_s), falling to the Coulomb level F_f for |v| >> v_s, plus c_f |v|.
    """
    if c[PC.F_F] == 0.0 and c[PC.F_S] == 0.0 and c[PC.C_F] == 0.0:
        return 0.0
    u = v / c[PC.V_S]
    level = c[PC.F_F] + (c[PC.F_S] - c[PC.F_F]) * math.exp(-u * u)
    return -level * math.tanh(v / FRICTION_V_SMOOTH) - c[PC.C_F] * v


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def pressure_force(p_r: float, p_c: float, c: np.ndarray) -> float:
    """Damper force at the tube's top end from the main piston's chambers, as the load cell measures it, (4.5)."""
    return p_r * c[PC.A_R] - p_c * c[PC.A_C] + c[PC.P_0] * c[PC.A_ROD] + c[PC.M_T] * c[PC.G]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rod_force(x: float, v: float, a: float, p_r: float, p_c: float, c: np.ndarray) -> float:
    """Force on the piston rod, (4.1), with the friction of Section 7.2."""
    return (p_r * c[PC.A_R] + c[PC.P_0] * c[PC.A_ROD] - c[PC.M_WP] * (a + c[PC.G]) - p_c * c[PC.A_C]) + friction(v, c)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def oil(p: float, c: np.ndarray) -> tuple[float, float, float, float, float]:
    """(rho, beta, -, 1/rho, 1/p) of gas-free oil at p: (A.5), (A.16) with f_m = 0."""
    return chamber_state(p, c[PC.INV_P_0], c[PC.NEG_INV_KAPPA], c[PC.INV_KAPPA], 0.0, c[PC.LIQ_K], c[PC.BETA_L_M_P0])


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def seal_friction(w: float, F_fp: float) -> float:
    """A floating piston's O-ring friction F_fp tanh(w / w_f), smoothed over w_f = FP_V_SMOOTH (0 when F_fp = 0)."""
    return F_fp * math.tanh(w / FP_V_SMOOTH) if F_fp > 0.0 else 0.0


# ---------------------------------------------------------------- the piston's valves and bleed

def piston_valves(p) -> tuple[Any, Any]:
    """The compression and rebound shim-stack valves of the piston, (4.37)-(4.41), Appendix B.

    With ``loss_model = "orifice-gap"`` the two valves are :class:`OrificeGapValve` (same ports, shims and
    stiffness, the bounded law); otherwise :class:`ShimStackValve` with the thesis' correlations.

    Parameters
    ----------
    p : DamperParams
        The parameter set.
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
    """The bleed needle of Table 4.1 with the loss constants of one direction, (5.5) or (5.6).

    Parameters
    ----------
    p : DamperParams
        The parameter set.
    direction : str
        ``"compression"`` or ``"rebound"``.
    """
    d = "c" if direction == "compression" else "r"
    return BleedNeedle(p.D_b, p.L_b, p.theta, p.P, p.n_c, getattr(p, f"k_b_{d}"), getattr(p, f"C1_b_{d}"),
                       getattr(p, f"C2_b_{d}"))


#: the loss correlations of the piston valves (5.3)/(5.4) and of the bleed (5.5)/(5.6), shared by the types with them
VALVE_C = LossCorrelation("v_c", "valve, compression", "(5.3)", lambda p: p.L_wp / p.D_wp,
                          ("lift", "a_v_c", "frac_c", "D_v_c", "y_c_m"))
VALVE_R = LossCorrelation("v_r", "valve, rebound", "(5.4)", lambda p: p.L_wp / p.D_wp_r,
                          ("lift", "a_v_r", "frac_r", "D_v_r", "y_r_m"))
BLEED_C = LossCorrelation("b_c", "bleed, compression", "(5.5)", lambda p: p.L_b / p.D_b, ("throttle", "a_b", "a_t_b"))
BLEED_R = LossCorrelation("b_r", "bleed, rebound", "(5.6)", lambda p: p.L_b / p.D_b, ("throttle", "a_b", "a_t_b"))


# ---------------------------------------------------------------- at rest, and for show

def static_pressure(c: np.ndarray, x0: float, mass_fn: Callable[[float, float], float], p_charge: float,
                    p_min: float) -> float:
    """The pressure p of a damper at rest at x0 (all chambers at p) that holds the charged mass.

    *mass_fn(x, p)* is the damper's oil mass at rest at x with every chamber at p, *p_charge* the
    pressure at x = 0. Solved by Brent's method.

    Parameters
    ----------
    c : numpy.ndarray
        The constants vector.
    x0 : float
        The position at rest [m].
    mass_fn : callable
        ``mass_fn(x, p)``: the oil mass [kg] at rest at x [m] with every chamber at p [Pa].
    p_charge : float
        The pressure at x = 0 [Pa].
    p_min : float
        The cavitation pressure [Pa], below which no equilibrium is sought.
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
    from scipy.optimize import brentq  # scipy: only a run that starts away from x = 0 needs the root

    return float(brentq(residual, lo, hi, xtol=1e-9, rtol=1e-14))


def piston_areas(const: Constants) -> dict[str, float]:
    """The piston's stiffnesses [N/m], areas [m^2] and valve port areas [m^2], for ``derived``.

    Parameters
    ----------
    const : Constants
        The constants record of a set.
    """
    c = const.array
    return {"k_s_c": float(c[PC.K_S_C]), "k_s_r": float(c[PC.K_S_R]), "A_c": float(c[PC.A_C]),
            "A_rod": float(c[PC.A_ROD]), "A_r": float(c[PC.A_R]), "a_v_c": float(const.block("v_c")[1]),
            "a_v_r": float(const.block("v_r")[1])}


def piston_shims(const: Constants) -> dict[str, float]:
    """The share of the ports each stack covers [-] and the shims' diameters on the seat [m], for ``derived``.

    Parameters
    ----------
    const : Constants
        The constants record of a set.
    """
    c = const.array
    return {"frac_c": float(c[PC.FRAC_C]), "frac_r": float(c[PC.FRAC_R]), "D_v_c": float(c[PC.D_V_C]),
            "D_v_r": float(c[PC.D_V_R])}


def piston_derived(const: Constants) -> dict[str, float]:
    """:func:`piston_areas` and :func:`piston_shims` together.

    Parameters
    ----------
    const : Constants
        The constants record of a set.
    """
    return {**piston_areas(const), **piston_shims(const)}


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def gas_column_pressure(s: float, L_gas0: float, c: np.ndarray) -> float:
    """p_gas = p_gas0 (L_gas0 / (L_gas0 - s))^kappa: a gas column of height L_gas0 behind a floating piston moved
    by s towards it, the polytropic law (4.20)."""
    return c[PC.P_GAS0] * (L_gas0 / (L_gas0 - s)) ** c[PC.KAPPA]


def gas_column_travel(p: float, L_gas0: float, c: np.ndarray) -> float:
    """The floating piston's travel s at which its gas column is at p (the inverse of :func:`gas_column_pressure`).

    Parameters
    ----------
    p : float
        The gas pressure [Pa].
    L_gas0 : float
        The gas column's height at full extension [m].
    c : numpy.ndarray
        The constants vector.
    """
    return float(L_gas0 * (1.0 - (c[PC.P_GAS0] / p) ** (1.0 / c[PC.KAPPA])))
