"""Direction-preserving local search on a directed tour: the segment-swap neighbourhood
(:class:`OrientedLocalSearch`), one descent, the iterated search, and the ``local-search`` method."""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop
from mobopt.instances.atsp import AtspInstance, tour_length

from .common import _brute_force, _result, _rng
from .heuristics import fgm_tour, nearest_neighbour_tour, patching_tour

__all__ = [
    "OrientedLocalSearch",
    "local_search_tour",
    "iterated_local_search_tour",
    "local_search_atsp",
]


class OrientedLocalSearch:
    r"""Segment-swap local search on a directed tour (3-opt without reversal; Or-opt is the case
    where one segment has at most 3 cities).

    For the tour :math:`t_0\dots t_{n-1}` and three positions :math:`p<q<r`, the move
    :math:`t_{..p}\,\underline{t_{p+1..q}}\,\underline{t_{q+1..r}}\,t_{r+1..}\to
    t_{..p}\,t_{q+1..r}\,t_{p+1..q}\,t_{r+1..}` swaps two consecutive segments, keeping every
    arc's direction. With :math:`Q_{ab}=c(t_a,t_{b+1})-c(t_a,t_{a+1})` its change in length is
    :math:`Q_{pq}+Q_{qr}+Q_{rp}`, a cyclic sum, so all moves that remove a given arc are one
    vectorised :math:`(n-1)^2` block of a doubled :math:`Q`. A work queue holds the tails of
    arcs changed since they were last checked ("don't-look bits"); :meth:`descend` empties it
    and then confirms a true local optimum by a full pass.
    """

    def __init__(self, cost: np.ndarray, tour: Sequence[int]):
        self.c = np.asarray(cost, dtype=float)
        self.n = n = len(tour)
        if n < 3:
            raise ValueError("local search needs at least 3 cities")
        self._upper = np.where(np.triu(np.ones((n - 1, n - 1), dtype=bool), 1), 0.0, np.inf)
        scale = float(np.abs(self.c).max()) if self.c.size else 1.0
        self.tol = 1e-9 * max(scale, 1.0)
        self.moves = 0
        self._qq = None
        self._saved_qq = None
        self.set_tour(tour)

    def set_tour(self, tour: Sequence[int]) -> None:
        """Load a tour and rebuild every derived array (O(n^2))."""
        t = np.array(tour, dtype=np.int64)
        n = self.n
        nxt = np.empty_like(t)
        nxt[:-1] = t[1:]
        nxt[-1] = t[0]
        self.t, self.nxt = t, nxt
        self.pos = np.empty(n, dtype=np.int64)
        self.pos[t] = np.arange(n)
        self.e = self.c[t, nxt]
        self.length = float(self.e.sum())
        # Q[a, b] = c(t_a, t_{b+1}) - c(t_a, t_{a+1}), tiled 2 x 2 so that every rotated block is a
        # view (row gather then column gather: far faster than one 2-D fancy index)
        q = np.take(np.take(self.c, t, axis=0), nxt, axis=1)
        q -= self.e[:, None]
        if self._qq is None:
            self._qq = np.empty((2 * n, 2 * n))
            self._saved_qq = np.empty((2 * n, 2 * n))
        qq = self._qq
        qq[:n, :n] = q
        qq[:n, n:] = q
        qq[n:, :n] = q
        qq[n:, n:] = q

    def _changed(self, t: np.ndarray, lo: int, hi: int) -> None:
        """``t`` differs from the current tour only at positions lo..hi (1 <= lo <= hi < n):
        update the arcs leaving positions lo-1..hi and the rows and columns of Q they touch."""
        n = self.n
        if hi - lo + 2 > n // 3:
            self.set_tour(t)
            return
        self.t = t
        a, b = lo - 1, hi + 1  # positions a..b-1 have a new successor or a new city
        self.pos[t[lo:b]] = np.arange(lo, b)
        self.nxt[a:b] = t[lo : b + 1] if b < n else np.concatenate([t[lo:n], t[:1]])
        e_new = self.c[t[a:b], self.nxt[a:b]]
        self.length += float(e_new.sum() - self.e[a:b].sum())
        self.e[a:b] = e_new
        rows = np.take(np.take(self.c, t[a:b], axis=0), self.nxt, axis=1)
        rows -= e_new[:, None]
        cols = np.take(self.c, self.nxt[a:b], axis=1)
        cols = np.take(cols, t, axis=0)
        cols -= self.e[:, None]
        qq = self._qq
        for r0 in (a, a + n):
            qq[r0 : r0 + (b - a), :n] = rows
            qq[r0 : r0 + (b - a), n:] = rows
        for c0 in (a, a + n):
            qq[:n, c0 : c0 + (b - a)] = cols
            qq[n:, c0 : c0 + (b - a)] = cols

    def save(self) -> None:
        """Remember the current state (restored by :meth:`restore`)."""
        self._saved = (self.t.copy(), self.nxt.copy(), self.pos.copy(), self.e.copy(), self.length)
        np.copyto(self._saved_qq, self._qq)

    def restore(self) -> None:
        t, nxt, pos, e, length = self._saved
        self.t, self.nxt, self.pos, self.e, self.length = (
            t.copy(),
            nxt.copy(),
            pos.copy(),
            e.copy(),
            length,
        )
        np.copyto(self._qq, self._saved_qq)

    def kick(self, rng: np.random.Generator, window: int) -> tuple[int, int, int, int]:
        """Random direction-preserving 4-change A B C D E -> A D C B E inside ``window`` positions.

        Unlike a segment swap (itself a local-search move, which the next descent would undo) it
        changes four arcs, so no single move reverts it. Returns the tails of the new arcs.
        """
        n = self.n
        w = int(min(n, max(window, 5)))
        s = int(rng.integers(0, n - w + 1))
        a, b, c, d = np.sort(rng.choice(w - 1, 4, replace=False) + 1 + s)
        t = self.t
        tails = (int(t[a - 1]), int(t[b - 1]), int(t[c - 1]), int(t[d - 1]))
        self._changed(np.concatenate([t[:a], t[c:d], t[b:c], t[a:b], t[d:]]), a, d - 1)
        return tails

    def best_move(self, i: int) -> tuple[float, tuple[int, int, int] | None]:
        """The best segment swap removing the arc that leaves position ``i``: (delta, (p, q, r))."""
        n = self.n
        qq = self._qq
        d = (
            qq[i, i + 1 : i + n][:, None]
            + qq[i + 1 : i + n, i + 1 : i + n]
            + qq[i + 1 : i + n, i][None, :]
        )
        d += self._upper
        a = int(d.argmin())
        v = float(d.flat[a])
        if not v < -self.tol:
            return 0.0, None
        ja, ka = divmod(a, n - 1)
        p, q, r = sorted((i, (i + 1 + ja) % n, (i + 1 + ka) % n))
        return v, (p, q, r)

    def apply(self, p: int, q: int, r: int) -> tuple[int, int, int]:
        """Swap segments ``t[p+1..q]`` and ``t[q+1..r]``; returns the tails of the three new arcs."""
        t = self.t
        tails = (int(t[p]), int(t[q]), int(t[r]))
        self._changed(
            np.concatenate([t[: p + 1], t[q + 1 : r + 1], t[p + 1 : q + 1], t[r + 1 :]]), p + 1, r
        )
        self.moves += 1
        return tails

    def best_local_move(self, i: int, w: int) -> tuple[float, tuple[int, int, int] | None]:
        """Like :meth:`best_move`, but only moves whose other two arcs lie within ``w`` positions
        before or after ``i`` (O(w^2) instead of O(n^2); for large n)."""
        n = self.n
        if 2 * w >= n - 1:
            return self.best_move(i)
        idx = np.concatenate([np.arange(i + 1, i + 1 + w), np.arange(i + n - w, i + n)])
        qq = self._qq
        d = np.take(np.take(qq, idx, axis=0), idx, axis=1)
        d += qq[i, idx][:, None]
        d += qq[idx, i][None, :]
        d += self._upper[: 2 * w, : 2 * w]
        a = int(d.argmin())
        v = float(d.flat[a])
        if not v < -self.tol:
            return 0.0, None
        ja, ka = divmod(a, 2 * w)
        p, q, r = sorted((i, int(idx[ja]) % n, int(idx[ka]) % n))
        return v, (p, q, r)

    def run_queue(self, queue: Iterable[int], window: int | None = None) -> None:
        """Check the arcs leaving the cities in ``queue`` (and those changed by moves) until none
        improves; with ``window``, only moves within that many positions of the checked arc."""
        q = deque(int(v) for v in queue)
        inq = np.zeros(self.n, dtype=bool)
        inq[list(q)] = True
        while q:
            a = q.popleft()
            inq[a] = False
            if window is None:
                delta, mv = self.best_move(int(self.pos[a]))
            else:
                delta, mv = self.best_local_move(int(self.pos[a]), window)
            if mv is not None:
                for x in self.apply(*mv):
                    if not inq[x]:
                        inq[x] = True
                        q.append(x)
                if not inq[a]:
                    inq[a] = True
                    q.append(a)

    def descend(self, order: Iterable[int] | None = None) -> None:
        """Run to a local optimum of the whole neighbourhood (every arc checked, none improves)."""
        self.run_queue(self.t.tolist() if order is None else order)
        while True:
            for a in self.t.tolist():
                if self.best_move(int(self.pos[a]))[1] is not None:
                    self.run_queue([a])
                    break
            else:
                return


LOCAL_WINDOW_ABOVE = 150  # n above which the iterated search re-optimises in a window only


def local_search_tour(cost: np.ndarray, tour: Sequence[int]) -> tuple[list[int], int]:
    """Descend from ``tour`` to a local optimum of the segment-swap neighbourhood; (tour, moves)."""
    if len(tour) < 4:
        return list(tour), 0
    ls = OrientedLocalSearch(cost, tour)
    ls.descend()
    return ls.t.tolist(), ls.moves


def iterated_local_search_tour(
    cost: np.ndarray,
    tour: Sequence[int],
    *,
    seed=None,
    kicks: int = 1000,
    patience: int | None = None,
    window: int = 30,
    deadline: float | None = None,
    target: float | None = None,
) -> tuple[list[int], dict[str, Any]]:
    r"""Iterated local search: kick (random 4-change), descend, keep if not worse; restart on stagnation.

    ``kicks`` bounds the work (deterministic for a fixed seed); ``deadline`` (a
    :func:`time.perf_counter` value) may stop it earlier; ``target`` stops it once reached.
    After ``patience`` kicks (default 5 n) without improving the current tour, the search
    restarts from a random permutation (the best tour is kept). Returns the best tour and counts.
    """
    c = np.asarray(cost, dtype=float)
    n = c.shape[0]
    rng = _rng(seed)
    if n < 5:
        return _brute_force(c), {"kicks": 0, "restarts": 0, "moves": 0}
    patience = int(5 * n if patience is None else patience)
    ls = OrientedLocalSearch(c, tour)
    ls.descend()
    ls.save()
    # for large n, re-optimise after a kick only near the changed arcs (the kick is local too);
    # the final polish is a full descent
    local = None if n <= LOCAL_WINDOW_ABOVE else max(2 * window, 60)
    best, best_len = ls.t.copy(), ls.length
    cur_len = best_len
    stall = restarts = done = 0
    stopped = "kicks"
    while done < kicks:
        if deadline is not None and time.perf_counter() > deadline:
            stopped = "time"
            break
        if target is not None and best_len <= target + ls.tol:
            stopped = "target"
            break
        tails = ls.kick(rng, window)
        ls.run_queue(tails, local)
        done += 1
        stall = 0 if ls.length < cur_len - ls.tol else stall + 1
        if ls.length <= cur_len + ls.tol:
            ls.save()
            cur_len = ls.length
            if cur_len < best_len - ls.tol:
                best, best_len = ls.t.copy(), cur_len
        else:
            ls.restore()
        if stall > patience:
            stall = 0
            restarts += 1
            ls.set_tour(rng.permutation(n))
            ls.descend()
            ls.save()
            cur_len = ls.length
            if cur_len < best_len - ls.tol:
                best, best_len = ls.t.copy(), cur_len
        elif done % n == 0:
            # kicks never cut the arc closing the array; a rotation now and then moves it
            ls.set_tour(np.roll(ls.t, int(rng.integers(1, n))))
            ls.save()
    # polish: the best tour is a full local optimum
    ls.set_tour(best)
    ls.descend()
    return ls.t.tolist(), {
        "kicks": done,
        "restarts": restarts,
        "moves": ls.moves,
        "stopped": stopped,
    }


def _check_start(inst: AtspInstance, start, seed) -> tuple[list[int], str]:
    c = inst.cost
    if start is None or start == "patching":
        return patching_tour(c)[0], "patching"
    if isinstance(start, str):
        if start in ("nearest-neighbour", "nn"):
            return nearest_neighbour_tour(c, 0), "nearest-neighbour"
        if start == "fgm":
            return fgm_tour(c)[0], "fgm"
        if start == "random":
            return _rng(seed).permutation(inst.n).tolist(), "random"
        raise InstanceError(
            f"must be patching, nearest-neighbour, fgm, random or a tour; got {start!r}", "start"
        )
    try:
        t = [int(v) for v in start]
    except (TypeError, ValueError):
        raise InstanceError(
            f"expected a tour (list of city indices), got {start!r}", "start"
        ) from None
    if sorted(t) != list(range(inst.n)):
        raise InstanceError(f"a start tour must be a permutation of 0..{inst.n - 1}", "start")
    return t, "given"


#: default work of ``local-search``: kicks, and kicks without a new best tour before it stops
DEFAULT_KICKS = 100000
DEFAULT_STALL = 30000


def local_search_atsp(
    inst: AtspInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = 0,
    construction: str = "patching",
    start_tour: Sequence[int] | None = None,
    iterated: bool = True,
    kicks: int | None = None,
    patience: int | None = None,
    window: int = 10,
) -> Result:
    r"""Iterated Or-3opt (:mod:`mobopt.solvers.atsp.or_opt`) from any start.

    The neighbourhood is the one 3-opt reconnection that keeps every arc's direction (two
    consecutive segments swap places; Or-opt is the case of a segment of at most 3 cities),
    searched from neighbour lists (the 10 cheapest out-arcs of each city) with the positive-gain
    rule and don't-look bits, each move evaluated in O(1). On nearly symmetric matrices
    (asymmetry below 0.06: br17, ry48p, kro124p) 2-opt moves, which reverse a segment, are searched
    too, their cost change in O(1) from prefix sums along the tour.

    With ``iterated`` (default) the local optimum is kicked by a random double bridge
    :math:`ABCDE\to ADCBE` on segments of at most ``window`` cities, re-optimised from the eight
    cities at the changed arcs, and kept when not longer (ties are accepted, so the search walks
    across plateaus); after ``patience`` kicks (default n) that did not shorten the current
    tour, a burst of n/25 kicks moves it out of that basin. It stops after ``kicks`` kicks (default
    20000), after 8000 kicks without a new best tour, when the tour reaches the assignment bound
    (then it is optimal), or at ``time_limit``. Without a time limit the result depends only on
    the seed. For n <= 150 the best tour is finally polished by a full segment-swap descent
    (:class:`OrientedLocalSearch`), so it is a local optimum of the whole neighbourhood.

    Parameters
    ----------
    construction : "patching" (default), "nearest-neighbour", "fgm" or "random"
        How the starting tour is built.
    start_tour : sequence of int, optional
        A starting tour (0-based city indices) instead of a construction.
    iterated : bool
        False: one descent to a local optimum only.

    Notes
    -----
    No approximation guarantee. Measured on the 19 TSPLIB ATSP instances in
    ``docs/benchmarks/atsp.md``.

    References
    ----------
    .. [1] Or, I. 1976. "Traveling Salesman-Type Combinatorial Problems and Their Relation to the
       Logistics of Regional Blood Banking." PhD thesis, Northwestern University.
    .. [2] Lourenço, H. R., O. C. Martin, and T. Stützle. 2003. "Iterated Local Search." In
       Handbook of Metaheuristics, 320-353. doi:10.1007/0-306-48056-5_11
    """
    from .heuristics import assignment
    from .or_opt import or_opt_ils, or_opt_tour

    t0 = time.perf_counter()
    c = inst.cost
    n = inst.n
    tour, start_name = _check_start(inst, construction if start_tour is None else start_tour, seed)
    metrics: dict[str, Any] = {"start": start_name, "start_length": tour_length(c, tour)}
    stop = Stop.COMPLETED
    if n < 4:
        tour = _brute_force(c)
    elif not iterated:
        tour, moves = or_opt_tour(c, tour)
        if n <= LOCAL_WINDOW_ABOVE:
            tour, more = local_search_tour(c, tour)
            moves += more
        metrics["moves"] = moves
    else:
        k = DEFAULT_KICKS if kicks is None else int(kicks)
        deadline = None if time_limit is None else t0 + float(time_limit)
        target = assignment(c)[1] if n >= 8 else None
        tour, counts = or_opt_ils(
            c,
            tour,
            seed=seed,
            kicks=k,
            patience=patience,
            max_segment=window,
            deadline=deadline,
            target=target,
            stall=DEFAULT_STALL if kicks is None else None,
        )
        if n <= LOCAL_WINDOW_ABOVE and n >= 4:
            tour, more = local_search_tour(c, tour)
            counts["moves"] += more
        metrics.update(counts)
        if counts.get("stopped") == "time":
            stop = Stop.TIME_LIMIT
    return _result(
        inst,
        "local-search",
        Status.FEASIBLE,
        stop,
        tour,
        None,
        t0,
        seed=seed,
        params={
            "start": start_name,
            "iterated": iterated,
            "kicks": kicks,
            "patience": patience,
            "window": window,
            "time_limit": time_limit,
        },
        metrics=metrics,
    )
