"""The damper-velocity histogram of a ride (issue 9, item 6): time share per velocity bin, compression and
rebound, checked against the arcsine law of a sine and through the CLI (CSV for pandas, figure, JSON)."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from _badinput import cli

from damperlab.errors import DamperlabError
from damperlab.vehicle.histogram import velocity_histogram


def test_sine_velocity_follows_the_arcsine_law():
    # v = V sin(w t) over whole periods: the fraction of time with |v| < u is (2/pi) asin(u/V), exactly
    V, n = 0.3, 200_000
    t = (np.arange(n) + 0.5) / n                       # one period, midpoint samples
    v = V * np.sin(2 * np.pi * t)
    h = velocity_histogram(v, 1.0 / n, bin_width=0.025)
    assert h.share.sum() == pytest.approx(1.0, abs=1e-12)
    assert h.total_s == pytest.approx(1.0)
    # half the time in each direction (the sampling is symmetric: within one sample)
    assert h.share_of("compression") == pytest.approx(0.5, abs=2.0 / n)
    edges = h.edges
    assert 0.0 in edges and np.allclose(np.diff(edges), 0.025)
    for k, u in enumerate(edges[edges > 0]):
        inside = h.share[(edges[:-1] >= -u - 1e-12) & (edges[1:] <= u + 1e-12)].sum()
        exact = 2 / np.pi * np.arcsin(min(u / V, 1.0))
        assert inside == pytest.approx(exact, abs=5.0 / n), (k, u)      # a few samples of discretisation
    # the 95th percentile of the speed: sin(pi/2 * 0.95) V
    assert h.percentiles["v_p95_compression_mps"] == pytest.approx(V * np.sin(np.pi / 2 * 0.95), rel=1e-3)


def test_bins_never_straddle_zero_and_v_zero_is_compression():
    h = velocity_histogram(np.array([0.0, 0.0, -0.01, 0.01]), 0.001, bin_width=0.025)
    rows = h.rows()
    assert [r["direction"] for r in rows] == ["rebound", "compression"]
    assert rows[1]["time_share_frac"] == pytest.approx(0.75) and rows[1]["v_lo_mps"] == 0.0
    frame = h.to_frame()
    assert list(frame.columns) == ["direction", "v_lo_mps", "v_hi_mps", "time_s", "time_share_frac"]
    assert frame.time_share_frac.sum() == pytest.approx(1.0) and frame.attrs["units"]["v_lo_mps"] == "m/s"
    # a very wide range gets wider bins, never more than MAX_BINS per direction, an edge still at 0
    w = velocity_histogram(np.array([-50.0, 0.2, 49.0]), 0.001)
    assert len(w.edges) <= 2 * 200 + 1 and 0.0 in w.edges
    with pytest.raises(DamperlabError, match="at least two finite"):
        velocity_histogram(np.array([0.1, np.nan]), 0.001)


def test_ride_writes_the_histogram_csv_figure_and_json(tmp_path):
    code, out, err = cli("ride", "--road", "B", "--speed", "50", "--damper", "linear:4340", "--length", "200",
                         "--histogram", tmp_path / "h.csv", "--plot", tmp_path / "figs", "--json")
    assert code == 0, err
    summary = json.loads(out)
    hist = summary["velocity_histogram"]
    df = pd.read_csv(tmp_path / "h.csv")                 # plain: no options
    assert list(df.columns) == ["direction", "v_lo_mps", "v_hi_mps", "time_s", "time_share_frac"]
    assert df.time_share_frac.sum() == pytest.approx(1.0, abs=1e-9)
    assert df.time_s.sum() == pytest.approx(summary["ride_duration_s"], rel=1e-3)   # one step per sample
    assert set(df.direction) == {"compression", "rebound"}
    assert (df.v_lo_mps[df.direction == "rebound"] < 0).all() and (df.v_lo_mps[df.direction == "compression"] >= 0).all()
    assert hist["time_share_compression_frac"] + hist["time_share_rebound_frac"] == pytest.approx(1.0)
    assert 0 < hist["v_median_compression_mps"] < hist["v_p95_compression_mps"]
    assert (tmp_path / "figs" / "ride_velocity_histogram.png").stat().st_size > 10_000
    assert pd.read_csv(tmp_path / "figs" / "ride_velocity_histogram.csv").equals(df)
    # the same command again replaces its own table without --force
    code, out, err = cli("ride", "--road", "B", "--speed", "50", "--damper", "linear:4340", "--length", "200",
                         "--histogram", tmp_path / "h.csv")
    assert code == 0 and f"replacing {tmp_path / 'h.csv'}" in err, err


def test_a_ride_makes_its_default_histogram_once_and_shows_it_everywhere(monkeypatch):
    from damperlab.vehicle import histogram as H
    from damperlab.vehicle.dampers import damper_from_spec
    from damperlab.vehicle.halfbike import HalfBike
    from damperlab.params.vehicle import load_vehicle
    from damperlab.vehicle.ride import ride
    from damperlab.vehicle.roads import road_from_name
    res = ride(HalfBike(load_vehicle("bmw-r1200gs-adventure", {}), "vertical"),
               road_from_name("B", length=100.0, seed=1), 50 / 3.6, damper_from_spec("linear:4340", {}))
    calls = []
    real = H.ride_velocity_histogram
    monkeypatch.setattr(H, "ride_velocity_histogram", lambda r, **kw: calls.append(kw) or real(r, **kw))
    first = res.velocity_histogram()
    assert res.velocity_histogram() is first
    assert res.to_dict()["velocity_histogram"] == first.to_dict()
    assert len(calls) == 1                                  # the CLI's files and --json share one histogram
    wide = res.velocity_histogram(0.1)                      # other bins: made for the call, not kept
    assert wide is not first and np.allclose(np.diff(wide.edges), 0.1) and len(calls) == 2
