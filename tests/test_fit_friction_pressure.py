"""Stage 0 from the chamber pressures (issue 11, part 5): friction separated from the laminar losses."""
from __future__ import annotations

import math

import numpy as np
import pytest

from damperlab.excitation import Sine
from damperlab.fit.friction import fit_friction
from damperlab.fit.friction_pressure import friction_from_pressures, pressure_force, synthesize_pressure_run
from damperlab.fit.synth import friction_design, synthesize_run
from damperlab.models.monotube_emulsion import MODEL
from damperlab.models.piston_core import pressure_force as model_pressure_force
from damperlab.params import load_damper
from damperlab.solve import simulate

from _fit_truth import truth_damper

FRICTION = {"F_f": 60.0, "F_s": 100.0, "v_s": 0.01, "c_f": 300.0}


@pytest.fixture(scope="module")
def campaign():
    prior = load_damper("tfx-baseline-thesis")           # the estimation fits the thesis' correlations
    truth = truth_damper(prior).replace(**FRICTION)        # C1 x 1.3, k x 0.7: the prior's laminar k are wrong
    specs = friction_design()
    runs = [synthesize_pressure_run(truth, s, seed=k) for k, s in enumerate(specs)]
    return prior, truth, specs, runs


def test_pressure_force_is_the_models_4_5(campaign):
    # an independent evaluation of (4.5) against the compiled model's, at arbitrary pressures (round-off)
    prior = campaign[0]
    c = MODEL.constants(prior).array
    for p_r, p_c in ((4.8e6, 1.1e6), (0.4e6, 1.2e6), (1e5, 3e5)):
        got = pressure_force(prior, np.array(p_r), np.array(p_c))
        assert float(got) == pytest.approx(model_pressure_force(p_r, p_c, c), rel=1e-12)


def test_pressures_separate_the_viscous_friction_from_the_laminar_losses(campaign):
    prior, truth, specs, runs = campaign
    fit = friction_from_pressures(prior, runs)
    # all four within 10 % of the truth whatever the loss constants (measured: F_f -0.2 %, F_s -0.1 %,
    # v_s +0.8 %, c_f +0.1 %, with 8 N load-cell and 2 kPa pressure noise)
    for key, want in FRICTION.items():
        assert fit.values[key] == pytest.approx(want, rel=0.10), (key, fit.values)
    assert fit.rms_N < 2.0                                  # the curve fit's residual: noise level
    # the same runs by force alone, with the prior's hydraulic share H(v): the viscous friction takes up the
    # prior's wrong laminar bleed loss (k_b 1/0.7 of the truth's) and misses by far more than 10 %
    ms = [synthesize_run(truth, s, seed=k) for k, s in enumerate(specs)]
    force_only = fit_friction(prior, ms, [s.n_c for s in specs])
    assert abs(force_only.values["c_f"] / FRICTION["c_f"] - 1.0) > 0.10


def test_fitted_friction_brings_slow_sines_within_5_percent(campaign):
    # E_NRMS (5.7) down to 0.1 Hz with the pressure-fitted friction in the model, against the truth
    prior, truth, _, runs = campaign
    fit = friction_from_pressures(prior, runs)
    for n_c, f in ((43, 0.1), (15, 0.1), (0, 0.1), (15, 1.0)):
        exc = Sine(f, 0.035 if 2 * math.pi * f * 0.035 < 0.25 else 0.005, cycles=1.0)
        ref = simulate(truth.replace(n_c=float(n_c)), exc, out_dt=1e-3)
        got = simulate(truth.replace(n_c=float(n_c), **fit.values), exc, out_dt=1e-3)
        e = np.sqrt(np.mean((got.F - ref.F) ** 2)) / (ref.F.max() - ref.F.min())
        assert e <= 0.05, (n_c, f, e)
