"""Time-domain cycle averaging (thesis Section 3.4.2, (3.2)-(3.4))."""
from __future__ import annotations

import math

import numpy as np
import pytest

from damperlab.errors import DamperlabError
from damperlab.measurements import average_cycles, estimate_frequency

FS = 2000.0
F_EXC = 2.0          # Hz: 1000 samples per cycle
A = 0.039


def periodic_record(n_cycles, sigma, *, seed=0, phase_s=0.0, extra=1, fs=FS, freq=F_EXC):
    """x: full-stroke sine from BDC (delayed by phase_s); F: a damper-like periodic force plus white noise."""
    t = np.arange(int(round(n_cycles * fs / freq)) + extra) / fs
    w = 2 * np.pi * freq
    x = A * (1 - np.cos(w * (t - phase_s)))
    clean = -2000 * np.sin(w * (t - phase_s)) + 600 * np.sin(3 * w * (t - phase_s)) + 150
    return t, x, clean, clean + np.random.default_rng(seed).normal(0.0, sigma, t.size)


@pytest.mark.parametrize("n", [4, 16, 30])
def test_noise_falls_as_sqrt_n(n):
    sigma = 8.0
    t, x, clean, F = periodic_record(n, sigma, seed=n)
    av = average_cycles(t, x, F, freq=F_EXC, n_cycles=n)
    assert av.n_avg == n and not av.interpolated
    residual = np.sqrt(np.mean((av.F - clean[:av.t.size]) ** 2))
    # the rule: sqrt(N) reduction within 15 % (1000 samples per cycle: the RMS is known to ~2 %)
    assert residual == pytest.approx(sigma / math.sqrt(n), rel=0.15)
    # the estimators reported beside it, from the cycles alone (no knowledge of the clean signal)
    assert av.noise_single_rms == pytest.approx(sigma, rel=0.15)
    assert av.noise_avg_rms == pytest.approx(sigma / math.sqrt(n), rel=0.15)
    assert av.expected_reduction_db == pytest.approx(10 * math.log10(n), rel=1e-12)     # (3.3)
    # 15 % in RMS is 1.2 dB
    assert abs(av.measured_reduction_db - av.expected_reduction_db) < 1.25
    # R(N_avg) (3.4): zero for one cycle; for independent noise sigma * sqrt(1 - 1/N)
    assert av.deviation[0] == 0.0
    assert av.deviation[-1] == pytest.approx(sigma * math.sqrt(1 - 1 / n), rel=0.15)
    ne, db = av.reduction_curve()
    assert np.all(np.abs(db - 10 * np.log10(ne)) < 1.5)      # each even N: 15 % in RMS, a little more for few


def test_cycle_starts_at_bdc_and_frequency_is_detected():
    t, x, clean, F = periodic_record(10, 0.0, phase_s=0.1234)
    assert estimate_frequency(t, x) == pytest.approx(F_EXC, rel=1e-3)   # crossings interpolated: < 1e-3
    av = average_cycles(t, x, F)
    assert av.freq_source == "detected from the position"
    assert av.freq == pytest.approx(F_EXC, rel=1e-3)
    # the averaged cycle starts at BDC: x at its minimum at phase 0 and the maximum half a cycle later
    # (1e-3 A: the cycle starts on the sample nearest BDC, within half a sample, so x[0] is ~1e-6 A (seen:
    # 7.9e-7 A); 2 samples: the maximum of the sampled cosine lies on the middle sample or next to it)
    assert av.x[0] == pytest.approx(0.0, abs=1e-3 * A)
    assert int(np.argmax(av.x)) == pytest.approx(av.t.size // 2, abs=2)


def test_last_cycle_counts_when_its_last_sample_is_in_the_record():
    """A record of N periods plus one sample holds N complete cycles (regression: BDC a hair after t[0])."""
    t, x, clean, F = periodic_record(11, 0.0, phase_s=1e-6)
    av = average_cycles(t, x, F, freq=F_EXC, n_cycles=10)
    assert av.starts[0] == pytest.approx(0.5 + 1e-6, abs=1e-9)       # the first (start-up) cycle left out
    assert any("last 10 of 11" in note for note in av.notes)
    av_all = average_cycles(t, x, F, freq=F_EXC)
    assert av_all.n_avg == 10 and "first was left out" in av_all.notes[0]
    # BDC fitted a hair (1e-7 s, well under half a sample) before t[0]: the first cycle still counts
    t, x, clean, F = periodic_record(6, 0.0, phase_s=-1e-7)
    av = average_cycles(t, x, F, freq=F_EXC)
    assert av.n_avg == 5 and av.starts[0] == pytest.approx(0.5 - 1e-7, abs=1e-9)


def test_non_integer_samples_per_cycle_interpolates():
    fs = 1999.0                                   # 999.5 samples per 2 Hz cycle
    t, x, clean, F = periodic_record(8, 0.0, fs=fs)
    av = average_cycles(t, x, F, freq=F_EXC, n_cycles=6)
    assert av.interpolated
    truth = -2000 * np.sin(2 * np.pi * F_EXC * av.t) + 600 * np.sin(6 * np.pi * F_EXC * av.t) + 150
    # linear interpolation of a 2 kN, 6 Hz-harmonic signal at 2 kHz: error < (w dt)^2/8 * amplitude ~ 1 N
    assert np.max(np.abs(av.F - truth)) < 2.0


@pytest.mark.parametrize("kwargs, match", [({"freq": -1.0}, "must be a finite number > 0"),
                                           ({"freq": 2.0, "n_cycles": 50}, "50 cycles asked for"),
                                           ({"freq": 600.0}, "at least 8")])
def test_bad_requests(kwargs, match):
    t, x, clean, F = periodic_record(4, 1.0)
    with pytest.raises(DamperlabError, match=match):
        average_cycles(t, x, F, **kwargs)


def test_position_that_does_not_move():
    t = np.arange(2000) / FS
    with pytest.raises(DamperlabError, match="does not move"):
        average_cycles(t, np.full(t.size, 0.01), np.zeros(t.size))


def test_position_that_only_holds_noise_gives_no_frequency():
    """Regression: a position standing still with LVDT noise crossed its mid-line often enough to 'detect'
    a frequency (387 Hz raw, 22 Hz after a 50 Hz filter) and cycles were averaged at it."""
    t = np.arange(20000) / FS
    still = 0.02 + np.random.default_rng(0).normal(0.0, 2e-5, t.size)
    with pytest.raises(DamperlabError, match=r"not periodic at .* Hz \(the frequency its mid-stroke crossings give\)"
                                              r": a sine at that frequency holds only 0% of its variance"):
        estimate_frequency(t, still)
    with pytest.raises(DamperlabError, match="not periodic"):
        average_cycles(t, still, np.zeros(t.size))
    # a wrong given frequency (or a wrong freq_hz in a file) is refused likewise: 3 Hz on a 2 Hz record
    tt, x, clean, F = periodic_record(10, 1.0)
    with pytest.raises(DamperlabError, match=r"not periodic at 3 Hz \(given\): .* holds only 0%"):
        average_cycles(tt, x, F, freq=3.0)
    # a frequency 0.1 % off over 10 cycles (the phase drifts by 0.01 cycle) is not refused
    assert average_cycles(tt, x, F, freq=1.001 * F_EXC).n_avg >= 8
    # a triangle wave (fundamental: 8 / pi^2 of the amplitude, 98.6 % of the variance) is still accepted
    tri = A * (2 / np.pi) * np.arcsin(np.sin(2 * np.pi * F_EXC * t))
    assert estimate_frequency(t, tri) == pytest.approx(F_EXC, rel=1e-3)
