"""Rod excitations: sine, smoothed triangle, step and measured trajectories.

x is the compression measured from full extension (Fig. 4.1). Every
excitation is a small frozen object with vectorised ``position``,
``velocity`` and ``acceleration`` and a compiled form for the solvers
(:meth:`compiled`): a sine is evaluated analytically, everything else as a
piecewise cubic (scipy's CubicSpline or PPoly, breakpoints + coefficients) that
the numba kernels evaluate without Python.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numba
import numpy as np

from ._check import array_1d, number, path_like, text
from .errors import DamperlabError
from .outputs import note_input

if TYPE_CHECKING:
    from scipy.interpolate import CubicSpline, PPoly

KIND_SINE, KIND_PPOLY = 0, 1


@dataclass(frozen=True)
class Compiled:
    """The numba-evaluable form of an excitation.

    Parameters
    ----------
    kind : int
        KIND_SINE (0) or KIND_PPOLY (1).
    prm : numpy.ndarray
        Sine: [f [Hz], A [m], x_mid [m]].
    breaks : numpy.ndarray
        Piecewise-polynomial breakpoints [s] (n + 1).
    coefs : numpy.ndarray
        Piecewise-polynomial coefficients (4, n), highest power first (x in [m], t in [s]).
    """
    kind: int
    prm: np.ndarray          # sine: [f, A, x_mid]
    breaks: np.ndarray       # ppoly breakpoints (n+1)
    coefs: np.ndarray        # ppoly coefficients (4, n), highest power first


@numba.njit(cache=True, error_model="numpy")
def evaluate(kind: int, prm: np.ndarray, breaks: np.ndarray, coefs: np.ndarray, t: float,
             hint: int) -> tuple[float, float, float, int]:
    """(x, v, a, interval index) at time t; *hint* speeds up the search for monotone t.

    Parameters
    ----------
    kind : int
        KIND_SINE (0) or KIND_PPOLY (1).
    prm : numpy.ndarray
        Sine: [f [Hz], A [m], x_mid [m]].
    breaks : numpy.ndarray
        Piecewise-polynomial breakpoints [s].
    coefs : numpy.ndarray
        Piecewise-polynomial coefficients (4, n), highest power first.
    t : float
        Time [s].
    hint : int
        Interval index to start the search from (the last one, for monotone t).

    Returns
    -------
    (float, float, float, int)
        x [m], v [m/s], a [m/s^2] and the interval index.
    """
    if kind == KIND_SINE:
        w = 2.0 * math.pi * prm[0]
        s, co = math.sin(w * t), math.cos(w * t)
        return prm[2] - prm[1] * co, prm[1] * w * s, prm[1] * w * w * co, 0
    n = breaks.shape[0] - 1
    i = min(max(hint, 0), n - 1)
    while i < n - 1 and t >= breaks[i + 1]:
        i += 1
    while i > 0 and t < breaks[i]:
        i -= 1
    d = t - breaks[i]
    c3, c2, c1, c0 = coefs[0, i], coefs[1, i], coefs[2, i], coefs[3, i]
    return ((c3 * d + c2) * d + c1) * d + c0, (3.0 * c3 * d + 2.0 * c2) * d + c1, 6.0 * c3 * d + 2.0 * c2, i


@numba.njit(cache=True, error_model="numpy")
def _evaluate_many(kind, prm, breaks, coefs, t, out):
    """out[:, j] = (x, v, a) at t[j], in one compiled loop (a Python loop over evaluate costs ~1.5 us a sample)."""
    hint = 0
    for j in range(t.size):
        out[0, j], out[1, j], out[2, j], hint = evaluate(kind, prm, breaks, coefs, t[j], hint)


class Excitation:
    """Base: subclasses define duration, _spline() or a sine; the rest is shared."""
    if TYPE_CHECKING:    # a field in some subclasses, a property in others
        @property
        def duration(self) -> float: ...

        @property
        def period(self) -> float | None: ...
    else:
        period = None

    def resolved(self, x_max: float) -> Excitation:
        """The excitation with its defaults filled in for a damper of stroke *x_max*.

        Parameters
        ----------
        x_max : float
            The damper's stroke [m]; an unset mid position becomes x_max / 2.
        """
        return self

    def compiled(self) -> Compiled:
        cs = self._spline()
        return Compiled(KIND_PPOLY, np.zeros(3), np.ascontiguousarray(cs.x, dtype=float),
                        np.ascontiguousarray(cs.c, dtype=float))

    def _spline(self) -> CubicSpline:
        raise NotImplementedError

    def _eval(self, t):
        cp = self.compiled()
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((3, t.size))
        _evaluate_many(cp.kind, cp.prm, cp.breaks, cp.coefs, np.ascontiguousarray(t.ravel()), out)
        return out

    def position(self, t):
        """Rod position x(t) [m] (compression from full extension).

        Parameters
        ----------
        t : float or numpy.ndarray
            Time [s].
        """
        return self._eval(t)[0]

    def velocity(self, t):
        """Rod velocity x'(t) [m/s], positive in compression.

        Parameters
        ----------
        t : float or numpy.ndarray
            Time [s].
        """
        return self._eval(t)[1]

    def acceleration(self, t):
        """Rod acceleration x''(t) [m/s^2].

        Parameters
        ----------
        t : float or numpy.ndarray
            Time [s].
        """
        return self._eval(t)[2]

    def check_stroke(self, x_max: float, n: int = 4001) -> None:
        """Refuse an excitation that leaves 0 <= x <= x_max.

        Parameters
        ----------
        x_max : float
            Stroke of the damper [m].
        n : int
            Samples of the position checked over the duration.
        """
        t = np.linspace(0.0, self.duration, n)
        x = self.position(t)
        tol = 1e-9 * max(x_max, 1e-3)           # round-off of cos at the ends of a full-stroke sine
        if x.min() < -tol or x.max() > x_max + tol:
            bad = float(x.min()) if x.min() < -tol else float(x.max())
            raise DamperlabError(f"excitation {self.describe()}: position reaches {bad * 1e3:.3f} mm, "
                                 f"outside the stroke 0 <= x <= x_max = {x_max * 1e3:.1f} mm")

    def describe(self) -> str:
        return type(self).__name__


def _positive(name: str, value: float, func: str = "excitation") -> float:
    return number(func, name, value, positive=True)


@dataclass(frozen=True)
class Sine(Excitation):
    """x(t) = x_mid - A cos(2 pi f t): starts at rest at the extended end (BDC), as the CVP cycle of Fig. 2.5.

    x_mid None means "centre of the stroke", resolved by :meth:`resolved` once x_max is known.

    Parameters
    ----------
    freq : float
        Frequency f [Hz], > 0.
    amplitude : float
        Amplitude A [m], > 0 (a full-stroke sine has A = x_max / 2).
    x_mid : float, optional
        Mid position [m] from full extension; None: the centre of the stroke, x_max / 2.
    cycles : float
        Number of cycles, > 0 (default 1).
    """
    freq: float
    amplitude: float
    x_mid: float | None = None
    cycles: float = 1.0

    def __post_init__(self):
        _positive("freq (sine frequency, Hz)", self.freq, "Sine")
        _positive("amplitude (m)", self.amplitude, "Sine")
        _positive("cycles", self.cycles, "Sine")
        if self.x_mid is not None:
            number("Sine", "x_mid (m)", self.x_mid)

    @property
    def duration(self) -> float:
        return self.cycles / self.freq

    @property
    def period(self) -> float:
        return 1.0 / self.freq

    def resolved(self, x_max: float) -> Sine:
        return self if self.x_mid is not None else Sine(self.freq, self.amplitude, x_max / 2.0, self.cycles)

    def compiled(self) -> Compiled:
        if self.x_mid is None:
            raise DamperlabError("Sine.x_mid is unresolved; call .resolved(x_max) first")
        return Compiled(KIND_SINE, np.array([self.freq, self.amplitude, self.x_mid]), np.zeros(2), np.zeros((4, 1)))

    def describe(self) -> str:
        return f"sine {self.freq:g} Hz, amplitude {self.amplitude * 1e3:g} mm"


@dataclass(frozen=True)
class Triangle(Excitation):
    """Smoothed triangle at constant velocity (Fig. 5.2), used for the estimation of Section 5.2.

    Starts at rest at x_mid - A, accelerates with a half-cosine velocity ramp of
    duration ``ramp`` to +velocity, runs at constant speed, reverses with the same
    ramp at x_mid + A and returns; ``cycles`` full cycles.

    Parameters
    ----------
    velocity_mps : float
        Constant velocity V [m/s] between the ramps, > 0.
    amplitude : float
        Half the travel A [m], > 0.
    x_mid : float, optional
        Mid position [m] from full extension; None: the centre of the stroke.
    cycles : float
        Number of full cycles, > 0 (default 1).
    ramp : float, optional
        Duration of each half-cosine velocity ramp [s]; None: the default of the estimation (Section 5.2).
    """
    velocity_mps: float
    amplitude: float
    x_mid: float | None = None
    cycles: float = 1.0
    ramp: float | None = None

    def __post_init__(self):
        _positive("velocity_mps (triangle velocity)", self.velocity_mps, "Triangle")
        _positive("amplitude (m)", self.amplitude, "Triangle")
        _positive("cycles", self.cycles, "Triangle")
        if self.x_mid is not None:
            number("Triangle", "x_mid (m)", self.x_mid)
        if self.ramp is not None:
            _positive("ramp (s)", self.ramp, "Triangle")
            _positive("triangle ramp", self.ramp)
        if self.ramp_time * self.velocity_mps >= 2 * self.amplitude:
            raise DamperlabError(f"triangle: ramp {self.ramp_time:g} s at {self.velocity_mps:g} m/s covers more "
                                 f"than the stroke 2A = {2 * self.amplitude:g} m; use a shorter ramp or lower speed")

    @property
    def ramp_time(self) -> float:
        # default: reversal over 20 % of the stroke distance (velocity*ramp = 0.2*2A), at most 0.1 s
        return self.ramp if self.ramp is not None else min(0.1, 0.4 * self.amplitude / self.velocity_mps)

    @property
    def half_period(self) -> float:
        # two half-cosine ramps of tau/2 each lose V*tau/2 of travel against constant speed:
        # V*T2 - V*tau/2 = 2A
        return 2 * self.amplitude / self.velocity_mps + self.ramp_time / 2

    @property
    def period(self) -> float:
        return 2.0 * self.half_period

    @property
    def duration(self) -> float:
        return self.cycles * self.period

    def resolved(self, x_max: float) -> Triangle:
        if self.x_mid is not None:
            return self
        return Triangle(self.velocity_mps, self.amplitude, x_max / 2.0, self.cycles, self.ramp)

    def _velocity_analytic(self, t: np.ndarray) -> np.ndarray:
        tau, V, T2 = self.ramp_time, self.velocity_mps, self.half_period
        s = np.mod(t, 2 * T2)
        sign = np.where(s < T2, 1.0, -1.0)
        u = np.mod(s, T2)
        # half-cosine ramps of length tau/2 at both ends of each half cycle
        h = tau / 2
        prof = np.where(u < h, 0.5 * (1 - np.cos(np.pi * u / h)),
                        np.where(u > T2 - h, 0.5 * (1 - np.cos(np.pi * (T2 - u) / h)), 1.0))
        return sign * V * prof

    def _spline(self) -> CubicSpline:
        if self.x_mid is None:
            raise DamperlabError("Triangle.x_mid is unresolved; call .resolved(x_max) first")
        # knots on every reversal: there the velocity v ~ (t - t_rev)|t - t_rev| has a jump in v'', and a
        # spline knot elsewhere overshoots the stroke end by ~ dt^3 |jump| (nm); with a knot on it the
        # spline peaks at the exact end. The positions are exact (a summed trapezoid rule drifted by up to
        # 8 nm, which put full-stroke triangles outside 0 <= x <= x_max).
        T2 = self.half_period
        m = max(int(math.ceil(T2 / 2e-4)), 100)
        step = T2 / m
        n = int(math.floor(self.duration / step + 1e-6))
        t = np.arange(n + 1) * step
        if self.duration - t[-1] > 1e-6 * step:
            t = np.append(t, self.duration)
        else:
            t[-1] = self.duration
        v_ends = self._velocity_analytic(t[[0, -1]])       # exact end slopes: 0 unless cycles is fractional
        from scipy.interpolate import CubicSpline  # scipy: only the excitations that are splines need it

        return CubicSpline(t, self._position_analytic(t), bc_type=((1, v_ends[0]), (1, v_ends[1])))

    def _position_analytic(self, t: np.ndarray) -> np.ndarray:
        """x(t): the integral of :meth:`_velocity_analytic` in closed form, from x_mid - A at rest."""
        tau, V, T2 = self.ramp_time, self.velocity_mps, self.half_period
        h = tau / 2

        def travel(u):          # distance covered u seconds into a half cycle; V (T2 - h) = 2A at u = T2
            ramp = 0.5 * V * (u - h / np.pi * np.sin(np.pi * u / h))
            w = T2 - u
            tail = V * (T2 - h) - 0.5 * V * (w - h / np.pi * np.sin(np.pi * w / h))
            return np.where(u < h, ramp, np.where(u > T2 - h, tail, 0.5 * V * h + V * (u - h)))

        t = np.asarray(t, dtype=float)
        k = np.floor(t / T2)
        d = np.clip(travel(np.clip(t - k * T2, 0.0, T2)), 0.0, 2 * self.amplitude)
        assert self.x_mid is not None, "resolved() gives the mid-stroke position first"
        lo, hi = self.x_mid - self.amplitude, self.x_mid + self.amplitude
        return np.where(np.mod(k, 2) == 0, lo + d, hi - d)

    def describe(self) -> str:
        return f"triangle {self.velocity_mps:g} m/s, amplitude {self.amplitude * 1e3:g} mm"


@dataclass(frozen=True)
class Step(Excitation):
    """A step of ``height`` from x0 with a smooth (half-cosine) ramp of ``ramp`` seconds, held to ``duration``.

    Parameters
    ----------
    height : float
        Step height [m] (positive: into compression), not 0.
    x0 : float
        Start position [m] from full extension (default 0).
    ramp : float
        Duration of the half-cosine ramp [s] (default 5 ms).
    duration : float
        Length of the run [s] (default 0.5 s).
    t_start : float
        Time at which the ramp starts [s] (default 10 ms).
    """
    height: float
    x0: float = 0.0
    ramp: float = 0.005
    duration: float = 0.5
    t_start: float = 0.01

    def __post_init__(self):
        number("Step", "height (m)", self.height, nonzero=True)
        number("Step", "x0 (m)", self.x0)
        number("Step", "t_start (step start, s)", self.t_start, nonnegative=True)
        _positive("ramp (s)", self.ramp, "Step")
        _positive("duration (s)", self.duration, "Step")
        if not (math.isfinite(self.t_start) and self.t_start >= 0):
            raise DamperlabError(f"step start = {self.t_start!r} s must be a finite number >= 0")
        if self.t_start + self.ramp >= self.duration:
            raise DamperlabError(f"step: start {self.t_start:g} s + ramp {self.ramp:g} s must end before "
                                 f"the duration {self.duration:g} s")

    def resolved(self, x_max: float) -> Step:
        return self

    def _spline(self) -> PPoly:
        # constant, the half-cosine ramp (a clamped spline on the ramp alone: zero velocity at both
        # ends, no ringing into the rests, so a step from x = 0 never dips below the stroke), constant
        u = np.linspace(0.0, 1.0, 101)
        t_ramp = self.t_start + self.ramp * u
        from scipy.interpolate import CubicSpline, PPoly  # scipy: only the excitations that are splines

        ramp = CubicSpline(t_ramp, self.x0 + self.height * 0.5 * (1 - np.cos(np.pi * u)), bc_type="clamped")
        before = self.t_start > 0.0
        coefs = np.zeros((4, ramp.c.shape[1] + 1 + before))
        coefs[:, before:-1] = ramp.c
        coefs[3, 0] = self.x0
        coefs[3, -1] = self.x0 + self.height
        breaks = np.concatenate([[0.0] if before else [], t_ramp, [self.duration]])
        return PPoly(coefs, breaks)

    def describe(self) -> str:
        return f"step {self.height * 1e3:g} mm in {self.ramp * 1e3:g} ms"


@dataclass(frozen=True)
class Trajectory(Excitation):
    """An arbitrary position history x(t) (for example a measured, filtered LVDT signal).

    Parameters
    ----------
    t : numpy.ndarray
        Times [s], strictly increasing, at least 4 samples (shifted to start at 0).
    x : numpy.ndarray
        Positions [m] from full extension at *t*, finite, within the stroke.
    label : str
        Name used in messages and results (default ``"trajectory"``).
    """
    t: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    label: str = "trajectory"

    def __post_init__(self):
        text("Trajectory", "label", self.label)
        t = array_1d("Trajectory", "t (s)", self.t)
        x = array_1d("Trajectory", "x (m)", self.x)
        if t.ndim != 1 or t.shape != x.shape or t.size < 4:
            raise DamperlabError(f"{self.label}: needs at least 4 samples of t and x of equal length")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
            raise DamperlabError(f"{self.label}: t and x must be finite numbers")
        bad = np.nonzero(np.diff(t) <= 0)[0]
        if bad.size:
            raise DamperlabError(f"{self.label}: time must increase strictly; row {bad[0] + 2} has "
                                 f"t = {t[bad[0] + 1]:g} s after {t[bad[0]]:g} s")
        object.__setattr__(self, "t", t - t[0])
        object.__setattr__(self, "x", x)

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def resolved(self, x_max: float) -> Trajectory:
        return self

    def _spline(self) -> CubicSpline:
        from scipy.interpolate import CubicSpline  # scipy: only the excitations that are splines need it

        return CubicSpline(self.t, self.x, bc_type="not-a-knot")

    @classmethod
    def from_csv(cls, path: str | Path) -> Trajectory:
        """Read columns t_s and x_m (header row required) from a CSV file.

        Leading ``# key: value`` lines (the metadata of rig and synthetic files) are skipped.

        Parameters
        ----------
        path : str or Path
            The CSV file (t_s in s, x_m in m).
        """
        path = Path(path_like("Trajectory.from_csv", "path", path))
        note_input(path)
        try:
            with path.open(newline="", encoding="utf-8") as fh:
                lines = fh.read().splitlines()
        except (OSError, UnicodeDecodeError) as exc:
            raise DamperlabError(f"trajectory file {path}: cannot be read ({getattr(exc, 'strerror', None) or exc})") from None
        skip = 0
        while skip < len(lines) and lines[skip].lstrip().startswith("#"):
            skip += 1
        rows = list(csv.reader(lines[skip:]))
        if not rows:
            raise DamperlabError(f"trajectory file {path}: empty")
        header = [h.strip() for h in rows[0]]
        for col in ("t_s", "x_m"):
            if col not in header:
                raise DamperlabError(f"trajectory file {path}: missing column {col!r} (header: {', '.join(header)})")
        it, ix = header.index("t_s"), header.index("x_m")
        t, x = [], []
        for n, row in enumerate(rows[1:], start=skip + 2):
            try:
                t.append(float(row[it]))
                x.append(float(row[ix]))
            except (ValueError, IndexError):
                raise DamperlabError(f"trajectory file {path}: row {n} is not numeric in t_s/x_m") from None
        return cls(np.array(t), np.array(x), label=f"trajectory file {path}")

    def describe(self) -> str:
        return self.label


__all__ = ["Excitation", "Sine", "Triangle", "Step", "Trajectory", "Compiled", "evaluate"]
