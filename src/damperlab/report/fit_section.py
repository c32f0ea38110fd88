"""Report pages for the parameter estimation (Section 5.2) and the predictive quality (Section 5.3).

- :func:`add_fit` puts a :class:`~damperlab.fit.pipeline.CampaignFit` into a
  report: an example run (Fig. 5.2), the per-run coefficients, the correlation
  fits with R^2 (Figs. 5.3-5.5), the constants with their confidence intervals,
  E_NRMS of the held-out runs and the split of the misfit into noise and model.
- :func:`write_fit_report` is ``damperlab fit --report DIR``; with the campaign's
  held-out runs it adds force-position overlays at several bleed settings (Fig. 5.8).
- :func:`section` is the demo's estimation section: a synthetic campaign of the
  baseline with known, changed correlation constants, fitted from the unchanged
  baseline; E_NRMS against frequency on a validation campaign of the modified
  damper (Fig. 5.7) and force-position overlays for several bleed settings (Fig. 5.8).
"""
from __future__ import annotations

import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.metrics import compare_with_model
from ..fit.campaign import Campaign, load_campaign
from ..fit.correlations import CONSTANTS, CORRELATIONS, IDENTIFIABLE_REL_CI
from ..fit.perrun import FIT_POSITION_CUTOFF_HZ, PLATEAU_EDGE_S, model_force, plateau_masks
from ..fit.pipeline import CampaignFit, Validation, correlation_label, fit_campaign, validate
from ..fit.synth import RunSpec, sine_amplitude, standard_design, synthesize_run, validation_design, write_campaign
from ..measurements.synthetic import Disturbance
from ..models import model_of
from ..params import load_damper
from ..physics.fluid import density_and_modulus
from ..plotting import force_label, plot_correlation, plot_enrms_vs_frequency, pyplot
from ..plotting import save as save_figure
from ..solve import simulate
from .demo import display_name, is_default
from .html import Report

#: the thesis' coefficients of determination of (5.3)-(5.6), Section 5.2
THESIS_R2 = {"v_c": 0.8082, "v_r": 0.6608, "b_c": 0.9385, "b_r": 0.9435}


def _plot_run(params, run, fit, path: Path) -> Path:
    """Measured and fitted force of one triangle run against time (Fig. 5.2)."""
    plt = pyplot()
    stage = fit.role
    z = tuple(fit.zeta[n] for n in (("zeta_v_r", "zeta_v_c") if stage == "valve" else ("zeta_b_r", "zeta_b_c")))
    t, x, Fm, Fp = model_force(params, run.measurement, stage, z, n_c=run.n_c)
    fig, (ax, az) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    ax.plot(run.measurement.t - run.measurement.t[0], run.measurement.F, color="0.75", lw=0.5, label="as measured")
    ax.plot(t - t[0], Fm, color="tab:blue", lw=1.0, label="measured, filtered 220 Hz")
    ax.plot(t - t[0], Fp, "k--", lw=1.0, label="model with the fitted constant coefficients (4.33)")
    mc, mr, _, _ = plateau_masks(t, np.gradient(x, t[1] - t[0]), max(PLATEAU_EDGE_S, 0.5 / FIT_POSITION_CUTOFF_HZ))
    fitted = mc | mr
    edges = np.flatnonzero(np.diff(np.concatenate([[0], fitted.astype(int), [0]])))
    for j, (a, b) in enumerate(zip(edges[::2], edges[1::2], strict=False)):
        ax.axvspan(t[a] - t[0], t[b - 1] - t[0], color="tab:orange", alpha=0.12, lw=0,
                   label="constant-velocity parts in the cost" if j == 0 else None)
    ax.set_ylabel(force_label())
    ax.set_title(f"run {run.name}: " + ", ".join(f"{k} = {v:.4f}" for k, v in fit.zeta.items()))
    ax.legend(fontsize=8)
    az.plot(t - t[0], x * 1e3, color="tab:green", lw=1.0)
    az.set_ylabel("x [mm]")
    az.set_xlabel("time [s]")
    for a in (ax, az):
        a.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path, tight=False)


def _truth_of(truth) -> dict[str, dict[str, float]] | None:
    if truth is None:
        return None
    return {k: {n: getattr(truth, f"{n}_{k}") for n in CONSTANTS} for k in CORRELATIONS}


def add_fit(report: Report, result: CampaignFit, campaign: Campaign, *, prefix: str = "fit", truth=None,
            truth_zetas: dict[str, dict[str, float]] | None = None, validation: bool = True) -> None:
    """Tables and figures of one campaign fit; *truth* (a damper) and *truth_zetas* (run -> name -> zeta) when known."""
    runs = {r.name: r for r in campaign.runs}
    # Fig. 5.2: one stage-1 and one stage-2 run
    for fit in (result.stage1[len(result.stage1) // 2], result.stage2[-1]):
        params = result.prior if fit.role == "valve" else result.fitted
        p = _plot_run(params, runs[fit.run], fit, report.figure_path(f"{prefix}_run_{fit.run}.png"))
        report.figure(p, f"Run {fit.run} (stage {1 if fit.role == 'valve' else 2}): the model, driven by the "
                         "measured (filtered) position, with the per-run coefficients the optimiser (5.1)-(5.2) "
                         "found on the constant-velocity parts, shaded (cf. Fig. 5.2). The reversals are left out of "
                         "the cost, since a constant coefficient cannot hold while Re and the shim lift change; the "
                         "model's bumps beside them come from the 20 Hz low-pass of the driving position (which keeps "
                         "LVDT noise out of the model's velocity) and lie outside the fitted parts.")
    # per-run table
    head = ["run", "n_c", "v_c [m/s]", "v_r [m/s]", "coefficient", "value", "95 % CI", "Re", "a/a_t", "lift [\u00b5m]",
            "E_NRMS plateaus"]
    if truth_zetas:
        head += ["truth", "error"]
    rows = []
    worst = 0.0
    for fit in result.stage1 + result.stage2:
        for name, val in fit.zeta.items():
            key = name[5:]                          # v_c, v_r, b_c, b_r
            d = key[-1]
            ratio = fit.ratio[key] if key in fit.ratio else fit.ratio["b"]
            row = [fit.run, fit.n_c, f"{fit.speed['c']:.3f}", f"{fit.speed['r']:.3f}", name, f"{val:.5f}",
                   f"+-{fit.ci95[name]:.1e} ({fit.rel_ci(name):.1%})", f"{fit.Re[key]:.0f}", f"{ratio:.3g}",
                   f"{fit.lift[d] * 1e6:.1f}", f"{fit.e_nrms:.2%}"]
            if truth_zetas:
                zt = truth_zetas[fit.run][name]
                worst = max(worst, abs(val / zt - 1))
                row += [f"{zt:.5f}", f"{val / zt - 1:+.2%}"]
            rows.append(row)
    report.table(head, rows, "Per-run flow-resistance coefficients (5.1)-(5.2) with 95 % confidence intervals from "
                             "the Jacobian (covariance inflated by the residuals' correlation time), the model's "
                             "Reynolds number (4.30), area ratio (4.36)/(4.40) and shim tip lift (B.6) on the "
                             "plateaus, and E_NRMS of the fit there")
    if truth_zetas:
        report.paragraph(f"Per-run coefficients against the truth (the truth model's own flows on the plateau, "
                         f"zeta = Q / (a sqrt(2 dp / rho))): largest error {worst:.2%} (issue bar: 2 %).")
    # correlation figures (Figs. 5.3-5.5)
    tr = _truth_of(truth)
    c = result.correlations
    p = save_figure(plot_correlation([(c["v_c"], "compression"), (c["v_r"], "rebound")], truth=tr,
                                     equations=CORRELATIONS,
                                     title="valve flow-resistance coefficients, stage 1 (cf. Fig. 5.3)"),
                    report.figure_path(f"{prefix}_valve.png"))
    report.figure(p, f"Stage 1: per-run valve coefficients (bleed closed) and the fitted (4.38)/(4.39): "
                     f"R^2 = {c['v_c'].r2:.4f} (compression), {c['v_r'].r2:.4f} (rebound); thesis 0.8082 and 0.6608.")
    groups = [f.n_c for f in result.stage2]
    for key, fig_no, what in (("b_c", "5.4", "compression"), ("b_r", "5.5", "rebound")):
        p = save_figure(plot_correlation([(c[key], what)], group=groups, truth=tr, equations=CORRELATIONS,
                                         title=f"bleed flow-resistance coefficients, {what} (cf. Fig. {fig_no})"),
                        report.figure_path(f"{prefix}_bleed_{key[-1]}.png"))
        report.figure(p, f"Stage 2: per-run bleed coefficients during {what} for each needle setting and the "
                         f"fitted {CORRELATIONS[key][1]}, R^2 = {c[key].r2:.4f} (thesis {THESIS_R2[key]}).")
    # constants
    head = ["constant", "fitted", "95 % CI", "identified", "input (thesis (5.3)-(5.6))"]
    if truth is not None:
        head += ["truth", "error"]
    rows = []
    for key in CORRELATIONS:
        cf = c[key]
        for n in CONSTANTS:
            k = f"{n}_{key}"
            status = "kept at input" if n in cf.fixed else ("yes" if cf.identifiable(n) else "no")
            row = [k, f"{cf.values[n]:.4g}", "-" if n in cf.fixed else f"+-{cf.ci95[n]:.2g} ({cf.rel_ci(n):.1%})",
                   status, f"{getattr(result.prior, k):.4g}"]
            if truth is not None:
                tv = getattr(truth, k)
                row += [f"{tv:.4g}", f"{cf.values[n] / tv - 1:+.1%}"]
            rows.append(row)
    report.table(head, rows, f"The twelve correlation constants. A constant counts as identified when its 95 % "
                             f"interval is within {IDENTIFIABLE_REL_CI:.0%} of its value; one the campaign cannot "
                             "identify is kept at the input damper's value and the rest refitted. The intervals "
                             "are conditional: they hold a constant kept at its input value, and in stage 2 the "
                             "stage-1 valve correlations, fixed, so a bias those carry in (the wrong k of the "
                             "valves; a 0.3 % valve error becomes several times that in the compression bleed "
                             "coefficient, which carries a small share of the flow) is not inside them.")
    fixed = [f"{n}_{k}" for k in CORRELATIONS for n in c[k].fixed]
    if fixed:
        report.paragraph(f"Not identifiable by this campaign: {', '.join(fixed)}. For the shim-stack valves the lift "
                         "term C2 (a_v/a_t,v)^2 of (4.39) is tens of times the viscous term k 64/Re L/D at every "
                         "speed the rig can run (both fall with speed), so the runs cannot tell k from C1 and C2; "
                         "what the valve flow needs over the measured range is fixed by C1 and C2.")
    # validation and noise/model split
    if validation and result.validation:
        add_validation(report, [("held-out runs, " + result.prior.name, result.validation)],
                       prefix=f"{prefix}_heldout", title="E_NRMS on the held-out runs")
    shares = {k: c[k].noise_share() for k in CORRELATIONS}
    report.paragraph("Noise against model in the correlation fits: the per-run estimates scatter about the fitted "
                     "correlations by a relative RMS of " +
                     ", ".join(f"{k} {np.sqrt(np.mean((c[k].predict(c[k].Re, c[k].ratio) / c[k].zeta - 1) ** 2)):.2%}"
                               for k in CORRELATIONS) +
                     "; the per-run confidence intervals (noise) explain " +
                     ", ".join(f"{k} {shares[k]:.0%}" for k in CORRELATIONS) + " of that scatter's variance. "
                     "What the noise does not explain is model error of the correlation: here that is the "
                     "propagated stage-1 error in stage 2, and k kept at the input value.")


def add_validation(report: Report, series: Sequence[tuple[str, Sequence[Validation]]], *, prefix: str,
                   title: str) -> None:
    """E_NRMS against frequency (Fig. 5.7) and a table splitting E_RMS into noise and model."""
    plot_series = []
    rows = []
    with_truth = any(v.e_rms_truth is not None for label, vals in series for v in vals)
    for label, vals in series:
        by_nc: dict[int, list[Validation]] = {}
        for v in vals:
            by_nc.setdefault(v.n_c, []).append(v)
            row = [label, v.run, v.n_c, v.freq_hz, f"{v.e_nrms:.2%}", f"{v.e_rms:.1f}", f"{v.noise_rms:.1f}",
                   f"{v.model_rms:.1f}"]
            if with_truth:
                row += ["-" if v.e_rms_truth is None else f"{v.e_rms_truth:.1f}",
                        "-" if v.fit_rms is None else f"{v.fit_rms:.1f}"]
            rows.append(row)
        for n_c, vs in sorted(by_nc.items()):
            vs = [v for v in vs if v.freq_hz]
            plot_series.append((f"{label}, n_c = {n_c}", [float(v.freq_hz or 0.0) for v in vs],
                                [v.e_nrms for v in vs]))
    p = save_figure(plot_enrms_vs_frequency(plot_series, title=title), report.figure_path(f"{prefix}_enrms.png"))
    report.figure(p, f"{title} (5.7) against excitation frequency (cf. Fig. 5.7; thesis: within 6 % for the "
                     "baseline and 7 % for the modified damper above 0.5 Hz).")
    head = ["campaign", "run", "n_c", "f [Hz]", "E_NRMS", "E_RMS [N]", "load-cell noise [N]", "rest [N]"]
    caption = ("E_RMS (5.8) split into the load-cell noise left after the 220 Hz filter (estimated from what the "
               "filter removed) and the rest, sqrt(E_RMS^2 - noise^2): model error plus the LVDT noise that enters "
               "the model through the driving position")
    if with_truth:
        head += ["E_RMS of the truth [N]", "added by the fit [N]"]
        caption += ("; for synthetic runs also E_RMS of the true damper on the same run (the floor the measurement "
                    "sets) and what the fitted constants add to it, sqrt(E_RMS^2 - E_RMS,truth^2)")
    report.table(head, rows, caption)


def _plot_overlays(cmps: Sequence[tuple[int, Any]], path: Path, title: str) -> Path:
    """Force against position, measured (solid) and predicted (dashed), per needle setting (Fig. 5.8)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (n_c, cmp_) in enumerate(cmps):
        col = colors[i % len(colors)]
        period = 1.0 / cmp_.freq_hz if cmp_.freq_hz else np.inf     # no frequency in the metadata: all of it
        sel = cmp_.t >= cmp_.t[-1] - period          # the last cycle
        ax.plot(cmp_.x[sel] * 1e3, cmp_.F_measured[sel], "-", color=col, lw=1.2,
                label=f"n_c = {n_c}: measured (E_NRMS {cmp_.e_nrms:.2%})")
        ax.plot(cmp_.x[sel] * 1e3, cmp_.F_model[sel], "--", color="k", lw=0.9,
                label="model (fitted correlations)" if i == 0 else None)
    ax.set_xlabel("position x [mm]")
    ax.set_ylabel(force_label())
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path, tight=False)


#: Fig. 5.8 of a user's campaign: held-out runs at up to this many needle settings, each the one nearest 1 Hz
OVERLAY_SETTINGS = 4


def add_overlays(report: Report, result: CampaignFit, campaign: Campaign, *, prefix: str = "fit") -> None:
    """Fig. 5.8 from a campaign's held-out runs: measured and predicted force against position per needle setting."""
    by_nc: dict[int, list] = {}
    for r in campaign.by_role("validation"):
        by_nc.setdefault(r.n_c, []).append(r)
    if len(by_nc) < 2:
        report.paragraph(f"The campaign's held-out runs use {len(by_nc)} needle setting(s); the overlays of Fig. 5.8 "
                         "need held-out runs at two or more.", note=True)
        return
    settings = sorted(by_nc)
    if len(settings) > OVERLAY_SETTINGS:     # spread over the range: the ends and evenly between
        settings = [settings[i] for i in np.unique(np.linspace(0, len(settings) - 1, OVERLAY_SETTINGS).round().astype(int))]
    cmps, names = [], []
    for n_c in settings:
        run = min(by_nc[n_c], key=lambda r: abs(np.log((r.frequency() or 1e-3) / 1.0)))
        cmps.append((n_c, compare_with_model(run.measurement, result.fitted.replace(n_c=n_c))))
        names.append(run.name)
    p = _plot_overlays(cmps, report.figure_path(f"{prefix}_bleed_overlays.png"),
                       f"{result.prior.name}, held-out runs: measured (solid) and predicted (dashed)")
    report.figure(p, "Force against position of held-out runs at several bleed-needle settings (last cycle; runs "
                     f"{', '.join(names)}): measured (solid, filtered 220 Hz) and the fitted model driven by the "
                     "measured position (dashed) (cf. Fig. 5.8).")


def write_fit_report(result: CampaignFit, campaign: Campaign, outdir: str | Path) -> Path:
    """``damperlab fit --report DIR``: the fit of one campaign as an HTML report."""
    report = Report(outdir, f"damperlab fit: campaign {result.campaign}, damper {result.prior.name}")
    if result.verdict is not None:      # the quality gate first, as the CLI says it (damperlab.fit.verdict)
        report.paragraph(result.verdict.line(), note=not result.verdict.passed)
    if set(result.correlations) != set(CORRELATIONS):      # another type's correlations: the tables only
        return _generic_fit_report(report, result)
    synthetic = any(r.measurement.synthetic for r in campaign.runs)
    if synthetic:
        report.paragraph("The campaign's runs say they are synthetic (damperlab's synthetic rig), not measurements.",
                         note=True)
    report.section("Estimation (Section 5.2)",
                   f"{len(result.stage1)} stage-1 runs (bleed closed), {len(result.stage2)} stage-2 runs (bleed "
                   f"open), {len(result.validation)} held-out validation runs; fitted in "
                   f"{result.time_s['total_s']:.1f} s.")
    add_fit(report, result, campaign)
    if result.validation:
        add_overlays(report, result, campaign)
    else:
        report.paragraph("The campaign has no held-out validation runs, so this report cannot show how well the "
                         "fitted damper predicts other runs (E_NRMS (5.7), Figs. 5.7 and 5.8): add sines at other "
                         "speeds and needle settings (role validation).", note=True)
    if result.warnings:
        report.paragraph("Warnings: " + "; ".join(result.warnings), note=True)
    return report.write()


def _generic_fit_report(report: Report, result: CampaignFit) -> Path:
    """The fit of a type whose loss correlations are not the thesis' four: per-run and constants tables."""
    report.section("Estimation (Section 5.2)",
                   f"A {result.prior.type}: {len(result.stage1)} first-stage and {len(result.stage2)} later-stage runs, "
                   f"{len(result.validation)} held-out runs; fitted in {result.time_s['total_s']:.1f} s.")
    report.table(["run", "stage", "coefficients (95 % CI)", "E_NRMS"],
                 [[f.run, f.role, ", ".join(f"{k} = {v:.4g} +- {f.ci95[k]:.2g}" for k, v in f.zeta.items()),
                   f"{100 * f.e_nrms:.2f} %"] for f in result.stage1 + result.stage2], "per-run coefficients (4.33)")
    rows = []
    for key, c in result.correlations.items():
        what, eq = correlation_label(key)
        for n in CONSTANTS:
            rows.append([f"{n}_{key}", f"{what} {eq}", f"{c.values[n]:.4g}",
                         "kept at the input" if n in c.fixed else f"+-{c.ci95[n]:.2g}",
                         "yes" if c.identifiable(n) else "no", f"{c.r2:.4f}"])
    report.table(["constant", "correlation", "value", "95 % CI", "identifiable", "R^2"], rows,
                 "the type's loss correlations (model.fit_stages)")
    if result.validation:
        report.table(["held-out run", "E_NRMS"], [[v.run, f"{100 * v.e_nrms:.2f} %"] for v in result.validation])
    if result.warnings:
        report.paragraph("Warnings: " + "; ".join(result.warnings), note=True)
    return report.write()


def section(report: Report, quick: bool = False, params=None) -> None:
    """Demo: estimation from a synthetic campaign with known truth, and validation on the modified damper.

    The demonstration always runs on tfx-baseline-thesis, the set with the thesis' correlations (5.3)-(5.6) that
    the estimation fits (its truth is a changed baseline); with another
    damper *params* it says so, and with *quick* it is left out with a note.
    """
    title = "Parameter estimation and predictive quality (thesis 5.2, 5.3)"
    other = None if is_default(params) else display_name(params)
    if other is not None and quick:
        report.section(title)
        report.paragraph(f"Left out in quick mode: this section is the known-truth demonstration of the estimation "
                         f"on tfx-baseline-thesis, not a property of {other}; run without --quick to include it, or fit "
                         "your own rig campaign with `damperlab fit`.", note=True)
        return
    base = load_damper("tfx-baseline-thesis")
    scale = {}
    for k in CORRELATIONS:
        scale[f"C1_{k}"] = getattr(base, f"C1_{k}") * 1.3
        scale[f"k_{k}"] = getattr(base, f"k_{k}") * 0.7
    truth = base.replace(**scale)
    design = standard_design(quick=quick)
    report.section(title,
                   "A two-stage campaign (Section 5.2) is measured on damperlab's synthetic rig from a baseline "
                   "damper whose correlation constants were changed (C1 x 1.3 and k x 0.7 in all four "
                   "correlations) and fitted from the unchanged baseline, so that every estimate can be checked "
                   f"against a known truth. Campaign: {sum(s.role == 'valve' for s in design)} bleed-closed "
                   f"triangles (stage 1), {sum(s.role == 'bleed' for s in design)} bleed-open triangles at "
                   f"n_c = {', '.join(str(n) for n in sorted({s.n_c for s in design if s.role == 'bleed'}))} (stage 2) "
                   f"and {sum(s.role == 'validation' for s in design)} held-out sines at other speeds and "
                   "settings; 8 N RMS load-cell and 0.02 mm LVDT noise, 2 kHz.")
    report.paragraph("All runs here are synthetic: model output plus sensor noise. They test the estimation "
                     "procedure, not the thesis' damper.", note=True)
    if other is not None:
        report.paragraph(f"This section stays the known-truth demonstration on tfx-baseline-thesis (and tfx-modified-thesis), "
                         f"whatever damper the rest of the report is about: it checks the estimation procedure "
                         f"against a truth it knows and says nothing about {other}. Fit {other}'s own rig "
                         "campaign with `damperlab fit`.", note=True)

    def zeta_truth(spec):
        p = truth.replace(n_c=spec.n_c)
        r = simulate(p, spec.excitation(), out_dt=5e-4)
        mc, mr, _, _ = plateau_masks(r.t, r.v)
        model = model_of(p)
        c = model.derived(p, model.constants(p)) if model.derived else {}

        def rho(pr):
            return np.array([density_and_modulus(x, p.rho_l0, p.beta_l, p.rho_gas0, p.f_m, p.kappa, p.p_0)[0]
                             for x in pr])
        dpc, dpr = (r.p_c - r.p_r)[mc], (r.p_r - r.p_c)[mr]
        sc, sr = np.sqrt(2 * dpc / rho(r.p_c[mc])), np.sqrt(2 * dpr / rho(r.p_r[mr]))
        out = {"zeta_v_c": np.median(r.Q_v_c[mc] / (c["a_v_c"] * sc)), "zeta_v_r": np.median(r.Q_v_r[mr] / (c["a_v_r"] * sr))}
        if spec.n_c:
            out |= {"zeta_b_c": np.median(r.Q_b_c[mc] / (c["a_b"] * sc)), "zeta_b_r": np.median(r.Q_b_r[mr] / (c["a_b"] * sr))}
        return {k: float(v) for k, v in out.items()}

    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp) / "baseline"
        write_campaign(truth, d, design, seed=1)
        campaign = load_campaign(d)
        result = fit_campaign(campaign, base, workers=1)
        tz = {s.name: zeta_truth(s) for s in design if s.role != "validation"}
        report.paragraph(f"Fit: {len(result.stage1) + len(result.stage2)} runs in {result.time_s['stage1_s'] + result.time_s['stage2_s']:.1f} s "
                         f"(serial), validation {result.time_s['validation_s']:.1f} s; the 25-run bar of 60 s on 2 "
                         "cores is benchmarked by benchmarks/bench_fit.py.")
        add_fit(report, result, campaign, prefix="fit_demo", truth=truth, truth_zetas=tz, validation=False)
        held_out = validate(result.fitted, campaign.by_role("validation"), truth=truth)

        # Section 5.3 on another damper: the modified stacks and gas charge, same (true) correlations
        mod = load_damper("tfx-modified-thesis")
        mod_truth = mod.replace(**{k: getattr(truth, k) for k in result.constants()})
        mod_fitted = mod.replace(**result.constants())
        vd = validation_design(quick=quick)
        d2 = Path(tmp) / "modified"
        write_campaign(mod_truth, d2, vd, seed=100)
        vcamp = load_campaign(d2)
        vals = validate(mod_fitted, vcamp.by_role("validation"), truth=mod_truth)
        report.paragraph("Predictive quality on another damper (Section 5.3): a validation campaign of sines on "
                         "tfx-modified-thesis (Table E.2 stacks, 11 bar, 65 mm gas column) made with the true "
                         "correlations, predicted by tfx-modified-thesis carrying the constants fitted on the baseline.")
        add_validation(report, [("held-out, tfx-baseline-thesis", held_out), ("tfx-modified-thesis", vals)],
                       prefix="fit_demo_validation", title="E_NRMS, baseline held-out runs and modified damper")
        worst = max(v.e_nrms for v in held_out + vals)
        added = max(v.fit_rms or 0.0 for v in held_out + vals)
        floor = np.mean([v.e_rms_truth for v in held_out + vals])
        report.paragraph(f"Largest E_NRMS over all held-out runs: {worst:.2%} (issue bar: 2 %). Most of E_RMS is "
                         f"the measurement's own floor: the true damper itself leaves {floor:.1f} N on average "
                         "(the 3.4 N of load-cell noise after the filter, and the 0.02 mm LVDT noise that the 50 Hz "
                         "position filter passes into the model's velocity); the fitted constants add at most "
                         f"{added:.1f} N RMS to that.")

        # Fig. 5.8: the modified damper at 1 Hz for several needle settings
        cmps = []
        for i, n_c in enumerate((0, 4, 8, 40) if not quick else (0, 8)):
            spec = RunSpec("validation", n_c, "sine", 1.0, sine_amplitude(1.0, n_c), 2.0)
            m = synthesize_run(mod_truth, spec, seed=300 + i)
            cmps.append((n_c, compare_with_model(m, mod_fitted.replace(n_c=n_c))))
        p = _plot_overlays(cmps, report.figure_path("fit_demo_bleed_overlays.png"),
                           "tfx-modified-thesis, 1 Hz, 35 mm: measured (solid) and predicted (dashed)")
        report.figure(p, "Force against position of the modified damper at 1 Hz for several bleed-needle settings: "
                         "synthetic measurement (solid, filtered) and the model with the constants fitted on the "
                         "baseline campaign (dashed) (cf. Fig. 5.8).")

        # where the thesis' R^2 come from: unmodelled physics, not sensor noise
        if not quick:
            _unmodelled(report, base, truth, design, Path(tmp) / "friction", result)


def _unmodelled(report: Report, base, truth, design, d: Path, clean: CampaignFit) -> None:
    """Fit a campaign whose truth has physics the fitted model lacks: seal friction and a 5 Hz rig wave."""
    rough = truth.replace(F_f=40.0)
    write_campaign(rough, d, [s for s in design if s.role != "validation"] +
                   [s for s in design if s.role == "validation"], seed=7, disturbance=Disturbance(25.0, 5.0))
    res = fit_campaign(load_campaign(d), base, workers=1)
    rows = [[k, f"{clean.correlations[k].r2:.5f}", f"{res.correlations[k].r2:.4f}", THESIS_R2[k],
             f"{res.correlations[k].noise_share():.0%}"] for k in CORRELATIONS]
    report.table(["correlation", "R^2, sensor noise only", "R^2, with 40 N friction and a 25 N 5 Hz wave",
                  "R^2, thesis", "share of scatter explained by noise (with friction)"], rows,
                 "Where the thesis' R^2 come from")
    worst = max(v.e_nrms for v in res.validation) if res.validation else float("nan")
    report.paragraph(
        "Noise against model: with sensor noise alone (8 N, the thesis' 3.5 N after filtering) the per-run "
        "coefficients scatter about their correlations by a fraction of a per cent and R^2 is 0.9999 or better, so "
        "the thesis' 0.66-0.94 cannot come from the load cell's noise. When the synthetic damper has physics the "
        "fitted model lacks, here 40 N of seal friction (Section 7.2) and the 25 N, 5 Hz wave of Fig. 5.2, the "
        "per-run coefficients absorb it (a friction force looks like extra loss at low speed) and R^2 falls "
        "towards the thesis' values, while the run estimates' own confidence intervals explain only the share in "
        f"the last column: the rest is model error. Held-out E_NRMS then reaches {worst:.2%}.")
