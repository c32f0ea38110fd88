"""Single shims against plate solutions derived independently here (Appendix B, Young & Budynas Table 11.2)."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from damperlab.params.stack import Shim, Stack

from damperlab.physics.plate import annular_plate_deflection, ring_load_deflections

from damperlab.physics.shimstack import solve_stack, stack_stiffness

E, NU = 206e9, 0.30

# the linear plate solver's algebra is checked at lifts far beyond one shim thickness on purpose (Appendix B's
# equations are linear in dp whatever their physical range); the lift warning it then raises is tested in
# tests/test_shimstack_cli.py
pytestmark = pytest.mark.filterwarnings("ignore::damperlab.errors.ShimLiftWarning")


def rigidity(t, E=E, nu=NU):
    return E * t ** 3 / (12 * (1 - nu ** 2))


def _C(b, a, nu):
    """Young & Budynas (7th ed.) Table 11.2 plate constants for an inner edge at b, outer edge at a."""
    C2 = 0.25 * (1 - (b / a) ** 2 * (1 + 2 * math.log(a / b)))
    C3 = b / (4 * a) * (((b / a) ** 2 + 1) * math.log(a / b) + (b / a) ** 2 - 1)
    C8 = 0.5 * (1 + nu + (1 - nu) * (b / a) ** 2)
    C9 = b / a * ((1 + nu) / 2 * math.log(a / b) + (1 - nu) / 4 * (1 - (b / a) ** 2))
    return C2, C3, C8, C9


def roark_2L_tip(q, b, a, r0, D, nu):
    """Case 2L: uniform pressure q on r0..a, inner edge fixed, outer edge free; |y_a|."""
    C2, C3, C8, C9 = _C(b, a, nu)
    L11 = (1 + 4 * (r0 / a) ** 2 - 5 * (r0 / a) ** 4 - 4 * (r0 / a) ** 2 * (2 + (r0 / a) ** 2) * math.log(a / r0)) / 64
    L17 = 0.25 * (1 - (1 - nu) / 4 * (1 - (r0 / a) ** 4) - (r0 / a) ** 2 * (1 + (1 + nu) * math.log(a / r0)))
    M_rb = -q * a ** 2 / C8 * (C9 * (a ** 2 - r0 ** 2) / (2 * a * b) - L17)
    Q_b = q / (2 * b) * (a ** 2 - r0 ** 2)
    return -(M_rb * a ** 2 / D * C2 + Q_b * a ** 3 / D * C3 - q * a ** 4 / D * L11)


def roark_1L_tip(P, b, a, r0, D, nu):
    """Case 1L: ring line load of total P at r0 (w = P / (2 pi r0) per length), inner fixed, outer free; |y_a|."""
    w = P / (2 * math.pi * r0)
    C2, C3, C8, C9 = _C(b, a, nu)
    L3 = r0 / (4 * a) * (((r0 / a) ** 2 + 1) * math.log(a / r0) + (r0 / a) ** 2 - 1)
    L9 = r0 / a * ((1 + nu) / 2 * math.log(a / r0) + (1 - nu) / 4 * (1 - (r0 / a) ** 2))
    M_rb = -w * a / C8 * (C9 * r0 / b - L9)
    Q_b = w * r0 / b
    return -(M_rb * a ** 2 / D * C2 + Q_b * a ** 3 / D * C3 - w * a ** 3 / D * L3)


def direct_integration_shape(q, b, a, r0, D, nu, r):
    """w(r) by integrating the plate equations from statics (free edge: the shear at r carries the load outside r).

    lap(w)' = -F(r) / (2 pi D r), F = load outside r; theta = w'; M_r(a) = 0 <=> lap(w) = (1-nu) theta / a
    at r = a; w(b) = theta(b) = 0.
    """
    def h(s):          # -int_s^a lap(w)' ds' = int_s^a F/(2 pi D s') ds', in closed form
        if s >= r0:
            return q / (2 * D) * (a * a * math.log(a / s) - (a * a - s * s) / 2)
        return h(r0) + q * (a * a - r0 * r0) / (2 * D) * math.log(r0 / s)

    def theta_h(x):    # theta = lap_a (x^2 - b^2)/(2x) + theta_h(x),  (x theta)' = x lap(w)
        return quad(lambda s: s * h(s), b, x, points=[r0] if b < r0 < x else None, epsabs=0, epsrel=1e-12)[0] / x

    lap_a = (1 - nu) * theta_h(a) / a / (1 - (1 - nu) * (a * a - b * b) / (2 * a * a))
    hom = lap_a * ((r * r - b * b) / 4 - b * b / 2 * math.log(r / b))
    return hom + quad(theta_h, b, r, epsabs=0, epsrel=1e-10, limit=200)[0]


@pytest.mark.parametrize("b, a, rp, t, nu", [
    (9e-3, 15e-3, 10.5e-3, 0.25e-3, 0.30),     # the bundled compression bottom shim
    (7e-3, 10e-3, 7.5e-3, 0.20e-3, 0.30),
    (4e-3, 12e-3, 4.4e-3, 0.10e-3, 0.28),      # pressure almost from the clamp, wide annulus
    (5e-3, 8e-3, 7.9e-3, 0.30e-3, 0.0),        # pressure near the tip only, nu = 0
])
def test_single_shim_tip_matches_closed_form_case_2L(b, a, rp, t, nu):
    stack = Stack(b, rp, (Shim(a, t),), E=E, nu=nu)
    dp = 1.7e6
    expected = roark_2L_tip(dp, b, a, rp, rigidity(t, nu=nu), nu)
    sol = solve_stack(stack, dp)
    assert sol.tip_deflection == pytest.approx(expected, rel=1e-3)         # issue: within 0.1 %
    a_v = 4e-5
    assert stack_stiffness(stack, a_v) == pytest.approx(dp * a_v / expected, rel=1e-3)   # (B.6)


def test_single_shim_shape_matches_direct_integration():
    b, a, rp, t, dp = 6e-3, 14e-3, 9e-3, 0.2e-3, 1e6
    sol = solve_stack(Stack(b, rp, (Shim(a, t),)), dp, points=9)
    r, w = sol.shapes[0]
    D = rigidity(t)
    ref = np.array([direct_integration_shape(dp, b, a, rp, D, NU, x) for x in r[1:]])
    assert w[0] == 0.0 or abs(w[0]) < 1e-15                              # clamped at b
    np.testing.assert_allclose(w[1:], ref, rtol=1e-6)                    # quadrature to ~1e-10; both exact
    # the tip from the direct integration agrees with the tabulated case 2L as well (two derivations)
    assert ref[-1] == pytest.approx(roark_2L_tip(dp, b, a, rp, D, NU), rel=1e-8)


@pytest.mark.parametrize("r0_frac", [0.3, 0.7, 1.0])
def test_ring_load_influence_matches_case_1L(r0_frac):
    b, a, t = 6e-3, 12e-3, 0.15e-3
    r0 = b + r0_frac * (a - b)
    D = rigidity(t)
    w = annular_plate_deflection(a, b, a, D, NU, ring_radius=r0)
    assert float(w) == pytest.approx(roark_1L_tip(1.0, b, a, r0, D, NU), rel=1e-6)   # closed forms agree to rounding


def test_narrow_annulus_tends_to_cantilever_strip():
    """b/a -> 1: the plate becomes a clamped strip of length L, tip deflection q L^4 / (8 D) (plane strain)."""
    a, t, q = 100e-3, 0.2e-3, 1e4
    ratios = []
    for L in (4e-3, 2e-3, 1e-3):
        stack = Stack(a - L, a - L + 1e-9, (Shim(a, t),))
        ratios.append(solve_stack(stack, q).tip_deflection / (q * L ** 4 / (8 * rigidity(t))))
    errors = [abs(r - 1) for r in ratios]
    assert errors[-1] < 0.5 * 1e-3 / a          # curvature effects are O(L/a): 1 % at the narrowest strip
    # first-order convergence: halving L halves the error (5 % allows the O((L/a)^2) remainder)
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=0.05)
    assert errors[1] / errors[2] == pytest.approx(2.0, rel=0.05)


def test_the_batched_ring_loads_are_the_single_load_solution():
    # plate.ring_load_deflections solves the constants of many ring loads at once (the contact assembly's path):
    # the same two-piece system as annular_plate_deflection one load at a time, so equal to LAPACK's round-off on
    # differently pivoted systems: 1e-12 of the largest deflection (measured 3e-14), a ring at the rim included
    rng = np.random.default_rng(3)
    for _ in range(50):
        b = rng.uniform(3e-3, 8e-3)
        a = b + rng.uniform(1e-3, 10e-3)
        D = E * rng.uniform(0.1e-3, 0.4e-3) ** 3 / (12 * (1 - NU * NU))
        r0 = np.concatenate([rng.uniform(b * 1.001, a, 6), [a]])
        x = np.concatenate([np.linspace(b, a, 21), r0])
        W = ring_load_deflections(x, b, a, D, NU, r0)
        assert W.shape == (x.size, r0.size)
        for c in range(r0.size):
            ref = annular_plate_deflection(x, b, a, D, NU, ring_radius=r0[c])
            np.testing.assert_allclose(W[:, c], ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))
