"""Where a valve's stiffness k_s comes from: the parameter value or a shim stack (Appendix B).

Kept tiny and separate so the monotube module does not depend on the plate
mechanics when a set gives k_s directly.

A stack's k_s depends only on the stack itself and the port area, and solving the plate mechanics costs
milliseconds, so the results are kept (keyed by the stack's canonical JSON and the area): a sweep over
clicks or gas charge builds thousands of variants with the same stacks.
"""
from __future__ import annotations

import json


def resolve_stiffness(params, direction: str, port_area: float) -> float:
    """k_s of *direction* ('compression' or 'rebound'), computed from a stack when one is given."""
    key = "k_s_c" if direction == "compression" else "k_s_r"
    if direction in params.stacks:
        if not isinstance(params.stacks[direction], dict):   # a file name: its content may change, solve it
            return _solve(params, direction, port_area)
        try:
            text = json.dumps(params.stacks[direction], sort_keys=True)
        except (TypeError, ValueError):          # not plain data: solve it each time
            return _solve(params, direction, port_area)
        cached = _cached(text, direction, float(port_area))
        if cached is None:
            value = _solve(params, direction, port_area)
            if len(_STORE) >= _STORE_MAX:
                _STORE.clear()
            _STORE[(text, direction, float(port_area))] = value
            return value
        return cached
    return float(getattr(params, key))


_STORE: dict[tuple[str, str, float], float] = {}
_STORE_MAX = 4096                                # stacks kept; a search over many stacks starts afresh beyond


def _cached(text: str, direction: str, port_area: float) -> float | None:
    return _STORE.get((text, direction, port_area))


def _solve(params, direction: str, port_area: float) -> float:
    from . import shimstack
    return shimstack.resolve_stiffness(params, direction, port_area)
