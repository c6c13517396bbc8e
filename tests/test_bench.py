"""Tests of the benchmark harness (mobopt.benchmarks) on a tiny test-only problem.

The problem ``bench-toy`` (pick ``k`` of ``n`` values, maximise their sum) and its methods are
registered by this module itself, so the harness is tested without depending on any real problem.
Suites name this file as a plugin, so the task processes register it too. Methods: ``exact``
(sort; proven optimal), ``first`` (the first k values; a heuristic), ``raises``, ``sleeper``
(ignores its time limit) and ``crash`` (kills its own process).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import yaml

from mobopt.benchmarks import report
from mobopt.benchmarks.executors import ROW_TIME_FIELDS
from mobopt.benchmarks.runner import load_suite, plan_tasks, run_suite
from mobopt.core.errors import InstanceError

TOY = "bench-toy"
THIS_FILE = str(Path(__file__).resolve().with_name("bench_toy.py"))


@pytest.fixture(autouse=True, scope="module")
def _toy_problem(toy_problem_module):
    """The toy problem is declared for this module's tests only (see conftest.py)."""
    return toy_problem_module


# ---------------------------------------------------------------------------------------------
# helpers


def _suite(
    tmp_path: Path,
    methods,
    *,
    name="toy-suite",
    seeds=(1, 2),
    n=(5, 7),
    log=None,
    extra_runs=(),
    time_limit=0.3,
    margin=1.5,
) -> Path:
    doc = {
        "suite": name,
        "plugins": [THIS_FILE],
        "hard_timeout": {"factor": 1.0, "margin": margin},
        "runs": [
            {
                "problem": TOY,
                "name": "grid",
                "generate": {"n": list(n), "k": 2, "seeds": list(seeds)},
                "methods": list(methods),
                "time_limit": time_limit,
                "options": {"log": str(log)} if log else {},
                "size": "n",
            },
            *extra_runs,
        ],
        "studies": [{"title": "share vs n", "problem": TOY, "x": "n", "y": "metrics.share"}],
    }
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _key(rows):
    return {r["task_id"]: r for r in rows}


def _strip_times(row):
    return {k: v for k, v in row.items() if k not in ROW_TIME_FIELDS}


def _log_lines(log: Path) -> int:
    return len(log.read_text().splitlines()) if log.exists() else 0


# ---------------------------------------------------------------------------------------------
# gap arithmetic on hand-made rows


def _row(
    problem, inst, method, obj, *, bound=None, status="feasible", verified=True, sense="max", **kw
):
    r = {
        "task_id": f"{inst}|{method}|{kw.get('seed', 0)}",
        "problem": problem,
        "instance": inst,
        "instance_id": inst,
        "method": method,
        "objective": obj,
        "bound": bound,
        "status": status,
        "stop": "completed",
        "verified": verified,
        "sense": sense,
    }
    r.update(kw)
    return r


@pytest.mark.unit
def test_gaps_maximisation_certified_by_an_exact_run():
    rows = report.annotate_gaps(
        [
            _row("p", "a", "exact", 100.0, bound=100.0, status="optimal"),
            _row("p", "a", "greedy", 90.0),
            _row("p", "a", "random", 75.0),
        ]
    )
    ex, gr, rnd = rows
    assert ex["best_known"] == 100.0 and ex["best_bound"] == 100.0 and ex["gap_to_best"] == 0.0
    assert gr["gap_to_best"] == pytest.approx(0.10) and gr["gap_to_bound"] == pytest.approx(0.10)
    assert rnd["gap_to_best"] == pytest.approx(0.25)
    assert gr["certified"] is True and rnd["certified"] is True
    assert gr["best_known_source"] == "run: exact"


@pytest.mark.unit
def test_gaps_maximisation_not_certified_when_the_exact_run_hit_its_limit():
    rows = report.annotate_gaps(
        [
            _row("p", "a", "exact", 95.0, bound=110.0, status="feasible"),  # time-limited incumbent
            _row("p", "a", "greedy", 90.0),
        ]
    )
    gr = rows[1]
    assert gr["best_known"] == 95.0 and gr["best_bound"] == 110.0
    assert gr["gap_to_best"] == pytest.approx(5.0 / 95.0)
    assert gr["gap_to_bound"] == pytest.approx(20.0 / 110.0)
    assert gr["certified"] is False
    # the true gap (to an optimum in [95, 110]) lies between the two
    for opt in (95.0, 100.0, 110.0):
        true_gap = (opt - 90.0) / opt
        assert gr["gap_to_best"] - 1e-12 <= true_gap <= gr["gap_to_bound"] + 1e-12


@pytest.mark.unit
def test_gaps_minimisation_with_a_published_optimum():
    rows = report.annotate_gaps(
        [
            _row(
                "atsp",
                "ftv33",
                "nn",
                1400.0,
                sense="min",
                published_objective=1286.0,
                published_bound=1286.0,
                published_source="TSPLIB",
            ),
            _row("atsp", "ftv33", "patching", 1300.0, sense="min"),
            _row("atsp", "other", "nn", 50.0, sense="min"),
        ]
    )
    nn, pa, other = rows
    assert nn["best_known"] == 1286.0 and nn["best_known_source"] == "published: TSPLIB"
    assert nn["gap_to_best"] == pytest.approx((1400 - 1286) / 1286)
    assert pa["gap_to_best"] == pytest.approx(14 / 1286)
    assert nn["certified"] is True
    # an instance alone: its only run is the best known, nothing proves it
    assert (
        other["gap_to_best"] == 0.0
        and other["certified"] is False
        and other["gap_to_bound"] is None
    )


@pytest.mark.unit
def test_gaps_minimisation_without_bound_and_published_objective_only():
    rows = report.annotate_gaps(
        [
            _row("sc", "s", "greedy", 520.0, sense="min", published_objective=512.0),
            _row("sc", "s", "exact", 515.0, bound=500.0, sense="min"),
        ]
    )
    gr = rows[0]
    assert gr["best_known"] == 512.0 and gr["best_bound"] == 500.0
    assert gr["gap_to_best"] == pytest.approx(8 / 512) and gr["gap_to_bound"] == pytest.approx(
        20 / 500
    )
    assert gr["certified"] is False


@pytest.mark.unit
def test_unverified_and_failed_rows_get_no_gap_and_do_not_set_references():
    rows = report.annotate_gaps(
        [
            _row(
                "p", "a", "bad", 200.0, bound=90.0, verified=False
            ),  # refuted: neither value nor bound counts
            _row("p", "a", "exact", 100.0, bound=100.0, status="optimal"),
            _row("p", "a", "boom", None, status="error", verified=None),
            _row("p", "a", "greedy", 80.0),
        ]
    )
    bad, ex, boom, gr = rows
    assert ex["best_known"] == 100.0 and ex["best_bound"] == 100.0
    assert bad["gap_to_best"] is None and bad["certified"] is None
    assert boom["gap_to_best"] is None
    assert gr["gap_to_best"] == pytest.approx(0.2) and gr["certified"] is True
    summ = {s["method"]: s for s in report.summarize(rows)}
    assert summ["exact"]["share_optimal"] == 1.0 and summ["greedy"]["share_optimal"] == 0.0
    assert summ["boom"]["errors"] == 1 and summ["boom"]["solved"] == 0
    warn = report.consistency_warnings(rows)
    assert any("bad" in w and "not verified" in w for w in warn)


@pytest.mark.unit
def test_a_verified_objective_beating_a_bound_is_flagged_and_not_certified():
    rows = report.annotate_gaps(
        [
            _row("p", "a", "exact", 100.0, bound=100.0, status="feasible"),
            _row("p", "a", "greedy", 104.0),
        ]
    )
    assert rows[1]["best_known"] == 104.0 and rows[1]["certified"] is False
    assert any("beats the proven bound" in w for w in report.consistency_warnings(rows))


@pytest.mark.unit
def test_summary_statistics_per_method():
    rows = report.annotate_gaps(
        [_row("p", f"i{j}", "exact", 100.0, bound=100.0, status="optimal") for j in range(4)]
        + [_row("p", f"i{j}", "greedy", v) for j, v in enumerate([100.0, 90.0, 80.0, 99.0])]
    )
    s = {x["method"]: x for x in report.summarize(rows)}["greedy"]
    assert s["runs"] == 4 and s["share_optimal"] == 0.25 and s["share_at_best"] == 0.25
    assert s["gap_mean"] == pytest.approx((0 + 0.1 + 0.2 + 0.01) / 4)
    assert s["gap_median"] == pytest.approx(0.055) and s["gap_worst"] == pytest.approx(0.2)
    md = report.summary_markdown(report.summarize(rows))
    assert "| `greedy` | heuristic" not in md  # kind unknown in hand-made rows
    assert "20.00 %" in md


# ---------------------------------------------------------------------------------------------
# suite files and the results file


@pytest.mark.unit
def test_suite_grid_expansion_seeds_and_scale(tmp_path):
    path = _suite(
        tmp_path, ["exact", "first", {"name": "first", "label": "first-r", "repetitions": 2}]
    )
    suite = load_suite(path)
    tasks = plan_tasks(suite)
    # 2 sizes x 2 seeds instances; methods: 1 + 1 + 2 repetitions
    assert len(tasks) == 4 * 4
    assert len({t["task_id"] for t in tasks}) == len(tasks)
    assert {t["instance_id"] for t in tasks} == {
        f"bench-toy[n={n},k=2]#{s}" for n in (5, 7) for s in (1, 2)
    }
    doc = yaml.safe_load(path.read_text())
    doc["runs"][0]["scale"] = {"n": "linear", "seeds": "count", "time_limit": "linear"}
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    big = load_suite(path, scale=2.0)
    ids = {t["instance_id"] for t in plan_tasks(big)}
    assert ids == {f"bench-toy[n={n},k=2]#{s}" for n in (10, 14) for s in (1, 2, 3, 4)}
    assert {t["time_limit"] for t in plan_tasks(big)} == {0.6}


@pytest.mark.unit
def test_zipped_parameters_and_study_expressions(tmp_path):
    doc = yaml.safe_load(_suite(tmp_path, ["exact"]).read_text())
    doc["runs"][0]["generate"] = {"n": [4, 6, 8], "k": [1, 2, 3], "zip": ["n", "k"], "seeds": [0]}
    path = tmp_path / "zip.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    ids = [t["instance_id"] for t in plan_tasks(load_suite(path))]
    assert ids == ["bench-toy[n=4,k=1]#0", "bench-toy[n=6,k=2]#0", "bench-toy[n=8,k=3]#0"]
    doc["runs"][0]["generate"]["k"] = [1, 2]
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    with pytest.raises(InstanceError, match="same length"):
        load_suite(path)
    rows = [
        {"method": "m", "instance_params": '{"n": 8, "k": 2}', "metrics": f'{{"err": {e}}}'}
        for e in ("1e-9", "0.5", "2e-4", "null")
    ]
    assert (
        report.value_of(rows[0], "k / n") == 0.25
        and report.value_of(rows[0], "metrics.err") == 1e-9
    )
    table = report.study_table(
        rows, {"x": "k / n", "y": "err", "agg": "share_below", "threshold": 1e-3}
    )
    assert table["facets"][None]["series"]["m"] == [0.5]  # the missing value counts as a failure


@pytest.mark.unit
def test_suite_errors_name_the_field(tmp_path):
    path = _suite(tmp_path, ["exact", "frist"])
    with pytest.raises(
        InstanceError, match=r"field 'runs\[0\]\.methods\[1\]'.*did you mean 'first'"
    ):
        load_suite(path)
    doc = yaml.safe_load(_suite(tmp_path, ["exact"]).read_text())
    doc["runs"][0]["generate"]["hihg"] = 3
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    with pytest.raises(InstanceError, match=r"runs\[0\]\.generate\.hihg.*did you mean 'high'"):
        load_suite(path)
    doc["runs"][0]["generate"].pop("hihg")
    doc["runs"][0]["instances"] = ["nothing-*.yaml"]
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    with pytest.raises(
        InstanceError, match=r"runs\[0\]\.instances\[0\]': no instance file matches"
    ):
        load_suite(path)


@pytest.mark.unit
def test_results_file_round_trip_and_a_cut_last_line_is_dropped(tmp_path):
    path = tmp_path / "results.csv"
    rows = [
        dict(
            _row("p", "a", "m", 1.5, bound=2.0, seed=i, message='two\nlines, "quoted"'),
            metrics='{"x":1}',
        )
        for i in range(3)
    ]
    for r in rows:
        report.append_row(path, r)
    back, clean = report.read_results(path)
    assert clean and [b["seed"] for b in back] == [0, 1, 2]
    assert (
        back[0]["objective"] == 1.5
        and back[0]["verified"] is True
        and back[0]["message"] == rows[0]["message"]
    )
    with open(path, "a", encoding="utf-8") as fh:
        fh.write("p|x|m|9,,,half a row")
    back2, clean2 = report.read_results(path)
    assert not clean2 and len(back2) == 3


# ---------------------------------------------------------------------------------------------
# running suites (task processes; a few seconds each)


@pytest.mark.unit
def test_progress_bar_shows_finished_total_errors_and_time():
    import io

    from mobopt.benchmarks.runner import Progress

    buf = io.StringIO()
    bar = Progress(4, 1, stream=buf, every=0.0, label="toy ")
    bar.update({"status": "optimal"})
    bar.update({"status": "error"})
    last = buf.getvalue().replace("\r", "\n").splitlines()[-1]
    assert last.startswith("toy") and "3/4" in last and "errors=1" in last and "00:00<" in last
    bar.update({"status": "feasible"})
    bar.close()
    last = buf.getvalue().replace("\r", "\n").strip().splitlines()[-1]
    assert "4/4" in last and "100%" in last


@pytest.mark.unit
def test_a_second_run_into_the_same_folder_is_refused(tmp_path):
    import fcntl

    path = _suite(tmp_path, ["exact"], seeds=(1,), n=(5,))
    out = tmp_path / "out"
    out.mkdir()
    with open(out / ".lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(InstanceError, match="another `mobopt bench` is writing"):
            run_suite(path, out, progress=False)
    assert not (out / "results.csv").exists()


@pytest.mark.solver
def test_local_run_records_failures_with_their_status(tmp_path, _toy_problem):
    # a file instance with a published optimum, next to generated ones
    (tmp_path / "toy-file.yaml").write_text(
        yaml.safe_dump(
            {
                "problem": TOY,
                "name": "toy-file",
                "values": [5, 1, 4, 2],
                "k": 2,
                "best_known": {"objective": 9, "bound": 9, "source": "by hand"},
            }
        )
    )
    extra = [
        {"problem": TOY, "name": "files", "instances": ["toy-file*.yaml"], "methods": ["first"]}
    ]
    path = _suite(
        tmp_path,
        ["exact", "first", "raises", "sleeper", "crash"],
        seeds=(1,),
        n=(5,),
        extra_runs=extra,
    )
    res = run_suite(path, tmp_path / "out", workers=2, progress=False)
    filed = [r for r in res["rows"] if r["run"] == "files"]
    assert (
        len(filed) == 1
        and filed[0]["instance"] == "toy-file"
        and filed[0]["instance_id"] == "toy-file.yaml"
    )
    assert filed[0]["objective"] == 6 and filed[0]["best_known"] == 9
    assert filed[0]["best_known_source"] == "published: by hand" and filed[0]["certified"] is True
    assert filed[0]["gap_to_best"] == pytest.approx(3 / 9)
    rows = {r["method"]: r for r in res["rows"] if r["run"] == "grid"}
    assert len(rows) == 5
    assert rows["exact"]["status"] == "optimal" and rows["exact"]["verified"] is True
    assert rows["first"]["status"] == "feasible" and rows["first"]["verified"] is True
    assert rows["raises"]["status"] == "error" and rows["raises"]["stop"] == "error"
    assert "deliberate failure" in rows["raises"]["message"]
    assert rows["sleeper"]["status"] == "error" and rows["sleeper"]["stop"] == "time_limit"
    assert "hard timeout" in rows["sleeper"]["message"]
    assert rows["sleeper"]["task_time_s"] < 30  # killed, not waited for
    assert rows["crash"]["status"] == "error" and "crashed" in rows["crash"]["message"]
    # gaps against the exact run on the same instance, from the evaluator's values
    inst = _toy_problem._generate(seed=1, n=5, k=2)
    vals = inst["values"]
    best = sum(sorted(vals, reverse=True)[:2])
    assert rows["exact"]["objective"] == best and rows["first"]["objective"] == vals[0] + vals[1]
    assert rows["first"]["gap_to_best"] == pytest.approx((best - vals[0] - vals[1]) / best)
    assert rows["first"]["certified"] is True
    assert rows["exact"]["peak_memory_mb"] > 1 and rows["exact"]["size"] == 5
    out = tmp_path / "out"
    md = (out / "summary.md").read_text()
    assert "### bench-toy" in md and "`sleeper`" in md and "share vs n" in md
    with open(out / "summary.csv", newline="") as fh:
        summ = {r["method"]: r for r in csv.DictReader(fh)}
    assert summ["sleeper"]["killed"] == "1" and summ["raises"]["errors"] == "1"
    assert (out / "gap_distribution.png").exists()


@pytest.mark.solver
def test_resume_after_an_interrupted_run_repeats_no_finished_task(tmp_path):
    log = tmp_path / "calls.log"
    path = _suite(tmp_path, ["exact", "first"], seeds=(1, 2, 3), n=(5,), log=log)
    total = len(plan_tasks(load_suite(path)))
    assert total == 6
    seen = []

    def stop_after_two(row):
        seen.append(row["task_id"])
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_suite(path, tmp_path / "out", workers=1, progress=False, on_row=stop_after_two)
    rows, clean = report.read_results(tmp_path / "out" / "results.csv")
    assert clean and [r["task_id"] for r in rows] == seen  # interrupted, nothing lost
    calls_before = _log_lines(log)
    assert calls_before >= 2
    # the run was also killed while writing a row: a cut line at the end
    with open(tmp_path / "out" / "results.csv", "a", encoding="utf-8") as fh:
        fh.write("grid|bench-toy[n=5")
    info = tmp_path / "out" / "run-info.json"
    first = json.loads(info.read_text())
    assert first["sessions"] == 1 and first["rows_run"] == 2 and first["wall_time_s"] > 0
    res = run_suite(path, tmp_path / "out", workers=2, progress=False)
    assert res["skipped"] == 2 and res["ran"] == total - 2
    assert len(res["rows"]) == total and len({r["task_id"] for r in res["rows"]}) == total
    # each finished task ran once; a task cancelled by the interrupt may have started once more
    assert _log_lines(log) - calls_before == total - 2
    # the record covers both sessions: every row, and the time of both
    both = json.loads(info.read_text())
    assert (
        both["sessions"] == 2
        and both["rows_run"] == total
        and both["wall_time_s"] > first["wall_time_s"]
    )
    res3 = run_suite(path, tmp_path / "out", workers=2, progress=False)
    assert res3["ran"] == 0 and _log_lines(log) - calls_before == total - 2
    again = json.loads(info.read_text())  # nothing ran: the record of the two sessions stands
    assert {k: again[k] for k in ("sessions", "rows_run", "wall_time_s")} == {
        k: both[k] for k in ("sessions", "rows_run", "wall_time_s")
    }


def _compare_local_and_dask(tmp_path, **dask_kw):
    from mobopt.benchmarks.executors import DaskExecutor

    path = _suite(
        tmp_path,
        ["exact", "first", "raises", "sleeper"],
        seeds=(1, 2),
        n=(5,),
        time_limit=0.2,
        margin=1.0,
    )
    local = run_suite(path, tmp_path / "local", workers=2, progress=False, plots=False)
    dask = run_suite(
        path,
        tmp_path / "dask",
        progress=False,
        plots=False,
        executor=DaskExecutor(None, 2, **dask_kw),
    )
    a, b = _key(local["rows"]), _key(dask["rows"])
    assert set(a) == set(b) and len(a) == 8
    for tid in a:
        assert _strip_times(a[tid]) == _strip_times(b[tid]), tid
    assert {r["status"] for r in a.values()} == {"optimal", "feasible", "error"}
    assert sum(r["stop"] == "time_limit" for r in b.values()) == 2


@pytest.mark.solver
def test_local_and_dask_local_cluster_give_identical_rows(tmp_path):
    pytest.importorskip("distributed")
    # a LocalCluster of thread workers: the Dask path (submit, gather, failures) without the
    # start-up of worker processes, which the slow test below covers
    _compare_local_and_dask(tmp_path, processes=False)


@pytest.mark.slow
def test_subprocess_isolation_gives_the_same_rows(tmp_path):
    path = _suite(tmp_path, ["exact", "raises", "crash"], seeds=(1,), n=(5,))
    a = run_suite(path, tmp_path / "fork", workers=2, progress=False, plots=False)
    b = run_suite(
        path, tmp_path / "sub", workers=2, progress=False, plots=False, isolation="subprocess"
    )
    ka, kb = _key(a["rows"]), _key(b["rows"])
    assert set(ka) == set(kb) and len(ka) == 3
    for tid in ka:
        ra, rb = _strip_times(ka[tid]), _strip_times(kb[tid])
        if ra["method"] == "crash":  # the same failure; the captured output may differ
            assert (
                rb["status"] == "error"
                and "SIGKILL" in rb["message"]
                and "SIGKILL" in ra["message"]
            )
            continue
        assert ra == rb, tid


@pytest.mark.slow
def test_local_and_dask_process_cluster_give_identical_rows(tmp_path):
    pytest.importorskip("distributed")
    _compare_local_and_dask(tmp_path, processes=True)


@pytest.mark.solver
def test_cli_bench_runs_a_suite_and_rejects_a_bad_one(tmp_path, capsys):
    from mobopt.cli import main as cli

    path = _suite(tmp_path, ["exact", "first"], seeds=(1,), n=(5,))
    out = tmp_path / "cli-out"
    assert cli(["bench", str(path), "-o", str(out), "--workers", "2"]) == 0
    captured = capsys.readouterr()
    assert "### bench-toy" in captured.out and "2/2" in captured.err
    rows, _ = report.read_results(out / "results.csv")
    assert len(rows) == 2 and {r["method"] for r in rows} == {"exact", "first"}
    doc = yaml.safe_load(path.read_text())
    doc["runs"][0]["time_limit"] = "soon"
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(doc, sort_keys=False))
    assert cli(["bench", str(bad), "-o", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert (
        "runs[0].time_limit" in err
        and "Traceback" not in err
        and len(err.strip().splitlines()) == 1
    )
    assert not (tmp_path / "x").exists()
    assert cli(["bench", str(path), "--tme-limit", "3"]) == 2
    assert "did you mean --time-limit" in capsys.readouterr().err


@pytest.mark.unit
def test_bench_all_writes_under_the_current_directory_by_default(tmp_path, monkeypatch):
    """``mobopt bench --all`` without ``-o``: one folder per bundled suite under ``./bench``
    (where a single suite's default folder is), never into the package's or the docs' folders."""
    from mobopt.benchmarks import runner
    from mobopt.cli import main

    outputs = []

    def fake_run_suite(suite, output, **kwargs):
        outputs.append(Path(output))
        return {"tasks": 0, "ran": 0, "skipped": 0, "rows": [], "output": Path(output)}

    monkeypatch.setattr(runner, "run_suite", fake_run_suite)
    monkeypatch.chdir(tmp_path)
    assert main(["bench", "--all", "--quiet"]) == 0
    names = sorted(runner.load_suite(p).name for p in runner.bundled_suites())
    assert names and sorted(o.name for o in outputs) == names
    assert all(o.parent == Path("bench") for o in outputs)
    for s in names:
        assert runner.default_output(runner.load_suite(s)).parent == Path("bench")
    assert (tmp_path / "bench" / "index.md").is_file()
    assert not (tmp_path / "docs").exists()
