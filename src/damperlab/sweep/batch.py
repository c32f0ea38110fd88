"""Batch evaluation of cheap tasks over many variants in one compiled kernel (numba ``prange`` over jobs).

The PVP of one variant, the per-variant path (:func:`damperlab.analysis.characteristics.pvp_from_model`),
simulates *cycles* full sines per frequency from rest with the fixed-step RK4 (Section 5.1, h = 1e-4 s)
and reads the force at each velocity peak of the last cycle off a least-squares parabola through the
samples within +-3 % of the cycle (:func:`~damperlab.analysis.characteristics._peak`). Three facts make
the batch several times cheaper while it returns the same numbers (to about 1e-8 of the force range):

1. The excitation is known, so the peak times, the sample grid of the last cycle, the parabola's vertex
   and its weights are the same for every variant: each PVP force is a fixed weighted sum of the force
   at fixed times (:func:`peak_windows`), computed once per frequency.
2. A steady cycle forgets the start at each velocity reversal: at the reversal the flow stops and the
   chambers return to the static equilibrium that holds the charged mass, the state a run starts from.
   (The first cycle's peaks of a run from rest equal the second's to 1e-7 of the force range for the
   thesis' damper; within a stroke the emulsion's compliance gives the state a memory of a good part of
   the stroke, so a job may not start later than the reversal.) Each job (variant, frequency, direction)
   therefore starts at the reversal before its peak (BDC for compression, TDC for rebound) in that
   equilibrium and runs only to the end of its sample window: 0.28 of a cycle instead of *cycles* cycles.
   ``check=True`` runs every job a second time from the reversal before (half a cycle earlier) and
   reports the largest difference: the steady-cycle check. With the bleed far open (n_c = 40 clicks from
   closed) the bounded tfx-baseline's chambers exchange oil through a small resistance, a mode of -1.4e5 ..
   -5e5 1/s at rest that puts RK4 at 1e-4 s beyond its stability limit near every reversal; the RK4 kernel
   substeps there (solver_kernels.tmpl), and the per-variant PVP after 2, 8 and 32 cycles is then the
   batch's to 5e-9 .. 8e-9 of the largest force (n_c = 40 at 16 bar, n_c = 20 at 12 bar; 2.5e-8 at n_c = 0
   after 32 cycles). (Before the substeps it drifted with the cycles, 3.7e-3 after 2 and 2.6e-2 after 32,
   which an earlier version of this note took for a slow equalising transient of the preloaded valves.)
3. Each job is integrated with the adaptive Dormand-Prince 5(4) pair (explicit, error per step held at
   *rtol*), which takes the large steps the smooth parts of a stroke allow, instead of the fixed 1e-4 s;
   the samples between steps come from the cubic Hermite interpolant of the states (fourth order).
   ``rtol=None`` runs the fixed-step RK4 of step *h* instead (h = the per-variant step reproduces its
   numbers to 1e-10).
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..analysis.characteristics import PEAK_WINDOW
from ..errors import DamperlabError
from ..excitation import Sine
from ..models import model_of
from ..solve.kernels import batch_kernels

SAMPLES_PER_CYCLE = 4000          # as pvp_from_model records
HMAX_FACTOR = 30.0                # largest adaptive step, in per-variant steps
#: the adaptive pair's relative tolerance: 3e-9 of the force range from the per-variant path (tests)
RTOL = 1e-8
#: the tolerance a sweep's PVP task runs at (:mod:`damperlab.sweep.tasks`): 7.5e-7 of the force range from a
#: 1e-11 reference on 12 variants of tfx-baseline over n_c x p_gas0 (1e-8: 7.3e-9), with 27 % fewer steps. The
#: steps are held by the stiff chamber mode of the open bleed far more than by the tolerance (12,900 steps per
#: variant at 1e-6, 17,700 at 1e-8, 11,900 at 1e-5), and 1e-6 of the force is a thousand times below a load
#: cell's accuracy
SWEEP_RTOL = 1e-6


@dataclasses.dataclass(frozen=True)
class PeakWindow:
    """The samples whose weighted force sum is the PVP force of one frequency and direction."""
    freq: float
    direction: int                  # 0 compression (max v), 1 rebound (min v)
    times: np.ndarray               # absolute sample times of the last cycle, sorted [s]
    weights: np.ndarray             # F_peak = sum(weights * F(times))
    v_peak: float                   # |v| at the vertex, as the per-variant path reads it [m/s]


def peak_windows(freq: float, amplitude: float, x_mid: float, dt: float, cycles: int) -> tuple[PeakWindow, PeakWindow]:
    """The two peak windows of a sine run as the per-variant path samples and reads it.

    Reproduces :func:`~damperlab.solve.simulate`'s step count and output grid (every
    ``round(1 / (4000 f dt))``-th step), the last-cycle selection of
    :func:`~damperlab.analysis.characteristics.pvp_from_model` and the parabola fit of ``_peak``: the fit
    is linear in the force samples, ``F = e(us) . pinv(V) F_samples`` with V the Vandermonde matrix of
    the sample offsets and us the vertex of the velocity's parabola (the velocity is the sine's own).
    """
    del x_mid  # the velocity, hence the windows, do not depend on the stroke centre
    w = 2.0 * math.pi * freq
    duration = cycles / freq
    nsteps = int(round(duration / dt))
    if abs(nsteps * dt - duration) > 1e-9 * duration:
        nsteps = int(math.ceil(duration / dt))
    every = max(1, int(round(1.0 / (freq * SAMPLES_PER_CYCLE) / dt)))
    t = np.arange(nsteps // every + 1) * (every * dt)
    last = t >= t[-1] - 1.0 / freq * (1.0 - 1e-9)
    tl = t[last]
    v = amplitude * w * np.sin(w * tl)
    n = v.size
    out = []
    for d, k in enumerate((int(np.argmax(v)), int(np.argmin(v)))):
        half = max(2, int(round(PEAK_WINDOW * n)))
        if 2 * half + 1 > n:
            half = (n - 1) // 2
        u = np.arange(-half, half + 1)
        idx = (k + u) % n
        pv = np.polyfit(u, v[idx], 2)
        us = float(np.clip(-pv[1] / (2.0 * pv[0]), -half, half)) if pv[0] != 0.0 else 0.0
        weights = np.array([us * us, us, 1.0]) @ np.linalg.pinv(np.vander(u.astype(float), 3))
        times = tl[idx]
        order = np.argsort(times)
        out.append(PeakWindow(freq, d, times[order], weights[order], abs(float(np.polyval(pv, us)))))
    return out[0], out[1]


def pvp_batch(variants: Sequence[Any], freqs: Sequence[float], amplitude: float | None = None, *, cycles: int = 2,
              dt: float | None = None, h: float | None = None, rtol: float | None = RTOL,
              check: bool = False) -> dict[str, Any]:
    """PVP of many variants (DamperParams of one damper type) in one compiled batch: F and |v| per speed.

    Returns ``{"F_N": (n, len(freqs), 2), "v_peak_mps": same, "status": (n, len(freqs), 2)}`` with the
    directions (compression, rebound) of :class:`damperlab.conventions.Direction`; with *check* also
    ``"check_max_rel"``: the largest difference to the same jobs started half a cycle earlier, relative to
    the largest |F| of the batch (the steady-cycle check). *dt* is the per-variant path's step (default the
    model's), which sets the sample grid; *rtol* the adaptive pair's tolerance (None: fixed-step RK4 of step
    *h*, default *dt*). ``"steps"`` holds the steps each job took. A job that cannot be integrated raises.
    """
    if not variants:
        raise DamperlabError("a batch PVP needs at least one variant")
    if len(freqs) == 0:
        raise DamperlabError("a PVP needs at least one excitation frequency")
    model = model_of(variants[0])
    for p in variants:
        if model_of(p) is not model:
            raise DamperlabError(f"a batch PVP runs variants of one damper type; {p.name} is {model_of(p).type}, "
                                 f"not {model.type}")
    x_max = float(variants[0].x_max)
    if any(float(p.x_max) != x_max for p in variants):
        raise DamperlabError("a batch PVP runs variants of one stroke (x_max); group the variants by x_max")
    step = float(model.dt if dt is None else dt)
    hb = step if h is None else float(h)
    amp = x_max / 2.0 if amplitude is None else float(amplitude)
    x_mid = x_max / 2.0
    for f in freqs:
        Sine(float(f), amp, x_mid, cycles=float(cycles)).check_stroke(x_max)
    windows = [peak_windows(float(f), amp, x_mid, step, cycles) for f in freqs]
    cs = [model.constants(p) for p in variants]
    consts = np.stack([c.array for c in cs])
    nv, nf = len(variants), len(freqs)
    leads = (0.0,) if not check else (0.0, 0.5)
    results = []
    for lead in leads:
        # each job starts at the velocity reversal before its peak (phase 0: BDC, 0.5: TDC), *lead* of a cycle
        # earlier for the check: the same position for every frequency, one equilibrium per variant and direction
        phase0 = np.array([0.0, 0.5]) - lead
        x0 = x_mid - amp * np.cos(2.0 * math.pi * phase0)
        y_start = np.array([[model.initial_state(c, float(xx)) for xx in x0] for c in cs])   # (nv, 2, n_states)
        results.append(_run(model, batch_kernels(model), consts, y_start, windows, phase0, amp, x_mid, cycles, hb,
                            rtol))
    F, status, steps = results[0]
    v = np.array([[win.v_peak for win in pair] for pair in windows])
    out: dict[str, Any] = {"F_N": F.reshape(nv, nf, 2), "v_peak_mps": np.broadcast_to(v, (nv, nf, 2)).copy(),
                           "status": status.reshape(nv, nf, 2), "steps": steps.reshape(nv, nf, 2)}
    bad = np.flatnonzero(np.isin(status.reshape(nv, -1), (1, 3)).any(axis=1))
    if bad.size:
        how = f"the RK4 step h = {hb:g} s" if rtol is None else f"the adaptive pair at rtol = {rtol:g}"
        raise DamperlabError(f"batch PVP: {how} could not integrate {variants[int(bad[0])].name} "
                             f"({bad.size} variant(s)): the state became non-finite or the steps ran out")
    if check:
        F2 = results[1][0]
        out["check_max_rel"] = float(np.max(np.abs(F - F2)) / max(np.max(np.abs(F)), 1e-300))
    return out


def _run(model: Any, kernels: Any, consts: np.ndarray, y_start: np.ndarray, windows: list, phase0: np.ndarray,
         amp: float, x_mid: float, cycles: int, h: float,
         rtol: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    nv, nf = consts.shape[0], len(windows)
    nj = nv * nf * 2
    ns_max = max(win.times.size for pair in windows for win in pair)
    ts = np.zeros((nf, 2, ns_max))
    wt = np.zeros((nf, 2, ns_max))
    ns = np.zeros((nf, 2), dtype=np.int64)
    t0 = np.zeros((nf, 2))
    nsteps = np.zeros((nf, 2), dtype=np.int64)
    for k, pair in enumerate(windows):
        for d, win in enumerate(pair):
            m = win.times.size
            ts[k, d, :m], wt[k, d, :m], ns[k, d] = win.times, win.weights, m
            T = 1.0 / win.freq
            t0[k, d] = (cycles - 1) * T + phase0[d] * T
            if t0[k, d] >= win.times[0]:
                raise DamperlabError(f"batch PVP at {win.freq:g} Hz: the window starts after its first sample")
            nsteps[k, d] = int(math.ceil((win.times[-1] - t0[k, d]) / h)) + 1
    freq = np.array([pair[0].freq for pair in windows])
    jv = np.repeat(np.arange(nv), nf * 2)
    rep = (nv, 1, 1)
    wj = np.tile((2.0 * math.pi * freq)[:, None] * np.ones(2), rep).ravel()
    y0 = np.repeat(y_start[:, None, :, :], nf, axis=1).reshape(nj, -1)
    out = np.zeros(nj)
    status = np.zeros(nj, dtype=np.int64)
    steps = np.zeros(nj, dtype=np.int64)
    args = (np.tile(ts, (nv, 1, 1, 1)).reshape(nj, ns_max), np.tile(wt, (nv, 1, 1, 1)).reshape(nj, ns_max),
            np.tile(ns, rep).ravel())
    t0j = np.tile(t0, rep).ravel()
    # prange splits the jobs into one contiguous block per thread; the jobs' costs differ several times over
    # (frequency, and the variants' order: a bleed far open takes twice the steps), so the jobs run in a
    # fixed shuffled order, which gives every thread the same mix. Each job is independent: its numbers do
    # not depend on the order.
    perm = np.random.default_rng(0).permutation(nj)
    ts_j, wt_j, ns_j = (a[perm] for a in args)
    y0_j = np.ascontiguousarray(y0[perm])
    out_p, status_p, steps_p = np.zeros(nj), np.zeros(nj, dtype=np.int64), np.zeros(nj, dtype=np.int64)
    if rtol is None:
        kernels.sine_windows(consts, jv[perm], wj[perm], np.full(nj, amp), np.full(nj, x_mid), t0j[perm],
                             np.full(nj, h), np.tile(nsteps, rep).ravel()[perm], y0_j, ts_j, wt_j, ns_j, out_p,
                             status_p)
        steps_p[:] = np.tile(nsteps, rep).ravel()[perm]
    else:
        t_end = np.tile(ts.max(axis=2), rep).ravel()
        atol = np.array(model.state_atol, dtype=float) * (10.0 * rtol)   # 1e-5 Pa at rtol = 1e-8
        kernels.sine_windows_adaptive(consts, jv[perm], wj[perm], np.full(nj, amp), np.full(nj, x_mid), t0j[perm],
                                      t_end[perm], h, HMAX_FACTOR * h, rtol, atol, y0_j, ts_j, wt_j, ns_j,
                                      10_000_000, out_p, status_p, steps_p)
    out[perm], status[perm], steps[perm] = out_p, status_p, steps_p
    return out, status, steps
