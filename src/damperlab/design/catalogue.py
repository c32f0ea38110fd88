"""Shim catalogues: the shims a workshop has in stock (diameter, thickness, count), for inverse design.

A catalogue is a TOML file with ``[[shim]]`` entries ``diameter_mm``, ``thickness_mm`` and ``count`` (and
optional ``E``, ``nu`` of the steel); damperlab bundles a representative one (``data/shims.toml``, 155 sizes).
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

from ..conventions import Direction
from ..errors import DamperlabError
from ..params.tomlfile import read_toml

BUNDLED = Path(__file__).parent / "data" / "shims.toml"


@dataclasses.dataclass(frozen=True)
class Catalogue:
    """Sizes in stock: (diameter [m], thickness [m]) -> count.

    Parameters
    ----------
    stock : dict of (float, float) to int
        Shims in stock: (diameter [m], thickness [m]) -> count.
    label : str
        Name of the catalogue, for messages.
    """
    stock: dict[tuple[float, float], int]
    label: str = "catalogue"

    @property
    def diameters(self) -> list[float]:
        return sorted({d for d, _ in self.stock})

    def thicknesses(self, diameter: float) -> list[float]:
        """The thicknesses [m] in stock at *diameter*, sorted.

        Parameters
        ----------
        diameter : float
            Shim diameter [m].
        """
        return sorted(t for d, t in self.stock if math.isclose(d, diameter, rel_tol=1e-9))

    def count(self, diameter: float, thickness: float) -> int:
        """The number of shims in stock of one size (0 when none).

        Parameters
        ----------
        diameter : float
            Shim diameter [m].
        thickness : float
            Shim thickness [m].
        """
        for (d, t), n in self.stock.items():
            if math.isclose(d, diameter, rel_tol=1e-9) and math.isclose(t, thickness, rel_tol=1e-9):
                return n
        return 0


def load_catalogue(path: str | Path | None = None) -> Catalogue:
    """Read a catalogue (default: the bundled one); one-line :class:`DamperlabError` on bad input.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        A catalogue TOML with ``[[shim]]`` entries ``diameter_mm``, ``thickness_mm``, ``count`` (None: the bundled
        one).
    """
    p = BUNDLED if path is None else Path(path)
    label = "the bundled shim catalogue" if path is None else f"--catalogue {str(p)!r}"
    if path is not None and not p.is_file():
        raise DamperlabError(f"{label}: no such file")
    doc = read_toml(p, label, "shim catalogue")
    shims = doc.get("shim")
    if not isinstance(shims, list) or not shims:
        raise DamperlabError(f"{label}: no [[shim]] entries; list the shims in stock as [[shim]] with diameter_mm, "
                             "thickness_mm and count")
    stock: dict[tuple[float, float], int] = {}
    for i, s in enumerate(shims, 1):
        if not isinstance(s, dict):
            raise DamperlabError(f"{label}: shim {i} is not a table")
        try:
            d, t, n = float(s["diameter_mm"]) * 1e-3, float(s["thickness_mm"]) * 1e-3, s["count"]
        except (KeyError, TypeError, ValueError):
            raise DamperlabError(f"{label}: shim {i} needs numbers diameter_mm, thickness_mm and a count") from None
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise DamperlabError(f"{label}: shim {i} count = {n!r} must be a whole number >= 0")
        if not (math.isfinite(d) and math.isfinite(t) and d > 0 and 0 < t < d):
            raise DamperlabError(f"{label}: shim {i} ({s.get('diameter_mm')} x {s.get('thickness_mm')} mm) must have "
                                 "0 < thickness < diameter")
        stock[(d, t)] = stock.get((d, t), 0) + n
    if not any(stock.values()):
        raise DamperlabError(f"{label}: every count is 0; a stack needs shims in stock")
    return Catalogue(stock, label)


def check_buildable(cat: Catalogue, face_diameter: float, clamp_radius: float, direction: Direction) -> None:
    """Refuse a catalogue that cannot build a stack: no stock of the valve shim's diameter (it must cover the
    ports, D_v of the set, (4.40)), or no shim wider than the clamp."""
    if not any(cat.count(face_diameter, t) for t in cat.thicknesses(face_diameter)):
        have = ", ".join(f"{d * 1e3:g}" for d in cat.diameters[:12])
        raise DamperlabError(f"{cat.label}: cannot build a {direction} stack: no shim of the valve-shim diameter "
                             f"{face_diameter * 1e3:g} mm (D_v of the damper) in stock; it has diameters {have} mm")
    if not [d for d in cat.diameters if clamp_radius * 2 < d <= face_diameter]:
        raise DamperlabError(f"{cat.label}: cannot build a {direction} stack: no shim between the clamp diameter "
                             f"{clamp_radius * 2e3:g} mm and the valve shim {face_diameter * 1e3:g} mm")


def stack_table(stack: Any) -> dict[str, Any]:
    """A Stack as the inline TOML table of a damper set's ``[stack.DIRECTION]``."""
    return {"clamp_radius": f"{stack.clamp_radius * 1e3:.6g} mm", "seat_radius": f"{stack.seat_radius * 1e3:.6g} mm",
            "E": {"value": stack.E / 1e9, "unit": "GPa", "source": "of the starting stack"},
            "nu": {"value": stack.nu, "unit": "1", "source": "of the starting stack"},
            "shim": [{"radius": f"{s.radius * 1e3:.6g} mm", "thickness": f"{s.thickness * 1e3:.6g} mm"}
                     for s in stack.shims]}
