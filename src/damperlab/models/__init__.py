"""Damper models: one module per damper type, all through one interface (:mod:`.base`).

``MODELS`` maps a type name (``[meta] type`` of a parameter set) to its :class:`~.base.DamperModel`;
:func:`model_of` gives the model of a parameter set. A new type is one module that builds a
DamperModel and calls :func:`register` (README, "Adding a damper type"). The bundled types share their
main piston (slots, friction, forces, valves) through :mod:`.piston_core`.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Callable

from ..caches import register as register_cache
from ..errors import DamperlabError
from ..outputs import register_own_header
from ..params.schemas import SCHEMAS, register_schema
from ..physics.shimstack import STRESS_COLUMNS
from . import monotube_emulsion, monotube_ifp, remote_reservoir, twin_tube
from .base import COMMON_COLUMNS, Constants, DamperModel, FitStage, Layout, LossCorrelation

MODELS: dict[str, DamperModel] = {}


def register(model: DamperModel) -> DamperModel:
    """Make *model* known by its type name to the loader (its schema), the solvers and the CLI.

    Parameters
    ----------
    model : DamperModel
        The damper type to register (by its ``type``).

    Returns
    -------
    DamperModel
        *model* itself (bundled types are registered from their module's ``MODEL``).
    """
    MODELS[model.type] = model
    schema = model.schema
    if not schema.settings:
        # the adjuster keys the set's [settings] table holds are the model's own (params stays free of models)
        schema = dataclasses.replace(schema, settings=tuple(k for k in model.settings if k in schema.by_name))
    register_schema(model.type, schema)
    # a run's table: the model's columns, then the clamp stress of the stacks the set has (solve.simulate)
    for extra in ((), *((c,) for c in STRESS_COLUMNS.values()), tuple(STRESS_COLUMNS.values())):
        register_own_header(_header(model, extra))
    return model


def _header(model: DamperModel, extra: tuple[str, ...]) -> Callable[[], str]:
    """The header row of a run's table of *model* with the columns *extra* after the model's (read when asked:
    a type registered again with other columns is known by its new header)."""
    return lambda: ",".join((*model.columns, *extra))


def get_model(type_name: str) -> DamperModel:
    """The registered damper type named *type_name* (refused, naming the known types, when unknown).

    Parameters
    ----------
    type_name : str
        The type name, e.g. "monotube-emulsion".
    """
    if type_name not in MODELS:
        raise DamperlabError(f"damper type {type_name!r} is unknown; known types: {', '.join(sorted(MODELS))}")
    return MODELS[type_name]


def model_of(params) -> DamperModel:
    """The model of a parameter set (its ``type``; the thesis' emulsion mono-tube for a set that names none).

    Parameters
    ----------
    params : DamperParams
        A parameter set.
    """
    return get_model(getattr(params, "type", "monotube-emulsion"))


def constants_of(params, zeta=None) -> Constants:
    """The constants record of *params* for its own model.

    Parameters
    ----------
    params : DamperParams
        A parameter set.
    zeta : mapping of str to float, optional
        Coefficients by name (e.g. ``zeta_v_c``) whose passages are put on constant coefficients (4.33)
        (dimensionless).
    """
    return model_of(params).constants(params, zeta)


for _bundled in (monotube_emulsion, monotube_ifp, remote_reservoir, twin_tube):   # the thesis' type first
    register(_bundled.MODEL)

#: the registries as the bundled types leave them: clear_caches() returns MODELS and the schemas to these
_BUNDLED_MODELS = dict(MODELS)
_BUNDLED_SCHEMAS = dict(SCHEMAS)


def _forget_registered_types() -> None:
    """Forget the damper types registered at run time (the bundled four stay)."""
    MODELS.clear()
    MODELS.update(_BUNDLED_MODELS)
    SCHEMAS.clear()
    SCHEMAS.update(_BUNDLED_SCHEMAS)


register_cache("damperlab.models (types registered at run time)", _forget_registered_types)

__all__ = ["MODELS", "register", "get_model", "model_of", "constants_of", "DamperModel", "Constants", "FitStage",
           "Layout", "COMMON_COLUMNS", "LossCorrelation"]
