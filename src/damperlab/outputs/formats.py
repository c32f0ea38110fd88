"""A file is what its name says (issue 27): the formats damperlab writes, by extension, and the check."""
from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from ..errors import DamperlabError

#: the table formats damperlab writes, by file extension (``.txt`` is CSV text too)
TABLE_SUFFIXES = {".csv": "csv", ".txt": "csv", ".xlsx": "xlsx", ".mat": "mat", ".parquet": "parquet"}
#: the figure formats damperlab writes, by file extension
FIGURE_SUFFIXES = {".png": "png", ".pdf": "pdf", ".svg": "svg"}
#: what a damper set (``design``, ``fit``, ``identify --out``) is written as
SET_FILE_SUFFIXES = {".toml": "toml"}


def check_format(path: str | Path, what: str, formats: Mapping[str, str]) -> str:
    """The format that *path*'s extension names among *formats* (e.g. :data:`TABLE_SUFFIXES`); any other
    extension is refused with one line naming the option, the file and the extensions it can write.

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
    return formats[ext]
