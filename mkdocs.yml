# The documentation site: the pages in docs/ and an API reference generated from
# the numpydoc docstrings of python/ftsc (mkdocstrings, which imports the installed
# ftsc). `pip install '.[docs]'`, then `mkdocs serve` (http://127.0.0.1:8000) or
# `mkdocs build --strict` (what .ci/run does; a broken link is an error).
site_name: ftsc
site_description: Finite-time synergetic control of quadrotor UAVs — fast, faithful simulation (Rust core, Python front)
docs_dir: docs
# the griffe extension the API reference uses is not a page
exclude_docs: |
  /_griffe/
# tables that scripts write next to their figures (ftsc reproduce, examples/*.py):
# built and linkable, but they need no place in the nav
not_in_nav: |
  /figures/
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - content.code.copy
    - search.highlight
  palette:
    - media: "(prefers-color-scheme: light)"
      scheme: default
      toggle:
        icon: material/brightness-7
        name: dark mode
    - media: "(prefers-color-scheme: dark)"
      scheme: slate
      toggle:
        icon: material/brightness-4
        name: light mode

markdown_extensions:
  - tables
  - admonition
  - attr_list
  - md_in_html
  # GitHub's heading anchors, so that the pages' links work on GitHub and here alike
  - toc:
      permalink: true
      slugify: !!python/object/apply:pymdownx.slugs.slugify {kwds: {case: lower}}
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.details

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            extensions:
              - docs/_griffe/sphinx_roles.py:SphinxRoles
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            merge_init_into_class: true
            filters: ["!^_"]
            heading_level: 2

# every page is reached from here; tests/test_docs_site.py checks that no docs/*.md
# is left out
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - User guide:
      - Scenarios: scenario.md
      - References: references.md
      - Wind and turbulence: wind.md
      - Rigid body: rigid-body.md
      - Monte Carlo: montecarlo.md
      - Tuning: tuning.md
      - Speed and cost: performance.md
      - Beyond the paper: extensions.md
  - The paper:
      - Reproduction: reproduce.md
      - Generated report: figures/report.md
  - Loops and integrations:
      - Your loop: loop.md
      - RotorPy: rotorpy.md
      - RotorPy comparison table: figures/rotorpy/table.md
      - Gymnasium: gym.md
  - Semantics and design:
      - Semantics (the contract): semantics.md
      - Architecture: architecture.md
  - API reference:
      - api/index.md
      - ftsc: api/ftsc.md
      - Scenario: api/scenario.md
      - simulate and SimResult: api/simulation.md
      - Monte Carlo: api/montecarlo.md
      - Distributions: api/distributions.md
      - Controller, Plant, Recorder: api/loop.md
      - Metrics and tables: api/metrics.md
      - Plots: api/plot.md
      - Report: api/report.md
      - Theory: api/theory.md
      - Evaluate and tune: api/tuning.md
      - RotorPy integration: api/rotorpy.md
      - Gymnasium: api/gym.md
      - Errors: api/errors.md
