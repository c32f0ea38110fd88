"""Issue 27, section 10: the half bike's top-out and bump stops.

Without them the physical damper on an ISO class E road at 80 km/h extended more than 10 mm beyond full extension,
where its rebound chamber A_r x + V_r_dead is empty, and the ride diverged or not as rounding fell. The vehicle set
now carries end stops (damperlab.params.vehicle: k_stop, d_stop, v_stop), a progressive elastomer with Hunt-Crossley
damping acting on the travel beyond the damper's stroke [0, x_max], for every damper kind alike:

- inside the stroke they are exactly zero: a ride that stays inside is the ride without them, bit for bit;
- they are passive: over a closed cycle they do no net work beyond their damping;
- they hold the travel within the penetration at which their spring has taken the wheel-to-frame kinetic energy at
  the ride's fastest damper rate (the bound derived below), for the linear and table dampers as for the physical one
  (tests/test_honest_solvers.py).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from damperlab.errors import DamperlabError, DamperlabWarning, LimitWarning
from damperlab.params import load_damper
from damperlab.params.vehicle import DATA, STOP_DEFAULTS
from damperlab.vehicle.compare import CASES, MODELS, THESIS_D_S, bump_rides, compare
from damperlab.vehicle.dampers import LinearDamper, damper_from_spec
from damperlab.vehicle.halfbike import D_STOP, K_STOP, V_STOP, HalfBike
from damperlab.vehicle.integrators import stop_energy, stop_force, stop_penetration
from damperlab.params.vehicle import load_vehicle
from damperlab.vehicle.ride import ride
from damperlab.vehicle.roads import IsoRoad

VEHICLE = "bmw-r1200gs-adventure"
BIKE = HalfBike(load_vehicle(VEHICLE))
VC = BIKE.constants()
X_MAX = 0.078                     # m, the damper's stroke (Section 4.1)


def _bound(res) -> float:
    """The derived bound of the penetration beyond the stroke: the stops' spring energy (stop_energy) equal to the
    relative kinetic energy of the wheel and the frame at the ride's fastest damper rate, 1/2 m_eff max|x'|^2
    (m_eff = HalfBike.stop_mass, 245 kg). The main spring and the damper only take energy out while the stop is
    compressed and its damping more; the tyre's work over the few ms of contact is left out."""
    return stop_penetration(0.5 * res.bike.stop_mass() * float(np.abs(res.v).max()) ** 2, res.bike.constants())


def test_the_stops_push_back_only_beyond_the_stroke_and_never_pull():
    for x in (0.0, 1e-9, 0.04, X_MAX - 1e-9, X_MAX):
        for v in (-3.0, 0.0, 3.0):
            assert stop_force(x, v, VC, X_MAX) == 0.0            # exactly: the ride inside is the ride without
    assert stop_force(-2e-3, 0.0, VC, X_MAX) > 0.0               # top-out pulls the eyes together (as rebound)
    assert stop_force(X_MAX + 2e-3, 0.0, VC, X_MAX) < 0.0        # bump stop pushes them apart (as compression)
    d = 1e-3
    spring = VC[K_STOP] * d * (1 + (d / VC[D_STOP]) ** 2)
    assert stop_force(-d, 0.0, VC, X_MAX) == pytest.approx(spring, rel=1e-12)
    assert stop_force(X_MAX + d, 1.0, VC, X_MAX) == pytest.approx(-spring * (1 + 1.0 / VC[V_STOP]), rel=1e-12)
    # the force starts from zero at contact (continuous), and a fast separation (rate beyond v_stop) does not pull
    assert abs(stop_force(-1e-12, -5.0, VC, X_MAX)) < 1e-3
    assert stop_force(-d, 2.5 * VC[V_STOP], VC, X_MAX) == 0.0
    assert stop_force(X_MAX + d, -2.5 * VC[V_STOP], VC, X_MAX) == 0.0


def test_the_default_stops_follow_their_stated_reasons():
    v = load_vehicle(VEHICLE)
    assert (v.k_stop, v.d_stop, v.v_stop) == (STOP_DEFAULTS["k_stop"], STOP_DEFAULTS["d_stop"], STOP_DEFAULTS["v_stop"])
    assert v.sources["k_stop"].startswith("engineering choice")
    # the wheel-to-frame mass at the damper, mu / MR^2 = 21.3 kg / 0.295^2 (3 digits as documented)
    assert BIKE.stop_mass() == pytest.approx(245.0, rel=5e-3)
    # 2 m/s (the class E road at 80 km/h) is taken within 4.7 mm, inside the 10.3 mm of tfx-baseline's top-out space
    d = stop_penetration(0.5 * BIKE.stop_mass() * 2.0 ** 2, VC)
    assert d == pytest.approx(4.7e-3, rel=0.01)
    assert stop_energy(d, VC) == pytest.approx(0.5 * BIKE.stop_mass() * 4.0, rel=1e-12)
    # the wheel on the stop at its 5 mm tangent rate stays within omega * 1 ms < 1 (RK4 at the ride's step)
    k5 = v.k_stop * (1 + 3 * (5e-3 / v.d_stop) ** 2) * BIKE.motion_ratio() ** 2 + v.k_t
    assert math.sqrt(k5 / v.m_u) * 1e-3 < 1.0


def test_a_set_without_stops_gets_the_defaults_and_bad_stops_are_named(tmp_path):
    # the bundled file without its stops' lines: a vehicle set written before them
    lines = [ln for ln in (DATA / f"{VEHICLE}.toml").read_text().splitlines()
             if not ln.startswith(("k_stop", "d_stop", "v_stop"))]
    path = tmp_path / "bike.toml"
    path.write_text("\n".join(lines) + "\n")
    v = load_vehicle(path)
    assert (v.k_stop, v.d_stop, v.v_stop) == tuple(STOP_DEFAULTS.values()) and v.sources["k_stop"] == "default"
    assert load_vehicle(VEHICLE, {"k_stop": 0.0}).k_stop == 0.0              # no stops: the thesis' model
    for key, value in (("k_stop", "-1 N/mm"), ("d_stop", "0 mm"), ("v_stop", "0 m/s")):
        with pytest.raises(DamperlabError, match=key):
            load_vehicle(VEHICLE, {key: value})


@pytest.mark.parametrize("end", ["top-out", "bump"])
def test_a_stop_is_passive(end):
    # a closed cycle of the damper into the stop and back, lopsided (in fast, out slow: a second harmonic) so that no
    # symmetry of the path cancels the work; peak rate about 1.5 m/s, about 4 mm deep
    a, b, depth = 6e-3, 1.5e-3, 4e-3
    x_c = (a - depth) if end == "top-out" else X_MAX + depth - a
    sign = 1.0 if end == "top-out" else -1.0
    period = 2 * math.pi * a / 1.0
    w = 2 * math.pi / period
    t = np.linspace(0.1 * period, 1.1 * period, 400_001)
    x = x_c + sign * (a * np.cos(w * t) + b * np.sin(2 * w * t))
    v = sign * (-a * w * np.sin(w * t) + 2 * b * w * np.cos(2 * w * t))
    elastic = VC.copy()
    elastic[V_STOP] = 1e30                                        # no damping: a spring
    e_peak = float(stop_energy(max(-x.min(), x.max() - X_MAX), VC))     # stored at the deepest point

    def absorbed(vc):
        f = np.array([stop_force(xi, vi, vc, X_MAX) for xi, vi in zip(x, v, strict=True)])
        return float(np.trapezoid(-f * v, t)), f                  # the work the stop takes: -F x' (F as (4.5))
    w_spring, f_spring = absorbed(elastic)
    w_damped, f_damped = absorbed(VC)
    # the spring's work over the cycle is 0 up to the trapezoid rule's error, O(h^2) with the force's kink at contact:
    # 2.5e-11 of the stored energy at these 4e5 points (5.9e-9 at a tenth of them); the bound 1e-6 lies far above
    assert abs(w_spring) < 1e-6 * e_peak
    # with its damping the stop takes energy, exactly what its damping force does: the net work beyond it is 0
    damping = float(np.trapezoid(-(f_damped - f_spring) * v, t))
    assert w_damped > 0.1 * e_peak
    assert w_damped - damping == pytest.approx(w_spring, abs=1e-6 * e_peak)
    assert np.all(-(f_damped - f_spring) * v >= 0.0)             # and it dissipates at every instant


def _quiet_ride(bike, road, speed, damper, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DamperlabWarning)
        return ride(bike, road, speed, damper, progress=False, **kw)


@pytest.mark.parametrize("spec, coupling", [("linear:4340", "subcycled"), ("lut:tfx-baseline", "subcycled"),
                                            ("physical:tfx-baseline", "subcycled"),
                                            ("physical:tfx-baseline", "single")])
def test_a_ride_inside_the_stroke_is_the_ride_without_stops_bit_for_bit(spec, coupling):
    # the class B road at 50 km/h of Table 6.3 stays inside the stroke: the stops, whatever their constants, and no
    # stops (k_stop = 0, the thesis' model) give the same numbers to the last bit
    damper = damper_from_spec(spec)
    road = IsoRoad("B", 200.0, seed=1)
    rides = [_quiet_ride(HalfBike(load_vehicle(VEHICLE, over)), road, 50 / 3.6, damper, coupling=coupling)
             for over in ({}, {"k_stop": 0.0}, {"k_stop": 1e9, "d_stop": 1e-4, "v_stop": 1e-2})]
    base = rides[0]
    assert not base.metrics["stroke_exceeded"] and not np.any(base.F_stop)
    for other in rides[1:]:
        assert np.array_equal(base.data, other.data)


@pytest.mark.parametrize("spec", ["linear:4340", "lut:tfx-baseline"])
def test_the_stops_hold_every_damper_kind_on_the_class_e_road(spec):
    damper = damper_from_spec(spec)
    road = IsoRoad("E", 400.0, seed=0)
    with pytest.warns(LimitWarning, match=r"stroke exceeded: .*the end stops were hit, the top-out stop "
                                          r"\d+\.\d mm deep, \d+\.\d kN at most and the bump stop"):
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", "tyre lift-off", LimitWarning)
            res = ride(BIKE, road, 80 / 3.6, damper, progress=False)
    depth = max(-res.x.min(), res.x.max() - damper.x_max)
    assert 0.0 < depth < _bound(res)              # measured 64-67 % of the bound (2.9-3.1 mm against 4.3-4.8 mm)
    assert res.metrics["max_stop_force_N"] == pytest.approx(float(np.abs(res.F_stop).max()))
    # the force the eyes feel is the damper's and the stops': F_d = -(F + F_stop - F_static)
    f_static = float(res.F[0] + res.F_stop[0] + res.F_d[0])
    assert np.allclose(res.F_d, -(res.F + res.F_stop - f_static), rtol=0, atol=1e-9 * np.abs(res.F_stop).max())
    # without them (k_stop = 0) the same ride tops out by more than 10 mm: the stops are what holds it
    free = _quiet_ride(HalfBike(load_vehicle(VEHICLE, {"k_stop": 0.0})), road, 80 / 3.6, damper)
    assert -free.x.min() > 10e-3
    assert not np.any(free.F_stop)


def test_the_thesis_tables_and_the_demo_ride_inside_the_stroke_as_without_stops():
    # Tables 6.3 / 6.4 (tests/test_ride_thesis.py: linear damper, 1 km roads, seeds 1-5) and the demo's quick ride
    # programme (report/ride_section.py: the three dampers on both cases and over the speed bump) never reach
    # the stops: their numbers are those of the ride without stops (k_stop = 0, the model before the stops), to the bit
    free = HalfBike(load_vehicle(VEHICLE, {"k_stop": 0.0}))
    for cls, kmh in CASES:
        for seed in range(1, 6):
            a, b = (_quiet_ride(bike, IsoRoad(cls, 1000.0, seed), kmh / 3.6, LinearDamper(THESIS_D_S))
                    for bike in (BIKE, free))
            assert not a.metrics["stroke_exceeded"] and np.array_equal(a.data, b.data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DamperlabWarning)
        params = load_damper("tfx-baseline")
        runs = []
        for bike in (BIKE, free):
            comp = compare(bike, params, length=300.0, seeds=(1,), progress=False, d_s=THESIS_D_S)
            rides = [r for case in comp.cases for m in MODELS for r in case.rides[m]]
            runs.append(rides + list(bump_rides(bike, comp.dampers).values()))
    for a, b in zip(*runs, strict=True):
        assert not a.metrics["stroke_exceeded"] and np.array_equal(a.data, b.data)
