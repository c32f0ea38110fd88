"""The estimation problem of an identification (:func:`damperlab.fit.identification.identify`).

The type's compiled RK4 kernel driven by each run's filtered position (:class:`RunSimulator`), the bounded
least-squares problem on the candidates (:class:`Problem`: keys, scales, bounds, runs) and its cost, the runs'
weighted force residuals (:class:`Evaluator`), its solution from a start (:func:`solve_problem`, several in worker
processes: :func:`solve_all`), the lumped digressive initial guess (:func:`initial_guess`), the 95 % intervals and
correlations from the Jacobian (:func:`intervals`), what is held at the prior and why (:func:`record_held`,
:func:`not_identifiable_reason`), the held quantities' propagation into the intervals (:func:`nuisance_shift`)
and the E_NRMS (5.7) of a damper on the runs (:func:`predict_runs`).
"""
from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy import optimize, stats

from ..analysis.metrics import e_nrms
from ..errors import DamperlabError
from ..excitation import Trajectory
from ..models import model_of
from ..physics.temperature import params_at
from ..solve.kernels import NONFINITE, solver_kernels
from .correlations import IDENTIFIABLE_REL_CI
from .effective import CANDIDATES, MIN_SPEEDS, OUTSIDE_KEYS, Candidate
from .identify_runs import IdentRun
from .perrun import correlation_time

#: the fit runs every model at its own RK4 step (``model.dt``): a coarser step looked harmless on the bundled sets
#: without friction, but with 40 N of Coulomb friction (tanh over 1 mm/s) the twin-tube at 5e-5 s instead of
#: 1e-5 s is off by 150 N on average (measured), which the fit then absorbs into the parameters
#: a parameter whose 95 % half-width at the optimum exceeds this fraction of its value cannot be told from the
#: runs (its size is unknown): it is held at its prior and the rest refitted; between IDENTIFIABLE_REL_CI and
#: this it stays fitted, reported as not identifiable (with the parameter it trades with, where one is correlated)
HOLD_REL_CI = 0.5
#: the screening refinement (every start, all candidates) stops when a step lowers the cost by less than this
#: fraction: it only has to tell what the runs cannot identify, whose ill-conditioned directions are what make the
#: tail of a full-tolerance fit slow (measured on the emulsion mono-tube, 4 runs: 11 of 22 iterations reach within
#: 6 % of the final cost, the other 11 crawl along the unidentifiable preloads). The rest is then refined from
#: every start at :data:`FTOL` and whatever is still unidentifiable held and refitted at FTOL, so the values and
#: intervals reported are those of a converged fit (the same to 4 digits as one FTOL fit of all, in 0.57 of the time)
SCREEN_FTOL = 5e-2
#: the converged refinement's relative cost change (scipy's ftol)
FTOL = 1e-6
#: the screening's Jacobian: a forward-difference one, then up to this many Broyden (rank-one secant) updates
#: before the next forward-difference one; the screening ends on a forward-difference Jacobian (its intervals
#: decide what is held), and the converged refinement uses forward differences only
SCREEN_BROYDEN = 2


# ----------------------------------------------------------------------------- the model on one run

class RunSimulator:
    """The type's compiled RK4 kernel driven by one run's position, prepared once."""

    def __init__(self, model, t: np.ndarray, x: np.ndarray, dt_max: float, label: str):
        self.model = model
        fs_dt = float(t[-1] - t[0]) / (t.size - 1)
        self.every = max(1, int(math.ceil(fs_dt / dt_max - 1e-9)))
        self.dt = fs_dt / self.every
        self.nsteps = (t.size - 1) * self.every
        self.kernels = solver_kernels(model)
        self.cp = Trajectory(t - t[0], x, label=label).compiled()
        self.x0 = max(float(x[0]), 0.0)
        self.out = np.zeros((t.size, len(model.columns)))
        self.cav = np.zeros(3)
        self.F_col = model.columns.index("F_N")

    def force(self, const) -> np.ndarray | None:
        y0 = np.array(self.model.initial_state(const, self.x0), dtype=float)
        self.cav[:] = (-1.0, 0.0, 0.0)
        status, rows, _ = self.kernels.rk4_kernel(const.array, self.cp.kind, self.cp.prm, self.cp.breaks,
                                                  self.cp.coefs, self.dt, self.nsteps, self.every, y0, self.out,
                                                  self.cav)
        if status == NONFINITE or rows < self.out.shape[0]:
            return None
        return self.out[:, self.F_col].copy()


@dataclasses.dataclass
class Problem:
    """Everything a worker needs to evaluate the cost (picklable)."""
    base: Any
    keys: tuple[str, ...]
    scales: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    runs: list[tuple[str, dict[str, float], np.ndarray, np.ndarray, np.ndarray, float | None]]  # ..., F, T [degC]
    dt_max: float

    def values(self, u: np.ndarray) -> dict[str, float]:
        return {k: float(v) for k, v in zip(self.keys, np.asarray(u) * self.scales, strict=True)}


class Evaluator:
    def __init__(self, problem: Problem):
        self.problem = problem
        self.model = model_of(problem.base)
        self.sims = [RunSimulator(self.model, t, x, problem.dt_max, name) for name, _, t, x, _, _ in problem.runs]
        self.weights = [1.0 / (max(float(np.ptp(F)), 1e-9) * math.sqrt(F.size)) for *_, F, _ in problem.runs]
        self.n_eval = 0
        self._last: tuple[np.ndarray, np.ndarray] | None = None
        self.jac0: tuple[np.ndarray, np.ndarray] | None = None     # (u, J) a caller already has: used once
        self.broyden = 0               # Broyden updates allowed between forward-difference Jacobians
        self._J: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None   # (u, r, J) of the last Jacobian
        self._n_broyden = 0
        self.jac_exact = False         # whether the last Jacobian is a forward-difference one (not a secant update)

    def params(self, u: np.ndarray, settings: Mapping[str, float] | None = None):
        vals = self.problem.values(u)
        vals.update(settings or {})
        return self.problem.base.replace(**vals)

    def forces(self, u: np.ndarray) -> list[np.ndarray | None]:
        out = []
        vals = self.problem.values(u)
        for (_, settings, *_, T), sim in zip(self.problem.runs, self.sims, strict=True):
            try:
                p = run_params(self.problem.base.replace(**vals, **settings), T)
                out.append(sim.force(self.model.constants(p)))
            except DamperlabError:
                out.append(None)          # a parameter combination the set's rules refuse: a poor point
        self.n_eval += 1
        return out

    def residual(self, u: np.ndarray) -> np.ndarray:
        parts = []
        for (_, _, _, _, F, _), w, Fm in zip(self.problem.runs, self.weights, self.forces(u), strict=True):
            parts.append(np.full(F.size, w * float(np.ptp(F))) if Fm is None else (Fm - F) * w)
        r = np.concatenate(parts)
        self._last = (np.array(u, dtype=float), r)
        return r

    def jac(self, u: np.ndarray) -> np.ndarray:
        """The forward-difference Jacobian at *u* (relative step 1e-3): the one the caller gave for this *u*
        (:attr:`jac0`, used once), else from the residual just evaluated at *u* (least_squares evaluates the
        residual at a point before it asks for the Jacobian there) plus one residual per parameter."""
        u = np.array(u, dtype=float)
        if self._last is not None and np.array_equal(self._last[0], u):
            r0 = self._last[1]
        else:
            r0 = self.residual(u)
        if self.jac0 is not None and np.max(np.abs(self.jac0[0] - u), initial=0.0) <= 1e-9:
            J, self._n_broyden = self.jac0[1], 0
            self.jac0 = None
        elif self.broyden and self._J is not None and self._n_broyden < self.broyden:
            u1, r1, J1 = self._J           # Broyden's update: J s = the residual's change along the step s
            step = u - u1
            ss = float(step @ step)
            J = J1 + np.outer(r0 - r1 - J1 @ step, step / ss) if ss > 0 else J1
            self._n_broyden += 1
        else:
            J, self._n_broyden = forward_jacobian(self, u, r0), 0
        self.jac_exact = self._n_broyden == 0
        self._J = (u, r0, J)
        return J


def solve_problem(problem: Problem, u0: np.ndarray, max_nfev: int, ftol: float = FTOL,
           jac0: np.ndarray | None = None, broyden: int = 0) -> dict[str, Any]:
    """Bounded least squares (trf) from *u0*; *jac0*: the Jacobian at *u0* when the caller has it (saves one
    evaluation per parameter); *broyden*: secant updates between forward-difference Jacobians. The returned
    Jacobian is a forward-difference one at the solution whatever it is; where secant updates were used and
    *ftol* asks for convergence, the solution is checked with it: a Gauss-Newton step on the parameters off
    their bounds that would still lower the cost by more than GN_CHECK of it restarts the fit from there
    with forward differences only (a secant Jacobian may stop the optimiser short)."""
    ev = Evaluator(problem)
    ev.broyden = broyden
    t0 = time.perf_counter()
    if jac0 is not None:
        ev.jac0 = (np.array(u0, dtype=float), jac0)
    u0 = np.clip(u0, problem.lo + 1e-12, problem.hi - 1e-12)
    nfev_left = max_nfev
    while True:
        sol = optimize.least_squares(ev.residual, u0, jac=ev.jac, bounds=(problem.lo, problem.hi), x_scale="jac",
                                     xtol=1e-5, ftol=ftol, gtol=1e-8, max_nfev=nfev_left, method="trf")
        jac = sol.jac
        if not (ev.jac_exact and ev._J is not None and np.array_equal(ev._J[0], sol.x)):
            jac = forward_jacobian(ev, np.array(sol.x, dtype=float), sol.fun)
        nfev_left -= int(sol.nfev)
        if not ev.broyden or ftol > FTOL or nfev_left < 5 or _gn_gain(problem, sol.x, jac, sol.fun) <= GN_CHECK:
            break
        ev.broyden = 0                 # not converged on the secant Jacobian: go on with forward differences
        ev.jac0 = (np.array(sol.x, dtype=float), jac)
        u0 = sol.x
    return {"u": sol.x, "cost": float(sol.cost), "jac": jac, "fun": sol.fun, "nfev": int(ev.n_eval),
            "status": int(sol.status), "time_s": time.perf_counter() - t0}


#: a converged fit: the Gauss-Newton step (forward-difference Jacobian, parameters off their bounds) would lower
#: the cost by at most this fraction of it
GN_CHECK = 1e-4


def _gn_gain(problem: Problem, u: np.ndarray, J: np.ndarray, r: np.ndarray) -> float:
    """The fraction of the cost 0.5 |r|^2 a Gauss-Newton step on the parameters off their bounds would remove."""
    free = ~((u <= problem.lo * 1.001 + 1e-12) | (u >= problem.hi * 0.999))
    cost = 0.5 * float(r @ r)
    if not free.any() or cost <= 0:
        return 0.0
    Jf = J[:, free]
    du, *_ = np.linalg.lstsq(Jf, -r, rcond=None)
    return 0.5 * float(np.sum((Jf @ du) ** 2)) / cost


def forward_jacobian(ev: Evaluator, u: np.ndarray, r0: np.ndarray, columns: Sequence[int] | None = None) -> np.ndarray:
    """Forward differences of the residual at *u* (relative step 1e-3): every column, or those of *columns*."""
    cols = list(range(u.size)) if columns is None else list(columns)
    J = np.empty((r0.size, len(cols)))
    for n, i in enumerate(cols):
        h = 1e-3 * max(abs(u[i]), 1e-2)
        up = u.copy()
        up[i] = min(u[i] + h, ev.problem.hi[i]) if u[i] + h <= ev.problem.hi[i] else u[i] - h
        J[:, n] = (ev.residual(up) - r0) / (up[i] - u[i])
    return J


def intervals(problem: Problem, u: np.ndarray, J: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(95 % half-widths in SI, correlation matrix) from the Jacobian at *u* (see the module docstring)."""
    n, k = r.size, u.size
    taus = []
    pos = 0
    for *_, F, _ in problem.runs:
        taus.append(correlation_time(r[pos:pos + F.size]))
        pos += F.size
    tau = float(np.mean(taus)) if taus else 1.0
    s2 = float(r @ r) / max(n - k, 1)
    JtJ = J.T @ J
    w, V = np.linalg.eigh(JtJ)
    w = np.maximum(w, max(float(w.max()), 1e-300) * 1e-14)
    cov = s2 * tau * (V / w) @ V.T
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    corr = cov / np.outer(np.where(sd > 0, sd, 1.0), np.where(sd > 0, sd, 1.0))
    t = stats.t.ppf(0.975, max(n / tau - k, 1.0))
    return t * sd * problem.scales, corr


# ----------------------------------------------------------------------------- lumped digressive initial guess

def _peaks(t: np.ndarray, x: np.ndarray, F: np.ndarray) -> tuple[float, float, float]:
    """(peak speed, damping force at the compression peak, at the rebound peak) [N]: F minus the static force."""
    v = np.gradient(x, t)
    vmax = float(np.percentile(np.abs(v), 99))
    comp, reb, rest = v > 0.9 * vmax, v < -0.9 * vmax, np.abs(v) < 0.05 * vmax
    F_static = float(np.median(F[rest])) if rest.any() else 0.0
    fc = float(np.median(F[comp])) - F_static if comp.any() else 0.0
    fr = float(np.median(F[reb])) - F_static if reb.any() else 0.0
    return vmax, fc, fr


def lumped_cvp(speeds: Sequence[float], forces: Sequence[float]) -> dict[str, float]:
    """F_d = c |v|^b fitted to (speed, damping force) pairs in logs: the lumped digressive CVP (b < 1).

    Parameters
    ----------
    speeds : sequence of float
        Speeds |v| [m/s].
    forces : sequence of float
        Damping forces at those speeds [N].

    Returns
    -------
    dict of str to float
        ``c`` [N*(s/m)^b] and ``b`` (dimensionless).
    """
    v = np.abs(np.asarray(speeds, float))
    f = np.abs(np.asarray(forces, float))
    ok = (v > 0) & (f > 0)
    if ok.sum() < 2 or np.ptp(np.log(v[ok])) <= 0:
        return {"c": float(np.median(f[ok]) / np.median(v[ok])) if ok.any() else 0.0, "b": 1.0}
    b, lnc = np.polyfit(np.log(v[ok]), np.log(f[ok]), 1)
    return {"c": float(math.exp(lnc)), "b": float(b)}


def initial_guess(ev: Evaluator, free: Sequence[Candidate], runs: Sequence[IdentRun]
                   ) -> tuple[np.ndarray, dict[str, dict[str, float]]]:
    # a parameter whose prior is 0 (no friction, no preload) starts at half its typical value, inside its bounds
    u = np.array([c.prior / c.scale if c.prior > 0 else 0.5 for c in free])
    Fp = ev.forces(u)
    meas = [_peaks(r.t, r.x, r.F) for r in runs]
    model = [_peaks(r.t, r.x, f) if f is not None else (m[0], math.nan, math.nan) for r, f, m in zip(runs, Fp, meas,
                                                                                                     strict=True)]
    lumped: dict[str, dict[str, float]] = {}
    v_top = max(m[0] for m in meas)
    for d, i, key in (("compression", 1, "D_wp"), ("rebound", 2, "D_wp_r")):
        lm = lumped_cvp([m[0] for m in meas], [m[i] for m in meas])
        lp = lumped_cvp([m[0] for m in model], [m[i] for m in model])
        lumped[d] = {"c_measured": lm["c"], "b_measured": lm["b"], "c_prior": lp["c"], "b_prior": lp["b"]}
        fm, fp = lm["c"] * v_top ** lm["b"], lp["c"] * v_top ** lp["b"]
        names = [c.key for c in free]
        if key in names and fm > 0 and fp > 0 and math.isfinite(fp):
            j = names.index(key)
            u[j] = float(np.clip(u[j] * (fp / fm) ** 0.25, ev.problem.lo[j] * 1.01, ev.problem.hi[j] * 0.99))
            lumped[d]["port_scale"] = float((fp / fm) ** 0.25)
    return u, lumped


def solve_all(tasks: list[tuple], workers: int) -> list[dict[str, Any]]:
    if workers <= 1 or len(tasks) <= 1:
        return [solve_problem(*t) for t in tasks]
    with cf.ProcessPoolExecutor(max_workers=min(workers, len(tasks))) as pool:
        return list(pool.map(solve_problem, *zip(*tasks, strict=True)))


def record_held(held: dict[str, str], free: Sequence[Candidate], problem: Problem, u: np.ndarray, ci: np.ndarray,
          bad: Sequence[int]) -> None:
    """Record why each of *bad* (indices into *free*) is held at its prior."""
    for j in bad:
        c = free[j]
        val = u[j] * c.scale
        on_bound = u[j] <= problem.lo[j] * 1.001 or u[j] >= problem.hi[j] * 0.999
        held[c.key] = (f"not identifiable by these runs (fitted {val:.4g} +- {ci[j]:.2g}, wider than "
                       f"{HOLD_REL_CI:.0%} of its value{', on its bound' if on_bound else ''}): held at the prior "
                       f"{c.prior:.4g}")


def record_held_pairs(pairs: dict[str, tuple[str, float]], free: Sequence[Candidate], corr: np.ndarray,
                bad: Sequence[int]) -> None:
    """Record, for each parameter that stays fitted, the one of *bad* (about to be held) it is most correlated with,
    where the correlation reaches PAIR_CORRELATION: the runs fix only a combination of the two, so the one that
    stays fitted carries the held one's share (an effective value, not identified)."""
    for k, c in enumerate(free):
        if k in bad:
            continue
        for j in bad:
            rho = float(np.nan_to_num(corr[j, k]))
            if abs(rho) >= PAIR_CORRELATION and abs(rho) > abs(pairs.get(c.key, ("", 0.0))[1]):
                pairs[c.key] = (free[j].key, rho)


#: the uncertainty of an outside quantity (:data:`OUTSIDE_KEYS`) that no run carries and --set does not give, as a
#: 95 % half-width of its value: the prior's value stands in for it, and a damper's gas charge, set with a workshop
#: gauge and left unstated, is not known better than a few per cent (the synthetic crank dyno's 150 psi is 3.4 %
#: above the bundled 10 bar)
NUISANCE_REL = 0.05
#: the uncertainty of a valve's change with speed held at the template's (scaled) value because the runs cover one
#: speed, as a 95 % half-width of its value: the template stands for an unknown damper's inside, which differs from
#: it by tens of per cent (the bundled sets' compression stacks alone span 0.25 to 0.85 MN/m)
TEMPLATE_REL = 0.25
#: a not-identifiable parameter whose correlation with another reaches this magnitude is reported with it as a
#: pair (the runs fix a combination of the two); below it, the interval is wide for want of sensitivity
PAIR_CORRELATION = 0.9


def nuisance_quantities(base, known: Mapping[str, Any], train: Sequence[IdentRun], held: Mapping[str, str],
              derived: Mapping[str, float], n_speeds: int) -> dict[str, tuple[float, float, str]]:
    """What is held at the prior without being known and moves the fitted values, by key: (value [SI], its relative
    uncertainty, why).

    The outside quantities (:data:`OUTSIDE_KEYS`) neither given with --set nor on any training run
    (:data:`NUISANCE_REL`), and, where the training runs cover fewer than :data:`MIN_SPEEDS` speeds, the valves'
    change with speed held for that (``Effective.shape``, :data:`TEMPLATE_REL`; those whose prior is 0 have no
    relative change and are left out). Candidates held because the runs do not see them are not: by the
    pre-screen or their own interval, the runs cannot tell their values apart, so neither can they move the
    fitted ones much (a held pair that trades within itself would, taken one at a time, move them without bound)."""
    out: dict[str, tuple[float, float, str]] = {}
    for key in OUTSIDE_KEYS:
        v = getattr(base, key, None)
        if key in known or any(key in r.settings for r in train) or not v:
            continue
        out[key] = (float(v), NUISANCE_REL, "outside")
    if n_speeds >= MIN_SPEEDS:
        return out
    for spec in CANDIDATES:
        if not spec.shape or spec.key not in held or spec.key in known:
            continue
        v = getattr(base, spec.key, None)
        v = derived.get(spec.key) if v is None else v
        if v is not None and math.isfinite(float(v)) and float(v) > 0:
            out[spec.key] = (float(v), TEMPLATE_REL, "held")
    return out


def nuisance_shift(problem: Problem, u: np.ndarray, J: np.ndarray, r: np.ndarray,
                    nuisance: Mapping[str, tuple[float, float, str]]) -> np.ndarray:
    """d ln(value) / d ln(q) of each fitted parameter (rows) for each held quantity q of *nuisance* (columns), the
    runs fixed.

    The linearised profile: where a held quantity q moves the residual by J_q dq, the fitted parameters follow by
    du = -(J^T J)^-1 J^T J_q dq (the least-squares optimum moves with q). J_q is the secant over q's own
    uncertainty (q times 1 + its relative uncertainty), not a 1e-3 difference: a quantity the runs hardly see would
    give a column of the kernel's round-off, which the fitted parameters' ill-conditioned directions amplify;
    directions whose singular value is below SINGULAR_FLOOR of the largest (what the runs do not fix at all, the
    fitted parameters' own collinear pairs) take no part."""
    n = len(nuisance)
    rel = np.array([q[1] for q in nuisance.values()])
    aug = dataclasses.replace(problem, keys=problem.keys + tuple(nuisance),
                              scales=np.concatenate([problem.scales, [q[0] for q in nuisance.values()]]),
                              lo=np.concatenate([problem.lo, np.zeros(n)]),
                              hi=np.concatenate([problem.hi, 1.0 + 2.0 * rel]))
    ev = Evaluator(aug)
    base_u = np.concatenate([u, np.ones(n)])   # a held quantity's u is its value over the prior's: du_q = d ln q
    Jq = np.empty((r.size, n))
    for m in range(n):
        up = base_u.copy()
        up[u.size + m] += rel[m]
        Jq[:, m] = (ev.residual(up) - r) / rel[m]
    du = -np.linalg.lstsq(J, Jq, rcond=SINGULAR_FLOOR)[0]
    return du / np.where(u != 0, u, np.inf)[:, None]


#: singular values of the Jacobian below this fraction of the largest are left out of the held quantities'
#: propagation (:func:`nuisance_shift`): combinations of the fitted parameters the runs do not fix (their own
#: intervals say so) would otherwise turn any small column into an arbitrarily large shift
SINGULAR_FLOOR = 1e-3


def correlated_partner(corr: np.ndarray, keys: Sequence[str], j: int) -> tuple[str, float] | None:
    """(key, correlation) of the parameter most correlated with parameter *j*, where it reaches PAIR_CORRELATION."""
    row = np.where(np.arange(len(keys)) == j, 0.0, np.abs(np.nan_to_num(corr[j])))
    if not row.size or row.max() < PAIR_CORRELATION:
        return None
    m = int(np.argmax(row))
    return keys[m], float(corr[j, m])


def not_identifiable_reason(key: str, partner: tuple[str, float, str] | None,
                             nuisance: Mapping[str, tuple[float, float, str]], prior_name: str) -> str:
    """Why *key* is not identifiable: the parameter it trades with (*partner*: key, number, "correlation", "held"
    or "elasticity"), or its interval."""
    if partner is None:
        return f"95 % interval wider than {IDENTIFIABLE_REL_CI:.0%} of its value"
    other, number, kind = partner
    if kind == "correlation":
        return f"trades with {other} (correlation {number:+.2f}): the runs fix a combination of the two, not {key}"
    if kind == "held":
        return (f"trades with {other} (correlation {number:+.2f}), which the runs could not fix and is held at the "
                f"prior: the runs fix a combination of the two, so {key} is an effective value, not identified")
    value, rel, why = nuisance[other]
    if why == "outside":
        return (f"trades with {other}, which no run carries and --set does not give (the prior {prior_name}'s "
                f"{value:.4g} stands in): 1 % on {other} moves {key} by {number:+.2g} %, so its interval holds "
                f"{rel:.0%} on {other}; give {other} with --set or map it from the file names")
    return (f"trades with {other}, which the runs cannot fix (held at the prior's {value:.4g}): 1 % on {other} moves "
            f"{key} by {number:+.2g} %, so its interval holds {rel:.0%} on {other}; the runs fix a combination of the "
            "two")


def restrict(problem: Problem, keep: Sequence[int]) -> Problem:
    keep = list(keep)
    return dataclasses.replace(problem, keys=tuple(problem.keys[j] for j in keep), scales=problem.scales[keep],
                               lo=problem.lo[keep], hi=problem.hi[keep])


def run_params(params, T_C: float | None):
    """*params* at a run's temperature *T_C* [degC] (:func:`damperlab.physics.temperature.params_at`: Walther's
    viscosity, the oil's expansion, the charge's pressure); None: *params* as they are (the set's viscosity).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    T_C : float or None
        The run's oil temperature [degC].
    """
    if T_C is None:
        return params
    return params_at(params, T_C)


def run_tuple(r: IdentRun, thermal: bool) -> tuple:
    return (r.name, r.settings, r.t, r.x, r.F, r.temperature_C if thermal else None)


def predict_runs(params, model, runs: Sequence[IdentRun], attr: str, thermal: bool = False) -> list[str]:
    """E_NRMS (5.7) of *params* on each run at the model's own step (stored in the run's *attr*), each run at its
    own temperature where *thermal*; the runs on which the model diverged."""
    failed: list[str] = []
    for r in runs:
        sim = RunSimulator(model, r.t, r.x, model.dt, r.name)
        p = params.replace(**r.settings) if r.settings else params
        p = run_params(p, r.temperature_C if thermal else None)
        F = sim.force(model.constants(p))
        if F is None:                  # the model diverged on this run: no E_NRMS (None), said in the warnings
            setattr(r, attr, None)
            failed.append(r.file)
            continue
        setattr(r, attr, float(e_nrms(r.F, F)))
        if attr == "e_nrms":
            r.F_model = F
    return failed



__all__ = ["RunSimulator", "Problem", "Evaluator", "solve_problem", "solve_all", "forward_jacobian", "intervals",
           "lumped_cvp", "initial_guess", "record_held", "record_held_pairs", "nuisance_quantities", "nuisance_shift",
           "correlated_partner", "not_identifiable_reason", "restrict", "run_params", "run_tuple", "predict_runs",
           "HOLD_REL_CI", "SCREEN_FTOL", "FTOL", "SCREEN_BROYDEN", "NUISANCE_REL", "TEMPLATE_REL", "PAIR_CORRELATION",
           "GN_CHECK", "SINGULAR_FLOOR"]
