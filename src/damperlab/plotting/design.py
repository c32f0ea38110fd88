"""Figures of a design search: target, start and best PVPs overlaid. Returns the Figure and writes nothing."""
from __future__ import annotations

from typing import Any

import numpy as np

from .core import axes, force_label, settings_line


def plot_design(result: Any, ax: Any = None) -> Any:
    """Target (points), start (dashed) and best design (solid) PVPs overlaid.

    Parameters
    ----------
    result : DesignResult
        What :func:`damperlab.design.design` found.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (None: a new figure).
    """
    own = ax is None
    tgt = result.problem.target
    fig, ax = axes(ax, (7.5, 5))
    for direction, colour in (("rebound", "tab:red"), ("compression", "tab:blue")):
        sel = np.array([d == direction for d in tgt.direction])
        if not sel.any():
            continue
        order = np.argsort(tgt.v[sel])
        v = tgt.v[sel][order]
        ax.plot(v, tgt.F[sel][order], "o", ms=7, mfc="none", color=colour, label=f"target, {direction}")
        ax.plot(v, result.start_F[sel][order], ":", color=colour, lw=1.5, label=f"start, {direction}")
        ax.plot(v, result.best_F[sel][order], "-", color=colour, lw=2, label=f"best design, {direction}")
    ax.axhline(0, color="0.6", lw=0.6)
    ax.set_xlabel("peak velocity |v| [m/s]")
    ax.set_ylabel(force_label("thesis", "force at peak velocity"))
    best = ", ".join(_value_text(k, v, result.start) for k, v in result.best.items())
    ax.set_title(f"design from {settings_line(result.start)}\nbest: {best}; RMS error {result.error_rel * 100:.2f} % "
                 f"of the force range (start {result.start_error_rel * 100:.1f} %)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.set_xlim(0, None)
    ax.legend(fontsize=8)
    if own:
        fig.tight_layout()
    return fig


def _value_text(key: str, value: Any, params: Any) -> str:
    """``key = value`` in the unit a set file writes the key in (units.DISPLAY_UNITS: p_gas0 in bar,
    lengths in mm); stacks and integers as they are."""
    if not isinstance(value, float):
        return f"{key} = {value}"
    from ..errors import DamperlabError
    from ..models import model_of
    from ..units import DISPLAY_UNITS
    try:
        dim = model_of(params).schema.by_name[key].dimension
    except (KeyError, DamperlabError):          # not a key of the type's schema: the SI number
        dim = ""
    unit, factor = DISPLAY_UNITS.get(dim, ("", 1.0))
    return f"{key} = {value / factor:.4g}" + (f" {unit}" if unit else "")
