"""``damperlab synth-crank-dyno``: a folder of synthetic crank-dyno exports with a known truth (issue 12)."""
from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import DamperlabError
from .common import emit_json

#: one psi in Pa (exact: 1 lbf / in^2)
PSI_PA = 4.4482216152605 / 0.0254 ** 2


def _is_quantity(text: str) -> bool:
    """A number with a unit ('0.1 m/s', '10 bar'): parsed by the unit table; a bare number or a typo is not."""
    import re
    return bool(re.fullmatch(r"\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*[A-Za-z/%][\w/^*.]*\s*", str(text)))


def _numbers(text: str, name: str, kind=float, quantity=None) -> list:
    out = []
    for part in str(text).split(","):
        if quantity is not None and _is_quantity(part):
            out.append(quantity(part.strip()))
            continue
        try:
            out.append(kind(part.strip()))
        except ValueError:
            raise DamperlabError(f"{name} {text!r}: {part.strip()!r} is not a {'whole ' if kind is int else ''}number; "
                                 f"give a comma-separated list such as {'0,20' if kind is int else '2,5,8'}") from None
    return out


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("synth-crank-dyno", help="write synthetic crank-dyno exports (ISO stamps, 300 Hz, volt columns, "
                                                "settings in the names) of a damper model",
                       description="Files in exactly a crank dyno's export format (Timestamp,Force (V),Force (N),"
                                   "Displacement (V),Displacement (mm),Temperature (V),Temperature (C); force positive "
                                   "in compression; slider crank 19 mm / 152 mm with motor ripple; names "
                                   "t<trial>_<HSC>_<HSR>_<LSC>_<LSR>_s<in/s>_n<cycles>_<psi>psi[_with_heat_gun].csv), "
                                   "one per speed and LSC setting, from damperlab's model (the truth). Read them with "
                                   "--profile crank-dyno-example. Every file is synthetic.")
    p.add_argument("folder", metavar="FOLDER", help="where to write the runs (created)")
    p.add_argument("--damper", default="tfx-baseline", metavar="NAME_OR_PATH", help="the model (default tfx-baseline)")
    p.add_argument("--speeds", default="2,4,6,8,10", metavar="IN_PER_S,...", help="peak speeds, in in/s or with a unit, e.g. '0.1 m/s,0.2 m/s' "
                                                                                   "(default 2,4,6,8,10 in/s)")
    p.add_argument("--lsc", default="10", metavar="CLICKS,...", help="LSC settings, one set of runs each (default 10)")
    p.add_argument("--lsc-key", default="n_lsc", metavar="KEY",
                   help="the damper key the LSC clicks set in the model (default n_lsc, the remote-reservoir adjuster; "
                        "n_c for a mono-tube's bleed needle)")
    p.add_argument("--cycles", default="10", metavar="N", help="turns recorded per run (default 10)")
    p.add_argument("--gas-psi", default="150", metavar="PSI", help="gas charge, in psi or with a unit, e.g. '10 bar' (default 150 psi)")
    p.add_argument("--heat-gun", action="store_true", help="heat the damper from outside (name ends _with_heat_gun)")
    p.add_argument("--seed", default="0", metavar="INT", help="noise seed (default 0)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..measurements.crankdyno import DEFAULT_SETTING_KEYS, generate_folder
    from ..params import load_damper
    from .common import parse_quantity_option
    # a bare number is in in/s (the dyno's unit), a number with a unit is converted: one list may mix them
    speeds = _numbers(args.speeds, "--speeds",
                      quantity=lambda part: parse_quantity_option(part, "--speeds", "velocity", "in/s") / 0.0254)
    lsc = _numbers(args.lsc, "--lsc", int)
    cycles = _numbers(args.cycles, "--cycles", int)
    gas = ([parse_quantity_option(args.gas_psi, "--gas-psi", "pressure", "psi") / PSI_PA]
           if _is_quantity(args.gas_psi) else _numbers(args.gas_psi, "--gas-psi"))
    seed = _numbers(args.seed, "--seed", int)
    if len(cycles) != 1 or len(gas) != 1 or len(seed) != 1:
        raise DamperlabError("--cycles, --gas-psi and --seed take one value each")
    if any(not s > 0 for s in speeds):
        raise DamperlabError(f"--speeds {args.speeds!r}: every speed must be > 0 in/s")
    keys = {**DEFAULT_SETTING_KEYS, "lsc": args.lsc_key}
    runs = generate_folder(Path(args.folder), speeds_inps=tuple(speeds), lsc_settings=tuple(lsc), cycles=cycles[0],
                           gas_psi=gas[0], damper=load_damper(args.damper), seed=seed[0], setting_keys=keys,
                           heat_gun=args.heat_gun)
    emit_json({"folder": str(args.folder), "synthetic": True, "damper": args.damper,
               "runs": [{"file": str(r.path), "speed_mps": r.speed_inps * 0.0254, "lsc": r.lsc, "crank_hz": r.crank_hz,
                         "model_settings": r.applied} for r in runs]})
    return 0
