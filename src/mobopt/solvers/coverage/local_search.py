"""1-swap local search on a max-cover placement, conflicts respected (:mod:`mobopt.solvers.coverage`).

It improves the incumbents of the greedy and of the Lagrangian bounds
(:mod:`mobopt.solvers.coverage.lagrangian`) before the site fixing of
:mod:`mobopt.solvers.coverage.reduction`; it proves nothing itself.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from mobopt.core.lazy import lazy_import
from mobopt.instances.coverage_data import CoverageData, coverage_data

sp = lazy_import("scipy.sparse")

__all__ = ["swap_local_search"]


def _point_sites(data: CoverageData) -> sp.csr_array:
    """Boolean (n_points, n_sites) CSR: the sites (eligible or not) covering each point. Index
    arrays only (one byte of data per entry), a fraction of ``sites_of_point``'s float copy."""
    cov = data.coverage
    t = sp.csr_array(
        sp.csr_array((np.ones(cov.nnz, dtype=bool), cov.indices, cov.indptr), shape=cov.shape).T
    )
    t.sort_indices()
    return t


def swap_local_search(
    coverage,
    weights,
    sites: Sequence[int],
    *,
    conflicts=None,
    eligible=None,
    max_passes: int = 10,
    time_budget: float | None = None,
    deadline: float | None = None,
) -> tuple[list[int], float, int]:
    r"""Best-improvement 1-swap local search on a max-cover placement (conflicts respected).

    For each chosen site s in turn, the site v of largest marginal gain for
    :math:`S\setminus\{s\}` among the eligible sites compatible with the others (ties to the
    lowest index) replaces s when it gains strictly more than s alone covers. Passes repeat until
    none improves, ``max_passes`` is reached, ``time_budget`` seconds have passed or
    ``time.perf_counter()`` reaches ``deadline`` (checked before each swap attempt). The covered
    weight never decreases and the number of sites never changes; there is no guarantee beyond
    that.

    Returns ``(sites, covered weight, swaps)``.

    Notes
    -----
    The marginal gains of every site are computed once; removing s changes them only for the
    sites that cover a point s alone covered, and a swap only for the sites around s and its
    replacement, so only those rows are recomputed (as the same row sums, bit for bit). The best
    of the untouched sites comes from one sorted order, refreshed when many entries have gone
    stale. A pass costs :math:`O(k\,d^2)` for sites covering d points, plus the sort, instead of
    the :math:`O(k\,\mathrm{nnz}(A))` of recomputing every gain for every s (same result).
    """
    data = coverage_data(coverage, weights, conflicts=conflicts, eligible=eligible)
    a = data.eligible_coverage
    if a.dtype != np.float64:
        a = sp.csr_array(a, dtype=float)
    sop = data.shared_cache("point_sites", _point_sites, conflicts=False)
    w = data.weights.astype(float)
    n = data.n_sites
    S = [int(v) for v in sites]
    ind, ptr = data.coverage.indices, data.coverage.indptr
    count = np.zeros(data.n_points, dtype=np.int64)
    for v in S:
        count[ind[ptr[v] : ptr[v + 1]]] += 1
    blocked = np.zeros(n, dtype=np.int64)
    conf = data.conflicts
    elig = data.eligible

    def clash(v: int) -> np.ndarray:
        if conf is None:
            return np.zeros(0, dtype=np.int64)
        return conf.indices[conf.indptr[v] : conf.indptr[v + 1]]

    def points(v: int) -> np.ndarray:
        return ind[ptr[v] : ptr[v + 1]]

    for v in S:
        blocked[clash(v)] += 1
    residual = np.where(count == 0, w, 0.0)
    gains = a @ residual
    in_s = np.zeros(n, dtype=bool)
    in_s[S] = True
    dirty = np.zeros(n, dtype=bool)
    order = np.zeros(0, dtype=np.int64)
    n_dirty = 0

    full_order = {"value": False}

    def resort(everything: bool = False):
        """The available sites by decreasing gain (ties: lower index first); only the first
        few thousand unless ``everything`` (the scan fell off the end of a partial order)."""
        nonlocal order, n_dirty, dirty_list
        ok = np.flatnonzero((blocked == 0) & elig & ~in_s)
        head = max(4096, 8 * len(S))
        if not everything and ok.size > 2 * head:
            gk = gains[ok]
            cut = np.partition(gk, gk.size - head)[gk.size - head]
            ok = ok[gk >= cut]  # every site tied with the cut is kept: the order stays exact
            full_order["value"] = False
        else:
            full_order["value"] = True
        order = ok[np.argsort(-gains[ok], kind="stable")]
        dirty[:] = False
        n_dirty = 0
        dirty_list = np.zeros(0, dtype=np.int64)

    a_ind, a_ptr = a.indices, a.indptr
    s_ind, s_ptr = sop.indices, sop.indptr

    def gather(ind_, ptr_, rows: np.ndarray):
        starts, ends = ptr_[rows], ptr_[rows + 1]
        lens = ends - starts
        out_ptr = np.zeros(rows.size + 1, dtype=np.int64)
        np.cumsum(lens, out=out_ptr[1:])
        idx = np.repeat(starts - out_ptr[:-1], lens) + np.arange(out_ptr[-1])
        return ind_[idx], out_ptr

    def row_gains(rows: np.ndarray) -> np.ndarray:
        """(a @ residual)[rows]: the same sequential row sums as the full product."""
        idx, rp = gather(a_ind, a_ptr, rows)
        sub = sp.csr_array((np.ones(idx.size), idx, rp), shape=(rows.size, a.shape[1]))
        return sub @ residual

    def clean_best(skip: np.ndarray) -> int:
        """The first site of ``order`` neither stale nor in ``skip`` (a mask; -1 if none)."""
        at, width = 0, 64
        while at < order.size:
            part = order[at : at + width]
            hit = np.flatnonzero(~(dirty[part] | skip[part]))
            if hit.size:
                return int(part[hit[0]])
            at, width = at + width, width * 2
        if not full_order["value"]:  # a partial order ran out: sort everything and scan again
            nonlocal dirty_list
            resort(everything=True)
            # the skipped sites may change availability when s comes back: keep them exact
            loc = np.flatnonzero(skip)
            dirty[loc] = True
            dirty_list = loc.astype(np.int64)
            return clean_best(skip)
        return -1

    def sites_covering(pts: np.ndarray) -> np.ndarray:
        return np.unique(gather(s_ind, s_ptr, pts)[0]) if pts.size else np.zeros(0, dtype=np.int64)

    dirty_list = np.zeros(0, dtype=np.int64)
    resort()
    swaps = 0
    flag = np.zeros(n, dtype=bool)  # scratch mask, all False between uses
    t0 = time.perf_counter()
    for _ in range(max(int(max_passes), 0)):
        improved = False
        for i, s in enumerate(list(S)):
            now = time.perf_counter()
            if (time_budget is not None and now - t0 > time_budget) or (
                deadline is not None and now >= deadline
            ):
                break
            own = points(s)
            count[own] -= 1
            blocked[clash(s)] -= 1
            freed = own[count[own] == 0]
            residual[freed] = w[freed]
            loss = float(residual[own].sum())
            near = sites_covering(freed)
            g_near = row_gains(near) if near.size else np.zeros(0)
            # exact candidates: the sites whose gain or availability differs from the sorted
            # order (near s, unblocked by its removal, or touched by an earlier swap)
            local = np.union1d(near, clash(s))
            g_local = gains[local]
            if near.size:
                g_local[np.searchsorted(local, near)] = g_near
            flag[local] = True
            rest = dirty_list[~flag[dirty_list]] if dirty_list.size else dirty_list
            exact = np.concatenate([local, rest])
            g_exact = np.concatenate([g_local, gains[rest]])
            ok = (blocked[exact] == 0) & elig[exact] & ~in_s[exact]
            cand, g_cand = exact[ok], g_exact[ok]
            other = clean_best(flag)
            flag[local] = False
            if other >= 0:
                cand, g_cand = np.append(cand, other), np.append(g_cand, gains[other])
            v = s
            if cand.size:
                top = g_cand.max()
                v_best = int(cand[g_cand == top].min())
                if top > loss + 1e-12 * max(1.0, loss):
                    v = v_best
            if v != s:
                S[i] = v
                swaps += 1
                improved = True
                in_s[s], in_s[v] = False, True
                count[points(v)] += 1
                blocked[clash(v)] += 1
                residual[points(v)] = 0.0
                changed = sites_covering(np.union1d(freed, points(v)))
                if changed.size:
                    gains[changed] = row_gains(changed)
                stale = np.unique(
                    np.concatenate([changed, clash(s), clash(v), [s, v]]).astype(np.int64)
                )
                stale = stale[~dirty[stale]]
                n_dirty += int(stale.size)
                dirty[stale] = True
                dirty_list = np.concatenate([dirty_list, stale])
            else:
                count[own] += 1
                blocked[clash(s)] += 1
                residual[freed] = 0.0
            if n_dirty > 20_000:
                resort()
        if not improved:
            break
    return S, float(w[count > 0].sum()), swaps
