"""The adaptive solver at its default tolerances against RK4 at h = 1e-5 s (issue 23, 9): the worst cases of
benchmarks/check_rosenbrock.py, which runs every bundled set at both ends of every adjuster."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from damperlab import load_damper
from damperlab.errors import DamperlabWarning
from damperlab.excitation import Sine
from damperlab.solve import simulate


def _both(name, n_c, exc):
    p = load_damper(name, {"n_c": n_c})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DamperlabWarning)     # cavitation and shim lift are not the subject
        ref = simulate(p, exc(p), dt=1e-5, out_dt=1e-4)
        ada = simulate(p, exc(p), solver="rosenbrock", out_dt=1e-4)
    diff = np.interp(ref.t, ada.t, ada.F) - ref.F              # the two grids may differ by their last row
    return float(np.sqrt(np.mean(diff ** 2)) / (ref.F.max() - ref.F.min())), float(np.max(np.abs(diff)))


def full_stroke_1hz(p):
    return Sine(1.0, p.x_max / 2, cycles=1)


@pytest.mark.parametrize("name", ["tfx-baseline", "tfx-modified"])
def test_the_open_bleed_stays_on_rk4_between_the_steps(name):
    # the open bleed (n_c = 43) is a stiff mode near each reversal that the adaptive steps cross in a few ms: the
    # rows between them came from a cubic Hermite through f, which overshot there (issue 23: tfx-baseline 166 N,
    # 5.9e-3 NRMS; tfx-modified 97 N, 3.6e-3). With the pair's own continuous extension on such steps (solver_kernels
    # .tmpl, DENSE) measured 8.7 N / 2.5e-4 and 19.8 N / 3.0e-4: bounds 40 N and 1e-3, the rtol the error control
    # aims at, a fifth of the old errors
    nrms, worst = _both(name, 43, full_stroke_1hz)
    assert nrms < 1e-3 and worst < 40.0


def test_the_worst_set_of_the_table_stays_within_one_percent():
    # the largest NRMS of benchmarks/check_rosenbrock.py: tfx-modified at n_c = 0, two cycles at 1 m/s, whose
    # rebound chamber cavitates; the void's collapse comes 0.1 ms apart (1.28 kN at that edge), 3.9e-3 NRMS
    # (measured); issue 23's bound is 1 %
    nrms, _ = _both("tfx-modified", 0, lambda p: Sine(4.08, 0.039, cycles=2))
    assert nrms < 1e-2
