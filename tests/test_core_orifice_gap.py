"""The physically bounded valve law (issue 11): analytic limits, Cd <= 1, the Cd record and warning."""
from __future__ import annotations

import math

import numpy as np
import pytest

from damperlab.errors import DamperlabError
from damperlab.excitation import Sine
from damperlab.physics.valves import OrificeGapValve
from damperlab.physics.valves.passage import discharge_coefficient
from damperlab.solve import simulate


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline

RHO, MU = 870.0, 0.02


def valve(**kw) -> OrificeGapValve:
    base = dict(n_ports=3, D_port=4e-3, L_port=12e-3, D_v=20e-3, k_s=2.0e6)
    base.update(kw)
    return OrificeGapValve(**base)


def test_small_lift_closes_the_orifice():
    v = valve()
    dp = 1e6
    # a stiff stack barely lifts: the flow vanishes with the lift; in the film-dominated limit Q ~ y^3
    q1, y1 = valve(k_s=1e10).flow(dp, RHO, MU)
    q2, y2 = valve(k_s=2e10).flow(dp, RHO, MU)
    assert y1 == pytest.approx(dp * v.a_v / 1e10, rel=1e-12)
    assert q1 < 1e-3 * v.flow(dp, RHO, MU)[0]
    assert q1 / q2 == pytest.approx(8.0, rel=0.02)        # (y1/y2)^3 = 8: laminar film 12 mu w Q/(s y^3)
    # below the preload the valve stays shut
    assert valve(dp_pre=2e6).flow(dp, RHO, MU) == (0.0, 0.0)


def test_large_gap_leaves_the_orifice_limited_flow():
    # a soft stack lifted far (stop at 10 mm): the gap no longer matters and the ports pass
    # Q = Cd(Re) a_v sqrt(2 dp/rho) with Merritt's 1/Cd^2 = 1/Cd_inf^2 + 1/(delta^2 Re), an independent
    # re-derivation: solve Q = Cd(Re(Q)) a sqrt(2 dp / rho) by fixed-point iteration, plus the bore friction
    v = valve(k_s=1.0, y_max=10e-3)
    a, D, L = v.a_v, v.D_port, v.L_port
    for dp in (1e3, 1e5, 5e6):
        q, y = v.flow(dp, RHO, MU)
        assert y == pytest.approx(10e-3)
        qq = a * 0.61 * math.sqrt(2 * dp / RHO)
        for _ in range(200):
            re = RHO * qq / a * D / MU
            cd = 1.0 / math.sqrt(1 / 0.61 ** 2 + 1 / (0.2 ** 2 * re))
            dp_orifice = dp - 32 * MU * L * qq / (a * D * D)
            qq = cd * a * math.sqrt(2 * max(dp_orifice, 0.0) / RHO)
        # the gap of 10 mm adds (a_v / a_t)^2 = (37.7 mm2 / 628 mm2)^2 = 0.4 % to the turbulent loss
        assert q == pytest.approx(qq, rel=0.01)
        assert q < 0.61 * a * math.sqrt(2 * dp / RHO)


@pytest.mark.parametrize("k_s", [1e4, 1e5, 1e6, 1e7, 1e8])
def test_discharge_coefficient_is_bounded(k_s):
    v = valve(k_s=k_s)
    b = v.block(MU)
    for dp in np.geomspace(1e2, 3e7, 40):
        q, y = v.flow(float(dp), RHO, MU)
        cd = discharge_coefficient(q, float(dp), RHO, b, 0)
        a_t = math.pi * v.D_v * y
        # against the smaller geometric area: Cd <= max(Cd_inf, Cd_gap) = 0.61
        assert cd == pytest.approx(q / (min(v.a_v, a_t) * math.sqrt(2 * dp / RHO)), rel=1e-9)
        assert 0.0 <= cd <= 0.61 + 1e-12


def test_runs_record_cd_and_warn_above_one(baseline):
    exc = Sine(1.0, baseline.x_max / 2, cycles=1)
    thesis = simulate(baseline, exc)
    s = thesis.summary()
    # the thesis' rebound correlation: Cd -> a_v/a_t / sqrt(C1 + C2 (a_v/a_t)^2) -> 1/sqrt(C2) = 25.3
    assert s["cd_max"] == pytest.approx(1 / math.sqrt(baseline.C2_v_r), rel=0.01)
    warn = [w for w in thesis.warnings if w.startswith("discharge coefficient above 1")]
    assert len(warn) == 1 and "rebound valve (Cd_v_r)" in warn[0] and "compression valve" in warn[0]
    bounded = simulate(baseline.replace(loss_model="orifice-gap"), exc)
    assert 0.3 < bounded.summary()["cd_max"] <= 0.61
    assert not [w for w in bounded.warnings if w.startswith("discharge")]
    for col in ("Cd_v_c", "Cd_v_r", "Cd_b_c", "Cd_b_r"):
        assert col in bounded.columns


def test_loss_model_is_a_typed_option(baseline, tmp_path):
    assert baseline.loss_model == "thesis-correlations"
    assert baseline.replace(loss_model="orifice-gap").loss_model == "orifice-gap"
    with pytest.raises(DamperlabError, match="loss_model = 'gap' must be one of 'thesis-correlations', 'orifice-gap'"):
        baseline.replace(loss_model="gap")
    from damperlab.params import apply_overrides, load_damper
    assert apply_overrides(baseline, {"loss_model": "orifice-gap"}).loss_model == "orifice-gap"
    text = (tmp_path / "x.toml")
    from importlib import resources
    src = (resources.files("damperlab.params") / "data" / "tfx-baseline-thesis.toml").read_text()
    text.write_text(src.replace("[parameters]\n", "[parameters]\nloss_model = \"orifice-gap\"\n", 1)
                    .replace('file = "stacks/', 'file = "' + str(resources.files("damperlab.params") / "data") + '/stacks/'))
    assert load_damper(str(text)).loss_model == "orifice-gap"


def test_dished_seat_preload_against_plate_theory(baseline):
    # one shim clamped at b, on a seat at its edge dished by h: an independent contact solution with the
    # annular plate's ring-load and pressure compliances (Young & Budynas cases 1L, 2L): the seat force
    # F(dp) = (h - dp u_p) / u_F falls to zero at the cracking pressure
    from scipy.optimize import brentq

    from damperlab.params.stack import Stack

    from damperlab.physics.plate import annular_plate_deflection

    from damperlab.physics.shimstack import preload_pressure, unit_lift
    b, a, rp, t, h = 5e-3, 10e-3, 7e-3, 0.2e-3, 0.05e-3
    st = Stack(b, rp, ((a, t),), preload=h)
    D = st.rigidities()[0]
    u_p = float(annular_plate_deflection(a, b, a, D, st.nu, pressure_from=rp))
    u_F = float(annular_plate_deflection(a, b, a, D, st.nu, ring_radius=a))
    dp_crack = brentq(lambda dp: (h - dp * u_p) / u_F, 0.0, 1e9)
    assert preload_pressure(st) == pytest.approx(dp_crack, rel=1e-9)
    assert unit_lift(st) == pytest.approx(u_p, rel=1e-9)
    # in the valve: closed below the cracking pressure, then (B.6) from there, up to the stop
    v = OrificeGapValve(3, 4e-3, 12e-3, 2 * a, 3 * math.pi * 4e-6 / unit_lift(st), dp_pre=preload_pressure(st),
                        y_max=0.1e-3)
    assert v.flow(0.99 * dp_crack, RHO, MU) == (0.0, 0.0)
    q, y = v.flow(1.5 * dp_crack, RHO, MU)
    assert y == pytest.approx(0.5 * dp_crack * unit_lift(st), rel=1e-9) and q > 0
    assert v.flow(100 * dp_crack, RHO, MU)[1] == pytest.approx(0.1e-3)


def test_stack_file_preload_and_stop_reach_the_valve(baseline):
    from damperlab.models.piston_core import piston_valves
    from damperlab.params.stack import params_stack
    from damperlab.physics.shimstack import preload_pressure
    st = dict(params_stack(baseline, "rebound").__dict__)
    raw = {"clamp_radius": st["clamp_radius"], "seat_radius": st["seat_radius"],
           "shim": [{"radius": s.radius, "thickness": s.thickness} for s in st["shims"]],
           "preload": "0.1 mm", "stop": "0.4 mm"}
    p = baseline.replace(loss_model="orifice-gap")
    import dataclasses
    p = dataclasses.replace(p, stacks={**p.stacks, "rebound": raw})
    vc, vr = piston_valves(p)
    assert vr.dp_pre == pytest.approx(preload_pressure(params_stack(p, "rebound")), rel=1e-12) and vr.dp_pre > 1e5
    assert vr.y_max == pytest.approx(0.4e-3) and vc.dp_pre == 0.0
