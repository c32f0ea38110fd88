"""Compiled time integrators for any damper model (Section 5.1, Section 7.2).

:func:`solver_kernels` returns, for a :class:`~damperlab.models.base.DamperModel`, the module of its
kernels generated from ``solver_kernels.tmpl`` (see :mod:`.codegen`):

- ``rk4_kernel``: the thesis' fixed-step fourth-order Runge-Kutta (Heath), h = 1e-4 s by default
  for the thesis' damper (Section 5.1; a model declares its own step, ``model.dt``);
- ``rosenbrock_kernel``: the variable-step stiff solver Section 7.2 recommends: the L-stable
  Rosenbrock-W pair of order 2(3) by Shampine and Reichelt (MATLAB's ode23s), with a finite-difference
  Jacobian and cubic Hermite dense output onto the output grid; ``rosenbrock_steps`` takes the same run in
  slices (``new_run`` holds its bookkeeping), so that :func:`~damperlab.solve.simulate` can hold it to a
  wall-clock budget as well as to its smallest step and its step budget.

Both call the model's compiled ``rhs``, ``record`` and ``clamp`` and evaluate the excitation in compiled
code, so no Python runs per step. Both hold a state the model clamps (a chamber pressure below p_min:
cavitation) and count it.
"""
from __future__ import annotations

from types import ModuleType

from . import codegen

# status codes returned by the kernels
OK, NONFINITE, TOO_MANY_STEPS, STEP_TOO_SMALL = 0, 1, 2, 3


def solver_kernels(model) -> ModuleType:
    """The compiled solver kernels of *model* (generated once, cached on disk by numba)."""
    return codegen.build("solver", _template("solver_kernels.tmpl", model), model.n_states, model.module)


def _template(name: str, model) -> str:
    """A kernel template with the model's stiffness weights (1 / state_scale per state, solver_kernels.tmpl)."""
    weights = tuple(1.0 / float(s) for s in model.state_scale)
    return codegen.template(__file__, name).replace("STIFF_WEIGHTS", repr(weights))


def __getattr__(name: str):
    # the emulsion mono-tube's record columns, for code written before the model interface
    if name in ("COLUMNS", "NCOL"):
        from ..models.monotube_emulsion import COLUMNS
        return COLUMNS if name == "COLUMNS" else len(COLUMNS)
    raise AttributeError(name)


def batch_kernels(model) -> ModuleType:
    """The compiled batch kernels over variants of *model* (``batch_kernels.tmpl``: numba prange over jobs)."""
    solver = solver_kernels(model)       # loaded first: the batch kernels call its rk4_substeps
    text = _template("batch_kernels.tmpl", model).replace("SOLVER_MODULE", solver.__name__)
    return codegen.build("batch", text, model.n_states, model.module)
