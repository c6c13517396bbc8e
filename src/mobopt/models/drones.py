r"""Exact drone-deployment models on a street graph (thesis ch. 8), built on the sparse coverage
models of :mod:`mobopt.models.coverage`.

Symbols shared by every model: street graph :math:`G=(V,E)`, graph distance :math:`g`, UE weight
:math:`\rho_w\ge 0` of street point :math:`w` (one time slot), coverage set
:math:`S(v)=\{w: g(v,w)\le g_{max}\}`, binary :math:`z_v` (a drone over :math:`v`) and
:math:`y_w\in[0,1]` (point :math:`w` is served).
"""

from __future__ import annotations

from mobopt.models.coverage import build_max_cover, build_partial_cover

__all__ = [
    "build_sdd",
    "build_kdd",
    "build_kdd_thesis_literal",
    "build_ekdd",
    "build_mindd",
    "build_drones",
    "builders_for",
]


def build_sdd(inst, slot: int | None = None):
    r"""Single drone deployment (SDD), solved exactly by enumeration.

    .. math::

       v^\star \in \arg\max_{v\in V} B(v),\qquad B(v)=\textstyle\sum_{w\in S(v)} \rho_w

    Computing :math:`B = A\rho` for the sparse sites x points coverage matrix :math:`A` and taking
    the largest entry (lowest index on ties) is exact and costs :math:`O(\mathrm{nnz}(A))`. The
    Pyomo model returned here is the kDD model with :math:`k = 1` (for export and teaching); the
    ``exact`` method does not need a solver.

    Notes
    -----
    Thesis ch. 8, problem SDD, eq. (optimization1).
    """
    return build_max_cover(inst.coverage, inst.weights(slot), 1)


def build_kdd(inst, slot: int | None = None):
    r"""k drones deployment (kDD) with the coverage objective.

    .. math::

       \begin{aligned}
       \max\;& \textstyle\sum_{w\in V} \rho_w y_w \\
       \text{s.t. }& y_w \le \textstyle\sum_{v: w\in S(v)} z_v && \forall w\in V && \text{(cover)}\\
       & \textstyle\sum_{v\in V} z_v \le k && && \text{(budget)}\\
       & z_u + z_v \le 1 && \forall u,v: g(u,v)\le\beta && \text{(conflict)}\\
       & \textstyle\sum_{v\in Q_p} z_v \le 1 && \forall p\in V && \text{(clique)}\\
       & z\in\{0,1\}^{V},\ y\in[0,1]^{V}
       \end{aligned}

    where :math:`Q_p=\{v: g(v,p)\le\beta/2\}`: any two sites of :math:`Q_p` are within
    :math:`\beta` of each other through :math:`p`, so (clique) is valid and tightens the LP
    relaxation far beyond the pairwise (conflict) rows.

    Notes
    -----
    Thesis ch. 8, problem kDD. The thesis's objective
    :math:`\sum_v (\sum_{w\in S(v)}\rho_w) z_v` counts a UE once per covering drone (erratum);
    it is kept as ``objective: thesis-literal`` (:func:`build_kdd_thesis_literal`). The thesis
    requires exactly k drones; mobopt places at most k (``exactly_k: true`` restores the equality),
    since with conflicts an exact-k placement may not exist or may serve fewer UEs. :math:`y` is
    continuous: each :math:`y_w` appears only in its own (cover) row, so it takes the value 1 exactly
    when some chosen site covers :math:`w`.

    References
    ----------
    .. [1] Church, R., and C. ReVelle. 1974. "The Maximal Covering Location Problem." Papers of the
       Regional Science Association 32: 101-118. doi:10.1007/BF01942293
    """
    return build_max_cover(
        inst.coverage,
        inst.weights(slot) * inst.objective_scale,
        inst.k,
        conflicts=inst.conflicts,
        cliques=inst.cliques,
        eligible=inst.eligible,
        exactly_k=inst.exactly_k,
    )


def build_kdd_thesis_literal(inst, slot: int | None = None):
    r"""kDD / EkDD with the thesis's printed objective (named variant ``thesis-literal``).

    .. math::

       \begin{aligned}
       \max\;& \lambda \textstyle\sum_{v\in V} B(v)\, z_v,\qquad B(v)=\sum_{w\in S(v)}\rho_w \\
       \text{s.t. }& \textstyle\sum_{v} z_v \le k \ (= k \text{ with exactly\_k}),\quad
         z_u + z_v \le 1\ \ \forall u,v: g(u,v)\le\beta,\quad z\in\{0,1\}^V
       \end{aligned}

    with :math:`\lambda=\lambda_S` for EkDD (and eligibility as in :func:`build_ekdd`), 1 for kDD.

    Notes
    -----
    This objective double-counts a UE covered by several drones, so its optimum can stack drones on
    overlapping areas (as far as beta allows). It reproduces the thesis's eq. (optimization2) and
    (optimization4); the default model counts each UE once.
    """
    return build_max_cover(
        inst.coverage,
        inst.weights(slot) * inst.objective_scale,
        inst.k,
        conflicts=inst.conflicts,
        cliques=inst.cliques,
        eligible=inst.eligible,
        objective="thesis-literal",
        exactly_k=inst.exactly_k,
    )


def build_ekdd(inst, slot: int | None = None):
    r"""Energy-aware k drones deployment (EkDD).

    .. math::

       \begin{aligned}
       \max\;& \lambda_S \textstyle\sum_{w\in V} \rho_w y_w \\
       \text{s.t. }& \text{(cover), (budget), (conflict), (clique) as in kDD} \\
       & z_v = 0 \quad \forall v: \min_{r\in V_R} g(v,r) > g_R && && \text{(eligible)}\\
       & g_R = \tfrac12\, s\,\lambda_F\, T_{slot} + h_R - h
       \end{aligned}

    A drone serves for the share :math:`\lambda_S` of a slot and must reach a recharging pole
    :math:`r\in V_R` (height :math:`h_R`) and come back in the share :math:`\lambda_F`, flying at
    speed :math:`s`: :math:`2(g(v,r)+h-h_R)\le s\lambda_F T_{slot}`. Thesis values
    :math:`s` = 4..8 m/s, :math:`\lambda_F` = 5 %, :math:`T_{slot}` = 3600 s, :math:`h_R` = 10 m,
    :math:`h` = 50 m give :math:`g_R` = 320, 410, 500, 590, 680 m.

    Notes
    -----
    Thesis ch. 8, problem EkDD, eq. (optimization4)-(constraint4_4), with the coverage objective (the
    printed one double-counts; see :func:`build_kdd_thesis_literal`). The fleet rotates through the
    poles in :math:`\lfloor (p+q)/p \rfloor` groups (energy use p, recharge q per slot; the thesis
    swaps p and q). Eligible sites come from one multi-source Dijkstra from :math:`V_R` with cutoff
    :math:`g_R`.
    """
    return build_kdd(inst, slot)


def build_mindd(inst, slot: int | None = None):
    r"""Minimum drones deployment (MinDD): a partial set cover with conflicts.

    .. math::

       \begin{aligned}
       \min\;& \textstyle\sum_{v\in V} z_v \\
       \text{s.t. }& \textstyle\sum_{w} \rho_w y_w \ge \gamma \sum_{w}\rho_w && && \text{(target)}\\
       & y_w \le \textstyle\sum_{v: w\in S(v)} z_v && \forall w && \text{(cover)}\\
       & z_u + z_v \le 1 && \forall u,v: g(u,v)\le\beta && \text{(conflict)}\\
       & \textstyle\sum_{v\in Q_p} z_v \le 1 && \forall p && \text{(clique)}\\
       & z\in\{0,1\}^V,\ y\in[0,1]^V
       \end{aligned}

    With :math:`\gamma = 1` the (target) row becomes a plain cover row per weighted point.

    Notes
    -----
    Thesis ch. 8, problem MinDD. With :math:`\beta > 0` a share :math:`\gamma` may be unreachable;
    the model is then infeasible (HiGHS proves it), where the thesis's Algorithm 3 never ends.
    """
    return build_partial_cover(
        inst.coverage,
        inst.weights(slot),
        inst.gamma,
        conflicts=inst.conflicts,
        cliques=inst.cliques,
    )


def builders_for(inst):
    """The builder whose docstring is this instance's formulation (for ``show --formulation``)."""
    if inst.problem == "sdd":
        return build_sdd
    if inst.problem == "mindd":
        return build_mindd
    if inst.objective == "thesis-literal":
        return build_kdd_thesis_literal
    return build_ekdd if inst.problem == "ekdd" else build_kdd


def build_drones(inst, slot: int | None = None):
    """The exact model of a drone instance for its (first) slot."""
    if slot is None and inst.slot == "all":
        slot = inst.slots[0]
    return builders_for(inst)(inst, slot)
