"""The damper-model interface: today's results through it, kernels for any model, a toy model end to end."""
from __future__ import annotations

import math
import sys
from enum import auto
from pathlib import Path

import numba
import numpy as np
import pytest

from damperlab.cli import main
from damperlab.excitation import Sine
from damperlab.models import DamperModel, FitStage, Layout, register
from damperlab.models.base import Constants
from damperlab.models.slots import Slots
from damperlab.params import load_damper
from damperlab.params.schema import Key, Schema
from damperlab.physics.reference import algorithm1
from damperlab.solve import simulate


@pytest.fixture(scope="module")
def baseline(thesis_baseline):
    """This module checks the thesis' numbers (its correlations (5.3)-(5.6)): the thesis variant by name."""
    return thesis_baseline

DATA = Path(__file__).parent / "data"


@pytest.mark.parametrize("key,name,changes,kw", [
    ("rk4_nc0", "tfx-baseline-thesis", {}, {}),
    ("rk4_nc40", "tfx-baseline-thesis", {"n_c": 40}, {}),
    ("rk4_mod_nc20", "tfx-modified-thesis", {"n_c": 20}, {}),
])
def test_section_5_4_run_is_unchanged_by_the_interface(key, name, changes, kw):
    # tests/data/section54_v0.npz holds (t, F, p_r, p_c) of these runs computed by the code before the model
    # interface (commit d8a16d7, every 10th RK4 step); the bound is 1e-9 relative on the force
    ref = np.load(DATA / "section54_v0.npz")[key]
    p = load_damper(name).replace(**changes) if changes else load_damper(name)
    exc = Sine(1.0, p.x_max / 2, cycles=2) if key != "rk4_mod_nc20" else Sine(2.0, 0.03, cycles=2)
    res = simulate(p, exc, **kw)
    d = res.data[::10]
    assert d.shape[0] == ref.shape[0]
    np.testing.assert_array_equal(d[:, 0], ref[:, 0])
    assert np.max(np.abs(d[:, 4] - ref[:, 1])) <= 1e-9 * np.max(np.abs(ref[:, 1]))
    assert np.max(np.abs(d[:, 6] - ref[:, 2])) <= 1e-9 * np.max(np.abs(ref[:, 2]))


def test_adaptive_run_is_unchanged_within_its_linear_algebra(monkeypatch):
    # the Rosenbrock kernel now solves (I - h d J) k = b by elimination instead of the explicit 2x2 inverse: the
    # same to round-off per step. Without event location (issue 14), the steps are the old ones. The bound comes
    # from the error control (rtol = 1e-3, atol = 100 Pa, the order-2(3) pair): a run on other steps differs by
    # what the control allows, about rtol of the largest force (with events, below: 1.0e-3 measured; each run is
    # 0.79e-3 from an RK4 h = 1e-5 s solution). On the same steps, round-off is carried only through the step-size
    # decisions, which err ** (-1/3) makes continuous: input changes of 1e-15..1e-12 relative (p_gas0, beta_l,
    # D_c, D_rod, x_max, rtol, atol) moved the force by at most 1.8e-7 of its largest value, and this run lies
    # 1.0e-7 (5.2e-4 N of 5185 N) from the stored one. rtol / 100 = 1e-5 separates the two: 50 times the
    # round-off spread, a hundredth of what a change of the step sequence does.
    import damperlab.solve.simulation as solve
    ref = np.load(DATA / "section54_v0.npz")["ros_nc0"]
    p = load_damper("tfx-baseline-thesis")
    monkeypatch.setattr(solve, "MAX_EVENTS", 0)
    res = simulate(p, Sine(1.0, p.x_max / 2, cycles=2), solver="rosenbrock", out_dt=1e-3)
    # issue 23: the rows between the steps now come from the Hermite only where h J is within HERMITE_LH, else from
    # the pair's own continuous extension (solver_kernels.tmpl, DENSE), so they are no longer the stored rows to
    # round-off (the kernel before that change: 1.0e-7 of the largest force; now 5.8e-4). The steps stay the old
    # ones: the same 247 accepted steps, the rows within rtol of the stored ones, and closer than the stored rows
    # to the RK4 h = 1e-5 s solution (the largest error 6.0e-4 of the largest force against 7.9e-4, NRMS 1.87e-4
    # against 2.19e-4, measured)
    assert res.steps == 247
    assert np.max(np.abs(res.F - ref[:, 1])) <= solve.DEFAULT_RTOL * np.max(np.abs(ref[:, 1]))
    fine = simulate(p, Sine(1.0, p.x_max / 2, cycles=2), dt=1e-5, out_dt=1e-3).F
    assert np.max(np.abs(res.F - fine)) < np.max(np.abs(ref[:, 1] - fine))
    assert np.sqrt(np.mean((res.F - fine) ** 2)) < np.sqrt(np.mean((ref[:, 1] - fine) ** 2))
    # with it (the default), steps end on the valve switches, so the run differs by what the error control
    # allows: both runs lie within their global error (0.79e-3 of the largest force, about rtol) of the exact
    # solution, so within 2 rtol of each other (measured 1.0e-3); bound 3 rtol
    monkeypatch.undo()
    res = simulate(p, Sine(1.0, p.x_max / 2, cycles=2), solver="rosenbrock", out_dt=1e-3)
    assert np.max(np.abs(res.F - ref[:, 1])) <= 3 * solve.DEFAULT_RTOL * np.max(np.abs(ref[:, 1]))


def test_the_compiled_model_still_ties_to_the_plain_python_algorithm_1():
    # physics/reference.py is an independent transcription of Algorithm 1: the model's compiled rhs and force
    from damperlab.models.monotube_emulsion import MODEL
    P = load_damper("tfx-baseline-thesis", {"n_c": 25})
    P = P.replace(k_s_c=MODEL.constants(P)["K_S_C"], k_s_r=MODEL.constants(P)["K_S_R"])
    c = MODEL.constants(P).array
    fn = MODEL.module
    for x, v, pr, pc in ((0.01, 0.2, 0.9e6, 1.2e6), (0.05, -0.3, 3.5e6, 1.1e6), (0.03, 0.05, 1.0e6, 1.0e6 + 5e3)):
        dr, dc, F = algorithm1(x, v, pr, pc, P)
        r = fn.rhs(x, v, pr, pc, c)
        assert r[0] == pytest.approx(dr, rel=1e-9)                  # fast-math reassociation: last bits only
        assert r[1] == pytest.approx(dc, rel=1e-9)
        assert fn.force(x, v, pr, pc, c) == pytest.approx(F, rel=1e-12)


def test_no_module_outside_a_model_reads_its_constants_by_index():
    # the 73 positional index names are gone; only models/ (and the frozen benchmark baseline) index constants
    src = Path(__file__).parents[1] / "src" / "damperlab"
    offenders = []
    for f in src.rglob("*.py"):
        if "models" in f.parts:
            continue
        text = f.read_text()
        for name in ("A_V_C", "K_S_C", "ZETA_MODE", "P_MIN]", "A_T_B"):
            if f"c[{name}" in text or f"import {name}" in text or f" {name}," in text and "monotube import" in text:
                offenders.append(f"{f.name}: {name}")
    assert not offenders


# ---------------------------------------------------------------- a toy damper type defined here

class C(Slots):
    D_S = auto()        # linear damping coefficient
    A_ROD = auto()
    V_0 = auto()        # gas volume at x = 0
    P_GAS0 = auto()
    KAPPA = auto()
    P_0 = auto()
    M_T = auto()
    G = auto()
    P_MIN = auto()


TOY_KEYS = (
    Key("d_s", "damping", "linear damping coefficient of the dashpot", lo=0),
    Key("D_rod", "length", "rod diameter", lo=0, lo_open=True),
    Key("V_gas0", "volume", "gas volume at full extension", lo=0, lo_open=True),
    Key("p_gas0", "pressure", "gas pressure at full extension, absolute", lo=0, lo_open=True),
    Key("kappa", "dimensionless", "polytropic coefficient", lo=1.0, hi=1.67),
    Key("p_0", "pressure", "ambient pressure", lo=0, lo_open=True),
    Key("m_t", "mass", "body mass", lo=0),
    Key("g", "acceleration", "gravity", lo=0),
    Key("x_max", "length", "stroke", lo=0, lo_open=True),
    Key("p_min", "pressure", "lowest gas pressure", required=False, lo=0, lo_open=True),
)
LAYOUT = Layout(C)
COLUMNS = ("t_s", "x_m", "v_mps", "a_mps2", "F_N", "F_rod_N", "p_gas_Pa", "m_gas_kg")


def build_constants(p) -> Constants:
    c = LAYOUT.new()
    c[C.D_S], c[C.A_ROD], c[C.V_0], c[C.P_GAS0] = p.d_s, math.pi * p.D_rod ** 2 / 4, p.V_gas0, p.p_gas0
    c[C.KAPPA], c[C.P_0], c[C.M_T], c[C.G], c[C.P_MIN] = p.kappa, p.p_0, p.m_t, p.g, p.p_min
    return Constants(TOY, c, LAYOUT)


@numba.njit(cache=True)
def rhs(x, v, p, c):
    # the rod enters the gas volume V = V_0 - A_rod x: polytropic, dp/dt = kappa p A_rod v / V
    return (c[C.KAPPA] * p * c[C.A_ROD] * v / (c[C.V_0] - c[C.A_ROD] * x),)


@numba.njit(cache=True)
def force(x, v, p, c):
    return -c[C.D_S] * v - (p - c[C.P_0]) * c[C.A_ROD] + c[C.M_T] * c[C.G]


@numba.njit(cache=True)
def rod_force(x, v, a, p, c):
    return force(x, v, p, c)


@numba.njit(cache=True)
def clamp(p, c):
    return (max(p, c[C.P_MIN]), 1) if p < c[C.P_MIN] else (p, 0)


@numba.njit(cache=True)
def mass(x, p, c):
    # gas "mass" in units of rho_0: (p / p_gas0)^(1/kappa) V, conserved by the polytropic law
    return (p / c[C.P_GAS0]) ** (1.0 / c[C.KAPPA]) * (c[C.V_0] - c[C.A_ROD] * x)


@numba.njit(cache=True)
def record(out, row, x, v, a, p, c):
    out[row, 1] = x
    out[row, 2] = v
    out[row, 3] = a
    out[row, 4] = force(x, v, p, c)
    out[row, 5] = rod_force(x, v, a, p, c)
    out[row, 6] = p
    out[row, 7] = mass(x, p, c)


def initial_state(const, x0):
    c = const.array
    return (c[C.P_GAS0] * (c[C.V_0] / (c[C.V_0] - c[C.A_ROD] * x0)) ** c[C.KAPPA],)


TOY = register(DamperModel(
    type="toy-dashpot", description="linear dashpot with a gas spring (a test's own type)",
    module=sys.modules[__name__], p_r=None, p_c=None,
    states=("p_gas",), state_labels=("gas pressure",), columns=COLUMNS,
    schema=Schema(TOY_KEYS, {"p_min": 1e3}), build_constants=build_constants, initial_state=initial_state,
    fit_stages={}, dt=1e-4, figure_panels=(("gas pressure [MPa]", ("p_gas_Pa",)),), settings=()))


def _toy_file(tmp_path: Path) -> Path:
    path = tmp_path / "toy.toml"
    path.write_text('''[meta]
name = "toy"
type = "toy-dashpot"
[parameters]
d_s = { value = 2000, unit = "Ns/m", source = "test" }
D_rod = { value = 16, unit = "mm", source = "test" }
V_gas0 = { value = 100, unit = "cm3", source = "test" }
p_gas0 = { value = 10, unit = "bar", source = "test" }
kappa = { value = 1.4, unit = "1", source = "test" }
p_0 = { value = 1, unit = "bar", source = "test" }
m_t = { value = 1, unit = "kg", source = "test" }
g = { value = 9.81, unit = "m/s2", source = "test" }
x_max = { value = 78, unit = "mm", source = "test" }
''')
    return path


def test_a_toy_model_defined_in_a_test_runs_through_simulate(tmp_path):
    P = load_damper(_toy_file(tmp_path))
    assert P.type == "toy-dashpot"
    res = simulate(P, Sine(1.0, 0.03, cycles=2))
    assert abs(res.mass_drift_rel) < 1e-9                           # RK4 of a smooth 1-state ODE at 1e-4 s
    # an independent solution: polytropic gas spring in closed form plus the dashpot, at every sample
    A = math.pi * 0.016 ** 2 / 4
    p = 10e5 * (100e-6 / (100e-6 - A * res.x)) ** 1.4
    F = -2000.0 * res.v - (p - 1e5) * A + 9.81
    assert np.max(np.abs(res.F - F)) < 1e-6 * np.max(np.abs(F))
    # dissipated energy per cycle of a linear dashpot: pi d_s omega A^2 (the gas spring stores, returns)
    assert res.energy_per_cycle() == pytest.approx(math.pi * 2000.0 * 2 * math.pi * 0.03 ** 2, rel=1e-3)
    ada = simulate(P, Sine(1.0, 0.03, cycles=2), solver="rosenbrock", out_dt=1e-3)
    assert ada.type == "toy-dashpot" and np.all(np.isfinite(ada.F))


def test_a_toy_model_runs_through_the_cli_simulate_and_pvp(tmp_path, capsys):
    import json
    path = _toy_file(tmp_path)
    assert main(["simulate", "--damper", str(path), "--sine", "1", "--amplitude", "0.03", "--json",
                 "--plot", str(tmp_path / "toy.png")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["type"] == "toy-dashpot" and abs(out["mass_drift_rel"]) < 1e-9
    assert (tmp_path / "toy_states.png").is_file()
    assert main(["pvp", "--damper", str(path), "--freqs", "0.5,1,2", "--amplitude", "0.03",
                 "--out", str(tmp_path / "pvp.csv")]) == 0
    import csv
    rows = list(csv.DictReader(line for line in (tmp_path / "pvp.csv").read_text().splitlines()
                               if not line.startswith("#")))
    assert len(rows) == 6                                          # 3 frequencies x 2 directions
    # at peak velocity both directions sit at mid-stroke, so the gas spring's preload cancels in the difference:
    # F_rebound - F_compression = 2 d_s v_peak for a linear dashpot (0.1 %: the last cycle's start-up remainder)
    by = {(r["freq_hz"], r["direction"]): (float(r["v_peak_mps"]), float(r["F_N"])) for r in rows}
    for f in ("0.5", "1", "2"):
        (v, Fc), (_, Fr) = by[(f, "compression")], by[(f, "rebound")]
        assert Fr - Fc == pytest.approx(2 * 2000.0 * v, rel=1e-3)
