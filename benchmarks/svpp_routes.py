"""How much the route slots change the SVPP optimum, and what they cost.

For generated instances on a small field (where blocking elements are common) it solves each
instance exactly twice with Held-Karp: over one leg per direction pair (the direct tangent when
clear, else the shortest route: the model mobopt solved before) and over every leg slot
(:attr:`mobopt.instances.svpp.SvppInstance.leg_options`), and records both lengths, the number
of slots, the time to list them and the certified TSP bound. Run::

    python benchmarks/svpp_routes.py --n 6 --seeds 10 --side 60 --obstacles 0 3 -o routes.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from mobopt.instances.svpp import generate_svpp
from mobopt.problems import instance_from_dict
from mobopt.solvers import svpp as S


def run(n, seeds, side, obstacle_counts, speed):
    rows = []
    for ob in obstacle_counts:
        for seed in range(seeds):
            doc = generate_svpp(seed, n=n, speed=speed, obstacles=ob, side=side, load="r-low")
            inst = instance_from_dict(doc)
            t0 = time.perf_counter()
            opts = inst.leg_options
            t1 = time.perf_counter()
            one = S.held_karp(inst)[0]
            t2 = time.perf_counter()
            full = S.held_karp(inst, routes=True)[0]
            t3 = time.perf_counter()
            lb = S.lower_bound(inst)[0]
            rows.append(
                {
                    "seed": seed,
                    "obstacles": ob,
                    "n": n,
                    "speed": speed,
                    "one_leg_per_pair": one,
                    "all_slots": full,
                    "excess_pct": 100 * (one - full) / full,
                    "bound_gap_pct": 100 * (full - lb) / full,
                    "slots": int(opts.K) * 4,
                    "options_s": t1 - t0,
                    "hk_one_s": t2 - t1,
                    "hk_slots_s": t3 - t2,
                }
            )
            print(json.dumps(rows[-1]), flush=True)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=6)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--side", type=float, default=60.0)
    ap.add_argument("--speed", type=float, default=3.0)
    ap.add_argument("--obstacles", type=int, nargs="+", default=[0, 3])
    ap.add_argument("-o", "--output")
    a = ap.parse_args(argv)
    rows = run(a.n, a.seeds, a.side, a.obstacles, a.speed)
    for ob in a.obstacles:
        sub = [r for r in rows if r["obstacles"] == ob]
        ex = [r["excess_pct"] for r in sub]
        print(
            f"obstacles {ob}: worse in {sum(e > 1e-7 for e in ex)}/{len(ex)}, "
            f"median {statistics.median(ex):.2f} %, max {max(ex):.2f} %; bound gap median "
            f"{statistics.median(r['bound_gap_pct'] for r in sub):.1f} %"
        )
    if a.output:
        with open(a.output, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
