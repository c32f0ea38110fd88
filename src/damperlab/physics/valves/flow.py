"""The loss law every flow passage follows, (4.30)-(4.33) (Sections 4.4-4.6).

Every flow path follows the total loss of (4.32),

    dp = (k * 64/Re * L/D + sum K) * rho * vbar^2 / 2,   vbar = Q/a,  Re = rho*vbar*D/mu,

which is a quadratic in Q. Algorithm 1 (Appendix C) solves it with the
textbook root; here the algebraically identical form

    Q = 4 a^2 dp / rho / (b + sqrt(b^2 + 8 sumK a^2 dp / rho)),  b = 64 k mu a L / (rho D^2)

is used because it stays exact when sum K -> infinity (a closed valve) and
does not cancel when the viscous term dominates.
"""
from __future__ import annotations

import math

import numba

from .._fast import FASTMATH
from ..geometry import port_area  # noqa: F401  (re-exported: valves.port_area)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def quadratic_flow(dp: float, inv_rho: float, B: float, A2: float, sum_K: float) -> float:
    """Q >= 0 of (4.32) with the passage constants B = 64 k mu a L / D^2 and A2 = 2 a^2.

    The hot-loop form of :func:`flow_from_dp`: B and A2 are computed once per
    passage (:func:`passage_constants`), so a call costs one root and one division.

    Parameters
    ----------
    dp : float
        Pressure drop [Pa].
    inv_rho : float
        1 / rho [m^3/kg].
    B : float
        64 k mu a L / D^2 [Pa*s*m].
    A2 : float
        2 a^2 [m^4].
    sum_K : float
        Sum of the loss coefficients (dimensionless).

    Returns
    -------
    float
        Q [m^3/s].
    """
    if dp <= 0.0:
        return 0.0
    b = B * inv_rho
    q2 = A2 * dp * inv_rho                      # 2 a^2 dp / rho
    return 2.0 * q2 / (b + math.sqrt(b * b + 4.0 * sum_K * q2))


def passage_constants(a: float, mu: float, D: float, L: float, k: float) -> tuple[float, float]:
    """(B, A2) of :func:`quadratic_flow` for a passage of area a, diameter D, length L, correction k.

    Parameters
    ----------
    a : float
        Passage area [m^2].
    mu : float
        Dynamic viscosity [Pa*s].
    D : float
        Passage diameter [m].
    L : float
        Passage length [m].
    k : float
        Laminar correction (dimensionless).

    Returns
    -------
    (float, float)
        B = 64 k mu a L / D^2 [Pa*s*m] and A2 = 2 a^2 [m^4].
    """
    return 64.0 * k * mu * a * L / (D * D), 2.0 * a * a


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def flow_from_dp(dp: float, a: float, rho: float, mu: float, D: float, L: float,
                 k: float, sum_K: float) -> float:
    """Volume flow Q >= 0 through a passage of area a for a pressure drop dp >= 0, from (4.32).

    Parameters
    ----------
    dp : float
        Pressure drop, >= 0 [Pa].
    a : float
        Passage area [m^2].
    rho : float
        Density [kg/m^3].
    mu : float
        Dynamic viscosity [Pa*s].
    D : float
        Passage diameter [m].
    L : float
        Passage length [m].
    k : float
        Laminar correction (dimensionless).
    sum_K : float
        Sum of the loss coefficients (dimensionless).

    Returns
    -------
    float
        Q [m^3/s].
    """
    return quadratic_flow(dp, 1.0 / rho, 64.0 * k * mu * a * L / (D * D), 2.0 * a * a, sum_K)






@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def constant_zeta_flow(dp: float, a: float, rho: float, zeta: float, dp_lin: float) -> float:
    """Flow with a constant resistance coefficient, Q = a zeta sqrt(2/rho) sqrt(dp) (4.33).

    Used for per-run estimation (Section 5.2). Below ``dp_lin`` the root is
    replaced by its secant through the origin, Q ~ dp/sqrt(dp_lin), a laminar
    limit that removes the infinite slope at dp = 0 (which no real orifice has
    and which would make the ODE infinitely stiff there).

    Parameters
    ----------
    dp : float
        Pressure drop [Pa].
    a : float
        Passage area [m^2].
    rho : float
        Density [kg/m^3].
    zeta : float
        Flow resistance coefficient (dimensionless).
    dp_lin : float
        Pressure drop below which the flow is linear in dp [Pa].

    Returns
    -------
    float
        Q [m^3/s].
    """
    if dp <= 0.0 or zeta <= 0.0:
        return 0.0
    s = math.sqrt(dp) if dp >= dp_lin else dp / math.sqrt(dp_lin)
    return a * zeta * math.sqrt(2.0 / rho) * s


def reynolds(Q, a, rho, D, mu):
    """Reynolds number (4.30) of a flow Q through area a of hydraulic diameter D.

    Parameters
    ----------
    Q : float or array_like
        Volume flow [m^3/s].
    a : float
        Passage area [m^2].
    rho : float
        Density [kg/m^3].
    D : float
        Hydraulic diameter [m].
    mu : float
        Dynamic viscosity [Pa*s].
    """
    return rho * (Q / a) * D / mu
