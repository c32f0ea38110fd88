"""mkdocs hook: the command-line reference rendered from damperlab's own argparse parsers at build time.

The page ``reference/cli.md`` holds the marker ``<!-- cli-reference -->``; this hook replaces it with the
``--help`` of ``damperlab``, of every command of :data:`damperlab.cli.COMMANDS` and of each of their actions
(``params show``, ``rig run``, ...), so the page cannot go stale: an option added to a parser appears on the
next build. The parsers are this checkout's (``src/`` first on ``sys.path``), as mkdocstrings' ``paths: [src]``
makes the API reference this checkout's, whatever damperlab the environment has installed.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

MARKER = "<!-- cli-reference -->"
WIDTH = "100"          # the help text's line width (argparse reads COLUMNS)
SRC = str(Path(__file__).resolve().parents[2] / "src")


def _actions(parser: argparse.ArgumentParser) -> list[tuple[str, argparse.ArgumentParser]]:
    out = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                out.append((name, sub))
    return out


def _block(title: str, parser: argparse.ArgumentParser, level: int) -> list[str]:
    return [f"{'#' * level} `{title}`", "", "```text", parser.format_help().rstrip(), "```", ""]


def render() -> str:
    """Markdown of every command's help, in the order of ``damperlab --help``."""
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = WIDTH
    if SRC not in sys.path:
        sys.path.insert(0, SRC)
    try:
        from damperlab.cli import COMMANDS, build_parser
        root = build_parser()
        lines = _block("damperlab", root, 2)
        subs = dict(_actions(root))
        for name in COMMANDS:
            lines += _block(f"damperlab {name}", subs[name], 2)
            for action, sp in _actions(subs[name]):
                lines += _block(f"damperlab {name} {action}", sp, 3)
        return "\n".join(lines)
    finally:
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old


def on_page_markdown(markdown: str, page: Any, **kwargs: Any) -> str:
    """Put the rendered help where the page holds the marker."""
    if MARKER not in markdown:
        return markdown
    return markdown.replace(MARKER, render())
