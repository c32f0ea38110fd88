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
import functools
import math
from pathlib import Path
from typing import Any

from ..conventions import Convention
from ..errors import DamperlabError
from ..plotting import plot_cycles
from ..results import Result
from .averaging import CycleAverage, as_one_cycle, average_cycles
from .conventions import describe, force_sign
from .filtering import THESIS_ORDER, FilteredRecord, filter_record
from .measurement import Measurement
from .residual import ResidualAnalysis, residual_analysis
from .settings import file_settings
from .tables import write_table

#: metadata key of a record that holds one averaged cycle (``damperlab process --out``): how many cycles were
#: averaged into it; with ``freq_hz``, the frequency whose one period its samples span. Read only from
#: damperlab's own metadata (its sidecar, or the metadata inside an .xlsx, .mat or .parquet it wrote): a hand-made
#: single cycle cannot be told from a truncated record and is refused as one.
AVERAGED_KEY = "averaged_cycles"


@dataclasses.dataclass(frozen=True)
class AveragedCycle:
    """What damperlab's metadata say of a record that holds one averaged cycle (``damperlab process --out``).

    Parameters
    ----------
    n_avg : int
        The cycles averaged into it.
    freq : float
        Excitation frequency [Hz]: the record's samples span one period of it.
    cutoff_hz : float, optional
        Cut-off of the force filter it went through [Hz] (None: not said).
    order : int, optional
        Order of that Butterworth filter (None: not said).
    position_cutoff_hz : float, optional
        Cut-off of the position filter [Hz] (None: not said).
    """
    n_avg: int
    freq: float
    cutoff_hz: float | None = None
    order: int | None = None
    position_cutoff_hz: float | None = None

    def record(self, m: Measurement) -> FilteredRecord | None:
        """*m* as the filtered record it is (None when its metadata do not say how it was filtered).

        Parameters
        ----------
        m : Measurement
            The record these metadata came with.
        """
        if self.cutoff_hz is None or self.order is None:
            return None
        return FilteredRecord(m.t, m.x, m.F, self.cutoff_hz, self.order,
                              self.cutoff_hz if self.position_cutoff_hz is None else self.position_cutoff_hz)


def _number(m: Measurement, key: str, *, whole: bool = False) -> float | None:
    """The metadata number *key* > 0 (a whole one with *whole*), None when absent; refused when it is not one."""
    if key not in m.metadata:
        return None
    raw = m.metadata[key]
    try:
        v = float(raw) if isinstance(raw, str) else raw          # a format that keeps its metadata as text
    except ValueError:
        v = raw
    if (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0
            or (whole and v != int(v))):
        raise DamperlabError(f"{m.label}: metadata {key} = {raw!r} must be a {'whole ' if whole else ''}number > 0")
    return float(v)


def averaged_cycle(m: Measurement) -> AveragedCycle | None:
    """What the metadata say of a record that holds one averaged cycle written by damperlab (``damperlab process
    --out``), None for any other record. Refused when the metadata say one cycle but the samples do not span one
    period of the frequency they give (within a sample).

    Parameters
    ----------
    m : Measurement
        The record, with the metadata its reader found.
    """
    n = _number(m, AVERAGED_KEY, whole=True)
    if n is None:
        return None
    freq = m.excitation_frequency()
    if freq is None or not (math.isfinite(freq) and freq > 0):
        raise DamperlabError(f"{m.label}: metadata {AVERAGED_KEY} = {int(n)} says the record is one averaged cycle, "
                             f"but it gives no frequency > 0 (freq_hz = {freq!r})")
    span = m.t.size / m.sample_rate                  # m samples of one period, without its repeated end point
    if abs(span * freq - 1.0) > 1.0 / m.t.size:
        raise DamperlabError(f"{m.label}: metadata {AVERAGED_KEY} = {int(n)} says the record is one averaged cycle "
                             f"of {freq:g} Hz ({1 / freq:.6g} s), but its {m.t.size} samples span {span:.6g} s")
    order = _number(m, "order", whole=True)
    return AveragedCycle(int(n), float(freq), _number(m, "cutoff_hz"), None if order is None else int(order),
                         _number(m, "position_cutoff_hz"))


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
    record : FilteredRecord
        The filtered record.
    average : CycleAverage, optional
        The averaged cycle (None: not averaged).
    cutoff_source : str
        "automatic (residual analysis)" or "given".
    not_averaged : str, optional
        Why the record was not averaged (None: averaged, or not asked to be).
    orders : tuple of int, optional
        Further filter orders of the residual analysis's figure.
    analysis : ResidualAnalysis, optional
        The residual analysis that chose the cut-off (None: the cut-off was given; :attr:`residual` runs it
        when it is first asked for).
    """
    measurement: Measurement
    record: FilteredRecord
    average: CycleAverage | None
    cutoff_source: str                # "automatic (residual analysis)" or "given"
    not_averaged: str | None = None
    orders: tuple[int, ...] | None = None
    analysis: ResidualAnalysis | None = dataclasses.field(default=None, repr=False)

    @functools.cached_property
    def residual(self) -> ResidualAnalysis:
        """Winter's residual analysis of the force (3.1) at the record's cut-off and order: the one that chose an
        automatic cut-off, else run when first asked for (about 200 filter runs that a given cut-off does not need
        to filter the record; the summary, the reports and the figures ask for it)."""
        if self.analysis is not None:
            return self.analysis
        m = self.measurement
        return residual_analysis(m.F, m.sample_rate, order=self.record.order, cutoff_hz=self.record.cutoff_hz,
                                 orders=self.orders)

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

    def plot(self, fig: Any = None, *, title: str = "", convention: Convention = Convention.THESIS) -> Any:
        """CVP with the quarters of Fig. 2.5 and the force-displacement loop of the averaged cycle (or of the
        filtered record); returns the Figure and writes nothing.

        Parameters
        ----------
        fig : Figure, optional
            Figure to draw into (None: a new one).
        title : str
            Title of the figure (default: the record's label).
        convention : Convention
            Sign of the force: "thesis" negative in compression (4.5), "dyno" positive in compression.
        """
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

    def columns(self, convention: Convention = Convention.THESIS) -> dict:
        """t_s, x_m, v_mps, F_N of the averaged cycle when averaged, else of the filtered record
        (*convention* 'dyno': F positive in compression).

        Parameters
        ----------
        convention : Convention
            Sign of the force: "thesis" negative in compression (4.5), "dyno" positive in compression.

        Returns
        -------
        dict
            ``t_s`` [s], ``x_m`` [m], ``v_mps`` [m/s], ``F_N`` [N] and, when recorded, ``temperature_C`` [degC].
        """

        cols = dict((self.average or self.record).columns())
        sign = force_sign(convention)
        if sign != 1.0:
            cols["F_N"] = sign * cols["F_N"]
        if self.average is not None and self.average.temperature is not None:
            cols["temperature_C"] = self.average.temperature
        elif self.average is None and self.measurement.temperature is not None:
            cols["temperature_C"] = self.measurement.temperature
        return cols

    def to_csv(self, path: str | Path, convention: Convention = Convention.THESIS) -> Path:
        """Write :meth:`columns` as a plain CSV and the processing and source metadata into its JSON sidecar.

        Parameters
        ----------
        path : str or pathlib.Path
            The CSV file to write (its sidecar is ``<path>.json``).
        convention : Convention
            Sign of the force written: "thesis" negative in compression (4.5), "dyno" positive (said in the sidecar).

        Returns
        -------
        pathlib.Path
            The path written.
        """
        meta = {f"source_{k}": v for k, v in self.measurement.metadata.items() if k != "force_positive"}
        what = (f"one cycle averaged over {self.average.cycles_in} cycles of the filtered record"
                if self.average else "the filtered record")
        # the run's settings stay the run's (compare and fit apply them to the damper), beside the source's metadata
        settings = file_settings(self.measurement.metadata)
        if "file_settings" in self.measurement.metadata:
            settings["file_settings"] = self.measurement.metadata["file_settings"]
        meta = {**settings, **meta}
        if self.average is not None:
            # what a reader needs to take the file as the one periodic cycle it is, filtered (averaged_cycle)
            r = self.record
            meta = {AVERAGED_KEY: self.average.cycles_in, "freq_hz": self.average.freq, "cutoff_hz": r.cutoff_hz,
                    "order": r.order, "position_cutoff_hz": r.position_cutoff_hz, **meta}
        pos = ("" if self.record.position_cutoff_hz == self.record.cutoff_hz else
               f", position at {self.record.position_cutoff_hz:.4g} Hz")
        meta = {"processed": f"{what}; zero-phase Butterworth order {self.record.order}, cut-off "
                             f"{self.record.cutoff_hz:.4g} Hz ({self.cutoff_source}){pos}",
                "input": self.measurement.label, "synthetic": self.measurement.synthetic, **meta}
        if convention != "thesis":
            # said in the file, so that damperlab reads it back in its own convention
            meta = {"convention": describe(convention), "force_positive": "compression", **meta}
        return write_table(path, self.columns(convention), meta, what="processed record", plain=True)


def process_measurement(m: Measurement, *, cutoff: float | str = "auto", order: int = THESIS_ORDER,
                        freq: float | None = None, n_cycles: int | None = None, average: bool | None = None,
                        orders: tuple[int, ...] | None = None,
                        position_cutoff_hz: float | None = None, cutoff_is_default: bool = False) -> Processed:
    """Filter *m* (cut-off ``"auto"`` from the residual analysis of the force, or in Hz) and average its cycles.

    By default (*average* None) a periodic record is averaged over every
    complete cycle after the start-up one (:func:`~damperlab.measurements.cycle_table.default_first`),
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
    A record that holds one cycle averaged before (``damperlab process
    --out``, :func:`averaged_cycle`) is taken as that cycle, not averaged
    again; with the cut-off "auto" (or *cutoff_is_default*) it is not filtered
    again either (its metadata say how it was), a cut-off given filters it as
    one period.
    A cut-off given is the one filter run: the residual analysis (the residual
    curve and the noise figures at that cut-off, about 200 filter runs) runs only
    when :attr:`Processed.residual` is first asked for (the summary, the reports).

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
    cutoff_is_default : bool
        *cutoff* is a command's default, not the user's: a cycle averaged before keeps the filter it went through.
    """
    fs = m.sample_rate
    one = averaged_cycle(m)
    if one is not None and (freq is not None or n_cycles is not None):
        raise DamperlabError(f"{m.label} holds one cycle averaged over {one.n_avg} cycles at {one.freq:g} Hz (its "
                             "metadata say so); give neither the frequency nor the number of cycles")
    if isinstance(cutoff, str) and cutoff != "auto":
        raise DamperlabError(f"cut-off {cutoff!r} must be 'auto' or a frequency in Hz")
    keep = (cutoff == "auto" or cutoff_is_default) and position_cutoff_hz is None
    before = one.record(m) if one is not None and keep else None
    ra: ResidualAnalysis | None = None          # a given cut-off filters once: the analysis waits until asked for
    if before is not None:
        # an averaged cycle was filtered before it was averaged: not filtered a second time
        source = "as filtered before it was averaged (the file's metadata)"
        rec = before
    else:
        if isinstance(cutoff, str):
            ra = residual_analysis(m.F, fs, order=order, orders=orders)
            fc = ra.cutoff_hz
            source = "automatic (residual analysis)"
        else:
            fc = float(cutoff)
            source = "given"
        rec = filter_record(m.t, m.x, m.F, fc, order, position_cutoff_hz=position_cutoff_hz,
                            periodic=one is not None)
    done = functools.partial(Processed, m, rec, orders=orders, analysis=ra)
    if one is not None and average is not False:
        # one periodic cycle averaged before: taken as it is (not averaged again, no cycles added)
        return done(as_one_cycle(rec.t, rec.x, rec.F, one.freq, one.n_avg, temperature=m.temperature), source)
    if average is False:
        if n_cycles is not None or freq is not None:
            raise DamperlabError("the number of cycles and the frequency locate the cycles to average; give "
                                 "neither to keep the filtered record unaveraged")
        return done(None, source)
    f = freq if freq is not None else m.excitation_frequency()
    try:
        avg = average_cycles(rec.t, rec.x, rec.F, freq=f, n_cycles=n_cycles, temperature=m.temperature)
    except DamperlabError as exc:
        if average or n_cycles is not None or freq is not None:
            raise
        return done(None, source, not_averaged=f"{exc}; the filtered record is written")
    if freq is None and f is not None:
        avg = dataclasses.replace(avg, freq_source="from the file's metadata")
    return done(avg, source)
