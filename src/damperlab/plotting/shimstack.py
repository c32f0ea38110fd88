"""Figures of shim stacks: the deformed stack and w(r) of every shim (Fig. B.2), and where the linear theory of
Appendix B stops (large deflection). Each returns its Figure and writes nothing."""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from .core import MICRO_M, axes, pyplot, subplots


def lift_exaggeration(w_max: float, height: float, cap: float = math.inf) -> float:
    """Vertical exaggeration (1, 2, 5 x 10^n, at most *cap*) drawing the largest deflection at ~0.4 x stack height."""
    target = min(0.4 * height / w_max, cap) if w_max > 0.0 else 1.0
    if target < 2.0:
        return 1.0
    n = 10.0 ** math.floor(math.log10(target))
    return max(f * n for f in (1.0, 2.0, 5.0) if f * n <= target)


def plot_stack(sol: Any, fig: Any = None, title: str | None = None) -> Any:
    """Two panels: the deformed mid-planes at their stack heights (Fig. B.2) and w(r) of every shim.

    Parameters
    ----------
    sol : StackSolution
        A solved shim stack (:class:`damperlab.physics.shimstack.StackSolution`): shapes w(r) [m] at radii r [m].
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    title : str, optional
        Title of the figure.
    """
    plt = pyplot()
    own = fig is None

    st, k = sol.stack, sol.stack.k
    fig, (ax1, ax2) = subplots(fig, 2, 1, figsize=(8.5, 7.5), sharex=True,
                                   gridspec_kw={"height_ratios": [1.2, 1.0]})
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, k))
    total = sum(s.thickness for s in st.shims)
    w_max = max(float(np.max(np.abs(w))) for _, w in sol.shapes)
    # the line contacts let the bottom shim bulge into the next one (StackSolution.overlaps); the
    # exaggeration is capped so that the drawn bulge stays within half a shim thickness
    overlap = float(sol.overlaps.max()) if sol.overlaps.size else 0.0
    cap = 0.5 * min(s.thickness for s in st.shims) / overlap if overlap > 0.0 else math.inf
    exaggeration = lift_exaggeration(w_max, total, cap)
    height = 0.0
    for j, ((rr, w), s) in enumerate(zip(sol.shapes, st.shims, strict=False)):
        mid = (height + 0.5 * s.thickness) * 1e3
        lab = f"{k - j}" + (" (on piston)" if j == 0 else "") if k <= 12 or j in (0, k - 1) else None
        ax1.plot(rr * 1e3, [mid] * len(rr), color="0.75", lw=0.8, ls="--")
        ax1.plot(rr * 1e3, mid + exaggeration * w * 1e3, color=colours[j], lw=1.6, label=lab)
        ax2.plot(rr * 1e3, w * 1e6, color=colours[j], lw=1.4)
        height += s.thickness
    for j, (rc, zc) in enumerate(zip(sol.contact_radii, sol.contact_deflections, strict=False)):
        ax2.plot(rc * 1e3, zc * 1e6, "o", ms=3.5, color="k", zorder=5,
                 label=("line contacts (B.1)" if st.contact == "line" else "outermost contacts") if j == 0 else None)
    for ax in (ax1, ax2):
        ax.axvline(st.clamp_radius * 1e3, color="k", lw=3.0)
        ax.axvline(st.seat_radius * 1e3, color="tab:red", lw=0.8, ls=":")
        ax.grid(alpha=0.3)
    ax1.axhspan(-0.45, 0.0, color="0.88")
    rk = st.shims[0].radius
    for x in np.linspace(st.seat_radius, rk, 6) * 1e3:
        ax1.annotate("", xy=(x, 0.0), xytext=(x, -0.3),
                     arrowprops={"arrowstyle": "->", "color": "tab:red", "lw": 1.0})
    ax1.text(0.5 * (st.seat_radius + rk) * 1e3, -0.38, f"dp = {sol.dp / 1e5:.3g} bar on r_p..r_k",
             fontsize=8, color="tab:red", ha="center", va="center")
    ax1.set_ylim(-0.45, (height + 1.3 * exaggeration * w_max) * 1e3 + 0.3)
    ax1.set_ylabel("mid-plane height above piston [mm]\n(dashed: unloaded" +
                   (f"; deflections x {exaggeration:g})" if exaggeration != 1 else ")"))
    ax1.set_title(title or f"Shim stack {st.label}: {k} shims at dp = {sol.dp / 1e6:.3g} MPa\n"
                           f"bottom-shim tip lift {sol.tip_deflection * 1e6:.1f} {MICRO_M} = "
                           f"{sol.lift_ratio():.2f} x its thickness", fontsize=10)
    ax1.legend(title="thesis shim", fontsize=7, title_fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax2.set_xlabel("radius r [mm]")
    ax2.set_ylabel(f"deflection w(r) [{MICRO_M}]")
    ax2.legend(fontsize=7, loc="lower right")
    ax2.text(st.clamp_radius * 1e3, ax2.get_ylim()[1] * 0.92, " clamp b", fontsize=8)
    ax2.text(st.seat_radius * 1e3, ax2.get_ylim()[1] * 0.92, " seat r_p", fontsize=8, color="tab:red")
    r_max = max(s.radius for s in st.shims)
    ax2.set_xlim((st.clamp_radius - 0.15 * (r_max - st.clamp_radius)) * 1e3,
                 (r_max + 0.05 * (r_max - st.clamp_radius)) * 1e3)
    if own:
        fig.tight_layout()
    return fig



def plot_large_deflection(curves: list[Any], ax: Any = None, *, title: str | None = None) -> Any:
    """Linear overestimate of the lift against the true lift ratio y/t, one line per shim or stack; returns the Figure.

    Parameters
    ----------
    curves : list of LargeDeflection
        Lift curves of shims or stacks (:mod:`damperlab.physics.shimstack_large`), each with a label.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (None: a new figure).
    title : str, optional
        Title of the axes.
    """

    own = ax is None

    fig, ax = axes(ax, (7.5, 4.5))
    for c in curves:
        ax.plot(np.concatenate([[0.0], c.nonlinear]), 100 * np.concatenate([[0.0], c.linear_error()]),
                lw=1.6, label=c.label)
    for level in (5, 10):
        ax.axhline(level, color="0.5", lw=0.8, ls=":")
        ax.text(0.02, level + 0.6, f"{level} %", fontsize=8, color="0.4")
    ax.axvline(1.0, color="k", lw=0.8, ls="--")
    ax.text(1.02, ax.get_ylim()[1] * 0.5, "y = t\n(Section 7.2)", fontsize=8)
    ax.set_xlabel("true tip lift y / t of the bottom shim (von Karman)")
    ax.set_ylabel("linear theory overestimates the lift by [%]")
    ax.set_title(title or "Where the linear shim theory of Appendix B stops", fontsize=10)
    ax.set_xlim(0.0, None)
    ax.set_ylim(0.0, None)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    if own:
        fig.tight_layout()
    return fig


