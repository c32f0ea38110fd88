"""Damper models in the ride: table vs linear, the physical model's coupling, stroke and static checks."""
from __future__ import annotations

import math

import numpy as np
import pytest

from damperlab.errors import DamperlabError, LimitWarning
from damperlab.vehicle.compare import rel_key, subcycling_error
from damperlab.vehicle.dampers import LinearDamper, LookupDamper, PhysicalDamper, damper_from_spec, load_ride_damper
from damperlab.vehicle.halfbike import HalfBike
from damperlab.params.vehicle import load_vehicle
from damperlab.vehicle.ride import ride
from damperlab.vehicle.roads import IsoRoad, RoadProfile


@pytest.fixture(scope="module")
def bike():
    return HalfBike(load_vehicle("bmw-r1200gs-adventure"))


@pytest.fixture(scope="module")
def physical():
    # the baseline with its bleed open, the setting its bleed bore is fitted to for the ride
    params, applied = load_ride_damper("tfx-baseline", {"n_c": 20})
    return PhysicalDamper(params, applied)


@pytest.mark.filterwarnings("ignore:tyre lift-off:damperlab.errors.LimitWarning")   # class D at 30 km/h, both rides
def test_table_of_a_linear_law_rides_as_the_linear_damper(bike):
    # a look-up table holding F = -d_s v (extrapolated with its end slopes) is the linear damper:
    # the compiled table evaluation and the static-force handling must reproduce it to round-off
    d_s = 4340.0
    v = np.linspace(-1.0, 1.0, 21)
    table = LookupDamper.from_arrays(v, -d_s * v)
    road = IsoRoad("D", 100, seed=4)
    a = ride(bike, road, 30 / 3.6, LinearDamper(d_s), progress=False)
    b = ride(bike, road, 30 / 3.6, table, progress=False)
    assert np.max(np.abs(a.data[:, 1:] - b.data[:, 1:])) < 1e-9 * np.max(np.abs(a.data[:, 1:]))


def test_physical_damper_rests_on_a_level_road(bike, physical):
    # the preload is taken off F_d, so alpha_2_0 stays the static position with the physical damper
    res = ride(bike, RoadProfile("level", np.zeros(2001), 0.01), 10.0, physical, progress=False)
    assert np.abs(res.z_u).max() < 1e-9
    assert np.abs(res.alpha_2 - bike.vehicle.alpha_2_0).max() < 1e-9
    assert np.abs(res.F_d).max() < 1e-6                      # N
    assert res.metrics["equivalent_damping_nspm"] is None   # no motion: (6.21) undefined, not an error


def test_subcycled_coupling_against_single_rate(bike, physical):
    # Section 7.2's time-subcycling (vehicle 1e-3 s, damper 1e-4 s) against the whole system at
    # 1e-4 s (Section 6.2.4). Measured on this 100 m B road: NRMS 0.2 % (sprung acceleration),
    # 0.1 % (damper length), 0.3 % (damper force); the four measures within 0.06 %.
    err = subcycling_error(bike, IsoRoad("B", 100, seed=1), 50 / 3.6, physical)
    assert err["nrms_sprung_acc"] < 0.01
    assert err["nrms_damper_length"] < 0.005
    assert err["nrms_damper_force"] < 0.01
    for key in ("rms_sprung_acc_mps2", "rms_weighted_acc_mps2", "max_suspension_stroke_m",
                "rms_tyre_compression_m"):
        assert abs(err[rel_key(key)]) < 0.003, key
    # the coupling adds little to the vehicle step's own error: the linear damper's ride at 1e-3 s
    # differs from its ride at 1e-4 s by the same order (measured 0.19 % NRMS, road sampling by RK4)
    road = IsoRoad("B", 100, seed=1)
    a = ride(bike, road, 50 / 3.6, LinearDamper(4340.0), progress=False)
    b = ride(bike, road, 50 / 3.6, LinearDamper(4340.0), dt=1e-4, progress=False)
    ref = b.ddz_s[::10][: len(a.ddz_s)]
    nrms_linear = float(np.sqrt(np.mean((a.ddz_s - ref) ** 2)) / np.std(ref))
    assert err["nrms_sprung_acc"] < 3 * nrms_linear


def test_ride_bleed_of_the_baseline(bike, physical):
    # the bundled baseline's bleed bore is fitted so that, ridden with the bleed open at n_c = 20, its equivalent
    # damping on the B road is the thesis' 4.34 kN*s/m (scripts/choose_bounded_bleed.py fits it on seeds 1-3 of
    # 1 km; one 300 m road scatters by a few %); as stored (its [settings]: bleed closed) it is far stiffer
    assert physical.params.n_c == 20 and physical.params.D_b == pytest.approx(6.292e-3)
    assert "n_c = 20 clicks" in physical.label
    road = IsoRoad("B", 300, seed=2)
    d_ride = ride(bike, road, 50 / 3.6, physical, progress=False).metrics["equivalent_damping_nspm"]
    assert d_ride == pytest.approx(4340.0, rel=0.10)
    stored = damper_from_spec("physical:tfx-baseline")        # issue 27: every command rides the set's settings
    assert stored.params.n_c == 0 and not stored.setup and stored.settings == {"n_c": 0}
    d_stored = ride(bike, road, 50 / 3.6, stored, progress=False).metrics["equivalent_damping_nspm"]
    assert d_stored > 3 * d_ride
    assert damper_from_spec("physical:tfx-baseline", {"n_c": "30"}).params.n_c == 30


def test_look_up_table_is_the_pvp_of_the_physical_model(physical):
    lut = damper_from_spec("lut:tfx-baseline")
    v, F = lut.v, lut.F
    # Section 6.2.2: full-stroke sines 0.1-2.5 Hz: peak velocities 2 pi f x_max/2 = 0.0245..0.613 m/s
    # (the PVP reads each peak off a fitted parabola: within 1e-5 of the sine's peak; 1 % is loose)
    assert v.max() == pytest.approx(2 * math.pi * 2.5 * 0.039, rel=0.01)
    assert v[v > 0].min() == pytest.approx(2 * math.pi * 0.1 * 0.039, rel=0.01)
    assert np.all(F[v > 0] < 0) and np.all(np.diff(F) < 0)        # resists motion, monotone
    assert "n_c = 0 clicks" in lut.label and lut.settings == {"n_c": 0}


@pytest.mark.filterwarnings("ignore:tyre lift-off:damperlab.errors.LimitWarning")   # the same ride, not under test
def test_stroke_exceeded_is_reported(bike):
    # a class E road at 80 km/h drives the damper beyond both ends of its 78 mm stroke
    with pytest.warns(LimitWarning, match="stroke exceeded"):
        res = ride(bike, IsoRoad("E", 200, seed=1), 80 / 3.6, LinearDamper(4340.0), progress=False)
    assert res.metrics["stroke_exceeded"]
    lo, hi = res.metrics["x_range_m"]
    assert lo < 0 or hi > 0.078
    assert any(w.startswith("stroke exceeded") for w in res.warnings)


def test_static_position_outside_the_stroke_is_refused():
    # alpha_2_0 = 30 deg puts the damper 5.7 mm beyond full extension at rest
    bike = HalfBike(load_vehicle("bmw-r1200gs-adventure", {"alpha_2_0": "30 deg"}))
    with pytest.raises(DamperlabError, match="static damper compression"):
        ride(bike, IsoRoad("B", 20), 10.0, LinearDamper(4340.0), progress=False)


@pytest.mark.parametrize("spec, match", [("linear", "expected MODEL:ARG"), ("foo:1", "model 'foo' is unknown"),
                                         ("linear:abc", "linear"), ("linear:-5", ">= 0"),
                                         ("physical:no-such-damper", "no-such-damper")])
def test_bad_damper_specs(spec, match):
    with pytest.raises(DamperlabError, match=match):
        damper_from_spec(spec)


def test_bad_ride_inputs(bike):
    with pytest.raises(DamperlabError, match="speed"):
        ride(bike, IsoRoad("B", 20), -1.0, LinearDamper(1.0))
    with pytest.raises(DamperlabError, match="coupling"):
        ride(bike, IsoRoad("B", 20), 10.0, LinearDamper(1.0), coupling="twice")
    with pytest.raises(DamperlabError, match="substeps"):
        ride(bike, IsoRoad("B", 20), 10.0, LinearDamper(1.0), substeps=3)
    with pytest.raises(DamperlabError, match="iters = 0 must be an integer >= 1"):
        ride(bike, IsoRoad("B", 20), 10.0, LinearDamper(1.0), iters=0)
    # 10 km at 1.8 km/h is 20000 s of ride, 2e7 rows of 1 ms: refused before the arrays are made
    with pytest.raises(DamperlabError, match="the ride lasts 20000 s .* at most 3600000"):
        ride(bike, IsoRoad("B", 10_000), 0.5, LinearDamper(1.0))
