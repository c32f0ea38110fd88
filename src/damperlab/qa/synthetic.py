"""Synthetic production runs (issue 26): a damper set simulated as the rig would test it, for spec-from, the
tests, the demo and the benchmark.

:func:`sine_run` is one test sine of the spec at a peak speed (synthetic rig, :func:`damperlab.measurements.synthetic.
synthesize`, with sensor noise); :func:`design_points` the noise-free points of a damper set as a part of that set
would be judged (what ``damperlab qa spec-from`` writes as targets); :func:`write_batch` a batch of parts whose
shim-stack stiffness (k_s_c, k_s_r, (B.6)) and bleed diameter (D_b, (4.34)) are scattered around the set's
nominal values, a folder per part.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..excitation import Sine
from ..measurements.acquisition import DEFAULT_FORCE_NOISE_N, DEFAULT_POSITION_NOISE_M
from ..measurements.measurement import Measurement
from ..measurements.synthetic import synthesize
from ..measurements.tables import write_table
from ..params import DamperParams
from .judge import RunPoint, cycle_points
from .spec import Gas


def sine_freq(v_mps: float, amplitude_m: float) -> float:
    """The frequency [Hz] of a sine of *amplitude_m* whose peak speed is *v_mps*: f = v / (2 pi A).

    Parameters
    ----------
    v_mps : float
        Peak rod speed [m/s].
    amplitude_m : float
        Sine amplitude [m].
    """
    return v_mps / (2.0 * math.pi * amplitude_m)


def sine_run(params: DamperParams, v_mps: float, amplitude_m: float, cycles: int, *, seed: int | None = 0,
             force_noise_N: float = DEFAULT_FORCE_NOISE_N, position_noise_m: float = DEFAULT_POSITION_NOISE_M
             ) -> Measurement:
    """A synthetic test sine of peak speed *v_mps*: *cycles* + 1 cycles (the first carries the start-up).

    Parameters
    ----------
    params : DamperParams
        The damper.
    v_mps : float
        Peak rod speed [m/s].
    amplitude_m : float
        Sine amplitude [m].
    cycles : int
        Cycles that will be averaged.
    seed : int, optional
        Noise seed.
    force_noise_N : float
        Load-cell noise [N RMS].
    position_noise_m : float
        LVDT noise [m RMS].
    """
    return synthesize(params, Sine(sine_freq(v_mps, amplitude_m), amplitude_m, cycles=float(cycles + 1)),
                      seed=seed, force_noise_N=force_noise_N, position_noise_m=position_noise_m)


def design_points(params: DamperParams, velocities: Sequence[float], amplitude_m: float, *, cycles: int = 3,
                  gas: Gas = Gas.SUBTRACT) -> list[RunPoint]:
    """The points of *params* at each peak speed as a part of that design is judged: a noise-free synthetic sine
    per speed, processed by :func:`damperlab.qa.judge.cycle_points` (the design's PVP at the spec's stroke).

    Parameters
    ----------
    params : DamperParams
        The design.
    velocities : sequence of float
        Peak speeds [m/s].
    amplitude_m : float
        Sine amplitude of the test stroke [m].
    cycles : int
        Cycles averaged.
    gas : Gas
        Gas handling.
    """
    out: list[RunPoint] = []
    for v in velocities:
        if not (math.isfinite(v) and v > 0):
            raise DamperlabError(f"--velocities: {v!r} m/s must be a finite number > 0")
        m = sine_run(params, v, amplitude_m, cycles, force_noise_N=0.0, position_noise_m=0.0)
        pts, _ = cycle_points(m, cycles, gas)
        out += pts
    return out


def stiffness_form(params: DamperParams) -> DamperParams:
    """*params* with its shim stacks replaced by their stiffness k_s_c, k_s_r ((B.6)): the form whose stiffness
    :func:`scattered` varies, and so the nominal design of a synthetic batch.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    """
    return params.replace(k_s_c=params.k_s_c, k_s_r=params.k_s_r)


@dataclasses.dataclass(frozen=True)
class SyntheticPart:
    """One synthetic part of :func:`write_batch`.

    Parameters
    ----------
    serial : str
        Its serial (its folder's name).
    overrides : dict
        The damper values it was made with (k_s_c, k_s_r [N/m], D_b [m]).
    runs : tuple of pathlib.Path
        Its run files, one per speed.
    """
    serial: str
    overrides: dict[str, float]
    runs: tuple[Path, ...]


def scattered(params: DamperParams, n: int, *, stack_sd: float = 0.08, bleed_sd: float = 0.03,
              seed: int = 0) -> list[dict[str, float]]:
    """*n* sets of overrides: k_s_c, k_s_r and D_b each times a normal factor 1 + sd N(0, 1) (clipped at 0.5).

    Giving k_s_c and k_s_r replaces the set's stacks by those stiffnesses, so the nominal of such a batch is
    :func:`stiffness_form` of *params*.

    Parameters
    ----------
    params : DamperParams
        The nominal damper.
    n : int
        Number of parts.
    stack_sd : float
        Relative standard deviation of the stack stiffnesses.
    bleed_sd : float
        Relative standard deviation of the bleed diameter.
    seed : int
        Seed of the scatter.
    """
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        f = np.maximum(0.5, 1.0 + rng.normal(0.0, 1.0, 3) * np.array([stack_sd, stack_sd, bleed_sd]))
        out.append({"k_s_c": float(params.k_s_c * f[0]), "k_s_r": float(params.k_s_r * f[1]),
                    "D_b": float(params.D_b * f[2])})
    return out


def write_batch(folder: str | Path, params: DamperParams, velocities: Sequence[float], amplitude_m: float, *,
                cycles: int = 3, overrides: Sequence[dict[str, float]] = (), temperature_C: float = 25.0,
                seed: int = 0, prefix: str = "SN") -> list[SyntheticPart]:
    """Write a batch of synthetic parts into *folder*: ``folder/SN0001/v0.262.csv`` (+ sidecar) per part and speed,
    each run with a constant temperature channel and its serial in the sidecar's metadata.

    Parameters
    ----------
    folder : str or pathlib.Path
        The batch folder (created).
    params : DamperParams
        The nominal damper.
    velocities : sequence of float
        Peak speeds of the test [m/s].
    amplitude_m : float
        Sine amplitude [m].
    cycles : int
        Cycles averaged by the spec (each run has one more).
    overrides : sequence of dict
        One set of damper values per part (:func:`scattered`).
    temperature_C : float
        The runs' temperature [degC].
    seed : int
        Seed of the sensor noise (run k of the batch uses seed + k).
    prefix : str
        Serial prefix.
    """
    root = Path(folder)
    parts = []
    k = 0
    for i, over in enumerate(overrides):
        serial = f"{prefix}{i + 1:04d}"
        p = params.replace(**over) if over else params
        runs = []
        (root / serial).mkdir(parents=True, exist_ok=True)
        for v in velocities:
            m = sine_run(p, v, amplitude_m, cycles, seed=seed + k)
            k += 1
            meta: dict[str, Any] = {**m.metadata, "serial": serial, "part_values": dict(over)}
            path = root / serial / f"v{v:.4g}.csv"
            write_table(path, {"t_s": m.t, "x_m": m.x, "F_N": m.F,
                               "temperature_C": np.full(m.t.size, float(temperature_C))}, meta)
            runs.append(path)
        parts.append(SyntheticPart(serial, dict(over), tuple(runs)))
    return parts
