"""ATSP: reader/writer, YAML, evaluator, generator, heuristics (no exact solver here)."""

import itertools
import math
import subprocess
import sys

import numpy as np
import pytest

from atsp_brute import brute_force
from mobopt import api
from mobopt.core.errors import InstanceError
from mobopt.instances.atsp import (
    AtspInstance,
    evaluate_atsp,
    format_tsplib,
    generate_atsp,
    parse_tsplib,
    read_tsplib,
    tour_length,
    write_tsplib,
)
from mobopt.problems import instance_from_dict, instance_to_dict
from mobopt.solvers import atsp as S
from shared_data import SHARED_DATA

DATA = SHARED_DATA / "tsplib_atsp"
OPTIMA = {
    "br17": 39,
    "ftv33": 1286,
    "ftv35": 1473,
    "ftv38": 1530,
    "p43": 5620,
    "ftv44": 1613,
    "ftv47": 1776,
    "ry48p": 14422,
    "ft53": 6905,
    "ftv55": 1608,
    "ftv64": 1839,
    "ftv70": 1950,
}
DIAGONALS = {"br17": 9999, "ft53": 9999999, "ry48p": 9999999, "p43": 0, "ftv33": 100000000}

needs_data = pytest.mark.skipif(not DATA.is_dir(), reason=f"reference data folder {DATA} is absent")


def random_matrix(n, seed, low=0, high=100):
    rng = np.random.default_rng(seed)
    c = rng.integers(low, high + 1, size=(n, n)).astype(float)
    np.fill_diagonal(c, 0)
    return c


def inst_of(c, name="m"):
    return AtspInstance(c, name=name)


# ----------------------------------------------------------------------------- reader


@pytest.mark.unit
@needs_data
@pytest.mark.parametrize("name", sorted(OPTIMA))
def test_reader_reads_every_reference_file(name):
    inst = read_tsplib(DATA / f"{name}.atsp")
    assert inst.name == name
    text = (DATA / f"{name}.atsp").read_text()
    dim = int(next(l for l in text.splitlines() if l.startswith("DIMENSION")).split(":")[1])
    assert inst.n == dim
    assert np.all(np.diag(inst.cost) == 0)
    # the stream of numbers is the matrix row by row: check one off-diagonal entry by hand
    nums = text.split("EDGE_WEIGHT_SECTION")[1].split("EOF")[0].split()
    assert len(nums) == dim * dim
    assert inst.cost[1, 0] == float(nums[dim])
    assert inst.cost[dim - 1, dim - 2] == float(nums[dim * dim - 2])
    if name in DIAGONALS:
        assert float(nums[0]) == DIAGONALS[name]  # the diagonal really holds that; it is ignored


@pytest.mark.unit
@needs_data
def test_triangle_inequality_flags_match_the_data_readme():
    for name in OPTIMA:
        inst = read_tsplib(DATA / f"{name}.atsp")
        expected = name.startswith("ftv") or name == "ft53"
        assert inst.satisfies_triangle_inequality == expected, name


@pytest.mark.unit
def test_diagonal_ignored_whatever_it_holds():
    base = "NAME: t\nTYPE: ATSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
    a = parse_tsplib(base + "EDGE_WEIGHT_SECTION\n 9999 1 2\n 3 -5 4\n 5 6 nan\nEOF\n")
    b = parse_tsplib(base + "EDGE_WEIGHT_SECTION\n0 1 2 3 0 4 5 6 0\nEOF\n")
    assert np.array_equal(a.cost, b.cost)
    assert tour_length(a.cost, [0, 1, 2]) == 1 + 4 + 5


@pytest.mark.unit
def test_writer_round_trip_with_coordinates(tmp_path):
    doc = generate_atsp(seed=4, n=7, family="wind", integer=False)
    inst = instance_from_dict(doc)
    path = tmp_path / "w.atsp"
    write_tsplib(inst, path, diagonal=9999999)
    back = read_tsplib(path)
    assert back.n == 7 and back.name == inst.name
    assert np.allclose(back.cost, inst.cost, rtol=0, atol=0)
    assert np.allclose(back.coordinates, inst.coordinates)
    assert format_tsplib(back) == format_tsplib(inst)


@pytest.mark.unit
@needs_data
def test_writer_reproduces_reference_matrix(tmp_path):
    inst = read_tsplib(DATA / "ftv33.atsp")
    write_tsplib(inst, tmp_path / "x.atsp")
    assert np.array_equal(read_tsplib(tmp_path / "x.atsp").cost, inst.cost)


BAD_FILES = {
    "wrong-dimension-small": (
        "DIMENSION: 3\n",
        "EDGE_WEIGHT_SECTION\n0 1 2 3 0 4 5 6 0 7\nEOF\n",
        "DIMENSION",
    ),
    "wrong-dimension-large": (
        "DIMENSION: 4\n",
        "EDGE_WEIGHT_SECTION\n0 1 2 3 0 4 5 6 0\nEOF\n",
        "DIMENSION",
    ),
    "missing-section": ("DIMENSION: 3\n", "EOF\n", "EDGE_WEIGHT_SECTION"),
    "missing-dimension": ("", "EDGE_WEIGHT_SECTION\n0 1 2 3 0 4 5 6 0\nEOF\n", "DIMENSION"),
    "non-numeric": (
        "DIMENSION: 3\n",
        "EDGE_WEIGHT_SECTION\n0 1 2 3 x4 4 5 6 0\nEOF\n",
        "EDGE_WEIGHT_SECTION",
    ),
    "negative": (
        "DIMENSION: 3\n",
        "EDGE_WEIGHT_SECTION\n0 1 2 3 0 -4 5 6 0\nEOF\n",
        "EDGE_WEIGHT_SECTION",
    ),
    "lower-diag": (
        "DIMENSION: 3\nEDGE_WEIGHT_FORMAT: LOWER_DIAG_ROW\n",
        "EDGE_WEIGHT_SECTION\n0 1 0 2 3 0\nEOF\n",
        "EDGE_WEIGHT_FORMAT",
    ),
    "typo-keyword": ("DIMENSON: 3\n", "EDGE_WEIGHT_SECTION\n0 1 2 3 0 4 5 6 0\nEOF\n", "DIMENSON"),
}


def _bad_text(head, body):
    return f"NAME: bad\nTYPE: ATSP\n{head}EDGE_WEIGHT_TYPE: EXPLICIT\n{body}"


@pytest.mark.unit
@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_files_name_the_field(case):
    head, body, field = BAD_FILES[case]
    with pytest.raises(InstanceError) as exc:
        parse_tsplib(_bad_text(head, body), file="bad.atsp")
    assert exc.value.field == field
    assert "bad.atsp" in str(exc.value)


@pytest.mark.unit
@pytest.mark.parametrize(
    "case", ["wrong-dimension-small", "missing-section", "non-numeric", "negative"]
)
def test_bad_files_exit_2_through_the_cli(case, tmp_path, capsys):
    from mobopt.cli import main

    head, body, field = BAD_FILES[case]
    (tmp_path / "bad.atsp").write_text(_bad_text(head, body))
    (tmp_path / "bad.yaml").write_text("problem: atsp\ntsplib: bad.atsp\n")
    out = tmp_path / "out.json"
    assert main(["solve", str(tmp_path / "bad.yaml"), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    lines = [l for l in err.strip().splitlines() if l]
    assert len(lines) == 1 and "Traceback" not in err
    assert field in lines[0] and "bad.atsp" in lines[0]
    assert not out.exists()


@pytest.mark.solver
def test_bad_file_exit_2_in_a_real_process(tmp_path):
    head, body, _ = BAD_FILES["wrong-dimension-large"]
    (tmp_path / "bad.atsp").write_text(_bad_text(head, body))
    (tmp_path / "bad.yaml").write_text("problem: atsp\ntsplib: bad.atsp\n")
    proc = subprocess.run(
        [sys.executable, "-m", "mobopt", "solve", str(tmp_path / "bad.yaml")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and "DIMENSION" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.unit
def test_yaml_matrix_errors_name_the_entry():
    with pytest.raises(InstanceError, match=r"matrix\[1\]\[2\]"):
        instance_from_dict({"problem": "atsp", "matrix": [[0, 1, 2], [1, 0, -3], [1, 1, 0]]})
    with pytest.raises(InstanceError, match=r"matrix\[2\]"):
        instance_from_dict({"problem": "atsp", "matrix": [[0, 1, 2], [1, 0, 3], [1, 1]]})
    with pytest.raises(InstanceError, match=r"matrix\[0\]\[1\]"):
        instance_from_dict({"problem": "atsp", "matrix": [[0, "a", 2], [1, 0, 3], [1, 1, 0]]})
    with pytest.raises(InstanceError, match="exactly one"):
        instance_from_dict({"problem": "atsp", "matrix": [[0, 1], [1, 0]], "tsplib": "x.atsp"})
    with pytest.raises(InstanceError, match="matrx"):
        instance_from_dict(
            {"problem": "atsp", "matrx": [[0, 1], [1, 0]], "matrix": [[0, 1], [1, 0]]}
        )


@pytest.mark.unit
def test_yaml_round_trip_and_diagonal_ignored():
    doc = {
        "problem": "atsp",
        "name": "t",
        "matrix": [[7, 1, 2], [3, "junk", 4], [5, 6, -1]],
        "coordinates": [[0, 0], [1, 0], [0, 1]],
    }
    inst = instance_from_dict(doc)
    assert np.array_equal(np.diag(inst.cost), [0, 0, 0])
    back = instance_from_dict(instance_to_dict(inst))
    assert np.array_equal(back.cost, inst.cost) and np.array_equal(
        back.coordinates, inst.coordinates
    )
    assert instance_to_dict(back) == instance_to_dict(inst)


@pytest.mark.unit
@needs_data
def test_bundled_instances_match_reference_files():
    for name in OPTIMA:
        inst = api.load(f"atsp-{name}")
        assert np.array_equal(inst.cost, read_tsplib(DATA / f"{name}.atsp").cost)


# ----------------------------------------------------------------------------- evaluator


@pytest.mark.unit
def test_evaluator_recomputes_length_and_rejects_non_tours():
    c = random_matrix(5, 1)
    inst = inst_of(c)
    t = [0, 3, 1, 4, 2]
    ev = evaluate_atsp(inst, {"tour": t})
    assert ev.feasible and ev.objective == c[0, 3] + c[3, 1] + c[1, 4] + c[4, 2] + c[2, 0]
    assert evaluate_atsp(inst, {"tour": [3, 1, 4, 2, 0]}).objective == ev.objective  # rotation
    for bad in (
        [0, 1, 2, 3],
        [0, 1, 2, 3, 3],
        [0, 1, 2, 3, 5],
        [0, 1, 2, 3, 4, 0],
        [0, 1.5, 2, 3, 4],
        [0, True, 2, 3, 4],
        "01234",
        None,
    ):
        assert not evaluate_atsp(inst, {"tour": bad}).feasible, bad
    assert not evaluate_atsp(inst, {}).feasible


# ----------------------------------------------------------------------------- heuristics


HEURISTICS = ["fgm", "patching", "nearest-neighbour", "local-search"]


@pytest.mark.unit
@pytest.mark.parametrize("n", [4, 5, 6, 7, 8, 9])
def test_local_search_and_heuristics_vs_brute_force(n):
    for seed in range(3):
        c = random_matrix(n, 100 * n + seed)
        inst = inst_of(c, f"r{n}-{seed}")
        opt = brute_force(c)
        for m in HEURISTICS:
            r = api.solve(inst, m, seed=0, **({"kicks": 30 * n} if m == "local-search" else {}))
            assert r.verified and r.status.value == "feasible", (m, r.message)
            assert r.objective >= opt - 1e-9, m
            if r.bound is not None:
                assert r.bound <= opt + 1e-9, m
        # iterated local search finds the optimum of these tiny instances
        assert api.solve(inst, "local-search", seed=0, kicks=30 * n).objective == opt


@pytest.mark.unit
def test_fgm_log2_guarantee_under_triangle_inequality():
    ratios = []
    for seed in range(12):
        n = 6 + seed % 4
        inst = instance_from_dict(generate_atsp(seed=seed, n=n, family="wind", integer=False))
        assert inst.satisfies_triangle_inequality
        opt = brute_force(inst.cost)
        r = api.solve(inst, "fgm")
        assert r.verified
        assert r.metrics["fgm_multigraph_cost"] <= math.log2(n) * opt + 1e-9
        assert opt - 1e-9 <= r.objective <= math.log2(n) * opt + 1e-9
        ratios.append(r.objective / opt)
    assert max(ratios) > 1.0  # the family is not trivially solved by FGM


@pytest.mark.unit
@needs_data
def test_heuristics_above_optimum_and_fgm_bound_on_tsplib():
    for name, opt in OPTIMA.items():
        inst = api.load(f"atsp-{name}")
        for m in ("fgm", "patching", "nearest-neighbour"):
            r = api.solve(inst, m)
            assert r.verified and r.objective >= opt, (name, m)
            if r.bound is not None:
                assert r.bound <= opt, (name, m)
        if inst.satisfies_triangle_inequality:
            assert api.solve(inst, "fgm").objective <= math.log2(inst.n) * opt


@pytest.mark.unit
def test_fgm_is_literal_multigraph_and_levels():
    c = random_matrix(16, 5, low=1)
    tour, built = S.fgm_tour(c)
    assert sorted(tour) == list(range(16))
    sizes = [lv["cities"] for lv in built["levels"]]
    assert sizes[0] == 16 and all(b <= a // 2 for a, b in zip(sizes, sizes[1:]))
    assert len(sizes) <= math.floor(math.log2(16))
    assert built["levels"][0]["cost"] == pytest.approx(S.assignment(c)[1])


@pytest.mark.unit
def test_segment_swap_delta_matches_recomputed_length():
    rng = np.random.default_rng(3)
    for _ in range(30):
        n = int(rng.integers(4, 12))
        c = random_matrix(n, int(rng.integers(1_000_000)))
        t = rng.permutation(n)
        ls = S.OrientedLocalSearch(c, t)
        for i in range(n):
            best = 0.0
            for p, q, r in itertools.combinations(range(n), 3):
                if i in (p, q, r):
                    new = np.concatenate(
                        [t[: p + 1], t[q + 1 : r + 1], t[p + 1 : q + 1], t[r + 1 :]]
                    )
                    best = min(best, tour_length(c, new) - tour_length(c, t))
            delta, mv = ls.best_move(i)
            assert delta == pytest.approx(best if best < -1e-9 else 0.0)
            if mv is not None:
                ls2 = S.OrientedLocalSearch(c, t)
                ls2.apply(*mv)
                assert ls2.length == pytest.approx(tour_length(c, t) + delta)
                assert sorted(ls2.t.tolist()) == list(range(n))


@pytest.mark.unit
def test_local_search_improves_any_start_and_keeps_directions():
    c = random_matrix(30, 11, low=1)
    inst = inst_of(c)
    for start in ("patching", "nearest-neighbour", "fgm", "random"):
        plain = api.solve(inst, "local-search", construction=start, iterated=False, seed=1)
        assert plain.verified and plain.objective <= plain.metrics["start_length"]
        # a descent ends at a local optimum: no segment swap improves it
        ls = S.OrientedLocalSearch(c, plain.solution["tour"])
        assert all(ls.best_move(i)[1] is None for i in range(30))
        it = api.solve(inst, "local-search", construction=start, seed=1, kicks=300)
        assert it.objective <= plain.objective


@pytest.mark.unit
def test_local_search_deterministic_for_a_seed():
    inst = instance_from_dict(generate_atsp(seed=2, n=25, family="uniform"))
    a = api.solve(inst, "local-search", seed=5, kicks=200)
    b = api.solve(inst, "local-search", seed=5, kicks=200)
    assert a.solution == b.solution and a.objective == b.objective


@pytest.mark.unit
def test_patching_joins_cycles_and_bound_is_assignment():
    c = random_matrix(20, 9, low=1)
    succ, ap = S.assignment(c)
    tour = S.karp_patch(c, succ)
    assert sorted(tour) == list(range(20))
    r = api.solve(inst_of(c), "patching")
    assert r.bound == pytest.approx(ap) and r.objective >= ap


@pytest.mark.unit
def test_subtour_separation_finds_components_and_min_cuts():
    n = 6
    tails, heads, col = S.arc_index(n)
    x = np.zeros(len(tails))
    for a, b in [(0, 1), (1, 2), (2, 0), (3, 4), (4, 5), (5, 3)]:
        x[col[a, b]] = 1
    cuts = S.separate_subtours(n, tails, heads, x)
    assert set(cuts) == {frozenset({0, 1, 2}), frozenset({3, 4, 5})}
    # strongly connected, degrees 1, but only 0.2 leaves each triangle: a min cut finds it
    x[:] = 0
    for (a, b), v in {
        (0, 1): 1,
        (1, 2): 1,
        (2, 0): 0.8,
        (2, 3): 0.2,
        (3, 4): 1,
        (4, 5): 1,
        (5, 3): 0.8,
        (5, 0): 0.2,
    }.items():
        x[col[a, b]] = v
    cuts = S.separate_subtours(n, tails, heads, x, min_cut=True)
    assert frozenset({0, 1, 2}) in cuts or frozenset({3, 4, 5}) in cuts
    assert not S.separate_subtours(n, tails, heads, x, min_cut=False)


@pytest.mark.unit
def test_generator_families():
    u = instance_from_dict(generate_atsp(seed=1, n=12, family="uniform"))
    w = instance_from_dict(generate_atsp(seed=1, n=12, family="wind", integer=False))
    assert u.n == w.n == 12 and u.integral and w.coordinates is not None
    assert w.asymmetry > 0 and w.satisfies_triangle_inequality
    assert generate_atsp(seed=1, n=12) == generate_atsp(seed=1, n=12)
    with pytest.raises(InstanceError):
        generate_atsp(seed=1, family="nope")


@pytest.mark.unit
def test_pictures_with_coordinates_and_for_matrices(tmp_path):
    from mobopt.core.results import Result, Status, Stop
    from mobopt.problems import plot

    pytest.importorskip("matplotlib")
    inst = instance_from_dict(generate_atsp(seed=1, n=10, family="wind"))
    results = [api.solve(inst, m, seed=0) for m in ("patching", "nearest-neighbour")]
    for name, res in (("tours", results), ("cities", [])):
        path = tmp_path / f"{name}.png"
        plot(inst, res, str(path))
        assert path.stat().st_size > 5000
    matrix_only = AtspInstance(inst.cost, name="m")
    failed = Result(
        "atsp", "m", "ortools", Status.ERROR, Stop.ERROR, None, None, None, 0.0, sense="min"
    )
    for name, res in (("chart", results + [failed]), ("heat", [])):
        path = tmp_path / f"{name}.png"
        plot(matrix_only, res, str(path))
        assert path.stat().st_size > 5000


@pytest.mark.slow
@needs_data
@pytest.mark.parametrize("name", sorted(OPTIMA))
def test_local_search_within_a_tenth_of_a_percent_on_tsplib(name):
    """The aim of issue 17 (docs/benchmarks/atsp.md): within 10 s the default iterated Or-3opt ends
    within 0.1 % of the optimum on every TSPLIB instance (seed 0), never below it."""
    inst = read_tsplib(DATA / f"{name}.atsp")
    r = api.solve(inst, "local-search", seed=0, time_limit=10)
    assert r.verified
    assert OPTIMA[name] <= r.objective <= 1.001 * OPTIMA[name]


@pytest.mark.unit
@pytest.mark.parametrize("reversal", [False, True])
def test_or3opt_gains_match_recomputed_lengths(reversal):
    from mobopt.solvers.atsp.or_opt import Or3opt

    rng = np.random.default_rng(8)
    for trial in range(20):
        n = int(rng.integers(6, 30))
        c = random_matrix(n, 500 + trial, low=1)
        ls = Or3opt(c, rng.permutation(n), k=5, reversal=reversal)
        for a in range(n):
            g, mv = ls.best_move(a)
            if mv is None:
                continue
            before = tour_length(c, ls.t)
            ends = ls.apply(*mv, gain=g) if len(mv) == 3 else ls.apply_reversal(*mv, gain=g)
            assert a in ends
            assert tour_length(c, ls.t) == pytest.approx(before - g) == pytest.approx(ls.length)
            assert sorted(ls.t) == list(range(n)) and all(
                ls.pos[v] == i for i, v in enumerate(ls.t)
            )
        import random

        kick_rng = random.Random(trial)
        for _ in range(10):
            ls.double_bridge(kick_rng, 5)
            assert tour_length(c, ls.t) == pytest.approx(ls.length)
            ls.descend()
            assert tour_length(c, ls.t) == pytest.approx(ls.length)


@pytest.mark.unit
def test_or3opt_descent_ends_with_no_improving_listed_move():
    from mobopt.solvers.atsp.or_opt import Or3opt

    c = random_matrix(60, 21, low=1)
    ls = Or3opt(c, list(range(60)), k=8)
    start = ls.length
    ls.descend()
    assert ls.length < start
    assert all(ls.best_move(a)[1] is None for a in range(60))


@pytest.mark.unit
def test_iterated_or3opt_is_deterministic_and_not_worse():
    from mobopt.solvers.atsp.or_opt import or_opt_ils, or_opt_tour

    c = random_matrix(40, 3, low=1)
    start, _ = S.patching_tour(c)
    a, ca = or_opt_ils(c, start, seed=4, kicks=300)
    b, cb = or_opt_ils(c, start, seed=4, kicks=300)
    assert a == b and ca == cb
    assert tour_length(c, a) <= tour_length(c, or_opt_tour(c, start)[0]) <= tour_length(c, start)


@pytest.mark.unit
def test_bad_method_options_are_input_errors():
    inst = api.load("atsp-tiny6")
    with pytest.raises(InstanceError, match="construction"):
        api.solve(inst, "local-search", construction="bogus")
    with pytest.raises(InstanceError, match="permutation"):
        api.solve(inst, "local-search", start_tour=[0, 1, 2])


@pytest.mark.unit
def test_assignment_is_the_cheapest_cycle_cover():
    """The cycle cover's cost equals the assignment LP's optimum (HiGHS's simplex through
    scipy.optimize.linprog; the polytope is integral) on random matrices with zeros, ties,
    forbidden arcs and float costs, and brute force over permutations on tiny ones."""
    import itertools

    from scipy.optimize import linprog

    rng = np.random.default_rng(3)
    for n, high in [(2, 5), (3, 1), (5, 3), (12, 2), (40, 100), (60, 0)]:
        for _ in range(3):
            c = (
                rng.integers(0, high, size=(n, n)).astype(float)
                if high
                else rng.random((n, n)) * 100
            )
            if n > 5:
                c[rng.random((n, n)) < 0.05] = np.inf
            np.fill_diagonal(c, 0.0)
            allowed = np.isfinite(c) & ~np.eye(n, dtype=bool)
            tails, heads = np.nonzero(allowed)
            a_eq = np.zeros((2 * n, len(tails)))
            a_eq[tails, np.arange(len(tails))] = 1.0
            a_eq[n + heads, np.arange(len(tails))] = 1.0
            lp = linprog(
                c[tails, heads], A_eq=a_eq, b_eq=np.ones(2 * n), bounds=(0, 1), method="highs"
            )
            if lp.status == 2:  # infeasible: no cycle cover avoids the forbidden arcs
                with pytest.raises(ValueError, match="infeasible"):
                    S.assignment(c)
                continue
            succ, value = S.assignment(c)
            assert value == pytest.approx(lp.fun, rel=1e-9, abs=1e-9)
            assert sorted(succ) == list(range(n)) and all(succ != np.arange(n))
            assert value == pytest.approx(c[np.arange(n), succ].sum())
            if n <= 5:
                best = min(
                    sum(c[i, p[i]] for i in range(n))
                    for p in itertools.permutations(range(n))
                    if all(p[i] != i for i in range(n))
                )
                assert value == pytest.approx(best)
    nodes = [4, 1, 7, 9]
    c = rng.integers(1, 50, size=(10, 10)).astype(float)
    succ, value = S.assignment(c, nodes)
    assert set(succ) == set(nodes) and value == pytest.approx(
        sum(c[a, b] for a, b in zip(nodes, succ))
    )


@pytest.mark.solver
def test_fgm_ends_on_the_float_matrices_of_the_svpp_pipeline():
    """The thesis's averaged-cost ATSP matrices of generated SVPP instances (float costs) once made
    an assignment routine loop for ever; FGM must end and give a tour on them. Run in a child
    process with a timeout so that a regression fails instead of hanging the test run."""
    code = (
        "from mobopt.instances.svpp import generate_svpp\n"
        "from mobopt.problems import instance_from_dict\n"
        "from mobopt.solvers.svpp import thesis_matrix\n"
        "from mobopt.solvers.atsp import fgm_tour\n"
        "for seed in (10, 12):\n"
        "    inst = instance_from_dict(generate_svpp(seed, n=50, speed=3.0))\n"
        "    c = thesis_matrix(inst)\n"
        "    tour = fgm_tour(c)[0]\n"
        "    assert sorted(tour) == list(range(len(c))), tour\n"
        "print('ok')\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=150)
    assert run.returncode == 0 and run.stdout.strip() == "ok", run.stderr[-2000:]
