"""Per-cycle figures against temperature: peak forces and energy per cycle (6.20) as the damper warms.

The cycle table of :class:`damperlab.rig.averaging.CycleTable` holds, for each
complete cycle, the mean housing temperature, the compression and rebound
peak forces and the energy dissipated; these are written by ``--cycles-out``
and drawn here. The hotter oil is thinner and the gas charge's pressure rises
with its temperature, so a warming damper's forces drift; the figure shows by
how much per degree.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..figures import save

CYCLE_COLUMNS = ["cycle", "temperature_C", "F_comp_peak_N", "F_reb_peak_N", "energy_J", "start_s", "period_s",
                 "averaged"]


def cycle_rows(label: str, table, convention: str = "thesis", settings: dict | None = None) -> list[dict]:
    rows = table.rows(convention)
    for r in rows:
        r["input"] = label
        r.update(settings or {})
    return rows


def slope(temp: np.ndarray, y: np.ndarray) -> float | None:
    """Least-squares slope dy/dT [unit per degC]; None when the temperature does not vary."""
    ok = np.isfinite(temp) & np.isfinite(y)
    if ok.sum() < 3 or not np.ptp(temp[ok]) > 0:
        return None
    return float(np.polyfit(temp[ok], y[ok], 1)[0])


def plot_force_temperature(tables: Sequence[tuple[str, Any]], path: str | Path, *, convention: str = "thesis",
                           title: str = "") -> Path:
    """Peak forces (compression, rebound) and energy per cycle against the cycle's mean temperature."""
    from ..figures import pyplot
    plt = pyplot()

    sign = -1.0 if convention == "dyno" else 1.0
    fig, (ar, ac, ae) = plt.subplots(1, 3, figsize=(15, 4.6), layout="constrained")
    markers = "osD^v<>"
    for i, (label, tab) in enumerate(tables):
        T = tab.temperature_C
        used = tab.used
        mk = markers[i % len(markers)]
        tag = f", {label}" if len(tables) > 1 else ""
        for ax, y, colour, name in ((ar, sign * tab.F_reb_peak, "tab:red", "rebound peak"),
                                    (ac, sign * tab.F_comp_peak, "tab:blue", "compression peak"),
                                    (ae, tab.energy, "tab:green", "energy per cycle (6.20)")):
            ax.plot(T[used], y[used], mk, ms=4, color=colour, alpha=0.85, label=name + tag)
            if (~used).any():
                ax.plot(T[~used], y[~used], mk, ms=5, mfc="none", color="0.5",
                        label="left out (start-up)" if i == 0 else None)
            k = slope(T[used], y[used])
            if k is not None:
                fit = np.polyfit(T[used], y[used], 1)
                tt = np.array([np.nanmin(T[used]), np.nanmax(T[used])])
                unit = "J" if ax is ae else "N"
                ax.plot(tt, np.polyval(fit, tt), "-", color=colour, lw=0.8,
                        label=f"fit: {k:+.3g} {unit}/°C" + tag)
    force_axis = "(compression > 0)" if convention == "dyno" else "(compression < 0)"
    for ax, what in ((ar, f"rebound peak force [N] {force_axis}"), (ac, f"compression peak force [N] {force_axis}"),
                     (ae, "energy dissipated per cycle [J]")):
        ax.set_xlabel("mean temperature of the cycle [°C]")
        ax.set_ylabel(what)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    ar.set_title("rebound peak per cycle")
    ac.set_title("compression peak per cycle")
    ae.set_title("energy per cycle")
    if title:
        fig.suptitle(title)
    return save(fig, path)
