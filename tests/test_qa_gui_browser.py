"""The workbench's production-test page in a browser (issue 26): a batch judged into the lab store is shown with
its band plot, the batch table and the parts; a click on a part shows its sheet."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
from _badinput import cli
from _qa_batch import make_batch
from test_gui_browser import CHROMIUM, TIMEOUT_MS, _close_pipes, _free_port, _start, _wait_up

from playwright.sync_api import expect, sync_playwright  # noqa: I001 (after the browser check of test_gui_browser)

pytestmark = [pytest.mark.xdist_group("gui-browser"), pytest.mark.slow]


def test_qa_page_shows_the_batch_and_a_part(tmp_path):
    spec, folder, _ = make_batch(tmp_path)
    store = tmp_path / "lab.db"
    code, out, err = cli("qa", spec, folder, "--out", tmp_path / "out", "--store", store)
    assert code == 0, err
    proc, url = _start(["--port", str(_free_port()), "--store", str(store), "--workdir", str(tmp_path / "work")],
                       tmp_path)
    try:
        _wait_up(url, proc)
        with sync_playwright() as pw:
            b = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"])
            pg = b.new_page(viewport={"width": 1400, "height": 1000})
            pg.set_default_timeout(TIMEOUT_MS)
            pg.goto(url + "qa")
            expect(pg.get_by_test_id("qa-summary")).to_contain_text("of 8 parts pass")
            expect(pg.get_by_test_id("qa-stats").locator("tbody tr")).to_have_count(8)
            expect(pg.get_by_test_id("qa-parts").locator("tbody tr")).to_have_count(8)
            pg.get_by_test_id("qa-parts").locator("tbody tr", has_text="SN0002").click()
            expect(pg.get_by_test_id("qa-part-title")).to_have_text("part SN0002")
            expect(pg.get_by_test_id("qa-sheet").locator("tbody tr")).to_have_count(8)
            src = pg.get_by_test_id("qa-part-plot").locator("img").get_attribute("src")
            assert src and src.startswith("data:image/png;base64,")
            assert pg.get_by_test_id("qa-bands").locator("img").get_attribute("src").startswith("data:image/png")
            if os.environ.get("DAMPERLAB_SCREENSHOTS"):
                pg.screenshot(path=str(Path(os.environ["DAMPERLAB_SCREENSHOTS"]) / "qa_page.png"), full_page=True)
            b.close()
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=20)
        _close_pipes(proc)
