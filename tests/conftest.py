"""Shared fixtures: the bundled baseline and a few reference runs computed once per test process."""
from __future__ import annotations

import pytest

from damperlab.excitation import Sine
from damperlab.params import load_damper
from damperlab.solve import simulate


@pytest.fixture(scope="session")
def baseline():
    """The default damper (the bounded representative set): for tests that need "a damper"."""
    return load_damper("tfx-baseline")


@pytest.fixture(scope="session")
def thesis_baseline():
    """The thesis-correlation variant: for tests that reproduce the thesis' numbers (chapter 5, Section 5.4)."""
    return load_damper("tfx-baseline-thesis")


@pytest.fixture(scope="session")
def sine_1hz_reference(baseline):
    """One full-stroke 1 Hz cycle at h = 1e-6 s, the convergence reference of Section 5.1 (Fig. 5.1a)."""
    return simulate(baseline, Sine(1.0, baseline.x_max / 2, cycles=1), dt=1e-6, out_dt=1e-4)
