"""TeimOrbit damper property files (.dpr): the steady force-velocity curve that multibody codes read.

Adams Car, SIMPACK and MotionSolve's AutoDamper read a damper as a force-velocity curve in a TeimOrbit property
file: ASCII blocks ``[NAME]`` of ``KEY = value`` lines, ``$`` starting a comment, strings in single quotes. The
layout written here follows the sample damper file of Altair's MotionView AutoDamper reference
(https://2021.help.altair.com/2021.1/hwdesktop/mv/topics/motionview/entity_autodamper_r.htm: ``[HEADER]`` with
``FILE_TYPE = 'dpr'``, ``FILE_VERSION = 4.0``, ``FILE_FORMAT = 'ASCII'``, then ``[UNITS]``, then the curve)::

    $----------------------------------------------------------------HEADER
    [HEADER]
    FILE_TYPE = 'dpr'
    FILE_VERSION = 4.0
    FILE_FORMAT = 'ASCII'
    $-----------------------------------------------------------------UNITS
    [UNITS]
    LENGTH = 'meter'
    FORCE = 'newton'
    ...
    $-----------------------------------------------------------------CURVE
    [CURVE]
    { velocity force }
    -0.6126 -1523.2
    ...

Sign convention of the file (the multibody codes' one): **velocity positive in extension (rebound), force
positive in extension**, so that the curve rises through the origin: a damper opposes its motion with a force of
the velocity's sign along the line that joins its eyes. damperlab's own convention (thesis (4.5)) has v > 0 in
compression and F < 0 in compression; the file therefore holds (v_file, F_file) = (-v, F). The evidence: the
damper curves of the Adams Car mini-baja database as tabulated in the public repository rcyaon/suspension-board
(``data/adams-mini-baja/mini_baja_curves.csv``: ``dampers.tbl/baja_rear_damper.dpr`` runs from -171.5 lbf at
-200 in/s through (0, 0) to +279.0 lbf at +200 in/s, the larger force on the positive side, where a damper's
rebound damping lies; ``mdi_shk_0001.dpr`` from -11401 N at -2725 mm/s to +11301 N), read there as "the damper
curve is + in extension". Those curves hold the origin; the file written here holds it too (the force at rest is
the gas force, which the curve leaves out). Adams' own files name the first block ``[MDI_HEADER]``; the reader
takes either.

The curve is the set's gas-compensated steady characteristic over +-v_max: the PVP (Section 2.2.2) of full-stroke
sines at the look-up-table frequencies of Section 6.2.2 (0.1 to 2.5 Hz), each run's static gas force subtracted
(:func:`damperlab.measurements.conventions.static_gas_force`), so that v_max = 2 pi 2.5 Hz x_max/2. A multibody
model carries the gas spring (if any) as a spring of its own.

:func:`read_dpr` reads such a file back as a :class:`LookupTable` (``ride --damper dpr:FILE``); a curve whose force
does not rise with velocity is refused.
"""
from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..errors import DamperlabError
from ..outputs import write_text
from .characteristics import LUT_FREQS_HZ, LookupTable, pvp_from_model

#: FILE_VERSION written (the AutoDamper sample's)
DPR_VERSION = 4.0
#: the units a .dpr may name, as factors to SI (m, N, s)
LENGTH_UNITS = {"meter": 1.0, "m": 1.0, "mm": 1e-3, "millimeter": 1e-3, "cm": 1e-2, "centimeter": 1e-2,
                "km": 1e3, "kilometer": 1e3, "inch": 0.0254, "in": 0.0254, "foot": 0.3048, "ft": 0.3048}
FORCE_UNITS = {"newton": 1.0, "n": 1.0, "kilonewton": 1e3, "kn": 1e3, "pound_force": 4.4482216152605,
               "lbf": 4.4482216152605, "kg_force": 9.80665, "kgf": 9.80665}
TIME_UNITS = {"second": 1.0, "sec": 1.0, "s": 1.0, "millisecond": 1e-3, "ms": 1e-3, "minute": 60.0,
              "min": 60.0, "hour": 3600.0}

_BLOCK = re.compile(r"^\[(\w+)\]$")
_KEY = re.compile(r"^(\w+)\s*=\s*(.+)$")


def steady_curve(params, freqs: Sequence[float] = LUT_FREQS_HZ, amplitude: float | None = None) -> LookupTable:
    """The set's gas-compensated steady curve (damperlab's convention: v > 0 and F < 0 in compression).

    The PVP of simulated full-stroke sines (:func:`pvp_from_model` with ``gas_compensate=True``) as a look-up
    table over +-v_max, v_max the fastest run's peak velocity, and the origin (0, 0) between the two branches
    when the rebound force is positive and the compression force negative there.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    freqs : sequence of float
        Sine frequencies [Hz] (default: the 15 of Section 6.2.2, 0.1 to 2.5 Hz).
    amplitude : float, optional
        Position amplitude [m] (None: x_max / 2, the full stroke).
    """
    pvp = pvp_from_model(params, freqs, amplitude, gas_compensate=True)
    lut = pvp.lookup_table()
    v, F = lut.v, lut.F
    reb = v < 0
    if reb.any() and (~reb).any() and F[reb][-1] > 0.0 > F[~reb][0]:
        k = int(reb.sum())            # the origin: no force at rest once the gas force is taken off
        v, F = np.insert(v, k, 0.0), np.insert(F, k, 0.0)
    return LookupTable(v, F, label=pvp.label)


def dpr_text(table: LookupTable, *, title: str = "") -> str:
    """The TeimOrbit damper property file of *table* (module docstring: layout and sign).

    Parameters
    ----------
    table : LookupTable
        Force [N] against velocity [m/s] in damperlab's convention (+ compression, F negative in compression).
    title : str
        A comment line (the source of the curve).
    """
    v_file, F_file = -table.v[::-1], table.F[::-1]      # extension positive (module docstring)
    check_monotone(v_file, F_file, "the curve to write")
    rule = "$" + "-" * 62
    lines = [f"{rule}HEADER", "[HEADER]", "FILE_TYPE = 'dpr'", f"FILE_VERSION = {DPR_VERSION:.1f}",
             "FILE_FORMAT = 'ASCII'", "(COMMENTS)", "{comment_string}",
             "'" + (title or table.label or "damperlab damper curve").replace("'", "") + "'",
             "'written by damperlab: velocity positive in extension (rebound), force positive in extension'",
             f"{rule}UNITS", "[UNITS]", "LENGTH = 'meter'", "ANGLE = 'degrees'", "FORCE = 'newton'",
             "MASS = 'kg'", "TIME = 'second'", f"{rule}CURVE", "[CURVE]", "{ velocity force }"]
    lines += [f"{v:.7g} {F:.7g}" for v, F in zip(v_file, F_file, strict=True)]
    return "\n".join(lines) + "\n"


def write_dpr(params, path: str | Path, freqs: Sequence[float] = LUT_FREQS_HZ,
              amplitude: float | None = None) -> Path:
    """Write the set's gas-compensated steady curve (:func:`steady_curve`) as a TeimOrbit .dpr file.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    path : str or pathlib.Path
        The .dpr file to write (atomically).
    freqs : sequence of float
        Sine frequencies [Hz] of the curve's points (default 0.1 to 2.5 Hz, Section 6.2.2).
    amplitude : float, optional
        Position amplitude [m] (None: x_max / 2).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    table = steady_curve(params, freqs, amplitude)
    return write_text(path, dpr_text(table), "damper property file")


def check_monotone(v: np.ndarray, F: np.ndarray, where: str) -> None:
    """Refuse a damper curve whose velocity or force does not strictly rise (file convention, extension +).

    Parameters
    ----------
    v : numpy.ndarray
        Velocities [m/s] in file order.
    F : numpy.ndarray
        Forces [N] in file order.
    where : str
        The file or curve, for messages.
    """
    bad = np.flatnonzero(np.diff(v) <= 0)
    if bad.size:
        raise DamperlabError(f"{where}: the [CURVE] velocities must strictly increase; row {bad[0] + 2} "
                             f"({v[bad[0] + 1]:g} m/s) follows {v[bad[0]]:g} m/s")
    bad = np.flatnonzero(np.diff(F) <= 0)
    if bad.size:
        raise DamperlabError(f"{where}: the damper curve is not monotone: the force must rise with velocity, but "
                             f"{F[bad[0] + 1]:g} N at {v[bad[0] + 1]:g} m/s follows {F[bad[0]]:g} N at "
                             f"{v[bad[0]]:g} m/s (row {bad[0] + 2} of [CURVE])")


def _unit(units: dict[str, str], key: str, table: dict[str, float], default: str, path: Path) -> float:
    name = units.get(key, default).strip().lower()
    if name not in table:
        raise DamperlabError(f"{path}: [UNITS] {key} = '{name}' is not a unit damperlab reads; it reads "
                             + ", ".join(sorted(table)))
    return table[name]


def read_dpr(path: str | Path) -> LookupTable:
    """A TeimOrbit damper property file's curve as a look-up table in damperlab's convention.

    Reads ``[HEADER]`` (or ``[MDI_HEADER]``: FILE_TYPE must be 'dpr'), ``[UNITS]`` (LENGTH, FORCE, TIME; default
    meter, newton, second) and ``[CURVE]`` (rows of velocity and force after a ``{ ... }`` line), converts to SI
    and flips to v > 0 in compression (the module docstring). A curve that is not monotone is refused.

    Parameters
    ----------
    path : str or pathlib.Path
        The .dpr file.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise DamperlabError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    blocks: dict[str, dict[str, str]] = {}
    rows: list[tuple[float, float]] = []
    block = ""
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.split("$", 1)[0].strip()
        if not line:
            continue
        m = _BLOCK.match(line)
        if m:
            block = m.group(1).upper()
            blocks.setdefault(block, {})
            continue
        if block == "CURVE":
            if line.startswith("{"):
                continue
            parts = line.replace(",", " ").split()
            try:
                if len(parts) != 2:
                    raise ValueError(line)
                rows.append((float(parts[0]), float(parts[1])))
            except ValueError:
                raise DamperlabError(f"{path}: line {n} of [CURVE] must hold two numbers (velocity force), "
                                     f"got {raw.strip()!r}") from None
            continue
        k = _KEY.match(line)
        if k and block:
            blocks[block][k.group(1).upper()] = k.group(2).strip().strip("'\"")
    header = blocks.get("HEADER", blocks.get("MDI_HEADER"))
    if header is None or header.get("FILE_TYPE", "").lower() != "dpr":
        got = "no [HEADER] block" if header is None else f"FILE_TYPE = '{header.get('FILE_TYPE', '')}'"
        raise DamperlabError(f"{path}: not a TeimOrbit damper property file ({got}; expected [HEADER] with "
                             "FILE_TYPE = 'dpr')")
    if len(rows) < 2:
        raise DamperlabError(f"{path}: its [CURVE] block holds {len(rows)} rows; a damper curve needs at least 2")
    units = blocks.get("UNITS", {})
    length = _unit(units, "LENGTH", LENGTH_UNITS, "meter", path)
    force = _unit(units, "FORCE", FORCE_UNITS, "newton", path)
    time = _unit(units, "TIME", TIME_UNITS, "second", path)
    data = np.array(rows, dtype=float)
    if not np.all(np.isfinite(data)):
        raise DamperlabError(f"{path}: its [CURVE] holds a number that is not finite")
    v_file, F_file = data[:, 0] * length / time, data[:, 1] * force
    check_monotone(v_file, F_file, str(path))
    return LookupTable(-v_file[::-1], F_file[::-1], label=f"file {path.name}")


__all__ = ["DPR_VERSION", "check_monotone", "dpr_text", "read_dpr", "steady_curve", "write_dpr"]
