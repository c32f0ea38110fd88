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

Outside a command session (the Python API) writes are still atomic, but there
is no input list and no ownership check: the caller decides what to overwrite.
"""
from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import os
import sys
import tempfile
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from .errors import DamperlabError

#: the text by which damperlab recognises its own files (in a comment, a metadata line, PNG/HTML metadata)
MARK = "written by damperlab"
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
    side = p.with_name(p.name + ".json")           # a file in a foreign format (a dyno export) with a sidecar
    if side.is_file() and not p.name.endswith(".json"):
        try:
            with side.open("rb") as fh:
                if MARK.encode() in fh.read(_MARK_WINDOW):
                    return True
        except OSError:
            pass
    first = head.split(b"\n", 1)[0].strip().decode("utf-8", "replace")
    if any(first == h() for h in _OWN_HEADERS) or _registered(p):
        return True
    _load_header_registries()       # a command that loaded no model (rig export, process) still knows them
    return any(first == h() for h in _OWN_HEADERS)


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
        The target file; its extension names the format.
    what : str
        What it is, for messages.
    savefig_kwargs : Any
        Further arguments of ``Figure.savefig`` (dpi, bbox_inches, ...).
    """
    target = Path(path)
    fmt = target.suffix[1:].lower() or "png"
    meta: dict[str, str] = {}
    if fmt == "png":
        meta = {"Software": mark_line()}
    elif fmt in ("svg", "pdf"):
        meta = {"Creator": mark_line()}
    with atomic_path(target, what) as tmp:
        fig.savefig(tmp, format=fmt, metadata=meta or None, **savefig_kwargs)
    return target


__all__ = ["MARK", "mark_line", "command_session", "note_input", "is_own_file", "check_output",
           "check_output_folder", "register_own_file", "atomic_path", "atomic_folder", "atomic_open", "write_text", "write_bytes", "save_figure",
           "register_own_header", "current_command", "warn"]
