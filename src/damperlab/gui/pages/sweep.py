"""The Sweep & design page (``/sweep``): a sweep over one or two keys (a PVP task per variant) with the heat map
of the peak rebound force, and the inverse design against the PVP of a set, run in a worker process.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from ...analysis import pvp_from_model
from ...design import Target, design
from ...extras import require
from ...plotting import plot_design
from ...sweep import Variable, parse_vary, sweep
from ...units import DISPLAY_UNITS
from .. import figs
from ..files import WorkFolder
from ..jobs import Job, run_in_process
from ..layout import frame, job_panel, section_card, start_job
from ..sets import adjuster_defaults, damper_choices, load_choice, parse_variants


def _plain(v: Any) -> Any:
    """A design's value as the page shows it: whole numbers as int, floats to 4 digits, anything else as text."""
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return int(v)
    return float(f"{v:.4g}") if isinstance(v, (float, np.floating)) else str(v)


def sweep_page(wb) -> None:
    from nicegui import ui

    frame(wb, "sweep")
    sweep_holder: dict = {}
    design_holder: dict = {}
    # the starting inputs from the set's first adjuster's range (damperlab.params.adjusters)
    start = adjuster_defaults(wb, wb.damper_name)
    with section_card("Sweep: vary one or two keys, a PVP task per variant; the heat map of the peak force"):
        with ui.row().classes("items-end"):
            damper = ui.select(damper_choices(wb), value=wb.damper_name, label="damper").classes("w-72")
            vary1 = ui.input("vary 1", value=start["vary"]).props('data-testid="sweep-vary1"')
            vary2 = ui.input("vary 2 (optional)", value="p_gas0=8 bar,12 bar,16 bar").props('data-testid="sweep-vary2"')
        go = ui.button("Run sweep").props('data-testid="sweep-run" no-caps')
    heat = ui.image().classes("w-2/3").props('data-testid="sweep-heatmap"')
    with section_card("Inverse design against a target PVP"):
        with ui.row().classes("items-end"):
            target = ui.select(damper_choices(wb), value=wb.damper_name, label="target: the PVP of set") \
                .classes("w-72")
            tset = ui.input("target settings (KEY=VALUE)", value=start["target"]) \
                .props('data-testid="design-target-set"')
            dvary = ui.input("vary", value=start["design"]).props('data-testid="design-vary"')
            ui.label("(a small search: 4 generations of 4 per variable)").classes("text-caption")
        go_d = ui.button("Run design").props('data-testid="design-run" no-caps')
    design_text = ui.label().props('data-testid="design-result"')
    overlay = ui.image().classes("w-2/3").props('data-testid="design-overlay"')

    def new_damper(e) -> None:
        """Another set: the inputs still at the last set's starting values follow the new set's adjuster."""
        new = adjuster_defaults(wb, e.value)
        for box, field in ((vary1, "vary"), (tset, "target"), (dvary, "design")):
            if box.value == start[field]:
                box.value = new[field]
        start.update(new)
    damper.on_value_change(new_damper)

    def sweep_work(job: Job):
        """The sweep split along its first variable: one engine call per value, so that progress shows
        and a cancel stops between slices."""
        xr = require("xarray", "cluster", "the sweep")

        base = load_choice(wb, damper.value)
        first = parse_vary(vary1.value or "", base)
        rest = [v for v in (vary2.value,) if v and v.strip()]
        parts = []
        for k, val in enumerate(first.values):
            job.progress(k / len(first.values), f"{first.name} = {val:g} ({k + 1} of {len(first.values)})")
            parts.append(sweep(base, [Variable(first.name, (val,)), *rest], "pvp", workers=0, progress=False))
        return xr.concat(parts, dim=first.name), [vary1.value, *rest]

    def sweep_done(res) -> None:
        ds, vary = res
        da = ds["F_N"].sel(direction="rebound").isel(freq_hz=-1)      # the rebound force at the fastest PVP point
        f_top = float(ds["freq_hz"].values[-1])
        fig, ax = figs.new(8, 5)
        if da.ndim == 1:
            ax.plot(da[da.dims[0]].values, da.values, "o-")
            ax.set_xlabel(da.dims[0])
            ax.set_ylabel("rebound force at peak velocity [N]")
        else:
            im = ax.pcolormesh(np.arange(da.shape[1]), np.arange(da.shape[0]), da.values, shading="auto")

            def ticks(dim: str, n: int) -> tuple[np.ndarray, list[str]]:
                # at most 10 labels an axis (a 40-point axis stays legible); gas charges in bar
                k = np.unique(np.linspace(0, n - 1, min(n, 10)).round().astype(int))
                vals = da[dim].values[k] / (1e5 if dim == "p_gas0" else 1.0)
                return k, [f"{v:.4g}" for v in vals]
            ax.set_yticks(*ticks(da.dims[0], da.shape[0]))
            ax.set_xticks(*ticks(da.dims[1], da.shape[1]))
            ax.set_ylabel(da.dims[0] + (" [bar]" if da.dims[0] == "p_gas0" else ""))
            ax.set_xlabel(da.dims[1] + (" [bar]" if da.dims[1] == "p_gas0" else ""))
            fig.colorbar(im, ax=ax, label="rebound force at peak velocity [N]")
            if da.shape[0] <= 10 and da.shape[1] <= 10:      # the values written in the cells while they fit
                for i in range(da.shape[0]):
                    for j in range(da.shape[1]):
                        ax.text(j, i, f"{float(da.values[i, j]):.0f}", ha="center", va="center", fontsize=8,
                                color="white")
        ax.set_title(f"sweep of {damper.value}: {'; '.join(vary)}\n(PVP at {f_top:g} Hz, full stroke)", fontsize=10)
        fig.tight_layout()
        heat.set_source(figs.data_url(figs.save(fig, wb.work.path("figures", "sweep-heatmap.png"))))
        ds.attrs = {k: str(v) for k, v in ds.attrs.items()}
        require("h5netcdf", "cluster", "the sweep's NetCDF export")
        ds.to_netcdf(wb.work.path("exports", "sweep.nc"), engine="h5netcdf")

    def design_work(job: Job):
        job.progress(0.02, "design search in a worker process (cancel stops it)")
        over = parse_variants(tset.value or "")[0]
        return run_in_process(job, _design_child, wb.work.root, damper.value, target.value, over, dvary.value)

    def design_done(res) -> None:
        overlay.set_source(figs.data_url(res["plot"]))
        design_text.text = (f"best: {res['best']}; RMS error {100 * res['error_rel']:.2f} % of the force range "
                            f"(start {100 * res['start_error_rel']:.1f} %), {res['evaluations']} evaluations")

    go.on_click(lambda: start_job(sweep_holder, "sweep", sweep_work))
    go_d.on_click(lambda: start_job(design_holder, "design", design_work))
    job_panel(ui, sweep_holder, "sweep", sweep_done)
    job_panel(ui, design_holder, "design", design_done)


def _design_child(root: str, damper: str, target: str, target_set: dict[str, str], vary: str) -> dict[str, Any]:
    """Inverse design against the PVP of the set *target* (run in a child process; returns plain data)."""
    class _WB:
        work = WorkFolder(root)
        damper_name = damper
    wb = _WB()
    pvp = pvp_from_model(load_choice(wb, target, target_set))
    what = target + "".join(f", {k} = {v}" for k, v in target_set.items())
    tgt = Target(np.asarray(pvp.v_peak), np.asarray(pvp.F), tuple(pvp.direction), label=f"PVP of {what}")
    r = design(load_choice(wb, damper), tgt, [v.strip() for v in vary.split(";") if v.strip()], maxiter=4,
               popsize=4)
    path = figs.save(plot_design(r, display_units=DISPLAY_UNITS), wb.work.path("figures", "design-overlay.png"))
    return {"plot": str(path), "best": {k: _plain(v) for k, v in r.best.items()},
            "error_rel": float(r.error_rel), "start_error_rel": float(r.start_error_rel),
            "evaluations": int(r.evaluations)}


__all__ = ["sweep_page"]
