"""Benchmark of the damper solvers (issue: core model). Run by hand: python benchmarks/bench_model.py

10 s of a 1 Hz full-stroke sine on tfx-baseline-thesis (bleed closed: the thesis' damper, whose equations the
frozen kernel and the plain-Python reference implement). Prints, in one process:
- the compiled RK4 at h = 1e-4 s (Section 5.1) BEFORE the damper-model interface (issue 10: the frozen
  kernel of benchmarks/_frozen_v0.py) and AFTER it (the kernel generated from the emulsion model):
  real-time factors and their ratio;
- (a) a plain-Python RK4 of the same equations (physics/reference.py), timed on a shorter window and
  compared per step;
- (b) scipy's solve_ivp(method="Radau") with a plain-Python right-hand side;
- the adaptive compiled Rosenbrock solver: real-time factor and its force error (NRMS) against a
  compiled RK4 reference at h = 1e-6 s.
- the compiled RK4 at h = 1e-4 s on the bundled default tfx-baseline (orifice-gap valves, distributed contact).
Ratios are what to compare: the machine is shared and noisy. Each compiled timing is the best of 3.
"""
from __future__ import annotations

import math
import os
import platform
import time
import warnings

import numpy as np
from scipy.integrate import solve_ivp

import sys
from pathlib import Path

from damperlab.errors import DamperlabWarning
from damperlab.excitation import Sine
from damperlab.params import apply_overrides, load_damper
from damperlab.models import constants_of
from damperlab.physics.reference import algorithm1, rk4_reference
from damperlab.solve import simulate

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _frozen_v0 as frozen  # noqa: E402  (the kernel as it was before the model interface)

T_END = 10.0


def best_of(n, fn):
    best, out = math.inf, None
    for _ in range(n):
        out = fn()
        best = min(best, out.solve_time_s)
    return best, out


def best_of_frozen(n, P, exc):
    """The frozen pre-interface RK4 kernel on the same run (h = 1e-4 s, every 10th step recorded)."""
    c = frozen.damper_constants(P)
    cp = exc.compiled()
    nsteps = int(round(exc.duration / 1e-4))
    out = np.zeros((nsteps // 10 + 1, 20))
    best = math.inf
    for _ in range(n + 1):                     # the first call loads (or compiles) the kernel
        cav = np.array([-1.0, 0.0, 0.0])
        t0 = time.perf_counter()
        frozen.rk4_kernel(c, cp.kind, cp.prm, cp.breaks, cp.coefs, 1e-4, nsteps, 10, P.p_gas0, P.p_gas0, out, cav)
        best = min(best, time.perf_counter() - t0)
    return best, out[:, 4].copy()


def main() -> None:
    # the thesis set's fitted loss laws pass Cd > 1 by construction (README): said once per run, not the subject
    warnings.simplefilter("ignore", DamperlabWarning)
    P = load_damper("tfx-baseline-thesis")
    # the plain-Python baselines would re-solve the shim stacks (Appendix B) at every call: give them the
    # stacks' stiffnesses as numbers, as the compiled constants vector holds them
    c = constants_of(P)
    P = apply_overrides(P, {"k_s_c": c["K_S_C"], "k_s_r": c["K_S_R"]})
    exc = Sine(1.0, P.x_max / 2, cycles=T_END).resolved(P.x_max)
    simulate(P, Sine(1.0, P.x_max / 2, cycles=0.1))                       # compile / load the cache
    simulate(P, Sine(1.0, P.x_max / 2, cycles=0.1), solver="rosenbrock")

    # before and after interleaved, best of 5 each: the machine is shared, its load drifts between runs
    t_rk4, t_old = math.inf, math.inf
    for i in range(8):                        # alternating which goes first
        if i % 2:
            t_old_i, F_old = best_of_frozen(1, P, exc)
        t_new_i, res_rk4 = best_of(1, lambda: simulate(P, exc, dt=1e-4, out_dt=1e-3))
        if not i % 2:
            t_old_i, F_old = best_of_frozen(1, P, exc)
        t_rk4, t_old = min(t_rk4, t_new_i), min(t_old, t_old_i)
    diff_old = float(np.max(np.abs(F_old - res_rk4.F)) / np.max(np.abs(F_old)))
    t_ada, res_ada = best_of(3, lambda: simulate(P, exc, solver="rosenbrock", out_dt=1e-3))
    ref = simulate(P, exc, dt=1e-6, out_dt=1e-3)
    span = ref.F.max() - ref.F.min()
    nrms_ada = np.sqrt(np.mean((res_ada.F - ref.F) ** 2)) / span
    nrms_rk4 = np.sqrt(np.mean((res_rk4.F - ref.F) ** 2)) / span

    # the same sine in plain Python floats, so that the baselines are not slowed by numpy calls
    w, A, xm = 2 * math.pi * exc.freq, exc.amplitude, exc.x_mid

    def motion(t):
        return xm - A * math.cos(w * t), A * w * math.sin(w * t)

    # (a) plain-Python RK4, same equations, timed over 0.2 s (2000 steps), scaled per step
    window = 0.2
    t0 = time.perf_counter()
    rk4_reference(P, exc, 1e-4, window, (P.p_gas0, P.p_gas0), motion=motion)
    t_py = (time.perf_counter() - t0) * T_END / window

    # (b) solve_ivp Radau with a Python right-hand side, over 1 s, scaled to 10 s
    def f(t, y):
        x, xdot = motion(t)
        dr, dc, _ = algorithm1(x, xdot, y[0], y[1], P)
        return [dr, dc]
    t0 = time.perf_counter()
    sol = solve_ivp(f, (0.0, 1.0), [P.p_gas0, P.p_gas0], method="Radau", rtol=1e-6, atol=10.0)
    t_radau = (time.perf_counter() - t0) * T_END / 1.0

    print(f"machine: {platform.processor() or platform.machine()}, {platform.python_implementation()} "
          f"{platform.python_version()}")
    load = " ".join(open("/proc/loadavg").read().split()[:3]) if os.path.exists("/proc/loadavg") else "unknown"
    print(f"load average {load}; {os.cpu_count()} cores")
    print(f"simulated time: {T_END:g} s of a 1 Hz full-stroke sine, tfx-baseline-thesis")
    print(f"BEFORE (frozen kernel)   : {t_old:8.4f} s  = {T_END / t_old:7.0f}x real time")
    print(f"compiled RK4, h = 1e-4 s : {t_rk4:8.4f} s  = {T_END / t_rk4:7.0f}x real time  "
          f"(NRMS vs h = 1e-6 s: {nrms_rk4:.1e})  AFTER (model interface), {t_old / t_rk4:.2f}x the "
          f"speed of BEFORE; force max difference {diff_old:.1e} relative")
    print(f"(a) plain-Python RK4     : {t_py:8.2f} s  (scaled from {window:g} s)  -> compiled RK4 is "
          f"{t_py / t_rk4:6.0f}x faster")
    print(f"(b) solve_ivp Radau      : {t_radau:8.2f} s  (scaled from 1 s, {sol.nfev} rhs calls)  -> compiled "
          f"RK4 is {t_radau / t_rk4:6.0f}x faster")
    print(f"adaptive Rosenbrock      : {t_ada:8.4f} s  = {T_END / t_ada:7.0f}x real time, "
          f"{res_ada.steps} steps, NRMS vs h = 1e-6 s: {nrms_ada:.1e} (target < 5e-3)")
    print(f"ratio adaptive / RK4 speed: {t_rk4 / t_ada:.1f}")
    D = load_damper("tfx-baseline")
    exc_d = Sine(1.0, D.x_max / 2, cycles=T_END).resolved(D.x_max)
    simulate(D, Sine(1.0, D.x_max / 2, cycles=0.1))
    t_d, _ = best_of(5, lambda: simulate(D, exc_d, dt=1e-4, out_dt=1e-3))
    print(f"the default tfx-baseline (orifice-gap, distributed contact), RK4 h = 1e-4 s: {t_d:8.4f} s = "
          f"{T_END / t_d:7.0f}x real time ({t_d / t_rk4:.2f}x the time of the thesis set)")
    # the bleed open (43 clicks): a fast chamber mode at rest that RK4 at 1e-4 s meets beyond its stability
    # limit near every reversal; the kernel substeps there (solver_kernels.tmpl)
    O = D.replace(n_c=43)
    simulate(O, Sine(1.0, O.x_max / 2, cycles=0.1))
    t_o, res_o = best_of(5, lambda: simulate(O, exc_d, dt=1e-4, out_dt=1e-3))
    ref_o = simulate(O, exc_d, dt=1e-6, out_dt=1e-3)
    nrms_o = np.sqrt(np.mean((res_o.F - ref_o.F) ** 2)) / (ref_o.F.max() - ref_o.F.min())
    print(f"tfx-baseline with the bleed open (n_c = 43), RK4 h = 1e-4 s with its substeps: {t_o:8.4f} s = "
          f"{T_END / t_o:7.0f}x real time ({t_o / t_d:.2f}x the time at n_c = 0), NRMS vs h = 1e-6 s: {nrms_o:.1e}, "
          f"oil mass drift {res_o.mass_drift_rel:.1e}")


if __name__ == "__main__":
    main()
