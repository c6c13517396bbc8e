suite: atlas-ch4
title: "Chapter 4, \xA74.2\u20134.5: shortest viable paths (SVPP, k-SVPP)"
description: "Reproduction atlas: L1147: 200 \xD7 200 m field with obstacles, n =\
  \ 10\u201350, v = 1\u20136 m/s (u_M = 1, R = v), a small g, 20 instances per (n,\
  \ v); no coordinates published."
runs:
- problem: svpp
  name: lengths
  generate:
    n:
    - 20
    - 30
    - 40
    - 50
    speed: 3.0
    seeds:
    - 1
    - 2
    - 3
    - 4
    - 5
  methods:
  - thesis
  - thesis-exact-order
  time_limit: 300.0
- problem: svpp
  name: speed
  generate:
    n: 20
    speed:
    - 1.0
    - 2.0
    - 3.0
    - 4.0
    - 5.0
    - 6.0
    seeds:
    - 1
    - 2
    - 3
    - 4
    - 5
  methods:
  - thesis
  time_limit: 300.0
- problem: svpp
  name: layout
  generate:
  - n:
    - 20
    - 50
    connected: false
    seeds:
    - 1
    - 2
    - 3
    - 4
    - 5
  - n:
    - 20
    - 50
    base: centre
    seeds:
    - 1
    - 2
    - 3
    - 4
    - 5
  methods:
  - thesis
  time_limit: 300.0
- problem: svpp
  name: energy
  generate:
    n: 50
    load:
    - central
    - southwest
    - r-low
    - r-high
    base: centre
    seeds:
    - 1
    - 2
    - 3
    - 4
    - 5
  methods:
  - thesis
  time_limit: 300.0
- problem: k-svpp
  name: k3
  generate:
    n: 50
    k: 3
    speed: 3.0
    seeds:
    - 1
    - 2
    - 3
    - 4
    - 5
    - 6
    - 7
    - 8
  methods:
  - k-svpp-thesis
  - k-splitour
  time_limit: 300.0
