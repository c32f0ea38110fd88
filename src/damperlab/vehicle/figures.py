"""The figures of rides, computed here and drawn by :mod:`damperlab.plotting.vehicle`: the set of PNGs that
``damperlab ride`` / ``ride-compare`` and the report show (Figs. 6.7-6.11 analogues).

The weighting gains (:mod:`.comfort`), the road PSDs and class levels (:mod:`.roads`) are computed here and
handed to the plot functions as arrays; every figure is written through :func:`damperlab.plotting.save`.
"""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import Convention, choose
from ..plotting import save, settings_line
from ..plotting.vehicle import (
    figure_folder,
    plot_bump_comparison,
    plot_lut_vs_linear,
    plot_psd_comparison,
    plot_ride,
    plot_road_psd,
    plot_weighting,
)
from .comfort import ISO_TABLE_HZ, ISO_TABLE_WK, gain
from .roads import ISO8608_GD_N0, class_level, road_psd


def weighting_figure(fig: Any = None) -> Any:
    """Gain of the exact ISO 2631-1 Wk and of Zuo's fit (6.22), with the standard's table (Fig. 6.9), 0.1-100 Hz.

    Parameters
    ----------
    fig : Figure, optional
        Figure to draw into (None: a new one).
    """
    f = np.geomspace(0.1, 100, 400)
    return plot_weighting(f, gain(f, "wk"), gain(f, "zuo"), (ISO_TABLE_HZ, ISO_TABLE_WK), fig)


def road_psd_figure(profiles: Mapping[str, Any], ax: Any = None) -> Any:
    """Displacement PSDs of generated roads against their ISO 8608 class levels A-H (Fig. 6.7).

    Parameters
    ----------
    profiles : mapping of str to RoadProfile
        A class letter -> a generated road of that class (:class:`damperlab.vehicle.roads.RoadProfile`,
        heights [m]).
    ax : Axes, optional
        Axes to draw on (None: a new figure).
    """
    n = np.geomspace(0.01, 10, 100)
    levels = {cls: (n, class_level(cls, n)) for cls in ISO8608_GD_N0}
    psds = {cls: (*road_psd(prof), prof.length) for cls, prof in profiles.items()}
    return plot_road_psd(levels, psds, ax)


def ride_figures(res: Any, outdir: str | Path, *, convention: Convention = Convention.THESIS) -> list[Path]:
    """Write ``ride_time.png`` (:func:`damperlab.plotting.vehicle.plot_ride`) and ``ride_psd.png`` (Fig. 6.10
    style) into *outdir*.

    Parameters
    ----------
    res : RideResult
        A ride.
    outdir : str or pathlib.Path
        The folder to write into (made when missing).
    convention : Convention or {"thesis", "dyno"}
        Sign of the damper force.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    convention = choose(Convention, convention, "--convention")
    outdir = figure_folder(outdir)
    p1 = save(plot_ride(res, convention=convention), outdir / "ride_time.png", tight=False)
    p2 = save(plot_psd_comparison({res.damper_model: res}, title=f"{res.road_name}, {res.speed * 3.6:.0f} km/h"),
              outdir / "ride_psd.png", tight=False)
    return [p1, p2]


def comparison_figures(comp: Any, bumps: Mapping[str, Any], outdir: Path, *,
                       convention: Convention = Convention.THESIS) -> list[Path]:
    """Fig. 6.8-6.11 analogues of a :class:`damperlab.vehicle.compare.Comparison` and its bump rides; forces in
    *convention* (thesis or dyno).

    Parameters
    ----------
    comp : damperlab.vehicle.compare.Comparison
        The comparison of the three damper models.
    bumps : mapping of str to RideResult
        The bump rides per damper model (:func:`damperlab.vehicle.compare.bump_rides`).
    outdir : pathlib.Path
        The folder to write into (made when missing).
    convention : Convention or {"thesis", "dyno"}
        Sign of the forces.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    convention = choose(Convention, convention, "--convention")
    outdir = figure_folder(outdir)
    physical = comp.dampers.get("physical")
    damper = f"; {settings_line(physical.params)}" if physical is not None and hasattr(physical, "params") else ""
    files = [save(plot_lut_vs_linear(comp.dampers["lut"], comp.d_s, convention=convention),
                  outdir / "ride_lut.png", tight=False),
             save(weighting_figure(), outdir / "ride_weighting.png", tight=False)]
    for case in comp.cases:
        files.append(save(plot_psd_comparison({m: rs[0] for m, rs in case.rides.items()},
                                              title=f"class {case.road_class}, {case.speed_kmh:g} km/h{damper}"),
                          outdir / f"ride_psd_{case.road_class}.png", tight=False))
    first = next(iter(bumps.values()))
    files.append(save(plot_bump_comparison(bumps, title=f"{first.road_name} at {first.speed * 3.6:g} km/h{damper}",
                                           convention=convention), outdir / "ride_bump.png", tight=False))
    return files


__all__ = ["weighting_figure", "road_psd_figure", "ride_figures", "comparison_figures"]
