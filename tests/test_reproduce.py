"""The reproduction atlas: verdict rules on hand-made result rows, every chapter's --quick run,
the command's bad input, and the two pieces of problem code the atlas added (Stash per bus, the
street-graph window)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from mobopt.reproduce.atlas import (
    Difference,
    Ratio,
    ResultTable,
    Row,
    Series,
    Stat,
    Tolerance,
    Verdict,
    judge,
)
from mobopt.reproduce.chapters import CHAPTERS, chapter

# ------------------------------------------------------------------------------ verdict rules


def _row(run, method, seed, status="optimal", objective=None, **params_metrics):
    params = {k: v for k, v in params_metrics.items() if not k.startswith("m_")}
    metrics = {k[2:]: v for k, v in params_metrics.items() if k.startswith("m_")}
    return {
        "run": run,
        "method": method,
        "instance": f"inst#{seed}",
        "instance_seed": str(seed),
        "status": status,
        "objective": "" if objective is None else str(objective),
        "instance_params": json.dumps(params),
        "metrics": json.dumps(metrics),
        "solution": "{}",
    }


def _table(rows, methods=("a", "b")):
    return ResultTable(rows, methods=methods)


def _value_row(thesis, measure, **kw):
    return Row("t.row", "claim", "L1", thesis, str(thesis), "setting", measure, **kw)


@pytest.mark.unit
def test_a_value_within_its_tolerance_is_reproduced_and_outside_takes_the_declared_verdict():
    t = _table([_row("r", "a", s, objective=v) for s, v in enumerate([9.0, 10.0, 11.0])])
    res = judge(_value_row(10.5, Stat("r", "a"), tolerance=Tolerance(rel=0.05)), t)
    assert res.value == pytest.approx(10.0) and res.n == 3
    assert res.verdict is Verdict.REPRODUCED and res.ratio == pytest.approx(10 / 10.5)
    res = judge(
        _value_row(12.0, Stat("r", "a"), tolerance=Tolerance(abs=1.0), otherwise=Verdict.UNSTATED),
        t,
    )
    assert res.verdict is Verdict.UNSTATED
    assert judge(_value_row(11.3, Stat("r", "a", stat="max")), t).verdict is Verdict.REPRODUCED


@pytest.mark.unit
def test_unsolved_runs_are_left_out_of_a_mean_and_count_as_false_in_a_share():
    rows = [
        _row("r", "a", 0, objective=4.0),
        _row("r", "a", 1, status="no_solution"),
        _row("r", "a", 2, status="infeasible"),
        _row("r", "a", 3, objective=6.0),
    ]
    t = _table(rows)
    m = Stat("r", "a")(t)
    assert m.value == pytest.approx(5.0) and m.n == 2 and "2 of 4" in m.note
    share = Stat("r", "a", "status", stat="share")(t)
    assert share.value == pytest.approx(0.5) and share.n == 4


@pytest.mark.unit
def test_a_constructed_instance_that_matches_is_never_reproduced():
    t = _table([_row("r", "a", 0, objective=0.08)])
    res = judge(_value_row(0.08, Stat("r", "a"), constructed=True), t)
    assert res.verdict is Verdict.UNSTATED and "not evidence" in res.note


@pytest.mark.unit
def test_a_missing_baseline_or_measure_gives_not_run_with_the_reason():
    t = _table([_row("r", "a", 0, objective=1.0)])
    res = judge(_value_row(1.0, Stat("r", "c"), needs=("c",)), t)
    assert res.verdict is Verdict.NOT_RUN and "baseline not available (c)" in res.note
    res = judge(Row("t", "c", "L", None, "x", "s", reason="data not published"), t)
    assert res.verdict is Verdict.NOT_RUN and res.note == "data not published"
    assert judge(_value_row(1.0, Stat("other", "a")), t).verdict is Verdict.NOT_RUN


@pytest.mark.unit
def test_ratios_differences_and_orderings():
    rows = [_row("r", "a", s, objective=2.0 + s) for s in range(3)]
    rows += [_row("r", "b", s, objective=1.0 + s) for s in range(3)]
    t = _table(rows)
    assert Ratio(Stat("r", "a"), Stat("r", "b"))(t).value == pytest.approx(3.0 / 2.0)
    rel = Ratio(Stat("r", "a"), Stat("r", "b"), minus_one=True)(t).value
    assert rel == pytest.approx(0.5)
    assert Difference(Stat("r", "a"), Stat("r", "b"))(t).value == pytest.approx(1.0)
    # a ratio pairs the seeds: b unsolved on seed 2 leaves seed 2 out of both means
    rows2 = rows[:5] + [_row("r", "b", 2, status="no_solution")]
    for r in rows2:
        r["instance_seed"] = r["instance"].split("#")[1]
    assert Ratio(Stat("r", "a"), Stat("r", "b"))(_table(rows2)).value == pytest.approx(2.5 / 1.5)
    up = _value_row(None, Ratio(Stat("r", "a"), Stat("r", "b")), expect="> 1")
    down = _value_row(None, Ratio(Stat("r", "a"), Stat("r", "b")), expect="< 1")
    assert judge(up, t).verdict is Verdict.SHAPE
    assert judge(down, t).verdict is Verdict.DIFFERS


def _curve(ys, xs=(10, 20, 30, 40)):
    return _table([_row("s", "a", 0, objective=y, n=x) for x, y in zip(xs, ys)])


@pytest.mark.unit
def test_a_curve_with_thesis_points_is_reproduced_only_at_every_point():
    thesis = {10: 100.0, 20: 200.0, 30: 300.0, 40: 400.0}
    s = Series("s", "a", "n")
    row = _value_row(thesis, s, tolerance=Tolerance(rel=0.05))
    assert judge(row, _curve([101, 199, 302, 398])).verdict is Verdict.REPRODUCED
    res = judge(row, _curve([121, 239, 362, 470]))  # one scale factor, 1.18-1.21
    assert res.verdict is Verdict.SHAPE and res.ratio == pytest.approx(1.21)
    res = judge(row, _curve([101, 199, 302, 500]))  # rises, but x1.01 to x1.25: another curve
    assert res.verdict is Verdict.DIFFERS and res.ratio == pytest.approx(1.25)
    res = judge(row, _curve([101, 250, 240, 230]))
    assert res.verdict is Verdict.DIFFERS
    assert [x for x, _ in res.series] == [10, 20, 30, 40]


@pytest.mark.unit
def test_trends_flat_tails_peaks_and_sweeps_over_unstated_parameters():
    assert Series("s", "a", "n", trend="decreasing").trend_holds([(1, 5), (2, 4), (3, 1)])
    assert not Series("s", "a", "n", trend="decreasing").trend_holds([(1, 5), (2, 6), (3, 1)])
    flat = Series("s", "a", "n", trend="flat-from:6", slack=0.05)
    assert flat.trend_holds([(4, 0.3), (5, 0.4), (6, 0.5), (7, 0.5), (8, 0.51)])
    assert not flat.trend_holds([(4, 0.3), (6, 0.4), (8, 0.6)])
    assert not flat.trend_holds([(4, 0.49), (5, 0.5), (6, 0.5), (8, 0.5)])  # flat, never rises
    assert Series("s", "a", "n", trend="peak").trend_holds([(1, 1), (2, 3), (3, 2)])
    sweep = _value_row(0.65, Series("s", "a", "n", trend="decreasing"), tolerance=Tolerance(0.1))
    res = judge(sweep, _curve([1.5, 1.0, 0.68, 0.5]))
    assert res.verdict is Verdict.UNSTATED and "n = 30" in res.note
    res = judge(sweep, _curve([1.5, 1.4, 1.3, 1.2]))
    assert res.verdict is Verdict.DIFFERS and "closest 1.2" in res.note


@pytest.mark.unit
def test_the_chapter_tables_are_well_formed():
    ids = [r.id for ch in CHAPTERS.values() for r in ch.rows]
    assert len(ids) == len(set(ids))
    for ch in CHAPTERS.values():
        runs = {r["name"] for r in ch.runs(True)}
        assert runs == {r["name"] for r in ch.runs(False)}
        for r in ch.rows:
            assert r.claim and r.where and r.setting
            if r.measure is None:
                assert r.reason, r.id  # a row that cannot run says why
            for m in _stats(r.measure):
                assert m.run in runs, (r.id, m.run)
    assert chapter("7") is CHAPTERS["ch7"] and chapter("4-threat") is CHAPTERS["ch4-threat"]


def _stats(m):
    if m is None:
        return []
    from mobopt.reproduce.atlas import JointFit

    if isinstance(m, (Stat, Series, JointFit)):
        return [m]
    if isinstance(m, Ratio):
        return _stats(m.num) + _stats(m.den)
    if isinstance(m, Difference):
        return _stats(m.a) + _stats(m.b)
    raise AssertionError(type(m))


# ------------------------------------------------------------------------------ quick runs


@pytest.fixture(scope="module")
def quick_atlas(tmp_path_factory):
    from mobopt.reproduce import reproduce

    out = tmp_path_factory.mktemp("atlas")
    html = out / "atlas.html"
    res = reproduce(None, out, quick=True, html=html, isolation="inline", progress=False)
    return out, res, html


@pytest.mark.solver
@pytest.mark.parametrize("key", list(CHAPTERS))
def test_every_chapter_runs_quick_and_writes_its_table(quick_atlas, key):
    out, res, _ = quick_atlas
    rows = {r["id"]: r for r in res["chapters"][key]}
    assert set(rows) == {r.id for r in CHAPTERS[key].rows}
    assert {r["verdict"] for r in rows.values()} <= {v.value for v in Verdict}
    for row in CHAPTERS[key].rows:
        if row.measure is not None and not row.needs and row.id != "ch7.targets.delta":
            assert rows[row.id]["mobopt"] is not None, (row.id, rows[row.id]["note"])
    folder = out / "quick" / key
    data = json.loads((folder / "atlas.json").read_text())
    assert [r["id"] for r in data["rows"]] == list(rows)
    assert (folder / "results.csv").is_file() and (folder / "suite.yaml").is_file()
    assert "| row | claim |" in (folder / "atlas.md").read_text()


@pytest.mark.solver
def test_quick_values_that_hold_at_any_seed(quick_atlas):
    """Values the quick run must get right whatever the seed: analytic constants, definitions."""
    _, res, html = quick_atlas
    rows = {r["id"]: r for ch in res["chapters"].values() for r in ch}
    assert rows["ch8.gmax"]["mobopt"] == pytest.approx(94.585, abs=0.01)
    assert rows["ch8.gmax"]["verdict"] == "reproduced"
    # g_R = s lambda_F T / 2 + h_R - h with T = 3600 s, lambda_F = 5 %: 320 m at 4 m/s, 680 at 8
    assert rows["ch8.ekdd.gr"]["series"] == [
        [4.0, pytest.approx(320.0)],
        [8.0, pytest.approx(680.0)],
    ]
    assert rows["ch7.targets.stash-line"]["mobopt"] == 5  # one stop per line, five lines
    assert rows["ch7.targets.stash-line"]["verdict"] == "differs"
    for sim in ("sim2", "sim4", "sim5-unequal"):
        assert rows[f"ch4mt.theta.{sim}"]["verdict"] == "unstated"  # built to match
    assert rows["ch6.rstar"]["series"][0][1] == pytest.approx(6.148, abs=1e-3)  # N = 200
    assert rows["ch5.mobicluster.uniform"]["verdict"] in ("not-run", "reproduced", "differs")
    page = html.read_text()
    assert page.count("<h2 id=") == len(CHAPTERS) and "data:image/png;base64" in page


@pytest.mark.solver
def test_a_rerun_resumes_without_running_anything(quick_atlas):
    from mobopt.reproduce import reproduce

    out, first, _ = quick_atlas
    again = reproduce(["ch6"], out, quick=True, isolation="inline", progress=False)
    assert again["chapters"]["ch6"] == first["chapters"]["ch6"]
    import csv

    with open(out / "quick" / "ch6" / "results.csv") as fh:
        assert len(list(csv.DictReader(fh))) == 2  # N = 200 and 800, once each


@pytest.mark.unit
def test_bad_input_exits_2_with_one_line(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for args in (["ch99"], ["ch6", "-o", str(blocker)], ["ch6", "--workers", "0"]):
        run = subprocess.run(
            [sys.executable, "-m", "mobopt.cli", "reproduce", *args, "--quick"],
            capture_output=True,
            text=True,
            timeout=120,
            cwd=tmp_path,
        )
        assert run.returncode == 2, (args, run.stderr)
        assert len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


# ------------------------------------------------------------------------------ problem code


@pytest.mark.unit
def test_stash_bus_takes_the_cheapest_reachable_stop_of_every_bus():
    from mobopt import api
    from mobopt.problems import REGISTRY, instance_from_dict
    from mobopt.solvers.target_selection import bus_groups

    gen = REGISTRY.generator("target-selection")
    for seed in (1, 2, 3):
        inst = instance_from_dict(dict(gen.func(seed=seed, **gen.options.validate({}))), file=None)
        groups = bus_groups(inst)
        # every candidate in exactly one group; a group is one line, arrivals rising along it
        flat = sorted(i for g in groups for i in g)
        assert flat == list(range(len(inst.candidates)))
        for g in groups:
            assert len({inst.candidates[i].line for i in g}) == 1
            t = [inst.candidates[i].arrival.mean for i in g]
            assert t == sorted(t)
        lines = {c.line for c in inst.candidates}
        assert len(groups) >= len(lines)
        res = api.solve(inst, "stash-bus")
        want = sorted(
            min((i for i in g if inst.eligible[i]), key=lambda i: (inst.costs[i], i))
            for g in groups
            if any(inst.eligible[i] for i in g)
        )
        got = sorted(inst.index[s] for s in res.solution["selected"])
        assert got == want
        assert res.objective == pytest.approx(float(np.sum(inst.costs[want])))
        assert res.verified == (res.status.value == "feasible")
        per_line = api.solve(inst, "stash")
        assert len(got) >= per_line.metrics["selected_count"]


@pytest.mark.unit
def test_the_street_window_keeps_a_connected_clipped_graph():
    import networkx as nx

    from mobopt.instances.drone_generators import clip_street_graph, street_graph

    ids, xy, edges, lengths = street_graph("campolide")
    cid, cxy, cedges, clen = clip_street_graph(ids, xy, edges, lengths, 1059.0, 721.0)
    xy = np.asarray(xy)
    centre = (xy.min(axis=0) + xy.max(axis=0)) / 2
    assert 10 < len(cid) < len(ids)
    assert np.all(np.abs(cxy[:, 0] - centre[0]) <= 1059.0 / 2 + 1e-6)
    assert np.all(np.abs(cxy[:, 1] - centre[1]) <= 721.0 / 2 + 1e-6)
    g = nx.Graph()
    g.add_nodes_from(range(len(cid)))
    g.add_edges_from(map(tuple, cedges))
    assert nx.is_connected(g)
    pos = {v: i for i, v in enumerate(ids)}
    old = {frozenset(e): ln for e, ln in zip(map(tuple, np.asarray(edges)), lengths)}
    for (a, b), ln in zip(cedges, clen):  # each kept street is an original one, same length
        assert old[frozenset((pos[cid[a]], pos[cid[b]]))] == pytest.approx(ln)
        assert np.allclose(cxy[a], xy[pos[cid[a]]])


@pytest.mark.unit
def test_a_joint_search_needs_one_configuration_meeting_every_target():
    from mobopt.reproduce.atlas import JointFit, Target

    rows = []
    for a, (x, y) in {1: (1.0, 5.0), 2: (2.0, 3.0), 3: (2.1, 9.0)}.items():
        for s in range(2):
            rows.append(_row("q", "a", s, objective=1, a=a, d="p", m_v=x))
            rows.append(_row("q", "a", s, objective=1, a=a, d="t", m_v=y))
    fit = JointFit(
        "q",
        "a",
        ("a",),
        (
            Target("p", "metrics.v", 2.0, Tolerance(rel=0.1), {"d": "p"}),
            Target("t", "metrics.v", 3.0, Tolerance(rel=0.1), {"d": "t"}),
        ),
    )
    row = _value_row(None, fit, otherwise=Verdict.DIFFERS)
    res = judge(row, _table(rows))
    assert res.value == 1 and res.verdict is Verdict.UNSTATED and "fitting: a = 2" in res.note
    res = judge(row, _table([r for r in rows if '"a": 2' not in r["instance_params"]]))
    assert res.value == 0 and res.verdict is Verdict.DIFFERS and "closest: a = 1" in res.note


@pytest.mark.slow
def test_a_chapter_runs_on_a_dask_scheduler_with_the_same_table(tmp_path):
    distributed = pytest.importorskip("distributed")
    from mobopt.reproduce import reproduce

    local = reproduce(["ch6"], tmp_path / "local", quick=True, isolation="inline", progress=False)
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        remote = reproduce(
            ["ch6"],
            tmp_path / "dask",
            quick=True,
            scheduler=cluster.scheduler_address,
            progress=False,
        )
    assert remote["chapters"]["ch6"] == local["chapters"]["ch6"]


@pytest.mark.unit
def test_multihop_energy_counts_hops_to_the_base_on_the_50_m_graph():
    from mobopt.instances.svpp import ENERGY_PER_BIT, evaluate_svpp, multihop_energy
    from mobopt.problems import instance_from_dict

    doc = {
        "problem": "svpp",
        "speed": 3.0,
        "max_turn_rate": 1.0,
        "sensors": [
            {"id": 0, "x": 20.0, "y": 20.0},
            {"id": 1, "x": 60.0, "y": 20.0, "data": 0.5},  # 40 m: one hop
            {"id": 2, "x": 100.0, "y": 20.0, "data": 0.25},  # 80 m: two hops via sensor 1
        ],
    }
    inst = instance_from_dict(doc, file=None)
    e = multihop_energy(inst)
    e1, e2 = ENERGY_PER_BIT
    bits = np.array([0.5, 0.25]) * 8e6
    assert e["node_energy_multihop_J"] == pytest.approx(e2 * (1 * bits[0] + 2 * bits[1]))
    assert e["node_energy_robot_J"] == pytest.approx(e1 * bits.sum())
    assert e["data_weighted_hops"] == pytest.approx((bits[0] + 2 * bits[1]) / bits.sum())
    far = dict(doc, sensors=doc["sensors"][:2] + [{"id": 2, "x": 170.0, "y": 20.0, "data": 0.1}])
    assert multihop_energy(instance_from_dict(far, file=None)) is None  # sensor 2 cut off
    from mobopt import api

    res = api.solve(inst, "held-karp")
    ev = evaluate_svpp(inst, res.solution)
    assert ev.metrics["robot_energy_J"] == pytest.approx(0.035 * res.objective)
