"""SVPP / k-SVPP: instances, evaluator, the direction DP, exact enumerations, bounds, MILP, CLI."""

from __future__ import annotations

import copy
import itertools
import math

import numpy as np
import pytest
import yaml

from mobopt import api
from mobopt.core.results import Status
from mobopt.geometry import circle_tangent, reading_arc_length
from mobopt.instances.svpp import (
    evaluate_ksvpp,
    evaluate_svpp,
    generate_ksvpp,
    generate_svpp,
    pair_tangents,
    reading_length_of,
    reading_vec,
)
from mobopt.models.svpp import fixed_order_dp
from mobopt.problems import instance_from_dict, instance_to_dict
from mobopt.solvers import ksvpp as K
from mobopt.solvers import svpp as S


def _inst(seed=0, n=6, **kw):
    kw.setdefault("side", 80.0)
    kw.setdefault("load", "r-high")
    return instance_from_dict(generate_svpp(seed, n=n, **kw))


def _brute_dirs(inst, order):
    """Every direction vector for a fixed order, summed directly."""
    best = math.inf
    for dirs in itertools.product((1, -1), repeat=len(order)):
        if inst.start is not None and dirs[0] != inst.start_direction:
            continue
        best = min(best, S.tour_cost(inst, order, dirs))
    return best


# ----------------------------------------------------------------------------------- geometry glue


@pytest.mark.unit
def test_pair_tangents_match_the_geometry_closed_form():
    rng = np.random.default_rng(1)
    c1 = rng.uniform(0, 50, size=(20, 2))
    c2 = c1 + rng.uniform(8, 40, size=(20, 2)) * rng.choice([-1, 1], size=(20, 2))
    L, p1, p2 = pair_tangents(c1, c2, 3.0)
    for m in range(20):
        for p, (s1, s2) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
            t = circle_tangent(c1[m], 3.0, s1, c2[m], 3.0, s2)
            assert L[p, m] == pytest.approx(t.length)
            assert np.allclose(p1[p, m], t.start) and np.allclose(p2[p, m], t.end)


@pytest.mark.unit
def test_vectorised_reading_rule_matches_the_scalar_one():
    R = 2.5
    loop = 2 * math.pi * R
    for a in (0.0, 1.0, loop - 1e-9, 3.0):
        for ell in (0.0, 0.5, a, a + loop, a + 2 * loop + 1e-3, 40.0):
            assert float(reading_vec(a, ell, R)) == pytest.approx(reading_arc_length(a, ell, R))


@pytest.mark.unit
def test_reading_length_from_data_uses_the_thesis_staircase():
    assert reading_length_of(1.0, 3.0, 3.0) == pytest.approx(1000 * 3 / 250)  # 250 KB/s within 20 m
    assert reading_length_of(0.5, 30.0, 30.0) == pytest.approx(
        500 * 30 / 19.2
    )  # 19.2 KB/s up to 50 m
    with pytest.raises(ValueError):
        reading_length_of(0.5, 60.0, 60.0)


# ----------------------------------------------------------------------------------- the DP


@pytest.mark.unit
@pytest.mark.parametrize("start", ["periodic", "south", "north"])
@pytest.mark.parametrize("seed", range(4))
def test_dp_equals_brute_force_over_directions_and_the_loop_reference(seed, start):
    inst = _inst(seed, n=6, start=start)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        order = [0, *rng.permutation(np.arange(1, inst.n)).tolist()]
        cost, dirs = S.dp_order(inst, order)
        ref, ref_dirs = fixed_order_dp(inst, order)
        assert cost == pytest.approx(_brute_dirs(inst, order))
        assert cost == pytest.approx(ref)
        if math.isfinite(cost):
            assert S.tour_cost(inst, order, dirs) == pytest.approx(cost)
            ev = evaluate_svpp(inst, S.solution_of(inst, order, dirs))
            assert ev.feasible, ev.violations
            assert ev.objective == pytest.approx(cost, rel=1e-9)


@pytest.mark.unit
def test_dp_batch_agrees_with_single_dp():
    inst = _inst(5, n=9, load="central")
    rng = np.random.default_rng(0)
    orders = np.array([[0, *rng.permutation(np.arange(1, 9))] for _ in range(30)])
    batch = S.dp_batch(inst, orders)
    for o, c in zip(orders, batch):
        assert c == pytest.approx(S.dp_order(inst, o)[0])


@pytest.mark.unit
def test_dp_on_a_long_order_uses_the_leg_path_and_gives_a_viable_tour():
    # 700 circles on a jittered ring (beyond the all-pairs cache), visited in angular order
    rng = np.random.default_rng(3)
    ang = np.linspace(0, 2 * math.pi, 700, endpoint=False)
    rad = 1114.0 + rng.uniform(-3, 3, size=700)
    pts = [
        {
            "id": k,
            "x": float(rad[k] * math.cos(a)),
            "y": float(rad[k] * math.sin(a)),
            "reading_length": float(rng.uniform(0, 5)),
        }
        for k, a in enumerate(ang)
    ]
    inst = instance_from_dict({"problem": "svpp", "turn_radius": 2.0, "sensors": pts})
    cost, dirs = S.dp_order(inst, list(range(inst.n)))
    assert math.isfinite(cost)
    ev = evaluate_svpp(inst, S.solution_of(inst, list(range(inst.n)), dirs))
    assert ev.feasible, ev.violations[:3]
    assert ev.objective == pytest.approx(cost, rel=1e-9)


# ----------------------------------------------------------------------------------- exact enumerations


@pytest.mark.unit
@pytest.mark.parametrize("start", ["periodic", "north"])
@pytest.mark.parametrize("seed", range(5))
def test_held_karp_equals_brute_force(seed, start):
    inst = _inst(seed + 10, n=6, start=start, load="r-low" if seed % 2 else "r-high")
    hk = S.held_karp(inst)
    bf = S.brute_force(inst)
    assert hk[0] == pytest.approx(bf[0], rel=1e-9)
    assert S.tour_cost(inst, hk[1], hk[2]) == pytest.approx(hk[0])
    ev = evaluate_svpp(inst, S.solution_of(inst, hk[1], hk[2]))
    assert ev.feasible and ev.objective == pytest.approx(hk[0])


@pytest.mark.solver
@pytest.mark.parametrize("seed", range(3))
def test_bound_optimum_and_heuristics_are_ordered(seed):
    inst = _inst(seed + 20, n=7, load="r-low")
    opt = S.held_karp(inst, routes=True)[0]
    lb, _ = S.lower_bound(inst)
    assert lb <= opt + 1e-6
    for m in ("thesis", "thesis-exact-order", "local-search"):
        r = api.solve(inst, m)
        assert r.status == Status.FEASIBLE and r.verified, r.message
        assert r.objective >= opt - 1e-6
        # the largest of the TSP, arc-share and transition bounds, all below the optimum
        m_ = r.metrics
        assert r.bound == pytest.approx(
            max(lb, m_["arc_share_bound"], m_["transition_bound"]), rel=1e-9
        )
        assert lb - 1e-6 <= r.bound <= opt + 1e-6
        assert r.mip_gap is not None
        plain = api.solve(inst, m, bound_arcs=False, bound_transitions=False)
        assert plain.bound == pytest.approx(lb)


@pytest.mark.solver
@pytest.mark.parametrize("formulation", ["transition", "compact"])
@pytest.mark.parametrize("seed,start", [(0, "periodic"), (1, "south"), (2, "periodic")])
def test_milp_agrees_with_held_karp(seed, start, formulation):
    inst = _inst(seed + 30, n=6, start=start)
    r = api.solve(inst, "exact", formulation=formulation, time_limit=60)
    assert r.status == Status.OPTIMAL and r.verified, r.message
    assert r.objective == pytest.approx(S.held_karp(inst, routes=True)[0], rel=1e-7)


@pytest.mark.solver
def test_milp_tour_values_satisfy_the_model():
    import pyomo.environ as pyo

    from mobopt.models.svpp import build_svpp_milp, tour_values

    for start in ("periodic", "south"):
        inst = _inst(41, n=6, start=start)
        cost, order, dirs, _ = S.held_karp(inst)
        for form in ("transition", "compact"):
            m = build_svpp_milp(inst, formulation=form)
            vals = tour_values(inst, order, dirs)
            for t in m.T:
                m.x[t].value = vals["x"].get(t, 0.0)
            for i in range(inst.n):
                m.y[i].value = vals["y"][i]
                m.z[i].value = vals["z"][i]
            if form == "transition":
                used = set(vals["w"])
                for key in m.W:
                    m.w[key].value = 1.0 if key in used else 0.0
            assert pyo.value(m.length) == pytest.approx(cost, rel=1e-9)
            for c in m.component_data_objects(pyo.Constraint, active=True):
                body = pyo.value(c.body)
                assert c.lower is None or body >= pyo.value(c.lower) - 1e-6, c.name
                assert c.upper is None or body <= pyo.value(c.upper) + 1e-6, c.name


# ----------------------------------------------------------------------------------- evaluator


def _solved(seed=50, **kw):
    inst = _inst(seed, n=6, **kw)
    cost, order, dirs, _ = S.held_karp(inst)
    return inst, S.solution_of(inst, order, dirs)


@pytest.mark.unit
def test_evaluator_rejects_a_heading_jump():
    inst, sol = _solved()
    bad = copy.deepcopy(sol)
    k = next(i for i, p in enumerate(bad["path"]) if p["type"] == "line")
    x, y = bad["path"][k]["to"]
    bad["path"][k]["to"] = [x + 0.5, y]
    bad.pop("length")
    ev = evaluate_svpp(inst, bad)
    assert not ev.feasible and any("junction" in v for v in ev.violations)


@pytest.mark.unit
def test_evaluator_rejects_a_piece_entering_a_circle():
    inst, sol = _solved()
    doc = instance_to_dict(inst)
    line = max(
        (p for p in sol["path"] if p["type"] == "line"), key=lambda p: math.dist(p["from"], p["to"])
    )
    mid = [(a + b) / 2 for a, b in zip(line["from"], line["to"])]
    far = 2 * inst.R + 1
    if all(math.dist(mid, c) > far for c in inst.centers.tolist()):
        doc["sensors"].append({"id": "intruder", "x": mid[0] + 0.3 * inst.R, "y": mid[1]})
        other = instance_from_dict(doc)
        ev = evaluate_svpp(other, {"path": sol["path"]})
        assert not ev.feasible
        assert any("enters the visiting circle of sensor 'intruder'" in v for v in ev.violations)


@pytest.mark.unit
def test_evaluator_rejects_a_short_reading_arc_and_an_open_path():
    inst, sol = _solved()
    doc = instance_to_dict(inst)
    j = 2
    doc["sensors"][j].pop("data", None)
    doc["sensors"][j]["reading_length"] = 500.0
    more = instance_from_dict(doc)
    ev = evaluate_svpp(more, {"path": sol["path"]})
    assert not ev.feasible and any("reading length" in v for v in ev.violations)
    ev = evaluate_svpp(inst, {"path": sol["path"][:-1]})
    assert not ev.feasible
    ev = evaluate_svpp(inst, {**sol, "length": sol["length"] + 1})
    assert not ev.feasible and any("stated length" in v for v in ev.violations)


@pytest.mark.unit
def test_evaluator_checks_the_fixed_start():
    inst, sol = _solved(start="south")
    assert evaluate_svpp(inst, sol).feasible
    rotated = {"path": sol["path"][1:] + sol["path"][:1]}
    ev = evaluate_svpp(inst, rotated)
    assert not ev.feasible and any("start" in v for v in ev.violations)


@pytest.mark.unit
def test_evaluator_rejects_an_obstacle_crossing():
    inst, sol = _solved()
    doc = instance_to_dict(inst)
    line = max(
        (p for p in sol["path"] if p["type"] == "line"), key=lambda p: math.dist(p["from"], p["to"])
    )
    mid = [(a + b) / 2 for a, b in zip(line["from"], line["to"])]
    if all(math.dist(mid, c) > 3.5 * inst.R for c in inst.centers.tolist()):
        doc["obstacles"] = [{"x": mid[0], "y": mid[1], "radius": 1.2 * inst.R}]
        ev = evaluate_svpp(instance_from_dict(doc), {"path": sol["path"]})
        assert not ev.feasible and any("obstacle 0" in v for v in ev.violations)


# ----------------------------------------------------------------------------------- instances


@pytest.mark.unit
@pytest.mark.parametrize("kw", [{}, {"start": "south", "obstacles": 2}, {"load": "southwest"}])
def test_yaml_round_trip(kw, tmp_path):
    doc = generate_svpp(7, n=15, **kw)
    inst = instance_from_dict(doc)
    again = instance_from_dict(instance_to_dict(inst))
    assert instance_to_dict(again) == instance_to_dict(inst)
    assert np.array_equal(again.ell, inst.ell) and again.R == inst.R
    hand = {
        "problem": "k-svpp",
        "turn_radius": 2.0,
        "k": 2,
        "safety_distance": 2.0,
        "sensors": [
            {"id": "base", "x": 0, "y": 0},
            {"id": "a", "x": 20, "y": 0, "reading_length": 3.5},
            {"id": 7, "x": 0, "y": 30},
        ],
        "obstacles": [{"points": [[10, 10], [10, 14], [14, 12]]}],  # clockwise: accepted
        "start": {"x": -2.0, "y": 0.0, "heading": 1.5 * math.pi},
    }
    inst = instance_from_dict(hand)
    assert inst.start_direction == 1 and inst.k == 2 and inst.ids == ("base", "a", 7)
    out = instance_to_dict(inst)
    assert instance_to_dict(instance_from_dict(out)) == out
    assert out["obstacles"][0]["points"] == [[10, 10], [10, 14], [14, 12]]


@pytest.mark.unit
def test_generator_follows_the_thesis_rules():
    doc = generate_svpp(3, n=40, speed=4, load="central", obstacles=3, safety_distance=2)
    assert doc == generate_svpp(3, n=40, speed=4, load="central", obstacles=3, safety_distance=2)
    inst = instance_from_dict(doc)
    c = inst.centers
    d = np.hypot(*(c[:, None] - c[None]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    assert d.min() >= 2 * inst.R
    assert (d.min(axis=1) <= 50).all()
    assert max(s.get("data", 0) for s in doc["sensors"]) == pytest.approx(1.0)
    assert inst.ell[0] == 0
    for o in inst.obstacles:
        assert (o.distance(c) >= inst.R).all()


BAD = [
    ({"turn_radius": 0.0}, "turn_radius", "must be > 0"),
    ({"turn_radius": -1.0}, "turn_radius", "must be > 0"),
    (
        {"sensors": [{"id": 0, "x": 0, "y": 0}, {"id": 1, "x": 3, "y": 0}]},
        "sensors[1]",
        "closer than 2R",
    ),
    ({"obstacles": [{"x": 40, "y": 0, "radius": 5}]}, "sensors[1]", "inside obstacle 0"),
    (
        {"obstacles": [{"points": [[100, 100], [110, 100], [102, 102], [100, 110]]}]},
        "obstacles[0].points",
        "not convex",
    ),
    ({"obstacles": [{"x": 100, "y": 100, "radius": 1.0}]}, "obstacles[0]", "turning radius"),
    (
        {"safety_distance": 1.0, "obstacles": [{"points": [[100, 100], [110, 100], [100, 110]]}]},
        "obstacles[0]",
        "Assumption 1",
    ),
    ({"start": "random"}, "start", "periodic"),
    ({"start": [1, 2, 3]}, "start", "periodic"),
    ({"start": {"x": 0, "y": 0, "heading": 0}}, "start", "base's visiting circle"),
    ({"start": {"x": 2, "y": 0, "heading": 0.0}}, "start.heading", "tangent"),
    (
        {"sensors": [{"id": 0, "x": 0, "y": 0}, {"id": 0, "x": 30, "y": 0}]},
        "sensors[1].id",
        "repeats",
    ),
    (
        {"sensors": [{"id": 0, "x": 0, "y": 0}, {"id": 1, "x": 30, "y": 0, "data": 0.1}]},
        "sensors[1].data",
        "speed",
    ),
]


def _exit_code(main, argv):
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def _base_doc():
    return {
        "problem": "svpp",
        "turn_radius": 2.0,
        "sensors": [
            {"id": 0, "x": 0, "y": 0},
            {"id": 1, "x": 40, "y": 0},
            {"id": 2, "x": 0, "y": 40},
        ],
    }


@pytest.mark.unit
@pytest.mark.parametrize("change,field,needle", BAD)
def test_bad_input_exits_2_naming_the_field(change, field, needle, tmp_path, capsys):
    from mobopt.cli import main

    doc = {**_base_doc(), **change}
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert _exit_code(main, ["solve", str(path), "--method", "thesis"]) == 2
    err = capsys.readouterr().err
    assert f"field '{field}'" in err and needle in err, err
    assert "Traceback" not in err


@pytest.mark.unit
@pytest.mark.parametrize("k,needle", [(0, "1 <= k <= 2"), (3, "1 <= k <= 2"), ("two", "integer")])
def test_bad_k_exits_2(k, needle, tmp_path, capsys):
    from mobopt.cli import main

    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({**_base_doc(), "problem": "k-svpp", "k": k}))
    assert _exit_code(main, ["solve", str(path), "--method", "k-splitour"]) == 2
    err = capsys.readouterr().err
    assert "field 'k'" in err and needle in err, err


# ----------------------------------------------------------------------------------- k-SVPP


@pytest.mark.unit
@pytest.mark.parametrize("seed", range(3))
def test_ksvpp_methods_are_viable_and_ordered(seed):
    inst = instance_from_dict(generate_ksvpp(seed, n=6, side=90, load="r-low", k=2 + seed % 2))
    lb = K.ksvpp_lower_bound(inst)
    ex = K.ksvpp_exact(inst)
    # optimal over one leg per direction pair; proven for the problem only when that is exact
    assert ex.status == Status.OPTIMAL or not K.one_leg_exact(inst)
    assert ex.bound <= ex.objective * (1 + 1e-9)
    split = K.ksvpp_splitour(inst)
    fixed = K.ksvpp_corrected(inst)
    for r in (ex, split, fixed, K.ksvpp_thesis(inst)):
        ev = evaluate_ksvpp(inst, r.solution)
        assert ev.feasible, ev.violations
        assert ev.objective == pytest.approx(r.objective)
        assert lb <= ev.objective + 1e-6
        assert ex.objective <= ev.objective + 1e-6
    assert fixed.objective <= split.objective + 1e-9  # the corrected rule is never worse


@pytest.mark.unit
def test_ksvpp_evaluator_rejects_a_sensor_in_two_tours():
    inst = instance_from_dict(generate_ksvpp(1, n=6, side=80, load="none", k=2))
    r = K.ksvpp_splitour(inst)
    bad = copy.deepcopy(r.solution)
    bad["tours"][1] = bad["tours"][0]
    ev = evaluate_ksvpp(inst, bad)
    assert not ev.feasible and any("tours 0 and 1" in v for v in ev.violations)


@pytest.mark.unit
def test_partitions_count_stirling_numbers():
    assert sum(1 for _ in K._partitions(list(range(6)), 2)) == 31
    assert sum(1 for _ in K._partitions(list(range(6)), 3)) == 90


@pytest.mark.unit
def test_blocked_legs_ride_round_the_blocking_circle():
    # 0 and 2 with 1 exactly between them: both inner tangents 0 -> 2 cross C_1 (the outer ones
    # only touch it), so those direction pairs are routed round C_1
    inst = instance_from_dict(
        {
            "problem": "svpp",
            "turn_radius": 2.0,
            "sensors": [
                {"id": 0, "x": 0, "y": 0},
                {"id": 1, "x": 20, "y": 0, "reading_length": 3.0},
                {"id": 2, "x": 40, "y": 0, "reading_length": 1.0},
                {"id": 3, "x": 20, "y": 30},
            ],
        }
    )
    assert (1, 0, 2) in inst.routes and (2, 0, 2) in inst.routes
    assert (0, 0, 2) not in inst.routes and (3, 0, 2) not in inst.routes
    assert inst.tangents.length[1, 0, 2] >= inst.shortest_tangent[0, 2]
    seen = 0
    for dirs in itertools.product((1, -1), repeat=4):
        order = [0, 2, 1, 3]
        cost = S.tour_cost(inst, order, dirs)
        if not math.isfinite(cost):
            continue
        ev = evaluate_svpp(inst, S.solution_of(inst, order, dirs))
        assert ev.feasible, (dirs, ev.violations)
        assert ev.objective == pytest.approx(cost, rel=1e-9)
        seen += 1
    assert seen == 16


@pytest.mark.solver  # no solver is called, but Pyomo model building and matplotlib take seconds
def test_cli_show_export_generate_and_plot(tmp_path, capsys):
    from mobopt.cli import main

    assert _exit_code(main, ["show", "svpp-tiny6", "--formulation"]) == 0
    out = capsys.readouterr().out
    assert "build_svpp_milp" in out and "fixed_order_dp" in out and "flow\\_in" in out
    assert _exit_code(main, ["export", "svpp-fixed7", "--lp", str(tmp_path / "m.lp")]) == 0
    assert "mtz_order" in (tmp_path / "m.lp").read_text()
    assert _exit_code(main, ["export", "k-svpp-tiny7", "--lp", str(tmp_path / "k.lp")]) == 2
    g = tmp_path / "g.yaml"
    assert (
        _exit_code(
            main, ["generate", "k-svpp", "--n", "8", "--k", "2", "--seed", "4", "-o", str(g)]
        )
        == 0
    )
    res = tmp_path / "r.json"
    assert _exit_code(main, ["solve", str(g), "--method", "k-svpp", "--json", str(res)]) == 0
    pytest.importorskip("matplotlib")
    assert (
        _exit_code(main, ["plot", str(g), "--result", str(res), "-o", str(tmp_path / "k.png")]) == 0
    )
    assert (tmp_path / "k.png").stat().st_size > 1000


@pytest.mark.unit
def test_a_reversed_tour_has_the_same_length():
    # the leg set is closed under reversal (routed legs included), which the MILP's y_0 = 1 and
    # Held-Karp's counter-clockwise base rely on in the periodic variant
    inst = _inst(8, n=12, side=120, load="r-high")
    assert inst.routes
    rng = np.random.default_rng(2)
    for _ in range(5):
        order = [0, *rng.permutation(np.arange(1, inst.n)).tolist()]
        cost, dirs = S.dp_order(inst, order)
        o2, d2 = S.reverse_tour(order, dirs)
        assert S.tour_cost(inst, o2, d2) == pytest.approx(cost, rel=1e-12)
        assert S.dp_order(inst, o2)[0] == pytest.approx(cost, rel=1e-12)


# ------------------------------------------------------------------- leg geometry against a reference


def _reference_legs(inst):
    """Every leg recomputed one at a time, with no vectorisation, batching or shared search: the
    closed-form tangent of :func:`circle_tangent`, clearance by a plain loop over the other circles
    and the obstacles, and a blocked leg's route by its own Dijkstra run (``shortest_path`` from
    the nodes of C_i in direction s_i to those of C_j in direction s_j) on a freshly built graph."""
    from mobopt.geometry import build_tangent_graph, point_segment_distance, shortest_path

    c, R, n = inst.centers, inst.R, inst.n
    obst = [(o.center, o.grown_radius) if o.kind == "disk" else o.region for o in inst.obstacles]
    g = build_tangent_graph([(tuple(x), R) for x in c], obst, forbidden="all")
    pairs = ((1, 1), (1, -1), (-1, 1), (-1, -1))
    L = np.full((4, n, n), np.inf)
    routed = set()
    for i in range(n):
        for j in range(n):
            if i == j:
                continue
            for p, (si, sj) in enumerate(pairs):
                t = circle_tangent(c[i], R, si, c[j], R, sj)
                clear = t is not None and all(
                    point_segment_distance(c[k], t.start, t.end) >= R - inst.tol
                    for k in range(n)
                    if k not in (i, j)
                )
                if clear:
                    a, b = np.array(t.start)[None], np.array(t.end)[None]
                    clear = not any(bool(o.segments_hit(a, b, inst.tol)[0]) for o in inst.obstacles)
                if clear:
                    L[p, i, j] = t.length
                    continue
                d, _ = shortest_path(g, ("circle", i, si), ("circle", j, sj))
                L[p, i, j] = d
                routed.add((p, i, j))
    return L, routed


@pytest.mark.solver  # no solver is called, but the leg-by-leg reference takes 1-2 s per instance
@pytest.mark.parametrize(
    "seed, n, v, obstacles", [(0, 14, 3.0, 0), (3, 16, 6.0, 0), (5, 12, 2.0, 3)]
)
def test_leg_lengths_match_a_leg_by_leg_reference(seed, n, v, obstacles):
    inst = instance_from_dict(generate_svpp(seed, n=n, speed=v, side=90.0, obstacles=obstacles))
    L_ref, routed_ref = _reference_legs(inst)
    t = inst.tangents
    assert routed_ref, "the instance should have blocked legs"
    assert set(inst.routes) == routed_ref
    off = ~np.eye(inst.n, dtype=bool)[None].repeat(4, 0)
    np.testing.assert_allclose(t.length[off], L_ref[off], rtol=1e-9, atol=1e-9)
    # a routed leg's pieces add up to its length and join its end points
    for key in list(inst.routes)[::7]:
        pieces = inst.route_pieces(key)
        p, i, j = key
        assert sum(pc.length for pc in pieces) == pytest.approx(t.length[p, i, j], rel=1e-9)
        assert np.allclose(pieces[0].start, t.start[p, i, j]) and np.allclose(
            pieces[-1].end, t.end[p, i, j]
        )


@pytest.mark.unit
def test_dense_and_kdtree_clearance_agree():
    from mobopt.instances.svpp import _blocked_dense, _blocked_kdtree

    inst = instance_from_dict(generate_svpp(2, n=60, speed=3.0))
    n = inst.n
    ii, jj = np.nonzero(~np.eye(n, dtype=bool))
    L, p1, p2 = pair_tangents(inst.centers[ii], inst.centers[jj], inst.R)
    P1, P2 = np.nan_to_num(p1.reshape(-1, 2)), np.nan_to_num(p2.reshape(-1, 2))
    args = (inst.centers, inst.R, inst.tol, P1, P2, np.tile(ii, 4), np.tile(jj, 4))
    dense, tree = _blocked_dense(*args), _blocked_kdtree(*args)
    assert dense.any() and not dense.all()
    np.testing.assert_array_equal(dense, tree)


@pytest.mark.solver
def test_subtour_lp_bound_is_below_the_exact_bound_and_the_tour():
    inst = _inst(4, n=7, side=100, load="r-low")
    lp, info_lp = S.lower_bound(inst, tsp="subtour-lp")
    ex, info_ex = S.lower_bound(inst)
    hk = api.solve(inst, "held-karp")
    assert info_ex["tsp_w_optimal"] and not info_lp["tsp_w_optimal"]
    assert lp <= ex * (1 + 1e-9) <= hk.objective * (1 + 1e-9)
    assert lp >= 0.9 * ex
    r = api.solve(inst, "thesis", bound_tsp="subtour-lp", bound_arcs=False, bound_transitions=False)
    assert r.verified and r.bound == pytest.approx(lp, rel=1e-9)


@pytest.mark.solver  # no solver is called; about 1 s of Held-Karp runs
def test_study_k_exact_table_matches_the_exact_k_svpp_method(monkeypatch):
    # the gap study's exact k-SVPP reference (one Held-Karp table for k = 2 and 3) against the
    # k-SVPP 'exact' method (its own enumeration with pruning), on a small generated instance
    from benchmarks import svpp_speed as B

    doc = generate_svpp(11, n=7, speed=3.0, side=90.0)
    monkeypatch.setattr(B, "study_doc", lambda n, v, i: doc)
    row = B._kexact_task(7, 3, 0)
    for k in (2, 3):
        inst = instance_from_dict(dict(doc, problem="k-svpp", k=k))
        r = api.solve(inst, "exact")
        # both are optima over one leg per direction pair (the problem's own only when exact)
        assert r.status == Status.OPTIMAL or not K.one_leg_exact(inst)
        assert row[f"k{k}_optimum"] == pytest.approx(r.metrics["restricted_optimum"], rel=1e-9)


# ------------------------------------------------------- routes round blocking elements (oracle)


def _oracle(inst, insert_circles=True):
    """Independent optimum over orders x insertions x directions, from closed-form tangents.

    Every cyclic order of the circles (base first), every direction per circle, and on every leg
    either the direct tangent or one inserted element (an obstacle disk, or another visiting
    circle ridden without reading) in either direction, with tangent-in, arc, tangent-out. Each
    tangent and each arc on an inserted element is checked against every circle and obstacle
    here (point-segment distances, sampled arcs); the reading-adjusted arc on each stop. The
    cyclic choice of legs for an order and direction vector is an exact DP over the legs.
    """
    R = inst.R
    n = inst.n
    els = [(tuple(c), R) for c in inst.centers] + [
        (tuple(o.center), o.grown_radius) for o in inst.obstacles
    ]
    C = np.array([e[0] for e in els])
    rad = np.array([e[1] for e in els])
    tol = 1e-7 * inst.scale

    def seg_ok(a, b, P1, P2):
        d = P2 - P1
        L2 = max(float(d @ d), 1e-300)
        tt = np.clip(((C - P1) @ d) / L2, 0.0, 1.0)
        dist = np.hypot(*(P1 + tt[:, None] * d - C).T)
        bad = dist < rad - tol
        bad[[a, b]] = False
        return not bad.any()

    def arc_ok(e, a0, sweep):
        th = a0 + np.linspace(0.0, sweep, 65)
        pts = C[e] + rad[e] * np.stack([np.cos(th), np.sin(th)], -1)
        dist = np.hypot(pts[:, None, 0] - C[None, :, 0], pts[:, None, 1] - C[None, :, 1])
        dist[:, e] = np.inf
        return bool((dist >= rad[None] - tol).all())

    def tangent(a, sa, b, sb):
        t = circle_tangent(C[a], rad[a], sa, C[b], rad[b], sb)
        if t is None:
            return None
        P1, P2 = np.array(t.start), np.array(t.end)
        if not seg_ok(a, b, P1, P2):
            return None
        return t.length, math.atan2(*(P1 - C[a])[::-1]), math.atan2(*(P2 - C[b])[::-1])

    def fwd(s, a, b):
        return (s * (b - a)) % (2 * math.pi)

    def legs(i, si, j, sj):
        out = []
        t = tangent(i, si, j, sj)
        if t is not None:
            out.append(t)
        mids = [e for e in range(len(els)) if e not in (i, j) and (insert_circles or e >= n)]
        for e in mids:
            for se in (1, -1):
                t1, t2 = tangent(i, si, e, se), tangent(e, se, j, sj)
                if t1 is None or t2 is None:
                    continue
                sw = fwd(se, t1[2], t2[1])
                if sw > 1e-12 and not arc_ok(e, t1[2], se * sw):
                    continue
                out.append((t1[0] + rad[e] * sw + t2[0], t1[1], t2[2]))
        return out

    cache = {}
    best = math.inf
    for perm in itertools.permutations(range(1, n)):
        order = (0, *perm)
        for dirs in itertools.product((1, -1), repeat=n):
            if inst.start is not None and dirs[0] != inst.start_direction:
                continue
            cand = []
            for t in range(n):
                key = (order[t], dirs[t], order[(t + 1) % n], dirs[(t + 1) % n])
                if key not in cache:
                    cache[key] = legs(*key)
                cand.append(cache[key])
            if any(not c for c in cand):
                continue

            def stop_arc(pos, arr, dep):
                j, s = order[pos], dirs[pos]
                if pos == 0 and inst.start is not None:
                    a0 = inst.start_angle
                    a = R * (fwd(s, a0, dep) + fwd(s, arr, a0))
                else:
                    a = R * fwd(s, arr, dep)
                    a = 0.0 if min(a, 2 * math.pi * R - a) < 1e-9 * R else a
                return reading_arc_length(a, float(inst.ell[j]), R)

            for c0 in cand[0]:
                prev = [(c0[0], c0)]
                for t in range(1, n):
                    nxt = []
                    for c in cand[t]:
                        v = min(p[0] + stop_arc(t, p[1][2], c[1]) for p in prev)
                        nxt.append((v + c[0], c))
                    prev = nxt
                v = min(p[0] + stop_arc(0, p[1][2], c0[1]) for p in prev)
                best = min(best, v)
    return best


def _check_against_oracle(seed, obstacles, one_insertion):
    doc = generate_svpp(seed, n=5, speed=3, obstacles=obstacles, side=50, load="none")
    inst = instance_from_dict(doc)
    oracle = _oracle(inst)
    hk = S.held_karp(inst, routes=True)
    bf = S.brute_force(inst, routes=True)
    # the exact methods can only be better (they also see routes of several insertions)
    assert hk[0] <= oracle + 1e-6
    assert bf[0] == pytest.approx(hk[0], rel=1e-9)
    if one_insertion:  # the best tour needs at most one insertion per leg: the oracle's class
        assert hk[0] == pytest.approx(oracle, rel=1e-7)
    else:  # seed 3: a leg round two elements gives 144.28 against the oracle's 146.12
        assert hk[0] < oracle - 1.0
    ev = evaluate_svpp(inst, S.solution_of(inst, hk[1], hk[2], hk[4]))
    assert ev.feasible, ev.violations
    assert ev.objective == pytest.approx(hk[0], rel=1e-9)
    r = api.solve(inst, "exact")
    assert r.status == Status.OPTIMAL, (r.message, r.bound, r.objective)
    assert r.objective == pytest.approx(hk[0], rel=1e-7)


@pytest.mark.unit
def test_exact_methods_match_an_independent_oracle_with_blocking_obstacles():
    _check_against_oracle(5, 2, True)


@pytest.mark.slow
@pytest.mark.parametrize(
    "seed,obstacles,one_insertion", [(1, 3, True), (3, 3, False), (16, 3, True)]
)
def test_exact_methods_match_the_oracle_on_more_blocked_instances(seed, obstacles, one_insertion):
    _check_against_oracle(seed, obstacles, one_insertion)


@pytest.mark.unit
def test_one_leg_per_direction_pair_misses_the_optimum_and_is_not_called_optimal():
    inst = instance_from_dict(generate_svpp(1, n=5, speed=3, obstacles=3, side=50, load="none"))
    oracle = _oracle(inst)
    restricted = S.held_karp(inst)[0]  # the direct tangent or shortest route per pair only
    assert restricted > oracle * 1.02  # 152.2 against 143.4
    lb, _ = S.lower_bound(inst)
    assert lb <= oracle + 1e-9


@pytest.mark.unit
@pytest.mark.parametrize("seed,start", [(2, "periodic"), (4, "south")])
def test_arc_share_bounds_lie_below_the_optimum_with_routes(seed, start):
    from mobopt.solvers.svpp_bound import arc_share_bound, direction_bound

    doc = generate_svpp(seed, n=6, speed=3, obstacles=2, side=60, load="r-low", start=start)
    inst = instance_from_dict(doc)
    opt = S.held_karp(inst, routes=True)[0]
    tsp = S.lower_bound(inst)[0]
    lp, _ = direction_bound(inst)
    mip, _ = direction_bound(inst, integer=True)
    near, _ = direction_bound(inst, near=3)
    atsp, _ = arc_share_bound(inst, tsp="exact")
    from mobopt.solvers.svpp_bound import transition_bound

    tr, _ = transition_bound(inst)
    tr_near, _ = transition_bound(inst, near=3)
    for b in (tsp, lp, mip, near, atsp, tr, tr_near):
        assert b <= opt * (1 + 1e-9)
    assert tr >= lp * (1 - 1e-9)  # the best split of the arcs is at least this split
    assert lp <= mip * (1 + 1e-9)
    assert lp > tsp  # the arcs' shares add to the TSP bound on these instances
    # every route is at least the shortest one the TSP bound uses
    L = inst.leg_options.length
    K = inst.leg_options.K
    lm = inst.leg_min
    fin = np.isfinite(L)
    assert (L.reshape(K, 4, inst.n, inst.n) >= lm[None] - 1e-9)[
        fin.reshape(K, 4, inst.n, inst.n)
    ].all()


@pytest.mark.unit
def test_every_leg_slot_rebuilds_into_a_path_of_its_length():
    inst = instance_from_dict(generate_svpp(1, n=5, speed=3, obstacles=3, side=50, load="none"))
    lo = inst.leg_options
    for q, i, j in zip(*np.nonzero(np.isfinite(lo.length))):
        pieces = inst.option_pieces(int(q), int(i), int(j))
        assert sum(p.length for p in pieces) == pytest.approx(lo.length[q, i, j], rel=1e-9)
        first, last = pieces[0], pieces[-1]
        c_i, c_j = inst.centers[i], inst.centers[j]
        R = inst.R
        a, b = np.array(first.start), np.array(last.end)
        assert np.hypot(*(a - c_i)) == pytest.approx(R, rel=1e-9)
        assert np.hypot(*(b - c_j)) == pytest.approx(R, rel=1e-9)
