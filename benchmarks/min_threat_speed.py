"""Speed and correctness of minimum-threat navigation (the numbers of docs/benchmarks/min_threat.md).

Run ``python -m benchmarks.min_threat_speed all|speed|path|oracle [--repeats 5] [--instances 200]
[--json OUT]``;
parts:

``speed``
    theta* by the link sweep (:func:`~mobopt.solvers.min_threat.min_threat_level`, links included)
    for 100 / 1,000 / 10,000 agents of radius 12 m at a constant density (one agent per ~480 m^2,
    corridors 400 x 120 .. 4000 x 1200 m), the median of ``--repeats`` runs; the Voronoi breach
    method on the same instances up to 1,000 agents; the whole ``exact`` method (theta* and the
    Dijkstra path) and the literal ``thesis`` scan (a tangent graph and a BFS per level) on small
    corridors, for contrast.
``path``
    the whole ``exact`` method on larger corridors (100 / 200 / 400 agents, 80 sqrt(n) x 20 sqrt(n) m):
    the Dijkstra step dominates, its tangent graph has O(n^2) tangents.
``scale``
    the whole ``exact`` method at 250 / 1,000 / 4,000 / 10,000 agents at the density of
    ``mobopt generate min-threat --agents 1000 --width 2000 --height 600`` (sides scaled by
    sqrt(n / 1000)), each run in a fresh process (``--repeats`` runs, medians of CPU and wall
    seconds, peak resident memory), with the pruned tangent graph (``candidates='visible'``, the
    default) and, up to ``--full-up-to`` agents, the full one (``'all'``) on the same instance:
    length and threat must agree.
``oracle``
    ``--instances`` random instances of 2-50 agents (corridors, disks, convex polygons; half with
    unequal radii): theta* against the 8-neighbour grid bottleneck (h = 1 m; it must lie in
    [theta*, theta* + 1.5 h / min R]), shapely connectivity at theta* -/+ 0.002, and the Voronoi
    method on the identical-radius ones.

The machine is shared: compare rows of one run only.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from mobopt.instances.min_threat import generate_min_threat
from mobopt.problems import instance_from_dict
from mobopt.solvers.min_threat import (
    exact_min_threat,
    min_threat_level,
    obstacle_links,
    thesis_min_threat,
    voronoi_threat_level,
)

# the independent oracles live with the tests that check the solvers against them
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from min_threat_oracles import grid_threat, random_instances, shapely_connected  # noqa: E402

SIZES = ((100, 400.0, 120.0), (1000, 1260.0, 380.0), (10000, 4000.0, 1200.0))


def _median_time(func, repeats):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = func()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def part_speed(repeats: int) -> dict:
    rows = []
    for n, w, h in SIZES:
        inst = instance_from_dict(generate_min_threat(1, agents=n, width=w, height=h, radius=12.0))
        t, lvl = _median_time(lambda: min_threat_level(inst), repeats)
        row = {
            "agents": n,
            "region": f"{w:g} x {h:g}",
            "links": int(len(obstacle_links(inst).u)),
            "theta": lvl.theta,
            "binding": lvl.kind,
            "sweep_s": t,
        }
        if n <= 1000:
            tv, th_v = _median_time(lambda: voronoi_threat_level(inst), max(1, repeats // 2))
            row.update(voronoi_s=tv, voronoi_theta=th_v, agree=abs(th_v - lvl.theta) <= 1e-9)
        rows.append(row)
        print(
            f"speed  n={n:>6}: sweep {t * 1e3:8.1f} ms  theta*={lvl.theta:.6f} ({lvl.kind})"
            + (f"  voronoi {row['voronoi_s'] * 1e3:8.1f} ms" if "voronoi_s" in row else ""),
            flush=True,
        )
    small = []
    for n in (10, 20, 50):
        inst = instance_from_dict(
            generate_min_threat(2, agents=n, width=20.0 * n, height=60.0, radius=12.0)
        )
        te, r = _median_time(lambda: exact_min_threat(inst), 1)
        tt, q = _median_time(lambda: thesis_min_threat(inst), 1)
        small.append(
            {
                "agents": n,
                "exact_s": te,
                "exact_status": r.status.value,
                "exact_theta": r.objective,
                "exact_length": (r.solution or {}).get("length"),
                "thesis_s": tt,
                "thesis_status": q.status.value,
                "thesis_theta": q.objective,
                "thesis_levels_tried": q.metrics.get("levels_tried"),
            }
        )
        print(
            f"small  n={n:>3}: exact {te:6.2f} s ({r.status.value}, theta {r.objective})  "
            f"thesis {tt:6.2f} s ({q.status.value}, {q.metrics.get('levels_tried')} levels)",
            flush=True,
        )
    return {"sizes": rows, "small": small}


def part_path() -> list:
    rows = []
    for n in (100, 200, 400):
        inst = instance_from_dict(
            generate_min_threat(3, agents=n, width=80.0 * n**0.5, height=20.0 * n**0.5)
        )
        t0 = time.perf_counter()
        r = exact_min_threat(inst)
        t = time.perf_counter() - t0
        rows.append(
            {
                "agents": n,
                "exact_s": t,
                "theta_s": r.metrics.get("theta_time_s"),
                "status": r.status.value,
                "theta": r.objective,
                "length": (r.solution or {}).get("length"),
            }
        )
        print(
            f"path   n={n:>4}: exact {t:7.2f} s (theta* part {r.metrics.get('theta_time_s', 0) * 1e3:.1f} ms, "
            f"{r.status.value})",
            flush=True,
        )
    return rows


def part_oracle(count: int) -> dict:
    h = 1.0
    stats = {
        "instances": count,
        "grid_ok": 0,
        "grid_max_excess": 0.0,
        "grid_mean_excess": 0.0,
        "shapely_ok": 0,
        "voronoi_checked": 0,
        "voronoi_ok": 0,
        "agents_min": 99,
        "agents_max": 0,
    }
    excess = []
    t0 = time.perf_counter()
    for inst in random_instances(count, seed0=1000):
        theta = min_threat_level(inst).theta
        g = grid_threat(inst, h)
        slack = 1.5 * h / float(inst.radii.min())
        ok = theta - 1e-9 <= g <= theta + slack + 1e-9
        stats["grid_ok"] += ok
        excess.append(g - theta)
        below = theta <= 2e-3 or not shapely_connected(inst, theta - 2e-3, outer=False)
        above = theta + 2e-3 >= 1 or shapely_connected(inst, theta + 2e-3, outer=True)
        stats["shapely_ok"] += below and above
        if inst.identical_radii:
            stats["voronoi_checked"] += 1
            stats["voronoi_ok"] += abs(voronoi_threat_level(inst) - theta) <= 1e-9
        stats["agents_min"] = min(stats["agents_min"], inst.n)
        stats["agents_max"] = max(stats["agents_max"], inst.n)
    stats["grid_max_excess"] = float(max(excess))
    stats["grid_mean_excess"] = float(np.mean(excess))
    stats["grid_min_excess"] = float(min(excess))
    stats["seconds"] = time.perf_counter() - t0
    print(
        f"oracle: grid {stats['grid_ok']}/{count} within [theta*, theta* + 1.5h/R] (h = {h} m), "
        f"mean excess {stats['grid_mean_excess']:.4f}, max {stats['grid_max_excess']:.4f}; shapely "
        f"{stats['shapely_ok']}/{count}; voronoi {stats['voronoi_ok']}/{stats['voronoi_checked']}",
        flush=True,
    )
    return stats


SCALE_SIZES = (250, 1000, 4000, 10000)


def _one_run(agents: int, mode: str, seed: int) -> dict:
    """Child process: the exact method on one generated corridor; prints a JSON line."""
    import resource

    import mobopt.solvers.min_threat as mt

    side = (agents / 1000.0) ** 0.5
    inst = instance_from_dict(
        generate_min_threat(seed, agents=agents, width=2000.0 * side, height=600.0 * side)
    )
    if mode == "all":
        build = mt.build_tangent_graph

        def full(*a, **k):
            k.pop("region", None)
            return build(*a, candidates="all", **k)

        mt.build_tangent_graph = full
    c0, t0 = time.process_time(), time.perf_counter()
    r = mt.exact_min_threat(inst)
    row = {
        "agents": agents,
        "mode": mode,
        "seed": seed,
        "cpu_s": time.process_time() - c0,
        "wall_s": time.perf_counter() - t0,
        "status": r.status.value,
        "threat": r.objective,
        "length": (r.solution or {}).get("length"),
        "peak_gib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20,
    }
    print(json.dumps(row), flush=True)
    return row


def part_scale(repeats: int, full_up_to: int, sizes=SCALE_SIZES, seed: int = 1) -> list:
    import subprocess

    rows = []
    for n in sizes:
        for mode in ("visible", "all") if n <= full_up_to else ("visible",):
            runs = []
            for _ in range(repeats):
                out = subprocess.run(
                    [sys.executable, __file__, "_one", str(n), mode, str(seed)],
                    capture_output=True,
                    text=True,
                    check=True,
                )
                runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
            row = dict(runs[0])
            for key in ("cpu_s", "wall_s", "peak_gib"):
                row[key] = statistics.median(r[key] for r in runs)
            row["repeats"] = repeats
            rows.append(row)
            print(
                f"scale  n={n:>5} {mode:>7}: cpu {row['cpu_s']:7.2f} s, wall {row['wall_s']:7.2f} s, "
                f"peak {row['peak_gib']:.2f} GiB, {row['status']}, threat {row['threat']:.9g}, "
                f"length {row['length']:.9f}",
                flush=True,
            )
    return rows


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "_one":
        _one_run(int(argv[1]), argv[2], int(argv[3]))
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("part", choices=("speed", "path", "scale", "oracle", "all"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--instances", type=int, default=200)
    ap.add_argument("--json", default=None)
    ap.add_argument("--full-up-to", type=int, default=1000)
    ap.add_argument("--sizes", default=None, help="comma-separated agent counts for 'scale'")
    args = ap.parse_args(argv)
    out = {}
    if args.part in ("speed", "all"):
        out["speed"] = part_speed(args.repeats)
    if args.part in ("path", "all"):
        out["path"] = part_path()
    if args.part in ("scale", "all"):
        sizes = tuple(int(x) for x in args.sizes.split(",")) if args.sizes else SCALE_SIZES
        out["scale"] = part_scale(args.repeats, args.full_up_to, sizes)
    if args.part in ("oracle", "all"):
        out["oracle"] = part_oracle(args.instances)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=1, default=float)
    return 0


if __name__ == "__main__":
    sys.exit(main())
