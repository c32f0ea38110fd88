"""A minimal, dependency-free HTML report builder.

Figures are PNG files written next to ``index.html`` and referenced by
relative path, so a report folder can be zipped and mailed as it is.
"""
from __future__ import annotations

import datetime as _dt
import html
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..outputs import check_output_folder, write_text

_CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
h1{border-bottom:2px solid #345}h2{margin-top:2em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}
th{background:#eef}td:first-child,th:first-child{text-align:left}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}figcaption{font-size:90%;color:#555}
.note{background:#fff8e0;border-left:4px solid #e0b000;padding:.5em 1em}
"""


#: damperlab's mark in every page it writes (how it recognises its own report folders, damperlab.outputs)
_GENERATOR = "<meta name='generator' content='written by damperlab'>"


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return html.escape(str(v))


class Report:
    """Collects sections and writes ``index.html`` into *outdir*.

    Parameters
    ----------
    outdir : str or Path
        The report folder (created; one holding files damperlab did not write needs --force).
    title : str
        The page's title.
    """

    def __init__(self, outdir: str | Path, title: str):
        self.outdir = check_output_folder(outdir, "report folder")
        try:
            self.outdir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise DamperlabError(f"report folder {str(outdir)!r}: cannot be created ({exc.strerror})") from None
        self.title = title
        self._parts: list[str] = []
        self._sections: list[str] = []
        self._started = _dt.datetime.now()
        self._write_incomplete()

    def _incomplete_note(self, progress: str = "") -> str:
        """The banner of a page that is not the finished report: when it was started, and what is in it."""
        return (f"<p class='note' style='background:#fdd;padding:1em'><b>INCOMPLETE REPORT.</b> damperlab started "
                f"writing this report on {self._started:%Y-%m-%d %H:%M:%S} and has not finished it{progress}. If no "
                "run is still going, it was stopped before the end: run it again.</p>")

    def _write_incomplete(self) -> None:
        """An index.html that says the report is being written; :meth:`write` replaces it at the end, so a
        run that is stopped half-way leaves a page that says so (and the figures written so far)."""
        doc = (f"<!doctype html><html><head><meta charset='utf-8'>{_GENERATOR}"
               f"<title>INCOMPLETE: {html.escape(self.title)}</title></head><body>"
               f"<h1>{html.escape(self.title)}</h1>{self._incomplete_note()}</body></html>")
        write_text(self.outdir / "index.html", doc, "report index")

    def figure_path(self, name: str) -> Path:
        """Where a section should save its PNG called *name*.

        Parameters
        ----------
        name : str
            The PNG's file name inside the report folder.
        """
        return self.outdir / name

    def section(self, title: str, text: str = "") -> None:
        """Start a section: a heading in the page and the table of contents, and an optional paragraph.

        Parameters
        ----------
        title : str
            The section's heading.
        text : str
            A first paragraph (plain text, escaped).
        """
        self._sections.append(title)
        self._parts.append(f'<h2 id="s{len(self._sections)}">{html.escape(title)}</h2>')
        if text:
            self.paragraph(text)

    def paragraph(self, text: str, *, note: bool = False) -> None:
        """Add a paragraph of plain text (escaped).

        Parameters
        ----------
        text : str
            The text.
        note : bool
            Set it as a note (highlighted, with a yellow bar).
        """
        cls = ' class="note"' if note else ""
        self._parts.append(f"<p{cls}>{html.escape(text)}</p>")

    def figure(self, path: str | Path, caption: str) -> None:
        """Add a figure that lies inside the report folder, with its caption.

        Parameters
        ----------
        path : str or Path
            The image file, inside the report folder (see :meth:`figure_path`).
        caption : str
            The caption (also the image's alt text).
        """
        rel = Path(path).resolve().relative_to(self.outdir.resolve())
        self._parts.append(f'<figure><img src="{html.escape(str(rel))}" alt="{html.escape(caption)}">'
                           f"<figcaption>{html.escape(caption)}</figcaption></figure>")

    def table(self, headers: Sequence[str], rows: Sequence[Sequence[Any]], caption: str = "") -> None:
        """Add a table; numbers are written with 4 significant digits.

        Parameters
        ----------
        headers : sequence of str
            The column headings.
        rows : sequence of sequences
            The rows, one value per column.
        caption : str
            The caption.
        """
        head = "".join(f"<th>{html.escape(str(h))}</th>" for h in headers)
        body = "".join("<tr>" + "".join(f"<td>{_fmt(c)}</td>" for c in r) + "</tr>" for r in rows)
        cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
        self._parts.append(f"<table>{cap}<tr>{head}</tr>{body}</table>")

    def write(self, *, partial: tuple[int, int] | None = None) -> Path:
        """Write ``index.html`` (the table of contents, the sections) into the folder, atomically; returns its path.

        Parameters
        ----------
        partial : tuple of (int, int), optional
            (parts done, parts in all) of a report still being written: the page is then marked INCOMPLETE in
            its title and at its top, with that count, so that a run stopped before the next write leaves a
            page that says what it lacks. None (the default): the finished report.
        """
        stamp = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
        toc = ""
        if len(self._sections) > 1:
            toc = "<ul>" + "".join(f'<li><a href="#s{i}">{html.escape(t)}</a></li>'
                                   for i, t in enumerate(self._sections, 1)) + "</ul>"
        title, note = html.escape(self.title), ""
        if partial is not None:
            done, total = partial
            title = f"INCOMPLETE ({done} of {total}): {title}"
            note = self._incomplete_note(f": {done} of its {total} parts are written so far, the rest are missing")
        doc = (f"<!doctype html><html><head><meta charset='utf-8'>{_GENERATOR}<title>{title}</title>"
               f"<style>{_CSS}</style></head><body><h1>{html.escape(self.title)}</h1>{note}"
               f"<p>Generated by damperlab on {stamp}.</p>{toc}{''.join(self._parts)}</body></html>")
        return write_text(self.outdir / "index.html", doc, "report index")
