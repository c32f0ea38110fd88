"""Issue 17, section 4: the Python API names its arguments. A meta-test calls every public function of
``damperlab`` (and SimResult.to_csv, load_vehicle) with a wrong type for each argument in turn and checks the
exception is a TypeError or ValueError whose message names the argument, before any compiled code runs."""
from __future__ import annotations

import inspect
import re

import numpy as np
import pytest

import damperlab
from damperlab.errors import DamperlabError
from damperlab.models.monotube_emulsion import COLUMNS
from damperlab.params.vehicle import load_vehicle


class Wrong:
    """A value of no type any damperlab function takes."""

    def __repr__(self) -> str:
        return "<Wrong>"


def _valid(baseline):
    t = np.linspace(0.0, 1.0, 20)
    return {
        damperlab.Sine: dict(freq=1.0, amplitude=0.01, x_mid=0.039, cycles=1.0),
        damperlab.Triangle: dict(velocity_mps=0.1, amplitude=0.01, x_mid=0.039, cycles=1.0, ramp=0.01),
        damperlab.Step: dict(height=0.01, x0=0.0, ramp=0.005, duration=0.5, t_start=0.01),
        damperlab.Trajectory: dict(t=t, x=0.02 + 0.01 * t, label="traj"),
        damperlab.load_damper: dict(name_or_path="tfx-baseline", overrides={"n_c": 3}),
        damperlab.simulate: dict(params=baseline, excitation=damperlab.Sine(5.0, 0.01, cycles=1), dt=1e-4,
                                 solver="rk4", out_dt=2e-4, zeta=(1.0, 1.0, 1.0, 1.0), zeta_bleed=None, rtol=1e-3,
                                 atol=100.0, constants=None, label="run"),
        damperlab.SimResult: dict(data=np.zeros((3, len(COLUMNS))), damper="d", excitation="e", solver="rk4",
                                  dt=1e-4, steps=3, solve_time_s=0.0, period=0.2, warnings=(), label="l"),
        load_vehicle: dict(name_or_path="bmw-r1200gs-adventure", overrides={"k_s": 150e3}),
    }


PUBLIC = [getattr(damperlab, n) for n in damperlab.__all__ if callable(getattr(damperlab, n))
          and not (isinstance(getattr(damperlab, n), type) and issubclass(getattr(damperlab, n), Exception))]


def _cases():
    for func in [*PUBLIC, load_vehicle]:
        for name in inspect.signature(func).parameters:
            yield func, name


CASES = list(_cases())


def test_every_public_function_is_covered(baseline):
    valid = _valid(baseline)
    missing = [f.__name__ for f in PUBLIC if f not in valid and inspect.signature(f).parameters]
    assert not missing, f"add valid arguments for {missing}"
    for func, kwargs in valid.items():
        func(**kwargs)                          # the valid call works, so each failure below is the wrong argument


@pytest.mark.parametrize("func, name", CASES, ids=[f"{f.__name__}-{n}" for f, n in CASES])
def test_a_wrong_type_is_named(func, name, baseline, monkeypatch):
    import damperlab.solve.simulation as solve_mod
    compiled = []
    import types

    def reached(*a):
        compiled.append(1)
        raise AssertionError("compiled code reached")
    # the kernels are generated per damper model (solve.kernels.solver_kernels): none may be reached
    monkeypatch.setattr(solve_mod, "solver_kernels", lambda model: types.SimpleNamespace(
        rk4_kernel=reached, rosenbrock_kernel=reached))
    kwargs = dict(_valid(baseline)[func])
    kwargs[name] = Wrong()
    with pytest.raises((TypeError, ValueError)) as info:
        func(**kwargs)
    msg = str(info.value)
    assert re.search(rf"(?<![\w.]){re.escape(name)}(?!\w)", msg), f"{func.__name__}({name}=...): {msg!r}"
    assert "\n" not in msg and not compiled


@pytest.mark.parametrize("kwargs, needle", [
    (dict(dt=float("nan")), "dt"), (dict(dt=-1.0), "dt"), (dict(rtol=-1.0), "rtol"), (dict(rtol=float("nan")), "rtol"),
    (dict(rtol=2.0), "rtol"), (dict(atol=0.0), "atol"), (dict(solver="bogus"), "rk4, rosenbrock"),
    (dict(out_dt=0.0), "out_dt"), (dict(zeta=(1.0, 2.0)), "zeta"), (dict(zeta=(1.0, 1.0, -1.0, 1.0)), "zeta[2]"),
    (dict(zeta_bleed="ab"), "zeta_bleed"),
])
def test_wrong_values_of_simulate_are_named(kwargs, needle, baseline):
    with pytest.raises((TypeError, ValueError), match=re.escape(needle)):
        damperlab.simulate(baseline, damperlab.Sine(5.0, 0.01, cycles=1), **kwargs)


@pytest.mark.parametrize("call, needle", [
    (lambda: damperlab.Sine(float("nan"), 0.01), "freq"), (lambda: damperlab.Sine(1.0, -0.01), "amplitude"),
    (lambda: damperlab.Sine("1", 0.01), "freq"), (lambda: damperlab.Sine(True, 0.01), "freq"),
    (lambda: damperlab.Sine(1.0, 0.01, cycles=10 ** 400), "cycles"),
    (lambda: damperlab.Triangle(0.1, 0.01, ramp=-1.0), "ramp"), (lambda: damperlab.Step(0.0), "height"),
    (lambda: damperlab.Trajectory([0, 1, 2, 3], [0.0, 0.1]), "equal length"),
    (lambda: damperlab.Trajectory("abc", [0.0]), "t"), (lambda: damperlab.load_damper(""), "name_or_path"),
    (lambda: damperlab.load_damper(3), "name_or_path"), (lambda: damperlab.load_damper("tfx-baseline", {"n_c": "x"}),
                                                          "n_c"),
    (lambda: damperlab.load_damper("tfx-baseline", {"n_c": 10 ** 400}), "n_c"),
    (lambda: damperlab.load_damper("tfx-baseline", {3: 1}), "overrides"),
    (lambda: damperlab.load_damper("tfx-baseline", {"n_c": [1]}), "n_c"),
])
def test_wrong_values_are_named(call, needle):
    with pytest.raises((TypeError, ValueError)) as info:
        call()
    assert needle in str(info.value) and "\n" not in str(info.value)


def test_type_errors_are_also_damperlab_errors_for_the_cli():
    with pytest.raises(DamperlabError):
        damperlab.Sine("fast", 0.01)
    with pytest.raises(TypeError):
        damperlab.Sine("fast", 0.01)
