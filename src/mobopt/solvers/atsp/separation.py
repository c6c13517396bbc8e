"""Subtour separation for the DFJ model: strongly connected components of the support graph, then
Stoer-Wagner minimum cuts on fractional points. Public for every model with subtour rows (the
ATSP cut loop, the SVPP MILP)."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

__all__ = ["arc_index", "separate_subtours", "strong_components"]


def arc_index(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tails, heads of the n(n-1) arcs (row-major, i != j) and the (n, n) column-index matrix."""
    ii, jj = np.nonzero(~np.eye(n, dtype=bool))
    col = -np.ones((n, n), dtype=np.int64)
    col[ii, jj] = np.arange(len(ii))
    return ii, jj, col


_arc_index = arc_index  # the name used before the package split


def strong_components(n: int, tails: np.ndarray, heads: np.ndarray) -> tuple[int, np.ndarray]:
    """Strongly connected components of the digraph on 0..n-1 with arcs ``tails[k] -> heads[k]``:
    (their number, the component label of each vertex). Tarjan's algorithm without recursion,
    O(n + m); the support graphs of LP points have a few arcs per city, so plain Python is faster
    here than importing ``scipy.sparse.csgraph``."""
    order = np.argsort(tails, kind="stable")
    heads_by_tail = np.asarray(heads)[order].tolist()
    starts = np.searchsorted(np.asarray(tails)[order], np.arange(n + 1)).tolist()
    index = [-1] * n
    low = [0] * n
    on_stack = [False] * n
    label = [-1] * n
    stack: list[int] = []
    count = 0
    k = 0
    for root in range(n):
        if index[root] >= 0:
            continue
        work = [(root, starts[root])]
        index[root] = low[root] = count
        count += 1
        stack.append(root)
        on_stack[root] = True
        while work:
            v, pos = work[-1]
            if pos < starts[v + 1]:
                work[-1] = (v, pos + 1)
                w = heads_by_tail[pos]
                if index[w] < 0:
                    index[w] = low[w] = count
                    count += 1
                    stack.append(w)
                    on_stack[w] = True
                    work.append((w, starts[w]))
                elif on_stack[w] and index[w] < low[v]:
                    low[v] = index[w]
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                if low[v] < low[parent]:
                    low[parent] = low[v]
            if low[v] == index[v]:
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    label[w] = k
                    if w == v:
                        break
                k += 1
    return k, np.array(label, dtype=np.int64)


def separate_subtours(
    n: int,
    tails: np.ndarray,
    heads: np.ndarray,
    x: np.ndarray,
    *,
    tol: float = 1e-6,
    min_cut: bool = True,
    shrink: bool = False,
) -> list[frozenset[int]]:
    r"""Subsets :math:`S` whose subtour constraint the point ``x`` violates.

    First the strongly connected components of the support graph :math:`\{a: x_a > tol\}`
    (every one is violated when there are several). When the support is strongly connected and
    ``min_cut`` is set, a global minimum cut: under the degree equations
    :math:`x(\delta^+(S)) = x(\delta^-(S))`, so :math:`S` is violated exactly when its cut in the
    undirected graph with weights :math:`w_{ij}=x_{ij}+x_{ji}` is below 2. Stoer–Wagner finds
    that minimum cut in :math:`n-1` phases (:math:`O(n^2)` vectorised steps), and every phase's
    cut that is below 2 is returned too. Each set is given as its smaller side.

    With ``shrink`` the minimum cut is searched on the graph with every arc of value
    :math:`x_a \ge 1 - tol/2` contracted. That loses no violated set: a set that separates the two
    ends of such an arc has :math:`x(\delta^+(S)) \ge x_a` or :math:`x(\delta^-(S)) \ge x_a`, so its
    cut is at least :math:`2 - tol`, above the threshold. LP points have most arcs at 1, so the
    graph Stoer–Wagner runs on is several times smaller (its cost is quadratic in its size; on the
    LP points of ftv170 the separation takes 0.03 s instead of 0.39 s); the phase cuts, and hence
    the cuts returned besides the minimum one, differ. The ATSP cut loop contracts; the SVPP
    MILP does not (its reported times are with the full graph).
    """
    keep = x > tol
    u, v = tails[keep], heads[keep]
    k, lab = strong_components(n, u, v)
    found: dict[frozenset[int], None] = {}

    def add(S: Iterable[int]) -> None:
        S = set(int(s) for s in S)
        if len(S) > n // 2:
            S = set(range(n)) - S
        if 2 <= len(S) <= n - 1:
            found.setdefault(frozenset(S), None)

    if k > 1:
        for comp in range(k):
            add(np.nonzero(lab == comp)[0])
        return list(found)
    if not min_cut or n < 4:
        return []
    xk = x[keep]
    group = np.arange(n)
    members: list[list[int]] = [[i] for i in range(n)]
    if shrink:
        group, members = _contract(n, u[xk >= 1.0 - tol / 2], v[xk >= 1.0 - tol / 2])
        if len(members) < 2:
            return []
    m = len(members)
    w = np.zeros((m, m))
    np.add.at(w, (group[u], group[v]), xk)
    w = w + w.T
    np.fill_diagonal(w, 0.0)
    for S in _stoer_wagner_cuts(w, 2.0 - tol):
        add(city for s in S for city in members[s])
    return list(found)


def _contract(n: int, tails: np.ndarray, heads: np.ndarray) -> tuple[np.ndarray, list[list[int]]]:
    """Merge the two ends of every listed arc: (group of each city, cities of each group). The
    groups are the components of the arcs taken both ways (:func:`strong_components`), numbered
    by their least city."""
    _, lab = strong_components(n, np.concatenate([tails, heads]), np.concatenate([heads, tails]))
    _, first = np.unique(lab, return_index=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first)] = np.arange(len(first))
    group = rank[lab]
    members: list[list[int]] = [[] for _ in range(len(first))]
    for a, g in enumerate(group.tolist()):
        members[g].append(a)
    return group, members


def _stoer_wagner_cuts(w: np.ndarray, below: float) -> list[list[int]]:
    """Every cut-of-the-phase of Stoer–Wagner on the symmetric weights ``w`` whose value is
    below ``below`` (the global minimum cut is one of the phase cuts)."""
    w = np.array(w, dtype=float)
    n = w.shape[0]
    groups: list[list[int]] = [[i] for i in range(n)]
    alive = np.ones(n, dtype=bool)
    out = []
    for _ in range(n - 1):
        idx = np.nonzero(alive)[0]
        first = int(idx[0])
        conn = w[first].copy()
        conn[~alive] = -np.inf
        conn[first] = -np.inf
        prev, last = first, first
        for _ in range(len(idx) - 1):
            z = int(np.argmax(conn))
            value = conn[z]
            conn[z] = -np.inf
            conn += w[z]
            prev, last = last, z
        if value < below:
            out.append(list(groups[last]))
        # merge `last` into `prev`
        w[prev] += w[last]
        w[:, prev] += w[:, last]
        w[prev, prev] = 0.0
        w[last] = 0.0
        w[:, last] = 0.0
        alive[last] = False
        groups[prev].extend(groups[last])
    return out
