"""The lab store: every rig run with its full metadata, in SQLite by default or on any SQLAlchemy database.

``--store lab.db`` is an SQLite file; ``--store postgresql+psycopg://user@host/db`` (any SQLAlchemy URL)
puts the same tables on a shared server. Tables:

- ``damperlab_meta``: ``format = damperlab-lab-store`` and the schema version; a database without it
  is not a damperlab store and is refused;
- ``damperlab_runs``: one row per run: run id, status, times, damper name and hash, n_c, trajectory,
  operator note and a JSON document with everything else (damper values, settings, trajectory,
  dimensions, rig, procedure log);
- ``damperlab_samples``: the streamed chunks of a run (float64 blobs of t, ram, force, command).

Atomicity: a run's row is written with status ``in_progress`` before the ram moves, each chunk is
committed as it streams, and the final status (``complete`` or ``incomplete`` with its reason) is
set in one transaction at the end. A process killed mid-run leaves its run ``in_progress`` (listed
as not complete, never as complete) and every earlier run untouched: each write is a database
transaction, so a kill cannot leave half a row or half a chunk.
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import uuid
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..extras import MissingExtraError, missing_message, require
from ..measurements.measurement import Measurement

# the store's tables are SQLAlchemy objects made on import: without SQLAlchemy, importing this module is the
# one-line refusal naming the extra (the commands that need no store do not import it)
require("sqlalchemy", "lab", "the lab store")
import sqlalchemy as sa  # noqa: E402
from sqlalchemy import exc as sa_exc  # noqa: E402

FORMAT = "damperlab-lab-store"
SCHEMA_VERSION = "1"

_md = sa.MetaData()
meta_table = sa.Table("damperlab_meta", _md,
                      sa.Column("key", sa.String(64), primary_key=True),
                      sa.Column("value", sa.Text, nullable=False))
runs_table = sa.Table("damperlab_runs", _md,
                      sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
                      sa.Column("run_id", sa.String(32), nullable=False, unique=True),
                      sa.Column("status", sa.String(16), nullable=False),
                      sa.Column("reason", sa.Text, nullable=False, default=""),
                      sa.Column("started_utc", sa.String(40), nullable=False),
                      sa.Column("finished_utc", sa.String(40)),
                      sa.Column("damper", sa.String(200), nullable=False),
                      sa.Column("damper_hash", sa.String(64), nullable=False),
                      sa.Column("n_c", sa.Integer),
                      sa.Column("trajectory", sa.Text, nullable=False),
                      sa.Column("rig", sa.String(100), nullable=False),
                      sa.Column("operator_note", sa.Text, nullable=False, default=""),
                      sa.Column("sample_rate_hz", sa.Float, nullable=False),
                      sa.Column("n_samples", sa.Integer, nullable=False, default=0),
                      sa.Column("metadata_json", sa.Text, nullable=False))
samples_table = sa.Table("damperlab_samples", _md,
                         sa.Column("run_id", sa.String(32), sa.ForeignKey("damperlab_runs.run_id"),
                                   primary_key=True),
                         sa.Column("seq", sa.Integer, primary_key=True),
                         sa.Column("n", sa.Integer, nullable=False),
                         sa.Column("t", sa.LargeBinary, nullable=False),
                         sa.Column("ram", sa.LargeBinary, nullable=False),
                         sa.Column("force", sa.LargeBinary, nullable=False),
                         sa.Column("command", sa.LargeBinary, nullable=False))
OWN_TABLES = {"damperlab_meta", "damperlab_runs", "damperlab_samples"}


def _sqlite_pragmas(dbapi_con, _record) -> None:
    """synchronous=NORMAL on each connection; with the WAL journal (set by :meth:`LabStore._open` once the
    file is known to be a damperlab store) every commit stays atomic and survives a killed process (only an
    OS crash or power cut may lose the last commits), without an fsync per streamed chunk."""
    cur = dbapi_con.cursor()
    try:
        cur.execute("PRAGMA synchronous=NORMAL")
    except Exception:          # a file that is not a database: the table inspection reports it   # noqa: BLE001
        pass
    finally:
        cur.close()


def damper_hash(params) -> str:
    """SHA-256 of the damper set's values (SI, sorted keys) and its shim stacks: which damper was tested.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    """
    def clean(v: Any) -> Any:
        if isinstance(v, float):
            return repr(v)
        if isinstance(v, Mapping):
            return {str(k): clean(x) for k, x in sorted(v.items())}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v if isinstance(v, (int, str, type(None))) else repr(v)
    doc = {"values": clean(params.to_dict()), "stacks": clean(dict(getattr(params, "stacks", {}) or {}))}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds")


def _blob(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a, dtype="<f8").tobytes()


def _unblob(b: bytes) -> np.ndarray:
    return np.frombuffer(b, dtype="<f8")


def _json_default(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    return repr(o)


def _clean_json(obj: Any) -> str:
    def fix(v: Any) -> Any:
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {str(k): fix(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [fix(x) for x in v]
        return v
    return json.dumps(fix(json.loads(json.dumps(obj, default=_json_default))), sort_keys=True)


class LabStore:
    """A damperlab lab store on an SQLAlchemy engine; see the module docstring.

    Parameters
    ----------
    store : str or Path
        An SQLite file, or an SQLAlchemy URL (``postgresql+psycopg://...``).
    create : bool
        Create a missing SQLite file (default: refuse it).
    """

    def __init__(self, store: str | Path, *, create: bool = False):
        text = str(store)
        self.label = text
        if "://" in text:
            url = text
        else:
            path = Path(text)
            if not path.exists():
                if not create:
                    raise DamperlabError(f"store {text}: no such file; `damperlab rig run --store {text}` creates one")
                if not path.parent.exists():
                    raise DamperlabError(f"store {text}: folder {path.parent} does not exist")
            elif path.is_dir():
                raise DamperlabError(f"store {text} is a folder, not a damperlab store")
            url = f"sqlite:///{path.resolve()}"
        try:
            self.engine = sa.create_engine(url, future=True)
        except ModuleNotFoundError as exc:       # the URL's driver, e.g. postgresql+psycopg:// without psycopg
            raise MissingExtraError(missing_message(exc.name or "psycopg", "lab", f"store {text}", exc)) from None
        except (sa_exc.ArgumentError, sa_exc.NoSuchModuleError, ValueError) as exc:
            raise DamperlabError(f"store {text}: not a valid SQLAlchemy URL or SQLite file ({exc})") from None
        if self.engine.dialect.name == "sqlite":
            sa.event.listen(self.engine, "connect", _sqlite_pragmas)
        try:
            self._open(create)
        except DamperlabError:
            self.engine.dispose()           # a refused store leaves no pooled connection open behind it
            raise

    def _open(self, create: bool) -> None:
        try:
            names = set(sa.inspect(self.engine).get_table_names())
        except sa_exc.DatabaseError as exc:
            raise DamperlabError(f"store {self.label} is not a damperlab store (not a readable database: "
                                 f"{str(exc.orig).splitlines()[0] if exc.orig else exc})") from None
        except sa_exc.SQLAlchemyError as exc:
            raise DamperlabError(f"store {self.label}: cannot connect ({str(exc).splitlines()[0]})") from None
        if not names:
            if not create:
                raise DamperlabError(f"store {self.label} is empty: not a damperlab store (a run creates one)")
            with self.engine.begin() as con:
                _md.create_all(con)
                con.execute(meta_table.insert(), [{"key": "format", "value": FORMAT},
                                                  {"key": "schema_version", "value": SCHEMA_VERSION},
                                                  {"key": "created_utc", "value": _now()}])
            self._wal()
            return
        if "damperlab_meta" not in names:
            shown = ", ".join(sorted(names)[:5])
            raise DamperlabError(f"store {self.label} is not a damperlab store: it holds tables ({shown}) but no "
                                 "damperlab_meta; give a new file or a damperlab store")
        with self.engine.connect() as con:
            rows = dict(con.execute(sa.select(meta_table.c.key, meta_table.c.value)).all())
        if rows.get("format") != FORMAT:
            raise DamperlabError(f"store {self.label} is not a damperlab store (damperlab_meta format is "
                                 f"{rows.get('format')!r}, not {FORMAT!r})")
        if rows.get("schema_version") != SCHEMA_VERSION:
            raise DamperlabError(f"store {self.label} has schema version {rows.get('schema_version')!r}; this "
                                 f"damperlab reads version {SCHEMA_VERSION}")
        missing = OWN_TABLES - names
        if missing:
            raise DamperlabError(f"store {self.label} is a damaged damperlab store: table(s) "
                                 f"{', '.join(sorted(missing))} missing")
        self._wal()

    def _wal(self) -> None:
        """SQLite: the write-ahead journal, persistent in the file (only ever set on a damperlab store)."""
        if self.engine.dialect.name == "sqlite":
            with self.engine.connect() as con:
                con.exec_driver_sql("PRAGMA journal_mode=WAL")

    def close(self) -> None:
        self.engine.dispose()

    def __enter__(self) -> LabStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ---- writing --------------------------------------------------------------------------------------------
    def begin_run(self, *, damper: str, damper_hash: str, n_c: int | None, trajectory: str, rig: str,
                  sample_rate_hz: float, operator_note: str = "", metadata: Mapping[str, Any] | None = None,
                  started_utc: str | None = None) -> str:
        """Record a run as ``in_progress`` (committed) before the ram moves; return its run id.

        Parameters
        ----------
        damper : str
            The damper set's name.
        damper_hash : str
            Its :func:`damper_hash` (which damper exactly).
        n_c : int or None
            The bleed-needle setting in clicks (None: not applicable).
        trajectory : str
            A description of the trajectory.
        rig : str
            The rig's name.
        sample_rate_hz : float
            Sampling rate [Hz].
        operator_note : str
            The operator's note.
        metadata : Mapping, optional
            Further metadata, stored as JSON.
        started_utc : str, optional
            Start time, ISO 8601 UTC (default: now).
        """
        run_id = "r" + uuid.uuid4().hex[:12]
        with self.engine.begin() as con:
            con.execute(runs_table.insert().values(
                run_id=run_id, status="in_progress", reason="", started_utc=started_utc or _now(), finished_utc=None,
                damper=damper, damper_hash=damper_hash, n_c=n_c, trajectory=trajectory, rig=rig,
                operator_note=operator_note, sample_rate_hz=float(sample_rate_hz), n_samples=0,
                metadata_json=_clean_json(dict(metadata or {}))))
        self._seq = {run_id: 0}
        return run_id

    def append(self, run_id: str, t: np.ndarray, ram: np.ndarray, force: np.ndarray, command: np.ndarray) -> None:
        """Commit one streamed chunk of samples.

        Parameters
        ----------
        run_id : str
            The run's id (from :meth:`begin_run`, or ``damperlab rig list``).
        t : numpy.ndarray
            Sample times [s].
        ram : numpy.ndarray
            Ram position [m].
        force : numpy.ndarray
            Load-cell force [N].
        command : numpy.ndarray
            Commanded ram position [m].
        """
        seq = getattr(self, "_seq", {}).get(run_id)
        if seq is None:
            raise DamperlabError(f"run {run_id} is not being written by this process")
        with self.engine.begin() as con:
            con.execute(samples_table.insert().values(run_id=run_id, seq=seq, n=int(np.size(t)), t=_blob(t),
                                                      ram=_blob(ram), force=_blob(force), command=_blob(command)))
        self._seq[run_id] = seq + 1

    def finish_run(self, run_id: str, status: str, reason: str = "",
                   metadata: Mapping[str, Any] | None = None) -> None:
        """Set the final status and metadata in one transaction.

        Parameters
        ----------
        run_id : str
            The run's id (from :meth:`begin_run`, or ``damperlab rig list``).
        status : str
            ``"complete"`` or ``"incomplete"``.
        reason : str
            Why an incomplete run stopped.
        metadata : Mapping, optional
            Metadata to add to the run's (JSON).
        """
        if status not in ("complete", "incomplete"):
            raise DamperlabError(f"run status {status!r} must be 'complete' or 'incomplete'")
        with self.engine.begin() as con:
            n = con.execute(sa.select(sa.func.coalesce(sa.func.sum(samples_table.c.n), 0))
                            .where(samples_table.c.run_id == run_id)).scalar_one()
            row = con.execute(sa.select(runs_table.c.metadata_json).where(runs_table.c.run_id == run_id)).first()
            if row is None:
                raise DamperlabError(f"run {run_id} is not in store {self.label}")
            meta = json.loads(row[0])
            meta.update(metadata or {})
            con.execute(runs_table.update().where(runs_table.c.run_id == run_id).values(
                status=status, reason=reason, finished_utc=_now(), n_samples=int(n), metadata_json=_clean_json(meta)))

    # ---- reading --------------------------------------------------------------------------------------------
    def list_runs(self) -> list[dict[str, Any]]:
        cols = [c for c in runs_table.c if c.name not in ("metadata_json", "id")]
        with self.engine.connect() as con:
            rows = con.execute(sa.select(*cols).order_by(runs_table.c.id)).mappings().all()
        return [{**dict(r), "complete": r["status"] == "complete"} for r in rows]

    def _row(self, run_id: str) -> dict[str, Any]:
        with self.engine.connect() as con:
            row = con.execute(sa.select(runs_table).where(runs_table.c.run_id == str(run_id))).mappings().first()
            if row is None:
                known = [r[0] for r in con.execute(sa.select(runs_table.c.run_id).order_by(runs_table.c.id)).all()]
                hint = (f"; its runs are {', '.join(known[-5:])}{' (last 5)' if len(known) > 5 else ''}" if known
                        else "; it holds no runs")
                raise DamperlabError(f"run id {run_id!r} does not exist in store {self.label}{hint}")
        return dict(row)

    def run(self, run_id: str) -> dict[str, Any]:
        """A run's row with its metadata decoded (no samples).

        Parameters
        ----------
        run_id : str
            The run's id (from :meth:`begin_run`, or ``damperlab rig list``).
        """
        row = self._row(run_id)
        row["metadata"] = json.loads(row.pop("metadata_json"))
        row["complete"] = row["status"] == "complete"
        return row

    def samples(self, run_id: str) -> dict[str, np.ndarray]:
        """The run's samples: arrays t, ram, force, command (s, m, N, m) in time order.

        Parameters
        ----------
        run_id : str
            The run's id (from :meth:`begin_run`, or ``damperlab rig list``).
        """
        self._row(run_id)
        with self.engine.connect() as con:
            rows = con.execute(sa.select(samples_table).where(samples_table.c.run_id == str(run_id))
                               .order_by(samples_table.c.seq)).mappings().all()
        out = {}
        for name in ("t", "ram", "force", "command"):
            out[name] = np.concatenate([_unblob(r[name]) for r in rows]) if rows else np.zeros(0)
        return out

    def measurement(self, run_id: str):
        """The run as a rig record (:class:`damperlab.measurements.Measurement`): t_s, x_m, F_N and its metadata.

        Parameters
        ----------
        run_id : str
            The run's id (from :meth:`begin_run`, or ``damperlab rig list``).
        """
        row = self.run(run_id)
        s = self.samples(run_id)
        md = row["metadata"]
        offset = float(md.get("dimensions", {}).get("offset_m", 0.0))
        if s["t"].size < 8:
            raise DamperlabError(f"run {run_id} in store {self.label} holds {s['t'].size} samples; a rig record "
                                 "needs at least 8 (the run stopped at once)")
        meta: dict[str, Any] = {
            "synthetic": md.get("rig", {}).get("rig") == "virtual",
            "generator": ("damperlab virtual rig (simulated ram, sensors and damper model), not a measurement"
                          if md.get("rig", {}).get("rig") == "virtual" else f"rig {row['rig']}"),
            "damper": row["damper"], "damper_hash": row["damper_hash"]}
        if row["n_c"] is not None:
            meta["n_c"] = int(row["n_c"])
        meta["excitation"] = row["trajectory"]
        if md.get("freq_hz"):
            meta["freq_hz"] = md["freq_hz"]
        meta.update({"sample_rate_hz": row["sample_rate_hz"], "run_id": row["run_id"], "run_status": row["status"],
                     "run_reason": row["reason"] or "none", "started_utc": row["started_utc"],
                     "finished_utc": row["finished_utc"] or "never (the run did not finish)",
                     "rig": row["rig"], "operator_note": row["operator_note"] or "none",
                     "lab_store": self.label if "://" not in self.label else self.engine.url.render_as_string(),
                     "x_from": f"LVDT ram position less the installation offset {offset * 1e3:.3f} mm",
                     "settings": json.dumps(md.get("settings", {}), sort_keys=True),
                     "dimensions": json.dumps(md.get("dimensions", {}), sort_keys=True)})
        if row["status"] != "complete":
            meta["warnings"] = f"run {row['run_id']} is {row['status']}: {row['reason'] or 'it did not finish'}"
        return Measurement(s["t"], s["ram"] - offset, s["force"], meta)

    def export(self, run_id: str, out: str | Path) -> Path:
        """Write the run as a rig CSV with its metadata (``damperlab process`` reads it).

        Parameters
        ----------
        run_id : str
            The run's id (from :meth:`begin_run`, or ``damperlab rig list``).
        out : str or Path
            The CSV file to write.
        """
        return self.measurement(run_id).to_csv(out)


__all__ = ["LabStore", "damper_hash", "FORMAT", "SCHEMA_VERSION"]
