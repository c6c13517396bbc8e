"""Drone instances: radio model, derived data, evaluator, YAML round trip and bad input."""

import itertools
import json
import math
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
import yaml

from mobopt.cli import main
from mobopt.instances.drones import evaluate_drones, recharge_groups
from mobopt.physics.radio import RadioModel
from mobopt.problems import generate as _generate
from mobopt.problems import instance_from_dict, instance_to_dict, load_instance
from shared_data import SHARED_DATA

SHARED = SHARED_DATA


def tiny_doc(**over):
    doc = {
        "problem": "kdd",
        "name": "tiny",
        "street_graph": {
            "nodes": [{"id": i, "x": 10.0 * i, "y": 0.0, "ue": float(i + 1)} for i in range(5)],
            "edges": [{"u": i, "v": i + 1, "length": 10.0} for i in range(4)],
        },
        "coverage_radius": 10.0,
        "k": 2,
        "beta": 15.0,
    }
    doc.update(over)
    return doc


@pytest.mark.unit
def test_g_max_from_thesis_radio_defaults():
    r = RadioModel()
    assert r.d_max_m == pytest.approx(106.99, abs=0.01)
    assert r.g_max_m == pytest.approx(94.585, abs=0.01)
    # LoS has the larger radius under the same alpha (thesis Fig. g_max vs alpha)
    assert RadioModel(environment="los").g_max_m > r.g_max_m
    with pytest.raises(ValueError, match="no street point"):
        RadioModel(p_tx_dbm=-10.0).g_max_m


@pytest.mark.unit
@pytest.mark.parametrize("speed,g_r", [(4, 320), (5, 410), (6, 500), (7, 590), (8, 680)])
def test_g_r_thesis_values(speed, g_r):
    doc = _generate("ekdd", seed=1, family="grid", rows=3, cols=3, k=2, speed=speed)
    inst = instance_from_dict(doc)
    assert inst.g_r_m == pytest.approx(g_r)


@pytest.mark.unit
def test_recharge_groups_corrected_and_thesis():
    assert recharge_groups(1, 1)["groups"] == 2 == recharge_groups(1, 1)["groups_thesis"]
    rg = recharge_groups(1.0, 3.0)  # p = 1 used per slot, q = 3 recharged per slot
    assert rg["recharging_share"] == pytest.approx(0.25)  # a quarter recharges at a time
    assert rg["groups"] == 4
    assert rg["groups_thesis"] == 1


@pytest.mark.unit
def test_coverage_and_conflicts_match_networkx_all_pairs():
    doc = _generate(
        "kdd",
        seed=3,
        family="rgg",
        n=60,
        side=300.0,
        link_radius=70.0,
        k=3,
        beta=50.0,
        coverage_radius=80.0,
    )
    inst = instance_from_dict(doc)
    g = nx.Graph()
    g.add_nodes_from(range(inst.graph.n))
    for (a, b), ln in zip(inst.graph.edges, inst.graph.lengths):
        g.add_edge(int(a), int(b), weight=float(ln))
    dist = dict(nx.all_pairs_dijkstra_path_length(g))
    n = inst.graph.n
    cov = inst.coverage.toarray()
    conf = inst.conflicts.toarray()
    for u in range(n):
        for v in range(n):
            d = dist[u].get(v, math.inf)
            assert cov[u, v] == (d <= 80.0 + 1e-6)
            assert conf[u, v] == (u != v and d <= 50.0 + 1e-6)
    # every clique row is pairwise conflicting
    cl = inst.cliques
    for i in range(cl.shape[0]):
        members = cl.indices[cl.indptr[i] : cl.indptr[i + 1]]
        for a, b in itertools.combinations(members, 2):
            assert conf[a, b]


@pytest.mark.unit
def test_evaluator_objective_constraints_and_literal_objective():
    inst = instance_from_dict(tiny_doc())
    # nodes 0..4 on a line, radius 10: site 1 covers {0,1,2}, site 3 covers {2,3,4}
    ev = evaluate_drones(inst, {"sites": [1, 3]})
    assert ev.feasible and ev.objective == pytest.approx(1 + 2 + 3 + 4 + 5)
    assert ev.metrics["served_ratio"] == pytest.approx(1.0)
    bad = evaluate_drones(inst, {"sites": [1, 2]})  # 10 m apart, beta 15
    assert not bad.feasible and "apart" in bad.violations[0]
    assert not evaluate_drones(inst, {"sites": [0, 2, 4]}).feasible  # three drones, k = 2
    assert not evaluate_drones(inst, {"sites": [99]}).feasible
    lit = instance_from_dict(tiny_doc(objective="thesis-literal"))
    # point 2 is counted once per covering drone
    assert evaluate_drones(lit, {"sites": [1, 3]}).objective == pytest.approx(6 + 12)


@pytest.mark.unit
def test_spectral_efficiency_drops_with_a_nearby_interferer():
    inst = instance_from_dict(tiny_doc(beta=0.0, k=2))
    one = evaluate_drones(inst, {"sites": [2]}).metrics
    two = evaluate_drones(inst, {"sites": [1, 3]}).metrics
    # a single drone sees no interference: SE = log2(1 + SNR) at the served points
    r = inst.radio
    g = np.array([10.0, 0.0, 10.0])
    w = np.array([2.0, 3.0, 4.0])
    snr = r.received_power_mw(g) / r.noise_mw
    assert one["avg_spectral_efficiency"] == pytest.approx(
        float((np.log2(1 + snr) * w).sum() / w.sum())
    )
    assert two["avg_spectral_efficiency"] < one["avg_spectral_efficiency"]


@pytest.mark.unit
def test_yaml_round_trip_inline_and_graphml(tmp_path):
    inst = instance_from_dict(tiny_doc(radio={"altitude_m": 40.0}))
    again = instance_from_dict(instance_to_dict(inst))
    assert instance_to_dict(again) == instance_to_dict(inst)
    assert again.radio.altitude_m == 40.0
    bundled = load_instance("kdd-campolide")
    doc = instance_to_dict(bundled)
    path = tmp_path / "copy.yaml"
    # the copy refers to the graphml relative to the bundled folder
    doc["street_graph"]["file"] = str(
        Path(__file__).resolve().parents[1]
        / "src/mobopt/instances/data"
        / doc["street_graph"]["file"]
    )
    path.write_text(yaml.safe_dump(doc))
    again = load_instance(path)
    assert np.array_equal(again.graph.ue, bundled.graph.ue)
    assert again.coverage.nnz == bundled.coverage.nnz and again.k == bundled.k


@pytest.mark.unit
def test_time_slots_each_slot_evaluated():
    doc = _generate(
        "kdd", seed=2, family="grid", rows=4, cols=4, k=1, beta=0.0, coverage_radius=25.0, slots=3
    )
    inst = instance_from_dict(doc)
    assert inst.slot == "all" and inst.graph.n_slots == 3
    ev = evaluate_drones(inst, {"slots": [{"slot": t, "sites": [5]} for t in range(3)]})
    expected = sum(float(inst.weights(t)[[1, 4, 5, 6, 9]].sum()) for t in range(3))
    assert ev.feasible and ev.objective == pytest.approx(expected)
    assert not evaluate_drones(inst, {"slots": [{"slot": 0, "sites": [5]}]}).feasible


@pytest.mark.unit
def test_generators_are_deterministic_for_a_seed():
    a = _generate("kdd", seed=7, family="rgg", n=80, side=400.0, link_radius=80.0, slots=2)
    b = _generate("kdd", seed=7, family="rgg", n=80, side=400.0, link_radius=80.0, slots=2)
    c = _generate("kdd", seed=8, family="rgg", n=80, side=400.0, link_radius=80.0, slots=2)
    assert a == b and a != c


BAD = [
    ({"problem": "kdx"}, "problem", "did you mean 'kdd'"),
    ({"k": None}, "k", "missing"),
    ({"k": "four"}, "k", "integer"),
    ({"k": 0}, "k", ">= 1"),
    ({"k": 6}, "k", "larger than the number of sites"),
    ({"beta": -1.0}, "beta", ">= 0"),
    ({"bta": 3.0}, "bta", "did you mean 'beta'"),
    (
        {
            "street_graph": {
                "nodes": [{"id": 0, "x": 0, "y": 0}, {"id": 1, "x": 1, "y": 0}],
                "edges": [{"u": 0, "v": 1, "length": -2.0}],
            },
            "k": 1,
        },
        "street_graph.edges[0].length",
        "> 0",
    ),
    (
        {
            "street_graph": {
                "nodes": [{"id": 0, "x": 0, "y": 0}, {"id": 1, "x": 1, "y": 0}],
                "edges": [{"u": 0, "v": 1, "length": 0.0}],
            },
            "k": 1,
        },
        "street_graph.edges[0].length",
        "> 0",
    ),
    (
        {
            "street_graph": {
                "nodes": [{"id": 0, "x": 0, "y": 0}, {"id": 1, "x": 1, "y": 0}],
                "edges": [{"u": 0, "v": 7, "length": 2.0}],
            },
            "k": 1,
        },
        "street_graph.edges[0].v",
        "unknown node",
    ),
    (
        {"street_graph": {"nodes": [{"id": 0, "x": 0, "y": 0, "ue": "lots"}], "edges": []}, "k": 1},
        "street_graph.nodes[0].ue",
        "must be a number",
    ),
    (
        {"street_graph": {"nodes": [{"id": 0, "x": 0, "y": 0, "ue": -1}], "edges": []}, "k": 1},
        "street_graph.nodes[0].ue",
        ">= 0",
    ),
    ({"problem": "mindd", "gamma": 1.5}, "gamma", "<= 1"),
    ({"problem": "mindd", "gamma": 0.0}, "gamma", "> 0"),
    ({"street_graph": {"file": "nowhere.graphml"}}, "street_graph.file", "not found"),
    ({"coverage_radius": None, "radio": {"p_tx_dbm": -20.0}}, "radio", "no street point"),
]


@pytest.mark.unit
@pytest.mark.parametrize("change,field,text", BAD, ids=[b[1] + "-" + b[2][:12] for b in BAD])
def test_bad_input_names_field_and_exits_2(tmp_path, capsys, change, field, text):
    doc = tiny_doc()
    for key, value in change.items():
        if value is None:
            doc.pop(key, None)
        else:
            doc[key] = value
    if doc.get("problem") == "mindd":
        doc.pop("k", None)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    out = tmp_path / "out.json"
    code = main(["solve", str(path), "--json", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert f"field '{field}'" in err and text in err and str(path) in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.unit
def test_unreadable_graphml_exits_2(tmp_path, capsys):
    (tmp_path / "broken.graphml").write_text("<graphml><node id='a'></graphml")
    doc = tiny_doc(street_graph={"file": "broken.graphml"})
    path = tmp_path / "g.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["show", str(path)]) == 2
    err = capsys.readouterr().err
    assert "unreadable graphml" in err and "street_graph.file" in err


@pytest.mark.unit
def test_real_street_graph_from_shared_data(tmp_path):
    src = SHARED / "streets" / "piedmont_ca.graphml"
    if not src.exists():
        pytest.skip("../shared/data is not present in this checkout")
    doc = {"problem": "sdd", "street_graph": {"file": str(src), "ue_default": 1.0}}
    inst = instance_from_dict(doc)
    assert (
        inst.graph.n == 691 and len(inst.graph.edges) == 949
    )  # README: 949 undirected simple edges
    # projected lon/lat: the city is a few km across, not fractions of a degree
    span = inst.graph.xy.max(axis=0) - inst.graph.xy.min(axis=0)
    assert 1000 < span.max() < 10000
    # lengths from the file's `length` attribute (71.6 km in total per the README, minus parallels)
    assert 40.0 < inst.graph.lengths.sum() / 1000 < 71.7
    json.dumps(evaluate_drones(inst, {"sites": [inst.graph.node_ids[0]]}).metrics)


@pytest.mark.unit
def test_projected_graphml_is_not_taken_for_degrees():
    # Campolide's crs is UTM with a WGS84 datum: coordinates are metres already
    inst = load_instance("kdd-campolide")
    span = inst.graph.xy.max(axis=0) - inst.graph.xy.min(axis=0)
    assert 1500 < span.min() and span.max() < 2500
    assert 3.0 < inst.graph.bbox_area_km2 < 5.0
