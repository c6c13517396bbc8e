"""The model build: matrix forms for highspy, the Pyomo start, the HiGHS runners (:mod:`mobopt.solvers.coverage`)."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mobopt.core.lazy import lazy_import
from mobopt.core.results import Status, Stop
from mobopt.instances.coverage_data import CoverageData
from mobopt.models.matrix import highs_lp
from mobopt.solvers.coverage.greedy import submodular_bound

sp = lazy_import("scipy.sparse")

# --------------------------------------------------------------------------------------------
# matrix form (highspy)
# --------------------------------------------------------------------------------------------


@dataclass
class _MatrixModel:
    lp: Any
    n_sites: int
    points: np.ndarray  # point index of each y column
    row_blocks: dict[str, tuple[int, int]]  # name -> (first row, end row)
    nnz: int


def _stack_rows(blocks: list[sp.csr_array], n_cols: int) -> sp.csc_array:
    blocks = [b for b in blocks if b.shape[0]]
    if not blocks:
        return sp.csc_array((0, n_cols))
    return sp.csc_array(sp.vstack(blocks, format="csr"))


def _stack_blocks(blocks: list[tuple[str, sp.csr_array]], n_cols: int):
    """The named row blocks stacked in order: the matrix and each block's (first row, end row)."""
    starts, r = {}, 0
    for name, b in blocks:
        starts[name] = (r, r + b.shape[0])
        r += b.shape[0]
    return _stack_rows([b for _, b in blocks], n_cols), starts


def _y_cover_block(data: CoverageData, points: np.ndarray, n: int) -> sp.csr_array:
    """Rows ``y_w - sum_{v in N(w)} z_v <= 0`` for the points ``points`` (columns: the n sites,
    then one y per point)."""
    if not points.size:
        return sp.csr_array((0, n))
    t = data.sites_of_point[points]
    return sp.csr_array(sp.hstack([-t, sp.eye_array(points.size, format="csr")], format="csr"))


def _conflict_block(data: CoverageData, pairs: np.ndarray, n_cols: int) -> sp.csr_array:
    n = pairs.shape[0]
    rows = np.repeat(np.arange(n), 2)
    return sp.csr_array((np.ones(2 * n), (rows, pairs.reshape(-1))), shape=(n, n_cols))


def _pad(block: sp.csr_array, n_cols: int) -> sp.csr_array:
    block = sp.csr_array(block, dtype=float)
    return sp.csr_array((block.data, block.indices, block.indptr), shape=(block.shape[0], n_cols))


def _highs_lp(
    a: sp.csc_array,
    cost,
    lower,
    upper,
    row_lower,
    row_upper,
    integer_cols: int | None,
    maximize: bool,
):
    return highs_lp(
        a, cost, lower, upper, row_lower, row_upper, integer=integer_cols, maximize=maximize
    )


def _matrix_max_cover(
    data: CoverageData,
    k: int,
    *,
    objective: str,
    exactly_k: bool,
    prune_conflicts: bool,
    integer: bool = True,
) -> _MatrixModel:
    inf = math.inf
    n = data.n_sites
    if objective == "coverage":
        points = np.flatnonzero((data.weights > 0) & data.coverable)
    else:
        points = np.zeros(0, dtype=np.int64)
    n_y = points.size
    n_cols = n + n_y
    cover = _pad(_y_cover_block(data, points, n), n_cols)
    budget = _pad(sp.csr_array(data.eligible.astype(float)[None, :]), n_cols)
    pairs = data.conflict_pairs(prune_with_cliques=prune_conflicts)
    conflict = _conflict_block(data, pairs, n_cols)
    clique = _pad(data.clique_rows(), n_cols)
    a, starts = _stack_blocks(
        [("cover", cover), ("budget", budget), ("conflict", conflict), ("clique", clique)], n_cols
    )
    row_lower = np.concatenate(
        [
            np.full(n_y, -inf),
            [float(k) if exactly_k else -inf],
            np.full(conflict.shape[0] + clique.shape[0], -inf),
        ]
    )
    row_upper = np.concatenate(
        [np.zeros(n_y), [float(k)], np.ones(conflict.shape[0] + clique.shape[0])]
    )
    if objective == "coverage":
        cost = np.concatenate([np.zeros(n), data.weights[points]])
    else:
        cost = np.concatenate([data.site_weight, np.zeros(n_y)])
    lower = np.zeros(n_cols)
    upper = np.concatenate([data.eligible.astype(float), np.ones(n_y)])
    lp = _highs_lp(
        a, cost, lower, upper, row_lower, row_upper, n if integer else None, maximize=True
    )
    return _MatrixModel(lp, n, points, starts, int(a.nnz))


def _matrix_partial_cover(
    data: CoverageData, gamma: float, *, prune_conflicts: bool
) -> _MatrixModel:
    inf = math.inf
    n = data.n_sites
    positive = data.weights > 0
    pairs = data.conflict_pairs(prune_with_cliques=prune_conflicts)
    if gamma >= 1.0:
        points = np.zeros(0, dtype=np.int64)
        n_cols = n
        rows = np.flatnonzero(positive)
        cover = sp.csr_array(data.sites_of_point[rows]) if rows.size else sp.csr_array((0, n))
        cover_lo, cover_hi = np.ones(rows.size), np.full(rows.size, inf)
        target = sp.csr_array((0, n_cols))
        target_lo = target_hi = np.zeros(0)
    else:
        points = np.flatnonzero(positive & data.coverable)
        n_y = points.size
        n_cols = n + n_y
        cover = _y_cover_block(data, points, n)
        cover_lo, cover_hi = np.full(n_y, -inf), np.zeros(n_y)
        target = sp.csr_array(np.concatenate([np.zeros(n), data.weights[points]])[None, :])
        target_lo, target_hi = np.array([gamma * float(data.weights.sum())]), np.array([inf])
    conflict = _conflict_block(data, pairs, n_cols)
    clique = _pad(data.clique_rows(), n_cols)
    cover = _pad(cover, n_cols)
    a, starts = _stack_blocks(
        [("cover", cover), ("target", target), ("conflict", conflict), ("clique", clique)], n_cols
    )
    m_site = conflict.shape[0] + clique.shape[0]
    row_lower = np.concatenate([cover_lo, target_lo, np.full(m_site, -inf)])
    row_upper = np.concatenate([cover_hi, target_hi, np.ones(m_site)])
    cost = np.concatenate([data.costs * data.eligible, np.zeros(n_cols - n)])
    upper = np.concatenate([data.eligible.astype(float), np.ones(n_cols - n)])
    lp = _highs_lp(a, cost, np.zeros(n_cols), upper, row_lower, row_upper, n, maximize=False)
    return _MatrixModel(lp, n, points, starts, int(a.nnz))


def _model_nnz(data: CoverageData, *, with_y: bool) -> int:
    t = data.sites_of_point
    nnz = int(t.nnz) + (int(data.n_points) if with_y else 0)
    if data.conflicts is not None:
        nnz += int(data.conflicts.nnz)  # 2 per pair, symmetric storage counts each pair twice
    if data.cliques is not None:
        nnz += int(data.cliques.nnz)
    return nnz


def _run_highspy(
    mm: _MatrixModel,
    *,
    time_limit,
    mip_gap,
    threads,
    seed,
    start: np.ndarray | None,
    options: Mapping[str, Any],
):
    """Solve a matrix model through :func:`mobopt.solvers.highs.solve_matrix`; return (status,
    stop, x or None, bound, message, options, version, run time)."""
    from mobopt.solvers.highs import solve_matrix

    run = solve_matrix(
        mm.lp,
        time_limit=time_limit,
        mip_gap=mip_gap,
        threads=threads,
        seed=seed,
        start=start,
        solver_options=options,
    )
    return (
        run.status,
        run.stop,
        run.x,
        run.bound,
        run.message,
        run.options,
        run.version,
        run.run_time,
    )


def _finish(
    status: Status,
    stop: Stop,
    sites: list[int] | None,
    objective: float | None,
    bound: float | None,
    sense: str,
) -> tuple[Status, float | None]:
    """Close the status against the recomputed objective (the closed-gap rule of solvers.highs)."""
    from mobopt.solvers.highs import close_gap

    if sites is None:
        return status, bound
    return close_gap(status, objective, bound, sense)


def _pyomo_start(m, data: CoverageData, sites: list[int]):
    from pyomo.common.collections import ComponentMap

    ws = ComponentMap()
    for v in sites:
        if 0 <= v < data.n_sites and data.eligible[v]:
            ws[m.z[v]] = 1.0
    cov = data.covered([v for v in sites if 0 <= v < data.n_sites])
    for w in m.W:
        if cov[w]:
            ws[m.y[w]] = 1.0
    return ws


def _matrix_start(mm: _MatrixModel, data: CoverageData, start_sites) -> np.ndarray | None:
    """Column values of a site set in a matrix model: z for the sites, y for the points they cover."""
    if start_sites is None:
        return None
    start = np.zeros(mm.lp.num_col_)
    start[start_sites] = 1.0
    if mm.points.size:
        start[data.n_sites :] = data.covered(start_sites)[mm.points]
    return start


def _run_pyomo(
    m,
    data: CoverageData,
    start_sites,
    t_build: float,
    *,
    time_limit,
    mip_gap,
    threads,
    seed,
    options,
):
    """Solve a built Pyomo coverage model (the time limit net of the build since ``t_build``)."""
    from mobopt.solvers.highs import solve_with_highs

    ws = _pyomo_start(m, data, start_sites) if start_sites is not None else None
    build = time.perf_counter() - t_build
    out = solve_with_highs(
        m,
        time_limit=None if time_limit is None else max(time_limit - build, 1e-3),
        mip_gap=mip_gap,
        threads=threads,
        seed=seed,
        warm_start=ws,
        solver_options=options,
    )
    run_time = float(out.highs.getRunTime()) if out.highs is not None else 0.0
    sites = None
    if out.has_solution and out.status in (Status.OPTIMAL, Status.FEASIBLE):
        sites = [v for v in range(data.n_sites) if (m.z[v].value or 0.0) > 0.5]
    return (
        out.status,
        out.stop,
        out.bound,
        out.message,
        out.options,
        out.solver_version,
        run_time,
        sites,
        build,
    )


def _choose_backend(backend: str, nnz: int) -> str:
    if backend not in ("auto", "pyomo", "highspy"):
        raise ValueError(f"backend must be 'auto', 'pyomo' or 'highspy', not {backend!r}")
    return "highspy" if backend == "auto" else backend


def _combinatorial_bound(data: CoverageData, k: int, objective: str, sites: Sequence[int]) -> float:
    if objective == "coverage":
        return submodular_bound(
            data,
            data.weights,
            [v for v in sites if 0 <= v < data.n_sites],
            k,
            eligible=data.eligible,
        )
    bw = np.sort(data.site_weight)[::-1]
    return float(bw[: max(int(k), 0)].sum())


def _max_cover_value(data: CoverageData, sites: list[int], objective: str) -> float:
    if objective == "thesis-literal":
        return float(data.site_weight[sites].sum()) if sites else 0.0
    return data.covered_weight(sites)
