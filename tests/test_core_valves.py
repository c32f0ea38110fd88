"""Flow laws of the bleed needle and the shim-stack valves, Sections 4.4-4.6."""
import math

import numpy as np
import pytest

from damperlab.physics.valves import (bleed_flow, constant_zeta_flow, flow_from_dp, needle_throttle_area,
                                      valve_flow)


def _loss(Q, a, rho, mu, D, L, k, sum_K):
    """(4.32) evaluated forward: dp from Q."""
    v = Q / a
    Re = rho * v * D / mu
    return (k * 64.0 / Re * L / D + sum_K) * rho * v * v / 2.0


@pytest.mark.parametrize("dp", [1e2, 1e4, 1e6, 5e6, 3e7])
@pytest.mark.parametrize("k,sum_K", [(1.48, 12.35), (8.92, 3.1), (1.11, 3.01 + 1e4), (50.0, 0.69)])
def test_flow_solution_satisfies_the_loss_law(dp, k, sum_K):
    a, rho, mu, D, L = 3 * math.pi * 0.002 ** 2 / 4, 880.0, 0.02, 0.002, 0.012
    Q = flow_from_dp(dp, a, rho, mu, D, L, k, sum_K)
    # the quadratic is solved in closed form: only round-off remains, 1e-9 is the bound
    assert _loss(Q, a, rho, mu, D, L, k, sum_K) == pytest.approx(dp, rel=1e-9)
    # Algorithm 1, line 13: the textbook root; equal to the stable form (cancellation ~1e-10 at worst here)
    b = k * 64 * a * mu / (rho * D) * L / D
    q_alg1 = (-b + math.sqrt(b * b + 4 * a * a * 2 / rho * sum_K * dp)) / (2 * sum_K)
    assert Q == pytest.approx(q_alg1, rel=1e-6)


def test_closed_needle_passes_nothing_and_area_is_monotone_and_capped():
    D_b, pitch, theta = 0.0025, 0.0005, math.radians(70)
    assert needle_throttle_area(0, pitch, theta, D_b) == 0.0
    assert bleed_flow(1e6, 880.0, 0.02, math.pi * D_b ** 2 / 4, 0.0, D_b, 0.02, 8.92, 2.646, 0.485) == 0.0
    areas = np.array([needle_throttle_area(n, pitch, theta, D_b) for n in range(0, 44)])
    assert np.all(np.diff(areas) > 0)          # opens with every click up to the cap (reached at 42.8 clicks)
    a_b = math.pi * D_b ** 2 / 4
    assert areas.max() <= a_b * (1 + 1e-12)
    # beyond the cap (a needle screwed further out) the area stays a_b
    assert needle_throttle_area(60, pitch, theta, D_b) == pytest.approx(a_b, rel=1e-15)
    # Table 4.1 formula below the cap, recomputed here
    z = 20 / 12 * pitch
    assert areas[20] == pytest.approx(math.pi * (D_b * z * math.tan(theta / 2) - (z * math.tan(theta / 2)) ** 2), rel=1e-12)


def test_valve_lift_and_throttle_area():
    # (B.6) y = dp a_v / k_s and (4.40) a_t = frac pi D_v y enter sum K through (a_v/a_t)^2 (4.39)
    dp, a_v, k_s, D_v, frac = 1e6, 6 * math.pi * 0.00384 ** 2 / 4, 0.848e6, 0.03, 2 / 3
    Q, y = valve_flow(dp, 880.0, 0.02, a_v, 0.00384, 0.012, D_v, frac, k_s, 1.48, 12.35, 0.138)
    assert y == pytest.approx(dp * a_v / k_s, rel=1e-14)       # fast-math kernel against Python: last bits
    sum_K = 12.35 + 0.138 * (a_v / (frac * math.pi * D_v * y)) ** 2
    assert Q == pytest.approx(flow_from_dp(dp, a_v, 880.0, 0.02, 0.00384, 0.012, 1.48, sum_K), rel=1e-12)
    assert valve_flow(0.0, 880.0, 0.02, a_v, 0.00384, 0.012, D_v, frac, k_s, 1.48, 12.35, 0.138) == (0.0, 0.0)


def test_valve_flow_grows_with_pressure_and_stays_finite_near_zero():
    a_v = 6 * math.pi * 0.00384 ** 2 / 4
    qs = [valve_flow(dp, 880.0, 0.02, a_v, 0.00384, 0.012, 0.03, 2 / 3, 0.848e6, 1.48, 12.35, 0.138)[0]
          for dp in np.geomspace(1e-3, 1e7, 30)]
    assert np.all(np.isfinite(qs)) and np.all(np.diff(qs) > 0)


def test_constant_zeta_law():
    a, rho, zeta = 1e-5, 880.0, 0.6
    for dp in (2e3, 1e5, 4e6):            # above the 1 kPa linearisation: exactly (4.33)
        assert constant_zeta_flow(dp, a, rho, zeta, 1e3) == pytest.approx(a * zeta * math.sqrt(2 / rho * dp), rel=1e-14)
    # below it: the secant through the origin, continuous at dp_lin
    assert constant_zeta_flow(1e3 * (1 - 1e-12), a, rho, zeta, 1e3) == pytest.approx(
        constant_zeta_flow(1e3, a, rho, zeta, 1e3), rel=1e-9)
    assert constant_zeta_flow(0.0, a, rho, zeta, 1e3) == 0.0
