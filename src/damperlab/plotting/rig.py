"""Figures of rig data: the residual analysis (Fig. 3.5), cycle averaging (Figs. 3.6, 3.7), model against
measurement and E_NRMS against frequency (Fig. 5.7), the trajectory preview and the rig's limits (Fig. 3.3).
Each returns its Figure and writes nothing."""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..conventions import Convention, choose
from ..errors import DamperlabError
from .core import axes, force_label, subplots


def plot_residual(ra: Any, ax: Any = None, *, title: str = "", unit: str = "N") -> Any:
    """Residual against cut-off for each order, the noise line and the chosen cut-off (Fig. 3.5).

    Parameters
    ----------
    ra : ResidualAnalysis
        The residual analysis.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (None: a new figure).
    title : str
        Title of the axes.
    unit : str
        Unit of the signal, for the labels (e.g. "N").
    """
    own = ax is None
    fig, ax = axes(ax, (7.5, 4.8))
    for k, order in enumerate(ra.orders):
        ax.plot(ra.cutoffs_hz, ra.residuals[k], lw=1.6 if order == ra.order else 1.0, label=f"order {order}")
    f = np.array([0.0, -ra.line_intercept / ra.line_slope if ra.line_slope < 0 else ra.nyquist_hz])
    ax.plot(f, ra.noise_line(f), "--", color="k", lw=1.0,
            label=f"noise line (order {ra.order}), intercept {ra.line_intercept:.3g} {unit}")
    lo, hi = ra.fit_band_hz
    ax.axvspan(lo, hi, color="0.9", zorder=0, label="band the noise line is fitted on")
    ax.axhline(ra.line_intercept, color="0.4", lw=0.8, ls=":")
    ax.plot([ra.auto_cutoff_hz], [ra.line_intercept], "o", color="k",
            label=f"automatic cut-off {ra.auto_cutoff_hz:.0f} Hz")
    if abs(ra.cutoff_hz - ra.auto_cutoff_hz) > 1e-9:
        ax.plot([ra.cutoff_hz], [ra.residual_at_cutoff], "s", color="tab:red",
                label=f"chosen cut-off {ra.cutoff_hz:.0f} Hz")
    ax.set_xlim(0, ra.nyquist_hz)
    top = max(3.0 * ra.line_intercept, 1.2 * ra.residual_at_cutoff)
    ax.set_ylim(0, top if top > 0 else None)
    ax.set_xlabel("cut-off frequency $f_{co}$ [Hz]")
    ax.set_ylabel(f"residual R($f_{{co}}$) [{unit}]")
    ax.set_title(title or "Residual analysis (3.1)")
    ax.text(0.98, 0.97, f"at {ra.cutoff_hz:.0f} Hz, order {ra.order}:\n"
            f"signal distortion {ra.distortion_rms:.2f} {unit} RMS\n"
            f"passed noise {ra.passed_noise_rms:.2f} {unit} RMS",
            transform=ax.transAxes, ha="right", va="top", fontsize=9,
            bbox=dict(boxstyle="round", fc="white", ec="0.7"))
    ax.legend(loc="center right", fontsize=8)
    ax.grid(alpha=0.3)
    if own:
        fig.tight_layout()
    return fig


def plot_deviation(av: Any, fig: Any = None, *, title: str = "") -> Any:
    """R(N_avg) of (3.4) against N_avg (Fig. 3.6), and the measured noise reduction beside 10 log10(N_avg) (3.3).

    Parameters
    ----------
    av : damperlab.measurements.CycleAverage
        The averaged cycle: its deviation R(N_avg) [N] and noise estimates [N].
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    title : str
        Title of the left panel.
    """
    own = fig is None
    n = np.arange(1, av.n_avg + 1)
    fig, (ax, ad) = subplots(fig, 1, 2, figsize=(11, 4.2))
    ax.plot(n, av.deviation, "o-", ms=3, label="R($N_{avg}$) (3.4), this record")
    if av.noise_single_rms:
        ax.plot(n, av.noise_single_rms * np.sqrt(1.0 - 1.0 / n), "--", color="0.4",
                label=r"independent noise: $\sigma_1\sqrt{1 - 1/N_{avg}}$")
    ax.set_xlabel("number of cycle averages $N_{avg}$")
    ax.set_ylabel("RMS deviation from a single cycle [N]")
    ax.set_title(title or "RMS deviation between a single and an averaged cycle (3.4)", fontsize=10)
    ax.set_xlim(0, av.n_avg + 1)
    ax.set_ylim(0, None)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    nn = np.linspace(1, av.n_avg, 200)
    ad.plot(nn, 10.0 * np.log10(nn), "--", color="0.4", label="expected $10\\log_{10} N_{avg}$ (3.3)")
    ne, db = av.reduction_curve()
    if ne.size:
        ad.plot(ne, db, "o", ms=4, color="tab:blue", label="measured (alternating average)")
    ad.set_xlabel("number of cycle averages $N_{avg}$")
    ad.set_ylabel("noise reduction [dB]")
    ad.set_title("noise reduction by averaging", fontsize=10)
    ad.set_xlim(0, av.n_avg + 1)
    ad.grid(alpha=0.3)
    ad.legend(fontsize=8, loc="lower right")
    if own:
        fig.tight_layout()
    return fig


def plot_averaged_cycles(av: Any, fig: Any = None, *, counts: tuple[int, ...] = (1, 5, 10, 30), title: str = "",
                         convention: Convention = Convention.THESIS) -> Any:
    """Force over one cycle for several numbers of averages (Fig. 3.7), with a zoom on the peak; the cycle's
    forces as the record holds them (*convention* names their sign).

    Parameters
    ----------
    av : damperlab.measurements.CycleAverage
        The averaged cycle and its single cycles.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    counts : tuple of int
        Numbers of averaged cycles N_avg to draw (those above the cycles averaged are left out; the total is
        added).
    title : str
        Title of the figure.
    convention : Convention or {"thesis", "dyno"}
        Sign of the forces, for the axis label.
    """
    convention = choose(Convention, convention, "convention")
    own = fig is None
    counts = tuple(c for c in counts if c <= av.n_avg) or (av.n_avg,)
    if counts[-1] != av.n_avg:
        counts = counts + (av.n_avg,)
    fig, (ax, az) = subplots(fig, 1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [3, 2]})
    k_peak = int(np.argmax(np.abs(av.F)))
    half = max(av.t.size // 40, 3)
    sl = slice(max(k_peak - half, 0), min(k_peak + half, av.t.size))
    for c in counts:
        Fc = av.cycles_F[:c].mean(axis=0)
        ax.plot(av.t, Fc, lw=1.0, label=f"$N_{{avg}}$ = {c}")
        az.plot(av.t[sl] * 1e3, Fc[sl], lw=1.2)
    ax.set_xlabel("time within the cycle from BDC [s]")
    ax.set_ylabel(force_label(convention))
    ax.set_title(title or "Force over one cycle for different numbers of averages")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    az.set_xlabel("time within the cycle [ms]")
    az.set_title("zoom on the force peak")
    az.grid(alpha=0.3)
    if own:
        fig.tight_layout()
    return fig


def draw_comparison(c: Any, ax: Any, *, title: str = "", convention: Convention = Convention.THESIS) -> Any:
    """Measured (filtered) and model force against time on the axes *ax*; returns the Figure.

    Parameters
    ----------
    c : damperlab.analysis.Comparison
        The comparison: t [s], F_measured [N], F_model [N].
    ax : matplotlib.axes.Axes
        Axes to draw on.
    title : str
        Title (default: E_RMS [N] and E_NRMS [%]).
    convention : Convention or {"thesis", "dyno"}
        Sign of the forces given, for the axis label.
    """
    convention = choose(Convention, convention, "convention")
    ax.plot(c.t, c.F_measured, lw=1.0, label="measured (filtered)")
    ax.plot(c.t, c.F_model, "k--", lw=1.0, label="model")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(force_label(convention))
    ax.set_title(title or f"model against measurement: E_RMS {c.e_rms:.3g} N, E_NRMS {c.e_nrms:.2%}",
                 fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return ax.figure


def plot_comparisons(comparisons: Sequence[Any], fig: Any = None, *, titles: Sequence[str] | None = None,
                     convention: Convention = Convention.THESIS) -> Any:
    """Measured and model force against time, one panel per comparison.

    Parameters
    ----------
    comparisons : sequence of damperlab.analysis.Comparison
        The comparisons, one panel each.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    titles : sequence of str, optional
        One title per panel.
    convention : Convention or {"thesis", "dyno"}
        Sign of the forces given, for the axis labels.
    """
    convention = choose(Convention, convention, "convention")
    n = len(comparisons)
    if n == 0:
        raise DamperlabError("nothing to plot: no comparisons")
    own = fig is None
    fig, axs = subplots(fig, n, 1, figsize=(9, 3.2 * n + 0.6), squeeze=False)
    for i, (c, ax) in enumerate(zip(comparisons, axs[:, 0], strict=False)):
        draw_comparison(c, ax, title=titles[i] if titles else "", convention=convention)
    if own:
        fig.tight_layout()
    return fig


def plot_enrms_vs_frequency(series: Sequence[tuple[str, Sequence[float], Sequence[float]]], ax: Any = None, *,
                            title: str = "") -> Any:
    """E_NRMS against excitation frequency (Fig. 5.7) for (label, freqs, e_nrms) series.

    Parameters
    ----------
    series : sequence of (str, sequence of float, sequence of float)
        (label, frequencies [Hz], E_NRMS as fractions) of each series.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (None: a new figure).
    title : str
        Title of the axes.
    """
    from matplotlib.ticker import FuncFormatter
    own = ax is None
    fig, ax = axes(ax, (6.5, 4.2))
    for label, f, e in series:
        order = np.argsort(f)
        ax.plot(np.asarray(f)[order], 100 * np.asarray(e)[order], "o-", ms=4, label=label)
    ax.set_xscale("log")
    plain = FuncFormatter(lambda v, _: f"{v:g}")      # 0.5, 1, 2 rather than 2 x 10^0 on a short log axis
    ax.xaxis.set_major_formatter(plain)
    f_all = np.concatenate([np.asarray(f, dtype=float) for _, f, _ in series])
    short = f_all.max() < 10 * f_all.min()           # less than a decade: label every minor tick, else 2 and 5
    ax.xaxis.set_minor_formatter(FuncFormatter(
        lambda v, _: f"{v:g}" if short or round(v / 10 ** np.floor(np.log10(v))) in (2, 5) else ""))
    ax.tick_params(axis="x", which="minor", labelsize=8)
    ax.set_xlabel("excitation frequency f [Hz]")
    ax.set_ylabel("$E_{NRMS}$ [%]")
    ax.set_title(title or "normalised RMS model error (5.7)")
    ax.set_ylim(0, None)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    if own:
        fig.tight_layout()
    return fig


def plot_preview(pv: Any, fig: Any = None, title: str = "") -> Any:
    """Panel 5 of Fig. 3.4: the trajectory and its predicted force (sign of (4.5)).

    Parameters
    ----------
    pv : Preview
        The preview: t [s], x [m], force [N].
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (None: a new one).
    title : str
        Title (default: the excitation).
    """
    own = fig is None
    fig, (ax, az) = subplots(fig, 2, 1, figsize=(8, 5), sharex=True)
    ax.plot(pv.t, pv.x * 1e3, color="tab:blue")
    ax.set_ylabel("damper compression x [mm]")
    ax.grid(alpha=0.3)
    if pv.force is not None:
        az.plot(pv.t, pv.force / 1e3, color="tab:red")
    az.set_ylabel("predicted force [kN]\n(sign of (4.5): compression < 0)")
    az.set_xlabel("time [s]")
    az.grid(alpha=0.3)
    ax.set_title(title or f"preview: {pv.excitation.describe()}")
    if own:
        fig.tight_layout()
    return fig
def plot_limits(ax: Any = None, dims: Any = None, limits: Any = None, *,
                params: Any = None, force_limit: tuple[float | None, float] | None = None, title: str = "") -> Any:
    """Fig. 3.3: the attainable sine amplitude against frequency from the rig's limits, with the damper's stroke.

    Parameters
    ----------
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (None: a new figure).
    dims : DamperDimensions, optional
        The installed damper's dimensions (draws its half-stroke [m, shown in mm]).
    limits : RigLimits
        The rig's limits (:class:`damperlab.rig.interface.RigLimits`; Table 3.1 by default there).
    params : DamperParams, optional
        The damper model, named with its force-limited speed (with *dims* and *force_limit*).
    force_limit : (float or None, float), optional
        The peak speed [m/s] at which the damper's force reaches the load cell's range (None: none below the speed
        limit) and the largest |F| there [N] (:func:`damperlab.rig.limits.force_limited_speed` at the
        amplitude ``min(half-stroke, x_max / 2)``); drawn with *params*.
    title : str
        Title of the axes.
    """
    if limits is None:
        raise DamperlabError("the Fig. 3.3 figure needs the rig's limits (damperlab.rig.interface.RigLimits)")
    own = ax is None
    lim = limits
    f = np.logspace(-1, math.log10(lim.bandwidth_hz * 1.5), 400)
    w = 2 * math.pi * f
    fig, ax = axes(ax, (8, 5))
    ax.loglog(f, np.full_like(f, lim.ram_stroke / 2 * 1e3), ":", color="0.4", label=f"ram stroke {lim.ram_stroke * 1e3:g} mm (amplitude {lim.ram_stroke * 500:g} mm)")
    ax.loglog(f, lim.max_speed / w * 1e3, "--", color="tab:orange", label=f"ram speed {lim.max_speed:.2f} m/s")
    ax.loglog(f, lim.max_acceleration / w ** 2 * 1e3, "--", color="tab:purple",
              label=f"ram acceleration {lim.max_acceleration:.0f} m/s$^2$")
    rig = lim.attainable_amplitude(f)
    inside = f <= lim.bandwidth_hz
    ax.loglog(f[inside], rig[inside] * 1e3, color="k", lw=2.2, label="attainable by the rig")
    ax.axvline(lim.bandwidth_hz, color="tab:gray", lw=1, label=f"controller bandwidth {lim.bandwidth_hz:g} Hz")
    if dims is not None:
        half = (dims.x_range[1] - dims.x_range[0]) / 2
        ax.loglog(f, np.full_like(f, half * 1e3), color="tab:blue", lw=1.2,
                  label=f"damper half-stroke {half * 1e3:.1f} mm (S = {dims.stroke * 1e3:g} mm)")
        both = np.minimum(rig, half)
        if params is not None and force_limit is not None:
            v_f, peak = force_limit
            nc = "" if params.n_c is None else f", n_c {params.n_c:g}"
            if v_f is not None:
                ax.loglog(f, v_f / w * 1e3, "-.", color="tab:red",
                          label=f"load cell {lim.load_cell_range / 1e3:g} kN reached at {v_f:.2f} m/s ({params.name}{nc})")
                both = np.minimum(both, v_f / w)
            else:
                ax.plot([], [], " ", label=f"{params.name}{nc}: {peak / 1e3:.1f} kN at {lim.max_speed:.2f} m/s, "
                                           f"within the {lim.load_cell_range / 1e3:g} kN load cell")
        ax.fill_between(f[inside], 1e-2, both[inside] * 1e3, color="tab:green", alpha=0.15,
                        label="attainable with this damper")
    ax.set_xlim(f[0], f[-1])
    ax.set_ylim(0.3, 400)
    ax.set_xlabel("excitation frequency [Hz]")
    ax.set_ylabel("sine amplitude [mm]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title(title or "Attainable ram amplitude against frequency (as Fig. 3.3)")
    if own:
        fig.tight_layout()
    return fig


