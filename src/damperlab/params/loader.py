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
volumes) is derived in :mod:`damperlab.physics`, which also registers the solver of a stack's
stiffness (:func:`damperlab.params.stack.register_stiffness`). The set record and its building are in
:mod:`damperlab.params.damper`, the one entry parser in :mod:`damperlab.params.values`.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from .._check import mapping, path_like
from ..errors import DamperlabError, warn
from .damper import DamperParams, build_params, check_stacks, replace_values
from .schema import DEFAULT_TYPE
from .schemas import schema_for
from .tomlfile import read_toml
from .values import check_plausible, choice_index, coerce_value, si_unit, value_from_entry

DATA = resources.files("damperlab.params") / "data"


def list_dampers() -> list[str]:
    """Names of the bundled damper parameter sets."""
    return sorted(p.name[:-5] for p in DATA.iterdir() if p.name.endswith(".toml"))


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
        return p.stem, read_toml(p, text), p
    bundled = data / f"{text}.toml"
    if bundled.is_file():
        return text, read_toml(bundled, text), None
    raise DamperlabError(f"{kind} {text!r} is neither a bundled set ({', '.join(bundled_names())}) nor a TOML file")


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
    params = build_params(set_name, values, sources, stacks, label, type_name)
    _warn_unused(params, raw, label)
    if overrides:
        params = apply_overrides(params, overrides)
    check_stacks(params, label)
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
           "find_set", "read_set", "SetDocument", "describe_units", "damper_type"]
