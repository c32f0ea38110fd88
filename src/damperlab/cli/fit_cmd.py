"""``damperlab fit``: estimate the twelve loss-correlation constants from a campaign (Section 5.2, 5.3)."""
from __future__ import annotations

import argparse
import os
import sys

from ..errors import DamperlabError
from ..outputs import SET_FILE_SUFFIXES
from ..params import parse_set_option
from ..progress import terminal_bar
from .common import add_damper_args, add_verdict_args, damper_from_args, emit_json, max_enrms_of, verdict_status


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fit", help="fit the flow-resistance correlations (5.3)-(5.6) to a measurement campaign",
                       description="Two-stage estimation of Section 5.2: per-run flow-resistance coefficients by "
                                   "bounded least squares on the bleed-closed (stage 1) and bleed-open (stage 2) "
                                   "runs, then k, C1, C2 of the four loss correlations; held-out runs give E_NRMS "
                                   "(5.7). Prints a JSON summary and writes the fitted damper as a parameter set. "
                                   "A set whose valve law does not use these constants (loss_model = "
                                   "\"orifice-gap\", as tfx-baseline) is refused: fit tfx-baseline-thesis. "
                                   "Verdict: the fit FAILS when an R^2 is below 0 or a held-out run's E_NRMS exceeds "
                                   "--max-enrms; it says `verdict: PASS` or `verdict: FAIL: <reasons>` on stderr before "
                                   "any warning (stdout stays JSON, whose first key is \"verdict\"). Every output is "
                                   "still written. Exit status: 0 pass, 4 the verdict failed, 2 bad input, "
                                   "3 internal error.")
    p.add_argument("campaign", metavar="CAMPAIGN", help="folder of run CSVs (with or without campaign.toml) or a manifest")
    add_damper_args(p)
    p.add_argument("--out", required=True, metavar="TOML", help="where to write the fitted parameter set")
    p.add_argument("--report", metavar="DIR", help="also write an HTML report with tables and figures")
    p.add_argument("--resample", action="store_true",
                   help="linearly interpolate unevenly sampled runs onto a uniform grid (each is warned about) "
                        "instead of refusing them")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes for the per-run fits (default 2, or 1 on one CPU core; at most the "
                        "number of CPU cores)")
    add_verdict_args(p)
    from .rig_args import add_read_args
    add_read_args(p)
    p.set_defaults(func=run, output_formats={"out": SET_FILE_SUFFIXES})


def run(args: argparse.Namespace) -> int:
    from ..fit.campaign import load_campaign
    from ..fit.pipeline import check_fittable, default_workers, fit_campaign
    from ..fit.pipeline_output import fitted_sources, write_params_toml
    params = damper_from_args(args)
    max_enrms = max_enrms_of(args)
    workers = default_workers() if args.workers is None else args.workers
    if workers < 1:
        raise DamperlabError(f"--workers {workers} must be at least 1")
    cap = max(1, os.cpu_count() or 1)
    if workers > cap:
        # more processes than cores only add start-up time and memory (each holds the campaign): capped
        print(f"damperlab fit: --workers {workers} capped at {cap}, the number of CPU cores", file=sys.stderr)
        workers = cap
    check_fittable(params)              # up front: before the campaign is read
    from .rig_args import read_options
    campaign = load_campaign(args.campaign, resample=args.resample, options=read_options(args))
    n = len(campaign.by_role("valve")) + len(campaign.by_role("bleed")) + len(campaign.by_role("validation"))
    bar = terminal_bar(n, "run")
    try:
        result = fit_campaign(campaign, params, workers=workers, progress=bar, explicit=parse_set_option(args.set),
                              max_enrms=max_enrms)
    finally:
        if bar is not None:
            bar.close()
    out = write_params_toml(result.fitted, args.out, sources=fitted_sources(result),
                            description=f"{params.name} with loss correlations fitted to campaign {campaign.name}")
    summary = result.summary()
    summary["fitted_toml"] = str(out)
    if args.report:
        from ..report.fit_section import write_fit_report
        summary["report"] = str(write_fit_report(result, campaign, args.report))
    verdict = result.verdict
    assert verdict is not None                      # fit_campaign always judges its fit
    print(verdict.line(), file=sys.stderr)          # stdout stays JSON; the verdict is also its first key
    emit_json(summary)
    return verdict_status(verdict)
