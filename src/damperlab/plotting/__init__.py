"""damperlab's figures, as the thesis draws them: every matplotlib call of damperlab lives here (and in the
report and CLI front ends), none in the numerical modules (physics, measurements, analysis, fit, vehicle, solve, rig,
sweep, design).

Every plot function takes ``ax=None`` (one panel) or ``fig=None`` (several panels), draws onto the caller's
axes or a new figure, and returns the :class:`matplotlib.figure.Figure`; it writes nothing. Write a figure
with :func:`save` (atomic, folders made, one clear error)::

    from damperlab.plotting import save
    save(res.plot(), "run.png")

Forces are drawn in the sign of (4.5) (compression < 0) unless a function is given ``convention="dyno"``, and
every force axis says which. matplotlib is imported on first use, on the Agg backend.
"""
from .core import MICRO_M, axes, check_figure_path, force_label, pyplot, save, settings_line, subplots
from .cycles import (
    QUARTER_COLOURS,
    QUARTER_LABELS,
    cvp_quarters,
    plot_cvp,
    plot_cycles,
    plot_force_temperature,
    plot_pvp,
    plot_pvp_groups,
)
from .design import plot_design
from .fit import plot_correlation
from .rig import (
    draw_comparison,
    plot_averaged_cycles,
    plot_comparisons,
    plot_deviation,
    plot_enrms_vs_frequency,
    plot_limits,
    plot_preview,
    plot_residual,
)
from .shimstack import plot_large_deflection, plot_stack
from .simulation import internal_states, result_overview, thermal_figure

__all__ = ["MICRO_M", "axes", "check_figure_path", "force_label", "pyplot", "save", "settings_line", "subplots",
           "QUARTER_COLOURS", "QUARTER_LABELS", "cvp_quarters", "plot_cvp", "plot_cycles", "plot_force_temperature",
           "plot_pvp", "plot_pvp_groups", "plot_design", "plot_correlation", "draw_comparison",
           "plot_averaged_cycles", "plot_comparisons", "plot_deviation", "plot_enrms_vs_frequency", "plot_limits",
           "plot_preview", "plot_residual", "plot_large_deflection", "plot_stack", "internal_states",
           "result_overview", "thermal_figure"]
