"""The paired precision run and the lattice analysis of the l1 benchmark (benchmarks.l1_speed)."""

import math

import pytest


@pytest.mark.unit
def test_lattice_crossing_interpolates_logit_between_the_bracketing_k():
    from benchmarks.l1_speed import _lattice_crossing

    c = _lattice_crossing([2, 3, 4, 5], [0.98, 0.8, 0.4, 0.1])
    assert (c["k_below"], c["k_above"]) == (3, 4)
    l0, l1 = math.log(0.8 / 0.2), math.log(0.4 / 0.6)
    assert c["k50_logit_interp"] == pytest.approx(3 + l0 / (l0 - l1))
    assert c["k50_linear_interp"] == pytest.approx(3.75)
    assert _lattice_crossing([1, 2], [0.9, 0.6]) == {}  # never below 1/2: no crossing


@pytest.mark.solver
def test_paired_run_outcomes_agree_and_match_the_exact_probability():
    from benchmarks.l1_speed import paired_lattice, run_paired
    from mobopt.physics.phase_transition import bp_success_probability

    res = run_paired(n=40, delta=0.25, ks=(2, 4), trials=80, bootstrap=20)
    assert res["m"] == 10
    for row in res["rows"]:
        strict = row["strict"]
        assert strict["agree"] == row["trials"]  # support and signs alone decide exact recovery
        assert strict["sign"]["successes"] == strict["gaussian"]["successes"]
        assert row["unsolved_lps"] == 0
        lo, hi = strict["sign"]["clopper_pearson95"]
        assert lo <= strict["sign"]["p"] <= hi
        p = bp_success_probability(40, 10, row["k"])
        assert abs(strict["sign"]["p"] - p) < 4 * math.sqrt(p * (1 - p) / row["trials"]) + 1e-3
        if strict["sign"][
            "successes"
        ]:  # recovered columns are exact to round-off, failures far off
            assert strict["sign"]["max_error_success"] < 1e-9
    assert res["rows"][0]["strict"]["sign"]["p"] > res["rows"][1]["strict"]["sign"]["p"]
    lat = paired_lattice(res)
    assert "logistic" in lat and lat["logistic"]["dof"] == 0
