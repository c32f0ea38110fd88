"""The estimation problem of an identification (:func:`damperlab.fit.identification.identify`).

The type's compiled RK4 kernel driven by each run's filtered position (:class:`RunSimulator`), the bounded
least-squares problem on the candidates (:class:`Problem`: keys, scales, bounds, runs) and its cost, the runs'
weighted force residuals (:class:`Evaluator`), its solution from a start (:func:`solve_problem`, several in worker
processes: :func:`solve_all`), the lumped digressive initial guess (:func:`initial_guess`) and the E_NRMS (5.7) of
a damper on the runs (:func:`predict_runs`). What the runs can identify is :mod:`damperlab.fit.identifiability`.
"""
from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy import optimize

from ..analysis.metrics import e_nrms
from ..errors import DamperlabError
from ..excitation import Trajectory
from ..models import model_of
from ..physics.temperature import params_at
from ..solve.kernels import NONFINITE, solver_kernels
from .effective import Candidate
from .identify_runs import IdentRun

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

# the fit runs every model at its own RK4 step (``model.dt``): a coarser step looked harmless on the bundled sets
# without friction, but with 40 N of Coulomb friction (tanh over 1 mm/s) the twin-tube at 5e-5 s instead of
# 1e-5 s is off by 150 N on average (measured), which the fit then absorbs into the parameters
class RunSimulator:
    """The type's compiled RK4 kernel driven by one run's position, prepared once.

    Parameters
    ----------
    model : DamperModel
        The damper type's model.
    t : numpy.ndarray
        The run's sample times [s], evenly spaced.
    x : numpy.ndarray
        The run's filtered rod position [m].
    dt_max : float
        Largest RK4 step [s]: each sample interval is cut into as many steps as that needs.
    label : str
        The run's name (for messages).
    """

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
        """The model's force at the run's samples [N], or None where the integration diverged.

        Parameters
        ----------
        const : Constants
            The model's constants (``model.constants(params)``).
        """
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
    """Everything a worker needs to evaluate the cost (picklable): the fitted keys, their scales and bounds.

    Parameters
    ----------
    base : DamperParams
        The damper set the fitted values replace keys of.
    keys : tuple of str
        The fitted keys.
    scales : numpy.ndarray
        Each key's scale: the optimiser's unknown u is the value over it.
    lo, hi : numpy.ndarray
        Bounds of u.
    runs : list of tuple
        Per training run: (name, settings, t [s], x [m], F [N], temperature [degC] or None), :func:`run_tuple`.
    dt_max : float
        The model's own RK4 step [s].
    """
    base: Any
    keys: tuple[str, ...]
    scales: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    runs: list[tuple[str, dict[str, float], np.ndarray, np.ndarray, np.ndarray, float | None]]  # ..., F, T [degC]
    dt_max: float

    def values(self, u: np.ndarray) -> dict[str, float]:
        """The fitted keys' values (SI) at *u*.

        Parameters
        ----------
        u : numpy.ndarray
            The scaled unknowns.
        """
        return {k: float(v) for k, v in zip(self.keys, np.asarray(u) * self.scales, strict=True)}


class Evaluator:
    """The cost of a :class:`Problem`: each training run's weighted force residual, the runs' simulators built once.

    Each run is weighed by 1 / (its force range * sqrt(samples)), so that the cost is the sum of the runs'
    E_NRMS^2 (5.7); :meth:`jac` gives forward-difference or Broyden Jacobians (:attr:`broyden`).

    Parameters
    ----------
    problem : Problem
        The problem to evaluate.
    """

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
        """The damper set at *u*, with *settings* (a run's own) applied.

        Parameters
        ----------
        u : numpy.ndarray
            The scaled unknowns.
        settings : mapping, optional
            Settings to apply on top (SI).
        """
        vals = self.problem.values(u)
        vals.update(settings or {})
        return self.problem.base.replace(**vals)

    def forces(self, u: np.ndarray) -> list[np.ndarray | None]:
        """The model's force on each run at *u* [N] (None: diverged, or values the set's rules refuse).

        Parameters
        ----------
        u : numpy.ndarray
            The scaled unknowns.
        """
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
        """The weighted residuals of every run at *u*, concatenated (a diverged run: its full range).

        Parameters
        ----------
        u : numpy.ndarray
            The scaled unknowns.
        """
        parts = []
        for (_, _, _, _, F, _), w, Fm in zip(self.problem.runs, self.weights, self.forces(u), strict=True):
            parts.append(np.full(F.size, w * float(np.ptp(F))) if Fm is None else (Fm - F) * w)
        r = np.concatenate(parts)
        self._last = (np.array(u, dtype=float), r)
        return r

    def jac(self, u: np.ndarray) -> np.ndarray:
        """The forward-difference Jacobian at *u* (relative step 1e-3): the one the caller gave for this *u*
        (:attr:`jac0`, used once), else from the residual just evaluated at *u* (least_squares evaluates the
        residual at a point before it asks for the Jacobian there) plus one residual per parameter.

        Parameters
        ----------
        u : numpy.ndarray
            The scaled unknowns.
        """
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
    with forward differences only (a secant Jacobian may stop the optimiser short).

    Parameters
    ----------
    problem : Problem
        The problem.
    u0 : numpy.ndarray
        The start (scaled unknowns).
    max_nfev : int
        Most function evaluations.
    ftol : float
        Relative cost change that stops the fit (scipy's ftol).
    jac0 : numpy.ndarray, optional
        The Jacobian at *u0*, when the caller has it.
    broyden : int
        Broyden updates allowed between forward-difference Jacobians.

    Returns
    -------
    dict
        ``u``, ``cost``, ``jac``, ``fun`` (the residuals), ``nfev``, ``status`` and ``time_s``.
    """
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


def forward_jacobian(ev: Evaluator, u: np.ndarray, r0: np.ndarray,
                     columns: Sequence[int] | None = None) -> np.ndarray:
    """Forward differences of the residual at *u* (relative step 1e-3): every column, or those of *columns*.

    Parameters
    ----------
    ev : Evaluator
        The cost.
    u : numpy.ndarray
        The point (scaled unknowns).
    r0 : numpy.ndarray
        The residuals at *u*.
    columns : sequence of int, optional
        The unknowns to differentiate by (None: all).
    """
    cols = list(range(u.size)) if columns is None else list(columns)
    J = np.empty((r0.size, len(cols)))
    for n, i in enumerate(cols):
        h = 1e-3 * max(abs(u[i]), 1e-2)
        up = u.copy()
        up[i] = min(u[i] + h, ev.problem.hi[i]) if u[i] + h <= ev.problem.hi[i] else u[i] - h
        J[:, n] = (ev.residual(up) - r0) / (up[i] - u[i])
    return J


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
    """(start u, lumped CVPs by direction): the priors, the port diameters scaled by the measured to prior force
    ratio at the top speed to the power -1/4 (a turbulent port: dp ~ Q^2 / a^2 ~ D^-4).

    Parameters
    ----------
    ev : Evaluator
        The cost of the problem on the training runs.
    free : sequence of Candidate
        The fitted candidates, in the problem's order.
    runs : sequence of IdentRun
        The training runs.
    """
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
    """:func:`solve_problem` on each of *tasks* (its arguments), in worker processes where *workers* > 1.

    Parameters
    ----------
    tasks : list of tuple
        The arguments of each :func:`solve_problem`.
    workers : int
        Worker processes.
    """
    if workers <= 1 or len(tasks) <= 1:
        return [solve_problem(*t) for t in tasks]
    with cf.ProcessPoolExecutor(max_workers=min(workers, len(tasks))) as pool:
        return list(pool.map(solve_problem, *zip(*tasks, strict=True)))


def restrict(problem: Problem, keep: Sequence[int]) -> Problem:
    """*problem* on the unknowns *keep* only (the others held).

    Parameters
    ----------
    problem : Problem
        The problem.
    keep : sequence of int
        Indices of the unknowns kept.
    """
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
    """A run as :attr:`Problem.runs` holds it: (name, settings, t, x, F, temperature [degC] or None).

    Parameters
    ----------
    r : IdentRun
        The run.
    thermal : bool
        Whether the run is modelled at its own temperature.
    """
    return (r.name, r.settings, r.t, r.x, r.F, r.temperature_C if thermal else None)


def predict_runs(params, model, runs: Sequence[IdentRun], attr: str, thermal: bool = False) -> list[str]:
    """E_NRMS (5.7) of *params* on each run at the model's own step (stored in the run's *attr*), each run at its
    own temperature where *thermal*; the runs on which the model diverged.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    model : DamperModel
        Its model.
    runs : sequence of IdentRun
        The runs.
    attr : str
        The run attribute that takes the E_NRMS ("e_nrms" also stores the force in ``F_model``).
    thermal : bool
        Whether each run is modelled at its own temperature.
    """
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


__all__ = ["RunSimulator", "Problem", "Evaluator", "solve_problem", "solve_all", "forward_jacobian", "lumped_cvp",
           "initial_guess", "restrict", "run_params", "run_tuple", "predict_runs", "SCREEN_FTOL", "FTOL",
           "SCREEN_BROYDEN", "GN_CHECK"]
