"""A lean core and honest extras (issue 25, section 2): a bare ``pip install damperlab`` simulates, processes, fits
and rides; a command whose extra is missing says so in one line with the ``pip install 'damperlab[EXTRA]'``.

Nothing is uninstalled: one fresh interpreter runs the commands with an import hook (a ``sys.meta_path`` finder)
that refuses the extras' packages exactly as an installation without them does (ModuleNotFoundError), and
hands back each command's exit status and messages. The core's dependencies themselves are read from
pyproject.toml.
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from damperlab.errors import DamperlabError
from damperlab.extras import EXTRAS, MissingExtraError, install_hint, missing_message, require

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
#: every package an extra brings, by its import name: the lean interpreter refuses them all
EXTRA_MODULES = ("nicegui", "dask", "distributed", "xarray", "zarr", "h5netcdf", "sqlalchemy", "psycopg",
                 "openpyxl", "h5py", "pyarrow", "weasyprint", "nptdms", "asammdf", "pythonfmu", "fmpy", "mkdocs",
                 "mkdocstrings")
#: what the core needs (pyproject.toml [project] dependencies), by distribution name
CORE = {"numpy", "scipy", "numba", "matplotlib", "pandas", "tqdm", "tabulate"}

RUNNER = r"""
import contextlib, io, json, sys
BLOCKED = set()

class LeanInstall:
    '''Refuses the extras' packages (BLOCKED, by top-level name) as an installation without them does.'''
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None

sys.meta_path.insert(0, LeanInstall())
from damperlab.cli import main
import damperlab.report.demo as demo
done = []
for step in json.loads(sys.argv[1]):
    BLOCKED.clear()
    BLOCKED.update(step["blocked"])
    if "sections" in step:
        demo.SECTIONS[:] = step["sections"]
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            code = main(step["argv"])
        except SystemExit as exc:
            code = exc.code
    done.append({"argv": step["argv"], "code": code, "err": err.getvalue(),
                 "imported": sorted({m.split(".")[0] for m in sys.modules} & set(step["blocked"]))})
print(json.dumps(done))
"""

LEAN = list(EXTRA_MODULES)
#: commands of the core, on an installation without any extra: each exits 0
CORE_COMMANDS = [
    ["simulate", "--damper", "tfx-baseline", "--sine", "1", "--cycles", "1"],
    ["synthesize", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "3", "--seed", "1", "--out", "run.csv"],
    ["process", "run.csv", "--out", "processed.csv"],
    ["pvp", "run.csv", "--out", "pvp.csv"],
    ["synth-campaign", "--damper", "tfx-baseline-thesis", "--quick", "--seed", "3", "--out", "campaign"],
    ["fit", "campaign", "--damper", "tfx-baseline-thesis", "--workers", "1", "--out", "fitted.toml"],
    ["ride", "--road", "B", "--speed", "50", "--damper", "linear:4340", "--length", "100", "--json"],
    ["design", "--help"],
    ["rig", "limits", "--out", "limits.png"],
    ["qa", "spec-from", "tfx-baseline", "--velocities", "0.131,0.262", "--tol-rebound", "0.14",
     "--tol-compression", "0.30", "--out", "spec.toml"],
]
#: commands that need an extra, on the same installation: (argv, the extra its one line names)
EXTRA_COMMANDS = [
    (["gui", "--workdir", "wb"], "gui"),
    (["process", "run.xlsx", "--out", "x.csv"], "io"),
    (["process", "run.tdms", "--out", "x.csv"], "io"),
    (["simulate", "--damper", "tfx-baseline", "--sine", "1", "--cycles", "1", "--out", "sim.xlsx"], "io"),
    (["rig", "run", "--virtual", "--damper", "tfx-baseline", "--sine", "1", "--cycles", "1", "--store", "lab.db"],
     "lab"),
    (["rig", "list", "--store", "lab.db"], "lab"),
    (["qa", "spec.toml", "run.csv", "--out", "qa-out"], "lab"),
    (["sweep", "--damper", "tfx-baseline", "--vary", "n_c=0:40:2", "--freqs", "1", "--workers", "0",
      "--out", "sweep.zarr"], "cluster"),
    (["export", "tfx-baseline", "--format", "fmu", "--out", "damper.fmu"], "fmi"),
]
#: a lab store on PostgreSQL (never reached: the driver is refused first)
PG_URL = "postgresql+psycopg://lab@127.0.0.1:1/store"
#: the demo on a lean install, cut to the two sections that need extras: each is left out with its line
DEMO_SECTIONS = ["damperlab.report.rig_section:section", "damperlab.report.sweep_section:section"]


@pytest.fixture(scope="module")
def lean(tmp_path_factory):
    """The steps run in one fresh interpreter: the core's commands and the extras' with every extra refused,
    the demo, then the sweep with only dask.distributed refused."""
    work = tmp_path_factory.mktemp("lean")
    (work / "run.xlsx").write_bytes(b"PK\x03\x04 not read: the reader refuses before it opens the file")
    (work / "run.tdms").write_bytes(b"TDSm not read: the reader refuses before it opens the file")
    steps = [{"argv": a, "blocked": LEAN} for a in CORE_COMMANDS]
    steps += [{"argv": a, "blocked": LEAN} for a, _ in EXTRA_COMMANDS]
    steps.append({"argv": ["demo", "--quick", "--out", "report"], "blocked": LEAN, "sections": DEMO_SECTIONS})
    # the sweep without a cluster: xarray, dask and zarr there, dask.distributed not
    sweep = ["sweep", "--damper", "tfx-baseline", "--vary", "n_c=0:40:2", "--freqs", "1", "--no-progress"]
    steps.append({"argv": [*sweep, "--workers", "0", "--out", "in-process.zarr"], "blocked": ["distributed"]})
    steps.append({"argv": [*sweep, "--out", "on-a-cluster.zarr"], "blocked": ["distributed"]})
    # a PostgreSQL store without its driver: SQLAlchemy there, psycopg not
    steps.append({"argv": ["rig", "list", "--store", PG_URL], "blocked": ["psycopg"]})
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", RUNNER, json.dumps(steps)], capture_output=True, text=True,
                          env=env, cwd=work, timeout=300, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    results = json.loads(done.stdout.strip().splitlines()[-1])
    return work, {" ".join(r["argv"]): r for r in results}


def test_the_core_commands_run_without_any_extra(lean):
    work, results = lean
    for argv in CORE_COMMANDS:
        r = results[" ".join(argv)]
        assert r["code"] == 0, f"damperlab {' '.join(argv)} on a lean install: {r['err'][-1500:]}"
        assert r["imported"] == [], f"damperlab {' '.join(argv)} imported {r['imported']}"
    # and they did their work: the processed record, the PVP, the fitted set
    for name in ("processed.csv", "pvp.csv", "fitted.toml", "limits.png", "spec.toml"):
        assert (work / name).stat().st_size > 0, name


def test_a_command_whose_extra_is_missing_says_so_in_one_line(lean):
    _, results = lean
    for argv, extra in EXTRA_COMMANDS:
        r = results[" ".join(argv)]
        err = r["err"].strip()
        assert r["code"] == 2, f"damperlab {' '.join(argv)}: exit {r['code']}: {err[-1500:]}"
        assert "\n" not in err and "Traceback" not in err, err          # one line, no traceback
        assert err.startswith(f"damperlab {argv[0]}: error: ") and "which is not installed" in err, err
        assert err.endswith(f"pip install 'damperlab[{extra}]'"), err


def test_the_demo_leaves_out_a_section_whose_extra_is_missing(lean):
    work, results = lean
    r = results["demo --quick --out report"]
    assert r["code"] == 0, r["err"][-1500:]
    page = (work / "report" / "index.html").read_text(encoding="utf-8")
    assert "INCOMPLETE" not in page                   # the finished report, not the partial one
    for part, extra in (("rig", "lab"), ("sweep", "cluster")):
        assert f"Left out: the {part} section" in page
        assert re.search(rf"needs \w+, which is not installed: pip install &#x27;damperlab\[{extra}\]&#x27;", page)


def test_a_sweep_needs_the_cluster_only_on_a_cluster(lean):
    # --workers 0 runs the variants in this process: xarray, dask and zarr, no dask.distributed
    work, results = lean
    sweep = "sweep --damper tfx-baseline --vary n_c=0:40:2 --freqs 1 --no-progress"
    here = results[f"{sweep} --workers 0 --out in-process.zarr"]
    assert here["code"] == 0 and here["imported"] == [], here["err"][-1500:]
    assert json.loads((work / "in-process.zarr" / ".zattrs").read_text())["task"] == "pvp"
    cluster = results[f"{sweep} --out on-a-cluster.zarr"]
    assert cluster["code"] == 2 and "\n" not in cluster["err"].strip()
    assert "needs dask.distributed, which is not installed: pip install 'damperlab[cluster]'" in cluster["err"]
    assert not (work / "on-a-cluster.zarr").exists()


def test_a_postgresql_store_without_its_driver_names_the_lab_extra(lean):
    _, results = lean
    r = results[f"rig list --store {PG_URL}"]
    assert r["code"] == 2 and "\n" not in r["err"].strip(), r["err"][-1500:]
    assert r["err"].strip() == (f"damperlab rig: error: store {PG_URL} needs psycopg, which is not installed: "
                                "pip install 'damperlab[lab]'")


def _name(requirement: str) -> str:
    return re.split(r"[\s\[<>=!~;]", requirement, maxsplit=1)[0].lower()


def test_the_core_dependencies_hold_none_of_the_extras():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    core = {_name(r) for r in project["dependencies"]}
    extras = project["optional-dependencies"]
    assert core == CORE
    for extra, (_, packages) in EXTRAS.items():
        declared = {_name(r) for r in extras[extra] if not r.startswith("damperlab[")}
        implied = set().union(*({_name(x) for x in extras[e]} for r in extras[extra] if r.startswith("damperlab[")
                                for e in r[len("damperlab["):-1].split(",")))
        # damperlab.extras.EXTRAS (what the messages and the docs say) is what pyproject.toml installs
        assert declared | implied == {p.lower() for p in packages}, extra
        assert not declared & core, f"the {extra} extra's packages are in the core"
    assert set(extras["all"][0][len("damperlab["):-1].split(",")) == set(EXTRAS)
    assert any(r.startswith("damperlab[") and "all" in r and "test" in r for r in extras["dev"])   # tasks.py


def test_require_names_the_extra_and_its_pip_install():
    with pytest.raises(MissingExtraError) as info:
        require("damperlab_no_such_package", "io", "reading run.xyz")
    assert str(info.value) == ("reading run.xyz needs damperlab_no_such_package, which is not installed: "
                               "pip install 'damperlab[io]'")
    assert isinstance(info.value, DamperlabError)          # the command line prints it as one line, exit 2
    assert require("json", "io", "x").dumps([1]) == "[1]"
    # a broken install (another module missing inside the package) names the module that was missing
    line = missing_message("zarr", "cluster", "damperlab sweep", ModuleNotFoundError("No module named 'numcodecs'",
                                                                                    name="numcodecs"))
    assert line.endswith("pip install 'damperlab[cluster]' (ModuleNotFoundError: No module named 'numcodecs')")
    assert install_hint("all") == "pip install 'damperlab[all]'"
    with pytest.raises(ValueError, match="extra 'gpu': not one of gui, cluster, lab, io, fmi, docs, all"):
        install_hint("gpu")


def test_every_module_that_imports_an_extra_goes_through_require():
    # an extra's package is imported only in a module that asks for it through damperlab.extras.require (the
    # one-line refusal); the workbench's pages run only under damperlab.gui.app.serve, which requires NiceGUI
    import ast
    unguarded, checked = [], []
    for path in sorted((SRC / "damperlab").rglob("*.py")):
        if "gui" in path.relative_to(SRC / "damperlab").parts[:1]:
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        imported = {alias.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.Import)
                    for alias in node.names}
        imported |= {node.module.split(".")[0] for node in ast.walk(tree)
                     if isinstance(node, ast.ImportFrom) and node.module and not node.level}
        calls = {node.func.id for node in ast.walk(tree) if isinstance(node, ast.Call)
                 and isinstance(node.func, ast.Name)}
        if imported & set(EXTRA_MODULES):
            checked.append(path.relative_to(SRC).as_posix())
            if "require" not in calls:
                unguarded.append(f"{path.relative_to(SRC)}: {sorted(imported & set(EXTRA_MODULES))}")
    assert unguarded == []
    # the check saw the import sites: the stores (SQLAlchemy), the sweep (dask), the loggers' writer, the FMU
    assert {"damperlab/rig/store.py", "damperlab/qa/store.py", "damperlab/sweep/engine.py",
            "damperlab/measurements/write_loggers.py", "damperlab/analysis/fmu.py"} <= set(checked)
