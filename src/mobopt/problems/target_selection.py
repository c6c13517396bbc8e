"""Target bus-stop selection for an urgent message (thesis ch. 7, I-UMDPC)."""

from __future__ import annotations

from typing import Any

from mobopt.core.errors import InstanceError
from mobopt.core.options import MIP_GAP, SOLVER_OPTIONS, THREADS, Option, Options
from mobopt.core.problem import Action, Generator, Method, Model, Problem
from mobopt.instances import target_selection as data
from mobopt.models.target_selection import build_target_selection
from mobopt.plotting.target_selection import plot_target_selection
from mobopt.solvers import target_selection as solvers

__all__ = ["PROBLEM"]

ON_INFEASIBLE = Option(
    "on_infeasible",
    str,
    None,
    "when alpha cannot be reached: report infeasible (none) or select all / all eligible stops "
    "(default: the instance's on_infeasible)",
    choices=("none", "select-all", "select-eligible"),
)
BACKEND = Option(
    "backend",
    str,
    "auto",
    "HiGHS path: the declared Pyomo model, or the highspy matrix (auto)",
    choices=("auto", "pyomo", "highspy"),
)
HEURISTIC_BACKEND = Option(
    "backend",
    str,
    None,
    "HiGHS path for the infeasibility check (default: the highspy matrix)",
    choices=("auto", "pyomo", "highspy"),
)

GENERATOR_OPTIONS = Options(
    Option(
        "family",
        str,
        "thesis",
        "thesis: straight bus lines across a square field; gtfs: stops, routes and timetable "
        "of a GTFS feed",
        choices=("thesis", "gtfs"),
    ),
    Option("gtfs", str, None, "family gtfs: the feed (.zip or folder; bundled: sample-feed)"),
    Option("at", str, "08:00:00", "family gtfs: time of the event (H:MM[:SS])"),
    Option(
        "horizon",
        float,
        3600.0,
        "family gtfs: buses arriving up to this long after the event (s)",
        min=0.0,
        min_exclusive=True,
    ),
    Option("date", str, None, "family gtfs: service day YYYYMMDD (default: every trip)"),
    Option("routes", list, None, "family gtfs: route ids to keep (default: all)"),
    Option("bbox", list, None, "family gtfs: keep stops in [west, south, east, north] (degrees)"),
    Option("sensors", int, 400, "sensor nodes of the unit-disk graph", min=1, max=1_000_000),
    Option("stops", int, 37, "bus stops", min=1, max=1_000_000),
    Option("width", float, 2000.0, "field width (m)", min=0.0, min_exclusive=True),
    Option("height", float, 2000.0, "field height (m)", min=0.0, min_exclusive=True),
    Option(
        "radius",
        float,
        200.0,
        "radio range of the unit-disk graph (m)",
        min=0.0,
        min_exclusive=True,
    ),
    Option(
        "headways",
        list,
        None,
        "bus line headways (s); default the thesis's 600, 360, 780, 480, 900",
    ),
    Option("line_names", list, None, "bus line names"),
    Option("delta", float, 90.0, "allowed latency Delta (s)", min=0.0, min_exclusive=True),
    Option(
        "alpha", float, 0.997, "required success probability", min=0.0, min_exclusive=True, max=1.0
    ),
    Option("beta", float, 1.0, "time per hop (s)", min=0.0),
    Option("packet_bits", float, 4000.0, "urgent message size (bit)", min=0.0, min_exclusive=True),
    Option(
        "arrival_std",
        list,
        None,
        "range [lo, hi] of the arrival-time standard deviation (s); default [10, 60]",
    ),
    Option(
        "stop_mean", list, None, "range [lo, hi] of the mean stop duration (s); default [10, 40]"
    ),
    Option(
        "stop_std",
        list,
        None,
        "range [lo, hi] of the stop-duration standard deviation (s); default [3, 10]",
    ),
    Option(
        "source", int, None, "index of the source sensor (default: nearest the field centre)", min=0
    ),
    Option(
        "probability_model", str, "exact", "success probability model", choices=("exact", "thesis")
    ),
    Option("include_sensors", bool, True, "store sensor positions in the instance (for plots)"),
    Option("name", str, None, "instance name"),
)


def generate(seed: int = 0, **options: Any) -> dict[str, Any]:
    """The thesis's simulated setting (see :func:`mobopt.instances.target_selection.generate_target_selection`)."""
    for key in ("headways", "arrival_std", "stop_mean", "stop_std", "line_names"):
        if options.get(key) is None:
            options.pop(key, None)
    gtfs_keys = ("gtfs", "at", "horizon", "date", "routes", "bbox")
    if options.pop("family", "thesis") == "gtfs":
        from mobopt.instances.gtfs import target_selection_document

        feed = options.pop("gtfs", None)
        if feed is None:
            raise InstanceError("family gtfs needs --gtfs FEED.zip", "gtfs")
        for key in ("stops", "width", "height", "headways", "line_names"):
            if options.pop(key, None) is not None:
                raise InstanceError(f"family gtfs takes {key} from the feed", key)
        return target_selection_document(feed, seed=seed, **options)
    for key in gtfs_keys:
        if options.pop(key, None) is not None:
            raise InstanceError(f"only family gtfs takes {key}", key)
    return data.generate_target_selection(seed=seed, **options)


PROBLEM = Problem(
    id="target-selection",
    sense="min",
    description="urgent-message target bus-stop selection (thesis ch. 7, I-UMDPC)",
    read=data.read_target_selection,
    write=data.write_target_selection,
    evaluate=data.evaluate_target_selection,
    summary=data.summarize_target_selection,
    methods=(
        Method(
            "exact",
            solvers.exact_target_selection,
            "exact",
            "covering-knapsack BLP with HiGHS (highspy matrix; the Pyomo model with backend=pyomo)",
            default=True,
            options=Options(MIP_GAP, THREADS, BACKEND, ON_INFEASIBLE, SOLVER_OPTIONS),
        ),
        Method(
            "greedy",
            solvers.greedy_target_selection,
            "heuristic",
            "largest w/c first, completion step, redundancy clean-up",
            options=Options(ON_INFEASIBLE, HEURISTIC_BACKEND),
        ),
        Method(
            "umdpc",
            solvers.umdpc_target_selection,
            "heuristic",
            "thesis baseline UMDPC: same BLP with stop durations ignored",
            options=Options(ON_INFEASIBLE, BACKEND),
        ),
        Method(
            "stash",
            solvers.stash_target_selection,
            "heuristic",
            "baseline Stash, per-line variant: cheapest reachable stop per bus line",
            options=Options(ON_INFEASIBLE, HEURISTIC_BACKEND),
        ),
        Method(
            "stash-bus",
            solvers.stash_bus_target_selection,
            "heuristic",
            "baseline Stash as the thesis uses it: cheapest reachable stop per bus",
            options=Options(ON_INFEASIBLE, HEURISTIC_BACKEND),
        ),
    ),
    model=Model(build_target_selection),
    generator=Generator(
        generate,
        "thesis ch. 7 setting: sensors on a unit-disk graph, stops on bus lines",
        GENERATOR_OPTIONS,
    ),
    plot=plot_target_selection,
    actions={
        # about 1e5 trials per second and selection on the thesis instance, with margin
        "simulate": Action(solvers.simulate_target_selection, trials_per_second=1e5)
    },
    examples=("target-selection-small", "target-selection-thesis", "target-selection-infeasible"),
)
