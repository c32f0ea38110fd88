"""Shim stacks: from the stack composition to the valve stiffness k_s and lift (Appendix B).

The model is Talbott & Starkey's superposition as summarised in Appendix B:

* every shim is an annular Kirchhoff plate of thickness t_i and outer radius
  r_i, clamped at the clamp radius b and free at r_i, with flexural rigidity
  D_i = E t_i^3 / (12 (1 - nu^2));
* consecutive shims touch in a line at the outer radius of the smaller one
  and pass a ring force R there; (B.1): both shims deflect alike at that
  radius;
* the bottom shim (on the piston; thesis shim k) carries the pressure
  difference dp, uniform from the seat radius r_p to its outer radius r_k;
* (B.2)-(B.5) become one linear system of 3(k-2)+4 = 3k-2 equations in the
  k tip deflections y, the k-1 contact deflections z and the k-1 contact
  forces R, solved here for any k and any radii;
* (B.6): the bottom-shim tip deflection is linear in dp, y = dp a_v / k_s.

The plate solutions are the exact axisymmetric Kirchhoff solutions (they
are what Young & Budynas tabulate as cases 1L and 2L of Table 11.2, the
source the thesis cites): because the outer edge is free, the shear force is
statically known, 2 pi r V(r) = load outside r, so on every piece between
load discontinuities

    w(r) = C1 + C2 r^2 + C3 ln r - F/(8 pi D) r^2 (ln r - 1) - B r^4/(64 pi D)

for a load outside r of F + B r^2; the constants follow from w = w' = 0 at
b, continuity of w, w', w'' at each load radius and zero radial moment at the
free edge. See :func:`annular_plate_deflection`.

Indexing: a :class:`Stack` lists its shims in file order, the first lying on
the piston. The thesis numbers them the other way round (shim k on the
piston, shim 1 farthest from it); messages name both.

Linear theory holds for tip lifts up to about one shim thickness (Appendix B,
Section 7.2); :func:`lift_exceedance` and :func:`check_lift` find where a
simulation leaves that range, and :mod:`damperlab.physics.shimstack_large`
estimates how wrong the linear theory is there (von Karman plate).
"""
from __future__ import annotations

import dataclasses
import functools
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError, ShimContactWarning, ShimLiftWarning, warn_all
from ..params.stackfile import (
    SPRING_STEEL_E,
    SPRING_STEEL_NU,
    content_cached,
    find_stack_file,
    read_stack_mapping,
    read_toml,
)
from ..results import Result

DIRECTIONS = ("compression", "rebound")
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
    label: str = dataclasses.field(default="stack", compare=False)
    description: str = dataclasses.field(default="", compare=False)
    sources: Mapping[str, str] = dataclasses.field(default_factory=dict, compare=False, hash=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "shims", tuple(Shim(float(s.radius), float(s.thickness)) if isinstance(s, Shim)
                                                else Shim(float(s[0]), float(s[1])) for s in self.shims))
        lab, b, rp = self.label, self.clamp_radius, self.seat_radius
        for name, v in (("clamp_radius", b), ("seat_radius", rp), ("E", self.E), ("nu", self.nu)):
            if not math.isfinite(v):
                raise DamperlabError(f"stack {lab}: {name} = {v} is not a finite number")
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
        v = read_stack_mapping(read_toml(p, str(path)), Path(str(p)).stem, Path(str(p)).parent, _chain=chain)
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
                "E_Pa": self.E, "nu": self.nu, "sources": dict(self.sources),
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


# --------------------------------------------------------------------------------------------------
# Plate solutions: annular plate clamped at b, free at a (exact axisymmetric Kirchhoff theory)
# --------------------------------------------------------------------------------------------------

def _plate_constants(beta: float, nu: float, breaks: Sequence[float],
                     loads: Sequence[tuple[float, float]]) -> np.ndarray:
    """Constants (C1, C2, C3) of each piece of the dimensionless plate rho in [beta, 1].

    Piece i spans breaks[i]..breaks[i+1] and carries the load outside rho
    F(rho) = A_i + B_i rho^2 (loads[i] = (A_i, B_i)); the equation is
    d/drho lap(w) = -F / (2 pi rho).
    """
    n = len(loads)
    M = np.zeros((3 * n, 3 * n))
    rhs = np.zeros(3 * n)

    def rows(x: float, i: int) -> tuple[np.ndarray, np.ndarray]:
        # value, first and second derivative of [1, rho^2, ln rho] and of the particular part
        basis = np.array([[1.0, x * x, math.log(x)], [0.0, 2.0 * x, 1.0 / x], [0.0, 2.0, -1.0 / (x * x)]])
        return basis, _particular(np.array([x]), *loads[i])[:, 0]

    B0, P0 = rows(beta, 0)                      # clamped edge: w = w' = 0
    M[0, 0:3], rhs[0] = B0[0], -P0[0]
    M[1, 0:3], rhs[1] = B0[1], -P0[1]
    row = 2
    for i in range(1, n):                       # continuity of w, w', w'' at each load radius
        Bl, Pl = rows(breaks[i], i - 1)
        Br, Pr = rows(breaks[i], i)
        for d in range(3):
            M[row, 3 * (i - 1):3 * i] = Bl[d]
            M[row, 3 * i:3 * i + 3] = -Br[d]
            rhs[row] = Pr[d] - Pl[d]
            row += 1
    Bn, Pn = rows(1.0, n - 1)                   # free edge: M_r ~ w'' + nu w'/rho = 0
    M[row, 3 * (n - 1):] = Bn[2] + nu * Bn[1]
    rhs[row] = -(Pn[2] + nu * Pn[1])
    return np.linalg.solve(M, rhs).reshape(n, 3)


def _particular(x: np.ndarray, A: float, B: float) -> np.ndarray:
    """Particular solution of d/drho lap(w) = -(A + B rho^2)/(2 pi rho) and its two derivatives."""
    lx = np.log(x)
    w = -A / (8 * math.pi) * x * x * (lx - 1.0) - B * x ** 4 / (64 * math.pi)
    w1 = -A / (8 * math.pi) * x * (2.0 * lx - 1.0) - B * x ** 3 / (16 * math.pi)
    w2 = -A / (8 * math.pi) * (2.0 * lx + 1.0) - 3.0 * B * x * x / (16 * math.pi)
    return np.array([w, w1, w2])


def annular_plate_deflection(r: float | np.ndarray, b: float, a: float, D: float, nu: float, *,
                             ring_radius: float | None = None,
                             pressure_from: float | None = None) -> np.ndarray:
    """Deflection w(r) of an annular plate clamped at b, free at a, under a unit load.

    Exactly one load: ``ring_radius=r0`` is a ring line load of 1 N in total
    at r0 in (b, a] (Young & Budynas Table 11.2 case 1L); ``pressure_from=r0``
    is a uniform pressure of 1 Pa on r0..a (case 2L, the bottom shim of (B.4)).
    w is positive in the load's direction; r may be an array within [b, a].

    Parameters
    ----------
    r : float or numpy.ndarray
        Radii within [b, a] [m].
    b : float
        Clamp (inner) radius [m].
    a : float
        Outer (free) radius [m].
    D : float
        Flexural rigidity E t^3 / (12 (1 - nu^2)) [N*m].
    nu : float
        Poisson's ratio (dimensionless).
    ring_radius : float, optional
        Radius of a ring line load of 1 N in total [m].
    pressure_from : float, optional
        Inner radius of a uniform pressure of 1 Pa on r0..a [m].

    Returns
    -------
    numpy.ndarray
        Deflection w(r) [m] under the unit load (positive in its direction).
    """
    if (ring_radius is None) == (pressure_from is None):
        raise ValueError("give exactly one of ring_radius and pressure_from")
    beta = b / a
    rho = np.clip(np.asarray(r, dtype=float) / a, beta, 1.0)
    if ring_radius is not None:
        r0 = ring_radius / a
        breaks, loads, scale = ([beta, 1.0], [(1.0, 0.0)], a * a / D) if r0 >= 1.0 - 1e-12 else \
            ([beta, r0, 1.0], [(1.0, 0.0), (0.0, 0.0)], a * a / D)
    else:
        assert pressure_from is not None
        r0 = pressure_from / a
        breaks, loads, scale = [beta, r0, 1.0], [(math.pi * (1.0 - r0 * r0), 0.0), (math.pi, -math.pi)], a ** 4 / D
    C = _plate_constants(beta, nu, breaks, loads)
    piece = np.clip(np.searchsorted(np.asarray(breaks), rho, side="right") - 1, 0, len(loads) - 1)
    w = np.zeros_like(rho)
    for i, (A, B) in enumerate(loads):
        m = piece == i
        x = rho[m]
        w[m] = C[i, 0] + C[i, 1] * x * x + C[i, 2] * np.log(x) + _particular(x, A, B)[0]
    return w * scale


# --------------------------------------------------------------------------------------------------
# The stack: (B.1)-(B.5)
# --------------------------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class StackSolution(Result):
    """The deformed stack for one dp (file order: index 0 lies on the piston).

    tip_deflections[j] is y of shim j at its own outer radius; contact_forces[j]
    (N, compressive > 0) and contact_radii[j] belong to the line contact
    between shim j and shim j+1 above it; shapes[j] = (r, w) the mid-plane
    deflection of shim j from b to r_j. overlaps[j] is the largest amount by
    which shim j bends up into shim j+1 inside their contact radius: the line
    contacts of Appendix B let the pressure-loaded bottom shim bulge into the
    one above; a real stack would touch there as well (it is reported, not
    corrected, to stay with the thesis' model).

    Parameters
    ----------
    stack : Stack
        The stack solved.
    dp : float
        Pressure difference on the bottom shim [Pa].
    tip_deflections : numpy.ndarray
        Lift y of each shim at its own outer radius [m], file order.
    contact_forces : numpy.ndarray
        Force of the line contact between shim j and shim j+1 [N], compressive > 0.
    contact_radii : numpy.ndarray
        Radius of that contact [m].
    contact_deflections : numpy.ndarray
        Deflection of both shims at that contact [m].
    shapes : tuple of (numpy.ndarray, numpy.ndarray)
        (r [m], w [m]): the mid-plane deflection of each shim from b to its radius.
    overlaps : numpy.ndarray
        Largest amount by which shim j bends up into shim j+1 inside their contact radius [m].
    warnings : tuple of str
        Warnings of the solution.
    """
    stack: Stack
    dp: float
    tip_deflections: np.ndarray
    contact_forces: np.ndarray
    contact_radii: np.ndarray
    contact_deflections: np.ndarray
    shapes: tuple[tuple[np.ndarray, np.ndarray], ...]
    overlaps: np.ndarray
    warnings: tuple[str, ...] = ()

    @property
    def tip_deflection(self) -> float:
        """y of the bottom shim (on the piston): the valve lift of (4.40), (B.6)."""
        return float(self.tip_deflections[0])

    @property
    def pressure_force(self) -> float:
        """Resultant of dp over the seat annulus r_p..r_k, N."""
        rk = self.stack.shims[0].radius
        return self.dp * math.pi * (rk ** 2 - self.stack.seat_radius ** 2)

    def stiffness(self, port_area: float) -> float:
        """k_s = dp a_v / y (B.6), N/m.

        Parameters
        ----------
        port_area : float
            Summed port area a_v of (4.41) [m^2].
        """
        return self.dp * port_area / self.tip_deflection

    def lift_ratio(self) -> float:
        """Bottom-shim tip lift over its thickness (linear theory: about <= 1, Section 7.2)."""
        return self.tip_deflection / self.stack.shims[0].thickness

    report_title = "shim stack solution (Appendix B)"

    def table(self) -> dict[str, Any]:
        """One row per shim in file order (index 1 on the piston): the rows of ``shims`` in :meth:`to_dict`
        (``damperlab shimstack --json``); the bottom shim has no contact below it (NaN)."""
        rows = self.to_dict()["shims"]
        keys = list(dict.fromkeys(k for r in rows for k in r))
        return {k: [r.get(k, math.nan) for r in rows] for k in keys}

    def to_dict(self, port_area: float | None = None) -> dict[str, Any]:
        """JSON-ready results, what ``damperlab shimstack --json`` prints (with its ``source``); stiffness only when
        the port area a_v is known.

        Parameters
        ----------
        port_area : float, optional
            Summed port area a_v [m^2]; given, the stiffness [N/m] is included.
        """
        st, k = self.stack, self.stack.k
        shims = []
        for j, s in enumerate(st.shims):
            row: dict[str, Any] = {"file_index": j + 1, "thesis_index": k - j, "radius_m": s.radius,
                                   "thickness_m": s.thickness, "tip_deflection_m": float(self.tip_deflections[j])}
            if j > 0:         # the shim on the piston has no shim below it: the pressure acts on it instead
                row.update(contact_force_below_N=float(self.contact_forces[j - 1]),
                           contact_radius_below_m=float(self.contact_radii[j - 1]))
            shims.append(row)
        out: dict[str, Any] = {
            "stack": st.label, "dp_Pa": self.dp, "clamp_radius_m": st.clamp_radius,
            "seat_radius_m": st.seat_radius, "E_Pa": st.E, "nu": st.nu, "k": k,
            "material_source": st.sources.get("E", ""),
            "tip_deflection_m": self.tip_deflection,
            "tip_deflections_m": [float(v) for v in self.tip_deflections],
            "contact_forces_N": [float(v) for v in self.contact_forces],
            "pressure_force_N": self.pressure_force,
            "lift_over_thickness": self.lift_ratio(),
            "max_interpenetration_m": float(self.overlaps.max()) if self.overlaps.size else 0.0,
            "shims": shims, "warnings": list(self.warnings),
            "order": "file order: index 1 lies on the piston (thesis shim k)",
        }
        if port_area is not None:
            out["port_area_m2"] = port_area
            out["stiffness_npm"] = self.stiffness(port_area)
        return out

    def plot(self, fig: Any = None, *, title: str | None = None) -> Any:
        """The deformed mid-planes like Fig. B.2 and w(r) of every shim; returns the Figure and writes nothing
        (:func:`damperlab.plotting.plot_stack`).

        Parameters
        ----------
        fig : Figure, optional
            Figure to draw into (None: a new one).
        title : str, optional
            Title of the figure.
        """
        from ..plotting import plot_stack
        return plot_stack(self, fig, title=title)


def solve_stack(stack: Stack, dp: float, *, points: int = 81) -> StackSolution:
    """Solve (B.1)-(B.5) for the pressure difference *dp* (Pa) on the bottom shim.

    Unknowns, 3k-2 = 3(k-2)+4 of them: contact forces R_j (between shim j
    and j+1, file order), tip deflections y_j and contact deflections z_j.
    Equations: y_j and the deflection of shim j at each of its contact
    radii written as the superposition of its loads ((B.2)-(B.5)), with
    (B.1) as the statement that both shims at a contact deflect by z_j.

    Parameters
    ----------
    stack : Stack
        The shim stack.
    dp : float
        Pressure difference on the bottom shim [Pa].
    points : int
        Radii per shim of the deflected shapes.
    """
    if not math.isfinite(dp):
        raise DamperlabError(f"dp = {dp} is not a finite number")
    if stack.contact == "distributed":
        return _solve_distributed(stack, dp, points)
    shims, k, b, nu = stack.shims, stack.k, stack.clamp_radius, stack.nu
    r = np.array([s.radius for s in shims])
    Dr = stack.rigidities()
    c = np.minimum(r[:-1], r[1:])           # line contact at the outer radius of the smaller shim

    def ring(j: int, r0: float, x: float | np.ndarray) -> np.ndarray:
        return annular_plate_deflection(x, b, r[j], Dr[j], nu, ring_radius=r0)

    def press(x: float | np.ndarray) -> np.ndarray:
        return annular_plate_deflection(x, b, r[0], Dr[0], nu, pressure_from=stack.seat_radius)

    nR, n = k - 1, 3 * k - 2
    iy, iz = nR, nR + k                     # column offsets of y and z
    scale = float(ring(0, r[0], r[0])) if k > 1 else 1.0   # R columns carry R*scale (metres)
    M = np.zeros((n, n))
    rhs = np.zeros(n)

    def loads_of(j: int) -> list[tuple[int, float, float]]:
        """(R column, ring radius, sign) of the contact loads on shim j: +R from below, -R from above."""
        out = []
        if j >= 1:
            out.append((j - 1, c[j - 1], +1.0))
        if j <= k - 2:
            out.append((j, c[j], -1.0))
        return out

    row = 0
    for j in range(k):
        targets = [(iy + j, r[j])] + ([(iz + j - 1, c[j - 1])] if j >= 1 else []) + \
                  ([(iz + j, c[j])] if j <= k - 2 else [])
        xs = np.array([x for _, x in targets])
        influence = [(rc, sign * ring(j, r0, xs) / scale) for rc, r0, sign in loads_of(j)]
        w_dp = dp * press(xs) if j == 0 else np.zeros(len(xs))
        for i, (col, _) in enumerate(targets):   # deflection of shim j at its tip or a contact radius
            M[row, col] = 1.0
            for rc, g in influence:
                M[row, rc] -= g[i]
            rhs[row] = w_dp[i]
            row += 1
    # every contact z_j appears in two rows (one per shim) and every tip once: 3k - 2 rows
    assert row == n
    sol = np.linalg.solve(M, rhs)
    R = sol[:nR] / scale
    y, z = sol[iy:iy + k], sol[iz:iz + nR]
    shapes = []
    for j in range(k):
        rr = np.linspace(b, r[j], points)
        w = dp * press(rr) if j == 0 else np.zeros(points)
        for rc, r0, sign in loads_of(j):
            w = w + sign * R[rc] * ring(j, r0, rr)
        shapes.append((rr, w))
    overlaps = np.zeros(k - 1)
    for j in range(k - 1):                  # lower shim j above upper shim j+1 inside their contact
        x = np.linspace(b, c[j], points)
        overlaps[j] = max(0.0, float(np.max(np.interp(x, *shapes[j]) - np.interp(x, *shapes[j + 1]))))
    found: list[tuple[type, str]] = []
    if dp > 0 and np.any(R < 0):
        bad = [f"{j + 1}/{j + 2}" for j in np.flatnonzero(R < 0)]
        found.append((ShimContactWarning, f"stack {stack.label}: contact force negative between shims {', '.join(bad)} "
                        f"(file order): those shims would separate, which Appendix B's model does not allow for"))
    t_k = shims[0].thickness
    if abs(y[0]) > t_k:
        found.append((ShimLiftWarning, f"stack {stack.label}: the bottom-shim lift {abs(y[0]) * 1e3:.3g} mm exceeds its thickness "
                        f"{t_k * 1e3:.3g} mm ({shim_name(0, k)}) by {abs(y[0]) / t_k:.2f}x: the linear plate theory "
                        f"of Appendix B is outside its range (Section 7.2; see physics.shimstack_large)"))
    return StackSolution(stack=stack, dp=float(dp), tip_deflections=y, contact_forces=R, contact_radii=c,
                         contact_deflections=z, shapes=tuple(shapes), overlaps=overlaps,
                         warnings=warn_all(found, stacklevel=2))


def _solve_distributed(stack: Stack, dp: float, points: int) -> StackSolution:
    """solve_stack with unilateral distributed contact (physics.shimstack_contact), in StackSolution's terms.

    contact_forces[j] is the sum of the ring forces between shim j and j+1, contact_radii[j] the outermost
    radius where they touch (the pair's rim when they do not), contact_deflections[j] shim j+1's deflection
    there; overlaps are measured as for the line model (they stay at round-off).
    """
    from .shimstack_contact import solve_contact
    cs = solve_contact(stack, dp)
    k, shims = stack.k, stack.shims
    R, c, z = np.zeros(k - 1), np.array([min(shims[j].radius, shims[j + 1].radius) for j in range(k - 1)]), \
        np.zeros(k - 1)
    outer = np.zeros(k - 1)
    for lo, up, rad, f in cs.contacts:
        if up == lo + 1:
            R[lo] += f
            outer[lo] = max(outer[lo], rad)
    shapes = []
    for rr, w in cs.shapes:
        x = np.linspace(rr[0], rr[-1], points)
        shapes.append((x, np.interp(x, rr, w)))
    for j in range(k - 1):
        if outer[j] > 0.0:
            c[j] = outer[j]
        z[j] = float(np.interp(c[j], *cs.shapes[j + 1]))
    overlaps = np.zeros(k - 1)
    for j in range(k - 1):
        x = np.linspace(stack.clamp_radius, min(shims[j].radius, shims[j + 1].radius), 4 * points)
        overlaps[j] = max(0.0, float(np.max(np.interp(x, *cs.shapes[j]) - np.interp(x, *cs.shapes[j + 1]))))
    found: list[tuple[type, str]] = []
    t_k = shims[0].thickness
    y0 = float(cs.tip_deflections[0])
    if abs(y0) > t_k:
        found.append((ShimLiftWarning, f"stack {stack.label}: the bottom-shim lift {abs(y0) * 1e3:.3g} mm exceeds its thickness "
                        f"{t_k * 1e3:.3g} mm ({shim_name(0, k)}) by {abs(y0) / t_k:.2f}x: the linear plate theory "
                        f"of Appendix B is outside its range (Section 7.2; see physics.shimstack_large)"))
    return StackSolution(stack=stack, dp=float(dp), tip_deflections=np.asarray(cs.tip_deflections),
                         contact_forces=R, contact_radii=c, contact_deflections=z, shapes=tuple(shapes),
                         overlaps=overlaps, warnings=warn_all(found, stacklevel=3))   # at solve_stack's caller


def stack_stiffness(stack: Stack, port_area: float) -> float:
    """Stack stiffness k_s = dp a_v / y (B.6), N/m, for the summed port area a_v (m^2) of (4.41).

    Parameters
    ----------
    stack : Stack
        The shim stack.
    port_area : float
        Summed port area a_v of (4.41) [m^2], > 0.
    """
    if not (math.isfinite(port_area) and port_area > 0.0):
        raise DamperlabError(f"port area a_v = {port_area:g} m^2 must be > 0")
    return port_area / unit_lift(stack)


@functools.lru_cache(maxsize=4096)
def unit_lift(stack: Stack) -> float:
    """Bottom-shim tip lift per pascal, y / dp in m/Pa (B.6); cached, since damper_constants asks often (a design
    search over stack compositions meets thousands of stacks: 4096 kept, as k_s was kept before by table).

    A Stack is frozen and hashed by its geometry and material, so equal stacks share the entry. With a
    crossover shim (distributed contact) this is the first stage's lift per pascal, below the knee
    (:func:`~damperlab.physics.shimstack_contact.two_stage_lift` gives both stages).
    """
    return solve_stack(stack, 1.0, points=2).tip_deflection


def preload_pressure(stack: Stack) -> float:
    """Cracking pressure of a stack pre-bent by a dished seat of height ``stack.preload`` at r_k (Pa).

    Linear theory: on the seat, the seat's ring force F at r_k and dp hold the tip at the dish height,
    F u_F + dp u_p = h; the stack lifts off when F reaches 0, at dp = h / u_p, after which it lifts
    y = (dp - dp_pre) u_p: the preloaded form of (B.6) that the orifice-gap valve law uses.
    """
    return stack.preload / unit_lift(stack) if stack.preload > 0.0 else 0.0


# --------------------------------------------------------------------------------------------------
# Links to the damper parameter set
# --------------------------------------------------------------------------------------------------

def direction_name(direction: str) -> str:
    d = {"c": "compression", "r": "rebound"}.get(direction, direction)
    if d not in DIRECTIONS:
        raise DamperlabError(f"direction {direction!r} is unknown; use compression or rebound")
    return d


def port_area(params, direction: str) -> float:
    """a_v of (4.41): n_v pi D_wp^2 / 4 for *direction* (the rebound side uses D_wp_r where the set has it).

    Parameters
    ----------
    params : DamperParams
        The damper set (n_v_c, n_v_r, D_wp [m], D_wp_r [m]).
    direction : {"compression", "rebound"}
        The valve.

    Returns
    -------
    float
        a_v [m^2].
    """
    from .valves import port_area as _port_area
    if direction_name(direction) == "compression":
        return _port_area(params.n_v_c, params.D_wp)
    return _port_area(params.n_v_r, getattr(params, "D_wp_r", None) or params.D_wp)


def params_stack(params, direction: str) -> Stack | None:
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
    try:
        key = (json.dumps(raw, sort_keys=True), label, os.getcwd())
    except (TypeError, ValueError):             # not plain data: build it each time
        return Stack.from_mapping(raw, label=label)
    return content_cached(_STACKS, key, lambda: Stack.from_mapping(raw, label=label))


_STACKS: dict = {}              # params_stack's stacks, by content (params.stackfile.content_cached)


def resolve_stiffness(params, direction: str, port_area_m2: float | None = None) -> float:
    """k_s of *direction*: from the stack when one is given, else params.k_s_c / k_s_r.

    The stack's k_s uses a_v = *port_area_m2* when given (the core passes its
    own a_v), else :func:`port_area` of (4.41).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    direction : {"compression", "rebound"}
        The valve.
    port_area_m2 : float, optional
        Port area a_v [m^2] (None: :func:`port_area` of (4.41)).

    Returns
    -------
    float
        Stack stiffness k_s [N/m].
    """
    d = direction_name(direction)
    stack = params_stack(params, d)
    if stack is not None:
        return stack_stiffness(stack, port_area(params, d) if port_area_m2 is None else port_area_m2)
    value = params.k_s_c if d == "compression" else params.k_s_r
    if value is None:
        raise DamperlabError(f"{params.name}: neither k_s_{d[0]} nor [stack.{d}] is given")
    return float(value)


# --------------------------------------------------------------------------------------------------
# Range of the linear theory (Appendix B, Section 7.2)
# --------------------------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class LiftExceedance:
    """Where the bottom-shim lift y exceeds the bottom shim's thickness t_k.

    Parameters
    ----------
    first_time : float
        First time the lift exceeds the thickness [s].
    max_ratio : float
        Largest lift over thickness y/t_k (dimensionless).
    max_time : float
        Time of the largest lift [s].
    thickness : float
        Bottom shim thickness t_k [m].
    """
    first_time: float
    max_ratio: float
    max_time: float
    thickness: float

    def message(self, direction: str = "") -> str:
        """The warning sentence (Section 7.2: the linear plate theory of Appendix B is outside its range).

        Parameters
        ----------
        direction : str
            "compression" or "rebound", named in the message ("" names none).
        """
        which = f"{direction} " if direction else ""
        return (f"{which}shim lift exceeds the bottom shim thickness ({self.thickness * 1e3:.3g} mm) from "
                f"t = {self.first_time:.4g} s, by up to {self.max_ratio:.2f}x (peak lift "
                f"{self.max_ratio * self.thickness * 1e3:.3g} mm at t = {self.max_time:.4g} s): "
                f"the linear plate theory of Appendix B is outside its range (Section 7.2)")


def lift_exceedance(stack: Stack | float, y: np.ndarray, t: np.ndarray) -> LiftExceedance | None:
    """First time and largest ratio y/t_k where the lift *y* exceeds the bottom shim thickness.

    *stack* is a :class:`Stack` or the bottom shim thickness in m; None when
    the lift stays within one thickness throughout.

    Parameters
    ----------
    stack : Stack or float
        The stack, or the bottom shim thickness [m].
    y : numpy.ndarray
        Shim lift over time [m].
    t : numpy.ndarray
        Times of *y* [s].
    """
    tk = stack.shims[0].thickness if isinstance(stack, Stack) else float(stack)
    y, t = np.asarray(y, dtype=float), np.asarray(t, dtype=float)
    over = np.flatnonzero(y > tk)
    if over.size == 0:
        return None
    imax = int(np.nanargmax(y))
    return LiftExceedance(first_time=float(t[over[0]]), max_ratio=float(y[imax] / tk),
                          max_time=float(t[imax]), thickness=tk)


def check_lift(params, t: np.ndarray, y_c: np.ndarray, y_r: np.ndarray) -> list[str]:
    """One warning per direction whose stack lifts beyond its bottom shim's thickness.

    Directions that give k_s without a stack are skipped (no thickness known).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    t : numpy.ndarray
        Times [s].
    y_c : numpy.ndarray
        Compression shim lift [m].
    y_r : numpy.ndarray
        Rebound shim lift [m].
    """
    out = []
    for d, y in (("compression", y_c), ("rebound", y_r)):
        stack = params_stack(params, d)
        if stack is not None and (ex := lift_exceedance(stack, y, t)) is not None:
            out.append(ex.message(d))
    return out


def lift_warning(params, result) -> str | None:
    """The one warning a simulation carries when a stack's lift leaves the linear range, or None.

    *result* has arrays t, y_c and y_r (a SimResult); both directions are
    joined into one sentence-per-direction string.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    result : SimResult
        A simulation with arrays t [s], y_c [m] and y_r [m].
    """
    msgs = check_lift(params, result.t, result.y_c, result.y_r)
    return "; ".join(msgs) if msgs else None


__all__ = ["Shim", "Stack", "StackSolution", "LiftExceedance", "solve_stack", "stack_stiffness",
           "annular_plate_deflection", "unit_lift", "CONTACT_MODELS", "resolve_stiffness", "port_area", "params_stack", "lift_exceedance",
           "check_lift", "lift_warning", "shim_name", "DIRECTIONS"]
