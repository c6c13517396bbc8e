"""Viable paths for a data-collecting Dubins car (thesis ch. 4): SVPP and k-SVPP."""

from __future__ import annotations

from mobopt.core.options import SOLVER_OPTIONS, THREADS, WARM_START, Option, Options
from mobopt.core.problem import Generator, Method, Model, Problem, at_most
from mobopt.instances import svpp as data
from mobopt.plotting.svpp import plot_svpp
from mobopt.solvers import ksvpp as ksolvers
from mobopt.solvers import svpp as solvers

__all__ = ["PROBLEMS", "SVPP", "KSVPP"]

BOUND = Option(
    "bound", bool, True, "compute the certified lower bound (TSP over the shortest routes + arcs)"
)
BOUND_TSP = Option(
    "bound_tsp",
    str,
    "exact",
    "the bound's TSP: solved exactly (capped at 10 s), or only its "
    "subtour LP (cheaper, about 1 % weaker)",
    choices=("exact", "subtour-lp"),
)
BOUND_ARCS = Option(
    "bound_arcs",
    bool,
    True,
    "n <= 60: also the arc-share bound (arcs split between the legs, a direction-consistent "
    "LP), and the order's DP chooses among every route of a leg",
)
BOUND_TRANSITIONS = Option(
    "bound_transitions",
    bool,
    True,
    "n <= 15: also the LP of the transition model over the leg routes a shorter tour can use "
    "(the tightest bound; 0.2-10 s at n = 12-15)",
)
ORDER = Option(
    "order",
    str,
    "thesis",
    "how the SVPP tour that is split is ordered",
    choices=("thesis", "local-search"),
)


def _generator_options(with_k: bool) -> Options:
    opts = [
        Option("n", int, 20, "visiting circles, the base included", min=2, max=5000),
        Option(
            "speed",
            float,
            3.0,
            "robot speed v (m/s); R = v / max_turn_rate",
            min=0.0,
            min_exclusive=True,
        ),
        Option("max_turn_rate", float, 1.0, "u_M (rad/s)", min=0.0, min_exclusive=True),
        Option("side", float, 200.0, "side of the square field (m)", min=0.0, min_exclusive=True),
        Option(
            "load",
            str,
            "uniform",
            "data loads: the same for all, a Gaussian event, random low/high, none",
            choices=("uniform", "central", "southwest", "r-low", "r-high", "none"),
        ),
        Option("data", float, 0.02, "data per sensor for load=uniform (MB)", min=0.0),
        Option("obstacles", int, 0, "disk obstacles (radius 4-12 m)", min=0, max=200),
        Option("safety_distance", float, 2.0, "obstacle safety margin d_safe (m)", min=0.0),
        Option(
            "connected",
            bool,
            True,
            "every sensor within 50 m of an earlier one (connected network)",
        ),
        Option(
            "start",
            str,
            "periodic",
            "periodic, or X_0 at the base's west point heading south/north",
            choices=("periodic", "south", "north"),
        ),
        Option(
            "base",
            str,
            "random",
            "the base (first sensor) at a random point or at the field's centre",
            choices=("random", "centre"),
        ),
    ]
    if with_k:
        opts.append(Option("k", int, 3, "tours from the base", min=1))
    return Options(*opts)


SVPP = Problem(
    id="svpp",
    sense="min",
    description="shortest viable path of a Dubins car reading every sensor on its visiting circle (thesis ch. 4)",
    read=data.read_svpp,
    write=data.write_svpp,
    evaluate=data.evaluate_svpp,
    summary=data.summarize_svpp,
    methods=(
        Method(
            "exact",
            solvers.svpp_exact,
            "exact",
            "MILP (tangent binaries, exact arc per transition) with lazy subtour cuts; HiGHS",
            default=True,
            options=Options(
                THREADS,
                WARM_START,
                Option(
                    "lp_cuts",
                    bool,
                    True,
                    "separate subtour cuts on the LP relaxation first (min cuts)",
                ),
                Option(
                    "strengthen",
                    bool,
                    True,
                    "add the 2-cycle and total-turn rows (and wrap rows, compact)",
                ),
                Option(
                    "formulation",
                    str,
                    "transition",
                    "arc per transition (tight) or one wrap integer per circle (compact, weak)",
                    choices=("transition", "compact"),
                ),
                SOLVER_OPTIONS,
            ),
            preload=("pyomo.environ",),
        ),
        Method(
            "held-karp",
            solvers.svpp_held_karp,
            "exact",
            "dynamic programming over (visited set, last tangent); small n",
            options=Options(
                Option(
                    "max_n", int, 11, "refuse larger instances (memory ~ 2^n n^3)", min=2, max=14
                )
            ),
            applies=at_most("max_n"),
        ),
        Method(
            "brute-force",
            solvers.svpp_brute_force,
            "exact",
            "every order x every direction vector; tiny n",
            options=Options(Option("max_n", int, 8, "refuse larger instances", min=2, max=10)),
            applies=at_most("max_n"),
        ),
        Method(
            "thesis",
            solvers.svpp_thesis,
            "heuristic",
            "thesis SVPP: averaged-tangent ATSP by FGM, then the exact direction DP (as printed)",
            options=Options(BOUND, BOUND_TSP, BOUND_ARCS, BOUND_TRANSITIONS),
        ),
        Method(
            "thesis-exact-order",
            solvers.svpp_thesis_exact_order,
            "heuristic",
            "the thesis's ATSP matrix solved exactly (DFJ), then the DP",
            options=Options(BOUND, BOUND_TSP, BOUND_ARCS, BOUND_TRANSITIONS),
        ),
        Method(
            "local-search",
            solvers.svpp_local_search,
            "heuristic",
            "2-opt / Or-opt on the order, every move scored by the exact DP",
            options=Options(
                Option(
                    "start", str, "best", "starting order", choices=("fgm", "atsp-exact", "best")
                ),
                Option("max_rounds", int, 200, "improving moves at most", min=0),
                BOUND,
                BOUND_TSP,
                BOUND_ARCS,
                BOUND_TRANSITIONS,
            ),
        ),
    ),
    model=Model(solvers.export_model, solvers.formulation_builders),
    generator=Generator(
        data.generate_svpp,
        "the thesis's field: 200 m x 200 m, spacing rules, data loads",
        _generator_options(False),
    ),
    plot=plot_svpp,
    examples=("svpp-tiny6", "svpp-fixed7", "svpp-obstacles8", "svpp-thesis20"),
)

KSVPP = Problem(
    id="k-svpp",
    sense="min",
    description="k viable tours from the base reading every sensor once, minimise the longest (thesis ch. 4)",
    read=data.read_ksvpp,
    write=data.write_svpp,
    evaluate=data.evaluate_ksvpp,
    summary=data.summarize_svpp,
    methods=(
        Method(
            "exact",
            ksolvers.ksvpp_exact,
            "exact",
            "warm start (corrected rule, best split, min-max descent), certified bound; proof by "
            "one Held-Karp table of every cluster and a subset DP for n <= max_table_n",
            default=True,
            options=Options(
                Option(
                    "max_table_n",
                    int,
                    13,
                    "prove by the subset table up to this n (time ~ 2^n n^4; two layers of "
                    "states in memory, about 0.25 GB at n = 13 and 0.6 GB at 14)",
                    min=2,
                    max=14,
                ),
                Option(
                    "bound_seconds",
                    float,
                    10.0,
                    "cap of the exact ATSP inside the sum bound",
                    min=0.0,
                    min_exclusive=True,
                ),
                Option(
                    "bound_size",
                    int,
                    10,
                    "sensors of the partition bound (its cost ~ 3^size)",
                    min=1,
                    max=13,
                ),
            ),
        ),
        Method(
            "partitions",
            ksolvers.ksvpp_partitions,
            "exact",
            "every partition into k clusters x Held-Karp (the reference enumeration); small n",
            options=Options(Option("max_n", int, 9, "refuse larger instances", min=2, max=12)),
            applies=at_most("max_n"),
            in_compare=False,
        ),
        Method(
            "k-svpp",
            ksolvers.ksvpp_corrected,
            "heuristic",
            "k-SPLITOUR clusters, per cluster the shorter of kept and re-planned (corrected rule)",
            options=Options(
                ORDER,
                Option(
                    "replan",
                    str,
                    "local-search",
                    "how a cluster is re-planned",
                    choices=("thesis", "local-search"),
                ),
            ),
        ),
        Method(
            "k-svpp-thesis",
            ksolvers.ksvpp_thesis,
            "heuristic",
            "thesis k-SVPP as printed: k-SPLITOUR clusters re-planned by SVPP",
            options=Options(ORDER),
        ),
        Method(
            "k-splitour",
            ksolvers.ksvpp_splitour,
            "heuristic",
            "viable k-SPLITOUR: clusters keep the split's order",
            options=Options(ORDER),
        ),
    ),
    generator=Generator(
        data.generate_ksvpp, "the thesis's field with k tours", _generator_options(True)
    ),
    plot=plot_svpp,
    examples=("k-svpp-tiny7", "k-svpp-thesis50"),
    absent={
        "model": "the exact method solves every cluster by Held-Karp (one table) and partitions "
        "them by a subset DP; no MILP is declared for k-SVPP"
    },
)

PROBLEMS = (SVPP, KSVPP)
