"""The engineer's pages of the workbench: Damper, Simulate, Measurements, Fit, Ride, Sweep & design.

Each page calls damperlab's Python API (params, physics.shimstack, simulate, analysis, rig, fit, vehicle,
sweep, design); long work runs as a :class:`~damperlab.gui.jobs.Job` in a thread with progress and a
Cancel button, so the page stays responsive. Files go into the working folder only
(:class:`~damperlab.gui.files.WorkFolder`).
"""
from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..params.loader import find_set
from ..params.values import si_unit
from ..units import DISPLAY_UNITS, dimension_of, to_si
from . import figs
from .files import PathRefused, safe_name, slug
from .jobs import Job, TqdmLike

DIRECTIONS = ("compression", "rebound")


# ---- damper sets: bundled and the working folder's ----------------------------------------------------
def damper_choices(wb) -> dict[str, str]:
    from ..params import list_dampers
    out = {n: f"{n} (bundled)" for n in list_dampers()}
    for n in wb.work.list("dampers", (".toml",)):
        if not n.endswith(("-compression.toml", "-rebound.toml")):
            out[f"work:{n}"] = f"{n} (working folder)"
    return out


def check_set_file(wb, path: Path) -> None:
    """An uploaded set may refer to stack files only inside the working folder or to bundled stacks."""
    from ..params.stackfile import list_bundled_stacks
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise DamperlabError(f"damper set {path.name}: not a valid TOML text file ({exc})") from None
    for direction, table in (doc.get("stack") or {}).items():
        ref = table.get("file") if isinstance(table, dict) else None
        if ref is None:
            continue
        safe_name(str(ref), f"damper set {path.name}: [stack.{direction}] file")
        if str(ref) in list_bundled_stacks() or (Path(str(ref)).parts[:1] == ("stacks",)
                                                 and Path(str(ref)).stem in list_bundled_stacks()):
            continue
        if not (path.parent / str(ref)).resolve().is_relative_to(wb.work.root):
            raise PathRefused(f"damper set {path.name}: [stack.{direction}] file {ref!r} lies outside the working "
                              "folder")


def _plain(v: Any) -> Any:
    """A design's value as the page shows it: whole numbers as int, floats to 4 digits, anything else as text."""
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return int(v)
    return float(f"{v:.4g}") if isinstance(v, (float, np.floating)) else str(v)


def dyno_files(wb) -> list[str]:
    """The uploaded runs to choose from: every upload but the JSON metadata sidecars (read with their runs)."""
    return [n for n in wb.work.list("uploads") if not n.lower().endswith(".json")]


def load_choice(wb, choice: str, overrides: dict[str, Any] | None = None):
    from ..params import load_damper
    if choice.startswith("work:"):
        p = wb.work.path("dampers", choice[5:])
        check_set_file(wb, p)
        return load_damper(p, overrides or {})
    return load_damper(choice, overrides or {})


def key_rule(key, unit: str | None = None) -> str:
    """The bound of a schema key as one phrase (the rule an inline refusal names), in *unit* when given."""
    parts = []
    f, u = (to_si(1.0, unit), f" {unit}") if unit and unit not in ("1", "-") and not key.integer else (1.0, "")
    if key.lo is not None:
        parts.append(f"{'>' if key.lo_open else '>='} {key.lo / f:g}{u}")
    if key.hi is not None:
        parts.append(f"{'<' if key.hi_open else '<='} {key.hi / f:g}{u}")
    if key.integer:
        parts.append("a whole number")
    if key.choices:
        parts.append("one of " + ", ".join(key.choices))
    return " and ".join(parts) if parts else "any finite value"


#: the unit the Damper page shows a key of a dimension in where its set file gives none: the designer's units
#: that ``params export`` writes (mm, bar, deg, mm2, cm3), stiffness in N/mm, SI otherwise
PAGE_UNITS: dict[str, str] = {**{dim: unit for dim, (unit, _f) in DISPLAY_UNITS.items()}, "stiffness": "N/mm"}


def set_units(choice: str, params, wb=None) -> dict[str, str]:
    """Key -> the unit the page shows and takes a bare number in: the unit the set file writes the key in
    (``{ value, unit, source }``), else :data:`PAGE_UNITS` by the key's dimension, else SI."""
    try:
        where = wb.work.path("dampers", choice[5:]) if choice.startswith("work:") else choice
        _name, doc = find_set(where)
        written = doc.get("parameters") or {}
    except (DamperlabError, OSError):
        written = {}
    out = {}
    for k in params.schema.keys:
        entry = written.get(k.name)
        unit = str(entry.get("unit", "")) if isinstance(entry, dict) else ""
        try:
            ok = bool(unit) and dimension_of(unit) == k.dimension
        except DamperlabError:
            ok = False
        out[k.name] = unit if ok else PAGE_UNITS.get(k.dimension, si_unit(k.dimension))
    return out


def in_unit(value: float, unit: str) -> str:
    """An SI *value* written in *unit*, to 6 significant digits ("10" for 1e6 Pa in bar)."""
    return f"{value / to_si(1.0, unit):.6g}"


_BARE = re.compile(r"^\s*[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?\s*$")


def stack_toml(stack, name: str) -> str:
    """A stack file (the format of params/data/stacks) for *stack*."""
    lines = [f"# shim stack written by the damperlab workbench: {name}", f'description = "{name}"',
             'source = "edited in the damperlab workbench"',
             f'clamp_radius = {{ value = {stack.clamp_radius * 1e3:.6g}, unit = "mm" }}',
             f'seat_radius = {{ value = {stack.seat_radius * 1e3:.6g}, unit = "mm" }}',
             f'E = {{ value = {stack.E / 1e9:.6g}, unit = "GPa" }}', f'nu = {{ value = {stack.nu:.6g}, unit = "1" }}']
    if stack.preload:
        lines.append(f'preload = {{ value = {stack.preload * 1e3:.6g}, unit = "mm" }}')
    if stack.stop is not None:
        lines.append(f'stop = {{ value = {stack.stop * 1e3:.6g}, unit = "mm" }}')
    for s in stack.shims:
        lines += ["", "[[shim]]", f'radius = "{s.radius * 1e3:.6g} mm"', f'thickness = "{s.thickness * 1e3:.6g} mm"']
    return "\n".join(lines) + "\n"


class DamperEditor:
    """The Damper page's model: a set, its edits (validated by the loader's rules) and edited stacks."""

    def __init__(self, wb):
        self.wb = wb
        self.choice = wb.damper_name
        self.base = wb.params
        self.edits: dict[str, str] = {}
        self.stacks: dict[str, Any] = {}          # direction -> edited Stack
        self.units = set_units(self.choice, self.base, wb)

    def load(self, choice: str) -> None:
        self.base = load_choice(self.wb, choice)
        self.choice, self.edits, self.stacks = choice, {}, {}
        self.units = set_units(choice, self.base, self.wb)

    def shown(self, key: str) -> str:
        """The value of *key* as the page shows it: in :attr:`units` (the set file's), a typed option by name."""
        k = self.base.schema.by_name[key]
        v = self.base.values.get(key)
        if k.choices:
            return str(getattr(self.base, key, "") or "")
        if v is None:
            return ""
        return str(int(v)) if k.integer else in_unit(v, self.units[key])

    def edit(self, key: str, text: str) -> str | None:
        """Set *key* to *text*: a bare number in the unit the page shows (:attr:`units`), or a value with its
        own unit (``12 mm``); the refusal with its rule, or None."""
        from ..params import apply_overrides
        if not str(text).strip():
            self.edits.pop(key, None)
            return None
        k = self.base.schema.by_name[key]
        unit = self.units.get(key, "1")
        if _BARE.match(str(text)) and not k.integer and not k.choices and unit not in ("", "1"):
            text = f"{str(text).strip()} {unit}"
        try:
            apply_overrides(self.base, {**self.edits, key: text})
        except DamperlabError as exc:
            return f"{exc} (rule: {key} {key_rule(k, unit)})"
        self.edits[key] = text
        return None

    def params(self):
        """The set with its edits and edited stacks."""
        import dataclasses

        from ..params import apply_overrides
        p = apply_overrides(self.base, self.edits) if self.edits else self.base
        if self.stacks:
            stacks = dict(p.stacks)
            for d, st in self.stacks.items():
                f = self.wb.work.path("stacks", f"edit-{slug(p.name)}-{d}.toml")
                f.write_text(stack_toml(st, f"{p.name} {d}"), encoding="utf-8")
                stacks[d] = {"file": str(f)}
            p = dataclasses.replace(p, stacks=stacks)
        return p

    def stack(self, direction: str):
        from ..params.stack import params_stack
        return self.stacks.get(direction) or params_stack(self.base, direction)

    def stiffness(self, direction: str, stack=None) -> float:
        from ..physics.shimstack import port_area, stack_stiffness
        return stack_stiffness(stack if stack is not None else self.stack(direction),
                               port_area(self.params_no_stack(), direction))

    def params_no_stack(self):
        from ..params import apply_overrides
        return apply_overrides(self.base, self.edits) if self.edits else self.base

    def save_as(self, name: str) -> Path:
        """Write the set (edits and stacks) as a new set in the working folder."""
        from ..fit.pipeline import write_params_toml
        safe_name(name, "set name")
        if "/" in name or not name.strip():
            raise PathRefused(f"set name {name!r} must be a plain name (no folders)")
        p = self.params()
        out = self.wb.work.path("dampers", f"{slug(name)}.toml")
        stacks = {}
        for d, st in self.stacks.items():        # the stack files go beside the set, referred to by name
            f = self.wb.work.path("dampers", f"{slug(name)}-{d}.toml")
            f.write_text(stack_toml(st, f"{name} {d}"), encoding="utf-8")
            stacks[d] = {"file": str(f)}
        if stacks:
            import dataclasses
            p = dataclasses.replace(p, stacks={**dict(p.stacks), **stacks})
        write_params_toml(p, out, name=name, description=f"{name}: edited from {self.base.name} in the workbench")
        text = out.read_text(encoding="utf-8")
        for d in stacks:                            # relative to the set's own folder: the set moves with them
            text = text.replace(str(self.wb.work.path("dampers", f"{slug(name)}-{d}.toml")), f"{slug(name)}-{d}.toml")
        out.write_text(text, encoding="utf-8")
        from ..params import load_damper
        load_damper(out)                            # it loads back, or the refusal is shown
        return out


def _job_panel(ui, holder: dict, name: str, on_done: Callable[[Any], None]):
    """Progress bar, text and Cancel for the job in holder['job']; calls on_done(result) once."""
    with ui.row().classes("items-center w-full"):
        bar = ui.linear_progress(value=0, show_value=False).classes("w-64").props(f'data-testid="{name}-progress"')
        text = ui.label().props(f'data-testid="{name}-job"')
        cancel = ui.button("Cancel", color="grey", on_click=lambda: holder.get("job") and holder["job"].cancel()) \
            .props(f'data-testid="{name}-cancel" no-caps')

    def poll() -> None:
        job: Job | None = holder.get("job")
        if job is None:
            cancel.set_enabled(False)
            return
        bar.value = job.fraction
        text.text = f"{job.name}: {job.text} ({job.elapsed:.1f} s)"
        cancel.set_enabled(job.running)
        if not job.running and not holder.get("shown"):
            holder["shown"] = True
            if job.state == "done":
                try:
                    on_done(job.result)
                except DamperlabError as exc:
                    text.text = f"{job.name}: {exc}"
            elif job.state == "failed":
                text.classes("text-negative")
    ui.timer(0.3, poll)


def _start(holder: dict, name: str, fn: Callable[[Job], Any]) -> None:
    job = holder.get("job")
    if job is not None and job.running:
        return
    holder["job"], holder["shown"] = Job(name, fn), False


# ---- Damper ------------------------------------------------------------------------------------------------
def damper_page(wb) -> None:
    from nicegui import events, ui

    from ..params.stack import Shim
    from ..physics.shimstack import solve_stack
    from .app import frame, section_card
    frame(wb, "damper")
    ed = DamperEditor(wb)
    with ui.row().classes("w-full no-wrap items-start"):
        with ui.column().classes("w-1/2"):
            with section_card("Damper set"):
                with ui.row().classes("items-end"):
                    pick = ui.select(damper_choices(wb), value=ed.choice, label="set").classes("w-72") \
                        .props('data-testid="damper-pick"')
                    err = ui.label().classes("text-negative").props('data-testid="damper-error"')

                async def on_upload(e: events.UploadEventArguments) -> None:
                    try:
                        p = wb.work.save_upload(e.file.name, await e.file.read(), "dampers")
                        check_set_file(wb, p)
                        load_choice(wb, f"work:{p.name}")
                    except DamperlabError as exc:
                        err.text = str(exc)
                        return
                    pick.options = damper_choices(wb)
                    pick.update()
                    pick.value = f"work:{p.name}"
                ui.upload(label="upload a set (.toml)", auto_upload=True, on_upload=on_upload) \
                    .props('accept=.toml data-testid="damper-upload"')
                values = ui.column().classes("w-full gap-0")
            with section_card("Save as a new set"):
                with ui.row().classes("items-end"):
                    new_name = ui.input("new set name", value="my-damper").props('data-testid="save-name"')
                    saved = ui.label().props('data-testid="save-result"')

                def save() -> None:
                    try:
                        out = ed.save_as(new_name.value or "")
                    except DamperlabError as exc:
                        saved.text = str(exc)
                        saved.classes(replace="text-negative")
                        return
                    saved.classes(replace="text-positive")
                    saved.text = f"saved {out.name} in the working folder"
                    pick.options = damper_choices(wb)
                    pick.update()
                ui.button("Save as new set", on_click=save).props('data-testid="save-set" no-caps')
        with ui.column().classes("w-1/2"):
            with section_card("Shim stack (Appendix B)"):
                with ui.row().classes("items-end"):
                    direction = ui.select(list(DIRECTIONS), value="compression", label="direction") \
                        .props('data-testid="stack-direction"')
                    dp_bar = ui.number("dp for the figure [bar]", value=20.0, format="%.1f")
                stiff = ui.label().classes("text-h6").props('data-testid="stack-stiffness"')
                stack_err = ui.label().classes("text-negative").props('data-testid="stack-error"')
                shims_box = ui.column().classes("w-full gap-0")
                fig = ui.image().classes("w-full").props('data-testid="stack-figure"')

    def show_values() -> None:
        """One input per key (name and unit as its label, the bound as its hint): a light page. Values are
        shown and taken in the units the set file writes them in (bar, mm, GPa, deg), SI where it gives none."""
        values.clear()
        p = ed.base
        with values:
            ui.label(f"{p.name} ({p.type}): values in the set file's units; type a number in the unit shown or a "
                     "value with its own unit (e.g. 12 mm); hover a field for its meaning").classes("text-caption")
            refusal = ui.label().classes("text-negative").props('data-testid="key-refusal"')
            with ui.grid(columns=3).classes("w-full gap-x-3 gap-y-0"):
                for k in p.schema.keys:
                    v = p.values.get(k.name)
                    shown = ed.shown(k.name)
                    unit = "" if k.integer or k.choices else ed.units.get(k.name, "")
                    box = ui.input(f"{k.name} [{unit}]" if unit not in ("", "1") else k.name, value=shown,
                                   placeholder="(derived)" if v is None else "")
                    box.props(f'dense data-testid="key-{k.name}" hint="{key_rule(k, unit)}"')
                    box._props["title"] = k.description

                    def changed(_e, key=k.name, box=box, was=shown) -> None:
                        why = None if box.value == was else ed.edit(key, box.value)
                        if box.value == was:
                            ed.edits.pop(key, None)
                        box._props["error"] = why is not None
                        box._props["error-message"] = why or ""
                        box.update()
                        refusal.text = why or ""
                    box.on("blur", changed)
                    box.on("keydown.enter", changed)

    def show_stack() -> None:
        d = direction.value
        shims_box.clear()
        st = ed.stack(d)
        if st is None:
            stiff.text = f"{ed.base.name} gives k_s of the {d} side directly; no stack to edit"
            fig.set_source("")
            return
        with shims_box:
            ui.label(f"{st.k} shims, file order (shim 1 lies on the piston); b = {st.clamp_radius * 1e3:g} mm, "
                     f"r_p = {st.seat_radius * 1e3:g} mm").classes("text-caption")
            for j, s in enumerate(st.shims):
                with ui.row().classes("items-center no-wrap gap-2"):
                    ui.label(f"shim {j + 1}").classes("w-16")
                    r = ui.number("radius [mm]", value=round(s.radius * 1e3, 4), format="%.3f") \
                        .props(f'dense data-testid="shim-{j + 1}-radius"').classes("w-28")
                    t = ui.number("thickness [mm]", value=round(s.thickness * 1e3, 4), format="%.3f") \
                        .props(f'dense data-testid="shim-{j + 1}-thickness"').classes("w-28")
                    ui.button(icon="delete", on_click=lambda _e, j=j: change(remove=j), color="grey") \
                        .props(f'dense flat data-testid="shim-{j + 1}-remove"')
                    r.on("blur", lambda _e, j=j, r=r, t=t: change(j, r.value, t.value))
                    t.on("blur", lambda _e, j=j, r=r, t=t: change(j, r.value, t.value))
                    r.on("keydown.enter", lambda _e, j=j, r=r, t=t: change(j, r.value, t.value))
                    t.on("keydown.enter", lambda _e, j=j, r=r, t=t: change(j, r.value, t.value))
            ui.button("add a shim on top", on_click=lambda: change(add=True)).props('data-testid="shim-add" no-caps')
        draw_stack(st)

    def draw_stack(st) -> None:
        d = direction.value
        try:
            k_s = ed.stiffness(d, st)
            stiff.text = f"k_s = {k_s:.4g} N/m  ({k_s / 1e3:.1f} N/mm, (B.6) with a_v of (4.41))"
            dp = float(dp_bar.value or 20.0) * 1e5
            p = wb.work.path("figures", f"stack-{d}.png")
            figs.save(solve_stack(st, dp).plot(title=f"{ed.base.name} {d} stack at dp = {dp / 1e5:g} bar, "
                                                     f"k_s = {k_s:.4g} N/m"), p)
            fig.set_source(figs.data_url(p))
        except DamperlabError as exc:
            stack_err.text = str(exc)

    def change(j: int | None = None, r_mm: Any = None, t_mm: Any = None, *, remove: int | None = None,
               add: bool = False) -> None:
        d = direction.value
        st = ed.stack(d)
        shims = list(st.shims)
        try:
            if remove is not None:
                if len(shims) == 1:
                    raise DamperlabError("a stack needs at least one shim")
                shims.pop(remove)
            elif add:
                last = shims[-1]
                shims.append(Shim(max(last.radius - 0.5e-3, st.clamp_radius + 0.5e-3), last.thickness))
            elif j is not None:
                r, t = float(r_mm) * 1e-3, float(t_mm) * 1e-3
                if not (math.isfinite(r) and math.isfinite(t)):
                    raise DamperlabError(f"shim {j + 1}: radius and thickness must be numbers in mm")
                if shims[j] == Shim(r, t):
                    return
                shims[j] = Shim(r, t)
            new = st.with_shims(shims)
        except (DamperlabError, TypeError, ValueError) as exc:
            stack_err.text = f"refused: {exc}"
            return
        stack_err.text = ""
        ed.stacks[d] = new
        if remove is not None or add:
            show_stack()
        else:
            draw_stack(new)

    def pick_set(e) -> None:
        try:
            ed.load(e.value)
        except DamperlabError as exc:
            err.text = str(exc)
            return
        err.text = ""
        wb.params_choice = e.value
        show_values()
        show_stack()
    pick.on_value_change(pick_set)
    direction.on_value_change(lambda _e: show_stack())
    dp_bar.on("blur", lambda _e: show_stack())
    show_values()
    ui.timer(0.05, show_stack, once=True)          # the stack's solve and figure after the page is up


# ---- Simulate ----------------------------------------------------------------------------------------------
def parse_variants(text: str) -> list[dict[str, str]]:
    """'n_c=5,20,40' -> [{'n_c': '5'}, ...]; '' -> [{}] (the set as it is)."""
    text = (text or "").strip()
    if not text:
        return [{}]
    key, sep, vals = text.partition("=")
    if not sep or not key.strip() or not vals.strip():
        raise DamperlabError(f"overlay {text!r}: write KEY=V1,V2 (e.g. n_c=5,20,40)")
    return [{key.strip(): v.strip()} for v in vals.split(",") if v.strip()]


def simulate_page(wb) -> None:
    from nicegui import ui

    from ..excitation import Sine, Triangle
    from ..plotting import plot_cvp
    from ..solve import simulate
    from .app import frame, section_card
    frame(wb, "simulate")
    holder: dict = {}
    with section_card("Simulate: excitation and dampers"):
        with ui.row().classes("items-end"):
            dampers = ui.select(damper_choices(wb), value=[wb.damper_name], multiple=True, label="dampers") \
                .classes("w-96").props('data-testid="sim-dampers"')
            over = ui.input("overlay settings (KEY=V1,V2)", value="n_c=10,30").classes("w-56") \
                .props('data-testid="sim-overlay"')
            kind = ui.select(["sine", "triangle"], value="sine", label="excitation")
            freq = ui.number("frequency [Hz]", value=2.0, format="%.3f")
            amp = ui.number("amplitude [mm]", value=20.0, format="%.2f")
            cycles = ui.number("cycles", value=2, format="%g")
            with_pvp = ui.checkbox("and the PVP (sines at the look-up frequencies, this amplitude)") \
                .props('data-testid="sim-pvp"')
        err = ui.label().classes("text-negative").props('data-testid="sim-error"')
        with ui.row():
            run_b = ui.button("Run").props('data-testid="sim-run" no-caps')
            csv_b = ui.button("Download CSV", color="grey").props('data-testid="sim-csv" no-caps')
            png_b = ui.button("Download PNG", color="grey").props('data-testid="sim-png" no-caps')
    state: dict[str, Any] = {}
    out = ui.image().classes("w-full").props('data-testid="sim-figure"')
    pvp_fig = ui.image().classes("w-1/2").props('data-testid="sim-pvp-figure"')

    pvps: list[Any] = []

    def work(job: Job):
        import dataclasses

        from ..analysis import pvp_from_model
        pvps.clear()
        variants = parse_variants(over.value)
        f, a, n = float(freq.value), float(amp.value) * 1e-3, float(cycles.value)
        exc = Sine(f, a, cycles=n) if kind.value == "sine" else Triangle(2 * math.pi * f * a, a, cycles=n)
        runs: list[Any] = []
        total = len(dampers.value or []) * len(variants)
        for name in dampers.value or []:
            for v in variants:
                job.progress(len(runs) / max(total, 1), f"{name} {v}")
                p = load_choice(wb, name, v)
                label = f"{p.name}" + "".join(f", {k} = {x}" for k, x in v.items())
                res = simulate(p, exc, label=label)
                runs.append(res)
                if with_pvp.value:
                    job.progress((len(runs) - 0.5) / max(total, 1), f"PVP of {label}")
                    pv = pvp_from_model(p, amplitude=a)
                    pvps.append(dataclasses.replace(pv, label=label))
        if not runs:
            raise DamperlabError("choose at least one damper")
        return runs

    def done(runs) -> None:
        if pvps:
            from ..plotting import plot_pvp
            q = figs.save(plot_pvp(list(pvps), title="PVP: force at peak velocity (Fig. 2.4)"),
                          wb.work.path("figures", "simulate-pvp.png"))
            pvp_fig.set_source(figs.data_url(q))
        pvps.clear()
        fig, axes = figs.new(13, 8, 2, 2)
        (ax_cvp, ax_fx), (ax_p, ax_ft) = axes
        for res in runs:
            last = res.last_cycle()
            ax_cvp.plot(last.v, last.F, label=res.label)
            ax_fx.plot(last.x * 1e3, last.F, label=res.label)
            line, = ax_ft.plot(res.t, res.F, lw=0.8, label=res.label)
            for col, ls in (("p_r", "-"), ("p_c", "--")):
                if res.has(col):
                    ax_p.plot(res.t, getattr(res, col) / 1e5, ls, lw=0.8, color=line.get_color(),
                              label=f"{col} {res.label}")
        if len(runs) == 1:
            ax_cvp.clear()
            last = runs[0].last_cycle()
            plot_cvp(ax_cvp, last.x, last.v, last.F, label_prefix="")
        ax_cvp.set_title("CVP: force against velocity (last cycle)")
        ax_cvp.set_xlabel("velocity [m/s]")
        ax_cvp.set_ylabel("force [N] (thesis: < 0 in compression)")
        ax_fx.set_title("F-x (last cycle)")
        ax_fx.set_xlabel("x [mm]")
        ax_fx.set_ylabel("force [N]")
        ax_p.set_title("internal states: chamber pressures")
        ax_p.set_xlabel("t [s]")
        ax_p.set_ylabel("pressure [bar]")
        ax_ft.set_title("force against time")
        ax_ft.set_xlabel("t [s]")
        ax_ft.set_ylabel("force [N]")
        for ax in axes.flat:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.tight_layout()
        p = figs.save(fig, wb.work.path("figures", "simulate.png"))
        state["png"] = p
        csv = wb.work.path("exports", "simulate.csv")
        import pandas as pd
        frames = []
        for res in runs:
            df = pd.DataFrame(res.column_data())
            df.insert(0, "run", res.label)
            frames.append(df)
        pd.concat(frames).to_csv(csv, index=False)
        state["csv"] = csv
        out.set_source(figs.data_url(p))
        err.text = ""

    def run() -> None:
        try:
            parse_variants(over.value)
        except DamperlabError as exc:
            err.text = str(exc)
            return
        _start(holder, "simulate", work)
    run_b.on_click(run)
    def download(kind: str) -> None:
        if state.get(kind):
            ui.download.file(state[kind])
        else:
            err.text = "run a simulation first"
    csv_b.on_click(lambda: download("csv"))
    png_b.on_click(lambda: download("png"))
    _job_panel(ui, holder, "sim", done)


# ---- Measurements ------------------------------------------------------------------------------------------
def measurements_page(wb) -> None:
    from nicegui import events, ui

    from ..analysis import compare_with_model, pvp_from_processed
    from ..measurements.channels import ReadOptions, load_measurement
    from ..measurements.processing import process_measurement
    from ..measurements.profiles import list_profiles, load_profile
    from ..measurements.sanity import checked
    from ..plotting import plot_cvp
    from .app import frame, section_card
    frame(wb, "measurements")
    holder: dict = {}
    with section_card("Dyno files"):
        with ui.row().classes("items-end"):
            profile = ui.select(["(none)", *list_profiles()], value="(none)", label="dyno profile") \
                .classes("w-56").props('data-testid="meas-profile"')
            files = ui.select(dyno_files(wb), multiple=True, label="files in the working folder",
                              value=[]).classes("w-96").props('data-testid="meas-files"')
            cutoff = ui.input("force cut-off [Hz] or auto", value="220").classes("w-40") \
                .props('data-testid="meas-cutoff"')
            model = ui.select(damper_choices(wb), value=wb.damper_name, label="model overlay").classes("w-72") \
                .props('data-testid="meas-model"')
        err = ui.label().classes("text-negative").props('data-testid="meas-error"')

        stored: list[str] = []

        async def on_upload(e: events.UploadEventArguments) -> None:
            """Store one uploaded file, then list it and choose it (each file of a multiple upload is its own
            event: the list is read again from the folder every time, so the order of the events is free)."""
            try:
                p = wb.work.save_upload(e.file.name, await e.file.read())
            except DamperlabError as exc:
                err.text = str(exc)
                return
            err.text = f"stored as uploads/{p.name} in the working folder" if p.name != e.file.name else ""
            stored.append(f"uploads/{p.name} ({p.stat().st_size / 1e3:.1f} kB)")
            uploaded.text = "stored: " + ", ".join(stored)
            files.options = dyno_files(wb)
            if not p.name.lower().endswith(".json"):      # a metadata sidecar (RUN.csv.json) goes with its run
                files.value = [*[v for v in (files.value or []) if v != p.name], p.name]
            files.update()
        ui.upload(label="upload dyno files (and their .json sidecars)", multiple=True, auto_upload=True,
                  on_upload=on_upload) \
            .props('data-testid="meas-upload"')
        uploaded = ui.label().classes("text-caption").props('data-testid="meas-uploaded"')

        def relist() -> None:
            """Files that reached the folder otherwise (another tab, the file system) listed when the list opens."""
            names = dyno_files(wb)
            if names != list(files.options):
                files.options = names
                files.value = [v for v in (files.value or []) if v in names]
                files.update()
        files.on("focus", lambda _e: relist())
        with ui.row():
            go = ui.button("Process and compare").props('data-testid="meas-run" no-caps')
    table = ui.table(columns=[{"name": c, "label": c, "field": c} for c in
                              ("file", "samples", "cutoff_hz", "n_avg", "e_rms_N", "e_nrms")], rows=[]) \
        .classes("w-full").props('data-testid="meas-table"')
    enrms = ui.label().classes("text-h6").props('data-testid="meas-enrms"')
    with ui.row().classes("w-full no-wrap"):
        fig_res = ui.image().classes("w-1/2").props('data-testid="meas-residual"')
        fig_cvp = ui.image().classes("w-1/2").props('data-testid="meas-cvp"')
    with ui.row().classes("w-full no-wrap"):
        fig_pvp = ui.image().classes("w-1/2").props('data-testid="meas-pvp"')
        fig_cmp = ui.image().classes("w-1/2").props('data-testid="meas-overlay"')

    def work(job: Job):
        names = list(files.value or [])
        if not names:
            raise DamperlabError("choose or upload at least one dyno file")
        prof = None if profile.value == "(none)" else load_profile(profile.value)
        c_text = (cutoff.value or "auto").strip()
        cut: float | str = "auto" if c_text == "auto" else float(c_text)
        params = load_choice(wb, model.value)
        out = []
        for k, name in enumerate(names):
            job.progress(k / len(names), f"reading {name}")
            path = wb.work.path("uploads", name)
            # as the CLI: a record whose force looks recorded in the other sign convention is refused until a
            # dyno profile states it (never processed with the wrong sign, nor flipped on a guess)
            m = checked(load_measurement(path, ReadOptions(profile=prof)))
            pr = process_measurement(m, cutoff=cut, average=True)
            job.progress((k + 0.5) / len(names), f"model against {name}")
            from ..measurements.settings import SettingsLog, params_for_run
            p_run, _ = params_for_run(params, m, {}, SettingsLog())
            cmp = compare_with_model(m, p_run, cutoff_hz=pr.residual.cutoff_hz)
            out.append((name, pr, cmp, p_run))
        return out

    def done(results) -> None:
        rows = []
        for name, pr, cmp, _p in results:
            rows.append({"file": name, "samples": int(pr.measurement.t.size),
                         "cutoff_hz": f"{pr.residual.cutoff_hz:.0f}", "n_avg": pr.average.n_avg if pr.average else 1,
                         "e_rms_N": f"{cmp.e_rms:.3g}", "e_nrms": f"{100 * cmp.e_nrms:.2f} %"})
        table.rows = rows
        table.update()
        enrms.text = "E_NRMS (5.7): " + ", ".join(f"{r['file']} {r['e_nrms']}" for r in rows)
        name, pr, cmp, p = results[0]
        figs.save(pr.residual.plot(title=f"residual analysis (3.1): {name}"), wb.work.path("figures", "meas-residual.png"))
        fig_res.set_source(figs.data_url(wb.work.path("figures", "meas-residual.png")))
        fig, ax = figs.new(7.5, 4.8)
        for n, prk, _c, _p in results:
            x, v, F = prk.cycle
            if len(results) == 1:
                plot_cvp(ax, x, v, F, label_prefix="measured ")
            else:
                ax.plot(v, F, label=f"{n} (averaged cycle)")
        ax.set_title("CVP of the averaged cycle")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig_cvp.set_source(figs.data_url(figs.save(fig, wb.work.path("figures", "meas-cvp.png"))))
        try:
            pvp = pvp_from_processed([r[1] for r in results])
            fig, ax = figs.new(7.5, 4.8)
            v_top = 0.0
            for d, mk in (("compression", "o-"), ("rebound", "s-")):
                vv, FF = pvp.branch(d)
                ax.plot(vv, FF, mk, label=d)
                v_top = max(v_top, float(np.max(np.abs(vv), initial=0.0)))
            if v_top > 0:                           # a PVP is drawn from rest (Fig. 2.4), even one run's point
                ax.set_xlim(0.0, 1.1 * v_top)
            ax.set_xlabel("|v| at peak [m/s]")
            ax.set_ylabel("force [N]")
            ax.set_title("PVP: force at peak velocity (Fig. 2.4)")
            ax.grid(alpha=0.3)
            ax.legend()
            fig.tight_layout()
            fig_pvp.set_source(figs.data_url(figs.save(fig, wb.work.path("figures", "meas-pvp.png"))))
        except DamperlabError as exc:
            err.text = f"PVP: {exc}"
        fig, ax = figs.new(7.5, 4.8)
        cmp.plot(ax, title=f"{name}: model {p.name} against the measurement, E_RMS {cmp.e_rms:.3g} N, "
                           f"E_NRMS {100 * cmp.e_nrms:.2f} %")
        fig.tight_layout()
        fig_cmp.set_source(figs.data_url(figs.save(fig, wb.work.path("figures", "meas-overlay.png"))))

    def run() -> None:
        err.text = ""
        _start(holder, "measurements", work)
    go.on_click(run)
    _job_panel(ui, holder, "meas", done)


# ---- Fit ------------------------------------------------------------------------------------------------------
def fit_start_choice(wb) -> str:
    """The fit page's first set: the workbench's damper where `fit` can fit it, else a set on the thesis' law
    (its ``-thesis`` twin where one is bundled): fit refuses a valve law that ignores the constants it fits."""
    from ..fit.pipeline import check_fittable
    from ..params import list_dampers
    try:
        check_fittable(load_choice(wb, wb.damper_name))
        return wb.damper_name
    except DamperlabError:
        twin = f"{wb.damper_name}-thesis"
        return twin if twin in list_dampers() else "tfx-baseline-thesis"


def fit_page(wb) -> None:
    from nicegui import ui

    from ..fit import fit_campaign, load_campaign
    from .app import frame, section_card
    frame(wb, "fit")
    holder: dict = {}
    with section_card("Two-stage fit (Section 5.2) on a campaign"):
        ui.label("A campaign: the runs of the lab store (exported into the working folder), or uploaded dyno "
                 "files in the working folder's uploads; stage 1 fits every run, stage 2 the correlations.") \
            .classes("text-caption")
        with ui.row().classes("items-end"):
            source = ui.select({"uploads": "uploaded files (working folder)", "store": "lab store runs"},
                               value="uploads", label="campaign").classes("w-72").props('data-testid="fit-source"')
            damper = ui.select(damper_choices(wb), value=fit_start_choice(wb), label="start from set").classes("w-72")
            sub = ui.input("campaign folder in uploads", value="campaign").props('data-testid="fit-folder"')
            synth = ui.button("Write a synthetic campaign into uploads", color="grey") \
                .props('data-testid="fit-synth" no-caps')
        err = ui.label().classes("text-negative").props('data-testid="fit-error"')
        go = ui.button("Fit").props('data-testid="fit-run" no-caps')
    summary = ui.label().props('data-testid="fit-summary"')
    figs_row = ui.row().classes("w-full")

    def campaign_folder() -> Path:
        if source.value == "store":
            folder = wb.work.path("exports", "campaign")
            folder.mkdir(exist_ok=True)
            for r in wb.store.list_runs():
                if r["status"] == "complete" and r["n_samples"] >= 8:
                    wb.store.export(r["run_id"], folder / f"{r['run_id']}.csv")
            return folder
        return wb.work.path("uploads", sub.value or "campaign")

    def work(job: Job):
        folder = campaign_folder()
        job.progress(0.02, f"reading the campaign in {folder.name}")
        camp = load_campaign(folder)
        params = load_choice(wb, damper.value)
        n = len(camp.by_role("valve")) + len(camp.by_role("bleed")) + len(camp.by_role("validation"))
        return fit_campaign(camp, params, progress=TqdmLike(job, n)), camp

    def done(res) -> None:
        from ..plotting import plot_correlation
        fit, camp = res
        c = fit.correlations
        val = ", ".join(f"{v.run} {100 * v.e_nrms:.2f} %" for v in fit.validation[:6])
        summary.text = (f"{fit.verdict.line() if fit.verdict else ''}; campaign {camp.name}: R^2 valve {c['v_c'].r2:.4f} (compression) / {c['v_r'].r2:.4f} "
                        f"(rebound), bleed {c['b_c'].r2:.4f} / {c['b_r'].r2:.4f}; held-out E_NRMS: {val or 'none'}")
        figs_row.clear()
        p = figs.save(plot_correlation([(c["v_c"], "compression"), (c["v_r"], "rebound")],
                                       title="valve flow-resistance coefficients, stage 1 (cf. Fig. 5.3)"),
                      wb.work.path("figures", "fit-valve.png"))
        groups = [f.n_c for f in fit.stage2]
        q = figs.save(plot_correlation([(c["b_c"], "compression")], group=groups,
                                       title="bleed flow-resistance coefficients, compression (cf. Fig. 5.4)"),
                      wb.work.path("figures", "fit-bleed.png"))
        with figs_row:
            for f in (p, q):
                ui.image(figs.data_url(f)).classes("w-5/12").props('data-testid="fit-figure"')

    def synth_campaign() -> None:
        from ..fit.synth import standard_design, write_campaign
        try:
            target = wb.work.path("uploads", "campaign")
            write_campaign(load_choice(wb, damper.value), target, standard_design(quick=True))
            err.text = f"a synthetic campaign (quick design) was written into {target.relative_to(wb.work.root)}"
        except DamperlabError as exc:
            err.text = str(exc)
    synth.on_click(synth_campaign)
    go.on_click(lambda: _start(holder, "fit", work))
    _job_panel(ui, holder, "fit", done)


# ---- Ride ------------------------------------------------------------------------------------------------------
def ride_page(wb) -> None:
    from nicegui import ui

    from ..plotting.vehicle import plot_psd_comparison
    from ..vehicle.dampers import damper_from_spec
    from ..vehicle.halfbike import HalfBike
    from ..vehicle.params import load_vehicle
    from ..vehicle.ride import ride
    from ..vehicle.roads import road_from_name
    from .app import frame, section_card
    frame(wb, "ride")
    holder: dict = {}
    with section_card("Ride (Chapter 6): half motorbike over an ISO 8608 road"):
        with ui.row().classes("items-end"):
            road = ui.select(["A", "B", "C", "D", "E", "bump"], value="B", label="road class") \
                .props('data-testid="ride-road"')
            speed = ui.number("speed [km/h]", value=80, format="%g").props('data-testid="ride-speed"')
            length = ui.number("road length [m]", value=200, format="%g")
            specs = ui.input("dampers (comma separated)", value="linear:4340, lut:tfx-baseline") \
                .classes("w-96").props('data-testid="ride-dampers"')
        ui.label().classes("text-negative").props('data-testid="ride-error"')
        go = ui.button("Ride").props('data-testid="ride-run" no-caps')
    table = ui.table(columns=[{"name": "metric", "label": "metric", "field": "metric"}], rows=[]) \
        .classes("w-full").props('data-testid="ride-table"')
    psd = ui.image().classes("w-2/3").props('data-testid="ride-psd"')

    def work(job: Job):
        from ..cli.ride_cmd import DEFAULT_VEHICLE
        items = [s.strip() for s in (specs.value or "").split(",") if s.strip()]
        if not items:
            raise DamperlabError("give at least one damper, e.g. linear:4340 or lut:tfx-baseline")
        bike = HalfBike(load_vehicle(DEFAULT_VEHICLE, {}))
        rd = road_from_name(road.value, length=float(length.value) if road.value != "bump" else None, seed=1)
        out = {}
        for k, s in enumerate(items):
            job.progress(k / len(items), f"riding with {s}")
            out[s] = ride(bike, rd, float(speed.value) / 3.6, damper_from_spec(s), progress=False)
        return out

    def done(results) -> None:
        keys = list(next(iter(results.values())).metrics)
        cols = [{"name": "metric", "label": "metric", "field": "metric"}] + \
            [{"name": f"d{k}", "label": s, "field": f"d{k}"} for k, s in enumerate(results)]
        rows = []
        for key in keys:
            row = {"metric": key}
            for k, res in enumerate(results.values()):
                v = res.metrics[key]
                row[f"d{k}"] = (f"{v:.4g}" if isinstance(v, float) else
                                ", ".join(f"{x:.4g}" for x in v) if isinstance(v, (list, tuple)) else str(v))
            rows.append(row)
        table.columns, table.rows = cols, rows
        table.update()
        p = figs.save(plot_psd_comparison(results, title=f"class {road.value}, {speed.value:g} km/h"),
                      wb.work.path("figures", "ride-psd.png"))
        psd.set_source(figs.data_url(p))
    go.on_click(lambda: _start(holder, "ride", work))
    _job_panel(ui, holder, "ride", done)


# ---- Sweep and design -----------------------------------------------------------------------------------
def sweep_page(wb) -> None:
    from nicegui import ui

    from .app import frame, section_card
    frame(wb, "sweep")
    sweep_holder: dict = {}
    design_holder: dict = {}
    with section_card("Sweep: vary one or two keys, a PVP task per variant; the heat map of the peak force"):
        with ui.row().classes("items-end"):
            damper = ui.select(damper_choices(wb), value=wb.damper_name, label="damper").classes("w-72")
            vary1 = ui.input("vary 1", value="n_c=0:40:10").props('data-testid="sweep-vary1"')
            vary2 = ui.input("vary 2 (optional)", value="p_gas0=8 bar,12 bar,16 bar").props('data-testid="sweep-vary2"')
        go = ui.button("Run sweep").props('data-testid="sweep-run" no-caps')
    heat = ui.image().classes("w-2/3").props('data-testid="sweep-heatmap"')
    with section_card("Inverse design against a target PVP"):
        with ui.row().classes("items-end"):
            target = ui.select(damper_choices(wb), value=wb.damper_name, label="target: the PVP of set") \
                .classes("w-72")
            tset = ui.input("target settings (KEY=VALUE)", value="n_c=30").props('data-testid="design-target-set"')
            dvary = ui.input("vary", value="n_c").props('data-testid="design-vary"')
            ui.label("(a small search: 4 generations of 4 per variable)").classes("text-caption")
        go_d = ui.button("Run design").props('data-testid="design-run" no-caps')
    design_text = ui.label().props('data-testid="design-result"')
    overlay = ui.image().classes("w-2/3").props('data-testid="design-overlay"')

    def sweep_work(job: Job):
        """The sweep split along its first variable: one engine call per value, so that progress shows
        and a cancel stops between slices."""
        import xarray as xr

        from ..sweep import Variable, parse_vary, sweep
        base = load_choice(wb, damper.value)
        first = parse_vary(vary1.value or "")
        rest = [v for v in (vary2.value,) if v and v.strip()]
        parts = []
        for k, val in enumerate(first.values):
            job.progress(k / len(first.values), f"{first.name} = {val:g} ({k + 1} of {len(first.values)})")
            parts.append(sweep(base, [Variable(first.name, (val,)), *rest], "pvp", workers=0, progress=False))
        return xr.concat(parts, dim=first.name), [vary1.value, *rest]

    def sweep_done(res) -> None:
        ds, vary = res
        da = ds["F_N"].sel(direction="rebound").isel(freq_hz=-1)      # the rebound force at the fastest PVP point
        f_top = float(ds["freq_hz"].values[-1])
        fig, ax = figs.new(8, 5)
        if da.ndim == 1:
            ax.plot(da[da.dims[0]].values, da.values, "o-")
            ax.set_xlabel(da.dims[0])
            ax.set_ylabel("rebound force at peak velocity [N]")
        else:
            im = ax.pcolormesh(np.arange(da.shape[1]), np.arange(da.shape[0]), da.values, shading="auto")

            def ticks(dim: str, n: int) -> tuple[np.ndarray, list[str]]:
                # at most 10 labels an axis (a 40-point axis stays legible); gas charges in bar
                k = np.unique(np.linspace(0, n - 1, min(n, 10)).round().astype(int))
                vals = da[dim].values[k] / (1e5 if dim == "p_gas0" else 1.0)
                return k, [f"{v:.4g}" for v in vals]
            ax.set_yticks(*ticks(da.dims[0], da.shape[0]))
            ax.set_xticks(*ticks(da.dims[1], da.shape[1]))
            ax.set_ylabel(da.dims[0] + (" [bar]" if da.dims[0] == "p_gas0" else ""))
            ax.set_xlabel(da.dims[1] + (" [bar]" if da.dims[1] == "p_gas0" else ""))
            fig.colorbar(im, ax=ax, label="rebound force at peak velocity [N]")
            if da.shape[0] <= 10 and da.shape[1] <= 10:      # the values written in the cells while they fit
                for i in range(da.shape[0]):
                    for j in range(da.shape[1]):
                        ax.text(j, i, f"{float(da.values[i, j]):.0f}", ha="center", va="center", fontsize=8,
                                color="white")
        ax.set_title(f"sweep of {damper.value}: {'; '.join(vary)}\n(PVP at {f_top:g} Hz, full stroke)", fontsize=10)
        fig.tight_layout()
        heat.set_source(figs.data_url(figs.save(fig, wb.work.path("figures", "sweep-heatmap.png"))))
        ds.attrs = {k: str(v) for k, v in ds.attrs.items()}
        ds.to_netcdf(wb.work.path("exports", "sweep.nc"), engine="h5netcdf")

    def design_work(job: Job):
        job.progress(0.02, "design search in a worker process (cancel stops it)")
        over = parse_variants(tset.value or "")[0]
        return run_in_process(job, _design_child, wb.work.root, damper.value, target.value, over, dvary.value)

    def design_done(res) -> None:
        overlay.set_source(figs.data_url(res["plot"]))
        design_text.text = (f"best: {res['best']}; RMS error {100 * res['error_rel']:.2f} % of the force range "
                            f"(start {100 * res['start_error_rel']:.1f} %), {res['evaluations']} evaluations")

    go.on_click(lambda: _start(sweep_holder, "sweep", sweep_work))
    go_d.on_click(lambda: _start(design_holder, "design", design_work))
    _job_panel(ui, sweep_holder, "sweep", sweep_done)
    _job_panel(ui, design_holder, "design", design_done)


def _design_child(root: str, damper: str, target: str, target_set: dict[str, str], vary: str) -> dict[str, Any]:
    """Inverse design against the PVP of the set *target* (run in a child process; returns plain data)."""
    from ..analysis import pvp_from_model
    from ..design import Target, design
    from ..plotting import plot_design
    from .files import WorkFolder

    class _WB:
        work = WorkFolder(root)
        damper_name = damper
    wb = _WB()
    pvp = pvp_from_model(load_choice(wb, target, target_set))
    what = target + "".join(f", {k} = {v}" for k, v in target_set.items())
    tgt = Target(np.asarray(pvp.v_peak), np.asarray(pvp.F), tuple(pvp.direction), label=f"PVP of {what}")
    r = design(load_choice(wb, damper), tgt, [v.strip() for v in vary.split(";") if v.strip()], maxiter=4,
               popsize=4)
    path = figs.save(plot_design(r), wb.work.path("figures", "design-overlay.png"))
    return {"plot": str(path), "best": {k: _plain(v) for k, v in r.best.items()},
            "error_rel": float(r.error_rel), "start_error_rel": float(r.start_error_rel),
            "evaluations": int(r.evaluations)}


def _child_main(q, fn, args) -> None:
    try:
        q.put(("ok", fn(*args)))
    except DamperlabError as exc:
        q.put(("error", str(exc)))
    except Exception as exc:  # noqa: BLE001 - reported on the page
        q.put(("error", f"{type(exc).__name__}: {exc}"))


def run_in_process(job: Job, fn: Callable[..., Any], *args: Any) -> Any:
    """Run *fn(*args)* in a child process (work without progress hooks): cancel terminates the child."""
    import multiprocessing as mp
    import queue
    import time
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    proc = ctx.Process(target=_child_main, args=(q, fn, args), daemon=True)
    proc.start()
    t0 = time.monotonic()
    try:
        while True:
            try:
                kind, value = q.get(timeout=0.3)
                break
            except queue.Empty:
                if job._cancel.is_set():
                    proc.terminate()
                    job.checkpoint()
                if not proc.is_alive() and q.empty():
                    raise DamperlabError(f"the worker process ended without a result (exit code {proc.exitcode})") \
                        from None
                job.text = f"searching ({time.monotonic() - t0:.0f} s)"
    finally:
        proc.join(timeout=5)
    if kind == "error":
        raise DamperlabError(value)
    return value


def register(wb) -> None:
    from nicegui import ui
    for path, fn in (("/damper", damper_page), ("/simulate", simulate_page), ("/measurements", measurements_page),
                     ("/fit", fit_page), ("/ride", ride_page), ("/sweep", sweep_page)):
        ui.page(path)(lambda fn=fn: fn(wb))


__all__ = ["register", "DamperEditor", "damper_choices", "check_set_file", "parse_variants", "key_rule",
           "stack_toml"]
