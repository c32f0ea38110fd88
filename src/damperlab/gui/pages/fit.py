"""The Fit page (``/fit``): the two-stage fit of Section 5.2 on a campaign (the lab store's runs or uploaded
files), the stage-1 and stage-2 correlations (cf. Figs. 5.3 and 5.4) and the held-out E_NRMS.
"""
from __future__ import annotations

from pathlib import Path

from ...errors import DamperlabError
from ...fit import fit_campaign, load_campaign
from ...fit.correlations import CORRELATIONS
from ...fit.pipeline import check_fittable
from ...fit.synth import standard_design, write_campaign
from ...params import list_dampers
from ...plotting import plot_correlation
from .. import figs
from ..jobs import Job, TqdmLike
from ..layout import frame, job_panel, section_card, start_job
from ..sets import damper_choices, load_choice


def fit_start_choice(wb) -> str:
    """The fit page's first set: the workbench's damper where `fit` can fit it, else a set on the thesis' law
    (its ``-thesis`` twin where one is bundled): fit refuses a valve law that ignores the constants it fits."""
    try:
        check_fittable(load_choice(wb, wb.damper_name))
        return wb.damper_name
    except DamperlabError:
        twin = f"{wb.damper_name}-thesis"
        return twin if twin in list_dampers() else "tfx-baseline-thesis"


def fit_page(wb) -> None:
    from nicegui import ui

    frame(wb, "fit")
    holder: dict = {}
    with section_card("Two-stage fit (Section 5.2) on a campaign"):
        ui.label("A campaign: the runs of the lab store (exported into the working folder), or uploaded dyno "
                 "files in the working folder's uploads; stage 1 fits every run, stage 2 the correlations.") \
            .classes("text-caption")
        with ui.row().classes("items-end"):
            source = ui.select({"uploads": "uploaded files (working folder)", "store": "lab store runs"},
                               value="uploads", label="campaign").classes("w-72").props('data-testid="fit-source"')
            damper = ui.select(damper_choices(wb), value=fit_start_choice(wb), label="start from set").classes("w-72")
            sub = ui.input("campaign folder in uploads", value="campaign").props('data-testid="fit-folder"')
            synth = ui.button("Write a synthetic campaign into uploads", color="grey") \
                .props('data-testid="fit-synth" no-caps')
        err = ui.label().classes("text-negative").props('data-testid="fit-error"')
        go = ui.button("Fit").props('data-testid="fit-run" no-caps')
    summary = ui.label().props('data-testid="fit-summary"')
    figs_row = ui.row().classes("w-full")

    def campaign_folder() -> Path:
        if source.value == "store":
            folder = wb.work.path("exports", "campaign")
            folder.mkdir(exist_ok=True)
            for r in wb.store.list_runs():
                if r["status"] == "complete" and r["n_samples"] >= 8:
                    wb.store.export(r["run_id"], folder / f"{r['run_id']}.csv")
            return folder
        return wb.work.path("uploads", sub.value or "campaign")

    def work(job: Job):
        folder = campaign_folder()
        job.progress(0.02, f"reading the campaign in {folder.name}")
        camp = load_campaign(folder)
        params = load_choice(wb, damper.value)
        n = len(camp.by_role("valve")) + len(camp.by_role("bleed")) + len(camp.by_role("validation"))
        return fit_campaign(camp, params, progress=TqdmLike(job, n)), camp

    def done(res) -> None:
        fit, camp = res
        c = fit.correlations
        val = ", ".join(f"{v.run} {100 * v.e_nrms:.2f} %" for v in fit.validation[:6])
        summary.text = (f"{fit.verdict.line() if fit.verdict else ''}; campaign {camp.name}: R^2 valve {c['v_c'].r2:.4f} (compression) / {c['v_r'].r2:.4f} "
                        f"(rebound), bleed {c['b_c'].r2:.4f} / {c['b_r'].r2:.4f}; held-out E_NRMS: {val or 'none'}")
        figs_row.clear()
        p = figs.save(plot_correlation([(c["v_c"], "compression"), (c["v_r"], "rebound")],
                                       title="valve flow-resistance coefficients, stage 1 (cf. Fig. 5.3)",
                                       equations=CORRELATIONS),
                      wb.work.path("figures", "fit-valve.png"))
        groups = [f.n_c for f in fit.stage2]
        q = figs.save(plot_correlation([(c["b_c"], "compression")], group=groups,
                                       title="bleed flow-resistance coefficients, compression (cf. Fig. 5.4)",
                                       equations=CORRELATIONS),
                      wb.work.path("figures", "fit-bleed.png"))
        with figs_row:
            for f in (p, q):
                ui.image(figs.data_url(f)).classes("w-5/12").props('data-testid="fit-figure"')

    def synth_campaign() -> None:
        try:
            target = wb.work.path("uploads", "campaign")
            write_campaign(load_choice(wb, damper.value), target, standard_design(quick=True))
            err.text = f"a synthetic campaign (quick design) was written into {target.relative_to(wb.work.root)}"
        except DamperlabError as exc:
            err.text = str(exc)
    synth.on_click(synth_campaign)
    go.on_click(lambda: start_job(holder, "fit", work))
    job_panel(ui, holder, "fit", done)


__all__ = ["fit_page", "fit_start_choice"]
