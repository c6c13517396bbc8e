"""HiGHS, SCIP and CBC (and Gurobi / CPLEX / Xpress where installed) on the same exact programs.

Every run is ``api.solve(inst, method, solver=NAME, time_limit=...)``; the page quotes the method's own time (``runtime_s``
from the result JSON: model build, solve, evaluator excluded), the whole process's wall time,
the peak resident memory of the process (its own ``ru_maxrss``), the status, and the gap at the
time limit. The repeats of one (instance, solver) run in one fresh process, imports paid once;
the solvers of one instance run one after the other, so a change in machine load hits them
alike.

    python -m benchmarks.solvers_compare --repeats 3 --time-limit 20 -o docs/benchmarks/solvers_raw.json
    python -m benchmarks.solvers_compare --only cover-scp41 --repeats 1      # a quick look
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _shared() -> Path:
    env = os.environ.get("MOBOPT_SHARED_DATA")
    if env:
        return Path(env)
    for parent in ROOT.parents:
        if (parent / "shared" / "data").is_dir():
            return parent / "shared" / "data"
    return Path("/work/shared/data")


SHARED = _shared()

#: (label, instance, method, options, reference optimum or None)
CASES = [
    ("cover-scp41", "cover-scp41", None, [], 429),
    ("cover-scp41-gamma90", "cover-scp41-gamma90", None, [], 238),
    ("cover-max-scp41-k10", "cover-max-scp41-k10", None, [], 84),
    ("cover-scpa1", "cover-scpa1", None, [], 253),
    ("kdd-campolide", "kdd-campolide", None, ["reduction=none"], 166),
    ("ekdd-campolide", "ekdd-campolide", None, ["reduction=none"], 14.4),
    ("mindd-campolide", "mindd-campolide", None, [], 64),
    ("target-selection-thesis", "target-selection-thesis", None, [], None),
    ("atsp-br17 (dfj-pyomo)", "atsp-br17", "dfj-pyomo", [], 39),
    ("atsp-ftv33 (dfj-pyomo)", "atsp-ftv33", "dfj-pyomo", [], 1286),
    ("atsp-ftv35 (dfj-pyomo)", "atsp-ftv35", "dfj-pyomo", [], 1473),
    ("atsp-ftv70 (mtz)", "atsp-ftv70", "mtz", [], 1950),
    ("svpp-tiny6", "svpp-tiny6", None, [], None),
    ("svpp-fixed7", "svpp-fixed7", None, [], None),
]
ORLIB = [(f"OR-Library {s}", f"orlib:{s}", None, [], None) for s in ("scp42", "scp51", "scp55")]


def _instance(spec: str, tmp: Path) -> str:
    if spec.startswith("orlib:"):
        stem = spec.split(":", 1)[1]
        path = tmp / f"{stem}.yaml"
        path.write_text(
            f"problem: set-cover\nname: {stem}\norlib: {SHARED / 'orlib_scp' / (stem + '.txt')}\n"
        )
        return str(path)
    return spec


_CHILD = r"""
import json, sys, time
from mobopt import api
spec = json.loads(sys.argv[1])
inst = api.load(spec["instance"])
opts = dict(o.split("=", 1) for o in spec["options"])
rows = []
for _ in range(spec["repeats"]):
    t0 = time.perf_counter()
    r = api.solve(inst, spec["method"], solver=spec["solver"], time_limit=spec["time_limit"], **opts)
    rows.append(dict(status=r.status.value, stop=r.stop.value, objective=r.objective,
                     bound=r.bound, gap=r.mip_gap, runtime_s=r.runtime_s, verified=r.verified,
                     solve_wall_s=time.perf_counter() - t0, solver_version=r.solver_version,
                     solves=r.metrics.get("solver_solves")))
import resource
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
for row in rows:
    row["peak_mb"] = peak
print(json.dumps(rows))
"""


def run_case(instance, method, options, solver, time_limit, repeats) -> list[dict]:
    """``repeats`` solves in one fresh process (imports paid once); the child's peak memory."""
    spec = dict(
        instance=instance,
        method=method,
        options=options,
        solver=solver,
        time_limit=time_limit,
        repeats=repeats,
    )
    env = dict(os.environ, OMP_NUM_THREADS="1")
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-c", _CHILD, json.dumps(spec)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
    )
    out, err = proc.communicate()
    wall = time.perf_counter() - t0
    try:
        rows = json.loads(out.decode().strip().splitlines()[-1])
    except (IndexError, ValueError):
        msg = err.decode(errors="replace").strip().splitlines()
        return [dict(solver=solver, status="error", message=msg[-1] if msg else "no output")]
    for r in rows:
        r.update(solver=solver, process_wall_s=wall)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--time-limit", type=float, default=20.0)
    ap.add_argument("--solvers", default=None, help="comma-separated (default: every installed)")
    ap.add_argument("--only", default=None, help="comma-separated case labels or instances")
    ap.add_argument("-o", "--output", default=None, metavar="RAW.json")
    ap.add_argument("--table", default=None, metavar="RAW.json", help="print the table of a run")
    args = ap.parse_args(argv)
    if args.table:
        print(table(json.loads(Path(args.table).read_text())))
        return 0
    from mobopt.solvers.backends import installed

    have = installed()
    solvers = args.solvers.split(",") if args.solvers else list(have)
    cases = CASES + (ORLIB if (SHARED / "orlib_scp").is_dir() else [])
    if args.only:
        keep = set(args.only.split(","))
        cases = [c for c in cases if c[0] in keep or c[1] in keep]
    rows = []
    with tempfile.TemporaryDirectory(prefix="mobopt-solvers-") as tmp:
        tmp = Path(tmp)
        for label, spec, method, options, ref in cases:
            inst = _instance(spec, tmp)
            for s in solvers:
                for rep, r in enumerate(
                    run_case(inst, method, options, s, args.time_limit, args.repeats)
                ):
                    r.update(case=label, repeat=rep, reference=ref)
                    rows.append(r)
                    print(
                        f"{label:<28} {s:<7} {r['status']:<11} obj={r.get('objective')} "
                        f"gap={r.get('gap')} t={r.get('runtime_s')}",
                        flush=True,
                    )
    info = {
        "time_limit": args.time_limit,
        "repeats": args.repeats,
        "solvers": {s: have.get(s) for s in solvers},
        "load_1min_at_end": os.getloadavg()[0],
        "cpus": os.cpu_count(),
        "rows": rows,
    }
    if args.output:
        Path(args.output).write_text(json.dumps(info, indent=1) + "\n")
    print()
    print(table(info))
    return 0


def table(info) -> str:
    """The markdown table of the page: medians over the repeats of every (case, solver)."""
    solvers = list(info["solvers"])
    cases = list(dict.fromkeys(r["case"] for r in info["rows"]))
    head = "| instance | " + " | ".join(solvers) + " |"
    lines = [head, "|---|" + "---|" * len(solvers)]
    for c in cases:
        cells = []
        for s in solvers:
            rs = [r for r in info["rows"] if r["case"] == c and r["solver"] == s]
            if not rs:
                cells.append("-")
                continue
            statuses = sorted({r["status"] for r in rs})
            t = [r["runtime_s"] for r in rs if r.get("runtime_s") is not None]
            med = statistics.median(t) if t else None
            gaps = [r["gap"] for r in rs if r.get("gap") is not None]
            mems = [r["peak_mb"] for r in rs if r.get("peak_mb") is not None]
            mem = statistics.median(mems) if mems else float("nan")
            if statuses == ["optimal"]:
                cell = f"{med:.2f} s"
            elif med is not None:
                g = statistics.median(gaps) if gaps else None
                cell = f"{'/'.join(statuses)}" + (f", gap {100 * g:.2g} %" if g is not None else "")
                cell += f" ({med:.1f} s)"
            else:
                cell = "/".join(statuses)
            cells.append(f"{cell}, {mem:.0f} MB")
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
