"""Benchmark of the ride (issue 5). Run by hand: python benchmarks/bench_ride.py [--length 1000]

A 1 km class B road at 50 km/h (72 s of ride) on the half motorbike with the physical damper
(tfx-baseline with its ride set-up). Prints, in one process, each timing the best of 3:
- subcycled coupling (Section 7.2; vehicle 1e-3 s, damper 1e-4 s): calculation time, real-time
  factor; target under 1 s (the thesis: 958 s for its physical-model ride, road length not stated);
- the baseline of the same process: the whole system single-rate at h = 1e-4 s, as Section 6.2.4
  does, and the subcycled run's error against it (NRMS of the signals, difference of the measures);
- for scale: subcycled with 2 damper substeps, the look-up table and the linear damper at 1e-3 s.
Ratios are what to compare: the machine is shared and noisy.
"""
from __future__ import annotations

import argparse
import math
import platform

from damperlab.vehicle.compare import coupling_error, rel_key
from damperlab.vehicle.dampers import LinearDamper, LookupDamper, PhysicalDamper, load_ride_damper
from damperlab.vehicle.halfbike import HalfBike
from damperlab.params.vehicle import load_vehicle
from damperlab.vehicle.ride import ride
from damperlab.vehicle.roads import IsoRoad

KEYS = ("rms_sprung_acc_mps2", "rms_weighted_acc_mps2", "max_suspension_stroke_m", "rms_tyre_compression_m")


def best_of(n, fn):
    best, out = math.inf, None
    for _ in range(n):
        out = fn()
        best = min(best, out.calc_time_s)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--length", type=float, default=1000.0, help="road length [m] (default 1000)")
    args = ap.parse_args()
    bike = HalfBike(load_vehicle("bmw-r1200gs-adventure"))
    params, setup = load_ride_damper("tfx-baseline", {"n_c": 20})     # the bleed open, as its bore is fitted for
    phys = PhysicalDamper(params, setup)
    lut = LookupDamper.from_damper(params, setup)
    lin = LinearDamper(4340.0)
    road = IsoRoad("B", args.length, seed=1)
    speed = 50 / 3.6
    warm = IsoRoad("B", 10, seed=1)
    for d, c in ((phys, "subcycled"), (phys, "single"), (lut, "subcycled"), (lin, "subcycled")):
        ride(bike, warm, speed, d, coupling=c, progress=False)                # compile / load the cache

    t_sub, sub = best_of(3, lambda: ride(bike, road, speed, phys, progress=False))
    t_single, single = best_of(3, lambda: ride(bike, road, speed, phys, coupling="single", progress=False))
    t_sub2, sub2 = best_of(3, lambda: ride(bike, road, speed, phys, substeps=2, progress=False))
    t_lut, _ = best_of(3, lambda: ride(bike, road, speed, lut, progress=False))
    t_lin, _ = best_of(3, lambda: ride(bike, road, speed, lin, progress=False))
    duration = sub.metrics["ride_duration_s"]

    print(f"ride benchmark: {args.length:g} m class B road at 50 km/h = {duration:.1f} s of ride, "
          f"{phys.label}; {platform.python_implementation()} {platform.python_version()}, {platform.machine()}")
    print(f"{'run':<54s} {'time [s]':>9s} {'real-time':>10s} {'vs single':>10s}")
    rows = (("physical, subcycled x10 (vehicle 1e-3, damper 1e-4)", t_sub),
            ("physical, single rate h = 1e-4 s (baseline, 6.2.4)", t_single),
            ("physical, subcycled x2 (damper 5e-4 s)", t_sub2),
            ("look-up table, h = 1e-3 s", t_lut),
            ("linear 4.34 kN*s/m, h = 1e-3 s", t_lin))
    for label, t in rows:
        print(f"{label:<54s} {t:9.3f} {duration / t:9.0f}x {t_single / t:9.1f}x")
    t_km = t_sub * 1000.0 / args.length                     # the target is stated for a 1 km road
    scaled = "" if args.length == 1000.0 else f", scaled from {args.length:g} m"
    print(f"target: subcycled under 1 s for 1 km -> {'met' if t_km < 1.0 else 'NOT met'} ({t_km:.3f} s per km"
          f"{scaled}); thesis (Table 6.3): 958 s, {958.0 / t_km:.0f}x slower than this")
    for label, res, n_sub in (("subcycled x10", sub, 10), ("subcycled x2", sub2, 2)):
        err = coupling_error(res, single, n_sub)            # the same measure as ride --coupling-error
        print(f"{label} vs single rate: NRMS "
              + ", ".join(f"{name} {err['nrms_' + key]:.2e}" for name, key in
                          (("sprung acc.", "sprung_acc"), ("damper length", "damper_length"),
                           ("damper force", "damper_force")))
              + "; measures " + ", ".join(f"{err[rel_key(k)] * 100:+.3f} %" for k in KEYS))


if __name__ == "__main__":
    main()
