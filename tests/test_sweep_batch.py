"""The compiled batch kernel over variants for PVP sweeps (issue 14): the same numbers as the per-variant path.

The per-variant path is :func:`damperlab.analysis.characteristics.pvp_from_model` (two full sines per
frequency from rest, RK4 at the model's step, the parabola fit of the last cycle's peaks). The batch starts
each job at the velocity reversal before its peak and integrates with the adaptive Dormand-Prince pair at
rtol = 1e-8 (see damperlab.sweep.batch). Tolerance: 1e-7 of the largest |F|. Measured: 3e-9 on the thesis'
damper (the per-variant RK4's own error against h = 1e-6 s is 3.4e-9 NRMS, README), so the bound has a
margin of 30 while a wrong window, weight, phase or start state shows at 1e-4 or more (starting a tenth of a
cycle before the reversal already moves the forces by 7e-7, starting in the stroke by 1e-2).
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from damperlab.analysis.characteristics import pvp_from_model
from damperlab.params import load_damper
from damperlab.sweep import make_design, parse_vary, sweep
from damperlab.sweep.batch import SWEEP_RTOL, peak_windows, pvp_batch
from damperlab.sweep.tasks import parse_task, run_batch
from damperlab.sweep.variants import variant_params

FREQS = (0.5, 1.3, 2.5)
TOL = 1e-7          # of the largest |F|; see the module docstring


def _per_variant(params, freqs=FREQS, cycles=2):
    pvp = pvp_from_model(params, freqs, cycles=cycles)
    return pvp.F.reshape(-1, 2), pvp.v_peak.reshape(-1, 2)


def _unsteadiness(params, freqs=FREQS):
    """How far the per-variant two-cycle PVP is from its four-cycle one (measured 1e-9 .. 1e-8 of |F| on the
    bundled sets at any bleed setting, now that the RK4 kernel substeps through the open bleed's stiff mode; it
    was 1e-3 at n_c = 40 and 16 bar when RK4 ran beyond its stability limit there and lost oil mass).
    """
    return np.abs(_per_variant(params, freqs)[0] - _per_variant(params, freqs, cycles=4)[0]).max()


@pytest.mark.parametrize("damper, overrides", [
    ("tfx-baseline", [{"n_c": 0}, {"n_c": 3, "p_gas0": 16e5}, {"p_gas0": 8e5}]),
    ("ifp-representative", [{}, {"n_c": 0}]),
    ("twin-tube-representative", [{}, {"n_c": 0}]),
    ("remote-reservoir-representative", [{}, {"n_lsc": 0, "n_hsr": 0}]),
])
def test_the_batch_gives_the_per_variant_pvp_for_every_damper_type(damper, overrides):
    variants = [load_damper(damper, ov) for ov in overrides]
    r = pvp_batch(variants, FREQS, check=True)
    ref = [_per_variant(p) for p in variants]
    F_ref = np.array([f for f, _ in ref])
    scale = np.abs(F_ref).max()
    assert np.abs(r["F_N"] - F_ref).max() <= TOL * scale
    # |v| at the vertex: the sine's own velocity against the recorded one (round-off of the rotations, 1e-12)
    np.testing.assert_allclose(r["v_peak_mps"], np.array([v for _, v in ref]), rtol=1e-9)
    # the steady-cycle check: started half a cycle earlier, the same forces
    assert r["check_max_rel"] <= TOL
    assert (r["status"] != 1).all() and (r["status"] != 3).all()


def test_with_the_bleed_far_open_the_batch_is_the_per_variant_pvp_and_steady():
    # the open bleed's stiff mode (an eigenvalue of -1.4e5 .. -5e5 1/s at rest) put RK4 at 1e-4 s beyond its
    # stability limit: the per-variant path lost oil cycle by cycle and was 3.7e-3 of |F| from the batch after
    # two cycles, 2.6e-2 after 32. With the kernel's substeps it is the batch's after 2 and 8 cycles
    # (measured 7.8e-9 and 7.3e-9 at 0.25, 1, 2.5 Hz), so the batch's steady-cycle argument holds here too
    p = load_damper("tfx-baseline", {"n_c": 40, "p_gas0": 16e5})
    r = pvp_batch([p], FREQS, check=True)
    scale = np.abs(r["F_N"]).max()
    for cycles in (2, 8):
        F, _ = _per_variant(p, cycles=cycles)
        assert np.abs(r["F_N"][0] - F).max() <= TOL * scale, cycles
    assert r["check_max_rel"] <= TOL


def test_the_fixed_step_batch_at_the_per_variant_step_reproduces_it_to_round_off():
    p = load_damper("tfx-baseline", {"n_c": 7})
    r = pvp_batch([p], (1.0, 2.5), rtol=None)          # RK4 at the model's 1e-4 s, started at the reversals
    F_ref, _ = _per_variant(p, (1.0, 2.5))
    # same scheme and step; what differs is the start (the reversal instead of the run's start) and the
    # rounding of the step times: 1e-10 of the force range (measured 2e-11 on the thesis' damper), plus the
    # step error that the two starts accumulate differently (see _unsteadiness; measured 1.4e-9 of |F| at
    # n_c = 7)
    assert np.abs(r["F_N"][0] - F_ref).max() <= 1e-9 * np.abs(F_ref).max() + _unsteadiness(p, (1.0, 2.5))


def test_the_windows_are_a_parabola_fit_the_per_variant_reader_reproduces():
    """The weights applied to a known curve give what _peak's two polyfits give on the same samples."""
    from damperlab.analysis.characteristics import _peak
    f, amp, dt = 0.7, 0.039, 1e-4
    comp, reb = peak_windows(f, amp, amp, dt, 2)
    w = 2 * np.pi * f
    every = max(1, int(round(1.0 / (f * 4000) / dt)))
    t = np.arange(int(round(2 / f / dt)) // every + 1) * every * dt
    t = t[t >= t[-1] - 1 / f * (1 - 1e-9)]
    v = amp * w * np.sin(w * t)
    F = 1e3 * np.sin(w * t) + 50 * np.sin(3 * w * t + 0.3)        # any smooth curve
    for win, k in ((comp, int(np.argmax(v))), (reb, int(np.argmin(v)))):
        v_fit, F_fit = _peak(v, F, k)
        F_w = float(np.sum(win.weights * (1e3 * np.sin(w * win.times) + 50 * np.sin(3 * w * win.times + 0.3))))
        assert F_w == pytest.approx(F_fit, rel=1e-12, abs=1e-9)
        assert win.v_peak == pytest.approx(abs(v_fit), rel=1e-12)


def test_a_sweep_batch_equals_the_per_variant_batch_and_the_engine_uses_it():
    # bleed settings n_c = 0..8, where the model's step of 1e-4 s is accurate to 1e-7 (see _unsteadiness)
    base = load_damper("tfx-baseline")
    design = make_design([parse_vary("n_c=0:8:5")])
    task = parse_task("pvp", freqs=FREQS)
    _, batched = run_batch(base, design, task, list(range(5)))
    _, single = run_batch(base, design, task, list(range(5)), batched=False)
    scale = np.abs(single["F_N"]).max()
    # the sweep's batches run at SWEEP_RTOL = 1e-6 (measured 7.5e-7 of the force range from a 1e-11 reference):
    # 2e-6 leaves that a factor 2.7; at the batch's own RTOL = 1e-8 the same comparison holds TOL
    sweep_tol = 2e-6
    assert SWEEP_RTOL == 1e-6
    err = np.abs(batched["F_N"] - single["F_N"]).max() / scale
    assert err <= sweep_tol
    tight = pvp_batch([variant_params(base, design.changes(i)) for i in range(5)], FREQS)["F_N"]
    assert np.abs(tight - single["F_N"]).max() <= TOL * scale
    assert np.abs(tight - batched["F_N"]).max() > 0.0            # the sweep did run at its own tolerance
    ds = sweep(base, ["n_c=0:8:5"], "pvp", freqs=FREQS, workers=0)
    assert np.abs(ds.F_N.values - batched["F_N"]).max() == 0.0   # the engine runs the same batches
    assert json.loads(ds.attrs["task_json"])["batch_rtol"] == SWEEP_RTOL     # recorded with the task


def test_a_batch_refuses_mixed_types_and_an_empty_list():
    from damperlab.errors import DamperlabError
    with pytest.raises(DamperlabError, match="one damper type"):
        pvp_batch([load_damper("tfx-baseline"), load_damper("twin-tube-representative")], FREQS)
    with pytest.raises(DamperlabError, match="at least one variant"):
        pvp_batch([], FREQS)
