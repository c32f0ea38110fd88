"""Named slots of a model's constants vector and of its record: IntEnums numbered 0, 1, 2, ... in order.

A model declares ``class C(ModelSlots): V_GAS0 = auto(); ...`` (its own slots, after the piston core's
:class:`~.piston_core.PC`); its compiled functions read ``c[PC.A_R]``, ``c[C.V_GAS0]`` (numba folds IntEnum
members to constants), and nobody outside the model needs the numbers. Passage blocks follow the scalars
(:class:`~.base.Layout`). The record's column indices come from the model's ``COLUMNS`` the same way
(:func:`column_slots`): ``out[row, COL.p_r_Pa] = p_r``.
"""
from __future__ import annotations

import enum
from typing import Any


class Slots(enum.IntEnum):
    @staticmethod
    def _generate_next_value_(name: str, start: int, count: int, last_values: list[Any]) -> int:
        return count


def column_slots(columns: tuple[str, ...]) -> Any:
    """The record columns *columns* as an IntEnum: member ``name`` is the column's index (``COL.F_N == 4``).

    Parameters
    ----------
    columns : tuple of str
        The model's record columns, ``COLUMNS``.
    """
    make: Any = Slots          # the functional API (numbered by Slots._generate_next_value_), which mypy cannot follow
    return make("COL", list(columns))
