r"""The rows of the reproduction atlas: what the thesis prints, and how mobopt measures it.

A chapter is a list of :class:`Row` objects and the ``mobopt bench`` runs that feed them. A row
quotes one claim of the thesis (short, with its section, figure or table and the line of the thesis
source), gives the thesis's value, the tolerance within which mobopt's value counts as the same,
and a :class:`Measure` that computes mobopt's value from the rows of the runs' ``results.csv``.
Nothing here holds a result: every value is computed from the run of the moment.

Verdicts come from a fixed set (:class:`Verdict`):

``reproduced``
    mobopt's value is within the row's stated tolerance of the thesis's value, at the thesis's
    setting.
``shape``
    the trend or ordering the thesis states holds, but the values differ or the thesis prints none;
    for a curve with printed points, mobopt's curve must be the thesis's up to one scale factor
    (mobopt / thesis varying by at most 15 % over the points).
``erratum``
    the thesis is wrong; the row links the page that shows it.
``unstated``
    the value depends on a parameter the thesis does not give; the row shows the sweep over it.
``differs``
    the values differ and no explanation is established.
``not-run``
    the row could not be computed (the reason is given: a baseline not available, data not
    published, an experiment mobopt does not have).

A value row outside its tolerance gets the row's declared ``otherwise`` verdict (``differs`` unless
the row names a documented reason), never ``reproduced``. A row whose instance was built to match
the thesis (``constructed``) cannot be ``reproduced``: agreement there is no evidence.
"""

from __future__ import annotations

import json
import math
import statistics
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Any

__all__ = [
    "Verdict",
    "Tolerance",
    "Measure",
    "Stat",
    "Ratio",
    "Difference",
    "Series",
    "Target",
    "JointFit",
    "Row",
    "RowResult",
    "Chapter",
    "ResultTable",
    "judge",
]


class Verdict(str, Enum):
    REPRODUCED = "reproduced"
    SHAPE = "shape"
    ERRATUM = "erratum"
    UNSTATED = "unstated"
    DIFFERS = "differs"
    NOT_RUN = "not-run"


@dataclass(frozen=True)
class Tolerance:
    """``|mobopt - thesis| <= abs + rel * |thesis|``."""

    rel: float = 0.0
    abs: float = 0.0

    def holds(self, value: float, target: float) -> bool:
        return abs(value - target) <= self.abs + self.rel * abs(target) + 1e-12

    def __str__(self) -> str:
        parts = []
        if self.rel:
            parts.append(f"±{self.rel * 100:g} %")
        if self.abs:
            parts.append(f"±{self.abs:g}")
        return " + ".join(parts) or "exact"


# ---------------------------------------------------------------------------------------------
# the results of a chapter's runs


class ResultTable:
    """The rows of one or more ``results.csv`` files, with their JSON columns decoded."""

    def __init__(self, rows: Sequence[Mapping[str, Any]], methods: Sequence[str] = ()):
        self.rows = [self._decode(r) for r in rows]
        self.available_methods = set(methods)

    @staticmethod
    def _decode(r: Mapping[str, Any]) -> dict[str, Any]:
        out = dict(r)
        for key in ("instance_params", "metrics", "params", "solution"):
            v = out.get(key)
            if isinstance(v, str) and v:
                try:
                    out[key] = json.loads(v)
                except json.JSONDecodeError:
                    out[key] = {}
            elif not isinstance(v, Mapping):
                out[key] = {}
        return out

    def select(self, run: str, method: str, where: Mapping[str, Any] | None = None) -> list[dict]:
        out = []
        for r in self.rows:
            if r.get("run") != run or r.get("method") != method:
                continue
            params = r["instance_params"]
            if where and any(not _same(params.get(k), v) for k, v in where.items()):
                continue
            out.append(r)
        return out


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    return a == b


def column(row: Mapping[str, Any], name: str) -> Any:
    """``objective``, ``status``, ``metrics.X``, ``solution.X`` or a plain column of a row."""
    if name.startswith("metrics."):
        return row["metrics"].get(name[8:])
    if name.startswith("solution."):
        return row["solution"].get(name[9:])
    v = row.get(name)
    if name in ("objective", "bound", "runtime_s") and isinstance(v, str):
        return float(v) if v else None
    return v


def _num(v: Any) -> float | None:
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, (int, float)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, str) and v:
        try:
            return float(v)
        except ValueError:
            return None
    return None


# ---------------------------------------------------------------------------------------------
# measures: results -> a value (or a series of values)


@dataclass(frozen=True)
class Measured:
    value: float | None
    n: int = 0
    note: str = ""
    series: tuple[tuple[float, float], ...] = ()


class Measure:
    """Computes one number (or one series) from a :class:`ResultTable`."""

    methods: tuple[str, ...] = ()

    def __call__(self, table: ResultTable) -> Measured:  # pragma: no cover - interface
        raise NotImplementedError

    def describe(self) -> str:  # pragma: no cover - interface
        raise NotImplementedError


_STATS: dict[str, Callable[[list[float]], float]] = {
    "mean": statistics.fmean,
    "median": statistics.median,
    "min": min,
    "max": max,
}


@dataclass(frozen=True)
class Stat(Measure):
    """A statistic of one column over the matching rows (one per seed).

    ``stat``: mean, median, min, max, or ``share`` (the share of rows whose status is one of
    ``status`` and where the column is true; a missing value counts as false; with
    ``col="status"`` the share of rows solved). ``status``: only rows with one of these statuses take part
    (``share`` counts the others as false).
    """

    run: str
    method: str
    col: str = "objective"
    stat: str = "mean"
    where: Mapping[str, Any] = field(default_factory=dict)
    status: tuple[str, ...] = ("optimal", "feasible")
    instance: str = ""  # only rows whose instance name ends with this
    seeds: frozenset | None = None  # only rows of these instance seeds (pairing)

    @property
    def methods(self) -> tuple[str, ...]:
        return (self.method,)

    def rows(self, table: ResultTable) -> list[dict]:
        rows = table.select(self.run, self.method, self.where)
        if self.instance:
            rows = [r for r in rows if str(r.get("instance", "")).endswith(self.instance)]
        if self.seeds is not None:
            rows = [r for r in rows if str(r.get("instance_seed")) in self.seeds]
        return rows

    def solved_seeds(self, table: ResultTable) -> set[str]:
        return {
            str(r.get("instance_seed"))
            for r in self.rows(table)
            if r.get("status") in self.status and _num(column(r, self.col)) is not None
        }

    def __call__(self, table: ResultTable) -> Measured:
        rows = self.rows(table)
        if not rows:
            return Measured(None, 0, "no run")
        if self.stat == "share":
            hits = [_hit(r, self.col, self.status) for r in rows]
            return Measured(sum(hits) / len(hits), len(hits))
        vals = [
            v
            for r in rows
            if r.get("status") in self.status and (v := _num(column(r, self.col))) is not None
        ]
        if not vals:
            return Measured(None, 0, f"no {self.status[0]} run of {len(rows)}")
        note = "" if len(vals) == len(rows) else f"{len(vals)} of {len(rows)} runs solved"
        return Measured(_STATS[self.stat](vals), len(vals), note)

    def describe(self) -> str:
        w = ", ".join(f"{k} = {v}" for k, v in self.where.items())
        if self.instance:
            w = f"instance {self.instance}" + (f", {w}" if w else "")
        return f"{self.stat} of {self.col} ({self.method}{'; ' + w if w else ''})"


def _hit(row: Mapping[str, Any], col: str, status: Sequence[str]) -> bool:
    """A row counted by a share: its status is one of ``status`` and (unless the column is the
    status itself) the column is true."""
    if row.get("status") not in status:
        return False
    return col == "status" or _truthy(column(row, col))


def _truthy(v: Any) -> bool:
    if isinstance(v, str):
        return v.lower() in ("true", "1", "yes")
    return bool(v)


def _paired(a: Measure, b: Measure, table: ResultTable) -> tuple[Measure, Measure]:
    """Two statistics restricted to the instance seeds both have a value for (a ratio of means
    over different subsets of seeds would compare different instances)."""
    if not (isinstance(a, Stat) and isinstance(b, Stat)) or "share" in (a.stat, b.stat):
        return a, b
    both = frozenset(a.solved_seeds(table) & b.solved_seeds(table))
    return replace(a, seeds=both), replace(b, seeds=both)


@dataclass(frozen=True)
class Ratio(Measure):
    """``num / den`` (``minus_one``: the relative difference ``num / den - 1``), both over the
    instance seeds where both have a value."""

    num: Measure
    den: Measure
    minus_one: bool = False

    @property
    def methods(self) -> tuple[str, ...]:
        return tuple(self.num.methods) + tuple(self.den.methods)

    def __call__(self, table: ResultTable) -> Measured:
        num, den = _paired(self.num, self.den, table)
        a, b = num(table), den(table)
        if a.value is None or b.value is None or b.value == 0:
            return Measured(None, 0, a.note or b.note or "zero denominator")
        v = a.value / b.value - (1.0 if self.minus_one else 0.0)
        return Measured(v, min(a.n, b.n), "; ".join(x for x in (a.note, b.note) if x))

    def describe(self) -> str:
        op = "relative difference" if self.minus_one else "ratio"
        return f"{op}: [{self.num.describe()}] / [{self.den.describe()}]"


@dataclass(frozen=True)
class Difference(Measure):
    a: Measure
    b: Measure

    @property
    def methods(self) -> tuple[str, ...]:
        return tuple(self.a.methods) + tuple(self.b.methods)

    def __call__(self, table: ResultTable) -> Measured:
        pa, pb = _paired(self.a, self.b, table)
        x, y = pa(table), pb(table)
        if x.value is None or y.value is None:
            return Measured(None, 0, x.note or y.note)
        return Measured(x.value - y.value, min(x.n, y.n))

    def describe(self) -> str:
        return f"[{self.a.describe()}] - [{self.b.describe()}]"


@dataclass(frozen=True)
class Series(Measure):
    """A statistic of ``col`` at every value of the instance parameter ``x``.

    ``trend`` names the shape the thesis states: ``increasing``, ``decreasing``
    (non-strict, within ``slack`` relative to the range of the values), ``flat-from:X`` (rising up
    to x = X, by more than ``slack`` of the level, and constant within ``slack`` from x = X on) or ``peak`` (rises then falls). The measured value of the row
    is the last point of the series (or, with ``at``, the point at x = ``at``).
    """

    run: str
    method: str
    x: str
    col: str = "objective"
    stat: str = "mean"
    where: Mapping[str, Any] = field(default_factory=dict)
    trend: str = "increasing"
    slack: float = 0.02
    status: tuple[str, ...] = ("optimal", "feasible")

    @property
    def methods(self) -> tuple[str, ...]:
        return (self.method,)

    def points(self, table: ResultTable) -> list[tuple[float, float, int]]:
        rows = table.select(self.run, self.method, self.where)
        groups: dict[float, list[float]] = {}
        for r in rows:
            xv = _num(r["instance_params"].get(self.x))
            if xv is None:
                continue
            groups.setdefault(xv, [])
            if self.stat == "share":
                groups[xv].append(float(_hit(r, self.col, self.status)))
                continue
            if r.get("status") not in self.status:
                continue
            v = _num(column(r, self.col))
            if v is not None:
                groups[xv].append(v)
        pts = []
        for xv in sorted(groups):
            vals = groups[xv]
            if vals:
                f = statistics.fmean if self.stat == "share" else _STATS[self.stat]
                pts.append((xv, f(vals), len(vals)))
        return pts

    def __call__(self, table: ResultTable) -> Measured:
        pts = self.points(table)
        if not pts:
            return Measured(None, 0, "no run")
        return Measured(pts[-1][1], pts[-1][2], series=tuple((x, y) for x, y, _ in pts))

    def trend_holds(self, series: Sequence[tuple[float, float]]) -> bool | None:
        ys = [y for _, y in series]
        if len(ys) < 2:
            return None
        span = max(max(ys) - min(ys), 1e-12)
        tol = self.slack * max(span, max(abs(y) for y in ys))
        steps = [b - a for a, b in zip(ys, ys[1:])]
        if self.trend == "increasing":
            return all(s >= -tol for s in steps) and ys[-1] > ys[0]
        if self.trend == "decreasing":
            return all(s <= tol for s in steps) and ys[-1] < ys[0]
        if self.trend.startswith("flat-from:"):
            x0 = float(self.trend.split(":", 1)[1])
            tail = [y for x, y in series if x >= x0 - 1e-9]
            head = [y for x, y in series if x < x0 - 1e-9]
            if len(tail) < 2:
                return None
            top = max(abs(y) for y in tail)
            flat = max(tail) - min(tail) <= self.slack * top
            rises = not head or min(tail) - head[0] > self.slack * top
            return flat and rises
        if self.trend == "peak":
            k = ys.index(max(ys))
            return 0 < k < len(ys) - 1
        raise ValueError(f"unknown trend {self.trend!r}")

    def describe(self) -> str:
        w = ", ".join(f"{k} = {v}" for k, v in self.where.items())
        return (
            f"{self.stat} of {self.col} against {self.x} ({self.method}{'; ' + w if w else ''}),"
            f" expected {self.trend}"
        )


@dataclass(frozen=True)
class Target:
    """One printed number a configuration must meet: a column's mean where ``where`` holds."""

    label: str
    col: str
    thesis: float
    tolerance: Tolerance
    where: Mapping[str, Any] = field(default_factory=dict)
    stat: str = "mean"  # or "share" (with col="status": the share of runs solved)
    method: str = ""  # default: the search's method


@dataclass(frozen=True)
class JointFit(Measure):
    """A search over parameters the thesis leaves open: does one configuration meet every target?

    The rows of ``run`` are grouped by the values of the instance parameters ``over`` (one group
    per configuration); in each, every :class:`Target` is the mean of its column over the seeds.
    The measured value is the number of configurations meeting all targets at once; the note names
    the closest configuration (the smallest worst relative miss) and its values.
    """

    run: str
    method: str
    over: tuple[str, ...]
    targets: tuple[Target, ...]
    status: tuple[str, ...] = ("optimal", "feasible")

    @property
    def methods(self) -> tuple[str, ...]:
        return (self.method,) + tuple(t.method for t in self.targets if t.method)

    def configurations(self, table: ResultTable) -> list[tuple[dict, dict[str, float | None]]]:
        rows = [r for r in table.rows if r.get("run") == self.run]
        keys = {}
        for r in rows:
            cfg = {k: r["instance_params"].get(k) for k in self.over}
            keys.setdefault(json.dumps(cfg, sort_keys=True), cfg)
        out = []
        for _, cfg in sorted(keys.items()):
            vals: dict[str, float | None] = {}
            for t in self.targets:
                m = Stat(
                    self.run,
                    t.method or self.method,
                    t.col,
                    stat=t.stat,
                    where={**cfg, **t.where},
                    status=self.status,
                )
                vals[t.label] = m(table).value
            out.append((cfg, vals))
        return out

    def miss(self, vals: Mapping[str, float | None]) -> float:
        worst = 0.0
        for t in self.targets:
            v = vals[t.label]
            if v is None:
                return math.inf
            worst = max(worst, abs(v - t.thesis) / max(abs(t.thesis), 1e-12))
        return worst

    def __call__(self, table: ResultTable) -> Measured:
        cfgs = self.configurations(table)
        if not cfgs:
            return Measured(None, 0, "no run")
        fits = [
            (c, v)
            for c, v in cfgs
            if all(
                v[t.label] is not None and t.tolerance.holds(v[t.label], t.thesis)
                for t in self.targets
            )
        ]
        best_cfg, best_vals = min(fits or cfgs, key=lambda cv: self.miss(cv[1]))
        cfg_text = ", ".join(f"{k} = {v}" for k, v in best_cfg.items())
        val_text = ", ".join(
            f"{t.label} {_short(best_vals[t.label])} (thesis {t.thesis:g})" for t in self.targets
        )
        lead = f"{len(fits)} of {len(cfgs)} configurations fit all at once"
        which = "fitting" if fits else "closest"
        return Measured(float(len(fits)), len(cfgs), f"{lead}; {which}: {cfg_text}: {val_text}")

    def describe(self) -> str:
        return (
            f"search over {', '.join(self.over)} ({self.method}): configurations meeting "
            + "; ".join(f"{t.label} = {t.thesis:g} {t.tolerance}" for t in self.targets)
        )


def _short(v: float | None) -> str:
    return "–" if v is None else f"{v:.3g}"


# ---------------------------------------------------------------------------------------------
# rows


@dataclass(frozen=True)
class Row:
    """One number (or one stated trend) of the thesis and how mobopt measures it.

    ``thesis``: the printed value (a number, a mapping x -> value for a curve, or ``None`` for a
    trend claim); ``thesis_text`` how it is printed. ``measure``: ``None`` for a row that cannot be
    computed (``reason`` says why; the verdict is ``not-run``). ``otherwise``: the verdict when the
    value falls outside the tolerance (``differs``, ``unstated`` or ``erratum``), with ``reason``.
    ``needs``: methods that must be in the registry (another module's baselines); without them
    the row is ``not-run`` ("baseline not available").
    """

    id: str
    claim: str
    where: str
    thesis: float | Mapping[float, float] | None
    thesis_text: str
    setting: str
    measure: Measure | None = None
    tolerance: Tolerance = Tolerance(rel=0.05)
    otherwise: Verdict = Verdict.DIFFERS
    reason: str = ""
    link: str = ""
    constructed: bool | str = False  # a match is no evidence (a string: the note saying why)
    needs: tuple[str, ...] = ()
    unit: str = ""
    figure: str = ""  # x label of the figure drawn for a series row
    expect: str = ""  # for an ordering claim without a value: "> 1" or "< 1" (or "> 0", "< 0")


@dataclass
class RowResult:
    row: Row
    value: float | None
    verdict: Verdict
    ratio: float | None
    note: str
    series: tuple[tuple[float, float], ...] = ()
    n: int = 0

    def as_dict(self) -> dict[str, Any]:
        r = self.row
        return {
            "id": r.id,
            "claim": r.claim,
            "where": r.where,
            "thesis": r.thesis_text,
            "thesis_value": (
                {str(k): v for k, v in r.thesis.items()}
                if isinstance(r.thesis, Mapping)
                else r.thesis
            ),
            "mobopt": self.value,
            "series": [list(p) for p in self.series],
            "runs": self.n,
            "setting": r.setting,
            "measure": r.measure.describe() if r.measure else None,
            "tolerance": str(r.tolerance) if r.thesis is not None else None,
            "ratio": self.ratio,
            "verdict": self.verdict.value,
            "note": self.note,
            "link": r.link,
        }


@dataclass(frozen=True)
class Chapter:
    """A chapter of the atlas: its rows, and the bench runs (suite ``runs`` entries) behind them.

    ``runs(quick)`` returns the suite's ``runs`` list (plain mappings, as in a suite file);
    ``--quick`` gives fewer seeds and smaller sweeps, for the tests, with verdicts that are only
    indicative.
    """

    key: str
    title: str
    setting: str
    rows: tuple[Row, ...]
    runs: Callable[[bool], list[dict[str, Any]]]
    notes: str = ""


def judge(row: Row, table: ResultTable) -> RowResult:
    """Compute ``row`` from ``table`` and give its verdict."""
    missing = [m for m in row.needs if m not in table.available_methods]
    if missing:
        return RowResult(
            row, None, Verdict.NOT_RUN, None, f"baseline not available ({', '.join(missing)})"
        )
    if row.measure is None:
        return RowResult(row, None, Verdict.NOT_RUN, None, row.reason)
    m = row.measure(table)
    if m.value is None and not m.series:
        return RowResult(row, None, Verdict.NOT_RUN, None, f"no value: {m.note}")
    notes = [m.note] if m.note else []
    if isinstance(row.measure, JointFit):
        verdict = Verdict.UNSTATED if m.value and m.value > 0 else row.otherwise
        if verdict is not Verdict.UNSTATED and row.reason:
            notes.append(row.reason)
        return RowResult(row, m.value, verdict, None, "; ".join(notes), n=m.n)
    if isinstance(row.measure, Series):
        return _judge_series(row, row.measure, m, notes)
    if row.thesis is None:
        if row.expect:
            op, ref = row.expect.split()
            holds = m.value > float(ref) if op == ">" else m.value < float(ref)
            verdict = Verdict.SHAPE if holds else row.otherwise
            notes.append(f"{'holds' if holds else 'fails'}: expected {row.expect}")
            if not holds and row.reason:
                notes.append(row.reason)
            return RowResult(row, m.value, verdict, None, "; ".join(notes), n=m.n)
        notes.append(row.reason or "the thesis prints no value")
        return RowResult(row, m.value, Verdict.NOT_RUN, None, "; ".join(notes), n=m.n)
    target = float(row.thesis)  # type: ignore[arg-type]
    ratio = m.value / target if target > 0 and m.value >= 0 else None
    ok = row.tolerance.holds(m.value, target)
    verdict = Verdict.REPRODUCED if ok else row.otherwise
    if ok and row.constructed:
        verdict = Verdict.UNSTATED
        notes.append(
            row.constructed
            if isinstance(row.constructed, str)
            else "instance built to match the thesis value: agreement is not evidence"
        )
    if not ok and row.reason:
        notes.append(row.reason)
    return RowResult(row, m.value, verdict, ratio, "; ".join(notes), n=m.n)


SHAPE_SPREAD = 0.15  # a curve with thesis points has the thesis's shape when mobopt / thesis
# varies by at most 15 % over the points (one scale factor, within that spread)


def _judge_series(row: Row, s: Series, m: Measured, notes: list[str]) -> RowResult:
    holds = s.trend_holds(m.series)
    ratio = None
    if isinstance(row.thesis, (int, float)):  # a sweep over a parameter the thesis leaves open
        target = float(row.thesis)
        hits = [x for x, y in m.series if row.tolerance.holds(y, target)]
        best = min(m.series, key=lambda p: abs(p[1] - target))
        ratio = best[1] / target if target else None
        if hits:
            notes.append(f"{s.x} = {', '.join(f'{x:g}' for x in hits)} within tolerance")
            return RowResult(row, best[1], Verdict.UNSTATED, ratio, "; ".join(notes), m.series)
        notes.append(f"no swept {s.x} reaches it (closest {best[1]:.3g} at {s.x} = {best[0]:g})")
        if row.reason:
            notes.append(row.reason)
        return RowResult(row, best[1], row.otherwise, ratio, "; ".join(notes), m.series)
    if isinstance(row.thesis, Mapping) and row.thesis:
        pts = dict(m.series)
        pairs = [(pts[x], t) for x, t in row.thesis.items() if x in pts]
        if not pairs:
            return RowResult(row, m.value, Verdict.NOT_RUN, None, "no point at the thesis's x")
        worst = max(pairs, key=lambda p: abs(p[0] / p[1] - 1) if p[1] else abs(p[0]))
        ratio = worst[0] / worst[1] if worst[1] else None
        if len(pairs) < len(row.thesis):
            notes.append(f"{len(pairs)} of {len(row.thesis)} thesis points run")
        if all(row.tolerance.holds(v, t) for v, t in pairs) and len(pairs) == len(row.thesis):
            return RowResult(row, m.value, Verdict.REPRODUCED, ratio, "; ".join(notes), m.series)
        notes.append(f"worst point ×{ratio:.2f}" if ratio else "")
        # the thesis's curve is a shape to match: the values may differ by one scale factor
        ratios = [v / t for v, t in pairs if t > 0 and v > 0]
        if len(ratios) >= 2 and max(ratios) / min(ratios) > 1 + SHAPE_SPREAD:
            notes.append(
                f"mobopt / thesis runs from ×{min(ratios):.2f} to ×{max(ratios):.2f}: not one "
                "curve up to a scale"
            )
            if row.reason:
                notes.append(row.reason)
            return RowResult(row, m.value, row.otherwise, ratio, "; ".join(notes), m.series)
    if holds is None:
        notes.append("too few points for the trend")
        verdict = Verdict.NOT_RUN
    elif holds:
        verdict = Verdict.SHAPE
        notes.append(f"{s.trend} holds")
    else:
        verdict = row.otherwise
        notes.append(f"{s.trend} does not hold")
        if row.reason:
            notes.append(row.reason)
    return RowResult(row, m.value, verdict, ratio, "; ".join(n for n in notes if n), m.series)
