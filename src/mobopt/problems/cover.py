"""Set cover and max-k-cover on an abstract coverage matrix (OR-Library format): the machinery
under MinDD and kDD, tested on instances with published optima."""

from __future__ import annotations

from typing import Any

from mobopt.core.options import MIP_GAP, SOLVER_OPTIONS, THREADS, WARM_START, Option, Options
from mobopt.core.problem import Generator, Method, Model, Problem
from mobopt.instances import cover as data
from mobopt.models.coverage import build_max_cover, build_partial_cover
from mobopt.solvers import cover as solvers

__all__ = ["PROBLEMS", "build_set_cover_model", "build_max_cover_model"]


def build_set_cover_model(inst: data.SetCoverInstance) -> Any:
    """The partial set cover model of a set-cover instance (what ``export`` writes)."""
    return build_partial_cover(
        inst.coverage, inst.row_weights, inst.gamma, costs=inst.costs, conflicts=inst.conflicts
    )


def build_max_cover_model(inst: data.MaxCoverInstance) -> Any:
    """The max-k-cover model of a max-cover instance (what ``export`` writes)."""
    return build_max_cover(inst.coverage, inst.row_weights, inst.k, conflicts=inst.conflicts)


BACKEND = Option(
    "backend",
    str,
    "auto",
    "HiGHS path: the declared Pyomo model, or the highspy matrix (auto)",
    choices=("auto", "pyomo", "highspy"),
)
START_COLUMNS = Option(
    "start_columns", list, None, "column ids of an explicit MIP start (instead of the greedy one)"
)
EXACT_OPTIONS = Options(MIP_GAP, THREADS, BACKEND, SOLVER_OPTIONS, WARM_START, START_COLUMNS)

SET_COVER_GENERATOR = Options(
    Option("rows", int, 50, "rows to cover", min=1, max=10_000_000),
    Option("columns", int, 200, "columns", min=1, max=10_000_000),
    Option(
        "density",
        float,
        0.05,
        "probability that a column covers a row",
        min=0.0,
        min_exclusive=True,
        max=1.0,
    ),
    Option("cost_min", int, 1, "smallest column cost", min=0),
    Option("cost_max", int, 100, "largest column cost", min=0),
    Option(
        "gamma", float, 1.0, "share of row weight to cover", min=0.0, min_exclusive=True, max=1.0
    ),
    Option("name", str, None, "instance name"),
)
MAX_COVER_GENERATOR = Options(
    Option(
        "family",
        str,
        "random",
        "random columns, or the greedy trap with conflicts",
        choices=("random", "trap"),
    ),
    Option("rows", int, 100, "rows", min=1, max=10_000_000),
    Option("columns", int, 60, "columns (trap: padding columns)", min=1, max=10_000_000),
    Option(
        "density",
        float,
        0.05,
        "probability that a column covers a row",
        min=0.0,
        min_exclusive=True,
        max=1.0,
    ),
    Option("k", int, 5, "columns to choose", min=1),
    Option("weights", str, "random", "row weights", choices=("random", "unit")),
    Option(
        "conflict_density", float, 0.0, "probability that two columns conflict", min=0.0, max=1.0
    ),
    Option(
        "epsilon",
        float,
        0.01,
        "trap: leaf weight is 1 - epsilon",
        min=0.0,
        min_exclusive=True,
        max=1.0,
    ),
    Option("name", str, None, "instance name"),
)

SET_COVER = Problem(
    id="set-cover",
    sense="min",
    description="weighted (partial) set cover on a sparse coverage matrix (OR-Library format)",
    read=data.read_set_cover,
    write=data.write_set_cover,
    evaluate=data.evaluate_set_cover,
    summary=data.summarize_cover,
    methods=(
        Method(
            "exact",
            solvers.exact_set_cover,
            "exact",
            "MILP (partial) set cover, HiGHS (highspy matrix; the Pyomo model with backend=pyomo)",
            default=True,
            options=EXACT_OPTIONS,
        ),
        Method(
            "greedy",
            solvers.greedy_set_cover,
            "heuristic",
            "Chvátal greedy (largest covered weight per cost); H(d) <= ln d + 1 guarantee",
        ),
        Method(
            "greedy-lazy",
            solvers.greedy_lazy_set_cover,
            "heuristic",
            "Chvátal greedy with Minoux lazy evaluation (identical output to greedy)",
        ),
    ),
    model=Model(build_set_cover_model, lambda inst: build_partial_cover),
    generator=Generator(
        data.generate_set_cover,
        "random weighted set cover in the OR-Library style",
        SET_COVER_GENERATOR,
    ),
    absent={"plot": "an abstract coverage matrix has no geometry to draw"},
    examples=("cover-scp41", "cover-scp41-gamma90"),
)

MAX_COVER = Problem(
    id="max-cover",
    sense="max",
    description="max-k-cover of weighted rows, optional column conflicts",
    read=data.read_max_cover,
    write=data.write_max_cover,
    evaluate=data.evaluate_max_cover,
    summary=data.summarize_cover,
    methods=(
        Method(
            "exact",
            solvers.exact_max_cover,
            "exact",
            "MILP max-k-cover: Lagrangian site fixing, then HiGHS (ipm root LP, greedy start)",
            default=True,
            options=Options(
                EXACT_OPTIONS,
                Option(
                    "reduction",
                    str,
                    "auto",
                    "fix columns by Lagrangian bounds before HiGHS",
                    choices=("auto", "lagrangian", "none"),
                ),
                Option("reduction_iterations", int, 1000, "subgradient iterations", min=0),
            ),
        ),
        Method(
            "greedy",
            solvers.greedy_max_cover_method,
            "heuristic",
            "greedy largest marginal weight, conflicts skipped; 1-1/e without conflicts",
        ),
        Method(
            "greedy-lazy",
            solvers.greedy_lazy_max_cover_method,
            "heuristic",
            "greedy with Minoux lazy evaluation (identical output to greedy)",
        ),
        Method(
            "greedy-thesis",
            solvers.greedy_thesis_max_cover_method,
            "heuristic",
            "thesis Algorithm 1 as printed: a rejected pick still spends the budget",
        ),
        Method(
            "random",
            solvers.random_max_cover_method,
            "heuristic",
            "random feasible placement (seeded baseline)",
        ),
    ),
    model=Model(build_max_cover_model, lambda inst: build_max_cover),
    generator=Generator(
        data.generate_max_cover,
        "random max-k-cover, or the greedy trap with conflicts",
        MAX_COVER_GENERATOR,
    ),
    absent={"plot": "an abstract coverage matrix has no geometry to draw"},
    examples=("cover-max-trap", "cover-max-scp41-k10"),
)

PROBLEMS = (SET_COVER, MAX_COVER)
