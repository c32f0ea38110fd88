"""Production-test specs (issue 26, item 1): the TOML spec, its one-line refusals naming the key, band curves,
round trip and hash, and `damperlab qa spec-from`."""
from __future__ import annotations

import tomllib

import pytest
from _badinput import assert_refused, cli, sha

from damperlab.conventions import Direction
from damperlab.errors import DamperlabError
from damperlab.qa.spec import Gas, Repeats, load_spec, parse_spec

SPEC = """
[spec]
name = "R1200GS rear, end of line"
amplitude = "25 mm"        # test stroke
gas = "subtract"
cycles = 3
temperature_C = [20, 40]
[[target]]
direction = "rebound"
v_mps = 0.262
F_N = 1250
tol_rel = 0.14
[[target]]
direction = "compression"
v_mps = 0.262
F_N = 600
tol_N = 50
[[target]]
direction = "rebound"
v_mps = 0.524
F_N = 2000
lo_N = 1800
hi_N = 2300
"""


def test_the_issue_spec_reads_into_typed_targets():
    s = parse_spec(tomllib.loads(SPEC), "spec.toml")
    assert s.amplitude_m == pytest.approx(0.025)
    assert s.gas is Gas.SUBTRACT and s.repeats is Repeats.REFUSE and s.cycles == 3
    assert s.temperature_C == (20.0, 40.0)
    r, c, r2 = s.targets
    assert r.direction is Direction.REBOUND
    # 1250 +- 14 %, 600 +- 50 N, the band as given
    assert (r.lo_N, r.hi_N) == pytest.approx((1075.0, 1425.0))
    assert (c.lo_N, c.hi_N) == (550.0, 650.0)
    assert (r2.lo_N, r2.hi_N) == (1800.0, 2300.0)
    assert s.velocities == [0.262, 0.524]


def test_round_trip_and_hash_ignore_comments_and_layout(tmp_path):
    s = parse_spec(tomllib.loads(SPEC), "spec.toml")
    again = parse_spec(tomllib.loads(s.to_toml()), "spec.toml")
    assert again == s
    assert again.hash == s.hash
    other = parse_spec(tomllib.loads(SPEC.replace("F_N = 1250", "F_N = 1251")), "spec.toml")
    assert other.hash != s.hash


BAD = [
    ("tol_rel = 0.14", "tol_rel = -0.1", "target[0].tol_rel"),
    ("tol_rel = 0.14", "tol_rel = 0", "target[0].tol_rel"),
    ("tol_N = 50", "tol_N = -5", "target[1].tol_N"),
    ('direction = "compression"', 'direction = "bump"', "target[1].direction"),
    ("lo_N = 1800", "lo_N = 2400", "target[2].hi_N"),
    ('gas = "subtract"', 'gas = "maybe"', "spec.gas"),
    ("cycles = 3", "cycles = 0", "spec.cycles"),
    ("v_mps = 0.524", "v_mps = -0.5", "target[2].v_mps"),
    ("tol_rel = 0.14", "tol_rel = 0.14\ntol_N = 3", "target[0]"),
    ('amplitude = "25 mm"', 'amplitude = "25 kg"', "spec.amplitude"),
    ("temperature_C = [20, 40]", "temperature_C = [40, 20]", "spec.temperature_C"),
    ("cycles = 3", "cycles = 3\nspeed = 2", "spec.speed"),
]


@pytest.mark.parametrize(("old", "new", "key"), BAD)
def test_bad_spec_is_one_line_naming_the_key(tmp_path, old, new, key):
    assert old in SPEC
    with pytest.raises(DamperlabError) as exc:
        parse_spec(tomllib.loads(SPEC.replace(old, new, 1)), "spec.toml")
    msg = str(exc.value)
    assert "\n" not in msg and key in msg and msg.startswith("spec.toml")


def test_bad_spec_through_the_cli_is_one_line_and_exit_2(tmp_path):
    p = tmp_path / "spec.toml"
    p.write_text(SPEC.replace('direction = "rebound"', 'direction = "sideways"', 1))
    (tmp_path / "part").mkdir()
    before = sha(tmp_path)
    code, _out, err = cli("qa", p, tmp_path / "part", "--out", tmp_path / "out")
    assert_refused(code, err, "target[0].direction", "sideways")
    assert sha(tmp_path) == before and not (tmp_path / "out").exists()


BAND = """
[spec]
name = "band"
amplitude = 0.025
velocities = [0.1, 0.3]
[[band]]
direction = "rebound"
v_mps = [0.05, 0.2, 0.4]
F_N = [500, 1000, 2000]
tol_rel = 0.1
[[band]]
direction = "compression"
v_mps = [0.05, 0.4]
F_N = [200, 900]
tol_N = 40
"""


def test_band_curve_is_judged_at_the_spec_velocities_by_linear_interpolation():
    s = parse_spec(tomllib.loads(BAND), "band.toml")
    got = {(t.direction, t.v_mps): (t.F_N, t.lo_N, t.hi_N) for t in s.targets}
    # rebound at 0.1: between (0.05, 500) and (0.2, 1000) -> 500 + 500 * (0.05 / 0.15); +-10 %
    F = 500.0 + 500.0 * 0.05 / 0.15
    assert got[(Direction.REBOUND, 0.1)] == pytest.approx((F, 0.9 * F, 1.1 * F))
    # compression at 0.3: 200 + 700 * (0.25 / 0.35); +-40 N
    F = 200.0 + 700.0 * 0.25 / 0.35
    assert got[(Direction.COMPRESSION, 0.3)] == pytest.approx((F, F - 40.0, F + 40.0))
    assert len(s.bands) == 2
    assert parse_spec(tomllib.loads(s.to_toml()), "band.toml") == s


def test_band_velocity_outside_the_curve_is_refused_naming_it():
    with pytest.raises(DamperlabError, match=r"spec.velocities\[1\] = 0.5 m/s lies outside band\[0\]"):
        parse_spec(tomllib.loads(BAND.replace("velocities = [0.1, 0.3]", "velocities = [0.1, 0.5]")), "b.toml")


def test_spec_from_writes_the_designs_points_as_targets(tmp_path):
    out = tmp_path / "spec.toml"
    code, _o, err = cli("qa", "spec-from", "tfx-baseline", "--velocities", "0.262,0.524", "--tol-rebound", "0.14",
                        "--tol-compression", "0.30", "--out", out)
    assert code == 0, err
    s = load_spec(out)
    assert s.velocities == [0.262, 0.524] and len(s.targets) == 4
    for t in s.targets:
        tol = 0.14 if t.direction is Direction.REBOUND else 0.30
        assert t.tol_rel == tol
        assert (t.lo_N, t.hi_N) == pytest.approx((t.F_N * (1 - tol), t.F_N * (1 + tol)))
        assert t.F_N > 0          # a damper resists in both strokes
    code, _o, err = cli("qa", "spec-from", "tfx-baseline", "--velocities", "0.262,0.524", "--tol-rebound", "0",
                        "--tol-compression", "0.30", "--out", tmp_path / "x.toml")
    assert_refused(code, err, "--tol-rebound")


def test_the_readmes_spec_reads():
    import re
    from pathlib import Path
    # the production-testing tutorial (the README's section until issue 25 moved it into docs/)
    section = (Path(__file__).resolve().parents[1] / "docs" / "tutorials" / "production.md").read_text(encoding="utf-8")
    block = re.search(r"```toml\n(.*?)```", section, re.S).group(1)
    s = parse_spec(tomllib.loads(block), "README")
    (t,) = s.targets
    assert (t.lo_N, t.hi_N) == pytest.approx((1075.0, 1425.0)) and s.temperature_C == (20.0, 40.0)


def test_spec_from_band_writes_curves_through_the_design(tmp_path):
    out = tmp_path / "band.toml"
    code, _o, err = cli("qa", "spec-from", "tfx-baseline", "--velocities", "0.2,0.4", "--tol-rebound", "0.1",
                        "--tol-compression", "0.2", "--band", "--out", out)
    assert code == 0, err
    s = load_spec(out)
    assert len(s.bands) == 2 and s.velocities == [0.2, 0.4]
    for b in s.bands:
        assert b.v_mps[0] < 0.2 and b.v_mps[-1] > 0.4 and len(b.v_mps) >= 6       # the curve spans the speeds
        assert b.tol_rel == (0.1 if b.direction is Direction.REBOUND else 0.2)
    # the curve passes through the design's own points at the judged speeds (they are among its points)
    for t in s.targets:
        b = next(b for b in s.bands if b.direction is t.direction)
        assert t.F_N == pytest.approx(b.F_N[b.v_mps.index(t.v_mps)], rel=1e-12)
