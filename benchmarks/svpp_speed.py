"""SVPP / k-SVPP speed and quality benchmark (report: docs/benchmarks/svpp.md).

    python -m benchmarks.svpp_speed [--part dp,pipeline,exact,gaps,ksvpp,study,tables]
                                           [--instances 20] [--exact-n 8,10,12,15] [--exact-seeds 3]
                                           [--exact-time 300] [--json OUT.json]
                                           [--out FOLDER] [--workers 2]

Parts: ``dp`` — the fixed-order direction DP on 10,000 circles (a jittered 100 x 100 grid visited
by a comb-shaped order whose every leg is clear), the leg geometry timed apart from the DP;
``pipeline`` — the thesis pipeline (FGM order + DP) at n = 50 end to end (generation, reading,
leg geometry, method, evaluator), without the bound, with the exact-TSP bound and with its
subtour-LP bound; ``exact`` — MILP (``exact``) and Held–Karp wall times by n; ``gaps`` — the
older, smaller gap table; ``study`` — the gap study (:func:`run_study`: 20 instances per (n, v),
one JSON file per task in ``--out``, resumable, ``--workers`` processes; the bundled suite
``mobopt bench svpp`` runs the same sweep through the benchmark harness, with Dask); ``tables`` — its tables
(:func:`study_tables`, :func:`study_markdown`); ``ksvpp`` — k-SVPP (corrected), k-SVPP as printed
and viable k-SPLITOUR on n = 50, k = 3.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time

import numpy as np

from mobopt import api
from mobopt.instances.svpp import generate_ksvpp, generate_svpp
from mobopt.problems import instance_from_dict


def _grid_comb(side_n=100, spacing=10.0, R=2.0, seed=0):
    rng = np.random.default_rng(seed)
    pts = {}
    for r in range(side_n):
        for c in range(side_n):
            pts[(r, c)] = (c * spacing + rng.uniform(-1, 1), r * spacing + rng.uniform(-1, 1))
    order = [(0, c) for c in range(side_n)]
    for r in range(1, side_n):
        cols = range(side_n - 1, 0, -1) if r % 2 == 1 else range(1, side_n)
        order += [(r, c) for c in cols]
    order += [(r, 0) for r in range(side_n - 1, 0, -1)]
    sensors = [
        {
            "id": k,
            "x": float(pts[key][0]),
            "y": float(pts[key][1]),
            "reading_length": float(rng.uniform(0, 10)),
        }
        for k, key in enumerate(order)
    ]
    return instance_from_dict({"problem": "svpp", "turn_radius": R, "sensors": sensors})


def bench_dp(repeats=5):
    from mobopt.solvers.svpp import _cycle_dp, _start_dir, _transitions, solution_of

    inst = _grid_comb()
    order = np.arange(inst.n)
    t0 = time.perf_counter()
    legs = inst.legs(order, np.roll(order, -1))
    t_geo = time.perf_counter() - t0
    times = []
    for _ in range(repeats):
        t1 = time.perf_counter()
        T = _transitions(
            inst.R,
            inst.ell[order],
            legs.length,
            legs.phi_out,
            legs.phi_in,
            _start_dir(inst),
            inst.start_angle,
        )
        cost, pairs = _cycle_dp(T)
        times.append(time.perf_counter() - t1)
    t2 = time.perf_counter()
    from mobopt.solvers.svpp import dp_order

    cost2, dirs = dp_order(inst, order)
    t_total = time.perf_counter() - t2
    sol = solution_of(inst, order, dirs)
    t3 = time.perf_counter()
    ev = api.get_problem("svpp").evaluate(inst, sol) if hasattr(api, "get_problem") else None
    t_eval = time.perf_counter() - t3
    return {
        "n": int(inst.n),
        "legs_geometry_s": t_geo,
        "dp_s_median": statistics.median(times),
        "dp_order_total_s": t_total,
        "length": float(cost),
        "evaluator_s": t_eval,
        "verified": bool(ev.feasible) if ev is not None else None,
    }


def bench_pipeline(instances=20, n=50, speed=3.0):
    """The thesis pipeline at n = 50 end to end: generate, read, leg geometry (tangents, clearance,
    routes round blocking circles), FGM order + DP + path, the evaluator; then the same with the
    certified bound (exact TSP capped at 10 s, and its subtour LP only). Each instance is built
    afresh, so the geometry is always part of the time."""
    rows = []
    for seed in range(instances):
        t0 = time.perf_counter()
        inst = instance_from_dict(generate_svpp(seed, n=n, speed=speed, load="uniform", data=0.02))
        t1 = time.perf_counter()
        _ = inst.tangents
        t2 = time.perf_counter()
        a = api.solve(inst, "thesis", bound=False)
        t3 = time.perf_counter()
        b = api.solve(inst, "thesis", bound=True)
        c = api.solve(inst, "thesis", bound=True, bound_tsp="subtour-lp")
        rows.append(
            {
                "seed": seed,
                "generate_read_s": t1 - t0,
                "geometry_s": t2 - t1,
                "routes": len(inst.routes),
                "no_bound_s": a.wall_time,
                "end_to_end_s": t3 - t0,
                "end_to_end_with_bound_s": (t2 - t0) + b.wall_time,
                "end_to_end_with_lp_bound_s": (t2 - t0) + c.wall_time,
                "with_bound_s": b.wall_time,
                "with_lp_bound_s": c.wall_time,
                "length": a.objective,
                "bound": b.bound,
                "lp_bound": c.bound,
                "bound_exact": b.metrics.get("tsp_w_optimal"),
                "verified": a.verified and b.verified and c.verified,
            }
        )
    keys = (
        "generate_read_s",
        "geometry_s",
        "no_bound_s",
        "end_to_end_s",
        "with_bound_s",
        "with_lp_bound_s",
        "end_to_end_with_bound_s",
        "end_to_end_with_lp_bound_s",
    )
    out = {
        "n": n,
        "speed": speed,
        "rows": rows,
        "verified": all(r["verified"] for r in rows),
        "median_length": statistics.median(r["length"] for r in rows if r["length"] is not None),
        "median_routes": statistics.median(r["routes"] for r in rows),
        "bound_ratio_lp_to_exact_median": statistics.median(
            r["lp_bound"] / r["bound"] for r in rows
        ),
        "bound_ratio_lp_to_exact_min": min(r["lp_bound"] / r["bound"] for r in rows),
        "bound_exact_all": all(r["bound_exact"] for r in rows),
    }
    for k in keys:
        out["median_" + k] = statistics.median(r[k] for r in rows)
        out["max_" + k] = max(r[k] for r in rows)
    return out


def bench_exact(ns=(8, 10, 12, 15), seeds=3, time_limit=300.0):
    rows = []
    for n in ns:
        for seed in range(seeds):
            inst = instance_from_dict(generate_svpp(100 + seed, n=n, speed=3.0, load="r-low"))
            row = {"n": n, "seed": seed}
            if n <= 11:
                h = api.solve(inst, "held-karp")
                row.update(hk_s=h.wall_time, hk_obj=h.objective)
            e = api.solve(inst, "exact", time_limit=time_limit)
            row.update(
                milp_s=e.wall_time,
                milp_status=e.status.value,
                milp_obj=e.objective,
                milp_gap=e.mip_gap,
                rounds=e.metrics.get("rounds"),
                cuts=e.metrics.get("cuts"),
            )
            if "hk_obj" in row and e.objective is not None:
                row["agree"] = math.isclose(row["hk_obj"], e.objective, rel_tol=1e-7)
            rows.append(row)
            print(row, file=sys.stderr, flush=True)
    return rows


def bench_gaps(ns=(10, 20, 30, 40, 50), vs=(1, 2, 3, 4, 5, 6), instances=20):
    out = []
    for n in ns:
        for v in vs:
            cell = {
                "n": n,
                "v": v,
                "thesis": [],
                "thesis-exact-order": [],
                "local-search": [],
                "ref": [],
            }
            for seed in range(instances):
                inst = instance_from_dict(
                    generate_svpp(
                        1000 * n + 10 * v + seed, n=n, speed=float(v), load="uniform", data=0.02
                    )
                )
                if n <= 10:
                    ref = api.solve(inst, "held-karp").objective
                    kind = "optimum"
                else:
                    ref = None
                    kind = "bound"
                for m in ("thesis", "thesis-exact-order", "local-search"):
                    r = api.solve(inst, m, time_limit=12)
                    if ref is None:
                        ref = r.bound
                    cell[m].append(r.objective / ref - 1 if r.objective else None)
                cell["ref"].append(kind)
            summary = {"n": n, "v": v, "reference": cell["ref"][0]}
            for m in ("thesis", "thesis-exact-order", "local-search"):
                g = [x for x in cell[m] if x is not None]
                summary[m] = {
                    "mean": statistics.mean(g) if g else None,
                    "max": max(g) if g else None,
                    "solved": len(g),
                    "of": len(cell[m]),
                }
            out.append(summary)
            print(summary, file=sys.stderr, flush=True)
    return out


def bench_ksvpp(instances=20, n=50, k=3):
    rows = []
    for seed in range(instances):
        inst = instance_from_dict(
            generate_ksvpp(seed, n=n, speed=3.0, load="uniform", data=0.02, k=k)
        )
        res = {m: api.solve(inst, m) for m in ("k-svpp", "k-svpp-thesis", "k-splitour")}
        rows.append(
            {
                "seed": seed,
                **{m: r.objective for m, r in res.items()},
                "bound": res["k-svpp"].bound,
                "verified": all(r.verified for r in res.values()),
            }
        )

    def rel(a, b):
        return [r[a] / r[b] - 1 for r in rows if r[a] and r[b]]

    return {
        "n": n,
        "k": k,
        "rows": rows,
        "thesis_vs_splitour_mean": statistics.mean(rel("k-svpp-thesis", "k-splitour")),
        "thesis_vs_splitour_worst": max(rel("k-svpp-thesis", "k-splitour")),
        "corrected_vs_splitour_mean": statistics.mean(rel("k-svpp", "k-splitour")),
        "corrected_vs_splitour_worst": max(rel("k-svpp", "k-splitour")),
    }


# ---------------------------------------------------------------------------------------------
# the gap study: 20 instances per (n, v), resumable, one JSON file per task


STUDY_N = (10, 20, 30, 40, 50)
STUDY_V = (1, 2, 3, 4, 5, 6)
#: Wall-clock cap per step of a study task (exact ATSP order, order local search, certified bound).
STUDY_CAP = 10.0


def study_seed(n, v, i):
    """Instance seed of the i-th instance of cell (n, v) (distinct over the whole study)."""
    return 1000 * int(n) + 100 * int(v) + int(i)


def study_doc(n, v, i):
    return generate_svpp(study_seed(n, v, i), n=int(n), speed=float(v), load="uniform", data=0.02)


def study_tasks(
    ns=STUDY_N, vs=STUDY_V, instances=20, kexact_n=10, kexact_instances=5, extra_instances=20
):
    """Tasks in instance-major order (every cell gains an instance before any gains two), so a cut
    run leaves balanced cells: first the main tasks (``svpp``) of every instance, then the exact
    k-SVPP references (n <= ``kexact_n``, the first ``kexact_instances`` of each cell), then the
    costlier extras (``extra``: order local search, k-SVPP with local-search re-planning)."""
    tasks = [("svpp", n, v, i) for i in range(instances) for n in ns for v in vs]
    tasks += [
        ("kexact", n, v, i)
        for i in range(min(instances, kexact_instances))
        for n in ns
        if n <= kexact_n
        for v in vs
    ]
    tasks += [
        ("extra", n, v, i) for i in range(min(instances, extra_instances)) for n in ns for v in vs
    ]
    return tasks


def _svpp_task(n, v, i):
    """The main task: geometry, ``thesis`` (FGM order), ``thesis-exact-order``, the certified bound
    (exact TSP capped at :data:`STUDY_CAP`, and its subtour LP), the Held–Karp optimum for
    n <= 11; for k = 2, 3 on the same circles: ``k-splitour``, ``k-svpp-thesis`` and ``k-svpp``
    with ``replan: thesis``. Every result goes through the evaluator."""
    from mobopt.solvers.ksvpp import ksvpp_lower_bound
    from mobopt.solvers.svpp import lower_bound

    doc = study_doc(n, v, i)
    t0 = time.perf_counter()
    inst = instance_from_dict(doc)
    _ = inst.tangents
    row = {
        "kind": "svpp",
        "n": n,
        "v": v,
        "i": i,
        "seed": study_seed(n, v, i),
        "geometry_s": time.perf_counter() - t0,
        "routes": len(inst.routes),
    }
    ok = True
    for m in ("thesis", "thesis-exact-order"):
        r = api.solve(inst, m, bound=False, time_limit=None if m == "thesis" else STUDY_CAP)
        row[m] = r.objective
        row[m + "_s"] = r.wall_time
        ok &= bool(r.verified) or r.objective is None
    t1 = time.perf_counter()
    b, info = lower_bound(inst, time_limit=STUDY_CAP)
    row.update(
        bound=b,
        bound_s=time.perf_counter() - t1,
        bound_exact_tsp=bool(info.get("tsp_w_optimal", True)),
    )
    t1 = time.perf_counter()
    b, info = lower_bound(inst, time_limit=STUDY_CAP, tsp="subtour-lp")
    row.update(lp_bound=b, lp_bound_s=time.perf_counter() - t1)
    if n <= 11:
        r = api.solve(inst, "held-karp")
        row.update(optimum=r.objective, optimum_s=r.wall_time)
        ok &= bool(r.verified)
    for k in (2, 3):
        ki = instance_from_dict(dict(doc, problem="k-svpp", k=k))
        row[f"k{k}_lower_bound"] = float(ksvpp_lower_bound(ki))
        for m, opts, name in (
            ("k-splitour", {}, "k-splitour"),
            ("k-svpp-thesis", {}, "k-svpp-thesis"),
            ("k-svpp", {"replan": "thesis"}, "k-svpp-replan-thesis"),
        ):
            r = api.solve(ki, m, **opts)
            row[f"k{k}_{name}"] = r.objective
            row[f"k{k}_{name}_s"] = r.wall_time
            ok &= bool(r.verified) or r.objective is None
    row["verified"] = ok
    return row


def _extra_task(n, v, i):
    """The costlier methods: ``local-search`` (capped at :data:`STUDY_CAP`) and the default
    ``k-svpp`` (local-search re-planning) for k = 2, 3."""
    doc = study_doc(n, v, i)
    inst = instance_from_dict(doc)
    row = {"kind": "extra", "n": n, "v": v, "i": i, "seed": study_seed(n, v, i)}
    r = api.solve(inst, "local-search", bound=False, time_limit=STUDY_CAP)
    row.update({"local-search": r.objective, "local-search_s": r.wall_time})
    ok = bool(r.verified) or r.objective is None
    for k in (2, 3):
        r = api.solve(instance_from_dict(dict(doc, problem="k-svpp", k=k)), "k-svpp")
        row[f"k{k}_k-svpp"] = r.objective
        row[f"k{k}_k-svpp_s"] = r.wall_time
        ok &= bool(r.verified) or r.objective is None
    row["verified"] = ok
    return row


def _kexact_task(n, v, i):
    """Exact k-SVPP for k = 2 and 3 from one table: Held–Karp on the base plus every subset of
    sensors, then the best partition into k blocks (the enumeration of ``k-svpp``'s ``exact``,
    sharing the cluster optima between the two k)."""
    from mobopt.solvers.ksvpp import _partitions
    from mobopt.solvers.svpp import held_karp

    doc = study_doc(n, v, i)
    inst = instance_from_dict(doc)
    t0 = time.perf_counter()
    sensors = list(range(1, inst.n))
    cost = {}
    for mask in range(1, 1 << len(sensors)):
        block = [s for b, s in enumerate(sensors) if mask >> b & 1]
        cost[frozenset(block)] = held_karp(inst, [0] + block)[0]
    row = {"kind": "kexact", "n": n, "v": v, "i": i, "seed": study_seed(n, v, i)}
    for k in (2, 3):
        row[f"k{k}_optimum"] = min(
            max(cost[frozenset(b)] for b in part) for part in _partitions(sensors, k)
        )
    row["kexact_s"] = time.perf_counter() - t0
    return row


def _task_name(task):
    kind, n, v, i = task
    return f"{kind}-n{n}-v{v}-i{i:02d}"


def _study_worker(out_dir, tasks):
    import os

    done = 0
    for task in tasks:
        name = _task_name(task)
        res, claim = os.path.join(out_dir, name + ".json"), os.path.join(out_dir, name + ".claim")
        if os.path.exists(res):
            continue
        try:
            fd = os.open(claim, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            continue  # another worker has it
        os.close(fd)
        kind, n, v, i = task
        try:
            row = {"svpp": _svpp_task, "extra": _extra_task, "kexact": _kexact_task}[kind](n, v, i)
        except Exception as exc:  # keep going; the failure is recorded
            row = {"kind": kind, "n": n, "v": v, "i": i, "error": repr(exc)}
        tmp = res + ".tmp"
        with open(tmp, "w") as fh:
            json.dump(row, fh, default=str)
        os.replace(tmp, res)
        os.remove(claim)
        done += 1
        print(name, "done", flush=True)
    return done


def run_study(out_dir, workers=2, instances=20, ns=STUDY_N, vs=STUDY_V):
    """Run (or resume) the study into ``out_dir``: one JSON file per task, written atomically;
    a task is claimed by an exclusive ``.claim`` file, so several invocations may share the folder.
    Claims left by a killed run must be removed before resuming (``clear_claims``)."""
    import multiprocessing as mp
    import os

    os.makedirs(out_dir, exist_ok=True)
    tasks = study_tasks(ns, vs, instances)
    if workers <= 1:
        return _study_worker(out_dir, tasks)
    with mp.get_context("spawn").Pool(workers) as pool:
        return sum(pool.starmap(_study_worker, [(out_dir, tasks)] * workers))


def clear_claims(out_dir):
    import glob
    import os

    for f in glob.glob(os.path.join(out_dir, "*.claim")):
        os.remove(f)


def _pct(xs, q):
    xs = sorted(xs)
    if not xs:
        return None
    k = (len(xs) - 1) * q
    lo, hi = math.floor(k), math.ceil(k)
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


def _stats(g):
    return {
        "median": _pct(g, 0.5),
        "p90": _pct(g, 0.9),
        "max": max(g) if g else None,
        "min": min(g) if g else None,
        "count": len(g),
    }


def study_tables(out_dir):
    """Per (n, v): the instances done, the reference (the Held–Karp optimum, else the certified
    bound), median / p90 / max gap of each SVPP method against it, how far the bound lies below the
    optimum (n = 10) and the subtour-LP bound below the exact one; k-SVPP methods against
    k-SPLITOUR on the same instances and, where computed, against the exact k-SVPP optimum."""
    import glob
    import os

    rows = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(out_dir, "*.json")))]
    by = {
        kind: {
            (r["n"], r["v"], r["i"]): r for r in rows if r.get("kind") == kind and "error" not in r
        }
        for kind in ("svpp", "extra", "kexact")
    }
    errors = [r for r in rows if "error" in r]
    cells = {}
    for key, r in by["svpp"].items():
        cells.setdefault(key[:2], []).append(r)
    out = {"errors": errors, "cells": []}
    for (n, v), rs in sorted(cells.items()):
        rs = sorted(rs, key=lambda r: r["i"])
        ex = [by["extra"].get((n, v, r["i"])) for r in rs]
        ke = [by["kexact"].get((n, v, r["i"])) for r in rs]

        def ref(r):
            return r.get("optimum") or r["bound"]

        c = {
            "n": n,
            "v": v,
            "instances": len(rs),
            "verified": all(r["verified"] for r in rs) and all(e["verified"] for e in ex if e),
            "reference": "optimum" if all(r.get("optimum") for r in rs) else "bound",
            "bound_exact_tsp": sum(r["bound_exact_tsp"] for r in rs),
            "extra_instances": sum(e is not None for e in ex),
            "kexact_instances": sum(e is not None for e in ke),
        }
        for m in ("thesis", "thesis-exact-order"):
            c[m] = _stats([r[m] / ref(r) - 1 for r in rs if r[m]])
        c["local-search"] = _stats(
            [e["local-search"] / ref(r) - 1 for r, e in zip(rs, ex) if e and e["local-search"]]
        )
        if c["reference"] == "optimum":
            c["bound_below_optimum"] = _stats([1 - r["bound"] / r["optimum"] for r in rs])
        c["lp_bound_below_bound"] = _stats(
            [1 - r["lp_bound"] / r["bound"] for r in rs if "lp_bound" in r]
        )
        for k in (2, 3):
            for name in ("k-svpp-thesis", "k-svpp-replan-thesis"):
                c[f"k{k}_{name}_vs_splitour"] = _stats(
                    [
                        r[f"k{k}_{name}"] / r[f"k{k}_k-splitour"] - 1
                        for r in rs
                        if r[f"k{k}_{name}"] and r[f"k{k}_k-splitour"]
                    ]
                )
            c[f"k{k}_k-svpp_vs_splitour"] = _stats(
                [
                    e[f"k{k}_k-svpp"] / r[f"k{k}_k-splitour"] - 1
                    for r, e in zip(rs, ex)
                    if e and e[f"k{k}_k-svpp"]
                ]
            )
            if any(ke):
                for name in ("k-splitour", "k-svpp-thesis", "k-svpp-replan-thesis"):
                    c[f"k{k}_{name}_vs_optimum"] = _stats(
                        [
                            r[f"k{k}_{name}"] / q[f"k{k}_optimum"] - 1
                            for r, q in zip(rs, ke)
                            if q and r[f"k{k}_{name}"]
                        ]
                    )
                c[f"k{k}_k-svpp_vs_optimum"] = _stats(
                    [
                        e[f"k{k}_k-svpp"] / q[f"k{k}_optimum"] - 1
                        for e, q in zip(ex, ke)
                        if q and e and e[f"k{k}_k-svpp"]
                    ]
                )
        c["seconds_main_task_median"] = _pct(
            [
                r["geometry_s"] + r["bound_s"] + r["thesis_s"] + r["thesis-exact-order_s"]
                for r in rs
            ],
            0.5,
        )
        c["bound_s"] = _stats([r["bound_s"] for r in rs])
        c["lp_bound_s"] = _stats([r["lp_bound_s"] for r in rs if "lp_bound_s" in r])
        out["cells"].append(c)
    return out


def study_markdown(tables) -> str:
    """The report's tables (gaps in %, median / p90 / max) from :func:`study_tables`."""

    def f(st, key):
        x = st.get(key) if st else None
        return "—" if x is None else f"{100 * x:.1f}"

    def trio(st):
        return (
            " / ".join(f(st, k) for k in ("median", "p90", "max"))
            if st and st.get("count")
            else "—"
        )

    lines = [
        "| n | v | inst. | reference | `thesis` (FGM order) | `thesis-exact-order` | `local-search` (inst.) |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in tables["cells"]:
        lines.append(
            f"| {c['n']} | {c['v']} | {c['instances']} | {c['reference']} | {trio(c['thesis'])} | "
            f"{trio(c['thesis-exact-order'])} | {trio(c['local-search'])} ({c['local-search']['count']}) |"
        )
    lines += [
        "",
        "| n | v | k | `k-svpp-thesis` | `k-svpp`, replan thesis | `k-svpp` (default; inst.) |",
        "|---|---|---|---|---|---|",
    ]
    for c in tables["cells"]:
        for k in (2, 3):
            lines.append(
                f"| {c['n']} | {c['v']} | {k} | {trio(c[f'k{k}_k-svpp-thesis_vs_splitour'])} | "
                f"{trio(c[f'k{k}_k-svpp-replan-thesis_vs_splitour'])} | "
                f"{trio(c[f'k{k}_k-svpp_vs_splitour'])} ({c[f'k{k}_k-svpp_vs_splitour']['count']}) |"
            )
    lines += [
        "",
        "| n | v | bound below the optimum (n = 10) | subtour-LP bound below the exact one | "
        "exact TSP proved | bound time: exact TSP (median / max) | subtour LP (median) |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in tables["cells"]:
        b = trio(c.get("bound_below_optimum"))
        lines.append(
            f"| {c['n']} | {c['v']} | {b} | {trio(c['lp_bound_below_bound'])} | "
            f"{c['bound_exact_tsp']} of {c['instances']} | {c['bound_s']['median']:.2f} s / "
            f"{c['bound_s']['max']:.2f} s | {c['lp_bound_s']['median']:.2f} s |"
        )
    kx = [c for c in tables["cells"] if c.get("kexact_instances")]
    if kx:
        lines += [
            "",
            "| n | v | k | inst. | `k-splitour` | `k-svpp-thesis` | `k-svpp`, replan thesis | "
            "`k-svpp` (default; inst.) |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for c in kx:
            for k in (2, 3):
                d = c.get(f"k{k}_k-svpp_vs_optimum") or {}
                lines.append(
                    f"| {c['n']} | {c['v']} | {k} | {c['kexact_instances']} | "
                    f"{trio(c[f'k{k}_k-splitour_vs_optimum'])} | {trio(c[f'k{k}_k-svpp-thesis_vs_optimum'])} | "
                    f"{trio(c[f'k{k}_k-svpp-replan-thesis_vs_optimum'])} | {trio(d)} ({d.get('count', 0)}) |"
                )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--part", default="dp,pipeline,exact,gaps,ksvpp")
    ap.add_argument("--instances", type=int, default=20)
    ap.add_argument("--exact-n", default="8,10,12,15")
    ap.add_argument("--exact-seeds", type=int, default=3)
    ap.add_argument("--exact-time", type=float, default=300.0)
    ap.add_argument("--gap-n", default="10,20,30,40,50")
    ap.add_argument("--gap-v", default="1,2,3,4,5,6")
    ap.add_argument("--json", default=None)
    ap.add_argument("--out", default="svpp-study", help="folder of the study's per-task files")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    parts = a.part.split(",")
    res: dict = {}
    if "dp" in parts:
        res["dp"] = bench_dp()
        print(json.dumps(res["dp"]), flush=True)
    if "pipeline" in parts:
        res["pipeline"] = bench_pipeline(a.instances)
        print(json.dumps({k: v for k, v in res["pipeline"].items() if k != "rows"}), flush=True)
    if "exact" in parts:
        res["exact"] = bench_exact(
            tuple(int(x) for x in a.exact_n.split(",")), a.exact_seeds, a.exact_time
        )
    if "gaps" in parts:
        res["gaps"] = bench_gaps(
            tuple(int(x) for x in a.gap_n.split(",")),
            tuple(int(x) for x in a.gap_v.split(",")),
            a.instances,
        )
    if "ksvpp" in parts:
        res["ksvpp"] = bench_ksvpp(a.instances)
        print(json.dumps({k: v for k, v in res["ksvpp"].items() if k != "rows"}), flush=True)
    if "study" in parts:
        run_study(
            a.out,
            a.workers,
            a.instances,
            tuple(int(x) for x in a.gap_n.split(",")),
            tuple(int(x) for x in a.gap_v.split(",")),
        )
    if "tables" in parts:
        res["tables"] = study_tables(a.out)
        print(json.dumps(res["tables"], indent=1), flush=True)
        print(study_markdown(res["tables"]), flush=True)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(res, fh, indent=1, default=str)
    return 0


if __name__ == "__main__":
    sys.exit(main())
