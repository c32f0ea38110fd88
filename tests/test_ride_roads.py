"""ISO 8608 roads by Besselink's method (6.19) and the speed bump (Section 6.2.1)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from damperlab.errors import DamperlabError
from damperlab.vehicle.roads import (DX, ISO8608_GD_N0, IsoRoad, SpeedBump, band_levels, besselink_step,
                                     class_level, road_from_name)


def test_class_levels_and_step():
    # ISO 8608: G_d(n0) = 16e-6 m^3 for class A, four times more per class; n0 = 0.1 cycles/m
    assert ISO8608_GD_N0["A"] == pytest.approx(16e-6)
    assert ISO8608_GD_N0["D"] == pytest.approx(1024e-6)
    assert class_level("B", 1.0) == pytest.approx(64e-6 * 0.01)          # waviness 2: (n/n0)^-2
    assert besselink_step("D") == pytest.approx(4 * besselink_step("B"))     # 16 x the PSD: 4 x the step


@pytest.mark.parametrize("road_class, seed", [("B", 1), ("E", 4)])
@pytest.mark.parametrize("lag_m", [1.0, 4.0])
def test_road_structure_function_follows_the_iso_class(road_class, seed, lag_m):
    """The generated road against ISO 8608 by a route that does not use Z of (6.19): a displacement PSD
    G_d(n) = G_d(n0) (n/n0)^-2 has the structure function E[(z(s + L) - z(s))^2] = int_0^inf 2 G_d(n)
    (1 - cos 2 pi n L) dn = 2 pi^2 G_d(n0) n0^2 L, linear in the lag L (int_0^inf (1 - cos a n)/n^2 dn
    = pi a / 2). A wrong step constant, a normal instead of a uniform step or a dx slip would all miss it."""
    road = IsoRoad(road_class, 20_000, seed=seed).profile()
    k = int(round(lag_m / DX))
    measured = float(np.mean((road.z[k:] - road.z[:-k]) ** 2))
    expected = 2 * math.pi ** 2 * ISO8608_GD_N0[road_class] * 0.1 ** 2 * lag_m
    # 20 km holds 20 000 / L independent lags: the mean square scatters by sqrt(2 L / 20 000), 1.4 % at
    # L = 4 m (seen on these seeds: 0.06 to 0.9 %); 6 % is four of those and still catches any factor in the step
    assert measured == pytest.approx(expected, rel=0.06)


@pytest.mark.parametrize("road_class", ["B", "D"])
@pytest.mark.parametrize("seed", [1, 2])
def test_road_psd_matches_the_class(road_class, seed):
    # 8 km: the band 0.05-0.09 cycles/m averages ~8 bins x ~80 Welch segments (200 m), a relative
    # scatter near 4 %; measured band ratios 0.98-1.06. Bands of a third of a decade, 0.05-5 cycles/m.
    centres, ratios = band_levels(IsoRoad(road_class, 8000, seed).profile(), road_class, 0.05, 5.0)
    assert centres[0] < 0.08 and centres[-1] > 3.0 and len(centres) == 6
    assert np.all(np.abs(ratios - 1.0) < 0.10), ratios


def test_roads_are_reproducible_and_seeded():
    a, b = IsoRoad("C", 50, seed=7).profile(), IsoRoad("C", 50, seed=7).profile()
    assert np.array_equal(a.z, b.z)
    assert not np.array_equal(a.z, IsoRoad("C", 50, seed=8).profile().z)
    assert a.length == pytest.approx(50.0) and a.z[0] == 0.0


def test_speed_bump_shape():
    speed = 30 / 3.6
    p = SpeedBump().profile(speed)
    x = p.x
    # raised cosine of 50 mm over 2 m, starting after 1 s of level road
    start = speed * 1.0
    assert p.z.max() == pytest.approx(0.05, rel=1e-4)
    assert x[np.argmax(p.z)] == pytest.approx(start + 1.0, abs=0.011)
    assert np.all(p.z[x < start] == 0) and np.all(p.z[x > start + 2.0] == 0)
    assert p.length == pytest.approx(start + 2.0 + 3 * speed, abs=0.01)


@pytest.mark.parametrize("name, match", [("Z", "ISO 8608 class A to H"), ("", "ISO 8608 class A to H"),
                                         ("bumpy", "ISO 8608 class A to H")])
def test_bad_road_names(name, match):
    with pytest.raises(DamperlabError, match=match):
        road_from_name(name)


def test_bad_road_values():
    with pytest.raises(DamperlabError, match="at least 10 m"):
        IsoRoad("B", 5.0)
    with pytest.raises(DamperlabError, match="classes are A to H"):
        IsoRoad("J")
    with pytest.raises(DamperlabError, match="positive speed"):
        SpeedBump().profile(None)
    with pytest.raises(DamperlabError, match="shorter than the lead-in"):
        SpeedBump(length=5.0).profile(10.0)
    # inputs that would otherwise end in a numpy traceback (memory, NaN -> int, negative seed)
    with pytest.raises(DamperlabError, match="at most 100000 m"):
        IsoRoad("B", 1e9)
    with pytest.raises(DamperlabError, match=r"road seed -1 must be an integer >= 0"):
        IsoRoad("B", 50, seed=-1)
    with pytest.raises(DamperlabError, match=r"road length nan m"):
        SpeedBump(length=float("nan"))
