"""Readers for rig exports: CSV and text (pandas), Excel, MATLAB .mat, HDF5 and Parquet (Section 2.2.2, 3.1).

Every reader returns a :class:`RawTable`: the file's columns by name, numeric
columns as float64 arrays, date-time columns as seconds since the first stamp,
text columns by name only (with the first cell that is not a number, for the
message), and the metadata the file carries. Which column is the time, the
position, the force or the temperature is decided afterwards
(:mod:`damperlab.measurements.channels`), so every format gets the same mapping,
unit handling and checks.

CSV and text files (also ``.gz``): the separator (``,``, ``;`` or tab), the
decimal mark (a decimal comma with ``;`` or tab), a byte-order mark and CRLF
line ends are detected; the header may stand on any line: ``# key: value``
lines and any preamble above it become metadata. Large files are read in
chunks of :data:`CHUNK_ROWS` rows into arrays allocated once from a line
count, so a 10-million-row record needs about the size of its arrays
(issue 17, section 6); files of more than :data:`MAX_ROWS` rows are refused
with that limit named. Parquet is read by row groups and HDF5 by slices the
same way; Excel and .mat files are read whole (their formats hold far fewer
rows than the limit: an Excel sheet at most 1,048,576).

Errors name the file, the line (or row, sheet, variable) and the rule.
"""
from __future__ import annotations

import csv
import dataclasses
import gzip
import io
import math
import re
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError

#: the largest record read, in rows: 50 million rows of 4 channels are 1.6 GB of float64 arrays
MAX_ROWS = 50_000_000
#: rows per chunk when reading CSV/text and Parquet files
CHUNK_ROWS = 1_000_000
#: lines looked at to find the separator and the header
SNIFF_LINES = 400

CSV_SUFFIXES = (".csv", ".txt", ".tsv", ".dat", ".asc")
EXCEL_SUFFIXES = (".xlsx", ".xlsm", ".xls")
MAT_SUFFIXES = (".mat",)
HDF5_SUFFIXES = (".h5", ".hdf5", ".hdf")
PARQUET_SUFFIXES = (".parquet", ".pq")
ALL_SUFFIXES = CSV_SUFFIXES + EXCEL_SUFFIXES + MAT_SUFFIXES + HDF5_SUFFIXES + PARQUET_SUFFIXES

NUMBER, DATETIME, TEXT = "number", "datetime", "text"


@dataclasses.dataclass(eq=False)
class RawTable:
    """Named columns of one export: numeric data as float64, date-times as seconds from the first stamp."""
    source: Path
    format: str                                # csv, excel, mat, hdf5, parquet
    columns: list[str]                         # names as in the file, in order
    data: dict[str, np.ndarray]                # number and datetime columns
    kinds: dict[str, str]                      # number | datetime | text
    metadata: dict[str, Any]
    n_rows: int
    first_line: int | None = None              # CSV: file line (1-based) of the first data row
    row_label: str = "row"                     # how a data row is named in messages when first_line is None
    row_offset: int = 1                        # ... and the number of the first data row there
    text_examples: dict[str, tuple[int, str]] = dataclasses.field(default_factory=dict)   # col -> (row, cell)
    start_stamp: dict[str, str] = dataclasses.field(default_factory=dict)                 # datetime col -> first

    @property
    def label(self) -> str:
        return str(self.source)

    def where(self, k: int) -> str:
        """'run.csv, line 12 (data row 10)' (k: 0-based data row)."""
        if self.first_line is not None:
            return f"{self.label}, line {self.first_line + k} (data row {k + 1})"
        return f"{self.label}, {self.row_label} {self.row_offset + k}"

    def explain_bad_cell(self, column: str, k: int) -> str:
        """The message for data row *k* of *column* holding no finite number (reads the raw line for CSV)."""
        if self.format == "csv":
            return _explain_csv_cell(self, column, k)
        v = self.data.get(column)
        val = "NaN" if v is None or not np.isinf(v[k]) else repr(float(v[k]))
        return f"{self.where(k)}: column {column!r} value {val} is not a finite number (NaN/inf are not accepted)"


def is_export(path: Path) -> bool:
    """True when *path*'s name ends in a suffix of a format read here (also ``.gz``).

    Parameters
    ----------
    path : pathlib.Path
        A file.
    """
    name = path.name.lower()
    if name.endswith(".gz"):
        name = name[:-3]
    return Path(name).suffix in ALL_SUFFIXES


def detect_format(path: Path) -> str:
    name = path.name.lower()
    if name.endswith(".gz"):
        name = name[:-3]
    suffix = Path(name).suffix
    if suffix in EXCEL_SUFFIXES:
        return "excel"
    if suffix in MAT_SUFFIXES:
        return "mat"
    if suffix in HDF5_SUFFIXES:
        return "hdf5"
    if suffix in PARQUET_SUFFIXES:
        return "parquet"
    return "csv"


def read_raw(path: str | Path, *, sheet: str | int | None = None, group: str | None = None,
             sep: str | None = None, decimal: str | None = None, max_rows: int = MAX_ROWS) -> RawTable:
    """Read any supported export into a :class:`RawTable` (format from the file name; CSV/text otherwise)."""
    path = Path(path)
    if not path.exists():
        raise DamperlabError(f"{path}: no such file")
    if path.is_dir():
        raise DamperlabError(f"{path}: is a folder, not a measurement file")
    fmt = detect_format(path)
    try:
        if fmt == "excel":
            table = _read_excel(path, sheet, max_rows)
        elif fmt == "mat":
            table = _read_mat(path, max_rows)
        elif fmt == "hdf5":
            table = _read_hdf5(path, group, max_rows)
        elif fmt == "parquet":
            table = _read_parquet(path, max_rows)
        else:
            table = _read_csv(path, sep, decimal, max_rows)
        # the arrays are the reader's own (converted in place later): a view into a library's buffer is copied
        for k, a in table.data.items():
            if not a.flags.writeable or a.dtype != np.float64:
                table.data[k] = np.array(a, dtype=float)
        return table
    except DamperlabError:
        raise
    except MemoryError:
        raise DamperlabError(f"{path}: out of memory while reading; the reader's limit is {max_rows:,} rows") from None
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile) as exc:
        # an .xlsx is a zip archive: a truncated or renamed one raises BadZipFile (not an OSError)
        article = "an" if fmt[:1] in "aeiouh" else "a"
        raise DamperlabError(f"{path}: cannot be read as {article} {fmt} file ({type(exc).__name__}: {exc})") from None


def _too_many(path: Path, n: int, max_rows: int, what: str = "data rows") -> DamperlabError:
    return DamperlabError(f"{path}: {n:,} {what}, more than the reader's limit of {max_rows:,} rows "
                          f"(damperlab.measurements.readers.MAX_ROWS); split the record or pass a smaller part")


# ---- CSV and text -------------------------------------------------------------------------------

_DATETIME = re.compile(r"^\d{4}-\d{2}-\d{2}[ T]\d{1,2}:\d{2}(:\d{2}(\.\d+)?)?([+-]\d{2}:?\d{2}|Z)?$")
_CLOCK = re.compile(r"^\d{1,2}:\d{2}:\d{2}(\.\d+)?$")
_NUM_POINT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
_NUM_COMMA = re.compile(r"^[-+]?(\d+,?\d*|,\d+)([eE][-+]?\d+)?$")
_META = re.compile(r"^\s*#\s*(?P<key>[^:]+?)\s*:\s*(?P<val>.*?)\s*$")


def coerce_number(text: str) -> Any:
    """*text* as an int, else a float, else unchanged (file-name fields, metadata values)."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def coerce_value(value: str) -> Any:
    """A metadata value: ``true``/``false`` as a bool, else :func:`coerce_number` of the stripped text."""
    text = value.strip()
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    return coerce_number(text)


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


def _read_csv(path: Path, sep: str | None, decimal: str | None, max_rows: int) -> RawTable:
    import pandas as pd

    label = str(path)
    lines = _head_lines(path, SNIFF_LINES)
    meta: dict[str, Any] = {}
    i = 0
    while i < len(lines) and (lines[i].lstrip().startswith("#") or not lines[i].strip()):
        m = _META.match(lines[i])
        if m:
            meta[m.group("key").strip()] = coerce_value(m.group("val"))
        i += 1
    if i >= len(lines):
        raise DamperlabError(f"{label}: no header row (expected e.g. 't_s,x_m,F_N')")
    # a file of a header with no data under it: say so rather than 'no header'
    rest = [ln for ln in lines[i:] if ln.strip()]
    if len(rest) == 1:
        raise DamperlabError(f"{label}: the header (line {i + 1}) is followed by no data rows")
    s, dec, h = _find_layout(lines, i, label, sep, decimal)
    preamble = []
    for ln in lines[i:h]:
        m = _META.match(ln)
        if m:
            meta[m.group("key").strip()] = coerce_value(m.group("val"))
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
        raise _too_many(path, n_max, max_rows)
    table = RawTable(path, "csv", names, {}, {}, meta, 0, header_line + 1)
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
                raise _too_many(path, n + rows, n_max, "rows")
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


# ---- Excel --------------------------------------------------------------------------------------

def _read_excel(path: Path, sheet: str | int | None, max_rows: int) -> RawTable:
    import openpyxl
    import pandas as pd

    wb = openpyxl.load_workbook(path, read_only=True, data_only=True)
    try:
        names = wb.sheetnames
        if sheet is None:
            ws_name = names[0]
        elif isinstance(sheet, int) or str(sheet).isdigit():
            idx = int(sheet)
            if not 0 <= idx < len(names):
                raise DamperlabError(f"{path}: sheet {idx} does not exist; the workbook has {len(names)} sheet(s): "
                                     f"{', '.join(names)}")
            ws_name = names[idx]
        else:
            if sheet not in names:
                raise DamperlabError(f"{path}: no sheet {sheet!r}; the workbook has: {', '.join(names)}")
            ws_name = str(sheet)
        rows_total = wb[ws_name].max_row or 0
    finally:
        wb.close()
    if rows_total > max_rows:
        raise _too_many(path, rows_total, max_rows, "rows")
    df = pd.read_excel(path, sheet_name=ws_name, header=None, engine="openpyxl")
    cells = df.to_numpy(dtype=object)
    def is_num(v: Any) -> bool:
        return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) or \
            isinstance(v, (pd.Timestamp, np.datetime64))
    meta: dict[str, Any] = {"sheet": ws_name}
    h = None
    for i in range(len(cells)):
        row = [v for v in cells[i] if not (isinstance(v, float) and math.isnan(v))]
        if len(row) >= 2 and any(isinstance(v, str) for v in row):
            nxt = cells[i + 1:i + 6]
            if len(nxt) and all(sum(is_num(v) for v in r) >= 0.5 * len(row) for r in nxt):
                h = i
                break
        if 1 <= len(row) <= 2 and isinstance(row[0], str):
            key, _, val = row[0].partition(":")
            if val.strip():
                meta[key.strip().lstrip("#").strip()] = coerce_value(val)
            elif len(row) == 2:
                meta[key.strip().lstrip("#").strip()] = row[1] if not isinstance(row[1], str) else coerce_value(row[1])
    if h is None:
        raise DamperlabError(f"{path}, sheet {ws_name!r}: no header row above rows of numbers")
    header = [str(v).strip() if not (isinstance(v, float) and math.isnan(v)) else "" for v in cells[h]]
    keep = [k for k, c in enumerate(header) if c]
    body = df.iloc[h + 1:, keep]
    # rows that are empty throughout at the end are not data
    while len(body) and body.iloc[-1].isna().all():
        body = body.iloc[:-1]
    names = [header[k] for k in keep]
    table = RawTable(path, "excel", names, {}, {}, meta, len(body), None, row_label=f"sheet {ws_name!r}, row")
    _fill_from_frame(table, body, names, row_offset=h + 2)
    return table


def _fill_from_frame(table: RawTable, frame, names: list[str], row_offset: int = 1) -> None:
    """Fill *table* from a DataFrame (Excel, .mat tables); row_offset: sheet row of the first data row."""
    import pandas as pd

    for j, name in enumerate(names):
        col = frame.iloc[:, j]
        if col.dtype.kind in "fiu":
            table.kinds[name] = NUMBER
            table.data[name] = np.array(col.to_numpy(dtype=float), dtype=float, copy=True)   # ours, writeable
            continue
        nonnull = col.dropna()
        if len(nonnull) and all(isinstance(v, (pd.Timestamp, np.datetime64)) or hasattr(v, "isoformat")
                                for v in nonnull.iloc[:20]):
            ns = pd.to_datetime(col, errors="coerce").to_numpy(dtype="datetime64[ns]").astype(np.int64)
            table.kinds[name] = DATETIME
            table.start_stamp[name] = str(pd.Timestamp(int(ns[0])))
            table.data[name] = (ns - ns[0]).astype(float) * 1e-9
            continue
        vals = pd.to_numeric(col, errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(np.isnan(vals) & col.notna().to_numpy())
        if len(nonnull) and bad.size > len(nonnull) // 2:
            table.kinds[name] = TEXT
            table.text_examples[name] = (int(bad[0]), str(col.iloc[int(bad[0])]))
            continue
        if bad.size:
            table.text_examples[name] = (int(bad[0]), str(col.iloc[int(bad[0])]))
        table.kinds[name] = NUMBER
        table.data[name] = vals
    table.row_offset = row_offset              # messages count sheet rows: data row k is row_offset + k


# ---- MATLAB .mat --------------------------------------------------------------------------------

def _read_mat(path: Path, max_rows: int) -> RawTable:
    import scipy.io

    try:
        info = scipy.io.whosmat(str(path))
    except NotImplementedError:          # v7.3 files are HDF5
        return _read_hdf5(path, None, max_rows, fmt="mat")
    except Exception as exc:  # noqa: BLE001 - scipy raises several types for a file that is not a .mat
        raise DamperlabError(f"{path}: cannot be read as a MATLAB .mat file ({exc})") from None
    for name, shape, _cls in info:
        if shape and max(shape) > max_rows:
            raise _too_many(path, max(shape), max_rows, f"samples in variable {name!r}")
    data = scipy.io.loadmat(str(path), squeeze_me=True, struct_as_record=False)
    cols: dict[str, np.ndarray] = {}
    meta: dict[str, Any] = {}
    labels: list[str] | None = None
    units: list[str] | None = None

    def add(name: str, value: Any) -> None:
        nonlocal labels, units
        if hasattr(value, "_fieldnames"):            # a struct
            for f in value._fieldnames:
                add(f"{name}.{f}" if name else f, getattr(value, f))
            return
        arr = np.asarray(value)
        if arr.dtype.kind in "US" or arr.dtype == object:
            items = [str(v).strip() for v in np.atleast_1d(arr).ravel()]
            if name.lower() in ("names", "channels", "labels", "header", "columns") and len(items) > 1:
                labels = items
            elif name.lower() in ("units", "unit") and len(items) > 1:
                units = items
            elif arr.size == 1:
                meta[name] = items[0]
            return
        if arr.dtype.kind not in "fiub":
            return
        if arr.ndim == 0:
            meta[name] = arr.item()
        elif arr.ndim == 1:
            cols[name] = arr.astype(float)
        elif arr.ndim == 2:
            if arr.shape[0] < arr.shape[1]:
                arr = arr.T
            for j in range(arr.shape[1]):
                cols[f"{name}[{j + 1}]"] = arr[:, j].astype(float)

    for name, value in data.items():
        if not name.startswith("__"):
            add(name, value)
    if labels:
        matrix = [c for c in cols if re.match(r".*\[\d+\]$", c)]
        if len(matrix) == len(labels):
            for c, lab, j in zip(matrix, labels, range(len(labels)), strict=True):
                unit = f" ({units[j]})" if units and j < len(units) and units[j] else ""
                cols[lab + unit] = cols.pop(c)
    return _table_from_arrays(path, "mat", cols, meta, "variable")


def _table_from_arrays(path: Path, fmt: str, cols: dict[str, np.ndarray], meta: dict[str, Any],
                       what: str) -> RawTable:
    if not cols:
        raise DamperlabError(f"{path}: holds no numeric 1-D {what} to read as channels")
    lengths = [a.size for a in cols.values()]
    n = max(set(lengths), key=lengths.count)
    used = {k: v for k, v in cols.items() if v.size == n}
    skipped = [k for k in cols if k not in used]
    if skipped:
        meta["skipped_" + what.replace(" ", "_") + "s"] = ", ".join(f"{k} ({cols[k].size} values)" for k in skipped)
    table = RawTable(path, fmt, list(used), {k: np.asarray(v, dtype=float) for k, v in used.items()},
                     {k: NUMBER for k in used}, meta, n, None, row_label="sample")
    return table


# ---- HDF5 ---------------------------------------------------------------------------------------

def _read_hdf5(path: Path, group: str | None, max_rows: int, fmt: str = "hdf5") -> RawTable:
    import h5py

    try:
        fh = h5py.File(path, "r")
    except OSError as exc:
        raise DamperlabError(f"{path}: cannot be read as an HDF5 file ({exc})") from None
    with fh:
        root = fh
        if group:
            if group not in fh:
                raise DamperlabError(f"{path}: no group {group!r}; top-level: {', '.join(fh.keys())}")
            root = fh[group]
        meta: dict[str, Any] = {k: _attr(v) for k, v in root.attrs.items()}
        found: list[tuple[str, Any]] = []
        root.visititems(lambda name, obj: found.append((name, obj)) if isinstance(obj, h5py.Dataset) else None)
        cols: dict[str, np.ndarray] = {}
        for name, ds in found:
            if ds.shape and max(ds.shape) > max_rows:
                raise _too_many(path, max(ds.shape), max_rows, f"samples in dataset {name!r}")
            if fmt == "mat" and name.startswith("#refs#"):
                continue
            unit = next((_attr(ds.attrs[k]) for k in ("unit", "units", "Unit", "Units") if k in ds.attrs), None)
            tag = f" ({unit})" if unit else ""
            if ds.dtype.names:                       # a compound table
                arr = ds[()]
                for f in ds.dtype.names:
                    if arr[f].dtype.kind in "fiu":
                        cols[f + tag] = _into_float(arr[f])
                continue
            if ds.dtype.kind not in "fiu":
                if ds.shape == () or ds.size == 1:
                    meta[name] = _attr(ds[()])
                continue
            if ds.ndim == 0 or ds.size == 1:
                meta[name] = ds[()].item() if hasattr(ds[()], "item") else ds[()]
            elif ds.ndim == 1:
                out = np.empty(ds.shape[0])
                step = CHUNK_ROWS
                for a in range(0, ds.shape[0], step):            # chunked: no second copy of the data set
                    ds.read_direct(out, np.s_[a:a + step], np.s_[a:a + step])
                cols[name + tag] = out
            elif ds.ndim == 2:
                arr = np.asarray(ds[()], dtype=float)
                if arr.shape[0] < arr.shape[1]:
                    arr = arr.T
                for j in range(arr.shape[1]):
                    cols[f"{name}[{j + 1}]"] = np.ascontiguousarray(arr[:, j])
    return _table_from_arrays(path, fmt, cols, meta, "data set")


def _into_float(a: np.ndarray) -> np.ndarray:
    return np.asarray(a, dtype=float)


def _attr(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray):
        return v.item() if v.size == 1 else ", ".join(map(str, v.ravel().tolist()))
    if isinstance(v, np.generic):
        return v.item()
    return v


# ---- Parquet ------------------------------------------------------------------------------------

def _read_parquet(path: Path, max_rows: int) -> RawTable:
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        pf = pq.ParquetFile(path)
    except (pa.ArrowInvalid, OSError) as exc:
        raise DamperlabError(f"{path}: cannot be read as a Parquet file ({exc})") from None
    n = pf.metadata.num_rows
    if n > max_rows:
        raise _too_many(path, n, max_rows, "rows")
    schema = pf.schema_arrow
    meta: dict[str, Any] = {}
    for k, v in (schema.metadata or {}).items():
        key = k.decode("utf-8", "replace")
        if key not in ("pandas", "ARROW:schema"):
            meta[key] = coerce_value(v.decode("utf-8", "replace"))
    names = list(schema.names)
    table = RawTable(path, "parquet", names, {}, {}, meta, n, None, row_label="row")
    for f in schema:
        if pa.types.is_timestamp(f.type) or pa.types.is_date(f.type):
            table.kinds[f.name] = DATETIME
        elif pa.types.is_integer(f.type) or pa.types.is_floating(f.type) or pa.types.is_boolean(f.type):
            table.kinds[f.name] = NUMBER
        elif pa.types.is_duration(f.type):
            table.kinds[f.name] = NUMBER
        else:
            table.kinds[f.name] = TEXT
    keep = [c for c in names if table.kinds[c] != TEXT]
    arrays = {c: np.empty(n) for c in keep}
    t0: dict[str, int] = {}
    k = 0
    for batch in pf.iter_batches(batch_size=CHUNK_ROWS, columns=keep):
        rows = batch.num_rows
        for c in keep:
            col = batch.column(c)
            if table.kinds[c] == DATETIME:
                ns = col.cast(pa.timestamp("ns")).to_numpy(zero_copy_only=False).astype("datetime64[ns]").astype(
                    np.int64)
                t0.setdefault(c, int(ns[0]))
                arrays[c][k:k + rows] = (ns - t0[c]).astype(float) * 1e-9
            elif pa.types.is_duration(col.type):
                arrays[c][k:k + rows] = col.cast(pa.duration("ns")).to_numpy(zero_copy_only=False).astype(
                    np.int64) * 1e-9
            else:
                arrays[c][k:k + rows] = col.to_numpy(zero_copy_only=False).astype(float)
        k += rows
    import pandas as pd
    table.data = arrays
    table.start_stamp = {c: str(pd.Timestamp(v)) for c, v in t0.items()}
    for c in names:
        if table.kinds[c] == TEXT:
            table.text_examples[c] = (0, "(text)")
    return table
