"""Shared fixtures: the bundled baseline and a few reference runs computed once per test process, and the browser
of the workbench's browser tests."""
from __future__ import annotations

import os

from threadpoolctl import threadpool_limits

# One BLAS thread per test process: the suite runs two xdist workers on two cores, and OpenBLAS's threads spin
# while they wait for work, so two workers with two BLAS threads each fought over the cores: the stack design test
# (dense contact solves) took 30 s in the suite and 2.5 s alone, and 5.5 s beside one busy process (2.5 s with one
# BLAS thread). numpy is loaded before this file (by a plugin), so the limit is set on the loaded library; the
# variables give the same to the processes the tests start. numba's threads (NUMBA_NUM_THREADS) are not touched.
threadpool_limits(1, user_api="blas")
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import pytest  # noqa: E402
from _gui import chromium, chromium_missing  # noqa: E402

from damperlab.excitation import Sine  # noqa: E402
from damperlab.params import load_damper  # noqa: E402
from damperlab.solve import simulate  # noqa: E402


@pytest.fixture(scope="session")
def baseline():
    """The default damper (the bounded representative set): for tests that need "a damper"."""
    return load_damper("tfx-baseline")


@pytest.fixture(scope="session")
def thesis_baseline():
    """The thesis-correlation variant: for tests that reproduce the thesis' numbers (chapter 5, Section 5.4)."""
    return load_damper("tfx-baseline-thesis")


@pytest.fixture(scope="session")
def sine_1hz_reference(baseline):
    """One full-stroke 1 Hz cycle at h = 1e-6 s, the convergence reference of Section 5.1 (Fig. 5.1a)."""
    return simulate(baseline, Sine(1.0, baseline.x_max / 2, cycles=1), dt=1e-6, out_dt=1e-4)


@pytest.fixture(scope="module")
def browser():
    """The Chromium of a module's browser tests (test_gui_browser.py, test_honest_gui.py), the one definition
    both use. Module scope, not session: an open sync Playwright makes its event loop this thread's running loop
    (tests/_gui.py: chromium), which a session-long browser would leave to every later test of the worker
    (asyncio.run, another module's Playwright); closed at the module's end, it leaves none."""
    why = chromium_missing()
    if why is not None:
        pytest.skip(why)
    with chromium() as b:
        yield b


#: the test modules that hold the suite's longest work (measured: `pytest --durations`, 2-core machine), longest
#: first: collected ahead of the rest, so that xdist's two workers start them at once and fill in with the many
#: short tests (longest-first scheduling); collected in file order, the browser group or the README's examples
#: started last and ran alone on one worker for a minute or more while the other idled
LONG_FIRST = ("test_gui_browser.py", "test_readme.py", "test_identify.py", "test_core_demo.py", "test_honest_gui.py",
              "test_qa_gui_browser.py", "test_design.py", "test_honest_misc.py", "test_honest_identify.py",
              "test_honest_solvers.py", "test_fit_pipeline.py", "test_sweep.py", "test_sweep_kill.py",
              "test_files_kill.py", "test_honest_fit.py", "test_design_types.py", "test_rig_procedure.py")


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(LONG_FIRST)}
    # a stable sort: within a module (and among the other modules) the order stays the collection's
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))
