"""Acceptance benchmark of inverse design (issue 14): a target made by damperlab from a hidden rebound stack drawn
from the bundled catalogue (95 sizes) and a hidden clicker, matched from tfx-baseline by
``design(..., ["n_c", "stack.rebound"])``. The bar: within 2 % RMS of the target's force range in at most
5 minutes on 2 cores. Run by hand: ``python benchmarks/bench_design.py [--maxiter N] [--popsize N] [--workers N]``.
The baseline (one model evaluation of the 6-speed target, in this process) is timed in the same run.
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

import damperlab as dl
from damperlab.design import design, load_catalogue
from damperlab.design.search import Problem, Target, stack_space
from damperlab.sweep.variants import variant_params


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--maxiter", type=int, default=5)
    ap.add_argument("--popsize", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    base = dl.load_damper("tfx-baseline")
    cat = load_catalogue()
    sp = stack_space(base, "rebound", cat, 20)
    hidden = [(0.020, 0.00025)] * 9 + [(0.018, 0.0002)] * 2 + [(0.016, 0.00015)]
    hidden_params = variant_params(base, {"n_c": 14, "stack.rebound": sp.table(hidden)})
    v = np.array([0.05, 0.1, 0.15, 0.2, 0.25, 0.3])
    vv, dd = np.concatenate([v, v]), ("compression",) * 6 + ("rebound",) * 6
    prob = Problem(base, (), (), Target(vv, np.zeros(12), dd), base.x_max / 2, cat, 20, 6e-3, 2e-3)
    t0 = time.perf_counter()
    F = prob.simulate(hidden_params)[0]
    one = time.perf_counter() - t0
    print(f"machine: {os.cpu_count()} cores; catalogue: {len(cat.stock)} sizes; hidden: n_c = 14, rebound stack "
          "9 x 20 x 0.25, 2 x 18 x 0.20, 1 x 16 x 0.15")
    print(f"baseline, one model evaluation (6 speeds x 2 directions): {one:.2f} s")
    t0 = time.perf_counter()
    r = design(base, Target(vv, F, dd), ["n_c", "stack.rebound"], maxiter=args.maxiter, popsize=args.popsize,
               workers=args.workers)
    wall = time.perf_counter() - t0
    print(f"design: {r.evaluations} evaluations in {wall:.1f} s ({wall / one:.0f} x the baseline) with "
          f"{args.workers} workers; error_rel {r.error_rel * 100:.3f} % (start {r.start_error_rel * 100:.1f} %); "
          f"bar <= 2 % in <= 300 s: {'met' if r.error_rel <= 0.02 and wall <= 300 else 'NOT met'}")
    print(f"best: {r.best}")
    print(f"stack delta: {r.delta['rebound']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
