"""Issue 17, sections 1-2: outputs are atomic, inputs are never overwritten, foreign files need --force."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from _badinput import assert_refused, cli, sha
from _measurements_data import linear_damper_measurement

from damperlab import outputs
from damperlab.errors import DamperlabError
from damperlab.excitation import Sine
from damperlab.solve import simulate


@pytest.fixture(scope="module")
def run_csv(tmp_path_factory):
    d = tmp_path_factory.mktemp("outputs")
    return linear_damper_measurement(1.0, cycles=4, seed=1).to_csv(d / "run.csv")


@pytest.fixture()
def run_copy(run_csv, tmp_path):
    dst = tmp_path / "run.csv"
    dst.write_bytes(Path(run_csv).read_bytes())
    return dst


@pytest.fixture()
def my_damper(tmp_path):
    from damperlab.params.loader import DATA
    text = (DATA / "tfx-baseline.toml").read_text()
    stacks = DATA / "stacks"
    text = text.replace('file = "stacks/', f'file = "{stacks}/')
    p = tmp_path / "my.toml"
    p.write_text(text)
    return p


# ---- an output equal to an input is refused, naming both -----------------------------------------------------
@pytest.mark.parametrize("make_argv", [
    lambda r, d: ["process", r, "--out", r],
    lambda r, d: ["characterise", r, "--out", r],
    lambda r, d: ["pvp", r, "--out", r],
    lambda r, d: ["pvp", r, "--out", r.with_name("p.csv"), "--lut", r],
    lambda r, d: ["compare", r, "--damper", d, "--plot", d.with_suffix(".png"), "--enrms-plot", r.with_suffix(".png")],
    lambda r, d: ["synthesize", "--damper", d, "--sine", "1", "--out", d],
    lambda r, d: ["simulate", "--damper", d, "--sine", "1", "--out", d],
    lambda r, d: ["simulate", "--damper", "tfx-baseline", "--trajectory", r, "--out", r],
    lambda r, d: ["params", "show", d],                  # reads only: nothing to refuse, must not touch the file
], ids=["process", "characterise", "pvp", "pvp-lut", "compare", "synthesize", "simulate", "simulate-trajectory",
        "params"])
def test_an_output_that_is_an_input_is_refused(make_argv, run_copy, my_damper, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = make_argv(run_copy, my_damper)
    # the compare case: the figure path equals an input once its suffix is the input's
    if argv[0] == "compare":
        png = run_copy.with_suffix(".png")
        png.write_bytes(run_copy.read_bytes())
        argv = ["compare", run_copy, png, "--damper", my_damper, "--enrms-plot", png]
    before = {p: sha(p) for p in (run_copy, my_damper)}
    code, out, err = cli(*argv)
    if argv[0] == "params":
        assert code == 0
    else:
        assert_refused(code, err, "is an input of this command")
    for p, h in before.items():
        assert sha(p) == h, f"{p} changed"


def test_fit_refuses_to_overwrite_its_damper_set(tmp_path, my_damper):
    camp = tmp_path / "camp"
    code, _, err = cli("synth-campaign", "--damper", "tfx-baseline", "--quick", "--no-validation", "--out", camp)
    assert code == 0, err
    before = sha(my_damper), sha(camp)
    code, _, err = cli("fit", camp, "--damper", my_damper, "--out", my_damper)
    assert_refused(code, err, str(my_damper), "is an input of this command")
    # a run file of the campaign is an input too
    run = sorted(camp.glob("*.csv"))[0]
    code, _, err = cli("fit", camp, "--damper", "tfx-baseline", "--out", run)
    assert_refused(code, err, str(run), "is an input")
    assert (sha(my_damper), sha(camp)) == before


def test_symlinks_and_relative_paths_resolve_to_the_input(run_copy, tmp_path, monkeypatch):
    link = tmp_path / "link.csv"
    link.symlink_to(run_copy)
    sub = tmp_path / "sub"
    sub.mkdir()
    monkeypatch.chdir(sub)
    h = sha(run_copy)
    code, _, err = cli("process", run_copy, "--out", "../link.csv")
    assert_refused(code, err, "../link.csv", str(run_copy))        # both paths named
    code, _, err = cli("process", "../run.csv", "--out", str(run_copy))
    assert_refused(code, err, "is an input")
    assert sha(run_copy) == h


# ---- files damperlab did not write -----------------------------------------------------------------------------
def test_foreign_files_need_force_and_own_output_is_said_once(run_copy, tmp_path):
    user = tmp_path / "mine.csv"
    user.write_text("my own notes\n1,2,3\n")
    h = sha(user)
    code, _, err = cli("synthesize", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "2", "--out", user)
    assert_refused(code, err, str(user), "--force")
    assert sha(user) == h
    code, _, err = cli("simulate", "--damper", "tfx-baseline", "--sine", "2", "--out", user)
    assert_refused(code, err, str(user), "--force")
    png = tmp_path / "holiday.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\n not damperlab's")
    code, _, err = cli("simulate", "--damper", "tfx-baseline", "--sine", "2", "--plot", png)
    assert_refused(code, err, str(png), "--force")
    assert sha(user) == h
    # with --force it is replaced, and said
    code, _, err = cli("synthesize", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "2", "--out", user,
                       "--force")
    assert code == 0 and "not written by damperlab; --force given" in err
    # damperlab's own output is replaced without --force, said once on stderr
    for _ in range(2):
        code, _, err = cli("synthesize", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "2", "--out", user)
        assert code == 0 and err.count(f"replacing {user}, damperlab's earlier output") == 1, err
    out = tmp_path / "sim.csv"
    for i in range(2):
        code, _, err = cli("simulate", "--damper", "tfx-baseline", "--sine", "2", "--out", out, "--plot",
                           tmp_path / "sim.png")
        assert code == 0 and err.count("damperlab's earlier output") == (3 if i else 0), err  # csv, png, _states


def test_report_folders_with_foreign_files_are_refused_and_never_emptied(tmp_path):
    d = tmp_path / "report"
    d.mkdir()
    (d / "index.html").write_text("<html>my page</html>")
    (d / "notes.txt").write_text("keep me")
    h = sha(d)
    code, _, err = cli("synth-campaign", "--damper", "tfx-baseline", "--quick", "--no-validation", "--out", d)
    assert_refused(code, err, str(d), "index.html", "notes.txt", "--force")
    assert sha(d) == h
    code, _, err = cli("demo", "--quick", "--out", d)
    assert_refused(code, err, str(d), "--force")
    assert sha(d) == h
    code, _, err = cli("synth-campaign", "--damper", "tfx-baseline", "--quick", "--no-validation", "--out", d,
                       "--force")
    assert code == 0, err
    assert (d / "notes.txt").read_text() == "keep me" and (d / "index.html").read_text() == "<html>my page</html>"
    assert (d / "campaign.toml").is_file()
    # the campaign damperlab wrote is its own: written again without --force, said once
    d2 = tmp_path / "camp2"
    assert cli("synth-campaign", "--damper", "tfx-baseline", "--quick", "--no-validation", "--out", d2)[0] == 0
    code, _, err = cli("synth-campaign", "--damper", "tfx-baseline", "--quick", "--no-validation", "--out", d2)
    assert code == 0 and err.count("replacing damperlab's earlier output") == 1, err
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]     # no temporary folder left


def test_a_report_says_it_is_incomplete_until_it_is_written(tmp_path):
    from damperlab.report.html import Report
    r = Report(tmp_path / "rep", "a report")
    page = (tmp_path / "rep" / "index.html").read_text()
    assert "INCOMPLETE REPORT" in page
    r.section("one", "text")
    r.write()
    page = (tmp_path / "rep" / "index.html").read_text()
    assert "INCOMPLETE" not in page and "one" in page and outputs.is_own_file(tmp_path / "rep" / "index.html")


def test_empty_and_folder_outputs_are_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli("simulate", "--damper", "tfx-baseline", "--sine", "1", "--out", "")
    assert_refused(code, err, "--out", "empty path")
    code, _, err = cli("synthesize", "--damper", "tfx-baseline", "--sine", "1", "--out", "")
    assert_refused(code, err, "--out", "empty path")
    code, _, err = cli("demo", "--out", "")
    assert_refused(code, err, "--out", "empty path")
    assert not list(tmp_path.iterdir())


# ---- atomic writes ---------------------------------------------------------------------------------------------
def test_a_failed_write_leaves_the_previous_file(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("old\n")
    with pytest.raises(RuntimeError), outputs.atomic_open(target) as fh:
        fh.write("half of the new")
        raise RuntimeError("killed half-way")
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["t.csv"]          # the temporary file is gone
    with pytest.raises(KeyboardInterrupt), outputs.atomic_open(target) as fh:
        fh.write("x")
        raise KeyboardInterrupt
    assert target.read_text() == "old\n" and len(list(tmp_path.iterdir())) == 1


def test_written_files_keep_the_usual_permissions(tmp_path):
    p = outputs.write_text(tmp_path / "a.txt", "x")
    mask = os.umask(0)
    os.umask(mask)
    assert (p.stat().st_mode & 0o777) == (0o666 & ~mask)


def test_to_csv_every_must_be_positive(tmp_path, baseline):
    res = simulate(baseline, Sine(5.0, 0.01, cycles=1))
    for bad in (-1, 0, 1.5, True):
        with pytest.raises(DamperlabError, match="every"):
            res.to_csv(tmp_path / "r.csv", every=bad)
    assert not list(tmp_path.iterdir())
    back = np.genfromtxt(res.to_csv(tmp_path / "r.csv", every=3), delimiter=",", names=True)
    np.testing.assert_allclose(back["t_s"], res.t[::3], rtol=1e-8)          # in time order, thinned


def test_plain_tables_are_known_by_the_folder_sidecar(run_copy, tmp_path):
    """A table without a comment line (pandas reads it as is) is damperlab's by the folder's sidecar, while its
    content is what damperlab wrote; a table the user edited needs --force."""
    out = tmp_path / "ch.csv"
    assert cli("characterise", run_copy, "--out", out)[0] == 0
    assert not out.read_text().startswith("#") and (tmp_path / outputs.REGISTRY).is_file()
    code, _, err = cli("characterise", run_copy, "--out", out)
    assert code == 0 and "damperlab's earlier output" in err
    out.write_text(out.read_text() + "my,own,row\n")
    code, _, err = cli("characterise", run_copy, "--out", out)
    assert_refused(code, err, str(out), "--force")
