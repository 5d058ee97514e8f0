site_name: iapf
site_description: Improved Artificial Potential Field path planning and online driving for mobile robots
docs_dir: docs
site_dir: out/site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

hooks:
  - tools/mkdocs_hooks.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - Your own ROS map, offline: tutorials/ros-map.md
      - Driving online among people: tutorials/driving.md
      - A benchmark at scale on Dask: tutorials/dask.md
  - Guide:
      - Planning offline: guide/planning.md
      - Maps, scenarios and figures: guide/maps.md
      - Experiments at scale: guide/experiments.md
      - Driving online: guide/online.md
  - Reference:
      - Command line: reference/cli.md
      - Parameters: reference/parameters.md
      - Python API: reference/api.md
      - Online API: reference/api-online.md
      - Experiments API: reference/api-experiments.md
  - The method: method.md
  - Extending: extending.md
  - Reliability: reliability.md
  - Architecture: architecture.md
  - Package layout: layout.md
  - Data: data.md
  - Benchmarks: benchmarks.md
  - Notes:
      - Results, measured: notes/results.md
      - Speed: notes/speed.md
      - Online results: notes/online-results.md
      - "Investigations: the speed targets": notes/speed-targets.md
      - "Investigations: grid search": notes/grid-search.md
      - "Investigations: online navigation": notes/navigation.md

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
