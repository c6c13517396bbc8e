"""Greedy heuristics and the submodularity bound (:mod:`mobopt.solvers.coverage`)."""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence

import numpy as np

from mobopt.instances.coverage_data import TARGET_RTOL, CoverageData, coverage_data

# --------------------------------------------------------------------------------------------
# greedy machinery
# --------------------------------------------------------------------------------------------


def _row_gain(ind: np.ndarray, ptr: np.ndarray, residual: np.ndarray, v: int) -> float:
    # Sequential (cumsum) summation in stored index order: bit-identical to scipy's csr matvec,
    # which is what makes the lazy greedy return exactly the plain greedy's sites.
    seg = residual[ind[ptr[v] : ptr[v + 1]]]
    return float(np.cumsum(seg)[-1]) if seg.size else 0.0


def _ratio(g: float, c: float) -> float:
    if c > 0:
        return g / c
    return math.inf if g > 0 else 0.0


def _ratios(g: np.ndarray, c: np.ndarray) -> np.ndarray:
    out = np.where(g > 0, np.inf, 0.0)
    pos = c > 0
    out[pos] = g[pos] / c[pos]
    return out


class _Greedy:
    """Selection engine shared by the greedy heuristics (plain or lazy, gain or gain/cost)."""

    def __init__(self, data: CoverageData, *, thesis: bool, lazy: bool, use_ratio: bool):
        self.data = data
        a = data.coverage
        self.a, self.ind, self.ptr = a, a.indices, a.indptr
        self.residual = data.weights.astype(float).copy()
        self.removed = np.zeros(data.n_sites, dtype=bool)  # no longer a candidate
        self.blocked = np.zeros(data.n_sites, dtype=bool)  # conflicts with a chosen site
        self.thesis, self.lazy, self.use_ratio = thesis, lazy, use_ratio
        if not thesis:
            self.removed |= ~data.eligible
        self.costs = data.costs
        self.chosen: list[int] = []
        self.version = 0
        self._gains: np.ndarray | None = None
        self._gains_version = -1
        if lazy:
            g = self.a @ self.residual
            sc = _ratios(g, self.costs) if use_ratio else g
            cand = np.flatnonzero(~self.removed)
            self.heap = list(zip((-sc[cand]).tolist(), cand.tolist()))
            heapq.heapify(self.heap)
            self.stamp = np.zeros(data.n_sites, dtype=np.int64)
            self.gain_of = g  # gain at the time of its stamp

    def _available(self) -> np.ndarray:
        return ~self.removed if self.thesis else ~(self.removed | self.blocked)

    def best(self) -> tuple[int, float] | None:
        """The next site (largest score, ties lowest index) and its marginal gain, or None."""
        if not self.lazy:
            if self._gains_version != self.version:
                self._gains = self.a @ self.residual
                self._gains_version = self.version
            g = self._gains
            sc = _ratios(g, self.costs) if self.use_ratio else g.copy()
            sc[~self._available()] = -np.inf
            v = int(np.argmax(sc)) if sc.size else 0
            if not sc.size or sc[v] == -np.inf:
                return None
            return v, float(g[v])
        heap = self.heap
        while heap:
            negsc, v = heap[0]
            if self.removed[v] or (not self.thesis and self.blocked[v]):
                heapq.heappop(heap)
                continue
            if self.stamp[v] == self.version:
                return v, float(self.gain_of[v])
            g = _row_gain(self.ind, self.ptr, self.residual, v)
            sc = _ratio(g, float(self.costs[v])) if self.use_ratio else g
            self.gain_of[v] = g
            self.stamp[v] = self.version
            heapq.heapreplace(heap, (-sc, v))
        return None

    def reject(self, v: int) -> None:
        self.removed[v] = True

    def feasible(self, v: int) -> bool:
        return bool(self.data.eligible[v]) and not bool(self.blocked[v])

    def accept(self, v: int) -> None:
        self.removed[v] = True
        self.chosen.append(v)
        self.residual[self.ind[self.ptr[v] : self.ptr[v + 1]]] = 0.0
        conf = self.data.conflicts
        if conf is not None:
            self.blocked[conf.indices[conf.indptr[v] : conf.indptr[v + 1]]] = True
        self.version += 1


def _check_variant(variant: str) -> bool:
    if variant not in ("corrected", "thesis"):
        raise ValueError(f"variant must be 'corrected' or 'thesis', not {variant!r}")
    return variant == "thesis"


def greedy_max_cover(
    coverage,
    weights,
    k: int,
    *,
    conflicts=None,
    eligible=None,
    variant: str = "corrected",
    lazy: bool = False,
) -> tuple[list[int], float]:
    r"""Greedy max-k-cover: repeatedly take the site of largest marginal covered weight.

    Parameters
    ----------
    coverage, weights, conflicts, eligible
        See :mod:`mobopt.models.coverage`.
    k : int
        Budget.
    variant : {"corrected", "thesis"}
        ``"corrected"``: the candidates are the eligible sites in conflict with no chosen site;
        a site that becomes infeasible is skipped without spending the budget, so k sites are
        placed whenever k compatible eligible sites exist (zero-gain picks included).
        ``"thesis"``: thesis Algorithms 1-2 exactly as printed: the maximum is taken over all
        remaining sites, the pick is then checked (conflict = β check, eligibility = recharge
        check), and the counter ``i`` is incremented whether or not it was accepted, so fewer
        than k sites may be placed.
    lazy : bool
        Minoux's lazy evaluation (a heap of stale gains, valid by submodularity). It returns
        exactly the same sites as the plain greedy, ties included.

    Returns
    -------
    sites : list of int
        In the order chosen.
    value : float
        Covered weight.

    Notes
    -----
    Ties are broken towards the lowest site index. Without conflicts and eligibility limits the
    greedy value is at least :math:`(1-1/e)` times the optimum (Nemhauser, Wolsey and Fisher
    1978 [1]_); with an eligibility mask alone that still holds (it is max-k-cover on the
    eligible sites). With conflicts there is **no constant guarantee**: a site of weight 10 in
    conflict with two compatible sites of weight 9.9 gives 10 against the optimum 19.8 for
    k = 2, and the ratio tends to 1/k on larger such stars. The thesis's Theorem 3 claims
    :math:`(1-1/e)` with the β constraint: that holds only for β = 0.

    Examples
    --------
    The conflict star: site 0 (weight 10) conflicts with sites 1 and 2 (9.9 each).

    >>> import numpy as np, scipy.sparse as sp
    >>> cover = sp.csr_array(np.eye(3))
    >>> clash = sp.csr_array(np.array([[0, 1, 1], [1, 0, 0], [1, 0, 0]], dtype=bool))
    >>> greedy_max_cover(cover, [10.0, 9.9, 9.9], 2, conflicts=clash)
    ([0], 10.0)
    >>> greedy_max_cover(cover, [10.0, 9.9, 9.9], 2)
    ([0, 1], 19.9)

    Complexity: plain, :math:`O(k\,\mathrm{nnz})` (one sparse product per pick); lazy,
    :math:`O(\mathrm{nnz} + n\log n)` to start plus :math:`O(|S(v)| + \log n)` per re-evaluation,
    typically a few per pick.

    References
    ----------
    .. [1] Nemhauser, G.L., L.A. Wolsey and M.L. Fisher. 1978. "An analysis of approximations for
       maximizing submodular set functions - I." Mathematical Programming 14: 265-294.
       doi:10.1007/BF01588971
    .. [2] Minoux, M. 1978. "Accelerated greedy algorithms for maximizing submodular set
       functions." Optimization Techniques, LNCIS 7: 234-243. doi:10.1007/BFb0006528
    """
    thesis = _check_variant(variant)
    k = int(k)
    if k < 0:
        raise ValueError("k must be >= 0")
    data = coverage_data(coverage, weights, conflicts=conflicts, eligible=eligible)
    eng = _Greedy(data, thesis=thesis, lazy=lazy, use_ratio=False)
    counter = 0
    while (counter if thesis else len(eng.chosen)) < k:
        nxt = eng.best()
        if nxt is None:
            break
        v, _ = nxt
        if thesis:
            counter += 1
            if not eng.feasible(v):
                eng.reject(v)
                continue
        eng.accept(v)
    return list(eng.chosen), data.covered_weight(eng.chosen)


def greedy_partial_cover(
    coverage,
    weights,
    gamma: float = 1.0,
    *,
    costs=None,
    conflicts=None,
    eligible=None,
    variant: str = "corrected",
    lazy: bool = False,
) -> tuple[list[int], float, bool]:
    r"""Greedy (partial) set cover: add sites until a share γ of the weight is covered.

    Parameters
    ----------
    coverage, weights, costs, conflicts, eligible
        See :mod:`mobopt.models.coverage`.
    gamma : float in [0, 1]
    variant : {"corrected", "thesis"}
        ``"corrected"``: pick the compatible eligible site of largest gain/cost ratio
        (Chvátal's rule; with unit costs the largest marginal weight), and stop with
        ``reached=False`` when no candidate adds coverage. ``"thesis"``: thesis Algorithm 3
        (MinDD) as printed: largest marginal weight over all remaining sites (costs are not
        used), rejected when it conflicts (β check) or is ineligible; the printed loop never
        ends when γ is unreachable, here it stops once every site has been examined and
        reports ``reached=False``.
    lazy : bool
        Minoux's lazy evaluation (ratios only decrease); identical output.

    Returns
    -------
    sites : list of int
        In the order chosen.
    value : float
        Total cost of ``sites``.
    reached : bool
        Whether the covered weight reached :math:`\gamma\sum_w\rho_w` (relative tolerance
        :data:`mobopt.models.coverage.TARGET_RTOL`).

    Notes
    -----
    For :math:`\gamma = 1` without conflicts this is Chvátal's greedy: its cost is at most
    :math:`H(d)\le \ln d + 1` times the optimum, :math:`d` the largest number of points a site
    covers (Johnson 1974, Lovász 1975, Chvátal 1979 [1]_), and :math:`\le(\ln m + 1)` with
    :math:`m` points. For γ < 1 with unit weights a bound :math:`H(\lceil\gamma m\rceil)` holds
    (Slavík 1997). With conflicts no guarantee holds, and greedy may fail to reach a reachable
    γ (the thesis's Theorem 4 claims :math:`\ln m + 1` with the β constraint: only for β = 0).
    Ties go to the lowest site index.

    Complexity: plain :math:`O(|S|\,\mathrm{nnz})`; lazy :math:`O(\mathrm{nnz} + n\log n)` plus
    :math:`O(|S(v)|+\log n)` per re-evaluation.

    References
    ----------
    .. [1] Chvátal, V. 1979. "A greedy heuristic for the set-covering problem." Mathematics of
       Operations Research 4(3): 233-235. doi:10.1287/moor.4.3.233
    .. [2] Slavík, P. 1997. "Improved performance of the greedy algorithm for partial cover."
       Information Processing Letters 64(5): 251-254. doi:10.1016/S0020-0190(97)00182-8
    """
    thesis = _check_variant(variant)
    gamma = float(gamma)
    if not (0.0 <= gamma <= 1.0):
        raise ValueError(f"gamma must lie in [0, 1], got {gamma}")
    data = coverage_data(coverage, weights, conflicts=conflicts, eligible=eligible, costs=costs)
    total = float(data.weights.sum())
    need = gamma * total - TARGET_RTOL * max(total, 1.0)
    eng = _Greedy(data, thesis=thesis, lazy=lazy, use_ratio=not thesis)
    covered = 0.0
    while covered < need:
        nxt = eng.best()
        if nxt is None:
            break
        v, gain = nxt
        if thesis:
            if not eng.feasible(v):
                eng.reject(v)
                continue
        elif gain <= 0:
            break
        eng.accept(v)
        covered += gain
    sites = list(eng.chosen)
    reached = data.covered_weight(sites) >= need
    return sites, float(data.costs[sites].sum()) if sites else 0.0, bool(reached)


def random_max_cover(
    coverage,
    weights,
    k: int,
    *,
    conflicts=None,
    eligible=None,
    seed: int | np.random.Generator | None = None,
) -> tuple[list[int], float]:
    r"""A random feasible placement: eligible sites in a seeded random order, skipping conflicts.

    Returns ``(sites, covered weight)``; at most k sites, fewer only when no compatible eligible
    site is left. A baseline without guarantee; :math:`O(n + \mathrm{nnz}(S))`.
    """
    data = coverage_data(coverage, weights, conflicts=conflicts, eligible=eligible)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    order = rng.permutation(np.flatnonzero(data.eligible))
    blocked = np.zeros(data.n_sites, dtype=bool)
    conf = data.conflicts
    sites: list[int] = []
    for v in order.tolist():
        if len(sites) >= int(k):
            break
        if blocked[v]:
            continue
        sites.append(v)
        if conf is not None:
            blocked[conf.indices[conf.indptr[v] : conf.indptr[v + 1]]] = True
    return sites, data.covered_weight(sites)


def submodular_bound(coverage, weights, sites: Sequence[int], k: int, eligible=None) -> float:
    r"""Upper bound on max-k-cover from any placement S: :math:`f(S) + \sum` of the k largest gains.

    .. math:: \mathrm{OPT} \le f(\mathrm{OPT}\cup S) \le f(S) + \sum_{v\in \mathrm{OPT}}
       \Delta_v(S) \le f(S) + \max_{|T|\le k}\sum_{v\in T}\Delta_v(S)

    by monotonicity and submodularity of the covered weight f (Nemhauser-Wolsey). It is valid
    with or without conflicts (they only shrink the feasible set), for ``eligible`` restricting
    the sites, and with "exactly k". Cost :math:`O(\mathrm{nnz} + n)`.
    """
    data = coverage_data(coverage, weights, eligible=eligible)
    mask = data.covered(list(sites))
    residual = np.where(mask, 0.0, data.weights)
    gains = data.eligible_coverage @ residual
    k = min(int(k), gains.size)
    top = (
        np.sort(np.partition(gains, gains.size - k)[gains.size - k :])[::-1]
        if k > 0
        else np.zeros(0)
    )
    return float(data.weights[mask].sum() + top.sum())
