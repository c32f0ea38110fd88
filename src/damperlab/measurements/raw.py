"""The raw table every reader of a rig export returns (:class:`RawTable`), the readers' limits and suffixes,
and the metadata values they coerce.

A :class:`RawTable` holds the file's columns by name, numeric columns as float64 arrays, date-time columns as
seconds since the first stamp, text columns by name only (with the first cell that is not a number, for the
message), and the metadata the file carries. The readers, one module per format family
(:mod:`~damperlab.measurements.read_text`, :mod:`~damperlab.measurements.read_excel`,
:mod:`~damperlab.measurements.read_arrays`, :mod:`~damperlab.measurements.read_loggers`), fill it; :func:`damperlab.measurements.readers.read_raw` picks one.
"""
from __future__ import annotations

import dataclasses
import re
from collections.abc import Callable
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
TDMS_SUFFIXES = (".tdms",)                 # LabVIEW (nptdms)
MDF_SUFFIXES = (".mf4", ".mdf")            # ASAM MDF4 (asammdf; it reads MDF3 .mdf too)
ALL_SUFFIXES = (CSV_SUFFIXES + EXCEL_SUFFIXES + MAT_SUFFIXES + HDF5_SUFFIXES + PARQUET_SUFFIXES + TDMS_SUFFIXES
                + MDF_SUFFIXES)

NUMBER, DATETIME, TEXT = "number", "datetime", "text"


@dataclasses.dataclass(eq=False)
class RawTable:
    """Named columns of one export: numeric data as float64, date-times as seconds from the first stamp."""
    source: Path
    format: str                                # csv, excel, mat, hdf5, parquet, tdms, mdf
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
    #: how a text format explains a cell that is not a finite number (reads its raw line); None: from the array
    explain_cell: Callable[[RawTable, str, int], str] | None = dataclasses.field(default=None, repr=False)
    #: a logger file's time base (TDMS waveform increment, MDF master): its column, taken for a mapping's time
    time_base: str | None = None

    @property
    def label(self) -> str:
        return str(self.source)

    def where(self, k: int) -> str:
        """'run.csv, line 12 (data row 10)' (k: 0-based data row)."""
        if self.first_line is not None:
            return f"{self.label}, line {self.first_line + k} (data row {k + 1})"
        return f"{self.label}, {self.row_label} {self.row_offset + k}"

    def explain_bad_cell(self, column: str, k: int) -> str:
        """The message for data row *k* of *column* holding no finite number (a text format reads its raw line)."""
        if self.explain_cell is not None:
            return self.explain_cell(self, column, k)
        v = self.data.get(column)
        val = "NaN" if v is None or not np.isinf(v[k]) else repr(float(v[k]))
        return f"{self.where(k)}: column {column!r} value {val} is not a finite number (NaN/inf are not accepted)"


def too_many(path: Path, n: int, max_rows: int, what: str = "data rows") -> DamperlabError:
    """The refusal of a record of *n* rows, beyond the reader's limit *max_rows*.

    Parameters
    ----------
    path : pathlib.Path
        The export.
    n : int
        Its rows (or samples).
    max_rows : int
        The limit.
    what : str
        What was counted, for the message.
    """
    return DamperlabError(f"{path}: {n:,} {what}, more than the reader's limit of {max_rows:,} rows "
                          f"(damperlab.measurements.raw.MAX_ROWS); split the record or pass a smaller part")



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


_META = re.compile(r"^\s*#\s*(?P<key>[^:]+?)\s*:\s*(?P<val>.*?)\s*$")


def metadata_line(line: str) -> tuple[str, Any] | None:
    """``'# damper: tfx-baseline'`` -> ``('damper', 'tfx-baseline')``, the value coerced (:func:`coerce_value`);
    None for a line that is not a ``# key: value`` line.

    Parameters
    ----------
    line : str
        One line of a text file.
    """
    m = _META.match(line)
    return (m.group("key").strip(), coerce_value(m.group("val"))) if m else None


def metadata_header(lines: list[str]) -> tuple[dict[str, Any], int]:
    """The metadata of the ``# key: value`` lines at the top of a CSV (comment and blank lines between them
    skipped), and the index of the first other line (the column header, or what stands above it).

    Parameters
    ----------
    lines : list of str
        The file's first lines.
    """
    meta: dict[str, Any] = {}
    i = 0
    while i < len(lines) and (lines[i].lstrip().startswith("#") or not lines[i].strip()):
        kv = metadata_line(lines[i])
        if kv is not None:
            meta[kv[0]] = kv[1]
        i += 1
    return meta, i
