"""A ride: the half motorbike on a road at constant speed with one damper model (chapter 6).

    from damperlab.vehicle.dampers import LinearDamper
    from damperlab.vehicle.halfbike import HalfBike
    from damperlab.params.vehicle import load_vehicle
    from damperlab.vehicle.ride import ride
    from damperlab.vehicle.roads import IsoRoad
    res = ride(HalfBike(load_vehicle("bmw-r1200gs-adventure")), IsoRoad("B", 1000, seed=1),
               50 / 3.6, LinearDamper(4340.0))
    res.metrics["rms_weighted_acc_mps2"]; fig = res.plot()  # the Figure; damperlab.plotting.save(fig, "ride.png")

The ride starts at rest in the static position (alpha_2 = alpha_2_0, z_u = z_r = 0,
the damper at x_static with its pressures in static equilibrium) and is sampled
every vehicle step (1 ms). Coupling of the physical damper: ``"subcycled"``
(default; vehicle 1e-3 s, damper 1e-4 s, Section 7.2) or ``"single"`` (the whole
system at 1e-4 s, Section 6.2.4); see :mod:`damperlab.vehicle.integrators`.

Beyond the damper's stroke [0, x_max] the vehicle set's top-out and bump stops push back (k_stop, d_stop,
v_stop of :mod:`damperlab.params.vehicle`; every damper kind alike), and the ride warns that the stroke was
exceeded, how deep and how hard the stops were hit. A physical damper that still passes the end of its rebound
chamber, A_r x + V_r_dead = 0, has left its model: that ride is refused, saying so (soft stops or none,
``k_stop = 0``), not returned.
"""
from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from .. import progress as bars  # through the module: the progress bar is replaceable (tests, GUI)
from ..conventions import Convention
from ..errors import CavitationWarning, DamperlabError, LimitWarning, warn
from ..outputs import register_own_header, write_columns
from ..plotting.vehicle import plot_ride
from ..results import Result
from . import histogram
from . import integrators as K
from .dampers import Damper, LookupDamper, PhysicalDamper
from .halfbike import HalfBike
from .metrics import ride_metrics, signal_psds
from .roads import IsoRoad, RoadProfile, SpeedBump

COUPLINGS = ("subcycled", "single")
DT_VEHICLE = 1e-3            # s, Section 6.2.4 (linear and look-up-table dampers)
DT_DAMPER = 1e-4             # s, Section 6.2.4 (physical damper)
CHUNK_S = 2.0                # s of ride per compiled call (progress-bar granularity)
MAX_ROWS = 3_600_000         # output rows (14 signals each, 400 MB): an hour of ride at 1 ms


@dataclasses.dataclass(frozen=True, eq=False)
class RideResult(Result):
    """Signals (one row per vehicle step, columns of integrators.COLUMNS), metrics and warnings.

    ``to_frame()`` is the table ``damperlab ride --out`` writes, ``to_dict()`` its ``--json`` summary (the CLI adds
    the seed, the convention and the figures), ``plot()`` the time histories and ``report()`` a text summary.

    Parameters
    ----------
    data : numpy.ndarray
        Signals, one row per vehicle step, columns of :data:`damperlab.vehicle.integrators.COLUMNS` (SI units in
        the names).
    bike : HalfBike
        The half motorbike.
    road_name : str
        Name of the road.
    speed : float
        Vehicle speed [m/s].
    damper_label : str
        Label of the damper.
    damper_model : str
        The damper model: "linear", "lut" or "physical".
    coupling : str
        How the physical damper was coupled ("-" for the others).
    dt : float
        Step between the rows [s].
    calc_time_s : float
        Wall time of the computation [s].
    warnings : tuple of str
        Warnings of the ride.
    metrics : dict
        The measures of Tables 6.3 / 6.4 and the ride's bookkeeping (SI units in the keys).
    damper_setup : dict
        The overrides the damper set was ridden with.
    damper_type : str, optional
        The physical damper's type (:mod:`damperlab.models`), None otherwise.
    settings : dict
        The adjuster positions the damper set was ridden at (clicks; empty for a linear damper or a table file).
    """

    data: np.ndarray
    bike: HalfBike
    road_name: str
    speed: float
    damper_label: str
    damper_model: str
    coupling: str
    dt: float
    calc_time_s: float
    warnings: tuple[str, ...]
    metrics: dict[str, Any]
    damper_setup: dict[str, Any] = dataclasses.field(default_factory=dict)
    damper_type: str | None = None           # the physical damper's type (damperlab.models), None otherwise
    settings: dict[str, int] = dataclasses.field(default_factory=dict)

    def __getattr__(self, name: str) -> np.ndarray:
        cols = K.COLUMNS
        for col in cols:
            if col == name or col.rsplit("_", 1)[0] == name:
                return self.data[:, cols.index(col)]
        raise AttributeError(name)

    def columns(self) -> dict[str, np.ndarray]:
        return {c: self.data[:, i] for i, c in enumerate(K.COLUMNS)}

    report_title = "ride"

    def table(self) -> dict[str, np.ndarray]:
        """The columns of :meth:`to_csv` (``damperlab ride --out``), in order."""
        return self.columns()

    def to_csv(self, path: str | Path) -> Path:
        """Write the signals as a CSV with the column names as header; returns the path.

        Parameters
        ----------
        path : str or pathlib.Path
            The table to write, in the format its extension names (.csv, .xlsx, .mat or .parquet).
        """
        # a CSV is known as damperlab's by its header row (register_own_header)
        return write_columns(Path(path), self.columns(), "ride history",
                             formats=dict.fromkeys(K.COLUMNS, "%.18e"), register=False)

    def psds(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Welch PSDs of sprung acceleration (plain and weighted), suspension travel and tyre compression."""
        return signal_psds(self)

    def to_dict(self) -> dict[str, Any]:
        return {"vehicle": self.bike.vehicle.name, "formulation": self.bike.formulation.value,
                "road": self.road_name, "speed_mps": float(self.speed), "damper": self.damper_label,
                "damper_model": self.damper_model, "damper_type": self.damper_type,
                "damper_setup": dict(self.damper_setup), "settings": dict(self.settings),
                "coupling": self.coupling, "dt_s": self.dt,
                **self.metrics, "velocity_histogram": self.velocity_histogram().to_dict(),
                "warnings": list(self.warnings)}

    def velocity_histogram(self, bin_width: float | None = None) -> Any:
        """The damper-velocity histogram of this ride (:func:`damperlab.vehicle.histogram.ride_velocity_histogram`;
        default bins 25 mm/s).

        Parameters
        ----------
        bin_width : float, optional
            Width of a velocity bin [m/s] (default: the histogram module's 25 mm/s).
        """
        if bin_width is not None:
            return histogram.ride_velocity_histogram(self, bin_width=bin_width)
        kept = self.__dict__.get("_velocity_histogram")
        if kept is None:                # the default bins, made once: the CLI's files and --json both show them
            kept = histogram.ride_velocity_histogram(self)
            object.__setattr__(self, "_velocity_histogram", kept)
        return kept

    def plot(self, fig: Any = None, *, convention: Convention = Convention.THESIS) -> Any:
        """Road, accelerations, travels and the damper force against time (in *convention*: thesis, negative in
        compression, (4.5); dyno: positive); returns the Figure and writes nothing. The CLI's PNG set (with the
        PSDs of Fig. 6.10) is :func:`damperlab.vehicle.figures.ride_figures`.

        Parameters
        ----------
        fig : Figure, optional
            Figure to draw into (None: a new one).
        convention : Convention or {"thesis", "dyno"}
            Sign of the damper force: "thesis" negative in compression (4.5), "dyno" positive.
        """
        return plot_ride(self, fig, convention=convention)


def _static_force(damper: Damper, x_static: float) -> tuple[float, tuple[float, ...]]:
    """The damper's force at rest at x_static (its preload), and its static pressures."""
    if isinstance(damper, PhysicalDamper):
        return damper.static_force(x_static), damper.static_state(x_static)
    if isinstance(damper, LookupDamper):
        return float(damper.force(x_static, 0.0)), (0.0, 0.0)
    return 0.0, (0.0, 0.0)


def ride(bike: HalfBike, road: IsoRoad | SpeedBump | RoadProfile, speed: float, damper: Damper, *,
         coupling: str = "subcycled", dt: float | None = None, substeps: int = 10, iters: int = 1,
         progress: bool | None = None) -> RideResult:
    """Ride *bike* over *road* at *speed* (m/s) with *damper*; returns a :class:`RideResult`.

    *dt* is the vehicle step (default 1e-3 s; for ``coupling="single"`` with the
    physical damper the whole system's step, default 1e-4 s). *substeps* damper
    steps per vehicle step when subcycled (even). *progress*: a bar on the
    terminal (None: only when stderr is a terminal; it appears after 2 s).

    Parameters
    ----------
    bike : HalfBike
        The half motorbike.
    road : IsoRoad, SpeedBump or RoadProfile
        The road.
    speed : float
        Vehicle speed [m/s], 0.5 to 100 m/s.
    damper : LinearDamper, LookupDamper or PhysicalDamper
        The damper model (Section 6.2.2).
    coupling : {"subcycled", "single"}
        Coupling of the physical damper: subcycled (vehicle 1e-3 s, damper 1e-3 s / *substeps*, Section 7.2) or
        the whole system at one step (Section 6.2.4).
    dt : float, optional
        Vehicle step [s], 1e-6 to 5e-3 s (None: 1e-3 s; with ``coupling="single"`` and the physical damper, the
        whole system's step, default the model's, 1e-4 s).
    substeps : int
        Damper steps per vehicle step when subcycled (even, >= 2).
    iters : int
        Damper-vehicle passes per step (>= 1).
    progress : bool, optional
        Show a progress bar (None: only when stderr is a terminal; it appears after 2 s).
    """
    if not (math.isfinite(speed) and 0.5 <= speed <= 100.0):
        raise DamperlabError(f"speed {speed * 3.6:g} km/h must lie between 1.8 and 360 km/h")
    if coupling not in COUPLINGS:
        raise DamperlabError(f"coupling {coupling!r} is unknown; choose one of: {', '.join(COUPLINGS)}")
    if substeps < 2 or substeps % 2:
        raise DamperlabError(f"substeps = {substeps} must be an even number >= 2")
    if isinstance(iters, bool) or not isinstance(iters, int) or iters < 1:
        raise DamperlabError(f"iters = {iters!r} must be an integer >= 1 (damper-vehicle passes per step)")
    profile = road if isinstance(road, RoadProfile) else road.profile(speed)
    physical = isinstance(damper, PhysicalDamper)
    single = physical and coupling == "single"
    model = damper.damper_model if isinstance(damper, PhysicalDamper) else None
    if dt is None:
        dt = (model.dt if model is not None else DT_DAMPER) if single else DT_VEHICLE
    if not (math.isfinite(dt) and 1e-6 <= dt <= 5e-3):
        raise DamperlabError(f"dt = {dt!r} s must lie between 1e-6 and 5e-3 s")
    vc = bike.constants()
    x_static = damper.L_ext - bike.l0
    if not 0.0 < x_static < damper.x_max:
        raise DamperlabError(f"the static damper compression x_static = L_ext - l(alpha_2_0) = {x_static * 1e3:.1f} mm "
                             f"must lie inside the stroke 0..{damper.x_max * 1e3:g} mm (L_ext = {damper.L_ext * 1e3:g} mm, "
                             f"l(alpha_2_0) = {bike.l0 * 1e3:.1f} mm)")
    f_static, p_static = _static_force(damper, x_static)
    dpar = np.array([getattr(damper, "d_s", 0.0), f_static, damper.L_ext, damper.x_max,
                     *K.stroke_window(vc, damper.L_ext, damper.x_max)])
    duration = profile.length / speed
    every = int(round(DT_VEHICLE / dt)) if single else 1
    out_dt = dt * every
    n_total = int(math.floor(duration / dt + 1e-9))
    n_rows = n_total // every + 1
    if n_rows > MAX_ROWS:
        raise DamperlabError(f"the ride lasts {duration:.0f} s ({profile.length:g} m at {speed * 3.6:g} km/h), "
                             f"{n_rows} samples of {out_dt:g} s; at most {MAX_ROWS} are kept in memory "
                             f"({MAX_ROWS * out_dt:g} s of ride): use a shorter road or a higher speed")
    out = np.zeros((n_rows, K.NCOL))
    y = np.array([0.0, bike.vehicle.alpha_2_0, 0.0, 0.0])
    p = np.array(p_static, dtype=float)
    stats = np.array([-1.0, 0.0, 0.0, -1.0])
    tv = getattr(damper, "v", np.zeros(2))
    tf = getattr(damper, "F", np.zeros(2))
    if isinstance(damper, PhysicalDamper):
        assert model is not None
        RK = K.ride_kernels(model)
        dc = damper.constants().array
        if not single and dt / substeps > model.dt * (1.0 + 1e-9):
            # the damper's substep may not exceed the model's stable step (a stiff pure-oil type needs more)
            substeps = 2 * math.ceil(dt / model.dt / 2.0 - 1e-9)
        RK.record_physical(out, 0, 0.0, y, p, vc, profile.z, profile.dx, speed, dpar, dc)
        hist = np.array([f_static, f_static, 1.0])          # force history, the damper's stiffness substeps
    else:
        K.record_algebraic(out, 0, 0.0, y, vc, profile.z, profile.dx, speed, damper.kind, dpar, tv, tf)
    def advance(n0: int, n: int, row: int) -> int:
        if not physical:
            return K.ride_algebraic(y, n0, n, dt, vc, profile.z, profile.dx, speed, damper.kind, dpar, tv, tf,
                                    out, row, stats)
        if single:
            return RK.ride_physical_single(y, p, hist, n0, n, dt, every, vc, profile.z, profile.dx, speed, dpar, dc,
                                           out, row, stats)
        return RK.ride_physical_subcycled(y, p, hist, n0, n, dt, substeps, iters, vc, profile.z, profile.dx,
                                          speed, dpar, dc, out, row, stats)

    advance(0, 0, 1)                     # no steps: loads (or compiles) the kernel outside the timing
    chunk = max(every, int(round(CHUNK_S / dt)) // every * every)
    bar = _progress_bar(progress, duration)
    row, n0 = 1, 0
    t0 = time.perf_counter()
    while n0 < n_total and stats[K.BAD] < 0:
        n = min(chunk, n_total - n0)
        row = advance(n0, n, row)
        n0 += n
        if bar is not None:
            bar.update(n * dt)
    calc = time.perf_counter() - t0
    if bar is not None:
        bar.close()
    if stats[K.BAD] >= 0:
        veh = bike.vehicle
        # a bound of the vehicle's fastest mode from its springs and masses (the lever ratios are near 1)
        w_fast = max(math.sqrt(veh.k_t / veh.m_u), math.sqrt(veh.k_s / veh.m_u), math.sqrt(veh.k_s / veh.m_s))
        x_rec = out[:row, K.COLUMNS.index("x_m")]
        if w_fast * dt > 1.0:
            cause = (f"the vehicle's fastest mode, about {w_fast / (2 * math.pi):.4g} Hz from k_t, k_s, m_s and m_u, "
                     f"is too fast for that step (it needs omega * {dt:g} s < 1): check the vehicle's values")
        elif physical and (x_rec.min() < 0.0 or x_rec.max() > damper.x_max):
            cause = _left_stroke(damper, veh, x_rec, "before that")
        else:
            cause = ("the road excites the half bike beyond what the model resolves (tyre lift-off is not "
                     "modelled): ride a smoother road class or a lower speed")
        raise DamperlabError(f"the ride diverged at t = {stats[K.BAD]:.4f} s ({profile.name} at {speed * 3.6:.4g} km/h, "
                             f"integrator step {dt:g} s); {cause}")
    data = out[:row]
    x_empty, xs = _rebound_empty(damper), data[:, K.COLUMNS.index("x_m")]
    if xs.min() <= x_empty:
        # finite numbers past the model's end: the ride is refused, not returned
        t_out = data[np.argmax(xs <= x_empty), 0]
        raise DamperlabError(f"the ride cannot be followed from t = {t_out:.4f} s ({profile.name} at "
                             f"{speed * 3.6:.4g} km/h): the damper extended more than {-x_empty * 1e3:.1f} mm beyond "
                             "full extension, where its rebound chamber A_r x + V_r_dead is empty and the physical "
                             f"model ends; {_left_stroke(damper, bike.vehicle, xs, 'there')}")
    warnings = _warnings(data, bike, damper, stats, x_static, f_static)
    label_coupling = ("single-rate" if single else f"subcycled x{substeps}") if physical else "-"
    metrics = ride_metrics(data, bike, out_dt, calc, duration, x_static, damper, warnings)
    return RideResult(data, bike, profile.name, speed, damper.label, damper.model, label_coupling, dt, calc,
                      tuple(warnings), metrics, dict(getattr(damper, "setup", {})),
                      damper.params.type if isinstance(damper, PhysicalDamper) else None,
                      dict(getattr(damper, "settings", {})))


def _rebound_empty(damper: Damper) -> float:
    """The compression x [m] at which a physical damper's rebound chamber A_r x + V_r_dead (every bundled type's)
    is empty, -V_r_dead / A_r with A_r = pi/4 (D_c^2 - D_rod^2) (4.3); -inf for the linear and table dampers."""
    if not isinstance(damper, PhysicalDamper):
        return -math.inf
    p = damper.params
    return -p.V_r_dead / (math.pi / 4.0 * (p.D_c ** 2 - p.D_rod ** 2))


def _left_stroke(damper: Damper, veh: Any, x: np.ndarray, when: str) -> str:
    """Why a physical damper's ride cannot go on beyond its stroke: its reach, and the stops it had or lacked."""
    # the damper model's chambers are defined inside the stroke only: beyond full extension the rebound chamber's
    # volume A_r x + V_r_dead shrinks to nothing (10.3 mm for tfx-baseline), beyond the stroke the compression
    # side's; the end stops (k_stop) hold it within a few mm of the ends
    reach = (f"the damper left its stroke {when}, to {x.min() * 1e3:.1f} .. {x.max() * 1e3:.1f} mm (stroke "
             f"0..{damper.x_max * 1e3:g} mm), where the physical model's chamber volumes run out")
    if veh.k_stop > 0.0:
        return (f"{reach}, through its end stops (k_stop = {veh.k_stop / 1e3:g} N/mm, d_stop = {veh.d_stop * 1e3:g} "
                "mm): stiffen the stops, ride a smoother road class or a lower speed, or a set with more gas pressure")
    return (f"{reach}: it has no top-out or bump stop (k_stop = 0; the linear and look-up-table dampers ride on "
            "with a stroke warning); give the vehicle its stops (k_stop > 0), ride a smoother road class or a lower "
            "speed, or a set with more gas pressure")


def _progress_bar(progress: bool | None, duration: float):
    return bars.terminal_bar(round(duration, 3), "s ride", enabled=progress, delay=2.0,
                        bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s ride [{elapsed}<{remaining}]")


def _warnings(data: np.ndarray, bike: HalfBike, damper: Damper, stats: np.ndarray, x_static: float,
              f_static: float) -> list[str]:
    col = K.COLUMNS.index
    x = data[:, col("x_m")]
    out: list[str] = []
    v = bike.vehicle
    if x.min() < 0.0 or x.max() > damper.x_max:
        t = data[:, 0][np.argmax((x < 0) | (x > damper.x_max))]
        head = (f"stroke exceeded: the damper compression reached {x.min() * 1e3:.1f} .. {x.max() * 1e3:.1f} mm "
                f"(first at t = {t:.3f} s), outside its stroke 0..{damper.x_max * 1e3:g} mm")
        if v.k_stop > 0.0:
            hits = [f"the {name} {depth * 1e3:.1f} mm deep, {force / 1e3:.1f} kN at most"
                    for name, depth, force in (("top-out stop", -x.min(), data[:, col("F_stop_N")].max()),
                                               ("bump stop", x.max() - damper.x_max, -data[:, col("F_stop_N")].min()))
                    if depth > 0.0]
            out.append(warn(f"{head}: the end stops were hit, {' and '.join(hits)}", LimitWarning))
        else:
            out.append(warn(f"{head}; a real damper would top out or hit its bump stop, which this vehicle set "
                            "leaves out (k_stop = 0)", LimitWarning))
    static_tyre = (v.m_s + v.m_u) * v.g / v.k_t
    comp = data[:, col("z_r_m")] - data[:, col("z_u_m")]
    lift = float(np.mean(comp < -static_tyre))
    if lift > 0:
        out.append(warn(f"tyre lift-off: the tyre compression fell below -{static_tyre * 1e3:.1f} mm (the static "
                   f"deflection under gravity) for {lift * 100:.2f} % of the ride; the linear tyre of (6.3) then "
                   "pulls the wheel down, which a real tyre cannot", LimitWarning))
    if stats[K.CAV_T] >= 0 and isinstance(damper, PhysicalDamper):
        what = damper.damper_model.state_labels[int(stats[K.CAV_CHAMBER]) - 1]
        out.append(warn(f"cavitation: the {what} reached p_min at t = {stats[K.CAV_T]:.4f} s and "
                   f"was held there for {int(stats[K.CAV_COUNT])} damper steps", CavitationWarning))
    return out


__all__ = ["ride", "RideResult", "COUPLINGS", "DT_VEHICLE", "DT_DAMPER", "MAX_ROWS"]


def _register_own_header() -> None:
    register_own_header(lambda: ",".join(K.COLUMNS))


_register_own_header()
