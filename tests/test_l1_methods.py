"""l1-recovery methods: exact recovery inside the transition, reported failure outside it,
certificates, agreement of the three LP declarations, greedy pursuits, noise, limits, CLI."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from mobopt import api
from mobopt.core.results import Status, Stop
from mobopt.instances.l1_recovery import read_matrix_csv, weak_threshold
from mobopt.problems import instance_from_dict, load_instance

EXACT = ["bp-highs", "bp-clarabel", "socp", "lasso"]


def make(n=128, m=64, k=None, slots=4, amplitudes="sign", seed=1, **kw):
    if k is None:
        k = int(0.5 * weak_threshold(m / n) * m)
    doc = {
        "problem": "l1-recovery",
        "name": f"t-n{n}-m{m}-k{k}-s{seed}",
        "nodes": n,
        "measurements": m,
        "seed": seed,
        "matrix_seed": seed,
        "signal": {"sparsity": k, "slots": slots, "amplitudes": amplitudes},
    }
    doc.update(kw)
    return instance_from_dict(doc)


@pytest.mark.solver
@pytest.mark.parametrize("method", EXACT)
def test_exact_recovery_well_inside_the_transition(method, tmp_path):
    inst = make()  # k = floor(0.5 rho_W M) = 12 of M = 64, +-1 amplitudes
    assert inst.sparsity <= 0.5 * inst.rho_w * inst.measurements
    res = api.solve(inst, method, output=str(tmp_path / "x.csv"))
    truth = float(np.abs(inst.true_coefficients).sum())
    assert res.verified is True
    assert res.solution["relative_error"] <= (1e-5 if method == "lasso" else 1e-6)
    assert res.solution["support_recall"] == 1.0
    assert res.solution["columns_recovered"] == 1.0
    assert res.objective == pytest.approx(truth, rel=1e-5 if method == "lasso" else 1e-7)
    assert res.bound is not None and res.bound <= res.objective + 1e-7 * truth
    if method == "lasso":
        assert res.status in (Status.OPTIMAL, Status.FEASIBLE)
    else:
        assert res.status == Status.OPTIMAL and res.stop == Stop.CONVERGED
        assert res.solution["certificate"]["valid"] is True
    x_hat = read_matrix_csv(res.solution["recovered_file"])
    assert np.allclose(x_hat, inst.signal, atol=1e-5)


@pytest.mark.solver
def test_failure_well_outside_the_transition_is_reported(tmp_path):
    inst = make(k=int(2 * weak_threshold(0.5) * 64))  # k = 49 of M = 64
    res = api.solve(inst, "bp-highs", output=str(tmp_path))
    # the LP is solved (and certified) but it is not the signal: that is reported, not hidden
    assert res.status == Status.OPTIMAL and res.verified
    assert res.solution["columns_recovered"] == 0.0
    assert res.solution["relative_error"] > 0.1
    assert res.solution["support_recall"] < 1.0
    assert "recovery failed in 4 of 4 columns" in res.message
    assert (
        res.objective < np.abs(inst.true_coefficients).sum()
    )  # BP found a smaller l1 norm than the truth
    omp = api.solve(inst, "omp", output=str(tmp_path))
    assert omp.status == Status.NO_SOLUTION and omp.verified is False
    assert omp.solution["relative_error"] > 0.1 and "no data-consistent estimate" in omp.message


@pytest.mark.solver
@pytest.mark.parametrize("method", ["bp-highs", "bp-clarabel"])
def test_dual_certificate_is_valid(method, tmp_path):
    inst = make(n=100, m=40, k=6, slots=3, amplitudes="gaussian", seed=3, basis="haar")
    res = api.solve(inst, method, output=str(tmp_path / "r.csv"))
    z = read_matrix_csv(res.solution["dual_file"])
    a, y = inst.sensing, inst.recovery_data
    s = inst.to_coefficients(read_matrix_csv(res.solution["recovered_file"]))
    assert np.abs(a.T @ z).max() <= 1 + 1e-7
    assert np.allclose(np.einsum("mt,mt->t", z, y), np.abs(s).sum(axis=0), rtol=1e-7)
    assert res.metrics["certificate_gap"] <= 1e-6 and res.verified
    # scaling z changes nothing (the bound rescales it to exact feasibility); a perturbed z does,
    # and the evaluator catches the mismatch with the claimed bound
    from mobopt.instances.l1_recovery import evaluate_l1_recovery, write_matrix_csv

    write_matrix_csv(res.solution["dual_file"], 2 * z)
    assert evaluate_l1_recovery(inst, res.solution).feasible
    write_matrix_csv(
        res.solution["dual_file"], z + 0.3 * np.random.default_rng(0).standard_normal(z.shape)
    )
    ev = evaluate_l1_recovery(inst, res.solution)
    assert not ev.feasible and any("dual_bound" in v for v in ev.violations)


@pytest.mark.solver
def test_pyomo_matrix_and_conic_declarations_agree(tmp_path):
    from mobopt.models.l1_recovery import build_basis_pursuit
    from mobopt.solvers.highs import solve_with_highs

    inst = load_instance("l1-tiny-dct")
    best = 9.37456612033996  # best_known of the bundled file: ||S_true||_1
    assert np.abs(inst.true_coefficients).sum() == pytest.approx(best, rel=1e-12)
    out = solve_with_highs(build_basis_pursuit(inst))
    assert out.status == Status.OPTIMAL
    hs = api.solve(inst, "bp-highs", output=str(tmp_path))
    cl = api.solve(inst, "bp-clarabel", output=str(tmp_path))
    assert out.objective == pytest.approx(best, rel=1e-7)
    assert hs.objective == pytest.approx(best, rel=1e-9)
    assert cl.objective == pytest.approx(best, rel=1e-7)


@pytest.mark.solver
def test_warm_start_modes_reach_the_same_optimum(tmp_path):
    inst = make(n=120, m=48, k=8, slots=6, seed=4)
    objs = {
        w: api.solve(inst, "bp-highs", warm=w, output=str(tmp_path)).objective
        for w in ("auto", "logical", "previous", "cold")
    }
    assert max(objs.values()) - min(objs.values()) <= 1e-8 * objs["cold"]
    with pytest.raises(ValueError):
        from mobopt.solvers.l1_recovery import bp_highs_columns

        bp_highs_columns(inst.sensing, inst.recovery_data, warm="hot")


@pytest.mark.solver
def test_greedy_pursuits_recover_sparse_signals_and_never_beat_basis_pursuit(tmp_path):
    for seed in (1, 2, 3):
        inst = make(n=128, m=64, k=5, slots=5, amplitudes="gaussian", seed=seed)
        bp = api.solve(inst, "bp-highs", output=str(tmp_path))
        for method in ("omp", "cosamp"):
            r = api.solve(inst, method, output=str(tmp_path))
            if r.status == Status.FEASIBLE:
                assert r.verified
                # basis pursuit is the minimum l1 norm among all data-consistent estimates
                assert r.objective >= bp.objective - 1e-7 * bp.objective
            assert r.bound is None
        omp = api.solve(inst, "omp", output=str(tmp_path))
        assert (
            omp.status == Status.FEASIBLE and omp.solution["relative_error"] < 1e-9
        )  # k = 5: OMP succeeds
        cos = api.solve(inst, "cosamp", sparsity=5, output=str(tmp_path))
        assert cos.status == Status.FEASIBLE and cos.solution["relative_error"] < 1e-9


@pytest.mark.solver
def test_omp_batched_equals_column_by_column():
    from mobopt.solvers.l1_recovery import omp_columns

    inst = make(n=96, m=40, k=9, slots=7, amplitudes="sign", seed=8)
    a, y = inst.sensing, inst.recovery_data
    tol = np.full(inst.slots, 1e-9)
    batched = omp_columns(a, y, tol, cap=20)
    for t in range(inst.slots):
        single = omp_columns(a, y[:, [t]], tol[[t]], cap=20)
        assert np.allclose(single.s[:, 0], batched.s[:, t], atol=1e-10)
        assert single.iterations[0] == batched.iterations[t]


@pytest.mark.solver
def test_noisy_data_socp_lasso_and_bp(tmp_path):
    inst = load_instance("l1-noisy-haar")
    eps = inst.epsilon
    socp = api.solve(inst, "socp", output=str(tmp_path))
    lasso = api.solve(inst, "lasso", output=str(tmp_path))
    bp = api.solve(inst, "bp-highs", output=str(tmp_path))
    assert socp.status == Status.OPTIMAL and socp.verified
    assert socp.metrics["max_residual"] <= eps * (1 + 1e-6)
    for r in (lasso, bp):
        assert (
            r.verified
            and r.status == Status.FEASIBLE
            and r.metrics["max_residual"] <= eps * (1 + 1e-6)
        )
        assert (
            r.objective >= socp.bound - 1e-7 * socp.bound
        )  # nothing beats the certified SOCP bound
        assert r.bound <= socp.objective + 1e-7 * socp.objective
    assert (
        lasso.objective <= socp.objective * 1.01
    )  # the lambda search lands on the Pareto curve near eps
    assert bp.mip_gap > 0.01  # interpolating the noise costs l1 norm, and the certificate shows it
    assert socp.solution["relative_error"] < 0.1 and socp.solution["support_recall"] >= 0.95


@pytest.mark.solver
@pytest.mark.parametrize("method", ["bp-highs", "bp-clarabel", "socp"])
def test_time_limit_returns_incumbent_and_bound(method, tmp_path):
    inst = make(n=100, m=50, k=6, slots=5, seed=6)
    res = api.solve(inst, method, time_limit=1e-9, output=str(tmp_path))
    assert res.stop == Stop.TIME_LIMIT and res.status == Status.FEASIBLE
    assert res.bound is not None and res.bound <= res.objective
    assert res.verified is True and "not solved" in res.message


@pytest.mark.solver
def test_real_readings_error_against_best_k_and_m_term(tmp_path):
    doc = {
        "problem": "l1-recovery",
        "name": "intel-24",
        "readings": ["l1-intelTemperatureTrain.csv"],
        "slots": 24,
        "measurements": 25,
        "basis": "dct",
    }
    from mobopt.instances.schema import BUNDLED_DIR

    inst = instance_from_dict(doc, base_dir=BUNDLED_DIR)
    res = api.solve(inst, "bp-highs", output=str(tmp_path))
    assert res.status == Status.OPTIMAL and res.verified
    s_true = inst.true_coefficients
    mask = np.zeros_like(s_true, dtype=bool)
    np.put_along_axis(mask, np.argsort(-np.abs(s_true), axis=0)[: inst.measurements], True, axis=0)
    best_m = np.linalg.norm(np.where(mask, 0, s_true)) / np.linalg.norm(s_true)
    # a simplex vertex has at most M nonzeros, so it cannot beat the best M-term approximation
    assert res.solution["relative_error"] >= best_m - 1e-9
    assert res.solution["relative_error"] < 1.0
    assert res.metrics["kterm_k"] == math.floor(weak_threshold(0.5) * 25)
    assert 1.0 < res.metrics["error_to_kterm"] < 4.0


@pytest.mark.solver
def test_phase_transition_single_point_margins(tmp_path):
    """N = 200, delta = 0.5, +-1 amplitudes: success at 0.75 rho_W M, failure at 1.25 rho_W M."""
    from mobopt.solvers.l1_recovery import bp_highs_columns

    n, m = 200, 100
    rho = weak_threshold(0.5)
    rates = {}
    for factor in (0.75, 1.25):
        inst = make(n=n, m=m, k=int(round(factor * rho * m)), slots=20, basis="identity", seed=21)
        run = bp_highs_columns(inst.sensing, inst.recovery_data)
        err = np.linalg.norm(run.s - inst.true_coefficients, axis=0) / np.linalg.norm(
            inst.true_coefficients, axis=0
        )
        rates[factor] = float(np.mean(err <= 1e-3))
    assert rates[0.75] >= 0.8 and rates[1.25] <= 0.2


@pytest.mark.solver
def test_cli_end_to_end(tmp_path, monkeypatch, capsys):
    from mobopt.cli import main

    monkeypatch.chdir(tmp_path)
    assert (
        main(
            [
                "generate",
                "l1-recovery",
                "--seed",
                "3",
                "--nodes",
                "48",
                "--measurements",
                "24",
                "--slots",
                "3",
                "-o",
                "g.yaml",
            ]
        )
        == 0
    )
    assert main(["solve", "g.yaml", "--json", "r.json"]) == 0
    data = json.loads((tmp_path / "r.json").read_text())
    assert data["status"] == "optimal" and data["verified"] is True and data["method"] == "bp-highs"
    assert set(("relative_error", "support_recall", "recovered_file")) <= set(data["solution"])
    # nothing asked: the recovered matrix goes to a temporary folder, never the working directory
    assert not list(tmp_path.glob("*.csv")) and Path(data["solution"]["recovered_file"]).exists()
    assert (
        main(
            [
                "compare",
                "g.yaml",
                "--methods",
                "bp-highs,omp,cosamp",
                "--option",
                "output=out/",
                "--json",
                "c.json",
                "--plot",
                "c.png",
            ]
        )
        == 0
    )
    assert len(json.loads((tmp_path / "c.json").read_text())) == 3 and (tmp_path / "c.png").exists()
    assert len(list((tmp_path / "out").glob("*.csv"))) == 4  # three estimates and one certificate
    assert main(["plot", "g.yaml", "--result", "r.json", "-o", "p.png"]) == 0
    capsys.readouterr()
    assert main(["show", "l1-tiny-dct", "--formulation"]) == 0
    text = capsys.readouterr().out
    for phrase in ("build_basis_pursuit", "build_bpdn_socp", "build_lasso", "(measure)", "rho_W"):
        assert phrase in text
    assert main(["export", "l1-tiny-dct", "--lp", "bp.lp"]) == 0
    lp = (tmp_path / "bp.lp").read_text()
    assert "measure" in lp and lp.count("u(") >= 64 * 4


@pytest.mark.slow
def test_phase_transition_fifty_percent_point_near_rho_w():
    """bp-highs at N = 200, delta = 0.5: the fitted 50 % point lies within [0.97, 1.07] rho_W
    (PROBLEMS.md measured 1-2.5 % above rho_W at this N; 60 signals per k)."""
    from benchmarks.l1_speed import run_phase

    res = run_phase(
        scale=0.3, deltas=[0.5], methods=["bp-highs"], amplitudes=["sign"], bootstrap=50
    )
    (fit,) = res["fits"]
    assert 0.97 <= fit["ratio"] <= 1.07


@pytest.mark.solver
def test_conic_helper_solves_and_maps_to_a_result():
    import cvxpy as cp

    from mobopt.solvers.conic import conic_result, solve_conic

    x = cp.Variable(2)
    prob = cp.Problem(cp.Minimize(cp.sum(x)), [x >= 1, x[0] + 2 * x[1] >= 4])
    out = solve_conic(prob, solver="clarabel")
    assert out.status == Status.OPTIMAL and out.objective == pytest.approx(2.5, rel=1e-7)
    res = conic_result(
        out, problem_id="toy", instance="lp", method="clarabel", solution={"x": list(x.value)}
    )
    assert res.status == Status.OPTIMAL and res.bound == res.objective and res.solver == "clarabel"
    assert res.solver_version not in ("", "unavailable")
    infeasible = cp.Problem(cp.Minimize(cp.sum(x)), [x >= 1, cp.sum(x) <= 1])
    bad = solve_conic(infeasible, solver="clarabel")
    assert bad.status == Status.INFEASIBLE and not bad.has_solution
    res = conic_result(bad, problem_id="toy", instance="lp", method="clarabel", solution={})
    assert res.solution is None and res.objective is None
    qp = cp.Problem(cp.Minimize(cp.sum_squares(x - 3)), [x <= 2])
    out = solve_conic(qp, solver="osqp", solver_options={"eps_abs": 1e-9, "eps_rel": 1e-9})
    assert out.status == Status.OPTIMAL and out.objective == pytest.approx(2.0, abs=1e-6)
