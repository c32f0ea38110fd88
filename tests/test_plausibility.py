"""Is a damper set physical? The plausibility checks of issue 23 (items 5 and 6): their measures on analytic curves,
and their verdicts on the thesis' sets, which the issue keeps exactly as they are."""
from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

import damperlab as dl
from damperlab.analysis.plausibility import check_set, power_exponent, slope_ratio

V = np.array([0.01, 0.02, 0.04, 0.05, 0.4, 0.7, 1.0])


@pytest.mark.parametrize("n", [1.0, 1.5, 2.0])
def test_the_power_exponent_of_a_power_law(n):
    # exact for F = c v^n (a straight line in log-log): to round-off
    v = np.array([0.01, 0.02, 0.04])
    assert power_exponent(v, 300.0 * v ** n) == pytest.approx(n, abs=1e-12)


def test_the_slope_ratio_sees_slopes_not_offsets():
    # linear: ratio 1; a preload offset (a constant added) changes no slope: still 1, where F(0.6)/F(0.3) < 2 would
    # have called it digressive; a knee (steep to 0.05 m/s, flat above 0.4): 0.1; quadratic: progressive
    assert slope_ratio(V, 2000.0 * V) == pytest.approx(1.0, rel=1e-12)
    assert slope_ratio(V, 3600.0 + 2000.0 * V) == pytest.approx(1.0, rel=1e-12)
    knee = np.where(V <= 0.05, 20000.0 * V, 1000.0 + 2000.0 * V)
    assert slope_ratio(V, knee) == pytest.approx(0.1, rel=1e-12)
    quad = 5000.0 * V ** 2
    # the fitted slopes of 5000 v^2: 5000 (0.01 + 0.05) over [0.01..0.05] points, and 5000 (0.4 + 1.0) above 0.4
    lo = np.polyfit(V[:4], quad[:4], 1)[0]
    hi = np.polyfit(V[4:], quad[4:], 1)[0]
    assert slope_ratio(V, quad) == pytest.approx(hi / lo, rel=1e-12) and slope_ratio(V, quad) > 10


@pytest.fixture(scope="module")
def thesis_checks():
    return {c.name: c for c in check_set(dl.load_damper("tfx-baseline-thesis"))}


def test_the_thesis_set_fails_where_issue_23_found_it_unphysical(thesis_checks):
    c = thesis_checks
    assert list(c) == ["force_1mps", "chambers_50kPa", "shims_below_yield", "cd_max", "digressive", "laminar_bleed",
                       "no_lock", "mass_kept", "adjuster_n_c"]
    # the thesis-correlation piston at 1 m/s: tens of kN (the issue: 53.6 kN on the types that inherit it) and an
    # effective Cd of about 25; the rebound chamber drawn towards the vapour pressure; 5 GPa at the clamp
    assert not c["force_1mps"].passed and 40 < c["force_1mps"].figure < 70              # kN
    assert not c["cd_max"].passed and 15 < c["cd_max"].figure < 40
    assert not c["chambers_50kPa"].passed and c["chambers_50kPa"].figure < 50           # kPa
    assert not c["shims_below_yield"].passed and c["shims_below_yield"].figure > 1.3    # GPa
    # its valves carry no preload: it does not lock; the emulsion's void model keeps the mass
    assert c["no_lock"].passed and c["mass_kept"].passed
    # its needle: firm far above soft at 0.05 m/s, but the upper quarters act by about 1 % (the issue's finding
    # on the representative set: the upper half of the range does nothing)
    assert not c["adjuster_n_c"].passed and c["adjuster_n_c"].figure > 2
    assert float(re.search(r"least ([\d.e-]+) %", c["adjuster_n_c"].rule).group(1)) < 2
    assert all(math.isfinite(x.figure) and x.rule for x in c.values())
    assert all(set(x.to_dict()) == {"name", "passed", "figure", "unit", "rule", "detail"} for x in c.values())


def test_an_adjuster_whose_range_does_nothing_fails():
    # the remote reservoir's high-speed compression blow-off does nothing over parts of its range at 0.05 m/s
    # (issue 23: "parts of the remote reservoir's adjuster ranges do nothing"): the quarter check sees it
    from damperlab.analysis.plausibility import _adjuster_checks
    p = dl.load_damper("remote-reservoir-representative")
    hsc = _adjuster_checks(p, keys=("n_hsc",))
    assert [c.name for c in hsc] == ["adjuster_n_hsc"] and not hsc[0].passed and "least 0 %" in hsc[0].rule


def test_params_check_prints_the_table_and_exits_4_when_a_check_fails(capsys):
    from damperlab.cli import main
    assert main(["params", "check", "tfx-baseline-thesis", "--json"]) == 4
    out = json.loads(capsys.readouterr().out)
    assert out["damper"] == "tfx-baseline-thesis" and out["passed"] is False
    assert [c["name"] for c in out["checks"]][:2] == ["force_1mps", "chambers_50kPa"]
    assert main(["params", "check", "no-such-set"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no-such-set" in err
