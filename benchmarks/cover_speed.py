"""Speed of the sparse coverage machinery (the numbers of docs/benchmarks/cover.md).

Run ``python -m benchmarks.cover_speed all [--repeats 3] [--json OUT]``; parts:

``orlib``
    every OR-Library file in a folder given with ``--orlib DIR`` (default: the bundled ``instances/data/orlib_scp``): ``exact`` (the
    registered method, backend auto), the forced highspy backend, Chvátal greedy (plain and
    lazy) with its ratio to the optimum;
``backends``
    grid street-like coverage (sites = points of an R x R grid with 20 m spacing, coverage
    radius 4 hops ~ 95 m, conflicts within beta = 4 hops, random gamma weights), kDD-style
    ``exactly_k``: Pyomo vs highspy, each with HiGHS's default root LP and with
    ``mip_lp_solver="ipm"``; build time, HiGHS run time, total;
``greedy``
    plain vs lazy greedy max-k-cover on an L x L grid of points (1e5 .. 1e6 points), sites on every
    second grid point, Manhattan radius 4;
``setcover-lp``
    set cover on scpa1-3 with the highspy backend: HiGHS's default root LP against
    ``mip_lp_solver="ipm"``;
``lpbound``
    on the greedy grids: greedy value, :func:`submodular_bound` of the greedy placement and the
    certified :func:`lp_bound_max_cover` (interior point, no crossover), with times;

Every measurement runs in its own process under ``/usr/bin/time -v`` (peak resident memory) and
is repeated; the tables give medians. The machine is shared: compare rows of one run only.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from mobopt.instances.schema import BUNDLED_DIR

#: The bundled OR-Library files; the full set (scp4x-scpnrh) is read with --orlib DIR.
DEFAULT_ORLIB = BUNDLED_DIR / "orlib_scp"


# ------------------------------------------------------------------------------ instances


def grid_coverage(rows: int, cols: int, hops: int, *, site_step: int = 1) -> sp.csr_array:
    """Sites on every ``site_step``-th grid point; each covers the points within ``hops`` (Manhattan)."""
    sr, sc = np.meshgrid(
        np.arange(0, rows, site_step), np.arange(0, cols, site_step), indexing="ij"
    )
    sr, sc = sr.ravel(), sc.ravel()
    n_sites = sr.size
    R, C = [], []
    for dr in range(-hops, hops + 1):
        span = hops - abs(dr)
        for dc in range(-span, span + 1):
            rr, cc = sr + dr, sc + dc
            ok = (rr >= 0) & (rr < rows) & (cc >= 0) & (cc < cols)
            R.append(np.flatnonzero(ok))
            C.append((rr * cols + cc)[ok])
    r, c = np.concatenate(R), np.concatenate(C)
    return sp.csr_array((np.ones(r.size), (r, c)), shape=(n_sites, rows * cols))


def grid_instance(side: int, *, hops: int = 4, beta_hops: int = 4, seed: int = 1):
    a = grid_coverage(side, side, hops)
    conf = grid_coverage(side, side, beta_hops) if beta_hops > 0 else None
    w = np.random.default_rng(seed).gamma(0.5, 2.0, side * side)
    return a, w, conf


# ------------------------------------------------------------------------------ one measurement


def one(spec: dict) -> dict:
    import pyomo.environ  # noqa: F401  (import cost is not part of any measurement)

    from mobopt.solvers import coverage as cov

    kind = spec["kind"]
    if kind == "orlib":
        from mobopt import api
        from mobopt.problems import instance_from_dict

        inst = instance_from_dict(
            {"problem": "set-cover", "orlib": spec["file"], "name": Path(spec["file"]).stem}
        )
        out: dict = {}
        t = time.perf_counter()
        r = api.solve(inst, "exact")
        out.update(
            exact_s=time.perf_counter() - t,
            exact=r.objective,
            status=r.status.value,
            backend=r.metrics.get("backend"),
        )
        t = time.perf_counter()
        o = cov.solve_partial_cover(
            inst.coverage, inst.row_weights, 1.0, costs=inst.costs, backend="highspy"
        )
        out.update(highspy_s=time.perf_counter() - t, highspy=o.objective)
        t = time.perf_counter()
        g = api.solve(inst, "greedy")
        out.update(greedy_s=time.perf_counter() - t, greedy=g.objective)
        t = time.perf_counter()
        gl = api.solve(inst, "greedy-lazy")
        out.update(lazy_s=time.perf_counter() - t, lazy_same=gl.solution == g.solution)
        return out
    if kind == "backend":
        a, w, conf = grid_instance(spec["side"], beta_hops=spec.get("beta_hops", 4))
        opts = {"mip_lp_solver": spec["lp"]}
        t = time.perf_counter()
        o = cov.solve_max_cover(
            a,
            w,
            spec["k"],
            conflicts=conf,
            exactly_k=True,
            backend=spec["backend"],
            solver_options=opts,
            time_limit=spec.get("time_limit"),
        )
        return dict(
            total_s=time.perf_counter() - t,
            build_s=o.build_time,
            highs_s=o.highs_time,
            objective=o.objective,
            bound=o.bound,
            status=o.status.value,
            nnz=int(a.nnz),
            conflict_nnz=int(conf.nnz) if conf is not None else 0,
        )
    if kind == "setcover-lp":
        from mobopt.instances.cover import read_orlib_scp

        d = read_orlib_scp(spec["file"])
        t = time.perf_counter()
        o = cov.solve_partial_cover(
            d.coverage,
            np.ones(d.n_rows),
            1.0,
            costs=d.costs,
            backend="highspy",
            solver_options={"mip_lp_solver": spec["lp"]},
        )
        return dict(
            total_s=time.perf_counter() - t,
            highs_s=o.highs_time,
            objective=o.objective,
            status=o.status.value,
        )
    if kind == "lpbound":
        side = spec["side"]
        a = grid_coverage(side, side, 4, site_step=2)
        w = np.random.default_rng(3).gamma(0.5, 2.0, side * side)
        t = time.perf_counter()
        s, v = cov.greedy_max_cover(a, w, spec["k"], lazy=True)
        greedy_s = time.perf_counter() - t
        t = time.perf_counter()
        sb = cov.submodular_bound(a, w, s, spec["k"])
        sub_s = time.perf_counter() - t
        t = time.perf_counter()
        lp = cov.lp_bound_max_cover(a, w, spec["k"], details=True)
        return dict(
            greedy=v,
            greedy_s=greedy_s,
            submodular=sb,
            submodular_s=sub_s,
            lp_bound=lp["bound"],
            lp_objective=lp["lp_objective"],
            lp_status=lp["status"],
            lp_s=time.perf_counter() - t,
        )
    if kind == "greedy":
        side = spec["side"]
        a = grid_coverage(side, side, 4, site_step=2)
        w = np.random.default_rng(3).gamma(0.5, 2.0, side * side)
        t = time.perf_counter()
        s, v = cov.greedy_max_cover(a, w, spec["k"], lazy=spec["lazy"])
        return dict(
            greedy_s=time.perf_counter() - t,
            value=v,
            sites=s[:5],
            n_sites=a.shape[0],
            n_points=a.shape[1],
            nnz=int(a.nnz),
        )
    raise ValueError(kind)


def measure(spec: dict, repeats: int) -> dict:
    """Run ``spec`` ``repeats`` times in fresh processes; medians and peak RSS (MB)."""
    runs, rss = [], []
    for _ in range(repeats):
        cmd = [
            "/usr/bin/time",
            "-v",
            sys.executable,
            str(Path(__file__).resolve()),
            "one",
            json.dumps(spec),
        ]
        p = subprocess.run(
            cmd, capture_output=True, text=True, env={**os.environ, "PYTHONWARNINGS": "ignore"}
        )
        if p.returncode != 0:
            raise RuntimeError(p.stderr[-2000:])
        line = [ln for ln in p.stdout.splitlines() if ln.startswith("{")][-1]
        runs.append(json.loads(line))
        m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr)
        rss.append(int(m.group(1)) / 1024 if m else float("nan"))
    out = {"spec": spec, "runs": runs, "peak_mb": max(rss)}
    for key, val in runs[0].items():
        if isinstance(val, float) and key.endswith("_s"):
            out[key] = statistics.median(r[key] for r in runs)
        else:
            out[key] = val
    return out


def part_orlib(repeats: int, folder: Path) -> list[dict]:
    rows = []
    for f in sorted(folder.glob("scp*.txt")):
        r = measure({"kind": "orlib", "file": str(f)}, repeats)
        r["name"] = f.stem
        print(
            f"{f.stem}: exact {r['exact']} ({r['exact_s']:.2f} s, {r['backend']}), highspy {r['highspy_s']:.2f} s, "
            f"greedy {r['greedy']} ratio {r['greedy'] / r['exact']:.3f} ({r['greedy_s']:.3f} s), "
            f"lazy {r['lazy_s']:.3f} s, peak {r['peak_mb']:.0f} MB",
            flush=True,
        )
        rows.append(r)
    return rows


def part_backends(repeats: int, sides=(30, 60), k: int = 8) -> list[dict]:
    rows = []
    for side in sides:
        for backend in ("pyomo", "highspy"):
            for lp in ("choose", "ipm"):
                r = measure(
                    {
                        "kind": "backend",
                        "side": side,
                        "k": k,
                        "backend": backend,
                        "lp": lp,
                        "time_limit": 300.0,
                    },
                    repeats,
                )
                print(
                    f"grid {side}x{side} k={k} {backend:8s} {lp:6s}: total {r['total_s']:.2f} s "
                    f"(build {r['build_s']:.2f}, HiGHS {r['highs_s']:.2f}) obj {r['objective']:.4f} "
                    f"{r['status']} peak {r['peak_mb']:.0f} MB",
                    flush=True,
                )
                rows.append(r)
    return rows


def part_greedy(repeats: int, sides=(316, 548, 1000), ks=(50, 200)) -> list[dict]:
    rows = []
    for side in sides:
        for k in ks:
            pair = {}
            for lazy in (False, True):
                r = measure({"kind": "greedy", "side": side, "k": k, "lazy": lazy}, repeats)
                pair[lazy] = r
                print(
                    f"greedy {side}^2={side * side} points, {r['n_sites']} sites, nnz {r['nnz']}, k={k} "
                    f"{'lazy ' if lazy else 'plain'}: {r['greedy_s']:.3f} s, peak {r['peak_mb']:.0f} MB",
                    flush=True,
                )
                rows.append(r)
            assert (
                pair[False]["value"] == pair[True]["value"]
                and pair[False]["sites"] == pair[True]["sites"]
            )
    return rows


def part_setcover_lp(repeats: int, folder: Path) -> list[dict]:
    rows = []
    for f in sorted(folder.glob("scpa*.txt")):
        for lp in ("choose", "ipm"):
            r = measure({"kind": "setcover-lp", "file": str(f), "lp": lp}, repeats)
            r["name"] = f.stem
            print(
                f"{f.stem} set cover highspy {lp:6s}: total {r['total_s']:.2f} s (HiGHS {r['highs_s']:.2f}) "
                f"obj {r['objective']} {r['status']} peak {r['peak_mb']:.0f} MB",
                flush=True,
            )
            rows.append(r)
    return rows


def part_lpbound(repeats: int, sides=(100, 316, 548), k: int = 200) -> list[dict]:
    rows = []
    for side in sides:
        r = measure({"kind": "lpbound", "side": side, "k": k}, repeats)
        print(
            f"lpbound {side}^2 points k={k}: greedy {r['greedy']:.2f} ({r['greedy_s']:.3f} s), submodular "
            f"{r['submodular']:.2f} ({r['submodular_s']:.3f} s), LP {r['lp_bound']:.2f} "
            f"[{r['lp_status']}] ({r['lp_s']:.2f} s), peak {r['peak_mb']:.0f} MB",
            flush=True,
        )
        rows.append(r)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "part", choices=["all", "orlib", "backends", "greedy", "setcover-lp", "lpbound", "one"]
    )
    ap.add_argument("spec", nargs="?")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--orlib", default=str(DEFAULT_ORLIB))
    ap.add_argument("--json", default=None)
    ap.add_argument(
        "--sides", default=None, help="comma-separated grid sides for 'backends' / 'greedy'"
    )
    args = ap.parse_args(argv)
    if args.part == "one":
        print(json.dumps(one(json.loads(args.spec)), default=float))
        return 0
    report: dict = {
        "machine": os.uname().nodename,
        "cpus": os.cpu_count(),
        "load_before": os.getloadavg(),
    }
    sides = tuple(int(s) for s in args.sides.split(",")) if args.sides else None
    if args.part in ("all", "orlib"):
        report["orlib"] = part_orlib(args.repeats, Path(args.orlib))
    if args.part in ("all", "backends"):
        report["backends"] = part_backends(args.repeats, *((sides,) if sides else ()))
    if args.part in ("all", "greedy"):
        report["greedy"] = part_greedy(args.repeats, *((sides,) if sides else ()))
    if args.part in ("all", "setcover-lp"):
        report["setcover_lp"] = part_setcover_lp(args.repeats, Path(args.orlib))
    if args.part in ("all", "lpbound"):
        report["lpbound"] = part_lpbound(args.repeats, *((sides,) if sides else ()))
    report["load_after"] = os.getloadavg()
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
