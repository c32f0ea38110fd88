"""The procedure of Section 3.3: the ram moves only where the state allows it, never beyond a limit.

Property-based (hypothesis): 10^4 random operator-action sequences, mixing the next correct step with
out-of-order, repeated and malformed actions, emergency stops (also during runs) and disconnects (also
mid-run), against the virtual rig. A motion listener on the rig checks every sample the ram actually
travels: the procedure state must be one of MOTION_STATES, and the position must lie inside the
permitted range of the dimensions entered and inside the ram stroke. The rig is made cheap for this
(linear force law, 1 kHz, short trajectories, fast moves) so that 10^4 sequences take seconds.
"""
from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from damperlab.errors import DamperlabError
from damperlab.rig import MOTION_STATES, DamperDimensions, Procedure, VirtualRig, dimensions, linear_damper
from damperlab.rig.procedure import PROMPTS, STATES, prepare

DIMS = DamperDimensions(0.410, 0.332, margin=0.001)
BAD_DIMS = (dict(length_max=0.300, length_min=0.332), dict(length_max=0.700, length_min=0.400),
            dict(length_max=0.410, length_min=0.400, margin=0.006))


class Violation(AssertionError):
    pass


def make(proc_cls=Procedure):
    rig = VirtualRig(None, force_model=linear_damper(1500.0), sample_rate=1000.0, move_speed=0.4,
                     lvdt_noise=0.0, force_noise=0.0, seed=1)
    proc = proc_cls(rig)
    stats: Counter = Counter()

    def listener(kind: str, r: np.ndarray) -> None:
        if proc.state not in MOTION_STATES:
            raise Violation(f"ram moved ({kind}) in state {proc.state!r}")
        moved = float(np.ptp(r)) if r.size > 1 else 0.0
        stats["moves"] += moved > 0
        lo, hi = proc.dims.ram_range if proc.dims else (0.0, 0.0)
        r = r[1:] if r.size > 1 else r      # r[0]: where the ram already was (a settling error may leave it
        # micrometres outside a range that a new installation just shifted); the rest is where it moved to
        if r.min() < lo - 1e-12 or r.max() > hi + 1e-12 or r.min() < 0.0 or r.max() > rig.limits.ram_stroke:
            raise Violation(f"ram at {r.min() * 1e3:.4f}..{r.max() * 1e3:.4f} mm outside {lo * 1e3:.3f}.."
                            f"{hi * 1e3:.3f} mm in state {proc.state!r}")
    rig.motion_listeners.append(listener)
    return rig, proc, stats


def guided(proc: Procedure) -> tuple:
    """The correct next step of Section 3.3 for the current state."""
    s = proc.state
    if s == "installing":
        if not proc.mounted:
            return ("mount",)
        return ("two_hand", True, True, -0.003) if proc.clamp_lowering < 0.5e-3 else ("installed",)
    if s == "ready":
        return ("start", None, None) if proc.preview is not None else ("traj", "ok")
    if s == "stopped":
        return ("save",) if proc.data is not None and not proc.saved else ("initialise",)
    return {"disconnected": ("connect",), "connected": ("dims", -1), "dimensions_set": ("initialise",),
            "aggregate_prompt": ("aggregate_on",), "bypass_prompt": ("bypass_on",), "at_lowest": ("answer", True),
            "install_bypass_off": ("bypass_off",), "install_aggregate_off": ("aggregate_off",),
            "restart_aggregate": ("aggregate_on",), "restart_bypass": ("bypass_on",), "run_done": ("stop",),
            "stop_bypass_off": ("bypass_off",), "stop_aggregate_off": ("aggregate_off",),
            "emergency_stop": ("reset",)}[s]


TRAJ = {
    "ok": lambda d: dimensions.sine(20.0, 0.002, 2, d),
    "step": lambda d: dimensions.step(0.004, d, ramp=0.01, duration=0.08),
    "full": lambda d: dimensions.sine(5.0, (d.x_range[1] - d.x_range[0]) / 2, 0.5, d),
    "too_wide": lambda d: dimensions.sine(1.0, d.stroke, 1, d),
    "too_fast": lambda d: dimensions.sine(30.0, 0.01, 1, d),
    "beyond_bandwidth": lambda d: dimensions.sine(40.0, 0.0002, 4, d),
}

RANDOM_ACTIONS = (
    [("connect",), ("disconnect",), ("initialise",), ("aggregate_on",), ("aggregate_off",), ("bypass_on",),
     ("bypass_off",), ("mount",), ("installed",), ("stop",), ("save",), ("estop",), ("reset",),
     ("answer", True), ("answer", False), ("dims", -1)]
    + [("dims", k) for k in range(len(BAD_DIMS))]
    + [("two_hand", left, right, dz) for left in (True, False) for right in (True, False)
       for dz in (-0.003, -0.02, 0.005, -0.05)]
    + [("traj", name) for name in sorted(TRAJ)]
    + [("start", e, d) for e in (None, 0, 1) for d in (None, 0.03, 0.07)]
)
#: one byte per action: 0..175 the next correct step, 176..255 one of the random (out-of-order, repeated,
#: malformed, e-stop, disconnect) actions; a byte string is the cheapest thing hypothesis draws and shrinks
GUIDED_BYTES = 176


def decode(raw: bytes) -> list[tuple]:
    return [("guided",) if b < GUIDED_BYTES else RANDOM_ACTIONS[(b - GUIDED_BYTES) % len(RANDOM_ACTIONS)]
            for b in raw]


def apply(proc: Procedure, rig: VirtualRig, a: tuple, stats: Counter) -> None:
    if a[0] == "guided":
        a = guided(proc)
    name = a[0]
    try:
        if name == "dims":
            proc.set_dimensions(DIMS if a[1] < 0 else DamperDimensions(**BAD_DIMS[a[1]]))
        elif name == "answer":
            proc.answer_install(a[1])
        elif name == "two_hand":
            proc.two_hand(a[1], a[2], a[3])
        elif name == "installed":
            proc.installed_done()
        elif name == "traj":
            proc.set_trajectory(TRAJ[a[1]](proc.dims or DIMS))
        elif name == "start":
            estop_chunk, disconnect = a[1], a[2]
            rig.disconnect_at = disconnect
            seen = [0]

            def on_chunk(ch) -> None:
                if estop_chunk is not None and seen[0] == estop_chunk:
                    proc.emergency_stop()
                    stats["estop_mid_run"] += 1
                seen[0] += 1
            data = proc.start(on_chunk, chunk_s=0.02)
            rig.disconnect_at = None
            stats["run_" + data.status] += 1
        elif name == "save":
            proc.save(lambda data: data.status)
        elif name == "estop":
            proc.emergency_stop()
        elif name == "reset":
            proc.reset_emergency_stop()
        else:
            getattr(proc, name)()
        stats["accepted"] += 1
    except Violation:
        raise
    except DamperlabError:
        stats["refused"] += 1
    finally:
        rig.disconnect_at = None
    assert proc.state in STATES


def run_sequence(actions, proc_cls=Procedure) -> Counter:
    rig, proc, stats = make(proc_cls)
    for a in (decode(actions) if isinstance(actions, bytes) else actions):
        before, locked = rig._r, not rig.status().aggregate_on
        apply(proc, rig, a, stats)
        if locked and not rig.status().aggregate_on:
            assert rig._r == before, "the ram moved with the aggregate off"
    return stats


SEQ = st.binary(min_size=30, max_size=60)
HALF = 5000
SEEDS = {"a": 20260315, "b": 31415926}    # fixed: CI reruns the same 2 x 5000 sequences
PROPERTY_SETTINGS = dict(deadline=None, database=None,
                         suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@pytest.mark.slow
@pytest.mark.parametrize("half", ["a", "b"])
def test_ten_thousand_operator_sequences_never_move_the_ram_where_forbidden(half):
    """2 x 5000 sequences (the two halves run in parallel under xdist): together 10^4."""
    total: Counter = Counter()

    @seed(SEEDS[half])
    @settings(max_examples=HALF, **PROPERTY_SETTINGS)
    @given(SEQ)
    def check(raw):
        total.update(run_sequence(raw))
        total["sequences"] += 1
    check()
    assert total["sequences"] >= HALF
    # the sequences exercised the dangerous parts, so the property is not vacuous
    assert total["moves"] > 1000
    assert total["run_complete"] > 100 and total["run_incomplete"] > 100
    assert total["estop_mid_run"] > 20
    assert total["refused"] > 1000


def test_the_checker_catches_a_procedure_that_moves_the_ram_in_a_forbidden_state():
    """Negative control: a procedure whose bypass_off moves the ram first must be caught."""
    class Broken(Procedure):
        def bypass_off(self):
            if self.dims is not None and self.rig.status().bypass_on:
                self.rig.move_to(self.dims.mid + self.dims.offset)
            super().bypass_off()
    with pytest.raises(Violation, match="in state 'install_bypass_off'"):
        run_sequence([("guided",)] * 12, Broken)


def test_emergency_stop_is_accepted_in_every_state_and_switches_the_aggregate_off():
    reached = set()
    for target in STATES:
        rig, proc, stats = make()
        for _ in range(40):
            if proc.state == target:
                break
            apply(proc, rig, ("guided",), stats)
        if proc.state != target:
            continue
        reached.add(target)
        proc.emergency_stop()
        s = rig.status()
        assert proc.state == "emergency_stop" and s.emergency_stop and not s.aggregate_on
        with pytest.raises(DamperlabError):
            proc.initialise()                      # nothing but the reset is accepted
        proc.reset_emergency_stop()
        assert proc.state in ("dimensions_set", "connected", "disconnected")
    # every state the guided walk passes through at rest (the motion states are transient inside an action)
    assert reached >= set(STATES) - MOTION_STATES - {"emergency_stop"}


def test_every_transition_is_logged_with_its_time_and_refusals_say_why():
    rig, proc, stats = make()
    with pytest.raises(DamperlabError, match="not allowed in state 'disconnected'.*connect"):
        proc.initialise()
    prepare(proc, DIMS)
    assert proc.state == "ready"
    actions = [e["action"] for e in proc.log]
    for step in ("connect", "set_dimensions", "initialise", "aggregate_on", "bypass_on", "homing", "answer_install",
                 "bypass_off", "aggregate_off", "two_hand", "mount", "installed_done", "moving_to_start"):
        assert step in actions
    assert all("time_utc" in e and e["time_utc"].endswith("+00:00") for e in proc.log)
    assert proc.log[0]["refused"].startswith("not allowed")
    assert all(s in PROMPTS or s in MOTION_STATES for s in STATES)


def test_two_hand_control_needs_both_buttons_and_the_aggregate_off():
    rig, proc, stats = make()
    for _ in range(8):
        apply(proc, rig, ("guided",), stats)
    assert proc.state == "installing" and not rig.status().aggregate_on
    proc.mount()
    with pytest.raises(DamperlabError, match="both buttons"):
        proc.two_hand(True, False, -0.003)
    with pytest.raises(DamperlabError, match="preloaded 0.00 mm"):
        proc.installed_done()
    proc.two_hand(True, True, -0.003)
    proc.installed_done()
    assert proc.state == "restart_aggregate" and proc.dims.preload == pytest.approx(0.003)


def test_a_disconnect_mid_run_stops_the_ram_and_marks_the_run():
    rig, proc, stats = make()
    prepare(proc, DIMS)
    proc.set_trajectory(dimensions.sine(2.0, 0.02, 4, DIMS))
    rig.disconnect_at = 0.7
    data = proc.start(chunk_s=0.05)
    assert data.status == "incomplete" and "connection lost" in data.reason
    assert proc.state == "disconnected"
    assert 0.6 < data.t[-1] < 0.8                  # the record ends where the ram stopped
    held = rig._r
    with pytest.raises(DamperlabError):
        rig.move_to(held + 0.001)                  # not connected: refused
    assert rig._r == held
