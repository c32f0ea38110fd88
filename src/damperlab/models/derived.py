"""Values that follow from a parameter set through its model: the resolved set that ``params show`` prints."""
from __future__ import annotations

from typing import Any

from . import model_of


def resolved_values(params: Any) -> dict[str, Any]:
    """All keys in SI (k_s from the shim stacks where given, f_m from (A.13)) plus the model's derived values.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    """
    model = model_of(params)
    out: dict[str, Any] = {k: v for k, v in params.to_dict().items() if v is not None}
    if model.derived is not None:
        out.update(model.derived(params, model.constants(params)))
    return out


__all__ = ["resolved_values"]
