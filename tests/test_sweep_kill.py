"""Kill and resume through the command line (issue 14): `damperlab sweep` killed with SIGKILL after some
variants are stored, rerun with --resume, reuses exactly the stored variants and ends with the Dataset of an
uninterrupted run."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from damperlab.sweep import engine, sweep

VARY = ["n_c=0:40:9", "p_gas0=8 bar,16 bar"]          # 18 variants
ARGS = ["--damper", "tfx-baseline", "--vary", VARY[0], "--vary", VARY[1], "--task", "energy", "--freq", "0.2",
        "--workers", "0", "--no-progress"]


def _stored(work) -> int:
    """Variants flagged done in the working store (0 while it is being created)."""
    import zarr
    try:
        flags = zarr.open_group(str(work), mode="r", zarr_format=2)["done_"][:]
    except Exception:                       # not there yet, or half-created
        return 0
    return int(np.nansum(flags == 1.0))


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL")
def test_a_sweep_killed_with_sigkill_resumes_reusing_the_stored_variants(tmp_path):
    out = tmp_path / "e.nc"
    work = engine.work_path(out.resolve())
    cmd = [sys.executable, "-m", "damperlab", "sweep", *ARGS, "--out", str(out)]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)   # not read: no pipe to fill or leave open
    seen = 0
    deadline = time.monotonic() + 300
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            seen = _stored(work)
            if seen >= 3:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "the sweep finished before it could be killed: make the variants slower"
        assert seen >= 3
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert not out.exists() and work.exists()          # nothing half-written at --out; the store is kept
    stored = _stored(work)
    assert 3 <= stored < 18
    res = subprocess.run([sys.executable, "-m", "damperlab", "sweep", *ARGS, "--out", str(out), "--resume"],
                         capture_output=True, text=True, env=env, timeout=600)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    # every stored variant is reused and only the rest are computed
    assert summary["variants"] == 18
    assert summary["variants_reused"] == stored and summary["variants_run"] == 18 - stored
    assert not work.exists()
    # the uninterrupted run, made as the user makes it: the same command in a fresh process
    whole = tmp_path / "whole.nc"
    ref = subprocess.run([sys.executable, "-m", "damperlab", "sweep", *ARGS, "--out", str(whole)],
                         capture_output=True, text=True, env=env, timeout=600)
    assert ref.returncode == 0, ref.stderr
    with xr.open_dataset(out, engine="h5netcdf") as ds, xr.open_dataset(whole, engine="h5netcdf") as fresh:
        for name in ("E_J", "F_max_N", "F_min_N"):
            # the same arithmetic in every fresh process (three concurrent clean processes agreed exactly), but
            # kernels compiled in different processes can differ in a last bit under fast-math, and the stored
            # variants came from the killed process: RK4 with substeps moves E_J by <= 4.3e-15 for a 1e-15
            # change of an input (below), so 1e-12, as for the API's numbers below
            np.testing.assert_allclose(ds[name].values, fresh[name].values, rtol=1e-12, atol=0)
        assert ds.attrs["damper"] == "tfx-baseline"
    # and the numbers are the API's, here in a worker that ran other tests before. They once differed by up to
    # 3e-6 in CI: RK4 at 1e-4 s was beyond its stability limit with the bleed open, which turned any last-bit
    # difference (kernels compiled in different processes can differ in a last bit under fast-math) into one of
    # 1e-6..3e-4 (a 1e-15 relative change of p_gas0 moved E_J at n_c = 15..40 that much).
    # With the kernel's substeps the same perturbation moves E_J by <= 4.3e-15 (measured): 1e-12 leaves room
    # for a few last bits and fails an ill-conditioned integration
    api = sweep("tfx-baseline", VARY, "energy", freq=0.2, workers=0)
    with xr.open_dataset(whole, engine="h5netcdf") as fresh:
        np.testing.assert_allclose(api["E_J"].values, fresh["E_J"].values, rtol=1e-12, atol=0)
