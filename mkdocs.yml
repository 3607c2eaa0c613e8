site_name: floewarp
site_description: Wave-driven collisions of floating ice floes (Yiew et al. 2017), as NVIDIA Warp ensembles on CPUs and GPUs
docs_dir: docs
site_dir: site
strict: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User's guide:
      - Simulating from Python: python.md
      - Sweeps and regime maps: sweeps.md
      - Chains and attenuation: chains.md
      - Field-scale chains: field_scale.md
      - Experiments (tracked disks, wave probes): experiments.md
      - Forcings (slope and potential flow): forcing.md
      - Two floes that feel each other (in progress): pair.md
      - Rafting and overwash: rafting.md
      - Calibrated inputs: calibration.md
      - Defaults and their sensitivity: catalogue.md
      - Speed: speed.md
  - Validation: validation.md
  - Contributing:
      - Architecture: architecture.md
      - Testing: testing.md
  - API reference: api.md
  - Changelog: changelog.md
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.suggest
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            heading_level: 3
            members_order: source
            merge_init_into_class: true
            show_signature_annotations: false
            separate_signature: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
