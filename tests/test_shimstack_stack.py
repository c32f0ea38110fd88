"""Stacks of shims, (B.1)-(B.6): linearity, scaling laws, superposition and an independent reduced solve."""
import dataclasses

import numpy as np
import pytest

from damperlab.params.stack import Shim, Stack

from damperlab.physics.plate import annular_plate_deflection

from damperlab.physics.shimstack import solve_stack, stack_stiffness

A_V = 6.95e-5                 # port area a_v, m^2 (any positive value: k_s is proportional to it)
# contact="line": these tests check Appendix B's own system (B.1)-(B.6) (distributed contact: test_shimstack_contact)
BASE = Stack(clamp_radius=9e-3, seat_radius=10.5e-3, shims=(Shim(15e-3, 0.25e-3),), contact="line")

# the linear plate solver's algebra is checked at lifts far beyond one shim thickness on purpose (Appendix B's
# equations are linear in dp whatever their physical range); the lift warning it then raises is tested in
# tests/test_shimstack_cli.py
pytestmark = pytest.mark.filterwarnings("ignore::damperlab.errors.ShimLiftWarning")


def pyramid(k, r0=15e-3, step=0.5e-3, t=0.2e-3):
    return BASE.with_shims([Shim(r0 - i * step, t) for i in range(k)])


def test_tip_deflection_is_linear_in_dp():
    st = pyramid(8)
    s1, s2 = solve_stack(st, 1.0e6), solve_stack(st, 3.7e6)
    np.testing.assert_allclose(s2.tip_deflections, 3.7 * s1.tip_deflections, rtol=1e-12)  # linear system
    np.testing.assert_allclose(s2.contact_forces, 3.7 * s1.contact_forces, rtol=1e-12)
    assert s1.stiffness(A_V) == pytest.approx(s2.stiffness(A_V), rel=1e-12)               # (B.6): one k_s


def test_single_shim_stiffness_proportional_to_E_and_t_cubed():
    k0 = stack_stiffness(BASE, A_V)
    assert stack_stiffness(dataclasses.replace(BASE, E=2 * BASE.E), A_V) == pytest.approx(2 * k0, rel=1e-12)
    for f in (0.5, 1.6):
        thick = BASE.with_shims([Shim(15e-3, f * 0.25e-3)])
        assert stack_stiffness(thick, A_V) == pytest.approx(f ** 3 * k0, rel=1e-12)   # D ~ t^3
    # nu enters D and the edge moment: not a pure scaling, but stiffer with a larger nu here
    assert stack_stiffness(dataclasses.replace(BASE, nu=0.35), A_V) > k0


@pytest.mark.parametrize("n", [2, 5, 30])
def test_n_identical_shims_are_n_times_as_stiff(n):
    # all contacts sit at the common tip, where y is measured: n equal springs in parallel
    k1 = stack_stiffness(BASE, A_V)
    kn = stack_stiffness(BASE.with_shims([BASE.shims[0]] * n), A_V)
    assert kn == pytest.approx(n * k1, rel=1e-9)       # rounding of a 3n-2 system


def test_adding_a_shim_never_lowers_the_stiffness():
    rng = np.random.default_rng(3)
    for _ in range(60):
        k = int(rng.integers(1, 9))
        radii = rng.uniform(9.5e-3, 15e-3, size=k)
        radii[0] = 15e-3
        shims = [Shim(r, t) for r, t in zip(radii, rng.choice([0.1e-3, 0.15e-3, 0.2e-3, 0.3e-3], size=k))]
        before = stack_stiffness(BASE.with_shims(shims), A_V)
        extra = Shim(float(rng.uniform(9.5e-3, 15e-3)), float(rng.choice([0.1e-3, 0.2e-3, 0.3e-3])))
        after = stack_stiffness(BASE.with_shims(shims + [extra]), A_V)
        assert after >= before * (1 - 1e-12)          # on top: an extra spring behind the others


def test_inserting_a_shim_into_a_pyramid_never_lowers_the_stiffness():
    st = pyramid(6, step=0.8e-3)
    k0 = stack_stiffness(st, A_V)
    for pos in range(1, 7):
        r = st.shims[pos - 1].radius - 0.4e-3
        new = list(st.shims[:pos]) + [Shim(r, 0.15e-3)] + list(st.shims[pos:])
        assert stack_stiffness(st.with_shims(new), A_V) > k0


def test_smaller_shim_on_top_stiffens_less_than_a_full_one():
    full = stack_stiffness(BASE.with_shims([Shim(15e-3, 0.25e-3)] * 2), A_V)
    small = stack_stiffness(BASE.with_shims([Shim(15e-3, 0.25e-3), Shim(12e-3, 0.25e-3)]), A_V)
    alone = stack_stiffness(BASE, A_V)
    assert alone < small < full
    # a crossover: a small shim between two full ones decouples the upper shim's edge
    crossover = stack_stiffness(BASE.with_shims([Shim(15e-3, 0.25e-3), Shim(11e-3, 0.1e-3),
                                                 Shim(15e-3, 0.25e-3)]), A_V)
    assert alone < crossover < full


def _reduced_solve(stack, dp):
    """Independent formulation: eliminate y, z and solve the (k-1) compatibility equations for R directly.

    Shim j (file order) carries +R_{j-1} at c_{j-1} from below, -R_j at c_j from above, dp if j = 0;
    compatibility w_j(c_j) = w_{j+1}(c_j).
    """
    r = [s.radius for s in stack.shims]
    D = stack.rigidities()
    k, b, nu = stack.k, stack.clamp_radius, stack.nu
    c = [min(r[j], r[j + 1]) for j in range(k - 1)]
    g = lambda j, r0, x: float(annular_plate_deflection(x, b, r[j], D[j], nu, ring_radius=r0))
    p = lambda x: dp * float(annular_plate_deflection(x, b, r[0], D[0], nu, pressure_from=stack.seat_radius))
    A, rhs = np.zeros((k - 1, k - 1)), np.zeros(k - 1)
    for j in range(k - 1):
        x = c[j]
        # lower shim j at x:  p (j = 0) + R_{j-1} g_j(c_{j-1}) - R_j g_j(c_j)
        # upper shim j+1 at x: R_j g_{j+1}(c_j) - R_{j+1} g_{j+1}(c_{j+1})
        A[j, j] = g(j, c[j], x) + g(j + 1, c[j], x)
        if j >= 1:
            A[j, j - 1] = -g(j, c[j - 1], x)
        if j + 1 <= k - 2:
            A[j, j + 1] = -g(j + 1, c[j + 1], x)
        rhs[j] = p(x) if j == 0 else 0.0
    R = np.linalg.solve(A, rhs) if k > 1 else np.zeros(0)
    y0 = p(r[0]) - (R[0] * g(0, c[0], r[0]) if k > 1 else 0.0)
    return R, y0


@pytest.mark.parametrize("radii_mm", [
    [15, 14.5, 14, 13.5, 13, 12.5, 12, 11.5],                 # pyramid, like Fig. B.2
    [15, 15, 13, 15, 12, 14, 10],                              # crossovers and re-growing radii
    list(np.linspace(15, 9.6, 30)),                            # k = 30
])
def test_full_3k_minus_2_system_agrees_with_reduced_solve(radii_mm):
    t = [0.1e-3 + 0.05e-3 * (i % 5) for i in range(len(radii_mm))]
    st = BASE.with_shims([Shim(r * 1e-3, ti) for r, ti in zip(radii_mm, t)])
    sol = solve_stack(st, 2e6)
    R, y0 = _reduced_solve(st, 2e6)
    np.testing.assert_allclose(sol.contact_forces, R, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(R).max()))
    assert sol.tip_deflection == pytest.approx(y0, rel=1e-9)
    # the shapes: clamped at b, and each contact deflection agrees between the two shapes (B.1)
    for j, (rr, w) in enumerate(sol.shapes):
        assert abs(w[0]) < 1e-12 * abs(sol.tip_deflections[j]) and w[-1] == pytest.approx(sol.tip_deflections[j], rel=1e-12)
    for j, cj in enumerate(sol.contact_radii):
        lower = np.interp(cj, *sol.shapes[j])
        upper = np.interp(cj, *sol.shapes[j + 1])
        assert lower == pytest.approx(upper, rel=2e-3)        # linear interpolation on 81-point shapes


def test_contact_forces_compressive_for_usual_stacks():
    for st in (pyramid(10), pyramid(30, step=0.18e-3, t=0.15e-3),
               BASE.with_shims([Shim(15e-3, 0.3e-3)] * 4 + [Shim(14e-3, 0.2e-3), Shim(12e-3, 0.2e-3)])):
        sol = solve_stack(st, 1e6)
        assert np.all(sol.contact_forces > 0) and not sol.warnings
        # the upper shims only see the forces passed on: each contact carries less than the one below
        assert np.all(np.diff(sol.contact_forces) < 0)
        assert sol.contact_forces[0] < sol.pressure_force
