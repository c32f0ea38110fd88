"""Helpers of the bad-input corpus and the file-safety tests (issue 17): run the CLI in-process and check
that a refusal is one line naming the input, with no traceback, no NaN/null output and inputs unchanged."""
from __future__ import annotations

import contextlib
import hashlib
import io
import json
import math
from pathlib import Path
from typing import Any

from damperlab.cli import main


def sha(path: str | Path) -> str:
    p = Path(path)
    if p.is_dir():
        h = hashlib.sha256()
        for f in sorted(p.rglob("*")):
            if f.is_file():
                h.update(f.relative_to(p).as_posix().encode())
                h.update(f.read_bytes())
        return h.hexdigest()
    return hashlib.sha256(p.read_bytes()).hexdigest()


def cli(*argv: Any) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``damperlab ARGV`` run in this process (argparse exits caught)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:
            code = int(exc.code) if isinstance(exc.code, int) else 2
    return code, out.getvalue(), err.getvalue()


def assert_refused(code: int, err: str, *names: str, exit_code: int = 2) -> None:
    """A refusal: the exit code, exactly one line on stderr that names every one of *names*, no traceback."""
    assert code == exit_code, f"exit {code}, stderr: {err!r}"
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, f"not one line: {err!r}"
    assert "internal error" not in err, err
    for n in names:
        assert str(n) in err, f"{n!r} not named in {err!r}"


def no_nan_or_null(text: str, *, allow_null: bool = False) -> None:
    """No NaN, inf or null anywhere in a JSON document or a CSV file's text. *allow_null*: the command's JSON
    uses null for a value that is absent by design (e.g. no temperature channel), not for a failed number."""
    low = text.lower()
    for bad in ("nan", "inf") + (() if allow_null else ("null",)):
        for tok in low.replace(",", " ").replace(":", " ").replace("[", " ").replace("]", " ").split():
            assert tok.strip('"') not in (bad, "-" + bad, "+" + bad), f"{bad} in output: {text[:200]!r}"
    try:
        doc = json.loads(text)
    except ValueError:
        return

    def walk(v: Any) -> None:
        if isinstance(v, float):
            assert math.isfinite(v)
        elif isinstance(v, dict):
            for x in v.values():
                walk(x)
        elif isinstance(v, list):
            for x in v:
                walk(x)
    walk(doc)
