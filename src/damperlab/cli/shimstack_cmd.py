"""``damperlab shimstack``: deflect a shim stack (Appendix B) and report lift, forces and k_s."""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..conventions import Direction
from ..errors import DamperlabError
from ..units import parse_quantity
from .common import emit_json, table


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("shimstack", help="deflect a shim stack (Appendix B): tip lifts, contact forces, k_s",
                       description="Solve the Talbott & Starkey shim-stack model (Appendix B) for one "
                                   "pressure difference. The source is a stack TOML file, a bundled stack "
                                   "(e.g. tfx-baseline-compression) or a damper set with [stack.*] tables.")
    p.add_argument("source", metavar="STACK_FILE_OR_DAMPER",
                   help="stack TOML file, bundled stack name, or damper set (name or TOML) with a stack")
    p.add_argument("--direction", choices=[d.value for d in Direction], default=Direction.COMPRESSION.value,
                   help="which stack of a damper set (default: compression); ignored for stack files")
    p.add_argument("--dp", required=True, metavar="PA",
                   help="pressure difference across the bottom shim, Pa or with a unit ('20 bar', '2 MPa')")
    p.add_argument("--port-area", metavar="M2",
                   help="summed port area a_v for k_s (B.6), m2 or with a unit ('42.4 mm2'); "
                        "taken from the damper (4.41) when the source is a damper set")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a damper parameter (damper sources only)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--plot", metavar="OUT.png", help="draw the deformed mid-planes (like Fig. B.2)")
    p.add_argument("--large-deflection", action="store_true",
                   help="also estimate the error of the linear theory at this lift from a von Karman solve of "
                        "the bottom shim (Section 7.2); adds about 0.1 s")
    p.set_defaults(func=run)


def _is_damper_file(path: Path) -> bool:
    from ..params.stackfile import read_stack_file
    return "parameters" in read_stack_file(path, str(path))


def load_source(source: str, direction: str, sets: list[str]):
    """(Stack, port area or None, description of the source) for the CLI's STACK_FILE_OR_DAMPER."""
    from ..params import list_dampers, load_damper, parse_set_option
    from ..params.stack import Stack, params_stack
    from ..params.stackfile import list_bundled_stacks
    from ..physics.shimstack import port_area

    p = Path(source)
    is_damper = (p.is_file() and _is_damper_file(p)) or (not p.exists() and source in list_dampers())
    if is_damper:
        params = load_damper(source, parse_set_option(sets))
        stack = params_stack(params, direction)
        if stack is None:
            k = params.k_s_c if direction == "compression" else params.k_s_r
            raise DamperlabError(f"damper {source}: no [stack.{direction}] table; it gives "
                                 f"k_s_{direction[0]} = {k:g} N/m directly (see README, 'Shim stacks')")
        return stack, port_area(params, direction), f"damper {params.name}, {direction}"
    if sets:
        raise DamperlabError(f"--set applies to damper sets only; {source!r} is a stack file")
    if not p.exists() and source not in list_bundled_stacks() and not source.endswith(".toml"):
        raise DamperlabError(f"{source!r} is neither a file, a bundled stack ({', '.join(list_bundled_stacks())}) "
                             f"nor a bundled damper ({', '.join(list_dampers())})")
    stack = Stack.from_file(source)
    return stack, None, f"stack file {source}"


def run(args: argparse.Namespace) -> int:
    from ..physics.shimstack import solve_stack

    if args.plot:
        from ..plotting import check_figure_path
        check_figure_path(args.plot)          # before the solve, not after it
    dp = parse_quantity(args.dp, name="--dp", expected="pressure", default_unit="Pa")
    if not dp > 0.0:
        raise DamperlabError(f"--dp = {args.dp}: the pressure difference must be > 0 Pa (it lifts the stack)")
    stack, a_v, what = load_source(args.source, args.direction, args.set)
    if args.port_area is not None:
        a_v = parse_quantity(args.port_area, name="--port-area", expected="area", default_unit="m2")
        if not (math.isfinite(a_v) and a_v > 0.0):
            raise DamperlabError(f"--port-area = {args.port_area}: the port area must be > 0 m2")
    sol = solve_stack(stack, dp)
    large = _large_deflection(stack, sol.lift_ratio()) if args.large_deflection else None
    if args.plot:
        from ..plotting import save
        save(sol.plot(), args.plot, dpi=120, tight=False)
    if args.json:
        out = sol.to_dict(a_v)
        out["source"] = what
        if large is not None:
            out["large_deflection"] = large
        if args.plot:
            out["plot"] = str(Path(args.plot))
        emit_json(out)
        return 0
    k = stack.k
    print(f"# {what}: {stack.label} ({k} shims, b = {stack.clamp_radius * 1e3:g} mm, "
          f"r_p = {stack.seat_radius * 1e3:g} mm, E = {stack.E / 1e9:g} GPa, nu = {stack.nu:g})")
    print(f"# dp = {dp:.6g} Pa; file order, shim 1 lies on the piston (thesis numbering in brackets)")
    rows = [(f"{j + 1} ({k - j})", format(s.radius * 1e3, ".4g"), format(s.thickness * 1e3, ".3g"),
             format(sol.tip_deflections[j] * 1e6, ".5g"),
             format(sol.contact_forces[j - 1], ".4g") if j > 0 else f"(dp: {sol.pressure_force:.4g})")
            for j, s in enumerate(stack.shims)]
    print(table(rows, ("shim", "radius mm", "t mm", "tip lift um", "contact below N"), numbers=False,
                colalign=("right",) * 5))
    print(f"tip deflection of the bottom shim y = {sol.tip_deflection:.6g} m "
          f"({sol.lift_ratio():.3g} x its thickness)")
    if a_v is not None:
        print(f"stiffness k_s = dp a_v / y = {sol.stiffness(a_v):.6g} N/m  (B.6, a_v = {a_v:.6g} m2)")
    else:
        print("stiffness k_s: give --port-area (a_v of (4.41)) for a bare stack file")
    if large is not None:
        err = large["linear_overestimate_at_this_lift"]
        print("large deflection (von Karman, bottom shim): the linear theory overestimates the lift by "
              + (f"{100 * err:.1f} % at this dp" if err is not None else "an unknown amount (lift beyond 5 t)")
              + f"; 5 % at y = {large['lift_over_thickness_at_5pct_error']:.2f} t, "
                f"10 % at y = {large['lift_over_thickness_at_10pct_error']:.2f} t")
    if args.plot:
        print(f"plot: {args.plot}")
    return 0


def _large_deflection(stack, linear_ratio: float) -> dict:
    """Section 7.2 estimate for the CLI: the bottom shim's von Karman lift against the linear one."""
    from ..physics.shimstack_large import stack_large_deflection
    limit = 5.0                               # sweep of linear lifts up to 5 t; beyond, solve_bvp continuation is slow
    est = stack_large_deflection(stack, max_linear_ratio=max(3.0, min(limit, 1.05 * linear_ratio)), points=31)
    out = est.summary()
    out["linear_overestimate_at_this_lift"] = est.error_at_linear_lift(linear_ratio) if linear_ratio <= est.linear[-1] \
        else None
    return out
