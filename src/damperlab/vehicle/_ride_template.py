"""TEMPLATE of the physical-damper ride kernels (expanded per damper model by damperlab.solve.codegen).

- ``ride_physical_single``: vehicle (z_u, alpha_2, z_u', alpha_2') and the damper's states as one system,
  fixed-step RK4 at the damper's step (Section 6.2.4).
- ``ride_physical_subcycled``: vehicle RK4 at H, damper RK4 at H/nsub inside each step along cubic
  Hermite kinematics (Section 7.2's time-subcycling; see damperlab.vehicle.integrators).

The damper states are y0, y1, ...; the output records the first two (the chamber pressures p_r, p_c
of every bundled type) in the columns p_r_Pa, p_c_Pa. A state the model clamps (cavitation) is counted
in stats (first time, 1 + index, count).
"""
import math

import numba

from damperlab.vehicle.halfbike import accelerations
from damperlab.vehicle.integrators import (BAD, CAV_CHAMBER, CAV_COUNT, CAV_T, L_EXT, F_STATIC, _arm_kinematics,
                                           _forced_deriv, _record, _vehicle_step, kinematics, road_height)
from MODEL_MODULE import clamp as m_clamp
from MODEL_MODULE import force as m_force
from MODEL_MODULE import rhs as m_rhs


@numba.njit(cache=True)
def _phys_deriv(t, z_u, al, dz_u, dal, {Y}, vc, road, dx, speed, dpar, dc):
    x, v = kinematics(al, dal, vc, dpar[L_EXT])
    f = m_force(x, v, {Y}, dc)
    f_d = -(f - dpar[F_STATIC])
    zr = road_height(t, speed, road, dx)
    ddz, dda = accelerations(z_u, al, dz_u, dal, zr, f_d, vc)
    k = m_rhs(x, v, {Y}, dc)
    return ddz, dda, k, zr, x, v, f, f_d


@numba.njit(cache=True)
def _pressures(p):
    """The two recorded damper states (p_r, p_c); a one-state model records 0 for the second."""
    if p.shape[0] > 1:
        return p[0], p[1]
    return p[0], 0.0


@numba.njit(cache=True)
def record_physical(out, row, t, y, p, vc, road, dx, speed, dpar, dc):
    ddz, dda, _, zr, x, v, f, f_d = _phys_deriv(t, y[0], y[1], y[2], y[3], @(p[$]), vc, road, dx, speed, dpar, dc)
    pr, pc = _pressures(p)
    _record(out, row, t, y[0], y[1], y[2], y[3], zr, ddz, dda, x, v, f, f_d, pr, pc, vc)


@numba.njit(cache=True)
def _hold(t, stats, {Y}, dc):
    {Y}, which = m_clamp({Y}, dc)
    if which:
        if stats[CAV_T] < 0.0:
            stats[CAV_T] = t
            stats[CAV_CHAMBER] = which
        stats[CAV_COUNT] += 1.0
    return {Y}


@numba.njit(cache=True)
def ride_physical_single(y, p, n0, nsteps, h, every, vc, road, dx, speed, dpar, dc, out, row0, stats):
    """RK4 of the vehicle and damper states at step h."""
    z_u, al, dz_u, dal = y[0], y[1], y[2], y[3]
    y$ = p[$]  #@each
    row = row0
    for n in range(n0, n0 + nsteps):
        t = n * h
        a1z, a1a, k1, _, _, _, _, _ = _phys_deriv(t, z_u, al, dz_u, dal, {Y}, vc, road, dx, speed, dpar, dc)
        z2, l2, dz2, dl2 = z_u + 0.5 * h * dz_u, al + 0.5 * h * dal, dz_u + 0.5 * h * a1z, dal + 0.5 * h * a1a
        a2z, a2a, k2, _, _, _, _, _ = _phys_deriv(t + 0.5 * h, z2, l2, dz2, dl2, @(y$ + 0.5 * h * k1[$]), vc, road,
                                                  dx, speed, dpar, dc)
        z3, l3, dz3, dl3 = z_u + 0.5 * h * dz2, al + 0.5 * h * dl2, dz_u + 0.5 * h * a2z, dal + 0.5 * h * a2a
        a3z, a3a, k3, _, _, _, _, _ = _phys_deriv(t + 0.5 * h, z3, l3, dz3, dl3, @(y$ + 0.5 * h * k2[$]), vc, road,
                                                  dx, speed, dpar, dc)
        z4, l4, dz4, dl4 = z_u + h * dz3, al + h * dl3, dz_u + h * a3z, dal + h * a3a
        a4z, a4a, k4, _, _, _, _, _ = _phys_deriv(t + h, z4, l4, dz4, dl4, @(y$ + h * k3[$]), vc, road, dx, speed,
                                                  dpar, dc)
        z_u += h / 6.0 * (dz_u + 2.0 * dz2 + 2.0 * dz3 + dz4)
        al += h / 6.0 * (dal + 2.0 * dl2 + 2.0 * dl3 + dl4)
        dz_u += h / 6.0 * (a1z + 2.0 * a2z + 2.0 * a3z + a4z)
        dal += h / 6.0 * (a1a + 2.0 * a2a + 2.0 * a3a + a4a)
        y$ += h / 6.0 * (k1[$] + 2.0 * k2[$] + 2.0 * k3[$] + k4[$])  #@each
        if not (@and(math.isfinite(y$)) and math.isfinite(al)):
            stats[BAD] = t + h
            break
        {Y} = _hold(t + h, stats, {Y}, dc)
        y[0], y[1], y[2], y[3] = z_u, al, dz_u, dal
        p[$] = y$  #@each
        if (n + 1) % every == 0:
            record_physical(out, row, t + h, y, p, vc, road, dx, speed, dpar, dc)
            row += 1
    return row


@numba.njit(cache=True)
def _damper_pass(p, t, h_big, nsub, al0, dal0, dda0, al1, dal1, dda1, vc, dpar, dc, stats):
    """Integrate the damper states p (in place) over one vehicle step along Hermite kinematics; F at H/2, H."""
    h = h_big / nsub
    y$ = p[$]  #@each
    f_mid = 0.0
    v = 0.0
    x0, v0 = _arm_kinematics(0.0, h_big, al0, dal0, dda0, al1, dal1, dda1, vc, dpar[L_EXT])
    for k in range(nsub):
        sm, s1 = (k + 0.5) / nsub, (k + 1.0) / nsub
        xm, vm = _arm_kinematics(sm, h_big, al0, dal0, dda0, al1, dal1, dda1, vc, dpar[L_EXT])
        x1, v1 = _arm_kinematics(s1, h_big, al0, dal0, dda0, al1, dal1, dda1, vc, dpar[L_EXT])
        k1 = m_rhs(x0, v0, {Y}, dc)
        k2 = m_rhs(xm, vm, @(y$ + 0.5 * h * k1[$]), dc)
        k3 = m_rhs(xm, vm, @(y$ + 0.5 * h * k2[$]), dc)
        k4 = m_rhs(x1, v1, @(y$ + h * k3[$]), dc)
        y$ += h / 6.0 * (k1[$] + 2.0 * k2[$] + 2.0 * k3[$] + k4[$])  #@each
        {Y} = _hold(t + (k + 1) * h, stats, {Y}, dc)
        v = v1
        x0, v0 = x1, v1                      # the substep's end is the next one's start
        if 2 * (k + 1) == nsub:
            f_mid = m_force(x1, v1, {Y}, dc)
    p[$] = y$  #@each
    return f_mid, m_force(x1, v, {Y}, dc)


@numba.njit(cache=True)
def ride_physical_subcycled(y, p, hist, n0, nsteps, h, nsub, iters, vc, road, dx, speed, dpar, dc, out, row0,
                            stats):
    """Vehicle RK4 at step h, damper RK4 at h/nsub inside each step (nsub even); see the module docstring.

    hist = [F(t_n - h/2), F(t_n)] carries the force history from step to step."""
    z_u, al, dz_u, dal = y[0], y[1], y[2], y[3]
    row = row0
    f_half, f_now = hist[0], hist[1]
    pn = p.copy()
    for n in range(n0, n0 + nsteps):
        t = n * h
        slope = 2.0 * (f_now - f_half) / h
        fm, f1 = f_now + 0.5 * h * slope, f_now + h * slope          # predictor: linear extrapolation
        dda0 = _forced_deriv(t, z_u, al, dz_u, dal, f_now, vc, road, dx, speed, dpar)[1]
        zn, aln, dzn, daln = _vehicle_step(t, z_u, al, dz_u, dal, h, f_now, fm, f1, vc, road, dx, speed, dpar)
        for _ in range(iters):
            dda1 = _forced_deriv(t + h, zn, aln, dzn, daln, f1, vc, road, dx, speed, dpar)[1]
            pn[:] = p
            fm, f1 = _damper_pass(pn, t, h, nsub, al, dal, dda0, aln, daln, dda1, vc, dpar, dc, stats)
            zn, aln, dzn, daln = _vehicle_step(t, z_u, al, dz_u, dal, h, f_now, fm, f1, vc, road, dx, speed, dpar)
        if not (@and(math.isfinite(pn[$])) and math.isfinite(aln)):
            stats[BAD] = t + h
            break
        z_u, al, dz_u, dal = zn, aln, dzn, daln
        p[:] = pn
        xk, vk = kinematics(al, dal, vc, dpar[L_EXT])
        f_half, f_now = fm, m_force(xk, vk, @(p[$]), dc)
        y[0], y[1], y[2], y[3] = z_u, al, dz_u, dal
        record_physical(out, row, t + h, y, p, vc, road, dx, speed, dpar, dc)
        row += 1
    hist[0], hist[1] = f_half, f_now
    return row
