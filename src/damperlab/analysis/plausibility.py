"""Is a damper set physical? The plausibility checks of issue 23 (items 5 and 6), each a verdict with its figure.

Every check drives the set the way a dyno would and compares one measured figure with one rule:

- ``force_1mps``: |F| <= 10 kN in a full-stroke sine of 1 m/s peak velocity (the dyno's and the rating's limit);
- ``chambers_50kPa``: every pressure state stays above 50 kPa in that run, at the set's own gas charge;
- ``shims_below_yield``: the shims' clamp bending stress (:func:`damperlab.physics.shimstack.clamp_stress`) stays
  below their steel's yield strength in that run;
- ``cd_max``: no passage passes more than an ideal orifice of its throttle area: effective Cd <= 1 in that run;
- ``digressive``: gas-compensated, the slope of F(v) above 0.4 m/s is at most half the slope between 0.01 and
  0.05 m/s, in both directions (the PVP of full-stroke sines, Section 2.2.2);
- ``laminar_bleed``: at the soft end of the bleed, F ~ v^n with n <= 1.6 between 0.01 and 0.04 m/s (a laminar
  bleed; an orifice gives n = 2);
- ``no_lock``: after a 10 mm stroke in 50 ms in each direction and 0.55 s standing still (issue 23's case), the
  force has relaxed to within 5 % of the stroke's excursion (and 20 N) of the static force at that position, at
  the firm end of the bleed;
- ``mass_kept``: the oil mass drifts by at most 1e-6 (relative) through hard cavitation (the 1 m/s run at a
  third of the gas charge);
- ``adjuster_KEY``, one per adjuster (:func:`damperlab.params.adjusters`): gas-compensated at 0.05 m/s, in each
  direction it acts in, the force falls from the firm to the soft end by at least 2 % over every quarter of the
  range, and the firm end gives at least twice the soft end's force.

:func:`check_set` runs them; ``damperlab params check SET`` prints the table.
"""
from __future__ import annotations

import dataclasses
import math
import warnings
from typing import Any

import numpy as np

from ..errors import DamperlabWarning
from ..excitation import Sine, Trajectory
from ..models import model_of
from ..params import adjusters
from ..params.stack import params_stack
from ..solve import simulate
from .characteristics import pvp_from_model

F_LIMIT_N = 10e3                 #: the dyno's load cell and the damper's rating
P_CHAMBER_MIN_PA = 50e3          #: the lowest chamber pressure a designer accepts
DIGRESSIVE_RATIO = 0.5           #: slope above 0.4 m/s over the slope at 0.01-0.05 m/s, at most
LAMINAR_EXPONENT = 1.6           #: F ~ v^n of the soft bleed between 0.01 and 0.04 m/s, n at most
LOCK_FRACTION = 0.05             #: force left after the hold, of the stroke's excursion from the static force
LOCK_FLOOR_N = 20.0              #: ... and at least this many newtons (a load cell's resolution)
MASS_DRIFT_MAX = 1e-6            #: relative oil-mass drift through cavitation, at most
SPEED_TEST_MPS = 1.0             #: the peak velocity of the force, pressure, stress and Cd checks
ADJUSTER_SPEED = 0.05            #: where an adjuster's range is judged [m/s]
FIRM_RATIO = 2.0                 #: the firm end's force over the soft end's, at least
QUARTER_FALL = 0.02              #: the fall of the force over each quarter of an adjuster's range, at least
ACTS_RATIO = 1.1                 #: an adjuster acts in a direction where its firm end gives this much over its soft
LOW_SPEEDS = (0.01, 0.02, 0.04, 0.05)
HIGH_SPEEDS = (0.4, 0.7, 1.0)


@dataclasses.dataclass(frozen=True)
class Check:
    """One plausibility verdict.

    Parameters
    ----------
    name : str
        The check's key (module docstring).
    passed : bool
        Whether the set meets the rule.
    figure : float
        The measured figure, in *unit*.
    unit : str
        The figure's unit.
    rule : str
        The rule, in words with its limit.
    detail : str
        Where the figure was measured (direction, setting).
    """
    name: str
    passed: bool
    figure: float
    unit: str
    rule: str
    detail: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the fields, the figure a float (NaN as None)."""
        d = dataclasses.asdict(self)
        d["figure"] = None if not math.isfinite(self.figure) else float(self.figure)
        return d


def _quiet(fn, *args, **kwargs):
    """Run *fn* with damperlab's warnings silenced: what the runs notice is what the checks report."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DamperlabWarning)
        return fn(*args, **kwargs)


def _sine_at(params, v_peak: float, cycles: float = 2.0) -> Sine:
    amp = params.x_max / 2.0
    return Sine(v_peak / (2.0 * math.pi * amp), amp, cycles=cycles)


def _soft_and_firm(params) -> tuple[Any, Any]:
    """The set with every adjuster at its soft end and with every adjuster at its firm end
    (:func:`damperlab.params.adjusters`); a type without adjusters: the set itself twice."""
    adj = adjusters(params)
    if not adj:
        return params, params
    return (params.replace(**{k: float(a.soft) for k, a in adj.items()}),
            params.replace(**{k: float(a.firm) for k, a in adj.items()}))


def _settings_text(p, keys) -> str:
    return ", ".join(f"{k} = {getattr(p, k):g}" for k in keys)


def _speed_checks(params) -> list[Check]:
    res = _quiet(simulate, params, _sine_at(params, SPEED_TEST_MPS))
    s = res.summary()
    model = model_of(params)
    F_peak = float(np.max(np.abs(res.F)))
    checks = [Check("force_1mps", F_peak <= F_LIMIT_N, F_peak / 1e3, "kN", f"|F| <= {F_LIMIT_N / 1e3:g} kN at "
                    f"{SPEED_TEST_MPS:g} m/s, full stroke")]
    p_min, where = math.inf, ""
    for col, unit in zip(model.state_columns, model.state_units or ("Pa",) * len(model.states), strict=True):
        if unit == "Pa":
            low = float(res.data[:, res.columns.index(col)].min())
            if low < p_min:
                p_min, where = low, col
    checks.append(Check("chambers_50kPa", p_min >= P_CHAMBER_MIN_PA, p_min / 1e3, "kPa",
                        f"every chamber >= {P_CHAMBER_MIN_PA / 1e3:g} kPa at {SPEED_TEST_MPS:g} m/s", where))
    stress = s.get("shim_stress_max_Pa")
    if stress is not None:
        yields = [st.sigma_yield for d in ("compression", "rebound") if (st := params_stack(params, d)) is not None]
        limit = min(yields)
        checks.append(Check("shims_below_yield", stress < limit, stress / 1e9, "GPa",
                            f"clamp stress < the shims' yield strength {limit / 1e9:.3g} GPa at "
                            f"{SPEED_TEST_MPS:g} m/s"))
    if "cd_max" in s:
        checks.append(Check("cd_max", s["cd_max"] <= 1.0, float(s["cd_max"]), "", "effective Cd <= 1 in every "
                            f"passage at {SPEED_TEST_MPS:g} m/s"))
    return checks


def slope_ratio(v: np.ndarray, F: np.ndarray) -> float:
    """The slope of F(v) fitted above 0.4 m/s over the slope fitted between 0.01 and 0.05 m/s (the digressive
    check: a force offset at rest, a preload or a locked chamber, is no slope; issue 23: F(0.6)/F(0.3) < 2 once
    came from a 3.6 kN preload offset, not from a falling slope).

    Parameters
    ----------
    v : numpy.ndarray
        Peak velocities [m/s], some in 0.01-0.05 and some at 0.4 and above.
    F : numpy.ndarray
        Force magnitudes there [N], gas-compensated.
    """
    v, F = np.asarray(v, dtype=float), np.asarray(F, dtype=float)
    lo_m, hi_m = (v >= 0.01 - 1e-9) & (v <= 0.05 + 1e-9), v >= 0.4 - 1e-9
    low = float(np.polyfit(v[lo_m], F[lo_m], 1)[0])
    hi = float(np.polyfit(v[hi_m], F[hi_m], 1)[0])
    return hi / low if low > 0 else math.inf


def power_exponent(v: np.ndarray, F: np.ndarray) -> float:
    """n of F ~ v^n, the least-squares slope of log F over log v (laminar 1, orifice 2).

    Parameters
    ----------
    v : numpy.ndarray
        Velocities [m/s], > 0.
    F : numpy.ndarray
        Force magnitudes [N], > 0.
    """
    return float(np.polyfit(np.log(np.asarray(v, dtype=float)), np.log(np.maximum(np.asarray(F, dtype=float), 1e-300)),
                            1)[0])


def _pvp_by_direction(params, speeds) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    amp = params.x_max / 2.0
    pvp = _quiet(pvp_from_model, params, [v / (2.0 * math.pi * amp) for v in speeds], gas_compensate=True)
    out = {}
    for d in ("compression", "rebound"):
        v, F = pvp.branch(d)
        out[d] = (v, np.abs(F))
    return out


def _digressive(params) -> Check:
    curves = _pvp_by_direction(params, (*LOW_SPEEDS, *HIGH_SPEEDS))
    worst, where = -math.inf, ""
    for d, (v, F) in curves.items():
        ratio = slope_ratio(v, F)
        if ratio > worst:
            worst, where = ratio, d
    return Check("digressive", 0.0 <= worst <= DIGRESSIVE_RATIO, worst, "", "slope above 0.4 m/s <= "
                 f"{DIGRESSIVE_RATIO:g} x the slope at 0.01-0.05 m/s (gas-compensated)", where)


def _laminar(params) -> Check:
    soft, _ = _soft_and_firm(params)
    curves = _pvp_by_direction(soft, (0.01, 0.02, 0.04))
    worst, where = -math.inf, ""
    for d, (v, F) in curves.items():
        n = power_exponent(v, F)
        if n > worst:
            worst, where = n, d
    detail = ", ".join(x for x in (where, _settings_text(soft, adjusters(params))) if x)
    return Check("laminar_bleed", worst <= LAMINAR_EXPONENT, worst, "", f"F ~ v^n with n <= {LAMINAR_EXPONENT:g} "
                 "between 0.01 and 0.04 m/s at the soft end of the bleed", detail)


def _lock(params) -> Check:
    _, firm = _soft_and_firm(params)
    worst, passed, where = 0.0, True, ""
    x0 = params.x_max / 2.0
    t = np.linspace(0.0, 0.65, 651)
    for d, sign in (("compression", 1.0), ("rebound", -1.0)):
        ramp = np.clip((t - 0.05) / 0.05, 0.0, 1.0)
        x = x0 + sign * 0.010 * (3 * ramp ** 2 - 2 * ramp ** 3)        # 10 mm in 50 ms, smooth ends
        res = _quiet(simulate, firm, Trajectory(t, x, label=f"10 mm {d} stroke and hold"))
        rest = _quiet(simulate, firm, Trajectory(t[:11], np.full(11, x[-1]), label="at rest"))
        F_static = float(rest.F[0])
        excursion = float(np.max(np.abs(res.F - F_static)))
        left = abs(float(res.F[-1]) - F_static)
        ok = left <= max(LOCK_FRACTION * excursion, LOCK_FLOOR_N)
        share = left / excursion if excursion > 0 else 0.0
        if (not ok, share) > (not passed, worst) if where else True:
            worst, passed, where = share, ok, f"{d}: {left:.4g} N left of a {excursion:.4g} N excursion"
    detail = ", ".join(x for x in (where, _settings_text(firm, adjusters(params))) if x)
    return Check("no_lock", passed, 100.0 * worst, "%",
                 f"0.55 s after a 10 mm stroke the force is within {LOCK_FRACTION:.0%} of its excursion (or "
                 f"{LOCK_FLOOR_N:g} N) of the static force, at the firm end", detail)


def _mass(params) -> Check:
    hard = params.replace(p_gas0=params.p_gas0 / 3.0)
    res = _quiet(simulate, hard, _sine_at(hard, SPEED_TEST_MPS))
    drift = abs(float(res.mass_drift_rel))
    return Check("mass_kept", drift <= MASS_DRIFT_MAX, drift, "", f"|oil mass drift| <= {MASS_DRIFT_MAX:g} at "
                 f"{SPEED_TEST_MPS:g} m/s and a third of the gas charge (hard cavitation)")


def _force_at(params, v: float) -> dict[str, float]:
    """|F| at the peak velocity *v* of a full-stroke sine, gas-compensated, by direction."""
    return {d: float(F[0]) for d, (_, F) in _pvp_by_direction(params, (v,)).items()}


def _adjuster_checks(params, keys=None) -> list[Check]:
    """Per adjuster: monotone from its firm to its soft end, the firm end at least FIRM_RATIO times the soft end
    at ADJUSTER_SPEED, and every quarter of its range a fall of at least QUARTER_FALL, in the direction where it
    acts most (the others held at the set's settings)."""
    out = []
    for key, a in adjusters(params).items():
        if keys is not None and key not in keys:
            continue
        steps = [round(a.firm + (a.soft - a.firm) * q / 4.0) for q in range(5)]      # firm .. soft, in clicks
        forces = [_force_at(params.replace(**{key: float(n)}), ADJUSTER_SPEED) for n in steps]
        # judged in every direction the adjuster acts in (firm over soft >= ACTS_RATIO; the one it acts most in
        # when it acts in none), the worst of them reported
        ratio_of = {x: forces[0][x] / forces[-1][x] if forces[-1][x] > 0 else math.inf for x in ("compression", "rebound")}
        acting = [x for x, r in ratio_of.items() if r >= ACTS_RATIO] or [max(ratio_of, key=lambda x: ratio_of[x])]
        verdicts = []
        for d in acting:
            F = np.array([f[d] for f in forces])
            falls = (F[:-1] - F[1:]) / np.maximum(F[:-1], 1e-9)
            ok = bool(np.all(falls >= QUARTER_FALL)) and ratio_of[d] >= FIRM_RATIO
            verdicts.append((ok, -float(falls.min()), d, F, falls))
        ok, _, d, F, falls = min(verdicts, key=lambda x: (x[0], x[1]))
        ratio = float(ratio_of[d])
        where = (f"{d}; {key} = {', '.join(str(n) for n in steps)}: " + ", ".join(f"{x:.4g}" for x in F) + " N")
        out.append(Check(f"adjuster_{key}", ok, ratio, "x", f"{a.label}: firm >= {FIRM_RATIO:g} x soft at "
                         f"{ADJUSTER_SPEED:g} m/s, each quarter of {a.range_text} a fall >= {QUARTER_FALL:.0%} "
                         f"(least {100.0 * float(falls.min()):.3g} %)", where))
    return out


def check_set(params) -> list[Check]:
    """The plausibility checks of issue 23 (module docstring) for the set *params*, in that order.

    Parameters
    ----------
    params : DamperParams
        The damper set, at the settings it holds.

    Returns
    -------
    list of Check
        One verdict per check (the stress check only for a set with shim stacks, Cd only where the type records
        it, one adjuster check per adjuster).
    """
    return [*_speed_checks(params), _digressive(params), _laminar(params), _lock(params), _mass(params),
            *_adjuster_checks(params)]


__all__ = ["Check", "check_set", "slope_ratio", "power_exponent", "F_LIMIT_N", "P_CHAMBER_MIN_PA", "DIGRESSIVE_RATIO", "LAMINAR_EXPONENT",
           "LOCK_FRACTION", "LOCK_FLOOR_N", "MASS_DRIFT_MAX", "ADJUSTER_SPEED", "FIRM_RATIO", "QUARTER_FALL"]
