suite: atlas-ch3
title: 'Chapter 3: sink tracking (TPM + robust EKF)'
description: "Reproduction atlas: Table simpara (L567\u2013589): 550 nodes in 30 \xD7\
  \ 30 m, 5 anchors, d0 = 1.5 m, \u0394t = 1 s, N = 0.1 I, Q = R = I, \u03B3 = 0.7,\
  \ \u03B7 = 0.05, \u03BE = 10. Not given: layout, radio range, a, \u03B5, motion\
  \ speeds, horizon."
runs:
- problem: tracking
  name: thesis
  generate:
    domain:
    - physical
    - tpm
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
    - 11
    - 12
    - 13
    - 14
    - 15
    - 16
    - 17
    - 18
    - 19
    - 20
  methods:
  - rekf
  time_limit: 120.0
- problem: tracking
  name: radio
  generate:
    domain: tpm
    radio_range:
    - 1.5
    - 2.0
    - 2.5
    - 3.0
    - 4.0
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
  - rekf
  time_limit: 120.0
- problem: tracking
  name: search
  generate:
    domain:
    - physical
    - tpm
    radio_range:
    - 1.5
    - 2.0
    a:
    - 0.5
    - 1.0
    epsilon:
    - 0.0
    - 0.1
    seeds:
    - 1
    - 2
    - 3
  methods:
  - rekf
  time_limit: 120.0
