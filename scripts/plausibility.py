"""Measure the plausibility targets of issue 11 for every bundled damper set (the README table).

Targets: (1) Section 5.4: p_r about 4.8 -> 0.4 MPa at 1 Hz full stroke, bleed closed, p_c nearly constant;
(2) the 4 Hz full stroke within +-10 kN; (3) digressive above 0.3 m/s (local exponent of the PVP peak
force against the peak speed below 1, hydraulic part: the static force removed); (4) effective discharge
coefficient <= 1; (5) the bleed acts over its range: from each of n_c = 0, 10, 20, 30, ten more clicks
change the low-speed damping (0.05 m/s full-stroke PVP: rebound peak minus compression peak) by >= 5 %;
(6) the ride (B road, 50 km/h, n_c = 20, seeds 1-3, 1 km) at the 4.34 kN*s/m of (6.21) (--ride; slow).
Run: python scripts/plausibility.py [--ride] [NAME ...]
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from damperlab.excitation import Sine
from damperlab.params import list_dampers, load_damper
from damperlab.solve import simulate


def peak_run(p, v_peak: float):
    a = p.x_max / 2
    return simulate(p, Sine(v_peak / (2 * math.pi * a), a, cycles=2)).last_cycle()


def measure(name: str, ride: bool) -> dict:
    p = load_damper(name)
    closed = p.replace(n_c=0.0)
    out: dict = {"set": name, "loss_model": p.loss_model}
    r1 = simulate(closed, Sine(1.0, p.x_max / 2, cycles=2)).last_cycle()
    out["p_r_1Hz_MPa"] = (r1.p_r.max() / 1e6, r1.p_r.min() / 1e6)
    out["p_c_span_rel"] = (r1.p_c.max() - r1.p_c.min()) / (r1.p_r.max() - r1.p_r.min())
    r4 = simulate(closed, Sine(4.0, p.x_max / 2, cycles=2)).last_cycle()
    out["F_4Hz_kN"] = (r4.F.min() / 1e3, r4.F.max() / 1e3)
    static = -(p.p_gas0 - p.p_0) * math.pi * p.D_rod ** 2 / 4 + p.m_t * p.g
    speeds = np.array([0.3, 0.6, 1.0])
    reb, comp, cds = [], [], [r1.summary()["cd_max"], r4.summary()["cd_max"]]
    for v in speeds:
        r = peak_run(closed, v)
        reb.append(r.F.max() - static)
        comp.append(static - r.F.min())
        cds.append(r.summary()["cd_max"])
    out["exponent_reb"] = tuple(np.diff(np.log(reb)) / np.diff(np.log(speeds)))
    out["exponent_comp"] = tuple(np.diff(np.log(comp)) / np.diff(np.log(speeds)))
    out["cd_max"] = max(cds)
    low = {}
    for n_c in (0, 10, 20, 30, 40):
        r = peak_run(p.replace(n_c=float(n_c)), 0.05)
        low[n_c] = r.F.max() - r.F.min()
    out["bleed_step_pct"] = tuple(100 * abs(low[n + 10] - low[n]) / low[n] for n in (0, 10, 20, 30))
    if ride:
        from damperlab.vehicle.dampers import PhysicalDamper
        from damperlab.vehicle.halfbike import HalfBike
        from damperlab.params.vehicle import load_vehicle
        from damperlab.vehicle.ride import ride as ride_fn
        from damperlab.vehicle.roads import IsoRoad
        bike = HalfBike(load_vehicle("bmw-r1200gs-adventure"))
        dmp = PhysicalDamper(p.replace(n_c=20.0))
        out["ride_d_eq_kNspm"] = float(np.mean([ride_fn(bike, IsoRoad("B", 1000.0, s), 50 / 3.6, dmp, progress=False)
                                               .metrics["equivalent_damping_nspm"] for s in (1, 2, 3)])) / 1e3
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*")
    ap.add_argument("--ride", action="store_true")
    args = ap.parse_args()
    from damperlab.models import model_of
    # the targets are the emulsion mono-tube's (p_r, p_c, the bleed needle): the other types have their own sets
    names = args.names or [n for n in list_dampers() if model_of(load_damper(n)).type == "monotube-emulsion"]
    for name in names:
        m = measure(name, args.ride)
        ok = [0.9 < m["p_r_1Hz_MPa"][0] / 4.8 < 1.1 and 0.8 < m["p_r_1Hz_MPa"][1] / 0.4 < 1.2 and m["p_c_span_rel"] < 0.1,
              max(abs(f) for f in m["F_4Hz_kN"]) <= 10.0,
              max(m["exponent_reb"] + m["exponent_comp"]) < 1.0, m["cd_max"] <= 1.0,
              min(m["bleed_step_pct"]) >= 5.0]
        print(f"{name} ({m['loss_model']}):")
        print(f"  (1) 1 Hz p_r {m['p_r_1Hz_MPa'][0]:.2f} -> {m['p_r_1Hz_MPa'][1]:.2f} MPa, p_c span "
              f"{100 * m['p_c_span_rel']:.1f} % of p_r's: {'met' if ok[0] else 'NOT met'}")
        print(f"  (2) 4 Hz full stroke F {m['F_4Hz_kN'][0]:.1f} .. {m['F_4Hz_kN'][1]:.1f} kN: {'met' if ok[1] else 'NOT met'}")
        print(f"  (3) exponent of F(v) 0.3-0.6-1.0 m/s: rebound {m['exponent_reb'][0]:.2f}, {m['exponent_reb'][1]:.2f}; "
              f"compression {m['exponent_comp'][0]:.2f}, {m['exponent_comp'][1]:.2f}: {'met' if ok[2] else 'NOT met'}")
        print(f"  (4) cd_max {m['cd_max']:.3g}: {'met' if ok[3] else 'NOT met'}")
        print(f"  (5) bleed steps 0->10, 10->20, 20->30, 30->40: "
              f"{', '.join(f'{s:.0f} %' for s in m['bleed_step_pct'])}: {'met' if ok[4] else 'NOT met'}")
        if "ride_d_eq_kNspm" in m:
            print(f"  (6) ride d_eq at n_c = 20: {m['ride_d_eq_kNspm']:.2f} kN*s/m "
                  f"({'met' if abs(m['ride_d_eq_kNspm'] / 4.34 - 1) < 0.05 else 'NOT met'})")


if __name__ == "__main__":
    main()
