r"""Simulating the unequal-cluster protocol of thesis ch. 5, its baselines, and the lifetime LP.

One run: the initial stage (hop counts by BFS, h_max, h_min, neighbour counts; its energy from
:attr:`ClusterProtocolInstance.initial_energy_spent`), then cycles. A cycle draws the candidates
(:math:`\mu e_i > \beta`), elects the heads, attaches the members, associates every head with a
next hop, charges the clustering messages, and then runs up to ``rounds_per_cycle`` data rounds.
With the structure fixed, a data round costs every node the same energy :math:`e_i`, so a cycle
is one vector update: ``r = min(k, min_i floor(E_i / e_i))`` full rounds. When a node cannot
afford a round it dies in that round (spending what it has; the others spend their round), the
cycle ends there and the survivors re-cluster at the next round; a node that cannot afford the
clustering messages dies at once and the clustering is repeated in the same round.

Everything per cycle is vectorised over pair lists (a k-d tree's pairs within
``max(R_i, gamma R0)``, sorted by listener and distance): the election proceeds in sweeps where
every undecided candidate whose key beats all undecided candidates it hears becomes a head and
the candidates that hear a new head quit, which gives the same heads as the sequential
message exchange of Algorithm 1.

Variants (``variant``):

``corrected`` (default)
    the instance's cover range rule (default ``corrected``) and tie break (default ``id``);
    heads forward to a head of strictly lower hop within gamma R0 with the largest
    :math:`\eta = e_j / (\text{members}_j + 1)`; fallback: the nearer of the nearest lower-hop head
    (any distance, power control) and the MS. The graph of heads is then acyclic.
``thesis``
    as printed: the literal cover range, strict ties, "no larger hop" (same-hop heads may pick
    each other: a loop, whose packets are dropped when they come back), :math:`\eta = e_j /
    \text{members}_j` (a head without members is infinitely attractive), fallback the MS (the
    ``ID <- 0`` of Algorithm 3). A cycle in which nobody wins ends the run.
``eeuc``
    Li et al.'s EEUC with the route as the base station: competition radius
    :math:`(1 - c (d_{max}-d_i)/(d_{max}-d_{min})) R_0` with c = alpha and Euclidean distance
    to the route, tentative heads with probability 0.4, members join the nearest head, heads
    within ms_range send to the MS, the others relay through the head strictly nearer the route
    (within gamma R0) minimising :math:`d_{ij}^2 + d_{j,MS}^2`.
``leach``
    LEACH (Heinzelman et al. 2002) with p = 0.05 per cycle: heads advertise over the field
    diagonal, members join the nearest head, every head sends straight to the route.

Limits: mobopt re-clusters only at cycle ends and after a death; the thesis does not say what
happens after a death inside a cycle. MASP and MobiCluster, the thesis's published baselines,
are in :mod:`mobopt.solvers.cluster_baselines`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop
from mobopt.instances.cluster_protocol import (
    EEUC_PROBABILITY,
    ENERGY_RTOL,
    LEACH_P,
    MS,
    PROBLEM_ID,
    ClusterProtocolInstance,
    competition_ranges,
    cover_ranges,
    evaluate_cluster_protocol,
)

__all__ = [
    "Run",
    "Network",
    "simulate_run",
    "first_cycle",
    "frozen_lifetime",
    "relay_counts",
    "lifetime_bound",
    "corrected_cluster_protocol",
    "thesis_cluster_protocol",
    "leach_cluster_protocol",
    "eeuc_cluster_protocol",
    "exact_cluster_protocol",
    "simulate_cluster_protocol",
    "UNTIL",
]

UNTIL = ("fnd", "hnd", "all")


# ----------------------------------------------------------------------------------- the network
@dataclass
class Network:
    """Pair lists and per-node data of one instance under one variant (built once per run).

    ``ca, cb`` (listener, sender) are the pairs where the sender's range covers the listener,
    sorted by listener; ``cov_*`` the same pairs grouped by sender (CSR pointer ``cov_ptr``);
    ``near_*`` the pairs within gamma R0 grouped by listener and sorted by distance.
    """

    inst: ClusterProtocolInstance
    variant: str
    R: np.ndarray
    rule: Any
    ca: np.ndarray
    cb: np.ndarray
    cov: Any  # scipy CSR, rows = listeners, cols = senders
    cov_ptr: np.ndarray
    cov_a: np.ndarray
    cov_d: np.ndarray
    near: Any  # scipy CSR of the pairs within gamma R0
    near_ptr: np.ndarray
    near_b: np.ndarray
    near_d: np.ndarray
    tx_range: np.ndarray  # control broadcast over the node's own range (J)
    tx_gamma: float  # control broadcast over gamma R0 (J)
    dense: Any = None  # cov as a dense array for small networks (faster products)

    @classmethod
    def build(cls, inst: ClusterProtocolInstance, variant: str) -> Network:
        from scipy.sparse import csr_matrix
        from scipy.spatial import cKDTree

        p = inst.protocol
        n = inst.n
        if variant == "eeuc":
            R, rule = competition_ranges(inst), "eeuc"
        elif variant == "thesis":
            R, rule = cover_ranges(inst, "thesis"), "thesis"
        else:
            R, rule = cover_ranges(inst, p.cover_range), p.cover_range
        on = inst.reachable
        finite = R[on & np.isfinite(R)]
        reach = max(float(finite.max()) if finite.size else 0.0, p.gamma * p.R0)
        from mobopt.core.limits import check_memory

        area = min(math.pi * reach * reach, inst.width * inst.height) / (inst.width * inst.height)
        check_memory(
            120.0 * n * n * area, f"the pair lists of {n:,} nodes within {reach:g} m", "nodes"
        )
        pairs = cKDTree(inst.xy).query_pairs(reach, output_type="ndarray")
        if len(pairs):
            pairs = pairs[on[pairs[:, 0]] & on[pairs[:, 1]]]
        a = np.concatenate([pairs[:, 0], pairs[:, 1]]).astype(np.int64)
        b = np.concatenate([pairs[:, 1], pairs[:, 0]]).astype(np.int64)
        d = np.hypot(*(inst.xy[a] - inst.xy[b]).T)
        c = d <= R[b]
        ca, cb, cd = a[c], b[c], d[c]
        order = np.lexsort((ca, cb))
        cov = csr_matrix((np.ones(ca.size), (ca, cb)), shape=(n, n))
        g = d <= p.gamma * p.R0
        na, nb, nd = a[g], b[g], d[g]
        o2 = np.lexsort((nb, nd, na))
        na, nb, nd = na[o2], nb[o2], nd[o2]
        near = csr_matrix((np.ones(na.size), (na, nb)), shape=(n, n))
        r = inst.radio
        ptr = np.searchsorted(cb[order], np.arange(n + 1))
        by_sender = ca[order]
        dense = cov.toarray() if n <= 2000 else None
        return cls(
            inst,
            variant,
            R,
            rule,
            ca,
            cb,
            cov,
            ptr,
            by_sender,
            cd[order],
            near,
            np.searchsorted(na, np.arange(n + 1)),
            nb,
            nd,
            r.transmit(p.control_bits, np.maximum(R, 0.0)),
            float(r.transmit(p.control_bits, p.gamma * p.R0)),
            dense,
        )

    def heard(self, x: np.ndarray) -> np.ndarray:
        """For every node, how many of the senders marked in ``x`` reach it with their range."""
        xf = np.asarray(x, dtype=float)
        return self.dense @ xf if self.dense is not None else self.cov @ xf


def _rows(ptr: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Indices of the CSR rows ``rows`` (pointer ``ptr``), concatenated."""
    starts, lens = ptr[rows], ptr[rows + 1] - ptr[rows]
    total = int(lens.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    return np.repeat(starts - np.concatenate([[0], np.cumsum(lens)[:-1]]), lens) + np.arange(total)


def _first_per(keys: np.ndarray) -> np.ndarray:
    """Positions of the first occurrence of each value in ``keys`` (already grouped)."""
    if keys.size == 0:
        return np.zeros(0, dtype=np.int64)
    return np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])


# ------------------------------------------------------------------------------------ one cycle
@dataclass
class Cycle:
    head: np.ndarray
    next: np.ndarray
    candidates: np.ndarray
    blocked: np.ndarray
    ctrl: np.ndarray  # clustering energy per node
    e: np.ndarray  # energy of one data round per node
    messages: int
    heads: int
    delivered: int
    lost: int


def _elect(net: Network, alive: np.ndarray, cand: np.ndarray, E: np.ndarray, strict: bool):
    """Algorithm 1 in synchronous message rounds. Returns (heads, quitters, blocked) as masks.

    In each sweep every undecided candidate whose key beats all undecided candidates it hears
    (their ranges reach it) declares itself head; every undecided candidate that hears a new
    head's win quits, even when that head has less energy than itself (it may still have been
    waiting for a higher candidate). This is not the same as a greedy pass in energy order, which
    would let such a waiting candidate win later. With strict ties, tied candidates that hear each
    other block each other and stay undecided (``blocked``).
    """
    n = len(alive)
    if strict:
        key = E.astype(float)
    else:  # higher energy first, equal energies: the lower index wins
        rank = np.empty(n, dtype=np.int64)
        rank[np.lexsort((np.arange(n), -E))] = np.arange(n)
        key = -rank.astype(float)
    sub = cand[net.ca] & cand[net.cb]
    sa, sb = net.ca[sub], net.cb[sub]
    und = cand.copy()
    ch = np.zeros(n, bool)
    quit_ = np.zeros(n, bool)
    while und.any():
        m = und[sa] & und[sb]
        sa, sb = sa[m], sb[m]
        best = np.full(n, -np.inf)
        np.maximum.at(best, sa, key[sb])
        win = und & (key > best)
        if not win.any():
            break
        ch |= win
        und &= ~win
        heard = und[sa] & win[sb]
        q = np.zeros(n, bool)
        q[sa[heard]] = True
        quit_ |= q
        und &= ~q
    return ch, quit_, und


def _leach_heads(alive: np.ndarray, last_head: np.ndarray, c: int, rng) -> np.ndarray:
    epoch = max(1, int(round(1.0 / LEACH_P)))
    thr = LEACH_P / (1.0 - LEACH_P * (c % epoch))
    eligible = alive & (c - last_head >= epoch)  # not a head in the last 1/p cycles
    mu = rng.random(len(alive))
    return eligible & (mu < thr)


def relay_counts(heads: np.ndarray, nxt: np.ndarray, n: int):
    """Packets each head sends and receives per round when every head emits one packet that
    follows ``nxt`` to the MS (-1); a packet that comes back to a head it passed is dropped.

    Returns ``(sent, got, delivered, lost)``.
    """
    sent = np.zeros(n)
    got = np.zeros(n)
    m = len(heads)
    if m == 0:
        return sent, got, 0, 0
    pos = heads.copy()
    src = np.arange(m)
    visited = np.zeros((m, n), bool) if m * n <= 50_000_000 else None
    if visited is not None:
        visited[src, pos] = True
    delivered = lost = 0
    steps = 0
    while pos.size:
        np.add.at(sent, pos, 1.0)
        w = nxt[pos]
        done = w == MS
        delivered += int(done.sum())
        pos, src, w = pos[~done], src[~done], w[~done]
        np.add.at(got, w, 1.0)
        steps += 1
        if visited is not None:
            loop = visited[src, w]
            visited[src, w] = True
        else:  # large networks: acyclic variants only need a step cap
            loop = np.full(w.shape, steps > m)
        lost += int(loop.sum())
        pos, src = w[~loop], src[~loop]
    return sent, got, delivered, lost


def _cycle(
    net: Network, alive: np.ndarray, E: np.ndarray, rng, c: int, last_head: np.ndarray
) -> Cycle | None:
    inst, variant = net.inst, net.variant
    p, r = inst.protocol, inst.radio
    n = inst.n
    lc, ld = p.control_bits, p.data_bits
    xy = inst.xy
    idx = np.arange(n)
    ctrl = np.zeros(n)
    cand = np.zeros(n, bool)
    blocked = np.zeros(n, bool)
    quit_ = np.zeros(n, bool)
    if variant == "leach":
        ch = _leach_heads(alive, last_head, c, rng)
        for _ in range(
            20
        ):  # nobody volunteered (the epoch's eligible set ran dry): a fresh draw, all eligible
            if ch.any():
                break
            ch = alive & (rng.random(n) < LEACH_P)
        if not ch.any():  # a tiny network: the node with the most energy serves alone
            ch = np.zeros(n, bool)
            ch[np.flatnonzero(alive)[np.argmax(E[alive])]] = True
    else:
        mu = rng.random(n)
        if variant == "eeuc":
            cand = alive & (mu < EEUC_PROBABILITY)
        else:
            cand = alive & (mu * E > p.beta)
        if not cand.any():
            if variant == "thesis":
                return None
            cand = alive.copy()  # nobody passes mu e > beta: every alive node competes
        ch, quit_, blocked = _elect(
            net,
            alive,
            cand,
            E,
            strict=(variant == "thesis" or (variant == "corrected" and p.tie_break == "strict")),
        )
        if not ch.any():
            return None
    cm = alive & ~ch
    head = np.full(n, -1, dtype=np.int64)
    head[ch] = idx[ch]
    heads = idx[ch]
    # --- members join a head: the nearest head whose offer (range R_head) reaches them
    if variant in ("corrected", "thesis"):
        rows = _rows(net.cov_ptr, heads)
        la, ldist = net.cov_a[rows], net.cov_d[rows]
        lb = np.repeat(heads, net.cov_ptr[heads + 1] - net.cov_ptr[heads])
        keep = cm[la]
        la, lb, ldist = la[keep], lb[keep], ldist[keep]
        o = np.lexsort((lb, ldist, la))
        f = _first_per(la[o])
        head[la[o][f]] = lb[o][f]
    lone = cm & (head < 0)
    if lone.any():
        from scipy.spatial import cKDTree

        _, j = cKDTree(xy[heads]).query(xy[lone])
        head[lone] = heads[np.atleast_1d(j)]
    dh = np.zeros(n)
    dh[cm] = np.hypot(*(xy[cm] - xy[head[cm]]).T)
    members = np.bincount(head[cm], minlength=n).astype(float)
    # --- next hops, from the head-to-head pairs within gamma R0 (grouped by head, nearest first)
    nxt = np.full(n, -2, dtype=np.int64)
    nxt[ch] = MS
    rd = inst.route_distance
    hops = inst.hops
    rows = _rows(net.near_ptr, heads)
    pa = np.repeat(heads, net.near_ptr[heads + 1] - net.near_ptr[heads])
    pb, pd = net.near_b[rows], net.near_d[rows]
    keep = ch[pb]
    pa, pb, pd = pa[keep], pb[keep], pd[keep]
    if variant in ("corrected", "thesis"):
        if variant == "corrected":
            eta = E / (members + 1.0)
            ok = hops[pb] < hops[pa]
        else:
            with np.errstate(divide="ignore"):
                eta = np.where(members > 0, E / np.maximum(members, 1.0), np.inf)
            ok = hops[pb] <= hops[pa]
        sel = np.flatnonzero((hops[pa] > 1) & ok)
        sel = sel[np.argsort(-eta[pb[sel]], kind="stable")]
        sel = sel[np.argsort(pa[sel], kind="stable")]
        f = _first_per(pa[sel])
        nxt[pa[sel[f]]] = pb[sel[f]]
        if variant == "corrected":
            chose = np.zeros(n, bool)
            chose[pa[sel[f]]] = True
            for i in np.flatnonzero(ch & (hops > 1) & ~chose):
                lower = heads[hops[heads] < hops[i]]
                if lower.size:
                    dd = np.hypot(*(xy[lower] - xy[i]).T)
                    j = int(np.argmin(dd))
                    if dd[j] < rd[i]:
                        nxt[i] = lower[j]
    elif variant == "eeuc":
        sel = np.flatnonzero((rd[pa] > inst.ms_range) & (rd[pb] < rd[pa]))
        cost = pd[sel] ** 2 + rd[pb[sel]] ** 2
        sel = sel[np.argsort(cost, kind="stable")]
        sel = sel[np.argsort(pa[sel], kind="stable")]
        f = _first_per(pa[sel])
        nxt[pa[sel[f]]] = pb[sel[f]]
    dn = np.where(
        nxt[heads] == MS, rd[heads], np.hypot(*(xy[heads] - xy[np.maximum(nxt[heads], 0)]).T)
    )
    dnext = np.zeros(n)
    dnext[heads] = dn
    # --- clustering messages (energy and count)
    tx, rx = r.transmit, float(r.receive(lc))
    if variant == "leach":
        diag = math.hypot(inst.width, inst.height)
        m = int(ch.sum())
        ctrl[ch] += float(tx(lc, diag))
        ctrl[alive] += rx * (m - ch[alive].astype(float))  # every ADV, own excluded
        ctrl[cm] += tx(lc, dh[cm])  # join request
        np.add.at(ctrl, head[cm], rx)
        far = np.zeros(n)
        np.maximum.at(far, head[cm], dh[cm])
        tdma = ch & (members > 0)
        ctrl[tdma] += tx(lc, far[tdma])  # TDMA schedule
        ctrl[cm] += rx
        messages = m + int(cm.sum()) + int(tdma.sum())
    else:
        fc, fh, fq = cand.astype(float), ch.astype(float), quit_.astype(float)
        ctrl += net.tx_range * (fc + 2.0 * fh + fq)  # Compete; Win and Offer; Quit
        heard_ch = net.heard(fh)
        ctrl += rx * np.where(cand, net.heard(fc + fq) + heard_ch, 0.0)  # Compete and Quit; Win
        ctrl[cm] += rx * heard_ch[cm]  # CM-CH-Offer
        ctrl[cm] += tx(lc, dh[cm]) + rx  # CM-CH-Request sent, Confirm received
        np.add.at(ctrl, head[cm], rx + tx(lc, dh[cm]))
        ctrl[ch] += net.tx_gamma  # CH-CH-Offer
        np.add.at(ctrl, pa, rx)  # each head hears every head near it
        conf = heads[nxt[heads] >= 0]
        ctrl[conf] += tx(lc, dnext[conf])  # CH-CH-Confirm
        np.add.at(ctrl, nxt[conf], rx)
        messages = (
            int(cand.sum())
            + 2 * int(ch.sum())
            + int(quit_.sum())
            + 2 * int(cm.sum())
            + int(ch.sum())
            + len(conf)
        )
    # --- one data round
    sent, got, delivered, lost = relay_counts(heads, nxt, n)
    e = np.zeros(n)
    e[alive] = float(r.sense(ld))
    e[cm] += tx(ld, dh[cm])
    e[ch] += (
        members[ch] * float(r.receive(ld))
        + r.aggregate(ld, members[ch] + 1.0)
        + sent[ch] * tx(ld, dnext[ch])
        + got[ch] * float(r.receive(ld))
    )
    nxt_out = np.where(ch, nxt, -2)
    return Cycle(
        head,
        nxt_out,
        np.flatnonzero(cand),
        np.flatnonzero(blocked),
        ctrl,
        e,
        messages,
        int(ch.sum()),
        delivered,
        lost,
    )


def check_clustering(
    inst: ClusterProtocolInstance, cyc: Cycle, alive: np.ndarray, variant: str
) -> list[str]:
    """The checks made after every clustering: each alive node in exactly one cluster, the head
    graph acyclic with strictly decreasing hop (corrected) or distance (EEUC), every alive node
    reaching the MS. Returns the failures (the thesis variant may loop: reported, not failed)."""
    n = inst.n
    out = []
    ch = alive & (cyc.head == np.arange(n))
    if np.any(cyc.head[alive] < 0) or not np.all(ch[cyc.head[alive]]):
        out.append("an alive node is not in exactly one cluster")
    heads = np.flatnonzero(ch)
    nx = cyc.next[heads]
    if variant == "corrected" and np.any(inst.hops[nx[nx >= 0]] >= inst.hops[heads[nx >= 0]]):
        out.append("a head forwards to a head of no lower hop")
    if variant == "eeuc" and np.any(
        inst.route_distance[nx[nx >= 0]] >= inst.route_distance[heads[nx >= 0]]
    ):
        out.append("a head forwards to a head no nearer the route")
    if variant != "thesis" and cyc.lost:
        out.append("a packet does not reach the MS")
    return out


# ------------------------------------------------------------------------------------- one run
@dataclass
class Run:
    """A simulated run; :meth:`solution` is what the ledger replays."""

    variant: str
    cover_rule: Any
    cycles: list = field(default_factory=list)
    alive: list = field(default_factory=list)
    clusters: list = field(default_factory=list)
    messages: list = field(default_factory=list)
    death_round: np.ndarray | None = None
    energy: np.ndarray | None = None
    spent: dict = field(default_factory=dict)
    fnd: int = 0
    hnd: int | None = 0
    stopped: str = ""
    frozen: bool = False
    loops: int = 0
    wall_time: float = 0.0

    def solution(self) -> dict:
        return {
            "variant": self.variant,
            "cover_rule": self.cover_rule,
            "frozen": self.frozen,
            "fnd": self.fnd,
            "hnd": self.hnd,
            "alive": list(self.alive),
            "clusters": list(self.clusters),
            "death_round": self.death_round.tolist(),
            "stopped": self.stopped,
            "cycles": self.cycles,
        }


def simulate_run(
    inst: ClusterProtocolInstance,
    variant: str = "corrected",
    *,
    seed=0,
    until: str = "hnd",
    frozen: bool = False,
    record: bool = True,
    checks: bool = True,
    net: Network | None = None,
    on_cycle=None,
) -> Run:
    """Simulate one run of ``variant`` (see the module docstring) until ``until`` (``fnd``: the
    first death; ``hnd``: half the reachable nodes dead; ``all``) or ``max_rounds``.

    ``on_cycle(k, cycle, energy, alive)``, if given, sees every clustering with the residual
    energy after its messages (before its data rounds).

    ``frozen``: keep the first cycle's structure for ever (no re-clustering, no ``k`` limit) and
    stop at the first death: the η-rule's lifetime of that clustering.
    """
    t0 = time.perf_counter()
    if until not in UNTIL:
        raise InstanceError(f"must be one of {', '.join(UNTIL)}; got {until!r}", "until")
    p = inst.protocol
    n = inst.n
    rng = np.random.default_rng(seed)
    net = net or Network.build(inst, variant)
    tol = ENERGY_RTOL * p.initial_energy
    E = p.initial_energy - inst.initial_energy_spent  # out-of-reach nodes keep theirs
    alive = inst.reachable & (E >= -tol)
    reach = int(inst.reachable.sum())
    death = np.zeros(n, dtype=np.int64)
    run = Run(variant=variant, cover_rule=net.rule, frozen=frozen)
    spent = {
        "initial": float(inst.initial_energy_spent.sum()),
        "control": 0.0,
        "head": 0.0,
        "member": 0.0,
    }
    last_head = np.full(n, -(10**9), dtype=np.int64)
    rnd = 0
    c = 0
    k = p.rounds_per_cycle
    while alive.any() and rnd < p.max_rounds:
        cyc = _cycle(net, alive, E, rng, c, last_head)
        if cyc is None:
            run.stopped = f"no cluster head could be elected at round {rnd + 1}"
            break
        if checks:
            bad = check_clustering(inst, cyc, alive, variant)
            if bad:
                raise AssertionError(f"{variant} cycle {c}: " + "; ".join(bad))
        run.loops += cyc.lost
        ch = alive & (cyc.head == np.arange(n))
        last_head[ch] = c
        E = E - cyc.ctrl
        spent["control"] += float(cyc.ctrl.sum())
        if on_cycle is not None:
            on_cycle(c, cyc, E.copy(), alive.copy())
        rec = (
            {
                "start_round": rnd + 1,
                "head": cyc.head.tolist(),
                "next": cyc.next.tolist(),
                "candidates": cyc.candidates.tolist(),
                "blocked": cyc.blocked.tolist(),
            }
            if record
            else None
        )
        run.clusters.append(cyc.heads)
        run.messages.append(cyc.messages)
        c += 1
        died = alive & (E < -tol)
        if died.any():
            death[died] = rnd + 1
            spent["control"] += float(E[died].sum())  # a dying node spends only what it had
            E[died] = 0.0
            alive = alive & ~died
            if record:
                rec.update(rounds=0, deaths=np.flatnonzero(died).tolist())
                run.cycles.append(rec)
            if until == "fnd" or frozen:
                break
            continue
        e = cyc.e
        live = np.flatnonzero(alive)
        afford = np.floor((E[live] + tol) / e[live]).astype(np.int64)
        cap = p.max_rounds - rnd
        limit = cap if frozen else min(k, cap)
        full = int(min(limit, afford.min()))
        E[alive] -= full * e[alive]
        spent["head"] += full * float(e[ch].sum())
        spent["member"] += full * float(e[alive & ~ch].sum())
        run.alive.extend([int(alive.sum())] * full)
        rnd += full
        rounds = full
        dying_idx: list = []
        if full < limit:
            dying = np.zeros(n, bool)
            dying[live[afford == full]] = True
            survivors = alive & ~dying
            spent["head"] += float(e[ch & survivors].sum() + E[ch & dying].sum())
            spent["member"] += float(e[~ch & survivors].sum() + E[~ch & dying].sum())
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
        if frozen:
            break
        if until == "fnd" and dying_idx:
            break
        if until == "hnd" and alive.sum() < reach / 2.0:
            break
    arr = np.asarray(run.alive, dtype=np.int64)
    below = np.flatnonzero(arr < reach)
    run.fnd = int(below[0]) if below.size else len(arr)
    half = np.flatnonzero(arr < reach / 2.0)
    run.hnd = (
        None if frozen else (int(half[0]) if half.size else len(arr))
    )  # a frozen run stops at FND
    if (
        not below.size and not run.stopped
    ):  # (a first death in the clustering messages is a normal end)
        if rnd >= p.max_rounds:
            run.stopped = f"max_rounds {p.max_rounds} reached with every node alive"
        elif frozen:
            run.stopped = "the frozen structure ended"
    run.death_round = death
    run.energy = E
    run.spent = spent
    run.wall_time = time.perf_counter() - t0
    return run


# ---------------------------------------------------------------------------- frozen structure
def first_cycle(inst: ClusterProtocolInstance, seed=0, variant: str = "corrected"):
    """The first clustering of a run: ``(cycle, energy after its messages, network)``."""
    p = inst.protocol
    net = Network.build(inst, variant)
    rng = np.random.default_rng(seed)
    E = p.initial_energy - inst.initial_energy_spent  # out-of-reach nodes keep theirs
    alive = inst.reachable & (E >= -ENERGY_RTOL * p.initial_energy)
    cyc = _cycle(net, alive, E, rng, 0, np.full(inst.n, -(10**9), dtype=np.int64))
    if cyc is None:
        return None, E, net
    return cyc, E - cyc.ctrl, net


def frozen_lifetime(energy: np.ndarray, per_round: np.ndarray, alive: np.ndarray) -> int:
    r"""FND of a frozen structure in closed form: :math:`\min_i \lfloor E_i / e_i \rfloor` over
    the alive nodes (rounds every node completes)."""
    live = np.flatnonzero(alive & (per_round > 0))
    if live.size == 0:
        return 0
    tol = ENERGY_RTOL * float(np.max(np.abs(energy[live])) or 1.0)
    return int(np.floor((energy[live] + tol) / per_round[live]).min())


def lifetime_bound(
    inst: ClusterProtocolInstance,
    head: np.ndarray,
    energy: np.ndarray,
    tree_next=None,
    *,
    time_limit: float | None = None,
):
    """Solve the maximum-lifetime LP of a fixed clustering (:func:`build_cluster_protocol_lp`).

    Returns ``(outcome, model)``; ``model.T.value`` is the LP optimum (rounds, fractional).
    """
    from mobopt.models.cluster_protocol import build_cluster_protocol_lp
    from mobopt.solvers.highs import solve_with_highs

    model = build_cluster_protocol_lp(inst, head, energy, tree_next)
    out = solve_with_highs(model, time_limit=time_limit)
    return out, model


# ------------------------------------------------------------------------------------- methods
def _result(
    inst,
    method: str,
    run: Run,
    seed,
    params: Mapping[str, Any],
    *,
    bound=None,
    status=Status.FEASIBLE,
    stop=Stop.COMPLETED,
    message: str = "",
    solver="mobopt",
    version="",
) -> Result:
    metrics = {
        "fnd": run.fnd,
        "hnd": run.hnd,
        "rounds": len(run.alive),
        "cycles": len(run.clusters),
        "mean_clusters": float(np.mean(run.clusters)) if run.clusters else 0.0,
        "energy_initial": run.spent.get("initial"),
        "energy_control": run.spent.get("control"),
        "energy_heads": run.spent.get("head"),
        "energy_members": run.spent.get("member"),
        "lost_packets_per_round": run.loops,
        "simulation_s": run.wall_time,
    }
    msg = "; ".join(x for x in (message, run.stopped) if x)
    return Result(
        PROBLEM_ID,
        inst.name,
        method,
        status,
        stop,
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


def _heuristic(inst, variant: str, method: str, seed, until: str) -> Result:
    run = simulate_run(inst, variant, seed=seed or 0, until=until)
    return _result(inst, method, run, seed, {"variant": variant, "until": until})


def corrected_cluster_protocol(
    inst: ClusterProtocolInstance, *, seed: int | None = None, until: str = "hnd"
) -> Result:
    """The protocol with the errata fixed (the instance's cover range rule and tie break)."""
    return _heuristic(inst, "corrected", "corrected", seed, until)


def thesis_cluster_protocol(
    inst: ClusterProtocolInstance, *, seed: int | None = None, until: str = "hnd"
) -> Result:
    """The protocol as printed: literal cover range, strict ties, "no larger hop"."""
    return _heuristic(inst, "thesis", "thesis", seed, until)


def leach_cluster_protocol(
    inst: ClusterProtocolInstance, *, seed: int | None = None, until: str = "hnd"
) -> Result:
    """LEACH with p = 0.05 per cycle, heads straight to the route."""
    return _heuristic(inst, "leach", "leach", seed, until)


def eeuc_cluster_protocol(
    inst: ClusterProtocolInstance, *, seed: int | None = None, until: str = "hnd"
) -> Result:
    """EEUC (competition radius from the Euclidean distance to the route), multi-hop heads."""
    return _heuristic(inst, "eeuc", "eeuc", seed, until)


def exact_cluster_protocol(
    inst: ClusterProtocolInstance, *, seed: int | None = None, time_limit: float | None = None
) -> Result:
    r"""Certified lifetime bound of the first cycle's clustering, with the η-rule as incumbent.

    The corrected protocol's first clustering (seeded) is frozen: the same heads and members for
    ever, no re-clustering. The incumbent is the η-rule's tree on it, run until the first death
    (its FND, recomputed by the ledger); the bound is :math:`\lfloor T^* \rfloor`, with
    :math:`T^*` the optimum of the maximum-lifetime LP (:func:`build_cluster_protocol_lp`) over
    the same clustering and residual energies. What is proven: no routing of the heads' packets
    over the LP's links (head-to-head within gamma R0, the tree's own links, head-to-MS for
    heads within ms_range), splittable or not, keeps every node of this clustering alive for
    more than the bound. It is not a bound on the re-clustering protocol.
    """
    t0 = time.perf_counter()
    s = seed or 0
    run = simulate_run(inst, "corrected", seed=s, frozen=True)
    cyc, E1, net = first_cycle(inst, s, "corrected")
    params = {"variant": "corrected", "frozen": True}
    if cyc is None:
        return Result(
            PROBLEM_ID,
            inst.name,
            "exact",
            Status.NO_SOLUTION,
            Stop.COMPLETED,
            None,
            None,
            None,
            time.perf_counter() - t0,
            sense="max",
            seed=seed,
            message="no cluster head in the first cycle",
        )
    left = None if time_limit is None else max(time_limit - (time.perf_counter() - t0), 1e-3)
    out, model = lifetime_bound(inst, cyc.head, E1, cyc.next, time_limit=left)
    from mobopt.solvers.highs import highs_version

    t_star = float(model.T.value) if out.has_solution and out.status == Status.OPTIMAL else None
    bound = float(math.floor(t_star * (1 + 1e-9) + 1e-9)) if t_star is not None else None
    if bound is not None and bound < run.fnd:  # cannot happen: the tree is a feasible LP point
        bound = float(run.fnd)
    status = Status.OPTIMAL if bound is not None and bound == run.fnd else Status.FEASIBLE
    stop = out.stop if bound is None else Stop.COMPLETED
    msg = (
        f"first-cycle clustering frozen ({cyc.heads} heads); eta-rule FND {run.fnd} rounds, LP bound "
        f"{t_star:.3f} rounds over every routing of this clustering (not a bound on re-clustering)"
        if t_star is not None
        else f"LP not solved: {out.message}"
    )
    res = _result(
        inst,
        "exact",
        run,
        seed,
        params,
        bound=bound,
        status=status,
        stop=stop,
        message=msg,
        solver="highs",
        version=highs_version(),
    )
    return res.replace(
        runtime_s=time.perf_counter() - t0,
        metrics={**res.metrics, "lp_rounds": t_star, "first_cycle_heads": cyc.heads},
    )


# ------------------------------------------------------------------------------- simulate action
def _stats(values):
    v = np.asarray(values, float)
    return {
        "mean": float(v.mean()),
        "std": float(v.std()),
        "min": float(v.min()),
        "max": float(v.max()),
    }


def simulate_cluster_protocol(
    inst: ClusterProtocolInstance,
    results: Sequence[Result] = (),
    *,
    trials: int = 10,
    seed: int | None = 0,
    **options: Any,
) -> dict:
    """Run the protocol variants over ``trials`` seeds and report lifetimes.

    Options: ``variants`` (default ``corrected,thesis,eeuc,leach``; also ``masp`` and
    ``mobicluster``, with their default settings), ``until`` (``hnd``),
    ``lp_bound`` (false: also solve the first cycle's lifetime LP for the first seed),
    ``lp_cycles`` (0: for the first seed of ``corrected``, compare the eta-rule's frozen lifetime
    with the LP bound for each of the first N clusterings, from the energies of that moment).

    Returns the contract's ``{"fnd", "hnd", "alive", "clusters", "lifetime_bound"}`` for the first
    variant's first seed, ``variants`` with per-seed FND/HND and their statistics, and ``text``.
    Results given with ``--result`` are replayed by the ledger and reported too.
    """
    known = {"variants", "until", "lp_bound", "lp_cycles"}
    for key in options:
        if key not in known:
            raise InstanceError(
                f"unknown option {key!r} for simulate; known: {', '.join(sorted(known))}",
                f"option {key}",
            )
    variants = options.get("variants", "corrected,thesis,eeuc,leach")
    if isinstance(variants, str):
        variants = [v.strip() for v in variants.split(",") if v.strip()]
    known_variants = ("corrected", "thesis", "eeuc", "leach", "masp", "mobicluster")
    for v in variants:
        if v not in known_variants:
            raise InstanceError(
                f"unknown variant {v!r}; known: {', '.join(known_variants)}", "option variants"
            )
    until = options.get("until", "hnd")
    if until not in UNTIL:
        raise InstanceError(f"must be one of {', '.join(UNTIL)}; got {until!r}", "option until")
    want_lp = str(options.get("lp_bound", False)).lower() in ("1", "true", "yes", "on")
    try:
        lp_cycles = int(options.get("lp_cycles", 0))
    except (TypeError, ValueError):
        raise InstanceError(
            f"must be an integer >= 0, got {options.get('lp_cycles')!r}", "option lp_cycles"
        ) from None
    if lp_cycles < 0:
        raise InstanceError(f"must be an integer >= 0, got {lp_cycles}", "option lp_cycles")
    if not isinstance(trials, int) or trials < 1:
        raise InstanceError(f"must be an integer >= 1, got {trials!r}", "--trials")
    base = 0 if seed is None else int(seed)
    report: dict[str, Any] = {
        "problem": PROBLEM_ID,
        "instance": inst.name,
        "trials": trials,
        "seed": base,
        "variants": {},
    }
    lines = [
        f"{inst.name}: {int(inst.reachable.sum())} reachable nodes, {trials} seeds, until {until}",
        f"{'variant':<10} {'FND mean':>9} {'std':>7} {'min':>6} {'max':>6} {'HND mean':>9} "
        f"{'clusters':>9} {'s/run':>7}",
    ]
    from mobopt.solvers.cluster_protocol_batch import (
        simulate_runs,
    )  # batched for corrected and thesis

    for vi, v in enumerate(variants):
        if v in ("masp", "mobicluster"):  # the published baselines, with their defaults
            from mobopt.solvers.cluster_baselines import simulate_flow

            runs = [
                simulate_flow(inst, v, seed=base + t, until=until, record=False)
                for t in range(trials)
            ]
        else:
            runs = simulate_runs(inst, v, [base + t for t in range(trials)], until=until)
        fnd = [r.fnd for r in runs]
        hnd = [r.hnd for r in runs]
        entry = {
            "fnd": fnd,
            "hnd": hnd,
            "fnd_stats": _stats(fnd),
            "hnd_stats": _stats(hnd),
            "mean_clusters": float(
                np.mean([np.mean(r.clusters) if r.clusters else 0 for r in runs])
            ),
            "seconds_per_run": float(np.mean([r.wall_time for r in runs])),
            "energy": {k: float(np.mean([r.spent[k] for r in runs])) for k in runs[0].spent},
            "stopped": [r.stopped for r in runs if r.stopped][:3],
        }
        if v == "masp" and runs[0].infos:  # the first assignment: integer program and greedy
            entry["assignment"] = dict(runs[0].infos[0])
        report["variants"][v] = entry
        hnd_text = "-" if until == "fnd" else f"{entry['hnd_stats']['mean']:.1f}"
        lines.append(
            f"{v:<10} {entry['fnd_stats']['mean']:>9.1f} {entry['fnd_stats']['std']:>7.1f} "
            f"{entry['fnd_stats']['min']:>6.0f} {entry['fnd_stats']['max']:>6.0f} "
            f"{hnd_text:>9} {entry['mean_clusters']:>9.1f} "
            f"{entry['seconds_per_run']:>7.3f}"
        )
        if vi == 0:
            first = runs[0]
            report.update(
                fnd=first.fnd,
                hnd=first.hnd,
                alive=list(first.alive),
                clusters=list(first.clusters),
                variant=v,
            )
    if "masp" in report["variants"] and "assignment" in report["variants"]["masp"]:
        a = report["variants"]["masp"]["assignment"]
        lines.append(
            f"masp assignment: IP {a.get('exact_objective')} (bound {a.get('exact_bound')}, "
            f"{a.get('exact_status')}, {a.get('exact_s', 0):.2f} s), greedy "
            f"{a.get('greedy_objective')} ({a.get('greedy_s', 0):.2f} s); collected "
            f"{a.get('exact_collected')} / {a.get('greedy_collected')}, largest subsink load "
            f"{a.get('exact_max_load')} / {a.get('greedy_max_load')}"
        )
    report["lifetime_bound"] = None
    if want_lp:
        cyc, E1, _ = first_cycle(inst, base, "corrected")
        if cyc is not None:
            alive = inst.reachable.copy()
            out, model = lifetime_bound(inst, cyc.head, E1, cyc.next)
            eta = frozen_lifetime(E1, cyc.e, alive)
            if out.status == Status.OPTIMAL:
                report["lifetime_bound"] = float(model.T.value)
                report["frozen_eta_fnd"] = eta
                lines.append(
                    f"first cycle frozen: eta-rule FND {eta} rounds, LP bound {model.T.value:.2f} rounds "
                    f"({cyc.heads} heads)"
                )
    if lp_cycles:
        rows: list[dict] = []

        def compare(k, cyc, E, alive):
            if k < lp_cycles:
                eta = frozen_lifetime(E, cyc.e, alive)
                out, model = lifetime_bound(inst, cyc.head, E, cyc.next)
                lp = float(model.T.value) if out.status == Status.OPTIMAL else None
                rows.append(
                    {
                        "cycle": k + 1,
                        "heads": cyc.heads,
                        "eta_fnd": eta,
                        "lp_bound": lp,
                        "gap": None
                        if lp is None
                        else (math.floor(lp + 1e-9) - eta) / max(math.floor(lp + 1e-9), 1),
                    }
                )

        simulate_run(inst, "corrected", seed=base, until=until, record=False, on_cycle=compare)
        report["lp_cycles"] = rows
        lines.append("cycle by cycle (corrected, first seed): frozen eta-rule FND / LP bound")
        lines.extend(
            f"  cycle {r['cycle']:>3}: {r['heads']:>3} heads, {r['eta_fnd']:>5} / "
            f"{r['lp_bound'] if r['lp_bound'] is None else round(r['lp_bound'], 1)}"
            for r in rows
        )
    replay = []
    for res in results:
        if res.solution:
            ev = evaluate_cluster_protocol(inst, res.solution)
            replay.append(
                {
                    "method": res.method,
                    "feasible": ev.feasible,
                    "fnd": ev.objective,
                    "hnd": ev.metrics.get("hnd"),
                    "violations": list(ev.violations[:3]),
                }
            )
            lines.append(
                f"result {res.method}: ledger FND {ev.objective}, HND {ev.metrics.get('hnd')}, "
                f"{'consistent' if ev.feasible else 'INCONSISTENT: ' + '; '.join(ev.violations[:2])}"
            )
    report["results"] = replay
    report["text"] = "\n".join(lines)
    return report
