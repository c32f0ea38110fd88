"""Demo section (issue 11): bounded valve flow, cavitation, friction, temperature and hysteresis."""
from __future__ import annotations

import math

import numpy as np

from ..analysis import hysteresis as hs
from ..analysis.plausibility import check_set
from ..excitation import Sine
from ..fit.friction import fit_friction, friction_curve
from ..fit.synth import friction_design, synthesize_run
from ..params import list_dampers, load_damper
from ..plotting import pyplot, save, thermal_figure
from ..solve import simulate
from ..solve.thermal import thermal_run

PVP_SPEEDS = (0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0)


def _pvp(p, speeds):
    out = []
    for v in speeds:
        r = simulate(p, Sine(v / (2 * math.pi * p.x_max / 2), p.x_max / 2, cycles=2)).last_cycle()
        out.append((r.F.max(), r.F.min(), r.summary()["cd_max"]))
    return np.array(out)


def section(report, quick: bool = False) -> None:
    plt = pyplot()
    thesis, bounded = load_damper("tfx-baseline-thesis"), load_damper("tfx-baseline")
    report.section("Physics real dampers show (issue 11)",
                   "tfx-baseline-thesis keeps the thesis' fitted loss correlations (5.3)-(5.6); tfx-baseline runs "
                   "its piston valves on the bounded orifice-gap law (Merritt's Reynolds-dependent port orifice in "
                   "series with the radial gap under the lifted shim) with stack stiffness and preload chosen by "
                   "scripts/choose_bounded_baseline.py. Both with the bleed closed.")
    speeds = PVP_SPEEDS[::2] + (1.0,) if quick else PVP_SPEEDS
    a, b = _pvp(thesis.replace(n_c=0.0), speeds), _pvp(bounded.replace(n_c=0.0), speeds)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for data, lab, st in ((a, "tfx-baseline-thesis (thesis correlations)", "o-"), (b, "tfx-baseline", "s-")):
        ax1.plot(speeds, data[:, 0] / 1e3, st, label=f"{lab}, rebound")
        ax1.plot(speeds, -data[:, 1] / 1e3, st, alpha=0.5, label=f"{lab}, compression (|F|)")
    ax1.axhline(10, color="k", lw=0.8, ls="--", label="10 kN load cell (Table 3.1)")
    ax1.set_xlabel("peak velocity [m/s]")
    ax1.set_ylabel("peak force [kN]  (magnitudes: rebound > 0 and\ncompression < 0 in the sign of (4.5))")
    ax1.set_ylim(0, 25)
    ax1.legend(fontsize=7)
    ax1.grid(alpha=0.3)
    for p, lab in ((thesis, "tfx-baseline-thesis"), (bounded, "tfx-baseline")):
        r = simulate(p.replace(n_c=0.0), Sine(2.0, p.x_max / 2, cycles=2)).last_cycle()
        ax2.plot(r.v, r.F / 1e3, label=lab)
    ax2.set_xlabel("velocity [m/s] (> 0 compression)")
    ax2.set_ylabel("force [kN]  (sign of (4.5): compression < 0)")
    ax2.set_title("CVP, 2 Hz full stroke")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3)
    fig.suptitle(f"PVP and CVP, bleed closed (n_c = 0), p_gas0 = {thesis.p_gas0 / 1e5:.3g} and "
                 f"{bounded.p_gas0 / 1e5:.3g} bar")
    fig.tight_layout()
    png = save(fig, report.figure_path("physics_pvp_cvp.png"))
    report.figure(png, f"Left: PVP. The thesis' correlations are progressive in rebound and pass the 10 kN load cell "
                       f"near 0.5 m/s (effective discharge coefficient up to {a[:, 2].max():.1f}); the bounded set is "
                       f"digressive above its knee, {b[-1, 0] / 1e3:.1f} kN at 1 m/s, Cd at most {b[:, 2].max():.2f}. "
                       "Right: CVP at 2 Hz.")
    _cavitation(report, thesis)
    _friction(report, thesis, quick)
    _thermal(report, bounded, quick)
    _hysteresis(report, thesis, quick)


def _cavitation(report, base) -> None:
    plt = pyplot()
    p = base.replace(p_gas0=3e5)
    r = simulate(p, Sine(2.0, p.x_max / 2, cycles=3))
    c = r.last_cycle()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    ax1.plot(r.t, r.p_r / 1e6, label="p_r")
    ax1.plot(r.t, r.p_c / 1e6, label="p_c")
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("pressure [MPa]")
    axv = ax1.twinx()
    axv.fill_between(r.t, r.V_void_r * 1e6, color="C3", alpha=0.3, label="void in the rebound chamber")
    axv.set_ylabel("void volume [cm3]")
    ax1.legend(loc="upper left", fontsize=8)
    axv.legend(loc="upper right", fontsize=8)
    ax2.plot(c.v, c.F / 1e3)
    ax2.set_xlabel("velocity [m/s]")
    ax2.set_ylabel("force [kN]  (sign of (4.5): compression < 0)")
    ax2.set_title("CVP: force loss after the reversal")
    ax2.grid(alpha=0.3)
    fig.suptitle(f"Cavitation, {base.name}, n_c = {p.n_c:g}, p_gas0 = 3 bar, 2 Hz full stroke")
    fig.tight_layout()
    png = save(fig, report.figure_path("physics_cavitation.png"))
    report.figure(png, f"A void opens when the rebound chamber reaches the vapour pressure p_min = {p.p_min:g} Pa "
                       f"(up to {r.V_void_r.max() * 1e6:.1f} cm3) and collapses when the valve flow refills it; the "
                       f"mixture mass changes by {r.mass_drift_rel:.1e} (relative) over the run, where the former "
                       "clamp created 4.4 %. After the reversal into rebound the chamber must first be "
                       "recompressed: the rebound force builds late (the flat start of the rebound branch).")


def _friction(report, base, quick) -> None:
    plt = pyplot()
    truth_vals = {"F_f": 60.0, "F_s": 100.0, "v_s": 0.01, "c_f": 300.0}
    truth = base.replace(**truth_vals)
    runs = friction_design()
    ms = [synthesize_run(truth, spec, seed=k) for k, spec in enumerate(runs)]
    fit = fit_friction(base, ms, [r.n_c for r in runs])
    v = np.geomspace(1e-3, 0.15, 100)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(v, friction_curve(v, **truth_vals), "k-", label="truth")
    ax.plot(v, fit.curve(v), "C1--", label="stage 0 fit, prior loss constants")
    ax.plot(fit.speeds, np.array(fit.measured) - np.array(fit.hydraulic), "o", label="runs: D_meas - H_model")
    ax.set_xscale("log")
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("friction force [N]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title("Seal and band friction: Coulomb + Stribeck + viscous")
    fig.tight_layout()
    png = save(fig, report.figure_path("physics_friction.png"))
    vals = ", ".join(f"{k} = {fit.values[k]:.3g}" for k in ("F_f", "F_s", "v_s", "c_f"))
    report.figure(png, "Stage 0 of the estimation (fit.friction) on six slow bleed-open triangles of a synthetic "
                       f"truth (F_f = 60 N, F_s = 100 N, v_s = 10 mm/s, c_f = 300 N*s/m): {vals}. Here the "
                       "hydraulic share comes from the prior's loss constants; the pipeline repeats the stage with "
                       "the fitted ones, which recovers all four within 10 % (tests/test_fit_friction.py).")


def _thermal(report, p, quick) -> None:
    n, f = (30, 2.0) if quick else (100, 1.0)
    run = thermal_run(p.replace(n_c=10.0), f, p.x_max / 2, n)
    png = save(thermal_figure(run), report.figure_path("physics_thermal.png"))
    report.figure(png, f"Lumped thermal model (simulate --thermal), {p.name} at n_c = 10, {run.excitation}: the oil "
                       f"warms from {run.temperature_start_C:.1f} to {run.temperature_end_C:.1f} degC and the rebound "
                       f"peak falls from {run.cycles[0].F_max_N:.0f} to {run.cycles[-1].F_max_N:.0f} N; energy balance "
                       f"{run.balance_error():.1e}. The thesis stops at 30 averaged cycles partly for this reason "
                       "(Section 3.4.2).")


def _hysteresis(report, base, quick) -> None:
    plt = pyplot()
    p = base.replace(n_c=20.0)
    sweeps = {k: (v[0], v[-1]) if quick else v for k, v in hs.SWEEPS.items()}
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.6), sharey=True)
    rows = []
    for ax, (key, values) in zip(axes, sweeps.items(), strict=True):
        lags = [hs.lag_deg(p.replace(**{key: val})) for val in values]
        rows += [(key, val * hs.SCALE[key], lag) for val, lag in zip(values, lags, strict=True)]
        ax.plot([val * hs.SCALE[key] for val in values], lags, "o-")
        ax.set_xlabel(hs.LABELS[key])
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("force lag, 1 Hz full stroke [deg]")
    fig.suptitle("What sets the force-velocity lag (tfx-baseline, n_c = 20)")
    fig.tight_layout()
    png = save(fig, report.figure_path("physics_hysteresis.png"))
    report.figure(png, "Phase lag of the force's fundamental behind the velocity, one parameter swept at a time "
                       "(scripts/hysteresis_study.py; README, 'Hysteresis'). Shim inertia and valve dynamics are not "
                       "in the model.")
    report.table(["parameter", "value", "lag [deg]"], rows, caption="Force-velocity lag per candidate")
    _plausibility(report, quick)


def _plausibility(report, quick: bool) -> None:
    """Issue 23's question, "is my damper physical?", for the bundled sets (quick: the default set): every check
    of analysis.plausibility with its verdict and figure, as ``damperlab params check``."""
    names = ["tfx-baseline"] if quick else list_dampers()
    rows = []
    for name in names:
        for c in check_set(load_damper(name)):
            rows.append((name, c.name, "pass" if c.passed else "FAIL", f"{c.figure:.4g} {c.unit}".strip(), c.rule,
                         c.detail))
    report.paragraph("Driven as a dyno drives them, the bundled sets are checked against what a designer accepts "
                     "(issue 23, items 5 and 6; analysis.plausibility). A FAIL is a finding about the set, not an "
                     "error of the run: the thesis sets stay as the thesis has them, the representative sets are to "
                     "be re-chosen." + (" Quick mode checks the default set; the full demo checks every bundled set." if quick
                                        else ""))
    report.table(["set", "check", "verdict", "figure", "rule", "where"], rows,
                 caption="Is the damper physical? Plausibility checks of the bundled sets")
