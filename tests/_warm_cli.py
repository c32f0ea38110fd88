"""A warm ``damperlab`` for the tests that run documented shell examples (test_readme.py).

Each ``damperlab`` line of a README block is a new process that spends 0.5-0.7 s importing numpy, scipy, numba,
matplotlib and the package before it does 0.1-0.3 s of work. Here one server process imports them once and
forks a child for each command: the child takes the caller's stdin, stdout and stderr (passed over a UNIX socket
as file descriptors), its working folder, its environment and its arguments, runs :func:`damperlab.cli.main`
exactly as the console script does, and hands back the exit status. The shell examples still run as written, by
bash, with ``damperlab`` on PATH; only the interpreter's start-up is shared. A cold start is tested where it
matters (tests/test_cli_startup.py, the kill and exit-code tests run the real console script), and
``DAMPERLAB_TEST_COLD_CLI=1`` makes the README tests use the real console script too.

A server that does not start fails the tests that use it; a command whose connection fails runs the real console
script.

Usage: ``with warm_cli(env) as bin_dir:`` puts the shim ``damperlab`` into *bin_dir* (first on PATH).
"""
from __future__ import annotations

import contextlib
import json
import os
import socket
import struct
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

# the shim: the venv's interpreter without site (-S) or user environment (-E): about 15 ms to start
SHIM = """#!{python} -SE
import json, os, socket, struct, sys
real = {real!r}
try:
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.connect({sock!r})
except OSError:
    os.execv(real, [real, *sys.argv[1:]])
msg = json.dumps({{"argv": sys.argv[1:], "cwd": os.getcwd(), "env": dict(os.environ)}}).encode()
socket.send_fds(s, [struct.pack("!Q", len(msg)) + msg], [0, 1, 2])
data = b""
while len(data) < 4:
    chunk = s.recv(4 - len(data))
    if not chunk:
        sys.stderr.write("damperlab (warm test server): the command's process ended without an exit status\\n")
        sys.exit(70)
    data += chunk
sys.exit(struct.unpack("!i", data)[0])
"""


def _recv_exact(conn: socket.socket, n: int, fds: list[int]) -> bytes:
    data = b""
    while len(data) < n:
        chunk, got, _, _ = socket.recv_fds(conn, n - len(data), 3)
        if not chunk:
            raise ConnectionError("the shim closed the connection")
        fds.extend(got)
        data += chunk
    return data


def _child(conn: socket.socket) -> None:
    """In the forked child: become the caller's process and run the CLI (never returns)."""
    import signal
    signal.signal(signal.SIGCHLD, signal.SIG_DFL)      # the server's auto-reaping would break subprocess.wait here
    code = 70
    try:
        fds: list[int] = []
        (n,) = struct.unpack("!Q", _recv_exact(conn, 8, fds))
        req = json.loads(_recv_exact(conn, n, fds))
        for target, fd in zip((0, 1, 2), fds, strict=True):
            os.dup2(fd, target)
            os.close(fd)
        os.chdir(req["cwd"])
        os.environ.clear()
        os.environ.update(req["env"])
        sys.argv = ["damperlab", *req["argv"]]
        from damperlab.cli import main
        try:
            code = main(req["argv"])
            code = 0 if code is None else int(code)
        except SystemExit as e:          # argparse's --help / usage errors, as the console script would exit
            code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
            if not isinstance(e.code, int) and e.code is not None:
                print(e.code, file=sys.stderr)
    except BaseException:                 # noqa: BLE001 - reported to the caller as the console script would
        import traceback
        traceback.print_exc()
        code = 1
    finally:
        with contextlib.suppress(Exception):
            sys.stdout.flush()
            sys.stderr.flush()
        with contextlib.suppress(Exception):
            conn.sendall(struct.pack("!i", code))
        os._exit(code)


def serve(path: str) -> None:
    """The server: import what every command imports, then fork a child per connection."""
    import signal
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401
    import numba  # noqa: F401
    import scipy.integrate  # noqa: F401
    import scipy.optimize  # noqa: F401
    import scipy.signal  # noqa: F401

    import damperlab.analysis  # noqa: F401
    import damperlab.cli  # noqa: F401
    import damperlab.measurements  # noqa: F401
    import damperlab.physics.shimstack  # noqa: F401
    import damperlab.solve  # noqa: F401
    signal.signal(signal.SIGCHLD, signal.SIG_IGN)          # the children are reaped by the kernel
    srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    srv.bind(path)
    srv.listen(16)
    print("ready", flush=True)
    while True:
        conn, _ = srv.accept()
        if os.fork() == 0:
            srv.close()
            _child(conn)
        conn.close()


@contextlib.contextmanager
def warm_cli(env: dict[str, str]) -> Iterator[Path | None]:
    """A folder holding the warm ``damperlab`` shim (None with DAMPERLAB_TEST_COLD_CLI=1), the server running."""
    if os.environ.get("DAMPERLAB_TEST_COLD_CLI") == "1" or not hasattr(socket, "send_fds"):
        yield None
        return
    real = str(Path(sys.executable).parent / "damperlab")
    with tempfile.TemporaryDirectory(prefix="dl-warm-") as d:
        sock = os.path.join(d, "s")
        server = subprocess.Popen([sys.executable, __file__, "serve", sock], env=env, stdout=subprocess.PIPE,
                                  stdin=subprocess.DEVNULL, text=True)
        try:
            line = server.stdout.readline() if server.stdout else ""
            if line.strip() != "ready":     # a server that cannot start is a failure to see, not a cold fallback
                raise RuntimeError(f"the warm damperlab server did not start (exit {server.poll()}); "
                                   "DAMPERLAB_TEST_COLD_CLI=1 runs the console script instead")
            shim = Path(d) / "bin" / "damperlab"
            shim.parent.mkdir()
            shim.write_text(SHIM.format(python=sys.executable, real=real, sock=sock))
            shim.chmod(0o755)
            yield shim.parent
        finally:
            server.kill()
            server.wait()
            if server.stdout:
                server.stdout.close()


if __name__ == "__main__" and sys.argv[1:2] == ["serve"]:
    serve(sys.argv[2])
