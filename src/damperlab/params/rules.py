"""The rules between a damper set's values that hold for every type: geometry that can exist, the valve
diameters the stacks' face shims give (4.40), and the sources of the values derived from a stack."""
from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ..errors import DamperlabError, GeometryWarning, warn
from .schema import Key
from .stack import face_shim_radius


def refuse_wide_shim(label: str, direction: str, radius: float, bore: float | None) -> None:
    """Refuse a shim of *radius* [m] in the *direction* stack beyond the bore radius (the stack sits inside the tube).

    Parameters
    ----------
    label : str
        How messages name the set.
    direction : str
        The stack's direction.
    radius : float
        The shim's radius [m].
    bore : float or None
        The bore D_c [m] (None: not checked).
    """
    if bore is not None and radius > bore / 2:
        raise DamperlabError(f"{label}: [stack.{direction}] has a shim of radius {radius * 1e3:g} mm, beyond the "
                             f"bore radius D_c / 2 = {bore / 2 * 1e3:g} mm; the stack sits inside the tube")


def stack_source(direction: str) -> str:
    """The source of a k_s computed from the *direction* stack.

    Parameters
    ----------
    direction : str
        The stack's direction.
    """
    return f"computed from [stack.{direction}] by (B.1)-(B.6)"


#: the valve diameter each stack gives: D_v of (4.40) is the diameter of the stack's face shim (on the piston)
FACE_KEYS = {"compression": "D_v_c", "rebound": "D_v_r"}
#: a given D_v and its face shim's diameter closer than this [m] agree: set files write diameters to 0.001 mm,
#: so below 1 um a difference is the rounding of the written numbers, not another shim
FACE_TOLERANCE = 1e-6


def face_source(direction: str) -> str:
    """The source of a D_v taken from the *direction* stack's face shim.

    Parameters
    ----------
    direction : str
        The stack's direction.
    """
    return f"derived from [stack.{direction}]: the diameter of its face shim, on the piston (4.40)"


def valve_diameters(values: dict[str, float | None], sources: dict[str, str], stacks: Mapping[str, Any],
                     label: str, keys: Mapping[str, Key]) -> None:
    """D_v_c, D_v_r from the face shims of the set's stacks (4.40) when not given (or derived before, so that
    they follow a changed stack); a given value that contradicts its stack is kept and warned about, both named.

    Parameters
    ----------
    values : dict
        The set's SI values by key (changed in place).
    sources : dict
        Their sources by key (changed in place).
    stacks : Mapping
        The set's stack tables by direction.
    label : str
        How messages name the set.
    keys : Mapping
        The type's keys by name.
    """
    for direction, key in FACE_KEYS.items():
        if direction not in stacks or key not in keys:
            continue
        radius = face_shim_radius(stacks[direction], f"{label} [stack.{direction}]")
        if radius is None:
            continue                    # a stack without shims: refused by the Stack itself
        refuse_wide_shim(label, direction, radius, values.get("D_c"))      # named by its stack, not as D_v
        face, given = 2.0 * radius, values.get(key)
        if given is None or sources.get(key) == face_source(direction):
            values[key], sources[key] = face, face_source(direction)
        elif abs(given - face) > FACE_TOLERANCE:
            warn(f"{label}: {key} = {given * 1e3:g} mm is given, but the face shim of [stack.{direction}] (the shim "
                 f"on the piston, the valve of (4.40)) is {face * 1e3:g} mm in diameter; the given {key} = "
                 f"{given * 1e3:g} mm is used: leave {key} out to follow the stack", GeometryWarning, stacklevel=3)


#: the keys _check_geometry reads (a damper type without them, e.g. one without piston ports, is not checked)
GEOMETRY_CHECKED = ("D_c", "D_rod", "D_wp", "n_v_c", "n_v_r", "D_v_c", "D_v_r", "x_max", "L_0", "L_wp")


def check_geometry(v: dict[str, Any], label: str) -> None:
    """Refuse geometry that cannot exist (Fig. 4.1): ports that do not fit the piston, shims wider than the
    bore, an extended length that cannot hold the stroke and the body.

    Parameters
    ----------
    v : dict
        The set's SI values by key (those of :data:`GEOMETRY_CHECKED`).
    label : str
        How messages name the set.
    """
    annulus = math.pi * (v["D_c"] ** 2 - v["D_rod"] ** 2) / 4
    d_r = v["D_wp_r"] if v["D_wp_r"] is not None else v["D_wp"]
    ports = math.pi / 4 * (v["n_v_c"] * v["D_wp"] ** 2 + v["n_v_r"] * d_r ** 2)
    if ports >= annulus:
        raise DamperlabError(f"{label}: the piston's ports (n_v_c = {v['n_v_c']:g} of D_wp = {v['D_wp'] * 1e3:g} mm, "
                             f"n_v_r = {v['n_v_r']:g} of {d_r * 1e3:g} mm: {ports * 1e6:.4g} mm2) do not fit the piston "
                             f"annulus between D_rod and D_c ({annulus * 1e6:.4g} mm2); the ports must be smaller "
                             "than the piston")
    for key in ("D_v_c", "D_v_r"):
        if v[key] > v["D_c"]:
            raise DamperlabError(f"{label}: {key} = {v[key] * 1e3:g} mm is wider than the bore D_c = "
                                 f"{v['D_c'] * 1e3:g} mm; the shim rests on the piston inside the tube")
    if v.get("L_ext") is not None:
        need = v["x_max"] + v["L_0"] + v["L_wp"]
        if v["L_ext"] < need:
            raise DamperlabError(f"{label}: L_ext = {v['L_ext'] * 1e3:g} mm is shorter than the stroke plus the body, "
                                 f"x_max + L_0 + L_wp = {need * 1e3:g} mm; the damper could not be that short")


__all__ = ["refuse_wide_shim", "stack_source", "FACE_KEYS", "FACE_TOLERANCE", "face_source", "valve_diameters",
           "GEOMETRY_CHECKED", "check_geometry"]
