"""Zero-phase Butterworth low-pass filtering and derivatives of rig signals (Section 3.4.1).

The filter is run forwards and backwards (``scipy.signal.sosfiltfilt``, in
second-order sections for numerical robustness), so it has no phase shift
and its amplitude response is |H(f)|^2 of the designed Butterworth: an
order-n design attenuates by 1/2 (not 1/sqrt 2) at the cut-off and rolls off
by 12n dB per octave above it. "2nd order, 220 Hz" means, as in the thesis,
the designed order and cut-off before the forward-backward pass.

Velocity and acceleration are derived from the *filtered* position by
second-order central differences (one-sided at the ends).
"""
from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ..errors import DamperlabError

#: the thesis' choice (Section 3.4.1): 2nd order, 220 Hz
THESIS_ORDER = 2
THESIS_CUTOFF_HZ = 220.0


def butter_sos(order: int, cutoff_hz: float, sample_rate: float) -> np.ndarray:
    """Second-order sections of a digital Butterworth low-pass of *order* at *cutoff_hz*."""
    from scipy import signal  # scipy: loaded where a record is filtered, not by the commands' --help
    if isinstance(order, bool) or int(order) != order or order < 1:
        raise DamperlabError(f"filter order {order!r} must be a whole number of at least 1")
    if order > 20:
        raise DamperlabError(f"filter order {order} is too high to be useful; use 1 to 20")
    nyquist = 0.5 * sample_rate
    if not (0.0 < cutoff_hz < nyquist):
        raise DamperlabError(f"cut-off {cutoff_hz:g} Hz must lie between 0 and the Nyquist frequency "
                             f"{nyquist:g} Hz of this {sample_rate:g} Hz record")
    return signal.butter(int(order), cutoff_hz, btype="low", fs=sample_rate, output="sos")


#: records longer than this are filtered in blocks (same result as one call, a fraction of the memory)
BLOCK = 1 << 20


def lowpass(y: np.ndarray, sample_rate: float, cutoff_hz: float, order: int = THESIS_ORDER) -> np.ndarray:
    """Zero-phase Butterworth low-pass of *y* (forward-backward, as ``sosfiltfilt``).

    A long record is filtered block by block with the filter state carried
    across the blocks (:func:`sosfiltfilt_lean`): the same numbers as one
    ``sosfiltfilt`` call, without its three full-length temporaries.

    Parameters
    ----------
    y : numpy.ndarray
        The signal, evenly sampled (any unit; the output has the same).
    sample_rate : float
        Sampling rate [Hz].
    cutoff_hz : float
        Cut-off frequency of the Butterworth filter [Hz].
    order : int
        Order of the Butterworth filter (the forward-backward pass doubles its attenuation).

    Returns
    -------
    numpy.ndarray
        The filtered signal, in the unit of *y*.
    """
    from scipy import signal  # scipy: loaded where a record is filtered, not by the commands' --help
    sos = butter_sos(order, cutoff_hz, sample_rate)
    y = np.asarray(y, dtype=float)
    padlen = 3 * (2 * len(sos) + 1)
    if y.size <= padlen:
        raise DamperlabError(f"a {order}-order filter needs more than {padlen} samples; the record has {y.size}")
    if y.size <= BLOCK:
        return signal.sosfiltfilt(sos, y)
    # scipy's own default padding: first-order sections (zero b2 and a2) need less
    pad = 3 * (2 * len(sos) + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum())))
    return sosfiltfilt_lean(sos, y, pad)


def sosfiltfilt_lean(sos: np.ndarray, y: np.ndarray, padlen: int, block: int = BLOCK) -> np.ndarray:
    """``scipy.signal.sosfiltfilt(sos, y)`` (odd padding of *padlen*) with one output array as the only
    full-length allocation: forward and backward passes run in blocks, the state carried by ``zi``."""
    from scipy import signal  # scipy: loaded where a record is filtered, not by the commands' --help
    n = y.size
    zi0 = signal.sosfilt_zi(sos)                                  # (sections, 2)
    left = 2.0 * y[0] - y[padlen:0:-1]                            # odd extension, as sosfiltfilt pads
    right = 2.0 * y[-1] - y[-2:-padlen - 2:-1]
    out = np.empty(n)
    # forward pass over [left, y, right]
    zi = zi0 * left[0]
    f_left, zi = signal.sosfilt(sos, left, zi=zi)
    for a in range(0, n, block):
        out[a:a + block], zi = signal.sosfilt(sos, y[a:a + block], zi=zi)
    f_right, zi = signal.sosfilt(sos, right, zi=zi)
    # backward pass from the end of the forward-filtered extension
    zi = zi0 * f_right[-1]
    _, zi = signal.sosfilt(sos, f_right[::-1], zi=zi)
    for b in range(n, 0, -block):
        a = max(b - block, 0)
        seg, zi = signal.sosfilt(sos, out[a:b][::-1], zi=zi)
        out[a:b] = seg[::-1]
    del f_left
    return out


def derivative(y: np.ndarray, dt: float, *, periodic: bool = False) -> np.ndarray:
    """dy/dt by second-order central differences; *periodic* wraps the ends (one cycle).

    Parameters
    ----------
    y : numpy.ndarray
        The signal, evenly sampled (e.g. a position [m]).
    dt : float
        Sample interval [s].
    periodic : bool
        Treat *y* as one period and wrap the differences around its ends.

    Returns
    -------
    numpy.ndarray
        dy/dt in the unit of *y* per second (e.g. [m/s]).
    """
    y = np.asarray(y, dtype=float)
    if periodic:
        return (np.roll(y, -1) - np.roll(y, 1)) / (2.0 * dt)
    if y.size <= BLOCK:
        return np.gradient(y, dt, edge_order=2)
    out = np.empty_like(y)                          # the same numbers as np.gradient, no temporaries
    np.subtract(y[2:], y[:-2], out=out[1:-1])
    out[1:-1] /= 2.0 * dt
    out[0] = (-1.5 * y[0] + 2.0 * y[1] - 0.5 * y[2]) / dt
    out[-1] = (0.5 * y[-3] - 2.0 * y[-2] + 1.5 * y[-1]) / dt
    return out


def noise_gains(order: int, cutoff_hz: float, sample_rate: float, n_freq: int = 8192) -> tuple[float, float]:
    """RMS gains of white noise through the zero-phase filter: (passed, removed).

    For unit white noise, the filtered output has RMS ``sqrt(mean |H|^4)`` and
    the residual X - X_hat has RMS ``sqrt(mean (1 - |H|^2)^2)``, both averaged
    over 0..Nyquist (|H|^2 is the forward-backward response).

    Parameters
    ----------
    order : int
        Order of the Butterworth filter.
    cutoff_hz : float
        Cut-off frequency [Hz].
    sample_rate : float
        Sampling rate [Hz].
    n_freq : int
        Number of frequencies between 0 and Nyquist the gains are averaged over.

    Returns
    -------
    (float, float)
        RMS gains (dimensionless) of the noise passed by the filter and of the noise it removes.
    """
    from scipy import signal  # scipy: loaded where a record is filtered, not by the commands' --help
    sos = butter_sos(order, cutoff_hz, sample_rate)
    _, h = signal.sosfreqz(sos, worN=n_freq, fs=sample_rate)
    h2 = np.abs(h) ** 2
    return float(np.sqrt(np.mean(h2 ** 2))), float(np.sqrt(np.mean((1.0 - h2) ** 2)))


@dataclasses.dataclass(frozen=True, eq=False)
class FilteredRecord:
    """A filtered rig record: position, velocity, acceleration and force on the original time base.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    x : numpy.ndarray
        Filtered rod position [m].
    F : numpy.ndarray
        Filtered force [N], negative in compression.
    cutoff_hz : float
        Cut-off frequency of the force filter [Hz].
    order : int
        Order of the Butterworth filter.
    position_cutoff_hz : float
        Cut-off frequency of the position filter [Hz].
    """
    t: np.ndarray
    x: np.ndarray
    F: np.ndarray
    cutoff_hz: float
    order: int
    position_cutoff_hz: float

    @functools.cached_property
    def v(self) -> np.ndarray:
        """Velocity from the filtered position (computed when first asked for: a long record that is only
        cycle-averaged never holds it)."""
        return derivative(self.x, float(self.t[-1] - self.t[0]) / (self.t.size - 1))

    @functools.cached_property
    def a(self) -> np.ndarray:
        """Acceleration from the velocity (computed when first asked for: a long record need not hold it)."""
        return derivative(self.v, float(self.t[-1] - self.t[0]) / (self.t.size - 1))

    @property
    def sample_rate(self) -> float:
        return 1.0 / float(np.median(np.diff(self.t)))

    def columns(self) -> dict[str, np.ndarray]:
        return {"t_s": self.t, "x_m": self.x, "v_mps": self.v, "F_N": self.F}


def filter_record(t: np.ndarray, x: np.ndarray, F: np.ndarray, cutoff_hz: float, order: int = THESIS_ORDER,
                  *, position_cutoff_hz: float | None = None, periodic: bool = False) -> FilteredRecord:
    """Filter force and position with a zero-phase low-pass; derive v and a from the filtered x.

    The position uses the force's cut-off unless *position_cutoff_hz* is given
    (position holds far less high-frequency content than force, and its noise
    is amplified by differentiation). A *periodic* record (one cycle) is filtered
    as the middle of three copies of itself, so that its ends see the cycle that
    comes before and after them rather than the filter's padding.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s], evenly spaced.
    x : numpy.ndarray
        Rod position [m].
    F : numpy.ndarray
        Force [N].
    cutoff_hz : float
        Cut-off frequency of the force filter [Hz] (and of the position's, unless *position_cutoff_hz*).
    order : int
        Order of the Butterworth filter.
    position_cutoff_hz : float, optional
        Cut-off frequency of the position filter [Hz] (None: *cutoff_hz*).
    periodic : bool
        The record is one period of a periodic motion (it closes on its first sample).
    """
    t = np.asarray(t, dtype=float)
    fs = (t.size - 1) / float(t[-1] - t[0])
    fx = float(cutoff_hz if position_cutoff_hz is None else position_cutoff_hz)
    n = t.size

    def filt(y: np.ndarray, fc: float) -> np.ndarray:
        if not periodic:
            return lowpass(y, fs, fc, order)
        return lowpass(np.tile(np.asarray(y, dtype=float), 3), fs, fc, order)[n:2 * n]
    xf = filt(x, fx)
    Ff = filt(F, cutoff_hz)
    return FilteredRecord(t, xf, Ff, float(cutoff_hz), int(order), fx)


def filter_measurement(m, cutoff_hz: float = THESIS_CUTOFF_HZ, order: int = THESIS_ORDER, *,
                       position_cutoff_hz: float | None = None) -> FilteredRecord:
    """:func:`filter_record` of a :class:`~damperlab.measurements.measurement.Measurement`.

    Parameters
    ----------
    m : Measurement
        The rig record.
    cutoff_hz : float
        Cut-off frequency of the force filter [Hz] (default the thesis' 220 Hz, Section 3.4.1).
    order : int
        Order of the Butterworth filter (default 2, as the thesis).
    position_cutoff_hz : float, optional
        Cut-off frequency of the position filter [Hz] (None: *cutoff_hz*).
    """
    return filter_record(m.t, m.x, m.F, cutoff_hz, order, position_cutoff_hz=position_cutoff_hz)
