"""Runs through the procedure into the lab store: one trajectory, or a whole programme (the API under
``damperlab rig run`` and ``damperlab rig programme`` and the demo's rig section)."""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..errors import DamperlabError
from ..excitation import Excitation
from .dimensions import DamperDimensions
from .limits import check_trajectory
from .procedure import Procedure, finish, prepare
from .programme import ProgrammeRun
from .store import LabStore, damper_hash


def settings_of(params) -> dict[str, Any]:
    """The settings a run records: n_c [clicks] and the ``--set`` overrides of *params* (SI).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    """
    over = {k: getattr(params, k) for k, src in params.sources.items() if src == "override (--set)"}
    return {"n_c": getattr(params, "n_c", None), "overrides": over}


class Recorder:
    """Streams a run into the store as it happens (see damperlab.rig.store on atomicity).

    Parameters
    ----------
    store : damperlab.rig.store.LabStore
        The lab store the run goes into.
    params : DamperParams
        The damper on the rig.
    rig : Rig
        The rig.
    exc : damperlab.excitation.Excitation
        The trajectory.
    dims : DamperDimensions
        The installed damper's dimensions.
    note : str
        The operator's note.
    """

    def __init__(self, store, params, rig, exc, dims, note: str):
        self.store = store
        period = getattr(exc, "period", None)
        desc = rig.describe()
        self.meta = {"damper": {"name": params.name, "values": params.to_dict(), "sources": dict(params.sources)},
                     "settings": settings_of(params), "trajectory": {"describe": exc.describe(),
                                                                   "repr": repr(exc), "duration_s": exc.duration},
                     "dimensions": dims.to_dict(), "rig": desc, "freq_hz": (1.0 / period) if period else None}
        self.run_id = store.begin_run(damper=params.name, damper_hash=damper_hash(params),
                                      n_c=None if getattr(params, "n_c", None) is None else int(params.n_c),
                                      trajectory=exc.describe(), rig=str(desc.get("rig", "rig")),
                                      sample_rate_hz=float(getattr(rig, "fs", desc.get("sample_rate_hz", 0.0))),
                                      operator_note=note, metadata=self.meta)

    def chunk(self, ch) -> None:
        """Append one streamed chunk (t [s], ram [m], force [N], command [m]) to the run in the store.

        Parameters
        ----------
        ch : Chunk
            A chunk of samples from the rig.
        """
        self.store.append(self.run_id, ch.t, ch.ram, ch.force, ch.command)

    def save(self, proc):
        """Finish the run in the store with the procedure's status, log and times; returns what the procedure's save returns.

        Parameters
        ----------
        proc : Procedure
            The test procedure that ran.
        """
        def writer(data):
            self.store.finish_run(self.run_id, data.status, data.reason,
                                  {"procedure_log": proc.log, "dimensions": data.dims.to_dict(),
                                   "started_utc": data.started_utc, "finished_utc": data.finished_utc})
            return self.run_id
        return proc.save(writer)


def record_run(proc: Procedure, rig, store: LabStore, params, dims: DamperDimensions, exc: Excitation, note: str, *,
               install: bool, progress: Callable[[float], None] | None = None) -> dict[str, Any]:
    """One run through the procedure, recorded; the trajectory was checked before (the ram has not moved).

    Parameters
    ----------
    proc : Procedure
        The procedure over *rig*.
    rig : Rig
        The rig.
    store : LabStore
        Where the run is recorded (``in_progress`` before the ram moves, then its chunks, then its status).
    params : DamperParams
        The damper on the rig (its name, hash and n_c go into the record).
    dims : DamperDimensions
        The damper's lengths, margin and preload (panel 2 of Fig. 3.4).
    exc : Excitation
        The trajectory (compression x in m), already checked.
    note : str
        The operator's note.
    install : bool
        Install the damper first (steps 6.1-6.5).
    progress : callable, optional
        Called with the fraction of the run done, 0..1.
    """
    prepare(proc, dims, install=install)
    proc.set_trajectory(exc, predict_force=False)
    rec = Recorder(store, params, rig, exc, dims, note)

    def on_chunk(ch):
        rec.chunk(ch)
        if progress is not None:
            progress(float(ch.t.size) / getattr(rig, "fs", 1.0))
    data = proc.start(on_chunk)
    finish(proc)
    rec.save(proc)
    return {"run_id": rec.run_id, "status": data.status, "reason": data.reason, "samples": int(data.t.size),
            "trajectory": exc.describe(), "n_c": None if getattr(params, "n_c", None) is None else int(params.n_c)}


def check_programme(runs: list[ProgrammeRun], params_for: Callable[[int | None], Any], dims: DamperDimensions,
                    rig, label: str) -> list[tuple[Any, ProgrammeRun]]:
    """Check every run of a programme before the ram moves at all; return (damper, run) pairs.

    Parameters
    ----------
    runs : list of ProgrammeRun
        The programme's runs (:meth:`Programme.runs`).
    params_for : callable
        The damper for a needle setting n_c (None: as stored).
    dims : DamperDimensions
        The damper's lengths, margin and preload (panel 2 of Fig. 3.4).
    rig : Rig
        The rig (its limits and sampling rate).
    label : str
        The programme's name, for messages.
    """
    limits, fs = getattr(rig, "limits", None), getattr(rig, "fs", 2000.0)
    plan = []
    for k, run in enumerate(runs, start=1):
        p = params_for(run.n_c)
        try:
            check_trajectory(run.excitation, dims, limits, params=p, fs=fs)
        except DamperlabError as exc:
            raise DamperlabError(f"{label}: run {k} of {len(runs)} (n_c {run.n_c}): {exc}") from None
        plan.append((p, run))
    return plan


def run_programme(plan: list[tuple[Any, ProgrammeRun]], rig, store: LabStore, dims: DamperDimensions, note: str, *,
                  progress: Callable[[float], None] | None = None,
                  after_run: Callable[[int, dict[str, Any]], None] | None = None) -> list[dict[str, Any]]:
    """Run a checked programme: the damper is re-installed (step 6.1, the needle adjusted) when n_c changes;
    a run that ends incomplete stops the programme. Returns one summary per run done.

    Parameters
    ----------
    plan : list of (DamperParams, ProgrammeRun)
        The checked runs (:func:`check_programme`).
    rig : Rig
        The rig.
    store : LabStore
        Where the runs are recorded.
    dims : DamperDimensions
        The damper's lengths, margin and preload (panel 2 of Fig. 3.4).
    note : str
        The operator's note, on every run.
    progress : callable, optional
        Called with the fraction of the programme done, 0..1.
    after_run : callable, optional
        Called with the run's number and its record after each run.
    """
    results: list[dict[str, Any]] = []
    proc = Procedure(rig, plan[0][0] if plan else None)
    last_nc: object = object()
    for k, (p, run) in enumerate(plan, start=1):
        proc.params = p
        if getattr(rig, "damper", None) is not None:
            rig.damper = p                        # the virtual specimen with its needle at n_c
        res = record_run(proc, rig, store, p, dims, run.excitation, note, install=run.n_c != last_nc,
                         progress=progress)
        last_nc = run.n_c
        res["speed_mps"] = run.speed
        results.append(res)
        if after_run is not None:
            after_run(k, res)
        if res["status"] != "complete":
            break
    return results


__all__ = ["Recorder", "record_run", "check_programme", "run_programme", "settings_of"]
