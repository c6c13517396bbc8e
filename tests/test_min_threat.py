"""Minimum-threat navigation: instances, evaluator, the exact level sweep, the thesis's errata, CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mobopt import api
from mobopt.core.errors import InstanceError
from mobopt.core.results import Status
from mobopt.geometry.arcs import Arc
from mobopt.geometry.paths import path_to_json
from mobopt.geometry.regions import ConvexRegion, convexity_defect
from mobopt.geometry.segments import Line
from mobopt.instances.min_threat import MinThreatInstance, evaluate_min_threat, generate_min_threat
from mobopt.models.min_threat import crossings, obstacle_links
from mobopt.problems import instance_from_dict, instance_to_dict
from mobopt.solvers.min_threat import critical_levels, min_threat_level, thesis_levels

SIMS = {  # bundled settings: thesis value of theta (the coordinates are ours, see each description)
    "min-threat-sim1": 0.00,
    "min-threat-sim2": 0.06,
    "min-threat-sim3": 0.07,
    "min-threat-sim4": 0.08,
    "min-threat-sim5": 0.10,
    "min-threat-sim4-unequal": 0.03,
    "min-threat-sim5-unequal": 0.05,
}


def corridor(
    agents, *, height=20.0, heading=math.pi, start=(125.0, None), dest=(25.0, None), turn=3.0
):
    reg = ConvexRegion.rectangle(0, 0, 150, height)
    s = (start[0], height / 2 if start[1] is None else start[1])
    f = (dest[0], height / 2 if dest[1] is None else dest[1])
    return MinThreatInstance(reg, s, heading, f, turn, tuple(agents))


# ------------------------------------------------------------------------------ geometry of regions


@pytest.mark.unit
def test_region_containment_and_arcs():
    sq = ConvexRegion.rectangle(0, 0, 10, 10)
    assert sq.contains([(5, 5), (0, 10), (10.1, 5)]).tolist() == [True, True, False]
    # a circle of radius 2 around (5, 8): the upper arc (angle pi/2) reaches y = 10, inside; around (5, 9) not
    assert sq.arcs_inside([(5, 8)], [2.0], [0.0], [math.pi])[0]
    assert not sq.arcs_inside([(5, 9)], [2.0], [0.0], [math.pi])[0]
    assert sq.arcs_inside([(5, 9)], [2.0], [math.pi + 0.1], [math.pi - 0.2])[
        0
    ]  # the lower half only
    disk = ConvexRegion.circle(0, 0, 10)
    assert disk.arcs_inside([(5, 0)], [5.0], [-1.0], [2.0])[0]  # touches at (10, 0)
    assert not disk.arcs_inside([(5.5, 0)], [5.0], [-1.0], [2.0])[0]
    assert disk.arcs_inside([(5.5, 0)], [5.0], [2.0], [2.0])[0]  # the far side only
    Q, d = sq.edge_closest_points([(2, 3)])
    assert sorted(d[0].tolist()) == pytest.approx([2, 3, 7, 8])
    p, q = sq.clip_segment((-5, 5), (15, 5))
    assert p.tolist() == pytest.approx([0, 5]) and q.tolist() == pytest.approx([10, 5])
    assert ConvexRegion.circle(0, 0, 1).clip_segment((2, 2), (3, 3)) is None


@pytest.mark.unit
@pytest.mark.parametrize(
    "pts,needle",
    [
        ([(0, 0), (2, 0), (1, 0.2), (2, 2), (0, 2)], "not convex"),
        ([(0, 0), (1, 0), (2, 0), (1, 1)], "collinear"),
        ([(0, 0), (1, 1)], "at least 3"),
        ([(0, 0), (0, 0), (1, 1)], "coincide"),
    ],
)
def test_convexity_defects(pts, needle):
    assert needle in convexity_defect(pts)
    assert convexity_defect([(0, 0), (1, 0), (1, 1), (0, 1)]) is None
    assert convexity_defect([(0, 1), (1, 1), (1, 0), (0, 0)]) is None  # clockwise is fine


@pytest.mark.unit
def test_crossings_are_signed_and_collinear_pieces_do_not_cross():
    s, t = (0, 0), (10, 0)
    a = [(5, -1), (5, 1), (5, 1), (12, -1), (2, 0), (2, 0)]
    b = [(5, 1), (5, -1), (6, 2), (12, 1), (4, 0), (3, -1)]
    assert crossings(a, b, s, t).tolist() == [1, -1, 0, 0, 0, -1]


# ------------------------------------------------------------------------------ instances


@pytest.mark.unit
@pytest.mark.parametrize("name", sorted(SIMS) + ["min-threat-far-wall", "min-threat-goal-in-disk"])
def test_bundled_examples_round_trip(name):
    inst = api.load(name)
    doc = instance_to_dict(inst)
    again = instance_from_dict(doc)
    assert instance_to_dict(again) == doc
    assert inst.turn_radius == pytest.approx(3.0)  # v = 1.5 m/s, u_M = 0.5 rad/s
    if name in SIMS:
        assert "invented" in inst.description


@pytest.mark.unit
def test_generator_is_seeded_and_valid():
    a = generate_min_threat(7, agents=12)
    b = generate_min_threat(7, agents=12)
    assert a == b and len(a["agents"]) == 12
    inst = instance_from_dict(a)
    assert inst.n == 12 and inst.heading == pytest.approx(math.pi)
    assert generate_min_threat(8, agents=12) != a
    free = instance_from_dict(
        generate_min_threat(1, agents=3, free_heading=True, radius_spread=0.3)
    )
    assert free.heading is None and not free.identical_radii


BASE = {
    "problem": "min-threat",
    "region": {"rectangle": [0, 0, 100, 40]},
    "start": {"x": 90, "y": 20, "heading": 3.14},
    "destination": {"x": 10, "y": 20},
    "turn_radius": 3.0,
    "agents": [{"x": 50, "y": 20, "radius": 12}],
}


@pytest.mark.unit
@pytest.mark.parametrize(
    "change,field,needle",
    [
        ({"start": {"x": 120, "y": 20}}, "start", "outside the region"),
        ({"destination": {"x": 10, "y": -1}}, "destination", "outside the region"),
        (
            {"agents": [{"x": 50, "y": 20, "radius": 3.0}]},
            "agents[0].radius",
            "must exceed the turn radius",
        ),
        (
            {"region": {"polygon": [[0, 0], [100, 0], [50, 10], [100, 40], [0, 40]]}},
            "region.polygon",
            "convex",
        ),
        ({"region": {"rectangle": [0, 0, 100]}}, "region.rectangle", "4 numbers"),
        ({"region": {"circle": [0, 0, -1]}}, "region.circle", "radius"),
        ({"region": {"ellipse": [0, 0, 1]}}, "region", "unknown region kind"),
        ({"threat": "gaussian"}, "threat", "must be one of"),
        (
            {"agents": [{"x": 50, "y": 20, "radius": 12, "colour": 1}]},
            "agents[0].colour",
            "unknown key",
        ),
        ({"destination": {"x": 90, "y": 20}}, "destination", "coincides"),
    ],
)
def test_bad_instances_name_the_field(change, field, needle):
    doc = dict(BASE, **change)
    with pytest.raises(InstanceError) as err:
        instance_from_dict(doc)
    assert err.value.field == field and needle in str(err.value)


@pytest.mark.unit
def test_speed_and_turn_rate_give_the_radius():
    doc = {k: v for k, v in BASE.items() if k != "turn_radius"}
    doc.update(speed=1.5, max_turn_rate=0.5)
    assert instance_from_dict(doc).turn_radius == pytest.approx(3.0)
    with pytest.raises(InstanceError, match="not both"):
        instance_from_dict(dict(doc, turn_radius=3.0))


@pytest.mark.unit
@pytest.mark.parametrize(
    "change,needle",
    [
        ({"start": {"x": 120, "y": 20}}, "field 'start'"),
        ({"agents": [{"x": 50, "y": 20, "radius": 2.0}]}, "field 'agents[0].radius'"),
        (
            {"region": {"polygon": [[0, 0], [100, 0], [50, 10], [100, 40], [0, 40]]}},
            "field 'region.polygon'",
        ),
    ],
)
def test_cli_bad_input_exits_2_naming_the_field(change, needle, tmp_path, capsys):
    import yaml

    from mobopt.cli import main

    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(dict(BASE, **change)))
    assert main(["solve", str(path)]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err


@pytest.mark.unit
def test_cli_show_formulation_and_no_export(tmp_path, capsys):
    from mobopt.cli import main

    assert main(["show", "min-threat-sim2", "--formulation"]) == 0
    out = capsys.readouterr().out
    assert "critical" in out.lower() and "Theorem 1" in out
    assert main(["export", "min-threat-sim2", "--lp", str(tmp_path / "x.lp")]) == 2
    assert "no LP/MPS model" in capsys.readouterr().err
    assert not (tmp_path / "x.lp").exists()


# ------------------------------------------------------------------------------ evaluator


@pytest.mark.unit
def test_evaluator_threat_is_exact_on_lines_and_arcs():
    inst = corridor([(75.0, 14.0, 12.0)], height=40.0, start=(125.0, 2.0), dest=(25.0, 2.0))
    line = [Line((125.0, 2.0), (25.0, 2.0))]
    ev = evaluate_min_threat(inst, {"path": path_to_json(line)})
    assert ev.feasible and ev.objective == pytest.approx(
        1 - 12.0 / 12.0 + 0.0, abs=1e-12
    )  # d = 12: threat 0
    inst2 = corridor([(75.0, 8.0, 12.0)], height=40.0, start=(125.0, 2.0), dest=(25.0, 2.0))
    ev = evaluate_min_threat(inst2, {"path": path_to_json(line)})
    assert ev.objective == pytest.approx(0.5) and ev.metrics["length"] == pytest.approx(100.0)
    # an arc: the agent at the centre of a circle of radius 5 -> distance 5 everywhere on it
    inst3 = MinThreatInstance(
        ConvexRegion.circle(0, 0, 50),
        (5.0, 0.0),
        math.pi / 2,
        (-5.0, 0.0),
        3.0,
        ((0.0, 0.0, 10.0),),
    )
    arc = [Arc((0.0, 0.0), 5.0, 0.0, math.pi)]
    ev = evaluate_min_threat(inst3, {"path": path_to_json(arc), "length": 5 * math.pi})
    assert ev.feasible and ev.objective == pytest.approx(0.5)
    # the agent off centre: the nearest point of the half circle is its middle (0, 5)
    inst4 = MinThreatInstance(
        ConvexRegion.circle(0, 0, 50), (5.0, 0.0), math.pi / 2, (-5.0, 0.0), 3.0, ((0.0, 9.0, 8.0),)
    )
    assert evaluate_min_threat(inst4, {"path": path_to_json(arc)}).objective == pytest.approx(
        1 - 4 / 8
    )


@pytest.mark.unit
def test_evaluator_rejects_bad_paths():
    inst = corridor([], height=40.0, start=(125.0, 20.0), dest=(25.0, 20.0))
    good = [Line((125.0, 20.0), (25.0, 20.0))]
    assert evaluate_min_threat(inst, {"path": path_to_json(good)}).feasible
    cases = {
        "not at the start": [Line((120.0, 20.0), (25.0, 20.0))],
        "not at the destination": [Line((125.0, 20.0), (30.0, 20.0))],
        "initial heading": [Line((125.0, 20.0), (125.0, 30.0)), Line((125.0, 30.0), (25.0, 20.0))],
        "not smooth": [
            Line((125.0, 20.0), (75.0, 20.0)),
            Line((75.0, 20.0), (25.0, 10.0)),
            Line((25.0, 10.0), (25.0, 20.0)),
        ],
        "leaves the region": [
            Line((125.0, 20.0), (75.0, 20.0)),
            Arc((75.0, 32.0), 12.0, -math.pi / 2, -2 * math.pi),
            Line((75.0, 20.0), (25.0, 20.0)),
        ],
        "curvature": [
            Line((125.0, 20.0), (75.0, 20.0)),
            Arc((75.0, 21.0), 1.0, -math.pi / 2, -2 * math.pi),
            Line((75.0, 20.0), (25.0, 20.0)),
        ],
    }
    for needle, path in cases.items():
        ev = evaluate_min_threat(inst, {"path": path_to_json(path)})
        assert not ev.feasible and any(needle in v for v in ev.violations), (needle, ev.violations)
    ev = evaluate_min_threat(inst, {"path": path_to_json(good), "length": 99.0})
    assert not ev.feasible and "claimed length" in ev.violations[0]
    assert not evaluate_min_threat(inst, {"path": [{"type": "spline"}]}).feasible


# ------------------------------------------------------------------------------ levels and the sweep


@pytest.mark.unit
def test_one_agent_in_a_corridor_binds_at_the_far_wall():
    # nearest wall at 8.72 m (level 0.273), far wall at 11.28 m: the corridor opens at 0.06
    inst = corridor([(75.0, 11.28, 12.0)])
    lvl = min_threat_level(inst)
    assert (
        lvl.theta == pytest.approx(0.06)
        and lvl.kind == "boundary"
        and lvl.point == pytest.approx((75.0, 0.0))
    )
    assert 0.06 == pytest.approx(min(critical_levels(inst)[critical_levels(inst) > 0]))


@pytest.mark.unit
def test_levels_of_pairs_follow_appendix_b():
    # D = 20 < R_i + R_j = 12 + 8: level 1 - 20/20 = 0 (touching) ... move closer: D = 15 -> 0.25
    inst = corridor([(75.0, 2.5, 12.0), (75.0, 17.5, 8.0)], height=20.0)
    L = obstacle_links(inst)
    pair = L.kind == 2
    assert L.level[pair] == pytest.approx([0.25])
    # the critical point divides P_i P_j in the ratio R_i : R_j (Appendix B)
    assert L.point[pair][0] == pytest.approx((75.0, 2.5 + 15 * 12 / 20))
    assert min_threat_level(inst).theta == pytest.approx(0.25)


@pytest.mark.unit
def test_a_ring_of_disks_around_the_start_blocks():
    ring = [
        (60 + 15 * math.cos(a), 50 + 15 * math.sin(a), 6.0)
        for a in np.linspace(0, 2 * math.pi, 12, endpoint=False)
    ]
    inst = MinThreatInstance(
        ConvexRegion.rectangle(0, 0, 120, 100), (60.0, 50.0), None, (10.0, 50.0), 3.0, tuple(ring)
    )
    D = 2 * 15 * math.sin(math.pi / 12)
    assert min_threat_level(inst).theta == pytest.approx(1 - D / 12)  # the ring's links, not a wall
    # the same ring around neither point does not block
    far = MinThreatInstance(
        ConvexRegion.rectangle(0, 0, 120, 100), (110.0, 50.0), None, (10.0, 50.0), 3.0, tuple(ring)
    )
    assert min_threat_level(far).theta == 0.0


@pytest.mark.unit
def test_agents_outside_the_region_still_block():
    # one agent below the corridor, one above, overlapping inside it: a barrier through the exterior
    inst = corridor([(75.0, -6.0, 16.0), (75.0, 24.0, 16.0)], height=20.0)
    lvl = min_threat_level(inst)
    assert lvl.theta == pytest.approx(1 - 30 / 32) and lvl.kind == "pair"
    apart = corridor(
        [(75.0, -6.0, 16.0), (75.0, 27.0, 16.0)], height=20.0
    )  # D = 33 > 32: a gap at 0
    assert min_threat_level(apart).theta == 0.0


@pytest.mark.unit
def test_theta_for_a_thousand_agents():
    """The level on a 1,000-agent corridor is a threat value (its speed is measured by
    benchmarks/min_threat_speed.py, not asserted here)."""
    inst = instance_from_dict(generate_min_threat(1, agents=1000, width=1260.0, height=380.0))
    lvl = min_threat_level(inst)
    assert 0 < lvl.theta < 1
    assert min_threat_level(inst).theta == lvl.theta  # deterministic


# ------------------------------------------------------------------------------ methods on the bundled settings


@pytest.mark.solver
@pytest.mark.parametrize("name", sorted(SIMS))
def test_exact_reproduces_the_thesis_levels(name):
    inst = api.load(name)
    r = api.solve(inst, "exact")
    assert r.status == Status.OPTIMAL and r.verified, r.message
    assert r.objective == pytest.approx(SIMS[name], abs=1e-9) and r.bound == pytest.approx(
        SIMS[name], abs=1e-9
    )
    assert r.solution["length"] == pytest.approx(r.metrics["length"])
    if name == "min-threat-sim4":
        # Fig. 15a's caption says R(theta) = 9.2 m; with R = 12 and theta = 0.08 it is 11.04 m
        assert r.metrics["radius_at_theta"][0] == pytest.approx(11.04)
        assert r.metrics["radius_at_theta"][0] == pytest.approx(inst.radii[0] * (1 - r.objective))


@pytest.mark.solver
def test_far_wall_erratum():
    inst = api.load("min-threat-far-wall")
    exact = api.solve(inst, "exact")
    assert exact.status == Status.OPTIMAL and exact.objective == pytest.approx(0.06)
    assert exact.metrics["binding"] == "boundary" and exact.metrics["critical_point"][
        1
    ] == pytest.approx(0.0)
    lv = thesis_levels(inst)
    assert not np.any(np.isclose(lv, 0.06)) and np.any(np.isclose(lv, 1 - 13.08 / 18))
    literal = api.solve(inst, "thesis")  # BFS + heading check: no viable path at any level it has
    assert literal.status == Status.NO_SOLUTION
    assert literal.metrics["first_connected_level"] == pytest.approx(1 - 13.08 / 18)
    bfs = api.solve(inst, "thesis", search="viable-bfs")
    assert (
        bfs.status == Status.FEASIBLE
        and bfs.verified
        and bfs.objective == pytest.approx(1 - 13.08 / 18)
    )


@pytest.mark.solver
def test_destination_inside_a_disk():
    inst = api.load("min-threat-goal-in-disk")
    r = api.solve(inst, "exact")
    assert r.status == Status.OPTIMAL and r.verified and r.objective == pytest.approx(0.5)
    assert r.metrics["binding"] == "destination"
    for search in ("bfs", "viable-bfs"):
        assert api.solve(inst, "thesis", search=search).status == Status.NO_SOLUTION


@pytest.mark.solver
def test_bfs_is_not_the_shortest():
    inst = api.load("min-threat-sim1")
    exact = api.solve(inst, "exact")
    bfs = api.solve(inst, "thesis", search="viable-bfs")
    assert bfs.objective == pytest.approx(exact.objective)
    assert bfs.solution["length"] > exact.solution["length"] + 1.0


@pytest.mark.solver
def test_free_heading_circle_and_polygon_regions():
    circ = MinThreatInstance(
        ConvexRegion.circle(50, 50, 50),
        (90.0, 50.0),
        None,
        (10.0, 50.0),
        3.0,
        ((50.0, 70.0, 35.0), (50.0, 30.0, 35.0)),
    )
    r = api.solve(circ, "exact")
    # wall links 1 - 30/35 are weaker than the pair link 1 - 40/70: the barrier opens at the wall
    assert r.status == Status.OPTIMAL and r.verified and r.objective == pytest.approx(1 - 30 / 35)
    assert api.solve(circ, "voronoi").objective == pytest.approx(r.objective)
    poly = MinThreatInstance(
        ConvexRegion.polygon([(0, 0), (100, -10), (110, 40), (-5, 45)]),
        (90.0, 20.0),
        math.pi,
        (10.0, 20.0),
        3.0,
        ((50.0, 5.0, 20.0), (52.0, 32.0, 20.0)),
    )
    r = api.solve(poly, "exact")
    assert r.status == Status.OPTIMAL and r.verified and r.objective > 0
    assert api.solve(poly, "voronoi").objective == pytest.approx(r.objective)


@pytest.mark.solver
def test_compare_and_plot(tmp_path, capsys):
    from mobopt.cli import main

    out = tmp_path / "cmp.json"
    assert main(["compare", "min-threat-far-wall", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert {d["method"] for d in data} == {"exact", "thesis", "voronoi"}
    png = tmp_path / "p.png"
    from mobopt.problems import plot

    inst = api.load("min-threat-sim4")
    plot(inst, [api.solve(inst, "exact")], str(png))
    assert png.stat().st_size > 1000


@pytest.mark.unit
def test_restrict_to_region_drops_pieces_outside():
    from mobopt.geometry.regions import restrict_to_region
    from mobopt.geometry.tangent_graph import build_tangent_graph, shortest_path

    # one disk near the lower wall: the free shortest path goes round below it (counter-clockwise),
    # which leaves the corridor y >= 5; inside it the path must go round above, and is longer
    g = build_tangent_graph([((50.0, 12.0), 8.0)], start=(10.0, 6.0), goal=(90.0, 6.0))
    free_len, free_path = shortest_path(g)
    (free_arc,) = [p for p in free_path if isinstance(p, Arc)]
    assert free_arc.sweep > 0  # below the centre: the corridor must forbid it
    inside = restrict_to_region(g, ConvexRegion.rectangle(0, 5, 100, 30))
    length, pieces = shortest_path(inside)
    assert inside.n_edges < g.n_edges and length > free_len + 1.0
    (arc,) = [p for p in pieces if isinstance(p, Arc)]
    assert arc.sweep < 0 and arc.center[1] + arc.radius <= 30 + 1e-9  # round above, inside
    # arcs below the minimum radius are dropped: the only way past the disk goes, nothing is left
    tight = restrict_to_region(g, ConvexRegion.rectangle(-10, -10, 110, 30), min_arc_radius=9.0)
    assert shortest_path(tight) == (math.inf, None)


@pytest.mark.solver
def test_a_start_heading_into_a_disk_is_feasible_with_the_bound():
    inst = MinThreatInstance(
        ConvexRegion.rectangle(0, 0, 100, 40),
        (80.0, 20.0),
        math.pi,
        (10.0, 20.0),
        3.0,
        ((75.0, 20.0, 12.0),),
    )
    r = api.solve(inst, "exact")
    assert r.status == Status.FEASIBLE and r.verified and r.bound == pytest.approx(1 - 5 / 12)
    assert r.objective > r.bound and "turning circle" in r.message
    away = MinThreatInstance(inst.region, inst.start, 0.0, inst.destination, 3.0, inst.agents)
    r = api.solve(away, "exact")  # heading straight out of the disk: the bound T(p0) is reached
    assert r.status == Status.OPTIMAL and r.objective == pytest.approx(1 - 5 / 12)
