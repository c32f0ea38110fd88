"""The Measurements page (``/measurements``): dyno files uploaded into the working folder, read with a dyno
profile, processed (residual analysis (3.1), cycle averaging), their CVP and PVP, and the model overlay with
E_NRMS (5.7).
"""
from __future__ import annotations

import numpy as np

from ...analysis import compare_with_model, pvp_from_processed
from ...conventions import Direction
from ...errors import DamperlabError
from ...measurements.channels import ReadOptions
from ...measurements.measurement import load_measurement
from ...measurements.processing import process_measurement
from ...measurements.profiles import list_profiles, load_profile
from ...measurements.sanity import checked
from ...measurements.settings import SettingsLog, params_for_run
from ...plotting import plot_cvp
from .. import figs
from ..jobs import Job
from ..layout import frame, job_panel, section_card, start_job
from ..sets import damper_choices, load_choice


def dyno_files(wb) -> list[str]:
    """The uploaded runs to choose from: every upload but the JSON metadata sidecars (read with their runs)."""
    return [n for n in wb.work.list("uploads") if not n.lower().endswith(".json")]


def measurements_page(wb) -> None:
    from nicegui import events, ui

    frame(wb, "measurements")
    holder: dict = {}
    with section_card("Dyno files"):
        with ui.row().classes("items-end"):
            profile = ui.select(["(none)", *list_profiles()], value="(none)", label="dyno profile") \
                .classes("w-56").props('data-testid="meas-profile"')
            files = ui.select(dyno_files(wb), multiple=True, label="files in the working folder",
                              value=[]).classes("w-96").props('data-testid="meas-files"')
            cutoff = ui.input("force cut-off [Hz] or auto", value="220").classes("w-40") \
                .props('data-testid="meas-cutoff"')
            model = ui.select(damper_choices(wb), value=wb.damper_name, label="model overlay").classes("w-72") \
                .props('data-testid="meas-model"')
        err = ui.label().classes("text-negative").props('data-testid="meas-error"')

        stored: list[str] = []

        async def on_upload(e: events.UploadEventArguments) -> None:
            """Store one uploaded file, then list it and choose it (each file of a multiple upload is its own
            event: the list is read again from the folder every time, so the order of the events is free)."""
            try:
                p = wb.work.save_upload(e.file.name, await e.file.read())
            except DamperlabError as exc:
                err.text = str(exc)
                return
            err.text = f"stored as uploads/{p.name} in the working folder" if p.name != e.file.name else ""
            stored.append(f"uploads/{p.name} ({p.stat().st_size / 1e3:.1f} kB)")
            uploaded.text = "stored: " + ", ".join(stored)
            files.options = dyno_files(wb)
            if not p.name.lower().endswith(".json"):      # a metadata sidecar (RUN.csv.json) goes with its run
                files.value = [*[v for v in (files.value or []) if v != p.name], p.name]
            files.update()
        ui.upload(label="upload dyno files (and their .json sidecars)", multiple=True, auto_upload=True,
                  on_upload=on_upload) \
            .props('data-testid="meas-upload"')
        uploaded = ui.label().classes("text-caption").props('data-testid="meas-uploaded"')

        def relist() -> None:
            """Files that reached the folder otherwise (another tab, the file system) listed when the list opens."""
            names = dyno_files(wb)
            if names != list(files.options):
                files.options = names
                files.value = [v for v in (files.value or []) if v in names]
                files.update()
        files.on("focus", lambda _e: relist())
        with ui.row():
            go = ui.button("Process and compare").props('data-testid="meas-run" no-caps')
    table = ui.table(columns=[{"name": c, "label": c, "field": c} for c in
                              ("file", "samples", "cutoff_hz", "n_avg", "e_rms_N", "e_nrms")], rows=[]) \
        .classes("w-full").props('data-testid="meas-table"')
    enrms = ui.label().classes("text-h6").props('data-testid="meas-enrms"')
    with ui.row().classes("w-full no-wrap"):
        fig_res = ui.image().classes("w-1/2").props('data-testid="meas-residual"')
        fig_cvp = ui.image().classes("w-1/2").props('data-testid="meas-cvp"')
    with ui.row().classes("w-full no-wrap"):
        fig_pvp = ui.image().classes("w-1/2").props('data-testid="meas-pvp"')
        fig_cmp = ui.image().classes("w-1/2").props('data-testid="meas-overlay"')

    def work(job: Job):
        names = list(files.value or [])
        if not names:
            raise DamperlabError("choose or upload at least one dyno file")
        prof = None if profile.value == "(none)" else load_profile(profile.value)
        c_text = (cutoff.value or "auto").strip()
        cut: float | str = "auto" if c_text == "auto" else float(c_text)
        params = load_choice(wb, model.value)
        out = []
        for k, name in enumerate(names):
            job.progress(k / len(names), f"reading {name}")
            path = wb.work.path("uploads", name)
            # as the CLI: a record whose force looks recorded in the other sign convention is refused until a
            # dyno profile states it (never processed with the wrong sign, nor flipped on a guess)
            m = checked(load_measurement(path, ReadOptions(profile=prof)))
            pr = process_measurement(m, cutoff=cut, average=True)
            job.progress((k + 0.5) / len(names), f"model against {name}")
            p_run, _ = params_for_run(params, m, {}, SettingsLog())
            cmp = compare_with_model(m, p_run, cutoff_hz=pr.residual.cutoff_hz)
            out.append((name, pr, cmp, p_run))
        return out

    def done(results) -> None:
        rows = []
        for name, pr, cmp, _p in results:
            rows.append({"file": name, "samples": int(pr.measurement.t.size),
                         "cutoff_hz": f"{pr.residual.cutoff_hz:.0f}", "n_avg": pr.average.n_avg if pr.average else 1,
                         "e_rms_N": f"{cmp.e_rms:.3g}", "e_nrms": f"{100 * cmp.e_nrms:.2f} %"})
        table.rows = rows
        table.update()
        enrms.text = "E_NRMS (5.7): " + ", ".join(f"{r['file']} {r['e_nrms']}" for r in rows)
        name, pr, cmp, p = results[0]
        figs.save(pr.residual.plot(title=f"residual analysis (3.1): {name}"), wb.work.path("figures", "meas-residual.png"))
        fig_res.set_source(figs.data_url(wb.work.path("figures", "meas-residual.png")))
        fig, ax = figs.new(7.5, 4.8)
        for n, prk, _c, _p in results:
            x, v, F = prk.cycle
            if len(results) == 1:
                plot_cvp(ax, x, v, F, label_prefix="measured ")
            else:
                ax.plot(v, F, label=f"{n} (averaged cycle)")
        ax.set_title("CVP of the averaged cycle")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig_cvp.set_source(figs.data_url(figs.save(fig, wb.work.path("figures", "meas-cvp.png"))))
        try:
            pvp = pvp_from_processed([r[1] for r in results])
            fig, ax = figs.new(7.5, 4.8)
            v_top = 0.0
            for d, mk in ((Direction.COMPRESSION, "o-"), (Direction.REBOUND, "s-")):
                vv, FF = pvp.branch(d)
                ax.plot(vv, FF, mk, label=d)
                v_top = max(v_top, float(np.max(np.abs(vv), initial=0.0)))
            if v_top > 0:                           # a PVP is drawn from rest (Fig. 2.4), even one run's point
                ax.set_xlim(0.0, 1.1 * v_top)
            ax.set_xlabel("|v| at peak [m/s]")
            ax.set_ylabel("force [N]")
            ax.set_title("PVP: force at peak velocity (Fig. 2.4)")
            ax.grid(alpha=0.3)
            ax.legend()
            fig.tight_layout()
            fig_pvp.set_source(figs.data_url(figs.save(fig, wb.work.path("figures", "meas-pvp.png"))))
        except DamperlabError as exc:
            err.text = f"PVP: {exc}"
        fig, ax = figs.new(7.5, 4.8)
        cmp.plot(ax, title=f"{name}: model {p.name} against the measurement, E_RMS {cmp.e_rms:.3g} N, "
                           f"E_NRMS {100 * cmp.e_nrms:.2f} %")
        fig.tight_layout()
        fig_cmp.set_source(figs.data_url(figs.save(fig, wb.work.path("figures", "meas-overlay.png"))))

    def run() -> None:
        err.text = ""
        start_job(holder, "measurements", work)
    go.on_click(run)
    job_panel(ui, holder, "meas", done)


__all__ = ["measurements_page", "dyno_files"]
