"""A spec run as a programme on the test rig (issue 26): for each part installed, one sine per target speed at the
spec's stroke (``spec.cycles`` + 1 cycles: the first carries the start-up), every run checked against the rig's
limits before the ram moves (:func:`damperlab.rig.session.check_programme`), run through the procedure of
Section 3.3 and kept in the lab store, then the part judged as soon as its last run is in.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from ..errors import DamperlabError
from ..rig.dimensions import DamperDimensions, sine
from ..rig.programme import ProgrammeRun
from ..rig.session import check_programme, run_programme
from ..rig.store import LabStore
from .judge import BatchResult, PartVerdict, Refusal, RunPoint, judge_part, run_points, temperature_refusal
from .spec import Spec
from .synthetic import sine_freq


def spec_programme(spec: Spec, dims: DamperDimensions) -> list[ProgrammeRun]:
    """One sine per target speed of *spec*, about mid-stroke, with ``spec.cycles`` + 1 cycles.

    Parameters
    ----------
    spec : Spec
        The spec.
    dims : DamperDimensions
        The installed damper's dimensions.
    """
    return [ProgrammeRun(None, sine(sine_freq(v, spec.amplitude_m), spec.amplitude_m, float(spec.cycles + 1), dims),
                         v) for v in spec.velocities]


def run_spec(spec: Spec, rig: Any, store: LabStore, params: Any, dims: DamperDimensions, serials: Sequence[str],
             note: str = "", *, after_part: Callable[[PartVerdict | str, int], None] | None = None) -> BatchResult:
    """Run *spec* on *rig* for each part of *serials* in turn (the operator installs each) and judge each part
    when its runs are done; returns the batch.

    Parameters
    ----------
    spec : Spec
        The spec.
    rig : Rig
        The rig (virtual or a driver).
    store : LabStore
        Where every run is recorded.
    params : DamperParams
        The damper set under test (the virtual rig's specimen; the record's name and hash).
    dims : DamperDimensions
        Its dimensions.
    serials : sequence of str
        The parts' serial numbers, in the order they are tested.
    note : str
        The operator's note, on every run.
    after_part : callable, optional
        Called with the part's verdict (or the reason it was not judged) and its number after each part.
    """
    if not serials:
        raise DamperlabError("give the serial of each part to test (--serial SN, repeatable)")
    if len(set(serials)) != len(serials):
        raise DamperlabError(f"--serial repeats a serial ({', '.join(serials)}); give each part once")
    plan = check_programme(spec_programme(spec, dims), lambda _nc: params, dims, rig, spec.source)
    parts, refused_all, not_judged = [], [], []
    for k, serial in enumerate(serials, start=1):
        results = run_programme(plan, rig, store, dims, f"{note} part {serial}".strip())
        bad = [r for r in results if r["status"] != "complete"]
        if bad:
            raise DamperlabError(f"part {serial}: run {bad[0]['run_id']} is incomplete: {bad[0]['reason']}; the "
                                 f"test stopped after part {k - 1} of {len(serials)} (every run is stored)")
        points: list[RunPoint] = []
        refused, labels = [], []
        for r in results:
            m = store.measurement(r["run_id"])
            m = m.replace(metadata={**m.metadata, "serial": serial})
            label = f"run {r['run_id']}"
            labels.append(label)
            why = temperature_refusal(spec, m)
            if why is None:
                pts, why = run_points(spec, m)
                points += [RunPoint(label, p.direction, p.v_mps, p.F_N) for p in pts] if why is None else []
            if why is not None:
                refused.append(Refusal(label, serial, why))
        verdict = judge_part(spec, serial, points, labels, refused)
        refused_all += refused
        if isinstance(verdict, str):
            not_judged.append((serial, verdict))
        else:
            parts.append(verdict)
        if after_part is not None:
            after_part(verdict, k)
    return BatchResult(spec, tuple(parts), tuple(refused_all), tuple(not_judged))
