"""Issue 27, section 2: files that are what their names say.

1. Every ``--out`` and ``--plot`` writes the format its extension names (csv, xlsx, mat, parquet; png, pdf, svg),
   companion files included, or refuses the extension before any work (finding 3).
2. A sidecar is damperlab's only if it says so inside; a user's RUN.json is left alone (finding 7).
3. Every command that takes a curve or a run takes what damperlab's other commands write, produced here by
   running those commands, not by hand (``design --target`` refused ``pvp --out``).
"""
from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import numpy as np
import openpyxl
import pandas as pd
import pyarrow.parquet as pq
import pytest
import scipy.io
from _badinput import assert_refused, cli, sha

from damperlab import outputs
from damperlab.cli import (
    FILE_OUTPUT_OPTIONS,
    FOLDER_OUTPUT_OPTIONS,
    OUTPUT_KINDS,
    _check_outputs,
    _parsers,
    build_parser,
)
from damperlab.design.search import load_target
from damperlab.errors import DamperlabError

#: a CSV holds 9 significant digits (%.9g): it and the binary formats (every bit) agree to half a unit in the
#: 9th digit, 5e-9 relative; 1e-8 leaves room for the decimal rounding of either side
CSV_DIGITS_RTOL = 1e-8
#: a PVP table's CSV holds 7 significant digits (%.7g, PVP.to_csv)
PVP_DIGITS_RTOL = 1e-6
MAGIC = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF-", "xlsx": b"PK\x03\x04", "mat": b"MATLAB 5.0 MAT-file",
         "parquet": b"PAR1"}
MATLAB_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,62}")


def ok(*argv) -> str:
    code, out, err = cli(*argv)
    assert code == 0, f"damperlab {' '.join(map(str, argv))}: exit {code}: {err}"
    return out


def read_back(path: Path) -> dict[str, np.ndarray]:
    """The columns of a table read by its format's own library (not by damperlab)."""
    head = path.read_bytes()[:32]
    fmt = path.suffix[1:]
    if fmt == "csv":
        df = pd.read_csv(path)
        return {c: df[c].to_numpy() for c in df.columns}
    assert head.startswith(MAGIC[fmt]), (path, head)
    if fmt == "xlsx":
        wb = openpyxl.load_workbook(path, read_only=True)
        rows = list(wb[wb.sheetnames[0]].iter_rows(values_only=True))
        wb.close()
        names = list(rows[0])
        return {n: np.array([r[i] for r in rows[1:]], dtype=object) for i, n in enumerate(names)}
    if fmt == "mat":
        doc = scipy.io.loadmat(str(path))
        names = [k for k in doc if not k.startswith("__")]
        assert all(MATLAB_NAME.fullmatch(n) for n in names), names
        return {n: np.array([v.item() if hasattr(v, "item") and np.size(v) == 1 else v for v in
                             doc[n].ravel()], dtype=object) if doc[n].dtype == object else doc[n].ravel()
                for n in names}
    assert path.read_bytes()[-4:] == b"PAR1"
    table = pq.read_table(path)
    return {n: table.column(n).to_numpy(zero_copy_only=False) for n in table.column_names}


def assert_same_table(binary: dict[str, np.ndarray], csv: dict[str, np.ndarray], rtol: float = CSV_DIGITS_RTOL):
    assert list(binary) == list(csv)
    for name, ref in csv.items():
        got = binary[name]
        assert len(got) == len(ref), name
        if ref.dtype.kind == "b":                   # true/false: text in every format, as in the CSV
            assert [str(v).lower() for v in got] == [str(v).lower() for v in ref], name
        elif pd.api.types.is_numeric_dtype(ref):
            a = np.array([np.nan if v is None else v for v in got], dtype=float)
            np.testing.assert_allclose(a, ref.astype(float), rtol=rtol, atol=0, err_msg=name, equal_nan=True)
        else:
            assert [str(v).strip() for v in got] == [str(v) for v in ref], name


# ---- 1. the format the extension names ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def sim_csv(tmp_path_factory):
    d = tmp_path_factory.mktemp("sim")
    ok("simulate", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "1", "--out", d / "h.csv")
    return read_back(d / "h.csv")


@pytest.mark.parametrize(("table", "figure"), [("xlsx", "pdf"), ("mat", "svg"), ("parquet", "png")])
def test_simulate_writes_the_format_its_extension_names(table, figure, sim_csv, tmp_path):
    """Finding 3: h.xlsx, h.mat and h.parquet held CSV text; --plot h.pdf wrote h_states.png as PNG."""
    ok("simulate", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "1", "--out", tmp_path / f"h.{table}",
       "--plot", tmp_path / f"h.{figure}")
    assert_same_table(read_back(tmp_path / f"h.{table}"), sim_csv)
    for name in (f"h.{figure}", f"h_states.{figure}"):          # the companion takes the main file's format
        data = (tmp_path / name).read_bytes()
        if figure == "svg":
            assert b"<svg" in data[:2000] and data.lstrip().startswith(b"<?xml"), name
        else:
            assert data.startswith(MAGIC[figure]), (name, data[:16])
    assert not list(tmp_path.glob("*_states.png")) or figure == "png"
    # the binary table is known as damperlab's own: the same command replaces it without --force, and says so
    code, _, err = cli("simulate", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "1", "--out",
                       tmp_path / f"h.{table}")
    assert code == 0 and f"replacing {tmp_path / f'h.{table}'}" in err, err


def _leaf_file_outputs():
    """(command, parser, option dest) for every file output option of every command (a folder is no file; sweep's
    --out, a NetCDF file or a Zarr folder, sweep checks itself)."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    seen = []
    for name, sp in sub.choices.items():
        for leaf in _parsers(sp):
            for action in leaf._actions:
                folder = action.dest in FOLDER_OUTPUT_OPTIONS.get(name, ()) or (name, action.dest) == ("sweep", "out")
                if action.dest in FILE_OUTPUT_OPTIONS and action.option_strings and not folder:
                    seen.append((name, leaf, action.dest))
    return seen


LEAVES = _leaf_file_outputs()


@pytest.mark.parametrize(("command", "leaf", "dest"), LEAVES,
                         ids=[f"{c}:{leaf.prog.split()[-1]}:{d}" for c, leaf, d in LEAVES])
def test_every_output_option_refuses_an_extension_it_cannot_write(command, leaf, dest, tmp_path):
    """Every --out/--plot (and --lut, --cycles-out, --histogram, ...) of every command: an extension that names no
    format it writes is refused before any work, in one line naming the option, the file and what it writes."""
    bad = tmp_path / "out.h5"
    args = argparse.Namespace(command=command, **{**leaf._defaults, dest: str(bad)})
    with pytest.raises(DamperlabError) as exc:
        _check_outputs(args)
    text = str(exc.value)
    option = "--" + dest.replace("_", "-")
    formats = (args.output_formats or {}).get(dest) if getattr(args, "output_formats", None) else None
    formats = formats or (outputs.TABLE_SUFFIXES if OUTPUT_KINDS[dest] == "table" else outputs.FIGURE_SUFFIXES)
    assert text.startswith(f"{option} {bad}:") and "\n" not in text, text
    for ext in formats:
        assert ext in text, (ext, text)
    good = tmp_path / f"out{next(iter(formats))}"
    _check_outputs(argparse.Namespace(command=command, **{**leaf._defaults, dest: str(good)}))   # accepted


def test_the_set_files_and_the_rig_figure_are_checked_as_such():
    kinds = {(c, leaf.prog, d): (leaf._defaults.get("output_formats") or {}).get(d) for c, leaf, d in LEAVES}
    assert kinds[("design", "damperlab design", "out")] == outputs.SET_FILE_SUFFIXES
    assert kinds[("fit", "damperlab fit", "out")] == outputs.SET_FILE_SUFFIXES
    assert kinds[("identify", "damperlab identify", "out")] == outputs.SET_FILE_SUFFIXES
    assert kinds[("rig", "damperlab rig limits", "out")] == outputs.FIGURE_SUFFIXES


def test_a_refused_extension_costs_no_work(tmp_path, monkeypatch):
    import damperlab.solve as sim  # simulate_cmd takes simulate from damperlab.solve when it runs

    def no_run(*a, **k):
        raise AssertionError("the simulation ran before the output was refused")
    monkeypatch.setattr(sim, "simulate", no_run)
    for opt, name, exts in (("--out", "h.h5", outputs.TABLE_SUFFIXES), ("--plot", "h.jpg", outputs.FIGURE_SUFFIXES)):
        code, _, err = cli("simulate", "--damper", "tfx-baseline", "--sine", "2", "--out" if opt == "--plot" else
                           "--plot", tmp_path / ("ok.png" if opt == "--out" else "ok.csv"), opt, tmp_path / name)
        assert_refused(code, err, opt, tmp_path / name, *exts)
    assert list(tmp_path.iterdir()) == []


def test_every_table_writer_writes_the_named_format(tmp_path):
    """One writer for all tables (outputs.write_columns): each command's table in each binary format holds the
    columns and numbers of its CSV."""
    run = tmp_path / "run.csv"
    ok("synthesize", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "4", "--out", run)
    runs = {"synthesize": ["synthesize", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "4", "--out"],
            "process": ["process", run, "--out"],
            "cycles": ["process", run, "--out", tmp_path / "p_{ext}.csv", "--cycles-out"],
            "characterise": ["characterise", run, "--out"],
            "pvp": ["pvp", run, "--out"],
            "lut": ["pvp", run, "--out", tmp_path / "pl_{ext}.csv", "--lut"],
            "histogram": ["ride", "--damper", "linear:3000", "--road", "bump", "--speed", "20", "--histogram"],
            "thermal": ["simulate", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "2", "--thermal",
                        "--thermal-out"],
            "sweep": ["pvp", "--damper", "tfx-baseline", "--set", "n_c=0,20", "--freqs", "0.5,1", "--out"]}
    exts = ["xlsx", "mat", "parquet"]
    for i, (name, argv) in enumerate(runs.items()):
        ext = exts[i % 3]
        tables = {}
        for e in ("csv", ext):
            path = tmp_path / f"{name}.{e}"
            ok(*[str(a).format(ext=e) for a in argv], path)
            tables[e] = read_back(path)
        rtol = PVP_DIGITS_RTOL if name == "pvp" else CSV_DIGITS_RTOL
        if name == "synthesize":         # two runs draw the same noise (seed 0): same numbers
            assert_same_table(tables[ext], tables["csv"], rtol)
        else:
            assert_same_table(tables[ext], tables["csv"], rtol)


def test_a_mat_file_names_its_variables_as_the_columns(tmp_path):
    cols = {"t_s": np.arange(3.0), "stack.rebound.face_thickness": np.ones(3), "direction": ["a", "b", "c"]}
    outputs.write_columns(tmp_path / "t.mat", cols, "test")
    doc = scipy.io.loadmat(str(tmp_path / "t.mat"), squeeze_me=True, struct_as_record=False)
    assert doc["stack"].rebound.face_thickness.tolist() == [1.0, 1.0, 1.0]    # MATLAB reads the dotted name
    assert list(outputs.read_columns(tmp_path / "t.mat")) == list(cols)
    with pytest.raises(DamperlabError, match="'p gas' is not a MATLAB variable name"):
        outputs.write_columns(tmp_path / "u.mat", {"p gas": np.ones(2)}, "test")


# ---- 2. sidecars ------------------------------------------------------------------------------------------
@pytest.fixture()
def user_record(tmp_path):
    """A user's own record (written by hand, no sidecar) and the user's own RUN.json beside it."""
    t = np.arange(0, 2.0, 1e-3)
    x = 0.039 * (1 - np.cos(2 * np.pi * 2 * t))
    F = -3000 * np.gradient(x, t)
    pd.DataFrame({"t_s": t, "x_m": x, "F_N": F}).to_csv(tmp_path / "RUN.csv", index=False)
    (tmp_path / "RUN.json").write_text(json.dumps([{"operator": "me"}, {"n_c": "soft"}]))
    return tmp_path / "RUN.csv"


def test_a_users_run_json_is_left_alone(user_record, tmp_path):
    """Finding 7: RUN.json was taken for RUN.csv's sidecar (a list there broke the read: exit 2)."""
    before = sha(tmp_path / "RUN.json")
    code, _, err = cli("process", user_record, "--out", tmp_path / "p.csv")
    assert code == 0, err
    assert "RUN.json beside RUN.csv is not damperlab's sidecar" in err and "left alone" in err
    assert sha(tmp_path / "RUN.json") == before
    side = json.loads((tmp_path / "p.csv.json").read_text())
    assert side[outputs.SIDECAR_KEY] == outputs.SIDECAR_VERSION
    assert not any("operator" in k or "soft" in str(v) for k, v in side.items())


def test_damperlab_sidecars_say_so_and_old_ones_are_still_recognised(tmp_path):
    run = tmp_path / "run.csv"
    ok("synthesize", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "4", "--out", run)
    ok("pvp", run, "--out", tmp_path / "pvp.csv", "--lut", tmp_path / "lut.csv")
    ok("simulate", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "1", "--convention", "dyno", "--out",
       tmp_path / "dyno.csv")
    for f in ("run.csv", "pvp.csv", "lut.csv", "dyno.csv"):
        doc = json.loads((tmp_path / f"{f}.json").read_text())
        assert doc[outputs.SIDECAR_KEY] == outputs.SIDECAR_VERSION and outputs.is_damperlab_sidecar(doc), f
    # a sidecar written before the key (its mark in written_by) is still damperlab's, also under the name RUN.json
    old = json.loads((tmp_path / "run.csv.json").read_text())
    del old[outputs.SIDECAR_KEY]
    (tmp_path / "run.csv.json").unlink()
    (tmp_path / "run.json").write_text(json.dumps(old))
    from damperlab.measurements.measurement import Measurement
    from damperlab.measurements.tables import sidecar_of
    assert sidecar_of(run) == tmp_path / "run.json"
    assert Measurement.from_csv(run).metadata["damper"] == "tfx-baseline"
    # a user's JSON that only quotes the mark is not damperlab's
    assert not outputs.is_damperlab_sidecar({"note": "written by damperlab"})
    assert not outputs.is_damperlab_sidecar({"written_by": "me, not written by damperlab"})
    assert not outputs.is_damperlab_sidecar([1, 2])


@pytest.mark.parametrize("force", [False, True])
def test_a_foreign_json_where_damperlab_would_write_its_sidecar_is_refused(user_record, tmp_path, force):
    """Choice (documented in damperlab.outputs): refused with one line, before any work, --force or not."""
    mine = tmp_path / "p.csv.json"
    mine.write_text('{"my": "notes"}')
    code, _, err = cli("process", user_record, "--out", tmp_path / "p.csv", *(["--force"] if force else []))
    assert_refused(code, err, "p.csv.json", "not damperlab's", outputs.SIDECAR_KEY)
    assert mine.read_text() == '{"my": "notes"}' and not (tmp_path / "p.csv").exists()


# ---- 3. every command takes its neighbour's output ----------------------------------------------------------
@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("chain")
    ok("synthesize", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "5", "--out", d / "run2.csv")
    ok("synthesize", "--damper", "tfx-baseline", "--sine", "4", "--cycles", "5", "--seed", "1", "--out",
       d / "run4.xlsx")
    return d


def test_design_takes_the_pvp_that_pvp_writes(runs, tmp_path):
    """design --target refused pvp --out: "needs columns v_mps and F_N ... it has v_peak_mps, F_N, direction"."""
    out = json.loads(ok("pvp", runs / "run2.csv", runs / "run4.xlsx", "--out", tmp_path / "pvp.csv"))
    ok("pvp", runs / "run2.csv", runs / "run4.xlsx", "--out", tmp_path / "dyno.xlsx", "--convention", "dyno")
    code, _, err = cli("design", "--damper", "tfx-baseline", "--target", tmp_path / "pvp.csv", "--vary", "n_c",
                       "--maxiter", "1", "--popsize", "2", "--out", tmp_path / "d.toml")
    assert code == 0, err
    a, b = load_target(tmp_path / "pvp.csv"), load_target(tmp_path / "dyno.xlsx")
    # the dyno table, read back with its sidecar's sign, is the same curve in damperlab's sign
    np.testing.assert_allclose(b.F, a.F, rtol=PVP_DIGITS_RTOL)
    np.testing.assert_allclose(a.F, [p["F_N"] for p in out["points"]], rtol=PVP_DIGITS_RTOL)
    assert a.direction == b.direction == tuple(p["direction"] for p in out["points"])
    assert a.amplitude == pytest.approx(out["amplitude_m"], rel=1e-5)   # the sidecar's 6 digits
    # a table of several curves (a sweep) is refused, naming the column that tells them apart
    ok("pvp", "--damper", "tfx-baseline", "--set", "n_c=0,20", "--freqs", "0.5,1", "--out", tmp_path / "sweep.csv")
    code, _, err = cli("design", "--damper", "tfx-baseline", "--target", tmp_path / "sweep.csv", "--vary", "n_c",
                       "--out", tmp_path / "e.toml")
    assert_refused(code, err, "--target", "several curves", "'n_c'")


@pytest.mark.parametrize("ext", ["csv", "xlsx", "mat", "parquet"])
def test_ride_and_design_take_the_look_up_table_that_pvp_writes(runs, tmp_path, ext):
    ok("pvp", runs / "run2.csv", runs / "run4.xlsx", "--out", tmp_path / "p.csv", "--lut", tmp_path / f"lut.{ext}")
    ok("pvp", runs / "run2.csv", runs / "run4.xlsx", "--out", tmp_path / "q.csv", "--lut", tmp_path / "ref.csv")

    def ride(lut: Path) -> dict:
        return json.loads(ok("ride", "--damper", f"lut:{lut}", "--road", "bump", "--speed", "20", "--json"))
    got, ref = ride(tmp_path / f"lut.{ext}"), ride(tmp_path / "ref.csv")
    assert got["damper_model"] == "lut" and got["damper"] == ref["damper"]
    # the CSV table holds 9 digits, the binary ones every bit: the ride, smooth in the table's forces, agrees to
    # that rounding (5e-9 relative), amplified at most a hundredfold by the bump's response
    assert got["rms_weighted_acc_mps2"] == pytest.approx(ref["rms_weighted_acc_mps2"], rel=1e-6)
    target = load_target(tmp_path / f"lut.{ext}")
    assert len(target.v) >= 4 and set(target.direction) == {"compression", "rebound"}


@pytest.mark.parametrize("ext", ["csv", "mat"])
def test_the_commands_that_read_runs_take_processed_and_simulated_records(runs, tmp_path, ext):
    """process --out and simulate --out are records: process, characterise, pvp, compare and simulate
    --trajectory take them, in each format damperlab writes."""
    proc = tmp_path / f"proc.{ext}"
    ok("process", runs / "run4.xlsx", "--out", proc)
    sim = tmp_path / f"sim.{'parquet' if ext == 'mat' else 'csv'}"
    ok("simulate", "--damper", "tfx-baseline", "--trajectory", proc, "--out", sim)
    for record in (proc, sim):
        ok("characterise", record, "--out", tmp_path / f"c_{record.stem}.csv")
        ok("pvp", record, "--out", tmp_path / f"pv_{record.stem}.csv")
        ok("compare", record, "--damper", "tfx-baseline")
        ok("process", record, "--out", tmp_path / f"again_{record.stem}.csv")
    ok("simulate", "--damper", "tfx-baseline", "--trajectory", sim, "--out", tmp_path / "sim2.csv")


def test_the_rig_runs_what_simulate_writes_and_its_export_is_read(tmp_path):
    """rig run --csv takes a simulated history in any table format; rig export --out writes the format named, which
    process reads."""
    sim = tmp_path / "s.parquet"
    ok("simulate", "--damper", "tfx-baseline", "--sine", "2", "--amplitude", "10 mm", "--cycles", "2", "--out", sim)
    store = tmp_path / "lab.sqlite"
    run = json.loads(ok("rig", "run", "--virtual", "--damper", "tfx-baseline", "--csv", sim, "--store", store,
                        "--json"))
    assert run["status"] == "complete" and run["trajectory"] == f"trajectory file {sim}"
    ok("rig", "export", run["run_id"], "--store", store, "--out", tmp_path / "r.xlsx")
    assert (tmp_path / "r.xlsx").read_bytes().startswith(MAGIC["xlsx"])
    assert list(read_back(tmp_path / "r.xlsx")) == ["t_s", "x_m", "F_N"]
    ok("process", tmp_path / "r.xlsx", "--out", tmp_path / "p.csv")
