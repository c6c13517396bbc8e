"""The per-source heap Dijkstra with a cutoff that the vectorised
:func:`mobopt.instances.streets.bounded_distances` replaced: plain Python, same output order. The
tests compare the vectorised search with it (and both with networkx)."""

from __future__ import annotations

import heapq
import math

import numpy as np

from mobopt.instances.streets import DIST_TOL


def heap_bounded_distances(adjacency, cutoff_m: float, sources=None):
    """(rows, cols, distances) of every pair within ``cutoff_m``, source by source in settle order."""
    n = adjacency.shape[0]
    indptr, indices, weights = (
        adjacency.indptr.tolist(),
        adjacency.indices.tolist(),
        adjacency.data.tolist(),
    )
    limit = cutoff_m * (1.0 + DIST_TOL) + DIST_TOL
    rows, cols, dists = [], [], []
    for s in range(n) if sources is None else [int(v) for v in sources]:
        best, heap, done = {s: 0.0}, [(0.0, s)], set()
        while heap:
            d, u = heapq.heappop(heap)
            if u in done:
                continue
            done.add(u)
            rows.append(s)
            cols.append(u)
            dists.append(d)
            for j in range(indptr[u], indptr[u + 1]):
                v, nd = indices[j], d + weights[j]
                if nd <= limit and nd < best.get(v, math.inf):
                    best[v] = nd
                    heapq.heappush(heap, (nd, v))
    return (
        np.asarray(rows, dtype=np.int64),
        np.asarray(cols, dtype=np.int64),
        np.asarray(dists, dtype=float),
    )
