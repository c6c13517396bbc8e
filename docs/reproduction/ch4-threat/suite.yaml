suite: atlas-ch4-threat
title: "Chapter 4, \xA74.7: minimum-threat navigation"
description: "Reproduction atlas: Sims 1\u20135 (Figs 8\u201314); agent coordinates\
  \ are not published, so mobopt's bundled instances are placed to give the thesis's\
  \ \u03B8*."
runs:
- problem: min-threat
  name: sims
  instances:
  - bundled:min-threat-sim*.yaml
  methods:
  - exact
  - thesis
  - name: thesis
    label: thesis-viable-bfs
    options:
      search: viable-bfs
  time_limit: 120.0
