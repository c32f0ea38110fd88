"""The workbench's pages, one module each; :mod:`damperlab.gui.app` routes to them (``ROUTES``).

- :mod:`~damperlab.gui.pages.rig`: ``/`` and ``/rig``, the rig GUI of Fig. 3.4;
- :mod:`~damperlab.gui.pages.runs`: ``/runs``, the lab store's runs;
- :mod:`~damperlab.gui.pages.damper`, :mod:`~damperlab.gui.pages.simulate`,
  :mod:`~damperlab.gui.pages.measurements`, :mod:`~damperlab.gui.pages.fit`, :mod:`~damperlab.gui.pages.ride`,
  :mod:`~damperlab.gui.pages.sweep`: the engineer's pages;
- :mod:`~damperlab.gui.pages.qa`: ``/qa``, the production test.

A page imports :mod:`damperlab.gui.layout` (the frame, the cards, the job panel), never the app.
"""
