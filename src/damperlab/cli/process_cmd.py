"""``damperlab process``: filter (and cycle-average) one rig measurement file (Section 3.4).

Also holds the filter/averaging options shared by ``pvp``, ``compare`` and ``characterise``.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import DamperlabError
from ..rig.filtering import THESIS_CUTOFF_HZ, THESIS_ORDER
from ..units import parse_quantity
from .common import emit_json
from .rig_args import add_convention_args, add_read_args, convention, expand_inputs, read_options, write_rows


def add_filter_args(p: argparse.ArgumentParser, *, cutoff_default: str = "auto") -> None:
    p.add_argument("--cutoff", default=None, metavar="auto|HZ",
                   help=f"low-pass cut-off: 'auto' (Winter's residual analysis of the force) or a frequency, "
                        f"e.g. 220 (default: {cutoff_default}" + ("" if cutoff_default == "auto" else
                                                                   "; 'auto' for a record sampled too slowly for it")
                        + ")")
    p.set_defaults(cutoff_default=cutoff_default)
    p.add_argument("--order", default=str(THESIS_ORDER), metavar="N",
                   help=f"Butterworth order, applied forwards and backwards (default {THESIS_ORDER}, Section 3.4.1)")
    p.add_argument("--position-cutoff", metavar="HZ",
                   help="low-pass cut-off of the position, from which velocity is derived (default: the force's)")
    p.add_argument("--resample", action="store_true",
                   help="interpolate an unevenly sampled file onto a uniform grid (reported) instead of refusing it")
    add_read_args(p)


def parse_position_cutoff(text: str | None) -> float | None:
    if text is None:
        return None
    return parse_quantity(text, name="--position-cutoff", expected="frequency", default_unit="Hz")


def add_cycle_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--freq", metavar="HZ", help="excitation frequency (default: from the file's metadata, "
                                                "else detected from the position)")
    p.add_argument("--cycles", metavar="N", help="average the last N complete cycles (Section 3.4.2)")


def parse_cutoff(text: str) -> float | str:
    if str(text).strip().lower() == "auto":
        return "auto"
    return parse_quantity(text, name="--cutoff", expected="frequency", default_unit="Hz")


def parse_order(text: str) -> int:
    try:
        order = int(str(text).strip())
    except ValueError:
        raise DamperlabError(f"--order {text!r} must be a whole number such as 2") from None
    if not 1 <= order <= 20:
        raise DamperlabError(f"--order {order} must lie between 1 and 20")
    return order


def parse_cycles(text: str | None) -> int | None:
    if text is None:
        return None
    try:
        n = int(str(text).strip())
    except ValueError:
        raise DamperlabError(f"--cycles {text!r} must be a whole number of cycles such as 30") from None
    if n < 1:
        raise DamperlabError(f"--cycles {n} must be at least 1")
    return n


def parse_freq(text: str | None) -> float | None:
    if text is None:
        return None
    f = parse_quantity(text, name="--freq", expected="frequency", default_unit="Hz")
    if f <= 0:
        raise DamperlabError(f"--freq {text!r} must be > 0")
    return f


def load_measurement(path: str, resample: bool, args: argparse.Namespace | None = None):
    """Read one run with the reading options of *args* (:func:`~damperlab.cli.rig_args.add_read_args`)."""
    import dataclasses

    from ..outputs import current_command
    from ..rig.channels import ReadOptions
    from ..rig.channels import load_measurement as _load
    from ..rig.sanity import checked
    opts = read_options(args) if args is not None else ReadOptions()
    # the checks of every command that reads a record (damperlab.rig.sanity: refusals and warnings, issue 17)
    return checked(_load(path, dataclasses.replace(opts, resample=resample)), current_command())


def named(path: str, exc: DamperlabError) -> DamperlabError:
    """*exc* with the file name in front, unless its message already names the file."""
    msg = str(exc)
    return exc if msg.startswith(str(path)) else DamperlabError(f"{path}: {msg}")


def process_files(paths: list[str], args: argparse.Namespace, *, average: bool = True) -> list:
    """Read, filter and (with *average*) cycle-average each run of *paths* with the options of
    :func:`add_filter_args` / :func:`add_cycle_args`; any error names the file it comes from."""
    cutoff, order = cutoff_of(args), parse_order(args.order)
    freq, n_cycles = parse_freq(getattr(args, "freq", None)), parse_cycles(getattr(args, "cycles", None))
    fx = parse_position_cutoff(args.position_cutoff)
    out = []
    said = False
    for path in expand_inputs(paths, args):
        m = load_measurement(path, args.resample, args)
        c = cutoff
        if args.cutoff is None and not isinstance(c, str) and c >= 0.45 * m.sample_rate:
            if said:
                c = "auto"
                out.append(_process(m, path, c, order, freq, n_cycles, average, fx))
                continue
            said = True
            # the default cut-off (the thesis' 220 Hz at 2 kHz) does not fit a slowly sampled dyno record
            c = "auto"
            m = m.replace(metadata={**m.metadata, "warnings": "; ".join(
                w for w in (str(m.metadata.get("warnings", "")), f"the default cut-off {cutoff:g} Hz lies above "
                            f"this {m.sample_rate:g} Hz record's usable band; the cut-off was chosen by the "
                            "residual analysis instead (--cutoff auto; said for the first such file only)") if w)})
        out.append(_process(m, path, c, order, freq, n_cycles, average, fx))
    if average:
        from ..outputs import current_command
        from ..rig.sanity import check_cycles
        for p in out:
            if p.average is not None:
                check_cycles(p.measurement.label, p.average.freq, p.measurement.duration,
                             current_command() or "this command")
    return out


def _process(m, path: str, cutoff, order: int, freq, n_cycles, average: bool, fx):
    from ..rig.processing import process_measurement
    try:
        return process_measurement(m, cutoff=cutoff, order=order, freq=freq, n_cycles=n_cycles, average=average,
                                   position_cutoff_hz=fx)
    except DamperlabError as exc:
        raise named(path, exc) from None


def cutoff_of(args: argparse.Namespace) -> float | str:
    """--cutoff, or the command's default when not given."""
    return parse_cutoff(args.cutoff if args.cutoff is not None else getattr(args, "cutoff_default", "auto"))


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("process", help="filter and cycle-average a rig measurement (t_s, x_m, F_N CSV)",
                       description="Zero-phase Butterworth low-pass of force and position with the cut-off from "
                                   "Winter's residual analysis (or given), velocity from the filtered position, "
                                   "optionally averaged over N cycles (thesis Section 3.4). Prints a JSON summary.")
    p.add_argument("input", metavar="IN.csv", help="measurement file: header row with t_s, x_m, F_N "
                                                   "(or e.g. 'position [mm]'), optional '# key: value' metadata")
    add_filter_args(p)
    add_cycle_args(p)
    p.add_argument("--out", required=True, metavar="OUT.csv",
                   help="write t_s, x_m, v_mps, F_N of the filtered record (of one averaged cycle with --cycles)")
    p.add_argument("--report", metavar="DIR", help="also write figures and an HTML page into DIR")
    add_cycle_outputs(p)
    add_convention_args(p)
    p.set_defaults(func=run)


def add_cycle_outputs(p: argparse.ArgumentParser) -> None:
    p.add_argument("--cycles-out", metavar="CYCLES.csv",
                   help="per complete cycle: cycle, temperature_C, F_comp_peak_N, F_reb_peak_N, energy_J (and start_s, "
                        "period_s, averaged); averages the cycles even without --cycles")
    p.add_argument("--temperature-plot", metavar="PNG",
                   help="peak forces and energy per cycle against the cycle's temperature")


def write_cycle_outputs(processed: list, args: argparse.Namespace, summary: dict) -> None:
    """--cycles-out and --temperature-plot for processed runs (each must have been averaged)."""
    from ..analysis.temperature import CYCLE_COLUMNS, cycle_rows, slope
    from .rig_args import run_settings

    conv = convention(args)
    if not (getattr(args, "cycles_out", None) or getattr(args, "temperature_plot", None)):
        return
    tables = [(Path(p.measurement.label).name, p.average.table) for p in processed if p.average is not None]
    if getattr(args, "cycles_out", None):
        rows, extra = [], []
        for p in processed:
            st = run_settings(p.measurement)
            extra += [k for k in st if k not in extra]
            rows += cycle_rows(p.measurement.label, p.average.table, conv, st)
        cols = CYCLE_COLUMNS + (["input"] + extra if len(processed) > 1 or extra else [])
        summary["cycles_out"] = str(write_rows(args.cycles_out, rows, cols, "cycle table"))   # plain CSV
    if getattr(args, "temperature_plot", None):
        if all(not (tab.temperature_C == tab.temperature_C).any() for _, tab in tables):
            raise DamperlabError("--temperature-plot: no run has a temperature channel (name it with --columns "
                                 "'temperature=COLUMN')")
        from ..plotting import plot_force_temperature, save
        summary["temperature_plot"] = str(save(plot_force_temperature(tables, convention=conv,
                                                                      title="force against temperature"),
                                               args.temperature_plot))
    slopes = {}
    for name, tab in tables:
        u = tab.used
        slopes[name] = {"dF_comp_peak_dT_N_per_C": slope(tab.temperature_C[u], tab.F_comp_peak[u]),
                        "dF_reb_peak_dT_N_per_C": slope(tab.temperature_C[u], tab.F_reb_peak[u])}
    summary["temperature_slopes"] = slopes if len(slopes) > 1 else next(iter(slopes.values()), {})


def run(args: argparse.Namespace) -> int:
    from ..rig.processing import process_measurement

    cutoff, order = cutoff_of(args), parse_order(args.order)
    freq, n_cycles = parse_freq(args.freq), parse_cycles(args.cycles)
    if freq is not None and n_cycles is None:
        raise DamperlabError(f"--freq {args.freq} locates the cycles to average; give --cycles N with it "
                             "(without --cycles the filtered record is written, and no frequency is needed)")
    fx = parse_position_cutoff(args.position_cutoff)
    if args.temperature_plot:
        from ..plotting import check_figure_path
        check_figure_path(args.temperature_plot)         # before any work
    m = load_measurement(args.input, args.resample, args)
    want_cycles = bool(args.cycles_out or args.temperature_plot)
    try:
        pr = process_measurement(m, cutoff=cutoff, order=order, freq=freq, n_cycles=n_cycles,
                                 average=want_cycles or None,
                                 orders=(1, 2, 3, 4) if args.report else None, position_cutoff_hz=fx)
    except DamperlabError as exc:
        raise named(args.input, exc) from None
    from ..rig.channels import describe_guess
    pr.to_csv(args.out, convention(args))
    summary = {**pr.summary(), "columns": describe_guess(m), "convention": convention(args),
               "output": str(Path(args.out))}
    write_cycle_outputs([pr], args, summary)
    if args.report:
        from ..report.rig_section import write_processing_report
        summary["report"] = str(write_processing_report(pr, args.report))
    emit_json(summary, omit_absent=True)
    return 0


__all__ = ["add_filter_args", "add_cycle_args", "parse_cutoff", "parse_order", "parse_cycles", "parse_freq",
           "load_measurement", "named", "process_files", "THESIS_CUTOFF_HZ"]
