"""Helpers of the workbench's browser tests (test_gui_browser.py, test_honest_gui.py): the Chromium they need,
a ``damperlab gui`` server in a subprocess (loopback only), and the page gestures a user makes."""
from __future__ import annotations

import os
import re
import shutil
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

CHROMIUM = os.environ.get("DAMPERLAB_CHROMIUM", "/usr/bin/chromium")
DAMPERLAB = shutil.which("damperlab", path=str(Path(sys.executable).parent)) or "damperlab"


def chromium_missing() -> str | None:
    """Why the browser tests cannot run here (None: they can); under CI=true a missing browser fails them."""
    import importlib.util
    if Path(CHROMIUM).exists() and importlib.util.find_spec("playwright") is not None:
        return None
    why = (f"no Chromium at {CHROMIUM}: `apt-get install chromium` (as .ci/run does) to run the browser tests"
           if not Path(CHROMIUM).exists() else "no Playwright: `pip install damperlab[test]` to run the browser tests")
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI: {why}", pytrace=False)
    return why


@contextmanager
def chromium() -> Iterator:
    """A headless Chromium driven by Playwright's sync API, closed with its Playwright on leaving.

    While a sync Playwright is open, its event loop runs in a greenlet of this thread and so is this thread's
    running loop: ``asyncio.run`` and a second ``sync_playwright()`` fail in anything that runs meanwhile. The
    ``browser`` fixture (conftest.py) therefore opens one per test module and closes it at the module's end, so
    no running loop is left to the tests that come after on the same process (xdist worker)."""
    from playwright.sync_api import sync_playwright
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"])
        try:
            yield b
        finally:
            b.close()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def server_env() -> dict[str, str]:
    # NiceGUI takes PYTEST_CURRENT_TEST for its own test mode; the workbench here is a real server
    return {k: v for k, v in os.environ.items() if k != "PYTEST_CURRENT_TEST"} | {"PYTHONUNBUFFERED": "1"}


def start(args: list[str], cwd: Path) -> tuple[subprocess.Popen, str]:
    """``damperlab gui ARGS`` in a subprocess and the URL its first line prints (with ?token= when it has one)."""
    proc = subprocess.Popen([DAMPERLAB, "gui", *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=server_env())
    assert proc.stdout is not None
    line = proc.stdout.readline()
    m = re.search(r"(http://\S+)", line)
    if not m:
        proc.kill()
        raise AssertionError(f"damperlab gui printed no URL: {line!r} {proc.stderr.read() if proc.stderr else ''}")
    return proc, m.group(1)


def close_pipes(proc: subprocess.Popen) -> None:
    """Close a stopped server's pipes (left open they are ResourceWarnings, errors under filterwarnings)."""
    for pipe in (proc.stdout, proc.stderr):
        if pipe is not None:
            pipe.close()


def stop(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=20)
    close_pipes(proc)


def wait_up(url: str, proc: subprocess.Popen, timeout: float = 120.0, path: str = "rig") -> None:
    """Wait until the server answers at all (a 403 of a server that wants a token counts as up)."""
    import urllib.error
    import urllib.request
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if proc.poll() is not None:
            raise AssertionError(f"damperlab gui exited with {proc.returncode}: {proc.stderr.read() if proc.stderr else ''}")
        try:
            with urllib.request.urlopen(url + path, timeout=5) as r:
                if r.status == 200:
                    return
        except urllib.error.HTTPError as exc:
            if exc.code == 403:
                return
            time.sleep(0.3)
        except OSError:
            time.sleep(0.3)
    raise AssertionError(f"{url} did not answer within {timeout} s")


def select_field(pg, testid: str):
    """The whole field of a q-select whose test id Quasar puts either on the field or on its inner <input>
    (NiceGUI 4 passes the attributes to the focus target, an <input> whose text is empty): its text shows the
    chosen values as the user sees them."""
    return pg.locator(f'label.q-field:has([data-testid="{testid}"]), .q-field[data-testid="{testid}"]').first


def upload(pg, testid: str, files) -> None:
    """Choose *files* in the upload element *testid* as a user does: its add button opens the file chooser
    (not set_input_files on the hidden <input>, which skips the browser's own file-chooser path)."""
    with pg.expect_file_chooser() as chooser:
        pg.get_by_test_id(testid).locator(".q-uploader__header .q-btn").first.click()
    chooser.value.set_files(files)
