"""Solver choice: the same programs on SCIP, CBC and the commercial solvers where installed.

SCIP is the independent oracle: the documented optima (OR-Library, TSPLIB, the bundled instances
with a ``best_known``) are re-solved on it and must agree with the published values (which
HiGHS also reaches, see test_cover / test_atsp / test_drones_*). Every result still goes through
the evaluator (``verified``).
"""

import itertools
import math

import numpy as np
import pytest
import yaml

from mobopt import api
from mobopt.cli import main
from mobopt.core.errors import InputError
from mobopt.core.results import Status, Stop
from mobopt.solvers import backends
from shared_data import SHARED_DATA

pytest.importorskip("pyscipopt")


def _p(*values, slow=False):
    """A parameter set with its tier (slow ones are deselected by default)."""
    return pytest.param(*values, marks=pytest.mark.slow if slow else pytest.mark.solver)


INSTALLED = backends.installed()
OTHERS = [s for s in backends.SOLVERS if s != "highs"]
DATA = api.__file__.rsplit("/", 1)[0] + "/instances/data"


def _needs(name):
    return pytest.mark.skipif(name not in INSTALLED, reason=f"{name} is not installed")


def _best(name):
    with open(f"{DATA}/{name}.yaml", encoding="utf-8") as fh:
        return yaml.safe_load(fh)["best_known"]["objective"]


# ------------------------------------------------------------------ the matrix path, brute force
def _tiny_lp(maximize=True, integer=True, rhs=7.5, offset=3.0):
    """max 5a + 4b + 3c + offset, 2a + 3b + c <= rhs, a + b + c <= 3, 0 <= a, b <= 2, c in {0, 1}."""
    import highspy

    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = 3, 2
    lp.col_cost_ = np.array([5.0, 4.0, 3.0])
    lp.col_lower_ = np.zeros(3)
    lp.col_upper_ = np.array([2.0, 2.0, 1.0])
    lp.row_lower_ = np.array([-np.inf, -np.inf])
    lp.row_upper_ = np.array([rhs, 3.0])
    a = np.array([[2.0, 3.0, 1.0], [1.0, 1.0, 1.0]])
    from scipy.sparse import csc_array

    m = csc_array(a)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.num_col_, lp.a_matrix_.num_row_ = 3, 2
    lp.a_matrix_.start_ = m.indptr.astype(np.int32)
    lp.a_matrix_.index_ = m.indices.astype(np.int32)
    lp.a_matrix_.value_ = m.data.astype(float)
    lp.sense_ = highspy.ObjSense.kMaximize if maximize else highspy.ObjSense.kMinimize
    lp.offset_ = offset
    if integer:
        lp.integrality_ = [highspy.HighsVarType.kInteger] * 3
    return lp, a


def _brute(a, rhs, offset, maximize):
    vals = []
    for x in itertools.product(range(3), range(3), range(2)):
        x = np.array(x, dtype=float)
        if a[0] @ x <= rhs + 1e-9 and a[1] @ x <= 3 + 1e-9:
            vals.append(5 * x[0] + 4 * x[1] + 3 * x[2] + offset)
    return (max(vals) if maximize else min(vals)) if vals else None


@pytest.mark.solver
@pytest.mark.parametrize("solver", backends.SOLVERS)
@pytest.mark.parametrize("maximize", [True, False])
def test_matrix_mip_matches_brute_force(solver, maximize):
    if solver not in INSTALLED:
        pytest.skip(f"{solver} is not installed")
    lp, a = _tiny_lp(maximize=maximize)
    run = backends.solve_lp(lp, solver=solver)
    best = _brute(a, 7.5, 3.0, maximize)
    assert run.status == Status.OPTIMAL and run.stop == Stop.CONVERGED
    assert run.objective == pytest.approx(best) and run.bound == pytest.approx(best)
    x = run.x
    assert a[0] @ x <= 7.5 + 1e-9 and a[1] @ x <= 3 + 1e-9
    assert 5 * x[0] + 4 * x[1] + 3 * x[2] + 3.0 == pytest.approx(run.objective)


@pytest.mark.solver
@pytest.mark.parametrize("solver", OTHERS)
def test_matrix_lp_and_infeasible(solver):
    if solver not in INSTALLED:
        pytest.skip(f"{solver} is not installed")
    lp, _ = _tiny_lp(integer=False)
    ref = backends.solve_lp(lp, solver="highs")
    run = backends.solve_lp(lp, solver=solver)
    assert run.status == Status.OPTIMAL
    assert run.objective == pytest.approx(ref.objective) and run.bound == pytest.approx(
        ref.objective
    )
    bad, _ = _tiny_lp(rhs=-1.0)  # 2a + 3b + c <= -1 with x >= 0
    out = backends.solve_lp(bad, solver=solver)
    assert out.status == Status.INFEASIBLE and out.x is None and out.objective is None


@pytest.mark.solver
def test_solve_pyomo_loads_values_and_respects_sense():
    import pyomo.environ as pyo

    m = pyo.ConcreteModel()
    m.x = pyo.Var([0, 1, 2], domain=pyo.Binary)
    m.obj = pyo.Objective(expr=3 * m.x[0] + 2 * m.x[1] + 4 * m.x[2] + 1, sense=pyo.maximize)
    m.c = pyo.Constraint(expr=m.x[0] + m.x[1] + m.x[2] <= 2)
    out = backends.solve_pyomo(m, solver="scip")
    assert out.status == Status.OPTIMAL and out.objective == pytest.approx(8.0)
    assert [round(m.x[i].value) for i in range(3)] == [1, 0, 1]
    assert pyo.value(m.obj) == pytest.approx(8.0)


# ------------------------------------------------------------------ SCIP as an oracle
ORACLE = [
    _p("cover-scp41", None, {}),
    _p("cover-scp41-gamma90", None, {}, slow=True),
    _p("kdd-grid5", None, {"reduction": "none"}),
    _p("kdd-campolide", None, {"reduction": "none"}, slow=True),
    _p("ekdd-grid5", None, {"reduction": "none"}, slow=True),
    _p("mindd-grid5", None, {}),
    _p("mindd-campolide", None, {}, slow=True),
    _p("target-selection-small", None, {}),
    _p("target-selection-small-thesis", None, {}, slow=True),
    _p("atsp-tiny6", "dfj-pyomo", {}),
    _p("atsp-br17", "dfj-pyomo", {}, slow=True),
    _p("atsp-wind30", "dfj-pyomo", {}, slow=True),
    _p("svpp-tiny6", None, {}, slow=True),
    _p("cover-scpa1", None, {}, slow=True),
    _p("ekdd-campolide", None, {"reduction": "none"}, slow=True),
    _p("svpp-fixed7", None, {}, slow=True),
    _p("svpp-obstacles8", None, {}, slow=True),
]


@pytest.mark.parametrize("name,method,options", ORACLE)
def test_scip_reproves_documented_optimum(name, method, options):
    inst = api.load(name)
    r = api.solve(inst, method, solver="scip", time_limit=120, **options)
    best = _best(name)
    assert r.status == Status.OPTIMAL, r.message
    assert r.verified is True
    assert r.objective == pytest.approx(best, rel=1e-6)
    assert r.solver == "scip" and r.metrics["solver_solves"] >= 1


@pytest.mark.solver
def test_scip_agrees_on_infeasibility():
    inst = api.load("target-selection-infeasible")
    assert api.solve(inst, solver="highs").status == Status.INFEASIBLE
    assert api.solve(inst, solver="scip").status == Status.INFEASIBLE


def _orlib_optima():
    readme = SHARED_DATA / "orlib_scp" / "README.md"
    out = {}
    if readme.is_file():
        for line in readme.read_text().splitlines():
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) >= 7 and cells[0].endswith(".txt") and cells[-1].isdigit():
                out[cells[0][:-4]] = int(cells[-1])
    return out


ORLIB = _orlib_optima()


@pytest.mark.skipif(not ORLIB, reason="shared OR-Library data absent")
@pytest.mark.parametrize(
    "stem", [_p("scp41")] + [_p(s, slow=True) for s in ("scp42", "scp43", "scp44", "scp45")]
)
def test_scip_reaches_orlib_optimum(stem):
    if stem not in ORLIB:
        pytest.skip(f"{stem} is not in the data folder")
    from mobopt.problems import instance_from_dict

    inst = instance_from_dict(
        {"problem": "set-cover", "orlib": str(SHARED_DATA / "orlib_scp" / f"{stem}.txt")}
    )
    r = api.solve(inst, solver="scip", time_limit=120)
    assert r.status == Status.OPTIMAL and r.verified
    assert r.objective == ORLIB[stem]


TSPLIB = SHARED_DATA / "tsplib_atsp"


def _tsplib_optima():
    out = {}
    readme = TSPLIB / "README.md"
    if readme.is_file():
        for line in readme.read_text().splitlines():
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) >= 3 and cells[0].endswith(".atsp") and cells[2].isdigit():
                out[cells[0][:-5]] = int(cells[2])
    return out


TSP_OPT = _tsplib_optima()


@pytest.mark.skipif(not TSP_OPT, reason="shared TSPLIB data absent")
@pytest.mark.parametrize(
    "stem",
    [_p("br17")] + [_p(s, slow=True) for s in ("ftv33", "ftv35", "ftv38", "p43", "ftv44")],
)
def test_scip_runs_the_dfj_loop_to_the_tsplib_optimum(stem):
    if stem not in TSP_OPT:
        pytest.skip(f"{stem} is not in the data folder")
    inst = api.load(str(TSPLIB / f"{stem}.atsp"))
    r = api.solve(inst, "dfj-pyomo", solver="scip", time_limit=300)
    assert r.status == Status.OPTIMAL and r.verified
    assert r.objective == TSP_OPT[stem]
    assert r.solver == "scip"


@pytest.mark.solver
def test_time_limit_returns_incumbent_and_valid_bound_on_scip():
    inst = api.load("atsp-ftv38")  # MTZ on 39 cities: far from closed in one second
    r = api.solve(inst, "mtz", solver="scip", time_limit=1.0)
    assert r.stop == Stop.TIME_LIMIT
    assert r.status in (Status.FEASIBLE, Status.NO_SOLUTION)
    assert r.bound is not None and r.bound <= 1530 + 1e-9
    if r.objective is not None:
        assert r.verified and r.objective >= 1530


# ------------------------------------------------------------------ the other solvers
@pytest.mark.parametrize("solver", ["cbc", "gurobi", "cplex", "xpress"])
@pytest.mark.parametrize(
    "name,method",
    [
        _p("cover-scp41", None),
        _p("target-selection-small", None, slow=True),
        _p("atsp-br17", "dfj-pyomo", slow=True),
    ],
)
def test_other_solvers_reach_the_optimum(solver, name, method):
    if solver not in INSTALLED:
        pytest.skip(f"{solver} is not installed")
    r = api.solve(api.load(name), method, solver=solver, time_limit=60)
    if r.status == Status.ERROR:  # a size-limited licence says so in the message
        assert "limit" in r.message.lower() or "licen" in r.message.lower(), r.message
        pytest.skip(f"{solver}: {r.message}")
    assert r.status == Status.OPTIMAL and r.verified, r.message
    assert r.objective == pytest.approx(_best(name))


# ------------------------------------------------------------------ choosing, refusing, listing
@pytest.mark.solver
def test_unknown_solver_is_bad_input_naming_the_installed_ones():
    with pytest.raises(InputError) as err:
        api.solve(api.load("cover-scp41"), solver="glpk-ish")
    assert "glpk-ish" in str(err.value) and "highs" in str(err.value)
    assert backends.check_solver(" SCIP ") == "scip"


@pytest.mark.solver
def test_missing_solver_is_bad_input(monkeypatch):
    monkeypatch.setitem(backends._FOUND, "xpress", None)  # as if absent
    with pytest.raises(InputError, match="not installed here"):
        backends.check_solver("xpress")


@pytest.mark.solver
def test_cli_exit_2_one_line(capsys):
    assert main(["solve", "cover-scp41", "--solver", "nosuch"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--solver" in err and "nosuch" in err
    assert "highs" in err.split("installed:")[1]


@pytest.mark.solver
def test_highs_only_method_refuses_another_solver(capsys):
    assert main(["solve", "atsp-tiny6", "--method", "exact", "--solver", "scip"]) == 2
    assert "HiGHS only" in capsys.readouterr().err


@pytest.mark.solver
def test_compare_runs_highs_only_methods_on_highs_and_says_so():
    res = api.compare(api.load("atsp-tiny6"), ["exact", "dfj-pyomo"], solver="scip", time_limit=30)
    by = {r.method: r for r in res}
    assert by["exact"].solver == "highs" and "ran on HiGHS" in by["exact"].message
    assert by["dfj-pyomo"].solver == "scip" and by["dfj-pyomo"].objective == _best("atsp-tiny6")
    assert by["exact"].objective == by["dfj-pyomo"].objective


@pytest.mark.solver
def test_methods_lists_solvers(capsys):
    assert main(["methods", "--solvers"]) == 0
    out = capsys.readouterr().out
    for name in backends.SOLVERS:
        assert name in out
    assert "highs    " + INSTALLED["highs"] in out


@pytest.mark.solver
def test_cli_solve_names_the_solver(capsys):
    assert main(["solve", "cover-scp41", "--solver", "scip"]) == 0
    out = capsys.readouterr().out
    assert "exact: scip" in out and "429" in out


@pytest.mark.solver
def test_bench_tasks_carry_the_solver():
    from mobopt.benchmarks.runner import load_suite, plan_tasks

    suite = load_suite("atsp")
    plain = plan_tasks(suite)
    scip = plan_tasks(suite, solver="scip")
    assert len(plain) == len(scip)
    for a, b in zip(plain, scip):
        if b["method_name"] == "exact":  # HiGHS-only: same task either way
            assert "solver" not in b and a["task_id"] == b["task_id"]
        elif b.get("solver") == "scip":
            assert a["task_id"] != b["task_id"]
    assert any(t.get("solver") == "scip" for t in scip)
    assert plan_tasks(suite, solver="highs") == plain


@pytest.mark.solver
def test_heuristic_under_a_solver_says_it_was_unused():
    r = api.solve(api.load("cover-scp41"), "greedy", solver="scip")
    assert r.status == Status.FEASIBLE and "scip was not used" in r.message
    assert math.isfinite(r.objective)
