"""Simulation results: arrays by name, CSV export, summary, figures."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import DamperlabError
from .kernels import COLUMNS

ATTRS = {"t": "t_s", "x": "x_m", "v": "v_mps", "a": "a_mps2", "F": "F_N", "F_rod": "F_rod_N",
         "p_r": "p_r_Pa", "p_c": "p_c_Pa", "y_c": "y_c_m", "y_r": "y_r_m",
         "Q_v_c": "Q_v_c_m3ps", "Q_v_r": "Q_v_r_m3ps", "Q_b_c": "Q_b_c_m3ps", "Q_b_r": "Q_b_r_m3ps",
         "Re_v_c": "Re_v_c", "Re_v_r": "Re_v_r", "Re_b_c": "Re_b_c", "Re_b_r": "Re_b_r",
         "V_gas": "V_gas_m3", "m_mix": "m_mix_kg"}


@dataclass(frozen=True)
class SimResult:
    """Output of :func:`damperlab.solve.simulate`: one row per output sample."""
    data: np.ndarray = field(repr=False)          # (n, len(COLUMNS))
    damper: str
    excitation: str
    solver: str
    dt: float
    steps: int
    solve_time_s: float
    period: float | None = None
    warnings: tuple[str, ...] = ()
    label: str = ""

    def __post_init__(self) -> None:
        from .._check import number, text
        from ..errors import ArgumentTypeError
        if not isinstance(self.data, np.ndarray) or self.data.ndim != 2 or self.data.shape[1] != len(COLUMNS):
            raise ArgumentTypeError(f"SimResult: data must be a numpy array of shape (n, {len(COLUMNS)}), one column "
                                    f"per name of COLUMNS; got {type(self.data).__name__} "
                                    f"{getattr(self.data, 'shape', '')}")
        for name in ("damper", "excitation", "solver", "label"):
            text("SimResult", name, getattr(self, name))
        number("SimResult", "dt", self.dt, positive=True)
        number("SimResult", "steps", self.steps, integer=True, nonnegative=True)
        number("SimResult", "solve_time_s", self.solve_time_s, nonnegative=True)
        if self.period is not None:
            number("SimResult", "period", self.period, positive=True)
        if not isinstance(self.warnings, tuple) or not all(isinstance(w, str) for w in self.warnings):
            raise ArgumentTypeError(f"SimResult: warnings = {self.warnings!r:.60} must be a tuple of strings")

    def __getattr__(self, name: str) -> np.ndarray:
        col = ATTRS.get(name)
        if col is None:
            raise AttributeError(name)
        return self.data[:, COLUMNS.index(col)]

    def columns(self) -> dict[str, np.ndarray]:
        return {name: self.data[:, i] for i, name in enumerate(COLUMNS)}

    def to_csv(self, path: str | Path, *, every: int = 1) -> Path:
        """Write the time history (header row: the column names), every *every*-th sample, atomically."""
        from .._check import path_like
        from ..outputs import atomic_open
        path_like("SimResult.to_csv", "path", path)
        if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
            raise (DamperlabError if isinstance(every, (int, float)) else TypeError)(
                f"SimResult.to_csv: every = {every!r:.40} must be a whole number >= 1 (every n-th sample "
                                 "is written, in time order)")
        path = Path(path)
        with atomic_open(path, "result file", newline="") as fh:
            fh.write(",".join(COLUMNS) + "\n")
            rows = self.data[::int(every)]
            for start in range(0, rows.shape[0], 65536):       # bounded memory for long runs
                np.savetxt(fh, rows[start:start + 65536], fmt="%.9g", delimiter=",")
        return path

    def last_cycle(self) -> "SimResult":
        """The last full period (whole record when not periodic)."""
        if self.period is None:
            return self
        t = self.t
        sel = t >= t[-1] - self.period * (1.0 + 1e-9)
        return SimResult(self.data[sel], self.damper, self.excitation, self.solver, self.dt, self.steps,
                         self.solve_time_s, self.period, self.warnings, self.label)

    def energy_per_cycle(self) -> float:
        """Dissipated energy of the last cycle, -closed integral of F dx (> 0 for a damper), cf. (6.20).

        F is negative in compression (x increasing), so the work done on the
        damper is -F dx; trapezoid rule over the samples.
        """
        cyc = self.last_cycle()
        return float(-np.trapezoid(cyc.F, cyc.x))

    def summary(self) -> dict:
        cyc = self.last_cycle()
        return {
            "damper": self.damper, "excitation": self.excitation, "solver": self.solver, "dt_s": self.dt,
            "F_min_N": float(cyc.F.min()), "F_max_N": float(cyc.F.max()),
            "energy_per_cycle_J": self.energy_per_cycle() if self.period else None,
            "p_r_min_Pa": float(cyc.p_r.min()), "p_r_max_Pa": float(cyc.p_r.max()),
            "p_c_min_Pa": float(cyc.p_c.min()), "p_c_max_Pa": float(cyc.p_c.max()),
            "y_c_max_m": float(cyc.y_c.max()), "y_r_max_m": float(cyc.y_r.max()),
            "steps": int(self.steps), "solve_time_s": float(self.solve_time_s),
            "warnings": list(self.warnings),
        }


def _own_header() -> str:
    return ",".join(COLUMNS)


def _register() -> None:
    from ..outputs import register_own_header
    register_own_header(_own_header)


_register()
