"""Winter's cut-off frequency residual analysis (Section 3.4.1, (3.1), Fig. 3.5).

The residual (3.1) ``R(f_co) = sqrt(mean (X - X_hat(f_co))^2)`` between a
signal and its zero-phase Butterworth low-pass is computed over a range of
cut-offs (and, for the figure, of filter orders). Where the filter only
removes noise, R falls along a nearly straight line; Winter fits that *noise
line* on the high-frequency part and reads its intercept at 0 Hz as the RMS of
the noise. The automatic cut-off is where the residual curve comes down to the
height of that intercept: there the signal distortion and the noise let
through are about equal.

The two figures the thesis quotes at its chosen filter (3.2 N signal
distortion, 3.5 N passed noise at 220 Hz, 2nd order, Section 3.4.1) are
computed here in quadrature rather than read off the graph: noise and signal
distortion are uncorrelated, so at a cut-off f_co

    R(f_co)^2 = distortion^2 + (sigma * g_removed(f_co))^2,
    passed noise = sigma * g_passed(f_co),

with g_removed, g_passed the white-noise gains of the same digital filter
(:func:`damperlab.measurements.filtering.noise_gains`) and sigma the noise RMS fitted
to the residual on the high-frequency band with that exact white-noise shape.
(Winter's straight line is a few per cent high as a noise estimate: the pure
noise residual is slightly concave, about sqrt(1 - f/f_Nyquist); the line's
intercept is kept for the figure and the cut-off, as in the thesis.)
"""
from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..errors import DamperlabError, MeasurementWarning, warn
from ..plotting import plot_residual
from .filtering import THESIS_ORDER, lowpass, noise_gains

#: part of the Nyquist band on which the noise line is fitted (signal content must lie below it)
DEFAULT_FIT_BAND = (0.4, 0.8)
DEFAULT_N_CUTOFFS = 200
#: a longer record is analysed on its middle this many samples (R of (3.1) is an RMS: a block of a million
#: samples estimates it to about 0.1 %, and 200 filter runs over ten million samples would take minutes)
MAX_ANALYSIS_SAMPLES = 1_000_000


def residual(y: np.ndarray, sample_rate: float, cutoff_hz: float, order: int = THESIS_ORDER) -> float:
    """R(f_co) of (3.1): the RMS difference between *y* and its zero-phase low-pass.

    Parameters
    ----------
    y : numpy.ndarray
        The signal X of (3.1), evenly sampled (e.g. a force [N]).
    sample_rate : float
        Sampling rate [Hz].
    cutoff_hz : float
        Cut-off frequency f_co [Hz].
    order : int
        Order of the Butterworth filter.

    Returns
    -------
    float
        R(f_co), in the unit of *y*.
    """
    y = np.asarray(y, dtype=float)
    return float(np.sqrt(np.mean((y - lowpass(y, sample_rate, cutoff_hz, order)) ** 2)))


@dataclasses.dataclass(frozen=True, eq=False)
class ResidualAnalysis:
    """Result of :func:`residual_analysis`; all forces in the unit of the signal (N for a force).

    Parameters
    ----------
    sample_rate : float
        Sampling rate of the signal [Hz].
    cutoffs_hz : numpy.ndarray
        The grid of cut-off frequencies [Hz].
    orders : tuple of int
        Filter orders of the rows of *residuals*.
    residuals : numpy.ndarray
        R(f_co) of (3.1), shape (len(orders), len(cutoffs_hz)), in the unit of the signal (N for a force).
    order : int
        The order the noise line, the cut-off and the figures below refer to.
    fit_band_hz : (float, float)
        The band the noise line is fitted on [Hz].
    line_slope : float
        Slope of the noise line R = intercept + slope * f [signal unit/Hz, N/Hz for a force].
    line_intercept : float
        Winter's noise RMS estimate, the noise line at 0 Hz [signal unit].
    noise_rms : float
        Noise RMS fitted with the filter's own white-noise residual [signal unit].
    auto_cutoff_hz : float
        The automatic cut-off, where R comes down to the line's intercept [Hz].
    cutoff_hz : float
        The cut-off the figures below refer to, automatic or given [Hz].
    residual_at_cutoff : float
        R at *cutoff_hz* [signal unit].
    passed_noise_rms : float
        Noise let through the filter at *cutoff_hz* [signal unit].
    distortion_rms : float
        Signal distortion at *cutoff_hz* [signal unit].
    warnings : tuple of str
        Warnings of the analysis.
    """
    sample_rate: float
    cutoffs_hz: np.ndarray          # the cut-off grid
    orders: tuple[int, ...]         # filter orders of the rows of ``residuals``
    residuals: np.ndarray           # R(f_co) (3.1), shape (len(orders), len(cutoffs_hz))
    order: int                      # the order the noise line, cut-off and figures below refer to
    fit_band_hz: tuple[float, float]
    line_slope: float               # noise line R = intercept + slope * f  [unit/Hz]
    line_intercept: float           # Winter's noise RMS estimate: the line at 0 Hz
    noise_rms: float                # noise RMS fitted with the filter's own white-noise residual
    auto_cutoff_hz: float           # where R comes down to the line's intercept
    cutoff_hz: float                # the cut-off the figures below refer to (auto or given)
    residual_at_cutoff: float
    passed_noise_rms: float         # noise let through the filter at cutoff_hz
    distortion_rms: float           # signal distortion at cutoff_hz
    warnings: tuple[str, ...] = ()

    @property
    def nyquist_hz(self) -> float:
        return 0.5 * self.sample_rate

    def noise_line(self, f: np.ndarray) -> np.ndarray:
        """The noise line R = intercept + slope * f at the frequencies *f*, in the unit of the signal.

        Parameters
        ----------
        f : array_like
            Cut-off frequencies [Hz].
        """
        return self.line_intercept + self.line_slope * np.asarray(f, dtype=float)

    def residuals_for(self, order: int) -> np.ndarray:
        """R(f_co) of (3.1) over the cut-off grid for one analysed filter *order* (refused for another).

        Parameters
        ----------
        order : int
            A filter order among ``orders``.
        """
        if order not in self.orders:
            raise DamperlabError(f"order {order} was not analysed; analysed orders: {list(self.orders)}")
        return self.residuals[self.orders.index(order)]

    def summary(self) -> dict:
        return {"cutoff_hz": self.cutoff_hz, "auto_cutoff_hz": self.auto_cutoff_hz, "order": self.order,
                "noise_rms_N": self.noise_rms, "noise_line_intercept_N": self.line_intercept,
                "passed_noise_rms_N": self.passed_noise_rms, "distortion_rms_N": self.distortion_rms,
                "residual_at_cutoff_N": self.residual_at_cutoff, "fit_band_hz": list(self.fit_band_hz)}

    def plot(self, ax: Any = None, *, title: str = "", unit: str = "N") -> Any:
        """Residual against cut-off for each order, the noise line and the chosen cut-off (Fig. 3.5); returns the
        Figure and writes nothing (:func:`damperlab.plotting.plot_residual`).

        Parameters
        ----------
        ax : Axes, optional
            Axes to draw on (None: a new figure).
        title : str
            Title of the axes.
        unit : str
            Unit of the signal for the axis label (e.g. "N").
        """
        return plot_residual(self, ax, title=title, unit=unit)


def _first_crossing(f: np.ndarray, r: np.ndarray, level: float) -> float | None:
    """Lowest f where r comes down to *level* (linear interpolation), or None if it never is above it."""
    below = np.flatnonzero(r <= level)
    if below.size == 0 or below[0] == 0:
        return None if below.size == 0 else float(f[0])
    i = int(below[0])
    f0, f1, r0, r1 = f[i - 1], f[i], r[i - 1], r[i]
    return float(f0 + (r0 - level) * (f1 - f0) / (r0 - r1))


def residual_analysis(y: np.ndarray, sample_rate: float, *, order: int = THESIS_ORDER,
                      cutoff_hz: float | None = None, orders: tuple[int, ...] | None = None,
                      cutoffs_hz: np.ndarray | None = None,
                      fit_band: tuple[float, float] = DEFAULT_FIT_BAND) -> ResidualAnalysis:
    """Winter's residual analysis of signal *y* sampled at *sample_rate*.

    *order* is the filter order of the noise line, the automatic cut-off and
    the figures; *orders* adds curves for the figure (Fig. 3.5). *cutoff_hz*
    chooses the cut-off the distortion/noise figures refer to (default: the
    automatic one). *fit_band* is the part of the Nyquist band (fractions)
    the noise line is fitted on; the signal must have no content there.

    Parameters
    ----------
    y : numpy.ndarray
        The signal, evenly sampled (e.g. the measured force [N]).
    sample_rate : float
        Sampling rate [Hz].
    order : int
        Filter order of the noise line, the automatic cut-off and the figures.
    cutoff_hz : float, optional
        The cut-off the distortion and noise figures refer to [Hz] (None: the automatic one).
    orders : tuple of int, optional
        Further filter orders, as curves of the figure (Fig. 3.5).
    cutoffs_hz : numpy.ndarray, optional
        The grid of cut-off frequencies analysed [Hz] (None: a default grid up to Nyquist).
    fit_band : (float, float)
        The band the noise line is fitted on, as fractions of the Nyquist frequency; the signal must have no
        content there.
    """
    y = np.asarray(y, dtype=float)
    block_note = None
    if y.size > MAX_ANALYSIS_SAMPLES:
        a = (y.size - MAX_ANALYSIS_SAMPLES) // 2
        block_note = (f"residual analysis on the middle {MAX_ANALYSIS_SAMPLES:,} of the record's {y.size:,} samples "
                      f"(samples {a + 1:,} to {a + MAX_ANALYSIS_SAMPLES:,})")
        y = y[a:a + MAX_ANALYSIS_SAMPLES]
    nyq = 0.5 * sample_rate
    lo_frac, hi_frac = fit_band
    if not (0.0 < lo_frac < hi_frac < 1.0):
        raise DamperlabError(f"fit band {fit_band} must be two fractions of the Nyquist band, 0 < lo < hi < 1")
    if cutoffs_hz is None:
        cutoffs_hz = np.linspace(nyq / DEFAULT_N_CUTOFFS, 0.98 * nyq, DEFAULT_N_CUTOFFS)
    f = np.asarray(cutoffs_hz, dtype=float)
    orders = tuple(dict.fromkeys([int(order), *(orders or ())]))
    orders = tuple(sorted(orders))
    res = np.array([[residual(y, sample_rate, fc, o) for fc in f] for o in orders])
    r = res[orders.index(int(order))]
    band = (f >= lo_frac * nyq) & (f <= hi_frac * nyq)
    if np.count_nonzero(band) < 3:
        raise DamperlabError(f"the cut-off grid has fewer than 3 points in the fit band "
                             f"{lo_frac * nyq:g}-{hi_frac * nyq:g} Hz; give a wider grid")
    slope, intercept = np.polyfit(f[band], r[band], 1)
    g_rem = np.array([noise_gains(order, fc, sample_rate)[1] for fc in f[band]])
    noise = float(np.sqrt(np.sum(r[band] ** 2 * g_rem ** 2) / np.sum(g_rem ** 4)))
    warnings: list[str] = [block_note] if block_note else []
    auto = _first_crossing(f, r, intercept)
    if auto is None:
        # the residual stays above the line's intercept at every cut-off: no measurable white noise
        # (a noise-free or already filtered record); choosing the lowest cut-off would wipe out the signal
        why = (f"the residual never comes down to the noise line's intercept ({intercept:.3g}): the record holds no "
               "measurable white noise, so Winter's method finds no cut-off")
        if cutoff_hz is None:
            raise DamperlabError(f"{why}; give the cut-off (--cutoff HZ)")
        warnings.append(warn(why, MeasurementWarning))
        auto = float(f[-1])
    elif auto <= f[0]:
        warnings.append(warn("the residual never rises above the noise line's intercept: the record looks like "
                        "noise only, so the automatic cut-off is not meaningful", MeasurementWarning))
        auto = float(f[0])
    chosen = float(auto if cutoff_hz is None else cutoff_hz)
    r_c = residual(y, sample_rate, chosen, order)
    g_pass, g_rem_c = noise_gains(order, chosen, sample_rate)
    distortion = float(np.sqrt(max(r_c ** 2 - (noise * g_rem_c) ** 2, 0.0)))
    return ResidualAnalysis(sample_rate=float(sample_rate), cutoffs_hz=f, orders=orders, residuals=res,
                            order=int(order), fit_band_hz=(lo_frac * nyq, hi_frac * nyq),
                            line_slope=float(slope), line_intercept=float(intercept), noise_rms=noise,
                            auto_cutoff_hz=float(auto), cutoff_hz=chosen, residual_at_cutoff=r_c,
                            passed_noise_rms=noise * g_pass, distortion_rms=distortion,
                            warnings=tuple(warnings))
