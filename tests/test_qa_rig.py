"""A spec run as a programme on the virtual rig (issue 26): one sine per target speed for each serial, each part
judged as it finishes, runs and verdicts in the lab store; a speed beyond the rig refused before the ram moves."""
from __future__ import annotations

import json

from _badinput import assert_refused, cli

from damperlab.qa.judge import judge_point, run_points
from damperlab.qa.spec import load_spec
from damperlab.qa.store import stored_verdicts
from damperlab.rig.store import LabStore

SPEC = """
[spec]
name = "rig test"
amplitude = "25 mm"
cycles = 3
[[target]]
direction = "rebound"
v_mps = 0.262
F_N = 2480
tol_rel = 0.14
[[target]]
direction = "compression"
v_mps = 0.262
F_N = 1260
tol_N = 5
[[target]]
direction = "rebound"
v_mps = 0.45
F_N = 3600
tol_rel = 0.14
"""


def test_rig_run_spec_judges_each_part_from_its_stored_runs(tmp_path):
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(SPEC)
    store = tmp_path / "lab.db"
    code, out, err = cli("rig", "run", "--damper", "tfx-baseline", "--virtual", "--spec", spec_path, "--serial", "A1",
                         "--serial", "A2", "--store", store, "--report", tmp_path / "rep", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert "part 1/2 A1" in err and "part 2/2 A2" in err          # said as each part finishes
    assert [p["serial"] for p in doc["parts"]] == ["A1", "A2"]
    spec = load_spec(spec_path)
    with LabStore(store) as lab:
        runs = lab.list_runs()
        assert len(runs) == 2 * len(spec.velocities) and all(r["complete"] for r in runs)
        # each part's verdict is its own stored runs judged again: runs 0-1 are A1's, 2-3 A2's
        for k, part in enumerate(doc["parts"]):
            pts = [p for r in runs[2 * k:2 * k + 2] for p in run_points(spec, lab.measurement(r["run_id"]))[0]]
            for q in part["points"]:
                (pt,) = [p for p in pts if str(p.direction) == q["direction"]
                         and abs(p.v_mps - q["v_mps"]) < 0.05 * q["v_mps"]]
                assert pt.F_N == q["F_N"]
                t = next(t for t in spec.targets if str(t.direction) == q["direction"] and t.v_mps == q["v_mps"])
                assert judge_point(t, pt.F_N)[1] is q["pass"]
    # the compression band of +-5 N is tighter than the rig's noise: that point fails, and so the parts
    assert not any(p["pass"] for p in doc["parts"])
    assert [v["serial"] for v in stored_verdicts(store)] == ["A1", "A2"]
    assert (tmp_path / "rep" / "report.pdf").read_bytes().startswith(b"%PDF")


def test_a_spec_speed_beyond_the_rig_is_refused_before_the_ram_moves(tmp_path):
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(SPEC.replace("v_mps = 0.45", "v_mps = 1.047"))
    store = tmp_path / "lab.db"
    code, _out, err = cli("rig", "run", "--damper", "tfx-baseline", "--virtual", "--spec", spec_path, "--serial", "A1",
                          "--store", store)
    assert_refused(code, err, "spec.toml")
    assert not store.exists() or LabStore(store).list_runs() == []
