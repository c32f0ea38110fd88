"""Writing a table's JSON sidecar ``<file>.json`` (issue 27), never over a JSON file that is not damperlab's."""
from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from .atomic import write_text
from .ownership import SIDECAR_KEY, SIDECAR_VERSION, check_output, is_damperlab_sidecar, read_sidecar, sidecar_path
from .session import mark_line


def check_sidecar(table: str | Path, what: str = "output") -> Path:
    """Refuse, before any work, a table whose sidecar ``<file>.json`` would replace a JSON file that is not
    damperlab's (:func:`is_damperlab_sidecar`), ``--force`` or not: a user's file is never overwritten. Returns
    the sidecar's path (checked as an output, :func:`check_output`).

    Parameters
    ----------
    table : str or pathlib.Path
        The table whose sidecar is to be written.
    what : str
        The option or what the table is, for messages.
    """
    side = sidecar_path(table)
    if side.exists() and not (side.is_file() and is_damperlab_sidecar(read_sidecar(side))):
        raise DamperlabError(f"{what} {table}: its metadata sidecar {side} exists and is not damperlab's (it has no "
                             f"{SIDECAR_KEY!r} key); damperlab never overwrites it: move it, or choose another name "
                             f"for {Path(table).name}")
    return check_output(side, f"{what} (its metadata sidecar)")


def write_sidecar(table: str | Path, keys: Mapping[str, Any], what: str) -> Path:
    """Write the JSON sidecar of *table* (:func:`sidecar_path`): :data:`SIDECAR_KEY`, damperlab's mark as
    ``written_by``, then *keys*; refused where a JSON file that is not damperlab's stands (:func:`check_sidecar`).

    Parameters
    ----------
    table : str or pathlib.Path
        The table it describes.
    keys : mapping of str to Any
        The metadata (JSON values).
    what : str
        What the table is, for messages and the mark.

    Returns
    -------
    pathlib.Path
        The sidecar written.
    """
    side = check_sidecar(table, what)
    doc = {SIDECAR_KEY: SIDECAR_VERSION, "written_by": mark_line(what),
           **{k: v for k, v in keys.items() if k not in (SIDECAR_KEY, "written_by")}}
    return write_text(side, json.dumps(doc, indent=1) + "\n", f"{what} metadata sidecar")
