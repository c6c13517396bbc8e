"""The optimal cluster radius for compressive data collection with a mobile sink (thesis ch. 6)."""

from __future__ import annotations

from mobopt.core.options import Option, Options
from mobopt.core.problem import Action, Generator, Method, Model, Problem
from mobopt.instances import cluster_radius as data
from mobopt.models.cluster_radius import build_cluster_radius_lp, formulation_builders
from mobopt.plotting.cluster_radius import plot_cluster_radius
from mobopt.solvers import cluster_radius as solvers

__all__ = ["PROBLEM"]

GENERATOR_OPTIONS = Options(
    Option("nodes", int, 400, "sensor nodes N", min=1),
    Option(
        "length",
        float,
        20.0,
        "field length L (m), the side the sink passes",
        min=0.0,
        min_exclusive=True,
    ),
    Option("width", float, 10.0, "field width W (m)", min=0.0, min_exclusive=True),
    Option("tour_time", float, 20.0, "tour time T (s)", min=0.0, min_exclusive=True),
    Option("measurements", int, 40, "compressive measurements M", min=1),
    Option("hop_range", float, 1.0, "single-hop range R0 (m)", min=0.0, min_exclusive=True),
    Option("hop_power", float, 1.0, "power per hop P", min=0.0, min_exclusive=True),
    Option("model", str, "continuous", "energy model", choices=data.MODELS),
    Option("name", str, None, "instance name"),
)

PROBLEM = Problem(
    id="cluster-radius",
    sense="min",
    description="optimal cluster radius for compressive data collection with a path-fixed mobile sink (ch. 6)",
    read=data.read_cluster_radius,
    write=data.write_cluster_radius,
    evaluate=data.evaluate_cluster_radius,
    summary=data.summarize_cluster_radius,
    methods=(
        Method(
            "exact",
            solvers.exact_cluster_radius,
            "exact",
            "closed-form stationary points + domain ends (continuous); hop-band ends (exact-hop)",
            default=True,
        ),
        Method(
            "grid",
            solvers.grid_cluster_radius,
            "heuristic",
            "energy on a uniform grid of radii",
            options=Options(Option("points", int, 2001, "grid points", min=2, max=100_000_000)),
        ),
        Method(
            "numeric",
            solvers.numeric_cluster_radius,
            "heuristic",
            "scipy bounded Brent (or L-BFGS-B from start_radius): local, may miss the global optimum",
            options=Options(
                Option(
                    "start_radius",
                    float,
                    None,
                    "start of a local search (m) instead of Brent",
                    min=0.0,
                    min_exclusive=True,
                    aliases=("start",),
                )
            ),
        ),
    ),
    model=Model(build_cluster_radius_lp, formulation_builders),
    generator=Generator(
        data.generate_cluster_radius,
        "cluster-radius instance (thesis ch. 6 settings by default)",
        GENERATOR_OPTIONS,
    ),
    plot=plot_cluster_radius,
    actions={
        "simulate": Action(
            solvers.simulate_cluster_radius,
            default_trials=30,
            estimate_seconds=solvers.simulation_seconds,  # the cost grows as N^3
        )
    },
    examples=("cluster-radius-n200", "cluster-radius-n400", "cluster-radius-n400-hop"),
)
