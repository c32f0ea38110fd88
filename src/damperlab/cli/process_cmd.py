"""``damperlab process``: filter and cycle-average one rig measurement file (Section 3.4).

The filter/averaging options it shares with ``pvp``, ``compare`` and ``characterise`` are in :mod:`.common`.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import DamperlabError
from .common import (
    add_cycle_args,
    add_cycle_outputs,
    add_filter_args,
    cutoff_of,
    emit_json,
    load_measurement,
    named,
    parse_cycles,
    parse_freq,
    parse_order,
    parse_position_cutoff,
    write_cycle_outputs,
)
from .rig_args import add_convention_args, convention


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("process", help="filter and cycle-average a rig measurement (t_s, x_m, F_N CSV)",
                       description="Zero-phase Butterworth low-pass of force and position with the cut-off from "
                                   "Winter's residual analysis (or given), velocity from the filtered position, "
                                   "then averaged over every complete cycle after the start-up one, or over the last "
                                   "N with --cycles (thesis Section 3.4). Prints a JSON summary.")
    p.add_argument("input", metavar="IN.csv", help="measurement file: header row with t_s, x_m, F_N "
                                                   "(or e.g. 'position [mm]'), optional '# key: value' metadata")
    add_filter_args(p)
    add_cycle_args(p)
    p.add_argument("--no-average", action="store_true",
                   help="write the filtered record, not averaged (default: a periodic record is averaged over its "
                        "complete cycles after the start-up one; one that is not periodic is written filtered, "
                        "and the summary's not_averaged says why)")
    p.add_argument("--out", required=True, metavar="OUT.csv",
                   help="write t_s, x_m, v_mps, F_N of the averaged cycle (of the filtered record with "
                        "--no-average, or when the record is not periodic)")
    p.add_argument("--report", metavar="DIR", help="also write figures and an HTML page into DIR")
    add_cycle_outputs(p)
    add_convention_args(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..measurements.processing import process_measurement

    cutoff, order = cutoff_of(args), parse_order(args.order)
    freq, n_cycles = parse_freq(args.freq), parse_cycles(args.cycles)
    if args.no_average and (freq is not None or n_cycles is not None or args.cycles_out or args.temperature_plot):
        raise DamperlabError("--no-average writes the filtered record; --freq, --cycles, --cycles-out and "
                             "--temperature-plot need the averaged cycles, so give them without --no-average")
    fx = parse_position_cutoff(args.position_cutoff)
    if args.temperature_plot:
        from ..plotting import check_figure_path
        check_figure_path(args.temperature_plot)         # before any work
    m = load_measurement(args.input, args.resample, args)
    want_cycles = bool(args.cycles_out or args.temperature_plot)
    try:
        pr = process_measurement(m, cutoff=cutoff, order=order, freq=freq, n_cycles=n_cycles,
                                 average=False if args.no_average else (want_cycles or None),
                                 orders=(1, 2, 3, 4) if args.report else None, position_cutoff_hz=fx)
    except DamperlabError as exc:
        raise named(args.input, exc) from None
    from ..measurements.channels import describe_guess
    pr.to_csv(args.out, convention(args))
    summary = {**pr.summary(), "columns": describe_guess(m), "convention": convention(args),
               "output": str(Path(args.out))}
    write_cycle_outputs([pr], args, summary)
    if args.report:
        from ..report.measurements_section import write_processing_report
        summary["report"] = str(write_processing_report(pr, args.report))
    emit_json(summary, omit_absent=True)
    return 0


__all__ = ["register", "run"]
