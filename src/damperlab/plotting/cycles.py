"""Figures of cycles and characteristics: the CVP of Fig. 2.5, the PVP of Fig. 2.4, force-displacement loops,
and per-cycle peak forces against temperature. Each returns its Figure and writes nothing."""
from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..conventions import Convention, Direction, choose
from .core import axes, force_label, pyplot, subplots

QUARTER_COLOURS = ("tab:blue", "black", "tab:orange", "tab:red")
QUARTER_LABELS = ("compression: BDC to mid-stroke", "compression: mid-stroke to TDC",
                  "rebound: TDC to mid-stroke", "rebound: mid-stroke to BDC")


def cvp_quarters(x: np.ndarray, v: np.ndarray, x_mid: float | None = None) -> np.ndarray:
    """Quarter index 0..3 of every sample of a sine cycle (Fig. 2.5), from velocity sign and mid-stroke.

    Parameters
    ----------
    x : numpy.ndarray
        Rod position over the cycle [m].
    v : numpy.ndarray
        Rod velocity [m/s], positive in compression.
    x_mid : float, optional
        Mid-stroke position [m] (None: the middle of the range of *x*).

    Returns
    -------
    numpy.ndarray
        Quarter index 0..3 of every sample.
    """
    x = np.asarray(x)
    v = np.asarray(v)
    if x_mid is None:
        x_mid = 0.5 * (x.min() + x.max())
    comp = v >= 0
    return np.where(comp, np.where(x < x_mid, 0, 1), np.where(x > x_mid, 2, 3))


def plot_cvp(ax: Any, x: Any, v: Any, F: Any, *, x_mid: float | None = None, label_prefix: str | None = "",
             linestyle: str = "-", convention: Convention = Convention.THESIS) -> Any:
    """Force against velocity on *ax* with the four quarters of Fig. 2.5 coloured; returns the Figure.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes to draw on.
    x : array_like
        Rod position [m].
    v : array_like
        Rod velocity [m/s], positive in compression.
    F : array_like
        Force [N], in *convention*.
    x_mid : float, optional
        Mid-stroke position [m] that splits the quarters (None: the middle of the range of *x*).
    label_prefix : str, optional
        Prefix of the quarters' legend labels (None: no legend entries).
    linestyle : str
        Matplotlib line style.
    convention : Convention or {"thesis", "dyno"}
        Sign of the force, for the axis label: "thesis" negative in compression (4.5), "dyno" positive.
    """
    convention = choose(Convention, convention, "convention")
    q = cvp_quarters(x, v, x_mid)
    for k in range(4):
        sel = np.where(q == k, 1.0, np.nan)
        # keep lines continuous within a quarter: NaN elsewhere breaks them
        ax.plot(np.asarray(v) * sel, np.asarray(F) * sel, color=QUARTER_COLOURS[k], ls=linestyle,
                label=f"{label_prefix}{QUARTER_LABELS[k]}" if label_prefix is not None else None)
    ax.set_xlabel("velocity v [m/s]  (> 0 in compression)")
    ax.set_ylabel(force_label(convention))
    ax.axhline(0, color="0.7", lw=0.5)
    ax.axvline(0, color="0.7", lw=0.5)
    ax.grid(True, alpha=0.3)
    return ax.figure


def _closed(a: np.ndarray) -> np.ndarray:
    return np.append(a, a[0])


def plot_cycles(cycles: Sequence[tuple[str, np.ndarray, np.ndarray, np.ndarray]], fig: Any = None, *,
                title: str = "", convention: Convention = Convention.THESIS) -> Any:
    """CVP with the four quarters coloured (Fig. 2.5) and force-displacement loops, for (label, x, v, F) cycles.

    Parameters
    ----------
    cycles : sequence of (str, numpy.ndarray, numpy.ndarray, numpy.ndarray)
        (label, x [m], v [m/s], F [N]) of each cycle, one period without its repeated end point.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    title : str
        Title of the figure.
    convention : Convention or {"thesis", "dyno"}
        Sign of the forces given, for the axis labels.
    """
    convention = choose(Convention, convention, "convention")
    fig, (ax_v, ax_x) = subplots(fig, 1, 2, figsize=(12, 4.6), layout="constrained")
    styles = ("-", "--", ":", "-.")
    for i, (label, x, v, F) in enumerate(cycles):
        ls = styles[i % len(styles)]
        plot_cvp(ax_v, _closed(x), _closed(v), _closed(F), label_prefix="" if i == 0 else None, linestyle=ls,
                 convention=convention)
        ax_x.plot(_closed(x) * 1e3, _closed(F), ls=ls, label=label)
    ax_v.legend(fontsize=7, loc="best")
    ax_v.set_title("CVP (quarters as Fig. 2.5)")
    ax_x.set_xlabel("compression x [mm]")
    ax_x.set_ylabel(force_label(convention))
    ax_x.set_title("force-displacement")
    ax_x.grid(alpha=0.3)
    ax_x.legend(fontsize=7)
    if title:
        fig.suptitle(title)
    return fig


def plot_pvp(pvps: Sequence[Any], ax: Any = None, *, title: str = "",
             convention: Convention = Convention.THESIS) -> Any:
    """Force at peak velocity against |v|, compression and rebound separately (Fig. 2.4), for several PVPs.

    Parameters
    ----------
    pvps : sequence of PVP
        The PVPs; the first drawn with markers, the rest dashed.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (None: a new figure).
    title : str
        Title (default: "PVP" and the amplitude).
    convention : Convention or {"thesis", "dyno"}
        Sign of the forces given, for the axis label.
    """
    convention = choose(Convention, convention, "convention")
    own = ax is None
    fig, ax = axes(ax, (7, 4.8))
    for i, pvp in enumerate(pvps):
        ls = "-" if i == 0 else ("--", ":", "-.")[(i - 1) % 3]
        tag = f" ({pvp.label})" if pvp.label and len(pvps) > 1 else ""
        for direction, colour, marker in ((Direction.REBOUND, "tab:red", "o"),
                                          (Direction.COMPRESSION, "tab:blue", "s")):
            v, F = pvp.branch(direction)
            if v.size:
                ax.plot(v, F, marker=marker if i == 0 else None, ms=4, ls=ls, color=colour,
                        label=direction + tag)
    ax.axhline(0, color="0.6", lw=0.6)
    ax.set_xlabel("peak velocity |v| [m/s]")
    ax.set_ylabel(force_label(convention, "force at peak velocity"))
    amp = f", amplitude {pvps[0].amplitude * 1e3:.3g} mm" if pvps and pvps[0].amplitude else ""
    ax.set_title(title or f"PVP{amp}")
    ax.set_xlim(0, None)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if own:
        fig.tight_layout()
    return fig


def plot_pvp_groups(curves: Sequence[tuple[str, Any]], ax: Any = None, *, models: Sequence[tuple[str, Any]] = (),
                    title: str = "", convention: Convention = Convention.THESIS) -> Any:
    """PVPs of several settings overlaid (Fig. 2.4): one colour per setting, rebound solid with circles,
    compression dashed with squares; *models* drawn as wide pale bands in the colour of their setting.

    Parameters
    ----------
    curves : sequence of (str, PVP)
        (setting name, PVP) of each setting, one colour each.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (None: a new figure).
    models : sequence of (str, PVP)
        Model PVPs, drawn as wide pale bands in the colour of the setting their name ("model, NAME") names.
    title : str
        Title of the axes.
    convention : Convention or {"thesis", "dyno"}
        Sign of the forces given, for the axis label.
    """
    convention = choose(Convention, convention, "convention")
    own = ax is None
    fig, ax = axes(ax, (8.5, 5.4))
    cmap = pyplot().get_cmap("tab10")
    colour_of: dict[str, object] = {}
    for i, (name, pvp) in enumerate(curves):
        colour = cmap(i % 10)
        colour_of[name] = colour
        for direction, ls, marker in ((Direction.REBOUND, "-", "o"), (Direction.COMPRESSION, "--", "s")):
            v, F = pvp.branch(direction)
            if v.size:
                ax.plot(v, F, ls=ls, marker=marker, ms=4, color=colour, label=f"{name}: {direction}", zorder=3)
    for name, pvp in models:
        # wide and pale, beneath the measured curves, so that a model on top of its measurement still shows
        colour = colour_of.get(name.replace("model, ", ""), "0.3")
        for k, direction in enumerate((Direction.REBOUND, Direction.COMPRESSION)):
            v, F = pvp.branch(direction)
            if v.size:
                ax.plot(v, F, ls="-", lw=6, alpha=0.25, color=colour, zorder=1,
                        label=f"{name}" if k == 0 else None)
    ax.axhline(0, color="0.6", lw=0.6)
    ax.set_xlabel("peak velocity |v| [m/s]")
    ax.set_ylabel(force_label(convention, "force at peak velocity"))
    ax.set_title(title or "PVP")
    ax.set_xlim(0, None)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2 if len(curves) + len(models) > 3 else 1)
    if own:
        fig.tight_layout()
    return fig


def plot_force_temperature(tables: Sequence[tuple[str, Any]], fig: Any = None, *,
                           convention: Convention = Convention.THESIS, title: str = "",
                           slope: Callable[[np.ndarray, np.ndarray], float | None] | None = None) -> Any:
    """Peak forces (compression, rebound) and energy per cycle against the cycle's mean temperature, with the
    least-squares line of each where *slope* finds one.

    Parameters
    ----------
    tables : sequence of (str, CycleTable)
        (label, per-cycle table) of each record: temperature [degC], peak forces [N], energy [J].
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    convention : Convention or {"thesis", "dyno"}
        Sign of the forces drawn: "thesis" as the tables hold them (4.5), "dyno" reversed.
    title : str
        Title of the figure.
    slope : callable, optional
        (temperature [degC], values) -> the slope per degC, or None where the temperature does not vary
        (:func:`damperlab.analysis.temperature.slope`); None draws no fitted lines.
    """
    convention = choose(Convention, convention, "convention")
    sign = -1.0 if convention is Convention.DYNO else 1.0
    fig, (ar, ac, ae) = subplots(fig, 1, 3, figsize=(15, 4.6), layout="constrained")
    markers = "osD^v<>"
    for i, (label, tab) in enumerate(tables):
        T = tab.temperature_C
        used = tab.used
        mk = markers[i % len(markers)]
        tag = f", {label}" if len(tables) > 1 else ""
        for ax, y, colour, name in ((ar, sign * tab.F_reb_peak, "tab:red", "rebound peak"),
                                    (ac, sign * tab.F_comp_peak, "tab:blue", "compression peak"),
                                    (ae, tab.energy, "tab:green", "energy per cycle (6.20)")):
            ax.plot(T[used], y[used], mk, ms=4, color=colour, alpha=0.85, label=name + tag)
            if (~used).any():
                ax.plot(T[~used], y[~used], mk, ms=5, mfc="none", color="0.5",
                        label="left out (start-up)" if i == 0 else None)
            k = None if slope is None else slope(T[used], y[used])
            if k is not None:
                fit = np.polyfit(T[used], y[used], 1)
                tt = np.array([np.nanmin(T[used]), np.nanmax(T[used])])
                unit = "J" if ax is ae else "N"
                ax.plot(tt, np.polyval(fit, tt), "-", color=colour, lw=0.8,
                        label=f"fit: {k:+.3g} {unit}/°C" + tag)
    for ax, what in ((ar, force_label(convention, "rebound peak force")),
                     (ac, force_label(convention, "compression peak force")),
                     (ae, "energy dissipated per cycle [J]")):
        ax.set_xlabel("mean temperature of the cycle [°C]")
        ax.set_ylabel(what)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    ar.set_title("rebound peak per cycle")
    ac.set_title("compression peak per cycle")
    ae.set_title("energy per cycle")
    if title:
        fig.suptitle(title)
    return fig
