"""One set writer (issue 24): the fitted and identified sets (``fit.pipeline_output.write_params_toml``) are
written by ``params.export.set_text``, as ``params export`` writes its sets, and read back bit for bit."""
from __future__ import annotations

import pytest

from damperlab.fit import write_params_toml
from damperlab.models import constants_of, model_of
from damperlab.params import list_dampers, load_damper
from damperlab.params.export import set_text
from damperlab.physics.shimstack import resolve_stiffness


@pytest.mark.parametrize("name", list_dampers())
def test_a_written_set_reads_back_to_the_last_bit(name, tmp_path):
    # a value no decimal rounding keeps (13 significant digits): written in SI to its last bit (repr), so the
    # fitted constants come back exactly, not to the 12 digits a designer's export writes
    p = load_damper(name, {"p_gas0": 1.0123456789123e6})
    out = write_params_toml(p, tmp_path / "w.toml", sources={"p_gas0": "fitted: campaign X"},
                            meta={"fitted_by": '"damperlab fit"'})
    q = load_damper(str(out))
    assert {k: v for k, v in q.values.items()} == {k: v for k, v in p.values.items()}
    assert q.sources["p_gas0"] == "fitted: campaign X"
    assert q.name == "w" and q.type == p.type and set(q.stacks) == set(p.stacks)
    assert 'fitted_by = "damperlab fit"' in out.read_text()


def test_the_writer_is_the_export_writer(tmp_path):
    # the text of write_params_toml is set_text's, with the fitted set's header and exact SI values
    p = load_damper("tfx-baseline-thesis")
    text = write_params_toml(p, tmp_path / "w.toml", name="w", description="d").read_text()
    body = set_text(p, "w", "d", {d: t["file"] for d, t in p.stacks.items()}, header="#", exact=True)
    assert text.split("\n", 1)[1] == body.split("\n", 1)[1]


def test_an_inline_stack_is_written_as_its_stiffness(tmp_path):
    base = load_damper("tfx-baseline")
    table = {"clamp_radius": "5 mm", "seat_radius": "7.5 mm",
             "shim": [{"radius": "12 mm", "thickness": "0.3 mm"}, {"radius": "10 mm", "thickness": "0.2 mm"}]}
    p = base.with_stack("compression", table)
    q = load_damper(str(write_params_toml(p, tmp_path / "w.toml")))
    assert "compression" not in q.stacks and "rebound" in q.stacks
    a_v = model_of(p).derived(p, constants_of(p))["a_v_c"]
    assert q.k_s_c == resolve_stiffness(p, "compression", a_v)        # the stack's k_s (B.6), exactly
    assert "resolved from the compression shim stack" in q.sources["k_s_c"]
    assert q.D_v_c == p.D_v_c                 # the valve diameter the stack gave stays with its stiffness
