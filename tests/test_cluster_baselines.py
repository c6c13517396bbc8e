"""MASP and MobiCluster (ch. 5 and ch. 6 baselines): the assignment integer program against brute
force, the greedy against it, a flat network worked out by hand, the flow ledger against the
simulator (and against tampered records), the ch. 6 hop-count books, and the method registry."""

import itertools
import json

import numpy as np
import pytest

from mobopt import api
from mobopt.cli import main as cli_main
from mobopt.instances.cluster_baselines import evaluate_flow_run, flow_round_energy
from mobopt.instances.cluster_protocol import (
    ClusterProtocolInstance,
    Protocol,
    _distance_matrix,
    evaluate_cluster_protocol,
)
from mobopt.physics import energy
from mobopt.solvers.cluster_baselines import (
    MaspSettings,
    MobiClusterSettings,
    masp_exact,
    masp_greedy,
    masp_value,
    simulate_flow,
)


def _brute(cands, n, cap_per_subsink=None):
    best = None
    choices = [[-1] + list(map(int, c)) for c in cands]
    for combo in itertools.product(*choices):
        a = np.array(combo)
        if cap_per_subsink is not None:
            load = np.bincount(a[a >= 0], minlength=n)
            if any(load[j] > c for j, c in cap_per_subsink.items()):
                continue
        v = masp_value(a, n)[0]
        best = v if best is None else max(best, v)
    return best


@pytest.mark.unit
@pytest.mark.parametrize("seed", range(4))
def test_masp_integer_program_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = 8
    subsinks = np.array([0, 1, 2])
    cands = [np.array([j]) for j in subsinks]
    for _ in range(n - 3):
        k = int(rng.integers(1, 4))
        cands.append(np.sort(rng.choice(subsinks, size=k, replace=False)))
    # without a contact-time limit: everything is collected, the largest load is minimised
    a, run, _ = masp_exact(cands, subsinks, n, None)
    assert masp_value(a, n)[0] == _brute(cands, n) == run.objective
    assert masp_value(a, n)[1] == n
    # one slice per subsink (disjoint contact windows): a per-subsink packet limit
    caps = {0: 2.0, 1: 1.0, 2: 3.0}
    capacity = [(np.array([j]), c) for j, c in caps.items()]
    a, run, _ = masp_exact(cands, subsinks, n, capacity)
    assert masp_value(a, n)[0] == _brute(cands, n, caps) == round(run.bound)
    g = masp_greedy(cands, subsinks, capacity)
    load = np.bincount(g[g >= 0], minlength=n)
    assert all(load[j] <= c for j, c in caps.items())  # the greedy stays feasible
    assert masp_value(g, n)[0] <= masp_value(a, n)[0]
    assert all(g[i] in cands[i] for i in range(n) if g[i] >= 0)


@pytest.mark.unit
@pytest.mark.parametrize("caps", [(2.0, 2.0), (1.0, 3.0), (3.0, 0.5)])
def test_masp_overlapping_contact_windows_match_brute_force(caps):
    """Slice A hears subsinks 0 and 1, slice B hears 1 and 2: loads l are feasible exactly when
    l0 <= A, l2 <= B and l0 + l1 + l2 <= A + B (the sink splits slice time freely)."""
    a_cap, b_cap = caps
    n = 7
    subsinks = np.array([0, 1, 2])
    cands = [
        np.array([0]),
        np.array([1]),
        np.array([2]),
        np.array([0, 1]),
        np.array([1, 2]),
        np.array([0, 2]),
        np.array([0, 1, 2]),
    ]
    capacity = [(np.array([0, 1]), a_cap), (np.array([1, 2]), b_cap)]
    best = None
    for combo in itertools.product(*[[-1] + list(map(int, c)) for c in cands]):
        a = np.array(combo)
        load = np.bincount(a[a >= 0], minlength=3)
        if load[0] > a_cap or load[2] > b_cap or load.sum() > a_cap + b_cap:
            continue
        v = masp_value(a, n)[0]
        best = v if best is None else max(best, v)
    assign, run, _ = masp_exact(cands, subsinks, n, capacity)
    assert masp_value(assign, n)[0] == best == round(run.objective)
    g = masp_greedy(cands, subsinks, capacity)
    load = np.bincount(g[g >= 0], minlength=3)
    assert load[0] <= a_cap and load[2] <= b_cap and load.sum() <= a_cap + b_cap
    assert masp_value(g, n)[0] <= best


def flat_three(**over):
    """A at (10, 10) is a subsink (10 m from the route); B at (10, 35) is 25 m from A and 35 m from
    the route; C at (10, 58) is 23 m from B. MASP: C -> B -> A -> bus, B -> A -> bus."""
    return ClusterProtocolInstance(
        xy=np.array([[10.0, 10.0], [10.0, 35.0], [10.0, 58.0]]),
        ids=("A", "B", "C"),
        width=100.0,
        height=100.0,
        route=np.array([[0.0, 0.0], [100.0, 0.0]]),
        ms_range=30.0,
        protocol=Protocol(**over),
        name="flat",
    )


@pytest.mark.unit
def test_masp_round_energy_by_hand():
    inst = flat_three()
    run = simulate_flow(inst, "masp", seed=0, until="fnd")
    cyc = run.cycles[0]
    assert sorted(cyc["paths"]) == [[0], [1, 0], [2, 1, 0]]
    tx, rx = energy.transmit, energy.receive
    sense = 4000 * 1e-9
    hand = np.array(
        [
            sense + 2 * rx(4000) + tx(12000, 10.0),  # A: receives B's and C's, uploads 3 packets
            sense + tx(4000, 25.0) + rx(4000) + tx(4000, 25.0),  # B: own, relays C's
            sense + tx(4000, 23.0),
        ]
    )
    e = flow_round_energy(inst, cyc["head"], cyc["paths"], None, _distance_matrix(inst))
    assert np.allclose(e, hand, rtol=1e-12)
    # A dies first: it carries everything. FND = the rounds A affords after the initial stage
    # and the route flood (one broadcast per node over 30 m, heard by the nodes in range).
    left = 1.0 - inst.initial_energy_spent[0]
    flood = tx(400, 30.0) + rx(400) * 1  # A hears B only
    assert run.fnd == int(np.floor((left - flood) / hand[0]))
    assert run.death_round[0] == run.fnd + 1


@pytest.mark.unit
@pytest.mark.parametrize("variant", ["masp", "mobicluster"])
def test_flow_ledger_replays_the_simulator(variant):
    inst = api.load("cluster-protocol-small")
    s = MaspSettings(rebuild="greedy") if variant == "masp" else MobiClusterSettings()
    run = simulate_flow(inst, variant, s, seed=3, until="hnd")
    sol = run.solution()
    ev = evaluate_cluster_protocol(inst, sol)
    assert ev.feasible, ev.violations
    assert ev.objective == run.fnd > 0
    assert ev.metrics["balance_j"] < 1e-9
    assert ev.metrics["hnd"] == run.hnd
    # a record with one death moved by a round is rejected
    bad = json.loads(json.dumps(sol))
    k = next(i for i, c in enumerate(bad["cycles"]) if c["deaths"])
    bad["cycles"][k]["rounds"] += 1
    assert not evaluate_flow_run(inst, bad).feasible
    # a record that drops the control messages of the first cycle does not match its curve
    bad = json.loads(json.dumps(sol))
    bad["cycles"][0]["broadcasts"] = []
    bad["cycles"][0]["unicasts"] = []
    assert not evaluate_flow_run(inst, bad).feasible
    # a path that skips a relay is too long a hop (masp) or not a shortest path
    bad = json.loads(json.dumps(sol))
    long = next((p for p in bad["cycles"][0]["paths"] if len(p) > 2), None)
    if long is not None:
        long.pop(1)
        assert not evaluate_flow_run(inst, bad).feasible


@pytest.mark.unit
def test_mobicluster_structure_respects_ranges_and_aggregation():
    inst = api.load("cluster-protocol-uniform-250")
    s = MobiClusterSettings(rn_range=30.0)
    run = simulate_flow(inst, "mobicluster", s, seed=0, until="fnd")
    D = _distance_matrix(inst)
    cyc = run.cycles[0]
    head = np.array(cyc["head"])
    ch = head == np.arange(inst.n)
    cm = (head >= 0) & ~ch
    assert np.all(D[np.flatnonzero(cm), head[cm]] <= 60.0 + 1e-9)
    rd = inst.route_distance
    for p in cyc["paths"]:
        assert rd[p[-1]] <= 30.0 + 1e-9  # uploaded by a rendezvous node
        assert all(rd[b] < rd[a] for a, b in zip(p[:-1], p[1:]))  # always nearer the route
    # 30 % aggregation costs less than none (1.0) and more than one packet per cluster
    e3 = flow_round_energy(inst, head, cyc["paths"], 0.3, D).sum()
    e10 = flow_round_energy(inst, head, cyc["paths"], 1.0, D).sum()
    assert e3 < e10
    assert evaluate_flow_run(inst, run.solution()).feasible


@pytest.mark.unit
def test_ch6_masp_energy_is_the_sum_of_hop_counts_and_mobicluster_books_balance():
    from mobopt.solvers.cluster_radius import deploy
    from mobopt.solvers.cluster_radius_baselines import masp_tours, mobicluster_tours

    inst = api.load("cluster-radius-n400")
    dep = deploy(inst, np.random.default_rng(2))
    out = masp_tours(inst, dep)
    conn = np.isfinite(dep.sink_hops)
    ring = np.maximum(1, np.ceil(dep.xy[~conn, 1] / inst.hop_range - 1e-9))
    total = inst.tour_time * inst.hop_power * (dep.sink_hops[conn].sum() + ring.sum())
    assert out["energy_per_node"] * dep.n == pytest.approx(total)
    assert out["books_balance"]
    assert out["assignment_exact"] >= out["assignment_greedy"]
    assert out["assignment_bound"] == pytest.approx(out["assignment_exact"])
    mc = mobicluster_tours(inst, dep, np.random.default_rng(0), max_rounds=50)
    assert mc["books_balance"] and mc["lifetime"] >= 1
    # without aggregation inside clusters the energy can only grow
    mc1 = mobicluster_tours(inst, dep, np.random.default_rng(0), aggregation=1.0, lifetime=False)
    mc3 = mobicluster_tours(inst, dep, np.random.default_rng(0), lifetime=False)
    assert mc1["energy_per_node"] > mc3["energy_per_node"]


@pytest.mark.unit
def test_methods_are_registered_and_bad_options_exit_2(tmp_path, capsys):
    names = {m.name for m in api.get_problem("cluster-protocol").methods}
    assert {"masp", "mobicluster"} <= names
    res = api.solve(api.load("cluster-protocol-small"), method="mobicluster", seed=1)
    assert res.metrics["fnd"] == res.objective
    out = tmp_path / "r.json"
    code = cli_main(
        [
            "solve",
            "cluster-protocol-small",
            "--method",
            "mobicluster",
            "--option",
            "candidate_p=2",
            "--json",
            str(out),
        ]
    )
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "candidate_p" in err[0]
    assert not out.exists()


@pytest.mark.unit
def test_simulate_actions_run_the_baselines():
    from mobopt.solvers.cluster_protocol import simulate_cluster_protocol
    from mobopt.solvers.cluster_radius import simulate_cluster_radius

    inst = api.load("cluster-protocol-small")
    rep = simulate_cluster_protocol(inst, trials=1, seed=2, variants="mobicluster", until="fnd")
    run = simulate_flow(inst, "mobicluster", seed=2, until="fnd")
    assert rep["variants"]["mobicluster"]["fnd"] == [run.fnd]
    rep = simulate_cluster_radius(
        api.load("cluster-radius-n200"), trials=1, seed=0, schemes="masp,mobicluster"
    )
    for s in ("masp", "mobicluster"):
        assert rep[s]["books_balance"]
        assert rep[s]["energy_per_node"]["mean"] > 0
        assert rep[s]["lifetime"]["mean"] >= 0
