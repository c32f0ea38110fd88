"""Physics checks of every damper type through the model interface (issue 10, section 5).

Each type runs with its bundled representative set. Tolerances are commented where they are set.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from damperlab.excitation import Sine, Triangle
from damperlab.fit.perrun import plateau_masks
from damperlab.models import MODELS, model_of
from damperlab.params import load_damper
from damperlab.solve import simulate


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline

SETS = {"monotube-emulsion": "tfx-baseline-thesis", "monotube-ifp": "ifp-representative",
        "twin-tube": "twin-tube-representative", "remote-reservoir": "remote-reservoir-representative"}


@pytest.fixture(scope="module", params=sorted(SETS))
def damper(request):
    return load_damper(SETS[request.param])


def test_every_bundled_type_has_a_set_that_names_it():
    for type_name, name in SETS.items():
        assert load_damper(name).type == type_name
    assert set(SETS) <= set(MODELS)


def test_mass_is_conserved_over_three_cycles_at_2_hz_full_stroke(damper):
    # the oil (mixture) mass of the whole damper, by the model's own mass function, first to last sample:
    # 1e-6 relative is the bound; the integrators reach 1e-8 or better (no cavitation on these sets)
    res = simulate(damper, Sine(2.0, damper.x_max / 2, cycles=3))
    assert not [w for w in res.warnings if "cavitation" in w]
    assert abs(res.mass_drift_rel) < 1e-6
    # the recorded mass column tells the same at every sample
    m = res.data[:, res.columns.index([c for c in res.columns if c.startswith("m_")][0])]
    assert np.max(np.abs(m / m[0] - 1.0)) < 1e-6


def test_static_force_balance_at_rest(damper):
    # at rest at x0 every chamber sits at one pressure p (no flow) and the load cell reads the gas spring's
    # preload -(p - p_0) A_rod + m_t g, (4.5) with p_r = p_c = p; the state does not move (rhs = 0)
    model = model_of(damper)
    const = model.constants(damper)
    fn = model.module
    A_rod = math.pi * damper.D_rod ** 2 / 4                       # own re-derivation of the rod area
    for x0 in (0.0, 0.3 * damper.x_max, 0.8 * damper.x_max):
        y = model.initial_state(const, x0)
        p = y[0]
        pressures = [y[i] for i, u in enumerate(model.state_units) if u == "Pa"]
        assert max(pressures) - min(pressures) <= 1e-9 * p      # one pressure throughout
        F = fn.force(x0, 0.0, *y, const.array)
        assert F == pytest.approx(-(p - damper.p_0) * A_rod + damper.m_t * damper.g, rel=1e-9)
        d = fn.rhs(x0, 0.0, *y, const.array)
        for di, yi, u in zip(d, y, model.state_units):
            scale = abs(yi) if u == "Pa" else 1.0
            assert abs(di) <= 1e-6 * scale                      # round-off only: no flow, no motion at rest
        # the pressure rises as the rod enters (the gas is compressed by the rod volume)
    assert model.initial_state(const, 0.8 * damper.x_max)[0] > model.initial_state(const, 0.0)[0]


def test_dissipated_energy_is_positive_and_grows_with_frequency(damper):
    # -closed integral of F dx over the last cycle, (6.20): > 0 for a damper, larger at higher speed
    energies = [simulate(damper, Sine(f, damper.x_max / 2, cycles=2)).energy_per_cycle() for f in (0.5, 1.0, 2.0)]
    assert energies[0] > 0
    assert np.all(np.diff(energies) > 0), energies


def test_both_solvers_agree(damper):
    # the adaptive Rosenbrock solver against RK4 at the type's step: within 1 % NRMS of force (rtol 1e-3)
    exc = Sine(1.0, damper.x_max / 2, cycles=1)
    a = simulate(damper, exc, out_dt=1e-3)
    b = simulate(damper, exc, solver="rosenbrock", out_dt=1e-3)
    n = min(a.F.size, b.F.size)
    nrms = np.sqrt(np.mean((a.F[:n] - b.F[:n]) ** 2)) / np.ptp(a.F)
    assert nrms < 1e-2


# a 20 mm step at once and a fast triangle drive some types' rebound chambers to p_min: cavitation is the
# models' business here (tests/test_core_cavitation.py), finishing with a finite force is this test's
@pytest.mark.filterwarnings("ignore::damperlab.errors.CavitationWarning")
def test_every_excitation_runs(damper):
    # triangles, steps and trajectories go through the same kernels as sines
    from damperlab.excitation import Step, Trajectory
    for exc in (Triangle(0.2, 0.02, cycles=1), Step(0.01), Trajectory(np.linspace(0, 0.4, 401),
                                                                      0.03 + 0.01 * np.sin(np.linspace(0, 6, 401)))):
        res = simulate(damper, exc)
        assert np.all(np.isfinite(res.F)) and res.type == damper.type


def test_twin_tube_refills_the_compression_chamber_through_the_base_check_valve():
    """In rebound the rod leaves the inner tube; the chamber it leaves is refilled from the reservoir.

    The refill passes the intake check valve: its flow equals the rod's A_rod |v| (volume balance, 3 %:
    the oil's compressibility and the short reversals), and the chamber's pressure stays at
    p_res - dp_open - (the valve's flow loss at that flow), computed here from the check valve's own law:
    far above the vapour limit, so no cavitation on these settings. (The issue's wording, "above p_res
    minus the opening pressure", leaves out the flow loss a flowing valve must have; it is bounded here.)
    """
    from damperlab.physics.valves import CheckValve, flow_from_dp
    P = load_damper("twin-tube-representative")
    res = simulate(P, Sine(1.0, P.x_max / 2, cycles=2)).last_cycle()
    assert not [w for w in res.warnings if "cavitation" in w]
    reb = res.v < -0.1                                            # well inside the rebound stroke
    A_rod = math.pi * P.D_rod ** 2 / 4
    assert np.median(res.Q_chk_r[reb] / (A_rod * -res.v[reb])) == pytest.approx(1.0, abs=0.03)
    assert np.all(res.Q_bv_c[reb] == 0.0)                         # the base compression valve is shut
    dp = (res.p_res - res.p_c)[reb]
    assert np.all(dp > P.dp_open_chk)                              # the valve is open while it refills
    # the valve's own law, evaluated independently: the pressure drop at which it passes the rod's flow
    chk = CheckValve(P.n_chk, P.D_chk, P.L_bv, P.D_seat_chk, P.k_chk, P.dp_open_chk, P.y_max_chk)
    rho = P.rho_l0

    def q_of(d):
        y = min((d - chk.dp_open) * chk.a_p / chk.k_p, chk.y_max)
        a_t = math.pi * chk.D_seat * y
        return flow_from_dp(d, chk.a_p, rho, P.mu, chk.D_port, chk.L_port, chk.k, chk.C1 + chk.C2 * (chk.a_p / a_t) ** 2)
    q_max = A_rod * float(-res.v.min())
    lo, hi = chk.dp_open * (1 + 1e-9), 1e6
    for _ in range(80):                                           # bisection for the drop at the peak flow
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if q_of(mid) < q_max else (lo, mid)
    assert dp.max() <= hi * 1.03                                   # 3 %: density at p_res vs rho_l0, sampling
    assert res.p_c[reb].min() >= res.p_res[reb].min() - hi * 1.03
    assert res.p_c.min() > 100 * P.p_min                            # far from cavitation


def _plateau_forces(p, v):
    r = simulate(p, Triangle(v, 0.02, cycles=2), out_dt=5e-4)
    mc, mr, _, _ = plateau_masks(r.t, r.v)
    return float(np.median(r.F[mc])), float(np.median(r.F[mr]))


@pytest.mark.parametrize("key,clicks,speed", [("n_lsc", (4, 16), 0.05), ("n_hsc", (0, 20), 0.5)])
def test_remote_reservoir_compression_adjusters_act_on_compression_only(key, clicks, speed):
    # the specification: turning the LSC changes the compression force at 0.05 m/s by >= 20 % and the
    # rebound force by < 2 %; the HSC does the same at 0.5 m/s (forces: medians on constant-speed plateaus)
    P = load_damper("remote-reservoir-representative")
    (c0, r0), (c1, r1) = (_plateau_forces(P.replace(**{key: n}), speed) for n in clicks)
    assert abs(c1 - c0) / abs(c0) >= 0.20
    assert abs(r1 - r0) / abs(r0) < 0.02
    assert abs(c1) < abs(c0)                                       # clicks out (softer) lower the force


def test_remote_reservoir_rebound_adjusters_act_on_rebound():
    # LSR at 0.05 m/s and HSR at 0.5 m/s: their own direction by >= 10 %, compression by < 2 %
    P = load_damper("remote-reservoir-representative")
    for key, clicks, speed in (("n_lsr", (4, 16), 0.05), ("n_hsr", (0, 20), 0.5)):
        (c0, r0), (c1, r1) = (_plateau_forces(P.replace(**{key: n}), speed) for n in clicks)
        assert abs(r1 - r0) / abs(r0) >= 0.10
        assert abs(c1 - c0) / abs(c0) < 0.02


def test_ifp_is_the_emulsion_model_in_the_gas_free_limit():
    """With f_v -> 0 (no gas in the oil) the emulsion mono-tube's gas chamber is a gas column whose pressure is the
    compression chamber's: a floating piston of negligible mass without friction. Same geometry (L_fp = 0),
    valves and charge: within 1 % NRMS of force on a 1 Hz full-stroke run (the issue's bound; measured 1e-3)."""
    ifp = load_damper("ifp-representative").replace(m_fp=0.005, F_fp=0.0, L_fp=0.0, L_0=0.25)
    emu = load_damper("tfx-baseline-thesis", {"f_v": 0.0, "p_gas0": ifp.p_gas0, "L_gas0": ifp.L_gas0})
    exc = Sine(1.0, ifp.x_max / 2, cycles=1)
    a = simulate(ifp, exc, dt=1e-5, out_dt=1e-4)
    b = simulate(emu, exc, dt=1e-5, out_dt=1e-4)                    # gas-free oil is stiff: the IFP's step
    nrms = np.sqrt(np.mean((a.F - b.F) ** 2)) / np.ptp(b.F)
    assert nrms < 0.01
    # and the floating piston moved by the rod's volume over its area at full stroke
    assert a.s_fp.max() == pytest.approx(ifp.D_rod ** 2 / ifp.D_c ** 2 * ifp.x_max, rel=0.02)
