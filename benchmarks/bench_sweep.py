"""Benchmark of the sweep engine (issue 14): the same sweep on the embedded dask LocalCluster with 1 and with
2 worker processes, and the throughput ratio (the bar: 2 workers >= 1.7x of 1 worker on 2 cores).

Run by hand: ``python benchmarks/bench_sweep.py [--variants 48] [--batch 4] [--task energy|pvp] [--freqs ...]``.

What makes the comparison fair (and what it prints so that it can be rerun on a quiet machine):
- each worker process has one thread and numba runs on one thread in it (NUMBA_NUM_THREADS=1, as the
  engine's own cluster, engine.WORKER_ENV), so 2 workers use 2 cores and 1 worker one;
- each cluster is started and every worker warmed (it has loaded the model and its compiled kernels and
  run one batch) before the clock starts; the start-up is printed apart;
- batches hold --batch variants (default 4 of the per-variant path, 0.1-0.5 s each), so that scheduling
  (a few ms per task) is small against the work, and there are >= 6 batches per worker;
- the same sweep is also run on a plain ``concurrent.futures`` pool of 1 and 2 processes: the ratio the
  machine itself gives two processes at that moment, the ceiling of the dask ratio; on a machine shared
  with other jobs (a load average above the core count) it is far below 2 and so is the dask ratio;
- the load average is printed before and after each measurement.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import datetime
import logging
import os
import platform
import sys
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster

from damperlab.params import load_damper
from damperlab.sweep import make_design, parse_task, parse_vary
from damperlab.sweep.engine import WORKER_ENV
from damperlab.sweep.tasks import run_batch


def load() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "unknown"


def _batches(n: int, size: int) -> list[list[int]]:
    return [list(range(i, min(i + size, n))) for i in range(1, n, size)]     # variant 0 warms the workers


def _dask(n_workers: int, base, design, task, size: int) -> tuple[float, float]:
    t0 = time.perf_counter()
    with LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR, env=WORKER_ENV) as cluster, Client(cluster) as client:
        b, d, t = client.scatter([base, design, task], broadcast=True)
        warm = [client.submit(run_batch, b, d, t, [0], False, pure=False, workers=[w])
                for w in client.scheduler_info()["workers"]]
        client.gather(warm)
        start = time.perf_counter() - t0
        batches = _batches(design.size, size)
        t1 = time.perf_counter()
        client.gather([client.submit(run_batch, b, d, t, bt, False, pure=False) for bt in batches])
        wall = time.perf_counter() - t1
    return sum(map(len, batches)) / wall, start


def _warm(base, design, task) -> int:
    run_batch(base, design, task, [0], False)
    return os.getpid()


def _pool(n_workers: int, base, design, task, size: int) -> float:
    with cf.ProcessPoolExecutor(n_workers, initializer=os.environ.update, initargs=(WORKER_ENV,)) as ex:
        list(ex.map(_warm, [base] * n_workers, [design] * n_workers, [task] * n_workers))
        batches = _batches(design.size, size)
        t1 = time.perf_counter()
        list(ex.map(run_batch, [base] * len(batches), [design] * len(batches), [task] * len(batches), batches,
                    [False] * len(batches)))
        wall = time.perf_counter() - t1
    return sum(map(len, batches)) / wall


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--variants", type=int, default=49)
    ap.add_argument("--batch", type=int, default=4, help="variants per batch (default 4)")
    ap.add_argument("--task", default="energy", help="energy (default: 1 Hz, 2 cycles) or pvp")
    ap.add_argument("--freqs", default="0.5,1,2", help="pvp frequencies (default 0.5,1,2 Hz)")
    args = ap.parse_args()
    os.environ.update(WORKER_ENV)               # this process's baseline on one thread too
    base = load_damper("tfx-baseline")
    design = make_design([parse_vary(f"n_c=0:40:{min(args.variants, 41)}"),
                          parse_vary(f"p_gas0=8 bar:16 bar:{max(1, -(-args.variants // 41))}")]
                         if args.variants > 41 else [parse_vary(f"n_c=0:40:{args.variants}")])
    task = parse_task(args.task, freqs=tuple(float(f) for f in args.freqs.split(",")) if args.task == "pvp" else None)
    run_batch(base, design, task, [0], False)
    t0 = time.perf_counter()
    run_batch(base, design, task, [1], False)
    one = time.perf_counter() - t0
    print(f"command: {' '.join([Path(sys.executable).name, *sys.argv])}")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
          f"{platform.python_version()}; {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC; load average {load()}")
    print(f"sweep: {design.size - 1} timed variants of {args.task} (per-variant path), batches of {args.batch}, "
          f"one thread per worker, NUMBA_NUM_THREADS=1")
    print(f"baseline, one variant in this process: {one:.3f} s")
    rows = {}
    for n in (1, 2):
        before = load()
        rows[("pool", n)] = _pool(n, base, design, task, args.batch)
        rows[("dask", n)], start = _dask(n, base, design, task, args.batch)
        print(f"{n} worker(s): dask {rows[('dask', n)]:.3f} variants/s ({rows[('dask', n)] * one:.2f} x the baseline; "
              f"cluster start and warm-up {start:.1f} s), plain process pool {rows[('pool', n)]:.3f} variants/s "
              f"(load average {before} -> {load()})")
    print(f"ratio 2 / 1 workers: dask {rows[('dask', 2)] / rows[('dask', 1)]:.2f} (bar >= 1.7), "
          f"plain process pool {rows[('pool', 2)] / rows[('pool', 1)]:.2f} (what the machine gave two processes)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
