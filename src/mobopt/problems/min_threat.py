"""Minimum-threat navigation of a Dubins aircraft past static threat agents (thesis ch. 4 §4.7)."""

from __future__ import annotations

from mobopt.core.options import Option, Options
from mobopt.core.problem import Generator, Method, Model, Problem
from mobopt.instances import min_threat as data
from mobopt.models.min_threat import build_min_threat_lp, formulation_builders
from mobopt.plotting.min_threat import plot_min_threat
from mobopt.solvers import min_threat as solvers

__all__ = ["PROBLEM"]

GENERATOR_OPTIONS = Options(
    Option("agents", int, 10, "number of threat agents n", min=0),
    Option("width", float, 200.0, "corridor length (m), along x", min=0.0, min_exclusive=True),
    Option("height", float, 60.0, "corridor width (m), along y", min=0.0, min_exclusive=True),
    Option("radius", float, 12.0, "threat radius R_i (m)", min=0.0, min_exclusive=True),
    Option(
        "radius_spread",
        float,
        0.0,
        "relative spread of the radii: R (1 + U(-s, s))",
        min=0.0,
        max=0.9,
    ),
    Option(
        "turn_radius", float, 3.0, "minimum turning radius R_min (m)", min=0.0, min_exclusive=True
    ),
    Option("free_heading", bool, False, "leave the initial heading free"),
    Option("name", str, None, "instance name"),
)

PROBLEM = Problem(
    id="min-threat",
    sense="min",
    description="minimum-threat, then shortest, Dubins path to a destination past threat agents (ch. 4 §4.7)",
    read=data.read_min_threat,
    write=data.write_min_threat,
    evaluate=data.evaluate_min_threat,
    summary=data.summarize_min_threat,
    methods=(
        Method(
            "exact",
            solvers.exact_min_threat,
            "exact",
            "every critical level + one connectivity sweep (theta*), then Dijkstra in the tangent graph",
            default=True,
        ),
        Method(
            "thesis",
            solvers.thesis_min_threat,
            "heuristic",
            "as printed: nearest-boundary levels, linear scan, BFS, heading checked after the search",
            options=Options(
                Option(
                    "search",
                    str,
                    "bfs",
                    "bfs: BFS on the undirected extreme graph (as printed); "
                    "viable-bfs: BFS on the heading-consistent graph",
                    choices=("bfs", "viable-bfs"),
                )
            ),
        ),
        Method(
            "voronoi",
            solvers.voronoi_min_threat,
            "exact",
            "identical radii: maximal breach path on the Voronoi diagram (scipy.spatial), then Dijkstra",
        ),
    ),
    model=Model(build_min_threat_lp, formulation_builders),
    generator=Generator(
        data.generate_min_threat, "random corridor with n threat agents (seeded)", GENERATOR_OPTIONS
    ),
    plot=plot_min_threat,
    examples=(
        "min-threat-sim4",
        "min-threat-sim1",
        "min-threat-sim2",
        "min-threat-sim3",
        "min-threat-sim5",
        "min-threat-sim4-unequal",
        "min-threat-sim5-unequal",
        "min-threat-far-wall",
        "min-threat-goal-in-disk",
    ),
)
