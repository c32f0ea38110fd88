"""Inverse design (issue 14): the damper settings and shim stacks whose simulated PVP best matches a target.

The model is the dynamic one (chapter 4: compressibility, gas spring, hysteresis of the sine cycles; the PVP
is picked in the steady last cycle of each sine as in :func:`~damperlab.analysis.characteristics.pvp_from_model`),
not a steady curve. Each target speed |v| is reached by a sine of the amplitude A (default half the stroke)
at f = |v| / (2 pi A) (Section 2.2.2).

The search: scipy's :func:`~scipy.optimize.differential_evolution` with integer variables (bleed clicks, and
per swept stack the valve shim's thickness and count plus two taper layers drawn from the shim catalogue),
continuous variables searched alongside, then a bounded Powell refinement of the continuous variables with the
discrete ones fixed. Constraints (a penalty that makes any infeasible design rank below every feasible one):
the shims in stock, the shim count, the stack height, the largest valve lift and the force limit (10 kN).
"""
from __future__ import annotations

import collections
import dataclasses
import itertools
import math
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.characteristics import pick_peaks
from ..conventions import Direction, choose
from ..errors import DamperlabError, DamperlabWarning
from ..excitation import Sine
from ..models import model_of
from ..outputs import read_columns, read_sidecar, sidecar_path
from ..params import DamperParams, adjusters, load_damper
from ..params.damper import default_amplitude
from ..params.stack import Shim, Stack, params_stack
from ..solve import DEFAULT_DT, MIN_STEPS_PER_PERIOD, simulate
from ..sweep.variants import STACK_KEYS, variant_number, variant_params
from .catalogue import Catalogue, check_buildable, load_catalogue, stack_table


def keys_of(params: Any) -> dict[str, Any]:
    """The schema keys of *params*' damper type (every type: its own adjusters, gas charge, ports...)."""
    return model_of(params).schema.by_name


F_LIMIT = 10e3            # [N] the force limit of the dyno and the damper's rating
#: sine cycles a candidate runs at each target speed. A run starts at BDC (a velocity reversal) in the static
#: equilibrium that holds the charged mass, which is where every steady cycle passes at its reversals
#: (damperlab.sweep.batch, fact 2): its first cycle is the steady one, its peaks equal those of the second cycle
#: to 1.7e-6 of the force range on every bundled set at the needle's ends (tfx-modified; 1e-8 and less on the
#: others; tests/test_design.py), so one cycle gives the PVP of two at half the cost
CYCLES = 1.0
TAPERS = 2                # taper layers below the valve shims (at least; more when the starting stack has more)
TAPER_MAX = 3             # shims per taper layer (at least; more when a layer of the starting stack has more)


@dataclasses.dataclass(frozen=True)
class Target:
    """A target PVP: force at peak velocity, per direction.

    Parameters
    ----------
    v : numpy.ndarray
        Peak velocity magnitude |v| [m/s].
    F : numpy.ndarray
        Force at the peak [N], negative in compression.
    direction : tuple of Direction
        :class:`~damperlab.conventions.Direction` of each point, compression or rebound (strings are accepted
        and held as the members).
    label : str
        Name of the target.
    amplitude : float, optional
        Sine amplitude [m] at which the target was measured or computed (None: not known).
    """
    v: np.ndarray                       # |v| [m/s]
    F: np.ndarray                       # [N], negative in compression
    direction: tuple[str, ...]          # Direction members (a str each: a PVP's directions are accepted as they are)
    label: str = "target"
    amplitude: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "direction",
                           tuple(choose(Direction, d, f"target {self.label!r}: direction") for d in self.direction))

    @property
    def force_range(self) -> float:
        return float(self.F.max() - self.F.min())


#: the velocity column of a target: ``v_mps`` (a hand-made target, a look-up table, signed or not) or
#: ``v_peak_mps`` (what ``damperlab pvp --out`` writes)
TARGET_VELOCITY_COLUMNS = ("v_mps", "v_peak_mps")
#: columns of ``pvp --out`` that describe a point, not which curve it belongs to
_POINT_COLUMNS = (*TARGET_VELOCITY_COLUMNS, "F_N", "direction", "freq_hz")


def load_target(path: str | Path) -> Target:
    """A target PVP from a table: what ``damperlab pvp --out`` writes (``v_peak_mps, F_N, direction, freq_hz``),
    a look-up table of ``pvp --lut`` (``v_mps, F_N``, v signed) or a hand-made ``v_mps, F_N[, direction]``
    (without a direction, the sign of F: < 0 compression), in any format damperlab writes (.csv, .xlsx, .mat,
    .parquet: :func:`damperlab.outputs.read_columns`).

    The sidecar's ``force_positive: compression`` (``pvp --out --convention dyno``) turns F into damperlab's sign,
    and its ``amplitude_m`` becomes the target's amplitude. A table of several curves (``pvp --out`` of runs at
    several settings, or with a model beside them: columns such as ``source``, ``n_c`` that differ between rows)
    is refused: the target is one curve.

    Parameters
    ----------
    path : str or pathlib.Path
        The target table.
    """
    p = Path(path)
    cols = read_columns(p, "--target")
    vname = next((c for c in TARGET_VELOCITY_COLUMNS if c in cols), None)
    if vname is None or "F_N" not in cols:
        raise DamperlabError(f"--target {str(p)!r}: needs columns v_mps (or v_peak_mps, as `damperlab pvp --out` "
                             f"writes) and F_N, and optionally direction; it has {', '.join(cols)}")
    for name, col in cols.items():
        if name not in _POINT_COLUMNS and len({str(v) for v in col.tolist()}) > 1:
            raise DamperlabError(f"--target {str(p)!r}: holds several curves (column {name!r} takes "
                                 f"{len({str(v) for v in col.tolist()})} values); a target is one curve: write "
                                 "the PVP of one setting (e.g. `damperlab pvp` of those runs only)")
    meta = _sidecar_keys(p)
    v, F = _numbers(cols[vname], p, vname), _numbers(cols["F_N"], p, "F_N")
    if len(v) < 2 or not (np.all(np.isfinite(v)) and np.all(np.isfinite(F))):
        raise DamperlabError(f"--target {str(p)!r}: needs at least 2 rows of finite numbers {vname}, F_N")
    if meta.get("force_positive") == Direction.COMPRESSION:
        F = -F                                       # a dyno-convention table: back to damperlab's sign (4.5)
    if "direction" in cols:
        words = tuple(str(x).strip() for x in cols["direction"].tolist())
        bad = [x for x in words if x not in set(Direction)]
        if bad:
            raise DamperlabError(f"--target {str(p)!r}: direction {bad[0]!r} must be compression or rebound")
        d = tuple(Direction(x) for x in words)
    else:
        d = tuple(Direction.COMPRESSION if f < 0 else Direction.REBOUND for f in F)
    if np.any(np.abs(v) == 0):
        raise DamperlabError(f"--target {str(p)!r}: a speed of 0 m/s has no sine; give |v| > 0")
    amp = meta.get("amplitude_m")
    amplitude = float(amp) if isinstance(amp, (int, float)) and not isinstance(amp, bool) and amp > 0 else None
    return Target(np.abs(v), F, d, p.stem, amplitude)


def _numbers(col: np.ndarray, p: Path, name: str) -> np.ndarray:
    try:
        return np.asarray(col, dtype=float)
    except (TypeError, ValueError):
        raise DamperlabError(f"--target {str(p)!r}: column {name} holds text; it must hold numbers") from None


def _sidecar_keys(p: Path) -> dict[str, Any]:
    """The keys of the target's sidecar ``<file>.json`` (the table's by its name, as the measurement reader takes
    it: :func:`damperlab.measurements.tables.sidecar_of`)."""
    doc = read_sidecar(sidecar_path(p))
    return doc if isinstance(doc, dict) else {}


def target_from_pvp(pvp: Any, label: str = "target") -> Target:
    """A target from a :class:`~damperlab.analysis.characteristics.PVP` (e.g. of measured runs)."""
    v = np.abs(np.asarray(pvp.v_peak, dtype=float))
    F = np.asarray(pvp.F, dtype=float)
    if len(v) < 2 or not (np.all(np.isfinite(v)) and np.all(np.isfinite(F))) or np.any(v == 0):
        raise DamperlabError(f"--target {label!r}: the runs give no usable PVP (need 2 finite points with |v| > 0)")
    return Target(v, F, tuple(pvp.direction), label)


@dataclasses.dataclass(frozen=True)
class Knob:
    """One searched variable: a parameter key (int or float) or one integer of a stack's encoding."""
    name: str
    lo: float
    hi: float
    integer: bool


@dataclasses.dataclass(frozen=True)
class StackSpace:
    """The stacks searched for one direction: valve shims of the set's D_v, then TAPERS taper layers."""
    direction: Direction
    face_diameter: float
    face_thicknesses: tuple[float, ...]
    taper_diameters: tuple[float, ...]
    thicknesses: tuple[float, ...]
    clamp_radius: float
    seat_radius: float
    E: float
    nu: float
    max_face: int
    layers: int = TAPERS              #: taper layers searched
    layer_max: int = TAPER_MAX        #: most shims in one taper layer

    def knobs(self) -> list[Knob]:
        p = f"stack.{self.direction}."
        out = [Knob(p + "face_thickness", 0, len(self.face_thicknesses) - 1, True),
               Knob(p + "face_count", 1, self.max_face, True)]
        for j in range(self.layers):
            out += [Knob(p + f"taper{j + 1}_diameter", 0, max(0, len(self.taper_diameters) - 1), True),
                    Knob(p + f"taper{j + 1}_thickness", 0, len(self.thicknesses) - 1, True),
                    Knob(p + f"taper{j + 1}_count", 0, self.layer_max if self.taper_diameters else 0, True)]
        return out

    def shims(self, x: dict[str, float]) -> list[tuple[float, float]]:
        """(diameter, thickness) per shim, on the piston first."""
        p = f"stack.{self.direction}."
        out = [(self.face_diameter, self.face_thicknesses[int(x[p + "face_thickness"])])] * int(x[p + "face_count"])
        layers = []
        for j in range(self.layers):
            n = int(x[p + f"taper{j + 1}_count"])
            if n and self.taper_diameters:
                layers.append((self.taper_diameters[int(x[p + f"taper{j + 1}_diameter"])],
                               self.thicknesses[int(x[p + f"taper{j + 1}_thickness"])], n))
        for d, t, n in sorted(layers, key=lambda L: -L[0]):
            out += [(d, t)] * n
        return out

    def encode(self, shims: list[tuple[float, float]]) -> dict[str, float] | None:
        """The knob values of a stack of this form (None: the stack is not of this form)."""
        p = f"stack.{self.direction}."
        groups = [(d, t, len(list(g))) for (d, t), g in itertools.groupby(shims)]
        if not groups or not math.isclose(groups[0][0], self.face_diameter) or len(groups) > 1 + self.layers:
            return None
        if any(b[0] > a[0] + 1e-12 for a, b in zip(groups[1:], groups[2:], strict=False)):
            return None                   # the search lays its taper layers out largest diameter first
        try:
            x = {p + "face_thickness": float(_index(self.face_thicknesses, groups[0][1])),
                 p + "face_count": float(groups[0][2])}
            for j in range(self.layers):
                d, t, n = groups[1 + j] if 1 + j < len(groups) else (self.taper_diameters[0], self.thicknesses[0], 0)
                if n > self.layer_max:
                    return None
                x.update({p + f"taper{j + 1}_diameter": float(_index(self.taper_diameters, d)),
                          p + f"taper{j + 1}_thickness": float(_index(self.thicknesses, t)),
                          p + f"taper{j + 1}_count": float(n)})
        except ValueError:
            return None
        return x if int(x[p + "face_count"]) <= self.max_face else None

    def table(self, shims: list[tuple[float, float]]) -> dict[str, Any]:
        return stack_table(Stack(self.clamp_radius, self.seat_radius, tuple(Shim(d / 2, t) for d, t in shims),
                                 self.E, self.nu))


def _index(values: tuple[float, ...], v: float) -> int:
    for i, w in enumerate(values):
        if math.isclose(w, v, rel_tol=1e-9):
            return i
    raise ValueError(v)


def stack_space(params: Any, direction: Direction, cat: Catalogue, max_shims: int) -> StackSpace:
    """The stacks searched for *direction*: the valve shims of the set's D_v and the taper layers in *cat*.

    Parameters
    ----------
    params : DamperParams
        The starting damper (it must give a ``[stack.DIRECTION]``).
    direction : Direction
        The valve: compression or rebound (or its string).
    cat : Catalogue
        The shims in stock.
    max_shims : int
        Most shims in a stack.
    """
    direction = choose(Direction, direction, "--vary stack.DIRECTION")
    st = params_stack(params, direction)
    if st is None:
        raise DamperlabError(f"--vary stack.{direction}: {params.name} has no [stack.{direction}] (it gives a stiffness); "
                             "a stack search needs a starting stack")
    face = float(getattr(params, f"D_v_{direction.suffix}"))
    check_buildable(cat, face, st.clamp_radius, direction)
    face_t = tuple(t for t in cat.thicknesses(face) if cat.count(face, t))
    tapers = tuple(d for d in cat.diameters if 2 * st.clamp_radius < d < face - 1e-12)
    thick = tuple(sorted({t for _, t in cat.stock}))
    max_face = max(1, min(max_shims, max(cat.count(face, t) for t in face_t)))
    # as many taper layers (and shims per layer) as the starting stack has, so that it is a point of the search
    groups = [(d, t, len(list(g))) for (d, t), g in itertools.groupby((s.radius * 2, s.thickness) for s in st.shims)]
    layers = max(TAPERS, len(groups) - 1)
    layer_max = max([TAPER_MAX, *(n for _, _, n in groups[1:])])
    return StackSpace(direction, face, face_t, tapers, thick, st.clamp_radius, st.seat_radius, st.E, st.nu, max_face,
                      layers, layer_max)


@dataclasses.dataclass(frozen=True)
class Problem:
    """Everything one evaluation needs (picklable: it runs in worker processes)."""
    base: Any
    knobs: tuple[Knob, ...]
    spaces: tuple[StackSpace, ...]
    target: Target
    amplitude: float
    catalogue: Catalogue
    max_shims: int
    max_height: float
    max_lift: float
    f_limit: float = F_LIMIT

    @property
    def freqs(self) -> np.ndarray:
        return np.unique(self.target.v) / (2 * math.pi * self.amplitude)

    def values(self, x: np.ndarray) -> dict[str, float]:
        return {k.name: (float(round(xi)) if k.integer else float(xi)) for k, xi in zip(self.knobs, x, strict=True)}

    def design(self, x: np.ndarray) -> tuple[dict[str, float], dict[Direction, list[tuple[float, float]]]]:
        vals = self.values(x)
        params = {k: v for k, v in vals.items() if not k.startswith("stack.")}
        return params, {s.direction: s.shims(vals) for s in self.spaces}

    def damper(self, x: np.ndarray) -> Any:
        params, stacks = self.design(x)
        sp = {s.direction: s for s in self.spaces}
        keys = keys_of(self.base)
        changes: dict[str, Any] = {k: (int(v) if keys[k].integer else v) for k, v in params.items()}
        changes.update({f"stack.{d}": sp[d].table(sh) for d, sh in stacks.items()})
        return variant_params(self.base, changes)

    def simulate(self, params: Any) -> tuple[np.ndarray, float, float]:
        """Model force at each target point, the largest valve lift and the largest |F| of the runs."""
        speeds = np.unique(self.target.v)
        at: dict[tuple[float, str], float] = {}
        lift = force = 0.0
        for v, f in zip(speeds, self.freqs, strict=True):
            every = max(1, int(round(1.0 / (f * 4000) / DEFAULT_DT)))
            with warnings.catch_warnings():
                # a search scores hundreds of candidates: what their runs notice (cavitation, a lift beyond the
                # linear range) would only repeat itself on the terminal; the lift and the 10 kN limit are
                # constraints of the search (evaluate)
                warnings.simplefilter("ignore", DamperlabWarning)
                res = simulate(params, Sine(float(f), self.amplitude, cycles=CYCLES), out_dt=every * DEFAULT_DT)
            last = res.t >= res.t[-1] - 1.0 / f * (1.0 - 1e-9)
            (_, Fc), (_, Fr) = pick_peaks(res.v[last], res.F[last])
            at[(float(v), Direction.COMPRESSION)], at[(float(v), Direction.REBOUND)] = Fc, Fr
            lift = max(lift, float(res.y_c.max()), float(res.y_r.max()))
            force = max(force, float(np.abs(res.F[last]).max()))
        F = np.array([at[(float(v), d)] for v, d in zip(self.target.v, self.target.direction, strict=True)])
        return F, lift, force

    def evaluate(self, x: np.ndarray) -> dict[str, Any]:
        """error_rel, the constraint violations and the model forces of design *x*."""
        _, stacks = self.design(x)
        viol: dict[str, float] = {}
        used = collections.Counter(s for sh in stacks.values() for s in sh)
        short = sum(max(0, n - self.catalogue.count(d, t)) for (d, t), n in used.items())
        if short:
            viol["stock"] = float(short)
        for d, sh in stacks.items():
            if len(sh) > self.max_shims:
                viol[f"{d} shim count"] = len(sh) / self.max_shims - 1
            height = sum(t for _, t in sh)
            if height > self.max_height:
                viol[f"{d} stack height"] = height / self.max_height - 1
        try:
            F, lift, force = self.simulate(self.damper(x))
        except DamperlabError as exc:
            return {"error_rel": math.inf, "violations": {"invalid": 1.0}, "F": None, "message": str(exc)}
        if lift > self.max_lift:
            viol["lift"] = lift / self.max_lift - 1
        if force > self.f_limit:
            viol["force"] = force / self.f_limit - 1
        err = float(np.sqrt(np.mean((F - self.target.F) ** 2)) / self.target.force_range)
        return {"error_rel": err, "violations": viol, "F": F, "lift_m": lift, "F_abs_max_N": force}

    def __call__(self, x: np.ndarray) -> float:
        r = self.evaluate(x)
        if not math.isfinite(r["error_rel"]):
            return 100.0
        pen = sum(r["violations"].values())
        return r["error_rel"] + (1.0 + pen if r["violations"] else 0.0)


def parse_design_vary(spec: str, base: Any) -> Knob | Direction:
    """``KEY`` (its schema bounds; an adjuster's whole range, :func:`damperlab.params.adjusters`), ``KEY=LO:HI``
    or ``stack.DIRECTION``; returns a Knob or the direction."""
    name, eq, rhs = (s.strip() for s in spec.partition("="))
    if name in STACK_KEYS:
        if eq:
            raise DamperlabError(f"--vary {spec!r}: a stack is searched in the catalogue; give just {name}")
        return Direction(name.split(".", 1)[1])
    keys = keys_of(base)
    key = keys.get(name)
    if key is None:
        raise DamperlabError(f"--vary {spec!r}: unknown key {name!r} for {base.name} ({base.type}); known keys: "
                             f"{', '.join(keys)}, {', '.join(STACK_KEYS)}")
    adj = adjusters(base).get(name)
    if eq:
        parts = rhs.split(":")
        if len(parts) != 2:
            raise DamperlabError(f"--vary {spec!r}: a search range is KEY=LO:HI")
        lo, hi = sorted((variant_number(spec, key, parts[0]), variant_number(spec, key, parts[1])))
        if not lo < hi:
            raise DamperlabError(f"--vary {spec!r}: the range {lo:g}:{hi:g} is empty; give LO < HI")
        for v in (lo, hi):
            if adj is not None and not adj.min <= v <= adj.max:
                raise DamperlabError(f"--vary {spec!r}: {v:g} lies outside the range of the adjuster {name} "
                                     f"({adj.label}): {adj.range_text}")
            if (key.lo is not None and v < key.lo) or (key.hi is not None and v > key.hi):
                raise DamperlabError(f"--vary {spec!r}: {v:g} lies outside the bounds of {name} "
                                     f"[{key.lo}, {key.hi}]")
    elif adj is not None:
        lo, hi = float(adj.min), float(adj.max)          # an adjuster: its whole range, from its one description
    else:
        if key.lo is None or key.hi is None:
            raise DamperlabError(f"--vary {spec!r}: {name} has no upper or lower bound in the schema; give a range "
                                 f"{name}=LO:HI")
        lo, hi = float(key.lo), float(key.hi)
    if key.integer and int(round(hi)) == int(round(lo)):
        raise DamperlabError(f"--vary {spec!r}: the range holds one whole number; give LO < HI")
    return Knob(name, lo, hi, key.integer)


@dataclasses.dataclass(frozen=True)
class DesignResult:
    """What :func:`design` found: the best design, the top designs and the starting point.

    Parameters
    ----------
    best : dict
        The best design's varied values by key (SI; stacks as 'diameter x thickness' in mm).
    error_rel : float
        Its RMS force error against the target over the target's force range (fraction).
    designs : list of dict
        The top designs (values, error_rel, feasible, violations), best first.
    start_error_rel : float
        The starting damper's relative RMS force error (fraction).
    params : DamperParams
        The best damper.
    start : DamperParams
        The starting damper.
    problem : Problem
        The search problem (knobs, stacks, target, constraints).
    best_F : numpy.ndarray
        The best damper's PVP forces at the target points [N].
    start_F : numpy.ndarray
        The starting damper's PVP forces at the target points [N].
    delta : dict of str to str
        Per searched stack, the shims to remove and add (:func:`stack_delta`).
    evaluations : int
        Model evaluations of the search.
    wall_s : float
        Wall time of the search [s].
    """
    best: dict[str, Any]
    error_rel: float
    designs: list[dict[str, Any]]
    start_error_rel: float
    params: Any                       # the best DamperParams
    start: Any
    problem: Problem
    best_F: np.ndarray
    start_F: np.ndarray
    delta: dict[str, str]
    evaluations: int
    wall_s: float


def stack_delta(before: list[tuple[float, float]], after: list[tuple[float, float]]) -> str:
    """``remove 1 x 20 x 0.25, add 1 x 18 x 0.20`` (count x diameter x thickness in mm).

    Parameters
    ----------
    before : list of (float, float)
        Shims of the stack before: (diameter [m], thickness [m]).
    after : list of (float, float)
        Shims of the stack after: (diameter [m], thickness [m]).
    """
    b, a = collections.Counter(before), collections.Counter(after)

    def words(c: collections.Counter) -> list[str]:
        return [f"{n} x {d * 1e3:g} x {t * 1e3:.2f}" for (d, t), n in sorted(c.items(), key=lambda kv: (-kv[0][0], kv[0][1]))]
    rem, add = words(b - a), words(a - b)
    parts = (["remove " + ", ".join(rem)] if rem else []) + (["add " + ", ".join(add)] if add else [])
    return ", ".join(parts) or "no change"


def design(damper: Any, target: Target | str | Path, vary: list[str], *, catalogue: str | Path | None = None,
           overrides: dict[str, Any] | None = None, amplitude: float | None = None, max_shims: int = 20,
           max_height: float = 6e-3, max_lift: float = 2e-3, maxiter: int = 30, popsize: int = 10,
           workers: int = 1, seed: int = 0) -> DesignResult:
    """Search the varied settings and stacks of *damper* whose PVP best matches *target* (see the module).

    Parameters
    ----------
    damper : DamperParams or str
        The starting damper, or the name or file of a damper set.
    target : Target, str or pathlib.Path
        The target PVP, or its CSV (:func:`load_target`).
    vary : list of str
        What to search: ``KEY`` (its schema bounds), ``KEY=LO:HI`` or ``stack.DIRECTION``.
    catalogue : str or pathlib.Path, optional
        The shim catalogue (None: the bundled one).
    overrides : dict, optional
        Overrides of the damper set's values when *damper* is a name (SI).
    amplitude : float, optional
        Amplitude of the sines [m] (None: half the stroke).
    max_shims : int
        Most shims in a stack.
    max_height : float
        Largest stack height [m].
    max_lift : float
        Largest valve lift [m].
    maxiter : int
        Generations of the differential evolution.
    popsize : int
        Population size factor of the differential evolution.
    workers : int
        Worker processes for the evaluations.
    seed : int
        Seed of the differential evolution.
    """
    from scipy.optimize import differential_evolution, minimize

    t0 = time.perf_counter()
    base: Any = damper if isinstance(damper, DamperParams) else load_damper(damper, overrides or {})
    tgt = target if isinstance(target, Target) else load_target(target)
    if amplitude is None and tgt.amplitude is not None:
        amplitude = min(tgt.amplitude, default_amplitude(base))     # the target's own, within this stroke
    amp = default_amplitude(base, amplitude)
    if not 0 < amp <= default_amplitude(base):
        raise DamperlabError(f"--amplitude {amp * 1e3:g} mm lies outside the stroke of {base.name}: give at most "
                             f"half the stroke, {default_amplitude(base) * 1e3:g} mm")
    f_max = min(1.0 / (MIN_STEPS_PER_PERIOD * DEFAULT_DT), 25.0)
    v_max = 2 * math.pi * f_max * amp
    if tgt.v.max() > v_max:
        raise DamperlabError(f"--target: speed {tgt.v.max():g} m/s lies beyond the speed range of {base.name} at "
                             f"amplitude {amp * 1e3:g} mm (at most {v_max:.3g} m/s, a {f_max:g} Hz sine)")
    if not vary:
        raise DamperlabError("--vary: name at least one setting or stack to search, e.g. --vary n_c")
    cat = load_catalogue(catalogue)
    knobs: list[Knob] = []
    spaces: list[StackSpace] = []
    for spec in vary:
        k = parse_design_vary(spec, base)
        if isinstance(k, Direction):
            if any(s.direction == k for s in spaces):
                raise DamperlabError(f"--vary stack.{k}: given twice")
            sp = stack_space(base, k, cat, max_shims)
            spaces.append(sp)
            knobs += sp.knobs()
        else:
            if any(q.name == k.name for q in knobs):
                raise DamperlabError(f"--vary {k.name}: given twice")
            knobs.append(k)
    prob = Problem(base, tuple(knobs), tuple(spaces), tgt, amp, cat, max_shims, max_height, max_lift)
    # the starting design, where it is of the searched form (else the search starts without it)
    encodable = all(sp.encode(_shims(base, sp.direction)) is not None for sp in spaces)
    x0 = [float(np.clip(_start_value(base, k, spaces), k.lo, k.hi)) for k in knobs] if encodable else None
    start_F = prob.simulate(base)[0]
    start_err = float(np.sqrt(np.mean((start_F - tgt.F) ** 2)) / tgt.force_range)
    bounds = [(k.lo, k.hi) for k in knobs]
    integ = np.array([k.integer for k in knobs])
    res = differential_evolution(prob, bounds, integrality=integ, maxiter=maxiter, popsize=popsize, seed=seed,
                                 polish=False, tol=1e-4, workers=workers,
                                 updating="deferred" if workers != 1 else "immediate", x0=x0, init="latinhypercube")
    best_x = np.array(res.x, dtype=float)
    nfev = int(res.nfev)
    cont = [i for i, k in enumerate(knobs) if not k.integer]
    if cont:
        def sub(xc: np.ndarray) -> float:
            x = best_x.copy()
            x[cont] = xc
            return prob(x)
        ref = minimize(sub, best_x[cont], method="Powell", bounds=[bounds[i] for i in cont],
                       options={"maxfev": 80, "xtol": 1e-4, "ftol": 1e-5})
        nfev += int(ref.nfev)
        if ref.fun < prob(best_x):
            best_x[cont] = ref.x
    # the top 5: the refined best, then the best distinct members of the final population
    cands = [best_x] + [np.array(p) for p in res.population[np.argsort(res.population_energies)]]
    seen: set[tuple] = set()
    designs = []
    for x in cands:
        key = tuple(np.round(x, 9))
        vals = prob.values(x)
        sig = tuple(sorted(vals.items()))
        if key in seen or sig in seen:
            continue
        seen.update({key, sig})
        ev = prob.evaluate(x)
        designs.append({"values": _public(prob, x), "error_rel": ev["error_rel"], "feasible": not ev["violations"],
                        "violations": ev["violations"], "_x": x, "_F": ev["F"]})
        if len(designs) >= 5:
            break
    designs.sort(key=lambda d: (not d["feasible"], d["error_rel"]))
    top = designs[0]
    best_params = prob.damper(top["_x"])
    _, stacks = prob.design(top["_x"])
    delta: dict[str, str] = {d: stack_delta(_shims(base, d), sh) for d, sh in stacks.items()}
    out = [{k: v for k, v in d.items() if not k.startswith("_")} for d in designs]
    return DesignResult(top["values"], float(top["error_rel"]), out, start_err, best_params, base, prob,
                        top["_F"], start_F, delta, nfev, time.perf_counter() - t0)


def _shims(params: Any, direction: Direction) -> list[tuple[float, float]]:
    st = params_stack(params, direction)
    return [] if st is None else [(s.radius * 2, s.thickness) for s in st.shims]


def _start_value(base: Any, k: Knob, spaces: list[StackSpace]) -> float:
    if not k.name.startswith("stack."):
        return float(getattr(base, k.name))
    direction = Direction(k.name.split(".")[1])
    sp = next(s for s in spaces if s.direction == direction)
    st = params_stack(base, direction)
    assert st is not None
    enc = sp.encode([(s.radius * 2, s.thickness) for s in st.shims])
    assert enc is not None
    return enc[k.name]


def _public(prob: Problem, x: np.ndarray) -> dict[str, Any]:
    """The varied values by key: numbers (ints for integer keys), stacks as lists of 'diameter x thickness' mm."""
    params, stacks = prob.design(x)
    keys = keys_of(prob.base)
    out: dict[str, Any] = {k: (int(v) if keys[k].integer else v) for k, v in params.items()}
    for d, sh in stacks.items():
        out[f"stack.{d}"] = [f"{dd * 1e3:g} x {t * 1e3:.2f}" for dd, t in sh]
    return out
