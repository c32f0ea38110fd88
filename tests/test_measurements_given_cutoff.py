"""A cut-off given filters a record once (issue 24): :func:`process_measurement` runs the residual analysis
(about 200 filter runs) only when its result is asked for, and qa's :func:`cycle_points` goes through it, with
the cycle that the filter and the averaging run by hand give."""
from __future__ import annotations

import importlib

import numpy as np
import pytest

from damperlab.analysis.characteristics import pvp_from_cycles
from damperlab.conventions import Direction
from damperlab.measurements import filtering, processing
from damperlab.measurements.averaging import average_cycles
from damperlab.measurements.conventions import static_gas_force
from damperlab.measurements.filtering import THESIS_ORDER, filter_record
from damperlab.measurements.processing import process_measurement
from damperlab.measurements.residual import residual_analysis
from damperlab.params import load_damper
from damperlab.qa import synthetic as S
from damperlab.qa.judge import CUTOFF_HZ, cycle_points
from damperlab.qa.spec import Gas

# damperlab.measurements.residual is also the name of a function of the package: the module by its full name
residual_module = importlib.import_module("damperlab.measurements.residual")
CYCLES = 3


@pytest.fixture(scope="module")
def run():
    return S.sine_run(S.stiffness_form(load_damper("tfx-baseline")), 0.262, 0.025, CYCLES, seed=4)


@pytest.fixture
def counted(monkeypatch):
    """Counts of the filter runs (every zero-phase low-pass), the record filterings and the residual analyses."""
    calls = {"lowpass": 0, "filter_record": 0, "residual_analysis": 0}

    def counting(name, fn):
        def wrapper(*args, **kwargs):
            calls[name] += 1
            return fn(*args, **kwargs)
        return wrapper
    monkeypatch.setattr(filtering, "lowpass", counting("lowpass", filtering.lowpass))
    monkeypatch.setattr(residual_module, "lowpass", counting("lowpass", residual_module.lowpass))
    monkeypatch.setattr(processing, "filter_record", counting("filter_record", processing.filter_record))
    monkeypatch.setattr(processing, "residual_analysis", counting("residual_analysis", processing.residual_analysis))
    return calls


def by_hand(m):
    """The filter and the averaging that qa's cycle_points ran itself before issue 24."""
    rec = filter_record(m.t, m.x, m.F, CUTOFF_HZ, THESIS_ORDER)
    return average_cycles(rec.t, rec.x, rec.F, freq=m.excitation_frequency(), n_cycles=CYCLES,
                          temperature=m.temperature)


def test_a_given_cutoff_filters_once_and_averages_the_same_cycle(run, counted):
    expected = by_hand(run)
    counted.update(dict.fromkeys(counted, 0))
    p = process_measurement(run, cutoff=CUTOFF_HZ, n_cycles=CYCLES, average=True)
    # one filtering of the record: one forward-backward pass of the position and one of the force
    assert counted == {"lowpass": 2, "filter_record": 1, "residual_analysis": 0}
    assert p.cutoff_source == "given" and p.record.cutoff_hz == CUTOFF_HZ
    assert p.average is not None
    for a, b in ((p.average.x, expected.x), (p.average.v, expected.v), (p.average.F, expected.F),
                 (p.average.t, expected.t)):
        np.testing.assert_array_equal(a, b)
    assert p.average.n_avg == expected.n_avg and p.average.freq == expected.freq


def test_the_residual_analysis_of_a_given_cutoff_runs_when_asked_for(run, counted):
    p = process_measurement(run, cutoff=CUTOFF_HZ, n_cycles=CYCLES, average=True)
    assert counted["residual_analysis"] == 0
    ra = p.residual
    assert counted["residual_analysis"] == 1 and counted["lowpass"] > 200     # the grid of 200 cut-offs, and more
    assert p.residual is ra                                                    # once: kept
    assert counted["residual_analysis"] == 1
    want = residual_analysis(run.F, run.sample_rate, order=THESIS_ORDER, cutoff_hz=CUTOFF_HZ)
    assert ra.summary() == want.summary()
    assert p.summary()["cutoff_hz"] == CUTOFF_HZ and p.summary()["cutoff_source"] == "given"


def test_an_automatic_cutoff_keeps_the_analysis_that_chose_it(run, counted):
    p = process_measurement(run, cutoff="auto", n_cycles=CYCLES, average=True)
    assert counted["residual_analysis"] == 1 and counted["filter_record"] == 1
    assert p.record.cutoff_hz == p.residual.auto_cutoff_hz
    assert counted["residual_analysis"] == 1


def test_qa_cycle_points_goes_through_process_measurement_with_one_filtering(run, counted):
    expected = by_hand(run)
    counted.update(dict.fromkeys(counted, 0))
    pts, amp = cycle_points(run, CYCLES, Gas.SUBTRACT)
    assert counted == {"lowpass": 2, "filter_record": 1, "residual_analysis": 0}
    assert amp == 0.5 * float(np.ptp(expected.x))
    pvp = pvp_from_cycles([(expected.v, expected.F)], freqs=[expected.freq], amplitude=amp)
    gas = static_gas_force(expected.x, expected.F)
    assert len(pts) == 2
    for pt, v, F, d in zip(pts, pvp.v_peak, pvp.F, pvp.direction, strict=True):
        assert pt.direction is Direction(d)
        assert pt.v_mps == float(v)
        assert pt.F_N == ((F - gas) if pt.direction is Direction.REBOUND else -(F - gas))
