"""The damperlab workbench (``damperlab gui``): NiceGUI pages over damperlab's Python API.

This module builds the app and serves it: the routes to the pages (:data:`ROUTES`, one module of
:mod:`damperlab.gui.pages` each: ``/`` and ``/rig`` the rig GUI of Fig. 3.4, ``/runs``, ``/damper``,
``/simulate``, ``/measurements``, ``/fit``, ``/ride``, ``/sweep``, ``/qa``), the working folder's files, the access
token that guards every request, and the working folder's check. Every page carries the emergency stop and the
status bar (:func:`damperlab.gui.layout.frame`).
"""
from __future__ import annotations

import os
import re
import secrets
import stat
import sys
from collections.abc import Callable
from http.cookies import CookieError, SimpleCookie
from pathlib import Path
from typing import Any
from urllib.parse import parse_qsl, urlencode

from ..errors import DamperlabError
from ..extras import require
from .pages.damper import damper_page
from .pages.fit import fit_page
from .pages.measurements import measurements_page
from .pages.qa import qa_page
from .pages.ride import ride_page
from .pages.rig import rig_page
from .pages.runs import runs_page
from .pages.simulate import simulate_page
from .pages.sweep import sweep_page
from .workbench import Workbench

LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")
#: the pages' routes: path -> the function that builds the page for a workbench (damperlab.gui.pages)
ROUTES: dict[str, Callable[[Workbench], None]] = {
    "/": rig_page, "/rig": rig_page, "/runs": runs_page, "/damper": damper_page, "/simulate": simulate_page,
    "/measurements": measurements_page, "/fit": fit_page, "/ride": ride_page, "/sweep": sweep_page, "/qa": qa_page}


# ---- serving ------------------------------------------------------------------------------------------
def build(wb: Workbench) -> None:
    """Register every page (:data:`ROUTES`) and the working folder's files on NiceGUI's app."""
    from nicegui import app, ui

    for path, page in ROUTES.items():
        ui.page(path)(lambda page=page: page(wb))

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
    require("nicegui", "gui", "the workbench")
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


__all__ = ["serve", "build", "ROUTES", "LOCAL_HOSTS", "check_workdir", "TokenGuard", "access_token", "read_token_file",
           "startup_lines", "cookie_name"]
