"""Does ``mobopt solve --time-limit T`` hold for the whole command?

For every problem's exact method, on its largest bundled instance and on one large generated
instance, run ``mobopt solve INSTANCE --method EXACT --time-limit T --json OUT`` as a separate
process for T in the given limits, and record the whole process's wall time (interpreter start
to exit), its CPU time, its peak memory, and what the result file says (status, stop, the
method's own runtime). A run holds its limit when ``wall <= T + max(1 s, 5 % of T)``.

    python benchmarks/time_limit_sweep.py --limits 2 10 30 --json docs/benchmarks/time_limits_raw.json \
        --md docs/benchmarks/time_limits.md

Output paths are checked before the first run. The generated instances are written once into a
temporary folder (their generation is not timed). Runs are sequential, one process at a time,
``OMP_NUM_THREADS=1``; the load average is recorded with every run (the machine may be shared).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: problem -> (exact method, largest bundled instance, generator arguments of a large instance)
CASES: dict[str, tuple[str, str, list[str]]] = {
    "atsp": ("exact", "atsp-ftv70", ["--n", "300"]),
    "set-cover": (
        "exact",
        "cover-scpa1",
        ["--rows", "1000", "--columns", "10000", "--density", "0.02"],
    ),
    "max-cover": (
        "exact",
        "cover-max-scp41-k10",
        ["--rows", "2000", "--columns", "2000", "--k", "20"],
    ),
    "kdd": (
        "exact",
        "kdd-campolide",
        ["--family", "grid", "--rows", "300", "--cols", "300", "--k", "50"],
    ),
    "ekdd": (
        "exact",
        "ekdd-campolide",
        ["--family", "grid", "--rows", "100", "--cols", "100", "--k", "20"],
    ),
    "mindd": ("exact", "mindd-campolide", ["--family", "grid", "--rows", "100", "--cols", "100"]),
    "sdd": ("exact", "sdd-campolide", ["--family", "grid", "--rows", "300", "--cols", "300"]),
    "l1-recovery": (
        "bp-highs",
        "l1-intel-temperature-2d",
        ["--nodes", "1024", "--measurements", "256", "--slots", "16"],
    ),
    "target-selection": (
        "exact",
        "target-selection-thesis",
        ["--sensors", "2000", "--stops", "100", "--width", "4000", "--height", "4000"],
    ),
    "cluster-radius": (
        "exact",
        "cluster-radius-n800",
        ["--nodes", "100000", "--model", "exact-hop"],
    ),
    "cluster-protocol": (
        "exact",
        "cluster-protocol-nonuniform-250",
        ["--count", "3000", "--width", "300", "--height", "300"],
    ),
    "min-threat": (
        "exact",
        "min-threat-sim5",
        ["--agents", "300", "--width", "1000", "--height", "300"],
    ),
    "svpp": ("exact", "svpp-thesis20", ["--n", "60", "--side", "400"]),
    "k-svpp": ("exact", "k-svpp-thesis50", ["--n", "12", "--k", "3"]),
    "tracking": (
        "exact",
        "tracking-thesis",
        ["--layout", "grid", "--rows", "40", "--cols", "40", "--width", "40", "--height", "40"],
    ),
}


def tolerance(limit: float) -> float:
    return max(1.0, 0.05 * limit)


def _loadavg() -> float:
    try:
        return os.getloadavg()[0]
    except OSError:  # pragma: no cover
        return float("nan")


def run_one(mobopt: list[str], instance: str, method: str, limit: float, out: Path) -> dict:
    argv = [*mobopt, "solve", instance, "--method", method, "--time-limit", f"{limit:g}"]
    argv += ["--json", str(out)]
    env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONWARNINGS="ignore")
    load = _loadavg()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    try:
        proc = subprocess.run(
            argv, capture_output=True, text=True, env=env, timeout=10 * limit + 300
        )
        code, err = proc.returncode, proc.stderr
    except subprocess.TimeoutExpired:
        code, err = None, "killed after 10 x the limit + 300 s"
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    row = {
        "instance": instance,
        "method": method,
        "limit_s": limit,
        "wall_s": round(wall, 3),
        "cpu_s": round((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), 3),
        "peak_mb": round(after.ru_maxrss / 1024, 1),  # the largest child so far (Linux: KiB)
        "exit": code,
        "load_before": round(load, 2),
        "holds": wall <= limit + tolerance(limit),
    }
    if out.exists():
        res = json.loads(out.read_text())
        row.update(
            status=res.get("status"),
            stop=res.get("stop"),
            method_s=res.get("runtime_s"),
            objective=res.get("objective"),
            bound=res.get("bound"),
        )
        out.unlink()
    else:
        row["error"] = err.strip().splitlines()[-1] if err.strip() else "no result file"
    return row


def generate(mobopt: list[str], problem: str, args: list[str], folder: Path) -> str | None:
    out = folder / f"{problem}-large.yaml"
    proc = subprocess.run(
        [*mobopt, "generate", problem, *args, "--seed", "0", "-o", str(out)],
        capture_output=True,
        text=True,
        env=dict(os.environ, OMP_NUM_THREADS="1"),
    )
    if proc.returncode != 0:
        print(f"  generate {problem} failed: {proc.stderr.strip()}", file=sys.stderr)
        return None
    return str(out)


def markdown(rows: list[dict], meta: dict) -> str:
    lines = [
        "# `mobopt solve --time-limit`: the whole command against its limit",
        "",
        "Produced by `python benchmarks/time_limit_sweep.py` (the command line is in the raw JSON,",
        "`time_limits_raw.json`). One process per run, run one after the other; wall = the whole",
        "process, interpreter start to exit, as the parent measured it; cpu = user + system time",
        "of the process; a run holds its limit when wall <= T + max(1 s, 5 % T).",
        "",
        f"Machine: {meta['machine']}; {meta['cpus']} CPUs, shared with other work: the 1-minute",
        f"load average before the runs ranged {meta['load_min']:.1f}-{meta['load_max']:.1f}",
        "(a load above the CPU count stretches wall time that the budget cannot control: imports,",
        "loading, model building, interpreter exit).",
        "",
        "| problem | instance | T (s) | wall (s) | cpu (s) | method (s) | status | stop | holds | load |",
        "|---|---|---:|---:|---:|---:|---|---|---|---:|",
    ]
    for r in rows:
        name = Path(r["instance"]).stem
        status = r.get("status") or f"exit {r['exit']}: {r.get('error', '')[:60]}"
        lines.append(
            f"| {r['problem']} | {name} | {r['limit_s']:g} | {r['wall_s']:.1f} | {r['cpu_s']:.1f} | "
            f"{r.get('method_s') if r.get('method_s') is None else format(r['method_s'], '.1f')} | "
            f"{status} | {r.get('stop', '-')} | {'yes' if r['holds'] else '**no**'} | "
            f"{r['load_before']:.1f} |"
        )
    held = sum(r["holds"] for r in rows)
    lines += ["", f"{held} of {len(rows)} runs held their limit.", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limits", type=float, nargs="+", default=[2.0, 10.0, 30.0])
    ap.add_argument("--problems", nargs="*", default=None, help="default: all of CASES")
    ap.add_argument("--which", choices=("both", "bundled", "generated"), default="both")
    ap.add_argument("--json", default=None, metavar="OUT.json")
    ap.add_argument("--md", default=None, metavar="OUT.md")
    ap.add_argument("--mobopt", default=None, help="the mobopt command (default: this Python's)")
    ap.add_argument(
        "--merge",
        nargs="+",
        default=None,
        metavar="RAW.json",
        help="no runs: write --json / --md from the runs of earlier raw files, in order",
    )
    a = ap.parse_args(argv)
    from mobopt.core.files import check_output

    for path, what in ((a.json, "--json"), (a.md, "--md")):  # before the first run
        if path:
            try:
                check_output(path, what)
            except ValueError as exc:
                print(f"time_limit_sweep: error: {exc}", file=sys.stderr)
                return 2
    if a.merge:
        rows = [r for f in a.merge for r in json.loads(Path(f).read_text())["runs"]]
        _dump(a, rows, None)
        return 0
    mobopt = a.mobopt.split() if a.mobopt else [sys.executable, "-m", "mobopt"]
    problems = a.problems or list(CASES)
    unknown = [p for p in problems if p not in CASES]
    if unknown:
        print(f"time_limit_sweep: error: unknown problem(s) {unknown}", file=sys.stderr)
        return 2
    rows: list[dict] = []
    with tempfile.TemporaryDirectory(prefix="mobopt-sweep-") as tmp:
        folder = Path(tmp)
        for problem in problems:
            method, bundled, gen = CASES[problem]
            instances = []
            if a.which in ("both", "bundled"):
                instances.append(bundled)
            if a.which in ("both", "generated"):
                g = generate(mobopt, problem, gen, folder)
                if g:
                    instances.append(g)
            for inst in instances:
                for limit in a.limits:
                    row = run_one(mobopt, inst, method, limit, folder / "r.json")
                    row["problem"] = problem
                    if inst.startswith(str(folder)):
                        row["instance"] = f"generated: {problem} {' '.join(gen)}"
                    rows.append(row)
                    print(
                        f"{problem:17} {Path(row['instance']).stem[:40]:40} T={limit:<4g} "
                        f"wall={row['wall_s']:7.2f} cpu={row['cpu_s']:7.2f} "
                        f"{row.get('status', row.get('error'))} {row.get('stop', '')} "
                        f"{'ok' if row['holds'] else 'OVER'} load={row['load_before']}",
                        flush=True,
                    )
                    if a.json:  # keep what has been measured so far
                        _dump(a, rows, mobopt)
    _dump(a, rows, mobopt)
    return 0


def _dump(a, rows, mobopt) -> None:
    loads = [r["load_before"] for r in rows] or [float("nan")]
    meta = {
        "command": " ".join(["python", "benchmarks/time_limit_sweep.py", *sys.argv[1:]]),
        "machine": f"{platform.system()} {platform.machine()}, Python {platform.python_version()}",
        "cpus": os.cpu_count(),
        "load_min": min(loads),
        "load_max": max(loads),
        "tolerance": "max(1 s, 5 % of T)",
    }
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps({"meta": meta, "runs": rows}, indent=1) + "\n")
    if a.md:
        Path(a.md).parent.mkdir(parents=True, exist_ok=True)
        Path(a.md).write_text(markdown(rows, meta))


if __name__ == "__main__":
    sys.exit(main())
