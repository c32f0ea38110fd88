"""The Runs page (``/runs``): the lab store's runs, filtered by damper, settings and dates, exported as CSV into
the working folder with a JSON listing.
"""
from __future__ import annotations

import json
from typing import Any

from ..layout import frame, section_card
from ..workbench import Workbench


def filter_runs(runs: list[dict[str, Any]], damper: str | None, settings: str, date_from: str | None,
                date_to: str | None) -> list[dict[str, Any]]:
    """The runs of the store that match the damper, a settings text (n_c value or note/trajectory words)
    and a date range (ISO dates, inclusive)."""
    out = []
    for r in runs:
        if damper and r["damper"] != damper:
            continue
        if settings:
            hay = f"n_c={r['n_c']} {r['trajectory']} {r['operator_note']} {r['status']}".lower()
            if not all(w in hay for w in settings.lower().split()):
                continue
        day = str(r["started_utc"])[:10]
        if date_from and day < date_from:
            continue
        if date_to and day > date_to:
            continue
        out.append(r)
    return out


def runs_page(wb: Workbench) -> None:
    from nicegui import ui
    frame(wb, "runs")
    cols = [{"name": k, "label": k, "field": k, "sortable": True} for k in
            ("run_id", "started_utc", "damper", "n_c", "trajectory", "status", "n_samples", "operator_note")]
    with section_card("Runs in the lab store " + wb.store_path):
        with ui.row().classes("items-end"):
            damper = ui.select([""], value="", label="damper").classes("w-48").props('data-testid="filter-damper"')
            settings = ui.input("settings (e.g. n_c=20, sine 2 Hz)").props('data-testid="filter-settings"')
            d_from = ui.input("from date (YYYY-MM-DD)").props('data-testid="filter-from"')
            d_to = ui.input("to date (YYYY-MM-DD)").props('data-testid="filter-to"')
        table = ui.table(columns=cols, rows=[], row_key="run_id", selection="multiple", pagination=15) \
            .classes("w-full").props('data-testid="runs-table"')
        count = ui.label().props('data-testid="runs-count"')
        out = ui.label().props('data-testid="export-result"')
        links = ui.row()

        def refresh() -> None:
            runs = wb.store.list_runs()
            names = sorted({r["damper"] for r in runs})
            damper.options = ["", *names]
            damper.update()
            rows = filter_runs(runs, damper.value or None, settings.value or "", d_from.value or None,
                               d_to.value or None)
            table.rows = [{k: r[k] for k in ("run_id", "started_utc", "damper", "n_c", "trajectory", "status",
                                               "n_samples", "operator_note")} for r in reversed(rows)]
            table.update()
            count.text = f"{len(rows)} of {len(runs)} runs"

        def export() -> None:
            chosen = table.selected or table.rows
            if not chosen:
                out.text = "no runs to export"
                return
            written = []
            for r in chosen:
                p = wb.work.path("exports", f"{r['run_id']}.csv")
                wb.store.export(r["run_id"], p)
                written.append(p)
            listing = wb.work.path("exports", "runs.json")
            listing.write_text(json.dumps(chosen, indent=1, default=str) + "\n", encoding="utf-8")
            out.text = f"exported {len(written)} run(s) to {wb.work.root / 'exports'}: " + \
                ", ".join(p.name for p in written)
            links.clear()
            with links:
                for p in [*written, listing]:
                    ui.link(p.name, f"/files/exports/{p.name}").props(f'download data-testid="export-link-{p.stem}"')
        for w in (damper, settings, d_from, d_to):
            w.on_value_change(lambda _e: refresh())
        with ui.row():
            ui.button("Refresh", on_click=refresh).props('data-testid="runs-refresh" no-caps')
            ui.button("Export selected (or all shown) as CSV", on_click=export) \
                .props('data-testid="runs-export" no-caps')
        refresh()


__all__ = ["runs_page", "filter_runs"]
