"""Drone methods against brute force, against each other, and through the CLI."""

import itertools
import json
import math

import numpy as np
import pytest

from mobopt import api
from mobopt.cli import main
from mobopt.core.results import Status, Stop
from mobopt.instances.drone_generators import drone_document, trap_graph
from mobopt.instances.drones import evaluate_drones
from mobopt.problems import generate as _generate
from mobopt.problems import instance_from_dict

E = 1 - 1 / math.e


def brute_force(inst, slot=None):
    """Best objective over every placement, judged by the evaluator alone."""
    ids = inst.graph.node_ids
    best = None
    if inst.problem == "mindd":
        for size in range(0, inst.graph.n + 1):
            for combo in itertools.combinations(ids, size):
                if evaluate_drones(inst, {"sites": list(combo)}).feasible:
                    return float(size)
        return None
    sizes = [1] if inst.problem == "sdd" else range(0, inst.k + 1)
    for size in sizes:
        for combo in itertools.combinations(ids, size):
            ev = evaluate_drones(inst, {"sites": list(combo)})
            if ev.feasible and (best is None or ev.objective > best):
                best = ev.objective
    return best


def small(problem, seed, **kw):
    base = dict(
        family="rgg",
        n=11,
        side=260.0,
        link_radius=90.0,
        coverage_radius=70.0,
        beta=60.0,
        hotspots=3,
        spread=60.0,
        counts=True,
        total_ue=60.0,
    )
    if problem in ("kdd", "ekdd"):
        base["k"] = 3
    if problem == "ekdd":
        base.update(recharge=2, speed=4.0)
    if problem == "mindd":
        base["gamma"] = 0.8
    base.update(kw)
    doc = _generate(problem, seed=seed, **base)
    if problem == "ekdd":
        doc["slot_seconds"] = 1000.0  # g_R = 4 * 0.05 * 1000 / 2 - 40 = 60 m: a real restriction
    return instance_from_dict(doc)


CASES = [(p, s) for p in ("sdd", "kdd", "ekdd", "mindd") for s in (1, 2, 3)]


@pytest.mark.solver
@pytest.mark.parametrize("problem,seed", CASES, ids=[f"{p}-s{s}" for p, s in CASES])
def test_exact_equals_brute_force_and_bounds_heuristics(problem, seed):
    inst = small(problem, seed)
    best = brute_force(inst)
    res = api.solve(inst, "exact")
    if best is None:
        assert res.status == Status.INFEASIBLE
        return
    assert res.status == Status.OPTIMAL and res.verified
    assert res.objective == pytest.approx(best, rel=1e-9, abs=1e-9)
    for r in api.compare(inst):
        if r.method == "exact" or not r.verified:
            continue
        assert r.status in (Status.FEASIBLE, Status.NO_SOLUTION)
        if inst.problem == "mindd":
            assert r.objective >= best - 1e-9
        else:
            assert r.objective <= best + 1e-9
            if r.bound is not None:  # certified bound of a heuristic
                assert r.bound >= best - 1e-9


@pytest.mark.solver
@pytest.mark.parametrize("seed", [1, 2])
def test_thesis_literal_objective_exact_matches_brute_force(seed):
    inst = small("kdd", seed, beta=30.0)
    inst = inst.with_changes(objective="thesis-literal")
    res = api.solve(inst, "exact")
    assert res.status == Status.OPTIMAL and res.verified
    assert res.objective == pytest.approx(brute_force(inst))


@pytest.mark.solver
def test_greedy_trap_below_one_minus_one_over_e():
    inst = api.load("kdd-greedy-trap")
    exact = api.solve(inst, "exact")
    greedy = api.solve(inst, "greedy")
    assert exact.objective == pytest.approx(19.8) and exact.status == Status.OPTIMAL
    assert greedy.objective == pytest.approx(10.0) and greedy.verified
    assert greedy.objective / exact.objective < E


@pytest.mark.unit
def test_greedy_thesis_spends_its_counter_on_rejected_points():
    ids, xy, edges, lengths, ue = trap_graph(1)
    ids = list(ids) + ["D"]
    xy = np.vstack([xy, [[400.0, 0.0]]])
    edges = np.vstack([edges, [[2, 3]]])
    lengths = np.append(lengths, 300.0)
    ue = np.append(ue, 1.0)
    doc = drone_document("kdd", ids, xy, edges, lengths, ue, coverage_radius=10.0, beta=60.0, k=2)
    inst = instance_from_dict(doc)
    thesis = api.solve(inst, "greedy-thesis")
    fixed = api.solve(inst, "greedy")
    assert thesis.solution["sites"] == ["A"] and thesis.objective == pytest.approx(10.0)
    assert "placed 1 of k = 2" in thesis.message
    assert sorted(fixed.solution["sites"]) == ["A", "D"] and fixed.objective == pytest.approx(11.0)


@pytest.mark.unit
@pytest.mark.parametrize("seed", range(6))
def test_lazy_greedy_identical_to_greedy(seed):
    inst = instance_from_dict(
        _generate(
            "kdd",
            seed=seed,
            family="grid",
            rows=12,
            cols=12,
            k=7,
            beta=[0.0, 40.0, 60.0][seed % 3],
            coverage_radius=45.0,
            counts=bool(seed % 2),
        )
    )
    a = api.solve(inst, "greedy")
    b = api.solve(inst, "greedy-lazy")
    assert a.solution == b.solution and a.objective == b.objective


@pytest.mark.unit
def test_random_is_deterministic_for_a_seed():
    inst = instance_from_dict(
        _generate(
            "kdd", seed=4, family="grid", rows=10, cols=10, k=5, beta=40.0, coverage_radius=45.0
        )
    )
    a = api.solve(inst, "random", seed=11)
    b = api.solve(inst, "random", seed=11)
    c = api.solve(inst, "random", seed=12)
    assert a.solution == b.solution and a.verified
    assert a.solution != c.solution


@pytest.mark.solver
def test_tiny_time_limit_returns_incumbent_and_bound():
    inst = instance_from_dict(
        _generate(
            "kdd",
            seed=5,
            family="rgg",
            n=900,
            side=1500.0,
            link_radius=70.0,
            k=25,
            beta=0.0,
            coverage_radius=150.0,
            hotspots=30,
            spread=150.0,
        )
    )
    res = api.solve(inst, "exact", time_limit=0.05)
    assert res.stop == Stop.TIME_LIMIT or res.status == Status.OPTIMAL
    assert res.bound is not None and res.objective is not None and res.verified
    assert res.bound >= res.objective - 1e-9
    if res.stop == Stop.TIME_LIMIT:
        assert res.status == Status.FEASIBLE and res.mip_gap is not None


@pytest.mark.solver
def test_every_slot_solved_and_summed():
    inst = instance_from_dict(
        _generate(
            "kdd",
            seed=6,
            family="grid",
            rows=6,
            cols=6,
            k=2,
            beta=40.0,
            coverage_radius=25.0,
            slots=3,
        )
    )
    res = api.solve(inst, "exact")
    assert res.status == Status.OPTIMAL and res.verified
    per = [api.solve(inst.with_changes(slot=t), "exact").objective for t in range(3)]
    assert res.objective == pytest.approx(sum(per))
    assert [e["slot"] for e in res.solution["slots"]] == [0, 1, 2]


@pytest.mark.solver
def test_mindd_unreachable_gamma_is_infeasible_and_greedy_stops():
    # two UE points 30 m apart, each needs its own drone, but beta = 50 forbids two drones
    doc = drone_document(
        "mindd",
        ["a", "b"],
        np.array([[0.0, 0.0], [30.0, 0.0]]),
        np.array([[0, 1]]),
        np.array([30.0]),
        np.array([1.0, 1.0]),
        coverage_radius=10.0,
        beta=50.0,
        gamma=1.0,
    )
    inst = instance_from_dict(doc)
    ex = api.solve(inst, "exact")
    assert ex.status == Status.INFEASIBLE
    for m in ("greedy", "greedy-thesis", "greedy-lazy"):
        r = api.solve(inst, m)
        assert r.status == Status.NO_SOLUTION and "short of gamma" in r.message


@pytest.mark.solver
def test_cli_compare_json_export_and_formulation(tmp_path, capsys):
    out = tmp_path / "cmp.json"
    assert main(["compare", "kdd-greedy-trap", "--json", str(out)]) == 0
    table = capsys.readouterr().out
    assert "0.5051" in table  # greedy / optimum shown
    rows = json.loads(out.read_text())
    assert {r["method"] for r in rows} >= {
        "exact",
        "greedy",
        "greedy-thesis",
        "greedy-lazy",
        "maxkcover",
    }
    exact = next(r for r in rows if r["method"] == "exact")
    # HiGHS, or mobopt itself when the Lagrangian bound already meets the incumbent
    assert (
        exact["status"] == "optimal"
        and exact["gap"] == 0
        and exact["solver"]["name"] in ("highs", "mobopt")
    )
    lp = tmp_path / "m.lp"
    assert main(["export", "kdd-campolide", "--lp", str(lp)]) == 0
    text = lp.read_text()
    assert "cover" in text and "budget" in text and "conflict" in text
    assert main(["show", "ekdd-campolide", "--formulation"]) == 0
    shown = capsys.readouterr().out
    assert "g_R" in shown and "(eligible)" in shown and "lambda_S" in shown
    png = tmp_path / "p.png"
    assert main(["compare", "kdd-campolide", "--methods", "exact,greedy", "--plot", str(png)]) == 0
    assert png.stat().st_size > 10_000


@pytest.mark.solver
def test_trap_search_finds_an_instance_below_the_claimed_ratio():
    doc = _generate("kdd", seed=1, family="trap-search", k=2, tries=500)
    inst = instance_from_dict(doc)
    exact = api.solve(inst, "exact")
    greedy = api.solve(inst, "greedy")
    assert exact.status == Status.OPTIMAL and exact.objective == pytest.approx(
        doc["best_known"]["objective"]
    )
    assert greedy.verified and greedy.objective < E * exact.objective


def _midsize(seed=3, side=32, k=5):
    return instance_from_dict(
        _generate(
            "kdd", seed=seed, family="grid", rows=side, cols=side, k=k, hotspots=4, total_ue=300.0
        )
    )


@pytest.mark.solver
def test_a_tiny_time_limit_stops_the_coverage_build_and_keeps_a_verified_placement():
    inst = _midsize()
    res = api.solve(inst, "exact", time_limit=1e-6)
    # the deadline was met inside the bounded Dijkstra: only the first block of sites is built
    assert res.stop == Stop.TIME_LIMIT and res.status == Status.FEASIBLE
    assert "while building the coverage" in res.message
    assert 0 < res.metrics["built_sites"] < inst.graph.n
    assert res.verified and res.bound >= res.objective - 1e-9
    assert res.bound == pytest.approx(float(inst.weights().sum()))
    # the build resumes where it stopped: the same optimum as on a fresh instance
    done = api.solve(inst, "exact")
    fresh = api.solve(_midsize(), "exact")
    assert done.status == fresh.status == Status.OPTIMAL and done.verified
    assert done.objective == pytest.approx(fresh.objective, rel=1e-9)
    assert done.objective >= res.objective - 1e-9


@pytest.mark.solver
@pytest.mark.parametrize("method", ["exact", "lagrangian"])
def test_a_tiny_time_limit_after_the_build_stops_the_bound_work(method):
    inst = _midsize(seed=4)
    assert inst.build_derived()
    res = api.solve(inst, method, time_limit=1e-6)
    assert res.stop == Stop.TIME_LIMIT and res.status == Status.FEASIBLE
    assert res.verified and res.bound is not None and res.bound >= res.objective - 1e-9
    if method == "exact":  # no subgradient step and no certification ran
        assert res.metrics["lagrangian_iterations"] == 0
    else:
        assert res.metrics["lagrangian_iterations"] == 0 and res.metrics["local_search_swaps"] == 0


@pytest.mark.solver
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_lagrangian_method_between_greedy_and_the_optimum(seed):
    inst = small("kdd", seed)
    opt = brute_force(inst)
    res = api.solve(inst, "lagrangian")
    greedy = api.solve(inst, "greedy-lazy")
    assert res.verified and res.status == Status.FEASIBLE
    assert greedy.objective - 1e-9 <= res.objective <= opt + 1e-9 <= res.bound + 2e-9


@pytest.mark.solver
def test_lagrangian_method_certifies_a_street_grid_against_the_exact_optimum():
    inst = _midsize(seed=5, side=24, k=4)
    exact = api.solve(inst, "exact")
    res = api.solve(inst, "lagrangian")
    assert exact.status == Status.OPTIMAL and res.verified
    assert res.objective <= exact.objective + 1e-9 <= res.bound + 2e-9


@pytest.mark.solver
def test_exact_with_the_decomposed_fixing_matches_the_full_model(monkeypatch):
    # the path that large instances take (decomposed bound and its site bounds before the MIP),
    # forced on a small grid: the same proven optimum as the full model
    from mobopt.solvers.coverage import reduction

    monkeypatch.setattr(reduction, "DECOMPOSE_MIN_SITES", 1)
    monkeypatch.setattr(reduction, "DECOMPOSE_KEEP_SHARE", 1.0)
    for seed in (6,):
        inst = _midsize(seed=seed, side=20, k=4)
        red = api.solve(inst, "exact")
        full = api.solve(inst, "exact", reduction="none")
        assert red.status == full.status == Status.OPTIMAL and red.verified
        assert red.objective == pytest.approx(full.objective, rel=1e-9)
        assert "decomposed_bound" in red.metrics and red.bound >= full.objective - 1e-9
