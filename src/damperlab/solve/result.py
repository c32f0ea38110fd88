"""Simulation results: arrays by name, CSV export, summary, figures."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._check import number, path_like, text
from ..conventions import Convention, choose
from ..errors import ArgumentTypeError, DamperlabError
from ..models import get_model
from ..models.monotube_emulsion import COLUMNS
from ..outputs import write_columns
from ..plotting import plot_cvp, result_overview
from ..results import Result

#: unit suffixes of the record columns: ``res.p_r`` is the column ``p_r_Pa``
UNITS = ("s", "m", "mps", "mps2", "N", "Pa", "m3ps", "m3", "kg", "1")


def attribute_map(columns: tuple[str, ...]) -> dict[str, str]:
    """Attribute name -> column: the column itself and its name without the unit suffix."""
    out = {col: col for col in columns}
    for col in columns:
        stem, _, unit = col.rpartition("_")
        if stem and unit in UNITS:
            out.setdefault(stem, col)
    return out


@dataclass(frozen=True)
class SimResult(Result):
    """Output of :func:`damperlab.solve.simulate`: one row per output sample.

    ``res.to_frame()`` is the table ``damperlab simulate --out`` writes, ``res.to_dict()`` what its ``--json``
    prints (:meth:`summary`), ``res["F_N"]``, ``res.F_N`` and ``res.F`` a column (the force column ``F_N``
    [N]), ``res.plot()`` the figure of ``--plot`` and ``res.report()`` a text summary.

    Attributes
    ----------
    data : numpy.ndarray
        The samples, shape (n, len(columns)), SI units as the column names say (t_s, x_m, F_N, p_r_Pa, ...).
    damper : str
        The damper set's name.
    excitation : str
        A description of the excitation.
    solver : str
        The solver that ran (``"rk4"``, ``"rosenbrock"``).
    dt : float
        The (first) step [s].
    steps : int
        Number of steps taken.
    solve_time_s : float
        Wall time of the solve [s].
    period : float or None
        The excitation period [s] of a periodic excitation.
    warnings : tuple of str
        What the run noticed (cavitation, over-pressure, shim lift beyond the linear range, ...), each also
        raised as a :class:`damperlab.DamperlabWarning` when the run was made.
    label : str
        The run's label.
    columns : tuple of str
        The model's record columns, with unit suffixes.
    type : str
        The damper type.
    mass_drift_rel : float
        Relative change of the oil mass over the run [-] (:func:`damperlab.solve.mass_drift`).
    settings : str
        The set's settings that matter on a title (``"n_c = 20, p_gas0 = 14 bar"``).
    """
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
    columns: tuple[str, ...] = COLUMNS            # the model's record columns
    type: str = "monotube-emulsion"               # the damper type (damperlab.models)
    mass_drift_rel: float = 0.0                   # relative change of the oil mass over the run (solve.mass_drift)
    settings: str = ""                            # the set's settings that matter, for titles: "n_c = 20, p_gas0 = .."

    def __post_init__(self) -> None:
        if not isinstance(self.columns, tuple) or not all(isinstance(c, str) for c in self.columns):
            raise ArgumentTypeError(f"SimResult: columns = {self.columns!r:.60} must be a tuple of column names")
        text("SimResult", "type", self.type)
        number("SimResult", "mass_drift_rel", self.mass_drift_rel)
        ncol = len(self.columns)
        if not isinstance(self.data, np.ndarray) or self.data.ndim != 2 or self.data.shape[1] != ncol:
            raise ArgumentTypeError(f"SimResult: data must be a numpy array of shape (n, {ncol}), one column "
                                    f"per name of its columns; got {type(self.data).__name__} "
                                    f"{getattr(self.data, 'shape', '')}")
        for name in ("damper", "excitation", "solver", "label", "settings"):
            text("SimResult", name, getattr(self, name))
        number("SimResult", "dt", self.dt, positive=True)
        number("SimResult", "steps", self.steps, integer=True, nonnegative=True)
        number("SimResult", "solve_time_s", self.solve_time_s, nonnegative=True)
        if self.period is not None:
            number("SimResult", "period", self.period, positive=True)
        if not isinstance(self.warnings, tuple) or not all(isinstance(w, str) for w in self.warnings):
            raise ArgumentTypeError(f"SimResult: warnings = {self.warnings!r:.60} must be a tuple of strings")

    def __getattr__(self, name: str) -> np.ndarray:
        cols = self.__dict__.get("columns")
        if cols is None:
            raise AttributeError(name)
        col = attribute_map(cols).get(name)
        if col is None:
            raise AttributeError(name)
        return self.data[:, cols.index(col)]

    def column_data(self) -> dict[str, np.ndarray]:
        """Every recorded column by name."""
        return {name: self.data[:, i] for i, name in enumerate(self.columns)}

    report_title = "simulation"

    def table(self) -> dict[str, np.ndarray]:
        """The columns of :meth:`to_csv` (the CSV of ``damperlab simulate --out``), in order."""
        return self.column_data()

    def __getitem__(self, name: str) -> np.ndarray:
        col = attribute_map(self.columns).get(name)
        if col is None:
            raise KeyError(f"SimResult has no column {name!r}; its columns: {', '.join(self.columns)}")
        return self.data[:, self.columns.index(col)]

    def plot(self, ax=None, *, title: str = "", convention: Convention | str = Convention.THESIS):
        """Force-time, force-displacement and CVP on a new figure; given *ax*, the CVP (Fig. 2.5) on it. Returns
        the Figure and writes nothing (``damperlab.plotting.save(res.plot(), "run.png")`` writes it).

        Parameters
        ----------
        ax : Axes, optional
            Axes for the CVP alone (None: a new figure with force-time, force-displacement and the CVP).
        title : str
            Title (default: the damper, its settings and the excitation).
        convention : Convention or str
            Sign of the force: "thesis" negative in compression (4.5), "dyno" positive in compression.
        """
        convention = choose(Convention, convention, "SimResult.plot: convention")
        shown = self.in_convention(convention)
        title = title or f"{self.damper}" + (f", {self.settings}" if self.settings else "") + f": {self.excitation}"
        if ax is None:
            return result_overview([shown], title=title, convention=convention)
        fig = plot_cvp(ax, shown.x, shown.v, shown.F, convention=convention)
        ax.set_title(title, fontsize=9)
        return fig

    def has(self, name: str) -> bool:
        """True when the result has a column *name* (with or without its unit suffix).

        Parameters
        ----------
        name : str
            A column name (``"p_r_Pa"``) or its stem (``"p_r"``).
        """
        return name in attribute_map(self.columns)

    def to_csv(self, path: str | Path, *, every: int = 1) -> Path:
        """Write the time history (header row: the column names), every *every*-th sample, atomically, in the
        format the extension names: .csv, .xlsx, .mat or .parquet (:func:`damperlab.outputs.write_columns`).

        Parameters
        ----------
        path : str or Path
            The table to write (.csv, .xlsx, .mat or .parquet).
        every : int
            Write every *every*-th sample (default: all).
        """
        path_like("SimResult.to_csv", "path", path)
        if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
            raise (DamperlabError if isinstance(every, (int, float)) else TypeError)(
                f"SimResult.to_csv: every = {every!r:.40} must be a whole number >= 1 (every n-th sample "
                                 "is written, in time order)")
        rows = self.data[::int(every)]
        # a CSV is known as damperlab's by its header row (register_own_header), so it needs no registry entry
        return write_columns(Path(path), {name: rows[:, i] for i, name in enumerate(self.columns)}, "result file",
                             register=False)

    def in_convention(self, convention: Convention | str) -> SimResult:
        """This result with its forces (F_N, F_rod_N) in *convention*: ``thesis`` (as computed, negative in
        compression, (4.5)) or ``dyno`` (positive in compression); x, v and everything else unchanged. Only for
        output: :meth:`energy_per_cycle` and :meth:`summary` assume the thesis' sign.

        Parameters
        ----------
        convention : Convention or str
            ``"thesis"`` or ``"dyno"``.
        """
        if choose(Convention, convention, "convention") is Convention.THESIS:
            return self
        data = self.data.copy()
        for col in ("F_N", "F_rod_N"):
            if col in self.columns:                   # every type records F_N; F_rod_N where it has a rod force
                data[:, self.columns.index(col)] *= -1.0
        return dataclasses.replace(self, data=data)

    def last_cycle(self) -> SimResult:
        """The last full period (whole record when not periodic)."""
        if self.period is None:
            return self
        t = self.t
        sel = t >= t[-1] - self.period * (1.0 + 1e-9)
        return dataclasses.replace(self, data=self.data[sel])

    def energy_per_cycle(self) -> float | None:
        """Dissipated energy of the last cycle, -closed integral of F dx (> 0 for a damper), cf. (6.20); None when
        the excitation is not periodic (a step, a trajectory), which has no cycle (as the summary and the CLI say).

        F is negative in compression (x increasing), so the work done on the
        damper is -F dx; trapezoid rule over the samples.
        """
        if self.period is None:
            return None
        cyc = self.last_cycle()
        return float(-np.trapezoid(cyc.F, cyc.x))

    def summary(self) -> dict:
        cyc = self.last_cycle()
        model = get_model(self.type)
        out: dict = {
            "damper": self.damper, "type": self.type, "excitation": self.excitation, "solver": self.solver,
            "dt_s": self.dt, "F_min_N": float(cyc.F.min()), "F_max_N": float(cyc.F.max()),
            "energy_per_cycle_J": self.energy_per_cycle(),
        }
        for state, unit, col in zip(model.states, model.state_units, model.state_columns, strict=True):
            vals = cyc.data[:, self.columns.index(col)]
            out[f"{state}_min_{unit}"], out[f"{state}_max_{unit}"] = float(vals.min()), float(vals.max())
        for col in self.columns:
            if col.startswith("y_") and col.endswith("_m"):
                out[f"{col[:-2]}_max_m"] = float(cyc.data[:, self.columns.index(col)].max())
        stress = [i for i, col in enumerate(self.columns) if col.startswith("sigma_clamp_")]
        if stress:        # the largest clamp bending stress of the shims over the whole run (physics.shimstack)
            out["shim_stress_max_Pa"] = float(np.max(self.data[:, stress]))
        cds = [i for i, col in enumerate(self.columns) if col.startswith("Cd_")]
        if cds:           # the largest effective discharge coefficient over the whole run, all passages
            out["cd_max"] = float(np.nanmax(self.data[:, cds]))
        out.update({"steps": int(self.steps), "solve_time_s": float(self.solve_time_s),
                    "mass_drift_rel": float(self.mass_drift_rel), "warnings": list(self.warnings)})
        return out

