"""The integration error is said, not hidden (IntegrationWarning), and the stiff mode of an open bleed is
integrated stably: the oil mass, which (4.7)-(4.10) conserve, drifts only by the step's error, so its drift
over a run measures that error.

With the bleed far open (n_c = 40..43 clicks from closed) the bounded baseline's chambers exchange oil through
a small resistance: at rest the right-hand side has an eigenvalue of -1.4e5 .. -5e5 1/s, so RK4 at the thesis'
1e-4 s (Section 5.1) is beyond its stability limit near every velocity reversal. Before the RK4 kernel took
substeps there, that run lost 1.4e-2 of its oil in two 0.25 Hz cycles at 16 bar and its force at 0.1 Hz was
6 % NRMS off.
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from damperlab import IntegrationWarning, Sine, load_damper, simulate
from damperlab.solve.simulation import MASS_DRIFT_WARN


def _run(params, dt, freq=0.25, amplitude=None, cycles=2.0, out_dt=4e-3):
    with warnings.catch_warnings(record=True) as raised:
        warnings.simplefilter("always")
        res = simulate(params, Sine(freq, amplitude or params.x_max / 2, cycles=cycles), dt=dt, out_dt=out_dt)
    return res, [w for w in raised if issubclass(w.category, IntegrationWarning)]


def test_a_coarse_step_says_so_and_the_drift_falls_as_h_to_the_fourth():
    stiff = load_damper("tfx-baseline").replace(n_c=40, p_gas0="16 bar")
    # 3 ms: since the substeps keep |lambda h| within STIFF_LH = 2.0 (issue 23; 2.5 before), 2 ms drifts only
    # 4.2e-3 (1.3e-2 before); 3 ms drifts 2.6e-2 (measured)
    coarse, said = _run(stiff, 3e-3)
    assert abs(coarse.mass_drift_rel) > 5 * MASS_DRIFT_WARN
    assert len(said) == 1 and "oil mass changed by" in str(said[0].message) and "--dt 0.00075" in str(said[0].message)
    assert any("integration:" in w for w in coarse.warnings)          # kept on the result too
    drifts = [_run(stiff, dt)[0].mass_drift_rel for dt in (1e-3, 5e-4, 2.5e-4)]
    # fourth order: 16 per halving; measured 31 and 17.5 (pre-asymptotic at the coarser pair; 23.6 and 18.2 with
    # STIFF_LH = 2.0): 10..40 holds
    # it and fails a second-order (4) or a non-convergent (1) drift
    assert 10 < drifts[0] / drifts[1] < 40 and 10 < drifts[1] / drifts[2] < 40


def test_the_open_bleed_at_the_default_step_is_integrated_stably():
    # the stages' own stiffness estimate makes the kernel substep near the reversals: the mass is kept and
    # the force is a fine step's (reference h = 2.5e-6 s, where the 2.5e-5 s run is 5e-9 of the span away)
    for pg, nrms_bar in (("10 bar", 1e-3), ("16 bar", 3e-3)):
        p = load_damper("tfx-baseline").replace(n_c=43, p_gas0=pg)
        got, said = _run(p, None, freq=0.1, amplitude=0.035, cycles=1.0, out_dt=1e-3)
        ref, _ = _run(p, 2.5e-6, freq=0.1, amplitude=0.035, cycles=1.0, out_dt=1e-3)
        span = float(np.ptp(ref.F))
        nrms = float(np.sqrt(np.mean((got.F - ref.F) ** 2)) / span)
        # measured NRMS 9.8e-5 (10 bar) and 4.5e-4 (16 bar; its largest error 1 N at 1 mm/s); the unstable
        # step gave 6.4e-2 and 2.2e-1
        assert nrms <= nrms_bar, (pg, nrms)
        assert abs(got.mass_drift_rel) < 1e-5 and not said              # measured 1.2e-8, 4.3e-7


@pytest.mark.parametrize("name", ["tfx-baseline", "tfx-modified", "tfx-baseline-thesis"])
def test_the_bundled_sets_at_their_settings_do_not_warn(name):
    res, said = _run(load_damper(name), 1e-4)
    assert not said and abs(res.mass_drift_rel) < 1e-8                # measured 1e-14 .. 4e-9
