"""``damperlab identify``: a sealed damper's physical model from its outside dimensions and a folder of dyno runs."""
from __future__ import annotations

import argparse
import os
import shlex
import sys

from ..errors import DamperlabError
from ..outputs import SET_FILE_SUFFIXES
from .common import add_verdict_args, max_enrms_of, verdict_status


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("identify", help="identify a damper you cannot open: its type's effective parameters fitted to "
                                        "dyno runs from its outside dimensions, with held-out E_NRMS",
                       description="Fits the effective inside of a damper of the given type (port areas, stack "
                                   "stiffness and preload, the throttle area against clicks, friction, gas volume) to "
                                   "dyno runs: a lumped digressive CVP gives the initial guess, bounded least squares "
                                   "on the time-domain records refines it from several starts. Every parameter gets a "
                                   "95 %% interval and an identifiability verdict; what the runs cannot identify is "
                                   "held at the type's bundled set and said so. Runs matching --hold-out are never "
                                   "fitted and report E_NRMS (5.7); without them, leave-one-setting-out "
                                   "cross-validation. Writes a damper set every command takes. Verdict: the "
                                   "identification FAILS when a held-out run's E_NRMS (or, without held-out runs, a "
                                   "cross-validated one) exceeds --max-enrms or its prediction diverged; the first "
                                   "line is `verdict: PASS` or `verdict: FAIL: <reasons>` (on stderr with --json, "
                                   "whose first key is \"verdict\"). Every output is still written. Exit status: "
                                   "0 pass, 4 the verdict failed, 2 bad input, 3 internal error.")
    p.add_argument("runs", nargs="+", metavar="FOLDER_OR_RUN", help="run files, or folders of them (the profile's glob)")
    p.add_argument("--type", required=True, metavar="TYPE",
                   help="damper type: monotube-emulsion, monotube-ifp, twin-tube, remote-reservoir")
    p.add_argument("--set", action="append", metavar="KEY=VALUE|FILE", default=[],
                   help="what is known from outside, e.g. --set 'D_c=46 mm' --set 'D_rod=16 mm' --set 'x_max=78 mm' "
                        "(gas charge p_gas0, or any key of the type), or a partial damper set: a TOML file with a "
                        "[parameters] table of some keys (--set known.toml); never fitted (repeatable)")
    p.add_argument("--hold-out", action="append", metavar="GLOB", default=[],
                   help="runs whose file name matches are never used in the fit, only predicted (repeatable)")
    p.add_argument("--prior", metavar="SET",
                   help="damper set the unidentified keys are held at (default: the type's bundled set)")
    p.add_argument("--out", required=True, metavar="TOML", help="where to write the identified damper set")
    p.add_argument("--report", metavar="DIR", help="also write an HTML report (overlays, parameters, correlations)")
    p.add_argument("--workers", type=int, default=None, help="worker processes for the starts (default: up to 2)")
    p.add_argument("--starts", type=int, default=3, help="starts of the refinement (default 3)")
    p.add_argument("--max-nfev", type=int, default=40, help="model evaluations per start (default 40)")
    p.add_argument("--json", action="store_true", help="print the result as JSON (runs with file, role, e_nrms)")
    add_verdict_args(p)
    from .rig_args import add_read_args
    add_read_args(p)
    p.set_defaults(func=run, output_formats={"out": SET_FILE_SUFFIXES})


def _command(args: argparse.Namespace) -> str:
    if "identify" in sys.argv[1:2]:
        return "damperlab " + shlex.join(sys.argv[1:])
    parts = ["damperlab", "identify", *args.runs, "--type", args.type]
    for item in args.set:
        parts += ["--set", item]
    for item in args.hold_out:
        parts += ["--hold-out", item]
    if args.profile:
        parts += ["--profile", args.profile]
    parts += ["--out", args.out]
    return shlex.join(parts)


def run(args: argparse.Namespace) -> int:
    from ..fit.identification import identify, write_identified
    from ..fit.identify_prior import parse_known
    from ..fit.pipeline import default_workers
    from ..fit.verdict import judge_identification
    from .common import emit_json
    from .rig_args import read_options

    workers = default_workers() if args.workers is None else args.workers
    if workers < 1:
        raise DamperlabError(f"--workers {workers} must be at least 1")
    workers = min(workers, max(1, os.cpu_count() or 1))
    if args.starts < 1:
        raise DamperlabError(f"--starts {args.starts} must be at least 1")
    if args.max_nfev < 5:
        raise DamperlabError(f"--max-nfev {args.max_nfev} must be at least 5")
    max_enrms = max_enrms_of(args)
    quiet = args.json

    def say(text: str) -> None:
        if not quiet:
            print(f"damperlab identify: {text}", file=sys.stderr)

    result = identify(args.runs, args.type, known=parse_known(args.set, args.type), hold_out=args.hold_out,
                      workers=workers, starts=args.starts, prior=args.prior, command=_command(args),
                      max_nfev=args.max_nfev, read_options=read_options(args), progress=say)
    out = write_identified(result, args.out)
    gate = judge_identification(result, max_enrms)
    summary = {"verdict": gate.to_dict(), **result.summary()}      # first: the quality gate
    summary["identified_toml"] = str(out)
    if args.report:
        from ..report.identify_report import write_identify_report
        summary["report"] = str(write_identify_report(result, args.report))
    for w in result.warnings:
        print(f"damperlab identify: warning: {w}", file=sys.stderr)
    if args.json:
        print(gate.line(), file=sys.stderr)      # stdout stays JSON
        emit_json(summary)
        return verdict_status(gate)
    print(gate.line())
    print(f"identified {result.type} from {len(result.training())} runs (prior {result.prior_name}) -> {out}")
    print(f"{'parameter':<10} {'value':>12} {'95 % CI':>10}  verdict")
    for e in result.estimates:
        ci = f"+-{e.rel_ci:.1%}" if e.rel_ci is not None else "-"
        verdict = {"held": f"held at prior: {e.reason}",
                   "not identifiable": f"NOT IDENTIFIABLE: {e.reason}"}.get(e.status, e.status)
        print(f"{e.key:<10} {e.value:>12.5g} {ci:>10}  {verdict}")
    per_run_T = bool(result.temperature.get("per_run"))
    print(f"{'run':<44} {'role':<9} " + ("T [degC] " if per_run_T else "") + "E_NRMS")
    for r in result.runs:
        cv = f"  (cross-validated {r.e_nrms_cv:.2%})" if r.e_nrms_cv is not None else ""
        shown = f"{r.e_nrms:.2%}" if r.e_nrms is not None else "diverged"
        temp = (f"{r.temperature_C:8.1f} " if r.temperature_C is not None else f"{'-':>8} ") if per_run_T else ""
        print(f"{r.file:<44} {r.role:<9} {temp}{shown}{cv}")
    if not per_run_T and "nu_2" in result.held:
        print(f"viscosity-temperature law held: {result.held['nu_2']}")
    if "report" in summary:
        print(f"report: {summary['report']}")
    return verdict_status(gate)
