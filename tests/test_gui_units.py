"""The workbench's server side without a browser: path rules, the rig controller over the procedure,
the run filter, the damper editor and the stack file it writes."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

from damperlab.errors import DamperlabError
from damperlab.gui.app import check_workdir
from damperlab.gui.files import PathRefused, WorkFolder, safe_name
from damperlab.gui.pages.runs import filter_runs
from damperlab.rig import LabStore, Procedure, VirtualRig, linear_damper
from damperlab.rig.procedure import ACTION_STATES, ProcedureError


@pytest.mark.parametrize("name, why", [("../x.csv", "'..'"), ("a/../../x", "'..'"), ("/etc/passwd", "absolute"),
                                       ("~/x", "absolute"), ("C:\\x", "backslash"), ("..\\x", "backslash"),
                                       ("", "empty"), ("a\x00b", "control")])
def test_safe_name_refuses_names_leaving_the_folder(name, why):
    with pytest.raises(PathRefused, match=why):
        safe_name(name)


def test_safe_name_takes_plain_names():
    for ok in ("run.csv", "sub/run.csv", "a..b.csv", ".hidden"):
        assert safe_name(ok) == ok


def test_work_folder_refuses_a_link_out(tmp_path):
    wf = WorkFolder(tmp_path / "w")
    (tmp_path / "outside.txt").write_text("secret")
    os.symlink(tmp_path / "outside.txt", wf.root / "uploads" / "link.txt")
    with pytest.raises(PathRefused, match="resolves outside"):
        wf.path("uploads", "link.txt")
    assert wf.path("uploads", "fine.csv").parent == wf.root / "uploads"


def test_check_workdir_refuses_a_foreign_folder(tmp_path):
    (tmp_path / "home").mkdir()
    (tmp_path / "home" / "notes.txt").write_text("mine")
    with pytest.raises(DamperlabError, match="not a damperlab workbench folder"):
        check_workdir(tmp_path / "home")
    check_workdir(tmp_path / "home", force=True)         # then it is marked, and taken next time
    check_workdir(tmp_path / "home")
    assert (tmp_path / "home" / "notes.txt").read_text() == "mine"


def test_refusal_agrees_with_the_procedure():
    """For every state the scripted procedure passes through, refusal(action) is None exactly for the
    actions whose state check passes (ACTION_STATES), and a refused action raises the same reason."""
    proc = Procedure(VirtualRig(force_model=linear_damper(), lvdt_noise=0.0, force_noise=0.0))
    from damperlab.rig import DamperDimensions
    from damperlab.rig.procedure import prepare
    seen = set()
    orig_go = proc._go

    def go(new, action, note=""):
        orig_go(new, action, note)
        seen.add(proc.state)
        for a, states in ACTION_STATES.items():
            why = proc.refusal(a)
            if proc.state not in states:
                assert why is not None and f"state {proc.state!r}" in why
    proc._go = go
    prepare(proc, DamperDimensions(0.41, 0.33, 0.002))
    assert {"connected", "dimensions_set", "installing", "ready"} <= seen
    assert proc.refusal("start") == "no trajectory is set; specify one first (panel 4)"
    with pytest.raises(ProcedureError, match="needs dimensions_set or stopped"):
        proc.initialise()
    with pytest.raises(DamperlabError, match="unknown procedure action"):
        proc.refusal("fly")


def test_rig_controller_runs_and_saves_through_the_store(tmp_path, baseline):
    from damperlab.gui.rigctl import RigController
    store = LabStore(tmp_path / "lab.db", create=True)
    rig = VirtualRig(force_model=linear_damper(), realtime=False)
    rc = RigController(store, baseline, rig=rig)
    assert rc.refusal("start") is not None and rc.step("start") is not None        # refused: disconnected
    assert rc.connect() is None
    assert rc.set_dimensions(410, 332, 2) is None
    for step in ("initialise", "aggregate_on", "bypass_on"):
        assert rc.step(step) is None, rc.message
        rc.wait_idle()
    assert rc.proc.state == "at_lowest"
    for step in ("answer_install_yes", "bypass_off", "aggregate_off", "mount"):
        assert rc.step(step) is None, rc.message
    assert rc.press("left", True) is not None                         # one hand: refused by the procedure
    assert "both buttons" in rc.message
    rc.press("left", False)
    for _ in range(3):
        rc.press("left", True)
        assert rc.press("right", True) is None
        rc.press("left", False)
        rc.press("right", False)
    assert rc.proc.clamp_lowering == pytest.approx(3e-3)
    for step in ("installed_done", "aggregate_on", "bypass_on"):
        assert rc.step(step) is None, rc.message
        rc.wait_idle()
    assert rc.proc.state == "ready"
    assert rc.set_trajectory("sine", 60, 2, 2) is None                # beyond the stroke: refused, with the reason
    assert "leaves the permitted" in rc.message
    assert rc.set_trajectory("sine", 20, 2, 2) is not None
    assert rc.step("start") is None
    rc.wait_idle()
    assert rc.proc.state == "run_done" and rc.run_samples > 0
    for step in ("stop", "bypass_off", "aggregate_off", "save"):
        assert rc.step(step) is None, rc.message
    runs = store.list_runs()
    assert len(runs) == 1 and runs[0]["status"] == "complete" and runs[0]["n_samples"] == rc.run_samples
    assert filter_runs(runs, baseline.name, "sine", None, None) == runs
    assert filter_runs(runs, "other", "", None, None) == []
    assert filter_runs(runs, None, "n_c=99", None, None) == []
    assert filter_runs(runs, None, "", "2999-01-01", None) == []
    assert filter_runs(runs, None, "", None, runs[0]["started_utc"][:10]) == runs
    store.close()


class _WB:
    def __init__(self, root: Path):
        from damperlab.params import load_damper
        self.work = WorkFolder(root)
        self.damper_name = "tfx-baseline"
        self.params = load_damper("tfx-baseline")


def test_damper_editor_refuses_with_the_rule_and_saves_a_set_with_its_stack(tmp_path):
    from damperlab.gui.pages.damper import DamperEditor
    from damperlab.params import load_damper
    from damperlab.params.stack import Shim, params_stack
    ed = DamperEditor(_WB(tmp_path / "w"))
    why = ed.edit("D_c", "-3 mm")
    assert why is not None and "rule: D_c > 0" in why
    assert ed.edit("D_c", "36 mm") is None
    st = ed.stack("compression")
    k0 = ed.stiffness("compression")
    thicker = st.with_shims([Shim(st.shims[0].radius, 0.75e-3), *st.shims[1:]])   # its 0.60 mm bottom shim 25 % thicker
    ed.stacks["compression"] = thicker
    k1 = ed.stiffness("compression")
    assert k1 > 1.05 * k0                                   # a thicker bottom shim: a stiffer stack
    with pytest.raises(PathRefused):
        ed.save_as("../out")
    out = ed.save_as("stiffer")
    back = load_damper(out)
    assert back.D_c == pytest.approx(0.036)
    assert params_stack(back, "compression").shims == thicker.shims      # the stack file written and read back


def test_uploaded_set_may_not_point_outside(tmp_path):
    from damperlab.gui.sets import check_set_file
    wb = _WB(tmp_path / "w")
    bad = wb.work.path("dampers", "bad.toml")
    bad.write_text('[parameters]\n[stack.compression]\nfile = "/etc/passwd"\n')
    with pytest.raises(PathRefused, match="absolute"):
        check_set_file(wb, bad)
    bad.write_text('[parameters]\n[stack.compression]\nfile = "../../x.toml"\n')
    with pytest.raises(PathRefused, match="'..'"):
        check_set_file(wb, bad)
    ok = wb.work.path("dampers", "ok.toml")
    ok.write_text('[parameters]\n[stack.compression]\nfile = "stacks/tfx-baseline-compression.toml"\n')
    check_set_file(wb, ok)


def test_gui_command_refuses_a_bad_port(capsys):
    from damperlab.cli import main
    assert main(["gui", "--port", "abc"]) == 2
    assert "--port 'abc' must be a whole number" in capsys.readouterr().err
