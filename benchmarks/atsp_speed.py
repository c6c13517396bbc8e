"""ATSP benchmark: whole ``mobopt solve`` processes of ``exact`` against elkai (LKH-3), with
OR-Tools and ``local-search`` beside, interleaved in one run (report: docs/benchmarks/atsp.md).

    python -m benchmarks.atsp_speed [--tsplib DIR] [--repeats 3] [--only ftv33,ftv70]
                                           [--ortools-time 30] [--ls-time 10] [--ls-seeds 0,1]
                                           [--no-peers] [--json OUT.json] [--md OUT.md]

``--tsplib DIR`` is a folder of TSPLIB ``.atsp`` files with a ``README.md`` whose table lists
``| <name>.atsp | DIMENSION | optimum | ...``; the default is the bundled folder
(``mobopt/instances/data/tsplib_atsp``). Every measurement is one process
(``/usr/bin/time -v mobopt solve FILE --method M``), so the times include Python start-up, reading
the file and writing the result, and the peak memory is that process's maximum resident set.
elkai runs in a bare Python process of its own (no mobopt import; the same 10 LKH runs as the
``elkai`` method), which also reports its solve time.
For each repeat the files are taken in turn and, per file, ``exact`` and ``elkai`` alternate which
goes first; OR-Tools (guided local search for ``--ortools-time`` s) and ``local-search`` (with
``--time-limit`` ``--ls-time``, each seed of ``--ls-seeds``) run once per file in the first repeat.
Medians of the repeats are reported; speed is only ever compared as a ratio to elkai measured in
the same run. Before the first process the package is byte-compiled (as an installed wheel is), so
that no process compiles mobopt's sources, even where ``PYTHONDONTWRITEBYTECODE`` is set; and each
repeat measures the floor every mobopt process pays, ``python -c "import numpy, highspy"``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from mobopt.instances.schema import BUNDLED_DIR

DEFAULT_DIR = BUNDLED_DIR / "tsplib_atsp"


def optima(folder: Path) -> dict[str, int]:
    """``name -> optimum`` from the README table of ``folder`` (files present only), by size."""
    out: dict[str, tuple[int, int]] = {}
    for line in (folder / "README.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[0].endswith(".atsp") and (folder / cells[0]).is_file():
            out[cells[0][:-5]] = (int(cells[1]), int(cells[2]))
    return {k: v[1] for k, v in sorted(out.items(), key=lambda kv: (kv[1][0], kv[0]))}


def _time_v(stderr: str) -> tuple[float, float]:
    """(wall seconds, peak RSS in MB) from the report of ``/usr/bin/time -v``."""
    wall = re.search(r"Elapsed \(wall clock\) time.*: (?:(\d+):)?(\d+):(\d+(?:\.\d+)?)", stderr)
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", stderr)
    h, m, s = wall.groups()
    return (int(h or 0) * 3600 + int(m) * 60 + float(s)), int(rss.group(1)) / 1024.0


def solve_process(
    path: Path,
    method: str,
    *,
    time_limit: float | None = None,
    seed: int = 0,
    options: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """One ``mobopt solve`` process under ``/usr/bin/time -v``: its wall time, peak memory and result."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "r.json"
        cmd = [
            "/usr/bin/time",
            "-v",
            sys.executable,
            "-m",
            "mobopt",
            "solve",
            str(path),
            "--method",
            method,
            "--seed",
            str(seed),
            "--json",
            str(out),
        ]
        if time_limit is not None:
            cmd += ["--time-limit", str(time_limit)]
        for k, v in (options or {}).items():
            cmd += ["--option", f"{k}={v}"]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        outer = time.perf_counter() - t0
        try:
            wall, rss = _time_v(proc.stderr)
        except AttributeError:
            wall, rss = outer, float("nan")
        res = json.loads(out.read_text()) if out.is_file() else {}
    return {
        "method": method,
        "process_s": wall,
        "peak_mb": rss,
        "returncode": proc.returncode,
        "status": res.get("status"),
        "objective": res.get("objective"),
        "bound": res.get("bound"),
        "runtime_s": res.get("runtime_s"),
        "metrics": res.get("metrics", {}),
        "error": "" if proc.returncode == 0 else proc.stderr[-500:],
    }


#: elkai alone in a bare Python process (no mobopt import): read the matrix, solve, print the tour
#: and the solve time. Its process time is the fairest "what elkai needs" beside a whole mobopt process.
_BARE_ELKAI = r"""
import json, sys, time
text = open(sys.argv[1]).read()
head, body = text.split("EDGE_WEIGHT_SECTION")
n = int(head.split("DIMENSION")[1].split(":")[1].split()[0])
nums = [int(float(v)) for v in body.replace("EOF", " ").split()[: n * n]]
m = [nums[i * n:(i + 1) * n] for i in range(n)]
for i in range(n):
    m[i][i] = 0
import elkai
t0 = time.perf_counter()
tour = elkai.DistanceMatrix(m).solve_tsp(runs=int(sys.argv[2]))
dt = time.perf_counter() - t0
tour = tour[:-1] if len(tour) == n + 1 and tour[0] == tour[-1] else tour
print(json.dumps({"objective": sum(m[tour[k - 1]][tour[k]] for k in range(n)), "runtime_s": dt}))
"""


def bare_elkai_process(path: Path, runs: int = 10) -> dict[str, Any]:
    """elkai (LKH-3, ``runs`` runs, as the ``elkai`` method) in a bare Python process under ``/usr/bin/time -v``."""
    proc = subprocess.run(
        ["/usr/bin/time", "-v", sys.executable, "-c", _BARE_ELKAI, str(path), str(runs)],
        capture_output=True,
        text=True,
    )
    wall, rss = _time_v(proc.stderr)
    res = json.loads(proc.stdout.strip().splitlines()[-1]) if proc.returncode == 0 else {}
    return {
        "method": "elkai",
        "process_s": wall,
        "peak_mb": rss,
        "returncode": proc.returncode,
        "status": "feasible" if res else None,
        "objective": res.get("objective"),
        "bound": None,
        "runtime_s": res.get("runtime_s"),
        "metrics": {},
        "error": "" if proc.returncode == 0 else proc.stderr[-500:],
    }


def floor_process() -> dict[str, Any]:
    """The interpreter with numpy and highspy and nothing else: what no ``mobopt solve`` can go below."""
    proc = subprocess.run(
        ["/usr/bin/time", "-v", sys.executable, "-c", "import numpy, highspy"],
        capture_output=True,
        text=True,
    )
    wall, rss = _time_v(proc.stderr)
    return {"process_s": wall, "peak_mb": rss}


def byte_compile() -> bool:
    """Byte-compile the mobopt package in place (what installing a wheel does)."""
    import compileall

    import mobopt

    return bool(compileall.compile_dir(str(Path(mobopt.__file__).parent), quiet=1))


def _peer_available(mod: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(mod) is not None


def run(
    folder: Path,
    names: list[str] | None = None,
    *,
    repeats: int = 3,
    ortools_time: float = 30.0,
    ls_time: float = 10.0,
    ls_seeds=(0, 1),
    peers: bool = True,
    log=print,
) -> dict[str, Any]:
    opt = optima(folder)
    names = [n for n in opt if names is None or n in names]
    have = {
        "ortools": peers and _peer_available("ortools"),
        "elkai": peers and _peer_available("elkai"),
    }
    rows: dict[str, Any] = {
        name: {"opt": opt[name], "exact": [], "elkai": [], "ortools": None, "local-search": {}}
        for name in names
    }
    compiled = byte_compile()
    load = [os.getloadavg()]
    floor = []
    for r in range(repeats):
        floor.append(floor_process())
        for name in names:
            path = folder / f"{name}.atsp"
            order = ["exact", "elkai"] if r % 2 == 0 else ["elkai", "exact"]
            for m in order:
                if m == "elkai" and not have["elkai"]:
                    continue
                rows[name][m].append(
                    solve_process(path, m) if m == "exact" else bare_elkai_process(path)
                )
            if r == 0:
                if have["ortools"] and ortools_time > 0:
                    rows[name]["ortools"] = solve_process(path, "ortools", time_limit=ortools_time)
                for s in ls_seeds:
                    rows[name]["local-search"][str(s)] = solve_process(
                        path, "local-search", time_limit=ls_time, seed=s
                    )
            e = rows[name]["exact"][-1]
            k = rows[name]["elkai"][-1] if rows[name]["elkai"] else None
            log(
                f"repeat {r + 1} {name:8s} exact {e['process_s']:.2f} s {e['status']} {e['objective']}"
                + (f" | elkai {k['process_s']:.2f} s {k['objective']}" if k else "")
            )
        load.append(os.getloadavg())
    return {
        "folder": str(folder),
        "rows": rows,
        "peers": have,
        "repeats": repeats,
        "ortools_time": ortools_time,
        "ls_time": ls_time,
        "ls_seeds": list(ls_seeds),
        "loadavg": load,
        "cpus": os.cpu_count(),
        "floor": floor,
        "byte_compiled": compiled,
    }


def _gap(run: dict[str, Any] | None, opt: float) -> float | None:
    if not run or run.get("objective") is None:
        return None
    return (float(run["objective"]) - opt) / opt


def summary(res: dict[str, Any]) -> dict[str, Any]:
    out = {}
    for name, r in res["rows"].items():
        opt = r["opt"]
        ex, lk = r["exact"], r["elkai"]
        m = ex[0]["metrics"] if ex else {}
        row = {
            "n": m.get("n"),
            "opt": opt,
            "exact_s": statistics.median(x["process_s"] for x in ex),
            "exact_runs": [x["process_s"] for x in ex],
            "exact_in_method_s": statistics.median(x["runtime_s"] or 0.0 for x in ex),
            "exact_peak_mb": max(x["peak_mb"] for x in ex),
            "all_optimal": all(x["status"] == "optimal" and x["objective"] == opt for x in ex),
            "closed_by": sorted({x["metrics"].get("closed_by") for x in ex}, key=str),
            "mip_solves": m.get("mip_solves"),
            "assignment_bound": m.get("assignment_bound"),
            "subtour_lp_bound": m.get("subtour_lp_bound"),
        }
        if lk:
            row.update(
                elkai_s=statistics.median(x["process_s"] for x in lk),
                elkai_runs=[x["process_s"] for x in lk],
                elkai_solve_s=statistics.median(x["runtime_s"] for x in lk),
                elkai_peak_mb=max(x["peak_mb"] for x in lk),
                elkai_gap=max(_gap(x, opt) for x in lk),
            )
            row["ratio"] = row["exact_s"] / row["elkai_s"]
        if r["ortools"]:
            row.update(ortools_gap=_gap(r["ortools"], opt), ortools_peak_mb=r["ortools"]["peak_mb"])
        row["ls"] = {
            s: {
                "gap": _gap(x, opt),
                "s": x["runtime_s"],
                "process_s": x["process_s"],
                "stopped": x["metrics"].get("stopped"),
            }
            for s, x in r["local-search"].items()
        }
        out[name] = row
    return out


def markdown(res: dict[str, Any]) -> str:
    rows = summary(res)
    seeds = res["ls_seeds"]
    head = [
        "instance",
        "n",
        "optimum",
        "assignment bound",
        "subtour LP",
        "closed by",
        "MIP solves",
        f"exact process s (median of {res['repeats']})",
        "exact in-method s",
        "elkai process s",
        "elkai solve s",
        "exact / elkai (processes)",
        "exact peak MB",
        "elkai peak MB",
        f"OR-Tools gap % ({res['ortools_time']:.0f} s)",
        "elkai gap %",
    ]
    head += [f"local-search gap % seed {s} ({res['ls_time']:.0f} s)" for s in seeds]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def f(v, fmt):
        return "—" if v is None else format(v, fmt)

    for name, r in rows.items():
        cells = [
            name,
            f(r["n"], "d"),
            f"{r['opt']}",
            f(r["assignment_bound"], ".0f"),
            f(r["subtour_lp_bound"], ".2f"),
            ", ".join(str(c) for c in r["closed_by"])
            + ("" if r["all_optimal"] else " (NOT all optimal)"),
            f(r["mip_solves"], "d"),
            f"{r['exact_s']:.2f}",
            f"{r['exact_in_method_s']:.2f}",
            f(r.get("elkai_s"), ".2f"),
            f(r.get("elkai_solve_s"), ".2f"),
            f(r.get("ratio"), ".2f"),
            f"{r['exact_peak_mb']:.0f}",
            f(r.get("elkai_peak_mb"), ".0f"),
            f(None if r.get("ortools_gap") is None else 100 * r["ortools_gap"], ".2f"),
            f(None if r.get("elkai_gap") is None else 100 * r["elkai_gap"], ".2f"),
        ]
        cells += [
            f(
                None
                if r["ls"].get(str(s), {}).get("gap") is None
                else 100 * r["ls"][str(s)]["gap"],
                ".3f",
            )
            for s in seeds
        ]
        out.append("| " + " | ".join(cells) + " |")
    floor = [x["process_s"] for x in res.get("floor", [])]
    if floor:
        out.append(
            f'\nFloor, `python -c "import numpy, highspy"`: {statistics.median(floor):.2f} s (median of '
            f"{len(floor)}, one per repeat)."
        )
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument(
        "--tsplib",
        default=str(DEFAULT_DIR),
        help="folder of .atsp files with a README table of optima",
    )
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--ortools-time", type=float, default=30.0, help="0: no OR-Tools")
    p.add_argument("--ls-time", type=float, default=10.0)
    p.add_argument("--ls-seeds", default="0,1", help="empty: no local-search runs")
    p.add_argument("--no-peers", action="store_true")
    p.add_argument("--only", default=None, help="comma-separated instance names")
    p.add_argument("--json", default=None)
    p.add_argument("--md", default=None)
    a = p.parse_args(argv)
    names = [n.strip() for n in a.only.split(",")] if a.only else None
    t0 = time.perf_counter()
    res = run(
        Path(a.tsplib),
        names,
        repeats=a.repeats,
        ortools_time=a.ortools_time,
        ls_time=a.ls_time,
        ls_seeds=[int(s) for s in a.ls_seeds.split(",") if s.strip()],
        peers=not a.no_peers,
        log=lambda s: print(s, file=sys.stderr, flush=True),
    )
    res["wall_s"] = time.perf_counter() - t0
    res["summary"] = summary(res)
    text = markdown(res)
    print(text)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(res, fh, indent=1, default=str)
    if a.md:
        with open(a.md, "w") as fh:
            fh.write(text)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
