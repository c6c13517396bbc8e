suite: l1-phase-transition
title: l1 recovery across the Donoho-Tanner phase transition (thesis ch. 6)
description: 'Basis pursuit (HiGHS LP) against OMP and CoSaMP across the Donoho-Tanner phase transition
  (thesis ch. 6 compressive data collection): share of recovered columns against rho = k/M for three undersampling
  ratios delta = M/N, with signed (+-1) and Gaussian amplitudes.'
notes: N = 64 nodes, Gaussian Phi, DCT basis; each instance holds 8 columns (slots), each an independent
  k-sparse signal, and a column counts as recovered when its relative error is at most 1e-3. The weak
  threshold of basis pursuit (Donoho-Maleki-Montanari 2009; Amelunxen-Lotz-McCoy-Tropp 2014) is rho_W
  = 0.27 at delta = 0.25, 0.386 at delta = 0.5 and 0.536 at delta = 0.75 (interpolated from the table
  in docs/problems/l1-recovery.md); at this small N the transition is wide (about 0.1 to 0.15 in rho) and sits slightly
  above rho_W. Greedy methods look better with Gaussian amplitudes than with +-1 amplitudes, the case
  that separates them from basis pursuit. `objective` is the l1 norm of the coefficients, so gaps here
  compare l1 norms (a failed recovery may have a smaller or larger norm); the study tables are the meaningful
  figures.
runs:
- problem: l1-recovery
  name: transition
  generate:
  - nodes: 64
    measurements: 16
    sparsity: [2, 3, 4, 5, 6, 7, 8, 10]
    slots: 8
    amplitudes: [sign, gaussian]
    seeds: [1, 2]
  - nodes: 64
    measurements: 32
    sparsity: [4, 7, 10, 12, 14, 16, 19, 22]
    slots: 8
    amplitudes: [sign, gaussian]
    seeds: [1, 2]
  - nodes: 64
    measurements: 48
    sparsity: [8, 13, 18, 22, 26, 29, 34, 38]
    slots: 8
    amplitudes: [sign, gaussian]
    seeds: [1, 2]
  methods: [bp-highs, omp, cosamp]
  time_limit: 30.0
  size: sparsity
  scale: {seeds: count}
studies:
- title: recovered share vs rho, +-1 amplitudes
  problem: l1-recovery
  x: sparsity / measurements
  y: metrics.columns_recovered
  facet: measurements / nodes
  where: {amplitudes: sign}
  xlabel: rho = k / M
  ylabel: share of columns recovered
- title: recovered share vs rho, Gaussian amplitudes
  problem: l1-recovery
  x: sparsity / measurements
  y: metrics.columns_recovered
  facet: measurements / nodes
  where: {amplitudes: gaussian}
  xlabel: rho = k / M
  ylabel: share of columns recovered
- title: median relative error vs rho, +-1 amplitudes
  problem: l1-recovery
  x: sparsity / measurements
  y: metrics.relative_error
  agg: median
  facet: measurements / nodes
  where: {amplitudes: sign}
  logy: true
  xlabel: rho = k / M
scale: 1.0
