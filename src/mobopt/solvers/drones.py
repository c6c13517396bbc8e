"""Methods of the drone problems (sdd, kdd, ekdd, mindd): exact models and the thesis greedies.

Every method works on one time slot's UE weights; instances with ``slot: all`` are solved slot by
slot and the objective (and bound) is the sum over slots. The exact kDD/EkDD/MinDD solve goes
through :func:`mobopt.solvers.coverage.solve_max_cover` / ``solve_partial_cover`` (which choose
the equivalent highspy matrix model by default, the declared Pyomo model on request) and is warm-started from the lazy
greedy placement.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from mobopt import __version__
from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop
from mobopt.solvers import coverage as cov
from mobopt.solvers.coverage import greedy_max_cover

MAX_PROBLEMS = ("kdd", "ekdd")
ALL = ("sdd", "kdd", "ekdd", "mindd")


def _result(
    inst,
    method: str,
    status,
    stop,
    objective,
    bound,
    solution,
    wall,
    *,
    solver="mobopt",
    version=__version__,
    params=None,
    message="",
    seed=None,
    metrics=None,
) -> Result:
    return Result(
        problem=inst.problem,
        instance=inst.name,
        method=method,
        status=status,
        stop=stop,
        objective=objective,
        bound=bound,
        solution=solution,
        runtime_s=wall,
        sense="min" if inst.problem == "mindd" else "max",
        seed=seed,
        solver=solver,
        solver_version=version,
        params=dict(params or {}),
        message=message,
        metrics=dict(metrics or {}),
    )


def _per_slot(
    inst, method: str, run_slot: Callable[[int], dict], *, seed=None, params=None
) -> Result:
    """Run ``run_slot(t) -> dict(status, stop, sites, objective, bound, solver, version, message)``
    for every slot of the instance and combine the outcomes into one Result."""
    t0 = time.perf_counter()
    outs = [(t, run_slot(t)) for t in inst.slots]
    wall = time.perf_counter() - t0
    worst = {
        Status.OPTIMAL: 0,
        Status.FEASIBLE: 1,
        Status.NO_SOLUTION: 2,
        Status.INFEASIBLE: 3,
        Status.UNBOUNDED: 4,
        Status.ERROR: 5,
    }
    status = max((o["status"] for _, o in outs), key=lambda s: worst[s])
    stops = [o["stop"] for _, o in outs]
    stop = next((s for s in stops if s not in (Stop.COMPLETED, Stop.CONVERGED)), stops[0])
    have = all(o.get("sites") is not None for _, o in outs) and status in (
        Status.OPTIMAL,
        Status.FEASIBLE,
    )
    objective = (
        sum(o["objective"] for _, o in outs)
        if have and all(o.get("objective") is not None for _, o in outs)
        else None
    )
    bounds = [o.get("bound") for _, o in outs]
    bound = sum(bounds) if all(b is not None for b in bounds) else None
    if inst.slot == "all":
        solution = (
            {"slots": [{"slot": t, "sites": inst.site_ids(o["sites"])} for t, o in outs]}
            if have
            else None
        )
    else:
        solution = {"sites": inst.site_ids(outs[0][1]["sites"])} if have else None
    first = outs[0][1]
    msg = "; ".join(o.get("message", "") for _, o in outs if o.get("message"))
    extra = {}
    if "metrics" in first:
        extra = first["metrics"]
    if any("bound_s" in o for _, o in outs):
        extra = {**extra, "bound_s": sum(o.get("bound_s", 0.0) for _, o in outs)}
    return _result(
        inst,
        method,
        status,
        stop,
        objective,
        bound,
        solution,
        wall,
        solver=first.get("solver", "mobopt"),
        version=first.get("version", __version__),
        params=params,
        message=msg,
        seed=seed,
        metrics=extra,
    )


def _scaled_weights(inst, t: int) -> np.ndarray:
    return inst.weights(t) * inst.objective_scale


def _certify(
    inst,
    t: int,
    sites,
    time_budget: float | None = None,
    deadline: float | None = None,
    iterations: int | None = None,
) -> float | None:
    """Proven upper bound for a placement: :func:`mobopt.solvers.coverage.lagrangian_bound`.

    It starts from the submodularity bound f(S) + the k largest marginal gains and only goes
    down from there; the conflict and clique rows are dualised too, so it can fall below the
    LP bound without them. A fixed step count keeps it deterministic; ``time_budget`` (seconds)
    or ``deadline`` (a ``time.perf_counter()`` value) stop it early, with a bound still valid.
    """
    if inst.problem not in MAX_PROBLEMS or inst.objective != "coverage":
        return None
    w = _scaled_weights(inst, t)
    sites = list(sites)
    data = inst.coverage_for(w)
    steps = cov.CERTIFICATE_ITERATIONS if iterations is None else int(iterations)
    return float(
        cov.lagrangian_bound(
            data, w, inst.k, sites, iterations=steps, time_budget=time_budget, deadline=deadline
        ).bound
    )


def _stopped_build(inst, t: int) -> dict:
    """The time limit came while the coverage was being built: the best placement among the
    sites whose coverage and conflict rows are complete (lazy greedy; valid in the full
    instance), and the bound that needs no coverage (the slot's total UE weight; k times it for
    the thesis-literal objective)."""
    w = _scaled_weights(inst, t)
    total = float(w.sum())
    bound = total * (inst.k if inst.objective == "thesis-literal" else 1)
    data, p = inst.partial_coverage(w)
    sites, value = None, None
    if data is not None and data.n_sites:
        picked, _ = cov.greedy_max_cover(data, data.weights, inst.k, lazy=True)
        if picked and (not inst.exactly_k or len(picked) == inst.k):
            sites = sorted(int(v) for v in picked)
            value = (
                float((data.coverage[sites] @ data.weights).sum())
                if inst.objective == "thesis-literal"
                else data.covered_weight(sites)
            )
    msg = (
        f"time limit reached while building the coverage ({p:,} of {inst.graph.n:,} sites done): "
        + ("lazy greedy on those sites" if sites is not None else "no placement")
        + ", bound = total UE weight"
        + (" x k" if inst.objective == "thesis-literal" else "")
    )
    return {
        "status": Status.FEASIBLE if sites is not None else Status.NO_SOLUTION,
        "stop": Stop.TIME_LIMIT,
        "sites": sites,
        "objective": value,
        "bound": bound,
        "message": msg,
        "metrics": {
            "coverage_build": f"stopped by the time limit ({p} of {inst.graph.n} sites)",
            "built_sites": int(p),
        },
    }


def _value_max(inst, t: int, sites) -> float:
    """The objective a placement reaches in slot t (used for the method's own claim)."""
    sites = list(sites)
    w = _scaled_weights(inst, t)
    if not sites:
        return 0.0
    rows = inst.coverage[np.asarray(sites)]
    if inst.objective == "thesis-literal" and inst.problem in MAX_PROBLEMS:
        return float((rows @ w).sum())
    covered = np.asarray(rows.sum(axis=0)).ravel() > 0
    return float(w[covered].sum())


# ----------------------------------------------------------------------------- exact
def _deadline(time_limit: float | None) -> float | None:
    return None if time_limit is None else time.perf_counter() + float(time_limit)


def _time_left(deadline: float | None) -> float | None:
    """Seconds left for the next slot's solve (every slot shares one time limit)."""
    return None if deadline is None else max(deadline - time.perf_counter(), 1e-3)


def exact_kdd(
    inst,
    *,
    time_limit: float | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    seed: int | None = None,
    backend: str = "auto",
    solver_options: dict | None = None,
    warm_start: bool = True,
    reduction: str = "auto",
    reduction_iterations: int = 1000,
) -> Result:
    """Exact kDD / EkDD: the model of :func:`mobopt.models.drones.build_kdd` solved by HiGHS.

    By default (``reduction="auto"``) the greedy start is improved by 1-swap local search and
    every site whose Lagrangian bound falls below it is fixed to 0 before HiGHS runs (see
    :func:`mobopt.solvers.coverage.solve_max_cover`); ``reduction="none"`` solves the full model.
    Either way ``optimal`` means a closed gap on the full model.
    """
    deadline = _deadline(time_limit)

    def run(t):
        if not inst.build_derived(deadline):
            return _stopped_build(inst, t)
        data = inst.coverage_for(_scaled_weights(inst, t))
        start = None
        if warm_start:
            start, _ = cov.greedy_max_cover(data, data.weights, inst.k, lazy=True)
        left = _time_left(deadline)
        out = cov.solve_max_cover(
            data,
            data.weights,
            inst.k,
            objective=inst.objective,
            exactly_k=inst.exactly_k,
            time_limit=left,
            mip_gap=mip_gap,
            threads=threads,
            seed=seed,
            warm_start=start,
            backend=backend,
            solver_options=solver_options,
            reduction=reduction,
            reduction_iterations=int(reduction_iterations),
        )
        res = _outcome(out)
        res["metrics"] = {k: out.params[k] for k in _REDUCTION_KEYS if k in out.params}
        # a stopped solve may hold no finite dual bound yet: the Lagrangian bound of the greedy
        # start is a proven upper bound too, so the tighter of the two is reported. It runs on
        # what is left of the time limit (and stops at the deadline); with nothing left it is
        # skipped (the solve's own bound, at worst the submodular one, stands) and the metrics
        # say so
        if start is not None and res["status"] in (Status.FEASIBLE, Status.NO_SOLUTION):
            if deadline is not None and time.perf_counter() >= deadline:
                res["metrics"]["certification"] = "skipped (time limit)"
                res["message"] = (
                    res["message"] + "; " if res["message"] else ""
                ) + "Lagrangian certification skipped: no time left"
            else:
                sites = out.sites if out.sites and res["status"] == Status.FEASIBLE else start
                cert = _certify(inst, t, sites, deadline=deadline)
                if cert is not None:
                    res["bound"] = cert if res["bound"] is None else min(res["bound"], cert)
        return res

    return _per_slot(
        inst,
        "exact",
        run,
        seed=seed,
        params={
            "time_limit": time_limit,
            "mip_gap": mip_gap,
            "backend": backend,
            "warm_start": warm_start,
            "reduction": reduction,
            "reduction_iterations": reduction_iterations,
        },
    )


#: What the exact kDD reports of its Lagrangian reduction (first slot) in ``metrics``.
_REDUCTION_KEYS = (
    "reduction",
    "incumbent_value",
    "local_search_swaps",
    "lagrangian_bound",
    "submodular_bound",
    "lagrangian_iterations",
    "kept_sites",
    "eligible_sites",
    "kept_points",
    "lagrangian_s",
    "local_search_s",
    "solver_options",
    "decomposed_bound",
    "decomposed_s",
    "decomposed_iterations",
)


def _outcome(out) -> dict:
    return {
        "status": out.status,
        "stop": out.stop,
        "sites": out.sites if out.sites is not None else None,
        "objective": out.objective,
        "bound": out.bound,
        "solver": out.solver,
        "version": out.solver_version,
        "message": out.message,
    }


def exact_mindd(
    inst,
    *,
    time_limit: float | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    seed: int | None = None,
    backend: str = "auto",
    solver_options: dict | None = None,
    warm_start: bool = True,
) -> Result:
    """Exact MinDD: the model of :func:`mobopt.models.drones.build_mindd` solved by HiGHS."""
    deadline = _deadline(time_limit)

    def run(t):
        data = inst.coverage_for(inst.weights(t))
        start = None
        if warm_start:
            sites, _, reached = cov.greedy_partial_cover(data, data.weights, inst.gamma, lazy=True)
            start = sites if reached else None
        left = _time_left(deadline)
        out = cov.solve_partial_cover(
            data,
            data.weights,
            inst.gamma,
            time_limit=left,
            mip_gap=mip_gap,
            threads=threads,
            seed=seed,
            warm_start=start,
            backend=backend,
            solver_options=solver_options,
        )
        res = _outcome(out)
        if res["status"] in (Status.FEASIBLE, Status.NO_SOLUTION):
            # each drone serves at most max_v B(v): ceil(gamma W / max B) drones are needed
            w = inst.weights(t)
            need = inst.gamma * float(w.sum())
            top = float((inst.coverage @ w).max()) if inst.graph.n else 0.0
            simple = float(np.ceil(need / top - 1e-9)) if top > 0 else None
            if simple is not None:
                res["bound"] = simple if res["bound"] is None else max(res["bound"], simple)
        return res

    return _per_slot(
        inst,
        "exact",
        run,
        seed=seed,
        params={"time_limit": time_limit, "mip_gap": mip_gap, "backend": backend},
    )


def exact_sdd(inst) -> Result:
    r"""SDD by enumeration: :math:`B = A\rho`, the site of largest benefit (lowest index on ties).

    Exact in :math:`O(\mathrm{nnz}(A))`; the bound equals the objective.
    """

    def run(t):
        benefit = inst.coverage @ inst.weights(t)
        v = int(np.argmax(benefit))
        val = float(benefit[v])
        return {
            "status": Status.OPTIMAL,
            "stop": Stop.COMPLETED,
            "sites": [v],
            "objective": val,
            "bound": val,
        }

    return _per_slot(inst, "exact", run)


# ----------------------------------------------------------------------------- heuristics
def _greedy(
    inst, method: str, *, variant: str, lazy: bool, beta: bool = True, certify: bool = True
) -> Result:
    def run(t):
        data = inst.coverage_for(_scaled_weights(inst, t), beta=beta)
        sites, _ = cov.greedy_max_cover(data, data.weights, inst.k, variant=variant, lazy=lazy)
        tb = time.perf_counter()
        bound = _certify(inst, t, sites) if certify else None
        bound_s = time.perf_counter() - tb
        msg = ""
        if variant == "thesis" and len(sites) < inst.k:
            msg = f"placed {len(sites)} of k = {inst.k} drones (the printed counter is spent on rejected points)"
        if not beta and inst.conflicts is not None:
            msg = "beta ignored (plain max-k-cover); the placement may break the separation constraint"
        return {
            "status": Status.FEASIBLE,
            "stop": Stop.COMPLETED,
            "sites": sites,
            "objective": _value_max(inst, t, sites),
            "bound": bound,
            "message": msg,
            "bound_s": bound_s,
        }

    return _per_slot(
        inst,
        method,
        run,
        params={"variant": variant, "lazy": lazy, "beta": beta, "certify": certify},
    )


def greedy_thesis_kdd(inst, *, certify: bool = True) -> Result:
    """Thesis Algorithm 1 (kDD) / 2 (EkDD), literally: the loop counter also advances when the best
    point is rejected by the beta or recharge check, so fewer than k drones may be placed.

    No constant guarantee with beta > 0 (the thesis's Theorem 3 holds only for beta = 0).
    """
    return _greedy(inst, "greedy-thesis", variant="thesis", lazy=False, certify=certify)


def greedy_kdd(inst, *, certify: bool = True) -> Result:
    """Greedy max-k-cover with conflicts; ties to the lowest index. Within (1 - 1/e) of the optimum
    for beta = 0, no constant guarantee for beta > 0 (see ``kdd-greedy-trap``). O(k nnz(A))."""
    return _greedy(inst, "greedy", variant="corrected", lazy=False, certify=certify)


def greedy_lazy_kdd(inst, *, certify: bool = True) -> Result:
    """Greedy with lazy (Minoux) re-evaluation of marginal gains from a heap: identical output to
    ``greedy``; each step re-evaluates only the sites whose stale gain tops the heap."""
    return _greedy(inst, "greedy-lazy", variant="corrected", lazy=True, certify=certify)


def lagrangian_kdd(
    inst, *, time_limit: float | None = None, iterations: int = 800, local_search: bool = True
) -> Result:
    """Lazy greedy, then the budget-decomposed Lagrangian bound and its heuristic, then 1-swap
    local search: a placement with a certified gap (coverage objective).

    :func:`mobopt.solvers.coverage.decomposed_bound` dualises the budget, drops the sites too
    light to matter and bounds each remaining component with its own multipliers (``iterations``
    subgradient steps in all, over a search on the budget multiplier); the sites in decreasing
    reduced gain at its multipliers give a second placement, and the better one is improved by
    :func:`mobopt.solvers.coverage.swap_local_search` (``local_search``). With ``time_limit``
    the build and every phase stop at the deadline (``feasible``/``time_limit`` with the bound
    held). Like every heuristic it reports ``feasible``; the bound is its certificate.
    """
    if inst.problem not in MAX_PROBLEMS or inst.objective != "coverage":
        raise InstanceError(
            "the lagrangian method bounds the coverage objective only (kdd, ekdd)", "objective"
        )
    deadline = _deadline(time_limit)

    def run(t):
        if not inst.build_derived(deadline):
            return _stopped_build(inst, t)
        w = _scaled_weights(inst, t)
        data = inst.coverage_for(w)
        t0 = time.perf_counter()
        sites, value = cov.greedy_max_cover(data, data.weights, inst.k, lazy=True)
        t_greedy = time.perf_counter() - t0
        if inst.exactly_k and len(sites) != inst.k:
            return {
                "status": Status.NO_SOLUTION,
                "stop": Stop.COMPLETED,
                "sites": None,
                "objective": None,
                "bound": None,
                "message": f"greedy placed {len(sites)} of exactly k = {inst.k} drones",
            }
        t0 = time.perf_counter()
        dec = cov.decomposed_bound(
            data, data.weights, inst.k, sites, iterations=int(iterations), deadline=deadline
        )
        t_bound = time.perf_counter() - t0
        heuristic = dec.value > value + 1e-12 * max(1.0, value) and (
            not inst.exactly_k or len(dec.placement) == inst.k
        )
        if heuristic:
            sites, value = list(dec.placement), dec.value
        swaps, t_ls = 0, 0.0
        if local_search and (deadline is None or time.perf_counter() < deadline):
            t0 = time.perf_counter()
            sites, value, swaps = cov.swap_local_search(
                data, data.weights, sites, deadline=deadline
            )
            t_ls = time.perf_counter() - t0
        sites = sorted(int(v) for v in sites)
        bound = max(dec.bound, value)
        stopped = deadline is not None and time.perf_counter() >= deadline
        # a heuristic reports `feasible` like every other one: the bound is the proof (a gap of
        # at most 1e-6 when it meets the placement)
        status, stop = Status.FEASIBLE, Stop.TIME_LIMIT if stopped else Stop.COMPLETED
        metrics = {
            "lagrangian_lambda": dec.lam,
            "lagrangian_components": dec.components,
            "lagrangian_sites": dec.sites,
            "lagrangian_iterations": dec.iterations,
            "lagrangian_s": round(t_bound, 6),
            "greedy_s": round(t_greedy, 6),
            "heuristic_improved": bool(heuristic),
            "local_search_swaps": int(swaps),
            "local_search_s": round(t_ls, 6),
        }
        return {
            "status": status,
            "stop": stop,
            "sites": sites,
            "objective": float(value),
            "bound": float(bound),
            "message": ""
            if not stopped
            else "time limit reached: the bound and placement held then",
            "metrics": metrics,
            "bound_s": t_bound,
        }

    return _per_slot(
        inst,
        "lagrangian",
        run,
        params={"iterations": iterations, "local_search": local_search, "time_limit": time_limit},
    )


def maxkcover_kdd(inst) -> Result:
    """Greedy max-k-cover with the beta constraint dropped (EkDD eligibility kept)."""
    return _greedy(inst, "maxkcover", variant="corrected", lazy=True, beta=False)


def random_drones(inst, *, seed: int | None = 0) -> Result:
    """Uniformly random sites, each drawn among those compatible with the ones already placed."""
    rng = np.random.default_rng(seed)
    k = inst.k_drones

    def run(t):
        data = inst.coverage_for(_scaled_weights(inst, t))
        sites, _ = cov.random_max_cover(data, data.weights, k, seed=rng)
        return {
            "status": Status.FEASIBLE,
            "stop": Stop.COMPLETED,
            "sites": sites,
            "objective": _value_max(inst, t, sites),
            "bound": None,
        }

    return _per_slot(inst, "random", run, seed=seed, params={"seed": seed})


def _greedy_min(inst, method: str, *, variant: str, lazy: bool) -> Result:
    def run(t):
        data = inst.coverage_for(inst.weights(t))
        sites, value, reached = cov.greedy_partial_cover(
            data, data.weights, inst.gamma, variant=variant, lazy=lazy
        )
        if not reached:
            return {
                "status": Status.NO_SOLUTION,
                "stop": Stop.COMPLETED,
                "sites": None,
                "objective": None,
                "bound": None,
                "message": f"greedy stopped at {value:.6g} UE weight, short of gamma = "
                f"{inst.gamma} (no remaining compatible site adds coverage)",
            }
        return {
            "status": Status.FEASIBLE,
            "stop": Stop.COMPLETED,
            "sites": sites,
            "objective": float(len(sites)),
            "bound": None,
        }

    return _per_slot(inst, method, run, params={"variant": variant, "lazy": lazy})


def greedy_thesis_mindd(inst) -> Result:
    """Thesis Algorithm 3: best point each round, removed from V whether or not beta rejects it;
    where the printed loop would never end (target unreachable), it stops with no solution."""
    return _greedy_min(inst, "greedy-thesis", variant="thesis", lazy=False)


def greedy_mindd(inst) -> Result:
    """Greedy partial set cover; H(max |S(v)|) <= ln m + 1 guarantee only for beta = 0."""
    return _greedy_min(inst, "greedy", variant="corrected", lazy=False)


def greedy_lazy_mindd(inst) -> Result:
    """Lazy-evaluation version of ``greedy`` (identical output)."""
    return _greedy_min(inst, "greedy-lazy", variant="corrected", lazy=True)


# ------------------------------------------------------------------ instance search


def search_greedy_trap(
    problem: str = "kdd",
    *,
    seed=0,
    n: int = 9,
    k: int = 2,
    tries: int = 2000,
    threshold: float = 1 - 1 / math.e,
    name: str | None = None,
) -> dict:
    """Search seeded random instances for one where greedy falls below ``threshold`` x optimum.

    Each try draws a random geometric graph of ``n`` street points with random integer UE weights,
    coverage radius and beta; the optimum is found by enumerating every conflict-free placement of
    at most k sites, the greedy placement by the corrected greedy (:func:`mobopt.solvers.coverage.greedy_max_cover`).
    The first instance below the threshold is returned (with the ratio in its description).
    """
    import itertools

    from mobopt.instances.drone_generators import drone_document, random_geometric_graph
    from mobopt.instances.drones import drone_instance

    if problem not in ("kdd", "ekdd"):
        raise InstanceError("trap-search builds kdd instances", "problem")
    rng = np.random.default_rng(seed)
    for attempt in range(int(tries)):
        ids, xy, edges, lengths = random_geometric_graph(n, 200.0, 80.0, rng)
        if len(ids) < k + 1:
            continue
        ue = rng.integers(0, 10, size=len(ids)).astype(float)
        radius = float(rng.uniform(20.0, 70.0))
        beta = float(rng.uniform(20.0, 120.0))
        doc = drone_document(
            "kdd",
            ids,
            xy,
            edges,
            lengths,
            ue,
            coverage_radius=round(radius, 3),
            beta=round(beta, 3),
            k=k,
        )
        inst = drone_instance(doc)
        cov, w, conf = inst.coverage, inst.weights(), inst.conflicts
        dense_conf = conf.toarray() if conf is not None else np.zeros((len(ids),) * 2, dtype=bool)
        rows = cov.toarray()
        best = 0.0
        for size in range(1, k + 1):
            for combo in itertools.combinations(range(len(ids)), size):
                if size > 1 and dense_conf[np.ix_(combo, combo)].any():
                    continue
                best = max(best, float(w[rows[list(combo)].any(axis=0)].sum()))
        _, greedy = greedy_max_cover(cov, w, k, conflicts=conf)
        if best > 0 and greedy < threshold * best:
            doc["name"] = name or f"kdd-trap-search-s{seed}"
            doc["seed"] = int(seed) if seed is not None else None
            doc["description"] = (
                f"found by trap-search (try {attempt}): greedy {greedy:g} vs optimum {best:g}, "
                f"ratio {greedy / best:.4f} < {threshold:.4f}"
            )
            doc["best_known"] = {
                "objective": best,
                "source": "enumeration of every conflict-free placement",
            }
            if problem == "ekdd":
                raise InstanceError("trap-search builds kdd instances", "problem")
            return doc
    raise InstanceError(f"no instance below {threshold:.4f} x optimum in {tries} tries", "tries")
