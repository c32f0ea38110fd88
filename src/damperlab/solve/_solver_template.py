"""TEMPLATE of the damper solvers (expanded per model by damperlab.solve.codegen; not imported as is).

- ``rk4_kernel``: the thesis' fixed-step fourth-order Runge-Kutta (Heath), Section 5.1, with the states
  unrolled into scalars (the RK4 stages are latency-bound: this is what a step costs).
- ``rosenbrock_kernel``: the variable-step stiff solver Section 7.2 recommends: the L-stable
  Rosenbrock-W pair of order 2(3) by Shampine and Reichelt (MATLAB's ode23s), with a finite-difference
  Jacobian and cubic Hermite dense output onto the output grid.

Both evaluate the excitation in compiled code, so no Python runs per step. Both hold a state the
model clamps (a pressure below its cavitation limit) and count it: cav = [first time, 1 + index, count].
"""
import math

import numba
import numpy as np

from damperlab.excitation import KIND_SINE, evaluate
from MODEL_MODULE import clamp as m_clamp
from MODEL_MODULE import record as m_record
from MODEL_MODULE import rhs as m_rhs

SINE_RESYNC = 256               # steps between exact sin/cos evaluations of a sine excitation
OK, NONFINITE, TOO_MANY_STEPS, STEP_TOO_SMALL = 0, 1, 2, 3


@numba.njit(cache=True, error_model="numpy")
def record_row(out, row, t, x, v, a, y, c):
    out[row, 0] = t
    m_record(out, row, x, v, a, @(y[$]), c)


@numba.njit(cache=True, error_model="numpy")
def rk4_kernel(c, kind, prm, breaks, coefs, dt, nsteps, every, yinit, out, cav):
    """Fixed-step RK4 from t = 0 and state *yinit*; writes every *every*-th step into *out*.

    Returns (status, rows, t); *yinit* holds the final state on return.
    """
    hint = 0
    x0, v0, a0, hint = evaluate(kind, prm, breaks, coefs, 0.0, hint)
    y$ = yinit[$]  #@each
    out[0, 0] = 0.0
    m_record(out, 0, x0, v0, a0, {Y}, c)
    row = 1
    countdown = every
    # A sine is advanced by exact rotations of (cos wt, sin wt) instead of two sin/cos pairs per
    # step, re-synchronised with the library functions every SINE_RESYNC steps (round-off < 1e-13).
    sine = kind == KIND_SINE
    w = 2.0 * math.pi * prm[0] if sine else 0.0
    amp = prm[1] if sine else 0.0
    x_mid = prm[2] if sine else 0.0
    ch, sh = math.cos(0.5 * w * dt), math.sin(0.5 * w * dt)
    c1, s1 = math.cos(w * dt), math.sin(w * dt)
    cw, sw = 1.0, 0.0
    for n in range(nsteps):
        t = n * dt
        if sine:
            if n % SINE_RESYNC == 0:
                cw, sw = math.cos(w * t), math.sin(w * t)
            cm, sm = cw * ch - sw * sh, sw * ch + cw * sh
            cw, sw = cw * c1 - sw * s1, sw * c1 + cw * s1
            xm, vm, am = x_mid - amp * cm, amp * w * sm, amp * w * w * cm
            x1, v1, a1 = x_mid - amp * cw, amp * w * sw, amp * w * w * cw
        else:
            xm, vm, am, hint = evaluate(kind, prm, breaks, coefs, t + 0.5 * dt, hint)
            x1, v1, a1, hint = evaluate(kind, prm, breaks, coefs, t + dt, hint)
        k1 = m_rhs(x0, v0, {Y}, c)
        k2 = m_rhs(xm, vm, @(y$ + 0.5 * dt * k1[$]), c)
        k3 = m_rhs(xm, vm, @(y$ + 0.5 * dt * k2[$]), c)
        k4 = m_rhs(x1, v1, @(y$ + dt * k3[$]), c)
        y$ += dt / 6.0 * (k1[$] + 2.0 * k2[$] + 2.0 * k3[$] + k4[$])  #@each
        if not @and(math.isfinite(y$)):
            yinit[$] = y$  #@each
            return NONFINITE, row, t + dt
        {Y}, which = m_clamp({Y}, c)
        if which:
            if cav[0] < 0.0:
                cav[0] = t + dt
                cav[1] = which
            cav[2] += 1.0
        x0, v0, a0 = x1, v1, a1
        countdown -= 1
        if countdown == 0:
            countdown = every
            if row < out.shape[0]:
                out[row, 0] = t + dt
                m_record(out, row, x1, v1, a1, {Y}, c)
                row += 1
    yinit[$] = y$  #@each
    return OK, row, nsteps * dt


@numba.njit(cache=True, error_model="numpy")
def _f(kind, prm, breaks, coefs, t, y, c, hint, dy):
    """dy = f(t, y) with the excitation's kinematics at t; returns the excitation's search hint."""
    x, v, a, hint = evaluate(kind, prm, breaks, coefs, t, hint)
    r = m_rhs(x, v, @(y[$]), c)
    dy[$] = r[$]  #@each
    return hint


@numba.njit(cache=True, error_model="numpy")
def _clamp_array(y, c):
    r = m_clamp(@(y[$]), c)
    y[$] = r[$]  #@each
    return r[-1]


@numba.njit(cache=True, error_model="numpy")
def _lu_solve(a, b, n):
    """Solve a x = b in place (b becomes x) by Gaussian elimination with partial pivoting; a is destroyed."""
    for k in range(n):
        piv = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[piv, k]):
                piv = i
        if piv != k:
            for j in range(n):
                a[k, j], a[piv, j] = a[piv, j], a[k, j]
            b[k], b[piv] = b[piv], b[k]
        for i in range(k + 1, n):
            f = a[i, k] / a[k, k]
            for j in range(k, n):
                a[i, j] -= f * a[k, j]
            b[i] -= f * b[k]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= a[i, j] * b[j]
        b[i] = s / a[i, i]


@numba.njit(cache=True, error_model="numpy")
def rosenbrock_kernel(c, kind, prm, breaks, coefs, t_end, out_dt, rtol, atol, scale, positive, h_max,
                      yinit, out, cav, max_steps):
    """Adaptive Rosenbrock-W 2(3) (Shampine & Reichelt 1997) with dense output every *out_dt*.

    *atol* and *scale* (finite-difference floor) are per state; *positive* marks states that must stay > 0.
    Returns (status, rows, accepted steps, rejected steps).
    """
    n = yinit.shape[0]
    d = 1.0 / (2.0 + math.sqrt(2.0))
    e32 = 6.0 + math.sqrt(2.0)
    hint = 0
    y = yinit.copy()
    x, v, a, hint = evaluate(kind, prm, breaks, coefs, 0.0, hint)
    record_row(out, 0, 0.0, x, v, a, y, c)
    row = 1
    n_out = out.shape[0]
    t = 0.0
    h = min(1e-5, h_max)
    f0 = np.empty(n)
    f1 = np.empty(n)
    f2 = np.empty(n)
    fp = np.empty(n)
    tt = np.empty(n)
    jac = np.empty((n, n))
    w = np.empty((n, n))
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    yn = np.empty(n)
    ytmp = np.empty(n)
    yo = np.empty(n)
    hint = _f(kind, prm, breaks, coefs, t, y, c, hint, f0)
    accepted = 0
    rejected = 0
    err = 0.0
    while t < t_end * (1.0 - 1e-12) and row < n_out:
        if accepted + rejected > max_steps:
            return TOO_MANY_STEPS, row, accepted, rejected
        h = min(h, t_end - t)
        # Jacobian and time derivative by forward differences
        for j in range(n):
            ytmp[:] = y
            dj = 1e-7 * max(abs(y[j]), scale[j])
            ytmp[j] += dj
            hint = _f(kind, prm, breaks, coefs, t, ytmp, c, hint, fp)
            for i in range(n):
                jac[i, j] = (fp[i] - f0[i]) / dj
        dt_fd = 1e-7 * max(1.0, t)
        hint = _f(kind, prm, breaks, coefs, t + dt_fd, y, c, hint, fp)
        for i in range(n):
            tt[i] = (fp[i] - f0[i]) / dt_fd
        while True:
            hd = h * d
            for i in range(n):
                for j in range(n):
                    w[i, j] = -hd * jac[i, j]
                w[i, i] += 1.0
                k1[i] = f0[i] + hd * tt[i]
            lu = w.copy()
            _lu_solve(lu, k1, n)
            for i in range(n):
                ytmp[i] = y[i] + 0.5 * h * k1[i]
            hint = _f(kind, prm, breaks, coefs, t + 0.5 * h, ytmp, c, hint, f1)
            for i in range(n):
                k2[i] = f1[i] - k1[i]
            lu[:, :] = w
            _lu_solve(lu, k2, n)
            for i in range(n):
                k2[i] += k1[i]
                yn[i] = y[i] + h * k2[i]
            hint = _f(kind, prm, breaks, coefs, t + h, yn, c, hint, f2)
            for i in range(n):
                k3[i] = f2[i] - e32 * (k2[i] - f1[i]) - 2.0 * (k1[i] - f0[i]) + hd * tt[i]
            lu[:, :] = w
            _lu_solve(lu, k3, n)
            err = 0.0
            finite = True
            pos_ok = True
            for i in range(n):
                ei = h / 6.0 * (k1[i] - 2.0 * k2[i] + k3[i])
                si = atol[i] + rtol * max(abs(y[i]), abs(yn[i]))
                err = max(err, abs(ei) / si)
                if not math.isfinite(yn[i]):
                    finite = False
                if positive[i] and not yn[i] > 0.0:
                    pos_ok = False
            if not (finite and math.isfinite(err)):
                err = 1e10
            if err <= 1.0 and pos_ok or (err <= 1.0 and h <= 1e-9):
                break
            rejected += 1
            h = h * max(0.2, 0.9 * (1.0 / err) ** (1.0 / 3.0)) if err < 1e10 else 0.2 * h
            if h < 1e-12:
                return STEP_TOO_SMALL, row, accepted, rejected
        t_new = t + h
        which = _clamp_array(yn, c)
        if which:
            if cav[0] < 0.0:
                cav[0] = t_new
                cav[1] = which
            cav[2] += 1.0
            hint = _f(kind, prm, breaks, coefs, t_new, yn, c, hint, f2)
        # cubic Hermite dense output on (t, t_new]
        while row < n_out:
            to = row * out_dt
            if to > t_new * (1.0 + 1e-12):
                break
            s = (to - t) / h
            h00 = (1.0 + 2.0 * s) * (1.0 - s) ** 2
            h10 = s * (1.0 - s) ** 2
            h01 = s * s * (3.0 - 2.0 * s)
            h11 = s * s * (s - 1.0)
            for i in range(n):
                yo[i] = h00 * y[i] + h10 * h * f0[i] + h01 * yn[i] + h11 * h * f2[i]
            _clamp_array(yo, c)
            xo, vo, ao, hint = evaluate(kind, prm, breaks, coefs, to, hint)
            record_row(out, row, to, xo, vo, ao, yo, c)
            row += 1
        t = t_new
        y[:] = yn
        f0[:] = f2
        accepted += 1
        fac = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * (1.0 / err) ** (1.0 / 3.0)))
        h = min(h * fac, h_max)
    return OK, row, accepted, rejected
