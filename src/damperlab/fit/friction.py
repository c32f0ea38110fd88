"""Stage 0 of the estimation: seal and piston-band friction from low-speed runs, before the valves.

Friction (:func:`damperlab.models.piston_core.friction`) is the Coulomb + Stribeck + viscous curve
F_fr(v) = (F_f + (F_s - F_f) exp(-(v/v_s)^2)) + c_f v opposing the motion. On the constant-velocity plateaus
of a slow triangle run, half the difference of the rebound and compression plateau forces cancels the
gas force (it is even in v), and what remains is friction plus the hydraulic half-difference H(v), which
vanishes as v -> 0 while friction does not:

    D(v) = (F_reb(v) - F_comp(v)) / 2 = F_fr(v) + H(v).

H(v) is taken from the model with the friction switched off (the prior's loss constants: at the stage's
speeds of a few mm/s to 0.1 m/s the hydraulic part is small beside the friction), and the four friction
parameters are the least-squares fit of D_meas - H_model over the runs' plateaus (scipy least_squares,
bounded > 0). The valve and bleed stages that follow then run with this friction in the model; the
pipeline repeats stage 0 once with the fitted loss constants (:func:`fit_friction` with *params* the
stage-2 result), which removes the prior's share of H.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from scipy.optimize import least_squares

from ..errors import DamperlabError
from ..excitation import Trajectory
from ..measurements.filtering import filter_measurement
from ..solve import simulate
from .perrun import FIT_POSITION_CUTOFF_HZ, plateau_masks

#: plateau speed at or below which a run counts as a low-speed (friction) run [m/s]
FRICTION_MAX_SPEED = 0.1
FRICTION_KEYS = ("F_f", "F_s", "v_s", "c_f")


@dataclasses.dataclass(frozen=True)
class FrictionFit:
    """Friction parameters fitted to low-speed runs, with the data they were fitted to.

    Parameters
    ----------
    values : dict of str to float
        F_f [N], F_s [N], v_s [m/s], c_f [N*s/m].
    speeds : tuple of float
        Plateau speeds of the runs [m/s].
    measured : tuple of float
        Measured force half-difference D_meas per run [N].
    hydraulic : tuple of float
        The frictionless model's H_model per run [N].
    rms_N : float
        RMS of the fit's residual [N].
    """
    values: dict[str, float]             # F_f, F_s, v_s, c_f
    speeds: tuple[float, ...]            # plateau speeds of the runs [m/s]
    measured: tuple[float, ...]          # D_meas per run [N]
    hydraulic: tuple[float, ...]         # H_model per run [N]
    rms_N: float                         # RMS of the fit's residual [N]

    def curve(self, v: np.ndarray) -> np.ndarray:
        """The fitted friction force magnitude [N] at speeds *v* (:func:`friction_curve`).

        Parameters
        ----------
        v : numpy.ndarray
            Speed [m/s].
        """
        return friction_curve(np.asarray(v, float), **self.values)


def friction_curve(v: np.ndarray, F_f: float, F_s: float, v_s: float, c_f: float) -> np.ndarray:
    """|friction| at speed |v| >> v_f: F_f + (F_s - F_f) exp(-(v/v_s)^2) + c_f v.

    Parameters
    ----------
    v : numpy.ndarray
        Speed [m/s] (its magnitude is used).
    F_f : float
        Coulomb (sliding) friction force [N].
    F_s : float
        Static (breakaway) friction force [N].
    v_s : float
        Stribeck velocity [m/s].
    c_f : float
        Viscous friction coefficient [N*s/m].

    Returns
    -------
    numpy.ndarray
        Friction force magnitude [N].
    """
    v = np.abs(v)
    return F_f + (F_s - F_f) * np.exp(-(v / v_s) ** 2) + c_f * v


def _half_difference(t: np.ndarray, v: np.ndarray, F: np.ndarray) -> tuple[float, float]:
    mc, mr, vc, vr = plateau_masks(t, v)
    if not (mc.any() and mr.any()):
        raise DamperlabError("a friction run needs constant-speed plateaus in both directions (a triangle)")
    return 0.5 * (float(np.median(F[mr])) - float(np.median(F[mc]))), 0.5 * (vc + vr)


def fit_friction(params, measurements, settings=None, *, cutoff_hz: float = FIT_POSITION_CUTOFF_HZ) -> FrictionFit:
    """Friction parameters from low-speed triangle *measurements* of the damper *params* (module docstring).

    *settings*: the bleed setting n_c of each run (default: the set's own).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    measurements : sequence of damperlab.measurements.Measurement
        At least 4 low-speed triangle runs.
    settings : sequence of float, optional
        The bleed setting n_c of each run [clicks] (None: the set's own).
    cutoff_hz : float
        Cut-off frequency of the force and position filters [Hz].
    """
    if len(measurements) < 4:
        raise DamperlabError(f"the friction stage needs at least 4 low-speed triangle runs (4 parameters), "
                             f"got {len(measurements)}")
    frictionless = params.replace(F_f=0.0, F_s=0.0, c_f=0.0)
    speeds, meas, hyd = [], [], []
    settings = [None] * len(measurements) if settings is None else list(settings)
    for m, n_c in zip(measurements, settings, strict=True):
        rec = filter_measurement(m, cutoff_hz, position_cutoff_hz=cutoff_hz)
        d_meas, speed = _half_difference(rec.t, rec.v, rec.F)
        model = frictionless if n_c is None else frictionless.replace(n_c=float(n_c))
        res = simulate(model, Trajectory(rec.t, rec.x, label=getattr(m, "label", "run")), out_dt=None)
        F_model = np.interp(rec.t, res.t, res.F)
        mc, mr, _, _ = plateau_masks(rec.t, rec.v)
        d_model = 0.5 * (float(np.median(F_model[mr])) - float(np.median(F_model[mc])))
        speeds.append(speed)
        meas.append(d_meas)
        hyd.append(d_model)
    v = np.array(speeds)
    target = np.array(meas) - np.array(hyd)

    def resid(z: np.ndarray) -> np.ndarray:
        return friction_curve(v, z[0], z[1], z[2], z[3]) - target

    lo_v = max(float(v.min()) * 0.2, 1e-4)
    z0 = np.array([max(float(target.min()), 1.0), max(float(target.max()), 1.0), float(np.median(v)), 0.0])
    sol = least_squares(resid, z0, bounds=([0.0, 0.0, lo_v, 0.0], [np.inf, np.inf, 1.0, np.inf]),
                        x_scale=[50.0, 50.0, 0.01, 100.0])
    values = dict(zip(FRICTION_KEYS, map(float, sol.x), strict=True))
    return FrictionFit(values, tuple(speeds), tuple(meas), tuple(hyd), float(np.sqrt(np.mean(sol.fun ** 2))))


__all__ = ["FrictionFit", "fit_friction", "friction_curve", "FRICTION_MAX_SPEED", "FRICTION_KEYS"]
