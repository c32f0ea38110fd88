"""What the workbench's pages share: the frame of every page (navigation, emergency stop, status bar), the
section cards, and the job panel that shows a page's long work (progress, text, Cancel).

NiceGUI is imported inside the functions, when a page is built.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..errors import DamperlabError
from .jobs import Job
from .workbench import Workbench

#: the navigation of every page's header: (path, name)
PAGES = (("/rig", "Rig"), ("/runs", "Runs"), ("/damper", "Damper"), ("/simulate", "Simulate"),
         ("/measurements", "Measurements"), ("/fit", "Fit"), ("/ride", "Ride"), ("/sweep", "Sweep & design"),
         ("/qa", "Production test"))


def job_panel(ui, holder: dict, name: str, on_done: Callable[[Any], None]):
    """Progress bar, text and Cancel for the job in holder['job']; calls on_done(result) once."""
    with ui.row().classes("items-center w-full"):
        bar = ui.linear_progress(value=0, show_value=False).classes("w-64").props(f'data-testid="{name}-progress"')
        text = ui.label().props(f'data-testid="{name}-job"')
        cancel = ui.button("Cancel", color="grey", on_click=lambda: holder.get("job") and holder["job"].cancel()) \
            .props(f'data-testid="{name}-cancel" no-caps')

    def poll() -> None:
        job: Job | None = holder.get("job")
        if job is None:
            cancel.set_enabled(False)
            return
        bar.value = job.fraction
        text.text = f"{job.name}: {job.text} ({job.elapsed:.1f} s)"
        cancel.set_enabled(job.running)
        if not job.running and not holder.get("shown"):
            holder["shown"] = True
            if job.state == "done":
                try:
                    on_done(job.result)
                except DamperlabError as exc:
                    text.text = f"{job.name}: {exc}"
            elif job.state == "failed":
                text.classes("text-negative")
    ui.timer(0.3, poll)


def start_job(holder: dict, name: str, fn: Callable[[Job], Any]) -> None:
    job = holder.get("job")
    if job is not None and job.running:
        return
    holder["job"], holder["shown"] = Job(name, fn), False


def section_card(title: str):
    from nicegui import ui
    c = ui.card().classes("w-full")
    with c:
        ui.label(title).classes("text-subtitle1 text-weight-bold")
    return c


def frame(wb: Workbench, title: str) -> None:
    """Header (navigation, emergency stop) and footer (status bar: state and last message) of every page."""
    from nicegui import ui
    ui.page_title(f"damperlab · {title}")
    with ui.header().classes("items-center justify-between bg-blue-grey-9 q-py-xs"):
        with ui.row().classes("items-center gap-1"):
            ui.label("damperlab workbench").classes("text-h6 q-mr-md")
            for path, name in PAGES:
                ui.link(name, path).classes("text-white q-px-sm").props(f'data-testid="nav-{name.split()[0].lower()}"')
        ui.button("EMERGENCY STOP", on_click=lambda: wb.rig.emergency_stop(), color="red") \
            .props('data-testid="estop" icon=report size=lg push').classes("text-weight-bolder")
    with ui.footer().classes("bg-grey-3 text-black q-py-xs"):
        with ui.row().classes("w-full items-center no-wrap"):
            ui.label("state:").classes("text-weight-bold")
            state = ui.label().props('data-testid="status-state"').classes("text-weight-bold text-primary")
            ui.label("·")
            msg = ui.label().props('data-testid="status-message"').classes("ellipsis")

    def refresh() -> None:
        snap = wb.rig.snapshot()
        state.text = snap["state"] + (f" ({snap['busy']})" if snap["busy"] else "")
        msg.text = snap["message"]
        msg.classes(replace="ellipsis " + ("text-negative" if snap["kind"] == "refused" else "text-black"))
    refresh()
    ui.timer(0.3, refresh)


__all__ = ["PAGES", "section_card", "frame", "job_panel", "start_job"]
