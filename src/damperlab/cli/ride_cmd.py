"""``damperlab ride`` and ``damperlab ride-compare``: the half motorbike of chapter 6 on a road."""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..conventions import Convention
from ..errors import DamperlabError
from ..params.vehicle import DEFAULT_VEHICLE

#: (metric key, SI; label; unit printed; factor from SI to the printed unit)
KEY_METRICS = (("rms_sprung_acc_mps2", "RMS sprung acceleration", "m/s²", 1.0),
               ("rms_weighted_acc_mps2", "RMS weighted sprung acceleration (Zuo)", "m/s²", 1.0),
               ("rms_weighted_acc_wk_mps2", "RMS weighted sprung acceleration (exact Wk)", "m/s²", 1.0),
               ("max_suspension_stroke_m", "maximum suspension stroke", "mm", 1e3),
               ("rms_tyre_compression_m", "RMS tyre compression", "mm", 1e3),
               ("equivalent_damping_nspm", "equivalent linear damping (6.21)", "N*s/m", 1.0),
               ("calc_time_s", "calculation time", "s", 1.0),
               ("real_time_factor", "real-time factor", "-", 1.0))


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("ride", help="ride the half motorbike over an ISO 8608 road or a speed bump (chapter 6)",
                       description="Ride the half motorbike (Section 6.2) at constant speed over an ISO 8608 "
                                   "random road (classes A-H, Besselink's method) or a 50 mm speed bump, with a "
                                   "linear, look-up-table or physical damper; prints the measures of Tables 6.3/6.4.")
    _common(p)
    p.add_argument("--road", required=True, metavar="A..H|bump", help="ISO 8608 class A to H, or 'bump'")
    p.add_argument("--speed", required=True, metavar="SPEED",
                   help="riding speed, e.g. 50 (km/h), '50 km/h' or '14 m/s'; 1.8 to 360 km/h")
    p.add_argument("--damper", required=True, metavar="MODEL:ARG",
                   help="linear:NS_PER_M (e.g. linear:4340), lut:DAMPER, dpr:FILE.dpr (a TeimOrbit damper property file) or "
                        "physical:DAMPER (e.g. physical:tfx-baseline)")
    p.add_argument("--seed", default="0", metavar="INT", help="random-road seed (default 0); the same seed gives the same road")
    p.add_argument("--length", metavar="LENGTH",
                   help="road length, e.g. 500 (m) or '2 km' (default 1000 m for random roads; bump: 1 s lead-in + "
                        "bump + 3 s)")
    p.add_argument("--histogram", metavar="CSV",
                   help="write the damper-velocity histogram (time share per 25 mm/s bin, compression and rebound: "
                        "which part of the damper curve the road uses) as a CSV; --plot DIR writes it too, with "
                        "its figure ride_velocity_histogram.png")
    p.add_argument("--coupling-error", action="store_true",
                   help="physical damper, subcycled: also ride single-rate (h = 1e-4 s) and report the difference")
    p.set_defaults(func=run_ride)

    c = sub.add_parser("ride-compare", help="Tables 6.3 and 6.4: linear, look-up-table and physical damper side by side",
                       description="Ride the three damper models over the B road at 50 km/h and the D road at "
                                   "30 km/h (seed-averaged) and print the thesis' Tables 6.3 and 6.4 beside ours.")
    _common(c)
    c.add_argument("--damper", default="tfx-baseline", metavar="DAMPER",
                   help="damper parameter set for the look-up table and the physical model (default tfx-baseline); "
                        "the thesis' columns (its own damper's values) are shown for the bundled tfx-baseline sets "
                        "and left out for any other damper")
    c.add_argument("--linear", default="auto", metavar="NS_PER_M|auto",
                   help="linear damper: 'auto' = the physical model's equivalent damping on the B road (6.21), "
                        "as the thesis does; or a value such as 4340")
    c.add_argument("--seeds", default="3", metavar="N", help="roads per case, seeds 1..N (default 3)")
    c.add_argument("--length", default="1000", metavar="LENGTH", help="road length, e.g. 1000 (m) or '1 km' (default 1000 m)")
    c.add_argument("--bump-speed", default="30", metavar="SPEED", help="speed over the bump, e.g. 30 (km/h) or "
                                                                        "'30 km/h' (default 30 km/h)")
    c.set_defaults(func=run_compare)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--vehicle", default=DEFAULT_VEHICLE, metavar="NAME_OR_PATH",
                   help=f"vehicle parameter set (default {DEFAULT_VEHICLE}) or a TOML file")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a vehicle or damper parameter, e.g. --set k_s=140kN/m --set n_c=20; "
                        "prefix vehicle. or damper. where a key exists in both (repeatable)")
    p.add_argument("--formulation", default="vertical", choices=("vertical", "printed"),
                   help="kinetic energy: 'vertical' sprung mass (default; reproduces the thesis) or (6.2) as printed")
    p.add_argument("--coupling", default="subcycled", choices=("subcycled", "single"),
                   help="physical damper: vehicle 1e-3 s with damper substeps of 1e-4 s (default), or all at 1e-4 s")
    p.add_argument("--json", action="store_true", help="print the results as JSON on stdout")
    p.add_argument("--plot", metavar="DIR", help="write figures (PNG) into DIR")
    p.add_argument("--convention", choices=[c.value for c in Convention], default=Convention.THESIS.value,
                   help="sign of the damper forces drawn in --plot: thesis (compression negative, as (4.5); "
                        "default) or dyno (compression positive)")


def split_overrides(items: list[str]) -> tuple[dict[str, str], dict[str, str]]:
    """``--set`` items -> (vehicle overrides, damper overrides), by which schema knows the key."""
    from ..params import SCHEMAS, parse_set_option, schema_for
    schema_for("monotube-emulsion")          # the bundled types' schemas registered
    KEYS_BY_NAME = {k.name for s in SCHEMAS.values() for k in s.keys}     # a key of any damper type
    from ..params.vehicle import VEHICLE_KEYS_BY_NAME
    from .variants import refuse_sweeps
    refuse_sweeps(items)
    vehicle: dict[str, str] = {}
    damper: dict[str, str] = {}
    for key, value in parse_set_option(items).items():
        scope, dot, name = key.partition(".")
        if dot and scope in ("vehicle", "damper"):
            (vehicle if scope == "vehicle" else damper)[name] = value
            continue
        in_v, in_d = key in VEHICLE_KEYS_BY_NAME, key in KEYS_BY_NAME
        if in_v and in_d:
            raise DamperlabError(f"--set {key}: both the vehicle and the damper have {key!r}; "
                                 f"write vehicle.{key} or damper.{key}")
        if not (in_v or in_d):
            raise DamperlabError(f"--set {key}: neither a vehicle key ({', '.join(VEHICLE_KEYS_BY_NAME)}) "
                                 "nor a damper key (see `damperlab params show`)")
        (vehicle if in_v else damper)[key] = value
    return vehicle, damper


def _bike(args: argparse.Namespace, vehicle_overrides: dict[str, str]):
    from ..params.vehicle import load_vehicle
    from ..vehicle.halfbike import HalfBike
    return HalfBike(load_vehicle(args.vehicle, vehicle_overrides), args.formulation)


def _check_plot_folder(args: argparse.Namespace) -> None:
    """Make the --plot folder before riding, so a bad folder fails at once (one line, exit 2)."""
    if args.plot:
        from ..plotting.vehicle import figure_folder
        figure_folder(args.plot)




def run_ride(args: argparse.Namespace) -> int:
    from ..vehicle.dampers import damper_from_spec
    from ..vehicle.ride import ride
    from ..vehicle.roads import road_from_name
    from .common import emit_json, parse_quantity_option, parse_seed, settings_used, table
    # the options are parsed here (any unit: '50 km/h', '14 m/s', '2 km'); their ranges are the ride's and the
    # road's own rules (one line each); the speed is held in km/h below
    args.speed = parse_quantity_option(args.speed, "--speed", "velocity", "km/h") * 3.6
    args.seed = parse_seed(args.seed, check_range=False)
    if args.length is not None:
        args.length = parse_quantity_option(args.length, "--length", "length", "m")
    v_over, d_over = split_overrides(args.set)
    _check_plot_folder(args)
    bike = _bike(args, v_over)
    road = road_from_name(args.road, length=args.length, seed=args.seed)     # checked before the table is built
    damper = damper_from_spec(args.damper, d_over)
    if args.coupling_error and (damper.model != "physical" or args.coupling != "subcycled"):
        raise DamperlabError("--coupling-error needs a physical damper and --coupling subcycled "
                             f"(got {damper.model}, {args.coupling})")
    res = ride(bike, road, args.speed / 3.6, damper, coupling=args.coupling)
    err = None
    if args.coupling_error:
        from ..vehicle.compare import coupling_error
        err = coupling_error(res, ride(bike, road, args.speed / 3.6, damper, coupling="single"), 10)
    from ..plotting.vehicle import plot_velocity_histogram
    from ..vehicle.figures import ride_figures
    files = ride_figures(res, args.plot, convention=args.convention) if args.plot else []
    hist = res.velocity_histogram()            # made once; res.to_dict() below (--json) shows the same one
    if args.histogram:
        files.append(hist.to_csv(args.histogram))
    if args.plot:
        from ..plotting import save
        folder = Path(args.plot)
        files.append(hist.to_csv(folder / "ride_velocity_histogram.csv"))
        files.append(save(plot_velocity_histogram(hist, title=f"damper-velocity histogram: {hist.label}"),
                          folder / "ride_velocity_histogram.png", tight=False))
    if args.json:
        extra = {} if err is None else {"coupling_error": err}
        emit_json({**res.to_dict(), "seed": args.seed, **extra, "convention": args.convention,
                   "figures": [str(f) for f in files]})
        return 0
    f1, f2 = res.metrics["natural_frequencies_hz"]
    if res.settings:
        print(settings_used(res.settings))
    print(f"{res.road_name}, {args.speed:g} km/h, {res.metrics['ride_duration_s']:.1f} s of ride; {res.damper_label}; "
          f"{bike.vehicle.name} ({bike.formulation.value}: modes {f1:.2f} Hz and {f2:.1f} Hz)")
    print(table([(label, "-" if res.metrics[key] is None else format(res.metrics[key] * scale, ".4g"), unit)
                 for key, label, unit, scale in KEY_METRICS], ("measure", "value", "unit"), indent="  ",
                numbers=False, colalign=("left", "right", "left")))
    if err is not None:
        from ..vehicle.compare import rel_key
        print(f"  subcycled vs single rate (h = 1e-4 s, {err['calc_time_single_s']:.3g} s): NRMS sprung acc. "
              f"{err['nrms_sprung_acc']:.2e}, damper force {err['nrms_damper_force']:.2e}; measures "
              + ", ".join(f"{err[rel_key(k)] * 100:+.3f} %" for k, *_ in KEY_METRICS[:2] + KEY_METRICS[3:5]))
    print(f"  time in compression / rebound {hist.share_of('compression') * 100:.1f} / "
          f"{hist.share_of('rebound') * 100:.1f} %; 95 % of the time below "
          f"{hist.percentiles.get('v_p95_compression_mps', 0.0) * 1e3:.0f} mm/s (compression), "
          f"{hist.percentiles.get('v_p95_rebound_mps', 0.0) * 1e3:.0f} mm/s (rebound)")
    for f in files:
        print(f"  {'table' if str(f).endswith('.csv') else 'figure'}: {f}")
    return 0


def _fmt(v: Any) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


#: the bundled sets that stand for the thesis' own damper (the BMW's rear damper of Tables 6.3/6.4)
THESIS_DAMPERS = ("tfx-baseline", "tfx-baseline-thesis")


def _is_thesis_damper(name_or_path: str) -> bool:
    """True for a bundled representative of the thesis' damper given by name (not a user's file)."""
    return str(name_or_path) in THESIS_DAMPERS and not Path(str(name_or_path)).exists()


def run_compare(args: argparse.Namespace) -> int:
    from ..units import parse_quantity
    from ..vehicle.compare import bump_rides, compare, headers
    from ..vehicle.dampers import load_ride_damper
    from ..vehicle.figures import comparison_figures
    from .common import emit_json, parse_number, parse_quantity_option, settings_used, table
    seeds = parse_number(args.seeds, "--seeds", lo=1, hi=50)
    if seeds != int(seeds):
        raise DamperlabError(f"--seeds {args.seeds}: must be a whole number of roads from 1 to 50")
    args.seeds = int(seeds)
    args.length = parse_quantity_option(args.length, "--length", "length", "m")
    args.bump_speed = parse_quantity_option(args.bump_speed, "--bump-speed", "velocity", "km/h") * 3.6
    v_over, d_over = split_overrides(args.set)
    _check_plot_folder(args)
    bike = _bike(args, v_over)
    params, applied = load_ride_damper(args.damper, d_over)
    d_s = None if args.linear == "auto" else parse_quantity(args.linear, name="--linear", expected="damping",
                                                            default_unit="Ns/m")
    comp = compare(bike, params, length=args.length, seeds=range(1, args.seeds + 1), d_s=d_s,
                   coupling=args.coupling, setup=applied)
    bumps = bump_rides(bike, comp.dampers, args.bump_speed, args.coupling)
    files = comparison_figures(comp, bumps, Path(args.plot), convention=args.convention) if args.plot else []
    # the thesis' columns hold its own damper's values: shown (and named so) for the bundled thesis damper,
    # left out for a user's damper, where they would read as a reference that damper never had
    thesis = _is_thesis_damper(args.damper)
    if args.json:
        emit_json({**comp.to_dict(thesis), "bump": {m: r.to_dict() for m, r in bumps.items()},
                   "thesis_columns": thesis, "convention": args.convention, "figures": [str(f) for f in files]})
        return 0
    print(settings_used(params.settings))
    print(f"damper {params.name}" + (f" with {', '.join(f'{k} = {v}' for k, v in applied.items())}" if applied
                                      else " as stored"))
    print(f"linear damper d_s = {comp.d_s:.0f} N*s/m ({comp.d_s_source})"
          + ("; the thesis' damper: 4340 N*s/m" if thesis else ""))
    if not thesis:
        print("the thesis' columns (Tables 6.3/6.4, its own damper) are left out for this damper")
    for case in comp.cases:
        print(f"\nclass {case.road_class} road, {case.speed_kmh:g} km/h, {args.seeds} x {args.length:g} m "
              f"(Table {'6.3' if case.road_class == 'B' else '6.4'})")
        head = headers(thesis)
        print(table([[_fmt(c) for c in r] for r in case.rows(thesis)], head, indent="  ", numbers=False,
                    colalign=("left",) + ("right",) * (len(head) - 1)))
    for f in files:
        print(f"figure: {f}")
    return 0
