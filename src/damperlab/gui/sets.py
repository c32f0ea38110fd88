"""The damper sets the pages choose from: the bundled sets and the working folder's (``work:NAME``), the check
that an uploaded set refers to no stack file outside the working folder, and the overlay settings
``KEY=V1,V2`` that the Simulate and design fields take.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..params import adjusters, list_dampers, load_damper
from ..params.schema import N_C
from ..params.stackfile import list_bundled_stacks
from ..params.tomlfile import read_toml
from .files import PathRefused, safe_name


def damper_choices(wb) -> dict[str, str]:
    """The sets to choose from: bundled name -> label, and ``work:NAME`` -> label for the working folder's sets
    (not the stack files saved beside them)."""
    out = {n: f"{n} (bundled)" for n in list_dampers()}
    for n in wb.work.list("dampers", (".toml",)):
        if not n.endswith(("-compression.toml", "-rebound.toml")):
            out[f"work:{n}"] = f"{n} (working folder)"
    return out


def check_set_file(wb, path: Path) -> None:
    """An uploaded set may refer to stack files only inside the working folder or to bundled stacks."""
    doc = read_toml(path, path.name, "damper set")
    for direction, table in (doc.get("stack") or {}).items():
        ref = table.get("file") if isinstance(table, dict) else None
        if ref is None:
            continue
        safe_name(str(ref), f"damper set {path.name}: [stack.{direction}] file")
        if str(ref) in list_bundled_stacks() or (Path(str(ref)).parts[:1] == ("stacks",)
                                                 and Path(str(ref)).stem in list_bundled_stacks()):
            continue
        if not (path.parent / str(ref)).resolve().is_relative_to(wb.work.root):
            raise PathRefused(f"damper set {path.name}: [stack.{direction}] file {ref!r} lies outside the working "
                              "folder")


def load_choice(wb, choice: str, overrides: dict[str, Any] | None = None):
    """The set *choice* names (bundled, or ``work:NAME``: checked by :func:`check_set_file`) with *overrides*."""
    if choice.startswith("work:"):
        p = wb.work.path("dampers", choice[5:])
        check_set_file(wb, p)
        return load_damper(p, overrides or {})
    return load_damper(choice, overrides or {})


def parse_variants(text: str) -> list[dict[str, str]]:
    """'n_c=5,20,40' -> [{'n_c': '5'}, ...]; '' -> [{}] (the set as it is)."""
    text = (text or "").strip()
    if not text:
        return [{}]
    key, sep, vals = text.partition("=")
    if not sep or not key.strip() or not vals.strip():
        raise DamperlabError(f"overlay {text!r}: write KEY=V1,V2 (e.g. n_c=5,20,40)")
    return [{key.strip(): v.strip()} for v in vals.split(",") if v.strip()]


def adjuster_defaults(wb, choice: str) -> dict[str, str]:
    """The Sweep & design page's starting inputs for the set *choice*, from its first adjuster's range
    (:func:`damperlab.params.adjusters`): ``vary`` (its whole range in 10 steps, ``n_c=0:43:10``), ``target``
    (a target setting at 70 % of the way from the firm end, ``n_c=30``) and ``design`` (the adjuster, searched
    over its whole range). A set that does not load, or has no adjuster, gets the thesis damper's bleed needle."""
    try:
        adj = next(iter(adjusters(load_choice(wb, choice)).values()), N_C)
    except DamperlabError:
        adj = N_C
    towards_soft = adj.firm + round(0.7 * (adj.soft - adj.firm))
    return {"vary": f"{adj.key}={adj.min}:{adj.max}:10", "target": f"{adj.key}={towards_soft}", "design": adj.key}


__all__ = ["damper_choices", "check_set_file", "load_choice", "parse_variants", "adjuster_defaults"]
