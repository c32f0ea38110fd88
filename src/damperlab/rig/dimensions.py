"""The installed damper's dimensions and the trajectories placed within its stroke (Section 3.3, panels 2 and 4 of
Fig. 3.4): sine, smoothed triangle, step, a PVP's sines and a trajectory file.

Coordinates: a trajectory is the damper compression x(t) [m] measured from the damper's maximum length
L_max (the model's x, Section 4.1); the rig follows the ram command r(t) = x(t) + offset, where the
offset is fixed when the damper is installed (:class:`DamperDimensions`). What a trajectory must keep to is
checked by :func:`damperlab.rig.limits.check_trajectory`.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..errors import DamperlabError
from ..excitation import Sine, Step, Trajectory, Triangle
from ..measurements.measurement import Measurement
from ..measurements.processing import AVERAGED_KEY, averaged_cycle
from ..measurements.tables import BINARY_TABLE_SUFFIXES, MEASUREMENT_COLUMNS, read_table
from .interface import LimitError, RigLimits

#: the procedure's lowest (installation) ram position: 10 mm above the ram's bottom stop, so that a damper
#: preloaded at installation (step 6.4) can still be extended back to its maximum length during a test
INSTALL_POSITION = 0.010
#: step 6.4: lower the upper clamp 3 mm after mounting "to avoid damper rupture when extending the damper"
DEFAULT_PRELOAD = 0.003
#: margin kept from each end of the entered stroke. 0 by default: the thesis strokes its dampers over the
#: full stroke (Section 5.3); give one (--margin) to keep clear of the end stops
DEFAULT_MARGIN = 0.0


def _length(name: str, value: float) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise DamperlabError(f"damper dimension {name} = {value!r} m must be a finite length > 0")
    return v


@dataclasses.dataclass(frozen=True)
class DamperDimensions:
    """Panel 2 of Fig. 3.4: maximum and minimum damper length, the margin and the installation preload.

    Parameters
    ----------
    length_max : float
        Maximum (fully extended) damper length L_max [m].
    length_min : float
        Minimum (fully compressed) damper length L_min [m]; the stroke is S = L_max - L_min.
    margin : float
        Margin kept from each end of the stroke [m] (default 0: the full stroke, Section 5.3).
    preload : float
        Compression of the damper at installation [m] (step 6.4: 3 mm), below half the stroke and at least
        *margin*.
    ram_stroke : float
        Stroke of the rig's ram [m] (Table 3.1: 250 mm).
    install_position : float
        Ram position at installation [m] (10 mm above the bottom stop).
    """
    length_max: float
    length_min: float
    margin: float = DEFAULT_MARGIN
    preload: float = DEFAULT_PRELOAD
    ram_stroke: float = RigLimits().ram_stroke
    install_position: float = INSTALL_POSITION

    def __post_init__(self) -> None:
        _length("L_max", self.length_max)
        _length("L_min", self.length_min)
        for name in ("margin", "preload"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise DamperlabError(f"damper {name} = {v!r} m must be a finite length >= 0")
        if self.length_max <= self.length_min:
            raise LimitError("dimensions", f"damper dimensions inconsistent: maximum length "
                             f"{self.length_max * 1e3:g} mm is not above the minimum length {self.length_min * 1e3:g} mm")
        travel = self.ram_stroke - self.offset
        if self.stroke > travel:
            raise LimitError("dimensions", f"damper dimensions inconsistent: stroke S = L_max - L_min = "
                             f"{self.stroke * 1e3:g} mm is larger than the ram can travel with the damper installed "
                             f"({travel * 1e3:g} mm of the {self.ram_stroke * 1e3:g} mm ram stroke)")
        if 2 * self.margin >= self.stroke:
            raise LimitError("dimensions", f"damper margin {self.margin * 1e3:g} mm at each end leaves nothing of "
                             f"the stroke {self.stroke * 1e3:g} mm")
        if self.preload >= self.stroke / 2 or self.margin > self.preload:
            raise LimitError("dimensions", f"damper preload {self.preload * 1e3:g} mm must be below half the stroke "
                             f"{self.stroke * 1e3 / 2:g} mm and at least the margin {self.margin * 1e3:g} mm (the "
                             "damper is installed with the ram at its lowest position)")

    @property
    def stroke(self) -> float:
        """S = L_max - L_min (Section 3.3, step 1)."""
        return self.length_max - self.length_min

    @property
    def offset(self) -> float:
        """Ram position at which the damper is at L_max: x = r - offset."""
        return self.install_position - self.preload

    @property
    def x_range(self) -> tuple[float, float]:
        """Permitted damper compression [m]: the stroke less the margin at each end."""
        return self.margin, self.stroke - self.margin

    @property
    def ram_range(self) -> tuple[float, float]:
        lo, hi = self.x_range
        return max(lo + self.offset, 0.0), min(hi + self.offset, self.ram_stroke)

    @property
    def mid(self) -> float:
        """The start position of step 7: mid-stroke (damper compression [m])."""
        lo, hi = self.x_range
        return 0.5 * (lo + hi)

    @classmethod
    def from_damper(cls, params, *, length_max: float | None = None, length_min: float | None = None,
                    margin: float | None = None, preload: float | None = None) -> DamperDimensions:
        """Dimensions entered, or those of the damper set: L_max = L_ext (else 410 mm), L_min = L_max - x_max.

        Parameters
        ----------
        params : DamperParams
            The damper set (its L_ext [m] and x_max [m]).
        length_max : float, optional
            Maximum damper length [m] (None: the set's L_ext, else 0.410 m).
        length_min : float, optional
            Minimum damper length [m] (None: length_max - x_max).
        margin : float, optional
            Margin at each end of the stroke [m] (None: the default, 0).
        preload : float, optional
            Compression at installation [m] (None: the default, 3 mm).
        """
        lmax = length_max if length_max is not None else (getattr(params, "L_ext", None) or 0.410)
        lmin = length_min if length_min is not None else lmax - params.x_max
        return cls(lmax, lmin, DEFAULT_MARGIN if margin is None else margin,
                   DEFAULT_PRELOAD if preload is None else preload)

    def to_dict(self) -> dict[str, float]:
        return {"length_max_m": self.length_max, "length_min_m": self.length_min, "stroke_m": self.stroke,
                "margin_m": self.margin, "preload_m": self.preload, "offset_m": self.offset}


# ---- trajectory types ------------------------------------------------------------------------------------
def sine(freq: float, amplitude: float, cycles: float, dims: DamperDimensions) -> Sine:
    """Sine about mid-stroke, starting at rest at mid - A (the thesis' CVP/PVP runs).

    Parameters
    ----------
    freq : float
        Frequency [Hz].
    amplitude : float
        Amplitude [m].
    cycles : float
        Number of cycles.
    dims : DamperDimensions
        The installed damper's dimensions (its mid-stroke).
    """
    return Sine(freq, amplitude, dims.mid, cycles)


def triangle(velocity: float, amplitude: float, cycles: float, dims: DamperDimensions) -> Triangle:
    """Smoothed triangle at constant velocity about mid-stroke (Fig. 5.2).

    Parameters
    ----------
    velocity : float
        Stroke speed [m/s].
    amplitude : float
        Amplitude [m].
    cycles : float
        Number of cycles.
    dims : DamperDimensions
        The installed damper's dimensions (its mid-stroke).
    """
    return Triangle(velocity, amplitude, dims.mid, cycles)


def step(height: float, dims: DamperDimensions, *, ramp: float | None = None, duration: float = 0.5,
         limits: RigLimits | None = None) -> Step:
    """A step of *height* centred on mid-stroke (from mid - h/2 to mid + h/2).

    *ramp* None: as fast as the supply allows with 20 % headroom (the half-cosine's peak speed
    pi/2 h / ramp at 0.8 v_max), at least 5 ms.

    Parameters
    ----------
    height : float
        Step height [m].
    dims : DamperDimensions
        The installed damper's dimensions (its mid-stroke).
    ramp : float, optional
        Duration of the half-cosine ramp [s] (None: as fast as the supply allows, with headroom).
    duration : float
        Duration of the trajectory [s].
    limits : RigLimits, optional
        The rig's limits (None: Table 3.1).
    """
    if ramp is None:
        v = 0.8 * (limits or RigLimits()).max_speed
        ramp = max(0.005, math.pi / 2 * abs(height) / v)
    return Step(height, dims.mid - height / 2.0, ramp=ramp, duration=duration, t_start=0.05)


#: the columns of a trajectory file: time and position, units from the header (``t_s``, ``x_m``)
#: runs of a trajectory file of one averaged cycle by default: the model's start-up cycle (it starts at rest) and
#: two steady ones, the fewest that ``process`` averages after leaving the start-up cycle out (three or more
#: complete cycles, :func:`damperlab.measurements.averaging.default_first`) and whose cycles it can find from the
#: full-extension extremes (two of them inside the record)
STARTUP_AND_STEADY = 3
TRAJECTORY_COLUMNS = {q: MEASUREMENT_COLUMNS[q] for q in ("t", "x")}


def from_csv(path: str | Path, *, cycles: float | None = None) -> Trajectory:
    """A damper-compression history x(t) from a table with columns t_s, x_m: a CSV
    (:meth:`damperlab.excitation.Trajectory.from_csv`) or a table damperlab writes as .xlsx, .mat or .parquet
    (``simulate --out``, ``process --out``: :func:`damperlab.measurements.measurement.read_table`).

    A table that holds one averaged cycle (``process --out``, its metadata say so:
    :func:`damperlab.measurements.processing.averaged_cycle`) is one period of a periodic motion: it is run *cycles*
    times in a row (default ``STARTUP_AND_STEADY``), so that the model, which starts at rest, reaches that cycle's steady
    state. *cycles* is refused for any other trajectory, which runs as it is.

    Parameters
    ----------
    path : str or pathlib.Path
        A table with columns t_s [s], x_m [m].
    cycles : float, optional
        Times to run a trajectory of one averaged cycle (a whole number >= 1; None: ``STARTUP_AND_STEADY``).
    """
    if Path(path).suffix.lower() not in BINARY_TABLE_SUFFIXES:
        traj = Trajectory.from_csv(path)
        meta = read_table(path, TRAJECTORY_COLUMNS).metadata
    else:
        table = read_table(path, TRAJECTORY_COLUMNS)
        traj = Trajectory(table.columns["t"], table.columns["x"], label=f"trajectory file {path}")
        meta = table.metadata
    if AVERAGED_KEY not in meta:
        if cycles is not None:
            raise DamperlabError(f"cycles {cycles!r}: {path} is not one averaged cycle (its metadata give no "
                                 f"{AVERAGED_KEY}); a trajectory file runs as it is, only one averaged cycle "
                                 "(damperlab process --out) is repeated")
        return traj
    reps = float(STARTUP_AND_STEADY) if cycles is None else cycles
    if isinstance(reps, bool) or not math.isfinite(reps) or reps != int(reps) or reps < 1:
        raise DamperlabError(f"cycles {cycles!r}: one averaged cycle of {path} is repeated a whole number >= 1 "
                             "of times")
    m = Measurement.from_csv(path)
    one = averaged_cycle(m)
    assert one is not None                            # the metadata name it (AVERAGED_KEY above)
    n, k = m.t.size, int(reps)
    t = np.arange(k * n + 1) / (n * one.freq)         # n samples per period, closed on the first sample
    return Trajectory(t, np.append(np.tile(m.x, k), m.x[0]),
                      label=f"one cycle of {path} (averaged over {one.n_avg} cycles), run {k} times")


def pvp_sines(speeds: list[float], amplitude: float, cycles: float, dims: DamperDimensions) -> list[Sine]:
    """A PVP programme: sines of one amplitude whose peak velocity 2 pi f A takes each of *speeds*.

    Parameters
    ----------
    speeds : list of float
        Peak velocities [m/s].
    amplitude : float
        Amplitude of the sines [m].
    cycles : float
        Cycles per sine.
    dims : DamperDimensions
        The installed damper's dimensions (its mid-stroke).
    """
    return [sine(v / (2.0 * math.pi * amplitude), amplitude, cycles, dims) for v in speeds]



__all__ = ["DamperDimensions", "sine", "triangle", "step", "from_csv", "pvp_sines", "INSTALL_POSITION",
           "DEFAULT_PRELOAD", "DEFAULT_MARGIN", "STARTUP_AND_STEADY", "TRAJECTORY_COLUMNS"]
