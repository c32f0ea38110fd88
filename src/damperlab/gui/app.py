"""The damperlab workbench (``damperlab gui``): NiceGUI pages over damperlab's Python API.

Pages: ``/`` and ``/rig`` (the rig GUI of Fig. 3.4, panels 1-7), ``/runs`` (the lab store's runs: filter
and export), and the engineer's pages ``/damper``, ``/simulate``, ``/measurements``, ``/fit``, ``/ride``,
``/sweep`` (:mod:`damperlab.gui.engineer`). Every page carries the emergency stop and the status bar.
"""
from __future__ import annotations

import json
import os
import re
import secrets
import stat
import sys
from http.cookies import CookieError, SimpleCookie
from pathlib import Path
from typing import Any
from urllib.parse import parse_qsl, urlencode

from ..errors import DamperlabError
from .files import WorkFolder
from .rigctl import STEPS, RigController

LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")
#: the smallest ranges of the live chart's axes: position [mm], force [N]
LIVE_FLOORS = (2.0, 50.0)
PAGES = (("/rig", "Rig"), ("/runs", "Runs"), ("/damper", "Damper"), ("/simulate", "Simulate"),
         ("/measurements", "Measurements"), ("/fit", "Fit"), ("/ride", "Ride"), ("/sweep", "Sweep & design"),
         ("/qa", "Production test"))


class Workbench:
    """What the pages share: the working folder, the lab store, the rig and the chosen damper set."""

    def __init__(self, store_path: str | Path, workdir: str | Path, *, damper: str = "tfx-baseline"):
        from ..params import load_damper
        from ..rig import LabStore
        self.work = WorkFolder(workdir)
        self.store_path = str(store_path)
        self.store = LabStore(store_path, create=True)
        self.params = load_damper(damper)
        self.rig = RigController(self.store, self.params)
        self.damper_name = damper
        self.jobs: dict[str, Any] = {}

    def close(self) -> None:
        self.store.close()


def section_card(title: str):
    from nicegui import ui
    c = ui.card().classes("w-full")
    with c:
        ui.label(title).classes("text-subtitle1 text-weight-bold")
    return c


def frame(wb: Workbench, title: str) -> None:
    """Header (navigation, emergency stop) and footer (status bar: state and last message) of every page."""
    from nicegui import ui
    ui.page_title(f"damperlab · {title}")
    with ui.header().classes("items-center justify-between bg-blue-grey-9 q-py-xs"):
        with ui.row().classes("items-center gap-1"):
            ui.label("damperlab workbench").classes("text-h6 q-mr-md")
            for path, name in PAGES:
                ui.link(name, path).classes("text-white q-px-sm").props(f'data-testid="nav-{name.split()[0].lower()}"')
        ui.button("EMERGENCY STOP", on_click=lambda: wb.rig.emergency_stop(), color="red") \
            .props('data-testid="estop" icon=report size=lg push').classes("text-weight-bolder")
    with ui.footer().classes("bg-grey-3 text-black q-py-xs"):
        with ui.row().classes("w-full items-center no-wrap"):
            ui.label("state:").classes("text-weight-bold")
            state = ui.label().props('data-testid="status-state"').classes("text-weight-bold text-primary")
            ui.label("·")
            msg = ui.label().props('data-testid="status-message"').classes("ellipsis")

    def refresh() -> None:
        snap = wb.rig.snapshot()
        state.text = snap["state"] + (f" ({snap['busy']})" if snap["busy"] else "")
        msg.text = snap["message"]
        msg.classes(replace="ellipsis " + ("text-negative" if snap["kind"] == "refused" else "text-black"))
    refresh()
    ui.timer(0.3, refresh)


# ---- the rig page (Fig. 3.4) ----------------------------------------------------------------------------
def rig_page(wb: Workbench) -> None:
    from nicegui import ui

    from ..plotting import plot_limits
    from ..rig.interface import RigLimits
    from . import figs
    rc = wb.rig
    frame(wb, "rig")
    buttons: dict[str, tuple[Any, Any]] = {}

    def step_button(step: str, label: str, **kw: Any) -> None:
        with ui.column().classes("gap-0"):
            b = ui.button(label, on_click=lambda s=step: rc.step(s), **kw).props(f'data-testid="step-{step}" no-caps')
            why = ui.label().classes("text-caption text-grey-7").props(f'data-testid="why-{step}"') \
                .style("max-width: 11rem; line-height: 1.1")
        buttons[step] = (b, why)

    with ui.row().classes("w-full no-wrap items-start"):
        with ui.column().classes("w-1/3"):
            with section_card("1 · Target PC (connection)"):
                ui.label("target: damperlab virtual rig (PI + feed-forward ram, Table 3.1 limits)") \
                    .classes("text-caption")
                conn = ui.label().props('data-testid="conn-status"')
                with ui.row():
                    ui.button("Connect to Target PC", on_click=rc.connect).props('data-testid="connect" no-caps')
                    ui.button("Disconnect", on_click=rc.disconnect, color="grey").props('data-testid="disconnect" no-caps')
                ui.label(f"specimen: damper model {rc.params.name}").classes("text-caption") \
                    .props('data-testid="specimen"')
            with section_card("2 · Damper dimensions"):
                L_ext = (getattr(rc.params, "L_ext", None) or 0.410) * 1e3
                with ui.row():
                    lmax = ui.number("L_max [mm]", value=round(L_ext, 3), format="%.1f").props('data-testid="lmax"')
                    lmin = ui.number("L_min [mm]", value=round(L_ext - rc.params.x_max * 1e3, 3), format="%.1f") \
                        .props('data-testid="lmin"')
                    margin = ui.number("margin [mm]", value=2.0, format="%.1f").props('data-testid="margin"')
                stroke = ui.label().props('data-testid="stroke"')
                ui.button("Set", on_click=lambda: rc.set_dimensions(lmax.value, lmin.value, margin.value)) \
                    .props('data-testid="set-dims" no-caps')
                limits = ui.label().classes("text-caption").props('data-testid="ram-limits"')
            with section_card("5-7 · Procedure (Section 3.3)"):
                prompt = ui.label().classes("text-weight-medium text-primary").props('data-testid="prompt"')
                with ui.grid(columns=3).classes("items-start gap-2"):
                    for step, label in STEPS[:7]:
                        step_button(step, label)
                ui.label("Two-hand control: hold both buttons to move the upper clamp").classes("text-caption")
                with ui.row().classes("items-center"):
                    clamp = ui.toggle({10e-3: "raise 10 mm", 1e-3: "raise 1 mm", -1e-3: "lower 1 mm",
                                       -0.5e-3: "lower 0.5 mm"}, value=-1e-3).props('data-testid="clamp-step" no-caps')
                    clamp.bind_value(rc, "clamp_step")
                    for hand in ("left", "right"):
                        hb = ui.button(f"hold: {hand} hand", color="orange").props(f'data-testid="hand-{hand}" no-caps')
                        hb.on("pointerdown", lambda _e, h=hand: rc.press(h, True))
                        hb.on("pointerup", lambda _e, h=hand: rc.press(h, False))
                        hb.on("pointerleave", lambda _e, h=hand: rc.press(h, False))
                preload = ui.label().classes("text-caption").props('data-testid="preload"')
                with ui.grid(columns=3).classes("items-start gap-2"):
                    for step, label in STEPS[7:9]:
                        step_button(step, label)
                with ui.grid(columns=3).classes("items-start gap-2"):
                    for step, label in STEPS[9:]:
                        step_button(step, label, **({"color": "red"} if step == "stop" else {}))
                note = ui.input("operator note (saved with the run)").classes("w-full")
                note.bind_value(rc, "note")
        with ui.column().classes("w-2/3"):
            with section_card("3 · Live signals: LVDT position and load cell"):
                readout = ui.label().props('data-testid="readout"').classes("text-mono")
                chart = ui.echart({
                    "animation": False, "legend": {"data": ["position [mm]", "force [N]"], "top": 0},
                    "grid": {"left": 60, "right": 70, "top": 40, "bottom": 45},
                    "xAxis": {"type": "value", "name": "time into the run [s]", "nameLocation": "middle",
                              "nameGap": 28, "scale": True},
                    "yAxis": [{"type": "value", "name": "position [mm]", "scale": True},
                              {"type": "value", "name": "force [N]", "scale": True}],
                    "series": [{"name": "position [mm]", "type": "line", "showSymbol": False, "data": []},
                               {"name": "force [N]", "type": "line", "showSymbol": False, "yAxisIndex": 1,
                                "data": []}]}).classes("w-full h-56").props('data-testid="live-chart"')
                samples = ui.label().classes("text-caption").props('data-testid="samples"')
            with section_card("4 · Motion: type, amplitude, frequency; preview and limit check"):
                with ui.row():
                    kind = ui.select({"sine": "sine", "triangle": "smoothed triangle"}, value="sine",
                                     label="type").props('data-testid="motion-type"')
                    amp = ui.number("amplitude [mm]", value=20.0, format="%.2f").props('data-testid="amplitude"')
                    freq = ui.number("frequency [Hz]", value=2.0, format="%.3f").props('data-testid="frequency"')
                    period = ui.label().classes("self-center")
                    cycles = ui.number("cycles", value=6, format="%g").props('data-testid="cycles"')
                checks = ui.label().classes("text-caption").props('data-testid="checks"')
                refusal = ui.label().classes("text-negative text-weight-medium").props('data-testid="limit-refusal"')

                def preview_and_figures(args: tuple) -> tuple[Any, str, str] | None:
                    pv = rc.set_trajectory(*args)        # the model's predicted force: seconds, off the event loop
                    if pv is None:
                        return None
                    p = wb.work.path("figures", "rig-preview.png")
                    figs.save(pv.plot(), p)
                    f3 = wb.work.path("figures", "rig-fig33.png")
                    figs.save(plot_limits(None, rc.proc.dims, getattr(rc.rig, "limits", None) or RigLimits()), f3)
                    return pv, figs.data_url(p), figs.data_url(f3)

                async def check() -> None:
                    from nicegui import run
                    checks.text, refusal.text = "checking the trajectory against every limit ...", ""
                    out = await run.io_bound(preview_and_figures, (kind.value, amp.value or 0, freq.value or 0,
                                                                   cycles.value or 0))
                    if out is None:
                        refusal.text = rc.message
                        checks.text = ""
                        return
                    pv, prev_url, lim_url = out
                    checks.text = "limit check passed: " + "; ".join(
                        f"{n} {p:.3g} of {a:.3g} {u}" for n, p, a, u in pv.checks)
                    prev.set_source(prev_url)
                    lim_fig.set_source(lim_url)
                ui.button("Check trajectory (preview)", on_click=check).props('data-testid="check-trajectory" no-caps')
                with ui.row().classes("w-full no-wrap"):
                    prev = ui.image().classes("w-1/2").props('data-testid="preview-figure"')
                    lim_fig = ui.image().classes("w-1/2").props('data-testid="fig33"')

    def refresh() -> None:
        snap = rc.snapshot()
        st = snap["status"]
        conn.text = ("connected" if st["connected"] else "not connected") + \
            f" · aggregate {'on' if st['aggregate_on'] else 'off'} · bypass {'on' if st['bypass_on'] else 'off'}" + \
            (" · EMERGENCY STOP" if st["emergency_stop"] else "")
        try:
            s = (float(lmax.value) - float(lmin.value))
            stroke.text = f"permissible stroke S = L_max - L_min = {s:.1f} mm"
        except (TypeError, ValueError):
            stroke.text = "enter L_max and L_min in mm"
        d = snap["dims"]
        limits.text = (f"ram range set: {st['range_low'] * 1e3:.1f}..{st['range_high'] * 1e3:.1f} mm"
                       if st["limits_set"] else "no ram limits set")
        if d:
            limits.text += f" · damper x {d['margin_m'] * 1e3:.1f}..{(d['stroke_m'] - d['margin_m']) * 1e3:.1f} mm"
        prompt.text = f"the host asks: {snap['prompt']}" if snap["prompt"] else ""
        preload.text = (f"damper mounted, preload {snap['clamp_lowering_mm']:.2f} mm (about 3 mm, step 6.4)"
                        if snap["mounted"] else "no damper mounted in the clamps")
        for step, (b, why) in buttons.items():
            reason = rc.refusal(step)
            b.set_enabled(reason is None)
            why.text = "" if reason is None else reason.split("; the host asks")[0]
        readout.text = f"ram {st['ram_position'] * 1e3:8.2f} mm · force {st['force']:8.1f} N · rig clock {st['time']:.2f} s"
        t, r, F = rc.live_series()
        chart.options["series"][0]["data"] = [[float(a), float(b)] for a, b in zip(t, r, strict=True)]
        chart.options["series"][1]["data"] = [[float(a), float(b)] for a, b in zip(t, F, strict=True)]
        # the axes span the signals with a minimum range (LIVE_FLOORS), so that the noise at rest is not drawn as
        # a full-height wave: 2 mm is 100 times the LVDT's 20 um rms, 50 N holds the load cell's 8 N rms within
        # +-3 sigma (damperlab.measurements.synthetic's noise defaults, which the virtual rig uses)
        for axis, values, floor in ((chart.options["yAxis"][0], r, LIVE_FLOORS[0]),
                                    (chart.options["yAxis"][1], F, LIVE_FLOORS[1])):
            if len(values):
                axis["min"], axis["max"] = figs.rounded_out(*figs.spanned(float(min(values)), float(max(values)),
                                                                          floor, rel=0.0))
        chart.update()
        samples.text = f"{rc.run_samples} samples streamed in the last run"
        try:
            period.text = f"period {1.0 / float(freq.value):.3f} s"
        except (TypeError, ValueError, ZeroDivisionError):
            period.text = ""
    refresh()
    ui.timer(0.25, refresh)


# ---- the run list -----------------------------------------------------------------------------------
def filter_runs(runs: list[dict[str, Any]], damper: str | None, settings: str, date_from: str | None,
                date_to: str | None) -> list[dict[str, Any]]:
    """The runs of the store that match the damper, a settings text (n_c value or note/trajectory words)
    and a date range (ISO dates, inclusive)."""
    out = []
    for r in runs:
        if damper and r["damper"] != damper:
            continue
        if settings:
            hay = f"n_c={r['n_c']} {r['trajectory']} {r['operator_note']} {r['status']}".lower()
            if not all(w in hay for w in settings.lower().split()):
                continue
        day = str(r["started_utc"])[:10]
        if date_from and day < date_from:
            continue
        if date_to and day > date_to:
            continue
        out.append(r)
    return out


def runs_page(wb: Workbench) -> None:
    from nicegui import ui
    frame(wb, "runs")
    cols = [{"name": k, "label": k, "field": k, "sortable": True} for k in
            ("run_id", "started_utc", "damper", "n_c", "trajectory", "status", "n_samples", "operator_note")]
    with section_card("Runs in the lab store " + wb.store_path):
        with ui.row().classes("items-end"):
            damper = ui.select([""], value="", label="damper").classes("w-48").props('data-testid="filter-damper"')
            settings = ui.input("settings (e.g. n_c=20, sine 2 Hz)").props('data-testid="filter-settings"')
            d_from = ui.input("from date (YYYY-MM-DD)").props('data-testid="filter-from"')
            d_to = ui.input("to date (YYYY-MM-DD)").props('data-testid="filter-to"')
        table = ui.table(columns=cols, rows=[], row_key="run_id", selection="multiple", pagination=15) \
            .classes("w-full").props('data-testid="runs-table"')
        count = ui.label().props('data-testid="runs-count"')
        out = ui.label().props('data-testid="export-result"')
        links = ui.row()

        def refresh() -> None:
            runs = wb.store.list_runs()
            names = sorted({r["damper"] for r in runs})
            damper.options = ["", *names]
            damper.update()
            rows = filter_runs(runs, damper.value or None, settings.value or "", d_from.value or None,
                               d_to.value or None)
            table.rows = [{k: r[k] for k in ("run_id", "started_utc", "damper", "n_c", "trajectory", "status",
                                               "n_samples", "operator_note")} for r in reversed(rows)]
            table.update()
            count.text = f"{len(rows)} of {len(runs)} runs"

        def export() -> None:
            chosen = table.selected or table.rows
            if not chosen:
                out.text = "no runs to export"
                return
            written = []
            for r in chosen:
                p = wb.work.path("exports", f"{r['run_id']}.csv")
                wb.store.export(r["run_id"], p)
                written.append(p)
            listing = wb.work.path("exports", "runs.json")
            listing.write_text(json.dumps(chosen, indent=1, default=str) + "\n", encoding="utf-8")
            out.text = f"exported {len(written)} run(s) to {wb.work.root / 'exports'}: " + \
                ", ".join(p.name for p in written)
            links.clear()
            with links:
                for p in [*written, listing]:
                    ui.link(p.name, f"/files/exports/{p.name}").props(f'download data-testid="export-link-{p.stem}"')
        for w in (damper, settings, d_from, d_to):
            w.on_value_change(lambda _e: refresh())
        with ui.row():
            ui.button("Refresh", on_click=refresh).props('data-testid="runs-refresh" no-caps')
            ui.button("Export selected (or all shown) as CSV", on_click=export) \
                .props('data-testid="runs-export" no-caps')
        refresh()


# ---- serving ------------------------------------------------------------------------------------------
def build(wb: Workbench) -> None:
    """Register every page on NiceGUI's app."""
    from nicegui import app, ui

    from . import engineer, qa_page

    @ui.page("/")
    def _index() -> None:
        rig_page(wb)

    @ui.page("/rig")
    def _rig() -> None:
        rig_page(wb)

    @ui.page("/runs")
    def _runs() -> None:
        runs_page(wb)

    @app.get("/files/{sub}/{name:path}")
    def _file(sub: str, name: str):
        """A file of the working folder (exports, figures, saved sets) by its name; refused outside it."""
        from fastapi.responses import FileResponse, PlainTextResponse
        if sub not in ("exports", "figures", "dampers", "stacks", "uploads"):
            return PlainTextResponse(f"folder {sub!r} is not a folder of the working folder", status_code=404)
        try:
            p = wb.work.path(sub, name)
        except DamperlabError as exc:
            return PlainTextResponse(str(exc), status_code=403)
        if not p.is_file():
            return PlainTextResponse(f"{sub}/{name}: no such file in the working folder", status_code=404)
        return FileResponse(p, filename=p.name)

    engineer.register(wb)
    qa_page.register(wb)
    app.on_shutdown(wb.close)


# ---- who may drive the rig: the access token ----------------------------------------------------------
#: a token's characters: safe in a URL's query and in a cookie without quoting (secrets.token_urlsafe's)
TOKEN_CHARS = re.compile(r"^[A-Za-z0-9._~-]+$")
MIN_TOKEN_CHARS = 16


def read_token_file(path: str | Path) -> str:
    """The access token kept in *path* (a lab's fixed secret): its text without the surrounding blanks.

    Refused, with one sentence each: a missing or unreadable file, an empty one, one shorter than
    :data:`MIN_TOKEN_CHARS` characters or with characters beyond ``A-Z a-z 0-9 . _ ~ -``, and (on POSIX) one
    that its group or others may read or write: a secret that others can read is no secret (``chmod 600``)."""
    p = Path(path)
    try:
        mode = p.stat().st_mode
        text = p.read_text(encoding="utf-8").strip()
    except (OSError, UnicodeDecodeError) as exc:
        raise DamperlabError(f"--token-file {path}: cannot be read ({exc.__class__.__name__}: {exc})") from None
    if not stat.S_ISREG(mode):
        raise DamperlabError(f"--token-file {path}: is not a regular file")
    if os.name == "posix" and mode & 0o077:
        raise DamperlabError(f"--token-file {path}: its mode {stat.filemode(mode)} lets others read or change the "
                             f"secret; make it readable by its owner only (chmod 600 {path})")
    if not text:
        raise DamperlabError(f"--token-file {path}: is empty; write a secret of at least {MIN_TOKEN_CHARS} "
                             "characters into it (e.g. python -c 'import secrets; print(secrets.token_urlsafe())')")
    if len(text) < MIN_TOKEN_CHARS or not TOKEN_CHARS.match(text):
        raise DamperlabError(f"--token-file {path}: the token must be at least {MIN_TOKEN_CHARS} characters of "
                             f"A-Z a-z 0-9 . _ ~ - (it has {len(text)}{'' if TOKEN_CHARS.match(text) else ', and others'})")
    return text


def access_token(host: str, token_file: str | Path | None = None, require_token: bool = False) -> str | None:
    """The token the workbench asks for, or None when it needs none.

    A server on this machine only (:data:`LOCAL_HOSTS`) needs none unless *require_token*; any other address
    needs one. *token_file* gives a lab's fixed secret (:func:`read_token_file`, on any address); otherwise a
    new one is drawn at each start (``secrets.token_urlsafe``, 256 bits)."""
    if token_file is not None:
        return read_token_file(token_file)
    if require_token or host not in LOCAL_HOSTS:
        return secrets.token_urlsafe(32)
    return None


def cookie_name(port: int) -> str:
    """The session cookie of the workbench on *port* (a browser keeps cookies per host, not per port)."""
    return f"damperlab_token_{port}"


class TokenGuard:
    """ASGI middleware: every request (pages, files, uploads, the websocket that carries every click, the
    emergency stop included) needs the access token.

    ``GET ...?token=TOKEN`` with the right token sets it as a session cookie (HttpOnly, SameSite=Strict, no
    expiry: it ends with the browser session) and redirects to the same address without it, so it leaves
    the address bar and the history; later requests carry the cookie. Anything else is refused: HTTP 403 with
    one sentence, a websocket closed with code 1008 (policy violation) before it opens."""

    def __init__(self, app: Any, token: str, port: int):
        self.app = app
        self.token = token.encode("utf-8")
        self.cookie = cookie_name(port)

    def _ok(self, given: str | None) -> bool:
        return given is not None and secrets.compare_digest(given.encode("utf-8", "replace"), self.token)

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope.get("headers", [])}
        cookies = SimpleCookie()
        try:
            cookies.load(headers.get("cookie", ""))
        except CookieError:
            pass
        morsel = cookies.get(self.cookie)
        if self._ok(morsel.value if morsel is not None else None):
            await self.app(scope, receive, send)
            return
        query = parse_qsl(scope.get("query_string", b"").decode("latin-1"), keep_blank_values=True)
        given = [v for k, v in query if k == "token"]
        if scope["type"] == "http" and scope.get("method") in ("GET", "HEAD") and given and self._ok(given[-1]):
            rest = urlencode([(k, v) for k, v in query if k != "token"])
            location = scope.get("root_path", "") + scope.get("path", "/") + (f"?{rest}" if rest else "")
            await send({"type": "http.response.start", "status": 303, "headers": [
                (b"location", location.encode("latin-1")), (b"cache-control", b"no-store"),
                (b"set-cookie", f"{self.cookie}={self.token.decode()}; Path=/; HttpOnly; SameSite=Strict".encode())]})
            await send({"type": "http.response.body", "body": b""})
            return
        if scope["type"] == "websocket":
            await receive()                                   # websocket.connect, answered by a close
            await send({"type": "websocket.close", "code": 1008})
            return
        body = (b"damperlab workbench: refused without the access token; open the address with ?token=... that "
                b"`damperlab gui` printed when it started (or the lab's --token-file secret)\n")
        await send({"type": "http.response.start", "status": 403,
                    "headers": [(b"content-type", b"text/plain; charset=utf-8"), (b"cache-control", b"no-store")]})
        await send({"type": "http.response.body", "body": body})


def startup_lines(host: str, port: int, token: str | None, token_file: str | Path | None,
                  where: str) -> tuple[str, list[str]]:
    """What the workbench prints when it starts: its address on stdout (with ``?token=`` once, when the token
    was drawn for this start; a lab's token file is not echoed into logs) and its warnings on stderr."""
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{port}/"
    if token is not None and token_file is None:
        url += f"?token={token}"
    line = f"damperlab workbench: {url}  ({where}; stop with Ctrl+C)"
    if token_file is not None:
        line += f"; access token: the secret in {token_file} (open {url}?token=SECRET once)"
    warnings = []
    if host not in LOCAL_HOSTS:
        warnings.append(f"damperlab: warning: the workbench listens on {host}, not only on this machine: anyone who "
                        "can reach this port and has the access token can operate the rig and read the lab store "
                        "and the working folder; the token travels in clear over http, so serve it behind a TLS "
                        "reverse proxy (README: the workbench in a browser)")
    return line, warnings


def serve(*, port: int = 8050, host: str = "127.0.0.1", store: str = "lab.db", workdir: str = "workbench",
          damper: str = "tfx-baseline", token_file: str | Path | None = None, require_token: bool = False) -> None:
    """Start the workbench (blocks until stopped): prints its URL; beyond this machine (or with *token_file* or
    *require_token*) every request needs the access token (:class:`TokenGuard`, :func:`access_token`)."""
    if not (isinstance(port, int) and 1 <= port <= 65535):
        raise DamperlabError(f"--port {port!r} must be a whole number from 1 to 65535")
    store_path = Path(store)
    if "://" not in store and store_path.exists() and store_path.is_dir():
        raise DamperlabError(f"--store {store} is a folder; give a lab-store file (created when missing)")
    token = access_token(host, token_file, require_token)     # refused before anything opens
    wb = Workbench(store, workdir, damper=damper)
    from nicegui import app, ui
    build(wb)
    if token is not None:
        app.add_middleware(TokenGuard, token=token, port=port)
    line, warnings = startup_lines(host, port, token, token_file,
                                   f"lab store {store}, working folder {wb.work.root}")
    print(line, flush=True)
    for w in warnings:
        print(w, file=sys.stderr, flush=True)
    ui.run(host=host, port=port, title="damperlab workbench", show=False, reload=False,
           show_welcome_message=False, uvicorn_logging_level="warning", favicon="🛠", storage_secret=None)


MARKER = ".damperlab-workbench"


def check_workdir(workdir: str | Path, *, force: bool = False) -> Path:
    """Refuse a working folder that holds other files and was never a workbench's (e.g. a home folder),
    unless *force*; a new or empty folder, or one the workbench used before, is taken (and marked)."""
    p = Path(workdir)
    if p.exists() and not p.is_dir():
        raise DamperlabError(f"--workdir {workdir}: is a file, not a folder")
    if p.is_dir() and not (p / MARKER).exists() and any(p.iterdir()) and not force:
        raise DamperlabError(f"--workdir {workdir} holds files and is not a damperlab workbench folder; give an "
                             "empty or new folder, or --force to use it (its files are kept)")
    p.mkdir(parents=True, exist_ok=True)
    (p / MARKER).write_text("a damperlab workbench working folder (damperlab gui --workdir)\n", encoding="utf-8")
    return p


__all__ = ["serve", "build", "Workbench", "filter_runs", "rig_page", "runs_page", "PAGES", "LOCAL_HOSTS", "check_workdir",
           "TokenGuard", "access_token", "read_token_file", "startup_lines", "cookie_name"]
