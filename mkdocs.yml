site_name: hexcpg
site_description: Hexapod robots driven by a Central Pattern Generator, in MuJoCo
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks.py
theme:
  name: material
  features: [navigation.sections]
nav:
  - Home: index.md
  - The worksheet, walked through: worksheet.md
  - Experiments and findings: experiments.md
  - Command line: cli.md
  - Python API: api.md
  - trajectory.csv columns: trajectory.md
  - The circuit solver: solver.md
  - Architecture: architecture.md
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            heading_level: 3
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
