"""What sets the force-velocity lag and the look-up-table vs physical ride difference (issue 11, Section 6.3).

For each candidate the thesis names or a damper designer would suspect, one parameter of the ride set-up
(tfx-baseline-thesis at n_c = 20, as ridden) is swept over a plausible range and the script measures:

- the lag: the phase of the force's fundamental behind the (negated) velocity's, 1 Hz full stroke;
- the CVP loop: at |v| = 0.1 m/s the force while decelerating minus the force while accelerating,
  relative to their mean (rebound side), 2 Hz full stroke;
- with --ride, for the strongest candidates: the look-up-table (PVP) damper against the physical damper on
  the D road at 30 km/h (Table 6.4), RMS sprung acceleration and maximum stroke, in percent.

Candidates: the emulsion's gas fraction f_v, the dead volume V_r_dead, the oil's (and tube's) compliance
beta_l, the bleed setting n_c, and the bounded valve law (tfx-baseline). Shim inertia and valve
dynamics are not in the model (the lift follows (B.6) quasi-statically), so they are not swept.
Writes hysteresis_study.csv and hysteresis_study.png into --out (default: the current folder).
Run: python scripts/hysteresis_study.py [--ride] [--out DIR]
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

from damperlab.analysis.hysteresis import LABELS, SCALE, SWEEPS, lag_deg, loop_width
from damperlab.params import load_damper
from damperlab.vehicle.compare import ride_difference

def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ride", action="store_true")
    ap.add_argument("--out", default=".")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = load_damper("tfx-baseline-thesis").replace(n_c=20.0)
    rows = []
    for key, values in SWEEPS.items():
        for val in values:
            p = base.replace(**{key: val})
            rows.append({"parameter": key, "value": val, "lag_deg": lag_deg(p), "loop_rel": loop_width(p)})
            print(f"{key} = {val:g}: lag {rows[-1]['lag_deg']:.2f} deg, loop {100 * rows[-1]['loop_rel']:.1f} %",
                  flush=True)
    bounded = load_damper("tfx-baseline").replace(n_c=20.0)
    rows.append({"parameter": "bounded set", "value": 20.0, "lag_deg": lag_deg(bounded), "loop_rel": loop_width(bounded)})
    print(f"tfx-baseline n_c = 20: lag {rows[-1]['lag_deg']:.2f} deg, loop {100 * rows[-1]['loop_rel']:.1f} %")
    if args.ride:
        for label, p in (("tfx-baseline-thesis n_c=20", base), ("f_v = 15 %", base.replace(f_v=0.15)),
                         ("V_r_dead = 80 cm3", base.replace(V_r_dead=80e-6)),
                         ("tfx-baseline n_c=20", bounded)):
            acc, stroke = ride_difference(p)
            print(f"ride D road 30 km/h, {label}: LUT - physical: RMS sprung acc {acc:+.1f} %, max stroke {stroke:+.1f} %",
                  flush=True)
    with (out / "hysteresis_study.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    from damperlab.plotting import pyplot, save
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.6), sharey=True)
    for ax, key in zip(axes, SWEEPS):
        sel = [r for r in rows if r["parameter"] == key]
        ax.plot([r["value"] * SCALE[key] for r in sel], [r["lag_deg"] for r in sel], "o-")
        ax.set_xlabel(LABELS[key])
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("force lag behind velocity, 1 Hz [deg]")
    fig.suptitle("tfx-baseline-thesis at n_c = 20: what sets the force-velocity lag")
    fig.tight_layout()
    save(fig, out / "hysteresis_study.png")


if __name__ == "__main__":
    main()
