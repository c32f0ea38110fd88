"""damperlab: physical modelling, rig data and ride simulation of mono-tube hydraulic dampers.

The Python API under the ``damperlab`` command line::

    import damperlab as dl
    p = dl.load_damper("tfx-baseline", {"n_c": 20})
    res = dl.simulate(p, dl.Sine(1.0, 0.039, cycles=2))
"""
from . import _numba_env  # noqa: F401  (first: numba's cache must work before any kernel compiles)
from ._version import __version__
from .errors import (
    CavitationWarning,
    DamperlabError,
    DamperlabWarning,
    DischargeCoefficientWarning,
    FitWarning,
    LimitWarning,
    MeasurementWarning,
    OverPressureWarning,
    ShimContactWarning,
    ShimLiftWarning,
    UnsteadyRunWarning,
)
from .excitation import Sine, Step, Trajectory, Triangle
from .params import list_dampers, load_damper
from .solve import SimResult, simulate

__all__ = ["DamperlabError", "Sine", "Step", "Trajectory", "Triangle", "list_dampers", "load_damper",
           "SimResult", "simulate", "__version__"]
__all__ += ["DamperlabWarning", "CavitationWarning", "OverPressureWarning", "ShimLiftWarning", "ShimContactWarning",
            "DischargeCoefficientWarning", "UnsteadyRunWarning", "LimitWarning", "MeasurementWarning", "FitWarning"]
