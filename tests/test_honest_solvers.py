"""Issue 27, solvers that finish (finding 11, section 6) and the last API answers of section 10.

- The adaptive solver stalled for good on ifp-representative at n_c = 0 under a 1 m/s sine: with the rebound
  chamber held at its cavitation limit, a step within the tolerance that took the pressure below 0 was retried at
  the length the error factor gave, 0.9 err^(-1/3) h, whose error is again 0.9^3 of the tolerance: the same step,
  forever, and never counted against the step budget. It now finishes; its budgets (min_step, max_steps,
  max_wall_s) stop it with one line where it would not.
- Every bundled set at the extremes of its adjusters, at 1 m/s, with both solvers, finishes inside its budget.
- numpy scalars are numbers; energy_per_cycle of a step is None, as the CLI says; wrong arguments are named.
- ``ride --damper linear:1e30`` is refused; the physical damper rides the class E road at 80 km/h through its
  stiffness (substeps) and, since the half bike has its top-out and bump stops, within a few mm of its stroke
  (more in tests/test_honest_stops.py); where a ride leaves the model's stroke it says so instead of blaming the
  road.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest

import damperlab
from damperlab.cli import main
from damperlab.errors import ArgumentTypeError, DamperlabError, DamperlabWarning, SolverBudgetError
from damperlab.excitation import Sine, Step, Trajectory
from damperlab.models import model_of
from damperlab.params import list_dampers, load_damper
from damperlab.params.schemas import schema_for
from damperlab.solve import simulate
from damperlab.vehicle.dampers import D_S_MAX, damper_from_spec
from damperlab.vehicle.halfbike import HalfBike
from damperlab.vehicle.integrators import stop_penetration
from damperlab.params.vehicle import load_vehicle
from damperlab.vehicle.ride import ride
from damperlab.vehicle.roads import IsoRoad, SpeedBump

# the case: 4.08 Hz at 39 mm amplitude is 2 pi f A = 1.0 m/s peak, one cycle (0.245 s of motion)
STALL = ("ifp-representative", {"n_c": 0}, Sine(4.08, 0.039, cycles=1))

_STALL_SCRIPT = """
import warnings
warnings.simplefilter("ignore", Warning)
from damperlab import Sine, load_damper, simulate
res = simulate(load_damper("ifp-representative", {"n_c": 0}), Sine(4.08, 0.039, cycles=1), solver="rosenbrock")
print(res.steps, res.t[-1])
"""


def _quiet_simulate(*args, **kwargs):
    """simulate() with damperlab's warnings (cavitation at n_c = 0, over-pressure at 1 m/s) let through: what is
    tested here is that the run ends, not what it finds."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DamperlabWarning)
        return simulate(*args, **kwargs)


def test_the_stalling_adaptive_run_finishes_in_a_fresh_process():
    # in its own process under a wall-clock limit, so that the old code's endless loop fails this test instead of
    # hanging the suite; 240 s holds the imports and a first compile of the kernels on a loaded 2-core machine (the
    # run itself takes 5.5e3 steps, 0.09 s, once compiled; the old code ran past 600 s)
    try:
        done = subprocess.run([sys.executable, "-c", _STALL_SCRIPT], capture_output=True, text=True, timeout=240)
    except subprocess.TimeoutExpired:
        pytest.fail("simulate(ifp-representative, n_c = 0, 1 m/s sine, rosenbrock) did not end within 240 s")
    assert done.returncode == 0, done.stderr[-2000:]
    steps, t_end = done.stdout.split()
    assert float(t_end) == pytest.approx(1 / 4.08, abs=1e-4)      # to the end of the run (out_dt 1e-4 s)


def test_the_stalling_case_agrees_with_rk4():
    name, over, exc = STALL
    p = load_damper(name, over)
    ada = _quiet_simulate(p, exc, solver="rosenbrock", max_wall_s=30.0)
    fix = _quiet_simulate(p, exc, solver="rk4")
    span = fix.F.max() - fix.F.min()
    # both reach the end; the peak forces agree within the adaptive solver's rtol = 1e-3 of the force range
    # (measured 8e-5: -4001.5 / 53652.9 N against RK4's -4002.4 / 53649.6 N)
    assert ada.t[-1] == pytest.approx(fix.t[-1], abs=1e-4)
    assert abs(ada.F.max() - fix.F.max()) < 1e-3 * span and abs(ada.F.min() - fix.F.min()) < 1e-3 * span
    # the held chamber costs no tiny steps: halving the retries alone, without letting a held state end the step
    # below 0 for the clamp, took 2.5e5 steps (measured), against 5.5e3 now; a tenth of that count bounds it
    assert ada.steps < 25_000


@pytest.mark.parametrize("budget, needle", [
    (dict(max_steps=50), "max_steps = 50"),
    (dict(min_step=1e-3), "min_step = 0.001 s"),
])
def test_a_budget_stops_the_adaptive_solver_with_one_line_naming_the_set_time_and_remedy(budget, needle):
    name, over, exc = STALL
    p = load_damper(name, over)
    with pytest.raises(SolverBudgetError) as info:
        _quiet_simulate(p, exc, solver="rosenbrock", **budget)
    msg = str(info.value)
    assert "\n" not in msg and needle in msg
    assert msg.startswith("ifp-representative (n_c = 0") and "solver='rk4'" in msg and "rtol" in msg
    t = info.value.t_reached
    assert 0.0 <= t < exc.duration and f"t = {t:.5g} s" in msg


def test_the_wall_clock_budget_stops_a_run_and_the_cli_says_what_to_try(capsys, monkeypatch):
    name, over, exc = STALL
    p = load_damper(name, over)
    # a run of 20 cycles takes more than one slice of 20,000 steps (1.1e5 steps), so the clock is looked at
    with pytest.raises(SolverBudgetError, match=r"wall-clock budget max_wall_s = 1e-06 s"):
        _quiet_simulate(p, Sine(4.08, 0.039, cycles=20), solver="rosenbrock", max_wall_s=1e-6)
    # the CLI's hint names its own options (the command takes simulate()'s default budgets: one made small here)
    monkeypatch.setitem(simulate.__kwdefaults__, "max_steps", 50)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DamperlabWarning)
        code = main(["simulate", "--damper", "ifp-representative", "--set", "n_c=0", "--sine", "4.08", "--amplitude",
                     "0.039", "--cycles", "1", "--solver", "rosenbrock"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--solver rk4" in err and "ifp-representative" in err


@pytest.mark.parametrize("kwargs, needle", [(dict(min_step=-1.0), "min_step"), (dict(max_steps=1.5), "max_steps"),
                                            (dict(max_wall_s=float("nan")), "max_wall_s"),
                                            (dict(max_steps="many"), "max_steps")])
def test_wrong_budgets_are_named(kwargs, needle):
    p = load_damper("tfx-baseline")
    with pytest.raises(DamperlabError, match=needle):
        simulate(p, Sine(5.0, 0.01, cycles=1), solver="rosenbrock", **kwargs)


def _adjuster_extremes(p):
    """(key, value) at the low and high end of every adjuster of *p*'s type (the schema's bounds)."""
    keys = schema_for(p.type).by_name
    out = []
    for k in model_of(p).settings:
        lo, hi = keys[k].lo, keys[k].hi
        assert lo is not None and hi is not None, f"{p.name}: adjuster {k} without bounds"
        out += [(k, lo), (k, hi)]
    return out


CASES = [(name, key, value) for name in list_dampers() for key, value in _adjuster_extremes(load_damper(name))]
#: wall-clock budget of one run here [s]: the slowest measured 1.2 s (RK4, remote reservoir fully open) on a
#: loaded 2-core machine, the kernels compiled before the clock starts
RUN_BUDGET_S = 20.0


@pytest.mark.parametrize("solver", ["rk4", "rosenbrock"])
@pytest.mark.parametrize("name, key, value", CASES, ids=[f"{n}-{k}={v:g}" for n, k, v in CASES])
def test_every_bundled_set_at_every_adjuster_extreme_finishes_at_1_mps(name, key, value, solver):
    p = load_damper(name, {key: value})
    amp = min(0.039, 0.45 * p.x_max)             # inside the stroke
    freq = 1.0 / (2 * math.pi * amp)             # 1 m/s peak
    exc = Sine(freq, amp, cycles=1)              # from rest through both strokes at their peak speed
    t0 = time.perf_counter()
    try:
        res = _quiet_simulate(p, exc, solver=solver, max_wall_s=RUN_BUDGET_S)
    except DamperlabError as err:                # a refusal in one line is an answer, not a stall
        assert "\n" not in str(err)
        assert not isinstance(err, SolverBudgetError), str(err)
        return
    assert res.t[-1] == pytest.approx(exc.duration, rel=1e-3)
    assert res.solve_time_s < RUN_BUDGET_S and time.perf_counter() - t0 < RUN_BUDGET_S + 60.0   # 60 s: a compile


def test_numpy_scalars_are_numbers():
    p = load_damper("tfx-baseline")
    exc = Sine(5.0, 0.01, cycles=1)
    res = simulate(p, exc, dt=np.float32(1e-4), out_dt=np.float32(2e-4))
    assert res.dt == float(np.float32(1e-4))
    ref = simulate(p, exc, dt=float(np.float32(1e-4)), out_dt=float(np.float32(2e-4)))
    assert np.array_equal(res.data, ref.data)
    res = simulate(p, Sine(np.float32(5.0), np.float64(0.01), cycles=np.int64(1)), dt=np.int64(1) * 1e-4)
    assert res.t[-1] == pytest.approx(0.2)
    with pytest.raises(ArgumentTypeError, match="dt"):
        simulate(p, exc, dt=np.bool_(True))


def test_energy_per_cycle_of_a_step_is_none_as_the_cli_says(capsys):
    p = load_damper("tfx-baseline")
    res = simulate(p, Step(0.01, duration=0.05))
    assert res.energy_per_cycle() is None and res.summary()["energy_per_cycle_J"] is None
    assert main(["simulate", "--damper", "tfx-baseline", "--step", "0.01", "--duration", "0.05", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["energy_per_cycle_J"] is None
    # a sine still has one (a damper dissipates: > 0)
    assert simulate(p, Sine(5.0, 0.01, cycles=1)).energy_per_cycle() > 0


def test_from_csv_none_and_a_list_solver_are_named():
    with pytest.raises(ArgumentTypeError, match=r"Trajectory.from_csv: path = None must be a name or a path"):
        Trajectory.from_csv(None)
    p = load_damper("tfx-baseline")
    with pytest.raises(ArgumentTypeError, match=r"simulate: solver = \['rk4'\] must be a string"):
        damperlab.simulate(p, Sine(5.0, 0.01, cycles=1), solver=["rk4"])


def test_an_absurd_linear_damper_is_refused_naming_it_and_the_range(capsys):
    with pytest.raises(DamperlabError, match=r"d_s = 1e\+30 N\*s/m is no damper: a plausible one lies within 0\.\.200000"):
        damper_from_spec("linear:1e30")
    code = main(["ride", "--road", "B", "--speed", "50", "--damper", "linear:1e30", "--length", "100"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "1e+30" in err and "road" not in err
    damper_from_spec(f"linear:{D_S_MAX:g}")      # the end of the range is taken


BIKE = HalfBike(load_vehicle("bmw-r1200gs-adventure"))


LENGTH_E = 400.0        # m: 18 s at 80 km/h, well past every old divergence (1.73, 6.76, 6.89 and 7.7 s)


@pytest.mark.parametrize("coupling", ["subcycled", "single"])
@pytest.mark.parametrize("overrides", [{}, {"p_gas0": "1.2 bar"}], ids=["10bar", "1.2bar"])
def test_the_physical_damper_rides_the_class_e_road_at_80_kmh(overrides, coupling):
    # Both old divergences (6.76 s; 1.73 s at 1.2 bar) were RK4 beyond its stability limit in the damper's
    # substeps where it topped out; with the substeps the damper went on to more than 10 mm beyond full extension,
    # where the rebound chamber A_r x + V_r_dead is empty, and the ride diverged at 7.7 s (6.89 s at 1.2 bar), or
    # not, as rounding fell (chaotic past top-out). The half bike's end stops now hold it within a few mm of the
    # stroke's ends: the ride finishes, with a stroke warning that says the stops were hit.
    d = damper_from_spec("physical:tfx-baseline", overrides)
    with warnings.catch_warnings(record=True) as caught:     # stroke, tyre lift-off, cavitation: said, not errors
        warnings.simplefilter("always", DamperlabWarning)
        res = ride(BIKE, IsoRoad("E", LENGTH_E, seed=0), 80 / 3.6, d, coupling=coupling)
    assert res.data[-1, 0] == pytest.approx(LENGTH_E / (80 / 3.6), abs=2e-3)
    assert np.isfinite(res.data).all()
    assert any("stroke exceeded" in str(w.message) and "end stops were hit" in str(w.message) for w in caught)
    # the stops' spring takes the wheel-to-frame kinetic energy at the ride's fastest damper rate in at most d_bound
    # (derived in tests/test_honest_stops.py; measured 62-79 % of it), which lies inside the physical model: the
    # rebound chamber A_r x + V_r_dead, empty at -10.3 mm, keeps a part of its volume
    p = d.params
    x_empty = -p.V_r_dead / (math.pi / 4 * (p.D_c ** 2 - p.D_rod ** 2))
    d_bound = stop_penetration(0.5 * BIKE.stop_mass() * float(np.abs(res.v).max()) ** 2, BIKE.constants())
    assert max(-res.x.min(), res.x.max() - d.x_max) < d_bound < -x_empty


def test_a_ride_beyond_the_stroke_says_so_instead_of_blaming_the_road():
    # No class E ride at 80 km/h leaves the model any more (test above). A forced case: a 300 mm bump at 80 km/h
    # throws the wheel up and lets it fall; at 1.2 bar, without the stops (k_stop = 0, the thesis' model) the damper
    # extends to -15 mm, past -10.3 mm where the rebound chamber is empty (15 cm3 over 1461 mm2), at 1.07 s; with
    # stops 100 times softer than the default ones it still does (-17 mm): both are refused, saying why. With the
    # default stops the same bump is ridden (-4.4 mm).
    d = damper_from_spec("physical:tfx-baseline", {"p_gas0": "1.2 bar"})
    bump = SpeedBump(0.3, 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DamperlabWarning)
        for k_stop, needle in ((0.0, r"no top-out or bump stop \(k_stop = 0"),
                               (2e5, r"through its end stops \(k_stop = 200 N/mm")):
            bike = HalfBike(load_vehicle("bmw-r1200gs-adventure", {"k_stop": k_stop}))
            with pytest.raises(DamperlabError, match=r"more than 10\.3 mm beyond full extension.*the damper left its "
                                                      r"stroke there.*" + needle) as err:
                ride(bike, bump, 80 / 3.6, d)
            assert "road excites" not in str(err.value)
        assert ride(BIKE, bump, 80 / 3.6, d).x.min() > -6e-3
