"""The workbench's production-test page in a browser (issue 26): a batch judged into the lab store is shown with
its band plot, the batch table and the parts; a click on a part shows its sheet."""
from __future__ import annotations

import os
from pathlib import Path

import pytest
from _badinput import cli
from _gui import free_port, start, stop, wait_up
from _qa_batch import make_batch

pytestmark = [pytest.mark.xdist_group("gui-browser"), pytest.mark.slow]

TIMEOUT_MS = 60_000          # generous: the two cores are shared with the other tests; a wait ends once it holds


def test_qa_page_shows_the_batch_and_a_part(tmp_path, browser):    # browser: conftest's, one per module
    from playwright.sync_api import expect  # importable: the browser fixture skipped or failed otherwise
    spec, folder, _ = make_batch(tmp_path)
    store = tmp_path / "lab.db"
    code, out, err = cli("qa", spec, folder, "--out", tmp_path / "out", "--store", store)
    assert code == 0, err
    proc, url = start(["--port", str(free_port()), "--store", str(store), "--workdir", str(tmp_path / "work")],
                      tmp_path)
    try:
        wait_up(url, proc)
        pg = browser.new_page(viewport={"width": 1400, "height": 1000})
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
        pg.close()
    finally:
        stop(proc)
