"""One rule for names and units (issue 9, item 4), checked over the JSON the commands print.

Every numeric key ends in its SI unit (single symbols as SI writes them, compound units in lower case with p for
"per", Hz as hz), a fraction of a whole in ``_frac``, a relative change in ``_rel``; the exceptions are named
below (counts, coefficients, parameter-set keys, the thesis' normalised errors) and in the README."""
from __future__ import annotations

import json
import re

import pytest
from _badinput import cli

#: unit suffixes (README, "Names and units")
SUFFIXES = ("s", "m", "m2", "m3", "kg", "N", "Pa", "J", "W", "C", "K", "dB", "rad", "deg", "hz", "mps", "mps2",
            "m3ps", "radps", "nspm", "npm", "Pas", "frac", "rel")
#: dimensionless keys that are not fractions: counts, indices, coefficients, the thesis' named measures (e_nrms of
#: (5.8) and the nrms_* errors are fractions by definition), and parameter-set keys (their set's names, SI)
EXCEPTIONS = {"e_nrms", "nrms_sprung_acc", "nrms_damper_length", "nrms_damper_force", "cd_max", "nu", "k", "order",
              "n_avg", "n_c", "steps", "samples", "seed", "samples_per_cycle", "file_index", "thesis_index",
              "lift_over_thickness", "real_time_factor", "substeps", "startup_cycles_left_out", "cycles",
              "natural_frequencies_hz", "n_cycles", "cycle", "shims", "runs"}


def _numeric_keys(obj, out: set[str]) -> set[str]:
    if isinstance(obj, dict):
        for k, v in obj.items():
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                out.add(k)
            elif isinstance(v, list) and v and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
                out.add(k)
            _numeric_keys(v, out)
    elif isinstance(obj, list):
        for v in obj:
            _numeric_keys(v, out)
    return out


def _breaks_rule(key: str) -> bool:
    if key in EXCEPTIONS:
        return False
    unit = key.rpartition("_")[2]
    # compound units are one word (npm, not N_per_m); "energy_per_cycle_J" is a quantity per cycle, in J
    return unit not in SUFFIXES or re.search(r"_per_(m|s|kg|m2|m3)$", key) is not None


@pytest.fixture(scope="module")
def run_csv(tmp_path_factory):
    d = tmp_path_factory.mktemp("names")
    code, _, err = cli("synthesize", "--damper", "tfx-baseline", "--sine", "1", "--cycles", "4", "--seed", "1",
                       "--out", d / "r.csv")
    assert code == 0, err
    return d / "r.csv"


def test_every_numeric_json_key_follows_the_rule(run_csv, tmp_path):
    commands = [
        ["simulate", "--damper", "tfx-baseline", "--sine", "1", "--json"],
        ["ride", "--road", "B", "--speed", "50 km/h", "--damper", "linear:4340", "--length", "100", "--json"],
        ["characterise", run_csv],
        ["pvp", run_csv, "--out", tmp_path / "p.csv"],
        ["process", run_csv, "--out", tmp_path / "c.csv"],
        ["compare", run_csv, "--damper", "tfx-baseline"],
        ["shimstack", "tfx-baseline", "--direction", "rebound", "--dp", "4.8 MPa", "--json"],
    ]
    bad = {}
    for argv in commands:
        code, out, err = cli(*argv)
        assert code == 0, (argv, err)
        keys = _numeric_keys(json.loads(out), set())
        assert keys, argv
        wrong = sorted(k for k in keys if _breaks_rule(k))
        if wrong:
            bad[argv[0]] = wrong
    assert bad == {}
    # no millimetres anywhere in a JSON key (ride reported mm before)
    code, out, _ = cli("ride", "--road", "B", "--speed", "50", "--damper", "linear:4340", "--length", "100", "--json")
    assert not re.search(r'"\w+_mm"', out)


def test_the_rule_checker_can_fail():
    assert _breaks_rule("max_suspension_stroke_mm") and _breaks_rule("stiffness_N_per_m") and _breaks_rule("d_s_Nspm")
    assert not _breaks_rule("F_N") and not _breaks_rule("time_share_rebound_frac")


def test_peak_velocities_have_one_sign_rule(run_csv, tmp_path):
    """characterise and pvp report the same peak velocities, as magnitudes, for the same run."""
    code, out, err = cli("characterise", run_csv, "--cutoff", "220")       # the filter of pvp's default
    assert code == 0, err
    c = json.loads(out)["runs"][0]
    code, out, err = cli("pvp", run_csv, "--out", tmp_path / "p.csv", "--cutoff", "220")
    assert code == 0, err
    points = {p["direction"]: p for p in json.loads(out)["points"]}
    for d in ("compression", "rebound"):
        assert c[f"v_peak_{d}_mps"] > 0
        assert c[f"v_peak_{d}_mps"] == pytest.approx(points[d]["v_peak_mps"], rel=1e-6)
        assert c[f"F_at_peak_{d}_N"] == pytest.approx(points[d]["F_N"], rel=1e-6)
    assert points["compression"]["F_N"] < 0 < points["rebound"]["F_N"]          # the force keeps the sign of (4.5)


@pytest.mark.parametrize("argv, needle", [
    (["ride", "--road", "B", "--speed", "50 kg", "--damper", "linear:4340"], "--speed: unit 'kg' is a mass"),
    (["ride", "--road", "B", "--speed", "50", "--length", "3 bar", "--damper", "linear:4340"], "--length: unit 'bar'"),
    (["simulate", "--damper", "tfx-baseline", "--sine", "1", "--amplitude", "39 N"], "--amplitude: unit 'N'"),
    (["simulate", "--damper", "tfx-baseline", "--sine", "1 m", "--json"], "--sine: unit 'm'"),
])
def test_a_quantity_in_the_wrong_unit_is_one_line(argv, needle):
    code, out, err = cli(*argv)
    assert code == 2 and needle in err and err.count("\n") == 1 and out == "", err


def test_quantity_options_take_units():
    """'50 km/h' and '13.8889 m/s' are the same ride; '0.1 km' and 100 the same road."""
    runs = []
    for speed, length in (("50", "100"), ("50 km/h", "0.1 km"), (f"{50 / 3.6} m/s", "100 m")):
        code, out, err = cli("ride", "--road", "B", "--speed", speed, "--length", length, "--damper", "linear:4340",
                             "--json")
        assert code == 0, err
        runs.append(json.loads(out))
    for r in runs[1:]:
        assert r["speed_mps"] == pytest.approx(50.0 / 3.6, rel=1e-12)
        assert r["rms_sprung_acc_mps2"] == pytest.approx(runs[0]["rms_sprung_acc_mps2"], rel=1e-9)
