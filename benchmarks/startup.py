"""Start-up time of the light commands (``mobopt methods``, ``mobopt generate``, ``mobopt
instances``), measured as whole processes against a peer measured in the same run: a Python that
only imports numpy (the floor of any command that touches an instance).

    python benchmarks/startup.py [--repeats 7] [--json out.json]

For each command, the runs alternate with the peer's (A B A B ...); the table gives the medians
of wall and CPU seconds (user + system, from the operating system's accounting of the finished
child) and the median of the pair-by-pair ratios command / peer. Byte-compiled files should exist
(an installed package has them; ``python -m compileall src`` in a checkout run with
PYTHONDONTWRITEBYTECODE).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

PEER = [sys.executable, "-c", "import numpy"]


def commands(out_dir: str) -> dict[str, list[str]]:
    mob = [sys.executable, "-m", "mobopt"]
    return {
        "mobopt methods": [*mob, "methods"],
        "mobopt instances": [*mob, "instances"],
        "mobopt generate kdd (5 x 5 grid)": [
            *mob,
            "generate",
            "kdd",
            "--family",
            "grid",
            "--rows",
            "5",
            "--cols",
            "5",
            "--k",
            "2",
            "--seed",
            "1",
            "-o",
            os.path.join(out_dir, "g.yaml"),
        ],
        "mobopt --version": [*mob, "--version"],
    }


def run_once(argv: list[str]) -> tuple[float, float]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if done.returncode != 0:
        raise RuntimeError(f"exit status {done.returncode}")
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def measure(repeats: int) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, argv in commands(tmp).items():
            try:
                run_once(argv), run_once(PEER)  # warm-up
            except RuntimeError as exc:  # a command this version does not have
                print(f"{name}: not measured ({exc})", file=sys.stderr)
                continue
            a, b = [], []
            for _ in range(repeats):
                a.append(run_once(argv))
                b.append(run_once(PEER))
            rows.append(
                {
                    "command": name,
                    "wall_s": statistics.median(w for w, _ in a),
                    "cpu_s": statistics.median(c for _, c in a),
                    "peer_wall_s": statistics.median(w for w, _ in b),
                    "peer_cpu_s": statistics.median(c for _, c in b),
                    "ratio_wall": statistics.median(x[0] / y[0] for x, y in zip(a, b)),
                    "ratio_cpu": statistics.median(x[1] / y[1] for x, y in zip(a, b)),
                    "repeats": repeats,
                }
            )
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    rows = measure(args.repeats)
    print(
        "| command | wall s | CPU s | peer wall s | peer CPU s | wall / peer | CPU / peer |\n"
        "|---|---|---|---|---|---|---|"
    )
    for r in rows:
        print(
            f"| `{r['command']}` | {r['wall_s']:.3f} | {r['cpu_s']:.3f} | {r['peer_wall_s']:.3f} "
            f"| {r['peer_cpu_s']:.3f} | {r['ratio_wall']:.2f} | {r['ratio_cpu']:.2f} |"
        )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"load_average": os.getloadavg(), "rows": rows}, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
