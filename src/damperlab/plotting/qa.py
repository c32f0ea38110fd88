"""The band plot of a production test (issue 26): every part's resisting force over the spec's tolerance bands,
rebound and compression side by side, failing points marked."""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from .core import subplots

#: colour of the parts that pass, of a failing point, of the band
PASS_COLOUR, FAIL_COLOUR, BAND_COLOUR = "#4a6fa5", "#d62728", "#2ca02c"


def plot_bands(bands: Mapping[str, Mapping[str, Sequence[float]]],
               parts: Sequence[tuple[str, Mapping[str, tuple[Sequence[float], Sequence[float], Sequence[bool]]]]],
               fig: Any = None, *, title: str = "", highlight: str | None = None) -> Any:
    """One panel per direction: the band (lo to hi, nominal dashed) against peak speed, each part's points joined,
    its failing points marked with a red cross; returns the Figure.

    Parameters
    ----------
    bands : mapping
        direction -> {"v": speeds [m/s], "lo": lower edges [N], "hi": upper edges [N], "nominal": [N]}, sorted by
        speed; a key "curve" with speeds, lo and hi of a band curve may be given as "curve_v", "curve_lo",
        "curve_hi" (drawn as a shaded band; else the targets are drawn as bars).
    parts : sequence of (str, mapping)
        (serial, direction -> (speeds [m/s], resisting forces [N], passed)).
    fig : Figure, optional
        The (empty) figure to draw into.
    title : str
        The figure's title.
    highlight : str, optional
        A serial drawn in front and in colour, the others faint (a part's sheet).
    """
    directions = list(bands)
    fig, axs = subplots(fig, 1, len(directions), figsize=(10.0, 4.2), layout="constrained", squeeze=False)
    for ax, d in zip(axs[0], directions, strict=True):
        b = bands[d]
        if "curve_v" in b:
            ax.fill_between(b["curve_v"], b["curve_lo"], b["curve_hi"], color=BAND_COLOUR, alpha=0.15, lw=0,
                            label="band")
        for i, (v, lo, hi) in enumerate(zip(b["v"], b["lo"], b["hi"], strict=True)):
            w = 0.04 * max(b["v"])
            ax.fill_between([v - w, v + w], [lo, lo], [hi, hi], color=BAND_COLOUR, alpha=0.3, lw=0,
                            label="band at a judged speed" if i == 0 else None)
        ax.plot(b["v"], b["nominal"], "--", color=BAND_COLOUR, lw=1, label="target")
        n_fail = 0
        for serial, by_dir in parts:
            if d not in by_dir:
                continue
            vs, Fs, oks = by_dir[d]
            front = highlight is None or serial == highlight
            ax.plot(vs, Fs, "-o", ms=3, lw=1.6 if highlight and front else 0.8,
                    color=PASS_COLOUR if front else "#bbbbbb", alpha=0.9 if front else 0.5, zorder=3 if front else 2,
                    label=serial if highlight and front else None)
            bad = [(vi, Fi) for vi, Fi, o in zip(vs, Fs, oks, strict=True) if not o]
            if bad:
                n_fail += len(bad) if front else 0
                ax.plot([x for x, _ in bad], [y for _, y in bad], "x", ms=9, mew=2, color=FAIL_COLOUR, zorder=4,
                        alpha=1.0 if front else 0.5)
        if n_fail:
            ax.plot([], [], "x", ms=9, mew=2, color=FAIL_COLOUR, label=f"failing point ({n_fail})")
        ax.set_title(d)
        ax.set_xlabel("peak speed |v| [m/s]")
        ax.set_ylabel("resisting force at peak speed [N]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    if title:
        fig.suptitle(title)
    return fig
