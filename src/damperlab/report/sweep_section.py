"""Demo section (issue 14): a sweep (PVP against clicks and gas charge) and an inverse-design example."""
from __future__ import annotations

import numpy as np

from ..conventions import Convention, Direction
from ..design import design, load_catalogue
from ..design.search import Problem, Target
from ..outputs import save_figure
from ..params import adjusters, load_damper
from ..params.schema import N_C
from ..plotting import force_label, plot_design, pyplot, save
from ..sweep import sweep
from ..sweep.engine import require_extras
from ..units import DISPLAY_UNITS


def section(report, quick: bool = False, params=None) -> None:
    base = params if params is not None else load_damper("tfx-baseline")
    require_extras()             # without the cluster extra the demo says so in place of this section
    report.section(
        "Sweeps and inverse design (issue 14)",
        "`damperlab sweep` runs a task on every variant of a damper (a grid or a Latin hypercube of settings and "
        "shim stacks) on a dask cluster and stores an xarray Dataset; `damperlab design` searches the settings "
        "and catalogue shim stacks whose dynamic-model PVP matches a target curve.")
    clicks = adjusters(base).get("n_c", N_C)          # the bleed needle's whole range, from its one description
    n_c = f"n_c={clicks.min}:{clicks.max}:{3 if quick else 9}"
    gas = "p_gas0=8 bar,16 bar" if quick else "p_gas0=8 bar,12 bar,16 bar"
    freq = 1.0
    ds = sweep(base, [n_c, gas], "pvp", freqs=(freq,), workers=0, progress=False)
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharex=True)
    v = float(ds.v_peak_mps.sel(freq_hz=freq, direction="rebound").mean())
    for ax, direction in zip(axes, ("rebound", "compression"), strict=True):
        for k, p in enumerate(ds.p_gas0.values):
            F = ds.F_N.sel(freq_hz=freq, direction=direction, p_gas0=p)
            ax.plot(ds.n_c.values, F.values, marker="os^"[k % 3], label=f"p_gas0 = {p / 1e5:g} bar")
        ax.set_title(f"{direction}, |v| = {v:.3g} m/s ({freq:g} Hz full stroke)", fontsize=10)
        ax.set_xlabel("bleed clicks n_c (0 = closed)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(force_label(Convention.THESIS, "force at peak velocity"))
    axes[0].legend(fontsize=8)
    fig.suptitle(f"PVP of {base.name} against clicks and gas charge (damperlab sweep, {ds.n_c.size * ds.p_gas0.size} "
                 "variants)", fontsize=11)
    fig.tight_layout()
    path = report.figure_path("sweep_pvp_clicks_gas.png")
    save_figure(fig, path, "sweep figure")
    plt.close(fig)
    report.figure(path, "Force at peak velocity of a 1 Hz full-stroke sine against the bleed clicks, one line per "
                        "gas charge: opening the bleed lowers both directions; the gas charge shifts the force by "
                        "its static rod force p_gas0 A_rod and changes the compression side's cavitation margin.")
    # inverse design: a target made from hidden settings, found again from the set's own
    hidden = base.replace(n_c=12.0, p_gas0=12e5)
    speeds = np.array([0.15, 0.3, 0.15, 0.3])
    dirs = (Direction.COMPRESSION, Direction.COMPRESSION, Direction.REBOUND, Direction.REBOUND)
    prob = Problem(hidden, (), (), Target(speeds, np.zeros(4), dirs), base.x_max / 2, load_catalogue(), 20, 6e-3, 2e-3)
    target = Target(speeds, prob.simulate(hidden)[0], dirs, "hidden n_c = 12, p_gas0 = 12 bar")
    r = design(base, target, ["n_c", "p_gas0=8 bar:16 bar"], maxiter=3 if quick else 6, popsize=4, workers=1)
    fig_path = save(plot_design(r, display_units=DISPLAY_UNITS), report.figure_path("design_overlay.png"))
    report.figure(fig_path, f"Inverse design (`damperlab design --vary n_c --vary 'p_gas0=8 bar:16 bar'`): a target "
                            f"PVP made from hidden settings (n_c = 12, p_gas0 = 12 bar) is matched from {base.name}'s "
                            f"own settings within {r.error_rel * 100:.2f} % RMS of its force range (start "
                            f"{r.start_error_rel * 100:.1f} %): found n_c = {r.best['n_c']}, p_gas0 = "
                            f"{r.best['p_gas0'] / 1e5:.2f} bar, in {r.evaluations} model runs.")
    report.table(["#", "n_c", "p_gas0 [bar]", "RMS error [% of range]"],
                 [[i, d["values"]["n_c"], f"{d['values']['p_gas0'] / 1e5:.2f}", f"{d['error_rel'] * 100:.2f}"]
                  for i, d in enumerate(r.designs, 1)], "The top designs of the search.")
