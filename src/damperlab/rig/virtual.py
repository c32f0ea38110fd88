"""A virtual TU/e rig (Section 3.1): a hydraulic ram under PI + feed-forward position control, its supply
limits, its sensors, and a damperlab damper model as the specimen.

The ram (Table 3.1, :class:`~damperlab.rig.interface.RigLimits`):

- servo valve: a first-order lag of ``VALVE_BANDWIDTH_HZ`` on the velocity command u; its flow, and so
  the ram speed, follows the orifice law v = q sqrt(1 - F_load / F_stall) (the load takes part of the
  supply pressure), capped at the supply's speed limit (0.58 m/s);
- the ram's acceleration is capped at ``RigLimits.max_acceleration`` (supply force less the largest load
  over the moving mass);
- controller (Feijen's, Section 3.1): u = v_ref + K_p e + K_i int(e); K_p is set so that the closed
  loop has the thesis' 32 Hz bandwidth (-3 dB, checked by the tests on the frequency response with the
  feed-forward switched off); software limits hold the ram inside the permitted range;
- sensors: LVDT and load-cell white noise (the synthetic rig's figures, :mod:`damperlab.measurements.synthetic`),
  sampled at ``sample_rate`` (2 kHz by default).

The specimen: any damperlab damper model (:class:`~damperlab.params.DamperParams`, run through
:func:`damperlab.simulate` with a :class:`~damperlab.excitation.Trajectory` of the *actual* ram
position), or any force law ``F(x, v)`` (vectorised, for tests). The coupling is one fixed-point
pass: the valve sees the force predicted on the command, the specimen is driven by the resulting
actual motion. Each motion segment starts the damper model from rest at its static equilibrium.

The virtual rig runs faster than real time (a 15 s run takes a fraction of a second); ``realtime=True``
paces the streamed chunks to the wall clock.
"""
from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Iterator
from typing import Any

import numba
import numpy as np

from ..errors import DamperlabError
from ..excitation import Trajectory
from ..measurements.acquisition import DEFAULT_FORCE_NOISE_N, DEFAULT_POSITION_NOISE_M, DEFAULT_SAMPLE_RATE
from ..solve import simulate
from .dimensions import INSTALL_POSITION
from .interface import Chunk, EmergencyStop, Rig, RigDisconnected, RigError, RigLimits, RigStatus

VALVE_BANDWIDTH_HZ = 100.0      # DOWTY 4551 class servo valve, representative (the thesis gives none)
SUBSTEPS = 5                     # integration substeps per sample (h = 0.1 ms at 2 kHz)
#: K_p = KP_FACTOR * 2 pi f_bw: with the valve lag the closed loop (feed-forward off) then falls 3 dB at
#: f_bw = 32 Hz (measured by tests/test_rig_virtual.py; a bare integrator plant would need factor 1)
KP_FACTOR = 0.764
INTEGRAL_CORNER_HZ = 0.5         # Hz, corner of the PI controller's integral action (representative)
END_CLEARANCE = 20e-6            # m
MOVE_SPEED = 0.05                # m/s, default speed of move_to ramps (slow, as the GUI's start moves)

ForceModel = Callable[[np.ndarray, np.ndarray], np.ndarray]


@numba.njit(cache=True)
def ram_loop(r_cmd: np.ndarray, v_cmd: np.ndarray, f_load: np.ndarray, r0: float, fs: float, n_sub: int,
             kp: float, ki: float, ff: float, v_max: float, a_max: float, f_stall: float, tau_v: float,
             r_lo: float, r_hi: float) -> np.ndarray:
    """Actual ram position at the sample instants for the command (r_cmd, v_cmd) sampled at *fs*.

    Semi-implicit Euler with *n_sub* substeps per sample; the command is held linear between samples.
    *r_lo*, *r_hi*: the permitted range; the ram is stopped there whatever the command or the overshoot.
    *f_load* is the load-cell force (negative in compression) the valve works against.

    Parameters
    ----------
    r_cmd : numpy.ndarray
        Commanded ram position at the samples [m].
    v_cmd : numpy.ndarray
        Commanded ram velocity [m/s].
    f_load : numpy.ndarray
        Load-cell force [N], negative in compression.
    r0 : float
        Ram position at the start [m].
    fs : float
        Sampling rate [Hz].
    n_sub : int
        Substeps per sample.
    kp : float
        Proportional gain [1/s].
    ki : float
        Integral gain [1/s^2].
    ff : float
        Velocity feed-forward gain (dimensionless).
    v_max : float
        Largest ram speed [m/s].
    a_max : float
        Largest ram acceleration [m/s^2].
    f_stall : float
        Force at which the valve stalls the ram [N].
    tau_v : float
        Time constant of the valve [s].
    r_lo : float
        Lower end of the permitted ram range [m].
    r_hi : float
        Upper end [m].

    Returns
    -------
    numpy.ndarray
        Actual ram position at the samples [m].
    """
    n = r_cmd.shape[0]
    out = np.empty(n)
    h = 1.0 / (fs * n_sub)
    r, v, q, integ = r0, 0.0, 0.0, 0.0
    out[0] = r
    for k in range(n - 1):
        for j in range(n_sub):
            a = j / n_sub
            rc = r_cmd[k] + a * (r_cmd[k + 1] - r_cmd[k])
            vc = v_cmd[k] + a * (v_cmd[k + 1] - v_cmd[k])
            e = rc - r
            integ += e * h
            u = ff * vc + kp * e + ki * integ
            q += (u - q) * h / (tau_v + h)
            fl = f_load[k]
            oppose = -fl if q >= 0.0 else fl          # force opposing the motion, N
            frac = 1.0 - oppose / f_stall
            cap = v_max * math.sqrt(frac) if frac > 0.0 else 0.0
            v_new = min(max(q * math.sqrt(frac if frac > 0.0 else 0.0), -cap), cap)
            dv = v_new - v
            if dv > a_max * h:
                dv = a_max * h
            elif dv < -a_max * h:
                dv = -a_max * h
            v += dv
            r += v * h
            if r < r_lo:                              # software limits: the controller holds the ram at
                r, v = r_lo, 0.0                      # the permitted range (inside the cylinder's end stops)
            elif r > r_hi:
                r, v = r_hi, 0.0
        out[k + 1] = r
    return out


def derivative(y: np.ndarray, fs: float) -> np.ndarray:
    """Central differences of evenly sampled *y* (one-sided at the ends); np.gradient without its overhead."""
    d = np.empty_like(y)
    if y.size < 2:
        d[:] = 0.0
        return d
    d[1:-1] = (y[2:] - y[:-2]) * (0.5 * fs)
    d[0] = (y[1] - y[0]) * fs
    d[-1] = (y[-1] - y[-2]) * fs
    return d


def linear_damper(c: float = 2000.0, k: float = 0.0, f0: float = 0.0) -> ForceModel:
    """A force law F = -(f0 + k x + c v) (negative in compression), cheap for tests and previews.

    Parameters
    ----------
    c : float
        Damping [N*s/m].
    k : float
        Stiffness [N/m].
    f0 : float
        Constant force [N] (a gas force, say).
    """
    def force(x: np.ndarray, v: np.ndarray) -> np.ndarray:
        return -(f0 + k * np.asarray(x) + c * np.asarray(v))
    return force


@dataclasses.dataclass
class Segment:
    """One motion of the ram as it happened (for tests and the log).

    Parameters
    ----------
    kind : str
        What the motion was (a move, a run, ...).
    t : numpy.ndarray
        Times [s].
    ram : numpy.ndarray
        Actual (true) ram position [m].
    command : numpy.ndarray
        Commanded ram position [m].
    """
    kind: str
    t: np.ndarray
    ram: np.ndarray        # actual (true) position
    command: np.ndarray


class VirtualRig(Rig):
    """The simulated TU/e rig; see the module docstring.

    Parameters
    ----------
    damper : DamperParams, optional
        The damper mounted on the rig, simulated by its model (or give *force_model*).
    force_model : callable, optional
        A force law F(x [m], v [m/s]) [N] instead of a damper model (:func:`linear_damper`).
    limits : RigLimits, optional
        The rig's limits (default: Table 3.1).
    sample_rate : float
        Sampling rate [Hz], 500 Hz to 50 kHz (default 2 kHz as the TU/e rig).
    lvdt_noise : float
        White LVDT noise, standard deviation [m].
    force_noise : float
        White load-cell noise, standard deviation [N].
    seed : int, optional
        Seed of the noise (None: fresh each time).
    realtime : bool
        Pace the stream at wall-clock speed (default: as fast as it computes).
    feedforward : bool
        Velocity feed-forward in the position loop (default on, as Feijen's controller).
    kp : float, optional
        Proportional gain [1/s] (default: from the 32 Hz bandwidth).
    ki : float, optional
        Integral gain [1/s2] (default: from the bandwidth and the integral corner).
    disconnect_at : float, optional
        Lose the connection this many seconds into a run (a fault, to test the safety path) [s].
    solver_dt : float
        Step of the damper model [s].
    initial_position : float
        Ram position at start-up [m].
    move_speed : float
        Speed of slow positioning moves [m/s].
    """

    name = "virtual"

    def __init__(self, damper: Any = None, *, force_model: ForceModel | None = None,
                 limits: RigLimits | None = None, sample_rate: float = DEFAULT_SAMPLE_RATE,
                 lvdt_noise: float = DEFAULT_POSITION_NOISE_M, force_noise: float = DEFAULT_FORCE_NOISE_N,
                 seed: int | None = 0, realtime: bool = False, feedforward: bool = True,
                 kp: float | None = None, ki: float | None = None, disconnect_at: float | None = None,
                 solver_dt: float = 1e-4, initial_position: float = INSTALL_POSITION,
                 move_speed: float = MOVE_SPEED):
        if damper is not None and force_model is not None:
            raise DamperlabError("VirtualRig: give a damper model or a force law, not both")
        fs = float(sample_rate)
        if not (math.isfinite(fs) and 500.0 <= fs <= 50_000.0):
            raise DamperlabError(f"virtual rig sample rate {sample_rate!r} Hz must lie between 500 Hz and 50 kHz")
        for name, val in (("LVDT noise", lvdt_noise), ("load-cell noise", force_noise)):
            if not (math.isfinite(val) and val >= 0):
                raise DamperlabError(f"virtual rig {name} {val!r} must be a finite number >= 0")
        self.damper = damper
        self.force_model = force_model
        self.limits = limits or RigLimits()
        self.fs = fs
        self.lvdt_noise, self.force_noise = float(lvdt_noise), float(force_noise)
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.realtime = realtime
        self.ff = 1.0 if feedforward else 0.0
        bw = 2.0 * math.pi * self.limits.bandwidth_hz * KP_FACTOR
        self.kp = bw if kp is None else float(kp)
        self.ki = (bw * 2.0 * math.pi * INTEGRAL_CORNER_HZ) if ki is None else float(ki)
        self.disconnect_at = disconnect_at
        self.move_speed = float(move_speed)
        self.solver_dt = solver_dt
        self._connected = False
        self._aggregate = False
        self._bypass = False
        self._estop = False
        self._moving = False
        self._stop_requested = False
        self._range: tuple[float, float] | None = None
        self._r = float(initial_position)   # true ram position: at rest where the last test left it
        self._t = 0.0                  # rig clock
        self._F = 0.0
        self._x_offset: float | None = None     # damper x = r - offset once a damper is installed
        self.segments: list[Segment] = []
        self.keep_segments = False
        self.motion_listeners: list[Callable[[str, np.ndarray], None]] = []

    # ---- Rig --------------------------------------------------------------------------------------------
    def connect(self) -> None:
        self._connected = True

    def disconnect(self) -> None:
        if self._moving:
            self._stop_requested = True
        self._connected = False

    def status(self) -> RigStatus:
        lo, hi = self._range if self._range else (0.0, self.limits.ram_stroke)
        noise = self.rng.normal(0.0, self.lvdt_noise) if self.lvdt_noise else 0.0
        return RigStatus(self._connected, self._aggregate, self._bypass, self._estop, self._moving,
                         self._r + noise, self._F, self._range is not None, lo, hi, self._t)

    def set_limits(self, low: float, high: float) -> None:
        if not self._connected:
            raise RigError("the rig is not connected; connect first (panel 1)")
        if self._moving:
            raise RigError("limits cannot change while the ram moves")
        if not (math.isfinite(low) and math.isfinite(high) and 0.0 <= low < high <= self.limits.ram_stroke):
            raise RigError(f"ram range {low * 1e3:.3f}..{high * 1e3:.3f} mm must lie within the ram stroke "
                           f"0..{self.limits.ram_stroke * 1e3:.0f} mm, low below high")
        self._range = (float(low), float(high))

    def switch_aggregate(self, on: bool) -> None:
        if on and self._estop:
            raise EmergencyStop("an emergency stop is pressed; the aggregate cannot start")
        if on and not self._connected:
            raise RigError("the rig is not connected")
        self._aggregate = bool(on)

    def switch_bypass(self, on: bool) -> None:
        if on and not self._aggregate:
            raise RigError("the bypass valve needs the aggregate on")
        self._bypass = bool(on)

    def stop(self) -> None:
        if self._moving:
            self._stop_requested = True

    def emergency_stop(self) -> None:
        self._estop = True
        self._aggregate = False
        self._bypass = False
        if self._moving:
            self._stop_requested = True

    def reset_emergency_stop(self) -> None:
        self._estop = False

    def describe(self) -> dict[str, Any]:
        return {"rig": "virtual", "model": "damperlab VirtualRig: PI + feed-forward ram, Table 3.1 limits",
                "sample_rate_hz": self.fs, "lvdt_noise_m": self.lvdt_noise, "load_cell_noise_N": self.force_noise,
                "kp_per_s": self.kp, "ki_per_s2": self.ki, "feedforward": bool(self.ff),
                "valve_bandwidth_hz": VALVE_BANDWIDTH_HZ, "seed": "none" if self.seed is None else self.seed,
                "limits": self.limits.to_dict()}

    # ---- the specimen -----------------------------------------------------------------------------------
    def note_installation(self, x_offset: float | None) -> None:
        """The damper is mounted: its compression x = r - *x_offset* (None: nothing mounted).

        Parameters
        ----------
        x_offset : float or None
            Ram position [m] at which the damper is fully extended (x = 0); None: nothing mounted.
        """
        self._x_offset = x_offset

    def _force(self, t: np.ndarray, r: np.ndarray) -> np.ndarray:
        """Load-cell force (noise-free) for the ram motion r(t), from the specimen."""
        if self._x_offset is None or (self.damper is None and self.force_model is None):
            return np.zeros_like(r)
        x = r - self._x_offset
        if self.force_model is not None:
            return np.asarray(self.force_model(x, derivative(x, self.fs)), float)
        p = self.damper
        # the damper's own end stops, 20 um inside so that the spline through the samples stays within them
        xc = np.clip(x, END_CLEARANCE, p.x_max - END_CLEARANCE)
        dt = min(self.solver_dt, (t[-1] - t[0]) / 60.0)
        res = simulate(p, Trajectory(t, xc, label="virtual rig ram"), dt=dt)
        return np.interp(t - t[0], res.t, res.F)

    # ---- motion -----------------------------------------------------------------------------------------
    def _simulate(self, kind: str, r_cmd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, actual r, force) of following *r_cmd* sampled at fs from the present state."""
        n = r_cmd.size
        t = self._t + np.arange(n) / self.fs
        v_cmd = derivative(np.asarray(r_cmd, dtype=float), self.fs)
        f_pred = self._force(t, r_cmd)
        lim = self.limits
        r = ram_loop(np.ascontiguousarray(r_cmd, dtype=float), np.ascontiguousarray(v_cmd, dtype=float),
                     np.ascontiguousarray(f_pred, dtype=float), self._r, self.fs, SUBSTEPS, self.kp, self.ki,
                     self.ff, lim.max_speed, lim.max_acceleration, lim.stall_force,
                     1.0 / (2.0 * math.pi * VALVE_BANDWIDTH_HZ), *self._permitted())
        return t, r, self._force(t, r)

    def _permitted(self) -> tuple[float, float]:
        lo, hi = self._range if self._range else (0.0, self.limits.ram_stroke)
        return max(lo, 0.0), min(hi, self.limits.ram_stroke)

    def _noisy(self, r: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rm = r + self.rng.normal(0.0, self.lvdt_noise, r.size) if self.lvdt_noise else r.copy()
        Fm = F + self.rng.normal(0.0, self.force_noise, F.size) if self.force_noise else F.copy()
        return rm, Fm

    def _moved(self, kind: str, t: np.ndarray, r: np.ndarray, cmd: np.ndarray) -> None:
        for listener in self.motion_listeners:
            listener(kind, r)
        if self.keep_segments:
            self.segments.append(Segment(kind, t, r, cmd))

    def ramp(self, target: float, speed: float | None = None) -> np.ndarray:
        """A smooth (half-cosine) command from the present position to *target*, sampled at fs.

        Parameters
        ----------
        target : float
            Target ram position [m].
        speed : float, optional
            Ramp speed [m/s] (default: *move_speed*).
        """
        speed = self.move_speed if speed is None else float(speed)
        if not (math.isfinite(speed) and 0 < speed <= self.limits.max_speed):
            raise RigError(f"move speed {speed!r} m/s must lie in (0, {self.limits.max_speed:.2f}] m/s")
        lo, hi = self._permitted()
        start = min(max(self._r, lo), hi)      # a ram a settling error outside the range starts at its edge
        dist = abs(target - start)
        # half-cosine: peak speed pi/2 * dist / T
        T = max(math.pi / 2.0 * dist / speed, 0.02)
        n = max(int(math.ceil(T * self.fs)), 2) + 1
        u = np.linspace(0.0, 1.0, n)
        hold = np.full(int(0.02 * self.fs), float(target))            # 20 ms to settle
        return np.concatenate([start + (target - start) * 0.5 * (1.0 - np.cos(np.pi * u)), hold])

    def move_to(self, position: float, speed: float | None = None) -> None:
        self.check_motion_allowed(position)
        cmd = self.ramp(float(position), speed)
        self.check_motion_allowed(cmd)
        self._moving = True
        try:
            t, r, F = self._simulate("move", cmd)
        finally:
            self._moving = False
        self._moved("move", t, r, cmd)
        self._r, self._F = float(r[-1]), float(F[-1])
        self._t = float(t[-1]) + 1.0 / self.fs

    def run_trajectory(self, command_t: np.ndarray, command_r: np.ndarray, *,
                       chunk_s: float = 0.25) -> Iterator[Chunk]:
        """Follow r(t) and stream it; a stop ends the stream, a disconnect or e-stop raises after the ram is held.

        The command must be evenly sampled at the rig's rate and start within 0.5 mm of the ram.

        Parameters
        ----------
        command_t : numpy.ndarray
            Command times [s], evenly spaced, starting at 0.
        command_r : numpy.ndarray
            Commanded ram positions [m] at *command_t*, starting at the present position.
        chunk_s : float
            Length of each streamed chunk [s] (default 0.25 s).
        """
        t_in = np.asarray(command_t, dtype=float)
        r_cmd = np.asarray(command_r, dtype=float)
        if t_in.ndim != 1 or t_in.shape != r_cmd.shape or t_in.size < 2:
            raise RigError("a trajectory needs equal-length 1-D arrays of time and ram position")
        if np.any(np.abs(np.diff(t_in) - 1.0 / self.fs) > 1e-6 / self.fs):
            raise RigError(f"the trajectory must be sampled at the rig's {self.fs:g} Hz")
        self.check_motion_allowed(r_cmd)
        if abs(r_cmd[0] - self._r) > 5e-4:
            raise RigError(f"the trajectory starts at {r_cmd[0] * 1e3:.2f} mm but the ram is at "
                           f"{self._r * 1e3:.2f} mm; move to the start first")
        self._stop_requested = False
        self._moving = True
        wall0 = time.monotonic()
        t0 = self._t
        try:
            t, r, F = self._simulate("run", r_cmd)
            rm, Fm = self._noisy(r, F)
            per = max(int(round(chunk_s * self.fs)), 1)
            for k0 in range(0, t.size, per):
                k1 = min(k0 + per, t.size)
                if self.disconnect_at is not None and t[k1 - 1] - t0 >= self.disconnect_at:
                    self.disconnect_at = None
                    self._connected = False
                    self._stop_requested = True
                if self._stop_requested:
                    self._hold(t, r, F, k0)
                    if self._estop:
                        raise EmergencyStop(f"emergency stop at t = {t[max(k0 - 1, 0)] - t0:.3f} s into the run: "
                                            "aggregate off, ram held")
                    if not self._connected:
                        raise RigDisconnected(f"connection lost at t = {t[max(k0 - 1, 0)] - t0:.3f} s into the "
                                              "run; the rig stopped the ram")
                    return
                if self.realtime:
                    delay = (t[k1 - 1] - t0) - (time.monotonic() - wall0)
                    if delay > 0:
                        time.sleep(delay)
                self._moved("run", t[k0:k1], r[k0:k1], r_cmd[k0:k1])
                yield Chunk(t[k0:k1] - t0, rm[k0:k1], Fm[k0:k1], r_cmd[k0:k1])
            self._hold(t, r, F, t.size)
        finally:
            self._moving = False

    def _hold(self, t: np.ndarray, r: np.ndarray, F: np.ndarray, k: int) -> None:
        """The ram stops at sample *k* (the servo valve closes: held where it is)."""
        j = max(k - 1, 0)
        self._r, self._F = float(r[j]), float(F[j])
        self._t = float(t[j]) + 1.0 / self.fs
        self._stop_requested = False


__all__ = ["VirtualRig", "linear_damper", "ram_loop", "VALVE_BANDWIDTH_HZ", "Segment"]
