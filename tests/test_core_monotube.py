"""Chambers, mass conservation, force, and the solvers of the mono-tube model (ch. 4, App. C, Section 5.1)."""
import math

import numpy as np
import pytest

from damperlab.errors import DamperlabError
from damperlab.excitation import Sine, Trajectory
from damperlab.models.monotube_emulsion import MODEL, charged_mass, initial_state, rhs
from damperlab.models.monotube_emulsion import mass as mixture_mass
from damperlab.models.piston_core import pressure_force as force
from damperlab.physics.reference import algorithm1
from damperlab.solve import simulate, zeta_option


def damper_constants(params, zeta=None, zeta_bleed=None):
    """The emulsion model's constants array, with *zeta*/*zeta_bleed* as damperlab.solve.simulate takes them."""
    return MODEL.constants(params, zeta_option(MODEL, zeta, zeta_bleed)).array


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline


@pytest.fixture(scope="module")
def sine_1hz_reference(baseline):
    """conftest's h = 1e-6 s reference cycle, of this module's (thesis) damper."""
    return simulate(baseline, Sine(1.0, baseline.x_max / 2, cycles=1), dt=1e-6, out_dt=1e-4)


@pytest.mark.parametrize("n_c", [0, 20, 43])
def test_compiled_rhs_equals_algorithm_1(thesis_baseline, n_c):
    # Algorithm 1 of the thesis with its correlation law (4.37)-(4.41): the thesis variant
    P = thesis_baseline.replace(n_c=float(n_c))
    c = damper_constants(P)
    rng = np.random.default_rng(1)
    for _ in range(40):
        x, v = rng.uniform(0, P.x_max), rng.uniform(-1, 1)
        p_r, p_c = rng.uniform(0.05e6, 8e6), rng.uniform(0.8e6, 1.5e6)
        ref_r, ref_c, ref_F = algorithm1(x, v, p_r, p_c, P)
        got_r, got_c = rhs(x, v, p_r, p_c, c)
        # fast-math and the cancellation-free root differ from the textbook form in the last bits;
        # derivatives are sums of terms of opposite sign, so compare against their scale
        scale_r = abs(P.beta_l / P.V_r_dead * 1e-6) + abs(ref_r)
        assert got_r == pytest.approx(ref_r, rel=1e-7, abs=1e-9 * scale_r)
        assert got_c == pytest.approx(ref_c, rel=1e-7, abs=1e-9 * abs(ref_c) + 1e-3)
        assert force(p_r, p_c, c) == pytest.approx(ref_F, rel=1e-12, abs=1e-9)


def test_mixture_mass_is_conserved(baseline):
    # (4.7)-(4.10): the chambers exchange mass only; RK4's error on the invariant is O(h^4) per cycle,
    # far below the bound of 1e-6
    res = simulate(baseline.replace(n_c=20.0), Sine(2.0, baseline.x_max / 2, cycles=3))
    m = res.m_mix
    # the only warning the thesis' correlation constants give is their discharge coefficient above 1 (issue 11)
    assert [w for w in res.warnings if not w.startswith("discharge coefficient above 1")] == []
    assert np.max(np.abs(m - m[0])) / m[0] < 1e-6
    c = damper_constants(baseline)
    assert m[0] == pytest.approx(charged_mass(c), rel=1e-12)     # starts from the charged state


def test_rest_is_steady_with_the_static_force(baseline):
    x0 = 0.03
    t = np.linspace(0, 0.5, 51)
    res = simulate(baseline, Trajectory(t, np.full_like(t, x0)))
    p = res.p_r[0]
    assert res.p_c[0] == p
    # no motion, no flow: the pressures stay at their start values to round-off
    assert np.max(np.abs(res.p_r - p)) < 1e-6 * p and np.max(np.abs(res.p_c - p)) < 1e-6 * p
    A_rod = math.pi * baseline.D_rod ** 2 / 4
    F_static = -(p - baseline.p_0) * A_rod + baseline.m_t * baseline.g
    assert np.allclose(res.F, F_static, rtol=1e-9)
    assert p > baseline.p_gas0       # the rod entered: the gas is compressed


def test_static_pressure_of_an_incompressible_oil_is_the_gas_law(baseline):
    # analytic limit: no gas in the oil and (nearly) rigid oil: the rod volume A_rod x0 compresses the
    # gas chamber alone, so p = p_gas0 (V_gas0 / (V_gas0 - A_rod x0))^kappa; beta_l = 1e15 Pa leaves
    # an oil compliance of ~1e-15 relative
    P = baseline.replace(f_v=0.0, f_m=0.0, beta_l=1e15)
    for x0 in (0.01, 0.04, 0.078):
        p, _ = initial_state(MODEL.constants(P), x0)
        V_gas0 = math.pi * P.D_c ** 2 / 4 * P.L_gas0
        expected = P.p_gas0 * (V_gas0 / (V_gas0 - math.pi * P.D_rod ** 2 / 4 * x0)) ** P.kappa
        assert p == pytest.approx(expected, rel=1e-8)


def test_initial_equilibrium_holds_the_charged_mass(baseline):
    const = MODEL.constants(baseline)
    c = const.array
    for x0 in (0.0, 0.02, 0.07):
        p_r, p_c = initial_state(const, x0)
        assert mixture_mass(x0, p_r, p_c, c) == pytest.approx(charged_mass(c), rel=1e-12)


def test_rk4_at_the_thesis_step_is_converged(baseline, sine_1hz_reference):
    # Section 5.1: h = 1e-4 s gives the same solution as h = 1e-6 s; the bound is 0.5 % NRMS
    res = simulate(baseline, Sine(1.0, baseline.x_max / 2, cycles=1), dt=1e-4)
    ref = sine_1hz_reference
    assert np.allclose(res.t, ref.t, atol=1e-9)
    nrms = np.sqrt(np.mean((res.F - ref.F) ** 2)) / (ref.F.max() - ref.F.min())
    assert nrms < 5e-3
    assert nrms < 1e-6          # what it actually achieves here (measured 1.5e-9): a much tighter guard


def test_rk4_is_fourth_order(baseline):
    # the half cycle 0..0.5 s of a sine compresses monotonically: dp > 0 throughout, the right-hand
    # side is smooth, and RK4 must show its h^4 error decrease (ratio 16 per halving)
    P = baseline.replace(n_c=20.0)
    exc = Sine(1.0, 0.025, x_mid=0.035, cycles=0.5)
    ref = simulate(P, exc, dt=1e-5)
    errs = []
    for h in (5e-4, 2.5e-4, 1.25e-4):     # h = 1e-3 s is near RK4's stability limit of the open bleed
        r = simulate(P, exc, dt=h)
        errs.append(abs(r.F[-1] - ref.F[-1]) + abs(r.p_c[-1] - ref.p_c[-1]) * math.pi * P.D_c ** 2 / 4)
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 3.5) & (orders < 4.7)), orders


def test_dissipated_energy_is_positive_and_grows_with_frequency(baseline):
    energies = [simulate(baseline, Sine(f, baseline.x_max / 2, cycles=2)).energy_per_cycle()
                for f in (0.5, 1.0, 2.0)]
    assert energies[0] > 0
    assert np.all(np.diff(energies) > 0), energies


def test_adaptive_solver_matches_the_reference(baseline, sine_1hz_reference):
    # Section 7.2's variable-step stiff solver: within 0.5 % NRMS of the h = 1e-6 s reference
    res = simulate(baseline, Sine(1.0, baseline.x_max / 2, cycles=1), solver="rosenbrock", out_dt=1e-4)
    ref = sine_1hz_reference
    nrms = np.sqrt(np.mean((res.F - ref.F) ** 2)) / (ref.F.max() - ref.F.min())
    assert nrms < 5e-3
    assert res.steps < 2000        # and it takes far fewer than RK4's 10 000 steps


def test_rebound_pressure_swing_of_section_5_4(thesis_baseline):
    # the thesis variant is calibrated to Section 5.4: 4.8 -> 0.4 MPa at 1 Hz, bleed closed;
    # 2 % covers the calibration's rounding of D_wp and D_wp_r to 0.01 mm
    baseline = thesis_baseline
    res = simulate(baseline, Sine(1.0, baseline.x_max / 2, cycles=2)).last_cycle()
    assert res.p_r.max() == pytest.approx(4.8e6, rel=0.02)
    assert res.p_r.min() == pytest.approx(0.4e6, rel=0.02)
    # "almost constant" compression pressure: it varies by far less than the rebound pressure
    assert (res.p_c.max() - res.p_c.min()) < 0.1 * (res.p_r.max() - res.p_r.min())


@pytest.mark.parametrize("p_gas0, freq", [(10e5, 1.0), (3e5, 2.0), (2e5, 4.0)])
def test_energy_balance_through_cavitation(baseline, p_gas0, freq):
    """The first law over a periodic cycle, cavitating or not: the work done on the damper, -closed int F dx
    (6.20), is what its orifices dissipate, int sum dp_i Q_i dt (the gas, the void at p_min and the constant
    rod forces give nothing back or take nothing over a closed cycle). The void model is checked through the
    flows and the pressures, not through the force it writes nor the clamp it enforces: a void that made or
    lost oil, or a pressure held at the wrong level, would break the balance."""
    import warnings

    from damperlab import CavitationWarning, OverPressureWarning
    p = baseline.replace(p_gas0=p_gas0)
    if p_gas0 < 5e5:                    # low charge at speed: the rebound chamber reaches the vapour pressure
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OverPressureWarning)     # 4 Hz also passes p_max: not under test
            with pytest.warns(CavitationWarning, match="cavitation: the rebound chamber"):
                res = simulate(p, Sine(freq, p.x_max / 2, cycles=3))
        assert res.V_void_r.max() > 1e-6 and len([w for w in res.warnings if "cavitation" in w]) == 1
    else:
        res = simulate(p, Sine(freq, p.x_max / 2, cycles=3))
        assert res.V_void_r.max() == 0.0
    cyc = res.last_cycle()
    dp = cyc.p_c - cyc.p_r              # across the piston, compression flows c -> r, rebound flows r -> c
    dissipated = np.trapezoid((cyc.Q_v_c + cyc.Q_b_c) * dp - (cyc.Q_v_r + cyc.Q_b_r) * dp, cyc.t)
    # measured: 0.29 % (no void), 0.69 % and 1.13 % (cavitating): the emulsion's gas takes part of the work
    # and the flows are volumes at the upstream state; 2 % leaves room and fails a void that is 2 % wrong
    assert dissipated == pytest.approx(cyc.energy_per_cycle(), rel=0.02)


def test_constant_zeta_modes_reproduce_the_flow_law(baseline):
    # (4.33) with constant coefficients: Q = a zeta sqrt(2 dp / rho); check against the compiled flows
    from damperlab.models.monotube_emulsion import MODEL
    from damperlab.models.monotube_emulsion import flows
    P = baseline.replace(n_c=30.0)
    areas = MODEL.derived(P, MODEL.constants(P))
    c_all = damper_constants(P, zeta=(0.5, 0.6, 0.4, 0.3))
    c_mix = damper_constants(P, zeta_bleed=(0.5, 0.6))
    c_cor = damper_constants(P)
    p_r, p_c = 3e6, 1.1e6
    q_vc, q_bc, q_vr, q_br, *_ , rho_r, beta_r, rho_c, beta_c = flows(p_r, p_c, c_all)
    dp = p_r - p_c
    assert q_vr == pytest.approx(areas['a_v_r'] * 0.4 * math.sqrt(2 * dp / rho_r), rel=1e-12)
    assert q_br == pytest.approx(areas['a_b'] * 0.5 * math.sqrt(2 * dp / rho_r), rel=1e-12)
    mix = flows(p_r, p_c, c_mix)
    cor = flows(p_r, p_c, c_cor)
    assert mix[3] == pytest.approx(q_br, rel=1e-12)          # bleed on constant zeta
    assert mix[2] == pytest.approx(cor[2], rel=1e-12)        # valve still on the correlation (5.4)


def test_over_pressure_is_reported_once(baseline):
    # the 1 Hz full-stroke run peaks at p_r = 4.79 MPa in its first cycle (Section 5.4 calibration): a p_max below it
    # must give exactly one over-pressure warning naming the rebound chamber and the peak; the
    # default p_max = 30 MPa gives none
    exc = Sine(1.0, baseline.x_max / 2, cycles=1)
    assert not [w for w in simulate(baseline, exc).warnings if "over-pressure" in w]
    from damperlab import OverPressureWarning
    with pytest.warns(OverPressureWarning, match="over-pressure: the rebound chamber") as raised:
        res = simulate(baseline.replace(p_max=4.0e6), exc)
    assert len([w for w in raised if issubclass(w.category, OverPressureWarning)]) == 1   # raised once, kept once
    over = [w for w in res.warnings if "over-pressure" in w]
    assert len(over) == 1 and "rebound" in over[0] and f"{res.p_r.max() / 1e6:.3g} MPa" in over[0]
    assert 4.7e6 < res.p_r.max() < 4.9e6


def test_too_coarse_step_is_refused(baseline):
    # RK4 with fewer than 50 steps per period would return a finite but meaningless cycle
    with pytest.raises(DamperlabError, match="too coarse"):
        simulate(baseline, Sine(1.0, 0.03, cycles=1), dt=0.05)
    from damperlab import CavitationWarning, IntegrationWarning
    # exactly 50 steps per period: accepted, but so coarse a step overshoots into cavitation, and the oil mass
    # it loses says so (measured -0.66 of it)
    with pytest.warns(CavitationWarning), pytest.warns(IntegrationWarning, match="oil mass changed by"):
        simulate(baseline, Sine(1.0, 0.03, cycles=1), dt=0.02)


def test_demo_into_an_impossible_folder_gives_one_line(tmp_path, capsys):
    from damperlab.cli import main
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["demo", "--quick", "--out", str(blocker / "report")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "cannot be created" in err
