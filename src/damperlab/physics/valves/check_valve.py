"""A check valve: a light shim or spring plate on ports, closed below its opening pressure.

The plate sits preloaded on n ports (area a_p); it lifts y = (dp - dp_open) a_p / k_p (the preloaded
form of (B.6)) up to its stop y_max, opening the annulus a_t = pi D_seat y (4.40); the loss is (4.32)
with sum K = C1 + C2 (a_p/a_t)^2 (4.39). It passes nothing in the other direction (a model calls it
for one direction only). Used as the intake valve of a twin-tube's base valve (Section 2.1.2) and,
with a stiff spring, as a blow-off valve (:class:`~.adjusters.HighSpeedBlowOff`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .flow import passage_constants, port_area
from .passage import P_A2, P_B, P_C1, P_C2, P_DPOPEN, P_G, P_RMIN, P_YDP, P_YMAX, FlowLaw, new_block


def plate_block(a_p: float, D_port: float, L_port: float, D_seat: float, k_p: float, dp_open: float,
                y_max: float, k: float, C1: float, C2: float, mu: float) -> np.ndarray:
    """The PLATE-law block of a preloaded plate over ports of total area a_p."""
    b = new_block(FlowLaw.PLATE, a_p, D_port)
    b[P_B], b[P_A2] = passage_constants(a_p, mu, D_port, L_port, k)
    b[P_G] = k_p / (math.pi * D_seat)                   # a_p/a_t = G/(dp - dp_open)
    b[P_C1], b[P_C2] = C1, C2
    b[P_YDP] = a_p / k_p
    b[P_DPOPEN] = dp_open
    b[P_YMAX] = y_max
    b[P_RMIN] = a_p / (math.pi * D_seat * y_max)         # the stop: a_t no larger than pi D_seat y_max
    return b


@dataclass(frozen=True)
class CheckValve:
    """n_ports ports of diameter D_port (length L_port) under a plate of seat diameter D_seat.

    k_p is the plate's stiffness [N/m], dp_open its opening pressure [Pa], y_max its stop [m];
    k, C1, C2 the loss constants of (4.32), (4.39).

    Parameters
    ----------
    n_ports : float
        Number of ports.
    D_port : float
        Port diameter [m].
    L_port : float
        Port length [m].
    D_seat : float
        Seat diameter of the plate [m].
    k_p : float
        Plate stiffness [N/m].
    dp_open : float
        Opening pressure [Pa].
    y_max : float
        Lift stop [m].
    k : float
        Laminar correction of (4.32) (dimensionless).
    C1 : float
        Constant loss term (4.39) (dimensionless).
    C2 : float
        Area-ratio loss factor (4.39) (dimensionless).
    """
    n_ports: float
    D_port: float
    L_port: float
    D_seat: float
    k_p: float
    dp_open: float
    y_max: float
    k: float = 1.0
    C1: float = 1.5
    C2: float = 1.0

    @property
    def a_p(self) -> float:
        return port_area(self.n_ports, self.D_port)

    def block(self, mu: float) -> np.ndarray:
        """The passage block (flow law and its SI constants) the compiled flow functions read, at oil viscosity *mu*.

        Parameters
        ----------
        mu : float
            Dynamic viscosity of the oil [Pa*s].
        """
        return plate_block(self.a_p, self.D_port, self.L_port, self.D_seat, self.k_p, self.dp_open, self.y_max,
                           self.k, self.C1, self.C2, mu)
