"""Writing a design: a damper set TOML that `load_damper` reads, and the overlay figure."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..params.schema import DAMPER_KEYS

_SI = {"length": "m", "area": "m2", "volume": "m3", "mass": "kg", "time": "s", "pressure": "Pa", "force": "N",
       "stiffness": "N/m", "damping": "Ns/m", "viscosity": "Pa*s", "density": "kg/m3", "velocity": "m/s",
       "acceleration": "m/s2", "angle": "rad", "frequency": "Hz", "dimensionless": "1"}
_DERIVED = ("derived from", "equal to D_wp", "computed from [stack.")


def _unit(dimension: str) -> str:
    """The SI unit (factor 1) that damperlab's unit table gives *dimension* (values are held in it)."""
    from ..units import _UNITS
    for name, (factor, dim) in _UNITS.items():
        if dim == dimension and factor == 1.0:
            return name
    return _SI.get(dimension, "1")


def _q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def design_toml(params: Any, *, name: str, description: str, varied: dict[str, Any]) -> str:
    """The damper set *params* as TOML (SI values; stacks written inline; *varied* keys sourced to the design)."""
    from ..physics.shimstack import params_stack
    from .catalogue import stack_table
    lines = ["# written by `damperlab design`: the best design found; load it with --damper THIS_FILE", "[meta]",
             f"name = {_q(name)}", f"description = {_q(description)}", "", "[parameters]"]
    keys = params.schema.keys if hasattr(params, "schema") else DAMPER_KEYS      # the damper type's keys
    for k in keys:
        v = getattr(params, k.name, None)
        src = str(params.sources.get(k.name, ""))
        if v is None or any(src.startswith(d) for d in _DERIVED):
            continue
        src = "damperlab design (searched)" if k.name in varied else (src or "of the starting set")
        unit = _unit(k.dimension)
        val = _q(v) if isinstance(v, str) else int(v) if k.integer else repr(float(v))   # a choice key: its name
        lines.append(f"{k.name} = {{ value = {val}, unit = {_q(unit)}, source = {_q(src)} }}")
    for d in ("compression", "rebound"):
        st = params_stack(params, d) if d in params.stacks else None
        if st is None:
            continue
        t = stack_table(st)
        lines += ["", f"[stack.{d}]", f"clamp_radius = {_q(t['clamp_radius'])}", f"seat_radius = {_q(t['seat_radius'])}",
                  f"E = {{ value = {t['E']['value']!r}, unit = \"GPa\", source = \"of the starting stack\" }}",
                  f"nu = {{ value = {t['nu']['value']!r}, unit = \"1\", source = \"of the starting stack\" }}"]
        for sh in t["shim"]:
            lines += ["", f"[[stack.{d}.shim]]", f"radius = {_q(sh['radius'])}", f"thickness = {_q(sh['thickness'])}"]
    return "\n".join(lines) + "\n"


def plot_design(result: Any, path: str | Path) -> Path:
    """Target (points), start (dashed) and best design (solid) PVPs overlaid."""
    from ..figures import pyplot
    from ..outputs import save_figure
    plt = pyplot()
    tgt = result.problem.target
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for direction, colour in (("rebound", "tab:red"), ("compression", "tab:blue")):
        sel = np.array([d == direction for d in tgt.direction])
        if not sel.any():
            continue
        order = np.argsort(tgt.v[sel])
        v = tgt.v[sel][order]
        ax.plot(v, tgt.F[sel][order], "o", ms=7, mfc="none", color=colour, label=f"target, {direction}")
        ax.plot(v, result.start_F[sel][order], ":", color=colour, lw=1.5, label=f"start, {direction}")
        ax.plot(v, result.best_F[sel][order], "-", color=colour, lw=2, label=f"best design, {direction}")
    ax.axhline(0, color="0.6", lw=0.6)
    ax.set_xlabel("peak velocity |v| [m/s]")
    ax.set_ylabel("force at peak velocity [N]  (compression < 0)")
    ax.set_title(f"design of {result.start.name}: RMS error {result.error_rel * 100:.2f} % of the force range "
                 f"(start {result.start_error_rel * 100:.1f} %)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.set_xlim(0, None)
    ax.legend(fontsize=8)
    fig.tight_layout()
    try:
        return save_figure(fig, path, "design figure")
    finally:
        plt.close(fig)
