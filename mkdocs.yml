site_name: pymoo-hmobbpso
site_description: Multi-objective particle swarms (HMOBBPSO and baselines) for mobile-robot path planning, as a pymoo plugin
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  font: false  # system fonts: the site loads nothing from elsewhere
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      toggle:
        icon: material/brightness-7
        name: Dark mode
    - scheme: slate
      toggle:
        icon: material/brightness-4
        name: Light mode

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences

extra_javascript:
  - javascripts/mathjax.js
  - javascripts/vendor/mathjax/tex-svg.js

validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

nav:
  - Home: index.md
  - Using it:
      - Command line: cli.md
      - Scenario files: scenario-format.md
      - Built-in maps: maps.md
      - Real maps (grids, GeoJSON): real-maps.md
      - Python API: api.md
      - Planning at the limit: plan.md
      - Security and limits: security.md
  - Method:
      - Model: model.md
      - Algorithms: algorithms.md
      - Indicators: indicators.md
      - Reference planners: planners.md
      - Post-processing: postprocess.md
  - Experiments:
      - Study runner: study.md
      - Results: results.md
      - Quality against the optimum: quality.md
      - OMPL as a peer: ompl.md
      - Performance: performance.md
