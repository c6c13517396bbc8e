import json
import math

import pytest

from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop, json_safe, relative_gap
from mobopt.instances.schema import Fields


@pytest.mark.unit
def test_relative_gap_contract_definition():
    assert relative_gap(100.0, 110.0) == pytest.approx(0.1)
    assert relative_gap(0.0, 1.0) == pytest.approx(1e9)
    assert relative_gap(None, 3.0) is None


@pytest.mark.unit
def test_result_json_has_contract_fields_and_no_nan():
    r = Result(
        "kdd", "toy", "exact", Status.FEASIBLE, Stop.TIME_LIMIT, 10.0, math.inf, {"sites": [1]}, 0.5
    )
    data = r.to_json()
    for key in (
        "problem",
        "instance",
        "method",
        "status",
        "stop",
        "objective",
        "bound",
        "gap",
        "verified",
        "runtime_s",
        "solution",
        "solver",
    ):
        assert key in data
    text = json.dumps(data, allow_nan=False)
    assert '"bound": null' in text
    back = Result.from_json(json.loads(text))
    assert (
        back.status == Status.FEASIBLE
        and back.stop == Stop.TIME_LIMIT
        and back.solution == {"sites": [1]}
    )


@pytest.mark.unit
def test_approx_gap_both_senses():
    mx = Result("p", "i", "m", Status.FEASIBLE, Stop.COMPLETED, 90.0, None, {}, 0.0, sense="max")
    mn = Result("p", "i", "m", Status.FEASIBLE, Stop.COMPLETED, 110.0, None, {}, 0.0, sense="min")
    assert mx.approx_gap(100.0) == pytest.approx(0.1)
    assert mn.approx_gap(100.0) == pytest.approx(0.1)


@pytest.mark.unit
def test_fields_name_the_field_and_catch_typos():
    f = Fields({"k": 0, "bta": 3}, "", "x.yaml")
    with pytest.raises(InstanceError, match=r"x.yaml: field 'k': must be >= 1"):
        f.req("k", int, min=1)
    f2 = Fields({"beta": 1.0, "bta": 3}, "", "x.yaml")
    f2.opt("beta", float, 0.0)
    with pytest.raises(InstanceError, match=r"field 'bta': unknown key \(did you mean 'beta'\?\)"):
        f2.done()
    with pytest.raises(InstanceError, match="expected a number"):
        Fields({"g": "abc"}).req("g", float)
    # a required key spelt wrongly: the missing key names the near one the file has
    with pytest.raises(
        InstanceError, match=r"field 'k': required key is missing \(the file has 'kk'"
    ):
        Fields({"kk": 3, "beta": 1.0}, "", "x.yaml").req("k", int)
    with pytest.raises(InstanceError, match=r"field 'k': required key is missing$"):
        Fields({"beta": 1.0}, "", "x.yaml").req("k", int)
    assert json_safe(float("nan")) is None


@pytest.mark.solver
def test_highs_receives_the_time_limit_we_pass():
    """Pyomo's appsi_highs once ignored config.time_limit: check the value HiGHS itself holds."""
    import pyomo.environ as pyo

    from mobopt.solvers.highs import solve_with_highs

    m = pyo.ConcreteModel()
    m.x = pyo.Var([0, 1], within=pyo.Binary)
    m.c = pyo.Constraint(expr=m.x[0] + m.x[1] <= 1)
    m.o = pyo.Objective(expr=m.x[0] + 2 * m.x[1], sense=pyo.maximize)
    out = solve_with_highs(m, time_limit=7.25, solver_options={"mip_lp_solver": "ipm"})
    assert out.highs.getOptionValue("time_limit")[1] == pytest.approx(7.25)
    assert (
        out.status.value == "optimal"
        and out.objective == pytest.approx(2.0)
        and out.bound == pytest.approx(2.0)
    )
    assert pyo.value(m.x[1]) == pytest.approx(1.0)


@pytest.mark.solver
def test_highs_start_returned_as_incumbent_is_caught():
    """With a MIP start, HiGHS 1.16 ended 'optimal' at 64 while returning the 66-site start on this
    instance; the driver must re-solve and hand back a point of the reported value."""
    from mobopt import api
    from mobopt.solvers import coverage as cov

    inst = api.load("mindd-campolide")
    for backend in ("pyomo", "highspy"):
        out = cov.solve_partial_cover(
            inst.coverage,
            inst.weights(),
            inst.gamma,
            conflicts=inst.conflicts,
            cliques=inst.cliques,
            backend=backend,
        )
        assert out.status.value == "optimal", (backend, out.message)
        assert out.objective == pytest.approx(64.0) and len(out.sites) == 64


@pytest.mark.unit
def test_a_declared_action_knows_its_time_and_a_plain_callable_becomes_one():
    from mobopt.core.problem import Action, Problem

    def simulate(inst, results, *, trials, seed):
        return {"trials": trials, "seed": seed}

    rate = Action(simulate, default_trials=7, trials_per_second=4.0)
    assert rate.seconds(None, 8, 5) == 10.0 and rate.name == "simulate"
    assert rate(None, [], trials=3, seed=1) == {"trials": 3, "seed": 1}
    sized = Action(simulate, estimate_seconds=lambda inst, trials, runs: inst * trials)
    assert sized.seconds(3, 10, 5) == 30.0  # the estimate, not the rate, and runs do not count
    assert Action(simulate).seconds(None, 10, 5) is None
    with pytest.raises(ValueError, match="default_trials"):
        Action(simulate, default_trials=0)
    p = Problem(
        "toy",
        "max",
        "t",
        read=lambda f, **k: None,
        write=dict,
        evaluate=lambda i, s: None,
        methods=(),
        actions={"simulate": simulate},
    )
    act = p.action("simulate")
    assert isinstance(act, Action) and act.func is simulate and act.default_trials == 10000
    with pytest.raises(InstanceError, match="not available"):
        p.action("replay")


@pytest.mark.unit
def test_input_error_is_the_one_bad_input_error_under_both_names():
    import mobopt
    from mobopt.core.errors import InputError

    assert mobopt.InstanceError is InputError is mobopt.InputError
    err = InputError("must be >= 1, got 0", "--trials")
    assert isinstance(err, ValueError) and str(err) == "field '--trials': must be >= 1, got 0"
    moved = err.with_file("suite.yaml")
    assert type(moved) is InputError and str(moved).startswith("suite.yaml: field '--trials'")
