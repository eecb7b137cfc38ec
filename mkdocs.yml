# nhmm's documentation site: `make docs` builds it into site/ with --strict (a warning,
# a broken link or an unresolved reference fails the build). Why MkDocs: docs/dependencies.md.
site_name: nhmm
site_description: Simulation and control of doubly nonholonomic (nh, nh) mobile manipulators
docs_dir: docs
site_dir: site
strict: true
# the hooks are not pages; the JSON files beside the pages are copied as downloads
exclude_docs: |
  /hooks/
  *.py

validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn

theme:
  name: material
  # no web fonts: the built site reads nothing from the network
  font: false
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
  palette:
    scheme: default

hooks:
  - docs/hooks/nhmm_docs.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            extensions:
              - docs/hooks/griffe_rst_roles.py:RstRoles
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            # what griffe calls public: no _names, no names imported from elsewhere unless in __all__
            filters: public
            heading_level: 2

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight:
      use_pygments: true
  - pymdownx.snippets:
      # the repository's own READMEs and CHANGELOG, included into pages
      base_path: ["."]
      check_paths: true

nav:
  - Home: index.md
  - User guide:
      - Getting started: guide/getting_started.md
      - Scenarios: guide/scenarios.md
      - Scenario keys (generated): guide/scenario_keys.md
      - Plants: guide/plants.md
      - Running: guide/running.md
      - Recordings: guide/recordings.md
      - Studies: guide/studies.md
      - Python API: guide/api.md
      - Your own law: guide/own_law.md
      - The viewer: viewer.md
  - Results:
      - The paper on the kinematic plant: results/paper.md
      - Dynamics on three plants: results/dynamics.md
  - Design:
      - Architecture: ARCHITECTURE.md
      - The governor: design/governor.md
      - Arm feedback: design/arm_feedback.md
      - The compiled and native paths: design/compiled.md
      - The MuJoCo models: design/models.md
      - Holding the arm: arm_hold.md
      - Stabilizers of the literature: literature.md
      - Leaderboards: leaderboards.md
  - The paper's errata and choices: errata.md
  - Performance: performance.md
  - GPU feasibility: gpu.md
  - Examples: examples.md
  - Dependencies and why: dependencies.md
  - API reference:
      - nhmm: reference/nhmm.md
      - Scenarios: reference/scenario.md
      - Runs and results: reference/run.md
      - Plants: reference/plants.md
      - Controllers: reference/control.md
      - Kinematics: reference/kinematics.md
      - Recording: reference/recording.md
      - Studies: reference/study.md
  - Changelog: changelog.md
