suite: atlas-ch5
title: 'Chapter 5: unequal-cluster routing with a bus-mounted sink'
description: "Reproduction atlas: Table parameter (L2235\u20132256): 100 \xD7 100\
  \ m, 250 nodes, 4000/400 bit, 1 J, \u03B2 = 0.1, \u03B3 = 2, k = 30, \u03B1 \u2208\
  \ [0.2, 0.6], R0 \u2208 [10, 50], ranges 30 m, 100 runs. The bus route is not given."
runs:
- problem: cluster-protocol
  name: layouts
  generate:
    count: 250
    layout:
    - uniform
    - non-uniform
    seeds:
    - 1
    - 2
    - 3
    - 4
    - 5
    - 6
    - 7
    - 8
    - 9
    - 10
  methods:
  - corrected
  - thesis
  - masp
  - mobicluster
  time_limit: 600.0
- problem: cluster-protocol
  name: r0
  generate:
    count: 250
    R0:
    - 10.0
    - 20.0
    - 30.0
    - 40.0
    - 50.0
    alpha: 0.4
    seeds:
    - 1
    - 2
    - 3
  methods:
  - corrected
  time_limit: 600.0
- problem: cluster-protocol
  name: alpha
  generate:
    count: 250
    alpha:
    - 0.2
    - 0.3
    - 0.4
    - 0.5
    - 0.6
    R0: 30.0
    seeds:
    - 1
    - 2
    - 3
  methods:
  - corrected
  time_limit: 600.0
