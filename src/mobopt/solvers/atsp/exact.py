"""The exact ATSP methods: ``exact`` (the DFJ cut loop of :mod:`.dfj` on highspy), ``dfj-pyomo``
(the same loop on the declared Pyomo model) and ``mtz`` (the compact MTZ model), the subtour LP
bound, and the model hooks for ``show --formulation`` and ``export``."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mobopt.core.errors import SolverUnavailableError
from mobopt.core.results import Result, Status, Stop
from mobopt.instances.atsp import AtspInstance, cycles_of_successor, tour_length

from .common import _ceil_bound, _result, _successor_of, _tour_from_successor, normalise_tour
from .dfj import DfjCutLoop
from .heuristics import assignment_bound, patching_tour

__all__ = [
    "solve_atsp",
    "subtour_lp_bound",
    "dfj_pyomo_atsp",
    "mtz_atsp",
    "export_model",
    "formulation_builders",
]


def _hv() -> str:
    from mobopt.solvers.highs import highs_version

    return highs_version()


def solve_atsp(
    inst: AtspInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    threads: int | None = None,
    start_tour: Sequence[int] | None = None,
    arc_fixing: bool = True,
    mip_start: bool = True,
    min_cut: bool = True,
    heuristic_kicks: int | None = None,
    solver_options: Mapping[str, Any] | None = None,
) -> Result:
    r"""Solve the ATSP exactly: the DFJ model (:func:`mobopt.models.atsp.build_atsp_dfj`) by lazy cuts.

    The incumbent gets only the work the bound leaves open (:class:`~mobopt.solvers.atsp.dfj.DfjCutLoop`):

    1. ``assignment``: the cheapest cycle cover is the first bound, Karp's patching of it the first
       tour (or the tour given as ``start_tour``); on the rbg files this already closes the gap.
    2. ``or_opt``: one Or-3opt descent of that tour.
    3. ``root_lp``: the LP cut loop from the assignment relaxation: subtour constraints separated by
       strongly connected components of the support, then by minimum cuts on fractional points
       (:func:`separate_subtours`, with the arcs at 1 contracted); its value is the subtour LP bound.
    4. ``local_search``, only while the gap is open: iterated Or-3opt aimed at the rounded-up bound
       (``heuristic_kicks``, default 30 n, stopping after 10 n kicks without a better tour), within a
       quarter of ``time_limit``.
    5. ``probe``: reduced-cost fixing (an arc at 0 whose reduced cost exceeds ``UB - z_LP``, minus 1
       for integer costs, is fixed to 0), then, while at most 10 arcs per city are left, LP probing:
       an arc whose LP with the arc forced in (and its subtour cuts) is infeasible or above
       ``UB - 1`` is in no better tour and is fixed to 0. The LP over the arcs left often meets the
       incumbent then (ry48p, ftv47, ft70).
    6. ``mip``: MIP re-solves with the current cuts: every integer point HiGHS found contributes a
       subtour cut per cycle and is patched into a candidate tour; then LP separation again,
       refixing, probing again after a better tour, and so on until the bound meets the incumbent.

    The metrics say which step closed the gap (``closed_by``), where the bound came from
    (``bound_from``) and how long each step took (``<step>_s``).

    This runs on highspy in matrix form (same rows as the Pyomo model; see the module notes).
    With ``time_limit`` it returns the incumbent, the bound and the gap (``feasible`` /
    ``time_limit``). Status is ``optimal`` only when the evaluator's tour length equals the bound.

    Parameters
    ----------
    inst : AtspInstance
    time_limit : float, optional
        Wall-clock seconds for the whole method.
    seed : int, optional
        HiGHS random seed and the heuristic's seed.
    threads : int, optional
    start_tour : sequence of int, optional
        A starting tour (replaces the heuristic upper bound).
    arc_fixing, mip_start, min_cut : bool
        Switch off reduced-cost fixing, MIP starts, or min-cut separation (for experiments).
    heuristic_kicks : int, optional
        Kicks of step 4 (default 30 n; each integer cycle cover met in the MIP re-solves is also
        patched and improved with 2 n kicks).
    solver_options : mapping, optional
        Raw HiGHS options.

    References
    ----------
    .. [1] Dantzig, G., R. Fulkerson, and S. Johnson. 1954. "Solution of a Large-Scale
       Traveling-Salesman Problem." Operations Research 2 (4): 393-410. doi:10.1287/opre.2.4.393
    .. [2] Fischetti, M., A. Lodi, and P. Toth. 2002. "Exact Methods for the Asymmetric Traveling
       Salesman Problem." In The Traveling Salesman Problem and Its Variations, 169-205.
       doi:10.1007/0-306-48213-4_4
    .. [3] Stoer, M., and F. Wagner. 1997. "A Simple Min-Cut Algorithm." Journal of the ACM 44 (4):
       585-591. doi:10.1145/263867.263872
    """
    t0 = time.perf_counter()
    params = {
        "time_limit": time_limit,
        "threads": threads,
        "arc_fixing": arc_fixing,
        "mip_start": mip_start,
        "min_cut": min_cut,
        "heuristic_kicks": heuristic_kicks,
        "solver_options": dict(solver_options or {}),
    }
    try:
        info = DfjCutLoop(
            inst,
            time_limit=time_limit,
            seed=seed,
            threads=threads,
            start=start_tour,
            arc_fixing=arc_fixing,
            mip_start=mip_start,
            min_cut=min_cut,
            heuristic_kicks=heuristic_kicks,
            solver_options=solver_options,
        ).run()
    except ImportError as exc:  # pragma: no cover - highspy missing
        raise SolverUnavailableError(
            f"highspy is needed for the exact ATSP method: {exc}"
        ) from None
    return _exact_result(inst, "exact", info, t0, seed, params, solver="highs", version=_hv())


def _exact_result(inst, method, info, t0, seed, params, *, solver, version) -> Result:
    tour = info["tour"]
    length = tour_length(inst.cost, tour)
    bound = info["bound"]
    if bound is not None and bound > length + 1e-9 * max(1.0, abs(length)):
        # a bound above a real tour would be a bug; never report it
        info["message"] = (
            info.get("message", "") + f"; bound {bound} exceeded the tour length"
        ).strip("; ")
        bound = length
        info["proved"] = False
    certified = bound is not None and length <= bound + (1e-9 * max(1.0, abs(length)))
    status = Status.OPTIMAL if (certified and info.get("proved")) else Status.FEASIBLE
    stop = info["stop"] if status != Status.OPTIMAL else Stop.CONVERGED
    if status == Status.FEASIBLE and stop == Stop.CONVERGED:
        stop = Stop.ERROR
    metrics = {
        k: v
        for k, v in info.items()
        if k not in ("tour", "length", "bound", "stop", "proved", "message")
    }
    return _result(
        inst,
        method,
        status,
        stop,
        tour,
        bound,
        t0,
        seed=seed,
        solver=solver,
        version=version,
        params=params,
        metrics=metrics,
        message=info.get("message", ""),
    )


def subtour_lp_bound(inst: AtspInstance, *, time_limit: float | None = None) -> float:
    r"""The subtour LP bound: the LP relaxation of DFJ with every subtour constraint,
    :math:`z_{AP}\le z_{SEC}\le\mathrm{OPT}`, computed by the LP cut loop of ``exact``."""
    info = DfjCutLoop(inst, time_limit=time_limit, heuristic_kicks=0).run(lp_only=True)
    if not info.get("lp_converged", False):
        raise RuntimeError("the subtour LP cut loop did not converge within the time limit")
    return float(info["lp_bound"])


def dfj_pyomo_atsp(
    inst: AtspInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    threads: int | None = None,
) -> Result:
    """Solve DFJ by re-solving the Pyomo model of :func:`mobopt.models.atsp.build_atsp_dfj`.

    Each round solves the MIP with the cuts found so far (through
    :func:`mobopt.solvers.highs.solve_with_highs`), adds a subtour cut for every cycle of the
    solution, and stops when the solution is one tour. Slow (the model is rebuilt each round) but
    it runs on the declared formulation; tests compare it with ``exact``.
    """
    from mobopt.models.atsp import build_atsp_dfj
    from mobopt.solvers.highs import solve_with_highs

    t0 = time.perf_counter()
    deadline = None if time_limit is None else t0 + time_limit
    c = inst.cost
    n = inst.n
    tour, _ = patching_tour(c)
    subsets: list[tuple[int, ...]] = []
    bound = None
    rounds = 0
    stop = Stop.CONVERGED
    proved = False
    msg = ""
    version = ""
    while True:
        tl = None if deadline is None else deadline - time.perf_counter()
        if tl is not None and tl <= 0:
            stop = Stop.TIME_LIMIT
            break
        m = build_atsp_dfj(inst, subsets)
        out = solve_with_highs(
            m,
            time_limit=tl,
            seed=seed,
            threads=threads,
            mip_gap=0.0 if not inst.integral else None,
            solver_options={"mip_abs_gap": 1 - 1e-6} if inst.integral else None,
        )
        version = out.solver_version
        rounds += 1
        if out.bound is not None:
            bound = out.bound if bound is None else max(bound, out.bound)
        if not out.has_solution:
            stop = out.stop
            msg = out.message
            break
        succ = -np.ones(n, dtype=np.int64)
        for i, j in m.A:
            if m.x[i, j].value is not None and m.x[i, j].value > 0.5:
                succ[i] = j
        cycles = cycles_of_successor(succ) if np.all(succ >= 0) else None
        if cycles is None:
            stop, msg = Stop.ERROR, "solver point is not a cycle cover"
            break
        if len(cycles) == 1:
            tour = _tour_from_successor(succ)
            proved = out.status == Status.OPTIMAL or (
                inst.integral
                and out.bound is not None
                and math.ceil(out.bound - 1e-6) >= tour_length(c, tour)
            )
            stop = Stop.CONVERGED if proved else out.stop
            break
        for cyc in cycles:
            subsets.append(
                tuple(cyc) if len(cyc) <= n // 2 else tuple(sorted(set(range(n)) - set(cyc)))
            )
        if out.stop == Stop.TIME_LIMIT:
            stop = Stop.TIME_LIMIT
            break
    length = tour_length(c, tour)
    if (
        bound is None
    ):  # stopped before HiGHS had a dual bound: the assignment bound is valid and cheap
        bound = assignment_bound(inst)
    b = min(_ceil_bound(bound, inst.integral), length)
    info = {
        "tour": tour,
        "bound": b,
        "stop": stop,
        "proved": proved,
        "message": msg,
        "rounds": rounds,
        "cuts": len(subsets),
    }
    return _exact_result(
        inst,
        "dfj-pyomo",
        info,
        t0,
        seed,
        {"time_limit": time_limit, "threads": threads},
        solver="highs",
        version=version,
    )


def mtz_atsp(
    inst: AtspInstance,
    *,
    time_limit: float | None = 60.0,
    seed: int | None = None,
    threads: int | None = None,
    warm_start: bool = True,
) -> Result:
    """Solve the MTZ model (:func:`mobopt.models.atsp.build_atsp_mtz`) with HiGHS through Pyomo.

    The patching tour is handed to HiGHS as a MIP start (no arc is fixed in this model). The
    returned tour is rebuilt from ``x`` and re-measured; ``optimal`` needs its length to equal the
    proven bound. Without a ``time_limit`` it stops after 60 s (MTZ is the teaching model; on
    ftv70 it needs minutes), returning the incumbent and bound.
    """
    from mobopt.models.atsp import build_atsp_mtz
    from mobopt.solvers.highs import solve_with_highs

    t0 = time.perf_counter()
    c = inst.cost
    n = inst.n
    m = build_atsp_mtz(inst)
    ws = None
    if warm_start:
        t, _ = patching_tour(c)
        t = normalise_tour(t)
        succ = _successor_of(t)
        from pyomo.common.collections import ComponentMap

        ws = ComponentMap((m.x[i, j], float(succ[i] == j)) for (i, j) in m.A)
        for k, v in enumerate(t):
            if v != 0:
                ws[m.u[v]] = float(k)
    opts = {"mip_abs_gap": 1 - 1e-6} if inst.integral else {}
    out = solve_with_highs(
        m,
        time_limit=time_limit,
        seed=seed,
        threads=threads,
        warm_start=ws,
        mip_gap=None if inst.integral else 0.0,
        solver_options=opts,
    )
    tour = None
    msg = out.message
    if out.has_solution:
        succ = -np.ones(n, dtype=np.int64)
        for i, j in m.A:
            if m.x[i, j].value is not None and m.x[i, j].value > 0.5:
                succ[i] = j
        if np.all(succ >= 0) and len(cycles_of_successor(succ)) == 1:
            tour = _tour_from_successor(succ)
        else:
            msg = "MTZ point is not a single tour"
    # stopped before HiGHS had a dual bound: the assignment bound (cheapest cycle cover) is valid
    bound = _ceil_bound(
        out.bound if out.bound is not None else assignment_bound(inst), inst.integral
    )
    if out.status == Status.INFEASIBLE:
        bound = None
    if tour is None:
        return _result(
            inst,
            "mtz",
            Status.NO_SOLUTION if out.status != Status.ERROR else Status.ERROR,
            out.stop,
            None,
            bound,
            t0,
            seed=seed,
            solver="highs",
            version=out.solver_version,
            params={"time_limit": time_limit, "warm_start": warm_start},
            message=msg,
        )
    proved = out.status == Status.OPTIMAL or (inst.integral and out.stop == Stop.CONVERGED)
    info = {"tour": tour, "bound": bound, "stop": out.stop, "proved": proved, "message": msg}
    return _exact_result(
        inst,
        "mtz",
        info,
        t0,
        seed,
        {"time_limit": time_limit, "warm_start": warm_start},
        solver="highs",
        version=out.solver_version,
    )


def export_model(inst: AtspInstance):
    from mobopt.models.atsp import build_atsp_mtz

    return build_atsp_mtz(inst)


def formulation_builders(inst: AtspInstance):
    from mobopt.models.atsp import build_atsp_dfj, build_atsp_mtz

    return [build_atsp_dfj, build_atsp_mtz]
