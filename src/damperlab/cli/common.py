"""Helpers shared by the subcommands: --damper/--set, JSON output, text tables, and the filter and
cycle-averaging options of the commands that read rig records (process, pvp, compare, characterise).

Nothing here imports numba or scipy at module level (``params list`` uses this module).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..params import DamperParams, load_damper, parse_set_option, settings_text
from ..units import parse_quantity
from .rig_args import add_read_args, convention, expand_inputs, read_options, write_rows


def add_damper_args(parser: argparse.ArgumentParser, *, required: bool = True) -> None:
    parser.add_argument("--damper", required=required, metavar="NAME_OR_PATH",
                        help="bundled damper set (see `damperlab params list`) or a TOML file")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                        help="override a parameter, e.g. --set n_c=20 or --set 'p_gas0=11 bar' (repeatable)")


def damper_from_args(args: argparse.Namespace) -> DamperParams:
    from .variants import refuse_sweeps
    refuse_sweeps(args.set)
    return load_damper(args.damper, parse_set_option(args.set))


def add_verdict_args(parser: argparse.ArgumentParser) -> None:
    """``--max-enrms PERCENT``: the quality gate of ``fit`` and ``identify`` (:mod:`damperlab.fit.verdict`)."""
    parser.add_argument("--max-enrms", metavar="PERCENT", default=None,
                        help="the verdict fails when a held-out run's E_NRMS (5.7) exceeds this, in per cent "
                             "(default 10: the thesis validates within 6-7 %%); a failed verdict exits with "
                             "status 4 after writing every output")


def max_enrms_of(args: argparse.Namespace) -> float:
    """The ``--max-enrms`` threshold as a fraction (default :data:`damperlab.fit.verdict.DEFAULT_MAX_ENRMS`)."""
    from ..fit.verdict import DEFAULT_MAX_ENRMS, check_max_enrms
    if args.max_enrms is None:
        return DEFAULT_MAX_ENRMS
    return check_max_enrms(parse_number(args.max_enrms, "--max-enrms", unit="%", positive=True) / 100.0)


def verdict_status(verdict: Any) -> int:
    """The exit status of a command whose result carries *verdict*: 0 when it passed, 4 when it failed."""
    from ..fit.verdict import EXIT_FAILED
    return 0 if verdict.passed else EXIT_FAILED


def _clean(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_clean(v) for v in obj.tolist()]
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def _non_finite(obj: Any, where: str = "") -> list[str]:
    if isinstance(obj, dict):
        return [w for k, v in obj.items() for w in _non_finite(v, f"{where}.{k}" if where else str(k))]
    if isinstance(obj, (list, tuple)):
        return [w for i, v in enumerate(obj) for w in _non_finite(v, f"{where}[{i}]")]
    if isinstance(obj, np.ndarray):
        return [] if np.all(np.isfinite(obj)) else [where]
    if isinstance(obj, (np.floating, float)) and not math.isfinite(float(obj)):
        return [f"{where} = {float(obj)}"]
    return []


def _drop_absent(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _drop_absent(v) for k, v in obj.items() if v is not None}
    if isinstance(obj, (list, tuple)):
        return [_drop_absent(v) for v in obj]
    return obj


def settings_used(settings: Any) -> str:
    """The line every command prints with the adjuster positions it used: ``settings: n_c = 20 clicks``.

    Parameters
    ----------
    settings : DamperParams or Mapping[str, int]
        A damper set, or its settings by key.
    """
    return f"settings: {settings_text(settings)}"


def emit_json(obj: Any, *, omit_absent: bool = False) -> None:
    """Print *obj* as JSON on stdout (numpy values converted). A NaN or inf in a result is refused with the
    fields named: a number without meaning is never printed as a silent null (issue 17). *omit_absent*: a key
    whose value is None (a channel or a value the record does not have: temperature, note, gas force, a
    frequency of a non-periodic record) is left out instead of printed as null (the rig commands)."""
    if omit_absent:
        obj = _drop_absent(obj)
    bad = _non_finite(obj)
    if bad:
        shown = ", ".join(bad[:4]) + (f" and {len(bad) - 4} more" if len(bad) > 4 else "")
        raise DamperlabError(f"the result holds non-finite numbers ({shown}); the input lies beyond what the "
                             "model or the analysis can give a meaning to")
    json.dump(_clean(obj), sys.stdout, indent=2)
    sys.stdout.write("\n")


#: numpy's random generators take seeds 0 .. 2**32 - 1 here (one seed per run; run i of a campaign uses seed + i)
MAX_SEED = 2 ** 32 - 1


def parse_seed(text: Any, name: str = "--seed", *, room: int = 0, check_range: bool = True) -> int:
    """A noise/road seed: a whole number 0 .. MAX_SEED - room (one clear line for 'abc', -1, 1e30)."""
    s = str(text).strip()
    try:
        seed = int(s)
    except ValueError:
        raise DamperlabError(f"{name} {s!r} must be a whole number from 0 to {MAX_SEED - room}"
                             + (f" (run i uses seed + i, {room} runs)" if room else "")) from None
    if check_range and not 0 <= seed <= MAX_SEED - room:
        raise DamperlabError(f"{name} {s} must lie between 0 and {MAX_SEED - room}")
    return seed


def parse_number(text: Any, name: str, *, unit: str = "", positive: bool = False, lo: float | None = None,
                 hi: float | None = None, finite: bool = True) -> float:
    """A plain number option (e.g. --speed 50): finite, within [lo, hi]; one line naming the option otherwise."""
    s = str(text).strip()
    try:
        if "_" in s:
            raise ValueError(s)
        v = float(s)
    except ValueError:
        raise DamperlabError(f"{name} {s!r} is not a number" + (f" (in {unit})" if unit else "")) from None
    u = f" {unit}" if unit else ""
    if finite and not math.isfinite(v):
        raise DamperlabError(f"{name} {s} must be a finite number")
    if positive and v <= 0:
        raise DamperlabError(f"{name} {s}{u} must be > 0")
    if lo is not None and v < lo:
        raise DamperlabError(f"{name} {s}{u} must be at least {lo:g}{u}")
    if hi is not None and v > hi:
        raise DamperlabError(f"{name} {s}{u} must be at most {hi:g}{u}")
    return v


def table(rows: list[list[Any]] | list[tuple[Any, ...]], headers: list[str] | tuple[str, ...] = (),
          *, indent: str = "", colalign: tuple[str, ...] | None = None, floatfmt: str = "g",
          numbers: bool = True) -> str:
    """A plain-text table of *rows* under *headers* (tabulate's "simple" layout), every line *indent*-ed.

    One place for the text tables the commands print (params list/show/diff, ride, ride-compare, shimstack,
    rig list); numbers are written with *floatfmt*, None as "-"; with ``numbers=False`` every cell is shown as
    given (already formatted strings).
    """
    from tabulate import tabulate
    text = tabulate([list(r) for r in rows], headers=list(headers), tablefmt="simple", floatfmt=floatfmt,
                    missingval="-", colalign=colalign, disable_numparse=not numbers)
    return "\n".join(indent + line.rstrip() for line in text.splitlines())


# ---- the filter and cycle-averaging options of the commands that read rig records (Section 3.4)

def add_filter_args(p: argparse.ArgumentParser, *, cutoff_default: str = "auto") -> None:
    p.add_argument("--cutoff", default=None, metavar="auto|HZ",
                   help=f"low-pass cut-off: 'auto' (Winter's residual analysis of the force) or a frequency, "
                        f"e.g. 220 (default: {cutoff_default}" + ("" if cutoff_default == "auto" else
                                                                   "; 'auto' for a record sampled too slowly for it")
                        + ")")
    p.set_defaults(cutoff_default=cutoff_default)
    # the default is the thesis' order (damperlab.measurements.filtering.THESIS_ORDER, taken by parse_order): that
    # module loads scipy, which --help does not (tests/test_cli_startup.py ties the number written here to it)
    p.add_argument("--order", default=None, metavar="N",
                   help="Butterworth order, applied forwards and backwards (default 2, Section 3.4.1)")
    p.add_argument("--position-cutoff", metavar="HZ",
                   help="low-pass cut-off of the position, from which velocity is derived (default: the force's)")
    p.add_argument("--resample", action="store_true",
                   help="interpolate an unevenly sampled file onto a uniform grid (reported) instead of refusing it")
    add_read_args(p)


def parse_position_cutoff(text: str | None) -> float | None:
    if text is None:
        return None
    return parse_quantity(text, name="--position-cutoff", expected="frequency", default_unit="Hz")


# ---- the excitation options of the commands that drive the damper (simulate, rig run, synthesize)

#: the excitations a command may take: option -> (metavar, help)
EXCITATION_OPTIONS = {
    "--sine": ("FREQ_HZ", "sine x = x_mid - A cos(2 pi f t) at this frequency, e.g. 2 or '2 Hz'"),
    "--triangle": ("VELOCITY_MPS", "smoothed constant-velocity triangle at this stroke speed (Fig. 5.2)"),
    "--step": ("HEIGHT_M", "a step of this height with a short ramp, e.g. '10 mm'"),
}
#: the help of the trajectory-file option of the excitation group
TRAJECTORY_FILE_HELP = ("damper compression history x(t): a table with columns t_s, x_m (a CSV, or .xlsx, .mat, "
                        ".parquet as damperlab writes them)")


def add_excitation_args(p: argparse.ArgumentParser, *, kinds: tuple[str, ...] = ("--sine", "--triangle", "--step"),
                        trajectory: str | None = "--trajectory", step_help: str | None = None,
                        amplitude_default: str = "half the stroke", cycles_default: str | None = None,
                        cycles_help: str = "number of cycles of --sine/--triangle") -> Any:
    """The one excitation option group: one of *kinds* (``--sine``, ``--triangle``, ``--step``) or the trajectory
    file option *trajectory*, with ``--amplitude`` and ``--cycles``. Returns the group of the kinds, to which a
    command may add a kind of its own; a single kind without a file is one required option.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser.
    kinds : tuple of str
        The excitation options of :data:`EXCITATION_OPTIONS` the command takes.
    trajectory : str, optional
        The option naming a trajectory file (None: none).
    step_help : str, optional
        The help of ``--step`` where the command places the step its own way.
    amplitude_default : str
        What ``--amplitude`` defaults to, for its help.
    cycles_default : str, optional
        The default of ``--cycles``.
    cycles_help : str
        The help of ``--cycles``.
    """
    group: Any = p
    if len(kinds) + (trajectory is not None) > 1:
        group = p.add_mutually_exclusive_group(required=True)
    for option in kinds:
        metavar, text = EXCITATION_OPTIONS[option]
        extra = {} if group is not p else {"required": True}
        group.add_argument(option, metavar=metavar, help=step_help if option == "--step" and step_help else text,
                           **extra)
    if trajectory is not None:
        group.add_argument(trajectory, metavar="FILE", help=TRAJECTORY_FILE_HELP)
    moving = "sine/triangle" if "--triangle" in kinds else "sine"
    p.add_argument("--amplitude", metavar="A_M", help=f"{moving} amplitude, e.g. '39 mm' (default: {amplitude_default})")
    p.add_argument("--cycles", default=cycles_default, metavar="N", help=cycles_help)
    return group


def add_cycle_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--freq", metavar="HZ", help="excitation frequency (default: from the file's metadata, "
                                                "else detected from the position)")
    p.add_argument("--cycles", metavar="N", help="average the last N complete cycles (Section 3.4.2)")


def parse_cutoff(text: str) -> float | str:
    if str(text).strip().lower() == "auto":
        return "auto"
    return parse_quantity(text, name="--cutoff", expected="frequency", default_unit="Hz")


def parse_order(text: str | None) -> int:
    """The ``--order`` given (None: the thesis' order, :data:`damperlab.measurements.filtering.THESIS_ORDER`)."""
    if text is None:
        from ..measurements.filtering import THESIS_ORDER
        return THESIS_ORDER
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

    from ..measurements.channels import ReadOptions
    from ..measurements.measurement import load_measurement as _load
    from ..measurements.sanity import checked
    from ..outputs import current_command
    opts = read_options(args) if args is not None else ReadOptions()
    # the checks of every command that reads a record (damperlab.measurements.sanity: refusals and warnings, issue 17)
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
                out.append(_process(m, path, c, order, freq, n_cycles, average, fx, True))
                continue
            said = True
            # the default cut-off (the thesis' 220 Hz at 2 kHz) does not fit a slowly sampled dyno record
            c = "auto"
            m = m.replace(metadata={**m.metadata, "warnings": "; ".join(
                w for w in (str(m.metadata.get("warnings", "")), f"the default cut-off {cutoff:g} Hz lies above "
                            f"this {m.sample_rate:g} Hz record's usable band; the cut-off was chosen by the "
                            "residual analysis instead (--cutoff auto; said for the first such file only)") if w)})
        out.append(_process(m, path, c, order, freq, n_cycles, average, fx, args.cutoff is None))
    if average:
        from ..measurements.sanity import check_cycles
        from ..outputs import current_command
        for p in out:
            if p.average is not None and not p.average.averaged_before:     # one averaged cycle is one cycle
                check_cycles(p.measurement.label, p.average.freq, p.measurement.span,
                             current_command() or "this command")
    return out


def _process(m, path: str, cutoff, order: int, freq, n_cycles, average: bool, fx, default: bool):
    from ..measurements.processing import process_measurement
    try:
        return process_measurement(m, cutoff=cutoff, order=order, freq=freq, n_cycles=n_cycles, average=average,
                                   position_cutoff_hz=fx, cutoff_is_default=default)
    except DamperlabError as exc:
        raise named(path, exc) from None


def cutoff_of(args: argparse.Namespace) -> float | str:
    """--cutoff, or the command's default when not given."""
    return parse_cutoff(args.cutoff if args.cutoff is not None else getattr(args, "cutoff_default", "auto"))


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
                                                                      title="force against temperature", slope=slope),
                                               args.temperature_plot))
    slopes = {}
    for name, tab in tables:
        u = tab.used
        slopes[name] = {"dF_comp_peak_dT_N_per_C": slope(tab.temperature_C[u], tab.F_comp_peak[u]),
                        "dF_reb_peak_dT_N_per_C": slope(tab.temperature_C[u], tab.F_reb_peak[u])}
    summary["temperature_slopes"] = slopes if len(slopes) > 1 else next(iter(slopes.values()), {})
def parse_quantity_option(text: Any, name: str, dimension: str, default_unit: str, *, positive: bool = False,
                          lo: float | None = None, hi: float | None = None) -> float:
    """A quantity option in any unit of its *dimension* (``--speed '50 km/h'``, ``--length '1.5 km'``,
    ``--gas '10 bar'``); a bare number is in *default_unit* (the option's documented unit). Returns SI; the
    bounds *lo*/*hi* are in SI and are named in *default_unit* in the message. The one helper behind every
    quantity option (issue 9, item 4): one clear line naming the option for a wrong unit or value."""
    from ..units import parse_quantity, to_si
    s = str(text).strip()
    v = parse_quantity(s, name=name, expected=dimension, default_unit=default_unit)
    scale = to_si(1.0, default_unit, name=name)
    if positive and not v > 0:
        raise DamperlabError(f"{name} {s} must be > 0 {default_unit}")
    if lo is not None and v < lo:
        raise DamperlabError(f"{name} {s} must be at least {lo / scale:g} {default_unit}")
    if hi is not None and v > hi:
        raise DamperlabError(f"{name} {s} must be at most {hi / scale:g} {default_unit}")
    return v
