"""``damperlab export``: a damper set as a TeimOrbit damper property file (.dpr), an FMI 2.0 co-simulation FMU
(.fmu) or a MATLAB file (.mat) of its curve (:func:`damperlab.analysis.exports.export_damper`)."""
from __future__ import annotations

import argparse

from ..conventions import ExportFormat
from .common import damper_from_args, emit_json, settings_used


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="write a damper set as a TeimOrbit .dpr curve, an FMI 2.0 FMU or a .mat curve",
                       description="Export a damper set (bundled, a TOML file, or what fit/identify wrote) for the "
                                   "neighbouring tools. dpr: the gas-compensated steady curve (PVP of full-stroke "
                                   "sines 0.1-2.5 Hz) over +-v_max as a TeimOrbit damper property file (Adams Car, "
                                   "SIMPACK, MotionSolve), velocity and force positive in extension. mat: the same "
                                   "curve as MATLAB variables v_mps, F_N (+ compression, F negative in compression). "
                                   "fmu: an FMI 2.0 co-simulation FMU of the dynamic model, input x [m], output F [N] "
                                   "(thesis convention), the adjusters and p_gas0 its parameters; it runs the Python "
                                   "model, so the importing tool needs a Python with damperlab installed.")
    p.add_argument("damper", metavar="SET_OR_FITTED",
                   help="bundled damper set (see `damperlab params list`) or a TOML set file (e.g. what fit wrote)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="override a parameter, e.g. --set n_c=20 or --set 'p_gas0=11 bar' (repeatable)")
    p.add_argument("--format", required=True, choices=[f.value for f in ExportFormat], help="what to write")
    p.add_argument("--out", required=True, metavar="FILE", help="the file to write (.dpr, .fmu or .mat, as --format)")
    p.set_defaults(func=run, output_formats={"out": {f".{f.value}": f.value for f in ExportFormat}})


def run(args: argparse.Namespace) -> int:
    from ..analysis.exports import export_damper
    params = damper_from_args(args)
    out = export_damper(params, args.format, args.out)
    emit_json({"damper": params.name, "settings": params.settings, "format": args.format, "output": str(out),
               "note": settings_used(params)})
    return 0
