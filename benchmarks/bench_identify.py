"""Benchmark of `damperlab identify` (issue 13): 12 crank-dyno runs of a hidden damper identified on 2 cores.

Run by hand: ``python benchmarks/bench_identify.py [--type TYPE] [--workers N] [--starts N]``. Writes 12 runs of
the hidden damper of the type (fit.identify_synth: speeds 3, 5, 7, 9, 11 in/s at the lowest and the highest of
three settings and the first gas charge for training; 6 and 10 in/s at the middle setting and the second gas
charge held out; 3 crank turns each), then identifies it from its outside dimensions. Prints the baseline (one
evaluation of the model on the 10 training runs, the unit every least-squares step costs several of), the
identification's wall time and that time in baseline evaluations, the largest error of an identifiable
parameter against the truth, the held-out E_NRMS, and the bar: at most 120 s.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--type", default="monotube-emulsion")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--starts", type=int, default=2)
    args = ap.parse_args()
    import numpy as np

    from damperlab.fit.identification import identify
    from damperlab.fit.identify_prior import prior_set
    from damperlab.fit.identify_problem import RunSimulator
    from damperlab.fit.identify_runs import read_runs
    from damperlab.fit.identify_synth import write_folder
    from damperlab.models import get_model
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        sf = write_folder(d, args.type, speeds_inps=(3.0, 5.0, 7.0, 9.0, 11.0), held_out_speeds=(6.0, 10.0),
                          cycles=3, seed=11)
        print(f"{len(sf.files)} runs of the hidden {args.type} written in {time.perf_counter() - t0:.1f} s")
        known = {"D_c": sf.truth.D_c, "D_rod": sf.truth.D_rod, "x_max": sf.truth.x_max}
        # baseline: one evaluation of the prior model on the training runs (the cost unit of every step)
        files, ms, roles = read_runs([sf.folder], profile=sf.profile, hold_out=sf.held_out)
        prior = prior_set(args.type)
        model = get_model(args.type)
        sims = []
        from damperlab.measurements.settings import params_for_run
        for m, role in zip(ms, roles, strict=True):
            if role == "training":
                p, _ = params_for_run(prior, m, {}, None)
                sims.append((RunSimulator(model, np.asarray(m.t) - m.t[0], np.asarray(m.x), model.dt, "b"),
                             model.constants(p)))
        for s, c in sims:
            s.force(c)                          # compile / load the cached kernels
        t0 = time.perf_counter()
        for s, c in sims:
            s.force(c)
        t_eval = time.perf_counter() - t0
        print(f"baseline: one model evaluation of the {len(sims)} training runs at h = {model.dt:g} s: "
              f"{t_eval * 1e3:.0f} ms")
        load0 = os.getloadavg()[0]
        t0 = time.perf_counter()
        res = identify([sf.folder], args.type, profile=sf.profile, known=known, hold_out=sf.held_out,
                       workers=args.workers, starts=args.starts)
        wall = time.perf_counter() - t0
    errs = {}
    for e in res.estimates:
        if e.identifiable:
            true = getattr(sf.truth, e.key, None)
            if true is None:
                true = model.derived(sf.truth, model.constants(sf.truth))[e.key]
            errs[e.key] = e.value / float(true) - 1.0
    held = [r.e_nrms for r in res.held_out()]
    print(f"identify: {len(res.training())} training + {len(held)} held-out runs, {args.starts} starts on "
          f"{args.workers} workers: {wall:.1f} s wall = {wall / t_eval:.0f} baseline evaluations "
          f"(stages: {', '.join(f'{k} {v:.1f} s' for k, v in res.time_s.items())})")
    print("identifiable: " + ", ".join(f"{k} {v:+.1%}" for k, v in errs.items()))
    print(f"held back at the prior: {', '.join(e.key for e in res.estimates if e.status == 'held') or 'none'}")
    print(f"E_NRMS training max {max(r.e_nrms for r in res.training()):.2%}, held-out {', '.join(f'{e:.2%}' for e in held)}")
    print(f"machine: {os.cpu_count()} cores (load average {load0:.1f} when identify started, "
          f"{os.getloadavg()[0]:.1f} at its end)")
    ok = wall <= 120.0
    print(f"bar: 12 runs identified in at most 120 s: {'PASS' if ok else 'FAIL'} ({wall:.1f} s)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
