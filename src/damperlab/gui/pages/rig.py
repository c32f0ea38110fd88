"""The rig page (``/`` and ``/rig``): the rig GUI of Fig. 3.4, panels 1-7: the connection to the target PC, the
damper's dimensions, the live LVDT and load-cell signals, the motion with its preview and limit check
(Fig. 3.3), and the procedure of Section 3.3 step by step (:mod:`damperlab.gui.rigctl`).
"""
from __future__ import annotations

from typing import Any

from ...plotting import plot_limits
from ...rig.interface import RigLimits
from .. import figs
from ..layout import frame, section_card
from ..rigctl import STEPS
from ..workbench import Workbench

#: the smallest ranges of the live chart's axes: position [mm], force [N]
LIVE_FLOORS = (2.0, 50.0)


def rig_page(wb: Workbench) -> None:
    from nicegui import ui

    rc = wb.rig
    frame(wb, "rig")
    buttons: dict[str, tuple[Any, Any]] = {}

    def step_button(step: str, label: str, **kw: Any) -> None:
        with ui.column().classes("gap-0"):
            b = ui.button(label, on_click=lambda s=step: rc.step(s), **kw).props(f'data-testid="step-{step}" no-caps')
            why = ui.label().classes("text-caption text-grey-7").props(f'data-testid="why-{step}"') \
                .style("max-width: 11rem; line-height: 1.1")
        buttons[step] = (b, why)

    with ui.row().classes("w-full no-wrap items-start"):
        with ui.column().classes("w-1/3"):
            with section_card("1 · Target PC (connection)"):
                ui.label("target: damperlab virtual rig (PI + feed-forward ram, Table 3.1 limits)") \
                    .classes("text-caption")
                conn = ui.label().props('data-testid="conn-status"')
                with ui.row():
                    ui.button("Connect to Target PC", on_click=rc.connect).props('data-testid="connect" no-caps')
                    ui.button("Disconnect", on_click=rc.disconnect, color="grey").props('data-testid="disconnect" no-caps')
                ui.label(f"specimen: damper model {rc.params.name}").classes("text-caption") \
                    .props('data-testid="specimen"')
            with section_card("2 · Damper dimensions"):
                L_ext = (getattr(rc.params, "L_ext", None) or 0.410) * 1e3
                with ui.row():
                    lmax = ui.number("L_max [mm]", value=round(L_ext, 3), format="%.1f").props('data-testid="lmax"')
                    lmin = ui.number("L_min [mm]", value=round(L_ext - rc.params.x_max * 1e3, 3), format="%.1f") \
                        .props('data-testid="lmin"')
                    margin = ui.number("margin [mm]", value=2.0, format="%.1f").props('data-testid="margin"')
                stroke = ui.label().props('data-testid="stroke"')
                ui.button("Set", on_click=lambda: rc.set_dimensions(lmax.value, lmin.value, margin.value)) \
                    .props('data-testid="set-dims" no-caps')
                limits = ui.label().classes("text-caption").props('data-testid="ram-limits"')
            with section_card("5-7 · Procedure (Section 3.3)"):
                prompt = ui.label().classes("text-weight-medium text-primary").props('data-testid="prompt"')
                with ui.grid(columns=3).classes("items-start gap-2"):
                    for step, label in STEPS[:7]:
                        step_button(step, label)
                ui.label("Two-hand control: hold both buttons to move the upper clamp").classes("text-caption")
                with ui.row().classes("items-center"):
                    clamp = ui.toggle({10e-3: "raise 10 mm", 1e-3: "raise 1 mm", -1e-3: "lower 1 mm",
                                       -0.5e-3: "lower 0.5 mm"}, value=-1e-3).props('data-testid="clamp-step" no-caps')
                    clamp.bind_value(rc, "clamp_step")
                    for hand in ("left", "right"):
                        hb = ui.button(f"hold: {hand} hand", color="orange").props(f'data-testid="hand-{hand}" no-caps')
                        hb.on("pointerdown", lambda _e, h=hand: rc.press(h, True))
                        hb.on("pointerup", lambda _e, h=hand: rc.press(h, False))
                        hb.on("pointerleave", lambda _e, h=hand: rc.press(h, False))
                preload = ui.label().classes("text-caption").props('data-testid="preload"')
                with ui.grid(columns=3).classes("items-start gap-2"):
                    for step, label in STEPS[7:9]:
                        step_button(step, label)
                with ui.grid(columns=3).classes("items-start gap-2"):
                    for step, label in STEPS[9:]:
                        step_button(step, label, **({"color": "red"} if step == "stop" else {}))
                note = ui.input("operator note (saved with the run)").classes("w-full")
                note.bind_value(rc, "note")
        with ui.column().classes("w-2/3"):
            with section_card("3 · Live signals: LVDT position and load cell"):
                readout = ui.label().props('data-testid="readout"').classes("text-mono")
                chart = ui.echart({
                    "animation": False, "legend": {"data": ["position [mm]", "force [N]"], "top": 0},
                    "grid": {"left": 60, "right": 70, "top": 40, "bottom": 45},
                    "xAxis": {"type": "value", "name": "time into the run [s]", "nameLocation": "middle",
                              "nameGap": 28, "scale": True},
                    "yAxis": [{"type": "value", "name": "position [mm]", "scale": True},
                              {"type": "value", "name": "force [N]", "scale": True}],
                    "series": [{"name": "position [mm]", "type": "line", "showSymbol": False, "data": []},
                               {"name": "force [N]", "type": "line", "showSymbol": False, "yAxisIndex": 1,
                                "data": []}]}).classes("w-full h-56").props('data-testid="live-chart"')
                samples = ui.label().classes("text-caption").props('data-testid="samples"')
            with section_card("4 · Motion: type, amplitude, frequency; preview and limit check"):
                with ui.row():
                    kind = ui.select({"sine": "sine", "triangle": "smoothed triangle"}, value="sine",
                                     label="type").props('data-testid="motion-type"')
                    amp = ui.number("amplitude [mm]", value=20.0, format="%.2f").props('data-testid="amplitude"')
                    freq = ui.number("frequency [Hz]", value=2.0, format="%.3f").props('data-testid="frequency"')
                    period = ui.label().classes("self-center")
                    cycles = ui.number("cycles", value=6, format="%g").props('data-testid="cycles"')
                checks = ui.label().classes("text-caption").props('data-testid="checks"')
                refusal = ui.label().classes("text-negative text-weight-medium").props('data-testid="limit-refusal"')

                def preview_and_figures(args: tuple) -> tuple[Any, str, str] | None:
                    pv = rc.set_trajectory(*args)        # the model's predicted force: seconds, off the event loop
                    if pv is None:
                        return None
                    p = wb.work.path("figures", "rig-preview.png")
                    figs.save(pv.plot(), p)
                    f3 = wb.work.path("figures", "rig-fig33.png")
                    figs.save(plot_limits(None, rc.proc.dims, getattr(rc.rig, "limits", None) or RigLimits()), f3)
                    return pv, figs.data_url(p), figs.data_url(f3)

                async def check() -> None:
                    from nicegui import run
                    checks.text, refusal.text = "checking the trajectory against every limit ...", ""
                    out = await run.io_bound(preview_and_figures, (kind.value, amp.value or 0, freq.value or 0,
                                                                   cycles.value or 0))
                    if out is None:
                        refusal.text = rc.message
                        checks.text = ""
                        return
                    pv, prev_url, lim_url = out
                    checks.text = "limit check passed: " + "; ".join(
                        f"{n} {p:.3g} of {a:.3g} {u}" for n, p, a, u in pv.checks)
                    prev.set_source(prev_url)
                    lim_fig.set_source(lim_url)
                ui.button("Check trajectory (preview)", on_click=check).props('data-testid="check-trajectory" no-caps')
                with ui.row().classes("w-full no-wrap"):
                    prev = ui.image().classes("w-1/2").props('data-testid="preview-figure"')
                    lim_fig = ui.image().classes("w-1/2").props('data-testid="fig33"')

    def refresh() -> None:
        snap = rc.snapshot()
        st = snap["status"]
        conn.text = ("connected" if st["connected"] else "not connected") + \
            f" · aggregate {'on' if st['aggregate_on'] else 'off'} · bypass {'on' if st['bypass_on'] else 'off'}" + \
            (" · EMERGENCY STOP" if st["emergency_stop"] else "")
        try:
            s = (float(lmax.value) - float(lmin.value))
            stroke.text = f"permissible stroke S = L_max - L_min = {s:.1f} mm"
        except (TypeError, ValueError):
            stroke.text = "enter L_max and L_min in mm"
        d = snap["dims"]
        limits.text = (f"ram range set: {st['range_low'] * 1e3:.1f}..{st['range_high'] * 1e3:.1f} mm"
                       if st["limits_set"] else "no ram limits set")
        if d:
            limits.text += f" · damper x {d['margin_m'] * 1e3:.1f}..{(d['stroke_m'] - d['margin_m']) * 1e3:.1f} mm"
        prompt.text = f"the host asks: {snap['prompt']}" if snap["prompt"] else ""
        preload.text = (f"damper mounted, preload {snap['clamp_lowering_mm']:.2f} mm (about 3 mm, step 6.4)"
                        if snap["mounted"] else "no damper mounted in the clamps")
        for step, (b, why) in buttons.items():
            reason = rc.refusal(step)
            b.set_enabled(reason is None)
            why.text = "" if reason is None else reason.split("; the host asks")[0]
        readout.text = f"ram {st['ram_position'] * 1e3:8.2f} mm · force {st['force']:8.1f} N · rig clock {st['time']:.2f} s"
        t, r, F = rc.live_series()
        chart.options["series"][0]["data"] = [[float(a), float(b)] for a, b in zip(t, r, strict=True)]
        chart.options["series"][1]["data"] = [[float(a), float(b)] for a, b in zip(t, F, strict=True)]
        # the axes span the signals with a minimum range (LIVE_FLOORS), so that the noise at rest is not drawn as
        # a full-height wave: 2 mm is 100 times the LVDT's 20 um rms, 50 N holds the load cell's 8 N rms within
        # +-3 sigma (damperlab.measurements.synthetic's noise defaults, which the virtual rig uses)
        for axis, values, floor in ((chart.options["yAxis"][0], r, LIVE_FLOORS[0]),
                                    (chart.options["yAxis"][1], F, LIVE_FLOORS[1])):
            if len(values):
                axis["min"], axis["max"] = figs.rounded_out(*figs.spanned(float(min(values)), float(max(values)),
                                                                          floor, rel=0.0))
        chart.update()
        samples.text = f"{rc.run_samples} samples streamed in the last run"
        try:
            period.text = f"period {1.0 / float(freq.value):.3f} s"
        except (TypeError, ValueError, ZeroDivisionError):
            period.text = ""
    refresh()
    ui.timer(0.25, refresh)


__all__ = ["rig_page", "LIVE_FLOORS"]
