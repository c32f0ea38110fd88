"""What the runs of an identification can fix (:func:`damperlab.fit.identification.identify`, step 4).

95 % confidence intervals from the Jacobian (:func:`intervals`); a parameter whose half-width exceeds
:data:`HOLD_REL_CI` of its value is held at its prior (:func:`record_held`), one that traded with it noted
(:func:`record_held_pairs`); what is held at the prior without being known (:func:`nuisance_quantities`) is
propagated into the intervals through the fitted values' shift with it (:func:`nuisance_shift`, a linearised
profile); a parameter that is not identifiable is reported with the one it trades with
(:func:`correlated_partner`, :func:`not_identifiable_reason`).
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy import stats

from .correlations import IDENTIFIABLE_REL_CI
from .effective import CANDIDATES, MIN_SPEEDS, OUTSIDE_KEYS, Candidate
from .identify_problem import Evaluator, Problem
from .identify_runs import IdentRun
from .perrun import correlation_time

#: a parameter whose 95 % half-width at the optimum exceeds this fraction of its value cannot be told from the
#: runs (its size is unknown): it is held at its prior and the rest refitted; between IDENTIFIABLE_REL_CI and
#: this it stays fitted, reported as not identifiable (with the parameter it trades with, where one is correlated)
HOLD_REL_CI = 0.5


def intervals(problem: Problem, u: np.ndarray, J: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(95 % half-widths in SI, correlation matrix) from the Jacobian at *u*.

    The covariance s^2 tau (J^T J)^-1, tau the residuals' correlation time (as :mod:`damperlab.fit.perrun`),
    with Student's t at n / tau - k degrees of freedom.

    Parameters
    ----------
    problem : Problem
        The problem (its runs and scales).
    u : numpy.ndarray
        The optimum (scaled unknowns).
    J : numpy.ndarray
        The Jacobian at *u*.
    r : numpy.ndarray
        The residuals at *u*.
    """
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


def record_held(held: dict[str, str], free: Sequence[Candidate], problem: Problem, u: np.ndarray, ci: np.ndarray,
                bad: Sequence[int]) -> None:
    """Record in *held* why each of *bad* (indices into *free*) is held at its prior.

    Parameters
    ----------
    held : dict of str to str
        Key -> reason, updated.
    free : sequence of Candidate
        The fitted candidates, in the problem's order.
    problem : Problem
        The problem (its bounds).
    u : numpy.ndarray
        The optimum (scaled unknowns).
    ci : numpy.ndarray
        The 95 % half-widths (SI).
    bad : sequence of int
        The candidates about to be held.
    """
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
    stays fitted carries the held one's share (an effective value, not identified).

    Parameters
    ----------
    pairs : dict
        Fitted key -> (held key, correlation), updated.
    free : sequence of Candidate
        The fitted candidates, in the problem's order.
    corr : numpy.ndarray
        Their correlation matrix.
    bad : sequence of int
        The candidates about to be held.
    """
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
    fitted ones much (a held pair that trades within itself would, taken one at a time, move them without bound).

    Parameters
    ----------
    base : DamperParams
        The prior (scaled, with the given values).
    known : mapping
        The ``--set`` values.
    train : sequence of IdentRun
        The training runs.
    held : mapping of str to str
        The keys held at the prior, with the reason.
    derived : mapping of str to float
        The model's derived quantities of *base*.
    n_speeds : int
        Distinct peak speeds of the training runs.
    """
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
    fitted parameters' own collinear pairs) take no part.

    Parameters
    ----------
    problem : Problem
        The problem.
    u : numpy.ndarray
        The optimum (scaled unknowns).
    J : numpy.ndarray
        The Jacobian at *u*.
    r : numpy.ndarray
        The residuals at *u*.
    nuisance : mapping
        Key -> (value [SI], relative uncertainty, why), :func:`nuisance_quantities`.
    """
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
    """(key, correlation) of the parameter most correlated with parameter *j*, where it reaches PAIR_CORRELATION.

    Parameters
    ----------
    corr : numpy.ndarray
        The correlation matrix.
    keys : sequence of str
        The parameters of its rows.
    j : int
        The parameter's row.
    """
    row = np.where(np.arange(len(keys)) == j, 0.0, np.abs(np.nan_to_num(corr[j])))
    if not row.size or row.max() < PAIR_CORRELATION:
        return None
    m = int(np.argmax(row))
    return keys[m], float(corr[j, m])


def not_identifiable_reason(key: str, partner: tuple[str, float, str] | None,
                            nuisance: Mapping[str, tuple[float, float, str]], prior_name: str) -> str:
    """Why *key* is not identifiable: the parameter it trades with (*partner*: key, number, "correlation", "held"
    or "elasticity"), or its interval.

    Parameters
    ----------
    key : str
        The parameter.
    partner : tuple, optional
        (key, correlation or elasticity, "correlation", "held" or "elasticity"), or None.
    nuisance : mapping
        The held quantities, :func:`nuisance_quantities`.
    prior_name : str
        Name of the prior set.
    """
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


__all__ = ["intervals", "record_held", "record_held_pairs", "nuisance_quantities", "nuisance_shift",
           "correlated_partner", "not_identifiable_reason", "HOLD_REL_CI", "NUISANCE_REL", "TEMPLATE_REL",
           "PAIR_CORRELATION", "SINGULAR_FLOOR"]
