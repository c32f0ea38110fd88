"""Stage 0 with the chamber pressures: friction separated from every hydraulic loss (issue 11, part 5).

Why the force alone cannot do it. :mod:`damperlab.fit.friction` fits friction to the half-difference of the
rebound and compression plateau forces less the model's hydraulic share H(v). The viscous friction c_f v is
linear in speed, and so is every laminar loss: the bleed's Hagen-Poiseuille term k 64/Re L/D of (4.38) and
the valves' (whose k_v no rig speed identifies, Section 5.2). With the thesis' correlations those k are
fitted or held at a prior value, so H(v) carries an unknown linear term and c_f absorbs it: on the whole
campaign with the known truth (k x 0.7) c_f came out +118 % (benchmarks/fit_friction_campaign.py).

What separates it. The thesis' rig measures the chamber pressures as well as the force (p_r and p_c of
Section 5.4). The load cell measures (4.5) plus friction,

    F = p_r A_r - p_c A_c + p_0 A_rod + m_t g + F_fr(v),

so F - F_p(p_r, p_c) is the friction itself, whatever the valves and the bleed do, with no hydraulic constant
in it. :func:`friction_from_pressures` takes that difference on the constant-speed plateaus of slow triangles
(both directions: the median of -sign(v) F_fr per plateau) and fits the Coulomb + Stribeck + viscous curve of
:func:`~damperlab.fit.friction.friction_curve` to it by bounded least squares. The valve and bleed stages then
run with this friction fixed (``fit_campaign(..., friction=...)``), so the laminar k no longer trades against
c_f. :func:`synthesize_pressure_run` adds the two pressure channels (transducer noise, default 2 kPa RMS) to a
synthetic rig run of :func:`damperlab.fit.synth.synthesize_run`, for the campaigns with known truth.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.optimize import least_squares

from ..errors import DamperlabError
from ..models.piston_core import FRICTION_V_SMOOTH
from ..solve import simulate
from .friction import FRICTION_KEYS, FrictionFit, friction_curve
from .perrun import plateau_masks
from .synth import synthesize_run

#: RMS noise of a synthetic chamber-pressure transducer [Pa] (a 0-20 MPa sensor of 0.01 % FS)
PRESSURE_NOISE_PA = 2.0e3


@dataclasses.dataclass(frozen=True)
class PressureRun:
    """A rig run with the chamber pressures: time, position, velocity, force and p_r, p_c, all sampled alike.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    x : numpy.ndarray
        Rod position [m].
    v : numpy.ndarray
        Rod velocity [m/s].
    F : numpy.ndarray
        Force [N], negative in compression.
    p_r : numpy.ndarray
        Rebound-chamber pressure [Pa].
    p_c : numpy.ndarray
        Compression-chamber pressure [Pa].
    label : str
        Name of the run.
    """
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    F: np.ndarray
    p_r: np.ndarray
    p_c: np.ndarray
    label: str = "run"


def pressure_force(params, p_r: np.ndarray, p_c: np.ndarray) -> np.ndarray:
    """The hydraulic and static part of the measured force, (4.5): p_r A_r - p_c A_c + p_0 A_rod + m_t g.

    Parameters
    ----------
    params : DamperParams
        The damper set (D_c [m], D_rod [m], p_0 [Pa], m_t [kg], g [m/s^2]).
    p_r : numpy.ndarray
        Rebound-chamber pressure [Pa].
    p_c : numpy.ndarray
        Compression-chamber pressure [Pa].

    Returns
    -------
    numpy.ndarray
        Force [N].
    """
    a_c = math.pi * params.D_c ** 2 / 4
    a_rod = math.pi * params.D_rod ** 2 / 4
    return p_r * (a_c - a_rod) - p_c * a_c + params.p_0 * a_rod + params.m_t * params.g


def synthesize_pressure_run(params, spec, *, seed: int = 0, pressure_noise_Pa: float = PRESSURE_NOISE_PA,
                            **noise) -> PressureRun:
    """A synthetic rig run of *spec* with the chamber pressures recorded too (noise seeded by *seed*).

    Force and position are the synthetic rig's (:func:`damperlab.fit.synth.synthesize_run`, its noise); the
    pressures are the same model run's, interpolated onto the rig's samples, with Gaussian noise. The
    velocity is that of the noise-free commanded motion (a rig differentiates its filtered LVDT; the plateau
    medians below do not depend on it beyond the plateau masks).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    spec : damperlab.fit.RunSpec
        The run.
    seed : int
        Seed of the noise.
    pressure_noise_Pa : float
        RMS of the pressure noise [Pa].
    noise : Any
        Options of the synthetic rig: force_noise_N [N], position_noise_m [m], sample_rate [Hz], disturbance.
    """
    m = synthesize_run(params, spec, seed=seed, **noise)
    p = params.replace(n_c=float(spec.n_c))
    res = simulate(p, spec.excitation(), out_dt=5e-4)
    rng = np.random.default_rng(10_000 + seed)
    t = np.asarray(m.t, float)
    p_r = np.interp(t, res.t, res.p_r) + rng.normal(0.0, pressure_noise_Pa, t.size)
    p_c = np.interp(t, res.t, res.p_c) + rng.normal(0.0, pressure_noise_Pa, t.size)
    return PressureRun(t, np.asarray(m.x, float), np.interp(t, res.t, res.v), np.asarray(m.F, float), p_r, p_c,
                       spec.name)


def friction_from_pressures(params, runs) -> FrictionFit:
    """The four friction parameters from slow triangle runs with pressure channels (module docstring).

    *params* gives only the areas, p_0, m_t and g of (4.5); no loss constant enters.

    Parameters
    ----------
    params : DamperParams
        The damper set (its areas, p_0, m_t and g of (4.5)).
    runs : iterable of PressureRun
        At least 4 slow triangle runs with pressure channels.
    """
    runs = list(runs)
    if len(runs) < 4:
        raise DamperlabError(f"the friction stage needs at least 4 low-speed triangle runs (4 parameters), "
                             f"got {len(runs)}")
    speeds, levels = [], []
    for r in runs:
        f_fr = np.asarray(r.F) - pressure_force(params, np.asarray(r.p_r), np.asarray(r.p_c))
        mc, mr, vc, vr = plateau_masks(np.asarray(r.t), np.asarray(r.v))
        if not (mc.any() and mr.any()):
            raise DamperlabError(f"friction run {r.label}: needs constant-speed plateaus in both directions "
                                 "(a triangle)")
        # friction opposes the motion, F_fr = -sign(v) |F_fr(|v|)|: its size is -sign(v) F_fr on each plateau
        for mask, speed in ((mr, vr), (mc, vc)):
            sign = float(np.sign(np.median(np.asarray(r.v)[mask])))
            speeds.append(abs(float(speed)))
            levels.append(-sign * float(np.median(f_fr[mask])))
    v, target = np.array(speeds), np.array(levels)

    # the model's friction (models.piston_core.friction) smooths the sign over v_f = 1 mm/s: at the
    # slowest plateaus (2 mm/s: tanh 2 = 0.96) that is part of the curve, so the fit carries it too
    smooth = np.tanh(v / FRICTION_V_SMOOTH)

    def resid(z: np.ndarray) -> np.ndarray:
        return (friction_curve(v, z[0], z[1], z[2], 0.0) * smooth + z[3] * v) - target

    z0 = np.array([max(float(target.min()), 1.0), max(float(target.max()), 1.0), float(np.median(v)), 0.0])
    sol = least_squares(resid, z0, bounds=([0.0, 0.0, max(float(v.min()) * 0.2, 1e-4), 0.0],
                                           [np.inf, np.inf, 1.0, np.inf]), x_scale=[50.0, 50.0, 0.01, 100.0])
    values = dict(zip(FRICTION_KEYS, map(float, sol.x), strict=True))
    return FrictionFit(values, tuple(speeds), tuple(levels), tuple(0.0 for _ in speeds),
                       float(np.sqrt(np.mean(sol.fun ** 2))))


__all__ = ["PressureRun", "pressure_force", "synthesize_pressure_run", "friction_from_pressures",
           "PRESSURE_NOISE_PA"]
