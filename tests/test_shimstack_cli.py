"""`damperlab shimstack`, impossible stacks through the CLI, and the lift warning of a simulation (Section 7.2)."""
import dataclasses
import json
import math

import numpy as np
import pytest

from damperlab.cli import main
from damperlab.excitation import Sine
from damperlab.params import load_damper
from damperlab.params.stack import Stack, params_stack
from damperlab.physics.shimstack import solve_stack
from damperlab.solve import simulate


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline

GOOD = """clamp_radius = "5 mm"
seat_radius = {{ value = 6.5, unit = "mm" }}
{extra}
[[shim]]
radius = "{r1}"
thickness = "{t1}"

[[shim]]
diameter = "{d2}"
thickness = "0.15 mm"
"""


def write_stack(tmp_path, name="s.toml", r1="9 mm", t1="0.2 mm", d2="16 mm", extra=""):
    p = tmp_path / name
    p.write_text(GOOD.format(r1=r1, t1=t1, d2=d2, extra=extra))
    return p


def run_json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_cli_json_for_a_damper_stack(capsys, tmp_path):
    png = tmp_path / "b2.png"
    out = run_json(capsys, ["shimstack", "tfx-baseline-thesis", "--direction", "rebound", "--dp", "48 bar", "--json",
                            "--plot", str(png)])
    stack = params_stack(load_damper("tfx-baseline-thesis"), "rebound")
    sol = solve_stack(stack, 4.8e6)
    assert out["tip_deflection_m"] == pytest.approx(sol.tip_deflection, rel=1e-12)
    assert out["tip_deflections_m"] == pytest.approx(list(sol.tip_deflections), rel=1e-12)
    assert len(out["tip_deflections_m"]) == stack.k == len(out["shims"])
    a_v = 3 * math.pi * 1.95e-3 ** 2 / 4                         # (4.41) of tfx-baseline-thesis' rebound side
    assert out["port_area_m2"] == pytest.approx(a_v, rel=1e-12)
    assert out["stiffness_npm"] == pytest.approx(4.8e6 * a_v / sol.tip_deflection, rel=1e-12)   # (B.6)
    assert out["stiffness_npm"] == pytest.approx(2.781e6, rel=0.02)                             # Table E.1
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000      # a real figure, not an empty canvas


def test_cli_bare_stack_file_needs_port_area_for_stiffness(capsys, tmp_path):
    path = write_stack(tmp_path)
    out = run_json(capsys, ["shimstack", str(path), "--dp", "1e6", "--json"])
    assert "stiffness_npm" not in out and out["k"] == 2
    assert out["E_Pa"] == 206e9 and "spring steel" in out["material_source"]     # default material, with source
    assert out["warnings"] == []
    big = run_json(capsys, ["shimstack", str(path), "--dp", "10 MPa", "--json"])  # 10x the lift
    assert big["lift_over_thickness"] == pytest.approx(10 * out["lift_over_thickness"], rel=1e-12)
    assert big["lift_over_thickness"] > 1.0
    assert [w for w in big["warnings"] if "exceeds its thickness" in w and "shim 1 in file order" in w]
    y = out["tip_deflection_m"]
    out2 = run_json(capsys, ["shimstack", str(path), "--dp", "2 MPa", "--json", "--port-area", "42.4 mm2"])
    assert out2["tip_deflection_m"] == pytest.approx(2 * y, rel=1e-12)                 # linear in dp
    assert out2["stiffness_npm"] == pytest.approx(2e6 * 42.4e-6 / (2 * y), rel=1e-12)
    # the diameter form and units are read: shim 2 has r = 8 mm, t = 0.15 mm
    assert out["shims"][1]["radius_m"] == pytest.approx(8e-3) and out["shims"][1]["thickness_m"] == pytest.approx(1.5e-4)
    # text output names the stiffness line only with a port area
    assert main(["shimstack", str(path), "--dp", "1e6", "--port-area", "4.24e-5"]) == 0
    assert "stiffness k_s = dp a_v / y" in capsys.readouterr().out


@pytest.mark.parametrize("kwargs, words", [
    ({"d2": "10 mm"}, ["shim 2 in file order (thesis shim 1 of 2", "radius = 5 mm", "must exceed the clamp radius b = 5 mm"]),
    ({"d2": "8 mm"}, ["shim 2 in file order", "radius = 4 mm", "must exceed the clamp radius"]),
    ({"t1": "0 mm"}, ["shim 1 in file order (thesis shim 2 of 2", "thickness = 0 m must be > 0"]),
    ({"t1": "-0.1 mm"}, ["shim 1 in file order", "thickness = -0.0001 m must be > 0"]),
    ({"r1": "6.5 mm"}, ["seat_radius r_p = 6.5 mm must lie between the clamp radius b = 5 mm",
                        "bottom shim's radius r_k = 6.5 mm", "shim 1 in file order"]),
    ({"extra": "", "r1": "6 mm"}, ["seat_radius r_p = 6.5 mm must lie between"]),
])
def test_impossible_stacks_exit_2_with_one_clear_line(capsys, tmp_path, kwargs, words):
    path = write_stack(tmp_path, **kwargs)
    assert main(["shimstack", str(path), "--dp", "1e6"]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert err.startswith("damperlab shimstack: error: stack s:") and "\n" not in err and "Traceback" not in err
    for w in words:
        assert w in err
    assert captured.out == ""                                      # no silent number


@pytest.mark.parametrize("text, words", [
    ('clamp_radius = "5 mm"\nseat_radius = "6 mm"\n', ["the stack is empty", "[[shim]]"]),
    ('clamp_radius = "5 mm"\nseat_radius = "4 mm"\n[[shim]]\nradius = "9 mm"\nthickness = "0.2 mm"\n',
     ["seat_radius r_p = 4 mm must lie between the clamp radius b = 5 mm"]),
    ('clamp_radius = "5 mm"\n[[shim]]\nradius = "9 mm"\nthickness = "0.2 mm"\n', ["seat_radius is missing"]),
    ('clamp_radius = "5 mm"\nseat_radius = "6 mm"\n[[shim]]\nradius = "9 mm"\n', ["shim 1 in file order", "thickness is missing"]),
])
def test_empty_and_malformed_stacks(capsys, tmp_path, text, words):
    path = tmp_path / "s.toml"
    path.write_text(text)
    assert main(["shimstack", str(path), "--dp", "1e6"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("damperlab shimstack: error:") and "\n" not in err
    for w in words:
        assert w in err


def test_cli_rejects_bad_dp_and_port_area(capsys, tmp_path):
    path = write_stack(tmp_path)
    assert main(["shimstack", str(path), "--dp=-1e5"]) == 2
    assert "--dp = -1e5" in capsys.readouterr().err
    assert main(["shimstack", str(path), "--dp", "1e5", "--port-area", "0"]) == 2
    assert "--port-area = 0" in capsys.readouterr().err
    assert main(["shimstack", "no-such-stack", "--dp", "1e5"]) == 2
    assert "neither a file" in capsys.readouterr().err


def _soft(params, direction, thickness):
    """The damper with a single-shim stack of *thickness* in *direction*: soft enough to lift past t."""
    st = params.stacks[direction]
    stack = {"clamp_radius": "9 mm" if direction == "compression" else "7 mm",
             "seat_radius": "10.5 mm" if direction == "compression" else "7.5 mm",
             "shim": [{"radius": "15 mm" if direction == "compression" else "10 mm", "thickness": thickness}]}
    assert st                                                     # the bundled set has a stack to replace
    return dataclasses.replace(params, stacks={**params.stacks, direction: stack})


def test_simulation_reports_lift_beyond_one_thickness_once():
    base = load_damper("tfx-baseline-thesis")
    quiet = simulate(base, Sine(1.0, base.x_max / 2, cycles=2))
    assert not [w for w in quiet.warnings if "lift" in w]        # baseline at 1 Hz: y_c < 0.3 t_k
    soft = _soft(base, "compression", "0.15 mm")
    from damperlab.errors import ShimLiftWarning
    with pytest.warns(ShimLiftWarning, match="compression shim lift exceeds") as raised:
        res = simulate(soft, Sine(1.0, base.x_max / 2, cycles=2))
    assert len([w for w in raised if issubclass(w.category, ShimLiftWarning)]) == 1     # raised once, too
    lift = [w for w in res.warnings if "shim lift" in w]
    assert len(lift) == 1 and lift[0].startswith("compression shim lift exceeds the bottom shim thickness (0.15 mm)")
    # when and by how much, against the result itself
    over = np.flatnonzero(res.y_c > 0.15e-3)
    assert over.size > 10                                         # it exceeds for a while, reported once
    ratio = res.y_c.max() / 0.15e-3
    assert ratio > 1.0
    assert f"by up to {ratio:.2f}x" in lift[0] and f"from t = {res.t[over[0]]:.4g} s" in lift[0]
    assert "rebound" not in lift[0]                               # the rebound stack stays within its range


def test_cli_large_deflection_estimate(capsys):
    out = run_json(capsys, ["shimstack", "tfx-baseline-thesis", "--dp", "3.5 MPa", "--json", "--large-deflection"])
    ld = out["large_deflection"]
    assert out["lift_over_thickness"] > 1.0 and any("exceeds its thickness" in w for w in out["warnings"])
    # the bundled compression shim (b/a = 0.6, r_p/a = 0.7): 5 % error between 0.5 t and 1 t, ~10 % near 1 t
    assert 0.5 < ld["lift_over_thickness_at_5pct_error"] < 1.0 < ld["lift_over_thickness_at_10pct_error"] + 0.1
    assert ld["lift_over_thickness_at_5pct_error"] < ld["lift_over_thickness_at_10pct_error"]
    # the linear lift here is 1.15 t: past the 10 % point of the linear curve, below the 20 % one
    assert 0.08 < ld["linear_overestimate_at_this_lift"] < 0.2


def test_cli_refuses_an_unwritable_plot_before_solving(capsys, tmp_path):
    for plot, needle in ((tmp_path / "b2.pngx", "does not write .pngx files"), (tmp_path, "is a folder")):
        assert main(["shimstack", "tfx-baseline-thesis", "--dp", "1e6", "--plot", str(plot)]) == 2
        err = capsys.readouterr().err
        assert err.startswith("damperlab shimstack: error:") and needle in err and err.count("\n") == 1, err
    assert not list(tmp_path.iterdir())


def test_a_binary_stack_file_is_one_clear_line(capsys, tmp_path):
    path = tmp_path / "bin.toml"
    path.write_bytes(b"\xff\xfe\x00\x01")                 # was a UnicodeDecodeError traceback
    assert main(["shimstack", str(path), "--dp", "1e6"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("damperlab shimstack: error: stack file") and "not a UTF-8 text file" in err
    assert err.count("\n") == 1
