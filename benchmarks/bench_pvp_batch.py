"""Benchmark of the PVP batch kernel over variants (issue 14): 10,000 PVP variants, 8 speeds, full stroke.

Run by hand: ``python benchmarks/bench_pvp_batch.py [--variants 10000] [--threads 2] [--check 24]``.

Prints, in one process: the machine and its load average; the per-variant path (pvp_from_model: two full
sines per frequency, RK4 at 1e-4 s) timed on a few variants, the baseline; the batch kernel
(damperlab.sweep.batch.pvp_batch, at the sweep's tolerance SWEEP_RTOL) on all variants with 1 thread and with
--threads threads (numba prange);
the whole sweep through the API (``sweep(..., workers=0)``: variants built, batches of 256, the Zarr store,
the NetCDF file) with --threads threads; on --check variants spread over the grid, the sweep's tolerance
against a 1e-11 reference, the batch's largest difference from the per-variant path, and the steady-cycle check. The bar: 10,000 variants in 60 s on 2 cores.
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import tempfile
import time
import warnings
from pathlib import Path

import numba
import numpy as np

from damperlab.analysis.characteristics import pvp_from_model
from damperlab.errors import DamperlabWarning
from damperlab.params import load_damper
from damperlab.sweep import make_design, parse_vary, sweep
from damperlab.sweep.batch import RTOL, SWEEP_RTOL, pvp_batch
from damperlab.sweep.variants import variant_params

FREQS = tuple(float(f) for f in np.round(np.geomspace(0.25, 2.5, 8), 4))


def load() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "unknown"


def main() -> int:
    # the runs' own warnings (the rebound shim lift of the bounded baseline at the fast sines) are not the
    # benchmark's subject; a sweep silences them the same way
    warnings.simplefilter("ignore", DamperlabWarning)
    ap = argparse.ArgumentParser()
    ap.add_argument("--variants", type=int, default=10_000, help="a square grid n_c x p_gas0 (default 10000)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--check", type=int, default=24, help="variants compared with the per-variant path")
    ap.add_argument("--damper", default="tfx-baseline")
    args = ap.parse_args()
    side = int(round(args.variants ** 0.5))
    base = load_damper(args.damper)
    design = make_design([parse_vary(f"n_c=0:{min(side, 40) - 1}:{min(side, 40)}"),
                          parse_vary(f"p_gas0=8 bar:16 bar:{max(2, args.variants // min(side, 40))}")])
    n = design.size
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
          f"{platform.python_version()}, numba {numba.__version__}; {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC")
    print(f"load average at start: {load()}")
    print(f"sweep: {n} variants of {args.damper} (n_c x p_gas0), PVP at {len(FREQS)} frequencies {FREQS} Hz, "
          f"full stroke, 2 cycles (the per-variant path's last cycle)")
    t0 = time.perf_counter()
    variants = [variant_params(base, design.changes(i)) for i in range(n)]
    t_build = time.perf_counter() - t0
    print(f"variants built: {t_build:.2f} s")

    pvp_batch(variants[:2], FREQS)                      # compile / load the kernels
    pvp_from_model(variants[0], FREQS)
    idx = np.linspace(0, n - 1, min(args.check, n)).astype(int)
    t0 = time.perf_counter()
    ref = np.array([pvp_from_model(variants[i], FREQS).F.reshape(-1, 2) for i in idx[:4]])
    t_one = (time.perf_counter() - t0) / len(ref)
    print(f"baseline, per-variant path (pvp_from_model) in this process: {t_one * 1e3:.1f} ms per variant "
          f"-> {t_one * n:.0f} s for {n} on one core")

    res = {}
    for threads in sorted({1, args.threads}):
        numba.set_num_threads(threads)
        t0 = time.perf_counter()
        r = pvp_batch(variants, FREQS, rtol=SWEEP_RTOL)
        res[threads] = time.perf_counter() - t0
        print(f"batch kernel at the sweep's rtol {SWEEP_RTOL:g}, {threads} thread(s): {res[threads]:.1f} s = {res[threads] / n * 1e3:.2f} ms per variant, "
              f"{t_one * n / res[threads]:.1f}x the per-variant path; {int(r['steps'].sum() / n)} steps per variant "
              f"(load average now {load()})")
    if len(res) > 1:
        print(f"threads ratio {args.threads} / 1: {res[1] / res[args.threads]:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        stats: dict = {}
        t0 = time.perf_counter()
        sweep(base, design.variables, "pvp", freqs=FREQS, workers=0, out=Path(tmp) / "s.nc", progress=False,
              stats=stats)
        wall = time.perf_counter() - t0
        print(f"whole sweep through the API (workers=0, {args.threads} numba threads, NetCDF out): {wall:.1f} s "
              f"(bar: 60 s on 2 cores) -> {'met' if wall <= 60 else 'NOT met'}; load average now {load()}")
    numba.set_num_threads(args.threads)
    sub = [variants[i] for i in idx]
    chk = pvp_batch(sub, FREQS, check=True)
    tight = pvp_batch(sub, FREQS, rtol=1e-11)["F_N"]
    loose = pvp_batch(sub, FREQS, rtol=SWEEP_RTOL)
    ref = np.array([pvp_from_model(v, FREQS).F.reshape(-1, 2) for v in sub])
    scale = np.abs(tight).max()
    err = float(np.abs(chk["F_N"] - ref).max() / np.abs(ref).max())
    print(f"on {len(idx)} variants spread over the grid: the sweep's rtol {SWEEP_RTOL:g} is "
          f"{np.abs(loose['F_N'] - tight).max() / scale:.1e} of the largest |F| from rtol 1e-11 "
          f"({int(loose['steps'].sum() / len(idx))} steps per variant), rtol {RTOL:g} "
          f"{np.abs(chk['F_N'] - tight).max() / scale:.1e} ({int(chk['steps'].sum() / len(idx))} steps); "
          f"batch at {RTOL:g} vs per-variant path: {err:.1e} (test bound 1e-7); "
          f"steady-cycle check (jobs started half a cycle earlier): {chk['check_max_rel']:.1e}")
    print(f"load average at the end: {load()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
