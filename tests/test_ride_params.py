"""The vehicle parameter set bmw-r1200gs-adventure (Tables 6.1, 6.2): SI values, --set, validation."""
from __future__ import annotations

import math

import pytest

from damperlab.errors import DamperlabError
from damperlab.params.vehicle import list_vehicles, load_vehicle


def test_bundled_set_in_si():
    v = load_vehicle("bmw-r1200gs-adventure")
    assert "bmw-r1200gs-adventure" in list_vehicles()
    assert (v.a, v.b, v.h) == pytest.approx((0.225, 0.365, 0.281), rel=1e-12)
    assert (v.alpha_2_0, v.alpha_3) == pytest.approx((math.radians(15), math.radians(80)), rel=1e-12)
    assert (v.k_s, v.k_t, v.m_s, v.m_u) == pytest.approx((150e3, 170e3, 246.7, 23.3), rel=1e-12)
    assert v.sources["k_t"].startswith("Table 6.2")


def test_overrides_with_units():
    v = load_vehicle("bmw-r1200gs-adventure", {"k_s": "140 kN/m", "alpha_2_0": "12 deg", "m_s": 200.0})
    assert v.k_s == pytest.approx(140e3) and v.alpha_2_0 == pytest.approx(math.radians(12)) and v.m_s == 200.0
    assert v.sources["k_s"] == "override (--set)"


@pytest.mark.parametrize("overrides, match", [
    ({"k_s": "-1 kN/m"}, "k_s"), ({"m_u": "0 kg"}, "m_u"), ({"wheelbase": "1 m"}, "unknown"),
    ({"k_t": "3 kg"}, "k_t"), ({"alpha_3": "179 deg"}, "no lever")])
def test_bad_vehicle_values(overrides, match):
    with pytest.raises(DamperlabError, match=match):
        load_vehicle("bmw-r1200gs-adventure", overrides)


def test_vehicle_file_errors(tmp_path):
    with pytest.raises(DamperlabError, match="neither a bundled set"):
        load_vehicle("no-such-bike")
    bad = tmp_path / "bike.toml"
    bad.write_text('[parameters]\na = { value = 225, unit = "mm", source = "x" }\n')
    with pytest.raises(DamperlabError, match="missing"):
        load_vehicle(bad)
    bad.write_text('meta = 3\n[parameters]\na = { value = 225, unit = "mm", source = "x" }\n')
    with pytest.raises(DamperlabError, match="'meta' must be a table"):
        load_vehicle(bad)
    bad.write_text('[parameters]\na = { value = 225, unit = "kg", source = "x" }\n')
    with pytest.raises(DamperlabError, match="unit 'kg' is a mass, but (.* )?a must be a length"):
        load_vehicle(bad)
    bad.write_text('[parameters]\na = { value = 225, unit = "mm" }\n')
    with pytest.raises(DamperlabError, match="a has no 'source'"):
        load_vehicle(bad)
    bad.write_text('[wheels]\n')
    with pytest.raises(DamperlabError, match=r"unknown tables \['wheels'\]"):
        load_vehicle(bad)
