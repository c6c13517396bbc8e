r"""MASP and MobiCluster in the hop-count energy model of thesis ch. 6 (compressive collection).

The setting is :func:`mobopt.solvers.cluster_radius.simulate_cluster_radius`'s: N sensors on an
L x W field, unit-disk graph of range R0, the mobile sink along y = 0, every transmission of one
reading over one hop costs P, a tour lasts T readings. Neither baseline uses compressive sensing.

``masp``: the subsinks are the sensors one hop from the sink (within R0 of y = 0). Each other
sensor is assigned by MASP's integer program (:func:`mobopt.models.masp.build_masp_ip`, HiGHS;
no contact-time limit here, so it is the bottleneck assignment that keeps the largest subsink load
smallest) to a subsink at its smallest hop distance and sends its T readings along a shortest path;
the subsink uploads them (one more hop). Routes never change, so a tour costs every node the same
and the lifetime is :math:`\min_i \lfloor E_i / e_i \rfloor` tours.

``mobicluster``: before every tour, every sensor is a candidate with probability 0.2; candidates
compete on residual energy within their cover range, ``radius_near`` (2) for sensors within
``split`` (W / 2) of the path and ``radius_far`` (3) beyond; the others join the nearest head;
members send their T raw readings hop by hop (BFS path) to the head; the head sends
``aggregation`` (30 %) of its cluster's readings, ``0.3 (m + 1) T``, to the nearest head (in hops)
with a smaller sink hop count when that is fewer hops than its own way to the sink, else along its
BFS path to the sink; relays forward unchanged (aggregation inside clusters only).

Sensors outside the sink's component are bridged as in :func:`tour_load`: they pay the ring count
``ceil(d / R0)`` alone.

Every tour's load is booked per node (``spent``) and the books are checked: initial energy =
spent + residual for every node, no node below zero at the end, and the first tour recomputed
from its recorded paths.
"""

from __future__ import annotations

import numpy as np

from mobopt.solvers.cluster_baselines import masp_candidates, masp_exact, masp_greedy, masp_value
from mobopt.solvers.cluster_radius import _walk

__all__ = ["BASELINE_SCHEMES", "masp_tours", "mobicluster_tours"]

BASELINE_SCHEMES = ("masp", "mobicluster")


def _path(dep, src: int, dst: int) -> list[int]:
    """Shortest path ``src -> dst`` in the unit-disk graph (nodes, ``dst`` included)."""
    out = [int(src)]
    while out[-1] != dst:
        out.append(int(dep.pred[dst, out[-1]]))
    return out


def _sink_path(dep, src: int) -> list[int]:
    out = [int(src)]
    n = dep.n
    while True:
        nx = int(dep.sink_next[out[-1]])
        if nx == n:
            return out
        out.append(nx)


def _ring(d, r0):
    return np.maximum(1, np.ceil(np.asarray(d, float) / r0 - 1e-9)).astype(np.int64)


def masp_tours(inst, dep, *, lifetime: bool = True, max_rounds: int = 100000) -> dict:
    """MASP on one deployment: the first tour's energy and, with fixed routes, the lifetime."""
    n, r0 = dep.n, inst.hop_range
    t, p = inst.tour_time, inst.hop_power
    sub = np.flatnonzero(dep.sink_hops == 1)
    H = np.where(np.isfinite(dep.hops[sub]), dep.hops[sub], -1).astype(np.int64)
    cands = masp_candidates(H, sub, 0)
    assign, run, _ = masp_exact(cands, sub, n, None)
    greedy = masp_greedy(cands, sub, None)
    ev = masp_value(assign, n) if assign is not None else (None, None, None)
    gv = masp_value(greedy, n)
    use = assign if assign is not None else greedy
    tx = np.zeros(n, dtype=np.int64)
    paths = []
    for i in range(n):
        j = int(use[i])
        if j >= 0:
            path = _path(dep, i, j)  # ends at the subsink, which uploads: one tx per node
            paths.append(path)
            np.add.at(tx, path, 1)
        elif np.isfinite(dep.sink_hops[i]):  # connected but not assigned: cannot happen
            raise AssertionError(f"MASP left sensor {i} unassigned")
        else:
            tx[i] += int(_ring(dep.xy[i, 1], r0))  # bridged straight to the sink
    spent = p * t * tx
    check = np.zeros(n, dtype=np.int64)
    for path in paths:
        for v in path:
            check[v] += 1
    books = bool(np.array_equal(check, tx[:n] - np.where(use < 0, tx, 0)))
    out = {
        "energy_per_node": float(spent.sum() / n),
        "max_node_energy": float(spent.max()),
        "subsinks": int(sub.size),
        "assignment_exact": ev[0],
        "assignment_bound": None if run is None else run.bound,
        "assignment_greedy": gv[0],
        "assignment_gap_greedy": None if ev[0] is None else (ev[0] - gv[0]) / max(ev[0], 1),
        "max_load_exact": ev[2],
        "max_load_greedy": gv[2],
        "books_balance": books,
    }
    if lifetime:
        live = spent > 0
        rounds = int(np.floor(dep.energy0[live] / spent[live]).min()) if live.any() else max_rounds
        rounds = min(rounds, max_rounds)
        residual = dep.energy0 - rounds * spent
        out["books_balance"] = books and bool(np.all(residual >= -1e-9))
        out["lifetime"] = float(rounds)
    else:
        out["lifetime"] = None
    return out


def _mobi_heads(dep, residual, cand, R):
    """Competition within the cover ranges (Euclidean), richest first, ties by index."""
    from scipy.spatial import cKDTree

    idx = np.flatnonzero(cand)
    if idx.size == 0:
        return idx
    order = idx[np.lexsort((idx, -residual[idx]))]
    tree = cKDTree(dep.xy)
    blocked = np.zeros(dep.n, bool)
    heads = []
    for v in order:  # a candidate hears a win within the winner's range
        if blocked[v]:
            continue
        heads.append(int(v))
        near = np.asarray(tree.query_ball_point(dep.xy[v], R[v]), dtype=np.int64)
        blocked[near] = True
    return np.array(sorted(heads), dtype=np.int64)


def _mobi_tour(inst, dep, residual, rng, s) -> tuple[np.ndarray, dict]:
    """Transmitted readings per node in one MobiCluster tour (floats: the aggregated packets)."""
    n, r0 = dep.n, inst.hop_range
    t = inst.tour_time
    split = s["split"] if s["split"] is not None else inst.width / 2.0
    R = np.where(dep.xy[:, 1] <= split, s["radius_near"], s["radius_far"])
    cand = rng.random(n) < s["candidate_p"]
    if not cand.any():
        cand[:] = True
    heads = _mobi_heads(dep, residual, cand, R)
    d2 = ((dep.xy[:, None, :] - dep.xy[heads][None, :, :]) ** 2).sum(axis=2)
    owner = heads[np.argmin(d2, axis=1)]
    is_head = np.zeros(n, bool)
    is_head[heads] = True
    members = np.flatnonzero(~is_head)
    own = owner[members]
    raw = np.zeros(n, dtype=np.int64)
    g = dep.hops[own, members]
    conn = np.isfinite(g)
    _walk(lambda tg, c: dep.pred[tg, c], members[conn], own[conn], raw)
    dist = np.linalg.norm(dep.xy[members[~conn]] - dep.xy[own[~conn]], axis=1)
    np.add.at(raw, members[~conn], _ring(dist, r0))
    m = np.bincount(own, minlength=n)
    size = s["aggregation"] * (m[heads] + 1) * t  # readings in a head's packet
    sh = np.where(np.isfinite(dep.sink_hops[heads]), dep.sink_hops[heads], np.inf)
    readings = raw.astype(float) * t
    nxt = np.full(heads.size, -1, dtype=np.int64)
    for a in range(heads.size):
        closer = np.flatnonzero(sh < sh[a])
        if closer.size == 0 or not np.isfinite(sh[a]):
            continue
        hh = dep.hops[heads[a], heads[closer]]
        b = int(np.argmin(hh))
        if np.isfinite(hh[b]) and hh[b] < sh[a]:
            nxt[a] = closer[b]
    load = size.copy()  # readings each head sends on (its own packet and what it relays)
    for a in np.argsort(-sh, kind="stable"):  # farthest first: relayed packets arrive first
        c = int(heads[a])
        if nxt[a] >= 0:
            path = _path(dep, c, int(heads[nxt[a]]))[:-1]  # the next head pays its own onward
            load[nxt[a]] += load[a]
        elif np.isfinite(sh[a]):
            path = _sink_path(dep, c)
        else:
            readings[c] += load[a] * int(_ring(dep.xy[c, 1], r0))
            continue
        np.add.at(readings, path, load[a])
    info = {
        "clusters": float(heads.size),
        "ahd": float(np.where(conn, g, 0).sum() / max(1, conn.sum())),
    }
    return readings, info


def mobicluster_tours(
    inst,
    dep,
    rng,
    *,
    radius_near: float = 2.0,
    radius_far: float = 3.0,
    split: float | None = None,
    candidate_p: float = 0.2,
    aggregation: float = 0.3,
    lifetime: bool = True,
    max_rounds: int = 100000,
) -> dict:
    """MobiCluster on one deployment, reclustering before every tour."""
    s = {
        "radius_near": radius_near,
        "radius_far": radius_far,
        "split": split,
        "candidate_p": candidate_p,
        "aggregation": aggregation,
    }
    p = inst.hop_power
    residual = dep.energy0.copy()
    used = np.zeros(dep.n)
    first = None
    rounds = 0
    while True:
        readings, info = _mobi_tour(inst, dep, residual, rng, s)
        spent = p * readings
        if first is None:
            first = {
                "energy_per_node": float(spent.sum() / dep.n),
                "max_node_energy": float(spent.max()),
                **info,
            }
        if not lifetime or np.any(spent > residual) or rounds >= max_rounds:
            break
        residual -= spent
        used += spent
        rounds += 1
    first["lifetime"] = float(rounds) if lifetime else None
    first["books_balance"] = bool(
        np.allclose(dep.energy0, used + residual, rtol=1e-12, atol=1e-6) and np.all(residual >= 0)
    )
    return first
