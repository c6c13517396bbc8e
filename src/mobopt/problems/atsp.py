"""The asymmetric travelling salesman problem (TSPLIB; the ordering step of SVPP, thesis ch. 4)."""

from __future__ import annotations

from mobopt.core.options import SOLVER_OPTIONS, THREADS, WARM_START, Option, Options
from mobopt.core.problem import Generator, Method, Model, Problem
from mobopt.instances import atsp as data
from mobopt.plotting.atsp import plot_atsp
from mobopt.solvers import atsp as solvers

__all__ = ["PROBLEM"]

TOUR = Option(
    "start_tour", list, None, "an explicit starting tour (0-based city indices)", aliases=("start",)
)

GENERATOR_OPTIONS = Options(
    Option("n", int, 20, "cities", min=2, max=100_000),
    Option(
        "family",
        str,
        "wind",
        "independent uniform costs, or planar costs with a constant wind",
        choices=("uniform", "wind"),
    ),
    Option("low", float, 1.0, "smallest cost (uniform)", min=0.0),
    Option("high", float, 100.0, "largest cost (uniform)", min=0.0),
    Option("wind", float, 0.4, "wind strength in [0, 1) (wind)", min=0.0, max=0.999999),
    Option("service", float, 10.0, "largest service time added at the head city (wind)", min=0.0),
    Option(
        "side",
        float,
        100.0,
        "side of the square the cities lie in (wind)",
        min=0.0,
        min_exclusive=True,
    ),
    Option("integer", bool, True, "round costs up to integers"),
)

PROBLEM = Problem(
    id="atsp",
    sense="min",
    description="asymmetric travelling salesman (TSPLIB .atsp or a cost matrix; thesis ch. 4 SVPP step 1)",
    read=data.read_atsp,
    write=data.write_atsp,
    evaluate=data.evaluate_atsp,
    summary=data.summarize_atsp,
    methods=(
        Method(
            "exact",
            solvers.solve_atsp,
            "exact",
            "DFJ with lazy subtour cuts (SCC + min cut), arc fixing; HiGHS via highspy",
            default=True,
            options=Options(
                THREADS,
                TOUR,
                Option("arc_fixing", bool, True, "fix arcs by reduced cost against the incumbent"),
                Option(
                    "mip_start",
                    bool,
                    True,
                    "hand the incumbent tour to HiGHS",
                    aliases=("warm_start",),
                ),
                Option("min_cut", bool, True, "separate fractional subtours by minimum cuts"),
                Option(
                    "heuristic_kicks",
                    int,
                    None,
                    "kicks of the iterated Or-3opt run while the gap is open (default 30 n)",
                    min=0,
                ),
                SOLVER_OPTIONS,
            ),
        ),
        Method(
            "dfj-pyomo",
            solvers.dfj_pyomo_atsp,
            "exact",
            "DFJ cut loop on the declared Pyomo model (integer cuts only; reference path)",
            in_compare=False,
            options=Options(THREADS),
            preload=("pyomo.environ",),
        ),
        Method(
            "mtz",
            solvers.mtz_atsp,
            "exact",
            "Miller-Tucker-Zemlin MILP in Pyomo (teaching; small n)",
            options=Options(THREADS, WARM_START),
            preload=("pyomo.environ",),
        ),
        Method(
            "fgm",
            solvers.fgm_atsp,
            "heuristic",
            "Frieze-Galbiati-Maffioli repeated assignment (thesis's choice); <= log2(n) OPT under TI",
            options=Options(Option("improve", bool, False, "finish with local search")),
        ),
        Method("patching", solvers.patching_atsp, "heuristic", "assignment + Karp cycle patching"),
        Method(
            "nearest-neighbour",
            solvers.nearest_neighbour_atsp,
            "heuristic",
            "greedy nearest unvisited city (best start)",
            options=Options(
                Option("all_starts", bool, True, "try every start city and keep the best")
            ),
        ),
        Method(
            "local-search",
            solvers.local_search_atsp,
            "heuristic",
            "iterated Or-3opt (neighbour lists, don't-look bits), double-bridge kicks",
            options=Options(
                Option(
                    "construction",
                    str,
                    "patching",
                    "starting tour construction",
                    choices=("patching", "nearest-neighbour", "nn", "fgm", "random"),
                ),
                Option(
                    "start_tour",
                    list,
                    None,
                    "an explicit starting tour (0-based; overrides construction)",
                ),
                Option("iterated", bool, True, "kick and restart after a local optimum"),
                Option("kicks", int, None, "kicks before stopping (default: by size)", min=0),
                Option(
                    "patience",
                    int,
                    None,
                    "kicks without improvement before an escape burst (default n)",
                    min=1,
                ),
                Option("window", int, 10, "longest segment of a double-bridge kick", min=1),
            ),
        ),
        Method(
            "ortools",
            solvers.ortools_atsp,
            "heuristic",
            "OR-Tools routing, guided local search (peer, bench extra)",
            in_compare=False,
            requires="ortools",
        ),
        Method(
            "elkai",
            solvers.elkai_atsp,
            "heuristic",
            "LKH-3 through elkai (peer, bench extra; non-commercial licence)",
            in_compare=False,
            requires="elkai",
            options=Options(Option("runs", int, 10, "LKH runs", min=1)),
        ),
    ),
    model=Model(solvers.export_model, solvers.formulation_builders),
    generator=Generator(
        data.generate_atsp,
        "random asymmetric cost matrices (uniform, or planar with wind)",
        GENERATOR_OPTIONS,
    ),
    plot=plot_atsp,
    file_readers={".atsp": data.read_tsplib},
    examples=("atsp-tiny6", "atsp-br17", "atsp-ftv33"),
)
