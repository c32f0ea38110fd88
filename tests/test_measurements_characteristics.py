"""PVP, energy per cycle (6.20), d_s (6.21) and look-up tables against an ideal linear damper."""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from _measurements_data import AMPLITUDE, C_LINEAR, linear_damper_cycle, linear_damper_measurement
from damperlab.analysis import (LookupTable, cycle_characteristics, dissipated_energy, e_nrms, e_rms,
                                equivalent_damping, pvp_from_cycles, pvp_from_measurements)
from damperlab.errors import DamperlabError


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline

FREQS = (0.5, 1.0, 2.5)


def test_linear_damper_pvp_energy_and_ds_from_exact_cycles():
    cycles = [linear_damper_cycle(f) for f in FREQS]
    pvp = pvp_from_cycles([(v, F) for _, _, v, F in cycles], freqs=FREQS, amplitude=AMPLITUDE)
    for direction, sign in (("compression", -1.0), ("rebound", 1.0)):
        v, F = pvp.branch(direction)
        # peak velocity 2 pi f A (Section 2.2.2); the fitted vertex is within 1e-5 of it (see _peak)
        assert v == pytest.approx([2 * math.pi * f * AMPLITUDE for f in FREQS], rel=1e-4)
        # the rule: c within 0.5 % (force negative in compression, model convention (4.5))
        assert sign * F / v == pytest.approx(C_LINEAR, rel=5e-3)
    for f, (t, x, v, F) in zip(FREQS, cycles):
        w = 2 * math.pi * f
        # (6.20): W = pi c w A^2; trapezoid rule over 1000 samples of a smooth closed loop: error ~1e-5
        assert dissipated_energy(x, F) == pytest.approx(math.pi * C_LINEAR * w * AMPLITUDE ** 2, rel=1e-4)


@pytest.mark.parametrize("freq", FREQS)
def test_equivalent_damping_of_nonlinear_dampers_against_the_describing_function(freq):
    """(6.21) on dampers whose d_s is not their own coefficient: on x = A sin(w t) the classic equivalent
    linearisation gives, for a quadratic damper F = -k v|v|, d_s = 8 k A w / (3 pi), and for dry friction
    F = -F0 sign(v), d_s = 4 F0 / (pi A w) (energy per cycle over the integral of v^2; Den Hartog). (It replaces
    a linear damper's d_s = c, which (6.21) returns by its own definition.)"""
    w, A, n = 2 * math.pi * freq, AMPLITUDE, 4000
    t = np.arange(n) / (n * freq)
    x, v = A * np.sin(w * t), A * w * np.cos(w * t)
    k, F0 = 8000.0, 400.0               # N s^2/m^2 and N: forces of the TFX damper's order
    dt = t[1] - t[0]
    # trapezoid rule on the closed loop of 4000 samples: the quadratic law is smooth to 1e-6; the sign law
    # jumps at the two reversals, where the rule is first order: ~1/n = 2.5e-4, so 1e-3 for both
    assert equivalent_damping(x, v, -k * v * np.abs(v), dt) == pytest.approx(8 * k * A * w / (3 * math.pi), rel=1e-3)
    assert equivalent_damping(x, v, -F0 * np.sign(v), dt) == pytest.approx(4 * F0 / (math.pi * A * w), rel=1e-3)


# the linear damper's synthetic force is one clean sine in 8 N noise: the residual analysis (only shown: the
# cut-off is given) finds no signal above its noise line and says so; that is test_measurements_residual's matter
@pytest.mark.filterwarnings("ignore:the residual never rises above:damperlab.errors.MeasurementWarning")
def test_linear_damper_through_the_processing_chain():
    """Noisy synthetic rig records -> filter -> average -> PVP and d_s: still c within 0.5 %.

    With 8 N load-cell and 0.02 mm LVDT noise, force filtered at 220 Hz, position at 50 Hz and 9 cycles
    averaged, the picked F/v scatters by about 0.1 % (1 sigma, seen over seeds), so 0.5 % is ~5 sigma.
    """
    runs = [linear_damper_measurement(f, cycles=10, seed=i) for i, f in enumerate(FREQS)]
    pvp, processed = pvp_from_measurements(runs, cutoff=220.0, position_cutoff_hz=50.0)
    # amplitude: half the averaged cycle's range, LVDT noise filtered at 50 Hz and averaged (seen: 8e-6)
    assert pvp.amplitude == pytest.approx(AMPLITUDE, rel=1e-3) and not pvp.warnings
    for direction, sign in (("compression", -1.0), ("rebound", 1.0)):
        v, F = pvp.branch(direction)
        assert v == pytest.approx([2 * math.pi * f * AMPLITUDE for f in FREQS], rel=2e-3)   # noise: < 0.1 %
        assert sign * F / v == pytest.approx(C_LINEAR, rel=5e-3)
    for f, p in zip(FREQS, processed):
        av = p.average
        c = cycle_characteristics(av.x, av.v, av.F, av.period / av.t.size)
        assert c["d_s_nspm"] == pytest.approx(C_LINEAR, rel=5e-3)
        assert c["energy_per_cycle_J"] == pytest.approx(math.pi * C_LINEAR * 2 * math.pi * f * AMPLITUDE ** 2,
                                                        rel=5e-3)


def test_lookup_table_from_pvp_and_csv_round_trip(tmp_path):
    cycles = [linear_damper_cycle(f) for f in FREQS]
    lut = pvp_from_cycles([(v, F) for _, _, v, F in cycles], freqs=FREQS).lookup_table()
    assert lut.v.size == 2 * len(FREQS) and np.all(np.diff(lut.v) > 0)
    # linear between points and beyond them: a linear damper is reproduced everywhere (0.5 %: the PVP)
    for v in (-1.5, -0.3, 0.0, 0.05, 0.4, 2.0):
        assert lut.force(v) == pytest.approx(-C_LINEAR * v, rel=5e-3, abs=1.0)
    back = LookupTable.from_csv(lut.to_csv(tmp_path / "lut.csv"))
    # the CSV holds 9 significant digits: 1e-8 relative
    np.testing.assert_allclose(back.v, lut.v, rtol=1e-8)
    np.testing.assert_allclose(back.F, lut.F, rtol=1e-8)
    other_units = tmp_path / "lut_mm.csv"
    other_units.write_text("velocity [mm/s],force [kN]\n-100,0.3\n100,-0.3\n")
    t2 = LookupTable.from_csv(other_units)
    assert t2.force(0.05) == pytest.approx(-150.0)


def test_lookup_table_rejects_unsorted_velocities(tmp_path):
    bad = tmp_path / "lut.csv"
    bad.write_text("v_mps,F_N\n0.1,-300\n0.1,-310\n")
    with pytest.raises(DamperlabError, match="strictly increase"):
        LookupTable.from_csv(bad)
    assert str(bad) in str(pytest.raises(DamperlabError, LookupTable.from_csv, bad).value)


def test_pvp_needs_a_full_cycle():
    v = np.linspace(0.1, 1.0, 100)
    with pytest.raises(DamperlabError, match="velocity does not change sign"):
        pvp_from_cycles([(v, -v)])


def test_model_pvp_carries_the_runs_warnings():
    """A PVP point outside the model's range must not come back silently: 20 Hz full stroke (4.9 m/s)
    drives the baseline's rebound chamber far beyond p_max = 30 MPa; each such warning names its run."""
    from damperlab.analysis.characteristics import pvp_from_model
    from damperlab.params import load_damper
    from damperlab.errors import CavitationWarning, OverPressureWarning
    with warnings.catch_warnings(record=True) as raised:
        warnings.simplefilter("always")
        pvp = pvp_from_model(load_damper("tfx-baseline-thesis"), freqs=[0.5, 20.0])
    # raised by the 20 Hz run itself (the PVP keeps them, named by frequency, and does not raise them twice)
    assert any(issubclass(w.category, CavitationWarning) for w in raised)
    assert len([w for w in raised if issubclass(w.category, OverPressureWarning)]) == 1
    assert any(w.startswith("20 Hz: over-pressure") for w in pvp.warnings)
    # at 0.5 Hz the only warning is the thesis' correlations' discharge coefficient above 1 (issue 11)
    assert [w for w in pvp.warnings if w.startswith("0.5 Hz")] and all(
        "discharge coefficient above 1" in w for w in pvp.warnings if w.startswith("0.5 Hz"))


def test_error_metrics_against_their_definitions():
    """(5.8) and (5.7) on signals whose errors are known in closed form."""
    t = np.arange(4000) / 2000.0                     # 2 s: four whole periods of 2 Hz
    measured = 1000.0 * np.sin(2 * math.pi * 2.0 * t)
    # a constant 10 N offset: E_RMS = 10 N; the measured range is 2000 N (max - min), so E_NRMS = 0.5 %
    assert e_rms(measured, measured + 10.0) == pytest.approx(10.0, rel=1e-12)
    assert e_nrms(measured, measured + 10.0) == pytest.approx(10.0 / 2000.0, rel=1e-6)   # 1e-6: sampled peaks
    # a model 10 % low: E_RMS = 0.1 * 1000 / sqrt 2 over whole periods
    assert e_rms(measured, 0.9 * measured) == pytest.approx(100.0 / math.sqrt(2), rel=1e-9)
    with pytest.raises(DamperlabError, match="one length"):
        e_rms(measured, measured[:-1])
    with pytest.raises(DamperlabError, match="constant"):
        e_nrms(np.ones(10), np.zeros(10))


def test_model_pvp_takes_its_frequencies_as_a_numpy_array():
    """freqs may be any sequence: a numpy array gave 'truth value of an array is ambiguous' (found by a benchmark)."""
    import numpy as np

    from damperlab.analysis.characteristics import pvp_from_model
    from damperlab.params import load_damper
    p = load_damper("tfx-baseline")
    a = pvp_from_model(p, np.array([0.5, 1.0]))
    b = pvp_from_model(p, [0.5, 1.0])
    assert np.array_equal(a.F, b.F) and a.label == b.label
