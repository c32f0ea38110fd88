"""Checks of a measured record that every command reading one applies (issue 17).

:func:`check_record` refuses records whose numbers would mean nothing (a
position that never moves, a force beyond any damper, a metadata frequency
that is not a frequency or that the position does not follow);
:func:`record_warnings` names what is suspicious but may be real (a clipped or
saturated load cell, a force that contradicts the sign convention stated for
the file); a force that looks flipped with no convention stated is refused
(:func:`checked`). Both are
called by ``process``, ``pvp``, ``characterise`` and ``compare`` through
:func:`checked`, and the warnings travel in the record's metadata
(``warnings``), so every command's JSON summary carries them; ``fit`` keeps its
stricter checks of :mod:`damperlab.fit.campaign` (it refuses such runs, with :func:`check_convention`).
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import DamperlabError, MeasurementWarning, warn
from .channels import SIGN_UNSTATED
from .conventions import flipped_sign
from .cycles import estimate_frequency
from .measurement import Measurement

#: a position whose 1st-99th percentile range is below this does not move (LVDT noise is ~20 um RMS)
MIN_TRAVEL_M = 1.0e-4
#: a force beyond this is no damper's (the TU/e rig's load cell is +-10 kN, Section 3.1)
MAX_FORCE_N = 1.0e6
#: the metadata frequency and the one the position's crossings give may differ by this fraction
FREQ_TOLERANCE = 0.05
#: fewest whole cycles a record must hold for cycle averages and comparisons (the first is start-up)
MIN_CYCLES = 2.0
#: a force within this fraction of the load-cell range counts as saturated
SATURATION_FRACTION = 0.995
#: this many consecutive samples exactly at the record's extreme force count as a clipped (flat-topped) signal;
#: with 8 N of noise on the load cell, two equal neighbours at the extreme already have a tiny chance
CLIP_RUN = 5


def clipped_extremes(F: np.ndarray) -> list[tuple[float, int]]:
    """(extreme force [N], longest run of consecutive samples exactly at it) for the maximum, then the minimum,
    of *F*, where that run holds at least :data:`CLIP_RUN` samples: a clipped (flat-topped) acquisition."""
    out = []
    for extreme in (float(F.max()), float(F.min())):
        at = np.flatnonzero(F == extreme)
        if at.size >= CLIP_RUN:
            longest = max(len(s) for s in np.split(at, np.flatnonzero(np.diff(at) != 1) + 1))
            if longest >= CLIP_RUN:
                out.append((extreme, int(longest)))
    return out


def check_convention(m: Measurement, name: str) -> None:
    """Refuse a run recorded with the force or the position in the other sign convention (Section 4.1, (4.5)).

    In damperlab's convention x grows in compression and the load-cell force is
    negative in compression, so the force while the rod moves in (v > 0) lies
    below the force while it moves out (v < 0), whatever the gas force. A
    flipped force or position column reverses that order: the one detection of
    the readers, :func:`damperlab.measurements.conventions.flipped_sign`. ``fit`` refuses such a run
    (:mod:`damperlab.fit.campaign`); the other commands refuse a record only when its file states no
    convention (:func:`checked`).

    Parameters
    ----------
    m : Measurement
        The run: position [m] and force [N].
    name : str
        The run's name, for the message.
    """
    sides = flipped_sign(m.x, m.F, m.sample_rate)
    if sides is not None:
        f_c, f_r = sides
        raise DamperlabError(f"run {name}: the force while compressing (median {f_c:.0f} N) is above the force while "
                             f"rebounding ({f_r:.0f} N); damperlab reads x as the compression from full extension "
                             "and F as negative in compression (Section 4.1, (4.5)), so flip the sign of the force "
                             "column (or of the position column) of this run")


def check_record(m: Measurement) -> None:
    """Refuse a record whose results would mean nothing; the message names the file, the value and the rule.

    Parameters
    ----------
    m : Measurement
        The rig record: travel [m], force [N] and frequency [Hz] are checked.
    """
    label = m.label
    lo, hi = np.percentile(m.x, [1.0, 99.0])
    if hi - lo < MIN_TRAVEL_M:
        raise DamperlabError(f"{label}: the position moves only {1e3 * (hi - lo):.3g} mm (1st to 99th percentile); "
                             f"a damper test needs at least {1e3 * MIN_TRAVEL_M:g} mm of travel, so this record "
                             "has no cycles, velocities or damping to report")
    peak = float(np.max(np.abs(m.F)))
    if peak > MAX_FORCE_N:
        raise DamperlabError(f"{label}: the force reaches {peak:.3g} N, beyond {MAX_FORCE_N:g} N, which no damper "
                             "or load cell gives (a unit or column mix-up?)")
    freq = m.excitation_frequency()
    if freq is not None:
        if not (math.isfinite(freq) and freq > 0):
            raise DamperlabError(f"{label}: the metadata give the excitation frequency {freq:g} Hz; it must be a "
                                 "finite number > 0 (correct or remove freq_hz)")
        if freq * m.span < MIN_CYCLES + 0.5:
            return                    # too short to check: refused by the commands that need cycles (check_cycles)
        try:
            seen = estimate_frequency(m.t, m.x)
        except DamperlabError:
            raise DamperlabError(f"{label}: the metadata give an excitation frequency of {freq:g} Hz, but the "
                                 "position is not periodic; correct or remove freq_hz") from None
        if abs(seen - freq) > FREQ_TOLERANCE * freq:
            raise DamperlabError(f"{label}: the metadata give an excitation frequency of {freq:g} Hz, but the "
                                 f"position repeats at {seen:.4g} Hz (more than {FREQ_TOLERANCE:.0%} apart); "
                                 "correct freq_hz or the excitation text")


def record_warnings(m: Measurement) -> list[str]:
    """What looks wrong with a record but may be real: clipped or saturated force, a flipped sign convention.

    Parameters
    ----------
    m : Measurement
        The rig record.
    """
    out = []
    rng = m.metadata.get("load_cell_range_N")
    peak = float(np.max(np.abs(m.F)))
    if rng is not None and isinstance(rng, (int, float)) and peak >= SATURATION_FRACTION * float(rng):
        out.append(f"the force reaches {peak:.6g} N, the load cell's range of +-{float(rng):g} N "
                   "(load_cell_range_N): the signal is saturated, so its peaks are not the damper's")
    for extreme, longest in clipped_extremes(m.F):
        out.append(f"the force stays at exactly {extreme:.6g} N for {longest} consecutive samples (at "
                   f"least {CLIP_RUN} count as clipped): the acquisition clipped the signal, so peak "
                   "forces, energies and comparisons from it are too low")
    sides = None if SIGN_UNSTATED in m.metadata else flipped_sign(m.x, m.F, m.sample_rate)
    if sides is not None:              # the file's convention was stated (or is damperlab's own) and contradicts it
        out.append(f"the force while compressing (median {sides[0]:.0f} N) is above the force while rebounding "
                   f"({sides[1]:.0f} N) in the sign convention stated for the file; "
                   "damperlab reads x as the compression from full extension and F as negative in compression "
                   "(Section 4.1, (4.5)), so check the stated convention or flip the sign of the force column (or of "
                   "the position column)")
    return out


def checked(m: Measurement, command: str | None = None) -> Measurement:
    """*m* after :func:`check_record`, with :func:`record_warnings` added to its metadata ``warnings`` (which
    every command's JSON summary lists), each also raised as a MeasurementWarning.

    A record whose force looks recorded in the other sign convention, read without its convention stated
    (the reader's ``sign_convention_unstated``), is refused, naming the options that state it: it is not
    flipped on a guess, because the record cannot tell a force positive in compression from a position that
    grows in extension (either reverses the order of the two strokes' forces, but each gives another curve,
    :mod:`damperlab.measurements.conventions`), and processed as it is it gives a CVP, PVP and energies of the wrong
    sign. A stated convention that the record contradicts is a warning (the statement wins).

    Parameters
    ----------
    m : Measurement
        The rig record.
    command : str, optional
        The command reading it (not used by the checks).
    """
    if SIGN_UNSTATED in m.metadata:
        raise DamperlabError(f"{m.label}: {m.metadata[SIGN_UNSTATED]}")
    check_record(m)
    found = record_warnings(m)
    if not found:
        return m
    for w in found:
        warn(f"{m.label}: {w}", MeasurementWarning, stacklevel=2)
    meta = dict(m.metadata)
    meta["warnings"] = "; ".join(([str(meta["warnings"])] if "warnings" in meta else []) + found)
    return m.replace(metadata=meta)


def check_cycles(label: str, freq: float | None, duration: float, command: str) -> None:
    """Refuse a periodic record shorter than :data:`MIN_CYCLES` cycles for *command*.

    *duration* is the time the samples cover (:attr:`Measurement.span`, one step more than first to last
    sample): a record of two whole cycles of m samples each spans two periods, where its first-to-last time
    is a step short of them. The count in the message is written with as many digits as it takes to differ
    from the least accepted.

    Parameters
    ----------
    label : str
        Names the record in messages.
    freq : float, optional
        Excitation frequency [Hz] (None: nothing is checked).
    duration : float
        Time the record's samples cover [s] (samples / sample rate).
    command : str
        The command, named in the message.
    """
    if freq is None or not math.isfinite(freq) or freq <= 0:
        return
    cycles = freq * duration
    # 1e-9: the rounding of the sample times, far below one sample of any record (1e-4 of a cycle or more)
    if cycles < MIN_CYCLES * (1.0 - 1e-9):
        shown = next(text for text in (f"{cycles:.{d}g}" for d in range(3, 17)) if float(text) < MIN_CYCLES)
        raise DamperlabError(f"{label}: the record holds {shown} cycle(s) of {freq:g} Hz; {command} needs at "
                             f"least {MIN_CYCLES:g} (the first cycle carries the start-up transient, so one cycle "
                             "gives no steady loop)")


def reversals(x: np.ndarray, hysteresis: float = 0.1) -> int:
    """Turns of the position: a local extreme counts once the position has moved back by *hysteresis* of its
    1st-99th percentile range (so sensor noise makes none). A single sine cycle from one end of the stroke
    has one, N cycles have 2N - 1; a step or a ramp has none.

    Parameters
    ----------
    x : numpy.ndarray
        Rod position [m].
    hysteresis : float
        Fraction of the position's 1st-99th percentile range it must move back by for a turn to count.
    """
    x = np.asarray(x, dtype=float)
    lo, hi = np.percentile(x, [1.0, 99.0])
    band = hysteresis * float(hi - lo)
    if not band > 0:
        return 0
    x0 = float(x[0])
    turns, direction, top, bottom = 0, 0, x0, x0
    for v in x[:: max(1, x.size // 200_000)].tolist():       # thinned: a turn spans many samples
        if direction >= 0:
            top = max(top, v)
            if v < top - band:                                  # the motion turned down
                turns += 1 if direction > 0 or top > x0 + band else 0
                direction, bottom = -1, v
                continue
        if direction <= 0:
            bottom = min(bottom, v)
            if v > bottom + band:                               # the motion turned up
                turns += 1 if direction < 0 or bottom < x0 - band else 0
                direction, top = 1, v
    return turns


def check_trajectory_cycles(label: str, x: np.ndarray, command: str) -> None:
    """Refuse a record without a frequency whose position turns back, but fewer than :data:`MIN_CYCLES` cycles.

    A trajectory that never turns (a step, a ramp) or one with many turns (a chirp, a road) is a sound input
    for a comparison; a motion that turns back only once or twice is one cycle of a test whose first cycle is
    the start-up transient of the model (it starts at rest, the damper did not), so its E_RMS and E_NRMS
    would measure that transient and nothing else.

    Parameters
    ----------
    label : str
        Names the record in messages.
    x : numpy.ndarray
        Rod position [m].
    command : str
        The command, named in the message.
    """
    n = reversals(x)
    needed = int(2 * MIN_CYCLES - 1)
    if 0 < n < needed:
        raise DamperlabError(f"{label}: the position turns back {n} time(s), about {(n + 1) / 2:.3g} cycle(s), and "
                             f"the file gives no freq_hz; {command} needs at least {MIN_CYCLES:g} cycles ({needed} "
                             "turns) of a back-and-forth motion (the first cycle carries the model's start-up "
                             "transient, so one cycle gives a number without meaning)")


__all__ = ["check_record", "check_convention", "record_warnings", "checked", "check_cycles", "check_trajectory_cycles", "reversals",
           "MIN_TRAVEL_M", "MAX_FORCE_N"]
