"""Identify a sealed damper from its outside dimensions and a folder of dyno runs (issue 13, after Chapter 5).

Chapter 5 estimates four loss coefficients of a damper whose geometry is known (Table E.3). Here only the
type, the bore, rod, stroke and gas charge and the settings on the file names are known; the rest of the
type's parameter set is replaced by *effective* values (:mod:`damperlab.fit.effective`) fitted to the runs:

1. the runs are read with a dyno profile (:func:`damperlab.measurements.channels.load_measurement`); each run's own
   settings (gas charge, clicks) come from its metadata (:func:`damperlab.measurements.settings.params_for_run`);
   runs matching a ``hold_out`` glob never enter the fit;
2. initial guess: a lumped digressive CVP, F_d = c |v|^b per direction (b < 1: digressive), is fitted to the
   measured peak forces and to the prior model's; the prior's port diameters are scaled by the force ratio
   at the top speed to the power -1/4 (a turbulent port: dp ~ Q^2 / a^2 ~ D^-4);
3. refinement on the time-domain records: the type's physical model (its compiled RK4 kernel) driven by the
   filtered measured position, its force fitted to the filtered measured force by
   ``scipy.optimize.least_squares`` with bounds, each run weighed by 1 / (its force range * sqrt(samples)),
   so that the cost is the sum of the runs' E_NRMS^2 (5.7); several starts (the guess and random
   perturbations of it), in worker processes, their disagreement reported;
4. 95 % confidence intervals from the Jacobian (covariance s^2 tau (J^T J)^-1, tau the residuals'
   correlation time, as :mod:`damperlab.fit.perrun`); a parameter whose half-width exceeds ``HOLD_REL_CI`` of
   its value is held at its prior, reported as such, and the rest refitted; one whose half-width exceeds
   ``IDENTIFIABLE_REL_CI``, or that traded with a parameter so held, is reported as *not identifiable* with
   the parameter it trades with. The intervals hold what is held at the prior without being known (an outside
   quantity no run carries, e.g. the gas charge, :data:`NUISANCE_REL`; at one speed the valves' change with
   speed, :data:`TEMPLATE_REL`), propagated through the fitted values' shift with it (a linearised profile);
5. E_NRMS (5.7) of every run at the model's own step: training and held-out runs; without held-out runs,
   leave-one-setting-out cross-validation (each setting refitted without its runs, then predicted).

Before all this the template's inside is scaled to the bore, rod and stroke given (:mod:`damperlab.fit.scaling`),
and a dyno profile whose file-name field holds a quantity mapped to nothing is refused
(:func:`damperlab.measurements.profiles.check_quantities_mapped`). The result is written as a damper set of the type
(:func:`write_identified`) with ``[meta] identified_from``.
"""
from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import fnmatch
import json
import math
import re
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy import optimize, stats

from ..analysis.metrics import e_nrms, within_stroke
from ..errors import DamperlabError
from ..measurements.profiles import check_quantities_mapped
from .correlations import IDENTIFIABLE_REL_CI
from .effective import (
    CANDIDATES,
    MIN_SPEEDS,
    OUTSIDE_KEYS,
    TEMPERATURE_SPREAD_K,
    Candidate,
    candidates,
    has_thermal_law,
)
from .perrun import correlation_time
from .scaling import Scaled, scale_factors, scale_template

#: fewest training runs: the valves of both directions, the throttle and the gas need more than one curve
MIN_TRAINING_RUNS = 3
#: the fit runs every model at its own RK4 step (``model.dt``): a coarser step looked harmless on the bundled sets
#: without friction, but with 40 N of Coulomb friction (tanh over 1 mm/s) the twin-tube at 5e-5 s instead of
#: 1e-5 s is off by 150 N on average (measured), which the fit then absorbs into the parameters
#: position low-pass of the fit: the crank's motion holds nothing above its second harmonic (< 10 Hz)
POSITION_CUTOFF_HZ = 20.0
#: force low-pass: the thesis' 220 Hz (Section 3.4.1), at most 0.4 of the sample rate
FORCE_CUTOFF_HZ = 220.0
#: a parameter whose change by its own size (its prior, or its typical value where the prior is 0) moves the
#: forces by less than this fraction of their range (RMS over the runs) is not fitted at all; 3 N of load-cell
#: noise on a 2 kN range is 0.15 %
PRESCREEN_SENSITIVITY = 2e-3
#: a parameter whose 95 % half-width at the optimum exceeds this fraction of its value cannot be told from the
#: runs (its size is unknown): it is held at its prior and the rest refitted; between IDENTIFIABLE_REL_CI and
#: this it stays fitted, reported as not identifiable (with the parameter it trades with, where one is correlated)
HOLD_REL_CI = 0.5
#: the screening refinement (every start, all candidates) stops when a step lowers the cost by less than this
#: fraction: it only has to tell what the runs cannot identify, whose ill-conditioned directions are what make the
#: tail of a full-tolerance fit slow (measured on the emulsion mono-tube, 4 runs: 11 of 22 iterations reach within
#: 6 % of the final cost, the other 11 crawl along the unidentifiable preloads). The rest is then refined from
#: every start at :data:`FTOL` and whatever is still unidentifiable held and refitted at FTOL, so the values and
#: intervals reported are those of a converged fit (the same to 4 digits as one FTOL fit of all, in 0.57 of the time)
SCREEN_FTOL = 5e-2
#: the converged refinement's relative cost change (scipy's ftol)
FTOL = 1e-6
#: the screening's Jacobian: a forward-difference one, then up to this many Broyden (rank-one secant) updates
#: before the next forward-difference one; the screening ends on a forward-difference Jacobian (its intervals
#: decide what is held), and the converged refinement uses forward differences only
SCREEN_BROYDEN = 2
#: starts whose identifiable parameters differ by more than this fraction are reported as disagreeing
DISAGREE_REL = 0.05
#: settings the runs' metadata may hold that are the outside of the damper, not a setting
_DAMPER_META = ("damper", "D_c", "D_rod", "x_max", "serial", "damper_id")


@dataclasses.dataclass
class IdentRun:
    """One run: its file, role, settings and the filtered record the model is compared on.

    Parameters
    ----------
    file : str
        File name of the run.
    name : str
        Its stem.
    role : {"training", "held-out"}
        Whether the run enters the fit.
    settings : dict of str to float
        The run's own settings from its metadata (clicks, p_gas0 [Pa], ...).
    t : numpy.ndarray
        Sample times from the start [s].
    x : numpy.ndarray
        Filtered rod position [m].
    F : numpy.ndarray
        Filtered force [N].
    speed : float
        Peak speed |v| [m/s].
    temperature_span_K : float, optional
        Span of the recorded temperature [K].
    e_nrms : float, optional
        E_NRMS (5.7) of the identified model on the run (fraction).
    e_nrms_cv : float, optional
        E_NRMS of the leave-one-setting-out prediction (fraction).
    F_model : numpy.ndarray, optional
        The identified model's force on the run [N].
    temperature_C : float, optional
        The run's median oil temperature [degC] (None: no temperature channel).
    """
    file: str
    name: str
    role: str                        # training | held-out
    settings: dict[str, float]
    t: np.ndarray = dataclasses.field(repr=False)
    x: np.ndarray = dataclasses.field(repr=False)
    F: np.ndarray = dataclasses.field(repr=False)
    speed: float                     # peak |v| [m/s]
    temperature_span_K: float | None = None
    temperature_C: float | None = None   # the record's median temperature (None: no temperature channel)
    e_nrms: float | None = None
    e_nrms_cv: float | None = None   # leave-one-setting-out prediction
    F_model: np.ndarray | None = dataclasses.field(default=None, repr=False)

    def setting_label(self, keys: Sequence[str]) -> str:
        """The run's settings among *keys* as ``key=value`` text.

        Parameters
        ----------
        keys : sequence of str
            Setting keys.
        """
        return ", ".join(f"{k}={self.settings[k]:g}" for k in keys if k in self.settings)

    def setting_key(self, keys: Sequence[str]) -> tuple:
        """The run's settings among *keys*, as a tuple (None where missing), to group runs by setting.

        Parameters
        ----------
        keys : sequence of str
            Setting keys.
        """
        return tuple(self.settings.get(k) for k in keys)


@dataclasses.dataclass(frozen=True)
class Estimate:
    """One parameter of an identification: its value, prior, 95 % CI and status.

    Parameters
    ----------
    key : str
        The parameter key.
    group : str
        Its group (for reports).
    what : str
        What it stands for.
    value : float
        The identified (or held, or given) value (SI unit of the key).
    prior : float
        The prior's value (SI unit of the key).
    ci95 : float, optional
        Half-width of the 95 % confidence interval (SI unit of the key), widened by what is held at the prior
        without being known, taken as known to its own uncertainty (``NUISANCE_REL``, ``TEMPLATE_REL``).
    identifiable : bool
        Whether the half-width is within ``IDENTIFIABLE_REL_CI`` of the value.
    status : str
        "identified", "not identifiable" (fitted, but its interval is wider than ``IDENTIFIABLE_REL_CI``: the
        value is the one that fits, not one the runs fix), "held" or "given".
    reason : str
        Why it was held, or why it is not identifiable.
    correlated_with : str, optional
        For a parameter that is not identifiable: the parameter it trades with, a fitted one (correlation of
        magnitude ``PAIR_CORRELATION`` or more), one held because the runs cannot fix it, or an outside quantity
        held at the prior because no run carries it and --set does not give it (p_gas0 when the file names hold
        no gas charge).
    correlation_r : float, optional
        The correlation with a fitted partner at the optimum (dimensionless).
    elasticity : float, optional
        With a held outside partner q: d ln(value) / d ln(q), the runs fixed (dimensionless); the interval
        *ci95* holds q's own uncertainty through it (``NUISANCE_REL`` for an outside quantity, ``TEMPLATE_REL``
        for a candidate held at the template's value).
    """
    key: str
    group: str
    what: str
    value: float
    prior: float
    ci95: float | None
    identifiable: bool
    status: str                      # identified | not identifiable | held | given
    reason: str = ""
    correlated_with: str | None = None
    correlation_r: float | None = None
    elasticity: float | None = None

    @property
    def rel_ci(self) -> float | None:
        if self.ci95 is None or self.value == 0:
            return None
        return self.ci95 / abs(self.value)


@dataclasses.dataclass
class Identification:
    """What :func:`identify` found (see the module docstring).

    Parameters
    ----------
    type : str
        The damper type.
    prior_name : str
        Name of the prior set.
    params : DamperParams
        The identified damper set (prior + known + fitted).
    estimates : list of Estimate
        Every parameter considered: value, prior, 95 % CI, status (identified, held, given), in SI.
    held : dict of str to str
        Parameters held at their prior, with the reason.
    correlation : numpy.ndarray
        Correlation matrix of the fitted parameters and of the outside quantities held at the prior because no run
        carries them and none was given (dimensionless).
    correlation_keys : tuple of str
        The parameters of its rows and columns.
    runs : list of IdentRun
        The runs, with their role, settings and E_NRMS (5.7).
    starts : list of dict
        Cost, evaluations and values of each start.
    lumped : dict of str to dict
        The lumped digressive CVP F_d = c abs(v)^b per direction, measured and of the prior (c [N*(s/m)^b], b
        dimensionless).
    validation : str
        "held-out", "leave-one-setting-out" or "none".
    setting_keys : tuple of str
        The settings that vary between the runs.
    known : dict
        The given values (SI).
    command : str
        The command line.
    warnings : list of str
        Warnings of the identification.
    time_s : dict of str to float
        Wall time of each step [s].
    temperature : dict
        The JSON's temperature block: ``spread_K`` (the training runs' temperature span [K]), ``per_run``
        (each run modelled at its own temperature), ``threshold_K``, ``fitted`` (``["nu_2"]`` when the
        viscosity-temperature law was identified) and ``note`` (how, or why it was held at the prior).
    scaled : list of Scaled
        The template's keys scaled to the bore, rod and stroke given (:func:`damperlab.fit.scaling.scale_template`):
        the prior of everything not given; empty where the outside given is the template's.
    """
    type: str
    prior_name: str
    params: Any = dataclasses.field(repr=False)       # the identified damper set (prior + known + fitted)
    estimates: list[Estimate]
    held: dict[str, str]
    correlation: np.ndarray = dataclasses.field(repr=False)
    correlation_keys: tuple[str, ...]
    runs: list[IdentRun]
    starts: list[dict[str, Any]]
    lumped: dict[str, dict[str, float]]
    validation: str                                    # held-out | leave-one-setting-out | none
    setting_keys: tuple[str, ...]
    known: dict[str, Any]
    command: str
    warnings: list[str]
    time_s: dict[str, float]
    temperature: dict[str, Any] = dataclasses.field(default_factory=dict)
    scaled: list[Scaled] = dataclasses.field(default_factory=list)

    def training(self) -> list[IdentRun]:
        return [r for r in self.runs if r.role == "training"]

    def held_out(self) -> list[IdentRun]:
        return [r for r in self.runs if r.role == "held-out"]

    def summary(self) -> dict[str, Any]:
        def agg(vals):
            vals = [v for v in vals if v is not None]
            return max(vals) if vals else None
        return {
            "type": self.type, "prior": self.prior_name, "known": {k: str(v) for k, v in self.known.items()},
            "validation": self.validation,
            "runs": [{"file": r.file, "role": r.role, "e_nrms": r.e_nrms, "e_nrms_cv": r.e_nrms_cv,
                      "speed_mps": r.speed, "settings": r.settings, "temperature_C": r.temperature_C}
                     for r in self.runs],
            "e_nrms_training_max": agg(r.e_nrms for r in self.training()),
            "e_nrms_held_out_max": agg(r.e_nrms for r in self.held_out()),
            "e_nrms_cv_max": agg(r.e_nrms_cv for r in self.runs),
            "parameters": {e.key: {"value": e.value, "prior": e.prior, "ci95": e.ci95, "rel_ci95": e.rel_ci,
                                   "identifiable": e.identifiable, "status": e.status, "group": e.group,
                                   "what": e.what, "reason": e.reason, "correlated_with": e.correlated_with,
                                   "correlation_r": e.correlation_r, "elasticity": e.elasticity}
                           for e in self.estimates},
            "held_at_prior": self.held,
            "correlation": {"keys": list(self.correlation_keys),
                            "matrix": [[float(v) for v in row] for row in self.correlation]},
            "starts": self.starts, "lumped_cvp": self.lumped, "warnings": self.warnings, "time_s": self.time_s,
            "temperature": self.temperature,
            "scaled_template": {sc.key: {"template": sc.template, "value": sc.value, "factor": sc.factor,
                                         "rule": sc.rule} for sc in self.scaled},
        }


# ----------------------------------------------------------------------------- reading and checking the runs

def _stem(name: str, profile) -> str:
    """The part of a file name that names the damper: the name with its setting fields taken out."""
    stem = Path(name).name
    for suffix in (".gz", ".csv", ".CSV", ".txt", ".xlsx", ".mat", ".h5", ".parquet"):
        if stem.endswith(suffix):
            stem = stem[: -len(suffix)]
    if profile is not None and profile.regex() is not None:
        m = profile.regex().match(stem)
        if m:
            return profile.pattern
    return re.sub(r"\d+(?:[.p]\d+)?", "#", stem)


def _files(inputs: Sequence[str | Path], profile) -> list[Path]:
    from ..measurements.readers import ALL_SUFFIXES
    out: list[Path] = []
    for item in inputs:
        p = Path(item)
        if p.is_dir():
            pattern = profile.glob if profile is not None else "*"
            found = sorted(f for f in p.glob(pattern) if f.is_file() and not f.name.startswith(".")
                           and Path(f.name[:-3] if f.name.lower().endswith(".gz") else f.name).suffix.lower()
                           in ALL_SUFFIXES and not f.name.lower().endswith(".json"))
            if not found:
                raise DamperlabError(f"{p}: the folder holds no run files ({', '.join(ALL_SUFFIXES)})")
            out += found
        elif p.is_file():
            out.append(p)
        else:
            raise DamperlabError(f"{p}: no such file or folder")
    seen: set[str] = set()
    unique = []
    for f in out:
        if str(f.resolve()) not in seen:
            seen.add(str(f.resolve()))
            unique.append(f)
    return unique


def _roles(files: Sequence[Path], hold_out: Sequence[str]) -> list[str]:
    if not hold_out:
        return ["training"] * len(files)
    roles = ["training"] * len(files)
    for pat in hold_out:
        hits = [i for i, f in enumerate(files) if fnmatch.fnmatch(f.name, pat) or fnmatch.fnmatch(str(f), pat)]
        if not hits:
            raise DamperlabError(f"--hold-out {pat!r} matches none of the {len(files)} runs (it is a glob on the "
                                 f"file name, e.g. '*_s5.5_*'); first run: {files[0].name}")
        for i in hits:
            roles[i] = "held-out"
    if all(r == "held-out" for r in roles):
        raise DamperlabError(f"--hold-out {' '.join(hold_out)} matches every one of the {len(files)} runs; "
                             "nothing is left to fit (hold out some, not all)")
    return roles


def _check_same_damper(files: Sequence[Path], metas: Sequence[Mapping[str, Any]], profile) -> None:
    stems: dict[str, list[str]] = {}
    for f in files:
        stems.setdefault(_stem(f.name, profile), []).append(f.name)
    if len(stems) > 1:
        (a, fa), (b, fb) = list(stems.items())[:2]
        raise DamperlabError(f"the runs belong to different dampers: file names {fa[0]} and {fb[0]} have different "
                             f"stems ({a!r} and {b!r}, the numbers taken out); identify one damper per call")
    for key in _DAMPER_META:
        vals = {str(m[key]).strip(): f.name for f, m in zip(files, metas, strict=True) if key in m}
        if len(vals) > 1:
            (va, file_a), (vb, file_b) = list(vals.items())[:2]
            raise DamperlabError(f"the runs belong to different dampers: metadata {key} is {va!r} in {file_a} and "
                                 f"{vb!r} in {file_b}; identify one damper per call")


#: peak speeds closer than this fraction are one speed (the crank's ripple and wander move a run's peak speed by
#: about 1 %; a dyno's speed steps are 20 % or more)
SPEED_REL = 0.05


def _distinct(speeds) -> list[float]:
    """The distinct values of *speeds*: sorted, each more than SPEED_REL above the last one kept."""
    out: list[float] = []
    for v in sorted(speeds):
        if not out or v > out[-1] * (1.0 + SPEED_REL):
            out.append(v)
    return out


def _peak_speed(t: np.ndarray, x: np.ndarray) -> float:
    v = np.gradient(x, t)
    return float(np.percentile(np.abs(v), 99))


def prior_set(type_name: str, prior: str | Path | None = None):
    """The damper set the type's unidentified keys are held at: *prior*, else the type's bundled set.

    For the emulsion mono-tube the bounded orifice-gap set is preferred (the natural law for a sealed
    damper: physically bounded, its constants textbook values rather than fitted correlations).

    Parameters
    ----------
    type_name : str
        The damper type.
    prior : str or pathlib.Path, optional
        A damper set of that type (None: the type's bundled set).
    """
    from ..models import get_model
    from ..params import load_damper
    from ..params.loader import damper_type, list_dampers
    get_model(type_name)
    if prior is not None:
        p = load_damper(prior)
        if p.type != type_name:
            raise DamperlabError(f"--prior {prior}: a {p.type} set, but --type is {type_name}")
        return p
    names = [n for n in list_dampers() if damper_type(n) == type_name]
    if not names:
        raise DamperlabError(f"damper type {type_name!r} has no bundled set to hold its unidentified keys at; "
                             "give one with --prior")
    sets = [load_damper(n) for n in names]
    bounded = [s for s in sets if str(getattr(s, "loss_model", "")) == "orifice-gap"]
    return (bounded or sets)[0]


def known_from_file(path: str | Path, type_name: str) -> dict[str, Any]:
    """The keys of a partial damper set (``--set known.toml``): what is known of the damper, in SI.

    The file has the layout of a damper set, ``[parameters]`` with any keys of the type (``D_c = { value = 46,
    unit = "mm", source = "..." }``; the source may be left out, and ``D_c = "46 mm"`` is accepted as in
    ``--set``) and an optional ``[meta]`` whose ``type``, if given, must be *type_name*. Every value is checked
    as a set's would be; anything else is refused in one line naming the file.

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file.
    type_name : str
        The damper type being identified (``--type``).
    """
    from ..models import get_model
    from ..params.schemas import schema_for
    from ..params.tomlfile import read_toml
    from ..params.values import choice_index, coerce_value, value_from_entry
    get_model(type_name)
    p = Path(path)
    label = f"--set {p}"
    if not p.is_file():
        raise DamperlabError(f"{label}: no such file (a partial damper set is a TOML file with a [parameters] "
                             "table; or give KEY=VALUE)")
    doc = read_toml(p, label, "partial damper set")
    unknown = set(doc) - {"meta", "parameters"}
    if unknown:
        raise DamperlabError(f"{label}: unknown tables {sorted(unknown)}; a partial damper set holds [parameters] "
                             "(and [meta])")
    meta = doc.get("meta", {})
    if not isinstance(meta, Mapping):
        raise DamperlabError(f"{label}: 'meta' must be a table")
    if "type" in meta and meta["type"] != type_name:
        raise DamperlabError(f"{label}: [meta] type = {meta['type']!r}, but --type is {type_name}")
    raw = doc.get("parameters")
    if not isinstance(raw, Mapping) or not raw:
        raise DamperlabError(f"{label}: no [parameters] table with at least one key (e.g. D_c = {{ value = 46, "
                             "unit = \"mm\" }})")
    keys = schema_for(type_name).by_name
    out: dict[str, Any] = {}
    for k, entry in raw.items():
        key = keys.get(k)
        if key is None:
            raise DamperlabError(f"{label}: parameter {k!r} is unknown to a {type_name} damper; known keys: "
                                 f"{', '.join(keys)}")
        if isinstance(entry, str) and not key.choices:
            out[k] = coerce_value(key, entry, f"{label}: {k}")
        elif isinstance(entry, str):
            out[k] = choice_index(key, entry, f"{label}")
        else:
            if isinstance(entry, Mapping) and not entry.get("source"):
                entry = {**entry, "source": f"given in {p.name}"}
            out[k] = value_from_entry(key, entry, label)[0]
    return out


def parse_known(items: Sequence[str], type_name: str) -> dict[str, Any]:
    """The ``--set`` items: ``KEY=VALUE`` (as every command's ``--set``) or a partial damper set's file
    (:func:`known_from_file`); a key given twice, in either form, is refused.

    Parameters
    ----------
    items : sequence of str
        The ``--set`` values.
    type_name : str
        The damper type being identified (``--type``).
    """
    from ..params import parse_set_option
    out: dict[str, Any] = {}
    pairs: list[str] = []
    for item in items:
        if "=" not in item:
            for k, v in known_from_file(item, type_name).items():
                if k in out:
                    raise DamperlabError(f"--set {item}: {k} is given twice (also in an earlier --set file)")
                out[k] = v
        else:
            pairs.append(item)
    for k, v in parse_set_option(pairs).items():
        if k in out:
            raise DamperlabError(f"--set {k}={v}: {k} is also given in a --set file; give each key once")
        out[k] = v
    return out


# ----------------------------------------------------------------------------- the model on one run

class _Sim:
    """The type's compiled RK4 kernel driven by one run's position, prepared once."""

    def __init__(self, model, t: np.ndarray, x: np.ndarray, dt_max: float, label: str):
        from ..excitation import Trajectory
        from ..solve.kernels import solver_kernels
        self.model = model
        fs_dt = float(t[-1] - t[0]) / (t.size - 1)
        self.every = max(1, int(math.ceil(fs_dt / dt_max - 1e-9)))
        self.dt = fs_dt / self.every
        self.nsteps = (t.size - 1) * self.every
        self.kernels = solver_kernels(model)
        self.cp = Trajectory(t - t[0], x, label=label).compiled()
        self.x0 = max(float(x[0]), 0.0)
        self.out = np.zeros((t.size, len(model.columns)))
        self.cav = np.zeros(3)
        self.F_col = model.columns.index("F_N")

    def force(self, const) -> np.ndarray | None:
        from ..solve.kernels import NONFINITE
        y0 = np.array(self.model.initial_state(const, self.x0), dtype=float)
        self.cav[:] = (-1.0, 0.0, 0.0)
        status, rows, _ = self.kernels.rk4_kernel(const.array, self.cp.kind, self.cp.prm, self.cp.breaks,
                                                  self.cp.coefs, self.dt, self.nsteps, self.every, y0, self.out,
                                                  self.cav)
        if status == NONFINITE or rows < self.out.shape[0]:
            return None
        return self.out[:, self.F_col].copy()


@dataclasses.dataclass
class _Problem:
    """Everything a worker needs to evaluate the cost (picklable)."""
    base: Any
    keys: tuple[str, ...]
    scales: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    runs: list[tuple[str, dict[str, float], np.ndarray, np.ndarray, np.ndarray, float | None]]  # ..., F, T [degC]
    dt_max: float

    def values(self, u: np.ndarray) -> dict[str, float]:
        return {k: float(v) for k, v in zip(self.keys, np.asarray(u) * self.scales, strict=True)}


class _Evaluator:
    def __init__(self, problem: _Problem):
        from ..models import model_of
        self.problem = problem
        self.model = model_of(problem.base)
        self.sims = [_Sim(self.model, t, x, problem.dt_max, name) for name, _, t, x, _, _ in problem.runs]
        self.weights = [1.0 / (max(float(np.ptp(F)), 1e-9) * math.sqrt(F.size)) for *_, F, _ in problem.runs]
        self.n_eval = 0
        self._last: tuple[np.ndarray, np.ndarray] | None = None
        self.jac0: tuple[np.ndarray, np.ndarray] | None = None     # (u, J) a caller already has: used once
        self.broyden = 0               # Broyden updates allowed between forward-difference Jacobians
        self._J: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None   # (u, r, J) of the last Jacobian
        self._n_broyden = 0
        self.jac_exact = False         # whether the last Jacobian is a forward-difference one (not a secant update)

    def params(self, u: np.ndarray, settings: Mapping[str, float] | None = None):
        vals = self.problem.values(u)
        vals.update(settings or {})
        return self.problem.base.replace(**vals)

    def forces(self, u: np.ndarray) -> list[np.ndarray | None]:
        out = []
        vals = self.problem.values(u)
        for (_, settings, *_, T), sim in zip(self.problem.runs, self.sims, strict=True):
            try:
                p = run_params(self.problem.base.replace(**vals, **settings), T)
                out.append(sim.force(self.model.constants(p)))
            except DamperlabError:
                out.append(None)          # a parameter combination the set's rules refuse: a poor point
        self.n_eval += 1
        return out

    def residual(self, u: np.ndarray) -> np.ndarray:
        parts = []
        for (_, _, _, _, F, _), w, Fm in zip(self.problem.runs, self.weights, self.forces(u), strict=True):
            parts.append(np.full(F.size, w * float(np.ptp(F))) if Fm is None else (Fm - F) * w)
        r = np.concatenate(parts)
        self._last = (np.array(u, dtype=float), r)
        return r

    def jac(self, u: np.ndarray) -> np.ndarray:
        """The forward-difference Jacobian at *u* (relative step 1e-3): the one the caller gave for this *u*
        (:attr:`jac0`, used once), else from the residual just evaluated at *u* (least_squares evaluates the
        residual at a point before it asks for the Jacobian there) plus one residual per parameter."""
        u = np.array(u, dtype=float)
        if self._last is not None and np.array_equal(self._last[0], u):
            r0 = self._last[1]
        else:
            r0 = self.residual(u)
        if self.jac0 is not None and np.max(np.abs(self.jac0[0] - u), initial=0.0) <= 1e-9:
            J, self._n_broyden = self.jac0[1], 0
            self.jac0 = None
        elif self.broyden and self._J is not None and self._n_broyden < self.broyden:
            u1, r1, J1 = self._J           # Broyden's update: J s = the residual's change along the step s
            step = u - u1
            ss = float(step @ step)
            J = J1 + np.outer(r0 - r1 - J1 @ step, step / ss) if ss > 0 else J1
            self._n_broyden += 1
        else:
            J, self._n_broyden = _jacobian(self, u, r0), 0
        self.jac_exact = self._n_broyden == 0
        self._J = (u, r0, J)
        return J


def _solve(problem: _Problem, u0: np.ndarray, max_nfev: int, ftol: float = FTOL,
           jac0: np.ndarray | None = None, broyden: int = 0) -> dict[str, Any]:
    """Bounded least squares (trf) from *u0*; *jac0*: the Jacobian at *u0* when the caller has it (saves one
    evaluation per parameter); *broyden*: secant updates between forward-difference Jacobians. The returned
    Jacobian is a forward-difference one at the solution whatever it is; where secant updates were used and
    *ftol* asks for convergence, the solution is checked with it: a Gauss-Newton step on the parameters off
    their bounds that would still lower the cost by more than GN_CHECK of it restarts the fit from there
    with forward differences only (a secant Jacobian may stop the optimiser short)."""
    ev = _Evaluator(problem)
    ev.broyden = broyden
    t0 = time.perf_counter()
    if jac0 is not None:
        ev.jac0 = (np.array(u0, dtype=float), jac0)
    u0 = np.clip(u0, problem.lo + 1e-12, problem.hi - 1e-12)
    nfev_left = max_nfev
    while True:
        sol = optimize.least_squares(ev.residual, u0, jac=ev.jac, bounds=(problem.lo, problem.hi), x_scale="jac",
                                     xtol=1e-5, ftol=ftol, gtol=1e-8, max_nfev=nfev_left, method="trf")
        jac = sol.jac
        if not (ev.jac_exact and ev._J is not None and np.array_equal(ev._J[0], sol.x)):
            jac = _jacobian(ev, np.array(sol.x, dtype=float), sol.fun)
        nfev_left -= int(sol.nfev)
        if not ev.broyden or ftol > FTOL or nfev_left < 5 or _gn_gain(problem, sol.x, jac, sol.fun) <= GN_CHECK:
            break
        ev.broyden = 0                 # not converged on the secant Jacobian: go on with forward differences
        ev.jac0 = (np.array(sol.x, dtype=float), jac)
        u0 = sol.x
    return {"u": sol.x, "cost": float(sol.cost), "jac": jac, "fun": sol.fun, "nfev": int(ev.n_eval),
            "status": int(sol.status), "time_s": time.perf_counter() - t0}


#: a converged fit: the Gauss-Newton step (forward-difference Jacobian, parameters off their bounds) would lower
#: the cost by at most this fraction of it
GN_CHECK = 1e-4


def _gn_gain(problem: _Problem, u: np.ndarray, J: np.ndarray, r: np.ndarray) -> float:
    """The fraction of the cost 0.5 |r|^2 a Gauss-Newton step on the parameters off their bounds would remove."""
    free = ~((u <= problem.lo * 1.001 + 1e-12) | (u >= problem.hi * 0.999))
    cost = 0.5 * float(r @ r)
    if not free.any() or cost <= 0:
        return 0.0
    Jf = J[:, free]
    du, *_ = np.linalg.lstsq(Jf, -r, rcond=None)
    return 0.5 * float(np.sum((Jf @ du) ** 2)) / cost


def _jacobian(ev: _Evaluator, u: np.ndarray, r0: np.ndarray, columns: Sequence[int] | None = None) -> np.ndarray:
    """Forward differences of the residual at *u* (relative step 1e-3): every column, or those of *columns*."""
    cols = list(range(u.size)) if columns is None else list(columns)
    J = np.empty((r0.size, len(cols)))
    for n, i in enumerate(cols):
        h = 1e-3 * max(abs(u[i]), 1e-2)
        up = u.copy()
        up[i] = min(u[i] + h, ev.problem.hi[i]) if u[i] + h <= ev.problem.hi[i] else u[i] - h
        J[:, n] = (ev.residual(up) - r0) / (up[i] - u[i])
    return J


def _intervals(problem: _Problem, u: np.ndarray, J: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(95 % half-widths in SI, correlation matrix) from the Jacobian at *u* (see the module docstring)."""
    n, k = r.size, u.size
    taus = []
    pos = 0
    for *_, F, _ in problem.runs:
        taus.append(correlation_time(r[pos:pos + F.size]))
        pos += F.size
    tau = float(np.mean(taus)) if taus else 1.0
    s2 = float(r @ r) / max(n - k, 1)
    JtJ = J.T @ J
    w, V = np.linalg.eigh(JtJ)
    w = np.maximum(w, max(float(w.max()), 1e-300) * 1e-14)
    cov = s2 * tau * (V / w) @ V.T
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    corr = cov / np.outer(np.where(sd > 0, sd, 1.0), np.where(sd > 0, sd, 1.0))
    t = stats.t.ppf(0.975, max(n / tau - k, 1.0))
    return t * sd * problem.scales, corr


# ----------------------------------------------------------------------------- lumped digressive initial guess

def _peaks(t: np.ndarray, x: np.ndarray, F: np.ndarray) -> tuple[float, float, float]:
    """(peak speed, damping force at the compression peak, at the rebound peak) [N]: F minus the static force."""
    v = np.gradient(x, t)
    vmax = float(np.percentile(np.abs(v), 99))
    comp, reb, rest = v > 0.9 * vmax, v < -0.9 * vmax, np.abs(v) < 0.05 * vmax
    F_static = float(np.median(F[rest])) if rest.any() else 0.0
    fc = float(np.median(F[comp])) - F_static if comp.any() else 0.0
    fr = float(np.median(F[reb])) - F_static if reb.any() else 0.0
    return vmax, fc, fr


def lumped_cvp(speeds: Sequence[float], forces: Sequence[float]) -> dict[str, float]:
    """F_d = c |v|^b fitted to (speed, damping force) pairs in logs: the lumped digressive CVP (b < 1).

    Parameters
    ----------
    speeds : sequence of float
        Speeds |v| [m/s].
    forces : sequence of float
        Damping forces at those speeds [N].

    Returns
    -------
    dict of str to float
        ``c`` [N*(s/m)^b] and ``b`` (dimensionless).
    """
    v = np.abs(np.asarray(speeds, float))
    f = np.abs(np.asarray(forces, float))
    ok = (v > 0) & (f > 0)
    if ok.sum() < 2 or np.ptp(np.log(v[ok])) <= 0:
        return {"c": float(np.median(f[ok]) / np.median(v[ok])) if ok.any() else 0.0, "b": 1.0}
    b, lnc = np.polyfit(np.log(v[ok]), np.log(f[ok]), 1)
    return {"c": float(math.exp(lnc)), "b": float(b)}


def _initial_guess(ev: _Evaluator, free: Sequence[Candidate], runs: Sequence[IdentRun]
                   ) -> tuple[np.ndarray, dict[str, dict[str, float]]]:
    # a parameter whose prior is 0 (no friction, no preload) starts at half its typical value, inside its bounds
    u = np.array([c.prior / c.scale if c.prior > 0 else 0.5 for c in free])
    Fp = ev.forces(u)
    meas = [_peaks(r.t, r.x, r.F) for r in runs]
    model = [_peaks(r.t, r.x, f) if f is not None else (m[0], math.nan, math.nan) for r, f, m in zip(runs, Fp, meas,
                                                                                                     strict=True)]
    lumped: dict[str, dict[str, float]] = {}
    v_top = max(m[0] for m in meas)
    for d, i, key in (("compression", 1, "D_wp"), ("rebound", 2, "D_wp_r")):
        lm = lumped_cvp([m[0] for m in meas], [m[i] for m in meas])
        lp = lumped_cvp([m[0] for m in model], [m[i] for m in model])
        lumped[d] = {"c_measured": lm["c"], "b_measured": lm["b"], "c_prior": lp["c"], "b_prior": lp["b"]}
        fm, fp = lm["c"] * v_top ** lm["b"], lp["c"] * v_top ** lp["b"]
        names = [c.key for c in free]
        if key in names and fm > 0 and fp > 0 and math.isfinite(fp):
            j = names.index(key)
            u[j] = float(np.clip(u[j] * (fp / fm) ** 0.25, ev.problem.lo[j] * 1.01, ev.problem.hi[j] * 0.99))
            lumped[d]["port_scale"] = float((fp / fm) ** 0.25)
    return u, lumped


# ----------------------------------------------------------------------------- the identification

def _map(tasks: list[tuple], workers: int) -> list[dict[str, Any]]:
    if workers <= 1 or len(tasks) <= 1:
        return [_solve(*t) for t in tasks]
    with cf.ProcessPoolExecutor(max_workers=min(workers, len(tasks))) as pool:
        return list(pool.map(_solve, *zip(*tasks, strict=True)))


def read_runs(inputs: Sequence[str | Path], *, profile=None, hold_out: Sequence[str] = (),
              read_options=None) -> tuple[list[Path], list[Any], list[str]]:
    """(files, measurements, roles) of the inputs, checked to be one damper's runs (bad input: one line).

    Parameters
    ----------
    inputs : sequence of str or pathlib.Path
        Run files or folders of runs.
    profile : str or Profile, optional
        The dyno profile the runs are read with.
    hold_out : sequence of str
        Globs on the file names of the held-out runs.
    read_options : damperlab.measurements.channels.ReadOptions, optional
        How to read the runs (the profile is added when it has none).
    """
    from ..measurements.channels import ReadOptions, load_measurement
    from ..measurements.profiles import load_profile
    prof = load_profile(profile)
    opts = read_options if read_options is not None else ReadOptions(profile=prof)
    if read_options is not None and prof is not None and read_options.profile is None:
        opts = dataclasses.replace(read_options, profile=prof)
    # a file-name field holding a quantity (the gas charge) that the profile maps to nothing would leave the prior's
    # value in the model and the fit would absorb the difference (issue 27: L_gas0 25 % off, "identified")
    check_quantities_mapped(opts.profile, "identify")
    files = _files(inputs, opts.profile)
    roles = _roles(files, hold_out)
    ms = [load_measurement(f, opts) for f in files]
    _check_same_damper(files, [m.metadata for m in ms], opts.profile)
    return files, ms, roles


def identify(inputs: Sequence[str | Path], type_name: str, *, profile=None, known: Mapping[str, Any] | None = None,
             hold_out: Sequence[str] = (), workers: int = 1, starts: int = 3, prior: str | Path | None = None,
             command: str = "", max_nfev: int = 40, cross_validate: bool = True, read_options=None,
             seed: int = 0, progress=None) -> Identification:
    """Identify a damper of *type_name* from the runs in *inputs* (files or folders); see the module docstring.

    *known* are the ``--set`` values (the outside: bore D_c, rod D_rod, stroke x_max, gas charge p_gas0, or
    any other key); *prior* the set the keys that are not fitted are held at (default: the type's bundled
    set, :func:`prior_set`). *progress*: a callable taking a line of text, or None.

    Parameters
    ----------
    inputs : sequence of str or pathlib.Path
        Run files or folders of runs.
    type_name : str
        The damper type (e.g. "monotube-emulsion").
    profile : str or Profile, optional
        The dyno profile the runs are read with.
    known : mapping, optional
        The ``--set`` values: bore D_c [m], rod D_rod [m], stroke x_max [m], gas charge p_gas0 [Pa], or any other
        key (in SI).
    hold_out : sequence of str
        Globs on the file names of runs kept out of the fit (held-out validation).
    workers : int
        Worker processes for the starts.
    starts : int
        Starts of the refinement (the guess and random perturbations of it).
    prior : str or pathlib.Path, optional
        The set the keys that are not fitted are held at (None: the type's bundled set).
    command : str
        The command line, recorded in the result.
    max_nfev : int
        Most function evaluations of each start's least-squares refinement.
    cross_validate : bool
        Without held-out runs, run leave-one-setting-out cross-validation.
    read_options : damperlab.measurements.channels.ReadOptions, optional
        How to read the runs (columns, signs); the profile is added.
    seed : int
        Seed of the random starts.
    progress : callable, optional
        Called with a line of text at each step, or None.
    """
    from ..measurements.filtering import lowpass
    from ..measurements.settings import SettingsLog, params_for_run
    from ..models import get_model
    from ..params.loader import apply_overrides

    say = progress or (lambda _text: None)
    t_start = time.perf_counter()
    model = get_model(type_name)
    known = dict(known or {})
    template = prior_set(type_name, prior)
    prior_name = template.name
    # the template's inside follows the bore, rod and stroke given (geometric similarity, fit/scaling.py): a 46 mm
    # template's 30 mm shim does not fit a 25 mm bore (issue 27, finding 10)
    base, scaled = scale_template(template, known)
    if known:
        base = apply_overrides(base, known)
    files, ms, roles = read_runs(inputs, profile=profile, hold_out=hold_out, read_options=read_options)
    n_train = roles.count("training")
    if n_train < MIN_TRAINING_RUNS:
        raise DamperlabError(f"{n_train} training run(s) ({len(files)} read, {len(files) - n_train} held out); "
                             f"identifying a {type_name} needs at least {MIN_TRAINING_RUNS} (several speeds and "
                             "settings)")
    log = SettingsLog()
    runs: list[IdentRun] = []
    for f, m, role in zip(files, ms, roles, strict=True):
        _, settings = params_for_run(base, m, known, log)
        fs = m.sample_rate
        F = lowpass(m.F, fs, min(FORCE_CUTOFF_HZ, 0.4 * fs))
        x = lowpass(m.x, fs, min(POSITION_CUTOFF_HZ, 0.2 * fs))
        x, warn = within_stroke(x, base.x_max, f"run {f.name}")
        log.warnings.extend(warn)
        t = np.asarray(m.t, float) - float(m.t[0])
        temp = m.channels.get("temperature_C") if m.channels else None
        span = T_run = None
        if temp is not None and len(temp) and bool(np.all(np.isfinite(temp))):
            span, T_run = float(np.ptp(temp)), float(np.median(temp))
        runs.append(IdentRun(f.name, f.stem, role, {k: float(v) for k, v in settings.items()}, t, x, np.asarray(F),
                             _peak_speed(t, x), span, T_run))
    train = [r for r in runs if r.role == "training"]
    # fewer than MIN_SPEEDS speeds (one speed, several gas charges): what the runs can fix is identified, the
    # valves' change with speed held at the (scaled) prior and said so (issue 27), not refused
    n_speeds = len(_distinct(r.speed for r in train))
    setting_keys = tuple(k for k in model.settings if any(k in r.settings for r in runs))
    varied = {k: len({r.settings.get(k, getattr(base, k, None)) for r in train}) for k in model.settings}
    derived = model.derived(base, model.constants(base)) if model.derived else {}
    # where the training runs' temperatures vary, every run is modelled at its own (median) temperature and the
    # viscosity's temperature coefficient is a candidate; otherwise the set's one viscosity, the law held
    temps = [r.temperature_C for r in train]
    t_spread = (max(temps) - min(temps)) if temps and all(T is not None for T in temps) else None  # type: ignore
    thermal = t_spread is not None and t_spread >= TEMPERATURE_SPREAD_K and has_thermal_law(base)
    free, held = candidates(base, varied, tuple(known), derived, t_spread, n_speeds)
    if not free:
        raise DamperlabError(f"damper type {type_name} has no effective parameter the runs could constrain: none of "
                             f"{', '.join(c.key for c in CANDIDATES)} is a free key of it (held or given: "
                             f"{', '.join(sorted(held)) or 'none'})")
    warnings: list[str] = list(log.warnings)
    missing_outside = [k for k in OUTSIDE_KEYS if k not in known and k != "p_gas0"]
    if missing_outside:
        warnings.append(f"outside dimensions not given with --set: {', '.join(missing_outside)}; the prior "
                        f"{prior_name}'s values are used")
    if scaled:
        sf = scale_factors(template, known)
        warnings.append(f"the template {prior_name}'s inside is scaled to the outside given (bore x{sf['s']:.3g}, rod "
                        f"x{sf['s_r']:.3g}, stroke x{sf['s_x']:.3g}; {len(scaled)} keys, geometric similarity, "
                        "fit/scaling.py): what the runs cannot fix is held at those values")
    if n_speeds < MIN_SPEEDS:
        warnings.append(f"the training runs cover {n_speeds} peak speed(s): the valves' change with speed (stack "
                        f"stiffness, preload, blow-off) is held at the prior; runs at {MIN_SPEEDS} or more speeds fit it")
    if not any("p_gas0" in r.settings for r in runs) and "p_gas0" not in known:
        warnings.append(f"no gas charge on the runs or in --set; the prior {prior_name}'s p_gas0 is used")

    problem = _Problem(base, tuple(c.key for c in free), np.array([c.scale for c in free]),
                       np.array([c.lo / c.scale for c in free]), np.array([c.hi / c.scale for c in free]),
                       [_run_tuple(r, thermal) for r in train], model.dt)
    ev = _Evaluator(problem)
    times: dict[str, float] = {}
    say(f"initial guess: lumped digressive CVP on {len(train)} training runs")
    u0, lumped = _initial_guess(ev, free, train)
    # pre-screen: what the runs cannot see at all is held before the refinement: a parameter whose change by
    # its own size moves the forces by less than PRESCREEN_SENSITIVITY of their range (RMS over the runs)
    r0 = ev.residual(u0)
    J0 = _jacobian(ev, u0, r0)           # also the screening's first Jacobian (start 0 begins at u0)
    sens = np.sqrt(np.sum(J0 ** 2, axis=0) / max(len(train), 1))
    keep = []
    for j, c in enumerate(free):
        if not math.isfinite(sens[j]) or sens[j] < PRESCREEN_SENSITIVITY:
            held[c.key] = (f"the runs do not see it: changing it by its own size moves the forces by "
                           f"{sens[j]:.2%} of their range")
        else:
            keep.append(j)
    if not keep:
        raise DamperlabError(f"the runs cannot constrain any parameter of the {type_name} type "
                             f"({', '.join(c.key for c in free)}): changing each by its own size moves the "
                             f"forces by less than {PRESCREEN_SENSITIVITY:.1%} of their range; run more speeds "
                             "and settings, with a larger stroke")
    times["guess_s"] = time.perf_counter() - t_start
    free = [free[j] for j in keep]
    problem = _restrict(problem, keep)
    u0 = u0[keep]
    rng = np.random.default_rng(seed)
    starts_u = [u0] + [np.clip(u0 * np.exp(0.3 * rng.standard_normal(u0.size)), problem.lo * 1.01,
                               problem.hi * 0.99) for _ in range(max(starts, 1) - 1)]
    say(f"screening: {len(free)} parameters, {len(starts_u)} start(s), {len(train)} runs")
    t1 = time.perf_counter()
    # 1. screening: every start, every candidate, to SCREEN_FTOL; what its intervals show unidentifiable is held
    sols = _map([(problem, s, max_nfev, SCREEN_FTOL, J0[:, keep] if i == 0 else None, SCREEN_BROYDEN)
                 for i, s in enumerate(starts_u)], workers)
    best = int(np.argmin([s["cost"] for s in sols]))
    nfev = [s["nfev"] for s in sols]
    u, J, r = sols[best]["u"], sols[best]["jac"], sols[best]["fun"]
    # 2. every start refined on what stays to FTOL (a converged fit: the values and intervals reported)
    keep = list(range(len(free)))
    pairs: dict[str, tuple[str, float]] = {}     # fitted key -> (the held key it traded with, their correlation)
    for round_ in range(4):
        ci, corr = _intervals(problem, u, J, r)
        bad = []
        for j, c in enumerate(free):
            val = u[j] * c.scale
            on_bound = u[j] <= problem.lo[j] * 1.001 + 1e-12 or u[j] >= problem.hi[j] * 0.999
            if val == 0 or ci[j] / abs(val) > HOLD_REL_CI or on_bound:
                bad.append(j)
        say("intervals: " + ", ".join(f"{c.key}={u[j] * c.scale:.4g}+-{ci[j] / max(abs(u[j] * c.scale), 1e-300):.1%}"
                                      for j, c in enumerate(free)))
        if len(bad) == len(free):
            bad = []                   # nothing is identifiable: all stay fitted, reported as not identifiable
        if round_ == 0:
            _hold(held, free, problem, u, ci, bad)
            _held_pairs(pairs, free, corr, bad)
            keep = [j for j in range(len(free)) if j not in bad]
            free = [free[j] for j in keep]
            problem = _restrict(problem, keep)
            say(f"refinement: {len(free)} parameters, {len(sols)} start(s)")
            sols = _map([(problem, s["u"][keep], max_nfev, FTOL, s["jac"][:, keep], SCREEN_BROYDEN) for s in sols], workers)
            best = int(np.argmin([s["cost"] for s in sols]))
            nfev = [a + s["nfev"] for a, s in zip(nfev, sols, strict=True)]
            u, J, r = sols[best]["u"], sols[best]["jac"], sols[best]["fun"]
            start_rows = [{"start": i, "cost": s["cost"], "nfev": n, "best": i == best,
                           "values": problem.values(s["u"])} for i, (s, n) in enumerate(zip(sols, nfev, strict=True))]
            times["refine_s"] = time.perf_counter() - t1
            continue
        if not bad or round_ == 3:
            break
        _hold(held, free, problem, u, ci, bad)
        _held_pairs(pairs, free, corr, bad)
        keep = [j for j in range(len(free)) if j not in bad]
        free = [free[j] for j in keep]
        problem = _restrict(problem, keep)
        say(f"refitting {len(free)} identifiable parameters")
        t2 = time.perf_counter()
        sol = _solve(problem, u[keep], max_nfev, FTOL, J[:, keep], SCREEN_BROYDEN)
        u, J, r = sol["u"], sol["jac"], sol["fun"]
        times["refit_s"] = times.get("refit_s", 0.0) + time.perf_counter() - t2
    values = problem.values(u)
    fitted = base.replace(**values)
    # the intervals widened by what is held at the prior without being known: the outside quantities nobody gave
    # (the gas charge when the runs' names do not carry it) and, from runs at one speed, the valves' change with speed.
    # A fitted value follows such a quantity (issue 27: 3.4 % on p_gas0 moved L_gas0 and k_s_c by 25 %), so the quantity's own
    # uncertainty (NUISANCE_REL, TEMPLATE_REL) is propagated into the interval, and the one that dominates is named
    nuisance = _nuisance(base, known, train, held, derived, n_speeds)
    shift = _nuisance_shift(problem, u, J, r, nuisance) if nuisance else np.zeros((len(free), 0))
    unc = np.array([q[1] for q in nuisance.values()])
    estimates: list[Estimate] = []
    for j, c in enumerate(free):
        val = values[c.key]
        spread = np.abs(shift[j]) * unc * abs(val)        # each held quantity's share of the half-width [SI]
        half = float(math.hypot(ci[j], *spread))
        ok = bool(val) and half / abs(val) <= IDENTIFIABLE_REL_CI
        partner: tuple[str, float, str] | None = None
        if not ok and spread.size and spread.max() >= ci[j]:
            m = int(np.argmax(spread))
            partner = (tuple(nuisance)[m], float(shift[j, m]), "elasticity")
        elif c.key in pairs:
            # it traded with a parameter the runs could not fix, now held at the prior: its interval, taken with the
            # other held, says nothing of what the runs know of it
            ok = False
            partner = (pairs[c.key][0], pairs[c.key][1], "held")
        elif not ok:
            pair = _partner(corr, tuple(values), j)
            partner = (pair[0], pair[1], "correlation") if pair else None
        estimates.append(Estimate(
            c.key, c.spec.group, c.spec.what, val, c.prior, half, ok, "identified" if ok else "not identifiable",
            "" if ok else _not_identifiable_reason(c.key, partner, nuisance, prior_name),
            partner[0] if partner else None,
            partner[1] if partner and partner[2] in ("correlation", "held") else None,
            partner[1] if partner and partner[2] == "elasticity" else None))
    by_key = {s.key: s for s in CANDIDATES}
    by_scaled = {sc.key: sc for sc in scaled}
    for key in list(held):
        if key in by_scaled and held[key] != "given with --set":
            held[key] += (f" (a prior scaled to the given outside: {by_scaled[key].factor:.3g} x the template "
                          f"{prior_name}'s {by_scaled[key].template:.4g})")
    for key, why in held.items():
        if key in by_key and key not in values:
            prior_v = getattr(fitted, key, None)
            if prior_v is None:
                prior_v = derived.get(key)
            estimates.append(Estimate(key, by_key[key].group, by_key[key].what,
                                      float(prior_v) if prior_v is not None else math.nan,
                                      float(prior_v) if prior_v is not None else math.nan, None, False,
                                      "given" if why == "given with --set" else "held", why))
    if thermal:                  # the set's mu at T_ref_C follows the identified law (the model's own at T_ref_C)
        fitted = fitted.replace(mu=run_params(fitted, float(fitted.T_ref_C)).mu)
        held["mu"] = (f"from the viscosity-temperature law at T_ref_C = {float(fitted.T_ref_C):g} degC (Walther's nu_1, "
                      "the identified nu_2, times rho_l0): the runs were modelled at their own temperatures")
    # disagreement between the starts, on the parameters finally fitted
    for key in values:
        vals = [s["values"][key] for s in start_rows if key in s["values"]]
        spread = (max(vals) - min(vals)) / abs(values[key]) if values[key] else 0.0
        if spread > DISAGREE_REL and any(e.key == key and e.identifiable for e in estimates):
            warnings.append(f"the starts disagree on {key}: {min(vals):.4g} to {max(vals):.4g} "
                            f"({spread:.0%} of the best); the best start (cost {sols[best]['cost']:.4g}) is kept")
    costs = [s["cost"] for s in sols]
    if len(costs) > 1 and max(costs) > 1.5 * min(costs):
        warnings.append(f"the starts end at different costs ({', '.join(f'{c:.4g}' for c in costs)}): the cost "
                        "has more than one minimum; the lowest is kept")
    # E_NRMS of every run at the model's own step
    t3 = time.perf_counter()
    say("E_NRMS (5.7) of every run")
    for bad_run in _predict(fitted, model, runs, "e_nrms", thermal):
        warnings.append(f"run {bad_run}: the identified model diverged on it at h = {model.dt:g} s; no E_NRMS")
    validation = "held-out" if any(r.role == "held-out" for r in runs) else "none"
    groups = sorted({r.setting_key(setting_keys) for r in train}, key=str)
    if validation == "none" and cross_validate and len(groups) >= 2:
        validation = "leave-one-setting-out"
        say(f"leave-one-setting-out cross-validation over {len(groups)} settings")
        tasks = []
        # the final Jacobian's rows of the runs a task keeps are that task's Jacobian at u (each run's residual
        # depends on its own record and weight only)
        ends = np.cumsum([r.F.size for r in train])
        rows = [np.arange(e - r.F.size, e) for r, e in zip(train, ends, strict=True)]
        for g in groups:
            idx = [i for i, r in enumerate(train) if r.setting_key(setting_keys) != g]
            rest = [train[i] for i in idx]
            jac0 = J[np.concatenate([rows[i] for i in idx])] if J.shape[0] == int(ends[-1]) else None
            tasks.append((dataclasses.replace(problem, runs=[_run_tuple(r, thermal) for r in rest]),
                          u, max(10, max_nfev // 2), FTOL, jac0, SCREEN_BROYDEN))
        for g, sol in zip(groups, _map(tasks, workers), strict=True):
            p_cv = base.replace(**problem.values(sol["u"]))
            for bad_run in _predict(p_cv, model, [r for r in train if r.setting_key(setting_keys) == g], "e_nrms_cv",
                                    thermal):
                warnings.append(f"run {bad_run}: the damper identified without its setting diverged on it")
    times["validation_s"] = time.perf_counter() - t3
    times["total_s"] = time.perf_counter() - t_start
    temperature = {"spread_K": t_spread, "per_run": thermal, "threshold_K": TEMPERATURE_SPREAD_K,
                   "fitted": [k for k in ("nu_2",) if k in values],
                   "note": ("every run modelled at its own median temperature (Walther's viscosity, params_at)"
                            if thermal else held.get("nu_2", "the set has no viscosity-temperature law"))}
    return Identification(type_name, prior_name, fitted, estimates, held, corr, tuple(values), runs, start_rows,
                          lumped, validation, setting_keys, {**known}, command, warnings, times, temperature, scaled)


def _hold(held: dict[str, str], free: Sequence[Candidate], problem: _Problem, u: np.ndarray, ci: np.ndarray,
          bad: Sequence[int]) -> None:
    """Record why each of *bad* (indices into *free*) is held at its prior."""
    for j in bad:
        c = free[j]
        val = u[j] * c.scale
        on_bound = u[j] <= problem.lo[j] * 1.001 or u[j] >= problem.hi[j] * 0.999
        held[c.key] = (f"not identifiable by these runs (fitted {val:.4g} +- {ci[j]:.2g}, wider than "
                       f"{HOLD_REL_CI:.0%} of its value{', on its bound' if on_bound else ''}): held at the prior "
                       f"{c.prior:.4g}")


def _held_pairs(pairs: dict[str, tuple[str, float]], free: Sequence[Candidate], corr: np.ndarray,
                bad: Sequence[int]) -> None:
    """Record, for each parameter that stays fitted, the one of *bad* (about to be held) it is most correlated with,
    where the correlation reaches PAIR_CORRELATION: the runs fix only a combination of the two, so the one that
    stays fitted carries the held one's share (an effective value, not identified)."""
    for k, c in enumerate(free):
        if k in bad:
            continue
        for j in bad:
            rho = float(np.nan_to_num(corr[j, k]))
            if abs(rho) >= PAIR_CORRELATION and abs(rho) > abs(pairs.get(c.key, ("", 0.0))[1]):
                pairs[c.key] = (free[j].key, rho)


#: the uncertainty of an outside quantity (:data:`OUTSIDE_KEYS`) that no run carries and --set does not give, as a
#: 95 % half-width of its value: the prior's value stands in for it, and a damper's gas charge, set with a workshop
#: gauge and left unstated, is not known better than a few per cent (the synthetic crank dyno's 150 psi is 3.4 %
#: above the bundled 10 bar)
NUISANCE_REL = 0.05
#: the uncertainty of a valve's change with speed held at the template's (scaled) value because the runs cover one
#: speed, as a 95 % half-width of its value: the template stands for an unknown damper's inside, which differs from
#: it by tens of per cent (the bundled sets' compression stacks alone span 0.25 to 0.85 MN/m)
TEMPLATE_REL = 0.25
#: a not-identifiable parameter whose correlation with another reaches this magnitude is reported with it as a
#: pair (the runs fix a combination of the two); below it, the interval is wide for want of sensitivity
PAIR_CORRELATION = 0.9


def _nuisance(base, known: Mapping[str, Any], train: Sequence[IdentRun], held: Mapping[str, str],
              derived: Mapping[str, float], n_speeds: int) -> dict[str, tuple[float, float, str]]:
    """What is held at the prior without being known and moves the fitted values, by key: (value [SI], its relative
    uncertainty, why).

    The outside quantities (:data:`OUTSIDE_KEYS`) neither given with --set nor on any training run
    (:data:`NUISANCE_REL`), and, where the training runs cover fewer than :data:`MIN_SPEEDS` speeds, the valves'
    change with speed held for that (``Effective.shape``, :data:`TEMPLATE_REL`; those whose prior is 0 have no
    relative change and are left out). Candidates held because the runs do not see them are not: by the
    pre-screen or their own interval, the runs cannot tell their values apart, so neither can they move the
    fitted ones much (a held pair that trades within itself would, taken one at a time, move them without bound)."""
    out: dict[str, tuple[float, float, str]] = {}
    for key in OUTSIDE_KEYS:
        v = getattr(base, key, None)
        if key in known or any(key in r.settings for r in train) or not v:
            continue
        out[key] = (float(v), NUISANCE_REL, "outside")
    if n_speeds >= MIN_SPEEDS:
        return out
    for spec in CANDIDATES:
        if not spec.shape or spec.key not in held or spec.key in known:
            continue
        v = getattr(base, spec.key, None)
        v = derived.get(spec.key) if v is None else v
        if v is not None and math.isfinite(float(v)) and float(v) > 0:
            out[spec.key] = (float(v), TEMPLATE_REL, "held")
    return out


def _nuisance_shift(problem: _Problem, u: np.ndarray, J: np.ndarray, r: np.ndarray,
                    nuisance: Mapping[str, tuple[float, float, str]]) -> np.ndarray:
    """d ln(value) / d ln(q) of each fitted parameter (rows) for each held quantity q of *nuisance* (columns), the
    runs fixed.

    The linearised profile: where a held quantity q moves the residual by J_q dq, the fitted parameters follow by
    du = -(J^T J)^-1 J^T J_q dq (the least-squares optimum moves with q). J_q is the secant over q's own
    uncertainty (q times 1 + its relative uncertainty), not a 1e-3 difference: a quantity the runs hardly see would
    give a column of the kernel's round-off, which the fitted parameters' ill-conditioned directions amplify;
    directions whose singular value is below SINGULAR_FLOOR of the largest (what the runs do not fix at all, the
    fitted parameters' own collinear pairs) take no part."""
    n = len(nuisance)
    rel = np.array([q[1] for q in nuisance.values()])
    aug = dataclasses.replace(problem, keys=problem.keys + tuple(nuisance),
                              scales=np.concatenate([problem.scales, [q[0] for q in nuisance.values()]]),
                              lo=np.concatenate([problem.lo, np.zeros(n)]),
                              hi=np.concatenate([problem.hi, 1.0 + 2.0 * rel]))
    ev = _Evaluator(aug)
    base_u = np.concatenate([u, np.ones(n)])   # a held quantity's u is its value over the prior's: du_q = d ln q
    Jq = np.empty((r.size, n))
    for m in range(n):
        up = base_u.copy()
        up[u.size + m] += rel[m]
        Jq[:, m] = (ev.residual(up) - r) / rel[m]
    du = -np.linalg.lstsq(J, Jq, rcond=SINGULAR_FLOOR)[0]
    return du / np.where(u != 0, u, np.inf)[:, None]


#: singular values of the Jacobian below this fraction of the largest are left out of the held quantities'
#: propagation (:func:`_nuisance_shift`): combinations of the fitted parameters the runs do not fix (their own
#: intervals say so) would otherwise turn any small column into an arbitrarily large shift
SINGULAR_FLOOR = 1e-3


def _partner(corr: np.ndarray, keys: Sequence[str], j: int) -> tuple[str, float] | None:
    """(key, correlation) of the parameter most correlated with parameter *j*, where it reaches PAIR_CORRELATION."""
    row = np.where(np.arange(len(keys)) == j, 0.0, np.abs(np.nan_to_num(corr[j])))
    if not row.size or row.max() < PAIR_CORRELATION:
        return None
    m = int(np.argmax(row))
    return keys[m], float(corr[j, m])


def _not_identifiable_reason(key: str, partner: tuple[str, float, str] | None,
                             nuisance: Mapping[str, tuple[float, float, str]], prior_name: str) -> str:
    """Why *key* is not identifiable: the parameter it trades with (*partner*: key, number, "correlation", "held"
    or "elasticity"), or its interval."""
    if partner is None:
        return f"95 % interval wider than {IDENTIFIABLE_REL_CI:.0%} of its value"
    other, number, kind = partner
    if kind == "correlation":
        return f"trades with {other} (correlation {number:+.2f}): the runs fix a combination of the two, not {key}"
    if kind == "held":
        return (f"trades with {other} (correlation {number:+.2f}), which the runs could not fix and is held at the "
                f"prior: the runs fix a combination of the two, so {key} is an effective value, not identified")
    value, rel, why = nuisance[other]
    if why == "outside":
        return (f"trades with {other}, which no run carries and --set does not give (the prior {prior_name}'s "
                f"{value:.4g} stands in): 1 % on {other} moves {key} by {number:+.2g} %, so its interval holds "
                f"{rel:.0%} on {other}; give {other} with --set or map it from the file names")
    return (f"trades with {other}, which the runs cannot fix (held at the prior's {value:.4g}): 1 % on {other} moves "
            f"{key} by {number:+.2g} %, so its interval holds {rel:.0%} on {other}; the runs fix a combination of the "
            "two")


def _restrict(problem: _Problem, keep: Sequence[int]) -> _Problem:
    keep = list(keep)
    return dataclasses.replace(problem, keys=tuple(problem.keys[j] for j in keep), scales=problem.scales[keep],
                               lo=problem.lo[keep], hi=problem.hi[keep])


def run_params(params, T_C: float | None):
    """*params* at a run's temperature *T_C* [degC] (:func:`damperlab.physics.temperature.params_at`: Walther's
    viscosity, the oil's expansion, the charge's pressure); None: *params* as they are (the set's viscosity).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    T_C : float or None
        The run's oil temperature [degC].
    """
    if T_C is None:
        return params
    from ..physics.temperature import params_at
    return params_at(params, T_C)


def _run_tuple(r: IdentRun, thermal: bool) -> tuple:
    return (r.name, r.settings, r.t, r.x, r.F, r.temperature_C if thermal else None)


def _predict(params, model, runs: Sequence[IdentRun], attr: str, thermal: bool = False) -> list[str]:
    """E_NRMS (5.7) of *params* on each run at the model's own step (stored in the run's *attr*), each run at its
    own temperature where *thermal*; the runs on which the model diverged."""
    failed: list[str] = []
    for r in runs:
        sim = _Sim(model, r.t, r.x, model.dt, r.name)
        p = params.replace(**r.settings) if r.settings else params
        p = run_params(p, r.temperature_C if thermal else None)
        F = sim.force(model.constants(p))
        if F is None:                  # the model diverged on this run: no E_NRMS (None), said in the warnings
            setattr(r, attr, None)
            failed.append(r.file)
            continue
        setattr(r, attr, float(e_nrms(r.F, F)))
        if attr == "e_nrms":
            r.F_model = F
    return failed


# ----------------------------------------------------------------------------- output

def identified_sources(result: Identification) -> dict[str, str]:
    """Source strings of the identified, held and given keys of *result*, for the written damper set.

    Parameters
    ----------
    result : Identification
        What :func:`identify` found.
    """
    n = len(result.training())
    out = {}
    for e in result.estimates:
        if e.status == "identified":
            out[e.key] = (f"identified by damperlab identify from {n} runs: 95 % CI +-{e.ci95:.3g} "
                          f"({(e.rel_ci or 0):.1%}), identifiable")
        elif e.status == "not identifiable":
            out[e.key] = (f"fitted by damperlab identify to {n} runs, NOT identifiable: {e.reason} (95 % CI "
                          f"+-{e.ci95:.3g}, {(e.rel_ci or 0):.1%})")
        elif e.status == "held":
            out[e.key] = f"held at the prior {result.prior_name}: {e.reason}"
    for key, why in result.held.items():
        if key == "mu" and result.temperature.get("per_run"):
            out[key] = why             # not held: the identified law's value at T_ref_C
        out.setdefault(key, f"held at the prior {result.prior_name}: {why}")
    for key in result.known:
        out[key] = "given (--set): known from outside"
    return out


def write_identified(result: Identification, path: str | Path, *, name: str | None = None) -> Path:
    """Write the identified damper as a set of its type with ``[meta] identified_from`` (runs and command).

    Parameters
    ----------
    result : Identification
        What :func:`identify` found.
    path : str or pathlib.Path
        The parameter-set file (TOML).
    name : str, optional
        Name of the set (None: the file's stem).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    from .pipeline import write_params_toml
    runs = [r.file for r in result.runs if r.role == "training"]
    held = [r.file for r in result.runs if r.role == "held-out"]
    meta = {"identified_from": "{ runs = [" + ", ".join(json.dumps(f) for f in runs) + "], held_out = ["
            + ", ".join(json.dumps(f) for f in held) + "], command = " + json.dumps(result.command or "identify")
            + ", prior = " + json.dumps(result.prior_name) + " }"}
    return write_params_toml(result.params, path, name=name,
                             description=f"{result.type} identified from {len(runs)} runs by damperlab identify "
                                         f"(prior {result.prior_name})",
                             sources=identified_sources(result), meta=meta)


__all__ = ["identify", "Identification", "IdentRun", "Estimate", "write_identified", "prior_set", "lumped_cvp",
           "read_runs", "identified_sources", "MIN_TRAINING_RUNS", "known_from_file", "parse_known", "run_params"]
