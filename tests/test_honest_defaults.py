"""Issue 27: one damper, one default (finding 4, section 3) and geometry that follows its source (finding 9,
section 5).

A set's adjuster positions live in the set (its ``[settings]`` table); every command uses them unless ``--set``
gives others and prints the settings it used; an exported set rides as the bundled name does.
"""
from __future__ import annotations

import json
import re
import tomllib

import numpy as np
import pytest

import damperlab as dl
from damperlab.cli import main
from damperlab.design import load_catalogue
from damperlab.design.search import Problem, Target
from damperlab.errors import DamperlabError
from damperlab.params import load_damper
from damperlab.params.export import export_set
from damperlab.params.loader import DATA
from damperlab.vehicle.dampers import damper_from_spec

#: a short B road: 30 m at 50 km/h is 2.2 s of ride, enough to compare two rides of one damper
RIDE = ["ride", "--road", "B", "--speed", "50", "--length", "30", "--seed", "1"]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _ride(capsys, damper, *extra):
    code, out, err = run(capsys, *RIDE, "--damper", f"physical:{damper}", *extra, "--json")
    assert code == 0, err
    return json.loads(out)


@pytest.mark.parametrize("extra", [(), ("--set", "n_c=20")], ids=["as-stored", "n_c=20"])
def test_an_exported_set_rides_as_the_bundled_name(capsys, tmp_path, extra):
    """Finding 4: the bundled name rode at n_c = 20 (a ride set-up keyed by its name), its export at n_c = 0."""
    bundled = _ride(capsys, "tfx-baseline", *extra)
    code, out, err = run(capsys, "params", "export", "tfx-baseline", tmp_path / "mine", "--name", "mine", *extra)
    assert code == 0, err
    exported = _ride(capsys, tmp_path / "mine" / "mine.toml")
    for key in ("rms_weighted_acc_mps2", "rms_sprung_acc_mps2", "equivalent_damping_nspm"):
        # issue 27, section 3: the same ride within 0.1 % (the export writes 12 significant digits, so the two
        # rides differ by float rounding only)
        assert exported[key] == pytest.approx(bundled[key], rel=1e-3), key
    assert exported["settings"] == bundled["settings"] == {"n_c": 20 if extra else 0}


def test_the_ride_uses_the_sets_own_settings():
    """No second default: the ride's damper is the set as every other command loads it."""
    assert damper_from_spec("physical:tfx-baseline").params == load_damper("tfx-baseline")
    assert damper_from_spec("physical:tfx-baseline", {"n_c": "20"}).params == load_damper("tfx-baseline", {"n_c": 20})
    assert "n_c = 0 clicks" in damper_from_spec("physical:tfx-baseline").label


def test_settings_live_in_the_sets_file_and_the_export_writes_them_back(tmp_path):
    for name in dl.list_dampers():
        doc = tomllib.loads((DATA / f"{name}.toml").read_text(encoding="utf-8"))
        params = load_damper(name)
        assert set(doc["settings"]) == set(params.settings) == set(params.schema.settings), name
        assert not set(doc["parameters"]) & set(params.settings), name
    files = export_set(load_damper("tfx-baseline", {"n_c": 20}), tmp_path, name="mine")
    doc = tomllib.loads(files[0].read_text(encoding="utf-8"))
    assert doc["settings"]["n_c"]["value"] == 20 and "n_c" not in doc["parameters"]
    assert load_damper(files[0]).settings == {"n_c": 20}


def test_a_settings_table_holds_only_adjusters_given_once(tmp_path):
    text = (DATA / "tfx-baseline-thesis.toml").read_text(encoding="utf-8")
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("[settings]\n", "[settings]\np_gas0 = { value = 11, unit = \"bar\", source = \"x\" }\n"),
                   encoding="utf-8")
    with pytest.raises(DamperlabError, match=r"\[settings\] p_gas0 is not an adjuster .*\(n_c\)"):
        load_damper(bad)
    twice = tmp_path / "twice.toml"
    twice.write_text(text.replace("[parameters]\n", "[parameters]\nn_c = 5\n"), encoding="utf-8")
    with pytest.raises(DamperlabError, match=r"n_c is given in both \[parameters\] and \[settings\]"):
        load_damper(twice)
    # a set written before issue 27 (n_c among the parameters) still loads, at that n_c
    old = tmp_path / "old.toml"
    old.write_text(re.sub(r"\[settings\]\nn_c[^\n]*\n", "", text).replace("[parameters]\n", "[parameters]\nn_c = 7\n"),
                   encoding="utf-8")
    assert load_damper(old).settings == {"n_c": 7}


def test_every_command_prints_the_settings_it_used(capsys, tmp_path):
    code, out, err = run(capsys, "simulate", "--damper", "tfx-baseline", "--sine", "1", "--cycles", "1")
    assert code == 0 and out.splitlines()[0] == "settings: n_c = 0 clicks", err
    code, out, err = run(capsys, "simulate", "--damper", "tfx-baseline", "--set", "n_c=20", "--sine", "1",
                         "--cycles", "1", "--json")
    assert code == 0 and json.loads(out)["settings"] == {"n_c": 20}, err
    code, out, err = run(capsys, "simulate", "--damper", "remote-reservoir-representative", "--sine", "1",
                         "--cycles", "1", "--set", "n_lsc=3")
    assert out.splitlines()[0] == ("settings: n_lsc = 3 clicks, n_hsc = 10 clicks, n_lsr = 10 clicks, "
                                   "n_hsr = 10 clicks"), err
    code, out, err = run(capsys, "pvp", "--damper", "tfx-baseline", "--freqs", "1", "--out", tmp_path / "p.csv")
    assert code == 0 and json.loads(out)["settings"] == {"n_c": 0}, err
    code, out, err = run(capsys, *RIDE, "--damper", "physical:tfx-baseline", "--set", "n_c=20")
    assert code == 0 and out.splitlines()[0] == "settings: n_c = 20 clicks", err
    code, out, err = run(capsys, *RIDE, "--damper", "lut:tfx-baseline", "--json")
    assert code == 0 and json.loads(out)["settings"] == {"n_c": 0}, err
    code, out, err = run(capsys, "params", "export", "tfx-baseline", tmp_path / "e", "--set", "n_c=5")
    assert code == 0 and "settings: n_c = 5 clicks" in err
    code, out, err = run(capsys, "sweep", "--damper", "tfx-baseline-thesis", "--vary", "p_gas0=10 bar,12 bar",
                         "--task", "cvp", "--workers", "0", "--out", tmp_path / "s.nc")
    assert code == 0 and json.loads(out)["settings"] == {"n_c": 0}, err


def test_design_prints_the_settings_of_its_design(capsys, tmp_path):
    hidden = load_damper("tfx-baseline-thesis", {"n_c": 12})
    v, dirs = np.array([0.15, 0.3, 0.15, 0.3]), ("compression", "compression", "rebound", "rebound")
    prob = Problem(hidden, (), (), Target(v, np.zeros(4), dirs), hidden.x_max / 2, load_catalogue(), 20, 6e-3, 2e-3)
    target = tmp_path / "t.csv"
    target.write_text("v_mps,F_N,direction\n" + "".join(f"{float(a)!r},{float(f)!r},{d}\n" for a, f, d in
                                                         zip(v, prob.simulate(hidden)[0], dirs, strict=True)))
    code, out, err = run(capsys, "design", "--damper", "tfx-baseline-thesis", "--target", target, "--vary", "n_c",
                         "--maxiter", "4", "--popsize", "4", "--workers", "1", "--out", tmp_path / "d.toml")
    assert code == 0, err
    best = load_damper(tmp_path / "d.toml").n_c
    assert out.splitlines()[0] == f"settings: n_c = {best:g} clicks (start: n_c = 0 clicks)"
    code, out, err = run(capsys, "design", "--damper", "tfx-baseline-thesis", "--target", target, "--vary", "n_c",
                         "--maxiter", "4", "--popsize", "4", "--workers", "1", "--out", tmp_path / "d2.toml", "--json")
    assert code == 0, err
    assert json.loads(out)["start_settings"] == {"n_c": 0} and json.loads(out)["settings"] == {"n_c": best}


# ---- finding 9, section 5: derived geometry follows its source

#: tfx-baseline's rebound stack with a 22 mm face shim (the file's own has 20 mm)
WIDER_REBOUND = {"clamp_radius": "4 mm", "seat_radius": "6.2 mm",
                 "shim": [{"radius": "11 mm", "thickness": "0.40 mm"}, {"radius": "9.5 mm", "thickness": "0.30 mm"}]}


def test_the_valve_diameter_follows_a_changed_face_shim(tmp_path):
    """Finding 9: D_v_r stayed 20 mm when the rebound stack's face shim was changed to 22 mm."""
    base = load_damper("tfx-baseline")
    wider = base.with_stack("rebound", WIDER_REBOUND)
    assert wider.D_v_r == pytest.approx(0.022, rel=1e-12) and wider.D_v_c == base.D_v_c
    assert wider.replace(p_gas0="12 bar").D_v_r == wider.D_v_r          # a later change keeps it derived
    # the stack replaced by a stiffness keeps the last face shim's diameter (nothing left to follow)
    assert wider.replace(k_s_r=4e5).D_v_r == wider.D_v_r
    # an exported set leaves D_v out, so an edit of its stack file moves it
    files = export_set(base, tmp_path, name="mine")
    assert "D_v_r" not in tomllib.loads(files[0].read_text(encoding="utf-8"))["parameters"]
    rebound = tmp_path / "stacks" / "mine-rebound.toml"
    rebound.write_text(rebound.read_text(encoding="utf-8").replace('radius = "10 mm"', 'radius = "11 mm"'),
                       encoding="utf-8")
    assert load_damper(files[0]).D_v_r == pytest.approx(0.022, rel=1e-12)


def test_a_given_valve_diameter_that_contradicts_its_stack_is_warned_about(tmp_path):
    with pytest.warns(dl.errors.GeometryWarning, match=r"D_v_r = 22 mm is given, but the face shim of "
                                                       r"\[stack.rebound\] .* is 20 mm in diameter"):
        given = load_damper("tfx-baseline", {"D_v_r": "22 mm"})
    assert given.D_v_r == pytest.approx(0.022, rel=1e-12)               # the given value is used
    with pytest.warns(dl.errors.GeometryWarning, match=r"D_v_r = 20 mm is given, but .* is 22 mm in diameter"):
        load_damper("tfx-baseline").with_stack("rebound", WIDER_REBOUND).replace(D_v_r="20 mm")
    text = (DATA / "tfx-baseline.toml").read_text(encoding="utf-8")
    mine = tmp_path / "mine.toml"
    mine.write_text(text.replace("[parameters]\n", '[parameters]\nD_v_c = { value = 28, unit = "mm", source = "mine" }\n'),
                    encoding="utf-8")
    with pytest.warns(dl.errors.GeometryWarning, match=r"mine.toml: D_v_c = 28 mm is given, .* 30 mm in diameter"):
        assert load_damper(mine).D_v_c == pytest.approx(0.028, rel=1e-12)
    # a value that agrees with its stack (to the 0.001 mm a set file writes) is no contradiction
    agree = tmp_path / "agree.toml"
    agree.write_text(text.replace("[parameters]\n", '[parameters]\nD_v_c = { value = 30.0004, unit = "mm", '
                                                    'source = "mine" }\n'), encoding="utf-8")
    assert load_damper(agree).D_v_c == pytest.approx(0.0300004, rel=1e-12)


def test_the_bundled_sets_load_without_warnings_and_keep_their_valve_diameters():
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sets = {name: load_damper(name) for name in dl.list_dampers()}
    for name, params in sets.items():
        for direction, key in (("compression", "D_v_c"), ("rebound", "D_v_r")):
            if direction in params.stacks:
                assert params.sources[key].startswith(f"derived from [stack.{direction}]"), (name, key)
    # the values the sets gave before (30 and 20 mm): exactly, so that they simulate bit for bit as before
    for name in ("tfx-baseline-thesis", "tfx-modified-thesis", "tfx-baseline"):
        assert (sets[name].D_v_c, sets[name].D_v_r) == (30.0e-3, 20.0e-3)


def test_a_set_whose_stacks_are_replaced_by_stiffnesses_exports_its_valve_diameters(tmp_path):
    # D_v_c / D_v_r follow the face shims while the stacks stand; replaced by k_s (as qa's synthetic batches do),
    # the stack is gone and the exported set must state D_v itself, else it no longer loads ("D_v_c is missing")
    from damperlab.params import load_damper
    from damperlab.params.export import set_text
    p = load_damper("tfx-baseline")
    q = p.replace(k_s_c=p.k_s_c, k_s_r=p.k_s_r)
    assert not q.stacks
    path = tmp_path / "stiff.toml"
    path.write_text(set_text(q, "stiff"), encoding="utf-8")
    back = load_damper(str(path))
    assert back.D_v_c == pytest.approx(p.D_v_c, rel=1e-6) and back.D_v_r == pytest.approx(p.D_v_r, rel=1e-6)
    assert back.k_s_c == pytest.approx(p.k_s_c, rel=1e-6)     # written to 7 significant digits
