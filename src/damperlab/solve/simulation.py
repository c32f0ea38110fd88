""":func:`simulate`: solving the damper ODE of any damper model with a compiled solver, into a :class:`SimResult`.

Solvers are registered in ``SOLVERS`` (:class:`damperlab.conventions.Solver` -> :class:`SolverInfo`); an
unknown name is refused with the list of known ones. :mod:`damperlab.solve` re-exports the public names.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from .._check import is_number, number, one_of, text
from ..conventions import Solver, choose
from ..errors import (
    ArgumentTypeError,
    CavitationWarning,
    DamperlabError,
    DischargeCoefficientWarning,
    IntegrationWarning,
    OverPressureWarning,
    ShimLiftWarning,
    SolverBudgetError,
    warn_all,
)
from ..excitation import Excitation
from ..models import Constants, DamperModel, model_of
from ..outputs import current_command
from ..params import DamperParams
from ..physics.shimstack import lift_warning, stress_columns
from .kernels import NONFINITE, STEP_TOO_SMALL, TOO_MANY_STEPS, solver_kernels
from .result import SimResult


@dataclass(frozen=True)
class SolverInfo:
    """A solver :func:`simulate` offers.

    Parameters
    ----------
    name : Solver
        Its name, as ``simulate(..., solver=name)`` and ``--solver`` take it.
    description : str
        What it is, in one line.
    adaptive : bool
        Whether it adapts its step (``rtol``, ``atol``) or keeps ``dt``.
    """
    name: Solver
    description: str
    adaptive: bool


SOLVERS: dict[Solver, SolverInfo] = {
    Solver.RK4: SolverInfo(Solver.RK4, "fixed-step 4th-order Runge-Kutta, Section 5.1 (default h = 1e-4 s)", False),
    Solver.ROSENBROCK: SolverInfo(Solver.ROSENBROCK, "adaptive L-stable Rosenbrock-W 2(3) (ode23s), Section 7.2", True),
}

DEFAULT_DT = 1e-4            # Section 5.1
#: adaptive solver: the force within 1.5e-4 NRMS of RK4 at h = 1e-6 s on tfx-baseline-thesis, 10 cycles at 1 Hz
#: (benchmarks/bench_model.py); on every bundled set at both ends of every adjuster, against RK4 at h = 1e-5 s, at
#: most 3.1e-4 at 1 Hz full stroke and 3.9e-3 at 1 m/s (tfx-modified, whose cavitating chamber's void collapses
#: 0.1 ms apart; benchmarks/check_rosenbrock.py, issue 23)
DEFAULT_RTOL = 1e-3
DEFAULT_ATOL = 100.0         # Pa
MIN_STEPS_PER_PERIOD = 50    # RK4 steps per excitation period below which a run is refused as unresolved
MAX_EVENTS = 4096            # valve-switching events the adaptive solver keeps (it locates every one); 0: off
#: the adaptive solver's budgets (simulate's min_step, max_steps, max_wall_s), past which it stops with a
#: SolverBudgetError naming the set, the time reached and what to try, instead of running on without end:
#: the smallest step [s]: the floor the kernel always had; the bundled sets at every adjuster's extreme under a
#: 1 m/s sine take no step below 7e-6 s (measured over one cycle), so only a discontinuity the error estimate
#: cannot step over comes near it
DEFAULT_MIN_STEP = 1e-12
#: the tried (accepted + rejected) steps of one run: the same runs take 130 to 4,900 a cycle, so 1e7 is two
#: thousand cycles of the stiffest; a run that needs more is stalled
DEFAULT_MAX_STEPS = 10_000_000
#: the wall-clock time [s] one run may take, kernel compilation excluded (checked between slices of SLICE_STEPS)
DEFAULT_MAX_WALL_S = 300.0
SLICE_STEPS = 20_000        # tried steps between two looks at the wall clock (about 0.1 s of compiled work)


def default_dt(params) -> float:
    """The RK4 step of *params*' damper type (1e-4 s for the thesis' damper, Section 5.1).

    Where the damper is stiff at that step (an open bleed between compressible chambers is a fast mode near
    every velocity reversal), the RK4 kernel takes shorter substeps there by itself (solver_kernels.tmpl).

    Parameters
    ----------
    params : DamperParams
        The damper.

    Returns
    -------
    float
        The step [s].
    """
    return float(model_of(params).dt)


def zeta_option(model, zeta=None, zeta_bleed=None) -> dict[str, float] | None:
    """Constant coefficients (4.33) as ``{name: zeta}``.

    *zeta* is a mapping of the model's coefficient names (``{"zeta_v_r": 0.1, ...}``, see
    ``model.fit_stages``); for the emulsion mono-tube also the tuple (zeta_b_r, zeta_b_c, zeta_v_r, zeta_v_c)
    of the thesis' order, and *zeta_bleed* = (zeta_b_r, zeta_b_c) (stage 2 of Section 5.2).

    Parameters
    ----------
    model : DamperModel
        The damper model (:func:`damperlab.models.model_of`), which names its coefficients.
    zeta : mapping or sequence of float, optional
        All constant coefficients [-], >= 0.
    zeta_bleed : sequence of float, optional
        The bleed's two coefficients (zeta_b_r, zeta_b_c) [-], >= 0.

    Returns
    -------
    dict[str, float] or None
        Coefficient name -> value; None when neither is given.
    """
    if zeta is not None and zeta_bleed is not None:
        raise DamperlabError("give either zeta (all four coefficients) or zeta_bleed, not both")
    out: dict[str, float] = {}
    for given, names in ((zeta, ("zeta_b_r", "zeta_b_c", "zeta_v_r", "zeta_v_c")), (zeta_bleed, ("zeta_b_r", "zeta_b_c"))):
        if given is None:
            continue
        if not hasattr(given, "items"):
            if len(given) != len(names) or not all(is_number(z) and math.isfinite(z) and z >= 0
                                                    for z in given):
                raise DamperlabError(f"zeta = {given!r}: expected {len(names)} finite coefficients >= 0 "
                                     f"({', '.join(names)})")
            given = dict(zip(names, given, strict=True))
        for k, z in given.items():
            if not (is_number(z) and math.isfinite(z) and z >= 0):
                raise DamperlabError(f"{k} = {z!r}: a flow coefficient must be a finite number >= 0")
            model.coefficient_passage(k)
            out[k] = float(z)
    return out or None


def simulate(params, excitation: Excitation, *, dt: float | None = None, solver: Solver | str = Solver.RK4,
             out_dt: float | None = None, zeta=None, zeta_bleed=None, rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
             constants: Constants | None = None, label: str = "", min_step: float = DEFAULT_MIN_STEP,
             max_steps: int = DEFAULT_MAX_STEPS, max_wall_s: float = DEFAULT_MAX_WALL_S) -> SimResult:
    """Simulate the damper *params* (any damper type) under *excitation* from rest.

    The run starts at rest at x(0) in the model's static equilibrium (for the mono-tube at x = 0:
    p_r = p_c = p_gas0). *dt* is the RK4 step (default: the model's, 1e-4 s for the thesis' damper,
    Section 5.1); *out_dt* the spacing of the output samples (default: every step for RK4, 1e-4 s for
    the adaptive solver). *zeta* selects constant flow-resistance coefficients (4.33), see
    :func:`zeta_option`. *constants* passes a prepared :class:`~damperlab.models.Constants` record
    (then *zeta* is ignored).

    Parameters
    ----------
    params : DamperParams
        The damper (:func:`damperlab.load_damper`), SI units.
    excitation : Excitation
        The imposed rod motion: :class:`~damperlab.Sine`, :class:`~damperlab.Triangle`,
        :class:`~damperlab.Step` or :class:`~damperlab.Trajectory` (positions in m from full extension).
    dt : float, optional
        RK4 step [s] (default: the model's, 1e-4 s for the thesis' damper, Section 5.1); the
        adaptive solver's first step.
    solver : Solver or str
        ``"rk4"`` (fixed step, as the thesis) or ``"rosenbrock"`` (adaptive, stiff), see ``SOLVERS``: a
        :class:`damperlab.conventions.Solver` member or its string.
    out_dt : float, optional
        Spacing of the output samples [s] (default: every step for RK4, 1e-4 s for the adaptive solver).
    zeta : mapping or sequence of float, optional
        Constant flow-resistance coefficients (4.33) [-] instead of the correlations, see :func:`zeta_option`.
    zeta_bleed : sequence of float, optional
        Constant bleed coefficients (zeta_b_r, zeta_b_c) [-] only (stage 2 of Section 5.2).
    rtol : float
        Relative tolerance of the adaptive solver [-].
    atol : float
        Absolute tolerance of the adaptive solver on the pressures [Pa].
    constants : Constants, optional
        A prepared constants record of *params* (then *zeta* is ignored).
    label : str
        A name for the run in results and messages.
    min_step : float
        The adaptive solver's smallest step [s] (default ``DEFAULT_MIN_STEP``, 1e-12 s).
    max_steps : int
        The adaptive solver's budget of tried (accepted and rejected) steps (default ``DEFAULT_MAX_STEPS``, 1e7).
    max_wall_s : float
        The adaptive solver's budget of wall-clock time [s] (default ``DEFAULT_MAX_WALL_S``, 300 s).

    Returns
    -------
    SimResult
        Time histories in SI units (t_s, x_m, v_mps, a_mps2, F_N, the chamber pressures, ...).

    Raises
    ------
    SolverBudgetError
        The adaptive solver reached *min_step*, *max_steps* or *max_wall_s* before the end of the run.
    """
    _check_arguments(params, excitation, dt=dt, solver=solver, out_dt=out_dt, rtol=rtol, atol=atol, label=label,
                     zeta=zeta, zeta_bleed=zeta_bleed, constants=constants, min_step=min_step, max_steps=max_steps,
                     max_wall_s=max_wall_s)
    solver = choose(Solver, solver, "simulate: solver")
    model = model_of(params)
    dt = number("simulate", "dt", model.dt if dt is None else dt, positive=True)
    exc = excitation.resolved(params.x_max)
    if out_dt is not None:
        out_dt = number("simulate", "out_dt", out_dt)
    if out_dt is not None and not (math.isfinite(out_dt) and 0 < out_dt <= exc.duration):
        raise DamperlabError(f"out_dt = {out_dt!r} s must be a finite number > 0 and at most the run's "
                             f"duration {exc.duration:g} s")
    exc.check_stroke(params.x_max)
    scale = getattr(exc, "period", None) or exc.duration
    if solver is Solver.RK4 and dt > scale / MIN_STEPS_PER_PERIOD:
        raise DamperlabError(f"dt = {dt:g} s is too coarse for {exc.describe()}: RK4 needs at least "
                             f"{MIN_STEPS_PER_PERIOD} steps per period (or per run), dt <= {scale / MIN_STEPS_PER_PERIOD:.3g} s; "
                             f"Section 5.1 uses 1e-4 s")
    const = model.constants(params, zeta_option(model, zeta, zeta_bleed)) if constants is None else constants
    c = const.array
    kernels = solver_kernels(model)
    cp = exc.compiled()
    x0 = float(exc.position(0.0)[0])
    y = np.array(model.initial_state(const, max(x0, 0.0)), dtype=float)
    cav = np.array([-1.0, 0.0, 0.0])
    duration = exc.duration
    ncol = len(model.columns)
    if SOLVERS[solver].adaptive:
        out_dt = 1e-4 if out_dt is None else out_dt
        n_out = int(round(duration / out_dt)) + 1
        _check_output_size(n_out, duration, out_dt)
        out = np.zeros((n_out, ncol))
        h_max = 1e-2                 # s; keeps the step within a few percent of a 2 Hz period
        atol_s = np.array(model.state_atol, dtype=float) * (atol / DEFAULT_ATOL)
        run = kernels.new_run(h_max)
        events = np.zeros(1 + 2 * MAX_EVENTS if MAX_EVENTS else 0)
        scale_s = np.array(model.state_scale, dtype=float)
        positive = np.array(model.state_positive, dtype=np.bool_)
        kernels.rosenbrock_steps(c, cp.kind, cp.prm, cp.breaks, cp.coefs, duration, out_dt, rtol, atol_s, scale_s,
                                 positive, h_max, float(min_step), y, out, cav, int(max_steps), events, run, 0)
        t0 = time.perf_counter()     # after the call above, which takes no step: it loads (or compiles) the kernel
        while True:                  # in slices, so that the wall clock is looked at between them
            status = kernels.rosenbrock_steps(c, cp.kind, cp.prm, cp.breaks, cp.coefs, duration, out_dt, rtol, atol_s,
                                              scale_s, positive, h_max, float(min_step), y, out, cav, int(max_steps),
                                              events, run, SLICE_STEPS)
            if status != kernels.PAUSED or time.perf_counter() - t0 > max_wall_s:
                break
        elapsed = time.perf_counter() - t0
        rows, acc, rej = int(run[kernels.RUN_ROW]), int(run[kernels.RUN_ACC]), int(run[kernels.RUN_REJ])
        steps, step_label = acc, f"adaptive, {acc} accepted / {rej} rejected steps"
        t_fail = float(run[kernels.RUN_T])
        if status in (kernels.PAUSED, TOO_MANY_STEPS, STEP_TOO_SMALL):
            why = {kernels.PAUSED: f"it ran past its wall-clock budget max_wall_s = {max_wall_s:g} s",
                   TOO_MANY_STEPS: f"it tried its budget of max_steps = {int(max_steps)} steps",
                   STEP_TOO_SMALL: f"its step fell below min_step = {min_step:g} s"}[status]
            pos = int(run[kernels.RUN_REJ_POS])
            raise SolverBudgetError(
                f"{params.name} ({settings_text(params)}), {exc.describe()}: the adaptive solver stopped at "
                f"t = {t_fail:.5g} s of {duration:g} s: {why} ({acc} accepted / {rej} rejected steps"
                + (f", {pos} of them for a pressure at or below 0" if pos else "")
                + f", rtol = {rtol:g}, atol = {atol:g} Pa); " + command_hint("adaptive"), t_reached=t_fail)
    else:
        nsteps = int(round(duration / dt))
        if abs(nsteps * dt - duration) > 1e-9 * duration:
            nsteps = int(math.ceil(duration / dt))
        every = 1 if out_dt is None else max(1, int(round(out_dt / dt)))
        _check_output_size(nsteps // every + 1, duration, every * dt)
        out = np.zeros((nsteps // every + 1, ncol))
        kernels.rk4_kernel(c, cp.kind, cp.prm, cp.breaks, cp.coefs, dt, 0, every, y, out, cav)   # loads it: no step
        t0 = time.perf_counter()
        status, rows, t_fail = kernels.rk4_kernel(c, cp.kind, cp.prm, cp.breaks, cp.coefs, dt, nsteps, every,
                                                  y, out, cav)
        elapsed = time.perf_counter() - t0
        steps, step_label = nsteps, f"h = {dt:g} s"
    if status == NONFINITE:
        raise DamperlabError(f"the {solver} solver diverged at t = {t_fail:.5f} s ({step_label}); "
                             "the step is too large for this damper: " + command_hint("diverged"))
    found: list[tuple[type, str]] = []
    if cav[0] >= 0:
        what = model.state_labels[int(cav[1]) - 1]
        limit = getattr(params, model.pressure_limit_key, None)
        if model.void:
            found.append((CavitationWarning, f"cavitation: the {what} fell to the vapour pressure p_min = {limit:g} Pa "
                          f"at t = {cav[0]:.4f} s; a vapour/air void stood open for {int(cav[2])} steps "
                          "(mass-conserving void model, see mass_drift_rel)"))
        else:
            found.append((CavitationWarning, f"cavitation: the {what} reached p_min = {limit:g} Pa at "
                          f"t = {cav[0]:.4f} s and was held there for {int(cav[2])} steps; the oil releases "
                          "vapour, so mass is not conserved while this lasts"))
    data, columns = _with_stress_columns(params, model, out[:rows])
    res = SimResult(data, params.name, exc.describe(), solver.value, dt, steps, elapsed,
                    getattr(exc, "period", None), (), label or params.name, columns, model.type,
                    mass_drift(model, const, data), settings_text(params))
    held = cav[0] >= 0 and not model.void        # mass not conserved: said
    found += [(cat, w) for cat, w in ((IntegrationWarning, None if held else _mass_drift_warning(res, solver, dt, rtol)),
                                      (OverPressureWarning, _over_pressure_warning(model, params, res)),
                                      (ShimLiftWarning, _lift_warning(params, res)),
                                      (DischargeCoefficientWarning, _cd_warning(model, res))) if w]
    # raised where the result is made (the caller of simulate is named), and kept on the result as text
    return dataclasses.replace(res, warnings=warn_all(found, stacklevel=2)) if found else res


def settings_text(params) -> str:
    """The settings of a set that matter on a figure's title: n_c (or the type's adjusters) and p_gas0.

    Parameters
    ----------
    params : DamperParams
        The parameter set (its adjusters [clicks] and gas charge p_gas0 [Pa], shown in bar).
    """
    keys = [k for k in (*model_of(params).settings, "p_gas0") if getattr(params, k, None) is not None]
    return ", ".join(f"{k} = {getattr(params, k) / 1e5:.3g} bar" if k == "p_gas0" else f"{k} = {getattr(params, k):g}"
                     for k in keys)


def mass_drift(model, const: Constants, data: np.ndarray) -> float:
    """Relative change of the oil (mixture) mass in the damper from the first to the last sample.

    The same for every type: the model's compiled ``mass(x, states, c)`` at the recorded position and
    states of both samples. 0 for a perfect integrator (cavitation held at p_min breaks it, reported).

    Parameters
    ----------
    model : DamperModel
        The damper model whose ``mass`` function is evaluated.
    const : Constants
        Its constants record.
    data : numpy.ndarray
        The recorded samples (rows), columns as ``model.columns`` (x in m, states in SI).
    """
    if "m_mix_kg" in model.columns:           # the model's mass() at the true state, recorded every sample
        m = data[:, model.columns.index("m_mix_kg")]
        return float((m[-1] - m[0]) / m[0])
    fn = model.module.mass
    cols = [model.columns.index(col) for col in model.state_columns]
    ix = model.columns.index("x_m")
    m0 = fn(data[0, ix], *data[0, cols], const.array)
    m1 = fn(data[-1, ix], *data[-1, cols], const.array)
    return float((m1 - m0) / m0)


#: |mass_drift_rel| above which a run says that its integration error shows (IntegrationWarning). Measured on
#: tfx-baseline, PVP of full-stroke sines: the peak forces move by about three times the mass drift (n_c = 40,
#: 16 bar, 1 Hz, two cycles at h = 1e-4 s: drift 1.3e-3, forces 3.7e-3 of the largest from the converged
#: ones), so 1e-3 flags force errors from about 0.3 % up, a load cell's accuracy. Those figures are of RK4 before
#: it substepped through that stiff mode; with the substeps tfx-baseline drifts 1e-15..4e-7 (n_c 0..43, 8..16 bar),
#: and a run warns only where its step is chosen too coarse (--dt 2e-3 s: 1.3e-2)
MASS_DRIFT_WARN = 1e-3


def _mass_drift_warning(res: SimResult, solver: Solver, dt: float, rtol: float) -> str | None:
    """Say when the oil mass, conserved by (4.7)-(4.10), drifts beyond MASS_DRIFT_WARN: the step's error."""
    drift = float(res.mass_drift_rel)
    if not (abs(drift) > MASS_DRIFT_WARN):
        return None
    how = (f"the adaptive solver at rtol = {rtol:g}; a tighter rtol cuts it" if SOLVERS[solver].adaptive else
           f"RK4 at h = {dt:g} s; a step a quarter as long, --dt {dt / 4:g}, cuts it about 250-fold")
    return (f"integration: the oil mass changed by {drift:+.1e} of itself over the run, which the equations "
            f"conserve, so the step is too coarse for this damper at these settings ({how}); the forces are off "
            "by a few times that")


def _over_pressure_warning(model: DamperModel, params, res: SimResult) -> str | None:
    """Report once when a chamber pressure exceeds p_max, the model's validity limit."""
    p_max = getattr(params, "p_max", None)
    pressures = [(lab, res.data[:, res.columns.index(col)]) for col, lab, unit in
                 zip(model.state_columns, model.state_labels, model.state_units, strict=True) if unit == "Pa"]
    if not p_max or not pressures:
        return None
    label, worst = max(pressures, key=lambda item: float(item[1].max()))
    if float(worst.max()) <= p_max:
        return None
    t_hit = float(res.t[np.argmax(worst > p_max)])
    return (f"over-pressure: the {label} reaches {float(worst.max()) / 1e6:.3g} MPa "
            f"(from t = {t_hit:.4f} s), beyond p_max = {p_max / 1e6:.3g} MPa: a damper's "
            "tube and seals are not rated there, and the loss correlations were never fitted there")


MAX_OUTPUT_ROWS = 20_000_000   # 20 columns of float64: 3.2 GB, beyond which a run is refused, not attempted


def _check_output_size(rows: int, duration: float, out_dt: float) -> None:
    """Refuse a run whose recorded samples would not fit in memory (one line, instead of a MemoryError)."""
    if rows > MAX_OUTPUT_ROWS:
        raise DamperlabError(f"a run of {duration:g} s sampled every {out_dt:g} s would record {rows:.3g} samples, "
                             f"more than {MAX_OUTPUT_ROWS:.0e}: " + command_hint("too_long"))


_HINTS = {   # what to do, worded for the simulate command (its options) and for the API and every other command
    "simulate": {"adaptive": "try --solver rk4 (fixed step; it substeps where the damper is stiff), with a smaller "
                             "--dt if it diverges (the adaptive solver takes rtol = 1e-3 here)",
                 "diverged": "use a smaller --dt or --solver rosenbrock",
                 "too_long": "thin the output (--out-dt) or shorten the run (--cycles)"},
    None: {"adaptive": "try solver='rk4' (it substeps where the damper is stiff), a looser rtol, or larger "
                       "max_steps / max_wall_s of simulate()",
           "diverged": "use a smaller dt or solver='rosenbrock' (Python API)",
           "too_long": "shorten the record or the run (or pass a larger out_dt to simulate())"},
}


def command_hint(what: str) -> str:
    """What to do after a refusal *what* (``"adaptive"``, ``"diverged"``, ``"too_long"``), worded for the command
    that runs (its options) or for the Python API.

    Parameters
    ----------
    what : str
        The refusal: ``"adaptive"``, ``"diverged"`` or ``"too_long"``.
    """
    cmd = current_command()
    if cmd is None:
        return _HINTS[None][what]
    if cmd == "simulate":
        return _HINTS["simulate"][what]
    return {"adaptive": "this command uses the RK4 solver; report the case",
            "diverged": "this damper cannot be simulated at the step this command uses",
            "too_long": "shorten the record or the run"}[what]


def _check_arguments(params, excitation, *, dt, solver, out_dt, rtol, atol, label, zeta, zeta_bleed,
                     constants, min_step, max_steps, max_wall_s) -> None:
    """Wrong types and values of simulate()'s arguments, named before any compiled code runs."""
    if not isinstance(params, DamperParams):
        raise ArgumentTypeError(f"simulate: params = {_short(params)} must be a DamperParams (from damperlab.load_damper), "
                        f"not {type(params).__name__}")
    if not isinstance(excitation, Excitation):
        raise ArgumentTypeError(f"simulate: excitation = {_short(excitation)} must be an excitation (damperlab.Sine, "
                        f"Triangle, Step or Trajectory), not {type(excitation).__name__}")
    if dt is not None and not is_number(dt):
        number("simulate", "dt", dt)                      # a TypeError naming dt; values are checked below
    one_of("simulate", "solver", solver, SOLVERS)
    if out_dt is not None and not is_number(out_dt):
        number("simulate", "out_dt", out_dt)
    number("simulate", "min_step", min_step, positive=True)
    number("simulate", "max_steps", max_steps, positive=True, integer=True)
    number("simulate", "max_wall_s", max_wall_s, positive=True)
    number("simulate", "rtol", rtol, positive=True)
    if rtol >= 1.0:
        raise ValueError(f"simulate: rtol = {rtol!r} must be < 1 (a relative tolerance, e.g. 1e-3)")
    number("simulate", "atol", atol, positive=True)
    text("simulate", "label", label)
    for name, value, n in (("zeta", zeta, 4), ("zeta_bleed", zeta_bleed, 2)):
        if value is None or hasattr(value, "items"):      # a mapping of coefficients: zeta_option checks it
            continue
        if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != n:
            raise ArgumentTypeError(f"simulate: {name} = {_short(value)} must be None or {n} numbers "
                                    "(flow-resistance coefficients, (4.33))")
        for i, z in enumerate(value):
            number("simulate", f"{name}[{i}]", z, nonnegative=True)
    if constants is not None and not isinstance(constants, Constants):
        raise ArgumentTypeError(f"simulate: constants = {_short(constants)} must be None or the Constants record of "
                                "damperlab.models.constants_of()")


def _short(v: object) -> str:
    r = repr(v)
    return r if len(r) <= 60 else r[:48] + "...>"


def _cd_warning(model, res: SimResult) -> str | None:
    """Report the passages whose effective discharge coefficient Q / (a sqrt(2 dp / rho)) exceeds 1.

    No real orifice passes more than an ideal one of its smallest geometric section: a Cd above 1 means
    the loss law is a fit outside hydraulics (the thesis' (5.3)-(5.4) reach 1/sqrt(C2)).
    """
    names = model.cd_columns
    over = []
    for col, what in names.items():
        if col in res.columns:
            worst = float(np.nanmax(res.data[:, res.columns.index(col)]))
            if worst > 1.0:
                over.append(f"{what} ({col}) up to {worst:.3g}")
    if not over:
        return None
    return ("discharge coefficient above 1: " + "; ".join(over) + ": the valve passes more than an ideal orifice "
            "of its geometric throttle area; the loss constants are a fit, not hydraulics "
            "(loss_model = \"orifice-gap\" is bounded)")


def _with_stress_columns(params, model: DamperModel, data: np.ndarray) -> tuple[np.ndarray, tuple[str, ...]]:
    """The run's rows and columns with the clamp bending stress of each direction's shim stack appended
    (``sigma_clamp_c_Pa``, ``sigma_clamp_r_Pa``: :func:`damperlab.physics.shimstack.stress_columns`), from the main
    piston's pressure difference, which loads its stacks in the model as it lifts them."""
    if model.p_r is None or model.p_c is None or not getattr(params, "stacks", None):
        return data, model.columns
    p_r = data[:, model.columns.index(model.state_columns[model.state_index("p_r")])]
    p_c = data[:, model.columns.index(model.state_columns[model.state_index("p_c")])]
    cols = stress_columns(params, p_c - p_r, p_r - p_c)
    if not cols:
        return data, model.columns
    return np.column_stack([data, *cols.values()]), (*model.columns, *cols)


def _lift_warning(params, res: SimResult) -> str | None:
    """Report once when the shim lift exceeds the bottom shim's thickness (Section 7.2, Appendix B)."""
    if not getattr(params, "stacks", None) or "y_c_m" not in res.columns:
        return None
    return lift_warning(params, res)


__all__ = ["simulate", "SimResult", "SOLVERS", "SolverInfo", "settings_text", "zeta_option", "mass_drift", "default_dt",
           "DEFAULT_DT", "DEFAULT_RTOL", "DEFAULT_ATOL", "MIN_STEPS_PER_PERIOD", "MAX_OUTPUT_ROWS", "DEFAULT_MIN_STEP",
           "DEFAULT_MAX_STEPS", "DEFAULT_MAX_WALL_S"]
