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

from ..errors import DamperlabError
from ..plotting import plot_averaged_cycles, plot_deviation
from .cycle_table import CycleTable, cycle_stats, default_first
from .cycles import (
    BLOCK,
    bdc_phase,
    bdc_times,
    check_cycles_periodic,
    crossing_frequency,
    estimate_frequency,
    sample_step,
)
from .filtering import derivative


def _stack(t: np.ndarray, y: np.ndarray, starts: np.ndarray, period: float, m: int, whole: bool) -> np.ndarray:
    if whole:
        dt = sample_step(t)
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
    freq0 = crossing_frequency(t, x, "", "them")
    dt = float(t[1] - t[0])
    per = 1.0 / freq0 / dt
    b = bdc_times(t, x, 1.0 / freq0)
    if b.size < 2:
        raise DamperlabError(f"the record ({t[-1] - t[0]:.3g} s) holds no complete cycle from one full extension "
                             "to the next")
    check_cycles_periodic(t, x, b, freq0)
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
        stats.append(cycle_stats(b[a:a + grid.shape[0]], periods[a:a + grid.shape[0]], Xb, Fs[a:a + grid.shape[0]], Tb))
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
    dt = sample_step(t)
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
        parts.append(cycle_stats(sb, np.full(sb.size, period), _stack(t, x, sb, period, m, whole), Fs_all[a:a + rows],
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
    table = cycle_stats(np.array([t[0]]), np.array([period]), x[None, :], F[None, :], Ts)
    note = (f"one cycle averaged over {averaged_before} cycles before (its file says so), taken as it is: "
            "not averaged again")
    return CycleAverage(t - t[0], x, derivative(x, period / m, periodic=True), F, float(freq),
                        "from the file's metadata (an averaged cycle)", np.array([t[0]]), F[None, :].copy(),
                        np.zeros(1), None, None, False, (note,), table, (), "one averaged cycle, as written",
                        None if temperature is None else np.asarray(temperature, float),
                        averaged_before=int(averaged_before))
