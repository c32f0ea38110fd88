"""Report pages for rig data: the processing chain of Section 3.4 and the characteristics of 2.2.2.

- :func:`add_processing` puts one processed record (residual analysis, filter,
  cycle averaging, CVP/F-x) into a :class:`~damperlab.report.Report`.
- :func:`write_processing_report` is ``damperlab process --report DIR``.
- :func:`section` is the demo's "Rig data" section: a synthetic measurement of
  the baseline damper run through the chain, its PVP against the model's,
  energy and d_s, E_NRMS against frequency and the look-up table of 6.2.2.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis.characteristics import (
    cycle_characteristics,
    lut_from_model,
    pvp_from_measurements,
    pvp_from_model,
)
from ..analysis.metrics import compare_with_model
from ..excitation import Sine
from ..measurements.acquisition import DEFAULT_FORCE_NOISE_N, DEFAULT_POSITION_NOISE_M, DEFAULT_SAMPLE_RATE
from ..measurements.filtering import THESIS_CUTOFF_HZ, THESIS_ORDER
from ..measurements.processing import Processed, process_measurement
from ..measurements.residual import residual_analysis
from ..measurements.synthetic import synthesize
from ..models import model_of
from ..params import adjusters, load_damper
from ..params.schema import N_C
from ..plotting import force_label, plot_cycles, plot_enrms_vs_frequency, plot_pvp, pyplot, save, settings_line
from ..solve import simulate
from .demo import display_name, file_part, is_default
from .html import Report

#: bleed setting of the deliberately wrong model in the E_NRMS figure (clicks open, Section 5.2.2)
OFF_CLICKS = 10


def _plot_filtered(pr: Processed, path: Path) -> Path:
    """Raw and filtered force over one period (or the first half second)."""
    plt = pyplot()

    m, rec = pr.measurement, pr.record
    span = pr.average.period if pr.average is not None else min(0.5, m.duration)
    t0 = pr.average.starts[0] if pr.average is not None else m.t[0]
    sel = (m.t >= t0) & (m.t <= t0 + span)
    fig, (ax, az) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [3, 2]})
    ax.plot(m.t[sel], m.F[sel], color="0.6", lw=0.6, label="as measured")
    ax.plot(rec.t[sel], rec.F[sel], color="tab:blue", lw=1.2,
            label=f"filtered, order {rec.order}, {rec.cutoff_hz:.0f} Hz")
    k = np.flatnonzero(sel)[np.argmax(np.abs(rec.F[sel]))]
    n = max(int(0.02 * m.sample_rate), 5)
    zs = slice(max(k - n, 0), min(k + n, m.t.size))
    az.plot(m.t[zs] * 1e3, m.F[zs], ".-", color="0.6", lw=0.6, ms=3)
    az.plot(rec.t[zs] * 1e3, rec.F[zs], color="tab:blue", lw=1.4)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(force_label())
    ax.set_title("load-cell force: raw and zero-phase filtered")
    ax.legend(fontsize=8)
    az.set_xlabel("time [ms]")
    az.set_title("zoom on the force peak")
    for a in (ax, az):
        a.grid(alpha=0.3)
    fig.tight_layout()
    return save(fig, path, tight=False)       # folders made, one-line error


def add_processing(report: Report, pr: Processed, *, prefix: str = "process", what: str = "",
                   reference_cycle: tuple[str, np.ndarray, np.ndarray, np.ndarray] | None = None) -> None:
    """Figures and tables of one processed record; *reference_cycle* (label, x, v, F) is drawn dashed in the CVP."""
    ra = pr.residual
    name = what or pr.measurement.label
    png = save(ra.plot(title=f"Residual analysis (3.1): {name}"), report.figure_path(f"{prefix}_residual.png"))
    report.figure(png, f"Residual R(f_co) (3.1) of the force for filter orders {', '.join(map(str, ra.orders))} "
                       f"(as Fig. 3.5); the noise line is fitted on {ra.fit_band_hz[0]:.0f}-{ra.fit_band_hz[1]:.0f} Hz "
                       f"and meets the residual at the automatic cut-off {ra.auto_cutoff_hz:.0f} Hz.")
    rows = [["automatic cut-off (Winter)", ra.auto_cutoff_hz, "Hz"],
            ["cut-off used", ra.cutoff_hz, "Hz"], ["filter order", ra.order, ""],
            ["noise RMS (fitted on the high-frequency band)", ra.noise_rms, "N"],
            ["noise line intercept (Winter's estimate)", ra.line_intercept, "N"],
            ["signal distortion at the cut-off used", ra.distortion_rms, "N RMS"],
            ["noise passed at the cut-off used", ra.passed_noise_rms, "N RMS"]]
    report.table(["residual analysis", "value", "unit"], rows)
    report.figure(_plot_filtered(pr, report.figure_path(f"{prefix}_filtered.png")),
                  "Force as measured and after the zero-phase Butterworth filter, over one cycle.")
    if pr.average is None:
        return
    av = pr.average
    report.figure(save(av.plot_deviation(), report.figure_path(f"{prefix}_averaging.png")),
                  "RMS deviation R(N_avg) (3.4) between a single cycle and the average of N_avg cycles "
                  "(as Fig. 3.6); dashed: what independent noise of the measured single-cycle RMS gives.")
    report.figure(save(av.plot_cycles(), report.figure_path(f"{prefix}_cycles.png")),
                  "Force over one cycle for several numbers of cycle averages (as Fig. 3.7).")
    report.table(["cycle averaging", "value"], [
        ["cycles averaged N_avg", av.n_avg], ["frequency [Hz]", f"{av.freq:.4g} ({av.freq_source})"],
        ["expected noise reduction 10 log10(N_avg) (3.3) [dB]", av.expected_reduction_db],
        ["measured noise reduction (alternating average) [dB]",
         av.measured_reduction_db if av.measured_reduction_db is not None else "n/a"],
        ["noise RMS of one cycle, after the filter [N]", av.noise_single_rms or "n/a"],
        ["noise RMS of the averaged cycle [N]", av.noise_avg_rms or "n/a"]])
    cycles = [("processed measurement", av.x, av.v, av.F)]
    if reference_cycle is not None:
        cycles.append(reference_cycle)
    report.figure(save(plot_cycles(cycles, title=f"{name}: averaged cycle"), report.figure_path(f"{prefix}_cvp.png")),
                  "CVP with the quarters of Fig. 2.5 (compression BDC to mid-stroke blue, mid-stroke to TDC black; "
                  "rebound TDC to mid-stroke orange, mid-stroke to BDC red) and the force-displacement loop.")


def write_processing_report(pr: Processed, outdir: str | Path) -> Path:
    """``damperlab process --report DIR``: one page with the figures of :func:`add_processing`."""
    report = Report(outdir, f"damperlab process: {pr.measurement.label}")
    if pr.measurement.synthetic:
        report.paragraph("This record is synthetic: made by damperlab's synthetic rig from a model run, "
                         "not measured.", note=True)
    report.section("Noise reduction (thesis Section 3.4)")
    add_processing(report, pr)
    if pr.average is not None:
        c = cycle_characteristics(pr.average.x, pr.average.v, pr.average.F, pr.average.period / pr.average.t.size)
        report.section("Characteristics of the averaged cycle (Sections 2.2.2, 6.2.2)")
        report.table(["quantity", "value"], [[k, v] for k, v in c.items()])
    return report.write()


def section(report: Report, quick: bool = False, params=None) -> None:
    """Demo: the Section 3.4 chain and the characteristics on synthetic measurements of *params* (default: baseline)."""
    default = is_default(params)
    params = load_damper("tfx-baseline") if params is None else params
    amp = params.x_max / 2.0
    n_cyc = 11 if quick else 31
    what = "the baseline damper" if default else f"the damper {display_name(params)}"
    report.section("Rig data: noise reduction and characteristics (thesis 2.2.2, 3.4, 5.3, 6.2.2)",
                   f"A synthetic measurement of {what}, 2 Hz over the full stroke as the thesis' "
                   f"Section 3.4 test, {n_cyc} cycles sampled at {DEFAULT_SAMPLE_RATE:.0f} Hz with "
                   f"{DEFAULT_FORCE_NOISE_N:g} N RMS white load-cell noise and {DEFAULT_POSITION_NOISE_M * 1e3:g} mm "
                   "RMS LVDT noise, is run through the thesis' processing chain: Winter's residual analysis, the "
                   "zero-phase Butterworth filter and time-domain cycle averaging.")
    report.paragraph("All measurements in this section are synthetic (damperlab's synthetic rig: the model plus "
                     "sensor noise). They show what the processing does, not how the real damper behaves.", note=True)
    m = synthesize(params, Sine(2.0, amp, cycles=n_cyc), seed=2)
    pr = process_measurement(m, cutoff="auto", n_cycles=n_cyc - 1, orders=(1, 2, 3, 4))
    thesis = residual_analysis(m.F, m.sample_rate, order=THESIS_ORDER, cutoff_hz=THESIS_CUTOFF_HZ)
    report.paragraph(f"At the thesis' filter (2nd order, 220 Hz) this record has {thesis.distortion_rms:.2f} N RMS "
                     f"signal distortion and {thesis.passed_noise_rms:.2f} N RMS passed noise (thesis, for its 2 Hz "
                     f"test: 3.2 N and 3.5 N); the automatic cut-off is {pr.residual.auto_cutoff_hz:.0f} Hz, lower "
                     "because the model's force has less high-frequency content than the real damper on the rig. "
                     "The passed noise matches by construction: the synthetic rig's 8 N white noise was chosen so.")
    report.table(["2nd order, 220 Hz (Section 3.4.1)", "thesis, measured 2 Hz test",
                  f"synthetic {'baseline' if default else params.name}, 2 Hz"],
                 [["signal distortion RMS [N]", 3.2, thesis.distortion_rms],
                  ["passed noise RMS [N]", 3.5, thesis.passed_noise_rms],
                  ["noise RMS before the filter [N]", "n/a", thesis.noise_rms]])
    if "warnings" in m.metadata:
        report.paragraph(f"Synthetic rig: {m.metadata['warnings']}.", note=True)
    ref = simulate(params, Sine(2.0, amp, cycles=2), out_dt=1.0 / m.sample_rate).last_cycle()   # noise-free
    add_processing(report, pr, prefix="rig_2hz",
                   what="synthetic 2 Hz full-stroke record" + ("" if default else f" of {params.name}"),
                   reference_cycle=("model, noise-free", ref.x[:-1], ref.v[:-1], ref.F[:-1]))

    # PVP of synthetic sine runs against the model's PVP (Fig. 2.4), and E_NRMS (Fig. 5.7)
    freqs = [0.25, 0.5, 1.0, 2.0] if quick else [float(f) for f in np.round(np.geomspace(0.1, 2.5, 8), 3)]
    cycles_per_run = 4 if quick else 6
    runs = [synthesize(params, Sine(f, amp, cycles=cycles_per_run), seed=10 + i) for i, f in enumerate(freqs)]
    measured, processed = pvp_from_measurements(runs, cutoff=THESIS_CUTOFF_HZ)
    simulated = pvp_from_model(params, freqs, amp)
    png = save(plot_pvp([measured, simulated],
                        title=f"PVP, full stroke (amplitude {amp * 1e3:.0f} mm): synthetic runs and the model, "
                              f"{settings_line(params)}"), report.figure_path("rig_pvp.png"))
    report.figure(png, "Force at peak velocity against |v| (as Fig. 2.4), picked separately at the compression "
                       "and rebound peaks of each averaged run (solid, markers) and from the noise-free model "
                       "(dashed).")
    rows = []
    enrms, enrms_off = [], []
    # the deliberately wrong model: the type's first adjuster (the bleed needle n_c of the thesis' damper)
    # OFF_CLICKS clicks away from the damper's own setting
    key = (model_of(params).settings or ("n_c",))[0]
    own = float(getattr(params, key, 0.0) or 0.0)
    top = adjusters(params)[key].max if key in adjusters(params) else N_C.max
    what = "the bleed" if key == "n_c" else f"the adjuster {key}"
    off_nc = own + OFF_CLICKS if own + OFF_CLICKS <= top else own - OFF_CLICKS
    off = params.replace(**{key: float(off_nc)}) if key in params.values else params
    off_text = f"{key} = {off_nc:g}" if default else f"{key} = {off_nc:g} instead of {own:g}"
    for f, p in zip(freqs, processed, strict=False):
        c = cycle_characteristics(p.average.x, p.average.v, p.average.F, p.average.period / p.average.t.size)
        cmp = compare_with_model(p.measurement, params, skip_s=1.0 / f)
        cmp_off = compare_with_model(p.measurement, off, skip_s=1.0 / f)
        enrms.append(cmp.e_nrms)
        enrms_off.append(cmp_off.e_nrms)
        rows.append([f, c["energy_per_cycle_J"], c["d_s_nspm"], cmp.e_rms, 100 * cmp.e_nrms, 100 * cmp_off.e_nrms])
    report.table(["f [Hz]", "energy per cycle (6.20) [J]", "d_s (6.21) [N s/m]", "E_RMS (5.8) [N]",
                  "E_NRMS (5.7) [%]", f"E_NRMS, model at {off_text} [%]"], rows,
                 caption="Synthetic full-stroke runs, filtered at 220 Hz (2nd order) and cycle-averaged; E_RMS and "
                         "E_NRMS compare the filtered record with the model driven by the measured position.")
    png = save(plot_enrms_vs_frequency([(f"model as generated the runs ({key} = {own:g})", freqs, enrms),
                                   (f"model with {what} {OFF_CLICKS} clicks "
                                    f"{'open' if off_nc > own else 'more closed'}", freqs, enrms_off)],
                                  title="E_NRMS against excitation frequency (as Fig. 5.7), synthetic runs"),
               report.figure_path("rig_enrms.png"))
    report.figure(png, "E_NRMS (5.7) of the model against the synthetic runs. With the parameters that generated "
                       "them only sensor noise separates model and runs (LVDT noise enters the model through the "
                       "velocity), so this is the floor a real comparison cannot go below; a model with "
                       f"{what} {OFF_CLICKS} clicks off shows what a wrong setting costs, largest at low speed where "
                       "the bleed carries the flow (thesis Fig. 5.7: within 6 % for the baseline over most "
                       "frequencies).")
    lut = lut_from_model(params)
    csv = lut.to_csv(report.figure_path(file_part(params.name) + "_lut.csv"))
    report.paragraph(f"Look-up table of Section 6.2.2 ({lut.v.size} points, {lut.v[0]:.2f} to {lut.v[-1]:.2f} m/s, "
                     f"PVP of simulated full-stroke sines 0.1 to 2.5 Hz) written to {csv.name}.")
