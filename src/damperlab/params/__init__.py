"""Parameter sets: bundled TOML files, validation, overrides; one schema per damper type.

One loader reads every kind of set the tool ships or takes (the same TOML layout, unit parsing and one-line
errors): damper sets (:func:`load_damper`), shim-stack files (:func:`load_stack`, :mod:`.stackfile`) and
vehicle sets (:func:`load_vehicle`, :mod:`.vehicle`).
"""
from __future__ import annotations

from pathlib import Path

from .damper import DamperParams, settings_text
from .loader import (
    SetDocument,
    apply_overrides,
    damper_type,
    describe_units,
    find_set,
    list_dampers,
    load_damper,
    parse_set_option,
    read_set,
)
from .schema import DAMPER_KEYS, DEFAULT_TYPE, KEYS_BY_NAME, Adjuster, Schema
from .schemas import SCHEMAS, adjusters, register_schema, schema_for
from .stack import Shim, Stack
from .tomlfile import read_toml
from .vehicle import VehicleParams, list_vehicles, load_vehicle

__all__ = ["DamperParams", "load_damper", "list_dampers", "apply_overrides", "parse_set_option",
           "find_set", "describe_units", "damper_type", "DAMPER_KEYS", "KEYS_BY_NAME", "DEFAULT_TYPE", "SCHEMAS",
           "Schema", "register_schema", "schema_for", "load_stack", "load_vehicle", "list_vehicles", "VehicleParams",
           "read_set", "read_toml", "SetDocument", "settings_text", "Shim", "Stack", "Adjuster", "adjusters"]


def load_stack(name_or_path: str | Path) -> Stack:
    """Read a shim-stack file (Appendix B): a path, or a bundled stack's name (``"tfx-baseline-rebound"``).

    Parameters
    ----------
    name_or_path : str or Path
        The stack file, or a bundled stack's name.

    Returns
    -------
    Stack
        The validated stack in SI units (:class:`damperlab.params.stack.Stack`).
    """
    return Stack.from_file(name_or_path)
