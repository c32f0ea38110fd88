"""Performance measures of a ride (Section 6.2.3, Tables 6.3 and 6.4) and the signals' PSDs (Fig. 6.10).

- RMS sprung acceleration z_s'' (6.18) and RMS weighted sprung acceleration
  z_sw'' = W(s) z_s'' with Zuo's fit (6.22), the thesis' measure; the exact
  ISO 2631-1 Wk value is reported beside it.
- Maximum suspension stroke Delta l = l_max - l_min (damper length).
- RMS tyre compression z_t = z_r - z_u.
- The equivalent linear damping of the ride, (6.20)-(6.21):
  d_eq = W / int(x'^2 dt), with W = -int(F x' dt) the dissipated energy, F the
  damper's own force (negative in compression) and x' = -l' its compression
  rate. The static preload does no net work over a ride that ends near where it
  started, so it is left in F.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from ..analysis.characteristics import equivalent_damping
from ..errors import DamperlabError
from .comfort import weight

# integrators.COLUMNS indices, spelled out to keep this module free of numba
T, Z_U, ALPHA, DZ_U, DALPHA, Z_R, DDZ_S, X, V, F, F_D, P_R, P_C, L, F_STOP = range(15)


def rms(a: np.ndarray) -> float:
    """Root mean square of *a*, in the unit of *a*.

    Parameters
    ----------
    a : numpy.ndarray
        A signal (any unit).
    """
    return float(np.sqrt(np.mean(np.square(a))))


def ride_metrics(data: np.ndarray, bike, dt: float, calc_time_s: float, duration: float, x_static: float,
                 damper, warnings: list[str]) -> dict[str, Any]:
    """The measures of Tables 6.3 / 6.4 and the ride's bookkeeping, as a flat dict.

    Parameters
    ----------
    data : numpy.ndarray
        The ride's signals, one row per vehicle step (columns of :data:`damperlab.vehicle.integrators.COLUMNS`, SI).
    bike : HalfBike
        The half motorbike.
    dt : float
        Step between the rows [s].
    calc_time_s : float
        Wall time of the ride's computation [s].
    duration : float
        Duration of the ride [s].
    x_static : float
        Static damper compression [m].
    damper : Damper
        The damper model (its stroke x_max [m]).
    warnings : list of str
        Warnings of the ride (not used: the metrics do not depend on them).
    """
    acc = data[:, DDZ_S]
    fs = 1.0 / dt
    l = data[:, L]
    f1, f2 = bike.natural_frequencies()
    return {
        "rms_sprung_acc_mps2": rms(acc),
        "rms_weighted_acc_mps2": rms(weight(acc, fs, "zuo")),
        "rms_weighted_acc_wk_mps2": rms(weight(acc, fs, "wk")),
        "max_suspension_stroke_m": float(l.max() - l.min()),
        "rms_tyre_compression_m": rms(data[:, Z_R] - data[:, Z_U]),
        "calc_time_s": calc_time_s,
        "real_time_factor": duration / calc_time_s if calc_time_s > 0 else float("inf"),
        "ride_duration_s": duration,
        "natural_frequencies_hz": [f1, f2],
        "equivalent_damping_nspm": _equivalent_damping(data, dt),
        "x_static_m": float(x_static),
        "x_max_m": float(damper.x_max),
        "x_range_m": [float(data[:, X].min()), float(data[:, X].max())],
        "stroke_exceeded": bool(data[:, X].min() < 0 or data[:, X].max() > damper.x_max),
        "max_stop_force_N": float(np.abs(data[:, F_STOP]).max()),
    }


def _equivalent_damping(data: np.ndarray, dt: float) -> float | None:
    """(6.21) of the ride; None when the damper never moved (a level road), where it is undefined."""
    try:
        return equivalent_damping(data[:, X], data[:, V], data[:, F], dt, closed=False)
    except DamperlabError:
        return None


def _welch(sig: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    from scipy import signal
    nper = int(min(len(sig), 2 ** int(np.log2(10.0 * fs))))        # ~8 s segments: 0.12 Hz resolution
    f, p = signal.welch(sig, fs=fs, nperseg=nper, detrend="constant")
    return f[1:], p[1:]


def signal_psds(res) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Welch PSDs of the three performance signals of Fig. 6.10 (plus the weighted acceleration).

    Parameters
    ----------
    res : RideResult
        A ride.

    Returns
    -------
    dict of str to (numpy.ndarray, numpy.ndarray)
        Per signal (frequency [Hz], PSD): accelerations in (m/s^2)^2/Hz, travels in m^2/Hz.
    """
    d = res.data
    fs = 1.0 / float(d[1, T] - d[0, T])
    acc = d[:, DDZ_S]
    return {
        "sprung_acc": _welch(acc, fs),                               # (m/s^2)^2/Hz
        "weighted_sprung_acc": _welch(weight(acc, fs, "zuo"), fs),
        "suspension_travel": _welch(d[:, L] - d[0, L], fs),          # m^2/Hz
        "tyre_compression": _welch(d[:, Z_R] - d[:, Z_U], fs),       # m^2/Hz
    }


__all__ = ["rms", "ride_metrics", "signal_psds"]
