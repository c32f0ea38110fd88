"""Benchmark of the two-stage estimation (issue 6): the standard campaign, serial against parallel workers.

Run by hand: ``python benchmarks/bench_fit.py [--workers N] [--quick]``. Prints the
time of one model run (the baseline: a 1 s triangle at h = 1e-4 s through
``simulate``), the campaign's fit time with 1 and with N worker processes, the
serial/parallel ratio, the fit time per run in model runs, and the bar: a 25-run
campaign in at most 60 s on this machine's 2 cores.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

from damperlab.excitation import Triangle
from damperlab.fit.campaign import load_campaign
from damperlab.fit.pipeline import fit_campaign
from damperlab.fit.synth import standard_design, write_campaign
from damperlab.params import load_damper
from damperlab.solve import simulate


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    base = load_damper("tfx-baseline-thesis")   # the thesis' correlations are what the estimation fits
    exc = Triangle(0.1, 0.02, cycles=1.2)
    simulate(base, exc)                                  # compile / load the cached kernels
    t0 = time.perf_counter()
    reps = 10
    for _ in range(reps):
        simulate(base, exc)
    t_sim = (time.perf_counter() - t0) / reps
    print(f"baseline: one simulate() of {exc.duration:.2f} s at h = 1e-4 s: {t_sim * 1e3:.1f} ms")
    truth = base.replace(C1_v_c=base.C1_v_c * 1.3, k_b_c=base.k_b_c * 0.7)
    with tempfile.TemporaryDirectory() as d:
        design = standard_design(quick=args.quick)
        write_campaign(truth, d, design, seed=1)
        campaign = load_campaign(d)
        n_fit = len(campaign.by_role("valve")) + len(campaign.by_role("bleed"))
        n_val = len(campaign.by_role("validation"))
        times = {}
        for w in (1, args.workers):
            t0 = time.perf_counter()
            res = fit_campaign(campaign, base, workers=w)
            times[w] = time.perf_counter() - t0
            print(f"workers = {w}: {n_fit} fitted runs + {n_val} validation runs in {times[w]:.2f} s "
                  f"(stage 1 {res.time_s['stage1_s']:.2f} s, stage 2 {res.time_s['stage2_s']:.2f} s, "
                  f"validation {res.time_s['validation_s']:.2f} s)")
        evals = [f.n_eval for f in res.stage1 + res.stage2]
        per_run = times[1] / n_fit
        print(f"serial / parallel ({args.workers} workers): {times[1] / times[args.workers]:.2f}")
        print(f"per fitted run (serial): {per_run:.3f} s = {per_run / t_sim:.1f} baseline model runs; "
              f"{sum(evals) / len(evals):.1f} model evaluations per run on average")
        best = min(times.values())
        print(f"bar: {n_fit}-run campaign in {best:.1f} s <= 60 s on {os.cpu_count()} cores: "
              f"{'met' if best <= 60 else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
