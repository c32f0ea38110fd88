"""A run's own settings (n_c, gas charge, adjuster clicks) applied to the damper set it is compared with.

A measurement's metadata may carry settings: ``# n_c: 5`` lines, JSON
sidecars, or the file-name fields a dyno profile maps to damper keys
(``file_settings``). :func:`params_for_run` applies each setting the damper
set has a key for; a setting that contradicts an explicit ``--set`` is warned
about (the ``--set`` value is used), naming the file and both values; a
setting with no matching key in the set is reported once per key.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from ..errors import DamperlabError, MeasurementWarning, warn
from ..units import parse_quantity

#: metadata keys that are damper settings even when the damper set has no such key (then reported)
SETTING_KEYS = ("n_c", "p_gas0", "n_lsc", "n_hsc", "n_lsr", "n_hsr")


def param_keys(params: Any) -> set[str]:
    """The keys a damper set takes (its type's keys that hold numbers, typed options excepted; a plain
    dataclass: its number fields)."""
    values = getattr(params, "values", None)
    if isinstance(values, Mapping):
        schema = getattr(params, "schema", None)
        choice = {k.name for k in schema.keys if k.choices} if schema is not None else set()
        return {k for k, v in values.items()
                if k not in choice and isinstance(v, (int, float)) and not isinstance(v, bool)}
    if dataclasses.is_dataclass(params):
        return {f.name for f in dataclasses.fields(params)
                if isinstance(getattr(params, f.name, None), (int, float)) and not isinstance(getattr(params, f.name), bool)}
    return set()


def file_settings(metadata: Mapping[str, Any]) -> dict[str, Any]:
    """The settings a run's metadata hold: the keys named in ``file_settings`` and those of SETTING_KEYS."""
    keys = [k.strip() for k in str(metadata.get("file_settings", "")).split(",") if k.strip()]
    keys += [k for k in SETTING_KEYS if k in metadata and k not in keys]
    return {k: metadata[k] for k in keys if k in metadata}


def _value(params: Any, key: str, raw: Any, label: str) -> float:
    if isinstance(raw, (int, float)) and not isinstance(raw, bool):
        v = float(raw)
    else:
        spec = params.schema.by_name.get(key) if hasattr(params, "schema") else None
        dim = getattr(spec, "dimension", None)
        try:
            v = parse_quantity(str(raw), name=f"{label}: metadata {key}", expected=dim if dim != "dimensionless"
                               else None)
        except DamperlabError:
            raise
    if not math.isfinite(v):
        raise DamperlabError(f"{label}: metadata {key} = {raw!r} is not a finite number")
    cur = getattr(params, key)
    return int(round(v)) if isinstance(cur, int) and not isinstance(cur, bool) and v == round(v) else v


@dataclasses.dataclass
class SettingsLog:
    """Collects the messages of :func:`params_for_run` over several runs (an unmatched key said once)."""
    warnings: list[str] = dataclasses.field(default_factory=list)
    unmatched: set[str] = dataclasses.field(default_factory=set)


def params_for_run(params: Any, measurement, explicit: Mapping[str, Any] | None = None,
                   log: SettingsLog | None = None) -> tuple[Any, dict[str, Any]]:
    """(the damper set with the run's settings, the settings applied).

    *explicit* are the user's ``--set`` overrides (already in *params*): they win
    over the file, with a warning when the file says otherwise.
    """
    explicit = dict(explicit or {})
    log = log if log is not None else SettingsLog()
    keys = param_keys(params)
    label = measurement.label
    changes: dict[str, Any] = {}
    for key, raw in file_settings(measurement.metadata).items():
        if key not in keys:
            if key not in log.unmatched:
                log.unmatched.add(key)
                log.warnings.append(warn(f"{label}: the file sets {key} = {raw!r}, but damper {params.name} has no key "
                                    f"{key}; the setting is not used (said once for all runs)", MeasurementWarning))
            continue
        v = _value(params, key, raw, label)
        if key in explicit:
            mine = getattr(params, key)
            if not math.isclose(float(mine), float(v), rel_tol=1e-9, abs_tol=1e-12):
                log.warnings.append(warn(f"{label}: the file says {key} = {v:g} but --set {key}={explicit[key]} gives "
                                    f"{float(mine):g}; using the --set value", MeasurementWarning))
            continue
        changes[key] = v
    if not changes:
        return params, {}
    new = params.replace(**changes)
    if hasattr(new, "sources"):
        srcs = dict(new.sources)
        for k in changes:
            srcs[k] = f"the run's own setting ({label})"
        new = dataclasses.replace(new, sources=srcs)
    return new, changes
