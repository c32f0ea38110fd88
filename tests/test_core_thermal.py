"""Temperature (issue 11): Walther / ASTM D341, the lumped thermal model and its energy balance."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from damperlab.physics.temperature import params_at, walther_constants, walther_viscosity
from damperlab.solve.thermal import thermal_run


def test_walther_against_a_real_oils_table():
    # ISO VG 32 mineral hydraulic oil of viscosity index 100 (ASTM D2270 tables): 32.0 cSt at 40 degC and
    # 5.43 cSt at 100 degC. Through these two points D341 must return them and give, independently
    # re-derived here from log10(log10(nu + 0.7)) = A - B log10(T), the value at 20 degC.
    nu40, nu100 = 32.0e-6, 5.43e-6
    assert walther_viscosity(40.0, nu40, 40.0, nu100, 100.0) == pytest.approx(nu40, rel=1e-9)
    assert walther_viscosity(100.0, nu40, 40.0, nu100, 100.0) == pytest.approx(nu100, rel=1e-9)
    z1, z2 = math.log10(math.log10(32.7)), math.log10(math.log10(6.13))
    b = (z1 - z2) / (math.log10(373.15) - math.log10(313.15))
    a = z1 + b * math.log10(313.15)
    assert walther_constants(nu40, 40.0, nu100, 100.0) == pytest.approx((a, b), rel=1e-12)
    nu20 = 10 ** (10 ** (a - b * math.log10(293.15))) - 0.7
    assert walther_viscosity(20.0, nu40, 40.0, nu100, 100.0) * 1e6 == pytest.approx(nu20, rel=1e-9)
    assert 70.0 < nu20 < 100.0
    # a real oil's third tabulated point: Shell Tellus S2 M 32 (data sheet: 338 mm2/s at 0 degC, 32 at 40 degC,
    # 5.4 at 100 degC). D341 through the 40/100 degC points predicts 0 degC within the chart's few percent
    # (measured: 336.0 mm2/s, -0.6 %)
    assert walther_viscosity(0.0, 32.0e-6, 40.0, 5.4e-6, 100.0) * 1e6 == pytest.approx(338.0, rel=0.03)


def test_params_at_temperature(baseline):
    hot = params_at(baseline, 80.0)
    ref = params_at(baseline, baseline.T_ref_C)
    assert ref.rho_l0 == pytest.approx(baseline.rho_l0, rel=1e-12)
    assert ref.p_gas0 == pytest.approx(baseline.p_gas0, rel=1e-12)
    assert hot.mu < 0.4 * ref.mu                       # thin when hot
    assert hot.rho_l0 == pytest.approx(baseline.rho_l0 * (1 - 6.5e-4 * 50), rel=1e-12)
    assert hot.p_gas0 == pytest.approx(baseline.p_gas0 * 353.15 / 303.15, rel=1e-12)   # isochoric charge


def test_energy_balance_and_warm_up(baseline):
    p = baseline.replace(n_c=10.0)
    run = thermal_run(p, 2.0, 0.035, 6)
    # stored heat + heat lost = dissipated energy (RK4 of the lumped equation vs trapezoid quadratures)
    assert abs(run.balance_error()) < 1e-6
    assert run.E_stored_J == pytest.approx(p.C_th * (run.temperature_end_C - run.temperature_start_C), rel=1e-12)
    assert run.temperature_end_C > run.temperature_start_C + 1.0
    # the dissipated heat (sum of dp Q) equals the mechanical work -closed integral F dx of each cycle, an
    # independent evaluation, to the 0.5 % the start from rest and the stored compression energy leave
    for c in run.cycles:
        assert c.energy_J == pytest.approx(c.work_J, rel=5e-3)
    # warmer oil: thinner, so the laminar share of the losses falls and the peak forces drop
    assert run.cycles[-1].F_max_N < run.cycles[0].F_max_N
    t = run.t
    assert np.all(np.diff(t) > 0) and t[-1] == pytest.approx(3.0, rel=1e-9)


def test_simulate_thermal_cli(tmp_path, capsys):
    from damperlab.cli import main
    csv_path, png = tmp_path / "th.csv", tmp_path / "th.png"
    assert main(["simulate", "--damper", "tfx-baseline", "--sine", "2", "--cycles", "4", "--thermal",
                 "--json", "--thermal-out", str(csv_path), "--thermal-plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["temperature_end_C"] > out["temperature_start_C"] == 20.0
    assert abs(out["energy_balance_rel"]) < 1e-6
    assert len(csv_path.read_text().splitlines()) == 5 and png.stat().st_size > 10_000
    assert main(["simulate", "--damper", "tfx-baseline", "--triangle", "0.1", "--thermal"]) == 2


def test_a_thermal_run_beyond_the_oil_models_range_warns_naming_the_range_and_its_source(baseline):
    import warnings

    from damperlab.errors import TemperatureWarning
    from damperlab.physics.temperature import NU_MIN_WALTHER, oil_temperature_range
    # the range ends where Walther's viscosity of the set's oil (15.9 cSt at 40 degC, 3.9 at 100 degC) falls to
    # ASTM D341's 2 cSt: independently, nu(T_hi) is 2 cSt to round-off, and 149.0 degC (measured 148.99)
    lo, hi = oil_temperature_range(baseline)
    assert lo == -math.inf and hi == pytest.approx(148.99, abs=0.01)
    assert walther_viscosity(hi, baseline.nu_1, baseline.T_1_C, baseline.nu_2, baseline.T_2_C) == pytest.approx(
        NU_MIN_WALTHER, rel=1e-9)
    # issue 23: a run at 161 degC oil warned of nothing; now it names the range, its source and the viscosity
    with pytest.warns(TemperatureWarning, match=r"161\.\d degC, beyond the oil model's range \(up to 149\.0 degC.*"
                                                r"15\.9 mm\^2/s at 40 degC.*ASTM D341.*1\.76 mm\^2/s"):
        run = thermal_run(baseline, 2.0, 0.01, 1, T_start_C=161.0)
    assert len(run.warnings) == 1 and "ASTM D341" in run.warnings[0]
    # within the range: no such warning
    with warnings.catch_warnings():
        warnings.simplefilter("error", TemperatureWarning)
        assert thermal_run(baseline, 2.0, 0.01, 1, T_start_C=140.0).warnings == ()
