"""Demo section: the physical model on the demo's damper, by default the bundled baseline (chapter 4, Section 5.4)."""
from __future__ import annotations

from ..excitation import Sine
from ..models import get_model, model_of
from ..params import adjusters, load_damper
from ..plotting import internal_states, result_overview, save, settings_line
from ..solve import simulate
from .demo import display_name, is_default

FREQS = (0.5, 1.0, 2.0)
BLEEDS = (0, 20, 40)
OTHER_CLICKS = (0, 10, 20)     # clicks of another type's first adjuster (e.g. LSC of a remote reservoir)


def section(report, quick: bool = False, params=None) -> None:
    """Full-stroke sines and internal states of *params* (default: tfx-baseline) at several bleed settings."""
    default = is_default(params)
    base = load_damper("tfx-baseline") if params is None else params
    model = model_of(base)
    # the sweep of the type's first adjuster (the bleed needle n_c of the thesis' damper), plus its own setting;
    # the picks within the adjuster's range (damperlab.params.adjusters)
    adj = next(iter(adjusters(base).values()), None)
    key = adj.key if adj is not None else None
    picks = [c for c in (BLEEDS if key == "n_c" else OTHER_CLICKS) if adj is not None and adj.min <= c <= adj.max]
    bleeds = sorted(set(picks) | {int(getattr(base, key))}) if key else [0]
    name = base.name if default else display_name(base)
    what = ("The baseline damper (tfx-baseline)" if default else f"The damper {name}"
            + ("" if base.type == "monotube-emulsion" else f", a {base.type},"))
    how = ("the bleed needle at n_c" if key == "n_c" else f"the adjuster {key}") if key else ""
    report.section("Physical model: full-stroke sines",
                   f"{what} stroked over its full {base.x_max * 1e3:.0f} mm stroke at 0.5, 1 and 2 Hz"
                   + (f" with {how} = {', '.join(map(str, bleeds[:-1]))} and {bleeds[-1]} clicks" if key else "")
                   + f"; RK4 at h = {model.dt:g} s (Section 5.1). "
                   "Force is the load-cell force (4.5), negative in compression. The second of two cycles is shown.")
    key = key or "n_c"
    rows, by_nc = [], {}
    for n_c in bleeds:
        p = base.replace(**{key: float(n_c)}) if key in base.values else base
        runs = []
        for f in FREQS:
            res = simulate(p, Sine(f, p.x_max / 2, cycles=2), label=f"{f:g} Hz").last_cycle()
            runs.append(res)
            s = res.summary()
            rows.append((n_c, f, 2 * 3.141592653589793 * f * p.x_max / 2, s["F_min_N"], s["F_max_N"],
                         res.energy_per_cycle(), s["p_r_min_Pa"] / 1e6, s["p_r_max_Pa"] / 1e6,
                         s["p_c_min_Pa"] / 1e6, s["p_c_max_Pa"] / 1e6))
        by_nc[n_c] = runs
        png = save(result_overview(runs, title=f"{name}, {key} = {n_c}, p_gas0 = {p.p_gas0 / 1e5:.3g} bar: "
                                               "full-stroke sines"), report.figure_path(f"model_sines_nc{n_c}.png"))
        report.figure(png, f"Force-time, force-displacement and CVP (quarters coloured as Fig. 2.5), n_c = {n_c}.")
    report.table(["n_c", "f [Hz]", "v_peak [m/s]", "F_min [N]", "F_max [N]", "energy/cycle [J]",
                  "p_r min [MPa]", "p_r max [MPa]", "p_c min [MPa]", "p_c max [MPa]"], rows,
                 caption="Peak forces and chamber pressures of the last cycle")
    states = []
    ends = (0, 40) if key == "n_c" else (bleeds[0], bleeds[-1])
    for n_c in ends:
        p = base.replace(**{key: float(n_c)}) if key in base.values else base
        res = simulate(p, Sine(1.0, base.x_max / 2, cycles=2), label=f"{key} = {n_c}").last_cycle()
        states.append(res)
    png = save(internal_states(states, title=f"Internal states at 1 Hz, full stroke: {settings_line(base)}; "
                                             f"{key} = {ends[0]} (solid) and {key} = {ends[1]} (dashed), cf. Fig. 5.9",
                               panels=get_model(states[0].type).figure_panels),
               report.figure_path("model_internal_states.png"))
    closed = states[0].summary()
    target = "thesis Section 5.4" if default else "tfx-baseline, thesis Section 5.4"
    if key != "n_c":
        report.figure(png, f"The internal states of the {base.type} type (cf. Fig. 5.9) at {key} = {ends[0]} and "
                           f"{ends[1]}: its model's panels, force and stroke. Its rebound pressure swings from "
                           f"{closed['p_r_max_Pa'] / 1e6:.2f} MPa down to {closed['p_r_min_Pa'] / 1e6:.2f} MPa.")
        return
    report.figure(png, "Pressures, shim lifts, valve and bleed flows and force (Fig. 5.9). With the bleed closed the "
                       f"rebound pressure swings from {closed['p_r_max_Pa'] / 1e6:.2f} MPa down to "
                       f"{closed['p_r_min_Pa'] / 1e6:.2f} MPa ({target}: about 4.8 and 0.4 MPa); the "
                       f"compression pressure stays between {closed['p_c_min_Pa'] / 1e6:.2f} and "
                       f"{closed['p_c_max_Pa'] / 1e6:.2f} MPa.")
