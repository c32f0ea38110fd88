"""`damperlab params export NAME DIR` (issue 9, item 3): a set and its stack files, editable, loadable again."""
from __future__ import annotations

import re

import pytest

from damperlab.cli import main
from damperlab.params import list_dampers, load_damper, load_stack
from damperlab.params.export import export_set
from damperlab.params.stack import params_stack


def _same(a, b):
    """Equal values: the file holds 12 significant digits, so 1e-11 relative (None where None)."""
    da, db = a.to_dict(), b.to_dict()
    assert da.keys() == db.keys()
    for k in da:
        if da[k] is None or db[k] is None:
            assert da[k] is db[k] is None, k
        else:
            assert db[k] == pytest.approx(da[k], rel=1e-11, abs=0.0), k


@pytest.mark.parametrize("name", list_dampers())
def test_round_trip_of_every_bundled_set(name, tmp_path):
    p = load_damper(name)
    written = export_set(p, tmp_path)
    assert written[0] == tmp_path / f"{name}.toml"
    q = load_damper(written[0])
    assert (q.name, q.type) == (p.name, p.type)
    _same(p, q)
    assert set(q.stacks) == set(p.stacks)
    for d in p.stacks:                       # the stacks are the same stacks, read from the folder's own files
        assert params_stack(q, d) == params_stack(p, d)
        assert (tmp_path / "stacks" / f"{name}-{d}.toml").is_file()
        assert str(tmp_path) in q.stacks[d]["file"]
    assert q.sources == {k: v for k, v in p.sources.items() if k in q.sources}


def test_cli_export_with_overrides_then_edit_the_stack(tmp_path, capsys):
    out = tmp_path / "mine"
    assert main(["params", "export", "tfx-baseline", str(out), "--set", "p_gas0=14 bar", "--name", "mine"]) == 0
    printed = capsys.readouterr().out.split()
    assert printed == [str(out / "mine.toml"), str(out / "stacks/mine-compression.toml"),
                       str(out / "stacks/mine-rebound.toml")]
    mine = load_damper(out / "mine.toml")
    assert mine.name == "mine" and mine.p_gas0 == pytest.approx(14e5, rel=1e-12)
    assert mine.sources["p_gas0"] == "override (--set)"
    _same(load_damper("tfx-baseline", {"p_gas0": "14 bar"}), mine)
    # edit the exported rebound stack: thicker shims give a stiffer stack, read back into k_s_r
    stack_file = out / "stacks/mine-rebound.toml"
    text = stack_file.read_text()
    assert "REPRESENTATIVE" in text                       # the bundled stack file's comments are kept
    t0 = load_stack(stack_file).shims[0].thickness
    stack_file.write_text(re.sub(r'thickness = "([0-9.]+) mm"',
                                 lambda m: f'thickness = "{1.2 * float(m.group(1)):.4f} mm"', text))
    edited = load_damper(out / "mine.toml")
    # (B.6): every D ~ t^3, so every shim 20 % thicker scales the linear stack's stiffness by 1.2^3 exactly;
    # 1e-9: the contact pattern does not change, only round-off in the stack solve
    assert edited.k_s_r == pytest.approx(1.2 ** 3 * mine.k_s_r, rel=1e-9)
    assert edited.k_s_c == mine.k_s_c
    assert load_stack(stack_file).shims[0].thickness == pytest.approx(1.2 * t0, rel=1e-12)


def test_export_of_an_inline_stack_writes_its_values(tmp_path):
    base = load_damper("tfx-baseline")
    table = {"clamp_radius": "5 mm", "seat_radius": "7.5 mm", "preload": "0.05 mm",
             "shim": [{"radius": "12 mm", "thickness": "0.3 mm"}, {"radius": "10 mm", "thickness": "0.2 mm"}]}
    p = base.with_stack("compression", table)
    q = load_damper(export_set(p, tmp_path, name="inline")[0])
    assert params_stack(q, "compression") == params_stack(p, "compression")
    _same(p, q)


def test_export_refuses_a_folder_of_foreign_files_without_force(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine\n")
    assert main(["params", "export", "tfx-baseline", str(tmp_path)]) == 2
    assert "holds files damperlab did not write (notes.txt)" in capsys.readouterr().err
    assert not (tmp_path / "tfx-baseline.toml").exists()
    assert main(["params", "export", "tfx-baseline", str(tmp_path), "--force"]) == 0
    assert (tmp_path / "notes.txt").read_text() == "mine\n"
