"""Design representative shim stacks of standard parts that reach a target stiffness k_s (B.6).

Run by hand (it is a design aid, not a test) whenever the damper's port area a_v (D_wp,
D_wp_r, n_v) or shim diameter D_v changes, then copy the best stack into the bundled file:

    .venv/bin/python benchmarks/shimstack_design.py --damper tfx-baseline --direction rebound --target 383.8e3 \
        --clamp 7mm --seat 7.5mm --preload 2.476MPa [--write src/damperlab/params/data/stacks/tfx-baseline-rebound.toml]

The target defaults to Table E.1 (tfx-baseline-thesis) or E.2 (tfx-modified-thesis), which use
--contact line (Appendix B); the bounded sets' stacks use the default distributed contact. A candidate is a
pyramid: n_face shims at the full diameter D_v (thickness t_face) and n_taper shims whose
diameters step down by 1 or 2 mm (thickness t_taper <= t_face), from the standard
thicknesses 0.10-0.30 mm. The closest candidates are printed; --write stores the best.
"""
from __future__ import annotations

import argparse
import itertools

from damperlab.params import load_damper
from damperlab.params.stack import Shim, Stack
from damperlab.physics.shimstack import port_area, stack_stiffness, unit_lift
from damperlab.units import parse_quantity

THICKNESSES_MM = (0.10, 0.15, 0.20, 0.25, 0.30)
TABLE = {("tfx-baseline-thesis", "compression"): (0.848e6, "Table E.1"),
         ("tfx-baseline-thesis", "rebound"): (2.781e6, "Table E.1"),
         ("tfx-modified-thesis", "compression"): (2.331e6, "Table E.2"),
         ("tfx-modified-thesis", "rebound"): (1.765e6, "Table E.2")}
#: the search runs on the fast line-contact model; this many of its best are re-solved with the stack's model
REFINE = 24


def candidates(D_v_mm: float, clamp_mm: float, max_face: int, max_taper: int):
    for step in (1.0, 2.0):
        for tf, tt in itertools.product(THICKNESSES_MM, THICKNESSES_MM):
            if tt > tf:
                continue
            for nf in range(1, max_face + 1):
                for nt in range(0, max_taper + 1):
                    if step == 2.0 and nt == 0:
                        continue             # already produced with step 1
                    dias = [D_v_mm] * nf + [D_v_mm - step * (i + 1) for i in range(nt)]
                    if dias[-1] < 2 * clamp_mm + 2.0:
                        continue
                    yield [(d, tf if i < nf else tt) for i, d in enumerate(dias)]


def describe(c: list[tuple[float, float]]) -> str:
    return ", ".join(f"{d:g}x{t:.2f}" for d, t in c)


def stack_toml(damper: str, direction: str, target: float, table: str, b_mm: float, rp_mm: float,
               c: list[tuple[float, float]], k: float, params, contact: str = "line", preload_mm: float = 0.0,
               preload_note: str = "") -> str:
    dwp = params.D_wp if direction == "compression" else params.D_wp_r
    n_v = int(params.n_v_c if direction == "compression" else params.n_v_r)
    lines = [
        f"# {damper}, {direction} shim stack (Appendix B, Fig. B.1). REPRESENTATIVE: {table} is confidential,",
        f"# so this is a plausible pyramid of standard shims ({describe(c)}; diameter x thickness in mm),",
        f"# designed with benchmarks/shimstack_design.py so that (B.6) gives k_s = {k:.4g} N/m against the",
        f"# published {target:.4g} N/m, with a_v = {n_v} pi D_wp^2 / 4 (4.41) at D_wp = {dwp * 1e3:g} mm of {damper}.",
        f"# The bottom shim's diameter is D_v_{direction[0]} = {c[0][0]:g} mm of the parameter set. Re-run the script",
        "# when D_wp, n_v or D_v change. The first [[shim]] lies on the piston (thesis shim k); the last is",
        "# farthest from it (thesis shim 1).",
        f'description = "{damper} {direction} stack (representative, {table}: k_s = {target:.4g} N/m)"',
        f'source = "representative: designed for damperlab to match {table}"',
        f'clamp_radius = {{ value = {b_mm:g}, unit = "mm", source = "representative: clamp of {2 * b_mm:g} mm diameter" }}',
        f'seat_radius = {{ value = {rp_mm:g}, unit = "mm", source = "representative: inner edge of the ports; dp acts from here to r_k" }}',
        f'contact = "{contact}"' + ('   # Appendix B\'s line contacts (B.1)' if contact == "line" else
                                    '   # unilateral contact at many radii: shims never pass through each other'),
        *([f'preload = {{ value = {preload_mm:.4g}, unit = "mm", source = "{preload_note}" }}'] if preload_mm > 0 else []),
        'E = { value = 206, unit = "GPa", source = "typical carbon spring steel (C75S / SAE 1074-1095 strip)" }',
        'nu = { value = 0.30, unit = "1", source = "typical carbon spring steel" }',
        ""]
    for i, (d, t) in enumerate(c):
        lines += ["[[shim]]" + ("   # on the piston: the valve shim, diameter D_v" if i == 0 else ""),
                  f'radius = "{d / 2:g} mm"', f'thickness = "{t:.2f} mm"', ""]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--damper", required=True, help="damper set giving a_v (4.41) and D_v")
    ap.add_argument("--direction", choices=("compression", "rebound"), required=True)
    ap.add_argument("--target", type=float, help="k_s in N/m (default: Table E.1 / E.2)")
    ap.add_argument("--clamp", required=True, help="clamp radius b, e.g. 9mm")
    ap.add_argument("--seat", required=True, help="seat radius r_p, e.g. 10.5mm")
    ap.add_argument("--max-face", type=int, default=14)
    ap.add_argument("--max-taper", type=int, default=6)
    ap.add_argument("--show", type=int, default=8)
    ap.add_argument("--write", metavar="PATH", help="write the best stack as a stack TOML file")
    ap.add_argument("--contact", choices=("distributed", "line"), default="distributed",
                    help="contact model of the written stack (default distributed; the thesis sets use line)")
    ap.add_argument("--preload", metavar="DP", help="cracking pressure of a dished seat, e.g. 2.476MPa: the "
                    "written stack gets the dish height that gives it (physics.shimstack.preload_pressure)")
    a = ap.parse_args()
    params = load_damper(a.damper)
    target, table = (a.target, "the target") if a.target else TABLE[(params.name, a.direction)]
    a_v = port_area(params, a.direction)
    D_v = (params.D_v_c if a.direction == "compression" else params.D_v_r) * 1e3
    b = parse_quantity(a.clamp, expected="length", default_unit="m")
    rp = parse_quantity(a.seat, expected="length", default_unit="m")
    found = []
    for c in candidates(D_v, b * 1e3, a.max_face, a.max_taper):
        k = stack_stiffness(Stack(b, rp, tuple(Shim(d / 2e3, t / 1e3) for d, t in c), contact="line"), a_v)
        found.append((abs(k / target - 1.0) + 0.001 * len(c), k, c))
    found.sort(key=lambda f: f[0])
    if a.contact != "line":                  # re-solve the best with the stack's own contact model
        found = [(abs(k / target - 1.0) + 0.001 * len(c), k, c) for k, c in
                 ((stack_stiffness(Stack(b, rp, tuple(Shim(d / 2e3, t / 1e3) for d, t in c), contact=a.contact), a_v), c)
                  for _, _, c in found[:REFINE])]
        found.sort(key=lambda f: f[0])
    print(f"{params.name} {a.direction}: a_v = {a_v:.5g} m2, D_v = {D_v:g} mm, target k_s = {target:.4g} N/m")
    for _, k, c in found[:a.show]:
        print(f"  k_s = {k:.4e} N/m ({100 * (k / target - 1):+.2f} %), {len(c)} shims: {describe(c)}")
    if a.write:
        _, k, c = found[0]
        h, note = 0.0, ""
        if a.preload:
            dp_pre = parse_quantity(a.preload, expected="pressure", default_unit="Pa")
            best = Stack(b, rp, tuple(Shim(d / 2e3, t / 1e3) for d, t in c), contact=a.contact)
            h = dp_pre * unit_lift(best) * 1e3
            note = (f"representative: dished seat, cracking pressure {dp_pre / 1e6:.4g} MPa "
                    "(scripts/choose_bounded_baseline.py)")
        with open(a.write, "w", encoding="utf-8") as f:
            f.write(stack_toml(params.name, a.direction, target, table, b * 1e3, rp * 1e3, c, k, params,
                               a.contact, h, note))
        print(f"wrote {a.write}")


if __name__ == "__main__":
    main()
