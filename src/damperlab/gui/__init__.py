"""The damperlab workbench in a browser (``damperlab gui``): NiceGUI pages over the Python API.

- :mod:`~damperlab.gui.app`: serving, the rig page (Fig. 3.4) and the run list;
- :mod:`~damperlab.gui.engineer`: Damper, Simulate, Measurements, Fit, Ride, Sweep & design;
- :mod:`~damperlab.gui.rigctl`: the rig pages' server side over :mod:`damperlab.rig`;
- :mod:`~damperlab.gui.files`: the working folder and the path rules; :mod:`~damperlab.gui.jobs`: long work.

NiceGUI is imported only when the pages are built, so ``import damperlab.gui`` stays light.
"""
from .files import PathRefused, WorkFolder, safe_name

__all__ = ["PathRefused", "WorkFolder", "safe_name"]
