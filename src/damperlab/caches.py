"""One switch for every registry and cache in damperlab: :func:`clear_caches`.

A module that keeps a cache (parsed stack files by content, rendered kernel modules, ...) registers the function
that empties it with :func:`register` at import time; :func:`clear_caches` calls every registered function, so it
clears whatever caches the modules imported so far hold (a module not yet imported has none). Clearing is
always safe: a cache refills on next use, with the same results.

This is a root utility: it imports nothing of damperlab.
"""
from __future__ import annotations

from collections.abc import Callable

_CLEARERS: dict[str, Callable[[], object]] = {}


def register(name: str, clear: Callable[[], object]) -> Callable[[], object]:
    """Register ``clear`` (a function of no arguments that empties one cache) under ``name``.

    Parameters
    ----------
    name : str
        Who owns the cache, e.g. ``"damperlab.params.stackfile"``; registering a name again replaces it.
    clear : callable
        Empties the cache, e.g. ``_CACHE.clear`` or an ``lru_cache``'s ``cache_clear``.
    """
    _CLEARERS[name] = clear
    return clear


def registered() -> list[str]:
    """The names of the caches registered so far, sorted."""
    return sorted(_CLEARERS)


def clear_caches() -> list[str]:
    """Empty every registered cache and registry; returns the names of those cleared.

    Use it between runs that must not share state (tests, a long-lived workbench after a set file changed on
    disk). numba's on-disk kernel cache is not touched: it is keyed by the kernel's source and stays valid.
    """
    for clear in _CLEARERS.values():
        clear()
    return registered()
