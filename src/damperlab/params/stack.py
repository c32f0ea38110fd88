"""The shim stack as data (Appendix B, Fig. B.1): :class:`Shim`, :class:`Stack`, and the stacks of a set.

A :class:`Stack` is the validated composition of a shim stack in SI units, read from a stack file or a
set's ``[stack.compression]`` / ``[stack.rebound]`` table (:mod:`damperlab.params.stackfile` converts the
TOML); what the stack does under pressure (the plate solutions, k_s of (B.6)) is physics
(:mod:`damperlab.physics.plate`, :mod:`damperlab.physics.shimstack`).

Indexing: a :class:`Stack` lists its shims in file order, the first lying on the piston. The thesis numbers
them the other way round (shim k on the piston, shim 1 farthest from it); messages name both.

The stacks of a set are built once per content (:func:`params_stack`, :func:`face_shim_radius`: one cache,
:data:`STACK_CACHE`, cleared by :func:`damperlab.caches.clear_caches`).

The stiffness k_s a set's stack gives is computed by the plate mechanics, which lie above this layer: the
physics registers its solver with :func:`register_stiffness` when imported (every model imports it). A set
holds None in ``values`` for a stack's k_s, whatever was imported when it was loaded; its attribute
(``params.k_s_c``) and ``to_dict()`` ask the solver (:func:`stack_stiffness_of`) when read.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..caches import register
from ..conventions import Direction
from ..errors import DamperlabError
from .stackfile import (
    SPRING_STEEL_E,
    SPRING_STEEL_NU,
    SPRING_STEEL_YIELD,
    content_cached,
    find_stack_file,
    read_stack_file,
    read_stack_mapping,
)

#: contact models of a stack: the physical default and the thesis' line contacts of Appendix B
CONTACT_MODELS = ("distributed", "line")


@dataclasses.dataclass(frozen=True)
class Shim:
    """One shim: outer radius and thickness in m.

    Parameters
    ----------
    radius : float
        Outer radius [m].
    thickness : float
        Thickness [m].
    """
    radius: float
    thickness: float


#: a shim thicker than this fraction of its radius is not a thin plate (Appendix B): refused
MAX_THICKNESS_FRACTION = 0.1
#: the bottom shim may reach at most this multiple of the seat radius r_p (beyond, it overhangs the piston)
MAX_OVERHANG = 3.0


@dataclasses.dataclass(frozen=True)
class Stack:
    """A shim stack (Fig. B.1), SI units; ``shims[0]`` lies on the piston (thesis shim k).

    clamp_radius is b, seat_radius is r_p (the pressure acts from r_p to the
    bottom shim's radius r_k); E and nu default to spring steel.

    Parameters
    ----------
    clamp_radius : float
        Clamp radius b [m].
    seat_radius : float
        Seat radius r_p [m]: the pressure acts from r_p to the bottom shim's radius r_k.
    shims : tuple of Shim
        The shims, file order (``shims[0]`` lies on the piston, thesis shim k).
    E : float
        Young's modulus [Pa] (default spring steel).
    nu : float
        Poisson's ratio (dimensionless).
    sigma_yield : float
        Yield strength of the shims' steel [Pa] (default: the lower end for hardened carbon spring steel): the
        stress the clamp bending stress is judged against (ShimStressWarning); it changes no mechanics.
    preload : float
        Dish height of the seat at r_k [m]: the stack is pre-bent by it.
    stop : float, optional
        Lift stop [m] (None: none).
    contact : {"distributed", "line"}
        "distributed": unilateral contact at many radii (:mod:`damperlab.physics.shimstack_contact`); "line":
        Appendix B's line contacts (B.1) at the smaller shim's rim.
    label : str
        Name of the stack, for messages.
    description : str
        Description of the stack.
    sources : mapping of str to str
        Where values came from, by key.
    """
    clamp_radius: float
    seat_radius: float
    shims: tuple[Shim, ...]
    E: float = SPRING_STEEL_E
    nu: float = SPRING_STEEL_NU
    preload: float = 0.0                 #: dish height of the seat at r_k (m): the stack is pre-bent by it
    stop: float | None = None            #: lift stop (m), None = none
    #: "distributed": unilateral contact at many radii, shims never pass through each other, crossovers give
    #: a knee (physics.shimstack_contact); "line": Appendix B's line contacts (B.1) at the smaller shim's rim
    contact: str = "distributed"
    sigma_yield: float = dataclasses.field(default=SPRING_STEEL_YIELD, compare=False)   #: judges, moves nothing
    label: str = dataclasses.field(default="stack", compare=False)
    description: str = dataclasses.field(default="", compare=False)
    sources: Mapping[str, str] = dataclasses.field(default_factory=dict, compare=False, hash=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "shims", tuple(Shim(float(s.radius), float(s.thickness)) if isinstance(s, Shim)
                                                else Shim(float(s[0]), float(s[1])) for s in self.shims))
        lab, b, rp = self.label, self.clamp_radius, self.seat_radius
        for name, v in (("clamp_radius", b), ("seat_radius", rp), ("E", self.E), ("nu", self.nu),
                        ("sigma_yield", self.sigma_yield)):
            if not math.isfinite(v):
                raise DamperlabError(f"stack {lab}: {name} = {v} is not a finite number")
        if self.sigma_yield <= 0.0:
            raise DamperlabError(f"stack {lab}: sigma_yield = {self.sigma_yield:g} Pa must be > 0")
        if b <= 0.0:
            raise DamperlabError(f"stack {lab}: clamp_radius b = {b:g} m must be > 0")
        if self.E <= 0.0:
            raise DamperlabError(f"stack {lab}: E = {self.E:g} Pa must be > 0")
        if not 0.0 <= self.nu < 0.5:
            raise DamperlabError(f"stack {lab}: nu = {self.nu:g} must lie in [0, 0.5)")
        if self.contact not in CONTACT_MODELS:
            raise DamperlabError(f"stack {lab}: contact = {self.contact!r} is unknown; use one of "
                                 f"{', '.join(CONTACT_MODELS)}")
        k = len(self.shims)
        if k == 0:
            raise DamperlabError(f"stack {lab}: the stack is empty; give at least one [[shim]] with radius and thickness")
        for j, s in enumerate(self.shims):
            name = shim_name(j, k)
            if not (math.isfinite(s.thickness) and s.thickness > 0.0):
                raise DamperlabError(f"stack {lab}: {name}: thickness = {s.thickness:g} m must be > 0")
            if not (math.isfinite(s.radius) and s.radius > b):
                raise DamperlabError(f"stack {lab}: {name}: radius = {s.radius * 1e3:g} mm must exceed "
                                     f"the clamp radius b = {b * 1e3:g} mm")
        for j, s in enumerate(self.shims):
            if s.thickness > MAX_THICKNESS_FRACTION * s.radius:
                raise DamperlabError(f"stack {lab}: {shim_name(j, k)}: thickness {s.thickness * 1e3:g} mm is more than "
                                     f"{MAX_THICKNESS_FRACTION:g} of its radius {s.radius * 1e3:g} mm; the thin-plate "
                                     "theory of Appendix B holds for thin shims only")
        rk = self.shims[0].radius
        if not b < rp < rk:
            raise DamperlabError(f"stack {lab}: seat_radius r_p = {rp * 1e3:g} mm must lie between the clamp "
                                 f"radius b = {b * 1e3:g} mm and the bottom shim's radius r_k = {rk * 1e3:g} mm "
                                 f"({shim_name(0, k)})")
        if rk > MAX_OVERHANG * rp:
            raise DamperlabError(f"stack {lab}: the bottom shim's radius r_k = {rk * 1e3:g} mm is more than "
                                 f"{MAX_OVERHANG:g} x the seat radius r_p = {rp * 1e3:g} mm; a shim reaching that "
                                 "far beyond its seat does not rest on the piston's ports (Fig. B.1)")

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any], label: str = "stack",
                     base_dir: str | Path | None = None) -> Stack:
        """Build from a stack file's top level or a damper's ``[stack.compression]`` table content.

        Parameters
        ----------
        d : mapping
            The table as a stack file holds it (clamp and seat radii, [[shim]] entries), or a
            ``file = "..."`` reference alone.
        label : str
            Name of the stack, for messages.
        base_dir : str or pathlib.Path, optional
            The folder a ``file`` reference is relative to.
        """
        return cls._from_values(read_stack_mapping(d, label, base_dir), label)

    @classmethod
    def _from_values(cls, v: Mapping[str, Any], label: str) -> Stack:
        return cls(clamp_radius=v["clamp_radius"], seat_radius=v["seat_radius"], E=v["E"], nu=v["nu"],
                   sigma_yield=v.get("sigma_yield", SPRING_STEEL_YIELD),
                   shims=tuple(Shim(r, t) for r, t in v["shims"]), preload=v.get("preload", 0.0),
                   stop=v.get("stop"), contact=v.get("contact", "distributed"), label=label,
                   description=v["description"], sources={"stack": v["source"], **v["sources"]})

    @classmethod
    def from_file(cls, path: str | Path) -> Stack:
        """Read a stack TOML file (a path, or the name of a bundled stack such as ``tfx-baseline-rebound``).

        Parameters
        ----------
        path : str or pathlib.Path
            A stack TOML file, or the name of a bundled stack.
        """
        p = find_stack_file(path)
        chain = (str(Path(str(p)).resolve()),) if isinstance(p, Path) else ()
        v = read_stack_mapping(read_stack_file(p, str(path)), Path(str(p)).stem, Path(str(p)).parent, _chain=chain)
        return cls._from_values(v, Path(str(p)).stem)

    @property
    def k(self) -> int:
        """Number of shims."""
        return len(self.shims)

    def rigidities(self) -> np.ndarray:
        """Flexural rigidity D_i = E t_i^3 / (12 (1 - nu^2)) of every shim (file order), N m."""
        t = np.array([s.thickness for s in self.shims])
        return self.E * t ** 3 / (12.0 * (1.0 - self.nu ** 2))

    def with_shims(self, shims: Sequence[Shim | tuple[float, float]]) -> Stack:
        """A validated copy with other shims (file order).

        Parameters
        ----------
        shims : sequence of Shim or (float, float)
            The new shims, file order: (radius [m], thickness [m]).
        """
        return dataclasses.replace(self, shims=tuple(shims))  # type: ignore[arg-type]  # __post_init__ makes Shims

    def to_dict(self) -> dict[str, Any]:
        """Plain-data description (SI), shims in file order."""
        return {"label": self.label, "clamp_radius_m": self.clamp_radius, "seat_radius_m": self.seat_radius,
                "E_Pa": self.E, "nu": self.nu, "sigma_yield_Pa": self.sigma_yield, "sources": dict(self.sources),
                "shims": [{"file_index": j + 1, "thesis_index": self.k - j, "radius_m": s.radius,
                           "thickness_m": s.thickness} for j, s in enumerate(self.shims)]}


def shim_name(j: int, k: int) -> str:
    """How messages name the shim at 0-based file position *j* of *k*.

    Parameters
    ----------
    j : int
        0-based file position of the shim.
    k : int
        Number of shims in the stack.
    """
    return f"shim {j + 1} in file order (thesis shim {k - j} of {k}, counted from the top)"


def direction_name(direction: Direction | str) -> Direction:
    """The :class:`~damperlab.conventions.Direction` that *direction* names (``"c"`` and ``"r"`` accepted).

    Parameters
    ----------
    direction : Direction or str
        ``"compression"``, ``"rebound"``, ``"c"`` or ``"r"``.
    """
    d = {"c": "compression", "r": "rebound"}.get(direction, direction)
    if d not in tuple(Direction):
        raise DamperlabError(f"direction {direction!r} is unknown; use compression or rebound")
    return Direction(d)


# --------------------------------------------------------------------------------------------------
# The stacks of a parameter set, built once per content

#: the stacks (and face-shim radii) built from sets' stack tables, by content (params.stackfile.content_cached)
STACK_CACHE: dict = {}
register("damperlab.params.stack", STACK_CACHE.clear)


def _content_key(kind: str, table: Any, label: str) -> tuple[str, str, str, str] | None:
    try:
        return (kind, json.dumps(table, sort_keys=True), label, os.getcwd())
    except (TypeError, ValueError):             # not plain data: built each time
        return None


def params_stack(params: Any, direction: Direction | str) -> Stack | None:
    """The stack a parameter set gives for *direction* (None when it gives k_s directly).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    direction : {"compression", "rebound"}
        The valve.
    """
    d = direction_name(direction)
    raw = (params.stacks or {}).get(d)
    if raw is None:
        return None
    label = f"{params.name} [stack.{d}]"
    key = _content_key("stack", raw, label)
    if key is None:
        return Stack.from_mapping(raw, label=label)
    return content_cached(STACK_CACHE, key, lambda: Stack.from_mapping(raw, label=label))


def face_shim_radius(table: Mapping[str, Any], label: str) -> float | None:
    """The radius r_k [m] of a stack table's face shim, the first ``[[shim]]``, which lies on the piston and is
    the valve of (4.40) (its diameter is the set's D_v); None for a table without shims (refused by the Stack).

    Parameters
    ----------
    table : Mapping
        A stack table as in a set's ``[stack.*]`` (inline, or ``file = "..."``).
    label : str
        How messages name the stack.
    """
    def build() -> float | None:
        shims = read_stack_mapping(table, label)["shims"]
        return float(shims[0][0]) if shims else None
    key = _content_key("face", table, label)
    return build() if key is None else content_cached(STACK_CACHE, key, build)


def stack_table(stack: Stack) -> dict[str, Any]:
    """A :class:`Stack` as a stack table in SI (``[stack.*]``, a stack file).

    Parameters
    ----------
    stack : Stack
        The shim stack.
    """
    table: dict[str, Any] = {"clamp_radius": stack.clamp_radius, "seat_radius": stack.seat_radius,
                             "E": stack.E, "nu": stack.nu,
                             "shim": [{"radius": s.radius, "thickness": s.thickness} for s in stack.shims]}
    for key in ("preload", "stop"):
        value = getattr(stack, key, None)
        if value:
            table[key] = value
    if stack.sigma_yield != SPRING_STEEL_YIELD:
        table["sigma_yield"] = stack.sigma_yield
    if getattr(stack, "description", ""):
        table["description"] = str(stack.description)
    return table


# --------------------------------------------------------------------------------------------------
# The stiffness of a set's stack: computed by the physics, which registers its solver here

#: ``solver(params, direction) -> k_s [N/m]`` of the set's *direction* stack (B.6), registered by the physics
_SOLVERS: list[Callable[[Any, str], float]] = []


def register_stiffness(solver: Callable[[Any, str], float]) -> None:
    """Make *solver* the function that gives a set's stack stiffness k_s (done by :mod:`damperlab.physics.shimstack`).

    Parameters
    ----------
    solver : callable
        ``solver(params, direction)``: k_s [N/m] of the *direction* stack of *params* with the set's port area.
    """
    _SOLVERS[:] = [solver]


def stack_stiffness_of(params: Any, direction: Direction | str) -> float | None:
    """k_s [N/m] of the set's *direction* stack by the registered solver; None while no solver is registered
    (the plate mechanics, :mod:`damperlab.physics.shimstack`, not imported).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    direction : {"compression", "rebound"}
        The valve.
    """
    return _SOLVERS[0](params, direction) if _SOLVERS else None


__all__ = ["Shim", "Stack", "CONTACT_MODELS", "MAX_THICKNESS_FRACTION", "MAX_OVERHANG", "shim_name",
           "direction_name", "STACK_CACHE", "params_stack", "face_shim_radius", "stack_table", "register_stiffness",
           "stack_stiffness_of"]
