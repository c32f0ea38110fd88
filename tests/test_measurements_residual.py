"""Winter's residual analysis (thesis (3.1), Fig. 3.5) on a known smooth signal plus white noise."""
from __future__ import annotations

import numpy as np
import pytest

from damperlab.errors import DamperlabError, MeasurementWarning
from damperlab.measurements import lowpass, residual, residual_analysis

FS = 2000.0
T = np.arange(20000) / FS
#: a smooth damper-like force: harmonics of 2 Hz up to 40 Hz, nothing above
SIGNAL = (1000 * np.sin(2 * np.pi * 2 * T) + 300 * np.sin(2 * np.pi * 6 * T + 0.4)
          + 80 * np.sin(2 * np.pi * 18 * T + 1.0) + 30 * np.sin(2 * np.pi * 40 * T))


@pytest.mark.parametrize("sigma", [2.0, 8.0, 30.0])
def test_noise_rms_and_cutoff(sigma):
    noise = np.random.default_rng(5).normal(0.0, sigma, T.size)
    ra = residual_analysis(SIGNAL + noise, FS)
    # the rule: the noise RMS within 10 % (both the white-noise fit and Winter's line intercept,
    # which is a few per cent high because the pure-noise residual is slightly concave)
    assert ra.noise_rms == pytest.approx(sigma, rel=0.10)
    assert ra.line_intercept == pytest.approx(sigma, rel=0.10)
    # a sensible cut-off: above the signal's highest harmonic (40 Hz) for small noise, never into the
    # band the noise line is fitted on, and lower for more noise
    assert 25.0 < ra.auto_cutoff_hz < 0.4 * FS / 2
    # the two figures the thesis quotes, against direct computations with the known parts (5 %: the
    # quadrature split assumes uncorrelated noise and distortion, true on average only)
    fc = ra.cutoff_hz
    assert ra.passed_noise_rms == pytest.approx(np.std(lowpass(noise, FS, fc)), rel=0.05)
    assert ra.distortion_rms == pytest.approx(np.sqrt(np.mean((lowpass(SIGNAL, FS, fc) - SIGNAL) ** 2)), rel=0.05)


def test_cutoff_falls_as_noise_grows():
    cut = [residual_analysis(SIGNAL + np.random.default_rng(5).normal(0, s, T.size), FS).auto_cutoff_hz
           for s in (2.0, 8.0, 30.0)]
    assert cut[0] > cut[1] > cut[2]


def test_given_cutoff_and_residual_definition():
    noise = np.random.default_rng(2).normal(0.0, 8.0, T.size)
    y = SIGNAL + noise
    ra = residual_analysis(y, FS, cutoff_hz=220.0, orders=(1, 2, 4))
    assert ra.cutoff_hz == 220.0 and ra.orders == (1, 2, 4)
    # (3.1) straight from its definition
    assert ra.residual_at_cutoff == pytest.approx(np.sqrt(np.mean((y - lowpass(y, FS, 220.0, 2)) ** 2)), rel=1e-12)
    assert residual(y, FS, 220.0) == pytest.approx(ra.residual_at_cutoff, rel=1e-12)
    # the residual of pure noise falls with the cut-off and reaches ~0 at Nyquist
    r = ra.residuals_for(2)
    hi = ra.cutoffs_hz > 100
    assert np.all(np.diff(r[hi]) < 0)
    assert r[-1] < 0.25 * ra.noise_rms


def test_pure_noise_is_flagged():
    with pytest.warns(MeasurementWarning, match="noise only"):
        ra = residual_analysis(np.random.default_rng(3).normal(0, 5.0, 10000), FS)
    assert ra.noise_rms == pytest.approx(5.0, rel=0.10)         # the 10 % rule, as above
    assert ra.warnings and "noise only" in ra.warnings[0]


def test_record_without_noise_is_refused_not_filtered_away():
    """A short noise-free record: the residual never comes down to the noise line (its intercept is <= 0).

    Regression: the automatic cut-off fell back to the lowest grid point (2.5 Hz) with a "noise only"
    warning, filtering the 5 Hz signal down to a fraction of itself (317 N distortion on a 500 N sine).
    """
    fs = 1000.0
    t = np.arange(400) / fs
    y = -500.0 * np.sin(2 * np.pi * 5.0 * t)
    with pytest.raises(DamperlabError, match=r"no measurable white noise.*give the cut-off \(--cutoff HZ\)"):
        residual_analysis(y, fs)
    with pytest.warns(MeasurementWarning, match="no measurable white noise"):
        ra = residual_analysis(y, fs, cutoff_hz=100.0)      # a given cut-off still works, with the warning
    assert ra.cutoff_hz == 100.0 and "no measurable white noise" in ra.warnings[0]
    # 100 Hz is 20 times the signal frequency (|H|^2 = 1 - 6e-6 for order 2): the 500 N sine passes almost
    # untouched; measured 0.019 N RMS over the whole record, edge transients of the padded filter included
    assert ra.distortion_rms < 1.0
