"""Long work of the workbench in a background thread: progress, cancel, result or error.

A page starts a :class:`Job` and polls it with a timer; the event loop never waits for the work, so the
page stays responsive. Cancelling sets an event that the work's progress callback checks
(:meth:`Job.checkpoint`): the work stops at its next checkpoint with :class:`Cancelled`. Work without progress
hooks runs in a child process (:func:`run_in_process`), which a cancel terminates.
"""
from __future__ import annotations

import multiprocessing as mp
import queue
import threading
import time
import traceback
from collections.abc import Callable
from typing import Any

from ..errors import DamperlabError


class Cancelled(Exception):
    """The operator cancelled the job."""


class Job:
    """One piece of long work; ``fn(job)`` runs in a thread and reports through :meth:`progress`."""

    def __init__(self, name: str, fn: Callable[[Job], Any]):
        self.name = name
        self.fn = fn
        self.fraction = 0.0
        self.text = "starting"
        self.result: Any = None
        self.error: str | None = None
        self.state = "running"            # running | done | failed | cancelled
        self.started = time.monotonic()
        self.finished: float | None = None
        self._cancel = threading.Event()
        self.thread = threading.Thread(target=self._run, name=f"damperlab-gui-{name}", daemon=True)
        self.thread.start()

    def _run(self) -> None:
        try:
            self.result = self.fn(self)
            self.state = "done"
            self.fraction, self.text = 1.0, "done"
        except Cancelled:
            self.state, self.text = "cancelled", "cancelled"
        except DamperlabError as exc:
            self.state, self.error, self.text = "failed", str(exc), str(exc)
        except Exception as exc:  # noqa: BLE001 - shown to the operator, not a traceback in the browser
            self.state, self.error = "failed", f"{type(exc).__name__}: {exc}"
            self.text = self.error
            traceback.print_exc()
        finally:
            self.finished = time.monotonic()

    def progress(self, fraction: float, text: str = "") -> None:
        """Report progress (0..1) and stop here if cancelled."""
        self.checkpoint()
        self.fraction = max(0.0, min(1.0, float(fraction)))
        if text:
            self.text = text

    def checkpoint(self) -> None:
        if self._cancel.is_set():
            raise Cancelled()

    def cancel(self) -> None:
        self._cancel.set()

    @property
    def running(self) -> bool:
        return self.state == "running"

    @property
    def elapsed(self) -> float:
        return (self.finished or time.monotonic()) - self.started


class TqdmLike:
    """The ``update(n)`` / ``set_description(text)`` progress object that damperlab.fit expects, on a Job."""

    def __init__(self, job: Job, total: int):
        self.job, self.total, self.n = job, max(int(total), 1), 0

    def update(self, n: int = 1) -> None:
        self.n += n
        self.job.progress(self.n / self.total)

    def set_description(self, text: str) -> None:
        self.job.checkpoint()
        self.job.text = text

    def close(self) -> None:
        pass


def _child_main(q, fn, args) -> None:
    try:
        q.put(("ok", fn(*args)))
    except DamperlabError as exc:
        q.put(("error", str(exc)))
    except Exception as exc:  # noqa: BLE001 - reported on the page
        q.put(("error", f"{type(exc).__name__}: {exc}"))


def run_in_process(job: Job, fn: Callable[..., Any], *args: Any) -> Any:
    """Run *fn(*args)* in a child process (work without progress hooks): cancel terminates the child."""
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    proc = ctx.Process(target=_child_main, args=(q, fn, args), daemon=True)
    proc.start()
    t0 = time.monotonic()
    try:
        while True:
            try:
                kind, value = q.get(timeout=0.3)
                break
            except queue.Empty:
                if job._cancel.is_set():
                    proc.terminate()
                    job.checkpoint()
                if not proc.is_alive() and q.empty():
                    raise DamperlabError(f"the worker process ended without a result (exit code {proc.exitcode})") \
                        from None
                job.text = f"searching ({time.monotonic() - t0:.0f} s)"
    finally:
        proc.join(timeout=5)
    if kind == "error":
        raise DamperlabError(value)
    return value


__all__ = ["Job", "Cancelled", "TqdmLike", "run_in_process"]
