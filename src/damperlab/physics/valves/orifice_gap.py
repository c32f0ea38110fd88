"""A physically bounded piston-valve law: the port orifice in series with the radial gap under the lifted shim.

The thesis' correlations (4.37)-(4.41) with the fitted (5.3)-(5.4) let the valve pass up to 1/sqrt(C2)
times what an ideal orifice of its shim gap would pass (an effective discharge coefficient of about 25
for the rebound valve): the lift term is a fit, not hydraulics. This law, ``loss_model = "orifice-gap"``,
builds the valve from two textbook restrictions in series, each with its own pressure drop:

1. **the ports** (n_v bores of diameter D_wp, length L_wp, total area a_v) as a sharp-edged orifice whose
   discharge coefficient depends on the Reynolds number Re = rho Q D_wp / (a_v mu). Merritt, *Hydraulic
   Control Systems* (Wiley 1967), Ch. 3 ("Fluid flow fundamentals", orifice flow): Cd -> Cd_inf = 0.61 at
   large Re and Cd = delta sqrt(Re), delta = 0.2, in the laminar limit (Wuest's result quoted there).
   The blend 1/Cd^2 = 1/Cd_inf^2 + 1/(delta^2 Re) keeps both limits and makes the drop a quadratic in Q,

       dp_port = rho Q^2 / (2 Cd_inf^2 a_v^2) + mu Q / (2 delta^2 a_v D_wp) + 32 mu L_wp Q / (a_v D_wp^2),

   the last term the Hagen-Poiseuille drop along the bores (the 64/Re L/D term of (4.32) with k = 1);
2. **the gap** of height y under the shim over the seat land of radial width w_land along the curtain
   perimeter s = pi D_v (the full circumference: the shim lifts all round): an orifice of area a_t = s y
   with discharge coefficient Cd_gap in series with the laminar film between parallel plates (Merritt, Ch. 3,
   flow between parallel plates: Q = s y^3 dp / (12 mu w)),

       dp_gap = rho Q^2 / (2 Cd_gap^2 a_t^2) + 12 mu w_land Q / (s y^3).

The lift follows the shim stack (B.6) with a preload (cracking pressure dp_pre: a dished seat or a
preload shim) and a stop y_max: y = clip((dp - dp_pre) a_v / k_s, 0, y_max); a stack with a crossover (ring)
shim lifts with a second, stiffer stage above its knee y_knee, y = y_knee + r (y_1 - y_knee) with
r = u2/u1 < 1 the stages' lift per pascal (:func:`damperlab.physics.shimstack_contact.two_stage_lift`). The total
dp = A Q^2 + B Q is solved for Q in the cancellation-free form Q = 2 dp / (B + sqrt(B^2 + 4 A dp)).

Limits (tested): y -> 0 closes the valve (Q -> 0, a_t -> 0 and the film term grows as 1/y^3);
y -> infinity leaves the orifice-limited flow Q = Cd(Re) a_v sqrt(2 dp / rho); and since every term adds
resistance, Q <= Cd_inf a_v sqrt(2 dp/rho) and Q <= Cd_gap a_t sqrt(2 dp/rho): the effective discharge
coefficient on the smaller geometric area, Q / (min(a_v, a_t) sqrt(2 dp / rho)), is at most
max(Cd_inf, Cd_gap) <= 1.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from .._fast import FASTMATH
from .flow import port_area
from .passage import (
    G_AQ,
    G_BV,
    G_INV2CDG2,
    G_KRATIO,
    G_LAM,
    G_PERIM,
    G_Y0,
    G_YDP,
    G_YKNEE,
    G_YMAX,
    FlowLaw,
    new_block,
    orifice_gap_flow,
)

MERRITT_CD_INF = 0.61     # sharp-edged orifice at large Re (Merritt 1967, Ch. 3)
MERRITT_DELTA = 0.2       # laminar orifice: Cd = delta sqrt(Re) (Merritt 1967, Ch. 3, after Wuest)


@dataclass(frozen=True)
class OrificeGapValve:
    """A shim valve on n_ports bores (D_port, L_port) lifting y = clip((dp - dp_pre) a_v / k_s, 0, y_max).

    D_v is the shim's outer (curtain) diameter, w_land the seat land width; Cd_inf, delta the port
    orifice's constants, Cd_gap the curtain's. See the module docstring for the law and its references.

    Parameters
    ----------
    n_ports : float
        Number of ports.
    D_port : float
        Port diameter [m].
    L_port : float
        Port length [m].
    D_v : float
        The shim's outer (curtain) diameter [m].
    k_s : float
        Stack stiffness (B.6) [N/m].
    Cd_inf : float
        Port orifice's turbulent discharge coefficient (dimensionless).
    delta : float
        Port orifice's laminar constant (dimensionless).
    Cd_gap : float
        Discharge coefficient of the curtain (dimensionless).
    w_land : float
        Seat land width [m].
    dp_pre : float
        Preload as an opening pressure [Pa].
    y_max : float
        Lift stop [m] (inf: none).
    y_knee : float
        Lift at which a crossover's gap closes [m] (:mod:`damperlab.physics.shimstack_contact`; inf: none).
    knee_ratio : float
        Second-stage lift per pascal over the first's (dimensionless; < 1: stiffer).
    """
    n_ports: float
    D_port: float
    L_port: float
    D_v: float
    k_s: float
    Cd_inf: float = MERRITT_CD_INF
    delta: float = MERRITT_DELTA
    Cd_gap: float = MERRITT_CD_INF
    w_land: float = 1.0e-3
    dp_pre: float = 0.0
    y_max: float = math.inf
    y_knee: float = math.inf         #: lift at which a crossover's gap closes (physics.shimstack_contact)
    knee_ratio: float = 1.0          #: second-stage lift per pascal over the first's (< 1: stiffer)

    @property
    def a_v(self) -> float:
        return port_area(self.n_ports, self.D_port)

    @property
    def perimeter(self) -> float:
        return math.pi * self.D_v

    def block(self, mu: float) -> np.ndarray:
        """The passage block (flow law and its SI constants) the compiled flow functions read, at oil viscosity *mu*.

        Parameters
        ----------
        mu : float
            Dynamic viscosity of the oil [Pa*s].
        """
        a = self.a_v
        b = new_block(FlowLaw.ORIFICE_GAP, a, self.D_port)
        b[G_BV] = mu / (2.0 * self.delta ** 2 * a * self.D_port) + 32.0 * mu * self.L_port / (a * self.D_port ** 2)
        b[G_AQ] = 1.0 / (2.0 * self.Cd_inf ** 2 * a * a)
        b[G_INV2CDG2] = 1.0 / (2.0 * self.Cd_gap ** 2)
        b[G_PERIM] = self.perimeter
        b[G_LAM] = 12.0 * mu * self.w_land / self.perimeter
        b[G_YDP] = a / self.k_s                          # (B.6)
        b[G_Y0] = self.dp_pre * a / self.k_s             # the preload as a lift offset
        b[G_YMAX] = self.y_max
        b[G_YKNEE] = self.y_knee
        b[G_KRATIO] = self.knee_ratio
        return b

    def flow(self, dp: float, rho: float, mu: float) -> tuple[float, float]:
        """(Q, y) at a pressure drop dp (for tests and design scripts).

        Parameters
        ----------
        dp : float
            Pressure drop [Pa].
        rho : float
            Oil density [kg/m^3].
        mu : float
            Dynamic viscosity [Pa*s].

        Returns
        -------
        (float, float)
            Flow Q [m^3/s] and shim lift y [m].
        """
        return _flow(dp, rho, self.block(mu))


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _flow(dp: float, rho: float, block: np.ndarray) -> tuple[float, float]:
    return orifice_gap_flow(dp, 1.0 / rho, block, 0)


__all__ = ["OrificeGapValve", "MERRITT_CD_INF", "MERRITT_DELTA"]
