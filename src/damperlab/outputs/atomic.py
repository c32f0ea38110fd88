"""Atomic writes: a temporary file (``.NAME.XXXX.part``) or folder in the target's own folder, moved into place
only when complete (:func:`atomic_path`, :func:`write_text`, ...); the folder registry of plain tables."""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from ..errors import DamperlabError
from .ownership import PART_SUFFIX, REGISTRY, check_output, check_output_folder, sha256_of
from .session import MARK, active_session, resolved

_UMASK: int | None = None


def file_mode() -> int:
    """The mode of a new file under the process' umask (``0o666 & ~umask``), read once."""
    global _UMASK
    if _UMASK is None:
        _UMASK = os.umask(0)
        os.umask(_UMASK)
    return 0o666 & ~_UMASK


def _dir_mode() -> int:
    file_mode()
    return 0o777 & ~(_UMASK or 0)


def register_digest(target: Path, digest: str) -> None:
    """Note *target* with its content's sha256 in its folder's :data:`REGISTRY` (replaced atomically; a lost race
    only means that the next overwrite of that table asks for --force).

    Parameters
    ----------
    target : pathlib.Path
        The table written.
    digest : str
        The sha256 of its content (:func:`sha256_of`).
    """
    reg = target.parent / REGISTRY
    try:
        files = dict(json.loads(reg.read_text(encoding="utf-8")).get("files", {}))
    except (OSError, ValueError, AttributeError):
        files = {}
    files[target.name] = digest
    doc = {"about": f"{MARK}: the plain tables damperlab wrote in this folder (name: sha256 of the content), so that "
                    "it may replace them without --force; delete it and damperlab asks for --force", "files": files}
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{REGISTRY}.", suffix=PART_SUFFIX, dir=target.parent)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(doc, fh, indent=1, sort_keys=True)
        os.chmod(tmp, file_mode())
        os.replace(tmp, reg)
    except OSError:
        pass                      # the table is written; only its recognition is lost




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
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=PART_SUFFIX, dir=target.parent)
        os.close(fd)
    except OSError as exc:
        raise DamperlabError(f"{what} {target}: cannot be written ({exc.strerror or exc})") from None
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, file_mode())
        os.replace(tmp, target)
    except OSError as exc:
        _unlink(tmp)
        raise DamperlabError(f"{what} {target}: cannot be written ({exc.strerror or exc})") from None
    except BaseException:
        _unlink(tmp)
        raise
    s = active_session()
    if s is not None:
        s.written.append(resolved(target))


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
    target = check_output_folder(path, what)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=PART_SUFFIX, dir=target.parent))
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
        register_digest(Path(path), sha256_of(text.encode("utf-8")))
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
        register_digest(p, sha256_of(p.read_bytes()))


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
