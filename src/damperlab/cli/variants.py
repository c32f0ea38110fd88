"""Comparisons from the command line (issue 9, item 6): several ``--damper`` values and ``--set KEY=V1,V2,V3``
sweeps, for the commands that overlay their results (``simulate``, ``pvp``).

Every damper given is combined with every value of every swept key (a Cartesian product, the dampers first);
each combination is a :class:`Variant` whose label carries the damper and the setting (``tfx-baseline,
n_c=10``), and whose damper name and swept values become the ``damper`` and key columns of the CSV.
A ``--set`` without a comma is a plain override for every variant, as in the other commands.
"""
from __future__ import annotations

import argparse
import dataclasses
import itertools
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..outputs import write_columns

#: at most this many variants in one command (each is a full run and a curve in one figure)
MAX_VARIANTS = 24


@dataclasses.dataclass(frozen=True)
class Variant:
    """One damper at one setting of the swept keys."""
    damper: str                     # the set's name (params.name)
    swept: dict[str, str]           # swept key -> the value as given (e.g. '11 bar')
    params: Any                     # DamperParams

    @property
    def label(self) -> str:
        return ", ".join([self.damper, *(f"{k}={v}" for k, v in self.swept.items())])

    def columns(self) -> dict[str, Any]:
        """The CSV/JSON columns that tell the variants apart: ``damper`` and the swept keys, as the set holds
        them (SI numbers: ``p_gas0=11 bar`` is 1.1e6; a whole number as an int; a choice as its text)."""
        out: dict[str, Any] = {"damper": self.damper}
        for key, text in self.swept.items():
            value = getattr(self.params, key, None)
            schema_key = getattr(getattr(self.params, "schema", None), "by_name", {}).get(key)
            if getattr(schema_key, "choices", None) or isinstance(value, bool) or not isinstance(value, (int, float)):
                out[key] = text
            else:
                out[key] = int(value) if float(value).is_integer() and abs(value) < 2 ** 53 else float(value)
        return out


def add_variant_args(parser: argparse.ArgumentParser, *, required: bool = True) -> None:
    """``--damper`` (repeatable: one curve per damper) and ``--set`` (repeatable; ``KEY=V1,V2`` sweeps)."""
    parser.add_argument("--damper", action="append", required=required, metavar="NAME_OR_PATH",
                        help="bundled damper set (see `damperlab params list`) or a TOML file; give it several "
                             "times to compare dampers in one figure and one CSV (column damper)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                        help="override a parameter, e.g. --set n_c=20 or --set 'p_gas0=11 bar' (repeatable); "
                             "KEY=V1,V2,V3 sweeps over the values, one curve each (the key becomes a CSV column)")


def refuse_sweeps(items: list[str] | None) -> None:
    """For the commands that take one value per key: a ``KEY=V1,V2`` sweep is one clear line, not an unknown unit."""
    for item in items or []:
        if "," in item.partition("=")[2]:
            raise DamperlabError(f"--set {item}: a sweep over values (KEY=V1,V2,...) is for simulate and pvp, which "
                                 "overlay the runs; this command takes one value per key")


def split_sweeps(items: list[str] | None) -> tuple[dict[str, str], dict[str, list[str]]]:
    """``--set`` items -> (fixed overrides, swept key -> its values). One clear line for an empty entry or a
    value given twice."""
    from ..params import parse_set_option
    fixed: dict[str, str] = {}
    swept: dict[str, list[str]] = {}
    for key, value in parse_set_option(items).items():
        if "," not in value:
            fixed[key] = value
            continue
        values = [v.strip() for v in value.split(",")]
        if any(not v for v in values):
            raise DamperlabError(f"--set {key}={value}: an empty value; give the values as KEY=V1,V2,V3, "
                                 "e.g. --set n_c=0,10,20")
        if len(set(values)) != len(values):
            raise DamperlabError(f"--set {key}={value} repeats a value; give each once")
        swept[key] = values
    return fixed, swept


def variants_from_args(args: argparse.Namespace) -> list[Variant]:
    """Every damper of ``--damper`` at every combination of the swept ``--set`` values."""
    from ..params import load_damper
    dampers = args.damper if isinstance(args.damper, list) else [args.damper]
    if len(set(dampers)) != len(dampers):
        twice = next(d for d in dampers if dampers.count(d) > 1)
        raise DamperlabError(f"--damper {twice} is given twice; give each damper once")
    fixed, swept = split_sweeps(args.set)
    combos = list(itertools.product(*swept.values())) if swept else [()]
    n = len(dampers) * len(combos)
    if n > MAX_VARIANTS:
        raise DamperlabError(f"{len(dampers)} damper(s) x {len(combos)} setting(s) make {n} runs; at most "
                             f"{MAX_VARIANTS} fit in one comparison")
    out = []
    for d in dampers:
        for combo in combos:
            setting = dict(zip(swept, combo, strict=True))
            params = load_damper(d, {**fixed, **setting})
            out.append(Variant(params.name, setting, params))
    labels = [v.label for v in out]
    if len(set(labels)) != len(labels):         # two files that hold sets of one name: tell them apart by path
        out = [dataclasses.replace(v, damper=str(d)) for v, (d, _c) in
               zip(out, itertools.product(dampers, combos), strict=True)]
    return out


def write_frame(path: Any, frame: Any, what: str) -> Any:
    """A pandas DataFrame as a table in the format the extension names (a CSV that ``pandas.read_csv(path)``
    reads as is, .xlsx, .mat or .parquet: :func:`damperlab.outputs.write_columns`), noted in the folder's
    registry as damperlab's own."""
    return write_columns(Path(path), {str(c): frame[c].to_numpy() for c in frame.columns}, what)


__all__ = ["Variant", "MAX_VARIANTS", "add_variant_args", "refuse_sweeps", "split_sweeps", "variants_from_args", "write_frame"]
