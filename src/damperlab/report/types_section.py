"""Demo section: every damper type damperlab models, on its bundled representative set (issue 10).

For each type (:data:`damperlab.models.MODELS`) the set whose ``[meta] type`` names it is stroked over
its full stroke at 1 Hz and its internal states are drawn like Fig. 5.9, with the panels its model
declares (reservoir pressure, base-valve flows, floating piston, adjuster flows...).
"""
from __future__ import annotations

from ..excitation import Sine
from ..models import MODELS
from ..params import list_dampers, load_damper
from ..plotting import internal_states, save, settings_line
from ..solve import simulate


def representative_sets() -> dict[str, str]:
    """Damper type -> the first bundled set of that type (the thesis' own set for the emulsion mono-tube)."""
    out: dict[str, str] = {}
    for name in ["tfx-baseline-thesis"] + list_dampers():   # the piston the other types' sets share
        t = load_damper(name).type
        out.setdefault(t, name)
    return {t: out[t] for t in MODELS if t in out}


def section(report, quick: bool = False) -> None:
    sets = representative_sets()
    report.section("Damper types: internal states",
                   "damperlab models the damper types the thesis names (Sections 2.1 and 7.2) through one model "
                   "interface: " + ", ".join(f"{t} ({MODELS[t].description})" for t in sets) + ". Each runs "
                   "here on its bundled representative set, full stroke at 1 Hz, two cycles, RK4 at the type's "
                   "step; the second cycle is shown. The representative sets share tfx-baseline-thesis' piston and "
                   "valves where the type has them (the mono-tube emulsion runs that set here), so the differences "
                   "come from the type.")
    report.paragraph("All bundled sets are representative, not measured dampers (the thesis' Table E.3 is blank): "
                     "every value's source says why it was chosen.", note=True)
    rows = []
    for t, name in sets.items():
        p = load_damper(name)
        model = MODELS[t]
        res = simulate(p, Sine(1.0, p.x_max / 2, cycles=2), label=name)
        cyc = res.last_cycle()
        s = cyc.summary()
        rows.append((t, name, f"{model.dt:g}", len(model.states), f"{s['F_min_N']:.0f}", f"{s['F_max_N']:.0f}",
                     f"{cyc.energy_per_cycle():.1f}", f"{res.mass_drift_rel:.1e}"))
        png = save(internal_states([cyc], title=f"{t}: {settings_line(p)}, 1 Hz full stroke, cf. Fig. 5.9",
                                   panels=model.figure_panels),
                   report.figure_path(f"types_{t}.png"))
        report.figure(png, f"Internal states of the {t} type ({model.description}); states "
                           f"{', '.join(model.states)}. Static balance: {model.static_balance}.")
    report.table(["type", "set", "RK4 step [s]", "states", "F_min [N]", "F_max [N]", "energy/cycle [J]",
                  "oil mass drift"], rows, caption="The types at 1 Hz, full stroke (last cycle); the mass drift is "
                                                     "the relative change of the oil mass over the run")
