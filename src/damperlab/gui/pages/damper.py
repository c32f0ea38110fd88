"""The Damper page (``/damper``): a set's values in its own units, edited under the loader's rules with the
rule named in each refusal, its shim stacks (Appendix B) edited shim by shim with the stiffness (B.6) and the
plate figure, and the edited set saved as a new set in the working folder.

:class:`DamperEditor` is the page's model (no NiceGUI): the set, its edits and its edited stacks.
"""
from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path
from typing import Any

from ...conventions import Direction, choose
from ...errors import DamperlabError
from ...fit.pipeline_output import write_params_toml
from ...params import apply_overrides, load_damper
from ...params.loader import find_set
from ...params.stack import Shim, params_stack
from ...params.values import si_unit
from ...physics.shimstack import port_area, solve_stack, stack_stiffness
from ...units import DISPLAY_UNITS, dimension_of, to_si
from .. import figs
from ..files import PathRefused, safe_name, slug
from ..layout import frame, section_card
from ..sets import check_set_file, damper_choices, load_choice


def key_rule(key, unit: str | None = None) -> str:
    """The bound of a schema key as one phrase (the rule an inline refusal names), in *unit* when given; an
    adjuster's from its one description (``0..43 clicks (0 = firm), a whole number``)."""
    if key.adjuster is not None:
        return f"{key.adjuster.range_text}, a whole number"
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
        self.stacks: dict[Direction, Any] = {}    # direction -> edited Stack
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
        p = apply_overrides(self.base, self.edits) if self.edits else self.base
        if self.stacks:
            stacks = dict(p.stacks)
            for d, st in self.stacks.items():
                f = self.wb.work.path("stacks", f"edit-{slug(p.name)}-{d}.toml")
                f.write_text(stack_toml(st, f"{p.name} {d}"), encoding="utf-8")
                stacks[d] = {"file": str(f)}
            p = dataclasses.replace(p, stacks=stacks)
        return p

    def stack(self, direction: Direction | str):
        """The edited stack of *direction*, else the set's own (None where the set gives k_s directly)."""
        direction = choose(Direction, direction, "stack direction")
        return self.stacks.get(direction) or params_stack(self.base, direction)

    def stiffness(self, direction: Direction | str, stack=None) -> float:
        """The stack's stiffness k_s (B.6) over the port area a_v (4.41) of *direction* [N/m]."""
        direction = choose(Direction, direction, "stack direction")
        return stack_stiffness(stack if stack is not None else self.stack(direction),
                               port_area(self.params_no_stack(), direction))

    def params_no_stack(self):
        return apply_overrides(self.base, self.edits) if self.edits else self.base

    def save_as(self, name: str) -> Path:
        """Write the set (edits and stacks) as a new set in the working folder."""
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
            p = dataclasses.replace(p, stacks={**dict(p.stacks), **stacks})
        write_params_toml(p, out, name=name, description=f"{name}: edited from {self.base.name} in the workbench")
        text = out.read_text(encoding="utf-8")
        for d in stacks:                            # relative to the set's own folder: the set moves with them
            text = text.replace(str(self.wb.work.path("dampers", f"{slug(name)}-{d}.toml")), f"{slug(name)}-{d}.toml")
        out.write_text(text, encoding="utf-8")
        load_damper(out)                            # it loads back, or the refusal is shown
        return out


def damper_page(wb) -> None:
    from nicegui import events, ui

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
                    direction = ui.select([d.value for d in Direction], value=Direction.COMPRESSION.value, label="direction") \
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
        d = Direction(direction.value)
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
        d = Direction(direction.value)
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
        d = Direction(direction.value)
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


__all__ = ["damper_page", "DamperEditor", "key_rule", "set_units", "in_unit", "stack_toml", "PAGE_UNITS"]
