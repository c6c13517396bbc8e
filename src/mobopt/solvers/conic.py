"""Solve a cvxpy problem with a named conic/QP solver (Clarabel, OSQP, SCS) and map its status.

The one place where mobopt's option vocabulary (``time_limit`` in float seconds, raw
``solver_options``) is translated to cvxpy/solver names, and where cvxpy's status strings become
mobopt's two axes:

=========================  ===============  ==================================================
cvxpy status               Status           Stop
=========================  ===============  ==================================================
optimal                    optimal          converged
optimal_inaccurate         feasible         converged (reduced accuracy: the caller decides,
                                            e.g. from a certificate, whether to trust it)
infeasible(_inaccurate)    infeasible       converged
unbounded(_inaccurate)     unbounded        converged
infeasible_or_unbounded    infeasible       converged (message says which is unknown)
user_limit                 feasible if the  time_limit when the run used the time limit,
                           solver left      iteration_limit otherwise
                           values, else
                           no_solution
solver_error / exception   error            error
=========================  ===============  ==================================================

The run never raises because the answer was not optimal; a missing solver raises
:class:`~mobopt.core.errors.SolverUnavailableError`.
"""

from __future__ import annotations

import functools
import time
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from mobopt.core.errors import SolverUnavailableError
from mobopt.core.results import Result, Status, Stop, relative_gap

__all__ = ["ConicOutcome", "solve_conic", "conic_result", "solver_version", "map_cvxpy_status"]

_TIME_OPTION = {
    "CLARABEL": "time_limit",
    "OSQP": "time_limit",
    "SCS": "time_limit_secs",
    "ECOS": None,
    "HIGHS": "time_limit",
}


@dataclass
class ConicOutcome:
    """What one cvxpy solve produced; variable values stay in the cvxpy problem."""

    status: Status
    stop: Stop
    objective: float | None
    has_solution: bool
    wall_time: float
    solver: str
    solver_version: str
    raw_status: str
    iterations: int | None = None
    options: dict[str, Any] = field(default_factory=dict)
    message: str = ""


def solver_version(name: str) -> str:
    """Version string of a cvxpy back-end package (``clarabel``, ``osqp``, ``scs``)."""
    import importlib

    key = name.lower()
    try:
        mod = importlib.import_module(key)
        return str(getattr(mod, "__version__", "") or "unknown")
    except ImportError:
        return "unavailable"


def map_cvxpy_status(
    raw: str, *, has_values: bool, used_time: float, time_limit: float | None
) -> tuple[Status, Stop, str]:
    """Map a cvxpy status string to ``(Status, Stop, message)`` (see the module table)."""
    import cvxpy as cp

    s = cp.settings
    if raw == s.OPTIMAL:
        return Status.OPTIMAL, Stop.CONVERGED, ""
    if raw == s.OPTIMAL_INACCURATE:
        return (
            (Status.FEASIBLE if has_values else Status.NO_SOLUTION),
            Stop.CONVERGED,
            "solver reports optimal_inaccurate (reduced accuracy)",
        )
    if raw in (s.INFEASIBLE, s.INFEASIBLE_INACCURATE):
        return (
            Status.INFEASIBLE,
            Stop.CONVERGED,
            "" if raw == s.INFEASIBLE else "infeasible (inaccurate)",
        )
    if raw in (s.UNBOUNDED, s.UNBOUNDED_INACCURATE):
        return (
            Status.UNBOUNDED,
            Stop.CONVERGED,
            "" if raw == s.UNBOUNDED else "unbounded (inaccurate)",
        )
    if raw == getattr(s, "INFEASIBLE_OR_UNBOUNDED", "infeasible_or_unbounded"):
        return Status.INFEASIBLE, Stop.CONVERGED, "infeasible or unbounded (not told apart)"
    if raw == s.USER_LIMIT:
        hit_time = time_limit is not None and used_time >= 0.8 * time_limit
        return (
            (Status.FEASIBLE if has_values else Status.NO_SOLUTION),
            (Stop.TIME_LIMIT if hit_time else Stop.ITERATION_LIMIT),
            f"solver stopped at a limit ({raw})",
        )
    return Status.ERROR, Stop.ERROR, f"solver status {raw}"


@functools.lru_cache(maxsize=1)
def installed_conic_solvers() -> tuple[str, ...]:
    """cvxpy's installed solvers, asked once per process (the query costs about 1.4 ms, which a
    per-column loop would pay on every column)."""
    import cvxpy as cp

    return tuple(cp.installed_solvers())


def solve_conic(
    problem,
    *,
    solver: str = "clarabel",
    time_limit: float | None = None,
    solver_options: Mapping[str, Any] | None = None,
    warm_start: bool = False,
) -> ConicOutcome:
    """Solve ``problem`` (a ``cvxpy.Problem``) with ``solver`` and map the result.

    Parameters
    ----------
    problem : cvxpy.Problem
    solver : str
        ``clarabel`` (interior point, SOCP/LP), ``osqp`` (ADMM, QP), ``scs``.
    time_limit : float, optional
        Seconds, passed as the solver's own time-limit option.
    solver_options : mapping, optional
        Raw solver settings (``{"eps_abs": 1e-9, "polish": True}`` for OSQP, ...).
    warm_start : bool
        Ask cvxpy to warm-start from the previous solution (OSQP honours it).

    Returns
    -------
    ConicOutcome
    """
    import cvxpy as cp

    name = solver.upper()
    if name not in installed_conic_solvers():
        raise SolverUnavailableError(
            f"cvxpy solver {solver} is not installed (have: {', '.join(installed_conic_solvers())})"
        )
    opts: dict[str, Any] = dict(solver_options or {})
    key = _TIME_OPTION.get(name)
    if time_limit is not None and key:
        opts[key] = float(max(time_limit, 1e-3))
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver=name, warm_start=warm_start, **opts)
    except cp.error.SolverError as exc:
        return ConicOutcome(
            Status.ERROR,
            Stop.ERROR,
            None,
            False,
            time.perf_counter() - t0,
            solver.lower(),
            solver_version(solver),
            "solver_error",
            options=opts,
            message=f"{name} failed: {exc}",
        )
    wall = time.perf_counter() - t0
    raw = str(problem.status)
    has_values = all(v.value is not None for v in problem.variables())
    status, stop, msg = map_cvxpy_status(
        raw, has_values=has_values, used_time=wall, time_limit=time_limit
    )
    value = problem.value
    objective = (
        float(value)
        if has_values and value is not None and status in (Status.OPTIMAL, Status.FEASIBLE)
        else None
    )
    stats = problem.solver_stats
    return ConicOutcome(
        status,
        stop,
        objective,
        has_values and status in (Status.OPTIMAL, Status.FEASIBLE),
        wall,
        solver.lower(),
        solver_version(solver),
        raw,
        getattr(stats, "num_iters", None),
        opts,
        msg,
    )


def conic_result(
    outcome: ConicOutcome,
    *,
    problem_id: str,
    instance: str,
    method: str,
    solution: Mapping[str, Any] | None,
    bound: float | None = None,
    sense: str = "min",
    params: Mapping[str, Any] | None = None,
    seed: int | None = None,
) -> Result:
    """A :class:`Result` from one :class:`ConicOutcome` (for problems that are one cvxpy solve).

    ``bound`` defaults to the objective when the solver proved optimality; an
    ``optimal_inaccurate`` end is reported ``feasible`` without a bound unless one is given.
    """
    status = outcome.status
    if bound is None and status == Status.OPTIMAL:
        bound = outcome.objective
    gap = relative_gap(outcome.objective, bound)
    if status == Status.OPTIMAL and gap is not None and gap > 1e-6:
        status = Status.FEASIBLE
    return Result(
        problem_id,
        instance,
        method,
        status,
        outcome.stop,
        outcome.objective,
        bound,
        solution if outcome.has_solution else None,
        outcome.wall_time,
        sense=sense,
        seed=seed,
        solver=outcome.solver,
        solver_version=outcome.solver_version,
        params={**dict(params or {}), "solver_options": outcome.options},
        message=outcome.message,
    )
