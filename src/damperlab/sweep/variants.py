"""Swept variables and the variants they span (``--vary`` and ``--sample`` of ``damperlab sweep``).

A swept variable is one damper-parameter key (a key of :mod:`damperlab.params.schema`) or a shim stack
(``stack.compression`` / ``stack.rebound``), with its values:

* ``KEY=LO:HI:N``: N points from LO to HI, both ends included; integer keys (n_c, n_v_c, ...) stay integers;
* ``KEY=A,B,C``: the listed values (units allowed: ``'p_gas0=8 bar,12 bar'``);
* ``stack.rebound=FILE1,FILE2``: stack files (the format of ``params/data/stacks/*.toml``).

``grid`` sampling runs the full product (the Dataset's dimensions are the swept variables);
``lhs:N`` draws N Latin-hypercube points (:class:`scipy.stats.qmc.LatinHypercube`) from the ranges
(the Dataset then has one dimension, ``variant``, and each variable is a coordinate along it).
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..params.schema import Key
from ..params.schemas import SCHEMAS
from ..params.tomlfile import read_toml
from ..params.values import si_unit
from ..units import parse_quantity

#: the keys of every bundled damper type by name (the thesis' emulsion mono-tube's first): what a ``--vary``
#: names when no damper is given to check it against (:func:`parse_vary` with *params* reads that set's schema)
KEYS_BY_NAME: dict[str, Key] = {k.name: k for s in reversed(list(SCHEMAS.values())) for k in s.keys}
STACK_KEYS = ("stack.compression", "stack.rebound")

@dataclasses.dataclass(frozen=True)
class Variable:
    """One swept variable: *name* (a schema key or ``stack.DIRECTION``) and its values.

    Numbers are SI floats (ints for integer keys); a stack's values are the stack tables read from the
    files (shipped to workers as data, so that workers on other machines need no copy of the files) and
    its *labels* the file names as given.

    Parameters
    ----------
    name : str
        A schema key or ``stack.DIRECTION``.
    values : tuple
        The values: SI floats (ints for integer keys) or stack tables.
    labels : tuple of str
        For a stack, the file names as given.
    lo : float, optional
        Lower end of the range, when given as LO:HI[:N] (SI).
    hi : float, optional
        Upper end of the range (SI).
    """
    name: str
    values: tuple[Any, ...]
    labels: tuple[str, ...] = ()
    lo: float | None = None            # the range, when given as LO:HI[:N] (for --sample lhs)
    hi: float | None = None

    @property
    def is_stack(self) -> bool:
        return self.name in STACK_KEYS

    @property
    def integer(self) -> bool:
        key = KEYS_BY_NAME.get(self.name)
        return bool(key and key.integer)

    def coordinate(self) -> np.ndarray:
        """The values as a coordinate array: stack file names, ints or SI floats."""
        if self.is_stack:
            return np.array(self.labels, dtype=object)
        return np.array(self.values, dtype=np.int64 if self.integer else np.float64)


def _refuse(spec: str, rule: str) -> DamperlabError:
    return DamperlabError(f"--vary {spec!r}: {rule}")


def variant_number(spec: str, key: Key, text: str) -> float:
    unit = si_unit(key.dimension)
    t = text.strip()
    if not t:
        raise _refuse(spec, "an empty value; write KEY=LO:HI:N or KEY=A,B,C")
    v = parse_quantity(t, name=f"--vary {key.name}", expected=key.dimension, default_unit=unit)
    if not math.isfinite(v):
        raise _refuse(spec, f"value {t!r} is not a finite number")
    return float(v)


def _check_bounds(spec: str, key: Key, v: float) -> None:
    if key.integer and v != int(v):
        raise _refuse(spec, f"{key.name} = {v:g} must be a whole number ({key.name} is an integer setting)")
    a = key.adjuster
    if a is not None and not a.min <= v <= a.max:
        # an adjuster's range is its description's (params.schema.Adjuster), the one every front end reads
        raise _refuse(spec, f"{key.name} = {v:g} lies {'below' if v < a.min else 'above'} its bound: the range of "
                            f"the adjuster {a.key} ({a.label}) is {a.range_text}")
    if key.lo is not None and (v < key.lo or (key.lo_open and v == key.lo)):
        raise _refuse(spec, f"{key.name} = {v:g} lies below its bound ({'>' if key.lo_open else '>='} {key.lo:g})")
    if key.hi is not None and (v > key.hi or (key.hi_open and v == key.hi)):
        raise _refuse(spec, f"{key.name} = {v:g} lies above its bound ({'<' if key.hi_open else '<='} {key.hi:g})")


def read_stack_table(spec: str, path: str) -> dict[str, Any]:
    """A stack file's table, as the inline form of a damper set's ``[stack.DIRECTION]``."""
    p = Path(path.strip())
    if not p.is_file():
        raise _refuse(spec, f"stack file {str(p)!r} does not exist")
    try:
        doc = read_toml(p, repr(str(p)), "stack file")
    except DamperlabError as exc:
        raise _refuse(spec, str(exc)) from None
    if not isinstance(doc.get("shim"), list) or not doc["shim"]:
        raise _refuse(spec, f"stack file {str(p)!r} has no [[shim]] entries")
    return doc


def parse_vary(spec: str, params: Any = None) -> Variable:
    """Parse one ``--vary`` item (see the module docstring); one-line :class:`DamperlabError` on bad input.

    Values are checked against their key's bounds; an adjuster's (``n_c``, ``n_lsc``, ...) against its range
    (:func:`damperlab.params.adjusters`).

    Parameters
    ----------
    spec : str
        ``KEY=LO:HI:N`` (N points, ends included), ``KEY=LO:HI`` (a range for lhs), ``KEY=A,B,C`` (numbers may
        carry units, e.g. '8 bar'; SI otherwise) or ``stack.DIRECTION=FILE1,FILE2``.
    params : DamperParams, optional
        The swept damper: its type's keys and adjusters (None: the keys of every bundled type).
    """
    if "=" not in spec:
        raise _refuse(spec, "expected KEY=LO:HI:N, KEY=A,B,C or stack.rebound=FILE1,FILE2")
    name, _, rhs = (s.strip() for s in spec.partition("="))
    if name in STACK_KEYS:
        files = [f.strip() for f in rhs.split(",")]
        if not rhs.strip() or any(not f for f in files):
            raise _refuse(spec, "an empty stack file name; give stack files as FILE1,FILE2,...")
        if len(set(files)) != len(files):
            raise _refuse(spec, "a stack file is listed twice; list each once")
        return Variable(name, tuple(read_stack_table(spec, f) for f in files), tuple(files))
    keys = KEYS_BY_NAME if params is None else params.schema.by_name
    key = keys.get(name)
    if key is None:
        damper = "" if params is None else f" for {params.name} ({params.type})"
        raise _refuse(spec, f"unknown key {name!r}{damper}; known keys: {', '.join(keys)}, {', '.join(STACK_KEYS)}")
    if ":" in rhs:
        parts = rhs.split(":")
        if len(parts) not in (2, 3):
            raise _refuse(spec, "a range is LO:HI:N (N points, both ends included)")
        lo, hi = variant_number(spec, key, parts[0]), variant_number(spec, key, parts[1])
        _check_bounds(spec, key, lo)
        _check_bounds(spec, key, hi)
        if len(parts) == 2:
            if lo == hi:
                raise _refuse(spec, f"the range {lo:g} to {hi:g} is empty; give LO < HI")
            return Variable(name, (), lo=min(lo, hi), hi=max(lo, hi))
        try:
            n = int(parts[2].strip())
        except ValueError:
            raise _refuse(spec, f"N = {parts[2].strip()!r} must be a whole number of points") from None
        if n < 1:
            raise _refuse(spec, f"the range has {n} points; give N >= 1")
        if n == 1 and lo != hi:
            raise _refuse(spec, "N = 1 cannot include both ends; give N >= 2 or LO = HI")
        if n > 1 and lo == hi:
            raise _refuse(spec, f"the range {lo:g}:{hi:g} holds one value, not {n} points; give LO != HI")
        vals = np.linspace(lo, hi, n)
        if key.integer:
            ints = [int(round(v)) for v in vals]
            if len(set(ints)) != len(ints):
                raise _refuse(spec, f"{n} points from {lo:g} to {hi:g} repeat whole numbers ({key.name} is an integer "
                                    f"setting); give at most {int(abs(hi - lo)) + 1} points")
            values: tuple[Any, ...] = tuple(ints)
        else:
            values = tuple(float(v) for v in vals)
        for v in values:
            _check_bounds(spec, key, float(v))
        return Variable(name, values, lo=min(lo, hi), hi=max(lo, hi))
    items = [s.strip() for s in rhs.split(",")]
    if not rhs.strip() or any(not s for s in items):
        raise _refuse(spec, "an empty value; list values as A,B,C")
    nums = [variant_number(spec, key, s) for s in items]
    if len(set(nums)) != len(nums):
        raise _refuse(spec, "a value is listed twice; list each once")
    for v in nums:
        _check_bounds(spec, key, v)
    return Variable(name, tuple(int(v) for v in nums) if key.integer else tuple(nums))


def parse_sample(text: str) -> tuple[str, int]:
    """``grid`` -> ("grid", 0); ``lhs:N`` -> ("lhs", N).

    Parameters
    ----------
    text : str
        ``grid`` or ``lhs:N`` with N >= 1.
    """
    t = str(text).strip()
    if t == "grid":
        return "grid", 0
    if t.startswith("lhs:"):
        try:
            n = int(t[4:])
        except ValueError:
            n = 0
        if n >= 1:
            return "lhs", n
    raise DamperlabError(f"--sample {text!r}: expected grid or lhs:N with N >= 1 points, e.g. lhs:64")


@dataclasses.dataclass(frozen=True)
class Design:
    """The variants of a sweep: the variables, the sampling and, for lhs, the drawn points.

    Parameters
    ----------
    variables : tuple of Variable
        The swept variables.
    sample : {"grid", "lhs"}
        The sampling.
    points : numpy.ndarray, optional
        For lhs, the drawn points, shape (n, len(variables)), SI values.
    """
    variables: tuple[Variable, ...]
    sample: str = "grid"
    points: np.ndarray | None = None     # (n, len(variables)) for lhs

    @property
    def shape(self) -> tuple[int, ...]:
        if self.sample == "lhs":
            assert self.points is not None
            return (len(self.points),)
        return tuple(len(v.values) for v in self.variables)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    @property
    def dims(self) -> tuple[str, ...]:
        return ("variant",) if self.sample == "lhs" else tuple(v.name for v in self.variables)

    def changes(self, i: int) -> dict[str, Any]:
        """The swept values of variant *i* (flat index, C order over the grid), by variable name.

        Parameters
        ----------
        i : int
            Flat index of the variant (C order over the grid).
        """
        if self.sample == "lhs":
            assert self.points is not None
            return {v.name: self.points[i, j] for j, v in enumerate(self.variables)}
        idx = np.unravel_index(i, self.shape)
        return {v.name: v.values[k] for v, k in zip(self.variables, idx, strict=True)}


def make_design(variables: Sequence[Variable], sample: str = "grid", seed: int = 0) -> Design:
    """Check the variables against each other and the sampling; draw the lhs points.

    Parameters
    ----------
    variables : sequence of Variable
        The swept variables, each key once.
    sample : str
        ``grid`` or ``lhs:N``.
    seed : int
        Seed of the Latin-hypercube draw.
    """
    if not variables:
        raise DamperlabError("--vary: give at least one swept variable, e.g. --vary 'n_c=0:40:5'")
    names = [v.name for v in variables]
    for name in names:
        if names.count(name) > 1:
            raise DamperlabError(f"--vary {name}: given twice; give each key once")
    kind, n = parse_sample(sample)
    if kind == "grid":
        for v in variables:
            if not v.values:
                raise _refuse(f"{v.name}={v.lo:g}:{v.hi:g}", "a range for --sample grid needs N, e.g. LO:HI:5")
        return Design(tuple(variables), "grid")
    for v in variables:
        if v.lo is None or v.hi is None:
            raise DamperlabError(f"--vary {v.name}: --sample lhs draws from ranges; give {v.name}=LO:HI, not a list")
    from scipy.stats import qmc
    unit = qmc.LatinHypercube(d=len(variables), seed=seed).random(n)
    pts: Any = np.empty((n, len(variables)), dtype=object)
    for j, v in enumerate(variables):
        assert v.lo is not None and v.hi is not None
        col = v.lo + unit[:, j] * (v.hi - v.lo)
        pts[:, j] = [int(round(c)) for c in col] if v.integer else [float(c) for c in col]
    return Design(tuple(variables), "lhs", pts)


def variant_params(base: Any, changes: Mapping[str, Any]) -> Any:
    """*base* (a DamperParams) with the swept values of one variant applied and validated.

    Parameters
    ----------
    base : DamperParams
        The base damper.
    changes : mapping
        Swept values by name (SI numbers, or stack tables for ``stack.DIRECTION``).
    """
    numeric = {k: float(v) for k, v in changes.items() if k not in STACK_KEYS}
    params = base.replace(**numeric) if numeric else base
    stacks = {k.split(".", 1)[1]: v for k, v in changes.items() if k in STACK_KEYS}
    for direction, stack in stacks.items():       # the stiffness is derived from the new stack (Appendix B)
        params = params.with_stack(direction, stack)
    return params
