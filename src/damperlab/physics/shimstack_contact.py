"""Distributed unilateral contact between shims, and the crossover (ring) shim (issue 11, Appendix B extended).

Appendix B lets consecutive shims touch in one line, at the outer radius of the smaller one ((B.1)). Under a
pressure the bottom shim then bulges up *through* the shim above it inside that radius
(:attr:`~damperlab.physics.shimstack.StackSolution.overlaps`). Here every pair of shims that can touch is
kept apart by a unilateral contact condition at N radii between the clamp and the outer radius of the pair's
smaller shim:

    w_lower(r) - w_upper(r) <= g(r),   F(r) >= 0,   F(r) (w_lower - w_upper - g) = 0   (complementarity)

with ring forces F at those radii (compressive, pushing the upper shim up and the lower one down) and g the
unloaded gap between the two mid-planes' surfaces. Each shim is the same exact Kirchhoff annular plate as in
Appendix B (:func:`~damperlab.physics.plate.annular_plate_deflection`), so every deflection is a
superposition of ring-load influence functions and of the pressure solution, and the contact problem is a
linear complementarity problem with a symmetric positive-definite compliance matrix; it is solved by a
primal active-set method (add the most violated radius, drop the most negative force, repeat), which ends
at the unique solution. The compliance matrix couples only pairs that share a shim: it is assembled shim by
shim and, for a stack of many shims, kept sparse (:data:`DENSE_LIMIT`; a 1,000-shim stack is solved).

**Crossover.** A shim smaller than both its neighbours is a crossover (ring) shim: beyond its radius r_x the
shim below it (the top of the lower part, radius r_l) and the shim above it (the bottom of the upper part,
r_u) are apart by the crossover's thickness t_x. That pair gets a contact at radii in (r_x, min(r_l, r_u)]
with g = t_x: the upper part takes load through the crossover's ring only until the lower part's rim has
deflected by t_x, and then also at the rim: the stiffer second stage above a knee. Limits (tested against
plate theory in tests/test_shimstack_crossover.py): with the crossover's radius at the clamp, below the
knee the lift is that of the lower part alone; far above it the incremental stiffness is that of the stack
with the gap closed (the crossover removed).

Without a gap (no crossover) the problem is homogeneous: the contact set does not depend on dp > 0 and the
lift is linear in dp, so k_s of (B.6) stays one number. With a crossover the lift is piecewise linear in
dp; :func:`two_stage_lift` reduces it to the two-stage law (stage-1 lift per pascal, knee lift, stage-2
lift per pascal) the orifice-gap valve law uses.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any

import numpy as np

from ..caches import register
from ..errors import DamperlabError
from .plate import annular_plate_deflection, ring_load_deflections

#: contact radii per shim pair (between the clamp and the pair's smaller radius); the drawn and solved
#: non-penetration holds at these radii (and, by the plates' smoothness, to within a small fraction between)
CONTACT_NODES = 24


@dataclasses.dataclass(frozen=True)
class ContactPair:
    """Two shims (file order, lower < upper) that can touch at radii (r_from, r_to] with unloaded gap.

    Parameters
    ----------
    lower : int
        File position of the lower shim.
    upper : int
        File position of the upper shim.
    r_from : float
        Inner end of the radii the pair can touch at [m] (exclusive).
    r_to : float
        Outer end [m].
    gap : float
        Unloaded gap between the two shims [m] (a crossover's thickness; 0 for neighbours).
    """
    lower: int
    upper: int
    r_from: float
    r_to: float
    gap: float


def crossover_indices(stack) -> list[int]:
    """File positions of the crossover shims: those smaller than both neighbours.

    Parameters
    ----------
    stack : Stack
        The shim stack.
    """
    r = [s.radius for s in stack.shims]
    return [j for j in range(1, len(r) - 1) if r[j] < r[j - 1] and r[j] < r[j + 1]]


def contact_pairs(stack) -> list[ContactPair]:
    """The pairs that can touch: neighbours (gap 0) and, across every crossover, the shims either side of it.

    Parameters
    ----------
    stack : Stack
        The shim stack.
    """
    sh, b = stack.shims, stack.clamp_radius
    pairs = [ContactPair(j, j + 1, b, min(sh[j].radius, sh[j + 1].radius), 0.0) for j in range(len(sh) - 1)]
    for j in crossover_indices(stack):
        pairs.append(ContactPair(j - 1, j + 1, sh[j].radius, min(sh[j - 1].radius, sh[j + 1].radius),
                                 sh[j].thickness))
    return pairs


@dataclasses.dataclass(frozen=True)
class ContactSolution:
    """Result of :func:`solve_contact`: tip lifts, the active contacts and the deflected shapes.

    Parameters
    ----------
    tip_deflections : numpy.ndarray
        Lift of each shim at its outer radius [m], file order.
    contacts : tuple of (int, int, float, float)
        The active contacts: (lower, upper, radius [m], force [N]).
    shapes : tuple of (numpy.ndarray, numpy.ndarray)
        (r [m], w [m]) of each shim.
    iterations : int
        Iterations of the active-set solver.
    """
    tip_deflections: np.ndarray
    contacts: tuple[tuple[int, int, float, float], ...]     #: (lower, upper, radius m, force N), active only
    shapes: tuple[tuple[np.ndarray, np.ndarray], ...]
    iterations: int


class _Influence:
    """Influence functions of one stack: the pressure on the bottom shim and unit ring loads on every shim."""

    def __init__(self, stack):
        self.stack = stack
        self.b, self.nu = stack.clamp_radius, stack.nu
        self.r = np.array([s.radius for s in stack.shims])
        self.D = stack.rigidities()
        self._plate = annular_plate_deflection

    def rings_at(self, j: int, r0: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Shim j's deflection at the radii x under a unit ring load at each radius of *r0* (Table 11.2 case 1L),
        all solved at once: shape (len(x), len(r0))."""
        return ring_load_deflections(np.minimum(x, self.r[j]), self.b, self.r[j], self.D[j], self.nu, r0)

    def press_at(self, x: np.ndarray) -> np.ndarray:
        return self._plate(np.minimum(x, self.r[0]), self.b, self.r[0], self.D[0], self.nu,
                           pressure_from=self.stack.seat_radius)


#: contact points up to which K is kept dense and the active-set solves use LAPACK (every bundled stack: at most
#: 264 points, where dense and sparse take about as long); above it K is sparse and they use sparse LU
#: (scipy.sparse.linalg.splu): a point's row of K is non-zero only for the points of the pairs that share a shim
#: with its pair. A 50-shim stack (1,176 points) takes 1.7 s sparse, 10 s and more dense (measured, 2 cores)
DENSE_LIMIT = 300


#: full swaps the active-set solver tries after the count of infeasible points stops falling, before it falls
#: back to single swaps (Murty's rule). Judice & Pires use 3; a 1,000-shim stack stalls often, and with 10 it
#: ends in 221 solves instead of 509 (measured)
STALL_CHANCES = 10


def _solve_sub(K, idx: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve K[idx, idx] F = rhs: dense LAPACK for a dense K, sparse LU for a sparse one (least squares if singular)."""
    if isinstance(K, np.ndarray):
        sub = K[np.ix_(idx, idx)]
        try:
            return np.linalg.solve(sub, rhs)
        except np.linalg.LinAlgError:
            return np.linalg.lstsq(sub, rhs, rcond=None)[0]
    import scipy.sparse.linalg  # scipy: loaded only for a stack too large for dense algebra (a sparse K)

    sub = K[idx][:, idx].tocsc()
    try:
        return scipy.sparse.linalg.splu(sub).solve(rhs)
    except RuntimeError:                      # "Factor is exactly singular"
        return scipy.sparse.linalg.lsqr(sub, rhs, atol=1e-14, btol=1e-14)[0]


def _bpp(K, d0: np.ndarray, tol: float, max_iterations: int) -> tuple[np.ndarray, int]:
    """min 1/2 F'KF - d0'F subject to F >= 0 (K symmetric positive definite) by block principal pivoting.

    Optimality is the contact complementarity: g = K F - d0 >= 0 (no penetration), F >= 0, F g = 0. Every
    infeasible index is swapped at once (Judice & Pires 1994), with single swaps (Murty's rule, which
    always ends) when the count of infeasible indices stops falling. *K* is a numpy array or a
    scipy.sparse matrix (:data:`DENSE_LIMIT`). Returns (F, iterations).
    """
    m = d0.size
    P = np.ones(m, dtype=bool)
    best, chances = m + 1, STALL_CHANCES
    for it in range(1, max_iterations + 1):
        F = np.zeros(m)
        idx = np.flatnonzero(P)
        if idx.size:
            F[idx] = _solve_sub(K, idx, d0[idx])
        g = K @ F - d0
        # a force is "negative" below -ftol, relative to the largest (the problem without a gap is homogeneous in
        # dp, so must be its tolerances): 1e-8 is about eps times the condition number of K on the bundled
        # stacks (1.5e6 .. 3e9), the force round-off of the solve. An absolute floor (1e-12 of the scaled forces,
        # before issue 27) let negative forces of a few % of the largest stand at dp = 1 Pa, where unit_lift
        # solves: k_s was off by up to 1.6e-3 and depended on the pivoting path
        ftol = 1e-8 * float(np.abs(F).max(initial=0.0))
        bad = (P & (F < -ftol)) | (~P & (g < -tol))
        n_bad = int(bad.sum())
        if n_bad == 0:
            return np.maximum(F, 0.0), it
        if n_bad < best:
            best, chances = n_bad, STALL_CHANCES
            P ^= bad
        elif chances > 0:
            chances -= 1
            P ^= bad
        else:
            P[int(np.flatnonzero(bad)[-1])] ^= True
    raise DamperlabError(f"the shim contact solve did not settle in {max_iterations} steps")


@dataclasses.dataclass(frozen=True)
class _Assembly:
    """What does not depend on dp: the candidate contact points and the contact compliance matrix K."""
    inf: _Influence
    pairs: tuple[ContactPair, ...]
    pts: tuple[tuple[int, float], ...]
    K: Any  #: numpy.ndarray or scipy.sparse.csr_matrix; approach d = d0 - K F (m per N), symmetric positive definite
    d0_unit: np.ndarray      #: approach per pascal of dp with no contact force (gaps not counted)
    gap: np.ndarray
    radii: tuple[np.ndarray, ...]   #: SHAPE_POINTS radii of every shim, clamp to rim
    #: per shim s, (columns, H_s): H_s[i, n] the deflection of shim s at radii[s][i] per newton of the force at
    #: point columns[n] (signed); the other points' forces do not act on s
    H: tuple[tuple[np.ndarray, np.ndarray], ...]
    w_press: np.ndarray      #: deflection of the bottom shim at radii[0] per pascal
    index: dict[tuple[int, int, float], int]    #: (lower, upper, radius) -> point


#: radii at which the deflected shapes are given
SHAPE_POINTS = 81


@functools.lru_cache(maxsize=64)
def _assemble(stack, nodes: int) -> _Assembly:
    """Contact points, compliance K and shape influences of *stack*, shim by shim.

    A ring force at point c acts on the two shims of its pair only, and the approach at point a reads the two
    shims of a's pair, so K[a, c] is non-zero only where the pairs share a shim: K is the sum over shims s of
    the block sa sa' G_s on the points touching s (sa = +1 where s is the lower shim of the point's pair, -1
    where it is the upper; G_s the ring-load influences of s between those points). Each entry sums at most two
    shims' terms, so the block sums equal the dense accumulation over all shims to the last bit; K is kept
    dense up to :data:`DENSE_LIMIT` points and sparse above (a 1,000-shim stack: 24,000 points, 2.3 million
    non-zeros instead of a 4.6 GB matrix).
    """
    inf = _Influence(stack)
    pairs = contact_pairs(stack)
    k, b = stack.k, stack.clamp_radius
    pts: list[tuple[int, float]] = []        # candidate contact points (pair, radius), each pair's rim included
    for q, pr in enumerate(pairs):
        n = nodes if pr.r_from == b else max(4, nodes // 3)
        pts += [(q, pr.r_from + (pr.r_to - pr.r_from) * i / n) for i in range(1, n + 1)]
    m = len(pts)
    radii = np.array([p[1] for p in pts])
    lower = np.array([pairs[q].lower for q, _ in pts], dtype=int)
    upper = np.array([pairs[q].upper for q, _ in pts], dtype=int)
    gap = np.array([pairs[q].gap for q, _ in pts], dtype=float)
    rr = tuple(np.linspace(b, inf.r[s], SHAPE_POINTS) for s in range(k))
    rows, cols, vals = [], [], []
    H = []
    for s in range(k):
        on = np.flatnonzero((lower == s) | (upper == s))      # the points whose pair includes s
        sa = np.where(lower[on] == s, 1.0, -1.0)               # s's sign in the approach d = w_lower - w_upper
        x = np.concatenate([radii[on], rr[s]])
        w = inf.rings_at(s, np.minimum(radii[on], inf.r[s]), x)  # column c: s's deflection under a unit ring at c
        G = w[:on.size]                                          # G[a, c]: s at point a per unit ring load at c
        Hs = -sa[None, :] * w[on.size:]                          # the force pushes the lower shim down, the upper up
        # approach d = d0 - K F: force c's sign on s is -sa[c], so K gains sa[a] sa[c] G[a, c]
        rows.append(np.repeat(on, on.size))
        cols.append(np.tile(on, on.size))
        vals.append((np.outer(sa, sa) * G).ravel())
        H.append((on, Hs))
    rows_, cols_, vals_ = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    if m <= DENSE_LIMIT:                     # duplicates (the two shims of a shared pair) summed
        K = np.zeros((m, m))
        np.add.at(K, (rows_, cols_), vals_)
        K = 0.5 * (K + K.T)                  # Maxwell-Betti: symmetric; remove round-off
    else:
        import scipy.sparse  # scipy: loaded only for a stack too large for dense algebra

        K = scipy.sparse.coo_matrix((vals_, (rows_, cols_)), shape=(m, m)).tocsr()
        K = (0.5 * (K + K.T)).tocsr()
    w_p = inf.press_at(radii)                # the pressure loads the bottom shim only: d0 = w_lower - w_upper
    d0_unit = np.where(lower == 0, w_p, 0.0) - np.where(upper == 0, w_p, 0.0)
    index = {(int(lower[i]), int(upper[i]), float(radii[i])): i for i in range(m)}
    return _Assembly(inf, tuple(pairs), tuple(pts), K, d0_unit, gap, rr, tuple(H),
                     inf.press_at(rr[0]), index)


def solve_contact(stack, dp: float, *, nodes: int = CONTACT_NODES,
                  max_iterations: int = 2000) -> ContactSolution:
    """Deflect *stack* under *dp* (Pa) with unilateral distributed contact between every pair that can touch.

    Parameters
    ----------
    stack : Stack
        The shim stack.
    dp : float
        Pressure difference on the bottom shim [Pa].
    nodes : int
        Contact radii per pair.
    max_iterations : int
        Most iterations of the active-set solver.
    """
    A = _assemble(stack, nodes)
    pairs, pts = A.pairs, A.pts
    d0 = dp * A.d0_unit - A.gap
    scale = float(np.max(A.K.diagonal())) if A.gap.size else 1.0
    w_scale = abs(dp) * float(np.max(np.abs(A.d0_unit), initial=0.0))
    # penetration tolerance relative to the deflections (not to a crossover's gap, which at dp = 1 Pa made it
    # 4e-4 of them): the same solution at any dp below the knee, as the homogeneous problem has
    tol = 1e-10 * max(w_scale, 1e-15)
    F, it = _bpp(A.K / scale, d0, tol, max_iterations)
    F = F / scale
    shapes = tuple((A.radii[j], A.H[j][1] @ F[A.H[j][0]] + (dp * A.w_press if j == 0 else 0.0))
                   for j in range(stack.k))
    tips = np.array([w[-1] for _, w in shapes])
    on = np.flatnonzero(F > 0.0)
    contacts = tuple((pairs[pts[c][0]].lower, pairs[pts[c][0]].upper, pts[c][1], float(F[c])) for c in on)
    return ContactSolution(tip_deflections=tips, contacts=contacts, shapes=shapes, iterations=it)


@dataclasses.dataclass(frozen=True)
class TwoStageLift:
    """Bottom-shim lift y(dp) of a stack with a crossover: y = u1 dp up to the knee y_knee, then u2 per Pa.

    u1, u2 in m/Pa; y_knee in m (inf without a crossover: one stage, (B.6)).

    Parameters
    ----------
    u1 : float
        Stage-1 lift per pascal [m/Pa].
    u2 : float
        Stage-2 lift per pascal, above the knee [m/Pa].
    y_knee : float
        Lift at the knee [m] (inf without a crossover).
    """
    u1: float
    u2: float
    y_knee: float

    @property
    def dp_knee(self) -> float:
        return self.y_knee / self.u1

    def lift(self, dp: np.ndarray | float) -> np.ndarray:
        """The bottom-shim lift y [m] at pressure difference *dp*: u1 dp up to the knee, then u2 per pascal.

        Parameters
        ----------
        dp : float or numpy.ndarray
            Pressure difference [Pa].
        """
        dp = np.asarray(dp, dtype=float)
        y1 = self.u1 * dp
        return np.where(y1 <= self.y_knee, y1, self.y_knee + self.u2 * (dp - self.dp_knee))


@functools.lru_cache(maxsize=64)
def two_stage_lift(stack) -> TwoStageLift:
    """Reduce the contact solution's piecewise-linear y(dp) to two stages (module docstring).

    u1 from dp = 1 Pa (no gap closed); the knee where the first gap contact closes (exact: linear below it);
    u2 the incremental lift per pascal between 4 and 8 knee pressures, where the second stage's contact set
    has settled (a secant: the contact set still grows slowly above the knee).
    """
    unit = solve_contact(stack, 1.0)
    u1 = float(unit.tip_deflections[0])
    A = _assemble(stack, CONTACT_NODES)
    if not A.gap.any():
        return TwoStageLift(u1, u1, math.inf)
    # below the knee the contact set is fixed and everything is linear in dp: the gap's approach per pascal
    # d0 - K F at dp = 1 gives the knee pressure exactly, min over the gap points of gap / approach
    F = np.zeros(len(A.pts))
    for lo, up, rad, f in unit.contacts:
        F[A.index[lo, up, rad]] = f
    approach = (A.d0_unit - A.K @ F)[A.gap > 0.0]
    if not np.any(approach > 0.0):
        return TwoStageLift(u1, u1, math.inf)
    dpk = float(np.min(A.gap[A.gap > 0.0][approach > 0.0] / approach[approach > 0.0]))
    y4, y8 = (solve_contact(stack, f * dpk).tip_deflections[0] for f in (4.0, 8.0))
    return TwoStageLift(u1=u1, u2=float((y8 - y4) / (4.0 * dpk)), y_knee=u1 * dpk)


def _clear() -> None:
    _assemble.cache_clear()
    two_stage_lift.cache_clear()


register("damperlab.physics.shimstack_contact", _clear)

__all__ = ["ContactPair", "ContactSolution", "TwoStageLift", "contact_pairs", "crossover_indices", "solve_contact",
           "two_stage_lift", "CONTACT_NODES"]
