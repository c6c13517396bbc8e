"""Exact solves: Lagrangian site fixing, max cover and partial cover through HiGHS, the LP bound (:mod:`mobopt.solvers.coverage`)."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mobopt.core.lazy import lazy_import
from mobopt.core.results import Status, Stop
from mobopt.instances.coverage_data import TARGET_RTOL, CoverageData, coverage_data
from mobopt.solvers.coverage.build import (
    _choose_backend,
    _combinatorial_bound,
    _finish,
    _matrix_max_cover,
    _matrix_partial_cover,
    _matrix_start,
    _max_cover_value,
    _model_nnz,
    _run_highspy,
    _run_pyomo,
)
from mobopt.solvers.coverage.common import (
    MAX_COVER_DEFAULT_OPTIONS,
    MAX_COVER_REDUCED_OPTIONS,
    CoverOutcome,
    _closed,
)
from mobopt.solvers.coverage.greedy import greedy_max_cover, greedy_partial_cover
from mobopt.solvers.coverage.lagrangian import (
    LagrangianBound,
    decomposed_bound,
    lagrangian_bound,
)
from mobopt.solvers.coverage.local_search import swap_local_search

sp = lazy_import("scipy.sparse")

#: The exact max cover runs :func:`decomposed_bound` before the subgradient from this many sites,
DECOMPOSE_MIN_SITES = 20_000
#: ... and fixes sites by its site bounds alone (no global subgradient) when they keep at most
#: this share of the eligible sites.
DECOMPOSE_KEEP_SHARE = 0.05
#: ... and only with at least this many seconds of the time limit left (its setup, the
#: components and their rows, is not interrupted: a few tenths of a second at 90,000 sites).
DECOMPOSE_MIN_SECONDS = 1.0


def _restrict(data: CoverageData, kept: np.ndarray) -> tuple[CoverageData, np.ndarray]:
    """The max-cover data on the ``kept`` sites and the points they cover (and that point map)."""
    rows = sp.csr_array(data.coverage[kept])
    pts = np.flatnonzero(np.diff(sp.csc_array(rows).indptr) > 0)
    sub = sp.csr_array(rows[:, pts])
    conf = None if data.conflicts is None else sp.csr_array(data.conflicts[kept][:, kept])
    cl = None
    if data.cliques is not None:
        cl = sp.csr_array(data.cliques[:, kept])
        cl = sp.csr_array(cl[np.flatnonzero(np.diff(cl.indptr) >= 2)])
    return CoverageData(
        sub, data.weights[pts], np.ones(kept.size, dtype=bool), data.costs[kept], conf, cl
    ), pts


def _guided_greedy(
    data: CoverageData, k: int, site_bound: np.ndarray, widths=(2, 4, 8)
) -> list[list[int]]:
    """Greedy placements restricted to the ``width * k`` sites of largest Lagrangian bound.

    The multipliers point at the sites worth having; greedy on those alone (conflicts and
    eligibility respected) is a cheap incumbent heuristic that the full greedy's myopia misses.
    """
    order = np.argsort(-site_bound, kind="stable")
    order = order[np.isfinite(site_bound[order])]
    out = []
    for width in widths:
        cand = np.sort(order[: min(order.size, width * k)])
        if cand.size < k and out:
            break
        sub = CoverageData(
            data.coverage[cand],
            data.weights,
            np.ones(cand.size, dtype=bool),
            np.ones(cand.size),
            None if data.conflicts is None else sp.csr_array(data.conflicts[cand][:, cand]),
            None,
        )
        picked, _ = greedy_max_cover(sub, sub.weights, k, lazy=True)
        out.append([int(cand[i]) for i in picked])
    return out


def _start_outcome(
    data: CoverageData,
    k: int,
    start_sites: Sequence[int] | None,
    objective: str,
    exactly_k: bool,
    t0: float,
    params: dict,
    reason: str,
    bound: float | None = None,
) -> CoverOutcome:
    """The time limit ran out before the MIP could run: the start placement (when feasible) and
    a bound that is always valid (the submodular / top-k bound, or ``bound`` when tighter)."""
    from mobopt import __version__

    sites = sorted({int(v) for v in (start_sites or []) if 0 <= int(v) < data.n_sites})
    ok = (
        start_sites is not None
        and len(sites) <= k
        and (not exactly_k or len(sites) == k)
        and bool(data.eligible[sites].all() if sites else True)
        and not (sites and data.conflicts is not None and data.conflicts[sites][:, sites].nnz > 0)
    )
    alt = _combinatorial_bound(data, k, objective, sites if ok else [])
    bound = alt if bound is None else min(bound, alt)
    value = _max_cover_value(data, sites, objective) if ok else None
    params = {
        **params,
        "bound_source": params.get(
            "bound_source", "submodular" if objective == "coverage" else "top-k site weights"
        ),
        "mip": "skipped (time limit)",
    }
    return CoverOutcome(
        Status.FEASIBLE if ok else Status.NO_SOLUTION,
        Stop.TIME_LIMIT,
        sites if ok else [],
        value,
        bound,
        time.perf_counter() - t0,
        "mobopt",
        __version__,
        reason,
        params,
        0.0,
        "none",
    )


def _reduced_max_cover(
    data: CoverageData,
    k: int,
    start_sites: list[int],
    *,
    exactly_k: bool,
    iterations: int,
    t0: float,
    solve_kw: dict,
) -> CoverOutcome | None:
    r"""Max cover (coverage objective) after Lagrangian site fixing; None when it does not apply.

    1. incumbent: ``start_sites`` improved by :func:`swap_local_search`, value :math:`LB`;
    2. :func:`lagrangian_bound` seeded by it gives :math:`L` and the site bounds :math:`U_v`
       (and may find a better incumbent on the way; greedy restricted to the sites of largest
       :math:`U_v`, then local search, tries for more, see :func:`_guided_greedy`); when
       :math:`L` already meets :math:`LB` the
       incumbent is optimal without a MIP. With a time limit the local searches and the
       subgradient each take a share of the time left, and the MIP what remains;
    3. every site with :math:`U_v < LB` is left out (no placement using it beats the incumbent)
       and the model is solved on the kept sites and the points they cover, warm-started from
       the incumbent.

    The answer is the better of step 3's solution and the incumbent; its bound is
    :math:`\min\bigl(L,\ \max(\text{step-3 bound},\ \max_{v\ \text{left out}} U_v)\bigr)`, so
    ``optimal`` is reported only with a proven gap, as everywhere else.
    """
    incumbent = [v for v in start_sites if 0 <= v < data.n_sites and data.eligible[v]]
    clash = (
        bool(incumbent)
        and data.conflicts is not None
        and data.conflicts[incumbent][:, incumbent].nnz > 0
    )
    if clash or len(incumbent) > k or (exactly_k and len(incumbent) != k):
        return None  # the incumbent must be feasible for its value to justify the fixing
    time_limit = solve_kw.pop("time_limit")

    def share(part: float) -> float | None:
        return (
            None if time_limit is None else max(time_limit - (time.perf_counter() - t0), 0.0) * part
        )

    tl = time.perf_counter()
    incumbent, lb, swaps = swap_local_search(
        data,
        data.weights,
        incumbent,
        conflicts=data.conflicts,
        eligible=data.eligible,
        time_budget=share(0.25),
    )
    t_ls = time.perf_counter() - tl
    dec_bound, dec_info = math.inf, {}
    left = share(1.0)
    if data.n_sites >= DECOMPOSE_MIN_SITES and (left is None or left >= DECOMPOSE_MIN_SECONDS):
        # large instances: the budget-decomposed bound first (a quarter of the time left); its
        # heuristic often finds a better incumbent, which the subgradient then aims at
        dec = decomposed_bound(
            data,
            data.weights,
            k,
            incumbent,
            eligible=data.eligible,
            conflicts=data.conflicts,
            cliques=data.cliques,
            time_budget=share(0.25),
        )
        dec_bound = dec.bound
        dec_info = dict(
            decomposed_bound=dec.bound,
            decomposed_s=round(dec.seconds, 6),
            decomposed_iterations=dec.iterations,
        )
        if dec.value > lb and (not exactly_k or len(dec.placement) == k):
            tl = time.perf_counter()
            found, value, more = swap_local_search(
                data,
                data.weights,
                dec.placement,
                conflicts=data.conflicts,
                eligible=data.eligible,
                time_budget=share(0.25),
            )
            t_ls += time.perf_counter() - tl
            if value > lb:
                incumbent, lb, swaps = found, value, swaps + more
        if _closed(lb, max(dec_bound, lb)):
            from mobopt import __version__

            info = dict(
                reduction="lagrangian",
                incumbent_value=lb,
                local_search_swaps=swaps,
                local_search_s=round(t_ls, 6),
                lagrangian_iterations=0,
                kept_sites=0,
                kept_points=0,
                eligible_sites=int(data.eligible.sum()),
                **dec_info,
            )
            return CoverOutcome(
                Status.OPTIMAL,
                Stop.CONVERGED,
                sorted(incumbent),
                lb,
                max(dec_bound, lb),
                time.perf_counter() - t0,
                "mobopt",
                __version__,
                "optimal: the decomposed Lagrangian bound meets the incumbent",
                info,
                0.0,
                "lagrangian",
            )
    lag = None
    if dec_info:
        slack = 1e-9 * max(1.0, abs(lb))
        few = int((data.eligible & (dec.site_bound >= lb - slack)).sum())
        if few <= DECOMPOSE_KEEP_SHARE * int(data.eligible.sum()):
            # its site bounds already leave out all but a few sites: fix with them, no global
            # subgradient (which costs far more on these sizes)
            lag = LagrangianBound(
                dec.bound,
                dec.bound,
                np.zeros(0),
                np.zeros(0),
                dec.site_bound,
                [int(v) for v in incumbent],
                lb,
                0,
                dec.seconds,
            )
    # with a time limit: a quarter of it for the local search, then half of what is left for the
    # subgradient (and a quarter for the second local search); the MIP gets the rest
    if lag is None:
        lag = lagrangian_bound(
            data,
            data.weights,
            k,
            incumbent,
            eligible=data.eligible,
            conflicts=data.conflicts,
            cliques=data.cliques,
            lower=lb,
            iterations=iterations,
            primal=True,
            time_budget=share(0.5),
        )
    lag_bound = min(lag.bound, dec_bound)
    tl = time.perf_counter()
    starts = [lag.sites] if lag.value > lb else []
    if not _closed(max(lb, lag.value), lag_bound):
        starts += _guided_greedy(data, k, lag.site_bound)
    for trial in starts:
        if exactly_k and len(trial) != k:
            continue
        found, value, more = swap_local_search(
            data,
            data.weights,
            trial,
            conflicts=data.conflicts,
            eligible=data.eligible,
            time_budget=share(0.25),
        )
        if value > lb:
            incumbent, lb, swaps = found, value, swaps + more
    t_ls += time.perf_counter() - tl
    slack = 1e-9 * max(1.0, abs(lb))
    keep = data.eligible & (lag.site_bound >= lb - slack)
    kept = np.flatnonzero(keep)
    left_out = data.eligible & ~keep
    out_bound = float(lag.site_bound[left_out].max()) if left_out.any() else -np.inf
    info = dict(
        reduction="lagrangian",
        incumbent_value=lb,
        local_search_swaps=swaps,
        local_search_s=round(t_ls, 6),
        lagrangian_bound=lag_bound,
        submodular_bound=lag.start,
        lagrangian_iterations=lag.iterations,
        lagrangian_s=round(lag.seconds, 6),
        kept_sites=int(kept.size),
        eligible_sites=int(data.eligible.sum()),
        **dec_info,
    )
    if (
        time_limit is not None
        and time.perf_counter() - t0 >= time_limit
        and not _closed(lb, lag_bound)
    ):
        info.update(kept_points=0)
        return _start_outcome(
            data,
            k,
            incumbent,
            "coverage",
            exactly_k,
            t0,
            info,
            "time limit reached before the MIP: local-search incumbent, Lagrangian bound",
            bound=max(lag_bound, lb),
        )
    if _closed(lb, lag_bound):
        info.update(kept_points=0)
        from mobopt import __version__

        return CoverOutcome(
            Status.OPTIMAL,
            Stop.CONVERGED,
            sorted(incumbent),
            lb,
            max(lag_bound, lb),
            time.perf_counter() - t0,
            "mobopt",
            __version__,
            "optimal: the Lagrangian bound meets the incumbent",
            info,
            0.0,
            "lagrangian",
        )
    sub, pts = _restrict(data, kept)
    info.update(kept_points=int(pts.size), kept_nnz=int(sub.coverage.nnz))
    where = -np.ones(data.n_sites, dtype=np.int64)
    where[kept] = np.arange(kept.size)
    start = sorted(int(where[v]) for v in incumbent if where[v] >= 0)
    left = None if time_limit is None else max(time_limit - (time.perf_counter() - t0), 1e-3)
    solve_kw["solver_options"] = {
        **MAX_COVER_REDUCED_OPTIONS,
        **(solve_kw.get("solver_options") or {}),
    }
    res = solve_max_cover(
        sub,
        sub.weights,
        k,
        exactly_k=exactly_k,
        time_limit=left,
        warm_start=start,
        reduction="none",
        **solve_kw,
    )
    sites = [int(kept[v]) for v in res.sites] if res.has_solution else []
    value = data.covered_weight(sites) if sites or res.has_solution else None
    if value is not None and value >= lb:
        best_sites, best = sorted(sites), value
    else:
        best_sites, best = sorted(incumbent), lb
    if res.status == Status.INFEASIBLE:
        inner = -np.inf  # no placement on the kept sites: every other one is worth < LB
    else:
        inner = res.bound if res.bound is not None else np.inf
    bound = min(lag_bound, max(inner, out_bound, best))
    proven = res.status in (Status.OPTIMAL, Status.INFEASIBLE)
    if proven and _closed(best, bound):
        status, stop = Status.OPTIMAL, Stop.CONVERGED
    else:
        status, stop = Status.FEASIBLE, (res.stop if not proven else Stop.CONVERGED)
    params = dict(res.params)
    params.update(info)
    msg = f"{res.message}; Lagrangian fixing kept {kept.size} of {int(data.eligible.sum())} sites"
    return CoverOutcome(
        status,
        stop,
        best_sites,
        best,
        bound,
        time.perf_counter() - t0,
        res.solver,
        res.solver_version,
        msg,
        params,
        res.build_time,
        res.backend,
        res.highs_time,
    )


def solve_max_cover(
    coverage,
    weights,
    k: int,
    *,
    conflicts=None,
    cliques=None,
    eligible=None,
    objective: str = "coverage",
    exactly_k: bool = False,
    time_limit: float | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    seed: int | None = None,
    warm_start: Sequence[int] | None = None,
    backend: str = "auto",
    solver_options: Mapping[str, Any] | None = None,
    greedy_start: bool = True,
    prune_conflicts: bool = True,
    reduction: str = "auto",
    reduction_iterations: int = 1000,
) -> CoverOutcome:
    r"""Solve max cover (model :func:`mobopt.models.coverage.build_max_cover`) with HiGHS.

    Parameters
    ----------
    coverage, weights, k, conflicts, cliques, eligible, objective, exactly_k
        As in :func:`~mobopt.models.coverage.build_max_cover`.
    time_limit : float, optional
        Seconds for HiGHS; on expiry the incumbent and the bound come back
        (``FEASIBLE``/``TIME_LIMIT``, or ``NO_SOLUTION`` without an incumbent).
    mip_gap, threads, seed
        HiGHS relative gap (default 1e-6), threads, random seed.
    warm_start : list of int, optional
        Sites of a starting placement. Default: the (lazy, corrected) greedy placement when
        ``greedy_start``; HiGHS drops a start that is infeasible.
    backend : {"auto", "pyomo", "highspy"}
        See the module docstring (``auto`` is the highspy path).
    solver_options : mapping, optional
        Raw HiGHS options; they override :data:`MAX_COVER_DEFAULT_OPTIONS`
        (``mip_lp_solver="ipm"``: an interior-point root LP, much faster on these
        degenerate covering LPs; ``{"mip_lp_solver": "choose"}`` restores HiGHS's default).
    reduction : {"auto", "lagrangian", "none"}
        ``"lagrangian"`` (what ``"auto"`` means for the coverage objective): improve the start
        by :func:`swap_local_search`, bound it by :func:`lagrangian_bound`
        (``reduction_iterations`` steps), leave out every site whose Lagrangian bound
        :math:`U_v` is below the incumbent, and solve the model on the kept sites only (see
        :func:`_reduced_max_cover`; the optimum and the proof are those of the full model).
        ``"none"`` hands the full model to HiGHS. The thesis-literal objective is never reduced.

    Returns
    -------
    CoverOutcome
        Never raises for a non-optimal end. ``objective`` is recomputed from the chosen sites.
        With ``exactly_k`` and too few compatible eligible sites the status is ``INFEASIBLE``.
        When the run stops early, ``bound`` is the smaller of HiGHS's dual bound and the
        :func:`submodular_bound` of the incumbent (always valid), so a bound is present even if
        HiGHS stopped before its root LP (``params["bound_source"]`` says which one).
    """
    from mobopt.models.coverage import max_cover_args

    t0 = time.perf_counter()
    k = max_cover_args(objective, k)
    data = coverage_data(coverage, weights, conflicts=conflicts, cliques=cliques, eligible=eligible)
    options = dict(MAX_COVER_DEFAULT_OPTIONS)
    options.update(solver_options or {})
    chosen = _choose_backend(backend, _model_nnz(data, with_y=objective == "coverage"))
    start_sites: list[int] | None = None
    if warm_start is not None:
        start_sites = sorted({int(v) for v in warm_start})
    elif greedy_start:
        start_sites, _ = greedy_max_cover(
            data, data.weights, k, conflicts=data.conflicts, eligible=data.eligible, lazy=True
        )
    if reduction not in ("auto", "lagrangian", "none"):
        raise ValueError(f"reduction must be 'auto', 'lagrangian' or 'none', not {reduction!r}")

    def expired() -> bool:  # the time limit covers the start, the reduction and the model build
        return time_limit is not None and time.perf_counter() - t0 >= time_limit

    base = dict(
        backend=chosen,
        k=k,
        objective=objective,
        exactly_k=exactly_k,
        time_limit=time_limit,
        reduction="none",
        warm_start_sites=len(start_sites) if start_sites is not None else None,
    )
    if reduction != "none" and objective == "coverage" and start_sites is not None:
        out = _reduced_max_cover(
            data,
            k,
            start_sites,
            exactly_k=exactly_k,
            iterations=reduction_iterations,
            t0=t0,
            solve_kw=dict(
                time_limit=time_limit,
                mip_gap=mip_gap,
                threads=threads,
                seed=seed,
                backend=backend,
                solver_options=solver_options,
                prune_conflicts=prune_conflicts,
            ),
        )
        if out is not None:
            out.params.update(
                k=k,
                objective=objective,
                exactly_k=exactly_k,
                time_limit=time_limit,
                warm_start_sites=len(start_sites),
            )
            return out
    if expired():  # the reduction (or the start) took the time: no model build, no HiGHS
        return _start_outcome(
            data,
            k,
            start_sites,
            objective,
            exactly_k,
            t0,
            base,
            "time limit reached before the model was built: start placement, submodular bound",
        )
    params = dict(
        backend=chosen,
        k=k,
        objective=objective,
        exactly_k=exactly_k,
        time_limit=time_limit,
        mip_gap=mip_gap,
        threads=threads,
        seed=seed,
        solver_options=options,
        reduction="none",
        warm_start_sites=len(start_sites) if start_sites is not None else None,
    )
    if chosen == "highspy":
        tb = time.perf_counter()
        mm = _matrix_max_cover(
            data, k, objective=objective, exactly_k=exactly_k, prune_conflicts=prune_conflicts
        )
        start = _matrix_start(mm, data, start_sites)
        build = time.perf_counter() - tb
        if expired():  # building took the time that was left: do not start HiGHS
            return _start_outcome(
                data,
                k,
                start_sites,
                objective,
                exactly_k,
                t0,
                base,
                f"time limit reached while building the model ({build:.2f} s): start "
                "placement, submodular bound",
            )
        status, stop, x, bound, msg, opts, version, run_time = _run_highspy(
            mm,
            time_limit=None
            if time_limit is None
            else max(time_limit - (time.perf_counter() - t0), 1e-3),
            mip_gap=mip_gap,
            threads=threads,
            seed=seed,
            start=start,
            options=options,
        )
        sites = np.flatnonzero(x[: data.n_sites] > 0.5).tolist() if x is not None else None
    else:
        from mobopt.models.coverage import build_max_cover

        tb = time.perf_counter()
        m = build_max_cover(
            data,
            data.weights,
            k,
            conflicts=data.conflicts,
            cliques=data.cliques,
            eligible=data.eligible,
            objective=objective,
            exactly_k=exactly_k,
            prune_conflicts=prune_conflicts,
        )
        status, stop, bound, msg, opts, version, run_time, sites, build = _run_pyomo(
            m,
            data,
            start_sites,
            tb,
            time_limit=time_limit,
            mip_gap=mip_gap,
            threads=threads,
            seed=seed,
            options=options,
        )
    value = _max_cover_value(data, sites, objective) if sites is not None else None
    if status in (Status.FEASIBLE, Status.NO_SOLUTION) and stop != Stop.ERROR:
        # a stopped run may hold no (or a weak) solver bound: a combinatorial one is always valid
        alt = _combinatorial_bound(
            data, k, objective, sites if sites is not None else (start_sites or [])
        )
        if bound is None or alt < bound:
            bound = alt
            params["bound_source"] = (
                "submodular" if objective == "coverage" else "top-k site weights"
            )
    params["solver_options"] = opts
    return CoverOutcome(
        status,
        stop,
        sites or [],
        value,
        bound,
        time.perf_counter() - t0,
        "highs",
        version,
        msg,
        params,
        build,
        chosen,
        run_time,
    )


def solve_partial_cover(
    coverage,
    weights,
    gamma: float = 1.0,
    *,
    costs=None,
    conflicts=None,
    cliques=None,
    eligible=None,
    time_limit: float | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    seed: int | None = None,
    warm_start: Sequence[int] | None = None,
    backend: str = "auto",
    solver_options: Mapping[str, Any] | None = None,
    greedy_start: bool = True,
    prune_conflicts: bool = True,
) -> CoverOutcome:
    r"""Solve (partial) set cover (model :func:`mobopt.models.coverage.build_partial_cover`).

    Before any model is built, the target is checked against *all* eligible sites together: if
    even they cover less than :math:`\gamma\sum_w\rho_w` (for γ = 1: if a point of positive
    weight has no eligible cover) the result is ``INFEASIBLE`` at once (``backend="presolve"``,
    the message gives the best reachable share). With conflicts, reachability is decided by the
    MIP (``INFEASIBLE`` when HiGHS proves it).

    Parameters are those of :func:`solve_max_cover` (``gamma`` and ``costs`` as in the model).
    No default raw HiGHS options are set for this problem: on OR-Library scpa1-3 HiGHS's
    default root LP and ``mip_lp_solver="ipm"`` were within noise of each other
    (docs/benchmarks/cover.md). The warm start is Chvátal's greedy.

    Returns
    -------
    CoverOutcome
        ``bound`` is a lower bound on the cost.
    """
    t0 = time.perf_counter()
    gamma = float(gamma)
    if not (0.0 <= gamma <= 1.0):
        raise ValueError(f"gamma must lie in [0, 1], got {gamma}")
    data = coverage_data(
        coverage, weights, conflicts=conflicts, cliques=cliques, eligible=eligible, costs=costs
    )
    options = dict(solver_options or {})
    total = float(data.weights.sum())
    reachable = float(data.weights[data.coverable].sum())
    need = gamma * total
    params: dict[str, Any] = dict(
        gamma=gamma,
        time_limit=time_limit,
        mip_gap=mip_gap,
        threads=threads,
        seed=seed,
        solver_options=options,
    )
    from mobopt.solvers.highs import highs_version

    unreachable = (
        gamma >= 1.0 and bool(np.any((data.weights > 0) & ~data.coverable))
    ) or reachable < need - TARGET_RTOL * max(total, 1.0)
    if unreachable:
        share = reachable / total if total > 0 else 1.0
        params["backend"] = "presolve"
        return CoverOutcome(
            Status.INFEASIBLE,
            Stop.CONVERGED,
            [],
            None,
            None,
            time.perf_counter() - t0,
            "mobopt",
            highs_version(),
            f"target unreachable: all eligible sites together cover {share:.6g} of the "
            f"weight, gamma = {gamma:.6g}",
            params,
            0.0,
            "presolve",
        )
    chosen = _choose_backend(backend, _model_nnz(data, with_y=gamma < 1.0))
    params["backend"] = chosen
    start_sites: list[int] | None = None
    if warm_start is not None:
        start_sites = sorted({int(v) for v in warm_start})
    elif greedy_start:
        s, _, ok = greedy_partial_cover(
            data,
            data.weights,
            gamma,
            costs=data.costs,
            conflicts=data.conflicts,
            eligible=data.eligible,
            lazy=True,
        )
        start_sites = s if ok else None
    params["warm_start_sites"] = len(start_sites) if start_sites is not None else None
    if chosen == "highspy":
        tb = time.perf_counter()
        mm = _matrix_partial_cover(data, gamma, prune_conflicts=prune_conflicts)
        start = _matrix_start(mm, data, start_sites)
        build = time.perf_counter() - tb
        status, stop, x, bound, msg, opts, version, run_time = _run_highspy(
            mm,
            time_limit=None if time_limit is None else max(time_limit - build, 1e-3),
            mip_gap=mip_gap,
            threads=threads,
            seed=seed,
            start=start,
            options=options,
        )
        sites = np.flatnonzero(x[: data.n_sites] > 0.5).tolist() if x is not None else None
    else:
        from mobopt.models.coverage import build_partial_cover

        tb = time.perf_counter()
        m = build_partial_cover(
            data,
            data.weights,
            gamma,
            costs=data.costs,
            conflicts=data.conflicts,
            cliques=data.cliques,
            eligible=data.eligible,
            prune_conflicts=prune_conflicts,
        )
        status, stop, bound, msg, opts, version, run_time, sites, build = _run_pyomo(
            m,
            data,
            start_sites,
            tb,
            time_limit=time_limit,
            mip_gap=mip_gap,
            threads=threads,
            seed=seed,
            options=options,
        )
    value = float(data.costs[sites].sum()) if sites else (0.0 if sites is not None else None)
    if sites is not None and data.covered_weight(sites) < need - 1e-6 * max(total, 1.0):
        msg += "; rounded solution misses the target"
        status = Status.ERROR if status == Status.OPTIMAL else status
    status, bound = _finish(status, stop, sites, value, bound, "min")
    if status in (Status.FEASIBLE, Status.NO_SOLUTION) and stop != Stop.ERROR:
        # stopped before HiGHS had a dual bound: a cheap one is always valid, so the gap is known
        alt = partial_cover_lower_bound(data, gamma)
        if bound is None or alt > bound:
            bound = alt
            params["bound_source"] = "fractional knapsack / cheapest cover of a row"
    params["solver_options"] = opts
    return CoverOutcome(
        status,
        stop,
        sites or [],
        value,
        bound,
        time.perf_counter() - t0,
        "highs",
        version,
        msg,
        params,
        build,
        chosen,
        run_time,
    )


def partial_cover_lower_bound(data: CoverageData, gamma: float) -> float:
    r"""A valid lower bound on the cost of a (partial) set cover, in :math:`O(\mathrm{nnz} + n \log n)`.

    The larger of (1) the fractional knapsack :math:`\min \sum_v c_v z_v` s.t.
    :math:`\sum_v B(v) z_v \ge \gamma W`, :math:`0 \le z \le 1` (a relaxation: a placement covers
    at most :math:`\sum_{v \in S} B(v)`; conflicts only shrink the feasible set), solved by taking
    sites in increasing :math:`c_v / B(v)`; and (2) for a full cover (:math:`\gamma = 1`), the
    cheapest eligible site covering each point, maximised over the points of positive weight.
    """
    need = float(gamma) * float(data.weights.sum())
    if need <= 0:
        return 0.0
    costs = np.asarray(data.costs, dtype=float)
    benefit = np.asarray(data.site_weight, dtype=float)
    use = data.eligible & (benefit > 0)
    c, b = costs[use], benefit[use]
    order = np.argsort(c / b, kind="stable")
    c, b = c[order], b[order]
    cum = np.cumsum(b)
    j = int(np.searchsorted(cum, need - 1e-12 * max(need, 1.0)))
    if j >= c.size:
        knap = float(c.sum())
    else:
        before = float(cum[j - 1]) if j else 0.0
        knap = float(c[:j].sum()) + c[j] * max(need - before, 0.0) / b[j]
    best = knap
    if gamma >= 1.0:
        sop = data.sites_of_point
        pos = np.flatnonzero((data.weights > 0) & (np.diff(sop.indptr) > 0))
        if pos.size:
            cheapest = np.minimum.reduceat(
                costs[sop.indices], sop.indptr[:-1][np.diff(sop.indptr) > 0]
            )
            rows = np.flatnonzero(np.diff(sop.indptr) > 0)
            cheapest = cheapest[np.isin(rows, pos)]
            if cheapest.size:
                best = max(best, float(cheapest.max()))
    return max(best * (1 - 1e-12), 0.0)


def lp_bound_max_cover(
    coverage,
    weights,
    k: int,
    *,
    conflicts=None,
    cliques=None,
    eligible=None,
    exactly_k: bool = False,
    time_limit: float | None = None,
    threads: int | None = None,
    solver: str = "ipm",
    crossover: bool = False,
    details: bool = False,
):
    r"""A certified upper bound on max cover from its LP relaxation (highspy, interior point).

    The LP relaxation of :func:`~mobopt.models.coverage.build_max_cover` (``z`` in [0, 1]) is
    solved in matrix form; its duals :math:`\pi\ge0` (cover rows), :math:`\lambda` (budget),
    :math:`\mu,\nu\ge 0` (conflict, clique rows), clipped to their sign, give the Lagrangian bound

    .. math::

       \mathrm{OPT} \le k\lambda + \textstyle\sum\mu + \sum\nu + \sum_w (\rho_w-\pi_w)^+ +
       \sum_{v\in E}\bigl(\sum_{w\in S(v)}\pi_w - \lambda - (P^\top\mu)_v - (Q^\top\nu)_v\bigr)^+

    which is valid for *any* such multipliers, so the bound stays certified even when the
    interior-point solution is inexact (no crossover needed). Without conflicts it equals the
    LP optimum up to solver tolerance.

    Parameters
    ----------
    solver : {"ipm", "pdlp", "simplex", ...}
        HiGHS LP solver. ``"pdlp"`` (first-order) with a ``time_limit`` returns a valid, slightly
        looser bound much sooner on very large instances (its duals at the stop are still
        multipliers); ``"ipm"`` (default) solves the LP to optimality.
    time_limit : float, optional
        Seconds for HiGHS; the duals held at the stop still certify the returned bound.

    Returns
    -------
    float, or dict with ``bound, lp_objective, status, wall_time`` when ``details``.
    """
    from mobopt.solvers.highs import apply_options, highs_options, new_highs

    t0 = time.perf_counter()
    data = coverage_data(coverage, weights, conflicts=conflicts, cliques=cliques, eligible=eligible)
    mm = _matrix_max_cover(
        data, int(k), objective="coverage", exactly_k=exactly_k, prune_conflicts=True, integer=False
    )
    h = new_highs()
    apply_options(
        h,
        highs_options(
            time_limit=time_limit,
            threads=threads,
            mip=False,
            solver_options={"solver": solver, "run_crossover": "on" if crossover else "off"},
        ),
    )
    h.passModel(mm.lp)
    h.run()
    sol = h.getSolution()
    info = h.getInfo()
    status = h.modelStatusToString(h.getModelStatus())
    row_dual = np.asarray(sol.row_dual, dtype=float) if sol.dual_valid else np.zeros(mm.lp.num_row_)
    (c0, c1), (b0, b1) = mm.row_blocks["cover"], mm.row_blocks["budget"]
    (f0, f1), (q0, q1) = mm.row_blocks["conflict"], mm.row_blocks["clique"]
    pi = np.zeros(data.n_points)
    pi[mm.points] = np.maximum(row_dual[c0:c1], 0.0)
    lam = float(row_dual[b0]) if b1 > b0 else 0.0
    if not exactly_k:
        lam = max(lam, 0.0)
    mu = np.maximum(row_dual[f0:f1], 0.0)
    nu = np.maximum(row_dual[q0:q1], 0.0)
    reduced = data.eligible_coverage @ pi - lam
    pairs = data.conflict_pairs(prune_with_cliques=True)
    if mu.size:
        np.subtract.at(reduced, pairs[:, 0], mu)
        np.subtract.at(reduced, pairs[:, 1], mu)
    if nu.size:
        reduced -= data.clique_rows().astype(float).T @ nu
    reduced = np.where(data.eligible, reduced, 0.0)
    bound = (
        int(k) * lam
        + float(mu.sum())
        + float(nu.sum())
        + float(np.maximum(data.weights[mm.points] - pi[mm.points], 0.0).sum())
        + float(np.maximum(reduced, 0.0).sum())
    )
    # points without a y column (zero weight, or no eligible cover) can never be covered
    if details:
        return dict(
            bound=bound,
            lp_objective=float(info.objective_function_value),
            status=status,
            wall_time=time.perf_counter() - t0,
        )
    return bound
