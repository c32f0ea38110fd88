"""Comparisons from the command line and the tool reading its own files (issue 9, items 5 and 6)."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from _badinput import assert_refused, cli


def test_simulate_overlays_dampers_and_a_sweep(tmp_path):
    code, out, err = cli("simulate", "--damper", "tfx-baseline", "--damper", "tfx-modified", "--set", "n_c=0,20",
                         "--set", "p_gas0=11 bar", "--sine", "1", "--out", tmp_path / "c.csv", "--plot",
                         tmp_path / "c.png", "--json")
    assert code == 0, err
    doc = json.loads(out)
    labels = [v["label"] for v in doc["variants"]]
    assert labels == ["tfx-baseline, n_c=0", "tfx-baseline, n_c=20", "tfx-modified, n_c=0", "tfx-modified, n_c=20"]
    assert doc["swept"] == ["n_c"]
    df = pd.read_csv(tmp_path / "c.csv")
    assert list(df.columns[:3]) == ["damper", "n_c", "t_s"]
    assert df.groupby(["damper", "n_c"]).size().to_dict() == {("tfx-baseline", 0): 20001, ("tfx-baseline", 20): 20001,
                                                             ("tfx-modified", 0): 20001, ("tfx-modified", 20): 20001}
    # each block is the single run of that damper and setting (the fixed --set applies to all)
    code, out, err = cli("simulate", "--damper", "tfx-modified", "--set", "n_c=20", "--set", "p_gas0=11 bar",
                         "--sine", "1", "--json")
    single = json.loads(out)
    v = next(x for x in doc["variants"] if x["label"] == "tfx-modified, n_c=20")
    assert v["F_max_N"] == pytest.approx(single["F_max_N"], rel=1e-12)
    block = df[(df.damper == "tfx-modified") & (df.n_c == 20)]
    assert block.F_N.max() == pytest.approx(single["F_max_N"], rel=1e-6)
    # the bleed opened: less rebound force at n_c = 20 than closed (the sweep is not a copy of one run)
    assert doc["variants"][1]["F_max_N"] < 0.7 * doc["variants"][0]["F_max_N"]
    assert (tmp_path / "c.png").stat().st_size > 20_000 and (tmp_path / "c_states.png").is_file()


def test_pvp_sweep_csv_and_refusals(tmp_path):
    code, out, err = cli("pvp", "--damper", "tfx-baseline", "--set", "n_c=0,20", "--freqs", "0.5,1",
                         "--out", tmp_path / "p.csv", "--plot", tmp_path / "p.png")
    assert code == 0, err
    df = pd.read_csv(tmp_path / "p.csv")
    assert list(df.columns) == ["damper", "n_c", "v_peak_mps", "F_N", "direction", "freq_hz"]
    assert len(df) == 2 * 2 * 2 and set(df.n_c) == {0, 20}
    reb = df[(df.direction == "rebound") & (df.freq_hz == 1)].set_index("n_c").F_N
    assert reb[20] < reb[0]                                  # an open bleed lowers the rebound force
    code, out, err = cli("pvp", "--damper", "tfx-baseline", "--set", "n_c=0,20", "--freqs", "1",
                         "--out", tmp_path / "q.csv", "--lut", tmp_path / "l.csv")
    assert_refused(code, err, "--lut writes one look-up table")
    code, out, err = cli("pvp", "--damper", "tfx-baseline", "--set", "n_c=0,,20", "--out", tmp_path / "q.csv")
    assert_refused(code, err, "n_c=0,,20", "an empty value")
    code, out, err = cli("pvp", "--damper", "tfx-baseline", "--damper", "tfx-baseline", "--out", tmp_path / "q.csv")
    assert_refused(code, err, "--damper tfx-baseline is given twice")
    code, out, err = cli("simulate", "--damper", "tfx-baseline", "--set", "n_c=" + ",".join(map(str, range(30))),
                         "--sine", "1")
    assert_refused(code, err, "30 runs", "at most 24")
    # a sweep where the command takes one value: one line saying where sweeps belong
    code, out, err = cli("synthesize", "--damper", "tfx-baseline", "--set", "n_c=0,10", "--sine", "1", "--out",
                         tmp_path / "q.csv")
    assert_refused(code, err, "--set n_c=0,10", "is for simulate and pvp")
    # a single-value option given twice is refused, not overwritten
    code, out, err = cli("compare", "x.csv", "--damper", "tfx-baseline", "--damper", "tfx-modified")
    assert_refused(code, err, "--damper given twice")
    assert not (tmp_path / "q.csv").exists()


def test_measured_runs_against_several_models(tmp_path):
    run = tmp_path / "r.csv"
    code, _, err = cli("synthesize", "--damper", "tfx-baseline", "--sine", "1", "--cycles", "4", "--out", run)
    assert code == 0, err
    code, out, err = cli("pvp", run, "--damper", "tfx-baseline", "--damper", "tfx-modified", "--out",
                         tmp_path / "p.csv", "--plot", tmp_path / "p.png")
    assert code == 0, err
    df = pd.read_csv(tmp_path / "p.csv")
    assert set(df.source) == {"measured", "model tfx-baseline", "model tfx-modified"}
    meas = df[(df.source == "measured") & (df.direction == "rebound")].F_N.iloc[0]
    base = df[(df.source == "model tfx-baseline") & (df.direction == "rebound")].F_N.iloc[0]
    assert base == pytest.approx(meas, rel=0.02)               # the run's own damper, sensor noise only


def test_ride_takes_the_lut_pvp_writes(tmp_path):
    code, _, err = cli("pvp", "--damper", "tfx-baseline", "--set", "n_c=20", "--out", tmp_path / "p.csv",
                       "--lut", tmp_path / "lut.csv")
    assert code == 0, err
    code, out, err = cli("ride", "--road", "B", "--speed", "50", "--length", "200", "--damper",
                         f"lut:{tmp_path / 'lut.csv'}", "--json")
    assert code == 0, err
    from_file = json.loads(out)
    code, out, err = cli("ride", "--road", "B", "--speed", "50", "--length", "200", "--damper", "lut:tfx-baseline",
                         "--set", "n_c=20", "--json")
    assert code == 0, err
    built = json.loads(out)                                   # the same table, built in the ride at the same n_c
    assert from_file["damper_model"] == "lut" and from_file["x_max_m"] == pytest.approx(0.078)
    assert from_file["rms_sprung_acc_mps2"] == pytest.approx(built["rms_sprung_acc_mps2"], rel=1e-6)
    code, out, err = cli("ride", "--road", "B", "--speed", "50", "--damper", f"lut:{tmp_path / 'nope.csv'}")
    assert_refused(code, err, "nope.csv", "no such file")


def test_simulate_takes_what_process_writes(tmp_path):
    run = tmp_path / "r.csv"
    code, _, err = cli("synthesize", "--damper", "tfx-baseline", "--sine", "1", "--cycles", "4", "--seed", "3",
                       "--out", run)
    assert code == 0, err
    code, _, err = cli("process", run, "--cycles", "3", "--out", tmp_path / "cycle.csv")
    assert code == 0, err
    # a filtered position a hair outside the stroke (as the issue saw: -0.001 mm) is mapped inside, with a note
    df = pd.read_csv(tmp_path / "cycle.csv")
    df.loc[0, "x_m"] = -1e-6
    df.to_csv(tmp_path / "cycle_edge.csv", index=False)
    low = pd.read_csv(tmp_path / "cycle.csv").x_m.min()
    for f in ("cycle.csv", "cycle_edge.csv"):
        code, out, err = cli("simulate", "--damper", "tfx-baseline", "--trajectory", tmp_path / f, "--json")
        assert code == 0, (f, err)
        assert json.loads(out)["F_max_N"] > 4000             # the rebound of a 1 Hz full stroke (about 5.2 kN)
        if f == "cycle_edge.csv" or low < 0:                 # seed 3's filtered cycle itself dips below 0
            assert f"--trajectory {tmp_path / f}: the filtered position leaves the stroke by up to" in err, err
    df.loc[0, "x_m"] = -2e-3                                   # 2 mm: not noise, refused
    df.to_csv(tmp_path / "cycle_bad.csv", index=False)
    code, out, err = cli("simulate", "--damper", "tfx-baseline", "--trajectory", tmp_path / "cycle_bad.csv")
    assert_refused(code, err, "cycle_bad.csv", "-2.00 mm")
    assert np.isfinite(df.x_m).all()
