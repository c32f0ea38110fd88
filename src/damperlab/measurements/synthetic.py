"""A synthetic rig: turn a model run into a rig-like measurement (for tests, demos and estimation).

The damper model is driven by the excitation; its force (4.5) and position
are sampled at the rig's rate and corrupted as the TU/e rig's sensors would
(Section 3.1): white noise on the load cell and on the LVDT, and optionally
the roughly 5 Hz oscillation seen on the measured force in Fig. 5.2. Every
record it makes says so: metadata ``synthetic: true`` and the noise settings.

The default sample rate and noise are the TU/e rig's (:mod:`damperlab.measurements.acquisition`, which says
why).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..conventions import Solver
from ..errors import DamperlabError, LimitWarning, warn
from ..models import model_of
from ..solve import default_dt, simulate
from .acquisition import DEFAULT_FORCE_NOISE_N, DEFAULT_POSITION_NOISE_M, DEFAULT_SAMPLE_RATE, LOAD_CELL_RANGE_N
from .measurement import Measurement


@dataclasses.dataclass(frozen=True)
class Disturbance:
    """A sinusoidal force disturbance, like the ~5 Hz wave on the measurement of Fig. 5.2.

    Parameters
    ----------
    amplitude_N : float
        Amplitude of the force wave [N].
    freq_hz : float
        Its frequency [Hz].
    phase_rad : float
        Its phase at t = 0 [rad].
    """
    amplitude_N: float = 25.0
    freq_hz: float = 5.0
    phase_rad: float = 0.0

    def __post_init__(self):
        for name in ("amplitude_N", "freq_hz", "phase_rad"):
            if not math.isfinite(getattr(self, name)):
                raise DamperlabError(f"disturbance {name} = {getattr(self, name)!r} must be a finite number")
        if self.freq_hz <= 0:
            raise DamperlabError(f"disturbance frequency {self.freq_hz!r} Hz must be > 0")

    def force(self, t: np.ndarray) -> np.ndarray:
        """The disturbance force amplitude_N sin(2 pi freq_hz t + phase_rad) [N] at times *t*.

        Parameters
        ----------
        t : array_like
            Times [s].
        """
        return self.amplitude_N * np.sin(2.0 * math.pi * self.freq_hz * np.asarray(t) + self.phase_rad)

    def describe(self) -> str:
        return f"{self.amplitude_N:g} N at {self.freq_hz:g} Hz"


def _disturbance(d) -> Disturbance | None:
    if d is None or d is False:
        return None
    if d is True:
        return Disturbance()
    if isinstance(d, Disturbance):
        return d
    if isinstance(d, (int, float)):
        return Disturbance(amplitude_N=float(d))
    raise DamperlabError(f"disturbance {d!r} must be None, True, an amplitude in N or a Disturbance")


def _non_negative(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value >= 0):
        raise DamperlabError(f"{name} = {value!r} must be a finite number >= 0")
    return value


def synthesize(params, excitation, *, sample_rate: float = DEFAULT_SAMPLE_RATE,
               force_noise_N: float = DEFAULT_FORCE_NOISE_N, position_noise_m: float = DEFAULT_POSITION_NOISE_M,
               disturbance=None, seed: int | None = 0, dt: float | None = None,
               solver: Solver = Solver.RK4) -> Measurement:
    """A rig-like :class:`Measurement` of the model *params* under *excitation*.

    *disturbance*: None, True (25 N at 5 Hz), an amplitude [N] at 5 Hz or a
    :class:`Disturbance`. *seed* makes the noise reproducible (None: fresh).

    Parameters
    ----------
    params : DamperParams
        The damper to simulate.
    excitation : damperlab.excitation.Excitation
        The motion of the rod.
    sample_rate : float
        Sampling rate of the record [Hz].
    force_noise_N : float
        RMS of the white load-cell noise [N].
    position_noise_m : float
        RMS of the white LVDT noise [m].
    disturbance : None, bool, float or Disturbance
        A sinusoidal force disturbance: None/False none, True 25 N at 5 Hz, an amplitude [N] at 5 Hz, or a
        :class:`Disturbance`.
    seed : int, optional
        Seed of the noise (None: fresh each time).
    dt : float, optional
        Step of the model [s] (None: the model's default step).
    solver : Solver
        Integrator of :func:`damperlab.simulate` ("rk4" or "rosenbrock").
    """

    def settings_of(p) -> dict[str, int]:
        return {k: int(getattr(p, k)) for k in model_of(p).settings}

    fs = float(sample_rate)
    if not (math.isfinite(fs) and fs > 0):
        raise DamperlabError(f"sample rate {sample_rate!r} Hz must be a finite number > 0")
    sig_F = _non_negative("force noise", force_noise_N)
    sig_x = _non_negative("position noise", position_noise_m)
    dist = _disturbance(disturbance)
    step = default_dt(params) if dt is None else float(dt)
    ratio = 1.0 / (fs * step)
    exact = abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1
    res = simulate(params, excitation, dt=step, out_dt=round(ratio) * step if exact else None, solver=solver)
    t = np.arange(int(math.floor(res.t[-1] * fs + 1e-6)) + 1) / fs
    if exact and res.t.size == t.size:
        x, F = res.x.copy(), res.F.copy()
    else:
        x, F = np.interp(t, res.t, res.x), np.interp(t, res.t, res.F)
    rng = np.random.default_rng(seed)
    x_meas = x + rng.normal(0.0, sig_x, t.size) if sig_x > 0 else x
    F_meas = F + rng.normal(0.0, sig_F, t.size) if sig_F > 0 else F
    if dist is not None:
        F_meas = F_meas + dist.force(t)
    meta = {"synthetic": True,
            "generator": "damperlab synthetic rig (model run plus sensor noise), not a measurement",
            "damper": params.name, "type": params.type, **settings_of(params), "excitation": res.excitation,
            "sample_rate_hz": fs, "force_noise_N": sig_F, "position_noise_m": sig_x,
            "disturbance": dist.describe() if dist else "none", "seed": "none" if seed is None else seed}
    period = getattr(excitation, "period", None)
    if period:
        meta["freq_hz"] = 1.0 / period
    warnings = list(res.warnings)
    peak = float(np.max(np.abs(F)))
    if peak > LOAD_CELL_RANGE_N:
        warnings.append(warn(f"the model force reaches {peak / 1e3:.1f} kN, beyond the +-10 kN load cell of the "
                        "TU/e rig (Section 3.1); a real rig could not measure it", LimitWarning))
    if warnings:
        meta["warnings"] = "; ".join(warnings)
    return Measurement(t, x_meas, F_meas, meta, None)
