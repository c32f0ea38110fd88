"""Issue 17, section 1: a killed run (SIGINT, SIGTERM, SIGKILL mid-write) leaves the previous file, and two runs
writing one path at once leave one complete file. Real `damperlab simulate` processes, so marked slow."""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from _signals import interruptible
from _badinput import sha

import damperlab

# one worker runs this module: its module-scoped fixtures (expensive runs) are then computed once, not once
# on each xdist worker that draws one of its tests
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("files_kill")]

# a 5 Hz sine of 60 cycles at h = 1e-4 s: 120 001 rows of 20 columns, about 30 MB of CSV written over a second or two
BIG = ["simulate", "--damper", "tfx-baseline", "--sine", "5", "--amplitude", "20 mm", "--cycles", "60"]


_STARTED: list[subprocess.Popen] = []


def _damperlab(argv, **kw):
    code = "import sys; from damperlab.cli import main; sys.exit(main(sys.argv[1:]))"
    p = subprocess.Popen([sys.executable, "-c", code, *map(str, argv)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, preexec_fn=interruptible, **kw)
    _STARTED.append(p)
    return p


@pytest.fixture(autouse=True)
def _close_the_pipes():
    """Each started process ended and its pipes closed with the test that started it (no ResourceWarning)."""
    yield
    while _STARTED:
        p = _STARTED.pop()
        if p.poll() is None:
            p.kill()
            p.wait(timeout=60)
        for pipe in (p.stdout, p.stderr):
            if pipe is not None:
                pipe.close()


def _parts(folder: Path) -> list[Path]:
    return [p for p in folder.iterdir() if p.name.endswith(".part")]


@pytest.fixture(scope="module")
def previous(tmp_path_factory):
    """damperlab's own earlier output (so it may be replaced without --force), and its checksum."""
    d = tmp_path_factory.mktemp("kill")
    out = d / "previous.csv"
    p = _damperlab(["simulate", "--damper", "tfx-baseline", "--sine", "5", "--amplitude", "20 mm", "--cycles", "2",
                    "--out", out])
    assert p.wait(timeout=120) == 0, p.stderr.read()
    return out


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL], ids=["SIGINT", "SIGTERM", "SIGKILL"])
def test_a_run_killed_mid_write_leaves_the_previous_file(sig, previous, tmp_path):
    out = tmp_path / "run.csv"
    out.write_bytes(previous.read_bytes())
    before = sha(out)
    p = _damperlab([*BIG, "--out", out])
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and p.poll() is None:
        parts = _parts(tmp_path)
        if parts and parts[0].stat().st_size > 1_000_000:        # well into the write
            break
        time.sleep(0.01)
    assert p.poll() is None, f"finished before it could be killed: {p.stderr.read()}"
    p.send_signal(sig)
    code = p.wait(timeout=60)
    err = p.stderr.read()
    assert code != 0
    assert sha(out) == before, "the previous file was changed"
    assert "Traceback" not in err, err
    if sig != signal.SIGKILL:          # SIGKILL cannot be caught: its hidden .part file may stay, the target is intact
        assert not _parts(tmp_path), "a temporary file was left behind"
        assert "no output was left half-written" in err


def test_two_runs_writing_one_path_leave_one_complete_file(tmp_path):
    out = tmp_path / "same.csv"
    runs = [_damperlab(["simulate", "--damper", "tfx-baseline", "--sine", "5", "--amplitude", "20 mm",
                        "--cycles", str(c), "--out", out]) for c in (20, 21)]
    for p in runs:
        assert p.wait(timeout=180) == 0, p.stderr.read()
    lines = out.read_text().splitlines()
    assert sum(1 for ln in lines if ln.startswith("t_s")) == 1                    # one header
    fields = {ln.count(",") for ln in lines}
    assert len(fields) == 1                                                         # no mixed rows
    assert len(lines) - 1 in (int(20 / 5 / 1e-4) + 1, int(21 / 5 / 1e-4) + 1)       # one whole run's rows
    assert not _parts(tmp_path)


NOBODY = 65534


def _as_nobody():
    """preexec_fn: become uid/gid 65534 with no supplementary groups (root's group would still read root's files)."""
    os.setgroups([])
    os.setgid(NOBODY)
    os.setuid(NOBODY)


def _python_for_nobody(tmpdir: str) -> tuple[str, dict[str, str]]:
    """An interpreter that uid 65534 can run on its own standard library, importing this damperlab and numba.

    sys.executable first; a virtual environment's interpreter runs its base installation's standard library,
    which may live under a home folder only root can read (pyenv under /root): there it fails, or falls back
    to another installation's standard library. Then a system interpreter of the same version, given this
    install's site-packages on PYTHONPATH. None works: skip, with what each attempt said.
    """
    here = Path(damperlab.__file__).resolve().parents[1]      # the folder damperlab is imported from
    site = [p for p in sys.path if p.endswith("site-packages")]
    version = f"{sys.version_info[0]}.{sys.version_info[1]}"
    env = {"PATH": os.environ.get("PATH", ""), "HOME": "/nonexistent-home", "TMPDIR": tmpdir,
           "PYTHONPATH": os.pathsep.join([str(here), *site])}
    probe = ("import os, sys, numba, damperlab; "
             "print(sys.base_prefix, damperlab.__file__, os.access(os.path.dirname(damperlab.__file__), os.W_OK))")
    candidates = dict.fromkeys([sys.executable, *(shutil.which(f"python{version}", path=d) or ""
                                                  for d in ("/usr/local/bin", "/usr/bin", env["PATH"]))])
    tried = []
    for python in filter(None, candidates):
        own = subprocess.run([python, "-c", "import sys; print(sys.base_prefix, '%d.%d' % sys.version_info[:2])"],
                             capture_output=True, text=True, timeout=60)
        if own.returncode != 0 or own.stdout.split()[-1] != version:
            tried.append(f"{python}: not Python {version}")
            continue
        p = subprocess.run([python, "-c", probe], env=env, cwd="/", capture_output=True, text=True, timeout=300,
                           preexec_fn=_as_nobody)
        if p.returncode != 0:
            tried.append(f"{python}: {(p.stderr.strip().splitlines() or [f'exit {p.returncode}'])[-1]}")
        elif p.stdout.split()[0] != own.stdout.split()[0]:
            tried.append(f"{python}: runs on the standard library of {p.stdout.split()[0]}, not its own "
                         f"{own.stdout.split()[0]} (not readable for uid {NOBODY})")
        elif Path(p.stdout.split()[1]).resolve() != Path(damperlab.__file__).resolve():
            tried.append(f"{python}: imports another damperlab, {p.stdout.split()[1]}")
        elif p.stdout.split()[2] == "True":
            pytest.skip(f"uid {NOBODY} can write the install {here}: the experiment needs one it cannot write")
        else:
            return python, env
    pytest.skip(f"uid {NOBODY} can run no interpreter for this install: " + "; ".join(tried))


@pytest.mark.skipif(not hasattr(os, "getuid") or os.getuid() != 0, reason="needs root to run as another user")
def test_import_works_for_a_user_who_can_write_neither_the_install_nor_home():
    """numba's cache falls back to $TMPDIR (damperlab._numba_env) instead of crashing on import."""
    tmpdir = tempfile.mkdtemp(prefix="damperlab-nobody-")        # a TMPDIR of this test's own, writable by 65534
    try:
        os.chmod(tmpdir, 0o1777)
        python, env = _python_for_nobody(tmpdir)
        code = ("import damperlab, damperlab.solve, damperlab._numba_env as e; "
                "import damperlab.cli; print(e.CACHE)")
        p = subprocess.run([python, "-c", code], env=env, cwd="/", capture_output=True, text=True, timeout=300,
                           preexec_fn=_as_nobody)
        assert p.returncode == 0, p.stderr
        assert p.stdout.strip() == f"{tmpdir}/damperlab-numba-{NOBODY}", p.stdout
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)


def test_numba_cache_falls_back_to_none_where_nothing_is_writable(monkeypatch, tmp_path):
    import numba.core.config as config
    from numba.core import dispatcher

    from damperlab import _numba_env
    monkeypatch.setattr(dispatcher.Dispatcher, "enable_caching", dispatcher.Dispatcher.enable_caching)  # restored
    monkeypatch.setattr(config, "CACHE_DIR", config.CACHE_DIR)
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    # only a private temp folder is writable (not /tmp itself: a checkout under /tmp would count as in-tree)
    fake_tmp = str(tmp_path / "tmp")
    monkeypatch.setattr(_numba_env, "_writable", lambda folder: str(folder).startswith(fake_tmp))
    monkeypatch.setattr(_numba_env.tempfile, "gettempdir", lambda: fake_tmp)
    assert _numba_env.configure() == f"{fake_tmp}/damperlab-numba-{os.getuid()}"
    assert os.environ["NUMBA_CACHE_DIR"] == config.CACHE_DIR == f"{fake_tmp}/damperlab-numba-{os.getuid()}"
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setattr(_numba_env, "_writable", lambda folder: False)
    original = dispatcher.Dispatcher.enable_caching
    assert _numba_env.configure() == "off"
    assert dispatcher.Dispatcher.enable_caching is not original


def test_a_demo_killed_mid_way_leaves_an_index_that_says_incomplete(tmp_path):
    out = tmp_path / "report"
    p = _damperlab(["demo", "--quick", "--out", out])
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline and p.poll() is None:
        if (out / "index.html").exists() and list(out.glob("*.png")):
            break
        time.sleep(0.05)
    assert p.poll() is None, f"the demo ended before it could be killed: {p.stderr.read()}"
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=60)
    page = (out / "index.html").read_text()
    assert "INCOMPLETE REPORT" in page and "has not finished it" in page
