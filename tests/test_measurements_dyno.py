"""Real dyno files (issue 12): every export format, the crank dyno, phase-grid averaging, temperature, folders,
conventions, gas force, per-file settings and bad input, all on files of the crank-dyno generator (known truth)."""
from __future__ import annotations

import datetime as dt
import gzip
import json
import math
import re

import numpy as np
import pytest

from damperlab.cli import main
from damperlab.errors import DamperlabError
from damperlab.measurements import Measurement, process_measurement
from damperlab.measurements.averaging import average_cycles
from damperlab.measurements.measurement import load_measurement
from damperlab.measurements.conventions import static_gas_force
from damperlab.measurements.crankdyno import HEADER, generate, generate_folder, peak_speed_factor, slider_crank

#: the synthetic dyno exports of these tests: the thesis variant, whose numbers the tolerances were measured on
DYNO_DAMPER = "tfx-baseline-thesis"
from damperlab.measurements.profiles import load_profile, parse_filename


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline

CRANK = load_profile("crank-dyno-example")
NOISE_N = 3.0          # the generator's load-cell noise (default)

MY_DYNO = """
[profile]
name = "my-dyno"
[columns]
time = "Timestamp"
position = "Displacement (mm)"
force = "Force (N)"
temperature = "Temperature (C)"
[convention]
force_positive = "compression"
position_positive = "compression"
position_zero = "min"
[filename]
pattern = "t{trial}_{hsc}_{hsr}_{lsc}_{lsr}_s{speed_inps}_n{cycles}_{gas_psi}psi"
[settings]
lsc = { key = "n_c" }
gas_psi = { key = "p_gas0", unit = "psi" }
"""


@pytest.fixture(scope="module")
def crank(tmp_path_factory):
    """One 5 in/s run of 12 turns, and one with the heat gun (settings in the names)."""
    d = tmp_path_factory.mktemp("crank")
    run = generate(d, damper=DYNO_DAMPER, trial=3, hsc=12, hsr=8, lsc=4, lsr=6, speed_inps=5.0, cycles=12, gas_psi=150.0, seed=1)
    hot = generate(d / "hot", damper=DYNO_DAMPER, trial=4, speed_inps=5.0, cycles=12, gas_psi=150.0, heat_gun=True, seed=2)
    return run, hot


def cli(argv, capsys, code=0):
    rc = main([str(a) for a in argv])
    out = capsys.readouterr()
    assert rc == code, out.err
    return out if code else json.loads(out.out)


# ---- the generator writes exactly the format of the issue -----------------------------------------------

def test_generator_format(crank):
    run, hot = crank
    assert run.path.name == "t3_12_8_4_6_s5_n12_150psi.csv"
    assert hot.path.name == "t4_10_10_10_10_s5_n12_150psi_with_heat_gun.csv"
    lines = run.path.read_text().splitlines()
    assert lines[0] == HEADER == ("Timestamp,Force (V),Force (N),Displacement (V),Displacement (mm),Temperature (V),"
                                  "Temperature (C)")
    assert lines[1].startswith("2025-11-14 20:09:00.563811,")
    rows = [ln.split(",") for ln in lines[1:]]
    stamps = [dt.datetime.fromisoformat(r[0]) for r in rows]
    steps = np.diff([(s - stamps[0]).total_seconds() for s in stamps])
    assert np.all(np.abs(steps - 1 / 300) <= 1e-6)            # 300 Hz, stamps rounded to the microsecond
    vals = np.array([[float(c) for c in r[1:]] for r in rows])
    np.testing.assert_allclose(vals[:, 1], 100 * vals[:, 0], atol=1e-4)   # 100 N/V (4 and 6 decimals written)
    np.testing.assert_allclose(vals[:, 3], 10 * vals[:, 2], atol=1e-4)    # 10 mm/V
    # force positive in compression: it follows minus the model's force (negative in compression)
    assert np.corrcoef(vals[:, 1], -run.F)[0, 1] > 0.999
    # displacement grows with the compression, its zero far from full extension
    offset = vals[:, 3] - run.x * 1e3
    assert np.std(offset) < 0.02 and abs(np.mean(offset)) > 10.0
    # slider crank 19 mm / 152 mm: a 38 mm stroke and a second harmonic (not a sine)
    assert np.ptp(run.x) == pytest.approx(0.038, abs=1e-4)
    # a sine spends half the time beyond mid-stroke; the slider crank passes mid-stroke before a quarter turn
    # (s(pi/2) = r + L - sqrt(L^2 - r^2) > r), so more: the uniform-crank fraction, within the motor's ripple
    th = np.linspace(0, 2 * np.pi, 100001)[:-1]
    expected = np.mean(slider_crank(th) > 0.019)
    assert expected > 0.51
    assert np.mean(run.x > 0.019) == pytest.approx(expected, abs=0.01)


# ---- reading: profiles, guesses, mappings, formats ----------------------------------------------------------

def test_profile_reads_the_crank_file_into_the_model_conventions(crank):
    run, hot = crank
    m = Measurement.from_file(run.path, profile=CRANK)
    assert m.sample_rate == pytest.approx(300.0, rel=1e-6)
    # x from full extension (the smallest displacement), +compression: the truth within the LVDT noise (0.01 mm)
    assert np.max(np.abs(m.x - run.x)) < 1e-4
    # force negative in compression: the truth within 6 sigma of the 3 N noise
    assert np.max(np.abs(m.F - run.F)) < 6 * NOISE_N
    assert np.max(np.abs(m.temperature - run.temperature_C)) < 0.2
    md = m.metadata
    assert (md["trial"], md["hsc"], md["hsr"], md["lsc"], md["lsr"], md["cycles"]) == (3, 12, 8, 4, 6, 12)
    assert md["p_gas0"] == pytest.approx(150 * 6894.757, rel=1e-6)           # psi -> Pa
    assert (md["n_lsc"], md["n_hsc"], md["n_lsr"], md["n_hsr"]) == (4, 12, 6, 8)
    assert md["v_peak_nominal_mps"] == pytest.approx(5 * 0.0254)
    assert md["start_time"] == "2025-11-14 20:09:00.563811"
    assert "note" not in md
    assert Measurement.from_file(hot.path, profile=CRANK).metadata["note"] == "with_heat_gun"
    # the volt channels are kept as extra channels, in volts
    np.testing.assert_allclose(m.channels["Force (V)"], -m.F / 100, atol=2e-4)


def test_columns_are_guessed_and_reported(crank, capsys, tmp_path):
    run, _ = crank
    m = Measurement.from_file(run.path)
    assert m.metadata["columns"] == ("time=Timestamp, position=Displacement (mm), force=Force (N), "
                                     "temperature=Temperature (C)")
    assert "guessed" in m.metadata["columns_how"]
    assert set(m.channels) == {"temperature_C", "Force (V)", "Displacement (V)", "Temperature (V)"}
    # read without its conventions, the dyno's force (positive in compression) is said to look flipped
    assert "--force-positive compression" in m.metadata["warnings"]
    s = cli(["process", run.path, "--out", tmp_path / "o.csv", "--profile", "crank-dyno-example"], capsys)
    assert not any("looks positive in compression" in w for w in s["warnings"])
    assert s["columns"] == {"time": "Timestamp", "position": "Displacement (mm)", "force": "Force (N)",
                            "temperature": "Temperature (C)"}


def test_mapping_units_signs_and_zero(crank):
    run, _ = crank
    base = Measurement.from_file(run.path, profile=CRANK)
    # the volt column with its unit given in the mapping (10 mm per volt is not a unit: V read as if cm)
    m = Measurement.from_file(run.path, columns="time=Timestamp,position=Displacement (V):cm,force=Force (N)",
                              force_positive="compression", position_zero="min")
    np.testing.assert_allclose(m.x, base.x, atol=2e-6)        # the volt column holds 6 decimals: 1e-6 V = 1e-5 mm
    # extension-positive with the zero at the largest value: the same x (to the file's rounding)
    raw = Measurement.from_file(run.path, profile=CRANK, position_zero=0)    # the file's own zero
    assert raw.x.max() < -0.005                                 # nowhere near full extension
    # told that the position grows in extension, with full extension at its largest value: mirrored
    ext = Measurement.from_file(run.path, profile=CRANK, position_positive="extension", position_zero="max")
    assert ext.x.min() == 0.0
    np.testing.assert_allclose(ext.x, base.x.max() - base.x, atol=1e-12)
    z = Measurement.from_file(run.path, profile=CRANK, position_zero="first")
    assert z.x[0] == 0.0
    v = Measurement.from_file(run.path, profile=CRANK, position_zero="-44 mm")
    np.testing.assert_allclose(v.x, raw.x + 0.044, atol=1e-12)
    # rebound-positive (damperlab's own convention) keeps the file's sign
    r = Measurement.from_file(run.path, profile=CRANK, force_positive="rebound")
    np.testing.assert_allclose(r.F, -base.F)


def _frame(run):
    import pandas as pd
    return pd.read_csv(run.path)


@pytest.mark.parametrize("variant", ["semicolon-decimal-comma", "tab", "bom-crlf", "gzip", "preamble", "seconds",
                                     "excel", "mat", "hdf5", "parquet"])
def test_every_export_format_reads_the_same(variant, crank, tmp_path):
    import pandas as pd

    run, _ = crank
    base = Measurement.from_file(run.path, profile=CRANK)
    text = run.path.read_text()
    name = run.path.stem
    columns = None
    if variant == "semicolon-decimal-comma":
        p = tmp_path / f"{name}.csv"
        p.write_text(text.replace(",", ";").replace(".", ",").replace(",563811", ".563811")
                     if False else _to_decimal_comma(text))
    elif variant == "tab":
        p = tmp_path / f"{name}.txt"
        p.write_text(text.replace(",", "\t"))
    elif variant == "bom-crlf":
        p = tmp_path / f"{name}.csv"
        p.write_bytes(("\ufeff" + text.replace("\n", "\r\n")).encode("utf-8"))
    elif variant == "gzip":
        p = tmp_path / f"{name}.csv.gz"
        p.write_bytes(gzip.compress(text.encode()))
    elif variant == "preamble":
        p = tmp_path / f"{name}.csv"
        p.write_text("Crank dyno export v2.1\nOperator: A. Tester\nDamper: test unit 7\n\n" + text)
    elif variant == "seconds":
        df = _frame(run)
        t = (pd.to_datetime(df["Timestamp"], format="ISO8601") - pd.Timestamp("2025-11-14 20:09:00.563811"))
        df.insert(0, "Time [s]", t.dt.total_seconds().map(lambda s: f"{s:.6f}"))
        df = df.drop(columns="Timestamp")
        p = tmp_path / f"{name}.csv"
        df.to_csv(p, index=False)
        columns = "time=Time [s]"
    elif variant == "excel":
        # a time column in seconds (Excel holds date-times to the millisecond only)
        df = _frame(run)
        t = (pd.to_datetime(df["Timestamp"], format="ISO8601") - pd.Timestamp("2025-11-14 20:09:00.563811"))
        df.insert(0, "Time (s)", t.dt.total_seconds())
        df = df.drop(columns="Timestamp")
        columns = "time=Time (s)"
        p = tmp_path / f"{name}.xlsx"
        with pd.ExcelWriter(p, engine="openpyxl") as xw:
            pd.DataFrame([["Test: crank run"], ["Operator: A. Tester"]]).to_excel(xw, header=False, index=False)
            df.to_excel(xw, index=False, startrow=3)
    elif variant == "mat":
        import scipy.io
        df = _frame(run)
        t = (pd.to_datetime(df["Timestamp"], format="ISO8601") - pd.Timestamp("2025-11-14 20:09:00.563811"))
        p = tmp_path / f"{name}.mat"
        scipy.io.savemat(p, {"t_s": t.dt.total_seconds().to_numpy(), "Displacement_mm": df["Displacement (mm)"].to_numpy(),
                             "Force_N": df["Force (N)"].to_numpy(), "Temperature_C": df["Temperature (C)"].to_numpy(),
                             "operator": "A. Tester"})
        columns = "time=t_s,position=Displacement_mm,force=Force_N,temperature=Temperature_C"
    elif variant == "hdf5":
        import h5py
        df = _frame(run)
        t = (pd.to_datetime(df["Timestamp"], format="ISO8601") - pd.Timestamp("2025-11-14 20:09:00.563811"))
        p = tmp_path / f"{name}.h5"
        with h5py.File(p, "w") as fh:
            fh.attrs["operator"] = "A. Tester"
            g = fh.create_group("run")
            for key, values, unit in (("time", t.dt.total_seconds().to_numpy(), "s"),
                                      ("displacement", df["Displacement (mm)"].to_numpy(), "mm"),
                                      ("force", df["Force (N)"].to_numpy(), "N"),
                                      ("temperature", df["Temperature (C)"].to_numpy(), "C")):
                g.create_dataset(key, data=values).attrs["unit"] = unit
        columns = ("time=run/time (s),position=run/displacement (mm),force=run/force (N),"
                   "temperature=run/temperature (C)")
    else:
        df = _frame(run)
        df["Timestamp"] = pd.to_datetime(df["Timestamp"], format="ISO8601")
        p = tmp_path / f"{name}.parquet"
        df.to_parquet(p, index=False)
    m = Measurement.from_file(p, profile=CRANK, columns=columns)
    # the same record: times to the microsecond, values exactly as written (the .mat and HDF5 hold the floats)
    np.testing.assert_allclose(m.t, base.t, atol=1e-6)
    np.testing.assert_allclose(m.x, base.x, atol=1e-12)
    np.testing.assert_allclose(m.F, base.F, atol=1e-9)
    np.testing.assert_allclose(m.temperature, base.temperature, atol=1e-9)
    assert m.metadata["p_gas0"] == base.metadata["p_gas0"]      # the file-name settings, whatever the format
    if variant in ("preamble", "excel"):
        assert m.metadata["Operator"] == "A. Tester"
    if variant in ("mat", "hdf5"):
        assert m.metadata["operator"] == "A. Tester"


def _to_decimal_comma(text: str) -> str:
    out = []
    for line in text.splitlines():
        out.append(";".join(c if i == 0 else c.replace(".", ",") for i, c in enumerate(line.split(","))))
    return "\n".join(out) + "\n"


def test_chunked_reading_matches_one_read(crank, monkeypatch):
    import damperlab.measurements.read_text as read_text
    run, _ = crank
    whole = Measurement.from_file(run.path, profile=CRANK)
    monkeypatch.setattr(read_text, "CHUNK_ROWS", 257)             # many chunks, the last one short
    parts = Measurement.from_file(run.path, profile=CRANK)
    for a, b in ((whole.t, parts.t), (whole.x, parts.x), (whole.F, parts.F), (whole.temperature, parts.temperature)):
        np.testing.assert_array_equal(a, b)


def test_damperlabs_own_files_still_read(tmp_path, baseline):
    from damperlab.excitation import Sine
    from damperlab.measurements import synthesize
    m = synthesize(baseline, Sine(2.0, 0.02, cycles=2), seed=3)
    p = m.to_csv(tmp_path / "own.csv")
    back = Measurement.from_file(p, profile=load_profile("damperlab"))
    np.testing.assert_allclose(back.F, m.F, rtol=1e-8)
    assert back.metadata["synthetic"] is True and back.metadata["n_c"] == 0


# ---- phase-grid averaging ---------------------------------------------------------------------------------

def test_averaged_crank_cycle_closes_and_keeps_within_the_record(crank):
    run, _ = crank
    m = Measurement.from_file(run.path, profile=CRANK)
    p = process_measurement(m, average=True)
    a = p.average
    assert a.method == "phase grid" and a.interpolated
    # a period is a non-integer, varying number of samples (motor ripple): reported, and as the truth's
    truth_periods = np.diff(run.bdc)
    used = a.table.used
    assert a.table.period[used].std(ddof=1) == pytest.approx(truth_periods[-used.sum():].std(ddof=1), rel=0.2)
    np.testing.assert_allclose(a.table.start, run.bdc[:a.table.n], atol=1e-3)   # BDCs within a third of a sample
    s = p.summary()
    assert s["period_variation_rel"] > 0.002 and s["F_reb_peak_std_N"] > 0
    # it closes: the seam step is no larger than the steps next to it (the fixed-period cut of a 284.9-sample
    # period made a 20 N jump there), and the position returns to its start
    assert s["closure_N"] < 3 * NOISE_N                 # the seam step lies within (or 3 sigma of) its neighbours'
    seam = abs(a.F[0] - a.F[-1])
    assert seam <= 1.5 * max(abs(a.F[1] - a.F[0]), abs(a.F[-1] - a.F[-2])) + 3 * NOISE_N
    assert abs(a.x[0] - a.x[-1]) < 1e-5
    # no velocity beyond the record's (the issue: a -0.63 m/s spike against a 0.12 m/s peak)
    assert np.max(np.abs(a.v)) <= np.max(np.abs(p.record.v))
    # the peak velocity of the averaged cycle is the crank's: r omega times the slider-crank factor
    peak_truth = np.mean([np.max(run.v[(run.t >= b0) & (run.t < b1)]) for b0, b1 in zip(run.bdc[1:-1], run.bdc[2:])])
    assert np.max(a.v) == pytest.approx(peak_truth, rel=0.01)
    assert peak_speed_factor() == pytest.approx(1.0078, abs=2e-4)   # 1 + (r/L)^2 / 8 and higher terms
    # the averaged force against the truth's own average over the same cycles (noise 3 N / sqrt(N), filter)
    tr = average_cycles(run.t, run.x, run.F, method="phase")
    assert np.sqrt(np.mean((a.F - np.interp(a.t, tr.t, tr.F)) ** 2)) < 15.0


def test_startup_cycles_are_left_out_and_said_why(tmp_path):
    slow = generate(tmp_path, damper=DYNO_DAMPER, speed_inps=5.0, cycles=12, spin_up_s=6.0, seed=4)   # the motor takes seconds to spin up
    m = Measurement.from_file(slow.path, profile=CRANK)
    a = process_measurement(m, average=True).average
    assert a.left_out and all("peak force" in why and "beyond the noise" in why for why in a.left_out)
    k = len(a.left_out)
    assert not a.table.used[:k].any() and a.table.used[k:].all()
    # the left-out cycles are the slow ones: their rebound peaks fall short of the steady ones
    assert np.all(a.table.F_reb_peak[:k] < np.median(a.table.F_reb_peak[k:]))


def test_pvp_peak_velocity_from_the_averaged_cycle_of_a_slider_crank(crank, capsys, tmp_path):
    run, _ = crank
    s = cli(["pvp", run.path, "--profile", "crank-dyno-example", "--out", tmp_path / "p.csv"], capsys)
    v = [pt["v_peak_mps"] for pt in s["points"] if pt["direction"] == "compression"]
    # not 2 pi f A (a sine's): the slider crank's peak is 0.8 % above it
    f = s["points"][0]["freq_hz"]
    assert v[0] == pytest.approx(2 * math.pi * f * 0.019 * peak_speed_factor(), rel=0.01)


# ---- temperature ------------------------------------------------------------------------------------------

def test_cycles_out_and_force_against_temperature(crank, capsys, tmp_path):
    run, hot = crank
    s = cli(["process", hot.path, "--profile", "crank-dyno-example", "--out", tmp_path / "o.csv",
             "--cycles-out", tmp_path / "cyc.csv", "--temperature-plot", tmp_path / "ft.png"], capsys)
    import pandas as pd
    cyc = pd.read_csv(tmp_path / "cyc.csv")                   # a plain CSV: no comment= needed
    assert list(cyc.columns[:5]) == ["cycle", "temperature_C", "F_comp_peak_N", "F_reb_peak_N", "energy_J"]
    assert (tmp_path / "ft.png").stat().st_size > 20_000
    # each cycle against the truth between its BDCs: temperature, peaks (filtered: 2 %), energy (6.20)
    for _, row in cyc.iterrows():
        k = int(row["cycle"])
        b0, b1 = hot.bdc[k - 1], hot.bdc[k]
        sel = (hot.t >= b0) & (hot.t < b1)
        assert row["temperature_C"] == pytest.approx(hot.temperature_C[sel].mean(), abs=0.05)
        assert row["F_reb_peak_N"] == pytest.approx(hot.F[sel].max(), rel=0.02)
        assert row["F_comp_peak_N"] == pytest.approx(hot.F[sel].min(), rel=0.02)
        e_truth = -np.trapezoid(np.r_[hot.F[sel], hot.F[sel][0]], np.r_[hot.x[sel], hot.x[sel][0]])
        assert row["energy_J"] == pytest.approx(e_truth, rel=0.02)
    assert cyc["temperature_C"].iloc[-1] > cyc["temperature_C"].iloc[0] + 1.0       # the heat gun warms it
    assert s["temperature_slopes"]["dF_comp_peak_dT_N_per_C"] is not None


# ---- conventions and gas force ------------------------------------------------------------------------------

def test_dyno_convention_and_gas_compensation(crank, capsys, tmp_path):
    run, _ = crank
    base = cli(["characterise", run.path, "--profile", "crank-dyno-example"], capsys)["runs"][0]
    dyno = cli(["characterise", run.path, "--profile", "crank-dyno-example", "--convention", "dyno",
                "--plot", tmp_path / "cvp.png"], capsys)["runs"][0]
    assert base["F_at_peak_compression_N"] < 0 < dyno["F_at_peak_compression_N"]
    assert dyno["F_at_peak_compression_N"] == pytest.approx(-base["F_at_peak_compression_N"])
    assert dyno["energy_per_cycle_J"] == pytest.approx(base["energy_per_cycle_J"])    # W does not change sign
    cli(["process", run.path, "--profile", "crank-dyno-example", "--cycles", 8, "--out", tmp_path / "t.csv"], capsys)
    cli(["process", run.path, "--profile", "crank-dyno-example", "--cycles", 8, "--out", tmp_path / "d.csv",
         "--convention", "dyno"], capsys)
    thesis, dyn = Measurement.from_csv(tmp_path / "t.csv"), Measurement.from_csv(tmp_path / "d.csv")
    np.testing.assert_allclose(dyn.F, thesis.F)            # the sidecar says 'force_positive: compression': read back
    assert json.loads((tmp_path / "d.csv.json").read_text())["force_positive"] == "compression"
    import pandas as pd
    assert list(pd.read_csv(tmp_path / "d.csv").columns) == list(pd.read_csv(tmp_path / "t.csv").columns)
    dyn = Measurement.from_csv(tmp_path / "d.csv", force_positive="rebound")     # the column as written
    np.testing.assert_allclose(dyn.F, -thesis.F)
    # dyno: F and v both positive in compression, so the CVP's peaks lie in the first and third quadrants
    v = np.gradient(thesis.x)
    assert np.mean(np.sign(dyn.F[np.abs(v) > 0.8 * np.abs(v).max()]) == np.sign(v[np.abs(v) > 0.8 * np.abs(v).max()])) == 1.0
    # the gas force: the mean force at the two reversals, as the same estimator gives on the noise-free truth
    gas = cli(["characterise", run.path, "--profile", "crank-dyno-example", "--gas-compensate"], capsys)["runs"][0]
    # the noise-free truth through the same filter and averaging: what is left is the load-cell noise, 3 N
    # on the force interpolated at each reversal, averaged over the 10 steady cycles and filtered (1 N)
    tr = process_measurement(Measurement(run.t, run.x, run.F), cutoff=gas["cutoff_hz"], average=True).average
    assert gas["gas_force_N"] == pytest.approx(static_gas_force(tr.x, tr.F), abs=3.0)
    assert gas["gas_force_N"] < 0          # it pushes the rod out: the model's sign
    assert gas["F_at_peak_compression_N"] == pytest.approx(base["F_at_peak_compression_N"] - gas["gas_force_N"],
                                                           abs=1e-6)
    given = cli(["pvp", run.path, "--profile", "crank-dyno-example", "--gas-force", "-150 N", "--out",
                 tmp_path / "g.csv"], capsys)
    plain = cli(["pvp", run.path, "--profile", "crank-dyno-example", "--out", tmp_path / "n.csv"], capsys)
    assert given["gas_force_N"] == {str(run.path): -150.0}
    for a, b in zip(given["points"], plain["points"]):
        assert a["F_N"] == pytest.approx(b["F_N"] + 150.0)


# ---- folders of runs ----------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("dyno_folder")
    runs = generate_folder(d / "runs", damper=DYNO_DAMPER, speeds_inps=(2.0, 5.0, 8.0), lsc_settings=(0, 20), cycles=6,
                           setting_keys={"lsc": "n_c"})
    (d / "my-dyno.toml").write_text(MY_DYNO)
    return d, runs


def test_pvp_of_a_folder_grouped_by_setting(folder, capsys):
    d, runs = folder
    s = cli(["pvp", d / "runs", "--profile", d / "my-dyno.toml", "--group-by", "lsc", "--out", d / "pvp.csv",
             "--plot", d / "pvp.png", "--damper", "tfx-baseline-thesis"], capsys)
    assert s["group_by"] == ["lsc"] and [g["settings"] for g in s["groups"]] == [{"lsc": 0}, {"lsc": 20}]
    assert all(len(g["runs"]) == 3 for g in s["groups"])
    assert (d / "pvp.png").stat().st_size > 20_000
    import pandas as pd
    table = pd.read_csv(d / "pvp.csv")
    assert list(table.columns) == ["lsc", "source", "v_peak_mps", "F_N", "direction", "freq_hz"]
    # the model at each group's own n_c (from the file names) lies on the measured PVP (a sine there, a
    # slider crank here: 5 %), and the open bleed (n_c = 20) lowers the rebound force
    assert [m["settings_from_files"]["n_c"] for m in s["model"]] == [0, 20]
    meas = table[table.source == "measured"]
    model = table[table.source != "measured"]
    for (lsc, direction), grp in meas.groupby(["lsc", "direction"]):
        mod = model[(model.lsc == lsc) & (model.direction == direction)].sort_values("v_peak_mps")
        top = grp.sort_values("v_peak_mps").iloc[-1]
        assert np.interp(top.v_peak_mps, mod.v_peak_mps, mod.F_N) == pytest.approx(top.F_N, rel=0.05)
    reb = meas[meas.direction == "rebound"].groupby("lsc").F_N.max()
    assert reb[20] < 0.6 * reb[0]


def test_characterise_a_folder(folder, capsys):
    d, runs = folder
    s = cli(["characterise", d / "runs", "--profile", d / "my-dyno.toml", "--out", d / "ch.csv"], capsys)
    assert len(s["runs"]) == 6
    by_name = {r.path.name: r for r in runs}
    for r in s["runs"]:
        truth = by_name[r["input"].split("/")[-1]]
        assert r["v_peak_compression_mps"] == pytest.approx(truth.speed_inps * 0.0254, rel=0.03)
        assert r["temperature_mean_C"] > 20.0 and r["energy_per_cycle_J"] > 0
        assert r["settings"]["lsc"] == truth.lsc and r["settings"]["n_c"] == truth.lsc
    import pandas as pd
    table = pd.read_csv(d / "ch.csv")
    assert {"temperature_mean_C", "lsc", "n_c", "p_gas0", "v_peak_rebound_mps"} <= set(table.columns)


# ---- per-file settings --------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def bleed_run(tmp_path_factory, baseline):
    from damperlab.excitation import Sine
    from damperlab.measurements import synthesize
    d = tmp_path_factory.mktemp("settings")
    m = synthesize(baseline.replace(n_c=20), Sine(1.0, 0.03, cycles=2), seed=5)
    return m.to_csv(d / "n_c_20.csv")


def test_compare_uses_the_files_own_setting(bleed_run, capsys):
    s = cli(["compare", bleed_run, "--damper", "tfx-baseline-thesis"], capsys)     # the set says n_c = 0, the file 20
    assert s["settings_from_file"] == {"n_c": 20}
    assert s["e_nrms"] < 0.03
    s = cli(["compare", bleed_run, "--damper", "tfx-baseline-thesis", "--set", "n_c=0"], capsys)
    assert s["settings_from_file"] == {}
    said = [w for w in s["warnings"] if "n_c" in w]
    assert len(said) == 1 and str(bleed_run) in said[0] and "the file says n_c = 20" in said[0] \
        and "--set n_c=0 gives 0" in said[0]
    assert s["e_nrms"] > 0.1                                   # the explicit setting was used


def test_a_setting_without_a_key_is_reported_once(folder, capsys):
    d, runs = folder
    s = cli(["compare", *[r.path for r in runs[:3]], "--profile", "crank-dyno-example", "--damper", "tfx-baseline-thesis"],
            capsys)
    warnings = [w for r in s["runs"] for w in r["warnings"]]
    for key in ("n_lsc", "n_hsc", "n_lsr", "n_hsr"):
        assert sum(f"no key {key}" in w for w in warnings) == 1
    assert all(r["settings_from_file"] == {"p_gas0": pytest.approx(150 * 6894.757, rel=1e-6)} for r in s["runs"])


def test_fit_and_api_take_the_run_settings(baseline, bleed_run):
    from damperlab.measurements.settings import SettingsLog, params_for_run
    m = Measurement.from_csv(bleed_run)
    m = m.replace(metadata={**m.metadata, "p_gas0": "11 bar"})
    log = SettingsLog()
    from damperlab.errors import MeasurementWarning
    with pytest.warns(MeasurementWarning, match="the file says p_gas0"):
        p, applied = params_for_run(baseline, m, {"p_gas0": "12 bar"}, log)
    assert applied == {"n_c": 20} and p.n_c == 20
    assert "the file says p_gas0 = 1.1e+06" in log.warnings[0]
    p, applied = params_for_run(baseline, m, {}, log)
    assert p.p_gas0 == pytest.approx(11e5) and "the run's own setting" in p.sources["p_gas0"]


# ---- bad input: one line, naming the file and the line or column -------------------------------------------

def _bad(tmp_path, crank, kind):
    run, _ = crank
    lines = run.path.read_text().splitlines()
    p = tmp_path / run.path.name
    extra = []
    if kind == "unknown column":
        extra = ["--columns", "time=Timestamp,position=Stroke (mm),force=Force (N)"]
        message = r"--columns names column 'Stroke \(mm\)' for the position, but the file has no such column"
    elif kind == "text column":
        lines = [lines[0] + ",Label"] + [ln + ",run-a" for ln in lines[1:]]
        extra = ["--columns", "force=Label"]
        message = r"line 2 \(data row 1\): column 'Label' \(the force\) holds text such as 'run-a'"
    elif kind == "time goes back":
        lines[100], lines[101] = lines[101], lines[100]
        message = r"line 102 \(data row 101\): time .* is not after the previous .*; time must strictly increase"
    elif kind == "duplicated stamp":
        lines[50] = lines[49].split(",")[0] + "," + lines[50].split(",", 1)[1]
        message = r"line 51 \(data row 50\): time .* not after .* \(a duplicated stamp\)"
    elif kind == "all NaN":
        lines = [ln.split(",") for ln in lines]
        lines = [",".join(r[:2] + ([""] if i else [r[2]]) + r[3:]) for i, r in enumerate(lines)]
        message = r"column 'Force \(N\)' \(the force\) holds no numbers: all \d+ values are empty or NaN"
    p.write_text("\n".join(lines) + "\n")
    return p, extra, message


@pytest.mark.parametrize("kind", ["unknown column", "text column", "time goes back", "duplicated stamp", "all NaN"])
def test_bad_files_give_one_line(kind, crank, capsys, tmp_path):
    p, extra, message = _bad(tmp_path, crank, kind)
    err = cli(["process", p, "--profile", "crank-dyno-example", "--out", tmp_path / "o.csv", *extra], capsys,
              code=2).err
    assert err.count("\n") == 1 and "Traceback" not in err and str(p) in err
    assert re.search(message, err), err
    assert not (tmp_path / "o.csv").exists()


def test_pattern_that_does_not_match_warns_and_reads(crank, capsys, tmp_path):
    run, _ = crank
    p = tmp_path / "monday_run.csv"
    p.write_text(run.path.read_text())
    s = cli(["process", p, "--profile", "crank-dyno-example", "--out", tmp_path / "o.csv"], capsys)
    said = [w for w in s["warnings"] if "does not match the pattern" in w]
    assert len(said) == 1 and str(p) in said[0]
    assert parse_filename(CRANK, p)[0] == {}


@pytest.mark.parametrize("bad, message", [
    ("--columns=speed=Force (N)", "'speed' is not a quantity; choose from time, position, force, temperature"),
    ("--profile=nonesuch", "no such file and no bundled profile; bundled: generic, damperlab, crank-dyno-example"),
    ("--position-zero=middle", "--position-zero 'middle' must be min, max, first or the position"),
])
def test_bad_options_give_one_line(bad, message, crank, capsys, tmp_path):
    run, _ = crank
    err = cli(["process", run.path, "--out", tmp_path / "o.csv", bad], capsys, code=2).err
    assert message in err and err.count("\n") == 1


# ---- large inputs (issue 17, section 6) -------------------------------------------------------------------

def test_a_file_beyond_the_limit_is_refused_with_the_limit_named(crank, tmp_path):
    import pandas as pd
    run, _ = crank
    with pytest.raises(DamperlabError, match=r"3,5\d\d data rows, more than the reader's limit of 1,000 rows"):
        load_measurement(run.path, max_rows=1000)
    df = _frame(run)
    df.to_parquet(tmp_path / "r.parquet", index=False)
    with pytest.raises(DamperlabError, match=r"more than the reader's limit of 1,000 rows"):
        load_measurement(tmp_path / "r.parquet", max_rows=1000)


def test_long_record_processed_in_bounded_memory(monkeypatch):
    """2.5 million samples (above the block size, so the block-wise paths run): the processing needs less than
    twice the record's arrays on top of them, so reading and processing stay below 3x (benchmarks/large_record.py
    measures the 10-million-row file: see the README)."""
    import tracemalloc
    import damperlab.measurements.averaging as averaging
    import damperlab.measurements.cycle_table as cycle_table
    import damperlab.measurements.cycles as cycles
    import damperlab.measurements.filtering as filtering
    import importlib
    residual_module = importlib.import_module("damperlab.measurements.residual")   # (damperlab.measurements.residual is a function)
    n, fs, f0, A = 2_500_000, 10_000.0, 2.0, 0.019
    # the working blocks in the proportion they have to a 10-million-row record (a quarter of it here)
    monkeypatch.setattr(filtering, "BLOCK", filtering.BLOCK // 4)
    for module in (averaging, cycles, cycle_table):             # the cycle finding, the table and the averaging
        monkeypatch.setattr(module, "BLOCK", module.BLOCK // 4)
    monkeypatch.setattr(residual_module, "MAX_ANALYSIS_SAMPLES", residual_module.MAX_ANALYSIS_SAMPLES // 4)
    tracemalloc.start()
    try:
        t = np.arange(n) / fs
        x = A * (1 - np.cos(2 * np.pi * f0 * t))
        F = np.where(np.sin(2 * np.pi * f0 * t) > 0, -1500.0, -4500.0) * A * 2 * np.pi * f0 * np.sin(2 * np.pi * f0 * t)
        F += np.random.default_rng(0).normal(0.0, 8.0, n)
        for a in (t, x, F):
            a.setflags(write=False)
        tracemalloc.reset_peak()
        start = tracemalloc.get_traced_memory()[0]
        m = Measurement(t, x, F, {}, None)
        p = process_measurement(m, average=True)
        s = p.summary()
        peak = tracemalloc.get_traced_memory()[1] - start
    finally:
        tracemalloc.stop()
    arrays = 3 * 8 * n
    assert peak < 2.0 * arrays, f"{peak / arrays:.2f}x the arrays"
    assert s["n_avg"] >= 490 and all(v is not None for v in s.values())
    assert all(math.isfinite(v) for v in s.values() if isinstance(v, float))


def test_synth_crank_dyno_command(capsys, tmp_path):
    s = cli(["synth-crank-dyno", tmp_path / "runs", "--speeds", "3,6", "--lsc", "0,20", "--lsc-key", "n_c",
             "--cycles", 4], capsys)
    names = sorted(p.name for p in (tmp_path / "runs").glob("*.csv"))
    assert names == ["t1_10_10_0_10_s3_n4_150psi.csv", "t2_10_10_0_10_s6_n4_150psi.csv",
                     "t3_10_10_20_10_s3_n4_150psi.csv", "t4_10_10_20_10_s6_n4_150psi.csv"]
    assert [r["model_settings"]["n_c"] for r in s["runs"]] == [0, 0, 20, 20]
    # the export has no room for metadata: a sidecar says the run is synthetic, and the reader takes it
    m = Measurement.from_file(tmp_path / "runs" / names[0], profile=CRANK)
    assert m.synthetic and "crank-dyno generator" in m.metadata["generator"]
    err = cli(["synth-crank-dyno", tmp_path / "x", "--speeds", "3,fast"], capsys, code=2).err
    assert "--speeds '3,fast': 'fast' is not a number" in err and err.count("\n") == 1


def test_to_frame_and_fit_validation_with_the_runs_own_gas_charge(baseline, tmp_path):
    from damperlab.excitation import Sine
    from damperlab.fit.campaign import Run
    from damperlab.fit.pipeline import validate
    from damperlab.measurements import synthesize
    m = synthesize(baseline.replace(p_gas0=14e5), Sine(1.0, 0.03, cycles=2), seed=6)
    frame = Measurement.from_csv(m.to_csv(tmp_path / "gas14.csv")).to_frame()
    assert list(frame.columns[:3]) == ["t_s", "x_m", "F_N"] and frame.attrs["synthetic"] is True
    own = m.replace(metadata={**m.metadata, "p_gas0": "14 bar"})
    plain = validate(baseline, [Run("a", "validation", 0, "sine 1 Hz", m)])[0]
    with_gas = validate(baseline, [Run("b", "validation", 0, "sine 1 Hz", own)])[0]
    # the 4 bar more gas is 4e5 Pa on the rod (2 cm2): 80 N off, unless the run's own charge is used (what is
    # left then is the comparison's floor on this short run: noise and the start from rest, about 11 N)
    assert plain.e_rms > 50.0 and with_gas.e_rms < 0.3 * plain.e_rms
