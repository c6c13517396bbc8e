"""Shared pieces of :mod:`mobopt.solvers.coverage`: the outcome type, constants, the closed-gap rule."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from mobopt.core.results import Status, Stop

#: Subgradient steps of :func:`lagrangian_bound` when it certifies a heuristic's placement
#: (deterministic: a step count, not a time budget).
CERTIFICATE_ITERATIONS = 100

#: :func:`lagrangian_bound` halves its step after this many steps without a better bound.
STALL_STEPS = 20

#: Default raw HiGHS options for max cover (see docs/benchmarks/cover.md for the measurement).
MAX_COVER_DEFAULT_OPTIONS: dict[str, Any] = {"mip_lp_solver": "ipm"}

#: Raw HiGHS options added for the model left after Lagrangian site fixing: HiGHS's restarts
#: (re-presolving once many columns are fixed) cost more than they save on these small,
#: conflict-heavy models (docs/benchmarks/drones.md: 4.4 s against 1.1 s at 3,600 points).
MAX_COVER_REDUCED_OPTIONS: dict[str, Any] = {"mip_allow_restart": False}


@dataclass
class CoverOutcome:
    """What an exact (or heuristic) coverage run produced.

    Attributes
    ----------
    status, stop : Status, Stop
        Two-axis status as in :class:`mobopt.core.results.Result`.
    sites : list of int
        Chosen site indices (sorted); empty without a solution.
    objective : float or None
        Value of ``sites`` recomputed from the data (covered weight, thesis-literal sum, or cost).
    bound : float or None
        Best proven bound from the solver (upper for max cover, lower for partial cover).
    wall_time : float
        Seconds, model build included.
    solver, solver_version : str
    message : str
    params : dict
        Every option used (backend, time limit, raw HiGHS options, warm start size ...).
    build_time : float
        Seconds spent building the model (part of ``wall_time``).
    highs_time : float
        HiGHS's own run time (``Highs.getRunTime()``); the rest of ``wall_time`` is the greedy
        start, the model build and (Pyomo path) the translation to HiGHS.
    backend : str
        ``"pyomo"``, ``"highspy"`` or ``"presolve"`` (answered without a solver).
    """

    status: Status
    stop: Stop
    sites: list[int]
    objective: float | None
    bound: float | None
    wall_time: float
    solver: str = "highs"
    solver_version: str = ""
    message: str = ""
    params: dict[str, Any] = field(default_factory=dict)
    build_time: float = 0.0
    backend: str = ""
    highs_time: float = 0.0

    @property
    def has_solution(self) -> bool:
        return self.status in (Status.OPTIMAL, Status.FEASIBLE)

    @property
    def gap(self) -> float | None:
        if self.objective is None or self.bound is None:
            return None
        return abs(self.bound - self.objective) / max(abs(self.objective), 1e-9)


def harmonic(n: int) -> float:
    r""":math:`H(n)=\sum_{i=1}^n 1/i` (the set-cover greedy factor for sets of size ≤ n)."""
    return float(sum(1.0 / i for i in range(1, int(n) + 1)))


def _closed(objective: float, bound: float) -> bool:
    """True when the relative gap is closed (<= 1e-6), the rule for ``optimal`` everywhere."""
    return abs(bound - objective) / max(abs(objective), 1e-9) <= 1e-6 + 1e-12
