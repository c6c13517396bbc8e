r"""Benchmark tables: the results file, gaps to the best known solution and bound, summaries, plots.

The results file (``results.csv``) has one row per (instance, method, seed): the scalar fields of
the result JSON, the seed, the task's peak memory, and the gap columns computed across the rows of
the same instance (:func:`annotate_gaps`):

``best_known``
    The best objective known for the instance: the best *verified* objective of any row on it
    (any method, any run of the suite) or a published value (``best_known.objective`` of the
    instance file, e.g. a TSPLIB optimum), whichever is better. ``best_known_source`` says which.
``best_bound``
    The tightest proven bound: the bounds of rows whose solution was not refuted by the evaluator,
    the objective of verified ``optimal`` rows, and a published ``best_known.bound``.
``gap_to_best``
    :math:`\max(z^\star - z, 0)/|z^\star|` (maximisation) or :math:`\max(z - z^\star, 0)/|z^\star|`
    (minimisation) for a row with verified objective :math:`z` against ``best_known``
    :math:`z^\star`; empty without a verified objective.
``gap_to_bound``
    The same shortfall against ``best_bound`` :math:`u`. Since the optimum lies between
    :math:`z^\star` and :math:`u`, the true relative gap (to the optimum) lies between
    ``gap_to_best`` and ``gap_to_bound``: the latter is a proven upper bound on it.
``certified``
    True when ``best_known`` is proven optimal (it meets ``best_bound`` within the tolerance), so
    ``gap_to_best`` *is* the gap to the optimum; False when the reference is only the best found.

Run ``python -m mobopt.benchmarks.report DIR`` to rebuild the report of a results directory;
``mobopt bench --all`` reruns every bundled suite.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import platform
import statistics
import sys
from collections import OrderedDict, defaultdict
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "COLUMNS",
    "read_results",
    "write_results",
    "append_row",
    "annotate_gaps",
    "shortfall",
    "summarize",
    "summary_markdown",
    "write_report",
    "study_table",
    "value_of",
    "main",
]

GAP_TOL = 1e-6

_JSON = "json"
#: The columns of results.csv, in order, with their types.
COLUMNS: tuple[tuple[str, Any], ...] = (
    ("task_id", str),
    ("suite", str),
    ("run", str),
    ("problem", str),
    ("instance", str),
    ("instance_id", str),
    ("instance_seed", int),
    ("size", float),
    ("method", str),
    ("kind", str),
    ("seed", int),
    ("time_limit", float),
    ("status", str),
    ("stop", str),
    ("objective", float),
    ("bound", float),
    ("gap", float),
    ("verified", bool),
    ("runtime_s", float),
    ("task_time_s", float),
    ("peak_memory_mb", float),
    ("memory_base_mb", float),
    ("solver", str),
    ("solver_version", str),
    ("sense", str),
    ("published_objective", float),
    ("published_bound", float),
    ("published_source", str),
    ("best_known", float),
    ("best_known_source", str),
    ("best_bound", float),
    ("gap_to_best", float),
    ("gap_to_bound", float),
    ("certified", bool),
    ("instance_params", _JSON),
    ("params", _JSON),
    ("metrics", _JSON),
    ("solution", _JSON),
    ("message", str),
)
FIELDS = tuple(name for name, _ in COLUMNS)
_TYPES = dict(COLUMNS)
GAP_FIELDS = (
    "best_known",
    "best_known_source",
    "best_bound",
    "gap_to_best",
    "gap_to_bound",
    "certified",
)


# ---------------------------------------------------------------------------------------------
# the results file


def _encode(value: Any, typ: Any) -> str:
    if value is None:
        return ""
    if typ is bool:
        return "true" if value else "false"
    if typ is float:
        try:
            f = float(value)
        except (TypeError, ValueError):
            return ""
        return repr(f) if math.isfinite(f) else ""
    if typ is int:
        return str(int(value))
    if typ is _JSON:
        if isinstance(value, str):
            return value
        return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)
    return str(value)


def _decode(text: str, typ: Any) -> Any:
    if text == "":
        return "{}" if typ is _JSON else None
    if typ is bool:
        return text.strip().lower() in ("true", "1", "yes")
    if typ is float:
        try:
            return float(text)
        except ValueError:
            return None
    if typ is int:
        try:
            return int(float(text))
        except ValueError:
            return None
    return text


def _line(row: Mapping[str, Any]) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([_encode(row.get(n), t) for n, t in COLUMNS])
    return buf.getvalue()


def _header() -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(FIELDS)
    return buf.getvalue()


def normalise(row: Mapping[str, Any]) -> dict[str, Any]:
    """A row as it reads back from the file (types of :data:`COLUMNS`, unknown keys dropped)."""
    return {n: _decode(_encode(row.get(n), t), t) for n, t in COLUMNS}


def read_results(path: str | os.PathLike) -> tuple[list[dict[str, Any]], bool]:
    """Read a results file; returns ``(rows, clean)``.

    A last line cut short (a run killed while writing it) and rows with the wrong number of
    fields are dropped, and ``clean`` is False, so the caller can rewrite the file.
    """
    path = Path(path)
    if not path.exists():
        return [], True
    text = path.read_text(encoding="utf-8")
    if not text:
        return [], True
    clean = True
    if not text.endswith("\n"):
        cut = text.rfind("\n")
        text = text[: cut + 1] if cut >= 0 else ""
        clean = False
    reader = csv.reader(io.StringIO(text))
    try:
        header = next(reader)
    except StopIteration:
        return [], False
    except csv.Error:
        return [], False
    if header != list(FIELDS):
        clean = False
    rows = []
    try:
        for rec in reader:
            if len(rec) != len(header):
                clean = False
                continue
            raw = dict(zip(header, rec))
            rows.append({n: _decode(raw.get(n, ""), t) for n, t in COLUMNS})
    except csv.Error:
        clean = False
    return rows, clean


def write_results(path: str | os.PathLike, rows: Iterable[Mapping[str, Any]]) -> None:
    """Write the whole results file atomically."""
    from mobopt.instances.schema import write_text_atomic

    text = _header() + "".join(_line(r) for r in rows)
    write_text_atomic(path, text)


def append_row(path: str | os.PathLike, row: Mapping[str, Any]) -> None:
    """Append one finished row (the header first if the file is new) and flush it to disk."""
    path = Path(path)
    new = not path.exists() or path.stat().st_size == 0
    text = (_header() if new else "") + _line(row)
    with open(path, "a", encoding="utf-8", newline="") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())


# ---------------------------------------------------------------------------------------------
# gaps


def shortfall(value: float, reference: float, sense: str) -> float:
    """Relative shortfall of ``value`` against ``reference`` (>= 0): ``(ref - v)/|ref|`` for max."""
    diff = reference - value if sense == "max" else value - reference
    if diff <= 0:
        return 0.0
    return diff / max(abs(reference), 1e-9)


def _better(a: float, b: float, sense: str) -> bool:
    return a > b if sense == "max" else a < b


def annotate_gaps(
    rows: Sequence[Mapping[str, Any]], *, tol: float = GAP_TOL
) -> list[dict[str, Any]]:
    """Fill the gap columns of every row from the rows of the same ``(problem, instance_id)``.

    See the module docstring for the definitions. Returns new row dicts in the same order.
    """
    groups: dict[tuple[str, str], list[int]] = defaultdict(list)
    for i, r in enumerate(rows):
        groups[(r.get("problem"), r.get("instance_id"))].append(i)
    out = [dict(r) for r in rows]
    for idx in groups.values():
        grp = [out[i] for i in idx]
        sense = next((r["sense"] for r in grp if r.get("sense") in ("max", "min")), "max")
        best, best_src, best_exact = None, None, False
        for r in grp:
            if not _usable(r):
                continue
            z, exact = float(r["objective"]), r.get("kind") == "exact"
            # on a tie, name an exact run as the source (the label does not depend on row order)
            if best is None or _better(z, best, sense) or (z == best and exact and not best_exact):
                best, best_src, best_exact = z, f"run: {r.get('method')}", exact
        pub = next(
            (r.get("published_objective") for r in grp if r.get("published_objective") is not None),
            None,
        )
        if pub is not None:
            src = next(
                (r.get("published_source") for r in grp if r.get("published_source")), "published"
            )
            if best is None or not _better(best, pub, sense):
                best, best_src = float(pub), f"published: {src}"
        bounds = []
        for r in grp:
            if r.get("verified") is False or r.get("status") == "error":
                continue
            if r.get("bound") is not None and math.isfinite(r["bound"]):
                bounds.append(float(r["bound"]))
            elif r.get("status") == "optimal" and _usable(r):
                bounds.append(float(r["objective"]))
        pub_bound = next(
            (r.get("published_bound") for r in grp if r.get("published_bound") is not None), None
        )
        if pub_bound is not None:
            bounds.append(float(pub_bound))
        tight = (min(bounds) if sense == "max" else max(bounds)) if bounds else None
        proven = False
        if best is not None and tight is not None:
            scale = tol * max(1.0, abs(best))
            conflict = _better(best, tight, sense) and abs(best - tight) > scale
            proven = (not conflict) and abs(tight - best) <= scale
        for r in grp:
            r["best_known"], r["best_known_source"], r["best_bound"] = best, best_src, tight
            if _usable(r) and best is not None:
                z = float(r["objective"])
                r["gap_to_best"] = shortfall(z, best, sense)
                r["gap_to_bound"] = shortfall(z, tight, sense) if tight is not None else None
                r["certified"] = proven
            else:
                r["gap_to_best"] = r["gap_to_bound"] = r["certified"] = None
    return out


def _usable(r: Mapping[str, Any]) -> bool:
    """A row whose objective can be trusted: a solution the evaluator verified."""
    obj = r.get("objective")
    return (
        r.get("status") in ("optimal", "feasible")
        and r.get("verified") is True
        and obj is not None
        and math.isfinite(obj)
    )


def consistency_warnings(rows: Sequence[Mapping[str, Any]], *, tol: float = GAP_TOL) -> list[str]:
    """Instances where a verified objective beats a proven bound, and rows the evaluator refuted."""
    out = []
    seen = set()
    for r in rows:
        key = (r.get("problem"), r.get("instance_id"))
        best, tight = r.get("best_known"), r.get("best_bound")
        sense = r.get("sense") or "max"
        if key not in seen and best is not None and tight is not None:
            if _better(best, tight, sense) and abs(best - tight) > tol * max(1.0, abs(best)):
                out.append(
                    f"{key[0]} / {r.get('instance')}: best known {best:.10g} "
                    f"({r.get('best_known_source')}) beats the proven bound {tight:.10g}"
                )
            seen.add(key)
    refuted: OrderedDict[tuple[str, str], list] = OrderedDict()
    for r in rows:
        if r.get("verified") is False and r.get("status") in ("optimal", "feasible"):
            refuted.setdefault((r.get("problem"), r.get("method")), []).append(r)
    for (problem, method), grp in refuted.items():
        total = sum(1 for r in rows if r.get("problem") == problem and r.get("method") == method)
        first = (grp[0].get("message") or "").strip().splitlines()
        out.append(
            f"{problem} / {method}: {len(grp)} of {total} solutions not verified by the evaluator "
            f"(first: {grp[0].get('instance')}" + (f": {first[-1][:200]}" if first else "") + ")"
        )
    return out


# ---------------------------------------------------------------------------------------------
# summaries


def killed(r: Mapping[str, Any]) -> bool:
    """The task was stopped at its hard timeout (no result)."""
    return r.get("status") == "error" and r.get("stop") == "time_limit"


def summarize(rows: Sequence[Mapping[str, Any]], *, tol: float = GAP_TOL) -> list[dict[str, Any]]:
    """One summary row per (problem, method), in order of first appearance."""
    groups: OrderedDict[tuple[str, str], list[Mapping[str, Any]]] = OrderedDict()
    for r in rows:
        groups.setdefault((r.get("problem"), r.get("method")), []).append(r)
    out = []
    for (problem, method), grp in groups.items():
        n = len(grp)
        gaps = [r["gap_to_best"] for r in grp if r.get("gap_to_best") is not None]
        bgaps = [r["gap_to_bound"] for r in grp if r.get("gap_to_bound") is not None]
        times = [r["runtime_s"] for r in grp if r.get("runtime_s") is not None and not killed(r)]
        mems = [r["peak_memory_mb"] for r in grp if r.get("peak_memory_mb") is not None]
        solved = sum(1 for r in grp if _usable(r))
        out.append(
            {
                "problem": problem,
                "method": method,
                "kind": next((r.get("kind") for r in grp if r.get("kind")), ""),
                "runs": n,
                "solved": solved,
                "share_solved": solved / n if n else None,
                "share_optimal": sum(
                    1
                    for r in grp
                    if r.get("certified")
                    and r.get("gap_to_best") is not None
                    and r["gap_to_best"] <= tol
                )
                / n
                if n
                else None,
                "share_at_best": sum(1 for g in gaps if g <= tol) / n if n else None,
                "gap_mean": statistics.fmean(gaps) if gaps else None,
                "gap_median": statistics.median(gaps) if gaps else None,
                "gap_worst": max(gaps) if gaps else None,
                "share_certified": (sum(1 for r in grp if r.get("certified")) / len(gaps))
                if gaps
                else None,
                "gap_to_bound_mean": statistics.fmean(bgaps) if bgaps else None,
                "gap_to_bound_worst": max(bgaps) if bgaps else None,
                "infeasible": sum(1 for r in grp if r.get("status") == "infeasible"),
                "errors": sum(1 for r in grp if r.get("status") == "error" and not killed(r)),
                "killed": sum(1 for r in grp if killed(r)),
                "time_limit_hits": sum(
                    1 for r in grp if r.get("stop") == "time_limit" and not killed(r)
                ),
                "time_mean_s": statistics.fmean(times) if times else None,
                "time_median_s": statistics.median(times) if times else None,
                "time_max_s": max(times) if times else None,
                "peak_memory_mb": max(mems) if mems else None,
            }
        )
    return out


SUMMARY_FIELDS = (
    "problem",
    "method",
    "kind",
    "runs",
    "solved",
    "share_solved",
    "share_optimal",
    "share_at_best",
    "gap_mean",
    "gap_median",
    "gap_worst",
    "share_certified",
    "gap_to_bound_mean",
    "gap_to_bound_worst",
    "infeasible",
    "errors",
    "killed",
    "time_limit_hits",
    "time_mean_s",
    "time_median_s",
    "time_max_s",
    "peak_memory_mb",
)


def _pct(v: float | None, nd: int = 2) -> str:
    return "–" if v is None else f"{100 * v:.{nd}f} %"


def _num(v: float | None, nd: int = 3) -> str:
    """``nd`` significant digits, without an exponent for ordinary magnitudes."""
    if v is None:
        return "–"
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return str(v)
    if isinstance(v, int):
        return str(v)
    if v == 0:
        return "0"
    if 1e-4 <= abs(v) < 10 ** max(nd, 6):
        digits = max(0, nd - 1 - int(math.floor(math.log10(abs(v)))))
        text = f"{v:.{digits}f}"
        return text.rstrip("0").rstrip(".") if "." in text else text
    return f"{v:.{nd}g}"


def _md_table(
    header: Sequence[str], rows: Sequence[Sequence[str]], align: str | None = None
) -> str:
    align = align or ("l" + "r" * (len(header) - 1))
    sep = ["---:" if a == "r" else "---" for a in align]
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(sep) + " |"]
    lines += ["| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |" for row in rows]
    return "\n".join(lines)


def summary_markdown(summary: Sequence[Mapping[str, Any]]) -> str:
    """Markdown tables, one per problem, of :func:`summarize`'s rows."""
    parts = []
    by_problem: OrderedDict[str, list] = OrderedDict()
    for s in summary:
        by_problem.setdefault(s["problem"], []).append(s)
    header = [
        "method",
        "kind",
        "runs",
        "solved",
        "optimal",
        "at best",
        "mean gap",
        "median gap",
        "worst gap",
        "certified",
        "worst gap to bound",
        "infeasible",
        "limit hit",
        "errors",
        "killed",
        "mean time (s)",
        "median time (s)",
        "peak MB",
    ]
    for problem, group in by_problem.items():
        body = []
        for s in group:
            body.append(
                [
                    f"`{s['method']}`",
                    s["kind"] or "?",
                    str(s["runs"]),
                    str(s["solved"]),
                    _pct(s["share_optimal"], 0),
                    _pct(s["share_at_best"], 0),
                    _pct(s["gap_mean"]),
                    _pct(s["gap_median"]),
                    _pct(s["gap_worst"]),
                    _pct(s["share_certified"], 0),
                    _pct(s["gap_to_bound_worst"]),
                    str(s["infeasible"]),
                    str(s["time_limit_hits"]),
                    str(s["errors"]),
                    str(s["killed"]),
                    _num(s["time_mean_s"]),
                    _num(s["time_median_s"]),
                    _num(s["peak_memory_mb"], 0)
                    if s["peak_memory_mb"] is None
                    else f"{s['peak_memory_mb']:.0f}",
                ]
            )
        parts.append(f"### {problem}\n\n" + _md_table(header, body, "ll" + "r" * (len(header) - 2)))
    return "\n\n".join(parts)


# ---------------------------------------------------------------------------------------------
# studies: a quantity against a parameter, per method


def _json(text: Any) -> dict:
    if isinstance(text, Mapping):
        return dict(text)
    try:
        got = json.loads(text or "{}")
    except (TypeError, ValueError):
        return {}
    return got if isinstance(got, dict) else {}


_OPS = {
    "Add": lambda a, b: a + b,
    "Sub": lambda a, b: a - b,
    "Mult": lambda a, b: a * b,
    "Div": lambda a, b: a / b,
    "Pow": lambda a, b: a**b,
}


def _expression(row: Mapping[str, Any], text: str) -> Any:
    """Arithmetic (+ - * / **) over row keys, e.g. ``sparsity / measurements``; None if undefined."""
    import ast

    def name_of(node) -> str:
        if isinstance(node, ast.Name):
            return node.id
        if isinstance(node, ast.Attribute):
            return f"{name_of(node.value)}.{node.attr}"
        raise ValueError("not a name")

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return node.value
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            v = ev(node.operand)
            return None if v is None else -v
        if isinstance(node, ast.BinOp) and type(node.op).__name__ in _OPS:
            a, b = ev(node.left), ev(node.right)
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (a, b)):
                return None
            try:
                return _OPS[type(node.op).__name__](a, b)
            except (ZeroDivisionError, OverflowError):
                return None
        if isinstance(node, (ast.Name, ast.Attribute)):
            return value_of(row, name_of(node))
        raise ValueError(f"unsupported expression {text!r}")

    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError:
        return None
    return ev(tree)


def value_of(row: Mapping[str, Any], key: str) -> Any:
    """``key`` of a row: a column, ``params.X`` / a generator parameter, ``metrics.X`` / a metric,
    ``solution.X`` (a scalar field of the solution), or arithmetic over those (``sparsity / measurements``)."""
    if any(c in key for c in "+-*/() ") and key not in _TYPES:
        return _expression(row, key)
    if key.startswith("solution."):
        return _json(row.get("solution")).get(key[9:])
    if key.startswith("params."):
        return _json(row.get("instance_params")).get(key[7:])
    if key.startswith("metrics."):
        return _json(row.get("metrics")).get(key[8:])
    if key.startswith("method_params."):
        return _json(row.get("params")).get(key[14:])
    if key in _TYPES:
        return row.get(key)
    params = _json(row.get("instance_params"))
    if key in params:
        return params[key]
    metrics = _json(row.get("metrics"))
    if key in metrics:
        return metrics[key]
    return _json(row.get("solution")).get(key)


def _agg(values: list[Any], how: str, threshold: float | None = None) -> float | None:
    vals = [
        float(v)
        for v in values
        if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(float(v))
    ]
    if how == "share":
        bools = [bool(v) for v in values if v is not None]
        return sum(bools) / len(bools) if bools else None
    if how in ("share_below", "share_above"):
        # missing values (a failed run) count as not meeting the threshold
        if not values:
            return None
        t = float(threshold if threshold is not None else 0.0)
        hits = sum(1 for v in vals if (v <= t if how == "share_below" else v >= t))
        return hits / len(values)
    if not vals:
        return None
    return {
        "mean": statistics.fmean,
        "median": statistics.median,
        "max": max,
        "min": min,
        "sum": sum,
    }[how](vals)


def _sort_key(v: Any):
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return (0, float(v), "")
    return (1, 0.0, str(v))


def _filter_rows(rows, study: Mapping[str, Any]):
    out = []
    for r in rows:
        if study.get("problem") and r.get("problem") != study["problem"]:
            continue
        if study.get("run") and r.get("run") != study["run"]:
            continue
        if study.get("methods") and r.get("method") not in study["methods"]:
            continue
        ok = True
        for k, want in (study.get("where") or {}).items():
            got = value_of(r, k)
            wants = want if isinstance(want, list) else [want]
            if not any(
                got == w
                or (
                    isinstance(got, (int, float))
                    and isinstance(w, (int, float))
                    and math.isclose(float(got), float(w))
                )
                for w in wants
            ):
                ok = False
                break
        if ok:
            out.append(r)
    return out


def study_table(rows: Sequence[Mapping[str, Any]], study: Mapping[str, Any]) -> dict[str, Any]:
    """Aggregate ``y`` over rows by (facet, x, by): ``{"facets": {f: {"x": [...], "series": {b: [...]}}}}``."""
    x, y = study["x"], study["y"]
    by, facet, how = study.get("by", "method"), study.get("facet"), study.get("agg", "mean")
    cells: dict[Any, dict[Any, dict[Any, list]]] = defaultdict(
        lambda: defaultdict(lambda: defaultdict(list))
    )
    for r in _filter_rows(rows, study):
        xv = value_of(r, x)
        if xv is None:
            continue
        cells[value_of(r, facet) if facet else None][value_of(r, by)][xv].append(value_of(r, y))
    facets = {}
    for fv in sorted(cells, key=_sort_key):
        series = cells[fv]
        xs = sorted({xv for s in series.values() for xv in s}, key=_sort_key)
        facets[fv] = {
            "x": xs,
            "series": {
                b: [_agg(series[b].get(xv, []), how, study.get("threshold")) for xv in xs]
                for b in sorted(series, key=_sort_key)
            },
            "counts": {b: [len(series[b].get(xv, [])) for xv in xs] for b in series},
            "valid": {
                b: [sum(1 for v in series[b].get(xv, []) if v is not None) for xv in xs]
                for b in series
            },
        }
    return {"facets": facets}


def _fmt_cell(v: Any, y: str) -> str:
    if v is None:
        return "–"
    if "gap" in y or y.startswith("share") or "ratio" in y:
        return f"{v:.4f}"
    return _num(float(v), 6)


def study_markdown(rows, study: Mapping[str, Any]) -> str:
    table = study_table(rows, study)
    x, y = study["x"], study["y"]
    parts = []
    for fv, data in table["facets"].items():
        names = list(data["series"])
        if not names:
            continue
        head = [x] + [str(n) for n in names]
        share = study.get("agg", "mean").startswith("share")

        def cell(n, i):
            text = _fmt_cell(data["series"][n][i], y)
            have, total = data["valid"][n][i], data["counts"][n][i]
            if not share and 0 < have < total:
                text += f" ({have}/{total})"  # a mean over fewer runs than the others
            return text

        body = [
            [_num(xv, 6) if isinstance(xv, float) else str(xv)] + [cell(n, i) for n in names]
            for i, xv in enumerate(data["x"])
        ]
        title = f"{study.get('facet')} = {fv}" if study.get("facet") else None
        parts.append((f"*{title}*\n\n" if title else "") + _md_table(head, body))
    agg = study.get("agg", "mean")
    if agg in ("share_below", "share_above"):
        agg = f"share of runs with `{y}` {'<=' if agg == 'share_below' else '>='} {study.get('threshold', 0):g}"
        return (
            f"{agg}, by `{x}` (columns: `{study.get('by', 'method')}`)\n\n" + "\n\n".join(parts)
            if parts
            else "_no rows for this study_"
        )
    note = (
        " A cell marked (n/N) averages the n of its N runs that have a value (the others found "
        "no solution or failed)."
        if any("/" in p for p in parts)
        else ""
    )
    return (
        f"{agg} of `{y}` by `{x}` (columns: `{study.get('by', 'method')}`).{note}\n\n"
        + "\n\n".join(parts)
        if parts
        else "_no rows for this study_"
    )


# ---------------------------------------------------------------------------------------------
# plots


def _pyplot():
    try:
        from mobopt.plotting import pyplot

        return pyplot()
    except Exception:
        return None


def _by_problem(rows):
    out: OrderedDict[str, list] = OrderedDict()
    for r in rows:
        out.setdefault(r.get("problem"), []).append(r)
    return out


def _grid(plt, n: int, w: float = 5.0, h: float = 3.6):
    cols = min(n, 3)
    lines = (n + cols - 1) // cols
    fig, axes = plt.subplots(lines, cols, figsize=(w * cols, h * lines), squeeze=False)
    flat = [a for row in axes for a in row]
    for a in flat[n:]:
        a.set_visible(False)
    return fig, flat[:n]


def plot_gap_distribution(rows, path) -> bool:
    plt = _pyplot()
    probs = OrderedDict(
        (p, rs)
        for p, rs in _by_problem(rows).items()
        if any(r.get("gap_to_best") is not None for r in rs)
    )
    if plt is None or not probs:
        return False
    fig, axes = _grid(plt, len(probs))
    for ax, (problem, rs) in zip(axes, probs.items()):
        methods = list(OrderedDict.fromkeys(r["method"] for r in rs))
        data = [
            [
                100 * r["gap_to_best"]
                for r in rs
                if r["method"] == m and r.get("gap_to_best") is not None
            ]
            for m in methods
        ]
        keep = [(m, d) for m, d in zip(methods, data) if d]
        if not keep:
            ax.set_visible(False)
            continue
        ax.boxplot([d for _, d in keep], showfliers=False)
        for i, (_, d) in enumerate(keep, start=1):
            jitter = [i + 0.12 * ((j * 0.618) % 1 - 0.5) for j in range(len(d))]
            ax.plot(jitter, d, "o", ms=3, alpha=0.5)
        ax.set_xticks(range(1, len(keep) + 1), [m for m, _ in keep], rotation=30, ha="right")
        ax.set_ylabel("gap to best known (%)")
        ax.set_title(problem)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return True


def _plot_vs_size(rows, path, ykey: str, ylabel: str, logy: bool) -> bool:
    plt = _pyplot()
    probs = OrderedDict(
        (p, rs)
        for p, rs in _by_problem(rows).items()
        if len({r["size"] for r in rs if r.get("size") is not None and r.get(ykey) is not None})
        >= 2
    )
    if plt is None or not probs:
        return False
    fig, axes = _grid(plt, len(probs))
    for ax, (problem, rs) in zip(axes, probs.items()):
        # one line per method and run: a run is one instance family, and a line joins sizes of
        # one family only (points of different families side by side are not a trend)
        series = list(OrderedDict.fromkeys((r["method"], r.get("run")) for r in rs))
        several_runs = len({run for _, run in series}) > 1
        colour = {m: f"C{i % 10}" for i, m in enumerate(OrderedDict.fromkeys(m for m, _ in series))}
        runs = list(OrderedDict.fromkeys(run for _, run in series))
        style = {run: ("o-", "s--", "^:", "D-.")[i % 4] for i, run in enumerate(runs)}
        for m, run in series:
            pts = defaultdict(list)
            for r in rs:
                if (
                    r["method"] == m
                    and r.get("run") == run
                    and r.get("size") is not None
                    and r.get(ykey) is not None
                    and not killed(r)
                ):
                    pts[r["size"]].append(r[ykey] * (100 if ykey.startswith("gap") else 1))
            if not pts:
                continue
            xs = sorted(pts)
            label = f"{m} ({run})" if several_runs and run else m
            ax.plot(
                xs,
                [statistics.median(pts[x]) for x in xs],
                style[run],
                color=colour[m],
                ms=4,
                label=label,
            )
        if logy and ykey == "runtime_s":
            ax.set_yscale("log")
        ax.set_xlabel("instance size")
        ax.set_ylabel(ylabel)
        ax.set_title(problem)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return True


def plot_study(rows, study: Mapping[str, Any], path) -> bool:
    plt = _pyplot()
    table = study_table(rows, study)
    facets = [(fv, d) for fv, d in table["facets"].items() if d["series"]]
    if plt is None or not facets:
        return False
    fig, axes = _grid(plt, len(facets))
    numeric_x = all(isinstance(xv, (int, float)) for _, d in facets for xv in d["x"])
    for ax, (fv, data) in zip(axes, facets):
        xs = data["x"]
        pos = xs if numeric_x else list(range(len(xs)))
        for name, ys in data["series"].items():
            pts = [(p, v) for p, v in zip(pos, ys) if v is not None]
            if pts:
                ax.plot([p for p, _ in pts], [v for _, v in pts], "o-", ms=4, label=str(name))
        if not numeric_x:
            ax.set_xticks(pos, [str(x) for x in xs], rotation=30, ha="right")
        if study.get("logx"):
            ax.set_xscale("log")
        if study.get("logy"):
            ax.set_yscale("log")
        ax.set_xlabel(study.get("xlabel") or study["x"])
        ax.set_ylabel(study.get("ylabel") or f"{study.get('agg', 'mean')} {study['y']}")
        if study.get("facet"):
            ax.set_title(f"{study['facet']} = {fv}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(study.get("title", ""))
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return True


# ---------------------------------------------------------------------------------------------
# the report of one results directory


def _machine() -> str:
    try:
        from mobopt import __version__ as mv
    except Exception:  # pragma: no cover
        mv = "?"
    try:
        import highspy

        hv = getattr(highspy, "__version__", None) or _quiet(
            lambda: __import__("mobopt.solvers.highs", fromlist=["highs_version"]).highs_version()
        )
    except Exception:  # pragma: no cover
        hv = "?"
    return (
        f"mobopt {mv}, Python {platform.python_version()}, HiGHS {hv}, "
        f"{os.cpu_count()} CPU cores, {platform.system()} {platform.machine()}"
    )


def _quiet(func):
    """Call ``func`` with file descriptors 1 and 2 sent to /dev/null (HiGHS prints a banner)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        os.dup2(null, 2)
        return func()
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, null):
            os.close(fd)


def _slug(text: str) -> str:
    keep = "".join(c if c.isalnum() else "-" for c in str(text).lower())
    while "--" in keep:
        keep = keep.replace("--", "-")
    return keep.strip("-") or "study"


LEGEND = """How to read the tables:

- `solved`: runs whose solution the independent evaluator verified; `infeasible`: proved infeasible
  (by an exact method) or reported so; `limit hit`: stopped at the time limit with a result;
  `killed`: no result by the hard timeout; `errors`: the method raised or its process crashed.
- `gap` columns compare a run's verified objective with the best known value on the same instance
  (the best verified objective of any method, or a published optimum): `optimal` counts runs at a
  certified optimum, `at best` runs that match the best known value; `certified` means the
  reference is proven optimal by a bound, so the gap is exact; `worst gap to bound` is against the
  tightest proven bound, a proven upper bound on the true gap.
- Times are wall-clock seconds of the method alone (instance generation excluded), measured on a
  shared 2-core machine: treat them as rough. `peak MB` is the peak resident memory of the task's
  process, which includes about 100 MB of interpreter and libraries."""


def write_report(
    out_dir: str | os.PathLike,
    rows: Sequence[Mapping[str, Any]] | None = None,
    *,
    suite: Mapping[str, Any] | None = None,
    order: Sequence[str] | None = None,
    plots: bool = True,
    run_info: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Annotate gaps, rewrite ``results.csv`` and write ``summary.md``, ``summary.csv`` and plots.

    ``rows`` default to those of ``out_dir/results.csv``; ``suite`` defaults to the
    ``suite.yaml`` saved there by the runner (its ``studies`` become tables and plots);
    ``order`` lists task ids in plan order (rows are sorted by it).
    """
    from mobopt.instances.schema import read_yaml, write_text_atomic

    out = Path(out_dir)
    if rows is None:
        rows, _ = read_results(out / "results.csv")
    if suite is None and (out / "suite.yaml").exists():
        suite = read_yaml(out / "suite.yaml") or {}
    suite = suite or {}
    if order is None and (out / "plan.txt").exists():
        order = [t for t in (out / "plan.txt").read_text(encoding="utf-8").splitlines() if t]
    # gaps use every row on an instance (a finished row of an earlier configuration is still a
    # valid reference); the tables cover the rows of the current plan
    rows = [normalise(r) for r in rows]
    stale = 0
    if order:
        pos = {t: i for i, t in enumerate(order)}
        rows.sort(key=lambda r: (pos.get(r["task_id"], len(pos)), str(r["task_id"])))
    rows = annotate_gaps(rows)
    write_results(out / "results.csv", rows)
    if order:
        current = [r for r in rows if r["task_id"] in pos]
        stale = len(rows) - len(current)
        rows = current
    summary = summarize(rows)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(SUMMARY_FIELDS)
    for s in summary:
        w.writerow(
            [_encode(s[k], float if isinstance(s[k], float) else str) for k in SUMMARY_FIELDS]
        )
    write_text_atomic(out / "summary.csv", buf.getvalue())

    figures = []
    if plots and rows:
        for fname, fn, caption in (
            (
                "gap_distribution.png",
                lambda p: plot_gap_distribution(rows, p),
                "gap to the best known solution",
            ),
            (
                "time_vs_size.png",
                lambda p: _plot_vs_size(rows, p, "runtime_s", "time (s), median", True),
                "method time against instance size",
            ),
            (
                "gap_vs_size.png",
                lambda p: _plot_vs_size(rows, p, "gap_to_best", "gap to best (%), median", False),
                "gap to the best known solution against instance size",
            ),
        ):
            try:
                if fn(out / fname):
                    figures.append((fname, caption))
            except Exception as exc:  # a plot must never cost the tables
                print(f"mobopt bench: plot {fname} failed: {exc}", file=sys.stderr)
    studies = [
        s for s in (suite.get("studies") or []) if isinstance(s, Mapping) and "x" in s and "y" in s
    ]
    study_parts = []
    for i, st in enumerate(studies, start=1):
        title = st.get("title") or f"{st['y']} vs {st['x']}"
        fname = f"study-{i}-{_slug(title)}.png"
        made = False
        if plots and rows:
            try:
                made = plot_study(rows, st, out / fname)
            except Exception as exc:
                print(f"mobopt bench: plot {fname} failed: {exc}", file=sys.stderr)
        part = f"### {title}\n\n"
        if st.get("description"):
            part += f"{str(st['description']).strip()}\n\n"
        part += study_markdown(rows, st)
        if made:
            part += f"\n\n![{title}]({fname})"
        study_parts.append(part)

    pictures = []
    if plots and rows:
        from mobopt.benchmarks.solution_pictures import draw_solution_pictures

        try:
            pictures = draw_solution_pictures(out, rows)
        except Exception as exc:  # a picture must never cost the tables
            print(f"mobopt bench: pictures of solutions failed: {exc}", file=sys.stderr)

    name = suite.get("suite") or out.name
    n_inst = len({(r["problem"], r["instance_id"]) for r in rows})
    lines = [
        f"# Benchmark suite `{name}`" + (f": {suite['title']}" if suite.get("title") else ""),
        "",
    ]
    if suite.get("description"):
        lines += [str(suite["description"]).strip(), ""]
    info = {}
    try:  # what the last run that executed tasks recorded (kept when only the report is rebuilt)
        info = json.loads((out / "run-info.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        pass
    if run_info and run_info.get("wall_time_s") is not None:
        info = dict(run_info)
        write_text_atomic(out / "run-info.json", json.dumps(info, sort_keys=True) + "\n")
    lines += [
        f"{len(rows)} runs on {n_inst} instances. Machine: {info.get('machine') or _machine()}."
    ]
    if info.get("executor"):
        lines[-1] += f" Executor: {info['executor']}."
    if info.get("scale") not in (None, 1, 1.0):
        lines[-1] += f" Scale: {info['scale']:g}."
    if info.get("wall_time_s") is not None:
        sessions = info.get("sessions") or 1
        lines[-1] += f" Wall time of the run: {info['wall_time_s']:.0f} s" + (
            f" over {sessions} sessions (resumed)." if sessions > 1 else "."
        )
    if order and len(rows) < len(order):
        lines[-1] += (
            f" {len(order) - len(rows)} of the {len(order)} planned runs are still missing."
        )
    if stale:
        lines[-1] += (
            f" results.csv also keeps {stale} rows of an earlier configuration of the suite; "
            "they serve as gap references but are left out of the tables."
        )
    lines += ["", LEGEND, ""]
    if suite.get("notes"):
        lines += [str(suite["notes"]).strip(), ""]
    lines += [
        "## Summary per problem and method",
        "",
        summary_markdown(summary) if summary else "_no rows_",
        "",
    ]
    if study_parts:
        lines += ["## Studies", ""] + [p + "\n" for p in study_parts]
    if figures:
        lines += ["## Plots", ""]
        for fname, caption in figures:
            lines += [f"![{caption}]({fname})", ""]
    if pictures:
        lines += [
            "## Solutions",
            "",
            "The solutions the run saved (`solutions/`, the first instances of each run), drawn by the "
            "problem's plot; nothing was solved again.",
            "",
        ]
        for fname, caption in pictures:
            lines += [f"![{caption}]({fname})", ""]
    warnings = consistency_warnings(rows)
    errors = [r for r in rows if r.get("status") == "error"]
    if warnings or errors:
        lines += ["## Checks", ""]
        for wtext in warnings[:50]:
            lines.append(f"- {wtext}")
        for r in errors[:50]:
            msg = (r.get("message") or "").strip().splitlines()
            lines.append(
                f"- `{r['problem']}` / {r['instance']} / `{r['method']}` (seed {r['seed']}): "
                f"{r['status']} / {r['stop']}: {msg[0][:200] if msg else 'no message'}"
            )
        if len(errors) > 50:
            lines.append(f"- … and {len(errors) - 50} more error rows (see results.csv)")
        lines.append("")
    lines += [
        "Files: [results.csv](results.csv) (one row per instance × method × seed), "
        "[summary.csv](summary.csv), [suite.yaml](suite.yaml) (the suite as run).",
        "",
    ]
    write_text_atomic(out / "summary.md", "\n".join(lines))
    return {"rows": rows, "summary": summary, "figures": figures, "pictures": pictures}


# ---------------------------------------------------------------------------------------------
# command line: ``python -m mobopt.benchmarks.report``


def main(argv: Sequence[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(
        prog="python -m mobopt.benchmarks.report",
        description="Rebuild the report of a results directory (to rerun the "
        "bundled suites, use `mobopt bench --all`).",
    )
    p.add_argument("directory", help="a results directory (with results.csv) to report on")
    p.add_argument("--no-plots", action="store_true")
    a = p.parse_args(argv)
    if not a.directory:
        p.error("give a results directory or --all")
    d = Path(a.directory)
    if not (d / "results.csv").exists():
        print(f"{d}: no results.csv", file=sys.stderr)
        return 2
    write_report(d, plots=not a.no_plots)
    print(f"wrote {d / 'summary.md'}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
