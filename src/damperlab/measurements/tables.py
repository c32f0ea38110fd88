"""Unit-declaring tables: read and write the CSV (or .xlsx, .mat, .parquet) tables damperlab reads and writes.

A table has one header row; each column header names its quantity and declares its unit, either as a
suffix (``t_s``, ``x_mm``, ``F_kN``) or in brackets (``position [mm]``, ``force (kN)``):
:func:`parse_header_cell`, the one header parser of damperlab (the channel mapping of
:mod:`damperlab.measurements.channels` uses it too). Units go through :mod:`damperlab.units`, values are
held in SI. Metadata come from ``# key: value`` lines above the header and/or from a JSON sidecar
``<file>.json`` (``run.csv.json``; ``run.json`` only when it says that damperlab wrote it,
:func:`sidecar_of`); a key given in both with different values is an error (:func:`merge_metadata`).

:func:`read_table` reads the quantities a :class:`Column` spec names (measurement files, PVP tables,
look-up tables, trajectories); :func:`write_table` writes named SI columns with their metadata. Every
malformed row is an error naming the file, the line and the rule.
"""
from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import Convention
from ..errors import DamperlabError
from ..outputs import (
    SIDECAR_KEY,
    TABLE_SUFFIXES,
    check_format,
    check_sidecar,
    is_damperlab_sidecar,
    mark_line,
    note_input,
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
from .raw import metadata_header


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

_DECIMAL_COMMA = re.compile(r"^[-+]?\d*,\d+([eE][-+]?\d+)?$")


_BRACKET = re.compile(r"^\s*(?P<name>[^\[\(]*?)\s*[\[(]\s*(?P<unit>[^\])]*?)\s*[\])]\s*$")
_SUFFIX = re.compile(r"^\s*(?P<name>[A-Za-z][A-Za-z]*)_(?P<unit>[^\s_]+)\s*$")
# unit spellings that cannot be written in a column suffix (``v_mps``)
_SUFFIX_UNITS = {"mps": "m/s", "mmps": "mm/s", "mps2": "m/s2", "ips": "in/s", "inps": "in/s"}


def parse_header_cell(cell: str) -> tuple[str, str | None]:
    """The quantity's name (lower case) and the unit a column header declares.

    ``'position [mm]'`` -> ``('position', 'mm')``; ``'F_kN'`` -> ``('f', 'kN')``; a bare name -> (name, None).

    Parameters
    ----------
    cell : str
        One header cell.
    """
    m = _BRACKET.match(cell) or _SUFFIX.match(cell)
    if m and m.group("name").strip():
        unit = m.group("unit").strip()
        return m.group("name").strip().lower(), _SUFFIX_UNITS.get(unit, unit)
    return cell.strip().lower(), None



def _match_columns(header: list[str], spec: Mapping[str, Column], label: str) -> tuple[dict[str, tuple[int, float]], list[str]]:
    """Map each quantity of *spec* to (column index, factor to SI); return also the unused columns."""
    found: dict[str, tuple[int, float]] = {}
    unused: list[str] = []
    for i, cell in enumerate(header):
        name, unit = parse_header_cell(cell)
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
    meta, i = metadata_header(lines)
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


def convention_keys(convention: Convention) -> dict[str, str]:
    """The sidecar keys that say in which sign a table's forces are: ``force_positive`` (what the readers
    apply, e.g. :func:`damperlab.design.search.load_target`) and ``convention`` in words.

    Parameters
    ----------
    convention : Convention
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
