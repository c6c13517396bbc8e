"""ATSP exact methods: DFJ cut loop (highspy), the same loop on the Pyomo model, MTZ; bounds."""

import json

import numpy as np
import pytest

from atsp_brute import brute_force
from mobopt import api
from mobopt.core.results import Status, Stop
from mobopt.instances.atsp import AtspInstance, generate_atsp, read_tsplib, tour_length
from mobopt.problems import instance_from_dict
from mobopt.solvers import atsp as S
from mobopt.solvers.atsp.exact import _exact_result
from shared_data import SHARED_DATA

DATA = SHARED_DATA / "tsplib_atsp"
needs_data = pytest.mark.skipif(not DATA.is_dir(), reason=f"reference data folder {DATA} is absent")


def published_optima():
    """The optimum column of the data folder's README table."""
    out = {}
    for line in (DATA / "README.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[0].endswith(".atsp"):
            out[cells[0][:-5]] = int(cells[2])
    return out


FAST = ["br17", "ftv33", "ftv35", "ft53", "ftv55", "ftv70"]
SLOWER = ["ftv38", "p43", "ftv44", "ftv47", "ry48p", "ftv64"]


def random_instance(n, seed, low=0, high=100):
    rng = np.random.default_rng(seed)
    c = rng.integers(low, high + 1, size=(n, n)).astype(float)
    return AtspInstance(c, name=f"rand{n}-{seed}")


def _check_optimal(name, opt):
    inst = read_tsplib(DATA / f"{name}.atsp")
    r = api.solve(inst, "exact", seed=0)
    assert r.status == Status.OPTIMAL, (name, r.message)
    assert r.verified
    assert r.objective == opt and r.bound == opt
    assert tour_length(inst.cost, r.solution["tour"]) == opt  # recomputed here too
    assert r.solution["tour"][0] == 0
    assert r.metrics["assignment_bound"] <= r.metrics.get("subtour_lp_bound", opt) <= opt
    assert r.metrics["closed_by"] in (
        "assignment",
        "or_opt",
        "root_lp",
        "local_search",
        "probe",
        "mip",
    )
    return r


@pytest.mark.solver
@needs_data
@pytest.mark.parametrize("name", FAST)
def test_exact_proves_published_optimum(name):
    opt = published_optima()[name]
    _check_optimal(name, opt)


@pytest.mark.slow
@needs_data
@pytest.mark.parametrize("name", SLOWER)
def test_exact_proves_published_optimum_slower(name):
    _check_optimal(name, published_optima()[name])


@pytest.mark.unit
@needs_data
def test_every_reference_instance_is_covered():
    assert sorted(FAST + SLOWER) == sorted(published_optima())
    assert sorted(FAST + SLOWER) == sorted(p.stem for p in DATA.glob("*.atsp"))


@pytest.mark.solver
@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 8, 9])
def test_exact_matches_brute_force_on_random_asymmetric_matrices(n):
    for seed in range(3):
        inst = random_instance(n, 1000 * n + seed)
        opt = brute_force(inst.cost)
        r = api.solve(inst, "exact")
        assert r.status == Status.OPTIMAL and r.verified
        assert r.objective == opt and r.bound == opt


@pytest.mark.solver
def test_tight_assignment_bound_needs_no_lp_and_no_search():
    """When the cheapest cycle cover is one tour (as on the rbg files) the assignment bound closes
    the gap at once: no LP round, no MIP, no iterated search, and the result says so."""
    rng = np.random.default_rng(5)
    n = 60
    c = rng.integers(20, 100, size=(n, n)).astype(float)
    perm = rng.permutation(n)
    c[perm, np.roll(perm, -1)] = 1.0
    r = api.solve(AtspInstance(c, name="planted"), "exact")
    assert r.status == Status.OPTIMAL and r.objective == n
    assert r.metrics["closed_by"] == "assignment" and r.metrics["lp_rounds"] == 0
    assert r.metrics["mip_solves"] == 0 and "local_search_s" not in r.metrics


@pytest.mark.solver
def test_exact_on_real_costs_matches_brute_force():
    for seed in range(3):
        inst = instance_from_dict(generate_atsp(seed=seed, n=8, family="wind", integer=False))
        assert not inst.integral
        opt = brute_force(inst.cost)
        r = api.solve(inst, "exact")
        assert r.status == Status.OPTIMAL and r.objective == pytest.approx(opt, rel=1e-9)
        assert r.bound <= r.objective + 1e-9


@pytest.mark.solver
def test_three_exact_paths_agree():
    """exact (highspy matrix form), dfj-pyomo (declared Pyomo model) and mtz give the same optima."""
    cases = [random_instance(n, 77 + n, low=1) for n in (6, 9, 12)]
    cases.append(instance_from_dict(generate_atsp(seed=3, n=14, family="wind")))
    for inst in cases:
        values = {}
        for m in ("exact", "dfj-pyomo", "mtz"):
            r = api.solve(inst, m, time_limit=60)
            assert r.status == Status.OPTIMAL and r.verified, (inst.name, m, r.message)
            values[m] = r.objective
        assert len(set(values.values())) == 1, values


@pytest.mark.solver
@needs_data
def test_pyomo_loop_agrees_with_matrix_loop_on_tsplib():
    inst = read_tsplib(DATA / "ftv33.atsp")
    a = api.solve(inst, "exact")
    b = api.solve(inst, "dfj-pyomo", time_limit=120)
    assert a.status == b.status == Status.OPTIMAL
    assert a.objective == b.objective == published_optima()["ftv33"]


@pytest.mark.solver
@needs_data
@pytest.mark.parametrize(
    "options",
    [
        {"arc_fixing": False},
        {"min_cut": False},
        {"mip_start": False},
        {"arc_fixing": False, "mip_start": True},
    ],
)
def test_loop_variants_reach_the_same_optimum(options):
    inst = read_tsplib(DATA / "ftv35.atsp")
    r = api.solve(inst, "exact", **options)
    assert r.status == Status.OPTIMAL and r.objective == published_optima()["ftv35"]
    if options.get("arc_fixing") is False:
        assert r.metrics["arcs_fixed"] == 0


@pytest.mark.solver
@needs_data
def test_no_mip_start_once_arcs_are_fixed():
    """The highspy 1.16 pitfall: a MIP start together with arcs fixed to 0 gave a wrong optimum."""
    inst = read_tsplib(DATA / "ftv55.atsp")
    r = api.solve(inst, "exact")
    assert r.status == Status.OPTIMAL and r.objective == published_optima()["ftv55"]
    assert r.metrics["arcs_fixed"] > 0 and r.metrics["mip_starts"] == 0


@pytest.mark.solver
@needs_data
def test_time_limit_returns_incumbent_bound_and_gap():
    inst = read_tsplib(DATA / "ftv70.atsp")
    r = api.solve(inst, "exact", time_limit=0.05)
    assert r.stop == Stop.TIME_LIMIT and r.status == Status.FEASIBLE
    assert r.verified and r.solution is not None
    assert r.bound is not None and r.bound <= published_optima()["ftv70"] <= r.objective
    assert r.mip_gap is not None and r.mip_gap >= 0
    data = r.to_json()
    assert data["gap"] == pytest.approx(r.mip_gap) and data["stop"] == "time_limit"


@pytest.mark.unit
def test_optimal_only_when_evaluated_length_equals_bound():
    inst = random_instance(6, 5, low=1)
    opt = brute_force(inst.cost)
    worse = [0, 1, 2, 3, 4, 5]
    assert tour_length(inst.cost, worse) > opt
    info = {"tour": worse, "bound": opt, "stop": Stop.CONVERGED, "proved": True}
    r = _exact_result(inst, "exact", info, 0.0, None, {}, solver="highs", version="")
    assert r.status == Status.FEASIBLE and r.stop == Stop.ERROR
    # a "bound" above the real tour's length is never reported
    info = {"tour": worse, "bound": 10**9, "stop": Stop.CONVERGED, "proved": True}
    r = _exact_result(inst, "exact", info, 0.0, None, {}, solver="highs", version="")
    assert r.status == Status.FEASIBLE and r.bound <= r.objective and "exceeded" in r.message


@pytest.mark.solver
@needs_data
def test_lower_bounds_for_students():
    opt = published_optima()
    for name in ("br17", "ft53", "ftv33", "p43"):
        inst = read_tsplib(DATA / f"{name}.atsp")
        ap = S.assignment_bound(inst)
        lp = S.subtour_lp_bound(inst)
        assert ap <= lp <= opt[name]
        if name in ("br17", "ft53"):  # the data README: the subtour LP already equals the optimum
            assert lp == opt[name]
    assert S.assignment_bound(read_tsplib(DATA / "br17.atsp")) == 0  # zero-cost 2-cycles


@pytest.mark.solver
def test_mtz_time_limit_and_warm_start():
    inst = instance_from_dict(generate_atsp(seed=1, n=40, family="uniform"))
    r = api.solve(inst, "mtz", time_limit=0.5)
    assert (
        r.status in (Status.FEASIBLE, Status.OPTIMAL) and r.verified
    )  # the patching start is kept
    if r.status == Status.FEASIBLE:
        assert r.stop == Stop.TIME_LIMIT and r.bound is not None and r.bound <= r.objective


@pytest.mark.solver
@needs_data
def test_cli_end_to_end(tmp_path, capsys):
    from mobopt.cli import main

    yaml_path = tmp_path / "br17.yaml"
    yaml_path.write_text(f"problem: atsp\ntsplib: {DATA / 'br17.atsp'}\n")
    out = tmp_path / "r.json"
    assert main(["solve", str(yaml_path), "--json", str(out)]) == 0
    res = json.loads(out.read_text())
    assert res["status"] == "optimal" and res["objective"] == 39 and res["verified"] is True
    assert sorted(res["solution"]["tour"]) == list(range(17)) and res["solution"]["tour"][0] == 0
    assert (
        main(
            [
                "compare",
                "atsp-br17",
                "--methods",
                "exact,fgm,patching,local-search",
                "--json",
                str(tmp_path / "c.json"),
            ]
        )
        == 0
    )
    rows = json.loads((tmp_path / "c.json").read_text())
    assert [r["method"] for r in rows] == ["exact", "fgm", "patching", "local-search"]
    assert all(r["objective"] >= 39 for r in rows)
    assert main(["show", "atsp-br17", "--formulation"]) == 0
    text = capsys.readouterr().out
    assert "subtour" in text and "order" in text and "triangle inequality: violated" in text
    lp = tmp_path / "m.lp"
    assert main(["export", "atsp-br17", "--lp", str(lp)]) == 0
    body = lp.read_text()
    assert "order" in body and "out_degree" in body
    assert main(["methods", "atsp"]) == 0
    listing = capsys.readouterr().out
    for m in ("exact", "mtz", "dfj-pyomo", "fgm", "patching", "nearest-neighbour", "local-search"):
        assert m in listing


@pytest.mark.solver
def test_exported_mtz_model_solves_to_the_same_optimum(tmp_path):
    import highspy

    inst = random_instance(7, 3, low=1)
    path = tmp_path / "m.lp"
    api.export_model(inst, str(path))
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.readModel(str(path))
    h.run()
    assert h.getInfo().objective_function_value == pytest.approx(brute_force(inst.cost))


@pytest.mark.unit
def test_peers_skip_cleanly_when_absent():
    from mobopt.core.errors import SolverUnavailableError

    inst = random_instance(6, 1, low=1)
    for m, mod in (("ortools", "ortools"), ("elkai", "elkai")):
        try:
            __import__(mod)
        except ImportError:
            assert api.methods("atsp")[m].requires == mod  # declared, with the package it needs
            with pytest.raises(SolverUnavailableError, match=mod):
                api.solve(inst, m)
            with pytest.raises(Exception, match="not installed"):
                getattr(S, f"{m}_atsp")(inst)
        else:
            assert not api.methods("atsp")[m].in_compare


@pytest.mark.slow
@pytest.mark.parametrize("peer", ["ortools", "elkai"])
def test_peers_when_installed(peer):
    pytest.importorskip(peer)
    for seed in range(3):
        inst = random_instance(8, 40 + seed, low=1)
        r = api.solve(inst, peer, time_limit=2)
        assert r.verified and r.objective >= brute_force(inst.cost)


@pytest.mark.solver
def test_arc_probing_agrees_with_the_loop_without_fixing():
    """Arc probing fixes arcs against the incumbent; with a weak start (no iterated search) it runs
    on these instances, and the optimum is the one of the loop that fixes nothing."""
    probed = 0
    for n, seed in ((12, 1), (16, 2), (20, 3), (25, 4), (30, 5)):
        inst = random_instance(n, 500 + seed, low=1)
        a = api.solve(inst, "exact", seed=seed, heuristic_kicks=0)
        b = api.solve(inst, "exact", seed=seed, heuristic_kicks=0, arc_fixing=False)
        assert a.status == b.status == Status.OPTIMAL, (n, a.message, b.message)
        assert a.objective == b.objective == a.bound
        assert "probe_lps" not in b.metrics and b.metrics["arcs_fixed"] == 0
        probed += a.metrics.get("probe_lps", 0) > 0
    assert probed >= 1


@pytest.mark.solver
@needs_data
def test_arc_probing_on_tsplib_is_deterministic():
    inst = read_tsplib(DATA / "ftv38.atsp")
    runs = [api.solve(inst, "exact", seed=1) for _ in range(2)]
    for r in runs:
        assert r.status == Status.OPTIMAL and r.objective == published_optima()["ftv38"]
        assert r.metrics["probe_lps"] > 0 and r.metrics["arcs_probed_out"] > 0
        assert r.metrics["closed_by"] == "mip"
    keys = ("probe_lps", "arcs_probed_out", "arcs_fixed", "mip_solves", "cuts")
    assert [runs[0].metrics[k] for k in keys] == [runs[1].metrics[k] for k in keys]
    assert runs[0].solution["tour"] == runs[1].solution["tour"]
