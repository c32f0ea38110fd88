"""``damperlab simulate``: one run of the physical damper model."""
from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import DamperlabError
from ..excitation import Sine, Step, Trajectory, Triangle
from ..outputs import is_damperlab_sidecar, read_sidecar, sidecar_path, write_sidecar
from ..params.damper import DEFAULT_AMPLITUDE_FRACTION
from ..rig.trajectories import from_csv as trajectory_file
from ..solve import DEFAULT_DT, MIN_STEPS_PER_PERIOD, SOLVERS, simulate
from ..units import parse_quantity
from .common import emit_json, parse_number, settings_used
from .variants import add_variant_args, variants_from_args


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="simulate the damper under a sine, triangle, step or trajectory",
                       description="Simulate the physical mono-tube model. Lengths in m unless a unit is "
                                   "given, e.g. --amplitude '39 mm'. Several --damper values and --set KEY=V1,V2 "
                                   "sweeps run one simulation each, overlaid in one figure and one CSV "
                                   "(columns damper and the swept keys).")
    add_variant_args(p)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--sine", metavar="FREQ_HZ", help="sine x = x_mid - A cos(2 pi f t)")
    g.add_argument("--triangle", metavar="VELOCITY_MPS", help="smoothed constant-velocity triangle (Fig. 5.2)")
    g.add_argument("--step", metavar="HEIGHT_M", help="step from --x0 with a short ramp")
    g.add_argument("--trajectory", metavar="CSV", help="position history from a CSV with columns t_s, x_m")
    p.add_argument("--amplitude", metavar="A_M", help="sine/triangle amplitude (default: half the stroke)")
    p.add_argument("--x-mid", metavar="M", help="centre of the motion (default: mid-stroke)")
    p.add_argument("--x0", metavar="M", help="step start position (default 0)")
    p.add_argument("--ramp", metavar="S", help="step ramp time (default 5 ms)")
    p.add_argument("--duration", metavar="S", help="step duration (default 0.5 s); --sine and --triangle run --cycles")
    p.add_argument("--cycles", metavar="N", help="number of cycles of --sine/--triangle, (default 2), or runs of a "
                   "--trajectory file that holds one averaged cycle, process --out (default 3: the start-up cycle and "
                   "two steady ones); the summary uses the last")
    p.add_argument("--dt", default=None, metavar="S", help=f"RK4 step (default: the damper type's, {DEFAULT_DT:g} s for "
                                                             "the thesis' damper, Section 5.1)")
    p.add_argument("--solver", default="rk4", choices=sorted(s.value for s in SOLVERS), help="rk4 (default) or rosenbrock (adaptive, stiff)")
    p.add_argument("--out", metavar="CSV", help="write the time history (t_s, x_m, v_mps, F_N, p_r_Pa, p_c_Pa, lifts, flows, ...; "
                                                   "several dampers or a sweep: damper and the swept keys first) "
                                                   "as .csv, .xlsx, .mat or .parquet")
    p.add_argument("--out-dt", metavar="S", help="spacing of written samples (thins long runs; at most 1/50 of the "
                                                   "excitation period, since the summary is read from them)")
    p.add_argument("--plot", metavar="PNG", help="force-time, force-displacement and CVP figure (.png, .pdf or .svg); "
                                                   "a second figure NAME_states.EXT in the same format shows the "
                                                   "internal states (Fig. 5.9)")
    p.add_argument("--json", action="store_true", help="print a JSON summary on stdout")
    p.add_argument("--thermal", action="store_true",
                   help="lumped thermal model (sine only): the damper warms up cycle by cycle under its own "
                        "dissipation; --json adds temperature_start_C, temperature_end_C")
    p.add_argument("--temperature-start", metavar="DEGC",
                   help="--thermal: oil temperature at the start in degC, e.g. 20 or '20 degC' (default: the set's "
                        "T_amb_C)")
    p.add_argument("--thermal-out", metavar="CSV", help="--thermal: per-cycle peak forces, energy and temperature")
    p.add_argument("--thermal-plot", metavar="PNG", help="--thermal: peak forces and energy against temperature")
    p.add_argument("--convention", choices=("thesis", "dyno"), default="thesis",
                   help="sign of the forces written (CSV F_N and F_rod_N, figures, summary F_min_N/F_max_N): thesis "
                        "(compression negative, as (4.5); default) or dyno (compression positive, CVP in the first "
                        "and third quadrants); a dyno CSV gets a sidecar <file>.json saying so")
    p.set_defaults(func=run)


def _len(text: str | None, name: str) -> float | None:
    return None if text is None else parse_quantity(text, name=name, expected="length", default_unit="m")


def _length(text: str, name: str) -> float:
    return parse_quantity(text, name=name, expected="length", default_unit="m")


def _time(text: str, name: str) -> float:
    return parse_quantity(text, name=name, expected="time", default_unit="s")


def _only_with(args: argparse.Namespace, kind: str, options: tuple[str, ...]) -> None:
    for opt in options:
        if getattr(args, opt.lstrip("-").replace("-", "_")) is not None:
            raise DamperlabError(f"{opt} is for {kind}; it has no effect on this excitation "
                                 + ("(--sine and --triangle run --cycles)" if opt == "--duration" else ""))


def excitation_from_args(args: argparse.Namespace, x_max: float):
    amp = _len(args.amplitude, "--amplitude")
    x_mid = _len(args.x_mid, "--x-mid")
    if args.step is None:
        _only_with(args, "--step", ("--x0", "--ramp", "--duration"))
    if args.sine is None and args.triangle is None:
        # --cycles also repeats a trajectory file of one averaged cycle (process --out)
        _only_with(args, "--sine and --triangle", ("--amplitude", "--x-mid")
                   + (("--cycles",) if args.trajectory is None else ()))
    # the number of samples, not of cycles, is capped (solve.MAX_OUTPUT_ROWS)
    cycles = 2.0 if args.cycles is None else parse_number(args.cycles, "--cycles", positive=True)
    if args.sine is not None:
        f = parse_quantity(args.sine, name="--sine", expected="frequency", default_unit="Hz")
        if not f > 0:
            raise DamperlabError(f"--sine {args.sine}: the frequency must be > 0 Hz")
        return Sine(f, amp if amp is not None else x_max * DEFAULT_AMPLITUDE_FRACTION, x_mid, cycles)
    if args.triangle is not None:
        v = parse_quantity(args.triangle, name="--triangle", expected="velocity", default_unit="m/s")
        if not v > 0:
            raise DamperlabError(f"--triangle {args.triangle}: the velocity must be > 0 m/s")
        return Triangle(v, amp if amp is not None else x_max * DEFAULT_AMPLITUDE_FRACTION, x_mid, cycles)
    if args.step is not None:
        return Step(_length(args.step, "--step"), _length(args.x0 or "0", "--x0"), _time(args.ramp or "0.005", "--ramp"),
                    _time(args.duration or "0.5", "--duration"))
    return trajectory_within_stroke(trajectory_file(args.trajectory, cycles=None if args.cycles is None else cycles),
                                    x_max, f"--trajectory {args.trajectory}")


def trajectory_within_stroke(traj: Trajectory, x_max: float, label: str) -> Trajectory:
    """A measured, filtered position (what ``damperlab process`` writes) may leave 0..x_max by a hair at the
    stroke ends; it is mapped back inside with a note on stderr, as ``compare`` does
    (:func:`damperlab.analysis.metrics.within_stroke`); a larger excursion is refused there."""
    import numpy as np

    from ..analysis.metrics import within_stroke
    from ..outputs import warn
    if float(np.min(traj.x)) >= 0.0 and float(np.max(traj.x)) <= x_max:
        return traj
    x, notes = within_stroke(traj.x, x_max, label)
    for note in notes:
        warn(f"{label}: {note}")
    return Trajectory(traj.t, x, label=traj.label)


def run(args: argparse.Namespace) -> int:
    if args.plot:
        from ..outputs import check_output
        from ..plotting import check_figure_path
        check_figure_path(args.plot)          # refuse a path that cannot be written before the run
        png = Path(args.plot)
        check_output(states_path(png), "--plot (internal-states figure)")
    if args.out and Path(args.out).is_dir():
        raise DamperlabError(f"--out {args.out}: is a folder; give a file name such as {Path(args.out) / 'run.csv'}")
    variants = variants_from_args(args)
    if len(variants) > 1:
        return _run_variants(args, variants)
    params = variants[0].params
    exc = excitation_from_args(args, params.x_max)
    out_dt = None if args.out_dt is None else _time(args.out_dt, "--out-dt")
    period = getattr(exc.resolved(params.x_max), "period", None)
    if out_dt is not None and period and out_dt > period / MIN_STEPS_PER_PERIOD:
        # the summary (peak forces, energy per cycle) is taken from the recorded samples
        raise DamperlabError(f"--out-dt = {out_dt:g} s leaves fewer than {MIN_STEPS_PER_PERIOD} samples per "
                             f"{period:g} s period; the summary would miss the peaks: use --out-dt <= "
                             f"{period / MIN_STEPS_PER_PERIOD:.3g} s")
    if args.thermal:
        return _run_thermal(args, params, exc)
    if args.thermal_out or args.thermal_plot or args.temperature_start is not None:
        raise DamperlabError("--thermal-out, --thermal-plot and --temperature-start need --thermal")
    res = simulate(params, exc, dt=None if args.dt is None else _time(args.dt, "--dt"), solver=args.solver, out_dt=out_dt)
    shown = res.in_convention(args.convention)           # forces of the outputs; the summary is computed below
    if args.out:
        shown.to_csv(args.out)
        _convention_sidecar(Path(args.out), args.convention)
    if args.plot:
        from ..plotting import internal_states, result_overview, save, settings_line
        png = Path(args.plot)
        conv = "; dyno convention: force > 0 in compression" if args.convention == "dyno" else ""
        title = f"{settings_line(params)}: {res.excitation}{conv}"
        save(result_overview([shown], title=title, convention=args.convention), png)
        save(internal_states([shown], title=title, convention=args.convention), states_path(png))
    s = {"settings": params.settings, **summary_in_convention(res.summary(), args.convention)}
    if args.json:
        emit_json(s)
    else:
        print(settings_used(params))
    if not args.json and not args.out and not args.plot:
        print(f"{params.name}, {res.excitation}: F = {s['F_min_N']:.0f} .. {s['F_max_N']:.0f} N, "
              f"energy per cycle {s['energy_per_cycle_J'] or float('nan'):.1f} J, "
              f"{s['steps']} steps in {s['solve_time_s']:.3f} s")
    return 0


def _run_variants(args: argparse.Namespace, variants) -> int:
    """simulate with several dampers or a --set sweep: one run each, overlaid (issue 9, item 6)."""
    import dataclasses
    import sys

    import pandas as pd
    if args.thermal:
        raise DamperlabError("--thermal runs one damper at one setting; give one --damper and no KEY=V1,V2 sweep")
    if args.convention == "dyno" and args.out:
        raise DamperlabError("--convention dyno with several dampers: write the runs one at a time (each dyno CSV "
                             "carries its own sidecar)")
    dt = None if args.dt is None else _time(args.dt, "--dt")
    out_dt = None if args.out_dt is None else _time(args.out_dt, "--out-dt")
    shown, summaries, frames = [], [], []
    for var in variants:
        exc = excitation_from_args(args, var.params.x_max)
        res = simulate(var.params, exc, dt=dt, solver=args.solver, out_dt=out_dt)
        for w in res.warnings:
            print(f"damperlab simulate: warning: {var.label}: {w}", file=sys.stderr)
        res_shown = dataclasses.replace(res.in_convention(args.convention), label=var.label)
        shown.append(res_shown)
        summaries.append({**var.columns(), "label": var.label, "settings": var.params.settings,
                          **summary_in_convention(res.summary(), args.convention)})
        if args.out:
            frame = pd.DataFrame(res_shown.column_data())
            for i, (key, value) in enumerate(var.columns().items()):
                frame.insert(i, key, value)
            frames.append(frame)
    if args.out:
        # one table: the variants one below the other, a column left empty where a damper type lacks it
        _write_frame(args.out, pd.concat(frames, ignore_index=True, sort=False), "simulation comparison")
    if args.plot:
        from ..figures import internal_states, result_overview
        png = Path(args.plot)
        conv = "; dyno convention: force > 0 in compression" if args.convention == "dyno" else ""
        swept = sorted({k for v in variants for k in v.swept})
        title = (f"{shown[0].excitation}{conv}: {len(variants)} runs of "
                 + ", ".join(dict.fromkeys(v.damper for v in variants)) + (f" over {', '.join(swept)}" if swept else ""))
        result_overview(shown, png, title=title)
        internal_states(shown, states_path(png), title=title)
    if args.json:
        emit_json({"variants": summaries, "swept": sorted({k for v in variants for k in v.swept}),
                   "convention": args.convention})
    elif not args.out and not args.plot:
        for s in summaries:
            print(f"{s['label']}, {s['excitation']}: F = {s['F_min_N']:.0f} .. {s['F_max_N']:.0f} N, "
                  f"energy per cycle {s['energy_per_cycle_J'] or float('nan'):.1f} J; {settings_used(s['settings'])}")
    return 0


def states_path(plot: Path) -> Path:
    """The companion figure of ``--plot``: the internal states (Fig. 5.9) in the same format, ``NAME_states.EXT``."""
    return plot.with_name(plot.stem + "_states" + plot.suffix)


def _write_frame(path, frame, what: str):
    from .variants import write_frame
    return write_frame(path, frame, what)


def _run_thermal(args: argparse.Namespace, params, exc) -> int:
    """simulate --thermal: cycle-by-cycle run with the lumped thermal model (damperlab.solve.thermal)."""

    from ..outputs import check_output
    from ..solve.thermal import thermal_run
    if not isinstance(exc, Sine):
        raise DamperlabError("--thermal runs whole sine cycles: give --sine FREQ_HZ")
    if args.solver != "rk4":
        raise DamperlabError("--thermal uses the rk4 solver")
    for path, what in ((args.thermal_out, "--thermal-out"), (args.thermal_plot, "--thermal-plot")):
        if path:
            check_output(path, what)            # refused before the run, as every output (issue 17)
    r = exc.resolved(params.x_max)
    from .common import parse_quantity_option
    t_start = (None if args.temperature_start is None else
               parse_quantity_option(args.temperature_start, "--temperature-start", "celsius", "degC"))
    run = thermal_run(params, r.freq, r.amplitude, r.cycles, x_mid=r.x_mid, T_start_C=t_start,
                      dt=None if args.dt is None else _time(args.dt, "--dt"))
    if args.thermal_out:
        run.to_csv(args.thermal_out)
    if args.thermal_plot:
        from ..plotting import save, thermal_figure
        save(thermal_figure(run), args.thermal_plot)
    last = run.last
    if args.out:
        last.in_convention(args.convention).to_csv(args.out)
        _convention_sidecar(Path(args.out), args.convention)
    if args.json:
        emit_json({"settings": params.settings, **summary_in_convention(last.summary(), args.convention),
                   **run.summary()})
    else:
        print(settings_used(params))
        print(f"{params.name}, {run.excitation}: {run.temperature_start_C:.1f} -> {run.temperature_end_C:.1f} degC, "
              f"rebound peak {run.cycles[0].F_max_N:.0f} -> {run.cycles[-1].F_max_N:.0f} N")
    return 0


def summary_in_convention(s: dict, convention: str) -> dict:
    """The summary with its force range in *convention* (dyno: F_min_N = -F_max_N of the thesis' sign); the
    energy per cycle and the pressures do not depend on the sign of the force."""
    s = dict(s)
    if convention == "dyno":
        s["F_min_N"], s["F_max_N"] = -s["F_max_N"], -s["F_min_N"]
    s["convention"] = convention
    return s


def _convention_sidecar(csv_path: Path, convention: str) -> None:
    """A CSV in the dyno convention says so in its sidecar ``<file>.json``, so that damperlab reads it back with
    the right sign (the measurement reader takes force_positive from the metadata). A thesis-convention CSV needs
    none, but a sidecar damperlab left there from an earlier dyno run is rewritten, never left to lie."""
    side = sidecar_path(csv_path)
    if convention != "dyno" and not (side.is_file() and is_damperlab_sidecar(read_sidecar(side))):
        return
    doc = ({"force_positive": "compression", "convention": "dyno: F_N and F_rod_N positive in compression"}
           if convention == "dyno" else
           {"force_positive": "rebound", "convention": "thesis: F_N and F_rod_N negative in compression, (4.5)"})
    write_sidecar(csv_path, doc, "time history")


__all__ = ["excitation_from_args", "summary_in_convention", "DamperlabError"]
