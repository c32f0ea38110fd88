"""Vehicle parameter sets: the half motorbike of Section 6.2 as TOML data (read by the damper sets' loader).

Same file format and validation style as the damper sets of
:mod:`damperlab.params.loader` (``[meta]`` + ``[parameters]`` with
``{ value, unit, source }`` entries, SI on load, ``--set KEY=VALUE``
overrides); the entry parser and the bound checks are the damper loader's own.
The bundled set ``bmw-r1200gs-adventure`` holds Tables 6.1 and 6.2.

The spring's free length is not a parameter: it is the damper-spring length
at ``alpha_2_0`` (see :mod:`damperlab.vehicle.halfbike`), so ``alpha_2_0`` is the
static position of the potential (6.3), which has no gravity term.

The end stops (not in the thesis, whose model has none; issue 27): a top-out stop beyond full extension
(x < 0) and a bump stop beyond the stroke (x > x_max, the damper's own), elastomers acting along the
damper on the penetration d beyond the stroke's end with the force (see
:func:`damperlab.vehicle.integrators.stop_force`)

    F_stop = max(0, k_stop d (1 + (d / d_stop)^2) (1 + d' / v_stop))

a progressive spring (linear rate k_stop, doubled force at d = d_stop) with Hunt-Crossley damping
(Hunt & Crossley 1975, J. Appl. Mech. 42: 440-445: damping proportional to the elastic force, so the force
starts from zero at contact and never pulls at separation; coefficient of restitution
e ~ 1 - 2/3 v_in / v_stop). The defaults are chosen for the bike, not measured (engineering reasons in
:data:`STOP_DEFAULTS`); ``k_stop = 0`` takes the stops off (the thesis' model). Inside the stroke they are
exactly zero: a ride that stays inside is the one without stops, bit for bit.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from .._check import mapping, path_like
from ..errors import DamperlabError
from .loader import read_set
from .schema import Key
from .values import check_key, coerce_value, value_from_entry

DATA = resources.files("damperlab.vehicle") / "data"
#: the bundled vehicle set that ``damperlab ride`` and the workbench's Ride page ride by default (Tables 6.1, 6.2)
DEFAULT_VEHICLE = "bmw-r1200gs-adventure"
_DEG = math.pi / 180.0

VEHICLE_KEYS: tuple[Key, ...] = (
    Key("a", "length", "swing-arm pivot to the lower damper eye (Table 6.2, Fig. 6.4)", lo=0, lo_open=True),
    Key("b", "length", "lower damper eye to the wheel centre (Table 6.2)", lo=0, lo_open=True),
    Key("h", "length", "swing-arm pivot to the upper damper eye on the frame (Table 6.2)", lo=0, lo_open=True),
    Key("alpha_2_0", "angle", "static swing-arm angle above horizontal (Table 6.2)",
        lo=-math.pi / 2, hi=math.pi / 2, lo_open=True, hi_open=True),
    Key("alpha_3", "angle", "angle of the upper damper eye seen from the pivot (Table 6.2)",
        lo=0, hi=math.pi, lo_open=True, hi_open=True),
    Key("k_s", "stiffness", "suspension spring stiffness along the damper (Table 6.2)", lo=0, lo_open=True),
    Key("k_t", "stiffness", "vertical tyre stiffness (Table 6.2)", lo=0, lo_open=True),
    Key("m_s", "mass", "sprung mass (Table 6.2)", lo=0, lo_open=True),
    Key("m_u", "mass", "unsprung mass (Table 6.2)", lo=0, lo_open=True),
    Key("g", "acceleration", "gravity; only for the tyre lift-off check (the model (6.3) has none)",
        required=False, lo=0),
    Key("k_stop", "stiffness", "linear rate of the top-out and bump stops along the damper (0: no stops)",
        required=False, lo=0),
    Key("d_stop", "length", "progression of the stops: their force is twice the linear one at this penetration",
        required=False, lo=0, lo_open=True),
    Key("v_stop", "velocity", "Hunt-Crossley damping of the stops: the penetration rate that doubles their force",
        required=False, lo=0, lo_open=True),
)
VEHICLE_KEYS_BY_NAME = {k.name: k for k in VEHICLE_KEYS}
#: The stops' defaults, for the thesis' BMW with its 78 mm damper (engineering reasons, not measurements):
#: the stops must hold the damper within a few mm of its stroke's ends, where the physical damper's chambers
#: are still defined (tfx-baseline's rebound chamber A_r x + V_r_dead empties 10.3 mm beyond full extension),
#: against the relative kinetic energy of the wheel and the frame, 1/2 m_eff x'^2 with
#: m_eff = mu / MR^2 = 21.3 kg / 0.295^2 = 245 kg at the damper (mu the reduced mass of m_s and m_u, MR the
#: motion ratio): at 2 m/s, the fastest damper rate an ISO class E road at 80 km/h gives (measured), that is
#: 490 J, which the stop's spring energy k_stop d^2 / 2 (1 + d^2 / (2 d_stop^2)) reaches at d = 4.7 mm
#: (:func:`damperlab.vehicle.integrators.stop_penetration`). Stiffer is bounded by the ride's step: the
#: wheel on the stop at its 5 mm tangent rate, k_stop (1 + 3 (d / d_stop)^2) MR^2 / m_u, must keep
#: omega * 1 ms below about 1 (RK4's stability limit is 2.8): 0.8 here. v_stop = 2 m/s gives a
#: restitution e ~ 1 - 2/3 * 1 / 2 = 0.67 at a 1 m/s impact, an elastomer's (0.5-0.8).
STOP_DEFAULTS = {"k_stop": 2.0e7, "d_stop": 3.0e-3, "v_stop": 2.0}
_DEFAULTS = {"g": 9.81, **STOP_DEFAULTS}


@dataclasses.dataclass(frozen=True)
class VehicleParams:
    """An immutable, validated half-motorbike parameter set in SI units (angles in rad), Section 6.2.

    Parameters
    ----------
    name : str
        The set's name.
    a : float
        Swing-arm pivot to the lower damper eye [m] (Table 6.2, Fig. 6.4).
    b : float
        Lower damper eye to the wheel centre [m].
    h : float
        Swing-arm pivot to the upper damper eye on the frame [m].
    alpha_2_0 : float
        Static swing-arm angle above horizontal [rad].
    alpha_3 : float
        Angle of the upper damper eye seen from the pivot [rad].
    k_s : float
        Suspension spring stiffness along the damper [N/m].
    k_t : float
        Vertical tyre stiffness [N/m].
    m_s : float
        Sprung mass [kg].
    m_u : float
        Unsprung mass [kg].
    g : float
        Gravity [m/s2], for the tyre lift-off check only.
    k_stop : float
        Linear rate of the top-out and bump stops along the damper [N/m] (0: no stops).
    d_stop : float
        Progression of the stops [m]: their spring force is k_stop d (1 + (d / d_stop)^2).
    v_stop : float
        Hunt-Crossley damping of the stops [m/s]: the force is multiplied by (1 + d' / v_stop).
    sources : Mapping[str, str]
        Where each value comes from.
    """

    name: str
    a: float
    b: float
    h: float
    alpha_2_0: float
    alpha_3: float
    k_s: float
    k_t: float
    m_s: float
    m_u: float
    g: float = 9.81
    k_stop: float = STOP_DEFAULTS["k_stop"]
    d_stop: float = STOP_DEFAULTS["d_stop"]
    v_stop: float = STOP_DEFAULTS["v_stop"]
    sources: Mapping[str, str] = dataclasses.field(default_factory=dict, compare=False)

    def to_dict(self) -> dict[str, float]:
        """All values as a flat dict in SI units."""
        return {k.name: getattr(self, k.name) for k in VEHICLE_KEYS}

    def replace(self, **changes: float) -> VehicleParams:
        """A validated copy with some values changed.

        Parameters
        ----------
        **changes : float
            Key -> new value in SI units (angles in rad).
        """
        values: dict[str, Any] = self.to_dict()
        for key, val in changes.items():
            if key not in VEHICLE_KEYS_BY_NAME:
                raise DamperlabError(f"vehicle parameter {key!r} is unknown; known keys: {', '.join(VEHICLE_KEYS_BY_NAME)}")
            values[key] = val
        return _build(self.name, values, dict(self.sources))


def list_vehicles() -> list[str]:
    """Names of the bundled vehicle parameter sets."""
    return sorted(p.name[:-5] for p in DATA.iterdir() if p.name.endswith(".toml"))


def load_vehicle(name_or_path: str | Path, overrides: Mapping[str, Any] | None = None) -> VehicleParams:
    """Load a bundled vehicle set by name (``"bmw-r1200gs-adventure"``) or a TOML file, then apply overrides.

    Parameters
    ----------
    name_or_path : str or Path
        A bundled vehicle set's name (:func:`list_vehicles`) or a TOML file.
    overrides : Mapping[str, Any], optional
        Key -> value: numbers are SI, strings may carry units (``"140 kN/m"``).

    Raises
    ------
    DamperlabError
        With a one-line message on any invalid input.
    """
    path_like("load_vehicle", "name_or_path", name_or_path)
    mapping("load_vehicle", "overrides", overrides)
    sd = read_set(name_or_path, "vehicle", DATA, list_vehicles, tables=("meta", "parameters"))
    name, label, raw, meta = sd.name, sd.label, sd.parameters, sd.meta
    values: dict[str, Any] = {}
    sources: dict[str, str] = {}
    for k, entry in raw.items():
        if k not in VEHICLE_KEYS_BY_NAME:
            raise DamperlabError(f"{label}: vehicle parameter {k!r} is unknown; known keys: {', '.join(VEHICLE_KEYS_BY_NAME)}")
        values[k], sources[k] = value_from_entry(VEHICLE_KEYS_BY_NAME[k], entry, label)
    params = _build(str(meta.get("name", name)), values, sources, label)
    if overrides:
        params = apply_vehicle_overrides(params, overrides)
    return params


def apply_vehicle_overrides(params: VehicleParams, overrides: Mapping[str, Any]) -> VehicleParams:
    """Apply ``--set`` style overrides (strings may carry units, bare numbers are SI) and re-validate.

    Parameters
    ----------
    params : VehicleParams
        The vehicle set.
    overrides : mapping
        Key -> value: numbers are SI, strings may carry units (``"140 kN/m"``).
    """
    changes: dict[str, float] = {}
    for k, v in overrides.items():
        key = VEHICLE_KEYS_BY_NAME.get(k)
        if key is None:
            raise DamperlabError(f"--set {k}: unknown vehicle parameter; known keys: {', '.join(VEHICLE_KEYS_BY_NAME)}")
        changes[k] = coerce_value(key, v if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v),
                                  f"--set {k}")
    new = params.replace(**changes)
    srcs = dict(new.sources)
    srcs.update({k: "override (--set)" for k in changes})
    return dataclasses.replace(new, sources=srcs)


def _build(name: str, values: dict[str, Any], sources: dict[str, str], label: str | None = None) -> VehicleParams:
    label = label or name
    for key in VEHICLE_KEYS:
        if values.get(key.name) is None:
            if key.name in _DEFAULTS:
                values[key.name] = _DEFAULTS[key.name]
                sources.setdefault(key.name, "default")
                continue
            raise DamperlabError(f"{label}: vehicle parameter {key.name} ({key.description}) is missing")
        check_key(key, float(values[key.name]), label)
    lever_angle = values["alpha_2_0"] + values["alpha_3"]
    if not 5 * _DEG < lever_angle < 175 * _DEG:
        raise DamperlabError(f"{label}: alpha_2_0 + alpha_3 = {lever_angle / _DEG:.1f} deg must lie between 5 and "
                             "175 deg, or the damper has no lever on the swing arm (dl/dalpha_2 = a*h*sin(alpha_2 + alpha_3)/l)")
    return VehicleParams(name=name, sources=sources, **{k.name: float(values[k.name]) for k in VEHICLE_KEYS})


__all__ = ["VehicleParams", "VEHICLE_KEYS", "STOP_DEFAULTS", "VEHICLE_KEYS_BY_NAME", "load_vehicle", "list_vehicles",
           "apply_vehicle_overrides", "DEFAULT_VEHICLE"]
