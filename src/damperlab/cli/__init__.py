"""The ``damperlab`` command line: a thin layer over the Python API.

Each subcommand lives in its own module under :mod:`damperlab.cli` exposing
``register(subparsers)``; the module names are listed in ``COMMAND_MODULES``.
User errors (:class:`~damperlab.errors.DamperlabError`) print one line and
exit with status 2; they never show a traceback. A bug prints one line and exits with status 3. ``fit`` and
``identify`` exit with status 4 when their fit fails its verdict (:mod:`damperlab.fit.verdict`: an R^2 below
0 or a held-out E_NRMS above ``--max-enrms``), after writing every output; 0 is success.
"""
from __future__ import annotations

import argparse
import importlib
import os
import re
import signal
import sys
import warnings
from collections.abc import Iterator
from typing import Any, NoReturn

from .._version import __version__
from ..errors import DamperlabError, DamperlabWarning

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
    "gui_cmd",
    "qa_cmd",
    "export_cmd",
]

#: command -> (its module, its one-line help): `damperlab --help` lists the commands from this table and imports
#: only the module of the command that runs (a test checks it against each module's own add_parser help);
#: a module in COMMAND_MODULES without an entry here is imported on every run
COMMANDS: dict[str, tuple[str, str]] = {
    "params": ("params_cmd", "list, show, compare and export damper parameter sets"),
    "simulate": ("simulate_cmd", "simulate the damper under a sine, triangle, step or trajectory"),
    "demo": ("demo_cmd", "run the standard programme and write an HTML report"),
    "shimstack": ("shimstack_cmd", "deflect a shim stack (Appendix B): tip lifts, contact forces, k_s"),
    "ride": ("ride_cmd", "ride the half motorbike over an ISO 8608 road or a speed bump (chapter 6)"),
    "ride-compare": ("ride_cmd", "Tables 6.3 and 6.4: linear, look-up-table and physical damper side by side"),
    "process": ("process_cmd", "filter and cycle-average a rig measurement (t_s, x_m, F_N CSV)"),
    "pvp": ("pvp_cmd", "peak velocity plot (PVP) from the model (--damper) or from sine runs (RUN.csv)"),
    "compare": ("compare_cmd", "E_RMS and E_NRMS of the model against measured runs (Section 5.3)"),
    "characterise": ("characterise_cmd", "CVP and F-x figures, energy per cycle and d_s of periodic runs"),
    "synthesize": ("synthesize_cmd", "write a synthetic rig measurement (model + sensor noise) of a sine test"),
    "synth-campaign": ("synth_campaign_cmd", "write a synthetic two-stage estimation campaign (Section 5.2)"),
    "fit": ("fit_cmd", "fit the flow-resistance correlations (5.3)-(5.6) to a measurement campaign"),
    "rig": ("rig_cmd", "drive the test rig (virtual or a driver) and keep runs in a lab store"),
    "synth-crank-dyno": ("synth_dyno_cmd", "write synthetic crank-dyno exports (ISO stamps, 300 Hz, volt columns, "
                                           "settings in the names) of a damper model"),
    "sweep": ("sweep_cmd", "run pvp/cvp/energy/ride on every variant of a damper; store an xarray Dataset"),
    "design": ("design_cmd", "find the settings and shim stacks whose PVP best matches a target (inverse design)"),
    "identify": ("identify_cmd", "identify a damper you cannot open: its type's effective parameters fitted to "
                                 "dyno runs from its outside dimensions, with held-out E_NRMS"),
    "gui": ("gui_cmd", "the workbench in a browser: the rig GUI of Fig. 3.4 and the engineer's pages"),
    "qa": ("qa_cmd", "production testing: judge parts against a spec's tolerance bands (PDF report); "
                     "`qa spec-from SET` writes a spec"),
    "export": ("export_cmd", "write a damper set as a TeimOrbit .dpr curve, an FMI 2.0 FMU or a .mat curve"),
}


#: options that name files a command reads (checked against its outputs, see damperlab.outputs)
INPUT_OPTIONS = ("input", "runs", "measured", "campaign", "damper", "vehicle", "trajectory", "source", "a", "b",
                 "profile", "columns_file", "store", "csv", "programme", "target", "catalogue", "prior")
#: options that name files a command writes
FILE_OUTPUT_OPTIONS = ("out", "plot", "lut", "enrms_plot", "cycles_out", "temperature_plot", "preview",
                       "histogram", "thermal_out", "thermal_plot")
#: the extensions (formats) each file output option writes (issue 27: a file is what its name says); a command's
#: parser that writes another kind under one of these names says so with
#: ``set_defaults(output_formats={"out": damperlab.outputs.SET_FILE_SUFFIXES})``
TABLE, FIGURE = "table", "figure"
OUTPUT_KINDS = {"out": TABLE, "plot": FIGURE, "lut": TABLE, "enrms_plot": FIGURE, "cycles_out": TABLE,
                "temperature_plot": FIGURE, "preview": FIGURE, "histogram": TABLE, "thermal_out": TABLE,
                "thermal_plot": FIGURE}
#: options that name folders a command writes into, by command (others: FILE_OUTPUT_OPTIONS)
FOLDER_OUTPUT_OPTIONS = {"params": ("folder",), "demo": ("out",), "synth-campaign": ("out",), "synth-crank-dyno": ("folder",), "ride": ("plot",),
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


def command_of(argv: list[str]) -> str:
    """The command an argument list runs (its first word that is not an option; "" for none)."""
    return next((a for a in argv if not a.startswith("-")), "")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The command-line parser: every command's full options (*command* None), or only *command*'s.

    With a *command* (as :func:`main` builds it) the other commands are listed by their help from
    :data:`COMMANDS` without importing their modules: ``--help``, ``--version`` and ``params list``
    load neither numba nor scipy.
    """
    parser = Parser(
        prog="damperlab",
        description="Physical modelling, rig data and ride simulation of mono-tube hydraulic dampers.")
    parser.add_argument("--version", action="version", version=f"damperlab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    by_module: dict[str, list[str]] = {}
    for name, (module, _) in COMMANDS.items():
        by_module.setdefault(module, []).append(name)
    for module in COMMAND_MODULES:
        names = by_module.get(module)
        if command is None or not names or command in names:
            importlib.import_module(f"{__name__}.{module}").register(sub)
        else:
            for name in names:
                sub.add_parser(name, help=COMMANDS[name][1])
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
    """Refuse bad output paths before any work (empty, a folder for a file, an input, a foreign file, an
    extension that names a format the option cannot write)."""
    from ..outputs import (
        FIGURE_SUFFIXES,
        TABLE_SUFFIXES,
        check_format,
        check_output,
        check_output_folder,
        check_sidecar,
        is_damperlab_sidecar,
        read_sidecar,
        sidecar_path,
    )
    command = args.command
    formats = {TABLE: TABLE_SUFFIXES, FIGURE: FIGURE_SUFFIXES}
    own_formats = getattr(args, "output_formats", None) or {}
    folders = FOLDER_OUTPUT_OPTIONS.get(command, ()) + FOLDER_OUTPUT_OPTIONS["*"]
    for name in FILE_OUTPUT_OPTIONS + folders:
        if not hasattr(args, name):
            continue
        value = getattr(args, name)
        if value is None or (command == "sweep" and name == "out"):   # a NetCDF file or a Zarr folder: sweep checks
            continue
        what = "the output folder" if name == "folder" else "--" + name.replace("_", "-")   # a positional DIR
        if name in folders:
            check_output_folder(value, what)
        else:
            check_output(value, what)
            writes = own_formats.get(name) or formats[OUTPUT_KINDS[name]]
            check_format(value, what, writes)
            side = sidecar_path(value)
            if writes is TABLE_SUFFIXES and side.exists() and not is_damperlab_sidecar(read_sidecar(side)):
                check_sidecar(value, what)          # a user's JSON where the table's sidecar would go: refused


#: more warnings than this of one kind (category and the text before its first colon) are said as one line
SAME_KIND_SHOWN = 3


def said_once(notes: list[str], raised: list[warnings.WarningMessage]) -> list[str]:
    """The lines the CLI says on stderr: each input note and each DamperlabWarning once, in order; of many
    warnings of one kind (many rides of one comparison cavitating), the first SAME_KIND_SHOWN and a count.
    Other warnings caught meanwhile are passed on to Python's own display."""
    lines = list(dict.fromkeys(notes))
    kinds: dict[tuple[type, str], int] = {}
    alike: dict[tuple[type, str], list[int]] = {}     # [line index, further warnings that differ in numbers only]
    for w in raised:
        if not issubclass(w.category, DamperlabWarning):
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
            continue
        text = str(w.message)
        if text in lines:
            continue
        # the same warning with other numbers (the rig's preview, move and run of one trajectory; a comparison's
        # runs): said once, with a count
        shape = (w.category, _NUMBER.sub("#", text))
        if shape in alike:
            alike[shape][1] += 1
            continue
        kind = (w.category, text.split(":")[0])
        kinds[kind] = kinds.get(kind, 0) + 1
        if kinds[kind] <= SAME_KIND_SHOWN:
            alike[shape] = [len(lines), 0]
            lines.append(text)
    for i, n in alike.values():
        if n:
            lines[i] += f" (and {n} more like it, with other numbers)"
    for (cat, head), n in kinds.items():
        if n > SAME_KIND_SHOWN:
            lines.append(f"{n - SAME_KIND_SHOWN} more {cat.__name__} like '{head}: ...' (see --json or the result's "
                         "warnings)")
    return lines


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


#: commands that provoke warnings on purpose (the demo strokes dampers into cavitation, beyond the load cell,
#: ...): one line with the count per category instead of each
SUMMARISED_COMMANDS = ("demo",)


def summarised(notes: list[str], raised: list[warnings.WarningMessage]) -> list[str]:
    """Each input note, then one line counting the DamperlabWarnings by category (others passed on)."""
    counts: dict[str, int] = {}
    for w in raised:
        if issubclass(w.category, DamperlabWarning):
            counts[w.category.__name__] = counts.get(w.category.__name__, 0) + 1
        else:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    lines = list(dict.fromkeys(notes))
    if counts:
        lines.append(f"its runs raised {sum(counts.values())} warnings, as a demonstration of the model at its "
                     "limits does: " + ", ".join(f"{n} {cat}" for cat, n in counts.items()))
    return lines


def _on_sigterm(signum: int, frame: Any) -> NoReturn:
    raise SystemExit(128 + signum)             # unwinds: temporary output files are removed, targets untouched


def _import_header_modules() -> None:
    """Import what registers the header rows of damperlab's unmarked CSVs (every model's simulation history, the
    ride history), so that a command that loaded no model (rig export, process) still knows them as its own."""
    from .. import models  # noqa: F401
    from ..vehicle import ride  # noqa: F401


def main(argv: list[str] | None = None) -> int:
    from ..outputs import command_session, register_header_loader
    register_header_loader(_import_header_modules)
    parser = build_parser(command_of(sys.argv[1:] if argv is None else list(argv)))
    args = parser.parse_args(argv)
    previous = None
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:                      # not the main thread (e.g. called from a worker): keep the default
        pass
    try:
        with command_session(args.command, force=bool(getattr(args, "force", False)), inputs=_inputs(args)) as s, \
                warnings.catch_warnings(record=True) as raised:
            # damperlab's warnings (warnings.warn where a result is made) are caught here and said once each,
            # after the command succeeded, with the session's notes about inputs; the commands print none
            warnings.simplefilter("always", DamperlabWarning)
            _check_outputs(args)
            code = int(args.func(args) or 0)
            lines = said_once(s.warnings, raised) if args.command not in SUMMARISED_COMMANDS else \
                summarised(s.warnings, raised)
            for line in lines:
                print(f"damperlab {args.command}: warning: {line}", file=sys.stderr)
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
