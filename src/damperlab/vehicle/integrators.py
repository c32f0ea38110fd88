"""Compiled integrators of a ride: the half motorbike (6.16)-(6.18) with a damper model.

Three kernels, all fixed-step fourth-order Runge-Kutta (Section 6.2.4):

- :func:`ride_algebraic`: linear or look-up-table damper, the force an algebraic
  function of the damper's rate; vehicle step h = 1e-3 s (Section 6.2.4).
- ``ride_physical_single`` (per damper model, :func:`ride_kernels`): vehicle and damper states
  (the mono-tube's p_r, p_c) as one system at the damper's step h = 1e-4 s, as Section 6.2.4 does.
- ``ride_physical_subcycled`` (per damper model): the time-subcycling Section 7.2 recommends.
  The vehicle steps at H = 1e-3 s; inside each step the damper takes n_sub
  RK4 substeps of H/n_sub, driven by cubic Hermite kinematics of the swing arm
  between the step's ends. Per step: (1) predict the vehicle step with the
  damper force extrapolated linearly from the last half step; (2) integrate the
  damper over the step along the predicted kinematics, recording its force at
  H/2 and H; (3) redo the vehicle step with those forces at its RK4 stage
  times. Step (2)-(3) may be iterated (*iters*).

Each kernel advances the state arrays in place for *nsteps* steps from global
step *n0* (so a ride can run in chunks behind a progress bar) and writes one
output row per vehicle step (every *every* damper steps for the single-rate
kernel). A chamber pressure that falls below p_min is held there and counted,
as the damper solver does (:mod:`damperlab.solve.kernels`).

Every kernel adds the end stops' force (:func:`stop_force`: the top-out beyond x < 0, the bump stop beyond
x > x_max) to the damper's, evaluated from the vehicle's own state at each of its RK4 stages; inside the
stroke it is exactly 0.0, so a ride that stays inside is the ride without stops, bit for bit. The output
records the damper's own force F_N, the stops' F_stop_N (both negative in compression, (4.5)) and the
force pushing the eyes apart, F_d_N = -(F + F_stop - F_static).
"""
from __future__ import annotations

# numba caches this module's compiled code keyed on this file alone: a change of the passage blocks
# (physics.valves.passage.BLOCK, 13 floats since issue 11's crossover) needs an edit here to rebuild it
import math
from types import ModuleType

import numba
import numpy as np

from ..solve import codegen
from ..solve.kernels import solver_kernels
from .halfbike import ALPHA3, D_STOP, K_STOP, V_STOP, A, H, accelerations, damper_length, lever, sprung_acceleration

COLUMNS = ("t_s", "z_u_m", "alpha_2_rad", "dz_u_mps", "dalpha_2_radps", "z_r_m", "ddz_s_mps2",
           "x_m", "v_mps", "F_N", "F_d_N", "p_r_Pa", "p_c_Pa", "l_m", "F_stop_N")
NCOL = len(COLUMNS)
# dpar layout: damper data the kernels read; AL_IN_LO < alpha_2 < AL_IN_HI lies inside the stroke for sure
# (stroke_window), where the vehicle step skips the stops' kinematics
D_S, F_STATIC, L_EXT, X_MAX, AL_IN_LO, AL_IN_HI = range(6)
# stats layout: cavitation first time, chamber (1 rebound, 2 compression), count; non-finite flag
CAV_T, CAV_CHAMBER, CAV_COUNT, BAD = range(4)


@numba.njit(cache=True)
def road_height(t: float, speed: float, z: np.ndarray, dx: float) -> float:
    """z_r at time t: the profile at speed * t, linear between samples, level past its ends."""
    s = speed * t / dx
    if s <= 0.0:
        return z[0]
    i = int(s)
    if i >= z.shape[0] - 1:
        return z[z.shape[0] - 1]
    return z[i] + (s - i) * (z[i + 1] - z[i])


@numba.njit(cache=True)
def lut_eval(v: float, tv: np.ndarray, tf: np.ndarray) -> float:
    """Table force at rate v, linear inside, end slopes continued outside (as LookupTable.force)."""
    n = tv.shape[0]
    if v <= tv[0]:
        return tf[0] + (tf[1] - tf[0]) / (tv[1] - tv[0]) * (v - tv[0])
    if v >= tv[n - 1]:
        return tf[n - 1] + (tf[n - 1] - tf[n - 2]) / (tv[n - 1] - tv[n - 2]) * (v - tv[n - 1])
    i = np.searchsorted(tv, v) - 1
    return tf[i] + (tf[i + 1] - tf[i]) * (v - tv[i]) / (tv[i + 1] - tv[i])


@numba.njit(cache=True)
def kinematics(alpha: float, dalpha: float, vc: np.ndarray, l_ext: float) -> tuple[float, float]:
    """Damper compression x = L_ext - l and its rate x' = -l' = -(dl/dalpha_2) alpha_2'."""
    return l_ext - damper_length(alpha, vc), -lever(alpha, vc) * dalpha


@numba.njit(cache=True)
def stop_force(x: float, v: float, vc: np.ndarray, x_max: float) -> float:
    """The end stops' force along the damper [N], in the damper's sign (negative in compression, (4.5)).

    Beyond the stroke by d (d = -x at the top-out, x < 0; d = x - x_max at the bump stop) the elastomer pushes
    back with max(0, k_stop d (1 + (d / d_stop)^2) (1 + d' / v_stop)), d' the penetration rate: a progressive
    spring with Hunt-Crossley damping (damperlab.params.vehicle). Exactly 0.0 inside the stroke [0, x_max].

    Parameters
    ----------
    x : float
        Damper compression [m].
    v : float
        Compression rate [m/s], positive in compression.
    vc : numpy.ndarray
        The half bike's constants array (:meth:`damperlab.vehicle.halfbike.HalfBike.constants`, SI).
    x_max : float
        The damper's stroke [m].
    """
    if x < 0.0:
        d, dd, sign = -x, -v, 1.0               # top-out: pulls the eyes together (positive, as rebound)
    elif x > x_max:
        d, dd, sign = x - x_max, v, -1.0        # bump stop: pushes them apart (negative, as compression)
    else:
        return 0.0
    r = d / vc[D_STOP]
    f = vc[K_STOP] * d * (1.0 + r * r) * (1.0 + dd / vc[V_STOP])
    return sign * f if f > 0.0 else 0.0


def stroke_window(vc: np.ndarray, l_ext: float, x_max: float) -> tuple[float, float]:
    """Swing-arm angles (lo, hi) between which the damper lies inside its stroke for sure, 0 < x < x_max.

    l(alpha_2) of (6.4) grows with alpha_2 + alpha_3 on (0, pi): x = L_ext - l is 0 at acos((a^2 + h^2 - L_ext^2) /
    (2 a h)) - alpha_3 and x_max at the same with L_ext - x_max; the window is narrowed by 1e-9 rad, many roundings
    of the angle, so that the exact test x < 0 or x > x_max decides at its edges. (inf, -inf), an empty window,
    where the geometry gives no such angles.

    Parameters
    ----------
    vc : numpy.ndarray
        The half bike's constants array (SI).
    l_ext : float
        Fully extended damper length [m].
    x_max : float
        The damper's stroke [m].
    """
    a, h, a3 = vc[A], vc[H], vc[ALPHA3]
    cos_ends = [(a * a + h * h - length * length) / (2.0 * a * h) for length in (l_ext - x_max, l_ext)]
    if not all(-1.0 < c < 1.0 for c in cos_ends) or x_max <= 0.0:
        return math.inf, -math.inf
    lo, hi = (math.acos(c) - a3 for c in cos_ends)
    return lo + 1e-9, hi - 1e-9


def stop_energy(d, vc: np.ndarray):
    """The stops' spring energy at penetration *d* [J]: the integral of k_stop s (1 + (s / d_stop)^2) ds
    (vectorised).

    Parameters
    ----------
    d : array_like
        Penetration beyond the stroke's end [m], >= 0.
    vc : numpy.ndarray
        The half bike's constants array (SI).
    """
    d = np.asarray(d, dtype=float)
    return vc[K_STOP] * d * d / 2.0 * (1.0 + d * d / (2.0 * vc[D_STOP] ** 2))


def stop_penetration(energy: float, vc: np.ndarray) -> float:
    """The penetration [m] at which the stops' spring has taken *energy* [J] (:func:`stop_energy` inverted).

    Parameters
    ----------
    energy : float
        Energy the stop absorbs [J], >= 0.
    vc : numpy.ndarray
        The half bike's constants array (SI).
    """
    k, d2 = vc[K_STOP], vc[D_STOP] ** 2
    if k <= 0.0:
        return math.inf
    # k u / 2 + k u^2 / (4 d_stop^2) = E in u = d^2
    u = (-k / 2.0 + math.sqrt(k * k / 4.0 + k * energy / d2)) * 2.0 * d2 / k
    return math.sqrt(u)


@numba.njit(cache=True)
def _record(out, row, t, z_u, al, dz_u, dal, zr, ddz, dda, x, v, f, f_d, p_r, p_c, vc, f_stop):
    out[row, 0] = t
    out[row, 1] = z_u
    out[row, 2] = al
    out[row, 3] = dz_u
    out[row, 4] = dal
    out[row, 5] = zr
    out[row, 6] = sprung_acceleration(al, dal, ddz, dda, vc)
    out[row, 7] = x
    out[row, 8] = v
    out[row, 9] = f
    out[row, 10] = f_d
    out[row, 11] = p_r
    out[row, 12] = p_c
    out[row, 13] = damper_length(al, vc)
    out[row, 14] = f_stop


# ---------------------------------------------------------------- linear / look-up table

@numba.njit(cache=True)
def _alg_deriv(t, z_u, al, dz_u, dal, vc, road, dx, speed, kind, dpar, tv, tf):
    x, v = kinematics(al, dal, vc, dpar[L_EXT])
    f = -dpar[D_S] * v if kind == 0 else lut_eval(v, tv, tf)
    f_stop = stop_force(x, v, vc, dpar[X_MAX])
    f_d = -(f + f_stop - dpar[F_STATIC])
    zr = road_height(t, speed, road, dx)
    ddz, dda = accelerations(z_u, al, dz_u, dal, zr, f_d, vc)
    return ddz, dda, zr, x, v, f, f_d, f_stop


@numba.njit(cache=True)
def record_algebraic(out, row, t, y, vc, road, dx, speed, kind, dpar, tv, tf):
    ddz, dda, zr, x, v, f, f_d, f_stop = _alg_deriv(t, y[0], y[1], y[2], y[3], vc, road, dx, speed, kind, dpar,
                                                     tv, tf)
    _record(out, row, t, y[0], y[1], y[2], y[3], zr, ddz, dda, x, v, f, f_d, 0.0, 0.0, vc, f_stop)


@numba.njit(cache=True)
def ride_algebraic(y, n0, nsteps, h, vc, road, dx, speed, kind, dpar, tv, tf, out, row0, stats):
    """RK4 of (z_u, alpha_2, z_u', alpha_2') with a linear (kind 0) or table (kind 1) damper."""
    z_u, al, dz_u, dal = y[0], y[1], y[2], y[3]
    row = row0
    for n in range(n0, n0 + nsteps):
        t = n * h
        a1z, a1a, _, _, _, _, _, _ = _alg_deriv(t, z_u, al, dz_u, dal, vc, road, dx, speed, kind, dpar, tv, tf)
        z2, l2, dz2, dl2 = z_u + 0.5 * h * dz_u, al + 0.5 * h * dal, dz_u + 0.5 * h * a1z, dal + 0.5 * h * a1a
        a2z, a2a, _, _, _, _, _, _ = _alg_deriv(t + 0.5 * h, z2, l2, dz2, dl2, vc, road, dx, speed, kind, dpar, tv, tf)
        z3, l3, dz3, dl3 = z_u + 0.5 * h * dz2, al + 0.5 * h * dl2, dz_u + 0.5 * h * a2z, dal + 0.5 * h * a2a
        a3z, a3a, _, _, _, _, _, _ = _alg_deriv(t + 0.5 * h, z3, l3, dz3, dl3, vc, road, dx, speed, kind, dpar, tv, tf)
        z4, l4, dz4, dl4 = z_u + h * dz3, al + h * dl3, dz_u + h * a3z, dal + h * a3a
        a4z, a4a, _, _, _, _, _, _ = _alg_deriv(t + h, z4, l4, dz4, dl4, vc, road, dx, speed, kind, dpar, tv, tf)
        z_u += h / 6.0 * (dz_u + 2.0 * dz2 + 2.0 * dz3 + dz4)
        al += h / 6.0 * (dal + 2.0 * dl2 + 2.0 * dl3 + dl4)
        dz_u += h / 6.0 * (a1z + 2.0 * a2z + 2.0 * a3z + a4z)
        dal += h / 6.0 * (a1a + 2.0 * a2a + 2.0 * a3a + a4a)
        if not (math.isfinite(al) and math.isfinite(dz_u)):
            stats[BAD] = t + h
            break
        y[0], y[1], y[2], y[3] = z_u, al, dz_u, dal
        record_algebraic(out, row, t + h, y, vc, road, dx, speed, kind, dpar, tv, tf)
        row += 1
    return row


# ---------------------------------------------------------------- physical, subcycled

@numba.njit(cache=True)
def _forced_deriv(t, z_u, al, dz_u, dal, f, vc, road, dx, speed, dpar):
    """Vehicle accelerations with the damper force f (damper sign) given, and the stops' from this state."""
    if not dpar[AL_IN_LO] < al < dpar[AL_IN_HI]:     # maybe beyond the stroke: the stops' force (0.0 inside)
        x, v = kinematics(al, dal, vc, dpar[L_EXT])
        f = f + stop_force(x, v, vc, dpar[X_MAX])
    zr = road_height(t, speed, road, dx)
    return accelerations(z_u, al, dz_u, dal, zr, -(f - dpar[F_STATIC]), vc)


@numba.njit(cache=True)
def _vehicle_step(t, z_u, al, dz_u, dal, h, f0, fm, f1, vc, road, dx, speed, dpar):
    """One RK4 step of the vehicle with the damper force f0, fm, f1 at t, t + h/2, t + h."""
    a1z, a1a = _forced_deriv(t, z_u, al, dz_u, dal, f0, vc, road, dx, speed, dpar)
    z2, l2, dz2, dl2 = z_u + 0.5 * h * dz_u, al + 0.5 * h * dal, dz_u + 0.5 * h * a1z, dal + 0.5 * h * a1a
    a2z, a2a = _forced_deriv(t + 0.5 * h, z2, l2, dz2, dl2, fm, vc, road, dx, speed, dpar)
    z3, l3, dz3, dl3 = z_u + 0.5 * h * dz2, al + 0.5 * h * dl2, dz_u + 0.5 * h * a2z, dal + 0.5 * h * a2a
    a3z, a3a = _forced_deriv(t + 0.5 * h, z3, l3, dz3, dl3, fm, vc, road, dx, speed, dpar)
    z4, l4, dz4, dl4 = z_u + h * dz3, al + h * dl3, dz_u + h * a3z, dal + h * a3a
    a4z, a4a = _forced_deriv(t + h, z4, l4, dz4, dl4, f1, vc, road, dx, speed, dpar)
    return (z_u + h / 6.0 * (dz_u + 2.0 * dz2 + 2.0 * dz3 + dz4),
            al + h / 6.0 * (dal + 2.0 * dl2 + 2.0 * dl3 + dl4),
            dz_u + h / 6.0 * (a1z + 2.0 * a2z + 2.0 * a3z + a4z),
            dal + h / 6.0 * (a1a + 2.0 * a2a + 2.0 * a3a + a4a))


@numba.njit(cache=True)
def _hermite(s, h, y0, d0, y1, d1):
    """Cubic Hermite interpolant at s in [0, 1] of a step of length h."""
    return ((1.0 + 2.0 * s) * (1.0 - s) ** 2 * y0 + s * (1.0 - s) ** 2 * h * d0
            + s * s * (3.0 - 2.0 * s) * y1 + s * s * (s - 1.0) * h * d1)


@numba.njit(cache=True)
def _arm_kinematics(s, h, al0, dal0, dda0, al1, dal1, dda1, vc, l_ext):
    al = _hermite(s, h, al0, dal0, al1, dal1)
    dal = _hermite(s, h, dal0, dda0, dal1, dda1)
    return kinematics(al, dal, vc, l_ext)


# ---------------------------------------------------------------- physical damper: kernels per model

def ride_kernels(model) -> ModuleType:
    """The compiled physical-damper ride kernels of *model* (from ride_kernels.tmpl, see solve.codegen); they call
    the model's solver kernels' RK4 stiffness substeps (damperlab.solve.kernels.solver_kernels)."""
    solver = solver_kernels(model)       # loaded first: the ride kernels import its substeps
    text = codegen.template(__file__, "ride_kernels.tmpl").replace("SOLVER_MODULE", solver.__name__)
    return codegen.build("ride", text, model)
