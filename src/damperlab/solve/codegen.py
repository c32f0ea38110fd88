"""Kernels built from a damper model's compiled functions: a template expanded for the model's states.

numba compiles a kernel that calls ``rhs`` of one model into machine code that inlines it, so each
model needs its own kernels. Closures over the model's functions would do that but are recompiled in
every process (numba cannot cache closures, nor functions that take dispatchers as arguments). So the
factory writes the kernel source for the model once, as a module file in a cache folder, and imports
it: numba caches its compiled code beside it like any module's (``cache=True``), and the second
process loads it in milliseconds.

Templates are plain Python with these expansions over the model's states 0..n-1 (:func:`render`):

- ``{Y}``: the state names ``y0, y1, ...``;
- ``@(EXPR)``, ``@and(EXPR)``, ``@or(EXPR)``: EXPR repeated with ``$`` replaced by the state's index, joined
  by ``, ``, `` and `` or `` or ``;
- a line ending in ``#@each``: repeated once per state, ``$`` replaced by the index;
- a line ``#@rk4 H XM VM X1 V1 Z`` (or ``#@rk4? ...``): the one RK4 stage every kernel shares (:data:`RK4_STAGE`),
  from the slope ``k1`` at the states ``y$`` over a step of H with the kinematics (XM, VM) at its middle and
  (X1, V1) at its end, into the states ``Z$``; ``#@rk4?`` first asks ``substeps_needed(k1, k2, k3)`` for
  ``m_sub`` and finishes the step only where it needs none (``m_sub == 1``).

Names replaced from the model: ``MODEL_MODULE`` (its module's name), ``STIFF_WEIGHTS`` (1 / state_scale per
state), ``P_R_STATE`` and ``P_C_STATE`` (the indices of its states by role, -1 where it has none); a caller
names the others (``SOLVER_MODULE``). The file name carries a hash of the expanded text and of the sources the
kernel inlines (the model's module, damperlab.physics and damperlab.models), so a changed model never loads a
stale kernel. :func:`render` and the loaded kernels are cached (cleared by :func:`damperlab.caches.clear_caches`).
"""
from __future__ import annotations

import hashlib
import importlib.util
import os
import re
import sys
import tempfile
from functools import cache
from pathlib import Path
from types import ModuleType

from ..caches import register
from ..models import DamperModel

_JOIN = {"": ", ", "and": " and ", "or": " or "}
_MACRO = re.compile(r"@(and|or)?\(")


def _expand_inline(line: str, n: int) -> str:
    out = []
    pos = 0
    while True:
        m = _MACRO.search(line, pos)
        if m is None:
            out.append(line[pos:])
            return "".join(out)
        out.append(line[pos:m.start()])
        depth, i = 1, m.end()
        while depth:
            if line[i] == "(":
                depth += 1
            elif line[i] == ")":
                depth -= 1
            i += 1
        body = line[m.end():i - 1]
        out.append("(" + _JOIN[m.group(1) or ""].join(body.replace("$", str(k)) for k in range(n)) + ")"
                   if m.group(1) else _JOIN[""].join(body.replace("$", str(k)) for k in range(n)))
        pos = i


#: The RK4 stage (Section 5.1) every kernel takes, by a template line ``#@rk4 H XM VM X1 V1 Z`` (module docstring):
#: the slopes k2, k3 at the step's middle from k1 at its start, k4 at its end, and the new states
RK4_STAGE = """\
k2 = m_rhs(XM, VM, @(y$ + 0.5 * H * k1[$]), c)
k3 = m_rhs(XM, VM, @(y$ + 0.5 * H * k2[$]), c)
k4 = m_rhs(X1, V1, @(y$ + H * k3[$]), c)
Z$ = y$ + H / 6.0 * (k1[$] + 2.0 * k2[$] + 2.0 * k3[$] + k4[$])  #@each
"""
_STAGE = re.compile(r"^(\s*)#@rk4(\??) +(\S+) +(\S+) +(\S+) +(\S+) +(\S+) +(\S+)\s*$")


def _stage(indent: str, checked: bool, h: str, xm: str, vm: str, x1: str, v1: str, z: str) -> list[str]:
    """The lines of :data:`RK4_STAGE` for one ``#@rk4`` line (``#@rk4?``: k4 and the update only at m_sub == 1)."""
    lines = (RK4_STAGE.replace("XM", xm).replace("VM", vm).replace("X1", x1).replace("V1", v1).replace("H", h)
             .splitlines())
    update = lines[3].replace("Z$ = y$ + ", "y$ += ") if z == "y" else lines[3].replace("Z$", f"{z}$")
    if not checked:
        return [indent + line for line in (*lines[:3], update)]
    inner = indent + "    "
    return [indent + lines[0], indent + lines[1], indent + "m_sub = substeps_needed(k1, k2, k3)",
            indent + "if m_sub == 1:", inner + lines[2], inner + update]


def expand(template: str, n: int) -> str:
    """The kernel source of *template* (its macros, module docstring) for a model of *n* states.

    Parameters
    ----------
    template : str
        The template's text, its names (``MODEL_MODULE``, ...) already replaced.
    n : int
        The model's number of states.
    """
    staged: list[str] = []
    for line in template.splitlines():
        m = _STAGE.match(line)
        staged.extend(_stage(m.group(1), m.group(2) == "?", *m.groups()[2:]) if m else [line])
    lines: list[str] = []
    for line in staged:
        if line.rstrip().endswith("#@each"):
            body = line.rstrip()[:-len("#@each")].rstrip()
            lines.extend(_expand_inline(body.replace("$", str(k)), n) for k in range(n))
        else:
            lines.append(_expand_inline(line, n))
    text = "\n".join(lines) + "\n"
    names = ", ".join(f"y{k}" for k in range(n))
    return text.replace("{Y}", names)


@cache
def render(template: str, model: DamperModel, **names: str) -> str:
    """The kernel source of *template* for *model*: its names replaced (module docstring), its macros expanded.

    Parameters
    ----------
    template : str
        The template's text (:func:`template`).
    model : DamperModel
        The damper model whose compiled functions the kernel calls.
    **names : str
        Further names to replace, e.g. ``SOLVER_MODULE="..."``.
    """
    weights = tuple(1.0 / float(s) for s in model.state_scale)
    text = (template.replace("MODEL_MODULE", model.module.__name__).replace("STIFF_WEIGHTS", repr(weights))
            .replace("P_R_STATE", str(model.state_index("p_r"))).replace("P_C_STATE", str(model.state_index("p_c"))))
    for name, value in names.items():
        text = text.replace(name, value)
    return expand(text, model.n_states)


@cache
def _sources_digest(module: str) -> str:
    """Hash of the sources a kernel inlines: the model's module and the physics/models packages."""
    h = hashlib.sha256()
    root = Path(__file__).resolve().parent.parent
    files = sorted([*root.joinpath("physics").rglob("*.py"), *root.joinpath("models").rglob("*.py")])
    spec = importlib.util.find_spec(module)
    if spec is not None and spec.origin and spec.origin not in map(str, files):
        files.append(Path(spec.origin))
    for f in files:
        try:
            h.update(f.read_bytes())
        except OSError:
            pass
    return h.hexdigest()


def cache_dir() -> Path:
    """Folder of the generated kernels: $DAMPERLAB_KERNEL_DIR, else ~/.cache/damperlab/kernels (or a temp folder)."""
    env = os.environ.get("DAMPERLAB_KERNEL_DIR")
    candidates = [Path(env)] if env else []
    candidates += [Path.home() / ".cache" / "damperlab" / "kernels", Path(tempfile.gettempdir()) / "damperlab-kernels"]
    for d in candidates:
        try:
            d.mkdir(parents=True, exist_ok=True)
            if os.access(d, os.W_OK):
                return d
        except OSError:
            continue
    raise OSError("no writable folder for the compiled kernels; set DAMPERLAB_KERNEL_DIR")


_LOADED: dict[str, ModuleType] = {}


def build(kind: str, template: str, model: DamperModel, **names: str) -> ModuleType:
    """The kernel module of *template* for *model* (:func:`render`), written to :func:`cache_dir` and imported.

    Parameters
    ----------
    kind : str
        What the kernels are, for the file's name (``"solver"``, ``"batch"``, ``"ride"``).
    template : str
        The template's text (:func:`template`).
    model : DamperModel
        The damper model whose compiled functions the kernels call.
    **names : str
        Further names to replace in the template, e.g. ``SOLVER_MODULE="..."``.
    """
    text = render(template, model, **names)
    model_module = model.module.__name__
    digest = hashlib.sha256((text + _sources_digest(model_module)).encode()).hexdigest()[:16]
    safe = re.sub(r"\W", "_", model_module)
    name = f"_damperlab_{kind}_{safe}_{digest}"
    if name in _LOADED:
        return _LOADED[name]
    path = cache_dir() / f"{name}.py"
    header = f"# generated by damperlab.solve.codegen from the {kind} template for {model_module}; do not edit\n"
    if not path.is_file() or path.read_text(encoding="utf-8") != header + text:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(header + text, encoding="utf-8")
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    _LOADED[name] = mod
    return mod


def template(package_file: str, name: str) -> str:
    """The text of the template file *name* beside *package_file*.

    Parameters
    ----------
    package_file : str
        A module's ``__file__`` (the template lies in its folder).
    name : str
        The template's file name, e.g. ``"solver_kernels.tmpl"``.
    """
    return Path(package_file).with_name(name).read_text(encoding="utf-8")


def clear() -> None:
    """Forget the rendered templates, the sources' digests and the loaded kernel modules (they are rebuilt, from
    numba's cache on disk, on next use)."""
    render.cache_clear()
    _sources_digest.cache_clear()
    _LOADED.clear()


register("damperlab.solve.codegen", clear)
