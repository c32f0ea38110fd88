"""The documentation site builds strictly (issue 25, section 1): ``mkdocs build --strict`` with no warning.

mkdocs.yml at the repository root builds docs/ with mkdocs-material and mkdocstrings (the API reference from
the numpydoc docstrings of src/damperlab, read statically by griffe: nothing is imported) and the hook
docs/hooks/cli_reference.py (the command-line reference from the argparse parsers, which it imports). Strict
mode turns every warning into a failure: a broken link or image, a page left out of the navigation, a
docstring reference that does not resolve, an API block naming a module that no longer exists.
"""
from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NEEDED = ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python")


def _missing() -> list[str]:
    out = []
    for name in NEEDED:
        try:
            found = importlib.util.find_spec(name) is not None
        except ModuleNotFoundError:
            found = False
        if not found:
            out.append(name)
    return out


def test_mkdocs_build_strict_renders_the_api_and_the_cli(tmp_path):
    # one test, one build (about 3 s alone, 10-15 s beside the other xdist worker): a module fixture would
    # build once on each worker that draws one of several tests
    missing = _missing()
    if missing:
        pytest.skip(f"the docs extra is not installed (missing {', '.join(missing)}): pip install -e '.[docs]'")
    out = tmp_path / "site"
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    env["NO_MKDOCS_2_WARNING"] = "1"           # material's notice about mkdocs 2 (not a build warning)
    p = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"),
                        "-d", str(out)], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-4000:]
    assert "WARNING" not in p.stderr and "Traceback" not in p.stderr, p.stderr[-4000:]

    # the command-line reference: every command's help, rendered from its parser by docs/hooks/cli_reference.py
    from damperlab.cli import COMMANDS
    html = (out / "reference" / "cli" / "index.html").read_text(encoding="utf-8")
    assert "cli-reference" not in html                 # the marker was replaced
    for name in COMMANDS:
        assert f"usage: damperlab {name}" in html, name
    assert "--gas-compensate" in html and "--trajectory" in html       # options, not only the command list

    # the API reference: headings of the documented objects, from the docstrings
    html = (out / "reference" / "api" / "fit" / "index.html").read_text(encoding="utf-8")
    assert 'id="damperlab.fit.Campaign"' in html and "doc-heading" in html
    model = (out / "concepts" / "model" / "index.html").read_text(encoding="utf-8")
    assert "(4.23)" in model and "arithmatex" in model                 # the equations, for MathJax


def test_every_public_package_has_an_api_page():
    # a package added later needs its `::: damperlab.NAME` block (cli is documented by its parsers instead)
    blocks = "\n".join(p.read_text(encoding="utf-8") for p in (ROOT / "docs" / "reference" / "api").glob("*.md"))
    packages = sorted(p.parent.name for p in (ROOT / "src" / "damperlab").glob("*/__init__.py"))
    missing = [name for name in packages if name != "cli" and f"::: damperlab.{name}\n" not in blocks]
    assert not missing, missing
    assert "::: damperlab\n" in blocks
