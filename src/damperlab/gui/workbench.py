"""The workbench's shared state: the working folder, the lab store, the rig and the chosen damper set.

One :class:`Workbench` serves every page and every browser tab (:mod:`damperlab.gui.app` makes it).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from ..params import load_damper
from ..rig import LabStore
from .files import WorkFolder
from .rigctl import RigController


class Workbench:
    """What the pages share: the working folder, the lab store, the rig and the chosen damper set."""

    def __init__(self, store_path: str | Path, workdir: str | Path, *, damper: str = "tfx-baseline"):
        self.work = WorkFolder(workdir)
        self.store_path = str(store_path)
        self.store = LabStore(store_path, create=True)
        self.params = load_damper(damper)
        self.rig = RigController(self.store, self.params)
        self.damper_name = damper
        self.jobs: dict[str, Any] = {}

    def close(self) -> None:
        self.store.close()


__all__ = ["Workbench"]
