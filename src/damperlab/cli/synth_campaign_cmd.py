"""``damperlab synth-campaign``: write a two-stage estimation campaign measured on the synthetic rig (Section 5.2)."""
from __future__ import annotations

import argparse

from ..errors import DamperlabError
from ..units import parse_quantity
from .common import add_damper_args, damper_from_args, emit_json, parse_seed


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("synth-campaign", help="write a synthetic two-stage estimation campaign (Section 5.2)",
                       description="Synthesize the standard campaign of damperlab.fit.synth on the synthetic rig: "
                                   "bleed-closed triangles at 8 speeds (stage 1), bleed-open triangles at n_c = 5..40 "
                                   "and 4 speeds (stage 2) and held-out sines (validation), with campaign.toml. "
                                   "Every parameter of the damper can be overridden with --set, e.g. the truth the "
                                   "fit should recover: --damper tfx-baseline-thesis --set C1_v_c=16 --set k_b_c=6.2 (a key "
                                   "the set's valve law does not read is refused).")
    add_damper_args(p)
    p.add_argument("--out", required=True, metavar="DIR", help="folder to write the runs and campaign.toml into")
    p.add_argument("--seed", default="0", metavar="INT", help="noise seed of the first run (run i uses seed + i; default 0)")
    p.add_argument("--quick", action="store_true", help="the thinned campaign (5 + 9 runs, 3 validation sines)")
    p.add_argument("--no-validation", action="store_true", help="leave out the held-out validation sines")
    # the default is damperlab.measurements.synthetic.DEFAULT_FORCE_NOISE_N, taken in run: that module loads scipy,
    # which --help does not (tests/test_cli_startup.py ties the number written here to it)
    p.add_argument("--force-noise", metavar="N", default=None, help="RMS white noise on the load cell (default 8 N)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..fit.synth import standard_design, write_campaign
    from ..measurements.acquisition import DEFAULT_FORCE_NOISE_N
    params = damper_from_args(args)
    noise = DEFAULT_FORCE_NOISE_N if args.force_noise is None else \
        parse_quantity(args.force_noise, name="--force-noise", expected="force", default_unit="N")
    if noise < 0:
        raise DamperlabError(f"--force-noise {args.force_noise} must be >= 0 N")
    design = standard_design(quick=args.quick, validation=not args.no_validation)
    args.seed = parse_seed(args.seed, room=len(design))
    manifest = write_campaign(params, args.out, design, seed=args.seed, force_noise_N=noise)
    counts = {role: sum(1 for s in design if s.role == role) for role in ("valve", "bleed", "validation")}
    emit_json({"manifest": str(manifest), "damper": params.name, "runs": counts, "seed": args.seed,
               "force_noise_N": noise})
    return 0
