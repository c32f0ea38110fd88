"""``damperlab characterise``: CVP, force-displacement, energy per cycle (6.20) and d_s (6.21) of periodic runs.

Runs may be files or folders of runs (every export in them; with ``--profile`` its file-name pattern gives
each run's settings). Per run: peak velocities, the forces there, energy per cycle, d_s, the mean
temperature of the averaged cycles and the settings.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..plotting import check_figure_path
from .common import add_cycle_args, add_cycle_outputs, add_filter_args, emit_json, process_files, write_cycle_outputs
from .rig_args import add_convention_args, convention, gas_request, run_settings, write_rows

#: columns of ``characterise --out`` (keys of :func:`damperlab.analysis.characteristics.cycle_characteristics`)
OUT_COLUMNS = ("freq_hz", "n_avg", "amplitude_m", "energy_per_cycle_J", "d_s_nspm", "v_peak_compression_mps",
               "F_at_peak_compression_N", "v_peak_rebound_mps", "F_at_peak_rebound_N", "F_min_N", "F_max_N")
EXTRA_COLUMNS = ("temperature_mean_C", "gas_force_N")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("characterise", help="CVP and F-x figures, energy per cycle and d_s of periodic runs",
                       description="Each run (a file, or every run of a folder) is filtered and cycle-averaged as by "
                                   "`damperlab process`; of its averaged cycle the energy dissipated per cycle W "
                                   "(6.20), the equivalent linear damping d_s = W / integral v^2 dt (6.21), the "
                                   "peak velocities and the forces there, the mean temperature and the run's settings "
                                   "are reported as JSON; --plot draws the CVP with the quarters of Fig. 2.5 and the "
                                   "force-displacement loops.")
    p.add_argument("runs", nargs="+", metavar="RUN_OR_FOLDER", help="measurement files or folders of runs")
    add_filter_args(p)
    add_cycle_args(p)
    p.add_argument("--plot", metavar="PNG", help="CVP (quarters as Fig. 2.5) and force-displacement figure")
    p.add_argument("--out", metavar="CSV", help="one row per run: input, " + ", ".join(OUT_COLUMNS + EXTRA_COLUMNS)
                   + " and the run's settings")
    add_cycle_outputs(p)
    add_convention_args(p, gas=True)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..analysis.characteristics import cycle_characteristics
    from ..measurements.channels import describe_guess
    from ..measurements.conventions import force_sign, static_gas_force

    for png in (args.plot, args.temperature_plot):
        if png:
            check_figure_path(png)                   # before any work
    conv = convention(args)
    sign = force_sign(conv)
    compensate, given_gas = gas_request(args)
    processed = process_files(args.runs, args)
    runs = []
    cycles = []
    settings_keys: list[str] = []
    for p in processed:
        av = p.average
        F = av.F
        gas = None
        if compensate:
            gas = given_gas if given_gas is not None else static_gas_force(av.x, av.F)
            F = F - gas
        c = cycle_characteristics(av.x, av.v, F, av.period / av.t.size)
        if sign < 0:
            c["F_at_peak_compression_N"] *= -1.0
            c["F_at_peak_rebound_N"] *= -1.0
            c["F_min_N"], c["F_max_N"] = -c["F_max_N"], -c["F_min_N"]
        tab = av.table
        temps = tab.temperature_C[tab.used] if tab is not None else np.array([])
        t_mean = float(np.mean(temps)) if temps.size and np.isfinite(temps).all() else None
        st = run_settings(p.measurement)
        settings_keys += [k for k in st if k not in settings_keys]
        runs.append({"input": p.measurement.label, "synthetic": p.measurement.synthetic,
                     "columns": describe_guess(p.measurement), "freq_hz": av.freq,
                     "freq_source": av.freq_source, "n_avg": av.cycles_in, "cutoff_hz": p.record.cutoff_hz,
                     "order": p.record.order, **c, "temperature_mean_C": t_mean,
                     "gas_force_N": None if gas is None else sign * gas,
                     "gas_force_source": None if gas is None else ("given (--gas-force)" if given_gas is not None
                                                                   else "measured: mean force at the two reversals"),
                     "settings": st, "note": p.measurement.metadata.get("note"),
                     "startup_cycles_left_out": list(av.left_out), "warnings": p.summary()["warnings"]})
        if c["energy_per_cycle_J"] < 0:
            runs[-1]["warnings"].append(f"the loop dissipates a negative energy ({c['energy_per_cycle_J']:.4g} J per "
                                        "cycle): a damper cannot; the force or position sign is likely flipped")
        cycles.append((f"{Path(p.measurement.label).name}, {av.freq:.3g} Hz", av.x, av.v, sign * F))
    summary: dict = {"runs": runs, "convention": conv}
    if args.out:
        rows = [{**r, **r["settings"]} for r in runs]
        cols = ["input", *OUT_COLUMNS, *EXTRA_COLUMNS, *settings_keys]
        summary["output"] = str(write_rows(args.out, rows, cols, "characteristics table"))
    if args.plot:
        syn = " (synthetic)" if any(p.measurement.synthetic for p in processed) else ""
        gas_note = ", static gas force subtracted" if compensate else ""
        title = f"averaged cycles{syn}; {'dyno convention: compression > 0' if sign < 0 else 'compression < 0'}" \
                f"{gas_note}"
        from ..conventions import Convention
        from ..plotting import plot_cycles, save
        summary["plot"] = str(save(plot_cycles(cycles, title=title, convention=Convention.DYNO if sign < 0 else Convention.THESIS),
                                   args.plot))
    write_cycle_outputs(processed, args, summary)
    emit_json(summary, omit_absent=True)
    return 0
