# The documentation site: `mkdocs build --strict` (tests/test_docs_site.py builds it with warnings
# as errors). Math is typeset by the KaTeX bundled in the package (no network); the notebooks of
# examples/ and the KaTeX files are added by docs/hooks/mobopt_site.py.
site_name: mobopt
site_description: Exact models, thesis heuristics and certified gaps for mobility problems in wireless networks
docs_dir: docs
use_directory_urls: false
strict: true
theme:
  name: mkdocs
  navigation_depth: 3
  highlightjs: false
exclude_docs: |
  hooks/
  benchmarks/*_raw/
hooks:
  - docs/hooks/mobopt_site.py
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
extra_css:
  - assets/katex/katex.min.css
  - assets/site.css
extra_javascript:
  - assets/katex/katex.min.js
  - assets/katex/auto-render.min.js
  - assets/katex/render.js
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            extensions:
              - docs/hooks/griffe_roles.py:RstRoles
nav:
  - Home: README.md
  - Contract: contract.md
  - Problems:
      - Drones (sdd, kdd, ekdd, mindd): problems/drones.md
      - Covering (set-cover, max-cover): problems/cover.md
      - Target selection: problems/target-selection.md
      - ATSP: problems/atsp.md
      - SVPP and k-SVPP: problems/svpp.md
      - Cluster radius: problems/cluster-radius.md
      - Cluster protocol: problems/cluster-protocol.md
      - Minimum threat: problems/min-threat.md
      - l1 recovery: problems/l1-recovery.md
      - Tracking: problems/tracking.md
  - Benchmarks:
      - Overview: benchmarks/README.md
      - Suite reports: benchmarks/suites/index.md
      - Drones: benchmarks/drones.md
      - ATSP: benchmarks/atsp.md
      - Covering: benchmarks/cover.md
      - SVPP: benchmarks/svpp.md
      - Target selection: benchmarks/target_selection.md
      - Cluster radius: benchmarks/cluster_radius.md
      - Cluster protocol: benchmarks/cluster_protocol.md
      - Minimum threat: benchmarks/min_threat.md
      - l1 recovery: benchmarks/l1_recovery.md
      - Tracking: benchmarks/tracking.md
      - Start-up: benchmarks/startup.md
  - Notebooks:
      - Overview: notebooks/index.md
      - Drones on Campolide: notebooks/drones-campolide.md
      - ATSP: notebooks/atsp.md
      - l1 phase transition: notebooks/l1-phase-transition.md
      - Viable paths: notebooks/viable-paths.md
  - API reference: reference/api.md
