r"""Validated coverage data shared by every covering problem (the drone problems, set cover,
max cover): a sparse 0/1 coverage matrix with point weights, and optional conflicts, cliques,
eligibility and costs.

* ``coverage`` -- ``scipy.sparse.csr_array`` of shape ``(n_sites, n_points)``; entry ``(v, w)`` is
  non-zero when site ``v`` covers point ``w`` (any non-zero counts as 1);
* ``weights`` -- ``(n_points,)`` array of point weights :math:`\rho_w \ge 0`;
* ``conflicts`` -- optional symmetric boolean ``(n_sites, n_sites)`` matrix, True where two sites may
  not both be chosen (the diagonal is ignored);
* ``cliques`` -- optional ``(n_cliques, n_sites)`` boolean matrix, each row a set of sites that are
  pairwise in conflict, giving the valid tightening :math:`\sum_{v\in Q} z_v \le 1`;
* ``eligible`` -- optional boolean ``(n_sites,)`` mask (ineligible sites are fixed to 0);
* ``costs`` -- optional ``(n_sites,)`` site costs (default 1).

:func:`coverage_data` validates and normalises these arrays once; the model builders of
:mod:`mobopt.models.coverage` and the solvers of :mod:`mobopt.solvers.coverage` share it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from mobopt.core.lazy import lazy_import

sp = lazy_import("scipy.sparse")


__all__ = ["CoverageData", "coverage_data", "TARGET_RTOL"]

#: Relative tolerance (times the total weight) with which a coverage target counts as reached.
TARGET_RTOL = 1e-9


def _as_csr(matrix: Any, shape: tuple[int, int] | None, name: str) -> sp.csr_array:
    if (
        sp.issparse(matrix)
        and matrix.format == "csr"
        and matrix.dtype == np.float64
        and matrix.has_canonical_format
        and (shape is None or matrix.shape == shape)
        and bool(np.all(matrix.data == 1.0))
    ):
        return sp.csr_array(matrix)  # already normalised: shared, never modified
    if sp.issparse(matrix):
        a = sp.csr_array(matrix)
    else:
        arr = np.asarray(matrix)
        if arr.ndim != 2:
            raise ValueError(f"{name} must be a 2-D matrix, got shape {arr.shape}")
        a = sp.csr_array(arr)
    if shape is not None and a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
    a = a.copy()
    a.sum_duplicates()
    if a.data.dtype.kind in "fc" and not np.all(np.isfinite(a.data)):
        raise ValueError(f"{name} has non-finite entries")
    a.data = (a.data != 0).astype(np.float64)
    a.eliminate_zeros()
    a.sort_indices()
    return a


def _vector(values: Any, n: int, name: str, default: float) -> np.ndarray:
    if values is None:
        return np.full(n, float(default))
    arr = np.asarray(values, dtype=float).reshape(-1)
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {np.shape(values)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    if np.any(arr < 0):
        raise ValueError(f"{name} must be >= 0")
    return arr


@dataclass(frozen=True, eq=False)
class CoverageData:
    """Validated, normalised coverage arrays (see the module docstring for the conventions).

    Attributes
    ----------
    coverage : csr_array, float64, shape (n_sites, n_points)
        Canonical (sorted, no duplicates), every stored entry equal to 1.0.
    weights : ndarray (n_points,)
    eligible : ndarray of bool (n_sites,)
    costs : ndarray (n_sites,)
    conflicts : csr_array of bool or None
        Symmetric, zero diagonal.
    cliques : csr_array of bool or None
    """

    coverage: sp.csr_array
    weights: np.ndarray
    eligible: np.ndarray
    costs: np.ndarray
    conflicts: sp.csr_array | None = None
    cliques: sp.csr_array | None = None

    @property
    def n_sites(self) -> int:
        return self.coverage.shape[0]

    @property
    def n_points(self) -> int:
        return self.coverage.shape[1]

    def _owner(self, *, conflicts: bool = False) -> CoverageData | None:
        """The object whose weight-independent caches this one shares (set by
        :meth:`mobopt.instances.drones.DroneInstance.coverage_for`): the same coverage and
        eligibility (and, with ``conflicts``, the same conflicts and cliques), other weights."""
        owner = self.__dict__.get("_cache_owner")
        if (
            owner is None
            or owner is self
            or owner.coverage is not self.coverage
            or owner.eligible is not self.eligible
        ):
            return None
        if conflicts and (
            owner.conflicts is not self.conflicts or owner.cliques is not self.cliques
        ):
            return None
        return owner

    @cached_property
    def eligible_coverage(self) -> sp.csr_array:
        """``coverage`` with the rows of ineligible sites emptied."""
        owner = self._owner()
        if owner is not None:
            return owner.eligible_coverage
        if self.eligible.all():
            return self.coverage
        return sp.csr_array(sp.diags_array(self.eligible.astype(float)) @ self.coverage)

    @cached_property
    def sites_of_point(self) -> sp.csr_array:
        """Transposed eligible coverage, CSR ``(n_points, n_sites)``: the sites covering each point."""
        owner = self._owner()
        if owner is not None:
            return owner.sites_of_point
        t = sp.csr_array(self.eligible_coverage.T)
        t.sort_indices()
        return t

    @cached_property
    def coverable(self) -> np.ndarray:
        """Boolean ``(n_points,)``: covered by at least one eligible site."""
        return np.diff(self.sites_of_point.indptr) > 0

    def shared_cache(self, name: str, make, *, conflicts: bool = True):
        """``make(self)`` computed once per coverage structure: kept on the owner shared by
        every weighting of the same arrays (or on this object), for weight-independent data
        such as the Lagrangian conflict rows of :mod:`mobopt.solvers.coverage`."""
        holder = self._owner(conflicts=conflicts) or self
        cache = holder.__dict__.setdefault("_shared", {})
        if name not in cache:
            cache[name] = make(holder)
        return cache[name]

    @cached_property
    def site_weight(self) -> np.ndarray:
        r""":math:`B(v)=\sum_{w\in S(v)}\rho_w` for every site (0 for ineligible ones)."""
        return self.eligible_coverage @ self.weights

    def conflict_pairs(
        self, *, prune_with_cliques: bool = True, prune_limit: int = 50_000_000
    ) -> np.ndarray:
        """Conflicting pairs ``(u, v)``, ``u < v``, both eligible, as an ``(n_pairs, 2)`` array.

        With ``prune_with_cliques`` a pair lying inside one clique row is left out (the clique row
        implies it) unless the clique products would hold more than ``prune_limit`` entries.
        """
        if self.conflicts is None:
            return np.zeros((0, 2), dtype=np.int64)
        c = sp.triu(self.conflicts, k=1, format="coo")
        u, v = c.row.astype(np.int64), c.col.astype(np.int64)
        keep = self.eligible[u] & self.eligible[v]
        u, v = u[keep], v[keep]
        if prune_with_cliques and self.cliques is not None and u.size:
            q = self.clique_rows()
            if q.shape[0] and int((np.diff(q.indptr).astype(np.int64) ** 2).sum()) <= prune_limit:
                qq = sp.csr_array(q.T.astype(np.int32) @ q.astype(np.int32))
                implied = np.asarray(qq[u, v]).reshape(-1) > 0
                u, v = u[~implied], v[~implied]
        return np.column_stack([u, v])

    def clique_rows(self) -> sp.csr_array:
        """Clique rows restricted to eligible sites, keeping only rows with >= 2 sites."""
        if self.cliques is None:
            return sp.csr_array((0, self.n_sites), dtype=bool)
        q = self.cliques
        if not self.eligible.all():
            q = sp.csr_array(q @ sp.diags_array(self.eligible.astype(float)))
            q.eliminate_zeros()
        sizes = np.diff(q.indptr)
        q = q[np.flatnonzero(sizes >= 2)]
        return sp.csr_array(q, dtype=bool)

    def covered(self, sites) -> np.ndarray:
        """Boolean ``(n_points,)``: points covered by at least one of ``sites`` (any sites)."""
        sites = np.asarray(sites, dtype=np.int64).reshape(-1)
        mask = np.zeros(self.n_points, dtype=bool)
        if sites.size:
            mask[self.coverage[sites].indices] = True
        return mask

    def covered_weight(self, sites) -> float:
        """Total weight of the points covered by ``sites``."""
        return float(self.weights[self.covered(sites)].sum())


def _symmetric_bool(m: Any, n: int) -> bool:
    """True for a boolean canonical CSR ``(n, n)`` matrix that is symmetric with an empty diagonal
    and only True entries (what :class:`~mobopt.instances.drones.DroneInstance` builds): it can
    be used as it is, without the copy through ``m + m.T``."""
    if not (
        sp.issparse(m)
        and m.format == "csr"
        and m.dtype == np.bool_
        and m.shape == (n, n)
        and m.has_canonical_format
        and bool(m.data.all())
    ):
        return False
    if m.diagonal().any():
        return False
    t = sp.csr_array(m.T)
    t.sort_indices()
    return (
        t.nnz == m.nnz
        and np.array_equal(t.indptr, m.indptr)
        and np.array_equal(t.indices, m.indices)
    )


def coverage_data(
    coverage, weights, *, conflicts=None, cliques=None, eligible=None, costs=None
) -> CoverageData:
    """Validate and normalise the coverage arrays (``ValueError`` on bad shapes or values)."""
    if isinstance(coverage, CoverageData):
        return coverage
    a = _as_csr(coverage, None, "coverage")
    n_sites, n_points = a.shape
    w = _vector(weights, n_points, "weights", 1.0)
    if eligible is None:
        elig = np.ones(n_sites, dtype=bool)
    else:
        elig = np.asarray(eligible).reshape(-1)
        if elig.shape != (n_sites,):
            raise ValueError(f"eligible must have shape ({n_sites},), got {np.shape(eligible)}")
        elig = elig.astype(bool)
    c = _vector(costs, n_sites, "costs", 1.0)
    conf = None
    if conflicts is not None and _symmetric_bool(conflicts, n_sites):
        conf = sp.csr_array(conflicts)  # already symmetric, canonical, no diagonal: shared
    elif conflicts is not None:
        m = _as_csr(conflicts, (n_sites, n_sites), "conflicts")
        sym = sp.coo_array(m + m.T)
        off = sym.row != sym.col
        m = sp.csr_array(
            (np.ones(int(off.sum()), dtype=bool), (sym.row[off], sym.col[off])),
            shape=(n_sites, n_sites),
        )
        m.sum_duplicates()
        m.sort_indices()
        conf = m
    cl = None
    if cliques is not None:
        q = _as_csr(cliques, None, "cliques")
        if q.shape[1] != n_sites:
            raise ValueError(f"cliques must have {n_sites} columns, got {q.shape[1]}")
        cl = sp.csr_array(q, dtype=bool)
    return CoverageData(a, w, elig, c, conf, cl)
