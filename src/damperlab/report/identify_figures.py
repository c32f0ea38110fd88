"""Figures of `damperlab identify` (matplotlib only here, so the plotting package can take this module whole).

- :func:`plot_enrms`: E_NRMS (5.7) against peak speed, one colour per setting, training filled and held-out
  open, as Fig. 5.7 draws it against frequency;
- :func:`plot_overlays`: per run, measured and identified force against velocity (the CVP loop) and against
  position (F-x);
- :func:`plot_correlation`: the correlation matrix of the identified parameters.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..plotting import pyplot, save


def plot_enrms(result, path: str | Path, *, cv: bool = False) -> Path:
    """E_NRMS [%] of every run against its peak speed, per setting (training filled, held-out open).

    Parameters
    ----------
    result : damperlab.fit.Identification
        What :func:`damperlab.fit.identify` found.
    path : str or pathlib.Path
        The figure file to write.
    cv : bool
        Plot the leave-one-setting-out predictions where there are some.
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.8, 4.3))
    keys = result.setting_keys
    order = sorted(result.runs, key=lambda r: tuple(v if v is not None else -1 for v in r.setting_key(keys)))
    labels = list(dict.fromkeys(r.setting_label(keys) or "one setting" for r in order))   # by clicks, not as text
    colours = {lab: f"C{i}" for i, lab in enumerate(labels)}
    for r in result.runs:
        lab = r.setting_label(keys) or "one setting"
        gas = r.settings.get("p_gas0")
        e = r.e_nrms_cv if cv and r.e_nrms_cv is not None else r.e_nrms
        if e is None:
            continue
        held = r.role == "held-out"
        ax.plot(r.speed, 100 * e, "s" if held else "o", ms=8 if held else 6, mfc="none" if held else colours[lab],
                mec=colours[lab], mew=1.8 if held else 1.0)
        note = [f"{gas / 1e5:.1f} bar"] if gas is not None else []
        if result.temperature.get("per_run") and r.temperature_C is not None:
            note.append(f"{r.temperature_C:.0f} \N{DEGREE SIGN}C")      # each run modelled at its own temperature
        if note:
            ax.annotate(", ".join(note), (r.speed, 100 * e), textcoords="offset points", xytext=(5, 3),
                        fontsize=7, color="0.35")
    for lab in labels:
        ax.plot([], [], "o", color=colours[lab], label=lab)
    ax.plot([], [], "o", color="0.4", label="training")
    ax.plot([], [], "s", mfc="none", mec="0.4", mew=1.8, ms=8, label="held out (never fitted)")
    ax.set_xlabel("peak rod speed [m/s]")
    ax.set_ylabel("$E_{NRMS}$ (5.7) [%]")
    what = "leave-one-setting-out prediction" if cv else "identified model"
    ax.set_title(f"{result.type}: E_NRMS of the {what} per run")
    ax.set_ylim(0, None)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    return save(fig, path, tight=False)


def plot_overlays(result, path: str | Path, runs: Sequence | None = None, *, per_row: int = 3) -> Path:
    """Measured (grey) and identified (colour) force against velocity and against position, per run.

    Parameters
    ----------
    result : damperlab.fit.Identification
        What :func:`damperlab.fit.identify` found.
    path : str or pathlib.Path
        The figure file to write.
    runs : sequence of IdentRun, optional
        The runs to draw (None: all).
    per_row : int
        Runs per row of panels.
    """
    plt = pyplot()
    runs = list(runs if runs is not None else result.runs)
    n = len(runs)
    rows = int(np.ceil(n / per_row))
    fig, axes = plt.subplots(rows, 2 * per_row, figsize=(4.0 * per_row * 1.6, 3.0 * rows), squeeze=False)
    for ax in axes.flat:
        ax.set_visible(False)
    for i, r in enumerate(runs):
        a_v, a_x = axes[i // per_row, 2 * (i % per_row)], axes[i // per_row, 2 * (i % per_row) + 1]
        v = np.gradient(r.x, r.t)
        colour = "tab:red" if r.role == "held-out" else "tab:blue"
        for ax, xs, xl in ((a_v, v, "velocity [m/s]"), (a_x, r.x * 1e3, "compression x [mm]")):
            ax.set_visible(True)
            ax.plot(xs, r.F, color="0.55", lw=1.6, label="measured")
            if r.F_model is not None:
                ax.plot(xs, r.F_model, color=colour, lw=0.9, label="identified")
            ax.set_xlabel(xl, fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
        a_v.set_ylabel("force [N] (compression < 0)", fontsize=8)
        a_v.set_title(f"{r.file}\n{r.role}, E_NRMS {100 * (r.e_nrms or 0):.2f} %", fontsize=7.5)
        a_x.set_title(r.setting_label(result.setting_keys) or "", fontsize=7.5)
        if i == 0:
            a_v.legend(fontsize=7)
    fig.suptitle(f"{result.type}: measured against identified, CVP (F-v) and F-x per run", fontsize=10)
    fig.tight_layout()
    return save(fig, path, tight=False)


def plot_correlation(result, path: str | Path) -> Path:
    """The identified parameters' correlation matrix (from the covariance at the optimum).

    Parameters
    ----------
    result : damperlab.fit.Identification
        What :func:`damperlab.fit.identify` found.
    path : str or pathlib.Path
        The figure file to write.
    """
    plt = pyplot()
    keys = list(result.correlation_keys)
    C = np.asarray(result.correlation, float)
    fig, ax = plt.subplots(figsize=(1.0 + 0.75 * max(len(keys), 2), 0.6 + 0.65 * max(len(keys), 2)))
    im = ax.imshow(C, vmin=-1, vmax=1, cmap="RdBu_r")
    ax.set_xticks(range(len(keys)), keys, rotation=45, ha="right", fontsize=8)
    ax.set_yticks(range(len(keys)), keys, fontsize=8)
    for i in range(len(keys)):
        for j in range(len(keys)):
            ax.text(j, i, f"{C[i, j]:.2f}", ha="center", va="center", fontsize=7,
                    color="white" if abs(C[i, j]) > 0.6 else "black")
    fig.colorbar(im, ax=ax, shrink=0.8, label="correlation")
    ax.set_title("correlations of the identified parameters", fontsize=9)
    fig.tight_layout()
    return save(fig, path, tight=False)


__all__ = ["plot_enrms", "plot_overlays", "plot_correlation"]
