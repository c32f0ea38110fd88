"""`damperlab identify` on synthetic truth for every bundled type, its bad input, and `fit` on every type.

The acceptance of issue 13: a folder of synthetic crank-dyno runs of a hidden damper (its inside changed by
known factors, fit.identify_synth.TRUTH_FACTORS, plus 40 N of friction) at several speeds, three settings and
two gas charges with load-cell noise; identified from the outside dimensions (bore, rod, stroke, the gas
charge on the file names) and the type only. The identifiable parameters must come back within 10 % and the
held-out runs (another speed, another setting, another gas charge) be predicted within 3 % E_NRMS (5.7).
Records are short (2 crank turns) to keep the suite fast; benchmarks/bench_identify.py runs the 12-run case.
"""
from __future__ import annotations

import json
import shutil
import tomllib

import pytest

from _badinput import cli
from damperlab.fit.identification import identify, write_identified
from damperlab.fit.identify_synth import write_folder
from damperlab.models import get_model

# one worker runs this module: its module-scoped fixtures (expensive runs) are then computed once, not once
# on each xdist worker that draws one of its tests
pytestmark = pytest.mark.xdist_group("identify")

TYPES = ("monotube-emulsion", "monotube-ifp", "twin-tube", "remote-reservoir")
#: the issue's acceptance limits
REL_TOL = 0.10
HELD_OUT_E_NRMS = 0.03


def _known(sf) -> dict[str, float]:
    return {"D_c": sf.truth.D_c, "D_rod": sf.truth.D_rod, "x_max": sf.truth.x_max}


@pytest.fixture(scope="module", params=TYPES)
def identified(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp(request.param.replace("-", "_"))
    # training: 6 and 10 in/s at the lowest and highest setting, first gas charge; held out: 8 in/s at the middle
    # setting and the second gas charge
    sf = write_folder(folder, request.param, speeds_inps=(6.0, 10.0), held_out_speeds=(8.0,), cycles=2, seed=3)
    res = identify([sf.folder], request.param, profile=sf.profile, known=_known(sf), hold_out=sf.held_out,
                   workers=1, starts=1, max_nfev=30)
    return request.param, sf, res


def _true_value(sf, key):
    model = get_model(sf.truth.type)
    v = getattr(sf.truth, key, None)
    if v is None:
        v = model.derived(sf.truth, model.constants(sf.truth))[key]
    return float(v)


def test_identifiable_parameters_within_10_percent(identified):
    type_name, sf, res = identified
    ident = [e for e in res.estimates if e.identifiable]
    # the runs must identify something real: the friction and at least one port area of the piston
    names = {e.key for e in ident}
    assert "F_f" in names and names & {"D_wp", "D_wp_r"}, (type_name, [(e.key, e.status, e.reason)
                                                                       for e in res.estimates])
    errors = {e.key: e.value / _true_value(sf, e.key) - 1.0 if _true_value(sf, e.key) else e.value
              for e in ident}
    # F_f's truth is 40 N (not 0), so every entry is a relative error
    assert all(abs(err) <= REL_TOL for err in errors.values()), (type_name, errors)
    # every verdict is backed by its interval: identifiable means a 95 % half-width within 10 % of the value
    assert all(e.ci95 is not None and e.ci95 <= REL_TOL * abs(e.value) for e in ident)
    # what is held is held at the prior's value and says why
    for e in res.estimates:
        if e.status == "held":
            assert e.value == e.prior and e.reason


def test_held_out_runs_predicted_within_3_percent(identified):
    type_name, sf, res = identified
    held = res.held_out()
    assert [r.file for r in held] == sf.held_out
    # the held-out run differs from every training run in speed, setting and gas charge
    key = res.setting_keys[0]
    for h in held:
        for t in res.training():
            assert h.settings[key] != t.settings[key] and h.settings["p_gas0"] != t.settings["p_gas0"]
            assert abs(h.speed - t.speed) > 0.02
    assert all(r.e_nrms is not None and r.e_nrms <= HELD_OUT_E_NRMS for r in held), \
        (type_name, [(r.file, r.e_nrms) for r in res.runs])
    # the training runs are reproduced at least as well (the truth is in the model family; noise is 3 N)
    assert max(r.e_nrms for r in res.training()) <= HELD_OUT_E_NRMS


def test_identified_set_loads_everywhere(identified, tmp_path):
    type_name, sf, res = identified
    out = write_identified(res, tmp_path / "identified.toml")
    doc = tomllib.loads(out.read_text())
    assert doc["meta"]["type"] == type_name
    assert sorted(doc["meta"]["identified_from"]["runs"]) == sorted(r.file for r in res.training())
    assert doc["meta"]["identified_from"]["held_out"] == sf.held_out
    code, stdout, err = cli("params", "show", out, "--json")
    assert code == 0, err
    shown = json.loads(stdout)
    assert shown["type"] == type_name
    code, stdout, err = cli("simulate", "--damper", out, "--sine", "1", "--amplitude", "0.02", "--cycles", "1", "--json")
    assert code == 0, err


def test_viscosity_temperature_coefficient_held_without_temperature_spread(identified):
    type_name, sf, res = identified
    if type_name != "monotube-emulsion":         # the only bundled type whose sets hold Walther's law
        assert "nu_2" not in {e.key for e in res.estimates}
        return
    # the crank dyno's runs all start at its 24 degC ambient: the spread is a few kelvin, below the 10 K needed
    (e,) = [e for e in res.estimates if e.key == "nu_2"]
    assert e.status == "held" and e.value == e.prior == sf.truth.nu_2 / 1.2
    assert "less than the 10 K" in e.reason and res.temperature["per_run"] is False
    assert res.temperature["spread_K"] < 10.0


def test_viscosity_temperature_coefficient_from_runs_at_several_temperatures(tmp_path):
    # runs made at 20 and 50 degC oil (each run at its own temperature: Walther's viscosity, the charge's
    # pressure, the oil's expansion), temperature crossed with speed and setting; the hidden oil's nu_2 is 1.2x the
    # prior's (Walther's slope B about 17 % flatter), nu_1 the prior's
    sf = write_folder(tmp_path, "monotube-emulsion", speeds_inps=(6.0, 10.0), held_out_speeds=(8.0,), cycles=2,
                      seed=3, temperatures_C=(20.0, 50.0))
    res = identify([sf.folder], "monotube-emulsion", profile=sf.profile, known=_known(sf), hold_out=sf.held_out,
                   workers=1, starts=1, max_nfev=30)
    temps = sorted(round(r.temperature_C) for r in res.training())
    assert temps == [20, 20, 50, 50] and round(res.held_out()[0].temperature_C) == 35
    assert res.temperature["per_run"] is True and res.temperature["spread_K"] > 25.0
    (e,) = [e for e in res.estimates if e.key == "nu_2"]
    assert e.identifiable and e.status == "identified", (e, res.held)
    # the issue's 10 % on the coefficient; the prior (1/1.2 of the truth, 17 % off) would fail it
    assert abs(e.value / sf.truth.nu_2 - 1.0) <= REL_TOL, (e.value, sf.truth.nu_2)
    assert e.ci95 is not None and e.ci95 <= REL_TOL * e.value
    assert "level of Walther's law" in res.held["nu_1"]
    # the rest is identified as at one temperature, and the held-out run at 35 degC is predicted within 3 %
    errs = {x.key: x.value / _true_value(sf, x.key) - 1.0 for x in res.estimates if x.identifiable}
    assert all(abs(v) <= REL_TOL for v in errs.values()), errs
    assert all(r.e_nrms is not None and r.e_nrms <= HELD_OUT_E_NRMS for r in res.runs)
    # the written set's mu at T_ref_C is the identified law's (Walther at 30 degC times rho_l0)
    from damperlab.physics.temperature import walther_viscosity
    p = res.params
    summary = res.summary()
    assert summary["temperature"]["fitted"] == ["nu_2"] and summary["runs"][0]["temperature_C"] is not None
    from damperlab.fit.identification import identified_sources
    assert identified_sources(res)["mu"].startswith("from the viscosity-temperature law")
    assert p.nu_2 == e.value and p.mu == pytest.approx(walther_viscosity(p.T_ref_C, p.nu_1, p.T_1_C, p.nu_2, p.T_2_C)
                                                       * p.rho_l0, rel=1e-12)


def test_cli_identify_json_and_report(tmp_path):
    sf = write_folder(tmp_path / "runs", "monotube-emulsion", speeds_inps=(6.0, 10.0), held_out_speeds=(8.0,),
                      cycles=2, seed=4)
    args = ["identify", sf.folder, "--type", "monotube-emulsion", "--profile", sf.profile,
            "--set", f"D_c={sf.truth.D_c}", "--set", f"D_rod={sf.truth.D_rod}", "--set", f"x_max={sf.truth.x_max}",
            "--out", tmp_path / "id.toml", "--report", tmp_path / "report", "--workers", "1", "--starts", "2",
            "--max-nfev", "20", "--json"]
    for h in sf.held_out:
        args += ["--hold-out", h]
    code, stdout, err = cli(*args)
    assert code == 0, err
    doc = json.loads(stdout)
    roles = {r["file"]: r["role"] for r in doc["runs"]}
    assert [f for f, role in roles.items() if role == "held-out"] == sf.held_out
    assert all(0 <= r["e_nrms"] < 1 for r in doc["runs"])           # a fraction, not per cent
    assert len(doc["starts"]) == 2 and sum(s["best"] for s in doc["starts"]) == 1
    assert doc["parameters"]["F_f"]["identifiable"] is True
    page = (tmp_path / "report" / "index.html").read_text()
    for fig in ("identify_enrms.png", "identify_overlays.png", "identify_correlation.png"):
        assert (tmp_path / "report" / fig).stat().st_size > 5000 and fig in page
    meta = tomllib.loads((tmp_path / "id.toml").read_text())["meta"]
    assert meta["identified_from"]["command"].startswith("damperlab identify")


def test_leave_one_setting_out_without_hold_out(tmp_path):
    sf = write_folder(tmp_path, "monotube-emulsion", speeds_inps=(6.0, 10.0), held_out_speeds=(), cycles=2, seed=5)
    res = identify([sf.folder], "monotube-emulsion", profile=sf.profile, known=_known(sf), workers=1, starts=1,
                   max_nfev=20)
    assert res.validation == "leave-one-setting-out"
    assert all(r.role == "training" for r in res.runs)
    # every run is predicted by the damper identified without its setting; the needle law extrapolates from one
    # setting to the other within 5 % (both settings are needed for the area per click, so it is held then)
    assert all(r.e_nrms_cv is not None and r.e_nrms_cv < 0.05 for r in res.runs), [(r.file, r.e_nrms_cv)
                                                                                  for r in res.runs]
    assert all(r.e_nrms_cv >= 0.5 * r.e_nrms for r in res.runs)


# ---- bad input: one line naming the problem -------------------------------------------------------------------

@pytest.fixture(scope="module")
def small_folder(tmp_path_factory):
    return write_folder(tmp_path_factory.mktemp("bad"), "monotube-emulsion", speeds_inps=(6.0, 10.0),
                        held_out_speeds=(8.0,), cycles=2, seed=6)


def _identify(sf, *extra):
    return cli("identify", *extra, "--type", "monotube-emulsion", "--profile", sf.profile, "--out",
               sf.folder.parent / "never.toml", "--workers", "1")


def _one_line(code, err, *words):
    assert code == 2
    lines = [ln for ln in err.strip().splitlines() if ln]
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], lines[0]


def test_too_few_runs(small_folder):
    code, _, err = _identify(small_folder, *small_folder.files[:2])
    _one_line(code, err, "2 training run(s)", "at least 3")


def test_mixed_dampers_by_file_name(small_folder, tmp_path):
    for f in small_folder.files:
        shutil.copy(f, tmp_path / f.name)
    shutil.copy(small_folder.files[0], tmp_path / "other_damper_run7.csv")
    code, _, err = _identify(small_folder, tmp_path)
    _one_line(code, err, "different dampers", "other_damper_run7.csv")


def test_mixed_dampers_by_metadata(small_folder, tmp_path):
    for f in small_folder.files:
        shutil.copy(f, tmp_path / f.name)
        side = f.with_name(f.name + ".json")
        if side.exists():
            doc = json.loads(side.read_text())
            if f == small_folder.files[1]:
                doc["damper"] = "a competitor's shock"
            (tmp_path / side.name).write_text(json.dumps(doc))
    code, _, err = _identify(small_folder, tmp_path)
    _one_line(code, err, "different dampers", "metadata damper", "a competitor's shock")


def test_nothing_the_runs_could_constrain(small_folder):
    given = []
    for key in ("D_wp", "D_wp_r", "k_s_c", "k_s_r", "dp_pre_c", "dp_pre_r", "P", "F_f", "L_gas0"):
        given += ["--set", f"{key}={getattr(small_folder.truth, key)}"]
    code, _, err = _identify(small_folder, small_folder.folder, *given)
    _one_line(code, err, "no effective parameter the runs could constrain")


def test_hold_out_matching_none_or_all(small_folder):
    code, _, err = _identify(small_folder, small_folder.folder, "--hold-out", "*_s99_*")
    _one_line(code, err, "--hold-out '*_s99_*' matches none")
    code, _, err = _identify(small_folder, small_folder.folder, "--hold-out", "*.csv")
    _one_line(code, err, "matches every one", "nothing is left to fit")


@pytest.mark.filterwarnings("ignore::damperlab.errors.MeasurementWarning")    # sensor noise at the stroke ends
def test_set_takes_a_partial_damper_set(small_folder, tmp_path):
    from damperlab.fit.identify_prior import parse_known
    truth = small_folder.truth
    known = tmp_path / "known.toml"
    known.write_text(f"""[meta]
type = "monotube-emulsion"
description = "what the data sheet says"

[parameters]
D_c = {{ value = {truth.D_c * 1e3!r}, unit = "mm", source = "measured with a calliper" }}
D_rod = "{truth.D_rod * 1e3!r} mm"
F_f = {{ value = 40.0, unit = "N" }}
""")
    got = parse_known([str(known), f"x_max={truth.x_max}"], "monotube-emulsion")
    # the file's values in SI, merged with KEY=VALUE (F_f from the file is then given, never fitted)
    assert got["D_c"] == pytest.approx(truth.D_c, rel=1e-12) and got["D_rod"] == pytest.approx(truth.D_rod, rel=1e-12)
    assert got["F_f"] == 40.0 and got["x_max"] == str(truth.x_max)
    res = identify([small_folder.folder], "monotube-emulsion", profile=small_folder.profile, known=got,
                   hold_out=small_folder.held_out, workers=1, starts=1, max_nfev=20)
    (ff,) = [e for e in res.estimates if e.key == "F_f"]
    assert ff.status == "given" and ff.value == 40.0
    assert res.params.D_c == pytest.approx(truth.D_c, rel=1e-12)
    assert all(r.e_nrms <= HELD_OUT_E_NRMS for r in res.runs)


@pytest.mark.parametrize("text,words", [
    ("[parameters]\nD_c = { value = 46, unit = \"mm\" }\nbogus = 3\n", ["bogus", "unknown to a monotube-emulsion"]),
    ("[parameters]\nD_c = 46\n", ["D_c", "no unit"]),
    ("[parameters]\nD_c = { value = 46, unit = \"kg\" }\n", ["D_c", "kg"]),
    ("[meta]\ntype = \"twin-tube\"\n[parameters]\nD_c = \"46 mm\"\n", ["twin-tube", "--type is monotube-emulsion"]),
    ("[geometry]\nD_c = \"46 mm\"\n", ["unknown tables", "geometry"]),
    ("[parameters\n", ["not valid TOML"]),
    ("[meta]\nname = \"x\"\n", ["no [parameters] table"]),
])
def test_set_file_refused_in_one_line(small_folder, tmp_path, text, words):
    bad = tmp_path / "known.toml"
    bad.write_text(text)
    code, _, err = _identify(small_folder, small_folder.folder, "--set", bad)
    _one_line(code, err, "known.toml", *words)


def test_set_file_missing_or_key_twice(small_folder, tmp_path):
    code, _, err = _identify(small_folder, small_folder.folder, "--set", tmp_path / "nope.toml")
    _one_line(code, err, "nope.toml", "no such file")
    known = tmp_path / "known.toml"
    known.write_text("[parameters]\nD_c = \"46 mm\"\n")
    code, _, err = _identify(small_folder, small_folder.folder, "--set", known, "--set", "D_c=46 mm")
    _one_line(code, err, "D_c", "given in a --set file")


def test_runs_that_move_no_parameter(small_folder, monkeypatch):
    # the type's candidates exist, but the runs move none of them enough to fit it: refused in one line (the
    # pre-screen; made to fire here by a threshold no parameter reaches)
    import sys
    monkeypatch.setattr(sys.modules["damperlab.fit.identification"], "PRESCREEN_SENSITIVITY", 50.0)
    code, _, err = _identify(small_folder, small_folder.folder, "--json")       # --json: no progress lines
    _one_line(code, err, "the runs cannot constrain any parameter of the monotube-emulsion type", "D_wp")


# ---- issue 10: `damperlab fit` on every type through the CLI -----------------------------------------------------

@pytest.mark.parametrize("damper,keys", [("remote-reservoir-representative", {"v_r", "lsr", "lsc"}),
                                         ("twin-tube-representative", {"v_r", "bv", "b_c", "b_r"})])
def test_fit_on_other_types_through_the_cli(damper, keys, tmp_path):
    from damperlab.fit.synth import RunSpec, write_campaign
    from damperlab.params import load_damper
    truth = load_damper(damper)
    specs = ([RunSpec("valve", 0, "triangle", v, 0.012) for v in (0.05, 0.1, 0.15, 0.2)]
             + [RunSpec("bleed", n, "triangle", v, 0.012) for n in (10, 30) for v in (0.05, 0.15)])
    write_campaign(truth, tmp_path / "camp", specs, seed=2)
    code, stdout, err = cli("fit", tmp_path / "camp", "--damper", damper, "--out", tmp_path / "fit.toml",
                            "--workers", "1", "--report", tmp_path / "rep")
    doc = json.loads(stdout)
    # the verdict (issue 27): no held-out runs here, so it fails exactly where a correlation's R^2 is below 0
    # (the remote reservoir's LSR needle: measured R^2 = -5.9 on these four bleed runs), with exit status 4
    negative = sorted(k for k, r2 in doc["r2"].items() if r2 < 0)
    assert doc["verdict"]["passed"] == (not negative) and code == (4 if negative else 0), err
    assert all(any(k in r for r in doc["verdict"]["reasons"]) for k in negative)
    assert doc["type"] == truth.type
    assert {k.split("_", 1)[1] for k in doc["constants"]} == keys
    stages = {r["stage"] for r in doc["per_run"].values()}
    assert stages == set(get_model(truth.type).fit_stages)
    fitted = tomllib.loads((tmp_path / "fit.toml").read_text())
    assert fitted["meta"]["type"] == truth.type
    code, _, err = cli("params", "show", tmp_path / "fit.toml", "--json")
    assert code == 0, err
    # every per-run coefficient reproduces its run's plateaus: the truth is the prior itself, so what is left is
    # the rig's 8 N of noise and the constant-coefficient law's own misfit (below 2 % of the force range)
    assert all(r["e_nrms"] < 0.02 for r in doc["per_run"].values()), doc["per_run"]
    assert "per-run coefficients" in (tmp_path / "rep" / "index.html").read_text()
