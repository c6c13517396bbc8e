r"""The drone run end to end from an instance file, as a user runs it (docs/benchmarks/drones.md).

``python -m benchmarks.drones_e2e [--side 1000] [--k 500] [--dir DIR] [--repeats 1]``

1. writes the ``side`` x ``side`` grid instance of the ``greedy-1m`` case of
   :mod:`benchmarks.drones_speed` as ``mobopt generate`` does (UE seed 2024, one hotspot per
   720 street points, 350 UEs per 3,600 points; ``DIR/grid{side}.yaml`` + ``.npz``), unless it is
   there already;
2. runs, in a fresh interpreter under ``/usr/bin/time -v`` (when present), :func:`run`: load the
   instance, build its derived data (coverage, conflicts, cliques), ``api.solve(inst,
   "greedy-lazy")`` (or ``--method``, e.g. ``lagrangian``: the placement, its certified bound, and
   the independent evaluator that recomputes distances and every metric), and prints one JSON line with the phase times,
   the peak resident memory after each phase, objective, bound and certified gap.

Wall seconds depend on the machine's load (it is shared): the CPU seconds of the child (user +
sys) and the load average at the start are printed next to them.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

#: the greedy-1m case's UE model (benchmarks.drones_speed: UE_SEED, POINTS_PER_HOTSPOT, UE_PER_POINT)
UE_SEED, POINTS_PER_HOTSPOT, UE_PER_POINT = 2024, 720, 350.0 / 3600.0


def _peak_gib() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20


def write_instance(side: int, k: int, folder: Path) -> Path:
    """``mobopt generate`` of the grid instance (skipped when the file exists)."""
    path = folder / f"grid{side}-k{k}.yaml"
    if path.exists():
        return path
    from mobopt.problems import dump_instance, generate, instance_from_dict

    n = side * side
    doc = generate(
        "kdd",
        seed=UE_SEED,
        family="grid",
        rows=side,
        cols=side,
        k=k,
        hotspots=max(1, round(n / POINTS_PER_HOTSPOT)),
        total_ue=n * UE_PER_POINT,
    )
    instance_from_dict(doc, file=str(path), base_dir=folder)  # validated as `mobopt generate` does
    dump_instance(doc, path)
    return path


def run(path: str, method: str = "greedy-lazy") -> dict:
    """Load, build, ``method`` (greedy-lazy with its bound by default), evaluation; seconds and
    peak GiB per phase."""
    t0, c0 = time.perf_counter(), time.process_time()
    from mobopt import api

    out: dict = {"load_average": os.getloadavg()[0]}
    out["imports_cpu_s"] = time.process_time() - c0
    t, c = time.perf_counter(), time.process_time()
    inst = api.load(path)
    out.update(
        n=inst.graph.n,
        k=inst.k,
        load_s=time.perf_counter() - t,
        load_cpu_s=time.process_time() - c,
        peak_gib_load=_peak_gib(),
    )
    t, c = time.perf_counter(), time.process_time()
    _ = inst.coverage, inst.conflicts, inst.cliques
    out.update(
        build_s=time.perf_counter() - t,
        build_cpu_s=time.process_time() - c,
        peak_gib_build=_peak_gib(),
    )
    t, c = time.perf_counter(), time.process_time()
    res = api.solve(inst, method)
    out["solve_verify_cpu_s"] = time.process_time() - c
    out.update(
        method=method,
        method_s=res.runtime_s,
        solve_verify_s=time.perf_counter() - t,
        bound_s=res.metrics.get("bound_s"),
        peak_gib=_peak_gib(),
        local_search_s=res.metrics.get("local_search_s"),
        greedy_s=res.metrics.get("greedy_s"),
        objective=res.objective,
        bound=res.bound,
        verified=res.verified,
        status=str(res.status.value),
        gap_pct=None if res.bound is None else 100.0 * (res.bound - res.objective) / res.objective,
        cliques=0 if inst.cliques is None else int(inst.cliques.shape[0]),
        coverage_nnz=int(inst.coverage.nnz),
    )
    out.update(total_s=time.perf_counter() - t0, cpu_s=time.process_time() - c0)
    return out


def measure(path: Path, method: str = "greedy-lazy") -> dict:
    cmd = [
        sys.executable,
        str(Path(__file__).resolve()),
        "--child",
        str(path),
        "--method",
        method,
    ]
    if Path("/usr/bin/time").exists():
        cmd = ["/usr/bin/time", "-v", *cmd]
    t = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    line = next((ln for ln in proc.stdout.splitlines() if ln.startswith("{")), None)
    if proc.returncode != 0 or line is None:
        raise RuntimeError(f"the measurement failed ({proc.returncode}): {proc.stderr[-2000:]}")
    row = json.loads(line)
    row["process_wall_s"] = wall
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr)
    u = re.search(r"User time \(seconds\): ([\d.]+)", proc.stderr)
    s = re.search(r"System time \(seconds\): ([\d.]+)", proc.stderr)
    if m:
        row["process_peak_gib"] = int(m.group(1)) / 2**20
    if u and s:
        row["process_cpu_s"] = float(u.group(1)) + float(s.group(1))
    return row


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m benchmarks.drones_e2e")
    p.add_argument("--side", type=int, default=1000)
    p.add_argument("--k", type=int, default=500)
    p.add_argument(
        "--dir", default=None, help="folder for the instance files (default: a temporary one)"
    )
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument(
        "--method", default="greedy-lazy", help="kdd method to run (greedy-lazy, lagrangian, ...)"
    )
    p.add_argument("--child", default=None, help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.child:
        print(json.dumps(run(a.child, a.method)))
        return 0
    import tempfile

    folder = Path(a.dir) if a.dir else Path(tempfile.mkdtemp(prefix="mobopt-e2e-"))
    folder.mkdir(parents=True, exist_ok=True)
    path = write_instance(a.side, a.k, folder)
    for _ in range(max(1, a.repeats)):
        print(json.dumps(measure(path, a.method)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
