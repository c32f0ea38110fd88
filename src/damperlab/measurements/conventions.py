"""Sign conventions of the outputs and the static gas force (Section 4.1, (4.5); Section 2.2.2).

Inside damperlab the load-cell force is negative in compression, as (4.5)
(``thesis``). Dyno software shows it positive in compression (``dyno``): with
the velocity positive in compression too, the CVP then lies in the first and
third quadrants. Only the sign of the force differs; x and v are the same.

The static gas force (the gas charge pushing the rod out, A_rod (p_gas - p_0))
shifts a whole CVP or PVP. Measured from a cycle it is the mean of the forces
at the two zero-velocity reversals, BDC and TDC: there the damping force is
zero and the gas force, linear in x to first order, averages to its
mid-stroke value.

A damper dissipates: its force opposes the motion, so in the thesis'
convention the force while compressing (v > 0) lies below the force while
rebounding, whatever the gas force. :func:`stroke_forces` measures the two,
and a record where the order is reversed had its force recorded positive in
compression, or its position growing in extension. The record alone cannot
tell which of the two columns is flipped (flipping either gives the same
order, but they give different curves: a flipped position swaps the
compression and rebound branches of an asymmetric damper), so the commands
that read a record refuse it until the file's convention is stated
(:func:`damperlab.measurements.sanity.checked`) rather than guess.
"""
from __future__ import annotations

import numpy as np

from ..conventions import Convention, choose
from ..errors import DamperlabError
from .filtering import lowpass

#: the compression-stroke force must lie above the rebound-stroke force by this fraction of the force range for a
#: record to count as sign-flipped (a damper's two strokes differ by far more; noise and the gas force's slope by less)
FLIPPED_MARGIN = 0.1


def force_sign(convention: Convention) -> float:
    """+1 for the thesis' convention, -1 for the dyno's.

    Parameters
    ----------
    convention : Convention
        ``thesis`` (force negative in compression, (4.5)) or ``dyno`` (positive in compression), or its string;
        anything else is refused (:func:`damperlab.conventions.choose`).
    """
    return -1.0 if choose(Convention, convention, "--convention") is Convention.DYNO else 1.0


def describe(convention: Convention) -> str:
    """The convention in words, for metadata and sidecars.

    Parameters
    ----------
    convention : Convention
        ``thesis`` or ``dyno`` (or its string).
    """
    return ("force positive in compression, velocity positive in compression (dyno convention)"
            if choose(Convention, convention, "--convention") is Convention.DYNO else "force negative in compression, velocity positive in compression "
                                         "(the thesis' convention, (4.5))")


def stroke_forces(x: np.ndarray, F: np.ndarray, fs: float) -> tuple[float, float] | None:
    """Median forces [N] while compressing and while rebounding fast, (f_comp, f_reb), or None for a record too
    short or too still to say.

    "Fast" is above half the 95th percentile of the speed, from the position low-passed at 20 Hz (or a fifth
    of the sample rate); a long record is first thinned by block means (an anti-aliased copy of 200,000
    samples at most).

    Parameters
    ----------
    x : numpy.ndarray
        Rod position [m], positive in compression.
    F : numpy.ndarray
        Force [N].
    fs : float
        Sample rate [Hz].
    """

    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    k = max(1, x.size // 200_000)
    nb = x.size // k
    if nb < 64:
        return None
    xb = x[:nb * k].reshape(nb, k).mean(axis=1)
    Fb = F[:nb * k].reshape(nb, k).mean(axis=1)
    fsb = fs / k
    try:
        v = np.gradient(lowpass(xb, fsb, min(20.0, 0.2 * fsb)), 1.0 / fsb)
    except DamperlabError:
        return None
    fast = 0.5 * float(np.percentile(np.abs(v), 95))
    comp, reb = v > fast, v < -fast
    if not fast > 0 or comp.sum() < 10 or reb.sum() < 10:
        return None
    return float(np.median(Fb[comp])), float(np.median(Fb[reb]))


def flipped_sign(x: np.ndarray, F: np.ndarray, fs: float) -> tuple[float, float] | None:
    """(f_comp, f_reb) [N] of :func:`stroke_forces` when the force while compressing lies above the force while
    rebounding by more than :data:`FLIPPED_MARGIN` of the force range (the record's force looks positive in
    compression, or its position grows in extension), else None.

    Parameters
    ----------
    x : numpy.ndarray
        Rod position [m], positive in compression.
    F : numpy.ndarray
        Force [N], negative in compression if the record is in the thesis' convention (4.5).
    fs : float
        Sample rate [Hz].
    """
    sides = stroke_forces(x, F, fs)
    if sides is None:
        return None
    f_c, f_r = sides
    return sides if f_c - f_r > FLIPPED_MARGIN * float(np.ptp(F)) else None


def static_gas_force(x: np.ndarray, F: np.ndarray) -> float:
    """The static gas force of one averaged cycle [N], the model's sign: the mean of the forces at the two
    zero-velocity reversals.

    Each reversal is the vertex of a least-squares parabola through the position over +-5 % of the cycle
    around its least (BDC) or largest (TDC) sample, and the force is interpolated there: the force turns
    fastest at a reversal (tens of newtons a sample), so the sample of the noisy extreme alone moves the
    estimate by as much as a sample of the position's noise moves the extreme.

    Parameters
    ----------
    x : numpy.ndarray
        Rod position of one cycle [m] (periodic: the last sample is followed by the first).
    F : numpy.ndarray
        Force of the cycle [N].
    """
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    if x.size < 4 or not np.ptp(x) > 0:
        raise DamperlabError("the static gas force needs a cycle that moves")
    n = x.size
    half = max(1, int(round(0.05 * n)))
    u = np.arange(-half, half + 1)
    out = 0.0
    for k, sign in ((int(np.argmin(x)), 1.0), (int(np.argmax(x)), -1.0)):
        c = np.polyfit(u, x[(k + u) % n], 2)
        shift = float(np.clip(-c[1] / (2 * c[0]), -half, half)) if sign * c[0] > 0 else 0.0
        i = int(np.floor(shift))
        w = shift - i
        out += 0.5 * ((1.0 - w) * float(F[(k + i) % n]) + w * float(F[(k + i + 1) % n]))
    return out
