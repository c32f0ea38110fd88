site_name: damperlab
site_description: Physical modelling, rig data and ride simulation of mono-tube hydraulic dampers
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            merge_init_into_class: true
            heading_level: 2
hooks:
  - docs/hooks/cli_reference.py
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.arithmatex:
      generic: true
extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
exclude_docs: |
  hooks/
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - Simulate and read the result: tutorials/simulate.md
      - Your own damper in five commands: tutorials/own-damper.md
      - Your own shim stacks: tutorials/shim-stacks.md
      - A rig record to a PVP: tutorials/rig-data.md
      - A dyno export to a characteristic; PVP over clicks: tutorials/dyno.md
      - "Fit: the loss correlations": tutorials/fit.md
      - Identify a damper you cannot open: tutorials/identify.md
      - Ride and comfort: tutorials/ride.md
      - Sweeps and inverse design: tutorials/inverse-design.md
      - The test rig: tutorials/rig.md
      - Production testing: tutorials/production.md
  - How-to:
      - Import an unknown CSV with a profile: howto/unknown-csv.md
      - Gas compensation: howto/gas-compensation.md
      - Compare runs: howto/compare-runs.md
      - Run a sweep on a Dask cluster: howto/dask-cluster.md
      - Add a damper type: howto/add-damper-type.md
      - The workbench in a browser: howto/gui.md
  - Concepts:
      - "The model (chapter 4)": concepts/model.md
      - Sign conventions: concepts/sign-conventions.md
      - Files, names and units: concepts/units.md
      - What damperlab promises about your files: concepts/files.md
      - Damper types: concepts/damper-types.md
      - Representative parameters: concepts/parameters.md
      - Hysteresis: concepts/hysteresis.md
      - Where the model lives: concepts/model-map.md
      - Performance: concepts/performance.md
  - Reference:
      - Command line: reference/cli.md
      - File formats: reference/formats/index.md
      - Exports (.dpr, .fmu, .mat): reference/formats/exports.md
      - API:
          - damperlab: reference/api/damperlab.md
          - models: reference/api/models.md
          - params: reference/api/params.md
          - physics: reference/api/physics.md
          - solve: reference/api/solve.md
          - excitation: reference/api/excitation.md
          - measurements: reference/api/measurements.md
          - analysis: reference/api/analysis.md
          - fit: reference/api/fit.md
          - rig: reference/api/rig.md
          - vehicle: reference/api/vehicle.md
          - sweep: reference/api/sweep.md
          - design: reference/api/design.md
          - qa: reference/api/qa.md
          - outputs: reference/api/outputs.md
          - plotting: reference/api/plotting.md
          - report: reference/api/report.md
          - gui: reference/api/gui.md
          - units, conventions, errors, results, caches: reference/api/core.md
  - Development: development.md
