"""Where a valve's stiffness k_s comes from: the parameter value or a shim stack (Appendix B).

Kept tiny and separate so the monotube module does not depend on the plate
mechanics when a set gives k_s directly.

A stack's k_s follows from the stack (kept by content, :func:`damperlab.physics.shimstack.params_stack`) and its
unit lift (kept per stack, :func:`damperlab.physics.shimstack.unit_lift`), so a sweep over clicks or gas charge
that builds thousands of variants with the same stacks solves each stack once.
"""
from __future__ import annotations


def resolve_stiffness(params, direction: str, port_area: float) -> float:
    """k_s of *direction* ('compression' or 'rebound'), computed from a stack when one is given."""
    if direction in params.stacks:
        from . import shimstack
        return shimstack.resolve_stiffness(params, direction, port_area)
    return float(getattr(params, "k_s_c" if direction == "compression" else "k_s_r"))
