"""Mixture density and effective bulk modulus, Appendix A."""
import math

import numpy as np
import pytest

from damperlab.physics.fluid import bulk_modulus, density_and_modulus, mass_fraction, mixture_density


def _args(p, f_m, beta_l=1.5e9):
    return (p, 890.0, beta_l, 1.25, f_m, 1.4, 101325.0)


@pytest.mark.parametrize("p", [2e4, 1e5, 1e6, 5e6, 2e7])
@pytest.mark.parametrize("f_m", [0.0, 7.4e-6, 7.4e-5, 1e-3])
def test_bulk_modulus_is_rho_over_drho_dp(p, f_m):
    # (A.16) against rho / (d rho/dp) of (A.12) by a central difference; the step dp = 1e-4 p
    # gives a truncation error ~ (dp/p)^2 ~ 1e-8 and round-off ~ 1e-16/1e-4 ~ 1e-12: 1e-6 is safe.
    dp = 1e-4 * p
    drho = (mixture_density(*_args(p + dp, f_m)) - mixture_density(*_args(p - dp, f_m))) / (2 * dp)
    beta_fd = mixture_density(*_args(p, f_m)) / drho
    assert bulk_modulus(*_args(p, f_m)) == pytest.approx(beta_fd, rel=1e-6)
    rho, beta, s = density_and_modulus(*_args(p, f_m))
    assert rho == pytest.approx(mixture_density(*_args(p, f_m)), rel=1e-12)   # same formula, other code path
    assert beta == pytest.approx(bulk_modulus(*_args(p, f_m)), rel=1e-12)
    assert s == pytest.approx((101325.0 / p) ** (1 / 1.4), rel=1e-12)


@pytest.mark.parametrize("p", [1e5, 1e6, 1e7])
def test_degassed_oil_has_the_liquid_bulk_modulus(p):
    # f_v = 0 (f_m = 0): beta = rho_l / (d rho_l/dp) = beta_l + (p - p_0) exactly for (A.5);
    # the thesis states beta_mix = beta_l (Fig. A.2), true to (p - p0)/beta_l < 1 %.
    beta = bulk_modulus(*_args(p, 0.0))
    assert beta == pytest.approx(1.5e9 + (p - 101325.0), rel=1e-12)
    assert beta == pytest.approx(1.5e9, rel=0.01)


def test_mass_fraction_of_the_thesis():
    # Section 4.1: 5 % by volume is 7.4e-3 % by mass at atmospheric pressure (A.13)
    assert mass_fraction(0.05, 1.25, 890.0) == pytest.approx(7.4e-5, rel=0.01)


def test_gas_volume_fraction_is_recovered_at_p0():
    # independent: at p_0 the gas occupies f_m/rho_gas0 of the specific volume 1/rho; that share is f_v
    f_v = 0.05
    f_m = mass_fraction(f_v, 1.25, 890.0)
    rho = mixture_density(*_args(101325.0, f_m))
    assert (f_m / 1.25) * rho == pytest.approx(f_v, rel=1e-12)


def test_gas_makes_the_mixture_softer_at_low_pressure():
    # Fig. A.2: beta/beta_l falls with gas content and rises with pressure
    f_m = mass_fraction(0.05, 1.25, 890.0)
    betas = [bulk_modulus(*_args(p, f_m)) for p in np.geomspace(1e5, 1e7, 8)]
    assert np.all(np.diff(betas) > 0)
    # independent derivation: compliances add by volume fraction, 1/beta = phi/(kappa p) + (1-phi)/beta_l(p)
    # with the gas volume fraction phi of the mixture at p and beta_l(p) = beta_l + p - p_0 from (A.5)
    for p in (2e5, 1e6, 5e6):
        gas = 0.05 * (101325.0 / p) ** (1 / 1.4)            # gas volume per unit mixture volume at p_0
        liquid = 0.95 / (1 + (p - 101325.0) / 1.5e9)
        phi = gas / (gas + liquid)
        exact = 1.0 / (phi / (1.4 * p) + (1 - phi) / (1.5e9 + p - 101325.0))
        assert bulk_modulus(*_args(p, f_m)) == pytest.approx(exact, rel=1e-9)     # round-off only
    assert bulk_modulus(*_args(1e6, f_m)) == pytest.approx(1.26e8, rel=0.01)      # about 8 % of beta_l at 1 MPa
    assert not math.isnan(bulk_modulus(*_args(1e3, f_m)))


@pytest.mark.parametrize("p", [2e3, 1e5, 1e6, 5e6, 3e7])
def test_model_chamber_state_uses_the_sets_fluid(p, baseline):
    # monotube._chamber reads its constant factors from the constants vector: they must be the
    # set's fluid (same algebra, factors rounded differently: 1e-13)
    from damperlab.models.monotube_emulsion import _chamber
    from damperlab.models import constants_of
    P = baseline
    rho, beta, inv_s, spec, inv_p = _chamber(p, constants_of(P).array)
    assert (rho, beta, inv_s) == pytest.approx(density_and_modulus(p, P.rho_l0, P.beta_l, P.rho_gas0, P.f_m,
                                                                   P.kappa, P.p_0), rel=1e-13)
    assert rho == pytest.approx(mixture_density(p, P.rho_l0, P.beta_l, P.rho_gas0, P.f_m, P.kappa, P.p_0), rel=1e-12)
    assert spec * rho == pytest.approx(1.0, rel=1e-14) and inv_p * p == pytest.approx(1.0, rel=1e-14)
