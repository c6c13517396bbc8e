"""SVPP bounds against proven optima (small n) and certified gaps at the thesis's scale.

Part ``small``: generated instances on the thesis's field, solved by ``exact`` (the MILP over
every leg slot, so the optimum of the problem itself); for each, the TSP bound
(:func:`mobopt.solvers.svpp.lower_bound`) and the arc-share bound
(:func:`mobopt.solvers.svpp_bound.direction_bound`, LP), as % below the optimum.
Part ``large``: local search (its tour re-measured with every route the DP can use when listed)
with both bounds, the certified gap and the bound's time. Run::

    python benchmarks/svpp_bounds.py small --n 8 --seeds 5 --speeds 1 3 6 --obstacles 0 2
    python benchmarks/svpp_bounds.py large --n 50 --seeds 3 --speeds 1 3 6
"""

from __future__ import annotations

import argparse
import json
import time

from mobopt.instances.svpp import generate_svpp
from mobopt.problems import instance_from_dict
from mobopt.solvers import svpp as S
from mobopt.solvers.svpp_bound import direction_bound


def small(a):
    for ob in a.obstacles:
        for v in a.speeds:
            for seed in range(a.seeds):
                inst = instance_from_dict(generate_svpp(seed, n=a.n, speed=v, obstacles=ob))
                t0 = time.perf_counter()
                r = S.svpp_exact(inst, time_limit=a.time_limit)
                t1 = time.perf_counter()
                tsp = S.lower_bound(inst)[0]
                t2 = time.perf_counter()
                arc, info = direction_bound(inst)
                t3 = time.perf_counter()
                opt = r.objective
                yield {
                    "part": "small",
                    "n": a.n,
                    "speed": v,
                    "obstacles": ob,
                    "seed": seed,
                    "status": r.status.value,
                    "length": opt,
                    "exact_bound": r.bound,
                    "exact_s": t1 - t0,
                    "tsp_below_pct": 100 * (opt - tsp) / opt,
                    "arc_below_pct": 100 * (opt - arc) / opt,
                    "tsp_s": t2 - t1,
                    "arc_s": t3 - t2,
                }


def large(a):
    for ob in a.obstacles:
        for v in a.speeds:
            for seed in range(a.seeds):
                inst = instance_from_dict(generate_svpp(seed, n=a.n, speed=v, obstacles=ob))
                t0 = time.perf_counter()
                r = S.svpp_local_search(inst, bound_arcs=False, bound_tsp="subtour-lp")
                t1 = time.perf_counter()
                _ = inst.leg_min
                t2 = time.perf_counter()
                arc, info = direction_bound(inst, near=a.near)
                t3 = time.perf_counter()
                ub = r.objective
                yield {
                    "part": "large",
                    "n": a.n,
                    "speed": v,
                    "obstacles": ob,
                    "seed": seed,
                    "length": ub,
                    "ls_s": t1 - t0,
                    "tsp_gap_pct": 100 * (ub - r.bound) / ub,
                    "arc_gap_pct": 100 * (ub - arc) / ub,
                    "leg_min_s": t2 - t1,
                    "arc_s": t3 - t2,
                    "arc_status": info["status"],
                }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("part", choices=("small", "large"))
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--speeds", type=float, nargs="+", default=[1.0, 3.0, 6.0])
    ap.add_argument("--obstacles", type=int, nargs="+", default=[0])
    ap.add_argument("--time-limit", type=float, default=300.0)
    ap.add_argument("--near", type=int, default=10)
    ap.add_argument("-o", "--output")
    a = ap.parse_args(argv)
    rows = []
    for row in small(a) if a.part == "small" else large(a):
        rows.append(row)
        print(json.dumps(row), flush=True)
    if a.output:
        with open(a.output, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
