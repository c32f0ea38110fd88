"""Named slots of a model's constants vector: an IntEnum numbered 0, 1, 2, ... in declaration order.

A model declares ``class C(Slots): A_R = auto(); A_C = auto(); ...``; its compiled functions read
``c[C.A_R]`` (numba folds IntEnum members to constants), and nobody outside the model needs the numbers.
Passage blocks follow the scalars: :func:`passage_offsets`.
"""
from __future__ import annotations

import enum
from typing import Any

from ..physics.valves.passage import BLOCK


class Slots(enum.IntEnum):
    @staticmethod
    def _generate_next_value_(name: str, start: int, count: int, last_values: list[Any]) -> int:
        return count


def passage_offsets(slots: type[Slots], names: tuple[str, ...]) -> dict[str, int]:
    """Offsets of the passage blocks *names*, placed after the scalar slots."""
    n = len(slots)
    return {name: n + BLOCK * k for k, name in enumerate(names)}


def size(slots: type[Slots], names: tuple[str, ...]) -> int:
    return len(slots) + BLOCK * len(names)
