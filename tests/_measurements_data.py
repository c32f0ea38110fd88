"""Analytical rig records shared by the rig tests: an ideal linear damper F = -c v (model sign convention)."""
from __future__ import annotations

import numpy as np

from damperlab.measurements import Measurement

C_LINEAR = 3000.0        # N s/m
AMPLITUDE = 0.039        # m, full stroke of the TFX damper
FS = 2000.0              # Hz


def linear_damper_cycle(freq, amplitude=AMPLITUDE, samples=1000):
    """One cycle from BDC, no repeated end point: x = A (1 - cos wt), v = A w sin wt, F = -c v."""
    w = 2 * np.pi * freq
    t = np.arange(samples) / (samples * freq)
    v = amplitude * w * np.sin(w * t)
    return t, amplitude * (1 - np.cos(w * t)), v, -C_LINEAR * v


def linear_damper_measurement(freq, cycles=5, *, force_noise=8.0, position_noise=2e-5, seed=0,
                              amplitude=AMPLITUDE, fs=FS):
    """A synthetic rig record of the ideal linear damper with white sensor noise (x, F), metadata freq_hz."""
    w = 2 * np.pi * freq
    t = np.arange(int(round(cycles * fs / freq)) + 1) / fs
    rng = np.random.default_rng(seed)
    x = amplitude * (1 - np.cos(w * t))
    F = -C_LINEAR * amplitude * w * np.sin(w * t)
    return Measurement(t, x + rng.normal(0, position_noise, t.size), F + rng.normal(0, force_noise, t.size),
                       {"synthetic": True, "damper": "ideal linear", "freq_hz": freq})
