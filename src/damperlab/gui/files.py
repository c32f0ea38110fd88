"""The workbench's working folder: every file the application reads or writes (uploads, figures,
exports, saved damper sets) lies in it, apart from the lab store.

A name that the browser sends (an upload's file name, a name typed into a field) is checked by
:func:`safe_name`: ``..``, an absolute path, a drive letter, a backslash or a control character is
refused with one sentence, so no request reaches a file outside the folder. Uploaded files are stored
as bytes and parsed by damperlab's readers; nothing in them is executed.
"""
from __future__ import annotations

import re
from pathlib import Path, PurePosixPath, PureWindowsPath

from ..errors import DamperlabError

#: the sub-folders of the working folder, by what they hold
FOLDERS = ("uploads", "dampers", "stacks", "figures", "exports")
MAX_UPLOAD_BYTES = 200 * 1024 * 1024


class PathRefused(DamperlabError):
    """A path or file name that would leave the working folder."""


def safe_name(name: str, what: str = "file name") -> str:
    """*name* if it is a plain relative name inside the working folder, else :class:`PathRefused`."""
    text = str(name)
    if not text.strip():
        raise PathRefused(f"{what} is empty")
    if any(ord(c) < 32 for c in text):
        raise PathRefused(f"{what} {text!r} holds a control character")
    if "\\" in text or PureWindowsPath(text).drive:
        raise PathRefused(f"{what} {text!r} is refused: a backslash or a drive letter could leave the working folder")
    p = PurePosixPath(text)
    if p.is_absolute() or text.startswith("~"):
        raise PathRefused(f"{what} {text!r} is refused: an absolute path leaves the working folder; give a name "
                          "inside it")
    if ".." in p.parts:
        raise PathRefused(f"{what} {text!r} is refused: '..' leaves the working folder")
    return text


_SAFE = re.compile(r"[^A-Za-z0-9._+-]+")


def slug(text: str, default: str = "item") -> str:
    """A file-name-safe form of *text* (for names the application makes itself)."""
    s = _SAFE.sub("-", str(text)).strip("-.")
    return s or default


class WorkFolder:
    """The named working folder and its sub-folders (:data:`FOLDERS`)."""

    def __init__(self, root: str | Path):
        self.root = Path(root).resolve()
        if self.root.exists() and not self.root.is_dir():
            raise DamperlabError(f"working folder {root} is a file, not a folder")
        for sub in FOLDERS:
            (self.root / sub).mkdir(parents=True, exist_ok=True)

    def path(self, sub: str, name: str) -> Path:
        """The file *name* in sub-folder *sub*, refused when it would leave it."""
        if sub not in FOLDERS:
            raise DamperlabError(f"sub-folder {sub!r} of the working folder is unknown; known: {', '.join(FOLDERS)}")
        safe_name(name)
        p = (self.root / sub / name).resolve()
        base = (self.root / sub).resolve()
        if base != p.parent and base not in p.parents:          # a link pointing out of the folder
            raise PathRefused(f"file name {name!r} is refused: it resolves outside the working folder")
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def save_upload(self, name: str, data: bytes, sub: str = "uploads") -> Path:
        """Store an uploaded file's bytes under its (checked) name; return its path."""
        if len(data) > MAX_UPLOAD_BYTES:
            raise DamperlabError(f"upload {name!r}: {len(data) / 1e6:.0f} MB is more than the "
                                 f"{MAX_UPLOAD_BYTES / 1e6:.0f} MB an upload may hold")
        p = self.path(sub, PurePosixPath(safe_name(name, "upload name")).name if "/" in name else name)
        p.write_bytes(data)
        return p

    def list(self, sub: str, suffixes: tuple[str, ...] = ()) -> list[str]:
        base = self.root / sub
        return sorted(p.name for p in base.iterdir() if p.is_file() and (not suffixes or p.suffix.lower() in suffixes))


__all__ = ["WorkFolder", "PathRefused", "safe_name", "slug", "FOLDERS"]
