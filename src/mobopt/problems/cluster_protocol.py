"""Unequal-cluster routing with a bus-mounted mobile sink (thesis ch. 5)."""

from __future__ import annotations

from typing import Any

from mobopt.core.options import Option, Options
from mobopt.core.problem import Action, Generator, Method, Model, Problem
from mobopt.instances import cluster_protocol as data
from mobopt.models.cluster_protocol import build_cluster_protocol_lp
from mobopt.plotting.cluster_protocol import plot_cluster_protocol
from mobopt.solvers import cluster_baselines as baselines
from mobopt.solvers import cluster_protocol as solvers

__all__ = ["PROBLEM"]

UNTIL = Options(
    Option(
        "until",
        str,
        "hnd",
        "run until the first death (fnd), half dead (hnd) or all dead (all)",
        choices=solvers.UNTIL,
    )
)

_POSITIVE: dict[str, Any] = {"min": 0.0, "min_exclusive": True}
MASP_OPTIONS = Options(
    UNTIL,
    Option(
        "assignment",
        str,
        "exact",
        "subsink assignment the run uses: the integer program (HiGHS) or the greedy heuristic",
        choices=("exact", "greedy"),
    ),
    Option(
        "rebuild",
        str,
        "greedy",
        "assignment after a node dies (FND never depends on it): greedy, or the same method",
        choices=("greedy", "same"),
    ),
    Option("node_range", float, 30.0, "node communication range (m)", **_POSITIVE),
    Option("ms_range", float, 30.0, "mobile sink range: subsinks lie within it (m)", **_POSITIVE),
    Option("speed", float, 10.0, "bus speed (m/s), sets the sink's contact time", **_POSITIVE),
    Option("rate", float, 250_000.0, "sink link rate (bit/s)", **_POSITIVE),
    Option("slack", int, 0, "candidate subsinks up to this many hops beyond the shortest", min=0),
)
MOBICLUSTER_OPTIONS = Options(
    UNTIL,
    Option("node_range", float, 60.0, "node communication range (m)", **_POSITIVE),
    Option("ms_range", float, 100.0, "mobile sink range (m)", **_POSITIVE),
    Option(
        "rn_range", float, None, "rendezvous nodes lie within it (m; default ms_range)", **_POSITIVE
    ),
    Option("radius_near", float, 20.0, "cover range of nodes near the route (m)", **_POSITIVE),
    Option("radius_far", float, 30.0, "cover range of nodes far from the route (m)", **_POSITIVE),
    Option(
        "split",
        float,
        None,
        "route distance between near and far (m; default half the largest)",
        min=0.0,
    ),
    Option("candidate_p", float, 0.2, "probability of becoming a CH candidate", min=0.0, max=1.0),
    Option(
        "aggregation", float, 0.3, "a head's packet: this share of its cluster's raw bits", min=0.0
    ),
    Option(
        "rounds_per_cycle",
        int,
        None,
        "rounds between reclusterings (default the instance's k)",
        min=1,
    ),
)

GENERATOR_OPTIONS = Options(
    Option(
        "family",
        str,
        "synthetic",
        "synthetic: a rectangle field with a straight or loop route; gtfs: a GTFS route's "
        "shape (or its stops in order) through a field around it",
        choices=("synthetic", "gtfs"),
    ),
    Option("gtfs", str, None, "family gtfs: the feed (.zip or folder; bundled: sample-feed)"),
    Option(
        "margin",
        float,
        None,
        "family gtfs: field beyond the route's box on each side (m); default ms_range",
        min=0.0,
    ),
    Option("count", int, 250, "number of sensors", min=1, max=1_000_000),
    Option("layout", str, "uniform", "node layout", choices=data.LAYOUTS),
    Option("width", float, 100.0, "field width (m)", min=0.0, min_exclusive=True),
    Option("height", float, 100.0, "field height (m)", min=0.0, min_exclusive=True),
    Option(
        "route",
        str,
        None,
        "bus route: bottom (along y = 0, the default), middle or loop; family gtfs: a route_id "
        "(default: the feed's first route with stop times)",
    ),
    Option("ms_range", float, 30.0, "range of the mobile sink (m)", min=0.0, min_exclusive=True),
    Option("alpha", float, 0.4, "cover range weight alpha", min=0.0, max=1.0),
    Option("R0", float, 30.0, "node communication range R0 (m)", min=0.0, min_exclusive=True),
    Option("explicit", bool, True, "write the nodes out (false: keep the seeded layout spec)"),
    Option("name", str, None, "instance name"),
)


def _generate(
    seed: int = 0,
    *,
    family: str = "synthetic",
    gtfs: str | None = None,
    margin: float | None = None,
    route: str | None = None,
    **options: Any,
) -> dict[str, Any]:
    """The synthetic generator, or a GTFS route as the bus trajectory (family gtfs)."""
    from mobopt.core.errors import InstanceError

    if family == "gtfs":
        from mobopt.instances.gtfs import cluster_protocol_document

        if gtfs is None:
            raise InstanceError("family gtfs needs --gtfs FEED.zip", "gtfs")
        for key in ("width", "height", "explicit"):
            if options.pop(key, None) is not None:
                raise InstanceError(f"family gtfs takes {key} from the route", key)
        return cluster_protocol_document(gtfs, seed=seed, route=route, margin=margin, **options)
    for key, value in (("gtfs", gtfs), ("margin", margin)):
        if value is not None:
            raise InstanceError(f"only family gtfs takes {key}", key)
    return data.generate_cluster_protocol(seed=seed, route=route or "bottom", **options)


def _first_cycle_lp(inst: data.ClusterProtocolInstance) -> Any:
    """The lifetime LP of the corrected protocol's first clustering (seed 0), as ``export`` writes it."""
    cyc, energy, _ = solvers.first_cycle(inst, 0, "corrected")
    if cyc is None:
        from mobopt.core.errors import InstanceError

        raise InstanceError("no cluster head is elected in the first cycle", "protocol")
    return build_cluster_protocol_lp(inst, cyc.head, energy, cyc.next)


PROBLEM = Problem(
    id=data.PROBLEM_ID,
    sense="max",
    description="unequal-cluster routing to a bus-mounted mobile sink: network lifetime (FND rounds) (ch. 5)",
    read=data.read_cluster_protocol,
    write=data.write_cluster_protocol,
    evaluate=data.evaluate_cluster_protocol,
    summary=data.summarize_cluster_protocol,
    methods=(
        # not in `compare` by default: its objective and bound are about one frozen clustering,
        # a different (shorter) lifetime than the re-clustering protocol the heuristics run
        Method(
            "exact",
            solvers.exact_cluster_protocol,
            "exact",
            "first cycle's clustering frozen: eta-rule FND (incumbent) and the max-lifetime LP bound",
            default=True,
            in_compare=False,
            preload=("pyomo.environ",),
        ),
        Method(
            "corrected",
            solvers.corrected_cluster_protocol,
            "heuristic",
            "the protocol with the errata fixed (cover range, ties by id, strictly lower hop)",
            options=UNTIL,
        ),
        Method(
            "thesis",
            solvers.thesis_cluster_protocol,
            "heuristic",
            "the protocol as printed (literal cover range, strict ties, no larger hop)",
            options=UNTIL,
        ),
        Method(
            "eeuc",
            solvers.eeuc_cluster_protocol,
            "heuristic",
            "EEUC baseline: competition radius from the Euclidean distance to the route",
            options=UNTIL,
        ),
        Method(
            "leach",
            solvers.leach_cluster_protocol,
            "heuristic",
            "LEACH baseline: p = 0.05 heads per cycle, heads send straight to the route",
            options=UNTIL,
        ),
        Method(
            "masp",
            baselines.masp_cluster_protocol,
            "heuristic",
            "MASP baseline: flat, shortest paths to subsinks assigned by an integer program (HiGHS)",
            options=MASP_OPTIONS,
            preload=("highspy",),
        ),
        Method(
            "mobicluster",
            baselines.mobicluster_cluster_protocol,
            "heuristic",
            "MobiCluster baseline: two cover-range sizes, 30 % aggregation, rendezvous nodes",
            options=MOBICLUSTER_OPTIONS,
        ),
    ),
    model=Model(_first_cycle_lp, lambda inst: build_cluster_protocol_lp),
    generator=Generator(
        _generate,
        "cluster-protocol instance (thesis ch. 5 settings)",
        GENERATOR_OPTIONS,
    ),
    plot=plot_cluster_protocol,
    actions={
        # 2 runs a second: 250-node runs to HND, four variants, measured on a loaded machine
        "simulate": Action(
            solvers.simulate_cluster_protocol, default_trials=10, trials_per_second=2.0
        )
    },
    examples=(
        "cluster-protocol-small",
        "cluster-protocol-uniform-250",
        "cluster-protocol-nonuniform-250",
        "cluster-protocol-shuttle",
    ),
)
