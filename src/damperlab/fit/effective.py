"""The effective parameters `damperlab identify` can fit to a sealed damper, chosen by key from the type's schema.

A damper bought in a box is known from outside only: its type, bore, rod, stroke and gas charge, and the
clicks written on the run files. Everything inside (ports, shim stacks, needles, gas volume, seals) is
replaced by *effective* values of the type's own keys, fitted to the runs (Chapter 5's estimation,
extended from the four loss coefficients of Section 5.2 to the valve geometry):

- per direction the effective port area (the port diameter at the type's number of ports), the stack
  stiffness k_s (B.6) and, for the bounded orifice-gap law, the stack preload dp_pre;
- the throttle area of the bleed or adjuster needle as a monotone function of its clicks, through the
  needle's thread pitch (Table 4.1: the needle lift is clicks/12 turns times the pitch, the area grows with
  it up to the bore's), only when the runs use at least two settings of it;
- the preload of a high-speed blow-off adjuster (its opening pressure);
- the Coulomb friction F_f of rod seal and piston, (4.1)/(4.2);
- the gas volume at full extension (the gas force against position, (4.20)).

The rules go by key name, not by damper type: a type that has the key gets the parameter. What the runs
cannot separate is held at its prior and said so (:data:`HELD`): the discharge coefficient of the ports
(only Cd a_v enters the turbulent drop, so it is the port area that is fitted), the curtain's discharge
coefficient (Cd_gap pi D_v a_v / k_s enters the gap flow, so k_s carries it), the thesis' loss constants
k, C1, C2 where the orifice-gap law is not used (their lift term trades with k_s), and the oil's viscosity
against temperature unless the runs' temperatures vary (then each run is modelled at its own temperature,
:func:`damperlab.physics.temperature.params_at`, and the law's slope, nu_2 with nu_1 held, is fitted; see
:func:`temperature_note`).
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any


@dataclasses.dataclass(frozen=True)
class Effective:
    """One effective parameter: a key of the type, what it stands for, its bounds around the prior.

    Parameters
    ----------
    key : str
        The parameter key of the type.
    group : str
        The group it belongs to (for reports).
    what : str
        What it stands for.
    lo_factor : float
        Lower bound as a factor of the prior (dimensionless).
    hi_factor : float
        Upper bound as a factor of the prior (dimensionless).
    absolute : (float, float), optional
        Absolute bounds (lo, hi) in SI instead, for keys whose prior may be 0.
    typical : float
        The optimiser's scale where the prior is 0 (SI unit of the key).
    setting : str, optional
        The adjuster key the runs must vary for this parameter to be fitted.
    law : str, optional
        Only under this ``loss_model``.
    temperature : bool
        A candidate only where the training runs' temperatures vary (:data:`TEMPERATURE_SPREAD_K`): the
        viscosity-temperature law's second point.
    shape : bool
        The valve's change with speed (stack stiffness, preload, blow-off): a candidate only where the training
        runs cover :data:`MIN_SPEEDS` or more peak speeds; at one speed it trades with the port area.
    """
    key: str
    group: str
    what: str
    lo_factor: float = 0.3           #: lower bound = prior * lo_factor (relative bounds)
    hi_factor: float = 3.0
    absolute: tuple[float, float] | None = None   #: (lo, hi) in SI instead (for keys whose prior may be 0)
    typical: float = 1.0             #: the optimiser's scale where the prior is 0
    setting: str | None = None       #: the adjuster key the runs must vary for this parameter to be fitted
    law: str | None = None           #: only under this loss_model
    temperature: bool = False        #: only where the training runs' temperatures vary (TEMPERATURE_SPREAD_K)
    shape: bool = False              #: the valve's change with speed: only from runs at MIN_SPEEDS or more speeds


#: the candidates, in the order they are reported
CANDIDATES: tuple[Effective, ...] = (
    Effective("D_wp", "compression valve", "port diameter: effective port area n_v_c pi D_wp^2/4 (4.41)", 0.5, 2.0),
    Effective("D_wp_r", "rebound valve", "port diameter: effective port area n_v_r pi D_wp_r^2/4 (4.41)", 0.5, 2.0),
    Effective("k_s_c", "compression valve", "shim-stack stiffness k_s,c (B.6)", 0.2, 5.0, shape=True),
    Effective("k_s_r", "rebound valve", "shim-stack stiffness k_s,r (B.6)", 0.2, 5.0, shape=True),
    Effective("dp_pre_c", "compression valve", "stack preload as a cracking pressure (orifice-gap law)",
              absolute=(0.0, 10e6), typical=1e6, law="orifice-gap", shape=True),
    Effective("dp_pre_r", "rebound valve", "stack preload as a cracking pressure (orifice-gap law)",
              absolute=(0.0, 10e6), typical=1e6, law="orifice-gap", shape=True),
    Effective("D_bv", "base valve", "base-valve port diameter: its effective port area", 0.5, 2.0),
    Effective("k_s_bv", "base valve", "base-valve stack stiffness", 0.2, 5.0, shape=True),
    Effective("P", "bleed", "needle thread pitch: the bleed's throttle area per click (monotone in n_c, Table 4.1)",
              0.3, 3.0, setting="n_c"),
    Effective("P_lsc", "LSC adjuster", "needle thread pitch: the LSC throttle area per click (monotone in n_lsc)",
              0.3, 3.0, setting="n_lsc"),
    Effective("P_lsr", "LSR adjuster", "needle thread pitch: the LSR throttle area per click (monotone in n_lsr)",
              0.3, 3.0, setting="n_lsr"),
    Effective("F_0_hsc", "HSC adjuster", "blow-off spring preload at full stiff: its opening pressure", 0.2, 5.0,
              shape=True),
    Effective("F_0_hsr", "HSR adjuster", "blow-off spring preload at full stiff: its opening pressure", 0.2, 5.0,
              shape=True),
    Effective("F_f", "friction", "Coulomb friction of rod seal and piston, sign(v) F_f (4.1)/(4.2)",
              absolute=(0.0, 1000.0), typical=50.0),
    Effective("L_gas0", "gas", "gas-column height at full extension: the gas volume, from the gas force against "
                               "position (4.20)", 0.3, 3.0),
    Effective("V_gas0", "gas", "gas volume at full extension, from the gas force against position (4.20)", 0.3, 3.0),
    Effective("nu_2", "oil", "viscosity-temperature coefficient: the kinematic viscosity at T_2_C with nu_1 at T_1_C "
                             "held, i.e. the slope B of Walther's law (ASTM D341)", 0.5, 2.0, temperature=True),
)

#: the training runs' (median) temperatures must span at least this much for the viscosity's temperature
#: coefficient to be fitted: 10 K changes a 5W oil's viscosity by about 30 % near 30 degC (Walther), which moves
#: the bounded valves' laminar terms, and so the force, by a few tenths of a per cent of its range
TEMPERATURE_SPREAD_K = 10.0
#: the keys of the viscosity-temperature law a set must hold for the coefficient to be fitted
THERMAL_LAW_KEYS = ("T_ref_C", "nu_1", "T_1_C", "nu_2", "T_2_C", "alpha_l")

#: keys held at their prior whatever the runs, with the reason (reported with the prior's value)
HELD: dict[str, str] = {
    "Cd_orifice": "not separable from the port area (the turbulent port drop holds Cd a_v only): held at Merritt's "
                  "0.61, so the fitted port area is the effective one",
    "Cd_gap": "not separable from the stack stiffness (the gap flow holds Cd_gap pi D_v a_v / k_s): held, so k_s is "
              "the effective one",
    "delta_orifice": "laminar orifice constant: the runs' Reynolds numbers do not separate it from the port area",
    "w_land": "seat land width: enters with the gap's laminar film only, below the runs' resolution",
    "D_v_c": "shim diameter: trades with k_s,c in the lift-controlled flow", "D_v_r": "shim diameter: trades with k_s,r",
    "k_v_c": "thesis loss constant (5.3): its lift term trades with k_s,c; use the orifice-gap law to identify a valve",
    "C1_v_c": "thesis loss constant (5.3): trades with the port area", "C2_v_c": "thesis loss constant (5.3): trades with k_s,c",
    "k_v_r": "thesis loss constant (5.4): trades with the port area", "C1_v_r": "thesis loss constant (5.4): trades "
             "with the port area", "C2_v_r": "thesis loss constant (5.4): trades with k_s,r",
    "D_b": "bleed bore: only the largest needle openings reach its area; the pitch carries the area per click",
    "theta": "needle cone angle: trades with the pitch (both set the area per click)",
    "mu": "viscosity at the reference temperature: trades with the laminar terms and the port area",
    "nu_1": "viscosity-temperature law (Walther): its level at T_1_C trades with the port areas and laminar terms",
    "nu_2": "viscosity-temperature law (Walther): fitted only where the training runs' temperatures vary",
    "f_v": "gas fraction of the emulsion: trades with the gas volume at the runs' speeds",
    "kappa": "polytropic coefficient of the gas: held at nitrogen's 1.4 (4.20)",
}

#: fewest distinct peak speeds among the training runs for the valves' change with speed (``Effective.shape``):
#: a digressive curve from one speed is a point
MIN_SPEEDS = 2
#: keys the user is expected to know and give with --set: the outside of the damper
OUTSIDE_KEYS = ("D_c", "D_rod", "x_max", "p_gas0")


def loss_law(params: Any) -> str:
    """The set's ``loss_model`` (default "thesis-correlations").

    Parameters
    ----------
    params : DamperParams
        The damper set.
    """
    return str(getattr(params, "loss_model", "thesis-correlations") or "thesis-correlations")


def _prior_value(params: Any, key: str, derived: Mapping[str, float]) -> float | None:
    v = getattr(params, key, None)
    if v is None:
        v = derived.get(key)
    return None if v is None else float(v)


@dataclasses.dataclass(frozen=True)
class Candidate:
    """A candidate bound to one prior: its value and bounds in SI.

    Parameters
    ----------
    spec : Effective
        The effective parameter.
    prior : float
        Its prior value (SI unit of the key).
    lo : float
        Lower bound (SI unit of the key).
    hi : float
        Upper bound (SI unit of the key).
    """
    spec: Effective
    prior: float
    lo: float
    hi: float

    @property
    def key(self) -> str:
        return self.spec.key

    @property
    def scale(self) -> float:
        return self.prior if self.prior > 0 else self.spec.typical


def has_thermal_law(params: Any) -> bool:
    """Whether *params* holds the viscosity-temperature law (Walther's two points, T_ref_C, alpha_l).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    """
    keys = set(params.schema.by_name)
    return all(k in keys and getattr(params, k, None) is not None for k in THERMAL_LAW_KEYS)


def candidates(params: Any, varied: Mapping[str, int], known: Sequence[str] = (),
               derived: Mapping[str, float] | None = None, temperature_spread_K: float | None = None,
               n_speeds: int | None = None) -> tuple[list[Candidate], dict[str, str]]:
    """(the free candidates of *params*' type, {key: why it is held}) for runs that vary the settings *varied*.

    *varied* maps each adjuster key to the number of distinct values the training runs use; *known*
    are the keys the user gave (``--set``): those are never fitted. The viscosity's temperature coefficient is
    a candidate only when the training runs' temperatures span at least :data:`TEMPERATURE_SPREAD_K`.

    Parameters
    ----------
    params : DamperParams
        The prior damper set.
    varied : mapping of str to int
        Adjuster key -> the number of distinct values the training runs use.
    known : sequence of str
        Keys the user gave (``--set``); those are never fitted.
    derived : mapping of str to float, optional
        The model's derived values of *params* (SI).
    temperature_spread_K : float, optional
        The span of the training runs' temperatures [K] (None: no temperature recorded).
    n_speeds : int, optional
        The number of distinct peak speeds of the training runs (None: enough); below :data:`MIN_SPEEDS` the
        valves' change with speed is held.
    """
    keys = set(params.schema.by_name)
    derived = derived or {}
    free: list[Candidate] = []
    held: dict[str, str] = {}
    for spec in CANDIDATES:
        if spec.key not in keys:
            continue
        if spec.key in known:
            held[spec.key] = "given with --set"
            continue
        if spec.law is not None and loss_law(params) != spec.law:
            continue
        if spec.temperature:
            if not has_thermal_law(params):
                continue
            if temperature_spread_K is None or temperature_spread_K < TEMPERATURE_SPREAD_K:
                held[spec.key] = temperature_note(temperature_spread_K)
                continue
        if spec.shape and n_speeds is not None and n_speeds < MIN_SPEEDS:
            held[spec.key] = (f"the training runs cover {n_speeds} peak speed(s): the valve's change with speed "
                              f"needs {MIN_SPEEDS} or more; held at the prior")
            continue
        if spec.setting is not None and varied.get(spec.setting, 0) < 2:
            held[spec.key] = (f"the training runs use {varied.get(spec.setting, 0)} value(s) of {spec.setting}; "
                              "the area per click needs at least 2 settings")
            continue
        prior = _prior_value(params, spec.key, derived)
        if prior is None or not math.isfinite(prior):
            continue
        if spec.absolute is not None:
            lo, hi = spec.absolute
        else:
            if prior <= 0:
                continue
            lo, hi = prior * spec.lo_factor, prior * spec.hi_factor
        free.append(Candidate(spec, prior, lo, hi))
    fitted = {c.key for c in free}
    for key, why in HELD.items():
        if key in keys and key not in known and key not in fitted:
            if key == "nu_1" and "nu_2" in fitted:
                why = ("viscosity at T_1_C: the level of Walther's law, which trades with the port areas and the "
                       "laminar terms; its slope (nu_2) is fitted to the runs' temperatures")
            held.setdefault(key, why)
    return free, held


def temperature_note(spread_K: float | None) -> str:
    """Why the viscosity's temperature coefficient is not fitted, given the training runs' temperature spread [K].

    Parameters
    ----------
    spread_K : float or None
        The span of the training runs' temperatures [K] (None: the runs record no temperature).
    """
    if spread_K is None:
        return ("the runs record no temperature: the viscosity-temperature law (nu_1, nu_2) is held at the prior's "
                "and the model runs at the set's viscosity mu")
    return (f"the training runs' temperatures span {spread_K:.1f} K, less than the {TEMPERATURE_SPREAD_K:g} K that "
            "constrain it: the viscosity-temperature law (nu_1, nu_2) is held at the prior's and the model runs at "
            "the set's viscosity mu")


Guess = Callable[[Mapping[str, float]], Mapping[str, float]]

__all__ = ["Effective", "Candidate", "CANDIDATES", "HELD", "OUTSIDE_KEYS", "MIN_SPEEDS", "candidates", "temperature_note",
           "loss_law", "has_thermal_law", "TEMPERATURE_SPREAD_K", "THERMAL_LAW_KEYS"]
