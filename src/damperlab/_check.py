"""Argument checks of the public Python API (issue 17): wrong types and values are named before compiled code runs.

Every check raises :class:`~damperlab.errors.ArgumentTypeError` (a ``TypeError``)
for a wrong type and :class:`~damperlab.errors.DamperlabError` (a ``ValueError``)
for a wrong value, with one sentence naming the function, the argument, the
value and the rule.
"""
from __future__ import annotations

import math
import numbers
import os
from collections.abc import Iterable, Mapping
from typing import Any

from .errors import ArgumentTypeError, DamperlabError


def show(value: Any, limit: int = 60) -> str:
    """repr of *value*, shortened for a one-line message."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 12] + f"...({len(text)} chars)"


def is_number(value: Any) -> bool:
    """True for any real number: int, float and every real numpy scalar (numpy.float32, numpy.int64, ...), whose
    types numpy registers as numbers.Real; False for a bool (numpy's bool is no number either), a string, None."""
    return not isinstance(value, bool) and isinstance(value, numbers.Real)


def number(func: str, name: str, value: Any, *, positive: bool = False, nonnegative: bool = False,
           integer: bool = False, nonzero: bool = False) -> float:
    """*value* as a float; a bool, a string or any other non-number is a TypeError, NaN/inf a ValueError."""
    if not is_number(value):
        kind = "a whole number" if integer else "a number"
        raise ArgumentTypeError(f"{func}: {name} = {show(value)} must be {kind}, not {type(value).__name__}")
    try:
        v = float(value)
    except OverflowError:
        raise DamperlabError(f"{func}: {name} = {show(value)} is too large to be a number") from None
    if not math.isfinite(v):
        raise DamperlabError(f"{func}: {name} = {show(value)} must be a finite number")
    if integer and v != int(v):
        raise DamperlabError(f"{func}: {name} = {show(value)} must be a whole number")
    if positive and v <= 0:
        raise DamperlabError(f"{func}: {name} = {show(value)} must be > 0")
    if nonnegative and v < 0:
        raise DamperlabError(f"{func}: {name} = {show(value)} must be >= 0")
    if nonzero and v == 0:
        raise DamperlabError(f"{func}: {name} = {show(value)} must not be 0")
    return v


def one_of(func: str, name: str, value: Any, choices: Iterable[str]) -> str:
    choices = list(choices)
    if not isinstance(value, str):
        raise ArgumentTypeError(f"{func}: {name} = {show(value)} must be a string, one of {', '.join(choices)}")
    if value not in choices:
        raise DamperlabError(f"{func}: {name} = {value!r} is unknown; choose one of: {', '.join(choices)}")
    return value


def text(func: str, name: str, value: Any) -> str:
    if not isinstance(value, str):
        raise ArgumentTypeError(f"{func}: {name} = {show(value)} must be a string, not {type(value).__name__}")
    return value


def path_like(func: str, name: str, value: Any) -> str:
    """A name or path: str or os.PathLike (not bytes, numbers, None)."""
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    if not isinstance(value, str):
        raise ArgumentTypeError(f"{func}: {name} = {show(value)} must be a name or a path (str or pathlib.Path), "
                                f"not {type(value).__name__}")
    if not value.strip():
        raise DamperlabError(f"{func}: {name} = {value!r} is empty; give a name or a path")
    return value


def mapping(func: str, name: str, value: Any, *, optional: bool = True) -> Mapping[str, Any] | None:
    if value is None and optional:
        return None
    if not isinstance(value, Mapping):
        raise ArgumentTypeError(f"{func}: {name} = {show(value)} must be a mapping such as {{'n_c': 20}}, "
                                f"not {type(value).__name__}")
    for k in value:
        if not isinstance(k, str):
            raise ArgumentTypeError(f"{func}: {name} key {show(k)} must be a string (a parameter name)")
    return value


def array_1d(func: str, name: str, value: Any) -> Any:
    import numpy as np
    if isinstance(value, (str, bytes, Mapping)) or value is None or isinstance(value, numbers.Number):
        raise ArgumentTypeError(f"{func}: {name} = {show(value)} must be a 1-D array of numbers, "
                                f"not {type(value).__name__}")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ArgumentTypeError(f"{func}: {name} must be a 1-D array of numbers; {show(value)} is not") from None
    if a.ndim != 1:
        raise DamperlabError(f"{func}: {name} must be 1-D, got shape {a.shape}")
    return a


__all__ = ["is_number", "number", "one_of", "text", "path_like", "mapping", "array_1d", "show"]
