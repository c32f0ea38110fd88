"""Where a valve's stiffness k_s comes from: the parameter value or a shim stack (Appendix B).

Kept tiny and separate so the monotube module does not depend on the plate
mechanics when a set gives k_s directly.

A stack's k_s depends only on the stack itself and the port area, and solving the plate mechanics costs
milliseconds, so the results are kept (keyed by the stack's canonical JSON, the area and the working folder,
valid while the files it read keep their text): a sweep over clicks or gas charge builds thousands of variants
with the same stacks.
"""
from __future__ import annotations

import json
import os


def resolve_stiffness(params, direction: str, port_area: float) -> float:
    """k_s of *direction* ('compression' or 'rebound'), computed from a stack when one is given.

    Kept by the stack table's content, the port area and the working folder, and valid while the stack files
    it read keep their text (:func:`damperlab.params.stackfile.content_cached`).
    """
    key = "k_s_c" if direction == "compression" else "k_s_r"
    if direction in params.stacks:
        try:
            text = json.dumps(params.stacks[direction], sort_keys=True)
        except (TypeError, ValueError):          # not plain data: solve it each time
            return _solve(params, direction, port_area)
        from ..params.stackfile import content_cached
        return content_cached(_STORE, (text, direction, float(port_area), os.getcwd()),
                              lambda: _solve(params, direction, port_area))
    return float(getattr(params, key))


_STORE: dict = {}


def _solve(params, direction: str, port_area: float) -> float:
    from . import shimstack
    return shimstack.resolve_stiffness(params, direction, port_area)
