r"""Methods of ``l1-recovery``: exact basis pursuit (HiGHS LP, Clarabel), the noisy SOCP, the
LASSO (OSQP), and the greedy pursuits OMP and CoSaMP.

Every method solves the T column problems :math:`\min\lVert s_t\rVert_1` s.t.
:math:`\lVert As_t-\tilde y_t\rVert_2\le\varepsilon` of the instance
(:mod:`mobopt.instances.l1_recovery`; :math:`\varepsilon=0` is basis pursuit), writes the
recovered readings :math:`\hat X` to a CSV file, and returns a :class:`Result` whose objective is
:math:`\sum_t\lVert\hat s_t\rVert_1` (minimised; the evaluator recomputes it from the file).

Exact methods also return a dual certificate: vectors :math:`z_t` (written to ``*.dual.csv``)
with :math:`\lVert A^{\mathsf T}z_t\rVert_\infty\le1` after scaling, whose dual objective
:math:`\sum_t z_t^{\mathsf T}\tilde y_t-\varepsilon\lVert z_t\rVert_2` is the reported ``bound``.
Status ``optimal`` requires every column to be primal feasible within tolerance and the
certificate to close the gap to 1e-6 (an ``optimal_inaccurate`` column from cvxpy is accepted
only on that condition). Greedy methods return ``feasible`` when every column meets the residual
bound and ``no_solution`` (with the estimate and its errors still reported) when some column does
not — a greedy pursuit that did not find a data-consistent sparse estimate has not solved the
problem.

Time limits cover all columns: columns left when the budget runs out get the minimum-norm
least-squares solution :math:`A^+\tilde y_t` (feasible) and the dual point
:math:`\tilde y_t/\lVert A^{\mathsf T}\tilde y_t\rVert_\infty`, so a time-limited exact run is
``feasible`` with an incumbent and a valid bound.
"""

from __future__ import annotations

import functools
import math
import os
import re
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mobopt.core.results import Result, Status, Stop
from mobopt.instances.l1_recovery import (
    FEAS_RTOL,
    PROBLEM_ID,
    L1RecoveryInstance,
    certificate_bound,
    column_tolerance,
    recovery_metrics,
    weak_threshold,
    write_matrix_csv,
)
from mobopt.models.l1_recovery import (
    basis_pursuit_lp,
    build_basis_pursuit_conic,
    build_bpdn_socp,
    build_lasso,
)

__all__ = [
    "ColumnRun",
    "BasisPursuitHighs",
    "bp_highs_columns",
    "bp_conic_columns",
    "bpdn_socp_columns",
    "lasso_columns",
    "omp_columns",
    "cosamp_columns",
    "omp_support_cap",
    "cosamp_default_sparsity",
    "bp_highs_l1_recovery",
    "bp_clarabel_l1_recovery",
    "socp_l1_recovery",
    "lasso_l1_recovery",
    "omp_l1_recovery",
    "cosamp_l1_recovery",
]

WARM_MODES = ("auto", "logical", "previous", "cold")
#: ``auto`` restarts from the previous basis when consecutive right-hand sides are this similar.
AUTO_COSINE = 0.9


@dataclass
class ColumnRun:
    """Per-column outcome of one method (arrays over the T columns)."""

    s: np.ndarray  # N x T coefficients
    z: np.ndarray | None  # M x T dual vectors (exact methods), unscaled
    solved: np.ndarray  # bool (T,): the method's own answer, not the fallback
    statuses: list[str]
    iterations: np.ndarray
    column_times: np.ndarray
    stop: Stop = Stop.COMPLETED
    message: str = ""
    solver: str = "mobopt"
    solver_version: str = ""
    extra: dict = field(default_factory=dict)


def _deadline(time_limit: float | None) -> float:
    return math.inf if time_limit is None else time.perf_counter() + float(time_limit)


def _fallback_column(
    a: np.ndarray, y: np.ndarray, pinv: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-norm solution (feasible for As = y) and a dual-feasible z for an unsolved column."""
    s = pinv @ y
    g = np.abs(a.T @ y).max(initial=0.0)
    z = y / g if g > 0 else np.zeros_like(y)
    return s, z


def _residual_dual(a: np.ndarray, y: np.ndarray, s: np.ndarray) -> np.ndarray:
    r""":math:`z=r/\lVert A^{\mathsf T}r\rVert_\infty` with :math:`r=y-As` (0 if r = 0)."""
    r = y - a @ s
    g = np.abs(a.T @ r).max(initial=0.0)
    return r / g if g > 0 else np.zeros_like(y)


# --------------------------------------------------------------------------- HiGHS (matrix LP)
class BasisPursuitHighs:
    r"""The basis-pursuit LP of :func:`~mobopt.models.l1_recovery.basis_pursuit_lp`, held in one
    HiGHS object per sensing matrix and re-solved for each right-hand side.

    Only the row bounds change between columns. ``warm`` chooses the starting basis of each
    re-solve:

    * ``"logical"``: the all-logical basis. With unit costs it is dual feasible for every y, so
      dual simplex starts in phase 2 without presolve, crash or a new scaling;
    * ``"previous"``: the previous column's optimal basis (also dual feasible);
    * ``"cold"``: clear the solver and start from scratch (presolve included);
    * ``"auto"`` (the default of :func:`bp_highs_columns`): ``previous`` when the new right-hand
      side is close in direction to the last one (cosine >= ``AUTO_COSINE``), else ``logical``.

    Measured (docs/benchmarks/l1_recovery.md): on i.i.d. synthetic columns ``logical`` takes
    about as many simplex iterations as a cold start in half the time, while ``previous`` takes
    more than either (a new column's support is unrelated to the last); on the Intel readings,
    whose consecutive slots differ little, ``previous`` needs a handful of iterations.
    """

    def __init__(
        self,
        a: np.ndarray,
        *,
        solver_options: Mapping[str, Any] | None = None,
        threads: int | None = None,
    ):
        import highspy

        self.a = np.asarray(a, dtype=float)
        self.m, self.n = self.a.shape
        from mobopt.solvers.highs import apply_options, highs_options, new_highs

        h = new_highs()
        # A = Phi Psi has columns of unit norm on average: HiGHS's scaling only adds iterations
        # (57 instead of 74 simplex iterations per column at N = 256, M = 77). HiGHS refuses a
        # thread count that differs from its running scheduler, so threads is set only when given.
        apply_options(
            h,
            highs_options(
                threads=threads,
                mip=False,
                solver_options={"simplex_scale_strategy": 0, **dict(solver_options or {})},
            ),
        )
        h.passModel(basis_pursuit_lp(self.a))
        self.h = h
        self._rows = np.arange(self.m, dtype=np.int32)
        basis = highspy.HighsBasis()
        basis.col_status = [highspy.HighsBasisStatus.kLower] * (2 * self.n)
        basis.row_status = [highspy.HighsBasisStatus.kBasic] * self.m
        basis.valid = True
        self._logical = basis
        self._has_basis = False
        self._optimal = highspy.HighsModelStatus.kOptimal
        self._time_limit_status = highspy.HighsModelStatus.kTimeLimit
        self._error = highspy.HighsStatus.kError

    def solve(self, y: np.ndarray, *, warm: str = "logical", time_limit: float | None = None):
        """Solve one column; returns ``(s, z, status, simplex_iterations)``.

        ``s`` and ``z`` are None unless HiGHS reports optimal; ``status`` is ``optimal``,
        ``time_limit`` or HiGHS's model status name.
        """
        h = self.h
        y = np.asarray(y, dtype=float)
        h.changeRowsBounds(self.m, self._rows, y, y)
        if warm == "logical" or (warm == "previous" and not self._has_basis):
            h.setBasis(self._logical)
        elif warm == "cold":
            h.clearSolver()
        h.setOptionValue(
            "time_limit",
            float(h.getRunTime() + max(time_limit, 1e-3))
            if time_limit is not None
            else float("inf"),
        )
        run_status = h.run()
        status = h.getModelStatus()
        iters = int(h.getInfo().simplex_iteration_count)
        self._has_basis = status == self._optimal
        if status != self._optimal:
            name = (
                "time_limit" if status == self._time_limit_status else h.modelStatusToString(status)
            )
            if run_status == self._error:
                name = f"error ({name})"
            return None, None, name, iters
        sol = h.getSolution()
        x = np.asarray(sol.col_value)
        z = np.asarray(sol.row_dual)
        return x[: self.n] - x[self.n :], z, "optimal", iters


def highs_version() -> str:
    from mobopt.solvers.highs import highs_version as _v

    return _v()


def bp_highs_columns(
    a: np.ndarray,
    y: np.ndarray,
    *,
    warm: str = "auto",
    time_limit: float | None = None,
    solver_options: Mapping[str, Any] | None = None,
    threads: int | None = None,
) -> ColumnRun:
    """Basis pursuit for every column of ``y`` with one :class:`BasisPursuitHighs` (see there)."""
    if warm not in WARM_MODES:
        raise ValueError(f"warm must be one of {', '.join(WARM_MODES)}, got {warm!r}")
    m, n = a.shape
    t_cols = y.shape[1]
    deadline = _deadline(time_limit)
    lp = BasisPursuitHighs(a, solver_options=solver_options, threads=threads)
    s = np.zeros((n, t_cols))
    z = np.zeros((m, t_cols))
    solved = np.zeros(t_cols, dtype=bool)
    statuses, iters, times = [], np.zeros(t_cols, dtype=int), np.zeros(t_cols)
    pinv = None
    stop = Stop.CONVERGED
    used_previous = 0
    for t in range(t_cols):
        t0 = time.perf_counter()
        remaining = deadline - t0
        st = None
        if remaining > 0:
            mode = warm
            if warm == "auto":
                prev = y[:, t - 1] if t else None
                cos = 0.0
                if prev is not None:
                    den = np.linalg.norm(prev) * np.linalg.norm(y[:, t])
                    cos = float(prev @ y[:, t] / den) if den > 0 else 0.0
                mode = "previous" if cos >= AUTO_COSINE else "logical"
                used_previous += mode == "previous"
            col_s, col_z, st, iters[t] = lp.solve(
                y[:, t], warm=mode, time_limit=None if math.isinf(remaining) else remaining
            )
        if st == "optimal":
            s[:, t], z[:, t], solved[t] = col_s, col_z, True
        else:
            if pinv is None:
                pinv = np.linalg.pinv(a)
            s[:, t], z[:, t] = _fallback_column(a, y[:, t], pinv)
            st = st or "not_started"
            if st in ("time_limit", "not_started"):
                stop = Stop.TIME_LIMIT
        statuses.append(st)
        times[t] = time.perf_counter() - t0
    extra: dict[str, Any] = {"warm": warm}
    if warm == "auto":
        extra["previous_basis_share"] = used_previous / max(t_cols, 1)
    return ColumnRun(
        s,
        z,
        solved,
        statuses,
        iters,
        times,
        stop=stop,
        solver="highs",
        solver_version=highs_version(),
        extra=extra,
    )


# --------------------------------------------------------------------------- cvxpy back-ends
def _inaccurate_note(statuses: list[str], messages: set[str]) -> str:
    notes = {m for m in messages if "optimal_inaccurate" not in m}
    k = sum(st == "optimal_inaccurate" for st in statuses)
    if k:
        notes.add(
            f"{k} of {len(statuses)} columns optimal_inaccurate (trusted only through the certificate)"
        )
    return "; ".join(sorted(notes))


def _conic_column_loop(
    a: np.ndarray,
    y: np.ndarray,
    model,
    *,
    solver: str,
    time_limit: float | None,
    solver_options: Mapping[str, Any] | None,
    extract,
    trivial=None,
    failure_messages: bool = True,
) -> ColumnRun:
    """The per-column loop of the cvxpy back-ends: set the Parameter ``model.y``, solve, and take
    ``(s, z) = extract(outcome, y_t)`` from a solved model (``extract`` returns None when the model
    holds no usable answer); otherwise, or when the time budget is spent, the column gets the
    least-squares fallback. ``trivial(y_t)`` true marks a column solved by s = 0, z = 0 without a
    solve. ``failure_messages`` keeps the solver's message of a column that has no answer."""
    from mobopt.solvers.conic import solve_conic, solver_version

    m, n = a.shape
    t_cols = y.shape[1]
    deadline = _deadline(time_limit)
    s = np.zeros((n, t_cols))
    z = np.zeros((m, t_cols))
    solved = np.zeros(t_cols, dtype=bool)
    statuses, iters, times = [], np.zeros(t_cols, dtype=int), np.zeros(t_cols)
    pinv = None
    stop = Stop.CONVERGED
    messages = set()
    for t in range(t_cols):
        t0 = time.perf_counter()
        yt = y[:, t]
        if trivial is not None and trivial(yt):
            statuses.append("trivial")
            solved[t] = True
            times[t] = time.perf_counter() - t0
            continue
        remaining = deadline - t0
        out = None
        if remaining > 0:
            model.y.value = yt
            out = solve_conic(
                model.problem,
                solver=solver,
                time_limit=None if math.isinf(remaining) else remaining,
                solver_options=solver_options,
            )
            iters[t] = out.iterations or 0
        col = extract(out, yt) if out is not None and out.has_solution else None
        if col is not None:
            s[:, t], z[:, t] = col
            solved[t] = True
            statuses.append(out.raw_status)
            if out.message:
                messages.add(out.message)
        else:
            if pinv is None:
                pinv = np.linalg.pinv(a)
            s[:, t], z[:, t] = _fallback_column(a, yt, pinv)
            statuses.append(out.raw_status if out is not None else "not_started")
            if out is None or out.stop == Stop.TIME_LIMIT:
                stop = Stop.TIME_LIMIT
            elif failure_messages and out.message:
                messages.add(out.message)
        times[t] = time.perf_counter() - t0
    return ColumnRun(
        s,
        z,
        solved,
        statuses,
        iters,
        times,
        stop=stop,
        message=_inaccurate_note(statuses, messages),
        solver=solver.lower(),
        solver_version=solver_version(solver),
    )


def bp_conic_columns(
    a: np.ndarray,
    y: np.ndarray,
    *,
    solver: str = "clarabel",
    time_limit: float | None = None,
    solver_options: Mapping[str, Any] | None = None,
) -> ColumnRun:
    """Basis pursuit per column through cvxpy (one compiled problem, ``y`` a Parameter)."""
    model = build_basis_pursuit_conic(a)
    (measure,) = model.constraints

    def extract(out, yt):
        if measure.dual_value is None:
            return None
        return model.s.value, -np.asarray(measure.dual_value, dtype=float)

    return _conic_column_loop(
        a,
        y,
        model,
        solver=solver,
        time_limit=time_limit,
        solver_options=solver_options,
        extract=extract,
    )


def bpdn_socp_columns(
    a: np.ndarray,
    y: np.ndarray,
    epsilon: float,
    *,
    solver: str = "clarabel",
    time_limit: float | None = None,
    solver_options: Mapping[str, Any] | None = None,
) -> ColumnRun:
    r"""Basis pursuit denoising (SOCP) per column; the certificate is the vector part of the
    cone's dual (or :math:`z=r/\lVert A^{\mathsf T}r\rVert_\infty` from the residual when the
    solver gives none).

    With :math:`\varepsilon=0` the cone has no interior; the equality form
    (:func:`bp_conic_columns`) is solved instead.
    """
    if epsilon <= 0:
        run = bp_conic_columns(
            a, y, solver=solver, time_limit=time_limit, solver_options=solver_options
        )
        run.message = "; ".join(
            filter(None, [run.message, "epsilon = 0: solved as basis pursuit (equality)"])
        )
        return run
    m = a.shape[0]
    model = build_bpdn_socp(a)
    (fit,) = model.constraints
    model.epsilon.value = float(epsilon)

    def extract(out, yt):
        s_t = model.s.value
        dual = fit.dual_value
        vec = None
        if dual is not None:
            vec = np.asarray(
                dual[1] if isinstance(dual, (list, tuple)) else np.ravel(dual)[1:], dtype=float
            ).ravel()
        return s_t, (vec if vec is not None and vec.size == m else _residual_dual(a, yt, s_t))

    # s = 0 is feasible, hence optimal, when ||y_t|| <= epsilon; z = 0 proves it
    return _conic_column_loop(
        a,
        y,
        model,
        solver=solver,
        time_limit=time_limit,
        solver_options=solver_options,
        extract=extract,
        trivial=lambda yt: np.linalg.norm(yt) <= epsilon,
        failure_messages=False,
    )


def _osqp_polish_key() -> str:
    """OSQP >= 1.0 renamed ``polish`` to ``polishing``."""
    try:
        import osqp

        major = int(str(getattr(osqp, "__version__", "0")).split(".")[0])
    except (ImportError, ValueError):
        major = 0
    return "polishing" if major >= 1 else "polish"


def lasso_columns(
    a: np.ndarray,
    y: np.ndarray,
    targets: np.ndarray,
    *,
    epsilon: float = 0.0,
    lam: float | None = None,
    lam_ratio: float = 1e-3,
    solver: str = "osqp",
    max_solves: int = 12,
    rtol: float = 1e-2,
    time_limit: float | None = None,
    solver_options: Mapping[str, Any] | None = None,
) -> ColumnRun:
    r"""LASSO per column: :math:`\lambda` searched on the Pareto curve (noisy data) or a small
    :math:`\lambda` followed by a least-squares refit (noiseless data).

    *Noisy* (:math:`\varepsilon>0`): the residual :math:`\phi(\lambda)=\lVert As_\lambda-y\rVert_2`
    is increasing with :math:`\phi(\lVert A^{\mathsf T}y\rVert_\infty)=\lVert y\rVert_2`; it is
    driven into :math:`[(1-r_{tol})\,t_t,\ t_t]` (:math:`t_t` = ``targets[t]``) by safeguarded
    linear interpolation between a feasible and an infeasible :math:`\lambda` (at most
    ``max_solves`` warm-started OSQP solves; :math:`\phi` is linear in :math:`\lambda` while the
    active set is fixed, so two or three usually suffice). The largest feasible :math:`\lambda`
    found is kept: its solution solves basis pursuit denoising for
    :math:`\varepsilon'=\phi(\lambda)\le\varepsilon`.

    *Noiseless*: one solve at :math:`\lambda=` ``lam_ratio`` :math:`\cdot\lVert A^{\mathsf
    T}y\rVert_\infty`, then the least-squares refit on its support (exact when the support holds
    the true one), or else the minimum-norm correction :math:`s+A^+(y-As)`, so the estimate meets
    :math:`As=y`.

    In both cases the certificate is :math:`z=r_\lambda/\lVert A^{\mathsf T}r_\lambda\rVert_\infty`
    from the LASSO residual (for the LASSO optimum, :math:`\lVert A^{\mathsf T}r_\lambda
    \rVert_\infty=\lambda`). A fixed ``lam`` replaces the search by one solve per column.
    """
    from mobopt.solvers.conic import solve_conic, solver_version

    m, n = a.shape
    t_cols = y.shape[1]
    model = build_lasso(a)
    opts = {"eps_abs": 1e-6, "eps_rel": 1e-6, _osqp_polish_key(): True, "max_iter": 20000}
    opts.update(dict(solver_options or {}))
    deadline = _deadline(time_limit)
    s = np.zeros((n, t_cols))
    z = np.zeros((m, t_cols))
    solved = np.zeros(t_cols, dtype=bool)
    statuses, iters, times = [], np.zeros(t_cols, dtype=int), np.zeros(t_cols)
    lams = np.full(t_cols, np.nan)
    pinv = None
    stop = Stop.CONVERGED
    timed_out = False
    refits = 0

    def run_lam(value: float):
        model.lam.value = float(value)
        rem = deadline - time.perf_counter()
        if rem <= 0:
            return None, None
        out = solve_conic(
            model.problem,
            solver=solver,
            time_limit=None if math.isinf(rem) else rem,
            solver_options=opts,
            warm_start=True,
        )
        if not out.has_solution:
            return None, out
        return np.asarray(model.s.value, dtype=float), out

    for t in range(t_cols):
        t0 = time.perf_counter()
        yt = y[:, t]
        target = float(targets[t])
        ynorm = float(np.linalg.norm(yt))
        lam_max = float(np.abs(a.T @ yt).max(initial=0.0))
        best = None  # (lambda, lasso solution, estimate)
        nsolve = 0
        raw = "optimal"
        if ynorm <= target or lam_max == 0:
            best = (lam_max, np.zeros(n), np.zeros(n))
            raw = "trivial"
        elif timed_out:
            raw = "not_started"
        else:
            model.y.value = yt
            if lam is not None or epsilon <= 0:
                value = float(lam) if lam is not None else lam_ratio * lam_max
                sv, out = run_lam(value)
                nsolve = 1
                if sv is None:
                    timed_out = out is None or out.stop == Stop.TIME_LIMIT
                    raw = "time_limit" if timed_out else out.raw_status
                else:
                    raw = out.raw_status
                    est = sv
                    if epsilon <= 0 and np.linalg.norm(a @ sv - yt) > target:
                        if pinv is None:
                            pinv = np.linalg.pinv(a)
                        supp = np.flatnonzero(np.abs(sv) > 1e-9 * max(np.abs(sv).max(), 1e-300))
                        est = None
                        if 0 < supp.size <= m:
                            cand = np.zeros(n)
                            cand[supp] = np.linalg.lstsq(a[:, supp], yt, rcond=None)[0]
                            if np.linalg.norm(a @ cand - yt) <= target:
                                est = cand
                                refits += 1
                        if est is None:
                            est = sv + pinv @ (yt - a @ sv)
                    best = (value, sv, est)
            else:
                lo, hi = (0.0, 0.0), (lam_max, ynorm)
                guess = lam_max * target / ynorm
                while nsolve < max_solves:
                    sv, out = run_lam(guess)
                    nsolve += 1
                    if sv is None:
                        timed_out = out is None or out.stop == Stop.TIME_LIMIT
                        raw = "time_limit" if timed_out else out.raw_status
                        break
                    raw = out.raw_status
                    phi = float(np.linalg.norm(a @ sv - yt))
                    if phi <= target:
                        if best is None or guess > best[0]:
                            best = (guess, sv, sv)
                        lo = (guess, phi)
                        if phi >= (1.0 - rtol) * target:
                            break
                    else:
                        hi = (guess, phi)
                    (l0, p0), (l1, p1) = lo, hi
                    nxt = l0 + (target * (1 - rtol / 2) - p0) * (l1 - l0) / max(p1 - p0, 1e-300)
                    width = l1 - l0
                    if not (l0 + 0.02 * width < nxt < l1 - 0.02 * width):
                        nxt = math.sqrt(l0 * l1) if l0 > 0 else 0.5 * (l0 + l1)
                    guess = nxt
                if best is None and raw == "optimal":
                    raw = "no_feasible_lambda"
        statuses.append(raw)
        iters[t] = nsolve
        if best is not None:
            lams[t], sv, s[:, t] = best
            z[:, t] = _residual_dual(a, yt, sv)
            solved[t] = True
        else:
            if pinv is None:
                pinv = np.linalg.pinv(a)
            s[:, t], z[:, t] = _fallback_column(a, yt, pinv)
        if timed_out:
            stop = Stop.TIME_LIMIT
        times[t] = time.perf_counter() - t0
    return ColumnRun(
        s,
        z,
        solved,
        statuses,
        iters,
        times,
        stop=stop,
        solver=solver.lower(),
        solver_version=solver_version(solver),
        extra={
            "lambda_median": float(np.nanmedian(lams)) if np.any(np.isfinite(lams)) else None,
            "solves_per_column": float(iters.mean()) if t_cols else 0.0,
            "refits": refits,
        },
    )


# --------------------------------------------------------------------------- greedy pursuits
def _least_squares(a_sub: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Least squares on a few columns (minimum-norm when there are more columns than rows) by a
    Cholesky factor of the Gram matrix when it is well conditioned, the usual case in the
    pursuits, else LAPACK's lstsq."""
    from scipy.linalg import LinAlgError, cho_factor, cho_solve

    m, k = a_sub.shape
    tall = k <= m
    g = a_sub.T @ a_sub if tall else a_sub @ a_sub.T  # underdetermined: minimum-norm solution
    try:
        c = cho_factor(g, check_finite=False)
        d = np.diag(c[0])
        if d.size and d.min() > 1e-6 * d.max():
            return (
                cho_solve(c, a_sub.T @ y, check_finite=False)
                if tall
                else a_sub.T @ cho_solve(c, y, check_finite=False)
            )
    except LinAlgError:
        pass
    return np.linalg.lstsq(a_sub, y, rcond=None)[0]


def omp_support_cap(m: int, n: int, factor: float = 1.0) -> int:
    r"""Default OMP support cap :math:`\min(M,\lceil f\,\rho_W(M/N)\,M\rceil)`."""
    return int(min(m, max(1, math.ceil(factor * weak_threshold(m / n) * m))))


def omp_columns(a: np.ndarray, y: np.ndarray, tol: np.ndarray, cap: int) -> ColumnRun:
    r"""Orthogonal matching pursuit on all columns at once.

    Each round computes the correlations :math:`A_n^{\mathsf T}R` of every active column in one
    matrix product (:math:`A_n` = A with unit columns), adds the best atom of each column,
    orthogonalises it against that column's chosen atoms (classical Gram–Schmidt, twice, batched
    over columns) and updates the residuals. A column stops when :math:`\lVert r_t\rVert_2\le`
    ``tol[t]``, when its support reaches ``cap`` or when the new atom is numerically dependent.
    The coefficients are the least-squares fit on the final support.

    Notes
    -----
    Guarantee: exact recovery of every k-sparse signal when the mutual coherence satisfies
    :math:`\mu<1/(2k-1)` (Tropp 2004), and with high probability for Gaussian A when
    :math:`M\gtrsim 2k\ln N` (Tropp and Gilbert 2007). Empirically OMP's transition lies below
    basis pursuit's for ±1 amplitudes and can lie above it for Gaussian amplitudes. Time
    :math:`O(\mathrm{cap}\cdot T\,MN + T\,M\,\mathrm{cap}^2)`.

    References
    ----------
    .. [1] Pati, Y. C., R. Rezaiifar, and P. S. Krishnaprasad. 1993. "Orthogonal matching
       pursuit: recursive function approximation with applications to wavelet decomposition."
       Asilomar Conference. doi:10.1109/ACSSC.1993.342465
    .. [2] Tropp, J. A., and A. C. Gilbert. 2007. "Signal Recovery From Random Measurements Via
       Orthogonal Matching Pursuit." IEEE Transactions on Information Theory 53 (12): 4655–4666.
       doi:10.1109/TIT.2007.909108
    """
    m, n = a.shape
    t_cols = y.shape[1]
    cap = int(max(0, min(cap, m, n)))
    norms = np.linalg.norm(a, axis=0)
    an = a / np.where(norms > 0, norms, 1.0)
    r = np.array(y, dtype=float, copy=True)
    q_all = np.zeros((t_cols, m, max(cap, 1)))
    support = np.zeros((t_cols, max(cap, 1)), dtype=int)
    size = np.zeros(t_cols, dtype=int)
    active = np.linalg.norm(r, axis=0) > tol
    t0 = time.perf_counter()
    for it in range(cap):
        act = np.flatnonzero(active)
        if act.size == 0:
            break
        c = an.T @ r[:, act]
        if it:
            c[support[act, :it].T, np.arange(act.size)[None, :]] = 0.0
        j = np.argmax(np.abs(c), axis=0)
        q = an[:, j].copy()
        if it:
            qa = q_all[act, :, :it]
            for _ in range(2):
                coef = np.einsum("amk,ma->ak", qa, q)
                q -= np.einsum("amk,ak->ma", qa, coef)
        qn = np.linalg.norm(q, axis=0)
        ok = qn > 1e-10
        good = act[ok]
        q = q[:, ok] / qn[ok]
        q_all[good, :, it] = q.T
        support[good, it] = j[ok]
        size[good] += 1
        rg = r[:, good]
        rg -= q * np.sum(q * rg, axis=0)
        r[:, good] = rg
        active[act] = False
        active[good] = np.linalg.norm(rg, axis=0) > tol[good]
    s = np.zeros((n, t_cols))
    for t in range(t_cols):
        k = size[t]
        if k:
            idx = support[t, :k]
            s[idx, t] = _least_squares(a[:, idx], y[:, t])
    elapsed = time.perf_counter() - t0
    resid = np.linalg.norm(a @ s - y, axis=0)
    solved = resid <= tol
    statuses = [
        "converged" if ok_ else ("support_cap" if size[t] >= cap else "dependent_atom")
        for t, ok_ in enumerate(solved)
    ]
    return ColumnRun(
        s,
        None,
        solved,
        statuses,
        size.copy(),
        np.full(t_cols, elapsed / max(t_cols, 1)),
        stop=Stop.COMPLETED,
        extra={"support_cap": cap},
    )


def cosamp_default_sparsity(m: int, n: int) -> int:
    r"""Default CoSaMP sparsity :math:`\max(1,\min(\lfloor\rho_W(M/N)M\rfloor,\lfloor M/3\rfloor))`
    (its least-squares step fits 3s atoms, which needs 3s <= M)."""
    return int(max(1, min(math.floor(weak_threshold(m / n) * m), m // 3)))


def cosamp_columns(
    a: np.ndarray,
    y: np.ndarray,
    sparsity: int,
    tol: np.ndarray,
    *,
    max_iter: int = 50,
    time_limit: float | None = None,
) -> ColumnRun:
    r"""Compressive sampling matching pursuit (CoSaMP) on all columns.

    Per iteration and column: proxy :math:`A^{\mathsf T}r`, merge its 2s largest entries with the
    current support, least squares on the merged set, prune to the s largest, update the
    residual. The proxies of all active columns are one matrix product. A column stops when
    :math:`\lVert r_t\rVert\le` ``tol[t]``, after 3 iterations without a decrease of its best
    residual, or at ``max_iter`` (then ``stop = iteration_limit``). The best iterate is kept.

    Notes
    -----
    Guarantee (Needell and Tropp 2009): if A has restricted isometry constant
    :math:`\delta_{4s}\le0.1`, each iteration contracts the error to
    :math:`\le 0.5\lVert x-x^{(i)}\rVert+O(\lVert x-x_s\rVert_1/\sqrt s+\lVert e\rVert)`.
    Time per iteration :math:`O(T\,MN + T\,M s^2)`.

    References
    ----------
    .. [1] Needell, D., and J. A. Tropp. 2009. "CoSaMP: Iterative signal recovery from incomplete
       and inaccurate samples." Applied and Computational Harmonic Analysis 26 (3): 301–321.
       doi:10.1016/j.acha.2008.07.002
    """
    m, n = a.shape
    t_cols = y.shape[1]
    s_k = int(max(1, min(sparsity, n)))
    deadline = _deadline(time_limit)
    x = np.zeros((n, t_cols))
    best_x = x.copy()
    r = np.array(y, dtype=float, copy=True)
    best_rn = np.linalg.norm(r, axis=0)
    stall = np.zeros(t_cols, dtype=int)
    its = np.zeros(t_cols, dtype=int)
    active = best_rn > tol
    capped = False
    timed_out = False
    t0 = time.perf_counter()
    two_s = min(2 * s_k, n)
    for _it in range(int(max_iter)):
        act = np.flatnonzero(active)
        if act.size == 0:
            break
        if time.perf_counter() > deadline:
            timed_out = True
            break
        proxy = a.T @ r[:, act]
        omega = np.argpartition(-np.abs(proxy), two_s - 1, axis=0)[:two_s]
        for col, t in enumerate(act):
            cand = np.union1d(omega[:, col], np.flatnonzero(x[:, t]))
            b = _least_squares(a[:, cand], y[:, t])
            new = np.zeros(n)
            if cand.size > s_k:
                keep = np.argpartition(-np.abs(b), s_k - 1)[:s_k]
                new[cand[keep]] = b[keep]
            else:
                new[cand] = b
            x[:, t] = new
        r[:, act] = y[:, act] - a @ x[:, act]
        rn = np.linalg.norm(r[:, act], axis=0)
        its[act] += 1
        better = rn < best_rn[act] * (1 - 1e-12)
        upd = act[better]
        best_rn[upd] = rn[better]
        best_x[:, upd] = x[:, upd]
        stall[upd] = 0
        stall[act[~better]] += 1
        active[act] = (best_rn[act] > tol[act]) & (stall[act] < 3)
    if np.any(active):
        capped = not timed_out
    elapsed = time.perf_counter() - t0
    resid = np.linalg.norm(a @ best_x - y, axis=0)
    solved = resid <= tol
    statuses = [
        "converged" if ok else ("iteration_limit" if active[t] else "stalled")
        for t, ok in enumerate(solved)
    ]
    stop = Stop.TIME_LIMIT if timed_out else Stop.ITERATION_LIMIT if capped else Stop.COMPLETED
    return ColumnRun(
        best_x,
        None,
        solved,
        statuses,
        its,
        np.full(t_cols, elapsed / max(t_cols, 1)),
        stop=stop,
        extra={"sparsity": s_k, "max_iter": int(max_iter)},
    )


# --------------------------------------------------------------------------- Result assembly
def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_") or "instance"


@functools.lru_cache(maxsize=1)
def _scratch_dir() -> Path:
    """One scratch folder per process for the recovered-signal files; removed when the process
    exits unless a result file that names them was written (``mobopt solve --json``)."""
    from mobopt.core.files import scratch_folder

    return scratch_folder("mobopt-l1-")


def output_paths(
    inst: L1RecoveryInstance, method: str, output: str | os.PathLike | None
) -> tuple[Path, Path]:
    """Where a method writes ``(recovered, dual)``.

    ``output`` may be a file (``out.csv``; the dual goes to ``out.dual.csv``) or a directory
    (existing, or ending with a path separator), where ``<instance>.<method>.csv`` is written —
    use a directory with ``compare`` so that methods do not overwrite each other. Default: the
    directory named by the environment variable ``MOBOPT_OUTPUT_DIR`` (for harnesses that run
    many instances); without either, a temporary folder of this process (never the working
    directory: nothing is written there unless asked).
    """
    default_name = f"{_safe(inst.name)}.{_safe(method)}.csv"
    if output is None or str(output) == "":
        env = os.environ.get("MOBOPT_OUTPUT_DIR")
        path = (Path(env).expanduser() if env else _scratch_dir()) / default_name
    else:
        text = str(output)
        p = Path(text).expanduser()
        if p.is_dir() or text.endswith(("/", os.sep)):
            path = p / default_name
        else:
            path = p
    path = path.resolve()
    stem = path.name[:-4] if path.name.lower().endswith(".csv") else path.name
    return path, path.with_name(f"{stem}.dual.csv")


def _params_base(run: ColumnRun) -> dict[str, Any]:
    return {
        "column_time_median_ms": float(np.median(run.column_times) * 1e3)
        if run.column_times.size
        else 0.0,
        "iterations_median": float(np.median(run.iterations)) if run.iterations.size else 0.0,
    }


def _finish(
    inst: L1RecoveryInstance,
    method: str,
    kind: str,
    run: ColumnRun,
    wall: float,
    *,
    output,
    params: Mapping[str, Any],
    seed: int | None = None,
) -> Result:
    a, y = inst.sensing, inst.recovery_data
    s = run.s
    x_hat = inst.reconstruct(s)
    paths = output_paths(inst, method, output)
    write_matrix_csv(paths[0], x_hat)
    quality = recovery_metrics(inst, s)
    resid = np.linalg.norm(a @ s - y, axis=0)
    tol = column_tolerance(inst, y)
    feasible = resid <= tol
    objective = float(np.abs(s).sum())
    solution: dict[str, Any] = {
        "relative_error": quality["relative_error"],
        "support_recall": quality["support_recall"],
        "recovered_file": str(paths[0]),
        "columns_recovered": quality["columns_recovered"],
        "slots": inst.slots,
        "l1_norm": objective,
        "max_residual": float(resid.max(initial=0.0)),
    }
    bound = None
    messages = [run.message] if run.message else []
    n_bad = int((~feasible).sum())
    n_unsolved = int((~run.solved).sum())
    if kind == "exact":
        z = run.z if run.z is not None else np.zeros((inst.measurements, inst.slots))
        bound, infeas, _ = certificate_bound(inst, z)
        write_matrix_csv(paths[1], z)
        solution["dual_file"] = str(paths[1])
        solution["dual_bound"] = bound
        gap = (objective - bound) / max(abs(objective), 1e-9)
        solution["certificate"] = {
            "dual_bound": bound,
            "gap": gap,
            "dual_infeasibility": infeas,
            "valid": bool(n_bad == 0 and gap <= 1e-6 and n_unsolved == 0),
        }
        if n_bad == 0 and n_unsolved == 0 and gap <= 1e-6:
            status, stop = Status.OPTIMAL, Stop.CONVERGED
        elif n_bad == 0:
            status, stop = Status.FEASIBLE, run.stop
            if n_unsolved:
                why = sorted({st for st, ok in zip(run.statuses, run.solved) if not ok})
                messages.append(
                    f"{n_unsolved} of {inst.slots} columns not solved ({', '.join(why)}; "
                    "least-squares fallback)"
                )
            if gap > 1e-6:
                messages.append(
                    f"certificate gap {gap:.3g} > 1e-6"
                    + (
                        " (noisy instance: basis pursuit interpolates the noise; the model is --method socp)"
                        if inst.epsilon > 0 and method.startswith("bp-")
                        else ""
                    )
                )
        else:
            status, stop = Status.NO_SOLUTION, run.stop
            messages.append(f"{n_bad} of {inst.slots} columns violate the measurement constraint")
    else:
        if n_bad == 0:
            status, stop = Status.FEASIBLE, run.stop
        else:
            status, stop = Status.NO_SOLUTION, run.stop
            messages.append(
                f"no data-consistent estimate in {n_bad} of {inst.slots} columns "
                f"(residual above epsilon = {inst.epsilon:.3g}); estimate and errors still reported"
            )
    if quality["columns_recovered"] < 1.0 and inst.readings is None and inst.epsilon == 0:
        messages.append(
            f"recovery failed in {round((1 - quality['columns_recovered']) * inst.slots)} of "
            f"{inst.slots} columns (relative error {quality['relative_error']:.3g})"
        )
    metrics = dict(quality)
    metrics.update(
        {
            "max_residual": solution["max_residual"],
            "epsilon": inst.epsilon,
            "columns_solved": float(run.solved.mean()) if run.solved.size else 1.0,
        }
    )
    metrics.update(_params_base(run))
    for key, value in run.extra.items():
        if isinstance(value, (int, float)) or value is None:
            metrics[key] = value
    return Result(
        PROBLEM_ID,
        inst.name,
        method,
        status,
        stop,
        objective,
        bound,
        solution,
        wall,
        sense="min",
        seed=seed,
        solver=run.solver,
        solver_version=run.solver_version,
        params={
            **dict(params),
            **{k: v for k, v in run.extra.items() if not isinstance(v, (int, float))},
        },
        metrics=metrics,
        message="; ".join(messages),
    )


def _check_instance(inst) -> L1RecoveryInstance:
    if not isinstance(inst, L1RecoveryInstance):
        raise ValueError(f"expected an l1-recovery instance, got {type(inst).__name__}")
    return inst


def _targets(inst: L1RecoveryInstance) -> np.ndarray:
    """Residual targets strictly inside the evaluator's tolerance."""
    return inst.epsilon + 0.1 * FEAS_RTOL * np.linalg.norm(inst.recovery_data, axis=0)


# --------------------------------------------------------------------------- registered methods
def bp_highs_l1_recovery(
    inst,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    warm: str = "auto",
    output=None,
    threads: int | None = None,
    solver_options: Mapping[str, Any] | None = None,
) -> Result:
    r"""Basis pursuit with HiGHS: the LP of :func:`~mobopt.models.l1_recovery.build_basis_pursuit`
    in matrix form, built once for :math:`A=\Phi\Psi`, re-solved per column (``warm``: see
    :class:`BasisPursuitHighs`). On noisy instances it interpolates the noise: the result is
    feasible for the SOCP with a gap; use ``socp`` there.
    """
    inst = _check_instance(inst)
    t0 = time.perf_counter()
    run = bp_highs_columns(
        inst.sensing,
        inst.recovery_data,
        warm=warm,
        time_limit=time_limit,
        solver_options=solver_options,
        threads=threads,
    )
    return _finish(
        inst,
        "bp-highs",
        "exact",
        run,
        time.perf_counter() - t0,
        output=output,
        seed=seed,
        params={
            "time_limit": time_limit,
            "warm": warm,
            "threads": threads,
            "simplex_scale_strategy": 0,
            "solver_options": dict(solver_options or {}),
        },
    )


def bp_clarabel_l1_recovery(
    inst,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    output=None,
    solver: str = "clarabel",
    solver_options: Mapping[str, Any] | None = None,
) -> Result:
    """Basis pursuit through cvxpy (:func:`~mobopt.models.l1_recovery.build_basis_pursuit_conic`),
    interior point; the certificate is the dual of the equality constraint."""
    inst = _check_instance(inst)
    t0 = time.perf_counter()
    run = bp_conic_columns(
        inst.sensing,
        inst.recovery_data,
        solver=solver,
        time_limit=time_limit,
        solver_options=solver_options,
    )
    return _finish(
        inst,
        "bp-clarabel",
        "exact",
        run,
        time.perf_counter() - t0,
        output=output,
        seed=seed,
        params={"time_limit": time_limit, "solver_options": dict(solver_options or {})},
    )


def socp_l1_recovery(
    inst,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    output=None,
    solver: str = "clarabel",
    solver_options: Mapping[str, Any] | None = None,
) -> Result:
    """The noisy model :func:`~mobopt.models.l1_recovery.build_bpdn_socp` with the instance's
    epsilon (basis pursuit when epsilon = 0)."""
    inst = _check_instance(inst)
    t0 = time.perf_counter()
    run = bpdn_socp_columns(
        inst.sensing,
        inst.recovery_data,
        inst.epsilon,
        solver=solver,
        time_limit=time_limit,
        solver_options=solver_options,
    )
    return _finish(
        inst,
        "socp",
        "exact",
        run,
        time.perf_counter() - t0,
        output=output,
        seed=seed,
        params={
            "time_limit": time_limit,
            "epsilon": inst.epsilon,
            "solver_options": dict(solver_options or {}),
        },
    )


def lasso_l1_recovery(
    inst,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    output=None,
    lam: float | None = None,
    lam_ratio: float = 1e-3,
    max_solves: int = 12,
    rtol: float = 1e-2,
    solver_options: Mapping[str, Any] | None = None,
) -> Result:
    r"""The LASSO (:func:`~mobopt.models.l1_recovery.build_lasso`) solved with OSQP.

    On noisy data :math:`\lambda` is searched per column (:func:`lasso_columns`) so that the
    residual lands in :math:`[(1-r_{tol})\varepsilon,\varepsilon]`; on noiseless data one solve at
    ``lam_ratio`` times :math:`\lVert A^{\mathsf T}y\rVert_\infty` is refitted by least squares
    to meet :math:`As=y`. The bound comes from the LASSO residual certificate, so the result is
    ``optimal`` only when that closes the gap to 1e-6 (rarely: the search stops within ``rtol`` of
    the target, and the noiseless bound is off by about ``lam_ratio``); otherwise ``feasible``
    with the bound and its gap.
    """
    inst = _check_instance(inst)
    if lam is not None and not float(lam) > 0:
        raise ValueError(f"lam must be > 0, got {lam}")
    t0 = time.perf_counter()
    run = lasso_columns(
        inst.sensing,
        inst.recovery_data,
        _targets(inst),
        epsilon=inst.epsilon,
        lam=lam,
        lam_ratio=float(lam_ratio),
        max_solves=int(max_solves),
        rtol=float(rtol),
        time_limit=time_limit,
        solver_options=solver_options,
    )
    return _finish(
        inst,
        "lasso",
        "exact",
        run,
        time.perf_counter() - t0,
        output=output,
        seed=seed,
        params={
            "time_limit": time_limit,
            "lam": lam,
            "lam_ratio": float(lam_ratio),
            "max_solves": int(max_solves),
            "rtol": float(rtol),
            "solver_options": dict(solver_options or {}),
        },
    )


def omp_l1_recovery(
    inst,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    output=None,
    support_cap: float = 1.0,
    max_support: int | None = None,
) -> Result:
    r"""OMP (:func:`omp_columns`) stopping at :math:`\lVert r_t\rVert\le\varepsilon` (plus a
    1e-7 relative floor) or at the support cap
    :math:`\lceil f\rho_W(\delta)M\rceil` (``support_cap`` = f, or ``max_support``)."""
    inst = _check_instance(inst)
    cap = (
        int(max_support)
        if max_support is not None
        else omp_support_cap(inst.measurements, inst.nodes, float(support_cap))
    )
    t0 = time.perf_counter()
    run = omp_columns(inst.sensing, inst.recovery_data, _targets(inst), cap)
    return _finish(
        inst,
        "omp",
        "heuristic",
        run,
        time.perf_counter() - t0,
        output=output,
        seed=seed,
        params={"support_cap": float(support_cap), "max_support": cap},
    )


def cosamp_l1_recovery(
    inst,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    output=None,
    sparsity: int | None = None,
    max_iter: int = 50,
) -> Result:
    r"""CoSaMP (:func:`cosamp_columns`) with sparsity ``sparsity`` (default
    :func:`cosamp_default_sparsity`) and at most ``max_iter`` iterations."""
    inst = _check_instance(inst)
    k = (
        int(sparsity)
        if sparsity is not None
        else cosamp_default_sparsity(inst.measurements, inst.nodes)
    )
    if k < 1:
        raise ValueError(f"sparsity must be >= 1, got {sparsity}")
    t0 = time.perf_counter()
    run = cosamp_columns(
        inst.sensing,
        inst.recovery_data,
        k,
        _targets(inst),
        max_iter=int(max_iter),
        time_limit=time_limit,
    )
    return _finish(
        inst,
        "cosamp",
        "heuristic",
        run,
        time.perf_counter() - t0,
        output=output,
        seed=seed,
        params={"sparsity": k, "max_iter": int(max_iter)},
    )


# the entry points' earlier names (method entry points are named <method>_<problem>)
solve_bp_highs = bp_highs_l1_recovery
solve_bp_clarabel = bp_clarabel_l1_recovery
solve_socp = socp_l1_recovery
solve_lasso = lasso_l1_recovery
solve_omp = omp_l1_recovery
solve_cosamp = cosamp_l1_recovery
