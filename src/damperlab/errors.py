"""User-facing errors and warnings.

Every error a user can meet through bad input is a :class:`DamperlabError`
carrying one sentence that names the input, the value and the rule. The CLI
prints that sentence and exits non-zero; it never shows a traceback for them.

What is suspicious but not wrong (a chamber that cavitates, a shim lifted beyond the linear theory, a
record whose position leaves the stroke) is a :class:`DamperlabWarning`, raised through
:func:`warnings.warn` where the result is made and also kept, as text, in the result's ``warnings``. Filter
them as any Python warning, e.g. ``warnings.simplefilter("ignore", damperlab.CavitationWarning)``; the CLI
prints each one once on stderr.
"""
from __future__ import annotations

import warnings as _warnings
from collections.abc import Iterable


class DamperlabError(ValueError):
    """An input that breaks a documented rule; ``str(err)`` is the one-line message."""


class ArgumentTypeError(DamperlabError, TypeError):
    """A Python API argument of the wrong type: a :class:`TypeError` (and a DamperlabError, so the CLI prints
    it as one line); ``str(err)`` names the function, the argument, the value and the type it must have."""


class SolverBudgetError(DamperlabError):
    """The adaptive solver stopped before the end of its run: its step fell below ``min_step``, or it used up
    ``max_steps`` tried steps or ``max_wall_s`` of wall-clock time (:func:`damperlab.simulate`). ``str(err)``
    names the set, the time reached and what to try; ``t_reached`` is that time [s]."""

    def __init__(self, message: str, *, t_reached: float) -> None:
        super().__init__(message)
        self.t_reached = t_reached


class DamperlabWarning(UserWarning):
    """The root of damperlab's warnings: a result that is computed but deserves a look."""


class CavitationWarning(DamperlabWarning):
    """A chamber pressure reached the vapour limit p_min and was held there (mass not conserved meanwhile)."""


class OverPressureWarning(DamperlabWarning):
    """A chamber pressure exceeded p_max, the damper's rating and the loss correlations' fitted range."""


class ShimLiftWarning(DamperlabWarning):
    """A shim stack lifted beyond its bottom shim's thickness, where the linear plate theory (Appendix B) stops."""


class ShimContactWarning(DamperlabWarning):
    """The linear stack solution has a negative (pulling) contact force between two shims."""


class DischargeCoefficientWarning(DamperlabWarning):
    """A passage's effective discharge coefficient exceeded 1: the loss law is a fit outside hydraulics."""


class IntegrationWarning(DamperlabWarning):
    """The integration error shows: the oil mass, which the equations conserve, drifted over the run (the step
    is too coarse for this damper, e.g. a wide-open bleed between the compressible chambers makes it stiff)."""


class UnsteadyRunWarning(DamperlabWarning):
    """A run that should be steady is not: a fit's plateau whose model quantity varies, a start-up transient."""


class LimitWarning(DamperlabWarning):
    """A physical limit outside the model was passed: the stroke ends, the load cell's range, tyre lift-off."""


class MeasurementWarning(DamperlabWarning):
    """A record that reads but looks suspicious: clipped force, position beyond the stroke, a noisy residual."""


class FitWarning(DamperlabWarning):
    """A fitted coefficient on its bound, or a run of the wrong kind for its stage."""


class TemperatureWarning(DamperlabWarning):
    """An oil temperature beyond the range of the oil model: ASTM D341's Walther equation, with which the viscosity
    follows the temperature, holds down to 2 mm^2/s (damperlab.physics.temperature.oil_temperature_range)."""


class GeometryWarning(DamperlabWarning):
    """A value given explicitly contradicts the part it follows from (a valve diameter D_v against the face
    shim of its stack): the given value is used, and both are named."""


def warn(message: str, category: type[DamperlabWarning] = DamperlabWarning, *, stacklevel: int = 2) -> str:
    """``warnings.warn(message, category)``, naming the caller *stacklevel* frames up from the function that calls
    this (2: that function's caller); returns *message*, so that the result can keep it:
    ``found.append(warn(text, CavitationWarning))``."""
    _warnings.warn(message, category, stacklevel=stacklevel + 1)
    return message


def warn_all(found: Iterable[tuple[type[DamperlabWarning], str]], *, stacklevel: int = 2) -> tuple[str, ...]:
    """:func:`warn` every (category, message) of *found* (same *stacklevel*); returns the messages, for the
    result's ``warnings``."""
    out = []
    for cat, msg in found:
        _warnings.warn(msg, cat, stacklevel=stacklevel + 1)
        out.append(msg)
    return tuple(out)
