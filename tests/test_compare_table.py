"""compare never aborts once methods run; the table's gap is to the best proven bound."""

from __future__ import annotations

import json
import math

import pytest

from mobopt import api
from mobopt.cli import main

pytestmark = pytest.mark.solver


@pytest.fixture(scope="module")
def fixed7():
    return api.load("svpp-fixed7")


def test_out_of_range_method_named_gets_an_error_row(fixed7):
    res = api.compare(fixed7, ["held-karp", "thesis"], max_n=5)
    by = {r.method: r for r in res}
    assert by["held-karp"].status.value == "error"
    assert "max_n = 5" in by["held-karp"].message
    assert by["thesis"].status.value == "feasible" and by["thesis"].verified


def test_default_list_leaves_out_of_range_methods_out_and_says_why(fixed7):
    res = api.compare(fixed7, max_n=5)  # held-karp and brute-force declare n <= max_n
    ran = [r.method for r in res]
    assert "held-karp" not in ran and "brute-force" not in ran and "thesis" in ran
    assert [name for name, _ in res.skipped] == ["held-karp", "brute-force"]
    assert all("n = 7" in why for _, why in res.skipped)
    _, notes = api.comparison_rows(res)
    assert any(n.startswith("held-karp: left out (n = 7") for n in notes)


def test_cli_compare_keeps_the_other_rows(tmp_path, capsys, fixed7):
    out = tmp_path / "r.json"
    rc = main(
        [
            "compare",
            "svpp-fixed7",
            "--methods",
            "held-karp,brute-force",
            "--option",
            "max_n=7",
            "--json",
            str(out),
        ]
    )
    rows = json.loads(out.read_text())
    # max_n = 7 fits held-karp (n = 7) and brute-force: both optimal
    assert rc == 0 and [r["status"] for r in rows] == ["optimal", "optimal"]
    rc = main(
        [
            "compare",
            "svpp-fixed7",
            "--methods",
            "held-karp,thesis",
            "--option",
            "max_n=6",
            "--json",
            str(out),
        ]
    )
    rows = json.loads(out.read_text())
    assert rc == 1 and [r["status"] for r in rows] == ["error", "feasible"]
    assert "held-karp: not run" in capsys.readouterr().out


def test_gap_is_to_the_best_proven_bound_and_json_keeps_the_own_one(fixed7):
    res = api.compare(fixed7, ["held-karp", "thesis"])
    hk, th = res
    assert hk.status.value == "optimal"
    bound, who = api.best_bound(res)
    assert who == "held-karp" and bound == pytest.approx(hk.objective)
    rows, notes = api.comparison_rows(res)
    gap_col = api.COMPARISON_HEADER.index("gap")
    expected = (th.objective - hk.objective) / th.objective
    assert float(rows[1][gap_col]) == pytest.approx(expected, rel=2e-3)
    # the JSON keeps the heuristic's gap to its own (weaker) bound
    own = th.to_json()["gap"]
    assert own == pytest.approx((th.objective - th.bound) / th.objective)
    assert own > expected
    assert any(n.startswith("best proven bound") and "held-karp" in n for n in notes)


def test_gap_to_edge_cases():
    assert api.gap_to(0.0, 5.0, "max") == math.inf
    assert api.format_value(math.inf, 3) == "∞"
    assert api.gap_to(5.0, 5.0, "max") == 0.0
    assert api.gap_to(6.0, 5.0, "max") == 0.0  # never negative
    assert api.gap_to(None, 5.0, "max") is None
    assert api.gap_to(10.0, 8.0, "min") == pytest.approx(0.2)


def test_restricted_exact_is_marked_and_not_the_best_bound():
    inst = api.load("cluster-protocol-small")
    res = api.compare(inst, ["exact", "leach"])
    rows, notes = api.comparison_rows(res)
    assert rows[0][1] == "exact*"
    assert api.best_bound(res) == (None, None)  # the frozen-clustering LP bounds nothing else
    assert any("restricted model" in n for n in notes)


def test_bench_help_lists_every_runner_option():
    from mobopt.benchmarks.runner import _EXTRA
    from mobopt.cli import BENCH_EXTRA_HELP, build_parser

    sub = build_parser()._subparsers._group_actions[0].choices["bench"]
    flags = {s for a in sub._actions for s in a.option_strings}
    for key in _EXTRA:
        flag = "--" + key.replace("_", "-")
        assert flag in flags or flag in BENCH_EXTRA_HELP, flag


def test_a_failure_outside_the_method_still_gives_a_row(fixed7, monkeypatch):
    real = api.verify

    def judge(inst, result, **kw):
        if result.method == "thesis":
            raise RuntimeError("evaluator broke")
        return real(inst, result, **kw)

    monkeypatch.setattr(api, "verify", judge)
    res = api.compare(fixed7, ["thesis", "held-karp"])
    assert [r.status.value for r in res] == ["error", "optimal"]
    assert "evaluator broke" in res[0].message


def test_notebook_table_shows_the_same_gaps(fixed7):
    res = api.compare(fixed7, ["held-karp", "thesis"])
    gaps = res.table_gaps()
    hk, th = res
    assert gaps[0] == 0.0 and gaps[1] == pytest.approx((th.objective - hk.objective) / th.objective)
    page = res._repr_html_()
    assert f"{100 * gaps[1]:.3g} %" in page and f"{100 * th.gap:.3g} %" not in page
