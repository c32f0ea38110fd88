"""Benchmark of the sweep engine (issue 14): the same PVP sweep on the embedded dask LocalCluster with 1 and with
2 worker processes, and the throughput ratio (the bar: 2 workers >= 1.7x of 1 worker on 2 cores).

Run by hand: ``python benchmarks/bench_sweep.py [--variants N] [--freqs F1,F2,...]``. Each cluster is started
and warmed (every worker has compiled and loaded the model) before the clock starts, so the ratio is of the
sweep itself; the cluster start-up is printed apart. The baseline (one variant in this process) is timed in the
same run, so the figures compare on a shared, noisy machine.
"""
from __future__ import annotations

import argparse
import logging
import os
import time

from dask.distributed import Client, LocalCluster

from damperlab.params import load_damper
from damperlab.sweep import make_design, parse_task, parse_vary
from damperlab.sweep.tasks import run_batch


def _throughput(n_workers: int, base, design, task) -> tuple[float, float]:
    t0 = time.perf_counter()
    with LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        b, d, t = client.scatter([base, design, task], broadcast=True)
        warm = [client.submit(run_batch, b, d, t, [0], pure=False, workers=[w]) for w in client.scheduler_info()["workers"]]
        client.gather(warm)
        start = time.perf_counter() - t0
        t1 = time.perf_counter()
        futs = [client.submit(run_batch, b, d, t, list(range(i, min(i + 4, design.size))), pure=False)
                for i in range(0, design.size, 4)]         # batches of 4 variants, as the engine sends them
        client.gather(futs)
        wall = time.perf_counter() - t1
    return design.size / wall, start


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--variants", type=int, default=40)
    ap.add_argument("--freqs", default="", help="default: the 15 of Section 6.2.2")
    args = ap.parse_args()
    base = load_damper("tfx-baseline")
    design = make_design([parse_vary(f"n_c=0:40:{args.variants}" if args.variants <= 41 else "n_c=0:40:41")])
    task = parse_task("pvp", freqs=tuple(float(f) for f in args.freqs.split(",")) if args.freqs else None)
    run_batch(base, design, task, [0])
    t0 = time.perf_counter()
    run_batch(base, design, task, [1])
    one = time.perf_counter() - t0
    print(f"machine: {os.cpu_count()} cores; sweep: {design.size} variants of PVP at {len(task.freqs)} frequencies")
    print(f"baseline, one variant in this process: {one:.2f} s")
    r1, s1 = _throughput(1, base, design, task)
    r2, s2 = _throughput(2, base, design, task)
    print(f"1 worker : {r1:.3f} variants/s  ({r1 * one:.2f} x the baseline; cluster start and warm-up {s1:.1f} s)")
    print(f"2 workers: {r2:.3f} variants/s  ({r2 * one:.2f} x the baseline; cluster start and warm-up {s2:.1f} s)")
    print(f"ratio 2 workers / 1 worker: {r2 / r1:.2f} (bar >= 1.7)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
