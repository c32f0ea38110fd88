"""Where numba keeps its compiled-function cache, chosen before any kernel is compiled (issue 17).

numba caches next to the source (``__pycache__``) or in the user's cache folder
(``$XDG_CACHE_HOME/numba`` or ``~/.cache/numba``). For a user whose install and
HOME are both read-only, numba raises "no locator available" on import; here
the cache then falls back to ``$TMPDIR/damperlab-numba-<uid>``, and, where
even that cannot be written, caching is switched off (every run compiles its
kernels, a few seconds, but works). ``NUMBA_CACHE_DIR`` set by the user wins
when it is writable.
"""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
        return True
    except OSError:
        return False


def _user_cache() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "numba"


def _set_cache_dir(path: str) -> None:
    os.environ["NUMBA_CACHE_DIR"] = path
    config = sys.modules.get("numba.core.config")
    if config is not None:                  # numba already imported: its config read the environment then
        config.CACHE_DIR = path             # type: ignore[attr-defined]


def _disable_caching() -> None:
    from numba.core import dispatcher
    dispatcher.Dispatcher.enable_caching = lambda self: None       # type: ignore[method-assign]


def configure() -> str:
    """Make numba's cache work for this user; returns where it goes ('in-tree', 'user', a folder, or 'off')."""
    given = os.environ.get("NUMBA_CACHE_DIR")
    if given:
        if _writable(Path(given)):
            return given
    elif _writable(PACKAGE_DIR / "__pycache__"):
        return "in-tree"
    elif _writable(_user_cache()):
        return "user"
    uid = os.getuid() if hasattr(os, "getuid") else 0
    fallback = Path(tempfile.gettempdir()) / f"damperlab-numba-{uid}"
    if _writable(fallback):
        _set_cache_dir(str(fallback))
        return str(fallback)
    _disable_caching()
    return "off"


CACHE = configure()
