"""Small pieces every ATSP module uses: tour rotation and successor arrays, the Result builder
(objective always re-measured by the evaluator), the brute force for tiny instances, bound rounding."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np

from mobopt.core.results import Result, Status, Stop
from mobopt.instances.atsp import AtspInstance, evaluate_atsp, tour_length

PROBLEM = "atsp"


def normalise_tour(tour: Sequence[int]) -> list[int]:
    """The same cyclic tour, rotated to start at city 0."""
    t = [int(v) for v in tour]
    k = t.index(0)
    return t[k:] + t[:k]


def _tour_from_successor(succ: Sequence[int]) -> list[int]:
    n = len(succ)
    t = [0]
    for _ in range(n - 1):
        t.append(int(succ[t[-1]]))
    return t


def _successor_of(tour: Sequence[int]) -> np.ndarray:
    t = np.asarray(tour, dtype=np.int64)
    succ = np.empty(len(t), dtype=np.int64)
    succ[t] = np.roll(t, -1)
    return succ


def _rng(seed) -> np.random.Generator:
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


def _result(
    inst: AtspInstance,
    method: str,
    status: Status,
    stop: Stop,
    tour,
    bound,
    t0: float,
    *,
    seed=None,
    solver: str = "mobopt",
    version: str = "",
    params=None,
    metrics=None,
    message: str = "",
) -> Result:
    """A Result whose objective is the evaluator's length of ``tour`` (rotated to start at 0)."""
    solution = None
    objective = None
    if tour is not None:
        t = normalise_tour(tour)
        ev = evaluate_atsp(inst, {"tour": t})
        if not ev.feasible:  # a bug somewhere: never report a non-tour as a solution
            return Result(
                PROBLEM,
                inst.name,
                method,
                Status.ERROR,
                Stop.ERROR,
                None,
                bound,
                {"tour": t},
                time.perf_counter() - t0,
                sense="min",
                seed=seed,
                solver=solver,
                solver_version=version,
                params=dict(params or {}),
                metrics=dict(metrics or {}),
                message="not a tour: " + "; ".join(ev.violations),
            )
        solution = {"tour": t}
        objective = ev.objective
    elif status in (Status.OPTIMAL, Status.FEASIBLE):
        status = Status.NO_SOLUTION
    return Result(
        PROBLEM,
        inst.name,
        method,
        status,
        stop,
        objective,
        bound,
        solution,
        time.perf_counter() - t0,
        sense="min",
        seed=seed,
        solver=solver,
        solver_version=version,
        params=dict(params or {}),
        metrics=dict(metrics or {}),
        message=message,
    )


def _version(pkg: str) -> str:
    try:
        from importlib.metadata import version

        return version(pkg)
    except Exception:  # pragma: no cover
        return ""


def _brute_force(c: np.ndarray) -> list[int]:
    import itertools

    n = c.shape[0]
    best, best_t = math.inf, None
    for perm in itertools.permutations(range(1, n)):
        t = (0, *perm)
        v = tour_length(c, t)
        if v < best:
            best, best_t = v, list(t)
    return best_t


def _ceil_bound(value: float, integral: bool) -> float:
    if integral:
        return float(math.ceil(value - 1e-6))
    return float(value)
