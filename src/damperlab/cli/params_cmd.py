"""``damperlab params list|show|diff|export|check``: the bundled parameter sets, their resolved values, and whether
they are physical."""
from __future__ import annotations

import argparse
import sys

from ..params import adjusters, damper_type, describe_units, find_set, list_dampers, load_damper, parse_set_option

# the stacks' k_s (B.6) comes from the plate mechanics, which import neither numba nor scipy: loaded with the
# module, so every params subcommand reads a set's k_s (export --set once said they were not loaded)
from ..physics import shimstack  # noqa: F401  (registers the k_s solver with the loader)
from .common import emit_json, settings_used, table


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("params", help="list, show, compare and export damper parameter sets")
    psub = p.add_subparsers(dest="params_command", metavar="ACTION")
    psub.required = True
    lp = psub.add_parser("list", help="list the bundled damper sets with their damper type")
    lp.add_argument("--json", action="store_true", help="a JSON list of objects with name, type, version, description")
    lp.set_defaults(func=run_list)
    sp = psub.add_parser("show", help="print a resolved set (SI units, angles in rad)")
    sp.add_argument("damper", metavar="NAME_OR_PATH", help="a bundled set or a set file")
    sp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a value (units allowed, e.g. --set 'p_gas0=14 bar')")
    sp.add_argument("--json", action="store_true",
                    help="one JSON object: the values in SI units, and under \"adjusters\" each adjuster's "
                         "range (min, max, firm end, unit, label)")
    sp.add_argument("--derived", action="store_true",
                    help="add the values the damper's model derives from the set (areas A_c, A_rod, a_v, the gas "
                         "volume V_gas0, ...); this loads the model, about a second")
    sp.set_defaults(func=run_show)
    dp = psub.add_parser("diff", help="show the values that differ between two sets")
    dp.add_argument("a", metavar="NAME_OR_PATH", help="the first set")
    dp.add_argument("b", metavar="NAME_OR_PATH", help="the second set")
    dp.add_argument("--derived", action="store_true", help="compare the model's derived values too (loads the model)")
    dp.set_defaults(func=run_diff)
    ep = psub.add_parser("export", help="write a set with its shim-stack files into a folder, ready to edit",
                         description="Write DIR/NAME.toml (values in mm, bar, deg or SI, with their sources) and "
                                     "DIR/stacks/NAME-DIRECTION.toml for each shim stack, which the set refers to. "
                                     "`damperlab params show DIR/NAME.toml` and every --damper read it back.")
    ep.add_argument("damper", metavar="NAME_OR_PATH", help="a bundled set or a set file")
    ep.add_argument("folder", metavar="DIR", help="the folder to write into (created when missing)")
    ep.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a value before writing (units allowed, e.g. --set 'p_gas0=14 bar')")
    ep.add_argument("--name", default=None, help="the new set's name and file stem (default: the set's name)")
    ep.add_argument("--force", action="store_true",
                    help="replace files damperlab did not write; an input of the command is never overwritten")
    ep.set_defaults(func=run_export)
    cp = psub.add_parser("check", help="is the damper physical? drive the set as a dyno would and judge it",
                         description="Drive the set as a dyno would (a 1 m/s full-stroke sine, low-speed PVPs, a "
                                     "10 mm stroke and hold, hard cavitation, every adjuster across its range) and "
                                     "print each check of issue 23 with its verdict, its figure and its rule "
                                     "(damperlab.analysis.plausibility). Exits with status 4 when a check fails.")
    cp.add_argument("damper", metavar="NAME_OR_PATH", help="a bundled set or a set file")
    cp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a value before checking (units allowed, e.g. --set 'p_gas0=14 bar')")
    cp.add_argument("--json", action="store_true", help="one JSON object: the set, passed, and the checks")
    cp.set_defaults(func=run_check)


def run_list(args: argparse.Namespace) -> int:
    rows = []
    for name in list_dampers():
        # read from the files' [meta] only: loading a set imports its model (numba); every bundled set is
        # loaded and validated by the test suite (tests/test_core_params.py)
        meta = find_set(name)[1].get("meta", {})
        rows.append({"name": name, "type": damper_type(name), "version": meta.get("version"),
                     "description": meta.get("description", "")})
    if getattr(args, "json", False):
        emit_json(rows)
        return 0
    print(table([(r["name"], r["type"], "?" if r["version"] is None else f"v{r['version']}", r["description"])
                 for r in rows], ("name", "type", "version", "description"), numbers=False))
    return 0


def _resolved(name: str, sets: list[str], derived: bool):
    # the model's derived values need the model (numba), loaded only when asked for
    params = load_damper(name, parse_set_option(sets))
    if not derived:
        return params, {k: v for k, v in params.to_dict().items() if v is not None}
    from ..models.derived import resolved_values
    return params, resolved_values(params)


def run_show(args: argparse.Namespace) -> int:
    params, values = _resolved(args.damper, args.set, getattr(args, "derived", False))
    if args.json:
        named = {k.name: getattr(params, k.name) for k in params.schema.keys if k.choices and k.name in values}
        emit_json({"type": params.type, **values, **named,
                   "adjusters": {k: a.as_dict() for k, a in adjusters(params).items()}})
        return 0
    units = describe_units(params.type)
    print(f"# {params.name} ({params.type})")
    rows = []
    for key in params.schema.keys:
        if key.name in values and key.choices:          # a typed option by its name
            rows.append((key.name, getattr(params, key.name), "", params.sources.get(key.name, "")))
        elif key.name in values:
            rows.append((key.name, format(values[key.name], ".6g"), units[key.name], params.sources.get(key.name, "")))
    print(table(rows, ("key", "value", "unit", "source"), numbers=False))
    adj = adjusters(params)
    if adj:
        print()
        print(table([(k, params.settings.get(k, "-"), a.min, a.max, a.firm, a.unit, a.label) for k, a in adj.items()],
                    ("adjuster", "setting", "min", "max", "firm", "unit", "label"), numbers=False))
    return 0


def run_export(args: argparse.Namespace) -> int:
    from ..params.export import export_set
    params = load_damper(args.damper, parse_set_option(args.set))
    meta = find_set(args.damper)[1].get("meta", {})
    description = str(meta.get("description", "")) if isinstance(meta, dict) else ""
    if args.set:
        description = f"{description} (with --set {', '.join(args.set)})".strip()
    written = export_set(params, args.folder, name=args.name, description=description)
    # stdout lists the files written (for scripts); the settings the set now holds go to stderr
    print(f"{settings_used(params)} (written to [settings])", file=sys.stderr)
    for path in written:
        print(path)
    return 0


def run_check(args: argparse.Namespace) -> int:
    from ..analysis.plausibility import check_set
    from ..fit.verdict import EXIT_FAILED
    params = load_damper(args.damper, parse_set_option(args.set))
    checks = check_set(params)
    passed = all(c.passed for c in checks)
    if args.json:
        emit_json({"damper": params.name, "settings": settings_used(params), "passed": passed,
                   "checks": [c.to_dict() for c in checks]})
    else:
        print(f"# {params.name} ({params.type}), {settings_used(params)}: "
              f"{sum(c.passed for c in checks)} of {len(checks)} checks pass")
        print(table([(c.name, "pass" if c.passed else "FAIL", f"{c.figure:.4g} {c.unit}".strip(), c.rule, c.detail)
                     for c in checks], ("check", "verdict", "figure", "rule", "where"), numbers=False))
    return 0 if passed else EXIT_FAILED


def run_diff(args: argparse.Namespace) -> int:
    derived = getattr(args, "derived", False)
    pa, a = _resolved(args.a, [], derived)
    pb, b = _resolved(args.b, [], derived)
    a["type"], b["type"] = pa.type, pb.type
    units = {**describe_units(pb.type), **describe_units(pa.type)}
    rows = [(k, a.get(k), b.get(k)) for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    if not rows:
        print("the two sets are identical")
        return 0
    def cell(v: object) -> str:
        return "-" if v is None else format(v, ".6g") if isinstance(v, float) else str(v)
    print(table([(k, cell(va), cell(vb), units.get(k, ""))
                 for k, va, vb in rows], ("key", pa.name, pb.name, "unit"), numbers=False,
                colalign=("left", "right", "right", "left")))
    return 0
