"""The damper parameter schema: every key, its dimension and its rules.

Keys are the thesis' symbols (List of symbols, Table E.3, Sections 4.1-4.6),
written with underscores (``k_s_c`` is k_{s,c}). Values are held in SI units,
angles in radians. The loader in :mod:`damperlab.params.loader` reads a TOML
file against this schema; it never imports the physics.
"""
from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from ..conventions import LossModel
from ..errors import DamperlabError


@dataclass(frozen=True)
class Key:
    name: str
    dimension: str
    description: str
    required: bool = True
    integer: bool = False
    lo: float | None = None          # lower bound (inclusive unless lo_open)
    hi: float | None = None          # upper bound (inclusive unless hi_open)
    lo_open: bool = False
    hi_open: bool = False
    #: a typed option: the value is one of these names (held as its index; ``params.<key>`` gives the name)
    choices: tuple[str, ...] = ()
    #: an external adjuster (clicks): its range, firm end, unit and label; ``lo``/``hi`` are its ends
    adjuster: Adjuster | None = None


@dataclass(frozen=True)
class Adjuster:
    """One external adjuster of a damper type: the one description of its range that every front end reads.

    The loader refuses a setting outside [min, max] (:func:`damperlab.params.values.check_key`), ``--vary``
    of a sweep and of ``design`` take their bounds from it, and ``damperlab params show --json`` lists it
    under ``"adjusters"``. The range is the type's (its schema's), the same for every set of that type.

    Parameters
    ----------
    key : str
        The parameter key that holds the setting (``"n_c"``).
    min : int
        The lowest setting [clicks].
    max : int
        The highest setting [clicks].
    firm : int
        The end that gives the firm damping: ``min`` or ``max`` (``n_c = 0``, the closed bleed).
    unit : str
        The unit of a setting (``"clicks"``).
    label : str
        What the adjuster is, in words (``"bleed needle, clicks from closed"``).
    """
    key: str
    min: int
    max: int
    firm: int
    unit: str
    label: str

    def __post_init__(self) -> None:
        if not (isinstance(self.min, int) and isinstance(self.max, int) and self.min < self.max):
            raise ValueError(f"adjuster {self.key}: min = {self.min!r} and max = {self.max!r} must be whole "
                             "numbers with min < max")
        if self.firm not in (self.min, self.max):
            raise ValueError(f"adjuster {self.key}: firm = {self.firm!r} must be one of its ends, "
                             f"{self.min} or {self.max}")
        if not (self.unit and self.label):
            raise ValueError(f"adjuster {self.key}: give its unit and its label")

    @property
    def soft(self) -> int:
        """The end that gives the soft damping (the other end from :attr:`firm`)."""
        return self.max if self.firm == self.min else self.min

    @property
    def range_text(self) -> str:
        """``"0..43 clicks (0 = firm)"``: the range as messages and help texts write it."""
        return f"{self.min}..{self.max} {self.unit} ({self.firm} = firm)"

    def as_dict(self) -> dict[str, int | str]:
        """``{"min", "max", "firm", "unit", "label"}``: the entry of ``params show --json``'s ``"adjusters"``."""
        return {"min": self.min, "max": self.max, "firm": self.firm, "unit": self.unit, "label": self.label}

    def as_key(self, description: str) -> Key:
        """The parameter key that holds this adjuster's setting: a whole number from min to max.

        Parameters
        ----------
        description : str
            The key's description (how ``params show`` and messages describe it).
        """
        return Key(self.key, "dimensionless", description, integer=True, lo=self.min, hi=self.max, adjuster=self)

    @classmethod
    def of_key(cls, key: Key) -> Adjuster:
        """The adjuster a key describes: its own, or one made from its bounds (a type registered at run time
        whose settings key has none: the lower bound is the firm end, the unit clicks).

        Parameters
        ----------
        key : Key
            A settings key of a schema.
        """
        if key.adjuster is not None:
            return key.adjuster
        if key.lo is None or key.hi is None:
            raise ValueError(f"settings key {key.name}: an adjuster needs both bounds (lo and hi)")
        return cls(key.name, int(key.lo), int(key.hi), int(key.lo), "clicks", key.description)


_L, _P = "length", "pressure"

#: the bleed needle of the thesis' damper (Section 4.5, Table 4.1): 0 (closed, firm) to 43 clicks (fully open)
N_C = Adjuster("n_c", 0, 43, 0, "clicks", "bleed needle, clicks from closed")

# ---- key groups the damper types compose their schemas from
GEOMETRY_KEYS: tuple[Key, ...] = (
    Key("D_c", _L, "inner diameter of the (inner) tube: the piston bore", lo=0, lo_open=True),
    Key("D_rod", _L, "piston-rod diameter", lo=0, lo_open=True),
    Key("m_wp", "mass", "mass of piston rod and piston assembly (4.1)", lo=0),
    Key("m_t", "mass", "mass of the tube body (4.2), (4.5)", lo=0),
    Key("x_max", _L, "maximum stroke (Section 4.1)", lo=0, lo_open=True),
    Key("L_ext", _L, "eye-to-eye length fully extended (Section 4.1)", required=False, lo=0, lo_open=True),
    Key("V_r_dead", "volume", "rebound-chamber volume at full extension, x = 0 (V_r = A_r x + V_r_dead)", lo=0, lo_open=True),
    Key("L_wp", _L, "piston height = length of the valve orifices (4.38)", lo=0, lo_open=True),
)
OIL_KEYS: tuple[Key, ...] = (
    Key("rho_l0", "density", "oil density at p_0 (A.5)", lo=0, lo_open=True),
    Key("beta_l", _P, "isothermal bulk modulus of the oil (A.3)", lo=0, lo_open=True),
    Key("mu", "viscosity", "dynamic viscosity of the oil (4.30)", lo=0, lo_open=True),
    Key("kappa", "dimensionless", "polytropic coefficient of nitrogen (4.20)", lo=1.0, hi=1.67),
    Key("p_0", _P, "ambient pressure", lo=0, lo_open=True),
    Key("g", "acceleration", "gravitational acceleration", lo=0),
    Key("p_min", _P, "cavitation limit: the lowest absolute chamber pressure the model lets a chamber reach", required=False, lo=0, lo_open=True),
    Key("p_max", _P, "validity limit: a run whose chamber pressure exceeds it is reported (tube, seals and the fitted losses are not rated beyond)", required=False, lo=0, lo_open=True),
    Key("F_f", "force", "Coulomb friction of rod seal and piston, sign(v)*F_f in (4.1)/(4.2); 0 = thesis model", required=False, lo=0),
    Key("F_s", "force", "static (breakaway) friction of the Stribeck curve; defaults to F_f (no Stribeck peak)", required=False, lo=0),
    Key("v_s", "velocity", "Stribeck velocity: the friction falls from F_s to F_f over |v| ~ v_s", required=False, lo=0, lo_open=True),
    Key("c_f", "damping", "viscous friction coefficient of seal and band, F = c_f v", required=False, lo=0),
)
#: temperature (issue 11, physics.temperature and solve.thermal); the set's mu, rho_l0 and p_gas0 hold at T_ref_C
THERMAL_KEYS: tuple[Key, ...] = (
    Key("T_ref_C", "celsius", "temperature at which the set's mu, rho_l0 and p_gas0 hold", required=False, lo=-60, hi=200),
    Key("nu_1", "kinematic viscosity", "oil kinematic viscosity at T_1_C (Walther / ASTM D341)", required=False, lo=0, lo_open=True),
    Key("T_1_C", "celsius", "temperature of nu_1 (40 degC on data sheets)", required=False, lo=-60, hi=200),
    Key("nu_2", "kinematic viscosity", "oil kinematic viscosity at T_2_C (Walther / ASTM D341)", required=False, lo=0, lo_open=True),
    Key("T_2_C", "celsius", "temperature of nu_2 (100 degC on data sheets)", required=False, lo=-60, hi=200),
    Key("alpha_l", "expansivity", "isobaric expansivity of the oil (A.2)", required=False, lo=0),
    Key("h_th", "heat transfer", "heat-transfer coefficient from the body to ambient", required=False, lo=0),
    Key("A_th", "area", "outer area of the body that sheds heat", required=False, lo=0, lo_open=True),
    Key("C_th", "heat capacity", "heat capacity of body, oil and gas (lumped)", required=False, lo=0, lo_open=True),
    Key("T_amb_C", "celsius", "ambient temperature", required=False, lo=-60, hi=200),
)
ORIFICE_GAP_KEYS: tuple[Key, ...] = (
    Key("loss_model", "choice", "piston-valve loss law: thesis-correlations ((4.37)-(4.41) with (5.3)-(5.4)) or "
        "orifice-gap (Reynolds-dependent port orifice + radial gap under the shim, Merritt 1967)", required=False,
        choices=tuple(m.value for m in LossModel)),
    Key("Cd_orifice", "dimensionless", "orifice-gap: turbulent discharge coefficient of the ports (Merritt: 0.61)", required=False, lo=0, lo_open=True, hi=1),
    Key("delta_orifice", "dimensionless", "orifice-gap: laminar orifice constant, Cd = delta sqrt(Re) (Merritt: 0.2)", required=False, lo=0, lo_open=True),
    Key("Cd_gap", "dimensionless", "orifice-gap: discharge coefficient of the curtain under the lifted shim", required=False, lo=0, lo_open=True, hi=1),
    Key("w_land", _L, "orifice-gap: radial width of the seat land the gap flow crosses", required=False, lo=0, lo_open=True),
    Key("dp_pre_c", _P, "orifice-gap: compression stack preload as a cracking pressure (dished seat, preload shim)", required=False, lo=0),
    Key("dp_pre_r", _P, "orifice-gap: rebound stack preload as a cracking pressure", required=False, lo=0),
    Key("y_max_c", _L, "orifice-gap: compression shim lift stop", required=False, lo=0, lo_open=True),
    Key("y_max_r", _L, "orifice-gap: rebound shim lift stop", required=False, lo=0, lo_open=True),
)
EMULSION_KEYS: tuple[Key, ...] = (
    Key("L_0", _L, "inner length of the tube available to oil and gas with the piston at full extension", lo=0, lo_open=True),
    Key("rho_gas0", "density", "nitrogen density at p_0 (A.8)", lo=0, lo_open=True),
    Key("p_gas0", _P, "gas charge pressure at full extension, absolute (4.20)", lo=0, lo_open=True),
    Key("L_gas0", _L, "gas-chamber height at full extension (4.20)", lo=0, lo_open=True),
    Key("f_v", "dimensionless", "volume fraction of nitrogen in the oil at p_0 (A.13)", lo=0, hi=0.2, hi_open=True),
    Key("f_m", "dimensionless", "mass fraction of nitrogen in the oil; from f_v by (A.13) at p_0 when not given", required=False, lo=0, hi=1, hi_open=True),
)
BLEED_KEYS: tuple[Key, ...] = (
    Key("D_b", _L, "hydraulic diameter of the bleed orifice (4.34)-(4.36)", lo=0, lo_open=True),
    Key("L_b", _L, "length of the bleed orifice (4.35)", lo=0, lo_open=True),
    Key("theta", "angle", "included cone angle of the bleed needle (Table 4.1)", lo=0, lo_open=True, hi=3.141592653589793, hi_open=True),
    Key("P", _L, "thread pitch of the bleed needle; one turn is 12 clicks", lo=0, lo_open=True),
    N_C.as_key("bleed-needle setting in clicks from closed (0) to fully open (43)"),
)
PISTON_VALVE_KEYS: tuple[Key, ...] = (
    Key("D_wp", _L, "hydraulic diameter of one piston orifice for valve flow (4.38), (4.41)", lo=0, lo_open=True),
    Key("D_wp_r", _L, "hydraulic diameter of one rebound orifice; (4.41) uses D_wp for both, which is the default", required=False, lo=0, lo_open=True),
    Key("D_v_c", _L, "diameter of the compression shim resting on the piston (4.40)", lo=0, lo_open=True),
    Key("D_v_r", _L, "diameter of the rebound shim resting on the piston (4.40)", lo=0, lo_open=True),
    Key("k_s_c", "stiffness", "compression shim-stack stiffness (B.6); computed from a stack when one is given", lo=0, lo_open=True),
    Key("k_s_r", "stiffness", "rebound shim-stack stiffness (B.6); computed from a stack when one is given", lo=0, lo_open=True),
    Key("n_v_c", "dimensionless", "number of compression orifices (4.41)", integer=True, lo=1),
    Key("n_v_r", "dimensionless", "number of rebound orifices (4.41)", integer=True, lo=1),
    *(Key(f"{s}_v_{d}", "dimensionless", f"{s} of the valve {'compression' if d == 'c' else 'rebound'} loss correlation ({eq})", lo=0)
      for d, eq in (("c", "5.3"), ("r", "5.4")) for s in ("k", "C1", "C2")),
)
BLEED_LOSS_KEYS: tuple[Key, ...] = tuple(
    Key(f"{s}_b_{d}", "dimensionless", f"{s} of the bleed {'compression' if d == 'c' else 'rebound'} loss correlation ({eq})", lo=0)
    for d, eq in (("c", "5.5"), ("r", "5.6")) for s in ("k", "C1", "C2"))

_ORDER = ("D_c", "D_rod", "D_wp", "D_wp_r", "D_b", "L_0", "L_wp", "L_b", "m_wp", "m_t", "x_max", "L_ext", "V_r_dead",
          "rho_l0", "beta_l", "mu", "rho_gas0", "kappa", "p_gas0", "L_gas0", "f_v", "f_m", "p_0", "g", "p_min", "p_max",
          "theta", "P", "n_c", "D_v_c", "D_v_r", "k_s_c", "k_s_r", "n_v_c", "n_v_r")
_ALL = {k.name: k for k in GEOMETRY_KEYS + OIL_KEYS + EMULSION_KEYS + BLEED_KEYS + PISTON_VALVE_KEYS + BLEED_LOSS_KEYS}
#: the keys of the thesis' emulsion mono-tube (Table E.3, Sections 4.1-4.6), in the order `params show` prints them
DAMPER_KEYS: tuple[Key, ...] = (tuple(_ALL[n] for n in _ORDER)
                                + tuple(k for k in PISTON_VALVE_KEYS + BLEED_LOSS_KEYS if k.name not in _ORDER)
                                + tuple(k for k in OIL_KEYS if k.name in ("F_f", "F_s", "v_s", "c_f"))
                                + ORIFICE_GAP_KEYS + THERMAL_KEYS)

KEYS_BY_NAME = {k.name: k for k in DAMPER_KEYS}

# Defaults for optional keys (None = derived by the physics or absent).
OPTIONAL_DEFAULTS: dict[str, float | None] = {"f_m": None, "D_wp_r": None, "L_ext": None, "p_min": 2.0e3, "p_max": 30.0e6, "F_f": 0.0,
                                                   "F_s": None, "v_s": 0.01, "c_f": 0.0, "loss_model": 0.0,
                                                   "Cd_orifice": 0.61, "delta_orifice": 0.2, "Cd_gap": 0.61,
                                                   "w_land": 1.0e-3, "dp_pre_c": 0.0, "dp_pre_r": 0.0,
                                                   "y_max_c": None, "y_max_r": None,
                                                   # a light 5W-class damper oil (physics.temperature), a 46 mm
                                                   # steel body of 1.2 kg with 0.3 kg of oil, still air
                                                   "T_ref_C": 30.0, "nu_1": 15.9e-6, "T_1_C": 40.0,
                                                   "nu_2": 3.9e-6, "T_2_C": 100.0, "alpha_l": 6.5e-4,
                                                   "h_th": 25.0, "A_th": 0.045, "C_th": 1120.0, "T_amb_C": 20.0}

#: the damper type of a set whose [meta] names none: the thesis' damper
DEFAULT_TYPE = "monotube-emulsion"


@dataclass(frozen=True)
class Schema:
    """The parameter schema of one damper type: its keys, the defaults of optional keys, and a hook.

    ``finish(values, sources, stacks, label)`` derives values in place (``f_m`` from ``f_v``...) and raises
    DamperlabError for a rule between keys that does not hold. Schemas are data: no physics is imported.
    ``derived_sources`` are the sources finish gives the values it derives (they follow their inputs
    through ``DamperParams.replace``). ``unused`` names keys the set's own values leave unread (the model
    hands it in, so the schema stays free of physics).

    Parameters
    ----------
    keys : tuple of Key
        The type's parameter keys (name, dimension, bounds, description).
    defaults : Mapping[str, float | None]
        SI defaults of the optional keys (None: derived or absent).
    finish : callable, optional
        ``finish(values, sources, stacks, label)``: derives values in place and checks the rules between keys.
    derived_sources : Mapping[str, str]
        Key -> the source *finish* gives a value it derives.
    unused : callable, optional
        ``unused(name, values, keys)``: one sentence naming those of *keys* that a set *name* with these SI
        *values* does not use (a key of a valve law it does not select,
        :func:`damperlab.params.laws.unused_sentence`), or None; ``--set`` refuses such a key.
    settings : tuple of str
        The type's external adjuster keys (clicks, ``n_c``): the positions a set is used at, which a set
        file holds in its ``[settings]`` table and every command prints (the model's ``settings``). Default:
        the keys that carry an :class:`Adjuster`, in the order of *keys*.
    """
    keys: tuple[Key, ...]
    defaults: Mapping[str, float | None] = field(default_factory=dict)
    finish: Callable[[dict, dict, dict, str], None] | None = None
    derived_sources: Mapping[str, str] = field(default_factory=dict)
    unused: Callable[[str, Mapping[str, float | None], tuple[str, ...]], str | None] | None = None
    settings: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.settings:
            object.__setattr__(self, "settings", tuple(k.name for k in self.keys if k.adjuster is not None))

    @functools.cached_property
    def by_name(self) -> dict[str, Key]:
        # cached: every DamperParams.replace asks for it once per key (identify: 70k times a fit); not to be mutated
        return {k.name: k for k in self.keys}

    @functools.cached_property
    def adjusters(self) -> dict[str, Adjuster]:
        """The type's adjusters by key, in the order of :attr:`settings`: the one description of their ranges
        (:class:`Adjuster`; a settings key without one gets one made from its bounds, :meth:`Adjuster.of_key`)."""
        return {name: Adjuster.of_key(self.by_name[name]) for name in self.settings if name in self.by_name}


# ---- derivations and rules the damper types share (used by their schemas' finish hooks)
DERIVED_SOURCES = {"f_m": "derived from f_v by (A.13) at p_0", "D_wp_r": "equal to D_wp as in (4.41)"}


def _fail(msg: str) -> None:
    raise DamperlabError(msg)


def derive_common(v: dict, sources: dict) -> None:
    """D_wp_r = D_wp when not given (4.41); f_m from f_v by (A.13) at p_0 when not given (f_v = 0: no gas in the oil)."""
    if "D_wp" in v and v.get("D_wp_r") is None:
        v["D_wp_r"] = v["D_wp"]               # (4.41): one orifice diameter for both directions
        sources.setdefault("D_wp_r", DERIVED_SOURCES["D_wp_r"])
    if "f_v" in v and v.get("f_m") is None:
        f_v = v["f_v"]
        v["f_m"] = v["rho_gas0"] * f_v / (v["rho_gas0"] * f_v + v["rho_l0"] * (1.0 - f_v))
        sources.setdefault("f_m", DERIVED_SOURCES["f_m"])


def check_rod_and_bleed(v: dict, label: str) -> None:
    """The rod fits the bore and the bleed runs through the rod."""
    if v["D_rod"] >= v["D_c"]:
        _fail(f"{label}: D_rod = {v['D_rod']:g} m must be smaller than D_c = {v['D_c']:g} m")
    if v.get("D_b") is not None and v["D_b"] >= v["D_rod"]:
        _fail(f"{label}: D_b = {v['D_b']:g} m must be smaller than D_rod = {v['D_rod']:g} m (the bleed runs through the rod)")


def check_compression_chamber(v: dict, label: str, columns: tuple[str, ...] = ()) -> None:
    """Oil is left in the compression chamber at full stroke: A_c (L_0 - L_wp - the *columns*) - V_r_dead, the
    oil below the piston at full extension (the lengths of *columns*, e.g. the gas column, taken off), exceeds
    A_c x_max."""
    area_c = math.pi * v["D_c"] ** 2 / 4
    oil = area_c * (v["L_0"] - v["L_wp"] - sum(v[c] for c in columns)) - v["V_r_dead"]
    if oil <= area_c * v["x_max"]:
        expr = " - ".join(("L_0", "L_wp", *columns))
        _fail(f"{label}: the compression chamber would vanish before full stroke: A_c*({expr}) - V_r_dead must "
              "exceed A_c*x_max")


def check_less(v: dict, label: str, small: str, big_expr: str, big: float, why: str = "") -> None:
    if v[small] >= big:
        _fail(f"{label}: {small} = {v[small]:g} m must be smaller than {big_expr} = {big:g} m" + (f" ({why})" if why else ""))
