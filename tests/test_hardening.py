"""Issue 11 (hardening): every command refuses bad input with exit status 2 and one line naming
the file and the field, writes its files safely, and keeps its time limit end to end.

One test per class of the issue (parametrised over its examples), run in-process through
``mobopt.cli.main``; plus writes through a symlink, a FIFO and into a read-only folder.
"""

from __future__ import annotations

import json
import os
import stat
import threading
from pathlib import Path

import pytest
import yaml

from mobopt.cli import main
from mobopt.instances.schema import BUNDLED_DIR


def _run(capsys, argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _assert_refused(code, err, *named):
    assert code == 2, err
    assert "Traceback" not in err and "internal error" not in err, err
    assert len(err.strip().splitlines()) == 1, err
    for n in named:
        assert str(n) in err, (n, err)


def _listing(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def _bundled(name: str) -> dict:
    return yaml.safe_load((BUNDLED_DIR / f"{name}.yaml").read_text())


# ------------------------------------------------------------------ 1. output paths, safe writes

_OUTPUT_CASES = {
    "json-is-a-folder": (
        ["solve", "kdd-grid5", "--method", "greedy", "--json", "{d}/outdir"],
        "{d}/outdir",
    ),
    "json-under-a-file": (
        ["solve", "kdd-grid5", "--json", "{d}/afile/out.json"],
        "{d}/afile/out.json",
    ),
    "export-lp-ok-mps-bad": (
        ["export", "kdd-grid5", "--lp", "{d}/m.lp", "--mps", "{d}/afile/m.mps"],
        "{d}/afile/m.mps",
    ),
    "export-lp-folder": (["export", "kdd-grid5", "--lp", "{d}/outdir"], "{d}/outdir"),
    "plot-o-folder": (["plot", "kdd-grid5", "-o", "{d}/outdir"], "{d}/outdir"),
    "compare-plot-bad-json-ok": (
        ["compare", "kdd-grid5", "--plot", "{d}/afile/x.png", "--json", "{d}/c.json"],
        "{d}/afile/x.png",
    ),
    "generate-o-folder": (
        [
            "generate",
            "kdd",
            "--family",
            "grid",
            "--rows",
            "3",
            "--cols",
            "3",
            "--k",
            "1",
            "-o",
            "{d}/outdir",
        ],
        "{d}/outdir",
    ),
    "simulate-json-folder": (
        ["simulate", "target-selection-small", "--trials", "10", "--json", "{d}/outdir"],
        "{d}/outdir",
    ),
    "bench-o-a-file": (["bench", "covers", "-o", "{d}/afile"], "{d}/afile"),
}


@pytest.mark.unit
@pytest.mark.parametrize("case", sorted(_OUTPUT_CASES))
def test_unwritable_destinations_are_refused_up_front(tmp_path, capsys, case):
    (tmp_path / "outdir").mkdir()
    (tmp_path / "afile").write_text("")
    argv, named = _OUTPUT_CASES[case]
    before = _listing(tmp_path)
    code, _, err = _run(capsys, [a.format(d=tmp_path) for a in argv])
    _assert_refused(code, err, named.format(d=tmp_path))
    assert _listing(tmp_path) == before  # nothing written, no temporary left behind


@pytest.mark.unit
def test_output_group_is_all_or_nothing_and_leaves_no_temporary(tmp_path):
    from mobopt.core.errors import InstanceError
    from mobopt.core.files import OutputGroup, output_path, write_text

    (tmp_path / "a.txt").write_text("old")
    with pytest.raises(InstanceError):
        with OutputGroup() as g:
            g.write_text(tmp_path / "a.txt", "new")
            g.write_text(tmp_path / "a.txt" / "b.txt", "x")  # under a file
    assert (tmp_path / "a.txt").read_text() == "old"
    with pytest.raises(RuntimeError):
        with output_path(tmp_path / "p.png") as tmp:
            Path(tmp).write_text("half")
            raise RuntimeError("writer failed")
    assert _listing(tmp_path) == {"a.txt"}
    write_text(tmp_path / "new" / "sub" / "c.txt", "made")  # missing folders are created
    assert (tmp_path / "new" / "sub" / "c.txt").read_text() == "made"


@pytest.mark.unit
def test_json_through_a_symlink_and_a_fifo(tmp_path, capsys):
    target = tmp_path / "real.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    code, _, err = _run(capsys, ["solve", "kdd-grid5", "--method", "greedy", "--json", link])
    assert code == 0, err
    assert link.is_symlink() and json.loads(target.read_text())["method"] == "greedy"

    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()), daemon=True)
    reader.start()
    code, _, err = _run(capsys, ["solve", "kdd-grid5", "--method", "greedy", "--json", fifo])
    reader.join(10)
    assert code == 0, err
    assert got and json.loads(got[0])["method"] == "greedy"
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert _listing(tmp_path) == {"real.json", "link.json", "pipe.json"}


@pytest.mark.unit
@pytest.mark.skipif(
    not (os.path.exists("/dev/null") and os.path.exists("/dev/full")),
    reason="needs the /dev/null and /dev/full character devices",
)
def test_json_to_a_device_writes_through_and_never_replaces_it(capsys):
    """A device node is written to, not renamed over (as root a rename would replace it): /dev/null
    takes the JSON, /dev/full's "no space left" is exit 2 naming the option; both stay devices."""
    code, _, err = _run(
        capsys, ["solve", "atsp-br17", "--method", "patching", "--json", "/dev/null"]
    )
    assert code == 0, err
    code, _, err = _run(
        capsys, ["solve", "atsp-br17", "--method", "patching", "--json", "/dev/full"]
    )
    assert code == 2 and "--json" in err and "/dev/full" in err and "Traceback" not in err
    for dev in ("/dev/null", "/dev/full"):
        assert stat.S_ISCHR(os.stat(dev).st_mode), dev


@pytest.mark.unit
def test_read_only_folder_is_refused(tmp_path, capsys):
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        pytest.skip(
            "root ignores folder permissions (the is-a-folder and under-a-file cases run as root)"
        )
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        for argv in (
            ["solve", "kdd-grid5", "--json", ro / "out.json"],
            [
                "generate",
                "kdd",
                "--family",
                "grid",
                "--rows",
                "3",
                "--cols",
                "3",
                "--k",
                "1",
                "-o",
                ro / "g.yaml",
            ],
        ):
            code, _, err = _run(capsys, argv)
            _assert_refused(code, err, ro)
            assert list(ro.iterdir()) == []
    finally:
        ro.chmod(0o700)


# ------------------------------------------------------------------ 7. time limits end to end

_EXACT = [
    ("cover-scpa1", "exact"),
    ("cover-scp41-gamma90", "exact"),
    ("cover-max-scp41-k10", "exact"),
    ("kdd-campolide", "exact"),
    ("ekdd-campolide", "exact"),
    ("mindd-campolide", "exact"),
    ("atsp-ftv70", "exact"),
    ("atsp-ftv70", "dfj-pyomo"),
    ("atsp-ftv70", "mtz"),
    ("target-selection-thesis", "exact"),
    ("cluster-radius-n400", "exact"),
    ("sdd-campolide", "exact"),
]


@pytest.mark.solver
@pytest.mark.parametrize("instance,method", _EXACT, ids=[f"{i}-{m}" for i, m in _EXACT])
def test_exact_methods_keep_a_tiny_time_limit_with_a_valid_bound(
    tmp_path, capsys, instance, method
):
    out = tmp_path / "r.json"
    code, _, err = _run(
        capsys, ["solve", instance, "--method", method, "--time-limit", "0.01", "--json", out]
    )
    assert code == 0, err
    res = json.loads(out.read_text())
    assert res["status"] in ("optimal", "feasible"), res["message"]
    assert res["bound"] is not None and res["gap"] is not None, res["message"]
    if res["objective"] is not None:  # the bound is valid: never beyond the verified objective
        if res["sense"] == "max":
            assert res["bound"] >= res["objective"] - 1e-6
        else:
            assert res["bound"] <= res["objective"] + 1e-6
    # the limit was seen (no wall-time assertion: the machine is shared): either the method
    # finished within it, proven, or it stopped because of it
    assert res["status"] == "optimal" or res["stop"] == "time_limit", (res["status"], res["stop"])


# ------------------------------------------------------------------ 5. result files as input


def _result(problem="target-selection", status="feasible", solution=None, **extra):
    doc = {
        "problem": problem,
        "instance": "x",
        "method": "exact",
        "status": status,
        "stop": "completed",
        "objective": 1.0,
        "bound": None,
        "solution": solution,
        "sense": "min",
    }
    doc.update(extra)
    return doc


_RESULT_CASES = {
    "not-a-result": ("simulate", "target-selection-small", {"foo": 1}, "foo"),
    "missing-status": (
        "simulate",
        "target-selection-small",
        {"problem": "target-selection", "stop": "completed"},
        "status",
    ),
    "bogus-status": ("simulate", "target-selection-small", _result(status="bogus"), "status"),
    "another-problem": (
        "simulate",
        "target-selection-small",
        _result(problem="kdd", solution={"sites": [0]}),
        "problem",
    ),
    "unknown-stop": (
        "simulate",
        "target-selection-small",
        _result(solution={"selected": ["no-such-stop"]}),
        "solution",
    ),
    "wrong-type": ("simulate", "target-selection-small", _result(objective="high"), "objective"),
    "plot-another-problem": (
        "plot",
        "kdd-grid5",
        _result(solution={"selected": ["A1"]}),
        "problem",
    ),
    "plot-unknown-site": (
        "plot",
        "kdd-grid5",
        _result(problem="kdd", sense="max", solution={"sites": [10**6]}),
        "solution",
    ),
    "list-item": (
        "plot",
        "kdd-grid5",
        [_result(problem="kdd", sense="max", solution=None), {"x": 1}],
        "[1].x",
    ),
}


@pytest.mark.unit
@pytest.mark.parametrize("case", sorted(_RESULT_CASES))
def test_result_files_are_validated_like_instances(tmp_path, capsys, case):
    command, instance, doc, field = _RESULT_CASES[case]
    res = tmp_path / "res.json"
    res.write_text(json.dumps(doc))
    argv = [command, instance, "--result", res]
    argv += ["--trials", "10"] if command == "simulate" else ["-o", tmp_path / "p.png"]
    code, _, err = _run(capsys, argv)
    _assert_refused(code, err, res, f"field '{field}'")
    assert not (tmp_path / "p.png").exists()


# ------------------------------------------------------------------ 2. duplicate YAML keys


@pytest.mark.unit
@pytest.mark.parametrize("where", ["top", "nested", "same-line-flow"])
def test_duplicate_yaml_keys_are_refused_with_key_and_line(tmp_path, capsys, where):
    text = (BUNDLED_DIR / "kdd-grid5.yaml").read_text()
    if where == "top":
        text = text.replace("\nk: 3\n", "\nk: 3\nk: 5\n", 1)
        key = "k"
    elif where == "nested":
        text = text + "radio: {altitude_m: 50, altitude_m: 60}\n"
        key = "altitude_m"
    else:
        text = text + "best_known2: {a: 1, a: 2}\n"
        key = "a"
    bad = tmp_path / "dup.yaml"
    bad.write_text(text)
    line = next(
        i + 1
        for i, ln in reversed(list(enumerate(text.splitlines())))
        if f"{key}:" in ln or f"{key} :" in ln
    )
    code, _, err = _run(capsys, ["solve", bad, "--json", tmp_path / "r.json"])
    _assert_refused(code, err, bad, f"'{key}'", f"line {line}")
    assert not (tmp_path / "r.json").exists()


@pytest.mark.unit
def test_yaml_merge_keys_are_not_duplicates(tmp_path):
    from mobopt.instances.schema import read_yaml

    p = tmp_path / "m.yaml"
    p.write_text("base: &b {x: 1, y: 2}\nother:\n  <<: *b\n  x: 5\n")
    assert read_yaml(p)["other"] == {"x": 5, "y": 2}


# ------------------------------------------------------------------ 3. radio overrides, numbers


def _kdd_radio(**radio):
    d = _bundled("kdd-grid5")
    d.pop("coverage_radius")
    d["radio"] = radio
    return d


def _cluster(**changes):
    d = {"problem": "cluster-radius", "field": {"length": 20, "width": 10}, "nodes": 400}
    d.update(changes)
    return d


def _max_cover_k(k):
    d = _bundled("cover-max-trap")
    d["k"] = k
    return d


_NUMBER_CASES = {
    "b_nlos-zero": (_kdd_radio(b_nlos=0), "radio.b_nlos", ">= 1"),
    "p_tx-huge": (_kdd_radio(p_tx_dbm=1e6), "radio.p_tx_dbm", "<= 60"),
    "altitude-negative": (_kdd_radio(altitude_m=-100), "radio.altitude_m", ">= 0"),
    "bandwidth-negative": (_kdd_radio(bandwidth_mhz=-100), "radio.bandwidth_mhz", "> 0"),
    "reach-overflows": (_kdd_radio(b_nlos=1, p_tx_dbm=60, noise_dbm=-200), "radio", "1000 km"),
    "max-cover-k-huge": (_max_cover_k(10**12), "k", "number of columns"),
    "cluster-nodes-huge": (_cluster(nodes=10**12), "nodes", "holds up to N ="),
    "cluster-field-huge": (_cluster(field={"length": 1e300, "width": 1e300}), "field", "finite"),
    "cluster-hop-range-tiny": (_cluster(hop_range=1e-9), "hop_range", "at most 100,000"),
}


@pytest.mark.unit
@pytest.mark.parametrize("case", sorted(_NUMBER_CASES))
def test_out_of_range_numbers_are_refused_with_the_limit(tmp_path, capsys, case):
    doc, field, limit = _NUMBER_CASES[case]
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(doc))
    code, _, err = _run(capsys, ["show", bad])
    _assert_refused(code, err, bad, f"field '{field}'", limit)


@pytest.mark.unit
def test_graphml_without_nodes_is_refused(tmp_path, capsys):
    (tmp_path / "empty.graphml").write_text(
        "<?xml version='1.0' encoding='utf-8'?>\n<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\">"
        '<graph edgedefault="undirected"></graph></graphml>\n'
    )
    bad = tmp_path / "g.yaml"
    bad.write_text(
        yaml.safe_dump(
            {
                "problem": "kdd",
                "k": 1,
                "coverage_radius": 10,
                "street_graph": {"file": "empty.graphml"},
            }
        )
    )
    code, _, err = _run(capsys, ["show", bad])
    _assert_refused(code, err, bad, "street_graph.file", "no nodes")


# ------------------------------------------------------------------ 6. bench


def _suite(tmp_path, run: dict) -> Path:
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump({"suite": "hardening", "runs": [run]}))
    return p


def _bench_case(tmp_path, case):
    bad_k = _bundled("cover-max-trap")
    bad_k["k"] = -1
    (tmp_path / "badk.yaml").write_text(yaml.safe_dump(bad_k))
    runs = {
        "bad-instance": (
            {
                "problem": "max-cover",
                "name": "r",
                "instances": ["badk.yaml"],
                "methods": ["greedy"],
            },
            [],
            ["badk.yaml", "field 'k'"],
        ),
        "unknown-generator-option": (
            {
                "problem": "set-cover",
                "name": "r",
                "generate": {"bogus": [1]},
                "methods": ["greedy"],
            },
            [],
            ["bogus"],
        ),
        "workers-0": (None, ["--workers", "0"], ["--workers"]),
        "scale-0": (None, ["--scale", "0"], ["--scale"]),
        "scale-nan": (None, ["--scale", "nan"], ["--scale"]),
        "scheduler-unreachable": (None, ["--scheduler", "not-a-host:99999"], ["--scheduler"]),
        "scheduler-refused": (None, ["--scheduler", "127.0.0.1:9"], ["--scheduler"]),
    }
    run, extra, named = runs[case]
    if run is None:
        run = {
            "problem": "max-cover",
            "name": "r",
            "instances": ["bundled:cover-max-trap.yaml"],
            "methods": ["greedy"],
        }
    return _suite(tmp_path, run), extra, named


@pytest.mark.unit
@pytest.mark.parametrize(
    "case",
    [
        "bad-instance",
        "unknown-generator-option",
        "workers-0",
        "scale-0",
        "scale-nan",
        "scheduler-unreachable",
        "scheduler-refused",
    ],
)
def test_bench_refuses_bad_options_and_suites_before_the_first_task(tmp_path, capsys, case):
    import time

    suite, extra, named = _bench_case(tmp_path, case)
    out = tmp_path / "out"
    t0 = time.monotonic()
    code, _, err = _run(capsys, ["bench", suite, "-o", out, *extra])
    _assert_refused(code, err, *named)
    assert time.monotonic() - t0 < 5
    assert not (out / "results.csv").exists()


@pytest.mark.unit
def test_stale_bench_lock_does_not_block(tmp_path):
    from mobopt.benchmarks.runner import _lock_folder

    (tmp_path / ".lock").write_text("999999999\n")  # left by a killed bench: no such process
    fh = _lock_folder(tmp_path)
    try:
        assert (tmp_path / ".lock").read_text().strip() == str(os.getpid())
    finally:
        fh.close()


# ------------------------------------------------------------------ 4. sizes that cannot fit

_SIZE_CASES = {
    "kdd-grid-1e9-points": (
        [
            "generate",
            "kdd",
            "--family",
            "grid",
            "--rows",
            "31623",
            "--cols",
            "31623",
            "-o",
            "{d}/g.yaml",
        ],
        "rows",
    ),
    "atsp-1e5-cities": (["generate", "atsp", "--n", "100000", "-o", "{d}/a.yaml"], "n"),
    "l1-yaml-1e9-nodes": (["show", "{d}/l1.yaml"], "nodes"),
    "simulate-1e12-trials": (
        ["simulate", "target-selection-thesis", "--trials", str(10**12)],
        "--trials",
    ),
    "simulate-cluster-radius-1e9-trials": (
        ["simulate", "cluster-radius-n400", "--trials", str(10**9)],
        "--trials",
    ),
    "simulate-cluster-protocol-1e9-trials": (
        ["simulate", "cluster-protocol-small", "--trials", str(10**9)],
        "--trials",
    ),
    "simulate-tracking-1e9-trials": (
        ["simulate", "tracking-small", "--trials", str(10**9)],
        "--trials",
    ),
}


@pytest.mark.unit
def test_every_simulation_can_estimate_its_time():
    """``simulate`` checks the time a request needs before it starts: every simulate action carries
    a measured rate or a size-based estimate (a missing one would run a huge --trials for ever)."""
    from mobopt import api
    from mobopt.problems import REGISTRY

    problems = [p for p in REGISTRY if "simulate" in p.actions]
    assert len(problems) >= 4
    for p in problems:
        sim = p.action("simulate")
        assert sim.trials_per_second or sim.estimate_seconds, sim.name
        inst = api.load(p.examples[0])
        one, ten = sim.seconds(inst, 100, 5), sim.seconds(inst, 1000, 5)
        assert one is not None and ten is not None and 0 < one < ten, sim.name


@pytest.mark.unit
@pytest.mark.parametrize("case", sorted(_SIZE_CASES))
def test_requests_that_cannot_fit_are_refused_with_the_estimate(
    tmp_path, capsys, monkeypatch, case
):
    monkeypatch.delenv("MOBOPT_MAX_MEMORY_GB", raising=False)
    monkeypatch.delenv("MOBOPT_MAX_SECONDS", raising=False)
    (tmp_path / "l1.yaml").write_text(
        yaml.safe_dump(
            {
                "problem": "l1-recovery",
                "nodes": 10**9,
                "measurements": 10,
                "signal": {"sparsity": 1},
            }
        )
    )
    argv, field = _SIZE_CASES[case]
    before = _listing(tmp_path)
    code, _, err = _run(capsys, [a.format(d=tmp_path) for a in argv])
    _assert_refused(code, err, f"field '{field}'", "needs ~")
    assert ("GiB" in err and "MOBOPT_MAX_MEMORY_GB" in err) or "MOBOPT_MAX_SECONDS" in err
    assert _listing(tmp_path) == before


@pytest.mark.unit
def test_memory_cap_can_be_set_explicitly(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MOBOPT_MAX_MEMORY_GB", "0.001")
    code, _, err = _run(
        capsys,
        [
            "generate",
            "kdd",
            "--family",
            "grid",
            "--rows",
            "30",
            "--cols",
            "30",
            "-o",
            tmp_path / "g.yaml",
        ],
    )
    _assert_refused(code, err, "MOBOPT_MAX_MEMORY_GB is 0.001 GiB")
    monkeypatch.setenv("MOBOPT_MAX_MEMORY_GB", "64")
    code, _, err = _run(
        capsys,
        [
            "generate",
            "kdd",
            "--family",
            "grid",
            "--rows",
            "4",
            "--cols",
            "4",
            "--k",
            "2",
            "-o",
            tmp_path / "g.yaml",
        ],
    )
    assert code == 0, err
