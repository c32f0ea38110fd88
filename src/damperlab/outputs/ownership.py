"""Whose file is this: damperlab's mark, its folder registry and sidecars, the known header rows; and the
checks that refuse an output before any work (:func:`check_output`, :func:`check_output_folder`)."""
from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from .session import MARK, active_session, resolved

#: the key by which a JSON sidecar says that damperlab wrote it; its value is the sidecar layout's version
SIDECAR_KEY = "damperlab_sidecar"
SIDECAR_VERSION = 1
#: the largest sidecar looked into when deciding whose it is [bytes]
_SIDECAR_MAX_BYTES = 1 << 20
#: how far into a file the mark is looked for
_MARK_WINDOW = 16384
#: how the temporary file of an atomic write ends (``.NAME.XXXX.part``)
PART_SUFFIX = ".part"

# header rows that identify damperlab's own CSVs without a comment line (genfromtxt(names=True) and other readers
# take the first line as the header, so simulation and ride histories carry no mark line)
_OWN_HEADERS: list[Callable[[], str]] = []
# what imports the modules that register those header rows (the CLI's, which imports them lazily)
_HEADER_LOADERS: list[Callable[[], None]] = []


def register_own_header(header: Callable[[], str]) -> None:
    """Recognise a CSV whose first line is ``header()`` as damperlab's own.

    Parameters
    ----------
    header : callable
        Returns the header row (the first line) of one kind of damperlab CSV.
    """
    _OWN_HEADERS.append(header)


def register_header_loader(load: Callable[[], None]) -> None:
    """Call *load* before a file's first line is found to be no known header row: a front end that imports the
    modules registering header rows (:func:`register_own_header`) lazily gives here what imports them.

    Parameters
    ----------
    load : callable
        Imports the modules that register header rows (called at most once).
    """
    if load not in _HEADER_LOADERS:
        _HEADER_LOADERS.append(load)


def _load_header_registries() -> None:
    while _HEADER_LOADERS:
        _HEADER_LOADERS.pop(0)()


#: the sidecar of a folder: the plain tables (no comment line allowed, e.g. for pandas) damperlab wrote there
REGISTRY = ".damperlab-outputs.json"


def sha256_of(data: bytes) -> str:
    """The sha256 hex digest of *data*, as the folder registry (:data:`REGISTRY`) notes a table.

    Parameters
    ----------
    data : bytes
        The file's content.
    """
    return hashlib.sha256(data).hexdigest()


def is_registered(p: Path) -> bool:
    """True when *p* is noted, with its present content, in its folder's :data:`REGISTRY`.

    Parameters
    ----------
    p : pathlib.Path
        The file.
    """
    reg = p.parent / REGISTRY
    if not reg.is_file():
        return False
    try:
        digest = json.loads(reg.read_text(encoding="utf-8")).get("files", {}).get(p.name)
        return digest is not None and digest == sha256_of(p.read_bytes())
    except (OSError, ValueError, AttributeError):
        return False



def is_own_file(path: str | Path) -> bool:
    """True when *path* is a file damperlab wrote: its mark near the start, or a known header row.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    """
    p = Path(path)
    if p.name.startswith(".") and p.name.endswith(PART_SUFFIX):
        return True                      # a temporary file left by a killed damperlab run
    try:
        with p.open("rb") as fh:
            head = fh.read(_MARK_WINDOW)
    except OSError:
        return False
    if MARK.encode() in head:
        return True
    side = sidecar_path(p)           # a file in a foreign format (a dyno export) with damperlab's sidecar
    if side.is_file() and not p.name.endswith(".json") and is_damperlab_sidecar(read_sidecar(side)):
        return True
    first = head.split(b"\n", 1)[0].strip().decode("utf-8", "replace")
    if any(first == h() for h in _OWN_HEADERS) or is_registered(p):
        return True
    _load_header_registries()       # the front end's loaders: a command that loaded no model (rig export) knows them
    return any(first == h() for h in _OWN_HEADERS)


def sidecar_path(path: str | Path) -> Path:
    """The JSON sidecar damperlab writes beside *path*: ``<file>.json`` (``run.csv`` -> ``run.csv.json``).

    Parameters
    ----------
    path : str or pathlib.Path
        The table.
    """
    p = Path(os.fspath(path))
    return p.with_name(p.name + ".json")


def read_sidecar(path: str | Path) -> Any:
    """The JSON document in *path*, or None when it cannot be read as JSON (or is larger than a sidecar is).

    Parameters
    ----------
    path : str or pathlib.Path
        A JSON file.
    """
    try:
        p = Path(path)
        if p.stat().st_size > _SIDECAR_MAX_BYTES:
            return None
        return json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def is_damperlab_sidecar(doc: Any) -> bool:
    """True when the JSON document *doc* says that damperlab wrote it: the key :data:`SIDECAR_KEY`, or (sidecars
    written before that key) a ``written_by`` value that starts with :data:`MARK`.

    Parameters
    ----------
    doc : Any
        A parsed JSON document (None: not a sidecar).
    """
    if not isinstance(doc, dict):
        return False
    version = doc.get(SIDECAR_KEY)
    if isinstance(version, int) and not isinstance(version, bool):
        return True
    written_by = doc.get("written_by")
    return isinstance(written_by, str) and written_by.startswith(MARK)


def _empty(path: str | Path | None, what: str) -> None:
    if path is None or not str(path).strip():
        raise DamperlabError(f"{what}: an empty path {str(path)!r}; give a file name")


def check_output(path: str | Path, what: str = "output") -> Path:
    """Refuse *path* as an output, before any work, when it is empty, a folder, an input of the running
    command, or a file damperlab did not write (without --force). Returns it as a :class:`Path`.

    Parameters
    ----------
    path : str or pathlib.Path
        The output file.
    what : str
        What it is, for messages.
    """
    _empty(path, what)
    p = Path(os.fspath(path))
    if p.is_dir():
        raise DamperlabError(f"{what} {p}: is a folder; give a file name such as {p / 'out.csv'}")
    s = active_session()
    if s is None:
        return p
    r = resolved(p)
    if r in s.inputs:
        given = s.inputs[r]
        same = "" if given == str(p) else f" ({given}, which {p} resolves to)"
        raise DamperlabError(f"{what} {p} is an input of this command{same}; damperlab never overwrites its "
                             "inputs: choose another output name")
    # a file in a folder already announced (output_folder: its earlier output said once, foreign files refused
    # or --force said) is not announced again
    inside = any(folder in r.parents for folder in s.announced)
    if p.exists() and r not in s.announced and r not in s.written and not inside:
        if not is_own_file(p):
            if not s.force:
                raise DamperlabError(f"{what} {p} exists and was not written by damperlab; give --force to "
                                     "replace it, or choose another name")
            s.tell(f"replacing {p} (not written by damperlab; --force given)")
        else:
            s.tell(f"replacing {p}, damperlab's earlier output")
        s.announced.add(r)
    return p


def check_output_folder(path: str | Path, what: str = "report folder") -> Path:
    """Refuse a report folder that is empty-named, a file, an input, or holds files damperlab did not write
    (without --force: then they are kept). Says once when it replaces damperlab's earlier report.

    Parameters
    ----------
    path : str or pathlib.Path
        The output folder.
    what : str
        What it is, for messages.
    """
    _empty(path, what)
    p = Path(os.fspath(path))
    if p.exists() and not p.is_dir():
        raise DamperlabError(f"{what} {p}: is a file, not a folder")
    s = active_session()
    if s is None or not p.is_dir():
        return p
    r = resolved(p)
    if r in s.announced:
        return p
    inputs_inside = sorted(given for res, given in s.inputs.items() if r in res.parents)
    foreign, own = [], 0
    this_run = set(s.written)
    for f in sorted(p.rglob("*")):
        if f.is_file():
            # what this command wrote already (atomically, or a database it opened) is not "earlier output"
            if resolved(f) in this_run or f.stat().st_mtime >= s.started:
                continue
            if is_own_file(f):
                own += 1
            else:
                foreign.append(f.relative_to(p).as_posix())
    if foreign and not s.force:
        shown = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5 else "")
        raise DamperlabError(f"{what} {p} holds files damperlab did not write ({shown}); give --force to write "
                             "into it anyway (they are kept, never deleted), or choose an empty folder")
    if foreign:
        s.tell(f"writing into {p}, which holds {len(foreign)} file(s) damperlab did not write (--force given; "
               "they are kept" + (", and inputs of this command are never overwritten)" if inputs_inside else ")"))
    elif own:
        s.tell(f"replacing damperlab's earlier output in {p}")
    s.announced.add(r)
    return p
