suite: atlas-ch8
title: 'Chapter 8: drone deployment (SDD, kDD, EkDD, MinDD)'
description: "Reproduction atlas: Table table_parameter (L3514\u20133543): NLoS A\
  \ = 145.4, B = 37.5, P_tx = 20 dBm, N0 = \u2212104 dBm, h = 50 m, \u03B1 = 15 dB,\
  \ \u03B3 \u2208 [0.90, 0.98], s = 4\u20138 m/s, W = 100 MHz, W_max = 2 MHz, h_R\
  \ = 10 m; Momo check-ins in a 1059 \xD7 721 m district (private); four recharging\
  \ poles at the graph's corners; EkDD k = 8 against kDD k = 4 (L3701)."
runs:
- problem: mindd
  name: gamma
  generate:
    family: street
    graph: campolide
    window_width: 1059.0
    window_height: 721.0
    total_ue: 350.0
    hotspots: 5
    spread: 60.0
    gamma: &id001
    - 0.9
    - 0.92
    - 0.94
    - 0.96
    - 0.98
    seeds: &id002
    - 1
    - 2
    - 3
    - 4
    - 5
  methods:
  - exact
  time_limit: 60.0
- problem: mindd
  name: gamma-weekend
  generate:
    family: street
    graph: campolide
    window_width: 1059.0
    window_height: 721.0
    total_ue: 210.0
    hotspots: 3
    spread: 120.0
    gamma: *id001
    seeds: *id002
  methods:
  - exact
  time_limit: 60.0
- problem: ekdd
  name: speed
  generate:
    family: street
    graph: campolide
    window_width: 1059.0
    window_height: 721.0
    total_ue: 350.0
    hotspots: 5
    spread: 60.0
    k: 8
    recharge: corners
    speed:
    - 4.0
    - 5.0
    - 6.0
    - 7.0
    - 8.0
    seeds: *id002
  methods:
  - exact
  time_limit: 60.0
- problem: kdd
  name: kdd4
  generate:
    family: street
    graph: campolide
    window_width: 1059.0
    window_height: 721.0
    total_ue: 350.0
    hotspots: 5
    spread: 60.0
    k: 4
    seeds: *id002
  methods:
  - exact
  time_limit: 60.0
- problem: kdd
  name: kdd4-weekend
  generate:
    family: street
    graph: campolide
    window_width: 1059.0
    window_height: 721.0
    total_ue: 210.0
    hotspots: 3
    spread: 120.0
    k: 4
    seeds: *id002
  methods:
  - exact
  time_limit: 60.0
