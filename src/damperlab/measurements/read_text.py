"""The reader of CSV and text exports (also ``.gz``) (Section 2.2.2, 3.1).

The separator (``,``, ``;`` or tab), the decimal mark (a decimal comma with ``;`` or tab), a byte-order mark
and CRLF line ends are detected; the header may stand on any line: ``# key: value`` lines and any preamble
above it become metadata. Large files are read in chunks of :data:`~damperlab.measurements.raw.CHUNK_ROWS`
rows into arrays allocated once from a line count, so a 10-million-row record needs about the size of its
arrays (issue 17, section 6); files of more than the reader's limit of rows are refused with that limit named.
Errors name the file, the line and the rule.
"""
from __future__ import annotations

import csv
import gzip
import io
import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from ..errors import DamperlabError
from .raw import (
    CHUNK_ROWS,
    DATETIME,
    NUMBER,
    SNIFF_LINES,
    TEXT,
    RawTable,
    coerce_value,
    metadata_header,
    metadata_line,
    too_many,
)

# ---- CSV and text -------------------------------------------------------------------------------

_DATETIME = re.compile(r"^\d{4}-\d{2}-\d{2}[ T]\d{1,2}:\d{2}(:\d{2}(\.\d+)?)?([+-]\d{2}:?\d{2}|Z)?$")
_CLOCK = re.compile(r"^\d{1,2}:\d{2}:\d{2}(\.\d+)?$")
_NUM_POINT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
_NUM_COMMA = re.compile(r"^[-+]?(\d+,?\d*|,\d+)([eE][-+]?\d+)?$")

def _open_text(path: Path) -> io.TextIOBase:
    with open(path, "rb") as fh:
        magic = fh.read(2)
    raw = gzip.open(path, "rb") if magic == b"\x1f\x8b" else open(path, "rb")
    return io.TextIOWrapper(raw, encoding="utf-8-sig", errors="strict", newline=None)


def _is_gzip(path: Path) -> bool:
    with open(path, "rb") as fh:
        return fh.read(2) == b"\x1f\x8b"


def _head_lines(path: Path, n: int) -> list[str]:
    out: list[str] = []
    try:
        with _open_text(path) as fh:
            for line in fh:
                out.append(line.rstrip("\r\n"))
                if len(out) >= n:
                    break
    except UnicodeDecodeError as exc:
        raise DamperlabError(f"{path}: cannot be read as a text file ({exc})") from None
    except (OSError, EOFError, gzip.BadGzipFile) as exc:
        raise DamperlabError(f"{path}: cannot be read ({exc})") from None
    return out


def _count_lines(path: Path) -> int:
    opener = gzip.open if _is_gzip(path) else open
    n, last = 0, b"\n"
    with opener(path, "rb") as fh:
        while True:
            buf = fh.read(1 << 24)
            if not buf:
                break
            n += buf.count(b"\n")
            last = buf[-1:]
    return n + (0 if last == b"\n" else 1)


def _cell_kind(cell: str, decimal: str) -> str | None:
    c = cell.strip().strip('"')
    if not c:
        return None
    if (_NUM_POINT if decimal == "." else _NUM_COMMA).match(c) or c.lower() in ("nan", "inf", "-inf"):
        return NUMBER
    if _DATETIME.match(c) or _CLOCK.match(c):
        return DATETIME
    return TEXT


def _split(line: str, sep: str) -> list[str]:
    return next(csv.reader([line], delimiter=sep, skipinitialspace=True))


def _find_layout(lines: list[str], start: int, label: str, sep: str | None, decimal: str | None
                 ) -> tuple[str, str, int]:
    """(separator, decimal mark, index of the header line) from the lines after the metadata."""
    seps = [sep] if sep else ["\t", ";", ","]
    for s in seps:
        for i in range(start, len(lines)):
            if not lines[i].strip() or lines[i].lstrip().startswith("#"):
                continue
            head = _split(lines[i], s)
            if len(head) < 2:
                continue
            body = [ln for ln in lines[i + 1:i + 8] if ln.strip()]
            if not body:
                continue
            rows = [_split(ln, s) for ln in body]
            if any(len(r) != len(head) for r in rows):
                continue
            dec = decimal or ("," if s != "," and any(re.match(r"^[-+]?\d*,\d+", c.strip()) for r in rows for c in r)
                              else ".")
            kinds = [_cell_kind(c, dec) for r in rows for c in r]
            numeric = sum(k in (NUMBER, DATETIME) for k in kinds)
            head_kinds = [_cell_kind(c, dec) for c in head]
            if numeric >= 0.5 * len(kinds) and any(k in (TEXT, None) for k in head_kinds) and \
                    not all(k == NUMBER for k in head_kinds):
                return s, dec, i
    raise DamperlabError(f"{label}: no header row (expected e.g. 't_s,x_m,F_N' above rows of numbers, "
                         "separated by ',', ';' or tabs)")


def read_csv(path: Path, sep: str | None, decimal: str | None, max_rows: int) -> RawTable:
    import pandas as pd

    label = str(path)
    lines = _head_lines(path, SNIFF_LINES)
    meta, i = metadata_header(lines)
    if i >= len(lines):
        raise DamperlabError(f"{label}: no header row (expected e.g. 't_s,x_m,F_N')")
    # a file of a header with no data under it: say so rather than 'no header'
    rest = [ln for ln in lines[i:] if ln.strip()]
    if len(rest) == 1:
        raise DamperlabError(f"{label}: the header (line {i + 1}) is followed by no data rows")
    s, dec, h = _find_layout(lines, i, label, sep, decimal)
    preamble = []
    for ln in lines[i:h]:
        kv = metadata_line(ln)
        if kv is not None:
            meta[kv[0]] = kv[1]
            continue
        if not ln.strip():
            continue
        parts = [p.strip() for p in re.split(r"[:=]", ln, maxsplit=1)] if re.search(r"[:=]", ln) else \
            [p.strip() for p in _split(ln, s) if p.strip()]
        if len(parts) == 2 and parts[0]:
            meta.setdefault(parts[0], coerce_value(parts[1]))
        else:
            preamble.append(ln.strip())
    if preamble:
        meta["preamble"] = " | ".join(preamble)
    header = [c.strip() for c in _split(lines[h], s)]
    names = [c if c else f"(unnamed column {k + 1})" for k, c in enumerate(header)]
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise DamperlabError(f"{label}, line {h + 1}: the header names column {dup!r} twice; names must be unique")
    header_line = h + 1
    total = _count_lines(path)
    n_max = max(total - header_line, 0)
    if n_max > max_rows:
        raise too_many(path, n_max, max_rows)
    table = RawTable(path, "csv", names, {}, {}, meta, 0, header_line + 1,
                     explain_cell=_explain_csv_cell)
    arrays: dict[str, np.ndarray] = {}
    t0_ns: dict[str, int] = {}
    n = 0
    try:
        reader = pd.read_csv(path, sep=s, decimal=dec, header=None, names=names, skiprows=header_line,
                             chunksize=CHUNK_ROWS, skip_blank_lines=False, skipinitialspace=True,
                             compression="gzip" if _is_gzip(path) else None, encoding="utf-8-sig",
                             engine="c", keep_default_na=True,
                             index_col=False)
        for chunk in reader:
            rows = len(chunk)
            if n + rows > n_max:            # cannot happen (lines counted), but never write past the arrays
                raise too_many(path, n + rows, n_max, "rows")
            for name in names:
                col = chunk[name]
                kind = table.kinds.get(name)
                if kind is None:
                    kind = _column_kind(col, dec)
                    table.kinds[name] = kind
                    if kind != TEXT:
                        arrays[name] = np.empty(n_max)
                if kind == TEXT:
                    if name not in table.text_examples:
                        first = col.first_valid_index()
                        if first is not None:
                            table.text_examples[name] = (n + int(first) - int(col.index[0]), str(col.loc[first]))
                    continue
                if kind == DATETIME:
                    secs = _datetime_seconds(col, name, t0_ns, table, n)
                    arrays[name][n:n + rows] = secs
                    continue
                if col.dtype.kind in "fiu":
                    arrays[name][n:n + rows] = col.to_numpy(dtype=float)
                else:
                    vals = pd.to_numeric(col.str.replace(",", ".", regex=False) if dec == "," else col,
                                         errors="coerce").to_numpy(dtype=float)
                    bad = np.flatnonzero(np.isnan(vals) & col.notna().to_numpy())
                    if bad.size and name not in table.text_examples:
                        table.text_examples[name] = (n + int(bad[0]), str(col.iloc[int(bad[0])]))
                    arrays[name][n:n + rows] = vals
            n += rows
    except pd.errors.ParserError:
        raise _field_count_error(path, s, header_line, len(names)) from None
    except UnicodeDecodeError as exc:
        raise DamperlabError(f"{label}: cannot be read as a text file ({exc})") from None
    except pd.errors.EmptyDataError:
        n = 0
    # trailing blank lines are not data
    while n > 0 and all(np.isnan(arrays[c][n - 1]) for c in arrays) and _raw_line_blank(table, n - 1, names):
        n -= 1
    if n == 0:
        raise DamperlabError(f"{label}: the header (line {header_line}) is followed by no data rows")
    table.data = {c: a[:n] for c, a in arrays.items()}
    table.n_rows = n
    table.start_stamp = {c: str(pd.Timestamp(v)) for c, v in t0_ns.items()}
    return table


def _column_kind(col, dec: str) -> str:
    if col.dtype.kind in "fiu":
        return NUMBER
    sample = [str(v) for v in col.dropna().iloc[:50]]
    if not sample:
        return NUMBER
    kinds = [_cell_kind(v, dec) for v in sample]
    if kinds.count(DATETIME) > len(kinds) // 2:
        return DATETIME
    if kinds.count(NUMBER) > len(kinds) // 2:
        return NUMBER
    return TEXT


def _datetime_seconds(col, name: str, t0_ns: dict[str, int], table: RawTable, offset: int) -> np.ndarray:
    import pandas as pd

    text = col.astype(str).str.strip()
    if _CLOCK.match(text.iloc[0]):
        stamps = pd.to_timedelta(text, errors="coerce")
        ns = stamps.to_numpy(dtype="timedelta64[ns]").astype(np.int64)
        bad_mask = stamps.isna().to_numpy()
    else:
        stamps = pd.to_datetime(text, format="ISO8601", errors="coerce")
        bad_mask = stamps.isna().to_numpy()
        ns = stamps.to_numpy(dtype="datetime64[ns]").astype(np.int64)
    if bad_mask.any():
        k = int(np.flatnonzero(bad_mask)[0])
        raise DamperlabError(f"{table.where(offset + k)}: column {name!r} value {text.iloc[k]!r} is not a date-time "
                             "like the rows above it (e.g. 2025-11-14 20:09:00.563811)")
    if name not in t0_ns:
        t0_ns[name] = int(ns[0])
    return (ns - t0_ns[name]).astype(float) * 1e-9


def _iter_raw_lines(path: Path) -> Iterator[str]:
    with _open_text(path) as fh:
        for line in fh:
            yield line.rstrip("\r\n")


def _raw_line(table: RawTable, k: int) -> str | None:
    target = (table.first_line or 1) + k
    for lineno, line in enumerate(_iter_raw_lines(table.source), start=1):
        if lineno == target:
            return line
    return None


def _raw_line_blank(table: RawTable, k: int, names: list[str]) -> bool:
    line = _raw_line(table, k)
    return line is None or not line.strip()


def _explain_csv_cell(table: RawTable, column: str, k: int) -> str:
    line = _raw_line(table, k)
    where = table.where(k)
    if line is None or not line.strip():
        return f"{where}: an empty row, but the header has {len(table.columns)} columns"
    seps = [s for s in ("\t", ";", ",") if s in line] or [","]
    row = _split(line, seps[0])
    if len(row) != len(table.columns):
        return f"{where}: {len(row)} fields, but the header has {len(table.columns)} columns"
    cell = row[table.columns.index(column)].strip()
    try:
        float(cell.replace(",", ".") if seps[0] != "," else cell)
    except ValueError:
        return f"{where}: column {column!r} value {cell!r} is not a number"
    return f"{where}: column {column!r} value {cell!r} is not a finite number (NaN/inf are not accepted)"


def _field_count_error(path: Path, sep: str, header_line: int, n_cols: int) -> DamperlabError:
    for lineno, line in enumerate(_iter_raw_lines(path), start=1):
        if lineno <= header_line:
            continue
        row = _split(line, sep) if line.strip() else []
        if len(row) != n_cols:
            what = "an empty row" if not row else f"{len(row)} fields"
            return DamperlabError(f"{path}, line {lineno} (data row {lineno - header_line}): {what}, but the header "
                                  f"has {n_cols} columns")
    return DamperlabError(f"{path}: rows with another number of fields than the header's {n_cols}")
