"""CLI basics of issue 9, item 7: --version, python -m damperlab, lazy imports, help on every subcommand."""
from __future__ import annotations

import argparse
import importlib
import subprocess
import sys

import pytest

import damperlab
from damperlab.cli import COMMAND_MODULES, COMMANDS, _parsers, build_parser

_PROBE = """
import contextlib, io, sys
from damperlab.cli import main
out = io.StringIO()
with contextlib.redirect_stdout(out):
    try:
        code = main({argv!r})
    except SystemExit as exc:
        code = exc.code
heavy = sorted(m for m in ("numba", "scipy", "matplotlib") if m in sys.modules)
print(repr((code, heavy, out.getvalue())))
"""


@pytest.mark.parametrize("argv", [["--version"], ["--help"], ["params", "list"], ["params", "--help"]])
def test_light_commands_import_neither_numba_nor_scipy(argv):
    """A fresh interpreter runs the command, then lists which heavy modules it imported (none may be)."""
    run = subprocess.run([sys.executable, "-c", _PROBE.format(argv=argv)], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    code, heavy, out = eval(run.stdout.strip().splitlines()[-1])
    assert code in (0, None)
    assert heavy == [], f"damperlab {' '.join(argv)} imported {heavy}"
    assert out.strip()                         # it printed something (the version, the help, the sets)


def test_version_and_python_m():
    run = subprocess.run([sys.executable, "-m", "damperlab", "--version"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0
    assert run.stdout.strip() == f"damperlab {damperlab.__version__}"


def test_params_list_names_every_bundled_set_with_its_type(capsys):
    from damperlab.cli import main
    from damperlab.params import list_dampers, load_damper
    assert main(["params", "list"]) == 0
    out = capsys.readouterr().out
    for name in list_dampers():
        line = next(ln for ln in out.splitlines() if ln.split()[:1] == [name])
        assert load_damper(name).type in line      # the type read from [meta] is the loaded set's type


def test_lazy_package_attributes():
    """The names damperlab exports resolve on first use to the objects of their modules."""
    from damperlab.excitation import Sine
    from damperlab.solve import simulate
    assert damperlab.Sine is Sine and damperlab.simulate is simulate
    assert set(damperlab.__all__) <= set(dir(damperlab))
    with pytest.raises(AttributeError):
        damperlab.no_such_name  # noqa: B018


def test_every_subcommand_has_help():
    """Walk the full parser: every command and every action below it has a one-line help."""
    parser = build_parser()
    missing = []
    for p in _parsers(parser):
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                helped = {a.dest for a in action._choices_actions if a.help}
                missing += [f"{p.prog} {name}" for name in action.choices if name not in helped]
    assert missing == []


def test_every_argument_has_help():
    """Every option and positional of every command says what it is in --help."""
    skip = (argparse._HelpAction, argparse._SubParsersAction, argparse._VersionAction)
    missing = [f"{p.prog} {a.option_strings or a.dest}" for p in _parsers(build_parser()) for a in p._actions
               if not isinstance(a, skip) and not a.help]
    assert missing == []


def test_command_table_matches_the_modules():
    """The description table that `--help` reads matches what each command module registers."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    registered = {a.dest: (a.help or "") for a in sub._choices_actions}
    assert set(registered) == set(COMMANDS)
    for name, (module, help_text) in COMMANDS.items():
        assert module in COMMAND_MODULES
        assert registered[name] == help_text, name
        importlib.import_module(f"damperlab.cli.{module}")


def test_lazy_parser_parses_like_the_full_one():
    full = build_parser().parse_args(["params", "show", "tfx-baseline", "--json"])
    lazy = build_parser("params").parse_args(["params", "show", "tfx-baseline", "--json"])
    assert vars(full).keys() == vars(lazy).keys() and full.damper == lazy.damper
