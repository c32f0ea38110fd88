"""A throw-away PostgreSQL server for the lab-store tests: initdb + pg_ctl in a temporary folder on a free port.

Debian's ``postgresql`` package puts its binaries in /usr/lib/postgresql/<version>/bin (not on PATH);
``.ci/run`` installs the package when it is missing. PostgreSQL refuses to run as root, so as root the
server runs as the ``postgres`` user the package creates. Outside CI (env CI unset) a machine without
the binaries skips these tests with the reason; in CI they must run.
"""
from __future__ import annotations

import glob
import os
import pwd
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path


def pg_bin() -> Path | None:
    cands = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"), key=lambda p: int(p.split("/")[4])
                   if p.split("/")[4].isdigit() else 0)
    if cands:
        return Path(cands[-1]).parent
    found = shutil.which("initdb")
    return Path(found).parent if found else None


def pg_unavailable() -> str | None:
    """Why a throw-away server cannot be started here (None: it can): no server binaries, or, as root (which
    PostgreSQL refuses), no ``postgres`` account or no ``runuser`` to run it as that account."""
    if pg_bin() is None:
        return "PostgreSQL server binaries (initdb/pg_ctl) not installed: apt-get install -y postgresql"
    if os.geteuid() == 0:
        try:
            pwd.getpwnam("postgres")
        except KeyError:
            return "running as root, and there is no 'postgres' account to run the server as (PostgreSQL refuses root)"
        if shutil.which("runuser") is None:
            return "running as root without runuser, which is needed to start the server as 'postgres'"
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class TempPostgres:
    """initdb, start on a free port with trust auth on 127.0.0.1, yield a URL, stop and delete."""

    def __init__(self) -> None:
        b = pg_bin()
        if b is None:
            raise FileNotFoundError("PostgreSQL server binaries (initdb, pg_ctl) not found; install Debian's "
                                    "postgresql package (apt-get install -y postgresql)")
        self.bin = b
        self.root = Path(tempfile.mkdtemp(prefix="damperlab-pg-"))
        self.data = self.root / "data"
        self.port = _free_port()
        self.user = "damperlab"
        self.as_user: list[str] = []
        if os.geteuid() == 0:
            pw = pwd.getpwnam("postgres")          # created by the Debian package
            os.chown(self.root, pw.pw_uid, pw.pw_gid)
            self.as_user = ["runuser", "-u", "postgres", "--"]

    def _run(self, *args: str, timeout: float = 120) -> None:
        subprocess.run([*self.as_user, *args], check=True, capture_output=True, timeout=timeout, cwd="/")

    def start(self) -> str:
        self._run(str(self.bin / "initdb"), "-D", str(self.data), "-U", self.user, "--auth=trust", "-E", "UTF8", "--locale=C",
                  "--no-sync")
        for attempt in range(3):
            try:
                self._run(str(self.bin / "pg_ctl"), "-D", str(self.data), "-w", "-t", "60", "-l",
                          str(self.root / "log"), "-o",
                          f"-p {self.port} -k {self.root} -c listen_addresses=127.0.0.1 -c fsync=off", "start")
                break
            except subprocess.CalledProcessError:
                if attempt == 2:
                    raise
                self.port = _free_port()          # the port was taken meanwhile
                time.sleep(0.5)
        return f"postgresql+psycopg://{self.user}@127.0.0.1:{self.port}/postgres"

    def create_database(self, name: str) -> str:
        self._run(str(self.bin / "createdb"), "-h", "127.0.0.1", "-p", str(self.port), "-U", self.user, name)
        return f"postgresql+psycopg://{self.user}@127.0.0.1:{self.port}/{name}"

    def stop(self) -> None:
        try:
            self._run(str(self.bin / "pg_ctl"), "-D", str(self.data), "-m", "immediate", "-w", "stop", timeout=60)
        except (subprocess.CalledProcessError, subprocess.TimeoutExpired, FileNotFoundError):
            pass
        shutil.rmtree(self.root, ignore_errors=True)
