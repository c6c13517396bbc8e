"""k-SVPP exact at any size: subset table, min-max partition DP, bounds, the method end to end."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from mobopt import api
from mobopt.core.results import Status
from mobopt.instances.svpp import evaluate_ksvpp, generate_ksvpp
from mobopt.problems import instance_from_dict
from mobopt.solvers import ksvpp as K
from mobopt.solvers.svpp import brute_force, held_karp

# (seed, n, k, start, obstacles): periodic and both fixed starts, with and without obstacles
CASES = [
    (0, 7, 2, "periodic", 0),
    (1, 7, 3, "south", 0),
    (2, 7, 2, "periodic", 2),
    (3, 7, 3, "north", 1),
]


def _inst(seed, n, k, start="periodic", obstacles=0, side=90.0):
    doc = generate_ksvpp(seed, n=n, side=side, load="r-low", k=k, start=start, obstacles=obstacles)
    return instance_from_dict(doc)


def _labelled_partitions(s, k):
    """Every partition of 1..s into exactly k non-empty blocks, by labelling (independent of
    the restricted-growth enumeration of the solver module)."""
    seen = set()
    for lab in itertools.product(range(k), repeat=s):
        blocks = [tuple(v + 1 for v in range(s) if lab[v] == b) for b in range(k)]
        if any(not b for b in blocks):
            continue
        key = frozenset(blocks)
        if key not in seen:
            seen.add(key)
            yield blocks


@pytest.mark.unit
@pytest.mark.parametrize("case", CASES[:2])
def test_subset_table_is_held_karp_of_every_cluster(case):
    inst = _inst(*case)
    s = inst.n - 1
    table = K.subset_table(inst)
    assert table.shape == (1 << s,)
    for mask in range(1, 1 << s):
        nodes = [0] + [v + 1 for v in range(s) if mask >> v & 1]
        ref = held_karp(inst, nodes)[0]
        if math.isfinite(ref):
            assert table[mask] == pytest.approx(ref, rel=1e-9, abs=1e-9)
        else:
            assert not math.isfinite(table[mask])


@pytest.mark.unit
@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_minmax_partition_against_enumeration(k):
    rng = np.random.default_rng(k)
    s = 7
    cost = rng.uniform(1.0, 10.0, 1 << s)
    cost[rng.random(1 << s) < 0.1] = np.inf  # some clusters have no tour
    value, blocks = K.minmax_partition(cost, s, k)
    ref = min(
        max(cost[sum(1 << (v - 1) for v in b)] for b in part) for part in _labelled_partitions(s, k)
    )
    assert value == pytest.approx(ref)
    assert sorted(blocks) == sorted(set(blocks)) and len(blocks) == k
    assert sum(blocks) == (1 << s) - 1 and all(b for b in blocks)
    assert max(cost[b] for b in blocks) == pytest.approx(ref)


@pytest.mark.unit
@pytest.mark.parametrize("case", CASES)
def test_exact_is_optimal_against_the_partition_enumeration(case):
    inst = _inst(*case)
    new = K.ksvpp_exact(inst)
    old = K.ksvpp_partitions(inst)
    # both find the optimum over one leg per direction pair; it is the problem's optimum (and
    # reported so) only when no leg has another route that can be part of an optimum
    assert new.metrics["restricted_optimum"] == pytest.approx(
        old.metrics["restricted_optimum"], rel=1e-9
    )
    assert new.objective == pytest.approx(old.objective, rel=1e-9)
    exact = K.one_leg_exact(inst)
    assert (old.status == Status.OPTIMAL) == exact
    # exact also re-solves the subsets over every route on few sensors: proven when they agree
    proven = exact or new.metrics.get("routed_optimum") == pytest.approx(new.objective, rel=1e-9)
    assert (new.status == Status.OPTIMAL) == proven
    assert new.bound <= new.objective * (1 + 1e-9)
    if proven:
        assert new.bound == pytest.approx(new.objective, rel=1e-9)
    ev = evaluate_ksvpp(inst, new.solution)
    assert ev.feasible, ev.violations
    assert ev.objective == pytest.approx(new.objective, rel=1e-9)
    # every bound the method reports lies below the optimum
    for key in ("round_trip_bound", "sum_bound_over_k"):
        assert new.metrics[key] <= new.objective * (1 + 1e-9)


@pytest.mark.unit
@pytest.mark.parametrize("case", [(4, 6, 2, "periodic", 0), (5, 6, 3, "south", 1)])
def test_exact_against_brute_force(case):
    # partitions by labelling x every order x every direction vector per cluster (no DP)
    inst = _inst(*case)
    k, s = inst.k, inst.n - 1
    cache = {}

    def cluster(b):
        if b not in cache:
            cache[b] = brute_force(inst, [0, *b])[0]
        return cache[b]

    def cluster_routes(b):
        # every route of every leg that can be part of an optimum: the problem's own optimum
        return brute_force(inst, [0, *b], routes=True)[0]

    parts = list(_labelled_partitions(s, k))
    ref = min(max(cluster(b) for b in part) for part in parts)
    true_opt = min(max(cluster_routes(b) for b in part) for part in parts)
    r = api.solve(inst, "exact")
    assert r.verified
    assert r.metrics["restricted_optimum"] == pytest.approx(ref, rel=1e-9)
    assert true_opt <= r.objective * (1 + 1e-9)
    assert r.bound <= true_opt * (1 + 1e-9)  # the certified bound holds for the problem itself
    # proven exactly when the tour reaches the optimum over every route
    assert (r.status == Status.OPTIMAL) == (r.objective == pytest.approx(true_opt, rel=1e-9))


@pytest.mark.unit
def test_partition_and_sum_bounds_are_below_the_optimum():
    for seed in range(3):
        inst = _inst(10 + seed, 8, 2 + seed % 2, obstacles=seed % 2)
        opt = K.ksvpp_exact(inst).objective
        pb, Q = K.partition_bound(inst, size=5)
        assert len(set(Q)) == len(Q) == 5 and 0 not in Q
        assert 0.0 < pb <= opt * (1 + 1e-9)
        assert K.sum_lower_bound(inst) / inst.k <= opt * (1 + 1e-9)
        # the heuristics' bound (round trip, greedy partition bound) and their own results
        hb = K.heuristic_bound(inst)
        assert K.ksvpp_lower_bound(inst) <= hb <= opt * (1 + 1e-9)
        r = api.solve(inst, "k-splitour")
        assert r.verified and r.bound == pytest.approx(hb) and r.objective >= opt * (1 - 1e-9)
        # the partition bound over every sensor is at least the farthest round trip's legs
        full, _ = K.partition_bound(inst, size=inst.n - 1)
        assert pb <= full * (1 + 1e-9) <= opt * (1 + 1e-9)


@pytest.mark.unit
def test_descent_never_worsens_and_keeps_every_sensor_once():
    inst = _inst(7, 9, 3, side=110.0)
    r = K.ksvpp_corrected(inst)
    tours = [
        (t["length"], [inst.index_of(v) for v in t["order"]], t["directions"])
        for t in r.solution["tours"]
    ]
    better = K.improve_tours(inst, tours)
    assert max(t[0] for t in better) <= max(t[0] for t in tours) + 1e-9
    seen = sorted(v for _, o, _ in better for v in o[1:])
    assert seen == list(range(1, inst.n)) and all(o[0] == 0 for _, o, _ in better)


@pytest.mark.unit
def test_table_off_gives_incumbent_and_bound_not_optimal():
    # above max_table_n: no proof is attempted; the bound stays below the proven optimum
    inst = _inst(3, 7, 3, "north", 1)
    opt = K.ksvpp_exact(inst).objective
    r = api.solve(inst, "exact", time_limit=2, max_table_n=4)
    assert r.verified and r.status in (Status.FEASIBLE, Status.OPTIMAL)
    assert r.bound <= opt * (1 + 1e-9) <= r.objective * (1 + 1e-9)
    if r.status == Status.OPTIMAL:
        assert r.bound == pytest.approx(r.objective)


@pytest.mark.unit
def test_thesis50_exact_and_compare_run_under_a_time_limit(capsys):
    # neither refuses the 50-sensor instance for its size (the partition enumeration, which
    # would, is not part of compare by default)
    from mobopt.cli import main

    code = main(["compare", "k-svpp-thesis50", "--time-limit", "2"])
    assert code == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line.split() for line in out.splitlines() if line[:1].isalpha()}
    assert rows["exact"][2] == "feasible" and "partitions" not in rows
    assert all(rows[m][-2] == "yes" for m in ("exact", "k-svpp", "k-svpp-thesis", "k-splitour"))
    # the certified bound of exact lies below its own incumbent and every heuristic's length
    obj, bound = float(rows["exact"][4]), float(rows["exact"][5])
    assert 0 < bound <= obj and all(float(rows[m][4]) >= bound for m in ("k-svpp", "k-splitour"))


@pytest.mark.unit
def test_bad_table_option_exits_2(capsys):
    from mobopt.cli import main

    code = main(["solve", "k-svpp-tiny7", "--option", "max_table_n=99"])
    assert code == 2
    err = capsys.readouterr().err
    assert "max_table_n" in err and "Traceback" not in err
