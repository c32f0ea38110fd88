"""The damperlab workbench in a browser (``damperlab gui``): NiceGUI pages over the Python API.

- :mod:`~damperlab.gui.app`: building the app, its routes, serving and the access token;
- :mod:`~damperlab.gui.pages`: one module a page (Rig, Runs, Damper, Simulate, Measurements, Fit, Ride,
  Sweep & design, Production test);
- :mod:`~damperlab.gui.layout`: what the pages share (frame, section cards, job panel);
- :mod:`~damperlab.gui.workbench`: the shared state; :mod:`~damperlab.gui.sets`: the sets to choose from;
- :mod:`~damperlab.gui.rigctl`: the rig pages' server side over :mod:`damperlab.rig`;
- :mod:`~damperlab.gui.files`: the working folder and the path rules; :mod:`~damperlab.gui.jobs`: long work.

NiceGUI is imported only when the pages are built, so ``import damperlab.gui`` stays light.
"""
from .files import PathRefused, WorkFolder, safe_name

__all__ = ["PathRefused", "WorkFolder", "safe_name"]
