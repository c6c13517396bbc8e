"""Drone speed work: the vectorised bounded Dijkstra and clique dedup equal the previous
implementations, and the benchmark script runs end to end on a small grid."""

import networkx as nx
import numpy as np
import pytest

from dijkstra_oracle import heap_bounded_distances
from mobopt.instances.drone_generators import grid_graph, random_geometric_graph, street_graph
from mobopt.instances.drones import DroneInstance, _first_distinct_rows
from mobopt.instances.streets import DIST_TOL, StreetGraph, bounded_distances


def reference_distinct_rows(m):
    """The dict-of-bytes loop ``_first_distinct_rows`` replaced."""
    keys, uniq = set(), []
    for i in range(m.shape[0]):
        key = m.indices[m.indptr[i] : m.indptr[i + 1]].tobytes()
        if key not in keys:
            keys.add(key)
            uniq.append(i)
    return np.asarray(uniq, dtype=np.int64)


def graph_of(ids, xy, edges, lengths, ue=None):
    ue = np.zeros(len(ids)) if ue is None else ue
    return StreetGraph.build(
        ids, xy, [(int(a), int(b), float(ln)) for (a, b), ln in zip(edges, lengths)], ue
    )


def assert_same(a, b):
    for x, y in zip(a, b):
        assert x.dtype == y.dtype and x.shape == y.shape
        np.testing.assert_array_equal(x, y)


@pytest.mark.unit
@pytest.mark.parametrize("seed", range(6))
def test_bounded_distances_identical_to_heap_dijkstra(seed):
    rng = np.random.default_rng(seed)
    ids, xy, edges, lengths = random_geometric_graph(250, 500.0, 60.0, seed=seed)
    if seed % 2:  # integer lengths: many exact ties, paths of equal length through different nodes
        lengths = np.round(lengths / 10.0) * 10.0 + 10.0
    g = graph_of(ids, xy, edges, lengths)
    for cutoff in (0.0, 30.0, 94.585, 250.0):
        assert_same(
            bounded_distances(g.adjacency, cutoff), heap_bounded_distances(g.adjacency, cutoff)
        )
        srcs = [int(s) for s in rng.choice(g.n, 9)] + [
            3,
            3,
        ]  # repeated sources give repeated blocks
        assert_same(
            bounded_distances(g.adjacency, cutoff, srcs),
            heap_bounded_distances(g.adjacency, cutoff, srcs),
        )
    # the block size changes nothing
    assert_same(
        bounded_distances(g.adjacency, 120.0, chunk_pairs=7), bounded_distances(g.adjacency, 120.0)
    )


@pytest.mark.unit
def test_bounded_distances_match_networkx_on_a_real_street_graph():
    ids, xy, edges, lengths = street_graph("campolide")
    g = graph_of(ids, xy, edges, lengths)
    r, c, d = bounded_distances(g.adjacency, 320.0)
    assert_same((r, c, d), heap_bounded_distances(g.adjacency, 320.0))
    nxg = nx.Graph()
    nxg.add_nodes_from(range(g.n))
    nxg.add_weighted_edges_from(
        (int(a), int(b), float(ln)) for (a, b), ln in zip(g.edges, g.lengths)
    )
    limit = 320.0 * (1 + DIST_TOL) + DIST_TOL
    for s in range(0, g.n, 7):
        ref = nx.single_source_dijkstra_path_length(nxg, s, cutoff=limit)
        mine = dict(zip(c[r == s].tolist(), d[r == s].tolist()))
        assert mine.keys() == ref.keys()
        assert all(mine[v] == pytest.approx(ref[v], rel=1e-12, abs=1e-9) for v in ref)


@pytest.mark.unit
def test_bounded_distances_on_a_grid_and_empty_sources():
    ids, xy, edges, lengths = grid_graph(9, 11, 20.0)
    g = graph_of(ids, xy, edges, lengths)
    r, c, d = bounded_distances(g.adjacency, 94.585)
    # a ball of 4 hops in the grid's interior has 2*4*5 + 1 = 41 points
    assert np.bincount(r)[4 * 11 + 5] == 41
    assert_same((r, c, d), heap_bounded_distances(g.adjacency, 94.585))
    e = bounded_distances(g.adjacency, 94.585, [])
    assert all(x.size == 0 for x in e) and e[0].dtype == np.int64 and e[2].dtype == float


@pytest.mark.unit
def test_clique_rows_dedup_identical_to_the_loop():
    # a comb: teeth of short segments give many street points with identical beta/2 balls
    ids, xy, edges, lengths = [], [], [], []
    for i in range(30):
        ids.append(i)
        xy.append((10.0 * i, 0.0))
        if i:
            edges.append((i - 1, i))
            lengths.append(10.0 if i % 3 else 1.0)
    g = graph_of(ids, np.array(xy), np.array(edges), np.array(lengths), np.ones(30))
    inst = DroneInstance(
        problem="kdd", name="comb", graph=g, k=3, beta_m=24.0, coverage_radius_given_m=20.0
    )
    r, c, d = inst._pairs
    import scipy.sparse as sp

    keep = d <= 0.5 * inst.beta_m * (1 + DIST_TOL) + DIST_TOL
    m = sp.csr_array((np.ones(int(keep.sum()), dtype=bool), (r[keep], c[keep])), shape=(g.n, g.n))
    m = m[np.flatnonzero(np.diff(m.indptr) >= 3)]
    ref = reference_distinct_rows(m)
    assert ref.size < m.shape[0]  # the instance does have duplicate rows
    np.testing.assert_array_equal(_first_distinct_rows(m), ref)
    assert (inst.cliques != m[ref]).nnz == 0
    # random rows with repeats of varied lengths
    rng = np.random.default_rng(1)
    base = [np.sort(rng.choice(40, size=rng.integers(0, 6), replace=False)) for _ in range(25)]
    rows = [base[i] for i in rng.integers(0, 25, 200)]
    data = sp.csr_array(
        (
            np.ones(sum(map(len, rows)), dtype=bool),
            (np.repeat(np.arange(200), [len(x) for x in rows]), np.concatenate(rows)),
        ),
        shape=(200, 40),
    )
    np.testing.assert_array_equal(_first_distinct_rows(data), reference_distinct_rows(data))


@pytest.mark.solver
def test_speed_script_smoke_inline(tmp_path, monkeypatch):
    from benchmarks import drones_speed as ds

    # importing PuLP (through spopt) in this process makes OSQP 1.1 segfault in later tests;
    # the spopt peer is measured by the benchmark itself, in its own processes
    monkeypatch.setattr(
        ds, "_run_spopt", lambda *a, **k: {"skipped": "not run inline in the test process"}
    )

    out = tmp_path / "drones.md"
    out.write_text(
        "# title\n\nhand-written analysis\n\n" + ds.BEGIN + "\nold\n" + ds.END + "\n\ntail text\n"
    )
    rows = ds.run_cases(["smoke"], 1, inline=True, log=lambda *_: None)
    by = {r["label"]: r for r in rows}
    exact, exact0 = by["exact, beta = g_max"], by["exact, beta = 0"]
    assert (
        exact["status"] == exact0["status"] == "optimal"
        and exact["feasible"]
        and exact0["feasible"]
    )
    assert exact["evaluated_objective"] == pytest.approx(exact["objective"])
    assert exact0["objective"] >= exact["objective"] - 1e-9  # beta only removes placements
    spopt = by["spopt MCLP, CBC"]
    if not spopt.get("skipped"):
        assert spopt["objective"] == pytest.approx(
            exact0["objective"], rel=1e-9
        )  # same model as beta = 0
    lazy, plain = by["greedy-lazy"], by["greedy"]
    assert lazy["objective"] == plain["objective"] <= exact["objective"] + 1e-9
    assert (
        lazy["check"]["covered_weight"] == pytest.approx(lazy["objective"])
        and lazy["check"]["pairs_within_beta"] == 0
    )
    assert exact["objective"] <= lazy["lagrangian_bound"] + 1e-9 <= lazy["submodular_bound"] + 2e-9
    full = by["exact, beta = g_max, reduction = none"]
    assert full["status"] == "optimal" and full["feasible"] and full["reduction"] == "none"
    assert full["objective"] == pytest.approx(exact["objective"], rel=1e-9)
    assert exact["reduction"] == "lagrangian"
    assert exact["kept_sites"] < exact["n"]  # the fixing removed sites and still found the optimum
    prof = by["profile"]
    assert (
        prof["mip_objective"] == pytest.approx(exact["objective"])
        and prof["lp_ipx_objective"] >= exact["objective"] - 1e-6
    )
    block = ds.render(rows, ds.environment(), 1)
    ds.write_report(out, block)
    text = out.read_text()
    assert text.startswith("# title\n\nhand-written analysis") and text.rstrip().endswith(
        "tail text"
    )
    assert "old" not in text and "| exact, beta = 0 | 1 | optimal |" in text


@pytest.mark.solver
def test_speed_script_isolated_measurements_and_spopt_peer():
    from benchmarks import drones_speed as ds

    parts = [opts.get("label") for _, opts in ds.CASES["smoke"]["parts"]]
    row = ds.measure("smoke", parts.index("exact, beta = 0"), timeout=300)
    assert row.get("error") is None, row
    assert row["status"] == "optimal" and row["peak_rss_mb"] > 20 and row["cpu_s"] > 0
    # the peer runs in its own process (PuLP is never imported here); same model as beta = 0
    peer = ds.measure("smoke", parts.index("spopt MCLP, CBC"), timeout=300)
    assert peer.get("error") is None, peer
    if not peer.get("skipped"):
        assert peer["status"] == "Optimal"
        assert peer["objective"] == pytest.approx(row["objective"], rel=1e-9)
