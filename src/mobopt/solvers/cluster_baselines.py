r"""The two published baselines of thesis ch. 5 on the cluster-protocol instances: MASP and
MobiCluster, simulated round by round with the same radio model, initial stage and death rule as
the protocol (:mod:`mobopt.solvers.cluster_protocol`), and recorded for the flow ledger
(:mod:`mobopt.instances.cluster_baselines`).

``masp`` (Gao, Zhang and Das, TMC 2011): a flat network. The subsinks are the sensors within
``ms_range`` of the route; every other sensor is assigned to a subsink at its shortest hop
distance and sends its raw packet along a shortest path (node range ``node_range``); the subsinks
upload everything to the bus. The assignment is MASP's integer program
(:func:`mobopt.models.masp.build_masp_ip`: the most data within the bus's contact time, then the
smallest largest subsink load), solved exactly by HiGHS (``assignment: exact``) or by the greedy
heuristic (``assignment: greedy``); both are reported with their gap. Routes are fixed for the
whole lifetime (MASP is not energy aware); they are rebuilt only when a node dies, on the
survivors' graph (a topology change, not an energy decision), with one flood message per node.

``mobicluster`` (Konstantopoulos et al., TPDS 2012, as the thesis runs it): before every cycle of
``rounds_per_cycle`` rounds, every node becomes a candidate with probability ``candidate_p``
(0.2); candidates compete on residual energy within a cover range of two sizes (``radius_near``
for nodes within ``split`` of the route, ``radius_far`` beyond: the simplified URC); the others
join the nearest head that reaches them within ``node_range`` (a node no head reaches heads its own
cluster); members send raw packets, a head merges its cluster into ``aggregation * (m + 1)``
packets (aggregation inside clusters only) and forwards them to the head or rendezvous node (RN:
a node within ``rn_range`` of the route) within ``node_range`` and strictly nearer the route that
minimises :math:`d_{ij}^2 + d_j^2`; relays forward what they receive unchanged; a head or RN within
``rn_range`` uploads to the bus.

Defaults are the thesis's table of approaches: MASP 30 m / 30 m, MobiCluster node range 60 m,
sink range 100 m. Every other value is an open choice named in ``docs/problems/cluster-protocol.md``
with its effect measured in ``docs/benchmarks/baselines.md``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop
from mobopt.instances.cluster_baselines import evaluate_flow_run
from mobopt.instances.cluster_protocol import (
    ENERGY_RTOL,
    PROBLEM_ID,
    ClusterProtocolInstance,
    _distance_matrix,
)

__all__ = [
    "MaspSettings",
    "MobiClusterSettings",
    "FlowRun",
    "masp_candidates",
    "masp_exact",
    "masp_greedy",
    "masp_value",
    "masp_slices",
    "simulate_flow",
    "masp_cluster_protocol",
    "mobicluster_cluster_protocol",
]

UNTIL = ("fnd", "hnd", "all")


# ------------------------------------------------------------------------------------ settings
@dataclass(frozen=True)
class MaspSettings:
    node_range: float = 30.0
    ms_range: float = 30.0
    speed: float = 10.0  # bus speed (m/s)
    rate: float = 250_000.0  # sink link rate (bit/s)
    step: float = 1.0  # length of a capacity slice along the route (m)
    slack: int = 0  # candidate subsinks up to this many hops beyond the shortest
    assignment: str = "exact"  # or "greedy"
    time_limit: float | None = 60.0  # per assignment IP; then incumbent + bound
    rebuild: str = "greedy"  # assignment after a death: "greedy", or the "same" method


@dataclass(frozen=True)
class MobiClusterSettings:
    node_range: float = 60.0
    ms_range: float = 100.0
    rn_range: float | None = None  # None: ms_range
    radius_near: float = 20.0
    radius_far: float = 30.0
    split: float | None = None  # None: half the largest route distance
    candidate_p: float = 0.2
    aggregation: float = 0.3
    rounds_per_cycle: int | None = None  # None: the instance's k


# ---------------------------------------------------------------------------- MASP assignment
def masp_candidates(H: np.ndarray, subsinks: np.ndarray, slack: int = 0) -> list[np.ndarray]:
    """Candidate subsinks per sensor from ``H`` (subsinks x sensors hop counts, < 0 unreachable):
    the subsinks within the sensor's smallest hop count plus ``slack``; a subsink takes itself."""
    n = H.shape[1]
    out: list[np.ndarray] = []
    is_sub = np.zeros(n, bool)
    is_sub[subsinks] = True
    Hm = np.where(H >= 0, H, np.iinfo(np.int64).max)
    best = Hm.min(axis=0) if len(subsinks) else np.full(n, np.iinfo(np.int64).max)
    for i in range(n):
        if is_sub[i]:
            out.append(np.array([i], dtype=np.int64))
        elif best[i] == np.iinfo(np.int64).max:
            out.append(np.zeros(0, dtype=np.int64))
        else:
            out.append(subsinks[Hm[:, i] <= best[i] + slack])
    return out


def masp_value(assign: np.ndarray, n: int) -> tuple[int, int, int]:
    """``(objective, collected, largest load)`` of an assignment (``assign[i]`` = subsink or -1);
    the objective is the integer program's ``(n + 1) collected - largest load``."""
    a = np.asarray(assign)
    on = a >= 0
    collected = int(on.sum())
    load = int(np.bincount(a[on]).max()) if collected else 0
    return (n + 1) * collected - load, collected, load


def masp_slices(
    xy_sub: np.ndarray, subsinks: np.ndarray, route: np.ndarray, s: MaspSettings, data_bits: float
):
    """Capacity slices of the route: ``(subsinks in range, packets)`` per ``step`` metres."""
    pts = []
    for a, b in zip(route[:-1], route[1:]):
        length = float(np.hypot(*(b - a)))
        m = max(1, int(math.ceil(length / s.step)))
        t = (np.arange(m) + 0.5) / m
        pts.append(a[None, :] + t[:, None] * (b - a)[None, :])
        seg = length / m
        pts[-1] = (pts[-1], seg)
    merged: dict[tuple, float] = {}  # slices with the same subsinks in range add up (exact)
    for p, seg in pts:
        cap = seg / s.speed * s.rate / data_bits
        d = np.hypot(p[:, None, 0] - xy_sub[None, :, 0], p[:, None, 1] - xy_sub[None, :, 1])
        for row in d <= s.ms_range + 1e-9:
            if row.any():
                key = tuple(subsinks[row].tolist())
                merged[key] = merged.get(key, 0.0) + cap
    return [(np.array(k, dtype=np.int64), c) for k, c in merged.items()]


def _feasible_upload(assign: np.ndarray, subsinks: np.ndarray, capacity) -> bool:
    """Whether the sink's contact time can take every assigned packet (an LP, HiGHS)."""
    if not capacity:
        return True
    from mobopt.models.masp import build_masp_ip
    from mobopt.solvers.highs import solve_matrix

    n = len(assign)
    cands = [np.array([a]) if a >= 0 else np.zeros(0, np.int64) for a in assign]
    model = build_masp_ip(cands, subsinks, n, capacity)
    model.lp.integrality_ = []
    run = solve_matrix(model.lp)
    if run.x is None:
        return False
    return bool(np.sum(run.x[: model.n_x]) >= int((np.asarray(assign) >= 0).sum()) - 1e-6)


def masp_greedy(cands: Sequence[np.ndarray], subsinks: np.ndarray, capacity=None) -> np.ndarray:
    """The greedy assignment: sensors with the fewest candidate subsinks first (ties: the lower
    index), each to the candidate with the smallest load that still has upload time, a subsink's
    share of a slice being the slice's capacity split equally among the subsinks then in range;
    then every sensor left out tries its three least loaded candidates again and keeps the first
    one with which the sink's whole contact time can still take every packet (an LP), until the
    total contact time is used up."""
    n = len(cands)
    share = {int(j): math.inf for j in subsinks}
    if capacity:
        share = {int(j): 0.0 for j in subsinks}
        for inr, cap in capacity:
            for j in np.asarray(inr).tolist():
                share[j] += cap / len(inr)
    load = {int(j): 0 for j in subsinks}
    assign = np.full(n, -1, dtype=np.int64)
    order = sorted((i for i in range(n) if len(cands[i])), key=lambda i: (len(cands[i]), i))
    for i in order:
        best = None
        for j in np.asarray(cands[i]).tolist():
            if load[j] + 1 <= share[j] + 1e-9 and (best is None or load[j] < load[best]):
                best = j
        if best is not None:
            assign[i] = best
            load[best] += 1
    if capacity:  # repair: a node the equal shares left out joins where the sink can still take it
        total = sum(cap for _, cap in capacity)
        for i in order:
            if assign[i] >= 0:
                continue
            if int((assign >= 0).sum()) + 1 > total + 1e-9:
                break  # the sink's whole contact time is used up
            tries = sorted(np.asarray(cands[i]).tolist(), key=lambda j: (load[j], j))[:3]
            for j in tries:
                assign[i] = j
                if _feasible_upload(assign, subsinks, capacity):
                    load[j] += 1
                    break
                assign[i] = -1
    return assign


def masp_exact(cands, subsinks, n: int, capacity=None, *, time_limit=None, start=None):
    """Solve the MASP integer program with HiGHS. Returns ``(assignment, run, model)``; the
    assignment is ``None`` without an incumbent. ``start`` (an assignment) is a MIP start."""
    from mobopt.models.masp import build_masp_ip
    from mobopt.solvers.highs import solve_matrix

    model = build_masp_ip(cands, subsinks, n, capacity)
    x0 = None
    if start is not None and not capacity:
        x0 = np.zeros(model.lp.num_col_)
        pos = {(int(i), int(j)): c for c, (i, j) in enumerate(model.pairs.tolist())}
        for i, j in enumerate(np.asarray(start).tolist()):
            if j >= 0:
                x0[pos[(i, j)]] = 1.0
        x0[-1] = masp_value(start, n)[2]
    # no threads option: HiGHS rejects a thread count that differs from the one its process-wide
    # scheduler started with, so a run after another HiGHS run in the same process would fail
    run = solve_matrix(model.lp, time_limit=time_limit, start=x0)
    if run.x is None:
        return None, run, model
    assign = np.full(n, -1, dtype=np.int64)
    chosen = np.flatnonzero(run.x[: model.n_x] > 0.5)
    assign[model.pairs[chosen, 0]] = model.pairs[chosen, 1]
    return assign, run, model


def _hops_from(D: np.ndarray, on: np.ndarray, node_range: float, roots: np.ndarray) -> np.ndarray:
    """Hop counts (roots x nodes, -1 = unreachable) over the unit-disk graph of the nodes ``on``."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import shortest_path

    adj = (D <= node_range + 1e-9) & on[None, :] & on[:, None]
    np.fill_diagonal(adj, False)
    h = shortest_path(csr_matrix(adj), directed=False, unweighted=True, indices=roots)
    return np.where(np.isfinite(h), h, -1).astype(np.int64)


def _bfs_parent(D: np.ndarray, on: np.ndarray, node_range: float, root: int, hop: np.ndarray):
    """Next hop towards ``root`` from every node: the nearest neighbour one hop closer."""
    n = len(on)
    par = np.full(n, -1, dtype=np.int64)
    rows = np.flatnonzero(on & (hop > 0))
    ok = (D[rows] <= node_range + 1e-9) & on[None, :] & (hop[None, :] == hop[rows, None] - 1)
    par[rows] = np.argmin(np.where(ok, D[rows], np.inf), axis=1)  # ties: the lower index
    return par


# ----------------------------------------------------------------------------- cycle builders
@dataclass
class FlowCycle:
    head: np.ndarray
    paths: list
    broadcasts: list
    unicasts: list
    ctrl: np.ndarray
    e: np.ndarray
    limit: int | None
    info: dict = field(default_factory=dict)


def _energies(inst, alive, head, paths, broadcasts, unicasts, aggregation, D):
    """Control and per-round energy of a structure (vectorised; the ledger recomputes both)."""
    r = inst.radio
    p = inst.protocol
    lc, ld = p.control_bits, p.data_bits
    n = inst.n
    ctrl = np.zeros(n)
    if broadcasts:
        b = np.asarray(broadcasts, dtype=float)
        s = b[:, 0].astype(np.int64)
        np.add.at(ctrl, s, r.transmit(lc, b[:, 1]))
        hear = (D[s] <= b[:, 1][:, None] + 1e-9) & alive[None, :]
        hear[np.arange(len(s)), s] = False
        ctrl += float(r.receive(lc)) * hear.sum(axis=0)
    if unicasts:
        u = np.asarray(unicasts, dtype=np.int64)
        np.add.at(ctrl, u[:, 0], r.transmit(lc, D[u[:, 0], u[:, 1]]))
        np.add.at(ctrl, u[:, 1], float(r.receive(lc)))
    idx = np.arange(n)
    part = head >= 0
    ch = part & (head == idx)
    cm = part & ~ch
    e = np.zeros(n)
    e[part] = float(r.sense(ld))
    e[cm] += r.transmit(ld, D[cm, head[cm]])
    members = np.bincount(head[cm], minlength=n).astype(float)
    starts = np.array([q[0] for q in paths], dtype=np.int64)
    if aggregation is None:
        bits = ld * (members[starts] + 1.0)
    else:
        e[ch] += members[ch] * float(r.receive(ld)) + r.aggregate(ld, members[ch] + 1.0)
        bits = aggregation * (members[starts] + 1.0) * ld
    lens = np.array([len(q) for q in paths], dtype=np.int64)
    flat = np.concatenate([np.asarray(q, dtype=np.int64) for q in paths]) if paths else np.zeros(0)
    flat = flat.astype(np.int64)
    pb = np.repeat(bits, lens)
    last = np.cumsum(lens) - 1
    hop = np.ones(flat.size, bool)
    hop[last] = False
    src = flat[hop]
    dst = flat[np.flatnonzero(hop) + 1]
    np.add.at(e, src, r.transmit(pb[hop], D[src, dst]))
    np.add.at(e, dst, r.receive(pb[hop]))
    up = flat[last]
    np.add.at(e, up, r.transmit(bits, inst.route_distance[up]))
    return np.where(alive, ctrl, 0.0), np.where(alive, e, 0.0)


def masp_structure(inst, alive, D, s: MaspSettings, cache: dict) -> FlowCycle | None:
    """MASP's subsinks, assignment (exact or greedy, both computed) and shortest paths."""
    n = inst.n
    rd = inst.route_distance
    subsinks = np.flatnonzero(alive & (rd <= s.ms_range))
    if subsinks.size == 0:
        return None
    H = _hops_from(D, alive, s.node_range, subsinks)
    cands = masp_candidates(H, subsinks, s.slack)
    capacity = masp_slices(inst.xy[subsinks], subsinks, inst.route, s, inst.protocol.data_bits)
    t0 = time.perf_counter()
    greedy = masp_greedy(cands, subsinks, capacity)
    t_greedy = time.perf_counter() - t0
    gv = masp_value(greedy, n)
    if cache.get("built") and (s.rebuild == "greedy" or s.assignment == "greedy"):
        exact, t_exact = None, 0.0
        run = None
    else:
        t0 = time.perf_counter()
        exact, run, _ = masp_exact(cands, subsinks, n, capacity, time_limit=s.time_limit)
        t_exact = time.perf_counter() - t0
    cache["built"] = True
    info = {
        "subsinks": int(subsinks.size),
        "greedy_objective": gv[0],
        "greedy_collected": gv[1],
        "greedy_max_load": gv[2],
        "greedy_s": t_greedy,
        "exact_status": None if run is None else str(run.status),
        "exact_bound": None if run is None else run.bound,
        "exact_s": t_exact,
    }
    if exact is not None:
        ev = masp_value(exact, n)
        info.update(exact_objective=ev[0], exact_collected=ev[1], exact_max_load=ev[2])
    assign = greedy if s.assignment == "greedy" or exact is None else exact
    info["used"] = "greedy" if assign is greedy else "exact"
    part = assign >= 0
    head = np.where(part, np.arange(n), -1)
    paths = []
    for j in np.unique(assign[part]):
        row = H[int(np.flatnonzero(subsinks == j)[0])]
        par = _bfs_parent(D, alive, s.node_range, int(j), row)
        for i in np.flatnonzero(assign == j):
            path = [int(i)]
            while path[-1] != j:
                path.append(int(par[path[-1]]))
            paths.append(path)
    paths.sort(key=lambda q: q[0])
    broadcasts = [[int(i), s.node_range] for i in np.flatnonzero(alive)]  # the hop flood
    ctrl, e = _energies(inst, alive, head, paths, broadcasts, [], None, D)
    return FlowCycle(head, paths, broadcasts, [], ctrl, e, None, info)


def _mobi_elect(D, cand, R, key):
    """Competition within the cover ranges (sweeps as in Algorithm 1, ties by lower index)."""
    n = len(cand)
    hears = (D <= R[None, :] + 1e-9) & cand[None, :] & cand[:, None]  # [i, j]: i hears j
    np.fill_diagonal(hears, False)
    und = cand.copy()
    ch = np.zeros(n, bool)
    quit_ = np.zeros(n, bool)
    while und.any():
        h = hears & und[None, :] & und[:, None]
        best = np.where(h, key[None, :], -np.inf).max(axis=1)
        win = und & (key > best)
        if not win.any():
            break
        ch |= win
        und &= ~win
        q = und & (hears & win[None, :]).any(axis=1)
        quit_ |= q
        und &= ~q
    return ch, quit_


def mobicluster_structure(inst, alive, E, D, s: MobiClusterSettings, rng, k) -> FlowCycle:
    n = inst.n
    rd = inst.route_distance
    split = s.split if s.split is not None else 0.5 * float(rd[inst.reachable].max())
    rn_range = s.ms_range if s.rn_range is None else s.rn_range
    R = np.where(rd <= split, s.radius_near, s.radius_far)
    cand = alive & (rng.random(n) < s.candidate_p)
    if not cand.any():
        cand = alive.copy()
    order = np.lexsort((np.arange(n), -E))
    key = np.empty(n)
    key[order] = -np.arange(n, dtype=float)
    ch, quit_ = _mobi_elect(D, cand, R, key)
    idx = np.arange(n)
    head = np.full(n, -1, dtype=np.int64)
    head[ch] = idx[ch]
    others = alive & ~ch
    heads = idx[ch]
    dd = D[np.ix_(idx[others], heads)]
    ok = dd <= s.node_range + 1e-9
    has = ok.any(axis=1)
    j = np.argmin(np.where(ok, dd, np.inf), axis=1)
    oi = idx[others]
    head[oi[has]] = heads[j[has]]
    lone = oi[~has]
    head[lone] = lone  # no head within node range: a cluster of its own
    ch = alive & (head == idx)
    heads = idx[ch]
    members = alive & ~ch
    # next hops: a head or RN within node_range, strictly nearer the route, min d_ij^2 + d_j^2
    rn = alive & (rd <= rn_range)
    relay_ok = ch | rn
    nxt = np.full(n, -1, dtype=np.int64)
    for c in heads[rd[heads] > rn_range]:
        cj = np.flatnonzero(relay_ok & (D[c] <= s.node_range + 1e-9) & (rd < rd[c]))
        if cj.size:
            nxt[c] = cj[np.argmin(D[c, cj] ** 2 + rd[cj] ** 2)]
    paths = []
    for c in heads:
        path = [int(c)]
        while nxt[path[-1]] >= 0 and not (rn[path[-1]] and path[-1] != c):
            path.append(int(nxt[path[-1]]))
        if rd[path[-1]] > s.ms_range + 1e-9:  # cannot happen inside the field with 100 m
            continue
        paths.append(path)
    broadcasts = [[int(i), float(R[i])] for i in np.flatnonzero(cand)]  # Compete
    broadcasts += [[int(i), float(R[i])] for i in np.flatnonzero(ch & cand)]  # Win
    broadcasts += [[int(i), float(R[i])] for i in np.flatnonzero(quit_)]  # Quit
    broadcasts += [[int(i), s.node_range] for i in heads]  # Offer (with the distance to route)
    unicasts = [[int(i), int(head[i])] for i in np.flatnonzero(members)]  # Join
    unicasts += [[int(c), int(nxt[c])] for c in heads if nxt[c] >= 0]  # route set-up
    ctrl, e = _energies(inst, alive, head, paths, broadcasts, unicasts, s.aggregation, D)
    info = {"heads": int(ch.sum()), "lone": int(lone.size), "candidates": int(cand.sum())}
    return FlowCycle(head, paths, broadcasts, unicasts, ctrl, e, k, info)


# ------------------------------------------------------------------------------------ the run
@dataclass
class FlowRun:
    variant: str
    settings: dict
    node_range: float
    ms_range: float
    aggregation: float | None
    cycles: list = field(default_factory=list)
    alive: list = field(default_factory=list)
    clusters: list = field(default_factory=list)
    messages: list = field(default_factory=list)
    infos: list = field(default_factory=list)
    death_round: np.ndarray | None = None
    energy: np.ndarray | None = None
    spent: dict = field(default_factory=dict)
    energy_per_round: list = field(default_factory=list)  # mean over alive nodes, per cycle
    fnd: int = 0
    hnd: int = 0
    stopped: str = ""
    wall_time: float = 0.0

    def solution(self) -> dict:
        return {
            "variant": self.variant,
            "settings": self.settings,
            "node_range": self.node_range,
            "ms_range": self.ms_range,
            "aggregation": self.aggregation,
            "fnd": self.fnd,
            "hnd": self.hnd,
            "alive": list(self.alive),
            "clusters": list(self.clusters),
            "death_round": self.death_round.tolist(),
            "stopped": self.stopped,
            "cycles": self.cycles,
        }


def simulate_flow(
    inst: ClusterProtocolInstance,
    variant: str,
    settings: MaspSettings | MobiClusterSettings | None = None,
    *,
    seed=0,
    until: str = "hnd",
    record: bool = True,
) -> FlowRun:
    """One run of ``masp`` or ``mobicluster`` until ``until`` (``fnd``, ``hnd``, ``all``)."""
    t0 = time.perf_counter()
    if until not in UNTIL:
        raise InstanceError(f"must be one of {', '.join(UNTIL)}; got {until!r}", "until")
    if variant == "masp":
        s = settings or MaspSettings()
        aggregation, node_range, ms_range = None, s.node_range, s.ms_range
    elif variant == "mobicluster":
        s = settings or MobiClusterSettings()
        aggregation, node_range, ms_range = s.aggregation, s.node_range, s.ms_range
    else:
        raise InstanceError(f"unknown baseline {variant!r}", "variant")
    p = inst.protocol
    n = inst.n
    k = getattr(s, "rounds_per_cycle", None) or p.rounds_per_cycle
    rng = np.random.default_rng(seed)
    D = _distance_matrix(inst)
    tol = ENERGY_RTOL * p.initial_energy
    E = p.initial_energy - inst.initial_energy_spent
    alive = inst.reachable & (E >= -tol)
    reach = int(inst.reachable.sum())
    death = np.zeros(n, dtype=np.int64)
    run = FlowRun(variant, dict(s.__dict__), node_range, ms_range, aggregation)
    spent = {"initial": float(inst.initial_energy_spent.sum()), "control": 0.0, "data": 0.0}
    rnd = 0
    cache: dict = {}
    while alive.any() and rnd < p.max_rounds:
        if variant == "masp":
            cyc = masp_structure(inst, alive, D, s, cache)
            if cyc is None or not np.any(cyc.head >= 0):
                run.stopped = f"no alive node reaches a subsink at round {rnd + 1}"
                break
        else:
            cyc = mobicluster_structure(inst, alive, E, D, s, rng, k)
        run.infos.append(cyc.info)
        E = E - cyc.ctrl
        spent["control"] += float(cyc.ctrl.sum())
        rec = (
            {
                "start_round": rnd + 1,
                "limit": cyc.limit,
                "head": cyc.head.tolist(),
                "paths": cyc.paths,
                "broadcasts": cyc.broadcasts,
                "unicasts": cyc.unicasts,
            }
            if record
            else None
        )
        run.clusters.append(len(cyc.paths))
        run.messages.append(len(cyc.broadcasts) + len(cyc.unicasts))
        died = alive & (E < -tol)
        if died.any():
            death[died] = rnd + 1
            spent["control"] += float(E[died].sum())
            E[died] = 0.0
            alive = alive & ~died
            if record:
                rec.update(rounds=0, deaths=np.flatnonzero(died).tolist())
                run.cycles.append(rec)
            if until == "fnd":
                break
            continue
        e = cyc.e
        live = np.flatnonzero(alive & (e > 0))
        afford = np.floor((E[live] + tol) / e[live]).astype(np.int64)
        cap = p.max_rounds - rnd
        limit = cap if cyc.limit is None else min(cyc.limit, cap)
        full = int(min(limit, afford.min()))
        run.energy_per_round.append(float(e[alive].mean()))
        E[alive] -= full * e[alive]
        spent["data"] += full * float(e[alive].sum())
        run.alive.extend([int(alive.sum())] * full)
        rnd += full
        rounds = full
        dying_idx: list = []
        if full < limit:
            dying = np.zeros(n, bool)
            dying[live[afford == full]] = True
            survivors = alive & ~dying
            spent["data"] += float(e[survivors].sum() + E[dying].sum())
            E[survivors] -= e[survivors]
            E[dying] = 0.0
            rnd += 1
            rounds += 1
            death[dying] = rnd
            alive = survivors
            run.alive.append(int(alive.sum()))
            dying_idx = np.flatnonzero(dying).tolist()
        if record:
            rec.update(rounds=rounds, deaths=dying_idx)
            run.cycles.append(rec)
        if until == "fnd" and dying_idx:
            break
        if until == "hnd" and alive.sum() < reach / 2.0:
            break
    arr = np.asarray(run.alive, dtype=np.int64)
    below = np.flatnonzero(arr < reach)
    run.fnd = int(below[0]) if below.size else len(arr)
    half = np.flatnonzero(arr < reach / 2.0)
    run.hnd = int(half[0]) if half.size else len(arr)
    if not below.size and not run.stopped and rnd >= p.max_rounds:
        run.stopped = f"max_rounds {p.max_rounds} reached with every node alive"
    run.death_round = death
    run.energy = E
    run.spent = spent
    run.wall_time = time.perf_counter() - t0
    return run


# ------------------------------------------------------------------------------------- methods
def _flow_result(
    inst,
    method,
    run: FlowRun,
    seed,
    params,
    *,
    bound=None,
    status=Status.FEASIBLE,
    message="",
    solver="mobopt",
    version="",
    extra=None,
) -> Result:
    metrics = {
        "fnd": run.fnd,
        "hnd": run.hnd,
        "rounds": len(run.alive),
        "cycles": len(run.cycles) or len(run.clusters),
        "mean_clusters": float(np.mean(run.clusters)) if run.clusters else 0.0,
        "energy_initial": run.spent.get("initial"),
        "energy_control": run.spent.get("control"),
        "energy_data": run.spent.get("data"),
        "simulation_s": run.wall_time,
        **(extra or {}),
    }
    msg = "; ".join(x for x in (message, run.stopped) if x)
    return Result(
        PROBLEM_ID,
        inst.name,
        method,
        status,
        Stop.COMPLETED,
        float(run.fnd),
        bound,
        run.solution(),
        run.wall_time,
        sense="max",
        seed=seed,
        solver=solver,
        solver_version=version,
        params=dict(params),
        metrics=metrics,
        message=msg,
    )


def masp_cluster_protocol(
    inst: ClusterProtocolInstance,
    *,
    seed: int | None = None,
    time_limit: float | None = None,
    until: str = "hnd",
    assignment: str = "exact",
    node_range: float = 30.0,
    ms_range: float = 30.0,
    speed: float = 10.0,
    rate: float = 250_000.0,
    slack: int = 0,
    rebuild: str = "greedy",
) -> Result:
    """MASP with fixed shortest-path routes; the objective is the ledger's FND. The first
    assignment's integer program (HiGHS) and the greedy heuristic are both solved and reported in
    the metrics (``assignment_*``) with their gap; ``assignment`` says which one the run uses."""
    from mobopt.solvers.highs import highs_version

    if assignment not in ("exact", "greedy"):
        raise InstanceError(f"must be exact or greedy, got {assignment!r}", "option assignment")
    s = MaspSettings(
        node_range,
        ms_range,
        speed,
        rate,
        1.0,
        int(slack),
        assignment,
        60.0 if time_limit is None else time_limit,
        rebuild,
    )
    run = simulate_flow(inst, "masp", s, seed=seed or 0, until=until)
    info = run.infos[0] if run.infos else {}
    obj = info.get("exact_objective")
    bnd = info.get("exact_bound")
    g = info.get("greedy_objective")
    gap = None if obj is None or g is None else (obj - g) / max(abs(obj), 1)
    extra = {
        "assignment_exact_objective": obj,
        "assignment_exact_bound": bnd,
        "assignment_exact_status": info.get("exact_status"),
        "assignment_greedy_objective": g,
        "assignment_gap_greedy": gap,
        "assignment_bound_gap": None
        if obj is None or bnd is None
        else (bnd - obj) / max(abs(obj), 1),
        "collected_exact": info.get("exact_collected"),
        "collected_greedy": info.get("greedy_collected"),
        "max_subsink_load_exact": info.get("exact_max_load"),
        "max_subsink_load_greedy": info.get("greedy_max_load"),
        "subsinks": info.get("subsinks"),
        "assignment_exact_s": info.get("exact_s"),
        "assignment_greedy_s": info.get("greedy_s"),
    }
    msg = (
        f"first assignment: IP {obj} (bound {bnd}, {info.get('exact_status')}), greedy {g}, "
        f"max subsink load {info.get('exact_max_load')} vs {info.get('greedy_max_load')}"
    )
    params = {"variant": "masp", **run.settings, "until": until}
    return _flow_result(
        inst,
        "masp",
        run,
        seed,
        params,
        message=msg,
        solver="highs",
        version=highs_version(),
        extra=extra,
    )


def mobicluster_cluster_protocol(
    inst: ClusterProtocolInstance,
    *,
    seed: int | None = None,
    until: str = "hnd",
    node_range: float = 60.0,
    ms_range: float = 100.0,
    rn_range: float | None = None,
    radius_near: float = 20.0,
    radius_far: float = 30.0,
    split: float | None = None,
    candidate_p: float = 0.2,
    aggregation: float = 0.3,
    rounds_per_cycle: int | None = None,
) -> Result:
    """MobiCluster (two cover-range sizes, aggregation inside clusters, RNs near the route)."""
    s = MobiClusterSettings(
        node_range,
        ms_range,
        rn_range,
        radius_near,
        radius_far,
        split,
        candidate_p,
        aggregation,
        rounds_per_cycle,
    )
    run = simulate_flow(inst, "mobicluster", s, seed=seed or 0, until=until)
    params = {"variant": "mobicluster", **run.settings, "until": until}
    return _flow_result(inst, "mobicluster", run, seed, params)


def check_run(inst, run: FlowRun):
    """The flow ledger's verdict on a run (used by tests and the benchmark)."""
    return evaluate_flow_run(inst, run.solution())
