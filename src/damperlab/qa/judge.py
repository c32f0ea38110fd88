"""Judging a batch of parts against a spec (issue 26).

Each run is processed as ``damperlab pvp`` processes it (Section 3.4: the zero-phase Butterworth at the thesis'
220 Hz, the last ``spec.cycles`` complete cycles averaged; the force at the compression and at the rebound
velocity peak picked by :func:`damperlab.analysis.characteristics.pvp_from_cycles`), the static gas force of
the averaged cycle subtracted when ``spec.gas = "subtract"`` (:func:`damperlab.measurements.conventions.static_gas_force`).
Each of the run's two points is matched to the target of its direction whose velocity lies within
``spec.velocity_tolerance`` of the point's peak speed.

**The band-edge rule.** A point passes when lo_N <= F <= hi_N: the band is closed, a force exactly on an edge
passes. Its margin is min(F - lo_N, hi_N - F) [N]: positive inside, zero on an edge, negative outside (by how
much). A part passes when every target of the spec passes.

Refused, not judged: a run outside ``spec.temperature_C`` (or without a temperature when the spec gives a window)
and a run whose stroke differs from the spec's by more than :data:`AMPLITUDE_TOLERANCE`. They are listed with
their reason; a part left without a run for a target by them is listed as not judged. Bad input, refused with one
line naming the run or the spec key: a target that no run of a part reaches, and two runs of one part at one
target (unless ``spec.repeats = "average"``, then their forces are averaged).
"""
from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import multiprocessing as mp
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.characteristics import pvp_from_cycles
from ..conventions import Direction
from ..errors import DamperlabError, DamperlabWarning
from ..measurements.channels import ReadOptions
from ..measurements.conventions import static_gas_force
from ..measurements.filtering import THESIS_ORDER
from ..measurements.measurement import Measurement, load_measurement
from ..measurements.processing import process_measurement
from ..measurements.sanity import checked
from .parts import SERIAL_KEY, RunRef, expand_parts, serial_of
from .spec import STROKES, Gas, Repeats, Spec, Target
from .stats import Capability, batch_yield, capability

#: the cut-off of ``damperlab pvp`` (the thesis' 220 Hz, Section 3.4.1); a record sampled too slowly for it is
#: filtered at the residual analysis' cut-off instead, as pvp does
CUTOFF_HZ = 220.0
#: a run's stroke may differ from the spec's amplitude by this fraction (the 5 % of a PVP's amplitude check)
AMPLITUDE_TOLERANCE = 0.05


@dataclasses.dataclass(frozen=True)
class RunPoint:
    """One peak-velocity point of a run, as judged: resisting force, gas force subtracted when the spec says so.

    Parameters
    ----------
    run : str
        The run file.
    direction : Direction
        The stroke.
    v_mps : float
        Peak speed of the run in that stroke [m/s].
    F_N : float
        Resisting force at the peak [N].
    """
    run: str
    direction: Direction
    v_mps: float
    F_N: float


@dataclasses.dataclass(frozen=True)
class Refusal:
    """A run that was not judged, and why.

    Parameters
    ----------
    run : str
        The run file.
    serial : str
        The part it belongs to.
    reason : str
        Why it was refused.
    """
    run: str
    serial: str
    reason: str


@dataclasses.dataclass(frozen=True)
class PointVerdict:
    """The verdict of one target of one part.

    Parameters
    ----------
    target : Target
        The spec's target.
    F_N : float
        The part's resisting force there [N] (the mean of its runs with ``repeats = "average"``).
    v_measured_mps : float
        The runs' peak speed [m/s].
    runs : tuple of str
        The runs it comes from.
    """
    target: Target
    F_N: float
    v_measured_mps: float
    runs: tuple[str, ...]

    @property
    def margin(self) -> float:
        """min(F - lo_N, hi_N - F) [N]: >= 0 inside the band (0 on an edge), < 0 outside."""
        return judge_point(self.target, self.F_N)[0]

    @property
    def passed(self) -> bool:
        """lo_N <= F <= hi_N (a force on an edge passes)."""
        return judge_point(self.target, self.F_N)[1]

    def to_dict(self) -> dict[str, Any]:
        """The point as ``damperlab qa --json`` gives it."""
        t = self.target
        return {"direction": str(t.direction), "v_mps": t.v_mps, "F_N": self.F_N, "lo_N": t.lo_N, "hi_N": t.hi_N,
                "margin": self.margin, "pass": self.passed, "F_target_N": t.F_N,
                "v_measured_mps": self.v_measured_mps, "runs": list(self.runs)}


@dataclasses.dataclass(frozen=True)
class PartVerdict:
    """The verdict of one part: every target's point.

    Parameters
    ----------
    serial : str
        The part's serial number.
    points : tuple of PointVerdict
        One per target of the spec, in the spec's order.
    runs : tuple of str
        The part's runs.
    """
    serial: str
    points: tuple[PointVerdict, ...]
    runs: tuple[str, ...]

    @property
    def passed(self) -> bool:
        """Every point passes."""
        return all(p.passed for p in self.points)

    @property
    def failed(self) -> list[PointVerdict]:
        """The points that fail."""
        return [p for p in self.points if not p.passed]

    def to_dict(self) -> dict[str, Any]:
        """The part as ``damperlab qa --json`` gives it."""
        return {"serial": self.serial, "pass": self.passed, "points": [p.to_dict() for p in self.points],
                "runs": list(self.runs)}


@dataclasses.dataclass(frozen=True)
class BatchResult:
    """A judged batch: the parts' verdicts, the capability per target, and what was refused.

    Parameters
    ----------
    spec : Spec
        The spec judged against.
    parts : tuple of PartVerdict
        The judged parts, in serial order.
    refused : tuple of Refusal
        Runs that were not judged.
    not_judged : tuple of (str, str)
        (serial, reason) of parts their refused runs left without a run for a target.
    warnings : tuple of str
        What the reading and processing of the runs warned about, each naming its run.
    """
    spec: Spec
    parts: tuple[PartVerdict, ...]
    refused: tuple[Refusal, ...] = ()
    not_judged: tuple[tuple[str, str], ...] = ()
    warnings: tuple[str, ...] = ()

    @property
    def stats(self) -> list[tuple[Target, Capability]]:
        """(target, its capability over the judged parts) for each target of the spec."""
        out = []
        for i, t in enumerate(self.spec.targets):
            out.append((t, capability([p.points[i].F_N for p in self.parts], t.lo_N, t.hi_N)))
        return out

    @property
    def yield_(self) -> float | None:
        """The fraction of judged parts that passed (None: no part judged)."""
        return batch_yield([p.passed for p in self.parts])

    def to_dict(self) -> dict[str, Any]:
        """What ``damperlab qa --json`` prints: spec, parts, stats, yield, refused runs and parts not judged."""
        return {"spec": {"name": self.spec.name, "file": self.spec.source, "hash": self.spec.hash},
                "band_rule": "a point passes when lo_N <= F_N <= hi_N (a force on a band edge passes); margin = "
                             "min(F_N - lo_N, hi_N - F_N), negative outside",
                "parts": [p.to_dict() for p in self.parts],
                "stats": [{"direction": str(t.direction), "v_mps": t.v_mps, "mean_N": c.mean, "std_N": c.std,
                           "cp": c.cp, "cpk": c.cpk, "n": c.n, "lo_N": t.lo_N, "hi_N": t.hi_N}
                          for t, c in self.stats],
                "yield": self.yield_, "n_parts": len(self.parts),
                "n_passed": sum(p.passed for p in self.parts),
                "refused": [dataclasses.asdict(r) for r in self.refused],
                "not_judged": [{"serial": s, "reason": r} for s, r in self.not_judged],
                "warnings": list(self.warnings)}


def judge_point(target: Target, F: float) -> tuple[float, bool]:
    """(margin [N], pass) of resisting force *F* against *target*'s band, by the band-edge rule of the module.

    Parameters
    ----------
    target : Target
        The band.
    F : float
        The resisting force [N].
    """
    margin = min(F - target.lo_N, target.hi_N - F)
    return float(margin), bool(target.lo_N <= F <= target.hi_N)


def run_temperature(m: Measurement) -> float | None:
    """The run's mean temperature [degC]: its temperature channel, else a numeric metadata ``temperature_C``.

    Parameters
    ----------
    m : Measurement
        The run.
    """
    if m.temperature is not None:
        return float(np.mean(m.temperature))
    v = m.metadata.get("temperature_C")
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def temperature_refusal(spec: Spec, m: Measurement) -> str | None:
    """Why *m* is refused by ``spec.temperature_C`` (None: it is inside, or the spec gives no window).

    Parameters
    ----------
    spec : Spec
        The spec.
    m : Measurement
        The run.
    """
    if spec.temperature_C is None:
        return None
    lo, hi = spec.temperature_C
    T = run_temperature(m)
    if T is None:
        return (f"no temperature recorded (no temperature channel, no temperature_C in its metadata); "
                f"spec.temperature_C = [{lo:g}, {hi:g}] asks for one")
    if not lo <= T <= hi:
        return f"temperature {T:.3g} degC lies outside spec.temperature_C = [{lo:g}, {hi:g}]"
    return None


def cycle_points(m: Measurement, cycles: int, gas: Gas, *, cutoff: float | str = CUTOFF_HZ,
                 order: int = THESIS_ORDER) -> tuple[list[RunPoint], float]:
    """The two peak-velocity points (compression, rebound) of a sine run as judged, and its stroke amplitude [m].

    Processed as ``damperlab pvp`` does (see the module docstring): filtered, the last *cycles* complete cycles
    averaged, the forces picked at the velocity peaks, the static gas force subtracted when *gas* says so, and
    turned into resisting forces.

    Parameters
    ----------
    m : Measurement
        The run, a sine.
    cycles : int
        Complete cycles averaged (the last ones).
    gas : Gas
        Subtract the static gas force of the averaged cycle, or include it.
    cutoff : float or "auto"
        Force cut-off [Hz] (default: pvp's 220 Hz; "auto" also where it lies above 0.45 of the sample rate).
    order : int
        Butterworth order.
    """
    c: float | str = cutoff
    if not isinstance(c, str) and c >= 0.45 * m.sample_rate:
        c = "auto"
    try:
        # a cut-off given filters once: the residual analysis is not asked for here
        p = process_measurement(m, cutoff=c, order=order, n_cycles=cycles, average=True)
    except DamperlabError as exc:
        msg = str(exc)
        raise DamperlabError(msg if msg.startswith(m.label) else f"{m.label}: {msg}") from None
    avg = p.average
    assert avg is not None                      # average=True: averaged, or refused
    amp = 0.5 * float(np.ptp(avg.x))
    pvp = pvp_from_cycles([(avg.v, avg.F)], freqs=[avg.freq], amplitude=amp)
    F_gas = static_gas_force(avg.x, avg.F) if gas is Gas.SUBTRACT else 0.0
    out = []
    for v, F, d in zip(pvp.v_peak, pvp.F, pvp.direction, strict=True):
        direction = Direction(d)
        resisting = (F - F_gas) if direction is Direction.REBOUND else -(F - F_gas)
        out.append(RunPoint(m.label, direction, float(v), float(resisting)))
    return out, amp


def run_points(spec: Spec, m: Measurement) -> tuple[list[RunPoint], str | None]:
    """The run's two judged points (:func:`cycle_points` with the spec's cycles and gas) and a refusal reason for
    its stroke (None: within :data:`AMPLITUDE_TOLERANCE` of ``spec.amplitude``).

    Parameters
    ----------
    spec : Spec
        The spec (cycles averaged, gas handling, amplitude).
    m : Measurement
        The run, a sine at the spec's stroke.
    """
    pts, amp = cycle_points(m, spec.cycles, spec.gas)
    why = None
    if abs(amp / spec.amplitude_m - 1.0) > AMPLITUDE_TOLERANCE:
        why = (f"stroke amplitude {amp * 1e3:.4g} mm differs from spec.amplitude = {spec.amplitude_m * 1e3:.4g} mm "
               f"by more than {AMPLITUDE_TOLERANCE:.0%}")
    return pts, why


def match_target(spec: Spec, point: RunPoint) -> int | None:
    """Index of the spec's target that *point* belongs to (its direction, its speed within the tolerance).

    Parameters
    ----------
    spec : Spec
        The spec.
    point : RunPoint
        A run's point.
    """
    for i, t in enumerate(spec.targets):
        if t.direction is point.direction and abs(point.v_mps - t.v_mps) <= spec.velocity_tolerance * t.v_mps:
            return i
    return None


def judge_part(spec: Spec, serial: str, points: Sequence[RunPoint], runs: Sequence[str],
               refused: Sequence[Refusal] = ()) -> PartVerdict | str:
    """The part's verdict from its runs' points; a reason string when refused runs left a target without a run.

    Parameters
    ----------
    spec : Spec
        The spec.
    serial : str
        The part's serial.
    points : sequence of RunPoint
        The points of the part's judged runs.
    runs : sequence of str
        The part's runs (all, refused ones included).
    refused : sequence of Refusal
        The part's refused runs.
    """
    by_target: dict[int, list[RunPoint]] = {}
    for pt in points:
        i = match_target(spec, pt)
        if i is not None:
            by_target.setdefault(i, []).append(pt)
    verdicts = []
    for i, t in enumerate(spec.targets):
        got = by_target.get(i, [])
        if not got:
            if refused:
                return (f"no judged run for {t.key} ({t.direction} at {t.v_mps:g} m/s): "
                        + "; ".join(f"{Path(r.run).name} refused" for r in refused))
            have = sorted({round(p.v_mps, 4) for p in points if p.direction is t.direction})
            raise DamperlabError(f"part {serial}: {t.key}.v_mps = {t.v_mps:g} m/s ({t.direction}): no run of the part "
                                 f"reaches it within spec.velocity_tolerance = {spec.velocity_tolerance:g} (its runs "
                                 f"reach {', '.join(f'{v:g}' for v in have) or 'none'} m/s)")
        if len(got) > 1 and spec.repeats is Repeats.REFUSE:
            raise DamperlabError(f"part {serial}: runs {', '.join(Path(p.run).name for p in got)} are all at {t.key} "
                                 f"({t.direction} at {t.v_mps:g} m/s); give one run per velocity, or set "
                                 "spec.repeats = \"average\" to average them")
        verdicts.append(PointVerdict(t, float(np.mean([p.F_N for p in got])), float(np.mean([p.v_mps for p in got])),
                                     tuple(p.run for p in got)))
    return PartVerdict(serial, tuple(verdicts), tuple(runs))


def _raw_field(options: ReadOptions, path: Path, key: str) -> dict[str, str]:
    """{key: the text of file-name field *key*} as the profile's pattern matches it (the metadata holds the field
    as a number where it looks like one: a serial 0042 would lose its zeros); {} when there is none."""
    prof = options.profile
    rx = prof.regex() if prof is not None and not isinstance(prof, str) else None
    if rx is None:
        return {}
    m = rx.match(Path(path.name.removesuffix(".gz")).stem)
    return {key: m.group(key)} if m is not None and key in m.groupdict() else {}


def _judge_run(spec: Spec, ref: RunRef, options: ReadOptions, serial_key: str
               ) -> tuple[str, str, list[RunPoint], str | None, list[str]]:
    """(serial, label, points, refusal reason, warnings) of one run; warnings are caught and returned, so that
    runs judged in worker processes report them as those judged here do."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DamperlabWarning)
        m = checked(load_measurement(ref.path, options), "qa")
        serial = serial_of(ref, {**m.metadata, **_raw_field(options, ref.path, serial_key)}, serial_key)
        why = temperature_refusal(spec, m)
        pts: list[RunPoint] = []
        if why is None:
            pts, why = run_points(spec, m)
    said = [f"{m.label}: {w.message}" for w in caught if issubclass(w.category, DamperlabWarning)]
    for w in caught:
        if not issubclass(w.category, DamperlabWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return serial, m.label, ([] if why else pts), why, said


def _judge_runs(spec: Spec, refs: Sequence[RunRef], opts: ReadOptions, serial_key: str, workers: int,
                progress: Callable[[int, int], None] | None) -> list[tuple[str, str, list[RunPoint], str | None,
                                                                            list[str]]]:
    if workers <= 1 or len(refs) < 2 * workers:
        out = []
        for k, ref in enumerate(refs):
            out.append(_judge_run(spec, ref, opts, serial_key))
            if progress is not None:
                progress(k + 1, len(refs))
        return out
    # spawn, not fork: a forked copy of a process whose numba or BLAS threads are running may deadlock
    try:
        with cf.ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
            futures = [pool.submit(_judge_run, spec, ref, opts, serial_key) for ref in refs]
            for k, _ in enumerate(cf.as_completed(futures)):
                if progress is not None:
                    progress(k + 1, len(refs))
            return [f.result() for f in futures]
    except BrokenProcessPool:
        raise DamperlabError(f"workers = {workers}: a worker process ended abruptly (out of memory, killed, or a "
                             "script run from stdin, which spawned processes cannot import); run with one worker") \
            from None


def judge_batch(spec: Spec, parts: Sequence[str | Path], *, options: ReadOptions | None = None,
                serial_key: str = SERIAL_KEY, workers: int = 1,
                progress: Callable[[int, int], None] | None = None) -> BatchResult:
    """Judge the parts of *parts* (files, part folders, batch folders: :mod:`damperlab.qa.parts`) against *spec*.

    The input files are only read.

    Parameters
    ----------
    spec : Spec
        The spec.
    parts : sequence of str or pathlib.Path
        The PARTS arguments.
    options : ReadOptions, optional
        How the files are read (columns, signs, profile with a ``{serial}`` field).
    serial_key : str
        The metadata key of the serial number.
    workers : int
        Processes that read and process the runs (1: this one).
    progress : callable, optional
        Called with (runs done, runs in all) after each run.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise DamperlabError(f"workers = {workers!r} must be a whole number >= 1")
    refs = expand_parts(parts)
    opts = options or ReadOptions()
    by_part: dict[str, dict[str, list]] = {}
    said: list[str] = []
    for serial, label, pts, why, notes in _judge_runs(spec, refs, opts, serial_key, workers, progress):
        entry = by_part.setdefault(serial, {"points": [], "runs": [], "refused": []})
        entry["runs"].append(label)
        entry["points"] += pts
        said += notes
        if why is not None:
            entry["refused"].append(Refusal(label, serial, why))
    verdicts, not_judged, refused = [], [], []
    for serial in sorted(by_part):
        e = by_part[serial]
        refused += e["refused"]
        v = judge_part(spec, serial, e["points"], e["runs"], e["refused"])
        if isinstance(v, str):
            not_judged.append((serial, v))
        else:
            verdicts.append(v)
    return BatchResult(spec, tuple(verdicts), tuple(refused), tuple(not_judged), tuple(said))


def plot_data(result: BatchResult) -> tuple[dict[str, dict[str, list[float]]], list[tuple[str, dict[str, Any]]]]:
    """The arrays of :func:`damperlab.plotting.qa.plot_bands` for *result*: the bands per direction and each part's
    points.

    Parameters
    ----------
    result : BatchResult
        The judged batch.
    """
    spec = result.spec
    bands: dict[str, dict[str, list[float]]] = {}
    for d in STROKES:
        ts = sorted((t for t in spec.targets if t.direction is d), key=lambda t: t.v_mps)
        if not ts:
            continue
        b: dict[str, list[float]] = {"v": [t.v_mps for t in ts], "lo": [t.lo_N for t in ts],
                                     "hi": [t.hi_N for t in ts], "nominal": [t.F_N for t in ts]}
        for band in spec.bands:
            if band.direction is d:
                lo, hi = band.edges(np.array(band.F_N))
                b.update(curve_v=list(band.v_mps), curve_lo=lo.tolist(), curve_hi=hi.tolist())
        bands[str(d)] = b
    parts = []
    for p in result.parts:
        by: dict[str, Any] = {}
        for name in bands:
            pts = sorted((pt for pt in p.points if str(pt.target.direction) == name), key=lambda pt: pt.target.v_mps)
            by[name] = ([pt.target.v_mps for pt in pts], [pt.F_N for pt in pts], [pt.passed for pt in pts])
        parts.append((p.serial, by))
    return bands, parts
