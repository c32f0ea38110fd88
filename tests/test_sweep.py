"""Sweeps (issue 14): variant parsing, the Dataset, the dask engine with a real 2-process LocalCluster,
streaming to the store and --resume, and the command's bad-input lines."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import damperlab as dl
from damperlab.analysis.characteristics import dissipated_energy, pvp_from_model
from damperlab.cli import main
from damperlab.errors import DamperlabError
from damperlab.sweep import engine, make_design, parse_vary, sweep


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline

STACKS = Path(dl.__file__).parent / "params" / "data" / "stacks"


def test_a_range_gives_n_points_both_ends_included_and_integer_keys_stay_integers():
    v = parse_vary("n_c=0:40:5")
    assert v.values == (0, 10, 20, 30, 40) and all(isinstance(x, int) for x in v.values)
    g = parse_vary("p_gas0=8 bar:16 bar:5")
    np.testing.assert_allclose(g.values, [8e5, 10e5, 12e5, 14e5, 16e5], rtol=1e-12)   # 1 bar = 1e5 Pa exactly
    assert parse_vary("p_gas0=8 bar,12 bar").values == pytest.approx((8e5, 12e5), rel=1e-12)
    assert parse_vary("n_c=3,7").values == (3, 7)


@pytest.mark.parametrize("spec, needle", [
    ("n_q=0:40:5", "unknown key 'n_q'"),
    ("n_c=0:40:0", "0 points"),
    ("n_c=10:10:3", "holds one value"),
    ("n_c=0:3:9", "repeat whole numbers"),
    ("n_c=0:99:3", "above its bound"),
    ("p_gas0=", "empty value"),
    ("n_c", "expected KEY=LO:HI:N"),
    ("stack.rebound=nothere.toml", "does not exist"),
    ("n_c=2.5,3", "whole number"),
])
def test_bad_vary_specs_are_refused_in_one_line(spec, needle):
    with pytest.raises(DamperlabError) as e:
        parse_vary(spec)
    assert needle in str(e.value) and "\n" not in str(e.value) and spec in str(e.value)


def test_lhs_draws_n_points_inside_the_ranges():
    d = make_design([parse_vary("n_c=0:40"), parse_vary("p_gas0=8 bar:16 bar")], "lhs:16", seed=3)
    assert d.shape == (16,) and d.dims == ("variant",)
    n_c = d.points[:, 0].astype(float)
    assert n_c.min() >= 0 and n_c.max() <= 40 and all(float(x).is_integer() for x in n_c)
    p = d.points[:, 1].astype(float)
    # Latin hypercube: exactly one point in each of the 16 equal strata of the range
    strata = np.floor((p - 8e5) / (8e5 / 16)).astype(int)
    assert sorted(strata) == list(range(16))
    with pytest.raises(DamperlabError, match="draws from ranges"):
        make_design([parse_vary("n_c=1,2")], "lhs:4")


def test_serial_energy_sweep_matches_the_public_api_variant_by_variant():
    ds = sweep("tfx-baseline-thesis", ["n_c=0:40:3", "p_gas0=8 bar,16 bar"], "energy", workers=0)
    assert ds.E_J.dims == ("n_c", "p_gas0") and ds.n_c.dtype.kind == "i"
    assert json.loads(ds.attrs["versions_json"])["damperlab"] == dl.__version__
    # an independent re-derivation through the public API for one variant
    p = dl.load_damper("tfx-baseline-thesis", {"n_c": 20, "p_gas0": "16 bar"})
    res = dl.simulate(p, dl.Sine(1.0, p.x_max / 2, cycles=2), out_dt=2.5e-4)
    last = res.t >= res.t[-1] - 1.0 * (1 - 1e-9)
    E = dissipated_energy(res.x[last], res.F[last])
    # the sweep samples the cycle at the same 4000 points: the same numbers up to float rounding
    assert float(ds.E_J.sel(n_c=20, p_gas0=16e5)) == pytest.approx(E, rel=1e-9)
    # more bleed opening (higher n_c) dissipates less energy in a 1 Hz full-stroke sine (Section 5.3)
    assert np.all(np.diff(ds.E_J.values, axis=0) < 0)


def test_stack_variants_change_only_their_direction(tmp_path):
    base = (STACKS / "tfx-baseline-thesis-rebound.toml").read_text()
    (tmp_path / "r1.toml").write_text(base)
    (tmp_path / "r2.toml").write_text(base.replace('radius = "9.5 mm"\nthickness = "0.20 mm"',
                                                   'radius = "9.5 mm"\nthickness = "0.40 mm"'))
    ds = sweep("tfx-baseline-thesis", [f"stack.rebound={tmp_path / 'r1.toml'},{tmp_path / 'r2.toml'}"], "pvp",
               freqs=(1.0,), workers=0)
    F = ds.F_N.sel(freq_hz=1.0)
    # the rebound stack does not act in compression (only through the state the rebound half-cycle before
    # leaves: ~1e-9 relative here, so 1e-6); a stiffer rebound stack gives more rebound force
    assert float(F.isel({"stack.rebound": 0}).sel(direction="compression")) == \
        pytest.approx(float(F.isel({"stack.rebound": 1}).sel(direction="compression")), rel=1e-6)
    assert float(F.isel({"stack.rebound": 1}).sel(direction="rebound")) > \
        float(F.isel({"stack.rebound": 0}).sel(direction="rebound"))
    # r1 is the set's own stack: the sweep gives the set's PVP (through the batch kernel at the sweep's rtol 1e-6:
    # to 2e-6 of the force, measured 6.5e-7, see test_sweep_batch.py)
    own = pvp_from_model(dl.load_damper("tfx-baseline-thesis"), [1.0])
    assert float(F.isel({"stack.rebound": 0}).sel(direction="rebound")) == \
        pytest.approx(own.branch("rebound")[1][0], rel=2e-6)


@pytest.mark.slow
def test_a_real_two_process_local_cluster_gives_the_serial_results(tmp_path):
    import subprocess
    import sys

    import xarray as xr
    vary = ["n_c=0:40:3", "p_gas0=10 bar,14 bar"]
    stats: dict = {}
    out = tmp_path / "s.nc"
    ds = sweep("tfx-baseline-thesis", vary, "pvp", freqs=(1.0,), workers=2, out=out, stats=stats)
    assert stats["variants"] == 6 and stats["run"] == 6
    # the serial and the 2-worker sweep, each in a fresh process as the command runs them: the same arithmetic,
    # the batches cut differently for 1 and 2 workers; measured bit for bit equal on one machine, but the kernels
    # of each process (and of each worker) may be compiled there, and under fast-math they can differ in a last
    # bit (below), which the adaptive pair's step decisions carry further: the same bound as below
    def command(workers: int, path):
        run = subprocess.run([sys.executable, "-m", "damperlab", "sweep", "--damper", "tfx-baseline-thesis",
                              "--vary", vary[0], "--vary", vary[1], "--task", "pvp", "--freqs", "1", "--workers",
                              str(workers), "--no-progress", "--out", str(path)], capture_output=True, text=True,
                             timeout=600)
        assert run.returncode == 0, run.stderr
        return xr.open_dataset(path, engine="h5netcdf")
    with command(0, tmp_path / "serial.nc") as serial, command(2, tmp_path / "two.nc") as two:
        np.testing.assert_allclose(two.F_N.values, serial.F_N.values, rtol=1e-7, atol=0)
        # started from this process in a full parallel test run, the 2-worker sweep above has differed from the
        # fresh processes' by up to 1.3e-9 relative (2 of 12 values, the same in two runs; alone, and after the
        # same tests run one by one, bit for bit). Kernels compiled in different processes can differ in a last
        # bit under fast-math (a 2-worker sweep into a cold kernel cache: 2.2e-16, measured), and the adaptive
        # pair's step decisions at the sweep's rtol 1e-6 carry such a bit further. 1e-7 bounds that, ten times
        # below the tolerance; a wrong variant order shows at 1e-2
        here = sweep("tfx-baseline-thesis", vary, "pvp", freqs=(1.0,), workers=0)
        np.testing.assert_allclose(here.F_N.values, serial.F_N.values, rtol=1e-7, atol=0)
        np.testing.assert_allclose(ds.F_N.values, serial.F_N.values, rtol=1e-7, atol=0)
    assert not engine.work_path(out.resolve()).exists()                   # the working store is gone
    ds.close()


def test_a_killed_sweep_resumes_with_the_stored_variants(tmp_path, monkeypatch):
    vary = ["n_c=0:40:4"]
    out = tmp_path / "e.zarr"
    real = engine.run_batch
    calls = []

    def dying(base, design, task, batch):
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append(batch)
        return real(base, design, task, batch)

    monkeypatch.setattr(engine, "run_batch", dying)
    with pytest.raises(KeyboardInterrupt):
        sweep("tfx-baseline-thesis", vary, "energy", workers=0, out=out)
    assert not out.exists() and engine.work_path(out.resolve()).exists()
    monkeypatch.setattr(engine, "run_batch", real)
    stats: dict = {}
    ds = sweep("tfx-baseline-thesis", vary, "energy", workers=0, out=out, resume=True, stats=stats)
    assert stats["reused"] == 2 and stats["run"] == 2
    fresh = sweep("tfx-baseline-thesis", vary, "energy", workers=0)
    # the resumed sweep's batches are cut differently from the fresh one's; E_J is an RK4 integration with the
    # kernel's substeps, where a 1e-15 relative change of an input moves it by <= 4.3e-15 (measured,
    # test_sweep_kill.py): 1e-12 leaves room for a few last bits and fails a wrong or mixed-up variant (1e-2)
    np.testing.assert_allclose(ds.E_J.values, fresh.E_J.values, rtol=1e-12, atol=0)
    # another task on the same store is refused, not mixed in
    with pytest.raises(KeyboardInterrupt):
        monkeypatch.setattr(engine, "run_batch", dying)
        calls.clear()
        sweep("tfx-baseline-thesis", vary, "energy", workers=0, out=tmp_path / "f.nc")
    monkeypatch.setattr(engine, "run_batch", real)
    with pytest.raises(DamperlabError, match="another task"):
        sweep("tfx-baseline-thesis", vary, "energy", freq=2.0, workers=0, out=tmp_path / "f.nc", resume=True)


def test_the_command_prints_a_summary_and_refuses_bad_input_in_one_line(tmp_path, capsys):
    out = tmp_path / "c.nc"
    assert main(["sweep", "--damper", "tfx-baseline-thesis", "--vary", "n_c=10,30", "--task", "cvp", "--workers", "0",
                 "--out", str(out)]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["variants"] == 2 and s["wall_s"] > 0 and s["variants_per_s"] > 0 and s["dims"]["phase"] == 64
    import xarray as xr
    with xr.open_dataset(out) as ds:
        # the cycle: velocity crosses zero twice, the force follows the velocity's sign in the main
        assert ds.F_N.dims == ("n_c", "phase") and np.all(np.abs(ds.F_N.values).max(axis=1) > 100)
    for argv, needle in ((["--vary", "n_q=1:2:2"], "unknown key 'n_q'"), (["--vary", "n_c=0:40:0"], "0 points"),
                         (["--vary", "n_c=1,2", "--task", "ride:Z"], "'Z'"),
                         (["--vary", "n_c=1,2", "--out", str(tmp_path / "x.csv")], "NetCDF")):
        args = ["sweep", "--damper", "tfx-baseline-thesis", "--workers", "0", *argv]
        if "--out" not in argv:
            args += ["--out", str(tmp_path / "y.nc")]
        assert main(args) == 2
        err = capsys.readouterr().err
        assert needle in err and err.count("\n") == 1, err
