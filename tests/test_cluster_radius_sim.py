"""cluster-radius simulation: routing and energy accounting on hand-made deployments, the I2
competition against a literal run of the distributed rules, and the simulate action."""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from mobopt.core.errors import InstanceError
from mobopt.instances.cluster_radius import ClusterRadiusInstance
from mobopt.solvers.cluster_radius import (
    deploy,
    deployment_from_xy,
    elect_i1,
    elect_i2,
    simulate_cluster_radius,
    tour_load,
)


def small(n=120, **kw):
    base = dict(
        length=10.0,
        width=5.0,
        nodes=n,
        tour_time=20.0,
        measurements=10,
        hop_range=1.0,
        hop_power=1.0,
    )
    base.update(kw)
    return ClusterRadiusInstance(**base, name=f"small{n}")


COLUMN = np.array([[5.0, 0.5], [5.0, 1.3], [5.0, 2.2], [5.0, 3.1], [5.0, 4.0]])


@pytest.mark.unit
def test_column_one_head_routes_every_packet_along_the_path():
    inst = small(5)
    dep = deployment_from_xy(inst, COLUMN)
    assert dep.sink_hops.tolist() == [1, 2, 3, 4, 5]
    load = tour_load(inst, dep, np.array([4]), 2.0, np.random.default_rng(0))
    assert load.raw.tolist() == [1, 2, 3, 4, 0]  # node k relays the k members below it
    assert sorted(load.member_hops.tolist()) == [1, 2, 3, 4]
    assert load.meas.tolist() == [1, 1, 1, 1, 1]  # head -> MS over 5 hops, upload included
    assert load.uploaders == 1 and load.bridged_raw == 0


@pytest.mark.unit
def test_column_two_heads_association_and_bridging():
    inst = small(6)
    xy = np.vstack([COLUMN, [[9.5, 4.8]]])  # last node: no unit-disk neighbour
    dep = deployment_from_xy(inst, xy)
    assert not np.isfinite(dep.sink_hops[5])
    load = tour_load(inst, dep, np.array([0, 4]), 2.0, np.random.default_rng(0))
    # members 1, 2 -> head 0 (2 relays through 1), member 3 -> head 4; node 5 bridges ceil(d) hops alone
    d5 = math.dist(xy[5], xy[4])
    assert load.raw.tolist() == [0, 2, 1, 1, 0, math.ceil(d5)]
    # head 4 (5 MS hops) sends to the closer head 0 through 3, 2, 1; head 0 uploads
    assert load.meas.tolist() == [1, 1, 1, 1, 1, 0]
    assert load.uploaders == 1 and load.bridged_raw == 1
    euclid = tour_load(
        inst, dep, np.array([0, 4]), 2.0, np.random.default_rng(0), hops_mode="euclidean"
    )
    members = np.array([1, 2, 3, 5])
    assert euclid.raw[members].tolist() == euclid.member_hops.tolist() == [1, 2, 1, math.ceil(d5)]


@pytest.mark.unit
def test_random_deployment_conservation():
    inst = small(150)
    for s in range(3):
        rng = np.random.default_rng(s)
        dep = deploy(inst, rng)
        heads, _ = elect_i1(inst.nodes, 4.0, rng)
        load = tour_load(inst, dep, heads, 2.0, rng)
        assert load.raw.sum() == load.member_hops.sum()  # one transmission per hop
        assert load.member_hops.size == inst.nodes - heads.size
        assert load.meas.sum() >= heads.size and load.raw[heads].sum() >= 0
        assert load.uploaders >= 1  # the head(s) with fewest MS hops


def literal_competition(energy, nbrs):
    """The distributed CH election rules run literally, in synchronous rounds."""
    n = len(energy)
    state = np.array(["cand"] * n, dtype=object)
    while (state == "cand").any():
        wins = [
            v
            for v in range(n)
            if state[v] == "cand"
            and all(energy[v] > energy[u] for u in nbrs[v] if u != v and state[u] == "cand")
        ]
        assert wins, "no progress"
        for v in wins:
            state[v] = "head"
        for v in wins:  # Rule 2: hearing a Win -> Quit (Rule 3 removes quitters from the lists)
            for u in nbrs[v]:
                if state[u] == "cand":
                    state[u] = "quit"
    return np.flatnonzero(state == "head")


@pytest.mark.unit
def test_i2_is_the_distributed_competition_and_separates_heads():
    inst = small(200)
    for s in range(4):
        rng = np.random.default_rng(s)
        dep = deploy(inst, rng)
        radius = 1.5
        nbrs = [
            np.asarray(x, dtype=np.int64)
            for x in cKDTree(dep.xy).query_ball_point(dep.xy, 2 * radius)
        ]
        heads = elect_i2(dep.energy0, nbrs)
        assert heads.tolist() == literal_competition(dep.energy0, nbrs).tolist()
        d = np.linalg.norm(dep.xy[heads][:, None] - dep.xy[heads][None], axis=2)
        assert d[np.triu_indices(len(heads), 1)].min() > 2 * radius
        # maximal: every node is within 2R of some head
        assert cKDTree(dep.xy[heads]).query(dep.xy)[0].max() <= 2 * radius


@pytest.mark.unit
def test_i1_head_count_is_binomial_and_never_empty():
    rng = np.random.default_rng(1)
    counts, draws = zip(*[(h.size, d) for h, d in (elect_i1(400, 3.4, rng) for _ in range(2000))])
    assert min(counts) >= 1
    assert np.mean(counts) == pytest.approx(3.4 / (1 - math.exp(-3.4)), rel=0.05)  # zero-truncated
    assert max(draws) > 1


@pytest.mark.unit
def test_simulate_report_is_deterministic_and_complete():
    inst = small(120)
    a = simulate_cluster_radius(inst, trials=3, seed=5)
    b = simulate_cluster_radius(inst, trials=3, seed=5)
    assert a["I1"] == b["I1"] and a["I2"] == b["I2"]
    c = simulate_cluster_radius(inst, trials=3, seed=6)
    assert c["I1"] != a["I1"]
    assert "CH number" in a["text"] and "AHD" in a["text"]
    assert a["radius"] == pytest.approx(a["analytic"]["clusters"] ** -0.5 * math.sqrt(50 / math.pi))
    for scheme in ("I1", "I2"):
        rows = a["per_seed"][scheme]
        assert len(rows) == 3
        for r in rows:
            assert r["clusters"] >= 1 and r["energy_per_node"] == pytest.approx(
                r["intra_per_node"] + r["inter_per_node"]
            )
            assert r["lifetime"] >= 0
    assert a["analytic"]["energy_per_node"] == pytest.approx(
        a["analytic"]["intra_per_node"] + a["analytic"]["inter_per_node"]
    )


@pytest.mark.unit
def test_simulate_options_radius_lifetime_and_errors():
    inst = small(100)
    r = simulate_cluster_radius(
        inst,
        trials=2,
        seed=0,
        radius=2.0,
        schemes="I2",
        initial_energy=1e9,
        max_rounds=3,
        compete="hops",
    )
    assert r["radius"] == 2.0 and "I1" not in r and r["I2"]["lifetime"]["min"] == 3.0
    for bad in (
        {"hops": "manhattan"},
        {"schemes": "I3"},
        {"radius": 100.0},
        {"colour": 1},
        {"energy_spread": 1.5},
    ):
        with pytest.raises(InstanceError):
            simulate_cluster_radius(inst, trials=1, seed=0, **bad)
    with pytest.raises(InstanceError):
        simulate_cluster_radius(inst, trials=0, seed=0)
