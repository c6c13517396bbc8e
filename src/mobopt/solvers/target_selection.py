r"""Methods for target bus-stop selection (thesis ch. 7): exact BLP, greedy, UMDPC, Stash,
and the Monte-Carlo delivery simulator (``mobopt simulate``).

Every method returns ``{"selected": [stop ids], "probability": p}`` with ``p`` the delivery
probability of the set under the *exact* model, whatever model chose it; ``metrics`` add the
probability under the instance's own model and under the thesis formula.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop
from mobopt.instances.target_selection import (
    FEASIBILITY_RTOL,
    PROBLEM_ID,
    TargetSelectionInstance,
    best_achievable,
    selection_metrics,
    set_probability,
    simulate_delivery,
)
from mobopt.models.target_selection import build_target_selection, model_data
from mobopt.solvers.highs import highs_lp, highs_version, solve_matrix, solve_with_highs

__all__ = [
    "exact_target_selection",
    "solve_target_selection_matrix",
    "greedy_target_selection",
    "umdpc_target_selection",
    "stash_target_selection",
    "stash_bus_target_selection",
    "bus_groups",
    "simulate_target_selection",
]


_POLICIES = ("none", "select-all", "select-eligible")
# ``backend="auto"`` is the highspy matrix path at every size: on 10,000 generated candidates
# HiGHS alone needs 0.6-0.75 s on the declared model (10,000 columns) and about 0.1 s on the
# reduced matrix, Pyomo's build and translation add 0.5-1 s (docs/benchmarks/target_selection.md),
# and importing Pyomo costs about a second per process on its own.
# HiGHS tolerances tighter than the evaluator's relative 1e-9 on W, so that an accepted
# selection is always feasible for the evaluator
_HIGHS_TOL = {"mip_feasibility_tolerance": 1e-10, "primal_feasibility_tolerance": 1e-10}


def _solution(inst: TargetSelectionInstance, idx: Sequence[int]) -> dict[str, Any]:
    idx = sorted(int(i) for i in idx)
    p, _ = set_probability(inst.success("exact")[1], idx)
    return {"selected": [inst.ids[i] for i in idx], "probability": p}


def _metrics(inst: TargetSelectionInstance, idx: Sequence[int], **extra) -> dict[str, Any]:
    out = selection_metrics(inst, sorted(int(i) for i in idx))
    out.update(extra)
    return out


def _covers(w: np.ndarray, idx, W: float) -> bool:
    idx = list(idx)
    return bool(idx) and float(np.sum(w[idx])) >= W * (1.0 - FEASIBILITY_RTOL)


def _policy(inst: TargetSelectionInstance, on_infeasible: str | None) -> str:
    policy = inst.on_infeasible if on_infeasible is None else str(on_infeasible)
    if policy not in _POLICIES:
        raise InstanceError(
            f"must be one of {', '.join(_POLICIES)}; got {policy!r}", "on_infeasible"
        )
    return policy


def _infeasible(
    inst,
    method: str,
    t0: float,
    policy: str,
    *,
    probability_model: str,
    ignore_stop: bool,
    solver: str,
    version: str,
    params: dict,
    reason: str,
    extra: dict,
) -> Result:
    """The infeasible answer: best achievable probability, and the fallback set only on request."""
    elig = np.flatnonzero(inst.eligible)
    _, q_model = inst.success(probability_model, ignore_stop=ignore_stop)
    best_model = set_probability(q_model, elig)[0]
    metrics = dict(extra)
    metrics.update(
        {
            "best_achievable_probability": best_model,
            "best_achievable_probability_exact": best_achievable(inst, "exact"),
            "alpha": inst.alpha,
            "on_infeasible": policy,
        }
    )
    solution = objective = None
    msg = f"alpha = {inst.alpha:g} is out of reach: {reason}; best achievable probability {best_model:.9g}"
    if policy != "none":
        idx = range(inst.n) if policy == "select-all" else elig
        solution = _solution(inst, idx)
        objective = float(np.sum(inst.costs[list(idx)]))
        metrics.update(_metrics(inst, idx))
        msg += f"; fallback {policy}: {len(list(idx))} stops selected"
    return Result(
        PROBLEM_ID,
        inst.name,
        method,
        Status.INFEASIBLE,
        Stop.CONVERGED,
        objective,
        None,
        solution,
        time.perf_counter() - t0,
        sense="min",
        solver=solver,
        solver_version=version,
        params=params,
        metrics=metrics,
        message=msg,
    )


# --------------------------------------------------------------------------------------------
# exact
# --------------------------------------------------------------------------------------------


def _exact(
    inst: TargetSelectionInstance,
    method: str,
    *,
    probability_model: str | None,
    ignore_stop: bool,
    time_limit,
    mip_gap,
    threads,
    seed,
    backend: str,
    on_infeasible,
    solver_options,
) -> Result:
    t0 = time.perf_counter()
    model = probability_model or inst.probability_model
    policy = _policy(inst, on_infeasible)
    if backend == "auto":
        backend = "highspy"
    if backend not in ("pyomo", "highspy"):
        raise InstanceError(f"must be auto, pyomo or highspy; got {backend!r}", "backend")
    params = {
        "time_limit": time_limit,
        "mip_gap": mip_gap,
        "threads": threads,
        "seed": seed,
        "backend": backend,
        "probability_model": model,
        "ignore_stop": ignore_stop,
        "on_infeasible": policy,
        "solver_options": dict(solver_options or {}),
    }
    c, w, W, elig = model_data(inst, probability_model=model, ignore_stop=ignore_stop)
    t_data = time.perf_counter() - t0
    capacity = float(np.sum(w[elig]))
    timing = {"probability_s": t_data, "requirement_W": W, "capacity": capacity}
    opts = dict(_HIGHS_TOL)
    opts.update(solver_options or {})
    if backend == "pyomo":
        tb = time.perf_counter()
        m = build_target_selection(inst, probability_model=model, ignore_stop=ignore_stop)
        timing["build_s"] = time.perf_counter() - tb
        out = solve_with_highs(
            m,
            time_limit=time_limit,
            mip_gap=mip_gap,
            threads=threads,
            seed=seed,
            solver_options=opts,
        )
        timing["solve_s"] = out.wall_time
        try:
            timing["highs_run_s"] = float(out.highs.getRunTime())
        except Exception:  # pragma: no cover - highspy without getRunTime
            pass
        status, stop, bound, version = out.status, out.stop, out.bound, out.solver_version
        idx = (
            [i for i in range(inst.n) if (m.x[i].value or 0.0) > 0.5] if out.has_solution else None
        )
        message = out.message
    else:
        status, stop, bound, idx, version, message, t = _solve_matrix(
            c,
            w,
            W,
            elig,
            time_limit=time_limit,
            mip_gap=mip_gap,
            threads=threads,
            seed=seed,
            options=opts,
        )
        timing.update(t)
    if status == Status.INFEASIBLE or (
        status == Status.NO_SOLUTION
        and capacity < W * (1 - FEASIBILITY_RTOL)
        and stop == Stop.CONVERGED
    ):
        return _infeasible(
            inst,
            method,
            t0,
            policy,
            probability_model=model,
            ignore_stop=ignore_stop,
            solver="highs",
            version=version,
            params=params,
            reason=f"sum of eligible weights {capacity:.9g} < W = {W:.9g}",
            extra=timing,
        )
    if idx is None and status == Status.NO_SOLUTION and stop == Stop.TIME_LIMIT:
        # stopped before HiGHS had a point: the ratio greedy's selection is the incumbent
        idx, _ = greedy_cover(c, w, W, elig)
        if idx is not None:
            status = Status.FEASIBLE
            message = (
                f"{message}; no HiGHS solution within the time limit: the ratio greedy's selection"
            )
            timing["incumbent_source"] = "ratio greedy"
    if bound is None and status in (Status.FEASIBLE, Status.NO_SOLUTION) and stop != Stop.ERROR:
        # stopped before HiGHS had a dual bound: the LP relaxation (fractional greedy) is valid
        _, lp = greedy_cover(c, w, W, elig)
        bound = float(lp) * (1 - FEASIBILITY_RTOL)
        timing["bound_source"] = "LP relaxation (fractional greedy)"
    if idx is None:
        return Result(
            PROBLEM_ID,
            inst.name,
            method,
            status,
            stop,
            None,
            bound,
            None,
            time.perf_counter() - t0,
            sense="min",
            seed=seed,
            solver="highs",
            solver_version=version,
            params=params,
            metrics=timing,
            message=message,
        )
    objective = float(np.sum(c[idx]))
    if bound is not None:
        bound = min(bound, objective) if status == Status.OPTIMAL else bound
    return Result(
        PROBLEM_ID,
        inst.name,
        method,
        status,
        stop,
        objective,
        bound,
        _solution(inst, idx),
        time.perf_counter() - t0,
        sense="min",
        seed=seed,
        solver="highs",
        solver_version=version,
        params=params,
        metrics=_metrics(inst, idx, **timing),
        message=message,
    )


def _solve_matrix(c, w, W, elig, *, time_limit, mip_gap, threads, seed, options):
    r"""The exact program handed to highspy as a matrix, after two exact reductions.

    Columns with :math:`\bar w_i = 0` or :math:`\tau_i > \Delta` are dropped (they are 0 in some
    optimum). If :math:`U` is the cheapest cost of a single stop with :math:`\bar w_i = W`, every
    other stop with :math:`c_i \ge U` is dropped too: a selection containing one costs at least
    :math:`U`, which that single stop already achieves.
    """

    t0 = time.perf_counter()
    cols = np.flatnonzero(elig & (w > 0))
    Weff = W * (1 - FEASIBILITY_RTOL / 10)
    full = cols[w[cols] >= Weff]
    if full.size:
        single = int(full[np.argmin(c[full])])
        U = c[single]
        cols = np.union1d(cols[c[cols] < U], [single])
    timing = {"reduced_columns": int(cols.size)}

    version = highs_version()
    if cols.size == 0 or float(np.sum(w[cols])) < W * (1 - FEASIBILITY_RTOL):
        timing["build_s"] = time.perf_counter() - t0
        timing["solve_s"] = 0.0
        return Status.INFEASIBLE, Stop.CONVERGED, None, None, version, "capacity below W", timing
    n = int(cols.size)
    # one knapsack row: sum of the chosen stops' weights >= W, every column binary
    lp = highs_lp(w[cols][None, :], c[cols], np.zeros(n), np.ones(n), [W], [np.inf], integer=n)
    timing["build_s"] = time.perf_counter() - t0
    ts = time.perf_counter()
    run = solve_matrix(
        lp,
        time_limit=time_limit,
        mip_gap=mip_gap,
        threads=threads,
        seed=seed,
        solver_options=options,
    )
    timing["solve_s"] = time.perf_counter() - ts
    timing["highs_run_s"] = run.run_time
    idx = None if run.x is None else [int(cols[j]) for j in np.flatnonzero(run.x > 0.5)]
    return run.status, run.stop, run.bound, idx, version, run.message, timing


def exact_target_selection(
    inst: TargetSelectionInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    backend: str = "auto",
    on_infeasible: str | None = None,
    solver_options: dict | None = None,
) -> Result:
    r"""Exact target selection: the binary program of
    :func:`mobopt.models.target_selection.build_target_selection`, solved by HiGHS.

    Parameters
    ----------
    inst : TargetSelectionInstance
    time_limit, mip_gap, threads, seed : optional
        The usual solver controls (``seed`` is HiGHS's ``random_seed``).
    backend : {"auto", "pyomo", "highspy"}
        ``pyomo`` builds the declared Pyomo model and solves it through
        :func:`mobopt.solvers.highs.solve_with_highs`; ``highspy`` passes the same program as a
        matrix to highspy after two exact reductions (see :func:`_solve_matrix`). ``auto``
        (default) is ``highspy``. Both give the same optimum (tested on random and generated
        instances).
    on_infeasible : {"none", "select-all", "select-eligible"}, optional
        Overrides the instance's policy. The status stays ``infeasible`` either way.

    Returns
    -------
    Result
        ``optimal`` with the bound, or ``infeasible`` with ``metrics.best_achievable_probability``.
        ``metrics`` hold ``build_s`` (model build), ``solve_s`` (translation + HiGHS) and
        ``highs_run_s`` (HiGHS's own clock).
    """
    return _exact(
        inst,
        "exact",
        probability_model=None,
        ignore_stop=False,
        time_limit=time_limit,
        mip_gap=mip_gap,
        threads=threads,
        seed=seed,
        backend=backend,
        on_infeasible=on_infeasible,
        solver_options=solver_options,
    )


def solve_target_selection_matrix(inst: TargetSelectionInstance, **options) -> Result:
    """:func:`exact_target_selection` with ``backend="highspy"``."""
    options["backend"] = "highspy"
    return exact_target_selection(inst, **options)


# --------------------------------------------------------------------------------------------
# heuristics and baselines
# --------------------------------------------------------------------------------------------


def _clean_up(idx: list[int], c: np.ndarray, w: np.ndarray, W: float) -> list[int]:
    """Drop redundant picks, the most expensive first, while the requirement still holds."""
    keep = list(idx)
    for i in sorted(idx, key=lambda j: (-c[j], -j)):
        rest = [j for j in keep if j != i]
        if _covers(w, rest, W):
            keep = rest
    return keep


def greedy_cover(
    c: np.ndarray, w: np.ndarray, W: float, allowed: np.ndarray
) -> tuple[list[int] | None, float]:
    r"""Ratio greedy for :math:`\min\{c^\top x : w^\top x \ge W,\ x \in \{0,1\}^n\}`.

    Returns the selection (``None`` when even all allowed items fall short of :math:`W`) and the
    LP-relaxation lower bound (Dantzig's fractional greedy; 0 when infeasible).
    """
    cols = np.flatnonzero(allowed & (w > 0))
    if cols.size == 0 or not _covers(w, cols, W):
        return None, 0.0
    with np.errstate(divide="ignore"):
        ratio = np.where(c[cols] > 0, w[cols] / np.where(c[cols] > 0, c[cols], 1.0), np.inf)
    order = cols[np.argsort(-ratio, kind="stable")]
    sets: list[list[int]] = []
    prefix: list[int] = []
    acc = 0.0
    lp_bound = None
    for k, i in enumerate(order):
        need = W * (1 - FEASIBILITY_RTOL) - acc
        rest = order[k:]
        fits = rest[w[rest] >= need]
        if (
            fits.size
        ):  # completion: the current prefix plus the cheapest single stop that finishes it
            j = int(fits[np.argmin(c[fits])])
            sets.append(prefix + [j])
        if lp_bound is None and acc + w[i] >= W:
            lp_bound = float(np.sum(c[prefix]) + c[i] * max(W - acc, 0.0) / w[i])
        prefix = prefix + [int(i)]
        acc += float(w[i])
        if acc >= W * (1 - FEASIBILITY_RTOL):
            sets.append(list(prefix))
            break
    if lp_bound is None:
        lp_bound = float(np.sum(c[prefix]))
    cleaned = [_clean_up(s, c, w, W) for s in sets]
    best = min(cleaned, key=lambda s: (float(np.sum(c[s])), len(s)))
    return sorted(best), lp_bound


def _heuristic_result(
    inst, method: str, t0: float, idx, *, params, extra=None, bound=None
) -> Result:
    """FEASIBLE when the selection meets alpha under the instance's model, else NO_SOLUTION (set kept)."""
    W = inst.requirement
    w = inst.weights()
    meets = _covers(w, idx, W)
    metrics = _metrics(inst, idx, **(extra or {}))
    status = Status.FEASIBLE if meets else Status.NO_SOLUTION
    msg = (
        ""
        if meets
        else (
            f"selection reaches {metrics['probability_model_value']:.9g} < alpha {inst.alpha:g} "
            f"({inst.probability_model} model); the set is kept for simulation"
        )
    )
    return Result(
        PROBLEM_ID,
        inst.name,
        method,
        status,
        Stop.COMPLETED,
        float(np.sum(inst.costs[list(idx)])),
        bound if meets else None,
        _solution(inst, idx),
        time.perf_counter() - t0,
        sense="min",
        solver="mobopt",
        solver_version="",
        params=params,
        metrics=metrics,
        message=msg,
    )


def greedy_target_selection(
    inst: TargetSelectionInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    on_infeasible: str | None = None,
    backend: str | None = None,
) -> Result:
    r"""Greedy target selection by weight-to-cost ratio.

    Stops meeting the deadline are taken in decreasing :math:`\bar w_i / c_i` (ties: input
    order) until :math:`\sum \bar w_i \ge W`. At every prefix the cheapest single remaining
    stop that completes the requirement is also tried; each candidate set is cleaned up by
    dropping redundant stops (most expensive first), and the cheapest is returned. The
    fractional version of the same greedy is the LP-relaxation optimum and is reported as a
    proven ``bound``.

    Notes
    -----
    Covering (min-)knapsack greedy; see Csirik et al. (1991) for the worst-case analysis of
    such rules. No constant-factor guarantee is claimed for this variant. Without the
    completion step, ratio order plus clean-up can be arbitrarily far from optimal. Take
    :math:`W = 1`, a stop with :math:`w = 1 - M^{-2}, c = 1`, one with :math:`w = 1, c = M`
    and one with :math:`w = M^{-2}, c = 2/M`: it ends at cost :math:`M` against
    :math:`1 + 2/M`, and the completion step finds the optimum (a unit test checks this). Observed gaps against the
    exact method are recorded in ``docs/benchmarks/target_selection.md``. ``backend`` is
    accepted (and unused) so that ``compare`` can pass the exact method's options to every method.
    Complexity :math:`O(n \log n + k n + k^3)` for a greedy prefix of :math:`k` stops.

    References
    ----------
    .. [1] Csirik, J., J. B. G. Frenk, M. Labbé, and S. Zhang. 1991. "Heuristics for the 0-1
       Min-Knapsack Problem." Acta Cybernetica 10 (1-2): 15-20.
    """
    t0 = time.perf_counter()
    policy = _policy(inst, on_infeasible)
    W = inst.requirement
    w = inst.weights()
    sel, lp = greedy_cover(inst.costs, w, W, inst.eligible)
    params = {"on_infeasible": policy, "probability_model": inst.probability_model}
    if sel is None:
        return _infeasible(
            inst,
            "greedy",
            t0,
            policy,
            probability_model=inst.probability_model,
            ignore_stop=False,
            solver="mobopt",
            version="",
            params=params,
            reason="the eligible stops together fall short of W",
            extra={},
        )
    return _heuristic_result(
        inst, "greedy", t0, sel, params=params, extra={"lp_bound": lp}, bound=lp
    )


def umdpc_target_selection(
    inst: TargetSelectionInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    on_infeasible: str | None = None,
    backend: str = "auto",
) -> Result:
    r"""UMDPC baseline: the exact program with every stop duration set to 0.

    The selection is optimal for the program in which a bus leaves the moment it arrives
    (:math:`Y_i \equiv 0`, so :math:`P_i = \Pr(\tau_i \le X_i \le \Delta)` in the exact model).
    It is judged, like every method, under the instance's real model. When that program is
    infeasible the instance's ``on_infeasible`` policy applies (the thesis selects all stops).

    Notes
    -----
    No guarantee on the real problem: ignoring stop durations under-estimates :math:`P_i` for
    :math:`Y_i \ge 0`, so UMDPC over-selects (feasible but costlier), and it declares
    infeasibility where the real program is feasible. Cost: one exact solve.
    """
    t0 = time.perf_counter()
    policy = _policy(inst, on_infeasible)
    core = _exact(
        inst,
        "umdpc",
        probability_model=None,
        ignore_stop=True,
        time_limit=time_limit,
        mip_gap=None,
        threads=None,
        seed=seed,
        backend=backend,
        on_infeasible=policy,
        solver_options=None,
    )
    params = dict(core.params)
    extra = {
        k: v for k, v in core.metrics.items() if k.endswith("_s") or k.startswith("best_achievable")
    }
    if core.solution is None:
        status = Status.NO_SOLUTION
        msg = (
            "the UMDPC program (stop durations ignored) "
            + (
                "is infeasible"
                if core.status == Status.INFEASIBLE
                else f"ended {core.status.value}"
            )
            + "; "
            + core.message
        )
        return Result(
            PROBLEM_ID,
            inst.name,
            "umdpc",
            status,
            Stop.COMPLETED,
            None,
            None,
            None,
            time.perf_counter() - t0,
            sense="min",
            seed=seed,
            solver="highs",
            solver_version=core.solver_version,
            params=params,
            metrics=dict(core.metrics),
            message=msg,
        )
    idx = [inst.index[s] for s in core.solution["selected"]]
    res = _heuristic_result(inst, "umdpc", t0, idx, params=params, extra=extra)
    note = (
        "UMDPC program infeasible; fallback " + policy if core.status == Status.INFEASIBLE else ""
    )
    return res.replace(
        solver="highs",
        solver_version=core.solver_version,
        seed=seed,
        message="; ".join(m for m in (note, res.message) if m),
    )


def stash_target_selection(
    inst: TargetSelectionInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    on_infeasible: str | None = None,
    backend: str | None = None,
) -> Result:
    r"""Stash baseline (Lee et al. 2015): on every bus line, the cheapest stop the UM reaches in time.

    "Reachable" means :math:`3\beta h_i \le \Delta`; ties go to the first stop in input order;
    stops without a line each count as a line of their own. The probability requirement is not
    used to choose, only to judge: the result is ``feasible`` when the set happens to meet
    :math:`\alpha`, else ``no_solution`` with the set kept (for ``simulate``).

    Notes
    -----
    No guarantee. :math:`O(n)`. ``on_infeasible`` and ``backend`` are accepted and unused (Stash
    never solves the program), so that ``compare`` can pass them to every method.

    References
    ----------
    .. [1] Lee, H., M. Wicke, B. Kusy, O. Gnawali, and L. Guibas. 2015. "Predictive Data Delivery
       to Mobile Users through Mobility Learning in Wireless Sensor Networks." IEEE Transactions
       on Vehicular Technology 64 (12): 5831-5849.
    """
    t0 = time.perf_counter()
    best: dict[Any, int] = {}
    for i, cand in enumerate(inst.candidates):
        if not inst.eligible[i]:
            continue
        key = ("line", cand.line) if cand.line is not None else ("stop", cand.id)
        if key not in best or inst.costs[i] < inst.costs[best[key]]:
            best[key] = i
    idx = sorted(best.values())
    return _heuristic_result(inst, "stash", t0, idx, params={}, extra={"lines": len(best)})


def bus_groups(inst: TargetSelectionInstance) -> list[list[int]]:
    r"""The candidates served by each bus, inferred from the expected arrivals along each line.

    On a line, candidates are taken in input order (the order along the route, as the generator
    and the thesis's data list them). The next bus to reach a stop further along the route is the
    same bus, later, until the expected arrival drops: there the bus ahead arrives first, and a new
    group begins. Candidates without a line form a group each.
    """
    groups: list[list[int]] = []
    last: dict[Any, tuple[int, float]] = {}
    for i, cand in enumerate(inst.candidates):
        if cand.line is None:
            groups.append([i])
            continue
        t = float(cand.arrival.mean)
        prev = last.get(cand.line)
        if prev is None or t < prev[1]:
            groups.append([i])
            last[cand.line] = (len(groups) - 1, t)
        else:
            groups[prev[0]].append(i)
            last[cand.line] = (prev[0], t)
    return groups


def stash_bus_target_selection(
    inst: TargetSelectionInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    on_infeasible: str | None = None,
    backend: str | None = None,
) -> Result:
    r"""Stash as the thesis uses it: on every *bus*, the cheapest stop the UM reaches in time.

    The thesis's Stash takes one target per mobile node ("8, since there are 8 M nodes", thesis
    ch. 7 testbed), not one per line: each bus in service gets the message at the cheapest
    reachable stop it will call at (:func:`bus_groups`; reachable means
    :math:`3\beta h_i \le \Delta`). As for :func:`stash_target_selection`, the requirement
    :math:`\alpha` only judges: ``feasible`` when met, else ``no_solution`` with the set kept.

    Notes
    -----
    No guarantee. :math:`O(n)`. ``on_infeasible`` and ``backend`` are accepted and unused.
    """
    t0 = time.perf_counter()
    idx = []
    groups = bus_groups(inst)
    for g in groups:
        ok = [i for i in g if inst.eligible[i]]
        if ok:
            idx.append(min(ok, key=lambda i: (inst.costs[i], i)))
    return _heuristic_result(
        inst, "stash-bus", t0, sorted(idx), params={}, extra={"buses": len(groups)}
    )


# --------------------------------------------------------------------------------------------
# Monte-Carlo simulation
# --------------------------------------------------------------------------------------------


def _default_runs(inst: TargetSelectionInstance) -> list[tuple[str, Result]]:
    runs = [("exact", exact_target_selection(inst))]
    other = "thesis" if inst.probability_model == "exact" else "exact"
    runs.append((f"exact ({other} model)", exact_target_selection(inst.with_model(other))))
    runs += [
        ("greedy", greedy_target_selection(inst)),
        ("umdpc", umdpc_target_selection(inst)),
        ("stash", stash_target_selection(inst)),
    ]
    return runs


def _fmt_ci(v: float, ci) -> str:
    return f"{v:.5f} [{ci[0]:.5f}, {ci[1]:.5f}]"


def simulate_target_selection(
    inst: TargetSelectionInstance,
    results: Sequence[Result] | None = None,
    *,
    trials: int = 10000,
    seed: int = 0,
    confidence: float = 0.99,
    chunk: int = 20000,
    **options,
) -> dict[str, Any]:
    r"""Monte-Carlo check of selections: simulated RSD and RPU against the model predictions.

    Parameters
    ----------
    inst : TargetSelectionInstance
    results : sequence of Result, optional
        Results whose ``solution.selected`` to simulate. Without any, the exact method is run
        under the instance's model and under the other model, plus greedy, UMDPC and Stash.
    trials, seed : int
        Number of simulated events and the seed (run ``k`` uses the stream ``[seed, k]``).
    confidence : float
        Level of the intervals (Wilson for RSD, normal for RPU).

    Returns
    -------
    dict
        ``runs`` (one entry per selection, see
        :func:`mobopt.instances.target_selection.simulate_delivery`) and ``text`` (a table).
    """
    if options:
        key = sorted(options)[0]
        raise InstanceError("unknown simulate option (known: confidence, chunk)", f"simulate.{key}")
    if results:
        runs = [(r.method, r) for r in results]
    else:
        runs = _default_runs(inst)
    out = []
    for k, (label, res) in enumerate(runs):
        sol = res.solution or {}
        entry: dict[str, Any] = {
            "method": label,
            "status": getattr(res.status, "value", str(res.status)),
        }
        if not sol.get("selected") and not isinstance(sol.get("selected"), list):
            entry["note"] = "no selection to simulate"
            out.append(entry)
            continue
        sim = simulate_delivery(
            inst,
            sol["selected"],
            trials=trials,
            seed=[int(seed), k],
            confidence=confidence,
            chunk=chunk,
        )
        chosen_by = (res.params or {}).get("probability_model") or inst.probability_model
        entry.update(sim)
        entry["seed"] = [int(seed), k]
        entry["chosen_under"] = chosen_by
        out.append(entry)
    rows = [
        [
            "method",
            "status",
            "targets",
            "cost (J)",
            "P exact",
            "P thesis",
            f"RSD sim [{confidence:.0%} CI]",
            "exact in CI",
            "thesis in CI",
            "RPU sim",
            "RPU exact",
        ]
    ]
    for e in out:
        if "rsd" not in e:
            rows.append(
                [
                    e["method"],
                    e["status"],
                    "-",
                    "-",
                    "-",
                    "-",
                    e.get("note", ""),
                    "-",
                    "-",
                    "-",
                    "-",
                ]
            )
            continue
        rows.append(
            [
                e["method"],
                e["status"],
                str(len(e["targets"])),
                f"{e['cost']:.6g}",
                f"{e['predicted_rsd_exact']:.6f}",
                f"{e['predicted_rsd_thesis']:.6f}",
                _fmt_ci(e["rsd"], e["rsd_ci"]),
                "yes" if e["exact_in_ci"] else "NO",
                "yes" if e["thesis_in_ci"] else "NO",
                _fmt_ci(e["rpu"], e["rpu_ci"]),
                f"{e['predicted_rpu_exact']:.5f}",
            ]
        )
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(wd) for c, wd in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * wd for wd in widths))
    head = (
        f"target-selection / {inst.name}: {trials} simulated events, seed {seed}, alpha {inst.alpha:g}, "
        f"delta {inst.delta:g} s"
    )
    text = "\n".join([head, *lines])
    return {
        "instance": inst.name,
        "trials": int(trials),
        "seed": int(seed),
        "confidence": confidence,
        "alpha": inst.alpha,
        "runs": out,
        "text": text,
    }


# the entry points' earlier names (method entry points are named <method>_<problem>)
solve_target_selection = exact_target_selection
