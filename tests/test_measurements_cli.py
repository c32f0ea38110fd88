"""CLI smoke tests of process, pvp, compare and characterise on small synthetic files (numbers checked)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from _measurements_data import AMPLITUDE, C_LINEAR, linear_damper_measurement
from damperlab.analysis import LookupTable
from damperlab.cli import main
from damperlab.excitation import Sine
from damperlab.measurements import Measurement, lowpass, synthesize
from damperlab.measurements.acquisition import DEFAULT_FORCE_NOISE_N
from damperlab.solve import simulate


@pytest.fixture(scope="module")
def files(tmp_path_factory, baseline):
    d = tmp_path_factory.mktemp("rig_cli")
    # 6.4 kN at 2 Hz full stroke: inside the rig's 10 kN load cell (the thesis variant reached 13.9 kN, warned)
    base = synthesize(baseline, Sine(2.0, baseline.x_max / 2, cycles=4), seed=7).to_csv(d / "base_2hz.csv")
    lin = [linear_damper_measurement(f, cycles=4, seed=i).to_csv(d / f"lin_{f:g}hz.csv")
           for i, f in enumerate((0.5, 1.0, 2.0))]
    return d, base, lin


def run(argv, capsys):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out)


def test_process(files, capsys, tmp_path):
    d, base, _ = files
    s = run(["process", base, "--out", tmp_path / "filt.csv", "--no-average"], capsys)
    for key in ("cutoff_hz", "order", "noise_rms_N", "distortion_rms_N"):
        assert key in s
    assert s["synthetic"] is True and s["order"] == 2 and s["averaged"] is False and "n_avg" not in s
    # the synthetic rig's white load-cell noise, estimated within 10 % (the residual test's rule)
    assert s["noise_rms_N"] == pytest.approx(DEFAULT_FORCE_NOISE_N, rel=0.10)
    assert 20.0 < s["cutoff_hz"] < 400.0
    filt = Measurement.from_csv(tmp_path / "filt.csv")
    assert filt.t.size == 4001 and filt.metadata["synthetic"] is True
    # averaged: 3 cycles (the first is the start-up transient), one cycle of 1000 samples written
    s = run(["process", base, "--cycles", 3, "--cutoff", 220, "--order", 3, "--out", tmp_path / "cyc.csv",
             "--report", tmp_path / "rep"], capsys)
    assert s["cutoff_hz"] == 220.0 and s["order"] == 3 and s["n_avg"] == 3
    assert s["expected_reduction_dB"] == pytest.approx(10 * math.log10(3))
    header, *body = [line for line in (tmp_path / "cyc.csv").read_text().splitlines() if not line.startswith("#")]
    cyc = np.array([[float(c) for c in line.split(",")] for line in body])
    assert header == "t_s,x_m,v_mps,F_N" and cyc.shape == (1000, 4)
    # RMS velocity of the averaged cycle: 2 pi f A / sqrt 2 (0.5 %: the LVDT noise through the derivative
    # adds about 0.002 m/s RMS in quadrature; the largest sample would be biased up by ~1 %)
    assert np.sqrt(np.mean(cyc[:, 2] ** 2)) == pytest.approx(2 * math.pi * 2.0 * AMPLITUDE / math.sqrt(2), rel=5e-3)
    assert (tmp_path / "rep" / "index.html").exists() and (tmp_path / "rep" / "process_residual.png").exists()


def test_pvp_from_runs_and_model(files, capsys, tmp_path, baseline):
    d, _, lin = files
    s = run(["pvp", *lin, "--out", tmp_path / "pvp.csv", "--plot", tmp_path / "pvp.png", "--lut",
             tmp_path / "lut.csv", "--position-cutoff", 50], capsys)
    rows = (tmp_path / "pvp.csv").read_text().splitlines()
    assert "v_peak_mps,F_N,direction,freq_hz" in rows
    assert len(s["points"]) == 6 and (tmp_path / "pvp.png").stat().st_size > 10_000
    for p in s["points"]:
        # 2e-3: the API test's bound (LVDT noise through the derivative of 3 averaged cycles, < 0.1 % seen)
        assert p["v_peak_mps"] == pytest.approx(2 * math.pi * p["freq_hz"] * AMPLITUDE, rel=2e-3)
        assert abs(p["F_N"]) / p["v_peak_mps"] == pytest.approx(C_LINEAR, rel=5e-3)   # see the API test
        assert (p["F_N"] < 0) == (p["direction"] == "compression")
    lut = LookupTable.from_csv(tmp_path / "lut.csv")
    assert lut.force(0.2) == pytest.approx(-C_LINEAR * 0.2, rel=5e-3)      # linear between PVP points: c, 0.5 %
    # the model: its PVP points are the model's forces at the peak velocities of the last cycle
    s = run(["pvp", "--damper", "tfx-baseline", "--amplitude", "39 mm", "--freqs", "2", "--out",
             tmp_path / "pvpm.csv"], capsys)
    ref = simulate(baseline, Sine(2.0, 0.039, cycles=2)).last_cycle()
    comp = next(p for p in s["points"] if p["direction"] == "compression")
    k = int(np.argmax(ref.v))
    assert comp["v_peak_mps"] == pytest.approx(2 * math.pi * 2.0 * 0.039, rel=1e-4)
    assert comp["F_N"] == pytest.approx(ref.F[k], rel=5e-3)     # 5e-3: the model's F changes within a sample


def test_compare(files, capsys, tmp_path):
    d, base, _ = files
    s = run(["compare", base, "--damper", "tfx-baseline", "--plot", tmp_path / "c.png",
             "--enrms-plot", tmp_path / "e.png"], capsys)
    # the synthetic record is the model plus sensor noise: only noise separates them
    assert s["e_nrms"] < 0.005 and s["e_rms_N"] < 40.0
    # (5.7): E_RMS over the range of the measured force, filtered as the command does (220 Hz, order 2);
    # re-derived here from the file (1e-6: both read the same 9-digit CSV; measured agreement 1e-9)
    m = Measurement.from_csv(base)
    F_f = lowpass(m.F, m.sample_rate, 220.0, 2)
    assert s["e_rms_N"] / s["e_nrms"] == pytest.approx(F_f.max() - F_f.min(), rel=1e-6)
    # a different damper setting is seen: the bleed open gives a much larger error
    s2 = run(["compare", base, "--damper", "tfx-baseline", "--set", "n_c=30"], capsys)
    assert s2["e_nrms"] > 10 * s["e_nrms"]


def test_characterise(files, capsys, tmp_path):
    d, _, lin = files
    s = run(["characterise", *lin, "--plot", tmp_path / "ch.png", "--out", tmp_path / "ch.csv"], capsys)
    assert len(s["runs"]) == 3 and (tmp_path / "ch.png").stat().st_size > 10_000
    for r in s["runs"]:
        w = 2 * math.pi * r["freq_hz"]
        # (6.20) and (6.21) on the averaged, filtered noisy cycle: 0.5 %
        assert r["energy_per_cycle_J"] == pytest.approx(math.pi * C_LINEAR * w * AMPLITUDE ** 2, rel=5e-3)
        assert r["d_s_nspm"] == pytest.approx(C_LINEAR, rel=5e-3)
    assert len((tmp_path / "ch.csv").read_text().splitlines()) == 4


@pytest.mark.parametrize("argv, message", [
    (["pvp", "--out", "x.csv"], "give measured runs (RUN.csv or FOLDER ...) or a model"),
    (["pvp", "RUN", "--amplitude", "20 mm", "--out", "x.csv"], "--amplitude is for the model alone"),
    (["pvp", "--damper", "tfx-baseline", "--freqs", "1,,2", "--out", "x.csv"], "an empty entry"),
    (["pvp", "--damper", "tfx-baseline", "--amplitude", "50 mm", "--out", "x.csv"], "must lie in (0, 39]"),
    (["process", "RUN", "--cutoff", "fast", "--out", "x.csv"], "--cutoff"),
    (["process", "RUN", "--order", "0", "--out", "x.csv"], "--order 0 must lie between 1 and 20"),
    (["process", "RUN", "--cycles", "9", "--out", "x.csv"], "9 cycles asked for, but the record holds 4"),
    (["characterise", "RUN", "--freq", "-2"], "--freq"),
    (["process", "RUN", "--freq", "3", "--cycles", "2", "--out", "x.csv"], "not periodic at 3 Hz (given)"),
    (["process", "RUN", "--freq", "2", "--no-average", "--out", "x.csv"], "--no-average writes the filtered record"),
])
def test_cli_errors(argv, message, files, capsys, tmp_path):
    d, base, _ = files
    argv = [str(base) if a == "RUN" else (str(tmp_path / a) if a == "x.csv" else a) for a in argv]
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err and err.count("\n") == 1
    if "cycles asked" in message or "not periodic" in message:
        assert f"error: {base}: " in err                          # processing errors name the file


def test_synthesize(capsys, tmp_path):
    s = run(["synthesize", "--damper", "tfx-baseline", "--sine", 2, "--cycles", 3, "--disturbance", 25,
             "--force-noise", 4, "--seed", 3, "--out", tmp_path / "syn.csv"], capsys)
    m = Measurement.from_csv(tmp_path / "syn.csv")
    assert m.synthetic and s["synthetic"] is True and m.metadata["disturbance"] == "25 N at 5 Hz"
    assert m.t.size == s["samples"] == 3001 and m.sample_rate == pytest.approx(2000.0)
    assert m.excitation_frequency() == 2.0
    # the record is the model plus the stated noise and disturbance: the same seed without them differs by
    # their RMS (sqrt(4^2 + 25^2 / 2) = 18.1 N; 5 %: 3000 samples of noise)
    clean = run(["synthesize", "--damper", "tfx-baseline", "--sine", 2, "--cycles", 3, "--force-noise", 0,
                 "--position-noise", 0, "--out", tmp_path / "clean.csv"], capsys)
    assert clean["disturbance"] == "none"
    c = Measurement.from_csv(tmp_path / "clean.csv")
    assert np.std(m.F - c.F) == pytest.approx(math.sqrt(4 ** 2 + 25 ** 2 / 2), rel=0.05)


def test_resampling_is_reported_by_every_command(files, capsys, tmp_path):
    """--resample must say so in pvp, characterise and compare too (it was reported by process only)."""
    d, base, lin = files
    uneven = []
    for src in (lin[1], base):
        lines = src.read_text().splitlines()
        k = next(i for i, line in enumerate(lines) if line.startswith("t_s")) + 500
        dst = tmp_path / f"uneven_{src.name}"
        dst.write_text("\n".join(lines[:k] + lines[k + 1:]) + "\n")          # one sample missing
        side = src.with_name(src.name + ".json")
        if side.is_file():                                  # the metadata travel in the sidecar
            dst.with_name(dst.name + ".json").write_text(side.read_text())
        uneven.append(dst)
    s = run(["pvp", uneven[0], "--resample", "--out", tmp_path / "p.csv"], capsys)
    assert any(w.startswith(f"{uneven[0]}: resampled: linearly interpolated") for w in s["warnings"])
    # a synthetic run is not called measured (the label was "PVP of 1 measured run(s)")
    assert s["label"] == "PVP of 1 synthetic run(s)"
    # a plain table for pandas; the label travels in its sidecar
    assert (tmp_path / "p.csv").read_text().startswith("v_peak_mps,F_N,direction,freq_hz\n")
    assert json.loads((tmp_path / "p.csv.json").read_text())["label"] == "PVP of 1 synthetic run(s)"
    # resampling a linear damper's sine at 2 kHz changes nothing measurable: F / v = c within 0.5 % as above
    for p in s["points"]:
        assert abs(p["F_N"]) / p["v_peak_mps"] == pytest.approx(C_LINEAR, rel=5e-3)
    s = run(["characterise", uneven[0], "--resample"], capsys)
    assert any(w.startswith("resampled: ") for w in s["runs"][0]["warnings"])
    s = run(["compare", uneven[1], "--resample", "--damper", "tfx-baseline"], capsys)
    assert any(w.startswith("resampled: ") for w in s["warnings"])
    assert s["e_nrms"] < 0.005                                 # as in test_compare: sensor noise only


def test_unwritable_figure_paths_give_one_line(files, capsys, tmp_path):
    """A figure path that cannot be written is one line and exit 2 (pvp --plot gave a traceback)."""
    d, base, lin = files
    for argv in (["pvp", lin[0], "--out", tmp_path / "p.csv", "--plot", f"{lin[0]}/p.png"],
                 ["characterise", lin[0], "--plot", f"{lin[0]}/p.png"],
                 ["compare", base, "--damper", "tfx-baseline", "--enrms-plot", f"{base}/e.png"],
                 ["pvp", lin[0], "--out", tmp_path / "q.csv", "--plot", tmp_path / "p.xyz"]):
        code = main([str(a) for a in argv])
        err = capsys.readouterr().err
        # a format it cannot write is refused naming the option (issue 27); a path that cannot be written, the figure
        named = "error: --plot " if str(argv[-1]).endswith(".xyz") else "error: figure "
        assert code == 2 and named in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "q.csv").exists()               # an unknown format is refused before any work
    # folders of a figure path are made, as for the other commands' figures
    run(["pvp", lin[0], "--out", tmp_path / "p.csv", "--plot", tmp_path / "new" / "p.png"], capsys)
    assert (tmp_path / "new" / "p.png").stat().st_size > 10_000


def test_compare_takes_a_non_periodic_record(capsys, tmp_path, baseline):
    """compare drives the model with any measured trajectory; only the E_NRMS-frequency figure needs a period."""
    from damperlab.excitation import Trajectory
    t = np.arange(0.0, 2.0, 1e-3)
    x = 0.039 + 0.02 * np.sin(2 * np.pi * (1.0 * t + 0.75 * t ** 2))     # a chirp from 1 to 4 Hz
    path = synthesize(baseline, Trajectory(t, x), seed=3).to_csv(tmp_path / "chirp.csv")   # inside the load cell
    s = run(["compare", path, "--damper", "tfx-baseline"], capsys)
    assert "freq_hz" not in s and s["freq_source"] == "none: the position is not periodic"
    # the record is the model plus sensor noise: E_NRMS at the noise floor as for the sines (< 0.5 %)
    assert s["e_nrms"] < 0.005
    code = main(["compare", str(path), "--damper", "tfx-baseline", "--enrms-plot", str(tmp_path / "e.png")])
    err = capsys.readouterr().err
    assert code == 2 and "position is not periodic" in err and err.count("\n") == 1
