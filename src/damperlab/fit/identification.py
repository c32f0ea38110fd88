"""Identify a sealed damper from its outside dimensions and a folder of dyno runs (issue 13, after Chapter 5).

Chapter 5 estimates four loss coefficients of a damper whose geometry is known (Table E.3). Here only the
type, the bore, rod, stroke and gas charge and the settings on the file names are known; the rest of the
type's parameter set is replaced by *effective* values (:mod:`damperlab.fit.effective`) fitted to the runs:

1. the runs are read with a dyno profile (:func:`damperlab.measurements.channels.load_measurement`); each run's own
   settings (gas charge, clicks) come from its metadata (:func:`damperlab.measurements.settings.params_for_run`);
   runs matching a ``hold_out`` glob never enter the fit;
2. initial guess: a lumped digressive CVP, F_d = c |v|^b per direction (b < 1: digressive), is fitted to the
   measured peak forces and to the prior model's; the prior's port diameters are scaled by the force ratio
   at the top speed to the power -1/4 (a turbulent port: dp ~ Q^2 / a^2 ~ D^-4);
3. refinement on the time-domain records: the type's physical model (its compiled RK4 kernel) driven by the
   filtered measured position, its force fitted to the filtered measured force by
   ``scipy.optimize.least_squares`` with bounds, each run weighed by 1 / (its force range * sqrt(samples)),
   so that the cost is the sum of the runs' E_NRMS^2 (5.7); several starts (the guess and random
   perturbations of it), in worker processes, their disagreement reported;
4. 95 % confidence intervals from the Jacobian (covariance s^2 tau (J^T J)^-1, tau the residuals'
   correlation time, as :mod:`damperlab.fit.perrun`); a parameter whose half-width exceeds ``HOLD_REL_CI`` of
   its value is held at its prior, reported as such, and the rest refitted; one whose half-width exceeds
   ``IDENTIFIABLE_REL_CI``, or that traded with a parameter so held, is reported as *not identifiable* with
   the parameter it trades with. The intervals hold what is held at the prior without being known (an outside
   quantity no run carries, e.g. the gas charge, :data:`~damperlab.fit.identifiability.NUISANCE_REL`; at one
   speed the valves' change with speed, :data:`~damperlab.fit.identifiability.TEMPLATE_REL`), propagated through the fitted values' shift with it (a linearised profile);
5. E_NRMS (5.7) of every run at the model's own step: training and held-out runs; without held-out runs,
   leave-one-setting-out cross-validation (each setting refitted without its runs, then predicted).

Before all this the template's inside is scaled to the bore, rod and stroke given (:mod:`damperlab.fit.scaling`),
and a dyno profile whose file-name field holds a quantity mapped to nothing is refused
(:func:`damperlab.measurements.profiles.check_quantities_mapped`). The result is written as a damper set of the type
(:func:`write_identified`) with ``[meta] identified_from``.

The steps live in their modules: the runs in :mod:`damperlab.fit.identify_runs` (1), the prior set and the
given values in :mod:`damperlab.fit.identify_prior`, the estimation problem in :mod:`damperlab.fit.identify_problem`
(2, 3, 5) and what the runs can fix in :mod:`damperlab.fit.identifiability` (4); this module runs them and holds
the result (:class:`Identification`, :class:`Estimate`).
"""
from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.metrics import within_stroke
from ..errors import DamperlabError
from ..measurements.filtering import lowpass
from ..measurements.settings import SettingsLog, params_for_run
from ..models import get_model
from ..params.loader import apply_overrides
from .correlations import IDENTIFIABLE_REL_CI
from .effective import CANDIDATES, MIN_SPEEDS, OUTSIDE_KEYS, TEMPERATURE_SPREAD_K, candidates, has_thermal_law
from .identifiability import (
    HOLD_REL_CI,
    correlated_partner,
    intervals,
    not_identifiable_reason,
    nuisance_quantities,
    nuisance_shift,
    record_held,
    record_held_pairs,
)
from .identify_prior import prior_set
from .identify_problem import (
    FTOL,
    SCREEN_BROYDEN,
    SCREEN_FTOL,
    Evaluator,
    Problem,
    forward_jacobian,
    initial_guess,
    predict_runs,
    restrict,
    run_params,
    run_tuple,
    solve_all,
    solve_problem,
)
from .identify_runs import FORCE_CUTOFF_HZ, POSITION_CUTOFF_HZ, IdentRun, distinct_speeds, peak_speed, read_runs
from .pipeline_output import write_params_toml
from .scaling import Scaled, scale_factors, scale_template

#: fewest training runs: the valves of both directions, the throttle and the gas need more than one curve
MIN_TRAINING_RUNS = 3
#: a parameter whose change by its own size (its prior, or its typical value where the prior is 0) moves the
#: forces by less than this fraction of their range (RMS over the runs) is not fitted at all; 3 N of load-cell
#: noise on a 2 kN range is 0.15 %
PRESCREEN_SENSITIVITY = 2e-3
#: starts whose identifiable parameters differ by more than this fraction are reported as disagreeing
DISAGREE_REL = 0.05


@dataclasses.dataclass(frozen=True)
class Estimate:
    """One parameter of an identification: its value, prior, 95 % CI and status.

    Parameters
    ----------
    key : str
        The parameter key.
    group : str
        Its group (for reports).
    what : str
        What it stands for.
    value : float
        The identified (or held, or given) value (SI unit of the key).
    prior : float
        The prior's value (SI unit of the key).
    ci95 : float, optional
        Half-width of the 95 % confidence interval (SI unit of the key), widened by what is held at the prior
        without being known, taken as known to its own uncertainty (``NUISANCE_REL``, ``TEMPLATE_REL``).
    identifiable : bool
        Whether the half-width is within ``IDENTIFIABLE_REL_CI`` of the value.
    status : str
        "identified", "not identifiable" (fitted, but its interval is wider than ``IDENTIFIABLE_REL_CI``: the
        value is the one that fits, not one the runs fix), "held" or "given".
    reason : str
        Why it was held, or why it is not identifiable.
    correlated_with : str, optional
        For a parameter that is not identifiable: the parameter it trades with, a fitted one (correlation of
        magnitude ``PAIR_CORRELATION`` or more), one held because the runs cannot fix it, or an outside quantity
        held at the prior because no run carries it and --set does not give it (p_gas0 when the file names hold
        no gas charge).
    correlation_r : float, optional
        The correlation with a fitted partner at the optimum (dimensionless).
    elasticity : float, optional
        With a held outside partner q: d ln(value) / d ln(q), the runs fixed (dimensionless); the interval
        *ci95* holds q's own uncertainty through it (``NUISANCE_REL`` for an outside quantity, ``TEMPLATE_REL``
        for a candidate held at the template's value).
    """
    key: str
    group: str
    what: str
    value: float
    prior: float
    ci95: float | None
    identifiable: bool
    status: str                      # identified | not identifiable | held | given
    reason: str = ""
    correlated_with: str | None = None
    correlation_r: float | None = None
    elasticity: float | None = None

    @property
    def rel_ci(self) -> float | None:
        if self.ci95 is None or self.value == 0:
            return None
        return self.ci95 / abs(self.value)


@dataclasses.dataclass
class Identification:
    """What :func:`identify` found (see the module docstring).

    Parameters
    ----------
    type : str
        The damper type.
    prior_name : str
        Name of the prior set.
    params : DamperParams
        The identified damper set (prior + known + fitted).
    estimates : list of Estimate
        Every parameter considered: value, prior, 95 % CI, status (identified, held, given), in SI.
    held : dict of str to str
        Parameters held at their prior, with the reason.
    correlation : numpy.ndarray
        Correlation matrix of the fitted parameters and of the outside quantities held at the prior because no run
        carries them and none was given (dimensionless).
    correlation_keys : tuple of str
        The parameters of its rows and columns.
    runs : list of IdentRun
        The runs, with their role, settings and E_NRMS (5.7).
    starts : list of dict
        Cost, evaluations and values of each start.
    lumped : dict of str to dict
        The lumped digressive CVP F_d = c abs(v)^b per direction, measured and of the prior (c [N*(s/m)^b], b
        dimensionless).
    validation : str
        "held-out", "leave-one-setting-out" or "none".
    setting_keys : tuple of str
        The settings that vary between the runs.
    known : dict
        The given values (SI).
    command : str
        The command line.
    warnings : list of str
        Warnings of the identification.
    time_s : dict of str to float
        Wall time of each step [s].
    temperature : dict
        The JSON's temperature block: ``spread_K`` (the training runs' temperature span [K]), ``per_run``
        (each run modelled at its own temperature), ``threshold_K``, ``fitted`` (``["nu_2"]`` when the
        viscosity-temperature law was identified) and ``note`` (how, or why it was held at the prior).
    scaled : list of Scaled
        The template's keys scaled to the bore, rod and stroke given (:func:`damperlab.fit.scaling.scale_template`):
        the prior of everything not given; empty where the outside given is the template's.
    """
    type: str
    prior_name: str
    params: Any = dataclasses.field(repr=False)       # the identified damper set (prior + known + fitted)
    estimates: list[Estimate]
    held: dict[str, str]
    correlation: np.ndarray = dataclasses.field(repr=False)
    correlation_keys: tuple[str, ...]
    runs: list[IdentRun]
    starts: list[dict[str, Any]]
    lumped: dict[str, dict[str, float]]
    validation: str                                    # held-out | leave-one-setting-out | none
    setting_keys: tuple[str, ...]
    known: dict[str, Any]
    command: str
    warnings: list[str]
    time_s: dict[str, float]
    temperature: dict[str, Any] = dataclasses.field(default_factory=dict)
    scaled: list[Scaled] = dataclasses.field(default_factory=list)

    def training(self) -> list[IdentRun]:
        return [r for r in self.runs if r.role == "training"]

    def held_out(self) -> list[IdentRun]:
        return [r for r in self.runs if r.role == "held-out"]

    def summary(self) -> dict[str, Any]:
        def agg(vals):
            vals = [v for v in vals if v is not None]
            return max(vals) if vals else None
        return {
            "type": self.type, "prior": self.prior_name, "known": {k: str(v) for k, v in self.known.items()},
            "validation": self.validation,
            "runs": [{"file": r.file, "role": r.role, "e_nrms": r.e_nrms, "e_nrms_cv": r.e_nrms_cv,
                      "speed_mps": r.speed, "settings": r.settings, "temperature_C": r.temperature_C}
                     for r in self.runs],
            "e_nrms_training_max": agg(r.e_nrms for r in self.training()),
            "e_nrms_held_out_max": agg(r.e_nrms for r in self.held_out()),
            "e_nrms_cv_max": agg(r.e_nrms_cv for r in self.runs),
            "parameters": {e.key: {"value": e.value, "prior": e.prior, "ci95": e.ci95, "rel_ci95": e.rel_ci,
                                   "identifiable": e.identifiable, "status": e.status, "group": e.group,
                                   "what": e.what, "reason": e.reason, "correlated_with": e.correlated_with,
                                   "correlation_r": e.correlation_r, "elasticity": e.elasticity}
                           for e in self.estimates},
            "held_at_prior": self.held,
            "correlation": {"keys": list(self.correlation_keys),
                            "matrix": [[float(v) for v in row] for row in self.correlation]},
            "starts": self.starts, "lumped_cvp": self.lumped, "warnings": self.warnings, "time_s": self.time_s,
            "temperature": self.temperature,
            "scaled_template": {sc.key: {"template": sc.template, "value": sc.value, "factor": sc.factor,
                                         "rule": sc.rule} for sc in self.scaled},
        }


def identify(inputs: Sequence[str | Path], type_name: str, *, profile=None, known: Mapping[str, Any] | None = None,
             hold_out: Sequence[str] = (), workers: int = 1, starts: int = 3, prior: str | Path | None = None,
             command: str = "", max_nfev: int = 40, cross_validate: bool = True, read_options=None,
             seed: int = 0, progress=None) -> Identification:
    """Identify a damper of *type_name* from the runs in *inputs* (files or folders); see the module docstring.

    *known* are the ``--set`` values (the outside: bore D_c, rod D_rod, stroke x_max, gas charge p_gas0, or
    any other key); *prior* the set the keys that are not fitted are held at (default: the type's bundled
    set, :func:`prior_set`). *progress*: a callable taking a line of text, or None.

    Parameters
    ----------
    inputs : sequence of str or pathlib.Path
        Run files or folders of runs.
    type_name : str
        The damper type (e.g. "monotube-emulsion").
    profile : str or Profile, optional
        The dyno profile the runs are read with.
    known : mapping, optional
        The ``--set`` values: bore D_c [m], rod D_rod [m], stroke x_max [m], gas charge p_gas0 [Pa], or any other
        key (in SI).
    hold_out : sequence of str
        Globs on the file names of runs kept out of the fit (held-out validation).
    workers : int
        Worker processes for the starts.
    starts : int
        Starts of the refinement (the guess and random perturbations of it).
    prior : str or pathlib.Path, optional
        The set the keys that are not fitted are held at (None: the type's bundled set).
    command : str
        The command line, recorded in the result.
    max_nfev : int
        Most function evaluations of each start's least-squares refinement.
    cross_validate : bool
        Without held-out runs, run leave-one-setting-out cross-validation.
    read_options : damperlab.measurements.channels.ReadOptions, optional
        How to read the runs (columns, signs); the profile is added.
    seed : int
        Seed of the random starts.
    progress : callable, optional
        Called with a line of text at each step, or None.
    """

    say = progress or (lambda _text: None)
    t_start = time.perf_counter()
    model = get_model(type_name)
    known = dict(known or {})
    template = prior_set(type_name, prior)
    prior_name = template.name
    # the template's inside follows the bore, rod and stroke given (geometric similarity, fit/scaling.py): a 46 mm
    # template's 30 mm shim does not fit a 25 mm bore (issue 27, finding 10)
    base, scaled = scale_template(template, known)
    if known:
        base = apply_overrides(base, known)
    files, ms, roles = read_runs(inputs, profile=profile, hold_out=hold_out, read_options=read_options)
    n_train = roles.count("training")
    if n_train < MIN_TRAINING_RUNS:
        raise DamperlabError(f"{n_train} training run(s) ({len(files)} read, {len(files) - n_train} held out); "
                             f"identifying a {type_name} needs at least {MIN_TRAINING_RUNS} (several speeds and "
                             "settings)")
    log = SettingsLog()
    runs: list[IdentRun] = []
    for f, m, role in zip(files, ms, roles, strict=True):
        _, settings = params_for_run(base, m, known, log)
        fs = m.sample_rate
        F = lowpass(m.F, fs, min(FORCE_CUTOFF_HZ, 0.4 * fs))
        x = lowpass(m.x, fs, min(POSITION_CUTOFF_HZ, 0.2 * fs))
        x, warn = within_stroke(x, base.x_max, f"run {f.name}")
        log.warnings.extend(warn)
        t = np.asarray(m.t, float) - float(m.t[0])
        temp = m.channels.get("temperature_C") if m.channels else None
        span = T_run = None
        if temp is not None and len(temp) and bool(np.all(np.isfinite(temp))):
            span, T_run = float(np.ptp(temp)), float(np.median(temp))
        runs.append(IdentRun(f.name, f.stem, role, {k: float(v) for k, v in settings.items()}, t, x, np.asarray(F),
                             peak_speed(t, x), span, T_run))
    train = [r for r in runs if r.role == "training"]
    # fewer than MIN_SPEEDS speeds (one speed, several gas charges): what the runs can fix is identified, the
    # valves' change with speed held at the (scaled) prior and said so (issue 27), not refused
    n_speeds = len(distinct_speeds(r.speed for r in train))
    setting_keys = tuple(k for k in model.settings if any(k in r.settings for r in runs))
    varied = {k: len({r.settings.get(k, getattr(base, k, None)) for r in train}) for k in model.settings}
    derived = model.derived(base, model.constants(base)) if model.derived else {}
    # where the training runs' temperatures vary, every run is modelled at its own (median) temperature and the
    # viscosity's temperature coefficient is a candidate; otherwise the set's one viscosity, the law held
    temps = [r.temperature_C for r in train]
    t_spread = (max(temps) - min(temps)) if temps and all(T is not None for T in temps) else None  # type: ignore
    thermal = t_spread is not None and t_spread >= TEMPERATURE_SPREAD_K and has_thermal_law(base)
    free, held = candidates(base, varied, tuple(known), derived, t_spread, n_speeds)
    if not free:
        raise DamperlabError(f"damper type {type_name} has no effective parameter the runs could constrain: none of "
                             f"{', '.join(c.key for c in CANDIDATES)} is a free key of it (held or given: "
                             f"{', '.join(sorted(held)) or 'none'})")
    warnings: list[str] = list(log.warnings)
    missing_outside = [k for k in OUTSIDE_KEYS if k not in known and k != "p_gas0"]
    if missing_outside:
        warnings.append(f"outside dimensions not given with --set: {', '.join(missing_outside)}; the prior "
                        f"{prior_name}'s values are used")
    if scaled:
        sf = scale_factors(template, known)
        warnings.append(f"the template {prior_name}'s inside is scaled to the outside given (bore x{sf['s']:.3g}, rod "
                        f"x{sf['s_r']:.3g}, stroke x{sf['s_x']:.3g}; {len(scaled)} keys, geometric similarity, "
                        "fit/scaling.py): what the runs cannot fix is held at those values")
    if n_speeds < MIN_SPEEDS:
        warnings.append(f"the training runs cover {n_speeds} peak speed(s): the valves' change with speed (stack "
                        f"stiffness, preload, blow-off) is held at the prior; runs at {MIN_SPEEDS} or more speeds fit it")
    if not any("p_gas0" in r.settings for r in runs) and "p_gas0" not in known:
        warnings.append(f"no gas charge on the runs or in --set; the prior {prior_name}'s p_gas0 is used")

    problem = Problem(base, tuple(c.key for c in free), np.array([c.scale for c in free]),
                       np.array([c.lo / c.scale for c in free]), np.array([c.hi / c.scale for c in free]),
                       [run_tuple(r, thermal) for r in train], model.dt)
    ev = Evaluator(problem)
    times: dict[str, float] = {}
    say(f"initial guess: lumped digressive CVP on {len(train)} training runs")
    u0, lumped = initial_guess(ev, free, train)
    # pre-screen: what the runs cannot see at all is held before the refinement: a parameter whose change by
    # its own size moves the forces by less than PRESCREEN_SENSITIVITY of their range (RMS over the runs)
    r0 = ev.residual(u0)
    J0 = forward_jacobian(ev, u0, r0)           # also the screening's first Jacobian (start 0 begins at u0)
    sens = np.sqrt(np.sum(J0 ** 2, axis=0) / max(len(train), 1))
    keep = []
    for j, c in enumerate(free):
        if not math.isfinite(sens[j]) or sens[j] < PRESCREEN_SENSITIVITY:
            held[c.key] = (f"the runs do not see it: changing it by its own size moves the forces by "
                           f"{sens[j]:.2%} of their range")
        else:
            keep.append(j)
    if not keep:
        raise DamperlabError(f"the runs cannot constrain any parameter of the {type_name} type "
                             f"({', '.join(c.key for c in free)}): changing each by its own size moves the "
                             f"forces by less than {PRESCREEN_SENSITIVITY:.1%} of their range; run more speeds "
                             "and settings, with a larger stroke")
    times["guess_s"] = time.perf_counter() - t_start
    free = [free[j] for j in keep]
    problem = restrict(problem, keep)
    u0 = u0[keep]
    rng = np.random.default_rng(seed)
    starts_u = [u0] + [np.clip(u0 * np.exp(0.3 * rng.standard_normal(u0.size)), problem.lo * 1.01,
                               problem.hi * 0.99) for _ in range(max(starts, 1) - 1)]
    say(f"screening: {len(free)} parameters, {len(starts_u)} start(s), {len(train)} runs")
    t1 = time.perf_counter()
    # 1. screening: every start, every candidate, to SCREEN_FTOL; what its intervals show unidentifiable is held
    sols = solve_all([(problem, s, max_nfev, SCREEN_FTOL, J0[:, keep] if i == 0 else None, SCREEN_BROYDEN)
                 for i, s in enumerate(starts_u)], workers)
    best = int(np.argmin([s["cost"] for s in sols]))
    nfev = [s["nfev"] for s in sols]
    u, J, r = sols[best]["u"], sols[best]["jac"], sols[best]["fun"]
    # 2. every start refined on what stays to FTOL (a converged fit: the values and intervals reported)
    keep = list(range(len(free)))
    pairs: dict[str, tuple[str, float]] = {}     # fitted key -> (the held key it traded with, their correlation)
    for round_ in range(4):
        ci, corr = intervals(problem, u, J, r)
        bad = []
        for j, c in enumerate(free):
            val = u[j] * c.scale
            on_bound = u[j] <= problem.lo[j] * 1.001 + 1e-12 or u[j] >= problem.hi[j] * 0.999
            if val == 0 or ci[j] / abs(val) > HOLD_REL_CI or on_bound:
                bad.append(j)
        say("intervals: " + ", ".join(f"{c.key}={u[j] * c.scale:.4g}+-{ci[j] / max(abs(u[j] * c.scale), 1e-300):.1%}"
                                      for j, c in enumerate(free)))
        if len(bad) == len(free):
            bad = []                   # nothing is identifiable: all stay fitted, reported as not identifiable
        if round_ == 0:
            record_held(held, free, problem, u, ci, bad)
            record_held_pairs(pairs, free, corr, bad)
            keep = [j for j in range(len(free)) if j not in bad]
            free = [free[j] for j in keep]
            problem = restrict(problem, keep)
            say(f"refinement: {len(free)} parameters, {len(sols)} start(s)")
            sols = solve_all([(problem, s["u"][keep], max_nfev, FTOL, s["jac"][:, keep], SCREEN_BROYDEN) for s in sols], workers)
            best = int(np.argmin([s["cost"] for s in sols]))
            nfev = [a + s["nfev"] for a, s in zip(nfev, sols, strict=True)]
            u, J, r = sols[best]["u"], sols[best]["jac"], sols[best]["fun"]
            start_rows = [{"start": i, "cost": s["cost"], "nfev": n, "best": i == best,
                           "values": problem.values(s["u"])} for i, (s, n) in enumerate(zip(sols, nfev, strict=True))]
            times["refine_s"] = time.perf_counter() - t1
            continue
        if not bad or round_ == 3:
            break
        record_held(held, free, problem, u, ci, bad)
        record_held_pairs(pairs, free, corr, bad)
        keep = [j for j in range(len(free)) if j not in bad]
        free = [free[j] for j in keep]
        problem = restrict(problem, keep)
        say(f"refitting {len(free)} identifiable parameters")
        t2 = time.perf_counter()
        sol = solve_problem(problem, u[keep], max_nfev, FTOL, J[:, keep], SCREEN_BROYDEN)
        u, J, r = sol["u"], sol["jac"], sol["fun"]
        times["refit_s"] = times.get("refit_s", 0.0) + time.perf_counter() - t2
    values = problem.values(u)
    fitted = base.replace(**values)
    # the intervals widened by what is held at the prior without being known: the outside quantities nobody gave
    # (the gas charge when the runs' names do not carry it) and, from runs at one speed, the valves' change with speed.
    # A fitted value follows such a quantity (issue 27: 3.4 % on p_gas0 moved L_gas0 and k_s_c by 25 %), so the quantity's own
    # uncertainty (NUISANCE_REL, TEMPLATE_REL) is propagated into the interval, and the one that dominates is named
    nuisance = nuisance_quantities(base, known, train, held, derived, n_speeds)
    shift = nuisance_shift(problem, u, J, r, nuisance) if nuisance else np.zeros((len(free), 0))
    unc = np.array([q[1] for q in nuisance.values()])
    estimates: list[Estimate] = []
    for j, c in enumerate(free):
        val = values[c.key]
        spread = np.abs(shift[j]) * unc * abs(val)        # each held quantity's share of the half-width [SI]
        half = float(math.hypot(ci[j], *spread))
        ok = bool(val) and half / abs(val) <= IDENTIFIABLE_REL_CI
        partner: tuple[str, float, str] | None = None
        if not ok and spread.size and spread.max() >= ci[j]:
            m = int(np.argmax(spread))
            partner = (tuple(nuisance)[m], float(shift[j, m]), "elasticity")
        elif c.key in pairs:
            # it traded with a parameter the runs could not fix, now held at the prior: its interval, taken with the
            # other held, says nothing of what the runs know of it
            ok = False
            partner = (pairs[c.key][0], pairs[c.key][1], "held")
        elif not ok:
            pair = correlated_partner(corr, tuple(values), j)
            partner = (pair[0], pair[1], "correlation") if pair else None
        estimates.append(Estimate(
            c.key, c.spec.group, c.spec.what, val, c.prior, half, ok, "identified" if ok else "not identifiable",
            "" if ok else not_identifiable_reason(c.key, partner, nuisance, prior_name),
            partner[0] if partner else None,
            partner[1] if partner and partner[2] in ("correlation", "held") else None,
            partner[1] if partner and partner[2] == "elasticity" else None))
    by_key = {s.key: s for s in CANDIDATES}
    by_scaled = {sc.key: sc for sc in scaled}
    for key in list(held):
        if key in by_scaled and held[key] != "given with --set":
            held[key] += (f" (a prior scaled to the given outside: {by_scaled[key].factor:.3g} x the template "
                          f"{prior_name}'s {by_scaled[key].template:.4g})")
    for key, why in held.items():
        if key in by_key and key not in values:
            prior_v = getattr(fitted, key, None)
            if prior_v is None:
                prior_v = derived.get(key)
            estimates.append(Estimate(key, by_key[key].group, by_key[key].what,
                                      float(prior_v) if prior_v is not None else math.nan,
                                      float(prior_v) if prior_v is not None else math.nan, None, False,
                                      "given" if why == "given with --set" else "held", why))
    if thermal:                  # the set's mu at T_ref_C follows the identified law (the model's own at T_ref_C)
        fitted = fitted.replace(mu=run_params(fitted, float(fitted.T_ref_C)).mu)
        held["mu"] = (f"from the viscosity-temperature law at T_ref_C = {float(fitted.T_ref_C):g} degC (Walther's nu_1, "
                      "the identified nu_2, times rho_l0): the runs were modelled at their own temperatures")
    # disagreement between the starts, on the parameters finally fitted
    for key in values:
        vals = [s["values"][key] for s in start_rows if key in s["values"]]
        spread = (max(vals) - min(vals)) / abs(values[key]) if values[key] else 0.0
        if spread > DISAGREE_REL and any(e.key == key and e.identifiable for e in estimates):
            warnings.append(f"the starts disagree on {key}: {min(vals):.4g} to {max(vals):.4g} "
                            f"({spread:.0%} of the best); the best start (cost {sols[best]['cost']:.4g}) is kept")
    costs = [s["cost"] for s in sols]
    if len(costs) > 1 and max(costs) > 1.5 * min(costs):
        warnings.append(f"the starts end at different costs ({', '.join(f'{c:.4g}' for c in costs)}): the cost "
                        "has more than one minimum; the lowest is kept")
    # E_NRMS of every run at the model's own step
    t3 = time.perf_counter()
    say("E_NRMS (5.7) of every run")
    for bad_run in predict_runs(fitted, model, runs, "e_nrms", thermal):
        warnings.append(f"run {bad_run}: the identified model diverged on it at h = {model.dt:g} s; no E_NRMS")
    validation = "held-out" if any(r.role == "held-out" for r in runs) else "none"
    groups = sorted({r.setting_key(setting_keys) for r in train}, key=str)
    if validation == "none" and cross_validate and len(groups) >= 2:
        validation = "leave-one-setting-out"
        say(f"leave-one-setting-out cross-validation over {len(groups)} settings")
        tasks = []
        # the final Jacobian's rows of the runs a task keeps are that task's Jacobian at u (each run's residual
        # depends on its own record and weight only)
        ends = np.cumsum([r.F.size for r in train])
        rows = [np.arange(e - r.F.size, e) for r, e in zip(train, ends, strict=True)]
        for g in groups:
            idx = [i for i, r in enumerate(train) if r.setting_key(setting_keys) != g]
            rest = [train[i] for i in idx]
            jac0 = J[np.concatenate([rows[i] for i in idx])] if J.shape[0] == int(ends[-1]) else None
            tasks.append((dataclasses.replace(problem, runs=[run_tuple(r, thermal) for r in rest]),
                          u, max(10, max_nfev // 2), FTOL, jac0, SCREEN_BROYDEN))
        for g, sol in zip(groups, solve_all(tasks, workers), strict=True):
            p_cv = base.replace(**problem.values(sol["u"]))
            for bad_run in predict_runs(p_cv, model, [r for r in train if r.setting_key(setting_keys) == g], "e_nrms_cv",
                                    thermal):
                warnings.append(f"run {bad_run}: the damper identified without its setting diverged on it")
    times["validation_s"] = time.perf_counter() - t3
    times["total_s"] = time.perf_counter() - t_start
    temperature = {"spread_K": t_spread, "per_run": thermal, "threshold_K": TEMPERATURE_SPREAD_K,
                   "fitted": [k for k in ("nu_2",) if k in values],
                   "note": ("every run modelled at its own median temperature (Walther's viscosity, params_at)"
                            if thermal else held.get("nu_2", "the set has no viscosity-temperature law"))}
    return Identification(type_name, prior_name, fitted, estimates, held, corr, tuple(values), runs, start_rows,
                          lumped, validation, setting_keys, {**known}, command, warnings, times, temperature, scaled)


# ----------------------------------------------------------------------------- output

def identified_sources(result: Identification) -> dict[str, str]:
    """Source strings of the identified, held and given keys of *result*, for the written damper set.

    Parameters
    ----------
    result : Identification
        What :func:`identify` found.
    """
    n = len(result.training())
    out = {}
    for e in result.estimates:
        if e.status == "identified":
            out[e.key] = (f"identified by damperlab identify from {n} runs: 95 % CI +-{e.ci95:.3g} "
                          f"({(e.rel_ci or 0):.1%}), identifiable")
        elif e.status == "not identifiable":
            out[e.key] = (f"fitted by damperlab identify to {n} runs, NOT identifiable: {e.reason} (95 % CI "
                          f"+-{e.ci95:.3g}, {(e.rel_ci or 0):.1%})")
        elif e.status == "held":
            out[e.key] = f"held at the prior {result.prior_name}: {e.reason}"
    for key, why in result.held.items():
        if key == "mu" and result.temperature.get("per_run"):
            out[key] = why             # not held: the identified law's value at T_ref_C
        out.setdefault(key, f"held at the prior {result.prior_name}: {why}")
    for key in result.known:
        out[key] = "given (--set): known from outside"
    return out


def write_identified(result: Identification, path: str | Path, *, name: str | None = None) -> Path:
    """Write the identified damper as a set of its type with ``[meta] identified_from`` (runs and command).

    Parameters
    ----------
    result : Identification
        What :func:`identify` found.
    path : str or pathlib.Path
        The parameter-set file (TOML).
    name : str, optional
        Name of the set (None: the file's stem).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    runs = [r.file for r in result.runs if r.role == "training"]
    held = [r.file for r in result.runs if r.role == "held-out"]
    meta = {"identified_from": "{ runs = [" + ", ".join(json.dumps(f) for f in runs) + "], held_out = ["
            + ", ".join(json.dumps(f) for f in held) + "], command = " + json.dumps(result.command or "identify")
            + ", prior = " + json.dumps(result.prior_name) + " }"}
    return write_params_toml(result.params, path, name=name,
                             description=f"{result.type} identified from {len(runs)} runs by damperlab identify "
                                         f"(prior {result.prior_name})",
                             sources=identified_sources(result), meta=meta)


__all__ = ["identify", "Identification", "Estimate", "write_identified", "identified_sources", "MIN_TRAINING_RUNS",
           "PRESCREEN_SENSITIVITY", "DISAGREE_REL"]
