# The documentation site: the pages of docs/ and an API reference generated from the
# docstrings (mkdocstrings, read statically by griffe: nothing is imported or compiled).
# Build it with `mkdocs build --strict` (pip install -e ".[docs]"); tests/test_docs_site.py
# does, so that a broken link or reference fails the test suite.
site_name: phact
site_description: >-
  Model, simulate and design the impedance control of pneumatic/hydraulic hybrid actuators
docs_dir: docs
site_dir: site
theme:
  name: mkdocs
# No nav: every page under docs/ is in the site (a new page needs no edit here); the order
# is the file names'.
hooks:
  - docs/hooks/tutorials.py
exclude_docs: |
  hooks/
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
markdown_extensions:
  - tables
  - toc:
      permalink: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
