"""Time-domain cycle averaging of periodic rig records (Section 3.4.2, (3.2)-(3.4), Figs. 3.6-3.7).

Cycles are located from the excitation frequency (given, or estimated from
the mid-stroke crossings of the position) and phased so that each starts at
bottom dead centre (BDC, the extended end of a sine, Fig. 2.5): the phase of
the fundamental fitted to the position by least squares. Each cycle is cut
from the record (whole samples when a period holds a whole number of
samples, else linear interpolation onto a common phase grid) and the cycles
are averaged sample by sample.

Independent noise averages down as (3.2): power by 1/N_avg, a reduction of
10 log10(N_avg) dB (3.3), RMS by 1/sqrt(N_avg). The *measured* reduction
reported beside it uses the alternating (+ - + -) average of the same
cycles, in which the periodic signal cancels exactly and only the noise that
does not repeat from cycle to cycle is left; noise correlated between
cycles (drift, warming) shows as a measured reduction below the expected one.
A disturbance that flips sign from one cycle to the next (a frequency of an
odd multiple of half the excitation frequency: the ~5 Hz wave of Fig. 5.2 on
a 2 Hz test) is the limit case: the alternating average keeps all of it
(about 3 dB measured), while the plain average of an even number of cycles
cancels it.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from ..conventions import Convention
from ..errors import DamperlabError
from ..plotting import plot_averaged_cycles, plot_deviation
from .conventions import force_sign
from .filtering import derivative

#: least share of the position's variance the fitted fundamental must hold for a detected frequency
#: (a sine: 1, a triangle: 0.986, a square wave: 0.81; white noise: about 2 / samples)
MIN_FUNDAMENTAL_SHARE = 0.5
#: samples handled at a time on long records (cycles stacked, fits summed): the working memory beyond the
#: record and its averaged cycles
BLOCK = 1 << 20


def _crossing_frequency(t: np.ndarray, x: np.ndarray, still_hint: str, find_what: str) -> float:
    """Frequency [Hz] from the first and last upward mid-stroke crossings of the position; a position that
    does not move, or crosses fewer than twice, is refused (the message ends with *still_hint* / names
    *find_what*)."""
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
    freq = _crossing_frequency(t, x, "; give the frequency (--freq)", "the frequency (or give it with --freq)")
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


def _step(t: np.ndarray) -> float:
    """The sampling step: the median step of the first BLOCK samples (the whole record when shorter; no
    full-length copies of a long one)."""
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


def _stack(t: np.ndarray, y: np.ndarray, starts: np.ndarray, period: float, m: int, whole: bool) -> np.ndarray:
    if whole:
        dt = _step(t)
        idx = np.rint((starts - t[0]) / dt).astype(int)
        return np.stack([y[i:i + m] for i in idx])
    phase = np.arange(m) * (period / m)
    return np.stack([np.interp(s + phase, t, y) for s in starts])


@dataclasses.dataclass(frozen=True, eq=False)
class CycleAverage:
    """One averaged cycle and the figures of Section 3.4.2.

    Parameters
    ----------
    t : numpy.ndarray
        Time within the cycle [s], 0 at BDC.
    x : numpy.ndarray
        Averaged rod position [m].
    v : numpy.ndarray
        Rod velocity [m/s], from the averaged position (periodic central differences).
    F : numpy.ndarray
        Averaged force [N], negative in compression.
    freq : float
        Excitation frequency [Hz].
    freq_source : str
        Where *freq* came from ("given", "detected from the position", ...).
    starts : numpy.ndarray
        Start time of each averaged cycle in the record [s].
    cycles_F : numpy.ndarray
        The single force cycles [N], shape (n_avg, samples).
    deviation : numpy.ndarray
        R(N_avg) of (3.4) for N_avg = 1..n_avg [N].
    noise_single_rms : float, optional
        Noise RMS of one cycle [N], from the alternating average (None: fewer than two cycles).
    noise_avg_rms : float, optional
        Noise RMS of the averaged cycle [N] (None: fewer than two cycles).
    interpolated : bool
        Whether the cycles were interpolated onto a common grid (a period of non-whole samples, or the phase grid).
    notes : tuple of str
        Notes on the averaging (cycles left out, interpolation).
    table : CycleTable, optional
        Figures of every complete cycle of the record (not only the averaged ones).
    left_out : tuple of str
        The start-up cycles left out, each with the reason.
    method : str
        "fixed period" or "phase grid".
    temperature : numpy.ndarray, optional
        Averaged temperature over the cycle [degC], when recorded.
    averaged_before : int
        Cycles averaged into a record that holds one averaged cycle (``damperlab process --out``) before it was
        read; 0 when the cycles were averaged here.
    """
    t: np.ndarray                 # time within the cycle, 0 at BDC
    x: np.ndarray
    v: np.ndarray                 # from the averaged position (periodic central differences)
    F: np.ndarray
    freq: float
    freq_source: str              # "given" or "detected from the position"
    starts: np.ndarray            # start time of each averaged cycle in the record
    cycles_F: np.ndarray          # (n_avg, samples) the single force cycles
    deviation: np.ndarray         # R(N_avg) of (3.4) for N_avg = 1..n_avg
    noise_single_rms: float | None
    noise_avg_rms: float | None
    interpolated: bool
    notes: tuple[str, ...] = ()
    #: per complete cycle of the record (not only the averaged ones): see :class:`CycleTable`
    table: CycleTable | None = None
    #: the start-up cycles left out, each with the reason
    left_out: tuple[str, ...] = ()
    method: str = "fixed period"
    temperature: np.ndarray | None = None       # averaged temperature over the cycle [degC], when recorded
    #: cycles averaged into the record before it was read: a cycle written by ``damperlab process``, taken as
    #: it is (0: the cycles were averaged here)
    averaged_before: int = 0

    @property
    def n_avg(self) -> int:
        return int(self.cycles_F.shape[0])

    @property
    def cycles_in(self) -> int:
        """The cycles behind the averaged cycle: those averaged here, or those of a cycle averaged before."""
        return self.averaged_before or self.n_avg

    @property
    def period(self) -> float:
        return 1.0 / self.freq

    @property
    def expected_reduction_db(self) -> float:
        """(3.3): 10 log10(N_avg)."""
        return 10.0 * math.log10(self.n_avg)

    @property
    def measured_reduction_db(self) -> float | None:
        if not self.noise_single_rms or not self.noise_avg_rms:
            return None
        return 20.0 * math.log10(self.noise_single_rms / self.noise_avg_rms)

    def summary(self) -> dict:
        out = {"n_avg": self.n_avg, "freq_hz": self.freq, "freq_source": self.freq_source,
               "samples_per_cycle": int(self.t.size), "interpolated": self.interpolated,
               "averaging": self.method,
               "expected_reduction_dB": self.expected_reduction_db,
               "measured_reduction_dB": self.measured_reduction_db,
               "noise_single_cycle_rms_N": self.noise_single_rms, "noise_averaged_rms_N": self.noise_avg_rms,
               "deviation_rms_N": float(self.deviation[-1]), "notes": list(self.notes),
               "startup_cycles_left_out": list(self.left_out),
               "seam_step_N": float(self.F[0] - self.F[-1]), "closure_N": self.closure()}
        if self.averaged_before:
            out["averaged_before"] = self.averaged_before
        if self.table is not None:
            out.update(self.table.variation(self.table.used))
        return out

    def closure(self) -> float:
        """How far the force step across the seam (last sample to first) lies outside the range of the two
        steps beside it [N]: 0 for a cycle that closes smoothly (a smooth curve's step changes gradually
        even where the force turns fast, at BDC), the size of the jump for one that does not (a cycle cut
        at a wrong period)."""
        F = self.F
        if F.size < 3:
            return 0.0
        seam, before, after = F[0] - F[-1], F[-1] - F[-2], F[1] - F[0]
        lo, hi = min(before, after), max(before, after)
        return float(max(lo - seam, seam - hi, 0.0))

    def columns(self) -> dict[str, np.ndarray]:
        return {"t_s": self.t, "x_m": self.x, "v_mps": self.v, "F_N": self.F}

    def reduction_curve(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured noise reduction [dB] against N_avg, for the even N_avg = 2, 4, ... <= n_avg.

        For each even N the alternating average of the first N cycles (+ - + -,
        the periodic signal cancels) gives the noise RMS left after averaging N
        cycles; against the single-cycle noise RMS this is the measured
        reduction, to be set beside the expected 10 log10(N) of (3.3).
        """
        if not self.noise_single_rms:
            return np.array([], dtype=int), np.array([])
        n = np.arange(2, self.n_avg + 1, 2)
        signs = np.where(np.arange(self.n_avg) % 2 == 0, 1.0, -1.0)
        alt = np.cumsum(signs[:, None] * self.cycles_F, axis=0)[n - 1] / n[:, None]
        rms = np.sqrt(np.mean(alt ** 2, axis=1))
        return n, 20.0 * np.log10(self.noise_single_rms / rms)
    def plot_deviation(self, fig: Any = None, *, title: str = "") -> Any:
        """R(N_avg) of (3.4) against N_avg (Fig. 3.6) and the noise reduction beside 10 log10(N_avg) (3.3);
        returns the Figure and writes nothing (:func:`damperlab.plotting.plot_deviation`).

        Parameters
        ----------
        fig : Figure, optional
            Figure to draw into (None: a new one).
        title : str
            Title of the figure.
        """
        return plot_deviation(self, fig, title=title)

    def plot_cycles(self, fig: Any = None, *, counts: tuple[int, ...] = (1, 5, 10, 30), title: str = "") -> Any:
        """Force over one cycle for several numbers of averages (Fig. 3.7), with a zoom on the peak; returns the
        Figure and writes nothing (:func:`damperlab.plotting.plot_averaged_cycles`).

        Parameters
        ----------
        fig : Figure, optional
            Figure to draw into (None: a new one).
        counts : tuple of int
            Numbers of averaged cycles N_avg to draw.
        title : str
            Title of the figure.
        """
        return plot_averaged_cycles(self, fig, counts=counts, title=title)


@dataclasses.dataclass(frozen=True, eq=False)
class CycleTable:
    """Figures of every complete cycle of a record: start [s], period [s], mean temperature [degC], peak forces
    (compression: the most negative force, rebound: the most positive; the model's sign, (4.5)) and the energy
    dissipated (6.20) [J]; ``used`` marks the averaged cycles."""
    start: np.ndarray
    period: np.ndarray
    temperature_C: np.ndarray          # NaN where no temperature was recorded
    F_comp_peak: np.ndarray
    F_reb_peak: np.ndarray
    energy: np.ndarray
    used: np.ndarray                   # bool

    @property
    def n(self) -> int:
        return int(self.start.size)

    def variation(self, sel: np.ndarray) -> dict:
        """Cycle-to-cycle variation of the period and of the peak forces over the cycles *sel*."""
        p, c, r = self.period[sel], self.F_comp_peak[sel], self.F_reb_peak[sel]
        if p.size == 0:
            return {}
        def sd(a: np.ndarray) -> float:
            return float(np.std(a, ddof=1)) if a.size > 1 else 0.0
        return {"period_mean_s": float(np.mean(p)), "period_std_s": sd(p),
                "period_variation_rel": sd(p) / float(np.mean(p)),
                "period_min_s": float(np.min(p)), "period_max_s": float(np.max(p)),
                "F_comp_peak_mean_N": float(np.mean(c)), "F_comp_peak_std_N": sd(c),
                "F_reb_peak_mean_N": float(np.mean(r)), "F_reb_peak_std_N": sd(r)}

    def rows(self, convention: Convention = Convention.THESIS) -> list[dict]:
        """One dict per cycle with the columns of ``--cycles-out``; *convention* 'dyno' turns the force signs."""
        sign = force_sign(convention)
        out = []
        for k in range(self.n):
            out.append({"cycle": k + 1, "start_s": float(self.start[k]), "period_s": float(self.period[k]),
                        "temperature_C": float(self.temperature_C[k]),
                        "F_comp_peak_N": sign * float(self.F_comp_peak[k]),
                        "F_reb_peak_N": sign * float(self.F_reb_peak[k]),
                        "energy_J": float(self.energy[k]), "averaged": bool(self.used[k])})
        return out


def _stats(starts: np.ndarray, periods: np.ndarray, Xs: np.ndarray, Fs: np.ndarray,
           Ts: np.ndarray | None) -> CycleTable:
    n, m = Fs.shape
    energy = np.empty(n)
    rows = max(1, BLOCK // max(m, 1))
    for a in range(0, n, rows):                             # blocks of cycles: no full-size temporaries
        Xc = np.concatenate([Xs[a:a + rows], Xs[a:a + rows, :1]], axis=1)   # closed on its own first sample
        Fc = np.concatenate([Fs[a:a + rows], Fs[a:a + rows, :1]], axis=1)
        energy[a:a + rows] = -np.trapezoid(Fc, Xc, axis=1)                 # (6.20) per cycle
    temp = Ts.mean(axis=1) if Ts is not None else np.full(starts.size, np.nan)
    return CycleTable(np.asarray(starts, float), np.asarray(periods, float), temp, Fs.min(axis=1), Fs.max(axis=1),
                      energy, np.ones(starts.size, dtype=bool))


#: a start-up cycle is left out when a peak force differs from the steady cycles' median by more than this many
#: robust standard deviations (1.4826 MAD) of the steady cycles' peaks ...
STARTUP_SIGMAS = 5.0
#: ... and by more than this fraction of the force range (so that noise-free records keep their cycles)
STARTUP_MIN_FRACTION = 0.005


def startup_cycles(table: CycleTable, force_range: float) -> tuple[int, list[str]]:
    """How many leading cycles differ from the steady ones beyond the noise, with the reason for each.

    The steady reference is the last half of the cycles: the median of their
    compression and rebound peak forces, and the noise their robust spread. At
    most half the cycles are left out; the test stops at the first cycle that
    agrees.
    """
    n = table.n
    if n < 4:
        return 0, []
    tail = slice(n // 2, n)
    reasons: list[str] = []
    k = 0
    limits = []
    for name, peaks in (("compression", table.F_comp_peak), ("rebound", table.F_reb_peak)):
        ref = float(np.median(peaks[tail]))
        sigma = 1.4826 * float(np.median(np.abs(peaks[tail] - ref)))
        limits.append((name, peaks, ref, max(STARTUP_SIGMAS * sigma, STARTUP_MIN_FRACTION * force_range)))
    while k < n // 2:
        bad = [(name, peaks[k], ref, lim) for name, peaks, ref, lim in limits if abs(peaks[k] - ref) > lim]
        if not bad:
            break
        name, val, ref, lim = bad[0]
        reasons.append(f"cycle {k + 1}: its {name} peak force {val:.1f} N differs from the steady cycles' "
                       f"{ref:.1f} N by {abs(val - ref):.1f} N, beyond the noise ({lim:.1f} N)")
        k += 1
    return k, reasons


def default_first(table: CycleTable, force_range: float) -> tuple[int, list[str]]:
    """How many leading cycles the default average leaves out, with the reason for each: the first of three or
    more complete cycles (the start-up transient), and every further leading cycle that :func:`startup_cycles`
    finds beyond the noise. One rule for both ways of finding the cycles (a given frequency or the
    position's extremes), so a record averages the same cycles with and without its sidecar.

    Parameters
    ----------
    table : CycleTable
        Figures of every complete cycle of the record.
    force_range : float
        Peak-to-peak force of the record [N].
    """
    k, reasons = startup_cycles(table, force_range)
    if k == 0 and table.n >= 3:
        return 1, ["cycle 1: the start-up transient (the first of three or more)"]
    return k, reasons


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


def average_phase_grid(t: np.ndarray, x: np.ndarray, F: np.ndarray, *, n_cycles: int | None = None,
                       temperature: np.ndarray | None = None, samples: int | None = None) -> CycleAverage:
    """Average cycles found from the full-extension extremes, each resampled onto a common phase grid.

    Any periodic motion (a sine, a slider crank with its harmonics, a motor
    whose speed wanders): each cycle runs from one BDC to the next, whatever
    number of samples, whole or not, it spans, and is linearly interpolated onto
    *samples* phase points (default: the median samples per cycle). The
    averaged cycle is periodic by construction (it closes), its time axis is
    the mean period and its velocity the periodic central difference of the
    averaged position. Start-up cycles whose peak forces differ from the
    steady ones beyond the noise, and the first of three or more, are left out
    (:func:`default_first`) unless *n_cycles* asks for the last N.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    freq0 = _crossing_frequency(t, x, "", "them")
    dt = float(t[1] - t[0])
    per = 1.0 / freq0 / dt
    b = bdc_times(t, x, 1.0 / freq0)
    if b.size < 2:
        raise DamperlabError(f"the record ({t[-1] - t[0]:.3g} s) holds no complete cycle from one full extension "
                             "to the next")
    _check_cycles_periodic(t, x, b, freq0)
    if per < 8:
        raise DamperlabError(f"a {freq0:g} Hz cycle holds only {per:.1f} samples at {1 / dt:g} Hz; "
                             "cycle averaging needs at least 8")
    periods = np.diff(b)
    m = int(samples) if samples else int(round(float(np.median(periods)) / dt))
    phase = np.arange(m) / m
    n_all = periods.size
    # each cycle onto the phase grid, a block of cycles at a time: the force cycles are kept (the deviation
    # (3.4) and the noise figures need them), the position and temperature only summed
    Fs = np.empty((n_all, m))
    Xsum_rows = np.empty((n_all, m)) if n_all * m <= 4_000_000 else None
    stats = []
    block = max(1, BLOCK // m)
    for a in range(0, n_all, block):
        grid = b[a:min(a + block, n_all), None] + periods[a:a + block, None] * phase[None, :]
        Xb = np.interp(grid, t, x)
        Fs[a:a + grid.shape[0]] = np.interp(grid, t, F)
        Tb = np.interp(grid, t, temperature) if temperature is not None else None
        stats.append(_stats(b[a:a + grid.shape[0]], periods[a:a + grid.shape[0]], Xb, Fs[a:a + grid.shape[0]], Tb))
        if Xsum_rows is not None:
            Xsum_rows[a:a + grid.shape[0]] = Xb
    table = _merge(stats)
    notes: list[str] = []
    left: list[str] = []
    if n_cycles is None:
        first, left = default_first(table, float(np.ptp(F)))
    else:
        if isinstance(n_cycles, bool) or int(n_cycles) != n_cycles or n_cycles < 1:
            raise DamperlabError(f"number of cycles {n_cycles!r} must be a whole number >= 1")
        if n_cycles > n_all:
            raise DamperlabError(f"{n_cycles} cycles asked for, but the record holds {n_all} complete cycles "
                                 "(from one full extension to the next)")
        first = n_all - int(n_cycles)
        if first:
            notes.append(f"averaged the last {n_cycles} of {n_all} complete cycles")
            left = [f"cycle {j + 1}: before the last {n_cycles} asked for" for j in range(first)]
    used = np.zeros(n_all, dtype=bool)
    used[first:] = True
    table = dataclasses.replace(table, used=used)
    if left and n_cycles is None:
        notes.append(_default_note(n_all, first))
    Fu = Fs[first:]
    n_use = Fu.shape[0]
    p_mean = float(np.mean(periods[first:]))
    notes.append(f"cycles from the full-extension extremes, {m} phase points each (a period held "
                 f"{np.min(periods[first:]) / dt:.2f} to {np.max(periods[first:]) / dt:.2f} samples)")
    # the averaged position and temperature: sums over the used cycles, a block at a time
    xa = np.zeros(m)
    Ta = np.zeros(m) if temperature is not None else None
    kept = Xsum_rows is not None
    if Xsum_rows is not None:
        xa = Xsum_rows[first:].mean(axis=0)
        Xsum_rows = None
    for a in range(first, n_all, block):
        e = min(a + block, n_all)
        grid = b[a:e, None] + periods[a:e, None] * phase[None, :]
        if not kept:
            xa += np.interp(grid, t, x).sum(axis=0)
        if Ta is not None and temperature is not None:
            Ta += np.interp(grid, t, temperature).sum(axis=0)
    if not kept:
        xa /= n_use
    if Ta is not None:
        Ta /= n_use
    Fa = Fu.mean(axis=0)
    deviation = _deviation(Fu)                                       # (3.4)
    single, avg = _noise(Fu)
    tc = np.arange(m) * (p_mean / m)
    return CycleAverage(tc, xa, derivative(xa, p_mean / m, periodic=True), Fa, 1.0 / p_mean,
                        "detected from the position", b[:-1][first:], Fu, deviation,
                        single, avg, True, tuple(notes), table, tuple(left), "phase grid", Ta)


def _check_cycles_periodic(t: np.ndarray, x: np.ndarray, b: np.ndarray, freq0: float) -> None:
    """Refuse a position whose 'cycles' are noise.

    Accepted when a sine at the mean frequency holds most of the position's
    variance (as :func:`estimate_frequency` asks), or, for a motion whose
    speed changes (a motor spinning up), when the cycles are alike: their
    periods within 25 % of the median (robust spread) and, within each cycle
    at its own period, the fundamental holding most of the motion.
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


def _merge(tables: list[CycleTable]) -> CycleTable:
    if len(tables) == 1:
        return tables[0]
    return CycleTable(*(np.concatenate([getattr(tb, f.name) for tb in tables])
                        for f in dataclasses.fields(CycleTable)))


def _deviation(Fs: np.ndarray) -> np.ndarray:
    """R(N_avg) of (3.4) for N_avg = 1..n: RMS of the first cycle against the average of the first N,
    with a running sum (no cumulative copy of the cycles)."""
    n = Fs.shape[0]
    out = np.empty(n)
    run = np.zeros(Fs.shape[1])
    for k in range(n):
        run += Fs[k]
        out[k] = math.sqrt(float(np.mean((Fs[0] - run / (k + 1)) ** 2)))
    return out


def _noise(Fs: np.ndarray) -> tuple[float | None, float | None]:
    """Single-cycle and averaged noise RMS from the alternating (+ - + -) average (see the module docstring)."""
    n_use = Fs.shape[0]
    if n_use < 2:
        return None, None
    n_even = n_use - n_use % 2
    sq = 0.0
    alt = np.zeros(Fs.shape[1])
    for k in range(0, n_even, 2):
        d = Fs[k] - Fs[k + 1]
        sq += float(d @ d) / 2.0
        alt += d
    single = math.sqrt(sq / (n_even // 2 * Fs.shape[1]))
    alt /= n_even
    return single, float(np.sqrt(np.mean(alt ** 2)) * math.sqrt(n_even / n_use))


def average_cycles(t: np.ndarray, x: np.ndarray, F: np.ndarray, *, freq: float | None = None,
                   n_cycles: int | None = None, temperature: np.ndarray | None = None,
                   method: str = "auto") -> CycleAverage:
    """Average the cycles of a periodic record (Section 3.4.2).

    *freq* is the excitation frequency. Given (or *method* ``"fixed"``), the
    cycles are cut at that fixed period from the BDC of the fitted fundamental,
    as the thesis' rig runs an exact sine. Not given (or *method* ``"phase"``),
    the cycles are found from the position's full-extension extremes and each
    is resampled onto a common phase grid (:func:`average_phase_grid`), which
    handles non-integer samples per cycle, a wandering motor speed and
    non-sinusoidal motion. *n_cycles* averages the last N complete cycles; None
    takes every complete cycle less the start-up ones, and says so in ``notes``.
    *temperature* [degC], when recorded, is averaged per cycle into the table.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s], evenly spaced.
    x : numpy.ndarray
        Rod position [m].
    F : numpy.ndarray
        Force [N].
    freq : float, optional
        Excitation frequency [Hz] (None: the cycles are found from the position).
    n_cycles : int, optional
        Average the last *n_cycles* complete cycles (None: every complete cycle less the start-up ones).
    temperature : numpy.ndarray, optional
        Recorded temperature at the samples [degC].
    method : {"auto", "fixed", "phase"}
        "fixed": cut at the fixed period from BDC; "phase": resample each cycle onto a phase grid; "auto":
        "fixed" when *freq* is given, else "phase".
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    if method not in ("auto", "phase", "fixed"):
        raise DamperlabError(f"averaging method {method!r}: choose auto, phase or fixed")
    if method == "phase" or (method == "auto" and freq is None):
        if freq is not None:
            raise DamperlabError("the phase-grid averaging finds the cycles from the position; give no frequency")
        return average_phase_grid(t, x, F, n_cycles=n_cycles, temperature=temperature)
    source = "given"
    if freq is None:
        freq = estimate_frequency(t, x)
        source = "detected from the position"
    elif not (math.isfinite(freq) and freq > 0):
        raise DamperlabError(f"excitation frequency {freq!r} Hz must be a finite number > 0")
    period = 1.0 / freq
    dt = _step(t)
    per = period / dt
    if per < 8:
        raise DamperlabError(f"a {freq:g} Hz cycle holds only {per:.1f} samples at {1 / dt:g} Hz; "
                             "cycle averaging needs at least 8")
    t0 = bdc_phase(t, x, freq, source)
    m = int(round(per))
    whole = abs(per - m) < 0.05          # a cycle then ends within 1/20 sample of a whole sample
    # a cycle is m samples without its repeated end point, so it is complete when its last sample,
    # one step short of the next BDC, lies in the record (1e-6 of a period: rounding of the times)
    last_sample = period * (m - 1) / m
    n_complete = max(int(math.floor((t[-1] - t0 - last_sample) / period + 1e-6)) + 1, 0)
    if n_complete < 1:
        raise DamperlabError(f"the record ({t[-1] - t[0]:.3g} s) holds no complete {freq:g} Hz cycle "
                             f"starting at BDC (first BDC at {t0:.3g} s)")
    if n_cycles is not None:
        if isinstance(n_cycles, bool) or int(n_cycles) != n_cycles or n_cycles < 1:
            raise DamperlabError(f"number of cycles {n_cycles!r} must be a whole number >= 1")
        if n_cycles > n_complete:
            raise DamperlabError(f"{n_cycles} cycles asked for, but the record holds {n_complete} complete "
                                 f"{freq:g} Hz cycles")
    starts_all = t0 + period * np.arange(n_complete)
    idx_end = np.rint((starts_all[-1] - t[0]) / dt).astype(int) + m
    if whole and idx_end > t.size:
        whole = False
    temp = np.asarray(temperature, float) if temperature is not None else None
    # every complete cycle's force, and the cycle table's figures a block of cycles at a time (no second
    # full-size stack of the position)
    Fs_all = _stack(t, F, starts_all, period, m, whole)
    rows = max(1, BLOCK // m)
    parts = []
    for a in range(0, n_complete, rows):
        sb = starts_all[a:a + rows]
        parts.append(_stats(sb, np.full(sb.size, period), _stack(t, x, sb, period, m, whole), Fs_all[a:a + rows],
                            _stack(t, temp, sb, period, m, whole) if temp is not None else None))
    table = _merge(parts)
    notes: list[str] = []
    if n_cycles is None:
        n_left, left = default_first(table, float(np.ptp(F)))
        if n_left:
            notes.append(_default_note(n_complete, n_left))
    else:
        n_left = n_complete - int(n_cycles)
        left = [f"cycle {j + 1}: before the last {n_cycles} asked for" for j in range(n_left)]
        if n_left:
            notes.append(f"averaged the last {n_cycles} of {n_complete} complete cycles")
    n_use = n_complete - n_left
    starts = starts_all[n_left:]
    Fs = Fs_all[n_left:]
    if not whole:
        notes.append(f"a period holds {per:.3f} samples: cycles were linearly interpolated onto a common "
                     "phase grid, which smooths white noise slightly")
    Fa = Fs.mean(axis=0)
    deviation = _deviation(Fs)                                       # (3.4)
    single, avg = _noise(Fs)
    xa = np.zeros(m)
    Tsum = np.zeros(m) if temp is not None else None
    for a in range(0, n_use, rows):
        sb = starts[a:a + rows]
        xa += _stack(t, x, sb, period, m, whole).sum(axis=0)
        if Tsum is not None and temp is not None:
            Tsum += _stack(t, temp, sb, period, m, whole).sum(axis=0)
    xa /= n_use
    used = np.zeros(n_complete, dtype=bool)
    used[n_left:] = True
    table = dataclasses.replace(table, used=used)
    tc = np.arange(m) * (period / m)
    Tavg = Tsum / n_use if Tsum is not None else None
    return CycleAverage(tc, xa, derivative(xa, period / m, periodic=True), Fa, float(freq), source,
                        starts, Fs, deviation, single, avg, not whole, tuple(notes), table, tuple(left),
                        "fixed period", Tavg)


def _default_note(n_all: int, first: int) -> str:
    """The note of a default average that left out *first* of *n_all* complete cycles."""
    if first == 1:
        return (f"averaged {n_all - 1} of {n_all} complete cycles; the first was left out as the start-up "
                "transient")
    return (f"averaged {n_all - first} of {n_all} complete cycles; {first} start-up cycle(s) left out (the "
            "first, and those whose peak forces differ from the steady cycles beyond the noise)")


def as_one_cycle(t: np.ndarray, x: np.ndarray, F: np.ndarray, freq: float, averaged_before: int, *,
                 temperature: np.ndarray | None = None) -> CycleAverage:
    """A record that holds one periodic cycle, averaged before (``damperlab process --out``), as the
    :class:`CycleAverage` it is: not averaged again and no cycles added. The velocity is the periodic central
    difference of the position, as for a cycle averaged here; the noise figures need two cycles and are None.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times of the cycle [s], evenly spaced, one period without its repeated end point.
    x : numpy.ndarray
        Rod position [m].
    F : numpy.ndarray
        Force [N].
    freq : float
        Excitation frequency [Hz]: the cycle's *t.size* samples span one period of it.
    averaged_before : int
        The cycles that were averaged into it.
    temperature : numpy.ndarray, optional
        Temperature over the cycle [degC], when recorded.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    m = t.size
    period = 1.0 / freq
    Ts = None if temperature is None else np.asarray(temperature, float)[None, :]
    table = _stats(np.array([t[0]]), np.array([period]), x[None, :], F[None, :], Ts)
    note = (f"one cycle averaged over {averaged_before} cycles before (its file says so), taken as it is: "
            "not averaged again")
    return CycleAverage(t - t[0], x, derivative(x, period / m, periodic=True), F, float(freq),
                        "from the file's metadata (an averaged cycle)", np.array([t[0]]), F[None, :].copy(),
                        np.zeros(1), None, None, False, (note,), table, (), "one averaged cycle, as written",
                        None if temperature is None else np.asarray(temperature, float),
                        averaged_before=int(averaged_before))
