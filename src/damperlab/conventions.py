"""The closed sets of options that run through the whole package, as StrEnums.

Each member *is* its string (``Convention.DYNO == "dyno"``), so sets, CLI choices, JSON and TOML keep their
spellings; a function typed with one of these accepts the member or its string and normalises it once with
:func:`choose`, which refuses anything else in one sentence naming the input, the value and the choices.

- :class:`Convention`: the sign of the force in outputs and records (Section 4.1, (4.5): the thesis' force is
  negative in compression; dyno software shows it positive).
- :class:`Direction`: a valve's or a stroke's direction, compression (rod in) or rebound (rod out).
- :class:`Solver`: the integrators of :func:`damperlab.simulate` (Section 5.1 RK4; Section 7.2 Rosenbrock).
- :class:`LossModel`: the piston-valve flow law of a set (``loss_model``): the thesis' fitted correlations
  (3.22)-(3.26), or the orifice-gap law.
- :class:`ExportFormat`: what ``damperlab export`` writes of a set: a TeimOrbit damper property file, an FMI 2.0
  co-simulation FMU or a MATLAB file.

This is a root utility: it imports nothing of damperlab but :mod:`damperlab.errors`.
"""
from __future__ import annotations

import enum
from typing import TypeVar

from .errors import DamperlabError


class Convention(enum.StrEnum):
    """Sign convention of a force: ``thesis`` (compression negative, (4.5)) or ``dyno`` (compression positive)."""
    THESIS = "thesis"
    DYNO = "dyno"


class Direction(enum.StrEnum):
    """Direction of a stroke or a valve: compression (the rod moves in) or rebound (the rod moves out)."""
    COMPRESSION = "compression"
    REBOUND = "rebound"

    @property
    def suffix(self) -> str:
        """The parameter-key suffix of this direction: ``"c"`` or ``"r"`` (``k_s_c``, ``D_v_r``)."""
        return self.value[0]


class Solver(enum.StrEnum):
    """Integrator of :func:`damperlab.simulate`."""
    RK4 = "rk4"
    ROSENBROCK = "rosenbrock"


class LossModel(enum.StrEnum):
    """Piston-valve flow law of a damper set (its ``loss_model`` key)."""
    THESIS_CORRELATIONS = "thesis-correlations"
    ORIFICE_GAP = "orifice-gap"


class ExportFormat(enum.StrEnum):
    """What ``damperlab export`` writes: ``dpr`` (TeimOrbit damper curve), ``fmu`` (FMI 2.0 co-simulation) or
    ``mat`` (the damper curve as MATLAB variables); each is also the file's extension."""
    DPR = "dpr"
    FMU = "fmu"
    MAT = "mat"


E = TypeVar("E", bound=enum.StrEnum)


def choose(kind: type[E], value: object, what: str) -> E:
    """The member of ``kind`` that ``value`` names, or a :class:`~damperlab.errors.DamperlabError`.

    Parameters
    ----------
    kind : type
        The StrEnum, e.g. :class:`Convention`.
    value : object
        A member or its string.
    what : str
        The input's name for the message, e.g. ``"--convention"``.
    """
    if isinstance(value, kind):
        return value
    try:
        return kind(value if isinstance(value, str) else repr(value))
    except ValueError:
        names = ", ".join(m.value for m in kind)
        raise DamperlabError(f"{what} {value!r} is not one of the choices: {names}") from None
