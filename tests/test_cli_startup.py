"""Start-up of the command line (issue 24): every ``--help``, ``--version`` and ``params`` command loads neither
numba nor scipy, so that it answers at once (``params show --derived`` loads the model on request).

Each command runs in a fresh interpreter (a module imported by one command would hide another's import); what is
asserted is the import, not the time, which a loaded machine cannot promise. The defaults that --help writes out
as text, because the modules that hold them load scipy or numba, are tied to those modules here.
"""
from __future__ import annotations

import json
import re
import os
import subprocess
import sys
from pathlib import Path

import pytest

from damperlab.cli import COMMANDS, build_parser

SRC = Path(__file__).resolve().parents[1] / "src"
HEAVY = ("numba", "scipy")

#: the subcommands of the commands that have them
SUBCOMMANDS = [["rig", "run"], ["rig", "programme"], ["rig", "list"], ["rig", "export"], ["rig", "limits"],
               ["params", "list"], ["params", "show"], ["params", "diff"], ["params", "export"], ["params", "check"]]

PROBE = """
import contextlib, io, json, runpy, sys
sys.argv = ["damperlab"] + json.loads(sys.argv[1])
with contextlib.redirect_stdout(io.StringIO()) as out:
    try:
        runpy.run_module("damperlab", run_name="__main__")
    except SystemExit as exc:
        code = exc.code
    else:
        code = 0
print(json.dumps({"code": code, "printed": len(out.getvalue()),
                  "heavy": [m for m in HEAVY if m in sys.modules]}))
""".replace("HEAVY", repr(HEAVY))


def _probe(argv: list[str]) -> dict:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", PROBE, json.dumps(argv)], capture_output=True, text=True,
                          env=env, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["params", "list"]]
                         + [[name, "--help"] for name in COMMANDS] + [[*sub, "--help"] for sub in SUBCOMMANDS],
                         ids=" ".join)
def test_help_version_and_params_list_load_neither_numba_nor_scipy(argv):
    seen = _probe(argv)
    assert seen["code"] == 0                  # the command answered ...
    assert seen["printed"] > 0                # ... with its text on stdout
    assert seen["heavy"] == [], f"damperlab {' '.join(argv)} imported {seen['heavy']}"


@pytest.mark.parametrize("argv", [["params", "show", "tfx-baseline"], ["params", "show", "tfx-modified-thesis", "--json"],
                                  ["params", "diff", "tfx-baseline", "tfx-modified"]], ids=" ".join)
def test_params_commands_on_a_set_load_neither_numba_nor_scipy(argv):
    # a set's k_s comes from its shim stacks by the plate mechanics (B.1)-(B.6), which need neither
    seen = _probe(argv)
    assert seen["code"] == 0 and seen["printed"] > 0
    assert seen["heavy"] == [], f"damperlab {' '.join(argv)} imported {seen['heavy']}"


def test_params_export_with_a_setting_in_a_fresh_process(tmp_path):
    # the set's k_s is read when the set is written: export --set once said the plate mechanics were not loaded
    seen = _probe(["params", "export", "tfx-baseline", str(tmp_path / "mine"), "--set", "n_c=12"])
    assert seen["code"] == 0 and seen["printed"] > 0 and seen["heavy"] == []
    text = (tmp_path / "mine" / "tfx-baseline.toml").read_text(encoding="utf-8")
    assert re.search(r"^n_c\s*=\s*\{ value = 12,", text.split("[settings]")[1], flags=re.MULTILINE), text


def test_params_show_derived_adds_the_models_values(capsys):
    from damperlab.cli import main

    assert main(["params", "show", "tfx-baseline", "--json"]) == 0
    plain = json.loads(capsys.readouterr().out)
    assert main(["params", "show", "tfx-baseline", "--json", "--derived"]) == 0
    derived = json.loads(capsys.readouterr().out)
    assert "A_c" not in plain and plain["k_s_c"] > 0
    # A_c = pi D_c^2 / 4 of the bore (the model's derived value), the set's own values unchanged
    assert derived["A_c"] == pytest.approx(3.141592653589793 * plain["D_c"] ** 2 / 4, rel=1e-12)
    assert {k: derived[k] for k in plain} == plain


def _help(command: str, option: str, *path: str) -> str:
    parser = build_parser(command)
    for name in (command, *path):
        sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
        parser = sub.choices[name]
    action = next(a for a in parser._actions if option in a.option_strings)
    assert action.default is None             # the default is taken when the command runs, from its module
    return str(action.help)


def test_the_defaults_written_in_the_help_are_those_the_commands_take():
    from damperlab.analysis.metrics import POSITION_CUTOFF_HZ
    from damperlab.measurements.filtering import THESIS_ORDER
    from damperlab.measurements.acquisition import DEFAULT_FORCE_NOISE_N, DEFAULT_POSITION_NOISE_M, DEFAULT_SAMPLE_RATE
    from damperlab.solve import DEFAULT_DT

    assert f"{DEFAULT_DT:g} s for the thesis' damper" in _help("simulate", "--dt")
    for command in ("process", "characterise", "pvp", "design"):
        assert f"(default {THESIS_ORDER}," in _help(command, "--order")
    assert f"(default {POSITION_CUTOFF_HZ:g} Hz" in _help("compare", "--position-cutoff")
    assert f"(default {DEFAULT_SAMPLE_RATE:g} Hz)" in _help("synthesize", "--sample-rate")
    assert f"(default {DEFAULT_FORCE_NOISE_N:g} N)" in _help("synthesize", "--force-noise")
    assert f"(default {DEFAULT_POSITION_NOISE_M:g} m)" in _help("synthesize", "--position-noise")
    assert f"(default {DEFAULT_FORCE_NOISE_N:g} N)" in _help("synth-campaign", "--force-noise")


def test_the_option_defaults_left_to_the_commands_are_the_modules_defaults():
    from damperlab.cli.common import parse_order
    from damperlab.measurements.filtering import THESIS_ORDER

    assert parse_order(None) == THESIS_ORDER
    assert parse_order("4") == 4


def test_one_excitation_option_group_serves_every_command_that_drives_the_damper():
    from damperlab.cli.common import EXCITATION_OPTIONS

    def options(command: str, *path: str) -> dict[str, tuple[str | None, str | None]]:
        parser = build_parser(command)
        for name in (command, *path):
            sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
            parser = sub.choices[name]
        return {o: (a.metavar, a.help) for a in parser._actions for o in a.option_strings}

    simulate, rig_run, synthesize = options("simulate"), options("rig", "run"), options("synthesize")
    for option, (metavar, text) in EXCITATION_OPTIONS.items():
        assert simulate[option][0] == rig_run[option][0] == metavar
        if option != "--step":                # the step is placed differently: from --x0, about mid-stroke
            assert simulate[option][1] == rig_run[option][1] == text
    assert synthesize["--sine"] == simulate["--sine"]
    assert simulate["--trajectory"] == rig_run["--csv"]
    assert simulate["--amplitude"][0] == rig_run["--amplitude"][0] == synthesize["--amplitude"][0] == "A_M"
