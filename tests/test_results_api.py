"""Issue 9, item 1: every result object as a table (the CLI's CSV columns, units in attrs), as JSON (the CLI's
--json keys), as a figure drawn onto given axes (no file written) and as a text report; columns by CSV name."""
from __future__ import annotations

import csv
import json
import warnings

import numpy as np
import pytest

from damperlab.analysis.characteristics import pvp_from_model
from damperlab.cli import main
from damperlab.excitation import Sine
from damperlab.params.stack import params_stack
from damperlab.physics.shimstack import port_area, solve_stack
from damperlab.plotting import pyplot
from damperlab.measurements import process_measurement, synthesize
from damperlab.solve import simulate


def cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out) if out.out.strip().startswith("{") else out.out


def header(path) -> list[str]:
    with open(path, newline="") as fh:
        for row in csv.reader(fh):
            if row and not row[0].startswith("#"):
                return row
    raise AssertionError(f"{path} has no header row")


@pytest.fixture
def ax():
    plt = pyplot()
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def check_plot_onto(result, ax, tmp_path, monkeypatch, **kw):
    """plot(ax) draws onto the given axes, returns its figure and writes no file."""
    monkeypatch.chdir(tmp_path)
    before = set(tmp_path.iterdir())
    fig = result.plot(ax, **kw)
    assert fig is ax.figure
    assert ax.lines or ax.collections                         # something was drawn on *that* axes
    assert set(tmp_path.iterdir()) == before


def test_simulation_result(capsys, tmp_path, monkeypatch, ax):
    out = tmp_path / "run.csv"
    s = cli(capsys, "simulate", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "1", "--out", out, "--json")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")                      # the run's own warnings are not under test here
        res = simulate(__import__("damperlab").load_damper("tfx-baseline"), Sine(2.0, 0.039, cycles=1))
    frame = res.to_frame()
    assert list(frame.columns) == header(out)
    assert frame.attrs["units"]["F_N"] == "N" and frame.attrs["units"]["p_r_Pa"] == "Pa"
    assert set(res.to_dict()) == set(s) - {"convention", "settings"}   # the CLI adds the sign it wrote and the
    # adjuster positions of the set it loaded (DamperParams.settings; the result keeps them as its `settings` title)
    # the same run: the API's summary numbers are the CLI's (same solver and step, bit for bit)
    assert res.to_dict()["F_max_N"] == s["F_max_N"]
    assert np.array_equal(res["F_N"], res.F) and np.array_equal(res.F_N, res.F)
    assert np.array_equal(frame["x_m"].to_numpy(), res.x)
    with pytest.raises(KeyError, match="no column 'F_kN'"):
        res["F_kN"]
    check_plot_onto(res, ax, tmp_path, monkeypatch)
    assert "(4.5)" in ax.get_ylabel() and "n_c = 0" in ax.get_title()
    fig = res.plot()                                           # the three panels of --plot on a new figure
    assert len(fig.axes) == 3
    pyplot().close(fig)
    text = res.report()
    assert text.startswith("[[simulation]]") and "F_max_N:" in text and "[[warnings]]" in text


def test_pvp_result(capsys, tmp_path, monkeypatch, ax, baseline):
    out = tmp_path / "pvp.csv"
    s = cli(capsys, "pvp", "--damper", "tfx-baseline", "--freqs", "0.5,1", "--out", out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pvp = pvp_from_model(baseline, [0.5, 1.0])
    assert list(pvp.to_frame().columns) == header(out)
    d = pvp.to_dict()
    assert set(d) <= set(s) and d["points"] == s["points"]     # the CLI prints the API's points, not a copy
    assert np.array_equal(pvp["F_N"], pvp.F) and pvp["direction"].tolist() == list(pvp.direction)
    assert pvp.to_frame().attrs["units"]["v_peak_mps"] == "m/s"
    check_plot_onto(pvp, ax, tmp_path, monkeypatch)
    assert "PVP" in pvp.report()


def test_processed_record(capsys, tmp_path, baseline):
    # 2 Hz full stroke: 6.4 kN, inside the load cell
    rec = synthesize(baseline, Sine(2.0, baseline.x_max / 2, cycles=4), seed=7).to_csv(tmp_path / "r.csv")
    out = tmp_path / "cycle.csv"
    s = cli(capsys, "process", rec, "--cycles", "3", "--out", out)
    from damperlab.measurements import Measurement
    pr = process_measurement(Measurement.from_csv(rec), n_cycles=3)
    assert list(pr.to_frame().columns) == header(out)
    assert set(pr.to_dict()) <= set(s)
    assert pr.to_dict()["cutoff_hz"] == s["cutoff_hz"]
    assert np.array_equal(pr["F_N"], pr.average.F)
    fig = pr.plot()
    assert len(fig.axes) == 2 and fig.axes[0].lines
    pyplot().close(fig)
    assert "processed record" in pr.report()
    # the averaged cycle as a CVP: the same table, and the characteristics `characterise --json` gives per run
    from damperlab.analysis import cvp_of
    cvp = cvp_of(pr)
    assert list(cvp.to_frame().columns) == header(out)
    ch = cli(capsys, "characterise", rec, "--cycles", "3")["runs"][0]
    assert set(cvp.to_dict()) <= set(ch)
    assert cvp.to_dict()["energy_per_cycle_J"] == pytest.approx(ch["energy_per_cycle_J"], rel=1e-12)
    plt = pyplot()
    fig, ax = plt.subplots()
    assert cvp.plot(ax) is fig
    from damperlab.plotting import QUARTER_LABELS              # the four quarters of Fig. 2.5, one line each
    assert [ln.get_label() for ln in ax.lines if not ln.get_label().startswith("_")] == list(QUARTER_LABELS)
    plt.close(fig)


def test_stack_solution(capsys, tmp_path, monkeypatch, baseline):
    s = cli(capsys, "shimstack", "tfx-baseline", "--direction", "rebound", "--dp", "4.8 MPa", "--json")
    sol = solve_stack(params_stack(baseline, "rebound"), 4.8e6)
    # the CLI adds the source it read; a damper set also gives the port area, so the stiffness (B.6)
    assert set(sol.to_dict(port_area(baseline, "rebound"))) == set(s) - {"source"}
    frame = sol.to_frame()
    assert list(frame.columns) == list(dict.fromkeys(k for row in s["shims"] for k in row))
    assert len(frame) == sol.stack.k and np.isnan(frame["contact_force_below_N"].iloc[0])
    assert sol["tip_deflection_m"][0] == sol.tip_deflection
    monkeypatch.chdir(tmp_path)
    fig = sol.plot()
    assert len(fig.axes) == 2 and "\u00b5m" in fig.axes[1].get_ylabel() and "um]" not in fig.axes[1].get_ylabel()
    pyplot().close(fig)
    assert list(tmp_path.iterdir()) == []
    assert "tip_deflection_m" in sol.report()


def test_ride_result(capsys, tmp_path, monkeypatch):
    from damperlab.params.vehicle import DEFAULT_VEHICLE
    from damperlab.vehicle.dampers import damper_from_spec
    from damperlab.vehicle.halfbike import HalfBike
    from damperlab.params.vehicle import load_vehicle
    from damperlab.vehicle.ride import ride
    from damperlab.vehicle.roads import road_from_name
    s = cli(capsys, "ride", "--road", "B", "--speed", "50", "--damper", "linear:4340", "--length", "100", "--seed", "3",
            "--json")
    res = ride(HalfBike(load_vehicle(DEFAULT_VEHICLE, {})), road_from_name("B", length=100.0, seed=3), 50 / 3.6,
               damper_from_spec("linear:4340", {}))
    assert list(res.to_frame().columns) == header(res.to_csv(tmp_path / "ride.csv"))      # ride writes no CSV
    assert set(res.to_dict()) == set(s) - {"seed", "convention", "figures"}
    assert np.array_equal(res["F_N"], res.F)
    monkeypatch.chdir(tmp_path)
    fig = res.plot()
    assert "(4.5)" in fig.axes[4].get_ylabel()
    pyplot().close(fig)
    assert "rms_sprung_acc_mps2" in res.report()
