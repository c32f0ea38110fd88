"""How far the RK4 kernel's stage-based stiffness estimate is off the true |lambda| h (issue 23, 9: STIFF_LH).

Run by hand: python benchmarks/stiffness_estimate.py

rk4_kernel substeps a step whose stages give |lambda| h ~ 2 |k3 - k2| / |k2 - k1| (weighted by 1 / state_scale,
solver_kernels.tmpl) above STIFF_LH. This script runs RK4 at the model's step (1e-4 s for the tfx sets) on every bundled set with
the bleed open and shut (n_c = 43 and 0; the remote reservoir's adjusters at 0 and 40) under a 1 Hz full-stroke and
a 1 m/s sine, records every step, and at each recorded state recomputes the first three stages of a step of h and
the Jacobian by central differences: the true |lambda| h is the largest |eigenvalue| of h J on the negative real
axis side (the spectral radius). It prints, over the steps where the true |lambda| h is at least 1.5 (where the
estimate decides), the ratio true / estimated: its largest value is how much the estimate can under-read, so
STIFF_LH * max ratio must stay below RK4's limit 2.785.
"""
from __future__ import annotations

import warnings

import numpy as np

from damperlab.errors import DamperlabWarning
from damperlab.excitation import Sine
from damperlab.models import model_of
from damperlab.params import list_dampers, load_damper
from damperlab.params.schemas import schema_for
from damperlab.solve import simulate
from damperlab.solve.kernels import solver_kernels



def ratios(p, exc):
    """(true |lambda| h, estimated) at every step of an RK4 run of *p* under *exc*."""
    model = model_of(p)
    k = solver_kernels(model)
    c = model.constants(p).array
    h = model.dt
    res = simulate(p, exc, dt=h)
    cols = [res.columns.index(col) for col in model.state_columns]
    w = 1.0 / np.array(model.state_scale, dtype=float)
    r = exc.resolved(p.x_max)
    n = len(cols)
    out = []
    for row in range(0, res.data.shape[0] - 1):
        t = res.t[row]
        y = res.data[row, cols].copy()
        x0, v0 = float(r.position(t)[0]), float(r.velocity(t)[0])
        xm, vm = float(r.position(t + h / 2)[0]), float(r.velocity(t + h / 2)[0])
        f = lambda x, v, yy: np.array(k.m_rhs(x, v, *yy, c))    # noqa: E731
        k1 = f(x0, v0, y)
        k2 = f(xm, vm, y + h / 2 * k1)
        k3 = f(xm, vm, y + h / 2 * k2)
        den = np.sum(((k2 - k1) * w) ** 2)
        est = 2.0 * np.sqrt(np.sum(((k3 - k2) * w) ** 2) / den) if den > 0 else 0.0
        jac = np.empty((n, n))
        for j in range(n):
            d = 1e-6 * max(abs(y[j]), 1.0 / w[j])
            yp, ym = y.copy(), y.copy()
            yp[j] += d
            ym[j] -= d
            jac[:, j] = (f(x0, v0, yp) - f(x0, v0, ym)) / (2 * d)
        lam, vec = np.linalg.eig(jac)
        i = int(np.argmax(np.abs(lam)))
        # the fastest mode's share of the stage difference k2 - k1, in the weighted states: where it is small the
        # mode is not excited and cannot grow yet (it grows by |R(lambda h)| a step until the estimate sees it)
        coef = np.linalg.solve(vec, (k2 - k1).astype(complex))
        fast = np.linalg.norm(coef[i] * vec[:, i] * w)
        share = fast / max(np.linalg.norm((k2 - k1) * w), 1e-300)
        out.append((float(np.abs(lam[i])) * h, est, share))
    return np.array(out)


def main() -> None:
    warnings.simplefilter("ignore", DamperlabWarning)
    print("h = the model's step; over the steps with true |lambda| h >= 1.5 whose fastest mode carries at least half "
          "of k2 - k1: ratio true / estimated (all such steps: 'all')")
    print(f"{'set':34s} {'setting':10s} {'excitation':14s} {'steps':>6s} {'max true':>9s} {'max ratio':>9s} "
          f"{'p99 ratio':>9s} {'all':>9s}")
    worst = 0.0
    for name in list_dampers():
        base = load_damper(name)
        keys = {k: schema_for(base.type).by_name[k] for k in model_of(base).settings}
        for label, over in (("open", {k: int(key.hi) for k, key in keys.items()}),
                            ("shut", {k: int(key.lo) for k, key in keys.items()})):
            p = load_damper(name, over)
            for ex_label, exc in (("1 Hz full", Sine(1.0, p.x_max / 2, cycles=1)),
                                  ("1 m/s 4.08 Hz", Sine(4.08, 0.039, cycles=1))):
                z = ratios(p, exc)
                m = (z[:, 0] >= 1.5) & (z[:, 2] >= 0.5)
                a = z[:, 0] >= 1.5
                all_ratio = float(np.max(z[a, 0] / np.maximum(z[a, 1], 1e-300))) if a.any() else 0.0
                if not m.any():
                    print(f"{name:34s} {label:10s} {ex_label:14s} {0:6d} {z[:, 0].max():9.3g} {'':9s} {'':9s} "
                          f"{all_ratio:9.3g}")
                    continue
                ratio = z[m, 0] / np.maximum(z[m, 1], 1e-300)
                worst = max(worst, float(ratio.max()))
                print(f"{name:34s} {label:10s} {ex_label:14s} {int(m.sum()):6d} {z[m, 0].max():9.3g} "
                      f"{ratio.max():9.3f} {np.percentile(ratio, 99):9.3f} {all_ratio:9.3g}", flush=True)
    print(f"largest ratio true / estimated: {worst:.3f}; STIFF_LH must stay below 2.785 / {worst:.3f} = "
          f"{2.785 / worst:.3f}")


if __name__ == "__main__":
    main()
