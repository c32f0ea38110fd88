"""Every table a command writes reads with ``pandas.read_csv(path)`` and no options (issues 9 §5 and 12).

The plain tables carry their metadata in the JSON sidecar ``<file>.json`` and are known as damperlab's by it (a
second run replaces them without --force). Measurement records (synthesize, synth-campaign, rig export) still
carry ``# key: value`` lines, the measurement format's own header: they are listed in LEGACY, read with
``comment="#"``, and damperlab reads both forms.
"""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from _badinput import cli

LEGACY = {"synthesize"}


@pytest.fixture(scope="module")
def run_csv(tmp_path_factory):
    d = tmp_path_factory.mktemp("pandas")
    code, _, err = cli("synthesize", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "4", "--out", d / "r.csv")
    assert code == 0, err
    return d / "r.csv"


def _numeric(df: pd.DataFrame, skip: tuple[str, ...] = ()) -> None:
    assert len(df) > 0 and len(df.columns) >= 2
    for c in df.columns:
        if c not in skip:
            assert pd.api.types.is_numeric_dtype(df[c]), (c, df[c].dtype)
            assert np.isfinite(df[c].to_numpy(dtype=float)).all() or c == "freq_hz", c


def test_every_table_reads_with_plain_read_csv(run_csv, tmp_path):
    outs = {
        "simulate": (["simulate", "--damper", "tfx-baseline", "--sine", "2", "--out", tmp_path / "sim.csv"], ()),
        "process": (["process", run_csv, "--out", tmp_path / "proc.csv"], ()),
        "process --cycles-out": (["process", run_csv, "--out", tmp_path / "proc2.csv", "--cycles-out",
                                  tmp_path / "cyc.csv"], ("input", "temperature_C", "averaged")),
        "characterise": (["characterise", run_csv, "--out", tmp_path / "char.csv"], None),
        "pvp --out": (["pvp", run_csv, "--out", tmp_path / "pvp.csv"], ("direction",)),
        "pvp --lut": (["pvp", run_csv, "--out", tmp_path / "pvp2.csv", "--lut", tmp_path / "lut.csv"], ()),
    }
    files = {"simulate": "sim.csv", "process": "proc.csv", "process --cycles-out": "cyc.csv",
             "characterise": "char.csv", "pvp --out": "pvp.csv", "pvp --lut": "lut.csv"}
    for name, (argv, skip) in outs.items():
        code, _, err = cli(*argv)
        assert code == 0, (name, err)
        path = tmp_path / files[name]
        assert not path.read_text().startswith("#"), name
        df = pd.read_csv(path)                       # no comment=, no skiprows=
        if skip is not None:
            _numeric(df, skip)
        # known as damperlab's own: the same command again replaces it without --force, and says so
        code, _, err = cli(*argv)
        assert code == 0 and f"replacing {path}" in err, (name, err)
    # the processed record's metadata live in its sidecar, which the reader merges
    side = json.loads((tmp_path / "proc.csv.json").read_text())
    assert side["written_by"].startswith("written by damperlab") and side["input"] == str(run_csv)
    from damperlab.analysis.characteristics import LookupTable
    from damperlab.rig.measurement import Measurement
    m = Measurement.from_csv(tmp_path / "proc.csv")
    assert m.metadata["input"] == str(run_csv) and m.synthetic
    assert LookupTable.from_csv(tmp_path / "lut.csv").v.size >= 2


def test_legacy_measurement_records_still_have_comment_lines(run_csv):
    """Not yet plain (see the module docstring): pandas needs comment='#' for a measurement record."""
    assert run_csv.read_text().startswith("# written by damperlab")
    df = pd.read_csv(run_csv, comment="#")
    assert list(df.columns) == ["t_s", "x_m", "F_N"]
