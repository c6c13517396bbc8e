"""Pictures of the solutions a benchmark run saved, for its report.

While a suite runs, the task processes of the first few instances of every run write their result
JSON (solution included) to ``solutions/`` in the results folder (:func:`mark_tasks` chooses them,
:func:`save_result` writes them). :func:`draw_solution_pictures` then draws, for each such instance,
the problem's ``plot`` of the instance with those solutions (one panel per method label, the
first seed of each), as ``solution-<i>-<run>-<instance>.png``; ``summary.md`` shows them under
"Solutions" and ``mobopt report`` embeds them in its page. Nothing is solved again: the instance
is read again from its file, or regenerated from its seeded generator (from the run's instance
cache while the run is on).

By default results are saved for the first :data:`DEFAULT_INSTANCES` instances of every run whose
problem is in :data:`PICTURED` (the drone problems, ATSP and the viable paths);
``mobopt bench ... --solutions N`` saves the first N instances of every run of a problem that has a
plot, and ``--solutions 0`` none.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "PICTURED",
    "DEFAULT_INSTANCES",
    "MAX_PICTURES",
    "MAX_PANELS",
    "SOLUTIONS_DIR",
    "mark_tasks",
    "save_result",
    "draw_solution_pictures",
    "picture_prefix",
]

#: Problems whose runs save solutions by default: their plot draws the solutions on the instance.
PICTURED = ("kdd", "ekdd", "mindd", "atsp", "svpp", "k-svpp")
#: Instances per run whose results are saved when ``--solutions`` is not given.
DEFAULT_INSTANCES = 2
#: Pictures in one report at most (the first instances in plan order), to keep the page small.
MAX_PICTURES = 8
#: Results (method labels) drawn in one picture at most.
MAX_PANELS = 4
SOLUTIONS_DIR = "solutions"
picture_prefix = "solution-"

_TASK_KEYS = (
    "task_id",
    "run",
    "problem",
    "instance_id",
    "instance_name",
    "source",
    "base_dir",
    "method",
    "method_name",
    "seed",
    "plugins",
)


def _file_name(task_id: str) -> str:
    return hashlib.sha1(task_id.encode("utf-8")).hexdigest()[:20] + ".json"


def mark_tasks(tasks: Sequence[dict[str, Any]], out: Path, instances: int | None = None) -> int:
    """Set ``save_result`` (the JSON file to write) on the tasks of the first ``instances``
    instances of every run (``None``: :data:`DEFAULT_INSTANCES` for the problems in
    :data:`PICTURED`, none for the others). Returns how many tasks were marked."""
    from mobopt.problems import get_problem

    chosen: dict[str, list[str]] = {}
    marked = 0
    folder = (Path(out) / SOLUTIONS_DIR).resolve()
    for t in tasks:
        problem = t["problem"]
        if instances is None:
            n = DEFAULT_INSTANCES if problem in PICTURED else 0
        else:
            n = instances if get_problem(problem).plot is not None else 0
        ids = chosen.setdefault(t["run"], [])
        if t["instance_id"] not in ids:
            if len(ids) >= n:
                continue
            ids.append(t["instance_id"])
        t["save_result"] = str(folder / _file_name(t["task_id"]))
        marked += 1
    return marked


def save_result(task: Mapping[str, Any], result) -> None:
    """Write the result of a marked task (atomically; a failure costs the picture, never the row)."""
    from mobopt.core.results import json_safe

    path = task.get("save_result")
    if not path:
        return
    data = result.to_json()
    data["metrics"] = {
        k: v
        for k, v in (data.get("metrics") or {}).items()
        if v is None or isinstance(v, (bool, int, float, str))
    }
    doc = {"task": json_safe({k: task.get(k) for k in _TASK_KEYS}), "result": data}
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "w", encoding="utf-8") as fh:
            json.dump(doc, fh, separators=(",", ":"))
        os.replace(tmp, path)
    except (OSError, TypeError, ValueError):
        pass


def _slug(text: str, limit: int = 40) -> str:
    keep = "".join(c if c.isalnum() else "-" for c in str(text).lower())
    while "--" in keep:
        keep = keep.replace("--", "-")
    return keep.strip("-")[:limit].strip("-") or "x"


def _saved(out: Path) -> dict[str, dict[str, Any]]:
    docs = {}
    folder = out / SOLUTIONS_DIR
    if not folder.is_dir():
        return docs
    for f in sorted(folder.glob("*.json")):
        try:
            doc = json.loads(f.read_text(encoding="utf-8"))
            docs[str(doc["task"]["task_id"])] = doc
        except (OSError, ValueError, KeyError, TypeError):
            continue
    return docs


def draw_solution_pictures(
    out: str | os.PathLike, rows: Sequence[Mapping[str, Any]], *, limit: int = MAX_PICTURES
) -> list[tuple[str, str]]:
    """Draw the saved solutions of ``rows`` (in their order) into ``out``; returns ``(file name,
    caption)`` pairs. Pictures of an earlier report are removed first."""
    from mobopt.benchmarks.tasks import build_instance, import_plugins
    from mobopt.core.results import Result
    from mobopt.problems import get_problem, plot

    out = Path(out)
    for old in out.glob(f"{picture_prefix}*.png"):
        old.unlink(missing_ok=True)
    saved = _saved(out)
    if not saved:
        return []
    groups: OrderedDict[tuple[str, str], list[dict]] = OrderedDict()
    for r in rows:
        doc = saved.get(str(r.get("task_id")))
        if doc is not None:
            groups.setdefault((str(r.get("run")), str(r.get("instance_id"))), []).append(doc)
    made: list[tuple[str, str]] = []
    cache_dir = str((out / ".instances").resolve())
    for (run, _), docs in groups.items():
        if len(made) >= limit:
            break
        task = dict(docs[0]["task"], cache_dir=cache_dir)
        try:
            if get_problem(task["problem"]).plot is None:
                continue
        except Exception:  # a plugin problem not declared in this process
            try:
                import_plugins(task.get("plugins") or ())
            except Exception:
                continue
        results, labels = [], []
        for doc in docs:
            label = str(doc["task"].get("method"))
            if label in labels or len(results) >= MAX_PANELS:
                continue
            try:
                res = Result.from_json(doc["result"])
            except Exception:
                continue
            if res.solution is None:
                continue
            labels.append(label)
            results.append(res.replace(method=label) if label != res.method else res)
        if not results:
            continue
        name = task.get("instance_name") or task.get("instance_id")
        fname = (
            f"{picture_prefix}{len(made) + 1}-{_slug(run)}-{_slug(results[0].instance or name)}.png"
        )
        try:
            inst, _ = build_instance(task)
            plot(inst, results, str(out / fname))
        except Exception as exc:  # a picture must never cost the tables
            print(
                f"mobopt bench: picture {fname} failed: {exc.__class__.__name__}: {exc}",
                file=sys.stderr,
            )
            (out / fname).unlink(missing_ok=True)
            continue
        caption = (
            f"{task['problem']} / {results[0].instance or name} (run {run}): "
            f"the solutions of {', '.join(labels)}"
        )
        made.append(
            (fname, caption.replace("[", "(").replace("]", ")"))
        )  # the caption goes into ![..](..)
    return made
