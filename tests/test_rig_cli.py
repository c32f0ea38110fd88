"""``damperlab rig``: run, list, export, programme, limits; exports read unchanged by process, pvp, compare
and the campaign reader of fit; bad input refused in one line; a run killed with SIGKILL mid-run."""
from __future__ import annotations

import hashlib
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from damperlab.cli import main
from damperlab.fit.campaign import load_campaign
from damperlab.rig.store import LabStore


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline

BASE = ["--virtual", "--damper", "tfx-baseline-thesis", "--set", "n_c=20"]


def run(argv, capsys, code=0):
    rc = main([str(a) for a in argv])
    out = capsys.readouterr()
    assert rc == code, out.err
    return out


def run_json(argv, capsys):
    return json.loads(run(argv, capsys).out)


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """A store with two sine runs of the issue's example (fewer cycles) at 1 and 2 Hz."""
    d = tmp_path_factory.mktemp("rigcli")
    db = d / "lab.db"
    ids = []
    for f in (1, 2):
        rc = main(["rig", "run", *BASE, "--sine", str(f), "--amplitude", "39 mm", "--cycles", "6",
                   "--store", str(db), "--json", "--note", f"sine {f} Hz"])
        assert rc == 0
    with LabStore(db) as st:
        ids = [r["run_id"] for r in st.list_runs()]
    return d, db, ids


def test_run_list_and_export_make_rig_records(store, capsys, tmp_path):
    d, db, ids = store
    listed = run_json(["rig", "list", "--store", db, "--json"], capsys)
    assert [r["run_id"] for r in listed["runs"]] == ids
    assert all(r["complete"] and r["n_samples"] == 2000 * 6 / f + 1 for r, f in zip(listed["runs"], (1, 2), strict=True))
    assert listed["runs"][0]["operator_note"] == "sine 1 Hz" and listed["runs"][0]["n_c"] == 20
    out = run_json(["rig", "export", ids[1], "--store", db, "--out", tmp_path / "run2.csv"], capsys)
    assert out["samples"] == 6001
    # a plain table (pandas reads it with no options) and the record's metadata in its JSON sidecar (issue 9)
    import pandas as pd
    frame = pd.read_csv(tmp_path / "run2.csv")
    assert list(frame.columns) == ["t_s", "x_m", "F_N"] and len(frame) == 6001
    side = json.loads((tmp_path / "run2.csv.json").read_text())
    assert side["written_by"].startswith("written by damperlab")
    expected = {"damper": "tfx-baseline-thesis", "n_c": 20, "excitation": "sine 2 Hz, amplitude 39 mm", "freq_hz": 2,
                "run_id": ids[1], "run_status": "complete", "operator_note": "sine 2 Hz", "synthetic": True}
    for key, value in expected.items():
        assert side[key] == value, key
    assert len(side["damper_hash"]) == 64
    with LabStore(db) as st:
        meta = st.run(ids[1])["metadata"]
    steps = [e["action"] for e in meta["procedure_log"]]
    assert steps[0] == "connect" and "installed_done" in steps and steps[-1] == "save"
    assert meta["damper"]["values"]["n_c"] == 20 and meta["rig"]["rig"] == "virtual"


def test_process_pvp_and_compare_read_an_export_unchanged(store, capsys, tmp_path):
    d, db, ids = store
    files = []
    for k, rid in enumerate(ids):
        files.append(tmp_path / f"r{k}.csv")
        run(["rig", "export", rid, "--store", db, "--out", files[-1]], capsys)
    proc = run_json(["process", files[1], "--out", tmp_path / "p.csv", "--cycles", "4"], capsys)
    assert proc["freq_hz"] == 2.0 and proc["freq_source"] == "from the file's metadata" and proc["n_avg"] == 4
    pvp = run_json(["pvp", *files, "--out", tmp_path / "pvp.csv", "--cycles", "4"], capsys)
    v = sorted(p["v_peak_mps"] for p in pvp["points"] if p["direction"] == "rebound")
    # peak speeds 2 pi f A of the two sines, within the filtered estimate (0.5 %)
    np.testing.assert_allclose(v, [2 * np.pi * f * 0.039 for f in (1, 2)], rtol=5e-3)
    cmp = run_json(["compare", files[1], "--damper", "tfx-baseline-thesis", "--set", "n_c=20", "--skip", "0.5"], capsys)
    # the virtual rig's force is the model on the actual motion plus 8 N noise: E_NRMS well under 1 %
    assert cmp["e_nrms"] < 0.01


def test_fit_campaign_reader_takes_virtual_rig_exports(capsys, tmp_path):
    db = tmp_path / "lab.db"
    for nc in (0, 10):
        run(["rig", "run", "--virtual", "--damper", "tfx-baseline-thesis", "--set", f"n_c={nc}", "--triangle", "0.1",
             "--amplitude", "15 mm", "--cycles", "2", "--store", db], capsys)
    camp = tmp_path / "campaign"
    camp.mkdir()
    with LabStore(db) as st:
        for k, r in enumerate(st.list_runs()):
            st.export(r["run_id"], camp / f"run{k}.csv")
    c = load_campaign(camp)
    assert sorted((r.role, r.n_c) for r in c.runs) == [("bleed", 10), ("valve", 0)]


def test_programme_runs_in_one_go_with_progress(capsys, tmp_path):
    toml = tmp_path / "prog.toml"
    toml.write_text('[programme]\nname = "small PVP"\ndamper = "tfx-baseline-thesis"\namplitude = "10 mm"\ncycles = 2\n'
                    'speeds = [0.1, 0.2]\nn_c = { from = 10, to = 20, step = 10 }\n')
    out = run(["rig", "programme", toml, "--virtual", "--store", tmp_path / "lab.db", "--json"], capsys)
    s = json.loads(out.out)
    assert s["done"] == s["planned"] == 4 and all(r["status"] == "complete" for r in s["runs"])
    assert out.err.count("damperlab rig programme: run ") == 4 and "run 4/4" in out.err
    with LabStore(tmp_path / "lab.db") as st:
        runs = st.list_runs()
    assert [r["n_c"] for r in runs] == [10, 10, 20, 20]
    log = [e["action"] for e in st.run(runs[1]["run_id"])["metadata"]["procedure_log"]]
    assert log.count("answer_install") == 2          # same needle setting: "no" at step 6, no re-install
    assert "save" in log


def test_limits_figure(capsys, tmp_path):
    s = run_json(["rig", "limits", "--damper", "tfx-baseline-thesis", "--out", tmp_path / "fig33.png"], capsys)
    assert Path(s["output"]).stat().st_size > 20_000
    assert s["max_speed_mps"] == pytest.approx(0.58) and s["damper_stroke_m"] == pytest.approx(0.078)


@pytest.mark.parametrize("argv, match", [
    (["--length-max", "300 mm", "--length-min", "332 mm", "--sine", "1"], "maximum length 300 mm is not above"),
    (["--length-max", "700 mm", "--length-min", "400 mm", "--sine", "1"], "is larger than the ram can travel"),
    (["--sine", "2", "--amplitude", "39 mm", "--set", "n_c=0"], "predicted damper force 13."),
    (["--sine", "1", "--amplitude", "45 mm"], "leaves the permitted 0.00..78.00 mm"),
    (["--sine", "4", "--amplitude", "30 mm"], "exceeds the supply limit 0.58 m/s"),
])
def test_bad_input_is_one_line_and_nothing_runs(argv, match, capsys, tmp_path):
    db = tmp_path / "lab.db"
    base = BASE if "--set" not in argv else BASE[:3]     # a --set given twice is refused (issue 17): one n_c
    out = run(["rig", "run", *base, *argv, "--store", db], capsys, code=2)
    assert match in out.err and out.err.count("\n") == 1 and out.out == ""
    assert not db.exists()                              # refused before the store is even opened


def test_not_a_store_and_unknown_run_id(capsys, tmp_path, store):
    d, db, ids = store
    csv = tmp_path / "x.csv"
    csv.write_text("t_s,x_m,F_N\n")
    before = csv.read_text()
    out = run(["rig", "run", *BASE, "--sine", "1", "--amplitude", "10 mm", "--cycles", "1", "--store", csv], capsys, 2)
    assert "is not a damperlab store" in out.err and out.err.count("\n") == 1 and csv.read_text() == before
    out = run(["rig", "export", "rnope", "--store", db, "--out", tmp_path / "o.csv"], capsys, 2)
    assert "run id 'rnope' does not exist" in out.err and not (tmp_path / "o.csv").exists()
    out = run(["rig", "list", "--store", tmp_path / "missing.db"], capsys, 2)
    assert "no such file" in out.err


def test_a_disconnect_mid_run_stops_the_ram_and_marks_the_run(capsys, tmp_path):
    db = tmp_path / "lab.db"
    out = run(["rig", "run", *BASE, "--sine", "1", "--amplitude", "20 mm", "--cycles", "4", "--disconnect-at", "1.5",
               "--store", db], capsys, code=2)
    assert "incomplete: connection lost at t = 1.5" in out.err and out.err.count("\n") == 1
    with LabStore(db) as st:
        (r,) = st.list_runs()
        assert r["status"] == "incomplete" and 2900 <= r["n_samples"] <= 3600
        log = st.run(r["run_id"])["metadata"]["procedure_log"]
    assert [e["to"] for e in log][-2:] == ["disconnected", "disconnected"]      # the run, then the save


def _digest(db: Path, run_id: str) -> str:
    with LabStore(db) as st:
        s = st.samples(run_id)
    return hashlib.sha256(b"".join(a.tobytes() for a in s.values())).hexdigest()


def test_a_run_killed_mid_run_leaves_earlier_runs_intact(tmp_path):
    db = tmp_path / "lab.db"
    cli = [sys.executable, "-c", "import sys; from damperlab.cli import main; sys.exit(main(sys.argv[1:]))"]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    first = subprocess.run([*cli, "rig", "run", *BASE, "--sine", "2", "--amplitude", "20 mm", "--cycles", "4",
                            "--store", str(db)], capture_output=True, text=True, env=env, timeout=120)
    assert first.returncode == 0, first.stderr
    earlier = first.stdout.strip()
    digest = _digest(db, earlier)
    proc = subprocess.Popen([*cli, "rig", "run", *BASE, "--sine", "1", "--amplitude", "20 mm", "--cycles", "60",
                             "--realtime", "--store", str(db)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    try:
        deadline = time.monotonic() + 60
        chunks = 0
        while time.monotonic() < deadline and chunks < 3:            # the run is streaming into the store
            time.sleep(0.2)
            con = sqlite3.connect(db, timeout=5)
            try:
                chunks = con.execute("SELECT COUNT(*) FROM damperlab_samples s JOIN damperlab_runs r "
                                     "ON s.run_id = r.run_id WHERE r.status = 'in_progress'").fetchone()[0]
            except sqlite3.OperationalError:
                chunks = 0
            finally:
                con.close()
        assert chunks >= 3, "the second run did not start streaming"
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
        proc.stdout.close()
        proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    con.close()
    with LabStore(db) as st:
        runs = {r["run_id"]: r for r in st.list_runs()}
        assert runs[earlier]["complete"] and runs[earlier]["n_samples"] == 4001
        (killed,) = [r for k, r in runs.items() if k != earlier]
        assert killed["status"] == "in_progress" and not killed["complete"]   # marked, never complete
        m = st.measurement(earlier)
        assert m.t.size == 4001
        assert m.metadata["run_status"] == "complete"
    assert _digest(db, earlier) == digest                     # bit for bit as before the kill


def test_a_driver_class_is_one_subclass_given_with_driver(capsys, tmp_path, monkeypatch):
    """--driver MODULE:CLASS builds the user's Rig subclass with the --driver-arg strings."""
    (tmp_path / "mylab_driver.py").write_text(
        "from damperlab.params import load_damper\n"
        "from damperlab.rig.virtual import VirtualRig\n"
        "class BenchRig(VirtualRig):\n"
        "    name = 'bench'\n"
        "    def __init__(self, damper='tfx-baseline', n_c='20'):\n"
        "        super().__init__(load_damper(damper, {'n_c': float(n_c)}), seed=5)\n"
        "    def describe(self):\n"
        "        return {**super().describe(), 'rig': 'bench'}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    db = tmp_path / "lab.db"
    out = run_json(["rig", "run", "--driver", "mylab_driver:BenchRig", "--driver-arg", "n_c=20", "--damper",
                    "tfx-baseline-thesis", "--set", "n_c=20", "--sine", "1", "--amplitude", "10 mm", "--cycles", "2",
                    "--store", db, "--json"], capsys)
    with LabStore(db) as st:
        assert st.run(out["run_id"])["rig"] == "bench"
    for spec, match in (("nomodule_xyz:Rig", "cannot import it"), ("damperlab.errors:DamperlabError", "not a damperlab"
                                                                                                       ".rig.Rig")):
        err = run(["rig", "run", "--driver", spec, "--damper", "tfx-baseline-thesis", "--sine", "1", "--store", db], capsys, 2)
        assert match in err.err


def test_step_and_csv_trajectories_with_a_preview(capsys, tmp_path):
    db = tmp_path / "lab.db"
    out = run_json(["rig", "run", *BASE, "--step", "10 mm", "--store", db, "--json", "--preview", tmp_path / "pv.png"],
                   capsys)
    assert out["status"] == "complete" and (tmp_path / "pv.png").stat().st_size > 10_000
    t = np.arange(0, 1.0, 1e-3)
    x = 0.039 + 0.01 * np.sin(2 * np.pi * 3 * t) * np.minimum(t / 0.2, 1) ** 2
    (tmp_path / "traj.csv").write_text("t_s,x_m\n" + "".join(f"{a:.4f},{b:.7f}\n" for a, b in zip(t, x, strict=True)))
    out = run_json(["rig", "run", *BASE, "--csv", tmp_path / "traj.csv", "--store", db, "--json"], capsys)
    assert out["status"] == "complete" and out["samples"] == 1999   # 0.999 s at 2 kHz
    with LabStore(db) as st:
        m = st.measurement(out["run_id"])
    # the rig followed the file: LVDT within 0.25 mm of it (the loaded ram's tracking error, about 0.2 mm at
    # 0.2 m/s in the demo's run figure, plus 4 sigma of the 0.02 mm LVDT noise) ...
    np.testing.assert_allclose(m.x, np.interp(m.t, t, x), atol=2.5e-4)
    # ... and not trivially: the RMS deviation is far below the 10 mm amplitude but above the noise alone
    assert 2e-5 < np.sqrt(np.mean((m.x - np.interp(m.t, t, x)) ** 2)) < 1.5e-4
