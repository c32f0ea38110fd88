"""The thesis' mono-tube as functions of (p_r, p_c): a thin view of :mod:`damperlab.models.monotube_emulsion`.

The model itself (chambers, mass conservation, force; Sections 4.2-4.3, Appendix C) lives in
``damperlab.models.monotube_emulsion`` behind the damper-model interface; this module keeps the
functions of the thesis' two-state form for scripts written before it. The constants are a
:class:`~damperlab.models.Constants` record read by name (``constants(params)["K_S_C"]``).
"""
from __future__ import annotations

import numpy as np

from ..models import Constants
from ..models import monotube_emulsion as _m
from ..models.monotube_emulsion import charged_mass, flows, gas_volume, rhs, volumes  # noqa: F401
from ..models.monotube_emulsion import mass as mixture_mass  # noqa: F401
from ..models.piston_core import FRICTION_V_SMOOTH, friction  # noqa: F401
from ..models.piston_core import pressure_force as force  # noqa: F401


def constants(params, zeta=None, zeta_bleed=None) -> Constants:
    """The constants record of an emulsion mono-tube set; *zeta*/*zeta_bleed* as in damperlab.solve.simulate."""
    from ..solve import zeta_option
    return _m.MODEL.constants(params, zeta_option(_m.MODEL, zeta, zeta_bleed))


def damper_constants(params, zeta=None, zeta_bleed=None) -> np.ndarray:
    """The constants array the compiled functions of this module take (see :func:`constants`)."""
    return constants(params, zeta, zeta_bleed).array


def total_force(p_r: float, p_c: float, v: float, c: np.ndarray) -> float:
    """Measured force (4.2)/(4.5) including the optional friction of Section 7.2."""
    return float(_m.force(0.0, v, p_r, p_c, c))


def initial_pressures(params_or_c, x0: float) -> tuple[float, float]:
    """Static equilibrium (p_r, p_c) at rest at x0 holding the charged mixture mass."""
    if isinstance(params_or_c, Constants):
        const = params_or_c
    elif isinstance(params_or_c, np.ndarray):
        const = Constants(_m.MODEL, params_or_c, _m.LAYOUT)
    else:
        const = constants(params_or_c)
    return _m.initial_state(const, x0)
