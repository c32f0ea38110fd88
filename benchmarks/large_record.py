"""A 10-million-row measurement through read -> filter -> cycle averaging, in bounded memory (issue 17, section 6).

Writes a CSV of N rows (default 10,000,000: t_s, x_m, F_N at 10 kHz, a 2 Hz sine of 19 mm with a
damper-like force and 8 N of noise), then, in a fresh process, reads and processes it as
`damperlab process --cycles` does and reports:

- peak traced memory (tracemalloc: numpy's allocations) above the start, and the peak RSS growth,
  each as a multiple of the size of the record's arrays (t, x, F: 24 bytes a row); the promise is < 3x;
- the wall time of each step;
- that every figure of the JSON summary is a number (no null, no NaN).

    .venv/bin/python benchmarks/large_record.py [ROWS] [--keep]
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def write_csv(path: Path, n: int) -> None:
    import numpy as np
    fs, f0, A = 10_000.0, 2.0, 0.019
    block = 1_000_000
    rng = np.random.default_rng(0)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("# damper: tfx-baseline\n# synthetic: true\n# excitation: sine 2 Hz, 19 mm\nt_s,x_m,F_N\n")
        for a in range(0, n, block):
            t = np.arange(a, min(a + block, n)) / fs
            x = A * (1 - np.cos(2 * math.pi * f0 * t))
            v = A * 2 * math.pi * f0 * np.sin(2 * math.pi * f0 * t)
            F = np.where(v > 0, -1500.0 * v, -4500.0 * v) - 190.0 + rng.normal(0, 8.0, t.size)   # 3x in rebound
            np.savetxt(fh, np.column_stack([t, x, F]), fmt=["%.5f", "%.7f", "%.3f"], delimiter=",")


def measure(path: str) -> None:
    import resource
    import tracemalloc

    import pandas  # noqa: F401  - the library's own code is not the record's memory: imported before the start
    import scipy.signal  # noqa: F401

    from damperlab.cli.common import _clean
    from damperlab.measurements.measurement import load_measurement
    from damperlab.measurements.processing import process_measurement

    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    tracemalloc.start()
    t0 = time.perf_counter()
    m = load_measurement(path)
    t1 = time.perf_counter()
    _, peak_read = tracemalloc.get_traced_memory()
    pr = process_measurement(m, average=True)
    t2 = time.perf_counter()
    summary = _clean(pr.summary())
    cur, peak = tracemalloc.get_traced_memory()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    arrays = 3 * 8 * m.t.size
    nulls = [k for k, v in summary.items() if v is None or (isinstance(v, float) and not math.isfinite(v))]
    print(json.dumps({"rows": int(m.t.size), "arrays_MB": arrays / 1e6,
                      "read_s": t1 - t0, "process_s": t2 - t1,
                      "traced_peak_read_x": peak_read / arrays, "traced_peak_x": peak / arrays,
                      "rss_growth_x": (rss - rss0) / arrays, "null_figures": nulls,
                      "n_avg": summary["n_avg"], "freq_hz": summary["freq_hz"], "cutoff_hz": summary["cutoff_hz"],
                      "warnings": summary["warnings"]}, indent=1))


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == "--measure":
        measure(sys.argv[2])
        return
    n = int(sys.argv[1]) if len(sys.argv) > 1 and sys.argv[1].isdigit() else 10_000_000
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "large.csv"
        t = time.perf_counter()
        write_csv(path, n)
        print(f"wrote {n:,} rows ({path.stat().st_size / 1e6:.0f} MB) in {time.perf_counter() - t:.1f} s", flush=True)
        subprocess.check_call([sys.executable, __file__, "--measure", str(path)], env=dict(os.environ))


if __name__ == "__main__":
    main()
