"""The rig record: :class:`Measurement`, and :func:`load_measurement`, which reads any rig export into one (Section 3.1).

A record holds time t [s], rod position x [m] and load-cell force F [N], evenly sampled, with whatever metadata
the file carries. The file formats are read by :mod:`damperlab.measurements.readers`, the columns mapped by
:mod:`damperlab.measurements.channels`; damperlab's own tables (``t_s,x_m,F_N`` with a JSON sidecar) are
described in :mod:`damperlab.measurements.tables`.

Conventions (those of the model, Section 4.1 and (4.5)): x is the rod
position from full extension, positive in compression; F is the load-cell
force, negative in compression. Convert other rig conventions before.

The reader never drops or mends data silently: every malformed row is an
error naming the file, the line and the rule. An unevenly sampled record is
refused unless the caller asks for it to be resampled, and the resampling is
then recorded in the metadata (key ``resampled``).
"""
from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from .channels import SIGN_UNSTATED, ReadOptions, read_channels
from .conventions import flipped_sign
from .profiles import apply_filename
from .tables import write_table

#: relative deviation of one time step from the median step accepted as even sampling
SAMPLING_TOLERANCE = 0.05
MIN_SAMPLES = 8


def _where(label: str, first_line: int | None, k: int) -> str:
    """'run.csv, line 12 (data row 10)' for a file, 'label, sample 10' for arrays (k: 0-based row)."""
    if first_line is None:
        return f"{label}, sample {k + 1}"
    return f"{label}, line {first_line + k} (data row {k + 1})"


def check_sampling(t: np.ndarray, label: str, *, first_line: int | None = None,
                   tolerance: float = SAMPLING_TOLERANCE, where: Callable[[int], str] | None = None) -> float | None:
    """Check that *t* strictly increases; return None if evenly sampled, else the median step.

    A step deviating from the median step by more than *tolerance* (relative)
    makes the record uneven; the caller decides whether to refuse or resample.
    *first_line* is the file line of the first row (None for in-memory arrays);
    *where* (row -> 'file, line ...') names a row of another format.
    """
    at = where or (lambda k: _where(label, first_line, k))
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0.0)
    if bad.size:
        k = int(bad[0]) + 1
        what = " (a duplicated stamp)" if t[k] == t[k - 1] else ""
        raise DamperlabError(f"{at(k)}: time {t[k]:.9g} s is not after the previous "
                             f"{t[k - 1]:.9g} s; time must strictly increase{what}")
    # the median step, found in place (np.median would copy the steps), then the largest deviation from it
    k1, k2 = (dt.size - 1) // 2, dt.size // 2
    dt.partition([k1, k2])
    med = 0.5 * (float(dt[k1]) + float(dt[k2]))
    dt -= med
    np.abs(dt, out=dt)
    uneven = bool(np.any(dt > tolerance * med))
    return med if uneven else None


def uneven_error(t: np.ndarray, med: float, label: str, first_line: int | None,
                 tolerance: float, where: Callable[[int], str] | None = None) -> DamperlabError:
    at = where or (lambda k: _where(label, first_line, k))
    dt = np.diff(t)
    off = np.flatnonzero(np.abs(dt - med) > tolerance * med)
    k = int(off[0]) + 1
    fix = ("resample it onto a uniform grid with --resample (API: resample=True)" if (first_line is not None or where)
           else "resample it onto a uniform grid first")
    return DamperlabError(
        f"{at(k)}: time step {dt[k - 1]:.6g} s differs from the median step {med:.6g} s "
        f"by {abs(dt[k - 1] / med - 1):.0%} (tolerance {tolerance:.0%}; {off.size} uneven steps in all); {fix}")



def resample_uniform(t: np.ndarray, x: np.ndarray, F: np.ndarray, extras: Mapping[str, np.ndarray], med: float,
                     tolerance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray], str]:
    """Linear interpolation of an unevenly sampled record onto a uniform grid at its median step."""
    n_uneven = int(np.count_nonzero(np.abs(np.diff(t) - med) > tolerance * med))
    tu = t[0] + med * np.arange(int(math.floor((t[-1] - t[0]) / med + 1e-9)) + 1)
    note = (f"linearly interpolated from {t.size} uneven samples ({n_uneven} steps off the "
            f"median by more than {tolerance:.0%}) onto {tu.size} samples at {1 / med:.6g} Hz")
    ex = {k: np.interp(tu, t, v) for k, v in extras.items()}
    return tu, np.interp(tu, t, x), np.interp(tu, t, F), ex, note



def load_measurement(path: str | Path, options: ReadOptions | None = None, **kwargs: Any) -> Measurement:
    """Read any rig export into a :class:`Measurement` (:mod:`damperlab.measurements.channels`).

    *options* (or keyword arguments of :class:`~damperlab.measurements.channels.ReadOptions`) choose the
    columns, signs and zero; a profile adds its defaults and the metadata from the file name. The mapping used
    is recorded in the metadata (``columns``), the conventions applied in ``conventions``, date-time stamps in
    ``start_time``. An unevenly sampled record is refused unless ``resample`` is set.

    Parameters
    ----------
    path : str or pathlib.Path
        A rig export: CSV/text, Excel, .mat, HDF5, Parquet, LabVIEW TDMS or ASAM MDF4.
    options : ReadOptions, optional
        How to read it (columns, force_positive, position_positive, position_zero, resample, profile, ...).
    kwargs : Any
        Fields of :class:`~damperlab.measurements.channels.ReadOptions` that replace those of *options*.
    """
    opts = (options or ReadOptions())
    if kwargs:
        opts = dataclasses.replace(opts, **kwargs)
    path = Path(path)
    rec = read_channels(path, opts)
    opts, raw, meta = rec.options, rec.raw, rec.metadata
    t, x, F, extras = rec.t, rec.x, rec.F, rec.extras
    label = raw.label
    if opts.profile is not None:
        meta.update(apply_filename(opts.profile, path, meta))
    first_line = raw.first_line
    if t.size < MIN_SAMPLES:
        raise DamperlabError(f"{label}: {t.size} data rows; a measurement needs at least {MIN_SAMPLES}")
    med = check_sampling(t, label, first_line=first_line, where=raw.where, tolerance=opts.tolerance)
    if med is not None:
        if not opts.resample:
            raise uneven_error(t, med, label, first_line, opts.tolerance, where=raw.where)
        t, x, F, extras, note = resample_uniform(t, x, F, extras, med, opts.tolerance)
        meta["resampled"] = note
    if opts.force_positive is None and opts.position_positive is None and not rec.stated:
        hint = _sign_hint(x, F, (t.size - 1) / float(t[-1] - t[0]))
        if hint:
            # the commands refuse such a record (damperlab.measurements.sanity.checked); the API reads it and says so
            meta[SIGN_UNSTATED] = hint
            meta["warnings"] = "; ".join(w for w in (str(meta.get("warnings", "")), f"{label}: {hint}") if w)
    for a in (t, x, F, *extras.values()):
        a.setflags(write=False)
    return Measurement(t, x, F, meta, path, channels=extras)


def _sign_hint(x: np.ndarray, F: np.ndarray, fs: float) -> str | None:
    """Why the force looks recorded positive in compression (or the position growing in extension), or None: a
    damper's force opposes its motion, so in the model's convention the force while compressing lies below the
    force while rebounding (:func:`damperlab.measurements.conventions.flipped_sign`)."""
    sides = flipped_sign(x, F, fs)
    if sides is None:
        return None
    f_c, f_r = sides
    return (f"the force while compressing (median {f_c:.0f} N) lies above the force while rebounding ({f_r:.0f} N), "
            "so the file's force looks positive in compression (or its position grows in extension), and the file "
            "does not say which; damperlab reads F negative and x growing in compression (4.5), so state the "
            "file's convention: --force-positive compression (or --position-positive extension, or a dyno "
            "profile), or --force-positive rebound to read the force as it is")

@dataclasses.dataclass(frozen=True, eq=False)
class Measurement:
    """A rig record: time t [s], rod position x [m] and load-cell force F [N], evenly sampled.

    Arrays are read-only float64 copies. ``metadata`` holds whatever the file
    says (damper, n_c, excitation, temperature, date, synthetic, resampled, ...);
    ``source`` is the file it came from (None when built in memory).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s], evenly spaced.
    x : numpy.ndarray
        Rod position [m], positive in compression.
    F : numpy.ndarray
        Load-cell force [N], negative in compression (the thesis' sign, (4.5)).
    metadata : mapping
        Whatever the file says (damper, n_c, excitation, temperature, date, synthetic, resampled, ...).
    source : pathlib.Path, optional
        The file the record came from (None when built in memory).
    channels : mapping of str to numpy.ndarray
        Extra channels by name, each as long as *t*: ``temperature_C`` [degC] and every other column of the file.
    """
    t: np.ndarray
    x: np.ndarray
    F: np.ndarray
    metadata: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    source: Path | None = None
    #: extra channels by name, each as long as t: ``temperature_C`` [degC] and every other column of the file
    channels: Mapping[str, np.ndarray] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        label = str(self.source) if self.source else "measurement"
        arrays = {}
        for name in ("t", "x", "F"):
            a = _frozen(getattr(self, name))
            if a.ndim != 1:
                raise DamperlabError(f"{label}: {name} must be a 1-D array, got shape {a.shape}")
            if not np.isfinite(a).all():
                raise DamperlabError(f"{label}: {name} holds NaN or inf values")
            arrays[name] = a
        if not (arrays["t"].size == arrays["x"].size == arrays["F"].size):
            raise DamperlabError(f"{label}: t, x and F must have equal lengths, got "
                                 f"{arrays['t'].size}, {arrays['x'].size}, {arrays['F'].size}")
        if arrays["t"].size < MIN_SAMPLES:
            raise DamperlabError(f"{label}: {arrays['t'].size} samples; a measurement needs at least {MIN_SAMPLES}")
        med = check_sampling(arrays["t"], label)
        if med is not None:
            raise uneven_error(arrays["t"], med, label, None, SAMPLING_TOLERANCE)
        for name, a in arrays.items():
            object.__setattr__(self, name, a)
        chans = {}
        for name, c in dict(self.channels).items():
            a = _frozen(c)
            if a.shape != arrays["t"].shape:
                raise DamperlabError(f"{label}: channel {name!r} has {a.size} samples but t has {arrays['t'].size}")
            chans[str(name)] = a
        object.__setattr__(self, "channels", chans)
        object.__setattr__(self, "metadata", dict(self.metadata))
        if self.source is not None:
            object.__setattr__(self, "source", Path(self.source))

    # ---- derived -------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        """The sampling step [s] (the record is evenly sampled, so the mean step)."""
        return float(self.t[-1] - self.t[0]) / (self.t.size - 1)

    @property
    def sample_rate(self) -> float:
        """Sampling frequency [Hz]."""
        return 1.0 / self.dt

    @property
    def duration(self) -> float:
        """Time from the first sample to the last [s]."""
        return float(self.t[-1] - self.t[0])

    @property
    def span(self) -> float:
        """Time the samples cover [s]: samples times the step, one step more than :attr:`duration` (each sample
        stands for one step; N cycles of m samples each span N periods exactly, the time a cycle count needs)."""
        return float(self.t.size) * self.dt

    @property
    def synthetic(self) -> bool:
        """True when the record says it was generated by damperlab's synthetic rig."""
        return bool(self.metadata.get("synthetic", False))

    @property
    def temperature(self) -> np.ndarray | None:
        """The temperature channel [degC], None when the file has none."""
        return self.channels.get("temperature_C")

    @property
    def label(self) -> str:
        return str(self.source) if self.source else "measurement"

    def replace(self, **changes: Any) -> Measurement:
        """A copy with the given fields replaced (:func:`dataclasses.replace`).

        Parameters
        ----------
        changes : Any
            New values of fields, by name (t [s], x [m], F [N], metadata, source, channels).
        """
        return dataclasses.replace(self, **changes)

    def excitation_frequency(self) -> float | None:
        """The excitation frequency [Hz] if the metadata give one (``freq_hz`` or ``excitation: sine 2 Hz ...``)."""
        for key in ("freq_hz", "frequency_hz", "f_hz"):
            if key in self.metadata:
                try:
                    return float(self.metadata[key])
                except (TypeError, ValueError):
                    raise DamperlabError(f"{self.label}: metadata {key} = {self.metadata[key]!r} is not a number") from None
        m = re.search(r"([-+]?\d*\.?\d+(?:[eE][-+]?\d+)?)\s*Hz", str(self.metadata.get("excitation", "")))
        return float(m.group(1)) if m else None

    # ---- files ---------------------------------------------------------------------------
    @classmethod
    def from_csv(cls, path: str | Path, *, resample: bool = False,
                 tolerance: float = SAMPLING_TOLERANCE, **options: Any) -> Measurement:
        """Read and validate a measurement file (see the module docstring for the format).

        With ``resample=True`` an unevenly sampled record is linearly
        interpolated onto a uniform grid at its median step, and the metadata
        key ``resampled`` says so; otherwise it is refused. Any export format
        of :mod:`damperlab.measurements.readers` is read; *options* are those of
        :class:`damperlab.measurements.channels.ReadOptions` (columns, signs, zero, profile).

        Parameters
        ----------
        path : str or pathlib.Path
            The measurement file.
        resample : bool
            Interpolate an unevenly sampled record onto a uniform grid at its median step (else it is refused).
        tolerance : float
            Largest relative deviation of a time step from the median step for the record to count as evenly sampled
            (a fraction, default 0.05).
        options : Any
            Further options of :class:`damperlab.measurements.channels.ReadOptions` (columns, signs, zero, profile, ...).
        """
        return cls.from_file(path, resample=resample, tolerance=tolerance, **options)

    @classmethod
    def from_file(cls, path: str | Path, **options: Any) -> Measurement:
        """Read any rig export (CSV/text, Excel, .mat, HDF5, Parquet, TDMS, MDF4): :func:`load_measurement`.

        Parameters
        ----------
        path : str or pathlib.Path
            A rig export: CSV/text, Excel, .mat, HDF5, Parquet, LabVIEW TDMS or ASAM MDF4.
        options : Any
            Options of :class:`damperlab.measurements.channels.ReadOptions` (columns, force_positive, position_zero, resample,
            tolerance, profile, ...).
        """
        try:
            opts = ReadOptions(**options)
        except TypeError as exc:
            raise DamperlabError(f"Measurement.from_file: {exc}") from None
        return load_measurement(path, opts)

    def to_frame(self):
        """A pandas DataFrame of t_s, x_m, F_N and the extra channels, the metadata in ``DataFrame.attrs``
        (``Measurement.from_file(path).to_frame()`` reads any export, damperlab's own files included, into pandas)."""
        import pandas as pd
        frame = pd.DataFrame({"t_s": self.t, "x_m": self.x, "F_N": self.F, **dict(self.channels)}, copy=False)
        frame.attrs.update(self.metadata)
        return frame

    def to_csv(self, path: str | Path) -> Path:
        """Write the columns t_s, x_m, F_N (SI) as a plain table in the format the extension names (.csv, .xlsx,
        .mat or .parquet) and the metadata into its JSON sidecar ``<file>.json`` (:func:`write_table`).

        Parameters
        ----------
        path : str or pathlib.Path
            The table to write (its sidecar is ``<path>.json``).

        Returns
        -------
        pathlib.Path
            The path written.
        """
        return write_table(path, {"t_s": self.t, "x_m": self.x, "F_N": self.F}, self.metadata)


def _frozen(a: Any) -> np.ndarray:
    """A read-only float64 1-D view: arrays the reader made read-only are taken as they are (no copy of a
    10-million-row record), anything else is copied so the caller's array can never change the measurement."""
    if isinstance(a, np.ndarray) and a.dtype == np.float64 and not a.flags.writeable:
        return a
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out
