"""Drone deployment on a street graph (thesis ch. 8): ``sdd``, ``kdd``, ``ekdd``, ``mindd``."""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mobopt.core.options import MIP_GAP, SOLVER_OPTIONS, THREADS, WARM_START, Option, Options
from mobopt.core.problem import Generator, Method, Model, Problem
from mobopt.instances import drone_generators as gen
from mobopt.instances import drones as data
from mobopt.instances.schema import Fields
from mobopt.models import drones as models
from mobopt.plotting.drones import plot_drones
from mobopt.solvers import drones as solvers

__all__ = ["PROBLEMS", "generate"]

BACKEND = Option(
    "backend",
    str,
    "auto",
    "HiGHS path: the declared Pyomo model, or the highspy matrix (auto)",
    choices=("auto", "pyomo", "highspy"),
)
CERTIFY = Option(
    "certify", bool, True, "attach a Lagrangian upper bound to the greedy value (metrics)"
)

EXACT_OPTIONS = Options(MIP_GAP, THREADS, BACKEND, SOLVER_OPTIONS, WARM_START)
KDD_EXACT_OPTIONS = Options(
    EXACT_OPTIONS,
    Option(
        "reduction",
        str,
        "auto",
        "fix sites by Lagrangian bounds before HiGHS (none: the full model)",
        choices=("auto", "lagrangian", "none"),
    ),
    Option(
        "reduction_iterations",
        int,
        1000,
        "subgradient iterations of the Lagrangian reduction",
        min=0,
    ),
)

LAGRANGIAN_OPTIONS = Options(
    Option(
        "iterations",
        int,
        800,
        "subgradient steps of the decomposed Lagrangian bound (all lambda trials)",
        min=0,
    ),
    Option(
        "local_search", bool, True, "improve the placement by best-improvement 1-swap local search"
    ),
)

GENERATOR_OPTIONS = Options(
    Option(
        "family",
        str,
        "grid",
        "street graph: a grid, a random geometric graph, a bundled street map, "
        "the greedy trap, or a seeded search for a greedy trap",
        choices=("grid", "rgg", "random-geometric", "street", "osm", "trap", "trap-search"),
    ),
    Option(
        "osm",
        str,
        None,
        "family osm: an OSM XML file (.osm, .osm.bz2) or a bundled extract (west-oakland)",
    ),
    Option("place", str, None, "family osm without --osm: a place name osmnx downloads"),
    Option("bbox", list, None, "family osm: keep [west, south, east, north] (degrees) only"),
    Option(
        "ue_file",
        str,
        None,
        "CSV of UE points (lon, lat[, count]) snapped to the nearest street node "
        "(instead of the synthetic hotspots)",
    ),
    Option("rows", int, 10, "grid rows", min=1, max=100_000),
    Option("cols", int, 10, "grid columns", min=1, max=100_000),
    Option("spacing", float, 20.0, "grid edge length (m)", min=0.0, min_exclusive=True),
    Option("n", int, 200, "street points of a random geometric graph (rgg; trap-search: 9)", min=2),
    Option("side", float, 500.0, "side of the rgg square (m)", min=0.0, min_exclusive=True),
    Option("link_radius", float, 60.0, "rgg link radius (m)", min=0.0, min_exclusive=True),
    Option(
        "graph",
        str,
        "campolide",
        "bundled street graph (family street)",
        choices=tuple(gen.STREETS),
    ),
    Option(
        "window_width",
        float,
        None,
        "clip the street graph to a centred window this wide (m; family street)",
        min=0.0,
        min_exclusive=True,
    ),
    Option(
        "window_height",
        float,
        None,
        "clip the street graph to a centred window this high (m; family street)",
        min=0.0,
        min_exclusive=True,
    ),
    Option("k", int, 4, "drones (kdd, ekdd)", min=1),
    Option(
        "beta",
        float,
        None,
        "minimum inter-drone graph distance (m); default or 'gmax': the coverage radius",
        min=0.0,
        choices=("gmax",),
        number_or=True,
    ),
    Option(
        "gamma",
        float,
        0.9,
        "share of UE weight to serve (mindd)",
        min=0.0,
        min_exclusive=True,
        max=1.0,
    ),
    Option(
        "coverage_radius",
        float,
        None,
        "coverage radius g_max (m); default: from the radio model",
        min=0.0,
        min_exclusive=True,
    ),
    Option("hotspots", int, 5, "Gaussian UE hotspots", min=0),
    Option("total_ue", float, 350.0, "expected total UE weight", min=0.0),
    Option("spread", float, 60.0, "hotspot standard deviation (m)", min=0.0, min_exclusive=True),
    Option("counts", bool, False, "integer UE counts (Poisson) instead of densities"),
    Option("slots", int, 1, "time slots with a daily UE profile", min=1, max=10_000),
    Option("start_hour", float, 8.0, "hour of day of the first slot", min=0.0, max=24.0),
    Option("speed", float, 4.0, "ekdd flying speed (m/s)", min=0.0, min_exclusive=True),
    Option(
        "recharge",
        str,
        "corners",
        "ekdd recharging poles: the grid's corners or a number of random nodes",
        choices=("corners",),
        number_or=True,
    ),
    Option("gadgets", int, 1, "trap gadgets (family trap)", min=1, max=100_000),
    Option("tries", int, 2000, "random instances tried (family trap-search)", min=1),
    Option("name", str, None, "instance name"),
)


def generate(problem: str) -> Callable[..., dict[str, Any]]:
    """The generator function of one drone problem id."""

    def run(seed: int = 0, **options: Any) -> dict[str, Any]:
        if options.get("family") == "trap-search":
            return solvers.search_greedy_trap(
                problem,
                seed=seed,
                n=int(options.get("n") or 9),
                k=int(options.get("k") or 2),
                tries=int(options.get("tries") or 2000),
                name=options.get("name"),
            )
        return gen.generate_drones(problem, seed=seed, **options)

    functools.update_wrapper(run, gen.generate_drones)  # its docstring; __wrapped__ for signature
    run.__name__ = run.__qualname__ = f"generate_{problem}"
    return run


def _methods(problem: str) -> tuple[Method, ...]:
    if problem == "sdd":
        return (
            Method(
                "exact",
                solvers.exact_sdd,
                "exact",
                "enumeration: argmax_v B(v) = (A rho)_v",
                default=True,
            ),
            Method(
                "random", solvers.random_drones, "heuristic", "random feasible placement (seeded)"
            ),
        )
    if problem == "mindd":
        return (
            Method(
                "exact",
                solvers.exact_mindd,
                "exact",
                "partial set cover ILP with conflicts + clique cuts (HiGHS)",
                default=True,
                options=EXACT_OPTIONS,
            ),
            Method(
                "greedy-thesis",
                solvers.greedy_thesis_mindd,
                "heuristic",
                "thesis Algorithm 3 as printed (stops when stuck)",
            ),
            Method(
                "greedy", solvers.greedy_mindd, "heuristic", "greedy partial cover with conflicts"
            ),
            Method(
                "greedy-lazy",
                solvers.greedy_lazy_mindd,
                "heuristic",
                "greedy partial cover, lazy evaluation",
            ),
        )
    return (
        Method(
            "exact",
            solvers.exact_kdd,
            "exact",
            "max-k-cover ILP with conflicts + clique cuts: Lagrangian site fixing, then HiGHS",
            default=True,
            options=KDD_EXACT_OPTIONS,
        ),
        Method(
            "greedy-thesis",
            solvers.greedy_thesis_kdd,
            "heuristic",
            "thesis Algorithms 1-2 as printed (counter spent on rejected points)",
            options=Options(CERTIFY),
        ),
        Method(
            "greedy",
            solvers.greedy_kdd,
            "heuristic",
            "corrected greedy: infeasible points skipped without spending the budget",
            options=Options(CERTIFY),
        ),
        Method(
            "greedy-lazy",
            solvers.greedy_lazy_kdd,
            "heuristic",
            "same placement as greedy, Minoux lazy evaluation (fast on large graphs)",
            options=Options(CERTIFY),
        ),
        Method(
            "lagrangian",
            solvers.lagrangian_kdd,
            "heuristic",
            "greedy-lazy, budget-decomposed Lagrangian bound and heuristic, 1-swap local search "
            "(certified gap)",
            options=LAGRANGIAN_OPTIONS,
        ),
        Method(
            "maxkcover",
            solvers.maxkcover_kdd,
            "heuristic",
            "greedy max-k-cover ignoring beta (the thesis's comparison baseline)",
            relaxes="beta",
        ),
        Method("random", solvers.random_drones, "heuristic", "random feasible placement (seeded)"),
    )


def _read(problem: str) -> Callable[..., data.DroneInstance]:
    def read(f: Fields, *, name: str, base_dir: Path) -> data.DroneInstance:
        return data.read_drones(f, name=name, base_dir=base_dir, problem=problem)

    return read


_DESCRIPTIONS = {
    "sdd": "single drone deployment (thesis ch. 8)",
    "kdd": "k drones deployment with separation beta (max-k-cover with conflicts)",
    "ekdd": "energy-aware k drones deployment (recharging poles within g_R)",
    "mindd": "minimum number of drones serving a share gamma of UEs",
}
_EXAMPLES = {
    "sdd": ("sdd-grid5", "sdd-campolide"),
    "kdd": ("kdd-grid5", "kdd-campolide", "kdd-greedy-trap"),
    "ekdd": ("ekdd-grid5", "ekdd-campolide"),
    "mindd": ("mindd-grid5", "mindd-campolide"),
}

PROBLEMS = tuple(
    Problem(
        id=pid,
        sense="min" if pid == "mindd" else "max",
        description=_DESCRIPTIONS[pid],
        read=_read(pid),
        write=data.write_drones,
        evaluate=data.evaluate_drones,
        summary=data.summarize_drones,
        methods=_methods(pid),
        model=Model(models.build_drones, models.builders_for),
        generator=Generator(
            generate(pid),
            f"{pid}: grid | rgg | street (campolide, piedmont) | osm (an OpenStreetMap "
            "extract) | trap graphs, with seeded UE hotspots or UE points from a CSV",
            GENERATOR_OPTIONS,
        ),
        plot=plot_drones,
        examples=_EXAMPLES[pid],
        binary=data.split_binary,
    )
    for pid in ("sdd", "kdd", "ekdd", "mindd")
)
