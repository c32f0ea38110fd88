"""Issue 27: `damperlab identify` answers honestly (findings 2 and 10, section 1).

- a dyno profile whose file-name field holds a quantity (the gas charge) mapped to nothing is refused in one line,
  and the README's example profile maps it;
- a fitted parameter the runs cannot fix apart from another (or from a quantity held at the prior without being
  known, the gas charge that no run carries) is reported as not identifiable, with the parameter it trades with;
- a damper of another size than the type's template is identified from its bore, rod and stroke: the template's
  inside is scaled to them (fit/scaling.py); three runs of one setting, at several speeds or at one speed and
  several gas charges, identify what they can and hold the rest at the scaled prior.

Records are short (2 crank turns) and few (3 to 4 training runs), as in tests/test_identify.py.
"""
from __future__ import annotations

import json
import math
import re
import tomllib
from pathlib import Path

import pytest
from _badinput import cli

from damperlab.errors import DamperlabError
from damperlab.fit.identification import identify
from damperlab.fit.identify_prior import prior_set
from damperlab.fit.identify_synth import write_folder
from damperlab.fit.scaling import RULES, scale_template
from damperlab.measurements.profiles import load_profile, unmapped_quantities

# one worker runs this module: its module-scoped fixtures (expensive runs) are then computed once, not once
# on each xdist worker that draws one of its tests
pytestmark = pytest.mark.xdist_group("honest_identify")

#: the tutorial that writes the profile (it was the README's until issue 25 moved it into docs/)
README = Path(__file__).resolve().parents[1] / "docs" / "tutorials" / "dyno.md"
#: the issue's acceptance limit on an identified parameter (tests/test_identify.py's REL_TOL)
REL_TOL = 0.10
#: a 25 mm race damper's outside (issue 27, finding 10)
SMALL = {"D_c": "25 mm", "D_rod": "12 mm", "x_max": "50 mm"}


def _readme_profile() -> str:
    text = README.read_text(encoding="utf-8")
    m = re.search(r"cat > my-dyno\.toml <<'TOML'\n(.*?)\nTOML\n", text, re.S)
    assert m, "the dyno tutorial's my-dyno.toml block"
    return m.group(1)


def _one_line(code, err, *words):
    assert code == 2, err
    lines = [ln for ln in err.strip().splitlines() if ln]
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], lines[0]


# ---- finding 2: a quantity on the file names mapped to nothing ------------------------------------------------

#: the README's profile before issue 27: the gas charge and the speed on the file names, mapped to nothing
UNMAPPED = """[profile]
name = "my-dyno"
[columns]
time = "Timestamp"
position = "Displacement (mm)"
force = "Force (N)"
temperature = "Temperature (C)"
[convention]
force_positive = "compression"
position_positive = "compression"
position_zero = "min"
[filename]
pattern = "t{trial}_{hsc}_{hsr}_{lsc}_{lsr}_s{speed_inps}_n{cycles}_{gas_psi}psi"
[settings]
lsc = { key = "n_c" }
"""


def test_unmapped_quantities_are_found(tmp_path):
    p = tmp_path / "my-dyno.toml"
    p.write_text(UNMAPPED)
    found = {f: (what, hint) for f, what, hint in unmapped_quantities(load_profile(p))}
    assert set(found) == {"gas_psi", "speed_inps"}       # trial, cycles and the clicks are no quantities
    assert found["gas_psi"] == ("a gas pressure", '[settings] gas_psi = { key = "p_gas0", unit = "psi" }')
    assert found["speed_inps"][0] == "a speed" and 'unit = "in/s"' in found["speed_inps"][1]
    # the unit written after a field names its quantity too, and [filename] ignore says "mapped to nothing on purpose"
    p.write_text('[filename]\npattern = "r{n}_{p}bar_{T}C_{clicks}"\nignore = ["T"]\n')
    assert [(f, what) for f, what, _ in unmapped_quantities(load_profile(p))] == [("p", "a gas pressure")]
    for name in ("crank-dyno-example", "generic", "damperlab"):
        assert unmapped_quantities(load_profile(name)) == []
    p.write_text('[filename]\npattern = "r{n}"\nignore = ["gas"]\n')
    with pytest.raises(DamperlabError, match="ignore 'gas' is not a field"):
        load_profile(p)


def test_readme_profile_maps_the_gas_charge(tmp_path):
    p = tmp_path / "my-dyno.toml"
    p.write_text(_readme_profile())
    prof = load_profile(p)
    assert unmapped_quantities(prof) == []
    assert prof.settings["gas_psi"] == ("p_gas0", "psi")


@pytest.fixture(scope="module")
def emulsion(tmp_path_factory):
    # the README's case: the runs charged to 150 psi (10.34 bar), 3.4 % above the template's 10 bar; training at 6
    # and 10 in/s at two settings, no held-out run (the charge would differ)
    folder = tmp_path_factory.mktemp("emulsion")
    return write_folder(folder, "monotube-emulsion", speeds_inps=(6.0, 10.0), held_out_speeds=(), cycles=2, seed=7,
                        gas_psi=(150.0, 195.0))


def test_identify_refuses_a_gas_charge_mapped_to_nothing(emulsion, tmp_path):
    prof = tmp_path / "my-dyno.toml"
    prof.write_text(UNMAPPED.replace('lsc = { key = "n_c" }', 'lsc = { key = "n_c" }\n[metadata]\n'
                                     'speed_inps = { key = "v_peak_nominal_mps", unit = "in/s" }'))
    code, _, err = cli("identify", emulsion.folder, "--type", "monotube-emulsion", "--profile", prof,
                       "--set", "D_c=46 mm", "--out", tmp_path / "never.toml", "--workers", "1")
    _one_line(code, err, "my-dyno.toml", "'gas_psi'", "a gas pressure", "mapped to nothing",
              '[settings] gas_psi = { key = "p_gas0", unit = "psi" }', "ignore")
    assert not (tmp_path / "never.toml").exists()


# ---- section 1 bullet 4: not identifiable, with the pair -----------------------------------------------------

def _no_gas_profile(sf, path: Path) -> Path:
    """The folder's profile with the gas field left unused on purpose ([filename] ignore)."""
    text = sf.profile.read_text()
    gas = 'gas_psi = { key = "p_gas0", unit = "psi" }\n'
    assert gas in text
    path.write_text(text.replace(gas, "").replace('glob = "*.csv"', 'glob = "*.csv"\nignore = ["gas_psi"]'))
    return path


def test_a_field_both_mapped_and_ignored_is_refused(emulsion, tmp_path):
    p = tmp_path / "both.toml"
    p.write_text(emulsion.profile.read_text().replace('glob = "*.csv"', 'glob = "*.csv"\nignore = ["gas_psi"]'))
    with pytest.raises(DamperlabError, match="'gas_psi' is both mapped"):
        load_profile(p)


def test_a_value_that_trades_with_the_unstated_gas_charge_is_not_identifiable(emulsion, tmp_path):
    # the gas field deliberately ignored: the template's 10 bar stands in for the runs' 10.34 bar
    prof = _no_gas_profile(emulsion, tmp_path / "nogas.toml")
    known = {"D_c": emulsion.truth.D_c, "D_rod": emulsion.truth.D_rod, "x_max": emulsion.truth.x_max}
    res = identify([emulsion.folder], "monotube-emulsion", profile=prof, known=known, workers=1, starts=1,
                   max_nfev=30, cross_validate=False)
    (gas,) = [e for e in res.estimates if e.key == "L_gas0"]
    truth = emulsion.true_values["L_gas0"]
    # the fit moved L_gas0 far from the truth to make up for the charge (3.4 % on p_gas0 moves it by about 25 %)...
    assert abs(gas.value / truth - 1.0) > REL_TOL
    # ... and says so: not identifiable, trading with p_gas0, and its interval (which holds the charge's 5 %)
    # reaches the truth
    assert gas.status == "not identifiable" and not gas.identifiable
    assert gas.correlated_with == "p_gas0" and "p_gas0" in gas.reason and "--set" in gas.reason
    assert gas.ci95 is not None and abs(gas.value - truth) <= gas.ci95
    doc = json.loads(json.dumps(res.summary()))
    assert doc["parameters"]["L_gas0"]["correlated_with"] == "p_gas0"
    assert doc["parameters"]["L_gas0"]["status"] == "not identifiable"
    # whatever is still "identified" is within the 10 % of the truth
    for e in res.estimates:
        if e.identifiable and e.key in emulsion.true_values:
            assert abs(e.value / emulsion.true_values[e.key] - 1.0) <= REL_TOL, e
    # a not-identifiable parameter names the one it trades with where one is correlated
    for e in res.estimates:
        if e.status == "not identifiable" and e.correlated_with is not None and e.correlation_r is not None:
            assert abs(e.correlation_r) >= 0.9


def test_cli_table_and_written_set_say_not_identifiable(emulsion, tmp_path):
    prof = _no_gas_profile(emulsion, tmp_path / "nogas.toml")
    code, out, err = cli("identify", emulsion.folder, "--type", "monotube-emulsion", "--profile", prof,
                         "--set", f"D_c={emulsion.truth.D_c}", "--set", f"D_rod={emulsion.truth.D_rod}",
                         "--set", f"x_max={emulsion.truth.x_max}", "--out", tmp_path / "id.toml", "--workers", "1",
                         "--starts", "1", "--max-nfev", "30")
    assert code == 0, err
    (row,) = [ln for ln in out.splitlines() if ln.startswith("L_gas0 ")]
    assert "NOT IDENTIFIABLE" in row and "p_gas0" in row
    src = tomllib.loads((tmp_path / "id.toml").read_text())["parameters"]["L_gas0"]["source"]
    assert "NOT identifiable" in src and "p_gas0" in src


# ---- finding 10: a damper of any size from bore, rod and stroke --------------------------------------------------

def test_scaling_rules_follow_geometric_similarity():
    tpl = prior_set("remote-reservoir")
    small, scaled = scale_template(tpl, SMALL)
    s, s_r, s_x = 25 / 46, 12 / 16, 50 / 78
    by = {x.key: x for x in scaled}
    # exact arithmetic of the rules (double precision only)
    assert small.D_c == pytest.approx(0.025, rel=1e-12) and small.x_max == pytest.approx(0.050, rel=1e-12)
    assert small.D_v_c == pytest.approx(tpl.D_v_c * s, rel=1e-12) and small.D_v_c < small.D_c
    assert small.D_wp == pytest.approx(tpl.D_wp * s, rel=1e-12)
    assert small.k_s_c == pytest.approx(tpl.k_s_c * s, rel=1e-12)
    assert small.F_0_hsc == pytest.approx(tpl.F_0_hsc * s ** 2, rel=1e-12)
    assert small.D_lsr == pytest.approx(tpl.D_lsr * s_r, rel=1e-12)
    assert small.L_gas0 == pytest.approx(tpl.L_gas0 * s_r ** 2 * s_x / s ** 2, rel=1e-12)
    # the gas volume over the rod's displaced volume is kept (4.20): pi D_res^2 / 4 L_gas0 against A_rod x_max
    def ratio(p):
        return p.D_res ** 2 * p.L_gas0 / (p.D_rod ** 2 * p.x_max)
    assert ratio(small) == pytest.approx(ratio(tpl), rel=1e-12)
    # pressures, dimensionless constants and the oil are the template's
    for key in ("p_gas0", "dp_open_chk", "Cd_orifice", "k_v_c", "mu", "beta_l", "n_v_c"):
        if key in small.schema.by_name:
            assert getattr(small, key) == getattr(tpl, key), key
    assert all(by[k].rule == RULES[k][3] for k in by if k in RULES)
    assert "scaled from the template" in small.sources["D_v_c"]
    # the same outside as the template's: nothing changes
    same, none = scale_template(tpl, {"D_c": tpl.D_c, "D_rod": tpl.D_rod, "x_max": tpl.x_max})
    assert none == [] and same is tpl


@pytest.fixture(scope="module")
def small_damper():
    """The remote-reservoir template scaled to the 25 mm damper: the hidden truth's starting point."""
    return scale_template(prior_set("remote-reservoir"), SMALL)[0]


def test_small_damper_identified_from_bore_rod_and_stroke(small_damper, tmp_path):
    # three runs of one setting at three speeds; the hidden damper is the scaled template with its inside perturbed
    # (fit.identify_synth.TRUTH_FACTORS, 40 N of friction)
    sf = write_folder(tmp_path / "runs", "remote-reservoir", prior=small_damper, speeds_inps=(6.0, 8.0, 10.0),
                      training_settings=(10,), held_out_speeds=(), cycles=2, seed=11)
    code, out, err = cli("identify", sf.folder, "--type", "remote-reservoir", "--profile", sf.profile,
                         "--set", "D_c=25 mm", "--set", "D_rod=12 mm", "--set", "x_max=50 mm",
                         "--out", tmp_path / "id.toml", "--workers", "1", "--starts", "1", "--max-nfev", "30",
                         "--json")
    assert code == 0, err                                  # before: "D_v_c = 30 mm is wider than the bore D_c = 25 mm"
    doc = json.loads(out)
    assert doc["scaled_template"]["D_v_c"]["factor"] == pytest.approx(25 / 46, rel=1e-12)
    params = doc["parameters"]
    ident = {k: v for k, v in params.items() if v["status"] == "identified"}
    assert ident, params
    # what is identified is within the 10 % of the truth; what is held says it is held at the scaled prior
    for key, v in ident.items():
        assert abs(v["value"] / sf.true_values[key] - 1.0) <= REL_TOL, (key, v, sf.true_values[key])
    held = {k: v for k, v in params.items() if v["status"] == "held"}
    assert any("scaled to the given outside" in v["reason"] for v in held.values()), held
    # the training runs are reproduced (the truth is in the model family; 3 N of noise)
    assert all(r["e_nrms"] is not None and r["e_nrms"] < 0.03 for r in doc["runs"])
    written = tomllib.loads((tmp_path / "id.toml").read_text())["parameters"]
    assert written["D_v_c"]["value"] * {"m": 1.0, "mm": 1e-3}[written["D_v_c"]["unit"]] == pytest.approx(
        0.030 * 25 / 46, rel=1e-9)
    code, _, err = cli("simulate", "--damper", tmp_path / "id.toml", "--sine", "2", "--amplitude", "0.01",
                       "--cycles", "1", "--json")
    assert code == 0, err


def test_one_speed_several_gas_charges_with_the_shims_given(small_damper, tmp_path):
    # three runs of one setting at one speed and three gas charges, the shims given: not refused; the valves' change
    # with speed is held at the scaled prior and said so, the rest fitted
    sf = write_folder(tmp_path / "runs", "remote-reservoir", prior=small_damper, speeds_inps=(10.0,),
                      training_settings=(10,), training_gas_psi=(150.0, 174.0, 200.0), held_out_speeds=(),
                      cycles=2, seed=12)
    known = {**SMALL, "D_v_c": "16 mm", "D_v_r": "11 mm"}
    res = identify([sf.folder], "remote-reservoir", profile=sf.profile, known=known, workers=1, starts=1,
                   max_nfev=30)
    assert sorted(r.settings["p_gas0"] for r in res.training()) == pytest.approx(
        [g * 4.4482216152605 / 0.0254 ** 2 for g in (150.0, 174.0, 200.0)], rel=1e-9)
    by = {e.key: e for e in res.estimates}
    for key in ("k_s_c", "k_s_r", "F_0_hsc"):
        assert by[key].status == "held" and "1 peak speed(s)" in by[key].reason, by[key]
        assert "scaled to the given outside" in by[key].reason
    assert any("1 peak speed(s)" in w for w in res.warnings)
    fitted = [e for e in res.estimates if e.status in ("identified", "not identifiable")]
    assert fitted, res.estimates
    # identified means within 10 % of the truth; a value the held valve shape moves is not identifiable, named
    for e in fitted:
        if e.identifiable:
            assert abs(e.value / sf.true_values[e.key] - 1.0) <= REL_TOL, e
        else:
            assert e.reason, e
    assert math.isfinite(max(r.e_nrms for r in res.training()))
