"""``damperlab sweep``: run a task on every variant of a damper (parameter grids, Latin hypercubes, stacks)
on a dask.distributed cluster, and store the results as an xarray Dataset (NetCDF or Zarr)."""
from __future__ import annotations

import argparse
import sys

from ..errors import DamperlabError
from ..units import parse_quantity
from .common import add_damper_args, emit_json, parse_quantity_option, parse_seed


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="run pvp/cvp/energy/ride on every variant of a damper; store an xarray Dataset",
                       description="Sweep damper parameters and shim stacks. Each --vary is KEY=LO:HI:N (N points, "
                                   "both ends included; integer keys stay integers), KEY=A,B,C, or "
                                   "stack.rebound=FILE1,FILE2 (likewise stack.compression). The variants run on an "
                                   "embedded dask LocalCluster (one worker process per core) or on an existing "
                                   "cluster (--scheduler); results stream to the store as they finish; a killed "
                                   "sweep continues with --resume. Writes NetCDF (.nc) or Zarr (DIR.zarr) with one "
                                   "dimension per swept variable; prints a JSON summary. Needs the cluster extra "
                                   "(pip install 'damperlab[cluster]'; --workers 0 runs without dask.distributed).")
    add_damper_args(p)
    p.add_argument("--vary", action="append", default=[], required=True, metavar="SPEC",
                   help="a swept variable, e.g. 'n_c=0:40:5', 'p_gas0=8 bar:16 bar:5' or stack.rebound=A.toml,B.toml "
                        "(repeatable); an adjuster's values must lie in its range (`damperlab params show SET`: "
                        "adjusters)")
    p.add_argument("--sample", default="grid", metavar="grid|lhs:N",
                   help="grid: every combination (default); lhs:N: N Latin-hypercube points from the ranges")
    p.add_argument("--seed", default="0", metavar="INT", help="seed of --sample lhs and of the ride's road (default 0)")
    p.add_argument("--task", default="pvp", metavar="pvp|cvp|energy|ride:ROAD",
                   help="pvp (force at peak velocity per frequency and direction), cvp (last cycle of one sine), "
                        "energy (energy per cycle of one sine) or ride:ROAD (ride metrics on ISO 8608 road A..H)")
    p.add_argument("--freqs", metavar="F1,F2,...", help="pvp frequencies [Hz] (default: the 15 of Section 6.2.2)")
    p.add_argument("--freq", metavar="HZ", help="cvp/energy sine frequency (default 1 Hz)")
    p.add_argument("--amplitude", metavar="A_M", help="pvp/cvp/energy amplitude (default half the stroke)")
    p.add_argument("--speed", metavar="SPEED", help="ride speed, e.g. 50 (km/h) or '50 km/h' (default 50 km/h)")
    p.add_argument("--length", metavar="LENGTH", help="ride road length, e.g. 1000 (m) or '1 km' (default 1000 m)")
    p.add_argument("--out", required=True, metavar="FILE.nc|DIR.zarr", help="the Dataset: NetCDF file or Zarr folder")
    p.add_argument("--workers", metavar="N", help="worker processes of the embedded cluster (default: one per core; "
                                                  "0: run in this process without dask)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on an existing dask cluster instead")
    p.add_argument("--resume", action="store_true",
                   help="continue a killed sweep of the same --out, reusing the variants already stored")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..params import load_damper, parse_set_option
    from ..sweep import sweep
    from .pvp_cmd import parse_freqs
    settings: dict = {}
    if args.freqs is not None:
        settings["freqs"] = tuple(parse_freqs(args.freqs))
    if args.freq is not None:
        settings["freq"] = parse_quantity(args.freq, name="--freq", expected="frequency", default_unit="Hz")
        if not settings["freq"] > 0:
            raise DamperlabError(f"--freq {args.freq}: the frequency must be > 0 Hz")
    if args.amplitude is not None:
        settings["amplitude"] = parse_quantity(args.amplitude, name="--amplitude", expected="length", default_unit="m")
    if args.speed is not None:
        settings["speed"] = parse_quantity_option(args.speed, "--speed", "velocity", "km/h", positive=True)
    if args.length is not None:
        settings["length"] = parse_quantity_option(args.length, "--length", "length", "m", positive=True)
    seed = parse_seed(args.seed)
    if args.task.startswith("ride"):
        settings["road_seed"] = seed
    workers = None
    if args.workers is not None:
        try:
            workers = int(str(args.workers).strip())
        except ValueError:
            workers = -1
        if workers < 0:
            raise DamperlabError(f"--workers {args.workers!r}: give a whole number, 0 (in this process) or more "
                                 "worker processes")
    if workers is not None and args.scheduler:
        raise DamperlabError("--workers sizes the embedded cluster; with --scheduler the cluster has its own workers")
    stats: dict = {}
    ds = sweep(args.damper, args.vary, args.task, overrides=parse_set_option(args.set), sample=args.sample, seed=seed,
               out=args.out, resume=args.resume, scheduler=args.scheduler, workers=workers,
               progress=False if args.no_progress else None, stats=stats, **settings)
    # the set's settings under --set; a varied adjuster takes the sweep's values instead
    base = load_damper(args.damper, parse_set_option(args.set)).settings
    summary = {"output": args.out, "task": args.task, "damper": ds.attrs["damper"], "settings": base,
               "dims": {k: int(v) for k, v in ds.sizes.items()}, "variables": sorted(ds.data_vars),
               "variants": stats["variants"], "variants_run": stats["run"], "variants_reused": stats["reused"],
               "wall_s": round(stats["wall_s"], 3),
               "variants_per_s": None if stats["variants_per_s"] is None else round(stats["variants_per_s"], 4),
               "engine": "in-process" if workers == 0 and not args.scheduler else
               ("dask " + args.scheduler if args.scheduler else "dask LocalCluster")}
    ds.close()
    emit_json(summary)
    sys.stdout.flush()
    return 0
