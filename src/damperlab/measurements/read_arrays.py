"""The readers of array containers: MATLAB .mat, HDF5 and Parquet exports (Section 2.2.2, 3.1).

Parquet is read by row groups and HDF5 by slices, into arrays allocated once; .mat files are read whole.
Numeric 1-D variables or data sets become channels; attributes and scalars become metadata.
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..extras import require
from .raw import CHUNK_ROWS, DATETIME, NUMBER, TEXT, RawTable, coerce_value, too_many

# ---- MATLAB .mat --------------------------------------------------------------------------------

def read_mat(path: Path, max_rows: int) -> RawTable:
    import scipy.io

    try:
        info = scipy.io.whosmat(str(path))
    except NotImplementedError:          # v7.3 files are HDF5
        return read_hdf5(path, None, max_rows, fmt="mat")
    except Exception as exc:  # noqa: BLE001 - scipy raises several types for a file that is not a .mat
        raise DamperlabError(f"{path}: cannot be read as a MATLAB .mat file ({exc})") from None
    for name, shape, _cls in info:
        if shape and max(shape) > max_rows:
            raise too_many(path, max(shape), max_rows, f"samples in variable {name!r}")
    data = scipy.io.loadmat(str(path), squeeze_me=True, struct_as_record=False)
    cols: dict[str, np.ndarray] = {}
    meta: dict[str, Any] = {}
    labels: list[str] | None = None
    units: list[str] | None = None

    def add(name: str, value: Any) -> None:
        nonlocal labels, units
        if hasattr(value, "_fieldnames"):            # a struct
            for f in value._fieldnames:
                add(f"{name}.{f}" if name else f, getattr(value, f))
            return
        arr = np.asarray(value)
        if arr.dtype.kind in "US" or arr.dtype == object:
            items = [str(v).strip() for v in np.atleast_1d(arr).ravel()]
            if name.lower() in ("names", "channels", "labels", "header", "columns") and len(items) > 1:
                labels = items
            elif name.lower() in ("units", "unit") and len(items) > 1:
                units = items
            elif arr.size == 1:
                meta[name] = items[0]
            return
        if arr.dtype.kind not in "fiub":
            return
        if arr.ndim == 0:
            meta[name] = arr.item()
        elif arr.ndim == 1:
            cols[name] = arr.astype(float)
        elif arr.ndim == 2:
            if arr.shape[0] < arr.shape[1]:
                arr = arr.T
            for j in range(arr.shape[1]):
                cols[f"{name}[{j + 1}]"] = arr[:, j].astype(float)

    for name, value in data.items():
        if not name.startswith("__"):
            add(name, value)
    if labels:
        matrix = [c for c in cols if re.match(r".*\[\d+\]$", c)]
        if len(matrix) == len(labels):
            for c, lab, j in zip(matrix, labels, range(len(labels)), strict=True):
                unit = f" ({units[j]})" if units and j < len(units) and units[j] else ""
                cols[lab + unit] = cols.pop(c)
    return _table_from_arrays(path, "mat", cols, meta, "variable")


def _table_from_arrays(path: Path, fmt: str, cols: dict[str, np.ndarray], meta: dict[str, Any],
                       what: str) -> RawTable:
    if not cols:
        raise DamperlabError(f"{path}: holds no numeric 1-D {what} to read as channels")
    lengths = [a.size for a in cols.values()]
    n = max(set(lengths), key=lengths.count)
    used = {k: v for k, v in cols.items() if v.size == n}
    skipped = [k for k in cols if k not in used]
    if skipped:
        meta["skipped_" + what.replace(" ", "_") + "s"] = ", ".join(f"{k} ({cols[k].size} values)" for k in skipped)
    table = RawTable(path, fmt, list(used), {k: np.asarray(v, dtype=float) for k, v in used.items()},
                     {k: NUMBER for k in used}, meta, n, None, row_label="sample")
    return table


# ---- HDF5 ---------------------------------------------------------------------------------------

def read_hdf5(path: Path, group: str | None, max_rows: int, fmt: str = "hdf5") -> RawTable:
    h5py = require("h5py", "io", f"reading {path}")
    try:
        fh = h5py.File(path, "r")
    except OSError as exc:
        raise DamperlabError(f"{path}: cannot be read as an HDF5 file ({exc})") from None
    with fh:
        root = fh
        if group:
            if group not in fh:
                raise DamperlabError(f"{path}: no group {group!r}; top-level: {', '.join(fh.keys())}")
            root = fh[group]
        meta: dict[str, Any] = {k: _attr(v) for k, v in root.attrs.items()}
        found: list[tuple[str, Any]] = []
        root.visititems(lambda name, obj: found.append((name, obj)) if isinstance(obj, h5py.Dataset) else None)
        cols: dict[str, np.ndarray] = {}
        for name, ds in found:
            if ds.shape and max(ds.shape) > max_rows:
                raise too_many(path, max(ds.shape), max_rows, f"samples in dataset {name!r}")
            if fmt == "mat" and name.startswith("#refs#"):
                continue
            unit = next((_attr(ds.attrs[k]) for k in ("unit", "units", "Unit", "Units") if k in ds.attrs), None)
            tag = f" ({unit})" if unit else ""
            if ds.dtype.names:                       # a compound table
                arr = ds[()]
                for f in ds.dtype.names:
                    if arr[f].dtype.kind in "fiu":
                        cols[f + tag] = _into_float(arr[f])
                continue
            if ds.dtype.kind not in "fiu":
                if ds.shape == () or ds.size == 1:
                    meta[name] = _attr(ds[()])
                continue
            if ds.ndim == 0 or ds.size == 1:
                meta[name] = ds[()].item() if hasattr(ds[()], "item") else ds[()]
            elif ds.ndim == 1:
                out = np.empty(ds.shape[0])
                step = CHUNK_ROWS
                for a in range(0, ds.shape[0], step):            # chunked: no second copy of the data set
                    ds.read_direct(out, np.s_[a:a + step], np.s_[a:a + step])
                cols[name + tag] = out
            elif ds.ndim == 2:
                arr = np.asarray(ds[()], dtype=float)
                if arr.shape[0] < arr.shape[1]:
                    arr = arr.T
                for j in range(arr.shape[1]):
                    cols[f"{name}[{j + 1}]"] = np.ascontiguousarray(arr[:, j])
    return _table_from_arrays(path, fmt, cols, meta, "data set")


def _into_float(a: np.ndarray) -> np.ndarray:
    return np.asarray(a, dtype=float)


def _attr(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray):
        return v.item() if v.size == 1 else ", ".join(map(str, v.ravel().tolist()))
    if isinstance(v, np.generic):
        return v.item()
    return v


# ---- Parquet ------------------------------------------------------------------------------------

def read_parquet(path: Path, max_rows: int) -> RawTable:
    pa = require("pyarrow", "io", f"reading {path}")
    pq = require("pyarrow.parquet", "io", f"reading {path}")
    try:
        pf = pq.ParquetFile(path)
    except (pa.ArrowInvalid, OSError) as exc:
        raise DamperlabError(f"{path}: cannot be read as a Parquet file ({exc})") from None
    n = pf.metadata.num_rows
    if n > max_rows:
        raise too_many(path, n, max_rows, "rows")
    schema = pf.schema_arrow
    meta: dict[str, Any] = {}
    for k, v in (schema.metadata or {}).items():
        key = k.decode("utf-8", "replace")
        if key not in ("pandas", "ARROW:schema"):
            meta[key] = coerce_value(v.decode("utf-8", "replace"))
    names = list(schema.names)
    table = RawTable(path, "parquet", names, {}, {}, meta, n, None, row_label="row")
    for f in schema:
        if pa.types.is_timestamp(f.type) or pa.types.is_date(f.type):
            table.kinds[f.name] = DATETIME
        elif pa.types.is_integer(f.type) or pa.types.is_floating(f.type) or pa.types.is_boolean(f.type):
            table.kinds[f.name] = NUMBER
        elif pa.types.is_duration(f.type):
            table.kinds[f.name] = NUMBER
        else:
            table.kinds[f.name] = TEXT
    keep = [c for c in names if table.kinds[c] != TEXT]
    arrays = {c: np.empty(n) for c in keep}
    t0: dict[str, int] = {}
    k = 0
    for batch in pf.iter_batches(batch_size=CHUNK_ROWS, columns=keep):
        rows = batch.num_rows
        for c in keep:
            col = batch.column(c)
            if table.kinds[c] == DATETIME:
                ns = col.cast(pa.timestamp("ns")).to_numpy(zero_copy_only=False).astype("datetime64[ns]").astype(
                    np.int64)
                t0.setdefault(c, int(ns[0]))
                arrays[c][k:k + rows] = (ns - t0[c]).astype(float) * 1e-9
            elif pa.types.is_duration(col.type):
                arrays[c][k:k + rows] = col.cast(pa.duration("ns")).to_numpy(zero_copy_only=False).astype(
                    np.int64) * 1e-9
            else:
                arrays[c][k:k + rows] = col.to_numpy(zero_copy_only=False).astype(float)
        k += rows
    import pandas as pd
    table.data = arrays
    table.start_stamp = {c: str(pd.Timestamp(v)) for c, v in t0.items()}
    for c in names:
        if table.kinds[c] == TEXT:
            table.text_examples[c] = (0, "(text)")
    return table
