"""Time to proof of k-SVPP's ``exact`` (subset table) against the partition enumeration.

    python benchmarks/ksvpp_exact_speed.py [--ns 8,9,10,11,12] [--ks 2,3] [--vs 1,3,6] [--seeds 2]
        [--repeats 3] [--time-limit 60]

Each run is a fresh process (so the peak resident memory is the run's own): ``exact`` with the
time limit, and for n <= 9 the peer ``partitions`` (every partition x Held-Karp, cached) on the
same instance. Instances: ``generate_ksvpp(seed, n=n, speed=v, k=k)`` (the thesis's field,
uniform load). Prints one JSON line per run and a markdown table of medians.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

CHILD = r"""
import json, resource, sys, time
from mobopt import api
from mobopt.instances.svpp import generate_ksvpp
from mobopt.problems import instance_from_dict
n, k, v, seed, method, tl = sys.argv[1:7]
inst = instance_from_dict(generate_ksvpp(int(seed), n=int(n), speed=float(v), k=int(k)))
_ = inst.tangents
t0 = time.perf_counter()
r = api.solve(inst, method, time_limit=float(tl))
wall = time.perf_counter() - t0
print(json.dumps({"status": r.status.value, "objective": r.objective, "bound": r.bound,
                  "wall": wall, "verified": bool(r.verified),
                  "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def one(n, k, v, seed, method, tl):
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(n), str(k), str(v), str(seed), method, str(tl)],
        capture_output=True,
        text=True,
        check=True,
        env={"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "PATH": ""},
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ns", default="8,9,10,11,12")
    ap.add_argument("--ks", default="2,3")
    ap.add_argument("--vs", default="1,3,6")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--time-limit", type=float, default=60.0)
    a = ap.parse_args(argv)
    rows = []
    for n in [int(x) for x in a.ns.split(",")]:
        for k in [int(x) for x in a.ks.split(",")]:
            for v in [int(x) for x in a.vs.split(",")]:
                for seed in range(a.seeds):
                    methods = ["exact"] + (["partitions"] if n <= 9 else [])
                    for m in methods:
                        runs = [one(n, k, v, seed, m, a.time_limit) for _ in range(a.repeats)]
                        row = {
                            "n": n,
                            "k": k,
                            "v": v,
                            "seed": seed,
                            "method": m,
                            "status": [r["status"] for r in runs],
                            "objective": runs[0]["objective"],
                            "wall_median": statistics.median(r["wall"] for r in runs),
                            "rss_mb_max": max(r["rss_mb"] for r in runs),
                            "verified": all(r["verified"] for r in runs),
                        }
                        rows.append(row)
                        print(json.dumps(row), flush=True)
    print()
    print(
        "| n | k | runs | proven | exact: median s (max) | peak MB | partitions: median s | ratio |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for n in sorted({r["n"] for r in rows}):
        for k in sorted({r["k"] for r in rows}):
            ex = [r for r in rows if r["n"] == n and r["k"] == k and r["method"] == "exact"]
            pa = [r for r in rows if r["n"] == n and r["k"] == k and r["method"] == "partitions"]
            if not ex:
                continue
            proven = sum(all(s == "optimal" for s in r["status"]) for r in ex)
            t = [r["wall_median"] for r in ex]
            line = (
                f"| {n} | {k} | {len(ex)} | {proven} | {statistics.median(t):.2f} ({max(t):.2f}) | "
                f"{max(r['rss_mb_max'] for r in ex):.0f} |"
            )
            if pa:
                tp = [r["wall_median"] for r in pa]
                ratios = [b["wall_median"] / a["wall_median"] for a, b in zip(ex, pa)]
                line += f" {statistics.median(tp):.2f} | {statistics.median(ratios):.2f} |"
            else:
                line += " — | — |"
            print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
