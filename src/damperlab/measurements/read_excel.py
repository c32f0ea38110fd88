"""The reader of Excel exports (.xlsx, .xlsm, .xls): the sheet is read whole (an Excel sheet holds at most
1,048,576 rows, far fewer than the reader's limit); the header may stand on any row, rows of ``key: value``
above it become metadata (Section 2.2.2, 3.1).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..extras import require
from .raw import DATETIME, NUMBER, TEXT, RawTable, coerce_value, too_many

# ---- Excel --------------------------------------------------------------------------------------

def read_excel(path: Path, sheet: str | int | None, max_rows: int) -> RawTable:
    import pandas as pd

    openpyxl = require("openpyxl", "io", f"reading {path}")
    wb = openpyxl.load_workbook(path, read_only=True, data_only=True)
    try:
        names = wb.sheetnames
        if sheet is None:
            ws_name = names[0]
        elif isinstance(sheet, int) or str(sheet).isdigit():
            idx = int(sheet)
            if not 0 <= idx < len(names):
                raise DamperlabError(f"{path}: sheet {idx} does not exist; the workbook has {len(names)} sheet(s): "
                                     f"{', '.join(names)}")
            ws_name = names[idx]
        else:
            if sheet not in names:
                raise DamperlabError(f"{path}: no sheet {sheet!r}; the workbook has: {', '.join(names)}")
            ws_name = str(sheet)
        rows_total = wb[ws_name].max_row or 0
    finally:
        wb.close()
    if rows_total > max_rows:
        raise too_many(path, rows_total, max_rows, "rows")
    df = pd.read_excel(path, sheet_name=ws_name, header=None, engine="openpyxl")
    cells = df.to_numpy(dtype=object)
    def is_num(v: Any) -> bool:
        return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) or \
            isinstance(v, (pd.Timestamp, np.datetime64))
    meta: dict[str, Any] = {"sheet": ws_name}
    h = None
    for i in range(len(cells)):
        row = [v for v in cells[i] if not (isinstance(v, float) and math.isnan(v))]
        if len(row) >= 2 and any(isinstance(v, str) for v in row):
            nxt = cells[i + 1:i + 6]
            if len(nxt) and all(sum(is_num(v) for v in r) >= 0.5 * len(row) for r in nxt):
                h = i
                break
        if 1 <= len(row) <= 2 and isinstance(row[0], str):
            key, _, val = row[0].partition(":")
            if val.strip():
                meta[key.strip().lstrip("#").strip()] = coerce_value(val)
            elif len(row) == 2:
                meta[key.strip().lstrip("#").strip()] = row[1] if not isinstance(row[1], str) else coerce_value(row[1])
    if h is None:
        raise DamperlabError(f"{path}, sheet {ws_name!r}: no header row above rows of numbers")
    header = [str(v).strip() if not (isinstance(v, float) and math.isnan(v)) else "" for v in cells[h]]
    keep = [k for k, c in enumerate(header) if c]
    body = df.iloc[h + 1:, keep]
    # rows that are empty throughout at the end are not data
    while len(body) and body.iloc[-1].isna().all():
        body = body.iloc[:-1]
    names = [header[k] for k in keep]
    table = RawTable(path, "excel", names, {}, {}, meta, len(body), None, row_label=f"sheet {ws_name!r}, row")
    _fill_from_frame(table, body, names, row_offset=h + 2)
    return table


def _fill_from_frame(table: RawTable, frame, names: list[str], row_offset: int = 1) -> None:
    """Fill *table* from a DataFrame (Excel, .mat tables); row_offset: sheet row of the first data row."""
    import pandas as pd

    for j, name in enumerate(names):
        col = frame.iloc[:, j]
        if col.dtype.kind in "fiu":
            table.kinds[name] = NUMBER
            table.data[name] = np.array(col.to_numpy(dtype=float), dtype=float, copy=True)   # ours, writeable
            continue
        nonnull = col.dropna()
        if len(nonnull) and all(isinstance(v, (pd.Timestamp, np.datetime64)) or hasattr(v, "isoformat")
                                for v in nonnull.iloc[:20]):
            ns = pd.to_datetime(col, errors="coerce").to_numpy(dtype="datetime64[ns]").astype(np.int64)
            table.kinds[name] = DATETIME
            table.start_stamp[name] = str(pd.Timestamp(int(ns[0])))
            table.data[name] = (ns - ns[0]).astype(float) * 1e-9
            continue
        vals = pd.to_numeric(col, errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(np.isnan(vals) & col.notna().to_numpy())
        if len(nonnull) and bad.size > len(nonnull) // 2:
            table.kinds[name] = TEXT
            table.text_examples[name] = (int(bad[0]), str(col.iloc[int(bad[0])]))
            continue
        if bad.size:
            table.text_examples[name] = (int(bad[0]), str(col.iloc[int(bad[0])]))
        table.kinds[name] = NUMBER
        table.data[name] = vals
    table.row_offset = row_offset              # messages count sheet rows: data row k is row_offset + k
