"""Geometry of the valve ports that both the shim-stack mechanics and the valve laws need (Section 4.6).

A module of plain arithmetic: :mod:`damperlab.physics.shimstack` computes a set's k_s (B.6) with it without
loading the compiled valve laws, so ``damperlab params show`` stays free of numba.
"""
from __future__ import annotations

import math


def port_area(n_ports: float, D_port: float) -> float:
    """Total orifice area of the valve ports, a_v = n_v pi D_wp^2 / 4 (4.41).

    Parameters
    ----------
    n_ports : float
        Number of ports n_v.
    D_port : float
        Port diameter D_wp [m].

    Returns
    -------
    float
        a_v [m^2].
    """
    return n_ports * math.pi * D_port ** 2 / 4.0
