"""Issue 9, item 8: matplotlib lives in damperlab.plotting (and the report/CLI front ends), never in the
numerical modules; plot functions draw onto the caller's axes and write nothing."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import damperlab

SRC = Path(damperlab.__file__).parent
NUMERICAL = ("physics", "measurements", "analysis", "fit", "vehicle", "solve", "rig", "sweep", "design", "params",
             "models")


def _modules(package: str) -> list[str]:
    root = SRC / package
    return sorted(f"damperlab.{package}." + ".".join(p.relative_to(root).with_suffix("").parts)
                  for p in root.rglob("*.py") if p.name != "__init__.py") + [f"damperlab.{package}"]


def test_no_numerical_module_mentions_matplotlib():
    # the grep of the issue, done in Python: every file outside plotting/, report/ and cli/
    offenders = [str(p.relative_to(SRC)) for p in SRC.rglob("*.py")
                 if p.relative_to(SRC).parts[0] not in ("plotting", "report", "cli")
                 and "matplotlib" in p.read_text(encoding="utf-8")]
    assert offenders == []


def test_importing_every_numerical_module_leaves_matplotlib_unloaded():
    mods = [m for pkg in NUMERICAL for m in _modules(pkg)]
    code = ("import importlib, sys\n"
            f"for m in {mods!r}:\n"
            "    importlib.import_module(m)\n"
            "bad = sorted(k for k in sys.modules if k == 'matplotlib' or k.startswith('matplotlib.'))\n"
            "print(len(bad), bad[:3])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.startswith("0 "), out
    assert len(mods) > 60          # the walk found the modules (a typo in NUMERICAL would make this pass vacuously)


def test_importing_plotting_does_not_load_matplotlib_either():
    code = "import sys, damperlab.plotting; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


@pytest.fixture
def ax():
    from damperlab.plotting import pyplot
    plt = pyplot()
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def test_a_plot_function_draws_onto_the_given_axes_and_writes_nothing(ax, tmp_path, monkeypatch):
    from damperlab.analysis.characteristics import pvp_from_cycles
    from damperlab.plotting import plot_pvp
    monkeypatch.chdir(tmp_path)
    t = __import__("numpy").linspace(0, 1, 400, endpoint=False)
    v = __import__("numpy").sin(2 * 3.14159 * t)
    pvp = pvp_from_cycles([(v, -1000 * v), (2 * v, -2000 * v)])
    fig = plot_pvp([pvp], ax)
    assert fig is ax.figure and len(ax.lines) >= 2
    assert "(4.5)" in ax.get_ylabel()                  # the force sign is named on the axis
    assert list(tmp_path.iterdir()) == []
