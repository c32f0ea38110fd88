"""Write a damper set with its shim-stack files into a folder, ready to edit and to load again.

``damperlab params export NAME DIR`` (and :func:`export_set`) writes ``DIR/NAME.toml`` and, for each shim
stack of the set, ``DIR/stacks/NAME-DIRECTION.toml``, which the set refers to by a path relative to itself
(``[stack.rebound] file = "stacks/NAME-rebound.toml"``): :func:`damperlab.params.load_damper` on
``DIR/NAME.toml`` gives the same set back (``tests/test_params_export.py``). Values are written in the units
a designer reads (mm, bar, deg; SI otherwise) with their sources; values the loader derives (``f_m`` from
``f_v``, ``D_wp_r`` from ``D_wp``, ``k_s`` and the valve diameter ``D_v`` from a stack) are left out, so that
they follow an edit. The adjuster positions go in ``[settings]``. A stack
kept in its own file is copied with its comments; an inline stack is written out from its values.
"""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from ..conventions import Direction
from ..outputs import mark_line, write_text
from ..units import DISPLAY_UNITS
from .damper import STACK_KEYS, DamperParams
from .rules import FACE_KEYS, face_source, stack_source
from .stack import params_stack
from .stackfile import find_stack_file
from .tomlfile import read_toml
from .values import si_unit


def _number(x: float, exact: bool = False) -> str:
    """A TOML number with 12 significant digits (round trip to 5e-13 relative, no float noise), or *exact*: the
    float itself, in its shortest form."""
    if x == int(x) and abs(x) < 1e15:
        return str(int(x)) + ".0"
    if exact:
        return repr(float(x))          # the shortest text that gives the float back exactly
    return format(x, ".12g").replace("e+", "e")


def _string(text: str) -> str:
    return '"' + str(text).replace("\\", "/").replace('"', "'").replace("\n", " ") + '"'


def _entry(value: float, dimension: str, source: str, exact: bool = False) -> str:
    # exact: in SI, the float itself; else in the unit a designer reads (mm, bar), 12 digits
    unit, factor = (si_unit(dimension), 1.0) if exact else DISPLAY_UNITS.get(dimension, (si_unit(dimension), 1.0))
    return (f"{{ value = {_number(value / factor, exact)}, unit = {_string(unit)}, "
            f"source = {_string(source or 'given')} }}")


def set_text(params: DamperParams, name: str, description: str = "",
             stack_files: Mapping[str, str] | None = None, *, meta: Mapping[str, str] | None = None,
             header: str | None = None, exact: bool = False) -> str:
    """The TOML text of *params* as a set named *name*; ``stack_files[direction]`` is the file each stack
    refers to (default: the set's own stack tables are written inline). The one writer of damper sets:
    ``params export`` and the fitted and identified sets (:func:`damperlab.fit.pipeline_output.write_params_toml`).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    name : str
        Name of the exported set.
    description : str
        Its description (default: exported from *params*).
    stack_files : mapping of str to str, optional
        Direction -> the stack file each stack refers to (None: the stacks are written inline).
    meta : mapping of str to str, optional
        Further ``[meta]`` entries (key -> a TOML value written as given).
    header : str, optional
        The comment lines at the top (default: the export's).
    exact : bool
        Every value in SI to its last bit (fitted values); default: 12 significant digits in the units a
        designer reads (mm, bar).
    """
    schema = params.schema
    # D_v follows its stack's face shim, so it is left out while the stack is written; a stack replaced by its
    # stiffness (k_s given) leaves D_v behind, which the set must then state
    derived = {**schema.derived_sources,
               **{key: face_source(d) for d, key in FACE_KEYS.items() if d in params.stacks}}
    top = header if header is not None else (f"# damper parameter set {name}: {mark_line('params export')}\n"
                                             f"# exported from {params.name}; edit the values (any unit of the "
                                             "same dimension) and the stacks")
    lines = [*top.splitlines(),
             "[meta]", f"name = {_string(name)}", f"type = {_string(params.type)}", "version = 1",
             f"description = {_string(description or f'{params.name}, exported by damperlab')}",
             *(f"{k} = {v}" for k, v in (meta or {}).items()), "",
             "[parameters]"]
    settings = [f"{k:<8} = {{ value = {v}, unit = \"1\", source = {_string(params.sources.get(k) or 'given')} }}"
                for k, v in params.settings.items()]
    for key in schema.keys:
        value = params.values.get(key.name)
        source = params.sources.get(key.name, "")
        if value is None or source == derived.get(key.name) or key.name in params.settings:
            continue
        if not source and value == schema.defaults.get(key.name):
            continue                      # a default the set did not give: it stays the default
        direction = {ks: d for d, ks in STACK_KEYS.items()}.get(key.name)
        if direction is not None and direction in params.stacks and source == stack_source(direction):
            continue                      # the stack file gives it
        if key.choices:
            lines.append(f"{key.name:<8} = {{ value = {_string(key.choices[int(value)])}, "
                         f"source = {_string(source or 'given')} }}")
        elif key.integer:
            lines.append(f"{key.name:<8} = {{ value = {int(value)}, unit = \"1\", source = {_string(source or 'given')} }}")
        else:
            lines.append(f"{key.name:<8} = {_entry(value, key.dimension, source, exact)}")
    if settings:
        lines += ["", "# the adjuster positions every command uses unless --set gives others", "[settings]", *settings]
    for direction in Direction:
        if direction not in params.stacks:
            continue
        lines += ["", f"[stack.{direction}]"]
        if stack_files and direction in stack_files:
            lines.append(f"file = {_string(stack_files[direction])}")
        else:
            lines += _stack_lines(params, direction, f"stack.{direction}.")
    return "\n".join(lines) + "\n"


def _stack_lines(params: DamperParams, direction: str, prefix: str = "") -> list[str]:
    stack = params_stack(params, direction)
    assert stack is not None
    src = stack.sources
    lines = []
    if stack.description:
        lines.append(f"description = {_string(stack.description)}")
    if src.get("stack"):
        lines.append(f"source = {_string(src['stack'])}")
    lines += [f"clamp_radius = {_entry(stack.clamp_radius, 'length', src.get('clamp_radius', ''))}",
              f"seat_radius = {_entry(stack.seat_radius, 'length', src.get('seat_radius', ''))}",
              f"E = {{ value = {_number(stack.E / 1e9)}, unit = \"GPa\", source = {_string(src.get('E') or 'given')} }}",
              f"nu = {{ value = {_number(stack.nu)}, unit = \"1\", source = {_string(src.get('nu') or 'given')} }}"]
    if stack.preload:
        lines.append(f"preload = {_entry(stack.preload, 'length', src.get('preload', ''))}")
    if stack.stop is not None:
        lines.append(f"stop = {_entry(stack.stop, 'length', src.get('stop', ''))}")
    for i, shim in enumerate(stack.shims):
        note = "   # on the piston (thesis shim k)" if i == 0 else ""
        lines += ["", f"[[{prefix}shim]]{note}", f"radius = \"{_number(shim.radius * 1e3)} mm\"",
                  f"thickness = \"{_number(shim.thickness * 1e3)} mm\""]
    return lines


def _stack_file_text(params: DamperParams, direction: str, name: str) -> str:
    """The stack file of *direction*: the set's own stack file with its comments, or written from its values."""
    mark = f"# {name} {direction} shim stack: {mark_line('params export')}\n"
    raw = params.stacks[direction]
    if set(raw) == {"file"}:
        path = find_stack_file(raw["file"])
        doc = read_toml(path, str(raw["file"]), "stack file")
        if "file" not in doc:            # the file holds the stack itself: keep it as written, comments and all
            return mark + path.read_text(encoding="utf-8")
    return mark + "\n".join(_stack_lines(params, direction)) + "\n"


def export_set(params: DamperParams, folder: str | Path, name: str | None = None,
               description: str = "") -> list[Path]:
    """Write *params* and its stack files into *folder*; returns the files written (the set first).

    Parameters
    ----------
    params : DamperParams
        The set to write (overrides applied: the file holds the resolved values).
    folder : str or Path
        Where to write; created when missing.
    name : str, optional
        The new set's name and file stem (default: the set's name).
    description : str, optional
        Its ``[meta] description``.

    Returns
    -------
    list of Path
        ``folder/NAME.toml`` and ``folder/stacks/NAME-DIRECTION.toml`` for each stack.
    """
    folder = Path(folder)
    name = name or params.name
    files: dict[str, tuple[str, str]] = {}          # every text is made before anything is written
    stack_files: dict[str, str] = {}
    for direction in Direction:
        if direction in params.stacks:
            rel = f"stacks/{name}-{direction}.toml"
            files[rel] = (_stack_file_text(params, direction, name), f"the {direction} stack file")
            stack_files[direction] = rel
    files = {f"{name}.toml": (set_text(params, name, description, stack_files), "the parameter set"), **files}
    return [write_text(folder / rel, text, what) for rel, (text, what) in files.items()]


__all__ = ["export_set", "set_text"]
