site_name: pawjump
site_description: Simulate, optimize and explain jumps of wheeled-leg quadruped robots (default robot PAW)
docs_dir: docs
site_dir: site
strict: true
hooks:
  - scripts/mkdocs_cli_reference.py   # adds cli.md, generated from the Typer app
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Architecture: architecture.md
  - The robot: robot.md
  - Jump profiles: profiles.md
  - Calibration: calibration.md
  - Validation (two engines): validation.md
  - Belt identification: identification.md
  - Simple model: simple_model.md
  - Optimization: optimization.md
  - Analysis: analysis.md
  - Design: design.md
  - Steps, landing, rolling start: capability.md
  - Benchmarks: benchmarks.md
  - Data contracts: CONTRACTS.md
  - Testing: testing.md
  - Examples: examples.md
  - Command line reference: cli.md
  - JSON output (--json): cli-json.md
  - API reference: api.md
  - Changelog: changelog.md
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            heading_level: 2
            merge_init_into_class: true
            show_if_no_docstring: false
            filters: ["!^_"]
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
