"""Large shim deflections (Section 7.2): von Karman solve against an independent energy (Ritz) minimisation."""
import numpy as np
import pytest
from numpy.polynomial.legendre import leggauss
from scipy.optimize import minimize

from damperlab.params import load_damper
from damperlab.params.stack import Stack, params_stack
from damperlab.physics.plate import annular_plate_deflection
from damperlab.physics.shimstack import stack_stiffness
from damperlab.physics.shimstack_large import shim_large_deflection, stack_large_deflection, von_karman_sweep

NU = 0.3


def ritz_tip(beta, xp, nu, P, K=8):
    """Tip W = y/t minimising the von Karman energy of the shim, written from scratch (no ODEs).

    Non-dimensional energy (x = r/a, W = w/t, U = u a/t^2, P = dp a^4/(D t)), per pi D t^2/a^2:
    int [W''^2 + (W'/x)^2 + 2 nu W'' W'/x] x dx + 12 int [e_r^2 + e_t^2 + 2 nu e_r e_t] x dx - 2 P int_xp^1 W x dx,
    e_r = U' + W'^2/2, e_t = U/x. Polynomials in s = (x - beta)/(1 - beta) satisfy w = w' = u = 0 at the
    clamp; the free-edge conditions are natural ones of the energy and are not imposed.
    """
    L = 1 - beta
    g, wq = leggauss(24)
    xs, ws, loaded = [], [], []
    for lo, hi, on in ((beta, xp, 0.0), (xp, 1.0, 1.0)):      # split at r_p: the load starts there
        xs.append(0.5 * (hi - lo) * g + 0.5 * (hi + lo))
        ws.append(0.5 * (hi - lo) * wq)
        loaded.append(np.full(g.size, on))
    x, wt, load = np.concatenate(xs), np.concatenate(ws), np.concatenate(loaded)
    s = (x - beta) / L
    kw, ku = np.arange(2, K + 2), np.arange(1, K + 1)
    Bw, Bw1 = s[:, None] ** kw, kw * s[:, None] ** (kw - 1) / L
    Bw2 = kw * (kw - 1) * s[:, None] ** (kw - 2) / L ** 2
    Bu, Bu1 = s[:, None] ** ku, ku * s[:, None] ** (ku - 1) / L

    def energy(q):
        c, d = q[:K], q[K:]
        W, W1, W2, U, U1 = Bw @ c, Bw1 @ c, Bw2 @ c, Bu @ d, Bu1 @ d
        er, et = U1 + 0.5 * W1 ** 2, U / x
        e = (W2 ** 2 + (W1 / x) ** 2 + 2 * nu * W2 * W1 / x) + 12 * (er ** 2 + et ** 2 + 2 * nu * er * et) \
            - 2 * P * W * load
        return np.sum(e * x * wt)

    res = minimize(energy, np.zeros(2 * K), method="BFGS", options={"gtol": 1e-10, "maxiter": 5000})
    return float(np.sum(res.x[:K]))                             # W at s = 1


@pytest.mark.parametrize("beta, xp", [(0.6, 0.7), (0.7, 0.75)])     # the bundled compression / rebound shims
def test_von_karman_tip_agrees_with_energy_minimisation(beta, xp):
    unit = float(annular_plate_deflection(1.0, beta, 1.0, 1.0, NU, pressure_from=xp))
    P = np.array([0.05, 1.0, 2.0]) / unit                        # linear lifts of 0.05, 1 and 2 thicknesses
    lin, nonlin = von_karman_sweep(beta, xp, NU, np.linspace(P[0], P[-1], 20))
    lin_p, nonlin_p = von_karman_sweep(beta, xp, NU, P)
    np.testing.assert_allclose(lin_p, [0.05, 1.0, 2.0], rtol=1e-12)
    for Pi, w in zip(P, nonlin_p):
        assert w == pytest.approx(ritz_tip(beta, xp, NU, Pi), rel=1e-4)   # Ritz K = 8 converged to ~1e-6
    assert nonlin[-1] == pytest.approx(nonlin_p[-1], rel=1e-5)      # continuation path does not matter
    assert np.all(nonlin < lin) and np.all(np.diff(nonlin) > 0)    # membrane forces stiffen, lift still grows


def test_linear_limit_and_quadratic_onset():
    beta, xp = 0.6, 0.7
    unit = float(annular_plate_deflection(1.0, beta, 1.0, 1.0, NU, pressure_from=xp))
    lin, nonlin = von_karman_sweep(beta, xp, NU, np.array([0.01, 0.1, 0.2]) / unit)
    err = lin / nonlin - 1
    assert err[0] == pytest.approx(0.0, abs=2e-5)                  # small lifts: the Appendix B solution
    # leading correction ~ (y/t)^2 (the membrane force is quadratic in w, its effect on w cubic)
    assert err[2] / err[1] == pytest.approx(4.0, rel=0.03)          # 3 %: the next term is O((y/t)^4)


def test_estimate_depends_on_geometry_not_on_thickness_or_modulus():
    a = shim_large_deflection(9e-3, 10.5e-3, 15e-3, 0.25e-3, 206e9, NU, points=12)
    b = shim_large_deflection(9e-3, 10.5e-3, 15e-3, 0.10e-3, 70e9, NU, points=12)
    np.testing.assert_allclose(a.nonlinear, b.nonlinear, rtol=1e-6)      # solver tolerance 1e-6
    assert a.pressures[-1] / b.pressures[-1] == pytest.approx(206 / 70 * 2.5 ** 4, rel=1e-9)   # dp ~ E t^4
    # at one thickness the linear theory overestimates the lift by a few to ~10 % (Section 7.2: "about one
    # thickness"); 5 % is reached between half and one thickness for this wide annulus (a/b = 1.67)
    assert 0.05 < a.error_at_lift(1.0) < 0.15
    assert 0.5 < a.lift_at_error(0.05) < 1.0


def test_stack_estimate_rescales_the_pressure():
    stack = params_stack(load_damper("tfx-baseline"), "compression")
    est = stack_large_deflection(stack, points=6)
    single = shim_large_deflection(stack.clamp_radius, stack.seat_radius, stack.shims[0].radius,
                                   stack.shims[0].thickness, stack.E, stack.nu, points=6)
    np.testing.assert_allclose(est.nonlinear, single.nonlinear, rtol=1e-12)
    # the 8-shim stack reaches the same linear lift at a pressure higher by its stiffness ratio
    alone = Stack(stack.clamp_radius, stack.seat_radius, stack.shims[:1], E=stack.E, nu=stack.nu)
    ratio = stack_stiffness(stack, 1.0) / stack_stiffness(alone, 1.0)
    np.testing.assert_allclose(est.pressures / single.pressures, ratio, rtol=1e-9)
