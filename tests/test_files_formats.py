"""Bad measurement files in every format the reader takes (issue 17 §5; formats of issue 12 §1).

The files are generated here from one valid sine record: Excel (.xlsx), MATLAB (.mat), HDF5 (.h5), Parquet,
gzip CSV, semicolon-separated text with a decimal comma, and tab-separated text. Each is broken in one way (time
that goes back, a force that is all NaN, no force column, text in the force column, the file cut at a third of
its bytes) and must be refused by ``process`` with one line naming the file and the rule, exit 2, no traceback,
no output written and the input unchanged.
"""
from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from _badinput import assert_refused, cli, sha

FORMATS = ("xlsx", "mat", "h5", "parquet", "csv.gz", "semicolon.csv", "tab.txt")
#: each case and words of which the refusal must hold one (the readers word their rules per format)
CASES = {"time_goes_back": ("strictly increase",),
         "force_all_nan": ("holds no numbers",),
         "no_force_column": ("missing column for force",),
         "text_in_force": ("is not a number", "holds text", "missing column for force"),
         "truncated": ("cannot be read", "fields, but the header has")}


def _frame(case: str) -> pd.DataFrame:
    t = np.arange(0.0, 4.0, 1 / 500)
    rng = np.random.default_rng(7)          # sensor noise: the automatic cut-off needs some (Winter's method)
    d = pd.DataFrame({"t_s": t, "x_m": 0.039 - 0.02 * np.cos(2 * np.pi * t) + rng.normal(0, 2e-5, t.size),
                      "F_N": -3000 * 0.04 * np.pi * np.sin(2 * np.pi * t) + rng.normal(0, 5.0, t.size)})
    if case == "time_goes_back":
        d.loc[100, "t_s"] = d.loc[50, "t_s"]
    elif case == "force_all_nan":
        d["F_N"] = np.nan
    elif case == "no_force_column":
        d = d.drop(columns="F_N")
    elif case == "text_in_force":
        d["F_N"] = [f"{v:.3f}" for v in d["F_N"]]
        d.loc[10, "F_N"] = "abc"
    return d


def _write(fmt: str, d: pd.DataFrame, path: Path) -> None:
    texts = [c for c in d.columns if d[c].dtype == object]
    if fmt == "xlsx":
        d.to_excel(path, index=False)
    elif fmt == "parquet":
        d.to_parquet(path)
    elif fmt == "mat":
        import scipy.io
        scipy.io.savemat(path, {c: (d[c].astype(str).to_numpy() if c in texts else d[c].to_numpy()) for c in d})
    elif fmt == "h5":
        import h5py
        with h5py.File(path, "w") as h:
            for c in d.columns:
                h[c] = d[c].astype(str).to_numpy().astype("S") if c in texts else d[c].to_numpy()
    elif fmt == "csv.gz":
        with gzip.open(path, "wt") as fh:
            d.to_csv(fh, index=False)
    elif fmt == "semicolon.csv":
        d.to_csv(path, sep=";", decimal=",", index=False)
    else:
        d.to_csv(path, sep="\t", index=False)


@pytest.mark.parametrize("fmt", FORMATS)
def test_good_file_of_each_format_is_read(fmt, tmp_path):
    """The baseline the cases break: the valid record in each format goes through process."""
    f = tmp_path / f"good.{fmt}"
    _write(fmt, _frame("good"), f)
    code, _, err = cli("process", f, "--out", tmp_path / "out.csv", "--no-average")     # every row, filtered
    assert code == 0, err
    assert len(pd.read_csv(tmp_path / "out.csv")) == 2000


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("fmt", FORMATS)
def test_bad_file_of_each_format_is_refused(fmt, case, tmp_path):
    f = tmp_path / f"{case}.{fmt}"
    if case == "truncated":
        _write(fmt, _frame("good"), f)
        data = f.read_bytes()
        cut = len(data) // 3
        if fmt.endswith((".csv", ".txt")):        # cut inside a row's first field: a row of too few fields (a cut
            cut = data.rindex(b"\n", 0, cut) + 3  # in its last number would leave a shorter number, not detectable)
        f.write_bytes(data[:cut])
    else:
        _write(fmt, _frame(case), f)
    h = sha(f)
    out = tmp_path / "out.csv"
    code, stdout, err = cli("process", f, "--out", out)
    assert_refused(code, err, str(f))
    assert any(w in err for w in CASES[case]), err
    assert stdout == "" and not out.exists()
    assert sha(f) == h
