r"""Or-3opt with neighbour lists and don't-look bits, iterated by local double-bridge kicks.

The move is the one 3-opt reconnection that keeps every arc's direction: cut the tour into three
segments :math:`S_1 S_2 S_3` and reorder them :math:`S_2 S_1 S_3` (Or-opt is the case where one
segment has at most three cities). With the removed arcs :math:`(a,a')`, :math:`(b,b')`,
:math:`(c,c')` (tails in tour order) the new arcs are :math:`(a,b')`, :math:`(b,c')`, :math:`(c,a')`, so
a move is evaluated in O(1) from six matrix entries.

The search is sequential with the positive-gain rule: from a city ``a`` take ``b'`` among the
``k`` cheapest out-neighbours of ``a`` while :math:`g_1 = c(a,a') - c(a,b') > 0`, then ``c'`` among
the cheapest out-neighbours of :math:`b=\mathrm{pred}(b')` while
:math:`g_2 = g_1 + c(b,b') - c(b,c') > 0`, and close with :math:`c = \mathrm{pred}(c')`. Every improving
move whose two first new arcs are in the neighbour lists is found from one of its three tails
(the move is cyclic in its three arcs, and some rotation of an improving move has positive
partial sums). Cities whose arcs did not change since they were last searched are skipped
("don't-look bits": a queue holds the others). The tour is a Python list with a position index;
a move rewrites the one array range of the two swapped segments that does not wrap.

The iterated search kicks the local optimum by a random double bridge
:math:`ABCDE \to ADCBE` on short segments near a random position (four arcs change, so no single
Or-3opt move undoes it), re-optimises from the eight cities at the changed arcs, and keeps the
result when it is not longer, so that ties move the search across plateaus (the rbg files have
thousands of zero-cost arcs) instead of stalling it. All randomness comes from ``seed``; with a
kick budget and no deadline the result is the same for the same seed.

References
----------
.. [1] Or, I. 1976. "Traveling Salesman-Type Combinatorial Problems and Their Relation to the
   Logistics of Regional Blood Banking." PhD thesis, Northwestern University.
.. [2] Johnson, D. S., and L. A. McGeoch. 2002. "Experimental Analysis of Heuristics for the
   ATSP." In The Traveling Salesman Problem and Its Variations, 445-487. doi:10.1007/0-306-48213-4_10
.. [3] Lourenço, H. R., O. C. Martin, and T. Stützle. 2003. "Iterated Local Search." In Handbook of
   Metaheuristics, 320-353. doi:10.1007/0-306-48056-5_11
"""

from __future__ import annotations

import random
import time
from collections import deque
from collections.abc import Iterable, Sequence
from itertools import accumulate
from typing import Any

import numpy as np

__all__ = ["Or3opt", "neighbour_lists", "or_opt_tour", "or_opt_ils"]


#: reversal (2-opt) moves are searched when the matrix is this close to symmetric
#: (``||C - C^T||_1 / ||C + C^T||_1``, :attr:`AtspInstance.asymmetry`): reversing a segment then
#: changes its inner cost little. TSPLIB: br17 0.009, ry48p 0.028, kro124p 0.035; the others >= 0.11.
REVERSAL_BELOW = 0.06


def asymmetry(cost: np.ndarray) -> float:
    """``||C - C^T||_1 / ||C + C^T||_1`` with the diagonal ignored (0 for a symmetric matrix)."""
    c = np.array(cost, dtype=float)
    np.fill_diagonal(c, 0.0)
    den = float(np.abs(c + c.T).sum())
    return float(np.abs(c - c.T).sum()) / den if den > 0 else 0.0


def neighbour_lists(cost: np.ndarray, k: int) -> list[list[int]]:
    """For every city the ``k`` cheapest other cities as heads (ties by index), cheapest first."""
    c = np.array(cost, dtype=float)
    n = c.shape[0]
    k = int(min(max(k, 1), n - 1))
    np.fill_diagonal(c, np.inf)
    part = np.argpartition(c, k - 1, axis=1)[:, :k] if k < n - 1 else np.tile(np.arange(n), (n, 1))
    out = []
    for i in range(n):
        cand = [int(j) for j in part[i] if j != i]
        cand.sort(key=lambda j: (c[i, j], j))
        out.append(cand[:k])
    return out


class Or3opt:
    """Or-3opt local search state: the tour ``t`` (list), ``pos`` (city -> index) and its ``length``."""

    def __init__(
        self,
        cost: np.ndarray,
        tour: Sequence[int],
        *,
        k: int = 10,
        neighbours: list[list[int]] | None = None,
        reversal: bool = False,
    ):
        c = np.asarray(cost, dtype=float)
        self.n = len(tour)
        if self.n < 4:
            raise ValueError("Or-3opt needs at least 4 cities")
        self.C = c.tolist()
        self.N = neighbours if neighbours is not None else neighbour_lists(c, k)
        scale = float(np.abs(c).max()) if c.size else 1.0
        self.tol = 1e-9 * max(scale, 1.0)
        self.moves = 0
        self.reversal = bool(reversal)
        self.F: list[float] = []
        self.B: list[float] = []
        self.set_tour(tour)

    def set_tour(self, tour: Sequence[int]) -> None:
        self.t = [int(v) for v in tour]
        self.pos = [0] * self.n
        for i, v in enumerate(self.t):
            self.pos[v] = i
        C, t = self.C, self.t
        self.length = sum(C[t[i - 1]][t[i]] for i in range(self.n))
        self.prefix()

    def prefix(self) -> None:
        """Prefix sums of the arc costs along the array, forwards (F) and backwards (B): the cost
        change of reversing a segment in O(1). Kept only when reversal moves are on."""
        if not self.reversal:
            return
        C, t = self.C, self.t
        self.F = list(accumulate((C[u][v] for u, v in zip(t, t[1:])), initial=0.0))
        self.B = list(accumulate((C[v][u] for u, v in zip(t, t[1:])), initial=0.0))

    def _inside(self, p: int, q: int) -> float:
        """(backward - forward) cost of the arcs inside the cyclic segment from index p to index q."""
        F, B = self.F, self.B
        if p <= q:
            return (B[q] - B[p]) - (F[q] - F[p])
        t, C, m = self.t, self.C, self.n - 1
        return (B[m] - B[p] + C[t[0]][t[m]] + B[q]) - (F[m] - F[p] + C[t[m]][t[0]] + F[q])

    def best_reversal(self, a: int, best: float) -> tuple[float, tuple[int, int] | None]:
        """The best 2-opt move removing the arc leaving ``a``: new arcs (a, d), (a', d'), segment
        a'..d reversed; (gain, (a, d)) with gain > ``best``, or (best, None)."""
        t, pos, C, N, n = self.t, self.pos, self.C, self.N, self.n
        pa = pos[a]
        p = pa + 1 - n
        p = p + n if p < 0 else p
        a1 = t[p]
        Ca = C[a]
        d1a = Ca[a1]
        Ca1 = C[a1]
        mv = None
        for d in N[a]:
            g1 = d1a - Ca[d]
            if g1 <= 0:
                break
            if d == a1:
                continue
            q = pos[d]
            d1 = t[q + 1 - n]
            g = g1 + C[d][d1] - Ca1[d1] - self._inside(p, q)
            if g > best:
                best, mv = g, (a, d)
        return best, mv

    def apply_reversal(self, a: int, d: int, gain: float) -> tuple[int, ...]:
        t, pos, n = self.t, self.pos, self.n
        p = pos[a] + 1 - n
        p = p + n if p < 0 else p
        q = pos[d]
        a1, d1 = t[p], t[q + 1 - n]
        if p <= q:
            t[p : q + 1] = t[p : q + 1][::-1]
            idx = range(p, q + 1)
        else:
            idx = list(range(p, n)) + list(range(0, q + 1))
            vals = [t[i] for i in idx][::-1]
            for i, v in zip(idx, vals):
                t[i] = v
        for i in idx:
            pos[t[i]] = i
        self.length -= gain
        self.moves += 1
        self.prefix()
        return a, a1, d, d1

    def best_move(self, a: int) -> tuple[float, tuple[int, int, int] | None]:
        """The best move (gain, (a, b, c)) whose first removed arc leaves ``a``; gain > tol or None."""
        t, pos, C, N, n = self.t, self.pos, self.C, self.N, self.n
        pa = pos[a]
        a1 = t[pa + 1 - n]
        Ca = C[a]
        d1 = Ca[a1]
        best, mv = self.tol, None
        for b1 in N[a]:
            g1 = d1 - Ca[b1]
            if g1 <= 0:
                break
            pb1 = pos[b1]
            i1 = pb1 - pa
            if i1 < 0:
                i1 += n
            if i1 == 1:
                continue
            b = t[pb1 - 1]
            Cb = C[b]
            g1b = g1 + Cb[b1]
            for c1 in N[b]:
                g2 = g1b - Cb[c1]
                if g2 <= 0:
                    break
                pc1 = pos[c1]
                j1 = pc1 - pa
                if j1 <= 0:
                    j1 += n
                if j1 <= i1:
                    continue
                c = t[pc1 - 1]
                Cc = C[c]
                g = g2 + Cc[c1] - Cc[a1]
                if g > best:
                    best, mv = g, (a, b, c)
        if self.reversal:
            best, rv = self.best_reversal(a, best)
            if rv is not None:
                return best, rv
        return (best, mv) if mv is not None else (0.0, None)

    def apply(self, a: int, b: int, c: int, gain: float | None = None) -> tuple[int, ...]:
        """Reorder S1 = a'..b, S2 = b'..c, S3 = c'..a into S2 S1 S3; returns the six end cities."""
        t, pos, n = self.t, self.pos, self.n
        P1, P2, P3 = pos[a] + 1 - n, pos[b] + 1 - n, pos[c] + 1 - n
        P1, P2, P3 = P1 + n if P1 < 0 else P1, P2 + n if P2 < 0 else P2, P3 + n if P3 < 0 else P3
        a1, b1, c1 = t[P1], t[P2], t[P3]
        if gain is None:
            C = self.C
            gain = C[a][a1] + C[b][b1] + C[c][c1] - C[a][b1] - C[b][c1] - C[c][a1]
        # S1 = [P1, P2), S2 = [P2, P3), S3 = [P3, P1) cyclically: swap the two that do not wrap
        if P1 < P2 < P3:
            lo, hi = P1, P3
            t[P1:P3] = t[P2:P3] + t[P1:P2]
        elif P2 < P3 < P1:
            lo, hi = P2, P1
            t[P2:P1] = t[P3:P1] + t[P2:P3]
        else:  # P3 < P1 < P2
            lo, hi = P3, P2
            t[P3:P2] = t[P1:P2] + t[P3:P1]
        for i in range(lo, hi):
            pos[t[i]] = i
        self.length -= gain
        self.moves += 1
        self.prefix()
        return a, b, c, a1, b1, c1

    def run_queue(self, queue: Iterable[int]) -> None:
        """Search from the cities in ``queue`` (and those at changed arcs) until none improves."""
        q = deque()
        inq = [False] * self.n
        for v in queue:
            if not inq[v]:
                inq[v] = True
                q.append(v)
        best_move, apply = self.best_move, self.apply
        while q:
            a = q.popleft()
            inq[a] = False
            g, mv = best_move(a)
            if mv is None:
                continue
            ends = apply(*mv, gain=g) if len(mv) == 3 else self.apply_reversal(*mv, gain=g)
            for x in ends:
                if not inq[x]:
                    inq[x] = True
                    q.append(x)

    def descend(self) -> None:
        """To a local optimum of the listed moves: queue every city until a pass moves nothing
        (don't-look bits alone can miss a move that a change elsewhere made possible)."""
        while True:
            before = self.moves
            self.run_queue(list(self.t))
            if self.moves == before:
                return

    def double_bridge(self, rng: random.Random, max_segment: int) -> tuple[int, ...]:
        """Random ABCDE -> ADCBE on three short consecutive segments; returns the cities at the new arcs."""
        t, n = self.t, self.n
        L = max(1, min(max_segment, (n - 1) // 3))
        l1, l2, l3 = rng.randint(1, L), rng.randint(1, L), rng.randint(1, L)
        s = rng.randrange(n)
        if (
            s + l1 + l2 + l3 >= n
        ):  # keep the three segments inside the array: rotate them to the front
            s = rng.randrange(n - (l1 + l2 + l3))
        p, q, r, e = (
            s + 1,
            s + 1 + l1,
            s + 1 + l1 + l2,
            s + 1 + l1 + l2 + l3,
        )  # B=[p,q) C=[q,r) D=[r,e)
        C = self.C
        prev, nxt = t[p - 1], t[e - n]
        old = C[prev][t[p]] + C[t[q - 1]][t[q]] + C[t[r - 1]][t[r]] + C[t[e - 1]][nxt]
        seg = t[r:e] + t[q:r] + t[p:q]
        t[p:e] = seg
        for i in range(p, e):
            self.pos[t[i]] = i
        new = (
            C[prev][t[p]]
            + C[t[p + l3 - 1]][t[p + l3]]
            + C[t[p + l3 + l2 - 1]][t[p + l3 + l2]]
            + C[t[e - 1]][nxt]
        )
        self.length += new - old
        self.prefix()
        ends = {
            prev,
            nxt,
            t[p],
            t[e - 1],
            t[p + l3 - 1],
            t[p + l3],
            t[p + l3 + l2 - 1],
            t[p + l3 + l2],
        }
        return tuple(ends)


def or_opt_tour(cost: np.ndarray, tour: Sequence[int], *, k: int = 10) -> tuple[list[int], int]:
    """One Or-3opt descent from ``tour``; (tour, moves)."""
    if len(tour) < 4:
        return list(tour), 0
    ls = Or3opt(cost, tour, k=k)
    ls.descend()
    return list(ls.t), ls.moves


def or_opt_ils(
    cost: np.ndarray,
    tour: Sequence[int],
    *,
    seed=0,
    kicks: int = 10_000,
    deadline: float | None = None,
    target: float | None = None,
    k: int = 10,
    max_segment: int = 10,
    stall: int | None = None,
    slack: float = 0.0,
    reversal: bool | None = None,
    patience: int | None = None,
    burst: int | None = None,
) -> tuple[list[int], dict[str, Any]]:
    """Iterated Or-3opt: double-bridge kick, re-optimise the changed arcs, keep when not longer.

    Stops after ``kicks`` kicks, after ``stall`` kicks without a new best (default: no such stop),
    at ``deadline`` (a :func:`time.perf_counter` value, checked every 64 kicks) or when the best
    length reaches ``target``. Returns the best tour and counters.
    """
    n = len(tour)
    if n < 8:
        from .common import _brute_force  # tiny: enumerate

        t = _brute_force(np.asarray(cost, dtype=float)) if n >= 2 else list(tour)
        return t, {"kicks": 0, "moves": 0, "stopped": "enumerated"}
    rng = random.Random(
        0
        if seed is None
        else int(seed)
        if not isinstance(seed, np.random.Generator)
        else int(seed.integers(2**31))
    )
    if reversal is None:
        reversal = asymmetry(cost) < REVERSAL_BELOW
    ls = Or3opt(cost, tour, k=k, reversal=reversal)
    ls.descend()
    tol = ls.tol
    cur_t, cur_pos, cur_len = list(ls.t), list(ls.pos), ls.length
    best_t, best_len = list(ls.t), ls.length
    accept_below = best_len * (1.0 + slack) + tol
    patience = n if patience is None else int(patience)
    done = since_best = since_cur = escapes = 0
    stopped = "kicks"
    while done < kicks:
        if target is not None and best_len <= target + tol:
            stopped = "target"
            break
        if deadline is not None and done % 64 == 0 and time.perf_counter() > deadline:
            stopped = "time"
            break
        if stall is not None and since_best >= stall:
            stopped = "stall"
            break
        if since_cur >= patience:
            # the kicks keep falling back into the same local optimum: leave it for good with a
            # burst of kicks from the current tour, accepted whatever its length
            ends = set()
            for _ in range(rng.randint(3, max(3, n // 8)) if burst is None else int(burst)):
                ends.update(ls.double_bridge(rng, max_segment))
            ls.run_queue(sorted(ends))
            cur_t[:], cur_pos[:], cur_len = ls.t, ls.pos, ls.length
            since_cur = 0
            escapes += 1
        ends = ls.double_bridge(rng, max_segment)
        ls.run_queue(ends)
        done += 1
        since_best += 1
        since_cur += 1
        if ls.length < cur_len - tol:
            since_cur = 0
        if ls.length <= cur_len + tol or ls.length <= accept_below:
            cur_t[:], cur_pos[:], cur_len = ls.t, ls.pos, ls.length
            if cur_len < best_len - tol:
                best_t[:], best_len = ls.t, cur_len
                accept_below = best_len * (1.0 + slack) + tol
                since_best = 0
        else:
            ls.t[:], ls.pos[:], ls.length = cur_t, cur_pos, cur_len
            ls.prefix()
    return best_t, {"kicks": done, "moves": ls.moves, "escapes": escapes, "stopped": stopped}
