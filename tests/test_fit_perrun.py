"""Per-run estimation (5.1)-(5.2): the prepared kernel against simulate, recovery of known coefficients, CIs."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from damperlab.errors import DamperlabError, UnsteadyRunWarning
from damperlab.excitation import Sine, Trajectory, Triangle
from damperlab.fit.perrun import COL, RunModel, _unsteady_plateaus, correlation_time, fit_run, plateau_masks
from damperlab.measurements import Measurement, synthesize
from damperlab.solve import simulate


def test_prepared_kernel_equals_simulate(baseline):
    """RunModel (constants built once, RK4 kernel called directly) reproduces simulate(..., zeta=...) sample by sample."""
    exc = Triangle(0.1, 0.02, cycles=1).resolved(baseline.x_max)
    t = np.arange(0, exc.duration, 5e-4)
    x = exc.position(t)
    zeta = (0.3, 0.25, 0.2, 0.07)
    ref = simulate(baseline, Trajectory(t, x), dt=1e-4, out_dt=5e-4, zeta=zeta)
    model = RunModel(baseline, t, x, "valve")
    out = model.run((zeta[2], zeta[3]))
    # the bleed is closed (n_c = 0), so zeta_b does not matter; the two paths run the same arithmetic
    assert out.shape[0] == ref.t.size
    np.testing.assert_allclose(out[:, COL["F_N"]], ref.F, rtol=0, atol=1e-6)


def test_noise_free_constant_zeta_run_is_recovered_exactly(baseline):
    """A run made by the constant-zeta model itself: the fit returns its coefficients (no model error, no noise)."""
    exc = Triangle(0.15, 0.025, cycles=1)
    truth = (0.11, 0.36)                    # zeta_v_r, zeta_v_c of the run
    res = simulate(baseline, exc, out_dt=5e-4, zeta=(0.0, 0.0, *truth))
    m = Measurement(res.t, res.x, res.F, {"n_c": 0})
    fit = fit_run(baseline, m, "valve", name="exact")
    # what is left: the 220 Hz filter on F and the 20 Hz filter on x, whose response to a reversal reaches a little
    # past the 25 ms plateau edges (measured 6.8e-4 and 1.2e-3; 2.6e-4 with a 50 Hz position filter, which on
    # noisy runs passes more LVDT noise into the model: +0.4 % at 0.02 m/s, see perrun.FIT_POSITION_CUTOFF_HZ)
    assert fit.zeta["zeta_v_r"] == pytest.approx(truth[0], rel=2e-3)
    assert fit.zeta["zeta_v_c"] == pytest.approx(truth[1], rel=2e-3)
    assert fit.e_nrms < 5e-3          # measured 2.8e-3: the same filter reach near the plateau ends
    # Re of the model on the compression plateau: Q = A_r v through the compression orifices (4.30)
    A_r = np.pi / 4 * (baseline.D_c ** 2 - baseline.D_rod ** 2)
    a_v = baseline.n_v_c * np.pi / 4 * baseline.D_wp ** 2
    Re_kin = baseline.rho_l0 * A_r * 0.15 / a_v * baseline.D_wp / baseline.mu
    # density at ~1-3 MPa differs from rho_l0 by < 0.5 %, and the oil's compressibility takes a little of Q
    assert fit.Re["v_c"] == pytest.approx(Re_kin, rel=0.01)
    assert fit.lift["c"] > 0 and fit.lift["r"] > 0


def test_confidence_interval_holds_the_truth_with_noise(thesis_baseline):
    # the thesis' damper (no dished seat): its plateaus are steady at 0.08 m/s; the bounded baseline's preloaded
    # rebound valve lets p_r fall to 35 kPa there, an unsteady run the fit warns about (UnsteadyRunWarning)
    baseline = thesis_baseline
    exc = Triangle(0.08, 0.02, cycles=1)
    truth = (0.2, 0.06)
    res = simulate(baseline, exc, out_dt=5e-4, zeta=(0.0, 0.0, *truth))
    rng = np.random.default_rng(11)
    F = res.F + rng.normal(0, 30.0, res.F.size)          # 30 N: four times the synthetic rig's default noise
    fit = fit_run(baseline, Measurement(res.t, res.x, F, {"n_c": 0}), "valve", name="noisy")
    for name, true in zip(("zeta_v_r", "zeta_v_c"), truth):
        assert abs(fit.zeta[name] - true) <= fit.ci95[name]
        assert fit.rel_ci(name) < 0.02                   # a 0.08 m/s run determines both within 2 %
    assert fit.correlation_time > 1.5                    # filtered noise is correlated from sample to sample


def test_correlation_time_of_white_noise_is_one():
    r = np.random.default_rng(0).standard_normal(20000)
    # the estimator sums lags until the first non-positive one: a small positive bias from noise in the ACF
    assert correlation_time(r) == pytest.approx(1.0, abs=0.05)


def test_plateaus_of_a_triangle():
    exc = Triangle(0.1, 0.02, cycles=1).resolved(0.078)
    t = np.arange(0, exc.duration, 5e-4)
    mc, mr, vc, vr = plateau_masks(t, exc.velocity(t))
    assert vc == pytest.approx(0.1, rel=1e-6) and vr == pytest.approx(0.1, rel=1e-6)
    # half period 2A/V + tau/2 = 0.44 s, minus two half-cosine ramps of tau/2 = 0.04 s each, plus the parts of
    # the ramps above 0.9 V (0.5 (1 - cos(pi u)) >= 0.9 for u >= arccos(-0.8)/pi), less the two 10 ms edges
    ramp_in = 2 * 0.04 * (1 - np.arccos(-0.8) / np.pi)
    assert mc.sum() * 5e-4 == pytest.approx(0.44 - 0.08 + ramp_in - 0.02, abs=1e-3)   # 1e-3: two samples
    assert not np.any(mc & mr)


def test_one_sided_run_is_refused(baseline):
    m = synthesize(baseline, Sine(1.0, 0.03, cycles=0.5))
    with pytest.raises(DamperlabError, match="run half: .* constant-velocity rebound"):
        fit_run(baseline, m, "valve", name="half")


def test_stage_and_needle_must_agree(baseline):
    m = synthesize(baseline.replace(n_c=10), Triangle(0.1, 0.02))
    with pytest.raises(DamperlabError, match="bleed closed, n_c = 0, not 10"):
        fit_run(baseline, m, "valve", name="r1")


def test_unsteady_plateau_is_warned_about():
    # Re_v_c constant on the compression plateau: quiet; a 20 % ramp (STEADY_SPREAD is 10 %): a warning naming the run
    out = np.zeros((200, len(COL)))
    out[:, COL["Re_v_c"]], out[:, COL["y_c_m"]], out[:, COL["p_r_Pa"]] = 500.0, 3e-5, 4e5
    out[:, COL["Re_v_r"]], out[:, COL["y_r_m"]] = 800.0, 1e-5
    mc = np.arange(200) < 100
    assert _unsteady_plateaus(out, mc, ~mc, "r1") == []
    out[:100, COL["Re_v_c"]] = np.linspace(450, 550, 100)
    out[:100, COL["p_r_Pa"]] = 2e4
    with pytest.warns(UnsteadyRunWarning):
        (w,) = _unsteady_plateaus(out, mc, ~mc, "r1")
    # 5th to 95th percentile of a 450..550 ramp: 90 % of 100 over the median 500
    assert w.startswith("run r1: on its compression plateaus Re_v_c of the fitted model varies by 18% of its median")
    assert "p_r falls to 20 kPa" in w
    # stage 2 fits the bleed coefficients: the valves' Re drift is not its concern, the bleed's Re is
    assert _unsteady_plateaus(out, mc, ~mc, "r1", "bleed") == []
    out[:100, COL["Re_b_c"]] = np.linspace(450, 550, 100)
    with pytest.warns(UnsteadyRunWarning):
        (w,) = _unsteady_plateaus(out, mc, ~mc, "r1", "bleed")
    assert w.startswith("run r1: on its compression plateaus Re_b_c of the fitted model varies by 18%")


def test_fast_run_of_the_modified_damper_is_not_steady():
    # tfx-modified at 0.3 m/s with the bleed closed: the rebound chamber nears 0 Pa in compression and the aerated
    # oil expands, so Re and lift drift along the plateau; the baseline's same run stays steady (spread about 1 %)
    from damperlab.fit.synth import RunSpec, synthesize_run, triangle_amplitude
    from damperlab.params import load_damper
    spec = RunSpec("valve", 0, "triangle", 0.3, triangle_amplitude(0.3), 3)
    for name, warned in (("tfx-modified", True), ("tfx-baseline", False)):
        p = load_damper(name)
        with warnings.catch_warnings(record=True) as raised:
            warnings.simplefilter("always")
            fit = fit_run(p, synthesize_run(p, spec, seed=4), "valve", name=name)
        # raised as UnsteadyRunWarning (the modified damper) and kept on the fit alike
        assert any(issubclass(w.category, UnsteadyRunWarning) for w in raised) == warned
        assert any("not the steady state Section 5.2 assumes" in w for w in fit.warnings) == warned, fit.warnings
