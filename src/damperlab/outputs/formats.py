"""A file is what its name says (issue 27): the formats damperlab writes, by extension, and the check."""
from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from ..errors import DamperlabError
from ..extras import require

#: the table formats damperlab writes, by file extension (``.txt`` is CSV text too)
TABLE_SUFFIXES = {".csv": "csv", ".txt": "csv", ".xlsx": "xlsx", ".mat": "mat", ".parquet": "parquet"}
#: the figure formats damperlab writes, by file extension
FIGURE_SUFFIXES = {".png": "png", ".pdf": "pdf", ".svg": "svg"}
#: what a damper set (``design``, ``fit``, ``identify --out``) is written as
SET_FILE_SUFFIXES = {".toml": "toml"}
#: the formats written (and read) by an extra's package: format -> (the module, its extra); the rest is the core's
FORMAT_EXTRAS = {"xlsx": ("openpyxl", "io"), "parquet": ("pyarrow", "io"), "hdf5": ("h5py", "io"),
                 "tdms": ("nptdms", "io"), "mdf": ("asammdf", "io"), "fmu": ("pythonfmu", "fmi")}


def require_format(fmt: str, what: str) -> None:
    """Refuse, in one line naming the extra and its ``pip install``, a format (:data:`FORMAT_EXTRAS`) whose
    package is not installed; a format of the core passes.

    Parameters
    ----------
    fmt : str
        The format, e.g. ``"xlsx"``.
    what : str
        What reads or writes it, for the message (``--out run.xlsx``, ``reading run.tdms``).
    """
    if fmt in FORMAT_EXTRAS:
        module, extra = FORMAT_EXTRAS[fmt]
        require(module, extra, what)


def check_format(path: str | Path, what: str, formats: Mapping[str, str]) -> str:
    """The format that *path*'s extension names among *formats* (e.g. :data:`TABLE_SUFFIXES`); any other
    extension is refused with one line naming the option, the file and the extensions it can write, and a format
    whose extra is not installed with one line naming the extra (:func:`require_format`).

    Parameters
    ----------
    path : str or pathlib.Path
        The output file.
    what : str
        The option or what the file is, for messages (``--out``).
    formats : mapping of str to str
        The extensions (lower case, with the dot) it can write, each with its format.

    Returns
    -------
    str
        The format, e.g. ``"xlsx"``.
    """
    ext = Path(os.fspath(path)).suffix.lower()
    if ext not in formats:
        given = f"{ext} files" if ext else "files without an extension"
        raise DamperlabError(f"{what} {path}: damperlab does not write {given} here; it writes "
                             + ", ".join(formats) + " (the format named by the extension)")
    require_format(formats[ext], f"{what} {path}")
    return formats[ext]
