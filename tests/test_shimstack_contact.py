"""Distributed shim contact and the crossover (ring) shim (issue 11): plate-theory limits, not calibrations."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from damperlab.errors import DamperlabError
from damperlab.params.stack import Shim, Stack
from damperlab.physics.shimstack import solve_stack, unit_lift
from damperlab.physics.shimstack_contact import crossover_indices, solve_contact, two_stage_lift
from damperlab.physics.valves import OrificeGapValve

B, RP = 4e-3, 6.2e-3


def _stack(shims, **kw):
    return Stack(B, RP, tuple(Shim(r * 1e-3, t * 1e-3) for r, t in shims), **kw)


def _max_overlap(sol_shapes, stack, n=400):
    worst = 0.0
    for j in range(stack.k - 1):
        x = np.linspace(stack.clamp_radius, min(stack.shims[j].radius, stack.shims[j + 1].radius), n)
        worst = max(worst, float(np.max(np.interp(x, *sol_shapes[j]) - np.interp(x, *sol_shapes[j + 1]))))
    return worst


@pytest.mark.parametrize("n", [2, 3])
def test_equal_shims_in_full_contact_bend_as_one_plate_of_n_times_the_rigidity(n):
    # n equal frictionless plates kept in contact deflect alike everywhere, so they act as one plate of rigidity
    # n D: the lift is exactly 1/n of one shim's (an exact solution of the contact problem: the contact pressure
    # dp (n-1)/n ... dp/n is >= 0). The discrete ring contacts at 24 radii reproduce it to 0.1 %
    # (measured 0.03 % for n = 2, 0.05 % for n = 3).
    one = unit_lift(_stack([(10, 0.3)]))
    many = _stack([(10, 0.3)] * n)
    assert unit_lift(many) * n / one == pytest.approx(1.0, rel=1e-3)
    sol = solve_contact(many, 1e6)
    tip = sol.tip_deflections[0]
    # and the shapes coincide: every shim within 0.5 % of the tip lift of the bottom one, all along the radius
    for rr, w in sol.shapes[1:]:
        assert np.max(np.abs(w - np.interp(rr, *sol.shapes[0]))) < 5e-3 * tip


def test_distributed_contact_never_lets_a_shim_pass_through_the_one_above():
    # the bundled thesis stack (12 shims, line contacts of Appendix B) bulges through the shim above by a
    # sizeable share of its lift; with distributed contact the largest overlap between the solved radii stays
    # below 1e-3 of the tip lift (measured 7e-5: the plates are smooth between contact radii)
    line = Stack.from_file("tfx-baseline-thesis-rebound")
    assert line.contact == "line"
    dist = dataclasses.replace(line, contact="distributed")
    s_line, s_dist = solve_stack(line, 1e6), solve_stack(dist, 1e6)
    assert s_line.overlaps.max() > 0.2 * s_line.tip_deflection      # the thesis' model: 47 % of the lift
    assert _max_overlap(s_dist.shapes, dist) < 1e-3 * s_dist.tip_deflection
    assert np.all(s_dist.contact_forces >= 0.0)                       # unilateral: contacts only push
    # more contact can only stiffen the stack (a constrained minimum of the same energy), and only a little
    assert s_dist.tip_deflection <= s_line.tip_deflection
    assert s_dist.tip_deflection == pytest.approx(s_line.tip_deflection, rel=0.01)   # measured -0.13 %


def test_without_a_gap_the_lift_is_linear_in_dp():
    # no crossover: the contact problem is homogeneous, the contact set does not change with dp > 0, so
    # y(3 dp) = 3 y(dp) to the active-set solve's tolerance (1e-6; measured below 1e-12)
    st = Stack.from_file("tfx-baseline-rebound")
    assert not crossover_indices(st)
    y1, y3 = (solve_contact(st, dp).tip_deflections[0] for dp in (1e6, 3e6))
    assert y3 == pytest.approx(3 * y1, rel=1e-6)


LOWER = [(10, 0.25), (10, 0.25)]
UPPER = [(10, 0.3), (9, 0.3)]
T_X = 0.15


def test_crossover_limits_of_plate_theory():
    # a crossover of radius r_x just above the clamp: it transmits (almost) nothing below the knee, so stage 1
    # is the stack without the upper part; far above the knee the gap is closed and the increment is that of
    # the stack without the crossover (lower + upper in contact). Tolerances 2 %: the crossover ring at
    # r_x = b + 0.05 mm still carries a little (measured 0.9 % stiffer), and stage 2 is a secant between 4 and 8
    # knee pressures where the contact set still grows slightly (measured 1.1 %).
    st = _stack(LOWER + [(B * 1e3 + 0.05, T_X)] + UPPER)
    assert crossover_indices(st) == [2]
    ts = two_stage_lift(st)
    u_lower = unit_lift(_stack(LOWER))
    u_closed = unit_lift(_stack(LOWER + UPPER))
    assert ts.u1 == pytest.approx(u_lower, rel=0.02)
    assert ts.u2 == pytest.approx(u_closed, rel=0.02)
    # the knee: the lower part's rim (equal radii: the bottom shim's tip) has deflected by the crossover's
    # thickness; exact up to the ring's small share (0.5 %)
    assert ts.y_knee == pytest.approx(T_X * 1e-3, rel=5e-3)
    # below the knee the lift is linear (the contact set is fixed), and the upper part is unloaded; 1e-5: the
    # active-set solve stops at a penetration tolerance of 1e-10 of the lift over nearly dependent contact
    # radii next to the clamp (measured 2e-6)
    below = solve_contact(st, 0.9 * ts.dp_knee)
    assert below.tip_deflections[0] == pytest.approx(0.9 * ts.dp_knee * ts.u1, rel=1e-5)
    assert not any((lo, up) == (1, 3) for lo, up, _, _ in below.contacts)      # the gap is still open
    above = solve_contact(st, 2.0 * ts.dp_knee)
    assert any((lo, up) == (1, 3) for lo, up, _, _ in above.contacts)           # and closed above the knee


def test_a_wider_crossover_stiffens_the_first_stage_and_the_second_stays_stiffer():
    # moving the ring out from the clamp lets the upper part take load through it before the gap closes:
    # stage 1 stiffer than the lower part alone, and still softer than stage 2
    u_lower = unit_lift(_stack(LOWER))
    prev = u_lower
    for rx in (4.5, 6.0):
        ts = two_stage_lift(_stack(LOWER + [(rx, T_X)] + UPPER))
        assert ts.u1 < prev
        assert ts.u2 < ts.u1
        prev = ts.u1


def test_orifice_gap_valve_two_stage_lift():
    # the valve law's lift: (B.6) below the knee, the second stage's slope above it
    v = OrificeGapValve(3, 4e-3, 12e-3, 20e-3, 380e3, y_knee=0.1e-3, knee_ratio=0.4)
    a = v.a_v
    dp_k = 0.1e-3 * 380e3 / a
    _, y_lo = v.flow(0.5 * dp_k, 890.0, 0.02)
    _, y_hi = v.flow(2.0 * dp_k, 890.0, 0.02)
    assert y_lo == pytest.approx(0.5 * dp_k * a / 380e3, rel=1e-12)
    assert y_hi == pytest.approx(0.1e-3 + 0.4 * dp_k * a / 380e3, rel=1e-12)


def test_crossover_set_runs_on_the_bounded_law_only():
    from damperlab.models.piston_core import piston_valves
    from damperlab.params import load_damper
    from pathlib import Path
    p = load_damper(Path(__file__).resolve().parents[1] / "examples" / "tfx-baseline-crossover.toml")
    _, vr = piston_valves(p)
    assert math.isfinite(vr.y_knee) and 0.0 < vr.knee_ratio < 1.0
    with pytest.raises(DamperlabError, match="crossover"):
        piston_valves(p.replace(loss_model="thesis-correlations"))
