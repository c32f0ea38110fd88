"""The crossover (ring) shim in a PVP: tfx-baseline against the same damper with a two-stage rebound stack (issue 11).

examples/tfx-baseline-crossover.toml is tfx-baseline with its rebound stack rebuilt around a crossover shim
(stacks/tfx-baseline-rebound-crossover.toml): the face shim lifts alone off the dished seat until its rim has
deflected by the crossover's thickness, then the stack above takes load too (physics.shimstack_contact). The
script simulates full-stroke sines (bleed closed) at peak speeds of 0.02-1 m/s, prints the rebound PVP of both
and the local exponent n of F ~ v^n, and draws them with the knee pressures' speeds marked.
Run: python scripts/crossover_pvp.py [--out crossover_pvp.png]  (about a minute)
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from damperlab.excitation import Sine
from damperlab.params import load_damper
from damperlab.params.stack import params_stack
from damperlab.physics.shimstack import preload_pressure
from damperlab.physics.shimstack_contact import two_stage_lift
from damperlab.solve import simulate

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "tfx-baseline-crossover.toml"
SPEEDS = np.array([0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0])     # m/s, peak speeds


def rebound_pvp(params, speeds=SPEEDS) -> np.ndarray:
    """Rebound peak force less the static force (gas on the rod, tube weight) of full-stroke sines, bleed closed, N.

    The same measure as scripts/plausibility.py: the largest force of the second cycle of a sine whose peak
    speed is *speeds[i]*.
    """
    amp = params.x_max / 2
    p = params.replace(n_c=0.0)
    static = -(p.p_gas0 - p.p_0) * math.pi * p.D_rod ** 2 / 4 + p.m_t * p.g
    return np.array([simulate(p, Sine(v / (2 * math.pi * amp), amp, cycles=2)).last_cycle().F.max() - static
                     for v in speeds])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="crossover_pvp.png")
    a = ap.parse_args()
    base, xo = load_damper("tfx-baseline"), load_damper(EXAMPLE)
    st = params_stack(xo, "rebound")
    ts = two_stage_lift(st)
    print(f"crossover stack: stage 1 lift {ts.u1 * 1e12:.1f} um/MPa, stage 2 {ts.u2 * 1e12:.1f} um/MPa, "
          f"cracking {preload_pressure(st) / 1e6:.2f} MPa, knee at {ts.dp_knee / 1e6:.2f} MPa")
    curves = {"tfx-baseline": rebound_pvp(base), "tfx-baseline-crossover": rebound_pvp(xo)}
    for name, F in curves.items():
        n = np.diff(np.log(F)) / np.diff(np.log(SPEEDS))
        print(f"{name}: " + ", ".join(f"{v:g} m/s {f / 1e3:.2f} kN" for v, f in zip(SPEEDS, F, strict=True)))
        print("  local exponent: " + ", ".join(f"{e:.2f}" for e in n))
    from damperlab.plotting import pyplot, save
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for (name, F), st_ in zip(curves.items(), ("o-", "s-"), strict=True):
        ax.plot(SPEEDS, F / 1e3, st_, label=name)
    annulus = math.pi * (xo.D_c ** 2 - xo.D_rod ** 2) / 4
    for dp, what in ((preload_pressure(st), "cracking"), (ts.dp_knee, "crossover knee")):
        ax.axhline(dp * annulus / 1e3, color="0.5", lw=0.8, ls=":")
        ax.text(0.99, dp * annulus / 1e3, f"{what}: dp = {dp / 1e6:.2f} MPa on the rebound annulus ",
                transform=ax.get_yaxis_transform(), ha="right", va="bottom", fontsize=8, color="0.3")
    ax.set_xlabel("peak piston speed [m/s] (full-stroke sines, bleed closed)")
    ax.set_ylabel("rebound peak force less static force [kN]")
    ax.set_title("Rebound PVP: one-stage stack against a crossover (two-stage) stack", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend()
    print(f"wrote {save(fig, Path(a.out), dpi=120)}")


if __name__ == "__main__":
    main()
