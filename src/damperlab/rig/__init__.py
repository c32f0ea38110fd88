"""The test rig of chapter 3: the rig interface, a virtual rig, trajectories within the limits, the
operating and safety procedure of Section 3.3 and the lab store.

- :class:`Rig` (interface), :class:`VirtualRig` (Section 3.1, Table 3.1);
- :mod:`~damperlab.rig.dimensions`: the installed damper's dimensions; sine, smoothed triangle, step, PVP
  sines, a trajectory file;
- :mod:`~damperlab.rig.limits`: preview and limit checks; Fig. 3.3 is :func:`damperlab.plotting.plot_limits`;
- :mod:`~damperlab.rig.programme`: test programmes (TOML);
- :class:`Procedure`: the state machine of Section 3.3;
- :class:`LabStore`: SQLite or any SQLAlchemy database;
- :func:`record_run`, :func:`run_programme`: runs through the procedure into the store.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_attributes

#: public name -> the module of this package that defines it, imported when the name is first used (PEP 562):
#: a command that needs the damper's dimensions does not load the lab store's SQLAlchemy
_LAZY = {
    "DamperDimensions": "dimensions",
    **dict.fromkeys(("Chunk", "EmergencyStop", "LimitError", "Rig", "RigDisconnected", "RigError", "RigLimits",
                     "RigStatus"), "interface"),
    "Preview": "limits", "check_trajectory": "limits",
    **dict.fromkeys(("MOTION_STATES", "Procedure", "ProcedureError", "RunData", "finish", "prepare",
                     "run_scripted"), "procedure"),
    "Programme": "programme", "load_programme": "programme",
    "check_programme": "session", "record_run": "session", "run_programme": "session",
    "LabStore": "store", "damper_hash": "store",
    "VirtualRig": "virtual", "linear_damper": "virtual",
}

if TYPE_CHECKING:
    from .dimensions import DamperDimensions
    from .interface import Chunk, EmergencyStop, LimitError, Rig, RigDisconnected, RigError, RigLimits, RigStatus
    from .limits import Preview, check_trajectory
    from .procedure import MOTION_STATES, Procedure, ProcedureError, RunData, finish, prepare, run_scripted
    from .programme import Programme, load_programme
    from .session import check_programme, record_run, run_programme
    from .store import LabStore, damper_hash
    from .virtual import VirtualRig, linear_damper


__getattr__, __dir__ = lazy_attributes(__name__, globals(), _LAZY)


__all__ = ["Rig", "RigLimits", "RigStatus", "Chunk", "RigError", "RigDisconnected", "EmergencyStop", "VirtualRig",
           "linear_damper", "Procedure", "ProcedureError", "RunData", "MOTION_STATES", "prepare", "finish",
           "run_scripted", "LabStore", "damper_hash", "DamperDimensions", "LimitError", "Preview", "Programme",
           "check_trajectory", "load_programme", "record_run", "check_programme", "run_programme"]
