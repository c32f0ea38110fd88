"""Figures for the workbench: damperlab's own figures (damperlab.plotting) written into the working folder and
shown in the page as PNG (data URL), with the file kept for download.

Every figure the workbench shows passes :func:`save`, which gives each axis a sensible minimum range
(:func:`spanned`): one run's PVP point at 0.18829 m/s is drawn on 0.179..0.198 m/s, not on the
0.18827..0.18832 m/s that an autoscale gives a single value (0.1 % of it).
"""
from __future__ import annotations

import base64
from pathlib import Path

from .. import plotting
from ..plotting.spans import MIN_SPAN_REL, rounded_out, span_axes, spanned


def data_url(path: str | Path) -> str:
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")


def save(fig, path: Path) -> Path:
    """Save a figure (damperlab.plotting) as PNG (100 dpi: sharp on screen, light to send) and close it, through
    damperlab's one figure writer (:func:`damperlab.plotting.save`: atomic, the format its extension names);
    its axes span their data with a minimum range first (:func:`span_axes`)."""
    span_axes(fig)
    return plotting.save(fig, path, dpi=100, tight=False)


def new(w: float = 7.5, h: float = 4.2, rows: int = 1, cols: int = 1, **kw):
    return plotting.pyplot().subplots(rows, cols, figsize=(w, h), **kw)


__all__ = ["data_url", "save", "new", "spanned", "rounded_out", "span_axes", "MIN_SPAN_REL"]
