site_name: atmexp
site_description: An experiment engine for quantum-annealing studies of air-traffic deconfliction
site_dir: site
docs_dir: docs
strict: true
# The docs tooling (generator, griffe extension) is not part of the site.
exclude_docs: |
  *.py

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - content.code.copy
    - search.suggest
  palette:
    - scheme: default
      toggle: {icon: material/brightness-7, name: Dark mode}
    - scheme: slate
      toggle: {icon: material/brightness-4, name: Light mode}

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - footnotes
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences
  - pymdownx.snippets:
      check_paths: true

# Broken links and anchors between pages fail the build (`mkdocs build --strict`, `make docs`).
validation:
  omitted_files: info
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

# The generated API reference pages in the navigation.
hooks:
  - docs/nav_hooks.py

plugins:
  - search
  - gen-files:
      scripts:
        - docs/gen_ref_pages.py
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/griffe_docstrings.py:MarkdownDocstrings
            # The docstrings are reST-ish prose (``literal``, :func:`x`, doctest examples), not a
            # parsed style: render them as they are, without section parsing.
            docstring_style: null
            show_source: false
            show_root_heading: false
            show_root_toc_entry: false
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            heading_level: 2
            show_signature_annotations: false
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: false

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Configuration: configuration.md
  - Sweeps and scaling out: sweeps.md
  - Browsing results: browsing.md
  - The model: model.md
  - Models: models.md
  - Emulator: emulator.md
  - QPU: qpu.md
  - Calibration and synthetic data:
      - Where the day stands: calibration.md
      - How it was calibrated: synthetic-day.md
  - Results:
      - The study's figures and tables: results/figures.md
      - Time to solution compared: results/tts.md
      - Models compared: results/models.md
      - Encodings compared: results/encodings.md
      - Tuning with Optuna: results/optuna.md
      - Anneal schedules: results/schedules.md
  - Benchmarks: benchmarks.md
  - API reference: reference/index.md
