"""Minimum-threat theta* against brute force: a fine-grid bottleneck, shapely connectivity just below
and just above theta*, the Voronoi (maximal breach) method for identical radii; path lengths against
a polygon visibility-graph bracket."""

from __future__ import annotations

import pytest

from min_threat_oracles import grid_threat, random_instances, shapely_connected
from mobopt import api
from mobopt.core.results import Status
from mobopt.solvers.min_threat import min_threat_level, voronoi_threat_level

BUNDLED = [
    "min-threat-sim1",
    "min-threat-sim2",
    "min-threat-sim3",
    "min-threat-sim4",
    "min-threat-sim5",
    "min-threat-sim4-unequal",
    "min-threat-sim5-unequal",
    "min-threat-far-wall",
    "min-threat-goal-in-disk",
]


def _h_slack(inst, h):
    return 1.5 * h / float(inst.radii.min()) + 1e-9 if inst.n else 1e-9


@pytest.mark.solver
@pytest.mark.parametrize("name", BUNDLED)
def test_grid_bottleneck_bounds_theta_from_above(name):
    inst = api.load(name)
    theta = min_threat_level(inst).theta
    h = 1.0 if "sim5" in name else 0.5
    g = grid_threat(inst, h)
    assert theta - 1e-9 <= g <= theta + _h_slack(inst, h)


@pytest.mark.solver
def test_grid_converges_from_above():
    inst = api.load("min-threat-sim4")
    theta = min_threat_level(inst).theta
    vals = [grid_threat(inst, h) for h in (2.0, 1.0, 0.5, 0.25)]
    assert all(v >= theta - 1e-9 for v in vals)
    assert vals[-1] - theta <= 0.5 * (vals[0] - theta) + 1e-9
    assert vals[-1] <= theta + _h_slack(inst, 0.25)


@pytest.mark.solver
@pytest.mark.parametrize("name", BUNDLED)
def test_shapely_disconnected_below_and_connected_above(name):
    pytest.importorskip("shapely")
    inst = api.load(name)
    theta = min_threat_level(inst).theta
    delta = 2e-3
    if theta > delta:
        assert not shapely_connected(inst, theta - delta, outer=False)
    assert shapely_connected(inst, theta + delta, outer=True)


@pytest.mark.solver
def test_random_instances_against_grid_and_shapely():
    pytest.importorskip("shapely")
    for inst in random_instances(12):
        theta = min_threat_level(inst).theta
        g = grid_threat(inst, 1.0)
        assert theta - 1e-9 <= g <= theta + _h_slack(inst, 1.0), inst.name
        if theta > 2e-3:
            assert not shapely_connected(inst, theta - 2e-3, outer=False), inst.name
        if theta + 2e-3 < 1:
            assert shapely_connected(inst, theta + 2e-3, outer=True), inst.name


@pytest.mark.solver
def test_voronoi_agrees_on_identical_radii():
    for inst in random_instances(15, identical=True, seed0=300):
        assert voronoi_threat_level(inst) == pytest.approx(
            min_threat_level(inst).theta, abs=1e-9
        ), inst.name


@pytest.mark.solver
def test_exact_paths_reach_theta_on_random_instances():
    optimal = 0
    for inst in random_instances(9, seed0=500):
        r = api.solve(inst, "exact")
        assert r.status in (Status.OPTIMAL, Status.FEASIBLE, Status.NO_SOLUTION), r.message
        if r.status != Status.NO_SOLUTION:
            assert r.verified, r.message
            assert r.objective >= r.bound - 1e-9
        optimal += r.status == Status.OPTIMAL
    assert optimal >= 6


@pytest.mark.solver
def test_path_length_is_bracketed_by_polygon_visibility():
    """Free heading, a level a little above theta* (open gaps): the Dijkstra length lies between the
    visibility-graph lengths around inscribed and circumscribed polygons of the disks."""
    pytest.importorskip("shapely")
    from min_threat_oracles import visibility_length
    from mobopt.geometry.regions import ConvexRegion
    from mobopt.instances.min_threat import MinThreatInstance
    from mobopt.solvers.min_threat import viable_path

    cases = [
        MinThreatInstance(
            ConvexRegion.rectangle(0, 0, 150, 60),
            (125.0, 30.0),
            None,
            (15.0, 30.0),
            3.0,
            (
                (45, 11.64, 12.0),
                (45, 32.64, 12.0),
                (45, 53.64, 12.0),
                (80, 9.0, 12.0),
                (80, 30.0, 12.0),
            ),
        ),
        MinThreatInstance(
            ConvexRegion.circle(50, 50, 50),
            (90.0, 50.0),
            None,
            (10.0, 50.0),
            3.0,
            ((50.0, 72.0, 30.0), (50.0, 28.0, 30.0), (70.0, 50.0, 8.0)),
        ),
        MinThreatInstance(
            ConvexRegion.polygon([(0, 0), (110, -5), (120, 60), (40, 95), (-10, 60)]),
            (95.0, 40.0),
            None,
            (10.0, 40.0),
            3.0,
            ((50.0, 20.0, 22.0), (52.0, 62.0, 22.0), (30.0, 40.0, 6.0)),
        ),
    ]
    for inst in cases:
        theta = min(0.99, min_threat_level(inst).theta + 0.02)
        length, pieces, _ = viable_path(inst, theta)
        assert pieces is not None
        lo = visibility_length(inst, theta, outer=False)
        hi = visibility_length(inst, theta, outer=True)
        assert lo - 1e-6 <= length <= hi + 1e-6, (lo, length, hi)
        assert hi - lo <= 0.02 * length
