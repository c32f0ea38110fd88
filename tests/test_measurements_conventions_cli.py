"""--convention thesis|dyno on the commands that write forces but read no measurement: simulate and ride (issue 12 §5).

thesis (the default) keeps the model's sign, compression negative (4.5); dyno turns the force, so that force and
velocity are both positive in compression. Only the sign of the force may differ between the two outputs.
"""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
from _badinput import assert_refused, cli

SIM = ["simulate", "--damper", "tfx-baseline", "--sine", "2", "--amplitude", "10 mm", "--cycles", "2"]


def test_simulate_convention_turns_only_the_force(tmp_path):
    out = {}
    for conv in ("thesis", "dyno"):
        f = tmp_path / f"{conv}.csv"
        code, stdout, err = cli(*SIM, "--out", f, "--json", "--convention", conv)
        assert code == 0, err
        out[conv] = (pd.read_csv(f), json.loads(stdout))       # a plain CSV: pandas with no options
    (th, sth), (dy, sdy) = out["thesis"], out["dyno"]
    assert sth["convention"] == "thesis" and sdy["convention"] == "dyno"
    # the same run: every column but the forces identical, the forces exactly negated (a sign, no arithmetic)
    for col in th.columns:
        if col in ("F_N", "F_rod_N"):
            assert np.array_equal(dy[col].to_numpy(), -th[col].to_numpy()), col
        else:
            assert np.array_equal(dy[col].to_numpy(), th[col].to_numpy()), col
    # compression (v > 0) is negative in the thesis' convention and positive in the dyno's: the CVP lies in the
    # first and third quadrants
    comp = th["v_mps"] > 0.05
    assert (th.loc[comp, "F_N"] < 0).mean() > 0.9 and (dy.loc[comp, "F_N"] > 0).mean() > 0.9
    assert sdy["F_min_N"] == -sth["F_max_N"] and sdy["F_max_N"] == -sth["F_min_N"]
    assert sdy["energy_per_cycle_J"] == sth["energy_per_cycle_J"] > 0      # dissipation does not depend on a sign
    # the dyno CSV says so in its sidecar, so damperlab reads it back with the model's sign: no flipped-sign warning
    side = json.loads((tmp_path / "dyno.csv.json").read_text())
    assert side["force_positive"] == "compression"
    assert not (tmp_path / "thesis.csv.json").exists()
    from damperlab.measurements.measurement import Measurement
    a, b = Measurement.from_csv(tmp_path / "thesis.csv"), Measurement.from_csv(tmp_path / "dyno.csv")
    assert np.array_equal(a.F, b.F)
    # a thesis run over the dyno file rewrites the sidecar: it never tells the old sign of a new file
    code, _, err = cli(*SIM, "--out", tmp_path / "dyno.csv")
    assert code == 0, err
    assert json.loads((tmp_path / "dyno.csv.json").read_text())["force_positive"] == "rebound"
    assert np.array_equal(Measurement.from_csv(tmp_path / "dyno.csv").F, a.F)


def test_simulate_and_ride_refuse_an_unknown_convention(tmp_path):
    for argv in (SIM + ["--convention", "sae"],
                 ["ride", "--road", "bump", "--speed", "30", "--damper", "linear:4340", "--convention", "sae"]):
        code, stdout, err = cli(*argv)
        assert_refused(code, err, "--convention", "thesis", "dyno")
        assert stdout == ""


def test_ride_convention_on_its_figures(tmp_path):
    for conv in ("thesis", "dyno"):
        code, stdout, err = cli("ride", "--road", "bump", "--speed", "30", "--damper", "linear:4340", "--json",
                                "--plot", tmp_path / conv, "--convention", conv)
        assert code == 0, err
        s = json.loads(stdout)
        assert s["convention"] == conv
        assert all((tmp_path / conv / n).stat().st_size > 10_000 for n in ("ride_time.png", "ride_psd.png"))

