"""The one-file HTML report of a results directory: self-contained, tables and figures inline."""

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from mobopt.benchmarks.html_report import markdown_to_html, render_html
from mobopt.cli import main

SUITES = Path(__file__).resolve().parents[1] / "docs" / "benchmarks" / "suites"
RUN_DIR = SUITES / "drones"


def _outside_refs(page: str) -> list[str]:
    return re.findall(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//[^"'\s>]*""", page, flags=re.I)


@pytest.mark.unit
def test_report_page_is_self_contained(tmp_path):
    if not (RUN_DIR / "summary.md").exists():
        pytest.skip("the bundled drones report is absent")
    out = tmp_path / "report.html"
    assert main(["report", str(RUN_DIR), "-o", str(out)]) == 0
    page = out.read_text()
    assert page.startswith("<!DOCTYPE html>") and "<style>" in page and "<script>" in page
    assert not _outside_refs(page), _outside_refs(page)[:3]
    assert "<link" not in page and "@import" not in page
    shown = set(re.findall(r"\]\(([^)\s]+\.png)\)", (RUN_DIR / "summary.md").read_text()))
    assert page.count('<img src="data:image/png;base64,') >= len(shown) > 0
    assert page.count('<table class="sortable">') >= 3 and "not found]" not in page


@pytest.mark.solver  # rebuilds the plots: seconds, not a unit test
def test_report_rebuilds_summary_and_refuses_a_non_results_folder(tmp_path, capsys):
    if not (RUN_DIR / "results.csv").exists():
        pytest.skip("the bundled drones results are absent")
    run = tmp_path / "run"
    run.mkdir()
    for name in ("results.csv", "suite.yaml", "plan.txt"):
        if (RUN_DIR / name).exists():
            shutil.copy(RUN_DIR / name, run / name)
    page = render_html(run)
    assert (run / "summary.md").exists() and "<table" in page
    assert main(["report", str(tmp_path / "nothing"), "-o", str(tmp_path / "r.html")]) == 2
    assert "RUN_DIR" in capsys.readouterr().err and not (tmp_path / "r.html").exists()
    (tmp_path / "empty").mkdir()
    assert main(["report", str(tmp_path / "empty"), "-o", str(tmp_path / "r.html")]) == 2


@pytest.mark.unit
def test_markdown_subset(tmp_path):
    md = (
        "# Title `x`\n\ntext with **bold** and *em* and [file](results.csv) and [web](https://example.org)\n\n"
        "- one\n  continued\n- two\n\n| a | b |\n| --- | ---: |\n| `m` | 1.5 % |\n\n![cap](missing.png)\n"
    )
    out = markdown_to_html(md, tmp_path)
    assert (
        "<h1>Title <code>x</code></h1>" in out
        and "<strong>bold</strong>" in out
        and "<em>em</em>" in out
    )
    assert "<li>one continued</li>" in out and '<td class="num">1.5 %</td>' in out
    assert (
        "href" not in out
        and "https://example.org" in out
        and "[figure missing.png not found]" in out
    )


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.solver
@pytest.mark.skipif(
    CHROMIUM is None, reason="no headless Chromium installed (Debian package chromium)"
)
def test_report_renders_in_headless_chromium(tmp_path):
    if not (RUN_DIR / "summary.md").exists():
        pytest.skip("the bundled drones report is absent")
    page = tmp_path / "report.html"
    assert main(["report", str(RUN_DIR), "-o", str(page)]) == 0
    flags = [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--enable-logging=stderr",
        "--v=0",
    ]
    dom = subprocess.run(
        [*flags, "--dump-dom", page.as_uri()], capture_output=True, text=True, timeout=120
    )
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert "<table" in dom.stdout and "data:image/png;base64," in dom.stdout
    console = [
        ln
        for ln in dom.stderr.splitlines()
        if "CONSOLE" in ln and ("Uncaught" in ln or "Error" in ln)
    ]
    assert not console, console
    shot = tmp_path / "report.png"
    run = subprocess.run(
        [
            *flags,
            "--hide-scrollbars",
            "--window-size=1280,2400",
            f"--screenshot={shot}",
            page.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0 and shot.exists() and shot.stat().st_size > 10_000, run.stderr[
        -2000:
    ]


@pytest.mark.solver
def test_bench_html_writes_the_page(tmp_path, capsys, toy_problem_module):
    from test_bench import _suite

    path = _suite(tmp_path, ["exact", "first"], seeds=(1,), n=(5,))
    page = tmp_path / "bench.html"
    assert main(["bench", str(path), "-o", str(tmp_path / "out"), "--html", str(page)]) == 0
    text = page.read_text()
    assert (
        "<table" in text
        and not _outside_refs(text)
        and "one-page report" in capsys.readouterr().out
    )
    assert main(["bench", "--all", "--html", str(tmp_path / "x.html")]) == 2


# ---------------------------------------------------------------------------------------------
# mobopt compare --html: one instance on one page


def _png_uris(page: str) -> list[bytes]:
    import base64

    return [
        base64.b64decode(m)
        for m in re.findall(r'<img src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)
    ]


def _table_rows(page: str, first_header: str = "method") -> list[list[str]]:
    """The body rows of the sortable table whose first header is ``first_header``, cells as text."""
    for table in re.findall(r'<table class="sortable">(.*?)</table>', page, flags=re.S):
        head = re.findall(r"<th(?:\s[^>]*)?>(.*?)</th>", table)
        if head and head[0] == first_header:
            body = re.search(r"<tbody>(.*)</tbody>", table, flags=re.S).group(1)
            return [
                [re.sub(r"<[^>]+>", "", c) for c in re.findall(r"<td[^>]*>(.*?)</td>", tr)]
                for tr in re.findall(r"<tr>(.*?)</tr>", body)
            ]
    return []


def _compare_page(tmp_path, instance="svpp-tiny6", methods="thesis,held-karp"):
    page, js = tmp_path / "compare.html", tmp_path / "compare.json"
    assert (
        main(["compare", instance, "--methods", methods, "--json", str(js), "--html", str(page)])
        == 0
    )
    import json

    return page, json.loads(js.read_text())


@pytest.mark.slow  # imports Pyomo for the formulation and draws the picture: about 6 s
def test_compare_page_holds_table_instance_model_and_picture(tmp_path, capsys):
    import html as html_lib

    pytest.importorskip("matplotlib")
    from mobopt import api
    from mobopt.problems import get_problem

    page, results = _compare_page(tmp_path)
    assert f"page written to {page}" in capsys.readouterr().out
    text = page.read_text()
    assert text.startswith("<!DOCTYPE html>") and "<style>" in text and "<script>" in text
    assert not _outside_refs(text) and "<link" not in text and "@import" not in text
    rows = _table_rows(text)
    assert [r[0] for r in rows] == [r["method"] for r in results]
    for row, res in zip(rows, results):  # objective, bound and status as the result JSON has them
        assert row[2] == res["status"] and row[3] == res["stop"]
        assert float(row[4]) == pytest.approx(res["objective"], rel=1e-5)
        assert float(row[5]) == pytest.approx(res["bound"], rel=1e-5)
        assert row[8] == ("yes" if res["verified"] else "NO")
    inst = api.load("svpp-tiny6")
    assert html_lib.escape(get_problem("svpp").summary(inst)) in text
    for name, _ in api.formulation_display(inst).parts:  # every builder of the model, with its math
        assert f"<code>{name}</code>" in text
    assert '<pre class="math">' in text and ":math:" not in text
    pngs = _png_uris(text)
    assert len(pngs) == 1 and pngs[0].startswith(b"\x89PNG\r\n\x1a\n") and len(pngs[0]) > 5_000


@pytest.mark.unit
def test_compare_html_refuses_a_bad_path_before_any_work(tmp_path, capsys):
    good = tmp_path / "r.json"
    (tmp_path / "file").write_text("x")
    for bad in (tmp_path, f"{tmp_path}/new/", tmp_path / "file" / "page.html"):
        assert main(["compare", "svpp-tiny6", "--json", str(good), "--html", str(bad)]) == 2
        err = capsys.readouterr().err
        assert "--html" in err and "[1/" not in err  # named, and no method started
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


@pytest.mark.solver
def test_compare_page_says_why_there_is_no_picture(tmp_path, monkeypatch, toy_problem_module):
    import html as html_lib

    from mobopt import api
    from mobopt.compare_page import render_compare_html

    toy = api.load(str(_toy_instance(tmp_path)))
    res = api.compare(toy, ["exact", "first"])
    text = html_lib.unescape(
        render_compare_html(toy, res)
    )  # a problem without a plot, and without a model
    assert "no picture: problem 'bench-toy' has no plot" in text and "<img" not in text
    assert "no formulation" in text and [r[0] for r in _table_rows(text)] == ["exact", "first"]
    inst = api.load("svpp-tiny6")
    one = [api.solve(inst, "thesis")]
    drawn = b"\x89PNG\r\n\x1a\n" + bytes(
        range(256)
    )  # a picture handed over (compare --plot's file)
    assert _png_uris(render_compare_html(inst, one, picture=drawn)) == [drawn]
    monkeypatch.setitem(
        __import__("sys").modules, "matplotlib", None
    )  # as if it were not installed
    text = render_compare_html(inst, one)
    assert "matplotlib is not installed" in text and "<img" not in text
    assert _table_rows(text)[0][4] == f"{one[0].objective:.6g}"


def _toy_instance(tmp_path):
    import yaml

    path = tmp_path / "toy.yaml"
    path.write_text(
        yaml.safe_dump({"problem": "bench-toy", "name": "toy", "values": [5, 3, 9, 1], "k": 2})
    )
    return path


def _chromium(tmp_path, page, name):
    """Load ``page`` in headless Chromium: its DOM, console errors, and a screenshot in tmp_path."""
    flags = [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path / ('profile-' + name)}",
        "--enable-logging=stderr",
        "--v=0",
    ]
    dom = subprocess.run(
        [*flags, "--dump-dom", page.as_uri()], capture_output=True, text=True, timeout=120
    )
    assert dom.returncode == 0, dom.stderr[-2000:]
    console = [
        ln
        for ln in dom.stderr.splitlines()
        if "CONSOLE" in ln and ("Uncaught" in ln or "Error" in ln)
    ]
    assert not console, console
    shot = tmp_path / f"{name}.png"
    run = subprocess.run(
        [
            *flags,
            "--hide-scrollbars",
            "--window-size=1280,2400",
            f"--screenshot={shot}",
            page.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0 and shot.exists() and shot.stat().st_size > 10_000, run.stderr[
        -2000:
    ]
    return dom.stdout


@pytest.mark.slow
@pytest.mark.skipif(
    CHROMIUM is None, reason="no headless Chromium installed (Debian package chromium)"
)
def test_compare_page_renders_in_headless_chromium(tmp_path):
    pytest.importorskip("matplotlib")
    page, results = _compare_page(tmp_path)
    dom = _chromium(tmp_path, page, "compare")
    assert [r[0] for r in _table_rows(dom)] == [r["method"] for r in results]
    assert len(_png_uris(dom)) == 1 and 'id="formulation"' in dom and 'id="instance"' in dom


# ---------------------------------------------------------------------------------------------
# pictures of the solutions a bench run saved


def _picture_suite(tmp_path, runs) -> Path:
    import yaml

    path = tmp_path / "pictures.yaml"
    path.write_text(yaml.safe_dump({"suite": "pictures", "runs": runs}, sort_keys=False))
    return path


_SVPP_RUN = {
    "problem": "svpp",
    "name": "paths",
    "instances": ["bundled:svpp-tiny6", "bundled:svpp-fixed7", "bundled:svpp-obstacles8"],
    "methods": ["held-karp", "thesis"],
    "time_limit": 10.0,
}


@pytest.mark.unit
def test_solutions_are_saved_for_the_first_instances_of_each_run(tmp_path, toy_problem_module):
    from mobopt.benchmarks.runner import load_suite, plan_tasks
    from mobopt.benchmarks.solution_pictures import DEFAULT_INSTANCES, PICTURED, mark_tasks
    from test_bench import _suite

    toy = {
        "problem": "bench-toy",
        "name": "toy",
        "generate": {"n": [4, 5, 6], "k": 2},
        "methods": ["exact"],
    }
    suite = load_suite(_picture_suite(tmp_path, [_SVPP_RUN, toy]))

    def marked(n):
        tasks = plan_tasks(suite)
        mark_tasks(tasks, tmp_path / "out", n)
        return tasks, {(t["run"], t["instance_id"]) for t in tasks if t.get("save_result")}

    tasks, chosen = marked(None)  # default: the pictured problems only
    svpp_ids = list(dict.fromkeys(t["instance_id"] for t in tasks if t["run"] == "paths"))
    assert "svpp" in PICTURED and "bench-toy" not in PICTURED
    assert chosen == {("paths", i) for i in svpp_ids[:DEFAULT_INSTANCES]}
    saved = [t for t in tasks if t.get("save_result")]
    assert len(saved) == DEFAULT_INSTANCES * len(_SVPP_RUN["methods"])
    assert len({t["save_result"] for t in saved}) == len(saved)
    assert all(
        Path(t["save_result"]).parent == (tmp_path / "out" / "solutions").resolve() for t in saved
    )
    assert marked(0)[1] == set()
    assert marked(1)[1] == {("paths", svpp_ids[0])}  # bench-toy has no plot: never saved
    path = _suite(tmp_path, ["exact"], seeds=(1,), n=(5,))
    for bad in ("-1", "two"):
        assert main(["bench", str(path), "-o", str(tmp_path / "o"), "--solutions", bad]) == 2


@pytest.mark.solver
def test_report_draws_the_saved_solutions(tmp_path):
    pytest.importorskip("matplotlib")
    import json

    from mobopt.benchmarks.runner import run_suite

    run = dict(_SVPP_RUN, instances=["bundled:svpp-tiny6"])
    out = tmp_path / "out"
    res = run_suite(
        _picture_suite(tmp_path, [run]), out, isolation="inline", progress=False, solutions=1
    )
    saved = [json.loads(p.read_text()) for p in sorted((out / "solutions").glob("*.json"))]
    by_label = {d["task"]["method"]: d["result"] for d in saved}
    rows = {r["method"]: r for r in res["rows"]}
    assert set(by_label) == set(rows) == set(run["methods"])
    for label, result in by_label.items():  # the saved result is the row's, with its solution
        assert result["objective"] == pytest.approx(rows[label]["objective"]) and result["solution"]
    pictures = sorted(out.glob("solution-*.png"))
    assert len(pictures) == 1
    summary = (out / "summary.md").read_text()
    assert "## Solutions" in summary and f"]({pictures[0].name})" in summary
    page = render_html(out)
    assert "<h2>Solutions</h2>" in page and pictures[0].read_bytes() in _png_uris(page)
    assert "More pictures" not in page and not _outside_refs(page)


@pytest.mark.slow
@pytest.mark.skipif(
    CHROMIUM is None, reason="no headless Chromium installed (Debian package chromium)"
)
def test_report_with_pictures_of_drones_atsp_and_paths_renders_in_chromium(tmp_path):
    pytest.importorskip("matplotlib")
    runs = [
        {
            "problem": "kdd",
            "name": "grid",
            "generate": {
                "family": "grid",
                "rows": [6, 7],
                "cols": 6,
                "k": 2,
                "beta": 0.0,
                "seeds": [1],
            },
            "methods": ["exact", "greedy"],
            "time_limit": 10.0,
        },
        {
            "problem": "atsp",
            "name": "random",
            "generate": {"n": [10], "family": "wind", "seeds": [1]},
            "methods": ["exact", "fgm"],
            "time_limit": 10.0,
        },
        dict(_SVPP_RUN, instances=["bundled:svpp-tiny6"]),
    ]
    out, page = tmp_path / "out", tmp_path / "report.html"
    assert (
        main(
            [
                "bench",
                str(_picture_suite(tmp_path, runs)),
                "-o",
                str(out),
                "--html",
                str(page),
                "--quiet",
            ]
        )
        == 0
    )
    pictures = sorted(out.glob("solution-*.png"))
    assert {p.name.split("-")[2] for p in pictures} == {"grid", "random", "paths"}
    assert len(pictures) == 2 + 1 + 1  # the default: two instances per run at most
    dom = _chromium(tmp_path, page, "report")
    embedded = _png_uris(dom)
    assert all(p.read_bytes() in embedded for p in pictures) and "<table" in dom
