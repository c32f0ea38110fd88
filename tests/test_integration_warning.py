"""The integration error is said, not hidden (IntegrationWarning): the oil mass, which (4.7)-(4.10) conserve,
drifts only by the step's error, so its drift over a run measures that error.

With the bleed nearly closed (n_c = 40) and 16 bar, the bounded baseline's preloaded valves make the chambers
stiff enough that the thesis' RK4 step of 1e-4 s (Section 5.1) loses 1.3e-3 of the mass in two 1 Hz cycles;
the drift falls with the fourth power of the step, as RK4's error does, and the bundled setting does not
warn."""
from __future__ import annotations

import warnings

import pytest

from damperlab import IntegrationWarning, Sine, load_damper, simulate
from damperlab.solve.simulation import MASS_DRIFT_WARN


def _run(params, dt):
    with warnings.catch_warnings(record=True) as raised:
        warnings.simplefilter("always")
        res = simulate(params, Sine(1.0, params.x_max / 2, cycles=2.0), dt=dt, out_dt=1e-3)
    return res, [w for w in raised if issubclass(w.category, IntegrationWarning)]


def test_a_coarse_step_on_a_stiff_setting_says_so_and_the_drift_falls_as_h_to_the_fourth():
    stiff = load_damper("tfx-baseline").replace(n_c=40, p_gas0="16 bar")
    coarse, said = _run(stiff, 1e-4)
    assert abs(coarse.mass_drift_rel) > 10 * MASS_DRIFT_WARN          # measured 1.3e-3
    assert len(said) == 1 and "oil mass changed by" in str(said[0].message) and "--dt 2.5e-05" in str(said[0].message)
    assert any("integration:" in w for w in coarse.warnings)          # kept on the result too
    half, _ = _run(stiff, 5e-5)
    quarter, said_q = _run(stiff, 2.5e-5)
    # fourth order: 16 per halving; measured 16.4 and 17.7 (the higher-order terms): 10..30 holds it and
    # fails a second-order (4) or a non-convergent (1) drift
    assert 10 < coarse.mass_drift_rel / half.mass_drift_rel < 30
    assert 10 < half.mass_drift_rel / quarter.mass_drift_rel < 30
    assert not said_q                                                  # 5e-6 of the mass: below the bar


@pytest.mark.parametrize("name", ["tfx-baseline", "tfx-modified", "tfx-baseline-thesis"])
def test_the_bundled_sets_at_their_settings_do_not_warn(name):
    res, said = _run(load_damper(name), 1e-4)
    assert not said and abs(res.mass_drift_rel) < 1e-8                # measured 1e-14 .. 4e-9
