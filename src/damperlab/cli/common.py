"""Argument helpers shared by the subcommands (one place for --damper/--set and JSON output)."""
from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..params import DamperParams, load_damper, parse_set_option


def add_damper_args(parser: argparse.ArgumentParser, *, required: bool = True) -> None:
    parser.add_argument("--damper", required=required, metavar="NAME_OR_PATH",
                        help="bundled damper set (see `damperlab params list`) or a TOML file")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                        help="override a parameter, e.g. --set n_c=20 or --set 'p_gas0=11 bar' (repeatable)")


def damper_from_args(args: argparse.Namespace) -> DamperParams:
    from .variants import refuse_sweeps
    refuse_sweeps(args.set)
    return load_damper(args.damper, parse_set_option(args.set))


def _clean(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_clean(v) for v in obj.tolist()]
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def _non_finite(obj: Any, where: str = "") -> list[str]:
    if isinstance(obj, dict):
        return [w for k, v in obj.items() for w in _non_finite(v, f"{where}.{k}" if where else str(k))]
    if isinstance(obj, (list, tuple)):
        return [w for i, v in enumerate(obj) for w in _non_finite(v, f"{where}[{i}]")]
    if isinstance(obj, np.ndarray):
        return [] if np.all(np.isfinite(obj)) else [where]
    if isinstance(obj, (np.floating, float)) and not math.isfinite(float(obj)):
        return [f"{where} = {float(obj)}"]
    return []


def _drop_absent(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _drop_absent(v) for k, v in obj.items() if v is not None}
    if isinstance(obj, (list, tuple)):
        return [_drop_absent(v) for v in obj]
    return obj


def emit_json(obj: Any, *, omit_absent: bool = False) -> None:
    """Print *obj* as JSON on stdout (numpy values converted). A NaN or inf in a result is refused with the
    fields named: a number without meaning is never printed as a silent null (issue 17). *omit_absent*: a key
    whose value is None (a channel or a value the record does not have: temperature, note, gas force, a
    frequency of a non-periodic record) is left out instead of printed as null (the rig commands)."""
    if omit_absent:
        obj = _drop_absent(obj)
    bad = _non_finite(obj)
    if bad:
        shown = ", ".join(bad[:4]) + (f" and {len(bad) - 4} more" if len(bad) > 4 else "")
        raise DamperlabError(f"the result holds non-finite numbers ({shown}); the input lies beyond what the "
                             "model or the analysis can give a meaning to")
    json.dump(_clean(obj), sys.stdout, indent=2)
    sys.stdout.write("\n")


#: numpy's random generators take seeds 0 .. 2**32 - 1 here (one seed per run; run i of a campaign uses seed + i)
MAX_SEED = 2 ** 32 - 1


def parse_seed(text: Any, name: str = "--seed", *, room: int = 0, check_range: bool = True) -> int:
    """A noise/road seed: a whole number 0 .. MAX_SEED - room (one clear line for 'abc', -1, 1e30)."""
    s = str(text).strip()
    try:
        seed = int(s)
    except ValueError:
        raise DamperlabError(f"{name} {s!r} must be a whole number from 0 to {MAX_SEED - room}"
                             + (f" (run i uses seed + i, {room} runs)" if room else "")) from None
    if check_range and not 0 <= seed <= MAX_SEED - room:
        raise DamperlabError(f"{name} {s} must lie between 0 and {MAX_SEED - room}")
    return seed


def parse_number(text: Any, name: str, *, unit: str = "", positive: bool = False, lo: float | None = None,
                 hi: float | None = None, finite: bool = True) -> float:
    """A plain number option (e.g. --speed 50): finite, within [lo, hi]; one line naming the option otherwise."""
    s = str(text).strip()
    try:
        if "_" in s:
            raise ValueError(s)
        v = float(s)
    except ValueError:
        raise DamperlabError(f"{name} {s!r} is not a number" + (f" (in {unit})" if unit else "")) from None
    u = f" {unit}" if unit else ""
    if finite and not math.isfinite(v):
        raise DamperlabError(f"{name} {s} must be a finite number")
    if positive and v <= 0:
        raise DamperlabError(f"{name} {s}{u} must be > 0")
    if lo is not None and v < lo:
        raise DamperlabError(f"{name} {s}{u} must be at least {lo:g}{u}")
    if hi is not None and v > hi:
        raise DamperlabError(f"{name} {s}{u} must be at most {hi:g}{u}")
    return v


def parse_quantity_option(text: Any, name: str, dimension: str, default_unit: str, *, positive: bool = False,
                          lo: float | None = None, hi: float | None = None) -> float:
    """A quantity option in any unit of its *dimension* (``--speed '50 km/h'``, ``--length '1.5 km'``,
    ``--gas '10 bar'``); a bare number is in *default_unit* (the option's documented unit). Returns SI; the
    bounds *lo*/*hi* are in SI and are named in *default_unit* in the message. The one helper behind every
    quantity option (issue 9, item 4): one clear line naming the option for a wrong unit or value."""
    from ..units import parse_quantity, to_si
    s = str(text).strip()
    v = parse_quantity(s, name=name, expected=dimension, default_unit=default_unit)
    scale = to_si(1.0, default_unit, name=name)
    if positive and not v > 0:
        raise DamperlabError(f"{name} {s} must be > 0 {default_unit}")
    if lo is not None and v < lo:
        raise DamperlabError(f"{name} {s} must be at least {lo / scale:g} {default_unit}")
    if hi is not None and v > hi:
        raise DamperlabError(f"{name} {s} must be at most {hi / scale:g} {default_unit}")
    return v
