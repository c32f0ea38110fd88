"""Tables 6.3 and 6.4: three damper models on the B road at 50 km/h and the D road at 30 km/h.

:func:`compare` rides the half motorbike with the linear damper, the
look-up table of the physical model's PVP and the physical model itself,
averaged over several seeds, and sets the thesis' values beside them. The
linear damper is, as in Section 6.2.2, the physical model's equivalent linear
damping (6.20)-(6.21) on the B road, unless a value is given.
:func:`subcycling_error` measures the subcycled coupling against the
single-rate solution (Section 7.2); :func:`ride_difference` the look-up-table damper against the physical one
on one road (the hysteresis study, issue 11).
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..params.vehicle import load_vehicle
from .dampers import LinearDamper, LookupDamper, PhysicalDamper
from .halfbike import HalfBike
from .ride import RideResult, ride
from .roads import IsoRoad, SpeedBump

MODELS = ("linear", "lut", "physical")
#: (key of the ride's metrics, SI), the table's label, the factor from SI to the table's unit
METRICS = (("rms_sprung_acc_mps2", "RMS sprung acceleration [m/s²]"),
           ("rms_weighted_acc_mps2", "RMS weighted sprung acceleration [m/s²]"),
           ("max_suspension_stroke_m", "maximum suspension stroke Δl [mm]"),
           ("rms_tyre_compression_m", "RMS tyre compression [mm]"),
           ("calc_time_s", "calculation time [s]"))
#: the tables print lengths in mm, as the thesis does; the metrics and the JSON are SI (m)
TABLE_SCALE = {"max_suspension_stroke_m": 1e3, "rms_tyre_compression_m": 1e3}
THESIS_D_S = 4340.0          # N*s/m, Section 6.2.2


def _mm(*values: float) -> tuple[float, ...]:
    return tuple(round(v * 1e-3, 9) for v in values)


THESIS: dict[tuple[str, float], dict[str, tuple[float | None, ...]]] = {
    # Table 6.3, B road at 50 km/h: linear, look-up table, physical (lengths printed in mm, held in m)
    ("B", 50.0): {"rms_sprung_acc_mps2": (0.52, 0.53, 0.56), "rms_weighted_acc_mps2": (0.34, 0.35, 0.33),
                  "max_suspension_stroke_m": _mm(16.95, 15.79, 15.58), "rms_tyre_compression_m": _mm(2.29, 2.13, 2.09),
                  "calc_time_s": (880.0, 926.0, 958.0)},
    # Table 6.4, D road at 30 km/h (no calculation times printed)
    ("D", 30.0): {"rms_sprung_acc_mps2": (1.61, 1.59, 1.44), "rms_weighted_acc_mps2": (1.03, 1.13, 1.00),
                  "max_suspension_stroke_m": _mm(54.71, 46.55, 41.66), "rms_tyre_compression_m": _mm(7.59, 6.16, 5.92),
                  "calc_time_s": (None, None, None)},
}
CASES = (("B", 50.0), ("D", 30.0))


@dataclasses.dataclass(frozen=True, eq=False)
class CaseResult:
    """One road and speed: per model the rides of every seed and the seed-mean metrics.

    Parameters
    ----------
    road_class : str
        ISO 8608 class of the road.
    speed_kmh : float
        Vehicle speed [km/h] (as the thesis' tables give it).
    rides : dict of str to list of RideResult
        Per damper model, the rides of every seed.
    """

    road_class: str
    speed_kmh: float
    rides: dict[str, list[RideResult]]

    def mean(self, model: str, key: str) -> float:
        """The seed mean of metric *key* for damper *model* (SI, the unit in the key).

        Parameters
        ----------
        model : {"linear", "lut", "physical"}
            The damper model.
        key : str
            A metric key of the rides (e.g. ``rms_sprung_acc_mps2``).
        """
        return float(np.mean([r.metrics[key] for r in self.rides[model]]))

    def thesis(self, model: str, key: str) -> float | None:
        """The thesis' value of metric *key* for damper *model* in this case (SI), or None when the thesis has none.

        Parameters
        ----------
        model : {"linear", "lut", "physical"}
            The damper model.
        key : str
            A metric key (e.g. ``rms_sprung_acc_mps2``).
        """
        table = THESIS.get((self.road_class, self.speed_kmh))
        return None if table is None else table[key][MODELS.index(model)]

    def rows(self, thesis: bool = True) -> list[list[Any]]:
        """Table rows in the table's units (lengths in mm): measure, then ours and (with *thesis*) the thesis'
        value per model; :func:`headers` names the columns.

        Parameters
        ----------
        thesis : bool
            Include the thesis' value beside each of ours.
        """
        out = []
        for key, label in METRICS:
            scale = TABLE_SCALE.get(key, 1.0)
            row: list[Any] = [label]
            for m in MODELS:
                row.append(self.mean(m, key) * scale)
                if thesis:
                    th = self.thesis(m, key)
                    row.append("—" if th is None else round(th * scale, 9))
            out.append(row)
        return out

    def to_dict(self, thesis: bool = True) -> dict[str, Any]:
        """SI values (lengths in m); *thesis*: with the thesis' values of its own damper beside them.

        Parameters
        ----------
        thesis : bool
            Include the thesis' values (for its own damper).
        """
        return {"road": self.road_class, "speed_mps": round(self.speed_kmh / 3.6, 12), "seeds": len(self.rides["linear"]),
                "models": {m: {"damper": self.rides[m][0].damper_label,
                               **{k: self.mean(m, k) for k, _ in METRICS},
                               "equivalent_damping_nspm": self.mean(m, "equivalent_damping_nspm"),
                               **({"thesis": {k: self.thesis(m, k) for k, _ in METRICS}} if thesis else {}),
                               "warnings": sorted({w.split(":")[0] for r in self.rides[m] for w in r.warnings})}
                           for m in MODELS}}


#: the thesis' columns hold the values of the thesis' own damper (Tables 6.3/6.4), not of the damper ridden
HEADERS = ["measure", "linear", "linear (thesis' damper)", "look-up table", "LUT (thesis' damper)", "physical",
           "physical (thesis' damper)"]


def headers(thesis: bool = True) -> list[str]:
    """The table's column names; without *thesis* the thesis' columns are left out (a user's damper).

    Parameters
    ----------
    thesis : bool
        Include the thesis' columns.
    """
    return list(HEADERS) if thesis else [h for h in HEADERS if "thesis" not in h]


@dataclasses.dataclass(frozen=True, eq=False)
class Comparison:
    """Tables 6.3 / 6.4 and the dampers they used.

    Parameters
    ----------
    cases : list of CaseResult
        The cases (road and speed).
    d_s : float
        Damping of the linear damper [N*s/m].
    d_s_source : str
        Where *d_s* came from.
    dampers : dict
        The damper models by name: "linear", "lut", "physical".
    """

    cases: list[CaseResult]
    d_s: float
    d_s_source: str
    dampers: dict[str, Any]

    def to_dict(self, thesis: bool = True) -> dict[str, Any]:
        """JSON-ready, SI; *thesis*: with the thesis' values of its own damper (left out for a user's damper).

        Parameters
        ----------
        thesis : bool
            Include the thesis' values (for its own damper).
        """
        return {"linear_d_s_nspm": self.d_s, "linear_d_s_source": self.d_s_source,
                **({"thesis_d_s_nspm": THESIS_D_S} if thesis else {}),
                "damper_setup": dict(self.dampers["physical"].setup),
                "settings": dict(self.dampers["physical"].settings),
                "cases": [c.to_dict(thesis) for c in self.cases]}


def compare(bike: HalfBike, damper_params, *, length: float = 1000.0, seeds: Sequence[int] = (1, 2, 3),
            d_s: float | None = None, cases=CASES, coupling: str = "subcycled",
            lut: LookupDamper | None = None, progress: bool | None = None,
            setup: Mapping[str, Any] | None = None) -> Comparison:
    """Ride the three damper models over each (class, km/h) of *cases*, *seeds* roads of *length* m each.

    *d_s* None: the physical model's equivalent linear damping on the first case (6.20)-(6.21).
    *setup*: the overrides (``--set``) *damper_params* carries, for the labels (its settings are shown too).

    Parameters
    ----------
    bike : HalfBike
        The half motorbike.
    damper_params : DamperParams
        The damper set (ridden as the physical model, its PVP table and a linear damper).
    length : float
        Length of each road [m].
    seeds : sequence of int
        Seeds of the roads of each case.
    d_s : float, optional
        Damping of the linear damper [N*s/m] (None: the physical model's equivalent linear damping on the first
        case, (6.20)-(6.21)).
    cases : sequence of (str, float)
        (ISO 8608 class, speed [km/h]) of each case (default: Tables 6.3 / 6.4).
    coupling : {"subcycled", "single"}
        Coupling of the physical damper.
    lut : LookupDamper, optional
        The look-up damper (None: the PVP table of *damper_params*).
    progress : bool, optional
        Show progress bars (None: when stderr is a terminal).
    setup : mapping, optional
        The overrides *damper_params* carries (its ride set-up), for the labels.
    """
    physical = PhysicalDamper(damper_params, dict(setup or {}))
    lut = lut or LookupDamper.from_damper(damper_params, setup)
    rides: dict[tuple[str, float], dict[str, list[RideResult]]] = {}
    for cls, kmh in cases:
        roads = [IsoRoad(cls, length, s) for s in seeds]
        rides[(cls, kmh)] = {"physical": [ride(bike, r, kmh / 3.6, physical, coupling=coupling, progress=progress)
                                          for r in roads],
                             "lut": [ride(bike, r, kmh / 3.6, lut, progress=progress) for r in roads]}
    if d_s is None:
        first = rides[(cases[0][0], cases[0][1])]["physical"]
        d_s = float(np.mean([r.metrics["equivalent_damping_nspm"] for r in first]))
        source = f"equivalent linear damping (6.21) of the physical model on the class {cases[0][0]} road"
    else:
        source = "given"
    linear = LinearDamper(d_s, physical.L_ext, physical.x_max)
    for cls, kmh in cases:
        rides[(cls, kmh)]["linear"] = [ride(bike, IsoRoad(cls, length, s), kmh / 3.6, linear, progress=progress)
                                       for s in seeds]
    results = [CaseResult(cls, kmh, {m: rides[(cls, kmh)][m] for m in MODELS}) for cls, kmh in cases]
    return Comparison(results, d_s, source, {"linear": linear, "lut": lut, "physical": physical})


def bump_rides(bike: HalfBike, dampers: dict[str, Any], speed_kmh: float = 30.0,
               coupling: str = "subcycled") -> dict[str, RideResult]:
    """Each damper over the 50 mm speed bump (Fig. 6.11).

    Parameters
    ----------
    bike : HalfBike
        The half motorbike.
    dampers : dict
        The damper models by name.
    speed_kmh : float
        Vehicle speed [km/h].
    coupling : {"subcycled", "single"}
        Coupling of the physical damper.
    """
    return {m: ride(bike, SpeedBump(), speed_kmh / 3.6, d, coupling=coupling, progress=False)
            for m, d in dampers.items()}


def subcycling_error(bike: HalfBike, road, speed: float, damper: PhysicalDamper,
                     substeps: int = 10) -> dict[str, Any]:
    """The subcycled ride (vehicle 1e-3 s, damper 1e-3/substeps s) against the single-rate one (1e-4 s).

    Returns NRMS differences of the signals (RMS difference over the reference's
    standard deviation), relative differences of the four measures and both times.

    Parameters
    ----------
    bike : HalfBike
        The half motorbike.
    road : IsoRoad, SpeedBump or RoadProfile
        The road.
    speed : float
        Vehicle speed [m/s].
    damper : PhysicalDamper
        The physical damper.
    substeps : int
        Damper steps per vehicle step of the subcycled ride.
    """
    sub = ride(bike, road, speed, damper, coupling="subcycled", substeps=substeps, progress=False)
    ref = ride(bike, road, speed, damper, coupling="single", progress=False)
    return coupling_error(sub, ref, substeps)


def coupling_error(sub: RideResult, ref: RideResult, substeps: int | None = None) -> dict[str, Any]:
    """Differences of a subcycled ride *sub* from the single-rate ride *ref* of the same road (see above).

    Parameters
    ----------
    sub : RideResult
        The subcycled ride.
    ref : RideResult
        The single-rate ride of the same road.
    substeps : int, optional
        Its substeps, recorded in the result.
    """
    n = min(len(sub.data), len(ref.data))
    out: dict[str, Any] = {"substeps": substeps, "calc_time_subcycled_s": sub.calc_time_s,
                           "calc_time_single_s": ref.calc_time_s}
    for name, col in (("sprung_acc", "ddz_s_mps2"), ("damper_length", "l_m"), ("damper_force", "F_N")):
        a, b = sub.columns()[col][:n], ref.columns()[col][:n]
        out[f"nrms_{name}"] = float(np.sqrt(np.mean((a - b) ** 2)) / np.std(b))
    for key, _ in METRICS[:4]:
        out[rel_key(key)] = float(sub.metrics[key] / ref.metrics[key] - 1.0)
    return out


def ride_difference(p, road_class: str = "D", speed_kmh: float = 30.0, length: float = 300.0,
                    seed: int = 1) -> tuple[float, float]:
    """(RMS sprung acceleration, maximum stroke) of the look-up-table damper relative to the physical one [%].

    Parameters
    ----------
    p : DamperParams
        The damper set.
    road_class : str
        ISO 8608 class of the road.
    speed_kmh : float
        Vehicle speed [km/h].
    length : float
        Road length [m].
    seed : int
        Seed of the road.
    """
    bike = HalfBike(load_vehicle("bmw-r1200gs-adventure"))
    road = IsoRoad(road_class, length, seed)
    phys = ride(bike, road, speed_kmh / 3.6, PhysicalDamper(p), progress=False).metrics
    lut = ride(bike, road, speed_kmh / 3.6, LookupDamper.from_damper(p), progress=False).metrics
    return (100 * (lut["rms_sprung_acc_mps2"] / phys["rms_sprung_acc_mps2"] - 1),
            100 * (lut["max_suspension_stroke_m"] / phys["max_suspension_stroke_m"] - 1))


def rel_key(key: str) -> str:
    """The key of a metric's relative difference: its name without the unit, ``_rel`` (a fraction):
    ``rms_sprung_acc_mps2`` -> ``rms_sprung_acc_rel``.

    Parameters
    ----------
    key : str
        A metric key, e.g. ``rms_sprung_acc_mps2``.
    """
    stem, _, unit = key.rpartition("_")
    return f"{stem}_rel" if stem and unit in ("mps2", "m", "s") else f"{key}_rel"


__all__ = ["compare", "Comparison", "CaseResult", "bump_rides", "subcycling_error", "coupling_error", "ride_difference",
           "THESIS", "THESIS_D_S",
           "METRICS", "MODELS", "CASES", "HEADERS", "headers", "TABLE_SCALE", "rel_key"]
