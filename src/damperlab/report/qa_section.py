"""Demo section (issue 26): production testing of a synthetic batch: parts whose stack stiffness and bleed are
scattered around the nominal, judged against a spec made from the nominal design (`damperlab qa`)."""
from __future__ import annotations

import tempfile
from pathlib import Path

from ..outputs import save_figure
from ..params import load_damper
from ..plotting import pyplot
from ..plotting.qa import plot_bands
from ..qa import synthetic as S
from ..qa.judge import judge_batch, plot_data
from ..qa.spec import spec_from_pvp
from .qa_report import CPK_MIN

#: the OEM velocity set of issue 26 (quick: its two middle speeds) and the test stroke
VELOCITIES = (0.131, 0.262, 0.524, 1.047)
AMPLITUDE_M = 0.025


def section(report, quick: bool = False, params=None) -> None:
    """The production-testing section: spec from the nominal, a scattered batch judged, band plot and Cpk table.

    Parameters
    ----------
    report : damperlab.report.html.Report
        The report to add to.
    quick : bool
        A smaller batch (5 parts at 2 speeds instead of 6 at 4).
    params : DamperParams, optional
        The damper (default tfx-baseline); its stacks are taken as stiffnesses (the scattered form).
    """
    base = S.stiffness_form(params if params is not None else load_damper("tfx-baseline"))
    velocities = VELOCITIES[1:3] if quick else VELOCITIES
    n = 5 if quick else 6
    tol_r, tol_c = 0.06, 0.15
    report.section(
        "Production testing (issue 26)",
        "`damperlab qa spec-from` turns a design into its end-of-line spec (the design's force at each test speed, "
        "as a part is judged, with a band of +-14 % in rebound and +-30 % in compression by default, here tighter: "
        f"+-{tol_r:.0%} and +-{tol_c:.0%}); `damperlab qa SPEC PARTS --out DIR` judges each part's runs (processed "
        "as `damperlab pvp`) and writes the verdicts, Cp/Cpk per point, the yield, CSV, xlsx, HTML and a PDF. "
        f"Here a synthetic batch of {n} parts of {base.name}, stack stiffness scattered by 12 % and bleed diameter "
        f"by 5 % (1 sigma), is tested at {', '.join(f'{v:g}' for v in velocities)} m/s on a "
        f"{AMPLITUDE_M * 1e3:g} mm stroke.")
    pts = S.design_points(base, velocities, AMPLITUDE_M)
    spec = spec_from_pvp(f"{base.name}, end of line (demo)", AMPLITUDE_M,
                         [(str(q.direction), v, q.F_N) for q, v in zip(pts, [v for v in velocities for _ in (0, 1)],
                                                                       strict=True)],
                         tol_rebound=tol_r, tol_compression=tol_c)
    with tempfile.TemporaryDirectory(prefix="damperlab-qa-demo-") as tmp:
        S.write_batch(Path(tmp), base, velocities, AMPLITUDE_M, overrides=S.scattered(base, n, stack_sd=0.12,
                                                                                      bleed_sd=0.05, seed=1))
        result = judge_batch(spec, [tmp])
    bands, parts = plot_data(result)
    fig = plot_bands(bands, parts, title=f"{n} synthetic parts over the spec's bands")
    path = report.figure_path("qa_bands.png")
    save_figure(fig, path, "band plot")
    pyplot().close(fig)
    y = result.yield_ or 0.0
    report.figure(path, f"Every part over its bands (green: the band at each judged speed, dashed: the target); "
                        f"failing points marked with a red cross. {sum(p.passed for p in result.parts)} of {n} parts "
                        f"pass: yield {y:.0%}.")
    report.table(["direction", "v [m/s]", "n", "mean [N]", "std [N]", "lo [N]", "hi [N]", "Cp", "Cpk"],
                 [[str(t.direction), t.v_mps, c.n, f"{c.mean:.1f}" if c.mean is not None else "-",
                   f"{c.std:.1f}" if c.std is not None else "-", f"{t.lo_N:.1f}", f"{t.hi_N:.1f}",
                   f"{c.cp:.2f}" if c.cp is not None else "-", f"{c.cpk:.2f}" if c.cpk is not None else "-"]
                  for t, c in result.stats],
                 f"Batch statistics: sample standard deviation (n - 1), Cp = (hi - lo) / 6 sigma, Cpk = min(hi - mu, "
                 f"mu - lo) / 3 sigma; customers usually ask for Cpk >= {CPK_MIN}.")
    report.table(["serial", "verdict", "failing points"],
                 [[p.serial, "PASS" if p.passed else "FAIL",
                   ", ".join(f"{q.target.direction} {q.target.v_mps:g} m/s ({q.margin:+.0f} N)" for q in p.failed)
                   or "-"] for p in result.parts],
                 "Verdicts: a point passes when lo <= F <= hi (a force on a band edge passes).")
