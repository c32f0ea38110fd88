"""The workbench (``damperlab gui``) in a real browser: Playwright on Debian's headless Chromium.

One server (a ``damperlab gui`` subprocess on a free port, its own store and working folder) and one
browser are shared by every test of a pytest session (the tests carry one xdist group, and the test
command distributes with ``--dist loadgroup``). Under CI=true the tests must run: a missing Chromium
fails them; elsewhere they are skipped with the reason.

Screenshots of every page go to ``$DAMPERLAB_SCREENSHOTS`` (the README's are made with
``DAMPERLAB_SCREENSHOTS=docs/screenshots``), else to the session's temporary folder; page load times are
printed (``-s`` shows them), never asserted against a clock: the machine is shared.
"""
from __future__ import annotations

import os
import re
import subprocess
import time
from pathlib import Path

import pytest
from _gui import chromium_missing, select_field, upload
from _gui import close_pipes as _close_pipes
from _gui import free_port as _free_port
from _gui import start as _start
from _gui import wait_up as _wait_up

pytestmark = [pytest.mark.xdist_group("gui-browser"), pytest.mark.slow]

if (_missing := chromium_missing()) is not None:
    pytest.skip(_missing, allow_module_level=True)

from playwright.sync_api import expect  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TIMEOUT_MS = 60_000          # generous: seven developers share two cores; a wait ends as soon as it holds
LOAD_TIMES: dict[str, float] = {}
expect.set_options(timeout=TIMEOUT_MS)


@pytest.fixture(scope="session")
def shots(tmp_path_factory) -> Path:
    out = Path(os.environ.get("DAMPERLAB_SCREENSHOTS") or tmp_path_factory.mktemp("screenshots"))
    out.mkdir(parents=True, exist_ok=True)
    return out


@pytest.fixture(scope="session")
def server(tmp_path_factory):
    base = tmp_path_factory.mktemp("workbench")
    port = _free_port()
    proc, url = _start(["--port", str(port), "--store", str(base / "lab.db"), "--workdir", str(base / "work")], base)
    try:
        _wait_up(url, proc)
        yield {"url": url, "port": port, "proc": proc, "base": base, "work": base / "work"}
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=20)
        _close_pipes(proc)
        print("\npage load times (s, this machine, shared): " + ", ".join(f"{k} {v:.2f}" for k, v in LOAD_TIMES.items()))


@pytest.fixture
def page(browser, server):
    ctx = browser.new_context(viewport={"width": 1500, "height": 1000}, accept_downloads=True)
    pg = ctx.new_page()
    pg.set_default_timeout(TIMEOUT_MS)
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.on("requestfailed", lambda r: errors.append(f"request failed: {r.url}"))
    yield pg
    ctx.close()
    assert not errors, errors


def goto(pg, server, path: str, shots: Path | None = None, name: str | None = None) -> None:
    t0 = time.monotonic()
    pg.goto(server["url"] + path.lstrip("/"))
    # the page is up when its status bar shows the state (the server's first update over the websocket)
    expect(pg.get_by_test_id("status-state")).not_to_be_empty()
    dt = time.monotonic() - t0
    # then, for the test's own steps, no request for 500 ms (Playwright's "networkidle": not part of the load)
    pg.wait_for_load_state("networkidle")
    LOAD_TIMES[path] = max(dt, LOAD_TIMES.get(path, 0.0)) if path in LOAD_TIMES else dt
    print(f"page {path} up in {dt:.2f} s (networkidle after {time.monotonic() - t0:.2f} s)")


def shot(pg, shots: Path, name: str) -> Path:
    """The page as the operator sees it on a tall screen (the header and the status bar stay in place)."""
    p = shots / f"{name}.png"
    height = min(int(pg.evaluate("document.documentElement.scrollHeight")), 2400)
    pg.set_viewport_size({"width": 1500, "height": max(height, 1000)})
    pg.wait_for_timeout(400)
    pg.screenshot(path=str(p))
    pg.set_viewport_size({"width": 1500, "height": 1000})
    return p


def state(pg):
    return pg.get_by_test_id("status-state")


def click(pg, testid: str) -> None:
    pg.get_by_test_id(testid).click()


def fill(pg, testid: str, value: str) -> None:
    # Quasar puts the attributes of a q-input on its native <input>
    box = pg.locator(f'input[data-testid="{testid}"], [data-testid="{testid}"] input').first
    box.fill(value)
    box.press("Tab")


def wait_state(pg, name: str) -> None:
    expect(state(pg)).to_have_text(re.compile(rf"^{re.escape(name)}$"), timeout=TIMEOUT_MS)


def to_start(pg) -> None:
    """From any state to 'dimensions_set' (or 'connected'), through the page: e-stop, release, connect, Set."""
    click(pg, "estop")
    wait_state(pg, "emergency_stop")
    click(pg, "step-reset_emergency_stop")
    expect(state(pg)).to_have_text(re.compile(r"^(dimensions_set|connected|disconnected)$"))
    if state(pg).inner_text() == "disconnected":
        click(pg, "connect")
        wait_state(pg, "connected")
    if state(pg).inner_text() == "connected":
        click(pg, "set-dims")
        wait_state(pg, "dimensions_set")


def hold_both(pg, presses: int = 1) -> None:
    for _ in range(presses):
        pg.get_by_test_id("hand-left").dispatch_event("pointerdown")
        pg.get_by_test_id("hand-right").dispatch_event("pointerdown")
        expect(pg.get_by_test_id("status-message")).to_contain_text("two_hand")
        pg.get_by_test_id("hand-left").dispatch_event("pointerup")
        pg.get_by_test_id("hand-right").dispatch_event("pointerup")
        pg.wait_for_timeout(150)


def install_and_ready(pg) -> None:
    """Steps 5-7 from 'dimensions_set' to 'ready', with the two-hand installation."""
    click(pg, "step-initialise")
    wait_state(pg, "aggregate_prompt")
    click(pg, "step-aggregate_on")
    wait_state(pg, "bypass_prompt")
    click(pg, "step-bypass_on")                     # the ram homes to its lowest position
    wait_state(pg, "at_lowest")
    click(pg, "step-answer_install_yes")
    wait_state(pg, "install_bypass_off")
    click(pg, "step-bypass_off")
    wait_state(pg, "install_aggregate_off")
    click(pg, "step-aggregate_off")
    wait_state(pg, "installing")
    pg.get_by_test_id("clamp-step").get_by_text("raise 10 mm").click()
    hold_both(pg)                                   # align the upper clamp
    click(pg, "step-mount")
    expect(pg.get_by_test_id("preload")).to_contain_text("preload 0.00 mm")
    pg.get_by_test_id("clamp-step").get_by_text("lower 1 mm").click()
    hold_both(pg, 3)                                # preload 3 mm (step 6.4)
    expect(pg.get_by_test_id("preload")).to_contain_text("preload 3.00 mm")
    click(pg, "step-installed_done")
    wait_state(pg, "restart_aggregate")
    click(pg, "step-aggregate_on")
    wait_state(pg, "restart_bypass")
    click(pg, "step-bypass_on")                     # the ram moves to mid-stroke
    wait_state(pg, "ready")


def set_sine(pg, amp_mm: str, freq_hz: str, cycles: str) -> None:
    fill(pg, "amplitude", amp_mm)
    fill(pg, "frequency", freq_hz)
    fill(pg, "cycles", cycles)
    click(pg, "check-trajectory")


# ---- the tests ----------------------------------------------------------------------------------------
def test_binds_to_loopback_by_default(server):
    assert server["url"].startswith("http://127.0.0.1:")
    port = server["port"]
    listening = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not Path(table).exists():
            continue
        for row in Path(table).read_text().splitlines()[1:]:
            local, state_hex = row.split()[1], row.split()[3]
            if state_hex == "0A" and int(local.rsplit(":", 1)[1], 16) == port:
                listening.append(local.rsplit(":", 1)[0])
    assert listening, f"nothing listens on port {port}"
    assert set(listening) == {"0100007F"}, f"the workbench listens on {listening}, not only 127.0.0.1"


def test_whole_procedure_saves_a_run_that_lists_and_exports(page, server, shots):
    pg = page
    goto(pg, server, "/rig")
    to_start(pg)
    shot(pg, shots, "rig-dimensions")
    install_and_ready(pg)
    set_sine(pg, "20", "2", "6")
    expect(pg.get_by_test_id("checks")).to_contain_text("limit check passed")
    expect(pg.get_by_test_id("preview-figure").locator("img")).to_have_attribute("src", re.compile("^data:image/png"))
    click(pg, "step-start")
    expect(state(pg)).to_contain_text("running")
    expect(pg.get_by_test_id("samples")).not_to_contain_text(re.compile(r"^0 samples"))
    shot(pg, shots, "rig-running")
    wait_state(pg, "run_done")
    expect(pg.get_by_test_id("status-message")).to_contain_text("run complete")
    click(pg, "step-stop")
    wait_state(pg, "stop_bypass_off")
    click(pg, "step-bypass_off")
    wait_state(pg, "stop_aggregate_off")
    click(pg, "step-aggregate_off")
    wait_state(pg, "stopped")
    click(pg, "step-save")
    expect(pg.get_by_test_id("status-message")).to_contain_text("saved to the lab store")
    run_id = re.search(r"run (r[0-9a-f]{12}) saved", pg.get_by_test_id("status-message").inner_text()).group(1)
    shot(pg, shots, "rig")
    # the run list: the run is there, a filter finds it, another hides it, the export writes its CSV
    goto(pg, server, "/runs")
    expect(pg.get_by_test_id("runs-table")).to_contain_text(run_id)
    fill(pg, "filter-settings", "sine 2 Hz")
    expect(pg.get_by_test_id("runs-table")).to_contain_text(run_id)
    fill(pg, "filter-from", "2999-01-01")
    expect(pg.get_by_test_id("runs-table")).not_to_contain_text(run_id)
    fill(pg, "filter-from", "")
    expect(pg.get_by_test_id("runs-table")).to_contain_text(run_id)
    click(pg, "runs-export")
    expect(pg.get_by_test_id("export-result")).to_contain_text(f"{run_id}.csv")
    with pg.expect_download() as dl:
        click(pg, f"export-link-{run_id}")
    assert dl.value.suggested_filename == f"{run_id}.csv"
    exported = server["work"] / "exports" / f"{run_id}.csv"
    assert exported.is_file()
    import pandas as pd
    df = pd.read_csv(exported, comment="#")
    assert {"t_s", "x_m", "F_N"} <= set(df.columns) and len(df) > 1000     # 3 s at 2 kHz
    shot(pg, shots, "runs")


def test_refusals_wrong_state_beyond_stroke_and_emergency_stop(page, server, shots):
    pg = page
    goto(pg, server, "/rig")
    to_start(pg)
    # the ram does not move in a wrong state: the motion buttons are disabled with the reason, and a
    # forced click on them changes nothing
    before = pg.get_by_test_id("readout").inner_text().split("·")[0]
    for step in ("step-start", "step-bypass_on", "step-answer_install_no"):
        expect(pg.get_by_test_id(step)).to_be_disabled()
        pg.get_by_test_id(step).click(force=True)
    expect(pg.get_by_test_id("why-start")).to_contain_text("not allowed in state 'dimensions_set' (needs ready)")
    expect(pg.get_by_test_id("why-bypass_on")).to_contain_text("not allowed in state 'dimensions_set'")
    pg.wait_for_timeout(500)
    assert state(pg).inner_text() == "dimensions_set"
    after = pg.get_by_test_id("readout").inner_text().split("·")[0]
    pos = lambda s: float(re.search(r"ram\s+(-?[\d.]+) mm", s).group(1))  # noqa: E731
    # the ram stood still: two readings, each with the LVDT's 20 um noise (their difference 28 um rms) shown to
    # 0.01 mm; 0.15 mm is five standard deviations and a rounding step (0.05 failed 1 run in ~15), while a
    # move the buttons would start goes millimetres
    assert abs(pos(after) - pos(before)) < 0.15
    set_sine(pg, "20", "2", "2")                                        # a trajectory in a wrong state
    expect(pg.get_by_test_id("limit-refusal")).to_contain_text("not allowed in state 'dimensions_set'")
    # a trajectory beyond the stroke is refused with its reason, before anything moves
    install_and_ready(pg)
    set_sine(pg, "60", "2", "2")
    expect(pg.get_by_test_id("limit-refusal")).to_contain_text("leaves the permitted")
    expect(pg.get_by_test_id("status-message")).to_contain_text("damper compression")
    expect(pg.get_by_test_id("step-start")).to_be_disabled()
    expect(pg.get_by_test_id("why-start")).to_contain_text("no trajectory is set")
    shot(pg, shots, "rig-refused-stroke")
    # the emergency stop from the running state
    set_sine(pg, "20", "2", "40")                                       # 20 s: long enough to press the button
    expect(pg.get_by_test_id("checks")).to_contain_text("limit check passed")
    click(pg, "step-start")
    expect(state(pg)).to_contain_text("running")
    expect(pg.get_by_test_id("samples")).not_to_contain_text(re.compile(r"^0 samples"))
    click(pg, "estop")
    wait_state(pg, "emergency_stop")
    expect(pg.get_by_test_id("conn-status")).to_contain_text("aggregate off")
    expect(pg.get_by_test_id("conn-status")).to_contain_text("EMERGENCY STOP")
    expect(pg.get_by_test_id("status-message")).to_contain_text(re.compile("emergency stop", re.I))
    shot(pg, shots, "rig-emergency-stop")
    for step in ("step-start", "step-aggregate_on", "step-bypass_on"):
        expect(pg.get_by_test_id(step)).to_be_disabled()
    click(pg, "step-save")                                              # the incomplete run is kept
    expect(pg.get_by_test_id("status-message")).to_contain_text("incomplete")
    click(pg, "step-reset_emergency_stop")
    wait_state(pg, "dimensions_set")


def test_two_hand_needs_both_controls(page, server):
    pg = page
    goto(pg, server, "/rig")
    to_start(pg)
    click(pg, "step-initialise")
    click(pg, "step-aggregate_on")
    click(pg, "step-bypass_on")
    wait_state(pg, "at_lowest")
    click(pg, "step-answer_install_yes")
    click(pg, "step-bypass_off")
    click(pg, "step-aggregate_off")
    wait_state(pg, "installing")
    click(pg, "step-mount")
    pg.get_by_test_id("hand-left").dispatch_event("pointerdown")      # one hand only
    expect(pg.get_by_test_id("status-message")).to_contain_text("needs both buttons pressed at once")
    pg.get_by_test_id("hand-left").dispatch_event("pointerup")
    expect(pg.get_by_test_id("preload")).to_contain_text("preload 0.00 mm")
    expect(pg.get_by_test_id("step-installed_done")).to_be_enabled()
    click(pg, "step-installed_done")                                    # not preloaded: refused by the procedure
    expect(pg.get_by_test_id("status-message")).to_contain_text("lower the upper clamp")
    assert state(pg).inner_text() == "installing"


def _dyno_file(folder: Path) -> Path:
    from damperlab.excitation import Sine
    from damperlab.params import load_damper
    from damperlab.measurements.synthetic import synthesize
    p = load_damper("tfx-baseline", {"n_c": 20})
    m = synthesize(p, Sine(2.0, 0.015, x_mid=p.x_max / 2, cycles=6), seed=3)
    out = folder / "dyno-2hz.csv"
    m.to_csv(out)
    return out


def test_dyno_upload_cvp_and_model_overlay(page, server, shots, tmp_path):
    pg = page
    goto(pg, server, "/measurements")
    dyno = _dyno_file(tmp_path)
    # the run and its metadata sidecar (n_c, freq_hz: issue 9 moved them out of the CSV), as a user uploads both
    upload(pg, "meas-upload", [str(dyno), str(dyno.with_name(dyno.name + ".json"))])
    expect(pg.get_by_test_id("meas-uploaded")).to_contain_text("dyno-2hz.csv")
    expect(select_field(pg, "meas-files")).to_contain_text("dyno-2hz.csv")     # listed and chosen
    assert (server["work"] / "uploads" / "dyno-2hz.csv").read_bytes() == dyno.read_bytes()
    click(pg, "meas-run")
    expect(pg.get_by_test_id("meas-enrms")).to_contain_text("E_NRMS", timeout=180_000)
    text = pg.get_by_test_id("meas-enrms").inner_text()
    e = float(re.search(r"dyno-2hz.csv ([\d.]+) %", text).group(1))
    assert e < 5.0, text         # the model that made the file, n_c from the file's metadata: a few % of noise
    for fig in ("meas-residual", "meas-cvp", "meas-pvp", "meas-overlay"):
        expect(pg.get_by_test_id(fig).locator("img")).to_have_attribute("src", re.compile("^data:image/png"))
    shot(pg, shots, "measurements")


def test_stack_edit_changes_the_stiffness(page, server, shots):
    pg = page
    goto(pg, server, "/damper")
    k = pg.get_by_test_id("stack-stiffness")
    expect(k).to_contain_text("k_s =")
    before = float(re.search(r"k_s = ([\d.e+]+) N/m", k.inner_text()).group(1))
    fill(pg, "shim-1-thickness", "0.75")                                # the 0.60 mm shim on the piston thicker
    expect(k).not_to_contain_text(f"{before:.4g} N/m")
    after = float(re.search(r"k_s = ([\d.e+]+) N/m", k.inner_text()).group(1))
    assert after > before * 1.05, (before, after)
    fill(pg, "key-D_c", "-3 mm")                                        # a bad value: refused inline with the rule
    expect(pg.get_by_test_id("key-refusal")).to_contain_text("rule: D_c > 0")
    field = pg.locator("label.q-field", has=pg.locator('input[data-testid="key-D_c"]'))
    expect(field).to_contain_text("rule: D_c > 0")                    # under the field itself
    expect(field).to_have_class(re.compile("q-field--error"))
    fill(pg, "key-D_c", "36 mm")                                        # a good one clears it
    expect(pg.get_by_test_id("key-refusal")).to_be_empty()
    shot(pg, shots, "damper")


def test_path_traversal_refused(page, server, tmp_path):
    pg = page
    goto(pg, server, "/damper")
    fill(pg, "save-name", "../../escaped")
    click(pg, "save-set")
    expect(pg.get_by_test_id("save-result")).to_contain_text("'..' leaves the working folder")
    fill(pg, "save-name", "/tmp/escaped")
    click(pg, "save-set")
    expect(pg.get_by_test_id("save-result")).to_contain_text("an absolute path leaves the working folder")
    # an upload named ../evil.csv lands in the working folder's uploads, under its last part only
    goto(pg, server, "/measurements")
    upload(pg, "meas-upload", {"name": "../evil.csv", "mimeType": "text/csv", "buffer": b"t_s,x_m,F_N\n0,0,0\n"})
    expect(pg.get_by_test_id("meas-uploaded")).to_contain_text("evil.csv")
    expect(select_field(pg, "meas-files")).to_contain_text("evil.csv")
    assert (server["work"] / "uploads" / "evil.csv").is_file()
    assert not (server["work"] / "evil.csv").exists() and not (server["base"] / "evil.csv").exists()
    # the file route of the working folder refuses names that leave it
    import urllib.error
    import urllib.request
    for name, why in (("..%2F..%2Flab.db", "'..' leaves the working folder"),
                      ("%2Fetc%2Fpasswd", "absolute path")):
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(server["url"] + f"files/exports/{name}", timeout=30)
        assert e.value.code == 403 and why in e.value.read().decode(), name
    with urllib.request.urlopen(server["url"] + "files/uploads/evil.csv", timeout=30) as r:
        assert r.read().startswith(b"t_s,x_m,F_N")


def _job_done(pg, name: str, timeout: int = 300_000) -> str:
    job = pg.get_by_test_id(f"{name}-job")
    expect(job).to_contain_text(re.compile(r": (done|cancelled|.*(error|Error|refused|must).*) \("), timeout=timeout)
    text = job.inner_text()
    assert ": done (" in text, text
    return text


def test_simulate_overlay_and_downloads(page, server, shots):
    pg = page
    goto(pg, server, "/simulate")
    click(pg, "sim-run")
    _job_done(pg, "sim")
    expect(pg.get_by_test_id("sim-figure").locator("img")).to_have_attribute("src", re.compile("^data:image/png"))
    with pg.expect_download() as dl:
        click(pg, "sim-csv")
    import pandas as pd
    df = pd.read_csv(dl.value.path())
    assert set(df["run"]) == {"tfx-baseline, n_c = 10", "tfx-baseline, n_c = 30"} and "F_N" in df.columns
    with pg.expect_download() as dl:
        click(pg, "sim-png")
    assert Path(dl.value.path()).read_bytes()[:4] == b"\x89PNG"
    shot(pg, shots, "simulate")


def test_long_work_cancels_and_the_page_stays_responsive(page, server, shots):
    pg = page
    goto(pg, server, "/sweep")
    fill(pg, "sweep-vary1", "n_c=0:40:8")
    # 160 gas charges per slice: the PVP batch kernel runs two variants in a fraction of a second, so a slice
    # must hold enough variants (several seconds) for the page to show "(2 of 8)" while the job still runs
    # (with 40 a slice took under a second on the shared machine, and the page's updates went from 1 to 3 of 8)
    fill(pg, "sweep-vary2", "p_gas0=8 bar:16 bar:160")
    click(pg, "sweep-run")
    expect(pg.get_by_test_id("sweep-job")).to_contain_text("(2 of 8)", timeout=300_000)
    # while it runs the page answers: the emergency stop reaches the rig, the status bar follows
    click(pg, "estop")
    wait_state(pg, "emergency_stop")
    click(pg, "sweep-cancel")
    expect(pg.get_by_test_id("sweep-job")).to_contain_text("cancelled", timeout=120_000)
    expect(pg.get_by_test_id("sweep-cancel")).to_be_disabled()
    # a small sweep to the end: its heat map (3 x 3 variants; the 160 gas charges above were only there to make
    # the cancelled job long)
    fill(pg, "sweep-vary1", "n_c=0:40:3")
    fill(pg, "sweep-vary2", "p_gas0=8 bar:16 bar:3")
    click(pg, "sweep-run")
    expect(pg.get_by_test_id("sweep-job")).not_to_contain_text("cancelled")      # the new job's text
    _job_done(pg, "sweep")
    expect(pg.get_by_test_id("sweep-heatmap").locator("img")).to_have_attribute("src", re.compile("^data:image/png"))
    # the inverse design against the PVP of the same set at n_c = 30, varying n_c (a small search in a child
    # process): the best design is closer to the target than the start, and the overlay is shown
    fill(pg, "design-target-set", "n_c=30")
    fill(pg, "design-vary", "n_c")
    click(pg, "design-run")
    _job_done(pg, "design")
    text = pg.get_by_test_id("design-result").inner_text()
    m = re.search(r"RMS error ([\d.]+) % of the force range \(start ([\d.]+) %\)", text)
    assert m and float(m.group(1)) < float(m.group(2)), text
    expect(pg.get_by_test_id("design-overlay").locator("img")).to_have_attribute("src", re.compile("^data:image/png"))
    shot(pg, shots, "sweep")


def test_ride_metrics_and_psd(page, server, shots):
    pg = page
    goto(pg, server, "/ride")
    click(pg, "ride-run")
    _job_done(pg, "ride")
    expect(pg.get_by_test_id("ride-table")).to_contain_text("rms_sprung_acc_mps2")
    expect(pg.get_by_test_id("ride-psd").locator("img")).to_have_attribute("src", re.compile("^data:image/png"))
    shot(pg, shots, "ride")


def test_fit_on_a_synthetic_campaign(page, server, shots):
    pg = page
    goto(pg, server, "/fit")
    click(pg, "fit-synth")
    expect(pg.get_by_test_id("fit-error")).to_contain_text("synthetic campaign", timeout=300_000)
    click(pg, "fit-run")
    _job_done(pg, "fit")
    expect(pg.get_by_test_id("fit-summary")).to_contain_text("held-out E_NRMS")
    expect(pg.get_by_test_id("fit-figure").first.locator("img")).to_have_attribute("src", re.compile("^data:image/png"))
    shot(pg, shots, "fit")
