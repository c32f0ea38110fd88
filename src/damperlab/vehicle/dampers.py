"""The three damper models of Section 6.2.2 as small typed objects.

Every model gives the damper force F in the damper's own sign convention
(negative in compression, as the rig measures it, (4.5)) as a function of
the compression x = L_ext - l and its rate x' = -l'. The vehicle needs the
force that pushes the two eyes apart, F_d of (6.10): F_d = -(F - F_static),
where F_static is the damper's force at rest at the static compression
x_static = L_ext - l(alpha_2_0). For the linear damper F = -d_s x', so
F_d = -d_s l' as Section 6.2 writes it. For the physical damper F_static is the
gas spring's preload, about -(p - p_0) A_rod + m_t g: the thesis' potential has
no gravity and the spring's free length makes alpha_2_0 the static position,
so the preload is taken off to keep alpha_2_0 the static position (the gas
spring's stiffness about x_static stays in the model).

``linear:NS_PER_M``, ``lut:DAMPER`` and ``physical:DAMPER`` (the CLI's --damper)
are parsed by :func:`damper_from_spec`.

A damper set is ridden at its own adjuster positions, the ``[settings]`` of its file (the bundled
baselines: the bleed closed, n_c = 0, as every other command uses them), with the ``--set`` overrides on
top; the settings are shown in every label and JSON (issue 27: one damper, one default). The bundled
baselines' bleed bores are fitted so that the ride with the bleed open at n_c = 20 clicks gives the
thesis' 4.34 kN*s/m (6.20)-(6.21) on the B road at 50 km/h (``scripts/choose_bounded_bleed.py`` for
tfx-baseline: 6.29 mm; ``scripts/calibrate_ride_bleed.py`` for tfx-baseline-thesis: 3.35 mm): ride them
with ``--set n_c=20`` for that set-up. Closed, tfx-baseline-thesis dissipates there as a 15.7 kN*s/m linear
damper: the road's damper velocities (RMS 0.03-0.05 m/s) sit where the fitted valve law (5.3)/(5.4) acts
like a preload (sum K ~ C2 (a_v/a_t,v)^2 ~ 1/dp^2, so Q ~ dp^1.5).
"""
from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from ..analysis.characteristics import LookupTable, lut_from_model
from ..analysis.dpr import read_dpr
from ..errors import DamperlabError
from ..models import model_of
from ..outputs import note_input
from ..params import load_damper
from ..params.damper import settings_text
from ..units import parse_quantity

L_EXT_DEFAULT = 0.410        # m, Section 4.1: the damper fitting the BMW is 410 mm fully extended
X_MAX_DEFAULT = 0.078        # m, Section 4.1: 78 mm stroke

KIND_LINEAR, KIND_LUT, KIND_PHYSICAL = 0, 1, 2
#: the largest linear damping [N*s/m] a ride takes: four times the stiffest vehicle dampers (they lie within
#: 0.5-50 kN*s/m; the thesis' equivalent one is 4.34 kN*s/m, (6.21)); 2e5 N*s/m already carries the bike's static
#: load at the damper (about 7 kN on the thesis' BMW, Table 6.2 with its lever) at 35 mm/s, nearly a rigid strut,
#: and the ride's RK4 at 1 ms goes unstable on the wheel mode between 5e5 and 7e5 N*s/m (measured on the BMW,
#: class B road at 50 km/h)
D_S_MAX = 2e5

def load_ride_damper(name: str, overrides: Mapping[str, Any] | None = None):
    """The damper parameter set *name* at its own settings with *overrides* on top; returns (params, overrides).

    Parameters
    ----------
    name : str
        Name of a damper set, or its file.
    overrides : mapping, optional
        Overrides (``--set``; numbers SI, strings with units).
    """
    applied = dict(overrides or {})
    return load_damper(name, applied), applied


def _setup_text(params: Any, setup: Mapping[str, Any]) -> str:
    """The settings of *params* and the other overrides it carries, for labels (``n_c = 0 clicks, p_gas0 = 11 bar``)."""
    settings = getattr(params, "settings", {})
    return ", ".join([settings_text(params)] * bool(settings)
                     + [f"{k} = {v}" for k, v in setup.items() if k not in settings])


def stroke_of(params) -> tuple[float, float]:
    l_ext = params.L_ext if getattr(params, "L_ext", None) else L_EXT_DEFAULT
    return float(l_ext), float(params.x_max)


@dataclasses.dataclass(frozen=True)
class LinearDamper:
    """F = -d_s x': the equivalent linear damper of (6.20)-(6.21) (thesis: d_s = 4.34 kN*s/m).

    Parameters
    ----------
    d_s : float
        Equivalent linear damping [N*s/m].
    L_ext : float
        Fully extended damper length [m].
    x_max : float
        Stroke [m].
    """

    d_s: float
    L_ext: float = L_EXT_DEFAULT
    x_max: float = X_MAX_DEFAULT
    kind: ClassVar[int] = KIND_LINEAR

    def __post_init__(self) -> None:
        if not (math.isfinite(self.d_s) and self.d_s >= 0):
            raise DamperlabError(f"linear damper d_s = {self.d_s!r} N*s/m must be a finite number >= 0")
        if self.d_s > D_S_MAX:
            raise DamperlabError(f"linear damper d_s = {self.d_s:g} N*s/m is no damper: a plausible one lies within "
                                 f"0..{D_S_MAX:g} N*s/m, four times the stiffest vehicle dampers (0.5-50 kN*s/m): "
                                 "beyond it the suspension is a rigid strut, and the ride's step goes unstable near "
                                 "5e5 N*s/m")

    @property
    def label(self) -> str:
        return f"linear {self.d_s / 1e3:.3g} kN*s/m"

    @property
    def model(self) -> str:
        return "linear"

    def force(self, x, v):
        """Damper force (negative in compression) at compression x, rate v (vectorised).

        Parameters
        ----------
        x : array_like
            Damper compression [m] (unused).
        v : array_like
            Compression rate [m/s], positive in compression.
        """
        return -self.d_s * np.asarray(v, dtype=float)


@dataclasses.dataclass(frozen=True, eq=False)
class LookupDamper:
    """Force against compression velocity from a table (Section 6.2.2).

    *table* is a :class:`damperlab.analysis.characteristics.LookupTable` (v > 0 in
    compression, F negative in compression; linear between points, end slopes
    continued outside). The compiled ride evaluates the same rule
    (:func:`damperlab.vehicle.integrators.lut_eval`).

    Parameters
    ----------
    table : damperlab.analysis.LookupTable
        Force [N] against compression velocity [m/s].
    L_ext : float
        Fully extended damper length [m].
    x_max : float
        Stroke [m].
    setup : mapping
        The overrides the damper set carries (for the label).
    settings : mapping
        The adjuster positions of the damper set the table was computed at (clicks; empty for a file).
    """

    table: Any
    L_ext: float = L_EXT_DEFAULT
    x_max: float = X_MAX_DEFAULT
    setup: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    settings: Mapping[str, int] = dataclasses.field(default_factory=dict)
    kind: ClassVar[int] = KIND_LUT

    def __post_init__(self) -> None:
        if not self.table.v[0] < 0 < self.table.v[-1]:
            raise DamperlabError(f"look-up table {self.name!r}: must span rebound (v < 0) and compression "
                                 f"(v > 0); it spans {self.table.v[0]:g}..{self.table.v[-1]:g} m/s")

    @classmethod
    def from_arrays(cls, v, F, *, label: str = "table", **stroke: Any) -> LookupDamper:
        """A look-up damper from velocity and force arrays (:class:`damperlab.analysis.LookupTable`).

        Parameters
        ----------
        v : array_like
            Compression velocities [m/s], strictly increasing.
        F : array_like
            Force at each velocity [N], negative in compression.
        label : str
            Label of the table.
        stroke : Any
            ``L_ext`` [m] and ``x_max`` [m] of the damper.
        """
        return cls(LookupTable(v, F, label=label), **stroke)

    @classmethod
    def from_damper(cls, params, setup: Mapping[str, Any] | None = None, **lut_options: Any) -> LookupDamper:
        """The PVP table of a damper parameter set (Section 6.2.2: full-stroke sines 0.1 to 2.5 Hz).

        *setup*: the overrides *params* carries (for the label only).

        Parameters
        ----------
        params : DamperParams
            The damper set.
        setup : mapping, optional
            The overrides *params* carries (for the label only).
        lut_options : Any
            Options of :func:`damperlab.analysis.lut_from_model`: freqs [Hz], amplitude [m].
        """
        table = lut_from_model(params, **lut_options)
        l_ext, x_max = stroke_of(params)
        text = _setup_text(params, setup or {})
        label = f"PVP table of {params.name}" + (f", {text}" if text else "")
        return cls(LookupTable(table.v, table.F, label=label), l_ext, x_max, dict(setup or {}), params.settings)

    @property
    def v(self) -> np.ndarray:
        return np.ascontiguousarray(self.table.v)

    @property
    def F(self) -> np.ndarray:
        return np.ascontiguousarray(self.table.F)

    @property
    def name(self) -> str:
        return self.table.label or "table"

    @property
    def label(self) -> str:
        return f"look-up table ({self.name})"

    @property
    def model(self) -> str:
        return "lut"

    def force(self, x, v):
        """Damper force [N] (negative in compression) at compression rate *v*, from the table.

        Parameters
        ----------
        x : array_like
            Damper compression [m] (unused).
        v : array_like
            Compression rate [m/s], positive in compression.
        """
        return self.table.force(v)


@dataclasses.dataclass(frozen=True, eq=False)
class PhysicalDamper:
    """A physical damper model of any type (:mod:`damperlab.models`; the thesis' chapter 4 mono-tube by
    default), integrated with the vehicle.

    Parameters
    ----------
    params : DamperParams
        The damper set (any type of :mod:`damperlab.models`).
    setup : mapping
        The overrides (``--set``) *params* carries, for the labels (its settings are shown as well).
    """

    params: Any
    setup: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    kind: ClassVar[int] = KIND_PHYSICAL

    @property
    def L_ext(self) -> float:
        return stroke_of(self.params)[0]

    @property
    def x_max(self) -> float:
        return stroke_of(self.params)[1]

    @property
    def label(self) -> str:
        text = _setup_text(self.params, self.setup)
        return f"physical ({self.params.name}" + (f", {text})" if text else ")")

    @property
    def model(self) -> str:
        return "physical"

    @property
    def settings(self) -> dict[str, int]:
        """The adjuster positions the set is ridden at (clicks): :attr:`DamperParams.settings`."""
        return dict(self.params.settings)

    @property
    def damper_model(self):
        return model_of(self.params)

    def constants(self):
        """The model's constants record (:class:`damperlab.models.Constants`)."""
        return self.damper_model.constants(self.params)

    def static_state(self, x_static: float) -> tuple[float, ...]:
        """The model's states at rest at compression x_static.

        Parameters
        ----------
        x_static : float
            Static damper compression [m].
        """
        return tuple(self.damper_model.initial_state(self.constants(), x_static))

    def static_pressures(self, x_static: float) -> tuple[float, ...]:
        """The model's states at rest at compression x_static (:meth:`static_state`; SI, pressures in Pa).

        Parameters
        ----------
        x_static : float
            Static damper compression [m].
        """
        return self.static_state(x_static)

    def static_force(self, x_static: float) -> float:
        """The damper's force at rest at x_static (its preload).

        Parameters
        ----------
        x_static : float
            Static damper compression [m].
        """
        y = self.static_state(x_static)
        return float(self.damper_model.module.force(x_static, 0.0, *y, self.constants().array))


Damper = LinearDamper | LookupDamper | PhysicalDamper


def _linear(arg: str, overrides: Mapping[str, Any]) -> LinearDamper:
    if overrides:
        raise DamperlabError(f"--set {', '.join(overrides)}: a linear damper has no parameters to set")
    return LinearDamper(parse_quantity(arg, name="--damper linear", expected="damping", default_unit="Ns/m"))


#: file endings of a look-up table given as ``lut:FILE`` (what ``damperlab pvp --lut`` writes, in any of its formats)
LUT_FILE_SUFFIXES = (".csv", ".txt", ".tsv", ".xlsx", ".mat", ".parquet")


def lut_from_file(path: str | Path) -> LookupDamper:
    """The look-up damper of a table file (columns v_mps, F_N: what ``damperlab pvp --lut`` and
    :meth:`damperlab.analysis.LookupTable.to_csv` write; + compression, F negative in compression).

    The stroke comes from the sidecar's ``L_ext_m`` / ``x_max_m`` when given, else the BMW's of Section 4.1."""
    path = Path(path)
    if not path.is_file():
        raise DamperlabError(f"--damper lut:{path}: no such file (a look-up table CSV with columns v_mps, F_N, as "
                             "`damperlab pvp --lut` writes)")
    note_input(path)
    table = LookupTable.from_csv(path)
    stroke = {"L_ext": L_EXT_DEFAULT, "x_max": X_MAX_DEFAULT}
    side = path.with_name(path.name + ".json")
    if side.is_file():
        try:
            meta = json.loads(side.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            meta = {}
        for key in stroke:
            val = meta.get(f"{key}_m") if isinstance(meta, dict) else None
            if isinstance(val, (int, float)) and not isinstance(val, bool) and val > 0:
                stroke[key] = float(val)
    label = table.label if table.label and table.label != str(path) else f"file {path.name}"
    return LookupDamper(LookupTable(table.v, table.F, label=label), stroke["L_ext"], stroke["x_max"])


def _lut(arg: str, overrides: Mapping[str, Any]) -> LookupDamper:
    if Path(arg).suffix.lower() in LUT_FILE_SUFFIXES:
        if overrides:
            raise DamperlabError(f"--set {', '.join(overrides)}: a look-up table file has no parameters to set")
        return lut_from_file(arg)
    params, applied = load_ride_damper(arg, overrides)
    return LookupDamper.from_damper(params, applied)


def _dpr(arg: str, overrides: Mapping[str, Any]) -> LookupDamper:
    """A TeimOrbit damper property file (``damperlab export SET --format dpr``) as a look-up damper of the BMW's
    stroke (Section 4.1; a .dpr carries no stroke)."""
    if overrides:
        raise DamperlabError(f"--set {', '.join(overrides)}: a damper property file has no parameters to set")
    path = Path(arg)
    if not path.is_file():
        raise DamperlabError(f"--damper dpr:{path}: no such file (a TeimOrbit damper property file, as "
                             "`damperlab export SET --format dpr` writes)")
    note_input(path)
    return LookupDamper(read_dpr(path))


def _physical(arg: str, overrides: Mapping[str, Any]) -> PhysicalDamper:
    params, applied = load_ride_damper(arg, overrides)
    return PhysicalDamper(params, applied)


DAMPER_MODELS: dict[str, Callable[[str, Mapping[str, Any]], LinearDamper | LookupDamper | PhysicalDamper]] = {
    "linear": _linear, "lut": _lut, "dpr": _dpr, "physical": _physical}


def damper_from_spec(spec: str, overrides: Mapping[str, Any] | None = None) -> Damper:
    """``"linear:4340"``, ``"linear:4.34 kNs/m"``, ``"lut:tfx-baseline"``, ``"lut:FILE.csv"`` (a table that
    ``damperlab pvp --lut`` wrote), ``"dpr:FILE.dpr"`` (a TeimOrbit damper property file) or
    ``"physical:tfx-baseline"``.

    *overrides* (``--set``) are damper-parameter overrides for ``lut`` and ``physical``, applied
    on top of the set's own settings (its ``[settings]``).

    Parameters
    ----------
    spec : str
        ``MODEL:ARG``: ``linear:D_S`` (N*s/m, or with a unit), ``lut:SET`` / ``lut:FILE.csv``, ``dpr:FILE`` or
        ``physical:SET``.
    overrides : mapping, optional
        Damper-parameter overrides for ``lut`` and ``physical`` (numbers SI, strings with units).
    """
    model, sep, arg = spec.partition(":")
    if not sep or not arg.strip():
        raise DamperlabError(f"--damper {spec!r}: expected MODEL:ARG with MODEL one of {', '.join(DAMPER_MODELS)}, "
                             "e.g. linear:4340, lut:tfx-baseline, physical:tfx-baseline")
    if model not in DAMPER_MODELS:
        raise DamperlabError(f"--damper {spec!r}: model {model!r} is unknown; choose one of {', '.join(DAMPER_MODELS)}")
    return DAMPER_MODELS[model](arg.strip(), overrides or {})


__all__ = ["LinearDamper", "LookupDamper", "PhysicalDamper", "Damper", "damper_from_spec",
           "load_ride_damper",
           "DAMPER_MODELS", "KIND_LINEAR", "KIND_LUT", "KIND_PHYSICAL", "D_S_MAX"]
