r"""Solving sparse coverage problems: exact (HiGHS), greedy heuristics and upper bounds.

Two problems on a sparse 0/1 coverage matrix (conventions in :mod:`mobopt.models.coverage`):

* **max cover** -- at most (or exactly) k sites, maximise the covered weight, with optional
  conflicts, cliques and eligibility (kDD, EkDD, SDD, ``max-cover``);
* **partial cover** -- minimum-cost sites covering a share γ of the weight (MinDD, ``set-cover``).

Exact solving has two backends that build the *same* model:

``"pyomo"``
    the declared model of :func:`mobopt.models.coverage.build_max_cover` /
    :func:`~mobopt.models.coverage.build_partial_cover`, solved by
    :func:`mobopt.solvers.highs.solve_with_highs`;
``"highspy"``
    the same rows and columns assembled with numpy/scipy and passed to highspy in one
    ``passModel`` call (no Pyomo expressions), for instances where Pyomo's build dominates.

``backend="auto"`` (the default, and what the registered ``exact`` methods use) is the highspy
path: it is faster at every size, and it does not import Pyomo, which costs about a second per
process (the declared Pyomo model is what ``show --formulation`` and ``export`` use, and
``backend="pyomo"`` solves it). The tests check that both backends reach the same optimum on
shared instances, and ``tests/test_export_model.py`` that the exported model has the matrix
path's optimum.

Before HiGHS, exact max cover (coverage objective) fixes sites by a Lagrangian bound by default
(``reduction="auto"``, see :func:`solve_max_cover`): the MIP left is usually a small fraction of
the full one, and the proof still covers the full model.

Heuristics are plain numpy/scipy: :func:`greedy_max_cover`, :func:`greedy_partial_cover`
(both with a Minoux lazy variant of identical output), :func:`random_max_cover`,
:func:`swap_local_search`; bounds: :func:`submodular_bound`, :func:`lagrangian_bound`,
:func:`lp_bound_max_cover`.
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np
import scipy.sparse as sp

from mobopt.instances.coverage_data import TARGET_RTOL, CoverageData, coverage_data
from mobopt.core.results import Status, Stop

__all__ = [
    "CoverOutcome", "solve_max_cover", "solve_partial_cover",
    "greedy_max_cover", "greedy_partial_cover", "random_max_cover",
    "submodular_bound", "lp_bound_max_cover", "harmonic",
    "LagrangianBound", "lagrangian_bound", "swap_local_search", "CERTIFICATE_ITERATIONS",
]

#: Subgradient steps of :func:`lagrangian_bound` when it certifies a heuristic's placement
#: (deterministic: a step count, not a time budget).
CERTIFICATE_ITERATIONS = 100

#: :func:`lagrangian_bound` halves its step after this many steps without a better bound.
STALL_STEPS = 20

#: Default raw HiGHS options for max cover (see docs/benchmarks/cover.md for the measurement).
MAX_COVER_DEFAULT_OPTIONS: dict[str, Any] = {"mip_lp_solver": "ipm"}

#: Raw HiGHS options added for the model left after Lagrangian site fixing: HiGHS's restarts
#: (re-presolving once many columns are fixed) cost more than they save on these small,
#: conflict-heavy models (docs/benchmarks/drones.md: 4.4 s against 1.1 s at 3,600 points).
MAX_COVER_REDUCED_OPTIONS: dict[str, Any] = {"mip_allow_restart": False}


@dataclass
class CoverOutcome:
    """What an exact (or heuristic) coverage run produced.

    Attributes
    ----------
    status, stop : Status, Stop
        Two-axis status as in :class:`mobopt.core.results.Result`.
    sites : list of int
        Chosen site indices (sorted); empty without a solution.
    objective : float or None
        Value of ``sites`` recomputed from the data (covered weight, thesis-literal sum, or cost).
    bound : float or None
        Best proven bound from the solver (upper for max cover, lower for partial cover).
    wall_time : float
        Seconds, model build included.
    solver, solver_version : str
    message : str
    params : dict
        Every option used (backend, time limit, raw HiGHS options, warm start size ...).
    build_time : float
        Seconds spent building the model (part of ``wall_time``).
    highs_time : float
        HiGHS's own run time (``Highs.getRunTime()``); the rest of ``wall_time`` is the greedy
        start, the model build and (Pyomo path) the translation to HiGHS.
    backend : str
        ``"pyomo"``, ``"highspy"`` or ``"presolve"`` (answered without a solver).
    """

    status: Status
    stop: Stop
    sites: list[int]
    objective: float | None
    bound: float | None
    wall_time: float
    solver: str = "highs"
    solver_version: str = ""
    message: str = ""
    params: dict[str, Any] = field(default_factory=dict)
    build_time: float = 0.0
    backend: str = ""
    highs_time: float = 0.0

    @property
    def has_solution(self) -> bool:
        return self.status in (Status.OPTIMAL, Status.FEASIBLE)

    @property
    def gap(self) -> float | None:
        if self.objective is None or self.bound is None:
            return None
        return abs(self.bound - self.objective) / max(abs(self.objective), 1e-9)


def harmonic(n: int) -> float:
    r""":math:`H(n)=\sum_{i=1}^n 1/i` (the set-cover greedy factor for sets of size ≤ n)."""
    return float(sum(1.0 / i for i in range(1, int(n) + 1)))


# --------------------------------------------------------------------------------------------
# greedy machinery
# --------------------------------------------------------------------------------------------

def _row_gain(ind: np.ndarray, ptr: np.ndarray, residual: np.ndarray, v: int) -> float:
    # Sequential (cumsum) summation in stored index order: bit-identical to scipy's csr matvec,
    # which is what makes the lazy greedy return exactly the plain greedy's sites.
    seg = residual[ind[ptr[v]:ptr[v + 1]]]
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
        self.residual[self.ind[self.ptr[v]:self.ptr[v + 1]]] = 0.0
        conf = self.data.conflicts
        if conf is not None:
            self.blocked[conf.indices[conf.indptr[v]:conf.indptr[v + 1]]] = True
        self.version += 1


def _check_variant(variant: str) -> bool:
    if variant not in ("corrected", "thesis"):
        raise ValueError(f"variant must be 'corrected' or 'thesis', not {variant!r}")
    return variant == "thesis"


def greedy_max_cover(coverage, weights, k: int, *, conflicts=None, eligible=None,
                     variant: str = "corrected", lazy: bool = False) -> tuple[list[int], float]:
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


def greedy_partial_cover(coverage, weights, gamma: float = 1.0, *, costs=None, conflicts=None,
                         eligible=None, variant: str = "corrected",
                         lazy: bool = False) -> tuple[list[int], float, bool]:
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


def random_max_cover(coverage, weights, k: int, *, conflicts=None, eligible=None,
                     seed: int | np.random.Generator | None = None) -> tuple[list[int], float]:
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
            blocked[conf.indices[conf.indptr[v]:conf.indptr[v + 1]]] = True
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
    top = np.sort(np.partition(gains, gains.size - k)[gains.size - k:])[::-1] if k > 0 else np.zeros(0)
    return float(data.weights[mask].sum() + top.sum())


# --------------------------------------------------------------------------------------------
# Lagrangian bound, 1-swap local search and site fixing (max cover, coverage objective)
# --------------------------------------------------------------------------------------------

@dataclass
class LagrangianBound:
    """A certified upper bound on max-k-cover from :func:`lagrangian_bound`.

    Attributes
    ----------
    bound : float
        :math:`\\min_t L(\\pi_t, \\mu_t)` over the iterates: an upper bound on the optimum.
    start : float
        :math:`L(\\pi_0, 0)`, which equals :func:`submodular_bound` of the given placement.
    pi, mu : ndarray
        The multipliers of ``bound`` (cover rows; conflict rows, empty without conflicts).
    site_bound : ndarray
        :math:`U_v`: an upper bound on any placement that contains site v (``-inf`` for an
        ineligible site); :math:`\\max_v U_v =` ``bound``.
    sites : list of int
        The best feasible placement met on the way (see ``primal``), or the given one.
    value : float
        Its covered weight.
    iterations : int
    seconds : float
    """

    bound: float
    start: float
    pi: np.ndarray
    mu: np.ndarray
    site_bound: np.ndarray
    sites: list[int]
    value: float
    iterations: int
    seconds: float


#: Clique-implied conflict pairs are pruned only while the clique products stay below this size.
PRUNE_LIMIT = 50_000_000


def _conflict_rows(data: CoverageData) -> sp.csr_array:
    """Clique rows plus the conflict pairs no clique implies, as one 0/1 (rows, n_sites) matrix.

    When the cliques are too many to tell which pairs they imply (:data:`PRUNE_LIMIT`), only the
    clique rows are kept: a relaxation with fewer rows, so still a valid bound, and it keeps the
    memory of a 10^6-site instance in check.
    """
    q = data.clique_rows()
    if q.shape[0] and int((np.diff(q.indptr).astype(np.int64) ** 2).sum()) > PRUNE_LIMIT:
        return sp.csr_array(q, dtype=float)
    pairs = data.conflict_pairs(prune_with_cliques=True, prune_limit=PRUNE_LIMIT)
    blocks = [sp.csr_array(q, dtype=float)] if q.shape[0] else []
    if pairs.size:
        r = np.repeat(np.arange(pairs.shape[0]), 2)
        blocks.append(sp.csr_array((np.ones(r.size), (r, pairs.reshape(-1))), shape=(pairs.shape[0], data.n_sites)))
    if not blocks:
        return sp.csr_array((0, data.n_sites))
    return sp.csr_array(sp.vstack(blocks, format="csr"))


def _greedy_repair(data: CoverageData, order: np.ndarray, k: int) -> list[int]:
    """The first sites of ``order`` that are eligible and compatible with those already taken."""
    conf = data.conflicts
    taken: list[int] = []
    blocked = np.zeros(data.n_sites, dtype=bool)
    for v in order.tolist():
        if len(taken) >= k:
            break
        if blocked[v] or not data.eligible[v]:
            continue
        taken.append(v)
        if conf is not None:
            blocked[conf.indices[conf.indptr[v]:conf.indptr[v + 1]]] = True
    return taken


def lagrangian_bound(coverage, weights, k: int, sites: Sequence[int] = (), *, eligible=None,
                     conflicts=None, cliques=None, lower: float | None = None, iterations: int = 300,
                     primal: bool = False, time_budget: float | None = None) -> LagrangianBound:
    r"""Certified upper bound on max cover by Lagrangian relaxation (subgradient descent).

    Dualising the cover rows :math:`y_w \le \sum_{v:\,w\in S(v)} z_v` with multipliers
    :math:`0 \le \pi_w \le \rho_w`, and, when ``conflicts``/``cliques`` are given, the rows
    :math:`\sum_{v\in q} z_v \le 1` of every clique q and of every conflicting pair no clique
    implies, with :math:`\mu_q \ge 0`, leaves a problem that separates:

    .. math::

       \mathrm{OPT} \;\le\; L(\pi,\mu) \;=\; \sum_w (\rho_w - \pi_w) + \sum_q \mu_q
       \;+\; \max_{T \subseteq E,\ |T| \le k} \sum_{v\in T} g_v,
       \qquad g = A\pi - Q^\top\mu,

    by weak duality (:math:`E` the eligible sites; the max takes the k largest positive
    :math:`g_v`). Rows left out only enlarge the relaxed set, and "exactly k" only shrinks the
    feasible one, so the bound holds for kDD and EkDD in every case. The start
    :math:`\pi_w = \rho_w [w \notin \mathrm{cov}(S)]`, :math:`\mu = 0` gives exactly
    :func:`submodular_bound` of ``sites``; projected subgradient steps (Polyak step towards
    ``lower``, halved after five steps without progress) lower it. Its infimum is the LP
    relaxation of the model with the rows dualised.

    A placement that contains site v is worth at most

    .. math:: U_v = L - m + g_v \quad (v \text{ outside the chosen } T), \qquad U_v = L
              \quad (v \in T),

    with :math:`m` the k-th largest positive :math:`g` (0 if fewer than k are positive):
    returned as ``site_bound`` and used by :func:`solve_max_cover` to leave out every site with
    :math:`U_v` below an incumbent.

    Parameters
    ----------
    coverage, weights, eligible, conflicts, cliques
        See :mod:`mobopt.models.coverage`.
    k : int
        Budget.
    sites : list of int
        A placement whose uncovered weight seeds :math:`\pi_0`.
    lower : float, optional
        Target value for the Polyak step (an incumbent's value); default: the value of ``sites``.
    iterations : int
        Subgradient steps. The result is deterministic for given data and ``iterations``.
    primal : bool
        Also look for placements: at every step the sites in decreasing :math:`g` are taken
        greedily while eligible and compatible (a Lagrangian heuristic); the best one found
        (or ``sites`` if better) is returned in ``sites``/``value``.
    time_budget : float, optional
        Stop after this many seconds as well (the result then depends on the machine's speed).

    Notes
    -----
    Each step costs three sparse products and a partial sort, :math:`O(\mathrm{nnz}(A) +
    \mathrm{nnz}(Q) + n)`; the bound is valid whatever the step rule and however early it stops.

    References
    ----------
    .. [1] Fisher, M.L. 1981. "The Lagrangian relaxation method for solving integer programming
       problems." Management Science 27(1): 1-18. doi:10.1287/mnsc.27.1.1
    .. [2] Held, M., P. Wolfe and H.P. Crowder. 1974. "Validation of subgradient optimization."
       Mathematical Programming 6: 62-88. doi:10.1007/BF01580223
    """
    t0 = time.perf_counter()
    data = coverage_data(coverage, weights, eligible=eligible, conflicts=conflicts, cliques=cliques)
    a = data.eligible_coverage
    if a.dtype != np.float64:
        a = sp.csr_array(a, dtype=float)
    q = _conflict_rows(data) if (data.conflicts is not None or data.cliques is not None) else \
        sp.csr_array((0, data.n_sites))
    qt = sp.csr_array(q.T)
    rho = data.weights.astype(float)
    elig = data.eligible
    n = data.n_sites
    k = max(min(int(k), int(elig.sum())), 0)
    S = [int(v) for v in sites]
    covered = data.covered(S)
    best_value = float(rho[covered].sum())
    target = best_value if lower is None else float(lower)
    pi = np.where(covered, 0.0, rho)
    mu = np.zeros(q.shape[0])

    def evaluate(pi, mu):
        g = a @ pi
        if mu.size:
            g = g - qt @ mu
        g = np.where(elig, g, -np.inf)
        top = np.argpartition(g, n - k)[n - k:] if 0 < k < n else (np.arange(n) if k else np.zeros(0, np.int64))
        top = top[g[top] > 0]
        return float((rho - pi).sum() + mu.sum() + g[top].sum()), top, g

    cur, top, g = evaluate(pi, mu)
    start = best = cur
    best_pi, best_mu, best_g, best_top = pi, mu, g, top
    scale, stall, done = 1.0, 0, 0
    for it in range(1, max(int(iterations), 0) + 1):
        if time_budget is not None and time.perf_counter() - t0 > time_budget:
            break
        if primal and k and (it <= 50 or it % 10 == 0):
            few = min(n, 8 * k + 64)
            cand = np.argpartition(-g, few - 1)[:few] if few < n else np.arange(n)
            cand = cand[np.argsort(-g[cand], kind="stable")]
            trial = _greedy_repair(data, cand, k)
            if len(trial) < k and few < n:
                trial = _greedy_repair(data, np.argsort(-g, kind="stable"), k)
            val = data.covered_weight(trial)
            if val > best_value:
                S, best_value = trial, val
                target = max(target, val)
        # dL/dpi_w = (chosen sites covering w) - 1;  dL/dmu_q = 1 - (chosen sites in row q)
        grad_pi = np.bincount(a[top].indices, minlength=data.n_points) - 1.0 if top.size else -np.ones_like(pi)
        grad_pi = np.where(((pi <= 0.0) & (grad_pi > 0)) | ((pi >= rho) & (grad_pi < 0)), 0.0, grad_pi)
        if mu.size:
            grad_mu = 1.0 - (np.bincount(qt[top].indices, minlength=q.shape[0]) if top.size else 0.0)
        else:
            grad_mu = mu
        if mu.size:
            grad_mu = np.where((mu <= 0.0) & (grad_mu > 0), 0.0, grad_mu)
        norm2 = float(grad_pi @ grad_pi) + float(grad_mu @ grad_mu)
        if norm2 <= 0.0:
            break
        step = scale * max(cur - target, 1e-12) / norm2
        pi = np.clip(pi - step * grad_pi, 0.0, rho)
        if mu.size:
            mu = np.maximum(mu - step * grad_mu, 0.0)
        cur, top, g = evaluate(pi, mu)
        done = it
        if cur < best - 1e-12 * max(1.0, abs(best)):
            best, best_pi, best_mu, best_g, best_top, stall = cur, pi, mu, g, top, 0
        else:
            stall += 1
            if stall >= STALL_STEPS:
                scale, stall = scale / 2.0, 0
        if scale < 1e-4 or _closed(best_value, best):
            break  # the step has died out, or the bound proves the best placement optimal
    m = float(best_g[best_top].min()) if best_top.size == k and k > 0 else 0.0
    site_bound = np.where(elig, best - m + best_g, -np.inf)
    site_bound[best_top] = best
    return LagrangianBound(float(best), float(start), best_pi, best_mu, site_bound, [int(v) for v in S],
                           float(best_value), done, time.perf_counter() - t0)


def swap_local_search(coverage, weights, sites: Sequence[int], *, conflicts=None, eligible=None,
                      max_passes: int = 10, time_budget: float | None = None) -> tuple[list[int], float, int]:
    r"""Best-improvement 1-swap local search on a max-cover placement (conflicts respected).

    For each chosen site s in turn, the site v of largest marginal gain for
    :math:`S\setminus\{s\}` among the eligible sites compatible with the others (ties to the
    lowest index) replaces s when it gains strictly more than s alone covers. Passes repeat until
    none improves, ``max_passes`` is reached or ``time_budget`` seconds have passed (checked
    before each swap attempt). The covered weight never decreases and the number of sites never
    changes; there is no guarantee beyond that.

    Returns ``(sites, covered weight, swaps)``. Cost :math:`O(k\,\mathrm{nnz}(A))` per pass.
    """
    data = coverage_data(coverage, weights, conflicts=conflicts, eligible=eligible)
    a = data.eligible_coverage
    w = data.weights.astype(float)
    S = [int(v) for v in sites]
    ind, ptr = data.coverage.indices, data.coverage.indptr
    count = np.zeros(data.n_points, dtype=np.int64)
    for v in S:
        count[ind[ptr[v]:ptr[v + 1]]] += 1
    blocked = np.zeros(data.n_sites, dtype=np.int64)
    conf = data.conflicts

    def clash(v: int) -> np.ndarray:
        if conf is None:
            return np.zeros(0, dtype=np.int64)
        return conf.indices[conf.indptr[v]:conf.indptr[v + 1]]

    for v in S:
        blocked[clash(v)] += 1
    swaps = 0
    t0 = time.perf_counter()
    for _ in range(max(int(max_passes), 0)):
        improved = False
        for i, s in enumerate(list(S)):
            if time_budget is not None and time.perf_counter() - t0 > time_budget:
                break
            count[ind[ptr[s]:ptr[s + 1]]] -= 1
            blocked[clash(s)] -= 1
            residual = np.where(count == 0, w, 0.0)
            gains = a @ residual
            loss = float(residual[ind[ptr[s]:ptr[s + 1]]].sum())
            gains[(blocked > 0) | ~data.eligible] = -np.inf
            gains[S] = -np.inf
            v = int(np.argmax(gains)) if gains.size else s
            if gains.size and gains[v] > loss + 1e-12 * max(1.0, loss):
                S[i] = v
                swaps += 1
                improved = True
            count[ind[ptr[S[i]]:ptr[S[i] + 1]]] += 1
            blocked[clash(S[i])] += 1
        if not improved:
            break
    return S, float(w[count > 0].sum()), swaps


# --------------------------------------------------------------------------------------------
# matrix form (highspy)
# --------------------------------------------------------------------------------------------

@dataclass
class _MatrixModel:
    lp: Any
    n_sites: int
    points: np.ndarray  # point index of each y column
    row_blocks: dict[str, tuple[int, int]]  # name -> (first row, end row)
    nnz: int


def _stack_rows(blocks: list[sp.csr_array], n_cols: int) -> sp.csc_array:
    blocks = [b for b in blocks if b.shape[0]]
    if not blocks:
        return sp.csc_array((0, n_cols))
    return sp.csc_array(sp.vstack(blocks, format="csr"))


def _conflict_block(data: CoverageData, pairs: np.ndarray, n_cols: int) -> sp.csr_array:
    n = pairs.shape[0]
    rows = np.repeat(np.arange(n), 2)
    return sp.csr_array((np.ones(2 * n), (rows, pairs.reshape(-1))), shape=(n, n_cols))


def _pad(block: sp.csr_array, n_cols: int) -> sp.csr_array:
    block = sp.csr_array(block, dtype=float)
    return sp.csr_array((block.data, block.indices, block.indptr), shape=(block.shape[0], n_cols))


def _highs_lp(a: sp.csc_array, cost, lower, upper, row_lower, row_upper, integer_cols: int | None,
              maximize: bool):
    import highspy

    lp = highspy.HighsLp()
    lp.num_col_ = int(a.shape[1])
    lp.num_row_ = int(a.shape[0])
    lp.col_cost_ = np.asarray(cost, dtype=float)
    lp.col_lower_ = np.asarray(lower, dtype=float)
    lp.col_upper_ = np.asarray(upper, dtype=float)
    lp.row_lower_ = np.asarray(row_lower, dtype=float)
    lp.row_upper_ = np.asarray(row_upper, dtype=float)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.num_col_ = int(a.shape[1])
    lp.a_matrix_.num_row_ = int(a.shape[0])
    lp.a_matrix_.start_ = a.indptr.astype(np.int32)
    lp.a_matrix_.index_ = a.indices.astype(np.int32)
    lp.a_matrix_.value_ = a.data.astype(float)
    lp.sense_ = highspy.ObjSense.kMaximize if maximize else highspy.ObjSense.kMinimize
    if integer_cols is not None:
        integ = [highspy.HighsVarType.kContinuous] * lp.num_col_
        integ[:integer_cols] = [highspy.HighsVarType.kInteger] * integer_cols
        lp.integrality_ = integ
    return lp


def _matrix_max_cover(data: CoverageData, k: int, *, objective: str, exactly_k: bool,
                      prune_conflicts: bool, integer: bool = True) -> _MatrixModel:
    inf = math.inf
    n = data.n_sites
    if objective == "coverage":
        points = np.flatnonzero((data.weights > 0) & data.coverable)
    else:
        points = np.zeros(0, dtype=np.int64)
    n_y = points.size
    n_cols = n + n_y
    t = data.sites_of_point[points] if n_y else sp.csr_array((0, n))
    cover = sp.csr_array(sp.hstack([-t, sp.eye_array(n_y, format="csr")], format="csr")) if n_y \
        else sp.csr_array((0, n_cols))
    budget = _pad(sp.csr_array(data.eligible.astype(float)[None, :]), n_cols)
    pairs = data.conflict_pairs(prune_with_cliques=prune_conflicts)
    conflict = _conflict_block(data, pairs, n_cols)
    clique = _pad(data.clique_rows(), n_cols)
    blocks = [("cover", cover), ("budget", budget), ("conflict", conflict), ("clique", clique)]
    starts, r = {}, 0
    for name, b in blocks:
        starts[name] = (r, r + b.shape[0])
        r += b.shape[0]
    a = _stack_rows([b for _, b in blocks], n_cols)
    row_lower = np.concatenate([np.full(n_y, -inf), [float(k) if exactly_k else -inf],
                                np.full(conflict.shape[0] + clique.shape[0], -inf)])
    row_upper = np.concatenate([np.zeros(n_y), [float(k)], np.ones(conflict.shape[0] + clique.shape[0])])
    if objective == "coverage":
        cost = np.concatenate([np.zeros(n), data.weights[points]])
    else:
        cost = np.concatenate([data.site_weight, np.zeros(n_y)])
    lower = np.zeros(n_cols)
    upper = np.concatenate([data.eligible.astype(float), np.ones(n_y)])
    lp = _highs_lp(a, cost, lower, upper, row_lower, row_upper, n if integer else None, maximize=True)
    return _MatrixModel(lp, n, points, starts, int(a.nnz))


def _matrix_partial_cover(data: CoverageData, gamma: float, *, prune_conflicts: bool) -> _MatrixModel:
    inf = math.inf
    n = data.n_sites
    positive = data.weights > 0
    pairs = data.conflict_pairs(prune_with_cliques=prune_conflicts)
    if gamma >= 1.0:
        points = np.zeros(0, dtype=np.int64)
        n_cols = n
        rows = np.flatnonzero(positive)
        cover = sp.csr_array(data.sites_of_point[rows]) if rows.size else sp.csr_array((0, n))
        cover_lo, cover_hi = np.ones(rows.size), np.full(rows.size, inf)
        target = sp.csr_array((0, n_cols))
        target_lo = target_hi = np.zeros(0)
    else:
        points = np.flatnonzero(positive & data.coverable)
        n_y = points.size
        n_cols = n + n_y
        t = data.sites_of_point[points] if n_y else sp.csr_array((0, n))
        cover = sp.csr_array(sp.hstack([-t, sp.eye_array(n_y, format="csr")], format="csr")) if n_y \
            else sp.csr_array((0, n_cols))
        cover_lo, cover_hi = np.full(n_y, -inf), np.zeros(n_y)
        target = sp.csr_array(np.concatenate([np.zeros(n), data.weights[points]])[None, :])
        target_lo, target_hi = np.array([gamma * float(data.weights.sum())]), np.array([inf])
    conflict = _conflict_block(data, pairs, n_cols)
    clique = _pad(data.clique_rows(), n_cols)
    cover = _pad(cover, n_cols)
    blocks = [("cover", cover), ("target", target), ("conflict", conflict), ("clique", clique)]
    starts, r = {}, 0
    for name, b in blocks:
        starts[name] = (r, r + b.shape[0])
        r += b.shape[0]
    a = _stack_rows([b for _, b in blocks], n_cols)
    m_site = conflict.shape[0] + clique.shape[0]
    row_lower = np.concatenate([cover_lo, target_lo, np.full(m_site, -inf)])
    row_upper = np.concatenate([cover_hi, target_hi, np.ones(m_site)])
    cost = np.concatenate([data.costs * data.eligible, np.zeros(n_cols - n)])
    upper = np.concatenate([data.eligible.astype(float), np.ones(n_cols - n)])
    lp = _highs_lp(a, cost, np.zeros(n_cols), upper, row_lower, row_upper, n, maximize=False)
    return _MatrixModel(lp, n, points, starts, int(a.nnz))


def _model_nnz(data: CoverageData, *, with_y: bool) -> int:
    t = data.sites_of_point
    nnz = int(t.nnz) + (int(data.n_points) if with_y else 0)
    if data.conflicts is not None:
        nnz += int(data.conflicts.nnz)  # 2 per pair, symmetric storage counts each pair twice
    if data.cliques is not None:
        nnz += int(data.cliques.nnz)
    return nnz


def _run_highspy(mm: _MatrixModel, *, time_limit, mip_gap, threads, seed, start: np.ndarray | None,
                 options: Mapping[str, Any]):
    """Solve a matrix model through :func:`mobopt.solvers.highs.solve_matrix`; return (status,
    stop, x or None, bound, message, options, version, run time)."""
    from mobopt.solvers.highs import solve_matrix

    run = solve_matrix(mm.lp, time_limit=time_limit, mip_gap=mip_gap, threads=threads, seed=seed, start=start,
                       solver_options=options)
    return run.status, run.stop, run.x, run.bound, run.message, run.options, run.version, run.run_time


def _finish(status: Status, stop: Stop, sites: list[int] | None, objective: float | None,
            bound: float | None, sense: str) -> tuple[Status, float | None]:
    """Close the status against the recomputed objective (the closed-gap rule of solvers.highs)."""
    from mobopt.solvers.highs import close_gap

    if sites is None:
        return status, bound
    return close_gap(status, objective, bound, sense)


def _pyomo_start(m, data: CoverageData, sites: list[int]):
    from pyomo.common.collections import ComponentMap

    ws = ComponentMap()
    for v in sites:
        if 0 <= v < data.n_sites and data.eligible[v]:
            ws[m.z[v]] = 1.0
    cov = data.covered([v for v in sites if 0 <= v < data.n_sites])
    for w in m.W:
        if cov[w]:
            ws[m.y[w]] = 1.0
    return ws


def _matrix_start(mm: "_MatrixModel", data: CoverageData, start_sites) -> np.ndarray | None:
    """Column values of a site set in a matrix model: z for the sites, y for the points they cover."""
    if start_sites is None:
        return None
    start = np.zeros(mm.lp.num_col_)
    start[start_sites] = 1.0
    if mm.points.size:
        start[data.n_sites:] = data.covered(start_sites)[mm.points]
    return start


def _run_pyomo(m, data: CoverageData, start_sites, t_build: float, *, time_limit, mip_gap, threads, seed,
               options):
    """Solve a built Pyomo coverage model (the time limit net of the build since ``t_build``)."""
    from mobopt.solvers.highs import solve_with_highs

    ws = _pyomo_start(m, data, start_sites) if start_sites is not None else None
    build = time.perf_counter() - t_build
    out = solve_with_highs(m, time_limit=None if time_limit is None else max(time_limit - build, 1e-3),
                           mip_gap=mip_gap, threads=threads, seed=seed, warm_start=ws, solver_options=options)
    run_time = float(out.highs.getRunTime()) if out.highs is not None else 0.0
    sites = None
    if out.has_solution and out.status in (Status.OPTIMAL, Status.FEASIBLE):
        sites = [v for v in range(data.n_sites) if (m.z[v].value or 0.0) > 0.5]
    return out.status, out.stop, out.bound, out.message, out.options, out.solver_version, run_time, sites, build


def _choose_backend(backend: str, nnz: int) -> str:
    if backend not in ("auto", "pyomo", "highspy"):
        raise ValueError(f"backend must be 'auto', 'pyomo' or 'highspy', not {backend!r}")
    return "highspy" if backend == "auto" else backend


def _combinatorial_bound(data: CoverageData, k: int, objective: str, sites: Sequence[int]) -> float:
    if objective == "coverage":
        return submodular_bound(data, data.weights, [v for v in sites if 0 <= v < data.n_sites], k,
                                eligible=data.eligible)
    bw = np.sort(data.site_weight)[::-1]
    return float(bw[:max(int(k), 0)].sum())


def _max_cover_value(data: CoverageData, sites: list[int], objective: str) -> float:
    if objective == "thesis-literal":
        return float(data.site_weight[sites].sum()) if sites else 0.0
    return data.covered_weight(sites)


def _closed(objective: float, bound: float) -> bool:
    """True when the relative gap is closed (<= 1e-6), the rule for ``optimal`` everywhere."""
    return abs(bound - objective) / max(abs(objective), 1e-9) <= 1e-6 + 1e-12


def _restrict(data: CoverageData, kept: np.ndarray) -> tuple[CoverageData, np.ndarray]:
    """The max-cover data on the ``kept`` sites and the points they cover (and that point map)."""
    rows = sp.csr_array(data.coverage[kept])
    pts = np.flatnonzero(np.diff(sp.csc_array(rows).indptr) > 0)
    sub = sp.csr_array(rows[:, pts])
    conf = None if data.conflicts is None else sp.csr_array(data.conflicts[kept][:, kept])
    cl = None
    if data.cliques is not None:
        cl = sp.csr_array(data.cliques[:, kept])
        cl = sp.csr_array(cl[np.flatnonzero(np.diff(cl.indptr) >= 2)])
    return CoverageData(sub, data.weights[pts], np.ones(kept.size, dtype=bool), data.costs[kept], conf, cl), pts


def _guided_greedy(data: CoverageData, k: int, site_bound: np.ndarray, widths=(2, 4, 8)) -> list[list[int]]:
    """Greedy placements restricted to the ``width * k`` sites of largest Lagrangian bound.

    The multipliers point at the sites worth having; greedy on those alone (conflicts and
    eligibility respected) is a cheap incumbent heuristic that the full greedy's myopia misses.
    """
    order = np.argsort(-site_bound, kind="stable")
    order = order[np.isfinite(site_bound[order])]
    out = []
    for width in widths:
        cand = np.sort(order[:min(order.size, width * k)])
        if cand.size < k and out:
            break
        sub = CoverageData(data.coverage[cand], data.weights, np.ones(cand.size, dtype=bool),
                           np.ones(cand.size), None if data.conflicts is None else
                           sp.csr_array(data.conflicts[cand][:, cand]), None)
        picked, _ = greedy_max_cover(sub, sub.weights, k, lazy=True)
        out.append([int(cand[i]) for i in picked])
    return out


def _start_outcome(data: CoverageData, k: int, start_sites: Sequence[int] | None, objective: str, exactly_k: bool,
                   t0: float, params: dict, reason: str, bound: float | None = None) -> CoverOutcome:
    """The time limit ran out before the MIP could run: the start placement (when feasible) and
    a bound that is always valid (the submodular / top-k bound, or ``bound`` when tighter)."""
    from mobopt import __version__

    sites = sorted({int(v) for v in (start_sites or []) if 0 <= int(v) < data.n_sites})
    ok = start_sites is not None and len(sites) <= k and (not exactly_k or len(sites) == k) and \
        bool(data.eligible[sites].all() if sites else True) and \
        not (sites and data.conflicts is not None and data.conflicts[sites][:, sites].nnz > 0)
    alt = _combinatorial_bound(data, k, objective, sites if ok else [])
    bound = alt if bound is None else min(bound, alt)
    value = _max_cover_value(data, sites, objective) if ok else None
    params = {**params, "bound_source": params.get("bound_source", "submodular" if objective == "coverage"
                                                   else "top-k site weights"), "mip": "skipped (time limit)"}
    return CoverOutcome(Status.FEASIBLE if ok else Status.NO_SOLUTION, Stop.TIME_LIMIT, sites if ok else [], value,
                        bound, time.perf_counter() - t0, "mobopt", __version__, reason, params, 0.0, "none")


def _reduced_max_cover(data: CoverageData, k: int, start_sites: list[int], *, exactly_k: bool,
                       iterations: int, t0: float, solve_kw: dict) -> CoverOutcome | None:
    r"""Max cover (coverage objective) after Lagrangian site fixing; None when it does not apply.

    1. incumbent: ``start_sites`` improved by :func:`swap_local_search`, value :math:`LB`;
    2. :func:`lagrangian_bound` seeded by it gives :math:`L` and the site bounds :math:`U_v`
       (and may find a better incumbent on the way; greedy restricted to the sites of largest
       :math:`U_v`, then local search, tries for more, see :func:`_guided_greedy`); when
       :math:`L` already meets :math:`LB` the
       incumbent is optimal without a MIP. With a time limit the local searches and the
       subgradient each take a share of the time left, and the MIP what remains;
    3. every site with :math:`U_v < LB` is left out (no placement using it beats the incumbent)
       and the model is solved on the kept sites and the points they cover, warm-started from
       the incumbent.

    The answer is the better of step 3's solution and the incumbent; its bound is
    :math:`\min\bigl(L,\ \max(\text{step-3 bound},\ \max_{v\ \text{left out}} U_v)\bigr)`, so
    ``optimal`` is reported only with a proven gap, as everywhere else.
    """
    incumbent = [v for v in start_sites if 0 <= v < data.n_sites and data.eligible[v]]
    clash = bool(incumbent) and data.conflicts is not None and \
        data.conflicts[incumbent][:, incumbent].nnz > 0
    if clash or len(incumbent) > k or (exactly_k and len(incumbent) != k):
        return None  # the incumbent must be feasible for its value to justify the fixing
    time_limit = solve_kw.pop("time_limit")

    def share(part: float) -> float | None:
        return None if time_limit is None else max(time_limit - (time.perf_counter() - t0), 0.0) * part

    tl = time.perf_counter()
    incumbent, lb, swaps = swap_local_search(data, data.weights, incumbent, conflicts=data.conflicts,
                                             eligible=data.eligible, time_budget=share(0.25))
    t_ls = time.perf_counter() - tl
    # with a time limit: a quarter of it for the local search, then half of what is left for the
    # subgradient (and a quarter for the second local search); the MIP gets the rest
    lag = lagrangian_bound(data, data.weights, k, incumbent, eligible=data.eligible, conflicts=data.conflicts,
                           cliques=data.cliques, lower=lb, iterations=iterations, primal=True,
                           time_budget=share(0.5))
    tl = time.perf_counter()
    starts = [lag.sites] if lag.value > lb else []
    if not _closed(max(lb, lag.value), lag.bound):
        starts += _guided_greedy(data, k, lag.site_bound)
    for trial in starts:
        if exactly_k and len(trial) != k:
            continue
        found, value, more = swap_local_search(data, data.weights, trial, conflicts=data.conflicts,
                                               eligible=data.eligible, time_budget=share(0.25))
        if value > lb:
            incumbent, lb, swaps = found, value, swaps + more
    t_ls += time.perf_counter() - tl
    slack = 1e-9 * max(1.0, abs(lb))
    keep = data.eligible & (lag.site_bound >= lb - slack)
    kept = np.flatnonzero(keep)
    left_out = data.eligible & ~keep
    out_bound = float(lag.site_bound[left_out].max()) if left_out.any() else -np.inf
    info = dict(reduction="lagrangian", incumbent_value=lb, local_search_swaps=swaps,
                local_search_s=round(t_ls, 6), lagrangian_bound=lag.bound, submodular_bound=lag.start,
                lagrangian_iterations=lag.iterations, lagrangian_s=round(lag.seconds, 6),
                kept_sites=int(kept.size), eligible_sites=int(data.eligible.sum()))
    if time_limit is not None and time.perf_counter() - t0 >= time_limit and not _closed(lb, lag.bound):
        info.update(kept_points=0)
        return _start_outcome(data, k, incumbent, "coverage", exactly_k, t0, info,
                              "time limit reached before the MIP: local-search incumbent, Lagrangian bound",
                              bound=max(lag.bound, lb))
    if _closed(lb, lag.bound):
        info.update(kept_points=0)
        from mobopt import __version__

        return CoverOutcome(Status.OPTIMAL, Stop.CONVERGED, sorted(incumbent), lb, max(lag.bound, lb),
                            time.perf_counter() - t0, "mobopt", __version__,
                            "optimal: the Lagrangian bound meets the incumbent", info, 0.0, "lagrangian")
    sub, pts = _restrict(data, kept)
    info.update(kept_points=int(pts.size), kept_nnz=int(sub.coverage.nnz))
    where = -np.ones(data.n_sites, dtype=np.int64)
    where[kept] = np.arange(kept.size)
    start = sorted(int(where[v]) for v in incumbent if where[v] >= 0)
    left = None if time_limit is None else max(time_limit - (time.perf_counter() - t0), 1e-3)
    solve_kw["solver_options"] = {**MAX_COVER_REDUCED_OPTIONS, **(solve_kw.get("solver_options") or {})}
    res = solve_max_cover(sub, sub.weights, k, exactly_k=exactly_k, time_limit=left, warm_start=start,
                          reduction="none", **solve_kw)
    sites = [int(kept[v]) for v in res.sites] if res.has_solution else []
    value = data.covered_weight(sites) if sites or res.has_solution else None
    if value is not None and value >= lb:
        best_sites, best = sorted(sites), value
    else:
        best_sites, best = sorted(incumbent), lb
    if res.status == Status.INFEASIBLE:
        inner = -np.inf  # no placement on the kept sites: every other one is worth < LB
    else:
        inner = res.bound if res.bound is not None else np.inf
    bound = min(lag.bound, max(inner, out_bound, best))
    proven = res.status in (Status.OPTIMAL, Status.INFEASIBLE)
    if proven and _closed(best, bound):
        status, stop = Status.OPTIMAL, Stop.CONVERGED
    else:
        status, stop = Status.FEASIBLE, (res.stop if not proven else Stop.CONVERGED)
    params = dict(res.params)
    params.update(info)
    msg = f"{res.message}; Lagrangian fixing kept {kept.size} of {int(data.eligible.sum())} sites"
    return CoverOutcome(status, stop, best_sites, best, bound, time.perf_counter() - t0, res.solver,
                        res.solver_version, msg, params, res.build_time, res.backend, res.highs_time)


def solve_max_cover(coverage, weights, k: int, *, conflicts=None, cliques=None, eligible=None,
                    objective: str = "coverage", exactly_k: bool = False,
                    time_limit: float | None = None, mip_gap: float | None = None,
                    threads: int | None = None, seed: int | None = None,
                    warm_start: Sequence[int] | None = None, backend: str = "auto",
                    solver_options: Mapping[str, Any] | None = None,
                    greedy_start: bool = True, prune_conflicts: bool = True,
                    reduction: str = "auto", reduction_iterations: int = 1000) -> CoverOutcome:
    r"""Solve max cover (model :func:`mobopt.models.coverage.build_max_cover`) with HiGHS.

    Parameters
    ----------
    coverage, weights, k, conflicts, cliques, eligible, objective, exactly_k
        As in :func:`~mobopt.models.coverage.build_max_cover`.
    time_limit : float, optional
        Seconds for HiGHS; on expiry the incumbent and the bound come back
        (``FEASIBLE``/``TIME_LIMIT``, or ``NO_SOLUTION`` without an incumbent).
    mip_gap, threads, seed
        HiGHS relative gap (default 1e-6), threads, random seed.
    warm_start : list of int, optional
        Sites of a starting placement. Default: the (lazy, corrected) greedy placement when
        ``greedy_start``; HiGHS drops a start that is infeasible.
    backend : {"auto", "pyomo", "highspy"}
        See the module docstring (``auto`` is the highspy path).
    solver_options : mapping, optional
        Raw HiGHS options; they override :data:`MAX_COVER_DEFAULT_OPTIONS`
        (``mip_lp_solver="ipm"``: an interior-point root LP, much faster on these
        degenerate covering LPs; ``{"mip_lp_solver": "choose"}`` restores HiGHS's default).
    reduction : {"auto", "lagrangian", "none"}
        ``"lagrangian"`` (what ``"auto"`` means for the coverage objective): improve the start
        by :func:`swap_local_search`, bound it by :func:`lagrangian_bound`
        (``reduction_iterations`` steps), leave out every site whose Lagrangian bound
        :math:`U_v` is below the incumbent, and solve the model on the kept sites only (see
        :func:`_reduced_max_cover`; the optimum and the proof are those of the full model).
        ``"none"`` hands the full model to HiGHS. The thesis-literal objective is never reduced.

    Returns
    -------
    CoverOutcome
        Never raises for a non-optimal end. ``objective`` is recomputed from the chosen sites.
        With ``exactly_k`` and too few compatible eligible sites the status is ``INFEASIBLE``.
        When the run stops early, ``bound`` is the smaller of HiGHS's dual bound and the
        :func:`submodular_bound` of the incumbent (always valid), so a bound is present even if
        HiGHS stopped before its root LP (``params["bound_source"]`` says which one).
    """
    t0 = time.perf_counter()
    if objective not in ("coverage", "thesis-literal"):
        raise ValueError(f"objective must be 'coverage' or 'thesis-literal', not {objective!r}")
    k = int(k)
    if k < 0:
        raise ValueError("k must be >= 0")
    data = coverage_data(coverage, weights, conflicts=conflicts, cliques=cliques, eligible=eligible)
    options = dict(MAX_COVER_DEFAULT_OPTIONS)
    options.update(solver_options or {})
    chosen = _choose_backend(backend, _model_nnz(data, with_y=objective == "coverage"))
    start_sites: list[int] | None = None
    if warm_start is not None:
        start_sites = sorted({int(v) for v in warm_start})
    elif greedy_start:
        start_sites, _ = greedy_max_cover(data, data.weights, k, conflicts=data.conflicts,
                                          eligible=data.eligible, lazy=True)
    if reduction not in ("auto", "lagrangian", "none"):
        raise ValueError(f"reduction must be 'auto', 'lagrangian' or 'none', not {reduction!r}")

    def expired() -> bool:  # the time limit covers the start, the reduction and the model build
        return time_limit is not None and time.perf_counter() - t0 >= time_limit

    base = dict(backend=chosen, k=k, objective=objective, exactly_k=exactly_k, time_limit=time_limit,
                reduction="none", warm_start_sites=len(start_sites) if start_sites is not None else None)
    if reduction != "none" and objective == "coverage" and start_sites is not None:
        out = _reduced_max_cover(data, k, start_sites, exactly_k=exactly_k, iterations=reduction_iterations,
                                 t0=t0, solve_kw=dict(time_limit=time_limit, mip_gap=mip_gap, threads=threads,
                                                      seed=seed, backend=backend, solver_options=solver_options,
                                                      prune_conflicts=prune_conflicts))
        if out is not None:
            out.params.update(k=k, objective=objective, exactly_k=exactly_k, time_limit=time_limit,
                              warm_start_sites=len(start_sites))
            return out
    if expired():  # the reduction (or the start) took the time: no model build, no HiGHS
        return _start_outcome(data, k, start_sites, objective, exactly_k, t0, base,
                              "time limit reached before the model was built: start placement, submodular bound")
    params = dict(backend=chosen, k=k, objective=objective, exactly_k=exactly_k, time_limit=time_limit,
                  mip_gap=mip_gap, threads=threads, seed=seed, solver_options=options, reduction="none",
                  warm_start_sites=len(start_sites) if start_sites is not None else None)
    if chosen == "highspy":
        tb = time.perf_counter()
        mm = _matrix_max_cover(data, k, objective=objective, exactly_k=exactly_k,
                               prune_conflicts=prune_conflicts)
        start = _matrix_start(mm, data, start_sites)
        build = time.perf_counter() - tb
        if expired():  # building took the time that was left: do not start HiGHS
            return _start_outcome(data, k, start_sites, objective, exactly_k, t0, base,
                                  f"time limit reached while building the model ({build:.2f} s): start "
                                  "placement, submodular bound")
        status, stop, x, bound, msg, opts, version, run_time = _run_highspy(
            mm, time_limit=None if time_limit is None else max(time_limit - (time.perf_counter() - t0), 1e-3),
            mip_gap=mip_gap, threads=threads, seed=seed, start=start, options=options)
        sites = np.flatnonzero(x[:data.n_sites] > 0.5).tolist() if x is not None else None
    else:
        from mobopt.models.coverage import build_max_cover

        tb = time.perf_counter()
        m = build_max_cover(data, data.weights, k, conflicts=data.conflicts, cliques=data.cliques,
                            eligible=data.eligible, objective=objective, exactly_k=exactly_k,
                            prune_conflicts=prune_conflicts)
        status, stop, bound, msg, opts, version, run_time, sites, build = _run_pyomo(
            m, data, start_sites, tb, time_limit=time_limit, mip_gap=mip_gap, threads=threads, seed=seed,
            options=options)
    value = _max_cover_value(data, sites, objective) if sites is not None else None
    if status in (Status.FEASIBLE, Status.NO_SOLUTION) and stop != Stop.ERROR:
        # a stopped run may hold no (or a weak) solver bound: a combinatorial one is always valid
        alt = _combinatorial_bound(data, k, objective, sites if sites is not None else (start_sites or []))
        if bound is None or alt < bound:
            bound = alt
            params["bound_source"] = "submodular" if objective == "coverage" else "top-k site weights"
    params["solver_options"] = opts
    return CoverOutcome(status, stop, sites or [], value, bound, time.perf_counter() - t0,
                        "highs", version, msg, params, build, chosen, run_time)


def solve_partial_cover(coverage, weights, gamma: float = 1.0, *, costs=None, conflicts=None,
                        cliques=None, eligible=None, time_limit: float | None = None,
                        mip_gap: float | None = None, threads: int | None = None,
                        seed: int | None = None, warm_start: Sequence[int] | None = None,
                        backend: str = "auto", solver_options: Mapping[str, Any] | None = None,
                        greedy_start: bool = True, prune_conflicts: bool = True) -> CoverOutcome:
    r"""Solve (partial) set cover (model :func:`mobopt.models.coverage.build_partial_cover`).

    Before any model is built, the target is checked against *all* eligible sites together: if
    even they cover less than :math:`\gamma\sum_w\rho_w` (for γ = 1: if a point of positive
    weight has no eligible cover) the result is ``INFEASIBLE`` at once (``backend="presolve"``,
    the message gives the best reachable share). With conflicts, reachability is decided by the
    MIP (``INFEASIBLE`` when HiGHS proves it).

    Parameters are those of :func:`solve_max_cover` (``gamma`` and ``costs`` as in the model).
    No default raw HiGHS options are set for this problem: on OR-Library scpa1-3 HiGHS's
    default root LP and ``mip_lp_solver="ipm"`` were within noise of each other
    (docs/benchmarks/cover.md). The warm start is Chvátal's greedy.

    Returns
    -------
    CoverOutcome
        ``bound`` is a lower bound on the cost.
    """
    t0 = time.perf_counter()
    gamma = float(gamma)
    if not (0.0 <= gamma <= 1.0):
        raise ValueError(f"gamma must lie in [0, 1], got {gamma}")
    data = coverage_data(coverage, weights, conflicts=conflicts, cliques=cliques, eligible=eligible,
                         costs=costs)
    options = dict(solver_options or {})
    total = float(data.weights.sum())
    reachable = float(data.weights[data.coverable].sum())
    need = gamma * total
    params: dict[str, Any] = dict(gamma=gamma, time_limit=time_limit, mip_gap=mip_gap, threads=threads,
                                  seed=seed, solver_options=options)
    from mobopt.solvers.highs import highs_version

    unreachable = (gamma >= 1.0 and bool(np.any((data.weights > 0) & ~data.coverable))) or \
        reachable < need - TARGET_RTOL * max(total, 1.0)
    if unreachable:
        share = reachable / total if total > 0 else 1.0
        params["backend"] = "presolve"
        return CoverOutcome(Status.INFEASIBLE, Stop.CONVERGED, [], None, None, time.perf_counter() - t0,
                            "mobopt", highs_version(),
                            f"target unreachable: all eligible sites together cover {share:.6g} of the "
                            f"weight, gamma = {gamma:.6g}", params, 0.0, "presolve")
    chosen = _choose_backend(backend, _model_nnz(data, with_y=gamma < 1.0))
    params["backend"] = chosen
    start_sites: list[int] | None = None
    if warm_start is not None:
        start_sites = sorted({int(v) for v in warm_start})
    elif greedy_start:
        s, _, ok = greedy_partial_cover(data, data.weights, gamma, costs=data.costs,
                                        conflicts=data.conflicts, eligible=data.eligible, lazy=True)
        start_sites = s if ok else None
    params["warm_start_sites"] = len(start_sites) if start_sites is not None else None
    if chosen == "highspy":
        tb = time.perf_counter()
        mm = _matrix_partial_cover(data, gamma, prune_conflicts=prune_conflicts)
        start = _matrix_start(mm, data, start_sites)
        build = time.perf_counter() - tb
        status, stop, x, bound, msg, opts, version, run_time = _run_highspy(
            mm, time_limit=None if time_limit is None else max(time_limit - build, 1e-3),
            mip_gap=mip_gap, threads=threads, seed=seed, start=start, options=options)
        sites = np.flatnonzero(x[:data.n_sites] > 0.5).tolist() if x is not None else None
    else:
        from mobopt.models.coverage import build_partial_cover

        tb = time.perf_counter()
        m = build_partial_cover(data, data.weights, gamma, costs=data.costs, conflicts=data.conflicts,
                                cliques=data.cliques, eligible=data.eligible,
                                prune_conflicts=prune_conflicts)
        status, stop, bound, msg, opts, version, run_time, sites, build = _run_pyomo(
            m, data, start_sites, tb, time_limit=time_limit, mip_gap=mip_gap, threads=threads, seed=seed,
            options=options)
    value = float(data.costs[sites].sum()) if sites else (0.0 if sites is not None else None)
    if sites is not None and data.covered_weight(sites) < need - 1e-6 * max(total, 1.0):
        msg += "; rounded solution misses the target"
        status = Status.ERROR if status == Status.OPTIMAL else status
    status, bound = _finish(status, stop, sites, value, bound, "min")
    if status in (Status.FEASIBLE, Status.NO_SOLUTION) and stop != Stop.ERROR:
        # stopped before HiGHS had a dual bound: a cheap one is always valid, so the gap is known
        alt = partial_cover_lower_bound(data, gamma)
        if bound is None or alt > bound:
            bound = alt
            params["bound_source"] = "fractional knapsack / cheapest cover of a row"
    params["solver_options"] = opts
    return CoverOutcome(status, stop, sites or [], value, bound, time.perf_counter() - t0,
                        "highs", version, msg, params, build, chosen, run_time)


def partial_cover_lower_bound(data: CoverageData, gamma: float) -> float:
    r"""A valid lower bound on the cost of a (partial) set cover, in :math:`O(\mathrm{nnz} + n \log n)`.

    The larger of (1) the fractional knapsack :math:`\min \sum_v c_v z_v` s.t.
    :math:`\sum_v B(v) z_v \ge \gamma W`, :math:`0 \le z \le 1` (a relaxation: a placement covers
    at most :math:`\sum_{v \in S} B(v)`; conflicts only shrink the feasible set), solved by taking
    sites in increasing :math:`c_v / B(v)`; and (2) for a full cover (:math:`\gamma = 1`), the
    cheapest eligible site covering each point, maximised over the points of positive weight.
    """
    need = float(gamma) * float(data.weights.sum())
    if need <= 0:
        return 0.0
    costs = np.asarray(data.costs, dtype=float)
    benefit = np.asarray(data.site_weight, dtype=float)
    use = data.eligible & (benefit > 0)
    c, b = costs[use], benefit[use]
    order = np.argsort(c / b, kind="stable")
    c, b = c[order], b[order]
    cum = np.cumsum(b)
    j = int(np.searchsorted(cum, need - 1e-12 * max(need, 1.0)))
    if j >= c.size:
        knap = float(c.sum())
    else:
        before = float(cum[j - 1]) if j else 0.0
        knap = float(c[:j].sum()) + c[j] * max(need - before, 0.0) / b[j]
    best = knap
    if gamma >= 1.0:
        sop = data.sites_of_point
        pos = np.flatnonzero((data.weights > 0) & (np.diff(sop.indptr) > 0))
        if pos.size:
            cheapest = np.minimum.reduceat(costs[sop.indices], sop.indptr[:-1][np.diff(sop.indptr) > 0])
            rows = np.flatnonzero(np.diff(sop.indptr) > 0)
            cheapest = cheapest[np.isin(rows, pos)]
            if cheapest.size:
                best = max(best, float(cheapest.max()))
    return max(best * (1 - 1e-12), 0.0)


def lp_bound_max_cover(coverage, weights, k: int, *, conflicts=None, cliques=None, eligible=None,
                       exactly_k: bool = False, time_limit: float | None = None,
                       threads: int | None = None, solver: str = "ipm", crossover: bool = False,
                       details: bool = False):
    r"""A certified upper bound on max cover from its LP relaxation (highspy, interior point).

    The LP relaxation of :func:`~mobopt.models.coverage.build_max_cover` (``z`` in [0, 1]) is
    solved in matrix form; its duals :math:`\pi\ge0` (cover rows), :math:`\lambda` (budget),
    :math:`\mu,\nu\ge 0` (conflict, clique rows), clipped to their sign, give the Lagrangian bound

    .. math::

       \mathrm{OPT} \le k\lambda + \textstyle\sum\mu + \sum\nu + \sum_w (\rho_w-\pi_w)^+ +
       \sum_{v\in E}\bigl(\sum_{w\in S(v)}\pi_w - \lambda - (P^\top\mu)_v - (Q^\top\nu)_v\bigr)^+

    which is valid for *any* such multipliers, so the bound stays certified even when the
    interior-point solution is inexact (no crossover needed). Without conflicts it equals the
    LP optimum up to solver tolerance.

    Parameters
    ----------
    solver : {"ipm", "pdlp", "simplex", ...}
        HiGHS LP solver. ``"pdlp"`` (first-order) with a ``time_limit`` returns a valid, slightly
        looser bound much sooner on very large instances (its duals at the stop are still
        multipliers); ``"ipm"`` (default) solves the LP to optimality.
    time_limit : float, optional
        Seconds for HiGHS; the duals held at the stop still certify the returned bound.

    Returns
    -------
    float, or dict with ``bound, lp_objective, status, wall_time`` when ``details``.
    """
    from mobopt.solvers.highs import apply_options, highs_options, new_highs

    t0 = time.perf_counter()
    data = coverage_data(coverage, weights, conflicts=conflicts, cliques=cliques, eligible=eligible)
    mm = _matrix_max_cover(data, int(k), objective="coverage", exactly_k=exactly_k,
                           prune_conflicts=True, integer=False)
    h = new_highs()
    apply_options(h, highs_options(time_limit=time_limit, threads=threads, mip=False,
                                   solver_options={"solver": solver, "run_crossover": "on" if crossover else "off"}))
    h.passModel(mm.lp)
    h.run()
    sol = h.getSolution()
    info = h.getInfo()
    status = h.modelStatusToString(h.getModelStatus())
    row_dual = np.asarray(sol.row_dual, dtype=float) if sol.dual_valid else np.zeros(mm.lp.num_row_)
    (c0, c1), (b0, b1) = mm.row_blocks["cover"], mm.row_blocks["budget"]
    (f0, f1), (q0, q1) = mm.row_blocks["conflict"], mm.row_blocks["clique"]
    pi = np.zeros(data.n_points)
    pi[mm.points] = np.maximum(row_dual[c0:c1], 0.0)
    lam = float(row_dual[b0]) if b1 > b0 else 0.0
    if not exactly_k:
        lam = max(lam, 0.0)
    mu = np.maximum(row_dual[f0:f1], 0.0)
    nu = np.maximum(row_dual[q0:q1], 0.0)
    reduced = data.eligible_coverage @ pi - lam
    pairs = data.conflict_pairs(prune_with_cliques=True)
    if mu.size:
        np.subtract.at(reduced, pairs[:, 0], mu)
        np.subtract.at(reduced, pairs[:, 1], mu)
    if nu.size:
        reduced -= data.clique_rows().astype(float).T @ nu
    reduced = np.where(data.eligible, reduced, 0.0)
    bound = (int(k) * lam + float(mu.sum()) + float(nu.sum())
             + float(np.maximum(data.weights[mm.points] - pi[mm.points], 0.0).sum())
             + float(np.maximum(reduced, 0.0).sum()))
    # points without a y column (zero weight, or no eligible cover) can never be covered
    if details:
        return dict(bound=bound, lp_objective=float(info.objective_function_value), status=status,
                    wall_time=time.perf_counter() - t0)
    return bound
