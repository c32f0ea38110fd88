"""The rig pages' server side: one rig, one procedure, one lab store, shared by every browser tab.

Everything goes through :mod:`damperlab.rig`: the buttons call the :class:`~damperlab.rig.Procedure`
steps, whether a button is enabled and why not comes from :meth:`Procedure.refusal`, the trajectory check
is :meth:`Procedure.set_trajectory` (:func:`~damperlab.rig.check_trajectory`), runs are written with
:class:`~damperlab.rig.session.Recorder`. No state machine lives here; this module only runs the steps
that move the ram in a worker thread (so stop and emergency stop stay clickable) and keeps the streamed
samples for the live panel.
"""
from __future__ import annotations

import collections
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..excitation import Excitation
from ..rig import Chunk, DamperDimensions, LabStore, Procedure, VirtualRig
from ..rig.dimensions import sine, triangle
from ..rig.procedure import MOTION_STATES
from ..rig.session import Recorder

#: the buttons of panels 5-7, in the order of Section 3.3, with their labels
STEPS: tuple[tuple[str, str], ...] = (
    ("initialise", "Initialize test rig"),
    ("aggregate_on", "Aggregate on"),
    ("bypass_on", "Bypass valve on"),
    ("answer_install_yes", "Install damper: yes"),
    ("answer_install_no", "Install damper: no"),
    ("bypass_off", "Bypass valve off"),
    ("aggregate_off", "Aggregate off"),
    ("mount", "Damper fixed in both clamps"),
    ("installed_done", "Installation done"),
    ("start", "Start trajectory"),
    ("stop", "Stop Test"),
    ("save", "Save data"),
    ("reset_emergency_stop", "Release emergency stop"),
)
LIVE_SECONDS = 4.0            # s of samples the live panel keeps
LIVE_POINTS = 800             # points drawn per signal


class RigController:
    """A :class:`VirtualRig` (or any Rig) with its :class:`Procedure` and the lab store."""

    def __init__(self, store: LabStore, params: Any, *, rig: Any = None, realtime: bool = True):
        self.store = store
        self.params = params
        self.rig = rig if rig is not None else VirtualRig(params, realtime=realtime)
        self.proc = Procedure(self.rig, params)
        self.message = "the rig is disconnected: connect to the target (panel 1)"
        self.message_kind = "info"
        self.busy: str | None = None            # the action running in the worker thread
        self.lock = threading.RLock()
        self.live: collections.deque = collections.deque()
        self.live_t0 = 0.0
        self.run_samples = 0
        self.last_run_id: str | None = None
        self.note = ""
        self.left = self.right = False
        self.clamp_step = -1e-3
        self.preview: Any = None

    # ---- what the page shows ---------------------------------------------------------------------------
    def refusal(self, step: str) -> str | None:
        """Why the button *step* is disabled now (None: enabled); from the procedure, plus 'busy'."""
        if self.busy is not None and step not in ("stop",):
            return f"the rig is busy: {self.busy}"
        action = "answer_install" if step.startswith("answer_install") else step
        why = self.proc.refusal(action)
        if why is None and step == "answer_install_no" and not self.proc.installed:
            why = "no damper is installed for these dimensions; answer yes"
        return why

    def snapshot(self) -> dict[str, Any]:
        st = self.rig.status()
        return {"state": self.proc.state, "prompt": self.proc.prompt, "message": self.message,
                "kind": self.message_kind, "busy": self.busy, "status": st.to_dict(),
                "dims": self.proc.dims.to_dict() if self.proc.dims else None, "installed": self.proc.installed,
                "mounted": self.proc.mounted, "clamp_lowering_mm": self.proc.clamp_lowering * 1e3,
                "moving": self.proc.state in MOTION_STATES or self.busy is not None}

    def live_series(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t [s], position [mm], force [N]) of the last LIVE_SECONDS, thinned to LIVE_POINTS."""
        with self.lock:
            items = list(self.live)
        if not items:
            return np.zeros(0), np.zeros(0), np.zeros(0)
        t = np.concatenate([c[0] for c in items])
        r = np.concatenate([c[1] for c in items])
        F = np.concatenate([c[2] for c in items])
        keep = t >= t[-1] - LIVE_SECONDS
        t, r, F = t[keep], r[keep], F[keep]
        step = max(1, t.size // LIVE_POINTS)
        return t[::step], r[::step] * 1e3, F[::step]

    def _say(self, text: str, kind: str = "info") -> None:
        self.message, self.message_kind = text, kind

    # ---- actions -------------------------------------------------------------------------------------------
    def act(self, fn: Callable[[], Any], done: str = "") -> str | None:
        """Run one procedure step now; its refusal becomes the last message. Returns the refusal or None."""
        try:
            said = fn()
        except DamperlabError as exc:
            self._say(str(exc), "refused")
            return str(exc)
        if isinstance(said, tuple):                 # (message, kind) from the step itself
            self._say(*said)
        else:
            last = self.proc.log[-1]["action"] if self.proc.log else ""
            self._say(done or f"{last}: {self.proc.prompt}")
        return None

    def in_background(self, what: str, fn: Callable[[], Any]) -> str | None:
        """A step that moves the ram: in the worker thread, so that stop and emergency stop stay live."""
        if self.busy is not None:
            msg = f"{what}: refused, the rig is busy ({self.busy})"
            self._say(msg, "refused")
            return msg

        def work() -> None:
            try:
                self.act(fn)
            finally:
                self.busy = None
        self.busy = what
        threading.Thread(target=work, name=f"damperlab-rig-{what}", daemon=True).start()
        return None

    def connect(self) -> str | None:
        return self.act(self.proc.connect, "connected to the virtual target")

    def disconnect(self) -> str | None:
        return self.act(self.proc.disconnect, "disconnected")

    def set_dimensions(self, length_max_mm: float, length_min_mm: float, margin_mm: float) -> str | None:
        try:
            dims = DamperDimensions(float(length_max_mm) * 1e-3, float(length_min_mm) * 1e-3,
                                    float(margin_mm) * 1e-3)
        except (DamperlabError, TypeError, ValueError) as exc:
            self._say(f"set_dimensions: {exc}", "refused")
            return str(exc)
        return self.act(lambda: self.proc.set_dimensions(dims))

    def step(self, step: str) -> str | None:
        """A button of panels 5-7."""
        p = self.proc
        simple: dict[str, Callable[[], Any]] = {
            "initialise": p.initialise, "aggregate_on": p.aggregate_on, "bypass_off": p.bypass_off,
            "aggregate_off": p.aggregate_off, "mount": p.mount, "installed_done": p.installed_done,
            "reset_emergency_stop": p.reset_emergency_stop}
        if step in simple:
            return self.act(simple[step])
        if step == "bypass_on":                       # the ram homes or moves to the start position
            return self.in_background("moving the ram", p.bypass_on)
        if step == "answer_install_yes":
            return self.act(lambda: p.answer_install(True))
        if step == "answer_install_no":
            return self.in_background("moving the ram", lambda: p.answer_install(False))
        if step == "start":
            return self.start()
        if step == "stop":
            return self.act(p.stop, "test stopped: switch off the bypass valve, then the aggregate")
        if step == "save":
            return self.save()
        raise DamperlabError(f"unknown rig step {step!r}")

    def press(self, hand: str, down: bool) -> str | None:
        """One of the two-hand controls pressed or released; the clamp moves only while both are held."""
        if hand == "left":
            self.left = down
        else:
            self.right = down
        if not down:
            return None
        return self.act(lambda: self.proc.two_hand(self.left, self.right, self.clamp_step))

    def set_trajectory(self, kind: str, amplitude_mm: float, freq_hz: float, cycles: float):
        """Panel 4: the trajectory, checked against every limit before anything moves; the preview or None."""
        dims = self.proc.dims
        try:
            if dims is None:
                raise DamperlabError("enter the damper dimensions first (panel 2)")
            a, f, n = float(amplitude_mm) * 1e-3, float(freq_hz), float(cycles)
            if not (np.isfinite(a) and a > 0 and np.isfinite(f) and f > 0 and np.isfinite(n) and n > 0):
                raise DamperlabError(f"amplitude {amplitude_mm} mm, frequency {freq_hz} Hz and cycles {cycles} must "
                                     "be numbers > 0")
            exc: Excitation
            if kind == "sine":
                exc = sine(f, a, n, dims)
            elif kind == "triangle":               # a triangle at the sine's peak velocity 2 pi f A
                exc = triangle(2 * np.pi * f * a, a, n, dims)
            else:
                raise DamperlabError(f"motion type {kind!r} is unknown; choose sine or triangle")
        except DamperlabError as exc_:
            self._say(f"set_trajectory: {exc_}", "refused")
            self.preview = None
            return None
        try:
            self.preview = self.proc.set_trajectory(exc, predict_force=self.params is not None)
        except DamperlabError as exc_:
            self._say(str(exc_), "refused")
            self.preview = None
            return None
        self._say(f"trajectory within every limit: {exc.describe()}; select Start trajectory")
        return self.preview

    def start(self) -> str | None:
        why = self.proc.refusal("start")
        if why is not None:
            self._say(f"start: {why}", "refused")
            return why
        with self.lock:
            self.live.clear()
        self.run_samples = 0

        def on_chunk(ch) -> None:
            with self.lock:
                self.live.append((ch.t.copy(), ch.ram.copy(), ch.force.copy()))
                while len(self.live) > 64:
                    self.live.popleft()
            self.run_samples += int(ch.t.size)

        def run() -> tuple[str, str]:
            data = self.proc.start(on_chunk)
            done = f"run {data.status}" + (f": {data.reason}" if data.reason else "") + f"; {self.proc.prompt}"
            return done, ("info" if data.status == "complete" else "refused")
        return self.in_background("running the trajectory", run)

    def stop_now(self) -> str | None:
        return self.act(self.proc.stop, "test stopped: switch off the bypass valve, then the aggregate")

    def emergency_stop(self) -> None:
        """Always allowed: the aggregate goes off at once (also while a run streams)."""
        self.proc.emergency_stop()
        self._say("EMERGENCY STOP: the aggregate is off and the ram is held; release the button to continue",
                  "refused")

    def save(self) -> str | None:
        data = self.proc.data
        why = self.proc.refusal("save")
        if why is not None or data is None:
            self._say(f"save: {why}", "refused")
            return why
        rec = Recorder(self.store, self.params, self.rig, data.excitation, data.dims, self.note)
        rec.chunk(Chunk(data.t, data.ram, data.force, data.command))
        try:
            self.last_run_id = rec.save(self.proc)
        except DamperlabError as exc:
            self._say(str(exc), "refused")
            return str(exc)
        self._say(f"run {self.last_run_id} saved to the lab store ({data.t.size} samples, {data.status})")
        return None

    def wait_idle(self, timeout: float = 60.0) -> None:
        """Wait until the worker thread is done (tests and shutdown)."""
        t0 = time.monotonic()
        while self.busy is not None and time.monotonic() - t0 < timeout:
            time.sleep(0.05)


__all__ = ["RigController", "STEPS"]
