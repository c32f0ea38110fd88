"""The demo's "Test rig" section (chapter 3): Fig. 3.3, a PVP programme run on the virtual rig through the
procedure of Section 3.3 into a lab store, its exports processed as `damperlab process`/`pvp` would,
against the model's PVP."""
from __future__ import annotations

import math
from pathlib import Path

from ..analysis.characteristics import pvp_from_model, pvp_from_processed
from ..measurements.measurement import Measurement
from ..measurements.processing import process_measurement
from ..outputs import register_own_file
from ..params import load_damper
from ..plotting import plot_limits, plot_pvp, pyplot, save, settings_line
from ..rig.dimensions import DamperDimensions
from ..rig.interface import RigLimits
from ..rig.limits import force_limited_speed
from ..rig.programme import Programme
from ..rig.session import check_programme, run_programme
from ..rig.store import LabStore
from ..rig.virtual import VirtualRig
from .html import Report

SPEEDS = (0.025, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35)     # m/s, the 8 speeds of the bundled example
AMPLITUDE = 0.025                                            # m


def _plot_run(store: LabStore, run_id: str, path: Path, title: str) -> Path:
    plt = pyplot()
    s = store.samples(run_id)
    t, ram, cmd, F = s["t"], s["ram"], s["command"], s["force"]
    period = 1.0 / float(store.run(run_id)["metadata"].get("freq_hz") or 1.0)
    sel = t <= min(t[-1], 2 * period)
    fig, (ax, ae, af) = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    ax.plot(t[sel], cmd[sel] * 1e3, color="0.5", lw=2.5, label="command")
    ax.plot(t[sel], ram[sel] * 1e3, color="tab:blue", lw=0.8, label="LVDT")
    ax.set_ylabel("ram position [mm]")
    ax.legend(fontsize=8)
    ae.plot(t[sel], (ram[sel] - cmd[sel]) * 1e3, color="tab:purple", lw=0.6)
    ae.set_ylabel("tracking error [mm]")
    af.plot(t[sel], F[sel] / 1e3, color="tab:red", lw=0.6)
    af.set_ylabel("load cell [kN]\n(sign of (4.5): compression < 0)")
    af.set_xlabel("time [s]")
    for a in (ax, ae, af):
        a.grid(alpha=0.3)
    ax.set_title(title)
    fig.tight_layout()
    return save(fig, path, tight=False)


def section(report: Report, quick: bool = False, params=None) -> None:
    params = params if params is not None else load_damper("tfx-baseline")
    lim = RigLimits()
    dims = DamperDimensions.from_damper(params)
    report.section("Test rig (chapter 3): limits, procedure, a programme on the virtual rig",
                   "The rig of Section 3.1 as damperlab's virtual rig: a hydraulic ram under PI + feed-forward "
                   f"position control with a {lim.bandwidth_hz:g} Hz closed-loop bandwidth, the supply limits of "
                   f"Table 3.1 ({lim.max_speed:.2f} m/s, {lim.ram_stroke * 1e3:g} mm stroke, "
                   f"+-{lim.load_cell_range / 1e3:g} kN load cell), LVDT and load-cell noise at 2 kHz, and "
                   f"{params.name} as the specimen: its force comes from the damper model driven by the actual "
                   "ram position. Every run goes through the procedure of Section 3.3 and into a lab store.")
    png = save(plot_limits(None, dims, lim, params=params,
                           force_limit=force_limited_speed(params, min((dims.x_range[1] - dims.x_range[0]) / 2,
                                                                       params.x_max / 2), lim),
                           title=f"Attainable ram amplitude against frequency (as Fig. 3.3), {settings_line(params)}"),
               report.figure_path("testrig_fig33_limits.png"))
    report.figure(png, "Fig. 3.3: the largest sine amplitude the rig attains at each frequency: its stroke, "
                       "then the supply's speed limit, the acceleration limit, up to the controller's bandwidth; "
                       f"the damper's half-stroke ({dims.stroke * 1e3:g} mm stroke from its dimensions) and, where "
                       "the model predicts it, the speed at which its force reaches the load cell's range.")
    amp = min(AMPLITUDE, (dims.x_range[1] - dims.x_range[0]) / 2)
    v_force, _ = force_limited_speed(params, amp, lim)
    speeds = SPEEDS[1::2] if quick else SPEEDS              # quick: 4 of the 8 speeds, 3 cycles
    keep = [v for v in speeds if v <= 0.95 * min(lim.max_speed, v_force or math.inf)]
    left = [v for v in speeds if v not in keep]
    cycles = 3 if quick else 10
    if not keep:
        report.paragraph(f"No programme run: at {amp * 1e3:g} mm the model's force reaches the load cell's "
                         f"+-{lim.load_cell_range / 1e3:g} kN already at {v_force or 0:.3f} m/s, below every speed "
                         f"of the programme ({', '.join(f'{v:g}' for v in speeds)} m/s).", note=True)
        return
    prog = Programme("demo PVP", "sine", tuple(keep), amp, cycles, (None if params.n_c is None else int(params.n_c),),
                     params.name, "demo report", {})
    rig = VirtualRig(params, seed=11)
    plan = check_programme(prog.runs(dims), lambda nc: params, dims, rig, "demo programme")
    db = report.figure_path("testrig_lab.db")
    if db.exists():
        db.unlink()
    with LabStore(db, create=True) as store:
        results = run_programme(plan, rig, store, dims, "demo report")
        runs = store.list_runs()
        report.table(["run id", "status", "n_c", "trajectory", "peak speed [m/s]", "samples"],
                     [[r["run_id"], r["status"], r["n_c"], r["trajectory"], res["speed_mps"], r["n_samples"]]
                      for r, res in zip(runs, results, strict=True)],
                     caption=f"The programme, {len(keep)} sines at {amp * 1e3:g} mm, {cycles} cycles each, as "
                             f"stored in {db.name} (read it with `damperlab rig list --store {db.name}`)")
        if left:
            report.paragraph(f"Left out of the programme: {', '.join(f'{v:g}' for v in left)} m/s, beyond the "
                             f"speed at which the model's force reaches the +-{lim.load_cell_range / 1e3:g} kN load cell "
                             f"({v_force or 0:.2f} m/s at {amp * 1e3:g} mm); the rig refuses such a run before the ram "
                             "moves.", note=True)
        mid = results[len(results) // 2]["run_id"]
        png = _plot_run(store, mid, report.figure_path("testrig_run.png"),
                        f"run {mid}: {runs[len(results) // 2]['trajectory']} on the virtual rig")
        report.figure(png, "One run as streamed from the rig: command and LVDT position (panel 3 of Fig. 3.4), "
                           "the controller's tracking error and the load-cell force.")
        log = store.run(mid)["metadata"]["procedure_log"]
        report.table(["time (UTC)", "action", "from", "to", "note"],
                     [[e["time_utc"][11:23], e["action"], e["from"], e["to"], e.get("note", "")] for e in log],
                     caption="The procedure of Section 3.3 as logged with this run (every transition with its time)")
        rundir = report.figure_path("testrig_runs")
        rundir.mkdir(exist_ok=True)
        processed = []
        for r in runs:
            out = store.export(r["run_id"], rundir / f"{r['run_id']}.csv")
            m = Measurement.from_csv(out)
            processed.append(process_measurement(m, cutoff=220.0, n_cycles=cycles - 1))
    register_own_file(db)       # the store is damperlab's own: later sections may check the report folder
    measured = pvp_from_processed(processed)
    freqs = sorted({float(f) for f in measured.freq})
    model = pvp_from_model(params, freqs, amp)
    png = save(plot_pvp([measured, model],
                        title=f"PVP of the programme (virtual rig, processed) and of the model, {settings_line(params)}"),
               report.figure_path("testrig_pvp.png"))
    report.figure(png, "The programme's runs exported from the store and processed as `damperlab pvp` does "
                       "(220 Hz zero-phase Butterworth, cycle averaging, Section 3.4), against the model's PVP at "
                       "the same frequencies: they differ only by the rig's tracking error and sensor noise.")
    rows = []
    for v, F, d, f in zip(measured.v_peak, measured.F, measured.direction, measured.freq, strict=True):
        k = min(range(len(model.F)), key=lambda j: (model.direction[j] != d, abs(model.freq[j] - f)))
        rows.append([d, f, v, F, model.F[k], F - model.F[k]])
    report.table(["direction", "f [Hz]", "|v| peak [m/s]", "virtual rig F [N]", "model F [N]", "difference [N]"], rows,
                 caption="Force at peak velocity: the virtual rig's processed runs against the model")
