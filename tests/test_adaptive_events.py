"""The adaptive Rosenbrock solver with valve-switching events (issue 14): its accuracy against a fine fixed
step, and the event location (each step that crosses p_r - p_c = 0 is cut to end on the crossing)."""
from __future__ import annotations

import numpy as np
import pytest

from damperlab.excitation import Sine
from damperlab.models import model_of
from damperlab.params import load_damper
from damperlab.solve import simulate
from damperlab.solve.kernels import solver_kernels

# one worker runs this module: its module-scoped fixtures (expensive runs) are then computed once, not once
# on each xdist worker that draws one of its tests
pytestmark = pytest.mark.xdist_group("adaptive_events")

T = 2.0          # two cycles of the 1 Hz full-stroke sine: a start-up and a steady cycle


@pytest.fixture(scope="module")
def case():
    P = load_damper("tfx-baseline")
    exc = Sine(1.0, P.x_max / 2, cycles=T).resolved(P.x_max)
    ref = simulate(P, exc, dt=1e-6, out_dt=1e-5)            # RK4 at h = 1e-6 s: 3e-9 NRMS from exact (README)
    return P, exc, ref


def _kernel(P, exc, rtol, h_max, n_events=64):
    model = model_of(P)
    const = model.constants(P)
    out = np.zeros((int(round(T / 1e-5)) + 1, len(model.columns)))
    ev = np.zeros(1 + 2 * n_events)
    cp = exc.compiled()
    st, rows, acc, rej = solver_kernels(model).rosenbrock_kernel(
        const.array, cp.kind, cp.prm, cp.breaks, cp.coefs, T, 1e-5, rtol, np.array(model.state_atol),
        np.array(model.state_scale), np.array(model.state_positive, dtype=np.bool_), h_max,
        np.array(model.initial_state(const, 0.0)), out, np.array([-1.0, 0.0, 0.0]), 10_000_000, ev)
    assert st == 0 and rows == out.shape[0]
    n = int(ev[0])
    return out, ev[1:1 + 2 * n].reshape(n, 2), acc


def _nrms(F, ref):
    return float(np.sqrt(np.mean((F - ref.F) ** 2)) / (ref.F.max() - ref.F.min()))


def test_the_adaptive_solver_stays_within_its_accuracy_against_a_fine_fixed_step(case):
    P, exc, ref = case
    # simulate()'s defaults (rtol 1e-3, largest step 10 ms): measured 1.8e-4 of the force range; bound 1e-3
    res = simulate(P, exc, solver="rosenbrock", out_dt=1e-5)
    assert _nrms(res.F, ref) < 1e-3
    # the fast setting of bench_adaptive that meets the speed bar (rtol 2e-3, largest step 20 ms): measured
    # 2.5e-3 over 10 s in the benchmark; the bar 5e-3
    out, _, _ = _kernel(P, exc, 2e-3, 2e-2)
    assert _nrms(out[:, model_of(P).columns.index("F_N")], ref) < 5e-3


def test_every_valve_switch_is_located_and_the_step_lands_on_it(case):
    P, exc, ref = case
    cols = model_of(P).columns
    dp = ref.data[:, cols.index("p_r_Pa")] - ref.data[:, cols.index("p_c_Pa")]
    i = np.flatnonzero(np.sign(dp[1:]) * np.sign(dp[:-1]) < 0)        # the reference's sign changes (t > 0)
    t_ref = ref.t[i] - dp[i] * (ref.t[i + 1] - ref.t[i]) / (dp[i + 1] - dp[i])
    out, events, _ = _kernel(P, exc, 1e-3, 1e-2)
    assert len(events) == len(t_ref) >= 3                  # one switch near each reversal after the start
    # located on the solver's own solution, whose dp differs from the reference's by the solver error: at the
    # crossings dp changes by about 1e8 Pa/s and the error is ~1e4 Pa, so the times agree to ~1e-4 s
    # (measured 1e-5 to 1.1e-4 s); bound 3e-4 s
    assert np.abs(events[:, 0] - t_ref).max() < 3e-4
    # the step ends on the root within the step's own error: the landing step is the Hermite root's length, its
    # end misses the root by the local error the tolerance allows, rtol |p| + atol at the static pressure level
    # there (1.2e3 Pa at rtol 1e-3; measured 50 to 1.2e3 Pa, 3e-4 of dp's swing); bound twice that
    assert np.abs(events[:, 1]).max() < 2 * (1e-3 * P.p_gas0 + 100.0)
    # the solver's own output changes sign once per event, next to it (within the landing miss above, divided
    # by dp's rate of change at the switch: measured 6e-6 to 2.1e-5 s)
    g = out[:, cols.index("p_r_Pa")] - out[:, cols.index("p_c_Pa")]
    k = np.flatnonzero(np.sign(g[1:]) * np.sign(g[:-1]) < 0)
    assert len(k) == len(events)
    assert np.abs(out[k, 0] - events[:, 0]).max() < 3e-4
