"""The Simulate page (``/simulate``): sines or triangles through one or more sets and their overlay settings
(``KEY=V1,V2``), the CVP, F-x, chamber pressures and force against time, optionally the PVP; CSV and PNG to
download.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

from ...analysis import pvp_from_model
from ...errors import DamperlabError
from ...excitation import Sine, Triangle
from ...plotting import plot_cvp, plot_pvp
from ...solve import simulate
from .. import figs
from ..jobs import Job
from ..layout import frame, job_panel, section_card, start_job
from ..sets import damper_choices, load_choice, parse_variants


def simulate_page(wb) -> None:
    from nicegui import ui

    frame(wb, "simulate")
    holder: dict = {}
    with section_card("Simulate: excitation and dampers"):
        with ui.row().classes("items-end"):
            dampers = ui.select(damper_choices(wb), value=[wb.damper_name], multiple=True, label="dampers") \
                .classes("w-96").props('data-testid="sim-dampers"')
            over = ui.input("overlay settings (KEY=V1,V2)", value="n_c=10,30").classes("w-56") \
                .props('data-testid="sim-overlay"')
            kind = ui.select(["sine", "triangle"], value="sine", label="excitation")
            freq = ui.number("frequency [Hz]", value=2.0, format="%.3f")
            amp = ui.number("amplitude [mm]", value=20.0, format="%.2f")
            cycles = ui.number("cycles", value=2, format="%g")
            with_pvp = ui.checkbox("and the PVP (sines at the look-up frequencies, this amplitude)") \
                .props('data-testid="sim-pvp"')
        err = ui.label().classes("text-negative").props('data-testid="sim-error"')
        with ui.row():
            run_b = ui.button("Run").props('data-testid="sim-run" no-caps')
            csv_b = ui.button("Download CSV", color="grey").props('data-testid="sim-csv" no-caps')
            png_b = ui.button("Download PNG", color="grey").props('data-testid="sim-png" no-caps')
    state: dict[str, Any] = {}
    out = ui.image().classes("w-full").props('data-testid="sim-figure"')
    pvp_fig = ui.image().classes("w-1/2").props('data-testid="sim-pvp-figure"')

    pvps: list[Any] = []

    def work(job: Job):
        pvps.clear()
        variants = parse_variants(over.value)
        f, a, n = float(freq.value), float(amp.value) * 1e-3, float(cycles.value)
        exc = Sine(f, a, cycles=n) if kind.value == "sine" else Triangle(2 * math.pi * f * a, a, cycles=n)
        runs: list[Any] = []
        total = len(dampers.value or []) * len(variants)
        for name in dampers.value or []:
            for v in variants:
                job.progress(len(runs) / max(total, 1), f"{name} {v}")
                p = load_choice(wb, name, v)
                label = f"{p.name}" + "".join(f", {k} = {x}" for k, x in v.items())
                res = simulate(p, exc, label=label)
                runs.append(res)
                if with_pvp.value:
                    job.progress((len(runs) - 0.5) / max(total, 1), f"PVP of {label}")
                    pv = pvp_from_model(p, amplitude=a)
                    pvps.append(dataclasses.replace(pv, label=label))
        if not runs:
            raise DamperlabError("choose at least one damper")
        return runs

    def done(runs) -> None:
        if pvps:
            q = figs.save(plot_pvp(list(pvps), title="PVP: force at peak velocity (Fig. 2.4)"),
                          wb.work.path("figures", "simulate-pvp.png"))
            pvp_fig.set_source(figs.data_url(q))
        pvps.clear()
        fig, axes = figs.new(13, 8, 2, 2)
        (ax_cvp, ax_fx), (ax_p, ax_ft) = axes
        for res in runs:
            last = res.last_cycle()
            ax_cvp.plot(last.v, last.F, label=res.label)
            ax_fx.plot(last.x * 1e3, last.F, label=res.label)
            line, = ax_ft.plot(res.t, res.F, lw=0.8, label=res.label)
            for col, ls in (("p_r", "-"), ("p_c", "--")):
                if res.has(col):
                    ax_p.plot(res.t, getattr(res, col) / 1e5, ls, lw=0.8, color=line.get_color(),
                              label=f"{col} {res.label}")
        if len(runs) == 1:
            ax_cvp.clear()
            last = runs[0].last_cycle()
            plot_cvp(ax_cvp, last.x, last.v, last.F, label_prefix="")
        ax_cvp.set_title("CVP: force against velocity (last cycle)")
        ax_cvp.set_xlabel("velocity [m/s]")
        ax_cvp.set_ylabel("force [N] (thesis: < 0 in compression)")
        ax_fx.set_title("F-x (last cycle)")
        ax_fx.set_xlabel("x [mm]")
        ax_fx.set_ylabel("force [N]")
        ax_p.set_title("internal states: chamber pressures")
        ax_p.set_xlabel("t [s]")
        ax_p.set_ylabel("pressure [bar]")
        ax_ft.set_title("force against time")
        ax_ft.set_xlabel("t [s]")
        ax_ft.set_ylabel("force [N]")
        for ax in axes.flat:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.tight_layout()
        p = figs.save(fig, wb.work.path("figures", "simulate.png"))
        state["png"] = p
        csv = wb.work.path("exports", "simulate.csv")
        import pandas as pd
        frames = []
        for res in runs:
            df = pd.DataFrame(res.column_data())
            df.insert(0, "run", res.label)
            frames.append(df)
        pd.concat(frames).to_csv(csv, index=False)
        state["csv"] = csv
        out.set_source(figs.data_url(p))
        err.text = ""

    def run() -> None:
        try:
            parse_variants(over.value)
        except DamperlabError as exc:
            err.text = str(exc)
            return
        start_job(holder, "simulate", work)
    run_b.on_click(run)
    def download(kind: str) -> None:
        if state.get(kind):
            ui.download.file(state[kind])
        else:
            err.text = "run a simulation first"
    csv_b.on_click(lambda: download("csv"))
    png_b.on_click(lambda: download("png"))
    job_panel(ui, holder, "sim", done)


__all__ = ["simulate_page"]
