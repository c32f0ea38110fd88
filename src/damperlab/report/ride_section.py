"""Demo section: the half motorbike on ISO 8608 roads with three damper models (thesis chapter 6).

Tables 6.3/6.4 side by side with the thesis, the PSDs of Fig. 6.10, the bump
response of Fig. 6.11, the look-up table against the equivalent linear damper
(Fig. 6.8), the comfort weighting (Fig. 6.9, Wk against Zuo's fit), generated
roads against their class (Fig. 6.7), the modes of both kinetic-energy
formulations and the subcycled coupling's error. ``quick=True`` rides one
300 m road per case instead of three of 1 km.
"""
from __future__ import annotations

from typing import Any

from ..params import load_damper, settings_text
from ..params.vehicle import load_vehicle
from ..plotting import save
from ..vehicle.comfort import gain_table
from ..vehicle.compare import HEADERS, METRICS, THESIS_D_S, bump_rides, compare, subcycling_error
from ..vehicle.figures import comparison_figures, road_psd_figure
from ..vehicle.halfbike import Formulation, HalfBike
from ..vehicle.roads import IsoRoad, band_levels
from .demo import display_name, is_default

VEHICLE = "bmw-r1200gs-adventure"
#: the plausible bundled set whose look-up table differs most from its physical model in the ride
#: (README, "Hysteresis": tfx-baseline -1.7 %, tfx-baseline-thesis -1.3 % RMS sprung acceleration, D road)
DAMPER = "tfx-baseline"


def section(report, quick: bool = False, params=None) -> None:
    """The ride comparison of Section 6.3 with the demo's damper.

    *params*: the damper as loaded (with the user's --set overrides), ridden at its own settings, as every
    command rides it (issue 27); None: tfx-baseline as stored.
    """
    vehicle = load_vehicle(VEHICLE)
    bike = HalfBike(vehicle)
    default = is_default(params)
    params = load_damper(DAMPER) if params is None else params
    user = {k: getattr(params, k) for k, src in params.sources.items() if src == "override (--set)"}
    name = display_name(params)
    seeds, length = ((1,), 300.0) if quick else ((1, 2, 3), 1000.0)
    how = (f"The damper is {name} ({params.type}) at its settings ({settings_text(params)}), as every command "
           "uses it (the set's [settings]; --set n_c=... rides another bleed setting)"
           + (": of the plausible bundled sets it shows the largest difference between its look-up table and its "
              "physical model (README, 'Hysteresis')" if default else "") + "; ")
    # the standard programme's linear damper is the thesis' own, so that its columns reproduce Tables 6.3/6.4
    # whatever bleed the baseline is ridden at; another damper gets its own equivalent damping
    linear = ("the thesis' 4.34 kN*s/m of (6.21)" if default
              else "the physical model's equivalent damping (6.21) on the B road")
    report.section("Ride: half motorbike on ISO 8608 roads (chapter 6)",
                   f"The rear half of a BMW R1200 GS Adventure (Tables 6.1, 6.2; swing arm, two degrees of "
                   f"freedom) rides at constant speed over Besselink roads (6.19) of ISO 8608 classes B and D and "
                   f"over a 50 mm raised-cosine speed bump (2 m long; Fig. 6.5 is missing from the thesis). "
                   f"Dampers: linear ({linear}), the look-up "
                   f"table of the physical model's PVP (full-stroke sines 0.1-2.5 Hz, Section 6.2.2), and the "
                   f"physical mono-tube model itself, subcycled (vehicle 1e-3 s, damper 1e-4 s, Section 7.2). "
                   f"{how}{len(seeds)} road(s) of {length:g} m per case, seeds {', '.join(map(str, seeds))}.")

    # modes of both formulations
    rows = []
    for form in Formulation:
        f1, f2 = HalfBike(vehicle, form).natural_frequencies()
        rows.append((form.value, f1, f2, "default: reproduces the thesis" if form is Formulation.VERTICAL
                     else "kinetic energy (6.2) as printed"))
    rows.append(("thesis, Section 6.3.1", 1.1, 13.7, "read off Fig. 6.10 (1.3 Hz with the physical damper)"))
    report.table(["formulation", "bounce [Hz]", "wheel hop [Hz]", "note"], rows,
                 caption="Undamped natural frequencies of the linearised half motorbike")
    report.paragraph("The kinetic energy (6.2) as printed also moves the sprung mass horizontally as the swing arm "
                     "turns; that inertia loads the wheel-hop mode (10.7 Hz). With the sprung mass moving only "
                     "vertically, z_s = z_u + (a+b) sin(alpha_2), the modes are 1.11 and 14.1 Hz, close to the "
                     "thesis' 1.1 and 13.7 Hz, and the linear-damper columns of Tables 6.3/6.4 are reproduced; "
                     "that formulation is the default (--formulation printed selects the other).")

    comp = compare(bike, params, length=length, seeds=seeds, setup=user, progress=False,
                   d_s=THESIS_D_S if default else None)
    bumps = bump_rides(bike, comp.dampers)
    bleed = (f" The B road's damper velocities (RMS 0.03-0.05 m/s) lie where the valve law acts like a preload, "
             f"so only an open bleed makes the damper soft there; the set's representative bleed bore "
             f"({params.D_b * 1e3:.2f} mm) is fitted so that the ride at n_c = 20 gives {THESIS_D_S / 1e3:.2f} kN*s/m "
             f"(scripts/choose_bounded_bleed.py); it does not enter the Section 5.4 calibration (bleed closed)."
             if default else "")
    d_eq = comp.cases[0].mean("physical", "equivalent_damping_nspm")
    report.paragraph(f"Equivalent linear damping (6.20)-(6.21) of {name} ({settings_text(params)}) on the B road at "
                     f"50 km/h: {d_eq:.0f} N*s/m (the thesis' baseline: {THESIS_D_S:.0f} N*s/m); the linear damper "
                     f"of this comparison: {comp.d_s:.0f} N*s/m.{bleed}"
                     + ("" if default else " The thesis columns of the tables below belong to the thesis' baseline "
                        "damper, for scale."), note=True)
    for case in comp.cases:
        table = "6.3" if case.road_class == "B" else "6.4"
        report.table(HEADERS, case.rows(),
                     caption=f"Table {table}: class {case.road_class} road at {case.speed_kmh:g} km/h, "
                             f"mean of {len(seeds)} road(s); thesis values beside ours"
                             + ("" if default else " (the thesis' baseline damper, for scale)")
                             + " (calculation times: the thesis' MATLAB runs, road length not stated)")
        warned = sorted({f"{m}: {w.split(':')[0]}" for m, rs in case.rides.items() for r in rs for w in r.warnings})
        if warned:
            report.paragraph(f"Class {case.road_class} warnings: " + "; ".join(warned) + ".", note=True)

    def thesis(case: Any, model: str, key: str) -> float:
        value = case.thesis(model, key)
        assert value is not None, "the thesis' Tables 6.3/6.4 have this road"
        return float(value)

    diffs = []
    for case in comp.cases:
        ours = 100 * (case.mean("physical", "rms_weighted_acc_mps2") / case.mean("lut", "rms_weighted_acc_mps2") - 1)
        th = 100 * (thesis(case, "physical", "rms_weighted_acc_mps2") / thesis(case, "lut", "rms_weighted_acc_mps2") - 1)
        diffs.append(f"class {case.road_class}: {ours:+.1f} % (thesis {th:+.1f} %)")
    worst = max(abs(100 * (case.mean("linear", k) / thesis(case, "linear", k) - 1))
                for case in comp.cases for k, _ in METRICS[:4])
    if not default:
        report.paragraph(f"Weighted sprung acceleration of the physical model of {name} against its look-up table: "
                         + "; ".join(diffs) + " (the thesis' figures are its baseline's). The linear columns use "
                         f"{name}'s own equivalent damping, {comp.d_s:.0f} N*s/m, so they differ from the thesis' "
                         f"linear damper ({THESIS_D_S:.0f} N*s/m) as much as the dampers do.", note=True)
    else:
        report.paragraph("Weighted sprung acceleration of the physical model against the look-up table: "
                         + "; ".join(diffs) + ". The thesis' closing figure (up to 13 % on the poor road) is not "
                         "reproduced with the representative parameters: here the physical model and its own PVP "
                         "table ride almost alike (their PSDs overlap, and the bounce peak does not move from 1.1 to "
                         "the thesis' 1.3 Hz), i.e. the representative damper shows little hysteresis at ride "
                         f"velocities. The linear-damper columns, which depend on the vehicle and the roads only, "
                         f"agree within {worst:.0f} % (worst of the four measures on both roads).", note=True)

    files = comparison_figures(comp, bumps, report.outdir)
    captions = {
        "ride_lut.png": f"Look-up table (PVP of the physical model, Section 6.2.2) and the equivalent linear damper "
                        f"d_s = {comp.d_s / 1e3:.2f} kN*s/m (Fig. 6.8).",
        "ride_weighting.png": "ISO 2631-1 Wk from the standard's filter definition, Zuo's fit (6.22) and the "
                              "standard's Table 3 (Fig. 6.9); lower panel: the fit's error.",
        "ride_psd_B.png": "PSDs (Welch, 8 s segments) of sprung acceleration, weighted sprung acceleration, "
                          "suspension travel and tyre compression, class B road at 50 km/h (Fig. 6.10).",
        "ride_psd_D.png": "The same PSDs for the class D road at 30 km/h (Fig. 6.10).",
        "ride_bump.png": "Sprung acceleration and damping force F - F_static over the 50 mm speed bump at 30 km/h "
                         "(Fig. 6.11), in the sign of (4.5) as every figure: negative in compression.",
    }
    for f in files:
        report.figure(f, captions.get(f.name, f.name))

    report.table(["f [Hz]", "exact Wk", "Zuo fit (6.22)", "fit error [%]"], gain_table(),
                 caption="Comfort weighting at the third-octave frequencies 0.5-80 Hz: within 4 % from 1 to 16 Hz, "
                         "18 % high at 63 Hz")

    # roads against their class
    road_len = 2000.0 if quick else 8000.0
    profiles = {c: IsoRoad(c, road_len, seed=seed).profile() for c, seed in (("B", 1), ("D", 2))}
    bands: list[tuple[str, float, float]] = []
    for c, prof in profiles.items():
        centres, ratios = band_levels(prof, c)
        bands += [(c, float(n), float(r)) for n, r in zip(centres, ratios, strict=False)]
    report.table(["class", "band centre [cycles/m]", "PSD / class level"], bands,
                 caption=f"Generated roads ({road_len / 1e3:g} km; B seed 1, D seed 2) against their ISO 8608 class, "
                         "bands of a third of a decade")
    report.figure(save(road_psd_figure(profiles), report.figure_path("ride_roads.png"), tight=False),
                  "Displacement PSDs of generated B and D roads on the ISO 8608 class levels (Fig. 6.7).")

    # coupling error
    err = subcycling_error(bike, IsoRoad("B", 100.0 if quick else 300.0, seeds[0]), 50 / 3.6, comp.dampers["physical"])
    report.table(["quantity", "subcycled vs single rate"],
                 [("NRMS sprung acceleration", err["nrms_sprung_acc"]),
                  ("NRMS damper length", err["nrms_damper_length"]),
                  ("NRMS damper force", err["nrms_damper_force"]),
                  ("RMS sprung acceleration [rel.]", err["rms_sprung_acc_rel"]),
                  ("RMS weighted acceleration [rel.]", err["rms_weighted_acc_rel"]),
                  ("max. suspension stroke [rel.]", err["max_suspension_stroke_rel"]),
                  ("RMS tyre compression [rel.]", err["rms_tyre_compression_rel"]),
                  ("calculation time subcycled [s]", err["calc_time_subcycled_s"]),
                  ("calculation time single rate [s]", err["calc_time_single_s"])],
                 caption="Time-subcycling (vehicle 1e-3 s, 10 damper substeps) against the whole system at "
                         "1e-4 s (Section 6.2.4), class B road at 50 km/h")

