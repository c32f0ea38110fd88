"""The readable reference of the damper right-hand side: Algorithm 1 of Appendix C in plain Python.

Transcribed line by line from the parameter set, independent of the compiled
code in :mod:`damperlab.models.monotube_emulsion` (own areas, own density and
modulus, the textbook root of the quadratic of line 13). A test ties the two;
the benchmarks time it as the plain-Python baseline. Deviations shared with the
compiled model: V_r = A_r x + V_r_dead and per-direction orifice diameters.
"""
from __future__ import annotations

import math

from .shimstack import resolve_stiffness
from .valves import needle_throttle_area


def algorithm1(x, xdot, p_r, p_c, P):
    """(dp_r/dt, dp_c/dt, F) of Algorithm 1 and (4.5) for parameter set P at rod position x, velocity xdot."""
    A_c = math.pi * P.D_c ** 2 / 4
    A_rod = math.pi * P.D_rod ** 2 / 4
    A_r = A_c - A_rod
    V_0 = A_c * (P.L_0 - P.L_wp)
    V_gas0 = A_c * P.L_gas0
    V_r = A_r * x + P.V_r_dead                                   # line 2 (+ dead volume)
    V_gas = V_gas0 * (P.p_gas0 / p_c) ** (1 / P.kappa)           # line 3
    V_c = V_0 - V_r - V_gas - A_rod * x                          # line 4

    def rho(p):                                                  # lines 5-6
        return 1 / (P.f_m / (P.rho_gas0 * (p / P.p_0) ** (1 / P.kappa))
                    + (1 - P.f_m) / (P.rho_l0 * (1 + (p - P.p_0) / P.beta_l)))

    def beta(p):                                                 # lines 7-8
        return rho(p) ** -1 / (P.f_m / (P.kappa * p * P.rho_gas0 * (p / P.p_0) ** (1 / P.kappa))
                               + P.beta_l * (1 - P.f_m) / (P.rho_l0 * (P.beta_l + (p - P.p_0)) ** 2))

    rho_r, rho_c, beta_r, beta_c = rho(p_r), rho(p_c), beta(p_r), beta(p_c)
    a_b = math.pi * P.D_b ** 2 / 4
    a_tb = needle_throttle_area(P.n_c, P.P, P.theta, P.D_b)

    def quad(k, a, D, L, rho_up, sumK, dp):
        b = k * 64 * a * P.mu / (rho_up * D) * L / D
        return (-b + math.sqrt(b * b + 4 * a * a * 2 / rho_up * sumK * dp)) / (2 * sumK)

    Q_rc = Q_cr = 0.0
    if p_c > p_r:                                                # lines 9-21
        a_v = P.n_v_c * math.pi * P.D_wp ** 2 / 4
        y = (p_c - p_r) * a_v / resolve_stiffness(P, "compression", a_v)
        a_t = P.n_v_c / (P.n_v_c + P.n_v_r) * math.pi * P.D_v_c * y
        Q_v = quad(P.k_v_c, a_v, P.D_wp, P.L_wp, rho_c, P.C1_v_c + P.C2_v_c * (a_v / a_t) ** 2, p_c - p_r)
        Q_b = quad(P.k_b_c, a_b, P.D_b, P.L_b, rho_c, P.C1_b_c + P.C2_b_c * (a_b / a_tb) ** 2, p_c - p_r) if P.n_c > 0 else 0.0
        Q_cr = Q_v + Q_b
    elif p_r > p_c:                                              # lines 22-34
        a_v = P.n_v_r * math.pi * P.D_wp_r ** 2 / 4
        y = (p_r - p_c) * a_v / resolve_stiffness(P, "rebound", a_v)
        a_t = P.n_v_r / (P.n_v_c + P.n_v_r) * math.pi * P.D_v_r * y
        Q_v = quad(P.k_v_r, a_v, P.D_wp_r, P.L_wp, rho_r, P.C1_v_r + P.C2_v_r * (a_v / a_t) ** 2, p_r - p_c)
        Q_b = quad(P.k_b_r, a_b, P.D_b, P.L_b, rho_r, P.C1_b_r + P.C2_b_r * (a_b / a_tb) ** 2, p_r - p_c) if P.n_c > 0 else 0.0
        Q_rc = Q_v + Q_b
    m_c = rho_r * Q_rc - rho_c * Q_cr                             # line 39
    m_r = rho_c * Q_cr - rho_r * Q_rc                             # line 40
    dp_r = beta_r / V_r * (m_r / rho_r - A_r * xdot)              # line 41
    k = P.kappa
    dp_c = (k * beta_c * p_c ** (1 / k + 1) / (k * V_c * p_c ** (1 / k + 1) + beta_c * V_gas0 * P.p_gas0 ** (1 / k))
            * (m_c / rho_c + A_c * xdot))                         # line 42
    F = p_r * A_r - p_c * A_c + P.p_0 * A_rod + P.m_t * P.g     # (4.5)
    return dp_r, dp_c, F


def rk4_reference(P, excitation, dt: float, t_end: float, p0: tuple[float, float], motion=None):
    """Plain-Python fixed-step RK4 of :func:`algorithm1` (the benchmarks' interpreted baseline).

    *motion* is an optional callable t -> (x, xdot) in plain Python floats; without it the
    excitation's (vectorised, numpy) position and velocity are called at every stage.
    """
    if motion is None:
        def motion(t):
            return excitation.position(t)[0], excitation.velocity(t)[0]
    p_r, p_c = p0
    t = 0.0
    out = []
    for n in range(int(round(t_end / dt))):
        t = n * dt
        x0, v0 = motion(t)
        xm, vm = motion(t + dt / 2)
        x1, v1 = motion(t + dt)
        k1 = algorithm1(x0, v0, p_r, p_c, P)
        k2 = algorithm1(xm, vm, p_r + dt / 2 * k1[0], p_c + dt / 2 * k1[1], P)
        k3 = algorithm1(xm, vm, p_r + dt / 2 * k2[0], p_c + dt / 2 * k2[1], P)
        k4 = algorithm1(x1, v1, p_r + dt * k3[0], p_c + dt * k3[1], P)
        p_r += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        p_c += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        out.append((t + dt, p_r, p_c))
    return out
