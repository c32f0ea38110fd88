"""``damperlab gui``: the browser workbench (damperlab.gui) on this machine."""
from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("gui", help="the workbench in a browser: the rig GUI of Fig. 3.4 and the engineer's pages",
                       description="Start the damperlab workbench, a local web application (NiceGUI) over the same "
                                   "Python API as the command line: the rig pages of Fig. 3.4 on the virtual rig "
                                   "(connection, dimensions, live signals, motion with preview and limit check, the "
                                   "procedure of Section 3.3, emergency stop), the lab store's runs, and the "
                                   "Damper, Simulate, Measurements, Fit, Ride and Sweep & design pages. It prints "
                                   "its URL; open it in a browser. It listens on 127.0.0.1 only unless --host says "
                                   "otherwise; on another address every request needs the access token that it "
                                   "prints (or --token-file). Files are read and written only in the lab store and the working "
                                   "folder. Needs the gui extra (pip install 'damperlab[gui]').")
    p.add_argument("--port", default="8050", metavar="PORT", help="TCP port (default 8050)")
    p.add_argument("--host", default="127.0.0.1", metavar="HOST",
                   help="address to listen on (default 127.0.0.1: this machine only; another, e.g. 0.0.0.0, lets "
                        "others reach the rig: then every page and action needs the access token, drawn at start "
                        "and printed once as the URL with ?token=...)")
    p.add_argument("--token-file", default=None, metavar="PATH",
                   help="a lab's fixed access token: the secret in PATH (at least 16 characters of A-Z a-z 0-9 . _ "
                        "~ -; the file readable by its owner only, chmod 600) instead of one drawn at each start; "
                        "asked for on any address")
    p.add_argument("--require-token", action="store_true",
                   help="ask for the access token on 127.0.0.1 too (e.g. on a machine that others log in to)")
    p.add_argument("--store", default="lab.db", metavar="STORE",
                   help="lab store: an SQLite file (created when missing; default lab.db) or an SQLAlchemy URL")
    p.add_argument("--workdir", default="workbench", metavar="DIR",
                   help="working folder for uploads, figures, exports and saved sets (default ./workbench; "
                        "created when missing)")
    p.add_argument("--damper", default="tfx-baseline", metavar="SET",
                   help="the damper set the virtual rig holds and the pages start from (default tfx-baseline)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..errors import DamperlabError
    from ..extras import require
    # the gui extra: NiceGUI, and SQLAlchemy for the workbench's lab store (damperlab.gui.app imports it)
    require("nicegui", "gui", "damperlab gui")
    require("sqlalchemy", "gui", "damperlab gui (its lab store)")
    from ..gui.app import check_workdir, read_token_file, serve
    try:
        port = int(args.port)
    except ValueError:
        raise DamperlabError(f"--port {args.port!r} must be a whole number from 1 to 65535") from None
    if args.token_file is not None:
        read_token_file(args.token_file)          # refused before the working folder is made
    check_workdir(args.workdir, force=bool(getattr(args, "force", False)))
    serve(port=port, host=args.host, store=args.store, workdir=args.workdir, damper=args.damper,
          token_file=args.token_file, require_token=bool(args.require_token))
    return 0
