"""The damper-velocity histogram of a ride: the share of time the damper spends in each velocity bin, in
compression and in rebound, as suspension telemetry tools show it.

It tells which part of the force-velocity curve (the PVP, Fig. 2.4) a road uses: on the thesis' B road at
50 km/h the baseline (n_c = 20) spends 95 % of the time below 0.12 m/s (`damperlab ride --road B --speed 50
--damper physical:tfx-baseline --length 300`), so the low-speed (bleed) part of the curve decides the ride
(Section 6.3), while the look-up table's full-stroke sines up to 2.5 Hz reach 0.6 m/s.

The velocity is the damper's compression rate v = dx/dt (+ compression, - rebound; x from full extension,
Fig. 4.1), sampled at every vehicle step; each sample counts for one step of time. The bins are
``bin_width`` wide with an edge at v = 0, so that no bin holds both directions.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamperlabError
from ..outputs import write_columns

#: default bin width: 25 mm/s, the resolution of the common telemetry tools' shock-speed histograms
BIN_WIDTH_MPS = 0.025
#: at most this many bins per direction (a wider range widens the bins)
MAX_BINS = 200
COMPRESSION, REBOUND = "compression", "rebound"
#: the CSV's columns (SI, + compression)
COLUMNS = ("direction", "v_lo_mps", "v_hi_mps", "time_s", "time_share_frac")


@dataclasses.dataclass(frozen=True)
class VelocityHistogram:
    """Time per velocity bin. ``edges`` (m/s, signed, increasing, one of them 0), ``time_s`` per bin.

    Parameters
    ----------
    edges : numpy.ndarray
        Bin edges [m/s], signed (+ compression), increasing, one of them 0.
    time_s : numpy.ndarray
        Time spent in each bin [s].
    total_s : float
        Total time [s].
    label : str
        A name for plots and tables.
    percentiles : dict of str to float
        Median and 95th percentile of the speed per direction [m/s].
    """
    edges: np.ndarray
    time_s: np.ndarray
    total_s: float
    label: str = ""
    percentiles: dict[str, float] = dataclasses.field(default_factory=dict)

    @property
    def share(self) -> np.ndarray:
        """Fraction of the ride's time in each bin (sums to 1)."""
        return self.time_s / self.total_s

    def direction(self) -> list[str]:
        return [COMPRESSION if lo >= 0.0 else REBOUND for lo in self.edges[:-1]]

    def share_of(self, direction: str) -> float:
        """Fraction of the time spent in *direction* (v = 0 exactly counts as compression).

        Parameters
        ----------
        direction : {"compression", "rebound"}
            The stroke direction.
        """
        d = np.array(self.direction())
        return float(self.share[d == direction].sum())

    def rows(self) -> list[dict[str, Any]]:
        return [{"direction": d, "v_lo_mps": float(lo), "v_hi_mps": float(hi), "time_s": float(t),
                 "time_share_frac": float(s)}
                for d, lo, hi, t, s in zip(self.direction(), self.edges[:-1], self.edges[1:], self.time_s,
                                           self.share, strict=True) if t > 0.0]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: shares per direction, the velocity percentiles and the non-empty bins."""
        return {"bin_width_mps": float(self.edges[1] - self.edges[0]),
                "time_share_compression_frac": self.share_of(COMPRESSION),
                "time_share_rebound_frac": self.share_of(REBOUND),
                **self.percentiles, "bins": self.rows()}

    def to_frame(self) -> Any:
        """The non-empty bins as a pandas DataFrame with the CSV's columns (units in ``DataFrame.attrs``)."""
        import pandas as pd
        frame = pd.DataFrame(self.rows(), columns=list(COLUMNS))
        frame.attrs.update({"units": {"v_lo_mps": "m/s", "v_hi_mps": "m/s", "time_s": "s", "time_share_frac": "1"},
                            "label": self.label})
        return frame

    def to_csv(self, path: str | Path) -> Path:
        """A plain CSV (``pandas.read_csv(path)`` reads it as is) of the non-empty bins, columns :data:`COLUMNS`.

        Parameters
        ----------
        path : str or pathlib.Path
            The table to write, in the format its extension names (.csv, .xlsx, .mat or .parquet).
        """
        rows = self.rows()
        return write_columns(Path(path), {c: np.array([r[c] for r in rows], dtype=object) for c in COLUMNS},
                             "velocity histogram", formats={"v_lo_mps": "%.6g", "v_hi_mps": "%.6g"})


def velocity_histogram(v: np.ndarray, dt: float, *, bin_width: float = BIN_WIDTH_MPS,
                       label: str = "") -> VelocityHistogram:
    """The histogram of compression rates *v* (m/s, + compression) sampled every *dt* seconds.

    Parameters
    ----------
    v : numpy.ndarray
        Compression rate [m/s], positive in compression.
    dt : float
        Sample step [s].
    bin_width : float
        Width of a bin [m/s] (wider, in 5 mm/s steps, when the range needs too many bins).
    label : str
        A name for plots and tables.
    """
    v = np.asarray(v, dtype=float)
    if v.ndim != 1 or v.size < 2 or not np.all(np.isfinite(v)):
        raise DamperlabError("velocity histogram: needs at least two finite velocity samples")
    if not (math.isfinite(bin_width) and bin_width > 0.0):
        raise DamperlabError(f"velocity histogram: bin width {bin_width!r} m/s must be > 0")
    if not (math.isfinite(dt) and dt > 0.0):
        raise DamperlabError(f"velocity histogram: sample step {dt!r} s must be > 0")
    vmax = float(np.max(np.abs(v)))
    n = max(1, math.ceil(vmax / bin_width))         # v = +-vmax on the outer edge falls in the outer bin (clip)
    if n > MAX_BINS:                         # a wide range: fewer, wider bins (5 mm/s steps), an edge still at 0
        bin_width = math.ceil(vmax / MAX_BINS / 0.005) * 0.005
        while math.ceil(vmax / bin_width) > MAX_BINS:
            bin_width += 0.005
        n = max(1, math.ceil(vmax / bin_width))
    edges = np.arange(-n, n + 1) * bin_width
    idx = np.clip(np.searchsorted(edges, v, side="right") - 1, 0, 2 * n - 1)     # [lo, hi): v = 0 -> compression
    counts = np.bincount(idx, minlength=2 * n).astype(float)
    speed_c, speed_r = v[v >= 0.0], -v[v < 0.0]
    pct: dict[str, float] = {}
    for name, s in ((COMPRESSION, speed_c), (REBOUND, speed_r)):
        if s.size:
            pct[f"v_median_{name}_mps"] = float(np.percentile(s, 50))
            pct[f"v_p95_{name}_mps"] = float(np.percentile(s, 95))
    return VelocityHistogram(edges, counts * dt, float(v.size * dt), label, pct)


def ride_velocity_histogram(res: Any, *, bin_width: float = BIN_WIDTH_MPS) -> VelocityHistogram:
    """The histogram of a :class:`damperlab.vehicle.ride.RideResult` (its ``v_mps`` column, every vehicle step).

    Parameters
    ----------
    res : RideResult
        A ride.
    bin_width : float
        Width of a bin [m/s].
    """
    label = f"{res.road_name}, {res.speed * 3.6:.0f} km/h, {res.damper_label}"
    t = res.t
    dt = float(t[1] - t[0]) if t.size > 1 else float(res.dt)         # the spacing of the recorded samples
    return velocity_histogram(res.v, dt, bin_width=bin_width, label=label)


__all__ = ["VelocityHistogram", "velocity_histogram", "ride_velocity_histogram", "BIN_WIDTH_MPS", "COLUMNS"]
