"""Sign conventions of the outputs and the static gas force (Section 4.1, (4.5); Section 2.2.2).

Inside damperlab the load-cell force is negative in compression, as (4.5)
(``thesis``). Dyno software shows it positive in compression (``dyno``): with
the velocity positive in compression too, the CVP then lies in the first and
third quadrants. Only the sign of the force differs; x and v are the same.

The static gas force (the gas charge pushing the rod out, A_rod (p_gas - p_0))
shifts a whole CVP or PVP. Measured from a cycle it is the mean of the forces
at the two zero-velocity reversals, BDC and TDC: there the damping force is
zero and the gas force, linear in x to first order, averages to its
mid-stroke value.
"""
from __future__ import annotations

import numpy as np

from ..errors import DamperlabError

CONVENTIONS = ("thesis", "dyno")


def check_convention(name: str) -> str:
    if name not in CONVENTIONS:
        raise DamperlabError(f"--convention {name!r}: choose thesis (compression negative, as (4.5)) or dyno "
                             "(compression positive)")
    return name


def force_sign(convention: str) -> float:
    """+1 for the thesis' convention, -1 for the dyno's."""
    return -1.0 if check_convention(convention) == "dyno" else 1.0


def describe(convention: str) -> str:
    return ("force positive in compression, velocity positive in compression (dyno convention)"
            if convention == "dyno" else "force negative in compression, velocity positive in compression "
                                         "(the thesis' convention, (4.5))")


def static_gas_force(x: np.ndarray, F: np.ndarray) -> float:
    """The static gas force of one averaged cycle [N], the model's sign: the mean of the forces at the two
    zero-velocity reversals (the samples of least and largest x)."""
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    if x.size < 4 or not np.ptp(x) > 0:
        raise DamperlabError("the static gas force needs a cycle that moves")
    return 0.5 * (float(F[int(np.argmin(x))]) + float(F[int(np.argmax(x))]))
