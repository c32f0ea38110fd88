"""Benchmark of the adaptive solver with valve-switching events (issue 14): the 1 Hz full-stroke run.

Run by hand: ``python benchmarks/bench_adaptive.py``. 10 s of a 1 Hz full-stroke sine on tfx-baseline. Prints,
in one process, each timing the best of 7: the compiled RK4 at h = 1e-4 s (the baseline), and the adaptive
Rosenbrock-W 2(3) kernel at several (rtol, largest step) settings with and without event location (the
step retried to end where p_r - p_c changes sign, see solver_kernels.tmpl): the time with 10,001 output rows
(out_dt = 1 ms, the rows the NRMS is computed on), the time of the integration alone (11 output rows: the
steps do not depend on the output grid), the real-time factors, the accepted/rejected steps, the events and
the force NRMS (of the force range) against RK4 at h = 1e-6 s. The bar: >= 10,000x real time at <= 0.5 % NRMS.
"""
from __future__ import annotations

import datetime
import math
import os
import platform
import time
from pathlib import Path

import numpy as np

from damperlab.excitation import Sine
from damperlab.models import model_of
from damperlab.params import load_damper
from damperlab.solve import simulate
from damperlab.solve.kernels import solver_kernels

T_END = 10.0


def load() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "unknown"


def main() -> int:
    P = load_damper("tfx-baseline")
    exc = Sine(1.0, P.x_max / 2, cycles=T_END).resolved(P.x_max)
    model = model_of(P)
    const = model.constants(P)
    kern = solver_kernels(model)
    cp = exc.compiled()
    simulate(P, Sine(1.0, P.x_max / 2, cycles=0.1), solver="rosenbrock")     # compile / load

    def adaptive(rtol: float, h_max: float, events: bool, out_dt: float):
        out = np.zeros((int(round(T_END / out_dt)) + 1, len(model.columns)))
        ev = np.zeros(1 + 2 * 4096 if events else 0)
        best = math.inf
        for _ in range(7):
            y = np.array(model.initial_state(const, 0.0))
            cav = np.array([-1.0, 0.0, 0.0])
            t0 = time.perf_counter()
            st, rows, acc, rej = kern.rosenbrock_kernel(
                const.array, cp.kind, cp.prm, cp.breaks, cp.coefs, T_END, out_dt, rtol, np.array(model.state_atol),
                np.array(model.state_scale), np.array(model.state_positive, dtype=np.bool_), h_max, y, out, cav,
                50_000_000, ev)
            best = min(best, time.perf_counter() - t0)
        assert st == 0
        return best, out[:, model.columns.index("F_N")].copy(), int(acc), int(rej), int(ev[0]) if events else 0

    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
          f"{platform.python_version()}; {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC; "
          f"load average {load()}")
    print(f"run: {T_END:g} s of a 1 Hz full-stroke sine ({P.x_max / 2 * 1e3:g} mm) on {P.name}")
    ref = simulate(P, exc, dt=1e-6, out_dt=1e-3).F
    span = ref.max() - ref.min()
    t_rk4 = min(simulate(P, exc, dt=1e-4, out_dt=1e-3).solve_time_s for _ in range(5))
    print(f"baseline RK4 h = 1e-4 s, out_dt 1 ms: {t_rk4 * 1e3:.2f} ms = {T_END / t_rk4:.0f}x real time")
    print(f"{'rtol':>6} {'h_max':>6} {'events':>6} {'with 10k rows':>20} {'integration alone':>22} {'steps':>10} "
          f"{'events':>6} {'NRMS':>8} {'vs RK4':>7}")
    for rtol, h_max in ((1e-3, 1e-2), (2e-3, 2e-2), (2e-3, 5e-2), (3e-3, 1e-1), (1e-2, 1e-1)):
        for events in (False, True):
            t_rows, F, acc, rej, n_ev = adaptive(rtol, h_max, events, 1e-3)
            t_bare, *_ = adaptive(rtol, h_max, events, 1.0)
            nrms = float(np.sqrt(np.mean((F - ref) ** 2)) / span)
            print(f"{rtol:6.0e} {h_max:6.0e} {'on' if events else 'off':>6} {t_rows * 1e3:7.2f} ms {T_END / t_rows:7.0f}x "
                  f"{t_bare * 1e3:9.3f} ms {T_END / t_bare:8.0f}x {acc:5d}/{rej:<4d} {n_ev:6d} {nrms:8.1e} "
                  f"{t_rk4 / t_rows:6.1f}x")
    print("bar: >= 10,000x real time at NRMS <= 5.0e-03; load average at the end", load())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
