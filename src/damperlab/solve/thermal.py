"""A lumped thermal model of the damper: it warms up under the heat it dissipates (issue 11).

The thesis assumes an isothermal damper (Appendix A, (A.4) -> (A.5)) and limits its cycle averaging to
30 cycles partly because more cycles would warm the damper (Section 3.4.2). Here the oil, gas and body
are one lumped heat capacity C_th at one temperature T:

    C_th dT/dt = P_diss(t) - h_th A_th (T - T_amb),

P_diss the heat the damper generates: sum over passages of dp * Q (the throttling loss of every valve
and bleed flow) plus the friction power |F_fr v|. The run proceeds cycle by cycle: cycle k is simulated
with the oil and gas at the temperature T_k at its start (:func:`damperlab.physics.temperature.params_at`:
viscosity by Walther/ASTM D341, density, gas charge), and the thermal equation is integrated over the
cycle's samples by RK4 with P_diss linear between samples. The thermal time constant C_th/(h_th A_th)
is many minutes, so holding the fluid properties for one cycle is exact to far below a percent.

Energy balance (tested): C_th (T_end - T_start) + integral of h_th A_th (T - T_amb) dt = integral of P_diss dt.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError, TemperatureWarning, warn_all
from ..excitation import Sine
from ..models import model_of
from ..outputs import write_columns
from ..physics.temperature import params_at, temperature_warning
from .simulation import simulate


@dataclasses.dataclass(frozen=True)
class ThermalCycle:
    """One cycle of a thermal run.

    Parameters
    ----------
    cycle : int
        Cycle number, from 1.
    T_start_C : float
        Oil temperature at the cycle's start [degC].
    T_end_C : float
        Oil temperature at its end [degC].
    F_max_N : float
        Largest force (rebound peak) [N].
    F_min_N : float
        Smallest force (compression peak, negative) [N].
    energy_J : float
        Heat dissipated over the cycle, the integral of P_diss dt [J].
    work_J : float
        Mechanical work done on the damper, -closed integral of F dx (6.20) [J].
    mu_Pas : float
        Dynamic viscosity of the oil at the cycle's start temperature [Pa*s].
    """
    cycle: int
    T_start_C: float
    T_end_C: float
    F_max_N: float
    F_min_N: float
    energy_J: float              # dissipated heat of the cycle, integral of P_diss dt
    work_J: float                # mechanical work done on the damper, -closed integral of F dx (6.20)
    mu_Pas: float


@dataclasses.dataclass(frozen=True)
class ThermalRun:
    """A run of the lumped thermal model: per-cycle figures, the temperature history and the energy balance.

    Parameters
    ----------
    damper : str
        Name of the damper set.
    excitation : str
        The excitation, described.
    cycles : tuple of ThermalCycle
        The per-cycle figures.
    t : numpy.ndarray
        Time of every sample [s].
    T_C : numpy.ndarray
        Lumped oil temperature [degC].
    P_W : numpy.ndarray
        Dissipated power [W].
    E_diss_J : float
        Energy dissipated over the run [J].
    Q_lost_J : float
        Heat lost to the ambient [J].
    E_stored_J : float
        Heat stored in the damper, C_th (T_end - T_start) [J].
    last : SimResult, optional
        The last cycle's simulation.
    warnings : tuple of str
        The warnings of the run (a temperature beyond the oil model's range: :class:`damperlab.errors.TemperatureWarning`),
        raised when it was made.
    """
    damper: str
    excitation: str
    cycles: tuple[ThermalCycle, ...]
    t: np.ndarray = dataclasses.field(repr=False)          # time of every sample [s]
    T_C: np.ndarray = dataclasses.field(repr=False)        # lumped temperature [degC]
    P_W: np.ndarray = dataclasses.field(repr=False)        # dissipated power [W]
    E_diss_J: float = 0.0
    Q_lost_J: float = 0.0
    E_stored_J: float = 0.0
    last: Any = None                                       # the last cycle's SimResult
    warnings: tuple[str, ...] = ()

    @property
    def temperature_start_C(self) -> float:
        return float(self.T_C[0])

    @property
    def temperature_end_C(self) -> float:
        return float(self.T_C[-1])

    def balance_error(self) -> float:
        """(stored + lost - dissipated) / dissipated."""
        return (self.E_stored_J + self.Q_lost_J - self.E_diss_J) / self.E_diss_J

    def summary(self) -> dict:
        return {"temperature_start_C": self.temperature_start_C, "temperature_end_C": self.temperature_end_C,
                "cycles": len(self.cycles), "heat_dissipated_J": self.E_diss_J, "heat_lost_J": self.Q_lost_J,
                "heat_stored_J": self.E_stored_J, "energy_balance_rel": self.balance_error(),
                "F_max_first_N": self.cycles[0].F_max_N, "F_max_last_N": self.cycles[-1].F_max_N,
                "F_min_first_N": self.cycles[0].F_min_N, "F_min_last_N": self.cycles[-1].F_min_N}

    def to_csv(self, path: str | Path) -> Path:
        """A plain table (``pandas.read_csv(path)`` reads it as is), one row per cycle, written whole or not at
        all and noted as damperlab's own in its folder's registry (a second run replaces it without --force).

        Parameters
        ----------
        path : str or pathlib.Path
            The table to write, in the format its extension names (.csv, .xlsx, .mat or .parquet).
        """
        fields = [f.name for f in dataclasses.fields(ThermalCycle)]
        return write_columns(Path(path), {f: [getattr(c, f) for c in self.cycles] for f in fields}, "thermal table")


def dissipated_power(res, params) -> np.ndarray:
    """P_diss [W] of every sample of an emulsion mono-tube run: sum of dp Q over the passages + |F_fr v|.

    Parameters
    ----------
    res : SimResult
        An emulsion mono-tube run with its passage flows [m^3/s] and pressures [Pa].
    params : DamperParams
        Its damper set (for the friction force).
    """
    need = ("p_r_Pa", "p_c_Pa", "Q_v_c_m3ps", "Q_v_r_m3ps", "Q_b_c_m3ps", "Q_b_r_m3ps")
    if any(col not in res.columns for col in need):
        raise DamperlabError(f"the thermal model needs the passage flows of a {res.type} damper ({', '.join(need)})")
    dp = res.p_c - res.p_r
    p = np.where(dp > 0, dp, 0.0) * (res.Q_v_c + res.Q_b_c) + np.where(dp < 0, -dp, 0.0) * (res.Q_v_r + res.Q_b_r)
    model = model_of(params)
    fr = getattr(model.module, "friction", None)       # the piston core's (models.piston_core.friction)
    if fr is not None:
        c = model.constants(params).array
        p = p + np.abs(np.array([fr(float(v), c) for v in res.v]) * res.v)
    return p


def _rk4_temperature(T0: float, t: np.ndarray, P: np.ndarray, C: float, hA: float, T_amb: float) -> np.ndarray:
    """RK4 of C dT/dt = P(t) - hA (T - T_amb) over the samples t, P linear between them."""
    T = np.empty_like(t)
    T[0] = T0
    inv_C = 1.0 / C
    for k in range(t.size - 1):
        h = t[k + 1] - t[k]
        p0, p1 = P[k], P[k + 1]
        pm = 0.5 * (p0 + p1)
        y = T[k]
        k1 = (p0 - hA * (y - T_amb)) * inv_C
        k2 = (pm - hA * (y + 0.5 * h * k1 - T_amb)) * inv_C
        k3 = (pm - hA * (y + 0.5 * h * k2 - T_amb)) * inv_C
        k4 = (p1 - hA * (y + h * k3 - T_amb)) * inv_C
        T[k + 1] = y + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return T


def thermal_run(params, frequency: float, amplitude: float, cycles: float, *, x_mid: float | None = None,
                T_start_C: float | None = None, dt: float | None = None, progress=None) -> ThermalRun:
    """*cycles* sine cycles of *frequency* and *amplitude* with the lumped thermal model (module docstring).

    Parameters
    ----------
    params : DamperParams
        The damper set, with its thermal keys (h_th [W/(m^2*K)], A_th [m^2], C_th [J/K], T_amb_C [degC]).
    frequency : float
        Sine frequency [Hz].
    amplitude : float
        Sine amplitude [m].
    cycles : float
        Whole number of cycles, >= 1.
    x_mid : float, optional
        Mid-stroke position of the sine [m] (None: the centre of the stroke).
    T_start_C : float, optional
        Oil temperature at the start [degC] (None: the ambient T_amb_C).
    dt : float, optional
        Step of the model [s] (None: the model's default step).
    progress : callable, optional
        Called with the number of cycles done after each cycle.
    """
    n = int(cycles)
    if n < 1 or n != cycles:
        raise DamperlabError(f"--cycles = {cycles!r}: the thermal model runs whole cycles, at least 1")
    T = float(params.T_amb_C if T_start_C is None else T_start_C)
    hA, C, T_amb = params.h_th * params.A_th, params.C_th, params.T_amb_C
    out_cycles: list[ThermalCycle] = []
    ts, Ts, Ps = [], [], []
    t_off = 0.0
    E_diss = Q_lost = 0.0
    T0 = T
    res = None
    period = 1.0 / frequency
    for k in range(n):
        pk = params_at(params, T)
        res = simulate(pk, Sine(frequency, amplitude, x_mid, 1.0), dt=dt)
        P = dissipated_power(res, pk)
        t = res.t
        Tk = _rk4_temperature(T, t, P, C, hA, T_amb)
        E_diss += float(np.trapezoid(P, t))
        Q_lost += float(np.trapezoid(hA * (Tk - T_amb), t))
        out_cycles.append(ThermalCycle(k + 1, T, float(Tk[-1]), float(res.F.max()), float(res.F.min()),
                                       float(np.trapezoid(P, t)), float(-np.trapezoid(res.F, res.x)), pk.mu))
        sl = slice(0, None) if k == 0 else slice(1, None)
        ts.append(t[sl] + t_off)
        Ts.append(Tk[sl])
        Ps.append(P[sl])
        t_off += period
        T = float(Tk[-1])
        if not math.isfinite(T):
            raise DamperlabError(f"the thermal model diverged in cycle {k + 1}")
        if progress is not None:
            progress(k + 1)
    T_all = np.concatenate(Ts)
    hottest = float(T_all.max())
    # each cycle's fluid properties are those at its start temperature (params_at): say where the oil passes
    # the range of its viscosity law, raised where the result is made (the caller of thermal_run is named)
    found = [(TemperatureWarning, w) for w in (temperature_warning(params, hottest, "the lumped oil temperature"),)
             if w]
    return ThermalRun(params.name, f"{n} cycles of sine {frequency:g} Hz, amplitude {amplitude * 1e3:g} mm",
                      tuple(out_cycles), np.concatenate(ts), T_all, np.concatenate(Ps), E_diss, Q_lost,
                      C * (float(T_all[-1]) - T0), res, warn_all(found, stacklevel=2))


__all__ = ["thermal_run", "ThermalRun", "ThermalCycle", "dissipated_power"]
