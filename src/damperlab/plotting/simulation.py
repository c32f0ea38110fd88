"""Figures of simulation results: the overview (force-time, force-displacement, CVP), the internal-state
panel of Fig. 5.9 and the warm-up of a thermal run. Each returns its Figure and writes nothing."""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..conventions import Convention, choose
from .core import MICRO_M, force_label, subplots
from .cycles import plot_cvp


def result_overview(results: Sequence[Any], fig: Any = None, title: str = "", *,
                    convention: Convention = Convention.THESIS) -> Any:
    """Force-time, force-displacement and CVP of one or several simulation results (forces in *convention*:
    pass results already in it, :meth:`damperlab.SimResult.in_convention`).

    Parameters
    ----------
    results : sequence of SimResult
        Simulation results, forces already in *convention* (:meth:`damperlab.SimResult.in_convention`).
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    title : str
        Title of the figure.
    convention : Convention or {"thesis", "dyno"}
        Sign of the forces given, for the axis labels.
    """
    convention = choose(Convention, convention, "convention")
    fig, axs = subplots(fig, 1, 3, figsize=(15, 4.6), layout="constrained")
    for res in results:
        lab = res.label
        axs[0].plot(res.t - res.t[0], res.F, label=lab)
        axs[1].plot(res.x * 1e3, res.F, label=lab)
    axs[0].set_xlabel("time from start of record [s]")
    axs[0].set_ylabel(force_label(convention))
    axs[1].set_xlabel("compression x [mm]")
    axs[1].set_ylabel(force_label(convention))
    for i, res in enumerate(results):
        plot_cvp(axs[2], res.x, res.v, res.F, label_prefix="" if i == 0 else None, convention=convention)
    axs[2].legend(fontsize=7, loc="upper right")
    if any(res.label for res in results):
        axs[0].legend(fontsize=7)
    for ax in axs[:2]:
        ax.grid(True, alpha=0.3)
    axs[0].set_title("force-time")
    axs[1].set_title("force-displacement")
    axs[2].set_title("CVP (Fig. 2.5 colours)")
    if title:
        fig.suptitle(title)
    return fig


_SCALE = {"Pa": (1e-6, "MPa"), "m": (1e3, "mm"), "m3ps": (6e4, "L/min"), "mps": (1e3, "mm/s"), "m3": (1e6, "cm3")}


def _scaled(col: str) -> tuple[float, str]:
    unit = col.rpartition("_")[2]
    if col.startswith("y_") and unit == "m":      # shim and poppet lifts: tens of micrometres
        return 1e6, MICRO_M
    return _SCALE.get(unit, (1.0, unit))


def _panel_label(ylabel: str, cols: Sequence[str]) -> str:
    """The model's panel label with the unit the panel is drawn in (lifts in µm, not the label's mm)."""
    units = {_scaled(c)[1] for c in cols}
    if units == {MICRO_M} and "[mm]" in ylabel:
        return ylabel.replace("[mm]", f"[{MICRO_M}]")
    return ylabel


def internal_states(results: Sequence[Any], fig: Any = None, title: str = "", *,
                    panels: Sequence[tuple[str, Sequence[str]]], convention: Convention = Convention.THESIS) -> Any:
    """The internal-state panel of Fig. 5.9 for any damper type: its model's panels, force and stroke.

    The thesis' damper shows pressures, shim lifts, valve and bleed flows (Fig. 5.9); another type shows
    the panels its model declares (``DamperModel.figure_panels``: reservoir pressure, base-valve flows,
    floating piston, adjuster flows, ...). All *results* should be of one type (the one *panels* belong to).

    Parameters
    ----------
    results : sequence of SimResult
        Simulation results, all of one damper type (the first one's panels are drawn).
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    title : str
        Title of the figure.
    panels : sequence of (str, sequence of str)
        Up to four (axis label, result columns) panels: the model's ``figure_panels``
        (``damperlab.models.get_model(res.type).figure_panels``).
    convention : Convention or {"thesis", "dyno"}
        Sign of the forces given, for the axis label.
    """
    convention = choose(Convention, convention, "convention")
    fig, axs = subplots(fig, 3, 2, figsize=(12, 10), sharex=True, layout="constrained")
    styles = ("-", "--", ":", "-.")
    colors = ("tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange")
    flat = [axs[0, 0], axs[0, 1], axs[1, 0], axs[1, 1]]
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
            ax.set_ylabel(_panel_label(ylabel, cols))
        axs[2, 0].plot(res.t, res.F, "k", ls=ls, label="F (4.5)" + tag)
        axs[2, 1].plot(res.t, res.x * 1e3, "k", ls=ls, label="x" + tag)
    axs[2, 0].set_ylabel(force_label(convention))
    axs[2, 1].set_ylabel("compression x [mm]")
    for ax in axs.flat:
        ax.grid(True, alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=7, loc="upper right")
    for ax in flat[len(panels):]:
        ax.set_visible(False)
    for ax in axs[2]:
        ax.set_xlabel("time [s]")
    fig.suptitle(title or f"internal states of a {results[0].type} damper (cf. Fig. 5.9)")
    return fig


def thermal_figure(run: Any, fig: Any = None) -> Any:
    """Per-cycle peak forces and dissipated energy against the temperature at the cycle's start.

    Parameters
    ----------
    run : ThermalRun
        A thermal run (:func:`damperlab.solve.thermal.thermal_run`): per-cycle start temperature [degC], peak
        forces [N] and dissipated energy [J].
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    """
    T = np.array([c.T_start_C for c in run.cycles])
    own = fig is None
    fig, (a1, a2) = subplots(fig, 1, 2, figsize=(10, 4))
    a1.plot(T, [c.F_max_N / 1e3 for c in run.cycles], "o-", ms=3, label="rebound peak (F > 0)")
    a1.plot(T, [-c.F_min_N / 1e3 for c in run.cycles], "s-", ms=3, label="compression peak (|F|, F < 0)")
    a1.set_xlabel("oil temperature at the cycle's start [°C]")
    a1.set_ylabel("peak force [kN]  (magnitudes; sign of (4.5) in the legend)")
    a1.legend()
    a1.grid(alpha=0.3)
    a2.plot(T, [c.energy_J for c in run.cycles], "o-", ms=3, color="C3")
    a2.set_xlabel("oil temperature at the cycle's start [°C]")
    a2.set_ylabel("dissipated energy per cycle [J]")
    a2.grid(alpha=0.3)
    fig.suptitle(f"{run.damper}: {run.excitation}, {run.temperature_start_C:.1f} -> {run.temperature_end_C:.1f} °C")
    if own:
        fig.tight_layout()
    return fig
