"""Campaigns: manifest and folder forms, roles, and the errors that name the run."""
from __future__ import annotations

import json

import numpy as np
import pytest

from damperlab.errors import DamperlabError, MeasurementWarning
from damperlab.fit.campaign import check_position, load_campaign, write_manifest
from damperlab.fit.synth import RunSpec, synthesize_run, write_campaign
from damperlab.measurements import Measurement
from damperlab.measurements.tables import write_table


def _small(baseline, tmp_path, specs=None):
    specs = specs or [RunSpec("valve", 0, "triangle", v, 0.012) for v in (0.03, 0.06, 0.1, 0.15)] + \
        [RunSpec("bleed", n, "triangle", v, 0.012) for n in (10, 30) for v in (0.05, 0.12)] + \
        [RunSpec("validation", 20, "sine", 1.0, 0.02)]
    return write_campaign(baseline, tmp_path, specs, seed=5)


def _edit_sidecar(path, **changes):
    """Change (or, with None, remove) metadata keys in a run's JSON sidecar."""
    meta = json.loads(path.read_text())
    for k, v in changes.items():
        if v is None:
            meta.pop(k, None)
        else:
            meta[k] = v
    path.write_text(json.dumps(meta))


def test_manifest_and_folder_agree(baseline, tmp_path):
    manifest = _small(baseline, tmp_path)
    c = load_campaign(tmp_path)                         # the folder holds campaign.toml
    assert [len(c.by_role(r)) for r in ("valve", "bleed", "validation")] == [4, 4, 1]
    c.check_stages()
    manifest.unlink()                                   # without a manifest: roles from the files' metadata
    c2 = load_campaign(tmp_path)
    assert sorted((r.name, r.role, r.n_c) for r in c2.runs) == sorted((r.name, r.role, r.n_c) for r in c.runs)
    assert c.by_role("bleed")[0].measurement.metadata["synthetic"] is True
    # a file's own role (in its metadata sidecar) holds a triangle out of the fit (and an unknown one is refused,
    # naming the run)
    f = tmp_path / "valve_nc00_v0.030.csv.json"
    _edit_sidecar(f, role="validation")
    assert sorted(r.name for r in load_campaign(tmp_path).by_role("validation")) == ["validation_nc20_f1Hz",
                                                                                     "valve_nc00_v0.030"]
    _edit_sidecar(f, role="spare")
    with pytest.raises(DamperlabError, match="run valve_nc00_v0.030 has role 'spare'; choose one of valve, bleed"):
        load_campaign(tmp_path)
    _edit_sidecar(f, role="valve")
    # an old file with '# key: value' lines (the format before the sidecar) is read the same way
    from damperlab.measurements.measurement import Measurement
    from damperlab.measurements.tables import write_table
    old = Measurement.from_csv(tmp_path / "valve_nc00_v0.030.csv")
    (tmp_path / "valve_nc00_v0.030.csv.json").unlink()
    write_table(tmp_path / "valve_nc00_v0.030.csv", {"t_s": old.t, "x_m": old.x, "F_N": old.F},
                {**old.metadata, "role": "validation"}, plain=False)
    assert (tmp_path / "valve_nc00_v0.030.csv").read_text().startswith("# written by damperlab")
    assert "valve_nc00_v0.030" in [r.name for r in load_campaign(tmp_path).by_role("validation")]
    write_table(tmp_path / "valve_nc00_v0.030.csv", {"t_s": old.t, "x_m": old.x, "F_N": old.F}, old.metadata)
    # the runs say which damper they measured: fitting them as another one is warned about, naming the runs
    assert c2.damper_warnings(baseline.name) == []
    (w,) = c2.damper_warnings("tfx-modified")
    assert w.startswith(f"campaign {c2.name}: 9 of 9 runs name damper tfx-baseline (runs bleed_nc10_v0.050, ") and \
        w.endswith("but the fit uses tfx-modified; its geometry, stacks and gas charge must be those of the measured damper")


def test_missing_stage_is_named(baseline, tmp_path):
    _small(baseline, tmp_path, [RunSpec("valve", 0, "triangle", v, 0.012) for v in (0.03, 0.06, 0.1, 0.15)])
    with pytest.raises(DamperlabError, match=r"0 run\(s\) for stage 2 \(bleed open.*at least 4 \(at several speeds and needle settings\)$"):
        load_campaign(tmp_path).check_stages()
    # bleed runs without a role whose excitation does not say 'triangle' become validation runs: the error says
    # how roles are found
    for f in tmp_path.glob("*.csv"):
        f.unlink()
    (tmp_path / "campaign.toml").unlink()
    _small(baseline, tmp_path).unlink()
    for f in tmp_path.glob("bleed_*.csv.json"):
        meta = json.loads(f.read_text())
        _edit_sidecar(f, excitation=meta["excitation"].replace("triangle", "constant velocity"), role=None)
    with pytest.raises(DamperlabError, match=r"0 run\(s\) for stage 2 .*; 5 run\(s\) count as held-out validation "
                                             r"runs: a run without a role is a stage-2 run only when its excitation "
                                             r"starts with 'triangle' \(and n_c > 0\), otherwise give it "
                                             r"role = \"bleed\" in campaign.toml"):
        load_campaign(tmp_path).check_stages()


def test_one_speed_is_not_enough(baseline, tmp_path):
    specs = [RunSpec("valve", 0, "triangle", 0.1, 0.012)] * 4 + \
        [RunSpec("bleed", n, "triangle", 0.1, 0.012) for n in (10, 20, 30, 40)]
    entries = []
    for i, s in enumerate(specs):
        m = synthesize_run(baseline, s, seed=i)
        m.to_csv(tmp_path / f"r{i}.csv")
        entries.append({"file": f"r{i}.csv", "role": s.role, "n_c": s.n_c, "excitation": m.metadata["excitation"]})
    write_manifest(tmp_path / "campaign.toml", "x", baseline.name, entries)
    with pytest.raises(DamperlabError, match="stage-1 runs cover 1 stroke speed"):
        load_campaign(tmp_path).check_stages()


def test_needle_disagreement_names_the_run(baseline, tmp_path):
    _small(baseline, tmp_path)
    text = (tmp_path / "campaign.toml").read_text().replace("n_c = 10", "n_c = 12", 1)
    (tmp_path / "campaign.toml").write_text(text)
    with pytest.raises(DamperlabError, match=r"run bleed_nc10_v0.050: the manifest says n_c = 12 but .* says n_c = 10"):
        load_campaign(tmp_path)


def test_missing_file_and_unknown_role(baseline, tmp_path):
    _small(baseline, tmp_path)
    (tmp_path / "valve_nc00_v0.030.csv").unlink()
    with pytest.raises(DamperlabError, match="valve_nc00_v0.030.csv', which does not exist"):
        load_campaign(tmp_path)
    m = synthesize_run(baseline, RunSpec("valve", 0, "triangle", 0.03, 0.012))
    m.to_csv(tmp_path / "valve_nc00_v0.030.csv")
    text = (tmp_path / "campaign.toml").read_text().replace('role = "validation"', 'role = "check"')
    (tmp_path / "campaign.toml").write_text(text)
    with pytest.raises(DamperlabError, match="has role 'check'; choose one of valve, bleed, validation"):
        load_campaign(tmp_path)


def _write(tmp_path, name, t, x, F, meta):
    Measurement(t, x, F, meta).to_csv(tmp_path / f"{name}.csv")


def test_saturated_and_clipped_force_are_refused(tmp_path):
    t = np.arange(2000) / 2000.0
    x = 0.039 + 0.02 * np.sin(2 * np.pi * t)
    F = 11e3 * np.sin(2 * np.pi * t)
    _write(tmp_path, "sat", t, x, F, {"n_c": 0, "excitation": "triangle 0.1 m/s"})
    with pytest.raises(DamperlabError, match=r"run sat: the force reaches 11.00 kN, the load cell's range"):
        load_campaign(tmp_path)
    (tmp_path / "sat.csv").unlink()
    F = np.clip(4e3 * np.sin(2 * np.pi * t), -3e3, 3e3)     # an acquisition that clipped at +-3 kN
    _write(tmp_path, "clip", t, x, F, {"n_c": 0, "excitation": "triangle 0.1 m/s"})
    with pytest.raises(DamperlabError, match="run clip: the force stays at exactly 3000 N for .* consecutive"):
        load_campaign(tmp_path)
    (tmp_path / "clip.csv").unlink()
    # a run's own load-cell range (metadata load_cell_range_N) replaces the rig's 10 kN: 4.99 kN of 5 kN is saturated
    F = 4.99e3 * np.sin(2 * np.pi * t)
    _write(tmp_path, "small_cell", t, x, F, {"n_c": 0, "excitation": "triangle 0.1 m/s", "load_cell_range_N": 5000})
    with pytest.raises(DamperlabError, match=r"run small_cell: the force reaches 4.99 kN, the load cell's range of \+-5 kN"):
        load_campaign(tmp_path)


def test_position_outside_stroke_names_the_run(baseline):
    t = np.arange(100) / 1000.0
    m = Measurement(t, 0.079 + 0 * t, 0 * t, {})
    with pytest.raises(DamperlabError, match="run r7: the measured position reaches 79.00 mm, outside the stroke"):
        check_position(m, "r7", baseline.x_max)


def test_missing_needle_setting(tmp_path):
    t = np.arange(100) / 1000.0
    _write(tmp_path, "bare", t, 0.01 + 0 * t, t, {"excitation": "sine 1 Hz"})
    with pytest.raises(DamperlabError, match="run bare .*: no n_c"):
        load_campaign(tmp_path)
    (tmp_path / "bare.csv").unlink()
    _write(tmp_path, "json", t, 0.01 + 0 * t, t, {})
    (tmp_path / "json.csv.json").write_text(json.dumps({"n_c": 50, "excitation": "sine 1 Hz"}))
    with pytest.raises(DamperlabError, match="run json: n_c = 50 must be a whole number of clicks"):
        load_campaign(tmp_path)


def test_upper_case_extension_is_a_run(baseline, tmp_path):
    # dyno software often writes RUN01.CSV; without a manifest those files are runs as well
    manifest = _small(baseline, tmp_path)
    manifest.unlink()
    lower = load_campaign(tmp_path)
    for f in tmp_path.glob("valve_*.csv"):
        f.with_name(f.name + ".json").rename(f.with_suffix(".CSV.json"))       # a sidecar goes with its file
        f.rename(f.with_suffix(".CSV"))
    upper = load_campaign(tmp_path)
    assert sorted((r.name, r.role) for r in upper.runs) == sorted((r.name, r.role) for r in lower.runs)
    assert len(upper.by_role("valve")) == 4


def test_flipped_sign_convention_names_the_run(baseline, tmp_path):
    # a rig that records the force positive in compression (or x as extension) reverses the order of the
    # compression and rebound forces; fitted anyway it gives zeta on its bounds and no usable correlation
    m = synthesize_run(baseline, RunSpec("bleed", 20, "triangle", 0.02, 0.006), seed=1)
    Measurement(m.t, m.x, m.F, m.metadata).to_csv(tmp_path / "ok.csv")
    assert [r.name for r in load_campaign(tmp_path).runs] == ["ok"]     # the slowest, most gas-dominated run passes
    Measurement(m.t, m.x, -m.F, m.metadata).to_csv(tmp_path / "flipped_force.csv")
    with pytest.raises(DamperlabError, match=r"run flipped_force: the force while compressing .* flip the sign"):
        load_campaign(tmp_path)
    (tmp_path / "flipped_force.csv").unlink()
    Measurement(m.t, baseline.x_max - m.x, m.F, m.metadata).to_csv(tmp_path / "extension.csv")
    with pytest.raises(DamperlabError, match=r"run extension: the force while compressing"):
        load_campaign(tmp_path)


# the resampled run is said by every load of the folder (also by the one refused for log.csv); the last load
# checks the warning itself
@pytest.mark.filterwarnings("ignore:run gap. linearly interpolated:damperlab.errors.MeasurementWarning")
def test_uneven_run_is_refused_or_resampled(baseline, tmp_path):
    # a dropped sample (one step of 2 dt after data row 501): refused with the file and line, or resampled and
    # warned about on request
    m = synthesize_run(baseline, RunSpec("valve", 0, "triangle", 0.05, 0.0075), seed=2)
    t = m.t.copy()
    t[500:] += m.dt
    write_table(tmp_path / "gap.csv", {"t_s": t, "x_m": m.x, "F_N": m.F}, m.metadata)
    with pytest.raises(DamperlabError, match=r"gap.csv, line \d+ \(data row 501\): time step"):
        load_campaign(tmp_path)
    (tmp_path / "log.csv").write_text("time [s],temperature [degC]\n0,24\n1,24.1\n")      # an unrelated file
    with pytest.raises(DamperlabError, match=r"log.csv: missing column for position .* every \*.csv of the folder "
                                             r"is read as a run: move this file out or list the runs in campaign.toml"):
        load_campaign(tmp_path, resample=True)
    (tmp_path / "log.csv").unlink()
    with pytest.warns(MeasurementWarning, match="run gap: linearly interpolated"):
        (run,) = load_campaign(tmp_path, resample=True).runs
    # the dropped sample is filled in, on a uniform grid (1e-9 s: above the grid's round-off, far below dt = 5e-4 s)
    assert run.measurement.t.size == t.size + 1 and np.ptp(np.diff(run.measurement.t)) < 1e-9
    assert run.warnings and run.warnings[0].startswith("run gap: linearly interpolated from")
