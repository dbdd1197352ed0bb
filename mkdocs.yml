# The documentation site: `pip install ".[docs]"`, then `mkdocs serve` (a local preview at
# http://127.0.0.1:8000/) or `mkdocs build --strict` (what the tests run: warnings are errors).
site_name: cdpr
site_description: Stiffness-oriented tension distribution and simulation for cable-driven parallel robots
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: material
  features: [navigation.sections, navigation.top, content.code.copy, search.highlight]
hooks:
  - docs/hooks/example_figures.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]
            # Sphinx roles in docstrings (:func:`cdpr.solve`) as cross-references
            extensions: ["docs/hooks/sphinx_roles.py:SphinxRoles"]
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
exclude_docs: |
  hooks/
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Robot files: robot-files.md
  - Importing CASPR and WireX robots: import.md
  - Theory:
      - Conventions: conventions.md
      - Stiffness, the feasible polygon and SOTDA: theory.md
      - Tension distribution methods: tension-distribution.md
  - Simulator and control: simulation.md
  - Reproduction of the study: reproduction.md
  - Workspace and studies: workspace-and-studies.md
  - Explorer: explore.md
  - C++ from a real-time loop: cpp.md
  - Examples: examples.md
  - Benchmarks: benchmarks.md
  - API reference:
      - The cdpr package: api/cdpr.md
      - Robots: api/model.md
      - Tension distribution: api/tension.md
      - Workspace: api/analysis.md
      - Studies: api/studies.md
      - Simulation: api/sim.md
      - Import and export: api/io.md
      - Figures: api/plots.md
      - Explorer: api/explore.md
  - Development:
      - Architecture: architecture.md
      - Testing: testing.md
      - Dependencies: dependencies.md
