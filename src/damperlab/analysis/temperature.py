"""Per-cycle figures against temperature: peak forces and energy per cycle (6.20) as the damper warms.

The cycle table of :class:`damperlab.measurements.cycle_table.CycleTable` holds, for each
complete cycle, the mean housing temperature, the compression and rebound
peak forces and the energy dissipated; these are written by ``--cycles-out``
and drawn here. The hotter oil is thinner and the gas charge's pressure rises
with its temperature, so a warming damper's forces drift; the figure shows by
how much per degree.
"""
from __future__ import annotations

import numpy as np

from ..conventions import Convention

CYCLE_COLUMNS = ["cycle", "temperature_C", "F_comp_peak_N", "F_reb_peak_N", "energy_J", "start_s", "period_s",
                 "averaged"]


def cycle_rows(label: str, table, convention: Convention = Convention.THESIS, settings: dict | None = None
               ) -> list[dict]:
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


