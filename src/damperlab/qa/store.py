"""Production-test verdicts in the lab store (issue 26): one row per judged part in the table
``damperlab_qa_results`` of a :class:`~damperlab.rig.store.LabStore` (SQLite by default, any SQLAlchemy
database), beside the store's rig runs.

Each row holds the part's serial, its verdict, the spec's name, its :attr:`~damperlab.qa.spec.Spec.hash` and the
spec itself (TOML), the batch it was judged in (one id per ``damperlab qa`` call), the time, and the part's points
as JSON. The table is made on the first verdict written; a store without it holds no verdicts.
"""
from __future__ import annotations

import datetime as _dt
import json
import tomllib
import uuid
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..extras import require
from ..rig.store import LabStore
from .judge import BatchResult, PartVerdict, PointVerdict
from .spec import parse_spec

# as damperlab.rig.store: the verdicts' table is made on import; without SQLAlchemy the one-line refusal
require("sqlalchemy", "lab", "the lab store")
import sqlalchemy as sa  # noqa: E402

_md = sa.MetaData()
qa_table = sa.Table("damperlab_qa_results", _md,
                    sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
                    sa.Column("batch_id", sa.String(32), nullable=False),
                    sa.Column("serial", sa.String(200), nullable=False),
                    sa.Column("passed", sa.Boolean, nullable=False),
                    sa.Column("spec_name", sa.String(200), nullable=False),
                    sa.Column("spec_hash", sa.String(64), nullable=False),
                    sa.Column("spec_toml", sa.Text, nullable=False),
                    sa.Column("judged_utc", sa.String(40), nullable=False),
                    sa.Column("result_json", sa.Text, nullable=False))


def store_batch(store: str | Path, result: BatchResult) -> str:
    """Write one row per judged part of *result* into the lab store *store* (created when missing), in one
    transaction; returns the batch id.

    Parameters
    ----------
    store : str or pathlib.Path
        An SQLite file or an SQLAlchemy URL.
    result : BatchResult
        The judged batch.
    """
    batch_id = "b" + uuid.uuid4().hex[:12]
    now = _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds")
    toml = result.spec.to_toml()
    with LabStore(store, create=True) as lab:
        _md.create_all(lab.engine, checkfirst=True)
        rows = [{"batch_id": batch_id, "serial": p.serial, "passed": p.passed, "spec_name": result.spec.name,
                 "spec_hash": result.spec.hash, "spec_toml": toml, "judged_utc": now,
                 "result_json": json.dumps(p.to_dict(), allow_nan=False)} for p in result.parts]
        if rows:
            with lab.engine.begin() as con:
                con.execute(qa_table.insert(), rows)
    return batch_id


def stored_verdicts(store: str | Path, serial: str | None = None) -> list[dict[str, Any]]:
    """The verdicts in *store* (of part *serial*, or all), oldest first, each with its points decoded.

    Parameters
    ----------
    store : str or pathlib.Path
        An SQLite file or an SQLAlchemy URL.
    serial : str, optional
        Only this part's verdicts.
    """
    with LabStore(store) as lab:
        if not sa.inspect(lab.engine).has_table(qa_table.name):
            return []
        q = sa.select(qa_table).order_by(qa_table.c.id)
        if serial is not None:
            q = q.where(qa_table.c.serial == serial)
        with lab.engine.connect() as con:
            rows = [dict(r) for r in con.execute(q).mappings().all()]
    for r in rows:
        r["result"] = json.loads(r.pop("result_json"))
    return rows


def stored_batches(store: str | Path) -> list[dict[str, Any]]:
    """The batches in *store*, oldest first: batch_id, spec_name, judged_utc, n_parts, n_passed.

    Parameters
    ----------
    store : str or pathlib.Path
        An SQLite file or an SQLAlchemy URL.
    """
    out: dict[str, dict[str, Any]] = {}
    for r in stored_verdicts(store):
        b = out.setdefault(r["batch_id"], {"batch_id": r["batch_id"], "spec_name": r["spec_name"],
                                           "judged_utc": r["judged_utc"], "n_parts": 0, "n_passed": 0})
        b["n_parts"] += 1
        b["n_passed"] += int(bool(r["passed"]))
    return list(out.values())


def load_batch(store: str | Path, batch_id: str) -> BatchResult:
    """A stored batch as a :class:`~damperlab.qa.judge.BatchResult` (its spec from the stored TOML, each part's
    points matched to the spec's targets), e.g. for the workbench.

    Parameters
    ----------
    store : str or pathlib.Path
        An SQLite file or an SQLAlchemy URL.
    batch_id : str
        The batch (:func:`stored_batches`).
    """
    rows = [r for r in stored_verdicts(store) if r["batch_id"] == batch_id]
    if not rows:
        known = [b["batch_id"] for b in stored_batches(store)]
        raise DamperlabError(f"batch {batch_id!r} is not in store {store}; its batches: {', '.join(known) or 'none'}")
    spec = parse_spec(tomllib.loads(rows[0]["spec_toml"]), rows[0]["spec_name"])
    parts = []
    for r in rows:
        points = []
        for q in r["result"]["points"]:
            t = next(t for t in spec.targets if str(t.direction) == q["direction"] and t.v_mps == q["v_mps"])
            points.append(PointVerdict(t, float(q["F_N"]), float(q["v_measured_mps"]), tuple(q["runs"])))
        parts.append(PartVerdict(r["serial"], tuple(points), tuple(r["result"]["runs"])))
    return BatchResult(spec, tuple(parts))
