"""Appendix B's plate: the exact axisymmetric Kirchhoff solution of an annular shim clamped at b, free at a.

The plate solutions are what Young & Budynas tabulate as cases 1L and 2L of Table 11.2, the source the thesis
cites: because the outer edge is free, the shear force is statically known, 2 pi r V(r) = load outside r, so
on every piece between load discontinuities

    w(r) = C1 + C2 r^2 + C3 ln r - F/(8 pi D) r^2 (ln r - 1) - B r^4/(64 pi D)

for a load outside r of F + B r^2; the constants follow from w = w' = 0 at b, continuity of w, w', w'' at
each load radius and zero radial moment at the free edge (:func:`annular_plate_deflection`). Every shim of a
stack is such a plate with flexural rigidity D_i = E t_i^3 / (12 (1 - nu^2))
(:meth:`damperlab.params.stack.Stack.rigidities`); :mod:`damperlab.physics.shimstack` couples them.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def _plate_constants(beta: float, nu: float, breaks: Sequence[float],
                     loads: Sequence[tuple[float, float]]) -> np.ndarray:
    """Constants (C1, C2, C3) of each piece of the dimensionless plate rho in [beta, 1].

    Piece i spans breaks[i]..breaks[i+1] and carries the load outside rho
    F(rho) = A_i + B_i rho^2 (loads[i] = (A_i, B_i)); the equation is
    d/drho lap(w) = -F / (2 pi rho).
    """
    n = len(loads)
    M = np.zeros((3 * n, 3 * n))
    rhs = np.zeros(3 * n)

    def rows(x: float, i: int) -> tuple[np.ndarray, np.ndarray]:
        # value, first and second derivative of [1, rho^2, ln rho] and of the particular part
        basis = np.array([[1.0, x * x, math.log(x)], [0.0, 2.0 * x, 1.0 / x], [0.0, 2.0, -1.0 / (x * x)]])
        return basis, _particular(np.array([x]), *loads[i])[:, 0]

    B0, P0 = rows(beta, 0)                      # clamped edge: w = w' = 0
    M[0, 0:3], rhs[0] = B0[0], -P0[0]
    M[1, 0:3], rhs[1] = B0[1], -P0[1]
    row = 2
    for i in range(1, n):                       # continuity of w, w', w'' at each load radius
        Bl, Pl = rows(breaks[i], i - 1)
        Br, Pr = rows(breaks[i], i)
        for d in range(3):
            M[row, 3 * (i - 1):3 * i] = Bl[d]
            M[row, 3 * i:3 * i + 3] = -Br[d]
            rhs[row] = Pr[d] - Pl[d]
            row += 1
    Bn, Pn = rows(1.0, n - 1)                   # free edge: M_r ~ w'' + nu w'/rho = 0
    M[row, 3 * (n - 1):] = Bn[2] + nu * Bn[1]
    rhs[row] = -(Pn[2] + nu * Pn[1])
    return np.linalg.solve(M, rhs).reshape(n, 3)


def _particular(x: np.ndarray, A: float, B: float) -> np.ndarray:
    """Particular solution of d/drho lap(w) = -(A + B rho^2)/(2 pi rho) and its two derivatives."""
    lx = np.log(x)
    w = -A / (8 * math.pi) * x * x * (lx - 1.0) - B * x ** 4 / (64 * math.pi)
    w1 = -A / (8 * math.pi) * x * (2.0 * lx - 1.0) - B * x ** 3 / (16 * math.pi)
    w2 = -A / (8 * math.pi) * (2.0 * lx + 1.0) - 3.0 * B * x * x / (16 * math.pi)
    return np.array([w, w1, w2])


def annular_plate_deflection(r: float | np.ndarray, b: float, a: float, D: float, nu: float, *,
                             ring_radius: float | None = None,
                             pressure_from: float | None = None) -> np.ndarray:
    """Deflection w(r) of an annular plate clamped at b, free at a, under a unit load.

    Exactly one load: ``ring_radius=r0`` is a ring line load of 1 N in total
    at r0 in (b, a] (Young & Budynas Table 11.2 case 1L); ``pressure_from=r0``
    is a uniform pressure of 1 Pa on r0..a (case 2L, the bottom shim of (B.4)).
    w is positive in the load's direction; r may be an array within [b, a].

    Parameters
    ----------
    r : float or numpy.ndarray
        Radii within b..a (both included) [m].
    b : float
        Clamp (inner) radius [m].
    a : float
        Outer (free) radius [m].
    D : float
        Flexural rigidity E t^3 / (12 (1 - nu^2)) [N*m].
    nu : float
        Poisson's ratio (dimensionless).
    ring_radius : float, optional
        Radius of a ring line load of 1 N in total [m].
    pressure_from : float, optional
        Inner radius of a uniform pressure of 1 Pa on r0..a [m].

    Returns
    -------
    numpy.ndarray
        Deflection w(r) [m] under the unit load (positive in its direction).
    """
    if (ring_radius is None) == (pressure_from is None):
        raise ValueError("give exactly one of ring_radius and pressure_from")
    beta = b / a
    rho = np.clip(np.asarray(r, dtype=float) / a, beta, 1.0)
    if ring_radius is not None:
        r0 = ring_radius / a
        breaks, loads, scale = ([beta, 1.0], [(1.0, 0.0)], a * a / D) if r0 >= 1.0 - 1e-12 else \
            ([beta, r0, 1.0], [(1.0, 0.0), (0.0, 0.0)], a * a / D)
    else:
        assert pressure_from is not None
        r0 = pressure_from / a
        breaks, loads, scale = [beta, r0, 1.0], [(math.pi * (1.0 - r0 * r0), 0.0), (math.pi, -math.pi)], a ** 4 / D
    C = _plate_constants(beta, nu, breaks, loads)
    piece = np.clip(np.searchsorted(np.asarray(breaks), rho, side="right") - 1, 0, len(loads) - 1)
    w = np.zeros_like(rho)
    for i, (A, B) in enumerate(loads):
        m = piece == i
        x = rho[m]
        w[m] = C[i, 0] + C[i, 1] * x * x + C[i, 2] * np.log(x) + _particular(x, A, B)[0]
    return w * scale


def _ring_constants(beta: float, nu: float, r0: np.ndarray) -> np.ndarray:
    """Constants (C1, C2, C3) of both pieces of the dimensionless plate under a unit ring load at each rho = r0:
    the system of :func:`_plate_constants` with the load radius as a batch dimension, shape (len(r0), 2, 3).

    Load outside rho: 1 inside the ring, 0 outside it; a ring at the rim is a second piece of zero length whose
    continuity conditions repeat the first piece's free edge.
    """
    m = r0.size
    Bb = _basis(np.array([beta]))[0]
    Pb = _inner_particular(np.array([beta]))[0]
    Br, Pr = _basis(r0), _inner_particular(r0)
    B1 = _basis(np.array([1.0]))[0]
    M = np.zeros((m, 6, 6))
    rhs = np.zeros((m, 6))
    M[:, 0, 0:3], rhs[:, 0] = Bb[0], -Pb[0]              # clamped edge: w = w' = 0
    M[:, 1, 0:3], rhs[:, 1] = Bb[1], -Pb[1]
    M[:, 2:5, 0:3] = Br                                  # continuity of w, w', w'' at the ring
    M[:, 2:5, 3:6] = -Br
    rhs[:, 2:5] = -Pr
    M[:, 5, 3:6] = B1[2] + nu * B1[1]                   # free edge: M_r ~ w'' + nu w'/rho = 0 (no load outside)
    return np.linalg.solve(M, rhs[..., None])[..., 0].reshape(m, 2, 3)


_K_RING = -1.0 / (8.0 * math.pi)     # the inner piece's particular part under a unit ring load (A = 1, B = 0)


def _basis(x: np.ndarray) -> np.ndarray:
    """(len(x), 3 derivatives, 3 functions): w, w', w'' of [1, rho^2, ln rho]."""
    one, zero = np.ones_like(x), np.zeros_like(x)
    return np.stack([np.stack([one, x * x, np.log(x)], -1), np.stack([zero, 2.0 * x, 1.0 / x], -1),
                     np.stack([zero, 2.0 * one, -1.0 / (x * x)], -1)], 1)


def _inner_particular(x: np.ndarray) -> np.ndarray:
    """(len(x), 3): w, w', w'' of the inner piece's particular part under a unit ring load (:func:`_particular`)."""
    lx = np.log(x)
    return np.stack([_K_RING * x * x * (lx - 1.0), _K_RING * x * (2.0 * lx - 1.0), _K_RING * (2.0 * lx + 1.0)], -1)


def ring_load_deflections(r: np.ndarray, b: float, a: float, D: float, nu: float, ring_radii: np.ndarray) -> np.ndarray:
    """w(r) under each of several unit ring loads: column c is :func:`annular_plate_deflection` with ring_radius
    ring_radii[c], all solved at once.

    The same solution (Young & Budynas case 1L) with the load radius as a batch dimension (:func:`_ring_constants`),
    so numpy solves the 6 x 6 systems of all loads in one call instead of building each in Python. A shim's
    compliance matrix takes one call per shim instead of one per contact point (the
    :mod:`~damperlab.physics.shimstack_contact` assembly: 20 times faster on a bundled stack, measured).

    Parameters
    ----------
    r : numpy.ndarray
        Radii within b..a (both included; clipped to it) [m].
    b : float
        Clamp (inner) radius [m].
    a : float
        Outer (free) radius [m].
    D : float
        Flexural rigidity E t^3 / (12 (1 - nu^2)) [N*m].
    nu : float
        Poisson's ratio (dimensionless).
    ring_radii : numpy.ndarray
        Radii of the unit ring loads (1 N in total each), in (b, a] [m].

    Returns
    -------
    numpy.ndarray
        Deflections, shape (len(r), len(ring_radii)) [m] (positive in the load's direction).
    """
    beta = b / a
    rho = np.clip(np.asarray(r, dtype=float) / a, beta, 1.0)
    r0 = np.minimum(np.asarray(ring_radii, dtype=float) / a, 1.0)
    C = _ring_constants(beta, nu, r0)
    outer = rho[:, None] >= r0[None, :]                  # the piece each radius lies in, per load
    Cp = np.where(outer[..., None], C[None, :, 1, :], C[None, :, 0, :])      # (len(r), m, 3)
    x = rho[:, None]
    w = Cp[..., 0] + Cp[..., 1] * x * x + Cp[..., 2] * np.log(x) + np.where(outer, 0.0, _K_RING * x * x * (np.log(x) - 1.0))
    return w * (a * a / D)


def clamp_curvature(b: float, a: float, D: float, nu: float, *, ring_radii: np.ndarray | None = None,
                    pressure_from: float | None = None) -> np.ndarray:
    """Curvature d^2w/dr^2 at the clamp radius b under unit loads: a unit ring load at each of *ring_radii*
    (Table 11.2 case 1L), or 1 Pa on pressure_from..a (case 2L, the bottom shim of (B.4)).

    At the clamp w' = 0, so the radial bending moment per unit length is M_r = -D (w'' + nu w'/r) = -D w''(b)
    and the bending stress at the shim's faces sigma_r = 6 M_r / t^2 (Young & Budynas, Section 11.2): the
    largest stress of an annular shim clamped at its bore and free at its rim. From the same constants as the
    deflections (:func:`annular_plate_deflection`, :func:`ring_load_deflections`), so the stress is that of the
    deflected shape the stack model solves.

    Parameters
    ----------
    b : float
        Clamp (inner) radius [m].
    a : float
        Outer (free) radius [m].
    D : float
        Flexural rigidity E t^3 / (12 (1 - nu^2)) [N*m].
    nu : float
        Poisson's ratio (dimensionless).
    ring_radii : numpy.ndarray, optional
        Radii of unit ring loads (1 N in total each) in (b, a] [m].
    pressure_from : float, optional
        Inner radius of a uniform pressure of 1 Pa on r0..a [m].

    Returns
    -------
    numpy.ndarray
        w''(b) [1/m per N] for each ring load, or a one-element array [1/m per Pa] for the pressure.
    """
    if (ring_radii is None) == (pressure_from is None):
        raise ValueError("give exactly one of ring_radii and pressure_from")
    beta = b / a
    if ring_radii is not None:
        r0 = np.minimum(np.atleast_1d(np.asarray(ring_radii, dtype=float)) / a, 1.0)
        C0 = _ring_constants(beta, nu, r0)[:, 0, :]
        w2 = 2.0 * C0[:, 1] - C0[:, 2] / (beta * beta) + _K_RING * (2.0 * math.log(beta) + 1.0)
        return w2 / D                                   # w = (a^2/D) w_hat(r/a): w'' = w_hat'' / D
    assert pressure_from is not None
    r0p = pressure_from / a
    loads = [(math.pi * (1.0 - r0p * r0p), 0.0), (math.pi, -math.pi)]
    C = _plate_constants(beta, nu, [beta, r0p, 1.0], loads)
    w2 = 2.0 * C[0, 1] - C[0, 2] / (beta * beta) + _particular(np.array([beta]), *loads[0])[2, 0]
    return np.array([w2 * a * a / D])                  # w = (a^4/D) w_hat(r/a): w'' = a^2 w_hat'' / D

__all__ = ["annular_plate_deflection", "ring_load_deflections", "clamp_curvature"]
