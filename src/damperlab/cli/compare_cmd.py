"""``damperlab compare``: the model driven by the measured position against the measured force (5.7)-(5.8)."""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import cast

from ..conventions import Convention
from ..errors import DamperlabError
from ..plotting import check_figure_path
from ..units import parse_quantity
from .common import add_damper_args, damper_from_args, emit_json, load_measurement, named, parse_cutoff, parse_order
from .rig_args import add_read_args, expand_inputs


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compare", help="E_RMS and E_NRMS of the model against measured runs (Section 5.3)",
                       description="Filter the measured force and position, drive the damper model with the "
                                   "filtered position and compare forces sample by sample: E_RMS (5.8) and "
                                   "E_NRMS (5.7). Prints a JSON summary (one file: e_rms_N, e_nrms at the top "
                                   "level; several files: a list under 'runs').")
    p.add_argument("measured", nargs="+", metavar="MEASURED", help="measurement files (any export) or folders of runs; "
                   "each run's own settings (n_c, p_gas0, adjusters in its metadata or file name) are applied to "
                   "the damper where the set has the key")
    add_damper_args(p)
    p.add_argument("--cutoff", default=None, metavar="auto|HZ",
                   help="force low-pass cut-off: a frequency (default 220 Hz, the thesis' choice; 'auto' for a record "
                        "sampled too slowly for it) or 'auto' (Winter's residual analysis)")
    p.add_argument("--order", default="2", metavar="N", help="Butterworth order (default 2)")
    # the default is damperlab.analysis.metrics.POSITION_CUTOFF_HZ, taken in run: that module loads scipy, which
    # --help does not (tests/test_cli_startup.py ties the number written here to it)
    p.add_argument("--position-cutoff", default=None, metavar="HZ",
                   help="position low-pass cut-off (default 50 Hz: above the rig controller's "
                        "32 Hz bandwidth, Section 3.1)")
    p.add_argument("--skip", default="0", metavar="S",
                   help="leave the first S seconds out of the comparison (start-up transient; default 0)")
    p.add_argument("--resample", action="store_true",
                   help="interpolate an unevenly sampled file onto a uniform grid (reported) instead of refusing it")
    p.add_argument("--plot", metavar="PNG", help="measured and model force against time, one panel per file")
    p.add_argument("--enrms-plot", metavar="PNG", help="E_NRMS against excitation frequency (Fig. 5.7)")
    add_read_args(p)
    p.add_argument("--convention", choices=[c.value for c in Convention], default=Convention.THESIS.value,
                   help="sign of the forces drawn in --plot: thesis (compression negative, as (4.5); default) or dyno "
                        "(compression positive)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..analysis.metrics import POSITION_CUTOFF_HZ, compare_with_model
    from ..measurements.cycles import estimate_frequency
    from ..measurements.processing import averaged_cycle, measurement_warnings
    from ..measurements.residual import residual_analysis
    from ..plotting import plot_comparisons, plot_enrms_vs_frequency, save

    for png in (args.plot, args.enrms_plot):
        if png:
            check_figure_path(png)                   # before any work
    from ..measurements.channels import describe_guess
    from ..measurements.settings import SettingsLog, params_for_run
    from ..params import parse_set_option

    base = damper_from_args(args)
    explicit = parse_set_option(args.set)
    log = SettingsLog()
    cutoff, order = parse_cutoff(args.cutoff if args.cutoff is not None else "220"), parse_order(args.order)
    fx = POSITION_CUTOFF_HZ if args.position_cutoff is None else \
        parse_quantity(args.position_cutoff, name="--position-cutoff", expected="frequency", default_unit="Hz")
    skip = parse_quantity(args.skip, name="--skip", expected="time", default_unit="s")
    runs, comparisons, freqs = [], [], []
    for path in expand_inputs(args.measured, args):
        m = load_measurement(path, args.resample, args)
        n_before = len(log.warnings)
        params, applied = params_for_run(base, m, explicit, log)
        try:
            use = cutoff
            if args.cutoff is None and not isinstance(cutoff, str) and cutoff >= 0.45 * m.sample_rate:
                use = "auto"                                        # the default does not fit a slow record
            fc: float | None = (residual_analysis(m.F, m.sample_rate, order=order).cutoff_hz
                                if isinstance(use, str) else float(use))
            if args.cutoff is None and averaged_cycle(m) is not None:
                fc = None                                 # an averaged cycle keeps the filter it went through
            c = compare_with_model(m, params, cutoff_hz=fc, order=order, position_cutoff_hz=fx, skip_s=skip)
        except DamperlabError as exc:
            raise named(path, exc) from None
        f, source = c.freq_hz, "file metadata"
        if f is None:
            try:
                f, source = estimate_frequency(m.t, m.x), "detected from the position"
            except DamperlabError:              # any trajectory can be compared; only Fig. 5.7 needs a frequency
                f, source = None, "none: the position is not periodic"
                from ..measurements.sanity import check_trajectory_cycles
                check_trajectory_cycles(path, m.x, "compare")       # but not one cycle of a test
                if args.enrms_plot:
                    raise DamperlabError(f"{path}: --enrms-plot draws E_NRMS against the excitation frequency, but "
                                         "this record's position is not periodic (if it is, give freq_hz in the "
                                         "file's metadata)") from None
        from ..measurements.sanity import check_cycles
        if averaged_cycle(m) is None:                    # one averaged cycle is compared at its steady state
            check_cycles(path, f, m.span, "compare")
        comparisons.append(c)
        freqs.append(f)
        runs.append({"input": m.label, "synthetic": m.synthetic, "columns": describe_guess(m), "damper": params.name,
                     **c.summary(),
                     "freq_hz": f, "freq_source": source, "settings_from_file": applied})
        runs[-1]["warnings"] = measurement_warnings(m) + log.warnings[n_before:] + runs[-1]["warnings"]
    params = base
    summary: dict = dict(runs[0]) if len(runs) == 1 else {"damper": params.name, "runs": runs}
    if args.plot:
        import dataclasses
        if args.convention == "dyno":
            comparisons = [dataclasses.replace(c, F_measured=-c.F_measured, F_model=-c.F_model) for c in comparisons]
        summary["convention"] = args.convention
        summary["plot"] = str(save(plot_comparisons(comparisons, titles=[
            f"{Path(r['input']).name}: E_RMS {r['e_rms_N']:.3g} N, E_NRMS {100 * r['e_nrms']:.2f} %" for r in runs],
            convention=args.convention), args.plot, tight=False))
    if args.enrms_plot:
        synthetic = " (synthetic)" if any(r["synthetic"] for r in runs) else ""
        summary["enrms_plot"] = str(save(plot_enrms_vs_frequency(
            [(f"{params.name} against {len(runs)} run(s){synthetic}", cast("list[float]", freqs),   # periodic runs
              [c.e_nrms for c in comparisons])],
            title="E_NRMS against excitation frequency (as Fig. 5.7)"), args.enrms_plot, tight=False))
    emit_json(summary, omit_absent=True)
    return 0
