"""The ``damperlab`` command line: a thin layer over the Python API.

Each subcommand lives in its own module under :mod:`damperlab.cli` exposing
``register(subparsers)``; the module names are listed in ``COMMAND_MODULES``.
User errors (:class:`~damperlab.errors.DamperlabError`) print one line and
exit with status 2; they never show a traceback.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from .._version import __version__
from ..errors import DamperlabError

COMMAND_MODULES = [
    "params_cmd",
    "simulate_cmd",
    "demo_cmd",
    "shimstack_cmd",
    "ride_cmd",
    "process_cmd",
    "pvp_cmd",
    "compare_cmd",
    "characterise_cmd",
    "synthesize_cmd",
    "synth_campaign_cmd",
    "fit_cmd",
    "rig_cmd",
    "synth_dyno_cmd",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="damperlab",
        description="Physical modelling, rig data and ride simulation of mono-tube hydraulic dampers.")
    parser.add_argument("--version", action="version", version=f"damperlab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except DamperlabError as exc:
        print(f"damperlab {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:          # output piped into `head` and closed early
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("damperlab: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
