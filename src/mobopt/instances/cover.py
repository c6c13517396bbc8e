r"""Set cover and max cover on an abstract coverage matrix (problem ids ``set-cover``, ``max-cover``).

The machinery under the drone problems (MinDD is a partial set cover, kDD a max-k-cover with
conflicts), tested on J.E. Beasley's OR-Library set covering instances.

YAML (``docs/contract.md``)::

    problem: set-cover            # or max-cover
    orlib: scp41.txt              # OR-Library file, relative to this YAML ...
    columns:                      # ... or inline columns
      - {id: a, cost: 3.0, rows: [1, 2]}
    rows: [1, 2, 3]               # optional universe (default: rows of the file / of the columns)
    row_weights: [1, 1, 2]        # optional: a list in row order, or a mapping {row id: weight}
    conflicts: [[a, b]]           # optional pairs of column ids that may not both be chosen
    gamma: 0.9                    # set-cover: covered share of the row weight (default 1)
    k: 10                         # max-cover: number of columns

In OR-Library instances rows and columns are numbered from 1 as in the file. A solution is
``{"columns": [ids]}``; the evaluators below (plain numpy) judge it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.lazy import lazy_import
from mobopt.core.results import Evaluation
from mobopt.instances.schema import Fields

sp = lazy_import("scipy.sparse")

__all__ = [
    "OrlibScp",
    "read_orlib_scp",
    "CoverInstance",
    "SetCoverInstance",
    "MaxCoverInstance",
    "evaluate_set_cover",
    "evaluate_max_cover",
    "EVAL_RTOL",
]

#: Relative tolerance (times the total row weight) of the evaluators' coverage target check.
EVAL_RTOL = 1e-6


# --------------------------------------------------------------------------------------------
# OR-Library reader
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class OrlibScp:
    """An OR-Library set covering file: ``coverage[j, i]`` = 1 when column j covers row i (0-based)."""

    n_rows: int
    n_columns: int
    costs: np.ndarray
    coverage: sp.csr_array
    path: str


def read_orlib_scp(path: str | Path, *, field_name: str = "orlib") -> OrlibScp:
    """Read an OR-Library set covering file (``scp41.txt`` format) as a token stream.

    Format: ``m n``, then ``n`` column costs, then for each of the ``m`` rows the number of
    columns covering it followed by their 1-based indices; line breaks carry no meaning.
    Any defect raises :class:`InstanceError` naming the file, the token and its line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise InstanceError(f"OR-Library file not found: {path}", field_name) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InstanceError(
            f"cannot read OR-Library file {path} ({exc.__class__.__name__})", field_name
        ) from None
    matches = list(re.finditer(r"\S+", text))
    tokens = [m.group() for m in matches]

    def where(i: int) -> str:
        if i >= len(matches):
            return f"at the end of the file (after {len(matches)} tokens)"
        line = text.count("\n", 0, matches[i].start()) + 1
        return f"line {line}, token {i + 1} ({tokens[i]!r})"

    def fail(i: int, what: str):
        raise InstanceError(f"{path.name}: {where(i)}: {what}", field_name)

    def integer(i: int, what: str, lo: int, hi: int | None = None) -> int:
        if i >= len(tokens):
            fail(i, f"file ends early; expected {what}")
        try:
            v = int(tokens[i])
        except ValueError:
            fail(i, f"expected an integer ({what})")
        if v < lo or (hi is not None and v > hi):
            fail(i, f"{what} must be in {lo}..{hi if hi is not None else 'inf'}, got {v}")
        return v

    if not tokens:
        raise InstanceError(f"{path.name}: the file is empty", field_name)
    m = integer(0, "number of rows m", 1)
    n = integer(1, "number of columns n", 1)
    if len(tokens) < 2 + n:
        fail(len(tokens), f"file ends early; expected {n} column costs")
    costs = np.empty(n)
    for j in range(n):
        try:
            c = float(tokens[2 + j])
        except ValueError:
            fail(2 + j, f"expected a number (cost of column {j + 1})")
        if not math.isfinite(c) or c < 0:
            fail(2 + j, f"cost of column {j + 1} must be a finite number >= 0")
        costs[j] = c
    pos = 2 + n
    rows_idx: list[np.ndarray] = []
    cols_idx: list[np.ndarray] = []
    for i in range(m):
        cnt = integer(pos, f"number of columns covering row {i + 1}", 0, n)
        pos += 1
        if pos + cnt > len(tokens):
            fail(
                len(tokens),
                f"file ends early in row {i + 1} of {m} (expected {cnt} column indices)",
            )
        seg = tokens[pos : pos + cnt]
        try:
            cols = np.array([int(t) for t in seg], dtype=np.int64)
        except ValueError:
            bad = next(q for q, t in enumerate(seg) if not re.fullmatch(r"[+-]?\d+", t))
            fail(pos + bad, f"expected an integer (a column index of row {i + 1})")
        out = (cols < 1) | (cols > n)
        if out.any():
            q = int(np.flatnonzero(out)[0])
            fail(pos + q, f"column index of row {i + 1} must be in 1..{n}, got {int(cols[q])}")
        rows_idx.append(np.full(cnt, i, dtype=np.int64))
        cols_idx.append(cols - 1)
        pos += cnt
    if pos != len(tokens):
        fail(pos, f"unexpected data after the last of the {m} rows")
    r = np.concatenate(rows_idx) if rows_idx else np.zeros(0, dtype=np.int64)
    c = np.concatenate(cols_idx) if cols_idx else np.zeros(0, dtype=np.int64)
    cov = sp.csr_array((np.ones(r.size), (c, r)), shape=(n, m))
    cov.sum_duplicates()
    cov.data[:] = 1.0
    return OrlibScp(m, n, costs, cov, str(path))


# --------------------------------------------------------------------------------------------
# instances
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False, kw_only=True)
class CoverInstance:
    """Columns (sets) covering weighted rows (elements), with optional column conflicts.

    Attributes
    ----------
    column_ids, row_ids : tuple
        Ids as given (OR-Library: 1..n and 1..m).
    costs : ndarray (n_columns,)
    row_weights : ndarray (n_rows,)
    coverage : csr_array (n_columns, n_rows)
        1 where a column covers a row (the ``coverage`` of :mod:`mobopt.models.coverage`,
        sites = columns, points = rows).
    conflict_pairs : tuple of (int, int)
        Column index pairs that may not both be chosen.
    orlib : str or None
        The OR-Library file as written in the YAML; ``orlib_path`` the resolved path.
    """

    column_ids: tuple
    row_ids: tuple
    costs: np.ndarray
    row_weights: np.ndarray
    coverage: sp.csr_array
    conflict_pairs: tuple = ()
    orlib: str | None = None
    orlib_path: str | None = None
    name: str = "unnamed"

    @cached_property
    def column_index(self) -> dict:
        return {cid: j for j, cid in enumerate(self.column_ids)}

    @cached_property
    def conflicts(self) -> sp.csr_array | None:
        """Symmetric boolean conflict matrix over column indices (None without conflicts)."""
        if not self.conflict_pairs:
            return None
        p = np.asarray(self.conflict_pairs, dtype=np.int64)
        n = len(self.column_ids)
        r = np.concatenate([p[:, 0], p[:, 1]])
        c = np.concatenate([p[:, 1], p[:, 0]])
        m = sp.csr_array((np.ones(r.size, dtype=bool), (r, c)), shape=(n, n))
        m.sum_duplicates()
        return m

    @property
    def n_columns(self) -> int:
        return len(self.column_ids)

    @property
    def n_rows(self) -> int:
        return len(self.row_ids)

    def ids_of(self, indices) -> list:
        return [self.column_ids[int(j)] for j in indices]

    def indices_of(self, ids) -> tuple[list[int], list[str]]:
        """Column indices of ``ids`` and a list of problems (unknown or repeated ids)."""
        out, problems, seen = [], [], set()
        str_index = None
        for cid in ids:
            j = self.column_index.get(cid)
            if j is None:
                if str_index is None:
                    str_index = {str(k): v for k, v in self.column_index.items()}
                j = str_index.get(str(cid))
            if j is None:
                problems.append(f"unknown column id {cid!r}")
                continue
            if j in seen:
                problems.append(f"column {cid!r} listed twice")
                continue
            seen.add(j)
            out.append(j)
        return out, problems


@dataclass(frozen=True, eq=False, kw_only=True)
class SetCoverInstance(CoverInstance):
    """Weighted (partial) set cover: minimise column cost, cover a share ``gamma`` of the row weight."""

    gamma: float = 1.0
    problem: str = field(default="set-cover", init=False)


@dataclass(frozen=True, eq=False, kw_only=True)
class MaxCoverInstance(CoverInstance):
    """Max-k-cover: choose ``k`` columns (costs unused) to maximise the covered row weight."""

    k: int = 1
    problem: str = field(default="max-cover", init=False)


def _read_common(f: Fields, base_dir: Path) -> dict[str, Any]:
    orlib = f.opt("orlib", str, None)
    has_cols = f.has("columns")
    if (orlib is None) == (not has_cols):
        raise f.error(
            "orlib" if orlib is not None else None,
            "give exactly one of 'orlib: FILE' or inline 'columns: [...]'",
        )
    out: dict[str, Any] = {}
    if orlib is not None:
        p = Path(orlib)
        if not p.is_absolute():
            p = Path(base_dir) / p
        data = read_orlib_scp(p)
        column_ids = tuple(range(1, data.n_columns + 1))
        file_rows = tuple(range(1, data.n_rows + 1))
        costs, cov = data.costs, data.coverage
        out.update(orlib=orlib, orlib_path=str(p.resolve()))
        universe = f.opt("rows", list, None)
        if universe is not None:
            raise f.error(
                "rows", "'rows' cannot be combined with 'orlib' (the file fixes the rows)"
            )
        row_ids = file_rows
    else:
        items = f.items("columns")
        if not items:
            raise f.error("columns", "needs at least one column")
        column_ids_l, costs_l, col_rows = [], [], []
        seen: set = set()
        for it in items:
            cid = it.req("id")
            if not isinstance(cid, (int, str)) or isinstance(cid, bool):
                raise it.error("id", f"expected an integer or a string, got {cid!r}")
            if cid in seen:
                raise it.error("id", f"duplicate column id {cid!r}")
            seen.add(cid)
            column_ids_l.append(cid)
            costs_l.append(it.opt("cost", float, 1.0, min=0.0))
            rows = it.req("rows", list)
            for r in rows:
                if not isinstance(r, (int, str)) or isinstance(r, bool):
                    raise it.error("rows", f"row ids must be integers or strings, got {r!r}")
            col_rows.append(list(rows))
            it.done()
        universe = f.opt("rows", list, None)
        if universe is not None:
            row_ids = tuple(universe)
            if len(set(row_ids)) != len(row_ids):
                raise f.error("rows", "row ids must be unique")
        else:
            order: dict = {}
            for rows in col_rows:
                for r in rows:
                    order.setdefault(r, None)
            row_ids = tuple(order)
        rindex = {r: i for i, r in enumerate(row_ids)}
        rr, cc = [], []
        for j, rows in enumerate(col_rows):
            for r in rows:
                if r not in rindex:
                    raise f.error(f"columns[{j}].rows", f"row {r!r} is not in 'rows'")
                rr.append(rindex[r])
                cc.append(j)
        cov = sp.csr_array(
            (np.ones(len(rr)), (np.array(cc, dtype=np.int64), np.array(rr, dtype=np.int64))),
            shape=(len(column_ids_l), len(row_ids)),
        )
        cov.sum_duplicates()
        cov.data[:] = 1.0
        column_ids, costs = tuple(column_ids_l), np.array(costs_l, dtype=float)
    n_rows = len(row_ids)
    weights = np.ones(n_rows)
    rw = f.opt("row_weights", None, None)
    if rw is not None:
        if isinstance(rw, Mapping):
            rindex = {r: i for i, r in enumerate(row_ids)}
            rindex_s = {str(r): i for i, r in enumerate(row_ids)}
            for key, val in rw.items():
                i = rindex.get(key, rindex_s.get(str(key)))
                if i is None:
                    raise f.error(f"row_weights.{key}", "unknown row id")
                weights[i] = _weight(f, f"row_weights.{key}", val)
        elif isinstance(rw, (list, tuple)):
            if len(rw) != n_rows:
                raise f.error(
                    "row_weights", f"expected {n_rows} weights (one per row), got {len(rw)}"
                )
            for i, val in enumerate(rw):
                weights[i] = _weight(f, f"row_weights[{i}]", val)
        else:
            raise f.error(
                "row_weights", "expected a list (one weight per row) or a mapping {row id: weight}"
            )
    pairs = []
    cindex = {cid: j for j, cid in enumerate(column_ids)}
    cindex_s = {str(cid): j for j, cid in enumerate(column_ids)}
    raw_conf = f.opt("conflicts", list, None) or []
    for q, pair in enumerate(raw_conf):
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise f.error(f"conflicts[{q}]", f"expected a pair [id, id], got {pair!r}")
        ij = []
        for cid in pair:
            j = cindex.get(cid, cindex_s.get(str(cid)))
            if j is None:
                raise f.error(f"conflicts[{q}]", f"unknown column id {cid!r}")
            ij.append(j)
        if ij[0] == ij[1]:
            raise f.error(f"conflicts[{q}]", "a column cannot conflict with itself")
        pairs.append((min(ij), max(ij)))
    out.update(
        column_ids=column_ids,
        row_ids=row_ids,
        costs=costs,
        row_weights=weights,
        coverage=cov,
        conflict_pairs=tuple(sorted(set(pairs))),
    )
    return out


def _weight(f: Fields, name: str, val: Any) -> float:
    if (
        isinstance(val, bool)
        or not isinstance(val, (int, float))
        or not math.isfinite(float(val))
        or val < 0
    ):
        raise f.error(name, f"expected a finite number >= 0, got {val!r}")
    return float(val)


def read_set_cover(f: Fields, *, name: str, base_dir: Path) -> SetCoverInstance:
    common = _read_common(f, base_dir)
    gamma = f.opt("gamma", float, 1.0, min=0.0, max=1.0, min_exclusive=True)
    return SetCoverInstance(name=name, gamma=gamma, **common)


def read_max_cover(f: Fields, *, name: str, base_dir: Path) -> MaxCoverInstance:
    common = _read_common(f, base_dir)
    k = f.req("k", int, min=1)
    inst = MaxCoverInstance(name=name, k=k, **common)
    if k > inst.n_columns:
        raise f.error("k", f"k = {k} is larger than the number of columns ({inst.n_columns})")
    return inst


def _common_to_dict(inst: CoverInstance) -> dict[str, Any]:
    doc: dict[str, Any] = {}
    if inst.orlib_path is not None:
        doc["orlib"] = inst.orlib_path
    else:
        cov = inst.coverage
        doc["columns"] = [
            {
                "id": cid,
                "cost": float(inst.costs[j]),
                "rows": [
                    inst.row_ids[i] for i in cov.indices[cov.indptr[j] : cov.indptr[j + 1]].tolist()
                ],
            }
            for j, cid in enumerate(inst.column_ids)
        ]
        covered = np.zeros(inst.n_rows, dtype=bool)
        covered[cov.indices] = True
        if not covered.all():
            doc["rows"] = list(inst.row_ids)
    if not np.all(inst.row_weights == 1.0):
        doc["row_weights"] = [float(x) for x in inst.row_weights]
    if inst.conflict_pairs:
        doc["conflicts"] = [
            [inst.column_ids[a], inst.column_ids[b]] for a, b in inst.conflict_pairs
        ]
    return doc


def write_set_cover(inst: SetCoverInstance) -> dict[str, Any]:
    doc = _common_to_dict(inst)
    if inst.gamma != 1.0:
        doc["gamma"] = inst.gamma
    return doc


def write_max_cover(inst: MaxCoverInstance) -> dict[str, Any]:
    doc = _common_to_dict(inst)
    doc["k"] = inst.k
    return doc


# --------------------------------------------------------------------------------------------
# evaluators (plain numpy)
# --------------------------------------------------------------------------------------------


def _chosen(inst: CoverInstance, solution: Mapping[str, Any]) -> tuple[list[int], list[str]]:
    if not isinstance(solution, Mapping) or "columns" not in solution:
        return [], ["solution has no 'columns' list"]
    ids = solution["columns"]
    if not isinstance(ids, (list, tuple)):
        return [], ["'columns' must be a list of column ids"]
    return inst.indices_of(ids)


def _coverage_metrics(inst: CoverInstance, idx: list[int]) -> tuple[np.ndarray, dict[str, Any]]:
    covered = np.zeros(inst.n_rows, dtype=bool)
    if idx:
        covered[inst.coverage[np.asarray(idx, dtype=np.int64)].indices] = True
    total = float(inst.row_weights.sum())
    cw = float(inst.row_weights[covered].sum())
    return covered, {
        "columns_used": len(idx),
        "covered_weight": cw,
        "covered_share": cw / total if total > 0 else 1.0,
        "uncovered_rows": int(((~covered) & (inst.row_weights > 0)).sum()),
        "total_cost": float(inst.costs[idx].sum()) if idx else 0.0,
    }


def _conflict_violations(inst: CoverInstance, idx: list[int]) -> list[str]:
    if not inst.conflict_pairs or len(idx) < 2:
        return []
    chosen = set(idx)
    return [
        f"columns {inst.column_ids[a]!r} and {inst.column_ids[b]!r} are in conflict"
        for a, b in inst.conflict_pairs
        if a in chosen and b in chosen
    ]


def evaluate_set_cover(inst: SetCoverInstance, solution: Mapping[str, Any]) -> Evaluation:
    """Total cost of the chosen columns; feasible when the rows are covered as required.

    For ``gamma = 1`` every row of positive weight must be covered; otherwise the covered row
    weight must reach ``gamma`` times the total (relative tolerance :data:`EVAL_RTOL`). Chosen
    columns must not conflict; ids must exist and appear once.
    """
    idx, problems = _chosen(inst, solution)
    covered, metrics = _coverage_metrics(inst, idx)
    violations = list(problems)
    total = float(inst.row_weights.sum())
    if inst.gamma >= 1.0:
        missing = np.flatnonzero((~covered) & (inst.row_weights > 0))
        if missing.size:
            violations.append(
                f"{missing.size} rows uncovered (first: row {inst.row_ids[int(missing[0])]!r})"
            )
    elif metrics["covered_weight"] < inst.gamma * total - EVAL_RTOL * max(total, 1.0):
        violations.append(f"covered share {metrics['covered_share']:.6g} < gamma {inst.gamma:.6g}")
    violations += _conflict_violations(inst, idx)
    return Evaluation(not violations, metrics["total_cost"], tuple(violations), metrics)


def evaluate_max_cover(inst: MaxCoverInstance, solution: Mapping[str, Any]) -> Evaluation:
    """Covered row weight of the chosen columns; feasible with at most ``k`` conflict-free columns."""
    idx, problems = _chosen(inst, solution)
    covered, metrics = _coverage_metrics(inst, idx)
    violations = list(problems)
    if len(idx) > inst.k:
        violations.append(f"{len(idx)} columns chosen, k = {inst.k}")
    violations += _conflict_violations(inst, idx)
    return Evaluation(not violations, metrics["covered_weight"], tuple(violations), metrics)


def summarize_cover(inst: CoverInstance) -> str:
    cov = inst.coverage
    sizes = np.diff(cov.indptr)
    dens = cov.nnz / max(inst.n_rows * inst.n_columns, 1)
    src = f"OR-Library file {inst.orlib}" if inst.orlib else "inline columns"
    lines = [
        f"source: {src}",
        f"rows: {inst.n_rows}  columns: {inst.n_columns}  nonzeros: {cov.nnz}  density: {dens:.2%}",
        f"column size: {sizes.min() if sizes.size else 0}..{sizes.max() if sizes.size else 0}  "
        f"cost: {inst.costs.min():.6g}..{inst.costs.max():.6g}  "
        f"row weight total: {inst.row_weights.sum():.6g}",
    ]
    if inst.conflict_pairs:
        lines.append(f"conflicting column pairs: {len(inst.conflict_pairs)}")
    if isinstance(inst, SetCoverInstance):
        lines.append(
            f"gamma: {inst.gamma:g}"
            + ("  (full cover)" if inst.gamma >= 1 else "  (partial cover)")
        )
    else:
        lines.append(f"k: {inst.k}")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# generators
# --------------------------------------------------------------------------------------------


def _random_columns(
    rng: np.random.Generator, rows: int, columns: int, density: float
) -> list[list[int]]:
    """Random 0/1 matrix in the Beasley style: every row and every column has at least one entry."""
    mat = rng.random((columns, rows)) < density
    for i in np.flatnonzero(~mat.any(axis=0)):
        mat[rng.integers(columns), i] = True
    for j in np.flatnonzero(~mat.any(axis=1)):
        mat[j, rng.integers(rows)] = True
    return [(np.flatnonzero(mat[j]) + 1).tolist() for j in range(columns)]


def generate_set_cover(
    seed: int = 0,
    rows: int = 50,
    columns: int = 200,
    density: float = 0.05,
    cost_min: int = 1,
    cost_max: int = 100,
    gamma: float = 1.0,
    name: str | None = None,
) -> dict:
    """Random set cover: each entry present with probability ``density``; integer costs."""
    if rows < 1 or columns < 1 or not (0 < density <= 1) or cost_min > cost_max:
        raise InstanceError(
            "need rows, columns >= 1, 0 < density <= 1 and cost_min <= cost_max", "generate"
        )
    rng = np.random.default_rng(seed)
    cols = _random_columns(rng, int(rows), int(columns), float(density))
    costs = rng.integers(int(cost_min), int(cost_max) + 1, size=int(columns))
    doc: dict[str, Any] = {
        "problem": "set-cover",
        "name": name or f"set-cover-r{rows}-c{columns}-s{seed}",
        "seed": seed,
        "columns": [{"id": j + 1, "cost": int(costs[j]), "rows": r} for j, r in enumerate(cols)],
        "rows": list(range(1, int(rows) + 1)),
    }
    if gamma != 1.0:
        doc["gamma"] = float(gamma)
    return doc


def generate_max_cover(
    seed: int = 0,
    family: str = "random",
    rows: int = 100,
    columns: int = 60,
    density: float = 0.05,
    k: int = 5,
    weights: str = "random",
    conflict_density: float = 0.0,
    epsilon: float = 0.01,
    name: str | None = None,
) -> dict:
    """Random max-k-cover, optionally with random conflicts; or the greedy trap.

    ``family="trap"``: a hub column covering one row of weight 1 conflicts with ``k`` mutually
    compatible columns each covering its own row of weight ``1 - epsilon`` (plus ``columns``
    padding columns covering nothing). Greedy takes the hub and is stuck at 1; the optimum is
    ``k (1 - epsilon)``: the ratio tends to 1/k.
    """
    rng = np.random.default_rng(seed)
    if family == "trap":
        if k < 2 or not (0 < epsilon < 1):
            raise InstanceError("trap needs k >= 2 and 0 < epsilon < 1", "generate")
        cols = [{"id": "hub", "cost": 1.0, "rows": ["h"]}]
        cols += [{"id": f"leaf{i + 1}", "cost": 1.0, "rows": [f"l{i + 1}"]} for i in range(int(k))]
        weights_doc = {"h": 1.0, **{f"l{i + 1}": 1.0 - float(epsilon) for i in range(int(k))}}
        return {
            "problem": "max-cover",
            "name": name or f"max-cover-trap-k{k}",
            "seed": seed,
            "k": int(k),
            "columns": cols,
            "row_weights": weights_doc,
            "conflicts": [["hub", f"leaf{i + 1}"] for i in range(int(k))],
        }
    if family != "random":
        raise InstanceError(f"family must be 'random' or 'trap', got {family!r}", "generate")
    if rows < 1 or columns < 1 or not (0 < density <= 1) or k < 1:
        raise InstanceError("need rows, columns, k >= 1 and 0 < density <= 1", "generate")
    cols = _random_columns(rng, int(rows), int(columns), float(density))
    doc: dict[str, Any] = {
        "problem": "max-cover",
        "name": name or f"max-cover-r{rows}-c{columns}-k{k}-s{seed}",
        "seed": seed,
        "k": int(k),
        "columns": [{"id": j + 1, "rows": r} for j, r in enumerate(cols)],
        "rows": list(range(1, int(rows) + 1)),
    }
    if weights == "random":
        doc["row_weights"] = [round(float(x), 3) for x in rng.uniform(0.0, 10.0, int(rows))]
    elif weights != "unit":
        raise InstanceError(f"weights must be 'random' or 'unit', got {weights!r}", "generate")
    if conflict_density > 0:
        iu, ju = np.triu_indices(int(columns), 1)
        pick = rng.random(iu.size) < float(conflict_density)
        doc["conflicts"] = [[int(a) + 1, int(b) + 1] for a, b in zip(iu[pick], ju[pick])]
    return doc
