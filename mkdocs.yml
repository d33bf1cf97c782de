site_name: habc-gym
site_description: HABC-GA path planning on 2D occupancy grids, a Gymnasium environment and SB3 agents
docs_dir: docs
site_dir: site
strict: true
validation:  # with strict, a broken anchor or a page left out of the nav fails the build too
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Using it:
      - Command line: cli.md
      - Python API: python-api.md
      - Settings and presets: settings.md
      - What a run gets by default: defaults.md
      - The environment: environment.md
      - Agents: agents.md
      - Experiments: experiments.md
      - Maps and instances: maps.md
      - Extending the planner: extending.md
  - The paper:
      - How we read the paper: paper.md
      - The paper's claims: paper_claims.md
      - Corridors first: corridor.md
  - Measurements:
      - Performance: performance.md
      - Results: results.md
      - Findings: findings.md
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            docstring_style: google
            docstring_options:
              # the docstrings document related arguments together ("start, goal: ..."),
              # and their types live in the signatures
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
            merge_init_into_class: true
