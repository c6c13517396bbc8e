suite: atlas-ch6
title: 'Chapter 6: cluster-based compressive collection'
description: "Reproduction atlas: L2633\u20132636: 20 \xD7 10 field, sink on the long\
  \ edge, T = 20, N = 200\u2013800, M = 40, R0 = 1, P = 1; 30 networks per N."
runs:
- problem: cluster-radius
  name: radius
  generate:
    nodes:
    - 200
    - 400
    - 600
    - 800
    seeds:
    - 1
  methods:
  - exact
  time_limit: 60.0
