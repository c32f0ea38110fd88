"""Draw the README's figure of damperlab's sign conventions: docs/sign_conventions.png.

    python scripts/sign_conventions.py [OUT.png]

(a) the damper: x is the compression from full extension (Fig. 4.1), v = dx/dt > 0 in compression;
(b) force against velocity of a 1 Hz full-stroke sine of tfx-baseline in the thesis' convention (4.5):
    the load-cell force is negative in compression, positive in rebound (second and fourth quadrants);
(c) the same run in the dyno convention (``--convention dyno``): positive in compression (first and third).
The curves are the model's own (damperlab.simulate), not a sketch.
"""
from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, Rectangle  # noqa: E402

import damperlab as dl  # noqa: E402


def _damper(ax) -> None:
    """A mono-tube damper: tube below, rod and eye above; x grows as the rod goes in."""
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 12)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.add_patch(Rectangle((3.5, 0.8), 3.0, 6.4, fc="0.85", ec="k"))                # tube
    ax.add_patch(Rectangle((3.5, 5.0), 3.0, 0.35, fc="0.35", ec="k"))               # piston
    ax.add_patch(Rectangle((4.75, 5.35), 0.5, 5.0, fc="0.6", ec="k"))               # rod
    ax.add_patch(Rectangle((4.2, 10.3), 1.6, 0.7, fc="0.45", ec="k"))               # top eye
    ax.add_patch(Rectangle((3.5, 0.8), 3.0, 1.3, fc="#cfe3f7", ec="k"))             # gas (emulsion) end
    ax.text(5.0, 1.45, "gas", ha="center", va="center", fontsize=8)
    ax.text(5.0, 3.4, "compression\nchamber (p_c)", ha="center", va="center", fontsize=7)
    ax.text(5.0, 6.3, "rebound\nchamber (p_r)", ha="center", va="center", fontsize=7)
    ax.add_artist(FancyArrowPatch((2.2, 10.0), (2.2, 6.6), arrowstyle="-|>", mutation_scale=14, color="tab:blue"))
    ax.text(2.0, 8.3, "compression\nx grows, v = dx/dt > 0\nF < 0 (4.5)", ha="right", va="center", fontsize=8,
            color="tab:blue")
    ax.add_artist(FancyArrowPatch((7.8, 6.6), (7.8, 10.0), arrowstyle="-|>", mutation_scale=14, color="tab:red"))
    ax.text(8.0, 8.3, "rebound\nx falls, v < 0\nF > 0", ha="left", va="center", fontsize=8, color="tab:red")
    ax.text(5.0, 11.6, "x = compression from full extension, 0 <= x <= x_max (Fig. 4.1)", ha="center", fontsize=8)
    ax.text(5.0, 0.2, "pressures absolute; SI units inside", ha="center", fontsize=8)
    ax.set_title("(a) the damper", fontsize=10)


def _cvp(ax, v, F, title: str, note_c: str, note_r: str, corner: str) -> None:
    """The force-velocity loop, compression blue and rebound red; the notes in the empty *corner*."""
    import numpy as np
    ax.plot(np.where(v >= 0, v, np.nan), F / 1e3, color="tab:blue", lw=2.5)
    ax.plot(np.where(v <= 0, v, np.nan), F / 1e3, color="tab:red", lw=2.5)
    ax.axhline(0, color="0.5", lw=0.7)
    ax.axvline(0, color="0.5", lw=0.7)
    ax.set_xlabel("velocity v = dx/dt [m/s]  (> 0: compression)")
    ax.set_ylabel("force F [kN]")
    ax.grid(alpha=0.3)
    top = corner == "upper right"
    y0, dy = (0.95, -0.07) if top else (0.12, -0.07)
    ax.text(0.97, y0, note_c, transform=ax.transAxes, ha="right", va="top", color="tab:blue", fontsize=9)
    ax.text(0.97, y0 + dy, note_r, transform=ax.transAxes, ha="right", va="top", color="tab:red", fontsize=9)
    ax.set_title(title, fontsize=10)


def main(out: str = "docs/sign_conventions.png") -> Path:
    p = dl.load_damper("tfx-baseline", {"n_c": 20})
    res = dl.simulate(p, dl.Sine(freq=1.0, amplitude=p.x_max / 2, cycles=2)).last_cycle()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.8), gridspec_kw={"width_ratios": [0.9, 1, 1]})
    _damper(axes[0])
    _cvp(axes[1], res.v, res.F, "(b) damperlab's convention, the thesis' (4.5)\n(default; --convention thesis)",
         "compression: v > 0, F < 0", "rebound: v < 0, F > 0", "upper right")
    dyno = res.in_convention("dyno")
    _cvp(axes[2], dyno.v, dyno.F, "(c) the dyno convention (--convention dyno)\nforce positive in compression",
         "compression: v > 0, F > 0", "rebound: v < 0, F < 0", "lower right")
    fig.suptitle("Sign conventions: tfx-baseline, n_c = 20, 1 Hz full-stroke sine x = x_mid - A cos(2 pi f t), "
                 "from the model", fontsize=10)
    fig.tight_layout()
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    print(path)
    return path


if __name__ == "__main__":
    main(*sys.argv[1:2])
