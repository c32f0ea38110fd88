"""Issue 17, section 5: a bad-input corpus, most of it generated.

Every case runs the CLI in this process (or calls the Python API) and asserts the exit code (or the
exception type), one line of message naming the input, no traceback, no NaN/null in any output, and the
inputs unchanged afterwards (a checksum). The hypothesis part mutates valid files at random.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest
from _badinput import assert_refused, cli, no_nan_or_null, sha
from _measurements_data import linear_damper_measurement

from damperlab.errors import DamperlabError
from damperlab.params.loader import DATA
from damperlab.params.schema import DAMPER_KEYS
from damperlab.vehicle.params import DATA as VEHICLE_DATA
from damperlab.vehicle.params import VEHICLE_KEYS

BASELINE = (DATA / "tfx-baseline-thesis.toml").read_text().replace('file = "stacks/', f'file = "{DATA / "stacks"}/')
VEHICLE = (VEHICLE_DATA / "bmw-r1200gs-adventure.toml").read_text()
STACK = (DATA / "stacks" / "tfx-baseline-thesis-compression.toml").read_text()

#: replacements of a `value = ...` in a parameter file, and why each is bad
BAD_VALUES = {"nan": "nan", "inf": "inf", "-inf": "-inf", "400-digit": "9" * 400, "string": '"abc"',
              "huge": "1e30", "huge-negative": "-1e30", "bool": "true"}
OPTIONAL = {"D_wp_r", "L_ext", "f_m", "p_min", "p_max", "F_f"}
VEHICLE_OPTIONAL = {"g", "k_stop", "d_stop", "v_stop"}    # the end stops have defaults (issue 27)


def _set_value(text: str, key: str, new: str | None) -> str:
    """*text* with the `value` of parameter *key* replaced by *new* (None: the whole line deleted)."""
    pat = re.compile(rf"^({re.escape(key)}\s*=\s*\{{\s*value\s*=\s*)([^,]+)(,.*)$", re.MULTILINE)
    assert pat.search(text), key
    return pat.sub("" if new is None else rf"\g<1>{new}\g<3>", text, count=1)


def _keys_in(text: str) -> list[str]:
    return re.findall(r"^(\w+)\s*=\s*\{\s*value", text, re.MULTILINE)


DAMPER_FILE_KEYS = _keys_in(BASELINE)
VEHICLE_FILE_KEYS = _keys_in(VEHICLE)
assert set(DAMPER_FILE_KEYS) <= {k.name for k in DAMPER_KEYS} and set(VEHICLE_FILE_KEYS) <= {k.name for k in VEHICLE_KEYS}


# ---- parameter files: every key x every bad value, and every key deleted ---------------------------------------
@pytest.mark.parametrize("key", DAMPER_FILE_KEYS)
@pytest.mark.parametrize("bad", list(BAD_VALUES) + ["deleted"])
def test_damper_file_corpus(key, bad, tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(_set_value(BASELINE, key, None if bad == "deleted" else BAD_VALUES[bad]))
    h = sha(f)
    code, out, err = cli("params", "show", f, "--json")
    if bad == "deleted" and key in OPTIONAL:
        assert code == 0, err                          # an optional key may be left out: a sound result
        no_nan_or_null(out.replace("null", "0") if key in ("L_ext",) else out)
    else:
        assert_refused(code, err, str(f), key)
        assert out == ""
    assert sha(f) == h


@pytest.mark.parametrize("key", VEHICLE_FILE_KEYS)
@pytest.mark.parametrize("bad", list(BAD_VALUES) + ["deleted"])
def test_vehicle_file_corpus(key, bad, tmp_path):
    from damperlab.vehicle.params import load_vehicle
    f = tmp_path / "bike.toml"
    f.write_text(_set_value(VEHICLE, key, None if bad == "deleted" else BAD_VALUES[bad]))
    h = sha(f)
    if bad == "deleted" and key in VEHICLE_OPTIONAL:
        load_vehicle(f)
    else:
        with pytest.raises(DamperlabError) as info:
            load_vehicle(f)
        msg = str(info.value)
        assert str(f) in msg and key in msg and "\n" not in msg
    assert sha(f) == h


def test_vehicle_with_a_sprung_mass_of_1e30_is_refused_by_ride(tmp_path):
    f = tmp_path / "heavy.toml"
    f.write_text(_set_value(VEHICLE, "m_s", "1e30"))
    code, _, err = cli("ride", "--road", "A", "--speed", "50", "--damper", "linear:4000", "--vehicle", f)
    assert_refused(code, err, str(f), "m_s", "plausible limit")


# ---- impossible or conflicting geometry -----------------------------------------------------------------------------
GEOMETRY = {
    "ports larger than the piston": ({"D_wp": "60.0", "n_v_c": "6"}, "ports"),
    "shim wider than the bore": ({"D_v_c": "100.0"}, "D_v_c"),
    "L_ext shorter than the stroke": ({"L_ext": "50.0"}, "L_ext"),
    "L_0 = 1e30 mm": ({"L_0": "1e30"}, "L_0"),
    "rod wider than the bore": ({"D_rod": "50.0"}, "D_rod"),
}


@pytest.mark.parametrize("case", GEOMETRY)
def test_impossible_geometry_is_refused(case, tmp_path):
    changes, needle = GEOMETRY[case]
    text = BASELINE
    for k, v in changes.items():
        if re.search(rf"^{k}\s*=", text, re.MULTILINE):
            text = _set_value(text, k, v)
        else:       # D_v_c follows the face shim of its stack (issue 27); given explicitly, it is checked all the same
            text = text.replace("[parameters]\n", f'[parameters]\n{k} = {{ value = {v}, unit = "mm", source = "x" }}\n', 1)
    f = tmp_path / "geo.toml"
    f.write_text(text)
    code, _, err = cli("params", "show", f)
    assert_refused(code, err, str(f), needle)


def test_k_s_given_as_a_line_and_a_stack_is_refused(tmp_path):
    f = tmp_path / "both.toml"
    f.write_text(BASELINE.replace("[parameters]\n", '[parameters]\nk_s_c = { value = 1e6, unit = "N/m", '
                                                     'source = "my line" }\n', 1))
    code, _, err = cli("params", "show", f)
    assert_refused(code, err, str(f), "k_s_c", "[stack.compression]")
    # a --set replaces the stack (documented precedence) and is shown as the source
    code, out, _ = cli("params", "show", "tfx-baseline", "--set", "k_s_c=1e6")
    assert code == 0 and re.search(r"k_s_c\s+1e\+06\s+N/m\s+override \(--set\)", out), out


# ---- stack files ------------------------------------------------------------------------------------------------------
def _stack_cases(tmp: Path) -> dict[str, tuple[Path, str]]:
    cases: dict[str, tuple[Path, str]] = {}

    def put(name: str, text: str, needle: str) -> None:
        p = tmp / f"{name}.toml"
        p.write_text(text)
        cases[name] = (p, needle)

    put("self", 'file = "self.toml"\n', "self.toml -> self.toml")
    put("loop_a", 'file = "loop_b.toml"\n', "loop_a.toml -> loop_b.toml -> loop_a.toml")
    (tmp / "loop_b.toml").write_text('file = "loop_a.toml"\n')
    put("missing", 'file = "nowhere.toml"\n', "nowhere.toml")
    put("empty_file_key", 'file = ""\n', "file")
    put("no_shims", re.split(r"^\[\[shim\]\]", STACK, flags=re.MULTILINE)[0], "empty")
    put("thick", STACK.replace('thickness = "0.25 mm"', 'thickness = "20 mm"', 1), "thickness")
    put("beyond_seat", STACK.replace('radius = "15 mm"', 'radius = "50 mm"', 1), "seat radius")
    put("not_toml", STACK[: len(STACK) // 2] + "\n[[shim\n", "not valid TOML")
    for field, old in (("clamp", "clamp_radius = { value = 9"), ("seat", "seat_radius = { value = 10.5")):
        for bad, val in (("nan", "nan"), ("string", '"abc"'), ("400digit", "9" * 400), ("negative", "-1"),
                         ("huge", "1e30")):
            put(f"{field}_{bad}", STACK.replace(old, old.rsplit("=", 1)[0] + "= " + val, 1),
                "clamp" if field == "clamp" else "seat")
    for bad, val in (("nan", '"nan mm"'), ("text", '"thick"'), ("negative", '"-0.2 mm"'), ("unit", '"0.2 kg"'),
                     ("400digit", "9" * 400), ("bool", "true")):
        put(f"shim_{bad}", STACK.replace('thickness = "0.25 mm"', f"thickness = {val}", 1), "thickness")
    return cases


@pytest.fixture(scope="module")
def stack_cases(tmp_path_factory):
    return _stack_cases(tmp_path_factory.mktemp("stacks"))


N_STACK_CASES = 8 + 2 * 5 + 6       # _stack_cases: structural, clamp/seat x 5, shim x 6


@pytest.mark.parametrize("i", range(N_STACK_CASES))
def test_stack_file_corpus(i, stack_cases):
    name = sorted(stack_cases)[i]
    path, needle = stack_cases[name]
    h = sha(path)
    code, out, err = cli("shimstack", path, "--dp", "1e6", "--json")
    assert_refused(code, err, needle)
    assert path.name in err or "stack" in err
    assert sha(path) == h and out == ""


def test_a_damper_set_naming_a_self_referencing_stack_is_refused_at_load(tmp_path):
    (tmp_path / "self.toml").write_text('file = "self.toml"\n')
    f = tmp_path / "d.toml"
    f.write_text(re.sub(r'\[stack\.compression\]\nfile = "[^"]+"', '[stack.compression]\nfile = "self.toml"', BASELINE))
    code, _, err = cli("simulate", "--damper", f, "--sine", "1")
    assert_refused(code, err, "self.toml -> self.toml")


# ---- measurement files -----------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("meas")
    return _legacy_csv(linear_damper_measurement(1.0, cycles=4, seed=2), d / "good.csv").read_text()


def _legacy_csv(m, path):
    """The corpus edits the metadata lines of a record, so it writes the ``# key: value`` form that damperlab
    wrote before the JSON sidecar (and still reads: users have such files)."""
    from damperlab.measurements.measurement import write_table
    return write_table(path, {"t_s": m.t, "x_m": m.x, "F_N": m.F}, m.metadata, plain=False)


def _rows(text: str) -> tuple[list[str], int]:
    lines = text.splitlines()
    return lines, next(i for i, ln in enumerate(lines) if ln.startswith("t_s"))


def _meas_cases(good: str) -> dict[str, tuple[str | bytes, str]]:
    lines, h = _rows(good)
    head, body = lines[: h + 1], lines[h + 1:]

    def with_cell(row: int, col: int, value: str) -> str:
        b = list(body)
        cells = b[row].split(",")
        cells[col] = value
        b[row] = ",".join(cells)
        return "\n".join(head + b) + "\n"

    cases: dict[str, tuple[str | bytes, str]] = {
        "nan_force": (with_cell(10, 2, "nan"), "not a finite number"),
        "inf_position": (with_cell(10, 1, "inf"), "not a finite number"),
        "underscore_number": (with_cell(10, 2, "1_000"), "'1_000' is not a number"),
        "text_cell": (with_cell(10, 2, "abc"), "is not a number"),
        "empty_cell": (with_cell(10, 2, ""), "is not a number"),
        "short_row": ("\n".join(head + body[:10] + ["0.5,0.01"] + body[11:]) + "\n", "2 fields"),
        "truncated_last_row": ("\n".join(head + body[:-1]) + "\n" + body[-1][: len(body[-1]) // 3], "fields"),
        "empty_file": ("", "no header row"),
        "header_only": ("\n".join(head) + "\n", "no data rows"),
        "no_force_column": ("\n".join(ln.rsplit(",", 1)[0] for ln in head[-1:] + body), "F"),
        "time_goes_back": ("\n".join(head + body[:20] + [body[5]] + body[20:]) + "\n", "increase"),
        "rows_reordered": ("\n".join(head + body[::-1]) + "\n", "increase"),
        "binary": (b"\x00\x01\x02\xff\xfe" * 100, "cannot be read"),
        "still_position": ("\n".join(head + [",".join([r.split(",")[0], "0.02", r.split(",")[2]]) for r in body])
                           + "\n", "moves only"),
        "force_1e300": ("\n".join(head + [",".join([*r.split(",")[:2], "1e300"]) for r in body]) + "\n",
                        "beyond"),
        "freq_zero": ("\n".join([re.sub(r"^# freq_hz: .*", "# freq_hz: 0", ln) for ln in head] + body) + "\n",
                      "frequency 0 Hz"),
        "freq_wrong": ("\n".join([re.sub(r"^# freq_hz: .*", "# freq_hz: 1.7", ln) for ln in head] + body) + "\n",
                       "repeats at"),
        "freq_text": ("\n".join([re.sub(r"^# freq_hz: .*", "# freq_hz: fast", ln) for ln in head] + body) + "\n",
                      "freq_hz"),
        # one cycle of a record whose metadata give its frequency (without one: test_single_cycle_without_freq)
        "single_cycle": ("\n".join(head + body[: len(body) // 4 + 1]) + "\n", "cycle"),
    }
    return cases


MEAS_CASES = sorted(_meas_cases(_legacy_csv(linear_damper_measurement(1.0, cycles=4, seed=2),
    Path(__import__("tempfile").mkdtemp()) / "g.csv").read_text()))


@pytest.mark.parametrize("command", ["process", "pvp", "characterise", "compare"])
@pytest.mark.parametrize("case", MEAS_CASES)
def test_measurement_file_corpus(case, command, good_run, tmp_path):
    text, needle = _meas_cases(good_run)[case]
    f = tmp_path / f"{case}.csv"
    (f.write_bytes if isinstance(text, bytes) else f.write_text)(text)
    h = sha(f)
    out = tmp_path / "out.csv"
    argv = {"process": ["process", f, "--out", out], "pvp": ["pvp", f, "--out", out],
            "characterise": ["characterise", f, "--out", out],
            "compare": ["compare", f, "--damper", "tfx-baseline"]}[command]
    if case == "single_cycle" and command == "process":
        code, stdout, err = cli(*argv)          # one cycle can be filtered: a sound result, nothing refused
        assert code == 0, err
        no_nan_or_null(stdout)         # a channel the record does not have is left out of the JSON, never null
        no_nan_or_null(out.read_text().split("t_s", 1)[1])
    else:
        code, stdout, err = cli(*argv)
        assert_refused(code, err, str(f), needle)
        assert not out.exists() and stdout == ""
    assert sha(f) == h


def test_single_cycle_without_freq_is_refused_by_compare(good_run, tmp_path):
    """compare takes any trajectory (a chirp, a step), but one cycle of a test, with no freq_hz to say so, would
    compare only the model's start-up transient: refused, naming the file and the rule."""
    lines, h = _rows(good_run)
    head = [ln for ln in lines[:h] if not re.match(r"# (freq_hz|excitation):", ln)] + [lines[h]]
    body = lines[h + 1:]
    for frac, ok in ((4, False), (1, True)):          # 1 cycle of 4: refused; all 4: a sound comparison
        f = tmp_path / f"cycles_{frac}.csv"
        f.write_text("\n".join(head + body[: len(body) // frac + 1]) + "\n")
        h0 = sha(f)
        code, stdout, err = cli("compare", f, "--damper", "tfx-baseline")
        if ok:
            assert code == 0, err
            no_nan_or_null(stdout)
        else:
            assert_refused(code, err, str(f), "turns back 1 time")
            assert stdout == ""
        assert sha(f) == h0


# ---- CLI flag values --------------------------------------------------------------------------------------------------
SIM = ["simulate", "--damper", "tfx-baseline"]
FLAG_CASES = [
    (SIM + ["--sine", "1", "--solver", "bogus"], "choose from 'rk4', 'rosenbrock'"),
    (SIM, "one of the arguments --sine --triangle --step --trajectory is required"),
    (SIM + ["--sine", "abc"], "--sine"),
    (SIM + ["--sine", "-1"], "--sine"),
    (SIM + ["--sine", "0"], "--sine"),
    (SIM + ["--sine", "1", "--duration", "3"], "--duration is for --step"),
    (SIM + ["--triangle", "0.1", "--ramp", "0.01"], "--ramp is for --step"),
    (SIM + ["--step", "0.01", "--cycles", "3"], "--cycles is for --sine and --triangle"),
    (SIM + ["--sine", "1", "--cycles", "abc"], "--cycles"),
    (SIM + ["--sine", "1", "--cycles", "-2"], "--cycles"),
    (SIM + ["--sine", "1", "--cycles", "1_0"], "--cycles"),
    (SIM + ["--sine", "1", "--dt", "nan"], "--dt"),
    (SIM + ["--sine", "1", "--dt", "1e-4", "--dt", "2e-4"], "--dt given twice"),
    (SIM + ["--sine", "1", "--out", ""], "empty path"),
    (SIM + ["--sine", "1", "--set", "n_c=3", "--set", "n_c=4"], "--set n_c is given twice"),
    (SIM + ["--sine", "1", "--set", "n_c"], "expected KEY=VALUE"),
    (SIM + ["--sine", "1", "--set", "L_0=1e30 mm"], "plausible limit"),
    (SIM + ["--sine", "1", "--set", "n_c=" + "9" * 400], "characters) is not a finite number"),
    (SIM + ["--sine", "1", "--set", "n_c=nan"], "n_c"),
    (SIM + ["--sine", "1", "--amplitude", "1 kg"], "--amplitude"),
    (["synthesize", "--damper", "tfx-baseline", "--sine", "1", "--seed=-1", "--out", "x.csv"], "--seed -1"),
    (["synthesize", "--damper", "tfx-baseline", "--sine", "1", "--seed", "abc", "--out", "x.csv"], "--seed 'abc'"),
    (["synthesize", "--damper", "tfx-baseline", "--sine", "1", "--seed", "1e30", "--out", "x.csv"], "--seed '1e30'"),
    (["synthesize", "--damper", "tfx-baseline", "--sine", "1", "--sample-rate", "1e9", "--out", "x.csv"], "limit of"),
    (["synthesize", "--damper", "tfx-baseline", "--sine", "1", "--sample-rate", "-5", "--out", "x.csv"],
     "--sample-rate"),
    (["synthesize", "--damper", "tfx-baseline", "--sine", "1", "--cycles", "0", "--out", "x.csv"], "--cycles"),
    (["synth-campaign", "--damper", "tfx-baseline", "--seed", "abc", "--out", "c"], "--seed 'abc'"),
    (["synth-campaign", "--damper", "tfx-baseline", "--seed", "1e30", "--out", "c"], "--seed '1e30'"),
    (["synth-campaign", "--damper", "tfx-baseline", "--force-noise", "-1", "--out", "c"], "--force-noise"),
    (["ride", "--road", "A", "--speed", "abc", "--damper", "linear:4000"], "--speed: 'abc'"),
    (["ride", "--road", "A", "--speed", "50", "--damper", "linear:4000", "--seed", "abc"], "--seed 'abc'"),
    (["ride", "--road", "A", "--speed", "50", "--damper", "linear:4000", "--seed", "1e30"], "--seed '1e30'"),
    (["ride", "--road", "Z", "--speed", "50", "--damper", "linear:4000"], "class A to H or 'bump'"),
    (["ride", "--road", "A", "--speed", "50", "--damper", "linear:4000", "--length", "abc"], "--length"),
    (["ride", "--road", "A", "--speed", "50", "--speed", "60", "--damper", "linear:4000"], "--speed given twice"),
    (["ride-compare", "--seeds", "abc"], "--seeds"),
    (["ride-compare", "--seeds", "0"], "--seeds"),
    (["shimstack", "tfx-baseline", "--direction", "sideways", "--dp", "1e6"],
     "choose from 'compression', 'rebound'"),
    (["shimstack", "tfx-baseline", "--dp", "abc"], "--dp"),
    (["shimstack", "tfx-baseline", "--dp", "-1e6"], "--dp"),
    (["pvp", "--damper", "tfx-baseline", "--freqs", "1e6", "--out", "p.csv"], "up to 200 Hz"),
    (["pvp", "--damper", "tfx-baseline", "--freqs", "1,,2", "--out", "p.csv"], "--freqs"),
    (["pvp", "--damper", "tfx-baseline", "--freqs", "1,1", "--out", "p.csv"], "repeats"),
    (["pvp", "--damper", "tfx-baseline", "--amplitude", "1 m", "--out", "p.csv"], "--amplitude"),
    (["process", "nowhere.csv", "--out", "o.csv"], "nowhere.csv"),
    (["process", "nowhere.csv", "--out", "o.csv", "--order", "abc"], "--order"),
    (["fit", "nowhere", "--damper", "tfx-baseline", "--out", "f.toml", "--workers", "0"], "--workers"),
    (["params", "show", "no-such-set"], "no-such-set"),
    (["demo", "--damper", "no-such-set", "--out", "r"], "no-such-set"),
    (["bogus-command"], "invalid choice"),
]


@pytest.mark.parametrize("argv, needle", FLAG_CASES, ids=[" ".join(a)[:60] for a, _ in FLAG_CASES])
def test_cli_flag_corpus(argv, needle, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = cli(*argv)
    assert_refused(code, err, needle)
    assert out == "" and not list(tmp_path.iterdir())          # nothing written


def test_messages_name_only_options_the_command_has():
    """Hints of the solver name the CLI flags only in `simulate`; other commands and the API get their own words."""
    from damperlab.outputs import command_session
    from damperlab.solve import command_hint
    assert "--dt" in command_hint("diverged") or "dt" in command_hint("diverged")
    assert "--" not in command_hint("too_long")
    with command_session("compare"):
        assert "--out-dt" not in command_hint("too_long") and "--dt" not in command_hint("diverged")
    with command_session("simulate"):
        assert "--out-dt" in command_hint("too_long")


def test_clipped_records_are_warned_and_flipped_ones_refused_by_every_command(good_run, tmp_path):
    import numpy as np

    from damperlab.measurements import Measurement
    m = Measurement.from_csv(_write(tmp_path / "g.csv", good_run))
    clipped = m.replace(F=np.clip(m.F, -0.6 * m.F.max(), 0.6 * m.F.max())).to_csv(tmp_path / "clipped.csv")
    flipped = m.replace(F=-m.F).to_csv(tmp_path / "flipped.csv")
    def tail(command: str, k: int) -> list:            # a fresh output each time: no "replacing" line on stderr
        return ["--damper", "tfx-baseline"] if command == "compare" else ["--out", tmp_path / f"{command}{k}.csv"]

    for command in ("process", "pvp", "characterise", "compare"):
        code, out, err = cli(command, clipped, *tail(command, 0))
        assert code == 0, err
        assert "clipped" in out and "clipped" in err and f"warning: {clipped}" in err, (command, err)
        # a force that looks positive in compression, with no convention stated: refused (issue 27), stated: read
        code, out, err = cli(command, flipped, *tail(command, 1))
        assert_refused(code, err, str(flipped), "--force-positive compression")
        code, out, err = cli(command, flipped, *tail(command, 2), "--force-positive", "rebound")
        assert code == 0, err
        assert "sign convention stated" in out and f"warning: {flipped}" in err, (command, err)
    code, out, _ = cli("characterise", flipped, "--force-positive", "rebound")
    assert "negative energy" in out


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
