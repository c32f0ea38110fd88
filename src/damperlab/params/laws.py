"""Which set keys each piston-valve loss law reads: the one map that `fit` and ``--set`` consult.

A set selects the law of its piston valves with ``loss_model`` (:class:`damperlab.conventions.LossModel`):

- ``"thesis-correlations"`` (:mod:`damperlab.physics.valves.shim_stack`): the loss correlations (4.37)-(4.41) with the constants
  k, C1, C2 of (5.3)/(5.4), the keys ``k_v_c`` ... ``C2_v_r``;
- ``"orifice-gap"`` (:mod:`damperlab.physics.valves.orifice_gap`): Merritt's port orifice and the gap under the shim, with the
  keys ``Cd_orifice``, ``delta_orifice``, ``Cd_gap``, ``w_land``, the preloads ``dp_pre_c/r`` and the
  lift stops ``y_max_c/r``; the constants of (5.3)/(5.4) are not read.

Both read the geometry (ports, shim diameters, stack stiffness), and the bleed needle's constants
(5.5)/(5.6) are read whatever the valve law (:mod:`damperlab.physics.valves.bleed_needle`), so none of those is listed here.
``tests/test_honest_fit.py`` checks the map against the laws: changing a listed key changes the valves'
passage blocks exactly under the law that lists it.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..conventions import LossModel, choose

#: the law a set without ``loss_model`` has (the thesis' damper)
DEFAULT_LAW = LossModel.THESIS_CORRELATIONS

#: piston-valve law -> the set keys that only it reads
LAW_KEYS: dict[LossModel, tuple[str, ...]] = {
    LossModel.THESIS_CORRELATIONS: tuple(f"{s}_v_{d}" for d in ("c", "r") for s in ("k", "C1", "C2")),
    LossModel.ORIFICE_GAP: ("Cd_orifice", "delta_orifice", "Cd_gap", "w_land", "dp_pre_c", "dp_pre_r", "y_max_c",
                            "y_max_r"),
}
assert set(LAW_KEYS) == set(LossModel), "every law of conventions.LossModel lists its keys here"


def valve_law(params: Any) -> LossModel:
    """The piston-valve law of a set: its ``loss_model``, or the thesis' correlations where it has none.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    """
    return LossModel(getattr(params, "loss_model", None) or DEFAULT_LAW)


def law_of_values(values: Mapping[str, float | None]) -> LossModel:
    """The piston-valve law of a set's SI values (``loss_model`` held as its index in :class:`LossModel`).

    Parameters
    ----------
    values : Mapping[str, float | None]
        The set's values, as :attr:`DamperParams.values` holds them.
    """
    index = values.get("loss_model")
    return DEFAULT_LAW if index is None else list(LossModel)[int(index)]


def ignored_keys(values: Mapping[str, float | None]) -> dict[str, LossModel]:
    """Key -> the law that ignores it: the keys of the set that only a law other than its own reads.

    Only keys the set's type has (its *values*) are named; a type without ``loss_model`` is on the thesis'
    correlations.

    Parameters
    ----------
    values : Mapping[str, float | None]
        The set's values, as :attr:`DamperParams.values` holds them.
    """
    law = law_of_values(values)
    used = set(LAW_KEYS[law])
    return {k: law for other, keys in LAW_KEYS.items() if other != law for k in keys
            if k in values and k not in used}


def ignored_message(name: str, law: LossModel | str, keys: list[str] | tuple[str, ...]) -> str:
    """One sentence: set *name*'s valve law *law* does not read *keys*, and what would.

    Parameters
    ----------
    name : str
        The set's name.
    law : LossModel or str
        Its piston-valve law (a ``loss_model``).
    keys : list of str
        The keys it ignores.
    """
    law = choose(LossModel, law, "loss_model")
    readers = " or ".join(f'"{other}"' for other, ks in sorted(LAW_KEYS.items()) if other != law and set(keys) & set(ks))
    return (f"{name}'s piston valves are on the {law} law (loss_model = \"{law}\"), which does not use "
            f"{', '.join(keys)}; only loss_model = {readers} "
            f"reads {'it' if len(keys) == 1 else 'them'} (its own keys: {', '.join(LAW_KEYS[law])})")


def unused_sentence(name: str, values: Mapping[str, float | None], keys: tuple[str, ...]) -> str | None:
    """The ``Schema.unused`` hook: which of the given *keys* set *name*'s valve law ignores, and what to do.

    Parameters
    ----------
    name : str
        The set's name.
    values : Mapping[str, float | None]
        The set's SI values after the change.
    keys : tuple of str
        The keys given (``--set``).
    """
    ignored = ignored_keys(values)
    bad = [k for k in keys if k in ignored]
    if not bad:
        return None
    return (ignored_message(name, law_of_values(values), bad)
            + f"; leave {'it' if len(bad) == 1 else 'them'} out, or select that law with --set loss_model=...")


__all__ = ["LAW_KEYS", "DEFAULT_LAW", "valve_law", "law_of_values", "ignored_keys", "ignored_message",
           "unused_sentence"]
