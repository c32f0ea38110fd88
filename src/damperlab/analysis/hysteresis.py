"""Measures of a damper's hysteresis (issue 11): the force-velocity lag and the CVP loop width.

- :func:`lag_deg`: the phase of the force's fundamental behind the negated velocity's (the force of a
  damper opposes the velocity: F ~ -c v), over the last cycle of a full-stroke sine;
- :func:`loop_width`: at |v| = speed in rebound, the force while decelerating minus the force while
  accelerating, relative to their mean;

The look-up-table (PVP) damper against the physical damper on a road (Table 6.4) is
:func:`damperlab.vehicle.compare.ride_difference`.

``SWEEPS`` are the candidates of the study (scripts/hysteresis_study.py, README "Hysteresis").
"""
from __future__ import annotations

import math

import numpy as np

from ..excitation import Sine
from ..params.damper import default_amplitude
from ..params.schema import N_C
from ..solve import simulate

SWEEPS = {
    "f_v": (0.0, 0.02, 0.05, 0.10, 0.15),
    "V_r_dead": (5e-6, 15e-6, 40e-6, 80e-6),
    "beta_l": (0.5e9, 0.8e9, 1.5e9, 1.8e9),
    "n_c": (0.0, 10.0, 20.0, 30.0, float(N_C.max)),     # closed to fully open (the adjuster's range)
}
LABELS = {"f_v": "gas fraction f_v [%]", "V_r_dead": "dead volume V_r_dead [cm3]",
          "beta_l": "oil + tube modulus beta_l [GPa]", "n_c": "bleed n_c [clicks]"}
SCALE = {"f_v": 100.0, "V_r_dead": 1e6, "beta_l": 1e-9, "n_c": 1.0}


def lag_deg(p, freq: float = 1.0) -> float:
    """Phase lag [deg] of the force's fundamental behind -v, last of two full-stroke sine cycles.

    Parameters
    ----------
    p : DamperParams
        The damper set.
    freq : float
        Sine frequency [Hz] (full-stroke amplitude).
    """
    r = simulate(p, Sine(freq, default_amplitude(p), cycles=2)).last_cycle()
    w = 2 * math.pi * freq
    e = np.exp(-1j * w * r.t)
    f1 = np.trapezoid((r.F - r.F.mean()) * e, r.t)
    v1 = np.trapezoid(-r.v * e, r.t)
    return float(np.degrees(np.angle(v1 / f1)))


def loop_width(p, speed: float = 0.1, freq: float = 2.0) -> float:
    """(F_decelerating - F_accelerating) / mean at |v| = speed in rebound, full-stroke sine.

    Parameters
    ----------
    p : DamperParams
        The damper set.
    speed : float
        Rebound speed |v| at which the loop is measured [m/s].
    freq : float
        Sine frequency [Hz] (full-stroke amplitude).

    Returns
    -------
    float
        The loop width relative to the mean force there (fraction).
    """
    r = simulate(p, Sine(freq, default_amplitude(p), cycles=2)).last_cycle()
    dec = np.gradient(np.abs(r.v), r.t) < 0
    sel = (r.v < 0) & (np.abs(np.abs(r.v) - speed) < 0.01)
    fa, fd = r.F[sel & ~dec].mean(), r.F[sel & dec].mean()
    return float((fd - fa) / (0.5 * (fd + fa)))


__all__ = ["lag_deg", "loop_width", "SWEEPS", "LABELS", "SCALE"]
