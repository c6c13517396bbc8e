"""The generic sparse coverage machinery: models, both exact backends, greedy, bounds."""

import itertools
import math

import numpy as np
import pytest
import scipy.sparse as sp

from mobopt.core.results import Status, Stop
from mobopt.models.coverage import build_max_cover, build_partial_cover, coverage_data
from mobopt.solvers.coverage import (
    greedy_max_cover,
    greedy_partial_cover,
    lp_bound_max_cover,
    random_max_cover,
    solve_max_cover,
    solve_partial_cover,
    submodular_bound,
)

BACKENDS = ("pyomo", "highspy")


# ------------------------------------------------------------------------------------ helpers


def random_instance(
    rng, n_sites, n_points, density, *, conflict_p=0.0, eligible_p=1.0, integer=True
):
    a = sp.csr_array((rng.random((n_sites, n_points)) < density).astype(float))
    w = rng.integers(0, 5, n_points).astype(float) if integer else rng.random(n_points)
    c = np.triu(rng.random((n_sites, n_sites)) < conflict_p, 1)
    c = sp.csr_array(c | c.T) if conflict_p > 0 else None
    elig = rng.random(n_sites) < eligible_p
    return a, w, c, elig


def feasible_sets(n, conflicts, eligible, max_size):
    dense = conflicts.toarray() if conflicts is not None else np.zeros((n, n), dtype=bool)
    for r in range(max_size + 1):
        for s in itertools.combinations(range(n), r):
            if not all(eligible[v] for v in s):
                continue
            if any(dense[u, v] for u, v in itertools.combinations(s, 2)):
                continue
            yield list(s)


def covered_weight(a, w, sites):
    dense = a if isinstance(a, np.ndarray) else a.toarray() > 0
    return float(w[dense[list(sites)].any(axis=0)].sum()) if len(sites) else 0.0


def brute_max_cover(a, w, k, conflicts, eligible):
    dense = a.toarray() > 0
    return max(
        covered_weight(dense, w, s) for s in feasible_sets(a.shape[0], conflicts, eligible, k)
    )


def brute_partial_cover(a, w, gamma, costs, conflicts, eligible):
    best = None
    total = w.sum()
    dense = a.toarray() > 0
    for s in feasible_sets(a.shape[0], conflicts, eligible, a.shape[0]):
        if gamma >= 1:
            cov = dense[s].any(axis=0)
            ok = bool(np.all(cov | (w == 0)))
        else:
            ok = covered_weight(dense, w, s) >= gamma * total - 1e-9
        if ok:
            c = float(costs[s].sum()) if s else 0.0
            best = c if best is None else min(best, c)
    return best


def conflicted_star():
    """Site 0 (weight 10) conflicts with sites 1 and 2 (9.9 each), which are compatible."""
    a = sp.csr_array(np.eye(3))
    w = np.array([10.0, 9.9, 9.9])
    c = sp.csr_array(np.array([[0, 1, 1], [1, 0, 0], [1, 0, 0]], dtype=bool))
    return a, w, c


# ------------------------------------------------------------------------------------ greedy


@pytest.mark.unit
def test_lazy_greedy_equals_plain_greedy_including_ties():
    rng = np.random.default_rng(7)
    checked = 0
    for trial in range(40):
        n, m = int(rng.integers(5, 120)), int(rng.integers(5, 300))
        a, w, c, elig = random_instance(
            rng,
            n,
            m,
            float(rng.uniform(0.02, 0.3)),
            conflict_p=0.05 if trial % 3 else 0.0,
            eligible_p=0.85,
            integer=trial % 2 == 0,
        )  # small integers: many ties
        k = int(rng.integers(1, 25))
        costs = rng.integers(0, 4, n).astype(float)
        for variant in ("corrected", "thesis"):
            assert greedy_max_cover(
                a, w, k, conflicts=c, eligible=elig, variant=variant
            ) == greedy_max_cover(a, w, k, conflicts=c, eligible=elig, variant=variant, lazy=True)
            for gamma in (0.7, 1.0):
                assert greedy_partial_cover(
                    a, w, gamma, costs=costs, conflicts=c, eligible=elig, variant=variant
                ) == greedy_partial_cover(
                    a, w, gamma, costs=costs, conflicts=c, eligible=elig, variant=variant, lazy=True
                )
            checked += 1
    assert checked == 80


@pytest.mark.unit
def test_greedy_ties_go_to_lowest_index():
    a = sp.csr_array(np.array([[1, 1, 0, 0], [0, 0, 1, 1], [1, 1, 0, 0]], dtype=float))
    for lazy in (False, True):
        sites, value = greedy_max_cover(a, np.ones(4), 1, lazy=lazy)
        assert sites == [0] and value == 2.0
        sites, value = greedy_max_cover(a, np.ones(4), 3, lazy=lazy)
        assert sites == [0, 1, 2] and value == 4.0  # the zero-gain third pick still fills k


@pytest.mark.unit
def test_conflict_star_greedy_gets_10_optimum_19_8():
    a, w, c = conflicted_star()
    for lazy in (False, True):
        sites, value = greedy_max_cover(a, w, 2, conflicts=c, lazy=lazy)
        assert sites == [0] and value == pytest.approx(10.0)
    opt = brute_max_cover(a, w, 2, c, np.ones(3, bool))
    assert opt == pytest.approx(19.8)
    # the greedy ratio is far below 1 - 1/e: no constant guarantee with conflicts
    assert value / opt < 1 - 1 / math.e


@pytest.mark.unit
def test_thesis_counter_spends_budget_on_rejected_picks():
    # site 0 (weight 10) conflicts with site 1 (weight 9); site 2 weighs 5.
    a = sp.csr_array(np.eye(3))
    w = np.array([10.0, 9.0, 5.0])
    c = sp.csr_array(np.array([[0, 1, 0], [1, 0, 0], [0, 0, 0]], dtype=bool))
    for lazy in (False, True):
        thesis, tv = greedy_max_cover(a, w, 2, conflicts=c, variant="thesis", lazy=lazy)
        fixed, fv = greedy_max_cover(a, w, 2, conflicts=c, lazy=lazy)
        assert thesis == [0] and tv == 10.0  # pick 2 was site 1, rejected, counter spent
        assert fixed == [0, 2] and fv == 15.0
        # Algorithm 2: an ineligible best site is picked, rejected and spends the counter too
        thesis, tv = greedy_max_cover(
            a, w, 2, eligible=np.array([False, True, True]), variant="thesis", lazy=lazy
        )
        fixed, fv = greedy_max_cover(a, w, 2, eligible=np.array([False, True, True]), lazy=lazy)
        assert thesis == [1] and tv == 9.0
        assert fixed == [1, 2] and fv == 14.0


@pytest.mark.unit
def test_partial_cover_greedy_reports_unreachable_target():
    a = sp.csr_array(np.array([[1, 1, 0], [0, 1, 1]], dtype=float))
    c = sp.csr_array(np.array([[0, 1], [1, 0]], dtype=bool))
    for variant in ("corrected", "thesis"):
        sites, cost, reached = greedy_partial_cover(
            a, np.ones(3), 1.0, conflicts=c, variant=variant
        )
        assert not reached and sites == [0] and cost == 1.0
    sites, cost, reached = greedy_partial_cover(a, np.ones(3), 2 / 3)
    assert reached and sites == [0]


@pytest.mark.unit
def test_chvatal_ratio_rule_and_harmonic_guarantee():
    # one expensive set covering everything vs three cheap singletons
    a = sp.csr_array(np.array([[1, 1, 1], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float))
    sites, cost, reached = greedy_partial_cover(a, np.ones(3), 1.0, costs=np.array([2.5, 1, 1, 1]))
    assert reached and sites == [0] and cost == 2.5  # ratio 3/2.5 = 1.2 beats 1/1
    sites, cost, reached = greedy_partial_cover(a, np.ones(3), 1.0, costs=np.array([3.5, 1, 1, 1]))
    assert sites == [1, 2, 3] and cost == 3.0
    rng = np.random.default_rng(3)
    for _ in range(25):
        a, w, _, _ = random_instance(rng, 9, 8, 0.35)
        w = np.ones(8)
        costs = rng.integers(1, 6, 9).astype(float)
        opt = brute_partial_cover(a, w, 1.0, costs, None, np.ones(9, bool))
        if opt is None:
            continue
        _, cost, reached = greedy_partial_cover(a, w, 1.0, costs=costs)
        d = int(np.diff(a.indptr).max())
        assert reached and opt - 1e-9 <= cost <= sum(1 / i for i in range(1, d + 1)) * opt + 1e-9


@pytest.mark.unit
def test_greedy_guarantee_and_submodular_bound_without_conflicts():
    rng = np.random.default_rng(11)
    for _ in range(25):
        a, w, _, elig = random_instance(rng, 9, 14, 0.25, eligible_p=0.8, integer=False)
        k = int(rng.integers(1, 4))
        opt = brute_max_cover(a, w, k, None, elig)
        sites, value = greedy_max_cover(a, w, k, eligible=elig)
        assert (1 - 1 / math.e) * opt - 1e-9 <= value <= opt + 1e-9
        assert submodular_bound(a, w, sites, k, eligible=elig) >= opt - 1e-9
        assert submodular_bound(a, w, [], k, eligible=elig) >= opt - 1e-9


@pytest.mark.unit
def test_random_placement_is_feasible_and_seeded():
    rng = np.random.default_rng(5)
    a, w, c, elig = random_instance(rng, 40, 60, 0.1, conflict_p=0.2, eligible_p=0.7)
    s1, v1 = random_max_cover(a, w, 6, conflicts=c, eligible=elig, seed=3)
    s2, v2 = random_max_cover(a, w, 6, conflicts=c, eligible=elig, seed=3)
    assert s1 == s2 and v1 == v2 and len(s1) <= 6
    assert all(elig[v] for v in s1)
    dense = c.toarray()
    assert not any(dense[u, v] for u, v in itertools.combinations(s1, 2))
    assert v1 == pytest.approx(covered_weight(a, w, s1))


@pytest.mark.unit
def test_docstring_examples():
    import doctest
    import importlib

    attempted = failed = 0  # the package's parts (the examples live where the functions are)
    for part in ("common", "greedy", "lagrangian", "build", "reduction"):
        mod = importlib.import_module(f"mobopt.solvers.coverage.{part}")
        res = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
        attempted, failed = attempted + res.attempted, failed + res.failed
    assert attempted >= 4 and failed == 0


@pytest.mark.unit
def test_bad_input_raises_value_error():
    a = sp.csr_array(np.eye(3))
    with pytest.raises(ValueError, match="weights must have shape"):
        greedy_max_cover(a, np.ones(4), 1)
    with pytest.raises(ValueError, match="weights must be >= 0"):
        greedy_max_cover(a, -np.ones(3), 1)
    with pytest.raises(ValueError, match="conflicts must have shape"):
        greedy_max_cover(a, np.ones(3), 1, conflicts=sp.csr_array((2, 2)))
    with pytest.raises(ValueError, match="variant"):
        greedy_max_cover(a, np.ones(3), 1, variant="literal")
    with pytest.raises(ValueError, match="gamma"):
        greedy_partial_cover(a, np.ones(3), 1.5)
    with pytest.raises(ValueError, match="backend"):
        solve_max_cover(a, np.ones(3), 1, backend="gurobi")


# ------------------------------------------------------------------------------------ models


@pytest.mark.solver  # no solver run, but building Pyomo models (and importing Pyomo) takes > 1 s
def test_model_drops_useless_points_and_names_its_parts():
    # point 2 has zero weight, point 3 is covered only by the ineligible site 2
    a = sp.csr_array(np.array([[1, 1, 1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float))
    w = np.array([1.0, 2.0, 0.0, 5.0])
    c = sp.csr_array(np.array([[0, 1, 0], [1, 0, 0], [0, 0, 0]], dtype=bool))
    q = sp.csr_array(np.array([[1, 1, 0]], dtype=bool))
    m = build_max_cover(a, w, 2, conflicts=c, cliques=q, eligible=np.array([True, True, False]))
    assert sorted(m.W) == [0, 1] and sorted(m.y) == [0, 1]
    assert m.z[2].fixed and m.z[2].value == 0
    assert len(m.clique) == 1 and len(m.conflict) == 0  # the pair is implied by the clique row
    m2 = build_max_cover(a, w, 2, conflicts=c, cliques=q, prune_conflicts=False)
    assert len(m2.conflict) == 1
    for name in ("cover", "budget", "conflict", "clique", "value"):
        assert hasattr(m, name)
    p = build_partial_cover(a, w, 0.5, conflicts=c)
    for name in ("cover", "target", "conflict", "clique", "value"):
        assert hasattr(p, name)
    p1 = build_partial_cover(a, w, 1.0)
    assert len(p1.y) == 0 and len(p1.cover) == 3  # plain cover rows for the weighted points
    with pytest.raises(ValueError, match="no eligible site covers it"):
        build_partial_cover(a, w, 1.0, eligible=np.array([True, True, False]))


@pytest.mark.unit
def test_coverage_data_normalises():
    a = sp.coo_array(
        (np.array([3.0, 1.0, 1.0]), (np.array([0, 0, 1]), np.array([1, 1, 0]))), shape=(2, 2)
    )
    d = coverage_data(a, [1.0, 2.0], conflicts=np.array([[1, 1], [0, 0]]))
    assert d.coverage.toarray().tolist() == [[0.0, 1.0], [1.0, 0.0]]
    assert d.conflicts.toarray().tolist() == [[False, True], [True, False]]
    assert d.conflict_pairs().tolist() == [[0, 1]]


# ------------------------------------------------------------------------------------ exact


@pytest.mark.solver
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("reduction", ["none", "lagrangian"])
def test_max_cover_matches_brute_force(backend, reduction):
    rng = np.random.default_rng(2024)
    for _trial in range(12):
        n, m = int(rng.integers(3, 9)), int(rng.integers(3, 12))
        a, w, c, elig = random_instance(rng, n, m, 0.35, conflict_p=0.25, eligible_p=0.85)
        k = int(rng.integers(1, 4))
        opt = brute_max_cover(a, w, k, c, elig)
        out = solve_max_cover(
            a, w, k, conflicts=c, eligible=elig, backend=backend, reduction=reduction
        )
        assert out.status == Status.OPTIMAL
        # the reduction may prove optimality without a MIP (backend "lagrangian")
        assert out.backend in ((backend,) if reduction == "none" else (backend, "lagrangian"))
        assert out.objective == pytest.approx(opt, abs=1e-9)
        assert (
            opt - 1e-9 <= out.bound <= opt + 1e-6 * max(1.0, opt)
        )  # "optimal": a gap of at most 1e-6
        assert covered_weight(a, w, out.sites) == pytest.approx(opt, abs=1e-9)
        assert len(out.sites) <= k and all(elig[v] for v in out.sites)
        _, gv = greedy_max_cover(a, w, k, conflicts=c, eligible=elig)
        assert gv <= out.objective + 1e-9


@pytest.mark.solver
@pytest.mark.parametrize("backend", BACKENDS)
def test_partial_cover_matches_brute_force(backend):
    rng = np.random.default_rng(99)
    seen_infeasible = 0
    for trial in range(12):
        n, m = int(rng.integers(3, 8)), int(rng.integers(3, 10))
        a, w, c, elig = random_instance(rng, n, m, 0.4, conflict_p=0.2, eligible_p=0.9)
        gamma = (0.5, 0.8, 1.0)[trial % 3]
        costs = rng.integers(1, 5, n).astype(float)
        opt = brute_partial_cover(a, w, gamma, costs, c, elig)
        out = solve_partial_cover(
            a, w, gamma, costs=costs, conflicts=c, eligible=elig, backend=backend
        )
        if opt is None:
            assert out.status == Status.INFEASIBLE and out.sites == [] and out.objective is None
            seen_infeasible += 1
            continue
        assert out.status == Status.OPTIMAL
        assert out.objective == pytest.approx(opt, abs=1e-9)
        sites, gcost, reached = greedy_partial_cover(
            a, w, gamma, costs=costs, conflicts=c, eligible=elig
        )
        if reached:
            assert gcost >= out.objective - 1e-9
    assert seen_infeasible >= 1


@pytest.mark.solver
def test_backends_agree_on_shared_instances():
    rng = np.random.default_rng(8)
    a, w, c, elig = random_instance(
        rng, 80, 250, 0.04, conflict_p=0.03, eligible_p=0.9, integer=False
    )
    for objective, exactly_k in (("coverage", False), ("coverage", True), ("thesis-literal", True)):
        outs = [
            solve_max_cover(
                a,
                w,
                6,
                conflicts=c,
                eligible=elig,
                objective=objective,
                exactly_k=exactly_k,
                backend=b,
            )
            for b in BACKENDS
        ]
        assert [o.status for o in outs] == [Status.OPTIMAL, Status.OPTIMAL]
        assert outs[0].objective == pytest.approx(outs[1].objective, rel=1e-9)
    costs = rng.integers(1, 10, 80).astype(float)
    for gamma in (0.5, 0.65):
        outs = [
            solve_partial_cover(a, w, gamma, costs=costs, conflicts=c, backend=b) for b in BACKENDS
        ]
        assert [o.status for o in outs] == [Status.OPTIMAL, Status.OPTIMAL]
        assert outs[0].objective == pytest.approx(outs[1].objective)
    full = np.flatnonzero(np.diff(sp.csc_array(a).indptr) > 0)  # rows that some site covers
    outs = [solve_partial_cover(a[:, full], w[full], 1.0, costs=costs, backend=b) for b in BACKENDS]
    assert [o.status for o in outs] == [Status.OPTIMAL, Status.OPTIMAL]
    assert outs[0].objective == pytest.approx(outs[1].objective)


@pytest.mark.solver
@pytest.mark.parametrize("backend", BACKENDS)
def test_cliques_give_the_same_optimum(backend):
    # a 6 x 6 grid: sites cover their 4-neighbourhood; conflicts within Manhattan distance 2;
    # cliques = the sites within distance 1 of each point (pairwise within distance 2)
    n = 6
    r, cc = np.divmod(np.arange(n * n), n)
    dist = np.abs(r[:, None] - r[None, :]) + np.abs(cc[:, None] - cc[None, :])
    a = sp.csr_array((dist <= 1).astype(float))
    conf = sp.csr_array((dist <= 2) & (dist > 0))
    cliques = sp.csr_array(dist <= 1)
    w = np.random.default_rng(1).integers(1, 9, n * n).astype(float)
    plain = solve_max_cover(a, w, 5, conflicts=conf, backend=backend, reduction="none")
    tight = solve_max_cover(
        a, w, 5, conflicts=conf, cliques=cliques, backend=backend, reduction="none"
    )
    assert plain.status == tight.status == Status.OPTIMAL
    assert plain.objective == pytest.approx(tight.objective)
    dense = conf.toarray()
    assert not any(dense[u, v] for u, v in itertools.combinations(tight.sites, 2))


@pytest.mark.solver
@pytest.mark.parametrize("backend", BACKENDS)
def test_conflict_star_exact_is_19_8(backend):
    a, w, c = conflicted_star()
    out = solve_max_cover(a, w, 2, conflicts=c, backend=backend, reduction="none")
    assert (
        out.status == Status.OPTIMAL
        and out.sites == [1, 2]
        and out.objective == pytest.approx(19.8)
    )


@pytest.mark.solver
@pytest.mark.parametrize("backend", BACKENDS)
def test_infeasible_cases_are_reported(backend):
    a = sp.csr_array(np.array([[1, 1, 0], [0, 1, 1]], dtype=float))
    c = sp.csr_array(np.array([[0, 1], [1, 0]], dtype=bool))
    # conflicts make full cover impossible: the MIP proves it
    out = solve_partial_cover(a, np.ones(3), 1.0, conflicts=c, backend=backend)
    assert out.status == Status.INFEASIBLE and out.backend == backend
    # eligibility makes it impossible: answered before building a model
    out = solve_partial_cover(a, np.ones(3), 0.9, eligible=np.array([True, False]), backend=backend)
    assert (
        out.status == Status.INFEASIBLE and out.backend == "presolve" and "2/3" not in out.message
    )
    assert "0.666667" in out.message
    # exactly k with too few compatible sites
    out = solve_max_cover(
        a, np.ones(3), 2, conflicts=c, exactly_k=True, backend=backend, reduction="none"
    )
    assert out.status == Status.INFEASIBLE
    # without exactly_k it is always feasible
    out = solve_max_cover(a, np.ones(3), 2, conflicts=c, backend=backend, reduction="none")
    assert out.status == Status.OPTIMAL and out.objective == 2.0


@pytest.mark.solver
@pytest.mark.parametrize("backend", BACKENDS)
def test_tiny_time_limit_returns_incumbent_and_bound(backend):
    rng = np.random.default_rng(4)
    # unit weights, small overlapping columns: a hard max cover (OR-Library-like)
    a, _, _, _ = random_instance(rng, 1500, 300, 0.013)
    w = np.ones(300)
    out = solve_max_cover(a, w, 25, backend=backend, reduction="none", time_limit=1.0)
    assert out.stop == Stop.TIME_LIMIT and out.status == Status.FEASIBLE
    assert out.bound is not None and out.bound >= out.objective - 1e-9
    assert out.objective == pytest.approx(covered_weight(a, w, out.sites))


@pytest.mark.solver
def test_lp_bound_is_valid_and_tight_without_conflicts():
    rng = np.random.default_rng(12)
    for trial in range(6):
        a, w, c, elig = random_instance(
            rng, 9, 14, 0.3, conflict_p=0.2 if trial % 2 else 0.0, eligible_p=0.9, integer=False
        )
        opt = brute_max_cover(a, w, 3, c, elig)
        d = lp_bound_max_cover(a, w, 3, conflicts=c, eligible=elig, details=True)
        assert d["bound"] >= opt - 1e-9
        assert d["bound"] == pytest.approx(d["lp_objective"], rel=1e-5, abs=1e-6)


@pytest.mark.slow
def test_lazy_greedy_identical_at_one_million_points():
    rng = np.random.default_rng(0)
    n, m, per = 20_000, 1_000_000, 50
    cols = rng.integers(0, m, size=(n, per))
    a = sp.csr_array(
        (np.ones(cols.size), (np.repeat(np.arange(n), per), cols.ravel())), shape=(n, m)
    )
    w = rng.random(m)
    assert greedy_max_cover(a, w, 40, lazy=True) == greedy_max_cover(a, w, 40)
