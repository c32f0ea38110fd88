"""The two-stage estimation (Section 5.2) against a known truth, the fitted TOML, and the CLI.

The campaign is synthesized from the baseline with C1 scaled by 1.3 and k by 0.7
in all four correlations (tests/_fit_truth.py) and fitted starting from the
unchanged baseline: the small design of damperlab.fit.synth (quick=True).
"""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from _fit_truth import truth_damper, truth_zetas
from damperlab.cli import main
from damperlab.fit.campaign import load_campaign
from damperlab.errors import DamperlabError
from damperlab.fit.pipeline import fit_campaign, fit_valve_correlations
from damperlab.fit.pipeline_output import fitted_sources, write_params_toml
from damperlab.fit.synth import standard_design, write_campaign
from damperlab.params import load_damper
from damperlab.models import constants_of

# one worker runs this module: its module-scoped fixtures (expensive runs) are then computed once, not once
# on each xdist worker that draws one of its tests
pytestmark = pytest.mark.xdist_group("fit_pipeline")


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline

#: constants the standard campaign must identify (issue 6): C1 and C2 of all four correlations and k of the bleed
MUST_IDENTIFY = [f"{n}_{k}" for k in ("v_c", "v_r", "b_c", "b_r") for n in ("C1", "C2")] + ["k_b_c", "k_b_r"]


@pytest.fixture(scope="module")
def truth(baseline):
    return truth_damper(baseline)


@pytest.fixture(scope="module")
def design():
    return standard_design(quick=True)


@pytest.fixture(scope="module")
def campaign_dir(truth, design, tmp_path_factory):
    d = tmp_path_factory.mktemp("campaign")
    write_campaign(truth, d, design, seed=2)
    return d


@pytest.fixture(scope="module")
def result(baseline, campaign_dir):
    return fit_campaign(load_campaign(campaign_dir), baseline, workers=1)


def test_per_run_coefficients_within_2_percent(truth, design, result):
    fits = {f.run: f for f in result.stage1 + result.stage2}
    worst = 0.0
    for spec in design:
        if spec.role == "validation":
            continue
        z_true = truth_zetas(truth, spec)
        f = fits[spec.name]
        for name, value in f.zeta.items():
            worst = max(worst, abs(value / z_true[name] - 1))
    assert worst < 0.02, worst          # the bar; measured about 0.3 % with this campaign


def test_identifiable_constants_within_10_percent(truth, result):
    ident = result.identifiable()
    for key in MUST_IDENTIFY:
        assert ident[key], f"{key} not identified: {result.summary()['ci95'][key]}"
    for key, value in result.constants().items():
        if ident[key]:
            assert value == pytest.approx(getattr(truth, key), rel=0.10), key
    # the valves' k cannot be identified: at low speed the shim term C2 (a_v/a_t)^2 outweighs k 64/Re L/D
    # (tens of times), so it is kept at the input (baseline) value
    for key in ("k_v_c", "k_v_r"):
        assert not ident[key]


def test_held_out_runs_predicted_within_2_percent(result):
    assert len(result.validation) >= 3
    for v in result.validation:
        assert v.e_nrms < 0.02, v
        # the noise left after the 220 Hz filter: 0.43 x 8 N (synthetic rig's default), estimated from the data
        assert v.noise_rms == pytest.approx(0.428 * 8.0, rel=0.1)


def test_r2_and_summary(result):
    s = result.summary()
    assert set(s["constants"]) == {f"{n}_{k}" for k in ("v_c", "v_r", "b_c", "b_r") for n in ("k", "C1", "C2")}
    assert set(s["r2"]) == {"r2_v_c", "r2_v_r", "r2_b_c", "r2_b_r"}
    # no model error in the synthetic campaign and 8 N of noise: the correlations explain the runs almost fully
    assert min(s["r2"].values()) > 0.999
    # a constant kept at its input value has no interval: null in the JSON, not 0 (which would read as exact)
    for key in ("k_v_c", "k_v_r"):
        assert s["ci95"][key] is None
    assert all(s["ci95"][key] > 0 for key in MUST_IDENTIFY)


def test_unusable_run_is_named(baseline, result):
    # a run whose fitted model has no flow through a passage (Re = 0) cannot enter the correlation fit
    bad = dataclasses.replace(result.stage1[1], Re=dict(result.stage1[1].Re, v_c=0.0))
    runs = list(result.stage1)
    runs[1] = bad
    with pytest.raises(DamperlabError, match=rf"run {bad.run}: the model fitted to it has Re = 0 .* \(5.3\)"):
        fit_valve_correlations(runs, baseline)


def test_fitted_toml_is_a_parameter_set(result, tmp_path):
    path = write_params_toml(result.fitted, tmp_path / "fitted.toml", sources=fitted_sources(result))
    loaded = load_damper(path)
    for key, value in result.constants().items():
        assert getattr(loaded, key) == pytest.approx(value, rel=1e-12)
    for key in ("D_c", "theta", "p_gas0", "D_wp_r"):
        assert getattr(loaded, key) == pytest.approx(getattr(result.prior, key), rel=1e-12)
    # the shim stacks (Appendix B) come along: same stiffness, same constants vector except the fitted constants
    assert loaded.stacks.keys() == result.prior.stacks.keys()
    np.testing.assert_allclose(constants_of(loaded).array, constants_of(result.fitted).array, rtol=1e-12)
    assert "fitted (5.5)" in loaded.sources["C1_b_c"]


def test_cli_synth_and_fit(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["synth-campaign", "--damper", "tfx-baseline-thesis", "--set", "C1_b_r=4.0", "--quick", "--seed", "3",
                 "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["fit", str(out), "--damper", "tfx-baseline-thesis", "--out", str(tmp_path / "f.toml")]) == 0
    s = json.loads(capsys.readouterr().out)
    # the truth C1_b_r = 4.0 (tfx-baseline: 3.153) is recovered: measured 3.989 +- 0.007; 5 % leaves room for the
    # seed and the stage-1 error that stage 2 inherits, and still fails if the override did not reach the runs
    assert s["constants"]["C1_b_r"] == pytest.approx(4.0, rel=0.05)
    assert set(s["r2"]) == {"r2_v_c", "r2_v_r", "r2_b_c", "r2_b_r"}
    assert load_damper(tmp_path / "f.toml").C1_b_r == pytest.approx(s["constants"]["C1_b_r"])
    # the CLI ran its per-run fits in 2 worker processes (the default); serially the numbers are the same
    serial_fit = fit_campaign(load_campaign(out), load_damper("tfx-baseline-thesis"), workers=1)
    serial = serial_fit.constants()
    for key, value in serial.items():
        assert s["constants"][key] == pytest.approx(value, rel=1e-12), key
    # the API's to_dict() is what --json prints, less the two files the CLI adds (issue 9, item 1)
    assert set(serial_fit.to_dict()) == set(s) - {"fitted_toml", "report"}


def test_cli_errors_are_one_line(tmp_path, capsys):
    assert main(["fit", str(tmp_path), "--damper", "tfx-baseline-thesis", "--out", str(tmp_path / "f.toml")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("damperlab fit: error: campaign") and err.count("\n") == 1


def test_report_of_a_fit(result, campaign_dir, tmp_path):
    from damperlab.report.fit_section import write_fit_report
    index = write_fit_report(result, load_campaign(campaign_dir), tmp_path / "rep")
    text = index.read_text()
    pngs = sorted(p.name for p in (tmp_path / "rep").glob("*.png"))
    # Fig. 5.2 (two runs), 5.3, 5.4, 5.5, 5.7 and 5.8 (the held-out runs at n_c = 0, 15, 35)
    assert len(pngs) == 7, pngs
    assert "fit_bleed_overlays.png" in pngs and "cf. Fig. 5.8" in text
    # without held-out runs the report says that it cannot show the predictive quality
    bare = write_fit_report(dataclasses.replace(result, validation=()), load_campaign(campaign_dir), tmp_path / "bare")
    assert "has no held-out validation runs" in bare.read_text()
    assert len(list((tmp_path / "bare").glob("*.png"))) == 5           # Figs. 5.2 (two runs), 5.3, 5.4, 5.5
    assert "R^2 = " in text and "k_v_c" in text and "synthetic" in text


def test_campaign_fit_as_a_result_object(result):
    """Issue 9, item 1: the per-run table, the JSON summary, a figure onto given axes and a text report."""
    from damperlab.plotting import pyplot
    frame = result.to_frame()
    assert len(frame) == len(result.stage1) + len(result.stage2)
    assert list(frame["run"]) == [f.run for f in (*result.stage1, *result.stage2)]
    # stage 1 fits the valves only, stage 2 the bleed only: the other stage's columns are empty (NaN)
    s1 = frame[frame["role"] == "valve"]
    assert s1["zeta_v_c"].notna().all() and s1["zeta_b_c"].isna().all()
    assert frame.attrs["units"]["e_rms_N"] == "N"
    assert result["e_nrms"].tolist() == [f.e_nrms for f in (*result.stage1, *result.stage2)]
    assert result.to_dict()["constants"] == result.constants()
    plt = pyplot()
    fig, ax = plt.subplots()
    assert result.plot(ax) is fig and ax.lines
    plt.close(fig)
    text = result.report()
    assert "C1_v_c" in text and text.startswith("[[campaign fit")
