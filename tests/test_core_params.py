"""Parameter sets: bundled values, units, derived f_m, overrides and every invalid input of the issue."""
import json
import math
from pathlib import Path

import pytest

from damperlab.cli import main
from damperlab.errors import DamperlabError
from damperlab.excitation import Sine
from damperlab.params import list_dampers, load_damper
from damperlab.params.loader import DATA
from damperlab.models.derived import resolved_values
from damperlab.solve import simulate


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline

REQUIRED_JSON_KEYS = ("D_c D_rod D_wp D_b L_0 L_wp L_b m_wp m_t x_max rho_l0 beta_l mu rho_gas0 kappa p_gas0 "
                      "L_gas0 f_v f_m theta P n_c D_v_c D_v_r k_s_c k_s_r n_v_c n_v_r V_r_dead p_0 g "
                      "k_v_c C1_v_c C2_v_c k_v_r C1_v_r C2_v_r k_b_c C1_b_c C2_b_c k_b_r C1_b_r C2_b_r").split()


def test_bundled_sets_and_thesis_values():
    assert {"tfx-baseline", "tfx-modified", "tfx-baseline-thesis", "tfx-modified-thesis"} <= set(list_dampers())
    b, m = load_damper("tfx-baseline-thesis"), load_damper("tfx-modified-thesis")
    rb, rm = resolved_values(b), resolved_values(m)     # k_s from the value or from the shim stack
    assert (rb["k_s_c"], rb["k_s_r"]) == pytest.approx((0.848e6, 2.781e6), rel=0.02)   # Table E.1 (stack: 2 %)
    assert (rm["k_s_c"], rm["k_s_r"]) == pytest.approx((2.331e6, 1.765e6), rel=0.02)   # Table E.2
    assert m.p_gas0 == pytest.approx(11e5) and m.L_gas0 == pytest.approx(0.065)  # Section 5.3
    assert b.x_max == pytest.approx(0.078) and b.theta == pytest.approx(math.radians(86.14))
    assert (b.k_v_c, b.C1_v_c, b.C2_v_c, b.k_b_r, b.C1_b_r, b.C2_b_r) == (1.48, 12.35, 0.138, 4.64, 3.153, 0.436)
    assert b.f_m == pytest.approx(7.4e-5, rel=0.01)                               # (A.13), Section 4.1
    for p in (b, m):
        assert all(p.sources.get(k) for k in ("D_c", "k_v_c", "x_max")), "every value carries its source"


def test_params_show_json_has_every_key(capsys):
    assert main(["params", "show", "tfx-baseline", "--json"]) == 0
    values = json.loads(capsys.readouterr().out)
    missing = [k for k in REQUIRED_JSON_KEYS if k not in values]
    assert not missing
    assert values["D_c"] == pytest.approx(0.046) and values["p_gas0"] == pytest.approx(1e6)
    assert all(isinstance(values[k], float) for k in REQUIRED_JSON_KEYS)


def test_override_with_units_everywhere(capsys):
    assert main(["params", "show", "tfx-baseline", "--json", "--set", "p_gas0=11 bar", "--set", "n_c=20"]) == 0
    values = json.loads(capsys.readouterr().out)
    assert values["p_gas0"] == pytest.approx(1.1e6) and values["n_c"] == 20
    p = load_damper("tfx-baseline", {"D_rod": "14 mm", "theta": "60 deg"})
    assert p.D_rod == pytest.approx(0.014) and p.theta == pytest.approx(math.pi / 3)


def _write(tmp_path: Path, replace: dict[str, str | None]) -> Path:
    text = (DATA / "tfx-baseline.toml").read_text()
    lines = []
    for line in text.splitlines():
        key = line.split("=")[0].strip()
        if key in replace:
            if replace[key] is None:
                continue
            line = f"{key} = {replace[key]}"
        lines.append(line)
    path = tmp_path / "custom.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


BAD_SETS = [
    ({"D_c": None}, "D_c"),                                                                  # missing key
    ({"mu": '{ value = 0.02, unit = "m", source = "x" }'}, "viscosity"),                    # wrong unit
    ({"mu": '{ value = nan, unit = "Pa*s", source = "x" }'}, "finite"),                      # non-finite
    ({"D_rod": '{ value = 50, unit = "mm", source = "x" }'}, "D_rod"),                       # D_rod >= D_c
    ({"L_gas0": '{ value = 240, unit = "mm", source = "x" }'}, "L_gas0"),                    # L_gas0 >= L_0 - L_wp
    ({"n_c": '{ value = 44, unit = "1", source = "x" }'}, "n_c"),                            # n_c > 43
    ({"n_c": '{ value = -1, unit = "1", source = "x" }'}, "n_c"),                            # n_c < 0
    ({"f_v": '{ value = 0.2, unit = "1", source = "x" }'}, "f_v"),                           # f_v not in [0, 0.2)
    ({"f_v": '{ value = -0.01, unit = "1", source = "x" }'}, "f_v"),
    ({"V_r_dead": '{ value = 0, unit = "cm3", source = "x" }'}, "V_r_dead"),                 # V_r_dead <= 0
    ({"m_t": '{ value = -1, unit = "kg", source = "x" }'}, "m_t"),                           # negative mass
    ({"L_b": '{ value = -3, unit = "mm", source = "x" }'}, "L_b"),                           # negative length
    ({"D_c": '{ value = 46, unit = "furlong", source = "x" }'}, "unknown"),                  # unknown unit
    ({"D_c": '{ value = 46, unit = "mm" }'}, "source"),                                      # no source
]


@pytest.mark.parametrize("replace,needle", BAD_SETS)
def test_invalid_files_give_one_clear_line(tmp_path, capsys, replace, needle):
    path = _write(tmp_path, replace)
    with pytest.raises(DamperlabError, match=needle):
        load_damper(path)
    assert main(["params", "show", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and needle in err and "Traceback" not in err


def test_unknown_key_in_file_and_in_set(tmp_path, capsys):
    path = tmp_path / "x.toml"
    text = (DATA / "tfx-baseline.toml").read_text()
    assert "[parameters]\n" in text
    path.write_text(text.replace("[parameters]\n", '[parameters]\nD_zz = { value = 1, unit = "mm", source = "x" }\n', 1))
    with pytest.raises(DamperlabError, match="D_zz"):
        load_damper(path)
    assert main(["simulate", "--damper", "tfx-baseline", "--set", "Dc=3", "--sine", "1"]) == 2
    assert "Dc" in capsys.readouterr().err
    for bad in (["--set", "n_c=inf"], ["--set", "n_c=abc"], ["--set", "n_c"], ["--set", "p_gas0=3 kg"]):
        assert main(["params", "show", "tfx-baseline", *bad]) == 2
        err = capsys.readouterr().err
        assert err.startswith("damperlab params: error:") and err.count("\n") == 1


def test_excitation_outside_the_stroke_is_refused(baseline, capsys):
    with pytest.raises(DamperlabError, match="outside the stroke"):
        simulate(baseline, Sine(1.0, 0.05))
    assert main(["simulate", "--damper", "tfx-baseline", "--sine", "1", "--amplitude", "50 mm"]) == 2
    assert "outside the stroke" in capsys.readouterr().err
    assert main(["simulate", "--damper", "no-such-damper", "--sine", "1"]) == 2
    assert main(["simulate", "--damper", "tfx-baseline", "--sine", "-1"]) == 2


def test_simulate_cli_writes_csv_and_summary(tmp_path, capsys):
    out = tmp_path / "run.csv"
    assert main(["simulate", "--damper", "tfx-baseline", "--sine", "1", "--cycles", "1", "--json",
                 "--out", str(out), "--out-dt", "1e-3"]) == 0
    summary = json.loads(capsys.readouterr().out)
    for key in ("F_min_N", "F_max_N", "energy_per_cycle_J", "steps", "solve_time_s"):
        assert key in summary
    assert summary["steps"] == 10000 and summary["F_min_N"] < 0 < summary["F_max_N"]
    header = out.read_text().splitlines()[0].split(",")
    assert header[:2] == ["t_s", "x_m"] and {"v_mps", "F_N", "p_r_Pa", "p_c_Pa", "y_c_m", "y_r_m",
                                              "Q_v_c_m3ps", "Q_b_r_m3ps"} <= set(header)
    assert len(out.read_text().splitlines()) == 1 + 1001


def test_stack_file_of_a_user_set_resolves_next_to_it(tmp_path):
    """A user's set that names `file = "st/x.toml"` gets the stack beside it, not a bundled one."""
    import re

    from damperlab.models import constants_of as constants
    (tmp_path / "st").mkdir()
    stack = (DATA / "stacks" / "tfx-baseline-rebound.toml").read_text()
    thicker = re.sub(r'thickness = "[0-9.]+ mm"', 'thickness = "0.5 mm"', stack)
    assert thicker != stack
    (tmp_path / "st" / "reb.toml").write_text(thicker)
    text = (DATA / "tfx-baseline.toml").read_text()
    assert 'file = "stacks/tfx-baseline-rebound.toml"' in text
    (tmp_path / "my.toml").write_text(text.replace('file = "stacks/tfx-baseline-rebound.toml"', 'file = "st/reb.toml"'))
    own = constants(load_damper(tmp_path / "my.toml"))["K_S_R"]
    bundled = constants(load_damper("tfx-baseline"))["K_S_R"]
    # every shim at least as thick as before, some thicker: strictly stiffer (k ~ t^3 per shim)
    assert own > 1.2 * bundled
    assert load_damper(tmp_path / "my.toml").sources["k_s_r"].startswith("computed from [stack.rebound]")


@pytest.mark.parametrize("extra,needle", [
    (["--out-dt", "0", "--solver", "rosenbrock"], "out_dt = 0.0 s"),      # was a ZeroDivisionError
    (["--out-dt", "-1", "--solver", "rosenbrock"], "out_dt = -1.0 s"),    # was a negative array size
    (["--out-dt", "0.05"], "fewer than 50 samples"),                      # the summary would miss the peaks
    (["--cycles", "1e9"], "would record 1e+13 samples"),                  # was a MemoryError
    (["--plot", "run.pdfx"], "does not write .pdfx files here; it writes .png, .pdf, .svg"),  # was matplotlib's ValueError
    (["--plot", "."], "is a folder"),
    (["--out", "."], "is a folder"),                                      # was an IsADirectoryError
])
def test_simulate_output_options_give_one_clear_line(extra, needle, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "--damper", "tfx-baseline", "--sine", "1", *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("damperlab simulate: error:") and needle in err and err.count("\n") == 1, err
    assert not list(tmp_path.iterdir())         # refused before anything was written


def test_derived_values_follow_their_inputs_through_overrides(tmp_path):
    """f_m is derived from f_v by (A.13) unless given; an override of f_v, rho_gas0 or rho_l0 must
    re-derive it (the model reads only f_m: a stale f_m made --set f_v=... a silent no-op)."""
    from damperlab.models import constants_of as constants
    base = load_damper("tfx-baseline")
    for over in ({"f_v": 0.0}, {"f_v": 0.1}, {"rho_gas0": "2.5 kg/m3"}, {"rho_l0": "850 kg/m3", "f_v": 0.02}):
        p = load_damper("tfx-baseline", over)
        rg, rl, f_v = p.rho_gas0, p.rho_l0, p.f_v
        expected = rg * f_v / (rg * f_v + rl * (1 - f_v))          # (A.13) at p_0, written out here
        assert p.f_m == pytest.approx(expected, rel=1e-12)
        assert constants(p)["F_M"] == p.f_m
    assert load_damper("tfx-baseline", {"f_v": 0.0}).f_m == 0.0 < base.f_m
    kept = base.replace(f_m=1e-4)
    assert kept.replace(f_v=0.0).f_m == 1e-4                         # a given f_m is not re-derived
    # D_wp_r defaults to D_wp as in (4.41) and follows a new D_wp in a set that does not give it
    path = _write(tmp_path, {"D_wp_r": None})
    assert load_damper(path).D_wp_r == pytest.approx(2.6e-3)                   # tfx-baseline's D_wp
    assert load_damper(path, {"D_wp": "3 mm"}).D_wp_r == pytest.approx(3e-3, rel=1e-12)
    assert load_damper("tfx-baseline-thesis", {"D_wp": "3 mm"}).D_wp_r == pytest.approx(1.95e-3)   # given: kept


def test_a_binary_parameter_file_is_one_clear_line(tmp_path, capsys):
    path = tmp_path / "bin.toml"
    path.write_bytes(b"\xff\xfe\x00\x01")                 # was a UnicodeDecodeError traceback
    assert main(["params", "show", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("damperlab params: error: parameter file") and "not a UTF-8 text file" in err
    assert err.count("\n") == 1


def test_meta_that_is_not_a_table_is_one_line(tmp_path, capsys):
    text = (DATA / "tfx-baseline.toml").read_text()
    head, rest = text.split("[meta]", 1)
    bad = head + "meta = 3\n\n[parameters]" + rest.split("[parameters]", 1)[1]
    bad = bad.replace('file = "stacks/', f'file = "{(DATA / "stacks").as_posix()}/')
    path = tmp_path / "m.toml"
    path.write_text(bad)
    with pytest.raises(DamperlabError, match="'meta' must be a table"):
        load_damper(path)
    assert main(["params", "show", str(path)]) == 2
    assert "'meta' must be a table" in capsys.readouterr().err


def test_a_copy_of_a_bundled_set_is_named_by_its_file(tmp_path):
    # a user copies tfx-baseline.toml and edits it without renaming [meta] name: results must not
    # be labelled as the bundled tfx-baseline
    text = (DATA / "tfx-baseline.toml").read_text()
    (tmp_path / "stacks").mkdir()
    for f in (DATA / "stacks").iterdir():
        (tmp_path / "stacks" / f.name).write_text(f.read_text())
    path = tmp_path / "my-damper.toml"
    path.write_text(text)
    assert load_damper(path).name == "my-damper"
    assert load_damper("tfx-baseline").name == "tfx-baseline"
    assert load_damper(DATA / "tfx-baseline.toml").name == "tfx-baseline"   # the bundled file itself
