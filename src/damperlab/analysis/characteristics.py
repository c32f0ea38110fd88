"""Damper characteristics from cycles: PVP, CVP, F-x, energy per cycle, d_s, look-up tables.

Conventions are those of the model (Section 4.1, (4.5)): x is compression
from full extension, v = dx/dt > 0 in compression, F is the measured
(load-cell) force, negative in compression. An ideal linear damper therefore
reads F = -c v here, and its dissipated energy is positive.

- PVP (Section 2.2.2, Fig. 2.4): from sine runs at one amplitude, the force at
  peak velocity, picked separately at the compression (+v) and the rebound
  (-v) peak and plotted against |v|.
- CVP (Fig. 2.5): force against velocity over a cycle, the four quarters
  coloured (drawn by :func:`damperlab.plotting.plot_cvp`).
- Dissipated energy per cycle (6.20) W = -closed integral F dx and the
  equivalent linear damping (6.21) d_s = W / integral v^2 dt.
- Look-up table (Section 6.2.2, Fig. 6.8): velocity -> force built from the PVP
  of full-stroke sines at 0.1 to 2.5 Hz, linear interpolation.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import Convention
from ..errors import DamperlabError, MeasurementWarning, warn
from ..excitation import Sine
from ..measurements.conventions import force_sign, static_gas_force
from ..measurements.processing import process_measurement
from ..measurements.tables import Column, convention_keys, read_table, write_table
from ..outputs import TABLE_SUFFIXES, check_format, check_sidecar, write_columns, write_sidecar
from ..params.damper import default_amplitude
from ..plotting import axes, plot_cvp, plot_pvp
from ..results import Result
from ..solve import MIN_STEPS_PER_PERIOD, default_dt, settings_text, simulate

#: Section 6.2.2: full-stroke sines from 0.1 to 2.5 Hz (geometric spacing: denser at low speed)
LUT_FREQS_HZ = tuple(float(f) for f in np.round(np.geomspace(0.1, 2.5, 15), 4))
COMPRESSION, REBOUND = "compression", "rebound"


# ---- energy and equivalent damping (6.20), (6.21) ----------------------------------------------

def _closed(a: np.ndarray) -> np.ndarray:
    return np.append(a, a[0])


def dissipated_energy(x: np.ndarray, F: np.ndarray, *, closed: bool = True) -> float:
    """W of (6.20): -closed integral of F dx over the samples (trapezoid rule) [J].

    With *closed* the last sample is joined to the first, as for one averaged
    cycle (no repeated end point); pass ``closed=False`` for a record whose
    samples already run from a point back to the same point.

    Parameters
    ----------
    x : numpy.ndarray
        Rod position over the cycle [m].
    F : numpy.ndarray
        Damper force at the samples of *x* [N], negative in compression.
    closed : bool
        Join the last sample to the first (one averaged cycle without a repeated end point).

    Returns
    -------
    float
        Energy dissipated over the cycle [J].
    """
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    if closed:
        x, F = _closed(x), _closed(F)
    return float(-np.trapezoid(F, x))


def equivalent_damping(x: np.ndarray, v: np.ndarray, F: np.ndarray, dt: float, *, closed: bool = True) -> float:
    """d_s of (6.21): the linear damping that dissipates the same energy, W / integral v^2 dt [N s/m].

    Parameters
    ----------
    x : numpy.ndarray
        Rod position over the cycle [m].
    v : numpy.ndarray
        Rod velocity over the cycle [m/s].
    F : numpy.ndarray
        Damper force [N], negative in compression.
    dt : float
        Sample interval [s].
    closed : bool
        Join the last sample to the first (one averaged cycle without a repeated end point).

    Returns
    -------
    float
        Equivalent linear damping d_s [N*s/m].
    """
    v = np.asarray(v, dtype=float)
    v2 = _closed(v) ** 2 if closed else v ** 2
    denom = float(np.trapezoid(v2, dx=dt))
    if denom <= 0.0:
        raise DamperlabError("the velocity is zero throughout, so no equivalent damping can be defined")
    return dissipated_energy(x, F, closed=closed) / denom


# ---- PVP ---------------------------------------------------------------------------------------

#: half-width of the window, as a fraction of the cycle, in which the velocity peak is fitted (see :func:`_peak`)
PEAK_WINDOW = 0.03


def _peak(v: np.ndarray, F: np.ndarray, k: int, window: float = PEAK_WINDOW) -> tuple[float, float]:
    """(v, F) at the extremum of v near sample k: least-squares parabolas through v and F over +-window cycle.

    Taking the largest sample of a measured velocity would bias |v| upwards by
    about twice the velocity noise (the noise of the differentiated position);
    a parabola fitted over +-3 % of the cycle (+-11 degrees of phase) averages
    that noise out, and on a clean sine its vertex is within 1e-5 of the true
    peak (the quartic term of cos over +-11 degrees). The force is read off its
    own fitted parabola at the vertex time, which averages its noise too.
    """
    n = v.size
    half = max(2, int(round(window * n)))
    if 2 * half + 1 > n:
        half = (n - 1) // 2
    u = np.arange(-half, half + 1)
    idx = (k + u) % n                    # cycles are periodic; the peaks lie far from the ends anyway
    pv = np.polyfit(u, v[idx], 2)
    us = float(np.clip(-pv[1] / (2.0 * pv[0]), -half, half)) if pv[0] != 0.0 else 0.0
    pF = np.polyfit(u, F[idx], 2)
    return float(np.polyval(pv, us)), float(np.polyval(pF, us))


def pick_peaks(v: np.ndarray, F: np.ndarray) -> tuple[tuple[float, float], tuple[float, float]]:
    """Force at the compression (max v) and rebound (min v) velocity peaks of one cycle: ((v_c, F_c), (v_r, F_r)).

    Parameters
    ----------
    v : numpy.ndarray
        Rod velocity over one cycle [m/s], positive in compression; it must change sign.
    F : numpy.ndarray
        Damper force over the cycle [N].

    Returns
    -------
    ((v_c, F_c), (v_r, F_r)) : tuple
        Velocity [m/s] and force [N] at the compression and at the rebound velocity peak.
    """
    v = np.asarray(v, dtype=float)
    F = np.asarray(F, dtype=float)
    if not (v.max() > 0.0 > v.min()):
        raise DamperlabError("the cycle does not both compress and extend (velocity does not change sign); "
                             "a PVP needs a full cycle")
    if v.size < 5:
        raise DamperlabError(f"a cycle of {v.size} samples is too short to pick its velocity peaks; give at least 5")
    return _peak(v, F, int(np.argmax(v))), _peak(v, F, int(np.argmin(v)))


@dataclasses.dataclass(frozen=True, eq=False)
class PVP(Result):
    """Peak-velocity points: |v| at the peak, the force there (signed, as measured) and the stroke direction.

    ``to_frame()`` is the table ``damperlab pvp --out`` writes, ``to_dict()`` the points its ``--json`` prints,
    ``pvp["F_N"]`` / ``pvp.F_N`` a column, ``plot(ax)`` Fig. 2.4 and ``report()`` a text summary.

    Parameters
    ----------
    v_peak : numpy.ndarray
        Peak velocity magnitude |v| of each point [m/s] (> 0 in both directions).
    F : numpy.ndarray
        Force at the velocity peak [N], signed as measured (negative in compression).
    direction : tuple of str
        Stroke direction of each point, "compression" or "rebound".
    freq : numpy.ndarray
        Excitation frequency of the run each point comes from [Hz] (NaN: unknown).
    amplitude : float, optional
        The runs' common position amplitude [m], when known.
    label : str
        A name for plots and reports.
    warnings : tuple of str
        Warnings raised while the points were made (e.g. runs of differing amplitude).
    """
    v_peak: np.ndarray              # |v| [m/s]
    F: np.ndarray                   # [N], negative in compression
    direction: tuple[str, ...]      # "compression" or "rebound"
    freq: np.ndarray                # excitation frequency of the run each point comes from [Hz] (NaN: unknown)
    amplitude: float | None = None  # [m], the common amplitude when known
    label: str = ""
    warnings: tuple[str, ...] = ()

    report_title = "PVP"

    def table(self) -> dict[str, Any]:
        """The columns of :meth:`to_csv` (``damperlab pvp --out``), in order."""
        return {"v_peak_mps": self.v_peak, "F_N": self.F, "direction": list(self.direction), "freq_hz": self.freq}

    def summary(self) -> dict[str, Any]:
        """What ``damperlab pvp --json`` prints of a PVP: label, amplitude and the points (the CLI adds the
        files, the convention and the input files' warnings)."""
        return {"label": self.label, "amplitude_m": self.amplitude,
                "points": [{"freq_hz": float(f), "direction": d, "v_peak_mps": float(v), "F_N": float(F)}
                           for v, F, d, f in zip(self.v_peak, self.F, self.direction, self.freq, strict=True)],
                "warnings": list(self.warnings)}

    def branch(self, direction: str) -> tuple[np.ndarray, np.ndarray]:
        """(|v|, F) of one direction, sorted by |v|.

        Parameters
        ----------
        direction : {"compression", "rebound"}
            The stroke direction to return.

        Returns
        -------
        v_peak, F : numpy.ndarray
            Peak velocity magnitude [m/s] and force [N] of that direction, sorted by |v|.
        """
        sel = np.array([d == direction for d in self.direction])
        order = np.argsort(self.v_peak[sel])
        return self.v_peak[sel][order], self.F[sel][order]

    def lookup_table(self) -> LookupTable:
        """Signed velocity (+ compression, - rebound) -> force, for ride simulations (Section 6.2.2)."""
        vc, Fc = self.branch(COMPRESSION)
        vr, Fr = self.branch(REBOUND)
        return LookupTable.from_points(np.concatenate([-vr, vc]), np.concatenate([Fr, Fc]), label=self.label)

    def to_csv(self, path: str | Path, convention: Convention = Convention.THESIS) -> Path:
        """A plain table (``pandas.read_csv(path)`` reads it as is): v_peak_mps, F_N, direction, freq_hz; the
        label, the amplitude and the sign of F go into the JSON sidecar ``<file>.json`` with damperlab's mark
        (``damperlab design --target`` reads it back).

        Parameters
        ----------
        path : str or pathlib.Path
            The table to write, in the format its extension names (.csv, .xlsx, .mat or .parquet); its
            sidecar is ``<path>.json``.
        convention : Convention or {"thesis", "dyno"}
            Sign of the force written: "thesis" negative in compression (4.5), "dyno" positive (said in the
            sidecar).

        Returns
        -------
        pathlib.Path
            The path written.
        """
        path = Path(path)
        check_format(path, "PVP table", TABLE_SUFFIXES)
        check_sidecar(path, "PVP table")
        doc: dict[str, object] = dict(convention_keys(convention))
        if self.label:
            doc["label"] = self.label
        if self.amplitude is not None:
            doc["amplitude_m"] = float(f"{self.amplitude:.6g}")
        write_columns(path, {"v_peak_mps": self.v_peak, "F_N": force_sign(convention) * self.F,
                             "direction": np.array(self.direction, dtype=object), "freq_hz": self.freq},
                      "PVP table", formats={"v_peak_mps": "%.7g", "F_N": "%.7g", "freq_hz": "%.6g"})
        write_sidecar(path, doc, "PVP table")
        return path

    def plot(self, ax: Any = None, *, title: str = "", others: Sequence[PVP] = (),
             convention: Convention = Convention.THESIS) -> Any:
        """Force at peak velocity against |v| (Fig. 2.4) on *ax* (or a new figure); *others* are drawn dashed for
        comparison. Returns the Figure and writes nothing (:func:`damperlab.plotting.save` writes it).

        Parameters
        ----------
        ax : Axes, optional
            Axes to draw on (None: a new figure).
        title : str
            Title of the axes.
        others : sequence of PVP
            Further PVPs drawn dashed for comparison.
        convention : Convention or {"thesis", "dyno"}
            Sign convention of the force axis ("thesis": negative in compression, (4.5); "dyno": positive).
        """
        return plot_pvp([self, *others], ax, title=title, convention=convention)


def pvp_from_cycles(cycles: Sequence[tuple[np.ndarray, np.ndarray]], *, freqs: Sequence[float] | None = None,
                    amplitude: float | None = None, label: str = "") -> PVP:
    """PVP from one (v, F) cycle per sine run; *freqs* the run frequencies (optional).

    Parameters
    ----------
    cycles : sequence of (numpy.ndarray, numpy.ndarray)
        One (v [m/s], F [N]) cycle per sine run.
    freqs : sequence of float, optional
        The run frequencies [Hz], one per cycle.
    amplitude : float, optional
        The runs' common position amplitude [m].
    label : str
        A name for plots and reports.
    """
    if not cycles:
        raise DamperlabError("a PVP needs at least one sine run")
    v_peak, F, direction, f_out = [], [], [], []
    for i, (v, Fi) in enumerate(cycles):
        (vc, Fc), (vr, Fr) = pick_peaks(v, Fi)
        f = np.nan if freqs is None else float(freqs[i])
        v_peak += [vc, -vr]
        F += [Fc, Fr]
        direction += [COMPRESSION, REBOUND]
        f_out += [f, f]
    return PVP(np.array(v_peak), np.array(F), tuple(direction), np.array(f_out), amplitude, label)


def pvp_from_model(params, freqs: Sequence[float] = LUT_FREQS_HZ, amplitude: float | None = None,
                   *, cycles: int = 2, dt: float | None = None, gas_compensate: bool = False) -> PVP:
    """PVP of simulated sines at *amplitude* (default full stroke, x_max / 2), picked in the last cycle.

    The run starts at rest at BDC; the first cycle carries the start-up
    transient, so *cycles* (default 2) are simulated and the last is used.

    Parameters
    ----------
    params : DamperParams
        The damper to simulate.
    freqs : sequence of float
        Sine frequencies [Hz], each > 0 and resolved by the step (default 0.1-2.5 Hz).
    amplitude : float, optional
        Position amplitude [m] (None: x_max / 2, the full stroke).
    cycles : int
        Cycles simulated per frequency; the points are picked in the last.
    dt : float, optional
        Step of the model [s] (None: the model's default step).
    gas_compensate : bool
        Subtract each run's static gas force (:func:`damperlab.measurements.conventions.static_gas_force` of its
        last cycle), as ``damperlab pvp --gas-compensate`` does for measured runs.
    """
    amp = default_amplitude(params, amplitude)
    if len(freqs) == 0:          # any sequence, a numpy array included
        raise DamperlabError("a PVP needs at least one excitation frequency")
    step = default_dt(params) if dt is None else dt
    out, warnings = [], []
    for f in freqs:
        if not (np.isfinite(f) and f > 0):
            raise DamperlabError(f"PVP frequency {f!r} Hz must be a finite number > 0")
        f_max = 1.0 / (MIN_STEPS_PER_PERIOD * step)
        if f > f_max:
            raise DamperlabError(f"PVP frequency {f:g} Hz: the model's step of {step:g} s resolves sines up to "
                                 f"{f_max:g} Hz ({MIN_STEPS_PER_PERIOD} steps per period); give frequencies <= "
                                 f"{f_max:g} Hz")
        every = max(1, int(round(1.0 / (f * 4000) / step)))   # about 4000 samples per cycle
        res = simulate(params, Sine(float(f), amp, cycles=float(cycles)), dt=step, out_dt=every * step)
        warnings += [f"{f:g} Hz: {w}" for w in res.warnings]
        last = res.t >= res.t[-1] - 1.0 / f * (1.0 - 1e-9)
        gas = static_gas_force(res.x[last], res.F[last]) if gas_compensate else 0.0
        out.append((res.v[last], res.F[last] - gas))
    pvp = pvp_from_cycles(out, freqs=list(freqs), amplitude=amp,
                          label=f"PVP of {params.name}" + (f" ({settings_text(params)})" if len(freqs) else "")
                          + f", simulated, amplitude {amp * 1e3:.3g} mm"
                          + (", static gas force subtracted" if gas_compensate else ""))
    return dataclasses.replace(pvp, warnings=tuple(warnings))


def pvp_from_measurements(measurements: Sequence, *, cutoff: float | str = "auto", order: int = 2,
                          n_cycles: int | None = None,
                          position_cutoff_hz: float | None = None) -> tuple[PVP, list]:
    """PVP of measured sine runs at one amplitude: each filtered, cycle-averaged, then picked.

    Returns the PVP and the processed runs. Runs whose amplitudes differ by
    more than 5 % from their median are reported in ``PVP.warnings``.

    Parameters
    ----------
    measurements : sequence of damperlab.measurements.Measurement
        Measured sine runs at one amplitude.
    cutoff : float or "auto"
        Low-pass cut-off of the force [Hz], or "auto" (residual analysis (3.1), Section 3.4.1).
    order : int
        Order of the Butterworth low-pass filter.
    n_cycles : int, optional
        Average the last *n_cycles* complete cycles of each run (None: all complete cycles).
    position_cutoff_hz : float, optional
        Low-pass cut-off of the position [Hz] (None: the force's cut-off).

    Returns
    -------
    (PVP, list of damperlab.measurements.Processed)
        The PVP and the processed runs.
    """
    if not measurements:
        raise DamperlabError("a PVP needs at least one sine run")
    processed = [process_measurement(m, cutoff=cutoff, order=order, n_cycles=n_cycles, average=True,
                                     position_cutoff_hz=position_cutoff_hz) for m in measurements]
    return pvp_from_processed(processed), processed


def pvp_from_processed(processed: Sequence) -> PVP:
    """PVP of cycle-averaged runs (:class:`~damperlab.measurements.processing.Processed`), picked in each averaged cycle.

    Runs whose amplitudes differ by more than 5 % from their median are
    reported in ``PVP.warnings`` (a PVP compares runs at one amplitude).

    Parameters
    ----------
    processed : sequence of damperlab.measurements.Processed
        Cycle-averaged runs, one point pair per run.
    """
    if not processed:
        raise DamperlabError("a PVP needs at least one sine run")
    for p in processed:
        if p.average is None:
            raise DamperlabError(f"{p.measurement.label} was not cycle-averaged; a PVP picks its points in one "
                                 "averaged cycle per run")
    amps = np.array([0.5 * (p.average.x.max() - p.average.x.min()) for p in processed])
    amp = float(np.median(amps))
    warnings = [warn(f"{p.measurement.label}: amplitude {a * 1e3:.3g} mm differs from the runs' median "
                     f"{amp * 1e3:.3g} mm by more than 5 %; a PVP compares runs at one amplitude", MeasurementWarning)
                for p, a in zip(processed, amps, strict=True) if abs(a / amp - 1.0) > 0.05]
    n_syn = sum(p.measurement.synthetic for p in processed)
    kind = ("synthetic" if n_syn == len(processed) else "measured" if n_syn == 0
            else f"measured and synthetic ({n_syn} synthetic)")
    pvp = pvp_from_cycles([(p.average.v, p.average.F) for p in processed],
                          freqs=[p.average.freq for p in processed], amplitude=amp,
                          label=f"PVP of {len(processed)} {kind} run(s)")
    return dataclasses.replace(pvp, warnings=tuple(warnings))


def cycle_characteristics(x: np.ndarray, v: np.ndarray, F: np.ndarray, dt: float) -> dict:
    """Energy per cycle (6.20), d_s (6.21), amplitude and the PVP points of one cycle.

    Peak velocities are magnitudes (|v| at the peak, > 0 in both directions, as the PVP's ``v_peak_mps``); the
    direction is in the key, the force keeps the sign of (4.5).

    Parameters
    ----------
    x : numpy.ndarray
        Rod position over one cycle [m].
    v : numpy.ndarray
        Rod velocity [m/s], positive in compression.
    F : numpy.ndarray
        Damper force [N], negative in compression.
    dt : float
        Sample interval [s].

    Returns
    -------
    dict
        ``energy_per_cycle_J`` [J], ``d_s_nspm`` [N*s/m], ``amplitude_m`` [m], the peak velocities [m/s] and
        forces there [N], ``F_min_N`` and ``F_max_N`` [N].
    """
    (vc, Fc), (vr, Fr) = pick_peaks(v, F)
    vc, vr = abs(vc), abs(vr)
    return {"energy_per_cycle_J": dissipated_energy(x, F), "d_s_nspm": equivalent_damping(x, v, F, dt),
            "amplitude_m": 0.5 * float(np.max(x) - np.min(x)),
            "v_peak_compression_mps": vc, "F_at_peak_compression_N": Fc,
            "v_peak_rebound_mps": vr, "F_at_peak_rebound_N": Fr,
            "F_min_N": float(np.min(F)), "F_max_N": float(np.max(F))}


@dataclasses.dataclass(frozen=True, eq=False)
class CVP(Result):
    """One closed cycle as force against velocity (Fig. 2.5), the thesis' sign of (4.5).

    ``to_frame()`` holds the cycle's t_s, x_m, v_mps, F_N (the columns ``damperlab process --cycles N --out``
    writes), ``to_dict()`` its characteristics, the per-run keys of ``damperlab characterise --json``
    (:func:`cycle_characteristics`: energy (6.20), d_s (6.21), the peaks), ``plot(ax)`` the CVP with its
    quarters coloured and ``report()`` a text summary.

    Parameters
    ----------
    t : numpy.ndarray
        Time over one period, without its repeated end point [s].
    x : numpy.ndarray
        Rod position at the samples of *t* [m].
    v : numpy.ndarray
        Rod velocity [m/s], positive in compression.
    F : numpy.ndarray
        Damper force [N], negative in compression (the thesis' sign, (4.5)).
    label : str
        A name for plots and reports.
    """
    t: np.ndarray                   # [s], one period without its repeated end point
    x: np.ndarray                   # [m]
    v: np.ndarray                   # [m/s]
    F: np.ndarray                   # [N], negative in compression
    label: str = ""

    report_title = "CVP"

    def table(self) -> dict[str, Any]:
        return {"t_s": self.t, "x_m": self.x, "v_mps": self.v, "F_N": self.F}

    def summary(self) -> dict[str, Any]:
        return cycle_characteristics(self.x, self.v, self.F, float(self.t[1] - self.t[0]))

    def plot(self, ax: Any = None, *, convention: Convention = Convention.THESIS) -> Any:
        """The CVP with the four quarters of Fig. 2.5 on *ax* (or a new figure); returns the Figure.

        Parameters
        ----------
        ax : Axes, optional
            Axes to draw on (None: a new figure).
        convention : Convention or {"thesis", "dyno"}
            Sign convention of the force axis: "thesis" (force negative in compression, (4.5)) or "dyno"
            (force positive in compression).

        Returns
        -------
        Figure
            The figure holding *ax*.
        """
        fig, ax = axes(ax)
        plot_cvp(ax, _closed(self.x), _closed(self.v), force_sign(convention) * _closed(self.F),
                 convention=convention)
        ax.set_title(self.label or "CVP", fontsize=9)
        ax.legend(fontsize=7)
        return fig


def cvp_of(processed: Any) -> CVP:
    """The averaged cycle of a processed record as a :class:`CVP` (refused when it was not averaged).

    Parameters
    ----------
    processed : damperlab.measurements.Processed
        A processed record (:func:`damperlab.measurements.process_measurement`) that was cycle-averaged.

    Returns
    -------
    CVP
        Its averaged cycle, labelled with the run, the frequency [Hz] and the number of cycles averaged.
    """
    if processed.average is None:
        raise DamperlabError(f"{processed.measurement.label} was not cycle-averaged; a CVP is one averaged cycle")
    a = processed.average
    return CVP(a.t, a.x, a.v, a.F, label=f"{processed.measurement.label}, {a.freq:.3g} Hz, {a.n_avg} cycles averaged")


# ---- look-up table (Section 6.2.2) ---------------------------------------------------------------

LUT_COLUMNS = {"v": Column("velocity", ("v", "velocity"), "v_mps", "velocity"),
               "F": Column("force", ("f", "force"), "F_N", "force")}


class LookupTable:
    """Damper force as a function of rod velocity, linear between points (Section 6.2.2, Fig. 6.8).

    ``LookupTable(v, F)``: v strictly increasing [m/s] (+ compression), F [N]
    (negative in compression). :meth:`force` interpolates linearly and, beyond
    the table, extrapolates the first/last segment linearly. Vectorised.

    Parameters
    ----------
    v : numpy.ndarray
        Rod velocities [m/s], strictly increasing, positive in compression (at least two points).
    F : numpy.ndarray
        Force at each velocity [N], negative in compression.
    label : str
        Where the table comes from (written as ``source`` into the CSV sidecar).
    """

    def __init__(self, v: np.ndarray, F: np.ndarray, *, label: str = ""):
        v = np.array(v, dtype=float)
        F = np.array(F, dtype=float)
        if v.ndim != 1 or v.shape != F.shape or v.size < 2:
            raise DamperlabError(f"a look-up table needs two 1-D arrays of equal length >= 2, got shapes "
                                 f"{v.shape} and {F.shape}")
        if not (np.all(np.isfinite(v)) and np.all(np.isfinite(F))):
            raise DamperlabError("a look-up table must hold finite numbers only")
        bad = np.flatnonzero(np.diff(v) <= 0)
        if bad.size:
            raise DamperlabError(f"look-up table velocities must strictly increase; v[{bad[0] + 1}] = "
                                 f"{v[bad[0] + 1]:g} m/s follows {v[bad[0]]:g} m/s")
        v.setflags(write=False)
        F.setflags(write=False)
        self.v, self.F, self.label = v, F, label

    @classmethod
    def from_points(cls, v: np.ndarray, F: np.ndarray, *, label: str = "") -> LookupTable:
        """Sort points by velocity (duplicates are refused).

        Parameters
        ----------
        v : array_like
            Rod velocities [m/s] in any order, positive in compression; duplicates are refused.
        F : array_like
            Force at each velocity [N], negative in compression.
        label : str
            Where the table comes from.
        """
        order = np.argsort(np.asarray(v, dtype=float), kind="stable")
        return cls(np.asarray(v, dtype=float)[order], np.asarray(F, dtype=float)[order], label=label)

    def force(self, v):
        """F(v), linear interpolation and end-segment extrapolation; scalar in, float out.

        Parameters
        ----------
        v : float or array_like
            Rod velocity [m/s], positive in compression.

        Returns
        -------
        float or numpy.ndarray
            Damper force [N], negative in compression.
        """
        va = np.asarray(v, dtype=float)
        F = np.interp(va, self.v, self.F)
        lo_slope = (self.F[1] - self.F[0]) / (self.v[1] - self.v[0])
        hi_slope = (self.F[-1] - self.F[-2]) / (self.v[-1] - self.v[-2])
        F = np.where(va < self.v[0], self.F[0] + lo_slope * (va - self.v[0]), F)
        F = np.where(va > self.v[-1], self.F[-1] + hi_slope * (va - self.v[-1]), F)
        return float(F) if F.ndim == 0 else F

    __call__ = force

    def to_csv(self, path: str | Path, metadata: dict[str, Any] | None = None) -> Path:
        """A plain table v_mps, F_N in the format the extension names (a CSV that ``pandas.read_csv(path)`` reads
        as is, .xlsx, .mat or .parquet); the label (``source``) and
        *metadata* (e.g. the damper's ``L_ext_m``, ``x_max_m``, which ``ride --damper lut:FILE`` takes) go
        into the JSON sidecar ``<file>.json``.

        Parameters
        ----------
        path : str or pathlib.Path
            The table to write (its sidecar is ``<path>.json``).
        metadata : dict, optional
            Further keys for the JSON sidecar (e.g. ``L_ext_m`` [m], ``x_max_m`` [m]).

        Returns
        -------
        pathlib.Path
            The path written.
        """
        meta = ({"source": self.label} if self.label else {}) | dict(metadata or {})
        return write_table(path, {"v_mps": self.v, "F_N": self.F}, meta or None, what="look-up table", plain=True)

    @classmethod
    def from_csv(cls, path: str | Path) -> LookupTable:
        """Read columns v_mps, F_N (or 'velocity [mm/s]', 'force [kN]', ...) from a CSV, or from the .xlsx, .mat or
        .parquet table :meth:`to_csv` writes.

        Parameters
        ----------
        path : str or pathlib.Path
            A table with a velocity and a force column (units from the column names, e.g. mm/s, kN).
        """
        table = read_table(path, LUT_COLUMNS)
        try:
            return cls(table.columns["v"], table.columns["F"], label=str(table.metadata.get("source", path)))
        except DamperlabError as exc:
            raise DamperlabError(f"{path}: {exc}") from None

    def __repr__(self) -> str:
        return f"LookupTable({self.v.size} points, v {self.v[0]:.3g}..{self.v[-1]:.3g} m/s)"


def lut_from_model(params, freqs: Sequence[float] = LUT_FREQS_HZ, amplitude: float | None = None) -> LookupTable:
    """The look-up table of Section 6.2.2: PVP of simulated full-stroke sines (default 0.1-2.5 Hz, x_max / 2).

    Parameters
    ----------
    params : DamperParams
        The damper to simulate.
    freqs : sequence of float
        Sine frequencies [Hz] (default 0.1-2.5 Hz).
    amplitude : float, optional
        Position amplitude of the sines [m] (None: x_max / 2, the full stroke).
    """
    pvp = pvp_from_model(params, freqs, amplitude)
    lut = pvp.lookup_table()
    return LookupTable(lut.v, lut.F, label=pvp.label)
