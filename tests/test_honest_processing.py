"""Issue 27, section 4: processing that does what it detects.

- A record whose force looks positive in compression, read with no convention stated, is refused by every command
  that processes it, naming the options that state it; stated, it is processed with the right sign (finding 5).
- Every complete cycle after the start-up one is averaged by default, and a record counts the same cycles with
  and without its sidecar (finding 6).
- ``compare`` takes the two-cycle validation sines that ``synth-campaign`` writes, and a refusal's count never
  reads as the number it asks for (finding 8).
"""
from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from _badinput import assert_refused, cli
from _measurements_data import linear_damper_measurement

from damperlab.errors import DamperlabError
from damperlab.measurements import Measurement
from damperlab.measurements.averaging import average_cycles
from damperlab.measurements.sanity import MIN_CYCLES, check_cycles

COMMANDS = ("process", "pvp", "characterise", "compare")


def _argv(command: str, path, tmp_path, *extra) -> list:
    out = {"process": ["--out", tmp_path / "o.csv"], "pvp": ["--out", tmp_path / "p.csv"],
           "characterise": ["--out", tmp_path / "c.csv"], "compare": ["--damper", "tfx-baseline"]}[command]
    return [command, path, *out, *extra]


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    """A thesis-convention record of 6 cycles and the same record with its force column flipped, as a dyno that
    writes compression positive would give it (its sidecar, like the good one's, says nothing of the sign)."""
    d = tmp_path_factory.mktemp("honest_processing")
    m = linear_damper_measurement(2.0, cycles=6, seed=3)
    good = m.to_csv(d / "good.csv")
    flipped = m.replace(F=-m.F).to_csv(d / "flipped.csv")
    return good, flipped


@pytest.mark.parametrize("command", COMMANDS)
def test_a_force_that_looks_flipped_is_refused_until_its_convention_is_stated(command, records, tmp_path):
    good, flipped = records
    code, out, err = cli(*_argv(command, flipped, tmp_path))
    assert_refused(code, err, str(flipped), "positive in compression", "--force-positive compression",
                   "--position-positive extension")
    assert out == "" and not list(tmp_path.iterdir())                    # nothing written
    # stated, the record is read in the model's sign and gives the good record's result
    code, out, err = cli(*_argv(command, flipped, tmp_path, "--force-positive", "compression"))
    assert code == 0, err
    code_g, out_g, err_g = cli(*_argv(command, good, tmp_path))
    assert code_g == 0, err_g
    s, s_good = json.loads(out), json.loads(out_g)
    key = {"process": "F_comp_peak_mean_N", "pvp": "points", "characterise": "runs", "compare": "e_nrms"}[command]
    # the same numbers: the stated flip is exact (a sign), nothing else differs; only the file's name does
    assert _unnamed(s[key]) == _unnamed(s_good[key])


def _unnamed(v):
    if isinstance(v, list):
        return [_unnamed(r) for r in v]
    return {k: r for k, r in v.items() if k != "input"} if isinstance(v, dict) else v


def test_a_stated_convention_that_the_record_contradicts_is_kept_and_warned(records, tmp_path):
    _, flipped = records
    code, out, err = cli("process", flipped, "--out", tmp_path / "o.csv", "--force-positive", "rebound")
    assert code == 0, err
    assert f"warning: {flipped}: the force while compressing" in err and "sign convention stated" in err
    s = json.loads(out)
    # read as stated (the statement wins), and the summary says what looks wrong with it
    assert any("sign convention stated" in w for w in s["warnings"]) and (tmp_path / "o.csv").is_file()


def test_the_api_reads_a_flipped_record_and_says_so(records):
    _, flipped = records
    m = Measurement.from_csv(flipped)
    assert "--force-positive compression" in m.metadata["warnings"]


def test_process_averages_every_cycle_after_the_start_up_one_by_default(records, tmp_path):
    good, _ = records
    code, out, err = cli("process", good, "--out", tmp_path / "o.csv")
    assert code == 0, err
    s = json.loads(out)
    assert s["averaged"] is True and s["n_avg"] == 5                    # 6 complete cycles, the first left out
    assert s["startup_cycles_left_out"] == ["cycle 1: the start-up transient (the first of three or more)"]
    rows = np.loadtxt(tmp_path / "o.csv", delimiter=",", skiprows=1)
    assert rows.shape[0] == s["samples_per_cycle"] == 1000             # one cycle: 2 kHz / 2 Hz
    # the filtered record is still there when asked for, and says it is not averaged
    code, out, err = cli("process", good, "--out", tmp_path / "f.csv", "--no-average")
    assert code == 0, err
    s = json.loads(out)
    assert s["averaged"] is False and "n_avg" not in s
    assert np.loadtxt(tmp_path / "f.csv", delimiter=",", skiprows=1).shape[0] == 6 * 1000 + 1


def test_a_record_that_is_not_periodic_is_filtered_and_says_why(tmp_path):
    t = np.arange(4000) / 2000.0
    x = 0.02 * np.clip(t - 0.5, 0.0, 1.0)                                # one ramp: no cycle to average
    path = Measurement(t, x, -3000.0 * np.gradient(x, t)).to_csv(tmp_path / "ramp.csv")
    code, out, err = cli("process", path, "--out", tmp_path / "o.csv")
    assert code == 0, err
    s = json.loads(out)
    assert s["averaged"] is False and "filtered record is written" in s["not_averaged"]


def test_a_record_counts_the_same_cycles_with_and_without_its_sidecar(tmp_path):
    """The issue's case: 30 whole cycles from BDC to BDC, refused for --cycles 30 without the sidecar."""
    m = linear_damper_measurement(2.0, cycles=30, seed=5)
    with_side = m.to_csv(tmp_path / "run.csv")
    bare = shutil.copy(with_side, tmp_path / "bare.csv")                # the same table, no freq_hz beside it
    for extra, n_avg in ((["--cycles", "30"], 30), ([], 29)):
        got = []
        for path in (with_side, bare):
            code, out, err = cli("process", path, "--out", tmp_path / "o.csv", *extra)
            assert code == 0, err
            got.append(json.loads(out))
        assert [s["n_avg"] for s in got] == [n_avg, n_avg], extra
        assert got[0]["freq_source"] != got[1]["freq_source"]          # the two ways of finding the cycles
    assert got[0]["startup_cycles_left_out"] == got[1]["startup_cycles_left_out"]


@pytest.mark.parametrize("start", [0.0, 0.1, 0.37, 0.5, 0.83])
@pytest.mark.parametrize("end", [0.0, 0.25, 0.6])
def test_both_cycle_finders_count_the_same_complete_cycles(start, end):
    """Records that start and end anywhere in a cycle (fractions of a period past BDC): the cycles found from the
    given frequency and from the position's extremes are the same in number and in time. A start 0.0 is a record
    that starts at BDC; end 0.0 one that ends there."""
    fs, f, A = 2000.0, 2.0, 0.039
    n = round((8 + end - start) * fs / f)                             # whole samples from the start
    t = (round(start * fs / f) + np.arange(n + 1)) / fs
    rng = np.random.default_rng(11)
    x = A * (1 - np.cos(2 * np.pi * f * t)) + rng.normal(0.0, 2e-5, t.size)
    F = -3000.0 * A * 2 * np.pi * f * np.sin(2 * np.pi * f * t) + rng.normal(0.0, 8.0, t.size)
    fixed = average_cycles(t, x, F, freq=f)
    phase = average_cycles(t, x, F)
    assert fixed.table.n == phase.table.n
    assert fixed.n_avg == phase.n_avg
    # the cycles start at the same BDCs: 0.5 sample, within the refined BDCs' noise (measured 0.1 sample)
    np.testing.assert_allclose(phase.table.start, fixed.table.start, atol=0.5 / fs)


def test_compare_takes_the_validation_runs_of_synth_campaign(tmp_path):
    code, _, err = cli("synth-campaign", "--damper", "tfx-baseline", "--out", tmp_path / "camp")
    assert code == 0, err
    runs = sorted((tmp_path / "camp").glob("validation_*.csv"))
    assert len(runs) == 13                       # the standard campaign's held-out sines, two cycles each
    code, out, err = cli("compare", *runs, "--damper", "tfx-baseline")
    assert code == 0, err
    s = json.loads(out)
    assert len(s["runs"]) == 13
    assert {r["freq_hz"] for r in s["runs"]} >= {3.0, 6.0}   # the 3 and 6 Hz sines the issue saw refused
    # the model against its own synthetic runs: only the 8 N load-cell noise and the filters part them
    # (measured 0.1 to 0.7 %); 2 % would be a model that differs from its own output
    assert max(r["e_nrms"] for r in s["runs"]) < 0.02


def test_a_record_of_two_whole_cycles_holds_two_cycles():
    fs, f = 2000.0, 3.0
    n = int(np.ceil(2 * fs / f))                  # 1334 samples: the last is in the second cycle
    check_cycles("run.csv", f, n / fs, "compare")
    with pytest.raises(DamperlabError) as err:
        check_cycles("run.csv", f, (n - 1) / fs, "compare")      # a sample short of the second cycle's end
    shown = str(err.value).split("holds ")[1].split(" cycle")[0]
    assert float(shown) < MIN_CYCLES, str(err.value)              # never 'holds 2 ... needs at least 2'


def test_the_static_gas_force_is_read_at_the_reversals_not_at_a_noisy_extreme_sample():
    """The averaged cycle's force turns fastest at a reversal; the sample where the noisy position happens to be
    extreme lies a few samples off it. (With the start-up cycle now left out by default, the crank test's gas
    force moved 17 N when the TDC sample moved by one.)"""
    from damperlab.measurements.conventions import static_gas_force

    m, A, w, gas, c = 285, 0.019, 2 * np.pi, -190.0, 3000.0       # one 1 Hz cycle of a crank dyno at 285 Hz
    phase = (np.arange(m) + 0.5) / m                                # the reversals fall between samples
    v = A * w * np.sin(2 * np.pi * phase)
    errors = []
    for seed in range(20):
        # 20 um of LVDT noise averaged over 10 cycles
        x = A * (1 - np.cos(2 * np.pi * phase)) + np.random.default_rng(seed).normal(0.0, 2e-5 / np.sqrt(10), m)
        errors.append(static_gas_force(x, gas - c * v) - gas)
    # 3 N: a reversal placed within a third of a sample (the parabola over +-5 % of the cycle) moves the
    # force by c * A * w * 2 pi / m / 3 = 2.6 N at most
    assert max(np.abs(errors)) < 3.0, np.round(errors, 1)
