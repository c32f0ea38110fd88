"""Road profiles: ISO 8608 random roads by Besselink's method (6.19) and a speed bump.

ISO 8608 describes a road class by its displacement PSD
G_d(n) = G_d(n0) (n / n0)^-w with n0 = 0.1 cycles/m and waviness w = 2; the
class' geometric-mean G_d(n0) is tabulated below. Besselink's profile (6.19)

    z_r(i + 1) = z_r(i) + Z * rand(-1, 1),   dx = 0.01 m

is a random walk: its increments have variance Z^2/3, so its one-sided PSD is
G_d(n) = Z^2 / (6 pi^2 n^2 dx). Matching it to the class gives

    Z = sqrt(6 pi^2 G_d(n0) n0^2 dx).

The speed bump of Section 6.2.1 (Fig. 6.5 is missing from the thesis text) is
a raised-cosine bump, z = H/2 (1 - cos(2 pi s / L_b)) over 0 <= s <= L_b, with
H = 50 mm (Section 6.4) and L_b = 2 m, a common test-bump shape in vehicle
dynamics: smooth (no slope jump at its ends), so the point-contact tyre of the
model meets no kink. It starts after one second of level road at the ride's
speed, as the response of Fig. 6.11 starts near t = 1 s.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import DamperlabError

N0 = 0.1                 # cycles/m, ISO 8608 reference spatial frequency
WAVINESS = 2.0
DX = 0.01                # m, Section 6.2.1
MAX_LENGTH = 100e3       # m: 1e7 road samples (80 MB); longer roads only exhaust memory
# ISO 8608 geometric-mean displacement PSD at n0 per class, m^3 (= m^2 per cycle/m)
ISO8608_GD_N0: dict[str, float] = {c: 16e-6 * 4.0 ** i for i, c in enumerate("ABCDEFGH")}


@dataclasses.dataclass(frozen=True)
class RoadProfile:
    """A sampled road: heights z (m) every dx metres from x = 0.

    Parameters
    ----------
    name : str
        Name of the road.
    z : numpy.ndarray
        Road heights [m], every *dx* from x = 0.
    dx : float
        Spacing of the heights [m].
    """

    name: str
    z: np.ndarray
    dx: float

    @property
    def length(self) -> float:
        return (len(self.z) - 1) * self.dx

    @property
    def x(self) -> np.ndarray:
        return np.arange(len(self.z)) * self.dx


def class_level(road_class: str, n) -> np.ndarray:
    """ISO 8608 displacement PSD G_d(n) of a class (m^3) at spatial frequencies n (cycles/m).

    Parameters
    ----------
    road_class : str
        ISO 8608 class, 'A'..'H'.
    n : array_like
        Spatial frequencies [cycles/m].
    """
    return ISO8608_GD_N0[_check_class(road_class)] * (np.asarray(n, dtype=float) / N0) ** -WAVINESS


def besselink_step(road_class: str, dx: float = DX) -> float:
    """Z of (6.19) for a class: sqrt(6 pi^2 G_d(n0) n0^2 dx) (m).

    Parameters
    ----------
    road_class : str
        ISO 8608 class, 'A'..'H'.
    dx : float
        Spacing of the heights [m].
    """
    return math.sqrt(6.0 * math.pi ** 2 * ISO8608_GD_N0[_check_class(road_class)] * N0 ** 2 * dx)


def _check_class(road_class: str) -> str:
    if road_class not in ISO8608_GD_N0:
        raise DamperlabError(f"road class {road_class!r} is unknown; ISO 8608 classes are A to H")
    return road_class


@dataclasses.dataclass(frozen=True)
class IsoRoad:
    """An ISO 8608 random road of *road_class* ('A'..'H'), *length* metres, from *seed* (reproducible).

    Parameters
    ----------
    road_class : str
        ISO 8608 class, 'A'..'H'.
    length : float
        Length of the road [m].
    seed : int
        Seed of the random road.
    dx : float
        Spacing of the heights [m] (Section 6.2.1: 0.01 m).
    """

    road_class: str
    length: float = 1000.0
    seed: int = 0
    dx: float = DX

    def __post_init__(self) -> None:
        _check_class(self.road_class)
        if not (math.isfinite(self.length) and self.length >= 10.0):
            raise DamperlabError(f"road length {self.length!r} m must be at least 10 m")
        if self.length > MAX_LENGTH:
            raise DamperlabError(f"road length {self.length:g} m must be at most {MAX_LENGTH:g} m "
                                 f"({MAX_LENGTH / 1e3:g} km)")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise DamperlabError(f"road seed {self.seed!r} must be an integer >= 0")
        if not 0 < self.dx <= 0.1:
            raise DamperlabError(f"road increment dx = {self.dx!r} m must lie in (0, 0.1] m")

    @property
    def name(self) -> str:
        return f"ISO 8608 class {self.road_class}"

    def profile(self, speed: float | None = None) -> RoadProfile:
        """The road heights (6.19); *speed* is unused (a random road does not depend on it).

        Parameters
        ----------
        speed : float, optional
            Vehicle speed [m/s] (unused).
        """
        n = int(round(self.length / self.dx))
        rng = np.random.default_rng(self.seed)
        steps = besselink_step(self.road_class, self.dx) * rng.uniform(-1.0, 1.0, n)
        return RoadProfile(self.name, np.concatenate(([0.0], np.cumsum(steps))), self.dx)


@dataclasses.dataclass(frozen=True)
class SpeedBump:
    """A raised-cosine bump of *height* and *bump_length*, after *lead_time* s of level road.

    *length* is the whole road; None means lead-in + bump + 3 s of level road at the speed.

    Parameters
    ----------
    height : float
        Height of the bump [m].
    bump_length : float
        Length of the bump [m].
    lead_time : float
        Time of level road before the bump [s].
    length : float, optional
        Length of the whole road [m] (None: lead-in + bump + 3 s of level road at the speed).
    dx : float
        Spacing of the heights [m].
    """

    height: float = 0.05
    bump_length: float = 2.0
    lead_time: float = 1.0
    length: float | None = None
    dx: float = DX

    def __post_init__(self) -> None:
        if not 0 < self.height <= 0.3:
            raise DamperlabError(f"bump height {self.height!r} m must lie in (0, 0.3] m")
        if not 0 < self.bump_length <= 20:
            raise DamperlabError(f"bump length {self.bump_length!r} m must lie in (0, 20] m")
        if self.length is not None and not (math.isfinite(self.length) and 0 < self.length <= MAX_LENGTH):
            raise DamperlabError(f"road length {self.length!r} m must be a number in (0, {MAX_LENGTH:g}] m")

    @property
    def name(self) -> str:
        return f"speed bump {self.height * 1e3:g} mm x {self.bump_length:g} m"

    def profile(self, speed: float | None = None) -> RoadProfile:
        """The bump profile; the bump starts at speed * lead_time metres.

        Parameters
        ----------
        speed : float
            Vehicle speed [m/s], > 0 (it places the bump).
        """
        if speed is None or speed <= 0:
            raise DamperlabError("a speed bump needs a positive speed to place the bump in time")
        start = speed * self.lead_time
        length = self.length if self.length is not None else start + self.bump_length + 3.0 * speed
        if length < start + self.bump_length:
            raise DamperlabError(f"road length {length:g} m is shorter than the lead-in plus the bump "
                                 f"({start + self.bump_length:g} m at {speed * 3.6:g} km/h)")
        x = np.arange(int(round(length / self.dx)) + 1) * self.dx
        s = x - start
        z = np.where((s > 0) & (s < self.bump_length),
                     0.5 * self.height * (1.0 - np.cos(2.0 * np.pi * s / self.bump_length)), 0.0)
        return RoadProfile(self.name, z, self.dx)


def road_psd(profile: RoadProfile, segment_length: float = 200.0) -> tuple[np.ndarray, np.ndarray]:
    """One-sided displacement PSD (Welch, Hann, linear detrend per segment): (n cycles/m, G_d m^3).

    Parameters
    ----------
    profile : RoadProfile
        The road.
    segment_length : float
        Length of a Welch segment [m].
    """
    from scipy import signal
    nper = min(len(profile.z), int(segment_length / profile.dx))
    n, g = signal.welch(profile.z, fs=1.0 / profile.dx, window="hann", nperseg=nper, detrend="linear")
    return n[1:], g[1:]


def band_levels(profile: RoadProfile, road_class: str, n_lo: float = 0.05, n_hi: float = 5.0,
                bands_per_decade: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Band centres and the ratio (measured PSD)/(class level), averaged within each band.

    The check of a generated road against its class: ratios near 1 over n_lo..n_hi.

    Parameters
    ----------
    profile : RoadProfile
        The road.
    road_class : str
        The ISO 8608 class it should have.
    n_lo : float
        Lowest spatial frequency [cycles/m].
    n_hi : float
        Highest spatial frequency [cycles/m].
    bands_per_decade : int
        Number of bands per decade of spatial frequency.
    """
    n, g = road_psd(profile)
    edges = np.logspace(math.log10(n_lo), math.log10(n_hi), int(round(bands_per_decade * math.log10(n_hi / n_lo))) + 1)
    centres, ratios = [], []
    for lo, hi in zip(edges[:-1], edges[1:], strict=False):
        sel = (n >= lo) & (n < hi)
        if sel.sum() == 0:
            continue
        centres.append(math.sqrt(lo * hi))
        ratios.append(float(np.mean(g[sel] / class_level(road_class, n[sel]))))
    return np.array(centres), np.array(ratios)


def road_from_name(name: str, *, length: float | None = None, seed: int = 0) -> IsoRoad | SpeedBump:
    """``'A'``..``'H'`` -> :class:`IsoRoad`; ``'bump'`` -> :class:`SpeedBump` (the CLI's --road).

    Parameters
    ----------
    name : str
        ``'A'``..``'H'`` (an ISO 8608 class) or ``'bump'``.
    length : float, optional
        Length of the road [m] (None: 1000 m for a class; for the bump, lead-in + bump + 3 s of level road).
    seed : int
        Seed of a random road.
    """
    key = name.strip()
    if key.lower() == "bump":
        return SpeedBump(length=length)
    if key.upper() in ISO8608_GD_N0:
        return IsoRoad(key.upper(), 1000.0 if length is None else float(length), int(seed))
    raise DamperlabError(f"--road {name!r}: choose an ISO 8608 class A to H or 'bump'")


__all__ = ["ISO8608_GD_N0", "N0", "DX", "MAX_LENGTH", "RoadProfile", "IsoRoad", "SpeedBump", "class_level",
           "besselink_step", "road_psd", "band_levels", "road_from_name"]
