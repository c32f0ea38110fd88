"""The damper parameter set, :class:`DamperParams`: a typed, immutable record in SI units.

Every key of every bundled damper type is written out below with its type and unit, so that IDEs and
mypy see them. The per-type schemas (:mod:`damperlab.params.schemas`, made of the keys of
:mod:`damperlab.params.schema`) stay the source of each key's unit, bounds and description; ``tests/test_params_typed.py`` checks that the
fields below and the schemas agree (a key added to a schema without a field here fails that test).

A set of one type has the keys of its schema: an attribute of another type's key (``V_res`` of a
mono-tube) raises AttributeError, as before. Whole-number keys (``n_c``, ``n_v_c``, ...) are held as
floats with a whole value; a typed option (``loss_model``) is held in :attr:`DamperParams.values` as
its index and read as its name.

A set is built here (:func:`build_params`: defaults, rules, derived values, a stack's k_s) and changed here
(:func:`replace_values`, :func:`with_stack`); the loader (:mod:`damperlab.params.loader`) reads the files.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..conventions import Direction
from ..errors import DamperlabError
from .rules import (
    FACE_KEYS,
    GEOMETRY_CHECKED,
    check_geometry,
    face_source,
    refuse_wide_shim,
    stack_source,
    valve_diameters,
)
from .schema import DEFAULT_TYPE, Schema
from .schemas import schema_for
from .stack import Stack, direction_name, params_stack, stack_stiffness_of, stack_table
from .values import check_key, choice_index, coerce_value

#: the fields of DamperParams that are not parameter keys
META_FIELDS = ("name", "sources", "stacks", "values", "type")
#: the stack directions and the stiffness key each one gives (Appendix B)
STACK_KEYS = {"compression": "k_s_c", "rebound": "k_s_r"}
_STACK_DIRECTIONS = {ks: d for d, ks in STACK_KEYS.items()}


@dataclasses.dataclass(frozen=True)
class DamperParams:
    """An immutable, validated damper parameter set in SI units (angles in rad), of one damper type.

    Build one with :func:`damperlab.params.load_damper`; change it with :meth:`replace` (values, unit
    strings accepted) and :meth:`with_stack` (a shim stack). Every key of the type's schema is an
    attribute (``params.D_c``, in m); :attr:`values` holds them all by name.

    Parameters
    ----------
    name : str
        The set's name (``[meta] name``, or the file's stem).
    sources : Mapping[str, str]
        Where each value comes from, by key (the file's ``source`` fields, overrides, derivations).
    stacks : Mapping[str, Mapping[str, Any]]
        The shim-stack tables by direction (``"compression"``, ``"rebound"``), as in the set's
        ``[stack.*]`` tables (inline or ``file = "..."``).
    values : Mapping[str, float | None]
        Every key of the type's schema in SI units (None: absent); a typed option as its index.
    type : str
        The damper type (``"monotube-emulsion"``, ``"twin-tube"``, ...), which selects the schema.
    """
    name: str
    sources: Mapping[str, str]
    stacks: Mapping[str, Mapping[str, Any]]
    values: Mapping[str, float | None] = field(default_factory=dict)
    type: str = DEFAULT_TYPE

    # ---- the parameter keys (the union of the bundled types' schemas), SI units
    #: [m] inner diameter of the (inner) tube: the piston bore
    D_c: float = field(init=False, repr=False, compare=False)
    #: [m] piston-rod diameter
    D_rod: float = field(init=False, repr=False, compare=False)
    #: [m] hydraulic diameter of one piston orifice for valve flow (4.38), (4.41)
    D_wp: float = field(init=False, repr=False, compare=False)
    #: [m] hydraulic diameter of one rebound orifice; (4.41) uses D_wp for both, which is the default
    D_wp_r: float = field(init=False, repr=False, compare=False)
    #: [m] hydraulic diameter of the bleed orifice (4.34)-(4.36) (monotube-emulsion, monotube-ifp, twin-tube)
    D_b: float = field(init=False, repr=False, compare=False)
    #: [m] inner length of the tube available to oil and gas with the piston at full extension
    L_0: float = field(init=False, repr=False, compare=False)
    #: [m] piston height = length of the valve orifices (4.38)
    L_wp: float = field(init=False, repr=False, compare=False)
    #: [m] length of the bleed orifice (4.35) (monotube-emulsion, monotube-ifp, twin-tube)
    L_b: float = field(init=False, repr=False, compare=False)
    #: [kg] mass of piston rod and piston assembly (4.1)
    m_wp: float = field(init=False, repr=False, compare=False)
    #: [kg] mass of the tube body (4.2), (4.5)
    m_t: float = field(init=False, repr=False, compare=False)
    #: [m] maximum stroke (Section 4.1)
    x_max: float = field(init=False, repr=False, compare=False)
    #: [m] eye-to-eye length fully extended (Section 4.1)
    L_ext: float | None = field(init=False, repr=False, compare=False)
    #: [m3] rebound-chamber volume at full extension, x = 0 (V_r = A_r x + V_r_dead)
    V_r_dead: float = field(init=False, repr=False, compare=False)
    #: [kg/m3] oil density at p_0 (A.5)
    rho_l0: float = field(init=False, repr=False, compare=False)
    #: [Pa] isothermal bulk modulus of the oil (A.3)
    beta_l: float = field(init=False, repr=False, compare=False)
    #: [Pa*s] dynamic viscosity of the oil (4.30)
    mu: float = field(init=False, repr=False, compare=False)
    #: [kg/m3] nitrogen density at p_0 (A.8) (monotube-emulsion)
    rho_gas0: float = field(init=False, repr=False, compare=False)
    #: polytropic coefficient of nitrogen (4.20)
    kappa: float = field(init=False, repr=False, compare=False)
    #: [Pa] gas charge pressure at full extension, absolute (4.20)
    p_gas0: float = field(init=False, repr=False, compare=False)
    #: [m] gas-chamber height at full extension (4.20) (monotube-emulsion, monotube-ifp, remote-reservoir)
    L_gas0: float = field(init=False, repr=False, compare=False)
    #: volume fraction of nitrogen in the oil at p_0 (A.13) (monotube-emulsion)
    f_v: float = field(init=False, repr=False, compare=False)
    #: mass fraction of nitrogen in the oil; from f_v by (A.13) at p_0 when not given (monotube-emulsion)
    f_m: float = field(init=False, repr=False, compare=False)
    #: [Pa] ambient pressure
    p_0: float = field(init=False, repr=False, compare=False)
    #: [m/s2] gravitational acceleration
    g: float = field(init=False, repr=False, compare=False)
    #: [Pa] cavitation limit: the lowest absolute chamber pressure the model lets a chamber reach
    p_min: float = field(init=False, repr=False, compare=False)
    #: [Pa] validity limit: a run whose chamber pressure exceeds it is reported (tube, seals and the fitted losses are not rated beyond)
    p_max: float = field(init=False, repr=False, compare=False)
    #: [rad] included cone angle of the bleed needle (Table 4.1) (monotube-emulsion, monotube-ifp, twin-tube)
    theta: float = field(init=False, repr=False, compare=False)
    #: [m] thread pitch of the bleed needle; one turn is 12 clicks (monotube-emulsion, monotube-ifp, twin-tube)
    P: float = field(init=False, repr=False, compare=False)
    #: whole number: bleed-needle setting in clicks from closed (0) to fully open (43) (monotube-emulsion, monotube-ifp, twin-tube)
    n_c: float = field(init=False, repr=False, compare=False)
    #: [m] diameter of the compression shim resting on the piston (4.40)
    D_v_c: float = field(init=False, repr=False, compare=False)
    #: [m] diameter of the rebound shim resting on the piston (4.40)
    D_v_r: float = field(init=False, repr=False, compare=False)
    #: [N/m] compression shim-stack stiffness (B.6); computed from a stack when one is given
    k_s_c: float = field(init=False, repr=False, compare=False)
    #: [N/m] rebound shim-stack stiffness (B.6); computed from a stack when one is given
    k_s_r: float = field(init=False, repr=False, compare=False)
    #: whole number: number of compression orifices (4.41)
    n_v_c: float = field(init=False, repr=False, compare=False)
    #: whole number: number of rebound orifices (4.41)
    n_v_r: float = field(init=False, repr=False, compare=False)
    #: k of the valve compression loss correlation (5.3)
    k_v_c: float = field(init=False, repr=False, compare=False)
    #: C1 of the valve compression loss correlation (5.3)
    C1_v_c: float = field(init=False, repr=False, compare=False)
    #: C2 of the valve compression loss correlation (5.3)
    C2_v_c: float = field(init=False, repr=False, compare=False)
    #: k of the valve rebound loss correlation (5.4)
    k_v_r: float = field(init=False, repr=False, compare=False)
    #: C1 of the valve rebound loss correlation (5.4)
    C1_v_r: float = field(init=False, repr=False, compare=False)
    #: C2 of the valve rebound loss correlation (5.4)
    C2_v_r: float = field(init=False, repr=False, compare=False)
    #: k of the bleed compression loss correlation (5.5) (monotube-emulsion, monotube-ifp, twin-tube)
    k_b_c: float = field(init=False, repr=False, compare=False)
    #: C1 of the bleed compression loss correlation (5.5) (monotube-emulsion, monotube-ifp, twin-tube)
    C1_b_c: float = field(init=False, repr=False, compare=False)
    #: C2 of the bleed compression loss correlation (5.5) (monotube-emulsion, monotube-ifp, twin-tube)
    C2_b_c: float = field(init=False, repr=False, compare=False)
    #: k of the bleed rebound loss correlation (5.6) (monotube-emulsion, monotube-ifp, twin-tube)
    k_b_r: float = field(init=False, repr=False, compare=False)
    #: C1 of the bleed rebound loss correlation (5.6) (monotube-emulsion, monotube-ifp, twin-tube)
    C1_b_r: float = field(init=False, repr=False, compare=False)
    #: C2 of the bleed rebound loss correlation (5.6) (monotube-emulsion, monotube-ifp, twin-tube)
    C2_b_r: float = field(init=False, repr=False, compare=False)
    #: [N] Coulomb friction of rod seal and piston, sign(v)*F_f in (4.1)/(4.2); 0 = thesis model
    F_f: float = field(init=False, repr=False, compare=False)
    #: [N] static (breakaway) friction of the Stribeck curve; defaults to F_f (no Stribeck peak)
    F_s: float | None = field(init=False, repr=False, compare=False)
    #: [m/s] Stribeck velocity: the friction falls from F_s to F_f over |v| ~ v_s
    v_s: float = field(init=False, repr=False, compare=False)
    #: [Ns/m] viscous friction coefficient of seal and band, F = c_f v
    c_f: float = field(init=False, repr=False, compare=False)
    #: one of thesis-correlations, orifice-gap: piston-valve loss law: thesis-correlations ((4.37)-(4.41) with (5.3)-(5.4)) or orifice-gap (Reynolds-dependent port orifice + radial gap under the shim, Merritt 1967) (monotube-emulsion)
    loss_model: str = field(init=False, repr=False, compare=False)
    #: orifice-gap: turbulent discharge coefficient of the ports (Merritt: 0.61) (monotube-emulsion)
    Cd_orifice: float = field(init=False, repr=False, compare=False)
    #: orifice-gap: laminar orifice constant, Cd = delta sqrt(Re) (Merritt: 0.2) (monotube-emulsion)
    delta_orifice: float = field(init=False, repr=False, compare=False)
    #: orifice-gap: discharge coefficient of the curtain under the lifted shim (monotube-emulsion)
    Cd_gap: float = field(init=False, repr=False, compare=False)
    #: [m] orifice-gap: radial width of the seat land the gap flow crosses (monotube-emulsion)
    w_land: float = field(init=False, repr=False, compare=False)
    #: [Pa] orifice-gap: compression stack preload as a cracking pressure (dished seat, preload shim) (monotube-emulsion)
    dp_pre_c: float = field(init=False, repr=False, compare=False)
    #: [Pa] orifice-gap: rebound stack preload as a cracking pressure (monotube-emulsion)
    dp_pre_r: float = field(init=False, repr=False, compare=False)
    #: [m] orifice-gap: compression shim lift stop (monotube-emulsion)
    y_max_c: float | None = field(init=False, repr=False, compare=False)
    #: [m] orifice-gap: rebound shim lift stop (monotube-emulsion)
    y_max_r: float | None = field(init=False, repr=False, compare=False)
    #: [degC] temperature at which the set's mu, rho_l0 and p_gas0 hold (monotube-emulsion)
    T_ref_C: float = field(init=False, repr=False, compare=False)
    #: [m2/s] oil kinematic viscosity at T_1_C (Walther / ASTM D341) (monotube-emulsion)
    nu_1: float = field(init=False, repr=False, compare=False)
    #: [degC] temperature of nu_1 (40 degC on data sheets) (monotube-emulsion)
    T_1_C: float = field(init=False, repr=False, compare=False)
    #: [m2/s] oil kinematic viscosity at T_2_C (Walther / ASTM D341) (monotube-emulsion)
    nu_2: float = field(init=False, repr=False, compare=False)
    #: [degC] temperature of nu_2 (100 degC on data sheets) (monotube-emulsion)
    T_2_C: float = field(init=False, repr=False, compare=False)
    #: [1/K] isobaric expansivity of the oil (A.2) (monotube-emulsion)
    alpha_l: float = field(init=False, repr=False, compare=False)
    #: [W/m2K] heat-transfer coefficient from the body to ambient (monotube-emulsion)
    h_th: float = field(init=False, repr=False, compare=False)
    #: [m2] outer area of the body that sheds heat (monotube-emulsion)
    A_th: float = field(init=False, repr=False, compare=False)
    #: [J/K] heat capacity of body, oil and gas (lumped) (monotube-emulsion)
    C_th: float = field(init=False, repr=False, compare=False)
    #: [degC] ambient temperature (monotube-emulsion)
    T_amb_C: float = field(init=False, repr=False, compare=False)
    #: [m] height of the floating piston (monotube-ifp)
    L_fp: float = field(init=False, repr=False, compare=False)
    #: [kg] mass of the floating piston (monotube-ifp, remote-reservoir)
    m_fp: float = field(init=False, repr=False, compare=False)
    #: [N] Coulomb friction of the floating piston's seal (monotube-ifp, remote-reservoir)
    F_fp: float = field(init=False, repr=False, compare=False)
    #: [m] bore of the reservoir (its floating piston's diameter) (remote-reservoir)
    D_res: float = field(init=False, repr=False, compare=False)
    #: [m3] oil volume in the reservoir, hose and adjuster block at full extension (remote-reservoir)
    V_res_oil0: float = field(init=False, repr=False, compare=False)
    #: whole number: refill check valve: number of ports (remote-reservoir, twin-tube)
    n_chk: float = field(init=False, repr=False, compare=False)
    #: [m] refill check valve: port diameter (remote-reservoir, twin-tube)
    D_chk: float = field(init=False, repr=False, compare=False)
    #: [m] refill check valve: seat diameter of its plate (remote-reservoir, twin-tube)
    D_seat_chk: float = field(init=False, repr=False, compare=False)
    #: [N/m] refill check valve: plate spring rate (remote-reservoir, twin-tube)
    k_chk: float = field(init=False, repr=False, compare=False)
    #: [Pa] refill check valve: opening pressure (remote-reservoir, twin-tube)
    dp_open_chk: float = field(init=False, repr=False, compare=False)
    #: [m] refill check valve: lift stop (remote-reservoir, twin-tube)
    y_max_chk: float = field(init=False, repr=False, compare=False)
    #: [m] length of the adjuster block's passages (4.38) (remote-reservoir)
    L_block: float = field(init=False, repr=False, compare=False)
    #: whole number: low-speed compression (LSC) needle: clicks out from closed (0 = firmest) (remote-reservoir)
    n_lsc: float = field(init=False, repr=False, compare=False)
    #: [m] low-speed compression (LSC) needle bore diameter (remote-reservoir)
    D_lsc: float = field(init=False, repr=False, compare=False)
    #: [m] low-speed compression (LSC) needle bore length (remote-reservoir)
    L_lsc: float = field(init=False, repr=False, compare=False)
    #: [rad] low-speed compression (LSC) needle included cone angle (remote-reservoir)
    theta_lsc: float = field(init=False, repr=False, compare=False)
    #: [m] low-speed compression (LSC) needle thread pitch (12 clicks a turn) (remote-reservoir)
    P_lsc: float = field(init=False, repr=False, compare=False)
    #: low-speed compression (LSC) needle laminar correction (4.35) (remote-reservoir)
    k_lsc: float = field(init=False, repr=False, compare=False)
    #: low-speed compression (LSC) needle loss C1 (4.36) (remote-reservoir)
    C1_lsc: float = field(init=False, repr=False, compare=False)
    #: low-speed compression (LSC) needle loss C2 (4.36) (remote-reservoir)
    C2_lsc: float = field(init=False, repr=False, compare=False)
    #: whole number: high-speed compression (HSC) blow-off: clicks out from full stiff (0 = highest preload) (remote-reservoir)
    n_hsc: float = field(init=False, repr=False, compare=False)
    #: whole number: high-speed compression (HSC) blow-off: number of ports (remote-reservoir)
    n_ports_hsc: float = field(init=False, repr=False, compare=False)
    #: [m] high-speed compression (HSC) blow-off: port diameter (remote-reservoir)
    D_ports_hsc: float = field(init=False, repr=False, compare=False)
    #: [m] high-speed compression (HSC) blow-off: seat diameter of the poppet (remote-reservoir)
    D_seat_hsc: float = field(init=False, repr=False, compare=False)
    #: [N/m] high-speed compression (HSC) blow-off: spring rate (remote-reservoir)
    k_spring_hsc: float = field(init=False, repr=False, compare=False)
    #: [N] high-speed compression (HSC) blow-off: spring preload at full stiff (0 clicks) (remote-reservoir)
    F_0_hsc: float = field(init=False, repr=False, compare=False)
    #: [m] high-speed compression (HSC) blow-off: adjuster thread pitch (12 clicks a turn) (remote-reservoir)
    P_hsc: float = field(init=False, repr=False, compare=False)
    #: [m] high-speed compression (HSC) blow-off: lift stop (remote-reservoir)
    y_max_hsc: float = field(init=False, repr=False, compare=False)
    #: whole number: low-speed rebound (LSR) needle: clicks out from closed (0 = firmest) (remote-reservoir)
    n_lsr: float = field(init=False, repr=False, compare=False)
    #: [m] low-speed rebound (LSR) needle bore diameter (remote-reservoir)
    D_lsr: float = field(init=False, repr=False, compare=False)
    #: [m] low-speed rebound (LSR) needle bore length (remote-reservoir)
    L_lsr: float = field(init=False, repr=False, compare=False)
    #: [rad] low-speed rebound (LSR) needle included cone angle (remote-reservoir)
    theta_lsr: float = field(init=False, repr=False, compare=False)
    #: [m] low-speed rebound (LSR) needle thread pitch (12 clicks a turn) (remote-reservoir)
    P_lsr: float = field(init=False, repr=False, compare=False)
    #: low-speed rebound (LSR) needle laminar correction (4.35) (remote-reservoir)
    k_lsr: float = field(init=False, repr=False, compare=False)
    #: low-speed rebound (LSR) needle loss C1 (4.36) (remote-reservoir)
    C1_lsr: float = field(init=False, repr=False, compare=False)
    #: low-speed rebound (LSR) needle loss C2 (4.36) (remote-reservoir)
    C2_lsr: float = field(init=False, repr=False, compare=False)
    #: whole number: high-speed rebound (HSR) blow-off: clicks out from full stiff (0 = highest preload) (remote-reservoir)
    n_hsr: float = field(init=False, repr=False, compare=False)
    #: whole number: high-speed rebound (HSR) blow-off: number of ports (remote-reservoir)
    n_ports_hsr: float = field(init=False, repr=False, compare=False)
    #: [m] high-speed rebound (HSR) blow-off: port diameter (remote-reservoir)
    D_ports_hsr: float = field(init=False, repr=False, compare=False)
    #: [m] high-speed rebound (HSR) blow-off: seat diameter of the poppet (remote-reservoir)
    D_seat_hsr: float = field(init=False, repr=False, compare=False)
    #: [N/m] high-speed rebound (HSR) blow-off: spring rate (remote-reservoir)
    k_spring_hsr: float = field(init=False, repr=False, compare=False)
    #: [N] high-speed rebound (HSR) blow-off: spring preload at full stiff (0 clicks) (remote-reservoir)
    F_0_hsr: float = field(init=False, repr=False, compare=False)
    #: [m] high-speed rebound (HSR) blow-off: adjuster thread pitch (12 clicks a turn) (remote-reservoir)
    P_hsr: float = field(init=False, repr=False, compare=False)
    #: [m] high-speed rebound (HSR) blow-off: lift stop (remote-reservoir)
    y_max_hsr: float = field(init=False, repr=False, compare=False)
    #: [m3] volume of the reservoir between the tubes (oil and gas) (twin-tube)
    V_res: float = field(init=False, repr=False, compare=False)
    #: [m3] gas volume in the reservoir at full extension (twin-tube)
    V_gas0: float = field(init=False, repr=False, compare=False)
    #: whole number: number of base-valve compression ports (twin-tube)
    n_bv: float = field(init=False, repr=False, compare=False)
    #: [m] diameter of one base-valve compression port (4.41) (twin-tube)
    D_bv: float = field(init=False, repr=False, compare=False)
    #: [m] length of the base-valve ports (4.38) (twin-tube)
    L_bv: float = field(init=False, repr=False, compare=False)
    #: [m] diameter of the base-valve shim resting on its seat (4.40) (twin-tube)
    D_v_bv: float = field(init=False, repr=False, compare=False)
    #: [N/m] base-valve shim-stack stiffness (B.6) (twin-tube)
    k_s_bv: float = field(init=False, repr=False, compare=False)
    #: laminar correction of the base valve's ports (4.38) (twin-tube)
    k_bv: float = field(init=False, repr=False, compare=False)
    #: C1 of the base valve's loss (4.39) (twin-tube)
    C1_bv: float = field(init=False, repr=False, compare=False)
    #: C2 of the base valve's loss (4.39) (twin-tube)
    C2_bv: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # the keys as plain instance attributes: a hot loop (physics/reference.py) reads them by the dozen;
        # a typed option (loss_model) is kept in .values as its index, its attribute is its name
        for key, val in self.values.items():
            if val is None and _STACK_DIRECTIONS.get(key) in self.stacks:
                continue        # a stack's k_s left to the plate mechanics: __getattr__ asks them on first use
            if key not in META_FIELDS:
                choices = _choices(self.type, key)
                object.__setattr__(self, key, choices[int(val)] if choices and val is not None else val)

    if not TYPE_CHECKING:       # keys of a type registered at run time, not written out above
        def __getattr__(self, key: str) -> Any:
            values = self.__dict__.get("values")
            direction = _STACK_DIRECTIONS.get(key)
            if values is not None and values.get(key) is None and direction in self.__dict__.get("stacks", {}):
                # the set was built before the plate mechanics were imported: its stack's k_s (B.6) now
                k_s = stack_stiffness_of(self, direction)
                if k_s is None:
                    raise DamperlabError(f"{key} of {self.__dict__.get('name', 'this set')} comes from its "
                                         f"[stack.{direction}] by the plate mechanics of Appendix B, which are not "
                                         "loaded: import damperlab.physics.shimstack (every model, simulate and "
                                         "damperlab.load_damper do) before reading it")
                object.__setattr__(self, key, k_s)
                return k_s
            if values is not None and key in values:
                choices = _choices(self.__dict__.get("type", DEFAULT_TYPE), key)
                if choices and values[key] is not None:
                    return choices[int(values[key])]          # a typed option: its name, not its index
                return values[key]
            raise AttributeError(key)

    @property
    def schema(self) -> Schema:
        """The schema of this set's damper type: its keys with units, bounds and descriptions."""
        return schema_for(self.type)

    @property
    def settings(self) -> dict[str, int]:
        """The adjuster positions the set is used at, by key (``{"n_c": 0}``, clicks): the set's ``[settings]``
        (or a ``--set`` / :meth:`replace` on top). Every command runs the set at these and prints them."""
        return {k: int(v) for k in self.schema.settings if (v := self.values.get(k)) is not None}

    def to_dict(self) -> dict[str, Any]:
        """All parameter values as a flat dict in SI units (a typed option as its index; None: absent).

        Returns
        -------
        dict[str, Any]
            Key -> value, in the order of the type's schema; a shim stack's k_s computed from it (B.6).
        """
        out = {k.name: self.values.get(k.name) for k in self.schema.keys}
        for direction, key in STACK_KEYS.items():
            if out.get(key, 0.0) is None and direction in self.stacks:
                out[key] = getattr(self, key)       # a stack's k_s (B.6), from the plate mechanics
        return out

    def replace(self, **changes: Any) -> DamperParams:
        """A validated copy with some values changed.

        Parameters
        ----------
        **changes : float or str
            Key -> new value: a number in SI units (angles in rad), or a string with a unit, parsed as
            ``load_damper`` overrides are (``p_gas0="14 bar"``, ``D_b="1.2 mm"``; a bare number in a
            string is SI). A typed option takes its name (``loss_model="orifice-gap"``). Giving
            ``k_s_c`` / ``k_s_r`` replaces the compression / rebound shim stack by that stiffness.

        Returns
        -------
        DamperParams
            The new set; values derived from others (``f_m``, ``D_wp_r``, a stack's ``k_s``) follow.

        Raises
        ------
        DamperlabError
            One sentence naming the key, the value and the rule it breaks.
        """
        return replace_values(self, changes, "DamperParams.replace", "given to DamperParams.replace()")

    def with_stack(self, direction: Direction | str, stack: Stack | Mapping[str, Any] | str) -> DamperParams:
        """A copy whose *direction* shim stack is *stack*; its stiffness k_s follows from it (B.1)-(B.6).

        Parameters
        ----------
        direction : str
            ``"compression"`` or ``"rebound"`` (``"c"``, ``"r"``).
        stack : Stack, Mapping or str
            A :class:`damperlab.params.stack.Stack`; a stack table as in a set's ``[stack.*]``
            (``{"clamp_radius": "5 mm", "seat_radius": "7.5 mm", "shim": [...]}``); or a stack file:
            a path or a bundled stack's name (``"tfx-modified-rebound"``).

        Returns
        -------
        DamperParams
            The new set, validated (a shim wider than the bore is refused); ``k_s_c`` / ``k_s_r`` hold
            the new stack's stiffness (B.6) with the set's port area (4.41).
        """
        return with_stack(self, direction, stack)


#: the default amplitude of the sines and triangles of every command and API (simulate, pvp, synthesize, sweep,
#: design, the PVP and look-up table): this fraction of the stroke x_max, i.e. a full-stroke motion about mid-stroke
DEFAULT_AMPLITUDE_FRACTION = 0.5


def default_amplitude(params: DamperParams, amplitude: float | None = None) -> float:
    """*amplitude* [m], or the default: half the stroke, ``x_max / 2`` (a full-stroke sine about mid-stroke).

    Parameters
    ----------
    params : DamperParams
        The damper (its stroke ``x_max`` in m).
    amplitude : float, optional
        A given amplitude in m; None for the default.

    Returns
    -------
    float
        The amplitude in m.
    """
    return params.x_max * DEFAULT_AMPLITUDE_FRACTION if amplitude is None else float(amplitude)


def settings_text(params: DamperParams | Mapping[str, int]) -> str:
    """The adjuster positions of *params* in words, as every command prints them: ``"n_c = 20 clicks"``.

    Parameters
    ----------
    params : DamperParams or Mapping[str, int]
        The damper set (its :attr:`DamperParams.settings`), or those settings by key.

    Returns
    -------
    str
        ``"KEY = N clicks, ..."``; ``"none"`` for a type without adjusters.
    """
    settings = params.settings if isinstance(params, DamperParams) else params
    return ", ".join(f"{k} = {int(v)} clicks" for k, v in settings.items()) or "none"


def _choices(type_name: str, key: str) -> tuple[str, ...]:
    k = schema_for(type_name).by_name.get(key)
    return k.choices if k is not None else ()


# ---- building and changing a set

def build_params(name: str, values: dict[str, float | None], sources: dict[str, str],
           stacks: dict[str, Any], label: str | None = None, type_name: str = DEFAULT_TYPE) -> DamperParams:
    """The validated :class:`DamperParams` of SI *values*: defaults filled, rules checked, derived values derived
    (the type's ``finish``); a stack's k_s is left to the plate mechanics (read through the attribute or ``to_dict``).

    Parameters
    ----------
    name : str
        The set's name.
    values : dict
        SI values by key (None: absent, to be defaulted or derived); changed in place.
    sources : dict
        Their sources by key; changed in place.
    stacks : dict
        The stack tables by direction.
    label : str, optional
        How messages name the set (default: *name*).
    type_name : str
        The damper type.
    """
    label = label or name
    schema = schema_for(type_name)
    valve_diameters(values, sources, stacks, label, schema.by_name)
    for key in schema.keys:
        if values.get(key.name) is None:
            if key.name in schema.defaults:
                values[key.name] = schema.defaults[key.name]
                continue
            direction = {"k_s_c": "compression", "k_s_r": "rebound"}.get(key.name)
            if direction and direction in stacks:
                sources[key.name] = stack_source(direction)
                values[key.name] = None
                continue          # computed from the stack (Appendix B) once the other values are known
            if not key.required:
                values[key.name] = None
                continue
            raise DamperlabError(f"{label}: parameter {key.name} ({key.description}) is missing")
        check_key(key, float(values[key.name]), label)  # type: ignore[arg-type]
    for direction, ks in STACK_KEYS.items():
        if values.get(ks) is not None and direction in stacks and sources.get(ks) not in (None, "override (--set)"):
            raise DamperlabError(f"{label}: {ks} = {values[ks]:g} N/m and [stack.{direction}] both give the "
                                 f"{direction} shim-stack stiffness; keep one (a --set {ks}=... replaces the stack)")
    if schema.finish is not None:
        schema.finish(values, sources, stacks, label)
    if all(values.get(k) is not None for k in GEOMETRY_CHECKED):
        check_geometry(values, label)
    for key in schema.keys:
        if key.integer and values.get(key.name) is not None:
            values[key.name] = float(int(values[key.name]))  # type: ignore[arg-type]
    out = {k.name: (None if values.get(k.name) is None else float(values[k.name]))  # type: ignore[arg-type]
           for k in schema.keys}
    # a stack's k_s (B.6) is not stored: it is derived from the stack by the plate mechanics when first read
    # (DamperParams.__getattr__, to_dict), so a set is the same set whatever was imported before it was loaded
    return DamperParams(name=name, sources=sources, stacks=stacks, values=out, type=type_name)


def replace_values(params: DamperParams, changes: Mapping[str, Any], label: str, source: str,
                   force_source: bool = False) -> DamperParams:
    """:meth:`DamperParams.replace`: *params* with *changes* coerced (units), derived values re-derived, validated.

    *source* becomes the source of a changed key whose old source was a derivation (all changed keys
    with *force_source*).

    Parameters
    ----------
    params : DamperParams
        The set to change.
    changes : Mapping[str, Any]
        Key -> new value (SI number, a string with a unit, a typed option's name, None).
    label : str
        How messages name the change.
    source : str
        The source of the changed values.
    force_source : bool
        Give every changed key *source*.
    """
    schema = params.schema
    by_name = schema.by_name
    coerced: dict[str, float | None] = {}
    for key, val in changes.items():
        k = by_name.get(key)
        if k is None:
            raise DamperlabError(f"{label}: parameter {key!r} is unknown to a {params.type} damper; see "
                                 "`damperlab params show` for the keys")
        if val is None:
            coerced[key] = None
        elif k.choices:
            coerced[key] = (choice_index(k, val, f"{label}: {key}") if isinstance(val, str)
                            else coerce_value(k, val, f"{label}: {key}"))
        else:
            coerced[key] = coerce_value(k, val, f"{label}: {key}")
    values = params.to_dict()
    sources = dict(params.sources)
    stacks = dict(params.stacks)
    derived = dict(schema.derived_sources)
    for direction, ks in STACK_KEYS.items():
        if ks in coerced:               # an explicit stiffness replaces a stack
            stacks.pop(direction, None)
            derived[ks] = stack_source(direction)
        elif direction in stacks:       # a stack's stiffness is computed again from the new values
            derived[ks] = sources.get(ks, "")
    for direction, key in FACE_KEYS.items():
        if direction in stacks:         # D_v follows its stack's face shim (a stack replaced by k_s leaves it)
            derived[key] = face_source(direction)
    for key, how in derived.items():
        # a value the loader derived (f_m from f_v, D_wp_r from D_wp, k_s from a stack) is derived again
        if sources.get(key) == how and key in values:
            if key in coerced:
                sources[key] = source
            else:
                values[key] = None
                sources.pop(key, None)
    values.update(coerced)
    if force_source:
        sources.update({k: source for k in coerced})
    return build_params(params.name, values, sources, stacks, type_name=params.type)


def with_stack(params: DamperParams, direction: Direction | str, stack: Any) -> DamperParams:
    """:meth:`DamperParams.with_stack`: *params* with the *direction* shim stack replaced by *stack*.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    direction : {"compression", "rebound"}
        The valve.
    stack : Stack, mapping or str
        A :class:`~damperlab.params.stack.Stack`, a stack table or a stack file name.
    """
    d = direction_name(direction)
    if isinstance(stack, Stack):
        table: Mapping[str, Any] = stack_table(stack)
    elif isinstance(stack, Mapping):
        table = dict(stack)
    elif isinstance(stack, (str, Path)):
        table = {"file": str(stack)}
    else:
        raise DamperlabError(f"with_stack({direction!r}, ...): the stack must be a Stack, a stack table or a stack "
                             f"file name; got {type(stack).__name__}")
    values = params.to_dict()
    sources = dict(params.sources)
    derived = {**params.schema.derived_sources, **{ks: stack_source(sd) for sd, ks in STACK_KEYS.items()},
               **{key: face_source(sd) for sd, key in FACE_KEYS.items()}}
    for key, how in derived.items():           # derived again from the new set (k_s and D_v from its stack)
        if sources.get(key) == how or key == STACK_KEYS[d]:
            values[key] = None
            sources.pop(key, None)
    new = build_params(params.name, values, sources, {**params.stacks, d.value: table}, type_name=params.type)
    check_stacks(new, f"with_stack({direction!r})")
    return new


def check_stacks(params: Any, label: str) -> None:
    """Read the set's shim stacks now (a bad or self-referencing stack file is refused at load, not mid-run)
    and refuse a shim wider than the bore.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    label : str
        How messages name it.
    """
    if not params.stacks:
        return
    for direction in params.stacks:
        stack = params_stack(params, direction)
        if stack is None:
            continue
        refuse_wide_shim(label, direction, max(s.radius for s in stack.shims), params.D_c)


__all__ = ["DamperParams", "META_FIELDS", "STACK_KEYS", "DEFAULT_AMPLITUDE_FRACTION", "default_amplitude",
           "settings_text", "build_params", "replace_values", "with_stack", "check_stacks"]
