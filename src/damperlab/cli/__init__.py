"""The ``damperlab`` command line: a thin layer over the Python API.

Each subcommand lives in its own module under :mod:`damperlab.cli` exposing
``register(subparsers)``; the module names are listed in ``COMMAND_MODULES``.
User errors (:class:`~damperlab.errors.DamperlabError`) print one line and
exit with status 2; they never show a traceback.
"""
from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
from collections.abc import Iterator
from typing import Any, NoReturn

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
    "sweep_cmd",
    "design_cmd",
    "identify_cmd",
]


#: options that name files a command reads (checked against its outputs, see damperlab.outputs)
INPUT_OPTIONS = ("input", "runs", "measured", "campaign", "damper", "vehicle", "trajectory", "source", "a", "b",
                 "profile", "columns_file", "store", "csv", "programme", "target", "catalogue", "prior")
#: options that name files a command writes
FILE_OUTPUT_OPTIONS = ("out", "plot", "lut", "enrms_plot", "cycles_out", "temperature_plot", "preview",
                       "histogram")
#: options that name folders a command writes into, by command (others: FILE_OUTPUT_OPTIONS)
FOLDER_OUTPUT_OPTIONS = {"demo": ("out",), "synth-campaign": ("out",), "synth-crank-dyno": ("folder",), "ride": ("plot",),
                         "ride-compare": ("plot",), "*": ("report",)}
#: commands that write nothing (no --force)
READ_ONLY_COMMANDS = ("params",)


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block) and options that may be given once only."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


class _Once(argparse.Action):
    """Mixed into single-value actions: a second occurrence is refused, not silently taken."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                  option_string: str | None = None) -> None:
        seen = namespace.__dict__.setdefault("_given_options", set())
        if self.dest in seen:
            parser.error(f"{option_string or self.dest} given twice; give it once")
        seen.add(self.dest)
        super().__call__(parser, namespace, values, option_string)


_SINGLE = (argparse._StoreAction, argparse._StoreTrueAction, argparse._StoreFalseAction,
           argparse._StoreConstAction)


def _parsers(parser: argparse.ArgumentParser) -> Iterator[argparse.ArgumentParser]:
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sp in dict.fromkeys(action.choices.values()):
                yield from _parsers(sp)


def _once_only(parser: argparse.ArgumentParser) -> None:
    for p in _parsers(parser):
        for action in p._actions:
            if action.option_strings and type(action) in _SINGLE:
                action.__class__ = type(f"Once{type(action).__name__}", (_Once, type(action)), {})


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="damperlab",
        description="Physical modelling, rig data and ride simulation of mono-tube hydraulic dampers.")
    parser.add_argument("--version", action="version", version=f"damperlab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    for name, sp in sub.choices.items():
        if name in READ_ONLY_COMMANDS:
            continue
        for leaf in _parsers(sp):          # a command with actions (`rig export`) takes --force after the action
            if any(isinstance(a, argparse._SubParsersAction) for a in leaf._actions):
                continue
            if "--force" not in leaf._option_string_actions:
                leaf.add_argument("--force", action="store_true",
                                  help="replace files damperlab did not write (and write into a report folder that "
                                       "holds them, keeping them); an input of the command is never overwritten")
    _once_only(parser)
    return parser


def _values(args: argparse.Namespace, names: tuple[str, ...]) -> list[str]:
    out: list[str] = []
    for n in names:
        v = getattr(args, n, None)
        for item in v if isinstance(v, list) else [v]:
            if isinstance(item, str):
                out.append(item)
    return out


def _inputs(args: argparse.Namespace) -> list[str]:
    found = []
    for v in _values(args, INPUT_OPTIONS):
        for cand in (v, v.partition(":")[2]):        # ride's --damper physical:FILE
            if cand and os.path.exists(cand):
                found.append(cand)
    return found


def _check_outputs(args: argparse.Namespace) -> None:
    """Refuse bad output paths before any work (empty, a folder for a file, an input, a foreign file)."""
    from ..outputs import check_output, check_output_folder
    command = args.command
    folders = FOLDER_OUTPUT_OPTIONS.get(command, ()) + FOLDER_OUTPUT_OPTIONS["*"]
    for name in FILE_OUTPUT_OPTIONS + folders:
        if not hasattr(args, name):
            continue
        value = getattr(args, name)
        if value is None or (command == "sweep" and name == "out"):   # a NetCDF file or a Zarr folder: sweep checks
            continue
        what = "--" + name.replace("_", "-")
        if name in folders:
            check_output_folder(value, what)
        else:
            check_output(value, what)


def _on_sigterm(signum: int, frame: Any) -> NoReturn:
    raise SystemExit(128 + signum)             # unwinds: temporary output files are removed, targets untouched


def main(argv: list[str] | None = None) -> int:
    from ..outputs import command_session
    parser = build_parser()
    args = parser.parse_args(argv)
    previous = None
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:                      # not the main thread (e.g. called from a worker): keep the default
        pass
    try:
        with command_session(args.command, force=bool(getattr(args, "force", False)), inputs=_inputs(args)) as s:
            _check_outputs(args)
            code = int(args.func(args) or 0)
            for w in s.warnings:
                print(f"damperlab {args.command}: warning: {w}", file=sys.stderr)
            return code
    except DamperlabError as exc:
        print(f"damperlab {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except SystemExit as exc:
        if isinstance(exc.code, int) and exc.code == 128 + signal.SIGTERM:
            print("damperlab: terminated; no output was left half-written", file=sys.stderr)
        raise
    except BrokenPipeError:          # output piped into `head` and closed early
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("damperlab: interrupted; no output was left half-written", file=sys.stderr)
        return 130
    except RecursionError:
        print(f"damperlab {args.command}: error: the input nests too deeply (a file that includes itself?)",
              file=sys.stderr)
        return 2
    except Exception as exc:                # a bug, not the user's input: one line, no traceback
        if os.environ.get("DAMPERLAB_DEBUG"):
            raise
        print(f"damperlab {args.command}: internal error: {type(exc).__name__}: {exc} (please report it; "
              "DAMPERLAB_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 3
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
