"""Solving the damper ODE of any damper model.

:func:`simulate` (in :mod:`.simulation`) chooses a compiled solver (:mod:`.kernels`, generated per damper
model by :mod:`.codegen`) and returns a :class:`SimResult` (:mod:`.result`); :mod:`.thermal` adds the
lumped temperature of long runs.
"""
from .result import SimResult
from .simulation import (
    DEFAULT_ATOL,
    DEFAULT_DT,
    DEFAULT_RTOL,
    MAX_OUTPUT_ROWS,
    MIN_STEPS_PER_PERIOD,
    SOLVERS,
    SolverInfo,
    default_dt,
    mass_drift,
    settings_text,
    simulate,
    zeta_option,
)
from .simulation import command_hint as command_hint  # the refusals' hints, for the CLI's messages and their tests

__all__ = ["simulate", "SimResult", "SOLVERS", "SolverInfo", "settings_text", "zeta_option", "mass_drift", "default_dt",
           "DEFAULT_DT", "DEFAULT_RTOL", "DEFAULT_ATOL", "MIN_STEPS_PER_PERIOD", "MAX_OUTPUT_ROWS"]
