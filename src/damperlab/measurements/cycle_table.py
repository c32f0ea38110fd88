"""The table of a record's cycles (Section 3.4.2): each cycle's start, period, temperature, peak forces and
energy (:class:`CycleTable`), and which start-up cycles the average leaves out (:func:`default_first`).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..conventions import Convention
from .conventions import force_sign
from .cycles import BLOCK


@dataclasses.dataclass(frozen=True, eq=False)
class CycleTable:
    """Figures of every complete cycle of a record: start [s], period [s], mean temperature [degC], peak forces
    (compression: the most negative force, rebound: the most positive; the model's sign, (4.5)) and the energy
    dissipated (6.20) [J]; ``used`` marks the averaged cycles."""
    start: np.ndarray
    period: np.ndarray
    temperature_C: np.ndarray          # NaN where no temperature was recorded
    F_comp_peak: np.ndarray
    F_reb_peak: np.ndarray
    energy: np.ndarray
    used: np.ndarray                   # bool

    @property
    def n(self) -> int:
        return int(self.start.size)

    def variation(self, sel: np.ndarray) -> dict:
        """Cycle-to-cycle variation of the period and of the peak forces over the cycles *sel*."""
        p, c, r = self.period[sel], self.F_comp_peak[sel], self.F_reb_peak[sel]
        if p.size == 0:
            return {}
        def sd(a: np.ndarray) -> float:
            return float(np.std(a, ddof=1)) if a.size > 1 else 0.0
        return {"period_mean_s": float(np.mean(p)), "period_std_s": sd(p),
                "period_variation_rel": sd(p) / float(np.mean(p)),
                "period_min_s": float(np.min(p)), "period_max_s": float(np.max(p)),
                "F_comp_peak_mean_N": float(np.mean(c)), "F_comp_peak_std_N": sd(c),
                "F_reb_peak_mean_N": float(np.mean(r)), "F_reb_peak_std_N": sd(r)}

    def rows(self, convention: Convention = Convention.THESIS) -> list[dict]:
        """One dict per cycle with the columns of ``--cycles-out``; *convention* 'dyno' turns the force signs."""
        sign = force_sign(convention)
        out = []
        for k in range(self.n):
            out.append({"cycle": k + 1, "start_s": float(self.start[k]), "period_s": float(self.period[k]),
                        "temperature_C": float(self.temperature_C[k]),
                        "F_comp_peak_N": sign * float(self.F_comp_peak[k]),
                        "F_reb_peak_N": sign * float(self.F_reb_peak[k]),
                        "energy_J": float(self.energy[k]), "averaged": bool(self.used[k])})
        return out


def cycle_stats(starts: np.ndarray, periods: np.ndarray, Xs: np.ndarray, Fs: np.ndarray,
                Ts: np.ndarray | None) -> CycleTable:
    """The :class:`CycleTable` of stacked cycles (every cycle marked as averaged): peak forces, the energy of
    each closed loop (6.20), computed in blocks of cycles, and the mean temperature.

    Parameters
    ----------
    starts : numpy.ndarray
        Start time of each cycle [s].
    periods : numpy.ndarray
        Period of each cycle [s].
    Xs : numpy.ndarray
        Position of the cycles [m], one row per cycle.
    Fs : numpy.ndarray
        Force of the cycles [N], one row per cycle.
    Ts : numpy.ndarray, optional
        Temperature of the cycles [degC], one row per cycle (None: not recorded).
    """
    n, m = Fs.shape
    energy = np.empty(n)
    rows = max(1, BLOCK // max(m, 1))
    for a in range(0, n, rows):                             # blocks of cycles: no full-size temporaries
        Xc = np.concatenate([Xs[a:a + rows], Xs[a:a + rows, :1]], axis=1)   # closed on its own first sample
        Fc = np.concatenate([Fs[a:a + rows], Fs[a:a + rows, :1]], axis=1)
        energy[a:a + rows] = -np.trapezoid(Fc, Xc, axis=1)                 # (6.20) per cycle
    temp = Ts.mean(axis=1) if Ts is not None else np.full(starts.size, np.nan)
    return CycleTable(np.asarray(starts, float), np.asarray(periods, float), temp, Fs.min(axis=1), Fs.max(axis=1),
                      energy, np.ones(starts.size, dtype=bool))


#: a start-up cycle is left out when a peak force differs from the steady cycles' median by more than this many
#: robust standard deviations (1.4826 MAD) of the steady cycles' peaks ...
STARTUP_SIGMAS = 5.0
#: ... and by more than this fraction of the force range (so that noise-free records keep their cycles)
STARTUP_MIN_FRACTION = 0.005


def startup_cycles(table: CycleTable, force_range: float) -> tuple[int, list[str]]:
    """How many leading cycles differ from the steady ones beyond the noise, with the reason for each.

    The steady reference is the last half of the cycles: the median of their
    compression and rebound peak forces, and the noise their robust spread. At
    most half the cycles are left out; the test stops at the first cycle that
    agrees.
    """
    n = table.n
    if n < 4:
        return 0, []
    tail = slice(n // 2, n)
    reasons: list[str] = []
    k = 0
    limits = []
    for name, peaks in (("compression", table.F_comp_peak), ("rebound", table.F_reb_peak)):
        ref = float(np.median(peaks[tail]))
        sigma = 1.4826 * float(np.median(np.abs(peaks[tail] - ref)))
        limits.append((name, peaks, ref, max(STARTUP_SIGMAS * sigma, STARTUP_MIN_FRACTION * force_range)))
    while k < n // 2:
        bad = [(name, peaks[k], ref, lim) for name, peaks, ref, lim in limits if abs(peaks[k] - ref) > lim]
        if not bad:
            break
        name, val, ref, lim = bad[0]
        reasons.append(f"cycle {k + 1}: its {name} peak force {val:.1f} N differs from the steady cycles' "
                       f"{ref:.1f} N by {abs(val - ref):.1f} N, beyond the noise ({lim:.1f} N)")
        k += 1
    return k, reasons


def default_first(table: CycleTable, force_range: float) -> tuple[int, list[str]]:
    """How many leading cycles the default average leaves out, with the reason for each: the first of three or
    more complete cycles (the start-up transient), and every further leading cycle that :func:`startup_cycles`
    finds beyond the noise. One rule for both ways of finding the cycles (a given frequency or the
    position's extremes), so a record averages the same cycles with and without its sidecar.

    Parameters
    ----------
    table : CycleTable
        Figures of every complete cycle of the record.
    force_range : float
        Peak-to-peak force of the record [N].
    """
    k, reasons = startup_cycles(table, force_range)
    if k == 0 and table.n >= 3:
        return 1, ["cycle 1: the start-up transient (the first of three or more)"]
    return k, reasons
