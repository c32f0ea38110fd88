"""Cycle finding in periodic rig records (Section 3.4.2): the excitation frequency and each cycle's start.

The frequency is given, or estimated from the mid-stroke crossings of the position (:func:`estimate_frequency`,
checked against the fundamental fitted to the position by least squares). Cycles are phased so that each starts
at bottom dead centre (BDC, the extended end of a sine, Fig. 2.5): the phase of the fundamental
(:func:`bdc_phase`), or, for a motion that is not a sine at a constant frequency (a crank dyno's), the
position's least value of each cycle (:func:`bdc_times`). The averaging itself is
:mod:`damperlab.measurements.averaging`.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import DamperlabError

#: least share of the position's variance the fitted fundamental must hold for a detected frequency
#: (a sine: 1, a triangle: 0.986, a square wave: 0.81; white noise: about 2 / samples)
MIN_FUNDAMENTAL_SHARE = 0.5
#: samples handled at a time on long records (cycles stacked, fits summed): the working memory beyond the
#: record and its averaged cycles
BLOCK = 1 << 20


def crossing_frequency(t: np.ndarray, x: np.ndarray, still_hint: str, find_what: str) -> float:
    """Frequency [Hz] from the first and last upward mid-stroke crossings of the position; a position that
    does not move, or crosses fewer than twice, is refused (the message ends with *still_hint* / names
    *find_what*).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    x : numpy.ndarray
        Rod position [m].
    still_hint : str
        The end of the message for a position that does not move.
    find_what : str
        What the crossings were to find, for the message of too few crossings.
    """
    lo, hi = _range(x)
    if not hi > lo:
        raise DamperlabError(f"the position does not move, so no cycles can be found{still_hint}")
    ups = _up_crossings(t, x, lo, hi)
    if len(ups) < 2:
        raise DamperlabError(f"the position crosses mid-stroke upwards {len(ups)} time(s); at least two cycles "
                             f"are needed to find {find_what}")
    return float((len(ups) - 1) / (ups[-1] - ups[0]))


def estimate_frequency(t: np.ndarray, x: np.ndarray) -> float:
    """Excitation frequency [Hz] from the upward mid-stroke crossings of the position.

    Refused when a sine at that frequency holds less than ``MIN_FUNDAMENTAL_SHARE``
    of the position's variance: the position does not follow a periodic excitation.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    x : numpy.ndarray
        Rod position [m].
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    freq = crossing_frequency(t, x, "; give the frequency (--freq)", "the frequency (or give it with --freq)")
    # the crossings of noise (a position that stands still, rounding errors of a filtered constant) give a
    # frequency too: accept it only if the fundamental at that frequency carries most of the motion
    _fundamental(t, x, freq, "the frequency its mid-stroke crossings give",
                 "give the excitation frequency (--freq) if it is one")
    return freq


def _up_crossings(t: np.ndarray, x: np.ndarray, lo: float, hi: float) -> list[float]:
    """Times of the upward mid-stroke crossings (linearly interpolated), one per cycle.

    A crossing counts only if the position went below mid - 10 % of the stroke
    since the last counted one, so that noise near mid-stroke makes no extra
    crossings. Works on index lists (the runs below the low mark and the
    candidate crossings), so a long record needs no full-length integer arrays.
    """
    mid = 0.5 * (lo + hi)
    below = x < mid - 0.1 * (hi - lo)
    change = np.flatnonzero(below[1:] != below[:-1]) + 1          # where a run below the mark starts or ends
    bounds = np.concatenate([[0], change, [x.size]])
    first_below = bool(below[0])
    del below
    # runs alternate: [bounds[j], bounds[j + 1]) is below the mark for j = 0, 2, ... when x starts below it
    j0 = 0 if first_below else 1
    starts, ends = bounds[j0:-1:2], bounds[j0 + 1::2]
    cand = np.flatnonzero((x[:-1] <= mid) & (x[1:] > mid))
    ups: list[float] = []
    prev = -1
    for i in cand:
        # the crossing counts if a sample in (prev, i] lies below the mark: the first run ending after prev + 1
        k = int(np.searchsorted(ends, prev + 1, side="right"))
        if k < starts.size and starts[k] <= i:
            ups.append(float(t[i] + (mid - x[i]) * (t[i + 1] - t[i]) / (x[i + 1] - x[i])))
            prev = int(i)
    return ups


def sample_step(t: np.ndarray) -> float:
    """The sampling step [s]: the median step of the first BLOCK samples (the whole record when shorter; no
    full-length copies of a long one).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    """
    return float(np.median(np.diff(t[:BLOCK + 1])))


def _range(x: np.ndarray) -> tuple[float, float]:
    """The 1st and 99th percentiles of x (of every k-th sample of a long record: it only places the mid-line)."""
    step = max(1, x.size // BLOCK)
    lo, hi = np.percentile(x[::step], [1.0, 99.0])
    return float(lo), float(hi)


def _fundamental(t: np.ndarray, x: np.ndarray, freq: float, what: str, fix: str) -> tuple[float, float]:
    """(a, b) of the least-squares fit c + a cos wt + b sin wt to the position; refused when that sine holds
    less than ``MIN_FUNDAMENTAL_SHARE`` of the position's variance (*what* names the frequency, *fix* the cure)."""
    w = 2.0 * math.pi * freq
    # least squares by normal equations summed over blocks: no (n, 3) basis for a long record
    G = np.zeros((3, 3))
    r = np.zeros(3)
    xm = float(np.mean(x))
    ss = 0.0
    block = max(BLOCK // 4, 1)
    for a in range(0, t.size, block):
        tb, xb = t[a:a + block], x[a:a + block] - xm
        B = np.stack([np.ones_like(tb), np.cos(w * tb), np.sin(w * tb)])
        G += B @ B.T
        r += B @ xb
        ss += float(xb @ xb)
    coef = np.linalg.solve(G, r) if np.linalg.cond(G) < 1e12 else np.linalg.lstsq(G, r, rcond=None)[0]
    rss = max(ss - 2.0 * float(coef @ r) + float(coef @ G @ coef), 0.0)
    var = ss / t.size
    share = 1.0 - (rss / t.size) / var if var > 0.0 else 0.0
    if share < MIN_FUNDAMENTAL_SHARE:
        raise DamperlabError(f"the position is not periodic at {freq:.4g} Hz ({what}): a sine at that frequency "
                             f"holds only {share:.0%} of its variance (a periodic excitation: over "
                             f"{MIN_FUNDAMENTAL_SHARE:.0%}); {fix}")
    return float(coef[1]), float(coef[2])


def bdc_phase(t: np.ndarray, x: np.ndarray, freq: float, what: str = "given") -> float:
    """Time of the first BDC (minimum of the fitted fundamental) from t[0] on.

    Refused when the position is not periodic at *freq* (see :func:`_fundamental`);
    *what* says where the frequency came from, for the message.

    A BDC less than half a sample before t[0] counts as at t[0] (it is
    returned as is, a hair before): a record that starts at BDC keeps its
    first cycle although the fitted phase puts BDC a rounding error early.
    """
    w = 2.0 * math.pi * freq
    a, b = _fundamental(t, x, freq, what, "check the excitation frequency (--freq, or freq_hz in the file)")
    period = 1.0 / freq
    t_min = (math.atan2(b, a) + math.pi) / w
    after = (t_min - t[0]) % period
    if after > period - 0.5 * float(t[1] - t[0]):
        after -= period
    return float(t[0] + after)



def bdc_times(t: np.ndarray, x: np.ndarray, period_estimate: float) -> np.ndarray:
    """Times of the full-extension extremes (minima of x: bottom dead centre, Fig. 2.5), one per cycle.

    Between two upward mid-stroke crossings the position passes its maximum and
    then its minimum; the minimum's sample is refined by a least-squares parabola
    over +-5 % of the period, which averages the noise and lands between samples.

    A BDC at either end of the record (the record starts or ends at full
    extension, or so close to it that the parabola has no room) is placed one
    period of its neighbouring cycles before the first refined BDC or after the
    last. It is kept when it lies in the record by the rule of the fixed-period
    averaging (:func:`average_cycles`: at most half a sample before the first
    sample, at most one sample after the last, where the cycle's last phase
    point, one step short of the next BDC, is still in the record), where the
    position's least value at that end allows it (within the fit's half-width),
    and when the cycle it bounds follows its neighbour (:data:`EDGE_LIKENESS`).
    So a record of N whole cycles from BDC to BDC holds N complete cycles
    whether its frequency is given (a sidecar's ``freq_hz``) or found here.
    """
    lo, hi = _range(x)
    ups = _up_crossings(t, x, lo, hi)
    dt = float(t[1] - t[0])
    half = max(2, int(round(0.05 * period_estimate / dt)))
    # the segments between upward crossings, and the one after the last: each holds one BDC
    bounds = list(zip([ups[0] - period_estimate] + ups, ups + [ups[-1] + period_estimate], strict=True))
    out = []
    # a BDC passed over at the start / the end of the record: the latest / earliest time it can lie at (the
    # position's least value there lies within the fit's half-width of the record's end)
    edge: list[float | None] = [None, None]
    for j, (a, b) in enumerate(bounds):
        i0 = max(int(np.searchsorted(t, a)), 0)
        i1 = min(int(np.searchsorted(t, b)), t.size)
        if i1 - i0 < 3:
            if j == 0:
                edge[0] = float(t[min(i1, t.size - 1)])
            elif j == len(bounds) - 1:
                edge[1] = float(t[max(i0 - 1, 0)])
            continue
        seg = x[i0:i1]
        k = i0 + int(np.argmin(seg))
        # a minimum on the segment's edge is no refined BDC (the record starts or ends there); the fit needs room
        if k in (i0, i1 - 1) or k - half < 0 or k + half >= t.size:
            if k - half < 0:
                edge[0] = float(t[min(k + half, t.size - 1)])
            elif k + half >= t.size:
                edge[1] = float(t[max(k - half, 0)])
            continue
        u = np.arange(-half, half + 1)
        c = np.polyfit(u, x[k - half:k + half + 1], 2)
        shift = float(np.clip(-c[1] / (2 * c[0]), -half, half)) if c[0] > 0 else 0.0
        out.append(float(t[k]) + shift * dt)
    if len(out) >= 2:
        # the period beside each end: the mean of up to three neighbouring cycles (their BDC noise averaged)
        n = min(3, len(out) - 1)
        if edge[0] is not None:
            p0 = (out[n] - out[0]) / n
            first = out[0] - p0
            if t[0] - 0.5 * dt <= first <= edge[0] and _alike(t, x, first, out[0], p0, hi - lo):
                out.insert(0, first)
        if edge[1] is not None:
            p1 = (out[-1] - out[-1 - n]) / n
            last = out[-1] + p1
            if edge[1] <= last <= t[-1] + dt * (1.0 + 1e-6) and _alike(t, x, out[-1], out[-2], p1, hi - lo):
                out.append(last)
    return np.array(out)


#: an end cycle placed by its neighbours' period counts when its position follows its neighbour's within this
#: fraction of the stroke (RMS over the cycle). Measured: a sine with 20 um of LVDT noise repeats within 0.03 %,
#: a crank dyno's cycles with 1 % motor ripple within 1.1 %; a motion that changes at the record's end differs
#: by more. (A crank's spin-up from rest differed by only 2 %: what refuses it is the position's least value,
#: which lies at the record's start and not one period before the next BDC.)
EDGE_LIKENESS = 0.05


def _alike(t: np.ndarray, x: np.ndarray, start: float, other: float, period: float, stroke: float) -> bool:
    """Whether the cycle of *period* from *start* follows the one from *other* (see :data:`EDGE_LIKENESS`)."""
    phase = np.arange(64) / 64 * period
    a = np.interp(start + phase, t, x)
    b = np.interp(other + phase, t, x)
    return float(np.sqrt(np.mean((a - b) ** 2))) <= EDGE_LIKENESS * stroke



def check_cycles_periodic(t: np.ndarray, x: np.ndarray, b: np.ndarray, freq0: float) -> None:
    """Refuse a position whose 'cycles' are noise.

    Accepted when a sine at the mean frequency holds most of the position's
    variance (as :func:`estimate_frequency` asks), or, for a motion whose
    speed changes (a motor spinning up), when the cycles are alike: their
    periods within 25 % of the median (robust spread) and, within each cycle
    at its own period, the fundamental holding most of the motion.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    x : numpy.ndarray
        Rod position [m].
    b : numpy.ndarray
        The cycles' start times (BDC) [s].
    freq0 : float
        The mean frequency of the cycles [Hz].
    """
    try:
        _fundamental(t, x, freq0, "", "")
        return
    except DamperlabError:
        pass
    periods = np.diff(b)
    spread = 1.4826 * float(np.median(np.abs(periods - np.median(periods)))) / float(np.median(periods))
    idx = np.unique(np.linspace(0, b.size - 2, min(50, b.size - 1)).round().astype(int))
    shares = []
    for k in idx:
        row = np.interp(b[k] + (b[k + 1] - b[k]) * np.arange(64) / 64, t, x)
        c = np.fft.rfft(row - row.mean())
        total = float(np.sum(np.abs(c[1:]) ** 2))
        shares.append(float(np.abs(c[1]) ** 2) / total if total > 0 else 0.0)
    share = float(np.median(shares))
    if share < MIN_FUNDAMENTAL_SHARE or spread > 0.25:
        raise DamperlabError(f"the position is not periodic (cycles of about {freq0:.4g} Hz from its mid-stroke "
                             f"crossings): a sine at that frequency holds under {MIN_FUNDAMENTAL_SHARE:.0%} of its "
                             f"variance, and its cycles are not alike (periods spread by {spread:.0%}, the "
                             f"fundamental holds {share:.0%} of a cycle)")
