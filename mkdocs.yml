# The documentation site: `mkdocs build --strict` (MkDocs + Material + mkdocstrings).
site_name: devdraw
site_description: Developmental robot imitation learning with Multiple Timescales RNNs
docs_dir: docs
site_dir: site
use_directory_urls: true
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

nav:
  - Home: README.md
  - Tutorials:
      - An MTRNN on your own (N, T, D) array: tutorials/own-array.md
      - Recognise and generate: tutorials/recognise-and-generate.md
      - The MTRNN in torch, step by step: tutorials/torch-and-stepping.md
  - Reference:
      - Architecture: architecture.md
      - The MTRNN: mtrnn.md
      - The NAO arm: nao.md
      - "Paper 1: drawing": drawing.md
      - "Paper 2: the world": world.md
      - "Paper 2: the viewpoint experiment": viewpoint.md
      - "Paper 2: the trained networks": trained-networks.md
      - Sweeps: sweep.md
      - Reliability: reliability.md
      - Deviations from the papers: deviations.md
  - API:
      - devdraw: api/devdraw.md
      - devdraw.mtrnn: api/mtrnn.md
      - devdraw.torch: api/torch.md
      - devdraw.arm: api/arm.md
      - devdraw.envs: api/envs.md
      - devdraw.formats: api/formats.md
      - devdraw.analysis: api/analysis.md
      - devdraw.stats: api/stats.md
      - devdraw.drawing: api/drawing.md
      - devdraw.viewpoint.world: api/viewpoint-world.md
      - devdraw.viewpoint.learning: api/viewpoint-learning.md
      - devdraw.sweep: api/sweep.md
      - devdraw._core (Rust extension): api/core.md

# Every check MkDocs has is a warning (and so, with strict, an error), except one kind of link:
# the pages link to files of the repository outside docs/ (../results/…, ../examples/…), which
# the site does not contain. MkDocs has no setting for those apart from a broken link inside
# docs/ (both are links.not_found), so docs_hooks/links.py lowers to INFO exactly the messages
# about a link that leads out of docs/ to a file or folder that exists in the repository. A
# missing page, anchor or image inside docs/, or a link out of docs/ to nothing, stays a warning.
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

hooks:
  - docs_hooks/links.py

markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - tables
  - pymdownx.superfences
  - pymdownx.highlight:
      anchor_linenums: true
  - pymdownx.inlinehilite

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            # Run from the repository root: Griffe resolves this path against the working directory.
            extensions:
              - docs_hooks/sphinx_roles.py:SphinxRoles
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            merge_init_into_class: true
            heading_level: 2
            show_if_no_docstring: true
            allow_inspection: false
