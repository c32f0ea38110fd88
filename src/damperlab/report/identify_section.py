"""Demo section (issue 13): a sealed damper identified from synthetic crank-dyno runs, with held-out E_NRMS."""
from __future__ import annotations

import tempfile

from ..fit.identification import identify
from ..fit.identify_synth import TRUTH_FACTORS, TRUTH_FRICTION_N, write_folder
from ..models import get_model
from .demo import display_name, is_default
from .identify_report import add_identification


def section(report, quick: bool = False, params=None) -> None:
    """The identification example; it always runs on a hidden emulsion mono-tube (a known-truth demonstration),
    so with another damper and *quick* it is left out with a note."""
    type_name = "monotube-emulsion"
    report.section(
        "Identifying a damper you cannot open (issue 13)",
        "`damperlab identify` fits the effective inside of a sealed damper of a known type (port areas, stack "
        "stiffness and preload, the throttle area against clicks, friction, gas volume) to dyno runs, knowing only "
        "its bore, rod, stroke, the gas charge and the clicks on the file names. Here the runs are synthetic crank-"
        "dyno files (damperlab.measurements.crankdyno: slider-crank motion, 300 Hz, 3 N load-cell noise) of a hidden "
        f"{type_name} whose inside differs from the bundled set by known factors "
        f"({', '.join(f'{k} x{v:g}' for k, v in TRUTH_FACTORS.items() if k in ('D_wp', 'D_wp_r', 'k_s_c', 'k_s_r', 'P', 'L_gas0'))}"
        f", F_f = {TRUTH_FRICTION_N:g} N). Training: two settings at the first gas charge; held out (never "
        "fitted): another speed at the middle setting and the second gas charge.")
    if quick and not is_default(params):
        report.paragraph(f"Left out in quick mode: this section is a known-truth demonstration on a hidden {type_name}, "
                         f"not a property of {display_name(params)}; run without --quick to include it.", note=True)
        return
    speeds = (6.0, 10.0) if quick else (4.0, 7.0, 10.0)
    with tempfile.TemporaryDirectory() as d:
        sf = write_folder(d, type_name, speeds_inps=speeds, held_out_speeds=(8.0,), cycles=2, seed=21)
        res = identify([sf.folder], type_name, profile=sf.profile, hold_out=sf.held_out, workers=1,
                       starts=1 if quick else 2, max_nfev=30,
                       known={"D_c": sf.truth.D_c, "D_rod": sf.truth.D_rod, "x_max": sf.truth.x_max},
                       command=f"damperlab identify RUNS --type {type_name} --profile profile.toml --set D_c=... "
                               f"--hold-out {' --hold-out '.join(sf.held_out)} --out identified.toml")
    rows = []
    model = get_model(type_name)
    derived = model.derived(sf.truth, model.constants(sf.truth)) if model.derived else {}
    for e in res.estimates:
        true = getattr(sf.truth, e.key, None)
        true = derived.get(e.key) if true is None else true
        if true:
            rows.append([e.key, f"{float(true):.5g}", f"{e.value:.5g}", f"{e.value / float(true) - 1:+.1%}",
                         "yes" if e.identifiable else "no", e.status])
    report.table(["key", "truth", "identified", "error", "identifiable", "status"], rows,
                 "the hidden damper's inside against what identify found (the truth is known only because the "
                 "runs are synthetic)")
    held = res.held_out()
    report.paragraph(f"Held-out E_NRMS (5.7): {', '.join(f'{r.file} {100 * (r.e_nrms or 0.0):.2f} %' for r in held)}; "
                     f"training runs at most {100 * max((r.e_nrms or 0.0) for r in res.training()):.2f} %. Identified in "
                     f"{res.time_s['total_s']:.0f} s.")
    add_identification(report, res, prefix="demo_identify")
