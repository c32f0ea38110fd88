"""The runs of an identification (:func:`damperlab.fit.identification.identify`): read, checked, filtered.

The runs are read with a dyno profile (:func:`damperlab.measurements.channels.load_measurement`), checked to be
one damper's (file-name stems, the damper's metadata), given their role (``hold_out`` globs: held out of the fit)
and kept as :class:`IdentRun`: the filtered record the model is compared on, with the run's own settings.
"""
from __future__ import annotations

import dataclasses
import fnmatch
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..measurements.channels import ReadOptions
from ..measurements.measurement import load_measurement
from ..measurements.profiles import check_quantities_mapped, load_profile
from ..measurements.raw import ALL_SUFFIXES

#: position low-pass of the fit: the crank's motion holds nothing above its second harmonic (< 10 Hz)
POSITION_CUTOFF_HZ = 20.0
#: force low-pass: the thesis' 220 Hz (Section 3.4.1), at most 0.4 of the sample rate
FORCE_CUTOFF_HZ = 220.0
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


def _stem(name: str, profile) -> str:
    """The part of a file name that names the damper: the name with its setting fields taken out."""
    stem = Path(name).name
    for suffix in (".gz",) + ALL_SUFFIXES:
        if stem.lower().endswith(suffix):
            stem = stem[: -len(suffix)]
    if profile is not None and profile.regex() is not None:
        m = profile.regex().match(stem)
        if m:
            return profile.pattern
    return re.sub(r"\d+(?:[.p]\d+)?", "#", stem)


def _files(inputs: Sequence[str | Path], profile) -> list[Path]:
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


def distinct_speeds(speeds) -> list[float]:
    """The distinct values of *speeds*: sorted, each more than SPEED_REL above the last one kept.

    Parameters
    ----------
    speeds : iterable of float
        Peak speeds [m/s].
    """
    out: list[float] = []
    for v in sorted(speeds):
        if not out or v > out[-1] * (1.0 + SPEED_REL):
            out.append(v)
    return out


def peak_speed(t: np.ndarray, x: np.ndarray) -> float:
    """A run's peak speed |v| [m/s]: the 99th percentile of |dx/dt| (a spike does not count).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    x : numpy.ndarray
        Rod position [m].
    """
    v = np.gradient(x, t)
    return float(np.percentile(np.abs(v), 99))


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


__all__ = ["IdentRun", "read_runs", "distinct_speeds", "peak_speed", "POSITION_CUTOFF_HZ", "FORCE_CUTOFF_HZ",
           "SPEED_REL"]
