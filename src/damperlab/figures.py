"""Figures as the thesis draws them, shared by the CLI, the reports and the rig-data tools.

matplotlib is imported inside each function (Agg backend), so importing
damperlab never pulls in a plotting library.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import DamperlabError

QUARTER_COLOURS = ("tab:blue", "black", "tab:orange", "tab:red")
QUARTER_LABELS = ("compression: BDC to mid-stroke", "compression: mid-stroke to TDC",
                  "rebound: TDC to mid-stroke", "rebound: mid-stroke to BDC")


def pyplot():
    """matplotlib.pyplot on the Agg backend, imported on first use (keeps `import damperlab` light)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def cvp_quarters(x: np.ndarray, v: np.ndarray, x_mid: float | None = None) -> np.ndarray:
    """Quarter index 0..3 of every sample of a sine cycle (Fig. 2.5), from velocity sign and mid-stroke."""
    x = np.asarray(x)
    v = np.asarray(v)
    if x_mid is None:
        x_mid = 0.5 * (x.min() + x.max())
    comp = v >= 0
    return np.where(comp, np.where(x < x_mid, 0, 1), np.where(x > x_mid, 2, 3))


def plot_cvp(ax, x, v, F, *, x_mid=None, label_prefix: str | None = "", linestyle="-") -> None:
    """Force against velocity with the four quarters of Fig. 2.5 coloured."""
    q = cvp_quarters(x, v, x_mid)
    for k in range(4):
        sel = np.where(q == k, 1.0, np.nan)
        # keep lines continuous within a quarter: NaN elsewhere breaks them
        ax.plot(np.asarray(v) * sel, np.asarray(F) * sel, color=QUARTER_COLOURS[k], ls=linestyle,
                label=f"{label_prefix}{QUARTER_LABELS[k]}" if label_prefix is not None else None)
    ax.set_xlabel("velocity [m/s]")
    ax.set_ylabel("force [N]")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.axvline(0, color="0.7", lw=0.5)
    ax.grid(True, alpha=0.3)


def check_figure_path(path: str | Path) -> Path:
    """Refuse, before any work, a figure path matplotlib cannot write: an unknown format or a folder."""
    from matplotlib.backend_bases import FigureCanvasBase
    path = Path(path)
    ext = path.suffix[1:].lower()
    formats = FigureCanvasBase.get_supported_filetypes()
    if ext and ext not in formats:
        raise DamperlabError(f"figure {path}: format {ext!r} is unknown; use one of {', '.join(sorted(formats))}")
    if path.is_dir():
        raise DamperlabError(f"figure {path}: is a folder; give a file name such as {path / 'figure.png'}")
    return path


def save(fig, path: str | Path, *, dpi: int = 110, tight: bool = True) -> Path:
    """Write *fig* to *path* (folders created) and close it; a path that cannot be written is one clear error."""
    from .outputs import save_figure
    path = check_figure_path(path)
    try:
        save_figure(fig, path, dpi=dpi, bbox_inches="tight" if tight else None)
    except (OSError, ValueError) as exc:
        raise DamperlabError(f"figure {path}: cannot be written ({exc})") from None
    finally:
        pyplot().close(fig)
    return path


def result_overview(results, path, title: str = "") -> Path:
    """Force-time, force-displacement and CVP of one or several simulation results."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), layout="constrained")
    for res in results:
        lab = res.label
        axes[0].plot(res.t - res.t[0], res.F, label=lab)
        axes[1].plot(res.x * 1e3, res.F, label=lab)
    axes[0].set_xlabel("time from start of record [s]")
    axes[0].set_ylabel("force [N]")
    axes[1].set_xlabel("compression x [mm]")
    axes[1].set_ylabel("force [N]")
    for i, res in enumerate(results):
        plot_cvp(axes[2], res.x, res.v, res.F, label_prefix="" if i == 0 else None)
    axes[2].legend(fontsize=7, loc="upper right")
    axes[0].legend(fontsize=7)
    for ax in axes[:2]:
        ax.grid(True, alpha=0.3)
    axes[0].set_title("force-time")
    axes[1].set_title("force-displacement")
    axes[2].set_title("CVP (Fig. 2.5 colours)")
    if title:
        fig.suptitle(title)
    return save(fig, path)


_SCALE = {"Pa": (1e-6, "MPa"), "m": (1e3, "mm"), "m3ps": (6e4, "L/min"), "mps": (1e3, "mm/s"), "m3": (1e6, "cm3")}


def _scaled(col: str) -> tuple[float, str]:
    unit = col.rpartition("_")[2]
    return _SCALE.get(unit, (1.0, unit))


def internal_states(results, path, title: str = "") -> Path:
    """The internal-state panel of Fig. 5.9 for any damper type: its model's panels, force and stroke.

    The thesis' damper shows pressures, shim lifts, valve and bleed flows (Fig. 5.9); another type shows
    the panels its model declares (``DamperModel.figure_panels``: reservoir pressure, base-valve flows,
    floating piston, adjuster flows, ...). All *results* should be of one type (the first one's panels).
    """
    from .models import get_model
    plt = pyplot()
    panels = get_model(results[0].type).figure_panels
    fig, axes = plt.subplots(3, 2, figsize=(12, 10), sharex=True, layout="constrained")
    styles = ("-", "--", ":", "-.")
    colors = ("tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange")
    flat = [axes[0, 0], axes[0, 1], axes[1, 0], axes[1, 1]]
    for i, res in enumerate(results):
        ls = styles[i % len(styles)]
        tag = f" ({res.label})" if len(results) > 1 else ""
        for ax, (ylabel, cols) in zip(flat, panels, strict=False):
            for k, col in enumerate(cols):
                if col not in res.columns:
                    continue
                factor, _ = _scaled(col)
                ax.plot(res.t, res.data[:, res.columns.index(col)] * factor, colors[k % len(colors)], ls=ls,
                        label=col.rpartition("_")[0] + tag)
            ax.set_ylabel(ylabel)
        axes[2, 0].plot(res.t, res.F, "k", ls=ls, label="F (4.5)" + tag)
        axes[2, 1].plot(res.t, res.x * 1e3, "k", ls=ls, label="x" + tag)
    axes[2, 0].set_ylabel("force [N]")
    axes[2, 1].set_ylabel("compression x [mm]")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=7, loc="upper right")
    for ax in flat[len(panels):]:
        ax.set_visible(False)
    for ax in axes[2]:
        ax.set_xlabel("time [s]")
    fig.suptitle(title or f"internal states of a {results[0].type} damper (cf. Fig. 5.9)")
    return save(fig, path)
