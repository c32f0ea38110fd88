"""Demo section: the shim stacks of the demo's damper (default: the TFX dampers), composition to k_s (Appendix B)."""
from __future__ import annotations

import dataclasses

from ..conventions import Direction
from ..params import list_dampers, load_damper
from ..params.stack import Stack, params_stack
from ..physics.shimstack import port_area, resolve_stiffness, solve_stack
from ..physics.shimstack_large import stack_large_deflection
from ..plotting import MICRO_M, plot_large_deflection, save
from .demo import display_name, file_part, is_default

# k_s of the thesis (Tables E.1 and E.2), N/m
THESIS_K_S = {("tfx-baseline-thesis", "compression"): 0.848e6, ("tfx-baseline-thesis", "rebound"): 2.781e6,
              ("tfx-modified-thesis", "compression"): 2.331e6, ("tfx-modified-thesis", "rebound"): 1.765e6,
              # the bounded representative sets: the stiffness scripts/choose_bounded_baseline.py chose, and the
              # modified damper's by the ratios of Tables E.2/E.1
              ("tfx-baseline", "compression"): 119.5e3, ("tfx-baseline", "rebound"): 383.8e3,
              ("tfx-modified", "compression"): 328.5e3, ("tfx-modified", "rebound"): 243.6e3}
# pressure differences for the figures: rebound peak of Section 5.4 (about 4.8 MPa), a firm compression
FIGURE_DP = {"compression": 2.0e6, "rebound": 4.8e6}


def damper_stack(params, direction: Direction) -> tuple[Stack, str]:
    """The damper's own [stack.*] table, else the bundled representative stack file of that name."""
    stack = params_stack(params, direction)
    if stack is not None:
        return stack, f"[stack.{direction}] of {params.name}"
    return Stack.from_file(f"{params.name}-{direction}"), f"bundled stacks/{params.name}-{direction}.toml"


def _geometry(stack: Stack) -> tuple[float, float, float]:
    """What the large-deflection estimate depends on: b/a, r_p/a and nu of the bottom shim (rounded)."""
    a = stack.shims[0].radius
    return round(stack.clamp_radius / a, 6), round(stack.seat_radius / a, 6), round(stack.nu, 6)


def section(report, quick: bool = False, params=None) -> None:
    """Stacks of *params* (default: the bundled tfx-baseline against tfx-modified) and their k_s (B.6)."""
    default = is_default(params)
    label = None if default else display_name(params)
    report.section(
        "Shim stacks: from composition to stiffness (Appendix B)",
        "Each shim is an annular Kirchhoff plate clamped at the clamp radius b and free at its outer radius; "
        "consecutive shims touch in a line at the outer radius of the smaller one (Appendix B; damperlab's default "
        "adds unilateral contact at many radii so that no shim passes through another) and the bottom shim carries "
        "the pressure difference dp from the seat radius r_p to its edge (Talbott & Starkey, (B.1)-(B.5)). "
        "The bottom-shim tip lift is linear in dp, y = dp a_v / k_s (B.6). The thesis' stack compositions "
        "(Tables E.1, E.2) are confidential: the stacks below are representative compositions of standard "
        "shims designed to reproduce the published stiffnesses with the damper's port areas a_v (4.41)."
        + ("" if default else f" Here the stacks are those of the damper {label}, beside the bundled "
                              "baseline's."))
    rows, large, bulges = [], [], []
    if default:
        dampers = [load_damper(d) for d in ("tfx-baseline", "tfx-modified", "tfx-baseline-thesis",
                                             "tfx-modified-thesis") if d in list_dampers()]
    else:
        dampers = [params]
    numbers: list[str] = []
    for damper in dampers:
        name = damper.name if default else str(label)
        for direction in Direction:
            if default:
                stack, origin = damper_stack(damper, direction)
                ref = THESIS_K_S[(name, direction)]
            else:
                given = params_stack(damper, direction)
                if given is None:         # k_s given as a number: nothing to draw
                    numbers.append(f"k_s_{direction.suffix} = {resolve_stiffness(damper, direction) / 1e6:.4g} MN/m")
                    continue
                stack, origin = given, f"[stack.{direction}] of {name}"
                ref = resolve_stiffness(load_damper("tfx-baseline"), direction)
            a_v = port_area(damper, direction)
            sol = solve_stack(stack, FIGURE_DP[direction])
            k_s = sol.stiffness(a_v)
            t_k = stack.shims[0].thickness
            dp_limit = k_s * t_k / a_v           # lift = one bottom-shim thickness (Section 7.2)
            rows.append((name, direction, stack.k, f"{stack.shims[0].radius * 2e3:g} x {t_k * 1e3:.2f}",
                         stack.clamp_radius * 1e3, stack.seat_radius * 1e3, a_v * 1e6, k_s / 1e6, ref / 1e6,
                         f"{100 * (k_s / ref - 1):+.2f} %", dp_limit / 1e6, origin))
            est = stack_large_deflection(stack, points=16 if quick else 31)
            large.append((name, direction, est, dp_limit, _geometry(stack)))
            if stack.contact == "line" and sol.overlaps.size and (damper is dampers[0] or damper.name ==
                                                                   "tfx-baseline-thesis"):
                # the thesis' line contacts let the bottom shim bulge through the next: draw the same stack with
                # distributed contact instead, and say by how much the line model differs
                dist = solve_stack(dataclasses.replace(stack, contact="distributed"), FIGURE_DP[direction])
                bulges.append(f"{name} {direction}: {sol.overlaps.max() * 1e6:.1f} {MICRO_M} at {sol.dp / 1e6:g} MPa "
                              f"({100 * sol.overlaps.max() / sol.tip_deflection:.0f} % of the tip lift); with "
                              f"distributed contact {dist.overlaps.max() * 1e9:.2g} nm and k_s "
                              f"{100 * (dist.stiffness(a_v) / k_s - 1):+.1f} %")
                sol = dist
            if damper is dampers[0] or damper.name == "tfx-baseline-thesis":
                png = save(sol.plot(), report.figure_path(f"shimstack_{file_part(damper.name)}_{direction}.png"),
                           dpi=120)
                report.figure(png, f"{name}, {direction} stack at dp = {sol.dp / 1e6:g} MPa: deformed mid-planes "
                                   f"at their stack heights (like Fig. B.2; thick line = clamp radius b) and the "
                                   f"deflection w(r) of every shim, {sol.stack.contact} contact"
                                   + (" (the set's k_s uses Appendix B's line contacts)" if stack.contact == "line"
                                      else "") + ". Bottom-shim lift "
                                   f"{sol.tip_deflection * 1e6:.1f} {MICRO_M} = {sol.lift_ratio():.2f} of its thickness.")
    if numbers:
        report.paragraph(f"{label} gives its stiffness as a number, not as a shim stack: "
                         + "; ".join(numbers) + ". There is no composition to solve or draw for that direction.",
                         note=True)
    if rows:
        ref_head = "k_s thesis / chosen [MN/m]" if default else "k_s tfx-baseline [MN/m]"
        report.table(["damper", "direction", "shims", "bottom shim D x t [mm]", "b [mm]", "r_p [mm]", "a_v [mm2]",
                      "k_s computed [MN/m]", ref_head, "deviation" if default else "change", "dp at lift = t_k [MPa]", "stack"],
                     rows, caption=("Stack stiffness k_s (B.6): the -thesis sets against Tables E.1 / E.2 (line "
                                    "contacts), the bounded sets against the stiffness "
                                    "scripts/choose_bounded_baseline.py chose (distributed contact)" if default else
                                    "Stack stiffness k_s (B.6) against the bundled baseline's stack of the same "
                                    "direction")
                     + "; the linear theory holds for lifts up to about one bottom-shim thickness (Section 7.2)")
    if bulges:
        report.paragraph(
            "The line contacts of (B.1) let the pressure-loaded bottom shim bulge into the shim above inside their "
            "contact radius (" + "; ".join(bulges) + "). A real stack touches there too: damperlab's default "
            "contact model (physics.shimstack_contact) keeps every shim below the one above it with unilateral "
            "ring contacts at many radii, and the figures draw those shapes. The -thesis stacks keep `contact = "
            "\"line\"`, the thesis' model with which they reproduce Tables E.1/E.2; "
            "`damperlab shimstack --json` reports the interpenetration as max_interpenetration_m.")
    report.section(
        "Large shim deflections: where the linear theory stops (Section 7.2)",
        "Appendix B's plate equations are linear and, by Section 7.2, valid for tip lifts up to about one shim "
        "thickness; a simulation warns once when the lift exceeds the bottom shim's thickness. To put a number on "
        "it, damperlab.physics.shimstack_large solves the axisymmetric von Karman equations of the bottom shim "
        "(same clamp, free edge and pressure annulus, with the membrane forces of a moderately large deflection; "
        "checked against an independent energy minimisation in the tests). The hoop compression of the lifted "
        "rim stiffens the shim, so the linear theory overestimates the lift. The estimate depends only on b/a, "
        "r_p/a and nu; for a stack it applies the bottom shim's ratio at the same y/t_k (an estimate: the upper "
        "shims are loaded at their rims, hoop buckling and shim-to-shim contact are not modelled).")
    if not large:
        report.paragraph(f"{label} has no shim stack, so there is no bottom shim to estimate.", note=True)
        return
    curves: dict[tuple, tuple] = {}          # the estimate depends on b/a, r_p/a, nu only: one line per geometry
    for n, d, e, _, geom in large:
        names = curves.get(geom, (e, []))[1] + [f"{n} {d}"]
        curves[geom] = (e, names)
    png = save(plot_large_deflection(
        [dataclasses.replace(e, label=f"b/a = {g[0]:.2f}, r_p/a = {g[1]:.2f}, nu = {g[2]:g}: " + ", ".join(names))
         for g, (e, names) in curves.items()]), report.figure_path("shimstack_large_deflection.png"), dpi=120)
    whose = "the four bundled stacks" if default else f"the stacks of {label}"
    report.figure(png, "Linear overestimate of the bottom-shim lift against the true lift ratio y/t_k for the "
                       f"bottom shims of {whose} (von Karman, axisymmetric); shims of the same "
                       "b/a, r_p/a and nu share one curve whatever their thickness and modulus.")
    report.table(["damper", "direction", "y/t_k at 5 % error", "y/t_k at 10 % error", "error at y = t_k",
                  "dp at linear y = t_k [MPa]"],
                 [(n, d, f"{e.lift_at_error(0.05):.2f}", f"{e.lift_at_error(0.10):.2f}",
                   f"{100 * e.error_at_lift(1.0):.1f} %", f"{dpl / 1e6:.3g}") for n, d, e, dpl, _ in large],
                 caption="When the linear shim theory stops: lift ratios at which it overestimates the lift by 5 % "
                         "and 10 %, and its error at one thickness (Section 7.2)")
