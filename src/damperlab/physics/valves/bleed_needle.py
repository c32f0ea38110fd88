"""The bleed needle of Section 4.5 and Table 4.1: a cone in a bore, set in clicks (4.34)-(4.36)."""
from __future__ import annotations

# numba caches this module's compiled code keyed on this file alone: a change of the passage blocks
# (physics.valves.passage.BLOCK, 13 floats since issue 11's crossover) needs an edit here to rebuild it
import math
from dataclasses import dataclass

import numba
import numpy as np

from .._fast import FASTMATH
from .flow import flow_from_dp, passage_constants
from .passage import F_A2, F_AT, F_B, F_SK, FlowLaw, new_block


@dataclass(frozen=True)
class NeedleValve:
    """A needle of included cone angle theta in a bore D (length L), retracted clicks/clicks_per_turn * pitch.

    Throttle area (4.36) by :func:`needle_throttle_area`; loss (4.32) with sum K = C1 + C2 (a/a_t)^2 (4.36)
    and laminar correction k. At 0 clicks the needle is closed and the passage passes nothing.

    Parameters
    ----------
    D : float
        Bore diameter [m].
    L : float
        Bore length [m].
    theta : float
        Included cone angle of the needle [rad].
    pitch : float
        Thread pitch P [m per turn].
    clicks : float
        Clicks out from closed (0: closed, the passage passes nothing).
    k : float
        Laminar correction of (4.32) (dimensionless).
    C1 : float
        Constant loss term of (4.36) (dimensionless).
    C2 : float
        Area-ratio loss factor of (4.36) (dimensionless).
    clicks_per_turn : float
        Clicks per turn of the needle.
    """
    D: float
    L: float
    theta: float
    pitch: float
    clicks: float
    k: float
    C1: float
    C2: float
    clicks_per_turn: float = 12.0

    @property
    def area(self) -> float:
        return math.pi * self.D ** 2 / 4.0

    @property
    def throttle_area(self) -> float:
        return needle_throttle_area(self.clicks * 12.0 / self.clicks_per_turn, self.pitch, self.theta, self.D)

    def block(self, mu: float) -> np.ndarray:
        """The passage block (flow law and its SI constants) the compiled flow functions read, at oil viscosity *mu*.

        Parameters
        ----------
        mu : float
            Dynamic viscosity of the oil [Pa*s].
        """
        a, a_t = self.area, self.throttle_area
        if a_t <= 0.0:
            return new_block(FlowLaw.CLOSED, a, self.D)
        b = new_block(FlowLaw.FIXED, a, self.D)
        b[F_B], b[F_A2] = passage_constants(a, mu, self.D, self.L, self.k)
        b[F_SK] = bleed_loss_sum(a, a_t, self.C1, self.C2)
        b[F_AT] = min(a, a_t)                          # the geometric throttle, for the discharge coefficient
        return b


class BleedNeedle(NeedleValve):
    """The bleed needle of the thesis' damper (Table 4.1): 12 clicks a turn, 0 (closed) to 43 clicks.

    Its fields are those of :class:`NeedleValve` (documented there).
    """


def needle_throttle_area(n_c: float, pitch: float, theta: float, D_b: float) -> float:
    """Bleed-needle throttle area a_t,b of Table 4.1 / (4.36).

    The needle retracts z = n_c/12 * P (12 clicks a turn, Section 4.5); the
    annular gap is a_t,b = pi (D_b z tan(theta/2) - z^2 tan^2(theta/2)), which
    reaches the bore area a_b = pi D_b^2/4 when z tan(theta/2) = D_b/2; beyond
    that the bore limits the flow, so the area is capped at a_b.

    Parameters
    ----------
    n_c : float
        Clicks out from closed (12 a turn).
    pitch : float
        Thread pitch P [m per turn].
    theta : float
        Included cone angle of the needle [rad].
    D_b : float
        Bleed bore diameter [m].

    Returns
    -------
    float
        a_t,b [m^2].
    """
    z = n_c / 12.0 * pitch
    s = z * math.tan(theta / 2.0)
    if s >= D_b / 2.0:
        return math.pi * D_b ** 2 / 4.0
    return math.pi * (D_b * s - s * s)

def bleed_loss_sum(a_b: float, a_t_b: float, C1: float, C2: float) -> float:
    """sum K = C1 + C2 (a_b / a_t,b)^2 of (4.36); infinite for a closed needle.

    Parameters
    ----------
    a_b : float
        Bleed bore area [m^2].
    a_t_b : float
        Needle throttle area [m^2].
    C1 : float
        Constant loss term (dimensionless).
    C2 : float
        Area-ratio loss factor (dimensionless).
    """
    return math.inf if a_t_b <= 0.0 else C1 + C2 * (a_b / a_t_b) ** 2

@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def bleed_flow(dp: float, rho: float, mu: float, a_b: float, a_t_b: float, D_b: float, L_b: float,
               k: float, C1: float, C2: float) -> float:
    """Bleed flow (4.34)-(4.36): sum K = C1 + C2 (a_b / a_t,b)^2; a closed needle passes nothing.

    Parameters
    ----------
    dp : float
        Pressure drop [Pa].
    rho : float
        Density [kg/m^3].
    mu : float
        Dynamic viscosity [Pa*s].
    a_b : float
        Bleed bore area [m^2].
    a_t_b : float
        Needle throttle area [m^2] (0: closed).
    D_b : float
        Bleed bore diameter [m].
    L_b : float
        Bleed bore length [m].
    k : float
        Laminar correction of (4.32) (dimensionless).
    C1 : float
        Constant loss term (dimensionless).
    C2 : float
        Area-ratio loss factor (dimensionless).

    Returns
    -------
    float
        Bleed flow Q_b [m^3/s].
    """
    if dp <= 0.0 or a_t_b <= 0.0:
        return 0.0
    ratio = a_b / a_t_b
    return flow_from_dp(dp, a_b, rho, mu, D_b, L_b, k, C1 + C2 * ratio * ratio)
