"""What is built from stack files is kept by content (damperlab.params.stackfile.content_cached): reused while
every file read keeps its text, built afresh after an edit, never kept from a failed build.

A sweep builds thousands of variants that refer to the same stack files; the workbench edits a stack file and
runs again with the same set. Both must see the file as it is now. The fresh values here come from the plate
mechanics called directly on a Stack read from the file (no cache on that path)."""
from __future__ import annotations

import re

import pytest

from damperlab.errors import DamperlabError
from damperlab.params import load_damper
from damperlab.params.stackfile import STACK_DIR
from damperlab.params import stack as params_stack_module
from damperlab.physics import shimstack


def _fresh_k(path, params, direction="rebound"):
    stack = params_stack_module.Stack.from_file(path)
    return shimstack.stack_stiffness(stack, shimstack.port_area(params, direction))


def _copy_stack(tmp_path):
    text = (STACK_DIR / "tfx-baseline-rebound.toml").read_text(encoding="utf-8")
    path = tmp_path / "rebound.toml"
    path.write_text(text, encoding="utf-8")
    return path, text


def _thicker(text: str) -> str:
    """The same stack with its first shim 0.60 mm thick (the file's first ``thickness = ...`` line)."""
    new, n = re.subn(r"(?m)^thickness\s*=.*$", 'thickness = "0.60 mm"', text, count=1)
    assert n == 1, "the bundled stack has a thickness line"
    return new


def test_an_edited_stack_file_gives_the_new_stiffness_and_an_unchanged_one_the_kept_stack(tmp_path):
    base = load_damper("tfx-baseline")
    path, text = _copy_stack(tmp_path)
    p = base.with_stack("rebound", path)
    area = shimstack.port_area(p, "rebound")
    k1 = shimstack.resolve_stiffness(p, "rebound", area)
    assert k1 == pytest.approx(_fresh_k(path, p), rel=1e-12)     # the same solution, kept or not
    s1 = params_stack_module.params_stack(p, "rebound")
    assert params_stack_module.params_stack(p, "rebound") is s1                # unchanged file: the kept Stack itself
    path.write_text(_thicker(text), encoding="utf-8")
    k2 = shimstack.resolve_stiffness(p, "rebound", area)
    s2 = params_stack_module.params_stack(p, "rebound")
    # a thicker first shim stiffens the stack (B.6: plate stiffness ~ t^3); the kept k1 would be stale
    assert k2 > 1.05 * k1
    assert k2 == pytest.approx(_fresh_k(path, p), rel=1e-12)
    assert s2 is not s1 and s2.shims[0].thickness == pytest.approx(0.60e-3)
    path.write_text(text, encoding="utf-8")                          # back to the first text: the first value
    assert shimstack.resolve_stiffness(p, "rebound", area) == pytest.approx(k1, rel=1e-12)


def test_a_failed_build_keeps_nothing(tmp_path):
    base = load_damper("tfx-baseline")
    path, text = _copy_stack(tmp_path)
    p = base.with_stack("rebound", path)
    path.write_text("this is not TOML = = =", encoding="utf-8")
    with pytest.raises(DamperlabError, match="not valid TOML"):
        params_stack_module.params_stack(p, "rebound")
    with pytest.raises(DamperlabError, match="not valid TOML"):    # said again, not a kept None
        params_stack_module.params_stack(p, "rebound")
    path.write_text(text, encoding="utf-8")
    assert params_stack_module.params_stack(p, "rebound").shims == params_stack_module.Stack.from_file(path).shims


def test_a_relative_file_name_is_found_again_in_another_working_folder(tmp_path, monkeypatch):
    base = load_damper("tfx-baseline")
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    text = (STACK_DIR / "tfx-baseline-rebound.toml").read_text(encoding="utf-8")
    (a / "my-rebound.toml").write_text(text, encoding="utf-8")
    (b / "my-rebound.toml").write_text(_thicker(text), encoding="utf-8")
    monkeypatch.chdir(a)
    p = base.with_stack("rebound", "my-rebound.toml")
    area = shimstack.port_area(p, "rebound")
    ka = shimstack.resolve_stiffness(p, "rebound", area)
    monkeypatch.chdir(b)                  # the same set, the same table text: another file is meant
    kb = shimstack.resolve_stiffness(p, "rebound", area)
    assert ka == pytest.approx(_fresh_k(a / "my-rebound.toml", p), rel=1e-12)
    assert kb == pytest.approx(_fresh_k(b / "my-rebound.toml", p), rel=1e-12)
    assert kb > 1.05 * ka
