"""Loss correlations of the flow-resistance coefficients, (4.35)/(4.36) and (4.38)/(4.39), fitted to per-run values.

    zeta^-2 = k * 64/Re * L/D + C1 + C2 * (a/a_t)^2

with L/D = L_wp/D_wp and a/a_t = a_v/a_t,v (4.40) for the shim-stack valves,
L/D = L_b/D_b and a/a_t = a_b/a_t,b (4.36) for the bleed. Given per-run
coefficients zeta_i at Reynolds numbers Re_i and area ratios r_i (Section 5.2),
k, C1, C2 >= 0 are found by bounded least squares on the relative misfit
zeta_model/zeta_i - 1 (every run weighs alike whatever its coefficient), with
95 % confidence intervals from the Jacobian and the coefficient of
determination R^2 of zeta, as the thesis quotes for (5.3)-(5.6).

A constant is called *identifiable* by a campaign when the half-width of its
95 % confidence interval is at most ``IDENTIFIABLE_REL_CI`` of its value.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy import optimize, stats

from ..errors import DamperlabError

#: a constant whose 95 % CI half-width is within this fraction of its value counts as identified
IDENTIFIABLE_REL_CI = 0.10
#: the four correlations: key suffix -> (description, equation)
CORRELATIONS = {"v_c": ("valve, compression", "(5.3)"), "v_r": ("valve, rebound", "(5.4)"),
                "b_c": ("bleed, compression", "(5.5)"), "b_r": ("bleed, rebound", "(5.6)")}
CONSTANTS = ("k", "C1", "C2")


def zeta_correlation(k: float, C1: float, C2: float, Re, ratio, L_over_D: float):
    """zeta = (k 64/Re L/D + C1 + C2 ratio^2)^-1/2, (4.33) with (4.35)/(4.36) or (4.38)/(4.39).

    Parameters
    ----------
    k : float
        Laminar (pipe-friction) factor (dimensionless).
    C1 : float
        Constant loss term (dimensionless).
    C2 : float
        Area-ratio loss factor (dimensionless).
    Re : array_like
        Reynolds number (4.30) (dimensionless).
    ratio : array_like
        Area ratio a/a_t (dimensionless).
    L_over_D : float
        Length over diameter of the passage (dimensionless).

    Returns
    -------
    numpy.ndarray
        The flow resistance coefficient zeta (dimensionless).
    """
    Re = np.asarray(Re, dtype=float)
    ratio = np.asarray(ratio, dtype=float)
    return 1.0 / np.sqrt(k * 64.0 / Re * L_over_D + C1 + C2 * ratio ** 2)


@dataclasses.dataclass(frozen=True)
class CorrelationFit:
    """k, C1, C2 of one correlation with 95 % CIs, R^2 and the data it was fitted to.

    Parameters
    ----------
    key : str
        The correlation: "v_c", "v_r" (valves, (5.3)-(5.4)), "b_c", "b_r" (bleed, (5.5)-(5.6)).
    values : dict of str to float
        The fitted constants k, C1, C2 (dimensionless).
    ci95 : dict of str to float
        Half-widths of their 95 % confidence intervals (dimensionless).
    r2 : float
        Coefficient of determination R^2 of zeta.
    L_over_D : float
        Length over diameter of the passage, L_wp/D_wp or L_b/D_b (dimensionless).
    Re : numpy.ndarray
        Reynolds numbers (4.30) of the runs fitted to (dimensionless).
    ratio : numpy.ndarray
        Area ratios of the runs, a_v/a_t,v (4.40) or a_b/a_t,b (4.36) (dimensionless).
    zeta : numpy.ndarray
        Per-run flow resistance coefficients (dimensionless).
    zeta_sigma : numpy.ndarray
        Per-run standard errors of *zeta*, from the run CIs (dimensionless).
    fixed : tuple of str
        Constants held at given values rather than fitted.
    """
    key: str                          # v_c, v_r, b_c, b_r
    values: dict[str, float]
    ci95: dict[str, float]
    r2: float
    L_over_D: float
    Re: np.ndarray = dataclasses.field(repr=False)
    ratio: np.ndarray = dataclasses.field(repr=False)
    zeta: np.ndarray = dataclasses.field(repr=False)
    zeta_sigma: np.ndarray = dataclasses.field(repr=False)     # per-run standard errors (from the run CIs)
    fixed: tuple[str, ...] = ()

    def predict(self, Re, ratio) -> np.ndarray:
        """zeta of the fitted correlation (:func:`zeta_correlation`) at Reynolds numbers *Re* and area ratios *ratio*.

        Parameters
        ----------
        Re : array_like
            Reynolds number (4.30) (dimensionless).
        ratio : array_like
            Area ratio a/a_t (dimensionless).
        """
        v = self.values
        return zeta_correlation(v["k"], v["C1"], v["C2"], Re, ratio, self.L_over_D)

    def rel_ci(self, name: str) -> float:
        """Half-width of the 95 % CI of constant *name* over its magnitude (inf for a zero value).

        Parameters
        ----------
        name : {"k", "C1", "C2"}
            The constant.
        """
        v = self.values[name]
        return math.inf if v == 0 else self.ci95[name] / abs(v)

    def identifiable(self, name: str) -> bool:
        """Whether constant *name* is fitted (not fixed) and its relative 95 % CI is within ``IDENTIFIABLE_REL_CI``.

        Parameters
        ----------
        name : {"k", "C1", "C2"}
            The constant.
        """
        return name not in self.fixed and self.rel_ci(name) <= IDENTIFIABLE_REL_CI

    def param_keys(self) -> dict[str, float]:
        """The parameter-set keys k_v_c, C1_v_c, ... of this correlation."""
        return {f"{n}_{self.key}": self.values[n] for n in CONSTANTS}

    def noise_share(self) -> float:
        """The share of the relative residual variance that the per-run estimation scatter explains.

        The expected variance of zeta_model/zeta_i - 1 from the run estimates'
        own uncertainty is mean (sigma_i/zeta_i)^2; a share near 1 means that
        the correlation explains the runs to within their noise, a small share that
        the correlation (the model) leaves a systematic misfit.
        """
        rel = self.predict(self.Re, self.ratio) / self.zeta - 1.0
        dof = max(self.zeta.size - (3 - len(self.fixed)), 1)
        observed = float(rel @ rel) / dof
        expected = float(np.mean((self.zeta_sigma / self.zeta) ** 2))
        return 1.0 if observed <= 0 else min(1.0, expected / observed)


def covariance_factor(J: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(J^T J)^-1 computed in relative parameters, so that a collinear direction gives a huge, not a hidden, variance.

    A pseudo-inverse would drop a null direction and report a small variance
    for constants the data cannot separate; instead eigenvalues are floored at
    1e-16 of the largest (double precision), which makes such variances enormous.
    """
    scale = np.where(np.abs(p) > 0, np.abs(p), 1.0)
    Js = J * scale
    w, V = np.linalg.eigh(Js.T @ Js)
    w = np.maximum(w, max(float(w.max()), 1e-300) * 1e-16)
    cov_rel = (V / w) @ V.T
    return cov_rel * np.outer(scale, scale)


def fit_correlation(key: str, Re, ratio, zeta, L_over_D: float, *, zeta_sigma=None,
                    fixed: dict[str, float] | None = None, x0: dict[str, float] | None = None) -> CorrelationFit:
    """Fit k, C1, C2 >= 0 of the correlation *key* to per-run coefficients (Figs. 5.3-5.5).

    *fixed* holds constants kept at given values (for a campaign that cannot
    identify them); *x0* are starting values (default: the thesis' orders).

    Parameters
    ----------
    key : str
        The correlation: "v_c", "v_r", "b_c" or "b_r".
    Re : array_like
        Reynolds numbers (4.30) of the runs, > 0 (dimensionless).
    ratio : array_like
        Area ratios a/a_t of the runs (dimensionless).
    zeta : array_like
        Per-run flow resistance coefficients, > 0 (dimensionless).
    L_over_D : float
        Length over diameter of the passage (dimensionless).
    zeta_sigma : array_like, optional
        Per-run standard errors of *zeta* (dimensionless).
    fixed : dict of str to float, optional
        Constants (k, C1, C2) kept at the given values.
    x0 : dict of str to float, optional
        Starting values of the free constants (None: a linear pre-fit of zeta^-2).
    """
    Re, ratio, zeta = (np.asarray(a, dtype=float) for a in (Re, ratio, zeta))
    if not (Re.shape == ratio.shape == zeta.shape) or Re.ndim != 1:
        raise DamperlabError(f"correlation {key}: Re, ratio and zeta must be 1-D arrays of one length")
    fixed = dict(fixed or {})
    free = [n for n in CONSTANTS if n not in fixed]
    if zeta.size < len(free) + 1:
        raise DamperlabError(f"correlation {key} ({CORRELATIONS.get(key, ('', ''))[0]}): {zeta.size} runs for "
                             f"{len(free)} constants; at least {len(free) + 1} are needed")
    bad = ~(np.isfinite(Re) & np.isfinite(ratio) & np.isfinite(zeta) & (Re > 0) & (zeta > 0))
    if bad.any():
        raise DamperlabError(f"correlation {key}: run {int(np.flatnonzero(bad)[0]) + 1} has a non-finite or "
                             f"non-positive Re, area ratio or zeta ({Re[bad][0]:g}, {ratio[bad][0]:g}, {zeta[bad][0]:g})")
    # linear pre-fit of zeta^-2 (exactly linear in k, C1, C2) for the starting values
    cols = {"k": 64.0 / Re * L_over_D, "C1": np.ones_like(Re), "C2": ratio ** 2}
    y = zeta ** -2.0 - sum(fixed[n] * cols[n] for n in fixed)
    A = np.column_stack([cols[n] / y for n in free])     # relative weighting
    lin, *_ = np.linalg.lstsq(A, np.ones_like(y), rcond=None)
    start = np.array([max(v, 1e-6) for v in lin]) if x0 is None else np.array([x0[n] for n in free])
    start = np.maximum(start, 1e-6)

    def model(p):
        vals = dict(fixed, **dict(zip(free, p, strict=False)))
        return zeta_correlation(vals["k"], vals["C1"], vals["C2"], Re, ratio, L_over_D)

    sol = optimize.least_squares(lambda p: model(p) / zeta - 1.0, start, bounds=(0.0, np.inf), x_scale=start,
                                 xtol=1e-12, ftol=1e-14, gtol=1e-14)
    r = sol.fun
    dof = max(zeta.size - len(free), 1)
    s2 = float(r @ r) / dof
    half = stats.t.ppf(0.975, dof) * np.sqrt(s2 * np.diag(covariance_factor(sol.jac, sol.x)))
    # a constant pushed onto its bound 0 is not an interior estimate: the data do not identify it
    half = np.where(sol.x <= 1e-9 * np.maximum(start, 1e-12), np.inf, half)
    values = dict(fixed, **{n: float(v) for n, v in zip(free, sol.x, strict=False)})
    ci = {n: 0.0 for n in fixed} | {n: float(h) for n, h in zip(free, half, strict=False)}
    pred = model(sol.x)
    ss_res = float(np.sum((zeta - pred) ** 2))
    ss_tot = float(np.sum((zeta - zeta.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan")
    sig = np.zeros_like(zeta) if zeta_sigma is None else np.asarray(zeta_sigma, dtype=float)
    return CorrelationFit(key, {n: values[n] for n in CONSTANTS}, {n: ci[n] for n in CONSTANTS}, r2, float(L_over_D),
                          Re, ratio, zeta, sig, tuple(fixed))


def fit_identified(key: str, Re, ratio, zeta, L_over_D: float, prior: dict[str, float], *, zeta_sigma=None,
                   threshold: float = IDENTIFIABLE_REL_CI) -> CorrelationFit:
    """:func:`fit_correlation`, then fix what the data cannot identify at its *prior* value and refit.

    While a free constant's 95 % CI exceeds *threshold* of its value, the worst
    one is held at the prior (the input damper's value) and the rest refitted:
    a constant the campaign cannot see is better left where it was than pushed
    onto a bound, where it would bias the others. At least one stays free.

    Parameters
    ----------
    key : str
        The correlation: "v_c", "v_r", "b_c" or "b_r".
    Re : array_like
        Reynolds numbers (4.30) of the runs (dimensionless).
    ratio : array_like
        Area ratios a/a_t of the runs (dimensionless).
    zeta : array_like
        Per-run flow resistance coefficients (dimensionless).
    L_over_D : float
        Length over diameter of the passage (dimensionless).
    prior : dict of str to float
        The input damper's k, C1, C2, at which unidentifiable constants are held.
    zeta_sigma : array_like, optional
        Per-run standard errors of *zeta* (dimensionless).
    threshold : float
        Largest 95 % CI half-width, as a fraction of the value, for a constant to stay free.
    """
    fixed: dict[str, float] = {}
    while True:
        fit = fit_correlation(key, Re, ratio, zeta, L_over_D, zeta_sigma=zeta_sigma, fixed=fixed)
        free = [n for n in CONSTANTS if n not in fixed]
        worst = max(free, key=fit.rel_ci)
        if len(free) == 1 or fit.rel_ci(worst) <= threshold:
            return fit
        fixed[worst] = float(prior[worst])


__all__ = ["zeta_correlation", "fit_correlation", "CorrelationFit", "CORRELATIONS",
           "IDENTIFIABLE_REL_CI"]
