r"""The linear assignment problem by shortest augmenting paths, in numpy.

.. math::

    \min \sum_{i,j} c_{ij} x_{ij}\quad\text{s.t.}\quad \sum_j x_{ij} = 1\ \forall i,\quad
    \sum_i x_{ij} = 1\ \forall j,\quad x_{ij}\in\{0,1\},

with :math:`c_{ij}=+\infty` for a forbidden pair. The dual :math:`\max \sum_i u_i + \sum_j v_j`,
:math:`u_i + v_j \le c_{ij}`, is kept feasible throughout; each row in turn is assigned along a
shortest path of reduced costs :math:`c_{ij} - u_i - v_j \ge 0` from it to a free column (Dijkstra
over the columns, one vectorised row scan per step), then the duals are raised so that the path's
arcs stay tight, and the path is flipped. This is the shortest augmenting path method of Jonker and
Volgenant in the form of Crouse (IEEE TAES 52(4), 2016), which SciPy's
``linear_sum_assignment`` also implements in C. It is here because the exact ATSP method needs one
assignment per run, and importing ``scipy.optimize`` for it costs about 0.4 s, far more than the
assignment itself (0.5 ms at n = 17, 4 ms at n = 71, 0.11 s at n = 443).

Each Dijkstra scans every column at most once, so the method ends after at most :math:`n^2`
scans whatever the costs (integers, floats, ties). Rows are taken in order, columns are scanned
in SciPy's order, ties go the same way and the reduced costs are summed in the same order, so the
assignment is SciPy's own, tie for tie: the FGM and patching tours (and the results reported with
them) do not depend on which of the two solved the assignment. ``tests/test_atsp_lap.py`` checks
that on random, tied, float, infeasible and TSPLIB matrices.
"""

from __future__ import annotations

import numpy as np

__all__ = ["linear_assignment"]


def linear_assignment(cost: np.ndarray) -> np.ndarray:
    """Column of each row in a minimum-cost perfect assignment of the square matrix ``cost``.

    Entries ``+inf`` are forbidden pairs. Raises ``ValueError`` when no assignment avoids them, or
    when ``cost`` is not square or holds NaN or ``-inf``.
    """
    c = np.asarray(cost, dtype=float)
    if c.ndim != 2 or c.shape[0] != c.shape[1]:
        raise ValueError(f"the cost matrix must be square, got shape {c.shape}")
    n = c.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    if np.isnan(c).any() or np.isneginf(c).any():
        raise ValueError("the cost matrix holds NaN or -inf")
    inf = np.inf
    u = np.zeros(n)
    v = np.zeros(n)
    col4row = np.full(n, -1, dtype=np.int64)
    row4col = np.full(n, -1, dtype=np.int64)
    shortest = np.empty(n)
    path = np.empty(n, dtype=np.int64)
    scanned = np.zeros(n, dtype=bool)
    for cur in range(n):
        shortest.fill(inf)
        path.fill(-1)
        scanned.fill(False)
        # the columns not scanned yet, in SciPy's order (reversed, then swap-removed)
        remaining = np.arange(n - 1, -1, -1, dtype=np.int64)
        left = n
        rows_seen = [cur]
        i, min_val, sink = cur, 0.0, -1
        while sink < 0:
            rem = remaining[:left]
            r = ((min_val + c[i, rem]) - u[i]) - v[rem]
            better = r < shortest[rem]
            cols = rem[better]
            shortest[cols] = r[better]
            path[cols] = i
            sp = shortest[rem]
            k = int(np.argmin(sp))
            low = sp[k]
            if low == inf:
                raise ValueError(
                    "cost matrix is infeasible: no assignment avoids the forbidden entries"
                )
            # among the ties the last free column in scan order (the search ends there), else the first
            ties = np.flatnonzero(sp == low)
            free = ties[row4col[rem[ties]] < 0]
            if len(free):
                k = int(free[-1])
            j = int(rem[k])
            min_val = low
            scanned[j] = True
            remaining[k] = remaining[left - 1]
            left -= 1
            if row4col[j] < 0:
                sink = j
            else:
                i = int(row4col[j])
                rows_seen.append(i)
        # raise the duals: the arcs of the shortest-path tree stay tight, no reduced cost turns negative
        u[cur] += min_val
        for r_ in rows_seen[1:]:
            u[r_] += min_val - shortest[col4row[r_]]
        v[scanned] -= min_val - shortest[scanned]
        # flip the path
        j = sink
        while True:
            i = int(path[j])
            row4col[j] = i
            col4row[i], j = j, col4row[i]
            if i == cur:
                break
    return col4row
