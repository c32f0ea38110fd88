"""``damperlab ride`` and ``damperlab ride-compare``: output and bad input."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from damperlab.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_ride_json(capsys):
    code, out, err = run(capsys, "ride", "--road", "B", "--speed", "50", "--damper", "linear:4340",
                         "--length", "100", "--seed", "3", "--json")
    assert code == 0
    doc = json.loads(out)
    for key in ("rms_sprung_acc_mps2", "rms_weighted_acc_mps2", "max_suspension_stroke_m",
                "rms_tyre_compression_m", "calc_time_s", "natural_frequencies_hz"):
        assert key in doc
    # the vertical formulation's modes, quoted to four digits (test_ride_model checks them exactly)
    assert doc["natural_frequencies_hz"] == pytest.approx([1.114, 14.11], rel=1e-3)
    # (6.21) of a linear damper is d_s; on a 7 s ride the open-ended trapezoid sums leave < 1 %
    assert doc["equivalent_damping_nspm"] == pytest.approx(4340, rel=0.01)
    assert doc["seed"] == 3 and doc["speed_mps"] == pytest.approx(50 / 3.6, rel=1e-12)
    # SI with unit suffixes, no millimetres (issue 9, item 4): the stroke of the BMW's damper is 78 mm
    assert not [k for k in doc if k.endswith("_mm")]
    assert doc["x_max_m"] == pytest.approx(0.078) and 0 < doc["max_suspension_stroke_m"] < 0.078


def test_ride_set_routes_vehicle_and_damper_keys(capsys):
    # --set k_s (vehicle only), vehicle.m_s (prefixed) and damper.n_c go to their own parameter sets:
    # the modes are those of the changed vehicle, the set-up shows the damper's n_c on top of the ride's
    from damperlab.vehicle.halfbike import HalfBike
    from damperlab.params.vehicle import load_vehicle
    code, out, err = run(capsys, "ride", "--road", "B", "--speed", "50", "--damper", "physical:tfx-baseline",
                         "--length", "10", "--set", "k_s=120kN/m", "--set", "vehicle.m_s=300 kg",
                         "--set", "damper.n_c=30", "--json")
    assert code == 0
    doc = json.loads(out)
    expected = HalfBike(load_vehicle("bmw-r1200gs-adventure", {"k_s": 120e3, "m_s": 300.0})).natural_frequencies()
    assert doc["natural_frequencies_hz"] == pytest.approx(list(expected), rel=1e-12)
    assert doc["natural_frequencies_hz"][0] != pytest.approx(1.114, rel=0.01)     # really changed
    assert doc["damper_setup"] == {"n_c": "30"}


def test_ride_text_and_plot(capsys, tmp_path):
    code, out, err = run(capsys, "ride", "--road", "bump", "--speed", "30", "--damper", "physical:tfx-baseline",
                         "--formulation", "printed", "--plot", str(tmp_path), "--coupling-error")
    assert code == 0
    assert "printed: modes 1.08 Hz and 10.7 Hz" in out
    assert "settings: n_c = 0 clicks" in out   # the set's own settings are shown (issue 27)
    assert "subcycled vs single rate" in out
    assert (tmp_path / "ride_time.png").stat().st_size > 10_000
    assert (tmp_path / "ride_psd.png").stat().st_size > 10_000


@pytest.mark.parametrize("argv, message", [
    (["--road", "Q", "--speed", "50", "--damper", "linear:4340"],
     "damperlab ride: error: --road 'Q': choose an ISO 8608 class A to H or 'bump'"),
    (["--road", "B", "--speed", "50", "--damper", "linear"],
     "damperlab ride: error: --damper 'linear': expected MODEL:ARG"),
    (["--road", "B", "--speed", "50", "--damper", "spring:4340"],
     "damperlab ride: error: --damper 'spring:4340': model 'spring' is unknown"),
    (["--road", "B", "--speed", "50", "--damper", "linear:fast"], "damperlab ride: error: --damper linear"),
    (["--road", "B", "--speed", "50", "--damper", "physical:nope"],
     "damperlab ride: error: damper 'nope' is neither a bundled set"),
    (["--road", "B", "--speed", "0", "--damper", "linear:4340"], "damperlab ride: error: speed 0 km/h"),
    (["--road", "B", "--speed", "50", "--damper", "linear:4340", "--length", "2"],
     "damperlab ride: error: road length 2"),
    (["--road", "B", "--speed", "50", "--damper", "linear:4340", "--set", "k_s=-3"],
     "damperlab ride: error: bmw-r1200gs-adventure: k_s = -3 must be > 0"),
    (["--road", "B", "--speed", "50", "--damper", "linear:4340", "--set", "bogus=1"],
     "damperlab ride: error: --set bogus: neither a vehicle key"),
    (["--road", "B", "--speed", "50", "--damper", "linear:4340", "--vehicle", "no-such-bike"],
     "damperlab ride: error: vehicle 'no-such-bike'"),
    (["--road", "B", "--speed", "50", "--damper", "linear:4340", "--coupling-error"],
     "damperlab ride: error: --coupling-error needs a physical damper"),
    (["--road", "B", "--speed", "50", "--damper", "linear:4340", "--seed", "-1"],
     "damperlab ride: error: road seed -1 must be an integer >= 0"),
    (["--road", "B", "--speed", "50", "--damper", "linear:4340", "--length", "1e9"],
     "damperlab ride: error: road length 1e+09 m must be at most 100000 m"),
    (["--road", "bump", "--speed", "50", "--damper", "linear:4340", "--length", "nan"],
     "damperlab ride: error: --length: value 'nan' is not a finite number"),
    (["--road", "B", "--speed", "50", "--damper", "linear:4340", "--set", "g=9"],
     "damperlab ride: error: --set g: both the vehicle and the damper have 'g'; write vehicle.g or damper.g"),
    (["--road", "B", "--speed", "50", "--damper", "linear:4340", "--set", "vehicle.n_c=3"],
     "damperlab ride: error: --set n_c: unknown vehicle parameter"),
    (["--road", "B", "--speed", "50", "--damper", "linear:4340", "--set", "alpha_2_0=30deg"],
     "damperlab ride: error: the static damper compression x_static"),
    (["--road", "B", "--speed", "50", "--damper", "linear:4340", "--plot", "/proc/no/such/dir"],
     "damperlab ride: error: figure folder '/proc/no/such/dir': cannot be created"),
])
def test_ride_bad_input_exits_2(capsys, argv, message):
    code, out, err = run(capsys, "ride", *argv)
    assert code == 2
    assert err.startswith(message), err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_ride_progress_bar_counts_the_ride(monkeypatch):
    # the issue: a progress bar on the terminal for rides longer than a few seconds. The ride asks
    # damperlab.progress.terminal_bar for a bar over its duration (drawn after a 2 s delay, only on
    # a terminal) and advances it chunk by chunk to the end; a recorder stands in for tqdm here
    import damperlab.progress
    from damperlab.vehicle.dampers import LinearDamper
    from damperlab.vehicle.halfbike import HalfBike
    from damperlab.params.vehicle import load_vehicle
    from damperlab.vehicle.ride import ride
    from damperlab.vehicle.roads import IsoRoad

    calls = {}

    class Bar:
        n = 0.0

        def update(self, dn):
            self.n += dn

        def close(self):
            calls["closed_at"] = self.n

    def fake_bar(total, unit, *, enabled=None, delay=0.0, **options):
        calls.update(total=total, enabled=enabled, delay=delay)
        return Bar()

    monkeypatch.setattr(damperlab.progress, "terminal_bar", fake_bar)
    bike = HalfBike(load_vehicle("bmw-r1200gs-adventure"))
    ride(bike, IsoRoad("B", 100, seed=1), 36 / 3.6, LinearDamper(4340.0), progress=True)
    assert calls["enabled"] is True and calls["delay"] == 2.0
    assert calls["total"] == pytest.approx(10.0)                 # 100 m at 10 m/s
    assert calls["closed_at"] == pytest.approx(10.0, rel=1e-9)   # 5 chunks of 2 s, all counted


def test_ride_compare_json(capsys):
    # a tiny comparison (1 seed of 30 m) to check the table's structure and the thesis' values
    code, out, err = run(capsys, "ride-compare", "--seeds", "1", "--length", "30", "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["thesis_d_s_nspm"] == 4340.0
    assert doc["settings"] == {"n_c": 0} and doc["damper_setup"] == {}    # the set's own settings (issue 27)
    b = doc["cases"][0]
    assert (b["road"], b["speed_mps"]) == ("B", pytest.approx(50 / 3.6))
    assert b["models"]["physical"]["thesis"]["rms_weighted_acc_mps2"] == 0.33
    # SI in the JSON: the thesis' 15.79 mm and 7.59 mm in metres (issue 9: one rule for names and units)
    assert b["models"]["lut"]["thesis"]["max_suspension_stroke_m"] == 0.01579
    assert doc["cases"][1]["models"]["linear"]["thesis"]["rms_tyre_compression_m"] == 0.00759
    assert doc["thesis_columns"] is True
    # the linear damper is the physical model's equivalent damping on the B road
    assert doc["linear_d_s_nspm"] == pytest.approx(b["models"]["physical"]["equivalent_damping_nspm"], rel=1e-12)
    assert set(doc["bump"]) == {"linear", "lut", "physical"}


def test_ride_compare_bad_input(capsys):
    code, out, err = run(capsys, "ride-compare", "--seeds", "0")
    assert code == 2 and "--seeds 0" in err
    code, out, err = run(capsys, "ride-compare", "--linear", "soft")
    assert code == 2 and err.startswith("damperlab ride-compare: error: --linear")


def test_ride_compare_leaves_the_thesis_columns_out_for_a_users_damper(capsys, tmp_path):
    """The thesis' columns hold its own damper's values: named so for the bundled thesis damper, and left out
    for a user's damper file, where they would read as that damper's reference (issue 9, item 6)."""
    code, out, err = run(capsys, "params", "export", "tfx-baseline", str(tmp_path / "mine"), "--name", "my-damper")
    assert code == 0, err
    mine = tmp_path / "mine" / "my-damper.toml"    # the bundled set as a user's own file (with its stack files)
    code, out, err = run(capsys, "ride-compare", "--damper", str(mine), "--seeds", "1", "--length", "30")
    assert code == 0, err
    assert "thesis' damper" not in out and "(thesis" not in out and "left out for this damper" in out
    header = next(line for line in out.splitlines() if line.strip().startswith("measure"))
    assert header.split() == ["measure", "linear", "look-up", "table", "physical"]
    code, out, err = run(capsys, "ride-compare", "--damper", str(mine), "--seeds", "1", "--length", "30", "--json")
    doc = json.loads(out)
    assert doc["thesis_columns"] is False and "thesis_d_s_nspm" not in doc
    assert all("thesis" not in m for c in doc["cases"] for m in c["models"].values())
    code, out, err = run(capsys, "ride-compare", "--seeds", "1", "--length", "30")
    assert "linear (thesis' damper)" in out
