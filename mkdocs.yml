site_name: expnet
site_description: Experience Networks that ground action in visuo-haptic space (Glover et al., ACRA 2010)
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
    - toc.integrate  # the page's contents in the left sidebar: the right one's width goes to the page
  palette:
    - scheme: default
      primary: indigo
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - Your own senses: tutorials/senses.md
      - Your own goal: tutorials/goals.md
      - Your own robot: tutorials/robot.md
      - ROS 2: tutorials/ros2.md
      - Many seeds: tutorials/sweeps.md
      - Your own study: tutorials/your-study.md
  - The paper, reproduced: paper.md
  - "Beyond the paper: two objects": two-objects.md
  - Performance and scale: performance.md
  - Design:
      - Design: design.md
      - Our reading of the equations: reading.md
      - The simulated robot: simulation.md
      - Reliability: reliability.md
      - The EN as a library: library.md
      - ROS 2 reference: ros2.md
      - Layout: layout.md
  - API reference:
      - expnet: api/expnet.md
      - expnet.core: api/core.md
      - expnet.robot: api/robot.md
      - expnet.sim: api/sim.md
      - expnet.ros2: api/ros2.md
      - expnet.viz: api/viz.md
      - expnet.io: api/io.md
      - expnet.studies: api/studies.md
      - expnet.sweep: api/sweep.md
      - expnet.peers: api/peers.md
extra_css:
  - css/extra.css
  - js/katex/katex.min.css
extra_javascript:  # KaTeX served from the site itself: the equations render offline
  - js/katex/katex.min.js
  - js/katex/contrib/auto-render.min.js
  - js/katex-init.js
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.arithmatex:
      generic: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            show_if_no_docstring: false
validation:
  links:
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn
