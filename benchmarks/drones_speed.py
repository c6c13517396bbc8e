r"""Speed of the drone-deployment methods (the numbers of docs/benchmarks/drones.md).

Run ``python -m benchmarks.drones_speed [--case NAME ...] [--repeats N] [--out FILE]``.
Cases (``--case all`` runs every one but ``smoke``):

``mclp-3600``
    60 x 60 grid street graph (20 m edges, 3,600 street points), k = 8: mobopt's exact kDD with
    beta = g_max and with beta = 0, several raw HiGHS options, against spopt's MCLP (``bench``
    extra; skipped when spopt is absent) built from the same bounded graph distances, service
    radius g_max, the same weights and p_facilities = k, solved by CBC (PuLP's bundled solver)
    and by HiGHS through PuLP. spopt's MCLP has no separation constraint, so its optimum must
    equal mobopt's beta = 0 optimum.
``mclp-3600-seeds``
    the exact kDD (beta = g_max and 0, with and without site fixing) and spopt + CBC on five more
    UE seeds, one run each (how much the comparison depends on the instance).
``dijkstra-90000``
    the coverage construction at 90,000 points: mobopt's vectorised bounded Dijkstra and
    networkx per source (same output). The per-source heap Dijkstra it replaced is now the tests'
    oracle (``tests/dijkstra_oracle.py``); its timing stays in ``docs/benchmarks/drones.md``.
``kdd-90000``
    300 x 300 grid (90,000 street points), k = 50, beta = g_max: exact kDD with a time limit,
    with and without the Lagrangian site fixing, and a profile of the parts (coverage, model
    build, root LP alone, MIP).
``greedy-90000``
    ``greedy`` against ``greedy-lazy`` on the graph of ``kdd-90000``, with certified bounds.
``greedy-1m``
    1000 x 1000 grid (1,000,000 street points), k = 500: ``greedy-lazy`` with the certified
    Lagrangian bound it reports, and a longer Lagrangian run (300 steps); the registered
    evaluator checks the placement.

The registered methods are what every part measures; ``reduction = none`` parts run the exact
kDD on the full model (no Lagrangian site fixing), as it shipped before the fixing became the
default. All cases take about two hours on the 2-core machine.
``smoke``
    a 12 x 12 grid through the same code paths in seconds (used by the tests).

Instances are built in Python (:func:`grid_instance`): ``grid_graph`` street points, UE weights
from :func:`mobopt.instances.drone_generators.synthetic_ue` with seed :data:`UE_SEED` and a
density that does not change with the graph size (:data:`POINTS_PER_HOTSPOT` street points per
hotspot, the thesis's 350 UEs per 3,600 points), coverage radius g_max of the thesis radio model
(94.585 m, i.e. 4 grid edges).

Every measurement runs in a fresh interpreter of its own (under ``/usr/bin/time -v`` when it
exists, else ``resource.getrusage`` of the child) so that its peak resident memory is its own;
small measurements are repeated (``--repeats``, medians in the tables). The machine is shared:
CPU seconds (user + sys) are reported next to wall seconds, and the load average at the start
of each measurement is kept in the raw rows.

With ``--out`` the generated tables replace the block between the markers
``<!-- drones_speed:begin -->`` and ``<!-- drones_speed:end -->`` of that file (the rest, the
written analysis, is kept); ``--json`` writes the raw rows.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

#: seed of :func:`mobopt.instances.drone_generators.synthetic_ue` in every case
UE_SEED = 2024
#: street points per UE hotspot (5 hotspots on the 60 x 60 grid, 125 on 300 x 300, ...)
POINTS_PER_HOTSPOT = 720
#: UE weight per street point on average (the thesis's peak hour: 350 UEs, on 3,600 points here)
UE_PER_POINT = 350.0 / 3600.0
SPACING_M = 20.0
BEGIN, END = "<!-- drones_speed:begin -->", "<!-- drones_speed:end -->"
RESULT_TAG = "DRONES_SPEED_RESULT "

# --------------------------------------------------------------------------------------- cases
# part: (kind, options); "repeat": False runs once whatever --repeats says (long runs)
CASES: dict[str, dict[str, Any]] = {
    "mclp-3600": dict(
        side=60,
        k=8,
        parts=[
            ("coverage", dict(beta="gmax")),
            ("exact", dict(beta="gmax", label="exact, beta = g_max")),
            ("exact", dict(beta=0.0, label="exact, beta = 0")),
            (
                "exact",
                dict(
                    beta="gmax",
                    solver_options={"mip_lp_solver": "choose"},
                    label="exact, beta = g_max, HiGHS default root LP (dual simplex)",
                ),
            ),
            (
                "exact",
                dict(
                    beta="gmax",
                    solver_options={"presolve": "off"},
                    label="exact, beta = g_max, presolve off",
                ),
            ),
            ("exact", dict(beta="gmax", threads=1, label="exact, beta = g_max, threads = 1")),
            (
                "exact",
                dict(
                    beta="gmax",
                    solver_options={"mip_allow_restart": False},
                    label="exact, beta = g_max, no MIP restart",
                ),
            ),
            ("spopt", dict(solver="cbc", label="spopt MCLP, CBC")),
            ("spopt", dict(solver="highs", label="spopt MCLP, HiGHS (PuLP)")),
            (
                "exact",
                dict(beta="gmax", reduction="none", label="exact, beta = g_max, reduction = none"),
            ),
            ("profile", dict(beta="gmax", label="profile, beta = g_max")),
        ],
    ),
    "kdd-90000": dict(
        side=300,
        k=50,
        parts=[
            ("coverage", dict(beta="gmax")),
            (
                "exact",
                dict(beta="gmax", time_limit=900.0, repeat=False, label="exact, beta = g_max"),
            ),
            (
                "exact",
                dict(
                    beta="gmax",
                    time_limit=900.0,
                    repeat=False,
                    reduction="none",
                    label="exact, beta = g_max, reduction = none",
                ),
            ),
            (
                "profile",
                dict(
                    beta="gmax",
                    repeat=False,
                    lp_time_limit=900.0,
                    pyomo=True,
                    mip=False,
                    lp_variants=("lp_ipx_presolve_off",),
                    label="profile, beta = g_max",
                ),
            ),
        ],
    ),
    "greedy-90000": dict(
        side=300,
        k=50,
        parts=[
            ("greedy", dict(beta="gmax", method="greedy-lazy", label="greedy-lazy")),
            ("greedy", dict(beta="gmax", method="greedy", label="greedy")),
            ("lagrangian", dict(beta="gmax", label="greedy-lazy + Lagrangian bound")),
        ],
    ),
    "greedy-1m": dict(
        side=1000,
        k=500,
        parts=[
            (
                "greedy",
                dict(
                    beta="gmax",
                    method="greedy-lazy",
                    repeat=False,
                    lagrangian=True,
                    label="greedy-lazy + bounds",
                ),
            ),
        ],
    ),
    "mclp-3600-seeds": dict(
        side=60,
        k=8,
        parts=[
            (
                kind,
                dict(beta=beta, seed=seed, repeat=False, label=f"{label}, UE seed {seed}", **extra),
            )
            for seed in (1, 2, 3, 4, 5)
            for kind, beta, label, extra in (
                ("exact", "gmax", "exact, beta = g_max", {}),
                ("exact", 0.0, "exact, beta = 0", {}),
                ("exact", "gmax", "exact, beta = g_max, reduction = none", {"reduction": "none"}),
                ("spopt", 0.0, "spopt MCLP, CBC", {"solver": "cbc"}),
            )
        ],
    ),
    "dijkstra-90000": dict(
        side=300,
        k=50,
        parts=[
            ("dijkstra", dict(impl="vectorised", label="bounded Dijkstra, vectorised (mobopt)")),
            ("dijkstra", dict(impl="networkx", label="bounded Dijkstra, networkx per source")),
        ],
    ),
    "smoke": dict(
        side=12,
        k=3,
        parts=[
            ("coverage", dict(beta="gmax")),
            ("exact", dict(beta="gmax", label="exact, beta = g_max")),
            ("exact", dict(beta=0.0, label="exact, beta = 0")),
            ("spopt", dict(solver="cbc", label="spopt MCLP, CBC")),
            (
                "greedy",
                dict(
                    beta="gmax",
                    method="greedy-lazy",
                    lagrangian=True,
                    check=True,
                    label="greedy-lazy",
                ),
            ),
            ("greedy", dict(beta="gmax", method="greedy", label="greedy")),
            (
                "exact",
                dict(beta="gmax", reduction="none", label="exact, beta = g_max, reduction = none"),
            ),
            ("profile", dict(beta="gmax", pyomo=True, label="profile")),
        ],
    ),
}
DEFAULT_CASES = (
    "mclp-3600",
    "mclp-3600-seeds",
    "dijkstra-90000",
    "greedy-90000",
    "kdd-90000",
    "greedy-1m",
)


# --------------------------------------------------------------------------------------- instances
def g_max_m() -> float:
    from mobopt.physics.radio import RadioModel

    return RadioModel().g_max_m


def grid_instance(side: int, k: int, beta: Any = "gmax", *, seed: int = UE_SEED):
    """kDD instance on a side x side grid street graph, and the seconds spent building it.

    UE weights: ``synthetic_ue(xy, seed=seed, hotspots=n / POINTS_PER_HOTSPOT,
    total=n * UE_PER_POINT)`` (defaults otherwise: spread 60 m, background 0.1).
    """
    from mobopt.instances.drone_generators import grid_graph, synthetic_ue
    from mobopt.instances.drones import DroneInstance
    from mobopt.instances.streets import StreetGraph

    t0 = time.perf_counter()
    ids, xy, edges, lengths = grid_graph(side, side, SPACING_M)
    n = side * side
    ue = synthetic_ue(
        xy, seed=seed, hotspots=max(1, round(n / POINTS_PER_HOTSPOT)), total=n * UE_PER_POINT
    )
    edge_list = list(
        zip(edges[:, 0].tolist(), edges[:, 1].tolist(), np.asarray(lengths, float).tolist())
    )
    graph = StreetGraph.build(ids, xy, edge_list, ue)
    b = g_max_m() if beta == "gmax" else float(beta)
    inst = DroneInstance(
        problem="kdd", name=f"grid{side}x{side}-k{k}-beta{b:.1f}", graph=graph, k=int(k), beta_m=b
    )
    return inst, time.perf_counter() - t0


def derive(inst) -> dict:
    """Build coverage, conflicts and cliques; seconds of each step."""
    t0 = time.perf_counter()
    _ = inst._pairs  # the bounded Dijkstra (coverage construction proper)
    t1 = time.perf_counter()
    cov = inst.coverage
    t2 = time.perf_counter()
    conf = inst.conflicts
    cl = inst.cliques
    t3 = time.perf_counter()
    return dict(
        dijkstra_s=t1 - t0,
        coverage_matrix_s=t2 - t1,
        conflicts_cliques_s=t3 - t2,
        coverage_s=t3 - t0,
        coverage_nnz=int(cov.nnz),
        conflict_pairs=0 if conf is None else int(conf.nnz) // 2,
        cliques=0 if cl is None else int(cl.shape[0]),
    )


def independent_check(inst, sites) -> dict:
    """Covered weight and separation of ``sites`` from scipy's Dijkstra, in chunks (memory O(16 n))."""
    from scipy.sparse.csgraph import dijkstra

    from mobopt.instances.streets import DIST_TOL

    idx = np.asarray(sites, dtype=np.int64)
    n = inst.graph.n
    covered = np.zeros(n, dtype=bool)
    radius = inst.radius_m * (1 + DIST_TOL) + DIST_TOL
    beta = inst.beta_m * (1 + DIST_TOL) + DIST_TOL
    too_close = 0
    for s in range(0, idx.size, 16):
        chunk = idx[s : s + 16]
        d = np.atleast_2d(
            dijkstra(inst.graph.adjacency, directed=False, indices=chunk, limit=max(radius, beta))
        )
        covered |= (d <= radius).any(axis=0)
        sub = d[:, idx]
        sub[np.arange(chunk.size), s + np.arange(chunk.size)] = np.inf
        too_close += int((sub <= beta).sum()) if inst.beta_active else 0
    w = inst.weights()
    return dict(
        covered_weight=float(w[covered].sum()),
        pairs_within_beta=too_close // 2,
        drones=int(idx.size),
    )


# --------------------------------------------------------------------------------------- one measurement
def run_part(case: str, kind: str, opts: dict) -> dict:
    """One measurement, in the current process (the child)."""
    spec = CASES[case]
    side, k = spec["side"], spec["k"]
    out: dict[str, Any] = dict(
        case=case, kind=kind, label=opts.get("label", kind), n=side * side, k=k
    )
    if kind == "spopt":
        return {**out, **_run_spopt(side, k, opts)}
    if kind == "dijkstra":
        return {**out, **_run_dijkstra(side, opts["impl"])}
    import pyomo.environ  # noqa: F401  (import cost is part of no measurement)

    from mobopt.problems import REGISTRY

    def get_method(problem, name):
        return REGISTRY.method(problem, name)

    inst, graph_s = grid_instance(side, k, opts.get("beta", "gmax"), seed=opts.get("seed", UE_SEED))
    out.update(
        seed=opts.get("seed", UE_SEED),
        graph_s=graph_s,
        beta_m=inst.beta_m,
        radius_m=inst.radius_m,
        total_ue=float(inst.weights().sum()),
    )
    out["peak_mb_after_graph"] = _peak_mb()
    out.update(derive(inst))
    out["peak_mb_after_coverage"] = _peak_mb()
    if kind == "coverage":
        return out
    if kind == "exact":
        method = get_method("kdd", "exact")
        kw = {
            key: opts[key]
            for key in ("time_limit", "threads", "backend", "solver_options", "reduction")
            if key in opts
        }
        t = time.perf_counter()
        res = method.func(inst, **kw)
        out.update(
            method_s=time.perf_counter() - t,
            status=str(res.status.value),
            stop=str(res.stop.value),
            objective=res.objective,
            bound=res.bound,
            sites=len((res.solution or {}).get("sites", [])),
            params=res.params,
            message=res.message,
            **{
                key: res.metrics[key]
                for key in (
                    "kept_sites",
                    "kept_points",
                    "lagrangian_bound",
                    "incumbent_value",
                    "local_search_swaps",
                    "lagrangian_s",
                    "local_search_s",
                    "reduction",
                )
                if key in res.metrics
            },
            solver=res.solver,
        )
        out["end_to_end_s"] = out["coverage_s"] + out["method_s"]
        _evaluate(inst, res, out)
        return out
    if kind == "greedy":
        method = get_method("kdd", opts["method"])
        t = time.perf_counter()
        res = method.func(inst)
        out.update(
            method_s=time.perf_counter() - t,
            status=str(res.status.value),
            objective=res.objective,
            bound=res.bound,
            bound_s=res.metrics.get("bound_s"),
            sites=len((res.solution or {}).get("sites", [])),
        )
        out["end_to_end_s"] = out["coverage_s"] + out["method_s"]
        out["peak_mb_after_method"] = _peak_mb()
        idx = [inst.graph.index_of(s) for s in res.solution["sites"]]
        # the selection alone, on arrays validated once (the method validates them per call)
        from mobopt.instances.coverage_data import coverage_data
        from mobopt.solvers import coverage as cov

        t = time.perf_counter()
        data = coverage_data(inst.coverage, inst.weights(), conflicts=inst.conflicts)
        out["coverage_data_s"] = time.perf_counter() - t
        t = time.perf_counter()
        again, _ = cov.greedy_max_cover(
            data, data.weights, k, conflicts=data.conflicts, lazy=opts["method"] == "greedy-lazy"
        )
        out["selection_s"] = time.perf_counter() - t
        out["selection_same"] = [int(v) for v in again] == idx
        del data
        if opts.get("lagrangian"):
            lag = cov.lagrangian_bound(inst.coverage, inst.weights(), k, idx, lower=res.objective)
            out.update(
                lagrangian_bound=lag.bound,
                submodular_bound=lag.start,
                lagrangian_s=lag.seconds,
                lagrangian_iterations=lag.iterations,
            )
            out["peak_mb_after_lagrangian"] = _peak_mb()
        if opts.get("check"):
            t = time.perf_counter()
            out["check"] = independent_check(inst, idx)
            out["check_s"] = time.perf_counter() - t
        else:
            _evaluate(inst, res, out)
        best = min(b for b in (out.get("bound"), out.get("lagrangian_bound")) if b is not None)
        out["certified_gap"] = (best - res.objective) / max(res.objective, 1e-12)
        return out
    if kind == "lagrangian":
        method = get_method("kdd", "greedy-lazy")
        res = method.func(inst)
        idx = [inst.graph.index_of(s) for s in res.solution["sites"]]
        from mobopt.solvers import coverage as cov

        lag = cov.lagrangian_bound(inst.coverage, inst.weights(), k, idx, lower=res.objective)
        out.update(
            objective=res.objective,
            bound=res.bound,
            lagrangian_bound=lag.bound,
            lagrangian_s=lag.seconds,
            lagrangian_iterations=lag.iterations,
            certified_gap=(lag.bound - res.objective) / max(res.objective, 1e-12),
        )
        return out
    if kind == "profile":
        out.update(_profile(inst, opts))
        return out
    raise ValueError(f"unknown part kind {kind!r}")


def _peak_mb() -> float:
    """Peak resident memory of this process so far (MiB)."""
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _evaluate(inst, res, out: dict) -> None:
    from mobopt.instances.drones import evaluate_drones

    if res.solution is None:
        return
    t = time.perf_counter()
    ev = evaluate_drones(inst, res.solution)
    out.update(
        evaluate_s=time.perf_counter() - t, feasible=ev.feasible, evaluated_objective=ev.objective
    )


def _profile(inst, opts: dict) -> dict:
    """Where the exact method's time goes: greedy start, matrix/Pyomo build, root LP alone, MIP (HiGHS log)."""
    import highspy

    from mobopt.instances.coverage_data import coverage_data
    from mobopt.solvers import coverage as cov

    w = inst.weights()
    out: dict[str, Any] = {}
    t = time.perf_counter()
    data = coverage_data(inst.coverage, w, conflicts=inst.conflicts, cliques=inst.cliques)
    out["coverage_data_s"] = time.perf_counter() - t
    t = time.perf_counter()
    start, value = cov.greedy_max_cover(
        data, data.weights, inst.k, conflicts=data.conflicts, lazy=True
    )
    out.update(greedy_s=time.perf_counter() - t, greedy_value=value)
    t = time.perf_counter()
    mm = cov._matrix_max_cover(
        data, inst.k, objective="coverage", exactly_k=False, prune_conflicts=True
    )
    out.update(
        matrix_build_s=time.perf_counter() - t,
        rows=int(mm.lp.num_row_),
        cols=int(mm.lp.num_col_),
        nnz=int(mm.nnz),
        row_blocks={k: v[1] - v[0] for k, v in mm.row_blocks.items()},
    )
    if opts.get("pyomo"):
        from mobopt.models.coverage import build_max_cover

        t = time.perf_counter()
        m = build_max_cover(
            data, data.weights, inst.k, conflicts=data.conflicts, cliques=data.cliques
        )
        out["pyomo_build_s"] = time.perf_counter() - t
        del m
    lp_limit = float(opts.get("lp_time_limit", 600.0))
    lp = cov._matrix_max_cover(
        data, inst.k, objective="coverage", exactly_k=False, prune_conflicts=True, integer=False
    ).lp
    variants = opts.get("lp_variants", ("lp_ipx", "lp_ipx_presolve_off", "lp_pdlp"))
    for name, o in (
        ("lp_ipx", {"solver": "ipx", "run_crossover": "off"}),
        ("lp_ipx_presolve_off", {"solver": "ipx", "run_crossover": "off", "presolve": "off"}),
        ("lp_pdlp", {"solver": "pdlp"}),
    ):
        if name not in variants:
            continue
        h = highspy.Highs()
        h.setOptionValue("output_flag", False)
        for key, val in {**o, "time_limit": lp_limit}.items():
            h.setOptionValue(key, val)
        h.passModel(lp)
        t = time.perf_counter()
        h.run()
        out[name + "_s"] = time.perf_counter() - t
        out[name + "_status"] = h.modelStatusToString(h.getModelStatus())
        out[name + "_objective"] = float(h.getInfo().objective_function_value)
        out[name + "_iterations"] = int(h.getInfo().ipm_iteration_count)
    if not opts.get("mip", True):
        return out
    # the MIP as the exact method runs it, with HiGHS's log parsed for its phases
    log = Path(tempfile.mkstemp(suffix=".log")[1])
    h = highspy.Highs()
    opts_mip = dict(
        cov.MAX_COVER_DEFAULT_OPTIONS,
        mip_rel_gap=1e-6,
        time_limit=lp_limit,
        output_flag=True,
        log_to_console=False,
        log_file=str(log),
    )
    for key, val in opts_mip.items():
        h.setOptionValue(key, val)
    h.passModel(mm.lp)
    x = np.zeros(mm.lp.num_col_)
    x[start] = 1.0
    if mm.points.size:
        x[data.n_sites :] = data.covered(start)[mm.points]
    sol = highspy.HighsSolution()
    sol.col_value = x
    sol.value_valid = True
    h.setSolution(sol)
    t = time.perf_counter()
    h.run()
    out["mip_s"] = time.perf_counter() - t
    out["mip_status"] = h.modelStatusToString(h.getModelStatus())
    out["mip_objective"] = float(h.getInfo().objective_function_value)
    out["mip_bound"] = float(h.getInfo().mip_dual_bound)
    out.update(parse_highs_log(log.read_text(errors="replace"), float(np.sum(mm.lp.col_cost_))))
    log.unlink(missing_ok=True)
    return out


def parse_highs_log(text: str, trivial_bound: float | None = None) -> dict:
    """Phases of a HiGHS MIP log: presolve seconds, time of the first dual bound below
    ``trivial_bound`` (the sum of the objective coefficients: the root LP is solved), time of the
    first sub-MIP incumbent, restart, nodes, and the node table itself."""
    out: dict[str, Any] = {}
    m = re.search(r"^\s*([\d.]+) \(Presolve\)", text, re.M)
    if m:
        out["log_presolve_s"] = float(m.group(1))
    m = re.search(r"^\s*([\d.]+) \(Solve\)", text, re.M)
    if m:
        out["log_solve_s"] = float(m.group(1))
    m = re.search(r"^\s*Nodes\s+(\d+)", text, re.M)
    if m:
        out["log_nodes"] = int(m.group(1))
    out["log_restart"] = "restarting" in text
    m = re.search(r"([\d.]+)% inactive integer columns, restarting", text)
    if m:
        out["log_inactive_share"] = float(m.group(1)) / 100
    # node-table rows: Src Proc. InQueue | Leaves Expl. | BestBound BestSol Gap | Cuts InLp Confl. | LpIters Time
    table = []
    for m in re.finditer(
        r"^\s*([A-Za-z]?)\s+(\d+)\s+(\d+)\s+(\d+)\s+[\d.]+%\s+(\S+)\s+(\S+)\s+\S+\s+"
        r"(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s+([\d.]+)s\s*$",
        text,
        re.M,
    ):
        table.append((m.group(1), m.group(5), m.group(6), int(m.group(10)), float(m.group(11))))
    out["log_table"] = [list(r) for r in table]
    if trivial_bound is not None:
        out["log_root_lp_done_s"] = next(
            (r[4] for r in table if r[1] != "inf" and float(r[1]) < trivial_bound * (1 - 1e-7)),
            None,
        )
    sub_mip = [r[4] for r in table if r[0] == "L"]
    out["log_first_submip_incumbent_s"] = sub_mip[0] if sub_mip else None
    return out


def _run_dijkstra(side: int, impl: str) -> dict:
    """Seconds and output size of one implementation of the coverage construction."""
    from mobopt.instances.streets import DIST_TOL, bounded_distances

    inst, graph_s = grid_instance(side, 1, 0.0)
    adj = inst.graph.adjacency
    cutoff = inst.radius_m
    t = time.perf_counter()
    if impl == "vectorised":
        r, _c, d = bounded_distances(adj, cutoff)
    else:
        import networkx as nx

        g = nx.Graph()
        g.add_nodes_from(range(inst.graph.n))
        g.add_weighted_edges_from(
            (int(a), int(b), float(ln)) for (a, b), ln in zip(inst.graph.edges, inst.graph.lengths)
        )
        limit = cutoff * (1 + DIST_TOL) + DIST_TOL
        rr, cc, dd = [], [], []
        for s in range(inst.graph.n):
            for v, dv in nx.single_source_dijkstra_path_length(g, s, cutoff=limit).items():
                rr.append(s)
                cc.append(v)
                dd.append(dv)
        r, _c, d = np.asarray(rr), np.asarray(cc), np.asarray(dd)
    sec = time.perf_counter() - t
    return dict(
        graph_s=graph_s,
        dijkstra_s=sec,
        coverage_s=sec,
        pairs=int(r.size),
        checksum=float(np.round(d.sum(), 6)),
    )


def _run_spopt(side: int, k: int, opts: dict) -> dict:
    """spopt's MCLP end to end from the same bounded graph distances (beta = 0 by construction)."""
    try:
        import pulp
        import spopt
        from spopt.locate import MCLP
    except ImportError as exc:
        return dict(skipped=f"spopt not installed ({exc.name}); pip install 'mobopt[bench]'")
    inst, graph_s = grid_instance(side, k, 0.0, seed=opts.get("seed", UE_SEED))
    out: dict[str, Any] = dict(
        seed=opts.get("seed", UE_SEED),
        graph_s=graph_s,
        spopt_version=spopt.__version__,
        pulp_version=pulp.__version__,
    )
    out.update(derive(inst))
    r, c, d = inst._pairs
    n = inst.graph.n
    t = time.perf_counter()
    cost = np.full((n, n), np.inf)  # clients x facilities; beyond the cutoff: unreachable
    cost[c, r] = d
    out["cost_matrix_s"] = time.perf_counter() - t
    t = time.perf_counter()
    model = MCLP.from_cost_matrix(
        cost, inst.weights(), service_radius=inst.radius_m, p_facilities=k
    )
    out["build_s"] = time.perf_counter() - t
    if opts["solver"] == "cbc":
        solver = pulp.PULP_CBC_CMD(msg=False)
        out["solver"] = "CBC " + _cbc_version(solver)
    else:
        solver = pulp.HiGHS(msg=False)
        import highspy

        out["solver"] = f"HiGHS {highspy.Highs().version()} via pulp.HiGHS"
    t = time.perf_counter()
    model.solve(solver)
    out["solve_s"] = time.perf_counter() - t
    out["status"] = pulp.LpStatus[model.problem.status]
    out["objective"] = float(pulp.value(model.problem.objective))
    out["sites"] = int(sum(1 for v in model.fac_vars if (v.value() or 0) > 0.5))
    out["spopt_s"] = out["cost_matrix_s"] + out["build_s"] + out["solve_s"]
    out["end_to_end_s"] = out["coverage_s"] + out["spopt_s"]
    return out


def _cbc_version(solver) -> str:
    try:
        path = solver.path
        text = subprocess.run([path, "-quit"], capture_output=True, text=True, timeout=20).stdout
        m = re.search(r"Version:\s*(\S+)", text)
        return m.group(1) if m else "(bundled with PuLP)"
    except Exception:
        return "(bundled with PuLP)"


# --------------------------------------------------------------------------------------- parent side
def measure(case: str, index: int, *, timeout: float) -> dict:
    """Run one part in a fresh process; add wall/CPU seconds and peak memory of that process."""
    kind, opts = CASES[case]["parts"][index]
    cmd = [sys.executable, str(Path(__file__).resolve()), "--one", case, str(index)]
    gnu_time = shutil.which("time") if Path("/usr/bin/time").exists() else None
    if gnu_time:
        cmd = ["/usr/bin/time", "-v"] + cmd
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    t = time.perf_counter()
    before = _children_usage()
    try:
        proc = subprocess.run(
            cmd, capture_output=True, text=True, timeout=timeout, env=_child_env()
        )
    except subprocess.TimeoutExpired:
        return dict(
            case=case,
            kind=kind,
            label=opts.get("label", kind),
            error=f"killed after {timeout:.0f} s",
            wall_s=time.perf_counter() - t,
            load_start=load,
        )
    wall = time.perf_counter() - t
    after = _children_usage()
    row: dict[str, Any] = {}
    for line in proc.stdout.splitlines():
        if line.startswith(RESULT_TAG):
            row = json.loads(line[len(RESULT_TAG) :])
    if not row:
        tail = (proc.stderr or "").strip().splitlines()[-8:]
        row = dict(
            case=case,
            kind=kind,
            label=opts.get("label", kind),
            error="no result: " + " | ".join(tail),
        )
    row.update(wall_s=wall, load_start=load, returncode=proc.returncode)
    if gnu_time:
        row.update(_parse_gnu_time(proc.stderr))
    else:
        row.update(cpu_s=after[0] - before[0], peak_rss_mb=after[1])
    return row


def _child_env() -> dict:
    env = dict(os.environ)
    import mobopt

    src = str(Path(mobopt.__file__).resolve().parents[1])  # the folder mobopt is imported from
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def _children_usage() -> tuple[float, float]:
    import resource

    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024.0


def _parse_gnu_time(stderr: str) -> dict:
    out: dict[str, Any] = {}
    u = re.search(r"User time \(seconds\): ([\d.]+)", stderr)
    s = re.search(r"System time \(seconds\): ([\d.]+)", stderr)
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", stderr)
    if u and s:
        out["cpu_s"] = float(u.group(1)) + float(s.group(1))
    if m:
        out["peak_rss_mb"] = int(m.group(1)) / 1024.0
    return out


def run_cases(
    cases,
    repeats: int,
    *,
    timeout_factor: float = 3.0,
    inline: bool = False,
    only: str | None = None,
    log=print,
) -> list[dict]:
    """Every part of every case, ``repeats`` times (once for parts marked ``repeat: False``).

    ``inline`` runs the parts in this process (no memory isolation, no CPU seconds; for tests)."""
    rows = []
    for case in cases:
        for i, (kind, opts) in enumerate(CASES[case]["parts"]):
            if only and only not in opts.get("label", kind):
                continue
            reps = repeats if opts.get("repeat", True) else 1
            limit = float(opts.get("time_limit", opts.get("lp_time_limit", 600.0)))
            timeout = max(900.0, timeout_factor * limit + 600.0)
            for r in range(reps):
                if inline:
                    t = time.perf_counter()
                    row = json.loads(json.dumps(run_part(case, kind, opts), default=_json_default))
                    row.update(wall_s=time.perf_counter() - t, load_start=os.getloadavg()[0])
                else:
                    row = measure(case, i, timeout=timeout)
                row.update(part=i, repeat=r)
                rows.append(row)
                log(f"{case} [{opts.get('label', kind)}] run {r + 1}/{reps}: " + _brief(row))
    return rows


def _brief(row: dict) -> str:
    keys = (
        "error",
        "skipped",
        "status",
        "objective",
        "bound",
        "certified_gap",
        "coverage_s",
        "method_s",
        "spopt_s",
        "mip_s",
        "wall_s",
        "cpu_s",
        "peak_rss_mb",
    )
    return ", ".join(f"{k}={_fmt(row[k])}" for k in keys if row.get(k) is not None)


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


# --------------------------------------------------------------------------------------- report
def _med(rows, key):
    vals = [
        r[key]
        for r in rows
        if isinstance(r.get(key), (int, float)) and not isinstance(r.get(key), bool)
    ]
    return statistics.median(vals) if vals else None


def _s(v, digits=2):
    """Seconds and sizes with ``digits`` decimals (none from 100 on); objectives pass digits=6."""
    if v is None:
        return "–"
    if isinstance(v, float):
        if abs(v) >= 100 and digits <= 2:
            return f"{v:.0f}"
        return f"{v:.{digits}f}"
    return str(v)


def environment() -> dict:
    import highspy

    env = dict(
        python=platform.python_version(),
        machine=platform.machine(),
        cpus=os.cpu_count(),
        highspy=highspy.Highs().version() if hasattr(highspy.Highs(), "version") else "?",
    )
    from importlib.metadata import PackageNotFoundError, version

    for mod in ("numpy", "scipy", "pyomo", "spopt", "pulp"):
        try:  # package metadata, not an import: importing PuLP here makes OSQP 1.1 segfault later
            env[mod] = version(mod)
        except PackageNotFoundError:
            env[mod] = "absent"
    try:
        with open("/proc/meminfo") as fh:
            env["memory_gib"] = round(int(fh.readline().split()[1]) / 2**20, 1)
    except OSError:
        pass
    return env


def render(rows: list[dict], env: dict, repeats: int) -> str:
    """Markdown tables (medians over repeats) and the aims' verdicts."""
    lines = [
        BEGIN,
        "",
        f"Generated by `python -m benchmarks.drones_speed` on {time.strftime('%Y-%m-%d %H:%M %Z')}; "
        f"Python {env.get('python')}, HiGHS {env.get('highspy')}, numpy {env.get('numpy')}, scipy {env.get('scipy')}, "
        f"Pyomo {env.get('pyomo')}, spopt {env.get('spopt')}, PuLP {env.get('pulp')}; {env.get('cpus')} CPUs, "
        f"{env.get('memory_gib')} GiB. The machine was shared with other people's test runs (load average "
        f"{_load_range(rows)} at the start of the measurements): compare rows of this run only; CPU seconds "
        f"(user + sys of the measurement's own process) are less disturbed by the load than wall seconds. "
        f"Small measurements: median of {repeats} runs, each in a fresh process; long ones ran once.",
        "",
    ]
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["case"], r.get("part")), []).append(r)
    for case in dict.fromkeys(r["case"] for r in rows):
        spec = CASES[case]
        lines += [
            f"### {case}: {spec['side']} x {spec['side']} grid, {spec['side'] ** 2:,} street points, k = {spec['k']}",
            "",
        ]
        parts = [(key, g) for key, g in groups.items() if key[0] == case]
        lines += [
            "| measurement | runs | status | objective | bound | coverage s | method / solve s | "
            "end to end s | wall s | CPU s | peak MiB |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for (_, _), g in parts:
            r0 = g[0]
            if r0.get("error") or r0.get("skipped"):
                lines.append(
                    f"| {r0.get('label')} | {len(g)} | {r0.get('error') or r0.get('skipped')} "
                    f"| | | | | | | | |"
                )
                continue
            solve = _med(g, "method_s") if _med(g, "method_s") is not None else _med(g, "spopt_s")
            if r0["kind"] == "profile":
                solve = _med(g, "mip_s")
            status = r0.get("status") or r0.get("mip_status") or ""
            lines.append(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |".format(
                    r0.get("label"),
                    len(g),
                    status,
                    _s(r0.get("objective", r0.get("mip_objective")), 6),
                    _s(r0.get("bound", r0.get("mip_bound")), 6),
                    _s(_med(g, "coverage_s")),
                    _s(solve),
                    _s(_med(g, "end_to_end_s")),
                    _s(_med(g, "wall_s")),
                    _s(_med(g, "cpu_s")),
                    _s(_med(g, "peak_rss_mb"), 0),
                )
            )
        lines.append("")
        lines += _details(case, parts)
    lines += _verdicts(rows)
    lines += ["", END]
    return "\n".join(lines)


def _load_range(rows) -> str:
    loads = [r["load_start"] for r in rows if r.get("load_start") is not None]
    return f"{min(loads):.1f}–{max(loads):.1f}" if loads else "unknown"


def _details(case: str, parts) -> list[str]:
    out = []
    for (_, _), g in parts:
        r0 = g[0]
        if r0.get("error") or r0.get("skipped"):
            continue
        if r0["kind"] == "coverage":
            out.append(
                f"- coverage construction ({r0['coverage_nnz']:,} (site, point) pairs, "
                f"{r0['conflict_pairs']:,} conflict pairs, {r0['cliques']:,} clique rows): bounded Dijkstra "
                f"{_s(_med(g, 'dijkstra_s'))} s, coverage matrix {_s(_med(g, 'coverage_matrix_s'))} s, conflicts "
                f"+ cliques {_s(_med(g, 'conflicts_cliques_s'))} s; building the graph and UE weights "
                f"{_s(_med(g, 'graph_s'))} s (not counted anywhere else)."
            )
        if r0["kind"] == "spopt":
            out.append(
                f"- {r0['label']} ({r0.get('solver')}, spopt {r0.get('spopt_version')}): dense cost matrix "
                f"{_s(_med(g, 'cost_matrix_s'))} s, `MCLP.from_cost_matrix` {_s(_med(g, 'build_s'))} s, "
                f"solve {_s(_med(g, 'solve_s'))} s; status {r0.get('status')}, objective "
                f"{_s(r0.get('objective'), 6)}, {r0.get('sites')} facilities."
            )
        if r0["kind"] == "profile":
            keys = (
                "coverage_data_s",
                "greedy_s",
                "matrix_build_s",
                "pyomo_build_s",
                "lp_ipx_s",
                "lp_ipx_presolve_off_s",
                "lp_pdlp_s",
                "mip_s",
                "log_presolve_s",
                "log_root_lp_done_s",
                "log_first_submip_incumbent_s",
                "log_solve_s",
            )
            parts_txt = ", ".join(
                f"{k[:-2]} {_s(_med(g, k))} s" for k in keys if _med(g, k) is not None
            )
            lp = next((v for v in ("lp_ipx", "lp_ipx_presolve_off") if r0.get(v + "_status")), None)
            lp_txt = (
                ""
                if lp is None
                else (
                    f"; root LP alone (IPX, no crossover{', presolve off' if 'off' in lp else ''}) "
                    f"{r0.get(lp + '_status')} at {_s(r0.get(lp + '_objective'), 6)} in {r0.get(lp + '_iterations')} "
                    f"iterations"
                )
            )
            mip_txt = (
                ""
                if r0.get("mip_status") is None
                else (
                    f"; MIP {r0.get('mip_status')} (restart after the root: {r0.get('log_restart')}, share of integer "
                    f"columns fixed {_s(r0.get('log_inactive_share'))}, nodes {r0.get('log_nodes')})"
                )
            )
            out.append(
                f"- profile: model {r0.get('rows'):,} rows x {r0.get('cols'):,} columns, {r0.get('nnz'):,} "
                f"nonzeros {r0.get('row_blocks')}; {parts_txt}{lp_txt}{mip_txt}."
            )
        if r0["kind"] == "dijkstra":
            out.append(
                f"- {r0['label']}: {_s(_med(g, 'dijkstra_s'))} s, {r0.get('pairs'):,} (source, node) pairs, "
                f"sum of distances {r0.get('checksum')} m, peak {_s(_med(g, 'peak_rss_mb'), 0)} MiB."
            )
            continue
        if r0["kind"] == "exact" and r0.get("reduction") == "lagrangian":
            kept = r0.get("kept_sites")
            if "meets the incumbent" in (r0.get("message") or ""):
                then = "meets the incumbent: optimal without a MIP (no HiGHS run)"
            else:
                then = (
                    f"keeps {kept if kept is None else f'{kept:,}'} of {r0['n']:,} sites and "
                    f"{r0.get('kept_points') or 0:,} points for HiGHS"
                )
            out.append(
                f"- {r0['label']}: incumbent (lazy greedy, 1-swap local search and the Lagrangian "
                f"heuristics, {r0.get('local_search_swaps')} swaps) {_s(r0.get('incumbent_value'), 6)} "
                f"({_s(_med(g, 'local_search_s'))} s of local search); Lagrangian bound "
                f"{_s(r0.get('lagrangian_bound'), 6)} ({_s(_med(g, 'lagrangian_s'))} s) {then}."
            )
        if r0["kind"] == "greedy" and r0.get("selection_s") is not None:
            out.append(
                f"- {r0['label']}: method {_s(_med(g, 'method_s'), 3)} s, of which validating the arrays "
                f"(`coverage_data`, once per call) {_s(_med(g, 'coverage_data_s'), 3)} s each time; the "
                f"selection alone {_s(_med(g, 'selection_s'), 3)} s (same sites: {r0.get('selection_same')})."
            )
        if r0.get("lagrangian_bound") is not None and r0.get("certified_gap") is not None:
            out.append(
                f"- {r0['label']}: objective {_s(r0.get('objective'), 6)}, submodularity bound "
                f"{_s(r0.get('submodular_bound', r0.get('bound')), 6)}, Lagrangian bound "
                f"{_s(r0.get('lagrangian_bound'), 6)} after {r0.get('lagrangian_iterations')} steps in "
                f"{_s(r0.get('lagrangian_s'))} s; certified gap "
                f"{100 * r0['certified_gap']:.2f} %."
            )
        phases = [
            (k_[len("peak_mb_after_") :], r0[k_]) for k_ in r0 if k_.startswith("peak_mb_after_")
        ]
        if phases and r0["n"] >= 1_000_000:
            out.append(
                "- peak resident memory after each phase: "
                + ", ".join(f"{p} {v:,.0f} MiB" for p, v in phases)
                + "."
            )
        if r0.get("check"):
            c = r0["check"]
            out.append(
                f"- independent check (scipy Dijkstra from the {c['drones']} sites, chunks of 16): covered "
                f"weight {_s(c['covered_weight'], 6)}, pairs closer than beta {c['pairs_within_beta']}, "
                f"{_s(r0.get('check_s'))} s."
            )
        if r0["kind"] == "exact" and r0.get("feasible") is not None:
            asked = (
                {
                    key: val
                    for key, val in CASES[case]["parts"][r0["part"]][1].items()
                    if key in ("solver_options", "threads", "backend", "time_limit", "reduction")
                }
                if "part" in r0
                else {}
            )
            out.append(
                f"- {r0['label']}: evaluator feasible = {r0['feasible']}, objective "
                f"{_s(r0.get('evaluated_objective'), 6)} (evaluation {_s(_med(g, 'evaluate_s'))} s, not "
                f"in the method time); arguments passed to the method: {asked or 'none'} (HiGHS options "
                f"on top of the method's default mip_lp_solver = ipm)."
            )
    return out + ([""] if out else [])


def _verdicts(rows) -> list[str]:
    def pick(case, label):
        return [
            r for r in rows if r["case"] == case and r.get("label") == label and not r.get("error")
        ]

    out = ["### Aims", ""]
    ex = pick("mclp-3600", "exact, beta = g_max")
    ex0 = pick("mclp-3600", "exact, beta = 0")
    for solver in ("CBC", "HiGHS (PuLP)"):
        sp_rows = [r for r in pick("mclp-3600", f"spopt MCLP, {solver}") if not r.get("skipped")]
        if ex and sp_rows:
            a, b, c = (
                _med(ex, "end_to_end_s"),
                _med(sp_rows, "end_to_end_s"),
                _med(ex0, "end_to_end_s"),
            )
            ca, cb = _med(ex, "cpu_s"), _med(sp_rows, "cpu_s")
            agree = ""
            if (
                ex0
                and sp_rows[0].get("objective") is not None
                and ex0[0].get("objective") is not None
            ):
                d = abs(ex0[0]["objective"] - sp_rows[0]["objective"])
                agree = (
                    f"; beta = 0 objectives {'agree' if d <= 1e-6 * max(1, abs(ex0[0]['objective'])) else 'DIFFER'} "
                    f"({_s(ex0[0]['objective'], 6)} vs {_s(sp_rows[0]['objective'], 6)})"
                )
            out.append(
                f"- exact kDD vs spopt MCLP ({solver}) at 3,600 points, end to end: {_s(a)} s (beta = g_max), "
                f"{_s(c)} s (beta = 0) vs {_s(b)} s: {b / a:.1f}x and {b / c:.1f}x faster "
                f"(process CPU seconds {_s(ca)} vs {_s(cb)}: {cb / ca:.1f}x); aim 30x: "
                f"{'met' if b / a >= 30 else 'missed'}{agree}."
            )
    per_seed = []
    for seed in (1, 2, 3, 4, 5):
        e = pick("mclp-3600-seeds", f"exact, beta = g_max, UE seed {seed}")
        e0 = pick("mclp-3600-seeds", f"exact, beta = 0, UE seed {seed}")
        pr = pick("mclp-3600-seeds", f"exact, beta = g_max, reduction = none, UE seed {seed}")
        sp_ = [
            r
            for r in pick("mclp-3600-seeds", f"spopt MCLP, CBC, UE seed {seed}")
            if not r.get("skipped")
        ]
        if e and sp_ and e0:
            agree = abs(e0[0]["objective"] - sp_[0]["objective"]) <= 1e-6 * max(
                1.0, abs(sp_[0]["objective"])
            )
            per_seed.append(
                (
                    seed,
                    sp_[0]["end_to_end_s"] / e[0]["end_to_end_s"],
                    sp_[0]["end_to_end_s"] / e0[0]["end_to_end_s"],
                    sp_[0]["end_to_end_s"] / pr[0]["end_to_end_s"] if pr else None,
                    sp_[0]["cpu_s"] / e[0]["cpu_s"],
                    agree,
                )
            )
    if per_seed:
        txt = "; ".join(
            f"seed {sd}: {a:.1f}x (beta = 0: {b:.1f}x, full model without site fixing: "
            f"{'–' if c is None else f'{c:.1f}x'}; CPU {d:.1f}x; beta = 0 objectives "
            f"{'agree' if ag else 'DIFFER'})"
            for sd, a, b, c, d, ag in per_seed
        )
        out.append(
            f"- the same comparison on five more UE seeds, one run each (spopt end to end / mobopt end to "
            f"end): {txt}; aim 30x met on {sum(1 for p in per_seed if p[1] >= 30)} of {len(per_seed)} seeds."
        )
    for label, what, verdict in (
        (
            "exact, beta = g_max",
            "exact kDD at 90,000 points",
            ("aim optimal within 120 s", "met", "missed"),
        ),
        (
            "exact, beta = g_max, reduction = none",
            "the same on the full model (reduction = none, no site fixing)",
            ("within 120 s", "yes", "no"),
        ),
    ):
        rows_ = pick("kdd-90000", label)
        if rows_:
            r = rows_[0]
            ok = r.get("status") == "optimal" and r.get("end_to_end_s", 1e9) <= 120
            out.append(
                f"- {what}: {r.get('status')} after {_s(r.get('end_to_end_s'))} s end to end (objective "
                f"{_s(r.get('objective'), 6)}, bound {_s(r.get('bound'), 6)}); {verdict[0]}: "
                f"{verdict[1] if ok else verdict[2]}."
            )
    lazy, plain = pick("greedy-90000", "greedy-lazy"), pick("greedy-90000", "greedy")
    if lazy and plain:
        same = lazy[0].get("objective") == plain[0].get("objective")
        out.append(
            f"- greedy-lazy vs greedy at 90,000 points: method {_s(_med(lazy, 'method_s'), 3)} s vs "
            f"{_s(_med(plain, 'method_s'), 3)} s ({_med(plain, 'method_s') / _med(lazy, 'method_s'):.1f}x); "
            f"the selection alone on validated arrays {_s(_med(lazy, 'selection_s'), 3)} s vs "
            f"{_s(_med(plain, 'selection_s'), 3)} s "
            f"({(_med(plain, 'selection_s') or 0) / max(_med(lazy, 'selection_s') or 1e-9, 1e-9):.1f}x); "
            f"same objective: {same}."
        )
    m = pick("greedy-1m", "greedy-lazy + bounds")
    if m:
        r = m[0]
        gib = (r.get("peak_rss_mb") or 0) / 1024
        ok = r.get("wall_s", 1e9) <= 600 and gib <= 8
        out.append(
            f"- 1,000,000 points: {_s(r.get('wall_s'))} s wall for the whole process (graph, coverage "
            f"{_s(r.get('coverage_s'))} s, greedy-lazy {_s(r.get('method_s'))} s, Lagrangian bound "
            f"{_s(r.get('lagrangian_s'))} s), peak {gib:.2f} GiB, certified gap "
            f"{100 * r.get('certified_gap', float('nan')):.2f} %; aim 10 min and 8 GiB: {'met' if ok else 'missed'}."
        )
    return out


def write_report(path: Path, block: str) -> None:
    text = path.read_text() if path.exists() else "# Drone deployment: speed\n\n"
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        tail = rest.split(END, 1)[1]
        text = head + block + tail
    else:
        text = text.rstrip() + "\n\n" + block + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m benchmarks.drones_speed", description=__doc__.split("\n")[0]
    )
    ap.add_argument(
        "--case",
        action="append",
        choices=sorted(CASES) + ["all"],
        help="case to run (repeatable; default: all but smoke)",
    )
    ap.add_argument(
        "--repeats", type=int, default=3, help="runs of each small measurement (median reported)"
    )
    ap.add_argument("--out", type=Path, help="markdown file whose generated block is replaced")
    ap.add_argument("--json", type=Path, help="write the raw rows here")
    ap.add_argument(
        "--only", metavar="TEXT", help="run only the measurements whose label contains TEXT"
    )
    ap.add_argument(
        "--inline",
        action="store_true",
        help="run the measurements in this process (no peak-memory isolation; for tests)",
    )
    ap.add_argument(
        "--from-json",
        type=Path,
        nargs="+",
        metavar="JSON",
        help="render the report from raw rows written by --json (no measurement)",
    )
    ap.add_argument("--one", nargs=2, metavar=("CASE", "PART"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        case, part = args.one[0], int(args.one[1])
        kind, opts = CASES[case]["parts"][part]
        row = run_part(case, kind, opts)
        print(RESULT_TAG + json.dumps(row, default=_json_default), flush=True)
        return 0
    if args.from_json:
        rows = [r for f in args.from_json for r in json.loads(f.read_text())]
    else:
        cases = args.case or list(DEFAULT_CASES)
        if "all" in cases:
            cases = list(DEFAULT_CASES)
        rows = run_cases(cases, max(1, args.repeats), inline=args.inline, only=args.only)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1, default=_json_default))
    block = render(rows, environment(), max(1, args.repeats))
    if args.out:
        write_report(args.out, block)
    else:
        print(block)
    return 0


def _json_default(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, float) and not math.isfinite(o):
        return str(o)
    return str(o)


if __name__ == "__main__":
    raise SystemExit(main())
