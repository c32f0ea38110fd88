"""One compiled entry point for every flow passage of a damper model: a block of constants per passage.

A model holds each of its passages (piston valves, bleed, base valve, check valve, adjusters) as one
block of :data:`BLOCK` floats in its constants vector, written by the component's ``block()`` method
(:mod:`.shim_stack`, :mod:`.bleed_needle`, :mod:`.orifice`, :mod:`.check_valve`, :mod:`.adjusters`).
The block starts with the component's flow law (:class:`FlowLaw`), the area and the hydraulic
diameter its Reynolds number (4.30) refers to; :func:`passage_flow` evaluates the law. A new valve law
is a new :class:`FlowLaw` member with its compiled branch here and a component that writes its block.
"""
from __future__ import annotations

import enum
import math

import numba
import numpy as np

from .._fast import FASTMATH
from .flow import constant_zeta_flow, quadratic_flow

BLOCK = 13
# positions inside a block shared by every law
LAW, AREA, D_H = 0, 1, 2


class FlowLaw(enum.IntEnum):
    """The flow law of a passage; its value is what the compiled code reads."""
    CLOSED = 0          #: passes nothing (a closed needle)
    SHIM = 1            #: shim stack: (4.32) with sum K = C1 + C2 (a_v/a_t,v)^2, a_t,v from the lift (B.6), (4.40)
    FIXED = 2           #: fixed throttle: (4.32) with a constant sum K, e.g. the needle of (4.34)-(4.36)
    CONSTANT_ZETA = 3   #: constant resistance coefficient, (4.33): the per-run estimation of Section 5.2
    PLATE = 4           #: preloaded plate with a stop (check valve, blow-off): SHIM above an opening pressure
    ORIFICE_GAP = 5     #: Reynolds-dependent port orifice + radial gap under the lifted shim (orifice_gap.py)


# PLATE: B, A2 (passage constants of (4.32)), G = k/(frac pi D) so that a_v/a_t = G/(dp - dp_open), C1, C2,
# lift per pascal, opening pressure, smallest area ratio (lift stop), largest lift
P_B, P_A2, P_G, P_C1, P_C2, P_YDP, P_DPOPEN, P_RMIN, P_YMAX = range(3, 12)
# FIXED: B, A2, sum K, geometric throttle area (for the discharge coefficient)
F_B, F_A2, F_SK, F_AT = 3, 4, 5, 6
# ORIFICE_GAP: viscous coefficient of the ports [Pa s/m3], turbulent port coefficient / rho, 1/(2 Cd_gap^2),
# curtain perimeter, laminar film coefficient 12 mu w / s, lift per pascal, preload lift, lift stop, the knee
# lift of a crossover stack and its second stage's lift per pascal over the first's (physics.shimstack_contact)
G_BV, G_AQ, G_INV2CDG2, G_PERIM, G_LAM, G_YDP, G_Y0, G_YMAX, G_YKNEE, G_KRATIO = range(3, 13)
# CONSTANT_ZETA: zeta, dp_lin
Z_ZETA, Z_DPLIN = 3, 4

ZETA_DP_LIN = 1.0e3      # Pa, see flow.constant_zeta_flow


def new_block(law: FlowLaw, area: float, d_h: float) -> np.ndarray:
    """A zeroed passage block of flow law *law* with its area and hydraulic diameter set.

    Parameters
    ----------
    law : FlowLaw
        The flow law.
    area : float
        Passage area [m^2].
    d_h : float
        Hydraulic diameter [m].
    """
    b = np.zeros(BLOCK)
    b[LAW], b[AREA], b[D_H] = float(law), area, d_h
    return b


def zeta_block(area: float, d_h: float, zeta: float) -> np.ndarray:
    """A constant-coefficient block (4.33) for a passage of area *area*: the fixed orifice's law.

    Parameters
    ----------
    area : float
        Passage area [m^2].
    d_h : float
        Hydraulic diameter [m].
    zeta : float
        Flow resistance coefficient (dimensionless).
    """
    b = new_block(FlowLaw.CONSTANT_ZETA, area, d_h)
    b[Z_ZETA], b[Z_DPLIN] = zeta, ZETA_DP_LIN
    return b


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def gap_lift(dp: float, c: np.ndarray, i: int) -> float:
    """Shim lift of the ORIFICE_GAP law: (B.6) with preload, the crossover's second stage above the knee, the stop."""
    y = dp * c[i + G_YDP] - c[i + G_Y0]
    if y > c[i + G_YKNEE]:
        y = c[i + G_YKNEE] + (y - c[i + G_YKNEE]) * c[i + G_KRATIO]
    return min(y, c[i + G_YMAX])


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def orifice_gap_flow(dp: float, inv_rho: float, c: np.ndarray, i: int) -> tuple[float, float]:
    """(Q, lift) of the ORIFICE_GAP law (physics.valves.orifice_gap): dp = A Q^2 + B Q solved for Q >= 0.

    Parameters
    ----------
    dp : float
        Pressure drop [Pa].
    inv_rho : float
        1 / rho [m^3/kg].
    c : numpy.ndarray
        The constants array holding the passage block.
    i : int
        Index in *c* where the block starts.

    Returns
    -------
    (float, float)
        Flow Q [m^3/s] and lift [m].
    """
    y = gap_lift(dp, c, i)
    if dp <= 0.0 or y <= 0.0:
        return 0.0, max(y, 0.0)
    a_t = c[i + G_PERIM] * y
    rho = 1.0 / inv_rho
    aq = rho * (c[i + G_AQ] + c[i + G_INV2CDG2] / (a_t * a_t))
    bv = c[i + G_BV] + c[i + G_LAM] / (y * y * y)
    return 2.0 * dp / (bv + math.sqrt(bv * bv + 4.0 * aq * dp)), y


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def throttle_area(dp: float, c: np.ndarray, i: int) -> float:
    """The geometric throttle area of the passage at c[i] at a drop dp: the smallest section the flow passes.

    Shim valves: min(a_v, a_t) with a_t the curtain of (4.40) (or of the orifice-gap law); a needle:
    min(a_b, a_t,b); a constant-coefficient passage: its area.

    Parameters
    ----------
    dp : float
        Pressure drop [Pa].
    c : numpy.ndarray
        The constants array holding the passage block.
    i : int
        Index in *c* where the block starts.

    Returns
    -------
    float
        The throttle area [m^2].
    """
    law = c[i + LAW]
    a = c[i + AREA]
    if dp <= 0.0:
        return 0.0
    if law == 1.0:
        return min(a, a * dp / c[i + P_G])
    if law == 4.0:
        dpe = dp - c[i + P_DPOPEN]
        if dpe <= 0.0:
            return 0.0
        return min(a, a / max(c[i + P_G] / dpe, c[i + P_RMIN]))
    if law == 5.0:
        y = gap_lift(dp, c, i)
        return min(a, c[i + G_PERIM] * y) if y > 0.0 else 0.0
    if law == 2.0:
        return c[i + F_AT] if c[i + F_AT] > 0.0 else a
    if law == 3.0:
        return a
    return 0.0


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def discharge_coefficient(q: float, dp: float, rho: float, c: np.ndarray, i: int) -> float:
    """Effective discharge coefficient Cd = Q / (a sqrt(2 dp / rho)), a the geometric throttle area (0 if shut).

    Parameters
    ----------
    q : float
        Volume flow [m^3/s].
    dp : float
        Pressure drop [Pa].
    rho : float
        Density [kg/m^3].
    c : numpy.ndarray
        The constants array holding the passage block.
    i : int
        Index in *c* where the block starts.
    """
    if dp <= 0.0 or q <= 0.0:          # the closed direction of a recorded row: no area to look up
        return 0.0
    a = throttle_area(dp, c, i)
    if a <= 0.0:
        return 0.0
    return q / (a * math.sqrt(2.0 * dp / rho))


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def passage_flow(dp: float, rho: float, inv_rho: float, c: np.ndarray, i: int) -> tuple[float, float]:
    """(Q >= 0, lift) of the passage whose block starts at c[i], for a pressure drop dp >= 0 upstream density rho.

    Parameters
    ----------
    dp : float
        Pressure drop, >= 0 [Pa].
    rho : float
        Upstream density [kg/m^3].
    inv_rho : float
        1 / rho [m^3/kg].
    c : numpy.ndarray
        The constants array holding the passage block.
    i : int
        Index in *c* where the block starts.

    Returns
    -------
    (float, float)
        Flow Q [m^3/s] and lift [m].
    """
    law = c[i + LAW]
    if law == 1.0:
        ratio = c[i + P_G] / dp
        q = quadratic_flow(dp, inv_rho, c[i + P_B], c[i + P_A2], c[i + P_C1] + c[i + P_C2] * ratio * ratio)
        return q, dp * c[i + P_YDP]
    if law == 4.0:
        dpe = dp - c[i + P_DPOPEN]
        if dpe <= 0.0:
            return 0.0, 0.0
        ratio = max(c[i + P_G] / dpe, c[i + P_RMIN])
        q = quadratic_flow(dp, inv_rho, c[i + P_B], c[i + P_A2], c[i + P_C1] + c[i + P_C2] * ratio * ratio)
        return q, min(dpe * c[i + P_YDP], c[i + P_YMAX])
    if law == 2.0:
        return quadratic_flow(dp, inv_rho, c[i + F_B], c[i + F_A2], c[i + F_SK]), 0.0
    if law == 5.0:
        return orifice_gap_flow(dp, inv_rho, c, i)
    if law == 3.0:
        return constant_zeta_flow(dp, c[i + AREA], rho, c[i + Z_ZETA], c[i + Z_DPLIN]), 0.0
    return 0.0, 0.0


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def passage_reynolds(q: float, rho: float, mu: float, c: np.ndarray, i: int) -> float:
    """Reynolds number (4.30) of a flow q through the passage at c[i] (0 for a passage without area).

    Parameters
    ----------
    q : float
        Volume flow [m^3/s].
    rho : float
        Density [kg/m^3].
    mu : float
        Dynamic viscosity [Pa*s].
    c : numpy.ndarray
        The constants array holding the passage block.
    i : int
        Index in *c* where the block starts.
    """
    a = c[i + AREA]
    if a <= 0.0:
        return 0.0
    return rho * q / a * c[i + D_H] / mu


def is_open(block: np.ndarray) -> bool:
    """Whether a passage block passes flow (its law is not CLOSED).

    Parameters
    ----------
    block : numpy.ndarray
        A passage block.
    """
    return block[LAW] != FlowLaw.CLOSED


def lift_per_pascal(block: np.ndarray) -> float:
    return float(block[P_YDP]) if block[LAW] in (FlowLaw.SHIM, FlowLaw.PLATE) else 0.0


__all__ = ["BLOCK", "FlowLaw", "passage_flow", "throttle_area", "discharge_coefficient", "orifice_gap_flow", "passage_reynolds", "new_block", "zeta_block", "ZETA_DP_LIN",
           "is_open", "math"]
