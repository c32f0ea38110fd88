"""Demo section: a crank dyno's files read as they come (issue 12), with the generator's known truth.

A folder of synthetic crank-dyno exports (:mod:`damperlab.measurements.crankdyno`: ISO time stamps at 300 Hz,
volt and engineering columns, force positive in compression, a slider crank, settings in the file
names) is read through a dyno profile, cycle-averaged on the phase grid, and shown as the user of
such a dyno expects: the CVP of one run, the PVPs of two needle settings overlaid with the model's at
each run's own setting, and the peak forces against the housing temperature of a heat-gun run.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis.characteristics import cycle_characteristics, pvp_from_model, pvp_from_processed
from ..analysis.temperature import slope
from ..measurements.crankdyno import generate, generate_folder
from ..measurements.measurement import load_measurement
from ..measurements.processing import process_measurement
from ..measurements.profiles import load_profile
from ..measurements.settings import params_for_run
from ..outputs import mark_line, write_text
from ..params import load_damper
from ..plotting import plot_cycles, plot_force_temperature, plot_pvp_groups, save
from .html import Report

#: the profile the demo writes beside its files: the bundled crank-dyno-example's, with the LSC clicks
#: as the mono-tube's bleed needle (n_c), since the baseline has no remote-reservoir adjusters
DEMO_PROFILE = """[profile]
name = "demo-crank-dyno"
description = "crank-dyno-example, the LSC field as the mono-tube's bleed needle n_c"
[columns]
time = "Timestamp"
position = "Displacement (mm)"
force = "Force (N)"
temperature = "Temperature (C)"
[convention]
force_positive = "compression"
position_positive = "compression"
position_zero = "min"
[filename]
pattern = "t{trial}_{hsc}_{hsr}_{lsc}_{lsr}_s{speed_inps}_n{cycles}_{gas_psi}psi"
glob = "*.csv"
[settings]
lsc = { key = "n_c" }
gas_psi = { key = "p_gas0", unit = "psi" }
"""


def section(report: Report, quick: bool = False) -> None:
    base = load_damper("tfx-baseline")
    folder = Path(report.outdir) / "crank_dyno"
    speeds = (2.0, 5.0, 8.0) if quick else (2.0, 4.0, 6.0, 8.0, 10.0)
    runs = generate_folder(folder / "runs", speeds_inps=speeds, lsc_settings=(0, 20), cycles=6 if quick else 10,
                           setting_keys={"lsc": "n_c"})
    write_text(folder / "demo-crank-dyno.toml", f"# {mark_line()}\n" + DEMO_PROFILE, "dyno profile")
    profile = load_profile(folder / "demo-crank-dyno.toml")
    report.section("Real dyno files: a crank dyno's exports (issue 12)",
                   f"{len(runs)} runs written by damperlab's crank-dyno generator in the export format of a crank dyno: "
                   "ISO time stamps every 3.333 ms (300 Hz), volt and engineering columns, force positive in "
                   "compression, displacement growing in compression with its zero far from full extension, a slider "
                   "crank of 19 mm on a 152 mm rod with motor-speed ripple, and the settings in the file names "
                   f"(e.g. {runs[0].path.name}). The truth is damperlab's model of the baseline damper.")
    report.paragraph("All files in this section are synthetic: they show that damperlab reads such exports and what "
                     "it makes of them, not how a real damper behaves.", note=True)
    processed: list = []
    for r in runs:
        m = load_measurement(r.path, profile=profile)
        processed.append((r, process_measurement(m, average=True)))
    # one run: its CVP, in the sign of (4.5) as every figure (the record holds the thesis' sign)
    r0, p0 = next((r, p) for r, p in processed if r.lsc == 0 and r.speed_inps == 8.0)
    av = p0.average
    assert av is not None                                   # averaged above
    cvp = save(plot_cycles([(f"{r0.path.name}", av.x, av.v, av.F)],
                           title="crank-dyno run, averaged on the phase grid (read from the dyno's compression > 0 "
                                 "into the sign of (4.5))"), report.figure_path("dyno_cvp.png"))
    s = p0.summary()
    report.figure(cvp, f"CVP and force-displacement of {r0.path.name}: {av.n_avg} cycles found from the full-extension "
                       f"extremes, each resampled onto {av.t.size} phase points (a period held "
                       f"{s['period_min_s'] * 300:.1f} to {s['period_max_s'] * 300:.1f} samples; period variation "
                       f"{100 * s['period_variation_rel']:.2f} %). The averaged cycle closes and its peak velocity "
                       f"{av.v.max():.3f} m/s stays within the record's.")
    # PVPs by setting, with the model at each run's own setting
    curves, models, rows = [], [], []
    for lsc in (0, 20):
        members = [p for r, p in processed if r.lsc == lsc]
        pvp = pvp_from_processed(members)
        params, applied = params_for_run(base, members[0].measurement)
        model = pvp_from_model(params, sorted(p.average.freq for p in members), pvp.amplitude)
        curves.append((f"lsc={lsc}", pvp))
        models.append((f"model, lsc={lsc}", model))
        for p in members:
            assert p.average is not None and p.average.table is not None
            c = cycle_characteristics(p.average.x, p.average.v, p.average.F, p.average.period / p.average.t.size)
            tab = p.average.table
            rows.append([Path(p.measurement.label).name, lsc, applied.get("n_c"), c["v_peak_compression_mps"],
                         c["F_at_peak_compression_N"], c["F_at_peak_rebound_N"], c["energy_per_cycle_J"],
                         float(np.mean(tab.temperature_C[tab.used]))])
    fig = save(plot_pvp_groups(curves, models=models, title="PVP of a folder of crank-dyno runs, grouped by the LSC "
                                                           f"setting of the file names ({base.name})"),
               report.figure_path("dyno_pvp.png"))
    report.figure(fig, "PVPs of the folder, one per LSC setting from the file names (here the bleed needle, n_c), "
                       "overlaid; pale bands: the model at each group's own setting, taken from the file names.")
    report.table(["run", "LSC", "n_c used", "v peak [m/s]", "F at v peak, compression [N]", "F at v peak, rebound [N]",
                  "energy per cycle [J]", "mean temperature [degC]"], rows,
                 "damperlab characterise FOLDER --profile ...: per run (thesis convention: compression < 0)")
    # force against temperature: a long run with the heat gun
    hot = generate(folder / "heat", speed_inps=8.0, cycles=20 if quick else 40, heat_gun=True, seed=11,
                   setting_keys={"lsc": "n_c"})
    ph = process_measurement(load_measurement(hot.path, profile=profile), average=True)
    assert ph.average is not None and ph.average.table is not None
    tab = ph.average.table
    fig = save(plot_force_temperature([(hot.path.name, tab)], title=f"force against temperature: {hot.path.name}",
                                      slope=slope),
               report.figure_path("dyno_force_temperature.png"))
    k = slope(tab.temperature_C[tab.used], -tab.F_comp_peak[tab.used])
    truth = abs(hot.gas_force_N) / (24.0 + 273.15)
    report.figure(fig, f"Peak forces and energy per cycle against the cycle's mean temperature, {tab.n} cycles of a "
                       f"heat-gun run. The generator's truth: the static gas force grows with the temperature as an "
                       f"ideal gas at constant volume, {truth:.2f} N/degC; the compression peak's magnitude grows by "
                       f"{k:.2f} N/degC (the scatter is the motor's speed ripple).")
