"""The one table writer (:func:`write_columns`: CSV, Excel, MATLAB, Parquet by extension) and its reader."""
from __future__ import annotations

import hashlib
import io
import math
import os
import re
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..extras import require
from .atomic import atomic_open, register_digest, write_bytes
from .formats import TABLE_SUFFIXES, check_format, require_format
from .ownership import sha256_of
from .session import mark_line, note_input

#: the most data rows of an Excel sheet (one more row holds the header)
XLSX_MAX_ROWS = 1_048_575
#: a MATLAB variable name: a letter, then letters, digits and underscores, at most 63 characters (namelengthmax)
_MATLAB_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,62}")


def _cell_text(value: Any, fmt: str) -> str:
    import numpy as np
    if value is None or (isinstance(value, (float, np.floating)) and math.isnan(value)):
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return fmt % float(value)
    return str(value)


def _is_text(a: Any) -> bool:
    return a.dtype.kind in "OUS"


def _column(values: Any) -> Any:
    """*values* as a 1-D array: numbers as float64 (a missing value NaN) or int64, anything else as text (a
    missing value None; True/False as ``true``/``false``), so that every format stores one type per column."""
    import numpy as np
    a = np.asarray(values)
    if a.dtype.kind not in "OUSb":
        return a
    items = a.tolist() if a.ndim == 1 else [a.item()] if a.ndim == 0 else list(a)

    def number(v: Any) -> bool:
        return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
    if a.dtype.kind == "O" and all(v is None or number(v) for v in items) and any(v is not None for v in items):
        if all(isinstance(v, (int, np.integer)) for v in items):
            return np.array(items, dtype=np.int64)
        return np.array([np.nan if v is None else float(v) for v in items], dtype=float)
    return np.array([None if v is None else _cell_text(v, "%.9g") for v in items], dtype=object)


#: a cell "nan" that numpy.savetxt writes for a missing value
_NAN_CELL = re.compile(r"(?<![^,\n])nan(?![^,\n])")


def _csv_chunks(cols: dict[str, Any], fmts: Mapping[str, str]) -> Iterator[str]:
    """The CSV text of *cols* in pieces of at most 65,536 rows (bounded memory for long runs): a header row, then
    one row per sample (numbers as *fmts* or ``%.9g``, an empty cell for a missing value)."""
    import csv

    import numpy as np
    names = list(cols)
    yield ",".join(names) + "\n"
    n = len(next(iter(cols.values()))) if cols else 0
    numeric = bool(n) and all(not _is_text(a) and a.dtype.kind != "b" for a in cols.values())
    fmt = [fmts.get(c, "%.9g") if cols[c].dtype.kind == "f" else "%d" for c in names]
    for start in range(0, n, 65536):
        buf = io.StringIO()
        if numeric:                                      # the fast path (a simulation's history)
            rows = np.column_stack([cols[c][start:start + 65536] for c in names])
            np.savetxt(buf, rows, fmt=fmt, delimiter=",")
            if np.isnan(rows).any():                     # a missing value is an empty cell, as in every table
                buf = io.StringIO(_NAN_CELL.sub("", buf.getvalue()))
                buf.seek(0, io.SEEK_END)
        else:
            w = csv.writer(buf, lineterminator="\n")
            for k in range(start, min(n, start + 65536)):
                w.writerow([_cell_text(cols[c][k], fmts.get(c, "%.9g")) for c in names])
        yield buf.getvalue()


def _xlsx_bytes(cols: dict[str, Any], what: str, path: Path) -> bytes:
    """One sheet ``data``: the header row, then the samples (a missing value an empty cell)."""
    openpyxl = require("openpyxl", "io", f"{what} {path}")
    n = len(next(iter(cols.values()))) if cols else 0
    if n > XLSX_MAX_ROWS:
        raise DamperlabError(f"{what} {path}: {n:,} rows do not fit an Excel sheet ({XLSX_MAX_ROWS:,} data rows "
                             "at most); write .csv, .mat or .parquet, or thin the rows")
    wb = openpyxl.Workbook(write_only=True)
    wb.properties.creator = mark_line(what)
    ws = wb.create_sheet("data")
    names = list(cols)
    ws.append(names)
    lists = [cols[c].tolist() for c in names]
    for row in zip(*lists, strict=True):
        ws.append([None if isinstance(v, float) and not math.isfinite(v) else v for v in row])
    buf = io.BytesIO()
    wb.save(buf)
    return buf.getvalue()


def _mat_bytes(cols: dict[str, Any], what: str, path: Path) -> bytes:
    """One MATLAB variable per column, named as the column (a column vector; text as a cell array). A dotted
    name (``stack.rebound.t``) is a field of a struct, as MATLAB reads that name; any other name that is not a
    MATLAB identifier is refused."""
    import numpy as np
    import scipy.io
    doc: dict[str, Any] = {}
    for name, a in cols.items():
        parts = name.split(".")
        bad = next((p for p in parts if not _MATLAB_NAME.fullmatch(p)), None)
        if bad is not None:
            raise DamperlabError(f"{what} {path}: column {name!r} is not a MATLAB variable name (a letter, then "
                                 "letters, digits or _; at most 63 characters); write .csv, .xlsx or .parquet")
        # a cell array of text, an empty cell text "" (MATLAB has no missing text); numbers a column vector
        value: Any = (np.array(["" if v is None else v for v in a.tolist()], dtype=object) if _is_text(a)
                      else a.reshape(-1, 1))
        node = doc
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value
    buf = io.BytesIO()
    scipy.io.savemat(buf, doc, do_compression=True, oned_as="column")
    return buf.getvalue()


def _parquet_bytes(cols: dict[str, Any], what: str) -> bytes:
    """One Parquet column per column (text as strings), damperlab's mark in the schema metadata."""
    pa = require("pyarrow", "io", what)
    pq = require("pyarrow.parquet", "io", what)
    arrays = {name: pa.array(a.tolist() if _is_text(a) else a, from_pandas=True) for name, a in cols.items()}
    table = pa.table(arrays).replace_schema_metadata({"written_by": mark_line(what)})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return bytes(sink.getvalue().to_pybytes())


def write_columns(path: str | Path, columns: Mapping[str, Any], what: str = "table", *,
                  formats: Mapping[str, str] | None = None, register: bool = True) -> Path:
    """Write named columns in the format *path*'s extension names (:data:`TABLE_SUFFIXES`), atomically: the one
    table writer of damperlab (every ``--out`` table, every result's ``to_csv``).

    CSV: a header row, numbers as *formats* give them (default ``%.9g``), a missing value as an empty cell;
    ``pandas.read_csv(path)`` reads it as is. Excel: one sheet ``data`` with the header row. MATLAB: one
    variable per column, named as the column (:func:`scipy.io.loadmat` gives them back). Parquet: one column
    each. Another extension is refused (:func:`check_format`).

    Parameters
    ----------
    path : str or pathlib.Path
        The table file; its extension names the format.
    columns : mapping of str to array_like
        The columns by name, all of one length (numbers, or text such as a direction).
    what : str
        What it is, for messages.
    formats : mapping of str to str, optional
        printf formats of numeric columns in a CSV, by name (default ``%.9g``); the binary formats keep every bit.
    register : bool
        Note the file in its folder's :data:`REGISTRY` as damperlab's own (a binary table always is: it has no
        readable mark).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    p = Path(os.fspath(path))
    fmt = check_format(p, what, TABLE_SUFFIXES)
    cols = {str(k): _column(v) for k, v in columns.items()}
    sizes = {a.shape[0] if a.ndim else 1 for a in cols.values()}
    if len(sizes) > 1 or any(a.ndim != 1 for a in cols.values()):
        raise DamperlabError(f"{what} {p}: its columns must be 1-D and of one length (got lengths "
                             f"{sorted(sizes)})")
    if fmt == "csv":
        digest = hashlib.sha256()
        with atomic_open(p, what, newline="") as fh:
            for piece in _csv_chunks(cols, formats or {}):
                fh.write(piece)
                digest.update(piece.encode("utf-8"))
        if register:
            register_digest(p, digest.hexdigest())
        return p
    if fmt == "xlsx":
        data = _xlsx_bytes(cols, what, p)
    elif fmt == "mat":
        data = _mat_bytes(cols, what, p)
    else:
        data = _parquet_bytes(cols, what)
    write_bytes(p, data, what)
    register_digest(p, sha256_of(data))              # no readable mark in a binary table: the registry knows it
    return p


def read_columns(path: str | Path, what: str = "table") -> dict[str, Any]:
    """The columns of a table in any format :func:`write_columns` writes, by name in file order: numbers as
    float64 (an empty cell NaN), text as an object array. A CSV's ``# key: value`` lines above the header are
    skipped; other extensions (.tsv, .dat) are read as text with the separator detected.

    Parameters
    ----------
    path : str or pathlib.Path
        The table file; its extension names the format.
    what : str
        The option or what the table is, for messages (``--target``).

    Returns
    -------
    dict of str to numpy.ndarray
        The columns.
    """
    import numpy as np
    import pandas as pd
    p = Path(os.fspath(path))
    if not p.is_file():
        raise DamperlabError(f"{what} {p}: no such file" + (" (a folder)" if p.is_dir() else ""))
    note_input(p)
    fmt = TABLE_SUFFIXES.get(p.suffix.lower(), "csv")
    require_format(fmt, f"{what} {p}")          # xlsx, parquet: the io extra, refused in one line
    try:
        if fmt == "xlsx":
            frame = pd.read_excel(p, sheet_name=0, engine="openpyxl")
        elif fmt == "parquet":
            frame = pd.read_parquet(p)
        elif fmt == "mat":
            return _mat_columns(p)
        else:
            comma = p.suffix.lower() in (".csv", ".txt")
            frame = pd.read_csv(p, comment="#", sep="," if comma else None, engine="c" if comma else "python")
    except (OSError, ValueError, KeyError, UnicodeDecodeError, ImportError) as exc:
        article = "an" if fmt[0] in "aeiouxm" else "a"
        raise DamperlabError(f"{what} {p}: cannot be read as {article} {fmt} table ({type(exc).__name__}: "
                             f"{exc})") from None
    out: dict[str, Any] = {}
    for name in frame.columns:
        col = frame[name]
        out[str(name).strip()] = (col.to_numpy(dtype=float) if col.dtype.kind in "fiub"
                                  else np.array([None if v is None or v != v else v for v in col.tolist()],
                                                dtype=object))
    return out


def _mat_columns(p: Path) -> dict[str, Any]:
    """The variables of a .mat file as columns; a struct's fields as ``name.field`` (as :func:`_mat_bytes`
    writes a dotted name)."""
    import numpy as np
    import scipy.io
    doc = scipy.io.loadmat(str(p), squeeze_me=True, struct_as_record=False)
    out: dict[str, Any] = {}

    def add(name: str, value: Any) -> None:
        if hasattr(value, "_fieldnames"):
            for f in value._fieldnames:
                add(f"{name}.{f}", getattr(value, f))
            return
        a = np.atleast_1d(np.asarray(value))
        out[name] = (np.array([None if np.size(v) == 0 else str(v) for v in a], dtype=object)   # "" comes back empty
                     if a.dtype.kind in "OUS" else a.astype(float))
    for name, value in doc.items():
        if not name.startswith("__"):
            add(name, value)
    return out

