"""``damperlab qa``: production testing (issue 26).

Two forms::

    damperlab qa spec-from SET --velocities 0.131,0.262,0.524,1.047 --tol-rebound 0.14 --tol-compression 0.30 \\
        --out spec.toml
    damperlab qa SPEC PARTS... --out DIR [--json] [--store lab.db]

The first turns a design (a bundled set, or a set file: fitted, identified or designed) into its production spec:
the targets are the design's forces at the spec's stroke, at each velocity, as a part of that design is judged
(``--band``: band curves through the design's PVP instead). The second judges parts (files, a folder per part, or
a folder of part folders) against a spec and writes results.json/csv/xlsx, report.html and report.pdf into DIR.

Exit status: 0 when the batch was judged, whatever the verdicts (they are the answer: see ``pass`` and ``yield``
in the JSON); 2 for bad input (one line naming the spec key or the run).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ..errors import DamperlabError
from .common import emit_json, parse_number, table
from .rig_args import add_read_args, read_options


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("qa", help="production testing: judge parts against a spec's tolerance bands (PDF report); "
                                  "`qa spec-from SET` writes a spec",
                       description="Production testing (issue 26). `damperlab qa SPEC PARTS... --out DIR` judges each "
                                   "part's runs (processed as `damperlab pvp`) against the spec's bands and writes "
                                   "results CSV/xlsx/JSON, an HTML report and its PDF into DIR; exit status 0 when "
                                   "judged, whatever the verdicts. `damperlab qa spec-from SET --velocities ... "
                                   "--tol-rebound R --tol-compression C --out spec.toml` writes a spec from a design. "
                                   "Judging needs the lab extra (pip install 'damperlab[lab]': the workbook, the "
                                   "PDF and --store).",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("input", metavar="SPEC|spec-from", help="the spec (TOML), or `spec-from` to write one")
    p.add_argument("runs", nargs="*", metavar="PARTS|SET",
                   help="the parts: run files (serial from their metadata), a folder per part, or a folder of part "
                        "folders; with spec-from: the design (a bundled damper set or a TOML file)")
    p.add_argument("--out", dest="qa_out", required=True, metavar="DIR|SPEC.toml",
                   help="judging: the folder of results and reports; spec-from: the spec file to write")
    p.add_argument("--json", action="store_true", help="print the results as JSON (parts, points, stats, yield)")
    p.add_argument("--store", metavar="LAB.db|URL",
                   help="also write each part's verdict with the spec and its hash into this lab store (SQLite file, "
                        "made when missing, or an SQLAlchemy URL)")
    p.add_argument("--workers", default="1", metavar="N", help="processes that read and process the runs (default 1)")
    p.add_argument("--no-pdf", action="store_true", help="write the HTML report without its PDF")
    p.add_argument("--serial-key", default="serial", metavar="KEY",
                   help="the metadata key (a profile's file-name field or a sidecar key) of the serial (default "
                        "serial); runs without it take their part folder's name")
    g = p.add_argument_group("spec-from")
    g.add_argument("--velocities", metavar="V1,V2,...", help="peak speeds of the test [m/s], e.g. 0.131,0.262,0.524,1.047")
    g.add_argument("--tol-rebound", metavar="REL", help="relative tolerance of the rebound targets, e.g. 0.14")
    g.add_argument("--tol-compression", metavar="REL", help="relative tolerance of the compression targets, e.g. 0.30")
    g.add_argument("--amplitude", metavar="A", default="25 mm", help="test stroke (sine amplitude), default '25 mm'")
    g.add_argument("--gas", choices=("subtract", "include"), default="subtract",
                   help="subtract the static gas force from the runs (default) or include it")
    g.add_argument("--cycles", default="3", metavar="N", help="cycles averaged per velocity (default 3)")
    g.add_argument("--temperature", metavar="LO,HI", help="temperature window of the runs [degC], e.g. 20,40")
    g.add_argument("--name", metavar="TEXT", help="the spec's name (default: the design's name, end of line)")
    g.add_argument("--band", action="store_true",
                   help="write band curves through the design's PVP (judged at --velocities) instead of targets")
    g.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="override a value of the design, e.g. --set n_c=20 (repeatable)")
    add_read_args(p)
    p.set_defaults(func=run)


_SPEC_FROM_ONLY = ("velocities", "tol_rebound", "tol_compression", "temperature", "name")


def run(args: argparse.Namespace) -> int:
    if args.input == "spec-from":
        return _spec_from(args)
    for name in _SPEC_FROM_ONLY:
        if getattr(args, name) is not None:
            raise DamperlabError(f"--{name.replace('_', '-')} belongs to `damperlab qa spec-from`; judging takes the "
                                 "spec's values")
    if args.band or args.set:
        raise DamperlabError("--band and --set belong to `damperlab qa spec-from`")
    return _judge(args)


def _list(text: str, name: str) -> list[float]:
    vals = []
    for part in str(text).split(","):
        if not part.strip():
            raise DamperlabError(f"{name} {text!r}: an empty entry; give V1,V2,... e.g. 0.131,0.262")
        vals.append(parse_number(part, name, positive=True))
    return vals


def _spec_from(args: argparse.Namespace) -> int:
    from ..outputs import check_output, write_text
    from ..params import load_damper, parse_set_option
    from ..qa.spec import Gas, spec_from_pvp
    from ..qa.synthetic import design_points
    from ..units import parse_quantity

    if len(args.runs) != 1:
        raise DamperlabError("qa spec-from takes one design: a bundled damper set or a TOML file "
                             f"(got {len(args.runs)})")
    for name in ("velocities", "tol_rebound", "tol_compression"):
        if getattr(args, name) is None:
            raise DamperlabError(f"qa spec-from needs --{name.replace('_', '-')}")
    out = check_output(args.qa_out, "--out")
    velocities = sorted(_list(args.velocities, "--velocities"))
    if len(set(velocities)) != len(velocities):
        raise DamperlabError(f"--velocities {args.velocities!r} repeats a speed; give each once")
    tol_r = parse_number(args.tol_rebound, "--tol-rebound", positive=True)
    tol_c = parse_number(args.tol_compression, "--tol-compression", positive=True)
    amp = parse_quantity(args.amplitude, name="--amplitude", expected="length", default_unit="m")
    if not amp > 0:
        raise DamperlabError(f"--amplitude {args.amplitude!r} must be > 0")
    cycles = int(parse_number(args.cycles, "--cycles", lo=1))
    if cycles != float(args.cycles):
        raise DamperlabError(f"--cycles {args.cycles} must be a whole number")
    temp = None
    if args.temperature is not None:
        lo_hi = [parse_number(x, "--temperature") for x in str(args.temperature).split(",")]
        if len(lo_hi) != 2 or not lo_hi[1] > lo_hi[0]:
            raise DamperlabError(f"--temperature {args.temperature!r} must be LO,HI in degC with HI above LO")
        temp = (lo_hi[0], lo_hi[1])
    params = load_damper(args.runs[0], parse_set_option(args.set))
    if amp > 0.5 * params.x_max:
        raise DamperlabError(f"--amplitude {amp * 1e3:.4g} mm exceeds half the stroke of {params.name} "
                             f"({params.x_max * 5e2:.4g} mm)")
    gas = Gas(args.gas)
    curve = velocities
    if args.band:
        # the curve reaches a little beyond the judged speeds on both sides, so that each lies inside it
        lo, hi = velocities[0] * 0.8, velocities[-1] * 1.1
        n = max(6, 2 * len(velocities))
        curve = sorted(set(velocities) | {lo * (hi / lo) ** (k / (n - 1)) for k in range(n)})
    pts = design_points(params, curve, amp, cycles=cycles, gas=gas)
    # each sine gives a compression and a rebound point at its speed; the targets sit at the asked speeds
    points = [(str(p.direction), v, p.F_N) for p, v in zip(pts, [v for v in curve for _ in (0, 1)], strict=True)]
    spec = spec_from_pvp(args.name or f"{params.name}, end of line", amp, points, tol_rebound=tol_r,
                         tol_compression=tol_c, gas=gas, cycles=cycles, temperature_C=temp,
                         velocities=velocities, band=args.band)
    text = (f"# production-test spec of {params.name}, written by damperlab qa spec-from\n"
            f"# forces: resisting force at peak speed [N]; the design's PVP at {amp * 1e3:.4g} mm, as judged\n"
            + spec.to_toml())
    write_text(out, text, "production-test spec", register=True)
    emit_json({"output": str(out), "spec": spec.to_dict(), "hash": spec.hash})
    return 0


def _judge(args: argparse.Namespace) -> int:
    from ..outputs import REGISTRY, atomic_folder, check_output_folder
    from ..qa.judge import judge_batch
    from ..qa.spec import load_spec
    from ..report.qa_report import check_extras, write_report

    spec = load_spec(args.input)
    if not args.runs:
        raise DamperlabError("give the parts: run files, a folder per part, or a folder of part folders")
    workers = parse_number(args.workers, "--workers", lo=1)
    if workers != math.floor(workers):
        raise DamperlabError(f"--workers {args.workers} must be a whole number")
    out = Path(args.qa_out).resolve()
    for given in [args.input, *args.runs]:      # before check_output_folder, which notes what it will replace
        r = Path(given).resolve()
        if r == out or out in r.parents:
            raise DamperlabError(f"--out {args.qa_out} holds the input {given}; write the results elsewhere")
    check_extras(pdf=not args.no_pdf)               # a missing extra refused before the batch is judged
    if args.store:
        from ..qa.store import store_batch  # SQLAlchemy (the lab extra) only when there is a store
    target = check_output_folder(args.qa_out, "--out")
    result = judge_batch(spec, args.runs, options=read_options(args), serial_key=args.serial_key,
                         workers=int(workers))
    with atomic_folder(target, "--out", last=(REGISTRY,)) as tmp:
        files = write_report(tmp, result, pdf=not args.no_pdf)
    batch_id = store_batch(args.store, result) if args.store else None
    doc = result.to_dict()
    doc["files"] = {k: str(target / Path(v).name) for k, v in files.items()}
    if batch_id:
        doc["store"] = {"store": args.store, "batch_id": batch_id}
    if args.json:
        emit_json(doc)
        return 0
    rows = [[p["serial"], "PASS" if p["pass"] else "FAIL",
             ", ".join(f"{q['direction']} {q['v_mps']:g} m/s ({q['margin']:+.0f} N)" for q in p["points"]
                       if not q["pass"]) or "-"] for p in doc["parts"]]
    print(table(rows, ["serial", "verdict", "failing points (margin)"], numbers=False))
    y = "-" if doc["yield"] is None else f"{doc['yield']:.1%}"
    print(f"{doc['n_passed']} of {doc['n_parts']} parts pass (yield {y}); report: {doc['files']['html']}"
          + (f", {doc['files']['pdf']}" if "pdf" in doc["files"] else ""))
    for r in doc["refused"]:
        print(f"refused: {r['run']}: {r['reason']}", file=sys.stderr)
    for s in doc["not_judged"]:
        print(f"not judged: part {s['serial']}: {s['reason']}", file=sys.stderr)
    return 0


def run_spec_on_rig(args: argparse.Namespace, params, dims, rig) -> int:
    """``damperlab rig run --spec SPEC --serial SN ...``: the spec as a programme on the rig, each part judged as
    it finishes, the verdicts into the rig's lab store, the report into --report DIR."""
    from ..outputs import REGISTRY, atomic_folder
    from ..qa.judge import PartVerdict
    from ..qa.rig import run_spec
    from ..qa.spec import load_spec
    from ..qa.store import store_batch
    from ..report.qa_report import check_extras, write_report
    from ..rig.store import LabStore

    spec = load_spec(args.spec)
    if args.report:
        check_extras()                 # the workbook and the PDF: refused before the rig moves
    for name in ("amplitude", "preview"):
        if getattr(args, name, None) is not None:
            raise DamperlabError(f"--{name} does not go with --spec: the spec gives the stroke")

    def said(v: PartVerdict | str, k: int) -> None:
        if isinstance(v, str):
            line = f"part {k}/{len(args.serial)} not judged: {v}"
        else:
            bad = ", ".join(f"{p.target.direction} {p.target.v_mps:g} m/s ({p.margin:+.0f} N)" for p in v.failed)
            line = f"part {k}/{len(args.serial)} {v.serial}: {'PASS' if v.passed else 'FAIL ' + bad}"
        print(f"damperlab rig run: {line}", file=sys.stderr, flush=True)

    with LabStore(args.store, create=True) as store:
        result = run_spec(spec, rig, store, params, dims, args.serial, args.note, after_part=said)
    batch_id = store_batch(args.store, result)
    doc = result.to_dict()
    doc["store"] = {"store": args.store, "batch_id": batch_id}
    if args.report:
        with atomic_folder(args.report, "--report", last=(REGISTRY,)) as tmp:
            files = write_report(tmp, result)
        doc["files"] = {k: str(Path(args.report) / Path(v).name) for k, v in files.items()}
    if args.json:
        emit_json(doc)
    else:
        for p in doc["parts"]:
            print(f"{p['serial']} {'PASS' if p['pass'] else 'FAIL'}")
    return 0
