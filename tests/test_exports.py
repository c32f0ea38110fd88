"""Issue 25 section 3: `damperlab export SET --format dpr|fmu|mat`, `ride --damper dpr:FILE`, and .mat tables from
simulate, process and pvp with the columns and values of their CSV."""
from __future__ import annotations

import json
import sys

import numpy as np
import pandas as pd
import pytest
import scipy.io
from _badinput import assert_refused, cli

from damperlab import load_damper, simulate
from damperlab.analysis import e_nrms, pvp_from_model
from damperlab.analysis.dpr import read_dpr
from damperlab.excitation import Trajectory
from damperlab.vehicle.dampers import damper_from_spec

SET = "tfx-baseline"


def ok(*argv) -> str:
    code, out, err = cli(*argv)
    assert code == 0, f"damperlab {' '.join(map(str, argv))}: exit {code}: {err}"
    return out


@pytest.fixture(scope="module")
def dpr_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("dpr") / "tfx.dpr"
    doc = json.loads(ok("export", SET, "--format", "dpr", "--out", path))
    assert doc["output"] == str(path) and doc["format"] == "dpr"
    return path


def test_dpr_is_a_teimorbit_damper_file(dpr_file):
    """[HEADER] (FILE_TYPE 'dpr', FILE_VERSION, FILE_FORMAT 'ASCII'), [UNITS], then [CURVE] of rising pairs:
    velocity and force positive in extension, both ends of +-v_max (2 pi 2.5 Hz x_max / 2)."""
    text = dpr_file.read_text()
    lines = [ln.strip() for ln in text.splitlines()]
    for key in ("[HEADER]", "FILE_TYPE = 'dpr'", "FILE_VERSION = 4.0", "FILE_FORMAT = 'ASCII'", "[UNITS]",
                "LENGTH = 'meter'", "FORCE = 'newton'", "TIME = 'second'", "[CURVE]", "{ velocity force }"):
        assert key in lines, key
    assert lines.index("[HEADER]") < lines.index("[UNITS]") < lines.index("[CURVE]")
    rows = np.array([[float(v) for v in ln.split()] for ln in lines[lines.index("{ velocity force }") + 1:] if ln])
    assert np.all(np.diff(rows[:, 0]) > 0) and np.all(np.diff(rows[:, 1]) > 0)
    v_max = 2 * np.pi * 2.5 * load_damper(SET).x_max / 2
    # the sine's peak velocity as the model samples it (about 4000 samples a cycle): within 0.1 %
    assert rows[0, 0] == pytest.approx(-v_max, rel=1e-3) and rows[-1, 0] == pytest.approx(v_max, rel=1e-3)
    assert rows[0, 1] < 0 < rows[-1, 1]       # rebound (extension, v > 0 in the file) pulls: force positive
    assert [0.0, 0.0] in rows.tolist()        # the origin, as the Adams database's curves hold it


def test_dpr_round_trips_through_ride_and_agrees_with_the_pvp(dpr_file):
    """The .dpr read as ride's look-up damper gives the set's gas-compensated PVP (within 3 %, the issue's bound:
    measured 1e-7, the file's 7 digits), lies off the uncompensated PVP by the static gas force alone, and rides
    the B road as the set's own look-up table does."""
    params = load_damper(SET)
    comp = pvp_from_model(params, gas_compensate=True)
    plain = pvp_from_model(params)
    damper = damper_from_spec(f"dpr:{dpr_file}")
    v_signed = np.where(np.array(comp.direction) == "compression", comp.v_peak, -comp.v_peak)
    F = damper.force(0.0, v_signed)
    np.testing.assert_allclose(F, comp.F, rtol=0.03)
    assert np.max(np.abs(F / comp.F - 1)) < 1e-5          # 7 significant digits in the file
    gas = plain.F - comp.F                                 # each run's static gas force: the same for every run
    assert np.ptp(gas) < 0.02 * np.abs(gas).max()          # within 2 % of it (measured: the gas spring over +-A)
    rides = {}
    for spec in (f"dpr:{dpr_file}", f"lut:{SET}"):
        out = ok("ride", "--road", "B", "--speed", "50", "--damper", spec, "--length", "100")
        rides[spec] = float(next(ln.split()[-2] for ln in out.splitlines() if "equivalent linear damping" in ln))
    # the ride takes the damper's force at rest off either table, so the gas force does not matter; the .dpr holds
    # the origin between the slowest points (+-24.5 mm/s), where most of the B road's damper speeds lie, the set's
    # table does not: measured 0.7 %, within the 3 %
    assert rides[f"dpr:{dpr_file}"] == pytest.approx(rides[f"lut:{SET}"], rel=0.03)


def _dpr(tmp_path, rows, units="LENGTH = 'mm'\nFORCE = 'kilonewton'\nTIME = 'second'", file_type="dpr"):
    path = tmp_path / "hand.dpr"
    body = "\n".join(f"{v} {F}" for v, F in rows)
    path.write_text(f"$---- a hand-made file\n[HEADER]\nFILE_TYPE = '{file_type}'\nFILE_VERSION = 4.0\n"
                    f"FILE_FORMAT = 'ASCII'\n[UNITS]\n{units}\n[CURVE]\n{{ vel force }}\n{body}\n")
    return path


def test_dpr_units_and_sign_are_read(tmp_path):
    """mm/s and kN are converted; the file's extension-positive curve becomes damperlab's compression-positive one."""
    table = read_dpr(_dpr(tmp_path, [(-1000, -2.0), (0, 0), (500, 1.0), (1000, 3.0)]))
    np.testing.assert_allclose(table.v, [-1.0, -0.5, 0.0, 1.0])
    np.testing.assert_allclose(table.F, [3000.0, 1000.0, 0.0, -2000.0])


@pytest.mark.parametrize("rows, words", [
    ([(-1000, -2.0), (0, 0), (500, 1.0), (1000, 0.5)], ["not monotone", "500"]),
    ([(-1000, -2.0), (500, 1.0), (400, 1.5)], ["strictly increase"]),
])
def test_non_monotone_dpr_is_refused_in_one_line(tmp_path, rows, words):
    path = _dpr(tmp_path, rows)
    code, _, err = cli("ride", "--road", "B", "--speed", "50", "--damper", f"dpr:{path}", "--length", "100")
    assert_refused(code, err, str(path), *words)


def test_not_a_damper_file_is_refused(tmp_path):
    path = _dpr(tmp_path, [(-1, -1), (1, 1)], file_type="spr")
    code, _, err = cli("ride", "--road", "B", "--speed", "50", "--damper", f"dpr:{path}", "--length", "100")
    assert_refused(code, err, str(path), "FILE_TYPE = 'spr'")
    path = _dpr(tmp_path, [(-1, -1), (1, 1)], units="LENGTH = 'furlong'")
    code, _, err = cli("ride", "--road", "B", "--speed", "50", "--damper", f"dpr:{path}", "--length", "100")
    assert_refused(code, err, str(path), "furlong")


def test_export_refuses_a_suffix_other_than_its_format(tmp_path):
    code, _, err = cli("export", SET, "--format", "dpr", "--out", tmp_path / "x.mat")
    assert_refused(code, err, "x.mat", "--format dpr")
    code, _, err = cli("export", SET, "--format", "mat", "--out", tmp_path / "x.csv")
    assert_refused(code, err, "x.csv")


def test_mat_export_holds_the_dpr_curve(tmp_path, dpr_file):
    """`export --format mat`: v_mps and F_N in damperlab's convention, the .dpr's curve to its 7 digits."""
    ok("export", SET, "--format", "mat", "--out", tmp_path / "c.mat")
    doc = scipy.io.loadmat(str(tmp_path / "c.mat"), squeeze_me=True)
    table = read_dpr(dpr_file)
    np.testing.assert_allclose(doc["v_mps"], table.v, rtol=1e-6)   # the .dpr's 7 significant digits
    np.testing.assert_allclose(doc["F_N"], table.F, rtol=1e-6)
    side = json.loads((tmp_path / "c.mat.json").read_text())
    assert side["damper"] == SET and side["x_max_m"] == pytest.approx(load_damper(SET).x_max)


def test_mat_tables_of_simulate_process_and_pvp_match_their_csv(tmp_path):
    """--out run.mat: one MATLAB variable per CSV column, same names in the same order, same values."""
    ok("simulate", "--damper", SET, "--sine", "4", "--amplitude", "0.01", "--cycles", "3", "--out", tmp_path / "run.csv")
    ok("simulate", "--damper", SET, "--sine", "4", "--amplitude", "0.01", "--cycles", "3", "--out", tmp_path / "run.mat")
    for ext in ("csv", "mat"):
        ok("process", tmp_path / "run.csv", "--out", tmp_path / f"proc.{ext}")
        ok("pvp", "--damper", SET, "--freqs", "0.5,2", "--out", tmp_path / f"pvp.{ext}")
    for name in ("run", "proc", "pvp"):
        mat = scipy.io.loadmat(str(tmp_path / f"{name}.mat"), squeeze_me=True)
        csv = pd.read_csv(tmp_path / f"{name}.csv", comment="#")
        assert [k for k in mat if not k.startswith("__")] == list(csv.columns), name
        for col in csv.columns:
            if not pd.api.types.is_numeric_dtype(csv[col]):
                assert [str(s) for s in mat[col]] == list(csv[col]), (name, col)
            else:      # the CSV holds 7 significant digits (%.7g), the .mat the doubles
                np.testing.assert_allclose(mat[col], csv[col], rtol=1e-6, atol=1e-12, err_msg=f"{name}.{col}")


def test_fmu_runs_in_fmpy_and_agrees_with_simulate(tmp_path):
    """FMI 2.0 co-simulation in fmpy on a 2 Hz sine of 15 mm about 30 mm (1 ms communication step, one cycle):
    E_NRMS (5.7) against `simulate` on the same motion at most 2 % (the issue's bound; measured 0.03 % at the
    set's settings and at n_c = 20 given as an FMU parameter)."""
    fmpy = pytest.importorskip("fmpy")
    pytest.importorskip("pythonfmu")
    path = tmp_path / "tfx.fmu"
    ok("export", SET, "--format", "fmu", "--out", path)
    md = fmpy.read_model_description(str(path))
    assert md.fmiVersion == "2.0" and md.coSimulation is not None
    causal = {v.name: v.causality for v in md.modelVariables}
    assert causal == {"x": "input", "F": "output", "p_gas0": "parameter", "n_c": "parameter"}
    h, T = 1e-3, 0.5
    t = np.arange(0.0, T + h / 2, h)
    x = 0.03 - 0.015 * np.cos(2 * np.pi * 2.0 * t)
    sig = np.array(list(zip(t, x, strict=True)), dtype=[("time", np.float64), ("x", np.float64)])
    forces = []
    for clicks in (None, 20):
        start = {} if clicks is None else {"n_c": clicks}
        res = fmpy.simulate_fmu(str(path), start_time=0.0, stop_time=T, step_size=h, output_interval=h, input=sig,
                                output=["F"], fmi_type="CoSimulation", start_values=start)
        ref = simulate(load_damper(SET, start), Trajectory(t, x))
        F_ref = np.interp(res["time"], ref.t, ref.F)
        assert e_nrms(F_ref, res["F"]) < 0.02, start
        forces.append(res["F"])
    # the parameter reaches the model: the bleed open at 20 clicks changes the force by far more than the 2 %
    assert e_nrms(forces[0], forces[1]) > 0.1


def test_fmus_of_two_sets_run_in_one_process(tmp_path):
    """Each FMU's slave module is its own (named by its content): after the tfx-baseline FMU, the remote-reservoir
    set's, with four other adjusters, still instantiates and agrees with simulate (measured E_NRMS 0.02 %)."""
    fmpy = pytest.importorskip("fmpy")
    pytest.importorskip("pythonfmu")
    h, T = 1e-3, 0.25
    t = np.arange(0.0, T + h / 2, h)
    sig_x = {}
    for name in (SET, "remote-reservoir-representative"):
        path = tmp_path / f"{name}.fmu"
        ok("export", name, "--format", "fmu", "--out", path)
        params = load_damper(name)
        x = params.x_max / 2 - 0.2 * params.x_max * np.cos(2 * np.pi * 2.0 * t)
        sig_x[name] = x
        sig = np.array(list(zip(t, x, strict=True)), dtype=[("time", np.float64), ("x", np.float64)])
        res = fmpy.simulate_fmu(str(path), start_time=0.0, stop_time=T, step_size=h, output_interval=h, input=sig,
                                output=["F"], fmi_type="CoSimulation")
        ref = simulate(params, Trajectory(t, x))
        assert e_nrms(np.interp(res["time"], ref.t, ref.F), res["F"]) < 0.02, name     # the 2 %
    names = {v.name for v in fmpy.read_model_description(str(tmp_path / "remote-reservoir-representative.fmu"))
             .modelVariables}
    assert {"n_lsc", "n_hsc", "n_lsr", "n_hsr", "p_gas0", "x", "F"} == names


def test_fmu_without_pythonfmu_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pythonfmu", None)       # as if it were not installed
    code, _, err = cli("export", SET, "--format", "fmu", "--out", tmp_path / "x.fmu")
    assert_refused(code, err, "pythonfmu", "pip install")
    assert not (tmp_path / "x.fmu").exists()
