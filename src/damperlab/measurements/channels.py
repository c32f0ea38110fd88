"""Channels of a rig export: which column is time, position, force, temperature; units, sign and zero.

A mapping (``--columns``, or a dyno profile's ``[columns]``) names the column
of each quantity, optionally with its unit::

    time=Timestamp,position=Displacement (mm),force=Force (N),temperature=Temperature (C)
    position=Displacement:mm,force=Load:lbf

Without a mapping the obvious columns are guessed: names holding time,
force or load, displacement or position (or x, stroke, travel), and
temperature, with a unit of the right kind (``Force (V)`` is not a force,
``Force (N)`` is). Units come from the name, as a suffix (``x_mm``, ``F_kN``)
or in brackets (``position [mm]``, ``Force (lbf)``, ``v (in/s)``); a time column
of date-times needs none. Every other column is kept as an extra channel,
whatever its unit (a volt channel stays in volts). Temperatures are held in
degrees Celsius (C, degC, K, F).

Signs and zero (the model's conventions, Section 4.1 and (4.5): x the
compression from full extension, F negative in compression) are made from
the file's by ``force_positive`` (compression | rebound: which stroke the
file's force is positive in), ``position_positive`` (compression | extension)
and ``position_zero`` (min | max | first | a value: the file's position at full
extension, in the position column's unit unless one is given).
"""
from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..units import dimension_of, parse_quantity, to_si
from .raw import DATETIME, MAX_ROWS, TEXT, RawTable
from .readers import read_raw
from .tables import merge_metadata, parse_header_cell

ROLES = ("time", "position", "force", "temperature")
ROLE_DIMENSION = {"time": "time", "position": "length", "force": "force", "temperature": "temperature"}
#: words of a column name that point to a quantity (lower case)
ROLE_WORDS = {"time": ("t", "time", "timestamp", "zeit", "datetime", "date"),
              "position": ("x", "pos", "position", "displacement", "disp", "stroke", "travel"),
              "force": ("f", "force", "load"),
              "temperature": ("temp", "temperature", "thermocouple")}
#: temperature units -> (scale, offset) to degrees Celsius
TEMPERATURE_UNITS = {"C": (1.0, 0.0), "degC": (1.0, 0.0), "°C": (1.0, 0.0), "deg C": (1.0, 0.0), "celsius": (1.0, 0.0),
                     "K": (1.0, -273.15), "F": (5.0 / 9.0, -32.0 * 5.0 / 9.0), "degF": (5.0 / 9.0, -32.0 * 5.0 / 9.0),
                     "°F": (5.0 / 9.0, -32.0 * 5.0 / 9.0)}
FORCE_POSITIVE = ("compression", "rebound")
#: metadata key the reader sets when the force looks flipped and the file's convention was not stated
SIGN_UNSTATED = "sign_convention_unstated"
POSITION_POSITIVE = ("compression", "extension")

def unit_dimension(unit: str) -> str | None:
    """The dimension of *unit*, 'temperature' for the temperature units, None when unknown (e.g. V)."""
    if unit.strip() in TEMPERATURE_UNITS:
        return "temperature"
    try:
        return dimension_of(unit)
    except DamperlabError:
        return None


def _words(name: str) -> set[str]:
    return {w for w in re.split(r"[^a-z0-9]+", name.lower()) if w}


def _role_of(name: str) -> str | None:
    words = _words(name)
    for role in ("temperature", "time", "force", "position"):
        if words & set(ROLE_WORDS[role]):
            return role
    return None


@dataclasses.dataclass(frozen=True)
class Channel:
    """A quantity's column and how its values turn into SI (temperature: degrees Celsius)."""
    role: str
    column: str
    unit: str | None             # None: a date-time column
    how: str                     # 'named in --columns' / 'from the profile' / 'guessed'


def parse_columns(text: str | Mapping[str, str] | None) -> dict[str, tuple[str, str | None]]:
    """``'time=Timestamp,position=Displacement:mm'`` -> {'time': ('Timestamp', None), 'position': ('Displacement', 'mm')}."""
    if text is None:
        return {}
    if isinstance(text, Mapping):
        items = list(text.items())
    else:
        parts = re.split(r",(?=\s*[A-Za-z_]+\s*=)", str(text))
        items = []
        for part in parts:
            if not part.strip():
                continue
            if "=" not in part:
                raise DamperlabError(f"--columns {text!r}: {part.strip()!r} is not ROLE=COLUMN (e.g. "
                                     "'time=Timestamp,force=Force (N)')")
            k, v = part.split("=", 1)
            items.append((k.strip(), v.strip()))
    out: dict[str, tuple[str, str | None]] = {}
    for role, col in items:
        if role not in ROLES:
            raise DamperlabError(f"--columns: {role!r} is not a quantity; choose from {', '.join(ROLES)}")
        if role in out:
            raise DamperlabError(f"--columns gives the {role} twice; give it once")
        col = str(col).strip()
        unit = None
        if ":" in col:
            name, _, u = col.rpartition(":")
            if unit_dimension(u) is not None:
                col, unit = name.strip(), u.strip()
        if not col:
            raise DamperlabError(f"--columns: the {role} names no column")
        out[role] = (col, unit)
    return out


@dataclasses.dataclass(frozen=True)
class ReadOptions:
    """How to read a rig export: column mapping, conventions, format details (all optional)."""
    columns: str | Mapping[str, str] | None = None
    force_positive: str | None = None          # compression | rebound (default: rebound, the model's)
    position_positive: str | None = None       # compression | extension (default: compression)
    position_zero: str | float | None = None   # min | max | first | a value (default: as in the file)
    sheet: str | int | None = None
    group: str | None = None
    sep: str | None = None
    decimal: str | None = None
    resample: bool = False
    tolerance: float = 0.05
    profile: Any = None                        # a damperlab.measurements.profiles.Profile
    max_rows: int = MAX_ROWS

    def merged(self) -> ReadOptions:
        """These options over the profile's (an explicit option wins)."""
        p = self.profile
        if p is None:
            return self
        cols = dict(parse_columns(p.columns)) if p.columns else {}
        cols.update(parse_columns(self.columns))
        return dataclasses.replace(
            self, columns={k: (f"{c}:{u}" if u else c) for k, (c, u) in cols.items()} or None,
            force_positive=self.force_positive or p.force_positive,
            position_positive=self.position_positive or p.position_positive,
            position_zero=self.position_zero if self.position_zero is not None else p.position_zero,
            sheet=self.sheet if self.sheet is not None else p.sheet, group=self.group or p.group,
            sep=self.sep or p.sep, decimal=self.decimal or p.decimal)


def resolve_channels(raw: RawTable, columns: str | Mapping[str, str] | None = None,
                     how: str = "named in --columns") -> dict[str, Channel]:
    """The column of each quantity: the mapping's, else guessed; time, position and force are required."""
    label = raw.label
    given = parse_columns(columns)
    chosen: dict[str, Channel] = {}
    for role, (col, unit) in given.items():
        if col not in raw.columns:
            near = [c for c in raw.columns if c.lower() == col.lower()]
            if not near:
                # by name and unit: 'Force' or 'Force (N)' for a logger's channel 'Force [N]' (TDMS, MDF; issue 25)
                want = parse_header_cell(col)
                near = [c for c in raw.columns if parse_header_cell(c)[0] == want[0]
                        and want[1] in (None, parse_header_cell(c)[1])]
            if len(near) == 1:
                col = near[0]
            elif role == "time" and raw.time_base is not None and not near:
                col = raw.time_base        # a logger's waveform increment or master channel is the time
            else:
                raise DamperlabError(f"{label}: --columns names column {col!r} for the {role}, but the file has no "
                                     f"such column; its columns: {', '.join(raw.columns)}")
        if unit is None:
            unit = parse_header_cell(col)[1]
        chosen[role] = Channel(role, col, unit, how)
    for role in ROLES:
        if role in chosen:
            continue
        cands: list[tuple[str, str | None, bool]] = []
        for col in raw.columns:
            if col in {c.column for c in chosen.values()}:
                continue
            name, unit = parse_header_cell(col)
            if _role_of(name) != role and not (role == "time" and name in ("t",)):
                continue
            if role == "time" and raw.kinds.get(col) == DATETIME:
                cands.append((col, None, True))
                continue
            ok = unit is not None and unit_dimension(unit) == ROLE_DIMENSION[role]
            cands.append((col, unit, ok))
        good = [c for c in cands if c[2]]
        if len(good) > 1:
            if role == "temperature":
                good = good[:1]
            else:
                raise DamperlabError(f"{label}: two columns give the {role} ({good[0][0]!r} and {good[1][0]!r}); "
                                     f"keep one or choose with --columns '{role}=COLUMN'")
        if good:
            chosen[role] = Channel(role, good[0][0], good[0][1], "guessed")
        elif role != "temperature" and cands:
            col, unit, _ = cands[0]
            if unit is None:
                raise DamperlabError(f"{label}: column {col!r} declares no unit; write it as e.g. "
                                     f"'{parse_header_cell(col)[0]} [unit]' or give it with --columns "
                                     f"'{role}={col}:UNIT'")
            dim = unit_dimension(unit)
            raise DamperlabError(f"{label}: column {col!r}: unit {unit!r} is "
                                 f"{'a ' + dim if dim else 'not a unit damperlab knows'}; the {role} column needs "
                                 f"a {ROLE_DIMENSION[role]} unit (choose another column with --columns "
                                 f"'{role}=COLUMN', or give the unit as '{role}={col}:UNIT')")
    missing = [r for r in ("time", "position", "force") if r not in chosen]
    if missing:
        hints = {"time": "time (t_s or 'time [unit]')", "position": "position (x_m or 'position [unit]')",
                 "force": "force (F_N or 'force [unit]')"}
        if raw.format in ("tdms", "mdf"):
            raise DamperlabError(f"{label}: no {' and no '.join(missing)} channel (found by name and unit, e.g. "
                                 f"'Force' in N); the {raw.format.upper()} file's channels: "
                                 f"{', '.join(raw.columns) or 'none'} (name one with --columns "
                                 f"'{missing[0]}=CHANNEL' or a profile's [columns])")
        raise DamperlabError(f"{label}: missing column for {', '.join(hints[m] for m in missing)}; the header has: "
                             f"{', '.join(raw.columns) or 'none'} (name them with --columns)")
    for ch in chosen.values():
        kind = raw.kinds.get(ch.column)
        if kind == TEXT:
            row, cell = raw.text_examples.get(ch.column, (0, "?"))
            raise DamperlabError(f"{raw.where(row)}: column {ch.column!r} (the {ch.role}) holds text such as "
                                 f"{cell!r}, not numbers; map a numeric column")
        if kind == DATETIME and ch.role != "time":
            raise DamperlabError(f"{label}: column {ch.column!r} holds date-times; only the time can")
        if kind != DATETIME:
            if ch.unit is None:
                raise DamperlabError(f"{label}: column {ch.column!r} declares no unit; write it as e.g. "
                                     f"'{parse_header_cell(ch.column)[0]} [unit]' or give it with --columns "
                                     f"'{ch.role}={ch.column}:UNIT'")
            dim = unit_dimension(ch.unit)
            if dim is None:
                raise DamperlabError(f"{label}: column {ch.column!r}: unit {ch.unit!r} is unknown for the {ch.role}; "
                                     f"give a {ROLE_DIMENSION[ch.role]} unit")
            if dim != ROLE_DIMENSION[ch.role]:
                raise DamperlabError(f"{label}: column {ch.column!r} declares unit {ch.unit!r}, a {dim}; the "
                                     f"{ch.role} column needs a {ROLE_DIMENSION[ch.role]} unit")
    return chosen


def _values(raw: RawTable, ch: Channel) -> np.ndarray:
    """The channel in SI (temperature in degC), checked: finite throughout, not all empty. In place: no copy."""
    a = raw.data[ch.column]
    finite = np.isfinite(a)
    if not finite.any():
        raise DamperlabError(f"{raw.label}: column {ch.column!r} (the {ch.role}) holds no numbers: all "
                             f"{a.size} values are empty or NaN")
    if not finite.all():
        k = int(np.flatnonzero(~finite)[0])
        if ch.column in raw.text_examples and raw.text_examples[ch.column][0] == k:
            cell = raw.text_examples[ch.column][1]
            raise DamperlabError(f"{raw.where(k)}: column {ch.column!r} value {cell!r} is not a number")
        raise DamperlabError(raw.explain_bad_cell(ch.column, k))
    del finite
    if ch.unit is not None:
        if ch.unit.strip() in TEMPERATURE_UNITS:
            scale, offset = TEMPERATURE_UNITS[ch.unit.strip()]
            if scale != 1.0 or offset != 0.0:
                a *= scale
                a += offset
        else:
            factor = to_si(1.0, ch.unit)
            if factor != 1.0:
                a *= factor
    return a


def _position_zero(x: np.ndarray, zero: str | float | None, unit: str | None, label: str) -> float:
    if zero is None:
        return 0.0
    if isinstance(zero, (int, float)) and not isinstance(zero, bool):
        return float(zero) * (to_si(1.0, unit) if unit else 1.0)
    z = str(zero).strip().lower()
    if z == "min":
        return float(np.min(x))
    if z == "max":
        return float(np.max(x))
    if z == "first":
        return float(x[0])
    try:
        return parse_quantity(str(zero), name="--position-zero", expected="length", default_unit=unit or "m")
    except DamperlabError:
        raise DamperlabError(f"--position-zero {zero!r} must be min, max, first or the position of full extension "
                             "(e.g. 12.5 or '12.5 mm')") from None


def check_choice(name: str, value: str | None, choices: tuple[str, ...]) -> str | None:
    if value is None:
        return None
    if value not in choices:
        raise DamperlabError(f"{name} {value!r}: choose {' or '.join(choices)}")
    return value


@dataclasses.dataclass(eq=False)
class ChannelRecord:
    """The quantities of one export in SI and the model's conventions, before the sampling is checked
    (:func:`damperlab.measurements.measurement.load_measurement` makes the record of it)."""
    raw: RawTable
    options: ReadOptions            # merged with the profile's, with the file's own force_positive
    t: np.ndarray
    x: np.ndarray
    F: np.ndarray
    extras: dict[str, np.ndarray]
    metadata: dict[str, Any]
    stated: bool                    # the file states in which sign its force is (``force_positive``)


def read_channels(path: Path, options: ReadOptions) -> ChannelRecord:
    """Read an export and map its columns (see the module docstring): time, position, force and temperature in
    SI, converted to the model's signs and zero, the other numeric columns as extra channels.

    Parameters
    ----------
    path : pathlib.Path
        A rig export: CSV/text, Excel, .mat, HDF5, Parquet, TDMS or MDF4.
    options : ReadOptions
        The columns, signs, zero and format details (merged here with the profile's).
    """
    opts = options.merged()
    check_choice("--force-positive", opts.force_positive, FORCE_POSITIVE)
    check_choice("--position-positive", opts.position_positive, POSITION_POSITIVE)
    raw = read_raw(path, sheet=opts.sheet, group=opts.group, sep=opts.sep, decimal=opts.decimal,
                   max_rows=opts.max_rows, resample=opts.resample)
    how = "from the profile" if opts.profile is not None and opts.columns else "named in --columns"
    chans = resolve_channels(raw, opts.columns, how)
    label = raw.label
    t = _values(raw, chans["time"])
    x = _values(raw, chans["position"])
    F = _values(raw, chans["force"])
    meta: dict[str, Any] = dict(raw.metadata)
    meta.update(merge_metadata(meta, path, label))
    extras: dict[str, np.ndarray] = {}
    temp = None
    if "temperature" in chans:
        ch = chans["temperature"]
        a = raw.data[ch.column]
        if np.isfinite(a).any():
            temp = _values(raw, ch) if np.isfinite(a).all() else _fill_gaps(a)
            extras["temperature_C"] = temp
    used = {c.column for c in chans.values()}
    ignored = []
    for col in raw.columns:
        if col in used:
            continue
        if raw.kinds.get(col) == TEXT or col not in raw.data or not np.isfinite(raw.data[col]).any():
            ignored.append(col)
            continue
        extras[col] = raw.data[col]             # kept as it is, whatever its unit (a V channel stays in V)
    if ignored:
        meta["ignored_columns"] = ", ".join(ignored)
    # conventions: the options, else what the file says of itself (damperlab writes 'force_positive: compression'
    # into a file it writes in the dyno convention)
    own = str(meta.pop("force_positive", "")).strip()     # the arrays are converted: the line no longer holds
    if opts.force_positive is None and own in FORCE_POSITIVE:
        opts = dataclasses.replace(opts, force_positive=own)
    if opts.force_positive == "compression":
        np.negative(F, out=F)
    zero = _position_zero(x, opts.position_zero, chans["position"].unit, label)
    if zero != 0.0:
        x -= zero
    if opts.position_positive == "extension":
        np.negative(x, out=x)
    conv = []
    if opts.force_positive:
        conv.append(f"force positive in {opts.force_positive} in the file")
    if opts.position_positive:
        conv.append(f"position positive in {opts.position_positive} in the file")
    if opts.position_zero is not None:
        conv.append(f"full extension at the file's {opts.position_zero} ({zero * 1e3:.6g} mm)")
    if conv:
        meta["conventions"] = "; ".join(conv) + "; converted to x from full extension, positive in compression, " \
                                                "F negative in compression (4.5)"
    meta["columns"] = ", ".join(f"{r}={c.column}" + (f":{c.unit}" if c.unit and c.unit != parse_header_cell(c.column)[1]
                                                     else "") for r, c in chans.items())
    meta["columns_how"] = ", ".join(f"{r}: {c.how}" for r, c in chans.items())
    if chans["time"].column in raw.start_stamp:
        meta["start_time"] = raw.start_stamp[chans["time"].column]
    if raw.format != "csv":
        meta["format"] = raw.format
    return ChannelRecord(raw, opts, t, x, F, extras, meta, bool(own))


def _fill_gaps(a: np.ndarray) -> np.ndarray:
    """A temperature logged more slowly than the force (empty cells between readings): held between readings."""
    ok = np.flatnonzero(np.isfinite(a))
    idx = np.arange(a.size)
    return np.interp(idx, ok, a[ok])


def describe_guess(m) -> dict[str, str]:
    """{'time': 'Timestamp', ...}: the columns a measurement was read from (for the JSON summary)."""
    out = {}
    for part in str(m.metadata.get("columns", "")).split(", "):
        if "=" in part:
            k, v = part.split("=", 1)
            out[k] = v
    return out


def finite_or_none(v: float) -> float | None:
    return v if math.isfinite(v) else None
