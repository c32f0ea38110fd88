"""User-facing errors.

Every error a user can meet through bad input is a :class:`DamperlabError`
carrying one sentence that names the input, the value and the rule. The CLI
prints that sentence and exits non-zero; it never shows a traceback for them.
"""
from __future__ import annotations


class DamperlabError(ValueError):
    """An input that breaks a documented rule; ``str(err)`` is the one-line message."""


class CavitationError(DamperlabError):
    """A chamber pressure would fall to or below the vapour limit (see physics.monotube)."""


class ArgumentTypeError(DamperlabError, TypeError):
    """A Python API argument of the wrong type: a :class:`TypeError` (and a DamperlabError, so the CLI prints
    it as one line); ``str(err)`` names the function, the argument, the value and the type it must have."""
