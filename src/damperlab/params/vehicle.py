"""Vehicle parameter sets: the half motorbike of Section 6.2 as TOML data (read by the damper sets' loader).

Same file format and validation style as the damper sets of
:mod:`damperlab.params.loader` (``[meta]`` + ``[parameters]`` with
``{ value, unit, source }`` entries, SI on load, ``--set KEY=VALUE``
overrides); the entry parser and the bound checks are the damper loader's own.
The bundled set ``bmw-r1200gs-adventure`` holds Tables 6.1 and 6.2.

The spring's free length is not a parameter: it is the damper-spring length
at ``alpha_2_0`` (see :mod:`damperlab.vehicle.halfbike`), so ``alpha_2_0`` is the
static position of the potential (6.3), which has no gravity term.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..units import parse_quantity
from .loader import _check_key, _si_unit, _value_from_entry, read_set
from .schema import Key

DATA = resources.files("damperlab.vehicle") / "data"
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
)
VEHICLE_KEYS_BY_NAME = {k.name: k for k in VEHICLE_KEYS}
_DEFAULTS = {"g": 9.81}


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
    from .._check import mapping, path_like
    path_like("load_vehicle", "name_or_path", name_or_path)
    mapping("load_vehicle", "overrides", overrides)
    sd = read_set(name_or_path, "vehicle", DATA, list_vehicles, tables=("meta", "parameters"))
    name, label, raw, meta = sd.name, sd.label, sd.parameters, sd.meta
    values: dict[str, Any] = {}
    sources: dict[str, str] = {}
    for k, entry in raw.items():
        if k not in VEHICLE_KEYS_BY_NAME:
            raise DamperlabError(f"{label}: vehicle parameter {k!r} is unknown; known keys: {', '.join(VEHICLE_KEYS_BY_NAME)}")
        values[k], sources[k] = _value_from_entry(VEHICLE_KEYS_BY_NAME[k], entry, label)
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
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            changes[k] = float(v)
        else:
            changes[k] = parse_quantity(str(v), name=f"--set {k}", expected=key.dimension,
                                        default_unit=_si_unit(key.dimension))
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
        _check_key(key, float(values[key.name]), label)
    lever_angle = values["alpha_2_0"] + values["alpha_3"]
    if not 5 * _DEG < lever_angle < 175 * _DEG:
        raise DamperlabError(f"{label}: alpha_2_0 + alpha_3 = {lever_angle / _DEG:.1f} deg must lie between 5 and "
                             "175 deg, or the damper has no lever on the swing arm (dl/dalpha_2 = a*h*sin(alpha_2 + alpha_3)/l)")
    return VehicleParams(name=name, sources=sources, **{k.name: float(values[k.name]) for k in VEHICLE_KEYS})


__all__ = ["VehicleParams", "VEHICLE_KEYS", "VEHICLE_KEYS_BY_NAME", "load_vehicle", "list_vehicles",
           "apply_vehicle_overrides"]
