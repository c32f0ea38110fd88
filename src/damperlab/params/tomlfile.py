"""The one TOML reader of damperlab's set files: damper and vehicle sets, stack files, partial sets."""
from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..outputs import note_input


def read_toml(path: Path | Any, label: str, what: str = "parameter file") -> dict[str, Any]:
    """Parse a TOML file, noting it as a command's input; one sentence for a file that cannot be read.

    Parameters
    ----------
    path : Path or Traversable
        The file (a bundled one is a Traversable).
    label : str
        How messages name it.
    what : str
        What it is, for messages (``"parameter file"``, ``"stack file"``).
    """
    if isinstance(path, Path):
        note_input(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise DamperlabError(f"{what} {label}: not valid TOML ({exc})") from None
    except OSError as exc:
        raise DamperlabError(f"{what} {label}: cannot be read ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise DamperlabError(f"{what} {label}: not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None


__all__ = ["read_toml"]
