"""Shim bending stress at the clamp (issue 23, item 4): sigma_r = 6 M_r / t^2, M_r = -D w''(b), from Appendix B's
plate solution, checked against a beam limit, against the deflected shapes, and for linearity and growth in dp."""
from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from damperlab.cli import main
from damperlab.excitation import Sine
from damperlab.params.stack import params_stack
from damperlab.params import load_stack
from damperlab.params.stackfile import list_bundled_stacks
from damperlab.physics.plate import annular_plate_deflection, clamp_curvature
from damperlab.physics.shimstack import clamp_stress, preload_pressure, solve_stack
from damperlab.solve import simulate
from damperlab.physics.shimstack_contact import solve_contact

E, NU = 206e9, 0.30


def _D(t):
    return E * t ** 3 / (12 * (1 - NU * NU))


def test_a_narrow_ring_is_a_cantilever_at_its_clamp():
    # b/a -> 1: the annulus is a short cantilever strip, the moment at the root statically determinate:
    # M = P (a - b) / (2 pi b) per unit length for a ring load P at the rim. At b/a = 0.99 the plate's curvature
    # terms of order (a - b)/b are 1 %: 1 % tolerance (measured 0.15 % at b/a = 0.99)
    b, t = 5e-3, 0.2e-3
    a = b / 0.99
    w2 = clamp_curvature(b, a, _D(t), NU, ring_radii=np.array([a]))[0]
    assert -_D(t) * w2 == pytest.approx(-(a - b) / (2 * math.pi * b), rel=1e-2)


@pytest.mark.parametrize("load", [{"ring_radius": 12e-3}, {"ring_radius": 15e-3}, {"pressure_from": 8e-3}])
def test_the_clamp_curvature_is_the_deflections_second_derivative(load):
    # w(b + h) = w''(b) h^2 / 2 + O(h^3) since w = w' = 0 at the clamp: a quartic fit of the deflection over the
    # first 0.2 % of the span gives w''(b) to the fit's truncation (measured 1e-8 and less); 1e-6
    b, a, t = 6e-3, 15e-3, 0.25e-3
    h = np.linspace(0.0, 0.002 * (a - b), 41)
    w = annular_plate_deflection(b + h, b, a, _D(t), NU, **load)
    fit = 2 * np.polyfit(h, w, 4)[-3]
    kw = {"ring_radii": np.array([load["ring_radius"]])} if "ring_radius" in load else load
    assert clamp_curvature(b, a, _D(t), NU, **kw)[0] == pytest.approx(fit, rel=1e-6)


def _fitted_clamp_stress(r, w, D, t, part=0.002):
    """sigma_r = -6 D w''(b) / t^2 with w''(b) from a quartic fit of w over the first *part* of the radii given."""
    span = r[-1] - r[0]
    x = (r - r[0]) / span                       # fitted in the span's units: a well-conditioned Vandermonde
    m = x <= part * (1 + 1e-9)
    return -6 * D * 2 * np.polyfit(x[m], w[m], 4)[-3] / span ** 2 / t ** 2


@pytest.mark.parametrize("name", list_bundled_stacks())
def test_every_shims_clamp_stress_is_that_of_its_deflected_shape(name):
    # the stress from the loads (pressure and contact forces, plate.clamp_curvature) against the curvature of each
    # shim's deflected shape at the clamp, fitted (the deflection function, not the curvature's algebra).
    # Line contacts: the shapes solve_stack returns, at 20001 radii. Distributed contact: each shim's shape
    # rebuilt from the contact solution's forces with annular_plate_deflection at fine radii near the clamp.
    # 1e-4 of the stack's largest stress: the fit's error (measured 2.4e-7 and less)
    st = dataclasses.replace(load_stack(name), contact="line")
    sol = solve_stack(st, 1e6, points=20001)
    D = st.rigidities()
    for j, (r, w) in enumerate(sol.shapes):
        sigma = _fitted_clamp_stress(r, w, D[j], st.shims[j].thickness)
        assert sol.clamp_stresses[j] == pytest.approx(sigma, abs=1e-4 * sol.clamp_stress_max)
    dist = dataclasses.replace(st, contact="distributed")
    sol = solve_stack(dist, 1e6)
    cs = solve_contact(dist, 1e6)
    b = st.clamp_radius
    for j, shim in enumerate(st.shims):
        r = b + np.linspace(0.0, 0.002 * (shim.radius - b), 41)
        w = 1e6 * annular_plate_deflection(r, b, shim.radius, D[j], st.nu, pressure_from=st.seat_radius) if j == 0 \
            else np.zeros_like(r)
        for lo, up, rad, f in cs.contacts:          # a contact force pushes its lower shim down, its upper up
            if j in (lo, up):
                w = w + (f if j == up else -f) * annular_plate_deflection(r, b, shim.radius, D[j], st.nu,
                                                                          ring_radius=min(rad, shim.radius))
        sigma = _fitted_clamp_stress(r, w, D[j], shim.thickness, part=1.0)
        assert sol.clamp_stresses[j] == pytest.approx(sigma, abs=1e-4 * sol.clamp_stress_max)
    assert sol.clamp_stress_max == np.max(np.abs(sol.clamp_stresses)) > 0


@pytest.mark.parametrize("name", list_bundled_stacks())
def test_the_stress_rises_with_dp_and_is_linear_in_the_line_model(name):
    line = dataclasses.replace(load_stack(name), contact="line")
    s1, s2 = solve_stack(line, 1e6), solve_stack(line, 2e6)
    np.testing.assert_allclose(s2.clamp_stresses, 2 * s1.clamp_stresses, rtol=1e-10, atol=1e-9 * s2.clamp_stress_max)
    # unilateral contact (gaps of a crossover, shims that part) is not linear, but the largest stress still grows
    dist = dataclasses.replace(load_stack(name), contact="distributed")
    peaks = [solve_stack(dist, dp).clamp_stress_max for dp in (0.25e6, 0.5e6, 1e6, 2e6, 4e6)]
    assert all(b > a for a, b in zip(peaks, peaks[1:], strict=False)), peaks


def test_the_shimstack_command_reports_the_clamp_stress(capsys):
    assert main(["shimstack", "tfx-baseline-compression", "--dp", "2 MPa", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["clamp_stress_max_Pa"] == pytest.approx(max(abs(r["clamp_stress_Pa"]) for r in out["shims"]))
    # 2 MPa on the baseline's compression stack: about 2 GPa at the clamp, beyond spring steel's yield (issue 23)
    assert 1.5e9 < out["clamp_stress_max_Pa"] < 2.5e9


def test_a_run_records_each_stacks_clamp_stress_and_the_summary_its_largest(baseline):
    # the columns against solve_stack at the same pressure differences: the stress of the shape the stack takes
    # there (the dished seat: the lift-off shape's below the cracking pressure); 1e-9: one solve scaled against another
    res = simulate(baseline, Sine(2.0, baseline.x_max / 2, cycles=1))
    dp = {"compression": res.p_c - res.p_r, "rebound": res.p_r - res.p_c}
    for d, col in (("compression", "sigma_clamp_c_Pa"), ("rebound", "sigma_clamp_r_Pa")):
        stack = params_stack(baseline, d)
        sigma = res.data[:, res.columns.index(col)]
        dp_pre = preload_pressure(stack)
        for i in np.linspace(0, res.t.size - 1, 7).astype(int):
            want = solve_stack(stack, max(dp[d][i], dp_pre)).clamp_stress_max if max(dp[d][i], dp_pre) > 0 else 0.0
            assert sigma[i] == pytest.approx(want, rel=1e-9, abs=1e-6)
    assert res.summary()["shim_stress_max_Pa"] == pytest.approx(
        max(res.data[:, res.columns.index(c)].max() for c in ("sigma_clamp_c_Pa", "sigma_clamp_r_Pa")))


def test_the_bundled_baselines_shims_are_beyond_yield_as_issue_23_found(baseline):
    # issue 23 measured 4.0 GPa at 4 Hz full stroke and 1.6 GPa from the dished seat alone on tfx-baseline,
    # against spring steel's 1.3-1.8 GPa: this model gives the same (the re-chosen sets of the issue will not)
    rebound = params_stack(baseline, "rebound")
    at_rest = clamp_stress(rebound, 0.0)
    assert 1.5e9 < at_rest < 1.8e9 and at_rest > rebound.sigma_yield == 1.3e9
    res = simulate(baseline, Sine(4.08, baseline.x_max / 2, cycles=2))
    assert 3.5e9 < res.summary()["shim_stress_max_Pa"] < 4.5e9
