"""Issue 25, section 4: LabVIEW TDMS and ASAM MDF4 runs, read by every command that reads a run.

The files are written by damperlab's own generators (damperlab.measurements.read_loggers: nptdms's TdmsWriter,
asammdf's MDF.append) from a synthetic run whose CSV is the known truth: group "Dyno", channels Displacement [mm],
Force [N], LabVIEW waveform channels (wf_increment) or a Time channel, an MDF group with its master time channel.
"""
from __future__ import annotations

import csv
import json
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from _badinput import assert_refused, cli

from damperlab.errors import DamperlabError
from damperlab.excitation import Sine
from damperlab.measurements import Measurement
from damperlab.measurements.synthetic import synthesize
from damperlab.measurements.write_loggers import copy_to_logger, write_logger_copy, write_mdf, write_tdms

COPIES = ("waveform.tdms", "timechannel.tdms", "run.mf4")


@pytest.fixture(scope="module")
def runs(tmp_path_factory, baseline):
    """One 2 Hz, 25 mm sine run of 3 cycles at 2 kHz as CSV (the truth) and as its three logger copies."""
    d = tmp_path_factory.mktemp("loggers")
    m = synthesize(baseline, Sine(2.0, 0.025, cycles=3), sample_rate=2000.0, seed=1)
    m.to_csv(d / "run.csv")
    write_logger_copy(m, d / "waveform.tdms")
    write_logger_copy(m, d / "timechannel.tdms", waveform=False)
    write_logger_copy(m, d / "run.mf4")
    return d, m


def _pvp(path: Path) -> list[list[str]]:
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


@pytest.mark.parametrize("name", COPIES)
def test_a_logger_copy_reads_as_the_run_and_gives_its_pvp(runs, name, tmp_path):
    d, m = runs
    csv_run = Measurement.from_file(d / "run.csv")
    copy = Measurement.from_file(d / name)
    # the CSV holds 10 significant digits of t and 9 of x, F (damperlab's table writer); the copies hold float64
    # (x in mm): the two agree to that rounding, 5e-10 relative
    np.testing.assert_allclose(copy.t, csv_run.t, rtol=1e-9, atol=0)
    np.testing.assert_allclose(copy.x, csv_run.x, rtol=1e-8, atol=1e-13)
    np.testing.assert_allclose(copy.F, csv_run.F, rtol=1e-8, atol=1e-9)
    assert copy.metadata["damper"] == m.metadata["damper"] and copy.metadata["synthetic"] is True
    outs = {}
    for src in ("run.csv", name):
        outs[src] = tmp_path / f"pvp_{Path(src).stem}.csv"
        code, _out, err = cli("pvp", d / src, "--out", outs[src])
        assert code == 0, err
    a, b = _pvp(outs["run.csv"]), _pvp(outs[name])
    assert a[0] == b[0] and len(a) == len(b) == 3          # header and two points (compression, rebound)
    for ra, rb in zip(a[1:], b[1:], strict=True):
        # measured: the same 7 printed digits for all three copies; 1e-6 leaves the CSV's input rounding room
        np.testing.assert_allclose([float(v) for v in rb[:2]], [float(v) for v in ra[:2]], rtol=1e-6)
        assert rb[2:] == ra[2:]


@pytest.mark.parametrize("command", ["process", "pvp", "characterise", "compare"])
@pytest.mark.parametrize("name", ["waveform.tdms", "run.mf4"])
def test_every_command_of_one_run_reads_tdms_and_mdf(runs, command, name, tmp_path):
    d, _ = runs
    extra = {"process": ["--out", tmp_path / "p.csv"], "pvp": ["--out", tmp_path / "pvp.csv"],
             "characterise": ["--out", tmp_path / "c.csv"], "compare": ["--damper", "tfx-baseline"]}[command]
    code, out, err = cli(command, d / name, *extra)
    assert code == 0, err
    assert "Force [N]" in out and "Displacement [mm]" in out         # the JSON summary names the channels read


def test_qa_reads_tdms_and_mdf(runs, tmp_path):
    d, _ = runs
    spec = tmp_path / "spec.toml"
    v = 2 * np.pi * 2.0 * 0.025                                      # the sine's peak speed
    code, _, err = cli("qa", "spec-from", "tfx-baseline", "--velocities", f"{v:.4f}", "--tol-rebound", "0.2",
                       "--tol-compression", "0.2", "--amplitude", "25 mm", "--out", spec)
    assert code == 0, err
    for serial, name in (("S001", "waveform.tdms"), ("S002", "run.mf4")):
        part = tmp_path / "parts" / serial
        part.mkdir(parents=True)
        (part / name).write_bytes((d / name).read_bytes())
    code, out, err = cli("qa", spec, tmp_path / "parts", "--out", tmp_path / "qa", "--no-pdf", "--json")
    assert code == 0, err
    doc = json.loads(out)
    # both parts judged from their runs (their verdicts are the spec's business, not the reader's), none refused
    assert doc["n_parts"] == 2 and doc["refused"] == [] and doc["not_judged"] == [], doc
    assert sorted(p["serial"] for p in doc["parts"]) == ["S001", "S002"]


def test_fit_reads_a_campaign_of_tdms_and_mdf_runs(tmp_path, thesis_baseline):
    """The quick synthetic campaign of `damperlab fit`, every run copied to TDMS or MDF4 (alternately), recovers the
    truth it was made of."""
    code, _, err = cli("synth-campaign", "--damper", "tfx-baseline-thesis", "--out", tmp_path / "csv", "--quick",
                       "--no-validation")
    assert code == 0, err
    src, dst = tmp_path / "csv", tmp_path / "loggers"
    dst.mkdir()
    toml = (src / "campaign.toml").read_text()
    for k, f in enumerate(sorted(src.glob("*.csv"))):
        ext = (".tdms", ".mf4")[k % 2]
        write_logger_copy(Measurement.from_file(f), dst / (f.stem + ext))
        toml = toml.replace(f'"{f.name}"', f'"{f.stem + ext}"')
    assert ".csv" not in toml
    (dst / "campaign.toml").write_text(toml)
    code, _, err = cli("fit", dst, "--damper", "tfx-baseline-thesis", "--out", tmp_path / "fitted.toml")
    assert code == 0, err
    got = tomllib.loads((tmp_path / "fitted.toml").read_text())["parameters"]
    for key in ("C1_v_c", "C2_v_c", "C1_v_r", "C2_v_r", "k_b_c", "C1_b_c"):
        # measured: within 0.7 % of the truth (C1_v_r; the others 0.02-0.3 %), the CSV campaign's fit the same to
        # 1e-9; 2 % covers the sensor noise of the quick campaign, not a misread run (a unit slip is 1000x)
        assert got[key]["value"] == pytest.approx(getattr(thesis_baseline, key), rel=0.02), key


def test_identify_reads_a_folder_of_tdms_runs_with_the_csv_profile(tmp_path):
    """A crank dyno's CSV folder and its TDMS copy (Force (V)/Force (N) -> channel Force in N), read with the same
    profile (glob changed): the profile's columns are found by name and unit, its time by the waveform."""
    from damperlab.fit.identify_synth import write_folder

    sf = write_folder(tmp_path / "csv", "monotube-emulsion", speeds_inps=(6.0, 10.0), held_out_speeds=(), cycles=2,
                     seed=7)
    dst = tmp_path / "tdms"
    dst.mkdir()
    for f in sorted(Path(sf.folder).glob("*.csv")):
        copy_to_logger(f, dst / (f.stem + ".tdms"))
    prof = dst / "profile.toml"
    prof.write_text(Path(sf.profile).read_text().replace('"*.csv"', '"*.tdms"'))
    code, out, err = cli("identify", dst, "--type", "monotube-emulsion", "--profile", prof, "--set", "D_c=46 mm",
                         "--out", tmp_path / "id.toml", "--workers", "1", "--starts", "1", "--max-nfev", "5")
    # 5 evaluations leave the fit unconverged, so its verdict may fail (exit 4, every output still written): what is
    # tested is that the four TDMS runs were read and identified from, with the profile's settings
    assert code in (0, 4), err
    got = tomllib.loads((tmp_path / "id.toml").read_text())
    runs = got["meta"]["identified_from"]["runs"]
    assert len(runs) == 4 and all(r.endswith(".tdms") for r in runs), runs


# ---- bad input: one line naming the file and the channel ----------------------------------------------------------

def _sine(n=400, rate=1000.0):
    t = np.arange(n) / rate
    return t, 20.0 * np.sin(2 * np.pi * 5.0 * t), -500.0 * np.cos(2 * np.pi * 5.0 * t)


def test_a_tdms_without_a_force_channel(tmp_path):
    t, x, _ = _sine()
    f = write_tdms(tmp_path / "noforce.tdms", t, {"Displacement": (x, "mm"), "Pressure": (x, "bar")})
    for command in ("process", "pvp"):
        code, out, err = cli(command, f, "--out", tmp_path / "o.csv")
        assert_refused(code, err, str(f), "no force channel", "Displacement [mm]", "Pressure [bar]")
        assert out == "" and not (tmp_path / "o.csv").exists()


def test_an_mdf_at_several_rates_is_refused_unless_resampled(tmp_path):
    t, x, F = _sine()
    ts = np.arange(0, 0.4, 0.1)
    f = write_mdf(tmp_path / "rates.mf4", {"Dyno": (t, {"Displacement": (x, "mm"), "Force": (F, "N")}),
                                            "Slow": (ts, {"Temperature": (20 + ts, "degC")})})
    code, _, err = cli("process", f, "--out", tmp_path / "o.csv")
    assert_refused(code, err, str(f), "several rates", "1000 Hz", "10 Hz", "Slow/Temperature [degC]", "--resample")
    m = Measurement.from_file(f, resample=True)
    assert m.t.size == t.size and "Slow/Temperature [degC] (10 Hz)" in m.metadata["resampled"]
    np.testing.assert_allclose(m.channels["temperature_C"], np.interp(t, ts, 20 + ts))   # linear, exact
    np.testing.assert_allclose(m.F, F)


@pytest.mark.parametrize("case", ["empty", "truncated", "garbage"])
@pytest.mark.parametrize("suffix", [".tdms", ".mf4"])
def test_corrupt_and_empty_logger_files(tmp_path, case, suffix):
    t, x, F = _sine()
    good = tmp_path / f"good{suffix}"
    if suffix == ".tdms":
        write_tdms(good, t, {"Displacement": (x, "mm"), "Force": (F, "N")})
    else:
        write_mdf(good, {"Dyno": (t, {"Displacement": (x, "mm"), "Force": (F, "N")})})
    data = good.read_bytes()
    bad = tmp_path / f"{case}{suffix}"
    bad.write_bytes({"empty": b"", "truncated": data[: len(data) // 2], "garbage": b"not a logger file\n" * 20}[case])
    code, _, err = cli("pvp", bad, "--out", tmp_path / "o.csv")
    assert_refused(code, err, str(bad))
    assert {"empty": "empty", "truncated": "damaged", "garbage": "is not a"}[case] in err, err


def test_a_truncated_tdms_channel_or_unknown_format(tmp_path):
    unknown = tmp_path / "run.bin"
    unknown.write_bytes(bytes(range(256)) * 4)
    code, _, err = cli("pvp", unknown, "--out", tmp_path / "o.csv")
    assert_refused(code, err, str(unknown), "unknown format", ".bin", ".tdms", ".mf4")
    # a TDMS file under another name is known by its lead-in
    t, x, F = _sine()
    renamed = tmp_path / "run.log"
    write_tdms(tmp_path / "r.tdms", t, {"Displacement": (x, "mm"), "Force": (F, "N")})
    renamed.write_bytes((tmp_path / "r.tdms").read_bytes())
    assert Measurement.from_file(renamed).t.size == t.size


def test_a_tdms_channel_without_a_time_base(tmp_path):
    from nptdms import ChannelObject, GroupObject, TdmsWriter
    f = tmp_path / "notime.tdms"
    with TdmsWriter(str(f)) as w:
        w.write_segment([GroupObject("Dyno"), ChannelObject("Dyno", "Force", np.ones(50), {"unit_string": "N"})])
    with pytest.raises(DamperlabError, match=r"notime\.tdms: channel Dyno/Force has no time base"):
        Measurement.from_file(f)
    t, x, F = _sine()                                   # a time channel in ms: converted once
    f = tmp_path / "ms.tdms"
    with TdmsWriter(str(f)) as w:
        w.write_segment([GroupObject("Dyno"), ChannelObject("Dyno", "Time", t * 1e3, {"unit_string": "ms"}),
                         ChannelObject("Dyno", "Displacement", x, {"unit_string": "mm"}),
                         ChannelObject("Dyno", "Force", F, {"unit_string": "N"})])
    np.testing.assert_allclose(Measurement.from_file(f).t, t, rtol=1e-12)


@pytest.mark.parametrize("module,suffix", [("nptdms", ".tdms"), ("asammdf", ".mf4")])
def test_a_missing_package_names_the_extra(runs, monkeypatch, module, suffix, tmp_path):
    d, _ = runs
    monkeypatch.setitem(sys.modules, module, None)            # import of it raises ImportError
    f = d / ("waveform.tdms" if suffix == ".tdms" else "run.mf4")
    code, _, err = cli("pvp", f, "--out", tmp_path / "o.csv")
    assert_refused(code, err, str(f), module, "pip install 'damperlab[io]'")


def test_channels_by_name_and_unit_and_the_group(tmp_path):
    """Two force channels: refused as two, chosen by the bare channel name (its unit from the file); two groups:
    refused, chosen with --group."""
    t, x, F = _sine()
    f = tmp_path / "two.tdms"
    from nptdms import ChannelObject, GroupObject, TdmsWriter
    wf = {"wf_increment": float(t[1]), "wf_start_offset": 0.0}
    with TdmsWriter(str(f)) as w:
        w.write_segment([GroupObject("Dyno"),
                         ChannelObject("Dyno", "Displacement", x, {"unit_string": "mm", **wf}),
                         ChannelObject("Dyno", "Force", F, {"unit_string": "N", **wf}),
                         ChannelObject("Dyno", "Load", F / 1e3 * 2, {"unit_string": "kN", **wf}),
                         GroupObject("Slow"), ChannelObject("Slow", "Temperature", 20 + x[:10], {"unit_string": "degC"})])
    with pytest.raises(DamperlabError, match=r"two\.tdms: the TDMS file holds several groups of channels \(Dyno, "
                                             r"Slow\); choose one with --group"):
        Measurement.from_file(f)
    with pytest.raises(DamperlabError, match=r"two columns give the force \('Force \[N\]' and 'Load \[kN\]'\)"):
        Measurement.from_file(f, group="Dyno")
    m = Measurement.from_file(f, group="Dyno", columns="force=Load")          # the name alone; kN from the file
    np.testing.assert_allclose(m.F, 2 * F)
    np.testing.assert_allclose(m.x, x * 1e-3)
    code, out, err = cli("process", f, "--group", "Dyno", "--columns", "force=Force (N)", "--out", tmp_path / "p.csv")
    assert code == 0 and '"force": "Force [N]"' in out, err


@pytest.mark.parametrize("name", ["waveform.tdms", "run.mf4"])
def test_the_readers_limit_of_rows(runs, name):
    d, m = runs
    with pytest.raises(DamperlabError, match=rf"{name}: {m.t.size:,} samples in channel .*more than the reader's "
                                             r"limit of 1,000 rows"):
        Measurement.from_file(d / name, max_rows=1000)
