"""Excitations: analytic values, compiled evaluation, stroke limits, trajectory files."""
import math

import numpy as np
import pytest

from damperlab.cli import main
from damperlab.errors import DamperlabError
from damperlab.excitation import Sine, Step, Trajectory, Triangle


def test_sine_starts_at_rest_at_bdc_and_matches_the_formula():
    s = Sine(2.0, 0.03, x_mid=0.039, cycles=1.5)
    t = np.linspace(0, s.duration, 301)
    w = 2 * math.pi * 2.0
    assert np.allclose(s.position(t), 0.039 - 0.03 * np.cos(w * t), atol=1e-15)
    assert np.allclose(s.velocity(t), 0.03 * w * np.sin(w * t), atol=1e-13)
    assert np.allclose(s.acceleration(t), 0.03 * w * w * np.cos(w * t), atol=1e-11)
    assert s.velocity(0.0)[0] == 0.0 and s.position(0.0)[0] == pytest.approx(0.009)
    assert Sine(1.0, 0.02).resolved(0.078).x_mid == pytest.approx(0.039)   # default mid-stroke


def test_triangle_runs_at_constant_velocity_between_smooth_reversals():
    tri = Triangle(0.2, 0.03, cycles=2).resolved(0.078)
    t = np.linspace(0, tri.duration, 20001)
    x, v = tri.position(t), tri.velocity(t)
    assert x.min() == pytest.approx(0.009, abs=1e-6) and x.max() == pytest.approx(0.069, abs=1e-6)
    plateau = np.abs(np.abs(v) - 0.2) < 1e-3
    assert plateau.mean() > 0.6                     # most of the cycle at the set speed
    assert np.max(np.abs(v)) == pytest.approx(0.2, rel=1e-3)
    assert abs(v[0]) < 1e-6 and np.all(np.isfinite(tri.acceleration(t)))
    with pytest.raises(DamperlabError, match="ramp"):
        Triangle(1.0, 0.01, ramp=0.05)


def test_step_reaches_its_height_smoothly():
    st = Step(0.02, x0=0.01, ramp=0.005, duration=0.2)
    assert st.position(0.0)[0] == pytest.approx(0.01, abs=1e-12)
    assert st.position(0.2)[0] == pytest.approx(0.03, abs=1e-9)
    t = np.linspace(0, 0.2, 4001)
    v = st.velocity(t)
    # half-cosine ramp: peak velocity pi/2 * h / ramp
    assert v.max() == pytest.approx(math.pi / 2 * 0.02 / 0.005, rel=2e-3)


def test_trajectory_file_and_its_errors(tmp_path, capsys):
    t = np.linspace(0, 1, 201)
    x = 0.039 - 0.02 * np.cos(2 * np.pi * t)
    good = tmp_path / "traj.csv"
    good.write_text("t_s,x_m\n" + "\n".join(f"{a},{b}" for a, b in zip(t, x)))
    tr = Trajectory.from_csv(good)
    assert np.allclose(tr.position(t), x, atol=1e-12)         # the spline interpolates the samples
    assert tr.velocity([0.25])[0] == pytest.approx(0.02 * 2 * np.pi, rel=1e-4)
    assert main(["simulate", "--damper", "tfx-baseline", "--trajectory", str(good), "--json"]) == 0
    capsys.readouterr()
    cases = {"missing": "t_s,pos\n0,0\n", "nonnumeric": "t_s,x_m\n0,0\n0.1,abc\n0.2,0\n0.3,0\n0.4,0\n",
             "backwards": "t_s,x_m\n0,0\n0.2,0\n0.1,0\n0.3,0\n0.4,0\n"}
    needles = {"missing": "missing column 'x_m'", "nonnumeric": "row 3", "backwards": "row 3"}
    for name, text in cases.items():
        p = tmp_path / f"{name}.csv"
        p.write_text(text)
        assert main(["simulate", "--damper", "tfx-baseline", "--trajectory", str(p)]) == 2
        err = capsys.readouterr().err
        assert needles[name] in err and err.count("\n") == 1, err
    out = tmp_path / "outside.csv"
    out.write_text("t_s,x_m\n" + "\n".join(f"{a},{b + 0.05}" for a, b in zip(t, x)))
    assert main(["simulate", "--damper", "tfx-baseline", "--trajectory", str(out)]) == 2
    assert "outside the damper's stroke" in capsys.readouterr().err


def test_rk4_sine_rotation_matches_closed_form(baseline):
    """The RK4 kernel advances a sine by rotations (kernels.SINE_RESYNC); over 3 s = 30000 steps the
    recorded motion equals x_mid - A cos(wt), v = A w sin(wt) to round-off (1e-12 m, 1e-10 m/s:
    some hundred ulps of the 39 mm amplitude, far below the RK4 error)."""
    from damperlab.solve import simulate
    exc = Sine(2.0, 0.03, cycles=6)
    res = simulate(baseline, exc, dt=1e-4, out_dt=1e-4)
    w = 2 * np.pi * 2.0
    x_mid = baseline.x_max / 2
    np.testing.assert_allclose(res.x, x_mid - 0.03 * np.cos(w * res.t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.v, 0.03 * w * np.sin(w * res.t), rtol=0, atol=1e-10)


@pytest.mark.parametrize("height,x0", [(0.02, 0.0), (-0.03, 0.03)])
def test_step_to_or_from_full_extension_stays_in_the_stroke(height, x0, tmp_path, capsys):
    """A step that starts or ends at x = 0 (the CLI's default --x0) must not ring below the stroke:
    the rests are exact constants and only the ramp is a spline (a global spline dipped to -1.5 um)."""
    st = Step(height, x0=x0)
    t = np.linspace(0, st.duration, 100001)
    x = st.position(t)
    u = np.clip((t - st.t_start) / st.ramp, 0.0, 1.0)
    exact = x0 + height * 0.5 * (1 - np.cos(np.pi * u))
    assert x.min() >= 0.0 and x.max() <= max(x0, x0 + height)
    # 101-node clamped spline of the half-cosine: error ~ (ramp/100)^4 x'''' / 384 ~ 1e-11 m (measured 2.5e-11)
    assert np.max(np.abs(x - exact)) < 1e-9
    assert np.all(x[t < st.t_start] == x0) and np.all(x[t > st.t_start + st.ramp] == x0 + height)
    out = tmp_path / "step.csv"
    assert main(["simulate", "--damper", "tfx-baseline", "--step", f"{height}", "--x0", f"{x0}",
                 "--out", str(out)]) == 0
    capsys.readouterr()
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert data["x_m"][0] == x0 and data["x_m"][-1] == pytest.approx(x0 + height, abs=1e-15)
    with pytest.raises(DamperlabError, match="step start"):
        Step(0.01, t_start=-0.01)


@pytest.mark.parametrize("speed,cycles", [(0.22, 2), (0.33, 1), (0.2, 3), (0.07, 1.3)])
def test_full_stroke_triangle_stays_in_the_stroke_and_integrates_its_velocity(speed, cycles, capsys):
    """The default CLI triangle spans the full stroke, 0..x_max exactly. A summed trapezoid rule of the
    velocity drifted by up to 8 nm and had 0.22 and 0.33 m/s refused as 'outside the stroke'."""
    from scipy.integrate import quad
    x_max = 0.078
    tri = Triangle(speed, x_max / 2, cycles=cycles).resolved(x_max)
    t = np.linspace(0, tri.duration, 100001)
    x = tri.position(t)
    assert x.min() >= -1e-18 and x.max() <= x_max + 1e-18      # round-off of the cubic at a knot only
    # independent: x(t) = x_mid - A + integral of the velocity profile, by adaptive quadrature with the
    # ramp ends as break points; the spline's error is ~ dt^3 |jump of x'''| ~ 1e-9 m at the ramp ends
    tau, T2 = tri.ramp_time, tri.half_period
    breaks = sorted({b for k in range(int(2 * cycles) + 1) for b in (k * T2, k * T2 + tau / 2, (k + 1) * T2 - tau / 2)
                     if 0 < b < tri.duration})
    for tq in np.linspace(0, tri.duration, 9)[1:]:
        pts = [b for b in breaks if b < tq]
        ref = quad(lambda s: tri._velocity_analytic(np.array([s]))[0], 0.0, tq, points=pts or None,
                   limit=200, epsabs=1e-13)[0]
        assert tri.position(tq)[0] == pytest.approx(ref, abs=3e-9)
    assert np.max(np.abs(tri.velocity(t) - tri._velocity_analytic(t))) < 1e-4 * speed   # measured 3e-5
    assert main(["simulate", "--damper", "tfx-baseline", "--triangle", f"{speed}", "--cycles", f"{cycles}"]) == 0
    capsys.readouterr()


def test_trajectory_skips_metadata_lines_and_refuses_binary(tmp_path, capsys):
    """Rig and synthetic files start with '# key: value' lines; a non-text file is one clear line."""
    t = np.linspace(0, 0.5, 51)
    x = 0.03 + 0.01 * np.sin(2 * np.pi * t)
    p = tmp_path / "meta.csv"
    p.write_text("# synthetic: True\n# damper: tfx-baseline\nt_s,x_m,F_N\n"
                 + "\n".join(f"{a},{b},0" for a, b in zip(t, x)) + "\n")
    tr = Trajectory.from_csv(p)
    assert np.allclose(tr.position(t), x, atol=1e-15)          # the spline passes through the samples
    p.write_text("# a: b\nt_s,x_m\n0,0.01\n0.1,0.01\n0.2,abc\n")
    with pytest.raises(DamperlabError, match="row 5 is not numeric"):     # line numbers count the metadata
        Trajectory.from_csv(p)
    b = tmp_path / "bin.csv"
    b.write_bytes(b"\xff\xfe\x00\x01")
    assert main(["simulate", "--damper", "tfx-baseline", "--trajectory", str(b)]) == 2
    err = capsys.readouterr().err
    assert "cannot be read" in err and err.count("\n") == 1
