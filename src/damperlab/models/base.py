"""The damper-model interface: what one damper type declares so that every solver, ride and fit can run it.

A damper type is one module (``models/<type>.py``) that builds a :class:`DamperModel` and registers it
(:func:`damperlab.models.register`). The model declares:

- ``states``: the names of its state variables (chamber pressures, a floating piston's position and
  speed, ...), with a label each for messages;
- ``schema``: its parameter keys (:class:`damperlab.params.schema.Key`: unit dimension, bounds,
  description), the defaults of the optional ones and a ``finish`` hook that derives values and checks
  the rules between keys;
- ``constants(params, zeta=None)``: the :class:`Constants` record its compiled functions read;
- ``module``: the module (the object, not its name) that holds its compiled (numba) functions, all taking the
  states as separate floats ``y0, ..., yn`` and the constants array ``c``:

  ``rhs(x, v, y0.., c) -> (dy0/dt, ..)``; ``record(out, row, x, v, a, y0.., c)`` writes columns 1.. of
  ``columns`` (column 0 is the time); ``force(x, v, y0.., c)`` the force the load cell measures;
  ``rod_force(x, v, a, y0.., c)``; ``clamp(y0.., c) -> (y0.., which)`` holds a pressure that fell below
  its limit (which = 1 + index of the first state held, 0 if none); ``mass(x, y0.., c)`` the oil
  (mixture) mass in the damper, conserved by the equations;
- ``initial_state(constants, x0)``: the static equilibrium at rest at position x0;
- its states by role: ``p_r`` and ``p_c`` name the states that are the main piston's rebound and compression
  chamber pressures (the adaptive solver's valve-switching events watch p_r - p_c), ``void`` says whether
  cavitation opens a mass-conserving void (else the model's clamp holds the state at its limit) and
  ``cd_columns`` names the record's discharge-coefficient columns (simulate warns when one exceeds 1);
- ``fit_stages``: which passages the per-run estimation of Section 5.2 puts on constant coefficients, the
  campaign role of each stage's runs and the loss correlation (:class:`LossCorrelation`) each coefficient
  feeds; ``damperlab fit`` runs the stages in their order, each on the correlations of the ones before.

The kernels (:mod:`damperlab.solve.kernels`, :mod:`damperlab.vehicle.integrators`) are generated from a
model's compiled functions; no module outside the model reads its constants by index.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from types import ModuleType
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..params.schema import Schema
from ..physics.valves.passage import BLOCK, FlowLaw, zeta_block
from .slots import Slots

#: the columns every model records first, in this order (the kernels write column 0, the model the rest)
COMMON_COLUMNS = ("t_s", "x_m", "v_mps", "a_mps2", "F_N", "F_rod_N")


class Layout:
    """The slots of a constants vector: a model's :class:`~.slots.Slots` enums and its passage blocks.

    Parameters
    ----------
    slots : type of Slots, or tuple of them
        The model's enums of scalar constant slots, numbered together 0, 1, ... (the piston core's
        :class:`~.piston_core.PC` and the type's own :class:`~.piston_core.ModelSlots`).
    passages : tuple of str
        Names of the flow passages, whose blocks follow the scalars.
    """

    def __init__(self, slots: type[Slots] | tuple[type[Slots], ...], passages: tuple[str, ...] = ()):
        self.slots = slots if isinstance(slots, tuple) else (slots,)
        self.passages = passages
        self.index: dict[str, int] = {}
        for group in self.slots:
            for m in group:
                if m.name in self.index:
                    raise ValueError(f"constant slot {m.name} is declared twice")
                self.index[m.name] = int(m)
        n = len(self.index)
        if sorted(self.index.values()) != list(range(n)):
            raise ValueError(f"the constant slots must be numbered 0..{n - 1}: {self.index}")
        self.block: dict[str, int] = {name: n + BLOCK * k for k, name in enumerate(passages)}
        self.size = n + BLOCK * len(passages)

    @property
    def scalars(self) -> tuple[str, ...]:
        return tuple(self.index)

    def new(self) -> np.ndarray:
        return np.zeros(self.size)


@dataclasses.dataclass(frozen=True)
class LossCorrelation:
    """How the per-run coefficients of one passage become loss constants of the set (Section 5.2, (5.3)-(5.6)).

    zeta^-2 = k 64/Re L/D + C1 + C2 (a/a_t)^2 is fitted to the runs; the constants are written to the set's keys
    ``k_<suffix>``, ``C1_<suffix>``, ``C2_<suffix>``. *L_over_D* gives L/D from a parameter set. The area ratio
    a/a_t is ``("lift", a, frac, D_v, y_column)`` for a shim valve, a / (frac pi D_v y) with y the plateau median of
    the record column (4.40), or ``("throttle", a, a_t)`` for a needle at its clicks (4.36); a, frac, D_v, a_t name
    values of the model's ``derived``.

    Parameters
    ----------
    suffix : str
        Suffix of the set's keys ``k_<suffix>``, ``C1_<suffix>``, ``C2_<suffix>``.
    what : str
        What the correlation describes, e.g. "valve, compression".
    equation : str
        The thesis equation, e.g. "(5.3)".
    L_over_D : callable
        L/D of the passage (dimensionless) from a parameter set.
    ratio : tuple of str
        How the area ratio a/a_t is found: ``("lift", a, frac, D_v, y_column)`` (4.40) or ``("throttle", a, a_t)``
        (4.36).
    """
    suffix: str
    what: str
    equation: str
    L_over_D: Callable[[Any], float]
    ratio: tuple[str, ...]


@dataclasses.dataclass(frozen=True)
class FitStage:
    """One stage of the per-run estimation (Section 5.2): the passages put on constant coefficients (4.33).

    *coefficients* maps the coefficient's name (``zeta_v_r``) to the passage it sets; *setting*/*open*
    says which adjuster the stage needs closed (False) or open (True), e.g. ``("n_c", False)``.

    Parameters
    ----------
    coefficients : mapping of str to str
        Coefficient name (``zeta_v_r``) -> the passage it sets.
    setting : (str, bool), optional
        The adjuster key and whether the stage needs it open (True) or closed (False), e.g. ``("n_c", False)``.
    start : float
        Starting value of the coefficients (dimensionless).
    description : str
        What the stage estimates, for messages.
    setting_label : str
        What *setting* adjusts, for messages.
    correlations : mapping of str to LossCorrelation
        Coefficient name -> the loss correlation its per-run values are fitted to.
    role : str
        The campaign role of the stage's runs (default: the stage's name).
    min_settings : int
        Fewest distinct settings of *setting* among the stage's runs.
    """
    coefficients: Mapping[str, str]
    setting: tuple[str, bool] | None = None
    start: float = 0.15
    description: str = ""
    setting_label: str = "the bleed"           #: what *setting* adjusts, for messages
    #: coefficient name -> the loss correlation its per-run values are fitted to (a coefficient without one is
    #: reported per run only: its passage keeps the set's law)
    correlations: Mapping[str, LossCorrelation] = dataclasses.field(default_factory=dict)
    #: the campaign role of this stage's runs (Section 5.2: ``valve`` for the first stage, ``bleed`` for the
    #: second); default: the stage's name
    role: str = ""
    #: fewest distinct settings of *setting* among the stage's runs (C1 against C2 of a needle needs two)
    min_settings: int = 1


@dataclasses.dataclass
class Constants:
    """The constants record of one model and parameter set: the array the compiled functions read, by name.

    Parameters
    ----------
    model : DamperModel
        The damper type.
    array : numpy.ndarray
        The constants vector the compiled functions read (SI values).
    layout : Layout
        Where each constant and passage block lies in *array*.
    """
    model: DamperModel
    array: np.ndarray
    layout: Layout

    def __getitem__(self, name: str) -> float:
        if name in self.layout.index:
            return float(self.array[self.layout.index[name]])
        raise KeyError(f"constant {name!r} is not one of {self.model.type}'s: {', '.join(self.layout.scalars)}")

    def block(self, passage: str) -> np.ndarray:
        """The constants block of flow passage *passage* (a view into ``array``: writing it changes the record).

        Parameters
        ----------
        passage : str
            A passage name of the model.
        """
        i = self.layout.block[passage]
        return self.array[i:i + BLOCK]

    def set_block(self, passage: str, block: np.ndarray) -> None:
        """Overwrite the constants block of *passage* with *block*.

        Parameters
        ----------
        passage : str
            A passage name of the model.
        block : numpy.ndarray
            The new block (flow law and its SI constants), of the block's length.
        """
        self.block(passage)[:] = block

    def set_zeta(self, passage: str, zeta: float) -> None:
        """Put *passage* on the constant coefficient *zeta* (4.33) with its own area and diameter.

        Parameters
        ----------
        passage : str
            A passage name of the model.
        zeta : float
            The flow resistance coefficient (dimensionless).
        """
        b = self.block(passage)
        if b[0] == FlowLaw.CLOSED:
            return                   # a closed passage (needle at 0 clicks) passes nothing whatever its law
        b[:] = zeta_block(float(b[1]), float(b[2]), zeta)

    def copy(self) -> Constants:
        return Constants(self.model, self.array.copy(), self.layout)


@dataclasses.dataclass(frozen=True, eq=False)
class DamperModel:
    """A damper type: see the module docstring for what each field is.

    Parameters
    ----------
    type : str
        The type name, e.g. "monotube-emulsion".
    description : str
        One line describing the type.
    module : module
        The module that holds its compiled (numba) functions (``sys.modules[__name__]`` in the model's module).
    states : tuple of str
        Names of the state variables (chamber pressures, a floating piston's position, ...).
    state_labels : tuple of str
        A label of each state, for messages.
    columns : tuple of str
        The record columns, SI unit in the name; they start with ``t_s, x_m, v_mps, a_mps2, F_N, F_rod_N`` and
        hold the states.
    schema : damperlab.params.schema.Schema
        The type's parameter keys (unit dimension, bounds, description), defaults and checks.
    build_constants : callable
        Builds the :class:`Constants` record of a parameter set.
    initial_state : callable
        ``initial_state(constants, x0)``: the static equilibrium at rest at position x0 [m], the states in SI.
    fit_stages : mapping of str to FitStage
        The stages of the per-run estimation (Section 5.2), in order.
    dt : float
        RK4 step the model is stable and accurate with [s].
    pressure_limit_key : str
        The parameter key of the pressure a chamber is held at when it falls to it (cavitation, e.g. p_min [Pa]).
    figure_panels : tuple of (str, tuple of str)
        (y-label, columns) per panel of the internal-states figure, cf. Fig. 5.9.
    derived : callable, optional
        ``derived(params, constants)``: values that follow from the set (areas [m^2], diameters [m], ...), SI.
    passages : tuple of str
        Names of the flow passages (blocks) in the constants.
    settings : tuple of str
        The external adjuster keys of the type [clicks].
    state_units : tuple of str
        SI unit of each state ("Pa", "m", "mps"); default all "Pa".
    state_atol : tuple of float
        Adaptive solver's absolute tolerance per state at atol = 100 Pa, in the state's unit.
    state_scale : tuple of float
        Floor of the finite-difference increment per state, in the state's unit.
    state_positive : tuple of bool
        States that must stay > 0 (absolute pressures).
    static_balance : str
        The static force at rest, in words (for docs and tests).
    p_r : str or None
        The state that is the main piston's rebound chamber pressure (None: the type has none).
    p_c : str or None
        The state that is the main piston's compression chamber pressure (None: the type has none).
    void : bool
        Whether cavitation opens a mass-conserving void (True) or the model's clamp holds the state (False).
    cd_columns : mapping of str to str
        Record columns of effective discharge coefficients -> the passage each names, for messages.
    """
    type: str
    description: str
    module: ModuleType
    states: tuple[str, ...]
    state_labels: tuple[str, ...]
    columns: tuple[str, ...]
    schema: Schema
    build_constants: Callable[[Any], Constants]
    initial_state: Callable[[Constants, float], tuple[float, ...]]
    fit_stages: Mapping[str, FitStage] = dataclasses.field(default_factory=dict)
    dt: float = 1e-4                         #: RK4 step the model is stable and accurate with (s)
    pressure_limit_key: str = "p_min"
    figure_panels: tuple[tuple[str, tuple[str, ...]], ...] = ()   #: (y-label, columns) per panel, cf. Fig. 5.9
    derived: Callable[[Any, Constants], dict[str, float]] | None = None
    passages: tuple[str, ...] = ()           #: names of the flow passages (blocks) in the constants
    settings: tuple[str, ...] = ("n_c",)     #: the external adjuster keys (clicks) of the type
    state_units: tuple[str, ...] = ()        #: SI unit of each state ("Pa", "m", "mps"); default all "Pa"
    state_atol: tuple[float, ...] = ()       #: adaptive solver's absolute tolerance per state at atol = 100 Pa
    state_scale: tuple[float, ...] = ()      #: floor of the finite-difference increment per state
    state_positive: tuple[bool, ...] = ()    #: states that must stay > 0 (absolute pressures)
    static_balance: str = ""                 #: the static force at rest, in words (for docs and tests)
    p_r: str | None = "p_r"                  #: the state that is the rebound chamber's pressure
    p_c: str | None = "p_c"                  #: the state that is the compression chamber's pressure
    void: bool = False                       #: cavitation opens a mass-conserving void (else it is held)
    cd_columns: Mapping[str, str] = dataclasses.field(default_factory=dict)  #: Cd column -> passage, for messages

    def __post_init__(self) -> None:
        n = len(self.states)
        for name, default in (("state_units", "Pa"), ("state_atol", 100.0), ("state_scale", 1e4),
                              ("state_positive", True)):
            if not getattr(self, name):
                object.__setattr__(self, name, (default,) * n)
        missing = [col for col in (*self.state_columns, *self.cd_columns) if col not in self.columns]
        if missing or self.columns[:len(COMMON_COLUMNS)] != COMMON_COLUMNS:
            raise ValueError(f"model {self.type}: columns must start with {COMMON_COLUMNS} and hold the states "
                             f"and the Cd columns ({', '.join(missing)} missing)")
        roles = [r for r in (self.p_r, self.p_c) if r is not None and r not in self.states]
        if roles or (self.p_r is None) != (self.p_c is None):
            raise ValueError(f"model {self.type}: p_r and p_c must both name states or both be None")
        if not isinstance(self.module, ModuleType):
            raise ValueError(f"model {self.type}: module must be the module of its compiled functions, "
                             f"not {type(self.module).__name__}")

    @property
    def state_columns(self) -> tuple[str, ...]:
        """The record column of each state: name_unit (``p_r_Pa``)."""
        units = self.state_units or ("Pa",) * len(self.states)
        return tuple(f"{s}_{u}" for s, u in zip(self.states, units, strict=True))

    def state_index(self, role: str) -> int:
        """The index of the state that plays *role* (``"p_r"``, ``"p_c"``), -1 when the type has none.

        Parameters
        ----------
        role : str
            ``"p_r"`` or ``"p_c"``.
        """
        name = getattr(self, role)
        return -1 if name is None else self.states.index(name)

    @property
    def n_states(self) -> int:
        return len(self.states)

    def constants(self, params, zeta: Mapping[str, float] | None = None) -> Constants:
        """The constants of *params*; *zeta* (name -> coefficient) puts those passages on (4.33).

        Parameters
        ----------
        params : DamperParams
            A parameter set of this type.
        zeta : mapping of str to float, optional
            Coefficients by name (e.g. ``zeta_v_c``) whose passages are put on constant coefficients (4.33)
            (dimensionless).
        """
        c = self.build_constants(params)
        for name, z in (zeta or {}).items():
            passage = self.coefficient_passage(name)
            c.set_zeta(passage, float(z))
        return c

    def coefficient_passage(self, name: str) -> str:
        """The passage that coefficient *name* sets (a fit stage's coefficient, or ``zeta_<passage>``).

        Parameters
        ----------
        name : str
            A coefficient name, e.g. ``zeta_v_c``.
        """
        for stage in self.fit_stages.values():
            if name in stage.coefficients:
                return stage.coefficients[name]
        if name.startswith("zeta_") and name[5:] in self.passages:
            return name[5:]
        known = sorted({k for s in self.fit_stages.values() for k in s.coefficients})
        raise DamperlabError(f"coefficient {name!r} is not one of {self.type}'s ({', '.join(known) or 'none'})")

    def column_index(self, name: str) -> int:
        """The index of record column *name* in ``columns``.

        Parameters
        ----------
        name : str
            A column name, e.g. ``F_N``.
        """
        return self.columns.index(name)
