"""Saving a figure: atomically, in the format its extension names, with damperlab's mark in its metadata."""
from __future__ import annotations

from pathlib import Path
from typing import Any

from .atomic import atomic_path
from .formats import FIGURE_SUFFIXES, check_format
from .session import mark_line


def save_figure(fig: Any, path: str | Path, what: str = "figure", **savefig_kwargs: Any) -> Path:
    """``fig.savefig`` through a temporary file, with damperlab's mark in the PNG/SVG/PDF metadata.

    Parameters
    ----------
    fig : Figure
        The figure.
    path : str or pathlib.Path
        The target file; its extension names the format (:data:`FIGURE_SUFFIXES`: png, pdf, svg).
    what : str
        What it is, for messages.
    savefig_kwargs : Any
        Further arguments of ``Figure.savefig`` (dpi, bbox_inches, ...).
    """
    target = Path(path)
    fmt = check_format(target, what, FIGURE_SUFFIXES)
    meta: dict[str, str] = {}
    if fmt == "png":
        meta = {"Software": mark_line()}
    elif fmt in ("svg", "pdf"):
        meta = {"Creator": mark_line()}
    with atomic_path(target, what) as tmp:
        fig.savefig(tmp, format=fmt, metadata=meta or None, **savefig_kwargs)
    return target
