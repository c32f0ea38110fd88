"""Model against measurement: E_RMS (5.8), E_NRMS (5.7) and E_NRMS against frequency (Fig. 5.7).

:func:`compare_with_model` drives the damper model with the measured
(filtered) rod position, so that model and measurement share one time base,
and compares the forces sample by sample.
"""
from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..errors import DamperlabError, MeasurementWarning, warn
from ..excitation import Trajectory
from ..measurements.filtering import THESIS_CUTOFF_HZ, THESIS_ORDER, filter_record
from ..measurements.processing import averaged_cycle
from ..plotting import axes, draw_comparison
from ..solve import default_dt, simulate


def _pair(measured, predicted) -> tuple[np.ndarray, np.ndarray]:
    m = np.asarray(measured, dtype=float)
    p = np.asarray(predicted, dtype=float)
    if m.shape != p.shape or m.ndim != 1 or m.size == 0:
        raise DamperlabError(f"measured and predicted forces must be 1-D arrays of one length, got shapes "
                             f"{m.shape} and {p.shape}")
    return m, p


def e_rms(measured, predicted) -> float:
    """(5.8): sqrt(mean (F_measured - F_model)^2) [N].

    Parameters
    ----------
    measured : array_like
        Measured force [N].
    predicted : array_like
        Model force at the same samples [N].

    Returns
    -------
    float
        E_RMS [N].
    """
    m, p = _pair(measured, predicted)
    return float(np.sqrt(np.mean((m - p) ** 2)))


def e_nrms(measured, predicted) -> float:
    """(5.7): E_RMS over the range of the measured force, max - min (a fraction, not per cent).

    Parameters
    ----------
    measured : array_like
        Measured force [N].
    predicted : array_like
        Model force at the same samples [N].

    Returns
    -------
    float
        E_NRMS, a fraction of the measured force range (dimensionless).
    """
    m, p = _pair(measured, predicted)
    span = float(m.max() - m.min())
    if span <= 0.0:
        raise DamperlabError("the measured force is constant, so E_NRMS (5.7) is undefined")
    return e_rms(m, p) / span


@dataclasses.dataclass(frozen=True, eq=False)
class Comparison:
    """Model and measurement on the measurement's time base (from *skip_s* on).

    Parameters
    ----------
    t : numpy.ndarray
        Time of the measurement's samples [s].
    x : numpy.ndarray
        Filtered measured position [m].
    F_measured : numpy.ndarray
        Filtered measured force [N].
    F_model : numpy.ndarray
        Model force interpolated onto *t* [N].
    e_rms : float
        E_RMS of (5.8) [N].
    e_nrms : float
        E_NRMS of (5.7), a fraction of the measured force range (not per cent).
    cutoff_hz : float
        Low-pass cut-off of the force [Hz].
    position_cutoff_hz : float
        Low-pass cut-off of the position [Hz].
    order : int
        Order of the Butterworth filter.
    freq_hz : float, optional
        Excitation frequency of the run [Hz], from its metadata (None: they give none).
    warnings : tuple of str
        Warnings of the filtering and the simulation.
    """
    t: np.ndarray
    x: np.ndarray
    F_measured: np.ndarray          # filtered measured force
    F_model: np.ndarray
    e_rms: float
    e_nrms: float
    cutoff_hz: float
    position_cutoff_hz: float
    order: int
    freq_hz: float | None
    warnings: tuple[str, ...] = ()

    def summary(self) -> dict:
        return {"e_rms_N": self.e_rms, "e_nrms": self.e_nrms, "cutoff_hz": self.cutoff_hz,
                "position_cutoff_hz": self.position_cutoff_hz, "order": self.order,
                "freq_hz": self.freq_hz, "samples": int(self.t.size), "t_from_s": float(self.t[0]),
                "warnings": list(self.warnings)}

    def plot(self, ax: Any = None, *, title: str = "") -> Any:
        """Measured (filtered) and model force against time; returns the Figure and writes nothing.

        Parameters
        ----------
        ax : Axes, optional
            Axes to draw on (None: a new figure).
        title : str
            Title of the axes.
        """
        fig, ax = axes(ax, (9, 3.8))
        return draw_comparison(self, ax, title=title)

#: how far the measured position may leave 0..x_max (sensor noise at the ends of a full stroke) before it is refused
STROKE_SLACK_M = 0.5e-3
#: positions are kept this far inside the stroke ends, so that the model's spline through them stays inside
END_MARGIN_M = 1e-6
#: default position cut-off of the comparison: the rig's controller has 32 Hz bandwidth (Section 3.1), so the ram
#: position holds nothing but excitation harmonics below it, and LVDT noise above it would enter the model's velocity
POSITION_CUTOFF_HZ = 50.0


#: cycles the model runs before the one compared with a record of one averaged cycle: it starts at rest, and the
#: default processing leaves one start-up cycle out of the average, so two settle it with a cycle to spare
SETTLE_CYCLES = 2
#: the model's last two cycles may differ by this fraction of its force range (RMS) before the comparison says
#: that the model has not reached its steady state (1 %: a tenth of a fair E_NRMS, Section 5.3)
STEADY_TOLERANCE = 0.01


def within_stroke(x: np.ndarray, x_max: float, label: str) -> tuple[np.ndarray, list[str]]:
    """Map noise-sized excursions beyond the stroke ends back inside (reported); refuse larger ones.

    The map is affine (a shift and a scale within about 1e-5 of one), so that
    it makes no kink in the velocity the model sees, as clipping would.
    """
    lo, hi = float(x.min()), float(x.max())
    worst = max(-lo, hi - x_max)
    if worst > STROKE_SLACK_M:
        where = f"{lo * 1e3:.2f} mm" if -lo >= hi - x_max else f"{hi * 1e3:.2f} mm"
        raise DamperlabError(f"{label}: the measured position reaches {where}, outside the damper's stroke "
                             f"0..{x_max * 1e3:.1f} mm by more than {STROKE_SLACK_M * 1e3:g} mm; x must be the "
                             "compression from full extension (check the LVDT offset and sign)")
    if lo >= END_MARGIN_M and hi <= x_max - END_MARGIN_M:
        return x, []
    new_lo, new_hi = max(lo, END_MARGIN_M), min(hi, x_max - END_MARGIN_M)
    mapped = new_lo + (x - lo) * ((new_hi - new_lo) / (hi - lo))
    warnings = []
    if worst > 0.0:
        warnings.append(warn(f"the filtered position leaves the stroke by up to {worst * 1e3:.3f} mm (sensor noise at "
                        f"the stroke ends); it was shifted and scaled by {abs(1 - (new_hi - new_lo) / (hi - lo)):.1e} "
                        "to lie inside 0..x_max for the model", MeasurementWarning))
    return mapped, warnings


def compare_with_model(measurement, params, *, cutoff_hz: float | None = None, order: int = THESIS_ORDER,
                       position_cutoff_hz: float | None = POSITION_CUTOFF_HZ, skip_s: float = 0.0,
                       dt: float | None = None, solver: str = "rk4") -> Comparison:
    """Drive *params* with the filtered measured position and compare forces (5.7)-(5.8).

    The force is filtered at *cutoff_hz* (default the thesis' 220 Hz), the
    position at *position_cutoff_hz* (default 50 Hz, see ``POSITION_CUTOFF_HZ``;
    None: the force's cut-off). The model starts at rest in static
    equilibrium at the first measured position; *skip_s* leaves the first
    seconds out of the comparison (the start-up transient).

    A record of one averaged cycle (``damperlab process --out``,
    :func:`~damperlab.measurements.processing.averaged_cycle`) is filtered as one
    period and compared over that cycle with the model's steady-state cycle:
    the model runs the cycle ``SETTLE_CYCLES`` times first, from rest, and
    says so in the warnings if its last two cycles still differ.

    Parameters
    ----------
    measurement : damperlab.measurements.Measurement
        The measured record; its filtered position drives the model.
    params : DamperParams
        The damper to simulate.
    cutoff_hz : float, optional
        Low-pass cut-off of the force [Hz] (None: the thesis' 220 Hz for a record, and for one averaged cycle
        the filter it went through before, not applied again).
    order : int
        Order of the Butterworth filter.
    position_cutoff_hz : float, optional
        Low-pass cut-off of the position [Hz] (default 50 Hz; None: *cutoff_hz*).
    skip_s : float
        Time left out of the comparison at the start [s] (the start-up transient).
    dt : float, optional
        Step of the model [s] (None: the model's default step).
    solver : str
        Integrator of :func:`damperlab.simulate` (e.g. "rk4").
    """
    one = averaged_cycle(measurement)
    if one is not None:
        if skip_s:
            raise DamperlabError(f"{measurement.label} holds one averaged cycle, compared with the model's "
                                 f"steady-state cycle; skip {skip_s!r} s has no start-up transient to leave out "
                                 "(give none)")
        return _compare_cycle(measurement, one, params, cutoff_hz, order, position_cutoff_hz, dt, solver)
    if cutoff_hz is None:
        cutoff_hz = THESIS_CUTOFF_HZ
    rec = filter_record(measurement.t, measurement.x, measurement.F, cutoff_hz, order,
                        position_cutoff_hz=position_cutoff_hz)
    if not (0.0 <= skip_s < measurement.duration):
        raise DamperlabError(f"skip {skip_s!r} s must lie between 0 and the record length {measurement.duration:.4g} s")
    step = default_dt(params) if dt is None else dt
    x, warnings = within_stroke(rec.x, params.x_max, measurement.label)
    traj = Trajectory(rec.t, x, label=f"measured position of {measurement.label}")
    res = simulate(params, traj, dt=step, solver=solver)
    t_model = res.t + rec.t[0]
    F_model = np.interp(rec.t, t_model, res.F)
    keep = (rec.t >= rec.t[0] + skip_s) & (rec.t <= t_model[-1])
    Fm, Fp = rec.F[keep], F_model[keep]
    return Comparison(rec.t[keep], rec.x[keep], Fm, Fp, e_rms(Fm, Fp), e_nrms(Fm, Fp), float(cutoff_hz),
                      rec.position_cutoff_hz, int(order),
                      measurement.excitation_frequency(), tuple(warnings) + tuple(res.warnings))




def _compare_cycle(m, one, params, cutoff_hz: float | None, order: int, position_cutoff_hz: float | None,
                   dt: float | None, solver: str) -> Comparison:
    """One averaged cycle against the model's cycle after ``SETTLE_CYCLES`` cycles from rest, the cycle's filters
    applied as one period (a force filtered before and no *cutoff_hz* given: its force as it is)."""
    before = one.record(m)
    if cutoff_hz is None and before is not None:
        fc = position_cutoff_hz if position_cutoff_hz is not None else before.position_cutoff_hz
        rec = dataclasses.replace(before, x=filter_record(m.t, m.x, m.F, fc, order, periodic=True).x,
                                  position_cutoff_hz=float(fc))
    else:
        rec = filter_record(m.t, m.x, m.F, THESIS_CUTOFF_HZ if cutoff_hz is None else cutoff_hz, order,
                            position_cutoff_hz=position_cutoff_hz, periodic=True)
    step = default_dt(params) if dt is None else dt
    x, warnings = within_stroke(rec.x, params.x_max, m.label)
    n = x.size
    period = 1.0 / one.freq
    h = period / n                                    # the cycle's sample step (it spans one period)
    reps = SETTLE_CYCLES + 1
    tt = np.arange(reps * n + 1) * h                  # the cycle repeated, closed on its first sample
    traj = Trajectory(tt, np.append(np.tile(x, reps), x[0]),
                      label=f"measured cycle of {m.label}, repeated {reps} times")
    res = simulate(params, traj, dt=step, solver=solver)
    tc = np.arange(n) * h
    F_model = np.interp(SETTLE_CYCLES * period + tc, res.t, res.F)
    F_before = np.interp((SETTLE_CYCLES - 1) * period + tc, res.t, res.F)
    span = float(np.ptp(F_model))
    drift = e_rms(F_before, F_model) / span if span > 0 else 0.0
    if drift > STEADY_TOLERANCE:
        warnings.append(warn(f"{m.label}: the model's cycle {reps} differs from cycle {SETTLE_CYCLES} by {drift:.1%} "
                             f"of its force range (RMS): it has not reached its steady state, and E_NRMS carries "
                             "the rest of its start-up transient", MeasurementWarning))
    Fm = rec.F
    return Comparison(rec.t, rec.x, Fm, F_model, e_rms(Fm, F_model), e_nrms(Fm, F_model), float(rec.cutoff_hz),
                      rec.position_cutoff_hz, int(rec.order), one.freq, tuple(warnings) + tuple(res.warnings))
