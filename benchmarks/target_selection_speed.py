"""Speed of exact target selection on large generated instances (default 10,000 candidates).

Run ``python -m benchmarks.target_selection_speed [--stops 10000] [--repeats 5]``.
Times reported separately, median over the repeats:

- ``probability_s``: per-stop delivery probabilities (both models, vectorised);
- Pyomo path: ``build_s`` (the declared model), ``solve_s`` (Pyomo -> highspy translation plus
  HiGHS), ``highs_run_s`` (HiGHS's own clock);
- highspy matrix path: ``build_s`` (reductions and matrix), ``highs_run_s``;
- peer, same run: ``scipy.optimize.milp`` (scipy's bundled HiGHS) on the unreduced program;
- greedy.

All optima are checked against each other. Peak resident memory of the process is reported.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import sys
import time

import numpy as np


def _peer_milp(c, w, W, elig):
    from scipy.optimize import Bounds, LinearConstraint, milp

    cols = np.flatnonzero(elig)
    t0 = time.perf_counter()
    res = milp(
        c[cols],
        constraints=LinearConstraint(w[cols][None, :], lb=W, ub=np.inf),
        integrality=np.ones(cols.size),
        bounds=Bounds(0, 1),
        options={"mip_rel_gap": 1e-6},
    )
    dt = time.perf_counter() - t0
    sel = cols[np.asarray(res.x) > 0.5] if res.x is not None else []
    return dt, float(np.sum(c[sel])) if res.x is not None else None


def run(stops: int = 10000, repeats: int = 5, seed: int = 1) -> dict:
    from mobopt import api
    from mobopt.instances.target_selection import delivery_probability, generate_target_selection
    from mobopt.problems import instance_from_dict

    t0 = time.perf_counter()
    doc = generate_target_selection(seed=seed, stops=stops, include_sensors=False)
    gen_s = time.perf_counter() - t0
    rows: dict[str, list[float]] = {}
    objectives: dict[str, float] = {}

    def add(key, value):
        rows.setdefault(key, []).append(float(value))

    for r in range(repeats):
        inst = instance_from_dict(doc)
        t = time.perf_counter()
        delivery_probability(inst, "exact")
        delivery_probability(inst, "thesis")
        add("probability_s", time.perf_counter() - t)
        inst.success("exact"), inst.success("thesis")  # warm the instance cache
        a = api.solve(inst, "exact", backend="pyomo")
        for k in ("build_s", "solve_s", "highs_run_s"):
            add(f"pyomo.{k}", a.metrics[k])
        add("pyomo.total_s", a.runtime_s)
        b = api.solve(inst, "exact", backend="highspy")
        for k in ("build_s", "highs_run_s"):
            add(f"highspy.{k}", b.metrics[k])
        add("highspy.total_s", b.runtime_s)
        c, w, W, elig = inst.costs, inst.weights(), inst.requirement, inst.eligible
        dt, peer_obj = _peer_milp(c, w, W, elig)
        add("scipy_milp.total_s", dt)
        g = api.solve(inst, "greedy")
        add("greedy.total_s", g.runtime_s)
        objectives = {
            "pyomo": a.objective,
            "highspy": b.objective,
            "scipy_milp": peer_obj,
            "greedy": g.objective,
        }
        status = {"pyomo": a.status.value, "highspy": b.status.value}
        reduced = b.metrics.get("reduced_columns")
        print(
            f"[{r + 1}/{repeats}] pyomo build {a.metrics['build_s']:.3f}s solve {a.metrics['solve_s']:.3f}s "
            f"(HiGHS {a.metrics['highs_run_s']:.3f}s) | highspy build {b.metrics['build_s']:.3f}s "
            f"HiGHS {b.metrics['highs_run_s']:.4f}s | scipy.milp {dt:.3f}s | greedy {g.runtime_s:.4f}s",
            file=sys.stderr,
        )
    med = {k: statistics.median(v) for k, v in rows.items()}
    ref = objectives["pyomo"]
    agree = all(
        v is not None and abs(v - ref) <= 1e-9 * max(1.0, abs(ref))
        for k, v in objectives.items()
        if k != "greedy"
    )
    return {
        "stops": stops,
        "candidates": inst.n,
        "eligible": int(np.sum(inst.eligible)),
        "positive_weight": int(np.sum(inst.eligible & (inst.weights() > 0))),
        "reduced_columns": reduced,
        "repeats": repeats,
        "seed": seed,
        "generate_s": gen_s,
        "median": med,
        "all": rows,
        "objectives": objectives,
        "status": status,
        "optima_agree": agree,
        "greedy_gap": (objectives["greedy"] - ref) / ref if ref else None,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--stops", type=int, default=10000)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--json", default=None)
    a = p.parse_args(argv)
    out = run(a.stops, a.repeats, a.seed)
    text = json.dumps(out, indent=2)
    if a.json:
        with open(a.json, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
    print(
        json.dumps(
            {
                k: out[k]
                for k in ("candidates", "median", "objectives", "optima_agree", "peak_rss_mb")
            },
            indent=2,
        )
    )
    return 0 if out["optima_agree"] else 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
