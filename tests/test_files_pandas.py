"""Every table a command writes reads with ``pandas.read_csv(path)`` and no options (issues 9 §5 and 12).

The plain tables carry their metadata in the JSON sidecar ``<file>.json`` and are known as damperlab's by it (a
second run replaces them without --force). Measurement records (synthesize, synth-campaign, rig export) are plain
too; the ``# key: value`` lines that earlier versions wrote above the header are still read (users have such
files).
"""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from _badinput import cli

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
        "synthesize": (["synthesize", "--damper", "tfx-baseline", "--sine", "1", "--cycles", "3", "--out",
                        tmp_path / "syn.csv"], ()),
        "simulate --thermal-out": (["simulate", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "3", "--thermal",
                                    "--thermal-out", tmp_path / "therm.csv"], ()),
        "simulate, several dampers": (["simulate", "--damper", "tfx-baseline", "--damper", "tfx-modified", "--set",
                                       "n_c=0,20", "--sine", "2", "--out", tmp_path / "simcmp.csv"], ("damper",)),
        "pvp, a sweep": (["pvp", "--damper", "tfx-baseline", "--set", "n_c=0,20", "--freqs", "0.5,1", "--out",
                          tmp_path / "pvpcmp.csv"], ("damper", "direction")),
        "simulate": (["simulate", "--damper", "tfx-baseline", "--sine", "2", "--out", tmp_path / "sim.csv"], ()),
        "process": (["process", run_csv, "--out", tmp_path / "proc.csv"], ()),
        "process --cycles-out": (["process", run_csv, "--out", tmp_path / "proc2.csv", "--cycles-out",
                                  tmp_path / "cyc.csv"], ("input", "temperature_C", "averaged")),
        "characterise": (["characterise", run_csv, "--out", tmp_path / "char.csv"], None),
        "pvp --out": (["pvp", run_csv, "--out", tmp_path / "pvp.csv"], ("direction",)),
        "pvp --lut": (["pvp", run_csv, "--out", tmp_path / "pvp2.csv", "--lut", tmp_path / "lut.csv"], ()),
    }
    files = {"synthesize": "syn.csv", "simulate --thermal-out": "therm.csv", "simulate, several dampers": "simcmp.csv",
             "pvp, a sweep": "pvpcmp.csv", "simulate": "sim.csv", "process": "proc.csv", "process --cycles-out": "cyc.csv",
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
    from damperlab.measurements.measurement import Measurement
    m = Measurement.from_csv(tmp_path / "proc.csv")
    assert m.metadata["input"] == str(run_csv) and m.synthetic
    assert LookupTable.from_csv(tmp_path / "lut.csv").v.size >= 2


def test_measurement_records_are_plain_and_old_ones_still_read(run_csv, tmp_path):
    """synthesize (and every Measurement.to_csv: synth-campaign, rig export) writes a plain table and a sidecar;
    a record in the old form, with '# key: value' lines above the header, reads to the same measurement."""
    df = pd.read_csv(run_csv)
    assert list(df.columns) == ["t_s", "x_m", "F_N"]
    _numeric(df)
    side = json.loads(run_csv.with_name(run_csv.name + ".json").read_text())
    assert side["synthetic"] is True and side["damper"] == "tfx-baseline" and side["freq_hz"] == 2
    from damperlab.measurements.measurement import Measurement
    from damperlab.measurements.tables import write_table
    new = Measurement.from_csv(run_csv)
    old_path = write_table(tmp_path / "old.csv", {"t_s": new.t, "x_m": new.x, "F_N": new.F}, new.metadata,
                           plain=False)
    assert old_path.read_text().startswith("# written by damperlab") and not (tmp_path / "old.csv.json").exists()
    old = Measurement.from_csv(old_path)
    assert np.array_equal(old.F, new.F) and old.metadata["freq_hz"] == new.metadata["freq_hz"] and old.synthetic
    # both are damperlab's own: a command replaces them without --force
    from damperlab.outputs import is_own_file
    assert is_own_file(run_csv) and is_own_file(old_path)


def test_campaign_and_rig_export_records_read_with_plain_read_csv(tmp_path):
    code, _, err = cli("synth-campaign", "--damper", "tfx-baseline", "--quick", "--out", tmp_path / "camp")
    assert code == 0, err
    runs = sorted((tmp_path / "camp").glob("*.csv"))
    assert runs
    for f in runs:
        assert list(pd.read_csv(f).columns) == ["t_s", "x_m", "F_N"], f
        assert json.loads(f.with_name(f.name + ".json").read_text())["written_by"].startswith("written by damperlab")
