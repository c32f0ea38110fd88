"""Ride comfort: the ISO 2631-1 Wk weighting of vertical acceleration (Section 6.2.3).

Two versions of the weighting:

``zuo``
    The fifth-order continuous fit (6.22) by Zuo et al., which the thesis uses.
``wk``
    The exact Wk of ISO 2631-1:1997, Annex A: the product of the band limits
    (high pass f1 = 0.4 Hz, low pass f2 = 100 Hz, both Butterworth of order 2),
    the acceleration-velocity transition (f3 = f4 = 12.5 Hz, Q4 = 0.63) and the
    upward step (f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91).

:func:`weight` filters a sampled acceleration with either; the filter is the
bilinear transform of the continuous one (frequency warping below 2 % at
80 Hz for the 1 kHz sampling of a ride).
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import DamperlabError

# (6.22): W(s) = (87.72 s^4 + 1138 s^3 + 11336 s^2 + 5453 s + 5509) / (s^5 + 92.69 s^4 + ...)
ZUO_NUM = np.array([87.72, 1138.0, 11336.0, 5453.0, 5509.0])
ZUO_DEN = np.array([1.0, 92.69, 2549.83, 25969.0, 81057.0, 79783.0])

# ISO 2631-1:1997 Table A.2, weighting Wk (frequencies in Hz)
WK_CONSTANTS = {"f1": 0.4, "f2": 100.0, "f3": 12.5, "f4": 12.5, "Q4": 0.63,
                "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91}

# ISO 2631-1:1997 Table 3: Wk at the one-third-octave band centres (factor), for checking
ISO_TABLE_HZ = np.array([0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0,
                         12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0])
ISO_TABLE_WK = np.array([0.418, 0.459, 0.477, 0.482, 0.484, 0.494, 0.531, 0.631, 0.804, 0.967, 1.039,
                         1.054, 1.036, 0.988, 0.902, 0.768, 0.636, 0.513, 0.405, 0.314, 0.246, 0.186,
                         0.132])


def wk_tf() -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator (descending powers of s) of the exact ISO 2631-1 Wk."""
    k = WK_CONSTANTS
    w1, w2, w3, w4, w5, w6 = (2 * math.pi * k[f] for f in ("f1", "f2", "f3", "f4", "f5", "f6"))
    sq2 = math.sqrt(2.0)
    parts = [  # (numerator, denominator) of each factor
        ([1.0, 0.0, 0.0], [1.0, sq2 * w1, w1 ** 2]),                          # Hh = s^2/(s^2 + sqrt2 w1 s + w1^2)
        ([w2 ** 2], [1.0, sq2 * w2, w2 ** 2]),                                # Hl
        ([w4 ** 2 / w3, w4 ** 2], [1.0, w4 / k["Q4"], w4 ** 2]),              # Ht = (1 + s/w3)/(1 + s/(Q4 w4) + s^2/w4^2)
        ([1.0, w5 / k["Q5"], w5 ** 2], [1.0, w6 / k["Q6"], w6 ** 2]),      # Hs = (w5/w6)^2 (1 + s/(Q5 w5) + s^2/w5^2)
    ]                                                                         #      / (1 + s/(Q6 w6) + s^2/w6^2)
    num, den = np.array([1.0]), np.array([1.0])
    for n, d in parts:
        num, den = np.polymul(num, n), np.polymul(den, d)
    return num, den


def zuo_tf() -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator of Zuo's fit (6.22)."""
    return ZUO_NUM.copy(), ZUO_DEN.copy()


_TFS = {"zuo": zuo_tf, "wk": wk_tf}


def _tf(which: str) -> tuple[np.ndarray, np.ndarray]:
    if which not in _TFS:
        raise DamperlabError(f"comfort weighting {which!r} is unknown; choose one of: {', '.join(_TFS)}")
    return _TFS[which]()


def gain(freq, which: str = "zuo") -> np.ndarray:
    """|W(j 2 pi f)| of a weighting at frequencies *freq* (Hz).

    Parameters
    ----------
    freq : array_like
        Frequencies [Hz].
    which : {"zuo", "wk"}
        The weighting: "zuo" the fit (6.22) the thesis uses, "wk" the exact ISO 2631-1 Wk.

    Returns
    -------
    numpy.ndarray
        The gain (dimensionless).
    """
    num, den = _tf(which)
    s = 2j * np.pi * np.asarray(freq, dtype=float)
    return np.abs(np.polyval(num, s) / np.polyval(den, s))


def gain_table(freqs=ISO_TABLE_HZ) -> list[tuple[float, float, float, float]]:
    """Rows (f Hz, exact Wk, Zuo fit, fit error %) at the third-octave frequencies 0.5 to 80 Hz.

    Parameters
    ----------
    freqs : sequence of float
        Frequencies [Hz] (default: the third-octave frequencies 0.5 to 80 Hz).
    """
    wk, zuo = gain(freqs, "wk"), gain(freqs, "zuo")
    return [(float(f), float(a), float(b), float(100 * (b / a - 1))) for f, a, b in zip(freqs, wk, zuo, strict=False)]


def weight(acc: np.ndarray, fs: float, which: str = "zuo") -> np.ndarray:
    """The weighted acceleration W(s) * acc of a signal sampled at *fs* Hz (bilinear transform).

    Parameters
    ----------
    acc : numpy.ndarray
        Vertical acceleration, evenly sampled [m/s^2].
    fs : float
        Sampling rate [Hz], at least 320 Hz.
    which : {"zuo", "wk"}
        The weighting: "zuo" the fit (6.22), "wk" the exact ISO 2631-1 Wk.

    Returns
    -------
    numpy.ndarray
        The weighted acceleration [m/s^2].
    """
    from scipy import signal
    num, den = _tf(which)
    if fs < 4 * 80.0:
        raise DamperlabError(f"sampling rate {fs:g} Hz is too low for comfort weighting; it must be at least 320 Hz")
    z, p, k = signal.tf2zpk(num, den)
    zd, pd, kd = signal.bilinear_zpk(z, p, k, fs)
    return signal.sosfilt(signal.zpk2sos(zd, pd, kd), np.asarray(acc, dtype=float))


__all__ = ["ZUO_NUM", "ZUO_DEN", "WK_CONSTANTS", "ISO_TABLE_HZ", "ISO_TABLE_WK", "wk_tf", "zuo_tf",
           "gain", "gain_table", "weight"]
