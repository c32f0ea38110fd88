"""Unit parsing: turn ``(value, unit)`` pairs and ``"12 mm"`` strings into SI floats.

Parameter files, ``--set KEY=VALUE`` overrides and measurement-file headers all
go through :func:`to_si`, so there is one table of units in the code base.
Angles are converted to radians.
"""
from __future__ import annotations

import math
import re

from .errors import DamperlabError

# unit -> (factor to SI, dimension)
UNIT_TABLE: dict[str, tuple[float, str]] = {
    "m": (1.0, "length"), "mm": (1e-3, "length"), "cm": (1e-2, "length"), "um": (1e-6, "length"),
    "m2": (1.0, "area"), "mm2": (1e-6, "area"), "cm2": (1e-4, "area"),
    "m3": (1.0, "volume"), "mm3": (1e-9, "volume"), "cm3": (1e-6, "volume"), "l": (1e-3, "volume"),
    "kg": (1.0, "mass"), "g": (1e-3, "mass"),
    "s": (1.0, "time"), "ms": (1e-3, "time"),
    "Hz": (1.0, "frequency"),
    "Pa": (1.0, "pressure"), "kPa": (1e3, "pressure"), "MPa": (1e6, "pressure"),
    "GPa": (1e9, "pressure"), "bar": (1e5, "pressure"),
    "N": (1.0, "force"), "kN": (1e3, "force"),
    "N/m": (1.0, "stiffness"), "kN/m": (1e3, "stiffness"), "N/mm": (1e3, "stiffness"),
    "Ns/m": (1.0, "damping"), "N*s/m": (1.0, "damping"), "kNs/m": (1e3, "damping"),
    "Pa*s": (1.0, "viscosity"), "Pas": (1.0, "viscosity"), "mPa*s": (1e-3, "viscosity"), "cP": (1e-3, "viscosity"),
    "kg/m3": (1.0, "density"), "g/cm3": (1e3, "density"),
    "m/s": (1.0, "velocity"), "mm/s": (1e-3, "velocity"),
    "m/s2": (1.0, "acceleration"), "mm/s2": (1e-3, "acceleration"),
    "rad": (1.0, "angle"), "deg": (math.pi / 180.0, "angle"),
    "1": (1.0, "dimensionless"), "-": (1.0, "dimensionless"), "%": (1e-2, "dimensionless"),
    "km/h": (1.0 / 3.6, "velocity"), "km": (1e3, "length"), "mph": (0.44704, "velocity"),
    # imperial units of dyno exports (exact definitions: 1 in = 25.4 mm, 1 lbf = 4.4482216152605 N)
    "in": (0.0254, "length"), "in/s": (0.0254, "velocity"), "lbf": (4.4482216152605, "force"),
    "psi": (4.4482216152605 / 0.0254 ** 2, "pressure"), "kgf": (9.80665, "force"),
    "cSt": (1e-6, "kinematic viscosity"), "mm2/s": (1e-6, "kinematic viscosity"), "m2/s": (1.0, "kinematic viscosity"),
    "degC": (1.0, "celsius"),              # temperatures on the Celsius scale (keys named *_C), kept in degC
    "1/K": (1.0, "expansivity"), "W/m2K": (1.0, "heat transfer"), "J/K": (1.0, "heat capacity"),
}

#: the unit a value of a dimension is written and shown in (set files, pages, figures), with its factor to SI:
#: what a designer reads (mm, bar, deg); a dimension not listed is written in SI
DISPLAY_UNITS: dict[str, tuple[str, float]] = {
    "length": ("mm", 1e-3), "pressure": ("bar", 1e5), "angle": ("deg", math.pi / 180.0),
    "area": ("mm2", 1e-6), "volume": ("cm3", 1e-6),
}

_ALIASES = {"m^2": "m2", "mm^2": "mm2", "m^3": "m3", "kg/m^3": "kg/m3", "m/s^2": "m/s2",
            "N s/m": "Ns/m", "N.s/m": "Ns/m", "Pa s": "Pa*s", "Pa.s": "Pa*s", "L": "l",
            "degree": "deg", "degrees": "deg", "": "1",
            "inch": "in", "ips": "in/s", "in/sec": "in/s", "lb": "lbf", "lbs": "lbf", "mm/sec": "mm/s",
            "m/sec": "m/s", "sec": "s", "msec": "ms"}


def dimension_of(unit: str) -> str:
    """The physical dimension of *unit* (``'length'``, ``'pressure'``, ...).

    Parameters
    ----------
    unit : str
        A unit, e.g. "mm", "bar", "N*s/m".
    """
    u = _ALIASES.get(unit.strip(), unit.strip())
    if u not in UNIT_TABLE:
        raise DamperlabError(f"unit {unit!r} is unknown; known units: {', '.join(sorted(UNIT_TABLE))}")
    return UNIT_TABLE[u][1]


def to_si(value: float | str, unit: str, *, name: str = "value", expected: str | None = None) -> float:
    """Convert *value* in *unit* to SI; check its dimension against *expected* when given."""
    u = _ALIASES.get(unit.strip(), unit.strip())
    if u not in UNIT_TABLE:
        raise DamperlabError(f"{name}: unit {unit!r} is unknown; known units: {', '.join(sorted(UNIT_TABLE))}")
    factor, dim = UNIT_TABLE[u]
    if expected is not None and dim != expected:
        what = name.rsplit(": ", 1)[-1]       # "file.toml: p_gas0" -> "p_gas0 must be a pressure"
        raise DamperlabError(f"{name}: unit {unit!r} is a {dim}, but {what} must be a {expected}")
    if isinstance(value, bool):
        raise DamperlabError(f"{name}: value {value!r} is not a number")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise DamperlabError(f"{name}: value {_short(value)} is not a number") from None
    except OverflowError:
        raise DamperlabError(f"{name}: value {_short(value)} is too large to be a number (beyond 1.8e308)") from None
    if not math.isfinite(v):
        raise DamperlabError(f"{name}: value {_short(value)} is not a finite number")
    out = v * factor
    if not math.isfinite(out):
        raise DamperlabError(f"{name}: value {_short(value)} {unit} overflows in SI units")
    return out


def _short(value: object, limit: int = 40) -> str:
    """repr of *value*, cut to *limit* characters (a 400-digit integer in a message is not readable)."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit - 12]}...({len(text)} characters)"


_QTY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?inf|nan)\s*(.*?)\s*$", re.IGNORECASE)


def parse_quantity(text: str, *, name: str = "value", expected: str | None = None,
                   default_unit: str = "1") -> float:
    """Parse ``"12 mm"``, ``"1.5e6"`` or ``"15deg"`` into an SI float.

    A bare number is taken in *default_unit* (SI by convention)."""
    m = _QTY.match(str(text))
    if not m:
        raise DamperlabError(f"{name}: {text!r} is not a number with an optional unit (e.g. '12 mm')")
    number, unit = m.group(1), m.group(2) or default_unit
    return to_si(number, unit, name=name, expected=expected)
