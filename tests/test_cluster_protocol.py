"""cluster-protocol: the radio model, a network computed by hand, the message count 4n + m, the
ledger against the simulator, the LP bound against the eta-rule, the errata, validation and the CLI."""

import json
import math

import numpy as np
import pytest

from mobopt import api
from mobopt.cli import main as cli_main
from mobopt.core.errors import InstanceError
from mobopt.core.results import Status
from mobopt.instances.cluster_protocol import (
    MS,
    ClusterProtocolInstance,
    Protocol,
    cover_ranges,
    evaluate_cluster_protocol,
    ledger,
)
from mobopt.physics import energy
from mobopt.problems import instance_from_dict, instance_to_dict
from mobopt.solvers.cluster_protocol import (
    Network,
    _elect,
    first_cycle,
    frozen_lifetime,
    lifetime_bound,
    relay_counts,
    simulate_run,
)

UJ = 1e-6


def two_nodes(**protocol):
    """A at (0, 5) is 5 m from the route (hop 1); B at (0, 15) is 15 m away, 10 m from A (hop 2)."""
    p = dict(R0=12.0, beta=0.0, alpha=0.4)
    p.update(protocol)
    return ClusterProtocolInstance(
        xy=np.array([[0.0, 5.0], [0.0, 15.0]]),
        ids=("A", "B"),
        width=20.0,
        height=20.0,
        route=np.array([[0.0, 0.0], [20.0, 0.0]]),
        ms_range=10.0,
        protocol=Protocol(**p),
        name="two",
    )


def doc(**over):
    d = {
        "problem": "cluster-protocol",
        "name": "t",
        "field": {"width": 100, "height": 100},
        "nodes": [{"id": 1, "x": 10, "y": 10}, {"id": 2, "x": 20, "y": 30}],
        "route": [[0, 0], [100, 0]],
        "ms_range": 30,
        "protocol": {"alpha": 0.4, "R0": 30},
    }
    d.update(over)
    return d


# ----------------------------------------------------------------------------------- radio model
@pytest.mark.unit
def test_radio_model_values_and_threshold():
    assert (
        energy.D0
        == pytest.approx(math.sqrt(10e-12 / 0.0013e-12))
        == pytest.approx(87.7058, abs=1e-4)
    )
    assert energy.D0_THESIS == 87.0
    assert float(energy.transmit(4000, 30.0)) == pytest.approx(4000 * (50e-9 + 10e-12 * 900))
    assert float(energy.transmit(4000, 100.0)) == pytest.approx(4000 * (50e-9 + 0.0013e-12 * 1e8))
    assert float(energy.receive(400)) == pytest.approx(20 * UJ)
    d = np.array([[1.0, 50.0], [87.5, 200.0]])
    assert energy.transmit(4000, d).shape == (2, 2)
    # continuous at the crossover; the thesis's 87 m makes it drop just past 87 m
    lo, hi = energy.D0 * (1 - 1e-9), energy.D0 * (1 + 1e-9)
    assert float(energy.transmit(1, hi)) == pytest.approx(float(energy.transmit(1, lo)), rel=1e-6)
    assert float(energy.transmit(1, 87.01, d0=87.0)) < float(energy.transmit(1, 86.99, d0=87.0))


@pytest.mark.unit
def test_target_selection_keeps_its_radio_energy():
    from mobopt.instances.target_selection import radio_energy

    d = np.array([30.0, 87.0, 87.5, 120.0])
    old = 4000 * (50e-9 + np.where(d <= 87.0, 10e-12 * d**2, 0.0013e-12 * d**4))
    assert np.allclose(radio_energy(4000, d), old, rtol=1e-12)


# ------------------------------------------------------------------------- a network by hand
@pytest.mark.unit
def test_two_node_network_computed_by_hand():
    inst = two_nodes()
    assert inst.hops.tolist() == [1, 2] and inst.parent.tolist() == [MS, 0]
    # initial stage: 2 broadcasts over R0 = 12, copies received (A: B and the MS), Return-Msg
    tx12, tx10, tx5, rx = 400 * 51.44e-9, 400 * 51e-9, 400 * 50.25e-9, 20 * UJ
    assert inst.initial_energy_spent[0] == pytest.approx(2 * tx12 + 4 * rx + tx5 + rx)
    assert inst.initial_energy_spent[1] == pytest.approx(2 * tx12 + 2 * rx + tx10)
    # corrected cover ranges: rho = 1 / (pi 144) / (2 / 400), x_A = 1, x_B = 0
    rho = 1 / (math.pi * 144) / (2 / 400)
    R = cover_ranges(inst, "corrected")
    assert R[1] == 12.0 and R[0] == pytest.approx(0.6 * 12 / math.sqrt(rho))
    cyc, E1, net = first_cycle(inst, 0)
    # B has spent less in the initial stage, wins; A hears the win and quits; B goes to the MS
    assert cyc.head.tolist() == [1, 1] and cyc.next.tolist() == [-2, MS]
    txRA = 400 * (50e-9 + 10e-12 * R[0] ** 2)
    ctrl_a = (
        txRA + rx + rx + txRA + rx + tx10 + rx
    )  # compete, hear B, win, quit, offer, request, confirm
    ctrl_b = rx + tx12 + tx12 + rx + tx12 + rx + tx10 + 400 * 55.76e-9
    assert cyc.ctrl[0] == pytest.approx(ctrl_a) and cyc.ctrl[1] == pytest.approx(ctrl_b)
    assert cyc.messages == 8 == 4 * 2 + 1 - 1  # 4n + m, less B's CH-CH confirm (B goes to the MS)
    e_a = 4 * UJ + 4000 * 51e-9  # sense + member packet over 10 m
    e_b = (
        4 * UJ + 200 * UJ + 40 * UJ + 4000 * 52.25e-9
    )  # sense, receive, aggregate 2, 15 m to the route
    assert cyc.e.tolist() == pytest.approx([e_a, e_b])
    E = np.array(
        [1 - inst.initial_energy_spent[0] - ctrl_a, 1 - inst.initial_energy_spent[1] - ctrl_b]
    )
    assert frozen_lifetime(E, cyc.e, np.array([True, True])) == 2206 == math.floor(E[1] / e_b)
    run = simulate_run(inst, "corrected", frozen=True)
    assert run.fnd == 2206 and run.death_round.tolist() == [0, 2207]
    assert evaluate_cluster_protocol(inst, run.solution()).objective == 2206


@pytest.mark.solver
def test_exact_on_the_two_node_network_is_tight():
    res = api.solve(two_nodes(), "exact")
    assert (
        res.verified
        and res.objective == 2206
        and res.bound == 2206
        and res.status == Status.OPTIMAL
    )


# ---------------------------------------------------------------------------- message count
@pytest.mark.unit
@pytest.mark.parametrize("variant", ["corrected", "thesis", "eeuc"])
def test_message_count_is_4n_plus_m_less_what_did_not_happen(variant):
    inst = api.load("cluster-protocol-small")
    inst = ClusterProtocolInstance(
        xy=inst.xy,
        ids=inst.ids,
        width=inst.width,
        height=inst.height,
        route=inst.route,
        ms_range=inst.ms_range,
        protocol=Protocol(R0=20.0, beta=0.0),
        name="b0",
    )
    run = simulate_run(inst, variant, seed=5, until="fnd")
    led = ledger(inst, run.solution())
    n = inst.n
    for k, cyc in enumerate(run.cycles):
        head, nxt = np.array(cyc["head"]), np.array(cyc["next"])
        alive = head >= 0
        ch = alive & (head == np.arange(n))
        m = int(ch.sum())
        cand = len(cyc["candidates"])
        quits = cand - m - len(cyc["blocked"])
        confirms = int((ch & (nxt >= 0)).sum())
        na = int(alive.sum())
        assert run.messages[k] == led["messages"][k]
        assert (
            run.messages[k]
            == 4 * na + m - (na - cand) - (na - m - quits) - (m - confirms)
            <= 4 * na + m
        )
        if variant == "corrected":
            assert cand == na  # beta = 0: everybody competes


# ------------------------------------------------------------------- ledger against simulator
@pytest.mark.unit
@pytest.mark.parametrize("variant", ["corrected", "thesis", "eeuc", "leach"])
def test_ledger_equals_the_simulators_energy(variant):
    inst = api.load("cluster-protocol-small")
    run = simulate_run(inst, variant, seed=2, until="all")
    led = ledger(inst, run.solution())
    assert led["violations"] == []
    assert np.allclose(led["energy"], run.energy, atol=1e-12)
    assert led["death_round"].tolist() == run.death_round.tolist()
    assert led["alive"] == run.alive and led["fnd"] == run.fnd and led["hnd"] == run.hnd
    for role in ("initial", "control", "head", "member"):
        assert led["spent"][role] == pytest.approx(run.spent[role], rel=1e-9)
    total = inst.protocol.initial_energy * inst.n - float(run.energy.sum())
    assert total == pytest.approx(sum(run.spent.values()), rel=1e-9)


@pytest.mark.unit
def test_ledger_rejects_a_tampered_run():
    inst = api.load("cluster-protocol-small")
    sol = simulate_run(inst, "corrected", seed=1, until="fnd").solution()
    bad = json.loads(json.dumps(sol))
    bad["cycles"][0]["rounds"] += 1  # one more round than the structure allows
    assert not evaluate_cluster_protocol(inst, bad).feasible
    bad = json.loads(json.dumps(sol))
    bad["fnd"] += 5
    assert not evaluate_cluster_protocol(inst, bad).feasible
    bad = json.loads(json.dumps(sol))
    h = bad["cycles"][0]["head"]
    member = next(i for i in range(inst.n) if h[i] != i)
    h[member] = (
        member
        if h[h[member]] != member
        else next(i for i in range(inst.n) if i != member and h[i] != i)
    )
    assert not evaluate_cluster_protocol(inst, bad).feasible


@pytest.mark.unit
def test_every_clustering_passes_the_checks():
    inst = api.load("cluster-protocol-uniform-250")
    run = simulate_run(inst, "corrected", seed=3, until="fnd")  # check_clustering runs inside
    n = inst.n
    for cyc in run.cycles:
        head, nxt = np.array(cyc["head"]), np.array(cyc["next"])
        alive = head >= 0
        assert np.all(head[head[alive]] == head[alive])  # exactly one cluster, headed by a head
        for i in np.flatnonzero(alive):
            v, steps = head[i], 0
            while nxt[v] != MS:
                assert inst.hops[nxt[v]] < inst.hops[v]
                v, steps = nxt[v], steps + 1
                assert steps <= n
        assert np.all(nxt[(head == np.arange(n)) & (inst.hops == 1)] == MS)


# -------------------------------------------------------------------------------- the LP bound
@pytest.mark.solver
@pytest.mark.parametrize(
    "name,seed",
    [
        ("cluster-protocol-small", 0),
        ("cluster-protocol-small", 7),
        ("cluster-protocol-nonuniform-250", 1),
    ],
)
def test_lp_bound_is_at_least_the_eta_rule(name, seed):
    inst = api.load(name)
    cyc, E1, _ = first_cycle(inst, seed)
    eta = frozen_lifetime(E1, cyc.e, inst.reachable)
    out, model = lifetime_bound(inst, cyc.head, E1, cyc.next)
    assert out.status == Status.OPTIMAL
    assert model.T.value >= eta - 1e-6
    run = simulate_run(inst, "corrected", seed=seed, frozen=True)
    assert run.fnd == eta
    res = api.solve(inst, "exact", seed=seed)
    assert res.verified and res.objective == eta and res.bound >= res.objective
    assert res.bound == math.floor(model.T.value + 1e-6)


# --------------------------------------------------------------------------------------- errata
@pytest.mark.unit
def test_thesis_cover_range_grows_with_density_and_goes_negative():
    inst = api.load("cluster-protocol-small")
    inst = ClusterProtocolInstance(
        xy=inst.xy,
        ids=inst.ids,
        width=inst.width,
        height=inst.height,
        route=inst.route,
        ms_range=inst.ms_range,
        protocol=Protocol(R0=30.0, alpha=0.6),
        name="e1",
    )
    i = int(np.flatnonzero(inst.hops == inst.h_min)[0])
    rho = inst.relative_density.copy()
    rho[i] = 0.25
    inst.__dict__["relative_density"] = rho  # the erratum's example node
    assert cover_ranges(inst, "thesis")[i] == pytest.approx(-6.0)
    assert 0.0 <= cover_ranges(inst, "corrected")[i] <= 30.0
    rho[i] = 4.0
    dense_thesis = cover_ranges(inst, "thesis")[i]
    dense_corrected = cover_ranges(inst, "corrected")[i]
    rho[i] = 1.0
    assert dense_thesis > cover_ranges(inst, "thesis")[i]  # printed: denser, larger
    assert dense_corrected < cover_ranges(inst, "corrected")[i]  # corrected: denser, smaller


@pytest.mark.unit
def test_strict_ties_elect_nobody_ties_by_id_elect_one():
    inst = ClusterProtocolInstance(
        xy=np.array([[5.0, 5.0], [15.0, 5.0]]),
        ids=(0, 1),
        width=20.0,
        height=20.0,
        route=np.array([[0.0, 0.0], [20.0, 0.0]]),
        ms_range=10.0,
        protocol=Protocol(R0=12.0, beta=0.0, cover_range=12.0),
        name="tie",
    )
    E = 1.0 - inst.initial_energy_spent
    assert E[0] == E[1]  # a perfect tie after the initial stage
    net = Network.build(inst, "corrected")
    alive = np.array([True, True])
    ch, _, blocked = _elect(net, alive, alive, E, strict=True)
    assert not ch.any() and blocked.all()
    ch, quit_, blocked = _elect(net, alive, alive, E, strict=False)
    assert ch.tolist() == [True, False] and quit_.tolist() == [False, True]
    run = simulate_run(inst, "thesis")
    assert run.stopped.startswith("no cluster head") and run.alive == []


@pytest.mark.unit
def test_a_routing_loop_drops_its_packets():
    sent, got, delivered, lost = relay_counts(np.array([0, 1, 2]), np.array([1, 0, MS]), 3)
    assert (delivered, lost) == (1, 2)
    assert sent.tolist() == [2, 2, 1] and got.tolist() == [2, 2, 0]


@pytest.mark.unit
def test_hop_counts_on_a_column():
    xy = np.array([[5.0, 5.0], [5.0, 15.0], [5.0, 25.0], [5.0, 35.0], [50.0, 50.0]])
    inst = ClusterProtocolInstance(
        xy=xy,
        ids=tuple("abcde"),
        width=60.0,
        height=60.0,
        route=np.array([[0.0, 0.0], [60.0, 0.0]]),
        ms_range=10.0,
        protocol=Protocol(R0=12.0),
        name="col",
    )
    assert inst.hops.tolist() == [1, 2, 3, 4, 0] and inst.neighbour_count.tolist() == [
        1,
        2,
        2,
        1,
        0,
    ]
    assert (inst.h_min, inst.h_max) == (1, 4) and inst.reachable.tolist() == [True] * 4 + [False]
    run = simulate_run(inst, "corrected", until="all")
    assert run.death_round[4] == 0 and run.energy[4] == 1.0  # out of reach: never takes part
    assert evaluate_cluster_protocol(inst, run.solution()).feasible


# ---------------------------------------------------------------------------- input and the CLI
@pytest.mark.unit
@pytest.mark.parametrize(
    "over,field",
    [
        ({"nodes": [{"id": 1, "x": 10, "y": 120}]}, "nodes[0]"),
        ({"nodes": []}, "nodes"),
        ({"generate": {"count": 0}, "nodes": None}, "generate.count"),
        ({"route": [[5, 5]]}, "route"),
        ({"route": [[5, 5], [5, 5]]}, "route"),
        ({"route": []}, "route"),
        ({"protocol": {"alpha": 1.5}}, "protocol.alpha"),
        ({"protocol": {"alpha": -0.1}}, "protocol.alpha"),
        ({"protocol": {"R0": 0}}, "protocol.R0"),
        ({"protocol": {"R0": -3}}, "protocol.R0"),
        ({"protocol": {"cover_range": "wide"}}, "protocol.cover_range"),
        ({"protocol": {"tie_break": "coin"}}, "protocol.tie_break"),
        ({"radio": {"d0": -1}}, "radio.d0"),
        ({"route": [[0, 500], [100, 500]]}, "route"),
    ],
)
def test_bad_input_names_the_field(over, field):
    d = doc(**over)
    if d.get("nodes") is None:
        d.pop("nodes")
    with pytest.raises(InstanceError) as err:
        instance_from_dict(d)
    assert err.value.field == field


@pytest.mark.unit
def test_yaml_round_trip_explicit_and_generated():
    for d in (
        doc(radio={"d0": "thesis", "e_fs": 1.2e-11}),
        doc(nodes=None, generate={"count": 30, "layout": "two-blobs", "seed": 3}),
    ):
        if d.get("nodes") is None:
            d.pop("nodes")
        inst = instance_from_dict(d)
        again = instance_from_dict(instance_to_dict(inst))
        assert instance_to_dict(again) == instance_to_dict(inst)
        assert np.array_equal(again.xy, inst.xy)
    assert instance_from_dict(doc(radio={"d0": "thesis"})).radio.threshold == 87.0


@pytest.mark.unit
def test_layouts_are_seeded_and_left_denser():
    from mobopt.instances.cluster_protocol import generate_layout

    a = generate_layout(300, "non-uniform", 100, 100, 4)
    assert np.array_equal(a, generate_layout(300, "non-uniform", 100, 100, 4))
    assert (a[:, 0] < 50).sum() == 200
    b = generate_layout(300, "two-blobs", 100, 100, 4)
    assert b.shape == (300, 2) and b.min() >= 0 and b.max() <= 100


@pytest.mark.unit
def test_cli_bad_input_exits_2(tmp_path, capsys):
    import yaml

    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(doc(protocol={"alpha": 2})))
    assert cli_main(["simulate", str(p)]) == 2
    err = capsys.readouterr().err
    assert "protocol.alpha" in err and "Traceback" not in err
    assert cli_main(["simulate", "cluster-protocol-small", "--variants", "corected"]) == 2


@pytest.mark.solver
def test_simulate_action_contract(tmp_path, capsys):
    out = tmp_path / "sim.json"
    assert (
        cli_main(
            [
                "simulate",
                "cluster-protocol-small",
                "--trials",
                "2",
                "--lp_bound",
                "true",
                "--lp_cycles",
                "3",
                "--json",
                str(out),
            ]
        )
        == 0
    )
    rep = json.loads(out.read_text())
    assert {"fnd", "hnd", "alive", "clusters", "lifetime_bound"} <= set(rep)
    assert rep["fnd"] == rep["variants"]["corrected"]["fnd"][0]
    assert len(rep["alive"]) >= rep["hnd"] >= rep["fnd"] > 0
    assert rep["lifetime_bound"] >= rep["frozen_eta_fnd"]
    assert [r["cycle"] for r in rep["lp_cycles"]] == [1, 2, 3]
    assert all(r["lp_bound"] >= r["eta_fnd"] - 1e-6 for r in rep["lp_cycles"])
    assert rep["lp_cycles"][0]["eta_fnd"] == rep["frozen_eta_fnd"]
    assert "corrected" in capsys.readouterr().out


@pytest.mark.slow
def test_plot_writes_a_png(tmp_path):
    from mobopt.problems import plot

    inst = api.load("cluster-protocol-small")
    res = api.solve(inst, "corrected")
    plot(inst, [res], str(tmp_path / "c.png"))
    assert (tmp_path / "c.png").stat().st_size > 10_000


# ------------------------------------------------------------- the batched simulator (the sweep)
def layout_instance(count, layout, R0, alpha=0.4, seed=1, **protocol):
    from mobopt.instances.cluster_protocol import generate_layout

    return ClusterProtocolInstance(
        xy=generate_layout(count, layout, 100.0, 100.0, seed),
        ids=tuple(range(count)),
        width=100.0,
        height=100.0,
        route=np.array([[0.0, 0.0], [100.0, 0.0]]),
        ms_range=30.0,
        protocol=Protocol(alpha=alpha, R0=R0, **protocol),
        name=f"{layout}-{count}",
    )


def assert_same_run(ref, got):
    assert got.fnd == ref.fnd and got.hnd == ref.hnd
    assert got.alive == ref.alive
    assert got.clusters == ref.clusters and got.messages == ref.messages
    assert got.loops == ref.loops and got.stopped == ref.stopped
    assert got.death_round.tolist() == ref.death_round.tolist()
    assert np.array_equal(got.energy, ref.energy)  # bit for bit, not approximately
    assert got.spent == ref.spent


@pytest.mark.unit
@pytest.mark.parametrize("variant", ["corrected", "thesis"])
@pytest.mark.parametrize("layout", ["uniform", "non-uniform"])
@pytest.mark.parametrize("R0,alpha", [(10.0, 0.2), (30.0, 0.6), (50.0, 0.4)])
def test_batch_equals_the_single_run(variant, layout, R0, alpha):
    from mobopt.solvers.cluster_protocol_batch import simulate_batch

    inst = layout_instance(60, layout, R0, alpha)
    seeds = [0, 1, 2, 3, 5, 8]
    net = Network.build(inst, variant)
    refs = [simulate_run(inst, variant, seed=s, until="fnd", record=False, net=net) for s in seeds]
    for ref, got in zip(refs, simulate_batch(inst, variant, seeds, until="fnd", net=net)):
        assert_same_run(ref, got)
    assert len({r.fnd for r in refs}) > 1  # the seeds really differ


@pytest.mark.unit
@pytest.mark.parametrize("variant", ["corrected", "thesis"])
@pytest.mark.parametrize("until", ["hnd", "all"])
def test_batch_equals_the_single_run_past_the_first_death(variant, until):
    """After a death the batch keeps re-clustering the survivors, with deaths in the clustering
    messages, cycles cut short, and seeds ending at different rounds."""
    from mobopt.solvers.cluster_protocol_batch import simulate_batch

    inst = layout_instance(40, "non-uniform", 20.0, 0.4, seed=3)
    seeds = [0, 4, 9]
    refs = [simulate_run(inst, variant, seed=s, until=until, record=False) for s in seeds]
    for ref, got in zip(refs, simulate_batch(inst, variant, seeds, until=until)):
        assert_same_run(ref, got)


@pytest.mark.unit
def test_batch_equals_the_single_run_with_strict_ties_and_a_bundled_instance():
    from mobopt.solvers.cluster_protocol_batch import simulate_batch

    inst = api.load("cluster-protocol-small")
    strict = ClusterProtocolInstance(
        xy=inst.xy,
        ids=inst.ids,
        width=inst.width,
        height=inst.height,
        route=inst.route,
        ms_range=inst.ms_range,
        protocol=Protocol(R0=20.0, tie_break="strict"),
        name="strict",
    )
    for case in (inst, strict):
        seeds = [0, 1, 2]
        refs = [simulate_run(case, "corrected", seed=s, until="fnd", record=False) for s in seeds]
        for ref, got in zip(refs, simulate_batch(case, "corrected", seeds, until="fnd")):
            assert_same_run(ref, got)


@pytest.mark.unit
@pytest.mark.parametrize("strict", [False, True])
def test_batch_election_equals_the_single_election_with_ties(strict):
    """Random candidates and energies, a third of them rounded so that equal energies occur."""
    from mobopt.solvers.cluster_protocol_batch import BatchNetwork
    from mobopt.solvers.cluster_protocol_batch import _elect as batch_elect

    inst = layout_instance(80, "uniform", 25.0)
    B = BatchNetwork.build(inst, "thesis" if strict else "corrected")
    rng = np.random.default_rng(7)
    ties = 0
    for t in range(40):
        E = 1.0 - 0.05 * rng.random((5, inst.n))
        if t % 3 == 0:
            E = np.round(E, 2)
        cand = (rng.random((5, inst.n)) < 0.85) & inst.reachable
        ch, quit_, blocked = batch_elect(B, cand, E)
        for s in range(5):
            c2, q2, b2 = _elect(B.net, cand[s], cand[s], E[s], strict=strict)
            assert ch[s].tolist() == c2.tolist() and quit_[s].tolist() == q2.tolist()
            assert blocked[s].tolist() == b2.tolist()
            ties += int(b2.any())
    assert ties > 0 or not strict  # strict ties did block somebody


@pytest.mark.unit
def test_batch_head_pairs_are_the_same_set_either_way(monkeypatch):
    """The head pairs within gamma R0, from all pairs of a seed's heads or from the mask over the
    gamma R0 list: the same set, and the set the single run takes from its pair lists."""
    from mobopt.solvers import cluster_protocol_batch as cpb

    inst = layout_instance(80, "uniform", 15.0)
    B = cpb.BatchNetwork.build(inst, "corrected")
    rng = np.random.default_rng(2)
    for share in (0.05, 0.3, 0.6):
        ch = (rng.random((4, inst.n)) < share) & inst.reachable
        hs, hh = np.divmod(np.flatnonzero(ch), inst.n)
        got = {}
        for route, cost in (("all pairs", 0), ("mask", 10**12)):
            monkeypatch.setattr(cpb, "_ALL_PAIRS_COST", cost)
            ps, pa, pb, q = cpb._head_pairs(B, ch, hs, hh)
            got[route] = sorted(zip(ps.tolist(), pa.tolist(), pb.tolist(), q.tolist()))
        want = sorted(
            (s, a, b, i)
            for i, (a, b) in enumerate(zip(B.near_a.tolist(), B.net.near_b.tolist()))
            for s in range(4)
            if ch[s, a] and ch[s, b]
        )
        assert got["all pairs"] == got["mask"] == want


@pytest.mark.unit
def test_batch_checks_catch_a_broken_clustering():
    """The structural checks run inside the batch (on in the sweep): a correct clustering passes;
    allowing links to heads of no lower hop must be caught for the corrected variant."""
    from mobopt.solvers import cluster_protocol_batch as cpb

    inst = layout_instance(40, "uniform", 20.0)
    B = cpb.BatchNetwork.build(inst, "corrected")
    alive = np.tile(inst.reachable, (4, 1))
    E = np.tile(1.0 - inst.initial_energy_spent, (4, 1))
    mu = np.random.default_rng(0).random((4, inst.n))
    cpb._cycles(B, inst, "corrected", alive, E, mu, True, 0)
    B.near_link = np.ones_like(B.near_link)
    with pytest.raises(AssertionError, match="no lower hop"):
        for seed in range(20):
            mu = np.random.default_rng(seed).random((4, inst.n))
            cpb._cycles(B, inst, "corrected", alive, E, mu, True, 0)


@pytest.mark.unit
def test_simulate_runs_falls_back_to_the_single_run():
    from mobopt.solvers.cluster_protocol_batch import simulate_runs

    inst = api.load("cluster-protocol-small")
    for variant in ("eeuc", "leach", "corrected"):
        seeds = [3, 4] if variant != "corrected" else [3]
        got = simulate_runs(inst, variant, seeds, until="fnd")
        for s, run in zip(seeds, got):
            assert_same_run(simulate_run(inst, variant, seed=s, until="fnd", record=False), run)


@pytest.mark.unit
def test_sweep_cell_is_the_mean_of_single_runs():
    from benchmarks.cluster_protocol_bench import _sweep_cell, make

    (_, _, _, variant), row = _sweep_cell(("non-uniform", 0.4, 40.0, "thesis", 3))
    inst = make(250, "non-uniform", alpha=0.4, R0=40.0)
    refs = [simulate_run(inst, "thesis", seed=s, until="fnd", record=False) for s in range(3)]
    assert variant == "thesis" and row["fnd"] == np.mean([r.fnd for r in refs])
    assert row["clusters"] == np.mean([r.clusters[0] for r in refs])
