"""Former home of damperlab's figures; they live in :mod:`damperlab.plotting` now (plot functions there take
``ax``/``fig``, return the Figure and write nothing). Kept for code written against this module during the
transition: the helpers are re-exported, and the two figure writers keep their old ``(results, path, title)``
form."""
from __future__ import annotations

from pathlib import Path
from typing import Any

from . import plotting
from .plotting import (  # noqa: F401
    QUARTER_COLOURS,
    QUARTER_LABELS,
    check_figure_path,
    cvp_quarters,
    plot_cvp,
    pyplot,
    save,
)


def result_overview(results: Any, path: str | Path, title: str = "") -> Path:
    """Write :func:`damperlab.plotting.result_overview` to *path* (the old form)."""
    return save(plotting.result_overview(results, title=title), path)


def internal_states(results: Any, path: str | Path, title: str = "") -> Path:
    """Write :func:`damperlab.plotting.internal_states` to *path* (the old form)."""
    return save(plotting.internal_states(results, title=title), path)
