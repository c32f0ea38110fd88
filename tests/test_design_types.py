"""Inverse design (issue 14), the open parts: a target from a folder of measured runs (through the dyno-file
reader), a design on a non-emulsion damper type (the remote reservoir's adjusters), and a stack search that
starts from the baseline's multi-shim taper (the start is a point of the search)."""
from __future__ import annotations

import json

import numpy as np
import pytest

import damperlab as dl
from damperlab.cli import main
from damperlab.design import design, load_catalogue
from damperlab.design.search import Problem, Target, stack_space
from damperlab.excitation import Sine
from damperlab.measurements import synthesize

V = np.array([0.15, 0.3, 0.15, 0.3])
DIRS = ("compression", "compression", "rebound", "rebound")


def _target(params) -> Target:
    prob = Problem(params, (), (), Target(V, np.zeros(4), DIRS), params.x_max / 2, load_catalogue(), 20, 6e-3, 2e-3)
    return Target(V, prob.simulate(params)[0], DIRS)


def test_a_folder_of_measured_runs_is_a_target_and_its_hidden_clicker_is_found(tmp_path, capsys):
    hidden = dl.load_damper("tfx-baseline", {"n_c": 12})
    runs = tmp_path / "runs"
    runs.mkdir()
    amp = hidden.x_max / 2
    for f in (0.6, 1.2):     # |v| = 2 pi f A: 0.15 and 0.29 m/s; rig noise and a 25 N disturbance, as a dyno
        synthesize(hidden, Sine(f, amp, cycles=4), seed=int(f * 10), disturbance=True).to_csv(runs / f"run_{f:g}hz.csv")
    out = tmp_path / "d.toml"
    assert main(["design", "--damper", "tfx-baseline", "--target", str(runs), "--vary", "n_c", "--maxiter", "12",
                 "--popsize", "8", "--workers", "1", "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    # the measured PVP carries the rig's noise and filter: the clicker within one click, the curve within 2 %
    # (the acceptance bound for a design) and far better than the start. 12 generations of 8: on the
    # bounded baseline 6 of 5 stop early at n_c = 10 (5.6 %); 12 of 8 find 12 (0.22 %, 56 evaluations)
    assert abs(s["best"]["n_c"] - 12) <= 1
    assert s["error_rel"] < 0.02 < s["start_error_rel"]


def test_an_empty_folder_is_refused_in_one_line(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    assert main(["design", "--damper", "tfx-baseline", "--target", str(tmp_path / "empty"), "--vary", "n_c",
                 "--out", str(tmp_path / "d.toml")]) != 0
    err = capsys.readouterr().err.strip()
    assert "empty" in err and "\n" not in err


def test_a_remote_reservoir_damper_is_designed_by_its_own_adjusters():
    base = dl.load_damper("remote-reservoir-representative")
    hidden = dl.load_damper("remote-reservoir-representative", {"n_lsc": 4})
    assert base.n_lsc != 4
    r = design(base, _target(hidden), ["n_lsc"], maxiter=6, popsize=5, workers=1)
    assert r.best["n_lsc"] == 4 and isinstance(r.best["n_lsc"], int)
    assert r.error_rel < 1e-9 < r.start_error_rel          # the same model: float rounding only
    assert r.params.type == "remote-reservoir"


def test_an_unknown_key_names_the_damper_type():
    from damperlab.errors import DamperlabError
    with pytest.raises(DamperlabError, match="unknown key 'n_c' for .*remote-reservoir"):
        design("remote-reservoir-representative", _target(dl.load_damper("tfx-baseline")), ["n_c"], maxiter=1)


def test_the_baselines_multi_shim_taper_is_a_point_of_the_stack_search():
    base = dl.load_damper("tfx-baseline")
    from damperlab.design.search import _shims
    for direction in ("compression", "rebound"):
        sp = stack_space(base, direction, load_catalogue(), 20)
        start = _shims(base, direction)
        enc = sp.encode(start)
        assert enc is not None, f"{direction}: the starting stack is not of the searched form"
        assert sp.shims(enc) == start                      # and it decodes to itself
    # a search started there, with the baseline's own PVP as the target, keeps the start (error 0)
    r = design(base, _target(base), ["stack.compression"], maxiter=1, popsize=1, workers=1)
    assert r.error_rel < 1e-9
