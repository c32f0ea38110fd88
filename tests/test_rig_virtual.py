"""The virtual rig (Section 3.1, Table 3.1) and the trajectory checks: bandwidth, supply limits, the
specimen's force, interlocks, and refusals that name the limit, the value and the time."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

from damperlab.errors import DamperlabError
from damperlab.excitation import Trajectory
from damperlab.params import load_damper
from damperlab.rig import (
    DamperDimensions,
    LimitError,
    Procedure,
    RigLimits,
    VirtualRig,
    dimensions,
    limits,
    linear_damper,
    programme,
)
from damperlab.rig.interface import RigError, annulus_area
from damperlab.rig.procedure import prepare
from damperlab.rig.virtual import SUBSTEPS, VALVE_BANDWIDTH_HZ, ram_loop
from damperlab.solve import simulate


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline

DIMS = DamperDimensions(0.410, 0.332)


def _gain_db(rig: VirtualRig, f: float) -> float:
    """Closed-loop |r/r_ref| of a 0.2 mm sine, feed-forward off, from the DFT at f over the last half."""
    lim, fs = rig.limits, rig.fs
    n = int(fs * 20 / f) + 1
    t = np.arange(n) / fs
    ref = 0.1 + 2e-4 * np.sin(2 * math.pi * f * t)
    out = ram_loop(ref, np.gradient(ref, 1 / fs), np.zeros(n), 0.1, fs, SUBSTEPS, rig.kp, rig.ki, 0.0,
                   lim.max_speed, lim.max_acceleration, lim.stall_force, 1 / (2 * math.pi * VALVE_BANDWIDTH_HZ),
                   0.0, 0.25)
    sel = t > t[-1] / 2
    z = np.exp(-2j * math.pi * f * t[sel])
    return 20 * math.log10(abs(np.sum((out[sel] - 0.1) * z)) / abs(np.sum((ref[sel] - 0.1) * z)))


def test_closed_loop_bandwidth_is_about_32_hz():
    rig = VirtualRig(None, feedforward=False)
    assert abs(_gain_db(rig, 1.0)) < 0.2                 # tracks slow commands
    # -3 dB crossing between 30 and 34 Hz (Section 3.1 claims 32 Hz; +-2 Hz is the resolution asked here)
    assert _gain_db(rig, 30.0) > -3.0103 > _gain_db(rig, 34.0)


def test_table_3_1_limits():
    lim = RigLimits()
    assert annulus_area() == pytest.approx(math.pi / 4 * (0.054 ** 2 - 0.045 ** 2))
    assert lim.flow_speed == pytest.approx(28.5e-3 / 60 / annulus_area())       # 0.68 m/s from the pump alone
    assert lim.max_speed == pytest.approx(0.58)                                   # the servo valves' 0.58 m/s
    f = np.array([0.1, 1.0, 10.0])
    a = lim.attainable_amplitude(f)
    assert a[0] == pytest.approx(0.125)                                           # half the 250 mm stroke
    assert a[1] == pytest.approx(0.58 / (2 * math.pi))                            # speed-limited
    assert a[2] == pytest.approx(min(0.58 / (20 * math.pi), lim.max_acceleration / (20 * math.pi) ** 2))


def test_feed_forward_tracks_and_the_speed_limit_caps_the_ram():
    errs = {}
    for ff in (True, False):
        rig = VirtualRig(None, feedforward=ff, lvdt_noise=0, force_noise=0, sample_rate=1000)
        rig.connect()
        rig.set_limits(0.0, 0.25)
        rig.switch_aggregate(True)
        rig.switch_bypass(True)
        rig.move_to(0.1)
        t = np.arange(2001) / 1000
        cmd = rig._r + 0.01 * np.sin(2 * math.pi * 5 * t)
        ch = list(rig.run_trajectory(t, cmd))
        errs[ff] = np.sqrt(np.mean((np.concatenate([c.ram for c in ch]) - cmd) ** 2))
    assert errs[True] < 0.2 * errs[False]                # feed-forward removes most of the phase lag
    # a command faster than the supply: the ram follows at no more than 0.58 m/s
    t = np.arange(1001) / 1000
    cmd = rig._r + 0.05 * np.sin(2 * math.pi * 4 * t)   # 1.26 m/s asked
    ram = np.concatenate([c.ram for c in rig.run_trajectory(t, cmd)])
    assert np.abs(np.diff(ram)).max() * 1000 <= 0.58 * 1.0001


def test_the_force_is_the_damper_model_driven_by_the_actual_ram_position():
    p = load_damper("tfx-baseline-thesis", {"n_c": 20})
    rig = VirtualRig(p, lvdt_noise=0.0, force_noise=0.0)
    proc = Procedure(rig, p)
    prepare(proc, DIMS)
    proc.set_trajectory(dimensions.sine(2.0, 0.02, 2, DIMS))
    data = proc.start()
    x = data.x
    assert np.max(np.abs(data.command - data.ram)) > 1e-5         # the ram does not follow exactly ...
    res = simulate(p, Trajectory(data.t, np.clip(x, 20e-6, p.x_max - 20e-6)))
    F_indep = np.interp(data.t, res.t, res.F)
    # ... and the force is the model's on the actual motion (same solver, same samples: round-off only)
    np.testing.assert_allclose(data.force, F_indep, rtol=0, atol=1e-6 * np.abs(F_indep).max())
    # and differs from the model on the command by the tracking error's effect
    assert np.abs(data.force - proc_force_on_command(p, data)).max() > 1.0


def proc_force_on_command(p, data):
    res = simulate(p, Trajectory(data.t, np.clip(data.command - data.dims.offset, 20e-6, p.x_max - 20e-6)))
    return np.interp(data.t, res.t, res.F)


def test_sensor_noise_has_the_documented_rms():
    rig = VirtualRig(None, force_model=linear_damper(0.0), sample_rate=2000, seed=3)
    proc = Procedure(rig)
    prepare(proc, DIMS)
    proc.set_trajectory(dimensions.step(0.002, DIMS, duration=2.0))
    d = proc.start()
    hold = d.t > 1.0
    assert np.std(d.force[hold]) == pytest.approx(8.0, rel=0.1)             # 8 N load-cell noise
    assert np.std(d.ram[hold]) == pytest.approx(2e-5, rel=0.1)               # 0.02 mm LVDT noise


def test_realtime_pacing_and_faster_than_real_time_by_default(monkeypatch):
    # by default the rig never waits for the wall clock (checked by its sleeps, not by a wall time a loaded
    # machine could exceed); paced, 0.4 s of motion takes at least 0.4 s (a lower bound: any machine is slower)
    slept: list[float] = []
    real_sleep = time.sleep
    monkeypatch.setattr(time, "sleep", lambda s: (slept.append(s), real_sleep(s))[1])
    for realtime in (False, True):
        slept.clear()
        rig = VirtualRig(None, force_model=linear_damper(), realtime=realtime)
        proc = Procedure(rig)
        prepare(proc, DIMS)
        proc.set_trajectory(dimensions.sine(5.0, 0.005, 2, DIMS))      # 0.4 s
        t0 = time.monotonic()
        proc.start(chunk_s=0.05)
        wall = time.monotonic() - t0
        if realtime:
            assert wall >= 0.38 and slept                        # paced to the wall clock
        else:
            assert not slept                                     # faster than real time: never waits


def test_interlocks_refuse_motion_and_the_ram_stays():
    rig = VirtualRig(None)
    with pytest.raises(RigError, match="not connected"):
        rig.move_to(0.05)
    rig.connect()
    with pytest.raises(RigError, match="no ram limits"):
        rig.move_to(0.05)
    rig.set_limits(0.005, 0.1)
    with pytest.raises(RigError, match="aggregate is off"):
        rig.move_to(0.05)
    rig.switch_aggregate(True)
    with pytest.raises(RigError, match="bypass valve is off"):
        rig.move_to(0.05)
    rig.switch_bypass(True)
    with pytest.raises(RigError, match="above the permitted range"):
        rig.move_to(0.2)
    rig.emergency_stop()
    assert not rig.status().aggregate_on
    with pytest.raises(RigError, match="emergency stop"):
        rig.move_to(0.05)
    assert rig._r == pytest.approx(0.010) and rig.segments == []


# ---- trajectories and their checks ------------------------------------------------------------------------
@pytest.mark.parametrize("kw, match", [
    (dict(length_max=0.30, length_min=0.332), "maximum length 300 mm is not above the minimum length 332 mm"),
    (dict(length_max=0.70, length_min=0.40), "stroke S = L_max - L_min = 300 mm is larger than the ram can travel"),
    (dict(length_max=0.41, length_min=0.40, margin=0.006), "margin 6 mm at each end leaves nothing"),
    (dict(length_max=-0.41, length_min=0.40), "L_max = -0.41 m must be a finite length > 0"),
])
def test_inconsistent_dimensions_are_refused(kw, match):
    with pytest.raises(DamperlabError, match=match):
        DamperDimensions(**kw)


@pytest.mark.parametrize("make, limit, where", [
    (lambda d: dimensions.sine(1.0, 0.040, 2, d), "damper stroke", "damper compression -1.00 mm (first at t = 0.000 s of 2.000 s) leaves the permitted 0.50..77.50 mm"),
    (lambda d: dimensions.sine(3.0, 0.030, 2, d), "ram speed", "ram speed 0.565"),
    (lambda d: dimensions.sine(40.0, 0.0001, 4, d), "bandwidth", "frequency 40 Hz"),
    (lambda d: dimensions.step(0.03, d, ramp=0.001), "ram speed", "ram speed 47.124 m/s (first at t = 0.05"),
])
def test_a_trajectory_beyond_a_limit_is_refused_naming_limit_value_and_time(make, limit, where):
    dims = DamperDimensions(0.410, 0.332, margin=0.0005, preload=0.003)
    with pytest.raises(LimitError) as info:
        limits.check_trajectory(make(dims), dims, RigLimits(servo_speed=0.55))
    assert info.value.limit == limit
    assert where in str(info.value) and "\n" not in str(info.value)


def test_the_force_limit_is_predicted_with_the_damper_model():
    closed = load_damper("tfx-baseline-thesis")                       # bleed closed: 13.9 kN at 0.49 m/s
    dims = DamperDimensions.from_damper(closed)
    with pytest.raises(LimitError, match=r"predicted damper force 13\.\d\d kN \(first at t = 0\.\d+ s of 1\.000 s\) exceeds the load cell's \+-10 kN") as info:
        limits.check_trajectory(dimensions.sine(2.0, 0.039, 2, dims), dims, params=closed)
    assert info.value.limit == "force"
    pv = limits.check_trajectory(dimensions.sine(2.0, 0.039, 2, dims), dims, params=load_damper("tfx-baseline-thesis", {"n_c": 20}))
    assert dict((c[0], c[1]) for c in pv.checks)["force"] == pytest.approx(4.88, abs=0.05)    # kN


def test_programme_toml_and_the_bundled_example(tmp_path):
    from pathlib import Path
    prog = programme.load_programme(Path(__file__).parents[1] / "examples" / "programme-pvp-5.2.toml")
    assert len(prog.speeds) == 8 and prog.cycles == 30 and prog.n_c == (0, 5, 10, 15, 20, 25, 30, 35, 40)
    dims = DamperDimensions.from_damper(load_damper("tfx-baseline-thesis"), **{k: v for k, v in prog.dimensions.items()})
    runs = prog.runs(dims)
    assert len(runs) == 72
    v = [2 * math.pi * r.excitation.freq * r.excitation.amplitude for r in runs[:8]]
    np.testing.assert_allclose(v, prog.speeds)
    bad = tmp_path / "bad.toml"
    bad.write_text('[programme]\nspeeds = [0.1]\namplitude = "10 mm"\ncycle = 3\n')
    with pytest.raises(DamperlabError, match="key 'cycle' is unknown"):
        programme.load_programme(bad)
