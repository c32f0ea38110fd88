"""Per-run estimation of the flow-resistance coefficients, (5.1)-(5.2) of Section 5.2.

The model is driven by the measured (filtered) rod position and its force is
fitted to the measured (filtered) force by bounded least squares
(``scipy.optimize.least_squares``), the flow law being the constant-coefficient
form (4.33), Q = a zeta sqrt(2/rho) sqrt(dp):

- stage 1 (bleed closed): x = (zeta_v_r, zeta_v_c), all four coefficients constant;
- stage 2 (bleed open): x = (zeta_b_r, zeta_b_c), the valves on their stage-1
  correlations (5.3)/(5.4) (``zeta_bleed`` mode of the model).

Only the constant-velocity parts of a smoothed-triangle stroke enter the cost
(Section 5.2: constant force, constant Reynolds number, constant shim lift);
the reversals, where a constant coefficient cannot hold, are left out. The
result carries the coefficients, their 95 % confidence intervals from the
Jacobian (covariance s^2 (J^T J)^-1, inflated by the residuals' correlation
time, since filtered noise is not white), and the run's Reynolds numbers (4.30),
shim lifts (B.6) and area ratios a_v/a_t,v (4.40) and a_b/a_t,b (4.36) on the
plateaus, the regressors of the correlation fits.

Any damper type: the coefficients a stage estimates are those its model declares
(``model.fit_stages``: the passages put on constant coefficients, e.g. the piston valves and
the bleed of the thesis' damper, the base valve of a twin-tube, the adjusters of a remote
reservoir); the regressors are recorded where the model records them (Re_*, y_*).

Speed: the constants record and the compiled trajectory are built once per run
(:class:`RunModel`); each cost evaluation only rewrites the coefficients' passage
blocks and calls the model's compiled RK4 kernel (Section 5.1, h <= the model's step),
whose output rows fall exactly on the measurement's samples.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from scipy import optimize, stats

from ..analysis.metrics import e_nrms, e_rms, within_stroke
from ..errors import CavitationWarning, DamperlabError, FitWarning, UnsteadyRunWarning
from ..errors import warn as raise_warning
from ..excitation import Trajectory
from ..measurements.filtering import THESIS_CUTOFF_HZ, THESIS_ORDER, filter_measurement
from ..models import model_of
from ..models.monotube_emulsion import MODEL as _EMULSION
from ..solve.kernels import NONFINITE, solver_kernels
from .correlations import covariance_factor

#: the thesis' damper: which coefficients each stage estimates, in the order of the optimiser's vector
STAGE_PARAMETERS = {name: tuple(st.coefficients) for name, st in _EMULSION.fit_stages.items()}
#: bounds of a coefficient: zeta = (sum of losses)^-1/2 and the exit loss alone is K = 1 (Table 4.1),
#: so zeta < 1; the lower bound keeps the flow law away from a closed passage
ZETA_BOUNDS = (1e-3, 1.5)
#: a sample belongs to a constant-velocity plateau when |v| is within this fraction of the plateau speed
PLATEAU_FRACTION = 0.9
#: samples this close to a plateau's ends are left out (the pressure settles within a few ms after a reversal ramp)
PLATEAU_EDGE_S = 0.01
#: position cut-off of the per-run fits: a triangle's plateaus hold nothing above a few Hz, and the LVDT noise the
#: filter passes enters the model's velocity and biases zeta (errors in variables: +0.4 % at 0.02 m/s with 50 Hz,
#: +0.04 % with 20 Hz, measured); the reversals it smears are cut from the cost with the plateau edges
FIT_POSITION_CUTOFF_HZ = 20.0
#: fewest plateau samples a direction needs for its coefficient
MIN_PLATEAU_SAMPLES = 40
#: a run whose fitted model's Re or shim lift spans more than this fraction of its median over a direction's
#: plateaus (5th to 95th percentile) is not in the steady state Section 5.2 assumes, and is warned about: measured
#: 3 % at most on the baseline's standard campaign, 10-19 % on tfx-modified's 0.23 and 0.3 m/s stage-1 runs, where
#: the rebound chamber nears 0 Pa in compression and the aerated oil expands (their zeta_v_c 4-7 % off the truth)
STEADY_SPREAD = 0.10
#: the thesis' damper: column name -> index of its record
COL = {name: i for i, name in enumerate(_EMULSION.columns)}


@dataclasses.dataclass(frozen=True)
class RunFit:
    """The estimate of one run: coefficients with 95 % CIs, and the run's regressors on its plateaus.

    Parameters
    ----------
    run : str
        Name of the run.
    role : str
        Its role (the fit stage).
    n_c : int
        Bleed needle setting [clicks].
    zeta : dict of str to float
        The fitted coefficients by name (dimensionless).
    ci95 : dict of str to float
        Half-widths of their 95 % confidence intervals (dimensionless).
    Re : dict of str to float
        Plateau medians of the Reynolds numbers (4.30) by passage: v_c, v_r, b_c, b_r (dimensionless).
    ratio : dict of str to float
        Area ratios by passage: a_v/a_t,v (4.40), a_b/a_t,b (4.36) (dimensionless).
    lift : dict of str to float
        Shim tip lift y (B.6) on the compression (c) and rebound (r) plateaus [m].
    speed : dict of str to float
        Plateau speed, compression (c) and rebound (r) [m/s].
    e_rms : float
        E_RMS (5.8) on the plateaus [N].
    e_nrms : float
        E_NRMS (5.7) on the plateaus (fraction).
    e_nrms_all : float
        E_NRMS (5.7) over the whole record, reversals included (fraction).
    n_samples : int
        Samples in the fit (the plateaus).
    n_eval : int
        Model evaluations the fit took.
    time_s : float
        Wall time of the fit [s].
    correlation_time : float
        Residual autocorrelation factor 1 + 2 sum rho_k applied to the covariance (dimensionless).
    warnings : tuple of str
        Warnings of the fit.
    """
    run: str
    role: str
    n_c: int
    zeta: dict[str, float]
    ci95: dict[str, float]             # half-widths of the 95 % confidence intervals
    Re: dict[str, float]               # v_c, v_r (stage 1 and 2), b_c, b_r (stage 2): plateau medians, (4.30)
    ratio: dict[str, float]            # v_c, v_r: a_v/a_t,v (4.40); b: a_b/a_t,b (4.36)
    lift: dict[str, float]             # c, r: shim tip lift y [m] (B.6)
    speed: dict[str, float]            # c, r: plateau speed [m/s]
    e_rms: float                       # (5.8) on the plateaus [N]
    e_nrms: float                      # (5.7) on the plateaus
    e_nrms_all: float                  # (5.7) over the whole record, reversals included
    n_samples: int
    n_eval: int
    time_s: float
    correlation_time: float            # residual autocorrelation factor applied to the covariance
    warnings: tuple[str, ...] = ()

    def rel_ci(self, name: str) -> float:
        """Half-width of the 95 % CI of coefficient *name* over its value.

        Parameters
        ----------
        name : str
            A coefficient of *zeta*.
        """
        return self.ci95[name] / self.zeta[name]


class RunModel:
    """The damper model of one run, prepared once: force on the measurement's samples for given coefficients.

    Parameters
    ----------
    params : DamperParams
        The damper.
    t : numpy.ndarray
        Sample times of the measurement [s], evenly spaced.
    x : numpy.ndarray
        Rod position that drives the model [m].
    stage : str
        The fit stage (a key of the type's ``fit_stages``, e.g. "valve", "bleed").
    label : str
        Name of the run, for messages.
    dt_max : float, optional
        Largest model step [s] (None: the type's default step); the step divides the sample interval.
    """

    def __init__(self, params, t: np.ndarray, x: np.ndarray, stage: str, *, label: str = "run",
                 dt_max: float | None = None):
        self.model = model_of(params)
        if stage not in self.model.fit_stages:
            raise DamperlabError(f"stage {stage!r} is unknown for a {self.model.type} damper; choose one of "
                                 f"{', '.join(self.model.fit_stages)}")
        self.stage = stage
        self.label = label
        dt_max = self.model.dt if dt_max is None else dt_max
        fs_dt = float(t[-1] - t[0]) / (t.size - 1)
        self.every = max(1, int(math.ceil(fs_dt / dt_max - 1e-9)))     # model steps per sample
        self.dt = fs_dt / self.every
        self.nsteps = (t.size - 1) * self.every
        self.passages = dict(self.model.fit_stages[stage].coefficients)
        self.const = self.model.constants(params, {name: 0.1 for name in self.passages})
        self.c = self.const.array
        self.kernels = solver_kernels(self.model)
        self.cp = Trajectory(t, x, label=label).compiled()
        self.y0 = np.array(self.model.initial_state(self.const, max(float(x[0]), 0.0)), dtype=float)
        self.out = np.zeros((t.size, len(self.model.columns)))
        self.col = {name: i for i, name in enumerate(self.model.columns)}
        self.cav = np.zeros(3)
        self.n_eval = 0

    def run(self, zetas) -> np.ndarray:
        """Model output rows (the model's columns) on the samples for the stage's coefficients *zetas*.

        Parameters
        ----------
        zetas : sequence of float
            The stage's coefficients, in the order of its passages (dimensionless).

        Returns
        -------
        numpy.ndarray
            Model output rows on the samples, one column per model output (SI units, e.g. ``F_N`` [N]).
        """
        for name, z in zip(self.names, zetas, strict=True):
            self.const.set_zeta(self.passages[name], float(z))
        self.cav[:] = (-1.0, 0.0, 0.0)
        status, rows, t_fail = self.kernels.rk4_kernel(self.c, self.cp.kind, self.cp.prm, self.cp.breaks,
                                                       self.cp.coefs, self.dt, self.nsteps, self.every,
                                                       self.y0.copy(), self.out, self.cav)
        self.n_eval += 1
        if status == NONFINITE:
            raise DamperlabError(f"run {self.label}: the model diverged at t = {t_fail:.4f} s with "
                                 f"{dict(zip(self.names, zetas, strict=True))}; the record may be too rough for h = {self.dt:g} s")
        return self.out[:rows]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.passages)


def plateau_masks(t: np.ndarray, v: np.ndarray, edge_s: float = PLATEAU_EDGE_S
                  ) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Masks of the compression (v > 0) and rebound (v < 0) constant-velocity plateaus and their speeds.

    *edge_s* is cut from both ends of every plateau.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s], evenly spaced.
    v : numpy.ndarray
        Rod velocity [m/s], positive in compression.
    edge_s : float
        Time cut from both ends of every plateau [s].

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, float, float)
        Compression mask, rebound mask, and the two plateau speeds [m/s].
    """
    masks, speeds = [], []
    fs = 1.0 / float(t[1] - t[0])
    edge = int(round(edge_s * fs))
    for sign in (1.0, -1.0):
        s = sign * v
        if not np.any(s > 0):
            masks.append(np.zeros(v.size, bool))
            speeds.append(0.0)
            continue
        vp = float(np.percentile(s[s > 0], 90))
        m = s >= PLATEAU_FRACTION * vp
        if edge > 0:        # erode: drop samples within `edge` of a plateau's end
            idx = np.flatnonzero(np.diff(np.concatenate([[0], m.astype(int), [0]])))
            m = np.zeros_like(m)
            for a, b in zip(idx[::2], idx[1::2], strict=True):
                if b - a > 2 * edge:
                    m[a + edge:b - edge] = True
        masks.append(m)
        speeds.append(float(np.median(s[m])) if m.any() else 0.0)
    return masks[0], masks[1], speeds[0], speeds[1]


def correlation_time(r: np.ndarray) -> float:
    """1 + 2 sum rho_k of the residual autocorrelation up to its first non-positive lag (>= 1).

    Filtered noise and model misfit are correlated from sample to sample, so
    the n residuals hold about n / (this factor) independent values.

    Parameters
    ----------
    r : numpy.ndarray
        Residuals of a fit (any unit).
    """
    r = r - r.mean()
    n = r.size
    if n < 8 or not np.any(r):
        return 1.0
    f = np.fft.rfft(r, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    acf /= acf[0]
    tau = 1.0
    for k in range(1, n // 2):
        if acf[k] <= 0.0:
            break
        tau += 2.0 * acf[k]
    return float(tau)


def _unsteady_plateaus(out: np.ndarray, mc: np.ndarray, mr: np.ndarray, name: str, stage: str = "valve",
                       COL: dict[str, int] | None = None) -> list[str]:
    """Warnings for plateaus over which the regressors of the fitted coefficient are not constant (Section 5.2).

    Stage 1 (valve): Re_v and the shim lift y, which set a_v/a_t,v; stage 2 (bleed): Re_b (a_b/a_t,b is fixed
    by n_c). The valves' Re in stage 2 is not checked: with the bleed open at low speed the valves pass almost
    nothing (Re of a few), whose relative drift means nothing for the bleed coefficient.
    """
    warnings: list[str] = []
    COL = COL if COL is not None else {n: i for i, n in enumerate(_EMULSION.columns)}
    for mask, d, what, other in ((mc, "c", "compression", "p_r"), (mr, "r", "rebound", "p_c")):
        cols = (((f"Re_v_{d}", f"Re_v_{d}"), (f"y_{d}_m", f"the shim lift y_{d}")) if stage == "valve"
                else ((f"Re_b_{d}", f"Re_b_{d}"),))
        for col, label in cols:
            if col not in COL or other + "_Pa" not in COL or not mask.any():
                continue
            vals = out[mask, COL[col]]
            med = float(np.median(vals))
            lo, hi = np.percentile(vals, [5, 95])
            if med > 0 and (hi - lo) / med > STEADY_SPREAD:
                warnings.append(raise_warning(f"run {name}: on its {what} plateaus {label} of the fitted model varies by "
                                f"{(hi - lo) / med:.0%} of its median ({lo:.3g} to {hi:.3g}; {other} falls to "
                                f"{out[mask, COL[other + '_Pa']].min() / 1e3:.0f} kPa), not the steady state Section "
                                "5.2 assumes: its constant coefficient is an average and may be biased; a slower run "
                                "(or a higher gas charge) avoids this", UnsteadyRunWarning))
                break
    return warnings


#: starting coefficients: the middle of what the thesis' correlations give over the rig's speeds; the bounded,
#: scaled optimiser converges from there in about 20 model runs (benchmarks/bench_fit.py)
START = {"valve": (0.15, 0.15), "bleed": (0.3, 0.3)}


def fit_run(params, measurement, stage: str, *, name: str | None = None, n_c: int | None = None,
            cutoff_hz: float = THESIS_CUTOFF_HZ, order: int = THESIS_ORDER,
            position_cutoff_hz: float = FIT_POSITION_CUTOFF_HZ, x0=None, xtol: float = 1e-6) -> RunFit:
    """Estimate the stage's two coefficients from one run (5.1)-(5.2).

    *params* is the damper; its n_c is set to the run's *n_c* (default: the
    measurement's metadata). For stage ``"bleed"`` the valve correlation
    constants of *params* must already be the stage-1 result.

    Parameters
    ----------
    params : DamperParams
        The damper (for stage "bleed": its valve constants already the stage-1 result).
    measurement : damperlab.measurements.Measurement
        A constant-velocity triangle run (Fig. 5.2).
    stage : str
        The fit stage (a key of the type's ``fit_stages``, e.g. "valve", "bleed").
    name : str, optional
        Name of the run (None: the measurement's label).
    n_c : int, optional
        Bleed needle setting of the run [clicks] (None: the measurement's metadata, else *params*).
    cutoff_hz : float
        Cut-off frequency of the force filter [Hz].
    order : int
        Order of the Butterworth filter.
    position_cutoff_hz : float
        Cut-off frequency of the position filter [Hz].
    x0 : sequence of float, optional
        Starting coefficients (None: the stage's start value).
    xtol : float
        Relative tolerance on the coefficients of the least-squares fit.
    """
    t0 = time.perf_counter()
    name = name or measurement.label
    mdl = model_of(params)
    if stage not in mdl.fit_stages:
        raise DamperlabError(f"stage {stage!r} is unknown for a {mdl.type} damper; choose one of "
                             f"{', '.join(mdl.fit_stages)}")
    setting = mdl.fit_stages[stage].setting
    p = params
    if setting is not None:
        key, must_open = setting
        if n_c is None:
            n_c = int(measurement.metadata.get(key, getattr(params, key)))
        number = list(mdl.fit_stages).index(stage) + 1
        what = mdl.fit_stages[stage].setting_label
        if not must_open and n_c != 0:
            raise DamperlabError(f"run {name}: stage {number} ({stage}) needs {what} closed, {key} = 0, not {n_c}")
        if must_open and n_c == 0:
            raise DamperlabError(f"run {name}: stage {number} ({stage}) needs {what} open, {key} > 0")
        p = params.replace(**{key: n_c}) if getattr(params, key) != n_c else params
    n_c = int(n_c or 0)
    rec = filter_measurement(measurement, cutoff_hz, order, position_cutoff_hz=position_cutoff_hz)
    x, warn = within_stroke(rec.x, p.x_max, f"run {name}")
    # a low-pass of cut-off f_c spreads a reversal over about 1/(2 f_c): cut that much more from the plateau ends
    mc, mr, vc, vr = plateau_masks(rec.t, rec.v, max(PLATEAU_EDGE_S, 0.5 / position_cutoff_hz))
    for mask, what in ((mc, "compression"), (mr, "rebound")):
        if mask.sum() < MIN_PLATEAU_SAMPLES:
            raise DamperlabError(f"run {name}: {int(mask.sum())} samples of constant-velocity {what} (at least "
                                 f"{MIN_PLATEAU_SAMPLES} needed); stroke it with a smoothed triangle of both "
                                 "directions (Fig. 5.2)")
    mask = mc | mr
    model = RunModel(p, rec.t, x, stage, label=name)
    F_meas = rec.F
    scale = float(np.ptp(F_meas[mask])) or 1.0

    def residual(z):
        return (model.run(z)[:, model.col["F_N"]] - F_meas)[mask] / scale

    start = np.array((mdl.fit_stages[stage].start,) * len(model.names) if x0 is None else x0, dtype=float)
    sol = optimize.least_squares(residual, start, bounds=ZETA_BOUNDS, x_scale=start, xtol=xtol, ftol=1e-10,
                                 diff_step=1e-4, method="trf")
    z = sol.x
    out = model.run(z).copy()
    r = sol.fun
    n, k = r.size, z.size
    tau = correlation_time(r)
    s2 = float(r @ r) / max(n - k, 1)
    J = sol.jac
    ci = stats.t.ppf(0.975, max(n / tau - k, 1.0)) * np.sqrt(s2 * tau * np.diag(covariance_factor(J, z)))
    warnings = list(warn)
    for i, nm in enumerate(model.names):
        if z[i] <= ZETA_BOUNDS[0] * 1.001 or z[i] >= ZETA_BOUNDS[1] * 0.999:
            warnings.append(raise_warning(f"run {name}: {nm} = {z[i]:.4g} sits on its bound {ZETA_BOUNDS}; the run does not "
                            "determine it", FitWarning))
    if model.cav[0] >= 0:
        warnings.append(raise_warning(f"run {name}: the fitted model cavitates at t = {model.cav[0]:.3f} s", CavitationWarning))
    COL = model.col
    warnings += _unsteady_plateaus(out, mc, mr, name, stage, COL)
    Fm = out[:, COL["F_N"]]
    derived = mdl.derived(p, mdl.constants(p)) if mdl.derived else {}
    Re: dict[str, float] = {}
    for passage in model.passages.values():
        col = f"Re_{passage}"
        d_mask = mc if passage.endswith("_c") else mr
        if col in COL:
            Re[passage] = float(np.median(out[d_mask, COL[col]]))
    for passage in ("v_c", "v_r"):              # the valves' Re in stage 2 too (the bleed regressions use them)
        if f"Re_{passage}" in COL and passage not in Re:
            Re[passage] = float(np.median(out[mc if passage == "v_c" else mr, COL[f"Re_{passage}"]]))
    y_c = float(np.median(out[mc, COL["y_c_m"]])) if "y_c_m" in COL else 0.0
    y_r = float(np.median(out[mr, COL["y_r_m"]])) if "y_r_m" in COL else 0.0
    ratio: dict[str, float] = {}
    for d, y in (("c", y_c), ("r", y_r)):
        if f"a_v_{d}" in derived:
            a_t = derived[f"frac_{d}"] * math.pi * derived[f"D_v_{d}"] * y
            ratio[f"v_{d}"] = derived[f"a_v_{d}"] / a_t if y > 0 else math.inf
    if stage == "bleed" and "a_b" in derived and derived.get("a_t_b", 0.0) > 0:
        ratio["b"] = float(derived["a_b"] / derived["a_t_b"])
    # the area ratio of every loss correlation the stage feeds, under the correlation's key (model.fit_stages)
    for coef, lc in mdl.fit_stages[stage].correlations.items():
        d_mask = mc if model.passages[coef].endswith("_c") else mr
        if lc.ratio[0] == "lift" and lc.ratio[4] in COL and lc.ratio[1] in derived:
            _, a_key, frac_key, dv_key, ycol = lc.ratio
            y = float(np.median(out[d_mask, COL[ycol]])) if d_mask.any() else 0.0
            a_t = derived.get(frac_key, 1.0) * math.pi * derived.get(dv_key, 0.0) * y
            ratio[lc.suffix] = float(derived[a_key] / a_t) if a_t > 0 else math.inf
        elif lc.ratio[0] == "throttle" and derived.get(lc.ratio[2], 0.0) > 0:
            ratio[lc.suffix] = float(derived[lc.ratio[1]] / derived[lc.ratio[2]])
    return RunFit(name, stage, int(n_c), dict(zip(model.names, map(float, z), strict=True)), dict(zip(model.names, map(float, ci), strict=True)),
                  Re, {k2: float(v) for k2, v in ratio.items()}, {"c": y_c, "r": y_r}, {"c": vc, "r": vr},
                  e_rms(F_meas[mask], Fm[mask]), e_nrms(F_meas[mask], Fm[mask]), e_nrms(F_meas, Fm),
                  int(mask.sum()), model.n_eval, time.perf_counter() - t0, tau, tuple(warnings))


def model_force(params, measurement, stage: str, zetas, *, position_cutoff_hz: float = FIT_POSITION_CUTOFF_HZ,
                cutoff_hz: float = THESIS_CUTOFF_HZ, order: int = THESIS_ORDER, n_c: int | None = None):
    """(t, filtered measured force, model force) of a run for given coefficients (for figures).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    measurement : damperlab.measurements.Measurement
        The run.
    stage : str
        The fit stage (a key of the type's ``fit_stages``).
    zetas : sequence of float
        The stage's coefficients (dimensionless).
    position_cutoff_hz : float
        Cut-off frequency of the position filter [Hz].
    cutoff_hz : float
        Cut-off frequency of the force filter [Hz].
    order : int
        Order of the Butterworth filter.
    n_c : int, optional
        The run's setting of the stage's adjuster [clicks] (None: the metadata's, else *params*').

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, numpy.ndarray, numpy.ndarray)
        Time [s], filtered position [m], filtered measured force [N] and model force [N].
    """
    setting = model_of(params).fit_stages[stage].setting if stage in model_of(params).fit_stages else None
    p = params
    if setting is not None:
        key = setting[0]
        if n_c is None:
            n_c = int(measurement.metadata.get(key, getattr(params, key)))
        p = params.replace(**{key: n_c})
    rec = filter_measurement(measurement, cutoff_hz, order, position_cutoff_hz=position_cutoff_hz)
    x, _ = within_stroke(rec.x, p.x_max, measurement.label)
    rm = RunModel(p, rec.t, x, stage, label=measurement.label)
    out = rm.run(zetas)
    return rec.t, rec.x, rec.F, out[:, rm.col["F_N"]].copy()


__all__ = ["RunFit", "RunModel", "fit_run", "plateau_masks", "correlation_time", "model_force", "STAGE_PARAMETERS"]
