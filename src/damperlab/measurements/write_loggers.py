"""The writers of data-logger files: LabVIEW TDMS (nptdms's TdmsWriter) and ASAM MDF4 (asammdf's MDF.append), the
generators of such files with a known truth (issue 25): the tests', and ``damperlab synthesize --out run.tdms``.

:func:`write_tdms` and :func:`write_mdf` write channels by name with their units (a TDMS group ``Dyno`` of
LabVIEW waveform channels or with a ``Time`` channel; MDF channel groups, one per rate, each with its master time
channel), the run's metadata as file properties; :func:`write_logger_copy` writes a
:class:`~damperlab.measurements.Measurement` so, :func:`copy_to_logger` any export (a dyno's CSV) as that dyno's
logger would have written it. :mod:`damperlab.measurements.read_loggers` reads them back.
"""
from __future__ import annotations

import io
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..extras import require
from ..outputs import register_own_file, write_bytes
from ..units import to_si
from .channels import unit_dimension
from .raw import DATETIME, MDF_SUFFIXES, NUMBER, TDMS_SUFFIXES
from .read_loggers import parse_time
from .readers import read_raw
from .tables import parse_header_cell

# ---- writers: the generators of logger files ------------------------------------------------------

Channels = Mapping[str, tuple[np.ndarray, str]]


def write_tdms(path: str | Path, t: np.ndarray, channels: Channels, *, group: str = "Dyno",
               waveform: bool = True, properties: Mapping[str, Any] | None = None) -> Path:
    """Write a LabVIEW TDMS file of one group, as a LabVIEW VI logging a dyno writes it.

    Parameters
    ----------
    path : str or pathlib.Path
        The .tdms file.
    t : numpy.ndarray
        The time stamps [s], evenly spaced when *waveform*.
    channels : mapping of str to (numpy.ndarray, str)
        Channel name -> (values, unit), e.g. ``{"Displacement": (x_mm, "mm"), "Force": (F, "N")}``; each
        channel's unit goes into its ``unit_string`` property.
    group : str
        The group's name.
    waveform : bool
        True: waveform channels (``wf_increment``, ``wf_start_offset``, ``wf_samples``) and no time channel;
        False: a channel ``Time`` [s] first.
    properties : mapping, optional
        File (root) properties, e.g. the run's settings.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    require("nptdms", "io", f"writing the LabVIEW TDMS file {path}")
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    path = Path(path)
    t = np.asarray(t, dtype=float)
    objs: list[Any] = [RootObject(properties={str(k): _tdms_value(v) for k, v in (properties or {}).items()}),
                       GroupObject(group)]
    if waveform:
        dt = float(np.median(np.diff(t)))
        wf = {"wf_increment": dt, "wf_start_offset": float(t[0]), "wf_samples": int(t.size),
              "wf_xname": "Time", "wf_xunit_string": "s"}
    else:
        wf = {}
        objs.append(ChannelObject(group, "Time", t, properties={"unit_string": "s"}))
    for name, (values, unit) in channels.items():
        objs.append(ChannelObject(group, name, np.asarray(values, dtype=float),
                                  properties={"unit_string": unit, **wf}))
    buf = io.BytesIO()
    with TdmsWriter(buf) as w:
        w.write_segment(objs)
    return _write(path, buf.getvalue())


def _write(path: Path, data: bytes) -> Path:
    """Atomically, the target checked first (:func:`damperlab.outputs.write_bytes`), and known as damperlab's."""
    write_bytes(path, data, "measurement")
    register_own_file(path)
    return path


def _tdms_value(v: Any) -> Any:
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bool):
        return str(v).lower()
    return v if isinstance(v, (int, float, str)) else str(v)


def write_mdf(path: str | Path, groups: Mapping[str, tuple[np.ndarray, Channels]], *,
              properties: Mapping[str, Any] | None = None) -> Path:
    """Write an ASAM MDF 4.10 file: one channel group per rate, each with its master (time) channel.

    Parameters
    ----------
    path : str or pathlib.Path
        The .mf4 file.
    groups : mapping of str to (numpy.ndarray, mapping)
        Group (acquisition) name -> (its time stamps [s], channel name -> (values, unit)).
    properties : mapping, optional
        Written as the ``<common_properties>`` of the header comment (the run's settings).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    require("asammdf", "io", f"writing the ASAM MDF file {path}")
    from asammdf import MDF, Signal

    path = Path(path)
    mdf = MDF(version="4.10")
    try:
        for gname, (t, chans) in groups.items():
            t = np.asarray(t, dtype=float)
            mdf.append([Signal(np.asarray(v, dtype=float), t, name=n, unit=u) for n, (v, u) in chans.items()],
                       comment=gname, acq_name=gname)
        root = ET.Element("HDcomment")
        ET.SubElement(root, "TX").text = "damperlab dyno run"
        props = ET.SubElement(root, "common_properties")
        for k, v in (properties or {}).items():
            ET.SubElement(props, "e", name=str(k)).text = str(v)
        mdf.header.comment = ET.tostring(root, encoding="unicode")
        buf = io.BytesIO()
        mdf.save(buf)
    finally:
        mdf.close()
    return _write(path, buf.getvalue())


def write_logger_copy(m: Any, path: str | Path, *, waveform: bool = True) -> Path:
    """Write a measurement as a logger file (.tdms or .mf4 by the extension): group ``Dyno``, channels
    ``Displacement`` [mm], ``Force`` [N] and ``Temperature`` [degC] where the record has one, its metadata as
    file properties. The model's conventions are kept (x from full extension positive in compression, F negative
    in compression (4.5)), so the generic profile reads it back as the same record.

    Parameters
    ----------
    m : damperlab.measurements.Measurement
        The record.
    path : str or pathlib.Path
        The file to write: .tdms (LabVIEW waveform channels, or a ``Time`` channel with *waveform* False) or
        .mf4 (one channel group with its master time channel).
    waveform : bool
        TDMS only: waveform channels (True) or a time channel.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    chans: dict[str, tuple[np.ndarray, str]] = {"Displacement": (np.asarray(m.x) * 1e3, "mm"),
                                                "Force": (np.asarray(m.F), "N")}
    temp = dict(m.channels).get("temperature_C")
    if temp is not None:
        chans["Temperature"] = (np.asarray(temp), "degC")
    meta = {k: v for k, v in m.metadata.items() if isinstance(v, (bool, int, float, str, np.generic))}
    ext = path.suffix.lower()
    if ext in TDMS_SUFFIXES:
        return write_tdms(path, m.t, chans, waveform=waveform, properties=meta)
    if ext in MDF_SUFFIXES:
        return write_mdf(path, {"Dyno": (m.t, chans)}, properties=meta)
    raise DamperlabError(f"{path}: a logger copy is written as .tdms or .mf4, not {ext or 'a file without one'}")


def copy_to_logger(source: str | Path, path: str | Path, *, time: str | None = None, group: str = "Dyno",
                   waveform: bool = True) -> Path:
    """Write a copy of any export (a dyno's CSV, say) as a logger file (.tdms or .mf4 by the extension), as that
    dyno's logger would have written it: one channel per numeric column, named by the column's quantity with its
    unit as the channel's unit (``Force (N)`` -> channel ``Force``, unit N), the time column as the time base
    (waveform properties, a ``Time`` channel, or the MDF master), the file's metadata as file properties. Of two
    columns of one name (``Force (V)`` and ``Force (N)``: a transducer's volts and its scaled channel) the one in a
    unit of a physical quantity is kept, as a logger keeps the scaled channel. The values are copied as they are
    (the file's own units, signs and zero), so the profile that reads the export reads the copy.

    Parameters
    ----------
    source : str or pathlib.Path
        Any export :func:`damperlab.measurements.readers.read_raw` reads.
    path : str or pathlib.Path
        The .tdms or .mf4 file to write.
    time : str, optional
        The time column of *source* (None: the column whose name says time, with a time unit or of date-times).
    group : str
        The TDMS group / MDF channel group.
    waveform : bool
        TDMS only: waveform channels (True) or a ``Time`` channel.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    raw = read_raw(source)
    tcol = time or next((c for c in raw.columns if parse_time(_split_unit(c)[0])
                         and raw.kinds.get(c) in (NUMBER, DATETIME)), None)
    if tcol is None or tcol not in raw.data:
        raise DamperlabError(f"{source}: no time column to copy as the logger's time base (columns: "
                             f"{', '.join(raw.columns)}); name it with time=")
    t = np.asarray(raw.data[tcol], dtype=float)
    if raw.kinds.get(tcol) != DATETIME:
        unit = _split_unit(tcol)[1]
        if unit:
            t = t * to_si(1.0, unit)
    chans: dict[str, tuple[np.ndarray, str]] = {}
    for c in raw.columns:
        if c == tcol or raw.kinds.get(c) != NUMBER or c not in raw.data:
            continue
        name, unit = _split_unit(c)
        if name in chans:
            if unit_dimension(chans[name][1] or "?") is not None or unit_dimension(unit or "?") is None:
                continue
        chans[name] = (raw.data[c], unit or "")
    meta = {k: v for k, v in raw.metadata.items() if isinstance(v, (bool, int, float, str))}
    ext = Path(path).suffix.lower()
    if ext in TDMS_SUFFIXES:
        return write_tdms(path, t, chans, group=group, waveform=waveform, properties=meta)
    if ext in MDF_SUFFIXES:
        return write_mdf(path, {group: (t, chans)}, properties=meta)
    raise DamperlabError(f"{path}: a logger copy is written as .tdms or .mf4, not {ext or 'a file without one'}")


def _split_unit(column: str) -> tuple[str, str | None]:
    """``'Force (N)'`` -> ``('Force', 'N')`` (the name's case kept); ``'x_mm'`` -> ``('x', 'mm')``."""
    name, unit = parse_header_cell(column)
    if unit is None:
        return column.strip(), None
    for sep in ("[", "(", "_"):
        head = column.rsplit(sep, 1)[0].strip()
        if head.lower() == name:
            return head, unit
    return name, unit
