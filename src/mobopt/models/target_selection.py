r"""Exact model of target bus-stop selection (thesis ch. 7): a covering knapsack."""

from __future__ import annotations

import numpy as np

from mobopt.core.lazy import lazy_import
from mobopt.instances.target_selection import TargetSelectionInstance

pyo = lazy_import("pyomo.environ")

__all__ = ["build_target_selection", "model_data"]


def model_data(
    inst: TargetSelectionInstance,
    *,
    probability_model: str | None = None,
    ignore_stop: bool = False,
) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    r"""``(c, w, W, eligible)``: costs, capped weights :math:`\min(w_i, W)`, :math:`W`, deadline mask."""
    w = inst.weights(probability_model, ignore_stop=ignore_stop)
    return inst.costs, w, inst.requirement, inst.eligible


def build_target_selection(
    inst: TargetSelectionInstance,
    *,
    probability_model: str | None = None,
    ignore_stop: bool = False,
) -> pyo.ConcreteModel:
    r"""Minimum-cost target bus-stop selection with a delivery-probability requirement.

    .. math::

       \begin{aligned}
       \min\;& \textstyle\sum_{i\in R} c_i x_i && && \text{(cost)}\\
       \text{s.t. }& \textstyle\sum_{i\in R} \bar w_i x_i \ge W && && \text{(reliability)}\\
       & x_i = 0 && \forall i\in R:\ 3\beta h_i > \Delta && \text{(deadline)}\\
       & x\in\{0,1\}^{R}
       \end{aligned}

    where :math:`R` is the candidate set, :math:`c_i` the energy to deliver the UM to stop
    :math:`i`, :math:`h_i` its hop count, :math:`W = -\ln(1-\alpha)`,
    :math:`w_i = -\ln(1-P_i)` and :math:`\bar w_i = \min(w_i, W)`, with :math:`P_i` the
    delivery probability at stop :math:`i` under the instance's probability model (``exact``:
    :math:`\Pr(X_i \le \Delta,\ X_i + Y_i \ge \tau_i)`; ``thesis``: eqs. P1 + P2). Because the
    stops are independent, (reliability) is :math:`1-\prod_{i\in T}(1-P_i) \ge \alpha` in
    logarithms.

    Parameters
    ----------
    inst : TargetSelectionInstance
    probability_model : {"exact", "thesis"}, optional
        Overrides the instance's model.
    ignore_stop : bool
        Stop durations taken as 0 (the UMDPC baseline of the thesis).

    Returns
    -------
    pyomo.environ.ConcreteModel
        Components ``x, cost, reliability, deadline``; ``m.candidate_id[i]`` maps the index
        ``i`` (position in the instance) to the stop id.

    Notes
    -----
    Thesis ch. 7, eqs. (obj_func), (con_linear) and the β constraint (beta_constraint). The
    weights are capped at :math:`W`: a stop with :math:`w_i \ge W` satisfies (reliability) alone
    with or without the cap, and below the cap nothing changes, so the cap is exact. It turns
    :math:`P_i = 1` (:math:`w_i = \infty`) into a finite coefficient; :math:`P_i = 0` gives
    :math:`\bar w_i = 0`. Erratum: the thesis's per-stop probability (P1 + P2) multiplies
    probabilities of dependent events; the default ``exact`` model uses the joint probability.
    The program is a minimisation (covering) knapsack problem, NP-hard in general and solved
    by HiGHS's branch and cut. The ``exact`` method solves this model as declared up to 2000
    candidates; above that it hands the same program to highspy as a matrix, without the
    columns that are 0 in some optimum (late stops, :math:`\bar w_i = 0`, and stops costing at
    least the cheapest single stop with :math:`\bar w_i = W`). Tests show both paths reach
    the same optimum.

    References
    ----------
    .. [1] Csirik, J., J. B. G. Frenk, M. Labbé, and S. Zhang. 1991. "Heuristics for the 0-1
       Min-Knapsack Problem." Acta Cybernetica 10 (1-2): 15-20.
    .. [2] Huang, H., A. V. Savkin, and C. Huang. 2017. "I-UMDPC: The Improved-Unusual Message
       Delivery Path Construction for Wireless Sensor Networks with Mobile Sinks." IEEE Internet
       of Things Journal 4 (5): 1528-1536.
    """
    c, w, W, eligible = model_data(
        inst, probability_model=probability_model, ignore_stop=ignore_stop
    )
    n = inst.n
    m = pyo.ConcreteModel(name=f"target_selection[{inst.name}]")
    m.R = pyo.RangeSet(0, n - 1)
    m.Late = pyo.Set(initialize=[int(i) for i in np.flatnonzero(~eligible)], within=m.R)
    m.candidate_id = {i: inst.ids[i] for i in range(n)}
    m.c = pyo.Param(m.R, initialize={i: float(c[i]) for i in range(n)})
    m.w = pyo.Param(m.R, initialize={i: float(w[i]) for i in range(n)})
    m.W = pyo.Param(initialize=float(W))
    m.x = pyo.Var(m.R, within=pyo.Binary)

    @m.Objective(sense=pyo.minimize)
    def cost(m):
        return pyo.quicksum(m.c[i] * m.x[i] for i in m.R)

    @m.Constraint()
    def reliability(m):
        terms = [i for i in m.R if m.w[i] > 0]
        if (
            not terms
        ):  # no stop can deliver: keep an (infeasible) row 0 >= W over x instead of a constant
            return 0 * m.x[m.R.first()] >= m.W
        return pyo.quicksum(m.w[i] * m.x[i] for i in terms) >= m.W

    @m.Constraint(m.Late)
    def deadline(m, i):
        return m.x[i] == 0

    return m
