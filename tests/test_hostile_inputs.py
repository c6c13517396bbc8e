"""Hostile inputs to the newer problems (svpp, k-svpp, min-threat, cluster-protocol, tracking),
their generators, ``simulate``, ``plot --result``, ``.npz`` instances and ``report``: a bad input
exits with status 2 and one line naming the file and the field (or option), with no traceback
and nothing written; a valid edge case still works. One section per class of failure:

1. sizes that cannot fit, refused before allocating (and the memory cap is the tightest limit);
2. infinite or degenerate numbers;
3. tracking and ``simulate`` options;
4. result files given to ``plot`` / ``simulate``;
5. the run folder given to ``report``;
6. raw HiGHS options, a FIFO without a reader, odd ``.npz`` files, duplicate node ids;
7. the time budget of a command (the arithmetic; wall times go to docs/benchmarks/time_limits.md);
8. degenerate energies, scratch folders, benchmark output paths.
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from mobopt.cli import main
from mobopt.instances.schema import BUNDLED_DIR


def _run(capsys, argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _refused(code, err, *named):
    assert code == 2, err
    assert "Traceback" not in err and "internal error" not in err, err
    assert len(err.strip().splitlines()) == 1, err
    for n in named:
        assert str(n) in err, (n, err)


def _listing(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def _bundled(name: str) -> dict:
    return yaml.safe_load((BUNDLED_DIR / f"{name}.yaml").read_text())


def _write(tmp_path: Path, name: str, doc) -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc) if not isinstance(doc, str) else doc)
    return p


# ------------------------------------------------------------------ 1. sizes that cannot fit

_SIZE_CASES = {
    "cluster-protocol-1e6-nodes": (
        ["generate", "cluster-protocol", "--count", "1000000", "-o", "{d}/c.yaml"],
        "count",
    ),
    "tracking-5e6-random-nodes": (
        ["generate", "tracking", "--layout", "random", "--count", "5000000", "-o", "{d}/t.yaml"],
        "count",
    ),
    "tracking-5e6-grid-nodes": (
        ["generate", "tracking", "--rows", "2500", "--cols", "2000", "-o", "{d}/t.yaml"],
        "rows",
    ),
    "min-threat-1e9-agents": (
        ["generate", "min-threat", "--agents", str(10**9), "-o", "{d}/m.yaml"],
        "agents",
    ),
}


@pytest.mark.unit
@pytest.mark.parametrize("case", sorted(_SIZE_CASES))
def test_sizes_that_cannot_fit_are_refused_before_allocating(tmp_path, capsys, monkeypatch, case):
    monkeypatch.delenv("MOBOPT_MAX_MEMORY_GB", raising=False)
    argv, field = _SIZE_CASES[case]
    t0 = time.process_time()
    code, _, err = _run(capsys, [a.format(d=tmp_path) for a in argv])
    _refused(code, err, f"field '{field}'", "needs ~", "GiB")
    assert time.process_time() - t0 < 5  # refused from the sizes, not after building anything
    assert _listing(tmp_path) == set()


@pytest.mark.unit
def test_svpp_all_pairs_tangents_that_cannot_fit_are_refused(tmp_path, capsys, monkeypatch):
    """3,000 sensors: the exact method's all-pairs tangent tables (O(n^3) while built) are refused
    before they are built, and no result file is written."""
    monkeypatch.delenv("MOBOPT_MAX_MEMORY_GB", raising=False)
    ang = np.linspace(0, 2 * np.pi, 3000, endpoint=False)
    pts = [
        {"id": k, "x": float(5e3 * np.cos(a)), "y": float(5e3 * np.sin(a))}
        for k, a in enumerate(ang)
    ]
    bad = _write(tmp_path, "s.yaml", {"problem": "svpp", "turn_radius": 2.0, "sensors": pts})
    code, _, err = _run(capsys, ["solve", bad, "--json", tmp_path / "r.json"])
    _refused(code, err, "field 'sensors'", "tangent tables of 3,000", "GiB")
    assert not (tmp_path / "r.json").exists()


@pytest.mark.unit
def test_a_dense_cluster_protocol_instance_is_refused_from_its_points(tmp_path, capsys):
    """Clustered points defeat the uniform estimate of the generator; the instance's own check
    bins the points, and its count of pairs within range is an upper bound of the true one."""
    from scipy.spatial import cKDTree

    from mobopt.instances.cluster_protocol import pairs_within_bound

    rng = np.random.default_rng(3)
    for n, r in ((1500, 3.0), (800, 25.0), (400, 0.5)):
        xy = rng.random((n, 2)) * 100
        xy[: n // 2] *= 0.05  # half the points in one corner
        exact = len(cKDTree(xy).query_pairs(r))
        assert exact <= pairs_within_bound(xy, r) <= n * (n - 1) / 2
    doc = _bundled("cluster-protocol-small")
    doc["nodes"] = [{"id": i, "x": 1.0 + 1e-3 * i, "y": 1.0} for i in range(3000)]
    bad = _write(tmp_path, "dense.yaml", doc)
    os.environ["MOBOPT_MAX_MEMORY_GB"] = "0.05"
    try:
        code, _, err = _run(capsys, ["show", bad])
    finally:
        del os.environ["MOBOPT_MAX_MEMORY_GB"]
    _refused(code, err, bad, "field 'nodes'", "pairs within")


@pytest.mark.unit
def test_memory_cap_is_the_tightest_limit(monkeypatch):
    """RLIMIT_AS (what is left of it), the cgroup's limit and the RAM: the smallest one wins and
    the refusal says which."""
    import resource

    from mobopt.core import limits
    from mobopt.core.errors import InstanceError

    monkeypatch.delenv("MOBOPT_MAX_MEMORY_GB", raising=False)
    soft = 64 * limits.GIB  # far above what this process maps, far below "unlimited"
    monkeypatch.setattr(resource, "getrlimit", lambda which: (soft, resource.RLIM_INFINITY))
    monkeypatch.setattr(limits, "_cgroup_left", lambda: 3 * limits.GIB)
    monkeypatch.setattr(limits, "total_memory_bytes", lambda: 128 * limits.GIB)
    got = limits.memory_limits()
    assert got["cgroup"] == 3 * limits.GIB and got["RAM"] == 128 * limits.GIB
    assert 0 < got["RLIMIT_AS"] < soft
    assert limits.memory_cap_bytes() == 3 * limits.GIB
    with pytest.raises(InstanceError, match="cgroup's memory limit leaves 3 GiB"):
        limits.check_memory(4 * limits.GIB, "x", "f")
    monkeypatch.setattr(limits, "_cgroup_left", lambda: None)
    monkeypatch.setattr(resource, "getrlimit", lambda which: (2 * limits.GIB, 2 * limits.GIB))
    with pytest.raises(InstanceError, match="RLIMIT_AS"):
        limits.check_memory(2 * limits.GIB, "x", "f")
    limits.check_memory(0.001 * limits.GIB, "x", "f")  # fits


@pytest.mark.unit
def test_cgroup_limit_is_read_from_v1_and_v2_files(tmp_path, monkeypatch):
    from mobopt.core import limits

    v2 = tmp_path / "v2"
    (v2 / "job").mkdir(parents=True)
    (v2 / "job" / "memory.max").write_text(str(4 * limits.GIB))
    (v2 / "job" / "memory.current").write_text(str(3 * limits.GIB))
    (v2 / "job" / "memory.stat").write_text(f"anon 1\nfile {2 * limits.GIB}\n")
    (v2 / "memory.max").write_text("max\n")
    files = {"/proc/self/cgroup": "0::/job\n"}
    real_read, real_isdir = limits._read, os.path.isdir

    def fake_read(path):
        if path in files:
            return files[path]
        return real_read(path.replace("/sys/fs/cgroup", str(v2)))

    monkeypatch.setattr(limits, "_read", fake_read)
    monkeypatch.setattr(
        os.path, "isdir", lambda p: real_isdir(str(p).replace("/sys/fs/cgroup", str(v2)))
    )
    # 4 GiB limit, 3 GiB used of which 2 GiB is file cache: 3 GiB left
    assert limits._cgroup_left() == 3 * limits.GIB
    (v2 / "job" / "memory.max").write_text("max\n")
    assert limits._cgroup_left() is None


# ------------------------------------------------------------------ 2. infinite / degenerate numbers


def _svpp(**changes):
    d = _bundled("svpp-tiny6")
    d.update(changes)
    return d


def _min_threat(**changes):
    d = _bundled("min-threat-sim1")
    d.update(changes)
    return d


_NUMBER_CASES = {
    "svpp-infinite-turning-radius": (_svpp(speed=1e300, max_turn_rate=1e-300), "speed", "inf"),
    "svpp-reading-length-1e300": (
        _svpp(sensors=[{"id": 0, "x": 10, "y": 10}, {"id": 1, "x": 40, "y": 5, "data": 1e300}]),
        "sensors[1].data",
        "reading length",
    ),
    "min-threat-infinite-turning-radius": (
        {
            **{k: v for k, v in _min_threat().items() if k not in ("turn_radius",)},
            "speed": 1e300,
            "max_turn_rate": 1e-300,
        },
        "speed",
        "inf",
    ),
    "min-threat-region-1e300": (
        _min_threat(region={"rectangle": [0, 0, 1e300, 1e300]}),
        "region.rectangle[2]",
        "at most 1e+09 m",
    ),
}


@pytest.mark.unit
@pytest.mark.parametrize("case", sorted(_NUMBER_CASES))
def test_infinite_or_huge_numbers_are_refused(tmp_path, capsys, case):
    doc, field, words = _NUMBER_CASES[case]
    bad = _write(tmp_path, "bad.yaml", doc)
    code, _, err = _run(capsys, ["show", bad])
    _refused(code, err, bad, f"field '{field}'", words)


@pytest.mark.unit
@pytest.mark.parametrize(
    "argv,field",
    [
        (["svpp", "--speed", "1e300", "--max_turn_rate", "1e-300"], "speed"),
        (["svpp", "--speed", "30", "--side", "50"], "side"),  # a field smaller than 2R
        (["min-threat", "--width", "1e300", "--height", "1e300"], "width"),
        (["min-threat", "--width", "10", "--turn_radius", "3"], "width"),
    ],
    ids=["svpp-inf-R", "svpp-field-below-2R", "min-threat-1e300", "min-threat-no-room"],
)
def test_generators_refuse_degenerate_fields(tmp_path, capsys, argv, field):
    code, _, err = _run(capsys, ["generate", *argv, "-o", tmp_path / "g.yaml"])
    _refused(code, err, f"field '{field}'")
    assert _listing(tmp_path) == set()


# ------------------------------------------------------------------ 3. tracking / simulate options


@pytest.mark.unit
@pytest.mark.parametrize(
    "anchors,field", [([[0], 11, 132, 143], "anchors[0]"), ([0, 11, {"a": 1}], "anchors[2]")]
)
def test_tracking_anchor_ids_must_be_scalars(tmp_path, capsys, anchors, field):
    doc = _bundled("tracking-small")
    doc["anchors"] = anchors
    bad = _write(tmp_path, "t.yaml", doc)
    code, _, err = _run(capsys, ["show", bad])
    _refused(code, err, bad, f"field '{field}'")


@pytest.mark.unit
@pytest.mark.parametrize(
    "argv,field",
    [
        (["solve", "tracking-small", "--option", "horizon=100000"], "option horizon"),
        (["solve", "tracking-small", "--option", "integrator=bogus"], "option integrator"),
        (["simulate", "tracking-small", "--trials", "1", "--integrator", "bogus"], "integrator"),
        (["simulate", "tracking-small", "--trials", "1", "--horizon", "1.5"], "option horizon"),
        (["simulate", "tracking-small", "--trials", "1", "--bogus", "3"], "option bogus"),
    ],
    ids=["horizon-past-run", "integrator", "sim-integrator", "sim-horizon-float", "sim-unknown"],
)
def test_tracking_and_simulate_options_are_checked(tmp_path, capsys, argv, field):
    code, _, err = _run(capsys, [*argv, "--json", tmp_path / "r.json"])
    _refused(code, err, field)
    assert not (tmp_path / "r.json").exists()
    if "--bogus" in argv:  # the known options are listed
        assert "known: filter" in err and "horizon" in err


@pytest.mark.unit
def test_simulate_still_takes_its_known_options(capsys):
    code, out, err = _run(capsys, ["simulate", "tracking-small", "--trials", "1", "--horizon", "2"])
    assert code == 0, err
    assert "coverage" in out


# ------------------------------------------------------------------ 4. result files


def _svpp_result(tmp_path) -> dict:
    from mobopt import api

    res = api.solve(api.load("svpp-tiny6"), "held-karp")
    assert res.status.value == "optimal"
    return res.to_json()


@pytest.fixture(scope="module")
def svpp_result(tmp_path_factory):
    return _svpp_result(tmp_path_factory.mktemp("r"))


@pytest.fixture(scope="module")
def tracking_result():
    from mobopt import api

    return api.solve(api.load("tracking-small"), "rekf").to_json()


def _mutated(doc: dict, change) -> dict:
    d = json.loads(json.dumps(doc))
    change(d["solution"])
    return d


@pytest.mark.unit
@pytest.mark.parametrize(
    "change,words",
    [
        (lambda s: s["path"][0].__setitem__("radius", "NaN"), "radius"),
        (lambda s: s["path"][0].__setitem__("type", "spline"), "spline"),
    ],
    ids=["radius-nan", "piece-type"],
)
def test_plot_refuses_a_path_it_cannot_draw(tmp_path, capsys, svpp_result, change, words):
    res = tmp_path / "r.json"
    res.write_text(json.dumps(_mutated(svpp_result, change)))
    code, _, err = _run(capsys, ["plot", "svpp-tiny6", "--result", res, "-o", tmp_path / "p.png"])
    _refused(code, err, res, "field 'solution'", words)
    assert not (tmp_path / "p.png").exists()


@pytest.mark.unit
@pytest.mark.parametrize("command", ["plot", "simulate"])
def test_a_tracking_result_with_the_wrong_number_of_estimates(
    tmp_path, capsys, tracking_result, command
):
    res = tmp_path / "r.json"
    res.write_text(
        json.dumps(
            _mutated(tracking_result, lambda s: s.__setitem__("estimates", s["estimates"][:5]))
        )
    )
    extra = ["-o", tmp_path / "p.png"] if command == "plot" else ["--trials", "1"]
    code, _, err = _run(capsys, [command, "tracking-small", "--result", res, *extra])
    _refused(code, err, res, "field 'solution'", "estimates")
    assert not (tmp_path / "p.png").exists()
    good = tmp_path / "good.json"
    good.write_text(json.dumps(tracking_result))
    code, _, err = _run(
        capsys, ["plot", "tracking-small", "--result", good, "-o", tmp_path / "p.png"]
    )
    assert code == 0, err
    assert (tmp_path / "p.png").stat().st_size > 0


# ------------------------------------------------------------------ 5. report


def _results_dir(tmp_path: Path) -> Path:
    src = Path(__file__).resolve().parents[1] / "docs" / "benchmarks" / "suites" / "covers"
    d = tmp_path / "run"
    d.mkdir()
    for name in ("summary.md", "results.csv"):
        (d / name).write_bytes((src / name).read_bytes())
    return d


@pytest.mark.unit
@pytest.mark.parametrize(
    "case", ["summary-not-utf8", "summary-a-folder", "results-binary", "results-empty", "foreign"]
)
def test_report_refuses_a_broken_run_folder(tmp_path, capsys, case):
    d = tmp_path / "run"
    d.mkdir()
    if case == "summary-not-utf8":
        (d / "summary.md").write_bytes(b"# x\n\xff\xfe\n")
        named = "summary.md"
    elif case == "summary-a-folder":
        (d / "summary.md").mkdir()
        named = "summary.md"
    else:
        named = "results.csv"
        data = {
            "results-binary": bytes(range(256)),
            "results-empty": b"",
            "foreign": b"a,b\n1,2\n",
        }[case]
        (d / "results.csv").write_bytes(data)
    before = _listing(d)
    code, _, err = _run(capsys, ["report", d, "-o", tmp_path / "r.html"])
    _refused(code, err, named)
    assert _listing(d) == before and not (tmp_path / "r.html").exists()


@pytest.mark.unit
def test_report_never_embeds_a_file_outside_the_run_folder(tmp_path, capsys):
    d = _results_dir(tmp_path)
    secret = tmp_path / "secret.png"
    secret.write_bytes(b"\x89PNG secret bytes")
    (d / "inside.png").write_bytes(b"\x89PNG inside")
    (d / "link.png").symlink_to(secret)
    text = (d / "summary.md").read_text()
    (d / "summary.md").write_text(
        text + "\n![a](../secret.png)\n![b](link.png)\n![c](inside.png)\n"
    )
    code, _, err = _run(capsys, ["report", d, "-o", tmp_path / "r.html"])
    assert code == 0, err
    page = (tmp_path / "r.html").read_text()
    import base64

    assert base64.b64encode(b"\x89PNG secret bytes").decode() not in page
    assert base64.b64encode(b"\x89PNG inside").decode() in page
    assert page.count("outside the results folder") == 2


# ------------------------------------------------------------------ 6. still failing before


@pytest.mark.solver
def test_unknown_highs_option_is_bad_input_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "r.json"
    for opt in ("solver_options={bogus_option: 1}", "solver_options={presolve: 3}"):
        code, _, err = _run(capsys, ["solve", "atsp-br17", "--option", opt, "--json", out])
        _refused(code, err, "option solver_options.")
        assert not out.exists()
    code, _, err = _run(
        capsys,
        ["solve", "atsp-br17", "--option", "solver_options={presolve: 'off'}", "--json", out],
    )
    assert code == 0, err
    assert json.loads(out.read_text())["status"] == "optimal"


@pytest.mark.unit
def test_json_on_a_fifo_without_reader_neither_blocks_nor_replaces_it(tmp_path):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    # a separate process: if it blocked, the timeout would end it (and fail the test)
    proc = subprocess.run(
        [sys.executable, "-m", "mobopt", "solve", "atsp-br17", "--method", "patching"]
        + ["--json", str(fifo)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2, proc.stderr
    assert "no process is reading" in proc.stderr and "--json" in proc.stderr
    import stat

    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert _listing(tmp_path) == {"pipe.json"}


def _kdd_npz(tmp_path: Path) -> tuple[dict, dict]:
    from mobopt.problems import REGISTRY, dump_instance

    gen = REGISTRY.generator("kdd")
    doc = gen.func(seed=0, **gen.options.validate({"rows": 4, "cols": 4, "k": 1}, where="t"))
    dump_instance(doc, tmp_path / "g.yaml", binary="npz")
    with np.load(tmp_path / "g.npz") as z:
        arrays = {k: z[k] for k in z.files}
    return yaml.safe_load((tmp_path / "g.yaml").read_text()), arrays


@pytest.mark.unit
def test_odd_npz_files_are_refused_before_numpy_allocates(tmp_path, capsys):
    doc, arrays = _kdd_npz(tmp_path)
    # a single .npy array under an .npz name
    np.save(tmp_path / "single.npy", np.zeros(3))
    os.replace(tmp_path / "single.npy", tmp_path / "single.npz")
    # a header claiming 10^12 rows for a member of a few bytes
    with zipfile.ZipFile(tmp_path / "liar.npz", "w") as zf:
        for name, v in arrays.items():
            buf = io.BytesIO()
            np.save(buf, v)
            data = buf.getvalue()
            if name == "xy":
                hdr = np.lib.format.header_data_from_array_1_0(v)
                hdr["shape"] = (10**12, 2)
                head = io.BytesIO()
                np.lib.format.write_array_header_1_0(head, hdr)
                data = head.getvalue() + data[len(head.getvalue()) :]
            zf.writestr(f"{name}.npy", data)
    for npz, field, words in (
        ("single.npz", "street_graph.npz", "single .npy array"),
        ("liar.npz", "street_graph.npz.xy", "claims shape (1000000000000, 2)"),
    ):
        bad = _write(tmp_path, f"{npz}.yaml", {**doc, "street_graph": {"npz": npz}})
        code, _, err = _run(capsys, ["show", bad])
        _refused(code, err, bad, f"field '{field}'", words)
    code, _, err = _run(capsys, ["show", tmp_path / "g.yaml"])  # the honest one loads
    assert code == 0, err


@pytest.mark.unit
def test_duplicate_street_node_ids_are_named(tmp_path, capsys):
    doc = _bundled("kdd-grid5")
    doc["street_graph"]["nodes"].append(dict(doc["street_graph"]["nodes"][3]))
    bad = _write(tmp_path, "dup.yaml", doc)
    code, _, err = _run(capsys, ["show", bad])
    _refused(code, err, bad, "duplicate node id", "nodes[25].id")
    graphml = tmp_path / "g.graphml"
    graphml.write_text(
        '<?xml version="1.0"?><graphml xmlns="http://graphml.graphdrawing.org/xmlns">'
        '<key id="x" for="node" attr.name="x" attr.type="double"/>'
        '<key id="y" for="node" attr.name="y" attr.type="double"/>'
        '<key id="l" for="edge" attr.name="length" attr.type="double"/>'
        '<graph edgedefault="undirected">'
        '<node id="a"><data key="x">0</data><data key="y">0</data></node>'
        '<node id="b"><data key="x">10</data><data key="y">0</data></node>'
        '<node id="a"><data key="x">5</data><data key="y">5</data></node>'
        '<edge source="a" target="b"><data key="l">10</data></edge>'
        "</graph></graphml>\n"
    )
    bad = _write(
        tmp_path,
        "g.yaml",
        {"problem": "kdd", "k": 1, "coverage_radius": 10, "street_graph": {"file": "g.graphml"}},
    )
    code, _, err = _run(capsys, ["show", bad])
    _refused(code, err, bad, "duplicate node id 'a'")


# ------------------------------------------------------------------ 7. the time budget


@pytest.mark.unit
def test_time_budget_clamps_every_stage():
    from mobopt.core import limits
    from mobopt.solvers.highs import highs_options

    assert limits.remaining() is None and limits.budget_limit(7.0) == 7.0
    assert limits.process_age() >= 0
    with limits.time_budget(5.0):
        left = limits.remaining()
        assert 0 < left <= 5.0
        assert limits.budget_limit(100.0) <= 5.0
        assert limits.budget_limit(1.0) == 1.0  # a stage's own smaller limit stays
        assert limits.budget_limit(None, reserve=4.0) <= 1.0
        assert limits.budget_limit(None, reserve=10.0) == 1e-3  # never zero or negative
        assert highs_options(time_limit=100.0)["time_limit"] <= 5.0
        assert highs_options()["time_limit"] <= 5.0  # no limit of its own: the budget's
        with limits.time_budget(50.0):  # an inner budget never extends the outer one
            assert limits.remaining() <= 5.0
        with limits.time_budget(1.0):
            assert limits.remaining() <= 1.0
    assert limits.remaining() is None
    assert "time_limit" not in highs_options()
    with limits.time_budget(float("nan")), limits.time_budget(-1):  # refused elsewhere
        assert limits.remaining() is None
    with limits.time_budget(1e4, from_process_start=True):  # the process's age counts
        assert 0 < limits.remaining() <= 1e4 - limits.process_age() + 0.5


@pytest.mark.solver
def test_the_method_gets_what_is_left_of_the_budget():
    """Inside a budget, api.solve hands the method the remainder minus a reserve (visible in the
    time limit HiGHS was given, recorded in the result's options)."""
    from mobopt import api
    from mobopt.core.limits import time_budget

    inst = api.load("atsp-br17")
    seen = {}
    from mobopt.solvers import highs

    real = highs.apply_options

    def spy(h, options):
        if "time_limit" in options:
            seen.setdefault("limits", []).append(float(options["time_limit"]))
        return real(h, options)

    highs.apply_options = spy
    try:
        with time_budget(3.0):
            res = api.solve(inst, "exact", time_limit=1000.0)
    finally:
        highs.apply_options = real
    assert res.status.value == "optimal"
    assert seen.get("limits") and max(seen["limits"]) <= 3.0


# ------------------------------------------------------------------ 8. smaller ones


@pytest.mark.unit
def test_cluster_protocol_with_every_energy_zero_is_refused(tmp_path, capsys):
    doc = _bundled("cluster-protocol-small")
    doc["radio"] = {"e_elec": 0, "e_fs": 0, "e_mp": 0, "e_sens": 0, "e_aggr": 0, "d0": 80}
    bad = _write(tmp_path, "zero.yaml", doc)
    code, _, err = _run(capsys, ["solve", bad, "--method", "corrected"])
    _refused(code, err, bad, "field 'radio'", "unbounded")


@pytest.mark.unit
def test_scratch_folders_do_not_outlive_the_process(tmp_path):
    code = (
        "from mobopt.core.files import scratch_folder, keep_scratch\n"
        "import sys\n"
        "a = scratch_folder('mobopt-test-'); (a / 'f').write_text('x')\n"
        "print(a)\n"
        "if sys.argv[1] == 'keep': keep_scratch()\n"
    )
    for mode, kept in (("drop", False), ("keep", True)):
        out = subprocess.run(
            [sys.executable, "-c", code, mode], capture_output=True, text=True, check=True
        )
        folder = Path(out.stdout.strip())
        assert folder.exists() is kept, mode
        if kept:
            import shutil

            shutil.rmtree(folder)


@pytest.mark.unit
def test_benchmark_output_paths_are_checked_first(tmp_path, capsys):
    from benchmarks.tracking_speed import main as tracking_speed

    (tmp_path / "afile").write_text("")
    t0 = time.process_time()
    assert tracking_speed(["--md", str(tmp_path / "afile" / "x.md"), "--seeds", "1"]) == 2
    assert time.process_time() - t0 < 5  # refused before measuring anything
    assert "--md" in capsys.readouterr().err


@pytest.mark.unit
def test_a_method_whose_arithmetic_failed_is_an_error_not_invalid():
    from mobopt import api
    from mobopt.core.results import Result, Status, Stop

    inst = api.load("atsp-br17")
    nan = Result(
        "atsp",
        inst.name,
        "patching",
        Status.FEASIBLE,
        Stop.COMPLETED,
        float("nan"),
        None,
        {"tour": list(range(17))},
        0.0,
        sense="min",
    )
    out = api.verify(inst, nan)
    assert out.status == Status.ERROR and "NaN" in out.message
    wrong = nan.replace(objective=1.0, solution={"tour": [0, 0, 1]})  # the evaluator's verdict
    assert api.verify(inst, wrong).status == Status.INVALID
