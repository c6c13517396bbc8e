r"""Exact formulations of l1 recovery (thesis ch. 6): basis pursuit (LP), its noisy SOCP form
and the LASSO (QP). Declarative only: nothing here solves.

Three declarations of the same basis-pursuit LP exist, for three uses:

* :func:`build_basis_pursuit` — the Pyomo model over all T columns (teaching, ``mobopt export``);
* :func:`basis_pursuit_lp` — the same LP for one column in matrix form for highspy, built once per
  sensing matrix and re-solved with new right-hand sides (the ``bp-highs`` path);
* :func:`build_basis_pursuit_conic` — cvxpy with a ``Parameter`` for the right-hand side
  (``bp-clarabel``).

A test solves all three on shared instances and checks they reach the same optimum.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mobopt.models.matrix import highs_lp

__all__ = [
    "build_basis_pursuit",
    "basis_pursuit_lp",
    "build_basis_pursuit_conic",
    "build_bpdn_socp",
    "build_lasso",
    "ConicModel",
    "formulations",
]


def build_basis_pursuit(inst, columns=None):
    r"""Basis pursuit over the slots of an instance, as a linear program (Pyomo).

    .. math::

       \begin{aligned}
       \min\;& \textstyle\sum_{t\in\mathcal T}\sum_{i=1}^{N} (u_{it}+v_{it})
           && && \text{(l1)}\\
       \text{s.t. }& \textstyle\sum_{i=1}^{N} A_{mi}\,(u_{it}-v_{it}) = \tilde y_{mt}
           && \forall m\le M,\ t\in\mathcal T && \text{(measure)}\\
       & u, v \ge 0
       \end{aligned}

    where :math:`A=\Phi\Psi` (measurement matrix times the orthonormal sparsifying basis),
    :math:`\tilde Y=(Y-\Phi\mathbf 1\mu^{\mathsf T})\Psi_\tau` (the measurements, centred and in
    the time basis when the instance asks for them), and the coefficients are
    :math:`s_{it}=u_{it}-v_{it}`. At an optimum :math:`u_{it}v_{it}=0`, so
    :math:`u_{it}+v_{it}=|s_{it}|` and the objective is :math:`\sum_t\lVert s_t\rVert_1`. The
    recovered readings are :math:`\hat X=\Psi S\Psi_\tau^{\mathsf T}+\mathbf 1\mu^{\mathsf T}`.

    The dual of one column, :math:`\max\{\tilde y_t^{\mathsf T}z : -1\le A^{\mathsf T}z\le 1\}`,
    gives the certificate reported by the exact methods: a :math:`z` with
    :math:`\lVert A^{\mathsf T}z\rVert_\infty\le1` and :math:`\tilde y_t^{\mathsf T}z=\lVert
    s_t\rVert_1` proves :math:`s_t` optimal.

    Parameters
    ----------
    inst : L1RecoveryInstance
    columns : sequence of int, optional
        Slots to include (default all T; the columns are independent problems).

    Returns
    -------
    pyomo.environ.ConcreteModel
        Sets ``I`` (coefficients), ``K`` (measurements), ``T`` (slots); variables ``u, v``;
        constraint ``measure``; objective ``l1``.

    Notes
    -----
    Thesis ch. 6, eq. "optimization": :math:`\min\lVert s\rVert_1` s.t. :math:`Y_t=\Phi X_t`,
    :math:`X_t=\Psi s`, solved for each of the T slots. For noisy data (``noise`` > 0) this LP
    interpolates the noise; the SOCP :func:`build_bpdn_socp` is the right model then (it is not
    an LP, so ``export`` writes this one). The ``bp-highs`` method solves this same LP in matrix
    form (:func:`basis_pursuit_lp`), one column at a time.

    References
    ----------
    .. [1] Chen, S. S., D. L. Donoho, and M. A. Saunders. 1998. "Atomic Decomposition by Basis
       Pursuit." SIAM Journal on Scientific Computing 20 (1): 33–61.
       doi:10.1137/S1064827596304010
    .. [2] Candès, E. J., J. Romberg, and T. Tao. 2006. "Robust uncertainty principles: exact
       signal reconstruction from highly incomplete frequency information." IEEE Transactions
       on Information Theory 52 (2): 489–509. doi:10.1109/TIT.2005.862083
    """
    import pyomo.environ as pyo

    a = inst.sensing
    y = inst.recovery_data
    cols = list(range(inst.slots)) if columns is None else [int(c) for c in columns]
    n, m = a.shape[1], a.shape[0]
    mdl = pyo.ConcreteModel(name=f"basis_pursuit[{inst.name}]")
    mdl.I = pyo.RangeSet(0, n - 1)
    mdl.K = pyo.RangeSet(0, m - 1)
    mdl.T = pyo.Set(initialize=cols, ordered=True)
    mdl.u = pyo.Var(mdl.I, mdl.T, domain=pyo.NonNegativeReals)
    mdl.v = pyo.Var(mdl.I, mdl.T, domain=pyo.NonNegativeReals)
    rows = [[(i, float(a[k, i])) for i in range(n) if a[k, i] != 0.0] for k in range(m)]

    @mdl.Constraint(mdl.K, mdl.T)
    def measure(mdl, k, t):
        return pyo.quicksum(c * (mdl.u[i, t] - mdl.v[i, t]) for i, c in rows[k]) == float(y[k, t])

    @mdl.Objective(sense=pyo.minimize)
    def l1(mdl):
        return pyo.quicksum(mdl.u[i, t] + mdl.v[i, t] for i in mdl.I for t in mdl.T)

    return mdl


def basis_pursuit_lp(sensing: np.ndarray, y: np.ndarray | None = None):
    r"""The basis-pursuit LP of one column in matrix form (a ``highspy.HighsLp``).

    Columns :math:`[u; v]\in\mathbb R^{2N}_{\ge0}`, cost :math:`\mathbf 1`, rows
    :math:`[A,\,-A]\,[u;v]=y` (lower = upper = y). This is :func:`build_basis_pursuit` for a single
    slot; the solver keeps it and only changes the row bounds from column to column.

    Parameters
    ----------
    sensing : ndarray (M, N)
        :math:`A=\Phi\Psi`.
    y : ndarray (M,), optional
        Right-hand side (default zeros).
    """
    a = np.asarray(sensing, dtype=float)
    m, n = a.shape
    rhs = np.zeros(m) if y is None else np.asarray(y, dtype=float)
    return highs_lp(
        np.hstack([a, -a]), np.ones(2 * n), np.zeros(2 * n), np.full(2 * n, np.inf), rhs, rhs.copy()
    )


@dataclass
class ConicModel:
    """A cvxpy problem with its decision variable and parameters (set ``y.value``, then solve)."""

    problem: Any
    s: Any
    y: Any
    constraints: tuple = ()
    epsilon: Any = None
    lam: Any = None


def build_basis_pursuit_conic(sensing: np.ndarray) -> ConicModel:
    r"""Basis pursuit for one column in cvxpy, the right-hand side a ``Parameter``.

    .. math::

       \min_{s\in\mathbb R^N}\ \lVert s\rVert_1\quad\text{s.t.}\quad As = y \qquad\text{(measure)}

    The problem is compiled once (DPP) and re-solved for each column by setting ``y.value``. The
    dual variable of ``measure`` is :math:`-z` in cvxpy's sign convention, where
    :math:`\lVert A^{\mathsf T}z\rVert_\infty\le1` and :math:`y^{\mathsf T}z=\lVert s\rVert_1` at
    the optimum.

    References
    ----------
    .. [1] Chen, Donoho and Saunders 1998, doi:10.1137/S1064827596304010.
    .. [2] Diamond, S., and S. Boyd. 2016. "CVXPY: A Python-Embedded Modeling Language for Convex
       Optimization." JMLR 17 (83): 1–5.
    """
    import cvxpy as cp

    a = np.asarray(sensing, dtype=float)
    m, n = a.shape
    s = cp.Variable(n, name="s")
    y = cp.Parameter(m, name="y")
    measure = a @ s == y
    return ConicModel(cp.Problem(cp.Minimize(cp.norm1(s)), [measure]), s, y, (measure,))


def build_bpdn_socp(sensing: np.ndarray) -> ConicModel:
    r"""Basis pursuit denoising for one column: a second-order cone program.

    .. math::

       \min_{s\in\mathbb R^N}\ \lVert s\rVert_1\quad\text{s.t.}\quad
       \lVert As-y\rVert_2\le\varepsilon \qquad\text{(fit)}

    with :math:`\varepsilon=\sigma\sqrt{M+2\sqrt{2M}}` for noise of standard deviation
    :math:`\sigma` (``y`` and ``epsilon`` are Parameters). ``fit`` is declared as the cone
    :math:`(\varepsilon, As-y)\in\mathcal Q^{M+1}`; the vector part of its dual is the
    certificate :math:`z` of the dual problem
    :math:`\max\{y^{\mathsf T}z-\varepsilon\lVert z\rVert_2 : \lVert A^{\mathsf
    T}z\rVert_\infty\le1\}` (at an optimum with an active constraint it is parallel to the
    residual :math:`y-As`).

    References
    ----------
    .. [1] Candès, E. J., J. K. Romberg, and T. Tao. 2006. "Stable signal recovery from incomplete
       and inaccurate measurements." Communications on Pure and Applied Mathematics 59 (8):
       1207–1223. doi:10.1002/cpa.20124
    """
    import cvxpy as cp

    a = np.asarray(sensing, dtype=float)
    m, n = a.shape
    s = cp.Variable(n, name="s")
    y = cp.Parameter(m, name="y")
    eps = cp.Parameter(nonneg=True, name="epsilon")
    fit = cp.SOC(eps, a @ s - y)
    return ConicModel(cp.Problem(cp.Minimize(cp.norm1(s)), [fit]), s, y, (fit,), epsilon=eps)


def build_lasso(sensing: np.ndarray) -> ConicModel:
    r"""The LASSO for one column: a quadratic program (solved with OSQP).

    .. math::

       \min_{s\in\mathbb R^N}\ \tfrac12\lVert As-y\rVert_2^2+\lambda\lVert s\rVert_1

    (``y`` and ``lam`` are Parameters). For :math:`\lambda\ge\lVert A^{\mathsf T}y\rVert_\infty`
    the solution is 0. Every LASSO solution :math:`s_\lambda` solves basis pursuit denoising with
    :math:`\varepsilon=\lVert As_\lambda-y\rVert_2` (the Pareto curve), and the residual grows
    with :math:`\lambda`; the ``lasso`` method searches :math:`\lambda` per column so that the
    residual meets the instance's :math:`\varepsilon` from below.

    References
    ----------
    .. [1] Tibshirani, R. 1996. "Regression Shrinkage and Selection via the Lasso." Journal of the
       Royal Statistical Society B 58 (1): 267–288. doi:10.1111/j.2517-6161.1996.tb02080.x
    .. [2] van den Berg, E., and M. P. Friedlander. 2008. "Probing the Pareto Frontier for Basis
       Pursuit Solutions." SIAM Journal on Scientific Computing 31 (2): 890–912.
       doi:10.1137/080714488
    .. [3] Stellato, B., G. Banjac, P. Goulart, A. Bemporad, and S. Boyd. 2020. "OSQP: an operator
       splitting solver for quadratic programs." Mathematical Programming Computation 12:
       637–672. doi:10.1007/s12532-020-00179-2
    """
    import cvxpy as cp

    a = np.asarray(sensing, dtype=float)
    m, n = a.shape
    s = cp.Variable(n, name="s")
    y = cp.Parameter(m, name="y")
    lam = cp.Parameter(nonneg=True, name="lam")
    obj = 0.5 * cp.sum_squares(a @ s - y) + lam * cp.norm1(s)
    return ConicModel(cp.Problem(cp.Minimize(obj)), s, y, (), lam=lam)


def formulations(inst):
    """The builders whose docstrings ``show --formulation`` prints (BP, SOCP, LASSO)."""
    return [build_basis_pursuit, build_bpdn_socp, build_lasso]
