"""Inverse design (issue 14), the small version of the acceptance: a target made by damperlab from a hidden
clicker (and, with a two-size catalogue, a hidden stack) is matched; the design file loads; bad input is refused."""
from __future__ import annotations

import json

import numpy as np
import pytest

import damperlab as dl
from damperlab.analysis.characteristics import pick_peaks
from damperlab.cli import main
from damperlab.design import design, load_catalogue, stack_delta
from damperlab.design.search import CYCLES, Problem, Target, stack_space
from damperlab.errors import DamperlabError
from damperlab.excitation import Sine
from damperlab.solve import simulate
from damperlab.sweep.variants import variant_params

V = np.array([0.15, 0.3, 0.15, 0.3])
DIRS = ("compression", "compression", "rebound", "rebound")


def _target(params, cat=None) -> Target:
    prob = Problem(params, (), (), Target(V, np.zeros(4), DIRS), params.x_max / 2, cat or load_catalogue(), 20, 6e-3,
                   2e-3)
    return Target(V, prob.simulate(params)[0], DIRS)


def _csv(path, t: Target):
    path.write_text("v_mps,F_N,direction\n" + "".join(f"{float(v)!r},{float(f)!r},{d}\n" for v, f, d in zip(t.v, t.F, t.direction, strict=False)))
    return path


@pytest.mark.parametrize("name, over", [pytest.param(n, o, id=n + "".join(f"-{k}={v}" for k, v in o.items()))
                                        for n in dl.list_dampers()
                                        for o in (({}, {"n_c": 0}, {"n_c": 40}) if n.startswith("tfx") else ({},))])
def test_one_cycle_from_the_reversal_gives_the_steady_cycles_peaks(name, over):
    # a candidate runs one cycle (search.CYCLES) from the static equilibrium at BDC; the same sine over two
    # cycles, its peaks read off the second cycle by the same rule: within 1e-5 of the largest force (measured
    # 1.7e-6 on tfx-modified at n_c = 0, 1e-8 and less elsewhere)
    params = dl.load_damper(name, over) if over else dl.load_damper(name)
    got = _target(params).F
    amp = params.x_max / 2
    ref = {}
    for v in np.unique(V):
        f = v / (2 * np.pi * amp)
        res = simulate(params, Sine(float(f), amp, cycles=2.0), out_dt=max(1, round(1 / (f * 4000) / 1e-4)) * 1e-4)
        last = res.t >= res.t[-1] - (1 - 1e-9) / f
        (_, ref[v, "compression"]), (_, ref[v, "rebound"]) = pick_peaks(res.v[last], res.F[last])
    want = np.array([ref[v, d] for v, d in zip(V, DIRS, strict=True)])
    assert CYCLES == 1.0
    assert np.max(np.abs(got - want)) <= 1e-5 * np.max(np.abs(want))


def test_the_bundled_catalogue_has_at_least_20_sizes():
    assert len(load_catalogue().stock) >= 20


def test_a_hidden_clicker_is_found_and_the_design_file_loads(tmp_path, capsys):
    hidden = dl.load_damper("tfx-baseline-thesis", {"n_c": 12})
    target = _csv(tmp_path / "t.csv", _target(hidden))
    out = tmp_path / "d.toml"
    assert main(["design", "--damper", "tfx-baseline-thesis", "--target", str(target), "--vary", "n_c", "--maxiter", "8",
                 "--popsize", "6", "--workers", "1", "--out", str(out), "--plot", str(tmp_path / "d.png"),
                 "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["best"]["n_c"] == 12 and isinstance(s["best"]["n_c"], int)
    # the target was made by the same model at n_c = 12: only float rounding separates them
    assert s["error_rel"] < 1e-9 and s["start_error_rel"] > 0.2
    assert 1 <= len(s["designs"]) <= 5 and s["designs"][0]["error_rel"] == s["error_rel"]
    assert dl.load_damper(str(out)).n_c == 12 and (tmp_path / "d.png").stat().st_size > 10_000


def test_a_hidden_stack_from_the_catalogue_is_matched_within_2_percent(tmp_path):
    cat_file = tmp_path / "cat.toml"
    cat_file.write_text("".join(f"[[shim]]\ndiameter_mm = {d}\nthickness_mm = {t}\ncount = 12\n\n"
                                for d in (20, 18) for t in (0.20, 0.25)))
    base = dl.load_damper("tfx-baseline")
    cat = load_catalogue(cat_file)
    sp = stack_space(base, "rebound", cat, 20)
    hidden = [(0.020, 0.00025)] * 6 + [(0.018, 0.0002)] * 2
    target = _target(variant_params(base, {"stack.rebound": sp.table(hidden)}), cat)
    r = design(base, target, ["stack.rebound"], catalogue=cat_file, maxiter=6, popsize=3, workers=1, seed=1)
    assert r.error_rel < 0.02 and r.start_error_rel > 0.05      # the acceptance bar of issue 14
    assert r.delta["rebound"].startswith("remove") and "add" in r.delta["rebound"]


def test_stack_delta_in_words():
    before = [(0.020, 0.00025)] * 3
    after = [(0.020, 0.00025)] * 2 + [(0.018, 0.0002)]
    assert stack_delta(before, after) == "remove 1 x 20 x 0.25, add 1 x 18 x 0.20"
    assert stack_delta(before, before) == "no change"


@pytest.mark.parametrize("argv, needle", [
    (["--vary", "n_q"], "unknown key 'n_q'"),
    (["--vary", "n_c=5:5"], "empty"),
    (["--vary", "p_gas0"], "give a range"),
    (["--vary", "stack.rebound", "--catalogue", "CAT"], "cannot build a rebound stack"),
    (["--vary", "n_c", "--amplitude", "90 mm"], "outside the stroke"),
])
def test_bad_design_input_is_refused_in_one_line(argv, needle, tmp_path, capsys):
    target = _csv(tmp_path / "t.csv", Target(np.array([0.1, 0.2]), np.array([500.0, 900.0]), ("rebound", "rebound")))
    (tmp_path / "cat.toml").write_text("[[shim]]\ndiameter_mm = 12\nthickness_mm = 0.2\ncount = 3\n")
    argv = [a.replace("CAT", str(tmp_path / "cat.toml")) for a in argv]
    assert main(["design", "--damper", "tfx-baseline", "--target", str(target), *argv, "--out",
                 str(tmp_path / "d.toml")]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1, err


def test_a_target_beyond_the_speed_range_is_refused(tmp_path):
    with pytest.raises(DamperlabError, match="beyond the speed range"):
        design("tfx-baseline", Target(np.array([0.1, 50.0]), np.array([1.0, 2.0]), ("rebound", "rebound")), ["n_c"])


def test_the_design_figure_names_the_best_values_in_their_usual_units():
    from damperlab.params import load_damper
    from damperlab.units import DISPLAY_UNITS
    from damperlab.plotting.design import value_text
    p = load_damper("tfx-baseline")
    assert value_text("p_gas0", 1.2e6, p, DISPLAY_UNITS) == "p_gas0 = 12 bar"           # was "1.2e+06"
    assert value_text("D_b", 0.0063, p, DISPLAY_UNITS) == "D_b = 6.3 mm"
    assert value_text("n_c", 12, p, DISPLAY_UNITS) == "n_c = 12"
    assert value_text("stack.rebound", "r2.toml", p, DISPLAY_UNITS) == "stack.rebound = r2.toml"
