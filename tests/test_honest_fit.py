"""Issue 27, "fits that tell the truth": `fit` fits only what the set's valve law reads, a verdict gates `fit`
and `identify`, and `--set` refuses a key the set's valve law ignores.

1. `synth-campaign` on tfx-baseline then `fit` gave exit 0 with the six valve constants of (5.3)/(5.4)
   "fitted", though its orifice-gap law never reads them: the fitted set simulated exactly as the start.
2. A fit with R^2 < 0 and held-out E_NRMS of 114 % exited 0; now it carries a failing verdict, exit 4.
3. `--set k_v_c=0 ...` (all 12 loss constants) on tfx-baseline was accepted and listed as overrides.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from _badinput import assert_refused, cli
from damperlab.errors import DamperlabError, DamperlabWarning
from damperlab.fit.campaign import load_campaign
from damperlab.fit.identify_synth import write_folder
from damperlab.fit.pipeline import fit_campaign
from damperlab.fit.verdict import DEFAULT_MAX_ENRMS, EXIT_FAILED, Verdict, judge
from damperlab.models import model_of
from damperlab.params import load_damper
from damperlab.params.loader import DATA
from damperlab.params.laws import LAW_KEYS, ignored_keys

VALVE_CONSTANTS = ("k_v_c", "C1_v_c", "C2_v_c", "k_v_r", "C1_v_r", "C2_v_r")
BLEED_CONSTANTS = ("k_b_c", "C1_b_c", "C2_b_c", "k_b_r", "C1_b_r", "C2_b_r")


@pytest.fixture(scope="module")
def baseline_campaign(tmp_path_factory):
    """The quick campaign measured on the default damper (orifice-gap valves), held-out sines included."""
    out = tmp_path_factory.mktemp("honest") / "campaign"
    code, _, err = cli("synth-campaign", "--damper", "tfx-baseline", "--quick", "--seed", "1", "--out", out)
    assert code == 0, err
    return out


# ---- 1. the map law -> keys, and `fit` on a law that ignores its constants ------------------------------------

def _valve_blocks(params) -> np.ndarray:
    c = model_of(params).constants(params)
    return np.concatenate([c.block("v_c"), c.block("v_r")])


def _changed(key: str, value):
    """A clearly different, valid value of *key* (a preload or a stop the set may not have)."""
    if key.startswith("dp_pre"):
        return 2.0e5
    if key.startswith("y_max"):
        return 0.4e-3 if value is None else 0.5 * value
    return 0.8 * value


@pytest.mark.parametrize("law", sorted(LAW_KEYS))
def test_each_law_reads_exactly_its_own_keys(law):
    # the map is checked against the laws themselves: a key listed for a law changes the valves' passage blocks
    # under it, and a key listed for the other law changes nothing at all (bit for bit: the key is never read)
    p = load_damper("tfx-baseline-thesis").replace(loss_model=law)
    before = _valve_blocks(p)
    for other, keys in LAW_KEYS.items():
        for key in keys:
            after = _valve_blocks(p.replace(**{key: _changed(key, getattr(p, key))}))
            if other == law:
                assert not np.array_equal(after, before), f"{law} does not read {key}, though LAW_KEYS says so"
            else:
                assert np.array_equal(after, before), f"{law} reads {key}, which LAW_KEYS gives to {other}"
    assert set(ignored_keys(p.values)) == {k for o, ks in LAW_KEYS.items() if o != law for k in ks}


def test_fit_refuses_a_valve_law_that_ignores_the_fitted_constants(baseline_campaign, tmp_path):
    # before: exit 0 and a set whose six "fitted" valve constants the orifice-gap law never reads
    out = tmp_path / "fitted.toml"
    code, stdout, err = cli("fit", baseline_campaign, "--damper", "tfx-baseline", "--out", out, "--workers", "1")
    assert_refused(code, err, "tfx-baseline", "orifice-gap", *VALVE_CONSTANTS, "(5.3)", "(5.4)",
                   "tfx-baseline-thesis", "identify")
    assert stdout == "" and not out.exists()
    # the API refuses it as well (the workbench's fit page calls it)
    with pytest.raises(DamperlabError, match="orifice-gap law"):
        fit_campaign(load_campaign(baseline_campaign), load_damper("tfx-baseline"))


# ---- 2. the verdict ----------------------------------------------------------------------------------------------

def test_verdict_fails_on_negative_r2_and_on_held_out_enrms():
    # the figures of the issue: r2_b_c = -1.12 and a held-out E_NRMS of 114 %
    v = judge({"r2_v_c": 0.99, "r2_b_c": -1.12}, [("val1", 0.05), ("val2", 1.14)])
    assert isinstance(v, Verdict) and not v.passed and len(v.reasons) == 2
    assert "r2_b_c = -1.12" in v.reasons[0] and "val2" in v.reasons[1] and "114 %" in v.reasons[1]
    assert v.line().startswith("verdict: FAIL: r2_b_c")
    assert judge({"r2_v_c": 0.2}, [("val", DEFAULT_MAX_ENRMS)]).line() == "verdict: PASS"     # at, not above
    assert not judge({}, [("val", None)]).passed                                              # diverged
    assert not judge({}, [("val", 0.05)], max_enrms=0.01).passed
    assert judge({"r2": math.nan}, []).passed          # an undefined R^2 (all runs alike) is not below 0
    with pytest.raises(DamperlabError, match="--max-enrms"):
        judge({}, [], max_enrms=0.0)


def test_fit_verdict_fails_first_exits_4_and_writes_everything(baseline_campaign, tmp_path):
    # the thesis' correlations fitted to runs of the orifice-gap damper: measured R^2 of the bleed -1.28 and
    # held-out E_NRMS up to 60 % on this campaign, far beyond the 10 % default (before: exit 0)
    out, rep = tmp_path / "fitted.toml", tmp_path / "report"
    code, stdout, err = cli("fit", baseline_campaign, "--damper", "tfx-baseline-thesis", "--out", out,
                            "--report", rep, "--workers", "1")
    assert code == EXIT_FAILED, err
    first = err.splitlines()[0]
    assert first.startswith("verdict: FAIL: ") and "below 0" in first and "exceeds --max-enrms 10 %" in first
    doc = json.loads(stdout)
    assert next(iter(doc)) == "verdict" and doc["verdict"]["passed"] is False
    assert doc["verdict"]["max_enrms"] == pytest.approx(0.10)
    assert any(r.startswith("held-out run validation_") for r in doc["verdict"]["reasons"])
    # every output is still written, and the fitted set loads
    assert load_damper(out).C1_b_c == pytest.approx(doc["constants"]["C1_b_c"])
    assert "verdict: FAIL: " in (rep / "index.html").read_text()


def test_fit_verdict_passes_on_its_own_law(tmp_path):
    camp = tmp_path / "campaign"
    code, _, err = cli("synth-campaign", "--damper", "tfx-baseline-thesis", "--quick", "--seed", "1", "--out", camp)
    assert code == 0, err
    code, stdout, err = cli("fit", camp, "--damper", "tfx-baseline-thesis", "--out", tmp_path / "f.toml",
                            "--workers", "1")
    assert code == 0, err
    assert err.splitlines()[0] == "verdict: PASS"
    doc = json.loads(stdout)
    assert next(iter(doc)) == "verdict" and doc["verdict"] == {"passed": True, "reasons": [], "max_enrms": 0.1}
    # a stricter threshold than the held-out runs meet fails the same fit (the truth itself leaves the rig's
    # 8 N of noise, so no run is predicted within 0.001 %)
    code, _, err = cli("fit", camp, "--damper", "tfx-baseline-thesis", "--out", tmp_path / "g.toml",
                       "--workers", "1", "--max-enrms", "0.001")
    assert code == EXIT_FAILED and err.startswith("verdict: FAIL: held-out run validation_"), err
    code, _, err = cli("fit", camp, "--damper", "tfx-baseline-thesis", "--out", tmp_path / "h.toml",
                       "--max-enrms", "-3")
    assert_refused(code, err, "--max-enrms")


def test_identify_verdict_first_line_exit_4_and_outputs(tmp_path):
    sf = write_folder(tmp_path / "runs", "monotube-emulsion", speeds_inps=(6.0, 10.0), held_out_speeds=(8.0,),
                      cycles=2, seed=4)
    args = ["identify", sf.folder, "--type", "monotube-emulsion", "--profile", sf.profile,
            "--set", f"D_c={sf.truth.D_c}", "--set", f"D_rod={sf.truth.D_rod}", "--set", f"x_max={sf.truth.x_max}",
            "--out", tmp_path / "id.toml", "--workers", "1", "--starts", "1", "--max-nfev", "10",
            # the held-out runs carry the rig's load-cell noise, so none is predicted within 0.001 %
            "--max-enrms", "0.001"]
    for h in sf.held_out:
        args += ["--hold-out", h]
    code, stdout, err = cli(*args)
    assert code == EXIT_FAILED, err
    first = stdout.splitlines()[0]
    assert first.startswith("verdict: FAIL: held-out run ") and "exceeds --max-enrms 0.001 %" in first
    assert all(h in first for h in sf.held_out)
    assert load_damper(tmp_path / "id.toml").type == "monotube-emulsion"       # still written


# ---- 3. --set of a key the set's valve law does not read ---------------------------------------------------------

def test_set_refuses_the_loss_constants_the_orifice_gap_law_ignores():
    # before: all twelve accepted, listed by `params show` as overrides, and nothing changed
    sets = [a for k in VALVE_CONSTANTS + BLEED_CONSTANTS for a in ("--set", f"{k}=0")]
    code, stdout, err = cli("params", "show", "tfx-baseline", *sets)
    assert_refused(code, err, "--set", "tfx-baseline", 'loss_model = "orifice-gap"', *VALVE_CONSTANTS,
                   'loss_model = "thesis-correlations"')
    assert stdout == "" and "k_b_c" not in err          # the bleed's constants are read by its needle: not named
    with pytest.raises(DamperlabError, match="does not use k_v_c"):
        load_damper("tfx-baseline", {"k_v_c": 0.0})
    # a key of the orifice-gap law on a set on the thesis' correlations, likewise
    code, _, err = cli("params", "show", "tfx-baseline-thesis", "--set", "Cd_gap=0.5")
    assert_refused(code, err, "Cd_gap", 'loss_model = "thesis-correlations"')


def test_set_takes_the_keys_the_law_reads():
    # the bleed's constants on the orifice-gap set, and the valve constants once the law that reads them is selected
    assert load_damper("tfx-baseline", {"k_b_c": 2.0}).k_b_c == 2.0
    p = load_damper("tfx-baseline", {"loss_model": "thesis-correlations", "k_v_c": 2.0})
    assert (p.loss_model, p.k_v_c) == ("thesis-correlations", 2.0)
    assert load_damper("tfx-baseline-thesis", {"loss_model": "orifice-gap", "Cd_gap": 0.5}).Cd_gap == 0.5


def test_set_file_key_the_law_ignores_is_warned_by_name(tmp_path):
    # a set file of the thesis' law with a curtain coefficient of its own: loaded, and the key named as unread
    text = (DATA / "tfx-baseline-thesis.toml").read_text()
    path = tmp_path / "mine.toml"
    path.write_text(text.replace("[parameters]", '[parameters]\nCd_gap = { value = 0.5, unit = "1", source = "mine" }', 1))
    with pytest.warns(DamperlabWarning, match=r"mine.toml: .*thesis-correlations law .*does not use Cd_gap"):
        assert load_damper(path).Cd_gap == 0.5
