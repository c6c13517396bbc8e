"""Optional benchmark peers (the ``bench`` extra): OR-Tools' routing solver and LKH-3 via elkai."""

from __future__ import annotations

import time

import numpy as np

from mobopt.core.errors import SolverUnavailableError
from mobopt.core.results import Result, Status, Stop
from mobopt.instances.atsp import AtspInstance

from .common import _result, _version

__all__ = ["ortools_atsp", "elkai_atsp", "installed"]


def _integer_matrix(inst: AtspInstance) -> tuple[np.ndarray, float]:
    """An integer version of the costs for solvers that need one, and the scale used."""
    if inst.integral:
        return inst.cost.astype(np.int64), 1.0
    scale = 1e6 / max(1.0, float(inst.cost.max()))
    return np.rint(inst.cost * scale).astype(np.int64), scale


def installed(module: str) -> bool:
    import importlib.util

    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # pragma: no cover
        return False


def ortools_atsp(
    inst: AtspInstance, *, time_limit: float | None = None, seed: int | None = None
) -> Result:
    """OR-Tools' routing solver: matrix transit callback, path-cheapest-arc start, guided local
    search until ``time_limit`` (default 30 s). A benchmark peer, not part of mobopt's methods."""
    try:
        from ortools.constraint_solver import pywrapcp, routing_enums_pb2
    except ImportError:
        raise SolverUnavailableError(
            "OR-Tools is not installed (pip install 'mobopt[bench]' or ortools)"
        ) from None
    t0 = time.perf_counter()
    tl = 30.0 if time_limit is None else float(time_limit)
    m, _ = _integer_matrix(inst)
    n = inst.n
    manager = pywrapcp.RoutingIndexManager(n, 1, 0)
    routing = pywrapcp.RoutingModel(manager)
    rows = m.tolist()

    def transit(a, b):
        return rows[manager.IndexToNode(a)][manager.IndexToNode(b)]

    cb = routing.RegisterTransitCallback(transit)
    routing.SetArcCostEvaluatorOfAllVehicles(cb)
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    )
    secs = int(tl)
    params.time_limit.seconds = secs
    params.time_limit.nanos = int((tl - secs) * 1e9)
    sol = routing.SolveWithParameters(params)
    tour = None
    if sol is not None:
        idx = routing.Start(0)
        tour = []
        while not routing.IsEnd(idx):
            tour.append(manager.IndexToNode(idx))
            idx = sol.Value(routing.NextVar(idx))
    return _result(
        inst,
        "ortools",
        Status.FEASIBLE,
        Stop.TIME_LIMIT,
        tour,
        None,
        t0,
        seed=seed,
        solver="ortools",
        version=_version("ortools"),
        params={
            "time_limit": tl,
            "metaheuristic": "GUIDED_LOCAL_SEARCH",
            "first_solution": "PATH_CHEAPEST_ARC",
        },
    )


def elkai_atsp(inst: AtspInstance, *, seed: int | None = None, runs: int = 10) -> Result:
    """LKH-3 (Helsgaun) through the ``elkai`` package, on the integer cost matrix.

    A benchmark peer only: elkai bundles LKH-3, whose licence allows research and non-commercial
    use only, so mobopt never depends on it.
    """
    try:
        import elkai
    except ImportError:
        raise SolverUnavailableError(
            "elkai is not installed (pip install elkai; LKH-3 licence is non-commercial)"
        ) from None
    t0 = time.perf_counter()
    m, _ = _integer_matrix(inst)
    if hasattr(elkai, "DistanceMatrix"):
        tour = elkai.DistanceMatrix(m.tolist()).solve_tsp(runs=runs)
    else:  # elkai < 2
        tour = elkai.solve_int_matrix(m.tolist(), runs=runs)
    tour = [int(v) for v in tour]
    if len(tour) == inst.n + 1 and tour[0] == tour[-1]:
        tour = tour[:-1]
    return _result(
        inst,
        "elkai",
        Status.FEASIBLE,
        Stop.COMPLETED,
        tour,
        None,
        t0,
        seed=seed,
        solver="elkai (LKH-3)",
        version=_version("elkai"),
        params={"runs": runs},
    )
