"""The Ride page (``/ride``): the half motorbike of chapter 6 over an ISO 8608 road or a bump with one or more
dampers (``linear:C``, ``lut:SET``, ...): the metrics side by side and the PSD comparison.
"""
from __future__ import annotations

from ...errors import DamperlabError
from ...params.vehicle import DEFAULT_VEHICLE, load_vehicle
from ...plotting.vehicle import plot_psd_comparison
from ...vehicle.dampers import damper_from_spec
from ...vehicle.halfbike import HalfBike
from ...vehicle.ride import ride
from ...vehicle.roads import road_from_name
from .. import figs
from ..jobs import Job
from ..layout import frame, job_panel, section_card, start_job


def ride_page(wb) -> None:
    from nicegui import ui

    frame(wb, "ride")
    holder: dict = {}
    with section_card("Ride (Chapter 6): half motorbike over an ISO 8608 road"):
        with ui.row().classes("items-end"):
            road = ui.select(["A", "B", "C", "D", "E", "bump"], value="B", label="road class") \
                .props('data-testid="ride-road"')
            speed = ui.number("speed [km/h]", value=80, format="%g").props('data-testid="ride-speed"')
            length = ui.number("road length [m]", value=200, format="%g")
            specs = ui.input("dampers (comma separated)", value="linear:4340, lut:tfx-baseline") \
                .classes("w-96").props('data-testid="ride-dampers"')
        ui.label().classes("text-negative").props('data-testid="ride-error"')
        go = ui.button("Ride").props('data-testid="ride-run" no-caps')
    table = ui.table(columns=[{"name": "metric", "label": "metric", "field": "metric"}], rows=[]) \
        .classes("w-full").props('data-testid="ride-table"')
    psd = ui.image().classes("w-2/3").props('data-testid="ride-psd"')

    def work(job: Job):
        items = [s.strip() for s in (specs.value or "").split(",") if s.strip()]
        if not items:
            raise DamperlabError("give at least one damper, e.g. linear:4340 or lut:tfx-baseline")
        bike = HalfBike(load_vehicle(DEFAULT_VEHICLE, {}))
        rd = road_from_name(road.value, length=float(length.value) if road.value != "bump" else None, seed=1)
        out = {}
        for k, s in enumerate(items):
            job.progress(k / len(items), f"riding with {s}")
            out[s] = ride(bike, rd, float(speed.value) / 3.6, damper_from_spec(s), progress=False)
        return out

    def done(results) -> None:
        keys = list(next(iter(results.values())).metrics)
        cols = [{"name": "metric", "label": "metric", "field": "metric"}] + \
            [{"name": f"d{k}", "label": s, "field": f"d{k}"} for k, s in enumerate(results)]
        rows = []
        for key in keys:
            row = {"metric": key}
            for k, res in enumerate(results.values()):
                v = res.metrics[key]
                row[f"d{k}"] = (f"{v:.4g}" if isinstance(v, float) else
                                ", ".join(f"{x:.4g}" for x in v) if isinstance(v, (list, tuple)) else str(v))
            rows.append(row)
        table.columns, table.rows = cols, rows
        table.update()
        p = figs.save(plot_psd_comparison(results, title=f"class {road.value}, {speed.value:g} km/h"),
                      wb.work.path("figures", "ride-psd.png"))
        psd.set_source(figs.data_url(p))
    go.on_click(lambda: start_job(holder, "ride", work))
    job_panel(ui, holder, "ride", done)


__all__ = ["ride_page"]
