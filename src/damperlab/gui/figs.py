"""Figures for the workbench: damperlab's own figures (damperlab.plotting) written into the working folder and
shown in the page as PNG (data URL), with the file kept for download.

Every figure the workbench shows passes :func:`save`, which gives each axis a sensible minimum range
(:func:`spanned`): one run's PVP point at 0.18829 m/s is drawn on 0.179..0.198 m/s, not on the
0.18827..0.18832 m/s that matplotlib's autoscale gives a single value (0.1 % of it).
"""
from __future__ import annotations

import base64
import math
from pathlib import Path

from .. import plotting

#: the smallest range an axis spans, as a fraction of the largest magnitude it shows: a tenth, so that a
#: single value or a flat trace reads as what it is (ticks at round numbers near it, no offset notation)
MIN_SPAN_REL = 0.1


def spanned(lo: float, hi: float, floor: float = 0.0, rel: float = MIN_SPAN_REL) -> tuple[float, float]:
    """Axis limits that hold [lo, hi] and span at least max(*floor*, *rel* x the largest magnitude), widened
    about the middle; limits that span enough already are returned unchanged."""
    lo, hi = (float(lo), float(hi)) if lo <= hi else (float(hi), float(lo))
    need = max(floor, rel * max(abs(lo), abs(hi)))
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi - lo >= need or need <= 0.0:
        return lo, hi
    mid = 0.5 * (lo + hi)
    return mid - 0.5 * need, mid + 0.5 * need


def rounded_out(lo: float, hi: float) -> tuple[float, float]:
    """[lo, hi] widened outwards to a round step (a tenth of a power of ten of the span), for axis labels."""
    span = hi - lo
    if not (math.isfinite(span) and span > 0):
        return lo, hi
    step = 10.0 ** math.floor(math.log10(span / 2))
    return math.floor(lo / step) * step, math.ceil(hi / step) * step


def span_axes(fig) -> None:
    """Widen every linear data axis of *fig* (not colour bars) that spans less than :func:`spanned` asks."""
    for ax in fig.get_axes():
        if getattr(ax, "_colorbar", None) is not None or not ax.has_data():
            continue
        for get, set_, scale in ((ax.get_xlim, ax.set_xlim, ax.get_xscale()),
                                 (ax.get_ylim, ax.set_ylim, ax.get_yscale())):
            if scale != "linear":
                continue
            lo, hi = get()
            new = spanned(lo, hi)
            if new != (min(lo, hi), max(lo, hi)):
                set_(*(new if lo <= hi else new[::-1]))


def data_url(path: str | Path) -> str:
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")


def save(fig, path: Path) -> Path:
    """Save a figure (damperlab.plotting) as PNG (100 dpi: sharp on screen, light to send) and close it, through
    damperlab's one figure writer (:func:`damperlab.plotting.save`: atomic, the format its extension names);
    its axes span their data with a minimum range first (:func:`span_axes`)."""
    span_axes(fig)
    return plotting.save(fig, path, dpi=100, tight=False)


def new(w: float = 7.5, h: float = 4.2, rows: int = 1, cols: int = 1, **kw):
    from ..plotting import pyplot
    return pyplot().subplots(rows, cols, figsize=(w, h), **kw)


__all__ = ["data_url", "save", "new", "spanned", "rounded_out", "span_axes", "MIN_SPAN_REL"]
