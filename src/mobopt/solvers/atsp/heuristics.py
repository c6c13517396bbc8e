"""Tour constructions with a lower bound beside them: the assignment relaxation, Karp's patching,
nearest neighbour and the Frieze-Galbiati-Maffioli repeated assignment (the thesis's choice), and
the methods ``fgm``, ``patching`` and ``nearest-neighbour``."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from mobopt.core.results import Result, Status, Stop
from mobopt.instances.atsp import AtspInstance, cycles_of_successor, tour_length

from .common import _result, _tour_from_successor
from .lap import linear_assignment

__all__ = [
    "assignment",
    "assignment_bound",
    "karp_patch",
    "patching_tour",
    "nearest_neighbour_tour",
    "fgm_tour",
    "fgm_atsp",
    "patching_atsp",
    "nearest_neighbour_atsp",
]


def assignment(cost: np.ndarray, nodes: Sequence[int] | None = None) -> tuple[np.ndarray, float]:
    r"""Minimum-cost cycle cover (assignment with self-loops forbidden).

    Returns the successor array (over ``nodes``, as global city ids) and its cost. Uses
    :func:`mobopt.solvers.atsp.lap.linear_assignment` (shortest augmenting paths, O(n^3), the
    method of SciPy's ``linear_sum_assignment``), which spares an ATSP process the import of
    ``scipy.optimize``. (``scipy.sparse.csgraph.min_weight_full_bipartite_matching``, LAPJVsp,
    was seen not to terminate on floating-point cost matrices, the FGM matrices of SVPP;
    ``tests/test_atsp.py`` keeps such a matrix.)
    """
    if nodes is None:
        sub = np.array(cost, dtype=float)
        ids = np.arange(sub.shape[0])
    else:
        ids = np.asarray(nodes, dtype=np.int64)
        sub = np.array(cost[np.ix_(ids, ids)], dtype=float)
    np.fill_diagonal(sub, np.inf)
    try:
        succ = linear_assignment(sub)
    except ValueError as exc:
        raise ValueError(
            "cost matrix is infeasible: no cycle cover avoids the forbidden arcs"
        ) from exc
    value = float(sub[np.arange(len(ids)), succ].sum())
    return ids[succ], value


def assignment_bound(inst: AtspInstance) -> float:
    r"""The assignment lower bound :math:`z_{AP}\le\mathrm{OPT}`: the cheapest cycle cover.

    Every tour is a cycle cover, so the optimum of the assignment problem (DFJ without
    subtour rows) is a lower bound. It is often within a few percent on ATSP instances
    (ftv*), far weaker on others (p43, br17's zero-cost 2-cycles).
    """
    _, value = assignment(inst.cost)
    return value


def karp_patch(cost: np.ndarray, succ: Sequence[int]) -> list[int]:
    r"""Join the cycles of a cycle cover into one tour by Karp's patching.

    Repeatedly take the cheapest exchange over all pairs of arcs :math:`(a\to a'), (b\to b')` lying
    on different cycles, replacing them by :math:`(a\to b'), (b\to a')` (this merges the two
    cycles), until one cycle is left. O(k n^2) for k cycles.
    """
    c = np.asarray(cost, dtype=float)
    s = np.array(succ, dtype=np.int64)
    n = len(s)
    label = np.empty(n, dtype=np.int64)
    cycles = cycles_of_successor(s)
    for k, cyc in enumerate(cycles):
        label[cyc] = k
    ncyc = len(cycles)
    a = np.arange(n)
    while ncyc > 1:
        here = c[a, s]
        gain = c[a[:, None], s[None, :]] + c[a[None, :], s[:, None]] - here[:, None] - here[None, :]
        gain[label[:, None] == label[None, :]] = np.inf
        k = int(np.argmin(gain))
        x, y = divmod(k, n)
        s[x], s[y] = s[y], s[x]
        label[label == label[y]] = label[x]
        ncyc -= 1
    return _tour_from_successor(s)


def patching_tour(cost: np.ndarray) -> tuple[list[int], float]:
    """Assignment + Karp patching: a tour and the assignment bound (a proof of quality)."""
    succ, value = assignment(cost)
    return karp_patch(cost, succ), value


def nearest_neighbour_tour(cost: np.ndarray, start: int = 0) -> list[int]:
    """Greedy tour: from ``start`` always go to the cheapest unvisited city. O(n^2)."""
    c = np.asarray(cost, dtype=float)
    n = c.shape[0]
    visited = np.zeros(n, dtype=bool)
    t = [int(start)]
    visited[start] = True
    for _ in range(n - 1):
        row = np.where(visited, np.inf, c[t[-1]])
        nxt = int(np.argmin(row))
        visited[nxt] = True
        t.append(nxt)
    return t


def fgm_tour(cost: np.ndarray) -> tuple[list[int], dict[str, Any]]:
    r"""Frieze–Galbiati–Maffioli repeated assignment; returns the tour and what it built.

    Solve the assignment problem on the current city set, keep one representative (the least
    city) of each cycle, and repeat on the representatives until one is left. The union of all
    cycles is a connected Eulerian multigraph; walk an Euler circuit from city 0 and skip cities
    already seen. Under the directed triangle inequality each assignment costs at most OPT and
    there are at most :math:`\lfloor\log_2 n\rfloor` of them, so the tour costs at most
    :math:`\log_2 n\cdot\mathrm{OPT}`.
    """
    c = np.asarray(cost, dtype=float)
    n = c.shape[0]
    nodes = np.arange(n)
    arcs: list[tuple[int, int]] = []
    levels = []
    while len(nodes) > 1:
        succ, value = assignment(c, nodes)
        local = {int(v): k for k, v in enumerate(nodes)}
        local_succ = [local[int(v)] for v in succ]
        reps = []
        for cyc in cycles_of_successor(local_succ):
            g = [int(nodes[u]) for u in cyc]
            arcs += [(g[k], g[(k + 1) % len(g)]) for k in range(len(g))]
            reps.append(min(g))
        levels.append({"cities": int(len(nodes)), "cycles": len(reps), "cost": value})
        nodes = np.array(sorted(reps), dtype=np.int64)
    # Euler circuit (Hierholzer) on the arc multiset, from city 0, then shortcut
    out: dict[int, list[int]] = {}
    for u, v in arcs:
        out.setdefault(u, []).append(v)
    for lst in out.values():
        lst.reverse()
    stack, circuit = [0], []
    while stack:
        v = stack[-1]
        if out.get(v):
            stack.append(out[v].pop())
        else:
            circuit.append(stack.pop())
    circuit.reverse()
    seen = np.zeros(n, dtype=bool)
    tour = []
    for v in circuit:
        if not seen[v]:
            seen[v] = True
            tour.append(v)
    multigraph = float(sum(c[u, v] for u, v in arcs))
    return tour, {"levels": levels, "multigraph_cost": multigraph}


def fgm_atsp(inst: AtspInstance, *, seed: int | None = None, improve: bool = False) -> Result:
    r"""Frieze–Galbiati–Maffioli repeated assignment (see :func:`fgm_tour`).

    Notes
    -----
    Guarantee: at most :math:`\lfloor\log_2 n\rfloor\cdot\mathrm{OPT}` when the costs satisfy the
    directed triangle inequality (none without it). Time: :math:`O(n^3)`, as thesis ch. 4 says:
    the city set at least halves at each level, so the assignment costs
    :math:`n^3 + (n/2)^3 + \dots` form a geometric series. The bound reported is the assignment
    value of the first level, a proven lower bound. ``improve=True`` descends with
    :class:`OrientedLocalSearch` afterwards (then it is no longer the literal algorithm).

    References
    ----------
    .. [1] Frieze, A. M., G. Galbiati, and F. Maffioli. 1982. "On the Worst-Case Performance of
       Some Algorithms for the Asymmetric Traveling Salesman Problem." Networks 12 (1): 23-39.
       doi:10.1002/net.3230120103
    """
    t0 = time.perf_counter()
    tour, built = fgm_tour(inst.cost)
    ap = built["levels"][0]["cost"]
    if improve and inst.n >= 4:
        from .local_search import local_search_tour  # local search builds on these constructions

        tour, _ = local_search_tour(inst.cost, tour)
    return _result(
        inst,
        "fgm",
        Status.FEASIBLE,
        Stop.COMPLETED,
        tour,
        ap,
        t0,
        seed=seed,
        params={"improve": improve},
        metrics={
            "fgm_levels": len(built["levels"]),
            "fgm_multigraph_cost": built["multigraph_cost"],
            "assignment_bound": ap,
        },
    )


def patching_atsp(inst: AtspInstance, *, seed: int | None = None) -> Result:
    r"""Assignment relaxation, then Karp's patching of its cycles (:func:`karp_patch`).

    Notes
    -----
    No constant worst-case guarantee, but excellent in practice on ATSP instances whose
    assignment bound is tight (Karp 1979 shows it is asymptotically optimal for random costs).
    Time :math:`O(n^3)` (assignment) plus :math:`O(k n^2)` for :math:`k` cycles. The bound
    reported is the assignment value, a proven lower bound.

    References
    ----------
    .. [1] Karp, R. M. 1979. "A Patching Algorithm for the Nonsymmetric Traveling-Salesman
       Problem." SIAM Journal on Computing 8 (4): 561-573. doi:10.1137/0208045
    """
    t0 = time.perf_counter()
    tour, ap = patching_tour(inst.cost)
    return _result(
        inst,
        "patching",
        Status.FEASIBLE,
        Stop.COMPLETED,
        tour,
        ap,
        t0,
        seed=seed,
        metrics={"assignment_bound": ap},
    )


def nearest_neighbour_atsp(
    inst: AtspInstance, *, seed: int | None = None, all_starts: bool = True
) -> Result:
    r"""Nearest-neighbour tour from every start city (or only from city 0); the shortest is kept.

    Notes
    -----
    No constant guarantee: up to :math:`\Theta(\log n)` times OPT even for symmetric metric
    costs (Rosenkrantz, Stearns and Lewis 1977), arbitrarily bad without the triangle inequality.
    Time :math:`O(n^2)` per start, :math:`O(n^3)` with all starts.

    References
    ----------
    .. [1] Rosenkrantz, D. J., R. E. Stearns, and P. M. Lewis. 1977. "An Analysis of Several
       Heuristics for the Traveling Salesman Problem." SIAM Journal on Computing 6 (3): 563-581.
       doi:10.1137/0206041
    """
    t0 = time.perf_counter()
    c = inst.cost
    starts = range(inst.n) if all_starts else [0]
    best, best_len = None, math.inf
    for s in starts:
        t = nearest_neighbour_tour(c, s)
        v = tour_length(c, t)
        if v < best_len:
            best, best_len = t, v
    return _result(
        inst,
        "nearest-neighbour",
        Status.FEASIBLE,
        Stop.COMPLETED,
        best,
        None,
        t0,
        seed=seed,
        params={"all_starts": all_starts},
    )
