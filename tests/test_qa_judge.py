"""Judging a synthetic batch (issue 26, items 2 and 3): 8 parts whose stack stiffness and bleed are scattered
around the nominal. The verdicts agree with a direct computation from each part's PVP (`damperlab pvp`), Cpk with
the textbook formula, the band edge is judged by the stated rule, bad input is one line, inputs stay unchanged."""
from __future__ import annotations

import dataclasses
import json
import shutil
import statistics
import tomllib

import pytest
from _badinput import assert_refused, cli, sha
from _qa_batch import AMPLITUDE, N_PARTS, VELOCITIES, make_batch, nominal

from damperlab.conventions import Direction
from damperlab.qa import synthetic as S
from damperlab.qa.judge import judge_batch, judge_point
from damperlab.qa.spec import Gas, Target, load_spec, parse_spec

# one worker runs this module: its module-scoped fixtures (expensive runs) are then computed once, not once
# on each xdist worker that draws one of its tests
pytestmark = pytest.mark.xdist_group("qa_judge")


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    root = tmp_path_factory.mktemp("qa")
    spec, folder, overrides = make_batch(root)
    return root, spec, folder, overrides


@pytest.fixture(scope="module")
def judged(batch):
    root, spec, folder, _ = batch
    before = sha(root)
    code, out, err = cli("qa", spec, folder, "--out", root / "out", "--json")
    assert code == 0, err
    return json.loads(out), before


def test_inputs_are_never_modified(batch, judged):
    root, spec, folder, _ = batch
    doc, before = judged
    out = root / "out"
    after = sha(spec) + "".join(sha(p) for p in sorted(folder.rglob("*")) if p.is_file())
    shutil.move(out, root.parent / f"{root.name}-out")         # the only new thing in root is the output folder
    try:
        assert sha(root) == before
    finally:
        shutil.move(root.parent / f"{root.name}-out", out)
    assert after


def test_json_has_the_issues_fields_and_exit_0_with_failing_parts(judged):
    doc, _ = judged
    assert len(doc["parts"]) == N_PARTS
    for p in doc["parts"]:
        assert set(p) >= {"serial", "pass", "points"}
        assert len(p["points"]) == 2 * len(VELOCITIES)
        for q in p["points"]:
            assert set(q) >= {"direction", "v_mps", "F_N", "lo_N", "hi_N", "margin", "pass"}
    assert len(doc["stats"]) == 2 * len(VELOCITIES)
    for s in doc["stats"]:
        assert set(s) >= {"direction", "v_mps", "mean_N", "std_N", "cp", "cpk", "n"}
        assert s["n"] == N_PARTS
    passed = [p["pass"] for p in doc["parts"]]
    # the batch is made to hold both (12 % stack scatter against 6 % rebound bands); exit status 0 all the same
    assert any(passed) and not all(passed)
    assert doc["yield"] == pytest.approx(sum(passed) / N_PARTS)


def test_verdicts_agree_with_each_parts_pvp(batch, judged):
    """Each part's runs through `damperlab pvp --gas-compensate --cycles 3`, judged by hand against the bands."""
    root, spec_path, folder, _ = batch
    doc, _ = judged
    spec = load_spec(spec_path)
    for part in doc["parts"]:
        code, out, err = cli("pvp", folder / part["serial"], "--gas-compensate", "--cycles", str(spec.cycles),
                             "--out", root / f"pvp-{part['serial']}.csv")
        assert code == 0, err
        pvp = json.loads(out)["points"]
        ok = True
        for q in part["points"]:
            (pt,) = [p for p in pvp if p["direction"] == q["direction"]
                     and abs(p["v_peak_mps"] - q["v_mps"]) < 0.05 * q["v_mps"]]
            resisting = pt["F_N"] if q["direction"] == "rebound" else -pt["F_N"]
            # the same runs through the same processing: equal but for the last bits of the arithmetic
            assert q["F_N"] == pytest.approx(resisting, rel=1e-9, abs=1e-6)
            t = next(t for t in spec.targets if str(t.direction) == q["direction"] and t.v_mps == q["v_mps"])
            inside = t.lo_N <= resisting <= t.hi_N
            assert q["pass"] is inside
            assert q["margin"] == pytest.approx(min(resisting - t.lo_N, t.hi_N - resisting), abs=1e-6)
            ok &= inside
        assert part["pass"] is ok


def test_judged_forces_follow_each_parts_own_physics(batch, tmp_path):
    """Synthetic truth: each part's judged force is its own design's noise-free force (its scattered stiffness
    and bleed). Judged with the gas force included: the static gas force measured at the reversals
    (rig.conventions.static_gas_force, as `pvp --gas-compensate` measures it) moves by up to ~50 N with the LVDT's
    0.02 mm noise at 0.131 m/s (the reversal sample shifts where the force is steep), which this test keeps out."""
    _root, spec_path, folder, overrides = batch
    spec = parse_spec(tomllib.loads(spec_path.read_text().replace('gas = "subtract"', 'gas = "include"')), "s.toml")
    p0 = nominal()
    res = judge_batch(spec, [folder / f"SN{i + 1:04d}" for i in range(3)])
    for part, over in zip(res.parts, overrides[:3], strict=True):
        truth = S.design_points(p0.replace(**over), VELOCITIES, AMPLITUDE, gas=Gas.INCLUDE)
        for q in part.points:
            (t,) = [t for t in truth if t.direction is q.target.direction and abs(t.v_mps - q.target.v_mps) < 0.01]
            # the sensor noise moves a point by a few newtons (8 N RMS load-cell noise passes the 220 Hz filter
            # as ~3.4 N and is averaged over 3 cycles); the compression point at 1.047 m/s, whose force changes
            # steeply near the velocity peak, moves by up to 1.4 % with the LVDT's 0.02 mm (measured over noise
            # seeds 0-7): 2 % + 10 N
            assert q.F_N == pytest.approx(t.F_N, rel=0.02, abs=10.0)
    # and the scatter is seen: the parts' rebound forces at 0.524 m/s differ by more than that
    F = [next(q.F_N for q in p.points if q.target.direction is Direction.REBOUND and q.target.v_mps == 0.524)
         for p in res.parts]
    assert max(F) - min(F) > 0.02 * max(F)


def test_cpk_is_the_textbook_formula(judged):
    doc, _ = judged
    for s in doc["stats"]:
        F = [q["F_N"] for p in doc["parts"] for q in p["points"]
             if q["direction"] == s["direction"] and q["v_mps"] == s["v_mps"]]
        mu, sigma = statistics.fmean(F), statistics.stdev(F)          # stdev: the sample standard deviation (n - 1)
        lo, hi = s["lo_N"], s["hi_N"]
        assert s["mean_N"] == pytest.approx(mu, rel=1e-12)
        assert s["std_N"] == pytest.approx(sigma, rel=1e-12)
        assert s["cp"] == pytest.approx((hi - lo) / (6 * sigma), rel=1e-12)
        assert s["cpk"] == pytest.approx(min(hi - mu, mu - lo) / (3 * sigma), rel=1e-12)


def test_band_edge_rule_a_force_on_the_edge_passes():
    t = Target(Direction.REBOUND, 0.262, 1000.0, 900.0, 1100.0, "target[0]")
    assert judge_point(t, 900.0) == (0.0, True)
    assert judge_point(t, 1100.0) == (0.0, True)
    import math
    below, above = math.nextafter(900.0, 0.0), math.nextafter(1100.0, 2000.0)
    assert judge_point(t, below)[1] is False and judge_point(t, below)[0] < 0
    assert judge_point(t, above)[1] is False and judge_point(t, above)[0] < 0


def test_a_part_exactly_on_its_band_edge_passes(batch, judged, tmp_path):
    """The spec's lower edge set to a part's measured force exactly: that point passes with margin 0."""
    _root, spec_path, folder, _ = batch
    doc, _ = judged
    part = doc["parts"][0]
    q = part["points"][0]
    d = tomllib.loads(spec_path.read_text())
    for row in d["target"]:
        row.pop("tol_rel")
        if row["direction"] == q["direction"] and row["v_mps"] == q["v_mps"]:
            row.update(lo_N=q["F_N"], hi_N=q["F_N"] + 100.0, F_N=q["F_N"])
        else:
            row.update(lo_N=-1e6, hi_N=1e6)
    spec = parse_spec(d, "edge.toml")
    res = judge_batch(spec, [folder / part["serial"]])
    (pv,) = res.parts
    pt = next(p for p in pv.points if p.target.lo_N == q["F_N"])
    assert pt.F_N == q["F_N"] and pt.margin == 0.0 and pt.passed and pv.passed


def _spec_text(batch, old, new):
    _root, spec_path, _folder, _ = batch
    text = spec_path.read_text()
    assert old in text
    return text.replace(old, new, 1)


def test_a_target_velocity_no_run_reaches_is_refused_naming_the_key(batch, tmp_path):
    _root, _spec, folder, _ = batch
    p = tmp_path / "spec.toml"
    p.write_text(_spec_text(batch, "[[target]]", '[[target]]\ndirection = "rebound"\nv_mps = 2.0\nF_N = 9000\n'
                                                 'tol_rel = 0.1\n\n[[target]]'))
    before = sha(folder)
    code, _o, err = cli("qa", p, folder, "--out", tmp_path / "out")
    assert_refused(code, err, "target[0].v_mps", "SN0001", "2 m/s")
    assert sha(folder) == before


def test_two_runs_at_one_velocity_are_refused_unless_the_spec_averages(batch, tmp_path):
    _root, spec_path, folder, _ = batch
    part = tmp_path / "SN9001"
    shutil.copytree(folder / "SN0001", part)
    for ext in ("", ".json"):
        shutil.copy(part / f"v0.262.csv{ext}", part / f"v0.262-repeat.csv{ext}")
    for f in part.glob("*.json"):         # the copies keep the serial of their folder
        d = json.loads(f.read_text())
        d.get("metadata", d).pop("serial", None)
        f.write_text(json.dumps(d))
    code, _o, err = cli("qa", spec_path, part, "--out", tmp_path / "out")
    assert_refused(code, err, "v0.262.csv", "v0.262-repeat.csv", "spec.repeats")
    avg = tmp_path / "avg.toml"
    avg.write_text(_spec_text(batch, 'repeats = "refuse"', 'repeats = "average"'))
    code, out, err = cli("qa", avg, part, "--out", tmp_path / "out2", "--json")
    assert code == 0, err
    (p,) = json.loads(out)["parts"]
    q = next(q for q in p["points"] if q["direction"] == "rebound" and q["v_mps"] == 0.262)
    assert len(q["runs"]) == 2


def test_runs_outside_the_temperature_window_are_refused_and_listed(batch, tmp_path):
    _root, _spec, folder, _ = batch
    p = tmp_path / "spec.toml"
    p.write_text(_spec_text(batch, "temperature_C = [20.0, 40.0]", "temperature_C = [30.0, 40.0]"))
    code, out, err = cli("qa", p, folder / "SN0001", folder / "SN0002", "--out", tmp_path / "out", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["parts"] == [] and doc["yield"] is None
    assert len(doc["refused"]) == 2 * len(VELOCITIES)
    assert all("spec.temperature_C" in r["reason"] and "25 degC" in r["reason"] for r in doc["refused"])
    assert {s["serial"] for s in doc["not_judged"]} == {"SN0001", "SN0002"}
    html = (tmp_path / "out" / "report.html").read_text()
    assert "Refused runs" in html and "v0.131.csv" in html


def test_runs_grouped_by_serial_from_metadata(batch, tmp_path):
    """Loose run files (no part folder) are grouped by the serial in their metadata."""
    _root, spec_path, folder, _ = batch
    files = sorted(str(f) for s in ("SN0003", "SN0004") for f in (folder / s).glob("*.csv"))
    res = judge_batch(load_spec(spec_path), files)
    assert [p.serial for p in res.parts] == ["SN0003", "SN0004"]
    ref = judge_batch(load_spec(spec_path), [folder / "SN0003", folder / "SN0004"])
    assert [dataclasses.replace(p, runs=()) for p in res.parts] == [dataclasses.replace(p, runs=()) for p in ref.parts]


def test_workers_give_the_same_verdicts(batch):
    _root, spec_path, folder, _ = batch
    spec = load_spec(spec_path)
    parts = [folder / "SN0001", folder / "SN0002", folder / "SN0005"]
    assert judge_batch(spec, parts, workers=2).to_dict() == judge_batch(spec, parts).to_dict()


def test_loose_files_grouped_by_the_serial_in_their_names_through_a_profile(batch, judged, tmp_path):
    """No part folders, no serial in the sidecars: a profile's file-name pattern {serial}_v{speed} gives each run
    its part."""
    _root, spec_path, folder, _ = batch
    doc, _ = judged
    loose = tmp_path / "loose"
    loose.mkdir()
    for serial, name in (("SN0003", "SN0003"), ("SN0004", "0042")):       # a serial of digits keeps its zeros
        for f in (folder / serial).glob("*.csv"):
            shutil.copy(f, loose / f"{name}_{f.stem}.csv")
            side = json.loads(f.with_name(f.name + ".json").read_text())
            side.pop("serial")
            (loose / f"{name}_{f.stem}.csv.json").write_text(json.dumps(side))
    prof = tmp_path / "line.toml"
    prof.write_text('[profile]\nname = "line"\n[filename]\npattern = "{serial}_v{speed}"\n')
    code, out, err = cli("qa", spec_path, *sorted(loose.glob("*.csv")), "--profile", prof, "--out",
                         tmp_path / "out", "--json")
    assert code == 0, err
    got = {p["serial"]: p for p in json.loads(out)["parts"]}
    assert sorted(got) == ["0042", "SN0003"]
    ref = {p["serial"]: p for p in doc["parts"]}
    for serial, p in got.items():
        for q, r in zip(p["points"], ref["SN0004" if serial == "0042" else serial]["points"], strict=True):
            # the same runs, only named differently
            assert q["F_N"] == r["F_N"]


def test_an_output_folder_over_the_parts_is_refused_in_one_line_and_nothing_changes(batch):
    # the refusal comes before the output folder is looked at: no "replacing damperlab's earlier output" note
    # ahead of it (the parts' folder is damperlab's synthetic output, so that note would be printed first)
    root, spec, folder, _ = batch
    before = sha(folder)
    code, out, err = cli("qa", spec, folder, "--out", folder)
    assert_refused(code, err, "--out", "holds the input")
    assert sha(folder) == before
