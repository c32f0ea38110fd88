"""A production-test specification (issue 26): the test stroke, the velocity set, gas handling and a
tolerance band per target, read from a TOML file::

    [spec]
    name = "R1200GS rear, end of line"
    amplitude = "25 mm"        # test stroke (sine amplitude)
    gas = "subtract"           # or "include"
    cycles = 3                 # cycles averaged per velocity
    temperature_C = [20, 40]   # runs outside are refused, not judged (optional)
    repeats = "refuse"         # or "average": two runs of one part at one velocity
    velocity_tolerance = 0.05  # a run's peak velocity within 5 % of a target's velocity is matched to it
    [[target]]
    direction = "rebound"      # or "compression"
    v_mps = 0.262
    F_N = 1250
    tol_rel = 0.14             # or tol_N, or lo_N and hi_N

A band curve is the alternative to the targets one by one: the points of a PVP with a relative (or absolute)
band, judged at the velocities ``[spec] velocities`` (the curve interpolated linearly between its points)::

    [spec]
    velocities = [0.131, 0.262, 0.524, 1.047]
    [[band]]
    direction = "rebound"
    v_mps = [0.05, 0.1, 0.2, 0.5, 1.0, 1.2]
    F_N = [300, 600, 1000, 1600, 2300, 2500]
    tol_rel = 0.14

Forces are *resisting* forces: the force with which the damper opposes the stroke, positive in both directions
when it resists (the rebound force of the thesis' sign (4.5), the compression force with its sign turned). The
velocity is the peak rod speed |v| [m/s] of the sine. Every error names the spec key, e.g.
``spec.toml: target[2].tol_rel = -0.1 must be > 0``.
"""
from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import Direction
from ..errors import DamperlabError
from ..params.tomlfile import read_toml
from ..units import parse_quantity

#: the strokes a target judges, in the order a spec lists them (rebound first, as OEM specs do)
STROKES = (Direction.REBOUND, Direction.COMPRESSION)


class Gas(enum.StrEnum):
    """Whether the static gas force is subtracted from the runs before they are judged (Section 2.2.2)."""
    SUBTRACT = "subtract"
    INCLUDE = "include"


class Repeats(enum.StrEnum):
    """What two runs of one part at one target velocity mean: refused, or their forces averaged."""
    REFUSE = "refuse"
    AVERAGE = "average"


#: default relative window within which a run's peak velocity is matched to a target velocity
VELOCITY_TOLERANCE = 0.05
_SPEC_KEYS = {"name", "amplitude", "gas", "cycles", "temperature_C", "repeats", "velocity_tolerance", "velocities"}
_TARGET_KEYS = {"direction", "v_mps", "F_N", "tol_rel", "tol_N", "lo_N", "hi_N"}
_BAND_KEYS = {"direction", "v_mps", "F_N", "tol_rel", "tol_N"}


@dataclasses.dataclass(frozen=True)
class Target:
    """One judged point: the band lo_N <= F <= hi_N of the resisting force at peak speed v_mps.

    Parameters
    ----------
    direction : Direction
        The stroke.
    v_mps : float
        Peak rod speed of the test sine [m/s].
    F_N : float
        Nominal resisting force [N].
    lo_N : float
        Lower band edge [N].
    hi_N : float
        Upper band edge [N].
    key : str
        The spec key it comes from (``target[2]`` or ``band[0]``), for messages.
    tol_rel : float, optional
        The relative tolerance the band was given by (None: by tol_N or lo_N / hi_N).
    tol_N : float, optional
        The absolute tolerance the band was given by [N] (None: by tol_rel or lo_N / hi_N).
    """
    direction: Direction
    v_mps: float
    F_N: float
    lo_N: float
    hi_N: float
    key: str = ""
    tol_rel: float | None = None
    tol_N: float | None = None

    def band_text(self) -> str:
        """The band as the spec gives it: '+-14 %', '+-50 N' or '[lo, hi] N'."""
        if self.tol_rel is not None:
            return f"\u00b1{self.tol_rel * 100:.4g} %"
        if self.tol_N is not None:
            return f"\u00b1{self.tol_N:.4g} N"
        return f"[{self.lo_N:.4g}, {self.hi_N:.4g}] N"


@dataclasses.dataclass(frozen=True)
class Band:
    """A band curve of the spec (its points, for the band plot); the judged targets are made from it.

    Parameters
    ----------
    direction : Direction
        The stroke.
    v_mps : tuple of float
        Peak speeds of the curve's points [m/s], increasing.
    F_N : tuple of float
        Nominal resisting forces there [N].
    tol_rel : float, optional
        Relative half-width of the band.
    tol_N : float, optional
        Absolute half-width of the band [N].
    """
    direction: Direction
    v_mps: tuple[float, ...]
    F_N: tuple[float, ...]
    tol_rel: float | None = None
    tol_N: float | None = None

    def edges(self, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) of the band around nominal forces *F* [N].

        Parameters
        ----------
        F : numpy.ndarray
            Nominal resisting forces [N].
        """
        F = np.asarray(F, dtype=float)
        half = np.abs(F) * self.tol_rel if self.tol_rel is not None else np.full_like(F, float(self.tol_N or 0.0))
        return F - half, F + half


@dataclasses.dataclass(frozen=True)
class Spec:
    """A production-test specification (see the module docstring).

    Parameters
    ----------
    name : str
        Its name, printed on the report.
    amplitude_m : float
        Sine amplitude of the test stroke [m].
    gas : Gas
        Subtract the static gas force or include it.
    cycles : int
        Cycles averaged per run (the last complete ones, Section 3.4.2).
    targets : tuple of Target
        The judged points.
    temperature_C : tuple of float, optional
        (low, high) window of the run temperature [degC]; runs outside are refused.
    repeats : Repeats
        Two runs of one part at one velocity: refused, or averaged.
    velocity_tolerance : float
        Relative window matching a run's peak speed to a target speed.
    bands : tuple of Band
        The band curves the targets were made from (empty: targets one by one).
    source : str
        Where it was read from, for messages.
    """
    name: str
    amplitude_m: float
    gas: Gas
    cycles: int
    targets: tuple[Target, ...]
    temperature_C: tuple[float, float] | None = None
    repeats: Repeats = Repeats.REFUSE
    velocity_tolerance: float = VELOCITY_TOLERANCE
    bands: tuple[Band, ...] = ()
    source: str = "spec"

    @property
    def velocities(self) -> list[float]:
        """The spec's velocity set [m/s], increasing."""
        return sorted({t.v_mps for t in self.targets})

    def to_dict(self) -> dict[str, Any]:
        """The spec as plain data (the TOML's content, band curves kept as curves)."""
        spec: dict[str, Any] = {"name": self.name, "amplitude": f"{self.amplitude_m * 1e3:.9g} mm",
                                "gas": str(self.gas), "cycles": self.cycles, "repeats": str(self.repeats),
                                "velocity_tolerance": self.velocity_tolerance}
        if self.temperature_C is not None:
            spec["temperature_C"] = list(self.temperature_C)
        doc: dict[str, Any] = {"spec": spec}
        if self.bands:
            spec["velocities"] = self.velocities
            doc["band"] = [{"direction": str(b.direction), "v_mps": list(b.v_mps), "F_N": list(b.F_N),
                            **({"tol_rel": b.tol_rel} if b.tol_rel is not None else {"tol_N": b.tol_N})}
                           for b in self.bands]
        else:
            doc["target"] = [{"direction": str(t.direction), "v_mps": t.v_mps, "F_N": t.F_N,
                              **({"tol_rel": t.tol_rel} if t.tol_rel is not None else
                                 {"tol_N": t.tol_N} if t.tol_N is not None else {"lo_N": t.lo_N, "hi_N": t.hi_N})}
                             for t in self.targets]
        return doc

    @property
    def hash(self) -> str:
        """SHA-256 of the spec's content (:meth:`to_dict` as sorted JSON): the same spec gives the same hash,
        whatever its file's comments and layout."""
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()

    def to_toml(self) -> str:
        """The spec as TOML text that :func:`load_spec` reads back to an equal spec."""
        d = self.to_dict()
        lines = ["[spec]"] + [f"{k} = {_toml(v)}" for k, v in d["spec"].items()]
        for table in ("target", "band"):
            for row in d.get(table, []):
                lines += ["", f"[[{table}]]"] + [f"{k} = {_toml(v)}" for k, v in row.items()]
        return "\n".join(lines) + "\n"


def _toml(v: Any) -> str:
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    if isinstance(v, float):
        return repr(float(f"{v:.9g}"))
    return str(v)


def _number(src: str, key: str, v: Any, *, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise DamperlabError(f"{src}: {key} = {v!r} must be a number")
    f = float(v)
    if not math.isfinite(f):
        raise DamperlabError(f"{src}: {key} = {v!r} must be a finite number")
    if positive and not f > 0:
        raise DamperlabError(f"{src}: {key} = {v!r} must be > 0")
    return f


def _choice(src: str, key: str, v: Any, kind: type[enum.StrEnum], order: Any = None) -> Any:
    try:
        return kind(v)
    except ValueError:
        raise DamperlabError(f"{src}: {key} = {v!r} is not known; choose one of "
                             f"{', '.join(repr(str(m)) for m in (order or kind))}") from None


def _unknown(src: str, where: str, table: Mapping[str, Any], allowed: set[str]) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise DamperlabError(f"{src}: {where}.{extra[0]} is not a spec key; {where} takes "
                             f"{', '.join(sorted(allowed))}")


def _band_edges(src: str, key: str, row: Mapping[str, Any], F: float) -> tuple[float, float, float | None,
                                                                              float | None]:
    given = [k for k in ("tol_rel", "tol_N", "lo_N") if k in row]
    if "hi_N" in row and "lo_N" not in row:
        raise DamperlabError(f"{src}: {key}.hi_N needs {key}.lo_N beside it")
    if len(given) != 1:
        raise DamperlabError(f"{src}: {key} needs exactly one band: tol_rel, tol_N, or lo_N with hi_N "
                             f"(it gives {', '.join(given) or 'none'})")
    if "tol_rel" in row:
        tol = _number(src, f"{key}.tol_rel", row["tol_rel"], positive=True)
        return F - abs(F) * tol, F + abs(F) * tol, tol, None
    if "tol_N" in row:
        tol = _number(src, f"{key}.tol_N", row["tol_N"], positive=True)
        return F - tol, F + tol, None, tol
    if "hi_N" not in row:
        raise DamperlabError(f"{src}: {key}.lo_N needs {key}.hi_N beside it")
    lo = _number(src, f"{key}.lo_N", row["lo_N"])
    hi = _number(src, f"{key}.hi_N", row["hi_N"])
    if not hi > lo:
        raise DamperlabError(f"{src}: {key}.hi_N = {hi:g} must be above {key}.lo_N = {lo:g} (a band of zero or "
                             "negative width)")
    if not lo <= F <= hi:
        raise DamperlabError(f"{src}: {key}.F_N = {F:g} lies outside its band [{lo:g}, {hi:g}] N")
    return lo, hi, None, None


def _tables(src: str, name: str, rows: Any, allowed: Any) -> list[tuple[str, dict, Direction]]:
    """The ``[[name]]`` tables of a spec as (key, table, direction): an array of tables, each with only the
    *allowed* keys and its direction, v_mps and F_N."""
    if not isinstance(rows, list):
        raise DamperlabError(f"{src}: {name} must be an array of tables ([[{name}]])")
    out = []
    for i, row in enumerate(rows):
        key = f"{name}[{i}]"
        if not isinstance(row, dict):
            raise DamperlabError(f"{src}: {key} must be a table")
        _unknown(src, key, row, allowed)
        for k in ("direction", "v_mps", "F_N"):
            if k not in row:
                raise DamperlabError(f"{src}: {key}.{k} is missing")
        out.append((key, row, _choice(src, f"{key}.direction", row["direction"], Direction, STROKES)))
    return out


def _targets(src: str, rows: Any) -> list[Target]:
    out = []
    for key, row, d in _tables(src, "target", rows, _TARGET_KEYS):
        v = _number(src, f"{key}.v_mps", row["v_mps"], positive=True)
        F = _number(src, f"{key}.F_N", row["F_N"])
        lo, hi, tol_rel, tol_N = _band_edges(src, key, row, F)
        out.append(Target(d, v, F, lo, hi, key, tol_rel, tol_N))
    return out


def _bands(src: str, rows: Any, velocities: list[float]) -> tuple[list[Band], list[Target]]:
    bands, targets = [], []
    for key, row, d in _tables(src, "band", rows, _BAND_KEYS):
        vs, Fs = row["v_mps"], row["F_N"]
        if not isinstance(vs, list) or not isinstance(Fs, list) or len(vs) != len(Fs) or len(vs) < 2:
            raise DamperlabError(f"{src}: {key}.v_mps and {key}.F_N must be lists of equal length, at least 2 points")
        v = [_number(src, f"{key}.v_mps[{j}]", x, positive=True) for j, x in enumerate(vs)]
        F = [_number(src, f"{key}.F_N[{j}]", x) for j, x in enumerate(Fs)]
        if any(b <= a for a, b in zip(v, v[1:], strict=False)):
            raise DamperlabError(f"{src}: {key}.v_mps must increase from point to point")
        given = [k for k in ("tol_rel", "tol_N") if k in row]
        if len(given) != 1:
            raise DamperlabError(f"{src}: {key} needs exactly one of tol_rel or tol_N (it gives "
                                 f"{', '.join(given) or 'none'})")
        tol = _number(src, f"{key}.{given[0]}", row[given[0]], positive=True)
        band = Band(d, tuple(v), tuple(F), tol if given[0] == "tol_rel" else None, tol if given[0] == "tol_N" else None)
        bands.append(band)
        for j, vj in enumerate(velocities):
            if not v[0] <= vj <= v[-1]:
                raise DamperlabError(f"{src}: spec.velocities[{j}] = {vj:g} m/s lies outside {key}'s curve "
                                     f"({v[0]:g} to {v[-1]:g} m/s)")
            Fj = float(np.interp(vj, v, F))
            lo, hi = band.edges(np.array([Fj]))
            targets.append(Target(d, vj, Fj, float(lo[0]), float(hi[0]), key, band.tol_rel, band.tol_N))
    return bands, targets


def parse_spec(doc: Mapping[str, Any], source: str = "spec") -> Spec:
    """A :class:`Spec` from the parsed TOML *doc*; one line naming the key for anything wrong.

    Parameters
    ----------
    doc : mapping
        The TOML document (``tomllib.loads``).
    source : str
        Its file name, for messages.
    """
    src = source
    _unknown(src, "the file", doc, {"spec", "target", "band"})
    head = doc.get("spec")
    if not isinstance(head, dict):
        raise DamperlabError(f"{src}: the [spec] table is missing")
    _unknown(src, "spec", head, _SPEC_KEYS)
    for k in ("amplitude",):
        if k not in head:
            raise DamperlabError(f"{src}: spec.{k} is missing (the test stroke, e.g. amplitude = \"25 mm\")")
    name = str(head.get("name", Path(source).stem))
    amp_raw = head["amplitude"]
    amp = (_number(src, "spec.amplitude", amp_raw) if isinstance(amp_raw, (int, float)) and not isinstance(amp_raw, bool)
           else parse_quantity(str(amp_raw), name=f"{src}: spec.amplitude", expected="length", default_unit="m"))
    if not amp > 0:
        raise DamperlabError(f"{src}: spec.amplitude = {amp_raw!r} must be > 0")
    gas = _choice(src, "spec.gas", head.get("gas", "subtract"), Gas)
    repeats = _choice(src, "spec.repeats", head.get("repeats", "refuse"), Repeats)
    cycles_raw = head.get("cycles", 3)
    if isinstance(cycles_raw, bool) or not isinstance(cycles_raw, int) or cycles_raw < 1:
        raise DamperlabError(f"{src}: spec.cycles = {cycles_raw!r} must be a whole number >= 1")
    vtol = _number(src, "spec.velocity_tolerance", head.get("velocity_tolerance", VELOCITY_TOLERANCE), positive=True)
    if vtol >= 0.5:
        raise DamperlabError(f"{src}: spec.velocity_tolerance = {vtol:g} must be below 0.5 (a relative window)")
    temp = None
    if "temperature_C" in head:
        t = head["temperature_C"]
        if not isinstance(t, list) or len(t) != 2:
            raise DamperlabError(f"{src}: spec.temperature_C = {t!r} must be [low, high] in degC")
        lo, hi = (_number(src, f"spec.temperature_C[{j}]", x) for j, x in enumerate(t))
        if not hi > lo:
            raise DamperlabError(f"{src}: spec.temperature_C = {t!r}: high must be above low")
        temp = (lo, hi)
    has_t, has_b = "target" in doc, "band" in doc
    if has_t == has_b:
        raise DamperlabError(f"{src}: give the targets one by one ([[target]]) or band curves ([[band]]), "
                             + ("not both" if has_t else "none is given"))
    bands: list[Band] = []
    if has_t:
        if "velocities" in head:
            raise DamperlabError(f"{src}: spec.velocities goes with band curves ([[band]]); targets name their own")
        targets = _targets(src, doc["target"])
    else:
        vel = head.get("velocities")
        if not isinstance(vel, list) or not vel:
            raise DamperlabError(f"{src}: spec.velocities is missing: band curves are judged at these speeds")
        vels = [_number(src, f"spec.velocities[{j}]", x, positive=True) for j, x in enumerate(vel)]
        bands, targets = _bands(src, doc["band"], vels)
    if not targets:
        raise DamperlabError(f"{src}: the spec has no target")
    seen: dict[tuple[Direction, float], str] = {}
    for t in targets:
        where = (t.direction, t.v_mps)
        if where in seen:
            raise DamperlabError(f"{src}: {t.key} repeats {seen[where]}: {t.direction} at {t.v_mps:g} m/s is given "
                                 "twice")
        seen[where] = t.key
    vs = sorted({t.v_mps for t in targets})
    for a, b in zip(vs, vs[1:], strict=False):
        if b - a <= vtol * (a + b):
            raise DamperlabError(f"{src}: target velocities {a:g} and {b:g} m/s lie within spec.velocity_tolerance "
                                 f"= {vtol:g} of each other; a run could not be told to belong to one")
    return Spec(name, amp, gas, int(cycles_raw), tuple(targets), temp, repeats, vtol, tuple(bands), src)


def load_spec(path: str | Path) -> Spec:
    """Read a spec TOML file (see the module docstring).

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file.
    """
    p = Path(path)
    if not p.is_file():
        raise DamperlabError(f"spec {p}: no such file")
    doc = read_toml(p, str(p), "spec")
    return parse_spec(doc, str(p))


def spec_from_pvp(name: str, amplitude_m: float, pvp_points: Sequence[tuple[str, float, float]], *,
                  tol_rebound: float, tol_compression: float, gas: Gas = Gas.SUBTRACT, cycles: int = 3,
                  temperature_C: tuple[float, float] | None = None, velocities: Sequence[float] | None = None,
                  band: bool = False) -> Spec:
    """A spec from a design's PVP: *pvp_points* (direction, |v| [m/s], resisting force [N]).

    Without *band* each point becomes a target with its direction's relative tolerance; with *band* the points
    make one band curve per direction, judged at *velocities*.

    Parameters
    ----------
    name : str
        The spec's name.
    amplitude_m : float
        The test stroke's sine amplitude [m].
    pvp_points : sequence of (str, float, float)
        The PVP: direction, peak speed [m/s], resisting force [N].
    tol_rebound : float
        Relative tolerance of the rebound targets (> 0).
    tol_compression : float
        Relative tolerance of the compression targets (> 0).
    gas : Gas
        Gas handling of the spec.
    cycles : int
        Cycles averaged per run.
    temperature_C : (float, float), optional
        Temperature window [degC].
    velocities : sequence of float, optional
        The judged speeds of a band spec [m/s].
    band : bool
        Write band curves instead of targets.
    """
    tols = {Direction.REBOUND: tol_rebound, Direction.COMPRESSION: tol_compression}
    for d, tol in tols.items():
        if not (math.isfinite(tol) and tol > 0):
            raise DamperlabError(f"--tol-{d} {tol:g} must be > 0 (a relative tolerance, e.g. 0.14)")
    head: dict[str, Any] = {"name": name, "amplitude": amplitude_m, "gas": str(gas), "cycles": cycles}
    if temperature_C is not None:
        head["temperature_C"] = list(temperature_C)
    doc: dict[str, Any] = {"spec": head}
    if band:
        head["velocities"] = list(velocities or [])
        doc["band"] = []
        for d in STROKES:
            pts = sorted((v, F) for dd, v, F in pvp_points if dd == d)
            doc["band"].append({"direction": str(d), "v_mps": [float(f"{v:.6g}") for v, _ in pts],
                                "F_N": [float(f"{F:.6g}") for _, F in pts], "tol_rel": tols[d]})
    else:
        doc["target"] = [{"direction": str(d), "v_mps": float(f"{v:.6g}"), "F_N": float(f"{F:.6g}"),
                          "tol_rel": tols[Direction(d)]} for d, v, F in pvp_points]
    return parse_spec(doc, name)
