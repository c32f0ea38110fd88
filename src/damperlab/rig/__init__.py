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
from .dimensions import DamperDimensions
from .interface import Chunk, EmergencyStop, LimitError, Rig, RigDisconnected, RigError, RigLimits, RigStatus
from .limits import Preview, check_trajectory
from .procedure import MOTION_STATES, Procedure, ProcedureError, RunData, finish, prepare, run_scripted
from .programme import Programme, load_programme
from .session import check_programme, record_run, run_programme
from .store import LabStore, damper_hash
from .virtual import VirtualRig, linear_damper

__all__ = ["Rig", "RigLimits", "RigStatus", "Chunk", "RigError", "RigDisconnected", "EmergencyStop", "VirtualRig",
           "linear_damper", "Procedure", "ProcedureError", "RunData", "MOTION_STATES", "prepare", "finish",
           "run_scripted", "LabStore", "damper_hash", "DamperDimensions", "LimitError", "Preview", "Programme",
           "check_trajectory", "load_programme", "record_run", "check_programme", "run_programme"]
