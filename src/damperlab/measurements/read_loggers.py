"""The readers of data-logger files: LabVIEW TDMS (nptdms) and ASAM MDF4 (asammdf) (Section 2.2.2, 3.1; issue 25).

Each channel becomes a column named by the channel and its unit, ``Force [N]`` (a TDMS channel's
``unit_string`` property, an MDF signal's unit), so that the columns are found by name and unit as those of
any other export: guessed (:func:`damperlab.measurements.channels.resolve_channels`) or named by a dyno
profile's ``[columns]`` (``force = "Force"``: the bare channel name is enough).

The time base:

- TDMS: a channel named for the time (``Time``, ``t``, with a time unit), else the waveform properties of
  the channels (``wf_increment``, ``wf_start_offset``: a LabVIEW waveform channel); it becomes the column
  ``Time [s]``. A group is chosen with ``--group`` (a profile's ``group``) when the file holds several.
- MDF: the master (time) channel of each channel group.

Channels at different rates (several MDF channel groups, or TDMS waveforms of different ``wf_increment``)
are refused, the rates named, unless resampling is asked for (``--resample``): the slower channels are then
interpolated linearly onto the time base of the fastest, and the metadata key ``resampled`` says so.

File properties (TDMS root and group properties; the ``<common_properties>`` of an MDF header comment)
become metadata. nptdms and asammdf are imported when a file is read; without them the reader says which
``pip install`` brings them.

:mod:`damperlab.measurements.write_loggers` writes such files (the generators of the tests and of
``damperlab synthesize --out run.tdms``).
"""
from __future__ import annotations

import gc
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..extras import require
from ..units import dimension_of, to_si
from .raw import MDF_SUFFIXES, NUMBER, TDMS_SUFFIXES, RawTable, coerce_value, too_many

LOGGER_SUFFIXES = TDMS_SUFFIXES + MDF_SUFFIXES
#: the first bytes of a TDMS segment and of an MDF file (their identification blocks)
TDMS_MAGIC = b"TDSm"
MDF_MAGIC = b"MDF     "
#: relative difference of two sample steps counted as one rate
RATE_TOLERANCE = 1e-6
_TIME_NAMES = ("t", "time", "timestamp", "zeit")


def _need(module: str, path: Path, what: str) -> Any:
    return require(module, "io", f"reading the {what} file {path}")


def _check_lead(path: Path, magic: bytes, what: str) -> None:
    """Refuse an empty file, or one that does not begin as a *what* file does, in one line."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(len(magic))
    except OSError as exc:
        raise DamperlabError(f"{path}: cannot be read ({exc})") from None
    if not head:
        raise DamperlabError(f"{path}: is empty (0 bytes), not a {what} file")
    if head != magic:
        raise DamperlabError(f"{path}: is not a {what} file (it does not begin with {magic.decode().strip()!r})")


def _column(name: str, unit: str | None) -> str:
    unit = (unit or "").strip()
    return f"{name} [{unit}]" if unit else name


def _meta_value(v: Any) -> Any:
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, (bool, int, float)):
        return v
    return coerce_value(str(v))


class _Series:
    """One channel read from a logger file: its column name, values and time stamps [s]."""

    def __init__(self, group: str, name: str, unit: str | None, values: np.ndarray, t: np.ndarray):
        self.group, self.name, self.unit = group, name, unit
        self.values, self.t = values, t

    @property
    def column(self) -> str:
        return _column(self.name, self.unit)


def _step(t: np.ndarray) -> float:
    return float(np.median(np.diff(t))) if t.size > 1 else math.nan


def _one_time_base(path: Path, fmt: str, series: list[_Series], resample: bool,
                   meta: dict[str, Any]) -> tuple[np.ndarray, list[_Series]]:
    """All channels on one time base: the one they share, or (*resample*) the fastest, the others interpolated."""
    bases: list[np.ndarray] = []
    of: list[int] = []
    for s in series:
        k = next((i for i, b in enumerate(bases) if b.size == s.t.size and
                  (b is s.t or np.allclose(b, s.t, rtol=RATE_TOLERANCE, atol=0.0))), None)
        if k is None:
            bases.append(s.t)
            k = len(bases) - 1
        of.append(k)
    if len(bases) == 1:
        return bases[0], series
    steps = [_step(b) for b in bases]
    fast = int(np.nanargmin(steps)) if not all(math.isnan(x) for x in steps) else 0
    if not resample:
        rates = []
        for k, b in enumerate(bases):
            names = ", ".join(f"{s.group}/{s.column}" for s, j in zip(series, of, strict=True) if j == k)
            rate = f"{1.0 / steps[k]:.6g} Hz" if math.isfinite(steps[k]) and steps[k] > 0 else f"{b.size} sample(s)"
            rates.append(f"{rate}: {names}")
        raise DamperlabError(f"{path}: the {fmt} file's channels are sampled at several rates ({'; '.join(rates)}); "
                             "ask for resampling (--resample) to interpolate them onto the fastest one's time base, "
                             "or export them at one rate")
    t = bases[fast]
    out: list[_Series] = []
    moved = []
    for s, k in zip(series, of, strict=True):
        if k == fast:
            out.append(s)
            continue
        if s.t.size < 2 or np.any(np.diff(s.t) <= 0):
            raise DamperlabError(f"{path}: channel {s.group}/{s.column}: its time stamps do not increase; it "
                                 "cannot be interpolated onto the other channels' time base")
        out.append(_Series(s.group, s.name, s.unit, np.interp(t, s.t, s.values), t))
        moved.append(f"{s.group}/{s.column} ({1.0 / _step(s.t):.6g} Hz)")
    meta["resampled"] = (f"channels {', '.join(moved)} interpolated linearly onto the {1.0 / steps[fast]:.6g} Hz "
                         "time base of the fastest channels (--resample)")
    return t, out


def _table(path: Path, fmt: str, t: np.ndarray, series: list[_Series], meta: dict[str, Any],
           max_rows: int) -> RawTable:
    if t.size > max_rows:
        raise too_many(path, t.size, max_rows, "samples")
    cols: dict[str, np.ndarray] = {}
    names = [s.column for s in series]
    base = next((c for c in names if parse_time(c)), None)
    if base is None:
        base = "Time [s]"
        cols[base] = np.array(t, dtype=float)
    for s in series:
        col = s.column if names.count(s.column) == 1 else f"{s.group}/{s.column}"
        cols[col] = np.array(s.values, dtype=float)
    return RawTable(path, fmt, list(cols), cols, {k: NUMBER for k in cols}, meta, int(t.size), None,
                    row_label="sample", time_base=base)


def parse_time(column: str) -> bool:
    """True when *column* (``'Time [s]'``, ``'t'``) names a time channel.

    Parameters
    ----------
    column : str
        A column name as the readers here make them.
    """
    return column.split("[")[0].strip().lower() in _TIME_NAMES


# ---- TDMS ---------------------------------------------------------------------------------------

def read_tdms(path: Path, group: str | None, max_rows: int, resample: bool = False) -> RawTable:
    """Read a LabVIEW TDMS file (see the module docstring).

    Parameters
    ----------
    path : pathlib.Path
        The .tdms file.
    group : str or None
        The group to read (None: the only group holding numeric channels).
    max_rows : int
        The reader's limit of samples.
    resample : bool
        Interpolate channels of different rates onto the fastest one's time base (else refused).
    """
    nptdms = _need("nptdms", path, "LabVIEW TDMS")
    _check_lead(path, TDMS_MAGIC, "LabVIEW TDMS")
    _check_segments(path)
    try:
        # the channels' lengths from the metadata first: a record beyond the limit is refused before it is read
        for mg in nptdms.TdmsFile.read_metadata(str(path)).groups():
            for c in mg.channels():
                if len(c) > max_rows:
                    raise too_many(path, len(c), max_rows, f"samples in channel {mg.name}/{c.name}")
        fh = nptdms.TdmsFile.read(str(path))
    except DamperlabError:
        raise
    except Exception as exc:  # noqa: BLE001 - nptdms raises several types for a damaged file
        raise DamperlabError(f"{path}: cannot be read as a LabVIEW TDMS file, it may be truncated or damaged "
                             f"({type(exc).__name__}: {exc})") from None
    meta: dict[str, Any] = {k: _meta_value(v) for k, v in fh.properties.items() if k != "name"}
    groups = [g for g in fh.groups() if any(_numeric(c) for c in g.channels())]
    if group is not None:
        chosen = [g for g in fh.groups() if g.name == group]
        if not chosen:
            raise DamperlabError(f"{path}: no group {group!r}; its groups: "
                                 f"{', '.join(g.name for g in fh.groups()) or 'none'}")
        groups = chosen
    if not groups:
        raise DamperlabError(f"{path}: the TDMS file holds no channel of numbers (groups: "
                             f"{', '.join(g.name for g in fh.groups()) or 'none'})")
    if len(groups) > 1:
        raise DamperlabError(f"{path}: the TDMS file holds several groups of channels "
                             f"({', '.join(g.name for g in groups)}); choose one with --group (a profile's [read] group)")
    g = groups[0]
    meta.update({k: _meta_value(v) for k, v in g.properties.items()})
    meta["tdms_group"] = g.name
    chans = [c for c in g.channels() if _numeric(c)]
    time = [c for c in chans if parse_time(_column(c.name, _unit(c))) and _unit(c) not in (None, "")]
    series: list[_Series] = []
    if time:
        tc = time[0]
        t = _time_values(path, g.name, tc)
        for c in chans:
            if c is tc:
                continue
            v = np.asarray(c[:], dtype=float)
            if v.size != t.size:
                raise DamperlabError(f"{path}: channel {g.name}/{c.name} holds {v.size} values but the time channel "
                                     f"{g.name}/{tc.name} {t.size}; a channel must have a value at every time stamp")
            series.append(_Series(g.name, c.name, _unit(c), v, t))
        series.insert(0, _Series(g.name, tc.name, "s", t, t))          # converted to s
    else:
        for c in chans:
            if "wf_increment" not in c.properties:
                raise DamperlabError(f"{path}: channel {g.name}/{c.name} has no time base: the group has no time "
                                     "channel (e.g. 'Time' in s) and the channel no waveform properties "
                                     "(wf_increment, wf_start_offset)")
            dt = float(c.properties["wf_increment"])
            if not (math.isfinite(dt) and dt > 0):
                raise DamperlabError(f"{path}: channel {g.name}/{c.name}: wf_increment {dt!r} must be a time "
                                     "step > 0 s")
            t0 = float(c.properties.get("wf_start_offset", 0.0))
            v = np.asarray(c[:], dtype=float)
            series.append(_Series(g.name, c.name, _unit(c), v, t0 + dt * np.arange(v.size)))
    t, series = _one_time_base(path, "TDMS", series, resample, meta)
    return _table(path, "tdms", t, series, meta, max_rows)


#: a TDMS segment's lead-in: 'TDSm', the table-of-contents mask, the version, the offsets of the next segment and of
#: the raw data (from the end of the lead-in)
_LEAD_IN = 28
_TOC_BIG_ENDIAN = 1 << 6
_INCOMPLETE = 0xFFFFFFFFFFFFFFFF


def _check_segments(path: Path) -> None:
    """Refuse a TDMS file whose segments do not tile it: one cut short (a truncated copy, a full disk) would be
    read by nptdms as far as it goes, a channel silently shorter or missing. A last segment that LabVIEW marks
    as not closed (next-segment offset all ones) is read to the end of the file."""
    import struct

    size = path.stat().st_size
    pos = 0
    with open(path, "rb") as fh:
        while pos < size:
            fh.seek(pos)
            lead = fh.read(_LEAD_IN)
            if len(lead) < _LEAD_IN or lead[:4] != TDMS_MAGIC:
                raise DamperlabError(f"{path}: cannot be read as a LabVIEW TDMS file, it may be truncated or damaged "
                                     f"(segment at byte {pos:,} of {size:,} has no complete lead-in)")
            toc = struct.unpack("<I", lead[4:8])[0]
            order = ">" if toc & _TOC_BIG_ENDIAN else "<"
            _version, nxt, raw = struct.unpack(order + "IQQ", lead[8:28])
            if nxt == _INCOMPLETE:
                return
            end = pos + _LEAD_IN + nxt
            if end > size or raw > nxt:
                raise DamperlabError(f"{path}: cannot be read as a LabVIEW TDMS file, it may be truncated or damaged "
                                     f"(segment at byte {pos:,} ends at byte {end:,}, after the file's end at "
                                     f"{size:,})")
            pos = end


def _numeric(c: Any) -> bool:
    return c.dtype is not None and np.dtype(c.dtype).kind in "fiu" and len(c) > 0


def _unit(c: Any) -> str | None:
    u = c.properties.get("unit_string")
    return str(u).strip() if u is not None and str(u).strip() else None


def _time_values(path: Path, group: str, c: Any) -> np.ndarray:
    unit = _unit(c) or "s"
    try:
        ok = dimension_of(unit) == "time"
    except DamperlabError:
        ok = False
    if not ok:
        raise DamperlabError(f"{path}: channel {group}/{c.name} (the time) has unit {unit!r}; it needs a time unit "
                             "(s, ms)")
    return np.asarray(c[:], dtype=float) * to_si(1.0, unit)


# ---- MDF ----------------------------------------------------------------------------------------

def read_mdf(path: Path, max_rows: int, resample: bool = False) -> RawTable:
    """Read an ASAM MDF file (MDF4; asammdf reads MDF3 too) (see the module docstring).

    Parameters
    ----------
    path : pathlib.Path
        The .mf4 / .mdf file.
    max_rows : int
        The reader's limit of samples.
    resample : bool
        Interpolate channel groups of different rates onto the fastest one's time base (else refused).
    """
    asammdf = _need("asammdf", path, "ASAM MDF")
    _check_lead(path, MDF_MAGIC, "ASAM MDF")
    failure = None
    hook = sys.unraisablehook
    # asammdf's half-made reader of a file it could not open fails again in its __del__: not worth a second message
    sys.unraisablehook = lambda _u: None
    try:
        try:
            mdf = asammdf.MDF(str(path))
        except Exception as exc:  # noqa: BLE001 - asammdf raises several types for a damaged file
            failure = f"{type(exc).__name__}: {exc}"
        if failure is not None:
            gc.collect()
    finally:
        sys.unraisablehook = hook
    if failure is not None:
        raise DamperlabError(f"{path}: cannot be read as an ASAM MDF file, it may be truncated or damaged "
                             f"({failure})")
    try:
        meta = _mdf_properties(mdf)
        series: list[_Series] = []
        for gi, grp in enumerate(mdf.groups):
            master = mdf.masters_db.get(gi)
            gname = str(getattr(grp.channel_group, "acq_name", "") or f"group {gi}")
            n = int(getattr(grp.channel_group, "cycles_nr", 0))
            if n > max_rows:                      # refused before its samples are read
                raise too_many(path, n, max_rows, f"samples in channel group {gname}")
            for ci, ch in enumerate(grp.channels):
                if ci == master or ch.channel_type in (2, 3):          # the master (time) channel
                    continue
                try:
                    sig = mdf.get(group=gi, index=ci)
                except Exception as exc:  # noqa: BLE001 - a damaged data block
                    raise DamperlabError(f"{path}: channel {gname}/{ch.name} cannot be read, the file may be "
                                         f"truncated or damaged ({type(exc).__name__}: {exc})") from None
                if sig.samples.dtype.kind not in "fiub" or sig.samples.ndim != 1 or sig.samples.size == 0:
                    continue
                if sig.samples.size > max_rows:
                    raise too_many(path, sig.samples.size, max_rows, f"samples in channel {gname}/{sig.name}")
                series.append(_Series(gname, sig.name, sig.unit or None, np.asarray(sig.samples, dtype=float),
                                      np.asarray(sig.timestamps, dtype=float)))
    finally:
        mdf.close()
    if not series:
        raise DamperlabError(f"{path}: the MDF file holds no channel of numbers")
    t, series = _one_time_base(path, "MDF", series, resample, meta)
    return _table(path, "mdf", t, series, meta, max_rows)


def _mdf_properties(mdf: Any) -> dict[str, Any]:
    """The ``<common_properties>`` of the header comment (``<e name="key">value</e>``) as metadata."""
    meta: dict[str, Any] = {}
    text = str(mdf.header.comment or "")
    if "<" not in text:
        return {"comment": text} if text.strip() else {}
    try:
        root = ET.fromstring(text)
    except ET.ParseError:
        return {"comment": text}
    tx = root.findtext("TX")
    if tx and tx.strip():
        meta["comment"] = tx.strip()
    for e in root.iter("e"):
        if e.get("name"):
            meta[str(e.get("name"))] = coerce_value(e.text or "")
    return meta
