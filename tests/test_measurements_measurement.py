"""Measurement files: units, metadata, and one clear error (file, line, rule) for every malformed file."""
from __future__ import annotations

import json

import numpy as np
import pytest

from damperlab.cli import main
from damperlab.errors import DamperlabError
from damperlab.measurements import Measurement

N = 200                      # rows: more than the minimum, small enough to write quickly
HEADER = "t_s,x_m,F_N"


def rows(n=N, dt=1e-3):
    """Valid data rows: a 5 Hz sine on x and F; row k (1-based) is file line k + 1 below a one-line header."""
    t = np.arange(n) * dt
    return [f"{ti:.6f},{0.039 * (1 - np.cos(31.4159 * ti)):.6f},{-500 * np.sin(31.4159 * ti):.3f}" for ti in t]


def write(tmp_path, lines, name="run.csv"):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n")
    return p


def test_units_in_headers_and_metadata(tmp_path):
    t = np.arange(N) * 1e-3
    lines = ["# damper: tfx-baseline", "# n_c: 20", "# excitation: sine 5 Hz, 39 mm", "# temperature: 24 degC",
             "time [ms],position [mm],force (kN),temperature [degC]"]
    lines += [f"{1e3 * ti:.3f},{39 * (1 - np.cos(31.4159 * ti)):.5f},{-0.5 * np.sin(31.4159 * ti):.6f},24"
              for ti in t]
    p = write(tmp_path, lines)
    (tmp_path / "run.csv.json").write_text(json.dumps({"date": "2014-05-29", "n_c": 20}))
    m = Measurement.from_csv(p)
    assert m.sample_rate == pytest.approx(1000.0, rel=1e-6)     # times written to 1 us in ms: ~1e-9 exact
    assert m.x.max() == pytest.approx(0.078, rel=1e-3)          # mm -> m
    assert np.abs(m.F).max() == pytest.approx(500.0, rel=1e-3)  # kN -> N
    assert m.metadata["damper"] == "tfx-baseline" and m.metadata["n_c"] == 20
    assert m.metadata["date"] == "2014-05-29"                   # from the sidecar
    assert m.excitation_frequency() == pytest.approx(5.0)
    # the temperature column is carried as a channel (issue 12), in degC
    np.testing.assert_array_equal(m.temperature, np.full(N, 24.0))
    assert "temperature=temperature [degC]" in m.metadata["columns"]
    back = Measurement.from_csv(m.to_csv(tmp_path / "si.csv"))
    np.testing.assert_allclose(back.F, m.F, rtol=1e-8)          # to_csv writes 9 significant digits


def test_uneven_sampling_resampled_only_on_request(tmp_path):
    lines = [HEADER] + rows()
    t = [float(r.split(",")[0]) for r in lines[1:]]
    t[100] += 0.0004                                            # one step 40 % long, the next 40 % short
    lines[101] = f"{t[100]:.6f}," + lines[101].split(",", 1)[1]
    p = write(tmp_path, lines)
    with pytest.raises(DamperlabError, match=r"line 102 \(data row 101\): time step 0.0014 s differs from the median step.*--resample"):
        Measurement.from_csv(p)
    m = Measurement.from_csv(p, resample=True)
    assert "resampled" in m.metadata and "2 steps off" in m.metadata["resampled"]
    assert m.t.size == N


CASES = {
    # name: (how to spoil the valid file, what the message must say)
    "missing column": (lambda L: ["t_s,x_m"] + [r.rsplit(",", 1)[0] for r in L[1:]],
                       r"missing column for force \(F_N or 'force \[unit\]'\)"),
    "no unit": (lambda L: ["t_s,position,F_N"] + L[1:], r"column 'position' declares no unit"),
    "wrong unit": (lambda L: ["t_s,position [N],F_N"] + L[1:], r"a force; the position column needs a length unit"),
    "non-numeric": (lambda L: L[:50] + [L[50].split(",", 1)[0] + ",1.2.3," + L[50].rsplit(",", 1)[1]] + L[51:],
                    r"line 51 \(data row 50\): column 'x_m' value '1.2.3' is not a number"),
    "text value": (lambda L: L[:50] + [L[50].rsplit(",", 1)[0] + ",abc"] + L[51:],
                   r"line 51 \(data row 50\): column 'F_N' value 'abc' is not a number"),
    "NaN": (lambda L: L[:80] + [L[80].rsplit(",", 1)[0] + ",nan"] + L[81:],
            r"line 81 \(data row 80\): column 'F_N' value 'nan' is not a finite number"),
    "empty field": (lambda L: L[:80] + [L[80].split(",", 1)[0] + ",,1.0"] + L[81:],
                    r"line 81 \(data row 80\): column 'x_m' value '' is not a number"),
    "short row": (lambda L: L[:30] + ["0.029,0.001"] + L[31:], r"line 31 \(data row 30\): 2 fields, but the header has 3"),
    "time repeats": (lambda L: L[:120] + [L[119]] + L[121:],
                     r"line 121 \(data row 120\): time 0.118 s is not after the previous 0.118 s; time must strictly"),
    "time goes back": (lambda L: L[:10] + [L[10], L[9]] + L[12:],
                       r"line 12 \(data row 11\): time 0.008 s is not after the previous 0.009 s"),
    "uneven": (lambda L: L[:60] + L[61:], r"line 61 \(data row 60\): time step 0.002 s differs from the median"),
    "no data": (lambda L: L[:1], r"the header \(line 1\) is followed by no data rows"),
    "no header": (lambda L: ["# only a comment"], r"no header row"),
    "too short": (lambda L: L[:5], r"4 data rows; a measurement needs at least 8"),
}


VARIANTS = {
    # name: how a valid file may differ and still be read as the plain one
    "byte-order mark": lambda L: ["\ufeff" + L[0]] + L[1:],
    "semicolons": lambda L: [r.replace(",", ";") for r in L],
    "tabs": lambda L: [r.replace(",", "\t") for r in L],
    "spaces after commas": lambda L: [r.replace(",", ", ") for r in L],
    "quoted header": lambda L: ['"t_s","x_m","F_N"'] + L[1:],
    "force in kN": lambda L: ["t_s,x_m,F_kN"] + [f"{a},{b},{float(c) / 1e3:.6f}" for a, b, c in (r.split(",") for r in L[1:])],
    "columns reordered": lambda L: ["F_N,t_s,x_m"] + [f"{c},{a},{b}" for a, b, c in (r.split(",") for r in L[1:])],
    "metadata and a blank line first": lambda L: ["# damper: tfx-baseline", ""] + L,
    "decimal comma with semicolons": lambda L: [r.replace(",", ";").replace(".", ",") for r in L],
    "preamble above the header": lambda L: ["Test rig export", "Operator: A. Smith", ""] + L,
}


@pytest.mark.parametrize("variant", sorted(VARIANTS))
@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_file_variants_read_as_the_plain_file(variant, newline, tmp_path):
    lines = [HEADER] + rows()
    plain = Measurement.from_csv(write(tmp_path, lines, "plain.csv"))
    p = tmp_path / "variant.csv"
    p.write_bytes((newline.join(VARIANTS[variant](lines)) + newline).encode("utf-8"))
    m = Measurement.from_csv(p)
    np.testing.assert_array_equal(m.t, plain.t)
    np.testing.assert_array_equal(m.x, plain.x)
    # kN: the file holds 1e-3 N steps as 1e-6 kN steps, and * 1000 is exact only to rounding (1e-12 N)
    np.testing.assert_allclose(m.F, plain.F, rtol=0, atol=1e-9)
    assert "ignored_columns" not in m.metadata


def test_unnamed_column_is_reported_by_position(tmp_path):
    m = Measurement.from_csv(write(tmp_path, [HEADER + ","] + [r + "," for r in rows()]))
    assert m.metadata["ignored_columns"] == "(unnamed column 4)"


@pytest.mark.parametrize("case", sorted(CASES))
def test_malformed_file_api_and_cli(case, tmp_path, capsys):
    spoil, message = CASES[case]
    p = write(tmp_path, spoil([HEADER] + rows()))
    with pytest.raises(DamperlabError, match=message) as err:
        Measurement.from_csv(p)
    assert str(err.value).startswith(str(p))                    # the file is named first
    code = main(["process", str(p), "--out", str(tmp_path / "out.csv")])
    out = capsys.readouterr()
    assert code == 2
    assert out.err.startswith(f"damperlab process: error: {p}")
    assert "Traceback" not in out.err and out.err.count("\n") == 1 and out.out == ""
    assert not (tmp_path / "out.csv").exists()                  # nothing written from a bad file


def test_missing_file_and_bad_sidecar(tmp_path, capsys):
    assert main(["process", str(tmp_path / "nope.csv"), "--out", str(tmp_path / "o.csv")]) == 2
    assert "nope.csv: no such file" in capsys.readouterr().err
    p = write(tmp_path, ["# n_c: 10", HEADER] + rows())
    # the record's sidecar by its name, run.csv.json (issue 27: a user's own run.json is left alone)
    (tmp_path / "run.csv.json").write_text('{"n_c": 20}')
    with pytest.raises(DamperlabError, match=r"metadata 'n_c' is 10 in the file header but 20 in run.csv.json"):
        Measurement.from_csv(p)
    (tmp_path / "run.csv.json").write_text('{"n_c": 10.0, "freq_hz": 5}')      # 10 and 10.0 agree
    assert Measurement.from_csv(p).metadata["n_c"] == 10.0
    (tmp_path / "run.csv.json").write_text("{not json")
    with pytest.raises(DamperlabError, match="not valid JSON"):
        Measurement.from_csv(p)


def test_in_memory_measurement_checks():
    t = np.arange(20) * 1e-3
    with pytest.raises(DamperlabError, match="equal lengths"):
        Measurement(t, t[:-1], t)
    with pytest.raises(DamperlabError, match="NaN or inf"):
        Measurement(t, np.where(t > 0.01, np.nan, t), t)
    with pytest.raises(DamperlabError, match="sample 6: time"):
        Measurement(np.r_[t[:5], t[4], t[6:]], t, t)
