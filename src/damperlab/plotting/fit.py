"""Figures of fits: per-run coefficients against Re with the fitted correlation (Figs. 5.3-5.5).
Returns the Figure and writes nothing."""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np

from .core import axes, pyplot


def plot_correlation(fits: list[tuple[Any, str]], ax: Any = None, *, title: str = "", group: Any = None,
                     truth: dict[str, dict[str, float]] | None = None,
                     equations: Mapping[str, tuple[str, str]] | None = None) -> Any:
    """Per-run coefficients (95 % CIs) against Re with the fitted correlation, dashed (Figs. 5.3-5.5).

    *group* (optional, one label per run) splits the runs, for example by the
    needle setting, each drawn with the correlation at its own area ratio.
    *truth* (key -> k, C1, C2) adds the correlation a synthetic campaign was made with, dotted.

    Parameters
    ----------
    fits : list of (CorrelationFit, str)
        The fitted correlations, each with a label.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (None: a new figure).
    title : str
        Title of the axes.
    group : sequence, optional
        One label per run (e.g. its n_c [clicks]) that splits the runs.
    truth : dict of str to dict of str to float, optional
        Correlation key -> k, C1, C2 (dimensionless) a synthetic campaign was made with (drawn with each fit's
        own ``predict`` at those constants).
    equations : mapping of str to (str, str), optional
        Correlation key -> (name, equation number) for the legend
        (:data:`damperlab.fit.correlations.CORRELATIONS`: "v_c" -> ("valve, compression", "(5.3)")).
    """
    plt = pyplot()
    equations = equations or {}
    own = ax is None

    fig, ax = axes(ax, (7.2, 4.8))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    n_col = 0
    truth_labelled = False
    for fit, label in fits:
        groups = [None] if group is None else sorted(set(group))
        for j, g in enumerate(groups):
            sel = np.ones(fit.Re.size, bool) if g is None else np.asarray(group) == g
            col = colors[n_col % len(colors)]
            n_col += 1
            lab = label if g is None else f"{label}, n_c = {g}"
            ax.errorbar(fit.Re[sel], fit.zeta[sel], yerr=1.96 * fit.zeta_sigma[sel], fmt="o", ms=5, color=col,
                        capsize=2, label=lab)
            order = np.argsort(fit.Re[sel])
            Re_s = np.geomspace(fit.Re[sel].min() * 0.9, fit.Re[sel].max() * 1.1, 100)
            # along a series of runs the area ratio follows Re (a valve lifts more with speed): interpolate in log Re
            rat = np.exp(np.interp(np.log(Re_s), np.log(fit.Re[sel][order]), np.log(fit.ratio[sel][order])))
            ax.plot(Re_s, fit.predict(Re_s, rat), "--", color=col, lw=1.2,
                    label=f"fit {equations.get(fit.key, ('', ''))[1]}, $R^2$ = {fit.r2:.4f}" if j == 0 else None)
            if truth and fit.key in truth:
                true_fit = dataclasses.replace(fit, values={n: truth[fit.key][n] for n in ("k", "C1", "C2")})
                ax.plot(Re_s, true_fit.predict(Re_s, rat), ":",
                        color="0.25", lw=1.0, label=None if truth_labelled else "truth of the synthetic rig")
                truth_labelled = True
    ax.set_xscale("log")
    ax.set_xlabel("Reynolds number Re (4.30)")
    ax.set_ylabel(r"flow-resistance coefficient $\zeta$")
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2 if group is not None else 1)
    if own:
        fig.tight_layout()
    return fig


