"""Methods of ``set-cover`` and ``max-cover``: exact (HiGHS), greedy, lazy greedy, random.

Each wraps the generic machinery of :mod:`mobopt.solvers.coverage` (columns = sites, rows =
points) and returns a :class:`~mobopt.core.results.Result` whose solution is
``{"columns": [ids]}``. ``exact`` uses ``backend="auto"``, the highspy matrix path;
``--option backend=pyomo`` solves the declared Pyomo model instead (the same optimum).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop
from mobopt.instances.cover import MaxCoverInstance, SetCoverInstance
from mobopt.solvers.coverage import (
    CERTIFICATE_ITERATIONS,
    CoverOutcome,
    greedy_max_cover,
    greedy_partial_cover,
    harmonic,
    lagrangian_bound,
    random_max_cover,
    solve_max_cover,
    solve_partial_cover,
    submodular_bound,
)

__all__ = [
    "exact_set_cover",
    "greedy_set_cover",
    "exact_max_cover",
    "greedy_max_cover_method",
    "random_max_cover_method",
]


def _exact_kwargs(
    inst, mip_gap, threads, backend, solver_options, warm_start, start_columns
) -> dict[str, Any]:
    """Method options -> keywords of the coverage solvers. ``warm_start`` (bool) starts HiGHS from
    the greedy placement; ``start_columns`` (column ids) gives the start explicitly instead."""
    start = None
    if start_columns is not None:
        start, problems = inst.indices_of(start_columns)
        if problems:
            raise InstanceError(f"start_columns: {problems[0]}", "option start_columns")
    return dict(
        mip_gap=mip_gap,
        threads=threads,
        backend=backend,
        solver_options=solver_options,
        greedy_start=bool(warm_start),
        warm_start=start,
    )


def _result(inst, method: str, out: CoverOutcome, sense: str, seed) -> Result:
    solution = {"columns": inst.ids_of(out.sites)} if out.has_solution else None
    return Result(
        inst.problem,
        inst.name,
        method,
        out.status,
        out.stop,
        out.objective,
        out.bound,
        solution,
        out.wall_time,
        sense=sense,
        seed=seed,
        solver=out.solver,
        solver_version=out.solver_version,
        params=out.params,
        message=out.message,
        metrics={"build_time_s": out.build_time, "backend": out.backend},
    )


# ----------------------------------------------------------------------------------- set cover


def exact_set_cover(
    inst: SetCoverInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    backend: str = "auto",
    solver_options: dict | None = None,
    warm_start: bool = True,
    start_columns: list | None = None,
) -> Result:
    """Exact (partial) set cover through :func:`mobopt.solvers.coverage.solve_partial_cover`."""
    kw = _exact_kwargs(inst, mip_gap, threads, backend, solver_options, warm_start, start_columns)
    out = solve_partial_cover(
        inst.coverage,
        inst.row_weights,
        inst.gamma,
        costs=inst.costs,
        conflicts=inst.conflicts,
        time_limit=time_limit,
        seed=seed,
        **kw,
    )
    return _result(inst, "exact", out, "min", seed)


def _greedy_set_cover(
    inst: SetCoverInstance, method: str, lazy: bool, variant: str = "corrected"
) -> Result:
    t0 = time.perf_counter()
    sites, cost, reached = greedy_partial_cover(
        inst.coverage,
        inst.row_weights,
        inst.gamma,
        costs=inst.costs,
        conflicts=inst.conflicts,
        variant=variant,
        lazy=lazy,
    )
    wall = time.perf_counter() - t0
    metrics: dict[str, Any] = {}
    if inst.gamma >= 1.0 and not inst.conflict_pairs and reached:
        d = int(np.diff(inst.coverage.indptr).max()) if inst.n_columns else 0
        h = harmonic(d)
        metrics["guarantee_factor"] = h  # Chvátal: cost <= H(d) * OPT (LP optimum even)
        metrics["lower_bound_dual_fitting"] = cost / h if h > 0 else 0.0
    params = dict(
        variant=variant, lazy=lazy, rule="gain/cost" if variant == "corrected" else "gain"
    )
    if not reached:
        return Result(
            inst.problem,
            inst.name,
            method,
            Status.NO_SOLUTION,
            Stop.COMPLETED,
            None,
            None,
            None,
            wall,
            sense="min",
            params=params,
            metrics=metrics,
            message="greedy stopped: no column adds coverage and the target is not reached",
        )
    return Result(
        inst.problem,
        inst.name,
        method,
        Status.FEASIBLE,
        Stop.COMPLETED,
        cost,
        None,
        {"columns": inst.ids_of(sites)},
        wall,
        sense="min",
        params=params,
        metrics=metrics,
    )


def greedy_set_cover(inst: SetCoverInstance) -> Result:
    """Chvátal's greedy (gain/cost ratio, ties to the lowest column index)."""
    return _greedy_set_cover(inst, "greedy", False)


def greedy_lazy_set_cover(inst: SetCoverInstance) -> Result:
    return _greedy_set_cover(inst, "greedy-lazy", True)


# ----------------------------------------------------------------------------------- max cover


def exact_max_cover(
    inst: MaxCoverInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    backend: str = "auto",
    solver_options: dict | None = None,
    warm_start: bool = True,
    start_columns: list | None = None,
    reduction: str = "auto",
    reduction_iterations: int = 1000,
) -> Result:
    """Exact max-k-cover through :func:`mobopt.solvers.coverage.solve_max_cover`."""
    kw = _exact_kwargs(inst, mip_gap, threads, backend, solver_options, warm_start, start_columns)
    kw.update(reduction=reduction, reduction_iterations=reduction_iterations)
    out = solve_max_cover(
        inst.coverage,
        inst.row_weights,
        inst.k,
        conflicts=inst.conflicts,
        time_limit=time_limit,
        seed=seed,
        **kw,
    )
    return _result(inst, "exact", out, "max", seed)


def _greedy_max(inst: MaxCoverInstance, method: str, *, lazy: bool, variant: str) -> Result:
    t0 = time.perf_counter()
    sites, value = greedy_max_cover(
        inst.coverage,
        inst.row_weights,
        inst.k,
        conflicts=inst.conflicts,
        variant=variant,
        lazy=lazy,
    )
    wall = time.perf_counter() - t0
    metrics: dict[str, Any] = {
        "upper_bound_submodular": submodular_bound(inst.coverage, inst.row_weights, sites, inst.k),
        "upper_bound_lagrangian": lagrangian_bound(
            inst.coverage,
            inst.row_weights,
            inst.k,
            sites,
            lower=value,
            iterations=CERTIFICATE_ITERATIONS,
        ).bound,
    }
    if not inst.conflict_pairs:
        metrics["guarantee_factor"] = 1.0 - 1.0 / math.e
    return Result(
        inst.problem,
        inst.name,
        method,
        Status.FEASIBLE,
        Stop.COMPLETED,
        value,
        None,
        {"columns": inst.ids_of(sites)},
        wall,
        sense="max",
        params=dict(variant=variant, lazy=lazy),
        metrics=metrics,
    )


def greedy_max_cover_method(inst: MaxCoverInstance) -> Result:
    return _greedy_max(inst, "greedy", lazy=False, variant="corrected")


def greedy_lazy_max_cover_method(inst: MaxCoverInstance) -> Result:
    return _greedy_max(inst, "greedy-lazy", lazy=True, variant="corrected")


def greedy_thesis_max_cover_method(inst: MaxCoverInstance) -> Result:
    return _greedy_max(inst, "greedy-thesis", lazy=False, variant="thesis")


def random_max_cover_method(inst: MaxCoverInstance, *, seed: int | None = None) -> Result:
    seed = 0 if seed is None else seed
    t0 = time.perf_counter()
    sites, value = random_max_cover(
        inst.coverage, inst.row_weights, inst.k, conflicts=inst.conflicts, seed=seed
    )
    return Result(
        inst.problem,
        inst.name,
        "random",
        Status.FEASIBLE,
        Stop.COMPLETED,
        value,
        None,
        {"columns": inst.ids_of(sites)},
        time.perf_counter() - t0,
        sense="max",
        seed=seed,
        params={"seed": seed},
    )
