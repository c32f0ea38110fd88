"""The workbench's production-test page (``/qa``, issue 26): the batches judged into the lab store (by
``damperlab qa --store`` or ``damperlab rig run --spec``), one chosen: its band plot, the batch table with Cpk,
the parts' verdicts, and a click on a part shows its sheet (points, margins, the part over the bands)."""
from __future__ import annotations

from typing import Any

from ...plotting.qa import plot_bands
from ...qa.judge import BatchResult, plot_data
from ...qa.store import load_batch, stored_batches
from .. import figs
from ..layout import frame, section_card


def stats_rows(result: BatchResult) -> list[dict[str, Any]]:
    """The batch table's rows: direction, v, n, mean, std, lo, hi, Cp, Cpk (formatted).

    Parameters
    ----------
    result : BatchResult
        The batch.
    """
    def f(v: float | None, fmt: str) -> str:
        return "-" if v is None else format(v, fmt)
    return [{"direction": str(t.direction), "v_mps": t.v_mps, "n": c.n, "mean_N": f(c.mean, ".1f"),
             "std_N": f(c.std, ".1f"), "lo_N": f"{t.lo_N:.1f}", "hi_N": f"{t.hi_N:.1f}", "cp": f(c.cp, ".2f"),
             "cpk": f(c.cpk, ".2f")} for t, c in result.stats]


def part_rows(result: BatchResult) -> list[dict[str, Any]]:
    """The parts table's rows: serial, verdict, failing points.

    Parameters
    ----------
    result : BatchResult
        The batch.
    """
    return [{"serial": p.serial, "verdict": "PASS" if p.passed else "FAIL",
             "failing": ", ".join(f"{q.target.direction} {q.target.v_mps:g} m/s ({q.margin:+.0f} N)"
                                  for q in p.failed) or "-"} for p in result.parts]


def sheet_rows(result: BatchResult, serial: str) -> list[dict[str, Any]]:
    """One part's sheet: direction, v, F, band, lo, hi, margin, verdict per point.

    Parameters
    ----------
    result : BatchResult
        The batch.
    serial : str
        The part.
    """
    (part,) = [p for p in result.parts if p.serial == serial]
    return [{"direction": str(q.target.direction), "v_mps": q.target.v_mps, "F_N": f"{q.F_N:.1f}",
             "band": q.target.band_text(), "lo_N": f"{q.target.lo_N:.1f}", "hi_N": f"{q.target.hi_N:.1f}",
             "margin_N": f"{q.margin:+.1f}", "verdict": "PASS" if q.passed else "FAIL"} for q in part.points]


def _columns(keys: tuple[str, ...]) -> list[dict[str, Any]]:
    return [{"name": k, "label": k, "field": k, "sortable": True} for k in keys]


def qa_page(wb) -> None:
    """The page (see the module docstring).

    Parameters
    ----------
    wb : Workbench
        The workbench (its lab store and working folder).
    """
    from nicegui import ui
    frame(wb, "production test")
    held: dict[str, Any] = {}
    with section_card("Production-test batches in the lab store " + wb.store_path):
        choose = ui.select({}, label="batch").classes("w-96").props('data-testid="qa-batch"')
        summary = ui.label().classes("text-h6").props('data-testid="qa-summary"')
    bands_img = ui.image().classes("w-full").props('data-testid="qa-bands"')
    stats = ui.table(columns=_columns(("direction", "v_mps", "n", "mean_N", "std_N", "lo_N", "hi_N", "cp", "cpk")),
                     rows=[]).classes("w-full").props('data-testid="qa-stats"')
    parts = ui.table(columns=_columns(("serial", "verdict", "failing")), rows=[], row_key="serial",
                     pagination=20).classes("w-full").props('data-testid="qa-parts"')
    with section_card("Part sheet (click a part)"):
        title = ui.label().classes("text-subtitle1").props('data-testid="qa-part-title"')
        sheet = ui.table(columns=_columns(("direction", "v_mps", "F_N", "band", "lo_N", "hi_N", "margin_N",
                                           "verdict")), rows=[]).classes("w-full").props('data-testid="qa-sheet"')
        part_img = ui.image().classes("w-full").props('data-testid="qa-part-plot"')

    def show_batch(batch_id: str | None) -> None:
        if not batch_id:
            return
        result = load_batch(wb.store_path, batch_id)
        held["result"] = result
        b, pts = plot_data(result)
        path = figs.save(plot_bands(b, pts, title=f"{result.spec.name}: {len(result.parts)} parts"),
                         wb.work.path("figures", f"qa_{batch_id}.png"))
        bands_img.set_source(figs.data_url(path))
        y = result.yield_
        summary.text = (f"{sum(p.passed for p in result.parts)} of {len(result.parts)} parts pass"
                        + ("" if y is None else f" (yield {y:.1%})") + f"; spec hash {result.spec.hash[:12]}")
        stats.rows = stats_rows(result)
        stats.update()
        parts.rows = part_rows(result)
        parts.update()

    def show_part(serial: str) -> None:
        result = held.get("result")
        if result is None:
            return
        b, pts = plot_data(result)
        title.text = f"part {serial}"
        sheet.rows = sheet_rows(result, serial)
        sheet.update()
        path = figs.save(plot_bands(b, [p for p in pts if p[0] == serial], title=f"part {serial}", highlight=serial),
                         wb.work.path("figures", f"qa_part_{serial}.png"))
        part_img.set_source(figs.data_url(path))

    batches = stored_batches(wb.store_path)
    choose.options = {b["batch_id"]: f"{b['judged_utc'][:16]} {b['spec_name']}: {b['n_passed']}/{b['n_parts']} pass"
                      for b in reversed(batches)}
    choose.update()
    choose.on_value_change(lambda e: show_batch(e.value))
    parts.on("rowClick", lambda e: show_part(e.args[1]["serial"]))
    if batches:
        choose.value = batches[-1]["batch_id"]


__all__ = ["qa_page", "stats_rows", "part_rows", "sheet_rows"]
