# The documentation site: `python3 scripts/docs.py build SITE` assembles target/docs_src from
# docs/, the README and the crate READMEs, then runs `mkdocs build --strict` with this file.
site_name: fvsc
site_description: Robust control of rigid robot arms — PD + fuzzy variable structure compensation, in Rust and Python
docs_dir: target/docs_src
strict: true
# Pages reached by links rather than the navigation: the comparison's reports, and rustdoc's
# license file inside the copied Rust API.
not_in_nav: |
  /compare/
  /rust/
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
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
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true
nav:
  - Home: index.md
  - Tutorials: tutorials.md
  - Using it:
      - Python: python.md
      - Control laws: control-laws.md
      - Studies: studies.md
      - The experiment layer: experiment-layer.md
      - Embedding and processor in the loop: embedding.md
  - Results:
      - The paper's experiment: paper.md
      - The realistic loop: realistic-loop.md
      - A fair comparison: comparison.md
  - Correctness and speed:
      - Dynamics: dynamics.md
      - The fuzzy engine: fuzzy.md
      - Closed-loop speed: closed-loop-speed.md
      - Guarantees: guarantees.md
  - API:
      - Python: api/python.md
      - Rust: api/rust.md
  - Crates:
      - puma-dyn: crates/puma-dyn.md
      - fvsc-core: crates/fvsc-core.md
      - fvsc-sim: crates/fvsc-sim.md
      - fvsc-cli: crates/fvsc-cli.md
      - fvsc-link: crates/fvsc-link.md
      - fvsc-pil: crates/fvsc-pil.md
      - fvsc-py: crates/fvsc-py.md
  - Project:
      - Layout: layout.md
      - The test suite: testing.md
      - Changelog: changelog.md
