"""Issue 27, the workbench: who may drive the rig (section 9), values in the set file's units and axes that
span their data (finding 13, section 8).

The servers here listen on 127.0.0.1 only: the access token, which any other address needs, is forced on for a
loopback server with ``--require-token``; the path that another address takes is tested without binding it
(:func:`serve` with NiceGUI's ``ui.run`` replaced)."""
from __future__ import annotations

import asyncio
import os
import re
import urllib.error
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from _gui import chromium_missing, free_port, start, stop, wait_up

from damperlab.errors import DamperlabError
from damperlab.gui import app as gui_app
from damperlab.gui.app import LOCAL_HOSTS, access_token, cookie_name, read_token_file, startup_lines
from damperlab.gui.layout import PAGES

TIMEOUT_MS = 60_000          # generous: the machine is shared; a wait ends as soon as it holds


# ---- section 9: the access token --------------------------------------------------------------------------
def test_an_address_beyond_this_machine_needs_a_token():
    for host in LOCAL_HOSTS:
        assert access_token(host) is None
    tokens = {access_token("0.0.0.0"), access_token("192.168.1.20"), access_token("127.0.0.1", require_token=True)}
    assert None not in tokens and len(tokens) == 3                   # drawn afresh each start
    assert all(len(t) >= 40 for t in tokens)                         # token_urlsafe(32): 256 bits in 43 chars


def test_the_token_is_printed_once_as_a_url_and_the_warning_names_it():
    line, warnings = startup_lines("0.0.0.0", 8050, "s3cret-s3cret-s3cret", None, "lab store x")
    assert "http://0.0.0.0:8050/?token=s3cret-s3cret-s3cret" in line
    assert len(warnings) == 1 and "access token" in warnings[0] and "TLS reverse proxy" in warnings[0]
    assert "s3cret" not in warnings[0]
    line, warnings = startup_lines("127.0.0.1", 8050, None, None, "lab store x")
    assert "token" not in line and warnings == []
    line, _ = startup_lines("::", 8050, "s3cret-s3cret-s3cret", "/lab/token", "lab store x")
    assert "s3cret" not in line and "/lab/token" in line and "http://[::]:8050/" in line   # a lab's secret stays out of logs


def _token_file(tmp_path: Path, text: str, mode: int = 0o600) -> Path:
    p = tmp_path / "token"
    p.write_text(text, encoding="utf-8")
    p.chmod(mode)
    return p


def test_token_file_rules(tmp_path):
    good = "lab-rig-secret_0123456789"
    assert read_token_file(_token_file(tmp_path, good + "\n")) == good
    assert access_token("127.0.0.1", _token_file(tmp_path, good)) == good     # a token file turns it on anywhere
    for text, mode, why in (("", 0o600, "is empty"), ("  \n", 0o600, "is empty"), ("short", 0o600, "at least 16"),
                            ("has spaces in the secret", 0o600, "and others"),
                            (good, 0o644, "chmod 600"), (good, 0o640, "chmod 600")):
        if mode & 0o077 and os.name != "posix":
            continue
        with pytest.raises(DamperlabError, match=why):
            read_token_file(_token_file(tmp_path, text, mode))
    with pytest.raises(DamperlabError, match="cannot be read"):
        read_token_file(tmp_path / "missing")


def test_gui_command_refuses_a_bad_token_file_in_one_line(tmp_path, capsys):
    from damperlab.cli import main
    f = _token_file(tmp_path, "lab-rig-secret_0123456789", 0o644)
    assert main(["gui", "--token-file", str(f), "--workdir", str(tmp_path / "w"), "--store",
                 str(tmp_path / "s.db")]) == 2
    err = capsys.readouterr().err
    assert "chmod 600" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "w").exists() and not (tmp_path / "s.db").exists()     # refused before anything is made


def test_serve_on_another_address_guards_every_request(tmp_path, monkeypatch, capsys):
    """The path of ``damperlab gui --host 0.0.0.0``, without binding it: serve() puts the token guard in front of
    the whole application and prints the URL with the token once."""
    import nicegui
    added, ran = [], {}
    monkeypatch.setattr(gui_app, "build", lambda wb: None)
    monkeypatch.setattr(nicegui.app, "add_middleware", lambda cls, **kw: added.append((cls, kw)))
    monkeypatch.setattr(nicegui.ui, "run", lambda **kw: ran.update(kw))
    gui_app.serve(host="0.0.0.0", port=8123, store=str(tmp_path / "s.db"), workdir=str(tmp_path / "w"))
    out, err = capsys.readouterr()
    token = re.search(r"\?token=(\S+)", out).group(1)
    assert added == [(gui_app.TokenGuard, {"token": token, "port": 8123})]
    assert ran["host"] == "0.0.0.0" and "access token" in err
    assert out.count(token) == 1


async def _asgi(guard, scope: dict) -> list[dict]:
    sent: list[dict] = []

    async def receive():
        return {"type": "websocket.connect"} if scope["type"] == "websocket" else {"type": "http.request"}

    async def send(msg):
        sent.append(msg)
    await guard(scope, receive, send)
    return sent


def _serve(guard, scope: dict) -> list[dict]:
    """One request through *guard*, as the server would make it, and what the guard sent back.

    In an event loop of its own on a thread of its own, never in this thread's: while a browser test's sync
    Playwright is open (tests/_gui.py: chromium) its loop is this thread's running loop, in which
    ``asyncio.run`` refuses to start. The coroutine is made and awaited on that thread, so none is left unawaited."""
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="asgi-request") as pool:
        return pool.submit(lambda: asyncio.run(_asgi(guard, scope))).result()


def test_token_guard_refuses_without_and_passes_with(tmp_path):
    """The guard alone, over every kind of request: pages, the upload route, socket.io (polling and websocket)."""
    reached: list[str] = []

    async def app(scope, receive, send):
        reached.append(scope["path"])
    token = "lab-rig-secret_0123456789"
    guard = gui_app.TokenGuard(app, token=token, port=8123)
    cookie = [(b"cookie", f"{cookie_name(8123)}={token}".encode())]
    wrong = [(b"cookie", f"{cookie_name(8123)}=guess-guess-guess-guess".encode())]
    for kind, method, path in (("http", "GET", "/rig"), ("http", "POST", "/_nicegui/client/x/upload/3"),
                               ("http", "GET", "/_nicegui_ws/socket.io/"), ("websocket", None, "/_nicegui_ws/socket.io/")):
        for headers, query in (([], b""), (wrong, b""), ([], b"token=guess"), (cookie, b"")):
            reached.clear()
            scope = {"type": kind, "path": path, "headers": headers, "query_string": query,
                     **({"method": method} if method else {})}
            sent = _serve(guard, scope)
            if headers is cookie:
                assert reached == [path] and sent == []
            elif kind == "websocket":
                assert reached == [] and sent == [{"type": "websocket.close", "code": 1008}]
            else:
                assert reached == [] and sent[0]["status"] == 403, (path, headers, query)
    # the token in the query: a session cookie (no expiry), and the same address without it
    sent = _serve(guard, {"type": "http", "method": "GET", "path": "/damper", "headers": [],
                          "query_string": f"token={token}&x=1".encode()})
    head = dict(sent[0]["headers"])
    assert sent[0]["status"] == 303 and head[b"location"] == b"/damper?x=1"
    assert head[b"set-cookie"].decode() == f"{cookie_name(8123)}={token}; Path=/; HttpOnly; SameSite=Strict"


# ---- in a browser -------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def token_server(tmp_path_factory):
    """A workbench on 127.0.0.1 with the token forced on (--require-token), as another address would have it."""
    if chromium_missing() is not None:
        pytest.skip(chromium_missing())
    base = tmp_path_factory.mktemp("token-workbench")
    port = free_port()
    proc, url = start(["--port", str(port), "--require-token", "--store", str(base / "lab.db"),
                       "--workdir", str(base / "work")], base)
    try:
        m = re.match(r"(http://127\.0\.0\.1:\d+/)\?token=([A-Za-z0-9_-]+)$", url)
        assert m, url
        wait_up(m.group(1), proc)
        yield {"url": m.group(1), "token": m.group(2), "port": port, "proc": proc}
    finally:
        stop(proc)


@pytest.mark.xdist_group("gui-browser")
@pytest.mark.slow
def test_the_guard_serves_a_request_while_a_browser_is_open(browser):
    """The full suite's order: a guard request made while a sync Playwright is open in this process, whose event
    loop is then this thread's running loop. It is served on a loop of its own, refused without the token and
    passed with it (``asyncio.run`` in this thread failed here and left its coroutine unawaited)."""
    reached: list[str] = []

    async def app(scope, receive, send):
        reached.append(scope["path"])
    token = "lab-rig-secret_0123456789"
    guard = gui_app.TokenGuard(app, token=token, port=8123)
    scope = {"type": "http", "method": "GET", "path": "/rig", "query_string": b""}
    assert browser.is_connected()
    assert _serve(guard, scope | {"headers": []})[0]["status"] == 403 and reached == []
    cookie = [(b"cookie", f"{cookie_name(8123)}={token}".encode())]
    assert _serve(guard, scope | {"headers": cookie}) == [] and reached == ["/rig"]


def _status(url: str, method: str = "GET", data: bytes | None = None) -> tuple[int, str]:
    req = urllib.request.Request(url, data=data, method=method)
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, r.read().decode("utf-8", "replace")
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read().decode("utf-8", "replace")


@pytest.mark.xdist_group("gui-browser")
@pytest.mark.slow
def test_without_the_token_every_page_and_action_is_refused_and_with_it_the_workbench_works(browser, token_server):
    from playwright.sync_api import expect
    url, token = token_server["url"], token_server["token"]
    # without the token: every page, the file route, the upload route and the websocket that carries every
    # click (the emergency stop included) are refused
    ctx = browser.new_context()
    pg = ctx.new_page()
    for path in ["/", *(p for p, _ in PAGES), "/files/exports/x.csv"]:
        resp = pg.goto(url + path.lstrip("/"))
        assert resp is not None and resp.status == 403, path
        assert "refused without the access token" in pg.content(), path
    assert pg.goto(url + "rig?token=wrong-wrong-wrong-wrong").status == 403
    assert _status(url + "_nicegui/client/any/upload/1", "POST", b"x")[0] == 403
    assert _status(url + "_nicegui_ws/socket.io/?EIO=4&transport=polling")[0] == 403
    closed = pg.evaluate("""u => new Promise(done => {
        const ws = new WebSocket(u); ws.onopen = () => done('open'); ws.onclose = e => done('closed ' + e.code);
    })""", url.replace("http://", "ws://") + "_nicegui_ws/socket.io/?EIO=4&transport=websocket")
    assert closed.startswith("closed") and closed != "closed 1000", closed
    ctx.close()
    # with it: the address with ?token= sets the session cookie and leaves the address bar; the pages work
    ctx = browser.new_context(viewport={"width": 1500, "height": 1000})
    pg = ctx.new_page()
    pg.set_default_timeout(TIMEOUT_MS)
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.goto(url + f"rig?token={token}")
    assert pg.url == url + "rig"
    state = pg.get_by_test_id("status-state")
    expect(state).to_have_text(re.compile(r"^disconnected$"), timeout=TIMEOUT_MS)
    pg.get_by_test_id("connect").click()
    expect(state).to_have_text(re.compile(r"^connected$"), timeout=TIMEOUT_MS)
    pg.get_by_test_id("estop").click()
    expect(state).to_have_text(re.compile(r"^emergency_stop$"), timeout=TIMEOUT_MS)
    cookies = {c["name"]: c for c in ctx.cookies()}
    c = cookies[cookie_name(token_server["port"])]
    assert c["value"] == token and c["httpOnly"] and c["sameSite"] == "Strict" and c["expires"] == -1
    for path, _name in PAGES:                                      # every page, by the cookie alone
        resp = pg.goto(url + path.lstrip("/"))
        assert resp is not None and resp.status == 200, path
        expect(pg.get_by_test_id("status-state")).to_have_text(re.compile(r"^emergency_stop$"), timeout=TIMEOUT_MS)
    ctx.close()
    assert not errors, errors



# ---- finding 13, section 8: what the workbench shows --------------------------------------------------------
class _WB:
    def __init__(self, root: Path):
        from damperlab.gui.files import WorkFolder
        from damperlab.params import load_damper
        self.work = WorkFolder(root)
        self.damper_name = "tfx-baseline"
        self.params = load_damper("tfx-baseline")


def test_damper_values_in_the_units_of_the_set_file_and_entered_so(tmp_path):
    from damperlab.gui.pages.damper import DamperEditor
    ed = DamperEditor(_WB(tmp_path / "w"))
    # as tfx-baseline.toml writes them (p_gas0 10 bar, beta_l 1.5 GPa, theta 54.43 deg, D_c 46 mm, V_r_dead
    # 15 cm3); p_max, a default the file does not give, in the designer's unit of a pressure (bar)
    for key, text, unit in (("p_gas0", "10", "bar"), ("beta_l", "1.5", "GPa"), ("theta", "54.43", "deg"),
                            ("D_c", "46", "mm"), ("V_r_dead", "15", "cm3"), ("p_max", "300", "bar"),
                            ("n_c", "0", "1"), ("mu", "0.02", "Pa*s")):
        assert (ed.shown(key), ed.units[key]) == (text, unit), key
    assert ed.edit("p_gas0", "12") is None                       # a bare number is in the unit shown
    assert ed.edit("theta", "40") is None
    assert ed.edit("D_c", "0.05 m") is None                      # a value with its own unit keeps it
    p = ed.params()
    # 12 bar, 40 deg, 50 mm in SI: the conversions are exact factors (units.py), so to the last few bits
    assert p.p_gas0 == pytest.approx(12e5, rel=1e-12)
    assert p.theta == pytest.approx(np.deg2rad(40.0), rel=1e-12)
    assert p.D_c == pytest.approx(0.05, rel=1e-12)
    why = ed.edit("p_gas0", "-1")
    assert why is not None and "rule: p_gas0 > 0 bar" in why


def test_a_working_folder_set_shows_its_own_units(tmp_path):
    from damperlab.gui.pages.damper import DamperEditor, set_units
    from damperlab.params import load_damper
    from damperlab.params.export import export_set
    wb = _WB(tmp_path / "w")
    export_set(load_damper("tfx-baseline"), wb.work.root / "dampers", "mine")
    f = wb.work.root / "dampers" / "mine.toml"
    f.write_text(re.sub(r"p_gas0\s*=\s*\{ value = [\d.]+, unit = \"bar\"", 'p_gas0 = { value = 1.0, unit = "MPa"',
                        f.read_text(encoding="utf-8")), encoding="utf-8")
    ed = DamperEditor(wb)
    ed.load("work:mine.toml")
    assert ed.units["p_gas0"] == "MPa" and ed.shown("p_gas0") == "1"
    assert set_units("work:mine.toml", ed.base, wb)["D_c"] == "mm"


def test_every_figure_spans_its_data_with_a_minimum_range(tmp_path):
    """One run's PVP: one point a direction, at |v| = 0.188285 and 0.188305 m/s (the two half-cycles' peaks).
    matplotlib's autoscale draws them on 0.18827..0.18832 m/s; the workbench's figures span a tenth of |v|."""
    from damperlab.gui import figs
    fig, (ax, ax2) = figs.new(rows=1, cols=2)
    ax.plot([0.188285, 0.188305], [-812.0, 1460.0], "o")
    im = ax2.pcolormesh(np.arange(3), np.arange(2), np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]), shading="auto")
    cbar = fig.colorbar(im, ax=ax2)
    lo, hi = ax.get_xlim()
    assert hi - lo < 1e-3 * 0.18829                              # the old axis
    figs.save(fig, tmp_path / "pvp.png")
    lo, hi = ax.get_xlim()
    assert lo < 0.18829 < hi and hi - lo >= figs.MIN_SPAN_REL * 0.18829 * (1 - 1e-9)
    ylo, yhi = ax.get_ylim()
    assert ylo <= -812.0 and yhi >= 1460.0 and yhi - ylo < 1.3 * 2272.0  # a wide axis is left as autoscale made it
    assert cbar.ax.get_ylim() == pytest.approx((1.0, 6.0))        # a colour bar is not an axis of data


def test_live_chart_ranges():
    from damperlab.gui.figs import rounded_out, spanned
    assert spanned(39.00, 39.02, 2.0, rel=0.0) == pytest.approx((38.01, 40.01))   # the ram at rest: 2 mm at least
    assert spanned(39.00, 39.02) == pytest.approx((37.059, 40.961))             # a tenth of 39.02 mm
    assert spanned(-500.0, 500.0, 50.0) == (-500.0, 500.0)                # a run: its own range
    lo, hi = rounded_out(*spanned(-3.2, 4.1, 50.0, rel=0.0))
    assert lo <= -24.55 and hi >= 25.45 and lo == round(lo) and hi == round(hi)


@pytest.fixture(scope="module")
def authed(browser, token_server):
    """A browser context that opened the workbench with its token once (the session cookie then serves)."""
    ctx = browser.new_context(viewport={"width": 1500, "height": 1000})
    pg = ctx.new_page()
    pg.set_default_timeout(TIMEOUT_MS)
    pg.goto(token_server["url"] + f"rig?token={token_server['token']}")
    yield ctx
    ctx.close()


@pytest.fixture(scope="module")
def shots(tmp_path_factory) -> Path:
    out = Path(os.environ.get("DAMPERLAB_SCREENSHOTS") or tmp_path_factory.mktemp("screenshots"))
    out.mkdir(parents=True, exist_ok=True)
    return out


def _shot(pg, shots: Path, name: str) -> Path:
    p = shots / f"{name}.png"
    height = min(int(pg.evaluate("document.documentElement.scrollHeight")), 2400)
    pg.set_viewport_size({"width": 1500, "height": max(height, 1000)})
    pg.wait_for_timeout(400)
    pg.screenshot(path=str(p))
    pg.set_viewport_size({"width": 1500, "height": 1000})
    return p


@pytest.mark.xdist_group("gui-browser")
@pytest.mark.slow
def test_damper_page_shows_and_takes_the_set_files_units(authed, token_server, shots):
    from playwright.sync_api import expect
    pg = authed.new_page()
    pg.goto(token_server["url"] + "damper")
    for key, text, unit in (("p_gas0", "10", "bar"), ("beta_l", "1.5", "GPa"), ("p_max", "300", "bar"),
                            ("theta", "54.43", "deg"), ("D_c", "46", "mm")):
        box = pg.locator(f'input[data-testid="key-{key}"]')
        expect(box).to_have_value(text)
        field = pg.locator("label.q-field", has=box)
        expect(field).to_contain_text(f"{key} [{unit}]")
    box = pg.locator('input[data-testid="key-p_gas0"]')
    box.fill("-2")
    box.press("Tab")
    expect(pg.get_by_test_id("key-refusal")).to_contain_text("rule: p_gas0 > 0 bar")
    box.fill("12")
    box.press("Tab")
    expect(pg.get_by_test_id("key-refusal")).to_be_empty()
    _shot(pg, shots, "honest-damper-units")
    pg.close()


@pytest.mark.xdist_group("gui-browser")
@pytest.mark.slow
def test_one_runs_pvp_and_the_live_chart_span_their_data(authed, token_server, shots, tmp_path):
    from _gui import select_field, upload
    from playwright.sync_api import expect

    from damperlab.excitation import Sine
    from damperlab.params import load_damper
    from damperlab.measurements.synthetic import synthesize
    p = load_damper("tfx-baseline", {"n_c": 20})
    dyno = tmp_path / "one-run.csv"
    synthesize(p, Sine(2.0, 0.015, x_mid=p.x_max / 2, cycles=6), seed=3).to_csv(dyno)
    pg = authed.new_page()
    pg.goto(token_server["url"] + "measurements")
    upload(pg, "meas-upload", [str(dyno), str(dyno.with_name(dyno.name + ".json"))])
    expect(select_field(pg, "meas-files")).to_contain_text("one-run.csv")
    pg.get_by_test_id("meas-run").click()
    expect(pg.get_by_test_id("meas-pvp").locator("img")).to_have_attribute("src", re.compile("^data:image/png"),
                                                                          timeout=180_000)
    _shot(pg, shots, "honest-measurements-one-run")
    # the rig's live chart at rest: its axes hold the signals with the minimum ranges
    pg.goto(token_server["url"] + "rig")
    expect(pg.get_by_test_id("status-state")).not_to_be_empty()
    _shot(pg, shots, "honest-rig-at-rest")
    pg.close()
