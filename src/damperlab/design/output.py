"""Writing a design: a damper set TOML that `load_damper` reads, and the overlay figure."""
from __future__ import annotations

from typing import Any

from ..conventions import Direction
from ..params.schema import DAMPER_KEYS
from ..params.stack import params_stack
from ..params.values import si_unit
from ..units import UNIT_TABLE
from .catalogue import stack_table

_DERIVED = ("derived from", "equal to D_wp", "computed from [stack.")


def _unit(dimension: str) -> str:
    """The SI unit (factor 1) that damperlab's unit table gives *dimension* (values are held in it)."""
    for name, (factor, dim) in UNIT_TABLE.items():
        if dim == dimension and factor == 1.0:
            return name
    return si_unit(dimension)


def _q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def design_toml(params: Any, *, name: str, description: str, varied: dict[str, Any]) -> str:
    """The damper set *params* as TOML (SI values; stacks written inline; *varied* keys sourced to the design)."""
    lines = ["# written by `damperlab design`: the best design found; load it with --damper THIS_FILE", "[meta]",
             f"name = {_q(name)}", f"description = {_q(description)}", "", "[parameters]"]
    keys = params.schema.keys if hasattr(params, "schema") else DAMPER_KEYS      # the damper type's keys
    settings = set(getattr(params, "settings", {}))       # the adjuster positions go in [settings] (issue 27)
    tables: dict[bool, list[str]] = {False: lines, True: ["", "[settings]"]}
    for k in keys:
        v = getattr(params, k.name, None)
        src = str(params.sources.get(k.name, ""))
        if v is None or any(src.startswith(d) for d in _DERIVED):
            continue
        src = "damperlab design (searched)" if k.name in varied else (src or "of the starting set")
        unit = _unit(k.dimension)
        val = _q(v) if isinstance(v, str) else int(v) if k.integer else repr(float(v))   # a choice key: its name
        tables[k.name in settings].append(f"{k.name} = {{ value = {val}, unit = {_q(unit)}, source = {_q(src)} }}")
    if len(tables[True]) > 2:
        lines += tables[True]
    for d in Direction:
        st = params_stack(params, d) if d in params.stacks else None
        if st is None:
            continue
        t = stack_table(st)
        lines += ["", f"[stack.{d}]", f"clamp_radius = {_q(t['clamp_radius'])}", f"seat_radius = {_q(t['seat_radius'])}",
                  f"E = {{ value = {t['E']['value']!r}, unit = \"GPa\", source = \"of the starting stack\" }}",
                  f"nu = {{ value = {t['nu']['value']!r}, unit = \"1\", source = \"of the starting stack\" }}"]
        for sh in t["shim"]:
            lines += ["", f"[[stack.{d}.shim]]", f"radius = {_q(sh['radius'])}", f"thickness = {_q(sh['thickness'])}"]
    return "\n".join(lines) + "\n"


