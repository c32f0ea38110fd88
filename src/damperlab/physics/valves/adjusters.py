"""External adjusters of race and motorcycle dampers: low-speed needles, high-speed preloaded blow-off valves.

- :class:`LowSpeedNeedle`: a needle in a bypass bore (LSC, LSR): the needle law of (4.34)-(4.36) with its
  own bore and thread; its setting is clicks *out* from closed (0 = closed, firmest).
- :class:`HighSpeedBlowOff`: a spring-loaded poppet or shim (HSC, HSR): closed below an opening pressure
  set by the spring preload, then a plate law (4.39)-(4.40) with the spring's rate. Its setting is
  clicks *out* from full stiff, as the needles' (0 = firmest): the preload is F_0 - k_spring z with
  z = clicks / clicks_per_turn * pitch (never below 0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .bleed_needle import NeedleValve
from .check_valve import plate_block
from .flow import port_area


class LowSpeedNeedle(NeedleValve):
    """Low-speed adjuster: a needle bypass, *clicks* out from closed (same fields as :class:`NeedleValve`,
    documented there)."""


@dataclass(frozen=True)
class HighSpeedBlowOff:
    """A blow-off valve over ports of total area pi D_port^2/4 * n_ports, seat diameter D_seat.

    Opening pressure dp_open = max(F_0 - k_spring * clicks/clicks_per_turn * pitch, 0) / a_seat, a_seat = pi D_seat^2 / 4
    (F_0: the preload at full stiff, 0 clicks out); above it the poppet lifts (dp - dp_open) a_seat / k_spring up to y_max.

    Parameters
    ----------
    n_ports : float
        Number of ports.
    D_port : float
        Port diameter [m].
    L_port : float
        Port length [m].
    D_seat : float
        Seat diameter of the poppet [m].
    k_spring : float
        Spring stiffness [N/m].
    F_0 : float
        Spring preload at full stiff, 0 clicks out [N].
    pitch : float
        Thread pitch of the adjuster [m per turn].
    clicks : float
        Clicks out from full stiff.
    y_max : float
        Largest poppet lift [m].
    k : float
        Laminar correction of (4.32) (dimensionless).
    C1 : float
        Constant loss term (4.39) (dimensionless).
    C2 : float
        Area-ratio loss factor (4.39) (dimensionless).
    clicks_per_turn : float
        Clicks per turn of the adjuster.
    """
    n_ports: float
    D_port: float
    L_port: float
    D_seat: float
    k_spring: float
    F_0: float
    pitch: float
    clicks: float
    y_max: float
    k: float = 1.0
    C1: float = 1.5
    C2: float = 1.0
    clicks_per_turn: float = 12.0

    @property
    def a_seat(self) -> float:
        return math.pi * self.D_seat ** 2 / 4.0

    @property
    def preload(self) -> float:
        return max(self.F_0 - self.k_spring * self.clicks / self.clicks_per_turn * self.pitch, 0.0)

    @property
    def dp_open(self) -> float:
        return self.preload / self.a_seat

    def block(self, mu: float) -> np.ndarray:
        """The passage block (flow law and its SI constants) the compiled flow functions read, at oil viscosity *mu*.

        Parameters
        ----------
        mu : float
            Dynamic viscosity of the oil [Pa*s].
        """
        a_p = port_area(self.n_ports, self.D_port)
        # lift per pascal: dp acts on the seat area against the spring; the plate law writes it per port area
        k_eff = self.k_spring * a_p / self.a_seat
        return plate_block(a_p, self.D_port, self.L_port, self.D_seat, k_eff, self.dp_open, self.y_max,
                           self.k, self.C1, self.C2, mu)
