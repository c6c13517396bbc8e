suite: svpp
title: "Shortest viable paths: the thesis heuristic against certified bounds (thesis ch. 4)"
description: >-
  SVPP and k-SVPP on generated fields of n sensors read at speed v: the thesis's pipeline (an ATSP
  order by FGM, then the direction dynamic programme), the same with the exact ATSP order, the
  order local search, and for small n the Held-Karp optimum and the exact MILP; for k = 2 and 3,
  the k-splitour of the thesis against the corrected k-SVPP rule. Every run resumes from
  results.csv and scales out with --workers or --dask.
notes: >-
  The thesis methods report a bound (the TSP over shortest tangents), so the gap of every row is
  certified even where no exact run finishes. Held-Karp and the MILP run on n = 10 only. With
  --scale X the seeds grow X-fold (20 per cell at X = 1, as in docs/benchmarks/svpp.md).
runs:
  - problem: svpp
    name: gaps
    generate:
      n: [10, 20, 30, 40, 50]
      speed: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
      load: uniform
      data: 0.02
      seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
    methods:
      - thesis
      - thesis-exact-order
      - local-search
    time_limit: 10.0
    size: n
    scale: {seeds: count}
  - problem: svpp
    name: small
    generate:
      n: [10]
      speed: [1.0, 3.0, 6.0]
      seeds: [1, 2, 3, 4, 5]
    methods: [held-karp, exact, thesis]
    time_limit: 60.0
    size: n
    scale: {seeds: count}
  - problem: k-svpp
    name: k-gaps
    generate:
      n: [10, 20, 30, 40, 50]
      speed: [1.0, 3.0, 6.0]
      k: [2, 3]
      seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
    methods:
      - k-splitour
      - k-svpp-thesis
      - {name: k-svpp, label: k-svpp-replan-thesis, options: {replan: thesis}}
      - k-svpp
    time_limit: 30.0
    size: n
    scale: {seeds: count}
studies:
  - title: SVPP gap to the best bound vs n
    description: Mean over the seeds of the gap to the best proven bound; one panel per speed.
    problem: svpp
    run: gaps
    x: n
    y: gap_to_bound
    facet: speed
    methods: [thesis, thesis-exact-order, local-search]
  - title: k-SVPP, longest tour vs n
    problem: k-svpp
    run: k-gaps
    x: n
    y: objective
    facet: k
    methods: [k-splitour, k-svpp-thesis, k-svpp-replan-thesis, k-svpp]
