"""Compiled time integrators for any damper model (Section 5.1, Section 7.2).

:func:`solver_kernels` returns, for a :class:`~damperlab.models.base.DamperModel`, the module of its
kernels generated from ``solver_kernels.tmpl`` (see :mod:`.codegen`):

- ``rk4_kernel``: the thesis' fixed-step fourth-order Runge-Kutta (Heath), h = 1e-4 s by default
  for the thesis' damper (Section 5.1; a model declares its own step, ``model.dt``);
- ``rosenbrock_kernel``: the variable-step stiff solver Section 7.2 recommends: the L-stable
  Rosenbrock-W pair of order 2(3) by Shampine and Reichelt (MATLAB's ode23s), with a finite-difference
  Jacobian and dense output onto the output grid (a cubic Hermite, on stiff steps the pair's own continuous
  extension); ``rosenbrock_steps`` takes the same run in
  slices (``new_run`` holds its bookkeeping), so that :func:`~damperlab.solve.simulate` can hold it to a
  wall-clock budget as well as to its smallest step and its step budget.

Both call the model's compiled ``rhs``, ``record`` and ``clamp`` and evaluate the excitation in compiled
code, so no Python runs per step. Both hold a state the model clamps (a chamber pressure below p_min:
cavitation) and count it. Every kernel takes its RK4 steps through the one stage of :data:`.codegen.RK4_STAGE`.
"""
from __future__ import annotations

from types import ModuleType

from ..models import DamperModel
from . import codegen

# status codes returned by the kernels
OK, NONFINITE, TOO_MANY_STEPS, STEP_TOO_SMALL = 0, 1, 2, 3
#: the kernel templates of this package, beside this module (rendered per model by :func:`.codegen.render`)
TEMPLATES = ("solver_kernels.tmpl", "batch_kernels.tmpl")


def solver_kernels(model: DamperModel) -> ModuleType:
    """The compiled solver kernels of *model* (generated once, cached on disk by numba).

    Parameters
    ----------
    model : DamperModel
        The damper model.
    """
    return codegen.build("solver", codegen.template(__file__, "solver_kernels.tmpl"), model)


def batch_kernels(model: DamperModel) -> ModuleType:
    """The compiled batch kernels over variants of *model* (``batch_kernels.tmpl``: numba prange over jobs).

    Parameters
    ----------
    model : DamperModel
        The damper model.
    """
    solver = solver_kernels(model)       # loaded first: the batch kernels call its rk4_substeps
    return codegen.build("batch", codegen.template(__file__, "batch_kernels.tmpl"), model,
                         SOLVER_MODULE=solver.__name__)
