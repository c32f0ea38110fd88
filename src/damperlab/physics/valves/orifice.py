"""A fixed orifice with a constant resistance coefficient, Q = a zeta sqrt(2 dp / rho) (4.33).

The flow law of the per-run estimation of Section 5.2: a fit puts a passage on a fixed orifice of its
own area and estimates zeta. Also a plain fixed restriction in a model (a hose, a drilled passage).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .flow import constant_zeta_flow
from .passage import zeta_block


@dataclass(frozen=True)
class FixedOrifice:
    """An orifice of area *area* (hydraulic diameter *D*) with constant coefficient *zeta* (4.33).

    Parameters
    ----------
    area : float
        Orifice area [m^2].
    D : float
        Hydraulic diameter [m].
    zeta : float
        Flow resistance coefficient of (4.33) (dimensionless).
    """
    area: float
    D: float
    zeta: float

    @classmethod
    def of_diameter(cls, D: float, zeta: float) -> FixedOrifice:
        """A round orifice of diameter *D* (area pi D^2 / 4) with coefficient *zeta*.

        Parameters
        ----------
        D : float
            Diameter [m].
        zeta : float
            Flow resistance coefficient of (4.33) (dimensionless).
        """
        return cls(math.pi * D * D / 4.0, D, zeta)

    def block(self, mu: float) -> np.ndarray:
        """The passage block (flow law and its SI constants) the compiled flow functions read, at oil viscosity *mu*.

        Parameters
        ----------
        mu : float
            Dynamic viscosity of the oil [Pa*s].
        """
        return zeta_block(self.area, self.D, self.zeta)


__all__ = ["FixedOrifice", "constant_zeta_flow"]
