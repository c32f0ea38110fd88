"""Reading shim-stack descriptions (Appendix B) from TOML tables and files.

A stack file, or a ``[stack.compression]`` / ``[stack.rebound]`` table of a
damper parameter set, looks like::

    description  = "TFX baseline, compression"          # optional
    source       = "representative, see README"          # optional
    clamp_radius = { value = 5.0, unit = "mm" }           # b
    seat_radius  = "7.5 mm"                               # r_p: the pressure acts from r_p to r_k
    E            = { value = 206, unit = "GPa", source = "..." }   # optional, spring steel
    nu           = 0.30                                   # optional, spring steel

    [[shim]]                # the first entry lies on the piston (thesis shim k)
    radius    = "12 mm"     # or diameter = "24 mm"
    thickness = "0.20 mm"

Every value is a plain number (SI), a string with a unit (``"0.2 mm"``) or a
table ``{ value, unit, source }``, all through :func:`damperlab.units.to_si`.
Instead of the stack itself a table may hold just ``file = "stacks/xyz.toml"``:
an absolute path, a path inside the bundled data folder
(``damperlab/params/data``, so ``stacks/tfx-baseline-compression.toml``), or
a path relative to *base_dir* (the damper file's folder) or the working folder.

This module only reads and converts; the rules of a valid stack are checked
by :class:`damperlab.params.stack.Stack`. Values go through the one entry parser,
:func:`damperlab.params.values.parse_entry` (lenient: a plain number is SI).
"""
from __future__ import annotations

import threading
from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar, cast

from ..errors import DamperlabError
from ..outputs import note_input
from .tomlfile import read_toml
from .values import parse_entry

STACK_DIR = resources.files("damperlab.params") / "data" / "stacks"
DATA_DIR = resources.files("damperlab.params") / "data"

# Typical carbon spring-steel strip for damper shims (e.g. C75S of EN 10132-4, SAE 1074/1095):
# handbook values E = 200-210 GPa, nu = 0.28-0.30. Replace them with the shim supplier's data.
SPRING_STEEL_E = 206.0e9
SPRING_STEEL_NU = 0.30
SPRING_STEEL_SOURCE = ("default: typical carbon spring steel (C75S / SAE 1074-1095 strip), "
                       "E = 206 GPa, nu = 0.30 (handbook range 200-210 GPa, 0.28-0.30)")
# Yield strength of hardened and tempered carbon spring-steel strip: 1.3-1.8 GPa (the range issue 23 states for
# shims; hardened and tempered C75S / SAE 1074-1095 strip): the lower end, so that a stress the warning lets pass
# holds for any shim of such steel. Replace it with the shim supplier's R_p0.2.
SPRING_STEEL_YIELD = 1.3e9
SPRING_STEEL_YIELD_SOURCE = ("default: lower end of the yield strength of hardened and tempered carbon spring-steel "
                             "strip (C75S / SAE 1074-1095), 1.3-1.8 GPa")

_TOP_KEYS = {"clamp_radius", "seat_radius", "E", "nu", "sigma_yield", "shim", "description", "source", "name", "file",
             "preload", "stop", "contact"}   # preload: dish height of the seat at r_k; stop: the lift stop;
#                                              contact: "distributed" (default) or "line" (Appendix B), issue 11
_SHIM_KEYS = {"radius", "diameter", "thickness", "note", "source"}


def list_bundled_stacks() -> list[str]:
    """Names of the bundled stack files (``tfx-baseline-compression``, ...)."""
    if not STACK_DIR.is_dir():
        return []
    return sorted(p.name[:-5] for p in STACK_DIR.iterdir() if p.name.endswith(".toml"))


def find_stack_file(name_or_path: str | Path, base_dir: str | Path | None = None) -> Path | Any:
    """Resolve a stack file: a path, a path inside the bundled data folder, or a bundled name."""
    text = str(name_or_path)
    p = Path(text)
    candidates = [p] if p.is_absolute() else \
        ([Path(base_dir) / p] if base_dir is not None else []) + [DATA_DIR / text, p, STACK_DIR / text,
                                                                  STACK_DIR / f"{text}.toml"]
    for c in candidates:
        if c.is_file():
            return c
    raise DamperlabError(f"stack file {text!r}: no such file (nor a bundled stack: "
                         f"{', '.join(list_bundled_stacks()) or 'none'})")


def read_stack_file(path: Path | Any, label: str) -> dict[str, Any]:
    """Parse a stack file (:func:`damperlab.params.tomlfile.read_toml`), noting its text as an input of the
    value :func:`content_cached` is building.

    Parameters
    ----------
    path : Path or Traversable
        The stack file.
    label : str
        How messages name it.
    """
    doc = read_toml(path, label, "stack file")
    files = getattr(_RECORD, "files", None)
    if files is not None:                       # inside content_cached: the value depends on this text
        files.append((path, _text(path)))
    return doc


# --------------------------------------------------------------------------------------------------
# What is built from stack files, kept by everything it was built from

T = TypeVar("T")
_RECORD = threading.local()                     # .files: the (path, text) list of the build under way
CACHE_MAX = 1024                                # entries per store; a store past it starts afresh


def _text(path: Path | Any) -> str | None:
    try:
        return str(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError):
        return None


def content_cached(store: dict[Any, Any], key: Any, build: Callable[[], T]) -> T:
    """``build()``, kept in *store* under *key* together with the text of every stack file it read.

    A sweep builds thousands of variants that refer to the same stack files, and reading, converting and
    solving a stack costs about a millisecond each time. An entry is reused only while every file the build
    read still holds the text it held then (a file edited between two runs, e.g. from the workbench, is read
    afresh); the key holds the rest (the table's content, and the working folder that a relative file name
    is found in). A reused entry notes its files as inputs again, and a build inside another's records its
    files for the outer one too. The value is shared between callers, so it must not be changed (a frozen
    :class:`~damperlab.params.stack.Stack`, a float).

    Parameters
    ----------
    store : dict
        The cache (one per kind of value).
    key : hashable
        Everything the value depends on except the files' content.
    build : callable
        Makes the value; what it raises is passed on and nothing is kept.
    """
    outer = getattr(_RECORD, "files", None)
    hit = store.get(key)
    if hit is not None:
        value, files = hit
        if all(_text(path) == text for path, text in files):
            for path, _ in files:
                if isinstance(path, Path):
                    note_input(path)
            if outer is not None:
                outer.extend(files)
            return cast(T, value)
    _RECORD.files = files = []
    try:
        value = build()
    finally:
        _RECORD.files = outer
    if outer is not None:
        outer.extend(files)
    if len(store) >= CACHE_MAX:
        store.clear()
    store[key] = (value, tuple(files))
    return value


#: deepest chain of stack files that refer on (`file = "..."`) before a stack table must follow
MAX_FILE_CHAIN = 8


def read_stack_mapping(d: Mapping[str, Any], label: str,
                       base_dir: str | Path | None = None, _chain: tuple[str, ...] = ()) -> dict[str, Any]:
    """Convert a stack table to SI: keys clamp_radius, seat_radius, E, nu, shims [(r, t), ...], sources.

    A table that only refers to another file (``file = "..."``) is followed; a file that refers back to
    one already in the chain (itself included) is refused with the chain named."""
    if not isinstance(d, Mapping):
        raise DamperlabError(f"stack {label}: expected a table with clamp_radius, seat_radius and [[shim]] entries")
    if "file" in d:
        if set(d) - {"file"}:
            raise DamperlabError(f"stack {label}: 'file' must stand alone; found also {sorted(set(d) - {'file'})}")
        if not isinstance(d["file"], str) or not d["file"].strip():
            raise DamperlabError(f"stack {label}: file = {d['file']!r} must be a file name (a non-empty string)")
        path = find_stack_file(d["file"], base_dir)
        key = str(Path(str(path)).resolve()) if isinstance(path, Path) else str(path)
        if key in _chain or len(_chain) >= MAX_FILE_CHAIN:
            names = " -> ".join(Path(c).name for c in (*_chain, key))
            rule = ("refers back to a file already in the chain" if key in _chain else
                    f"is more than {MAX_FILE_CHAIN} files deep")
            raise DamperlabError(f"stack {label}: the chain of stack files {names} {rule}; a stack file must "
                                 "hold the stack itself (clamp_radius, seat_radius, [[shim]])")
        return read_stack_mapping(read_stack_file(path, str(d["file"])), f"{label} ({d['file']})",
                                  base_dir=Path(str(path)).parent, _chain=(*_chain, key))
    unknown = set(d) - _TOP_KEYS
    if unknown:
        raise DamperlabError(f"stack {label}: unknown keys {sorted(unknown)}; allowed: {', '.join(sorted(_TOP_KEYS))}")
    for key in ("clamp_radius", "seat_radius"):
        if key not in d:
            raise DamperlabError(f"stack {label}: {key} is missing "
                                 f"({'clamp radius b' if key == 'clamp_radius' else 'seat radius r_p'}, Fig. B.1)")
    out: dict[str, Any] = {"sources": {}}
    for key, dim in (("clamp_radius", "length"), ("seat_radius", "length"), ("E", "pressure"),
                     ("nu", "dimensionless"), ("sigma_yield", "pressure")):
        if key in d:
            out[key], src = parse_entry(d[key], f"stack {label}: {key}", dim, strict=False)
            out["sources"][key] = src
    for key in ("preload", "stop"):        # a dished seat's height at the bottom shim's edge; a lift stop
        if key in d:
            out[key], out["sources"][key] = parse_entry(d[key], f"stack {label}: {key}", "length", strict=False)
            if not out[key] >= 0.0:
                raise DamperlabError(f"stack {label}: {key} = {out[key]:g} m must be >= 0")
    if "contact" in d:
        if d["contact"] not in ("distributed", "line"):
            raise DamperlabError(f"stack {label}: contact = {d['contact']!r} is unknown; use \"distributed\" "
                                 "(unilateral contact at many radii) or \"line\" (Appendix B's line contacts)")
        out["contact"] = d["contact"]
    if "E" not in out:
        out["E"], out["sources"]["E"] = SPRING_STEEL_E, SPRING_STEEL_SOURCE
    if "nu" not in out:
        out["nu"], out["sources"]["nu"] = SPRING_STEEL_NU, SPRING_STEEL_SOURCE
    if "sigma_yield" not in out:
        out["sigma_yield"], out["sources"]["sigma_yield"] = SPRING_STEEL_YIELD, SPRING_STEEL_YIELD_SOURCE
    shims = d.get("shim", [])
    if isinstance(shims, Mapping) or not isinstance(shims, list):
        raise DamperlabError(f"stack {label}: 'shim' must be an array of tables, written [[shim]]")
    out["shims"] = [_read_shim(s, i, len(shims), label) for i, s in enumerate(shims, start=1)]
    out["description"] = str(d.get("description", d.get("name", "")))
    out["source"] = str(d.get("source", ""))
    return out


def _read_shim(s: Any, i: int, k: int, label: str) -> tuple[float, float]:
    name = f"stack {label}: shim {i} in file order (thesis shim {k - i + 1} of {k})"
    if not isinstance(s, Mapping):
        raise DamperlabError(f"{name}: expected a table with radius (or diameter) and thickness")
    unknown = set(s) - _SHIM_KEYS
    if unknown:
        raise DamperlabError(f"{name}: unknown keys {sorted(unknown)}; allowed: {', '.join(sorted(_SHIM_KEYS))}")
    if ("radius" in s) == ("diameter" in s):
        raise DamperlabError(f"{name}: give exactly one of radius or diameter")
    if "thickness" not in s:
        raise DamperlabError(f"{name}: thickness is missing")
    if "radius" in s:
        r, _ = parse_entry(s["radius"], f"{name}: radius", "length", strict=False)
    else:
        r = 0.5 * parse_entry(s["diameter"], f"{name}: diameter", "length", strict=False)[0]
    t, _ = parse_entry(s["thickness"], f"{name}: thickness", "length", strict=False)
    return r, t

