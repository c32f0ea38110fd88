"""Trajectories within the rig's limits (Sections 3.1-3.3, panels 2, 4 and 5 of Fig. 3.4, Fig. 3.3).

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
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..excitation import Excitation, Sine, Step, Trajectory, Triangle
from ..measurements.measurement import Measurement
from ..measurements.processing import AVERAGED_KEY, averaged_cycle
from ..measurements.tables import BINARY_TABLE_SUFFIXES, MEASUREMENT_COLUMNS, read_table
from .interface import RigLimits

#: the procedure's lowest (installation) ram position: 10 mm above the ram's bottom stop, so that a damper
#: preloaded at installation (step 6.4) can still be extended back to its maximum length during a test
INSTALL_POSITION = 0.010
#: step 6.4: lower the upper clamp 3 mm after mounting "to avoid damper rupture when extending the damper"
DEFAULT_PRELOAD = 0.003
#: margin kept from each end of the entered stroke. 0 by default: the thesis strokes its dampers over the
#: full stroke (Section 5.3); give one (--margin) to keep clear of the end stops
DEFAULT_MARGIN = 0.0
#: a predicted force within this fraction of the load cell's range passes (the rest is headroom for noise)
FORCE_FRACTION = 1.0


class LimitError(DamperlabError):
    """A trajectory or set-up beyond a limit; the message names the limit, the value and where.

    Parameters
    ----------
    limit : str
        The limit exceeded (e.g. "damper stroke", "ram stroke", "dimensions").
    message : str
        One line naming the limit, the value and where it is exceeded.
    """

    def __init__(self, limit: str, message: str):
        super().__init__(message)
        self.limit = limit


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


def sample(exc: Excitation, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorised x, v, a of *exc* at *t*."""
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
        from ..plotting import plot_preview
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
    """The damper model's force along *exc* at *t* (damperlab.simulate, Section 5.1 step)."""
    from ..solve import simulate
    x_lo, x_hi = float(np.min(sample(exc, t)[0])), float(np.max(sample(exc, t)[0]))
    if x_lo < -1e-9 or x_hi > params.x_max + 1e-9:
        raise LimitError("model stroke", f"{exc.describe()}: damper compression {x_lo * 1e3:.2f}..{x_hi * 1e3:.2f} mm "
                         f"leaves the stroke 0..{params.x_max * 1e3:g} mm of the model {params.name}, so its force "
                         "cannot be predicted; enter the damper's dimensions to match")
    res = simulate(params, exc, out_dt=min(1e-3, exc.duration / 10))
    return np.interp(t, res.t, res.F)


# ---- programmes (TOML) ------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class ProgrammeRun:
    """One run of a programme: a needle setting and an excitation.

    Parameters
    ----------
    n_c : int, optional
        Bleed needle setting [clicks] (None: as set).
    excitation : damperlab.excitation.Excitation
        The trajectory.
    speed : float, optional
        Peak speed [m/s].
    """
    n_c: int | None
    excitation: Excitation
    speed: float | None


@dataclasses.dataclass(frozen=True)
class Programme:
    """A test programme such as "the PVP of Section 5.2: 8 speeds, 30 cycles each, n_c 0..40 in 5 steps".

    Parameters
    ----------
    name : str
        Name of the programme.
    kind : {"sine", "triangle"}
        Sines (a PVP) or triangle strokes (Section 5.2).
    speeds : tuple of float
        Peak speeds of the runs [m/s].
    amplitude : float
        Position amplitude [m].
    cycles : float
        Cycles per run.
    n_c : tuple of int or None
        Bleed needle settings [clicks] (None: as set).
    damper : str, optional
        The damper set the programme is for.
    note : str
        A note.
    dimensions : dict of str to float
        Damper dimensions given in the file (length_max, length_min, margin, preload) [m].
    source : pathlib.Path, optional
        The file it was read from.
    """
    name: str
    kind: str
    speeds: tuple[float, ...]
    amplitude: float
    cycles: float
    n_c: tuple[int | None, ...]
    damper: str | None
    note: str
    dimensions: dict[str, float]
    source: Path | None = None

    def runs(self, dims: DamperDimensions) -> list[ProgrammeRun]:
        """The runs of the programme: every speed at every needle setting, as sines or triangles within *dims*.

        Parameters
        ----------
        dims : DamperDimensions
            The installed damper's dimensions (they place the trajectories in the stroke).
        """
        out = []
        for nc in self.n_c:
            for v in self.speeds:
                exc: Excitation
                if self.kind == "sine":
                    exc = sine(v / (2 * math.pi * self.amplitude), self.amplitude, self.cycles, dims)
                else:
                    exc = triangle(v, self.amplitude, self.cycles, dims)
                out.append(ProgrammeRun(nc, exc, v))
        return out


def _quantity(value: Any, name: str, label: str, dimension: str, unit: str) -> float:
    from ..units import parse_quantity
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise DamperlabError(f"{label}: {name} = {value!r} must be a number or a quantity such as '39 mm'")
    return parse_quantity(str(value), name=f"{label}: {name}", expected=dimension, default_unit=unit)


def load_programme(path: str | Path) -> Programme:
    """Read a programme TOML (see ``examples/programme-pvp-5.2.toml``).

    Parameters
    ----------
    path : str or pathlib.Path
        The programme TOML file; quantities may carry units (e.g. '39 mm', '0.2 m/s').
    """
    path = Path(path)
    label = str(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DamperlabError(f"{label}: no such programme file") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise DamperlabError(f"{label}: not a readable TOML programme ({exc})") from None
    prog = data.get("programme")
    if not isinstance(prog, dict):
        raise DamperlabError(f"{label}: needs a [programme] table (name, kind, speeds, amplitude, cycles, n_c)")
    known = {"name", "kind", "speeds", "amplitude", "cycles", "n_c", "damper", "note"}
    extra = sorted(set(prog) - known)
    if extra:
        raise DamperlabError(f"{label}: [programme] key {extra[0]!r} is unknown; known: {', '.join(sorted(known))}")
    kind = str(prog.get("kind", "sine"))
    if kind not in ("sine", "triangle"):
        raise DamperlabError(f"{label}: kind {kind!r} must be 'sine' (PVP) or 'triangle' (Section 5.2 strokes)")
    speeds_raw = prog.get("speeds")
    if not isinstance(speeds_raw, list) or not speeds_raw:
        raise DamperlabError(f"{label}: speeds must be a non-empty list of peak speeds, e.g. [0.05, 0.1, '0.2 m/s']")
    speeds = tuple(_quantity(v, "speeds", label, "velocity", "m/s") for v in speeds_raw)
    if any(not v > 0 for v in speeds):
        raise DamperlabError(f"{label}: every speed must be > 0")
    if "amplitude" not in prog:
        raise DamperlabError(f"{label}: amplitude is missing, e.g. amplitude = '39 mm'")
    amplitude = _quantity(prog["amplitude"], "amplitude", label, "length", "m")
    cycles = prog.get("cycles", 30)
    if isinstance(cycles, bool) or not isinstance(cycles, (int, float)) or not cycles > 0:
        raise DamperlabError(f"{label}: cycles = {cycles!r} must be a number > 0")
    nc_raw = prog.get("n_c", [None])
    if isinstance(nc_raw, dict):
        try:
            a, b, s = int(nc_raw["from"]), int(nc_raw["to"]), int(nc_raw.get("step", 1))
        except (KeyError, TypeError, ValueError):
            raise DamperlabError(f"{label}: n_c = {{from = 0, to = 40, step = 5}} needs whole numbers") from None
        if s <= 0 or b < a:
            raise DamperlabError(f"{label}: n_c from {a} to {b} in steps of {s}: needs to >= from and step > 0")
        nc: tuple[int | None, ...] = tuple(range(a, b + 1, s))
    elif isinstance(nc_raw, list) and all(isinstance(v, int) and not isinstance(v, bool) for v in nc_raw if v is not None):
        nc = tuple(nc_raw) or (None,)
    else:
        raise DamperlabError(f"{label}: n_c = {nc_raw!r} must be a list of clicks or {{from, to, step}}")
    dims: dict[str, float] = {}
    dtab = data.get("dimensions", {})
    if not isinstance(dtab, dict):
        raise DamperlabError(f"{label}: [dimensions] must be a table")
    for key in dtab:
        if key not in ("length_max", "length_min", "margin", "preload"):
            raise DamperlabError(f"{label}: [dimensions] key {key!r} is unknown; known: length_max, length_min, "
                                 "margin, preload")
        dims[key] = _quantity(dtab[key], key, label, "length", "m")
    return Programme(str(prog.get("name", path.stem)), kind, speeds, amplitude, float(cycles), nc,
                     None if prog.get("damper") is None else str(prog["damper"]), str(prog.get("note", "")),
                     dims, path)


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
    from ..analysis.characteristics import pvp_from_model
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


__all__ = ["DamperDimensions", "LimitError", "Preview", "check_trajectory", "sine", "triangle", "step",
           "from_csv", "pvp_sines", "Programme", "ProgrammeRun", "load_programme",
           "force_limited_speed", "INSTALL_POSITION", "DEFAULT_PRELOAD", "DEFAULT_MARGIN"]
