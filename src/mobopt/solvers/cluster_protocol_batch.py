r"""Many election seeds of one cluster-protocol setting at once: the sweep's fast path.

:func:`simulate_batch` runs the ``corrected`` and ``thesis`` variants of
:func:`mobopt.solvers.cluster_protocol.simulate_run` for a list of seeds on one instance, with
every per-cycle quantity held as an array of shape ``(seeds, n)``. Each seed keeps its own
random stream (``numpy.random.default_rng(seed)``, one ``random(n)`` draw per clustering, the
same numbers as the single run), so every seed gives exactly the run that ``simulate_run``
gives for it: the same FND, HND, alive curve, clusters and messages per cycle, death rounds and
final energies, bit for bit. ``tests/test_cluster_protocol.py`` checks this against the
single-run simulator.

How it is exact. Every floating-point quantity is computed with the same operations in the same
order as the single run: the distances, and the transmit energies over them, are tabulated once
per setting (``n x n``, the same ``hypot`` of the same differences); the sums that
``np.add.at`` builds up one term at a time in the single run are built up the same way here,
with the terms in the same order within each seed; head counts are exact integer sums. The
election, the attachment of members, the choice of next hop and the tie breaks of the single
run (lowest index among equal energies; nearest then lowest-index head; largest eta then
nearest then lowest-index next hop) are the same minima and maxima over the same pair lists,
taken per seed.

What is computed once per setting instead of per cycle: the cover and gamma R0 pair lists and
their orders, a padded table of the senders each node hears, the distance and transmit tables,
the static part of the next-hop rule (hop levels), and the transmit energies to the route.
Counts of senders heard are sparse products in float32, exact for whole numbers, rather than
dense matrix products (a busy machine's threaded BLAS made those slower than everything else).

The structural checks of :func:`~mobopt.solvers.cluster_protocol.check_clustering` run on every
clustering of every seed unless ``checks=False`` (the same checks, vectorised across seeds).

Limits: the ``corrected`` and ``thesis`` variants, no frozen runs and no per-cycle records
(``record=False`` of the single run); at most :data:`MAX_NODES` nodes (the tables are dense).
:func:`simulate_runs` falls back to the single-run simulator for everything else.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mobopt.instances.cluster_protocol import ENERGY_RTOL, MS, ClusterProtocolInstance
from mobopt.solvers.cluster_protocol import UNTIL, Network, Run, simulate_run

__all__ = ["MAX_NODES", "BATCH_VARIANTS", "BatchNetwork", "simulate_batch", "simulate_runs"]

#: Largest network the batched simulator takes (its distance and energy tables are n x n).
MAX_NODES = 2000
#: Variants the batched simulator runs.
BATCH_VARIANTS = ("corrected", "thesis")
_FLAT_SHARE = (
    0.08  # the election's sweeps go over to pair lists below this share of undecided nodes
)
_ALL_PAIRS_COST = 8  # head pairs: cost of one all-pairs entry against one mask entry (measured)
_COLUMNS = 8  # election: sender columns gathered together
_RNG_CHUNK = 8  # clusterings drawn ahead per seed (one random(n) each; same stream)


def _segments(ptr: np.ndarray, rows: np.ndarray):
    """Entry positions of the CSR rows ``rows`` (pointer ``ptr``) and, per entry, which row."""
    starts = ptr[rows]
    lens = ptr[rows + 1] - starts
    total = int(lens.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    owner = np.repeat(np.arange(rows.size), lens)
    offs = np.cumsum(lens) - lens
    return starts[owner] + (np.arange(total) - offs[owner]), owner


@dataclass
class BatchNetwork:
    """Everything of one instance and variant that the cycles only read (built once)."""

    net: Network
    strict: bool
    D: np.ndarray  # node-to-node distances (m)
    TXc: np.ndarray  # control packet over D (J)
    TXd: np.ndarray  # data packet over D (J)
    txd_rd: np.ndarray  # data packet to the route
    cov_rank: (
        np.ndarray
    )  # per sender-grouped cover entry: its rank in (listener, distance, sender) order
    sender_by_rank: np.ndarray
    near_a: np.ndarray  # gamma R0 pairs, grouped by listener, nearest first
    near_link: np.ndarray  # the pair may carry a head's packets (hop rule and hop > 1)
    nbr_cols: (
        np.ndarray
    )  # (most senders heard, n): column t = each node's t-th sender, nodes by degree
    nbr_from: np.ndarray  # column t: the first node (by degree) that hears more than t senders
    by_degree: np.ndarray  # nodes by the number of senders they hear
    lcb: np.ndarray  # cover pairs grouped by listener: the senders, CSR pointer lptr
    lptr: np.ndarray
    near_pos: (
        np.ndarray
    )  # (n * n): position of pair (i, j) at i * n + j in the gamma R0 list, -1 if not within
    cov32: object  # the cover matrix (rows listeners, columns senders) in float32

    @classmethod
    def build(
        cls, inst: ClusterProtocolInstance, variant: str, net: Network | None = None
    ) -> BatchNetwork:
        if variant not in BATCH_VARIANTS:
            raise ValueError(
                f"the batched simulator runs {', '.join(BATCH_VARIANTS)}, not {variant!r}"
            )
        if inst.n > MAX_NODES:
            raise ValueError(f"the batched simulator takes at most {MAX_NODES} nodes, not {inst.n}")
        net = net or Network.build(inst, variant)
        p, r = inst.protocol, inst.radio
        xy = inst.xy
        D = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
        strict = variant == "thesis" or (variant == "corrected" and p.tie_break == "strict")
        n = inst.n
        sender = np.repeat(np.arange(n), np.diff(net.cov_ptr))
        o = np.lexsort((sender, net.cov_d, net.cov_a))
        rank = np.empty(o.size, dtype=np.int64)
        rank[o] = np.arange(o.size)
        near_a = np.repeat(np.arange(n), np.diff(net.near_ptr))
        hops = inst.hops
        nb = net.near_b
        ok = hops[nb] < hops[near_a] if variant == "corrected" else hops[nb] <= hops[near_a]
        rd = inst.route_distance
        lo = np.lexsort((net.cb, net.ca))
        lca, lcb = net.ca[lo], net.cb[lo]
        lptr = np.searchsorted(lca, np.arange(n + 1))
        deg = np.diff(lptr)
        nbr = np.full((n, max(int(deg.max(initial=0)), 1)), n, dtype=np.int64)
        nbr[lca, np.arange(lca.size) - lptr[lca]] = lcb
        by_degree = np.argsort(deg, kind="stable")
        near_pos = np.full(n * n, -1, dtype=np.int32)
        near_pos[near_a * n + nb] = np.arange(nb.size)
        return cls(
            net,
            strict,
            D,
            r.transmit(p.control_bits, D),
            r.transmit(p.data_bits, D),
            r.transmit(p.data_bits, rd),
            rank,
            sender[o],
            near_a,
            ok & (hops[near_a] > 1),
            np.ascontiguousarray(nbr[by_degree].T),
            np.searchsorted(deg[by_degree], np.arange(nbr.shape[1]), side="right"),
            by_degree,
            lcb,
            lptr,
            near_pos,
            net.cov.astype(np.float32),
        )

    def heard(self, X: np.ndarray) -> np.ndarray:
        """Per seed and node, how many senders marked in ``X`` (S, n; small whole numbers) reach it
        with their range, as float64. A sparse product in float32, whose sums of whole numbers
        below 2**24 are exact (and which a busy machine's threaded BLAS cannot slow)."""
        return (self.cov32 @ X.T.astype(np.float32)).T.astype(float)


def _keys(E: np.ndarray, strict: bool) -> np.ndarray:
    """Integer election keys per seed that order the candidates exactly as the single run does.

    Strict ties: the dense rank of the energy (equal energies, equal keys). Ties by id: the rank
    of (higher energy, lower index), all keys distinct. Higher key, stronger candidate."""
    S, n = E.shape
    if strict:  # the order among equal energies does not matter: they get equal keys
        order = np.argsort(E, axis=1)
        Es = np.take_along_axis(E, order, axis=1)
        dense = np.concatenate(
            [
                np.zeros((S, 1), dtype=np.int16),
                np.cumsum(Es[:, 1:] != Es[:, :-1], axis=1, dtype=np.int16),
            ],
            axis=1,
        )
        key = np.empty((S, n), dtype=np.int16)
        np.put_along_axis(key, order, dense, axis=1)
        return key
    order = np.argsort(-E, axis=1)
    Es = np.take_along_axis(E, order, axis=1)
    tied = (Es[:, 1:] == Es[:, :-1]).any(axis=1)
    if tied.any():  # equal energies: the lower index first, as the single run's lexsort
        order[tied] = np.argsort(-E[tied], axis=1, kind="stable")
    key = np.empty((S, n), dtype=np.int16)
    np.put_along_axis(key, order, np.arange(n - 1, -1, -1, dtype=np.int16)[None, :], axis=1)
    return key


def _elect(B: BatchNetwork, cand: np.ndarray, E: np.ndarray):
    """The election of :func:`mobopt.solvers.cluster_protocol._elect`, every seed at once.

    ``cand`` and ``E`` are (S, n); returns (heads, quitters, blocked) as (S, n) masks.

    Each sweep is the single run's: every undecided candidate whose key beats the keys of all
    undecided candidates it hears wins, and every undecided candidate that hears a winner quits
    (found from the winners' cover lists). While many nodes are undecided, the maximum over the
    senders a node hears is taken over a padded table of those senders, a few columns at a
    time, for all seeds at once in a nodes-by-seeds layout. Once few are left, the sweeps run on the
    pairs of undecided nodes, flattened over the seeds, as in the single run."""
    S, n = cand.shape
    net = B.net
    keyT = np.ascontiguousarray(_keys(E, B.strict).T)
    und = cand.T.copy()  # (n, S); flat index node * S + seed
    ch = np.zeros((n, S), bool)
    quit_ = np.zeros((n, S), bool)
    uf, chf, quf, key = und.ravel(), ch.ravel(), quit_.ravel(), keyT.ravel()

    def drop_quitters(win):
        wn, ws = np.divmod(np.flatnonzero(win), S)
        q, owner = _segments(net.cov_ptr, wn)
        lf = net.cov_a[q] * S + ws[owner]
        lf = lf[uf[lf]]
        quf[lf] = True
        uf[lf] = False

    Ke = np.full((n + 1, S), -1, dtype=np.int16)
    best = np.empty((n, S), dtype=np.int16)
    left = int(uf.sum())
    while left and left > _FLAT_SHARE * uf.size:
        np.copyto(Ke[:n], np.where(und, keyT, np.int16(-1)))
        bs = np.full(
            (n, S), -1, dtype=np.int16
        )  # listeners by degree: columns t.., the suffix with > t senders
        for t in range(
            0, B.nbr_cols.shape[0], _COLUMNS
        ):  # a few columns at a time: gathers that stay in cache
            a = B.nbr_from[t]
            np.maximum(
                bs[a:], Ke.take(B.nbr_cols[t : t + _COLUMNS, a:], axis=0).max(axis=0), out=bs[a:]
            )
        best[B.by_degree] = bs
        win = und & (keyT > best)
        if not win.any():
            return ch.T, quit_.T, und.T
        ch |= win
        und &= ~win
        drop_quitters(win)
        left = int(uf.sum())
    if left:
        un, us = np.divmod(np.flatnonzero(uf), S)
        q, owner = _segments(B.lptr, un)
        gb = B.lcb[q] * S + us[owner]
        m = uf[gb]
        ga = (un * S + us)[owner[m]]
        gb = gb[m]
        first = True
        while uf.any():
            if not first:
                m = uf[ga] & uf[gb]
                ga, gb = ga[m], gb[m]
            first = False
            bestf = np.full(n * S, -1, dtype=np.int16)
            np.maximum.at(bestf, ga, key[gb])
            win = uf & (key > bestf)
            if not win.any():
                break
            chf |= win
            uf &= ~win
            heard = uf[ga] & win[gb]
            quf[ga[heard]] = True
            uf[ga[heard]] = False
    return ch.T, quit_.T, und.T


def _head_pairs(B: BatchNetwork, ch: np.ndarray, hs: np.ndarray, hh: np.ndarray):
    """Every ordered pair of heads of one seed within gamma R0: (seed, head, other head, position
    in the gamma R0 list). Taken from all head pairs of a seed when heads are few, from a mask
    over the gamma R0 list (pairs x seeds) when they are many: the same set, in another order
    (which nothing downstream depends on)."""
    S, n = ch.shape
    m = np.bincount(hs, minlength=S)
    if _ALL_PAIRS_COST * int((m * m).sum()) <= S * B.near_link.size:
        cnt = m[hs]
        rep = np.repeat(np.arange(hs.size), cnt)
        start = (np.cumsum(m) - m)[hs] - (np.cumsum(cnt) - cnt)
        pa = hh[rep]
        pb = hh[start[rep] + np.arange(rep.size)]
        q = B.near_pos[pa * n + pb]
        keep = np.flatnonzero(q >= 0)
        return hs[rep[keep]], pa[keep], pb[keep], q[keep].astype(np.int64)
    chT = np.ascontiguousarray(ch.T)
    q, ps = np.divmod(np.flatnonzero(chT[B.near_a] & chT[B.net.near_b]), S)
    return ps, B.near_a[q], B.net.near_b[q], q


def _relay(
    hs: np.ndarray, hh: np.ndarray, nxt: np.ndarray, S: int, n: int, max_steps: int | None = None
):
    """:func:`mobopt.solvers.cluster_protocol.relay_counts` for the heads ``(hs, hh)`` of all seeds;
    ``nxt`` is (S, n). Returns (sent, got) as (S, n) and the lost packets per seed.

    ``max_steps``: the head graph is known to be acyclic with paths of at most this many hops
    (corrected: strictly lower hop at every step), so no visited set is kept; a packet still in
    flight after ``max_steps`` hops would be on a loop and is counted lost, for the checks."""
    nx = nxt.ravel()
    gnext = np.where(nx >= 0, (np.arange(S * n) // n) * n + nx, nx)
    sent = np.zeros(S * n)
    got = np.zeros(S * n)
    lost = np.zeros(S, dtype=np.int64)
    m = hs.size
    if m == 0:
        return sent.reshape(S, n), got.reshape(S, n), lost
    pos = hs * n + hh
    if max_steps is not None:
        steps = 0
        while pos.size:
            if steps > max_steps:
                lost += np.bincount(pos // n, minlength=S)
                break
            sent += np.bincount(pos, minlength=S * n)
            w = gnext[pos]
            pos = w[w != MS]
            got += np.bincount(pos, minlength=S * n)
            steps += 1
        return sent.reshape(S, n), got.reshape(S, n), lost
    src = np.arange(m)
    visited = np.zeros((m, n), bool)
    visited[src, hh] = True
    while pos.size:
        sent += np.bincount(pos, minlength=S * n)
        w = gnext[pos]
        keep = w != MS
        src, w = src[keep], w[keep]
        got += np.bincount(w, minlength=S * n)
        wl = w % n
        loop = visited[src, wl]
        visited[src, wl] = True
        if loop.any():
            lost += np.bincount(hs[src[loop]], minlength=S)
        pos, src = w[~loop], src[~loop]
    return sent.reshape(S, n), got.reshape(S, n), lost


def _cycles(
    B: BatchNetwork, inst: ClusterProtocolInstance, variant: str, alive, E, mu, checks: bool, c: int
):
    """One clustering for every seed (rows of ``alive``, ``E``, ``mu``), as the single run's ``_cycle``.

    Returns ``(ok, ctrl, e, heads, messages, lost, ch)``: ``ok`` is False for the seeds where no
    head could be elected (their other rows are meaningless). Pairs of (seed, node) are handled
    as flat indices ``seed * n + node`` into the raveled (S, n) arrays."""
    net = B.net
    p, r = inst.protocol, inst.radio
    S, n = alive.shape
    ok = np.ones(S, bool)
    cand = alive & (mu * E > p.beta)
    none = ~cand.any(axis=1)
    if none.any():
        if variant == "thesis":
            ok &= ~none
        else:
            cand[none] = alive[none]  # nobody passes mu e > beta: every alive node competes
    cand &= ok[:, None]
    ch, quit_, blocked = _elect(B, cand, E)
    ok &= ch.any(axis=1)
    cm = alive & ~ch & ok[:, None]
    chf, cmf = ch.ravel(), cm.ravel()
    hf = np.flatnonzero(chf)  # heads, by seed then index (the single run's order)
    hs, hh = np.divmod(hf, n)
    head = np.full(S * n, -1, dtype=np.int64)
    head[hf] = hh
    # --- members join the nearest head whose offer reaches them (ties: the lower index)
    q, owner = _segments(net.cov_ptr, hh)
    lf = hs[owner] * n + net.cov_a[q]
    heard_ch = np.bincount(lf, minlength=S * n).astype(float)  # heads whose offer reaches each node
    keep = cmf[lf]
    lf, q = lf[keep], q[keep]
    big = B.cov_rank.size
    best = np.full(S * n, big, dtype=np.int64)
    np.minimum.at(best, lf, B.cov_rank[q])
    got_one = np.flatnonzero(best < big)
    head[got_one] = B.sender_by_rank[best[got_one]]
    lone = np.flatnonzero(cmf & (head < 0))
    for a in range(0, lone.size, 4096):  # nobody's offer reached them: the nearest head
        s_, i_ = np.divmod(lone[a : a + 4096], n)
        dd = np.where(ch[s_], B.D[i_], np.inf)
        head[lone[a : a + 4096]] = np.argmin(dd, axis=1)
    mf = np.flatnonzero(cmf)  # members, by seed then index
    ms = mf // n
    mi = mf - ms * n
    mh = head[mf]
    mhf = ms * n + mh
    members = np.bincount(mhf, minlength=S * n).astype(float)
    # --- next hops over the head pairs within gamma R0
    nxt = np.full(S * n, -2, dtype=np.int64)
    nxt[hf] = MS
    ps, pa, pb, q = _head_pairs(B, ch, hs, hh)
    Ef = E.ravel()
    if variant == "corrected":
        eta = Ef / (members + 1.0)
    else:
        with np.errstate(divide="ignore"):
            eta = np.where(members > 0, Ef / np.maximum(members, 1.0), np.inf)
    sel = B.near_link[q]
    base = ps[sel] * n
    g = base + pa[sel]
    sq = q[sel]
    ev = eta[base + pb[sel]]
    top = np.full(S * n, -np.inf)
    np.maximum.at(top, g, ev)
    tie = ev == top[g]
    none_q = B.near_link.size
    nearest = np.full(S * n, none_q, dtype=np.int64)
    np.minimum.at(nearest, g[tie], sq[tie])
    chose = nearest < none_q
    nxt[chose] = net.near_b[nearest[chose]]
    hops = inst.hops
    rd = inst.route_distance
    if variant == "corrected":
        ff = np.flatnonzero(chf & np.tile(hops > 1, S) & ~chose)
        if ff.size:
            fs, fi = np.divmod(ff, n)
            lower = ch[fs] & (hops[None, :] < hops[fi][:, None])
            dd = np.where(lower, B.D[fi], np.inf)
            j = np.argmin(dd, axis=1)
            go = dd[np.arange(fs.size), j] < rd[fi]
            nxt[ff[go]] = j[go]
    hn = nxt[hf]
    to_ms = hn == MS
    hn0 = np.maximum(hn, 0)
    # --- clustering messages (the single run's order of operations)
    rx = float(r.receive(p.control_bits))
    fc, fh, fq = cand.astype(float), chf.astype(float).reshape(S, n), quit_.astype(float)
    ctrl = np.zeros((S, n))
    ctrl += net.tx_range * (fc + 2.0 * fh + fq)
    ctrl += rx * np.where(cand, B.heard(fc + fq) + heard_ch.reshape(S, n), 0.0)
    ctrl = ctrl.ravel()
    ctrl[mf] += rx * heard_ch[mf]
    mpair = mi * n + mh  # (member, head) into the n x n tables
    txm = B.TXc.ravel()[mpair]
    ctrl[mf] += txm + rx
    np.add.at(ctrl, mhf, rx + txm)
    ctrl[hf] += net.tx_gamma
    np.add.at(ctrl, ps * n + pa, rx)
    conf = ~to_ms
    cs, ci, cn = hs[conf], hh[conf], hn[conf]
    ctrl[hf[conf]] += B.TXc[ci, cn]
    np.add.at(ctrl, cs * n + cn, rx)
    nc, nh = cand.sum(axis=1), ch.sum(axis=1)
    messages = (
        nc + 2 * nh + quit_.sum(axis=1) + 2 * cm.sum(axis=1) + nh + np.bincount(cs, minlength=S)
    )
    # --- one data round
    sent, got, lost = _relay(
        hs, hh, nxt.reshape(S, n), S, n, inst.h_max if variant == "corrected" else None
    )
    rxd = float(r.receive(p.data_bits))
    e = np.zeros(S * n)
    e[alive.ravel()] = float(r.sense(p.data_bits))
    e[mf] += B.TXd.ravel()[mpair]
    mc = members[hf]
    txn = np.where(to_ms, B.txd_rd[hh], B.TXd[hh, hn0])
    e[hf] += (
        mc * rxd
        + r.aggregate(p.data_bits, mc + 1.0)
        + sent.ravel()[hf] * txn
        + got.ravel()[hf] * rxd
    )
    if checks:
        _check(inst, variant, alive, ch, head.reshape(S, n), hs, hh, hn, lost, ok, c)
    return ok, ctrl.reshape(S, n), e.reshape(S, n), nh, messages, lost, ch


def _check(inst, variant, alive, ch, head, hs, hh, hn, lost, ok, c):
    """:func:`mobopt.solvers.cluster_protocol.check_clustering` for every seed at once."""
    S, n = alive.shape
    bad = {}
    al = alive & ok[:, None]
    rows = np.arange(S)[:, None]
    hd = np.where(al, head, 0)
    one = np.where(al, (head >= 0) & ch[rows, hd], True).all(axis=1)
    for s in np.flatnonzero(~one):
        bad.setdefault(s, []).append("an alive node is not in exactly one cluster")
    if variant == "corrected":
        fwd = hn >= 0
        worse = inst.hops[hn[fwd]] >= inst.hops[hh[fwd]]
        for s in np.unique(hs[fwd][worse]):
            bad.setdefault(s, []).append("a head forwards to a head of no lower hop")
    if variant != "thesis":
        for s in np.flatnonzero((lost > 0) & ok):
            bad.setdefault(s, []).append("a packet does not reach the MS")
    if bad:
        s = min(bad)
        raise AssertionError(f"{variant} cycle {c} (batch row {s}): " + "; ".join(bad[s]))


def simulate_batch(
    inst: ClusterProtocolInstance,
    variant: str,
    seeds: Sequence[int],
    *,
    until: str = "fnd",
    checks: bool = True,
    energy_by_role: bool = True,
    net: Network | None = None,
    batch: BatchNetwork | None = None,
) -> list[Run]:
    """Simulate ``variant`` on ``inst`` for every seed of ``seeds`` at once; one :class:`Run` per seed,
    equal to ``simulate_run(inst, variant, seed=s, until=until, record=False)``.

    ``checks``: run the structural checks after every clustering (default). ``energy_by_role``:
    fill ``Run.spent`` (exact, per seed; costs a loop over the seeds per cycle). ``wall_time``
    of every run is the batch's wall time divided by the number of seeds.
    """
    t0 = time.perf_counter()
    if until not in UNTIL:
        raise ValueError(f"until must be one of {', '.join(UNTIL)}; got {until!r}")
    B = batch or BatchNetwork.build(inst, variant, net)
    net = B.net
    p = inst.protocol
    n = inst.n
    seeds = [int(s) for s in seeds]
    S = len(seeds)
    tol = ENERGY_RTOL * p.initial_energy
    k = p.rounds_per_cycle
    reach = int(inst.reachable.sum())
    E0 = p.initial_energy - inst.initial_energy_spent
    runs = [Run(variant=variant, cover_rule=net.rule) for _ in range(S)]
    spent0 = float(inst.initial_energy_spent.sum())
    for run in runs:
        run.spent = {"initial": spent0, "control": 0.0, "head": 0.0, "member": 0.0}
    log: list = []  # per cycle: (runs, heads, messages, lost packets) of the rows that clustered
    curve: list = []  # per cycle: (runs, alive count, rounds at that count): the alive curve
    # state of the active seeds (rows), and which run each row is
    row_run = np.arange(S)
    rngs = [np.random.default_rng(s) for s in seeds]
    E = np.tile(E0, (S, 1))
    alive = np.tile(inst.reachable & (E0 >= -tol), (S, 1))
    death = np.zeros((S, n), dtype=np.int64)
    rnd = np.zeros(S, dtype=np.int64)
    MU = np.empty((S, 0, n))
    c = 0

    last_round = np.zeros(S, dtype=np.int64)

    def finish(rows):
        for j in rows:
            i = int(row_run[j])
            runs[i].energy = E[j].copy()
            runs[i].death_round = death[j].copy()
            last_round[i] = rnd[j]

    while row_run.size:
        live_rows = alive.any(axis=1) & (rnd < p.max_rounds)
        if not live_rows.all():
            finish(np.flatnonzero(~live_rows))
            keep = live_rows
            row_run, E, alive, death, rnd, MU = (
                row_run[keep],
                E[keep],
                alive[keep],
                death[keep],
                rnd[keep],
                MU[keep],
            )
            if not row_run.size:
                break
        if c % _RNG_CHUNK == 0:
            MU = np.stack([rngs[int(i)].random((_RNG_CHUNK, n)) for i in row_run])
        mu = MU[:, c % _RNG_CHUNK, :]
        ok, ctrl, e, heads, messages, lost, ch = _cycles(B, inst, variant, alive, E, mu, checks, c)
        stop = ~ok
        for j in np.flatnonzero(stop):
            runs[
                int(row_run[j])
            ].stopped = f"no cluster head could be elected at round {int(rnd[j]) + 1}"
        log.append((row_run[ok], heads[ok], messages[ok], lost[ok]))
        E = np.where(ok[:, None], E - ctrl, E)
        if energy_by_role:
            csum = ctrl.sum(axis=1)
            for j in np.flatnonzero(ok):
                runs[int(row_run[j])].spent["control"] += float(csum[j])
        c += 1
        died = alive & (E < -tol) & ok[:, None]
        dead_rows = died.any(axis=1)
        if dead_rows.any():
            death[died] = (rnd[:, None] + 1 + np.zeros((1, n), dtype=np.int64))[died]
            if energy_by_role:
                for j in np.flatnonzero(dead_rows):
                    runs[int(row_run[j])].spent["control"] += float(E[j][died[j]].sum())
            E[died] = 0.0
            alive = alive & ~died
            if until == "fnd":
                stop |= dead_rows
        go = ok & ~dead_rows  # rows that run data rounds this cycle
        dying_rows = np.zeros(row_run.size, bool)
        if go.any():
            with np.errstate(divide="ignore", invalid="ignore"):
                aff = np.floor((E + tol) / e)
            big = np.iinfo(np.int64).max
            aff = np.where(alive, aff, 0.0)
            afford = np.where(alive, aff.astype(np.int64), big)
            amin = afford.min(axis=1)
            cap = p.max_rounds - rnd
            limit = np.minimum(k, cap)
            full = np.where(go, np.minimum(limit, amin), 0)
            upd = alive & go[:, None]
            E = np.where(upd, E - full[:, None] * e, E)
            if energy_by_role:
                hm = ch & alive
                mm = alive & ~ch
                for j in np.flatnonzero(go):
                    sp = runs[int(row_run[j])].spent
                    sp["head"] += int(full[j]) * float(e[j][hm[j]].sum())
                    sp["member"] += int(full[j]) * float(e[j][mm[j]].sum())
            some = go & (full > 0)
            curve.append((row_run[some], alive.sum(axis=1)[some], full[some]))
            rnd = rnd + full
            dying_rows = go & (full < limit)
            if dying_rows.any():
                dying = (afford == full[:, None]) & alive & dying_rows[:, None]
                survivors = alive & ~dying
                if energy_by_role:
                    for j in np.flatnonzero(dying_rows):
                        sp = runs[int(row_run[j])].spent
                        cj, ej, Ej, sj, dj = ch[j], e[j], E[j], survivors[j], dying[j]
                        sp["head"] += float(ej[cj & sj].sum() + Ej[cj & dj].sum())
                        sp["member"] += float(ej[~cj & sj].sum() + Ej[~cj & dj].sum())
                E = np.where(survivors & dying_rows[:, None], E - e, E)
                E[dying] = 0.0
                rnd = rnd + dying_rows
                death[dying] = (rnd[:, None] + np.zeros((1, n), dtype=np.int64))[dying]
                alive = np.where(dying_rows[:, None], survivors, alive)
                curve.append(
                    (
                        row_run[dying_rows],
                        alive.sum(axis=1)[dying_rows],
                        np.ones(int(dying_rows.sum()), dtype=np.int64),
                    )
                )
                if until == "fnd":
                    stop |= dying_rows
        if until == "hnd":
            stop |= go & (alive.sum(axis=1) < reach / 2.0)
        if stop.any():
            finish(np.flatnonzero(stop))
            keep = ~stop
            row_run, E, alive, death, rnd, MU = (
                row_run[keep],
                E[keep],
                alive[keep],
                death[keep],
                rnd[keep],
                MU[keep],
            )
    wall = (time.perf_counter() - t0) / max(S, 1)
    cols = [np.concatenate(x) if log else np.zeros(0, dtype=np.int64) for x in zip(*log)] or [
        np.zeros(0, int)
    ] * 4
    o = np.argsort(cols[0], kind="stable")  # by run, each run's cycles in order
    per = np.split(o, np.searchsorted(cols[0][o], np.arange(1, S)))
    ccols = [np.concatenate(x) for x in zip(*curve)] if curve else [np.zeros(0, dtype=np.int64)] * 3
    oc = np.argsort(ccols[0], kind="stable")
    cper = np.split(oc, np.searchsorted(ccols[0][oc], np.arange(1, S)))
    for i, run in enumerate(runs):
        run.clusters = cols[1][per[i]].tolist()
        run.messages = cols[2][per[i]].tolist()
        run.loops = int(cols[3][per[i]].sum())
        run.alive = np.repeat(ccols[1][cper[i]], ccols[2][cper[i]]).tolist()
        arr = np.asarray(run.alive, dtype=np.int64)
        below = np.flatnonzero(arr < reach)
        run.fnd = int(below[0]) if below.size else len(arr)
        half = np.flatnonzero(arr < reach / 2.0)
        run.hnd = int(half[0]) if half.size else len(arr)
        if (
            not below.size and not run.stopped and last_round[i] >= p.max_rounds
        ):  # the single run's wording
            run.stopped = f"max_rounds {p.max_rounds} reached with every node alive"
        if not energy_by_role:
            run.spent = {}
        run.wall_time = wall
    return runs


def simulate_runs(
    inst: ClusterProtocolInstance,
    variant: str,
    seeds: Sequence[int],
    *,
    until: str = "fnd",
    checks: bool = True,
    energy_by_role: bool = True,
    net: Network | None = None,
) -> list[Run]:
    """One run per seed, batched when the variant and size allow it (:func:`simulate_batch`),
    otherwise one :func:`~mobopt.solvers.cluster_protocol.simulate_run` per seed."""
    if variant in BATCH_VARIANTS and inst.n <= MAX_NODES and len(seeds) > 1:
        return simulate_batch(
            inst, variant, seeds, until=until, checks=checks, energy_by_role=energy_by_role, net=net
        )
    net = net or Network.build(inst, variant)
    return [
        simulate_run(inst, variant, seed=s, until=until, record=False, checks=checks, net=net)
        for s in seeds
    ]
