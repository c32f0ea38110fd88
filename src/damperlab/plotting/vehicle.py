"""Figures of rides: time histories, the PSDs of Fig. 6.10 and the bump response of Fig. 6.11.

The plot functions draw the rides and arrays they are handed (a ride's signals by name: ``res.t``, ``res.F``),
return their Figure and write nothing; :mod:`damperlab.vehicle.figures` computes what they need and writes the
set of PNGs that ``damperlab ride`` / ``ride-compare`` and the report show. Every damper force is drawn in the
sign of (4.5) (compression < 0) unless the dyno convention is asked for, and its axis label says which."""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import Convention, choose
from ..errors import DamperlabError
from ..outputs import check_output_folder
from .core import axes, force_label, subplots

COLOURS = {"linear": "tab:blue", "lut": "tab:orange", "physical": "tab:green"}
NAMES = {"linear": "linear damper", "lut": "look-up table", "physical": "physical model"}


def figure_folder(outdir) -> Path:
    """*outdir* as a folder that exists; a folder that cannot be made is a one-line DamperlabError.

    Parameters
    ----------
    outdir : str or pathlib.Path
        The folder.
    """
    outdir = check_output_folder(outdir, "figure folder")
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DamperlabError(f"figure folder {str(outdir)!r}: cannot be created ({exc.strerror})") from None
    return outdir


def _force_label(convention: Convention, what: str = "damper force F") -> tuple[float, str]:
    """(sign to apply to the model's force F, the axis label in kN): thesis F < 0 in compression (4.5), dyno F > 0."""
    convention = choose(Convention, convention, "convention")
    sign = -1.0 if convention is Convention.DYNO else 1.0
    return sign, force_label(convention, what).replace("[N]", "[kN]").replace("  (", "\n(")


def plot_ride(res: Any, fig: Any = None, *, convention: Convention = Convention.THESIS) -> Any:
    """Road, sprung acceleration, damper compression, tyre compression and damper force against time.

    Parameters
    ----------
    res : RideResult
        A ride.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    convention : Convention or {"thesis", "dyno"}
        Sign of the damper force: "thesis" negative in compression (4.5), "dyno" positive.
    """
    t = res.t
    sign, note = _force_label(convention)
    own = fig is None
    fig, axes = subplots(fig, 5, 1, figsize=(9, 11), sharex=True)
    axes[0].plot(t, res.z_r * 1e3, lw=0.7, color="0.4", label="road z_r")
    axes[0].set_ylabel("road height [mm]")
    axes[1].plot(t, res.ddz_s, lw=0.7, color=COLOURS.get(res.damper_model))
    axes[1].set_ylabel("sprung acc. [m/s²]")
    axes[2].plot(t, res.x * 1e3, lw=0.7, color=COLOURS.get(res.damper_model))
    axes[2].axhline(0, color="k", lw=0.6, ls="--")
    axes[2].axhline(res.metrics["x_max_m"] * 1e3, color="k", lw=0.6, ls="--")
    axes[2].set_ylabel("damper compression x [mm]")
    axes[3].plot(t, (res.z_r - res.z_u) * 1e3, lw=0.7, color=COLOURS.get(res.damper_model))
    axes[3].set_ylabel("tyre compression [mm]")
    axes[4].plot(t, sign * res.F / 1e3, lw=0.7, color=COLOURS.get(res.damper_model))
    axes[4].axhline(0, color="k", lw=0.6)
    axes[4].set_ylabel(note)
    axes[4].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(f"{res.road_name}, {res.speed * 3.6:.0f} km/h, {res.damper_label}", fontsize=10)
    if own:
        fig.tight_layout()
    return fig


def plot_psd_comparison(results: Mapping[str, Any], fig: Any = None, *, title: str = "") -> Any:
    """PSDs of weighted sprung acceleration, suspension travel and tyre compression per damper (Fig. 6.10).

    Parameters
    ----------
    results : mapping of str to RideResult
        One ride per damper model ("linear", "lut", "physical").
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    title : str
        Title of the first panel.
    """
    own = fig is None
    panels = (("sprung_acc", "sprung acc. [(m/s²)²/Hz]", 1.0),
              ("weighted_sprung_acc", "weighted sprung acc. [(m/s²)²/Hz]", 1.0),
              ("suspension_travel", "suspension travel [mm²/Hz]", 1e6),
              ("tyre_compression", "tyre compression [mm²/Hz]", 1e6))
    fig, axes = subplots(fig, len(panels), 1, figsize=(8, 10), sharex=True)
    for model, res in results.items():
        psd = res.psds()
        for ax, (key, ylabel, scale) in zip(axes, panels, strict=False):
            f, p = psd[key]
            keep = (f >= 0.1) & (f <= 100.0)
            f, p = f[keep], p[keep]
            ax.loglog(f, p * scale, lw=0.9, color=COLOURS.get(model), label=NAMES.get(model, model))
            ax.set_ylabel(ylabel, fontsize=9)
    f1, f2 = next(iter(results.values())).bike.natural_frequencies()
    for ax in axes:
        for f in (f1, f2):
            ax.axvline(f, color="0.5", lw=0.6, ls=":")
        ax.grid(alpha=0.3, which="both")
        ax.set_xlim(0.1, 100)
    axes[0].legend(fontsize=8)
    axes[0].set_title((title + "; " if title else "") + f"dotted: undamped modes {f1:.2f} and {f2:.1f} Hz",
                      fontsize=10)
    axes[-1].set_xlabel("frequency [Hz]")
    if own:
        fig.tight_layout()
    return fig


def plot_bump_comparison(results: Mapping[str, Any], fig: Any = None, *, title: str = "",
                         convention: Convention = Convention.THESIS) -> Any:
    """Sprung acceleration and damper force over the speed bump per damper (Fig. 6.11): the damping force
    F - F_static (= -F_d of (6.10)), in *convention* (default the sign of (4.5), as every other figure).

    Parameters
    ----------
    results : mapping of str to RideResult
        One ride over the bump per damper model.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    title : str
        Title of the first panel.
    convention : Convention or {"thesis", "dyno"}
        Sign of the damping force: "thesis" negative in compression (4.5), "dyno" positive.
    """
    sign, note = _force_label(convention, "damping force F - F_static")
    own = fig is None
    fig, axes = subplots(fig, 3, 1, figsize=(8, 8), sharex=True)
    first = next(iter(results.values()))
    axes[0].plot(first.t, first.z_r * 1e3, color="0.3")
    axes[0].set_ylabel("road height [mm]")
    for model, res in results.items():
        axes[1].plot(res.t, res.ddz_s, lw=1.0, color=COLOURS.get(model), label=NAMES.get(model, model))
        axes[2].plot(res.t, -sign * res.F_d / 1e3, lw=1.0, color=COLOURS.get(model))
    axes[1].set_ylabel("sprung acc. [m/s²]")
    axes[2].set_ylabel(note)
    axes[2].set_xlabel("time [s]")
    axes[1].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title(title, fontsize=10)
    if own:
        fig.tight_layout()
    return fig


def plot_lut_vs_linear(lut: Any, d_s: float, ax: Any = None, *, convention: Convention = Convention.THESIS) -> Any:
    """The look-up table (PVP) and the equivalent linear damper against velocity (Fig. 6.8), in *convention*.

    Parameters
    ----------
    lut : LookupDamper
        The look-up damper: force [N] against velocity [m/s].
    d_s : float
        Damping of the equivalent linear damper [N*s/m].
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (None: a new figure).
    convention : Convention or {"thesis", "dyno"}
        Sign of the force: "thesis" negative in compression (4.5), "dyno" positive.
    """
    sign, note = _force_label(convention)
    own = ax is None
    fig, ax = axes(ax, (7, 4.5))
    v = np.linspace(min(lut.v[0], -0.6), max(lut.v[-1], 0.6), 200)
    ax.plot(lut.v, sign * lut.F / 1e3, "o--", ms=3, color=COLOURS["lut"], label=f"look-up table: {lut.name}")
    ax.plot(v, -sign * d_s * v / 1e3, color=COLOURS["linear"], label=f"linear damper, d_s = {d_s / 1e3:.2f} kN·s/m")
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    ax.set_xlabel("damper velocity x' [m/s]  (> 0 compression)")
    ax.set_ylabel(note)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if own:
        fig.tight_layout()
    return fig


def plot_weighting(f: np.ndarray, wk: np.ndarray, zuo: np.ndarray, table: tuple[Any, Any], fig: Any = None) -> Any:
    """Gain of the exact ISO 2631-1 Wk and of Zuo's fit (6.22), with the standard's table (Fig. 6.9).

    Parameters
    ----------
    f : numpy.ndarray
        Frequencies [Hz].
    wk : numpy.ndarray
        Gain of the ISO 2631-1 Wk filter at *f* [-] (:func:`damperlab.vehicle.comfort.gain`).
    zuo : numpy.ndarray
        Gain of Zuo's fit (6.22) at *f* [-].
    table : (array_like, array_like)
        The standard's Table 3: frequencies [Hz] and Wk gains [-].
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    """
    own = fig is None
    fig, (ax, ax2) = subplots(fig, 2, 1, figsize=(7, 6), sharex=True, gridspec_kw={"height_ratios": (2, 1)})
    ax.loglog(f, wk, color="k", label="ISO 2631-1 Wk (filter definition)")
    ax.loglog(f, zuo, color="tab:red", ls="--", label="Zuo's fit (6.22)")
    ax.plot(table[0], table[1], "o", ms=4, mfc="none", color="k", label="ISO 2631-1 Table 3")
    ax.set_ylabel("gain [-]")
    ax.legend(fontsize=8)
    ax2.semilogx(f, 100 * (zuo / wk - 1), color="tab:red")
    ax2.axhspan(-5, 5, color="0.9")
    ax2.set_ylabel("fit error [%]")
    ax2.set_xlabel("frequency [Hz]")
    ax2.set_ylim(-40, 40)
    for a in (ax, ax2):
        a.grid(alpha=0.3, which="both")
    if own:
        fig.tight_layout()
    return fig


def plot_road_psd(levels: Mapping[str, tuple[np.ndarray, np.ndarray]],
                  psds: Mapping[str, tuple[np.ndarray, np.ndarray, float]], ax: Any = None) -> Any:
    """Displacement PSDs of generated roads against their ISO 8608 class levels A-H (Fig. 6.7).

    Parameters
    ----------
    levels : mapping of str to (numpy.ndarray, numpy.ndarray)
        A class letter -> its level line: spatial frequencies n [cycles/m] (from 0.01) and G_d(n) [m^3]
        (:func:`damperlab.vehicle.roads.class_level`), drawn grey and named at n = 0.011.
    psds : mapping of str to (numpy.ndarray, numpy.ndarray, float)
        A class letter -> a generated road of that class: its PSD's n [cycles/m] and G_d [m^3]
        (:func:`damperlab.vehicle.roads.road_psd`) and the road's length [m].
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (None: a new figure).
    """
    own = ax is None
    fig, ax = axes(ax, (7, 5))
    for cls, (n, g) in levels.items():
        ax.loglog(n, g, color="0.75", lw=0.8)
        at = 10.0 ** np.interp(np.log10(0.011), np.log10(n), np.log10(g))    # a power law: straight in log-log
        ax.text(0.011, at * 1.1, cls, fontsize=8, color="0.4")
    for (cls, (f, g, length)), colour in zip(psds.items(), ("tab:blue", "tab:red", "tab:green", "tab:purple"),
                                             strict=False):
        ax.loglog(f, g, lw=0.8, color=colour, label=f"generated class {cls} ({length / 1e3:g} km)")
    ax.axvspan(0.05, 5.0, color="0.93", zorder=0, label="checked band 0.05-5 cycles/m")
    ax.set_xlabel("spatial frequency n [cycles/m]")
    ax.set_ylabel("displacement PSD G_d [m³]")
    ax.set_xlim(0.01, 10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("ISO 8608 class levels (grey) and Besselink roads (6.19)", fontsize=10)
    if own:
        fig.tight_layout()
    return fig


__all__ = ["plot_ride", "plot_psd_comparison", "plot_bump_comparison", "plot_lut_vs_linear", "plot_weighting",
           "plot_road_psd", "figure_folder", "plot_velocity_histogram", "COLOURS", "NAMES"]


def plot_velocity_histogram(hist: Any, ax: Any = None, *, title: str = "") -> Any:
    """The damper-velocity histogram of a ride (:mod:`damperlab.vehicle.histogram`): time share per velocity bin,
    rebound to the left (v < 0) and compression to the right, with the median and 95th-percentile speeds.

    Parameters
    ----------
    hist : VelocityHistogram
        The histogram: bin edges [m/s], time shares and percentile speeds [m/s].
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (None: a new figure).
    title : str
        Title (default: the histogram's label).
    """
    own = ax is None
    fig, ax = axes(ax, (8.5, 4.6))
    lo, hi = hist.edges[:-1], hist.edges[1:]
    share = hist.share * 100.0
    colours = ["tab:red" if d == "rebound" else "tab:blue" for d in hist.direction()]
    ax.bar(lo * 1e3, share, width=(hi - lo) * 1e3, align="edge", color=colours, edgecolor="white", lw=0.4)
    ymax = float(share.max()) if share.size else 1.0
    for name, colour, sign in (("compression", "tab:blue", 1.0), ("rebound", "tab:red", -1.0)):
        p95 = hist.percentiles.get(f"v_p95_{name}_mps")
        if p95 is not None:
            ax.axvline(sign * p95 * 1e3, color=colour, ls="--", lw=0.9)
            ax.text(sign * p95 * 1e3, ymax * 0.95, f" 95 %: {p95 * 1e3:.0f} mm/s ", color=colour, fontsize=8,
                    ha="left" if sign > 0 else "right", va="top")
    ax.axvline(0.0, color="k", lw=0.6)
    ax.text(0.02, 0.97, f"rebound {hist.share_of('rebound') * 100:.1f} % of the time", transform=ax.transAxes,
            color="tab:red", fontsize=9, va="top")
    ax.text(0.98, 0.97, f"compression {hist.share_of('compression') * 100:.1f} % of the time",
            transform=ax.transAxes, color="tab:blue", fontsize=9, va="top", ha="right")
    ax.set_xlabel("damper velocity v = dx/dt [mm/s]  (rebound < 0 < compression)")
    ax.set_ylabel(f"time share per {(hi[0] - lo[0]) * 1e3:.0f} mm/s bin [%]")
    ax.set_ylim(0, ymax * 1.12)
    ax.grid(alpha=0.3, axis="y")
    ax.set_title(title or hist.label or "damper-velocity histogram", fontsize=10)
    if own:
        fig.tight_layout()
    return fig
