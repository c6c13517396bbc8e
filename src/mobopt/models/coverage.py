r"""Sparse coverage models: maximal k-cover and (partial) set cover, declared in Pyomo.

These are the exact models under the drone problems of thesis ch. 8 (kDD, EkDD, MinDD) and under
the abstract ``set-cover`` / ``max-cover`` problems. They work on a sparse 0/1 coverage matrix:

* ``coverage`` -- ``scipy.sparse.csr_array`` of shape ``(n_sites, n_points)``; entry ``(v, w)`` is
  non-zero when site ``v`` covers point ``w`` (any non-zero counts as 1);
* ``weights`` -- ``(n_points,)`` array of point weights :math:`\rho_w \ge 0`;
* ``conflicts`` -- optional symmetric boolean ``(n_sites, n_sites)`` matrix, True where two sites may
  not both be chosen (the diagonal is ignored);
* ``cliques`` -- optional ``(n_cliques, n_sites)`` boolean matrix, each row a set of sites that are
  pairwise in conflict, giving the valid tightening :math:`\sum_{v\in Q} z_v \le 1`;
* ``eligible`` -- optional boolean ``(n_sites,)`` mask (ineligible sites are fixed to 0);
* ``costs`` -- optional ``(n_sites,)`` site costs (default 1).

The arrays are validated once by :func:`mobopt.instances.coverage_data.coverage_data`; the builders
and the solvers in :mod:`mobopt.solvers.coverage` share the result.
"""

from __future__ import annotations

import numpy as np

from mobopt.core.lazy import lazy_import
from mobopt.instances.coverage_data import TARGET_RTOL, CoverageData, coverage_data

sp = lazy_import("scipy.sparse")

__all__ = [
    "CoverageData",
    "coverage_data",
    "build_max_cover",
    "build_partial_cover",
    "max_cover_args",
    "TARGET_RTOL",
]


def max_cover_args(objective: str, k) -> int:
    """Check max cover's ``objective`` and budget ``k`` (the model and its solver both take
    them); returns ``k`` as an int."""
    if objective not in ("coverage", "thesis-literal"):
        raise ValueError(f"objective must be 'coverage' or 'thesis-literal', not {objective!r}")
    k = int(k)
    if k < 0:
        raise ValueError("k must be >= 0")
    return k


def _site_lists(data: CoverageData, points: np.ndarray) -> list[list[int]]:
    t = data.sites_of_point
    ind, ptr = t.indices.tolist(), t.indptr
    return [ind[ptr[w] : ptr[w + 1]] for w in points.tolist()]


def _add_site_constraints(m, data: CoverageData, pairs: np.ndarray, cliques: sp.csr_array) -> None:
    import pyomo.environ as pyo

    m.P = pyo.Set(
        initialize=[(int(u), int(v)) for u, v in pairs],
        dimen=2,
        ordered=True,
        doc="conflicting pairs of eligible sites",
    )

    @m.Constraint(m.P)
    def conflict(m, u, v):
        return m.z[u] + m.z[v] <= 1

    m.Q = pyo.RangeSet(0, cliques.shape[0] - 1) if cliques.shape[0] else pyo.Set(initialize=[])
    q_ind, q_ptr = cliques.indices.tolist(), cliques.indptr

    @m.Constraint(m.Q)
    def clique(m, q):
        return pyo.quicksum(m.z[v] for v in q_ind[q_ptr[q] : q_ptr[q + 1]]) <= 1


def build_max_cover(
    coverage,
    weights,
    k: int,
    *,
    conflicts=None,
    cliques=None,
    eligible=None,
    objective: str = "coverage",
    exactly_k: bool = False,
    prune_conflicts: bool = True,
):
    r"""Maximal k-cover with conflicts: choose at most (or exactly) k sites to cover most weight.

    .. math::

       \begin{aligned}
       \max\;& \textstyle\sum_{w\in W} \rho_w\, y_w && && \text{(value)}\\
       \text{s.t. }& y_w \le \textstyle\sum_{v\in N(w)} z_v && \forall w\in W && \text{(cover)}\\
       & \textstyle\sum_{v\in V} z_v \le k \quad (= k \text{ with exactly\_k}) && && \text{(budget)}\\
       & z_u + z_v \le 1 && \forall \{u,v\}\in C && \text{(conflict)}\\
       & \textstyle\sum_{v\in Q} z_v \le 1 && \forall Q\in \mathcal{Q} && \text{(clique)}\\
       & z\in\{0,1\}^{V},\quad z_v = 0\ \ \forall v\notin E,\quad y\in[0,1]^{W}
       \end{aligned}

    where :math:`V` are the sites, :math:`W` the points with weight :math:`\rho_w`,
    :math:`N(w)=\{v\in E: v \text{ covers } w\}` the eligible sites covering :math:`w`
    (:math:`E` = eligible sites), :math:`C` the conflicting pairs and :math:`\mathcal{Q}` the given
    cliques of pairwise-conflicting sites.

    With ``objective="thesis-literal"`` the objective is the one printed in the thesis,
    :math:`\max \sum_v \bigl(\sum_{w\in S(v)} \rho_w\bigr) z_v`, which counts a point once per
    covering site (no ``y`` and no cover rows).

    Parameters
    ----------
    coverage : sparse (n_sites, n_points) 0/1 matrix
    weights : array (n_points,), >= 0
    k : int
        Site budget.
    conflicts, cliques, eligible : optional
        See :mod:`mobopt.models.coverage`.
    objective : {"coverage", "thesis-literal"}
    exactly_k : bool
        ``budget`` as an equality (the thesis's kDD writes :math:`\sum_v z_v = k`).
    prune_conflicts : bool
        Leave out conflict pairs implied by a clique row (the model stays equivalent).

    Returns
    -------
    pyomo.environ.ConcreteModel
        Variables ``z`` (indexed by site index) and ``y`` (by point index), constraints
        ``cover, budget, conflict, clique``, objective ``value``. ``m.data`` holds the
        :class:`CoverageData`.

    Notes
    -----
    Thesis ch. 8, problems kDD / EkDD (EkDD is kDD with the recharge-reach sites as ``eligible``
    and the objective scaled by :math:`\lambda_S`). Erratum: the printed kDD objective
    double-counts a point covered by several drones; ``"coverage"`` (default) is the correct one
    (maximal covering location problem [1]_), ``"thesis-literal"`` reproduces the thesis.

    Relaxing ``y`` to :math:`[0,1]` is exact: each ``y_w`` appears only in its own ``cover`` row
    and with a positive objective coefficient, so at an optimum it equals
    :math:`\min(1, \sum_{v\in N(w)} z_v)\in\{0,1\}`. Points of zero weight and points covered by no
    eligible site get no ``y`` (they cannot change the objective). Ineligible sites keep a ``z``
    fixed to 0 so that indices match site numbers.

    References
    ----------
    .. [1] Church, R., and C. ReVelle. 1974. "The Maximal Covering Location Problem." Papers of
       the Regional Science Association 32: 101-118. doi:10.1007/BF01942293
    .. [2] Huang, H., et al. 2018 (thesis ch. 8), drone deployment on street graphs.
    """
    import pyomo.environ as pyo

    k = max_cover_args(objective, k)
    data = coverage_data(coverage, weights, conflicts=conflicts, cliques=cliques, eligible=eligible)
    m = pyo.ConcreteModel(name="max_cover")
    m.data = data
    m.V = pyo.RangeSet(0, data.n_sites - 1) if data.n_sites else pyo.Set(initialize=[])
    m.z = pyo.Var(m.V, within=pyo.Binary, doc="1 if a site is chosen")
    for v in np.flatnonzero(~data.eligible).tolist():
        m.z[v].fix(0)
    if objective == "coverage":
        points = np.flatnonzero((data.weights > 0) & data.coverable)
    else:
        points = np.zeros(0, dtype=np.int64)
    m.W = pyo.Set(initialize=points.tolist(), ordered=True, doc="points with weight and a cover")
    m.y = pyo.Var(m.W, bounds=(0, 1), doc="1 if a point is covered")
    lists = dict(zip(points.tolist(), _site_lists(data, points)))

    @m.Constraint(m.W)
    def cover(m, w):
        return m.y[w] <= pyo.quicksum(m.z[v] for v in lists[w])

    elig = np.flatnonzero(data.eligible).tolist()

    @m.Constraint()
    def budget(m):
        total = pyo.quicksum(m.z[v] for v in elig)
        return total == k if exactly_k else total <= k

    _add_site_constraints(
        m, data, data.conflict_pairs(prune_with_cliques=prune_conflicts), data.clique_rows()
    )
    rho = data.weights
    if objective == "coverage":

        @m.Objective(sense=pyo.maximize)
        def value(m):
            return pyo.quicksum(float(rho[w]) * m.y[w] for w in m.W)
    else:
        bw = data.site_weight

        @m.Objective(sense=pyo.maximize)
        def value(m):
            return pyo.quicksum(float(bw[v]) * m.z[v] for v in elig if bw[v] != 0)

    return m


def build_partial_cover(
    coverage,
    weights,
    gamma: float = 1.0,
    *,
    costs=None,
    conflicts=None,
    cliques=None,
    eligible=None,
    prune_conflicts: bool = True,
):
    r"""Minimum-cost (partial) set cover: the cheapest sites covering a share γ of the weight.

    .. math::

       \begin{aligned}
       \min\;& \textstyle\sum_{v\in V} c_v z_v && && \text{(value)}\\
       \text{s.t. }& \textstyle\sum_{w\in W} \rho_w\, y_w \ge \gamma \sum_{w} \rho_w
           && && \text{(target)}\\
       & y_w \le \textstyle\sum_{v\in N(w)} z_v && \forall w\in W && \text{(cover)}\\
       & z_u + z_v \le 1 && \forall \{u,v\}\in C && \text{(conflict)}\\
       & \textstyle\sum_{v\in Q} z_v \le 1 && \forall Q\in\mathcal{Q} && \text{(clique)}\\
       & z\in\{0,1\}^{V},\quad z_v=0\ \ \forall v\notin E,\quad y\in[0,1]^{W}
       \end{aligned}

    and for :math:`\gamma = 1` the classical set cover rows
    :math:`\sum_{v\in N(w)} z_v \ge 1` for every :math:`w` with :math:`\rho_w>0` (``cover``, no
    ``y`` and no ``target``). Symbols as in :func:`build_max_cover`; :math:`c_v` are site costs
    (default 1: the number of sites).

    Parameters
    ----------
    coverage, weights : see :func:`build_max_cover`
    gamma : float in [0, 1]
        Required share of the total weight.
    costs : array (n_sites,), optional
    conflicts, cliques, eligible : optional
    prune_conflicts : bool
        Leave out conflict pairs implied by a clique row.

    Returns
    -------
    pyomo.environ.ConcreteModel
        ``z``, ``y`` (empty for :math:`\gamma=1`), constraints ``cover, target, conflict,
        clique``, objective ``value`` (minimised).

    Raises
    ------
    ValueError
        For :math:`\gamma = 1` when a point of positive weight has no eligible covering site
        (the model would be infeasible; :func:`mobopt.solvers.coverage.solve_partial_cover`
        reports that as ``infeasible`` without building the model).

    Notes
    -----
    Thesis ch. 8, MinDD (:math:`c\equiv 1`, conflicts from the β constraint); with
    :math:`\gamma = 1` and no conflicts it is the weighted set covering problem of OR-Library [1]_.
    The thesis states the target as :math:`|\bigcup_{v: z_v=1} U(v)| \ge \gamma|\mathcal U|`; the
    linking rows with continuous ``y`` are exact for binary ``z`` (``y_w`` can reach 1 only when a
    chosen site covers ``w``). Zero-weight points and points no eligible site covers get no
    ``y``; their weight still counts in the right-hand side of ``target``.

    References
    ----------
    .. [1] Beasley, J.E. 1987. "An algorithm for set covering problem." European Journal of
       Operational Research 31(1): 85-93. doi:10.1016/0377-2217(87)90141-X
    .. [2] Church, R., and C. ReVelle. 1974. doi:10.1007/BF01942293
    """
    import pyomo.environ as pyo

    gamma = float(gamma)
    if not (0.0 <= gamma <= 1.0):
        raise ValueError(f"gamma must lie in [0, 1], got {gamma}")
    data = coverage_data(
        coverage, weights, conflicts=conflicts, cliques=cliques, eligible=eligible, costs=costs
    )
    m = pyo.ConcreteModel(name="partial_cover")
    m.data = data
    m.gamma = gamma
    m.V = pyo.RangeSet(0, data.n_sites - 1) if data.n_sites else pyo.Set(initialize=[])
    m.z = pyo.Var(m.V, within=pyo.Binary, doc="1 if a site is chosen")
    for v in np.flatnonzero(~data.eligible).tolist():
        m.z[v].fix(0)
    positive = data.weights > 0
    if gamma >= 1.0:
        missing = np.flatnonzero(positive & ~data.coverable)
        if missing.size:
            raise ValueError(
                f"point {int(missing[0])} (and {missing.size - 1} more) has positive weight "
                "but no eligible site covers it: the cover is infeasible"
            )
        rows = np.flatnonzero(positive)
        m.R = pyo.Set(initialize=rows.tolist(), ordered=True, doc="points to cover")
        lists = dict(zip(rows.tolist(), _site_lists(data, rows)))
        m.W = pyo.Set(initialize=[])
        m.y = pyo.Var(m.W, bounds=(0, 1))

        @m.Constraint(m.R)
        def cover(m, w):
            return pyo.quicksum(m.z[v] for v in lists[w]) >= 1

    else:
        points = np.flatnonzero(positive & data.coverable)
        m.W = pyo.Set(
            initialize=points.tolist(), ordered=True, doc="points with weight and a cover"
        )
        m.y = pyo.Var(m.W, bounds=(0, 1), doc="1 if a point is covered")
        lists = dict(zip(points.tolist(), _site_lists(data, points)))
        rho = data.weights
        need = gamma * float(rho.sum())

        @m.Constraint(m.W)
        def cover(m, w):
            return m.y[w] <= pyo.quicksum(m.z[v] for v in lists[w])

        @m.Constraint()
        def target(m):
            return pyo.quicksum(float(rho[w]) * m.y[w] for w in m.W) >= need

    _add_site_constraints(
        m, data, data.conflict_pairs(prune_with_cliques=prune_conflicts), data.clique_rows()
    )
    c = data.costs
    elig = np.flatnonzero(data.eligible).tolist()

    @m.Objective(sense=pyo.minimize)
    def value(m):
        return pyo.quicksum(float(c[v]) * m.z[v] for v in elig)

    return m
