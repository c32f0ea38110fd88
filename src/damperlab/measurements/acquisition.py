"""The TU/e rig's acquisition (Section 3.1): its sample rate and the noise of its load cell and LVDT, the
defaults of the synthetic rig (:mod:`damperlab.measurements.synthetic`) and of the virtual test rig.

Default noise, and why (Section 3.4.1): the thesis measured, at 2 Hz over the
full stroke, 3.5 N of noise passing a 2nd-order 220 Hz zero-phase filter.
At the default 2 kHz sample rate white noise of RMS sigma passes that filter
as 0.428 sigma (:func:`damperlab.measurements.filtering.noise_gains`), so sigma = 8 N
gives 3.4 N, the thesis' order. 8 N is 0.08 % of the +-10 kN load cell, and
above the 1.4 N RMS quantisation noise of the rig's 12-bit acquisition card
(20 kN / 4096 = 4.9 N per count). LVDT: 0.02 mm RMS, about the quantisation
noise of a 12-bit reading of the +-127 mm 5000 HR transducer (0.062 mm per
count / sqrt 12).

It imports nothing: the commands read these defaults for their --help without loading the model.
"""
from __future__ import annotations

DEFAULT_SAMPLE_RATE = 2000.0      # Hz
DEFAULT_FORCE_NOISE_N = 8.0       # N RMS, see the module docstring
DEFAULT_POSITION_NOISE_M = 2e-5   # m RMS
LOAD_CELL_RANGE_N = 10e3          # Section 3.1: +-10 kN
