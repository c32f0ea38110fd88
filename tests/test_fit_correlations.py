"""Loss correlations (4.35)/(4.36), (4.38)/(4.39): the formula against the model's flow law, and the fits."""
from __future__ import annotations

import math

import numpy as np
import pytest

from damperlab.errors import DamperlabError
from damperlab.fit.correlations import fit_correlation, fit_identified, zeta_correlation
from damperlab.physics.valves import flow_from_dp, reynolds


def test_correlation_is_the_flow_law_of_the_model():
    """zeta of (4.33) at the Re of the model's own flow equals the correlation, for laminar to turbulent flow."""
    a, D, L, mu, rho = 4.9e-6, 2.5e-3, 20e-3, 0.02, 890.0
    k, sumK = 6.2, 3.4 + 0.48 * 2.4 ** 2
    for dp in (2e3, 5e4, 1e6, 6e6):
        Q = flow_from_dp(dp, a, rho, mu, D, L, k, sumK)
        Re = reynolds(Q, a, rho, D, mu)
        zeta = Q / (a * math.sqrt(2 * dp / rho))
        # same equation solved two ways: round-off only
        assert zeta == pytest.approx(float(zeta_correlation(k, 3.4, 0.48, Re, 2.4, L / D)), rel=1e-10)


def _data(rng=None, n=12, noise=0.0):
    Re = np.geomspace(50, 5000, n)
    ratio = np.geomspace(100, 10, n) * (1 + 0.3 * np.sin(np.arange(n)))
    z = zeta_correlation(1.5, 12.0, 0.14, Re, ratio, 3.1)
    if noise:
        z = z * (1 + noise * rng.standard_normal(n))
    return Re, ratio, z


def test_exact_data_recovers_the_constants():
    Re, ratio, z = _data()
    fit = fit_correlation("v_c", Re, ratio, z, 3.1)
    for name, true in (("k", 1.5), ("C1", 12.0), ("C2", 0.14)):
        assert fit.values[name] == pytest.approx(true, rel=1e-6)       # noise-free: optimiser tolerance only
    assert fit.r2 == pytest.approx(1.0, abs=1e-12)


def test_confidence_intervals_cover_the_truth_under_noise():
    """With 0.05 % scatter, about 95 % of the intervals hold the truth; over 40 draws at least 32 of 40 per constant.

    (At this design k's interval is about +-0.5 to 1 around 1.5 at 0.05 % scatter; at 0.5 % scatter k falls onto its bound 0.)
    """
    rng = np.random.default_rng(3)
    hits = {"k": 0, "C1": 0, "C2": 0}
    draws = 40
    for _ in range(draws):
        Re, ratio, z = _data(rng, noise=0.0005)
        fit = fit_correlation("v_c", Re, ratio, z, 3.1)
        for name, true in (("k", 1.5), ("C1", 12.0), ("C2", 0.14)):
            hits[name] += abs(fit.values[name] - true) <= fit.ci95[name]
    # binomial(40, 0.95): P(hits < 33) is about 1 %, so 32 leaves room for an unlucky seed only
    assert min(hits.values()) >= 32, hits


def test_unidentifiable_constant_is_kept_at_the_prior():
    """At one Re the k-term and C1 are collinear: one of the pair is held at its prior, the fit stays exact.

    Which of the two is held is decided by intervals that are both unbounded (a collinear pair), so it flips
    with the last bits of the linear algebra from one machine to another (issue 27, finding 12): the test asserts
    only what does not depend on that choice.
    """
    ratio = np.geomspace(30, 3, 6)
    Re = np.full(6, 800.0)
    L_over_D = 8.0
    z_true = zeta_correlation(2.0, 5.0, 0.3, Re, ratio, L_over_D)
    scatter = 1e-4 * np.cos(np.arange(6))           # a little scatter so that the covariance is finite
    z = z_true * (1 + scatter)
    prior = {"k": 3.0, "C1": 1.0, "C2": 1.0}
    fit = fit_identified("b_c", Re, ratio, z, L_over_D, prior)
    # exactly one of the collinear pair is held, at its prior value; C2 (the ratio term) is fitted
    held = [n for n in ("k", "C1") if n in fit.fixed]
    assert len(held) == 1 and "C2" not in fit.fixed, fit.fixed
    assert fit.values[held[0]] == prior[held[0]]
    # the data fix the sum C1 + k 64/Re L/D (the pair's common column at one Re), whichever of the two is held;
    # the 1e-4 scatter moves the sum and C2 by about its own size (1.4e-4 and 4e-5 measured, either one held),
    # so 1e-3 is ten times the scatter
    lam = 64 / 800 * L_over_D
    assert fit.values["C1"] + fit.values["k"] * lam == pytest.approx(5.0 + 2.0 * lam, rel=1e-3)
    assert fit.values["C2"] == pytest.approx(0.3, rel=1e-3)
    # the fit is exact: with either constant held, a point of the family reproduces z_true (the other constant
    # takes up the held one's share of the sum and stays > 0), so the least-squares residual cannot exceed that
    # point's, the scatter itself (|z_true / z - 1| summed in squares); 1 % slack for the optimiser's ftol 1e-14
    # and the residual's second order in the scatter
    r_fit = fit.predict(Re, ratio) / z - 1.0
    r_truth = z_true / z - 1.0
    assert float(r_fit @ r_fit) <= 1.01 * float(r_truth @ r_truth)


def test_bad_input_names_the_correlation():
    Re, ratio, z = _data(n=3)
    with pytest.raises(DamperlabError, match="3 runs for 3 constants"):
        fit_correlation("b_r", Re, ratio, z, 8.0)
    Re, ratio, z = _data(n=6)
    z[2] = np.nan
    with pytest.raises(DamperlabError, match="run 3"):
        fit_correlation("b_r", Re, ratio, z, 8.0)
