"""The two-stage estimation procedure of Section 5.2 and the predictive check of Section 5.3.

:func:`fit_campaign` runs, on a :class:`~damperlab.fit.campaign.Campaign`:

1. stage 1: per-run zeta_v,c and zeta_v,r on the bleed-closed runs
   (:func:`~damperlab.fit.perrun.fit_run`), then k, C1, C2 of (4.38)/(4.39)
   against Re and a_v/a_t,v, giving (5.3)/(5.4);
2. stage 2: with those valve correlations in the model, per-run zeta_b,c and
   zeta_b,r on the bleed-open runs, then (4.35)/(4.36) against Re and a_b/a_t,b,
   giving (5.5)/(5.6);
3. the held-out validation runs are compared with the fitted damper,
   E_NRMS (5.7) per run (Fig. 5.7).

Per-run fits are independent, so they run in parallel worker processes
(``workers``). The fitted damper is written as a parameter-set TOML that
:func:`damperlab.params.load_damper` and every command accept
(:func:`damperlab.fit.pipeline_output.write_params_toml`).
"""
from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import math
import os
import time

import numpy as np

from ..analysis.metrics import compare_with_model
from ..errors import DamperlabError, DamperlabWarning, warn_all
from ..measurements.filtering import lowpass, noise_gains
from ..measurements.settings import SettingsLog, params_for_run
from ..models import MODELS, model_of
from ..params import list_dampers
from ..params.laws import ignored_keys, ignored_message, valve_law
from ..params.loader import DamperParams
from ..plotting import plot_correlation
from ..results import Result
from .campaign import Campaign, check_position
from .correlations import CONSTANTS, CORRELATIONS, CorrelationFit, fit_identified
from .friction import fit_friction
from .perrun import RunFit, fit_run
from .verdict import DEFAULT_MAX_ENRMS, Verdict, check_max_enrms, judge_campaign_fit


@dataclasses.dataclass(frozen=True)
class Validation:
    """A held-out run compared with the fitted damper (Section 5.3).

    Parameters
    ----------
    run : str
        Name of the run.
    n_c : int
        Bleed needle setting [clicks].
    freq_hz : float, optional
        Excitation frequency [Hz], from the run's metadata (None: they give none).
    e_rms : float
        E_RMS (5.8) [N].
    e_nrms : float
        E_NRMS (5.7) (fraction).
    noise_rms : float
        Estimated RMS of the load-cell noise left after the 220 Hz filter [N].
    model_rms : float
        sqrt(E_RMS^2 - noise^2): the part of the misfit the noise cannot explain [N].
    e_rms_truth : float, optional
        Synthetic runs: E_RMS of the true damper itself on the run [N].
    """
    run: str
    n_c: int
    freq_hz: float | None
    e_rms: float
    e_nrms: float
    noise_rms: float           # estimated RMS of the load-cell noise left after the 220 Hz filter [N]
    model_rms: float           # sqrt(E_RMS^2 - noise^2): the part of the misfit the noise cannot explain [N]
    e_rms_truth: float | None = None   # synthetic runs: E_RMS of the true damper itself on the run [N]

    @property
    def fit_rms(self) -> float | None:
        """sqrt(E_RMS^2 - E_RMS,truth^2): the misfit the fitted constants add to what the truth itself leaves [N]."""
        if self.e_rms_truth is None:
            return None
        return math.sqrt(max(self.e_rms ** 2 - self.e_rms_truth ** 2, 0.0))


#: the coefficients of the per-run table of a campaign fit (stage 1: the valves, stage 2: the bleed)
RUN_ZETAS = ("zeta_v_c", "zeta_v_r", "zeta_b_c", "zeta_b_r")


@dataclasses.dataclass(frozen=True)
class CampaignFit(Result):
    """Everything the two-stage procedure found.

    ``to_dict()`` is what ``damperlab fit --json`` prints (:meth:`summary`; the CLI adds the files it wrote),
    ``to_frame()`` the per-run coefficients of both stages with their 95 % half-widths (as the report's tables),
    ``plot(ax)`` the valve correlations (Fig. 5.3) and ``report()`` a text summary.

    Parameters
    ----------
    campaign : str
        Name of the campaign.
    prior : DamperParams
        The damper before the fit.
    fitted : DamperParams
        The damper with the fitted constants.
    stage1 : tuple of RunFit
        Per-run fits of the valve stage.
    stage2 : tuple of RunFit
        Per-run fits of the bleed stage.
    correlations : dict of str to CorrelationFit
        The fitted correlations (5.3)-(5.6) by key.
    validation : tuple of Validation
        The held-out runs compared with the fitted damper.
    time_s : dict of str to float
        Wall time of each stage [s].
    warnings : tuple of str
        Warnings of the fit.
    verdict : Verdict, optional
        The quality gate (:mod:`damperlab.fit.verdict`): fails on an R^2 below 0 or a held-out E_NRMS (5.7)
        above the threshold; :func:`fit_campaign` always sets it.
    """
    campaign: str
    prior: DamperParams = dataclasses.field(repr=False)
    fitted: DamperParams = dataclasses.field(repr=False)
    stage1: tuple[RunFit, ...]
    stage2: tuple[RunFit, ...]
    correlations: dict[str, CorrelationFit]
    validation: tuple[Validation, ...]
    time_s: dict[str, float]
    warnings: tuple[str, ...] = ()
    verdict: Verdict | None = None

    report_title = "campaign fit (Section 5.2)"

    def table(self) -> dict[str, list]:
        """One row per fitted run: run, role, n_c, each coefficient and its 95 % half-width (NaN where the run's
        stage does not fit it), E_RMS and E_NRMS on the plateaus."""
        fits = (*self.stage1, *self.stage2)
        cols: dict[str, list] = {"run": [f.run for f in fits], "role": [f.role for f in fits],
                                 "n_c": [f.n_c for f in fits]}
        for z in RUN_ZETAS:
            cols[z] = [f.zeta.get(z, math.nan) for f in fits]
            cols[f"{z}_ci95"] = [f.ci95.get(z, math.nan) for f in fits]
        cols["e_rms_N"] = [f.e_rms for f in fits]
        cols["e_nrms"] = [f.e_nrms for f in fits]
        return cols

    def plot(self, ax=None):
        """Per-run valve coefficients against Re with the fitted correlations (Fig. 5.3); returns the Figure.

        Parameters
        ----------
        ax : Axes, optional
            Axes to draw on (None: a new figure).
        """
        c = self.correlations
        return plot_correlation([(c["v_c"], "compression"), (c["v_r"], "rebound")], ax,
                                title=f"{self.prior.name}, campaign {self.campaign}: valve coefficients (cf. Fig. 5.3)",
                                equations=CORRELATIONS)

    def constants(self) -> dict[str, float]:
        """The fitted correlation constants under their parameter-set keys (k_v_c, C1_v_c, ... C2_b_r for the
        thesis' damper; the type's own correlations, ``model.fit_stages``, for another)."""
        out: dict[str, float] = {}
        for key in self.correlations:
            out.update(self.correlations[key].param_keys())
        return out

    def identifiable(self) -> dict[str, bool]:
        return {f"{n}_{key}": self.correlations[key].identifiable(n) for key in self.correlations for n in CONSTANTS}

    def summary(self) -> dict:
        cons = self.constants()
        verdict = self.verdict if self.verdict is not None else judge_campaign_fit(self)
        return {
            "verdict": verdict.to_dict(),       # first: the quality gate before the numbers it judges
            "campaign": self.campaign, "damper": self.prior.name,
            "constants": cons,
            # a constant kept at its input value has no interval (null), not an exact one
            "type": self.prior.type,
            "ci95": {f"{n}_{k}": None if n in self.correlations[k].fixed else self.correlations[k].ci95[n]
                     for k in self.correlations for n in CONSTANTS},
            "identifiable": self.identifiable(),
            "r2": {f"r2_{k}": self.correlations[k].r2 for k in self.correlations},
            "per_run": {f.run: {"stage": f.role, "zeta": f.zeta, "ci95": f.ci95, "e_nrms": f.e_nrms}
                        for f in self.stage1 + self.stage2},
            "runs": {"stage1": len(self.stage1), "stage2": len(self.stage2), "validation": len(self.validation)},
            "validation_e_nrms_max": max((v.e_nrms for v in self.validation), default=None),
            "time_s": self.time_s, "warnings": list(self.warnings),
        }


def _fit_task(args):
    """fit_run on a worker (or here): its DamperlabWarnings are returned, to be raised again in the caller's
    process (a worker's own would print raw on its stderr, and a CLI could not say them once)."""
    import warnings

    params, measurement, stage, name, n_c = args
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DamperlabWarning)
        fit = fit_run(params, measurement, stage, name=name, n_c=n_c)
    return fit, [(w.category, str(w.message)) for w in caught if issubclass(w.category, DamperlabWarning)]


def _raise_again(done) -> RunFit:
    fit, found = done
    warn_all(found, stacklevel=4)          # named: the caller of fit_campaign
    return fit


def _map_runs(tasks, pool: cf.Executor | None, progress) -> list[RunFit]:
    """Fit *tasks* (serially, or on the process *pool*), calling progress() after each; results in order."""
    if pool is None or len(tasks) <= 1:
        out = []
        for t in tasks:
            out.append(_raise_again(_fit_task(t)))
            if progress:
                progress()
        return out
    results: list[RunFit | None] = [None] * len(tasks)
    futures = {pool.submit(_fit_task, t): i for i, t in enumerate(tasks)}
    for fut in cf.as_completed(futures):
        results[futures[fut]] = _raise_again(fut.result())
        if progress:
            progress()
    return results  # type: ignore[return-value]


def _sigma(fit: RunFit, name: str) -> float:
    return fit.ci95[name] / 1.96


def _prior(params, key: str) -> dict[str, float]:
    return {n: getattr(params, f"{n}_{key}") for n in CONSTANTS}


def correlation_label(key: str) -> tuple[str, str]:
    """(what, equation) of the loss correlation *key*: the thesis' four, or one a damper type declares.

    Parameters
    ----------
    key : str
        The correlation's key suffix (e.g. "v_c").
    """
    if key in CORRELATIONS:
        return CORRELATIONS[key]
    for model in MODELS.values():
        for st in model.fit_stages.values():
            for lc in st.correlations.values():
                if lc.suffix == key:
                    return lc.what, lc.equation
    return key, ""


def _check_regressors(runs: list[RunFit], key: str, ratio_key: str, coef: str | None = None,
                      passage: str | None = None) -> None:
    """Refuse a run whose fitted model gives no usable Re or area ratio for the correlation *key*, naming it."""
    what, eq = correlation_label(key)
    coef = coef or f"zeta_{key}"
    passage = passage or key
    for r in runs:
        Re, ratio, z = r.Re.get(passage, math.nan), r.ratio.get(ratio_key, math.nan), r.zeta[coef]
        if not (math.isfinite(Re) and Re > 0 and math.isfinite(ratio) and ratio > 0):
            strokes = what.split(", ")[1] if ", " in what else what
            raise DamperlabError(f"run {r.run}: the model fitted to it has Re = {Re:.4g} and area ratio {ratio:.4g} "
                                 f"on its {strokes} strokes ({coef} = {z:.4g}), so it cannot enter "
                                 f"the {what} correlation {eq}; check the run's force and position "
                                 f"(its E_NRMS on the plateaus is {r.e_nrms:.1%})")


def fit_stage_correlations(runs: list[RunFit], params, stage) -> dict[str, CorrelationFit]:
    """The loss correlations a fit stage feeds (``FitStage.correlations``), from its per-run estimates.

    Each is (4.35)/(4.36) or (4.38)/(4.39), k, C1, C2 fitted to the runs' coefficients against their Re and
    area ratio; a constant the runs cannot identify is held at *params*' value (:func:`fit_identified`).

    Parameters
    ----------
    runs : list of RunFit
        Per-run estimates of the stage.
    params : DamperParams
        The damper set (the priors of the constants).
    stage : damperlab.models.FitStage
        The fit stage.
    """
    out = {}
    for coef, lc in stage.correlations.items():
        passage = stage.coefficients[coef]
        _check_regressors(runs, lc.suffix, lc.suffix, coef, passage)
        prior = {n: float(getattr(params, f"{n}_{lc.suffix}")) for n in CONSTANTS}
        out[lc.suffix] = fit_identified(lc.suffix, [r.Re[passage] for r in runs], [r.ratio[lc.suffix] for r in runs],
                                        [r.zeta[coef] for r in runs], float(lc.L_over_D(params)), prior,
                                        zeta_sigma=[_sigma(r, coef) for r in runs])
    return out


def fit_valve_correlations(runs: list[RunFit], params) -> dict[str, CorrelationFit]:
    """The correlations of the type's first fit stage ((5.3)/(5.4) for the thesis' damper) from its run estimates.

    Parameters
    ----------
    runs : list of RunFit
        Per-run estimates of the first stage.
    params : DamperParams
        The damper set (the priors of the constants).
    """
    return fit_stage_correlations(runs, params, list(model_of(params).fit_stages.values())[0])


def fit_bleed_correlations(runs: list[RunFit], params) -> dict[str, CorrelationFit]:
    """The correlations of the type's second fit stage ((5.5)/(5.6) for the thesis' damper).

    Parameters
    ----------
    runs : list of RunFit
        Per-run estimates of the second stage.
    params : DamperParams
        The damper set (the priors of the constants).
    """
    return fit_stage_correlations(runs, params, list(model_of(params).fit_stages.values())[1])


def noise_split(measurement, comparison) -> tuple[float, float]:
    """(noise RMS left in the filtered force, model part sqrt(E_RMS^2 - noise^2)) [N].

    The white load-cell noise sigma is estimated from what the filter removed,
    RMS(F_raw - F_filtered) = g_removed sigma, and what it passes is
    g_passed sigma (:func:`damperlab.measurements.filtering.noise_gains`, Section 3.4.1).

    Parameters
    ----------
    measurement : damperlab.measurements.Measurement
        The raw run.
    comparison : damperlab.analysis.Comparison
        Its comparison with the model (cut-off [Hz], order, E_RMS [N]).
    """
    fs = measurement.sample_rate
    Ff = lowpass(measurement.F, fs, comparison.cutoff_hz, comparison.order)
    passed, removed = noise_gains(comparison.order, comparison.cutoff_hz, fs)
    sigma = float(np.sqrt(np.mean((measurement.F - Ff) ** 2))) / removed
    noise = passed * sigma
    return noise, math.sqrt(max(comparison.e_rms ** 2 - noise ** 2, 0.0))


def _run_params(params, run, explicit, log):
    """*params* with the run's own settings (gas charge, adjusters; n_c goes by the run's role separately)."""
    p, _ = params_for_run(params, run.measurement, explicit, log)
    return p


def _with_n_c(params, n_c: int):
    """*params* at the run's bleed setting n_c, for a type that has the bleed needle (others keep their clicks)."""
    return params.replace(n_c=n_c) if "n_c" in params.schema.by_name else params


def validate(params, runs, *, skip_s: float = 0.0, truth=None, explicit=None, log=None) -> list[Validation]:
    """E_NRMS (5.7) of *params* on held-out runs (Section 5.3, Fig. 5.7).

    *truth* (for synthetic runs: the damper they were made from) is compared
    too: what it leaves is the floor set by the measurement itself (load-cell
    noise, and LVDT noise entering the model through the driving position).

    Parameters
    ----------
    params : DamperParams
        The damper to validate.
    runs : sequence of Run
        The held-out runs.
    skip_s : float
        Time left out at the start of each run [s] (the start-up transient).
    truth : DamperParams, optional
        For synthetic runs, the damper they were made from.
    explicit : mapping, optional
        The ``--set`` overrides, which win over each run's own settings.
    log : damperlab.measurements.settings.SettingsLog, optional
        Collects the settings used and their warnings (None: a new one).
    """
    log = log if log is not None else SettingsLog()
    out = []
    for r in runs:
        cmp_ = compare_with_model(r.measurement, _with_n_c(_run_params(params, r, explicit, log), r.n_c),
                                  skip_s=skip_s)
        noise, model = noise_split(r.measurement, cmp_)
        e_truth = None
        if truth is not None:
            e_truth = compare_with_model(r.measurement, _with_n_c(_run_params(truth, r, explicit, log), r.n_c),
                                         skip_s=skip_s).e_rms
        out.append(Validation(r.name, r.n_c, cmp_.freq_hz, cmp_.e_rms, cmp_.e_nrms, noise, model, e_truth))
    return out


def check_fittable(params) -> None:
    """Refuse a set whose valve law does not read the loss constants that :func:`fit_campaign` estimates.

    The two stages fit k, C1, C2 of each fit stage's correlations ((5.3)-(5.6) for the thesis' damper) and write
    them to the set's keys; a set whose piston valves are on a law that ignores those keys
    (``loss_model = "orifice-gap"``, :data:`damperlab.physics.valves.laws.LAW_KEYS`) would come back
    simulating exactly as it went in, so it is refused in one sentence naming the law and what would do.

    Parameters
    ----------
    params : DamperParams
        The damper set to fit.
    """
    ignored = ignored_keys(params.values)
    found = [(lc.equation, [f"{n}_{lc.suffix}" for n in CONSTANTS if f"{n}_{lc.suffix}" in ignored])
             for stage in model_of(params).fit_stages.values() for lc in stage.correlations.values()]
    found = [(eq, keys) for eq, keys in found if keys]
    if not found:
        return
    law = valve_law(params)
    twin = f"{params.name}-thesis" if f"{params.name}-thesis" in list_dampers() else "tfx-baseline-thesis"
    raise DamperlabError(
        f"damperlab fit estimates the loss constants k, C1, C2 of {', '.join(eq for eq, _ in found)}, but "
        f"{ignored_message(params.name, law, [k for _, keys in found for k in keys])}; fit a set on that law "
        f"(e.g. --damper {twin}, or --set loss_model=thesis-correlations), or fit the {law} law's port areas, "
        "stack stiffnesses and preloads with damperlab identify")


def fit_campaign(campaign: Campaign, params, *, workers: int = 1, progress=None, explicit=None,
                 friction=None, max_enrms: float = DEFAULT_MAX_ENRMS) -> CampaignFit:
    """The two-stage procedure of Section 5.2 on *campaign* for the damper *params* (prior values of the rest).

    Each run is fitted and validated with its own settings (gas charge, adjusters from its metadata or file
    name) where the damper set has the key; *explicit* (the ``--set`` overrides) wins, with a warning.

    *progress*: an object with ``update(n)`` and ``set_description(text)`` (a
    tqdm bar) or None. *friction*: a :class:`~damperlab.fit.friction.FrictionFit` found beforehand (e.g. from
    the chamber pressures, :mod:`damperlab.fit.friction_pressure`): it replaces stage 0 and stays fixed
    through the valve and bleed stages.

    Parameters
    ----------
    campaign : Campaign
        The runs.
    params : DamperParams
        The damper (prior values of what is not fitted).
    workers : int
        Worker processes for the per-run fits.
    progress : tqdm-like, optional
        An object with ``update(n)`` and ``set_description(text)``, or None.
    explicit : mapping, optional
        The ``--set`` overrides, which win over each run's own settings.
    friction : damperlab.fit.friction.FrictionFit, optional
        A friction fit found beforehand; it replaces stage 0 and stays fixed.
    max_enrms : float
        The verdict's threshold on each held-out run's E_NRMS (5.7), a fraction (:mod:`damperlab.fit.verdict`).
    """
    check_max_enrms(max_enrms)
    check_fittable(params)
    log = SettingsLog()
    campaign.check_stages(model=model_of(params))
    for r in campaign.runs:
        check_position(r.measurement, r.name, params.x_max)
    workers = max(1, int(workers))
    times: dict[str, float] = {}

    def tick():
        if progress is not None:
            progress.update(1)

    def stage_label(text):
        if progress is not None:
            progress.set_description(text)

    t0 = time.perf_counter()
    friction_runs = [] if friction is not None else campaign.by_role("friction")
    if friction is not None:            # stage 0 done beforehand (pressure channels): fixed from here on
        params = params.replace(**friction.values)
    elif friction_runs:                 # stage 0 (issue 11): friction from the slow runs, before the valves
        stage_label("stage 0: friction runs")
        friction = fit_friction(params, [r.measurement for r in friction_runs], [r.n_c for r in friction_runs])
        params = params.replace(**friction.values)
        times["stage0_s"] = time.perf_counter() - t0
    stages = list(model_of(params).fit_stages.items())
    # one pool for every stage: a worker's start (imports, compiled kernels from the cache) is paid once
    pool = cf.ProcessPoolExecutor(max_workers=workers) if workers > 1 else None
    fits: list[list[RunFit]] = []
    corr: dict[str, CorrelationFit] = {}
    current = params
    t1 = time.perf_counter()
    try:
        for i, (sname, st) in enumerate(stages):
            t1 = time.perf_counter()
            runs = campaign.by_role(st.role or sname)
            stage_label(f"stage {i + 1}: {sname} runs")
            fits.append(_map_runs([(_run_params(current, r, explicit, log), r.measurement, sname, r.name, r.n_c)
                                   for r in runs], pool, tick))
            found = fit_stage_correlations(fits[-1], current, st)
            corr.update(found)
            for c in found.values():
                current = current.replace(**c.param_keys())
            times[f"stage{i + 1}_s"] = time.perf_counter() - t1
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    s1 = fits[0] if fits else []
    s2 = [f for later in fits[1:] for f in later]
    fitted = current
    if friction_runs:                   # stage 0 again with the fitted loss constants: the hydraulic share H(v)
        friction = fit_friction(fitted, [r.measurement for r in friction_runs], [r.n_c for r in friction_runs])
        fitted = fitted.replace(**friction.values)
    t2 = time.perf_counter()
    stage_label("validation runs")
    val = []
    for r in campaign.by_role("validation"):
        val += validate(fitted, [r], explicit=explicit, log=log)
        tick()
    times["validation_s"] = time.perf_counter() - t2
    times["total_s"] = time.perf_counter() - t0
    warnings = (tuple(campaign.damper_warnings(params.name)) + tuple(campaign.warnings)
                + tuple(w for f in s1 + s2 for w in f.warnings) + tuple(log.warnings))
    result = CampaignFit(campaign.name, params, fitted, tuple(s1), tuple(s2), corr, tuple(val), times, warnings)
    return dataclasses.replace(result, verdict=judge_campaign_fit(result, max_enrms))


def default_workers() -> int:
    return max(1, min(2, os.cpu_count() or 1))


__all__ = ["fit_campaign", "check_fittable", "CampaignFit", "Validation", "validate",
           "fit_valve_correlations", "fit_bleed_correlations", "fit_stage_correlations", "correlation_label",
           "noise_split", "default_workers"]
