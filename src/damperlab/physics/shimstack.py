"""Shim stacks: from the stack composition to the valve stiffness k_s and lift (Appendix B).

The model is Talbott & Starkey's superposition as summarised in Appendix B:

* every shim is an annular Kirchhoff plate of thickness t_i and outer radius
  r_i, clamped at the clamp radius b and free at r_i, with flexural rigidity
  D_i = E t_i^3 / (12 (1 - nu^2)) (:mod:`damperlab.physics.plate`);
* consecutive shims touch in a line at the outer radius of the smaller one
  and pass a ring force R there; (B.1): both shims deflect alike at that
  radius;
* the bottom shim (on the piston; thesis shim k) carries the pressure
  difference dp, uniform from the seat radius r_p to its outer radius r_k;
* (B.2)-(B.5) become one linear system of 3(k-2)+4 = 3k-2 equations in the
  k tip deflections y, the k-1 contact deflections z and the k-1 contact
  forces R, solved here for any k and any radii;
* (B.6): the bottom-shim tip deflection is linear in dp, y = dp a_v / k_s.

The stack itself is data, :class:`damperlab.params.stack.Stack` (file order: the first shim lies on the
piston, thesis shim k); the stacks of a set come from :func:`damperlab.params.stack.params_stack`.
Importing this module registers :func:`resolve_stiffness` with the loader
(:func:`damperlab.params.stack.register_stiffness`): a set's k_s is derived from its stacks by it when read.

Linear theory holds for tip lifts up to about one shim thickness (Appendix B,
Section 7.2); :func:`lift_exceedance` and :func:`check_lift` find where a
simulation leaves that range, and :mod:`damperlab.physics.shimstack_large`
estimates how wrong the linear theory is there (von Karman plate).
"""
from __future__ import annotations

import dataclasses
import functools
import math
import warnings
from typing import Any

import numpy as np

from ..caches import register
from ..conventions import Direction
from ..errors import DamperlabError, DamperlabWarning, ShimContactWarning, ShimLiftWarning, warn_all
from ..params.stack import Stack, direction_name, params_stack, register_stiffness, shim_name
from ..plotting.shimstack import plot_stack
from ..results import Result
from .geometry import port_area as ports_area
from .plate import annular_plate_deflection, clamp_curvature
from .shimstack_contact import contact_pairs, solve_contact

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
    loads : tuple of (int, float, float)
        The contact loads: (shim index in file order, ring radius [m], force [N], + in the lift direction); the
        clamp stresses follow from them when asked for (:attr:`clamp_stresses`).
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
    loads: tuple[tuple[int, float, float], ...] = dataclasses.field(default=(), repr=False)

    @functools.cached_property
    def clamp_stresses(self) -> np.ndarray:
        """Radial bending stress of each shim at its faces at the clamp radius, sigma_r = 6 M_r / t^2 with
        M_r = -D w''(b) [Pa] (:func:`clamp_stresses`; compressive on the face the shim bends towards). Computed
        when first asked for: most solves (k_s, a design's candidates) need only the lift."""
        return clamp_stresses(self.stack, self.dp, list(self.loads))

    @property
    def clamp_stress_max(self) -> float:
        """The largest bending stress magnitude of any shim of the stack, at its clamp [Pa]."""
        return float(np.max(np.abs(self.clamp_stresses), initial=0.0))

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
            row["clamp_stress_Pa"] = float(self.clamp_stresses[j])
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
            "clamp_stress_max_Pa": self.clamp_stress_max,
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
        return plot_stack(self, fig, title=title)


def clamp_stresses(stack: Stack, dp: float, loads: list[tuple[int, float, float]]) -> np.ndarray:
    """Bending stress of each shim at its clamp radius: sigma_j = 6 M_r / t_j^2, M_r = -D_j w_j''(b).

    w_j''(b) is the superposition of the loads on shim j (Appendix B, (B.2)-(B.5)): dp on the seat annulus of the
    bottom shim and the contact ring forces, each times the curvature its unit load gives at the clamp
    (:func:`damperlab.physics.plate.clamp_curvature`). The clamp is where an annular shim clamped at its bore and
    free at its rim is stressed most (Young & Budynas, Section 11.2).

    Parameters
    ----------
    stack : Stack
        The shim stack.
    dp : float
        Pressure difference on the bottom shim [Pa].
    loads : list of (int, float, float)
        The contact loads: (shim index in file order, ring radius [m], force [N], + in the lift direction).

    Returns
    -------
    numpy.ndarray
        sigma_r at the clamp per shim [Pa], file order.
    """
    b, nu = stack.clamp_radius, stack.nu
    D = stack.rigidities()
    r = np.array([s.radius for s in stack.shims])
    t = np.array([s.thickness for s in stack.shims])
    w2 = np.zeros(stack.k)
    w2[0] = dp * float(clamp_curvature(b, r[0], D[0], nu, pressure_from=stack.seat_radius)[0])
    by_shim: dict[int, list[tuple[float, float]]] = {}
    for j, r0, f in loads:
        by_shim.setdefault(j, []).append((min(r0, r[j]), f))
    for j, lj in by_shim.items():
        radii = np.array([x for x, _ in lj])
        forces = np.array([f for _, f in lj])
        w2[j] += float(clamp_curvature(b, r[j], D[j], nu, ring_radii=radii) @ forces)
    return -6.0 * D * w2 / (t * t)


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
    loads = tuple((j, float(r0), float(sign * R[rc])) for j in range(k) for rc, r0, sign in loads_of(j))
    return StackSolution(stack=stack, dp=float(dp), tip_deflections=y, contact_forces=R, contact_radii=c,
                         contact_deflections=z, shapes=tuple(shapes), overlaps=overlaps,
                         warnings=warn_all(found, stacklevel=2), loads=loads)


def _solve_distributed(stack: Stack, dp: float, points: int) -> StackSolution:
    """solve_stack with unilateral distributed contact (physics.shimstack_contact), in StackSolution's terms.

    contact_forces[j] is the sum of the ring forces between shim j and j+1, contact_radii[j] the outermost
    radius where they touch (the pair's rim when they do not), contact_deflections[j] shim j+1's deflection
    there; overlaps are measured as for the line model (they stay at round-off).
    """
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
    # a contact force pushes its lower shim down and its upper shim up (physics.shimstack_contact)
    loads = tuple(ld for lo, up, rad, f in cs.contacts for ld in ((lo, rad, -f), (up, rad, f)))
    return StackSolution(stack=stack, dp=float(dp), tip_deflections=np.asarray(cs.tip_deflections),
                         contact_forces=R, contact_radii=c, contact_deflections=z, shapes=tuple(shapes),
                         overlaps=overlaps, warnings=warn_all(found, stacklevel=3),   # at solve_stack's caller
                         loads=loads)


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
def unit_solution(stack: Stack) -> StackSolution:
    """The stack under 1 Pa (no lift to warn of): what :func:`unit_lift` and the clamp stress per pascal read.
    Cached, since damper_constants asks often (a design search over stack compositions meets thousands of
    stacks: 4096 kept, as k_s was kept before by table); a Stack is frozen and hashed by its geometry and
    material, so equal stacks share the entry.

    Parameters
    ----------
    stack : Stack
        The shim stack.
    """
    return solve_stack(stack, 1.0, points=2)


def unit_lift(stack: Stack) -> float:
    """Bottom-shim tip lift per pascal, y / dp in m/Pa (B.6), of the cached :func:`unit_solution`.

    With a crossover shim (distributed contact) this is the first stage's lift per pascal, below the knee
    (:func:`~damperlab.physics.shimstack_contact.two_stage_lift` gives both stages).

    Parameters
    ----------
    stack : Stack
        The shim stack.
    """
    return unit_solution(stack).tip_deflection


def preload_pressure(stack: Stack) -> float:
    """Cracking pressure of a stack pre-bent by a dished seat of height ``stack.preload`` at r_k (Pa).

    Linear theory: on the seat, the seat's ring force F at r_k and dp hold the tip at the dish height,
    F u_F + dp u_p = h; the stack lifts off when F reaches 0, at dp = h / u_p, after which it lifts
    y = (dp - dp_pre) u_p: the preloaded form of (B.6) that the orifice-gap valve law uses.

    Parameters
    ----------
    stack : Stack
        The shim stack (its ``preload`` [m]).
    """
    return stack.preload / unit_lift(stack) if stack.preload > 0.0 else 0.0


# --------------------------------------------------------------------------------------------------
# Links to the damper parameter set
# --------------------------------------------------------------------------------------------------

def port_area(params, direction: Direction | str) -> float:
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
    if direction_name(direction) == "compression":
        return ports_area(params.n_v_c, params.D_wp)
    return ports_area(params.n_v_r, getattr(params, "D_wp_r", None) or params.D_wp)


def resolve_stiffness(params, direction: Direction | str, port_area_m2: float | None = None) -> float:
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
    for d, y in ((Direction.COMPRESSION, y_c), (Direction.REBOUND, y_r)):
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


@functools.lru_cache(maxsize=256)
def _stress_per_pascal(stack: Stack) -> float | None:
    """The largest clamp stress per pascal of a stack whose response is linear in dp, None for one that is not.

    Line contacts (Appendix B) are linear; distributed unilateral contact without gaps is a homogeneous problem
    (the same active set at every dp > 0), so linear too; a pair with a gap (a crossover) gives a knee.
    """
    if stack.contact != "line" and any(pr.gap > 0.0 for pr in contact_pairs(stack)):
        return None
    return unit_solution(stack).clamp_stress_max


def clamp_stress(stack: Stack, dp: float) -> float:
    """The largest bending stress of any shim of *stack* at its clamp, under a pressure difference *dp* [Pa].

    sigma_r = 6 M_r / t^2 at the clamp radius (:func:`clamp_stresses`). A stack on a dished seat (``preload``) is
    bent at rest: up to its cracking pressure dp_pre (:func:`preload_pressure`) it sits on the seat with the
    deflection of its lift-off shape at the rim, and the stress is taken as that of the lift-off shape at dp_pre,
    an upper bound over the seated range (the seat's ring load at the rim bends the clamp less per tip deflection
    than the pressure does: 3 against 4 EI/L^2 for a cantilever). Above dp_pre the stack is off its seat and bent
    by dp alone. A linear stack takes one solve (cached), a stack with a knee is solved at dp.

    Parameters
    ----------
    stack : Stack
        The shim stack.
    dp : float
        Pressure difference on the bottom shim [Pa] (0 or less: the stack at rest).
    """
    dp_eff = max(float(dp), preload_pressure(stack))
    if dp_eff <= 0.0:
        return 0.0
    per_pa = _stress_per_pascal(stack)
    if per_pa is not None:
        return per_pa * dp_eff
    with warnings.catch_warnings():      # what the run's lift is beyond is said by the run (check_lift), once
        warnings.simplefilter("ignore", DamperlabWarning)
        return solve_stack(stack, dp_eff, points=2).clamp_stress_max


#: record columns of the clamp stress of each direction's stack (appended to a run's columns by simulate)
STRESS_COLUMNS = {Direction.COMPRESSION: "sigma_clamp_c_Pa", Direction.REBOUND: "sigma_clamp_r_Pa"}


def clamp_stress_series(stack: Stack, dp: np.ndarray) -> np.ndarray:
    """:func:`clamp_stress` at each pressure difference of *dp* (a run's samples) [Pa].

    A linear stack scales its one cached solve; a stack with a knee is solved on 17 pressures from 0 to the
    largest of *dp* and interpolated (piecewise linear between them; exact at the knee's ends only to that
    spacing).

    Parameters
    ----------
    stack : Stack
        The shim stack.
    dp : numpy.ndarray
        Pressure differences on its bottom shim [Pa] (negative: pressed onto its seat).
    """
    dp_eff = np.maximum(np.asarray(dp, dtype=float), preload_pressure(stack))
    per_pa = _stress_per_pascal(stack)
    if per_pa is not None:
        return per_pa * dp_eff
    grid = np.linspace(0.0, max(float(dp_eff.max(initial=0.0)), 1.0), 17)
    return np.interp(dp_eff, grid, [clamp_stress(stack, g) for g in grid])


def stress_columns(params, dp_compression: np.ndarray, dp_rebound: np.ndarray) -> dict[str, np.ndarray]:
    """The clamp-stress columns of a run (:data:`STRESS_COLUMNS`), one per direction that has a shim stack.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    dp_compression : numpy.ndarray
        p_c - p_r over the run [Pa]: the pressure difference that opens the compression stack.
    dp_rebound : numpy.ndarray
        p_r - p_c over the run [Pa].
    """
    out = {}
    for d, dp in ((Direction.COMPRESSION, dp_compression), (Direction.REBOUND, dp_rebound)):
        stack = params_stack(params, d)
        if stack is not None:
            out[STRESS_COLUMNS[d]] = clamp_stress_series(stack, dp)
    return out


register_stiffness(resolve_stiffness)      # the loader fills a set's k_s from its stacks with it
register("damperlab.physics.shimstack", unit_solution.cache_clear)
register("damperlab.physics.shimstack.stress", _stress_per_pascal.cache_clear)

__all__ = ["StackSolution", "LiftExceedance", "solve_stack", "stack_stiffness", "unit_solution", "unit_lift", "preload_pressure",
           "resolve_stiffness", "port_area", "lift_exceedance", "check_lift", "lift_warning", "clamp_stresses",
           "clamp_stress", "clamp_stress_series", "stress_columns", "STRESS_COLUMNS"]
