"""Production-test timing (issue 26): a batch of 100 synthetic parts at the 4 OEM speeds (400 runs) judged with
its report (results CSV/xlsx/JSON, HTML, the PDF with a sheet per part) through ``damperlab qa``, with 1 and 2
worker processes. The target: at most 2 minutes on 2 cores. Generating the batch (the synthetic dyno) is not
timed: it stands for the rig.

    PYTHONPATH=src python benchmarks/bench_qa.py [N_PARTS]
"""
from __future__ import annotations

import contextlib
import io
import os
import sys
import tempfile
import time
from pathlib import Path

from damperlab.cli import main as cli
from damperlab.params import load_damper
from damperlab.qa import synthetic as S
from damperlab.qa.spec import spec_from_pvp

VELOCITIES = (0.131, 0.262, 0.524, 1.047)
AMPLITUDE = 0.025


def run(n_parts: int = 100) -> None:
    p = S.stiffness_form(load_damper("tfx-baseline"))
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        t0 = time.perf_counter()
        S.write_batch(root / "batch", p, VELOCITIES, AMPLITUDE,
                      overrides=S.scattered(p, n_parts, stack_sd=0.12, bleed_sd=0.05))
        gen = time.perf_counter() - t0
        pts = S.design_points(p, VELOCITIES, AMPLITUDE)
        spec = spec_from_pvp("bench", AMPLITUDE, [(str(q.direction), v, q.F_N) for q, v in
                                                  zip(pts, [v for v in VELOCITIES for _ in (0, 1)], strict=True)],
                             tol_rebound=0.06, tol_compression=0.15)
        (root / "spec.toml").write_text(spec.to_toml())
        print(f"{n_parts} parts x {len(VELOCITIES)} speeds = {n_parts * len(VELOCITIES)} runs generated in "
              f"{gen:.1f} s (not timed below); {os.cpu_count()} CPUs seen")
        for workers in (1, 2):
            t0 = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()):
                code = cli(["qa", str(root / "spec.toml"), str(root / "batch"), "--out", str(root / f"out{workers}"),
                            "--workers", str(workers)])
            dt = time.perf_counter() - t0
            assert code == 0
            pdf = (root / f"out{workers}" / "report.pdf").stat().st_size / 1e6
            print(f"damperlab qa, {workers} worker(s): {dt:.1f} s for {n_parts} parts judged with the report "
                  f"(PDF {pdf:.1f} MB); target <= 120 s on 2 cores")


if __name__ == "__main__":
    run(int(sys.argv[1]) if len(sys.argv) > 1 else 100)
