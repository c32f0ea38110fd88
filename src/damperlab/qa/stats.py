"""Capability statistics of a batch (issue 26): mean, spread, Cp and Cpk per judged point, and the yield.

Textbook definitions (Montgomery, *Introduction to Statistical Quality Control*, Ch. 8), with the lower and
upper specification limits LSL, USL the band edges of the point::

    Cp  = (USL - LSL) / (6 sigma)
    Cpk = min(USL - mu, mu - LSL) / (3 sigma)

mu is the batch mean and sigma the *sample* standard deviation (ddof = 1, Bessel's correction) of the parts'
forces at the point. With fewer than two parts, or all parts equal (sigma = 0), Cp and Cpk are undefined and
given as None.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np


@dataclasses.dataclass(frozen=True)
class Capability:
    """Mean, sample standard deviation, Cp and Cpk of one point over a batch.

    Parameters
    ----------
    mean : float, optional
        Mean force [N]; None with no value.
    std : float, optional
        Sample standard deviation (ddof = 1) [N]; None with fewer than two values.
    cp : float, optional
        Process capability (USL - LSL) / (6 sigma); None when undefined.
    cpk : float, optional
        min(USL - mu, mu - LSL) / (3 sigma); None when undefined.
    n : int
        Number of values.
    """
    mean: float | None
    std: float | None
    cp: float | None
    cpk: float | None
    n: int


def capability(values: Sequence[float], lsl: float, usl: float) -> Capability:
    """Cp and Cpk of *values* against the limits *lsl*, *usl* (see the module docstring).

    Parameters
    ----------
    values : sequence of float
        The parts' forces at the point [N].
    lsl : float
        Lower specification limit [N].
    usl : float
        Upper specification limit [N].
    """
    a = np.asarray(values, dtype=float)
    n = int(a.size)
    if n == 0:
        return Capability(None, None, None, None, 0)
    mu = float(a.mean())
    if n < 2:
        return Capability(mu, None, None, None, n)
    sigma = float(a.std(ddof=1))
    if not sigma > 0:
        return Capability(mu, sigma, None, None, n)
    return Capability(mu, sigma, (usl - lsl) / (6.0 * sigma), min(usl - mu, mu - lsl) / (3.0 * sigma), n)


def batch_yield(passed: Sequence[bool]) -> float | None:
    """The fraction of parts that passed (None for no part).

    Parameters
    ----------
    passed : sequence of bool
        The verdict of each judged part.
    """
    return None if not passed else sum(bool(p) for p in passed) / len(passed)
