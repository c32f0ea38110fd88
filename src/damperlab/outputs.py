"""What damperlab promises about your files: atomic outputs, inputs never overwritten (issue 17).

Every file damperlab writes goes through this module:

* **Atomic.** The content is written to a temporary file in the target's own
  folder (``.NAME.XXXX.part``) and moved into place with :func:`os.replace` only
  when it is complete. A run that is killed leaves the previous file or the
  complete new one, never a part; two runs writing one path leave one complete
  file (the last to finish). SIGINT and SIGTERM remove the temporary file; after
  SIGKILL it may stay behind (hidden, ending in ``.part``) and can be deleted.
* **Inputs are never overwritten.** While a command runs (:func:`command_session`),
  every file it reads is noted (:func:`note_input`); an output that resolves
  (symlinks, relative paths) to one of them is refused, naming both paths.
* **Foreign files need --force.** An existing file that damperlab did not write
  (see :func:`is_own_file`: the text ``written by damperlab`` near its start, or
  the exact header row of a simulation/ride CSV) is only replaced with
  ``--force``; replacing damperlab's own earlier output is said once on stderr.
* **Report folders** holding files damperlab did not write are refused without
  ``--force``; damperlab never deletes anything in them.
* **Sidecars** (issue 27). The metadata of a table go into the JSON sidecar ``<file>.json``
  (``run.csv.json``) that says inside that it is damperlab's: the key :data:`SIDECAR_KEY`
  (``"damperlab_sidecar": 1``), or, in sidecars written before that key, a ``written_by``
  value that starts with :data:`MARK` (no other JSON starts so). A JSON file there that says
  neither is the user's: damperlab refuses, before any work and with or without ``--force``,
  to write a table whose sidecar would replace it (:func:`check_sidecar`). The reader takes
  ``run.csv.json`` as the record's metadata by its name (damperlab's, or one the user wrote for
  it), but ``run.json`` only when it says it is damperlab's sidecar; a user's own ``run.json``
  is left alone (:func:`damperlab.measurements.measurement.sidecar_of`).
* **A file is what its name says** (issue 27). A table is written in the format its
  extension names (:data:`TABLE_SUFFIXES`: CSV, Excel through openpyxl, MATLAB through
  :func:`scipy.io.savemat`, Parquet through pyarrow) by the one writer :func:`write_columns`,
  a figure in png, pdf or svg (:data:`FIGURE_SUFFIXES`, :func:`save_figure`); any other
  extension is refused before any work (:func:`check_format`). The binary tables carry
  no readable mark and are known as damperlab's by their folder's :data:`REGISTRY`.

Outside a command session (the Python API) writes are still atomic, but there
is no input list and no ownership check: the caller decides what to overwrite.
"""
from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import io
import math
import os
import re
import sys
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from typing import IO, Any

from .errors import DamperlabError

#: the text by which damperlab recognises its own files (in a comment, a metadata line, PNG/HTML metadata)
MARK = "written by damperlab"
#: the key by which a JSON sidecar says that damperlab wrote it; its value is the sidecar layout's version
SIDECAR_KEY = "damperlab_sidecar"
SIDECAR_VERSION = 1
#: the largest sidecar looked into when deciding whose it is [bytes]
_SIDECAR_MAX_BYTES = 1 << 20
#: the table formats damperlab writes, by file extension (``.txt`` is CSV text too)
TABLE_SUFFIXES = {".csv": "csv", ".txt": "csv", ".xlsx": "xlsx", ".mat": "mat", ".parquet": "parquet"}
#: the figure formats damperlab writes, by file extension
FIGURE_SUFFIXES = {".png": "png", ".pdf": "pdf", ".svg": "svg"}
#: what a damper set (``design``, ``fit``, ``identify --out``) is written as
SET_FILE_SUFFIXES = {".toml": "toml"}
#: the most data rows of an Excel sheet (one more row holds the header)
XLSX_MAX_ROWS = 1_048_575
#: a MATLAB variable name: a letter, then letters, digits and underscores, at most 63 characters (namelengthmax)
_MATLAB_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,62}")
#: how far into a file the mark is looked for
_MARK_WINDOW = 16384
_PART_SUFFIX = ".part"


def mark_line(what: str = "") -> str:
    """The ownership text for a header, e.g. ``written by damperlab 0.1.0 (simulate)``.

    Parameters
    ----------
    what : str
        What the file is, appended after a colon.
    """
    from . import __version__
    cmd = current_command()
    extra = f" ({cmd})" if cmd else ""
    return f"{MARK} {__version__}{extra}" + (f": {what}" if what else "")


@dataclasses.dataclass
class Session:
    """The files one command reads and the policy for what it writes."""
    command: str
    force: bool = False
    inputs: dict[Path, str] = dataclasses.field(default_factory=dict)     # resolved -> as the user gave it
    announced: set[Path] = dataclasses.field(default_factory=set)
    written: list[Path] = dataclasses.field(default_factory=list)
    warnings: list[str] = dataclasses.field(default_factory=list)     # said on stderr when the command succeeds
    say: Callable[[str], None] | None = None

    def tell(self, text: str) -> None:
        (self.say or (lambda s: print(s, file=sys.stderr)))(f"damperlab {self.command}: {text}")


_SESSION: contextvars.ContextVar[Session | None] = contextvars.ContextVar("damperlab_output_session", default=None)

# header rows that identify damperlab's own CSVs without a comment line (genfromtxt(names=True) and other readers
# take the first line as the header, so simulation and ride histories carry no mark line)
_OWN_HEADERS: list[Callable[[], str]] = []


def register_own_header(header: Callable[[], str]) -> None:
    """Recognise a CSV whose first line is ``header()`` as damperlab's own.

    Parameters
    ----------
    header : callable
        Returns the header row (the first line) of one kind of damperlab CSV.
    """
    _OWN_HEADERS.append(header)


def _resolve(path: str | Path) -> Path:
    return Path(os.path.realpath(os.path.abspath(os.fspath(path))))


@contextlib.contextmanager
def command_session(command: str, *, force: bool = False, inputs: Iterable[str | Path] = (),
                    say: Callable[[str], None] | None = None) -> Iterator[Session]:
    """Run a command with input tracking and the overwrite policy (used by the CLI's ``main``).

    Parameters
    ----------
    command : str
        Name of the command, for messages.
    force : bool
        Allow overwriting files damperlab did not write (--force).
    inputs : iterable of str or pathlib.Path
        The command's input files and folders, never overwritten.
    say : callable, optional
        Where messages go (None: stderr).
    """
    s = Session(command, force=force, say=say)
    token = _SESSION.set(s)
    try:
        for p in inputs:
            note_input(p)
        yield s
    finally:
        _SESSION.reset(token)


def warn(text: str) -> None:
    """Note a warning about an input; the CLI says each once on stderr after the command succeeded (a refusal
    stays one line).

    Parameters
    ----------
    text : str
        The warning.
    """
    s = _SESSION.get()
    if s is not None and text not in s.warnings:
        s.warnings.append(text)


def current_command() -> str | None:
    s = _SESSION.get()
    return None if s is None else s.command


def note_input(path: str | Path | None) -> None:
    """Record that the running command reads *path* (a file, or a folder and every file in it).

    Parameters
    ----------
    path : str or pathlib.Path, optional
        A file or folder the running command reads (None or "": nothing).
    """
    s = _SESSION.get()
    if s is None or path is None or not str(path):
        return
    p = Path(os.fspath(path))
    try:
        if p.is_dir():
            for f in p.rglob("*"):
                if f.is_file():
                    s.inputs.setdefault(_resolve(f), str(f))
        elif p.exists():
            s.inputs.setdefault(_resolve(p), str(p))
    except OSError:
        pass


#: the sidecar of a folder: the plain tables (no comment line allowed, e.g. for pandas) damperlab wrote there
REGISTRY = ".damperlab-outputs.json"


def _digest(data: bytes) -> str:
    import hashlib
    return hashlib.sha256(data).hexdigest()


def _register(target: Path, digest: str) -> None:
    """Note *target* with its content's sha256 in its folder's :data:`REGISTRY` (replaced atomically; a lost race
    only means that the next overwrite of that table asks for --force)."""
    import json
    reg = target.parent / REGISTRY
    try:
        files = dict(json.loads(reg.read_text(encoding="utf-8")).get("files", {}))
    except (OSError, ValueError, AttributeError):
        files = {}
    files[target.name] = digest
    doc = {"about": f"{MARK}: the plain tables damperlab wrote in this folder (name: sha256 of the content), so that "
                    "it may replace them without --force; delete it and damperlab asks for --force", "files": files}
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{REGISTRY}.", suffix=_PART_SUFFIX, dir=target.parent)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(doc, fh, indent=1, sort_keys=True)
        os.chmod(tmp, _file_mode())
        os.replace(tmp, reg)
    except OSError:
        pass                      # the table is written; only its recognition is lost


def _registered(p: Path) -> bool:
    import json
    reg = p.parent / REGISTRY
    if not reg.is_file():
        return False
    try:
        digest = json.loads(reg.read_text(encoding="utf-8")).get("files", {}).get(p.name)
        return digest is not None and digest == _digest(p.read_bytes())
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
    if p.name.startswith(".") and p.name.endswith(_PART_SUFFIX):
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
    if any(first == h() for h in _OWN_HEADERS) or _registered(p):
        return True
    _load_header_registries()       # a command that loaded no model (rig export, process) still knows them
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
    import json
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
    import json
    side = check_sidecar(table, what)
    doc = {SIDECAR_KEY: SIDECAR_VERSION, "written_by": mark_line(what),
           **{k: v for k, v in keys.items() if k not in (SIDECAR_KEY, "written_by")}}
    return write_text(side, json.dumps(doc, indent=1) + "\n", f"{what} metadata sidecar")


def _load_header_registries() -> None:
    """Import the modules that register the header rows of damperlab's CSVs without a mark line (every damper
    model's simulation history, the ride history); commands import them lazily, so one may not have yet."""
    import importlib
    for module in ("damperlab.models", "damperlab.vehicle.ride"):
        importlib.import_module(module)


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
    s = _SESSION.get()
    if s is None:
        return p
    r = _resolve(p)
    if r in s.inputs:
        given = s.inputs[r]
        same = "" if given == str(p) else f" ({given}, which {p} resolves to)"
        raise DamperlabError(f"{what} {p} is an input of this command{same}; damperlab never overwrites its "
                             "inputs: choose another output name")
    if p.exists() and r not in s.announced and r not in s.written:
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
    s = _SESSION.get()
    if s is None or not p.is_dir():
        return p
    r = _resolve(p)
    if r in s.announced:
        return p
    inputs_inside = sorted(given for res, given in s.inputs.items() if r in res.parents)
    foreign, own = [], 0
    for f in sorted(p.rglob("*")):
        if f.is_file():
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


_UMASK: int | None = None


def _file_mode() -> int:
    global _UMASK
    if _UMASK is None:
        _UMASK = os.umask(0)
        os.umask(_UMASK)
    return 0o666 & ~_UMASK


def _dir_mode() -> int:
    _file_mode()
    return 0o777 & ~(_UMASK or 0)


@contextlib.contextmanager
def atomic_path(path: str | Path, what: str = "output") -> Iterator[Path]:
    """Yield a temporary path next to *path*; move it into place when the block ends without error.

    The target is checked by :func:`check_output` first and its folder is created. On any exception
    (KeyboardInterrupt and SystemExit included) the temporary file is removed and the target is untouched.

    Parameters
    ----------
    path : str or pathlib.Path
        The target file.
    what : str
        What it is, for messages.
    """
    target = check_output(path, what)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=_PART_SUFFIX, dir=target.parent)
        os.close(fd)
    except OSError as exc:
        raise DamperlabError(f"{what} {target}: cannot be written ({exc.strerror or exc})") from None
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, _file_mode())
        os.replace(tmp, target)
    except OSError as exc:
        _unlink(tmp)
        raise DamperlabError(f"{what} {target}: cannot be written ({exc.strerror or exc})") from None
    except BaseException:
        _unlink(tmp)
        raise
    s = _SESSION.get()
    if s is not None:
        s.written.append(_resolve(target))


@contextlib.contextmanager
def atomic_folder(path: str | Path, what: str = "output folder", *, last: Iterable[str] = ()) -> Iterator[Path]:
    """Yield a temporary folder next to *path*; when the block completes it becomes *path*.

    A new (or empty) target is replaced in one :func:`os.replace`. Into an existing folder (damperlab's
    earlier output, or the user's with --force: :func:`check_output_folder`) the files are moved one by one,
    each atomically, the names in *last* (e.g. a manifest) at the end; nothing else in it is touched.
    On any exception the temporary folder is removed and the target is untouched.

    Parameters
    ----------
    path : str or pathlib.Path
        The target folder.
    what : str
        What it is, for messages.
    last : iterable of str
        Names moved last into an existing folder (e.g. a manifest).
    """
    import shutil
    target = check_output_folder(path, what)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=_PART_SUFFIX, dir=target.parent))
    except OSError as exc:
        raise DamperlabError(f"{what} {target}: cannot be created ({exc.strerror or exc})") from None
    try:
        yield tmp
        if not target.exists() or (target.is_dir() and not any(target.iterdir())):
            os.chmod(tmp, _dir_mode())
            os.replace(tmp, target)
        else:
            late = set(last)
            files = sorted((f for f in tmp.rglob("*") if f.is_file()),
                           key=lambda f: (f.relative_to(tmp).as_posix() in late, f.as_posix()))
            for f in files:
                dest = target / f.relative_to(tmp)
                check_output(dest, what)
                dest.parent.mkdir(parents=True, exist_ok=True)
                os.replace(f, dest)
            shutil.rmtree(tmp, ignore_errors=True)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise DamperlabError(f"{what} {target}: cannot be written ({exc.strerror or exc})") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _unlink(p: Path) -> None:
    with contextlib.suppress(OSError):
        p.unlink()


@contextlib.contextmanager
def atomic_open(path: str | Path, what: str = "output", *, mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """``open()`` on a temporary file that replaces *path* when the block completes (see :func:`atomic_path`).

    Parameters
    ----------
    path : str or pathlib.Path
        The target file.
    what : str
        What it is, for messages.
    mode : str
        Mode of :func:`open` ("w", "wb", ...).
    kwargs : Any
        Further arguments of :func:`open` (text mode: encoding defaults to UTF-8).
    """
    if "b" not in mode:
        kwargs.setdefault("encoding", "utf-8")
    with atomic_path(path, what) as tmp, open(tmp, mode, **kwargs) as fh:
        yield fh


def write_text(path: str | Path, text: str, what: str = "output", *, register: bool = False) -> Path:
    """Write *text* (UTF-8) to *path* atomically; returns the path. *register*: a plain table that carries no
    mark is noted in its folder's :data:`REGISTRY` sidecar, by which damperlab knows it as its own.

    Parameters
    ----------
    path : str or pathlib.Path
        The target file.
    text : str
        The text.
    what : str
        What it is, for messages.
    register : bool
        Note the file in its folder's registry as damperlab's own.
    """
    with atomic_open(path, what, newline="") as fh:
        fh.write(text)
    if register:
        _register(Path(path), _digest(text.encode("utf-8")))
    return Path(path)


def register_own_file(path: str | Path) -> None:
    """Note a file damperlab wrote by other means (a lab store, say) in its folder's :data:`REGISTRY`, so that a
    later check of that folder knows it as damperlab's own.

    Parameters
    ----------
    path : str or pathlib.Path
        The file damperlab wrote.
    """
    p = Path(path)
    if p.is_file():
        _register(p, _digest(p.read_bytes()))


def write_bytes(path: str | Path, data: bytes, what: str = "output") -> Path:
    """Write *data* to *path* atomically (:func:`atomic_open`); returns the path.

    Parameters
    ----------
    path : str or pathlib.Path
        The target file.
    data : bytes
        The content.
    what : str
        What it is, for messages.
    """
    with atomic_open(path, what, mode="wb") as fh:
        fh.write(data)
    return Path(path)


def save_figure(fig: Any, path: str | Path, what: str = "figure", **savefig_kwargs: Any) -> Path:
    """``fig.savefig`` through a temporary file, with damperlab's mark in the PNG/SVG/PDF metadata.

    Parameters
    ----------
    fig : Figure
        The figure.
    path : str or pathlib.Path
        The target file; its extension names the format (:data:`FIGURE_SUFFIXES`: png, pdf, svg).
    what : str
        What it is, for messages.
    savefig_kwargs : Any
        Further arguments of ``Figure.savefig`` (dpi, bbox_inches, ...).
    """
    target = Path(path)
    fmt = check_format(target, what, FIGURE_SUFFIXES)
    meta: dict[str, str] = {}
    if fmt == "png":
        meta = {"Software": mark_line()}
    elif fmt in ("svg", "pdf"):
        meta = {"Creator": mark_line()}
    with atomic_path(target, what) as tmp:
        fig.savefig(tmp, format=fmt, metadata=meta or None, **savefig_kwargs)
    return target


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


def _cell_text(value: Any, fmt: str) -> str:
    import numpy as np
    if value is None or (isinstance(value, (float, np.floating)) and math.isnan(value)):
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return fmt % float(value)
    return str(value)


def _is_text(a: Any) -> bool:
    return a.dtype.kind in "OUS"


def _column(values: Any) -> Any:
    """*values* as a 1-D array: numbers as float64 (a missing value NaN) or int64, anything else as text (a
    missing value None; True/False as ``true``/``false``), so that every format stores one type per column."""
    import numpy as np
    a = np.asarray(values)
    if a.dtype.kind not in "OUSb":
        return a
    items = a.tolist() if a.ndim == 1 else [a.item()] if a.ndim == 0 else list(a)

    def number(v: Any) -> bool:
        return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
    if a.dtype.kind == "O" and all(v is None or number(v) for v in items) and any(v is not None for v in items):
        if all(isinstance(v, (int, np.integer)) for v in items):
            return np.array(items, dtype=np.int64)
        return np.array([np.nan if v is None else float(v) for v in items], dtype=float)
    return np.array([None if v is None else _cell_text(v, "%.9g") for v in items], dtype=object)


#: a cell "nan" that numpy.savetxt writes for a missing value
_NAN_CELL = re.compile(r"(?<![^,\n])nan(?![^,\n])")


def _csv_chunks(cols: dict[str, Any], fmts: Mapping[str, str]) -> Iterator[str]:
    """The CSV text of *cols* in pieces of at most 65,536 rows (bounded memory for long runs): a header row, then
    one row per sample (numbers as *fmts* or ``%.9g``, an empty cell for a missing value)."""
    import csv

    import numpy as np
    names = list(cols)
    yield ",".join(names) + "\n"
    n = len(next(iter(cols.values()))) if cols else 0
    numeric = bool(n) and all(not _is_text(a) and a.dtype.kind != "b" for a in cols.values())
    fmt = [fmts.get(c, "%.9g") if cols[c].dtype.kind == "f" else "%d" for c in names]
    for start in range(0, n, 65536):
        buf = io.StringIO()
        if numeric:                                      # the fast path (a simulation's history)
            rows = np.column_stack([cols[c][start:start + 65536] for c in names])
            np.savetxt(buf, rows, fmt=fmt, delimiter=",")
            if np.isnan(rows).any():                     # a missing value is an empty cell, as in every table
                buf = io.StringIO(_NAN_CELL.sub("", buf.getvalue()))
                buf.seek(0, io.SEEK_END)
        else:
            w = csv.writer(buf, lineterminator="\n")
            for k in range(start, min(n, start + 65536)):
                w.writerow([_cell_text(cols[c][k], fmts.get(c, "%.9g")) for c in names])
        yield buf.getvalue()


def _xlsx_bytes(cols: dict[str, Any], what: str, path: Path) -> bytes:
    """One sheet ``data``: the header row, then the samples (a missing value an empty cell)."""
    import openpyxl
    n = len(next(iter(cols.values()))) if cols else 0
    if n > XLSX_MAX_ROWS:
        raise DamperlabError(f"{what} {path}: {n:,} rows do not fit an Excel sheet ({XLSX_MAX_ROWS:,} data rows "
                             "at most); write .csv, .mat or .parquet, or thin the rows")
    wb = openpyxl.Workbook(write_only=True)
    wb.properties.creator = mark_line(what)
    ws = wb.create_sheet("data")
    names = list(cols)
    ws.append(names)
    lists = [cols[c].tolist() for c in names]
    for row in zip(*lists, strict=True):
        ws.append([None if isinstance(v, float) and not math.isfinite(v) else v for v in row])
    buf = io.BytesIO()
    wb.save(buf)
    return buf.getvalue()


def _mat_bytes(cols: dict[str, Any], what: str, path: Path) -> bytes:
    """One MATLAB variable per column, named as the column (a column vector; text as a cell array). A dotted
    name (``stack.rebound.t``) is a field of a struct, as MATLAB reads that name; any other name that is not a
    MATLAB identifier is refused."""
    import numpy as np
    import scipy.io
    doc: dict[str, Any] = {}
    for name, a in cols.items():
        parts = name.split(".")
        bad = next((p for p in parts if not _MATLAB_NAME.fullmatch(p)), None)
        if bad is not None:
            raise DamperlabError(f"{what} {path}: column {name!r} is not a MATLAB variable name (a letter, then "
                                 "letters, digits or _; at most 63 characters); write .csv, .xlsx or .parquet")
        # a cell array of text, an empty cell text "" (MATLAB has no missing text); numbers a column vector
        value: Any = (np.array(["" if v is None else v for v in a.tolist()], dtype=object) if _is_text(a)
                      else a.reshape(-1, 1))
        node = doc
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value
    buf = io.BytesIO()
    scipy.io.savemat(buf, doc, do_compression=True, oned_as="column")
    return buf.getvalue()


def _parquet_bytes(cols: dict[str, Any], what: str) -> bytes:
    """One Parquet column per column (text as strings), damperlab's mark in the schema metadata."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    arrays = {name: pa.array(a.tolist() if _is_text(a) else a, from_pandas=True) for name, a in cols.items()}
    table = pa.table(arrays).replace_schema_metadata({"written_by": mark_line(what)})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return bytes(sink.getvalue().to_pybytes())


def write_columns(path: str | Path, columns: Mapping[str, Any], what: str = "table", *,
                  formats: Mapping[str, str] | None = None, register: bool = True) -> Path:
    """Write named columns in the format *path*'s extension names (:data:`TABLE_SUFFIXES`), atomically: the one
    table writer of damperlab (every ``--out`` table, every result's ``to_csv``).

    CSV: a header row, numbers as *formats* give them (default ``%.9g``), a missing value as an empty cell;
    ``pandas.read_csv(path)`` reads it as is. Excel: one sheet ``data`` with the header row. MATLAB: one
    variable per column, named as the column (:func:`scipy.io.loadmat` gives them back). Parquet: one column
    each. Another extension is refused (:func:`check_format`).

    Parameters
    ----------
    path : str or pathlib.Path
        The table file; its extension names the format.
    columns : mapping of str to array_like
        The columns by name, all of one length (numbers, or text such as a direction).
    what : str
        What it is, for messages.
    formats : mapping of str to str, optional
        printf formats of numeric columns in a CSV, by name (default ``%.9g``); the binary formats keep every bit.
    register : bool
        Note the file in its folder's :data:`REGISTRY` as damperlab's own (a binary table always is: it has no
        readable mark).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    p = Path(os.fspath(path))
    fmt = check_format(p, what, TABLE_SUFFIXES)
    cols = {str(k): _column(v) for k, v in columns.items()}
    sizes = {a.shape[0] if a.ndim else 1 for a in cols.values()}
    if len(sizes) > 1 or any(a.ndim != 1 for a in cols.values()):
        raise DamperlabError(f"{what} {p}: its columns must be 1-D and of one length (got lengths "
                             f"{sorted(sizes)})")
    if fmt == "csv":
        import hashlib
        digest = hashlib.sha256()
        with atomic_open(p, what, newline="") as fh:
            for piece in _csv_chunks(cols, formats or {}):
                fh.write(piece)
                digest.update(piece.encode("utf-8"))
        if register:
            _register(p, digest.hexdigest())
        return p
    if fmt == "xlsx":
        data = _xlsx_bytes(cols, what, p)
    elif fmt == "mat":
        data = _mat_bytes(cols, what, p)
    else:
        data = _parquet_bytes(cols, what)
    write_bytes(p, data, what)
    _register(p, _digest(data))              # no readable mark in a binary table: the registry knows it
    return p


def read_columns(path: str | Path, what: str = "table") -> dict[str, Any]:
    """The columns of a table in any format :func:`write_columns` writes, by name in file order: numbers as
    float64 (an empty cell NaN), text as an object array. A CSV's ``# key: value`` lines above the header are
    skipped; other extensions (.tsv, .dat) are read as text with the separator detected.

    Parameters
    ----------
    path : str or pathlib.Path
        The table file; its extension names the format.
    what : str
        The option or what the table is, for messages (``--target``).

    Returns
    -------
    dict of str to numpy.ndarray
        The columns.
    """
    import numpy as np
    import pandas as pd
    p = Path(os.fspath(path))
    if not p.is_file():
        raise DamperlabError(f"{what} {p}: no such file" + (" (a folder)" if p.is_dir() else ""))
    note_input(p)
    fmt = TABLE_SUFFIXES.get(p.suffix.lower(), "csv")
    try:
        if fmt == "xlsx":
            frame = pd.read_excel(p, sheet_name=0, engine="openpyxl")
        elif fmt == "parquet":
            frame = pd.read_parquet(p)
        elif fmt == "mat":
            return _mat_columns(p)
        else:
            comma = p.suffix.lower() in (".csv", ".txt")
            frame = pd.read_csv(p, comment="#", sep="," if comma else None, engine="c" if comma else "python")
    except (OSError, ValueError, KeyError, UnicodeDecodeError, ImportError) as exc:
        article = "an" if fmt[0] in "aeiouxm" else "a"
        raise DamperlabError(f"{what} {p}: cannot be read as {article} {fmt} table ({type(exc).__name__}: "
                             f"{exc})") from None
    out: dict[str, Any] = {}
    for name in frame.columns:
        col = frame[name]
        out[str(name).strip()] = (col.to_numpy(dtype=float) if col.dtype.kind in "fiub"
                                  else np.array([None if v is None or v != v else v for v in col.tolist()],
                                                dtype=object))
    return out


def _mat_columns(p: Path) -> dict[str, Any]:
    """The variables of a .mat file as columns; a struct's fields as ``name.field`` (as :func:`_mat_bytes`
    writes a dotted name)."""
    import numpy as np
    import scipy.io
    doc = scipy.io.loadmat(str(p), squeeze_me=True, struct_as_record=False)
    out: dict[str, Any] = {}

    def add(name: str, value: Any) -> None:
        if hasattr(value, "_fieldnames"):
            for f in value._fieldnames:
                add(f"{name}.{f}", getattr(value, f))
            return
        a = np.atleast_1d(np.asarray(value))
        out[name] = (np.array([None if np.size(v) == 0 else str(v) for v in a], dtype=object)   # "" comes back empty
                     if a.dtype.kind in "OUS" else a.astype(float))
    for name, value in doc.items():
        if not name.startswith("__"):
            add(name, value)
    return out


__all__ = ["MARK", "mark_line", "command_session", "note_input", "is_own_file", "check_output",
           "check_output_folder", "register_own_file", "atomic_path", "atomic_folder", "atomic_open", "write_text", "write_bytes", "save_figure",
           "register_own_header", "current_command", "warn", "TABLE_SUFFIXES", "FIGURE_SUFFIXES", "SET_FILE_SUFFIXES", "check_format",
           "SIDECAR_KEY", "sidecar_path", "read_sidecar", "is_damperlab_sidecar", "check_sidecar", "write_sidecar",
           "write_columns", "read_columns"]
