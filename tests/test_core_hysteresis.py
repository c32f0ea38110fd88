"""Hysteresis direction of the CVP and the digressive PVP of the bounded baseline (issue 11)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from damperlab.excitation import Sine
from damperlab.params import load_damper
from damperlab.solve import simulate


@pytest.fixture(scope="module")
def bounded():
    return load_damper("tfx-baseline")


@pytest.mark.parametrize("name", ["tfx-baseline-thesis", "tfx-baseline"])
def test_cvp_hysteresis_direction(name):
    # the force lags the velocity (compressibility of the emulsion, the gas spring): at equal |v| the force
    # is larger in magnitude while the rod decelerates than while it accelerates, in both directions
    p = load_damper(name).replace(n_c=10.0)
    r = simulate(p, Sine(2.0, p.x_max / 2, cycles=2)).last_cycle()
    v, F = r.v, r.F
    dec = np.gradient(np.abs(v), r.t) < 0
    for sign in (-1.0, 1.0):
        for speed in (0.1, 0.2, 0.4):
            sel = (np.sign(v) == sign) & (np.abs(np.abs(v) - speed) < 0.01)
            f_acc, f_dec = np.abs(F[sel & ~dec]).mean(), np.abs(F[sel & dec]).mean()
            # measured 1-90 % apart; 0.5 % is far above the noise of a noise-free run's bin mean
            assert f_dec > 1.005 * f_acc, (sign, speed, f_acc, f_dec)


def test_bounded_baseline_pvp_is_digressive(bounded):
    # PVP (Fig. 2.6) of the full-stroke sines: above 0.3 m/s the peak forces grow more slowly than the speed,
    # in rebound and in compression (the compression peak here includes the gas force, which is nearly
    # speed-independent, so the hydraulic part is judged: F_comp - F_static)
    speeds = (0.3, 0.45, 0.6, 0.8, 1.0)
    reb, comp = [], []
    static = -(bounded.p_gas0 - bounded.p_0) * math.pi * bounded.D_rod ** 2 / 4 + bounded.m_t * bounded.g
    for v in speeds:
        r = simulate(bounded, Sine(v / (2 * math.pi * bounded.x_max / 2), bounded.x_max / 2, cycles=2)).last_cycle()
        reb.append(r.F.max() - static)
        comp.append(static - r.F.min())
        assert r.summary()["cd_max"] <= 0.61           # bounded everywhere (Merritt's Cd_inf)
    for f in (reb, comp):
        growth = np.diff(np.log(f)) / np.diff(np.log(speeds))      # local exponent of F ~ v^n
        assert np.all(growth < 1.0), growth
    assert reb[-1] < 10e3                              # 4 Hz full stroke inside the 10 kN load cell


def test_bounded_baseline_keeps_section_5_4(bounded):
    r = simulate(bounded, Sine(1.0, bounded.x_max / 2, cycles=2)).last_cycle()
    # scripts/choose_bounded_baseline.py: p_r 4.80 -> 0.383 MPa (the least-squares compromise with the
    # 4 Hz compression target leaves the minimum 4 % below 0.4 MPa; 6 % allows that), p_c nearly constant
    assert r.p_r.max() == pytest.approx(4.8e6, rel=0.01)
    assert r.p_r.min() == pytest.approx(0.4e6, rel=0.06)
    assert (r.p_c.max() - r.p_c.min()) < 0.1 * (r.p_r.max() - r.p_r.min())
    assert not r.warnings
