"""The shim-stack valve of the piston (Section 4.6, Appendix B): Reynolds-dependent losses (4.37)-(4.41)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from .._fast import FASTMATH
from .flow import flow_from_dp, passage_constants, port_area
from .passage import P_A2, P_B, P_C1, P_C2, P_DPOPEN, P_G, P_RMIN, P_YDP, P_YMAX, FlowLaw, new_block


@dataclass(frozen=True)
class ShimStackValve:
    """A shim stack over n_ports orifices of diameter D_port and length L_port (the piston height).

    The stack lifts y = dp a_v / k_s (B.6) at its tip, opening the throttle a_t,v = frac pi D_v y (4.40)
    (frac: the share of the orifices it covers, 6/9 and 3/9 in the thesis); the loss is (4.32) with
    k the laminar correction and sum K = C1 + C2 (a_v/a_t,v)^2 (4.37)-(4.39); a_v = n_v pi D_wp^2 / 4 (4.41).

    Parameters
    ----------
    n_ports : float
        Number of ports n_v.
    D_port : float
        Port diameter D_wp [m].
    L_port : float
        Port length L_wp (the piston height) [m].
    D_v : float
        Shim diameter over the ports D_v [m].
    frac : float
        Share of the orifices the stack covers (dimensionless; 6/9 and 3/9 in the thesis).
    k_s : float
        Stack stiffness (B.6) [N/m].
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
    D_v: float
    frac: float
    k_s: float
    k: float
    C1: float
    C2: float

    @property
    def a_v(self) -> float:
        return port_area(self.n_ports, self.D_port)

    def block(self, mu: float) -> np.ndarray:
        """The passage block (flow law and its SI constants) the compiled flow functions read, at oil viscosity *mu*.

        Parameters
        ----------
        mu : float
            Dynamic viscosity of the oil [Pa*s].
        """
        a_v = self.a_v
        b = new_block(FlowLaw.SHIM, a_v, self.D_port)
        b[P_B], b[P_A2] = passage_constants(a_v, mu, self.D_port, self.L_port, self.k)
        b[P_G] = self.k_s / (self.frac * math.pi * self.D_v)
        b[P_C1], b[P_C2] = self.C1, self.C2
        b[P_YDP] = a_v / self.k_s                      # (B.6)
        b[P_DPOPEN], b[P_RMIN], b[P_YMAX] = 0.0, 0.0, math.inf
        return b


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def valve_loss_sum(dp: float, G: float, C1: float, C2: float) -> float:
    """sum K = C1 + C2 (a_v / a_t,v)^2 of (4.39).

    With y = dp a_v / k_s (B.6) and a_t,v = frac pi D_v y (4.40), the area ratio is
    a_v / a_t,v = k_s / (frac pi D_v dp) = G / dp, G = k_s / (frac pi D_v).

    Parameters
    ----------
    dp : float
        Pressure drop, > 0 [Pa].
    G : float
        k_s / (frac pi D_v) [Pa].
    C1 : float
        Constant loss term (dimensionless).
    C2 : float
        Area-ratio loss factor (dimensionless).
    """
    ratio = G / dp
    return C1 + C2 * ratio * ratio

@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def valve_flow(dp: float, rho: float, mu: float, a_v: float, D_wp: float, L_wp: float,
               D_v: float, frac: float, k_s: float, k: float, C1: float, C2: float) -> tuple[float, float]:
    """Shim-stack valve flow (4.37)-(4.41); returns (Q_v, tip lift y).

    y = dp a_v / k_s (B.6); throttle area a_t,v = frac * pi D_v y (4.40) with
    frac = 2/3 for compression and 1/3 for rebound in the thesis (the share of
    the orifices); sum K = C1 + C2 (a_v / a_t,v)^2 (4.39).

    Parameters
    ----------
    dp : float
        Pressure drop [Pa].
    rho : float
        Density [kg/m^3].
    mu : float
        Dynamic viscosity [Pa*s].
    a_v : float
        Port area a_v (4.41) [m^2].
    D_wp : float
        Port diameter [m].
    L_wp : float
        Port length [m].
    D_v : float
        Shim diameter over the ports [m].
    frac : float
        Share of the orifices the stack covers (dimensionless).
    k_s : float
        Stack stiffness [N/m].
    k : float
        Laminar correction (dimensionless).
    C1 : float
        Constant loss term (dimensionless).
    C2 : float
        Area-ratio loss factor (dimensionless).
    """
    if dp <= 0.0:
        return 0.0, 0.0
    y = dp * a_v / k_s
    sum_K = valve_loss_sum(dp, k_s / (frac * math.pi * D_v), C1, C2)
    return flow_from_dp(dp, a_v, rho, mu, D_wp, L_wp, k, sum_K), y
