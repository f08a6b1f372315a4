# The documentation site: the pages of docs/, the README as its start, figures drawn by the
# build from phact's own runs, the tutorials executed with their outputs, and an API
# reference generated from the docstrings (mkdocstrings, read statically by griffe).
# Build it with `mkdocs build --strict` (pip install -e ".[docs]"); tests/system/test_docs_site.py
# does, and opens every page in Chromium. docs/architecture.md ("The documentation site")
# says what each hook does.
site_name: phact
site_description: >-
  Model, simulate and design the impedance control of pneumatic/hydraulic hybrid actuators
docs_dir: docs
site_dir: site
theme:
  name: material
  # Offline: the system's fonts, no web font fetched from anywhere (material's default
  # loads Google Fonts).
  font: false
  features:
    - navigation.tabs        # the groups below as tabs on a wide screen, in the drawer on a phone
    - navigation.sections
    - navigation.indexes     # reference/index.md is its section's own page
    - navigation.top
    - navigation.footer
    - toc.follow
    - search.highlight
    - content.code.copy
  palette:
    primary: indigo
    accent: indigo
nav:
  - Get started:
      - Home: index.md
      - Tutorials:
          - tutorials.md
          - tutorials/*.ipynb        # each notebook, by name (docs/hooks/pages.py)
      - Errors and their fixes: errors.md
  - The thesis:
      - "Chapter 3: the non-linear model": model.md
      - "Chapter 4: the linear analysis": linear.md
      - "Chapter 5: impedance": impedance.md
      - Thesis errata: thesis-errata.md
      - The report and its statuses: report.md
  - The rig:
      - The calibrated rig set: rig.md
  - Chapter 6:
      - The recommendations measured: chapter6.md
      - Friction, valves, lead-lag: chapter6-friction.md
      - Pressure sensors and dampers: chapter6-sensors.md
  - Tools:
      - simulate: simulate.md
      - identify: identify.md
      - sweep: scale.md
      # docs/hooks/pages.py makes a page saying the command is coming while neither this
      # page nor the command exists.
      - optimize: optimize.md
      - FMU: fmu.md
      - app: app.md
      - datasheet: datasheet.md
  - Reference:
      - Public API: api.md
      - Components: components.md
      - Architecture: architecture.md
      - Reliability: reliability.md
      - API reference:
          - reference/index.md
          - reference/parameters.md
          - reference/simulation.md
          - reference/components.md
          - reference/model.md
          - reference/analysis.md
extra:
  # Material's offline plugin would add this shim (search from file://) from a CDN; it is
  # vendored (docs/assets/iframe-worker/shim.js, MIT) so that the site fetches nothing outside.
  polyfills:
    - assets/iframe-worker/shim.js
hooks:
  - docs/hooks/pages.py
  - docs/hooks/readme.py
  - docs/hooks/tutorials.py
  - docs/hooks/figures.py
  - docs/hooks/offline.py
# The build's hooks, and the tutorials' pytest plumbing, are no pages.
exclude_docs: |
  hooks/
  tutorials/*.py
plugins:
  - search
  # Everything the site needs is in the site: search works from file:// too.
  - offline
  # The notebooks as pages, with the outputs docs/hooks/figures.py executed them with.
  - mkdocs-jupyter:
      include: ["tutorials/*.ipynb"]
      execute: false
      cache: false
      include_source: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            # The docstrings' reST roles (:class:`~phact.x.Y`) as links, `::` as a colon.
            extensions:
              - docs/hooks/rst_markup.py:ReSTMarkup
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
markdown_extensions:
  - tables
  - admonition
  - attr_list
  - md_in_html
  - pymdownx.highlight
  - pymdownx.superfences
  - toc:
      permalink: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
