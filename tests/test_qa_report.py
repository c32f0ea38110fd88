"""The production-test outputs (issue 26, items 4 and 5): results CSV and xlsx, the HTML report and its PDF (which
opens, has a page per part and holds the band plot), and the verdicts in the lab store with the spec's hash."""
from __future__ import annotations

import csv
import json
import re
import subprocess
import zlib

import pytest
from _badinput import cli
from _qa_batch import N_PARTS, VELOCITIES, make_batch

from damperlab.qa.spec import load_spec
from damperlab.qa.store import stored_verdicts

# one worker runs this module: its module-scoped fixtures (expensive runs) are then computed once, not once
# on each xdist worker that draws one of its tests
pytestmark = pytest.mark.xdist_group("qa_report")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    root = tmp_path_factory.mktemp("qa-report")
    spec, folder, _ = make_batch(root, seed=3)
    out = root / "out"
    code, text, err = cli("qa", spec, folder, "--out", out, "--json", "--store", root / "lab.db")
    assert code == 0, err
    return root, spec, out, json.loads(text)


def test_results_csv_has_a_row_per_part_and_point(run):
    _root, _spec, out, doc = run
    with open(out / "results.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == N_PARTS * 2 * len(VELOCITIES)
    by = {(r["serial"], r["direction"], float(r["v_mps"])): r for r in rows}
    for p in doc["parts"]:
        for q in p["points"]:
            r = by[(p["serial"], q["direction"], q["v_mps"])]
            assert float(r["F_N"]) == pytest.approx(q["F_N"], rel=1e-8)       # written with 9 digits
            assert r["pass"] == ("true" if q["pass"] else "false")


def test_xlsx_opens_with_its_sheets(run):
    import openpyxl
    _root, _spec, out, doc = run
    wb = openpyxl.load_workbook(out / "results.xlsx", read_only=True)
    assert {"parts", "points", "batch", "refused", "about"} <= set(wb.sheetnames)
    assert wb["parts"].max_row == N_PARTS + 1
    assert wb["batch"].max_row == 2 * len(VELOCITIES) + 1


def _pdf_streams(data: bytes) -> list[bytes]:
    out = []
    for m in re.finditer(rb"stream\r?\n", data):
        end = data.find(b"endstream", m.end())
        raw = data[m.end():end]
        try:
            out.append(zlib.decompress(raw))
        except zlib.error:
            out.append(raw)
    return out


def test_pdf_opens_has_a_page_per_part_and_holds_the_band_plot(run):
    _root, _spec, out, doc = run
    data = (out / "report.pdf").read_bytes()
    assert data.startswith(b"%PDF-")
    assert data.rstrip().endswith(b"%%EOF")
    # the objects (WeasyPrint packs them into compressed object streams) and the raw file, searched together
    body = b"\n".join([data, *_pdf_streams(data)])
    pages = len(re.findall(rb"/Type\s*/Page[^s]", body))
    # the summary (spec, band plot, batch table, parts) and one sheet per part
    assert pages >= 1 + N_PARTS
    images = re.findall(rb"/Subtype\s*/Image", body)
    n_failing = sum(not p["pass"] for p in doc["parts"])
    assert len(images) >= 1 + n_failing          # the band plot and each failing part's plot
    # the band plot's pixels: the largest image is at least as large as the PNG saved at 110 dpi (10 x 4.2 in)
    widths = [int(w) for w in re.findall(rb"/Width\s+(\d+)", body)]
    assert max(widths) >= 1000
    if subprocess.run(["which", "pdftotext"], capture_output=True).returncode == 0:
        text = subprocess.run(["pdftotext", str(out / "report.pdf"), "-"], capture_output=True, text=True).stdout
        assert "Band plot" in text and "Cpk" in text
        for p in doc["parts"]:
            assert f"Part {p['serial']}" in text


def test_html_is_the_pdfs_source_and_names_the_rule(run):
    _root, _spec, out, doc = run
    html = (out / "report.html").read_text()
    assert "written by damperlab" in html and "bands.png" in html
    assert "a force exactly on a band edge passes" in html
    for p in doc["parts"]:
        assert f"Part {p['serial']}" in html


def test_verdicts_in_the_lab_store_with_serial_spec_and_hash(run):
    root, spec_path, _out, doc = run
    spec = load_spec(spec_path)
    rows = stored_verdicts(root / "lab.db")
    assert [r["serial"] for r in rows] == [p["serial"] for p in doc["parts"]]
    assert all(r["spec_hash"] == spec.hash == doc["spec"]["hash"] for r in rows)
    assert all(r["spec_name"] == spec.name for r in rows)
    assert [bool(r["passed"]) for r in rows] == [p["pass"] for p in doc["parts"]]
    assert len({r["batch_id"] for r in rows}) == 1
    one = stored_verdicts(root / "lab.db", doc["parts"][1]["serial"])
    assert len(one) == 1 and one[0]["result"]["points"] == doc["parts"][1]["points"]
    # the stored spec is the spec
    import tomllib

    from damperlab.qa.spec import parse_spec
    assert parse_spec(tomllib.loads(rows[0]["spec_toml"]), spec.source) == spec


def test_a_second_run_replaces_its_own_report(run):
    root, spec, out, _doc = run
    code, _text, err = cli("qa", spec, root / "batch" / "SN0001", "--out", out)
    assert code == 0, err
    assert "1 of 1 parts pass" in _text or "0 of 1 parts pass" in _text


def test_demo_section_judges_a_synthetic_batch(tmp_path):
    from damperlab.report import qa_section
    from damperlab.report.html import Report
    report = Report(tmp_path / "demo", "qa section")
    qa_section.section(report, quick=True)
    html = report.write().read_text()
    assert "Production testing" in html and "qa_bands.png" in html and "Cpk" in html
    assert (tmp_path / "demo" / "qa_bands.png").stat().st_size > 10_000
    assert len(re.findall(r"<td>SN\d{4}</td>", html)) == 5
