"""Friction (issue 11): the Stribeck curve's sign and size, and stage 0 of the estimation on a known truth."""
from __future__ import annotations

import math

import numpy as np
import pytest

from damperlab.excitation import Sine
from damperlab.fit.friction import fit_friction
from damperlab.fit.synth import friction_design
from damperlab.models.monotube_emulsion import MODEL
from damperlab.models.piston_core import friction
from damperlab.solve import simulate

from _fit_truth import truth_damper

F_F, F_S, V_S, C_F = 60.0, 100.0, 0.01, 300.0


def test_friction_sign_and_size_at_rest(baseline):
    c = MODEL.constants(baseline.replace(F_f=F_F, F_s=F_S, v_s=V_S, c_f=C_F)).array
    assert friction(0.0, c) == 0.0                    # at rest: the smoothed sign term is zero
    # in motion the friction opposes it with the Stribeck curve: -(F_f + (F_s - F_f) e^-(v/v_s)^2) tanh(v/v_f) - c_f v, an independent evaluation
    for v in (5e-3, -5e-3, 0.05, -0.5):
        expect = -(F_F + (F_S - F_F) * math.exp(-(v / V_S) ** 2)) * math.tanh(v / 1e-3) - C_F * v
        assert friction(v, c) == pytest.approx(expect, rel=1e-12)
        assert np.sign(friction(v, c)) == -np.sign(v)
    assert abs(friction(2e-3, c)) == pytest.approx(F_S, rel=0.05)    # tanh(2) = 0.96, e^-0.04 = 0.96
    assert abs(friction(0.1, c)) == pytest.approx(F_F + C_F * 0.1, rel=1e-6)   # Stribeck decayed
    assert friction(0.3, MODEL.constants(baseline).array) == 0.0     # the thesis' model: no friction


@pytest.fixture(scope="module")
def friction_truth(baseline):
    from damperlab.fit.synth import synthesize_run
    truth = truth_damper(baseline).replace(F_f=F_F, F_s=F_S, v_s=V_S, c_f=C_F)
    runs = friction_design()
    return truth, runs, [synthesize_run(truth, spec, seed=k) for k, spec in enumerate(runs)]


def test_stage0_recovers_the_friction_within_10_percent(friction_truth):
    # with the loss constants the later stages fit (here: the truth's own, which is what the pipeline's
    # second pass of stage 0 has once stages 1 and 2 are done) the four parameters come back within 10 %
    # of the truth (measured: F_f 0.0 %, F_s 3 %, v_s 6.5 %, c_f 3.6 %) with the rig's 8 N load-cell noise
    truth, runs, ms = friction_truth
    fit = fit_friction(truth.replace(F_f=0.0, F_s=0.0, c_f=0.0), ms, [r.n_c for r in runs])
    for key, want in (("F_f", F_F), ("F_s", F_S), ("v_s", V_S), ("c_f", C_F)):
        assert fit.values[key] == pytest.approx(want, rel=0.10), (key, fit.values)
    assert fit.rms_N < 5.0                            # residual of the curve fit at the level of the noise


def test_friction_brings_slow_sines_within_5_percent(friction_truth, baseline):
    # E_NRMS (5.7) down to 0.1 Hz: the fitted friction in the model against the truth; without friction
    # the slow sine misses by far more (friction is most of the force at 0.1 Hz with the bleed open)
    truth, runs, ms = friction_truth
    fit = fit_friction(truth.replace(F_f=0.0, F_s=0.0, c_f=0.0), ms, [r.n_c for r in runs])
    for n_c, f in ((43, 0.1), (15, 0.1), (0, 0.1), (15, 1.0)):
        exc = Sine(f, 0.035, cycles=1.0)
        ref = simulate(truth.replace(n_c=float(n_c)), exc, out_dt=1e-3)
        got = simulate(truth.replace(n_c=float(n_c), **fit.values), exc, out_dt=1e-3)
        bare = simulate(truth.replace(n_c=float(n_c), F_f=0.0, F_s=0.0, c_f=0.0), exc, out_dt=1e-3)
        span = ref.F.max() - ref.F.min()
        e = np.sqrt(np.mean((got.F - ref.F) ** 2)) / span
        e_bare = np.sqrt(np.mean((bare.F - ref.F) ** 2)) / span
        assert e <= 0.05, (n_c, f, e)
        if n_c == 43:
            assert e_bare > 2 * e
