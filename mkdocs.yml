site_name: eadfa
site_description: The Enhanced A*-DWA Fusion Algorithm (Bao et al. 2026) for robot navigation research
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
    - search.highlight
markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
exclude_docs: |
  *.py
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - How-to guides:
      - Your own map and robot: maps-and-robots.md
      - Generated scenes: scenes.md
      - Dynamic scenes and discs: dynamic-scenes.md
      - Moving AI benchmarks: movingai.md
      - Sweeps, reports and Dask: sweeps.md
      - Reproducing the paper: reproduce.md
      - Writing a plugin: plugins.md
      - Recovery behaviours and predictors: recovery-and-predictors.md
      - The Python library: library.md
  - Reference:
      - Commands: reference/cli.md
      - Configuration keys: reference/config.md
      - Plugins: reference/plugins.md
      - File formats: formats.md
      - Metrics: metrics.md
      - Conventions and exit codes: cli-conventions.md
      - Errors, limits and refused inputs: errors.md
      - Pictures: pictures.md
  - Explanation:
      - The algorithm: algorithm.md
      - The three planners: planners.md
      - Departures from the paper: departures.md
      - "Design: the local planner": design/local-planner.md
      - "Design: the global-path kernels": design/global-path-kernels.md
  - Results:
      - The paper's claims: reproduction.md
      - Runs on the paper's maps: paper-runs.md
      - Real maps and clutter: real-maps.md
      - Variation and calibration: variation-and-calibration.md
      - 30×30 S2 sensitivity: s2-sensitivity.md
      - Benchmarks: benchmarks.md
