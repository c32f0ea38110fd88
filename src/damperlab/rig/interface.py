"""The rig interface of Section 3.1: what the host PC asks of the real-time target, as one abstract class.

The TU/e rig (Fig. 3.2) is a host PC talking over Ethernet to an xPC Target
that closes the position loop of a hydraulic ram (PI + feed-forward, 32 Hz
bandwidth) and samples an LVDT and a load cell. damperlab talks to any rig
through :class:`Rig`; :class:`~damperlab.rig.virtual.VirtualRig` is the
one shipped, and a driver for real hardware is one more subclass (see the
README, "A driver for a real rig").

Coordinates: the *ram position* r [m] is measured up from the ram's bottom
end stop, 0 <= r <= ``RigLimits.ram_stroke`` (250 mm, Table 3.1). Moving the
ram up compresses the damper. The *command* is the ram position asked of the
controller. Forces are load-cell forces in the model's convention (negative
in compression, (4.5)).
"""
from __future__ import annotations

import abc
import dataclasses
import math
from collections.abc import Iterator
from typing import Any

import numpy as np

from ..errors import DamperlabError


class RigError(DamperlabError):
    """A rig refused an operation (interlock, limit, not connected); the ram did not move."""


class LimitError(DamperlabError):
    """A trajectory or set-up beyond a limit; the message names the limit, the value and where.

    Parameters
    ----------
    limit : str
        The limit exceeded (e.g. "damper stroke", "ram stroke", "dimensions").
    message : str
        One line naming the limit, the value and where it is exceeded.
    """

    def __init__(self, limit: str, message: str):
        super().__init__(message)
        self.limit = limit


class RigDisconnected(RigError):
    """The connection to the rig was lost; the rig stopped the ram."""


class EmergencyStop(RigError):
    """An emergency stop was pressed: the hydraulic aggregate is off and the ram is held."""


# ---- Table 3.1 and Section 3.1 -------------------------------------------------------------------------
PISTON_DIAMETER = 0.054        # m, Table 3.1
ROD_DIAMETER = 0.045           # m, Table 3.1 (double rod: the same annulus on both sides)
RAM_STROKE = 0.250             # m, Table 3.1
LOAD_CELL_RANGE = 10e3         # N, Section 3.1 (IWECO ED 517, +-10 kN), also the cylinder's max force
SUPPLY_FLOW = 28.5e-3 / 60.0   # m^3/s, Section 3.1: 28.5 L/min
SUPPLY_PRESSURE = 210e5        # Pa, Section 3.1
MAX_SPEED_SERVO = 0.58         # m/s, Section 3.1: pump and servo valves together limit the ram to 0.58 m/s
BANDWIDTH_HZ = 32.0            # Hz, Section 3.1 (Feijen's PI controller)
#: moving mass: ram piston and rod, rod-eye clamp and the lower half of the damper (representative:
#: the thesis gives none; 12 kg is the order of a 45 mm steel rod of 0.6 m with its piston and clamp)
MOVING_MASS = 12.0             # kg


def annulus_area(piston: float = PISTON_DIAMETER, rod: float = ROD_DIAMETER) -> float:
    """Effective area of the double-rod cylinder [m^2]: pi/4 (D^2 - d^2) = 7.0e-4 m^2 for Table 3.1.

    Parameters
    ----------
    piston : float
        Piston diameter D [m].
    rod : float
        Rod diameter d [m].
    """
    return math.pi / 4.0 * (piston ** 2 - rod ** 2)


@dataclasses.dataclass(frozen=True)
class RigLimits:
    """The limits every trajectory and every move is checked against (Section 3.1, Table 3.1).

    Speed: the pump alone would feed Q/A = 0.68 m/s; with the servo valves the
    rig reaches 0.58 m/s (Section 3.1); the smaller of the two is the limit.
    Acceleration: the supply pressure on the annulus (14.7 kN) less the largest
    load the load cell admits (10 kN) accelerates the moving mass.

    Parameters
    ----------
    ram_stroke : float
        Ram stroke [m] (Table 3.1: 0.250 m).
    load_cell_range : float
        Load-cell range, +- [N] (Section 3.1: 10 kN).
    supply_flow : float
        Pump flow [m3/s] (Section 3.1: 28.5 L/min).
    supply_pressure : float
        Supply pressure [Pa] (Section 3.1: 210 bar).
    servo_speed : float
        Ram speed the servo valves allow [m/s] (Section 3.1: 0.58 m/s).
    area : float
        Effective area of the double-rod cylinder [m2] (Table 3.1: 7.0e-4 m2).
    moving_mass : float
        Ram, clamp and lower damper half [kg] (representative 12 kg).
    bandwidth_hz : float
        Position-loop bandwidth [Hz] (Section 3.1: 32 Hz).
    """
    ram_stroke: float = RAM_STROKE
    load_cell_range: float = LOAD_CELL_RANGE
    supply_flow: float = SUPPLY_FLOW
    supply_pressure: float = SUPPLY_PRESSURE
    servo_speed: float = MAX_SPEED_SERVO
    area: float = dataclasses.field(default_factory=annulus_area)
    moving_mass: float = MOVING_MASS
    bandwidth_hz: float = BANDWIDTH_HZ

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise DamperlabError(f"rig limit {f.name} = {v!r} must be a finite number > 0")
        if self.supply_pressure * self.area <= self.load_cell_range:
            raise DamperlabError(f"rig limits: the supply force {self.supply_pressure * self.area:.0f} N must exceed "
                                 f"the load-cell range {self.load_cell_range:.0f} N")

    @property
    def flow_speed(self) -> float:
        """Ram speed the pump's flow sustains, Q / A [m/s]."""
        return self.supply_flow / self.area

    @property
    def max_speed(self) -> float:
        return min(self.flow_speed, self.servo_speed)

    @property
    def stall_force(self) -> float:
        """Force of the full supply pressure on the annulus [N]."""
        return self.supply_pressure * self.area

    @property
    def max_acceleration(self) -> float:
        return (self.stall_force - self.load_cell_range) / self.moving_mass

    def attainable_amplitude(self, freq: np.ndarray | float) -> np.ndarray:
        """Largest sine amplitude at *freq* (Fig. 3.3): min(stroke/2, v_max/w, a_max/w^2).

        Parameters
        ----------
        freq : float or numpy.ndarray
            Sine frequency [Hz].
        """
        w = 2.0 * math.pi * np.asarray(freq, dtype=float)
        return np.minimum.reduce([np.full_like(w, self.ram_stroke / 2.0), self.max_speed / w,
                                  self.max_acceleration / w ** 2])

    def to_dict(self) -> dict[str, float]:
        d = dataclasses.asdict(self)
        d.update(max_speed=self.max_speed, flow_speed=self.flow_speed, max_acceleration=self.max_acceleration)
        return d


@dataclasses.dataclass(frozen=True)
class RigStatus:
    """What the status bar (panel 7 of Fig. 3.4) and the live panel (3) show.

    Parameters
    ----------
    connected : bool
        The host talks to the real-time target.
    aggregate_on : bool
        The hydraulic aggregate runs.
    bypass_on : bool
        The bypass valve is switched (pressure on the servo valves).
    emergency_stop : bool
        An emergency stop is pressed.
    moving : bool
        The ram follows a command.
    ram_position : float
        Ram position from the LVDT [m].
    force : float
        Load-cell force [N] (negative in compression, (4.5)).
    limits_set : bool
        A permitted ram range has been set.
    range_low : float
        Lower end of the permitted ram range [m].
    range_high : float
        Upper end of the permitted ram range [m].
    time : float
        Rig clock [s].
    """
    connected: bool
    aggregate_on: bool
    bypass_on: bool
    emergency_stop: bool
    moving: bool
    ram_position: float           # m, LVDT
    force: float                  # N, load cell
    limits_set: bool
    range_low: float              # m, permitted ram range of the current limits
    range_high: float
    time: float                   # s, rig clock

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclasses.dataclass(frozen=True)
class Chunk:
    """A block of streamed samples: time, ram position (LVDT), force (load cell) and the command.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    ram : numpy.ndarray
        Ram position from the LVDT [m].
    force : numpy.ndarray
        Load-cell force [N].
    command : numpy.ndarray
        Commanded ram position [m].
    """
    t: np.ndarray
    ram: np.ndarray
    force: np.ndarray
    command: np.ndarray


class Rig(abc.ABC):
    """The operations the host asks of a rig. Every motion is refused unless connected, limits set,
    aggregate and bypass on and no emergency stop; every target is checked against the limits first.

    A subclass implements the ``_``-less abstract methods; the interlocks that need no hardware live in
    :meth:`check_motion_allowed`, which every implementation calls before it moves.
    """

    name = "rig"

    @abc.abstractmethod
    def connect(self) -> None:
        """Open the connection to the real-time target (panel 1 of Fig. 3.4)."""

    @abc.abstractmethod
    def disconnect(self) -> None:
        """Close the connection; a rig in motion stops the ram first."""

    @abc.abstractmethod
    def status(self) -> RigStatus:
        """Connection, aggregate, bypass, e-stop, position and force."""

    @abc.abstractmethod
    def set_limits(self, low: float, high: float) -> None:
        """Permitted ram range [m] (from the damper dimensions, panel 2); within the ram stroke.

        Parameters
        ----------
        low : float
            Lowest permitted ram position [m], >= 0.
        high : float
            Highest permitted ram position [m], <= the ram stroke.
        """

    @abc.abstractmethod
    def switch_aggregate(self, on: bool) -> None:
        """The hydraulic aggregate; on the TU/e rig a manual switch the host prompts for (Section 3.3).

        Parameters
        ----------
        on : bool
            True: switch it on; False: off.
        """

    @abc.abstractmethod
    def switch_bypass(self, on: bool) -> None:
        """The bypass valve; a manual switch as the aggregate.

        Parameters
        ----------
        on : bool
            True: switch it on; False: off.
        """

    @abc.abstractmethod
    def move_to(self, position: float, speed: float | None = None) -> None:
        """Move the ram to *position* [m] along a smooth ramp and hold it there.

        Parameters
        ----------
        position : float
            Target ram position [m], within the permitted range.
        speed : float, optional
            Ramp speed [m/s] (default: the rig's slow positioning speed).
        """

    @abc.abstractmethod
    def run_trajectory(self, command_t: np.ndarray, command_r: np.ndarray, *,
                       chunk_s: float = 0.25) -> Iterator[Chunk]:
        """Follow the ram command r(t) (sampled evenly, starting at the present position), streaming chunks.

        Parameters
        ----------
        command_t : numpy.ndarray
            Command times [s], evenly spaced, starting at 0.
        command_r : numpy.ndarray
            Commanded ram positions [m] at *command_t*, starting at the present position.
        chunk_s : float
            Length of each streamed chunk [s] (default 0.25 s).
        """

    @abc.abstractmethod
    def stop(self) -> None:
        """Stop the motion and hold the ram where it is (the red *Stop Test* button)."""

    @abc.abstractmethod
    def emergency_stop(self) -> None:
        """Switch the aggregate off at once; the ram is held by the closed servo valves."""

    @abc.abstractmethod
    def reset_emergency_stop(self) -> None:
        """Release the e-stop buttons; the aggregate stays off until switched on again."""

    def describe(self) -> dict[str, Any]:
        """What the lab store records about this rig."""
        return {"rig": self.name}

    def check_motion_allowed(self, targets: np.ndarray | float) -> None:
        """Refuse a motion the interlocks forbid or whose targets leave the permitted range.

        Parameters
        ----------
        targets : float or numpy.ndarray
            Ram positions [m] the motion will reach.
        """
        s = self.status()
        if not s.connected:
            raise RigError("the rig is not connected; connect first (panel 1)")
        if s.emergency_stop:
            raise EmergencyStop("an emergency stop is pressed; release it and initialise again")
        if not s.limits_set:
            raise RigError("no ram limits are set; enter the damper dimensions first (panel 2)")
        if not s.aggregate_on:
            raise RigError("the hydraulic aggregate is off; the ram cannot move")
        if not s.bypass_on:
            raise RigError("the bypass valve is off; the ram cannot move")
        r = np.atleast_1d(np.asarray(targets, dtype=float))
        if not np.all(np.isfinite(r)):
            raise RigError("a ram target is not a finite number")
        tol = 1e-9
        k_lo, k_hi = int(np.argmin(r)), int(np.argmax(r))
        if r[k_lo] < s.range_low - tol:
            raise RigError(f"ram target {r[k_lo] * 1e3:.3f} mm (sample {k_lo + 1}) is below the permitted range "
                           f"{s.range_low * 1e3:.3f}..{s.range_high * 1e3:.3f} mm")
        if r[k_hi] > s.range_high + tol:
            raise RigError(f"ram target {r[k_hi] * 1e3:.3f} mm (sample {k_hi + 1}) is above the permitted range "
                           f"{s.range_low * 1e3:.3f}..{s.range_high * 1e3:.3f} mm")


__all__ = ["Rig", "RigLimits", "LimitError", "RigStatus", "Chunk", "RigError", "RigDisconnected", "EmergencyStop",
           "annulus_area", "RAM_STROKE", "LOAD_CELL_RANGE", "BANDWIDTH_HZ"]
