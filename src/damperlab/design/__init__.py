"""Inverse design to a target PVP (issue 14): settings and shim stacks from a catalogue, dynamic model."""
from .catalogue import Catalogue, load_catalogue
from .search import DesignResult, Target, design, load_target, stack_delta

__all__ = ["Catalogue", "load_catalogue", "DesignResult", "Target", "design", "load_target", "stack_delta"]
