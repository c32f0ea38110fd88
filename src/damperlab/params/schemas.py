"""The parameter schemas of the bundled damper types, next to the keys they are made of, and their registry.

Each damper type (``[meta] type`` of a set) has one :class:`~damperlab.params.schema.Schema`: its keys, the
defaults of its optional keys, the rules between keys (its ``finish`` hook) and its adjuster keys
(``settings``). The bundled types' schemas are defined here, so that reading a set needs no model; a type
added at run time registers its own (:func:`register_schema`, done by :func:`damperlab.models.register`).
Schemas are data: no physics is imported.
"""
from __future__ import annotations

import math

from ..errors import DamperlabError
from .laws import unused_sentence
from .schema import (
    BLEED_KEYS,
    BLEED_LOSS_KEYS,
    DAMPER_KEYS,
    DERIVED_SOURCES,
    GEOMETRY_KEYS,
    OIL_KEYS,
    OPTIONAL_DEFAULTS,
    PISTON_VALVE_KEYS,
    Adjuster,
    Key,
    Schema,
    check_compression_chamber,
    check_rod_and_bleed,
    derive_common,
)

_L, _P, _D = "length", "pressure", "dimensionless"


# ---------------------------------------------------------------- monotube-emulsion

def finish_emulsion(v: dict, sources: dict, stacks: dict, label: str) -> None:
    """Rules between the keys of an emulsion mono-tube, and the values derived from others."""
    check_rod_and_bleed(v, label)
    if v["L_gas0"] >= v["L_0"] - v["L_wp"]:
        raise DamperlabError(f"{label}: L_gas0 = {v['L_gas0']:g} m must be smaller than L_0 - L_wp = {v['L_0'] - v['L_wp']:g} m")
    check_compression_chamber(v, label, ("L_gas0",))
    derive_common(v, sources)


#: the thesis' emulsion mono-tube (Sections 4.1-4.6, Table E.3)
EMULSION_SCHEMA = Schema(DAMPER_KEYS, OPTIONAL_DEFAULTS, finish_emulsion, DERIVED_SOURCES, unused=unused_sentence)


# ---------------------------------------------------------------- monotube-ifp

IFP_KEYS: tuple[Key, ...] = (
    Key("L_0", "length", "inner length of the tube available to oil, floating piston and gas at full extension",
        lo=0, lo_open=True),
    Key("p_gas0", "pressure", "gas charge pressure at full extension, absolute (4.20)", lo=0, lo_open=True),
    Key("L_gas0", "length", "gas-column height behind the floating piston at full extension (4.20)", lo=0, lo_open=True),
    Key("L_fp", "length", "height of the floating piston", lo=0),
    Key("m_fp", "mass", "mass of the floating piston", lo=0, lo_open=True),
    Key("F_fp", "force", "Coulomb friction of the floating piston's seal", lo=0),
)


def finish_ifp(v: dict, sources: dict, stacks: dict, label: str) -> None:
    """Rules between the keys of a mono-tube with a floating piston, and the values derived from others."""
    check_rod_and_bleed(v, label)
    check_compression_chamber(v, label, ("L_fp", "L_gas0"))
    area_c = math.pi * v["D_c"] ** 2 / 4
    if area_c * v["L_gas0"] <= math.pi * v["D_rod"] ** 2 / 4 * v["x_max"] * 1.2:
        raise DamperlabError(f"{label}: the gas column A_c*L_gas0 must exceed the rod volume at full stroke "
                             "(A_rod*x_max) with a margin of 20 %, or the floating piston bottoms out")
    derive_common(v, sources)


#: the mono-tube with a floating piston between oil and gas
IFP_SCHEMA = Schema(GEOMETRY_KEYS + OIL_KEYS + IFP_KEYS + BLEED_KEYS + PISTON_VALVE_KEYS + BLEED_LOSS_KEYS,
                    OPTIONAL_DEFAULTS, finish_ifp, DERIVED_SOURCES)


# ---------------------------------------------------------------- twin-tube

TWIN_KEYS: tuple[Key, ...] = (
    Key("L_0", _L, "inner length of the inner tube available to oil with the piston at full extension", lo=0, lo_open=True),
    Key("V_res", "volume", "volume of the reservoir between the tubes (oil and gas)", lo=0, lo_open=True),
    Key("V_gas0", "volume", "gas volume in the reservoir at full extension", lo=0, lo_open=True),
    Key("p_gas0", _P, "reservoir gas pressure at full extension, absolute (p_0 for an open twin-tube)", lo=0, lo_open=True),
    # base valve: compression shim stack
    Key("n_bv", "dimensionless", "number of base-valve compression ports", integer=True, lo=1),
    Key("D_bv", _L, "diameter of one base-valve compression port (4.41)", lo=0, lo_open=True),
    Key("L_bv", _L, "length of the base-valve ports (4.38)", lo=0, lo_open=True),
    Key("D_v_bv", _L, "diameter of the base-valve shim resting on its seat (4.40)", lo=0, lo_open=True),
    Key("k_s_bv", "stiffness", "base-valve shim-stack stiffness (B.6)", lo=0, lo_open=True),
    Key("k_bv", "dimensionless", "laminar correction of the base valve's ports (4.38)", lo=0),
    Key("C1_bv", "dimensionless", "C1 of the base valve's loss (4.39)", lo=0),
    Key("C2_bv", "dimensionless", "C2 of the base valve's loss (4.39)", lo=0),
    # base valve: intake check valve
    Key("n_chk", "dimensionless", "number of intake (check-valve) ports in the base valve", integer=True, lo=1),
    Key("D_chk", _L, "diameter of one intake port", lo=0, lo_open=True),
    Key("D_seat_chk", _L, "seat diameter of the intake plate (its lift opens pi D_seat y)", lo=0, lo_open=True),
    Key("k_chk", "stiffness", "stiffness of the intake plate's spring", lo=0, lo_open=True),
    Key("dp_open_chk", _P, "opening pressure of the intake check valve", lo=0),
    Key("y_max_chk", _L, "lift stop of the intake plate", lo=0, lo_open=True),
)


def finish_twin_tube(v: dict, sources: dict, stacks: dict, label: str) -> None:
    """Rules between the keys of a twin-tube damper, and the values derived from others."""
    check_rod_and_bleed(v, label)
    check_compression_chamber(v, label)
    rod = math.pi * v["D_rod"] ** 2 / 4 * v["x_max"]
    if v["V_gas0"] >= v["V_res"]:
        raise DamperlabError(f"{label}: V_gas0 = {v['V_gas0']:g} m3 must be smaller than V_res = {v['V_res']:g} m3")
    if v["V_gas0"] <= 1.2 * rod or v["V_res"] - v["V_gas0"] <= 1.2 * rod:
        raise DamperlabError(f"{label}: the reservoir's gas and oil (V_gas0 and V_res - V_gas0) must each exceed the "
                             "rod volume at full stroke (A_rod*x_max) by 20 %, or the intake uncovers or the gas vanishes")
    derive_common(v, sources)


#: the twin-tube damper with its base valve
TWIN_TUBE_SCHEMA = Schema(GEOMETRY_KEYS + OIL_KEYS + TWIN_KEYS + BLEED_KEYS + PISTON_VALVE_KEYS + BLEED_LOSS_KEYS,
                          OPTIONAL_DEFAULTS, finish_twin_tube, DERIVED_SOURCES)


# ---------------------------------------------------------------- remote-reservoir

#: the remote reservoir's four adjusters (0 = firmest on each; 40 clicks, about three and a third turns at
#: 12 clicks a turn, as on common race dampers)
N_LSC = Adjuster("n_lsc", 0, 40, 0, "clicks", "low-speed compression needle, clicks out from closed")
N_HSC = Adjuster("n_hsc", 0, 40, 0, "clicks", "high-speed compression blow-off, clicks out from full stiff")
N_LSR = Adjuster("n_lsr", 0, 40, 0, "clicks", "low-speed rebound needle, clicks out from closed")
N_HSR = Adjuster("n_hsr", 0, 40, 0, "clicks", "high-speed rebound blow-off, clicks out from full stiff")
_ADJUSTERS = {a.key: a for a in (N_LSC, N_HSC, N_LSR, N_HSR)}


def _needle_keys(tag: str, what: str) -> tuple[Key, ...]:
    return (
        _ADJUSTERS[f"n_{tag}"].as_key(f"{what} needle: clicks out from closed (0 = firmest)"),
        Key(f"D_{tag}", _L, f"{what} needle bore diameter", lo=0, lo_open=True),
        Key(f"L_{tag}", _L, f"{what} needle bore length", lo=0, lo_open=True),
        Key(f"theta_{tag}", "angle", f"{what} needle included cone angle", lo=0, lo_open=True, hi=3.141592653589793,
            hi_open=True),
        Key(f"P_{tag}", _L, f"{what} needle thread pitch (12 clicks a turn)", lo=0, lo_open=True),
        Key(f"k_{tag}", _D, f"{what} needle laminar correction (4.35)", lo=0),
        Key(f"C1_{tag}", _D, f"{what} needle loss C1 (4.36)", lo=0),
        Key(f"C2_{tag}", _D, f"{what} needle loss C2 (4.36)", lo=0),
    )


def _blowoff_keys(tag: str, what: str) -> tuple[Key, ...]:
    return (
        _ADJUSTERS[f"n_{tag}"].as_key(f"{what} blow-off: clicks out from full stiff (0 = highest preload)"),
        Key(f"n_ports_{tag}", _D, f"{what} blow-off: number of ports", integer=True, lo=1),
        Key(f"D_ports_{tag}", _L, f"{what} blow-off: port diameter", lo=0, lo_open=True),
        Key(f"D_seat_{tag}", _L, f"{what} blow-off: seat diameter of the poppet", lo=0, lo_open=True),
        Key(f"k_spring_{tag}", "stiffness", f"{what} blow-off: spring rate", lo=0, lo_open=True),
        Key(f"F_0_{tag}", "force", f"{what} blow-off: spring preload at full stiff (0 clicks)", lo=0),
        Key(f"P_{tag}", _L, f"{what} blow-off: adjuster thread pitch (12 clicks a turn)", lo=0, lo_open=True),
        Key(f"y_max_{tag}", _L, f"{what} blow-off: lift stop", lo=0, lo_open=True),
    )


RESERVOIR_KEYS: tuple[Key, ...] = (
    Key("L_0", _L, "inner length of the main tube available to oil with the piston at full extension", lo=0, lo_open=True),
    Key("D_res", _L, "bore of the reservoir (its floating piston's diameter)", lo=0, lo_open=True),
    Key("V_res_oil0", "volume", "oil volume in the reservoir, hose and adjuster block at full extension", lo=0, lo_open=True),
    Key("L_gas0", _L, "gas-column height behind the reservoir's floating piston at full extension", lo=0, lo_open=True),
    Key("p_gas0", _P, "gas charge pressure at full extension, absolute", lo=0, lo_open=True),
    Key("m_fp", "mass", "mass of the reservoir's floating piston", lo=0, lo_open=True),
    Key("F_fp", "force", "Coulomb friction of the floating piston's seal", lo=0),
    Key("n_chk", _D, "refill check valve: number of ports", integer=True, lo=1),
    Key("D_chk", _L, "refill check valve: port diameter", lo=0, lo_open=True),
    Key("D_seat_chk", _L, "refill check valve: seat diameter of its plate", lo=0, lo_open=True),
    Key("k_chk", "stiffness", "refill check valve: plate spring rate", lo=0, lo_open=True),
    Key("dp_open_chk", _P, "refill check valve: opening pressure", lo=0),
    Key("y_max_chk", _L, "refill check valve: lift stop", lo=0, lo_open=True),
    Key("L_block", _L, "length of the adjuster block's passages (4.38)", lo=0, lo_open=True),
)

RESERVOIR_TYPE_KEYS = (GEOMETRY_KEYS + OIL_KEYS + PISTON_VALVE_KEYS + RESERVOIR_KEYS
        + _needle_keys("lsc", "low-speed compression (LSC)") + _blowoff_keys("hsc", "high-speed compression (HSC)")
        + _needle_keys("lsr", "low-speed rebound (LSR)") + _blowoff_keys("hsr", "high-speed rebound (HSR)"))


def finish_remote_reservoir(v: dict, sources: dict, stacks: dict, label: str) -> None:
    """Rules between the keys of a remote-reservoir damper, and the values derived from others."""
    check_rod_and_bleed(v, label)
    check_compression_chamber(v, label)
    rod = math.pi * v["D_rod"] ** 2 / 4 * v["x_max"]
    if math.pi * v["D_res"] ** 2 / 4 * v["L_gas0"] <= 1.2 * rod:
        raise DamperlabError(f"{label}: the reservoir's gas column (pi D_res^2/4 L_gas0) must exceed the rod volume at "
                             "full stroke (A_rod*x_max) by 20 %, or its floating piston bottoms out")
    derive_common(v, sources)


#: the mono-tube with a remote reservoir and its four adjusters
REMOTE_RESERVOIR_SCHEMA = Schema(RESERVOIR_TYPE_KEYS, OPTIONAL_DEFAULTS, finish_remote_reservoir, DERIVED_SOURCES,
                                 settings=tuple(_ADJUSTERS))


# ---------------------------------------------------------------- the registry

#: damper type -> its schema: the bundled types, and those registered at run time
SCHEMAS: dict[str, Schema] = {"monotube-emulsion": EMULSION_SCHEMA, "monotube-ifp": IFP_SCHEMA,
                              "twin-tube": TWIN_TUBE_SCHEMA, "remote-reservoir": REMOTE_RESERVOIR_SCHEMA}


def register_schema(type_name: str, schema: Schema) -> None:
    """Make *schema* the parameter schema of damper type *type_name* (done by :func:`damperlab.models.register`).

    Parameters
    ----------
    type_name : str
        The damper type, as a set's ``[meta] type`` names it.
    schema : Schema
        Its keys, defaults and finish hook.
    """
    SCHEMAS[type_name] = schema


def schema_for(type_name: str) -> Schema:
    """The schema of a damper type: a bundled one, or one registered at run time.

    Parameters
    ----------
    type_name : str
        The damper type (``"monotube-emulsion"``, ``"twin-tube"``, ...).
    """
    if type_name not in SCHEMAS:
        raise DamperlabError(f"damper type {type_name!r} is unknown; known types: {', '.join(sorted(SCHEMAS))}")
    return SCHEMAS[type_name]


def adjusters(params_or_type: object) -> dict[str, Adjuster]:
    """The adjusters of a set or a damper type, by key: each one's range, firm end, unit and label.

    The one description the CLI, sweeps, ``design``, the reports and the workbench read the ranges from
    (issue 23, item 7). The ranges are the type's (its schema's): every set of a type has the same clicks.

    Parameters
    ----------
    params_or_type : DamperParams or str
        A damper set (its ``type``) or a damper type's name (``"remote-reservoir"``).

    Returns
    -------
    dict of str to Adjuster
        Key -> :class:`~damperlab.params.schema.Adjuster`, in the order of the schema's ``settings``.
    """
    type_name = params_or_type if isinstance(params_or_type, str) else getattr(params_or_type, "type", None)
    if not isinstance(type_name, str):
        raise DamperlabError(f"adjusters: {params_or_type!r} is neither a damper set nor a damper type's name")
    return schema_for(type_name).adjusters


__all__ = ["EMULSION_SCHEMA", "IFP_SCHEMA", "TWIN_TUBE_SCHEMA", "REMOTE_RESERVOIR_SCHEMA", "IFP_KEYS", "TWIN_KEYS",
           "RESERVOIR_KEYS", "RESERVOIR_TYPE_KEYS", "SCHEMAS", "register_schema", "schema_for", "adjusters",
           "N_LSC", "N_HSC", "N_LSR", "N_HSR"]
