"""The tasks a sweep runs on each variant, through the public API (one function per task).

Each task is described by a :class:`TaskSpec` (its settings) and gives, per variant, a dict of numpy arrays
whose shapes are the task's own dimensions (:meth:`TaskSpec.outputs`):

* ``pvp``: force at peak velocity per excitation frequency and direction (Section 2.2.2, Fig. 2.4),
  :func:`damperlab.analysis.characteristics.pvp_from_model`;
* ``cvp``: the last cycle of one sine, force and velocity on a phase grid (Fig. 2.3);
* ``energy``: energy dissipated per cycle of one sine, the loop area of the work diagram (Section 2.2.2);
* ``ride:ROAD``: the ride metrics of :func:`damperlab.vehicle.ride.ride` with the physical damper.
"""
from __future__ import annotations

import dataclasses
import functools
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..analysis.characteristics import LUT_FREQS_HZ, dissipated_energy, pvp_from_model
from ..caches import register
from ..conventions import Direction
from ..errors import DamperlabError, DamperlabWarning
from ..excitation import Sine
from ..models import model_of
from ..params.damper import default_amplitude
from ..params.vehicle import load_vehicle
from ..solve import default_dt, simulate
from ..vehicle.dampers import PhysicalDamper
from ..vehicle.halfbike import HalfBike
from ..vehicle.ride import ride
from ..vehicle.roads import road_from_name
from .batch import SWEEP_RTOL, pvp_batch
from .variants import variant_params

RIDE_METRICS = ("rms_sprung_acc_mps2", "rms_weighted_acc_mps2", "max_suspension_stroke_m",
                "rms_tyre_compression_m", "equivalent_damping_nspm")
CVP_POINTS = 64


@dataclasses.dataclass(frozen=True)
class TaskSpec:
    """A task and its settings (SI units; None: the default of the public API).

    Parameters
    ----------
    name : {"pvp", "cvp", "energy", "ride"}
        The task.
    freqs : tuple of float
        pvp: sine frequencies [Hz].
    freq : float
        cvp, energy: sine frequency [Hz].
    amplitude : float, optional
        pvp, cvp, energy: sine amplitude [m] (None: half the stroke).
    cycles : int
        pvp, cvp, energy: cycles simulated; the last is used.
    road : str
        ride: the road, an ISO 8608 class A..H or "bump".
    speed : float
        ride: vehicle speed [m/s].
    length : float
        ride: road length [m].
    road_seed : int
        ride: seed of the random road.
    vehicle : str
        ride: the vehicle set.
    """
    name: str                               # pvp | cvp | energy | ride
    freqs: tuple[float, ...] = ()           # pvp
    freq: float = 1.0                       # cvp, energy [Hz]
    amplitude: float | None = None          # pvp, cvp, energy [m]; None: half the stroke
    cycles: int = 2
    road: str = "D"                         # ride
    speed: float = 50.0 / 3.6               # ride [m/s]
    length: float = 1000.0                  # ride [m]
    road_seed: int = 0                      # ride road seed
    vehicle: str = "bmw-r1200gs-adventure"

    def outputs(self) -> dict[str, tuple[tuple[str, ...], str, str]]:
        """Output variables: name -> (task dimensions, unit, description)."""
        if self.name == "pvp":
            d = ("freq_hz", "direction")
            return {"F_N": (d, "N", "force at peak velocity (negative in compression)"),
                    "v_peak_mps": (d, "m/s", "peak velocity |v|")}
        if self.name == "cvp":
            ph = ("phase",)
            return {"F_N": (ph, "N", "force over the last cycle"), "v_mps": (ph, "m/s", "velocity over the last cycle")}
        if self.name == "energy":
            return {"E_J": ((), "J", "energy dissipated per cycle (loop area of the work diagram)"),
                    "F_max_N": ((), "N", "largest rebound force of the cycle"),
                    "F_min_N": ((), "N", "largest compression force of the cycle (negative)")}
        if self.name == "ride":
            units = {"rms_sprung_acc_mps2": "m/s2", "rms_weighted_acc_mps2": "m/s2", "max_suspension_stroke_m": "m",
                     "rms_tyre_compression_m": "m", "equivalent_damping_nspm": "N*s/m"}
            return {m: ((), units[m], m.replace("_", " ")) for m in RIDE_METRICS}
        raise DamperlabError(f"--task {self.name!r}: unknown; choose pvp, cvp, energy or ride:ROAD")

    def coords(self) -> dict[str, np.ndarray]:
        if self.name == "pvp":
            return {"freq_hz": np.array(self.freqs, dtype=float), 
                    "direction": np.array([d.value for d in Direction], dtype=object)}
        if self.name == "cvp":
            return {"phase": np.arange(CVP_POINTS) / CVP_POINTS}
        return {}

    def sizes(self) -> dict[str, int]:
        return {k: len(v) for k, v in self.coords().items()}

    def attrs(self) -> dict[str, Any]:
        out: dict[str, Any] = {"task": self.name}
        if self.name == "pvp":
            out.update(freqs_hz=list(self.freqs), cycles=self.cycles, batch_rtol=SWEEP_RTOL)
        elif self.name in ("cvp", "energy"):
            out.update(freq_hz=self.freq, cycles=self.cycles)
        if self.name != "ride":
            out["amplitude_m"] = "half the stroke" if self.amplitude is None else self.amplitude
        else:
            out.update(road=self.road, speed_mps=self.speed, length_m=self.length, seed=self.road_seed,
                       vehicle=self.vehicle, damper_model="physical")
        return out


def parse_task(text: str, **settings: Any) -> TaskSpec:
    """``pvp``, ``cvp``, ``energy`` or ``ride:ROAD`` (ROAD: ISO 8608 class A..H or bump).

    Parameters
    ----------
    text : str
        ``pvp``, ``cvp``, ``energy`` or ``ride:ROAD`` (ROAD: ISO 8608 class A..H or bump).
    settings : Any
        Fields of :class:`TaskSpec` (SI units; None values take the defaults; pvp without freqs: 0.1-2.5 Hz).
    """
    name, _, arg = str(text).strip().partition(":")
    if name == "ride":
        if not arg.strip():
            raise DamperlabError(f"--task {text!r}: give the road, e.g. ride:D (ISO 8608 class A..H, or bump)")
        road_from_name(arg.strip(), length=settings.get("length", 1000.0))      # checks the name at once
        settings["road"] = arg.strip()
    elif name not in ("pvp", "cvp", "energy") or arg:
        raise DamperlabError(f"--task {text!r}: unknown; choose pvp, cvp, energy or ride:ROAD")
    if name == "pvp" and not settings.get("freqs"):
        settings["freqs"] = tuple(LUT_FREQS_HZ)
    return TaskSpec(name, **{k: v for k, v in settings.items() if v is not None})


def _last_cycle(params: Any, task: TaskSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    amp = default_amplitude(params, task.amplitude)
    f = task.freq
    # RK4 at the type's step (it was 1e-4 s for every type); the kernel substeps where the damper is stiff
    dt = default_dt(params)
    every = max(1, int(round(1.0 / (f * 4000) / dt)))
    res = simulate(params, Sine(f, amp, cycles=float(task.cycles)), dt=dt, out_dt=every * dt)
    last = res.t >= res.t[-1] - 1.0 / f * (1.0 - 1e-9)
    return res.t[last], res.x[last], res.v[last], res.F[last]


@functools.lru_cache(maxsize=4)
def _ride_context(task: TaskSpec) -> tuple[Any, Any]:
    """The half motorbike and the road profile at the task's speed, built once per task in each process:
    every variant of a ride sweep rides the same road (the compiled ride kernel is cached as well)."""
    bike = HalfBike(load_vehicle(task.vehicle, {}), "vertical")  # type: ignore[arg-type]
    road = road_from_name(task.road, length=task.length, seed=task.road_seed)
    return bike, road.profile(task.speed)


register("damperlab.sweep.tasks.ride_context", _ride_context.cache_clear)


def run_task(params: Any, task: TaskSpec) -> dict[str, np.ndarray]:
    """The outputs of *task* for one damper *params* (arrays shaped as :meth:`TaskSpec.outputs`).

    Parameters
    ----------
    params : DamperParams
        One damper variant.
    task : TaskSpec
        The task.

    Returns
    -------
    dict of str to numpy.ndarray
        The outputs by name, SI units in the names (e.g. ``F_N`` [N], ``v_peak_mps`` [m/s], ``E_J`` [J]).
    """
    if task.name == "pvp":
        pvp = pvp_from_model(params, list(task.freqs), task.amplitude, cycles=task.cycles)
        F = np.full((len(task.freqs), 2), np.nan)
        v = np.full((len(task.freqs), 2), np.nan)
        directions = list(Direction)          # the order of the direction coordinate (coords)
        for vp, Fi, d, f in zip(pvp.v_peak, pvp.F, pvp.direction, pvp.freq, strict=True):
            i = list(task.freqs).index(f)
            F[i, directions.index(Direction(d))] = Fi
            v[i, directions.index(Direction(d))] = vp
        return {"F_N": F, "v_peak_mps": v}
    if task.name == "cvp":
        t, _, v, F = _last_cycle(params, task)
        phase = (t - t[0]) * task.freq
        grid = np.arange(CVP_POINTS) / CVP_POINTS
        return {"F_N": np.interp(grid, phase, F), "v_mps": np.interp(grid, phase, v)}
    if task.name == "energy":
        _, x, _, F = _last_cycle(params, task)
        return {"E_J": np.array(dissipated_energy(x, F)), "F_max_N": np.array(F.max()), "F_min_N": np.array(F.min())}
    if task.name == "ride":
        bike, profile = _ride_context(task)
        res = ride(bike, profile, task.speed, PhysicalDamper(params, {}), progress=False)
        return {m: np.array(np.nan if res.metrics[m] is None else float(res.metrics[m])) for m in RIDE_METRICS}
    raise DamperlabError(f"task {task.name!r} is unknown")


#: least number of variants in a batch for which a cheap task (pvp) runs in the compiled batch kernel: every
#: batch, so that a variant's numbers do not depend on how the engine cut the sweep into batches
BATCH_MIN = 1


def run_batch(base: Any, design: Any, task: TaskSpec, indices: Sequence[int],
              batched: bool | None = None) -> tuple[list[int], dict[str, np.ndarray]]:
    """Run the variants *indices* of *design* on *base*: (indices, stacked outputs). Runs on a worker.

    A PVP batch (of at least :data:`BATCH_MIN` variants: any) runs in one compiled batch kernel over the variants
    (:func:`damperlab.sweep.batch.pvp_batch`, numba prange, at
    :data:`~damperlab.sweep.batch.SWEEP_RTOL`: the same numbers as the per-variant path to about 1e-6 of the
    force range, where its two cycles are steady); *batched* = False forces the per-variant path, True the batch.
    """
    with warnings.catch_warnings():
        # a sweep stores numbers per variant, not the runs' warnings (as before they were raised): said
        # from every worker process they would only repeat themselves on the terminal
        warnings.simplefilter("ignore", DamperlabWarning)
        return _run_batch(base, design, task, indices, batched)


def _run_batch(base: Any, design: Any, task: TaskSpec, indices: Sequence[int],
               batched: bool | None) -> tuple[list[int], dict[str, np.ndarray]]:
    variants = [variant_params(base, design.changes(int(i))) for i in indices]
    use_batch = (task.name == "pvp" and len(variants) >= BATCH_MIN) if batched is None else bool(batched)
    if use_batch and task.name == "pvp":
        return list(indices), _pvp_batched(variants, task)
    outs: dict[str, list[np.ndarray]] = {k: [] for k in task.outputs()}
    for p in variants:
        r = run_task(p, task)
        for k in outs:
            outs[k].append(np.asarray(r[k], dtype=float))
    return list(indices), {k: np.stack(v) for k, v in outs.items()}


def _pvp_batched(variants: list[Any], task: TaskSpec) -> dict[str, np.ndarray]:
    """The PVP outputs of *variants* through the batch kernel, one call per damper type and stroke."""
    n, nf = len(variants), len(task.freqs)
    F = np.full((n, nf, 2), np.nan)
    v = np.full((n, nf, 2), np.nan)
    groups: dict[tuple[str, float], list[int]] = {}
    for i, p in enumerate(variants):
        groups.setdefault((model_of(p).type, float(p.x_max)), []).append(i)
    for idx in groups.values():
        r = pvp_batch([variants[i] for i in idx], task.freqs, task.amplitude, cycles=task.cycles, rtol=SWEEP_RTOL)
        F[idx], v[idx] = r["F_N"], r["v_peak_mps"]
    return {"F_N": F, "v_peak_mps": v}
