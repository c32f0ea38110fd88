"""The running command: its name, the files it reads, its overwrite policy and its warnings (``MARK``)."""
from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

from .._version import __version__

#: the text by which damperlab recognises its own files (in a comment, a metadata line, PNG/HTML metadata)
MARK = "written by damperlab"


def mark_line(what: str = "") -> str:
    """The ownership text for a header, e.g. ``written by damperlab 0.1.0 (simulate)``.

    Parameters
    ----------
    what : str
        What the file is, appended after a colon.
    """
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
    #: when the command started (time.time()): a file changed since then is this command's own, not earlier output
    started: float = dataclasses.field(default_factory=time.time)

    def tell(self, text: str) -> None:
        (self.say or (lambda s: print(s, file=sys.stderr)))(f"damperlab {self.command}: {text}")


_SESSION: contextvars.ContextVar[Session | None] = contextvars.ContextVar("damperlab_output_session", default=None)



def active_session() -> Session | None:
    """The session of the running command (:func:`command_session`), or None outside one (the Python API)."""
    return _SESSION.get()


def resolved(path: str | Path) -> Path:
    """*path* absolute, with its symlinks resolved: how an input and an output are compared.

    Parameters
    ----------
    path : str or pathlib.Path
        The path.
    """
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
                    s.inputs.setdefault(resolved(f), str(f))
        elif p.exists():
            s.inputs.setdefault(resolved(p), str(p))
    except OSError:
        pass


