#!/usr/bin/env python3
"""One-stop set-up: `python3 tasks.py demo` or `python3 tasks.py test`.

Creates the virtual environment in .venv at the repository root when it is
missing (or when pyproject.toml changed since it was built), installs damperlab
into it with its dev extra (every extra, as damperlab[all], and pytest, ruff, mypy,
import-linter), then runs the demo or the whole test suite.
Only the standard library is used here, so a fresh machine needs nothing but
Python >= 3.11 with pip and venv.
"""
from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
STAMP = VENV / ".damperlab-installed"


def _fingerprint() -> str:
    return hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()


def _has_pip(py: str) -> bool:
    return subprocess.call([py, "-m", "pip", "--version"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) == 0


def ensure_env() -> None:
    if sys.version_info < (3, 11):
        sys.exit(f"damperlab needs Python >= 3.11; this is {sys.version.split()[0]}.")
    py = str(BIN / "python")
    if not (BIN / "python").exists():
        print(f"creating virtual environment in {VENV}", flush=True)
        try:
            venv.EnvBuilder(with_pip=True).create(VENV)
        except (subprocess.CalledProcessError, OSError) as exc:
            # e.g. Debian's python3 without python3-venv has no ensurepip: make the venv without
            # pip, and let this Python's own pip (>= 22.3, --python) install pip into it
            print(f"venv could not install pip ({exc}); bootstrapping it with this Python's pip", flush=True)
            venv.EnvBuilder(with_pip=False, clear=True).create(VENV)
    if not _has_pip(py):
        if subprocess.call([sys.executable, "-m", "pip", "--python", py, "install", "--quiet", "pip"]) != 0:
            sys.exit(f"cannot install pip into {VENV}: install your system's venv package (Debian/Ubuntu: "
                     "python3-venv) or upgrade pip to >= 22.3, delete .venv and rerun")
    if not STAMP.exists() or STAMP.read_text() != _fingerprint():
        subprocess.check_call([py, "-m", "pip", "install", "--quiet", "--upgrade", "pip"])
        subprocess.check_call([py, "-m", "pip", "install", "--quiet", "-e", f"{ROOT}[dev]"])
        STAMP.write_text(_fingerprint())


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in {"demo", "test"}:
        print("usage: python3 tasks.py demo [demo options] | test [pytest options]")
        return 2
    ensure_env()
    if argv[0] == "demo":
        return subprocess.call([str(BIN / "damperlab"), "demo", *argv[1:]])
    # code quality first (CI enforces it through this command): ruff, then mypy, on src/
    if subprocess.call([str(BIN / "ruff"), "check", "src"], cwd=ROOT) != 0:
        print("ruff found problems in src/ (listed above); fix them, or `ruff check --fix src`", flush=True)
        return 1
    # then the types: mypy on src/damperlab (configured in pyproject.toml, [tool.mypy])
    if subprocess.call([str(BIN / "mypy")], cwd=ROOT) != 0:
        print("mypy found problems in src/ (listed above); fix them", flush=True)
        return 1
    # then the layers of ARCHITECTURE.md: import-linter's contracts in pyproject.toml ([tool.importlinter])
    if subprocess.call([str(BIN / "lint-imports")], cwd=ROOT) != 0:
        print("an import points up the layers (listed above): move the code to the layer where it belongs "
              "(ARCHITECTURE.md); never add an ignore", flush=True)
        return 1
    # loadgroup: tests marked xdist_group run on one worker (the browser tests share one workbench server)
    workers = ["-n", "2", "--dist", "loadgroup"] if not any(a.startswith("-n") for a in argv[1:]) else []
    return subprocess.call([str(BIN / "python"), "-m", "pytest", *workers, *argv[1:]], cwd=ROOT)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
