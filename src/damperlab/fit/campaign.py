"""A measurement campaign for the parameter estimation of Section 5.2: runs, their roles, their checks.

A campaign is a folder of rig files (:class:`damperlab.measurements.Measurement` CSVs
with ``# key: value`` metadata or JSON sidecars) with, optionally, a manifest
``campaign.toml`` that lists the runs::

    [campaign]
    name = "tfx-baseline, synthetic"
    damper = "tfx-baseline"                 # informational; `damperlab fit --damper` decides

    [[run]]
    file = "valve_v0.050.csv"               # relative to the manifest
    role = "valve"                          # valve | bleed | validation
    n_c = 0                                 # bleed-needle clicks (Section 4.5)
    excitation = "triangle 0.05 m/s, amplitude 15 mm"

Roles follow the two stages of Section 5.2: *valve* runs have the bleed closed
(n_c = 0) and a constant-velocity (smoothed triangle) stroke, *bleed* runs the
needle open (n_c > 0) and a triangle; *validation* runs (any excitation) are held
out of the fit and only compared with the fitted model (Section 5.3). Without a
manifest every ``*.csv`` (or ``*.CSV``) of the folder is a run and its role is its
metadata's ``role`` or follows from its n_c and excitation, as above.

Every problem names the run: a missing stage, an n_c the manifest and the file
disagree on, a saturated or clipped load cell, a force or position recorded in
the other sign convention, a position outside the stroke.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError, FitWarning, MeasurementWarning, warn
from ..measurements import Measurement
from ..measurements.filtering import lowpass
from ..measurements.measurement import load_measurement
from ..measurements.sanity import CLIP_RUN, SATURATION_FRACTION, check_convention, clipped_extremes
from ..models import get_model
from ..outputs import mark_line, write_text
from ..params.schema import N_C
from ..params.tomlfile import read_toml

ROLES = ("valve", "bleed", "validation", "friction")   # friction: stage 0, slow triangles (fit.friction)
MANIFEST = "campaign.toml"
#: the TU/e rig's load cell, +-10 kN (Section 3.1), unless a run's metadata give ``load_cell_range_N``
LOAD_CELL_RANGE_N = 10e3
#: fewest runs per stage: three constants k, C1, C2 per correlation and at least one degree of freedom
MIN_RUNS_PER_STAGE = 4


@dataclasses.dataclass(frozen=True)
class Run:
    """One campaign run: its file, role, needle setting and the measurement read from it.

    Parameters
    ----------
    name : str
        Name of the run (the manifest's ``name``, else its file name without extension).
    role : str
        Its role in the fit: "valve", "bleed", "friction", "validation", ...
    n_c : int
        Bleed needle setting [clicks] (Section 4.5; 0: closed).
    excitation : str
        The excitation, as the manifest or the file's metadata describe it (without a role, a run whose
        excitation starts with "triangle" is a valve or bleed run, any other a validation run).
    measurement : damperlab.measurements.Measurement
        The record read from the run's file.
    warnings : tuple of str
        Warnings of reading it (e.g. resampled).
    """
    name: str
    role: str
    n_c: int
    excitation: str
    measurement: Measurement = dataclasses.field(repr=False)
    warnings: tuple[str, ...] = ()

    @property
    def is_triangle(self) -> bool:
        return self.excitation.strip().lower().startswith("triangle")

    def frequency(self) -> float | None:
        return self.measurement.excitation_frequency()


@dataclasses.dataclass(frozen=True)
class Campaign:
    """The runs of a campaign, grouped by role.

    Parameters
    ----------
    name : str
        Name of the campaign.
    source : pathlib.Path, optional
        The folder or manifest it was read from (None when built in memory).
    runs : tuple of Run
        The runs.
    damper : str, optional
        The damper the manifest names (None: not named).
    """
    name: str
    source: Path | None
    runs: tuple[Run, ...]
    damper: str | None = None

    def by_role(self, role: str) -> list[Run]:
        """The runs of one *role*, in campaign order.

        Parameters
        ----------
        role : str
            A run role: "valve", "bleed", "friction", "validation", ... (the stages' roles of the damper type).
        """
        return [r for r in self.runs if r.role == role]

    @property
    def warnings(self) -> list[str]:
        return [w for r in self.runs for w in r.warnings]

    def damper_warnings(self, damper: str) -> list[str]:
        """Warnings for runs whose metadata (or the manifest) name another damper than the one fitted.

        Parameters
        ----------
        damper : str
            Name of the damper set the fit uses.
        """
        named = {r.name: str(r.measurement.metadata["damper"]) for r in self.runs if "damper" in r.measurement.metadata}
        if self.damper:
            named = {n: named.get(n, str(self.damper)) for n in (r.name for r in self.runs)}
        other = {n: d for n, d in named.items() if d.strip() != damper}
        if not other:
            return []
        names = sorted(other)
        return [f"campaign {self.name}: {len(other)} of {len(self.runs)} runs name damper "
                f"{', '.join(sorted(set(other.values())))!s} (runs {', '.join(names[:3])}{', ...' if len(names) > 3 else ''}) "
                f"but the fit uses {damper}; its geometry, stacks and gas charge must be those of the measured damper"]

    def check_stages(self, *, min_runs: int = MIN_RUNS_PER_STAGE, model=None) -> None:
        """Refuse a campaign that lacks runs for one of the fit stages of Section 5.2.

        The stages, the role of their runs and the settings they need come from the damper type (*model*,
        ``model.fit_stages``; default the thesis' damper): the first stage needs 3 stroke speeds (k against
        C1 and C2 of (4.38)-(4.39)), a stage on an adjuster it needs open at least ``min_settings`` settings.

        Parameters
        ----------
        min_runs : int
            Fewest runs a stage needs.
        model : DamperModel, optional
            The damper type whose fit stages are checked (None: the thesis' mono-tube, "monotube-emulsion").
        """
        if model is None:
            model = get_model("monotube-emulsion")
        for number, (sname, st) in enumerate(model.fit_stages.items(), start=1):
            role = st.role or sname
            runs = self.by_role(role)
            setting = st.setting
            if setting is not None:
                key, must_open = setting
                label = st.setting_label.removeprefix("the ")
                what = (f"stage {number} ({label} {'open' if must_open else 'closed'}, {key} "
                        f"{'> 0' if must_open else '= 0'}, constant-velocity triangle strokes)")
            else:
                what = f"stage {number} ({st.description or sname}, constant-velocity triangle strokes)"
            if len(runs) < min_runs:
                n_val = len(self.by_role("validation"))
                hint = (f"; {n_val} run(s) count as held-out validation runs: a run without a role is a stage-"
                        f"{number} run only when its excitation starts with 'triangle' "
                        f"(and n_c {'= 0' if role == 'valve' else '> 0'}), otherwise give it role = \"{role}\" in "
                        f"{MANIFEST}") if n_val else ""
                raise DamperlabError(f"campaign {self.name}: {len(runs)} run(s) for {what}; the fit of k, C1 "
                                     f"and C2 needs at least {min_runs} (at several speeds"
                                     f"{' and needle settings' if st.min_settings > 1 else ''}){hint}")
            if number == 1:
                speeds = {round(stroke_speed(r.measurement), 2) for r in runs}
                if len(speeds) < 3:
                    raise DamperlabError(f"campaign {self.name}: the stage-1 runs cover {len(speeds)} stroke speed(s); "
                                         "separating k from C1 and C2 (4.38)-(4.39) needs at least 3 different speeds")
            if setting is not None and st.min_settings > 1:
                settings = {r.n_c for r in runs} if setting[0] == "n_c" else {
                    r.measurement.metadata.get(setting[0]) for r in runs}
                if len(settings) < st.min_settings:
                    raise DamperlabError(f"campaign {self.name}: the stage-{number} runs use {len(settings)} needle "
                                         f"setting(s) ({', '.join(map(str, sorted(settings, key=str)))}); separating "
                                         f"C1 from C2 of (4.36) needs at least {st.min_settings} different "
                                         f"{setting[0]}")


def stroke_speed(m: Measurement) -> float:
    """The 95th percentile of |dx/dt| of the position low-passed at 20 Hz [m/s]: a triangle's plateau speed."""
    x = lowpass(m.x, m.sample_rate, min(20.0, 0.2 * m.sample_rate))
    return float(np.percentile(np.abs(np.gradient(x, m.dt)), 95))


def _int_clicks(value: Any, where: str) -> int:
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise DamperlabError(f"{where}: n_c = {value!r} is not a number of clicks ({N_C.label}: "
                             f"{N_C.range_text})") from None
    if not (math.isfinite(f) and f == int(f) and N_C.min <= f <= N_C.max):
        raise DamperlabError(f"{where}: n_c = {value!r} must be a whole number of clicks from {N_C.min} (closed) to "
                             f"{N_C.max} (open)")
    return int(f)


def infer_role(n_c: int, excitation: str) -> str:
    """valve (n_c = 0, triangle), bleed (n_c > 0, triangle) or validation (any other excitation)."""
    if excitation.strip().lower().startswith("triangle"):
        return "valve" if n_c == 0 else "bleed"
    return "validation"


def check_force(m: Measurement, name: str) -> list[str]:
    """Refuse a saturated or clipped load-cell signal; return warnings for borderline cases."""
    rng = float(m.metadata.get("load_cell_range_N", LOAD_CELL_RANGE_N))
    peak = float(np.max(np.abs(m.F)))
    if peak >= SATURATION_FRACTION * rng:
        raise DamperlabError(f"run {name}: the force reaches {peak / 1e3:.2f} kN, the load cell's range of "
                             f"+-{rng / 1e3:g} kN (Section 3.1); the signal is saturated, so repeat the run slower "
                             "or with the bleed open")
    clipped = clipped_extremes(m.F)
    if clipped:
        extreme, longest = clipped[0]
        raise DamperlabError(f"run {name}: the force stays at exactly {extreme:.6g} N for {longest} "
                             f"consecutive samples (at least {CLIP_RUN} count as clipped); the acquisition "
                             "clipped the signal, so the run cannot be fitted")
    return []


def check_position(m: Measurement, name: str, x_max: float, slack: float = 0.5e-3) -> None:
    """Refuse a run whose measured position leaves the damper's stroke 0..x_max by more than *slack*."""
    lo, hi = float(m.x.min()), float(m.x.max())
    if lo < -slack or hi > x_max + slack:
        bad = lo if lo < -slack else hi
        raise DamperlabError(f"run {name}: the measured position reaches {bad * 1e3:.2f} mm, outside the stroke "
                             f"0..{x_max * 1e3:.1f} mm of the damper by more than {slack * 1e3:g} mm; x must be the "
                             "compression from full extension (check the LVDT offset and sign)")


def _read(path: Path, resample: bool, options: Any = None) -> Measurement:
    """One run, through the readers of :mod:`damperlab.measurements.channels` (any export; *options*: ReadOptions)."""
    if options is None:
        return Measurement.from_csv(path, resample=resample)
    return load_measurement(path, dataclasses.replace(options, resample=resample))


def _make_run(path: Path, entry: dict[str, Any], where: str, resample: bool = False,
              measurement: Measurement | None = None, options: Any = None) -> Run:
    m = measurement if measurement is not None else _read(path, resample, options)
    name = str(entry.get("name", path.stem))
    meta = m.metadata
    n_meta = meta.get("n_c")
    n_entry = entry.get("n_c")
    if n_entry is None and n_meta is None:
        raise DamperlabError(f"run {name} ({path}): no n_c (bleed-needle clicks) in the manifest or the file's "
                             "metadata; add '# n_c: 0' to the file or n_c to the manifest entry")
    n_c = _int_clicks(n_entry if n_entry is not None else n_meta, f"run {name}")
    if n_entry is not None and n_meta is not None and _int_clicks(n_meta, f"run {name} file") != n_c:
        raise DamperlabError(f"run {name}: the manifest says n_c = {n_c} but {path.name} says n_c = {n_meta}; "
                             "make them agree")
    excitation = str(entry.get("excitation", meta.get("excitation", "")))
    if not excitation:
        raise DamperlabError(f"run {name} ({path}): no excitation in the manifest or the metadata (e.g. "
                             "'triangle 0.1 m/s, amplitude 20 mm' or 'sine 1 Hz, 35 mm')")
    # the manifest's role, else the file's own (``# role: validation`` holds a triangle out), else from n_c and excitation
    role = str(entry.get("role", meta.get("role", infer_role(n_c, excitation)))).strip()
    if role not in ROLES:
        raise DamperlabError(f"{where}: run {name} has role {role!r}; choose one of {', '.join(ROLES)}")
    if role == "valve" and n_c != 0:
        raise DamperlabError(f"run {name}: a stage-1 (valve) run needs the bleed closed, n_c = 0, but has n_c = {n_c}")
    if role == "bleed" and n_c == 0:
        raise DamperlabError(f"run {name}: a stage-2 (bleed) run needs the bleed open, n_c > 0, but has n_c = 0")
    check_force(m, name)
    check_convention(m, name)
    warnings = []
    if "resampled" in meta:
        warnings.append(warn(f"run {name}: {meta['resampled']}", MeasurementWarning))
    if role in ("valve", "bleed") and not excitation.strip().lower().startswith("triangle"):
        warnings.append(warn(f"run {name}: stage-{1 if role == 'valve' else 2} run with excitation {excitation!r}; "
                        "Section 5.2 uses constant-velocity (triangle) strokes, only its constant-speed parts are fitted", FitWarning))
    return Run(name, role, n_c, excitation, m, tuple(warnings))


def load_campaign(path: str | Path, *, resample: bool = False, options: Any = None) -> Campaign:
    """Read a campaign from a folder (with or without ``campaign.toml``) or from a manifest file.

    *resample*: interpolate unevenly sampled runs onto a uniform grid (each such run gets a warning)
    instead of refusing them (:meth:`damperlab.measurements.Measurement.from_csv`). *options*
    (:class:`damperlab.measurements.channels.ReadOptions`: columns, signs, a dyno profile) read each run.

    Parameters
    ----------
    path : str or pathlib.Path
        A campaign folder (with or without ``campaign.toml``) or a manifest file.
    resample : bool
        Interpolate unevenly sampled runs onto a uniform grid (each such run gets a warning) instead of refusing
        them.
    options : damperlab.measurements.channels.ReadOptions, optional
        How to read each run (columns, signs, a dyno profile).
    """
    path = Path(path)
    if path.is_dir():
        manifest = path / MANIFEST
        if not manifest.is_file():
            # dyno software writes RUN01.CSV as often as run01.csv: the extension is matched in any case
            files = sorted(f for f in path.iterdir() if f.is_file() and f.suffix.lower() == ".csv")
            if not files:
                raise DamperlabError(f"campaign {path}: the folder holds neither {MANIFEST} nor any *.csv run")
            runs = []
            for f in files:
                try:
                    m = _read(f, resample, options)
                except DamperlabError as exc:   # e.g. a temperature log beside the runs
                    raise DamperlabError(f"{exc} (without {MANIFEST} every *.csv of the folder is read as a run: "
                                         f"move this file out or list the runs in {MANIFEST})") from None
                runs.append(_make_run(f, {}, str(path), resample, measurement=m, options=options))
            return _unique(Campaign(path.name, path, tuple(runs)))
        path = manifest
    if not path.is_file():
        raise DamperlabError(f"campaign {path}: no such folder or manifest file")
    doc = read_toml(path, str(path), "campaign manifest")
    entries = doc.get("run")
    if not isinstance(entries, list) or not entries:
        raise DamperlabError(f"campaign manifest {path}: no [[run]] entries")
    head = doc.get("campaign", {})
    runs = []
    for i, entry in enumerate(entries, start=1):
        if not isinstance(entry, dict) or "file" not in entry:
            raise DamperlabError(f"campaign manifest {path}: [[run]] number {i} has no 'file'")
        unknown = set(entry) - {"file", "name", "role", "n_c", "excitation", "note"}
        if unknown:
            raise DamperlabError(f"campaign manifest {path}: [[run]] number {i} has unknown keys {sorted(unknown)}; "
                                 "allowed: file, name, role, n_c, excitation, note")
        f = path.parent / str(entry["file"])
        if not f.is_file():
            raise DamperlabError(f"campaign manifest {path}: run {entry.get('name', Path(str(entry['file'])).stem)} "
                                 f"lists file {entry['file']!r}, which does not exist")
        runs.append(_make_run(f, entry, str(path), resample, options=options))
    return _unique(Campaign(str(head.get("name", path.parent.name)), path, tuple(runs), head.get("damper")))


def _unique(c: Campaign) -> Campaign:
    seen: set[str] = set()
    for r in c.runs:
        if r.name in seen:
            raise DamperlabError(f"campaign {c.name}: two runs are named {r.name!r}; run names must be unique")
        seen.add(r.name)
    return c


def _toml_str(s: str) -> str:
    return '"' + str(s).replace("\\", "\\\\").replace('"', '\\"') + '"'


def write_manifest(path: str | Path, name: str, damper: str, entries: list[dict[str, Any]],
                   note: str = "") -> Path:
    """Write a ``campaign.toml`` for *entries* (dicts with file, role, n_c, excitation[, note]).

    Parameters
    ----------
    path : str or pathlib.Path
        The manifest file to write (``campaign.toml``).
    name : str
        Name of the campaign.
    damper : str
        Name of the damper the runs are of.
    entries : list of dict
        One dict per run: ``file``, ``role``, ``n_c`` [clicks], ``excitation`` and optionally ``note``.
    note : str
        Comment lines written at the top of the file.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    lines = ["# damperlab measurement campaign (Section 5.2); read by `damperlab fit`", ""]
    if note:
        lines[0:0] = [f"# {ln}" for ln in note.splitlines()]
    lines += ["[campaign]", f"name = {_toml_str(name)}", f"damper = {_toml_str(damper)}", ""]
    for e in entries:
        lines.append("[[run]]")
        for key in ("file", "role", "n_c", "excitation", "note"):
            if key in e:
                val = e[key]
                lines.append(f"{key} = {val}" if isinstance(val, int) else f"{key} = {_toml_str(val)}")
        lines.append("")
    return write_text(path, f"# {mark_line()}\n" + "\n".join(lines), "campaign manifest")
