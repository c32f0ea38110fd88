"""``damperlab rig``: drive a test rig (the virtual one, or a driver class) through the procedure of
Section 3.3 and keep every run in a lab store.

Subcommands: ``run``, ``programme``, ``list``, ``export``, ``limits``.
"""
from __future__ import annotations

import argparse
import importlib
import math
import sys
from pathlib import Path

from ..errors import DamperlabError
from ..outputs import FIGURE_SUFFIXES
from ..plotting import check_figure_path
from ..units import parse_quantity
from .common import add_damper_args, add_excitation_args, emit_json, table

DEFAULT_STORE = "lab.db"


def _add_rig_args(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--virtual", action="store_true", help="the virtual rig (simulated TU/e rig, Section 3.1)")
    g.add_argument("--driver", metavar="MODULE:CLASS",
                   help="a driver for real hardware: a damperlab.rig.Rig subclass, imported and built with the "
                        "--driver-arg values (see the README, 'A driver for a real rig')")
    p.add_argument("--driver-arg", action="append", default=[], metavar="KEY=VALUE",
                   help="keyword argument for the --driver class, e.g. host=10.0.0.2 (repeatable)")
    p.add_argument("--realtime", action="store_true", help="pace the virtual rig to the wall clock")
    p.add_argument("--sample-rate", default="2000", metavar="HZ", help="virtual rig sample rate (default 2000 Hz)")
    p.add_argument("--seed", default="0", metavar="INT", help="virtual rig noise seed (default 0)")
    p.add_argument("--disconnect-at", metavar="S",
                   help="virtual rig: lose the connection S seconds into the run (a fault, to try the safety path)")
    p.add_argument("--length-max", metavar="L", help="damper maximum length, e.g. '410 mm' (panel 2; default: the "
                                                     "set's L_ext, else 410 mm)")
    p.add_argument("--length-min", metavar="L", help="damper minimum length (default: L_max - x_max of the set)")
    p.add_argument("--margin", metavar="L", help="margin kept from each end of the stroke (default 0 mm)")
    p.add_argument("--preload", metavar="L", help="compression at installation, step 6.4 (default 3 mm)")
    p.add_argument("--store", default=DEFAULT_STORE, metavar="PATH_OR_URL",
                   help=f"lab store: an SQLite file (default {DEFAULT_STORE}) or an SQLAlchemy URL")
    p.add_argument("--note", default="", metavar="TEXT", help="operator note kept with the run(s)")
    p.add_argument("--json", action="store_true", help="print the result as JSON (default: one line per run)")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("rig", help="drive the test rig (virtual or a driver) and keep runs in a lab store",
                       description="The test rig of chapter 3: the operating procedure of Section 3.3, trajectories "
                                   "checked against the rig's limits before the ram moves, and a lab store (SQLite "
                                   "or any SQLAlchemy database) holding every run with its metadata.")
    rs = p.add_subparsers(dest="rig_command", metavar="SUBCOMMAND")
    rs.required = True

    r = rs.add_parser("run", help="run one trajectory through the procedure and store it",
                      description="Connect, enter the dimensions, initialise, install, move to the start, run the "
                                  "trajectory, stop and save (Section 3.3). Prints the run id.")
    add_damper_args(r)
    kind = add_excitation_args(r, trajectory="--csv", step_help="a step of this height about mid-stroke, e.g. '10 mm'",
                               amplitude_default="half the permitted stroke", cycles_default="10",
                               cycles_help="number of cycles (default 10)")
    kind.add_argument("--spec", metavar="SPEC.toml",
                      help="a production-test spec (`damperlab qa`) as a programme: one sine per target speed for "
                           "each --serial, each part judged as it finishes (verdicts into the store; --report DIR)")
    r.add_argument("--serial", action="append", default=[], metavar="SN",
                   help="with --spec: the serial of each part tested, in order (repeatable)")
    r.add_argument("--report", metavar="DIR", help="with --spec: write the results and the PDF report into DIR")
    r.add_argument("--preview", metavar="PNG", help="also draw the previewed trajectory and predicted force")
    _add_rig_args(r)
    r.set_defaults(func=run_one)

    g = rs.add_parser("programme", help="run a test programme (TOML) in one go, with progress",
                      description="A programme such as the PVP of Section 5.2: sines (or triangles) of one amplitude "
                                  "at several peak speeds, for several needle settings n_c. Every run is checked "
                                  "before the ram moves; each is stored.")
    g.add_argument("programme", metavar="FILE.toml", help="the programme: kind, speeds, amplitude, cycles, n_c")
    add_damper_args(g, required=False)
    _add_rig_args(g)
    g.set_defaults(func=run_programme)

    ls = rs.add_parser("list", help="list the runs of a lab store")
    ls.add_argument("--store", default=DEFAULT_STORE, metavar="PATH_OR_URL",
                    help=f"the lab store: an SQLite file or an SQLAlchemy URL (default {DEFAULT_STORE})")
    ls.add_argument("--json", action="store_true", help="print the runs as JSON")
    ls.set_defaults(func=list_runs)

    ex = rs.add_parser("export", help="write a stored run as a rig record (t_s, x_m, F_N with its metadata)")
    ex.add_argument("run_id", metavar="RUN_ID", help="the run's id (see `damperlab rig list`)")
    ex.add_argument("--store", default=DEFAULT_STORE, metavar="PATH_OR_URL",
                    help=f"the lab store: an SQLite file or an SQLAlchemy URL (default {DEFAULT_STORE})")
    ex.add_argument("--out", required=True, metavar="RUN.csv", help="the rig record to write")
    ex.set_defaults(func=export_run)

    lm = rs.add_parser("limits", help="Fig. 3.3: attainable amplitude against frequency, with the damper's stroke")
    add_damper_args(lm, required=False)
    lm.add_argument("--length-max", metavar="L", help="damper maximum length, e.g. '410 mm' (default: the set's L_ext)")
    lm.add_argument("--length-min", metavar="L", help="damper minimum length (default: L_ext - x_max)")
    lm.add_argument("--margin", metavar="L", help="margin kept from each end of the stroke")
    lm.add_argument("--out", required=True, metavar="PNG", help="the figure to write")
    lm.set_defaults(func=limits_figure, output_formats={"out": FIGURE_SUFFIXES})


# ---- helpers ----------------------------------------------------------------------------------------------
def _length(text: str | None, name: str) -> float | None:
    return None if text is None else parse_quantity(text, name=name, expected="length", default_unit="m")


def _req_length(text: str, name: str) -> float:
    return parse_quantity(text, name=name, expected="length", default_unit="m")


def _dims(args: argparse.Namespace, params, extra: dict[str, float] | None = None):
    from ..rig.dimensions import DamperDimensions
    extra = extra or {}
    return DamperDimensions.from_damper(
        params,
        length_max=_length(args.length_max, "--length-max") if args.length_max else extra.get("length_max"),
        length_min=_length(args.length_min, "--length-min") if args.length_min else extra.get("length_min"),
        margin=_length(args.margin, "--margin") if args.margin else extra.get("margin"),
        preload=_length(getattr(args, "preload", None), "--preload") if getattr(args, "preload", None)
        else extra.get("preload"))


def _int(text: str, name: str) -> int:
    try:
        return int(str(text).strip())
    except ValueError:
        raise DamperlabError(f"{name} {text!r} must be a whole number") from None


def _make_rig(args: argparse.Namespace, params):
    if args.virtual:
        from ..rig.virtual import VirtualRig
        for opt in ("driver_arg",):
            if getattr(args, opt):
                raise DamperlabError("--driver-arg is for --driver; the virtual rig takes its own options")
        fs = parse_quantity(args.sample_rate, name="--sample-rate", expected="frequency", default_unit="Hz")
        dis = None if args.disconnect_at is None else parse_quantity(args.disconnect_at, name="--disconnect-at",
                                                                     expected="time", default_unit="s")
        if dis is not None and not dis > 0:
            raise DamperlabError(f"--disconnect-at {args.disconnect_at!r} must be > 0 s")
        return VirtualRig(params, sample_rate=fs, seed=_int(args.seed, "--seed"), realtime=args.realtime,
                          disconnect_at=dis)
    from ..rig.interface import Rig
    spec = str(args.driver)
    mod, _, cls = spec.partition(":")
    if not mod or not cls:
        raise DamperlabError(f"--driver {spec!r} must be MODULE:CLASS, e.g. mylab.zwick:ZwickRig")
    try:
        klass = getattr(importlib.import_module(mod), cls)
    except (ImportError, AttributeError) as exc:
        raise DamperlabError(f"--driver {spec!r}: cannot import it ({exc})") from None
    if not (isinstance(klass, type) and issubclass(klass, Rig)):
        raise DamperlabError(f"--driver {spec!r} is not a damperlab.rig.Rig subclass")
    if args.realtime or args.disconnect_at is not None:
        raise DamperlabError("--realtime and --disconnect-at are options of the virtual rig")
    kwargs = {}
    for item in args.driver_arg:
        key, sep, val = item.partition("=")
        if not sep or not key.strip():
            raise DamperlabError(f"--driver-arg {item!r} must be KEY=VALUE")
        kwargs[key.strip()] = val
    try:
        return klass(**kwargs)
    except TypeError as exc:
        raise DamperlabError(f"--driver {spec!r}: {exc}") from None


def _excitation(args: argparse.Namespace, dims):
    from ..rig import dimensions
    cycles = float(parse_quantity(args.cycles, name="--cycles", expected="dimensionless", default_unit="1"))
    if not (math.isfinite(cycles) and cycles > 0):
        raise DamperlabError(f"--cycles {args.cycles!r} must be a number > 0")
    lo, hi = dims.x_range
    amp = (hi - lo) / 2.0 if args.amplitude is None else _req_length(args.amplitude, "--amplitude")
    if args.sine is not None:
        f = parse_quantity(args.sine, name="--sine", expected="frequency", default_unit="Hz")
        return dimensions.sine(f, amp, cycles, dims)
    if args.triangle is not None:
        v = parse_quantity(args.triangle, name="--triangle", expected="velocity", default_unit="m/s")
        return dimensions.triangle(v, amp, cycles, dims)
    if args.step is not None:
        h = _req_length(args.step, "--step")
        return dimensions.step(h, dims)
    return dimensions.from_csv(args.csv)


# ---- subcommands ------------------------------------------------------------------------------------------
def run_one(args: argparse.Namespace) -> int:
    from ..params import load_damper, parse_set_option
    from ..progress import terminal_bar
    from ..rig.limits import check_trajectory
    from ..rig.procedure import Procedure
    from ..rig.session import record_run
    from ..rig.store import LabStore

    if args.preview:
        check_figure_path(args.preview)
    params = load_damper(args.damper, parse_set_option(args.set))
    dims = _dims(args, params)
    if args.spec is not None:
        from .qa_cmd import run_spec_on_rig
        return run_spec_on_rig(args, params, dims, _make_rig(args, params))
    if args.serial or args.report:
        raise DamperlabError("--serial and --report go with --spec (a production-test spec run on the rig)")
    exc = _excitation(args, dims)
    rig = _make_rig(args, params)
    pv = check_trajectory(exc, dims, getattr(rig, "limits", None), params=params, fs=getattr(rig, "fs", 2000.0))
    store = LabStore(args.store, create=True)          # a store that is not ours is refused before any motion
    bar = terminal_bar(exc.duration, "s")
    try:
        if args.preview:
            from ..plotting import save
            save(pv.plot(), args.preview, tight=False)
        out = record_run(Procedure(rig, params), rig, store, params, dims, exc, args.note, install=True,
                         progress=bar.update if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
        store.close()
    out["store"] = args.store
    out["checks"] = pv.summary()["checks"]
    if args.json:
        emit_json(out)
    else:
        print(out["run_id"])
    if out["status"] != "complete":
        raise DamperlabError(f"run {out['run_id']} is incomplete: {out['reason']}; it is stored marked incomplete")
    return 0


def run_programme(args: argparse.Namespace) -> int:
    from ..params import load_damper, parse_set_option
    from ..progress import terminal_bar
    from ..rig.programme import load_programme
    from ..rig.session import check_programme
    from ..rig.session import run_programme as run_all
    from ..rig.store import LabStore

    prog = load_programme(args.programme)
    damper = args.damper or prog.damper
    if damper is None:
        raise DamperlabError(f"{args.programme}: no damper: give --damper or damper = '...' in [programme]")
    overrides = parse_set_option(args.set)
    base = load_damper(damper, overrides)
    dims = _dims(args, base, prog.dimensions)
    rig = _make_rig(args, base)
    plan = check_programme(prog.runs(dims), lambda nc: base if nc is None else
                           load_damper(damper, {**overrides, "n_c": nc}), dims, rig, str(args.programme))
    store = LabStore(args.store, create=True)
    bar = terminal_bar(sum(r.excitation.duration for _, r in plan), "s")

    def after_run(k: int, res: dict) -> None:
        if bar is None:
            print(f"damperlab rig programme: run {k}/{len(plan)}: n_c {res['n_c']}, {res['trajectory']}: "
                  f"{res['run_id']} {res['status']}", file=sys.stderr, flush=True)
        else:
            bar.set_postfix_str(f"run {k}/{len(plan)}")
    try:
        results = run_all(plan, rig, store, dims, args.note or prog.note,
                          progress=bar.update if bar is not None else None, after_run=after_run)
    finally:
        if bar is not None:
            bar.close()
        store.close()
    summary = {"programme": prog.name, "store": args.store, "damper": damper, "runs": results,
               "planned": len(plan), "done": len(results)}
    if args.json:
        emit_json(summary)
    else:
        for r in results:
            print(r["run_id"])
    bad = [r for r in results if r["status"] != "complete"]
    if bad:
        raise DamperlabError(f"run {bad[0]['run_id']} is incomplete: {bad[0]['reason']}; the programme stopped "
                             f"after {len(results)} of {len(plan)} runs (all stored)")
    return 0


def list_runs(args: argparse.Namespace) -> int:
    from ..rig.store import LabStore
    with LabStore(args.store) as store:
        runs = store.list_runs()
    if args.json:
        emit_json({"store": args.store, "runs": runs})
    else:
        print(table([(r["run_id"], r["status"], r["started_utc"], r["damper"], r["n_c"], r["trajectory"],
                      r["n_samples"]) for r in runs],
                    ("run", "status", "started (UTC)", "damper", "n_c", "trajectory", "samples"), numbers=False))
    return 0


def export_run(args: argparse.Namespace) -> int:
    from ..rig.store import LabStore
    out = Path(args.out)
    if "://" not in str(args.store) and out.resolve() == Path(args.store).resolve():
        raise DamperlabError(f"--out {args.out} is the store itself; give another file for the export")
    with LabStore(args.store) as store:
        m = store.measurement(args.run_id)
        m.to_csv(out)
    emit_json({"run_id": args.run_id, "output": str(out), "samples": int(m.t.size),
               "status": m.metadata.get("run_status")})
    return 0


def limits_figure(args: argparse.Namespace) -> int:
    from ..params import load_damper, parse_set_option
    from ..plotting import plot_limits, save, settings_line
    from ..rig.interface import RigLimits
    from ..rig.limits import force_limited_speed

    check_figure_path(args.out)
    lim = RigLimits()
    params = dims = None
    if args.damper:
        params = load_damper(args.damper, parse_set_option(args.set))
        args.preload = None
        dims = _dims(args, params)
    elif args.set:
        raise DamperlabError("--set changes a damper parameter; it needs --damper")
    force_limit = (force_limited_speed(params, min((dims.x_range[1] - dims.x_range[0]) / 2, params.x_max / 2), lim)
                   if params is not None and dims is not None else None)
    png = save(plot_limits(None, dims, lim, params=params, force_limit=force_limit,
                           title="Attainable ram amplitude (as Fig. 3.3)"
                           + (f" with {settings_line(params)}" if params else "")), args.out, tight=False)
    emit_json({"output": str(png), "max_speed_mps": lim.max_speed, "max_acceleration_mps2": lim.max_acceleration,
               "ram_stroke_m": lim.ram_stroke, "bandwidth_hz": lim.bandwidth_hz,
               "damper_stroke_m": dims.stroke if dims else None})
    return 0
