"""Synthetic truth for `damperlab identify`: a hidden damper of any type and a folder of crank-dyno runs of it.

:func:`hidden_truth` perturbs the inside of a type's bundled set (ports, stacks, needle pitch, blow-off
preload, friction, gas volume) by known factors; :func:`write_folder` runs it on the crank dyno of
:mod:`damperlab.measurements.crankdyno` (its export format, noise, the settings in the file names) at several
speeds, settings and gas charges, and writes the dyno profile that maps the file name's low-speed field
to the type's own adjuster key. Tests, the benchmark and the demo report use them.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..measurements.crankdyno import generate
from ..models import get_model
from .identify_prior import prior_set

#: the inside of the hidden damper relative to the prior: key -> factor (F_f: an absolute value in N); adjusters
#: the runs never turn (LSR, in the crank-dyno files at 10 clicks) keep the prior's pitch: no run could tell;
#: nu_2 (the oil's viscosity at 100 degC, with nu_1 at 40 degC: Walther's slope) only shows in runs made at
#: several oil temperatures (``write_folder(temperatures_C=...)``)
TRUTH_FACTORS = {"D_wp": 1.10, "D_wp_r": 0.92, "k_s_c": 1.25, "k_s_r": 0.85, "D_bv": 1.08, "k_s_bv": 0.9,
                 "P": 1.2, "P_lsc": 1.2, "F_0_hsc": 1.15, "F_0_hsr": 0.9, "L_gas0": 1.15,
                 "V_gas0": 1.15, "nu_2": 1.2}
TRUTH_FRICTION_N = 40.0
PSI = 4.4482216152605 / 0.0254 ** 2


def primary_setting(type_name: str) -> str:
    """The adjuster the synthetic runs vary: the type's first setting key (n_c, n_lsc).

    Parameters
    ----------
    type_name : str
        The damper type.
    """
    return get_model(type_name).settings[0]


def hidden_truth(type_name: str, prior=None):
    """(the hidden damper, {key: true value}) of a type: its prior with :data:`TRUTH_FACTORS` applied.

    Parameters
    ----------
    type_name : str
        The damper type.
    prior : DamperParams, optional
        The prior set (None: :func:`damperlab.fit.identify_prior.prior_set` of the type).
    """
    base = prior if prior is not None else prior_set(type_name)
    model = get_model(type_name)
    derived = model.derived(base, model.constants(base)) if model.derived else {}
    keys = set(base.schema.by_name)
    changes: dict[str, float] = {}
    for key, f in TRUTH_FACTORS.items():
        if key not in keys:
            continue
        v = getattr(base, key, None)
        v = derived.get(key) if v is None else v
        if v:
            changes[key] = float(v) * f
    if "F_f" in keys:
        changes["F_f"] = TRUTH_FRICTION_N
    truth = base.replace(**changes)
    truth = dataclasses.replace(truth, name=f"hidden {type_name}")
    return truth, changes


def profile_text(setting_key: str) -> str:
    """A crank-dyno profile whose file-name field ``lsc`` sets *setting_key* (and ``gas_psi`` p_gas0).

    Parameters
    ----------
    setting_key : str
        The adjuster key the file name's ``lsc`` field sets.
    """
    return f"""# crank-dyno export; the file name's LSC field is this damper's {setting_key}
[profile]
name = "crank-dyno-{setting_key}"
description = "crank dyno CSV, settings in the file name; lsc -> {setting_key}"

[columns]
time = "Timestamp"
position = "Displacement (mm)"
force = "Force (N)"
temperature = "Temperature (C)"

[convention]
force_positive = "compression"
position_positive = "compression"
position_zero = "min"

[filename]
pattern = "t{{trial}}_{{hsc}}_{{hsr}}_{{lsc}}_{{lsr}}_s{{speed_inps}}_n{{cycles}}_{{gas_psi}}psi"
glob = "*.csv"

[settings]
lsc = {{ key = "{setting_key}" }}
gas_psi = {{ key = "p_gas0", unit = "psi" }}

[metadata]
speed_inps = {{ key = "v_peak_nominal_mps", unit = "in/s" }}
"""


@dataclasses.dataclass(frozen=True)
class SynthFolder:
    """A folder of synthetic crank-dyno runs and the hidden damper they were made from.

    Parameters
    ----------
    folder : pathlib.Path
        The folder.
    profile : pathlib.Path
        The profile written beside the runs.
    truth : DamperParams
        The hidden damper.
    true_values : dict of str to float
        The hidden values by key (SI).
    files : list of pathlib.Path
        The run files.
    held_out : list of str
        File names of the held-out runs.
    gas_psi : (float, float)
        The two gas charges [psi].
    settings : (int, int, int)
        The three adjuster settings [clicks].
    """
    folder: Path
    profile: Path
    truth: Any
    true_values: dict[str, float]
    files: list[Path]
    held_out: list[str]            # file names of the held-out runs
    gas_psi: tuple[float, float]
    settings: tuple[int, int, int]


def default_gas_psi(prior) -> tuple[float, float]:
    """Two gas charges for a type: about its prior's and 30 % more, in whole psi.

    Parameters
    ----------
    prior : DamperParams
        The prior set (its p_gas0 [Pa]).

    Returns
    -------
    (float, float)
        Two gas charges [psi].
    """
    g = round(float(prior.p_gas0) / PSI)
    return float(g), float(round(g * 1.3))


def default_settings(type_name: str) -> tuple[int, int, int]:
    return (4, 10, 16) if primary_setting(type_name) != "n_c" else (6, 14, 22)


def write_folder(folder: str | Path, type_name: str, *, speeds_inps: Sequence[float] = (4.0, 7.0, 10.0),
                 held_out_speeds: Sequence[float] = (5.5,), cycles: int = 2, settings: Sequence[int] | None = None,
                 gas_psi: Sequence[float] | None = None, force_noise_N: float = 3.0, seed: int = 0,
                 spin_up_s: float = 0.3, temperatures_C: Sequence[float] | None = None, prior=None,
                 training_settings: Sequence[int] | None = None,
                 training_gas_psi: Sequence[float] | None = None) -> SynthFolder:
    """A folder of crank-dyno runs of the hidden damper of *type_name*.

    Training runs: every speed of *speeds_inps* at the lowest and highest of the three *settings* (or at each
    of *training_settings*), at the first gas charge (or at each of *training_gas_psi*). Held-out runs: each of
    *held_out_speeds* at the middle setting and the second gas charge (another speed, another setting and
    another gas charge). The profile is written beside the runs.

    Parameters
    ----------
    folder : str or pathlib.Path
        The folder to write (made when missing).
    type_name : str
        The damper type.
    speeds_inps : sequence of float
        Crank speeds of the training runs [in/s, as the dyno's file names give them].
    held_out_speeds : sequence of float
        Crank speeds of the held-out runs [in/s].
    cycles : int
        Cycles per run.
    settings : sequence of int, optional
        Three settings of the type's primary adjuster [clicks] (None: the type's defaults).
    gas_psi : sequence of float, optional
        Two gas charges [psi, as the dyno's file names give them] (None: about the prior's and 30 % more).
    force_noise_N : float
        RMS of the load-cell noise [N].
    seed : int
        Seed of the noise (run i: seed + i).
    spin_up_s : float
        Spin-up time of the crank before the steady cycles [s].
    temperatures_C : sequence of float, optional
        Oil temperatures [degC] of the training runs in turn (shifted by one per setting, so that temperature and
        speed are not paired alike), the held-out runs at their mean; None: every run at the set's own viscosity
        (the crank dyno's ambient 24 degC).
    prior : DamperParams, optional
        The set whose inside is perturbed into the hidden damper (None: the type's template,
        :func:`damperlab.fit.identify_prior.prior_set`; e.g. the template scaled to a small damper,
        :func:`damperlab.fit.scaling.scale_template`).
    training_settings : sequence of int, optional
        The settings of the training runs (None: the lowest and highest of *settings*).
    training_gas_psi : sequence of float, optional
        The gas charges of the training runs [psi] (None: the first of *gas_psi*).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    prior = prior_set(type_name) if prior is None else prior
    truth, true_values = hidden_truth(type_name, prior)
    key = primary_setting(type_name)
    s3 = tuple(int(s) for s in (settings or default_settings(type_name)))
    gas = tuple(float(g) for g in (gas_psi or default_gas_psi(prior)))
    profile = folder / "profile.toml"
    profile.write_text(profile_text(key), encoding="utf-8")
    files: list[Path] = []
    held: list[str] = []
    trial = 1
    train_s = tuple(int(x) for x in training_settings) if training_settings else (s3[0], s3[2])
    train_g = tuple(float(g) for g in training_gas_psi) if training_gas_psi else (gas[0],)
    plan = [(s, v, g, False) for s in train_s for g in train_g for v in speeds_inps]
    plan += [(s3[1], v, gas[1], True) for v in held_out_speeds]
    temps = [float(T) for T in temperatures_C] if temperatures_C else []
    n_speeds = max(len(speeds_inps), 1)
    for i, (setting, v, g, is_held) in enumerate(plan):
        oil = None
        if temps:
            oil = sum(temps) / len(temps) if is_held else temps[(i + i // n_speeds) % len(temps)]
        run = generate(folder, damper=truth, trial=trial, lsc=setting, speed_inps=float(v), cycles=cycles,
                       gas_psi=g, seed=seed + trial, force_noise_N=force_noise_N, spin_up_s=spin_up_s,
                       setting_keys={"lsc": key}, oil_C=oil)
        files.append(run.path)
        if is_held:
            held.append(run.path.name)
        trial += 1
    return SynthFolder(folder, profile, truth, true_values, files, held, (gas[0], gas[1]), (s3[0], s3[1], s3[2]))


def held_out_globs(sf: SynthFolder) -> list[str]:
    return list(sf.held_out)


def relative_errors(result, true_values: dict[str, float]) -> dict[str, float]:
    """|identified / true - 1| of every identifiable parameter with a known true value (F_f: the truth's).

    Parameters
    ----------
    result : Identification
        What :func:`damperlab.fit.identify` found.
    true_values : dict of str to float
        The true values by key (SI).
    """
    out = {}
    truth = dict(true_values)
    for e in result.estimates:
        if e.identifiable and e.key in truth and truth[e.key]:
            out[e.key] = abs(e.value / truth[e.key] - 1.0)
    return out


def speed_of(inps: float) -> float:
    return inps * 0.0254



__all__ = ["hidden_truth", "write_folder", "SynthFolder", "profile_text", "relative_errors", "primary_setting",
           "TRUTH_FACTORS", "default_gas_psi"]
