site_name: posture-opt
site_description: Static posture optimization of humanoid robots under contacts
docs_dir: docs
site_dir: site
strict: true
theme:
  name: readthedocs
  navigation_depth: 3
nav:
  - Home: index.md
  - Guide:
      - The model: MODEL.md
      - Problem files: problem-files.md
      - Solver profiles: profiles.md
      - Commands: commands.md
      - Bringing a URDF robot: urdf.md
      - Parameters, sweeps and the Resolver: parameters.md
      - Statics: statics.md
      - Trajectories: trajectories.md
      - Reproducibility: reproducibility.md
      - Extending: extending.md
  - API reference: api.md
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            heading_level: 3
            filters: ["!^_"]
validation:
  links:
    absolute_links: relative_to_docs
    unrecognized_links: warn
