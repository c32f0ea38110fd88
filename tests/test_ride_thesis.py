"""Tables 6.3 and 6.4, linear-damper columns: the four measures within 15 % of the thesis."""
from __future__ import annotations

import numpy as np
import pytest

from damperlab.vehicle.compare import THESIS, THESIS_D_S
from damperlab.vehicle.dampers import LinearDamper
from damperlab.vehicle.halfbike import HalfBike
from damperlab.params.vehicle import load_vehicle
from damperlab.vehicle.ride import ride
from damperlab.vehicle.roads import IsoRoad

KEYS = ("rms_sprung_acc_mps2", "rms_weighted_acc_mps2", "max_suspension_stroke_m", "rms_tyre_compression_m")
SEEDS = range(1, 6)
LENGTH = 1000.0


@pytest.mark.parametrize("road_class, kmh", [("B", 50.0), ("D", 30.0)])
# the class D road at 30 km/h lifts the tyre off for 1-2 % of some rides, as the thesis' linear tyre (6.3) allows:
# said by the ride, not under test here
@pytest.mark.filterwarnings("ignore:tyre lift-off:damperlab.errors.LimitWarning")
def test_linear_damper_reproduces_the_thesis_columns(road_class, kmh):
    # The thesis does not state its road length; 1 km roads, mean of 5 seeds. Seed-to-seed scatter
    # (measured, 6 seeds): RMS values 1-6 %, the maximum stroke 5-8 % (a maximum grows with the
    # length: 1 km gives -7 % (B) and -2 % (D) against the thesis, 2 km +1 %). Measured deviations
    # of these 5-seed means: B -1/-1/-8/-2 %, D +4/+4/-3/-7 %; the bound is 15 %.
    bike = HalfBike(load_vehicle("bmw-r1200gs-adventure"))
    damper = LinearDamper(THESIS_D_S)
    rides = [ride(bike, IsoRoad(road_class, LENGTH, s), kmh / 3.6, damper, progress=False) for s in SEEDS]
    thesis = THESIS[(road_class, kmh)]
    for key in KEYS:
        ours = float(np.mean([r.metrics[key] for r in rides]))
        assert ours == pytest.approx(thesis[key][0], rel=0.15), (key, ours, thesis[key][0])
    # the ride stays inside the stroke and reports its equivalent damping (6.21) = d_s
    for r in rides:
        assert not r.metrics["stroke_exceeded"]
        # (6.21) of a linear damper is d_s; open-ended trapezoid sums over a 72-120 s ride: < 0.5 %
        assert r.metrics["equivalent_damping_nspm"] == pytest.approx(THESIS_D_S, rel=5e-3)
