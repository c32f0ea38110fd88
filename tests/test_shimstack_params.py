"""Shim stacks inside damper parameter sets: computed k_s (B.6), Tables E.1 / E.2, overrides, embedded tables."""
import json
import math
from pathlib import Path

import pytest

from damperlab.cli import main
from damperlab.params import load_damper
from damperlab.params.loader import DATA
from damperlab.models import constants_of
from damperlab.models.derived import resolved_values
from damperlab.params.stack import Stack, params_stack
from damperlab.physics.shimstack import stack_stiffness

# Tables E.1 and E.2 of the thesis, N/m
TABLES = {("tfx-baseline-thesis", "compression"): 0.848e6, ("tfx-baseline-thesis", "rebound"): 2.781e6,
          ("tfx-modified-thesis", "compression"): 2.331e6, ("tfx-modified-thesis", "rebound"): 1.765e6}


def _port_area(params, direction):
    """(4.41) written out here: n_v orifices of diameter D_wp (D_wp_r on the rebound side of these sets)."""
    if direction == "compression":
        return params.n_v_c * math.pi * params.D_wp ** 2 / 4
    return params.n_v_r * math.pi * params.D_wp_r ** 2 / 4


@pytest.mark.parametrize("damper, direction", sorted(TABLES))
def test_bundled_stacks_reproduce_tables_E1_E2(damper, direction):
    params = load_damper(damper)
    assert direction in params.stacks                         # the set gives a stack, not a k_s value
    stack = params_stack(params, direction)
    # the bundled stack file read on its own gives the same stack as the damper's reference to it
    assert stack == Stack.from_file(f"{damper}-{direction}")
    k_s = stack_stiffness(stack, _port_area(params, direction))
    assert k_s == pytest.approx(TABLES[(damper, direction)], rel=0.02)      # issue: within 2 %
    assert k_s == pytest.approx(TABLES[(damper, direction)], rel=0.003)     # as designed (file comments): 0.3 %
    # representative motorcycle shims (0.1-0.3 mm) and the valve shim of (4.40) lies on the piston
    assert all(0.1e-3 - 1e-12 <= s.thickness <= 0.3e-3 + 1e-12 for s in stack.shims)
    D_v = params.D_v_c if direction == "compression" else params.D_v_r
    assert 2 * stack.shims[0].radius == pytest.approx(D_v, rel=1e-12)
    # the model runs on that stiffness
    c = constants_of(params)
    assert c["K_S_C" if direction == "compression" else "K_S_R"] == pytest.approx(k_s, rel=1e-12)


def test_params_show_json_reports_the_computed_stiffness(capsys):
    assert main(["params", "show", "tfx-baseline", "--json"]) == 0
    values = json.loads(capsys.readouterr().out)
    b = load_damper("tfx-baseline")
    for d, key in (("compression", "k_s_c"), ("rebound", "k_s_r")):
        assert values[key] == pytest.approx(stack_stiffness(params_stack(b, d), _port_area(b, d)), rel=1e-12)
    assert main(["params", "show", "tfx-modified-thesis"]) == 0
    text = capsys.readouterr().out
    assert "k_s_c" in text and "2.33" in text                   # 2.3303e6 N/m printed with 6 digits


def test_explicit_stiffness_replaces_the_stack():
    p = load_damper("tfx-baseline-thesis", {"k_s_c": "1.2e6 N/m"})
    assert "compression" not in p.stacks and "rebound" in p.stacks
    r = resolved_values(p)
    assert r["k_s_c"] == 1.2e6
    assert r["k_s_r"] == pytest.approx(2.781e6, rel=0.02)       # rebound still from its stack


def test_stack_embedded_inline_equals_the_file_reference(tmp_path):
    text = (DATA / "tfx-baseline.toml").read_text()
    stack_file = (DATA / "stacks" / "tfx-baseline-compression.toml").read_text()
    # rewrite the compression stack as an inline [stack.compression] table with [[stack.compression.shim]]
    body = [ln for ln in stack_file.splitlines() if ln and not ln.startswith("#")]
    body = [ln.replace("[[shim]]", "[[stack.compression.shim]]") for ln in body]
    text = text.replace('[stack.compression]\nfile = "stacks/tfx-baseline-compression.toml"\n',
                        "[stack.compression]\n" + "\n".join(body) + "\n")
    assert "[[stack.compression.shim]]" in text
    path = tmp_path / "inline.toml"
    path.write_text(text)
    inline, bundled = load_damper(path), load_damper("tfx-baseline")
    assert "file" not in inline.stacks["compression"]
    assert params_stack(inline, "compression") == params_stack(bundled, "compression")
    assert resolved_values(inline)["k_s_c"] == pytest.approx(resolved_values(bundled)["k_s_c"], rel=1e-14)


def test_impossible_embedded_stack_is_a_clear_cli_error(tmp_path, capsys):
    text = (DATA / "tfx-baseline.toml").read_text().replace(
        '[stack.rebound]\nfile = "stacks/tfx-baseline-rebound.toml"\n',
        '[stack.rebound]\nclamp_radius = "7 mm"\nseat_radius = "7.5 mm"\n'
        '[[stack.rebound.shim]]\nradius = "10 mm"\nthickness = "0.2 mm"\n'
        '[[stack.rebound.shim]]\nradius = "6 mm"\nthickness = "0.2 mm"\n')
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["params", "show", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("damperlab params: error:") and "Traceback" not in err and "\n" not in err
    assert "shim 2 in file order" in err and "must exceed the clamp radius b = 7 mm" in err
