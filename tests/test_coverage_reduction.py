"""Lagrangian bound, 1-swap local search and Lagrangian site fixing in the exact max cover."""

import itertools

import numpy as np
import pytest
import scipy.sparse as sp

from mobopt.core.results import Status
from mobopt.instances.drone_generators import grid_graph, random_geometric_graph, synthetic_ue
from mobopt.instances.drones import DroneInstance
from mobopt.instances.streets import StreetGraph
from mobopt.solvers import coverage as cov


def random_case(rng, n, m, density=0.3, conflict_p=0.0, eligible_p=1.0):
    a = sp.csr_array((rng.random((n, m)) < density).astype(float))
    w = rng.integers(0, 10, m).astype(float)
    c = None
    if conflict_p > 0:
        upper = np.triu(rng.random((n, n)) < conflict_p, 1)
        c = sp.csr_array(upper | upper.T)
    elig = rng.random(n) < eligible_p if eligible_p < 1 else None
    return a, w, c, elig


def value(a, w, sites):
    if not len(sites):
        return 0.0
    return float(w[np.asarray(a[list(sites)].sum(axis=0)).ravel() > 0].sum())


def placements(n, k, conflicts, eligible, exactly_k=False):
    sites = range(n) if eligible is None else np.flatnonzero(eligible)
    for r in range(k + 1):
        if exactly_k and r != k:
            continue
        for t in itertools.combinations(sites, r):
            if conflicts is not None and any(
                conflicts[u, v] for u, v in itertools.combinations(t, 2)
            ):
                continue
            yield t


def brute(a, w, k, conflicts=None, eligible=None, exactly_k=False):
    vals = [value(a, w, t) for t in placements(a.shape[0], k, conflicts, eligible, exactly_k)]
    return max(vals) if vals else None


def clique_rows(n, conflicts, rng):
    """A few random cliques of the conflict graph (pairs and triangles), as 0/1 rows."""
    rows = []
    for u, v in zip(*sp.triu(conflicts, k=1).nonzero()):
        common = [x for x in range(n) if conflicts[u, x] and conflicts[v, x]]
        rows.append([u, v] + common[:1] if rng.random() < 0.5 else [u, v])
    if not rows:
        return None
    return sp.csr_array(
        (
            np.ones(sum(map(len, rows))),
            (np.repeat(np.arange(len(rows)), [len(r) for r in rows]), np.concatenate(rows)),
        ),
        shape=(len(rows), n),
    )


@pytest.mark.unit
@pytest.mark.parametrize("with_conflicts", [False, True])
def test_lagrangian_bound_starts_at_the_submodularity_bound_and_bounds_every_site(with_conflicts):
    rng = np.random.default_rng(7 + with_conflicts)
    for _ in range(15):
        a, w, c, elig = random_case(
            rng, 8, 14, conflict_p=0.3 if with_conflicts else 0.0, eligible_p=0.8
        )
        q = clique_rows(8, c, rng) if c is not None else None
        k = int(rng.integers(1, 4))
        sites, val = cov.greedy_max_cover(a, w, k, conflicts=c, eligible=elig, lazy=True)
        lag = cov.lagrangian_bound(
            a, w, k, sites, eligible=elig, conflicts=c, cliques=q, lower=val, primal=True
        )
        assert lag.start == pytest.approx(cov.submodular_bound(a, w, sites, k, eligible=elig))
        opt = brute(a, w, k, c, elig)
        assert val <= lag.value + 1e-9 <= opt + 2e-9 <= lag.bound + 3e-9 <= lag.start + 4e-9
        # the Lagrangian heuristic's placement is feasible and has the value it claims
        assert len(lag.sites) <= k and lag.value == pytest.approx(value(a, w, lag.sites))
        assert all(elig is None or elig[v] for v in lag.sites)
        assert c is None or not any(c[u, v] for u, v in itertools.combinations(lag.sites, 2))
        # U_v bounds every feasible placement that contains v; ineligible sites get -inf
        for v in range(a.shape[0]):
            if elig is not None and not elig[v]:
                assert lag.site_bound[v] == -np.inf
                continue
            with_v = [value(a, w, t) for t in placements(a.shape[0], k, c, elig) if v in t]
            assert max(with_v) <= lag.site_bound[v] + 1e-9
        assert lag.site_bound.max() == pytest.approx(lag.bound)


@pytest.mark.unit
def test_lagrangian_bound_is_deterministic_and_reaches_the_lp_value_on_a_disjoint_cover():
    # disjoint sites: the LP relaxation is integral, so the bound must come down to the optimum
    a = sp.csr_array(np.kron(np.eye(6), np.ones((1, 3))))
    w = np.arange(18, dtype=float)
    lag1 = cov.lagrangian_bound(a, w, 2, [0])
    lag2 = cov.lagrangian_bound(a, w, 2, [0])
    assert lag1.bound == lag2.bound and np.array_equal(lag1.pi, lag2.pi)
    opt = brute(a, w, 2)
    assert opt == pytest.approx(w[12:].sum())
    assert lag1.start > opt + 1.0  # the submodularity bound of a poor start is loose ...
    assert lag1.bound == pytest.approx(opt, rel=1e-6)  # ... the Lagrangian one is not


@pytest.mark.unit
def test_swap_local_search_improves_and_keeps_the_placement_feasible():
    rng = np.random.default_rng(11)
    improved = 0
    for _ in range(20):
        a, w, c, elig = random_case(rng, 10, 20, density=0.25, conflict_p=0.2, eligible_p=0.8)
        start = cov.random_max_cover(
            a, w, 3, conflicts=c, eligible=elig, seed=int(rng.integers(1 << 30))
        )[0]
        sites, val, swaps = cov.swap_local_search(a, w, start, conflicts=c, eligible=elig)
        assert len(sites) == len(start) and len(set(sites)) == len(sites)
        assert val == pytest.approx(value(a, w, sites)) and val >= value(a, w, start) - 1e-9
        assert all(elig is None or elig[v] for v in sites if v not in start)
        assert not any(c[u, v] for u, v in itertools.combinations(sites, 2))
        improved += swaps > 0
    assert improved > 0


@pytest.mark.solver
@pytest.mark.parametrize("exactly_k", [False, True])
def test_reduced_exact_matches_brute_force(exactly_k):
    rng = np.random.default_rng(5 + exactly_k)
    for trial in range(25):
        a, w, c, elig = random_case(
            rng,
            int(rng.integers(5, 11)),
            int(rng.integers(8, 25)),
            0.25,
            conflict_p=0.2 if trial % 2 else 0.0,
            eligible_p=0.8 if trial % 3 else 1.0,
        )
        k = int(rng.integers(1, 4))
        opt = brute(a, w, k, c, elig, exactly_k)
        out = cov.solve_max_cover(
            a, w, k, conflicts=c, eligible=elig, exactly_k=exactly_k, reduction="lagrangian"
        )
        if opt is None:
            assert out.status == Status.INFEASIBLE
            continue
        assert out.status == Status.OPTIMAL, (trial, out.message)
        assert out.objective == pytest.approx(opt, abs=1e-9) and out.bound >= opt - 1e-9
        assert value(a, w, out.sites) == pytest.approx(opt, abs=1e-9)
        assert len(out.sites) <= k and (not exactly_k or len(out.sites) == k)


def graph_of(ids, xy, edges, lengths, ue):
    return StreetGraph.build(
        ids, xy, [(int(a), int(b), float(ln)) for (a, b), ln in zip(edges, lengths)], ue
    )


def _grid_case(side=16, k=6, beta=45.0, seed=3):
    ids, xy, edges, lengths = grid_graph(side, side, 20.0)
    w = synthetic_ue(xy, seed=seed, hotspots=3)
    g = graph_of(ids, xy, edges, lengths, w)
    return DroneInstance(
        problem="kdd", name="grid", graph=g, k=k, beta_m=beta, coverage_radius_given_m=45.0
    )


@pytest.mark.solver
def test_site_fixing_keeps_the_optimum_and_removes_sites_on_a_street_grid():
    inst = _grid_case()
    w = inst.weights()
    full = cov.solve_max_cover(
        inst.coverage, w, inst.k, conflicts=inst.conflicts, cliques=inst.cliques, reduction="none"
    )
    red = cov.solve_max_cover(
        inst.coverage, w, inst.k, conflicts=inst.conflicts, cliques=inst.cliques
    )
    assert full.status == red.status == Status.OPTIMAL
    assert red.objective == pytest.approx(full.objective, rel=1e-9)
    assert red.params["reduction"] == "lagrangian" and full.params["reduction"] == "none"
    assert red.params["kept_sites"] < inst.graph.n
    assert red.params["incumbent_value"] <= red.objective + 1e-9
    assert red.objective <= red.params["lagrangian_bound"] + 1e-9


@pytest.mark.solver
@pytest.mark.parametrize("seed,k,beta", [(1, 4, 94.585), (2, 6, 60.0), (3, 3, 0.0)])
def test_exact_kdd_with_and_without_fixing_agree(seed, k, beta):
    import mobopt.solvers  # noqa: F401
    from mobopt.problems import REGISTRY

    ids, xy, edges, lengths = random_geometric_graph(120, 400.0, 55.0, seed=seed)
    w = synthetic_ue(xy, seed=seed, hotspots=3, spread=40.0)
    g = graph_of(ids, xy, edges, lengths, w)
    inst = DroneInstance(
        problem="kdd", name="rgg", graph=g, k=k, beta_m=beta, coverage_radius_given_m=70.0
    )
    exact = REGISTRY.method("kdd", "exact").func
    ref, red = exact(inst, reduction="none"), exact(inst)
    assert ref.status == red.status == Status.OPTIMAL
    assert red.objective == pytest.approx(ref.objective, rel=1e-9)
    assert red.metrics["reduction"] == "lagrangian" and ref.metrics["reduction"] == "none"
    assert red.bound >= ref.objective - 1e-9


@pytest.mark.solver
def test_a_stopped_reduced_solve_keeps_a_valid_bound():
    inst = _grid_case(side=20, k=10, beta=0.0, seed=9)
    w = inst.weights()
    opt = cov.solve_max_cover(inst.coverage, w, inst.k).objective
    out = cov.solve_max_cover(inst.coverage, w, inst.k, time_limit=1e-3)
    assert out.status in (Status.FEASIBLE, Status.OPTIMAL)
    assert out.objective <= opt + 1e-9 <= out.bound + 2e-9
    # the subgradient shares the time limit: nothing is left for it here
    assert out.params["reduction"] == "lagrangian" and out.params["lagrangian_iterations"] == 0


@pytest.mark.solver
def test_heuristics_certify_with_the_lagrangian_bound():
    import mobopt.solvers  # noqa: F401
    from mobopt.problems import REGISTRY

    inst = _grid_case(side=18, k=8, beta=45.0, seed=4)
    greedy = REGISTRY.method("kdd", "greedy-lazy").func(inst)
    exact = REGISTRY.method("kdd", "exact").func(inst)
    sites = [inst.graph.index_of(s) for s in greedy.solution["sites"]]
    sub = cov.submodular_bound(inst.coverage, inst.weights(), sites, inst.k)
    assert greedy.objective <= exact.objective + 1e-9 <= greedy.bound + 2e-9 <= sub + 3e-9
    assert greedy.bound < sub  # tighter than the submodularity bound here
    plain = REGISTRY.method("kdd", "greedy-lazy").func(inst, certify=False)
    assert plain.bound is None and plain.objective == greedy.objective


@pytest.mark.unit
@pytest.mark.parametrize("with_conflicts", [False, True])
def test_decomposed_bound_bounds_the_optimum_and_its_placement_is_feasible(with_conflicts):
    rng = np.random.default_rng(31 + with_conflicts)
    for _ in range(8):
        a, w, c, elig = random_case(
            rng, 9, 16, density=0.2, conflict_p=0.25 if with_conflicts else 0.0, eligible_p=0.85
        )
        q = clique_rows(9, c, rng) if c is not None else None
        k = int(rng.integers(1, 4))
        sites, val = cov.greedy_max_cover(a, w, k, conflicts=c, eligible=elig, lazy=True)
        opt = brute(a, w, k, c, elig)
        for lam_min in (None, 2.0):
            dec = cov.decomposed_bound(
                a,
                w,
                k,
                sites,
                eligible=elig,
                conflicts=c,
                cliques=q,
                lam_min=lam_min,
                iterations=120,
            )
            assert dec.bound >= opt - 1e-9
            assert dec.lam >= dec.lam_min - 1e-12
            # its placement: feasible, at most k sites, the value it claims, never below the start
            p = dec.placement
            assert (
                len(p) <= k
                and dec.value == pytest.approx(value(a, w, p))
                and dec.value >= val - 1e-9
            )
            assert dec.value <= opt + 1e-9
            assert all(elig is None or elig[v] for v in p)
            assert c is None or not any(c[u, v] for u, v in itertools.combinations(p, 2))


@pytest.mark.unit
def test_lagrangian_bound_on_an_active_region_stays_a_bound():
    # only the multipliers around a few sites move: the bound (evaluated on everything) and
    # the site bounds U_v stay valid
    rng = np.random.default_rng(5)
    for _ in range(8):
        a, w, c, elig = random_case(rng, 10, 18, density=0.2, conflict_p=0.25, eligible_p=0.9)
        q = clique_rows(10, c, rng) if c is not None else None
        k = int(rng.integers(1, 4))
        sites, val = cov.greedy_max_cover(a, w, k, conflicts=c, eligible=elig, lazy=True)
        opt = brute(a, w, k, c, elig)
        full = cov.lagrangian_bound(
            a, w, k, sites, eligible=elig, conflicts=c, cliques=q, iterations=150
        )
        part = cov.lagrangian_bound(
            a, w, k, sites, eligible=elig, conflicts=c, cliques=q, iterations=150, active=2
        )
        for lag in (full, part):
            assert opt <= lag.bound + 1e-9 <= lag.start + 2e-9
            for t in placements(10, k, c, elig):
                for v in t:
                    assert value(a, w, t) <= lag.site_bound[v] + 1e-9


def _swap_reference(a, w, sites, conflicts, eligible):
    """The plain best-improvement 1-swap search (every gain recomputed for every chosen site)."""
    data = cov.coverage_data(a, w, conflicts=conflicts, eligible=eligible)
    ea, w = data.eligible_coverage, data.weights
    S = [int(v) for v in sites]
    count = np.zeros(data.n_points, dtype=np.int64)
    blocked = np.zeros(data.n_sites, dtype=np.int64)
    conf = data.conflicts

    def clash(v):
        return (
            np.zeros(0, np.int64)
            if conf is None
            else conf.indices[conf.indptr[v] : conf.indptr[v + 1]]
        )

    def pts(v):
        return data.coverage.indices[data.coverage.indptr[v] : data.coverage.indptr[v + 1]]

    for v in S:
        count[pts(v)] += 1
        blocked[clash(v)] += 1
    swaps = 0
    for _ in range(10):
        improved = False
        for i, s in enumerate(list(S)):
            count[pts(s)] -= 1
            blocked[clash(s)] -= 1
            residual = np.where(count == 0, w, 0.0)
            gains = ea @ residual
            loss = float(residual[pts(s)].sum())
            gains[(blocked > 0) | ~data.eligible] = -np.inf
            gains[S] = -np.inf
            v = int(np.argmax(gains))
            if gains[v] > loss + 1e-12 * max(1.0, loss):
                S[i], swaps, improved = v, swaps + 1, True
            count[pts(S[i])] += 1
            blocked[clash(S[i])] += 1
        if not improved:
            break
    return S, float(w[count > 0].sum()), swaps


@pytest.mark.unit
def test_incremental_swap_search_equals_the_plain_one():
    rng = np.random.default_rng(17)
    for trial in range(60):
        n, m = int(rng.integers(6, 40)), int(rng.integers(6, 60))
        a, w, c, elig = random_case(
            rng,
            n,
            m,
            density=float(rng.uniform(0.05, 0.3)),
            conflict_p=float(rng.uniform(0.0, 0.2)),
            eligible_p=0.9,
        )
        k = int(rng.integers(1, 6))
        start, _ = cov.random_max_cover(a, w, k, conflicts=c, eligible=elig, seed=trial)
        assert cov.swap_local_search(a, w, start, conflicts=c, eligible=elig) == _swap_reference(
            a, w, start, c, elig
        )


@pytest.mark.unit
def test_decomposed_site_bounds_bound_every_placement_that_contains_the_site():
    rng = np.random.default_rng(41)
    for _ in range(8):
        a, w, c, elig = random_case(rng, 9, 16, density=0.2, conflict_p=0.25, eligible_p=0.85)
        q = clique_rows(9, c, rng) if c is not None else None
        k = int(rng.integers(1, 4))
        sites, _ = cov.greedy_max_cover(a, w, k, conflicts=c, eligible=elig, lazy=True)
        for lam_min in (None, 2.0):
            dec = cov.decomposed_bound(
                a,
                w,
                k,
                sites,
                eligible=elig,
                conflicts=c,
                cliques=q,
                lam_min=lam_min,
                iterations=120,
            )
            assert np.all(dec.site_bound <= dec.bound + 1e-9)
            for t in placements(9, k, c, elig):
                for v in t:
                    assert value(a, w, t) <= dec.site_bound[v] + 1e-9
            if elig is not None:
                assert np.all(np.isneginf(dec.site_bound[~elig]))
