"""The lab store against SQLite and a real PostgreSQL server (started here on a free port, stopped after)."""
from __future__ import annotations

import os
import sqlite3

import numpy as np
import pytest
import sqlalchemy as sa
from _pg import TempPostgres, pg_unavailable

from damperlab.errors import DamperlabError
from damperlab.params import load_damper
from damperlab.measurements.measurement import Measurement
from damperlab.rig.store import LabStore, damper_hash

IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


@pytest.fixture(scope="module")
def postgres():
    why = pg_unavailable()
    if why is not None:
        if IN_CI:
            pytest.fail(f"CI=true but no PostgreSQL server can be started ({why}); .ci/run installs Debian's "
                        "postgresql package")
        pytest.skip(why)
    pg = TempPostgres()
    try:
        pg.start()
    except Exception:
        pg.stop()
        raise
    yield pg
    pg.stop()


_counter = iter(range(10_000))


@pytest.fixture(params=["sqlite", "postgresql"])
def store_url(request, tmp_path):
    if request.param == "sqlite":
        return str(tmp_path / "lab.db")
    pg = request.getfixturevalue("postgres")
    return pg.create_database(f"store{next(_counter)}")


def _write_run(store: LabStore, n_chunks: int = 3, status: str | None = "complete", seed: int = 0):
    p = load_damper("tfx-baseline")
    rid = store.begin_run(damper=p.name, damper_hash=damper_hash(p), n_c=0, trajectory="sine 2 Hz, amplitude 10 mm",
                          rig="virtual", sample_rate_hz=1000.0, operator_note="note ä",
                          metadata={"rig": {"rig": "virtual"}, "dimensions": {"offset_m": 0.007}, "freq_hz": 2.0,
                                    "settings": {"n_c": 0}})
    rng = np.random.default_rng(seed)
    arrays = []
    for k in range(n_chunks):
        t = (np.arange(100) + 100 * k) / 1000.0
        ram = 0.03 + 0.01 * np.sin(2 * np.pi * 2 * t)
        force = rng.normal(0, 100, 100)
        store.append(rid, t, ram, force, ram + 1e-5)
        arrays.append((t, ram, force))
    if status:
        store.finish_run(rid, status, "" if status == "complete" else "connection lost", {"procedure_log": [{"a": 1}]})
    return rid, arrays


def test_a_run_round_trips_with_its_metadata(store_url):
    with LabStore(store_url, create=True) as st:
        rid, arrays = _write_run(st)
    with LabStore(store_url) as st:                     # reopened: a damperlab store
        runs = st.list_runs()
        assert [r["run_id"] for r in runs] == [rid] and runs[0]["complete"] and runs[0]["n_samples"] == 300
        row = st.run(rid)
        assert row["operator_note"] == "note ä" and row["damper_hash"] == damper_hash(load_damper("tfx-baseline"))
        assert row["metadata"]["procedure_log"] == [{"a": 1}] and row["metadata"]["freq_hz"] == 2.0
        s = st.samples(rid)
        np.testing.assert_array_equal(s["force"], np.concatenate([a[2] for a in arrays]))   # bit for bit
        m = st.measurement(rid)
        np.testing.assert_allclose(m.x, s["ram"] - 0.007, rtol=0, atol=1e-15)
        assert m.metadata["run_status"] == "complete" and m.metadata["n_c"] == 0


def test_runs_in_progress_and_incomplete_are_never_listed_complete(store_url):
    with LabStore(store_url, create=True) as st:
        done, _ = _write_run(st)
        broken, _ = _write_run(st, status="incomplete")
        running, _ = _write_run(st, status=None)           # what a killed process leaves
        by_id = {r["run_id"]: r for r in st.list_runs()}
    assert by_id[done]["complete"] and by_id[done]["status"] == "complete"
    assert by_id[broken]["status"] == "incomplete" and by_id[broken]["reason"] == "connection lost"
    assert by_id[running]["status"] == "in_progress" and not by_id[running]["complete"]
    with LabStore(store_url) as st:
        m = st.measurement(broken)
        assert "incomplete" in m.metadata["warnings"]


def test_an_unknown_run_id_is_refused_in_one_line(store_url):
    with LabStore(store_url, create=True) as st:
        rid, _ = _write_run(st)
        with pytest.raises(DamperlabError, match=rf"run id 'r000' does not exist in store .*its runs are {rid}"):
            st.measurement("r000")


def test_a_database_that_is_not_a_damperlab_store_is_refused(store_url):
    eng = sa.create_engine(store_url if "://" in store_url else f"sqlite:///{store_url}")
    with eng.begin() as con:
        con.execute(sa.text("CREATE TABLE customers (id INTEGER PRIMARY KEY, name TEXT)"))
    eng.dispose()
    with pytest.raises(DamperlabError, match=r"is not a damperlab store: it holds tables \(customers\)"):
        LabStore(store_url, create=True)
    with pytest.raises(DamperlabError, match="not a damperlab store"):
        LabStore(store_url)


def test_a_file_that_is_no_database_and_a_missing_store_are_refused(tmp_path):
    bad = tmp_path / "run.csv"
    bad.write_text("t_s,x_m,F_N\n0,0,0\n")
    with pytest.raises(DamperlabError, match="is not a damperlab store"):
        LabStore(bad)
    with pytest.raises(DamperlabError, match="no such file"):
        LabStore(tmp_path / "none.db")
    with pytest.raises(DamperlabError, match="not a valid SQLAlchemy URL"):
        LabStore("nosuchdialect://x/y")
    # a foreign meta table with another format
    db = tmp_path / "other.db"
    con = sqlite3.connect(db)
    con.execute("CREATE TABLE damperlab_meta (key TEXT PRIMARY KEY, value TEXT)")
    con.execute("INSERT INTO damperlab_meta VALUES ('format', 'something-else')")
    con.commit()
    con.close()
    with pytest.raises(DamperlabError, match="format is 'something-else'"):
        LabStore(db)
    # refusing a foreign SQLite database leaves it as it was (no WAL switch, no tables added)
    before = db.read_bytes()
    with pytest.raises(DamperlabError):
        LabStore(db, create=True)
    assert db.read_bytes() == before and not (tmp_path / "other.db-wal").exists()


def test_an_export_is_a_rig_record_that_the_reader_takes_unchanged(store_url, tmp_path):
    with LabStore(store_url, create=True) as st:
        rid, _ = _write_run(st)
        out = st.export(rid, tmp_path / "run.csv")
    m = Measurement.from_csv(out)
    assert m.t.size == 300 and m.sample_rate == pytest.approx(1000.0)
    assert m.metadata["run_id"] == rid and m.metadata["excitation"].startswith("sine 2 Hz")
    assert m.synthetic and m.excitation_frequency() == 2.0


def test_the_cli_runs_lists_and_exports_on_both_backends(store_url, tmp_path, capsys):
    import json

    from damperlab.cli import main
    assert main(["rig", "run", "--virtual", "--damper", "tfx-baseline", "--set", "n_c=20", "--sine", "2",
                 "--amplitude", "20 mm", "--cycles", "2", "--store", store_url, "--note", "shared server"]) == 0
    rid = capsys.readouterr().out.strip()
    assert main(["rig", "list", "--store", store_url, "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)["runs"]
    assert row["run_id"] == rid and row["complete"] and row["operator_note"] == "shared server"
    assert main(["rig", "export", rid, "--store", store_url, "--out", str(tmp_path / "r.csv")]) == 0
    assert Measurement.from_csv(tmp_path / "r.csv").t.size == 2001
