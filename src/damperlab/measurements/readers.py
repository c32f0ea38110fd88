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

import zipfile
from pathlib import Path

import numpy as np

from ..errors import DamperlabError
from .raw import ALL_SUFFIXES, EXCEL_SUFFIXES, HDF5_SUFFIXES, MAT_SUFFIXES, MAX_ROWS, PARQUET_SUFFIXES, RawTable
from .read_arrays import read_hdf5, read_mat, read_parquet
from .read_excel import read_excel
from .read_text import read_csv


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
            table = read_excel(path, sheet, max_rows)
        elif fmt == "mat":
            table = read_mat(path, max_rows)
        elif fmt == "hdf5":
            table = read_hdf5(path, group, max_rows)
        elif fmt == "parquet":
            table = read_parquet(path, max_rows)
        else:
            table = read_csv(path, sep, decimal, max_rows)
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
