"""Test programmes (TOML): "the PVP of Section 5.2: 8 speeds, 30 cycles each, n_c 0..40 in 5 steps"."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..excitation import Excitation
from ..params.tomlfile import read_toml
from ..units import parse_quantity
from .dimensions import DamperDimensions, sine, triangle


@dataclasses.dataclass(frozen=True)
class ProgrammeRun:
    """One run of a programme: a needle setting and an excitation.

    Parameters
    ----------
    n_c : int, optional
        Bleed needle setting [clicks] (None: as set).
    excitation : damperlab.excitation.Excitation
        The trajectory.
    speed : float, optional
        Peak speed [m/s].
    """
    n_c: int | None
    excitation: Excitation
    speed: float | None


@dataclasses.dataclass(frozen=True)
class Programme:
    """A test programme such as "the PVP of Section 5.2: 8 speeds, 30 cycles each, n_c 0..40 in 5 steps".

    Parameters
    ----------
    name : str
        Name of the programme.
    kind : {"sine", "triangle"}
        Sines (a PVP) or triangle strokes (Section 5.2).
    speeds : tuple of float
        Peak speeds of the runs [m/s].
    amplitude : float
        Position amplitude [m].
    cycles : float
        Cycles per run.
    n_c : tuple of int or None
        Bleed needle settings [clicks] (None: as set).
    damper : str, optional
        The damper set the programme is for.
    note : str
        A note.
    dimensions : dict of str to float
        Damper dimensions given in the file (length_max, length_min, margin, preload) [m].
    source : pathlib.Path, optional
        The file it was read from.
    """
    name: str
    kind: str
    speeds: tuple[float, ...]
    amplitude: float
    cycles: float
    n_c: tuple[int | None, ...]
    damper: str | None
    note: str
    dimensions: dict[str, float]
    source: Path | None = None

    def runs(self, dims: DamperDimensions) -> list[ProgrammeRun]:
        """The runs of the programme: every speed at every needle setting, as sines or triangles within *dims*.

        Parameters
        ----------
        dims : DamperDimensions
            The installed damper's dimensions (they place the trajectories in the stroke).
        """
        out = []
        for nc in self.n_c:
            for v in self.speeds:
                exc: Excitation
                if self.kind == "sine":
                    exc = sine(v / (2 * math.pi * self.amplitude), self.amplitude, self.cycles, dims)
                else:
                    exc = triangle(v, self.amplitude, self.cycles, dims)
                out.append(ProgrammeRun(nc, exc, v))
        return out


def _quantity(value: Any, name: str, label: str, dimension: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise DamperlabError(f"{label}: {name} = {value!r} must be a number or a quantity such as '39 mm'")
    return parse_quantity(str(value), name=f"{label}: {name}", expected=dimension, default_unit=unit)


def load_programme(path: str | Path) -> Programme:
    """Read a programme TOML (see ``examples/programme-pvp-5.2.toml``).

    Parameters
    ----------
    path : str or pathlib.Path
        The programme TOML file; quantities may carry units (e.g. '39 mm', '0.2 m/s').
    """
    path = Path(path)
    label = str(path)
    if not path.is_file():
        raise DamperlabError(f"{label}: no such programme file")
    data = read_toml(path, label, "programme")
    prog = data.get("programme")
    if not isinstance(prog, dict):
        raise DamperlabError(f"{label}: needs a [programme] table (name, kind, speeds, amplitude, cycles, n_c)")
    known = {"name", "kind", "speeds", "amplitude", "cycles", "n_c", "damper", "note"}
    extra = sorted(set(prog) - known)
    if extra:
        raise DamperlabError(f"{label}: [programme] key {extra[0]!r} is unknown; known: {', '.join(sorted(known))}")
    kind = str(prog.get("kind", "sine"))
    if kind not in ("sine", "triangle"):
        raise DamperlabError(f"{label}: kind {kind!r} must be 'sine' (PVP) or 'triangle' (Section 5.2 strokes)")
    speeds_raw = prog.get("speeds")
    if not isinstance(speeds_raw, list) or not speeds_raw:
        raise DamperlabError(f"{label}: speeds must be a non-empty list of peak speeds, e.g. [0.05, 0.1, '0.2 m/s']")
    speeds = tuple(_quantity(v, "speeds", label, "velocity", "m/s") for v in speeds_raw)
    if any(not v > 0 for v in speeds):
        raise DamperlabError(f"{label}: every speed must be > 0")
    if "amplitude" not in prog:
        raise DamperlabError(f"{label}: amplitude is missing, e.g. amplitude = '39 mm'")
    amplitude = _quantity(prog["amplitude"], "amplitude", label, "length", "m")
    cycles = prog.get("cycles", 30)
    if isinstance(cycles, bool) or not isinstance(cycles, (int, float)) or not cycles > 0:
        raise DamperlabError(f"{label}: cycles = {cycles!r} must be a number > 0")
    nc_raw = prog.get("n_c", [None])
    if isinstance(nc_raw, dict):
        try:
            a, b, s = int(nc_raw["from"]), int(nc_raw["to"]), int(nc_raw.get("step", 1))
        except (KeyError, TypeError, ValueError):
            raise DamperlabError(f"{label}: n_c = {{from = 0, to = 40, step = 5}} needs whole numbers") from None
        if s <= 0 or b < a:
            raise DamperlabError(f"{label}: n_c from {a} to {b} in steps of {s}: needs to >= from and step > 0")
        nc: tuple[int | None, ...] = tuple(range(a, b + 1, s))
    elif isinstance(nc_raw, list) and all(isinstance(v, int) and not isinstance(v, bool) for v in nc_raw if v is not None):
        nc = tuple(nc_raw) or (None,)
    else:
        raise DamperlabError(f"{label}: n_c = {nc_raw!r} must be a list of clicks or {{from, to, step}}")
    dims: dict[str, float] = {}
    dtab = data.get("dimensions", {})
    if not isinstance(dtab, dict):
        raise DamperlabError(f"{label}: [dimensions] must be a table")
    for key in dtab:
        if key not in ("length_max", "length_min", "margin", "preload"):
            raise DamperlabError(f"{label}: [dimensions] key {key!r} is unknown; known: length_max, length_min, "
                                 "margin, preload")
        dims[key] = _quantity(dtab[key], key, label, "length", "m")
    return Programme(str(prog.get("name", path.stem)), kind, speeds, amplitude, float(cycles), nc,
                     None if prog.get("damper") is None else str(prog["damper"]), str(prog.get("note", "")),
                     dims, path)



__all__ = ["Programme", "ProgrammeRun", "load_programme"]
