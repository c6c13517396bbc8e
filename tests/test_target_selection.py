"""Target bus-stop selection (thesis ch. 7): probabilities, exact model, heuristics, simulator."""

import itertools
import json
import math

import numpy as np
import pytest
from scipy import integrate, stats

from mobopt import api
from mobopt.core.errors import InstanceError
from mobopt.core.results import Status
from mobopt.instances.schema import BUNDLED_DIR, read_yaml
from mobopt.instances.target_selection import (
    FEASIBILITY_RTOL,
    Distribution,
    bvn_cdf,
    evaluate_target_selection,
    gaussian_delivery,
    general_delivery,
    generate_target_selection,
    radio_energy,
    simulate_delivery,
)
from mobopt.problems import instance_from_dict, instance_to_dict
from mobopt.solvers.target_selection import greedy_cover, simulate_target_selection


def _doc(cands, **kw):
    doc = {
        "problem": "target-selection",
        "name": kw.pop("name", "t"),
        "delta": 90.0,
        "alpha": 0.99,
        "beta": 1.0,
        "candidates": cands,
    }
    doc.update(kw)
    return doc


def _random_doc(rng, n, model="exact"):
    cands = []
    for i in range(n):
        cands.append(
            {
                "id": f"S{i}",
                "cost": float(np.round(rng.uniform(0.002, 0.03), 5)),
                "hops": int(rng.integers(1, 34)),
                "line": str(int(rng.integers(0, 3))),
                "arrival": {"mean": float(rng.uniform(-10, 120)), "std": float(rng.uniform(1, 40))},
                "stop": {"mean": float(rng.uniform(5, 40)), "std": float(rng.uniform(0.5, 10))},
            }
        )
    return _doc(
        cands,
        alpha=float(rng.choice([0.9, 0.97, 0.99, 0.997])),
        probability_model=model,
        name=f"rand{n}-{model}",
    )


def brute_force(inst):
    """Cheapest subset meeting alpha under the instance's model, by enumeration (None if none)."""
    _, q = inst.success()
    target = -math.log1p(-inst.alpha) * (1 - FEASIBILITY_RTOL)
    best = None
    el = [int(i) for i in np.flatnonzero(inst.eligible)]
    with np.errstate(divide="ignore"):
        logq = np.log(q)
    for r in range(1, len(el) + 1):
        for S in itertools.combinations(el, r):
            if -np.sum(logq[list(S)]) >= target:
                c = float(np.sum(inst.costs[list(S)]))
                if best is None or c < best:
                    best = c
    return best


# ---------------------------------------------------------------------------------- probabilities


@pytest.mark.unit
def test_bivariate_normal_against_quadrature_including_tails_and_zeros():
    rng = np.random.default_rng(7)
    hs = np.r_[rng.normal(0, 3, 6), 0.0, 0.0, -8.0, 10.0, 5.0]
    ks = np.r_[rng.normal(0, 3, 6), 0.0, 1.3, -9.0, -12.0, -7.0]
    rs = np.r_[rng.uniform(-0.999, 0.999, 6), 0.5, -0.7, 0.99, 0.99, 0.99]
    got = bvn_cdf(hs, ks, rs)
    for h, k, r, g in zip(hs, ks, rs, got):
        s = math.sqrt(1 - r * r)
        ref = integrate.quad(
            lambda u: stats.norm.pdf(u) * stats.norm.cdf((k - r * u) / s),
            -np.inf,
            h,
            epsabs=0,
            epsrel=1e-12,
            limit=200,
        )[0]
        assert g == pytest.approx(ref, rel=1e-6, abs=1e-16)
    assert bvn_cdf(0.0, 0.0, 0.5)[0] == pytest.approx(0.25 + math.asin(0.5) / (2 * math.pi))
    assert bvn_cdf(1.0, 2.0, 1.0)[0] == pytest.approx(stats.norm.cdf(1.0))


@pytest.mark.unit
def test_exact_gaussian_probability_equals_the_defining_integral():
    rng = np.random.default_rng(11)
    for _ in range(8):
        mx, sx, my, sy = (
            rng.uniform(-20, 150),
            rng.uniform(0.5, 60),
            rng.uniform(0, 40),
            rng.uniform(0.1, 10),
        )
        tau, D = rng.uniform(0, 90), 90.0
        p, q = gaussian_delivery(mx, sx, my, sy, tau, D)
        ref = integrate.quad(
            lambda x: stats.norm.pdf(x, mx, sx) * stats.norm.sf(tau - x, my, sy),
            -np.inf,
            D,
            epsabs=1e-15,
            epsrel=1e-12,
            limit=200,
        )[0]
        assert p[0] == pytest.approx(ref, rel=1e-8, abs=1e-14)
        assert p[0] + q[0] == pytest.approx(1.0, abs=1e-14)
        # the generic quadrature path agrees with the closed form
        pg, qg = general_delivery(Distribution(mx, sx), Distribution(my, sy), tau, D)
        assert pg == pytest.approx(p[0], abs=1e-10)
        assert qg == pytest.approx(q[0], rel=1e-5, abs=1e-14)


@pytest.mark.unit
def test_thesis_formula_is_provably_off_when_the_bus_cannot_be_caught():
    # bus due exactly at the deadline, leaves at once, UM arrives at the deadline:
    # exact P = P(X = delta) = 0, the printed formula gives 1/4 + 1/4 = 1/2
    p_e, _ = gaussian_delivery(90.0, 20.0, 0.0, 0.0, 90.0, 90.0, "exact")
    p_t, q_t = gaussian_delivery(90.0, 20.0, 0.0, 0.0, 90.0, 90.0, "thesis")
    assert p_e[0] == 0.0
    assert p_t[0] == pytest.approx(0.5) and q_t[0] == pytest.approx(0.5)
    # with Y = 0 the gap is F_X(tau) [(1 - F_X(tau)) + (1 - F_X(delta))] in closed form
    rng = np.random.default_rng(3)
    for _ in range(20):
        mx, sx, tau = rng.uniform(0, 120), rng.uniform(1, 40), rng.uniform(0, 90)
        Ft, Fd = stats.norm.cdf(tau, mx, sx), stats.norm.cdf(90.0, mx, sx)
        pe = gaussian_delivery(mx, sx, 0.0, 0.0, tau, 90.0, "exact")[0][0]
        pt = gaussian_delivery(mx, sx, 0.0, 0.0, tau, 90.0, "thesis")[0][0]
        assert pe == pytest.approx(Fd - Ft, abs=1e-12)
        assert pt - pe == pytest.approx(Ft * ((1 - Ft) + (1 - Fd)), abs=1e-12)


@pytest.mark.unit
def test_thesis_formula_never_below_exact_for_gaussians():
    rng = np.random.default_rng(5)
    n = 2000
    args = (
        rng.uniform(-30, 200, n),
        rng.uniform(0.5, 60, n),
        rng.uniform(0, 40, n),
        rng.uniform(0.1, 10, n),
        rng.uniform(0, 90, n),
        90.0,
    )
    pe, _ = gaussian_delivery(*args, "exact")
    pt, _ = gaussian_delivery(*args, "thesis")
    assert np.all(pt >= pe - 1e-12)
    assert np.mean(pt - pe > 1e-3) > 0.2  # and often clearly above


@pytest.mark.solver
def test_degenerate_probabilities_are_finite_and_capped():
    inst = api.load("target-selection-degenerate")
    p, q = inst.success("exact")
    ids = inst.ids
    assert p[ids.index("fixed-sure")] == 1.0 and q[ids.index("fixed-sure")] == 0.0
    assert q[ids.index("float-sure")] == 0.0  # underflows in double precision
    assert p[ids.index("never")] == 0.0
    assert 0 < p[ids.index("at-deadline")] < 1  # tau = delta is still eligible
    assert inst.eligible[ids.index("at-deadline")]
    w = inst.weights()
    assert np.all(np.isfinite(w)) and w.max() == pytest.approx(inst.requirement)
    assert w[ids.index("never")] == 0.0
    res = api.solve(inst)
    assert res.status == Status.OPTIMAL and res.verified
    assert res.solution["probability"] == 1.0
    text = json.dumps(res.to_json(), allow_nan=False)
    assert "Infinity" not in text and "NaN" not in text


@pytest.mark.unit
def test_stops_beyond_the_deadline_are_ineligible():
    inst = instance_from_dict(
        _doc(
            [
                {
                    "id": "near",
                    "cost": 1.0,
                    "hops": 30,
                    "arrival": {"mean": 60, "std": 10},
                    "stop": {"mean": 40, "std": 5},
                },
                {
                    "id": "far",
                    "cost": 0.1,
                    "hops": 31,
                    "arrival": {"mean": 10, "std": 1},
                    "stop": {"mean": 300, "std": 1},
                },
            ]
        )
    )
    assert list(inst.eligible) == [True, False]
    assert inst.success("exact")[0][1] == 0.0 and inst.success("thesis")[0][1] == 0.0
    ev = evaluate_target_selection(inst, {"selected": ["far"]})
    assert not ev.feasible and any("deadline" in v for v in ev.violations)


# ---------------------------------------------------------------------------------- exact model


@pytest.mark.solver
@pytest.mark.parametrize("model", ["exact", "thesis"])
def test_exact_matches_brute_force_on_random_small_instances(model):
    rng = np.random.default_rng(2024 if model == "exact" else 2025)
    seen_feasible = seen_infeasible = 0
    for _t in range(10):
        inst = instance_from_dict(_random_doc(rng, int(rng.integers(6, 13)), model))
        best = brute_force(inst)
        res = api.solve(inst, "exact")
        if best is None:
            seen_infeasible += 1
            assert res.status == Status.INFEASIBLE
            assert 0 <= res.metrics["best_achievable_probability"] < inst.alpha
            continue
        seen_feasible += 1
        assert res.status == Status.OPTIMAL and res.verified, res.message
        assert res.objective == pytest.approx(best, rel=1e-9, abs=1e-12)
        mat = api.solve(inst, "exact", backend="highspy")
        assert mat.status == Status.OPTIMAL and mat.verified
        assert mat.objective == pytest.approx(best, rel=1e-9, abs=1e-12)
        gr = api.solve(inst, "greedy")
        assert gr.verified and gr.objective >= res.objective - 1e-12
        assert gr.bound <= res.objective + 1e-12  # the LP bound is a real lower bound
    assert seen_feasible >= 4


@pytest.mark.solver
def test_small_bundled_instances_and_the_thesis_model_underestimates_risk():
    ex = api.solve(api.load("target-selection-small"))
    th = api.solve(api.load("target-selection-small-thesis"))
    assert ex.objective == pytest.approx(brute_force(api.load("target-selection-small")))
    assert th.objective == pytest.approx(brute_force(api.load("target-selection-small-thesis")))
    # the thesis model thinks its cheaper set meets alpha; under the exact model it does not
    assert th.objective < ex.objective
    assert th.metrics["probability_thesis"] >= 0.99 > th.metrics["probability_exact"]
    assert th.solution["probability"] == pytest.approx(th.metrics["probability_exact"])
    assert not th.metrics["meets_alpha_exact"]


@pytest.mark.solver
def test_pyomo_and_highspy_paths_agree_on_a_generated_instance():
    inst = instance_from_dict(generate_target_selection(seed=4, stops=300, include_sensors=False))
    a = api.solve(inst, "exact")
    b = api.solve(inst, "exact", backend="highspy")
    assert a.status == b.status == Status.OPTIMAL
    assert a.objective == pytest.approx(b.objective, rel=1e-9)
    assert a.verified and b.verified
    assert b.metrics["reduced_columns"] <= int(np.sum(inst.eligible & (inst.weights() > 0)))


def _best_achievable_by_quadrature(path) -> float:
    """1 - prod(1 - P_i) over the stops reachable in time, each P_i = P(X <= delta, X + Y >= tau)
    integrated directly from the instance file (an oracle independent of the package's code)."""
    from scipy import integrate, stats

    doc = read_yaml(path)
    delta, beta = doc["delta"], doc["beta"]
    miss = 1.0
    for c in doc["candidates"]:
        tau = 3 * beta * c["hops"]
        if tau > delta:
            continue
        x = stats.norm(c["arrival"]["mean"], c["arrival"]["std"])
        y = stats.norm(c["stop"]["mean"], c["stop"]["std"])
        p, _ = integrate.quad(
            lambda s: x.pdf(s) * y.sf(tau - s), -np.inf, delta, epsabs=1e-13, epsrel=1e-12
        )
        miss *= 1.0 - p
    return 1.0 - miss


@pytest.mark.solver
def test_infeasible_reports_best_probability_and_fallback_only_on_request():
    inst = api.load("target-selection-infeasible")
    best = _best_achievable_by_quadrature(BUNDLED_DIR / "target-selection-infeasible.yaml")
    res = api.solve(inst)
    assert res.status == Status.INFEASIBLE and res.solution is None
    assert res.metrics["best_achievable_probability"] == pytest.approx(best, rel=1e-8)
    eligible = [inst.ids[i] for i in np.flatnonzero(inst.eligible)]
    assert 4 not in eligible  # 3 * 25 hops > 60 s
    allr = api.solve(inst, on_infeasible="select-all")
    assert allr.status == Status.INFEASIBLE and allr.solution["selected"] == inst.ids
    el = api.solve(inst, on_infeasible="select-eligible")
    assert el.solution["selected"] == eligible
    assert el.solution["probability"] == pytest.approx(best, rel=1e-8)
    gr = api.solve(inst, "greedy")
    assert gr.status == Status.INFEASIBLE
    json.dumps(allr.to_json(), allow_nan=False)


@pytest.mark.unit
def test_greedy_cover_clean_up_and_completion():
    c = np.array([1.0, 1.0, 10.0, 3.0])
    w = np.array([0.6, 0.5, 1.0, 1.0])
    sel, lp = greedy_cover(c, w, 1.0, np.ones(4, bool))
    # ratio order 0, 1 (covers, cost 2); the completion after item 0 is item 3 (cost 4) -> keep {0, 1}
    assert sel == [0, 1] and lp == pytest.approx(1.0 + 1.0 * 0.4 / 0.5)
    # redundancy clean-up: a late big item makes the early small ones redundant
    c2 = np.array([0.1, 5.0, 1.0])
    w2 = np.array([0.3, 0.35, 1.0])
    sel2, _ = greedy_cover(c2, w2, 1.0, np.ones(3, bool))
    assert sel2 == [2]
    assert greedy_cover(c2, w2 * 0.1, 1.0, np.ones(3, bool))[0] is None


@pytest.mark.solver
def test_baselines_on_the_thesis_setting():
    inst = api.load("target-selection-thesis")
    ex = api.solve(inst)
    assert ex.status == Status.OPTIMAL and ex.verified
    st = api.solve(inst, "stash")
    # Stash picks one stop per line that the UM can reach
    lines = [inst.candidates[inst.index[s]].line for s in st.solution["selected"]]
    assert sorted(lines) == sorted({c.line for c in inst.candidates})
    for s in st.solution["selected"]:
        i = inst.index[s]
        same = [
            j
            for j, c in enumerate(inst.candidates)
            if c.line == inst.candidates[i].line and inst.eligible[j]
        ]
        assert inst.costs[i] == min(inst.costs[same])
    assert st.metrics["probability_exact"] < inst.alpha
    um = api.solve(inst, "umdpc")
    # the stop durations matter here: without them alpha looks out of reach
    assert um.status == Status.NO_SOLUTION and "infeasible" in um.message
    um_all = api.solve(inst, "umdpc", on_infeasible="select-all")
    assert um_all.solution["selected"] == inst.ids and um_all.objective > ex.objective


# ---------------------------------------------------------------------------------- simulation


@pytest.mark.solver
def test_simulation_matches_exact_probability_not_the_thesis_formula():
    inst = api.load("target-selection-small-thesis")
    th = api.solve(inst)  # the thesis model's own choice: {A1}
    sim = simulate_delivery(
        inst, th.solution["selected"], trials=200_000, seed=12, confidence=0.999
    )
    assert sim["exact_in_ci"], sim
    assert not sim["thesis_in_ci"], sim
    assert sim["rsd"] < inst.alpha  # the thesis's promise fails in simulation
    assert sim["rpu_exact_in_ci"]
    ex_inst = api.load("target-selection-small")
    ex = api.solve(ex_inst)
    sim2 = simulate_delivery(
        ex_inst, ex.solution["selected"], trials=200_000, seed=13, confidence=0.999
    )
    assert sim2["exact_in_ci"] and sim2["rpu_exact_in_ci"]
    assert sim2["predicted_rsd_exact"] == pytest.approx(ex.solution["probability"])


@pytest.mark.solver
def test_simulation_with_non_gaussian_and_fixed_times():
    inst = api.load("target-selection-degenerate")
    sim = simulate_delivery(
        inst,
        ["plain", "skewed", "uniform", "at-deadline"],
        trials=100_000,
        seed=1,
        confidence=0.999,
    )
    assert sim["rpu_exact_in_ci"]
    for sid in ("skewed", "uniform", "at-deadline"):
        p = inst.success("exact")[0][inst.index[sid]]
        assert abs(sim["pickups_per_target"][sid] - p) < 4 * math.sqrt(p * (1 - p) / 100_000) + 1e-9
    sure = simulate_delivery(inst, ["fixed-sure"], trials=1000, seed=1)
    assert sure["rsd"] == 1.0 and sure["exact_in_ci"]
    never = simulate_delivery(inst, ["never"], trials=1000, seed=1)
    assert never["rsd"] == 0.0 and never["predicted_rsd_exact"] == 0.0


@pytest.mark.solver
def test_simulate_action_runs_all_methods_and_is_seeded():
    inst = api.load("target-selection-small")
    a = simulate_target_selection(inst, None, trials=5000, seed=4)
    b = simulate_target_selection(inst, None, trials=5000, seed=4)
    assert [r.get("rsd") for r in a["runs"]] == [r.get("rsd") for r in b["runs"]]
    methods = [r["method"] for r in a["runs"]]
    assert methods[:2] == ["exact", "exact (thesis model)"] and "stash" in methods
    assert "RSD sim" in a["text"]
    json.dumps({k: v for k, v in a.items() if k != "text"}, allow_nan=False)
    with pytest.raises(InstanceError, match="simulate.bogus"):
        simulate_target_selection(inst, None, trials=10, seed=0, bogus=1)


# ---------------------------------------------------------------------------------- data, generator


@pytest.mark.unit
def test_round_trip_and_generator_setting():
    doc = generate_target_selection(seed=2)
    inst = instance_from_dict(doc)
    assert inst.n == 37 and len({c.line for c in inst.candidates}) == 5
    assert sorted(ln.headway for ln in inst.lines) == [360.0, 480.0, 600.0, 780.0, 900.0]
    assert inst.delta == 90.0 and inst.alpha == 0.997 and inst.beta == 1.0
    assert inst.sensors.positions.shape == (400, 2)
    back = instance_from_dict(instance_to_dict(inst))
    assert instance_to_dict(back) == instance_to_dict(inst)
    assert np.array_equal(back.success()[0], inst.success()[0])
    assert generate_target_selection(seed=2) == doc  # seeded
    # costs follow the first-order radio model: at least one hop's energy, at most hops * the longest hop's
    e_min = float(radio_energy(4000, 0.0))
    e_max = float(radio_energy(4000, 200.0))
    for c in inst.candidates:
        assert c.hops * e_min <= c.cost <= c.hops * e_max * (1 + 1e-5)


@pytest.mark.unit
def test_radio_model_regimes():
    assert float(radio_energy(1, 50.0)) == pytest.approx(50e-9 + 10e-12 * 2500)
    assert float(radio_energy(1, 100.0)) == pytest.approx(50e-9 + 0.0013e-12 * 1e8)


@pytest.mark.unit
@pytest.mark.parametrize(
    "patch,field,msg",
    [
        (
            {
                "candidates": [
                    {
                        "id": 1,
                        "cost": 1,
                        "hops": 1,
                        "arrival": {"mean": 1, "std": -1},
                        "stop": {"mean": 1, "std": 1},
                    }
                ]
            },
            "candidates[0].arrival.std",
            "must be >= 0",
        ),
        ({"alpha": 1.0}, "alpha", "must be < 1"),
        ({"alpha": 0.0}, "alpha", "must be > 0"),
        ({"probability_model": "thesys"}, "probability_model", "did you mean 'thesis'"),
        ({"deltta": 3}, "deltta", "unknown key"),
        (
            {
                "candidates": [
                    {
                        "id": 1,
                        "cost": 1,
                        "hops": 1,
                        "arival": {"mean": 1, "std": 1},
                        "stop": {"mean": 1, "std": 1},
                    }
                ]
            },
            "candidates[0].arival",
            "unknown key",
        ),
        (
            {
                "candidates": [
                    {
                        "id": 1,
                        "cost": 1,
                        "hops": 1,
                        "arrival": {"mean": 1, "std": 1, "dist": "cauchy"},
                        "stop": {"mean": 1, "std": 1},
                    }
                ]
            },
            "candidates[0].arrival.dist",
            "must be one of",
        ),
        (
            {
                "candidates": [
                    {
                        "id": 1,
                        "cost": 1,
                        "hops": 1,
                        "arrival": {"mean": -1, "std": 1, "dist": "gamma"},
                        "stop": {"mean": 1, "std": 1},
                    }
                ]
            },
            "candidates[0].arrival.mean",
            "must be > 0",
        ),
        (
            {
                "candidates": [
                    {
                        "id": 1,
                        "cost": -1,
                        "hops": 1,
                        "arrival": {"mean": 1, "std": 1},
                        "stop": {"mean": 1, "std": 1},
                    }
                ]
            },
            "candidates[0].cost",
            "must be >= 0",
        ),
        (
            {
                "candidates": [
                    {
                        "id": 1,
                        "cost": 1,
                        "hops": 1,
                        "arrival": {"mean": 1, "std": 1},
                        "stop": {"mean": 1, "std": 1},
                    },
                    {
                        "id": 1,
                        "cost": 1,
                        "hops": 1,
                        "arrival": {"mean": 1, "std": 1},
                        "stop": {"mean": 1, "std": 1},
                    },
                ]
            },
            "candidates[1].id",
            "duplicate",
        ),
    ],
)
def test_bad_input_names_the_field(patch, field, msg):
    doc = _doc(
        [
            {
                "id": 1,
                "cost": 1,
                "hops": 1,
                "arrival": {"mean": 1, "std": 1},
                "stop": {"mean": 1, "std": 1},
            }
        ]
    )
    doc.update(patch)
    with pytest.raises(InstanceError) as err:
        instance_from_dict(doc, file="bad.yaml")
    assert f"field '{field}'" in str(err.value) and msg in str(err.value)


@pytest.mark.slow
def test_speed_benchmark_10k_paths_agree():
    from benchmarks.target_selection_speed import run

    out = run(stops=10000, repeats=1, seed=1)
    assert out["candidates"] == 10000
    assert out["optima_agree"], out["objectives"]
    assert out["status"] == {"pyomo": "optimal", "highspy": "optimal"}
    assert out["objectives"]["greedy"] >= out["objectives"]["pyomo"] - 1e-12


@pytest.mark.unit
def test_completion_step_rescues_the_bad_case_of_the_plain_ratio_rule():
    # a covers almost everything at ratio ~1; b completes at ratio 1/M; d completes a cheaply
    # but has the lowest ratio. Ratio order + clean-up alone ends at b (cost M); OPT = a + d.
    M = 1000.0
    c = np.array([1.0, M, 2.0 / M])
    w = np.array([1.0 - 1.0 / M**2, 1.0, 1.0 / M**2])
    sel, lp = greedy_cover(c, w, 1.0, np.ones(3, bool))
    assert sel == [0, 2]
    assert float(np.sum(c[sel])) == pytest.approx(1.0 + 2.0 / M)
    assert lp <= float(np.sum(c[sel]))


@pytest.mark.solver
@pytest.mark.parametrize("backend", ["pyomo", "highspy"])
def test_tiny_time_limit_returns_a_result(backend):
    # a correlated knapsack (cost ~ weight) with a high alpha needs real branching
    rng = np.random.default_rng(0)
    cands = []
    for i in range(300):
        p = rng.uniform(0.05, 0.3)
        w = -math.log1p(-p)
        cands.append(
            {
                "id": i,
                "cost": float(round(w * (1 + rng.uniform(0, 0.05)), 6)),
                "hops": 1,
                "arrival": {"mean": float(90 - 10 * stats.norm.ppf(p)), "std": 10.0},
                "stop": {"mean": 1000.0, "std": 0.0},
            }
        )
    inst = instance_from_dict(_doc(cands, alpha=0.9999999, name="hard"))
    res = api.solve(inst, "exact", time_limit=0.02, backend=backend)
    assert res.stop.value == "time_limit"
    # an incumbent always (HiGHS's, or the ratio greedy's when HiGHS had none) and a valid bound
    assert res.status == Status.FEASIBLE and res.verified
    assert res.bound is not None and res.bound <= res.objective + 1e-9


@pytest.mark.solver
def test_no_stop_can_deliver_is_infeasible_for_every_method(tmp_path):
    inst = instance_from_dict(
        _doc(
            [
                {
                    "id": "late",
                    "cost": 1.0,
                    "hops": 40,
                    "arrival": {"mean": 5, "std": 1},
                    "stop": {"mean": 5, "std": 1},
                },
                {
                    "id": "never",
                    "cost": 1.0,
                    "hops": 1,
                    "arrival": {"mean": 500, "std": 0},
                    "stop": {"mean": 5, "std": 1},
                },
            ],
            delta=10.0,
        )
    )
    assert np.all(inst.weights() == 0)
    for backend in ("pyomo", "highspy"):
        res = api.solve(inst, "exact", backend=backend)
        assert res.status == Status.INFEASIBLE
        assert res.metrics["best_achievable_probability"] == 0.0
        assert math.copysign(1.0, res.metrics["best_achievable_probability"]) == 1.0  # not -0.0
        json.dumps(res.to_json(), allow_nan=False)
    assert api.solve(inst, "greedy").status == Status.INFEASIBLE
    assert api.solve(inst, "umdpc").status == Status.NO_SOLUTION
    api.export_model(inst, str(tmp_path / "m.lp"))  # a constant row, not a Pyomo error
    assert "reliability" in (tmp_path / "m.lp").read_text()
