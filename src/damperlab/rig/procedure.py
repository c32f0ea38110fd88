"""The operating and safety procedure of Section 3.3 as a state machine.

Steps (Section 3.3; the numbers of the thesis' list):

====================  =====================================================  ======================
state                 what the host shows / waits for                        next (operator action)
====================  =====================================================  ======================
disconnected          target PC settings (3)                                 connect
connected             damper dimensions L_max, L_min (4)                     set_dimensions
dimensions_set        "Initialize test rig" (5)                              initialise
aggregate_prompt      "start the hydraulic aggregate" (5)                    aggregate_on
bypass_prompt         "switch on the bypass valve" (5)                       bypass_on -> homing
homing                the ram moves to its lowest position (6)               (automatic)
at_lowest             "install a shock absorber?" (6)                        answer_install(yes/no)
install_bypass_off    "switch off the bypass valve" (6.2)                    bypass_off
install_aggregate_off "switch off the aggregate" (6.2)                       aggregate_off
installing            mount, two-hand control to align and preload (6.3-6.4)  two_hand, mount, installed
restart_aggregate     "start the aggregate" (6.5)                            aggregate_on
restart_bypass        "switch on the bypass valve" (6.5)                     bypass_on -> to start
moving_to_start       the ram moves to the start position, mid-stroke (7)    (automatic)
ready                 trajectory type, amplitude, frequency (7)              set_trajectory, start
running               the trajectory runs, samples stream (7)                stop / e-stop / end
run_done              the ram holds at the end of the trajectory             stop
stop_bypass_off       "switch off the bypass valve" (8)                      bypass_off
stop_aggregate_off    "switch off the aggregate" (8)                         aggregate_off
stopped               the test is stopped; "Save data" (9)                   save, initialise
====================  =====================================================  ======================

``emergency_stop`` is accepted in every state: the aggregate goes off at once and the state becomes
``emergency_stop`` until ``reset_emergency_stop`` (then ``dimensions_set``: initialise again).
``disconnect`` (or a lost connection) from any state gives ``disconnected``; a run in progress stops
the ram and is kept, marked incomplete.

The ram moves only in ``homing``, ``moving_to_start`` and ``running`` (:data:`MOTION_STATES`); every
other action that would move it is refused with one line and the state does not change. Every
transition, and every refused action, is logged with its UTC time.
"""
from __future__ import annotations

import dataclasses
import datetime as _dt
from collections.abc import Callable
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..excitation import Excitation
from .dimensions import DamperDimensions
from .interface import Chunk, EmergencyStop, LimitError, Rig, RigDisconnected, RigError
from .limits import Preview, check_trajectory

MOTION_STATES = frozenset({"homing", "moving_to_start", "running"})
STATES = ("disconnected", "connected", "dimensions_set", "aggregate_prompt", "bypass_prompt", "homing",
          "at_lowest", "install_bypass_off", "install_aggregate_off", "installing", "restart_aggregate",
          "restart_bypass", "moving_to_start", "ready", "running", "run_done", "stop_bypass_off",
          "stop_aggregate_off", "stopped", "emergency_stop")
PROMPTS = {
    "disconnected": "enter the target PC settings and connect",
    "connected": "enter the damper's maximum and minimum length and accept with Set",
    "dimensions_set": "select Initialize test rig",
    "aggregate_prompt": "start the hydraulic aggregate",
    "bypass_prompt": "switch on the bypass valve",
    "at_lowest": "should a shock absorber be installed (or its settings changed)? yes / no",
    "install_bypass_off": "switch off the bypass valve (first), then the aggregate",
    "install_aggregate_off": "switch off the hydraulic aggregate",
    "installing": "mount the damper; align and preload it 3 mm with the two-hand control; then confirm",
    "restart_aggregate": "start the hydraulic aggregate",
    "restart_bypass": "switch on the bypass valve",
    "ready": "specify the trajectory and select Start trajectory",
    "run_done": "the trajectory has ended; select Stop Test",
    "stop_bypass_off": "switch off the bypass valve",
    "stop_aggregate_off": "switch off the hydraulic aggregate",
    "stopped": "save the data, or Initialize test rig to run again",
    "emergency_stop": "emergency stop: the aggregate is off; release the button to continue",
}
#: the states in which each operator action is allowed (the one table :meth:`Procedure._require` and
#: :meth:`Procedure.refusal` read; save and emergency_stop have their own rules in their methods)
ACTION_STATES: dict[str, tuple[str, ...]] = {
    "connect": ("disconnected",),
    "set_dimensions": ("connected", "dimensions_set", "stopped"),
    "initialise": ("dimensions_set", "stopped"),
    "aggregate_on": ("aggregate_prompt", "restart_aggregate"),
    "bypass_on": ("bypass_prompt", "restart_bypass"),
    "answer_install": ("at_lowest",),
    "bypass_off": ("install_bypass_off", "stop_bypass_off"),
    "aggregate_off": ("install_aggregate_off", "stop_aggregate_off"),
    "two_hand": ("installing",),
    "mount": ("installing",),
    "installed_done": ("installing",),
    "set_trajectory": ("ready",),
    "start": ("ready",),
    "stop": ("ready", "run_done", "running"),
    "reset_emergency_stop": ("emergency_stop",),
}
#: where a run may be saved (step 9, or after an emergency stop or a lost connection)
SAVE_STATES = ("stopped", "emergency_stop", "disconnected", "dimensions_set", "connected")
#: preload accepted at installation (step 6.4: about 3 mm)
PRELOAD_RANGE = (0.5e-3, 10e-3)
TWO_HAND_STEP = 20e-3         # m, the most one press of the two-hand control moves the upper clamp


class ProcedureError(DamperlabError):
    """An operator action the current state does not allow; nothing moved."""


@dataclasses.dataclass
class RunData:
    """The samples and circumstances of one run, as the lab store keeps them.

    Parameters
    ----------
    excitation : Excitation
        The trajectory that ran (damper compression x in m).
    dims : DamperDimensions
        The damper's dimensions; ``dims.offset`` turns ram positions into x.
    t : numpy.ndarray
        Sample times [s].
    ram : numpy.ndarray
        Ram position from the LVDT [m].
    force : numpy.ndarray
        Load-cell force [N] (negative in compression, (4.5)).
    command : numpy.ndarray
        Commanded ram position [m].
    status : str
        ``"complete"`` or ``"incomplete"``.
    reason : str
        Why an incomplete run stopped (empty when complete).
    started_utc : str
        Start time, ISO 8601 UTC.
    finished_utc : str
        End time, ISO 8601 UTC.
    """
    excitation: Excitation
    dims: DamperDimensions
    t: np.ndarray
    ram: np.ndarray
    force: np.ndarray
    command: np.ndarray
    status: str                  # complete | incomplete
    reason: str
    started_utc: str
    finished_utc: str

    @property
    def x(self) -> np.ndarray:
        """Damper compression from the LVDT: x = r - offset."""
        return self.ram - self.dims.offset


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds")


class Procedure:
    """The state machine of Section 3.3 over a :class:`~damperlab.rig.interface.Rig`.

    Parameters
    ----------
    rig : Rig
        The rig the procedure drives.
    params : DamperParams, optional
        The damper on the rig: its stroke is checked against the dimensions, its model predicts the force.
    clock : callable
        Returns the time as an ISO 8601 UTC string (for the run records; replaceable in tests).
    """

    def __init__(self, rig: Rig, params=None, *, clock: Callable[[], str] = _now):
        self.rig = rig
        self.params = params
        self.clock = clock
        self.state = "disconnected"
        self.log: list[dict[str, Any]] = []
        self.dims: DamperDimensions | None = None
        self.installed = False
        self.mounted = False
        self.clamp_lowering = 0.0
        self.preview: Preview | None = None
        self.data: RunData | None = None
        self.saved = False

    # ---- bookkeeping ---------------------------------------------------------------------------------------
    @property
    def prompt(self) -> str:
        return PROMPTS.get(self.state, "")

    def _go(self, new: str, action: str, note: str = "") -> None:
        self.log.append({"time_utc": self.clock(), "action": action, "from": self.state, "to": new,
                         **({"note": note} if note else {})})
        self.state = new

    def _refuse(self, action: str, why: str) -> ProcedureError:
        self.log.append({"time_utc": self.clock(), "action": action, "from": self.state, "to": self.state,
                         "refused": why})
        return ProcedureError(f"{action}: {why}")

    def _why_not(self, action: str) -> str | None:
        """Why *action* is not allowed now (None: allowed); the state check of every step, and the
        step's own preconditions that need no rig."""
        if action == "save":
            if self.state in MOTION_STATES:
                return "the ram is moving"
            if self.data is None or self.saved:
                return "there is no unsaved run"
            if self.state not in SAVE_STATES:
                return f"not allowed in state {self.state!r}; stop the test first"
            return None
        if action == "emergency_stop":
            return None
        states = ACTION_STATES[action]
        if self.state not in states:
            return (f"not allowed in state {self.state!r} (needs {' or '.join(states)}); "
                    f"the host asks: {self.prompt or 'nothing'}")
        if action == "start" and self.preview is None:
            return "no trajectory is set; specify one first (panel 4)"
        if action == "installed_done" and not self.mounted:
            return "the damper is not mounted in both clamps"
        return None

    def refusal(self, action: str) -> str | None:
        """What the host would answer to *action* now: None when it is allowed, else the reason (a front
        end disables its button and shows this; nothing is logged, nothing moves).

        Parameters
        ----------
        action : str
            A procedure step: a key of :data:`ACTION_STATES`, ``"save"`` or ``"emergency_stop"``.
        """
        if action not in ACTION_STATES and action not in ("save", "emergency_stop"):
            raise DamperlabError(f"unknown procedure action {action!r}; known: "
                                 f"{', '.join([*ACTION_STATES, 'save', 'emergency_stop'])}")
        return self._why_not(action)

    def _require(self, action: str, *states: str) -> None:
        assert not states or states == ACTION_STATES[action], action      # the table is the one source
        if self.state not in ACTION_STATES[action]:
            raise self._refuse(action, self._why_not(action) or "")

    def _rig_call(self, action: str, fn: Callable[[], Any]) -> Any:
        try:
            return fn()
        except RigDisconnected as exc:
            self._go("disconnected", action, str(exc))
            raise
        except EmergencyStop as exc:
            self._go("emergency_stop", action, str(exc))
            raise
        except RigError as exc:
            raise self._refuse(action, str(exc)) from None

    def _motion(self, action: str, fn: Callable[[], Any]) -> None:
        """A motion of a motion state; refused by the rig, the test goes to its stop sequence (step 8)."""
        try:
            self._rig_call(action, fn)
        except ProcedureError as exc:
            self._go("stop_bypass_off", action, f"motion refused: {exc}")
            raise

    # ---- the steps ---------------------------------------------------------------------------------------------
    def connect(self) -> None:
        self._require("connect", "disconnected")
        self._rig_call("connect", self.rig.connect)
        self._go("connected", "connect")

    def disconnect(self) -> None:
        self.rig.disconnect()
        self._go("disconnected", "disconnect")

    def set_dimensions(self, dims: DamperDimensions) -> None:
        """Step 3: enter the damper's dimensions (panel 2); the permitted ram range follows from them.

        Parameters
        ----------
        dims : DamperDimensions
            The damper's lengths, margin and preload (panel 2 of Fig. 3.4).
        """
        self._require("set_dimensions", "connected", "dimensions_set", "stopped")
        if self.params is not None and dims.x_range[1] > self.params.x_max + 1e-12:
            raise self._refuse("set_dimensions", f"the permitted stroke {dims.x_range[1] * 1e3:g} mm exceeds the "
                                                 f"stroke {self.params.x_max * 1e3:g} mm of the damper model "
                                                 f"{self.params.name}")
        lo, hi = dims.ram_range
        self._rig_call("set_dimensions", lambda: self.rig.set_limits(lo, hi))
        if self.dims is None or dims != self.dims:
            self.installed = False          # other dimensions: another damper, install it
        self.dims = dims
        self._go("dimensions_set", "set_dimensions", f"S = {dims.stroke * 1e3:g} mm, ram {lo * 1e3:.1f}.."
                                                     f"{hi * 1e3:.1f} mm")

    def initialise(self) -> None:
        self._require("initialise", "dimensions_set", "stopped")
        self.preview = None
        self._go("aggregate_prompt", "initialise")

    def aggregate_on(self) -> None:
        self._require("aggregate_on", "aggregate_prompt", "restart_aggregate")
        self._rig_call("aggregate_on", lambda: self.rig.switch_aggregate(True))
        self._go("bypass_prompt" if self.state == "aggregate_prompt" else "restart_bypass", "aggregate_on")

    def bypass_on(self) -> None:
        self._require("bypass_on", "bypass_prompt", "restart_bypass")
        homing = self.state == "bypass_prompt"
        self._rig_call("bypass_on", lambda: self.rig.switch_bypass(True))
        assert self.dims is not None
        if homing:
            self._go("homing", "bypass_on")
            self._motion("homing", lambda: self.rig.move_to(self.dims.install_position))  # type: ignore[union-attr]
            self._go("at_lowest", "homing", "ram at its lowest position")
        else:
            self._move_to_start("bypass_on")

    def _move_to_start(self, action: str) -> None:
        assert self.dims is not None
        self._go("moving_to_start", action)
        self._motion("moving_to_start", lambda: self.rig.move_to(self.dims.mid + self.dims.offset))  # type: ignore[union-attr]
        self._go("ready", "moving_to_start", "ram at the start position (mid-stroke)")

    def answer_install(self, yes: bool) -> None:
        """Step 5: answer "install a damper?"; yes leads through steps 6.1-6.5, no moves to the start.

        Parameters
        ----------
        yes : bool
            True: a damper is to be installed now.
        """
        self._require("answer_install", "at_lowest")
        if yes:
            self._go("install_bypass_off", "answer_install", "yes")
            return
        if not self.installed:
            raise self._refuse("answer_install", "no damper is installed for these dimensions; answer yes")
        self._move_to_start("answer_install")

    def bypass_off(self) -> None:
        self._require("bypass_off", "install_bypass_off", "stop_bypass_off")
        self._rig_call("bypass_off", lambda: self.rig.switch_bypass(False))
        self._go("install_aggregate_off" if self.state == "install_bypass_off" else "stop_aggregate_off", "bypass_off")

    def aggregate_off(self) -> None:
        self._require("aggregate_off", "install_aggregate_off", "stop_aggregate_off")
        self._rig_call("aggregate_off", lambda: self.rig.switch_aggregate(False))
        if self.state == "install_aggregate_off":
            self.mounted, self.clamp_lowering = False, 0.0
            self._go("installing", "aggregate_off")
        else:
            self._go("stopped", "aggregate_off")

    def two_hand(self, left: bool, right: bool, dz: float) -> None:
        """Move the upper clamping block by *dz* [m] (negative: down); both buttons must be held.

        Parameters
        ----------
        left : bool
            The left button is held.
        right : bool
            The right button is held.
        dz : float
            Clamp displacement [m] (negative: down).
        """
        self._require("two_hand", "installing")
        if not (left and right):
            raise self._refuse("two_hand", "the two-hand control needs both buttons pressed at once")
        if not (np.isfinite(dz) and abs(dz) <= TWO_HAND_STEP):
            raise self._refuse("two_hand", f"clamp move {dz!r} m must be finite and at most {TWO_HAND_STEP * 1e3:g} mm")
        if self.mounted:
            self.clamp_lowering -= dz
        self._go("installing", "two_hand", f"upper clamp {dz * 1e3:+.2f} mm")

    def mount(self) -> None:
        """The damper is aligned with and fixed in both clamps (step 6.3-6.4, before the preload)."""
        self._require("mount", "installing")
        self.mounted, self.clamp_lowering = True, 0.0
        self._go("installing", "mount", "damper fixed in both clamping blocks")

    def installed_done(self) -> None:
        self._require("installed_done", "installing")
        if not self.mounted:
            raise self._refuse("installed_done", "the damper is not mounted in both clamps")
        lo, hi = PRELOAD_RANGE
        if not lo <= self.clamp_lowering <= hi:
            raise self._refuse("installed_done", f"the damper is preloaded {self.clamp_lowering * 1e3:.2f} mm; lower "
                                                 f"the upper clamp {lo * 1e3:g}..{hi * 1e3:g} mm (about 3 mm, step 6.4)")
        assert self.dims is not None
        try:
            dims = dataclasses.replace(self.dims, preload=self.clamp_lowering)
        except DamperlabError as exc:
            raise self._refuse("installed_done", str(exc)) from None
        r_lo, r_hi = dims.ram_range
        self._rig_call("installed_done", lambda: self.rig.set_limits(r_lo, r_hi))
        self.dims = dims
        note = getattr(self.rig, "note_installation", None)
        if note is not None:
            note(dims.offset)
        self.installed = True
        self._go("restart_aggregate", "installed_done", f"preload {dims.preload * 1e3:.2f} mm")

    def set_trajectory(self, exc: Excitation, *, fs: float | None = None, predict_force: bool = True) -> Preview:
        """Step 7: choose the trajectory; it is previewed and checked against every limit before it may run.

        Parameters
        ----------
        exc : Excitation
            The damper trajectory (compression x in m).
        fs : float, optional
            Sampling rate of the preview [Hz] (default: the rig's).
        predict_force : bool
            Predict the force with the damper's model (checked against the load cell's range).
        """
        self._require("set_trajectory", "ready")
        assert self.dims is not None
        limits = getattr(self.rig, "limits", None)
        rate: float = fs if fs is not None else float(getattr(self.rig, "fs", 2000.0))
        try:
            pv = check_trajectory(exc, self.dims, limits, params=self.params, fs=rate, predict_force=predict_force)
        except LimitError as exc_:
            raise self._refuse("set_trajectory", str(exc_)) from None
        self.preview = pv
        self._go("ready", "set_trajectory", pv.excitation.describe())
        return pv

    def start(self, on_chunk: Callable[[Chunk], None] | None = None, *, chunk_s: float = 0.25) -> RunData:
        """Run the previewed trajectory: move to its first point, follow it, collect the samples.

        Parameters
        ----------
        on_chunk : callable, optional
            Called with every streamed :class:`Chunk` (live display, a lab store).
        chunk_s : float
            Length of the streamed chunks [s].
        """
        self._require("start", "ready")
        if self.preview is None:
            raise self._refuse("start", "no trajectory is set; specify one first (panel 4)")
        assert self.dims is not None
        pv = self.preview
        started = self.clock()
        self._go("running", "start", pv.excitation.describe())
        chunks: list[Chunk] = []
        status, reason = "complete", ""
        r_cmd = pv.ram
        try:
            self.rig.move_to(float(r_cmd[0]))
            for ch in self.rig.run_trajectory(pv.t, r_cmd, chunk_s=chunk_s):
                chunks.append(ch)
                if on_chunk is not None:
                    on_chunk(ch)
            if sum(c.t.size for c in chunks) < pv.t.size:
                status, reason = "incomplete", "stopped by the operator"
        except RigDisconnected as exc:
            status, reason = "incomplete", str(exc)
        except EmergencyStop as exc:
            status, reason = "incomplete", str(exc)
        except RigError as exc:
            status, reason = "incomplete", str(exc)
        finally:
            self.preview = None
        empty = np.zeros(0)
        cat = (lambda f: np.concatenate([getattr(c, f) for c in chunks]) if chunks else empty)
        self.data = RunData(pv.excitation, self.dims, cat("t"), cat("ram"), cat("force"), cat("command"),
                            status, reason, started, self.clock())
        self.saved = False
        if self.state == "running":              # an e-stop or disconnect pressed meanwhile changed it already
            if not self.rig.status().connected:
                self._go("disconnected", "run", reason)
            elif self.rig.status().emergency_stop:
                self._go("emergency_stop", "run", reason)
            else:
                self._go("run_done", "run", reason or "trajectory complete")
        return self.data

    def stop(self) -> None:
        self._require("stop", "ready", "run_done", "running")
        self.rig.stop()
        self._go("stop_bypass_off", "stop")

    def save(self, writer: Callable[[RunData], Any]) -> Any:
        """Hand the run's data to *writer* (the lab store); allowed once the ram is at rest.

        Parameters
        ----------
        writer : callable
            Takes the :class:`RunData` and stores it; its return value is returned.
        """
        why = self._why_not("save")
        if why is not None:
            raise self._refuse("save", why)
        assert self.data is not None
        self._go(self.state, "save", self.data.status)       # logged first: the saved log holds its own save
        out = writer(self.data)
        self.saved = True
        return out

    def emergency_stop(self) -> None:
        self.rig.emergency_stop()
        self._go("emergency_stop", "emergency_stop")

    def reset_emergency_stop(self) -> None:
        self._require("reset_emergency_stop", "emergency_stop")
        self.rig.reset_emergency_stop()
        connected = self.rig.status().connected
        self._go("dimensions_set" if connected and self.dims is not None else
                 ("connected" if connected else "disconnected"), "reset_emergency_stop")


def prepare(proc: Procedure, dims: DamperDimensions, *, install: bool = True, preload: float = 3e-3) -> None:
    """Steps 3-7 in the order of Section 3.3, from any state the procedure may be in between runs.

    Parameters
    ----------
    proc : Procedure
        The procedure, in any state between runs.
    dims : DamperDimensions
        The damper's lengths, margin and preload (panel 2 of Fig. 3.4).
    install : bool
        Go through the installation steps 6.1-6.5 (default; they run anyway when no damper is installed).
    preload : float
        Compression at installation, step 6.4 [m].
    """
    if proc.state == "disconnected":
        proc.connect()
    if proc.state in ("connected", "dimensions_set", "stopped") and proc.dims != dims:
        proc.set_dimensions(dims)
    proc.initialise()
    proc.aggregate_on()
    proc.bypass_on()
    if install or not proc.installed:
        proc.answer_install(True)
        proc.bypass_off()
        proc.aggregate_off()
        proc.two_hand(True, True, 0.01)            # raise the clamp to align ...
        proc.mount()
        proc.two_hand(True, True, -preload)        # ... and preload the damper (step 6.4)
        proc.installed_done()
        proc.aggregate_on()
        proc.bypass_on()
    else:
        proc.answer_install(False)


def finish(proc: Procedure) -> None:
    """Step 8: stop, bypass off, aggregate off.

    Parameters
    ----------
    proc : Procedure
        The procedure after a run.
    """
    if proc.state in ("ready", "run_done"):
        proc.stop()
        proc.bypass_off()
        proc.aggregate_off()


def run_scripted(proc: Procedure, dims: DamperDimensions, exc: Excitation, *, install: bool = True,
                 on_chunk: Callable[[Chunk], None] | None = None) -> RunData:
    """The whole procedure for one trajectory; the trajectory is checked before the ram moves at all.

    Parameters
    ----------
    proc : Procedure
        The procedure.
    dims : DamperDimensions
        The damper's lengths, margin and preload (panel 2 of Fig. 3.4).
    exc : Excitation
        The trajectory (compression x in m).
    install : bool
        Install the damper first (steps 6.1-6.5).
    on_chunk : callable, optional
        Called with every streamed :class:`Chunk`.
    """
    check_trajectory(exc, dims, getattr(proc.rig, "limits", None), params=proc.params,
                     fs=getattr(proc.rig, "fs", 2000.0))
    prepare(proc, dims, install=install)
    proc.set_trajectory(exc, predict_force=False)
    data = proc.start(on_chunk)
    finish(proc)
    return data


__all__ = ["Procedure", "ProcedureError", "RunData", "MOTION_STATES", "STATES", "PROMPTS", "ACTION_STATES", "prepare", "finish",
           "run_scripted"]
