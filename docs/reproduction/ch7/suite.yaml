suite: atlas-ch7
title: 'Chapter 7: target bus-stop selection'
description: "Reproduction atlas: L2893\u20132897: 400 sensors, eastern suburbs of\
  \ Sydney, 37 stops on 5 lines (headways 10, 6, 13, 8, 15 min), Gaussian arrival\
  \ and stop times (parameters not given), \u0394 = 1.5 min, \u03B1 = 0.997, \u03B2\
  \ = 1 s."
runs:
- problem: target-selection
  name: event-a
  generate:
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
  - exact
  - umdpc
  - stash
  - stash-bus
  time_limit: 60.0
- problem: target-selection
  name: delta
  generate:
    delta:
    - 24.0
    - 48.0
    - 72.0
    - 78.0
    - 90.0
    - 102.0
    seeds:
    - 1
    - 2
    - 3
    - 4
    - 5
  methods:
  - exact
  - umdpc
  time_limit: 60.0
- problem: target-selection
  name: beta
  generate:
    beta:
    - 1.0
    - 2.0
    - 2.5
    - 3.0
    seeds:
    - 1
    - 2
    - 3
    - 4
    - 5
  methods:
  - umdpc
  time_limit: 60.0
- problem: target-selection
  name: calibration
  generate:
    delta:
    - 24.0
    - 72.0
    - 78.0
    - 90.0
    arrival_std:
    - - 5.0
      - 15.0
    - - 10.0
      - 60.0
    stop_mean:
    - - 10.0
      - 40.0
    - - 30.0
      - 60.0
    seeds:
    - 1
    - 2
  methods:
  - exact
  - umdpc
  time_limit: 60.0
