r"""k-SVPP methods: k viable tours from the base, minimise the longest (thesis §4.4).

* ``k-splitour`` — the thesis's *viable k-SPLITOUR*: an SVPP tour :math:`P` (thesis pipeline) is
  cut by the k-SPLITOUR rule and every cluster keeps the split's order (directions re-chosen by the
  exact DP, so each tour is viable).
* ``k-svpp-thesis`` — the thesis's k-SVPP as printed: the same clusters, each re-planned by SVPP.
* ``k-svpp`` — the corrected rule: per cluster the shorter of the kept order and the re-planned
  one, so it is never worse than viable k-SPLITOUR (the thesis claims re-planning alone is; it
  is false when SVPP's order is heuristic).
* ``exact`` — every partition of the sensors into k non-empty clusters, each cluster solved
  exactly (Held–Karp), the best max; small n only.

The split rule: with :math:`L = |P|` and :math:`L_{max}` the longest shortest tangent from the
base's circle to another visiting circle, cut after the last :math:`\sigma_i` with
:math:`len(\sigma_1..\sigma_i) \le \frac{l}{k}(L - 2L_{max}) + L_{max}`, :math:`l = 1..k-1`, where
:math:`len(\sigma_1..\sigma_i)` is the length of :math:`P` from its start to the end of the arc on
:math:`C_{\sigma_i}`. Cut positions are kept strictly increasing and leave at least one sensor per
later cluster (the printed rule can produce an empty cluster).

Lower bound (every method carries it): the tour that reads sensor :math:`i` goes from the base's
circle to :math:`C_i` and back through tangents, so it is at least
:math:`\mathrm{sp}_w(0,i)+\mathrm{sp}_w(i,0)+\max(\ell_0+\ell_i,\ 2\pi R)` (the :math:`2\pi R` only
when no leg is routed) with :math:`\mathrm{sp}_w`
the shortest path over the shortest legs :math:`m_{ij}=\min_p L_{ijp}` (a chain of legs, since
the legs break the triangle inequality); the bound is the max over :math:`i`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop
from mobopt.geometry.primitives import TWO_PI
from mobopt.instances.svpp import SvppInstance
from mobopt.solvers.svpp import (
    build_path,
    dp_order,
    held_karp,
    local_search_order,
    solution_of,
    thesis_order,
)

__all__ = [
    "ksplit",
    "ksvpp_lower_bound",
    "ksvpp_splitour",
    "ksvpp_thesis",
    "ksvpp_corrected",
    "ksvpp_exact",
    "prefix_lengths",
]


def ksvpp_lower_bound(inst: SvppInstance) -> float:
    """max_i(sp_w(0, i) + sp_w(i, 0) + max(l_0 + l_i, 2 pi R)) (see the module notes)."""
    from scipy.sparse.csgraph import shortest_path

    w = inst.leg_bound.copy()
    np.fill_diagonal(w, 0.0)
    sp = shortest_path(w, method="D", directed=True, indices=[0])[0]
    back = shortest_path(w.T, method="D", directed=True, indices=[0])[0]
    ell = inst.ell
    turn = 0.0 if inst.routes else TWO_PI * inst.R  # with routed legs some turning is inside legs
    vals = sp[1:] + back[1:] + np.maximum(ell[0] + ell[1:], turn)
    return float(vals.max())


def prefix_lengths(inst: SvppInstance, order: Sequence[int], dirs: Sequence[int]) -> np.ndarray:
    """Length of the SVPP path from its start to the end of the arc on each circle of ``order``."""
    pieces = build_path(inst, order, dirs)
    c = inst.centers
    out = np.zeros(len(order))
    run = 0.0
    pos = {int(v): k for k, v in enumerate(order)}
    for p in pieces:
        run += p.length
        if hasattr(p, "sweep"):
            j = int(np.argmin(np.hypot(c[:, 0] - p.center[0], c[:, 1] - p.center[1])))
            out[pos[j]] = run
    # a circle left with a zero arc: its prefix is the arrival (fill forward)
    for k in range(1, len(out)):
        if out[k] == 0.0:
            out[k] = out[k - 1]
    return out


def ksplit(
    inst: SvppInstance, order: Sequence[int], dirs: Sequence[int], k: int
) -> list[list[int]]:
    """The k-SPLITOUR clusters (lists of parent indices, the base first in each)."""
    n = len(order)
    pieces = build_path(inst, order, dirs)
    L = float(sum(p.length for p in pieces))
    t = inst.tangents
    short = np.nanmin(np.where(np.isfinite(t.length[:, 0, 1:]), t.length[:, 0, 1:], np.nan), axis=0)
    Lmax = float(np.nanmax(short)) if np.any(np.isfinite(short)) else 0.0
    pre = prefix_lengths(inst, order, dirs)
    cuts = []
    last = 0
    for l in range(1, k):
        limit = l / k * (L - 2 * Lmax) + Lmax
        ok = [i for i in range(1, n) if pre[i] <= limit + 1e-9]
        i = max(ok) if ok else 0
        i = min(max(i, last + 1), n - 1 - (k - l))  # non-empty, and room for the later clusters
        cuts.append(i)
        last = i
    bounds = [0] + cuts + [n - 1]
    clusters = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        clusters.append([int(order[0])] + [int(v) for v in order[a + 1 : b + 1]])
    return clusters


def _tour(inst, nodes_order):
    cost, dirs = dp_order(inst, nodes_order)
    return cost, list(nodes_order), dirs


def _replan(inst, cluster, how):
    if len(cluster) <= 3:
        cost, order, dirs, _ = held_karp(inst, cluster)
        return cost, order, dirs
    order = thesis_order(inst, cluster)
    if how == "local-search":
        order, _, _ = local_search_order(inst, order, max_rounds=50)
    return _tour(inst, order)


def _result(
    inst,
    method,
    tours,
    t0,
    *,
    status=Status.FEASIBLE,
    stop=Stop.COMPLETED,
    bound=None,
    metrics=None,
    params=None,
    message="",
):
    if any(not math.isfinite(c) for c, _, _ in tours):
        return Result(
            inst.problem,
            inst.name,
            method,
            Status.NO_SOLUTION,
            stop,
            None,
            bound,
            None,
            time.perf_counter() - t0,
            sense="min",
            params=dict(params or {}),
            metrics=dict(metrics or {}),
            message=(message + "; " if message else "")
            + "a cluster has no tour with clear tangents",
        )
    sols = [solution_of(inst, order, dirs) for _, order, dirs in tours]
    lengths = [s["length"] for s in sols]
    obj = max(lengths)
    if bound is not None and bound > obj * (1 + 1e-9) + 1e-9:
        bound = None
    return Result(
        inst.problem,
        inst.name,
        method,
        status,
        stop,
        obj,
        bound,
        {"tours": sols, "max_length": obj},
        time.perf_counter() - t0,
        sense="min",
        params=dict(params or {}),
        metrics={"tour_lengths": lengths, **(metrics or {})},
        message=message,
    )


def _split_from_svpp(inst, order_method):
    order = thesis_order(inst)
    if order_method == "local-search":
        order, _, _ = local_search_order(inst, order, max_rounds=100)
    cost, dirs = dp_order(inst, order)
    if not math.isfinite(cost):
        raise RuntimeError("the SVPP order has no viable direction choice")
    return order, dirs, cost


def ksvpp_splitour(inst: SvppInstance, *, order: str = "thesis") -> Result:
    """Viable k-SPLITOUR: split the SVPP tour, keep the order in each cluster."""
    t0 = time.perf_counter()
    o, d, L = _split_from_svpp(inst, order)
    clusters = ksplit(inst, o, d, inst.k)
    tours = [_tour(inst, c) for c in clusters]
    return _result(
        inst,
        "k-splitour",
        tours,
        t0,
        bound=ksvpp_lower_bound(inst),
        params={"order": order},
        metrics={"svpp_length": L, "clusters": [len(c) - 1 for c in clusters]},
    )


def ksvpp_thesis(inst: SvppInstance, *, order: str = "thesis") -> Result:
    """k-SVPP as printed: split the SVPP tour, re-plan every cluster by SVPP (thesis pipeline)."""
    t0 = time.perf_counter()
    o, d, L = _split_from_svpp(inst, order)
    clusters = ksplit(inst, o, d, inst.k)
    tours = [_replan(inst, c, "thesis") for c in clusters]
    return _result(
        inst,
        "k-svpp-thesis",
        tours,
        t0,
        bound=ksvpp_lower_bound(inst),
        params={"order": order},
        metrics={"svpp_length": L, "clusters": [len(c) - 1 for c in clusters]},
    )


def ksvpp_corrected(
    inst: SvppInstance, *, order: str = "thesis", replan: str = "local-search"
) -> Result:
    """The corrected rule: per cluster the shorter of the kept and the re-planned tour (never
    worse than viable k-SPLITOUR). ``replan``: the thesis pipeline, or it plus order local search."""
    t0 = time.perf_counter()
    o, d, L = _split_from_svpp(inst, order)
    clusters = ksplit(inst, o, d, inst.k)
    tours = []
    replanned_better = 0
    for c in clusters:
        kept = _tour(inst, c)
        new = _replan(inst, c, replan)
        tours.append(new if new[0] < kept[0] else kept)
        replanned_better += int(new[0] < kept[0])
    return _result(
        inst,
        "k-svpp",
        tours,
        t0,
        bound=ksvpp_lower_bound(inst),
        params={"order": order, "replan": replan},
        metrics={
            "svpp_length": L,
            "clusters": [len(c) - 1 for c in clusters],
            "replanned_kept": replanned_better,
        },
    )


def _partitions(items, k):
    """Set partitions of ``items`` into exactly k non-empty blocks (restricted growth strings)."""
    n = len(items)

    def rec(i, labels, used):
        if n - i < k - used:
            return
        if i == n:
            if used == k:
                yield [[items[j] for j in range(n) if labels[j] == b] for b in range(k)]
            return
        for b in range(min(used + 1, k)):
            labels.append(b)
            yield from rec(i + 1, labels, max(used, b + 1))
            labels.pop()

    yield from rec(0, [], 0)


def ksvpp_exact(inst: SvppInstance, *, time_limit: float | None = None, max_n: int = 9) -> Result:
    """Exact for small n: every partition into k clusters, each solved by Held–Karp (cached)."""
    t0 = time.perf_counter()
    if inst.n > max_n:
        raise InstanceError(
            f"the exact k-SVPP enumeration is for n <= {max_n} (this instance has {inst.n})",
            "method",
        )
    deadline = None if time_limit is None else t0 + time_limit
    cache: dict[frozenset, tuple] = {}
    best, best_tours = math.inf, None
    complete = True
    lb = ksvpp_lower_bound(inst)
    for part in _partitions(list(range(1, inst.n)), inst.k):
        if deadline is not None and time.perf_counter() > deadline:
            complete = False
            break
        tours = []
        worst = 0.0
        for block in part:
            key = frozenset(block)
            if key not in cache:
                cost, order, dirs, _ = held_karp(inst, [0] + sorted(block))
                cache[key] = (cost, order, dirs)
            tours.append(cache[key])
            worst = max(worst, cache[key][0])
            if worst >= best:
                break
        if worst < best and len(tours) == len(part):
            best, best_tours = worst, tours
    if best_tours is None:
        return Result(
            inst.problem,
            inst.name,
            "exact",
            Status.NO_SOLUTION if not complete else Status.INFEASIBLE,
            Stop.TIME_LIMIT if not complete else Stop.COMPLETED,
            None,
            lb,
            None,
            time.perf_counter() - t0,
            sense="min",
        )
    if complete:
        return _result(
            inst,
            "exact",
            best_tours,
            t0,
            status=Status.OPTIMAL,
            stop=Stop.COMPLETED,
            bound=best,
            params={"max_n": max_n},
            metrics={"clusters_solved": len(cache)},
        )
    return _result(
        inst,
        "exact",
        best_tours,
        t0,
        status=Status.FEASIBLE,
        stop=Stop.TIME_LIMIT,
        bound=lb,
        params={"max_n": max_n},
        metrics={"clusters_solved": len(cache)},
    )
