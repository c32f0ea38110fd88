"""Zero-phase Butterworth low-pass and derivatives (thesis Section 3.4.1)."""
from __future__ import annotations

import numpy as np
import pytest

from damperlab.errors import DamperlabError
from damperlab.measurements import derivative, filter_record, lowpass, noise_gains

FS = 2000.0                      # Hz, the synthetic rig's sample rate
T = np.arange(8000) / FS         # 4 s


def fit_sine(t, y, f):
    """Amplitude and phase of the component at *f* (least squares on cos, sin and a constant)."""
    w = 2 * np.pi * f
    a, b, _ = np.linalg.lstsq(np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)]), y, rcond=None)[0]
    return np.hypot(a, b), np.arctan2(b, a)


@pytest.mark.parametrize("order, f, cutoff", [(1, 2.0, 220.0), (2, 2.0, 220.0), (2, 20.0, 220.0), (4, 20.0, 220.0),
                                              (3, 5.0, 60.0)])
def test_sine_well_below_cutoff_passes_unchanged(order, f, cutoff):
    y = 3.0 * np.sin(2 * np.pi * f * T + 0.7)
    yf = lowpass(y, FS, cutoff, order)
    amp, ph = fit_sine(T, yf, f)
    amp0, ph0 = fit_sine(T, y, f)
    # the rule: amplitude within 0.1 % (|H|^2 = 1/(1 + (f/fc)^2n) is >= 0.9999 for these cases)
    assert abs(amp / amp0 - 1) < 1e-3
    # zero phase: forward-backward filtering cancels the phase exactly; 1e-5 rad is 1.6e-6 of a period
    assert abs(ph - ph0) < 1e-5
    # and sample by sample away from the record ends, within 0.1 % of the amplitude (the first and last
    # 5 %, about 1/(order * cutoff) and more, carry the start-up transient of the padded forward-backward pass)
    inner = slice(T.size // 20, -T.size // 20)
    assert np.max(np.abs(yf - y)[inner]) < 1e-3 * 3.0


def test_gain_at_cutoff_is_one_half():
    """Forward-backward Butterworth: |H(fc)|^2 = 1/2 (independent of the order)."""
    for order in (1, 2, 4):
        y = np.sin(2 * np.pi * 100.0 * T)
        amp, _ = fit_sine(T, lowpass(y, FS, 100.0, order), 100.0)
        assert amp == pytest.approx(0.5, rel=2e-3)    # 2e-3: the fit over a finite record with edge transients


def test_velocity_from_filtered_position():
    A, f = 0.039, 2.0
    w = 2 * np.pi * f
    x = A * (1 - np.cos(w * T))
    rec = filter_record(T, x, np.zeros_like(T), 220.0, 2)
    # second-order central differences: relative error (w dt)^2 / 6 = 1.6e-6 at 2 Hz, 2 kHz; away from the
    # record ends (filter edge transient, see above) the velocity is exact to 1e-4 of its peak
    inner = slice(T.size // 20, -T.size // 20)
    assert np.max(np.abs(rec.v - A * w * np.sin(w * T))[inner]) < 1e-4 * A * w
    assert np.max(np.abs(rec.a - A * w ** 2 * np.cos(w * T))[inner]) < 1e-3 * A * w ** 2
    assert derivative(x, 1 / FS)[100] == pytest.approx(A * w * np.sin(w * T[100]), rel=1e-5)


def test_white_noise_gains_match_a_direct_filtering():
    n = np.random.default_rng(1).normal(0.0, 1.0, 200_000)
    passed, removed = noise_gains(2, 220.0, FS)
    y = lowpass(n, FS, 220.0, 2)
    # 200 000 samples: the RMS of the filtered noise is known to about 1 %
    assert np.std(y) == pytest.approx(passed, rel=0.02)
    assert np.std(n - y) == pytest.approx(removed, rel=0.02)


@pytest.mark.parametrize("order, cutoff, match", [(0, 100.0, "order"), (2.5, 100.0, "order"),
                                                  (2, 1000.0, "Nyquist"), (2, -5.0, "Nyquist")])
def test_bad_filter_settings_are_refused(order, cutoff, match):
    with pytest.raises(DamperlabError, match=match):
        lowpass(np.zeros(1000), FS, cutoff, order)
