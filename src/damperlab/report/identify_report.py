"""``damperlab identify --report DIR``: the identification of one damper as an HTML report (and its parts for the demo)."""
from __future__ import annotations

from pathlib import Path

from .html import Report
from .identify_figures import plot_correlation, plot_enrms, plot_overlays


def add_identification(report: Report, result, prefix: str = "identify") -> None:
    """Parameter table with intervals, E_NRMS figure and table, overlays and correlations into *report*.

    Parameters
    ----------
    report : Report
        The report to add to.
    result : damperlab.fit.Identification
        What :func:`damperlab.fit.identify` found.
    prefix : str
        Prefix of the figure file names.
    """
    rows = []
    for e in result.estimates:
        rel = f"+-{e.rel_ci:.1%}" if e.rel_ci is not None else "-"
        rows.append([e.key, e.group, f"{e.value:.5g}", f"{e.prior:.5g}", rel,
                     "yes" if e.identifiable else "no", e.status if e.status != "held" else f"held: {e.reason}"])
    report.table(["key", "part", "value (SI)", "prior", "95 % CI", "identifiable", "status"], rows,
                 f"effective parameters of the {result.type} (prior: {result.prior_name}); held keys keep the prior's "
                 "value")
    held = [[k, v] for k, v in result.held.items() if not any(e.key == k for e in result.estimates)]
    if held:
        report.table(["key held at the prior", "why"], held, "what the runs cannot tell apart, stated")
    report.figure(plot_enrms(result, report.figure_path(f"{prefix}_enrms.png")),
                  "E_NRMS (5.7) per run against its peak speed, colour by setting, gas charge annotated; filled: "
                  "training runs, open squares: held-out runs never used in the fit (cf. Fig. 5.7)")
    if result.validation == "leave-one-setting-out":
        report.figure(plot_enrms(result, report.figure_path(f"{prefix}_enrms_cv.png"), cv=True),
                      "leave-one-setting-out cross-validation: each setting's runs predicted by the damper "
                      "identified without them")
    per_run_T = bool(result.temperature.get("per_run"))       # each run modelled at its own temperature
    report.table(["run", "role", "peak speed [m/s]", "settings"] + (["temperature [degC]"] if per_run_T else [])
                 + ["E_NRMS"] + (["E_NRMS, cross-validated"] if result.validation == "leave-one-setting-out" else []),
                 [[r.file, r.role, f"{r.speed:.3f}", r.setting_label(result.setting_keys + ("p_gas0",))]
                  + ([f"{r.temperature_C:.1f}" if r.temperature_C is not None else "-"] if per_run_T else [])
                  + [f"{100 * (r.e_nrms or 0):.2f} %"] +
                  ([f"{100 * r.e_nrms_cv:.2f} %" if r.e_nrms_cv is not None else "-"]
                   if result.validation == "leave-one-setting-out" else []) for r in result.runs])
    report.figure(plot_overlays(result, report.figure_path(f"{prefix}_overlays.png")),
                  "per run: measured (grey) and identified force against velocity (CVP loop) and position (F-x); "
                  "blue: training, red: held out")
    if len(result.correlation_keys) > 1:
        report.figure(plot_correlation(result, report.figure_path(f"{prefix}_correlation.png")),
                      "correlations of the identified parameters at the optimum: near +-1, the runs trade one "
                      "against the other")
    if result.starts:
        report.table(["start", "cost", "model runs", "best"] + list(result.correlation_keys),
                     [[s["start"], f"{s['cost']:.4g}", s["nfev"], "yes" if s["best"] else ""]
                      + [f"{s['values'].get(k, float('nan')):.4g}" for k in result.correlation_keys]
                      for s in result.starts], "the starts of the refinement and where each ended")
    if result.warnings:
        report.paragraph("Warnings: " + "; ".join(result.warnings), note=True)


def write_identify_report(result, outdir: str | Path) -> Path:
    """Write the HTML report of an identification into *outdir*; returns the path of its index.html.

    Parameters
    ----------
    result : damperlab.fit.Identification
        What :func:`damperlab.fit.identify` found.
    outdir : str or pathlib.Path
        The report folder.
    """
    report = Report(outdir, f"damperlab identify: a {result.type} from {len(result.training())} runs")
    report.section("Identification", f"Command: {result.command}. Validation: {result.validation}. Time: "
                                     f"{result.time_s.get('total_s', 0.0):.1f} s.")
    add_identification(report, result)
    return report.write()


__all__ = ["write_identify_report", "add_identification"]
