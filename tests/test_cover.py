"""Problems set-cover and max-cover: OR-Library optima, reader errors, evaluators, methods, CLI."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from mobopt import api
from mobopt.cli import main as cli_main
from mobopt.core.errors import InstanceError
from mobopt.core.results import Status, Stop
from mobopt.instances.cover import read_orlib_scp
from mobopt.instances.schema import BUNDLED_DIR
from mobopt.problems import generate, instance_from_dict, instance_to_dict
from shared_data import SHARED_DATA

ORLIB = SHARED_DATA / "orlib_scp"
needs_orlib = pytest.mark.skipif(not ORLIB.is_dir(), reason=f"{ORLIB} is absent")


def published_optima() -> dict[str, int]:
    """Optima from the data folder's README table ('| scp41.txt | 200 | ... | 429 |')."""
    out = {}
    for line in (ORLIB / "README.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 7 and cells[0].endswith(".txt"):
            out[cells[0][:-4]] = int(cells[6])
    return out


ORLIB_FILES = sorted(p.stem for p in ORLIB.glob("scp*.txt")) if ORLIB.is_dir() else []


def orlib_param(stem):
    marks = (
        [pytest.mark.slow] if stem.startswith("scpa") else [pytest.mark.solver]
    )  # scpa*: 4-13 s each
    return pytest.param(stem, marks=marks, id=f"set_cover-{stem}")


@needs_orlib
@pytest.mark.unit
def test_readme_lists_every_file():
    assert set(published_optima()) == set(ORLIB_FILES) and len(ORLIB_FILES) == 13


@needs_orlib
@pytest.mark.parametrize("stem", [orlib_param(s) for s in ORLIB_FILES])
def test_orlib_instance_reaches_published_optimum(stem):
    inst = instance_from_dict(
        {"problem": "set-cover", "orlib": str(ORLIB / f"{stem}.txt"), "name": stem}
    )
    res = api.solve(inst, "exact")
    assert res.status == Status.OPTIMAL and res.verified
    assert res.objective == pytest.approx(published_optima()[stem], abs=1e-9)
    assert res.bound == pytest.approx(res.objective, abs=1e-6)
    greedy = api.solve(inst, "greedy")
    assert greedy.verified and greedy.objective >= res.objective
    d = int(np.diff(inst.coverage.indptr).max())
    assert greedy.objective <= sum(1 / i for i in range(1, d + 1)) * res.objective
    assert greedy.metrics["lower_bound_dual_fitting"] <= res.objective + 1e-9


def bundled(pattern="cover-*.yaml"):
    out = []
    for p in sorted(BUNDLED_DIR.glob(pattern)):
        slow = p.stem == "cover-scpa1"  # 4-13 s on this machine
        out.append(
            pytest.param(p, marks=[pytest.mark.slow] if slow else [pytest.mark.solver], id=p.stem)
        )
    return out


@pytest.mark.parametrize("path", bundled())
def test_bundled_instances_reach_best_known(path):
    doc = yaml.safe_load(path.read_text())
    best = doc["best_known"]
    inst = api.load(path)
    res = api.solve(inst)
    assert res.status == Status.OPTIMAL and res.verified
    assert res.objective == pytest.approx(best["objective"], rel=1e-6, abs=1e-9)
    for method in ("greedy", "greedy-lazy"):
        g = api.solve(inst, method)
        assert (
            g.verified
            and g.status == Status.FEASIBLE
            and g.stop == Stop.COMPLETED
            and g.bound is None
        )
        if inst.problem == "max-cover":
            assert g.objective <= res.objective + 1e-9
        else:
            assert g.objective >= res.objective - 1e-9


@pytest.mark.solver
def test_trap_instance_shows_greedy_ratio():
    inst = api.load("cover-max-trap")
    results = {r.method: r for r in api.compare(inst)}
    assert results["exact"].objective == pytest.approx(19.8)
    assert results["greedy"].objective == pytest.approx(10.0)
    assert results["greedy-thesis"].objective == pytest.approx(10.0)
    assert "guarantee_factor" not in results["greedy"].metrics  # no guarantee with conflicts
    assert results["greedy"].metrics["upper_bound_submodular"] >= 19.8 - 1e-9


# ------------------------------------------------------------------------------ reader errors

GOOD = "3 4\n1 2 3 4\n2 1 2\n1 3\n2 4 1\n"


@pytest.mark.unit
def test_reader_token_stream_and_content(tmp_path):
    p = tmp_path / "tiny.txt"
    p.write_text("3\n4 1 2\n3 4 2 1\n2 1 3 2\n4 1")  # same data, other line breaks
    d = read_orlib_scp(p)
    assert (d.n_rows, d.n_columns) == (3, 4)
    assert d.costs.tolist() == [1, 2, 3, 4]
    assert d.coverage.toarray().astype(int).tolist() == [[1, 0, 1], [1, 0, 0], [0, 1, 0], [0, 0, 1]]


@needs_orlib
@pytest.mark.unit
def test_reader_counts_match_the_readme():
    d = read_orlib_scp(ORLIB / "scp41.txt")
    assert (d.n_rows, d.n_columns, d.coverage.nnz) == (200, 1000, 4009)
    assert d.costs.min() == 1 and d.costs.max() == 100


BAD_FILES = {
    "empty": ("", "empty"),
    "letters": ("3 4\n1 2 x 4\n2 1 2\n1 3\n2 4 1\n", "token 5 .'x'.: expected a number"),
    "truncated": ("3 4\n1 2 3 4\n2 1 2\n1 3\n2 4\n", "file ends early in row 3"),
    "index_range": ("3 4\n1 2 3 4\n2 1 5\n1 3\n2 4 1\n", r"must be in 1..4, got 5"),
    "trailing": (GOOD + "7\n", "unexpected data after the last"),
    "negative_cost": ("3 4\n1 -2 3 4\n2 1 2\n1 3\n2 4 1\n", "cost of column 2"),
    "float_index": ("3 4\n1 2 3 4\n2 1 2.5\n1 3\n2 4 1\n", "line 3.*expected an integer"),
    "bad_header": ("0 4\n", "number of rows"),
}


@pytest.mark.unit
@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_orlib_files_raise_instance_error(tmp_path, case):
    text, pattern = BAD_FILES[case]
    (tmp_path / "bad.txt").write_text(text)
    (tmp_path / "bad.yaml").write_text("problem: set-cover\norlib: bad.txt\n")
    with pytest.raises(InstanceError, match=pattern) as err:
        api.load(tmp_path / "bad.yaml")
    assert err.value.field == "orlib" and err.value.file.endswith("bad.yaml")


@pytest.mark.unit
def test_cli_exit_2_on_bad_file(tmp_path, capsys):
    (tmp_path / "bad.txt").write_text("3 4\n1 2 3 4\n2 1 2\n")
    (tmp_path / "bad.yaml").write_text("problem: set-cover\norlib: bad.txt\n")
    out = tmp_path / "out.json"
    assert cli_main(["solve", str(tmp_path / "bad.yaml"), "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "field 'orlib'" in err and "ends early" in err
    assert not out.exists()
    (tmp_path / "missing.yaml").write_text("problem: max-cover\norlib: nowhere.txt\nk: 2\n")
    assert cli_main(["show", str(tmp_path / "missing.yaml")]) == 2
    assert "OR-Library file not found" in capsys.readouterr().err


SCHEMA_ERRORS = [
    ({"problem": "set-cover"}, None, "exactly one of"),
    ({"problem": "set-cover", "orlib": "x.txt", "columns": []}, "orlib", "exactly one of"),
    (
        {"problem": "set-cover", "columns": [{"id": 1, "rows": [1]}], "gama": 0.5},
        "gama",
        "did you mean 'gamma'",
    ),
    ({"problem": "set-cover", "columns": [{"id": 1, "rows": [1]}], "gamma": 1.5}, "gamma", "<= 1"),
    ({"problem": "max-cover", "columns": [{"id": 1, "rows": [1]}]}, "k", "missing"),
    ({"problem": "max-cover", "columns": [{"id": 1, "rows": [1]}], "k": 0}, "k", ">= 1"),
    (
        {
            "problem": "max-cover",
            "columns": [{"id": 1, "rows": [1]}, {"id": 1, "rows": [2]}],
            "k": 1,
        },
        "columns[1].id",
        "duplicate",
    ),
    (
        {"problem": "set-cover", "columns": [{"id": 1, "rows": [1], "cost": -1}]},
        "columns[0].cost",
        ">= 0",
    ),
    (
        {"problem": "set-cover", "columns": [{"id": 1, "rows": [1], "cots": 1}]},
        "columns[0].cots",
        "unknown key",
    ),
    (
        {"problem": "set-cover", "columns": [{"id": 1, "rows": [1]}], "row_weights": [1, 2]},
        "row_weights",
        "expected 1 weights",
    ),
    (
        {"problem": "set-cover", "columns": [{"id": 1, "rows": [1]}], "row_weights": {9: 1}},
        "row_weights.9",
        "unknown row",
    ),
    (
        {
            "problem": "max-cover",
            "columns": [{"id": 1, "rows": [1]}],
            "k": 1,
            "conflicts": [[1, 2]],
        },
        "conflicts[0]",
        "unknown column id 2",
    ),
    (
        {"problem": "set-cover", "columns": [{"id": 1, "rows": [1, 3]}], "rows": [1, 2]},
        "columns[0].rows",
        "row 3 is not in 'rows'",
    ),
]


@pytest.mark.unit
@pytest.mark.parametrize(
    "doc,field,pattern", SCHEMA_ERRORS, ids=[str(i) for i in range(len(SCHEMA_ERRORS))]
)
def test_schema_errors_name_the_field(doc, field, pattern):
    with pytest.raises(InstanceError, match=pattern) as err:
        instance_from_dict(doc, file="x.yaml")
    assert err.value.field == field


# ------------------------------------------------------------------------------ evaluators


def small_inline():
    return instance_from_dict(
        {
            "problem": "set-cover",
            "name": "tiny",
            "rows": ["r1", "r2", "r3", "r4"],
            "columns": [
                {"id": "a", "cost": 2, "rows": ["r1", "r2"]},
                {"id": "b", "cost": 3, "rows": ["r2", "r3"]},
                {"id": "c", "cost": 1, "rows": ["r3"]},
            ],
            "row_weights": {"r4": 0.0, "r1": 2.0},
            "conflicts": [["a", "c"]],
        }
    )


@pytest.mark.unit
def test_set_cover_evaluator():
    from mobopt.instances.cover import evaluate_set_cover

    inst = small_inline()
    ev = evaluate_set_cover(inst, {"columns": ["a", "b"]})
    assert ev.feasible and ev.objective == 5.0 and ev.metrics["uncovered_rows"] == 0  # r4 weighs 0
    ev = evaluate_set_cover(inst, {"columns": ["a", "c"]})
    assert not ev.feasible and any("conflict" in v for v in ev.violations)
    ev = evaluate_set_cover(inst, {"columns": ["b"]})
    assert not ev.feasible and "r1" in ev.violations[0]
    ev = evaluate_set_cover(inst, {"columns": ["a", "b", "a", "zz"]})
    assert not ev.feasible and {"column 'a' listed twice", "unknown column id 'zz'"} <= set(
        ev.violations
    )


@pytest.mark.unit
def test_max_cover_evaluator_and_partial_share():
    from mobopt.instances.cover import evaluate_max_cover, evaluate_set_cover

    doc = {
        "problem": "max-cover",
        "columns": [{"id": 1, "rows": [1, 2]}, {"id": 2, "rows": [3]}],
        "row_weights": [1.0, 1.0, 3.0],
        "k": 1,
    }
    inst = instance_from_dict(doc)
    ev = evaluate_max_cover(inst, {"columns": [2]})
    assert ev.feasible and ev.objective == 3.0 and ev.metrics["covered_share"] == pytest.approx(0.6)
    assert not evaluate_max_cover(inst, {"columns": [1, 2]}).feasible
    part = {k: v for k, v in doc.items() if k != "k"}
    part = instance_from_dict({**part, "problem": "set-cover", "gamma": 0.6})
    assert evaluate_set_cover(part, {"columns": [2]}).feasible
    assert not evaluate_set_cover(part, {"columns": [1]}).feasible  # 0.4 < 0.6
    assert not evaluate_max_cover(inst, {}).feasible


@pytest.mark.unit
def test_round_trip_inline_and_orlib(tmp_path):
    inst = small_inline()
    doc = instance_to_dict(inst)
    again = instance_from_dict(doc)
    assert instance_to_dict(again) == doc
    assert again.row_ids == inst.row_ids and again.conflict_pairs == inst.conflict_pairs
    assert np.array_equal(again.row_weights, inst.row_weights)
    orl = api.load("cover-scp41-gamma90")
    doc = instance_to_dict(orl)
    assert Path(doc["orlib"]).is_absolute() and doc["gamma"] == 0.9
    back = instance_from_dict(doc, base_dir=tmp_path)
    assert (back.coverage != orl.coverage).nnz == 0 and back.gamma == 0.9


# ------------------------------------------------------------------------------ methods


@pytest.mark.solver
def test_generated_families_heuristic_vs_exact():
    def gen_max(**o):
        return generate("max-cover", **o)

    def gen_set(**o):
        return generate("set-cover", **o)

    for seed in range(4):
        mc = instance_from_dict(
            gen_max(
                seed=seed,
                rows=40,
                columns=25,
                density=0.1,
                k=4,
                conflict_density=0.05 if seed % 2 else 0.0,
            )
        )
        exact = api.solve(mc, "exact")
        assert exact.status == Status.OPTIMAL and exact.verified
        for m in ("greedy", "greedy-lazy", "greedy-thesis", "random"):
            r = api.solve(mc, m, seed=seed)
            assert r.verified and r.objective <= exact.objective + 1e-9
            if not mc.conflict_pairs and m in ("greedy", "greedy-lazy"):
                assert r.objective >= (1 - 1 / math.e) * exact.objective - 1e-9
        sc = instance_from_dict(gen_set(seed=seed, rows=30, columns=60, density=0.08))
        exact = api.solve(sc, "exact")
        assert exact.status == Status.OPTIMAL and exact.verified
        g = api.solve(sc, "greedy")
        assert g.verified and g.objective >= exact.objective - 1e-9
        assert g.objective <= g.metrics["guarantee_factor"] * exact.objective + 1e-9
        assert api.solve(sc, "greedy-lazy").solution == g.solution


@pytest.mark.solver
def test_trap_generator_ratio_tends_to_one_over_k():
    inst = instance_from_dict(generate("max-cover", family="trap", k=5, epsilon=0.01))
    exact, greedy = api.solve(inst, "exact"), api.solve(inst, "greedy")
    assert exact.objective == pytest.approx(5 * 0.99) and greedy.objective == pytest.approx(1.0)


@pytest.mark.solver
def test_time_limit_through_the_method():
    inst = instance_from_dict(
        {"problem": "max-cover", "orlib": str(BUNDLED_DIR / "orlib_scp" / "scpa1.txt"), "k": 20}
    )
    res = api.solve(inst, "exact", time_limit=1.0)
    assert res.stop == Stop.TIME_LIMIT and res.status == Status.FEASIBLE and res.verified
    assert res.bound is not None and res.bound >= res.objective


@pytest.mark.solver
def test_infeasible_partial_cover_through_the_method():
    inst = instance_from_dict(
        {
            "problem": "set-cover",
            "rows": [1, 2, 3],
            "columns": [{"id": "a", "rows": [1, 2]}, {"id": "b", "rows": [3]}],
            "conflicts": [["a", "b"]],
        }
    )
    res = api.solve(inst, "exact")
    assert res.status == Status.INFEASIBLE and res.solution is None
    g = api.solve(inst, "greedy")
    assert g.status == Status.NO_SOLUTION and g.solution is None
    reachable = instance_from_dict(
        {"problem": "set-cover", "rows": [1, 2, 3], "columns": [{"id": "a", "rows": [1, 2]}]}
    )
    res = api.solve(reachable, "exact")
    assert res.status == Status.INFEASIBLE and "0.666667" in res.message


@pytest.mark.solver
def test_cli_end_to_end(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert cli_main(["solve", "cover-scp41", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["status"] == "optimal" and data["objective"] == 429 and data["verified"] is True
    assert len(data["solution"]["columns"]) > 0 and all(
        isinstance(c, int) for c in data["solution"]["columns"]
    )
    assert cli_main(["compare", "cover-max-trap", "--json", str(tmp_path / "c.json")]) == 0
    table = capsys.readouterr().out
    assert "0.5051" in table  # greedy / best = 10 / 19.8
    assert cli_main(["show", "cover-scp41-gamma90", "--formulation"]) == 0
    text = capsys.readouterr().out
    assert "build_partial_cover" in text and "(target)" in text and "gamma: 0.9" in text
    lp = tmp_path / "m.lp"
    assert cli_main(["export", "cover-max-trap", "--lp", str(lp)]) == 0
    body = lp.read_text()
    assert "conflict" in body and "budget" in body and "binary" in body
    gen = tmp_path / "g.yaml"
    assert (
        cli_main(
            [
                "generate",
                "set-cover",
                "--seed",
                "3",
                "--rows",
                "20",
                "--columns",
                "40",
                "-o",
                str(gen),
            ]
        )
        == 0
    )
    assert cli_main(["solve", str(gen), "--method", "greedy-lazy"]) == 0
    assert (
        cli_main(
            [
                "generate",
                "max-cover",
                "--family",
                "trap",
                "--k",
                "3",
                "-o",
                str(tmp_path / "t.yaml"),
            ]
        )
        == 0
    )
