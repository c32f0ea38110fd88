"""The limits a trajectory is checked against before the ram moves (Section 3.1, panel 5 of Fig. 3.4, Fig. 3.3).

Coordinates: a trajectory is the damper compression x(t) [m] measured from the damper's maximum length
L_max (the model's x, Section 4.1); the rig follows the ram command r(t) = x(t) + offset, where the
offset is fixed when the damper is installed (:class:`DamperDimensions`).

Every trajectory is previewed and checked before the ram moves (:func:`check_trajectory`):

1. damper stroke: S = L_max - L_min from the entered dimensions (Section 3.3, step 1), less a margin
   at each end;
2. ram stroke: 0..250 mm (Table 3.1);
3. ram speed: the supply limit, min(Q/A, 0.58 m/s) (Section 3.1);
4. ram acceleration: (supply force - load-cell range) / moving mass;
5. controller bandwidth: a periodic trajectory faster than 32 Hz (Section 3.1);
6. force: the damper model's predicted force within the +-10 kN load cell.

A refusal is one :class:`LimitError` line naming the limit, the value and where (time) it is exceeded.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from ..analysis.characteristics import pvp_from_model
from ..excitation import Excitation, Sine
from ..plotting.rig import plot_preview
from ..solve import simulate
from .dimensions import DamperDimensions
from .interface import LimitError, RigLimits

#: a predicted force within this fraction of the load cell's range passes (the rest is headroom for noise)
FORCE_FRACTION = 1.0


def sample(exc: Excitation, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorised x, v, a of *exc* at *t*.

    Parameters
    ----------
    exc : damperlab.excitation.Excitation
        The trajectory (a resolved sine samples in closed form, any other through its spline).
    t : numpy.ndarray
        Sample times [s].

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, numpy.ndarray)
        Damper compression [m], rod velocity [m/s] and acceleration [m/s^2] at *t*.
    """
    t = np.asarray(t, dtype=float)
    if isinstance(exc, Sine):
        assert exc.x_mid is not None
        w = 2.0 * math.pi * exc.freq
        c, s = np.cos(w * t), np.sin(w * t)
        return exc.x_mid - exc.amplitude * c, exc.amplitude * w * s, exc.amplitude * w * w * c
    sp = exc._spline()
    return sp(t), sp(t, 1), sp(t, 2)


# ---- preview and checks ------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Preview:
    """Panel 5 of Fig. 3.4: the trajectory sampled at the rig's rate, with its predicted force.

    Parameters
    ----------
    excitation : damperlab.excitation.Excitation
        The trajectory previewed.
    t : numpy.ndarray
        Sample times at the rig's rate [s].
    x : numpy.ndarray
        Damper compression from L_max [m].
    v : numpy.ndarray
        Rod velocity [m/s].
    a : numpy.ndarray
        Rod acceleration [m/s^2].
    ram : numpy.ndarray
        Ram position r = x + offset [m].
    force : numpy.ndarray, optional
        Predicted damper force [N] (None: not predicted).
    checks : tuple of (str, float, float, str)
        Each limit checked: (limit, peak value, allowed value, unit).
    """
    excitation: Excitation
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    ram: np.ndarray
    force: np.ndarray | None
    checks: tuple[tuple[str, float, float, str], ...]   # (limit, peak value, allowed, unit)

    def summary(self) -> dict[str, Any]:
        return {"trajectory": self.excitation.describe(), "duration_s": float(self.t[-1]),
                "checks": [{"limit": n, "peak": p, "allowed": a, "unit": u} for n, p, a, u in self.checks]}

    def plot(self, fig: Any = None, title: str = "") -> Any:
        """The trajectory and its predicted force; returns the Figure and writes nothing.

        Parameters
        ----------
        fig : Figure, optional
            Figure to draw into (None: a new one).
        title : str
            Title of the figure.
        """
        return plot_preview(self, fig, title=title)


def _where(t: np.ndarray, beyond: np.ndarray, total: float) -> str:
    """Where a limit is first exceeded: 'first at t = 0.376 s of 5.000 s'."""
    k = int(np.argmax(beyond))
    return f"(first at t = {t[k]:.3f} s of {total:.3f} s)"


def check_trajectory(exc: Excitation, dims: DamperDimensions, limits: RigLimits | None = None, *,
                     params=None, fs: float = 2000.0, predict_force: bool = True) -> Preview:
    """Preview *exc* and check it against every limit (module docstring); raise :class:`LimitError`.

    Parameters
    ----------
    exc : damperlab.excitation.Excitation
        The trajectory: damper compression from L_max [m] against time [s].
    dims : DamperDimensions
        The installed damper's dimensions.
    limits : RigLimits, optional
        The rig's limits (None: Table 3.1).
    params : DamperParams, optional
        The damper model that predicts the force (None: no force check).
    fs : float
        Sampling rate of the preview [Hz].
    predict_force : bool
        Predict the force with *params* and check it against the load cell's range.
    """
    lim = limits or RigLimits()
    if getattr(exc, "x_mid", 0.0) is None:                    # an unresolved sine/triangle: about mid-stroke
        exc = exc.resolved(dims.mid * 2.0)  # type: ignore[attr-defined]
    name = exc.describe()
    total = exc.duration
    n = int(math.floor(total * fs + 1e-9)) + 1
    t = np.arange(n) / fs
    x, v, a = sample(exc, t)
    lo, hi = dims.x_range
    k = int(np.argmin(x)) if x.min() < lo - 1e-9 else (int(np.argmax(x)) if x.max() > hi + 1e-9 else -1)
    if k >= 0:
        raise LimitError("damper stroke", f"{name}: damper compression {x[k] * 1e3:.2f} mm "
                         f"{_where(t, (x < lo - 1e-9) | (x > hi + 1e-9), total)} "
                         f"leaves the permitted {lo * 1e3:.2f}..{hi * 1e3:.2f} mm (stroke S = {dims.stroke * 1e3:g} mm "
                         f"from L_max {dims.length_max * 1e3:g} - L_min {dims.length_min * 1e3:g} mm, margin "
                         f"{dims.margin * 1e3:g} mm)")
    r = x + dims.offset
    k = int(np.argmin(r)) if r.min() < -1e-9 else (int(np.argmax(r)) if r.max() > lim.ram_stroke + 1e-9 else -1)
    if k >= 0:
        raise LimitError("ram stroke", f"{name}: ram position {r[k] * 1e3:.2f} mm "
                         f"{_where(t, (r < -1e-9) | (r > lim.ram_stroke + 1e-9), total)} leaves the "
                         f"ram stroke 0..{lim.ram_stroke * 1e3:g} mm (Table 3.1)")
    k = int(np.argmax(np.abs(v)))
    if abs(v[k]) > lim.max_speed * (1 + 1e-9):
        raise LimitError("ram speed", f"{name}: ram speed {abs(v[k]):.3f} m/s "
                         f"{_where(t, np.abs(v) > lim.max_speed * (1 + 1e-9), total)} exceeds the supply "
                         f"limit {lim.max_speed:.2f} m/s (Section 3.1: pump {lim.flow_speed:.2f} m/s, servo valves "
                         f"{lim.servo_speed:.2f} m/s)")
    k = int(np.argmax(np.abs(a)))
    if abs(a[k]) > lim.max_acceleration * (1 + 1e-9):
        raise LimitError("ram acceleration", f"{name}: ram acceleration {abs(a[k]):.0f} m/s^2 "
                         f"{_where(t, np.abs(a) > lim.max_acceleration * (1 + 1e-9), total)} "
                         f"exceeds {lim.max_acceleration:.0f} m/s^2 (supply force {lim.stall_force / 1e3:.1f} kN less "
                         f"the {lim.load_cell_range / 1e3:g} kN load over {lim.moving_mass:g} kg)")
    period = getattr(exc, "period", None)
    if period and 1.0 / period > lim.bandwidth_hz:
        raise LimitError("bandwidth", f"{name}: frequency {1.0 / period:.3g} Hz over the whole run exceeds the "
                         f"controller's {lim.bandwidth_hz:g} Hz closed-loop bandwidth (Section 3.1)")
    checks = [("damper stroke", float(x.max() * 1e3), hi * 1e3, "mm"),
              ("ram stroke", float(r.max() * 1e3), lim.ram_stroke * 1e3, "mm"),
              ("ram speed", float(np.abs(v).max()), lim.max_speed, "m/s"),
              ("ram acceleration", float(np.abs(a).max()), lim.max_acceleration, "m/s^2")]
    force = None
    if params is not None and predict_force:
        force = predicted_force(exc, params, t)
        k = int(np.argmax(np.abs(force)))
        allowed = FORCE_FRACTION * lim.load_cell_range
        if abs(force[k]) > allowed:
            raise LimitError("force", f"{name}: predicted damper force {force[k] / 1e3:.2f} kN "
                             f"{_where(t, np.abs(force) > allowed, total)} "
                             f"exceeds the load cell's +-{allowed / 1e3:g} kN (Section 3.1; model {params.name})")
        checks.append(("force", float(abs(force[k]) / 1e3), allowed / 1e3, "kN"))
    return Preview(exc, t, x, v, a, r, force, tuple(checks))



def predicted_force(exc: Excitation, params, t: np.ndarray) -> np.ndarray:
    """The damper model's force along *exc* at *t* (damperlab.simulate, Section 5.1 step).

    Parameters
    ----------
    exc : damperlab.excitation.Excitation
        The trajectory; refused (:class:`LimitError`) where it leaves the model's stroke.
    params : DamperParams
        The damper model.
    t : numpy.ndarray
        Sample times [s].

    Returns
    -------
    numpy.ndarray
        The predicted damper force at *t* [N].
    """
    x_lo, x_hi = float(np.min(sample(exc, t)[0])), float(np.max(sample(exc, t)[0]))
    if x_lo < -1e-9 or x_hi > params.x_max + 1e-9:
        raise LimitError("model stroke", f"{exc.describe()}: damper compression {x_lo * 1e3:.2f}..{x_hi * 1e3:.2f} mm "
                         f"leaves the stroke 0..{params.x_max * 1e3:g} mm of the model {params.name}, so its force "
                         "cannot be predicted; enter the damper's dimensions to match")
    res = simulate(params, exc, out_dt=min(1e-3, exc.duration / 10))
    return np.interp(t, res.t, res.F)



# ---- Fig. 3.3 -------------------------------------------------------------------------------------------------
def force_limited_speed(params, amplitude: float, limits: RigLimits | None = None,
                        n: int = 6) -> tuple[float | None, float]:
    """Peak speed at which the model's sine force at *amplitude* reaches the load cell's range (None if never
    below the rig's speed limit) and the largest |F| at the speed limit [N].

    Parameters
    ----------
    params : DamperParams
        The damper model.
    amplitude : float
        Sine amplitude [m].
    limits : RigLimits, optional
        The rig's limits (None: Table 3.1).
    n : int
        Speeds sampled up to the rig's speed limit.

    Returns
    -------
    (float or None, float)
        The force-limited peak speed [m/s] (None: none below the speed limit) and the largest |F| there [N].
    """
    lim = limits or RigLimits()
    speeds = np.linspace(lim.max_speed / n, lim.max_speed, n)
    pvp = pvp_from_model(params, [float(v / (2 * math.pi * amplitude)) for v in speeds], amplitude)
    peak = np.zeros(n)
    for f, F in zip(pvp.freq, pvp.F, strict=True):
        k = int(np.argmin(np.abs(speeds / (2 * math.pi * amplitude) - f)))
        peak[k] = max(peak[k], abs(F))
    if peak[-1] < lim.load_cell_range:
        return None, float(peak[-1])
    k = int(np.argmax(peak >= lim.load_cell_range))
    if k == 0:
        return float(speeds[0] * lim.load_cell_range / max(peak[0], 1.0)), float(peak[-1])
    v = float(np.interp(lim.load_cell_range, peak[k - 1:k + 1], speeds[k - 1:k + 1]))
    return v, float(peak[-1])



__all__ = ["Preview", "check_trajectory", "sample", "predicted_force", "force_limited_speed", "FORCE_FRACTION"]
