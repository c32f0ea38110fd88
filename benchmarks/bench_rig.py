"""Virtual rig timing: one 15 s run (the issue's example: 2 Hz, 39 mm, 30 cycles, tfx-baseline n_c = 20),
against the damper model alone on the same trajectory in the same process (the rig runs the model twice:
once on the command for the valve's load, once on the actual motion), and the cost of streaming it into
an SQLite lab store. Prints ratios, since the machine is shared and noisy."""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

import damperlab as dl
from damperlab.rig import DamperDimensions, LabStore, Procedure, VirtualRig, dimensions, limits
from damperlab.rig.session import record_run


def best(fn, n=3):
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return min(out)


def main() -> None:
    p = dl.load_damper("tfx-baseline", {"n_c": 20})
    dims = DamperDimensions.from_damper(p)
    exc = dimensions.sine(2.0, 0.039, 30, dims)
    model = best(lambda: dl.simulate(p, exc))

    def rig_run():
        rig = VirtualRig(p)
        proc = Procedure(rig, p)
        from damperlab.rig.procedure import prepare
        prepare(proc, dims)
        proc.set_trajectory(exc, predict_force=False)
        proc.start()
    rig = best(rig_run)

    def stored():
        with tempfile.TemporaryDirectory() as d, LabStore(Path(d) / "lab.db", create=True) as st:
            rig_ = VirtualRig(p)
            record_run(Procedure(rig_, p), rig_, st, p, dims, exc, "bench", install=True)
    store = best(stored)
    check = best(lambda: limits.check_trajectory(exc, dims, params=p))
    d = exc.duration
    print(f"{d:g} s run: model alone {model:.3f} s ({d / model:.0f}x real time)")
    print(f"  virtual rig, procedure and run: {rig:.3f} s ({d / rig:.0f}x real time; {rig / model:.1f}x the model)")
    print(f"  the same streamed into SQLite: {store:.3f} s ({d / store:.0f}x real time; store adds {store - rig:.3f} s)")
    print(f"  preview and limit checks (force predicted with the model): {check:.3f} s ({check / model:.1f}x the model)")


if __name__ == "__main__":
    main()
