"""Lagrangian bounds, global and budget-decomposed (:mod:`mobopt.solvers.coverage`); the 1-swap
local search that improves their incumbents is in :mod:`mobopt.solvers.coverage.local_search`."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mobopt.core.lazy import lazy_import
from mobopt.instances.coverage_data import CoverageData, coverage_data
from mobopt.solvers.coverage.common import STALL_STEPS, _closed

sp = lazy_import("scipy.sparse")

# --------------------------------------------------------------------------------------------
# Lagrangian bound and site fixing (max cover, coverage objective)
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
        blocks.append(
            sp.csr_array(
                (np.ones(r.size), (r, pairs.reshape(-1))), shape=(pairs.shape[0], data.n_sites)
            )
        )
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
            blocked[conf.indices[conf.indptr[v] : conf.indptr[v + 1]]] = True
    return taken


def lagrangian_bound(
    coverage,
    weights,
    k: int,
    sites: Sequence[int] = (),
    *,
    eligible=None,
    conflicts=None,
    cliques=None,
    lower: float | None = None,
    iterations: int = 300,
    primal: bool = False,
    time_budget: float | None = None,
    deadline: float | None = None,
    active: int | None = None,
) -> LagrangianBound:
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
    deadline : float, optional
        A ``time.perf_counter()`` value at which to stop (checked before the setup and at every
        step); the bound reached so far is returned, still valid.
    active : int, optional
        Move only the multipliers around the ``active`` sites of largest :math:`g_v` (their
        points, and the clique/conflict rows among the sites covering those points), chosen
        again every :data:`ACTIVE_PERIOD` steps; the others stay where they are. Any
        multipliers give a bound, and the bound is always evaluated on the whole problem, so
        this only changes how fast it falls: on large instances the multipliers that matter
        sit around the few sites near the threshold, and a step costs the size of that region
        instead of the whole instance. Default: :data:`ACTIVE_WIDTH` times k when the
        instance has more than :data:`ACTIVE_MIN_SITES` sites, else every multiplier moves.

    Notes
    -----
    Each step costs three sparse products and a partial sort, :math:`O(\mathrm{nnz}(A) +
    \mathrm{nnz}(Q) + n)` (on the active region only, see ``active``); the bound is valid
    whatever the step rule and however early it stops.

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
    rho = data.weights.astype(float)
    elig = data.eligible
    n = data.n_sites
    k = max(min(int(k), int(elig.sum())), 0)
    S = [int(v) for v in sites]
    covered = data.covered(S)
    best_value = float(rho[covered].sum())
    target = best_value if lower is None else float(lower)

    def late() -> bool:
        now = time.perf_counter()
        return (deadline is not None and now >= deadline) or (
            time_budget is not None and now - t0 > time_budget
        )

    if (data.conflicts is not None or data.cliques is not None) and not late():
        q, qt = _lagrangian_rows(data)
    else:  # no rows (or no time to build them): a relaxation with fewer rows, still a bound
        q = sp.csr_array((0, n))
        qt = sp.csr_array((n, 0))
    pi = np.where(covered, 0.0, rho)
    mu = np.zeros(q.shape[0])
    g = np.where(elig, a @ pi, -np.inf)
    full = _Region(a, q, qt, rho, elig, k, pi, mu, g, None, None)
    cur, top, m = full.evaluate(pi, mu)[:3]
    g = full.g_full(full.last_g)
    start = best = cur
    best_top, best_m = full.sites_of(top), m
    if active is None and n > ACTIVE_MIN_SITES:
        active = ACTIVE_WIDTH * max(k, 1)
    restrict = active is not None and 0 < int(active) < int(elig.sum())
    scale, stall, done = 1.0, 0, 0
    total = max(int(iterations), 0)
    stop = total == 0 or _closed(best_value, best)
    best_pi, best_mu, best_g = pi, mu, g
    cur_m = m
    bsite = np.where(elig, data.site_weight, -np.inf) if restrict else None
    while not stop:
        region, steps = full, total
        if restrict:
            steps = ACTIVE_PERIOD
            # the sites that may matter: g_v <= B(v) (pi <= rho, mu >= 0), so a site whose B(v)
            # is below a share of the k-th largest g stays out of the top k while that holds
            # (and one that climbs into it anyway is a seed at the next choice); at least
            # ``active`` of them, by B(v)
            chosen = (
                np.flatnonzero(elig & (bsite >= ACTIVE_SHARE * cur_m))
                if cur_m > 0
                else np.zeros(0, np.int64)
            )
            if chosen.size < int(active):
                width = min(int(active), n)
                chosen = np.argpartition(-bsite, width - 1)[:width] if width < n else np.arange(n)
            if chosen.size <= ACTIVE_MAX * n:
                region = _Region(
                    a, q, qt, rho, elig, k, pi, mu, g, np.sort(chosen), data.sites_of_point
                )
        piP, muR = region.take(pi, mu)
        rcur, rtop, rm, gV = region.evaluate(piP, muR)
        phase_best = None
        gw = None
        for _ in range(steps):
            if done >= total or late():
                stop = True
                break
            it = done + 1
            if primal and k and (it <= 50 or it % 10 == 0):
                gw = region.g_full(gV, g if gw is None else gw)
                few = min(n, 8 * k + 64)
                cand = np.argpartition(-gw, few - 1)[:few] if few < n else np.arange(n)
                cand = cand[np.argsort(-gw[cand], kind="stable")]
                trial = _greedy_repair(data, cand, k)
                if len(trial) < k and few < n:
                    trial = _greedy_repair(data, np.argsort(-gw, kind="stable"), k)
                val = data.covered_weight(trial)
                if val > best_value:
                    S, best_value = trial, val
                    target = max(target, val)
            grad_pi, grad_mu = region.gradient(piP, muR, rtop)
            # np.dot, not `@`: numpy's matmul of two vectors went through a threaded BLAS path that
            # cost 14 ms per call here, against 13 us for dot (measured on the shared 2-core machine)
            norm2 = float(np.dot(grad_pi, grad_pi)) + float(np.dot(grad_mu, grad_mu))
            if norm2 <= 0.0:
                stop = True
                break
            step = scale * max(rcur - target, 1e-12) / norm2
            piP = np.clip(piP - step * grad_pi, 0.0, region.rho)
            if muR.size:
                muR = np.maximum(muR - step * grad_mu, 0.0)
            rcur, rtop, rm, gV = region.evaluate(piP, muR)
            done = it
            if rcur < best - 1e-12 * max(1.0, abs(best)):
                best, phase_best, stall = rcur, (piP, muR, gV, rtop, rm), 0
            else:
                stall += 1
                if stall >= STALL_STEPS:
                    scale, stall = scale / 2.0, 0
            if scale < 1e-4 or _closed(best_value, best):
                stop = True  # the step has died out, or the bound proves the best placement optimal
                break
        pi0, mu0, g0 = pi, mu, g
        pi, mu = region.put(pi0, mu0, piP, muR)
        g, cur_m = region.g_full(gV, g0), rm
        if phase_best is not None:
            bP, bR, bV, btop, best_m = phase_best
            best_pi, best_mu = region.put(pi0, mu0, bP, bR)
            best_g, best_top = region.g_full(bV, g0), region.sites_of(btop)
        if not restrict:
            break
    pi, mu, g = best_pi, best_mu, best_g
    site_bound = np.where(elig, best - best_m + g, -np.inf)
    site_bound[best_top] = best
    return LagrangianBound(
        float(best),
        float(start),
        pi,
        mu,
        site_bound,
        [int(v) for v in S],
        float(best_value),
        done,
        time.perf_counter() - t0,
    )


#: On instances with more than this many sites :func:`lagrangian_bound` moves only the
#: multipliers around the :data:`ACTIVE_WIDTH` x k sites of largest g (see its ``active``).
ACTIVE_MIN_SITES = 200_000
ACTIVE_WIDTH = 8
#: The seeds of the active region: the sites with g_v at least this share of the k-th largest g.
ACTIVE_SHARE = 0.5
#: While the seeds are more than this share of the sites, every multiplier moves.
ACTIVE_MAX = 0.25
#: Steps between two choices of the active region.
ACTIVE_PERIOD = 25


def _lagrangian_rows(data: CoverageData) -> tuple[sp.csr_array, sp.csr_array]:
    """The dualised conflict/clique rows Q and Q^T of :func:`lagrangian_bound`, computed once per
    coverage structure (shared by every weighting of it, see ``CoverageData.shared_cache``)."""

    def make(d):
        q = _conflict_rows(d)
        return q, sp.csr_array(q.T)

    return data.shared_cache("lagrangian_rows", make)


class _Region:
    r"""The part of the Lagrangian dual that moves in :func:`lagrangian_bound`: the multipliers of
    the points P and rows R, and the sites V whose :math:`g_v` they change; everything else is
    folded into constants, so the whole-problem value is still exact:

    .. math:: L = c + \sum_{w\in P}(\rho_w-\pi_w) + \sum_{q\in R}\mu_q + \mathrm{top}_k\bigl(g_V
              \cup g_{\bar V}\bigr),\qquad g_V = A_{VP}\pi_P - Q_{RV}^\top\mu_R + f_V .

    ``sites=None`` is the whole problem (P, R, V everything)."""

    def __init__(self, a, q, qt, rho, elig, k, pi, mu, g, sites, sop):
        self.k = k
        self.n = a.shape[0]
        if sites is None:
            self.V = self.P = self.R = None
            self.a, self.qt = a, qt
            self.rho = rho
            self.mask = elig
            self.fixed = None
            self.out_val = np.zeros(0)
            self.out_ids = np.zeros(0, dtype=np.int64)
            self.const = 0.0
            self.nr = q.shape[0]
            return
        P = np.unique(a[sites].indices)
        V = np.unique(sop[P].indices) if P.size else np.asarray(sites, dtype=np.int64)
        V = np.union1d(V, sites).astype(np.int64)
        in_v = np.zeros(self.n, dtype=bool)
        in_v[V] = True
        if q.shape[0]:
            sizes = np.diff(q.indptr)
            inside = (
                np.add.reduceat(in_v[q.indices].astype(np.int64), q.indptr[:-1])
                if q.nnz
                else sizes * 0
            )
            inside = np.where(sizes > 0, inside, 0)
            R = np.flatnonzero((sizes > 0) & (inside == sizes))
        else:
            R = np.zeros(0, dtype=np.int64)
        self.V, self.P, self.R = V, P, R
        self.a = sp.csr_array(a[V][:, P])
        q_sub = sp.csr_array(q[R][:, V]) if R.size else sp.csr_array((0, V.size))
        self.qt = sp.csr_array(q_sub.T)
        self.rho = rho[P]
        self.mask = None
        self.nr = R.size
        own = self.a @ pi[P]
        if R.size:
            own = own - self.qt @ mu[R]
        self.fixed = g[V] - own
        out = np.where(in_v, -np.inf, g)
        kk = min(k, self.n)
        ids = (
            np.argpartition(-out, kk - 1)[:kk]
            if 0 < kk < self.n
            else np.flatnonzero(np.isfinite(out))
        )
        ids = ids[out[ids] > 0]
        self.out_ids, self.out_val = ids.astype(np.int64), out[ids]
        rest_p = np.ones(rho.size, dtype=bool)
        rest_p[P] = False
        rest_r = np.ones(mu.size, dtype=bool)
        rest_r[R] = False
        self.const = float((rho[rest_p] - pi[rest_p]).sum() + mu[rest_r].sum())

    def take(self, pi, mu):
        if self.P is None:
            return pi, mu
        return pi[self.P], mu[self.R]

    def put(self, pi, mu, piP, muR):
        if self.P is None:
            return piP, muR
        pi, mu = pi.copy(), mu.copy()
        pi[self.P], mu[self.R] = piP, muR
        return pi, mu

    def evaluate(self, piP, muR):
        """(L, top positions in [g_V, outside], k-th largest positive g or 0, g_V)."""
        gV = self.a @ piP
        if muR.size:
            gV = gV - self.qt @ muR
        if self.fixed is not None:
            gV = gV + self.fixed
        if self.mask is not None:
            gV = np.where(self.mask, gV, -np.inf)
        comb = np.concatenate([gV, self.out_val]) if self.out_val.size else gV
        size, k = comb.size, self.k
        if 0 < k < size:
            top = np.argpartition(comb, size - k)[size - k :]
        else:
            top = np.arange(size) if k else np.zeros(0, np.int64)
        top = top[comb[top] > 0]
        m = float(comb[top].min()) if top.size == k and k > 0 else 0.0
        value = (
            self.const + float((self.rho - piP).sum()) + float(muR.sum()) + float(comb[top].sum())
        )
        self.last_g = gV
        return value, top, m, gV

    def gradient(self, piP, muR, top):
        """Projected subgradient of L in (pi_P, mu_R) at the top set ``top``."""
        mine = top[top < (self.V.size if self.V is not None else self.n)]
        if mine.size:
            grad_pi = np.bincount(self.a[mine].indices, minlength=piP.size) - 1.0
        else:
            grad_pi = -np.ones_like(piP)
        grad_pi = np.where(
            ((piP <= 0.0) & (grad_pi > 0)) | ((piP >= self.rho) & (grad_pi < 0)), 0.0, grad_pi
        )
        if muR.size:
            grad_mu = 1.0 - (
                np.bincount(self.qt[mine].indices, minlength=muR.size) if mine.size else 0.0
            )
            grad_mu = np.where((muR <= 0.0) & (grad_mu > 0), 0.0, grad_mu)
        else:
            grad_mu = muR
        return grad_pi, grad_mu

    def g_full(self, gV, g=None):
        """g on every site: ``g`` (the values outside V) with V's part replaced by ``gV``."""
        if self.V is None:
            return gV
        out = g.copy()
        out[self.V] = gV
        return out

    def sites_of(self, top):
        """Site indices of top positions."""
        if self.V is None:
            return top
        nv = self.V.size
        inside = top[top < nv]
        return np.concatenate([self.V[inside], self.out_ids[top[top >= nv] - nv]])


def _first_distinct_rows(m: sp.csr_array) -> np.ndarray:
    """Indices of the rows of a canonical CSR matrix whose index set has not occurred before."""
    sizes = np.diff(m.indptr)
    keep = []
    for size in np.unique(sizes).tolist():
        rows = np.flatnonzero(sizes == size)
        if size == 0:
            continue
        block = m.indices[m.indptr[rows][:, None] + np.arange(size)]
        _, first = np.unique(block, axis=0, return_index=True)
        keep.append(rows[first])
    return np.sort(np.concatenate(keep)) if keep else np.zeros(0, dtype=np.int64)


#: :func:`decomposed_bound` searches lambda in this range, times the k-th largest marginal gain
#: to the incumbent (the budget's multiplier sits near the value of the last drone).
LAMBDA_RANGE = (0.9, 1.3)


@dataclass
class DecomposedBound:
    r"""A certified upper bound on max-k-cover from :func:`decomposed_bound`.

    Attributes
    ----------
    bound : float
        :math:`k\lambda + \sum_c L_c(\lambda)`: an upper bound on the optimum.
    lam : float
        The budget multiplier :math:`\lambda` of ``bound``.
    lam_min : float
        Sites with :math:`B(v) \le` ``lam_min`` were left out (valid for every :math:`\lambda \ge`
        ``lam_min``).
    components, sites, points, rows : int
        Size of the decomposition.
    iterations : int
    seconds : float
    placement, value : list of int, float
        The best k-placement met (the incumbent, or a Lagrangian heuristic's: the sites in
        decreasing :math:`g_v` at each trial's multipliers, taken while compatible) and its value.
    site_bound : ndarray
        :math:`U_v`, an upper bound on every placement that contains site v: forcing
        :math:`z_v = 1` costs its component :math:`(\lambda - g_v)^+`, so
        :math:`U_v = \text{bound} - (\lambda - g_v)^+`; a site left out (:math:`B(v) \le
        \lambda_{min}`) adds at most :math:`B(v) - \lambda`. ``-inf`` for ineligible sites.
    """

    bound: float
    lam: float
    lam_min: float
    components: int
    sites: int
    points: int
    rows: int
    iterations: int
    seconds: float
    placement: list = field(default_factory=list)
    value: float = 0.0
    site_bound: np.ndarray | None = None


def decomposed_bound(
    coverage,
    weights,
    k: int,
    sites: Sequence[int] = (),
    *,
    eligible=None,
    conflicts=None,
    cliques=None,
    lam_min: float | None = None,
    lam_hi: float | None = None,
    lam_trials: int = 8,
    iterations: int = 800,
    deadline: float | None = None,
    time_budget: float | None = None,
) -> DecomposedBound:
    r"""Certified upper bound on max cover by dualising the budget and splitting what is left.

    For any :math:`\lambda \ge 0`, :math:`\mathrm{OPT} \le k\lambda + \max_S\,[f(S) - \lambda|S|]`
    over the conflict-free S of any size. A site with :math:`B(v) = \sum_{w\in S(v)}\rho_w \le
    \lambda` never helps that inner maximum, so only the sites with :math:`B(v) >
    \lambda_{min}` (for all :math:`\lambda \ge \lambda_{min}`) take part, and they fall apart
    into components that share no point and no conflict: the inner maximum is the sum of the
    components' maxima. Each component c is bounded by its own Lagrangian (cover rows with
    :math:`0\le\pi_w\le\rho_w`, clique and conflict rows restricted to c with
    :math:`\mu_q\ge 0`),

    .. math:: L_c = \sum_{w\in P_c}(\rho_w-\pi_w) + \sum_{q\in R_c}\mu_q
              + \sum_{v\in c}\bigl(g_v-\lambda\bigr)^+,\qquad g = A\pi - Q^\top\mu,

    lowered by projected subgradient steps with a Polyak step *per component* (towards the
    value of the incumbent's sites in c, lifted by a Lagrangian heuristic), keeping each
    component's best multipliers apart. :math:`\lambda` is chosen by a golden-section search
    (the bound is convex in it; ``lam_trials`` trials between ``lam_min`` and ``lam_hi``, each
    warm-started from the best trial's multipliers). The infimum is the same LP bound as
    :func:`lagrangian_bound`'s; it gets there in far fewer steps on large instances, where one
    global step size has to serve thousands of unrelated regions, and a step costs only the
    sites above :math:`\lambda_{min}`. After each trial the sites in decreasing :math:`g_v`
    are taken while compatible (up to k): the best such placement is returned too.

    Parameters
    ----------
    sites : list of int
        An incumbent placement: it seeds :math:`\pi` and the Polyak targets.
    lam_min, lam_hi : float, optional
        The range of the search on :math:`\lambda`; default :data:`LAMBDA_RANGE` times the k-th
        largest marginal gain to ``sites``. Any range gives a valid bound; sites with
        :math:`B(v) \le` ``lam_min`` are left out.
    lam_trials : int
        Trials of the search on :math:`\lambda`.
    iterations : int
        Subgradient steps (deterministic for given data and ``iterations``).
    deadline, time_budget : float, optional
        Stop at ``time.perf_counter() >= deadline`` or after ``time_budget`` seconds; the bound
        held then is returned (valid).
    """
    from scipy.sparse.csgraph import connected_components

    t0 = time.perf_counter()
    data = coverage_data(coverage, weights, eligible=eligible, conflicts=conflicts, cliques=cliques)

    def late() -> bool:
        now = time.perf_counter()
        return (deadline is not None and now >= deadline) or (
            time_budget is not None and now - t0 > time_budget
        )

    a = data.eligible_coverage
    if a.dtype != np.float64:
        a = sp.csr_array(a, dtype=float)
    rho = data.weights.astype(float)
    elig = data.eligible
    k = max(min(int(k), int(elig.sum())), 0)
    S = np.asarray(sorted({int(v) for v in sites}), dtype=np.int64)
    if late():  # no time even for the setup: the trivial bound (every placement <= total weight)
        total_w = float(rho.sum())
        return DecomposedBound(
            total_w,
            0.0,
            0.0,
            0,
            0,
            0,
            0,
            0,
            time.perf_counter() - t0,
            [int(v) for v in S],
            data.covered_weight(S),
            np.where(elig, total_w, -np.inf),
        )
    covered = data.covered(S)
    bsite = np.where(elig, data.site_weight, -np.inf)
    if lam_min is None:
        gains = np.where(elig, a @ np.where(covered, 0.0, rho), -np.inf)
        gains[S] = -np.inf
        kk = min(max(k, 1), gains.size)
        kth = float(np.partition(gains, gains.size - kk)[gains.size - kk]) if gains.size else 0.0
        lam_min = LAMBDA_RANGE[0] * max(kth, 0.0)
        if lam_hi is None:
            lam_hi = LAMBDA_RANGE[1] * max(kth, 0.0)
    lam_min = float(max(lam_min, 0.0))
    keep = np.flatnonzero(bsite > lam_min)
    ns = keep.size
    if ns == 0 or k == 0:
        bound0 = k * lam_min
        u0 = np.where(elig, bound0 - np.maximum(lam_min - bsite, 0.0), -np.inf)
        return DecomposedBound(
            bound0,
            lam_min,
            lam_min,
            0,
            0,
            0,
            0,
            0,
            time.perf_counter() - t0,
            [int(v) for v in S],
            float(rho[covered].sum()),
            u0,
        )
    pos = -np.ones(data.n_sites, dtype=np.int64)
    pos[keep] = np.arange(ns)
    rows = sp.csr_array(a[keep])
    P = np.unique(rows.indices)
    As = sp.csr_array(
        (rows.data, np.searchsorted(P, rows.indices), rows.indptr), shape=(ns, P.size)
    )
    # the clique rows restricted to the kept sites (a row keeps its meaning on a subset), and the
    # conflicting pairs among the kept sites that no such row implies
    blocks = []
    if data.cliques is not None:
        q = data.clique_rows()
        inside = pos[q.indices] >= 0
        row_of = np.repeat(np.arange(q.shape[0]), np.diff(q.indptr))
        counts = np.bincount(row_of[inside], minlength=q.shape[0])
        use = inside & (counts[row_of] >= 2)
        r_keep, r_new = np.unique(row_of[use], return_inverse=True)
        qk = sp.csr_array(
            (np.ones(int(use.sum())), (r_new, pos[q.indices[use]])), shape=(r_keep.size, ns)
        )
        qk.sum_duplicates()
        qk = sp.csr_array(qk[_first_distinct_rows(qk)]) if qk.shape[0] else qk
        blocks.append(qk)
    if data.conflicts is not None:
        c = sp.csr_array(data.conflicts[keep])
        cm = pos[c.indices] >= 0
        rr = np.repeat(np.arange(ns), np.diff(c.indptr))[cm]
        cc = pos[c.indices[cm]]
        up = rr < cc
        rr, cc = rr[up], cc[up]
        if blocks and blocks[0].shape[0] and rr.size:
            qq = sp.csr_array(blocks[0].T @ blocks[0])
            implied = np.asarray(qq[rr, cc]).reshape(-1) > 0
            rr, cc = rr[~implied], cc[~implied]
        if rr.size:
            pr = np.repeat(np.arange(rr.size), 2)
            blocks.append(
                sp.csr_array(
                    (np.ones(2 * rr.size), (pr, np.column_stack([rr, cc]).reshape(-1))),
                    shape=(rr.size, ns),
                )
            )
    Qs = sp.csr_array(sp.vstack(blocks, format="csr")) if blocks else sp.csr_array((0, ns))
    QsT = sp.csr_array(Qs.T)
    # components: sites joined by a shared point, a conflict or a common row
    links = [sp.csr_array((np.ones(As.nnz), As.indices, As.indptr), shape=(ns, P.size))]
    graph = sp.bmat([[None, links[0]], [links[0].T, None]], format="csr")
    if data.conflicts is not None:
        c = sp.csr_array(data.conflicts[keep])
        cm = pos[c.indices] >= 0
        rr = np.repeat(np.arange(ns), np.diff(c.indptr))[cm]
        cc = pos[c.indices[cm]]
        extra = sp.csr_array((np.ones(rr.size), (rr, cc)), shape=(ns + P.size, ns + P.size))
        graph = graph + extra
    if Qs.shape[0]:
        first = np.repeat(Qs.indices[Qs.indptr[:-1]], np.diff(Qs.indptr))
        extra = sp.csr_array(
            (np.ones(Qs.nnz), (first, Qs.indices)), shape=(ns + P.size, ns + P.size)
        )
        graph = graph + extra
    n_comp, label = connected_components(graph, directed=False)
    lab_s, lab_p = label[:ns], label[ns:]
    lab_r = lab_s[Qs.indices[Qs.indptr[:-1]]] if Qs.shape[0] else np.zeros(0, dtype=np.int64)
    rho_p = rho[P]
    pi = np.where(covered[P], 0.0, rho_p)
    mu = np.zeros(Qs.shape[0])
    # Polyak targets: the incumbent's sites of each component (a feasible inner value), or 0
    s_in = pos[S[pos[S] >= 0]] if S.size else np.zeros(0, np.int64)

    def inner_values(local: np.ndarray, lam: float) -> np.ndarray:
        cov_p = np.zeros(P.size, dtype=bool)
        if local.size:
            cov_p[As[local].indices] = True
        val = np.bincount(lab_p, weights=np.where(cov_p, rho_p, 0.0), minlength=n_comp)
        return val - lam * np.bincount(lab_s[local], minlength=n_comp)

    def evaluate(pi, mu, lam):
        g = As @ pi
        if mu.size:
            g = g - QsT @ mu
        part = np.bincount(lab_p, weights=rho_p - pi, minlength=n_comp)
        if mu.size:
            part += np.bincount(lab_r, weights=mu, minlength=n_comp)
        part += np.bincount(lab_s, weights=np.maximum(g - lam, 0.0), minlength=n_comp)
        return part, g

    def best_lam(g) -> float:
        if ns <= k:
            return lam_min
        return max(lam_min, float(np.partition(g, ns - k)[ns - k]))

    counter = {"done": 0}
    total = max(int(iterations), 0)

    def run(lam: float, pi, mu, steps: int):
        """Per-component subgradient at a fixed lambda: (bound, best pi, best mu)."""
        part, g = evaluate(pi, mu, lam)
        best_part, best_pi, best_mu = part.copy(), pi.copy(), mu.copy()
        target = np.maximum(inner_values(s_in, lam), 0.0)
        scale = np.ones(n_comp)
        stall = np.zeros(n_comp, dtype=np.int64)
        for it in range(1, steps + 1):
            if counter["done"] >= total or late():
                break
            counter["done"] += 1
            top = np.flatnonzero(g > lam)
            grad_pi = (np.bincount(As[top].indices, minlength=P.size) if top.size else 0.0) - 1.0
            grad_pi = np.where(
                ((pi <= 0.0) & (grad_pi > 0)) | ((pi >= rho_p) & (grad_pi < 0)), 0.0, grad_pi
            )
            norm2 = np.bincount(lab_p, weights=grad_pi * grad_pi, minlength=n_comp)
            if mu.size:
                grad_mu = 1.0 - (
                    np.bincount(QsT[top].indices, minlength=mu.size) if top.size else 0.0
                )
                grad_mu = np.where((mu <= 0.0) & (grad_mu > 0), 0.0, grad_mu)
                norm2 += np.bincount(lab_r, weights=grad_mu * grad_mu, minlength=n_comp)
            else:
                grad_mu = mu
            with np.errstate(divide="ignore", invalid="ignore"):
                step = np.where(norm2 > 0, scale * np.maximum(part - target, 1e-12) / norm2, 0.0)
            pi = np.clip(pi - step[lab_p] * grad_pi, 0.0, rho_p)
            if mu.size:
                mu = np.maximum(mu - step[lab_r] * grad_mu, 0.0)
            part, g = evaluate(pi, mu, lam)
            better = part < best_part - 1e-12 * np.maximum(1.0, np.abs(best_part))
            if better.any():
                best_part = np.where(better, part, best_part)
                mp = better[lab_p]
                best_pi[mp] = pi[mp]
                if mu.size:
                    mr = better[lab_r]
                    best_mu[mr] = mu[mr]
            stall = np.where(better, 0, stall + 1)
            halve = stall >= STALL_STEPS
            scale = np.where(halve, scale / 2.0, scale)
            stall = np.where(halve, 0, stall)
            if it % 10 == 0:  # a Lagrangian heuristic per component lifts the targets
                order = top[np.argsort(-g[top], kind="stable")]
                trial = _greedy_repair(data, keep[order], ns) if order.size else []
                target = np.maximum(
                    target, inner_values(pos[np.asarray(trial, dtype=np.int64)], lam)
                )
            if np.all(best_part - target <= 1e-9 * np.maximum(1.0, np.abs(best_part))) or np.all(
                scale < 1e-4
            ):
                break
        return k * lam + float(best_part.sum()), best_pi, best_mu

    # golden-section search on lambda (the bound is convex in lambda), each trial warm-started
    # from the multipliers of the best trial so far
    lo, hi = (
        lam_min,
        max(
            lam_hi if lam_hi is not None else lam_min * LAMBDA_RANGE[1] / LAMBDA_RANGE[0],
            lam_min * 1.0001 + 1e-9,
        ),
    )
    phi = (math.sqrt(5.0) - 1.0) / 2.0
    trials = max(int(lam_trials), 1)
    per = max(total // (trials + 1), 1)
    first = max(total - per * trials, per)
    best_total, best_lam_value = math.inf, lo
    state = (pi, mu)

    rest = np.setdiff1d(np.flatnonzero(elig), keep)
    rest = rest[np.argsort(-bsite[rest], kind="stable")][: max(4 * k, 64)]
    primal = {"sites": [int(v) for v in S], "value": float(rho[covered].sum())}

    def heuristic(bp, bm, lam):
        g = evaluate(bp, bm, lam)[1]
        order = keep[np.argsort(-g, kind="stable")]
        trial = _greedy_repair(data, np.concatenate([order, rest]), k)
        val = data.covered_weight(trial)
        if val > primal["value"] and len(trial) <= k:
            primal.update(sites=trial, value=val)

    def at(lam: float, steps: int) -> float:
        nonlocal best_total, best_lam_value, state
        value, bp, bm = run(lam, state[0].copy(), state[1].copy(), steps)
        heuristic(bp, bm, lam)
        if value < best_total:
            best_total, best_lam_value, state = value, lam, (bp, bm)
        return value

    x1, x2 = hi - phi * (hi - lo), lo + phi * (hi - lo)
    f1 = at(x1, first)
    f2 = at(x2, per)
    for _ in range(trials - 2):
        if counter["done"] >= total or late():
            break
        if f1 <= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - phi * (hi - lo)
            f1 = at(x1, per)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + phi * (hi - lo)
            f2 = at(x2, per)
    done = counter["done"]
    g_best = evaluate(state[0], state[1], best_lam_value)[1]
    site_bound = np.where(elig, best_total - np.maximum(best_lam_value - bsite, 0.0), -np.inf)
    site_bound[keep] = best_total - np.maximum(best_lam_value - g_best, 0.0)
    return DecomposedBound(
        float(best_total),
        float(best_lam_value),
        lam_min,
        int(n_comp),
        int(ns),
        int(P.size),
        int(Qs.shape[0]),
        done,
        time.perf_counter() - t0,
        sorted(primal["sites"]),
        float(primal["value"]),
        site_bound,
    )
