"""Sink tracking benchmark: the thesis's TPM-vs-physical comparisons over many seeds, and the cost
of one filter step at 550, 10,000 and 100,000 nodes (report: docs/benchmarks/tracking.md).

    python -m benchmarks.tracking_speed [--seeds 100] [--sizes 550,10000,100000]
                                               [--json OUT.json] [--md OUT.md]

Comparisons: ``mobopt simulate`` on the bundled ``tracking-thesis`` instance (and on variants that
change one unstated parameter at a time), ``--seeds`` trials each: trial i draws the random
motion from seed 1 + i and the measurement noise from seed i. Step cost: the discrete
(information-form) filter on grid layouts of the thesis's density (1.3 m spacing, radio range
1.5 m, 5 anchors by the extreme-node rule), both domains; the median wall time of the steps of
one 100-sample run in CPU time of the thread (what the step costs) and in wall time (what it
took on this machine, waits for a core included), the map build time (radio graph, hop counts,
SVD, k-d trees) separately.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import platform
import resource
import sys
import time
from typing import Any

import numpy as np

from mobopt import api

THESIS = {
    "prediction_error": {"physical": 0.47, "tpm": 0.65},
    "full_detection_nodes": {"physical": 9, "tpm": 15},
    "detection_6": {"physical": 0.92, "tpm": 0.84},
    "coverage_min": 0.5,
    "coverage_share_0.8": 0.86,
}


def _variants(base) -> list[tuple[str, str, Any, dict]]:
    """(label, filter, epsilon, instance changes): one unstated parameter changed at a time."""
    slow = dict(base.motion, speed=(0.3, 1.0))
    return [
        ("default (rekf, eps 0.1)", "rekf", None, {}),
        ("ekf (eps 0)", "ekf", None, {}),
        ("rekf, eps 0.05", "rekf", 0.05, {}),
        ("rekf, speeds 0.3-1.0 m/s", "rekf", None, {"motion": slow}),
        ("ekf, speeds 0.3-1.0 m/s", "ekf", None, {"motion": slow}),
        (
            "rekf, physical sensors report probabilities",
            "rekf",
            None,
            {"physical_measurement": "probability"},
        ),
        (
            "ekf, physical sensors report probabilities",
            "ekf",
            None,
            {"physical_measurement": "probability"},
        ),
        ("rekf, raw TPM scale (thesis)", "rekf", None, {"tpm_scale": "raw"}),
        ("rekf, no track re-acquisition", "rekf", None, {"reacquire": False}),
        ("rekf, 2 samples ahead", "rekf", None, {"horizon": 2}),
    ]


def comparisons(seeds: int) -> list[dict]:
    from mobopt.solvers.tracking import simulate_tracking

    base = api.load("tracking-thesis")
    rows = []
    for label, name, eps, change in _variants(base):
        inst = dataclasses.replace(base, **change) if change else base
        t0 = time.perf_counter()
        rep = simulate_tracking(inst, trials=seeds, seed=0, filter=name, epsilon=eps)
        s = rep["summary"]
        det = s["detection_probability"]
        full = {
            d: next((n for n, p in zip(det["nodes"], det[d]) if p >= 1 - 1e-12), None)
            for d in ("physical", "tpm")
        }
        rows.append(
            {
                "variant": label,
                "filter": name,
                "epsilon": rep["epsilon"],
                "trials": seeds,
                "estimation_error": {
                    d: s["estimation_error"][d]["mean"] for d in ("physical", "tpm")
                },
                "prediction_error": {
                    d: s["prediction_error"][d]["mean"] for d in ("physical", "tpm")
                },
                "prediction_error_std": {
                    d: s["prediction_error"][d]["std"] for d in ("physical", "tpm")
                },
                "required_nodes": {d: s["required_nodes"][d]["mean"] for d in ("physical", "tpm")},
                "full_detection_all": full,
                "full_detection_per_run_mean": {
                    d: s["full_detection_nodes"][d]["mean"] for d in ("physical", "tpm")
                },
                "detection_6": {d: det[d][5] for d in ("physical", "tpm")},
                "detection_9": {d: det[d][8] for d in ("physical", "tpm")},
                "detection_15": {d: det[d][14] for d in ("physical", "tpm")},
                "coverage": s["coverage"],
                "guard_events": s["guard_events"],
                "reacquisitions": s["reacquisitions"],
                "no_detection_samples": s["no_detection_samples"],
                "seconds": time.perf_counter() - t0,
            }
        )
        print(
            f"{label:36s} pred phys {rows[-1]['prediction_error']['physical']:.3f} tpm "
            f"{rows[-1]['prediction_error']['tpm']:.3f}  ({rows[-1]['seconds']:.0f} s)",
            flush=True,
        )
    return rows


MOTION_1 = {"model": "cv", "start": (15.0, 1.0), "velocity": (0.0, 0.9), "duration": 30.0}
MOTION_2 = {
    "model": "ca",
    "start": (1.0, 1.0),
    "velocity": (1.2, 0.48),
    "acceleration": (-0.04, 0.0),
    "duration": 60.0,
}


def motions(seeds: int) -> list[dict]:
    """The thesis's section 3.4: motions 1 (constant speed, bottom to top) and 2 (the U-turn)
    tracked in the TPM; estimation error in map units and in metres (back-mapped) after the first
    10 s (the thesis's "stable stage"), over ``seeds`` noise seeds."""
    from mobopt.solvers.tracking import filter_config, run_filter

    base = api.load("tracking-thesis")
    rows = []
    for label, mot in (
        ("motion 1 (cv, 0.9 m/s up the middle, 30 s)", MOTION_1),
        ("motion 2 (ca U-turn, 60 s)", MOTION_2),
    ):
        for scale in ("raw", "links"):
            for eps in (0.0, 0.1):
                inst = dataclasses.replace(base, motion=mot, tpm_scale=scale)
                truth = inst.default_truth
                truth_t = inst.truth_tpm(truth)
                units, metres, reacq = [], [], []
                for seed in range(seeds):
                    run = run_filter(
                        inst, filter_config(inst, domain="tpm", epsilon=eps), seed=seed, truth=truth
                    )
                    units.append(float(np.hypot(*(run.estimates - truth_t).T)[10:].mean()))
                    metres.append(float(np.hypot(*(run.estimates_xy - truth.pos).T)[10:].mean()))
                    reacq.append(run.reacquired)
                rows.append(
                    {
                        "motion": label,
                        "tpm_scale": scale,
                        "epsilon": eps,
                        "seeds": seeds,
                        "map_units": float(np.mean(units)),
                        "map_units_std": float(np.std(units)),
                        "metres": float(np.mean(metres)),
                        "reacquisitions_per_run": float(np.mean(reacq)),
                        "map_scale": float(inst.tpm.scale),
                    }
                )
                print(
                    f"{label:44s} {scale:5s} eps {eps:.1f}: {rows[-1]['map_units']:.3f} map units, "
                    f"{rows[-1]['metres']:.3f} m",
                    flush=True,
                )
    return rows


def _grid_instance(n: int):
    from mobopt.problems import instance_from_dict

    if n == 550:
        return api.load("tracking-thesis")
    rows = int(round(math.sqrt(n)))
    while n % rows:
        rows -= 1
    cols = n // rows
    spacing = 1.3
    w, h = spacing * (cols - 1), spacing * (rows - 1)
    doc = {
        "problem": "tracking",
        "name": f"tracking-grid-{n}",
        "seed": 1,
        "field": {"width": w, "height": h},
        "nodes": {"layout": "grid", "rows": rows, "cols": cols},
        "radio_range": 1.5,
        "anchors": {"count": 5, "rule": "ens"},
        "sensing": {"d0": 1.5, "a": 0.75},
        "motion": {
            "model": "random",
            "duration": 100.0,
            "speed": [0.5, 1.5],
            "segment": [5.0, 15.0],
            "varying": True,
        },
        "epsilon": 0.1,
    }
    return instance_from_dict(doc)


def step_costs(sizes: list[int]) -> list[dict]:
    from mobopt.solvers.tracking import filter_step_cost

    out = []
    for n in sizes:
        t0 = time.perf_counter()
        inst = _grid_instance(n)
        _ = inst.tpm
        build = time.perf_counter() - t0
        for dom in ("physical", "tpm"):
            for integ in ("discrete", "continuous") if n == 550 else ("discrete",):
                c = filter_step_cost(inst, domain=dom, integrator=integ)
                c["map_build_s"] = build
                out.append(c)
                print(
                    f"n = {inst.n:>7,} {dom:8s} {integ:10s} CPU median {c['cpu_median_s'] * 1e3:.3f} "
                    f"p90 {c['cpu_p90_s'] * 1e3:.3f} max {c['cpu_max_s'] * 1e3:.3f} ms; wall median {c['median_s'] * 1e3:.3f} ms/step "
                    f"(mean {c['mean_s'] * 1e3:.3f}, max {c['max_s'] * 1e3:.3f}; {c['nodes_per_update']:.1f} "
                    f"nodes/update; map {build:.2f} s)",
                    flush=True,
                )
    return out


def _fmt(x, nd=2):
    return "-" if x is None else (f"{x:.{nd}f}" if isinstance(x, float) else str(x))


def markdown(comp: list[dict], costs: list[dict], seeds: int, mot: list[dict] | None = None) -> str:
    lines = [
        "# Sink tracking: TPM vs physical tracking, and the cost of a filter step",
        "",
        "Produced by `python -m benchmarks.tracking_speed` "
        f"(--seeds {seeds}); machine: {platform.processor() or platform.machine()}, Python "
        f"{platform.python_version()}, a shared 2-core box (times are upper bounds).",
        "",
        "## Comparison over seeds (bundled `tracking-thesis`)",
        "",
        "550 nodes on a 25 x 22 grid in 30 m x 30 m, 5 anchors by the extreme-node rule, d0 = 1.5 m,",
        "dt = 1 s, N = 0.1 I, Q = R = I, eta = 0.05, xi = 10, reading noise std 0.1 (covariance 0.01),",
        "random-direction motion with sharp turns at the boundary for 100 s; the filter predicts one",
        "sample ahead. The TPM errors are the thesis's *corresponding* errors: the TPM prediction mapped",
        "back to the field by the mean of its 3 nearest nodes in the map, in metres. Required nodes",
        'follow Definition 1 in each domain\'s own coordinates; "nodes for 100 %" is the smallest n',
        "with which every sample of every run is detected (the thesis: of its one run). Coverage is",
        "|T ∩ P| / |P| for the 9 nodes nearest the physical prediction (P) and the 15 nodes nearest the",
        "TPM prediction in the map (T), over the samples where the physical prediction is the better.",
        "",
        "| variant | pred. error phys (m) | pred. error TPM (m) | est. error phys / TPM (m) | "
        "detect. with 6 nodes phys / TPM | nodes for 100 % phys / TPM | coverage mean / min / share ≥ 0.8 |"
        " re-acquisitions phys / TPM |",
        "|---|---|---|---|---|---|---|---|",
        f"| **thesis** (one run) | {THESIS['prediction_error']['physical']} | {THESIS['prediction_error']['tpm']} | "
        f"≈ 0.5 units (TPM, stable stage) | {THESIS['detection_6']['physical']} / {THESIS['detection_6']['tpm']} | "
        f"{THESIS['full_detection_nodes']['physical']} / {THESIS['full_detection_nodes']['tpm']} | "
        f"- / {THESIS['coverage_min']} / {THESIS['coverage_share_0.8']} | - |",
    ]
    for r in comp:
        c = r["coverage"]
        fd = r["full_detection_all"]
        lines.append(
            f"| {r['variant']} | {r['prediction_error']['physical']:.3f} ± {r['prediction_error_std']['physical']:.3f} | "
            f"{r['prediction_error']['tpm']:.3f} ± {r['prediction_error_std']['tpm']:.3f} | "
            f"{r['estimation_error']['physical']:.3f} / {r['estimation_error']['tpm']:.3f} | "
            f"{r['detection_6']['physical']:.3f} / {r['detection_6']['tpm']:.3f} | "
            f"{_fmt(fd['physical'])} / {_fmt(fd['tpm'])} (per run {r['full_detection_per_run_mean']['physical']:.1f} / "
            f"{r['full_detection_per_run_mean']['tpm']:.1f}) | "
            f"{_fmt(c['mean'])} / {_fmt(c['min'])} / {_fmt(c['share_at_least_0.8'])} | "
            f"{r['reacquisitions']['physical']} / {r['reacquisitions']['tpm']} |"
        )
    lines += [
        "",
        '± is the standard deviation of the per-run means over the seeds. "-" in nodes for 100 %: more',
        "than 25 nodes.",
        "",
    ]
    if mot:
        lines += [
            "## Motions 1 and 2 in the TPM (the thesis's section 3.4)",
            "",
            "The same field; motion 1 goes straight up the middle at 0.9 m/s for 30 s (the thesis's",
            "speed is not given), motion 2 is the thesis's U-turn. The estimation error is measured",
            "after the first 10 s (the thesis's \"stable stage\"), in map units (the raw map's or the",
            "link-scaled map's) and in metres after the back-map. The thesis reports about 0.5 units",
            "for both motions.",
            "",
            "| motion | map scale | epsilon | error (map units) | error (m) | re-acquisitions per run |",
            "|---|---|---|---|---|---|",
        ]
        for r in mot:
            lines.append(
                f"| {r['motion']} | {r['tpm_scale']} ({r['map_scale']:.3g}) | {r['epsilon']:g} | "
                f"{r['map_units']:.3f} ± {r['map_units_std']:.3f} | {r['metres']:.3f} | "
                f"{r['reacquisitions_per_run']:.1f} |"
            )
        lines.append("")
    lines += [
        "## Cost of one filter step",
        "",
        "Grid layouts at the thesis's density (1.3 m spacing, radio range 1.5 m); the update uses only",
        "the nodes within d0 of the estimate (k-d tree), so the step cost does not grow with n. CPU time",
        "is the thread's own time; wall time also counts the waits for a core on this shared machine",
        "(load average 7-8 on 2 cores during the run), which is where the wall-time spikes come from.",
        "",
        "| nodes | domain | integrator | CPU ms/step: median | 90th pct. | max | wall ms/step: median | 90th pct. | mean | max | nodes per update | map build (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in costs:
        lines.append(
            f"| {c['nodes']:,} | {c['domain']} | {c['integrator']} | {c['cpu_median_s'] * 1e3:.3f} | "
            f"{c['cpu_p90_s'] * 1e3:.3f} | {c['cpu_max_s'] * 1e3:.3f} | {c['median_s'] * 1e3:.3f} | "
            f"{c['p90_s'] * 1e3:.3f} | {c['mean_s'] * 1e3:.3f} | {c['max_s'] * 1e3:.3f} | {c['nodes_per_update']:.1f} | "
            f"{c['map_build_s']:.2f} |"
        )
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--seeds", type=int, default=100)
    p.add_argument("--sizes", default="550,10000,100000")
    p.add_argument("--json", default=None)
    p.add_argument("--md", default=None)
    p.add_argument("--no-comparison", action="store_true")
    p.add_argument("--no-motions", action="store_true")
    args = p.parse_args(argv)
    from mobopt.core.errors import InstanceError
    from mobopt.core.files import check_output

    try:  # before minutes of measuring: a destination that cannot be written ends the run now
        for path, what in ((args.json, "--json"), (args.md, "--md")):
            if path:
                check_output(path, what)
    except InstanceError as exc:
        print(f"tracking_speed: error: {exc}", file=sys.stderr)
        return 2
    sizes = [int(s) for s in args.sizes.split(",") if s]
    costs = step_costs(sizes)
    mot = [] if args.no_motions else motions(args.seeds)
    comp = [] if args.no_comparison else comparisons(args.seeds)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"peak memory {peak:.0f} MB", file=sys.stderr)
    for path in (args.json, args.md):  # check_output accepts missing folders: make them
        if path:
            os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(
                {
                    "comparisons": comp,
                    "motions": mot,
                    "step_costs": costs,
                    "seeds": args.seeds,
                    "peak_mb": peak,
                },
                fh,
                indent=1,
            )
    if args.md:
        with open(args.md, "w", encoding="utf-8") as fh:
            fh.write(markdown(comp, costs, args.seeds, mot))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
