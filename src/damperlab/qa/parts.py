"""Which runs belong to which part (issue 26): a part is a folder of runs, or the runs that share a serial number
in their file names (a profile's ``{serial}`` field) or metadata (a sidecar's ``serial``).

- a file: a run; its serial comes from its metadata (the file-name pattern of the profile, or the sidecar);
- a folder of run files: one part, named by the serial its runs carry, else by the folder's name;
- a folder of folders: one part per folder, each named as above (a batch folder, a folder per serial).
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..measurements.readers import is_export

#: the metadata key (a profile's file-name field or a sidecar key) that holds a part's serial number
SERIAL_KEY = "serial"


@dataclasses.dataclass(frozen=True)
class RunRef:
    """A run file and the part folder it lies in (None: given as a file).

    Parameters
    ----------
    path : pathlib.Path
        The run file.
    folder : pathlib.Path, optional
        The part folder it was found in (its name is the serial when the run carries none).
    """
    path: Path
    folder: Path | None = None


def _runs_in(folder: Path) -> list[Path]:
    return sorted(f for f in folder.iterdir() if f.is_file() and not f.name.startswith(".") and is_export(f))


def expand_parts(paths: Sequence[str | Path]) -> list[RunRef]:
    """The run files of the PARTS arguments (see the module docstring), each with its part folder.

    Parameters
    ----------
    paths : sequence of str or pathlib.Path
        Run files, part folders, or batch folders holding a folder per part.
    """
    if not paths:
        raise DamperlabError("give the parts: run files, a folder per part, or a folder of part folders")
    out: list[RunRef] = []
    for given in paths:
        p = Path(given)
        if p.is_file():
            out.append(RunRef(p))
            continue
        if not p.is_dir():
            raise DamperlabError(f"part {p}: no such file or folder")
        files = _runs_in(p)
        subs = sorted(d for d in p.iterdir() if d.is_dir() and not d.name.startswith("."))
        if files and subs:
            raise DamperlabError(f"part {p}: the folder holds both run files and folders ({subs[0].name}); give a "
                                 "folder of runs (one part) or a folder of part folders")
        if files:
            out += [RunRef(f, p) for f in files]
            continue
        if not subs:
            raise DamperlabError(f"part {p}: the folder holds no run files and no part folders")
        for d in subs:
            runs = _runs_in(d)
            if not runs:
                raise DamperlabError(f"part {d}: the folder holds no run files")
            out += [RunRef(f, d) for f in runs]
    seen: set[Path] = set()
    for r in out:
        key = r.path.resolve()
        if key in seen:
            raise DamperlabError(f"run {r.path} is given twice (as a file and inside a part folder?)")
        seen.add(key)
    return out


def serial_of(ref: RunRef, metadata: Mapping[str, Any], key: str = SERIAL_KEY) -> str:
    """The serial number of the part a run belongs to: its metadata's *key*, else its part folder's name.

    Parameters
    ----------
    ref : RunRef
        The run.
    metadata : mapping
        The run's metadata (file-name fields of the profile and the sidecar).
    key : str
        The metadata key of the serial.
    """
    v = metadata.get(key)
    if v is not None and str(v).strip():
        return str(v).strip()
    if ref.folder is not None:
        return ref.folder.name
    raise DamperlabError(f"run {ref.path}: no serial number: its metadata has no {key!r} (a profile's file-name "
                         f"field {{{key}}} or a sidecar key) and it lies in no part folder; put each part's runs in "
                         "a folder named by its serial")
