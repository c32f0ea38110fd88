"""Large shim deflections (Section 7.2): where the linear plate theory of Appendix B stops.

Appendix B and Section 7.2 state that the linear (Kirchhoff) shim equations hold
for tip deflections up to about one shim thickness. This module puts a number on
that for the bottom shim: it solves the axisymmetric von Karman equations of a
moderately large deflection for the same annular plate (clamped at b, free at a,
pressure dp from r_p to a) and compares its tip lift with the linear one.

Equations (w transverse, u radial displacement; N_r, N_theta membrane forces;
C = E t / (1 - nu^2), D = E t^3 / (12 (1 - nu^2))):

    eps_r = u' + w'^2 / 2,  eps_theta = u / r,  N_r = C (eps_r + nu eps_theta),
    N_theta = C (eps_theta + nu eps_r),  (r N_r)' = N_theta,
    2 pi r D (lap w)' = -F(r) + 2 pi r N_r w'      (F: pressure load outside r)

with w = w' = u = 0 at b and M_r = 0, N_r = 0 at the free edge a (the shear
condition there is built into the first integral). In the variables
x = r/a, W = w/t, U = u a/t^2, n = N_r a^2/D the problem depends only on
b/a, r_p/a, nu and the load P = dp a^4/(D t): the lift ratio y/t at which the
linear theory goes wrong by a given amount is the same for every shim thickness
and modulus of a given geometry.

What the membrane forces do: a free-edged annular plate bent up shortens its
outer circles unless they move in; the hoop compression this builds resists
further lift, so the linear theory overestimates the lift (underestimates k_s).
Buckling of the hoop-compressed rim (a wavy shim) and the contact between shims
beyond the line contacts of (B.1) are not modelled; the stack estimate applies
the bottom shim's ratio at the same tip lift (see :func:`stack_large_deflection`).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.integrate import solve_bvp

from ..errors import DamperlabError
from ..params.stack import Stack
from .plate import annular_plate_deflection
from .shimstack import solve_stack


@dataclasses.dataclass(frozen=True)
class LargeDeflection:
    """Tip lift of one shim by linear theory and by von Karman theory over a load sweep.

    linear[i] and nonlinear[i] are y/t at the same pressure; *pressures* holds
    dp in Pa where a dimensional shim was given (else the load parameter P).

    Parameters
    ----------
    pressures : numpy.ndarray
        dp [Pa] where a dimensional shim was given (else the load parameter P, dimensionless).
    linear : numpy.ndarray
        Tip lift ratio y/t by linear theory (dimensionless).
    nonlinear : numpy.ndarray
        Tip lift ratio y/t by von Karman theory (dimensionless).
    label : str
        A name for plots.
    """
    pressures: np.ndarray
    linear: np.ndarray
    nonlinear: np.ndarray
    label: str = ""

    def linear_error(self) -> np.ndarray:
        """How much the linear theory overestimates the lift: y_linear / y_von_Karman - 1."""
        return self.linear / self.nonlinear - 1.0

    def lift_at_error(self, error: float) -> float:
        """True lift ratio y/t at which the linear overestimate reaches *error* (e.g. 0.05); inf if never.

        Parameters
        ----------
        error : float
            The linear overestimate, a fraction (e.g. 0.05).
        """
        e = self.linear_error()
        if not np.any(e >= error):
            return math.inf
        i = int(np.flatnonzero(e >= error)[0])
        if i == 0:
            return float(self.nonlinear[0])
        return float(np.interp(error, e[i - 1:i + 1], self.nonlinear[i - 1:i + 1]))

    def error_at_linear_lift(self, ratio: float) -> float:
        """Linear overestimate where the *linear* theory predicts y/t = *ratio* (what Appendix B gives you).

        Parameters
        ----------
        ratio : float
            Linear lift ratio y/t (dimensionless).
        """
        if not ratio <= self.linear[-1]:
            raise DamperlabError(f"linear lift ratio {ratio:g} lies beyond the computed sweep (up to {self.linear[-1]:.3g})")
        return float(np.interp(ratio, np.concatenate([[0.0], self.linear]),
                               np.concatenate([[0.0], self.linear_error()])))

    def summary(self) -> dict:
        """JSON-ready: lift ratios at 5 % / 10 % linear overestimate and the overestimate at y = t."""
        return {"lift_over_thickness_at_5pct_error": self.lift_at_error(0.05),
                "lift_over_thickness_at_10pct_error": self.lift_at_error(0.10),
                "linear_overestimate_at_one_thickness": self.error_at_lift(1.0),
                "model": "axisymmetric von Karman plate, bottom shim (Section 7.2 estimate)"}

    def error_at_lift(self, ratio: float) -> float:
        """Linear overestimate at the true lift ratio y/t = *ratio* (interpolated within the sweep).

        Parameters
        ----------
        ratio : float
            True lift ratio y/t (dimensionless).
        """
        if not self.nonlinear[0] <= ratio <= self.nonlinear[-1]:
            raise DamperlabError(f"lift ratio {ratio:g} lies outside the computed sweep "
                                 f"{self.nonlinear[0]:.3g}..{self.nonlinear[-1]:.3g}")
        return float(np.interp(ratio, self.nonlinear, self.linear_error()))


def _rhs_factory(nu: float, xp: float):
    def rhs(x, Y, p):
        W, T, Phi, U, n = Y
        P = p[0]
        m = np.maximum(x, xp)
        return np.vstack([
            T,                                              # W' = Theta
            Phi - T / x,                                    # lap W = Theta' + Theta / x
            -P * (1.0 - m * m) / (2.0 * x) + n * T,         # first integral of the plate equation
            n / 12.0 - nu * U / x - 0.5 * T * T,            # u' from N_r and the stretched radial fibre
            (12.0 * (1.0 - nu * nu) * U / x + nu * n - n) / x,   # (r N_r)' = N_theta
        ])
    return rhs


def _bc(nu: float, beta: float):
    def bc(Ya, Yb, p):
        return np.array([Ya[0], Ya[1], Ya[3],                     # clamp: w = w' = u = 0
                         Yb[2] - (1.0 - nu) * Yb[1],              # free edge: M_r = 0 (x = 1)
                         Yb[4]])                                   # free edge: N_r = 0
    return bc


def von_karman_sweep(beta: float, xp: float, nu: float, loads: np.ndarray, *,
                     tol: float = 1e-6, nodes: int = 201) -> tuple[np.ndarray, np.ndarray]:
    """Tip lift ratio W(1) = y/t by linear and von Karman theory for each load parameter P = dp a^4/(D t).

    beta = b/a, xp = r_p/a. The loads are swept upward; each solution starts
    from the previous one (continuation), which keeps solve_bvp on the branch
    that starts at the flat plate.

    Parameters
    ----------
    beta : float
        b/a, clamp over outer radius (dimensionless).
    xp : float
        r_p/a, seat over outer radius (dimensionless).
    nu : float
        Poisson's ratio (dimensionless).
    loads : numpy.ndarray
        Load parameters P = dp a^4 / (D t), increasing (dimensionless).
    tol : float
        Tolerance of ``scipy.integrate.solve_bvp``.
    nodes : int
        Initial mesh nodes.
    """
    if not 0.0 < beta < xp < 1.0:
        raise DamperlabError(f"need 0 < b/a = {beta:g} < r_p/a = {xp:g} < 1 for the large-deflection estimate")
    x = np.linspace(beta, 1.0, nodes)
    x = np.sort(np.concatenate([x[np.abs(x - xp) > 0.25 * (1.0 - beta) / nodes], [xp]]))   # a node at r_p
    rhs_lin = _rhs_factory(nu, xp)
    # linear tip per unit P, from the same non-dimensional plate (D = 1, a = 1, t = 1, dp = 1)
    unit = float(annular_plate_deflection(1.0, beta, 1.0, 1.0, nu, pressure_from=xp))
    Y = np.zeros((5, x.size))
    lin, nonlin = [], []
    rhs = rhs_lin
    for P in np.asarray(loads, dtype=float):
        def f(xx, YY, P=P):
            return rhs(xx, YY, [P])
        sol = solve_bvp(f, lambda a, b: _bc(nu, beta)(a, b, None), x, Y, tol=tol, max_nodes=100_000)
        if not sol.success:
            raise DamperlabError(f"the von Karman solve did not converge at P = {P:g} ({sol.message})")
        x, Y = sol.x, sol.y
        lin.append(P * unit)
        nonlin.append(float(sol.y[0, -1]))
    return np.array(lin), np.array(nonlin)


def shim_large_deflection(b: float, r_p: float, a: float, t: float, E: float, nu: float, *,
                          max_linear_ratio: float = 3.0, points: int = 31) -> LargeDeflection:
    """Linear and von Karman tip lift of one shim for dp up to a linear lift of *max_linear_ratio* t.

    Parameters
    ----------
    b : float
        Clamp radius [m].
    r_p : float
        Seat radius [m].
    a : float
        Outer radius [m].
    t : float
        Thickness [m].
    E : float
        Young's modulus [Pa].
    nu : float
        Poisson's ratio (dimensionless).
    max_linear_ratio : float
        Largest linear lift ratio y/t of the sweep (dimensionless).
    points : int
        Pressures of the sweep.
    """
    D = E * t ** 3 / (12.0 * (1.0 - nu ** 2))
    unit = float(annular_plate_deflection(a, b, a, D, nu, pressure_from=r_p))   # m per Pa, linear
    dp = np.linspace(0.0, max_linear_ratio * t / unit, points + 1)[1:]
    P = dp * a ** 4 / (D * t)
    lin, nonlin = von_karman_sweep(b / a, r_p / a, nu, P)
    return LargeDeflection(pressures=dp, linear=lin, nonlinear=nonlin,
                           label=f"shim {2 * a * 1e3:g} x {t * 1e3:g} mm, b = {b * 1e3:g} mm, r_p = {r_p * 1e3:g} mm")


def stack_large_deflection(stack: Stack, **kw) -> LargeDeflection:
    """Estimate for a stack: the bottom shim's von Karman/linear ratio at the same lift ratio y/t_k.

    The pressures are rescaled to the stack: dp_stack = dp_shim * y_stack_per_Pa^-1 * y_shim_per_Pa, i.e.
    the pressure at which the *stack* reaches the same linear lift. This treats the stack's membrane
    stiffening like the bottom shim's at equal y/t_k: an estimate, since the upper shims are loaded at
    their rims and thinner shims stretch relatively more.

    Parameters
    ----------
    stack : Stack
        The shim stack.
    kw : Any
        Options of :func:`shim_large_deflection` (max_linear_ratio, points).
    """
    s0 = stack.shims[0]
    single = shim_large_deflection(stack.clamp_radius, stack.seat_radius, s0.radius, s0.thickness, stack.E, stack.nu,
                                   **kw)
    D = stack.E * s0.thickness ** 3 / (12.0 * (1.0 - stack.nu ** 2))
    y_single = float(annular_plate_deflection(s0.radius, stack.clamp_radius, s0.radius, D, stack.nu,
                                              pressure_from=stack.seat_radius))
    y_stack = solve_stack(stack, 1.0, points=2).tip_deflection
    return LargeDeflection(pressures=single.pressures * y_single / y_stack, linear=single.linear,
                           nonlinear=single.nonlinear, label=f"stack {stack.label} (bottom-shim estimate)")


__all__ = ["LargeDeflection", "von_karman_sweep", "shim_large_deflection", "stack_large_deflection"]
