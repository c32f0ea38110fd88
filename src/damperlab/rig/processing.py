"""The thesis' processing chain for one rig record (Section 3.4): filter, then average cycles.

1. Winter's residual analysis of the force picks the cut-off (or it is
   given); the zero-phase Butterworth is applied to force and position and
   velocity is derived from the filtered position (3.4.1).
2. The filtered record is averaged over its complete cycles (3.4.2): by
   default every complete cycle after the start-up one, or the last N asked
   for; a record that is not periodic keeps the filtered record and says why.

:func:`process_measurement` returns a :class:`Processed` with everything the
CLI, the reports and the characteristics need.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..results import Result
from .averaging import CycleAverage, average_cycles
from .filtering import THESIS_ORDER, FilteredRecord, filter_record
from .measurement import Measurement, write_table
from .residual import ResidualAnalysis, residual_analysis


def measurement_warnings(m: Measurement) -> list[str]:
    """What the reader or the synthetic rig noted about a record: resampling, ignored columns, warnings."""
    return [f"{what}{m.metadata[key]}" for key, what in
            (("resampled", "resampled: "), ("ignored_columns", "columns ignored: "), ("warnings", ""))
            if key in m.metadata]


@dataclasses.dataclass(frozen=True, eq=False)
class Processed(Result):
    """A processed rig record (Section 3.4): the filtered record, its residual analysis and, when averaged, the
    averaged cycle (the CVP of Fig. 2.5). ``to_frame()`` is the table ``damperlab process --out`` writes,
    ``to_dict()`` its ``--json`` summary, ``plot(ax)`` the CVP and force-displacement loop.

    Parameters
    ----------
    measurement : Measurement
        The raw record.
    residual : ResidualAnalysis
        The residual analysis of its force.
    record : FilteredRecord
        The filtered record.
    average : CycleAverage, optional
        The averaged cycle (None: not averaged).
    cutoff_source : str
        "automatic (residual analysis)" or "given".
    not_averaged : str, optional
        Why the record was not averaged (None: averaged, or not asked to be).
    """
    measurement: Measurement
    residual: ResidualAnalysis
    record: FilteredRecord
    average: CycleAverage | None
    cutoff_source: str                # "automatic (residual analysis)" or "given"
    not_averaged: str | None = None

    @property
    def cycle(self):
        """(x, v, F) of the averaged cycle; refuses when the record was not averaged."""
        if self.average is None:
            raise DamperlabError(f"{self.measurement.label} was not cycle-averaged")
        a = self.average
        return a.x, a.v, a.F

    report_title = "processed record"

    def table(self) -> dict[str, Any]:
        """The columns of :meth:`to_csv` (``damperlab process --out``), thesis convention."""
        return self.columns()

    def plot(self, fig: Any = None, *, title: str = "", convention: str = "thesis") -> Any:
        """CVP with the quarters of Fig. 2.5 and the force-displacement loop of the averaged cycle (or of the
        filtered record); returns the Figure and writes nothing.

        Parameters
        ----------
        fig : Figure, optional
            Figure to draw into (None: a new one).
        title : str
            Title of the figure (default: the record's label).
        convention : {"thesis", "dyno"}
            Sign of the force: "thesis" negative in compression (4.5), "dyno" positive in compression.
        """
        from ..plotting import plot_cycles
        c = self.columns(convention)
        return plot_cycles([(self.measurement.label, c["x_m"], c["v_mps"], c["F_N"])], fig,
                           title=title or f"{self.measurement.label}: "
                                          + ("averaged cycle" if self.average else "filtered record"),
                           convention=convention)

    def summary(self) -> dict:
        m = self.measurement
        out = {"input": m.label, "synthetic": m.synthetic, "samples": int(m.t.size),
               "sample_rate_hz": m.sample_rate, "duration_s": m.duration,
               **self.residual.summary(), "cutoff_source": self.cutoff_source,
               "position_cutoff_hz": self.record.position_cutoff_hz, "averaged": self.average is not None}
        if self.average is not None:
            out.update(self.average.summary())
        elif self.not_averaged:
            out["not_averaged"] = self.not_averaged
        out["warnings"] = list(self.residual.warnings) + measurement_warnings(m)
        return out

    def columns(self, convention: str = "thesis") -> dict:
        """t_s, x_m, v_mps, F_N of the averaged cycle when averaged, else of the filtered record
        (*convention* 'dyno': F positive in compression).

        Parameters
        ----------
        convention : {"thesis", "dyno"}
            Sign of the force: "thesis" negative in compression (4.5), "dyno" positive in compression.

        Returns
        -------
        dict
            ``t_s`` [s], ``x_m`` [m], ``v_mps`` [m/s], ``F_N`` [N] and, when recorded, ``temperature_C`` [degC].
        """
        from .conventions import force_sign

        cols = dict((self.average or self.record).columns())
        sign = force_sign(convention)
        if sign != 1.0:
            cols["F_N"] = sign * cols["F_N"]
        if self.average is not None and self.average.temperature is not None:
            cols["temperature_C"] = self.average.temperature
        elif self.average is None and self.measurement.temperature is not None:
            cols["temperature_C"] = self.measurement.temperature
        return cols

    def to_csv(self, path: str | Path, convention: str = "thesis") -> Path:
        """Write :meth:`columns` as a plain CSV and the processing and source metadata into its JSON sidecar.

        Parameters
        ----------
        path : str or pathlib.Path
            The CSV file to write (its sidecar is ``<path>.json``).
        convention : {"thesis", "dyno"}
            Sign of the force written: "thesis" negative in compression (4.5), "dyno" positive (said in the sidecar).

        Returns
        -------
        pathlib.Path
            The path written.
        """
        meta = {f"source_{k}": v for k, v in self.measurement.metadata.items() if k != "force_positive"}
        what = (f"one cycle averaged over {self.average.n_avg} cycles of the filtered record"
                if self.average else "the filtered record")
        pos = ("" if self.record.position_cutoff_hz == self.record.cutoff_hz else
               f", position at {self.record.position_cutoff_hz:.4g} Hz")
        meta = {"processed": f"{what}; zero-phase Butterworth order {self.record.order}, cut-off "
                             f"{self.record.cutoff_hz:.4g} Hz ({self.cutoff_source}){pos}",
                "input": self.measurement.label, "synthetic": self.measurement.synthetic, **meta}
        if convention != "thesis":
            from .conventions import describe
            # said in the file, so that damperlab reads it back in its own convention
            meta = {"convention": describe(convention), "force_positive": "compression", **meta}
        return write_table(path, self.columns(convention), meta, what="processed record", plain=True)


def process_measurement(m: Measurement, *, cutoff: float | str = "auto", order: int = THESIS_ORDER,
                        freq: float | None = None, n_cycles: int | None = None, average: bool | None = None,
                        orders: tuple[int, ...] | None = None,
                        position_cutoff_hz: float | None = None) -> Processed:
    """Filter *m* (cut-off ``"auto"`` from the residual analysis of the force, or in Hz) and average its cycles.

    By default (*average* None) a periodic record is averaged over every
    complete cycle after the start-up one (:func:`~damperlab.rig.averaging.default_first`),
    as Section 3.4.2 processes every rig record; a record whose cycles cannot be
    averaged (not periodic, no complete cycle) keeps the filtered record, and
    ``not_averaged`` (``summary()["not_averaged"]``) says why. *average* True (or
    *n_cycles*, or *freq*, given) refuses such a record instead; *average*
    False keeps the filtered record. The excitation frequency is *freq*, else
    the metadata's, else the cycles are found from the position. *orders*
    adds filter orders to the residual figure. The position is filtered at
    the force's cut-off unless *position_cutoff_hz* is given (the
    rig's position holds only the excitation and its first harmonics, and a
    lower cut-off there keeps LVDT noise out of the derived velocity).

    Parameters
    ----------
    m : Measurement
        The rig record.
    cutoff : float or "auto"
        Cut-off frequency of the force filter [Hz], or "auto" from the residual analysis (3.1).
    order : int
        Order of the Butterworth filter.
    freq : float, optional
        Excitation frequency [Hz] (None: the metadata's, else detected from the position).
    n_cycles : int, optional
        Average the last *n_cycles* complete cycles (None: every complete cycle after the start-up one).
    average : bool, optional
        True: average, or refuse a record that cannot be; False: the filtered record only; None: average when
        the record allows it, else the filtered record with the reason in ``not_averaged``.
    orders : tuple of int, optional
        Further filter orders for the residual figure.
    position_cutoff_hz : float, optional
        Cut-off frequency of the position filter [Hz] (None: the force's cut-off).
    """
    fs = m.sample_rate
    if isinstance(cutoff, str):
        if cutoff != "auto":
            raise DamperlabError(f"cut-off {cutoff!r} must be 'auto' or a frequency in Hz")
        ra = residual_analysis(m.F, fs, order=order, orders=orders)
        source = "automatic (residual analysis)"
    else:
        ra = residual_analysis(m.F, fs, order=order, cutoff_hz=float(cutoff), orders=orders)
        source = "given"
    rec = filter_record(m.t, m.x, m.F, ra.cutoff_hz, order, position_cutoff_hz=position_cutoff_hz)
    if average is False:
        if n_cycles is not None or freq is not None:
            raise DamperlabError("the number of cycles and the frequency locate the cycles to average; give "
                                 "neither to keep the filtered record unaveraged")
        return Processed(m, ra, rec, None, source)
    f = freq if freq is not None else m.excitation_frequency()
    try:
        avg = average_cycles(rec.t, rec.x, rec.F, freq=f, n_cycles=n_cycles, temperature=m.temperature)
    except DamperlabError as exc:
        if average or n_cycles is not None or freq is not None:
            raise
        return Processed(m, ra, rec, None, source, not_averaged=f"{exc}; the filtered record is written")
    if freq is None and f is not None:
        avg = dataclasses.replace(avg, freq_source="from the file's metadata")
    return Processed(m, ra, rec, avg, source)
