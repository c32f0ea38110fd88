"""Issue 27, sections 2 and 4 together: `process --out` writes one averaged cycle, and every command that reads runs
takes it as what it is (one periodic cycle at a known frequency, averaged over N cycles, filtered), not as a record
to average again or to refuse for holding a single cycle. A hand-made single cycle, which nothing marks as averaged,
cannot be told from a truncated record and keeps its refusal."""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from _badinput import assert_refused, cli

from damperlab.measurements.filtering import filter_record, lowpass

#: the synthetic run: 4 Hz, 9 cycles at 2 kHz, the default sensor noise (8 N load cell, 20 um LVDT); the default
#: processing leaves the start-up cycle out and averages the other 8
CYCLES, FREQ, FS, POSITION_NOISE_M = 9, 4.0, 2000.0, 2e-5
N_AVG = CYCLES - 1


def ok(*argv) -> str:
    code, out, err = cli(*argv)
    assert code == 0, f"damperlab {' '.join(map(str, argv))}: exit {code}: {err}"
    return out


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    d = tmp_path_factory.mktemp("chain")
    ok("synthesize", "--damper", "tfx-baseline", "--sine", f"{FREQ:g}", "--cycles", str(CYCLES), "--seed", "3",
       "--out", d / "run.csv")
    summary = json.loads(ok("process", d / "run.csv", "--out", d / "cycle.csv"))
    return d, summary


def _tolerances(summary: dict) -> tuple[float, float]:
    """(force, velocity) standard errors of a point of the averaged cycle.

    Force: the noise RMS left in the averaged cycle, which the process summary measures from the alternating
    average of the cycles (3.2): the single-cycle noise over sqrt(N_avg). Velocity: the central difference of the
    position (dx / 2 dt) turns white LVDT noise of RMS s into at most s sqrt(2) / (2 dt), the low-pass only
    lowers it, and the average divides it by sqrt(N_avg). Reading the averaged cycle back may not move a
    point by more than the uncertainty the average itself carries.
    """
    assert summary["n_avg"] == N_AVG
    dF = summary["noise_averaged_rms_N"]
    dv = POSITION_NOISE_M * math.sqrt(2.0) / (2.0 / FS) / math.sqrt(N_AVG)
    assert 0.0 < dF < summary["noise_single_cycle_rms_N"]
    return dF, dv


def test_process_says_in_its_sidecar_what_it_wrote(chain):
    d, summary = chain
    side = json.loads((d / "cycle.csv.json").read_text())
    assert side["averaged_cycles"] == N_AVG and side["freq_hz"] == pytest.approx(FREQ)
    assert side["cutoff_hz"] == pytest.approx(summary["cutoff_hz"]) and side["order"] == summary["order"]
    # one period of samples, without its repeated end point
    assert len(pd.read_csv(d / "cycle.csv")) == round(FS / FREQ)


def test_characterise_gives_the_same_point_on_the_averaged_cycle(chain):
    d, summary = chain
    dF, dv = _tolerances(summary)
    a = json.loads(ok("characterise", d / "run.csv"))["runs"][0]
    b = json.loads(ok("characterise", d / "cycle.csv"))["runs"][0]
    assert a["n_avg"] == b["n_avg"] == N_AVG and b["freq_hz"] == pytest.approx(FREQ)
    for side in ("compression", "rebound"):
        assert abs(b[f"F_at_peak_{side}_N"] - a[f"F_at_peak_{side}_N"]) <= dF
        assert abs(b[f"v_peak_{side}_mps"] - a[f"v_peak_{side}_mps"]) <= dv
    # the energy per cycle (6.20) integrates the same loop: its error is the force's over the stroke, 2 * 2 A * dF
    assert abs(b["energy_per_cycle_J"] - a["energy_per_cycle_J"]) <= 4.0 * a["amplitude_m"] * dF
    assert b["settings"] == a["settings"]          # the run's settings travel with its cycle


def test_pvp_gives_the_same_points_on_the_averaged_cycle(chain, tmp_path):
    d, summary = chain
    dF, dv = _tolerances(summary)
    # pvp filters a record at the thesis' 220 Hz by default; the cycle keeps the filter process gave it (said in
    # its sidecar, and in pvp's cutoff_hz), not filtered twice: the record at that cut-off gives the same points
    fc = summary["cutoff_hz"]
    a = json.loads(ok("pvp", d / "run.csv", "--cutoff", f"{fc!r}", "--out", tmp_path / "a.csv"))
    b = json.loads(ok("pvp", d / "cycle.csv", "--out", tmp_path / "b.csv"))
    assert a["n_avg"] == b["n_avg"] == [N_AVG] and b["cutoff_hz"] == [pytest.approx(fc)]
    for pa, pb in zip(a["points"], b["points"], strict=True):
        assert pa["direction"] == pb["direction"]
        assert abs(pb["F_N"] - pa["F_N"]) <= dF
        assert abs(pb["v_peak_mps"] - pa["v_peak_mps"]) <= dv


def test_process_takes_its_own_cycle_as_it_is(chain, tmp_path):
    """Processed again, the cycle is neither averaged again nor filtered a second time: the same cycle comes out."""
    d, summary = chain
    dF, _ = _tolerances(summary)
    again = json.loads(ok("process", d / "cycle.csv", "--out", tmp_path / "again.csv"))
    assert again["averaged_before"] == N_AVG and again["n_avg"] == 1
    assert json.loads((tmp_path / "again.csv.json").read_text())["averaged_cycles"] == N_AVG
    first, second = pd.read_csv(d / "cycle.csv"), pd.read_csv(tmp_path / "again.csv")
    assert len(first) == len(second)
    assert np.max(np.abs(second["F_N"] - first["F_N"])) <= dF
    code, _, err = cli("process", d / "cycle.csv", "--cycles", "3", "--out", tmp_path / "x.csv")
    assert_refused(code, err, "one cycle averaged over 8 cycles", "number of cycles")


def test_compare_runs_the_model_to_its_steady_state_over_the_cycle(chain):
    """compare drives the model with the cycle repeated (it starts at rest) and compares the last, steady one."""
    d, summary = chain
    c = json.loads(ok("compare", d / "cycle.csv", "--damper", "tfx-baseline"))
    assert c["samples"] == round(FS / FREQ) and c["freq_hz"] == pytest.approx(FREQ)
    assert not any("steady state" in w for w in c["warnings"])
    r = json.loads(ok("compare", d / "run.csv", "--damper", "tfx-baseline", "--cutoff", f"{summary['cutoff_hz']}"))
    # the synthetic run is the model plus noise: on the record the error holds the noise of one cycle, on the
    # averaged cycle that noise over sqrt(N_avg); what is left is the same filtering of the same model (E_RMS^2 =
    # systematic^2 + noise^2, so the cycle's E_RMS lies between the record's less its noise and the record's)
    noise = summary["noise_single_cycle_rms_N"]
    assert math.sqrt(max(r["e_rms_N"] ** 2 - noise ** 2, 0.0)) - noise / math.sqrt(N_AVG) <= c["e_rms_N"]
    assert c["e_rms_N"] <= r["e_rms_N"]


def test_simulate_runs_the_cycle_to_its_steady_state(chain, tmp_path):
    d, _ = chain
    ok("simulate", "--damper", "tfx-baseline", "--trajectory", d / "cycle.csv", "--out", tmp_path / "sim.csv")
    sim = pd.read_csv(tmp_path / "sim.csv")
    assert sim["t_s"].iloc[-1] == pytest.approx(3.0 / FREQ)       # the start-up cycle and two steady ones
    code, _, err = cli("simulate", "--damper", "tfx-baseline", "--trajectory", d / "cycle.csv", "--cycles", "1.5")
    assert_refused(code, err, "cycles 1.5", "whole number")
    code, _, err = cli("simulate", "--damper", "tfx-baseline", "--trajectory", d / "run.csv", "--cycles", "2")
    assert_refused(code, err, "not one averaged cycle", "averaged_cycles")


def test_a_hand_made_single_cycle_is_refused_as_before(chain, tmp_path):
    """The same numbers without damperlab's sidecar: nothing says they are an averaged cycle, and one cycle of a
    record cannot be told from a truncated one."""
    d, _ = chain
    bare = tmp_path / "one.csv"
    pd.read_csv(d / "cycle.csv")[["t_s", "x_m", "F_N"]].to_csv(bare, index=False)
    code, _, err = cli("characterise", bare)
    assert_refused(code, err, "crosses mid-stroke upwards 1 time(s)", "at least two cycles")
    # process keeps the filtered record of a record it cannot average, says why, and marks nothing as averaged
    summary = json.loads(ok("process", bare, "--out", tmp_path / "p.csv"))
    assert summary["averaged"] is False and "crosses mid-stroke upwards 1 time(s)" in summary["not_averaged"]
    assert "averaged_cycles" not in json.loads((tmp_path / "p.csv.json").read_text())
    code, _, err = cli("pvp", bare, "--out", tmp_path / "pv.csv")
    assert_refused(code, err, "crosses mid-stroke upwards 1 time(s)")
    code, _, err = cli("compare", bare, "--damper", "tfx-baseline")
    assert_refused(code, err, "turns back", "no freq_hz")


def test_a_marked_cycle_that_is_not_one_period_is_refused(chain, tmp_path):
    d, _ = chain
    bad = tmp_path / "cycle.csv"
    bad.write_bytes((d / "cycle.csv").read_bytes())
    side = json.loads((d / "cycle.csv.json").read_text())
    side["freq_hz"] = 5.0
    (tmp_path / "cycle.csv.json").write_text(json.dumps(side))
    code, _, err = cli("characterise", bad)
    assert_refused(code, err, "averaged_cycles = 8", "5 Hz", "500 samples span 0.25 s")


@pytest.mark.parametrize("ext", ["xlsx", "mat", "parquet"])
def test_the_binary_formats_carry_the_mark_inside(chain, tmp_path, ext):
    """.xlsx, .mat and .parquet keep their metadata inside the file: the cycle is read back as one averaged cycle
    (every bit of the numbers: the point is the one of the CSV's cycle, to its 9 digits)."""
    d, summary = chain
    dF, dv = _tolerances(summary)
    ok("process", d / "run.csv", "--out", tmp_path / f"cycle.{ext}")
    a = json.loads(ok("characterise", d / "cycle.csv"))["runs"][0]
    b = json.loads(ok("characterise", tmp_path / f"cycle.{ext}"))["runs"][0]
    assert b["n_avg"] == N_AVG and b["freq_source"] == a["freq_source"]
    for side in ("compression", "rebound"):
        assert abs(b[f"F_at_peak_{side}_N"] - a[f"F_at_peak_{side}_N"]) <= dF
        assert abs(b[f"v_peak_{side}_mps"] - a[f"v_peak_{side}_mps"]) <= dv


def test_a_cycle_filtered_again_is_filtered_as_one_period():
    """A cut-off given for an averaged cycle filters it as one period: the same numbers as the middle of a long
    periodic record filtered at that cut-off, where the filter's padding would bend both ends of the cycle."""
    n, fs, fc = 500, 2000.0, 100.0
    t = np.arange(n) / fs
    w = 2.0 * np.pi * fs / n
    F = 1000.0 * np.cos(w * t) + 300.0 * np.sign(np.sin(w * t))           # a valve's step in every cycle
    x = 0.02 - 0.02 * np.cos(w * t)
    rec = filter_record(t, x, F, fc, 2, periodic=True)
    long = lowpass(np.tile(F, 9), fs, fc, 2)[4 * n:5 * n]
    # a 2nd-order Butterworth at 100 Hz forgets its start within e^(-0.707 * 2 pi * 100 Hz * 0.25 s) = e^-111 of a
    # cycle: the two agree to the rounding of the sums (1e-12 of 1.3 kN), and the padded filter does not
    np.testing.assert_allclose(rec.F, long, rtol=0, atol=1e-9)
    plain = filter_record(t, x, F, fc, 2).F
    assert np.max(np.abs(plain - long)) > 1.0
