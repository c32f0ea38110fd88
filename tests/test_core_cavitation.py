"""Mass-conserving cavitation (issue 11): a void opens at the vapour pressure and collapses, mass is kept."""
from __future__ import annotations

import numpy as np
import pytest

from damperlab.excitation import Sine
from damperlab.models import constants_of
from damperlab.models.monotube_emulsion import COL, COLUMNS, mass
from damperlab.models.monotube_emulsion import record as record_row
from damperlab.solve import simulate


@pytest.fixture(scope="module")
def cavitating(baseline):
    # the case: p_gas0 = 3 bar, 2 Hz full stroke. The former clamp grew the mass 4.4 % here and
    # lifted the minimum p_c from 300 to 359 kPa.
    from damperlab import CavitationWarning
    p = baseline.replace(p_gas0=3e5)
    with pytest.warns(CavitationWarning, match="void stood open"):
        return p, simulate(p, Sine(2.0, p.x_max / 2, cycles=3))


def test_mass_is_conserved_through_cavitation(cavitating):
    p, res = cavitating
    assert any("cavitation" in w for w in res.warnings)
    assert res.V_void_r.max() > 1e-6                   # a real void: more than 1 cm3 opened
    m = res.m_mix
    # RK4 at h = 1e-4 s: the void law's modulus is continuous at p_min, so the drift is ~1e-8 (measured
    # 8.9e-9; 1.0e-10 at h = 5e-5 s, the order of a smooth problem); the bound is 1e-6
    assert abs(res.mass_drift_rel) < 1e-6
    assert np.max(np.abs(m - m[0])) / m[0] < 1e-6
    assert np.all(np.isfinite(res.data))


def test_the_void_collapses_and_p_c_does_not_creep(cavitating):
    p, res = cavitating
    void = res.V_void_r
    t = res.t
    # the void opens and collapses once per cycle (it is closed again at the end of each rebound stroke)
    opened = np.flatnonzero(np.diff((void > 0).astype(int)) == 1)
    closed = np.flatnonzero(np.diff((void > 0).astype(int)) == -1)
    assert len(opened) == 3 and len(closed) == 3
    # with mass kept, the compression chamber's minimum stays at the charge pressure cycle after cycle
    # (the clamp raised it to 359 kPa); 1 % = the gas law's variation over a cycle at the same x
    for k in range(3):
        cyc = (t >= 0.5 * k) & (t < 0.5 * (k + 1))
        assert res.p_c[cyc].min() == pytest.approx(3e5, rel=0.01)


def test_force_loss_after_the_reversal(cavitating):
    # the characteristic CVP of a cavitating damper: the rebound chamber, drawn to the vapour pressure
    # in compression (a void opens, and the emulsion's gas expands ~30-fold), must be recompressed after
    # the reversal before it builds pressure, so the rebound force builds up late: at the same speed early
    # in the rebound stroke it is far below the force late in it (measured: -0.6 kN against +6.5 kN)
    p, res = cavitating
    cyc = res.last_cycle()
    v, F, void = cyc.v, cyc.F, cyc.V_void_r
    reb = v < 0
    assert void[v > 0].max() > 0                       # the void opened in the compression stroke before
    # force at |v| = 0.3 m/s accelerating (void still open) vs decelerating (void gone)
    acc = reb & (np.gradient(np.abs(v), cyc.t) > 0) & (np.abs(np.abs(v) - 0.3) < 0.02)
    dec = reb & (np.gradient(np.abs(v), cyc.t) < 0) & (np.abs(np.abs(v) - 0.3) < 0.02)
    assert acc.any() and dec.any()
    assert F[acc].mean() < 0.5 * F[dec].mean()


def test_the_recorded_mass_is_the_mass_function_also_inside_a_void(baseline):
    # record() takes rho_r V_r + rho_c V_c from the right-hand side's chamber state (one power, not five) and
    # mass() from (A.12) directly: the same invariant in two forms. 1e-12 relative: their round-off (fast-math)
    c = constants_of(baseline).array
    pmin = baseline.p_min
    rng = np.random.default_rng(7)
    out = np.zeros((1, len(COLUMNS)))
    for p_r, p_c in [(0.3 * pmin, 1.2e6), (2e6, 0.5 * pmin), (1e-6 * pmin, 0.9 * pmin)] + [
            (rng.uniform(0.05e6, 8e6), rng.uniform(0.8e6, 1.5e6)) for _ in range(20)]:
        x = rng.uniform(0.0, baseline.x_max)
        record_row(out, 0, x, 0.1, 0.0, p_r, p_c, c)
        assert out[0, COL.m_mix_kg] == pytest.approx(mass(x, p_r, p_c, c), rel=1e-12)
    assert out[0, COL.V_gas_m3] > 0
