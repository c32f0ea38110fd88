"""The quality gate of a fit: a :class:`Verdict` that ``damperlab fit`` and ``damperlab identify`` print first.

A fit fails when

- a fitted correlation explains its runs worse than their mean does: R^2 < 0 (the coefficient of
  determination of zeta the thesis quotes with (5.3)-(5.6)); or
- a held-out run is predicted with E_NRMS (5.7) above ``max_enrms``: by default 10 %, since the thesis'
  damper model is validated within 6-7 % on its held-out runs (Section 5.3, Fig. 5.7). A run that is
  never fitted counts: a held-out run, and for ``identify`` without held-out runs each run's
  leave-one-setting-out prediction; a held-out run whose prediction diverged fails.

The CLI still writes every output and exits with :data:`EXIT_FAILED` when the verdict fails.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from typing import Any

from ..errors import DamperlabError

#: largest held-out E_NRMS (5.7) of a passing fit, as a fraction: the thesis validates within 6-7 % (Section 5.3)
DEFAULT_MAX_ENRMS = 0.10
#: the exit status of a command whose fit fails its verdict (2 stays bad input, 3 an internal error)
EXIT_FAILED = 4


@dataclasses.dataclass(frozen=True)
class Verdict:
    """Whether a fit passed its quality gate, and why not.

    Parameters
    ----------
    passed : bool
        True when no fitted R^2 is below 0 and no held-out E_NRMS (5.7) exceeds the threshold.
    reasons : list of str
        One sentence per failed check (empty when it passed).
    max_enrms : float
        The threshold the held-out E_NRMS was held to (fraction).
    """
    passed: bool
    reasons: list[str] = dataclasses.field(default_factory=list)
    max_enrms: float = DEFAULT_MAX_ENRMS

    def line(self) -> str:
        """``verdict: PASS`` or ``verdict: FAIL: <reasons>``, the CLI's first line."""
        return "verdict: PASS" if self.passed else "verdict: FAIL: " + "; ".join(self.reasons)

    def to_dict(self) -> dict[str, Any]:
        """The ``"verdict"`` block of the JSON summaries: passed, reasons, max_enrms (fraction)."""
        return {"passed": self.passed, "reasons": list(self.reasons), "max_enrms": self.max_enrms}


def check_max_enrms(max_enrms: float) -> float:
    """*max_enrms* (fraction) if it is a finite number > 0, else a one-line error naming it in per cent.

    Parameters
    ----------
    max_enrms : float
        The held-out E_NRMS threshold (fraction).
    """
    if isinstance(max_enrms, bool) or not isinstance(max_enrms, (int, float)):
        raise DamperlabError(f"max_enrms = {max_enrms!r} must be a number (a fraction, 0.10 for 10 %)")
    if not (math.isfinite(max_enrms) and max_enrms > 0):
        raise DamperlabError(f"--max-enrms {100 * max_enrms:g} % must be a finite percentage > 0 "
                             "(the thesis validates within 6-7 %)")
    return float(max_enrms)


def judge(r2: Mapping[str, float], held_out: Iterable[tuple[str, float | None]], *,
          max_enrms: float = DEFAULT_MAX_ENRMS) -> Verdict:
    """The verdict of a fit from its R^2 values and its held-out runs' E_NRMS (5.7).

    Parameters
    ----------
    r2 : Mapping[str, float]
        Name -> the coefficient of determination of each fitted correlation (NaN: undefined, not judged).
    held_out : iterable of (str, float or None)
        (run, E_NRMS as a fraction) of each run that was predicted without being fitted; None: the prediction
        diverged.
    max_enrms : float
        Largest E_NRMS (fraction) of a passing held-out run.
    """
    max_enrms = check_max_enrms(max_enrms)
    reasons = [f"{name} = {value:.3g} is below 0: the fitted correlation explains its runs worse than their mean"
               for name, value in r2.items() if math.isfinite(value) and value < 0]
    for run, e in held_out:
        if e is None or not math.isfinite(e):
            reasons.append(f"held-out run {run}: the fitted damper's prediction diverged")
        elif e > max_enrms:
            reasons.append(f"held-out run {run}: E_NRMS (5.7) = {100 * e:.3g} % exceeds --max-enrms "
                           f"{100 * max_enrms:g} %")
    return Verdict(not reasons, reasons, max_enrms)


def judge_campaign_fit(fit: Any, max_enrms: float = DEFAULT_MAX_ENRMS) -> Verdict:
    """The verdict of a two-stage campaign fit: the R^2 of its correlations, E_NRMS of its validation runs.

    Parameters
    ----------
    fit : damperlab.fit.pipeline.CampaignFit
        The campaign fit (read for its ``correlations`` and ``validation``; the results import this module).
    max_enrms : float
        Largest E_NRMS (fraction) of a passing held-out run.
    """
    return judge({f"r2_{k}": c.r2 for k, c in fit.correlations.items()},
                 [(v.run, v.e_nrms) for v in fit.validation], max_enrms=max_enrms)


def judge_identification(ident: Any, max_enrms: float = DEFAULT_MAX_ENRMS) -> Verdict:
    """The verdict of an identification: E_NRMS of its held-out runs, or of its cross-validated predictions.

    ``identify`` fits no correlation, so there is no R^2 to judge; its runs that were never fitted are the
    held-out ones, or without them each run's leave-one-setting-out prediction (``e_nrms_cv``).

    Parameters
    ----------
    ident : damperlab.fit.identification.Identification
        The identification (read for its runs; the results import this module).
    max_enrms : float
        Largest E_NRMS (fraction) of a passing held-out run.
    """
    held = [(r.file, r.e_nrms) for r in ident.held_out()]
    if not held:
        held = [(f"{r.file} (cross-validated)", r.e_nrms_cv) for r in ident.runs if r.e_nrms_cv is not None]
    return judge({}, held, max_enrms=max_enrms)


__all__ = ["Verdict", "judge", "judge_campaign_fit", "judge_identification", "check_max_enrms",
           "DEFAULT_MAX_ENRMS", "EXIT_FAILED"]
