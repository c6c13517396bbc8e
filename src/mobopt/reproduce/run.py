"""Running the atlas: each chapter's runs as a ``mobopt bench`` suite, then its table of verdicts.

A chapter's suite is written to ``DIR/<chapter>/suite.yaml`` and run into that folder with the
ordinary runner, so an interrupted chapter resumes where it stopped (a rerun does only the missing
tasks) and ``--scheduler`` spreads the tasks over a Dask cluster. The table is then computed from
the folder's ``results.csv`` and written as ``atlas.md`` and ``atlas.json`` beside it; ``DIR``
gets an ``index.md`` over the chapters, and ``--html`` one page with every table and figure.
``--quick`` runs into ``DIR/quick/`` so that its few seeds never mix with a full run's.
"""

from __future__ import annotations

import csv
import json
import os
import sys
import time
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from mobopt.benchmarks.runner import load_suite, plan_tasks, run_suite
from mobopt.core.errors import InstanceError
from mobopt.core.files import check_output_dir
from mobopt.instances.schema import write_text_atomic
from mobopt.problems import REGISTRY
from mobopt.reproduce.atlas import Chapter, ResultTable, RowResult, Verdict, judge
from mobopt.reproduce.chapters import CHAPTERS, chapter

__all__ = ["reproduce", "chapter_suite", "chapter_table", "DEFAULT_OUTPUT"]

DEFAULT_OUTPUT = Path("reproduction")


def _registered(problem: str) -> set[str]:
    try:
        return {m.name for m in REGISTRY.get(problem).methods}
    except Exception:  # an unknown problem: the suite check names it
        return set()


def chapter_suite(ch: Chapter, quick: bool = False) -> tuple[dict[str, Any], set[str]]:
    """The suite document of a chapter, and every method available to its rows.

    Methods a run names but the registry lacks (another module's baselines) are left out of the
    suite; the rows that need them come out ``not-run``.
    """
    runs, available = [], set()
    for run in ch.runs(quick):
        known = _registered(run["problem"])
        available |= known
        methods = [m for m in run["methods"] if (m if isinstance(m, str) else m["name"]) in known]
        if methods:
            runs.append({**run, "methods": methods})
    doc = {
        "suite": f"atlas-{ch.key}" + ("-quick" if quick else ""),
        "title": ch.title + (" (quick)" if quick else ""),
        "description": "Reproduction atlas: " + ch.setting,
        "runs": runs,
    }
    return doc, available


def _read_results(folder: Path) -> list[dict[str, str]]:
    path = folder / "results.csv"
    if not path.is_file():
        return []
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def chapter_table(
    ch: Chapter, folder: Path, available: set[str], planned: set[str] | None = None
) -> list[RowResult]:
    """The rows of ``ch`` judged on the results in ``folder`` (only the ``planned`` tasks' rows,
    when given: results of an earlier, larger plan in the same folder are left out)."""
    rows = _read_results(folder)
    if planned is not None:
        rows = [r for r in rows if r.get("task_id") in planned]
    table = ResultTable(rows, methods=available)
    return [judge(r, table) for r in ch.rows]


# ---------------------------------------------------------------------------------------------
# writing


def _fmt(v: Any) -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        if v == 0:
            return "0"
        a = abs(v)
        return f"{v:.4g}" if a < 1e4 else f"{v:,.0f}"
    return str(v)


def _mobopt_text(r: RowResult) -> str:
    if r.series:
        return " / ".join(f"{_fmt(y)}" for _, y in r.series) + (
            f" ({r.row.measure.x if hasattr(r.row.measure, 'x') else 'x'} = "
            + " / ".join(f"{x:g}" for x, _ in r.series)
            + ")"
        )
    return _fmt(r.value)


def _md_cell(s: str) -> str:
    return str(s).replace("|", "\\|").replace("\n", " ")


def chapter_markdown(ch: Chapter, results: Sequence[RowResult], info: dict[str, Any]) -> str:
    counts = Counter(r.verdict.value for r in results)
    lines = [
        f"# {ch.title}",
        "",
        f"Thesis setting: {ch.setting}",
        "",
        f"Run: {info.get('done', 0)} of {info.get('tasks', 0)} tasks done "
        f"({info.get('ran', 0)} run now), "
        f"{'quick (fewer seeds; verdicts indicative only)' if info.get('quick') else 'full'}; "
        f"results in `results.csv`, suite in `suite.yaml`.",
        "",
        "Verdicts: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())),
        "",
        "| row | claim | where | thesis | mobopt | runs | tolerance | ratio | verdict | note |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        d = r.as_dict()
        verdict = d["verdict"] + (f" ([page]({d['link']}))" if d["link"] else "")
        lines.append(
            "| "
            + " | ".join(
                _md_cell(x)
                for x in (
                    d["id"],
                    d["claim"],
                    d["where"],
                    d["thesis"],
                    _mobopt_text(r),
                    r.n or "–",
                    d["tolerance"] or "–",
                    _fmt(r.ratio),
                    verdict,
                    d["note"],
                )
            )
            + " |"
        )
    lines += ["", "Settings and measures:", ""]
    for r in results:
        d = r.as_dict()
        lines.append(f"- `{d['id']}`: {d['setting']}. Measure: {d['measure'] or 'none'}.")
    return "\n".join(lines) + "\n"


def _index_markdown(done: list[tuple[Chapter, list[RowResult], dict]], quick: bool) -> str:
    lines = [
        "# Reproduction atlas",
        "",
        "Every number the thesis prints, beside mobopt's value computed by `mobopt reproduce`"
        + (" --quick (fewer seeds: a check of the machinery, not a reproduction)" if quick else "")
        + ". Verdicts: reproduced (within the row's tolerance), shape (the stated trend or "
        "ordering holds; values differ or none is printed), erratum (the thesis is wrong; linked), "
        "unstated (depends on a parameter the thesis does not give), differs (unexplained), "
        "not-run (reason given).",
        "",
        "| chapter | rows | " + " | ".join(v.value for v in Verdict) + " |",
        "|---|---|" + "---|" * len(Verdict),
    ]
    for ch, results, _ in done:
        c = Counter(r.verdict for r in results)
        lines.append(
            f"| [{ch.title}]({ch.key}/atlas.md) | {len(results)} | "
            + " | ".join(str(c.get(v, 0)) for v in Verdict)
            + " |"
        )
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------------
# the command


def reproduce(
    chapters: Sequence[str] | None = None,
    output: str | os.PathLike | None = None,
    *,
    quick: bool = False,
    html: str | os.PathLike | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    isolation: str = "auto",
    fresh: bool = False,
    report_only: bool = False,
    progress: bool = True,
    stream=None,
) -> dict[str, Any]:
    """Run the atlas's chapters (all by default) and write their tables.

    Returns ``{"output": Path, "chapters": {key: [row dicts]}}``. ``--quick`` runs one or two seeds
    per point into ``output/quick``. ``report_only`` runs nothing: the tables are computed from
    the results already in the folders (a chapter stopped part-way says how many tasks it has).
    """
    stream = stream if stream is not None else sys.stderr
    chs = [chapter(c) for c in chapters] if chapters else list(CHAPTERS.values())
    root = Path(output) if output else DEFAULT_OUTPUT
    check_output_dir(root, "-o")
    if html is not None:
        from mobopt.core.files import check_output

        check_output(html, "--html")
    base = root / "quick" if quick else root
    done = []
    for ch in chs:
        folder = base / ch.key
        doc, available = chapter_suite(ch, quick)
        if progress:
            print(f"{ch.key}: {ch.title}", file=stream, flush=True)
        info: dict[str, Any] = {"quick": quick, "tasks": 0, "ran": 0}
        planned: set[str] | None = None
        t0 = time.perf_counter()
        if doc["runs"] and report_only:
            folder.mkdir(parents=True, exist_ok=True)
            write_text_atomic(folder / "suite.yaml", yaml.safe_dump(doc, sort_keys=False))
            planned = {t["task_id"] for t in plan_tasks(load_suite(folder / "suite.yaml"))}
            have = {r.get("task_id") for r in _read_results(folder)}
            info.update(tasks=len(planned), ran=0, done=len(planned & have))
        elif doc["runs"]:
            folder.mkdir(parents=True, exist_ok=True)
            write_text_atomic(folder / "suite.yaml", yaml.safe_dump(doc, sort_keys=False))
            suite = load_suite(folder / "suite.yaml")
            planned = {t["task_id"] for t in plan_tasks(suite)}
            res = run_suite(
                suite,
                folder,
                workers=workers,
                scheduler=scheduler,
                isolation=isolation,
                fresh=fresh,
                plots=False,
                progress=progress,
                solutions=0,
            )
            info.update(tasks=res["tasks"], ran=res["ran"], done=res["tasks"])
        results = chapter_table(ch, folder, available, planned)
        info["seconds"] = round(time.perf_counter() - t0, 1)
        folder.mkdir(parents=True, exist_ok=True)
        write_text_atomic(folder / "atlas.md", chapter_markdown(ch, results, info))
        write_text_atomic(
            folder / "atlas.json",
            json.dumps(
                {
                    "chapter": ch.key,
                    "title": ch.title,
                    "run": info,
                    "rows": [r.as_dict() for r in results],
                },
                indent=1,
                default=str,
            ),
        )
        done.append((ch, results, info))
        if progress:
            c = Counter(r.verdict.value for r in results)
            print(
                f"{ch.key}: {len(results)} rows ("
                + ", ".join(f"{k} {v}" for k, v in sorted(c.items()))
                + f") -> {folder / 'atlas.md'}",
                file=stream,
                flush=True,
            )
    if not chapters or len(chs) == len(CHAPTERS):
        write_text_atomic(base / "index.md", _index_markdown(done, quick))
    if html is not None:
        from mobopt.reproduce.html import write_atlas_html

        write_atlas_html(done, html, quick=quick, base=base)
    return {
        "output": base,
        "chapters": {ch.key: [r.as_dict() for r in results] for ch, results, _ in done},
    }


def main(args) -> int:
    """``mobopt reproduce`` with the CLI's parsed arguments."""
    if getattr(args, "workers", 1) < 1:
        raise InstanceError(f"--workers must be >= 1, got {args.workers}", "--workers")
    if getattr(args, "scheduler", None):
        from mobopt.benchmarks.runner import _check_scheduler

        _check_scheduler(str(args.scheduler))
    out = reproduce(
        args.chapters or None,
        args.output,
        quick=args.quick,
        html=args.html,
        workers=args.workers,
        scheduler=args.scheduler,
        fresh=args.fresh,
        report_only=args.report_only,
        progress=not args.quiet,
    )
    print(f"atlas: {out['output']}")
    return 0
