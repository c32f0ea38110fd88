"""``damperlab design``: inverse design, the settings and shim stacks whose PVP best matches a target curve."""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..outputs import SET_FILE_SUFFIXES
from ..units import parse_quantity
from .common import add_damper_args, emit_json, parse_seed, settings_used


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("design", help="find the settings and shim stacks whose PVP best matches a target (inverse design)",
                       description="Search the varied settings (bleed clicks, gas charge, adjusters, port diameters: "
                                   "--vary KEY within its schema bounds, an adjuster over its whole range as "
                                   "`damperlab params show SET` lists it, or --vary KEY=LO:HI) and shim stacks "
                                   "(--vary stack.rebound / stack.compression, assembled from --catalogue) so that "
                                   "the dynamic model's PVP matches the target CSV (v_mps, F_N[, direction]). "
                                   "Differential evolution with integer variables, then a continuous refinement; "
                                   "constraints: stock, shim count, stack height, valve lift, 10 kN.")
    add_damper_args(p)
    p.add_argument("--target", required=True, metavar="CSV|FOLDER",
                   help="target PVP: a CSV with columns v_mps, F_N (and direction), or a folder of measured sine runs "
                        "at one amplitude (read with --profile/--columns, filtered and cycle-averaged as `damperlab "
                        "pvp FOLDER` does; the PVP's amplitude becomes the design's)")
    p.add_argument("--vary", action="append", default=[], required=True, metavar="KEY[=LO:HI]|stack.DIRECTION",
                   help="a searched setting or stack (repeatable); a bare adjuster (--vary n_c) searches its whole "
                        "range (`damperlab params show SET`: adjusters)")
    p.add_argument("--catalogue", metavar="FILE.toml", help="shim catalogue ([[shim]] diameter_mm, thickness_mm, count; "
                                                          "default: the bundled one, 155 sizes)")
    p.add_argument("--amplitude", metavar="A_M", help="sine amplitude of the PVP (default half the stroke)")
    p.add_argument("--max-shims", default="20", metavar="N", help="most shims per stack (default 20)")
    p.add_argument("--max-height", default="6 mm", metavar="LENGTH", help="tallest stack (default 6 mm)")
    p.add_argument("--max-lift", default="2 mm", metavar="LENGTH", help="largest valve lift (default 2 mm)")
    p.add_argument("--maxiter", default="30", metavar="N", help="generations of the evolution (default 30)")
    p.add_argument("--popsize", default="10", metavar="N", help="population per variable (default 10)")
    p.add_argument("--workers", metavar="N", help="worker processes (default: one per core)")
    p.add_argument("--seed", default="0", metavar="INT", help="seed of the search (default 0)")
    p.add_argument("--out", required=True, metavar="DESIGN.toml", help="the best design as a damper set (--damper FILE)")
    p.add_argument("--plot", metavar="PNG", help="figure: target, start and best PVP overlaid")
    p.add_argument("--json", action="store_true", help="print best, error_rel, designs (top 5) as JSON")
    from .common import add_cycle_args, add_filter_args
    add_filter_args(p, cutoff_default="220")          # with the reading options (--profile, --columns, ...)
    add_cycle_args(p)
    p.set_defaults(func=run, output_formats={"out": SET_FILE_SUFFIXES})


def _int(text: str, name: str, lo: int) -> int:
    try:
        n = int(str(text).strip())
    except ValueError:
        n = lo - 1
    if n < lo:
        raise DamperlabError(f"{name} {text!r} must be a whole number >= {lo}")
    return n


def measured_target(args: argparse.Namespace) -> tuple[Any, float | None]:
    """The target PVP of a folder of measured sine runs: each read, filtered and cycle-averaged as
    `damperlab pvp FOLDER` does (the dyno-file reader with --profile/--columns), the peaks of the averaged
    cycles in damperlab's sign (compression negative). Returns (Target, the runs' amplitude)."""
    from ..analysis.characteristics import pvp_from_processed
    from ..design.search import target_from_pvp
    from .common import process_files
    processed = process_files([args.target], args)
    if not processed:
        raise DamperlabError(f"--target {args.target!r}: the folder holds no measured runs")
    pvp = pvp_from_processed(processed)
    for w in pvp.warnings:
        print(f"warning: --target: {w}", file=sys.stderr)
    return target_from_pvp(pvp, Path(args.target).name), pvp.amplitude


def run(args: argparse.Namespace) -> int:
    from ..design import design
    from ..design.output import design_toml
    from ..outputs import write_text
    from ..params import parse_set_option, settings_text
    from ..plotting import check_figure_path, plot_design, save
    from ..units import DISPLAY_UNITS
    if args.plot:
        check_figure_path(args.plot)

    def length(text: str, name: str) -> float:
        v = parse_quantity(text, name=name, expected="length", default_unit="m")
        if not v > 0:
            raise DamperlabError(f"{name} {text!r} must be > 0")
        return v
    amp = None if args.amplitude is None else length(args.amplitude, "--amplitude")
    damper: Any = args.damper
    target: Any = args.target
    if Path(args.target).is_dir():
        from ..params import load_damper
        damper = load_damper(args.damper, parse_set_option(args.set))
        target, measured_amp = measured_target(args)
        if amp is None:
            # the runs' amplitude (the median of the cycle-averaged runs), within the stroke of the damper
            amp = min(measured_amp, damper.x_max / 2) if measured_amp else None
    r = design(damper, target, args.vary, catalogue=args.catalogue, overrides=parse_set_option(args.set),
               amplitude=amp, max_shims=_int(args.max_shims, "--max-shims", 1),
               max_height=length(args.max_height, "--max-height"), max_lift=length(args.max_lift, "--max-lift"),
               maxiter=_int(args.maxiter, "--maxiter", 1), popsize=_int(args.popsize, "--popsize", 2),
               workers=_int(args.workers, "--workers", 1) if args.workers else (os.cpu_count() or 1),
               seed=parse_seed(args.seed))
    text = design_toml(r.params, name=f"{r.start.name}-design",
                       description=f"damperlab design of {r.start.name} to {r.problem.target.label}: RMS error "
                                   f"{r.error_rel * 100:.2f} % of the force range",
                       varied={k: v for k, v in r.best.items() if not k.startswith("stack.")})
    write_text(args.out, text, "--out")
    plot = str(save(plot_design(r, display_units=DISPLAY_UNITS), args.plot, tight=False)) if args.plot else None
    summary: dict[str, Any] = {"best": r.best, "error_rel": r.error_rel, "start_error_rel": r.start_error_rel, "designs": r.designs,
               "stack_delta": r.delta, "evaluations": r.evaluations, "wall_s": round(r.wall_s, 2),
               "output": args.out, "plot": plot, "settings": r.params.settings, "start_settings": r.start.settings}
    if args.json:
        emit_json(summary)
        return 0
    print(f"{settings_used(r.params)} (start: {settings_text(r.start)})")
    print(f"best design: RMS error {r.error_rel * 100:.2f} % of the target's force range (start "
          f"{r.start_error_rel * 100:.2f} %), {r.evaluations} model evaluations in {r.wall_s:.1f} s")
    for k, v in r.best.items():
        print(f"  {k} = {', '.join(v) if isinstance(v, list) else v}")
    for d, words in r.delta.items():
        print(f"  stack.{d}: {words}")
    for i, cand in enumerate(r.designs, 1):
        note = "" if cand["feasible"] else " (violates " + ", ".join(cand["violations"]) + ")"
        print(f"  #{i}: {cand['error_rel'] * 100:.2f} %{note}")
    print(f"  written: {args.out}" + (f", {plot}" if plot else ""))
    return 0
