"""What every result object of damperlab offers (issue 9, item 1), written once.

A result class (a frozen dataclass) mixes in :class:`Result` and says what its table is
(:meth:`Result.table`: the columns of the CSV the CLI writes for it, by their CSV names, in order) and, if its
JSON summary is not :meth:`summary`, what :meth:`to_dict` returns. It then has

- ``to_frame()``: a :class:`pandas.DataFrame` of exactly those columns, units in ``DataFrame.attrs["units"]``;
- ``to_dict()``: JSON-ready, the keys the CLI's ``--json`` prints (the CLI calls the same method);
- ``res["F_N"]`` and ``res.F_N``: a column by its CSV name (the class's own attributes keep working);
- ``report()``: a text summary in the manner of lmfit's ``fit_report``;
- ``plot(ax=None)``: defined by each class, returns a Figure (damperlab.plotting) and writes nothing.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

#: unit suffixes of damperlab's column and key names (SI inside) and how a report writes them
SUFFIX_UNITS = {"s": "s", "m": "m", "mm": "mm", "mps": "m/s", "mps2": "m/s^2", "N": "N", "kN": "kN", "Pa": "Pa",
                "m3ps": "m^3/s", "m3": "m^3", "m2": "m^2", "kg": "kg", "1": "1", "C": "degC", "K": "K", "hz": "Hz",
                "Hz": "Hz", "J": "J", "W": "W", "Nspm": "N s/m", "Npm": "N/m", "frac": "1", "pct": "%", "rel": "1",
                "kmh": "km/h", "mps2Hz": "(m/s^2)^2/Hz"}


def unit_of(name: str) -> str:
    """The unit a column or key name carries in its suffix (``F_N`` -> N, ``v_peak_mps`` -> m/s), or ''."""
    stem, _, suffix = name.rpartition("_")
    return SUFFIX_UNITS.get(suffix, "") if stem else ""


def _json_ready(value: Any) -> Any:
    """numpy scalars and arrays as Python numbers and lists (what json.dumps takes)."""
    if isinstance(value, dict):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return [_json_ready(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    return value


class Result:
    """Mixin of the result objects: tables, JSON, column access and a text report (see the module)."""

    #: the line that heads :meth:`report`
    report_title: str = "damperlab result"

    def table(self) -> dict[str, Any]:
        """The columns of the CSV the CLI writes for this result, by CSV name, in order (each class says)."""
        raise NotImplementedError

    def summary(self) -> dict[str, Any]:
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: the keys the CLI's ``--json`` prints for this result."""
        return _json_ready(self.summary())

    def to_frame(self) -> Any:
        """A pandas DataFrame with the CSV's columns; ``.attrs["units"]`` maps each column to its unit."""
        import pandas as pd
        cols = self.table()
        frame = pd.DataFrame({k: np.asarray(v) for k, v in cols.items()}, columns=list(cols))
        frame.attrs["units"] = {k: unit_of(k) for k in cols}
        return frame

    def __getitem__(self, name: str) -> np.ndarray:
        cols = self.table()
        if name not in cols:
            raise KeyError(f"{type(self).__name__} has no column {name!r}; its columns: {', '.join(cols)}")
        return np.asarray(cols[name])

    def __getattr__(self, name: str) -> Any:
        # only reached when normal lookup fails: the dataclass fields and methods win; private names never
        # look into the table (copy, pickle and dataclasses probe those before the fields exist)
        if name.startswith("_") or not self.__dict__:
            raise AttributeError(name)
        try:
            cols = self.table()
        except (AttributeError, NotImplementedError):
            raise AttributeError(name) from None
        if name in cols:
            return np.asarray(cols[name])
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def report(self) -> str:
        """A text summary: each scalar of :meth:`to_dict` with its unit, nested groups indented, then warnings."""
        d = self.to_dict()
        lines = [f"[[{self.report_title}]]"]
        warnings = d.pop("warnings", None)
        _report_lines(d, lines, "    ")
        cols = self.table()
        n = len(next(iter(cols.values()))) if cols else 0
        lines.append(f"[[table]] {n} rows: " + ", ".join(f"{k} [{unit_of(k)}]" if unit_of(k) else k for k in cols))
        lines.append("[[warnings]]")
        lines += [f"    {w}" for w in warnings or []] or ["    none"]
        return "\n".join(lines)


def _fmt(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, float):
        return f"{value:.6g}" if math.isfinite(value) else str(value)
    return str(value)


def _report_lines(d: dict[str, Any], lines: list[str], indent: str) -> None:
    width = max((len(str(k)) for k in d), default=0)
    for k, v in d.items():
        if isinstance(v, dict):
            lines.append(f"{indent}{k}:")
            _report_lines(v, lines, indent + "    ")
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            lines.append(f"{indent}{k}: {len(v)} entries")
        else:
            unit = unit_of(str(k))
            shown = _fmt(v) if not isinstance(v, list) else "[" + ", ".join(_fmt(x) for x in v[:8]) + \
                (", ..." if len(v) > 8 else "") + "]"
            lines.append(f"{indent}{str(k) + ':':<{width + 1}} {shown}" + (f" {unit}" if unit and v is not None else ""))
