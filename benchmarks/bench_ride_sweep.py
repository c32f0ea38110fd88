"""Benchmark of a ride sweep (issue 14): 100 variants on 1 km of an ISO 8608 class D road at 50 km/h.

Run by hand: ``python benchmarks/bench_ride_sweep.py [--variants 100] [--workers 2]``. The bar: at most 30 s on
2 cores. Each worker builds the half motorbike and the road profile once (tasks._ride_context) and loads the
compiled ride kernel once; each variant is one subcycled ride (vehicle 1e-3 s, damper 1e-4 s). Prints the
machine, the load average, one ride in this process (the baseline), and the whole sweep through the API on
the embedded cluster (--workers processes; the time includes starting the cluster) and in this process.
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import time
from pathlib import Path

from damperlab.params import load_damper
from damperlab.sweep import make_design, parse_task, parse_vary, sweep
from damperlab.sweep.tasks import run_batch


def load() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "unknown"


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--variants", type=int, default=100, help="n_c x p_gas0 grid of about this size (default 100)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--road", default="D")
    ap.add_argument("--length", type=float, default=1000.0)
    args = ap.parse_args()
    side = max(2, int(round(args.variants ** 0.5)))
    vary = [f"n_c=0:40:{min(side, 41)}", f"p_gas0=8 bar:16 bar:{max(1, args.variants // min(side, 41))}"]
    base = load_damper("tfx-baseline")
    design = make_design([parse_vary(v) for v in vary])
    task = parse_task(f"ride:{args.road}", length=args.length)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
          f"{platform.python_version()}; {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC; load average {load()}")
    print(f"sweep: {design.size} variants ({' x '.join(vary)}) of tfx-baseline, ride on {args.length:g} m of a class "
          f"{args.road} road at 50 km/h ({args.length / (50 / 3.6):.0f} s of ride each)")
    run_batch(base, design, task, [0])
    t0 = time.perf_counter()
    run_batch(base, design, task, [1])
    one = time.perf_counter() - t0
    print(f"baseline, one variant in this process (road and kernel reused): {one:.3f} s -> "
          f"{one * design.size:.1f} s for the sweep on one core")
    for workers in (args.workers, 0):
        stats: dict = {}
        before = load()
        t0 = time.perf_counter()
        sweep(base, vary, task, workers=workers, progress=False, stats=stats)
        wall = time.perf_counter() - t0
        where = f"{workers} dask worker processes (cluster start included)" if workers else "this process"
        print(f"sweep on {where}: {wall:.1f} s, {design.size / wall:.2f} variants/s (bar: 30 s on 2 cores -> "
              f"{'met' if wall <= 30 else 'NOT met'}); load average {before} -> {load()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
