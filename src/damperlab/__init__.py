"""damperlab: physical modelling, rig data and ride simulation of mono-tube hydraulic dampers.

The Python API under the ``damperlab`` command line::

    import damperlab as dl
    p = dl.load_damper("tfx-baseline", {"n_c": 20})
    res = dl.simulate(p, dl.Sine(1.0, 0.039, cycles=2))

The names below are imported on first use (PEP 562), so ``import damperlab`` and the command line's
``--help``, ``--version`` and ``params list`` load neither numba nor scipy.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from . import _numba_env  # noqa: F401  (first: numba's cache must work before any kernel compiles)
from ._lazy import lazy_attributes
from ._version import __version__
from .caches import clear_caches
from .errors import (
    CavitationWarning,
    DamperlabError,
    DamperlabWarning,
    DischargeCoefficientWarning,
    FitWarning,
    IntegrationWarning,
    LimitWarning,
    MeasurementWarning,
    OverPressureWarning,
    ShimContactWarning,
    ShimLiftWarning,
    TemperatureWarning,
    UnsteadyRunWarning,
)

#: public name -> the module that defines it (imported when the name is first used)
_LAZY = {
    "Sine": "excitation", "Step": "excitation", "Trajectory": "excitation", "Triangle": "excitation",
    "list_dampers": "params", "load_damper": "params", "DamperParams": "params",
    "SimResult": "solve", "simulate": "solve",
}

if TYPE_CHECKING:
    from .excitation import Sine, Step, Trajectory, Triangle
    from .params import DamperParams as DamperParams  # noqa: F401  (damperlab.DamperParams, not in __all__)
    from .params import list_dampers, load_damper
    from .solve import SimResult, simulate


# a set's k_s from its shim stacks needs the plate mechanics (Appendix B), which register themselves with the
# loader when imported (params sits below physics and cannot import them): damperlab.load_damper loads them first
__getattr__, __dir__ = lazy_attributes(__name__, globals(), _LAZY, first={"load_damper": ".physics.shimstack"})


# DamperParams is reachable as damperlab.DamperParams (for annotations) but is built by load_damper, not exported
__all__ = ["DamperlabError", "clear_caches", "Sine", "Step", "Trajectory", "Triangle", "list_dampers",
           "load_damper", "SimResult", "simulate", "__version__"]
__all__ += ["DamperlabWarning", "CavitationWarning", "OverPressureWarning", "ShimLiftWarning", "ShimContactWarning",
            "DischargeCoefficientWarning", "IntegrationWarning", "UnsteadyRunWarning", "LimitWarning", "MeasurementWarning",
            "FitWarning", "TemperatureWarning"]
