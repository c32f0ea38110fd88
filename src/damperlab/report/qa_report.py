"""The production-test report of a judged batch (issue 26): results CSV and xlsx, an HTML report and the PDF made
from that same HTML with WeasyPrint.

The report holds the spec, the band plot (every part over its bands, failing points marked), the batch table with
Cp and Cpk per point, the refused runs, and a sheet per part (its points, margins and verdict; a failing part's
sheet also shows it over the bands). Files written into the folder::

    results.json   what ``damperlab qa --json`` prints
    results.csv    one row per part and point
    results.xlsx   sheets parts, points, batch, refused
    report.html    the report (figures beside it)
    report.pdf     the same HTML as a PDF (A4)
    bands.png      the band plot; part_<serial>.png for each failing part
"""
from __future__ import annotations

import csv
import datetime as _dt
import html
import io
import json
import logging
import re
from pathlib import Path
from typing import Any

from ..extras import require
from ..outputs import mark_line, register_own_file, save_figure, write_bytes, write_text
from ..plotting import pyplot
from ..plotting.qa import plot_bands
from ..qa.judge import BatchResult, PartVerdict, plot_data

#: Cpk below this is marked in the batch table (the usual customer minimum for a capable process)
CPK_MIN = 1.33
#: the PDF's page and the report's print layout
_CSS = """
@page{size:A4;margin:14mm 12mm 16mm 12mm;@bottom-right{content:"page " counter(page) " of " counter(pages);
font-size:8pt;color:#666}@bottom-left{content:string(title);font-size:8pt;color:#666}}
body{font-family:"DejaVu Sans",system-ui,sans-serif;font-size:9.5pt;color:#222;max-width:1100px;margin:1em auto}
h1{font-size:16pt;border-bottom:2px solid #345;string-set:title content()}h2{font-size:12.5pt;margin-top:1.4em;
border-bottom:1px solid #ccc}h3{font-size:11pt}
table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #bbb;padding:2px 6px;text-align:right;white-space:nowrap}
th{background:#eef}td.l,th.l{text-align:left}
.pass{color:#1a7f37;font-weight:bold}.fail{color:#c62828;font-weight:bold}td.bad{background:#fde0dc}
td.warn{background:#fff3cd}
figure{margin:.5em 0;page-break-inside:avoid}figure img{width:100%}figcaption{font-size:8.5pt;color:#555}
.sheet{page-break-before:always}.note{background:#fff8e0;border-left:4px solid #e0b000;padding:.3em .8em}
.small{font-size:8.5pt;color:#444}
"""
_GENERATOR = "<meta name='generator' content='written by damperlab'>"


def _e(v: Any) -> str:
    return html.escape(str(v))


def _n(v: float | None, fmt: str = ".4g") -> str:
    return "-" if v is None else format(v, fmt)


def file_part(serial: str) -> str:
    """*serial* made safe as part of a file name.

    Parameters
    ----------
    serial : str
        A part's serial.
    """
    return re.sub(r"[^\w.-]+", "_", serial)


def rows(result: BatchResult) -> list[dict[str, Any]]:
    """One row per part and point: serial, part_pass, direction, v_mps, v_measured_mps, F_N, F_target_N, lo_N,
    hi_N, margin_N, pass, runs.

    Parameters
    ----------
    result : BatchResult
        The judged batch.
    """
    out = []
    for p in result.parts:
        for pt in p.points:
            t = pt.target
            out.append({"serial": p.serial, "part_pass": p.passed, "direction": str(t.direction), "v_mps": t.v_mps,
                        "v_measured_mps": pt.v_measured_mps, "F_N": pt.F_N, "F_target_N": t.F_N, "lo_N": t.lo_N,
                        "hi_N": t.hi_N, "margin_N": pt.margin, "pass": pt.passed,
                        "runs": ";".join(Path(r).name for r in pt.runs)})
    return out


def _csv(rws: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    cols = ["serial", "part_pass", "direction", "v_mps", "v_measured_mps", "F_N", "F_target_N", "lo_N", "hi_N",
            "margin_N", "pass", "runs"]
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rws:
        w.writerow([("true" if r[c] else "false") if isinstance(r[c], bool) else
                    f"{r[c]:.9g}" if isinstance(r[c], float) else r[c] for c in cols])
    return buf.getvalue()


def check_extras(pdf: bool = True) -> None:
    """Refuse, in one line naming the ``lab`` extra, a report whose workbook (openpyxl) or PDF (WeasyPrint) this
    installation cannot write: called before a batch is judged, so that the refusal comes before the work.

    Parameters
    ----------
    pdf : bool
        The PDF is wanted too.
    """
    require("openpyxl", "lab", "the production-test workbook (results.xlsx)")
    if pdf:
        require("weasyprint", "lab", "the production-test PDF (report.pdf; --no-pdf leaves it out)")


def _xlsx(result: BatchResult, rws: list[dict[str, Any]]) -> bytes:
    import pandas as pd
    require("openpyxl", "lab", "the production-test workbook (results.xlsx)")
    d = result.to_dict()
    buf = io.BytesIO()
    with pd.ExcelWriter(buf, engine="openpyxl") as xw:
        pd.DataFrame([{"serial": p.serial, "pass": p.passed, "failed_points": len(p.failed), "runs": len(p.runs)}
                      for p in result.parts]).to_excel(xw, sheet_name="parts", index=False)
        pd.DataFrame(rws).to_excel(xw, sheet_name="points", index=False)
        pd.DataFrame(d["stats"]).to_excel(xw, sheet_name="batch", index=False)
        pd.DataFrame(d["refused"] or [{"run": "", "serial": "", "reason": "none refused"}]).to_excel(
            xw, sheet_name="refused", index=False)
        pd.DataFrame([{"spec": result.spec.name, "spec_file": result.spec.source, "spec_hash": result.spec.hash,
                       "yield": result.yield_, "written_by": mark_line("production-test results")}]).to_excel(
            xw, sheet_name="about", index=False)
    return buf.getvalue()


def _points_table(p: PartVerdict) -> str:
    head = ("<tr><th class='l'>direction</th><th>v target [m/s]</th><th>v measured [m/s]</th><th>F [N]</th>"
            "<th>target [N]</th><th>band</th><th>lo [N]</th><th>hi [N]</th><th>margin [N]</th><th>verdict</th></tr>")
    body = ""
    for pt in p.points:
        t = pt.target
        cls = "" if pt.passed else " class='bad'"
        body += (f"<tr><td class='l'>{_e(t.direction)}</td><td>{t.v_mps:.4g}</td><td>{pt.v_measured_mps:.4f}</td>"
                 f"<td{cls}>{pt.F_N:.1f}</td><td>{t.F_N:.1f}</td><td>{_e(t.band_text())}</td><td>{t.lo_N:.1f}</td>"
                 f"<td>{t.hi_N:.1f}</td><td{cls}>{pt.margin:+.1f}</td>"
                 f"<td class='{'pass' if pt.passed else 'fail'}'>{'PASS' if pt.passed else 'FAIL'}</td></tr>")
    return f"<table>{head}{body}</table>"


def build_html(result: BatchResult, figures: dict[str, str]) -> str:
    """The report's HTML (also the PDF's source); *figures* maps "bands" and failing serials to image files.

    Parameters
    ----------
    result : BatchResult
        The judged batch.
    figures : dict of str to str
        "bands" -> the band plot's file name; a serial -> that part's plot (file names beside the HTML).
    """
    spec = result.spec
    d = result.to_dict()
    n, n_ok = d["n_parts"], d["n_passed"]
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    y = "-" if result.yield_ is None else f"{result.yield_:.1%}"
    parts: list[str] = [
        f"<h1>Production test: {_e(spec.name)}</h1>",
        f"<p>Judged {stamp} by damperlab. Spec <b>{_e(spec.source)}</b>, hash <code>{spec.hash[:16]}</code>. "
        f"Test stroke: sine of {spec.amplitude_m * 1e3:.4g} mm amplitude, {spec.cycles} cycles averaged per "
        f"velocity, gas force {'subtracted' if spec.gas == 'subtract' else 'included'}"
        + (f", runs at {spec.temperature_C[0]:g} to {spec.temperature_C[1]:g} degC" if spec.temperature_C else "")
        + ".</p>",
        f"<p style='font-size:12pt'><b>{n_ok} of {n} parts pass; yield {y}.</b>"
        + (f" {len(result.refused)} run(s) refused, {len(result.not_judged)} part(s) not judged (below)."
           if result.refused or result.not_judged else "") + "</p>",
        "<p class='small'>Forces are resisting forces at the peak speed of each sine: the force with which the "
        "damper opposes the stroke, positive in both directions. <b>Band rule:</b> a point passes when lo &le; F "
        "&le; hi (a force exactly on a band edge passes); margin = min(F &minus; lo, hi &minus; F), negative "
        "outside. A part passes when all its points pass.</p>",
        "<h2>Specification</h2><table><tr><th class='l'>direction</th><th>v [m/s]</th><th>target [N]</th>"
        "<th>band</th><th>lo [N]</th><th>hi [N]</th><th class='l'>spec key</th></tr>"
        + "".join(f"<tr><td class='l'>{_e(t.direction)}</td><td>{t.v_mps:.4g}</td><td>{t.F_N:.1f}</td>"
                  f"<td>{_e(t.band_text())}</td><td>{t.lo_N:.1f}</td><td>{t.hi_N:.1f}</td>"
                  f"<td class='l'>{_e(t.key)}</td></tr>" for t in spec.targets) + "</table>"]
    if "bands" in figures:
        parts.append(f"<h2>Band plot</h2><figure><img src='{_e(figures['bands'])}' alt='band plot'><figcaption>"
                     f"Every part ({n}) over the spec's bands (green); failing points marked with a red cross."
                     "</figcaption></figure>")
    parts.append("<h2>Batch statistics</h2><table><tr><th class='l'>direction</th><th>v [m/s]</th><th>n</th>"
                 "<th>mean [N]</th><th>std [N]</th><th>lo [N]</th><th>hi [N]</th><th>Cp</th><th>Cpk</th></tr>"
                 + "".join(f"<tr><td class='l'>{_e(s['direction'])}</td><td>{s['v_mps']:.4g}</td><td>{s['n']}</td>"
                           f"<td>{_n(s['mean_N'], '.1f')}</td><td>{_n(s['std_N'], '.1f')}</td>"
                           f"<td>{s['lo_N']:.1f}</td><td>{s['hi_N']:.1f}</td><td>{_n(s['cp'], '.2f')}</td>"
                           f"<td{'' if s['cpk'] is not None and s['cpk'] >= CPK_MIN else ' class=warn'}>"
                           f"{_n(s['cpk'], '.2f')}</td></tr>" for s in d["stats"]) + "</table>"
                 + "<p class='small'>Per judged point over the batch's parts: &mu; the mean, &sigma; the sample "
                   "standard deviation (n &minus; 1), Cp = (hi &minus; lo) / (6 &sigma;), Cpk = min(hi &minus; &mu;, "
                   f"&mu; &minus; lo) / (3 &sigma;), with the band edges lo and hi as the specification limits. Cpk "
                   f"below {CPK_MIN} is shaded; '-' where undefined (fewer than 2 parts, or no spread).</p>")
    parts.append("<h2>Parts</h2><table><tr><th class='l'>serial</th><th class='l'>verdict</th>"
                 "<th class='l'>failing points</th><th>worst margin [N]</th></tr>"
                 + "".join(f"<tr><td class='l'>{_e(p.serial)}</td><td class='l {'pass' if p.passed else 'fail'}'>"
                           f"{'PASS' if p.passed else 'FAIL'}</td><td class='l'>"
                           + (_e(", ".join(f"{pt.target.direction} {pt.target.v_mps:g} m/s" for pt in p.failed))
                              or "-")
                           + f"</td><td>{min(pt.margin for pt in p.points):+.1f}</td></tr>" for p in result.parts)
                 + "</table>")
    if result.refused or result.not_judged:
        parts.append("<h2>Refused runs and parts not judged</h2><table><tr><th class='l'>part</th>"
                     "<th class='l'>run</th><th class='l'>reason</th></tr>"
                     + "".join(f"<tr><td class='l'>{_e(r.serial)}</td><td class='l'>{_e(Path(r.run).name)}</td>"
                               f"<td class='l'>{_e(r.reason)}</td></tr>" for r in result.refused)
                     + "".join(f"<tr><td class='l'>{_e(s)}</td><td class='l'>(part not judged)</td>"
                               f"<td class='l'>{_e(why)}</td></tr>" for s, why in result.not_judged) + "</table>")
    for p in result.parts:
        sheet = (f"<div class='sheet'><h2>Part {_e(p.serial)}: <span class='{'pass' if p.passed else 'fail'}'>"
                 f"{'PASS' if p.passed else 'FAIL'}</span></h2><p class='small'>Spec {_e(spec.name)} (hash "
                 f"<code>{spec.hash[:16]}</code>), judged {stamp}.</p>" + _points_table(p)
                 + "<p class='small'>Runs: " + _e(", ".join(Path(r).name for r in p.runs)) + "</p>")
        if p.serial in figures:
            sheet += (f"<figure><img src='{_e(figures[p.serial])}' alt='part {_e(p.serial)}'><figcaption>Part "
                      f"{_e(p.serial)} over the bands, its failing points marked.</figcaption></figure>")
        parts.append(sheet + "</div>")
    return (f"<!doctype html><html><head><meta charset='utf-8'>{_GENERATOR}<title>Production test: "
            f"{_e(spec.name)}</title><style>{_CSS}</style></head><body>{''.join(parts)}</body></html>")


def write_report(folder: str | Path, result: BatchResult, *, pdf: bool = True) -> dict[str, Path]:
    """Write the results and the report of *result* into *folder* (made; see the module docstring for the files);
    returns what was written by name (json, csv, xlsx, html, pdf, bands).

    Parameters
    ----------
    folder : str or pathlib.Path
        The folder to write into (usually the temporary folder of :func:`damperlab.outputs.atomic_folder`).
    result : BatchResult
        The judged batch.
    pdf : bool
        Also write the PDF (WeasyPrint).
    """
    root = Path(folder)
    root.mkdir(parents=True, exist_ok=True)
    out: dict[str, Path] = {}
    out["json"] = write_text(root / "results.json", json.dumps(result.to_dict(), indent=1, allow_nan=False) + "\n",
                             "production-test results", register=True)
    rws = rows(result)
    out["csv"] = write_text(root / "results.csv", _csv(rws), "production-test results table", register=True)
    out["xlsx"] = write_bytes(root / "results.xlsx", _xlsx(result, rws), "production-test workbook")
    register_own_file(out["xlsx"])
    figures: dict[str, str] = {}
    bands, parts = plot_data(result)
    plt = pyplot()
    if result.parts:
        fig = plot_bands(bands, parts, title=f"{result.spec.name}: {len(result.parts)} parts over their bands")
        out["bands"] = save_figure(fig, root / "bands.png", "band plot", dpi=110)
        plt.close(fig)
        figures["bands"] = "bands.png"
    for p in result.parts:
        if not p.passed:
            fig = plot_bands(bands, [pp for pp in parts if pp[0] == p.serial], title=f"part {p.serial}",
                             highlight=p.serial)
            name = f"part_{file_part(p.serial)}.png"
            save_figure(fig, root / name, "part plot", dpi=90)
            plt.close(fig)
            figures[p.serial] = name
    doc = build_html(result, figures)
    out["html"] = write_text(root / "report.html", doc, "production-test report")
    if pdf:
        out["pdf"] = write_bytes(root / "report.pdf", html_to_pdf(doc, root), "production-test PDF")
        register_own_file(out["pdf"])
    return out


def html_to_pdf(doc: str, base: str | Path) -> bytes:
    """The PDF of the HTML *doc* (images resolved beside *base*), made by WeasyPrint.

    Parameters
    ----------
    doc : str
        The HTML.
    base : str or pathlib.Path
        The folder its relative image paths lie in.
    """
    weasyprint = require("weasyprint", "lab", "the production-test PDF (report.pdf; --no-pdf leaves it out)")
    logging.getLogger("fontTools").setLevel(logging.WARNING)       # font subsetting chatter
    return weasyprint.HTML(string=doc, base_url=str(Path(base).resolve()) + "/").write_pdf()
