"""Former home of damperlab's figures; they live in :mod:`damperlab.plotting` now. These names are kept for
code written against the old module (plot functions now return the Figure: write it with ``save``)."""
from .plotting import (  # noqa: F401
    QUARTER_COLOURS,
    QUARTER_LABELS,
    check_figure_path,
    cvp_quarters,
    internal_states,
    plot_cvp,
    pyplot,
    result_overview,
    save,
)
