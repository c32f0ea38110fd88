"""The half motorbike (Section 6.2, Appendix D): modes, an independent re-derivation, energy balance."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp, trapezoid

from damperlab.errors import LimitWarning
from damperlab.vehicle.dampers import LinearDamper
from damperlab.vehicle.halfbike import Formulation, HalfBike, accelerations, alpha_1, damper_length, lever
from damperlab.params.vehicle import load_vehicle
from damperlab.vehicle.ride import ride
from damperlab.vehicle.roads import RoadProfile, SpeedBump

FORMULATIONS = (Formulation.VERTICAL, Formulation.PRINTED)


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle("bmw-r1200gs-adventure")


def analytic_modes(v, formulation: Formulation) -> tuple[float, float]:
    """Undamped natural frequencies from the 2x2 eigenproblem det(K - w^2 M) = 0, written out by hand.

    About the static position (z_u = 0, alpha_2 = alpha_2_0, at rest) the velocity terms vanish and
    M = [[m_u + m_s, m_s L c], [m_s L c, m_s L^2 (c^2 + eta s^2)]] from (6.2) (eta = 1) or the
    vertical-only kinetic energy (eta = 0); K = diag(k_t, k_s (dl/dalpha_2)^2) from (6.3), since
    l = l_0 there; dl/dalpha_2 = a h sin(alpha_2 + alpha_3) / l."""
    L = v.a + v.b
    s, c = math.sin(v.alpha_2_0), math.cos(v.alpha_2_0)
    eta = 1.0 if formulation is Formulation.PRINTED else 0.0
    l0 = math.sqrt(v.a ** 2 + v.h ** 2 - 2 * v.a * v.h * math.cos(v.alpha_2_0 + v.alpha_3))
    dl = v.a * v.h * math.sin(v.alpha_2_0 + v.alpha_3) / l0
    m11, m12, m22 = v.m_u + v.m_s, v.m_s * L * c, v.m_s * L * L * (c * c + eta * s * s)
    k11, k22 = v.k_t, v.k_s * dl * dl
    # det(K - lam M) = 0: (m11 m22 - m12^2) lam^2 - (k11 m22 + k22 m11) lam + k11 k22 = 0
    qa, qb, qc = m11 * m22 - m12 ** 2, -(k11 * m22 + k22 * m11), k11 * k22
    disc = math.sqrt(qb * qb - 4 * qa * qc)
    lam = sorted(((-qb - disc) / (2 * qa), (-qb + disc) / (2 * qa)))
    return math.sqrt(lam[0]) / (2 * math.pi), math.sqrt(lam[1]) / (2 * math.pi)


@pytest.mark.parametrize("formulation, expected", [(Formulation.VERTICAL, (1.11, 14.1)),
                                                   (Formulation.PRINTED, (1.08, 10.7))])
def test_natural_frequencies_match_the_analytic_eigenproblem(vehicle, formulation, expected):
    numeric = HalfBike(vehicle, formulation).natural_frequencies()
    exact = analytic_modes(vehicle, formulation)
    # central differences with 1e-6 steps of the compiled equations: truncation ~1e-10 relative
    assert numeric == pytest.approx(exact, rel=1e-6)
    # the figures, quoted to three digits
    assert exact == pytest.approx(expected, rel=6e-3)


def test_vertical_formulation_is_near_the_thesis_modes(vehicle):
    bounce, hop = analytic_modes(vehicle, Formulation.VERTICAL)
    # Section 6.3.1: 1.1 Hz bounce and 13.7 Hz wheel hop (read off Fig. 6.10); the vertical
    # formulation gives 1.11 and 14.1 Hz, the printed (6.2) 10.7 Hz, 22 % below the thesis' hop
    assert bounce == pytest.approx(1.1, rel=0.02)
    assert hop == pytest.approx(13.7, rel=0.04)
    assert analytic_modes(vehicle, Formulation.PRINTED)[1] < 0.8 * 13.7


def test_generalised_damper_force_is_virtual_work_along_the_damper(vehicle):
    # (6.15) a F_d sin(alpha_1 - alpha_2) must equal F_d dl/dalpha_2, the virtual work of the pair of
    # forces (6.10) at the eyes (6.11)/(6.12); dl/dalpha_2 by central differences of the eye positions
    c = HalfBike(vehicle).constants()
    for deg in (0.0, 10.0, 15.0, 25.0):
        al = math.radians(deg)

        def eye_distance(a2):
            L = vehicle.a + vehicle.b
            upper = np.array([L * math.cos(a2) - vehicle.h * math.cos(vehicle.alpha_3),
                              L * math.sin(a2) + vehicle.h * math.sin(vehicle.alpha_3)])
            lower = np.array([vehicle.b * math.cos(a2), vehicle.b * math.sin(a2)])
            return float(np.linalg.norm(upper - lower))

        d = 1e-6
        dl = (eye_distance(al + d) - eye_distance(al - d)) / (2 * d)
        assert vehicle.a * math.sin(alpha_1(al, c) - al) == pytest.approx(dl, rel=1e-7)   # FD error ~1e-10
        assert lever(al, c) == pytest.approx(dl, rel=1e-7)
        assert damper_length(al, c) == pytest.approx(eye_distance(al), rel=1e-12)


# ------------------------------------------------------------------ Appendix D: independent model

def independent_rhs(vehicle, formulation, d_s, road_z):
    """Lagrange's equations (6.1) assembled numerically, sharing no code with damperlab.vehicle.

    The mass matrix is J^T m J of the point masses' positions (their Jacobians written from the
    positions by hand), the convective terms come from central differences of M, the potential
    (6.3) is differentiated numerically, and the damper's generalised force is F_d dl/dq with l the
    distance of the eyes (6.11)/(6.12)."""
    L, m_s, m_u = vehicle.a + vehicle.b, vehicle.m_s, vehicle.m_u
    horizontal = formulation is Formulation.PRINTED

    def eyes(q):
        z_u, a2 = q
        upper = np.array([L * math.cos(a2) - vehicle.h * math.cos(vehicle.alpha_3),
                          z_u + L * math.sin(a2) + vehicle.h * math.sin(vehicle.alpha_3)])
        lower = np.array([vehicle.b * math.cos(a2), z_u + vehicle.b * math.sin(a2)])
        return float(np.linalg.norm(upper - lower))

    def sprung_jacobian(q):
        # d(x_s, z_s)/d(z_u, alpha_2) of x_s = L cos(alpha_2) (printed only), z_s = z_u + L sin(alpha_2)
        a2 = q[1]
        return np.array([[0.0, -L * math.sin(a2) if horizontal else 0.0], [1.0, L * math.cos(a2)]])

    def jac(f, q, d=1e-6):
        cols = []
        for j in range(2):
            dq = np.zeros(2)
            dq[j] = d
            cols.append((np.atleast_1d(f(q + dq)) - np.atleast_1d(f(q - dq))) / (2 * d))
        return np.array(cols).T

    def mass(q):
        js = sprung_jacobian(q)
        return m_s * js.T @ js + np.diag([m_u, 0.0])

    l0 = eyes(np.array([0.0, vehicle.alpha_2_0]))

    def potential(q, zr):
        return 0.5 * vehicle.k_t * (zr - q[0]) ** 2 + 0.5 * vehicle.k_s * (l0 - eyes(q)) ** 2

    def rhs(t, y):
        q, qd = y[:2], y[2:]
        zr = road_z(t)
        M = mass(q)
        d = 1e-6
        dM = [(mass(q + d * e) - mass(q - d * e)) / (2 * d) for e in np.eye(2)]
        mdot_qd = sum(dM[k] * qd[k] for k in range(2)) @ qd
        dT_dq = np.array([0.5 * qd @ dM[k] @ qd for k in range(2)])
        dV = jac(lambda qq: potential(qq, zr), q)[0]
        dl = jac(eyes, q)[0]
        ldot = dl @ qd
        Q = -d_s * ldot * dl                      # F_d = -d_s l', generalised force F_d dl/dq
        qdd = np.linalg.solve(M, Q - dV - mdot_qd + dT_dq)
        return np.concatenate([qd, qdd])

    return rhs


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_appendix_d_step_response_vaf(vehicle, formulation):
    # Appendix D: a 50 mm step, the Lagrange equations against an independent model; the thesis
    # reports VAF = 99.94 % on the sprung acceleration. The step rises over 0.1 m (raised cosine)
    # so both integrators see a smooth input; 10 m/s, 1.5 s.
    speed, d_s = 10.0, 4340.0
    dx = 1e-4

    def road_z(t):                                              # exact raised-cosine step
        sx = min(max((speed * t - 2.0) / 0.1, 0.0), 1.0)
        return 0.05 * 0.5 * (1 - math.cos(math.pi * sx))

    x = np.arange(0, 15.0 + dx, dx)
    z = np.array([road_z(xi / speed) for xi in x])              # the same road sampled for the ride
    bike = HalfBike(vehicle, formulation)
    # the 50 mm step at 36 km/h lifts the tyre off (1.97 % / 3.67 % of the ride): said, and the independent
    # right-hand side below has the same linear tyre, so the comparison holds through it
    with pytest.warns(LimitWarning, match="tyre lift-off"):
        res = ride(bike, RoadProfile("step", z, dx), speed, LinearDamper(d_s), dt=2e-4, progress=False)
    t_ref = res.t[::5][: int(1.2 / 1e-3)]                       # every 1 ms up to 1.2 s
    rhs = independent_rhs(vehicle, formulation, d_s, road_z)
    sol = solve_ivp(rhs, (0.0, t_ref[-1]), [0.0, vehicle.alpha_2_0, 0.0, 0.0], t_eval=t_ref, method="DOP853",
                    rtol=1e-8, atol=1e-10, max_step=5e-3)
    assert sol.success
    L = vehicle.a + vehicle.b
    acc_ref = np.array([(f := rhs(t, y))[2] + L * (f[3] * math.cos(y[1]) - y[3] ** 2 * math.sin(y[1]))
                        for t, y in zip(sol.t, sol.y.T)])
    acc = res.ddz_s[::5][: len(t_ref)]
    vaf = (1 - np.var(acc_ref - acc) / np.var(acc_ref)) * 100
    # the thesis' 99.94 % compared two tools; here two accurate integrations of the same physics
    # differ by RK4's error at 0.2 ms (~1e-8 relative; measured var ratio ~1e-15): VAF > 99.9999 %
    # (var ratio < 1e-6, i.e. an RMS difference below 0.1 %) still leaves a wide margin
    assert vaf > 99.9999
    assert np.abs(acc_ref).max() > 2.0                          # a real response: peak above 0.2 g


# ------------------------------------------------------------------ energy balance

@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_energy_balance_linear_damper(vehicle, formulation):
    # work of the tyre force on the road, int k_t (z_r - z_u) z_r' dt, equals the damper's
    # dissipation int d_s l'^2 dt plus the change of T + V, (6.2)/(6.3) with that formulation's T.
    # A fine speed-bump profile (dx = 0.1 mm) keeps z_r' smooth for the trapezoidal integrals.
    d_s, speed = 4340.0, 30 / 3.6
    bike = HalfBike(vehicle, formulation)
    res = ride(bike, SpeedBump(dx=1e-4), speed, LinearDamper(d_s), dt=2.5e-4, progress=False)
    t, z_u, al, dz_u, dal, z_r, l = res.t, res.z_u, res.alpha_2, res.dz_u, res.dalpha_2, res.z_r, res.l
    L = vehicle.a + vehicle.b
    l0 = bike.l0
    dz_s = dz_u + L * np.cos(al) * dal
    dx_s = -L * np.sin(al) * dal if formulation is Formulation.PRINTED else 0.0 * dal
    energy = (0.5 * vehicle.m_u * dz_u ** 2 + 0.5 * vehicle.m_s * (dz_s ** 2 + dx_s ** 2)
              + 0.5 * vehicle.k_t * (z_r - z_u) ** 2 + 0.5 * vehicle.k_s * (l0 - l) ** 2)
    dz_r = np.gradient(z_r, t)
    tyre_work = trapezoid(vehicle.k_t * (z_r - z_u) * dz_r, t)
    ldot = np.gradient(l, t)
    dissipated = trapezoid(d_s * ldot ** 2, t)
    assert dissipated == pytest.approx(trapezoid(d_s * res.v ** 2, t), rel=1e-4)   # x' = -l' (sampled)
    assert dissipated > 0.3 * tyre_work > 0                                           # not a trivial case
    # trapezoid and np.gradient are second order: measured residual 7e-6 (vertical) and 1e-5
    # (printed) of the tyre work at 0.25 ms, 1e-4 and 1.6e-4 at 1 ms; 1e-4 leaves a 10x margin
    assert tyre_work == pytest.approx(dissipated + energy[-1] - energy[0], rel=1e-4)


def test_accelerations_are_zero_at_the_static_position(vehicle):
    # the spring's free length makes alpha_2_0 the static position of (6.3): no gravity, no force
    for formulation in FORMULATIONS:
        c = HalfBike(vehicle, formulation).constants()
        ddz, dda = accelerations(0.0, vehicle.alpha_2_0, 0.0, 0.0, 0.0, 0.0, c)
        assert abs(ddz) < 1e-12 and abs(dda) < 1e-12
