"""The shape of the bundled damper's characteristics (issue 9, item 10): the CVP's hysteresis turns the way
compressibility makes it turn, and the PVP rises with speed in both directions."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from damperlab.analysis.characteristics import COMPRESSION, REBOUND, pvp_from_model
from damperlab.excitation import Sine
from damperlab.solve import simulate

LEVELS = (0.2, 0.4, 0.6, 0.8)           # fractions of the peak speed at which the two branches are compared


def _quiet(fn, *args, **kw):
    """The bundled set's known warnings (Cd > 1 of the thesis' fitted laws) are not under test here."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args, **kw)


def _branch_force(speed, force, mask, s):
    """|F| at |v| = s on the samples of *mask* (one monotone branch of a stroke), by linear interpolation."""
    i = np.flatnonzero(mask)
    order = np.argsort(speed[i])
    return float(np.interp(s, speed[i][order], np.abs(force[i][order])))


@pytest.mark.parametrize("freq", [1.0, 2.0])
def test_cvp_hysteresis_is_larger_while_decelerating(baseline, freq):
    """At equal |v| the damper pushes harder while the stroke decelerates than while it accelerates: the oil
    and the emulsion's gas are compressible, so the chamber pressures lag the velocity (the CVP loops of
    Fig. 2.5 open clockwise). Checked on the second of two full-stroke sines of tfx-baseline."""
    cyc = _quiet(simulate, baseline, Sine(freq, baseline.x_max / 2, cycles=2)).last_cycle()
    v, F, t = cyc.v, cyc.F, cyc.t
    speed = np.abs(v)
    decelerating = v * np.gradient(v, t) < 0
    for stroke in (v > 0, v < 0):                      # compression, rebound
        for level in LEVELS:
            s = level * speed.max()
            acc = _branch_force(speed, F, stroke & ~decelerating, s)
            dec = _branch_force(speed, F, stroke & decelerating, s)
            # measured gaps 1.6 % (1 Hz rebound at 0.8 v_max) to 31 %; 0.5 % is well above the interpolation's
            # error between 1e-4 s samples (~1e-4 of F) and fails a loop that turns the other way or closes
            assert dec > 1.005 * acc, (freq, level, acc, dec)


def test_pvp_is_monotone_in_each_direction(baseline):
    """The force at peak velocity grows in magnitude with the peak speed, in compression and in rebound
    (Fig. 2.4; a valve that opens further never lowers the force), over the look-up table's range."""
    pvp = _quiet(pvp_from_model, baseline, (0.1, 0.2, 0.4, 0.7, 1.0, 1.5, 2.0, 2.5))
    for direction, sign in ((REBOUND, 1.0), (COMPRESSION, -1.0)):
        v, F = pvp.branch(direction)
        assert np.all(np.diff(v) > 0)
        assert np.all(sign * F > 0)                    # the sign of (4.5): rebound > 0, compression < 0
        # strictly increasing |F|: the smallest step (measured 125 N, compression 0.025 -> 0.049 m/s) is far
        # above the solver's error (1e-4 s RK4, < 1 N on these forces)
        assert np.all(np.diff(sign * F) > 10.0), (direction, F)
