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
    _FIRST,
    Sub,
    _arc_table,
    build_path,
    dp_batch,
    dp_order,
    held_karp,
    local_search_order,
    solution_of,
    thesis_order,
)

__all__ = [
    "ksplit",
    "ksvpp_lower_bound",
    "heuristic_bound",
    "partition_bound",
    "sum_lower_bound",
    "subset_table",
    "minmax_partition",
    "improve_tours",
    "ksvpp_partitions",
    "ksvpp_splitour",
    "ksvpp_thesis",
    "ksvpp_corrected",
    "ksvpp_exact",
    "prefix_lengths",
]


#: up to this many sensors, a one-leg optimum is re-checked over every route of every leg
ROUTED_PROOF_MAX = 7


def _routed_minmax(inst: SvppInstance, s: int, k: int, deadline: float | None) -> float | None:
    """The min-max over partitions into ``k`` clusters of each cluster's SVPP optimum over every
    route a leg can take (:func:`~mobopt.solvers.svpp.held_karp` with ``routes=True``): the
    problem's own optimum, or None when the deadline or the route list stops it."""
    table = np.full(1 << s, np.inf)
    for mask in range(1, 1 << s):
        if deadline is not None and time.perf_counter() > deadline:
            return None
        nodes = [0] + [v + 1 for v in range(s) if mask >> v & 1]
        c, _order, _dirs, complete, _slots = held_karp(inst, nodes, deadline=deadline, routes=True)
        if not complete:
            return None
        table[mask] = c
    value, blocks = minmax_partition(table, s, k)
    return None if blocks is None else float(value)


def one_leg_exact(inst: SvppInstance) -> bool:
    """Whether one leg per direction pair (the legs of :attr:`SvppInstance.tangents`) holds every
    leg that can be part of an optimum: :attr:`SvppInstance.leg_options` has no second option.
    Only then is a tour that is optimal over those legs optimal for the problem itself."""
    lo = inst.leg_options
    return lo is not None and lo.K == 1


def _turn_counts(inst: SvppInstance) -> bool:
    """Whether a closed tour's whole turning (Fenchel: 2 pi) happens on the visiting circles, so
    that its arcs sum to at least 2 pi R: every leg a direct tangent and no other option (checked
    through :func:`one_leg_exact` up to 15 circles, or when the options are already known)."""
    if inst.routes:
        return False
    if inst.n > 15 and "leg_options" not in inst.__dict__:
        return False
    return one_leg_exact(inst)


def ksvpp_lower_bound(inst: SvppInstance) -> float:
    """max_i(sp_w(0, i) + sp_w(i, 0) + max(l_0 + l_i, 2 pi R)) (see the module notes)."""
    from scipy.sparse.csgraph import shortest_path

    w = inst.leg_bound.copy()
    np.fill_diagonal(w, 0.0)
    sp = shortest_path(w, method="D", directed=True, indices=[0])[0]
    back = shortest_path(w.T, method="D", directed=True, indices=[0])[0]
    ell = inst.ell
    turn = TWO_PI * inst.R if _turn_counts(inst) else 0.0  # routed legs turn inside legs
    vals = sp[1:] + back[1:] + np.maximum(ell[0] + ell[1:], turn)
    return float(vals.max())


def heuristic_bound(inst: SvppInstance) -> float:
    """The bound the k-SVPP heuristics carry: the round trip (:func:`ksvpp_lower_bound`) and the
    partition bound over 8 far-apart sensors picked greedily (:func:`partition_bound` without
    its swap search; a few tens of milliseconds), the larger."""
    rt = ksvpp_lower_bound(inst)
    if inst.n - 1 < int(inst.k or 1):
        return rt
    pb, _ = partition_bound(inst, size=8, deadline=time.perf_counter())
    return max(rt, pb)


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
        bound=heuristic_bound(inst),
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
        bound=heuristic_bound(inst),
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
        bound=heuristic_bound(inst),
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


def ksvpp_partitions(
    inst: SvppInstance, *, time_limit: float | None = None, max_n: int = 9
) -> Result:
    """Exact for small n: every partition into k clusters, each solved by Held–Karp (cached).

    The reference the subset-table method of :func:`ksvpp_exact` is tested against."""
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
            "partitions",
            Status.NO_SOLUTION if not complete else Status.INFEASIBLE,
            Stop.TIME_LIMIT if not complete else Stop.COMPLETED,
            None,
            lb,
            None,
            time.perf_counter() - t0,
            sense="min",
        )
    if complete and one_leg_exact(inst):
        return _result(
            inst,
            "partitions",
            best_tours,
            t0,
            status=Status.OPTIMAL,
            stop=Stop.COMPLETED,
            bound=best,
            params={"max_n": max_n},
            metrics={"clusters_solved": len(cache), "restricted_optimum": best},
        )
    if complete:
        # optimal over one leg per direction pair; other routes of a leg may do better
        return _result(
            inst,
            "partitions",
            best_tours,
            t0,
            status=Status.FEASIBLE,
            stop=Stop.COMPLETED,
            bound=lb,
            params={"max_n": max_n},
            metrics={"clusters_solved": len(cache), "restricted_optimum": best},
        )
    return _result(
        inst,
        "partitions",
        best_tours,
        t0,
        status=Status.FEASIBLE,
        stop=Stop.TIME_LIMIT,
        bound=lb,
        params={"max_n": max_n},
        metrics={"clusters_solved": len(cache)},
    )


# ---------------------------------------------------------------------------------------------
# the exact method at any size: subset table, best split of a giant tour, min-max local search,
# certified bounds


#: (arriving pairs, leaving pairs) of each direction on a circle: pairs p = 2 d_tail + d_head
_BY_DIRECTION = (([0, 2], [0, 1]), ([1, 3], [2, 3]))


def subset_table(inst: SvppInstance, *, deadline: float | None = None) -> np.ndarray | None:
    r"""The exact SVPP length of the base plus every subset of sensors, from one Held–Karp pass.

    ``c[mask]`` (bit :math:`b` of ``mask`` is sensor :math:`b+1`) is the length of the shortest
    tour through the base and exactly the sensors of ``mask`` (``inf`` where none exists;
    ``c[0]`` is the base's own loop). Held–Karp over (visited set, last leg and its direction
    pair) for each first leg out of the base, as :func:`mobopt.solvers.svpp.held_karp`, but every
    layer is also *closed*: the state of a set :math:`S` holds every path from the base through
    :math:`S`, so adding the leg back to the base and the two arcs it changes gives the optimum
    of :math:`S` itself. One pass costs about one Held–Karp on all :math:`n` circles (no
    predecessors are kept). Periodic tours ride the base counter-clockwise (a reversed tour has
    the same length and the leg set is closed under reversal). ``None`` when ``deadline`` stops it.
    """
    S = Sub(inst)
    m = S.m
    L = S.L
    A = _arc_table(S)  # (i, j, k, pin, pout): arc on j entered from i, left to k
    F = [(k, p) for k in range(1, m) for p in range(4) if _FIRST[p] == (S.start_dir or 0)]
    nf = len(F)
    k0 = np.array([k for k, _ in F], dtype=np.int64)
    p0 = np.array([p for _, p in F], dtype=np.int64)
    cost = np.full(1 << (m - 1), np.inf)
    cost[0] = dp_order(inst, [0])[0]
    if m == 1:
        return cost
    # closing: leg j -> 0 by pcl, then the base's arc from pcl to the first leg f
    Abase = A[
        np.arange(m)[None, :, None],
        0,
        k0[:, None, None],
        np.arange(4)[None, None, :],
        p0[:, None, None],
    ]  # (f, j, pcl)
    Lc = L[:, :, 0].T  # (j, pcl)
    layer: dict[int, np.ndarray] = {}
    for f, (k, p) in enumerate(F):
        D = layer.setdefault(1 << (k - 1), np.full((nf, m, m, 4), np.inf))
        D[f, 0, k, p] = L[p, 0, k]
    r4 = range(4)
    rf = range(nf)
    for _size in range(1, m):
        nxt: dict[int, np.ndarray] = {}
        for mask, D in layer.items():
            if deadline is not None and time.perf_counter() > deadline:
                return None
            ins = [v for v in range(1, m) if mask >> (v - 1) & 1]
            outs = [v for v in range(1, m) if not mask >> (v - 1) & 1]
            I = [0] + ins
            X = D[np.ix_(rf, I, ins, r4)]  # (f, i, j, pin)
            Ac = A[np.ix_(I, ins, [0], r4, r4)][:, :, 0]  # (i, j, pin, pcl)
            Y = (X[..., None] + Ac[None]).min(axis=(1, 3))  # (f, j, pcl)
            cost[mask] = float((Y + Lc[ins][None] + Abase[:, ins, :]).min())
            if not outs:
                continue
            # by the direction d on j: the arriving pairs end in d, the leaving ones start in d
            # (the other eight (pin, pout) combinations are infinite)
            Z = np.empty((nf, len(ins), len(outs), 4))
            for pins, pouts in _BY_DIRECTION:
                Aij = A[np.ix_(I, ins, outs, pins, pouts)]  # (i, j, k, pin, pout)
                Xd = X[:, :, :, None, pins, None]
                Z[..., pouts] = (Xd + Aij[None]).min(axis=(1, 4))  # (f, j, k, pout)
            Z += np.moveaxis(L[np.ix_(r4, ins, outs)], 0, -1)[None]
            for b, k in enumerate(outs):
                nm = mask | 1 << (k - 1)
                Dn = nxt.get(nm)
                if Dn is None:
                    Dn = nxt[nm] = np.full((nf, m, m, 4), np.inf)
                Dn[:, ins, k, :] = np.minimum(Dn[:, ins, k, :], Z[:, :, b, :])
        layer = nxt
    return cost


def minmax_partition(cost: Sequence[float], sensors: int, k: int) -> tuple[float, list[int] | None]:
    r"""The best partition of ``sensors`` items into exactly ``k`` non-empty blocks for the
    min-max objective, given the cost of every block (``cost[mask]``).

    :math:`g_1(S)=c(S)`, :math:`g_j(S)=\min_{T}\max(c(T), g_{j-1}(S\setminus T))` over the
    blocks :math:`T\subsetneq S` holding the lowest element of :math:`S` (so each partition is
    seen once); :math:`O(k\,3^{s})`. Returns the value and the blocks (as masks)."""
    c = [float(v) for v in cost]
    full = (1 << sensors) - 1
    if k > sensors or k < 1:
        return math.inf, None
    g = [c]
    choice: list[dict[int, int]] = [{}]
    for j in range(2, k + 1):
        prev = g[-1]
        new = [math.inf] * (full + 1)
        ch: dict[int, int] = {}
        targets = range(1, full + 1) if j < k else (full,)
        for S in targets:
            if bin(S).count("1") < j:
                continue
            low = S & -S
            rest = S ^ low
            best, arg = math.inf, -1
            T = rest
            while True:
                block = T | low
                R = S ^ block
                if R:
                    cb = c[block]
                    if cb < best:
                        v = prev[R]
                        v = cb if cb > v else v
                        if v < best:
                            best, arg = v, block
                if T == 0:
                    break
                T = (T - 1) & rest
            new[S] = best
            ch[S] = arg
        g.append(new)
        choice.append(ch)
    value = g[k - 1][full]
    if not math.isfinite(value):
        return math.inf, None
    blocks = []
    S = full
    for j in range(k, 1, -1):
        b = choice[j - 1][S]
        blocks.append(b)
        S ^= b
    blocks.append(S)
    return value, blocks


def _segments_dp(inst, seq, k):
    """Best split of the cyclic sensor sequence ``seq`` into k contiguous non-empty segments,
    every start position tried; a segment's tour keeps its order (directions by the exact DP)."""
    s = len(seq)
    if k > s:
        return math.inf, None
    seq2 = np.array(list(seq) + list(seq), dtype=np.int64)
    longest = s - k + 1
    # c[r, l]: tour through the base and seq2[r : r + l]
    c = np.full((s, longest + 1), np.inf)
    for ln in range(1, longest + 1):
        orders = np.array([np.r_[0, seq2[r : r + ln]] for r in range(s)], dtype=np.int64)
        c[:, ln] = dp_batch(inst, orders)
    best, arg = math.inf, None
    idx = np.arange(s + 1)
    for r in range(s):
        # h[e]: best max over splits of seq[r : r + e] into j segments
        seg = np.full((s + 1, s + 1), np.inf)  # seg[b, e] = cost of seq[r+b : r+e]
        for b in range(s):
            ln = np.arange(1, min(longest, s - b) + 1)
            seg[b, b + ln] = c[(r + b) % s, ln]
        h = seg[0].copy()
        cuts = []
        for _j in range(2, k + 1):
            M = np.maximum(h[:, None], seg)  # (b, e)
            M[idx[:, None] >= idx[None, :]] = np.inf
            cuts.append(M.argmin(axis=0))
            h = M.min(axis=0)
        if h[s] < best:
            best = float(h[s])
            ends = [s]
            for a in reversed(cuts):
                ends.append(int(a[ends[-1]]))
            ends = ends[::-1]
            arg = [[int(seq2[r + q]) for q in range(a, b)] for a, b in zip([0] + ends[:-1], ends)]
    return best, arg


def _tour_of(inst, cluster, polish, deadline):
    """(cost, order, dirs) of one cluster (base first) in its given order, then order local
    search when ``polish``."""
    cost, dirs = dp_order(inst, cluster)
    order = list(cluster)
    if polish and len(cluster) > 3:
        o2, c2, _ = local_search_order(inst, order, deadline=deadline, max_rounds=200)
        if c2 < cost:
            cost, dirs = dp_order(inst, o2)
            order = list(o2)
    return cost, order, dirs


def improve_tours(inst: SvppInstance, tours: list, *, deadline: float | None = None) -> list:
    r"""Min-max descent over the k tours: move one sensor of the longest tour to the best
    position of another tour (every position scored by the exact direction DP), or swap two
    sensors between the longest tour and another, accepting a move when the larger of the two
    tours' lengths drops. When no move improves, every tour is re-ordered by the order local
    search, and the descent goes on if that shortened one. ``tours``: ``(cost, order, dirs)``
    with the base first."""
    tours = [(float(c), list(o), list(d)) for c, o, d in tours]
    eps = 1e-9
    polished = False
    while deadline is None or time.perf_counter() < deadline:
        a = int(np.argmax([t[0] for t in tours]))
        ca, oa, _ = tours[a]
        if len(oa) <= 2:
            break
        # relocations out of the longest tour, best first
        rem = [oa[:q] + oa[q + 1 :] for q in range(1, len(oa))]
        rem_cost = dp_batch(inst, np.array(rem, dtype=np.int64))
        cand = []
        for b, (_, ob, _) in enumerate(tours):
            if b == a:
                continue
            for q in range(1, len(oa)):
                v = oa[q]
                ins = [ob[:r] + [v] + ob[r:] for r in range(1, len(ob) + 1)]
                cc = dp_batch(inst, np.array(ins, dtype=np.int64))
                r = int(np.argmin(cc))
                new_max = max(float(rem_cost[q - 1]), float(cc[r]))
                if new_max < ca - eps * max(1.0, ca):
                    cand.append((new_max, b, q, ins[r]))
        cand.sort(key=lambda x: x[0])
        if cand:
            _, b, q, ob_new = cand[0]
            tours[a] = _tour_of(inst, rem[q - 1], False, deadline)
            tours[b] = _tour_of(inst, ob_new, False, deadline)
            polished = False
            continue
        # swaps between the longest tour and another (all pairs of one tour in two DP batches)
        best = None
        for b, (_, ob, _) in enumerate(tours):
            if b == a or len(ob) < 2:
                continue
            qs, rs = np.meshgrid(np.arange(1, len(oa)), np.arange(1, len(ob)), indexing="ij")
            qs, rs = qs.ravel(), rs.ravel()
            A_o = np.tile(np.array(oa, dtype=np.int64), (len(qs), 1))
            B_o = np.tile(np.array(ob, dtype=np.int64), (len(qs), 1))
            va, vb = A_o[np.arange(len(qs)), qs], B_o[np.arange(len(qs)), rs]
            A_o[np.arange(len(qs)), qs] = vb
            B_o[np.arange(len(qs)), rs] = va
            mx = np.maximum(dp_batch(inst, A_o), dp_batch(inst, B_o))
            h = int(np.argmin(mx))
            if mx[h] < ca - eps * max(1.0, ca) and (best is None or mx[h] < best[0]):
                best = (float(mx[h]), b, [int(v) for v in A_o[h]], [int(v) for v in B_o[h]])
            if deadline is not None and time.perf_counter() > deadline:
                break
        if best is not None:
            _, b, na_o, nb_o = best
            tours[a] = _tour_of(inst, na_o, False, deadline)
            tours[b] = _tour_of(inst, nb_o, False, deadline)
            polished = False
            continue
        if polished:
            break
        new = [_tour_of(inst, o, True, deadline) for _, o, _ in tours]
        polished = True
        if not any(x[0] < t[0] - eps * max(1.0, t[0]) for x, t in zip(new, tours)):
            break
        tours = [x if x[0] < t[0] else t for x, t in zip(new, tours)]
    return tours


def sum_lower_bound(inst: SvppInstance, *, time_limit: float | None = 10.0) -> float:
    r"""A lower bound on the *sum* of the k tours' lengths.

    The k tours are k cycles through the base, each with at least one sensor, that together pass
    every sensor once. Their legs cost at least :math:`m_{ij}=\min_p L_{ijp}` each, so the legs
    cost at least the ATSP on the base copied k times (:math:`m_{0j}` out of every copy,
    :math:`m_{i0}` into it, no arc between two copies: a Hamiltonian cycle there is exactly k
    non-empty cycles through the base); its proven bound (exact ATSP, capped at ``time_limit``)
    is used. The arcs on the circles are at least the reading lengths (:math:`k\ell_0` on the
    base, every tour reads it) and, when no leg is routed, at least :math:`2\pi R` per tour
    (Fenchel; with routed legs part of the turning is inside a leg, so only the readings count)."""
    from mobopt.instances.atsp import AtspInstance
    from mobopt.solvers.atsp import solve_atsp

    k = int(inst.k or 1)
    n = inst.n
    w = inst.leg_bound
    fin = np.isfinite(w)
    big = 10.0 * (float(w[fin].max()) + 1.0) if fin.any() else 1.0
    w = np.where(fin, w, big)
    N = n - 1 + k
    M = np.zeros((N, N))
    M[k:, k:] = w[1:, 1:]
    M[:k, k:] = w[0, 1:][None, :]
    M[k:, :k] = w[1:, 0][:, None]
    M[:k, :k] = big * max(1, n)
    np.fill_diagonal(M, 0.0)
    ell = inst.ell
    reading = float(ell[1:].sum()) + k * float(ell[0])
    arcs = max(reading, k * TWO_PI * inst.R) if _turn_counts(inst) else reading
    if N <= 3:
        # tiny: at most two sensors and k <= 2; the cycles are forced
        if k == 1 and n == 3:
            legs = min(w[0, 1] + w[1, 2] + w[2, 0], w[0, 2] + w[2, 1] + w[1, 0])
        else:
            legs = float(sum(w[0, i] + w[i, 0] for i in range(1, n)))
        return float(legs) + arcs
    res = solve_atsp(AtspInstance(M, name="k-svpp-sum-bound"), time_limit=time_limit, seed=0)
    legs = float(res.bound) if res.bound is not None else 0.0
    return legs + arcs


def _initial_tours(inst, deadline):
    """Warm start: the corrected k-SVPP clusters (re-planned), and the best split of the
    local-search SVPP tour, each improved by :func:`improve_tours`; the better one."""
    o = thesis_order(inst)
    o, _, _ = local_search_order(inst, o, max_rounds=100, deadline=deadline)
    cost, d = dp_order(inst, o)
    if not math.isfinite(cost):
        raise RuntimeError("the SVPP order has no viable direction choice")
    cands = []
    for clusters in (ksplit(inst, o, d, inst.k), None):
        if clusters is None:
            _, segs = _segments_dp(inst, o[1:], inst.k)
            if segs is None:
                continue
            clusters = [[0] + sg for sg in segs]
        tours = [_tour_of(inst, c, True, deadline) for c in clusters]
        cands.append(improve_tours(inst, tours, deadline=deadline))
    return min(cands, key=lambda ts: max(t[0] for t in ts))


def _metric_closure(inst):
    """All-pairs shortest paths over the shortest legs :math:`m_{ij}` (a metric; a chain of legs
    costs at least this between its ends)."""
    from scipy.sparse.csgraph import shortest_path

    w = inst.leg_bound.copy()
    w[~np.isfinite(w)] = 0.0  # csgraph: 0 off the diagonal means no edge
    np.fill_diagonal(w, 0.0)
    return shortest_path(w, method="D", directed=True)


def _group_bounds(inst, sp, Q):
    r"""For every subset G of the sensors ``Q``: the TSP over the metric closure through the base
    and G (Held–Karp on the bits of ``Q``) plus the readings of the base and G (at least
    :math:`2\pi R` without routed legs) — a lower bound on every tour that reads G."""
    q = len(Q)
    nodes = [0] + list(Q)
    D = sp[np.ix_(nodes, nodes)]
    H = np.full((1 << q, q), np.inf)
    for j in range(q):
        H[1 << j, j] = D[0, j + 1]
    tsp = np.zeros(1 << q)
    Dq = D[1:, 1:]
    back = D[1:, 0]
    bits = (np.arange(1 << q)[:, None] >> np.arange(q)[None, :]) & 1
    for mask in range(1, 1 << q):
        h = H[mask]
        tsp[mask] = float((h + back).min())
        free = bits[mask] == 0
        if free.any():
            cand = (h[:, None] + Dq).min(axis=0)
            for l in np.flatnonzero(free):
                nm = mask | 1 << int(l)
                if cand[l] < H[nm, l]:
                    H[nm, l] = cand[l]
    ell = inst.ell
    reading = float(ell[0]) + bits @ ell[np.asarray(Q, dtype=np.int64)]
    turn = TWO_PI * inst.R if _turn_counts(inst) else 0.0
    val = tsp + np.maximum(reading, turn)
    val[0] = 0.0
    return val


def partition_bound(
    inst: SvppInstance, *, size: int = 11, deadline: float | None = None
) -> tuple[float, list[int]]:
    r"""A min-max lower bound from a few far-apart sensors (a pigeonhole argument, exact in them).

    For any set :math:`Q` of sensors, the k tours split :math:`Q` into k groups (some may be
    empty); the tour reading group :math:`G` costs at least :math:`b(G)`, the TSP through the base
    and :math:`G` over the metric closure of the shortest legs (a chain of legs between two circles
    of :math:`G` costs at least their shortest-path distance) plus the readings. So the longest
    tour is at least :math:`\min_{\text{partitions of } Q}\max_G b(G)`, computed exactly by
    :func:`_group_bounds` and :func:`minmax_partition` (b is monotone, so exactly k non-empty
    groups suffice). :math:`Q` (``size`` sensors) is chosen greedily far from the base and from
    each other, then improved by single swaps while ``deadline`` allows. Returns the bound and
    :math:`Q`."""
    k = int(inst.k or 1)
    s = inst.n - 1
    sp = _metric_closure(inst)
    dd = sp + sp.T
    size = max(min(size, s), 1)
    Q = [int(np.argmax(dd[0, 1:])) + 1]
    while len(Q) < size:
        rest = [v for v in range(1, inst.n) if v not in Q]
        score = [min(dd[v, q] for q in Q) + 0.5 * dd[0, v] for v in rest]
        Q.append(rest[int(np.argmax(score))])

    def value(Qs):
        if len(Qs) < k:
            return float(max(_group_bounds(inst, sp, Qs)))
        return minmax_partition(_group_bounds(inst, sp, Qs), len(Qs), k)[0]

    best = value(Q)
    improved = True
    while improved and (deadline is None or time.perf_counter() < deadline):
        improved = False
        # try replacing the member whose removal costs least by the best outsider
        for pos in range(len(Q)):
            if deadline is not None and time.perf_counter() > deadline:
                break
            outs = sorted(
                (v for v in range(1, inst.n) if v not in Q),
                key=lambda v: -min(dd[v, q] for q in Q if q != Q[pos]),
            )[:4]
            for v in outs:
                cand = Q[:pos] + [v] + Q[pos + 1 :]
                val = value(cand)
                if val > best + 1e-9 * max(1.0, best):
                    best, Q, improved = val, cand, True
                    break
    return float(best), Q


def iterated_descent(
    inst: SvppInstance, tours: list, *, deadline: float, seed: int | None = 0
) -> tuple[list, int]:
    """Kicks and descents until ``deadline``: move two or three random sensors of the longest
    tour into random tours (best position by the DP), descend by :func:`improve_tours`, keep the
    result when its longest tour is shorter. Returns the best tours and the number of kicks."""
    rng = np.random.default_rng(seed)
    best = tours
    kicks = 0
    while time.perf_counter() < deadline:
        cur = [(c, list(o), list(d)) for c, o, d in best]
        a = int(np.argmax([t[0] for t in cur]))
        for _ in range(int(rng.integers(2, 4))):
            oa = cur[a][1]
            if len(oa) <= 2:
                break
            q = int(rng.integers(1, len(oa)))
            v = oa[q]
            b = int(rng.choice([x for x in range(len(cur)) if x != a]))
            ob = cur[b][1]
            ins = np.array([ob[:r] + [v] + ob[r:] for r in range(1, len(ob) + 1)], dtype=np.int64)
            r = int(np.argmin(dp_batch(inst, ins)))
            cur[a] = _tour_of(inst, oa[:q] + oa[q + 1 :], False, None)
            cur[b] = _tour_of(inst, [int(x) for x in ins[r]], False, None)
        cur = improve_tours(inst, cur, deadline=deadline)
        kicks += 1
        if max(t[0] for t in cur) < max(t[0] for t in best) - 1e-9:
            best = cur
    return best, kicks


def _no_tour(inst, t0, status, params, metrics, message, bound=None):
    return Result(
        inst.problem,
        inst.name,
        "exact",
        status,
        Stop.COMPLETED,
        None,
        bound,
        None,
        time.perf_counter() - t0,
        sense="min",
        params=params,
        metrics=metrics,
        message=message,
    )


def ksvpp_exact(
    inst: SvppInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    max_table_n: int = 13,
    bound_seconds: float = 10.0,
    bound_size: int = 10,
) -> Result:
    r"""k-SVPP, exact at any n under a time limit: incumbent, certified bound, proof when it fits.

    1. Warm start (:func:`_initial_tours`, at most 40 % of the time limit): the corrected k-SVPP
       rule and the best split of the local-search SVPP tour into k contiguous segments (every
       start tried), each improved by the min-max descent :func:`improve_tours`.
    2. Bound: the largest of the farthest round trip (:func:`ksvpp_lower_bound`), the sum bound
       over k (:func:`sum_lower_bound`: the longest tour is at least the mean) and, when no proof
       follows, the partition bound over ``bound_size`` far-apart sensors
       (:func:`partition_bound`; its swap search gets 30 % of the time left, or
       ``bound_seconds`` without a time limit).
    3. Proof, for n <= ``max_table_n``: :func:`subset_table` gives the exact SVPP length of every
       cluster in one Held–Karp pass, :func:`minmax_partition` the best partition into k
       non-empty clusters. Each chosen cluster is solved again by
       :func:`mobopt.solvers.svpp.held_karp`; status ``optimal`` only when those lengths and
       the table agree and no heuristic tour beats the table's optimum.
    4. Otherwise the time left goes to kicks and descents (:func:`iterated_descent`); without a
       time limit the descent of step 1 is the last word.

    The result is the incumbent with the best bound, status ``feasible`` unless the bound meets
    it. Every sensor is read by exactly one tour and every tour reads at least one sensor.
    """
    t0 = time.perf_counter()
    dl = None if time_limit is None else t0 + float(time_limit)
    k = int(inst.k or 1)
    s = inst.n - 1
    params = {
        "max_table_n": max_table_n,
        "bound_seconds": bound_seconds,
        "bound_size": bound_size,
    }
    if k > s:
        msg = f"k = {k} tours cannot each read a sensor: there are {s}"
        return _no_tour(inst, t0, Status.INFEASIBLE, params, {}, msg)

    def share(frac):
        return (
            None if dl is None else time.perf_counter() + frac * max(0.0, dl - time.perf_counter())
        )

    tours = _initial_tours(inst, share(0.4))
    metrics: dict = {"warm_start_s": time.perf_counter() - t0}
    lb_rt = ksvpp_lower_bound(inst)
    left = None if dl is None else max(0.5, dl - time.perf_counter())
    cap = bound_seconds if left is None else min(bound_seconds, 0.2 * left)
    lb_sum = sum_lower_bound(inst, time_limit=cap) / k
    bound = max(lb_rt, lb_sum)
    metrics.update(round_trip_bound=lb_rt, sum_bound_over_k=lb_sum)
    status, stop, msg = Status.FEASIBLE, Stop.COMPLETED, ""
    table = None
    if inst.n <= max_table_n:
        t1 = time.perf_counter()
        table = subset_table(inst, deadline=dl)
        if table is None:
            stop, msg = Stop.TIME_LIMIT, "the subset table did not finish within the time limit"
        else:
            value, blocks = minmax_partition(table, s, k)
            metrics["table_s"] = time.perf_counter() - t1
            if blocks is None:
                msg = "no partition into k clusters has tours with clear legs"
                return _no_tour(inst, t0, Status.INFEASIBLE, params, metrics, msg)
            exact_tours = []
            agree = True
            for b in blocks:
                nodes = [0] + [v + 1 for v in range(s) if b >> v & 1]
                c, order, dirs, _ = held_karp(inst, nodes)
                agree &= math.isclose(c, table[b], rel_tol=1e-7, abs_tol=1e-6)
                exact_tours.append((c, order, dirs))
            inc = max(t[0] for t in tours)
            exact_model = one_leg_exact(inst)
            metrics["one_leg_exact"] = exact_model
            metrics["restricted_optimum"] = value
            if agree and exact_model and inc >= value * (1 - 1e-7) - 1e-6:
                tours = exact_tours
                status, stop, bound = Status.OPTIMAL, Stop.CONVERGED, value
            elif agree and not exact_model:
                # optimal over one leg per direction pair only: a routed leg may be shorter.
                # On few sensors the subsets are re-solved over every route (the problem's own
                # optimum per subset), which proves or bounds the min-max over partitions.
                table = None
                if max(t[0] for t in exact_tours) < inc:
                    tours = exact_tours
                routed = _routed_minmax(inst, s, k, dl) if s <= ROUTED_PROOF_MAX else None
                metrics["routed_optimum"] = routed
                if routed is not None and routed >= value * (1 - 1e-7) - 1e-6:
                    tours = exact_tours
                    status, stop, bound = Status.OPTIMAL, Stop.CONVERGED, routed
                else:
                    if routed is not None:
                        bound = max(bound, routed)
                    msg = (
                        "the subset table is optimal over one leg per direction pair; a leg has "
                        "other routes that can be part of an optimum, so the tour is not proven"
                    )
            else:
                msg = "the subset table and the cluster solves disagree: not proven"
                table = None
                if max(t[0] for t in exact_tours) < inc:
                    tours = exact_tours
    if status != Status.OPTIMAL:
        t1 = time.perf_counter()
        part_dl = share(0.3) if dl is not None else time.perf_counter() + bound_seconds
        lb_part, Q = partition_bound(inst, size=bound_size, deadline=part_dl)
        metrics.update(partition_bound=lb_part, partition_sensors=len(Q))
        metrics["bound_s"] = time.perf_counter() - t1
        bound = max(bound, lb_part)
        if dl is not None and time.perf_counter() < dl:
            tours, kicks = iterated_descent(inst, tours, deadline=dl, seed=seed or 0)
            metrics["kicks"] = kicks
        if table is None and not msg:
            msg = f"n = {inst.n} > max_table_n = {max_table_n}: incumbent and certified bound"
        if dl is not None:
            stop = Stop.TIME_LIMIT
    inc = max(t[0] for t in tours)
    if status != Status.OPTIMAL and inc <= bound * (1 + 1e-9) + 1e-9:
        status, stop = Status.OPTIMAL, Stop.CONVERGED
    return _result(
        inst,
        "exact",
        tours,
        t0,
        status=status,
        stop=stop,
        bound=bound,
        params=params,
        metrics=metrics,
        message=msg,
    )
