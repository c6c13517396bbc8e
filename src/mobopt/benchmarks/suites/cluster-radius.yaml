suite: cluster-radius
title: "Optimal cluster radius vs N (thesis ch. 6)"
description: >-
  Optimal cluster radius against the number of nodes N (thesis ch. 6: L = 20, W = 10, T = 20,
  M = 40, R0 = 1, P = 1), for the continuous model and the exact-hop ring model; the closed-form
  exact method against a grid search and scipy's bounded scalar search.
notes: >-
  The thesis's continuous model has its optima R* at about 6.15, 4.33, 3.52 and 3.04 for N = 200,
  400, 600 and 800 (mobopt's evaluation of the formula; the thesis prints no R* value). The table "cluster radius R* vs N" below gives the radius each method returns.
  The energy uses the corrected constant a4 (the thesis drops the M·T·P factor); that does not
  move R*. The energy function is not convex (a3 < 0), so a local search may return a boundary or a
  non-global stationary point, which the gap columns reveal.
runs:
  - problem: cluster-radius
    name: radius-vs-n
    generate:
      nodes: [100, 200, 300, 400, 500, 600, 700, 800, 1000]
      model: [continuous, exact-hop]
      seeds: [0]
    methods: [exact, grid, numeric]
    size: nodes
    scale: {nodes: linear}
  - problem: cluster-radius
    name: bundled
    instances: ["bundled:cluster-radius-*.yaml"]
    methods: [exact, grid, numeric]
    size: nodes
studies:
  - title: cluster radius R* vs N
    problem: cluster-radius
    run: radius-vs-n
    x: nodes
    y: solution.radius
    facet: model
    ylabel: R* (m)
  - title: energy per tour vs N
    problem: cluster-radius
    run: radius-vs-n
    x: nodes
    y: objective
    facet: model
    ylabel: E* (J per tour)
  - title: hops from member to head vs N
    problem: cluster-radius
    run: radius-vs-n
    x: nodes
    y: solution.hops
    facet: model
    methods: [exact]
