"""Readers for rig exports: CSV and text (pandas), Excel, MATLAB .mat, HDF5, Parquet, LabVIEW TDMS and ASAM MDF4
(Section 2.2.2, 3.1).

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
rows than the limit: an Excel sheet at most 1,048,576). TDMS and MDF files (data loggers) are read by
:mod:`damperlab.measurements.read_loggers`, their channels named by channel name and unit (``Force [N]``).

The format is the one the file name says; a file of another name is recognised by its first bytes (a TDMS or
MDF file) or read as CSV text when it is text; anything else is refused as of an unknown format.

Errors name the file, the line (or row, sheet, variable) and the rule.
"""
from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from ..errors import DamperlabError
from .raw import (
    ALL_SUFFIXES,
    CSV_SUFFIXES,
    EXCEL_SUFFIXES,
    HDF5_SUFFIXES,
    MAT_SUFFIXES,
    MAX_ROWS,
    MDF_SUFFIXES,
    PARQUET_SUFFIXES,
    TDMS_SUFFIXES,
    RawTable,
)
from .read_arrays import read_hdf5, read_mat, read_parquet
from .read_excel import read_excel
from .read_loggers import MDF_MAGIC, TDMS_MAGIC, read_mdf, read_tdms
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


#: bytes looked at to tell a file of an unknown name: text (read as CSV), a logger file, or an unknown format
SNIFF_BYTES = 4096


def detect_format(path: Path) -> str:
    """The format of *path*: by its name's suffix, else by its first bytes (see the module docstring).

    Parameters
    ----------
    path : pathlib.Path
        An existing file.
    """
    name = path.name.lower()
    gz = name.endswith(".gz")
    if gz:
        name = name[:-3]
    suffix = Path(name).suffix
    if suffix in TDMS_SUFFIXES:
        return "tdms"
    if suffix in MDF_SUFFIXES:
        return "mdf"
    if not gz and suffix not in ALL_SUFFIXES:
        return _sniff(path, suffix)
    if suffix in EXCEL_SUFFIXES:
        return "excel"
    if suffix in MAT_SUFFIXES:
        return "mat"
    if suffix in HDF5_SUFFIXES:
        return "hdf5"
    if suffix in PARQUET_SUFFIXES:
        return "parquet"
    return "csv"


def _sniff(path: Path, suffix: str) -> str:
    try:
        with open(path, "rb") as fh:
            head = fh.read(SNIFF_BYTES)
    except OSError as exc:
        raise DamperlabError(f"{path}: cannot be read ({exc})") from None
    if head.startswith(TDMS_MAGIC):
        return "tdms"
    if head.startswith(MDF_MAGIC):
        return "mdf"
    try:
        text = head.decode("utf-8")
    except UnicodeDecodeError as exc:
        # a multi-byte character cut at the end of the sniffed bytes is still text
        text = head[:exc.start].decode("utf-8") if exc.start >= len(head) - 3 else ""
        if not text:
            text = "\0"
    if "\0" in text:
        kind = f"{suffix} files" if suffix else "files without an extension"
        raise DamperlabError(f"{path}: unknown format: damperlab does not read {kind} and the file is not text; it "
                             f"reads {', '.join(ALL_SUFFIXES)} (the format named by the extension; text files of "
                             f"another name are read as {', '.join(CSV_SUFFIXES[:1])} text)")
    return "csv"


def read_raw(path: str | Path, *, sheet: str | int | None = None, group: str | None = None,
             sep: str | None = None, decimal: str | None = None, max_rows: int = MAX_ROWS,
             resample: bool = False) -> RawTable:
    """Read any supported export into a :class:`RawTable` (format from the file name, else from its first bytes;
    see the module docstring).

    Parameters
    ----------
    path : str or pathlib.Path
        The export.
    sheet : str or int, optional
        Excel: the sheet.
    group : str, optional
        HDF5 and TDMS: the group.
    sep, decimal : str, optional
        CSV: the separator and decimal mark (detected when not given).
    max_rows : int
        The reader's limit of rows.
    resample : bool
        TDMS and MDF: interpolate channels sampled at several rates onto the fastest one's time base (else refused).
    """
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
        elif fmt == "tdms":
            table = read_tdms(path, group, max_rows, resample)
        elif fmt == "mdf":
            table = read_mdf(path, max_rows, resample)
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
