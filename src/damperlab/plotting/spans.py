"""Axis ranges that span their data: a single value or a flat trace is drawn on a sensible minimum range
(the workbench's figures and live chart, issue 27 section 8), instead of the 0.1 %-wide range an autoscale
gives one point (one run's PVP at 0.18829 m/s drawn on 0.18827..0.18832 m/s).
"""
from __future__ import annotations

import math
from typing import Any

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


def span_axes(fig: Any) -> None:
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
