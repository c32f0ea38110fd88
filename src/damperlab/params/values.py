"""One value of a set file: the one parser of ``{value, unit, source}`` entries, and the rules a value obeys.

Every value a damper set, a vehicle set or a stack file holds goes through :func:`parse_entry`: a table
``{ value, unit, source }``, a string with a unit (``"12 mm"``) or a plain number, converted to SI by
:func:`damperlab.units.to_si`. Set files are strict (every value says where it comes from and carries its
unit); stack files are lenient (a plain number is SI, a string may carry its unit, the source is optional).
A value given on the command line (``--set``) or to ``replace()`` goes through :func:`coerce_value`; its
bounds are checked by :func:`check_key` and :func:`check_plausible`.
"""
from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from typing import Any, cast

from ..errors import DamperlabError
from ..units import parse_quantity, to_si
from .schema import Adjuster, Key


def si_unit(dimension: str) -> str:
    """The SI unit damperlab holds a value of *dimension* in (``"length"`` -> ``"m"``; ``"1"`` when dimensionless).

    Parameters
    ----------
    dimension : str
        A key's dimension (``"length"``, ``"pressure"``, ...).
    """
    return {"length": "m", "area": "m2", "volume": "m3", "mass": "kg", "time": "s", "pressure": "Pa",
            "force": "N", "stiffness": "N/m", "damping": "Ns/m", "viscosity": "Pa*s", "density": "kg/m3",
            "velocity": "m/s", "acceleration": "m/s2", "angle": "rad", "frequency": "Hz",
            "kinematic viscosity": "m2/s", "celsius": "degC", "expansivity": "1/K", "heat transfer": "W/m2K",
            "heat capacity": "J/K"}.get(dimension, "1")


def parse_entry(entry: Any, name: str, dimension: str, *, strict: bool = True) -> tuple[float, str]:
    """``(SI value, source)`` of one entry of a set or stack file: the one parser of ``{value, unit, source}``.

    Parameters
    ----------
    entry : Any
        A table ``{ value, unit, source }``, a string with a unit (``"12 mm"``) or a number.
    name : str
        How messages name the value (``"tfx-baseline: D_c"``).
    dimension : str
        The dimension the value must have (``"length"``).
    strict : bool
        Set files (True): a table must give its source, its unit defaults to ``"1"``, and a plain entry must be a
        number of a dimensionless key. Stack files (False): the source is optional, a table's unit and a plain
        number default to SI, and a string may carry its unit.
    """
    si = "1" if dimension == "dimensionless" else si_unit(dimension)
    if isinstance(entry, Mapping):
        unknown = set(entry) - {"value", "unit", "source"}
        if unknown:
            raise DamperlabError(f"{name} has unknown fields {sorted(unknown)}; allowed: value, unit, source")
        if "value" not in entry:
            raise DamperlabError(f"{name} has no 'value'")
        unit = str(entry.get("unit", "1" if strict else si))
        source = str(entry.get("source", ""))
        if strict and not source:
            raise DamperlabError(f"{name} has no 'source'; every value must say where it comes from")
        raw = entry["value"]
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            raise DamperlabError(f"{name} = {raw!r} is not a number")
        return to_si(raw, unit, name=name, expected=dimension), source
    if strict:
        if dimension != "dimensionless":
            raise DamperlabError(f"{name} = {entry!r} has no unit; write {{ value = ..., unit = \"...\", source = \"...\" }}")
        if isinstance(entry, bool) or not isinstance(entry, (int, float)):
            raise DamperlabError(f"{name} = {entry!r} is not a number")
        return to_si(entry, "1", name=name, expected=dimension), ""
    if isinstance(entry, str):
        return parse_quantity(entry, name=name, expected=dimension, default_unit=si), ""
    if isinstance(entry, bool) or not isinstance(entry, (int, float)):
        raise DamperlabError(f"{name} = {entry!r} is not a number (write e.g. 0.005, \"5 mm\" or "
                             f"{{ value = 5, unit = \"mm\" }})")
    return to_si(entry, si, name=name, expected=dimension), ""


def choice_index(key: Key, value: Any, label: str) -> float:
    """The index of a typed option's name (``loss_model = "orifice-gap"``), or a one-line error.

    Parameters
    ----------
    key : Key
        The typed option (its ``choices``).
    value : Any
        The name given.
    label : str
        How messages name the set.
    """
    if isinstance(value, str) and value in key.choices:
        return float(key.choices.index(value))
    raise DamperlabError(f"{label}: {key.name} = {value!r} must be one of {', '.join(map(repr, key.choices))}")


def value_from_entry(key: Key, entry: Any, label: str) -> tuple[float, str]:
    """``(SI value, source)`` of a set file's entry for *key* (:func:`parse_entry`, strict), checked against
    :data:`PLAUSIBLE_MAX`; a typed option gives its index.

    Parameters
    ----------
    key : Key
        The parameter key.
    entry : Any
        The entry as the file holds it.
    label : str
        How messages name the set.
    """
    if key.choices:
        if isinstance(entry, Mapping):
            unknown = set(entry) - {"value", "source", "unit"}
            if unknown or "value" not in entry or str(entry.get("unit", "1")) != "1":
                raise DamperlabError(f"{label}: {key.name} must be a name or {{ value = \"...\", source = \"...\" }}")
            return choice_index(key, entry["value"], label), str(entry.get("source", "")) or "given"
        return choice_index(key, entry, label), "given"
    value, source = parse_entry(entry, f"{label}: {key.name}", key.dimension)
    return check_plausible(key, value, label), source


def coerce_value(key: Key, value: Any, label: str) -> float:
    """One value given to ``--set``, ``load_damper`` overrides or ``replace()`` as an SI float.

    A number is SI; a string is parsed by :func:`damperlab.units.parse_quantity` against the key's
    dimension (a bare number in a string is SI); anything else is refused in one sentence.

    Parameters
    ----------
    key : damperlab.params.schema.Key
        The parameter key (its dimension).
    value : float or str
        A number (SI) or a string with a unit (e.g. '12 mm').
    label : str
        Names the value in messages.

    Returns
    -------
    float
        The value in SI.
    """
    if isinstance(value, str):
        default_unit = "1" if key.dimension == "dimensionless" else si_unit(key.dimension)
        return parse_quantity(value, name=label, expected=key.dimension, default_unit=default_unit)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise DamperlabError(f"{label} = {value!r}: must be a number (SI) or a string with a unit, "
                             f"e.g. '12 mm'; got {type(value).__name__}")
    return to_si(cast(float, value), "1", name=label)       # to_si converts (a 400-digit int: one sentence)


#: values beyond these (SI) are refused as outside any damper or motorcycle (e.g. L_0 = 1e30 mm, m_s = 1e30 kg):
#: the model would run, and its numbers would mean nothing
PLAUSIBLE_MAX = {"length": 10.0, "area": 1.0, "volume": 1.0, "mass": 1.0e4, "pressure": 1.0e11, "stiffness": 1.0e10,
                 "damping": 1.0e7, "viscosity": 1.0e3, "density": 1.0e5, "velocity": 1.0e3, "acceleration": 1.0e3,
                 "force": 1.0e7, "time": 1.0e6, "frequency": 1.0e6, "dimensionless": 1.0e12}


def check_plausible(key: Key, v: float, label: str) -> float:
    """Refuse a value read from a file or --set beyond :data:`PLAUSIBLE_MAX` (the Python API's replace() may
    still take idealised limits such as an incompressible oil, beta_l = 1e15 Pa).

    Parameters
    ----------
    key : Key
        The parameter key (its dimension).
    v : float
        The value in SI.
    label : str
        How messages name the set.
    """
    cap = PLAUSIBLE_MAX.get(key.dimension)
    if cap is not None and abs(v) > cap:
        raise DamperlabError(f"{label}: {key.name} = {v:g} {si_unit(key.dimension)} is beyond the plausible limit "
                             f"of {cap:g} {si_unit(key.dimension)} for a {key.dimension} ({key.description})")
    return v


def check_key(key: Key, v: float, label: str) -> None:
    """Refuse a value outside its key's rules (finite, whole, bounds, a typed option's index).

    Parameters
    ----------
    key : Key
        The parameter key.
    v : float
        The value in SI.
    label : str
        How messages name the set.
    """
    if key.choices:
        if not (v == int(v) and 0 <= v < len(key.choices)):
            raise DamperlabError(f"{label}: {key.name} must be one of {', '.join(map(repr, key.choices))}")
        return
    if not math.isfinite(v):
        raise DamperlabError(f"{label}: {key.name} = {v} is not a finite number")
    if key.integer and v != int(v):
        raise DamperlabError(f"{label}: {key.name} = {v} must be a whole number")
    if key.adjuster is not None and not key.adjuster.min <= v <= key.adjuster.max:
        raise DamperlabError(adjuster_refusal(key.adjuster, v, label))
    if key.lo is not None and (v < key.lo or (key.lo_open and v == key.lo)):
        rule = f"{'>' if key.lo_open else '>='} {key.lo:g}"
        raise DamperlabError(f"{label}: {key.name} = {v:g} must be {rule} ({key.description})")
    if key.hi is not None and (v > key.hi or (key.hi_open and v == key.hi)):
        rule = f"{'<' if key.hi_open else '<='} {key.hi:g}"
        raise DamperlabError(f"{label}: {key.name} = {v:g} must be {rule} ({key.description})")


def adjuster_refusal(adjuster: Adjuster, v: float, label: str) -> str:
    """The one sentence that refuses a setting outside its adjuster's range, naming the adjuster and the range.

    Parameters
    ----------
    adjuster : Adjuster
        The adjuster (its key, label and range).
    v : float
        The setting refused.
    label : str
        How messages name the set or the option (``"--set n_c"``).
    """
    return (f"{label}: {adjuster.key} = {v:g} lies outside the range of the adjuster {adjuster.key} "
            f"({adjuster.label}): {adjuster.range_text}")


__all__ = ["adjuster_refusal", "parse_entry", "value_from_entry", "choice_index", "coerce_value", "si_unit", "check_plausible",
           "check_key", "PLAUSIBLE_MAX"]
