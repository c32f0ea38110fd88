"""A damper type's template set scaled to the outside dimensions a user gives: bore, rod and stroke (issue 27).

``damperlab identify`` starts from a type's bundled set (the *template*, :func:`damperlab.fit.identify_prior.prior_set`)
and knows of the damper on the dyno only its outside: bore D_c, rod D_rod, stroke x_max. A template of a 46 mm
damper cannot hold a 25 mm one (its 30 mm compression shim is wider than the bore), so the template's inside is
scaled first, by *geometric similarity* with three scale factors:

- s = D_c / D_c,template for everything of the piston, its valves and the adjusters (diameters, lifts, land widths,
  piston height, passage lengths, needle pitches, the reservoir's bore);
- s_r = D_rod / D_rod,template for what sits in or on the rod (the rebound needle's bore and passage, the rod
  seal's friction);
- s_x = x_max / x_max,template for the axial lengths that follow the stroke (the tube, the length eye to eye).

A geometrically similar valve keeps its pressures at the same rod speed: the flow A_p v grows as s^2, the port
areas (4.41) as s^2, the curtain pi D_v y as s * s (the lift y = dp A_v / k_s, with A_v ~ s^2 and k_s ~ s); so
port and shim diameters scale as s, stack and spring stiffnesses (B.6) as s (a plate's force per deflection
E t^3 / r^2 with t and r ~ s), blow-off preloads (an opening pressure on a seat) as s^2, and pressures (the
stack preload dp_pre, the refill opening pressure, the gas charge) not at all. The gas volume follows the rod's
displaced volume A_rod x_max (4.20): V_gas0 and the oil beside it scale as s_r^2 s_x, a gas-column height L_gas0
as s_r^2 s_x / s^2 (its bore is the tube's, or the reservoir's, ~ s); the top-out volume V_r_dead as s^3; the
masses as s^2 s_x. Dimensionless constants, the oil and the gas are kept.

Every scaled key is listed with its rule (:data:`RULES`) and the factor; the identification then fits what the
runs can fix and holds the rest at these scaled values, reported as such.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from ..errors import DamperlabError
from ..params.values import coerce_value

#: key -> (exponent of s, of s_r, of s_x, the rule in words); s = D_c ratio, s_r = D_rod ratio, s_x = x_max ratio
RULES: dict[str, tuple[float, float, float, str]] = {}


def _rule(keys: str, a: float, b: float, c: float, why: str) -> None:
    for key in keys.split():
        RULES[key] = (a, b, c, why)


_rule("D_wp D_wp_r D_bv D_b D_ports_hsc D_ports_hsr D_chk D_lsc", 1, 0, 0, "port diameter ~ s (port area ~ s^2, (4.41))")
_rule("D_v_c D_v_r D_v_bv D_seat_chk D_seat_hsc D_seat_hsr", 1, 0, 0, "shim or seat diameter ~ s")
_rule("w_land y_max_c y_max_r y_max_chk y_max_hsc y_max_hsr", 1, 0, 0, "land width or lift stop ~ s")
_rule("L_wp L_b L_bv L_block L_lsc L_fp", 1, 0, 0, "piston, valve-body or passage length ~ s")
_rule("P P_lsc P_lsr P_hsc P_hsr", 1, 0, 0, "adjuster thread pitch ~ s (the needle's lift per click)")
_rule("D_res", 1, 0, 0, "reservoir bore ~ s")
_rule("D_lsr L_lsr", 0, 1, 0, "rebound needle's bore or passage in the rod ~ s_r")
_rule("k_s_c k_s_r k_s_bv k_chk k_spring_hsc k_spring_hsr", 1, 0, 0,
      "stack or spring stiffness ~ s (E t^3 / r^2, (B.6)): the same lift pressure on a similar valve")
_rule("F_0_hsc F_0_hsr", 2, 0, 0, "blow-off preload ~ s^2 (its opening pressure on a seat ~ s^2)")
_rule("F_f F_s", 0, 1, 0, "rod-seal friction ~ s_r (the seal's circumference)")
_rule("F_fp", 1, 0, 0, "floating-piston O-ring friction ~ s (its circumference)")
_rule("V_gas0 V_res V_res_oil0", 0, 2, 1, "gas or reservoir volume ~ s_r^2 s_x (the rod's displaced volume, (4.20))")
_rule("L_gas0", -2, 2, 1, "gas-column height ~ s_r^2 s_x / s^2 (the rod's displaced volume over the column's bore)")
_rule("V_r_dead", 3, 0, 0, "top-out volume ~ s^3")
_rule("L_0", 0, 0, 1, "tube length ~ s_x")
_rule("m_wp m_t m_fp C_th", 2, 0, 1, "mass or heat capacity ~ s^2 s_x")
_rule("A_th", 1, 0, 1, "outer body area ~ s s_x")
#: the outside dimensions that set the scales
SCALE_KEYS = ("D_c", "D_rod", "x_max")


@dataclasses.dataclass(frozen=True)
class Scaled:
    """One key of the template scaled to the given outside.

    Parameters
    ----------
    key : str
        The parameter key.
    template : float
        Its value in the template (SI).
    value : float
        The scaled value (SI).
    factor : float
        value / template (dimensionless).
    rule : str
        The similarity rule.
    """
    key: str
    template: float
    value: float
    factor: float
    rule: str


def _outside(params: Any, known: Mapping[str, Any]) -> dict[str, float]:
    keys = params.schema.by_name
    out = {}
    for key in SCALE_KEYS:
        if key in known and key in keys:
            out[key] = coerce_value(keys[key], known[key], f"--set {key}")
            if not (math.isfinite(out[key]) and out[key] > 0):
                raise DamperlabError(f"--set {key}={known[key]}: the outside dimension must be a length > 0")
    return out


def scale_factors(params: Any, known: Mapping[str, Any]) -> dict[str, float]:
    """The scale factors s (bore), s_r (rod), s_x (stroke) of *known* against the template *params* (1 where not given).

    Parameters
    ----------
    params : DamperParams
        The template set.
    known : mapping
        The given values (``--set``: numbers in SI or strings with units).
    """
    given = _outside(params, known)
    return {name: given[key] / float(getattr(params, key)) if key in given else 1.0
            for name, key in (("s", "D_c"), ("s_r", "D_rod"), ("s_x", "x_max"))}


def scale_template(params: Any, known: Mapping[str, Any]) -> tuple[Any, list[Scaled]]:
    """(*params* with its inside scaled to the bore, rod and stroke of *known*, the keys scaled); see the module.

    The outside keys given in *known* are set too (in SI, one validation of the whole); every other key of
    *known* is left to the caller (it replaces the scaled value, and is not listed as scaled). Nothing changes when
    the given outside is the template's.

    Parameters
    ----------
    params : DamperParams
        The template set.
    known : mapping
        The given values (``--set``: numbers in SI or strings with units).

    Returns
    -------
    (DamperParams, list of Scaled)
        The scaled set and what was scaled (template value, scaled value, factor, rule).
    """
    f = scale_factors(params, known)
    s, s_r, s_x = f["s"], f["s_r"], f["s_x"]
    if s == s_r == s_x == 1.0:
        return params, []
    given = _outside(params, known)
    keys = params.schema.by_name
    scaled: list[Scaled] = []
    changes: dict[str, float] = dict(given)
    for key, (a, b, c, why) in RULES.items():
        if key not in keys:
            continue
        v = getattr(params, key, None)
        if v is None or not isinstance(v, (int, float)) or v == 0:
            continue
        factor = s ** a * s_r ** b * s_x ** c
        if factor == 1.0:
            continue
        changes[key] = float(v) * factor      # a key given too is scaled here (one valid set) and then replaced
        if key not in known:
            scaled.append(Scaled(key, float(v), changes[key], factor, why))
    if "L_ext" in keys and "L_ext" not in known and getattr(params, "L_ext", None) is not None:
        # eye to eye: the stroke, the tube and the piston follow their rules, the eyes and the top-out stay
        grow = sum(changes.get(k, float(getattr(params, k))) - float(getattr(params, k))
                   for k in ("x_max", "L_0", "L_wp") if k in keys and getattr(params, k, None) is not None)
        if grow:
            value = float(params.L_ext) + grow
            changes["L_ext"] = value
            scaled.append(Scaled("L_ext", float(params.L_ext), value, value / float(params.L_ext),
                                 "length eye to eye: the stroke, tube and piston changes added, the eyes kept"))
    out = params.replace(**changes)
    note = (f"scaled from the template {params.name} to D_c, D_rod, x_max given (s = {s:.4g}, s_r = {s_r:.4g}, "
            f"s_x = {s_x:.4g}): ")
    sources = dict(out.sources)
    for item in scaled:
        sources[item.key] = note + item.rule
    return dataclasses.replace(out, sources=sources), scaled


__all__ = ["RULES", "SCALE_KEYS", "Scaled", "scale_factors", "scale_template"]
