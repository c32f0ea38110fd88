"""Rig measurement files: read, validate and write force/position time histories (Section 3.1).

A measurement file is a CSV with one header row and at least a time, a
position and a force column, as the rig's LVDT and load cell record them::

    # damper: tfx-baseline
    # n_c: 0
    # excitation: sine 2 Hz, 39 mm
    # temperature: 24 degC
    t_s,x_m,F_N
    0.0000,0.000000,-183.2
    ...

Each column header names its quantity and declares its unit, either as a
suffix (``t_s``, ``x_mm``, ``F_kN``) or in brackets (``position [mm]``,
``force (kN)``); units go through :mod:`damperlab.units`, values are held in
SI. Metadata come from ``# key: value`` lines above the header and/or from a
JSON sidecar ``<file>.json`` (``run.csv.json``; ``run.json`` only when it says
that damperlab wrote it, :func:`sidecar_of`); a key given in both with different
values is an error.

Conventions (those of the model, Section 4.1 and (4.5)): x is the rod
position from full extension, positive in compression; F is the load-cell
force, negative in compression. Convert other rig conventions before.

The reader never drops or mends data silently: every malformed row is an
error naming the file, the line and the rule. An unevenly sampled record is
refused unless the caller asks for it to be resampled, and the resampling is
then recorded in the metadata (key ``resampled``).
"""
from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..outputs import (
    SIDECAR_KEY,
    TABLE_SUFFIXES,
    check_format,
    check_sidecar,
    is_damperlab_sidecar,
    mark_line,
    read_columns,
    read_sidecar,
    sidecar_path,
    warn,
    write_columns,
    write_sidecar,
    write_text,
)
from ..units import dimension_of, to_si
from .conventions import describe, force_sign
from .readers import coerce_value

#: relative deviation of one time step from the median step accepted as even sampling
SAMPLING_TOLERANCE = 0.05
MIN_SAMPLES = 8



@dataclasses.dataclass(frozen=True)
class Column:
    """One quantity a CSV must hold: its dimension, the header names accepted, the name written."""
    dimension: str
    names: tuple[str, ...]          # lower case, without unit
    canonical: str                  # header written by damperlab, e.g. 't_s'
    long: str                       # e.g. 'time' (for the bracket form 'time [s]')

    def hint(self) -> str:
        return f"{self.long} ({self.canonical} or '{self.long} [unit]')"


MEASUREMENT_COLUMNS: dict[str, Column] = {
    "t": Column("time", ("t", "time"), "t_s", "time"),
    "x": Column("length", ("x", "pos", "position", "displacement", "stroke"), "x_m", "position"),
    "F": Column("force", ("f", "force", "load"), "F_N", "force"),
}

_BRACKET = re.compile(r"^\s*(?P<name>[A-Za-z][\w ]*?)\s*[\[(]\s*(?P<unit>[^\])]*?)\s*[\])]\s*$")
_SUFFIX = re.compile(r"^\s*(?P<name>[A-Za-z][A-Za-z]*)_(?P<unit>[^\s]+)\s*$")


_DECIMAL_COMMA = re.compile(r"^[-+]?\d*,\d+([eE][-+]?\d+)?$")

# unit spellings that cannot be written in a column suffix (``v_mps``)
_SUFFIX_UNITS = {"mps": "m/s", "mmps": "mm/s", "mps2": "m/s2"}


def _parse_header_cell(cell: str) -> tuple[str, str | None]:
    """``'position [mm]'`` -> ``('position', 'mm')``; ``'F_kN'`` -> ``('f', 'kN')``; bare name -> (name, None)."""
    m = _BRACKET.match(cell) or _SUFFIX.match(cell)
    if m:
        unit = m.group("unit").strip()
        return m.group("name").strip().lower(), _SUFFIX_UNITS.get(unit, unit)
    return cell.strip().lower(), None


def _match_columns(header: list[str], spec: Mapping[str, Column], label: str) -> tuple[dict[str, tuple[int, float]], list[str]]:
    """Map each quantity of *spec* to (column index, factor to SI); return also the unused columns."""
    found: dict[str, tuple[int, float]] = {}
    unused: list[str] = []
    for i, cell in enumerate(header):
        name, unit = _parse_header_cell(cell)
        quantity = next((q for q, col in spec.items() if name in col.names), None)
        if quantity is None:
            unused.append(cell.strip() or f"(unnamed column {i + 1})")
            continue
        col = spec[quantity]
        if unit is None:
            raise DamperlabError(f"{label}: column {cell.strip()!r} declares no unit; write it as "
                                 f"{col.canonical!r} or '{name} [unit]'")
        if quantity in found:
            raise DamperlabError(f"{label}: two columns give the {col.long} ({header[found[quantity][0]].strip()!r} "
                                 f"and {cell.strip()!r}); keep one")
        try:
            dim = dimension_of(unit)
        except DamperlabError as exc:
            raise DamperlabError(f"{label}: column {cell.strip()!r}: {exc}") from None
        if dim != col.dimension:
            raise DamperlabError(f"{label}: column {cell.strip()!r} declares unit {unit!r}, a {dim}; "
                                 f"the {col.long} column needs a {col.dimension} unit")
        factor = to_si(1.0, unit)
        found[quantity] = (i, factor)
    missing = [q for q in spec if q not in found]
    if missing:
        wanted = ", ".join(spec[q].hint() for q in missing)
        have = ", ".join(c.strip() for c in header) or "none"
        raise DamperlabError(f"{label}: missing column for {wanted}; the header has: {have}")
    return found, unused


def sidecar_of(path: str | Path) -> Path | None:
    """The JSON sidecar whose metadata a record's reader merges, or None (issue 27).

    ``<file>.json`` (``run.csv.json``) is the record's sidecar by its name: damperlab's, or one the user wrote
    for that file. ``run.json`` is taken only when it says inside that damperlab wrote it
    (:func:`damperlab.outputs.is_damperlab_sidecar`); a user's own ``run.json`` is left alone, with a note.

    Parameters
    ----------
    path : str or pathlib.Path
        The record.
    """
    path = Path(path)
    own = sidecar_path(path)
    if own != path and own.is_file():
        return own
    alt = path.with_suffix(".json")
    if alt == path or not alt.is_file():
        return None
    if is_damperlab_sidecar(read_sidecar(alt)):
        return alt
    warn(f"{alt} beside {path.name} is not damperlab's sidecar (it has no {SIDECAR_KEY!r} key): left alone, not "
         f"read as the record's metadata (metadata for {path.name} go in {own.name})")
    return None


def _same_value(a: Any, b: Any) -> bool:
    """Header and sidecar agree: equal numbers (2 and 2.0 alike) or equal text."""
    def number(v):
        return isinstance(v, (int, float)) and not isinstance(v, bool)
    if number(a) and number(b):
        return math.isclose(float(a), float(b), rel_tol=1e-12, abs_tol=0.0)
    return str(a) == str(b)


def merge_metadata(header_meta: dict[str, Any], path: Path, label: str) -> dict[str, Any]:
    side = sidecar_of(path)
    if side is None:
        return header_meta
    try:
        data = json.loads(side.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise DamperlabError(f"{side}: metadata sidecar of {label} is not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise DamperlabError(f"{side}: metadata sidecar of {label} must hold a JSON object (key: value)")
    merged = dict(header_meta)
    for key, val in data.items():
        if key == SIDECAR_KEY:                  # says whose the sidecar is, not something about the record
            continue
        if key in merged and not _same_value(merged[key], val):
            raise DamperlabError(f"{label}: metadata {key!r} is {merged[key]!r} in the file header but "
                                 f"{val!r} in {side.name}; give it once or make them agree")
        merged[key] = val
    return merged


@dataclasses.dataclass(frozen=True)
class Table:
    """Numeric columns read from a CSV: SI arrays by quantity, the metadata and where rows start."""
    columns: dict[str, np.ndarray]
    metadata: dict[str, Any]
    first_line: int                 # file line number (1-based) of the first data row
    unused_columns: list[str]


def read_table(path: str | Path, spec: Mapping[str, Column]) -> Table:
    """Read a CSV with unit-declaring headers into SI arrays, one for each quantity in *spec*.

    Shared by measurement files, PVP tables and look-up tables. Raises
    :class:`DamperlabError` naming the file, the line and the rule for a
    missing file, a missing column, a short row or a non-numeric / NaN value.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file; headers declare their units (e.g. ``x_m``, ``position [mm]``).
    spec : mapping of str to Column
        The quantities to read, by name, each with its dimension and the header names accepted.

    Returns
    -------
    Table
        The columns converted to SI, the metadata and the line of the first data row.
    """
    from ..outputs import note_input
    path = Path(path)
    label = str(path)
    note_input(path)
    if path.suffix.lower() in BINARY_TABLE_SUFFIXES:
        return _read_binary_table(path, spec)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise DamperlabError(f"{label}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DamperlabError(f"{label}: cannot be read as a text file ({exc})") from None
    lines = text.splitlines()
    meta: dict[str, Any] = {}
    i = 0
    while i < len(lines) and (lines[i].lstrip().startswith("#") or not lines[i].strip()):
        body = lines[i].lstrip()[1:].strip() if lines[i].strip() else ""
        if ":" in body:
            key, _, val = body.partition(":")
            meta[key.strip()] = coerce_value(val)
        i += 1
    if i >= len(lines):
        raise DamperlabError(f"{label}: no header row (expected e.g. 't_s,x_m,F_N')")
    header_line = i + 1
    delimiter = next((d for d in (",", ";", "\t") if d in lines[i]), ",")
    header = next(csv.reader([lines[i]], delimiter=delimiter))
    found, unused = _match_columns(header, spec, label)
    data_lines = lines[i + 1:]
    while data_lines and not data_lines[-1].strip():      # trailing blank lines are not data
        data_lines.pop()
    if not data_lines:
        raise DamperlabError(f"{label}: the header (line {header_line}) is followed by no data rows")
    n = len(data_lines)
    out = {q: np.empty(n) for q in spec}
    order = list(found.items())
    for r, row in enumerate(csv.reader(data_lines, delimiter=delimiter)):
        lineno = header_line + 1 + r
        if len(row) != len(header):
            what = "an empty row" if not any(c.strip() for c in row) else f"{len(row)} fields"
            raise DamperlabError(f"{label}, line {lineno} (data row {r + 1}): {what}, but the header has "
                                 f"{len(header)} columns")
        for q, (col, factor) in order:
            cell = row[col].strip()
            try:
                if "_" in cell:              # Python's float() takes 1_000; no CSV reader or spreadsheet does
                    raise ValueError(cell)
                value = float(cell)
            except ValueError:
                hint = (" (a decimal comma? write decimals with a point)" if _DECIMAL_COMMA.match(cell) else "")
                raise DamperlabError(f"{label}, line {lineno} (data row {r + 1}): column {header[col].strip()!r} "
                                     f"value {cell!r} is not a number{hint}") from None
            if not math.isfinite(value):
                raise DamperlabError(f"{label}, line {lineno} (data row {r + 1}): column {header[col].strip()!r} "
                                     f"value {cell!r} is not a finite number (NaN/inf are not accepted)")
            out[q][r] = value * factor
    return Table(out, merge_metadata(meta, path, label), header_line + 1, unused)


#: the table formats damperlab writes that are not text (read by :func:`damperlab.outputs.read_columns`)
BINARY_TABLE_SUFFIXES = tuple(s for s, f in TABLE_SUFFIXES.items() if f != "csv")


def _read_binary_table(path: Path, spec: Mapping[str, Column]) -> Table:
    """:func:`read_table` of an .xlsx, .mat or .parquet table (what damperlab writes under those names): the
    same header rules (units from the names) and the same refusal of a cell that is not a finite number."""
    label = str(path)
    cols = read_columns(path, label)
    header = list(cols)
    found, unused = _match_columns(header, spec, label)
    out: dict[str, np.ndarray] = {}
    for q, (i, factor) in found.items():
        try:
            a = np.asarray(cols[header[i]], dtype=float)
        except (TypeError, ValueError):
            raise DamperlabError(f"{label}: column {header[i]!r} holds text; it must hold numbers") from None
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise DamperlabError(f"{label}, data row {bad[0] + 1}: column {header[i]!r} is empty or not a finite "
                                 "number (NaN/inf are not accepted)")
        out[q] = a * factor
    if not all(a.size for a in out.values()):
        raise DamperlabError(f"{label}: the header is followed by no data rows")
    return Table(out, merge_metadata({}, path, label), 2, unused)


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


_uneven_error = uneven_error


def resample_uniform(t: np.ndarray, x: np.ndarray, F: np.ndarray, extras: Mapping[str, np.ndarray], med: float,
                     tolerance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray], str]:
    """Linear interpolation of an unevenly sampled record onto a uniform grid at its median step."""
    n_uneven = int(np.count_nonzero(np.abs(np.diff(t) - med) > tolerance * med))
    tu = t[0] + med * np.arange(int(math.floor((t[-1] - t[0]) / med + 1e-9)) + 1)
    note = (f"linearly interpolated from {t.size} uneven samples ({n_uneven} steps off the "
            f"median by more than {tolerance:.0%}) onto {tu.size} samples at {1 / med:.6g} Hz")
    ex = {k: np.interp(tu, t, v) for k, v in extras.items()}
    return tu, np.interp(tu, t, x), np.interp(tu, t, F), ex, note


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
            raise _uneven_error(arrays["t"], med, label, None, SAMPLING_TOLERANCE)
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
        """Read any rig export (CSV/text, Excel, .mat, HDF5, Parquet): :func:`damperlab.measurements.channels.load_measurement`.

        Parameters
        ----------
        path : str or pathlib.Path
            A rig export: CSV/text, Excel, .mat, HDF5 or Parquet.
        options : Any
            Options of :class:`damperlab.measurements.channels.ReadOptions` (columns, force_positive, position_zero, resample,
            tolerance, profile, ...).
        """
        from .channels import ReadOptions, load_measurement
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


def write_table(path: str | Path, columns: Mapping[str, np.ndarray], metadata: Mapping[str, Any] | None = None,
                *, what: str = "measurement", plain: bool = True) -> Path:
    """Write named SI columns as a table in the format the extension names (.csv, .xlsx, .mat, .parquet:
    :func:`damperlab.outputs.write_columns`), all of which the reader reads back.

    By default (*plain*) the table is a bare one (a CSV that ``pandas.read_csv(path)`` reads with no options, and the
    metadata, with damperlab's mark, go into the JSON sidecar ``<file>.json`` that the reader merges
    (:func:`merge_metadata`) and by which damperlab knows the table as its own
    (:func:`damperlab.outputs.is_own_file`). ``plain=False`` writes the metadata as ``# key: value`` lines above
    the header of a CSV instead (the format of earlier versions, which the reader still reads). The sidecar is
    JSON whatever the table's format.

    Parameters
    ----------
    path : str or pathlib.Path
        The table to write (.csv, .xlsx, .mat or .parquet; *plain* False: .csv).
    columns : mapping of str to numpy.ndarray
        Columns by header name, in SI units (the names say which, e.g. ``t_s``, ``F_N``).
    metadata : mapping, optional
        Keys written into the JSON sidecar ``<file>.json`` (or as ``# key: value`` lines, *plain* False).
    what : str
        What the file is, for messages and damperlab's mark.
    plain : bool
        A bare table with a JSON sidecar (True) or metadata lines above the header (False).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    fmt = {name: "%.10g" for name in columns if name.startswith("t")}
    if not plain:
        buf = io.StringIO()
        buf.write(f"# {mark_line()}\n")
        for key, val in (metadata or {}).items():
            buf.write(f"# {key}: {str(val).replace(chr(10), ' ')}\n")
        buf.write(",".join(columns) + "\n")
        np.savetxt(buf, np.column_stack(list(columns.values())), fmt=[fmt.get(n, "%.9g") for n in columns],
                   delimiter=",")
        return write_text(path, buf.getvalue(), what)
    check_format(path, what, TABLE_SUFFIXES)
    check_sidecar(path, what)
    doc = {str(key): _json_value(val) for key, val in (metadata or {}).items()}
    # the table first, then its sidecar: a run killed between the two leaves a table damperlab still knows by
    # the folder's registry, and at worst an earlier sidecar that the next write replaces
    write_columns(path, columns, what, formats=fmt, register=True)
    write_sidecar(path, doc, what)
    return path


def convention_keys(convention: str) -> dict[str, str]:
    """The sidecar keys that say in which sign a table's forces are: ``force_positive`` (what the readers
    apply, e.g. :func:`damperlab.design.search.load_target`) and ``convention`` in words.

    Parameters
    ----------
    convention : {"thesis", "dyno"}
        "thesis": negative in compression (4.5); "dyno": positive in compression.
    """
    return {"force_positive": "rebound" if force_sign(convention) > 0 else "compression",
            "convention": describe(convention)}


def _json_value(v: Any) -> Any:
    """A metadata value as JSON holds it: numbers and booleans as they are (finite), anything else as text."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)) and math.isfinite(float(v)):
        return float(v)
    return str(v).replace(chr(10), " ")
