"""k-SVPP part of the gap study, against the bounds of k-SVPP's ``exact`` method.

    python benchmarks/ksvpp_gaps.py run --out FOLDER [--ns 10,20,30,40,50] [--vs 1,2,3,4,5,6]
        [--instances 2]
    python benchmarks/ksvpp_gaps.py tables --out FOLDER

Instances as in the SVPP gap study: instance i of cell (n, v) is ``generate_svpp`` with seed
1000 n + 100 v + i, uniform load 0.02 MB, read as ``k-svpp`` with k = 2 and 3. Per instance and k:
``k-splitour``, ``k-svpp-thesis`` and the default ``k-svpp`` (every result through the evaluator),
the old bound (the farthest round trip, which every heuristic result carries), the bounds of
``exact`` (the sum bound over k and the partition bound over 10 far-apart sensors, capped at 3 s),
and for n <= 12 the proven optimum (``exact``: the subset table). One JSON file per task, written
atomically, so a cut run resumes where it stopped.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

from mobopt import api
from mobopt.instances.svpp import generate_svpp
from mobopt.problems import instance_from_dict
from mobopt.solvers import ksvpp as K

HEURISTICS = ("k-splitour", "k-svpp-thesis", "k-svpp")


def seed_of(n, v, i):
    return 1000 * int(n) + 100 * int(v) + int(i)


def task(n, v, i, k):
    doc = generate_svpp(seed_of(n, v, i), n=n, speed=float(v), load="uniform", data=0.02)
    inst = instance_from_dict(dict(doc, problem="k-svpp", k=k))
    row = {"n": n, "v": v, "i": i, "k": k, "seed": seed_of(n, v, i)}
    ok = True
    for m in HEURISTICS:
        r = api.solve(inst, m)
        row[m] = r.objective
        row[m + "_s"] = r.wall_time
        ok &= bool(r.verified)
    t0 = time.perf_counter()
    row["old_bound"] = K.ksvpp_lower_bound(inst)
    row["sum_bound"] = K.sum_lower_bound(inst, time_limit=10.0) / k
    t1 = time.perf_counter()
    row["partition_bound"] = K.partition_bound(inst, size=10, deadline=time.perf_counter() + 3.0)[0]
    row["partition_s"] = time.perf_counter() - t1
    row["new_bound"] = max(row["old_bound"], row["sum_bound"], row["partition_bound"])
    row["bounds_s"] = time.perf_counter() - t0
    if n <= 12:
        r = api.solve(inst, "exact")
        ok &= bool(r.verified) and r.status.value == "optimal"
        row["optimum"] = r.objective
        row["optimum_s"] = r.wall_time
    row["verified"] = ok
    return row


def run(out, ns, vs, instances):
    out.mkdir(parents=True, exist_ok=True)
    for i in range(instances):
        for n in ns:
            for v in vs:
                for k in (2, 3):
                    f = out / f"n{n}_v{v}_i{i}_k{k}.json"
                    if f.exists():
                        continue
                    row = task(n, v, i, k)
                    tmp = f.with_suffix(".tmp")
                    tmp.write_text(json.dumps(row))
                    os.replace(tmp, f)
                    print(f.name, round(row["k-svpp"], 1), round(row["new_bound"], 1), flush=True)


def _trio(xs):
    if not xs:
        return "—"
    xs = sorted(xs)
    return f"{100 * statistics.median(xs):.1f} / {100 * xs[-1]:.1f}"


def tables(out):
    rows = [json.loads(p.read_text()) for p in sorted(out.glob("*.json"))]
    cells = {}
    for r in rows:
        cells.setdefault((r["n"], r["v"], r["k"]), []).append(r)
    lines = [
        "| n | v | k | inst. | `k-svpp` vs old bound | vs new bound | vs optimum | "
        "new bound below optimum | which bound is best (rt / sum / partition) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for (n, v, k), rs in sorted(cells.items()):
        g_old = [r["k-svpp"] / r["old_bound"] - 1 for r in rs]
        g_new = [r["k-svpp"] / r["new_bound"] - 1 for r in rs]
        g_opt = [r["k-svpp"] / r["optimum"] - 1 for r in rs if "optimum" in r]
        b_opt = [1 - r["new_bound"] / r["optimum"] for r in rs if "optimum" in r]
        best = [0, 0, 0]
        for r in rs:
            b = [r["old_bound"], r["sum_bound"], r["partition_bound"]]
            best[b.index(max(b))] += 1
        lines.append(
            f"| {n} | {v} | {k} | {len(rs)} | {_trio(g_old)} | {_trio(g_new)} | {_trio(g_opt)} | "
            f"{_trio(b_opt)} | {best[0]} / {best[1]} / {best[2]} |"
        )
    ok = all(r["verified"] for r in rows)
    lines.append("")
    lines.append(f"{len(rows)} tasks; every result verified: {ok}.")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("run", "tables"))
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--ns", default="10,20,30,40,50")
    ap.add_argument("--vs", default="1,2,3,4,5,6")
    ap.add_argument("--instances", type=int, default=2)
    a = ap.parse_args(argv)
    if a.what == "run":
        ns = [int(x) for x in a.ns.split(",")]
        vs = [int(x) for x in a.vs.split(",")]
        run(a.out, ns, vs, a.instances)
    else:
        print(tables(a.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
