"""Load, validate and override damper parameter sets (TOML).

A parameter-set file looks like::

    [meta]
    name = "tfx-baseline"
    version = 1
    description = "..."

    [parameters]
    D_c = { value = 46.0, unit = "mm", source = "representative: ..." }

    [settings]            # the adjuster positions every command uses unless --set gives others
    n_c = { value = 0, unit = "1", source = "Section 4.5: clicks from closed" }

    [stack.compression]   # optional shim stack instead of k_s_c (Appendix B)
    ...

Every value carries its unit and its source. The file is validated once on
load into an immutable :class:`DamperParams` in SI units (angles in rad). The
valve diameters D_v_c, D_v_r follow the face shims of the stacks when the file
leaves them out (4.40); a given one that contradicts its stack is warned about.
Nothing here imports the physics: what follows from the parameters (areas,
volumes, a stack's stiffness) is derived in :mod:`damperlab.physics`.
"""
from __future__ import annotations

import dataclasses
import math
import numbers
import tomllib
from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any, cast

from ..errors import DamperlabError, GeometryWarning, warn
from ..units import dimension_of, parse_quantity, to_si
from .damper import STACK_KEYS, DamperParams
from .schema import DEFAULT_TYPE, Key, schema_for
from .stackfile import face_shim_radius

DATA = resources.files("damperlab.params") / "data"


def list_dampers() -> list[str]:
    """Names of the bundled damper parameter sets."""
    return sorted(p.name[:-5] for p in DATA.iterdir() if p.name.endswith(".toml"))


def read_toml(path: Path | Any, label: str, what: str = "parameter file") -> dict[str, Any]:
    """Parse a TOML file, noting it as a command's input; one sentence for a file that cannot be read.

    Parameters
    ----------
    path : Path or Traversable
        The file (a bundled one is a Traversable).
    label : str
        How messages name it.
    what : str
        What it is, for messages (``"parameter file"``, ``"stack file"``).
    """
    if isinstance(path, Path):
        from ..outputs import note_input
        note_input(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise DamperlabError(f"{what} {label}: not valid TOML ({exc})") from None
    except OSError as exc:
        raise DamperlabError(f"{what} {label}: cannot be read ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise DamperlabError(f"{what} {label}: not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None


_read_toml = read_toml


@dataclasses.dataclass(frozen=True)
class SetDocument:
    """A parameter-set file read and checked for its layout: ``[meta]``, ``[parameters]`` (and ``[stack.*]``).

    Parameters
    ----------
    name : str
        The bundled name or the file's stem.
    meta : Mapping
        The ``[meta]`` table.
    parameters : Mapping
        The ``[parameters]`` table, as written (units not yet applied).
    doc : Mapping
        The whole parsed file.
    path : Path or None
        The user's file (None for a bundled set given by name).
    label : str
        How messages name it (what the user gave).
    """
    name: str                         #: the bundled name or the file's stem
    meta: Mapping[str, Any]
    parameters: Mapping[str, Any]
    doc: Mapping[str, Any]            #: the whole parsed file
    path: Path | None                 #: the user's file (None for a bundled set given by name)
    label: str                        #: how messages name it (what the user gave)


def read_set(name_or_path: str | Path, kind: str = "damper", data: Any = None,
             bundled_names: Callable[[], list[str]] | None = None,
             tables: tuple[str, ...] = ("meta", "parameters", "settings", "stack")) -> SetDocument:
    """The one reader of damper and vehicle sets: resolve a bundled name or a path, parse, check the tables.

    Parameters
    ----------
    name_or_path : str or Path
        A bundled set's name or a TOML file.
    kind : str
        What the set is, for messages (``"damper"``, ``"vehicle"``).
    data : Traversable, optional
        The folder of the bundled sets (default: the damper sets').
    bundled_names : callable, optional
        Lists the bundled sets (default: :func:`list_dampers`).
    tables : tuple of str
        The top-level tables the file may hold.
    """
    name, doc, source_path = _find_set_file(name_or_path, kind, data, bundled_names)
    label = str(name_or_path)
    unknown_tables = set(doc) - set(tables)
    if unknown_tables:
        raise DamperlabError(f"{label}: unknown tables {sorted(unknown_tables)}; allowed: {', '.join(tables)}")
    raw = doc.get("parameters")
    if not isinstance(raw, Mapping):
        raise DamperlabError(f"{label}: no [parameters] table")
    meta = doc.get("meta", {})
    if not isinstance(meta, Mapping):
        raise DamperlabError(f"{label}: 'meta' must be a table ([meta] with name, version, description)")
    return SetDocument(name, meta, raw, doc, source_path, label)


def find_set(name_or_path: str | Path, kind: str = "damper", data: Any = None,
             bundled_names: Callable[[], list[str]] | None = None) -> tuple[str, dict[str, Any]]:
    """Resolve a bundled name or a file path to ``(name, parsed TOML)``.

    Parameters
    ----------
    name_or_path : str or Path
        A bundled set's name or a TOML file.
    kind : str
        What is looked for, for messages (``"damper"``, ``"vehicle"``).
    data : Traversable, optional
        The folder of the bundled sets (default: the damper sets').
    bundled_names : callable, optional
        Lists the bundled sets (default: :func:`list_dampers`).
    """
    name, doc, _ = _find_set_file(name_or_path, kind, data, bundled_names)
    return name, doc


def _find_set_file(name_or_path: str | Path, kind: str = "damper", data: Any = None,
                   bundled_names: Callable[[], list[str]] | None = None) -> tuple[str, dict[str, Any], Path | None]:
    """:func:`find_set` plus the user's file it read (None for a bundled set given by name)."""
    data = DATA if data is None else data
    bundled_names = list_dampers if bundled_names is None else bundled_names
    text = str(name_or_path)
    p = Path(text)
    if p.suffix == ".toml" or p.exists():
        if not p.is_file():
            raise DamperlabError(f"{kind} {text!r}: no such file")
        return p.stem, _read_toml(p, text), p
    bundled = data / f"{text}.toml"
    if bundled.is_file():
        return text, _read_toml(bundled, text), None
    raise DamperlabError(f"{kind} {text!r} is neither a bundled set ({', '.join(bundled_names())}) nor a TOML file")


def choice_index(key: Key, value: Any, label: str) -> float:
    """The index of a typed option's name (``loss_model = "orifice-gap"``), or a one-line error."""
    if isinstance(value, str) and value in key.choices:
        return float(key.choices.index(value))
    raise DamperlabError(f"{label}: {key.name} = {value!r} must be one of {', '.join(map(repr, key.choices))}")


def value_from_entry(key: Key, entry: Any, label: str) -> tuple[float, str]:
    if key.choices:
        if isinstance(entry, Mapping):
            unknown = set(entry) - {"value", "source", "unit"}
            if unknown or "value" not in entry or str(entry.get("unit", "1")) != "1":
                raise DamperlabError(f"{label}: {key.name} must be a name or {{ value = \"...\", source = \"...\" }}")
            return choice_index(key, entry["value"], label), str(entry.get("source", "")) or "given"
        return choice_index(key, entry, label), "given"
    if isinstance(entry, Mapping):
        unknown = set(entry) - {"value", "unit", "source"}
        if unknown:
            raise DamperlabError(f"{label}: {key.name} has unknown fields {sorted(unknown)}; allowed: value, unit, source")
        if "value" not in entry:
            raise DamperlabError(f"{label}: {key.name} has no 'value'")
        unit = str(entry.get("unit", "1"))
        source = str(entry.get("source", ""))
        if not source:
            raise DamperlabError(f"{label}: {key.name} has no 'source'; every value must say where it comes from")
        raw = entry["value"]
    else:
        raw, unit, source = entry, "1", ""
        if key.dimension != "dimensionless":
            raise DamperlabError(f"{label}: {key.name} = {entry!r} has no unit; write {{ value = ..., unit = \"...\", source = \"...\" }}")
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        raise DamperlabError(f"{label}: {key.name} = {raw!r} is not a number")
    return check_plausible(key, to_si(raw, unit, name=f"{label}: {key.name}", expected=key.dimension), label), source


def load_damper(name_or_path: str | Path, overrides: Mapping[str, Any] | None = None) -> DamperParams:
    """Load a bundled damper set by name (``"tfx-baseline"``) or a TOML file, then apply overrides.

    Parameters
    ----------
    name_or_path : str or Path
        A bundled set's name (see :func:`list_dampers`) or a set file (``.toml``).
    overrides : Mapping[str, Any], optional
        Key -> value: numbers are SI, strings may carry units (``{"p_gas0": "14 bar", "n_c": 20}``).

    Returns
    -------
    DamperParams
        The validated set in SI units (angles in rad), with the stacks' stiffness k_s filled in.

    Raises
    ------
    DamperlabError
        One line naming the file, the key and the rule, on any invalid input.
    """
    from .._check import mapping, path_like
    path_like("load_damper", "name_or_path", name_or_path)
    mapping("load_damper", "overrides", overrides)
    sd = read_set(name_or_path)
    name, doc, source_path, label, raw, meta = sd.name, sd.doc, sd.path, sd.label, sd.parameters, sd.meta
    type_name = meta.get("type", DEFAULT_TYPE)
    if not isinstance(type_name, str):
        raise DamperlabError(f"{label}: [meta] type = {type_name!r} must be a string such as \"twin-tube\"")
    keys = schema_for(type_name).by_name
    values: dict[str, float | None] = {}
    sources: dict[str, str] = {}
    for k, entry in {**raw, **_settings_table(doc, raw, type_name, label)}.items():
        if k not in keys:
            raise DamperlabError(f"{label}: parameter {k!r} is unknown to a {type_name} damper; known keys: {', '.join(keys)}")
        values[k], sources[k] = value_from_entry(keys[k], entry, label)
    stacks = doc.get("stack", {})
    if not isinstance(stacks, Mapping) or set(stacks) - {"compression", "rebound"}:
        raise DamperlabError(f"{label}: [stack] may only hold [stack.compression] and [stack.rebound]")
    stacks = dict(stacks)
    if source_path is not None:
        # a stack `file = "..."` in the user's own set resolves against that set's folder first
        for direction, st in stacks.items():
            if isinstance(st, Mapping) and isinstance(st.get("file"), str):
                candidate = source_path.parent / st["file"]
                if candidate.is_file():
                    stacks[direction] = {**st, "file": str(candidate.resolve())}
    set_name = str(meta.get("name", name))
    if source_path is not None:
        bundled = DATA / f"{set_name}.toml"
        if set_name in list_dampers() and source_path.resolve() != Path(str(bundled)).resolve():
            # a copy of a bundled set that kept its [meta] name: label results by the file, not as the original
            set_name = source_path.stem
    params = _build(set_name, values, sources, stacks, label, type_name)
    _warn_unused(params, raw, label)
    if overrides:
        params = apply_overrides(params, overrides)
    _check_stacks(params, label)
    return params


def _settings_table(doc: Mapping[str, Any], raw: Mapping[str, Any], type_name: str, label: str) -> dict[str, Any]:
    """The ``[settings]`` table of a set: the adjuster positions it is used at (the type's ``settings`` keys).

    A set may also give them in ``[parameters]`` (the layout before issue 27), but not in both.
    """
    table = doc.get("settings", {})
    if not isinstance(table, Mapping):
        raise DamperlabError(f"{label}: 'settings' must be a table ([settings] with the adjuster positions, "
                             "e.g. n_c = 20)")
    allowed = schema_for(type_name).settings
    for k in table:
        if k not in allowed:
            raise DamperlabError(f"{label}: [settings] {k} is not an adjuster of a {type_name} damper; [settings] "
                                 f"holds the adjuster positions ({', '.join(allowed) or 'none for this type'}), "
                                 "every other value belongs in [parameters]")
        if k in raw:
            raise DamperlabError(f"{label}: {k} is given in both [parameters] and [settings]; keep the one in "
                                 "[settings]")
    return dict(table)


def _check_stacks(params: Any, label: str) -> None:
    """Read the set's shim stacks now (a bad or self-referencing stack file is refused at load, not mid-run)
    and refuse a shim wider than the bore."""
    if not params.stacks:
        return
    from ..physics.shimstack import params_stack
    for direction in params.stacks:
        stack = params_stack(params, direction)
        if stack is None:
            continue
        _refuse_wide_shim(label, direction, max(s.radius for s in stack.shims), params.D_c)


def _refuse_wide_shim(label: str, direction: str, radius: float, bore: float | None) -> None:
    """Refuse a shim of *radius* [m] in the *direction* stack beyond the bore radius (the stack sits inside the tube)."""
    if bore is not None and radius > bore / 2:
        raise DamperlabError(f"{label}: [stack.{direction}] has a shim of radius {radius * 1e3:g} mm, beyond the "
                             f"bore radius D_c / 2 = {bore / 2 * 1e3:g} mm; the stack sits inside the tube")


def _warn_unused(params: DamperParams, raw: Mapping[str, Any], label: str) -> None:
    """Warn, naming them, about the file's optional keys that the set's own values leave unread.

    ``Schema.unused`` names them (a key of a valve law the set does not select); a key at its default is
    left alone (the set writers write every value), and a required key must be in every file anyway.
    """
    schema = params.schema
    if schema.unused is None:
        return
    given = tuple(k for k in raw if k in schema.by_name and not schema.by_name[k].required
                  and params.values.get(k) != schema.defaults.get(k))
    why = schema.unused(params.name, params.values, given) if given else None
    if why:
        warn(f"{label}: {why}")


def parse_set_option(items: list[str] | None) -> dict[str, str]:
    """Turn ``["n_c=20", "p_gas0=11 bar"]`` from ``--set`` into a dict.

    Parameters
    ----------
    items : list of str, optional
        ``KEY=VALUE`` strings; a key given twice is refused.
    """
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise DamperlabError(f"--set {item!r}: expected KEY=VALUE, for example --set n_c=20 or --set 'p_gas0=11 bar'")
        k, v = item.split("=", 1)
        if k.strip() in out:
            raise DamperlabError(f"--set {k.strip()} is given twice ({out[k.strip()]!r} and {v.strip()!r}); "
                                 "give each key once")
        out[k.strip()] = v.strip()
    return out


def apply_overrides(params: DamperParams, overrides: Mapping[str, Any]) -> DamperParams:
    """Apply ``--set`` style overrides (strings may carry units) and re-validate.

    Parameters
    ----------
    params : DamperParams
        The set to change.
    overrides : Mapping[str, Any]
        Key -> value: a number in SI units or a string with a unit (``"12 mm"``); a typed option by its name.

    Returns
    -------
    DamperParams
        The new set; the changed keys' source is ``"override (--set)"``.

    Raises
    ------
    DamperlabError
        For a key the new set does not use (``Schema.unused``: a key of a valve law the set does not select),
        naming it, as for an unknown key or an invalid value.
    """
    changes: dict[str, float] = {}
    keys = params.schema.by_name
    for k, v in overrides.items():
        key = keys.get(k)
        if key is None:
            raise DamperlabError(f"--set {k}: unknown parameter of a {params.type} damper; known keys: {', '.join(keys)}")
        if key.choices:
            # a typed option: validated to its index here, so replace() sees a number
            changes[k] = choice_index(key, str(v), f"--set {k}")
            continue
        changes[k] = check_plausible(key, coerce_value(key, v, f"--set {k}"), f"--set {k}")
    new = replace_values(params, changes, "--set", "override (--set)", force_source=True)
    # a key the changed set does not read (a valve law it does not select) would be listed as an override
    # and change nothing: refused by name (issue 27)
    why = params.schema.unused(new.name, new.values, tuple(changes)) if params.schema.unused else None
    if why:
        raise DamperlabError(f"--set: {why}")
    return new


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


def replace_values(params: DamperParams, changes: Mapping[str, Any], label: str, source: str,
                   force_source: bool = False) -> DamperParams:
    """:meth:`DamperParams.replace`: *params* with *changes* coerced (units), derived values re-derived, validated.

    *source* becomes the source of a changed key whose old source was a derivation (all changed keys
    with *force_source*).
    """
    schema = params.schema
    by_name = schema.by_name
    coerced: dict[str, float | None] = {}
    for key, val in changes.items():
        k = by_name.get(key)
        if k is None:
            raise DamperlabError(f"{label}: parameter {key!r} is unknown to a {params.type} damper; see "
                                 "`damperlab params show` for the keys")
        if val is None:
            coerced[key] = None
        elif k.choices:
            coerced[key] = (choice_index(k, val, f"{label}: {key}") if isinstance(val, str)
                            else coerce_value(k, val, f"{label}: {key}"))
        else:
            coerced[key] = coerce_value(k, val, f"{label}: {key}")
    values = params.to_dict()
    sources = dict(params.sources)
    stacks = dict(params.stacks)
    derived = dict(schema.derived_sources)
    for direction, ks in STACK_KEYS.items():
        if ks in coerced:               # an explicit stiffness replaces a stack
            stacks.pop(direction, None)
            derived[ks] = stack_source(direction)
        elif direction in stacks:       # a stack's stiffness is computed again from the new values
            derived[ks] = sources.get(ks, "")
    for direction, key in FACE_KEYS.items():
        if direction in stacks:         # D_v follows its stack's face shim (a stack replaced by k_s leaves it)
            derived[key] = face_source(direction)
    for key, how in derived.items():
        # a value the loader derived (f_m from f_v, D_wp_r from D_wp, k_s from a stack) is derived again
        if sources.get(key) == how and key in values:
            if key in coerced:
                sources[key] = source
            else:
                values[key] = None
                sources.pop(key, None)
    values.update(coerced)
    if force_source:
        sources.update({k: source for k in coerced})
    return _build(params.name, values, sources, stacks, type_name=params.type)


def with_stack(params: DamperParams, direction: str, stack: Any) -> DamperParams:
    """:meth:`DamperParams.with_stack`: *params* with the *direction* shim stack replaced by *stack*.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    direction : {"compression", "rebound"}
        The valve.
    stack : Stack, mapping or str
        A :class:`~damperlab.physics.shimstack.Stack`, a stack table or a stack file name.
    """
    from ..physics.shimstack import Stack, direction_name
    d = direction_name(direction)
    if isinstance(stack, Stack):
        table: Mapping[str, Any] = stack_table(stack)
    elif isinstance(stack, Mapping):
        table = dict(stack)
    elif isinstance(stack, (str, Path)):
        table = {"file": str(stack)}
    else:
        raise DamperlabError(f"with_stack({direction!r}, ...): the stack must be a Stack, a stack table or a stack "
                             f"file name; got {type(stack).__name__}")
    values = params.to_dict()
    sources = dict(params.sources)
    derived = {**params.schema.derived_sources, **{ks: stack_source(sd) for sd, ks in STACK_KEYS.items()},
               **{key: face_source(sd) for sd, key in FACE_KEYS.items()}}
    for key, how in derived.items():           # derived again from the new set (k_s and D_v from its stack)
        if sources.get(key) == how or key == STACK_KEYS[d]:
            values[key] = None
            sources.pop(key, None)
    new = _build(params.name, values, sources, {**params.stacks, d: table}, type_name=params.type)
    _check_stacks(new, f"with_stack({direction!r})")
    return new


def stack_table(stack: Any) -> dict[str, Any]:
    """A :class:`~damperlab.physics.shimstack.Stack` as a stack table in SI (``[stack.*]``, a stack file).

    Parameters
    ----------
    stack : Stack
        The shim stack.
    """
    table: dict[str, Any] = {"clamp_radius": stack.clamp_radius, "seat_radius": stack.seat_radius,
                             "E": stack.E, "nu": stack.nu,
                             "shim": [{"radius": s.radius, "thickness": s.thickness} for s in stack.shims]}
    for key in ("preload", "stop"):
        value = getattr(stack, key, None)
        if value:
            table[key] = value
    if getattr(stack, "description", ""):
        table["description"] = str(stack.description)
    return table


def si_unit(dimension: str) -> str:
    return {"length": "m", "area": "m2", "volume": "m3", "mass": "kg", "time": "s", "pressure": "Pa",
            "force": "N", "stiffness": "N/m", "damping": "Ns/m", "viscosity": "Pa*s", "density": "kg/m3",
            "velocity": "m/s", "acceleration": "m/s2", "angle": "rad", "frequency": "Hz",
            "kinematic viscosity": "m2/s", "celsius": "degC", "expansivity": "1/K", "heat transfer": "W/m2K",
            "heat capacity": "J/K"}.get(dimension, "1")


#: values beyond these (SI) are refused as outside any damper or motorcycle (e.g. L_0 = 1e30 mm, m_s = 1e30 kg):
#: the model would run, and its numbers would mean nothing
PLAUSIBLE_MAX = {"length": 10.0, "area": 1.0, "volume": 1.0, "mass": 1.0e4, "pressure": 1.0e11, "stiffness": 1.0e10,
                 "damping": 1.0e7, "viscosity": 1.0e3, "density": 1.0e5, "velocity": 1.0e3, "acceleration": 1.0e3,
                 "force": 1.0e7, "time": 1.0e6, "frequency": 1.0e6, "dimensionless": 1.0e12}


def check_plausible(key: Key, v: float, label: str) -> float:
    """Refuse a value read from a file or --set beyond :data:`PLAUSIBLE_MAX` (the Python API's replace() may
    still take idealised limits such as an incompressible oil, beta_l = 1e15 Pa)."""
    cap = PLAUSIBLE_MAX.get(key.dimension)
    if cap is not None and abs(v) > cap:
        raise DamperlabError(f"{label}: {key.name} = {v:g} {si_unit(key.dimension)} is beyond the plausible limit "
                             f"of {cap:g} {si_unit(key.dimension)} for a {key.dimension} ({key.description})")
    return v


def check_key(key: Key, v: float, label: str) -> None:
    if key.choices:
        if not (v == int(v) and 0 <= v < len(key.choices)):
            raise DamperlabError(f"{label}: {key.name} must be one of {', '.join(map(repr, key.choices))}")
        return
    if not math.isfinite(v):
        raise DamperlabError(f"{label}: {key.name} = {v} is not a finite number")
    if key.integer and v != int(v):
        raise DamperlabError(f"{label}: {key.name} = {v} must be a whole number")
    if key.lo is not None and (v < key.lo or (key.lo_open and v == key.lo)):
        rule = f"{'>' if key.lo_open else '>='} {key.lo:g}"
        raise DamperlabError(f"{label}: {key.name} = {v:g} must be {rule} ({key.description})")
    if key.hi is not None and (v > key.hi or (key.hi_open and v == key.hi)):
        rule = f"{'<' if key.hi_open else '<='} {key.hi:g}"
        raise DamperlabError(f"{label}: {key.name} = {v:g} must be {rule} ({key.description})")


def _build(name: str, values: dict[str, float | None], sources: dict[str, str],
           stacks: dict[str, Any], label: str | None = None, type_name: str = DEFAULT_TYPE) -> DamperParams:
    label = label or name
    schema = schema_for(type_name)
    _valve_diameters(values, sources, stacks, label, schema.by_name)
    for key in schema.keys:
        if values.get(key.name) is None:
            if key.name in schema.defaults:
                values[key.name] = schema.defaults[key.name]
                continue
            direction = {"k_s_c": "compression", "k_s_r": "rebound"}.get(key.name)
            if direction and direction in stacks:
                sources[key.name] = stack_source(direction)
                values[key.name] = None
                continue          # computed from the stack (Appendix B) once the other values are known
            if not key.required:
                values[key.name] = None
                continue
            raise DamperlabError(f"{label}: parameter {key.name} ({key.description}) is missing")
        check_key(key, float(values[key.name]), label)  # type: ignore[arg-type]
    for direction, ks in STACK_KEYS.items():
        if values.get(ks) is not None and direction in stacks and sources.get(ks) not in (None, "override (--set)"):
            raise DamperlabError(f"{label}: {ks} = {values[ks]:g} N/m and [stack.{direction}] both give the "
                                 f"{direction} shim-stack stiffness; keep one (a --set {ks}=... replaces the stack)")
    if schema.finish is not None:
        schema.finish(values, sources, stacks, label)
    if all(values.get(k) is not None for k in _GEOMETRY_CHECKED):
        _check_geometry(values, label)
    for key in schema.keys:
        if key.integer and values.get(key.name) is not None:
            values[key.name] = float(int(values[key.name]))  # type: ignore[arg-type]
    out = {k.name: (None if values.get(k.name) is None else float(values[k.name]))  # type: ignore[arg-type]
           for k in schema.keys}
    params = DamperParams(name=name, sources=sources, stacks=stacks, values=out, type=type_name)
    pending = [d for d, ks in STACK_KEYS.items() if d in stacks and ks in out and out[ks] is None]
    if pending:
        # k_s of a stack (B.6) with the set's port area (4.41), as the models compute it
        from ..physics.shimstack import resolve_stiffness
        for d in pending:
            out[STACK_KEYS[d]] = resolve_stiffness(params, d)
        params = DamperParams(name=name, sources=sources, stacks=stacks, values=out, type=type_name)
    return params


def stack_source(direction: str) -> str:
    """The source of a k_s computed from the *direction* stack."""
    return f"computed from [stack.{direction}] by (B.1)-(B.6)"


#: the valve diameter each stack gives: D_v of (4.40) is the diameter of the stack's face shim (on the piston)
FACE_KEYS = {"compression": "D_v_c", "rebound": "D_v_r"}
#: a given D_v and its face shim's diameter closer than this [m] agree: set files write diameters to 0.001 mm,
#: so below 1 um a difference is the rounding of the written numbers, not another shim
FACE_TOLERANCE = 1e-6


def face_source(direction: str) -> str:
    """The source of a D_v taken from the *direction* stack's face shim."""
    return f"derived from [stack.{direction}]: the diameter of its face shim, on the piston (4.40)"


def _valve_diameters(values: dict[str, float | None], sources: dict[str, str], stacks: Mapping[str, Any],
                     label: str, keys: Mapping[str, Key]) -> None:
    """D_v_c, D_v_r from the face shims of the set's stacks (4.40) when not given (or derived before, so that
    they follow a changed stack); a given value that contradicts its stack is kept and warned about, both named."""
    for direction, key in FACE_KEYS.items():
        if direction not in stacks or key not in keys:
            continue
        radius = face_shim_radius(stacks[direction], f"{label} [stack.{direction}]")
        if radius is None:
            continue                    # a stack without shims: refused by the Stack itself
        _refuse_wide_shim(label, direction, radius, values.get("D_c"))      # named by its stack, not as D_v
        face, given = 2.0 * radius, values.get(key)
        if given is None or sources.get(key) == face_source(direction):
            values[key], sources[key] = face, face_source(direction)
        elif abs(given - face) > FACE_TOLERANCE:
            warn(f"{label}: {key} = {given * 1e3:g} mm is given, but the face shim of [stack.{direction}] (the shim "
                 f"on the piston, the valve of (4.40)) is {face * 1e3:g} mm in diameter; the given {key} = "
                 f"{given * 1e3:g} mm is used: leave {key} out to follow the stack", GeometryWarning, stacklevel=3)


#: the keys _check_geometry reads (a damper type without them, e.g. one without piston ports, is not checked)
_GEOMETRY_CHECKED = ("D_c", "D_rod", "D_wp", "n_v_c", "n_v_r", "D_v_c", "D_v_r", "x_max", "L_0", "L_wp")


def _check_geometry(v: dict[str, Any], label: str) -> None:
    """Refuse geometry that cannot exist (Fig. 4.1): ports that do not fit the piston, shims wider than the
    bore, an extended length that cannot hold the stroke and the body."""
    annulus = math.pi * (v["D_c"] ** 2 - v["D_rod"] ** 2) / 4
    d_r = v["D_wp_r"] if v["D_wp_r"] is not None else v["D_wp"]
    ports = math.pi / 4 * (v["n_v_c"] * v["D_wp"] ** 2 + v["n_v_r"] * d_r ** 2)
    if ports >= annulus:
        raise DamperlabError(f"{label}: the piston's ports (n_v_c = {v['n_v_c']:g} of D_wp = {v['D_wp'] * 1e3:g} mm, "
                             f"n_v_r = {v['n_v_r']:g} of {d_r * 1e3:g} mm: {ports * 1e6:.4g} mm2) do not fit the piston "
                             f"annulus between D_rod and D_c ({annulus * 1e6:.4g} mm2); the ports must be smaller "
                             "than the piston")
    for key in ("D_v_c", "D_v_r"):
        if v[key] > v["D_c"]:
            raise DamperlabError(f"{label}: {key} = {v[key] * 1e3:g} mm is wider than the bore D_c = "
                                 f"{v['D_c'] * 1e3:g} mm; the shim rests on the piston inside the tube")
    if v.get("L_ext") is not None:
        need = v["x_max"] + v["L_0"] + v["L_wp"]
        if v["L_ext"] < need:
            raise DamperlabError(f"{label}: L_ext = {v['L_ext'] * 1e3:g} mm is shorter than the stroke plus the body, "
                                 f"x_max + L_0 + L_wp = {need * 1e3:g} mm; the damper could not be that short")


def damper_type(name_or_path: str | Path) -> str:
    """The damper type a set declares in [meta] type (the thesis' emulsion mono-tube when it names none).

    Parameters
    ----------
    name_or_path : str or Path
        A bundled set's name or a set file; only its [meta] table is read (no model is imported).
    """
    _, doc, _ = _find_set_file(name_or_path)
    meta = doc.get("meta", {})
    return str(meta.get("type", DEFAULT_TYPE)) if isinstance(meta, Mapping) else DEFAULT_TYPE


def describe_units(type_name: str = DEFAULT_TYPE) -> dict[str, str]:
    """The SI unit of every key of a damper type, for reports.

    Parameters
    ----------
    type_name : str
        The damper type (default: the thesis' emulsion mono-tube).
    """
    return {k.name: si_unit(k.dimension) for k in schema_for(type_name).keys}


__all__ = ["DamperParams", "load_damper", "list_dampers", "apply_overrides", "parse_set_option",
           "find_set", "describe_units", "dimension_of", "damper_type", "coerce_value", "with_stack", "stack_table"]
