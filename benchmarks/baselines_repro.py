"""Reproduce the thesis's comparisons with MASP and MobiCluster (ch. 5 and ch. 6).

    python benchmarks/baselines_repro.py [--seeds 10] [--out docs/benchmarks]

Writes ``baselines_raw.json`` and ``baselines.png`` into ``--out``. Part 1 (ch. 5): alive nodes
over rounds for the corrected and the literal protocol, MASP and MobiCluster on the bundled
uniform and non-uniform 250-node instances, FND/HND per seed, and MobiCluster's FND under a sweep
of its open choices (cover radii, aggregation, rendezvous range, reclustering period). Part 2
(ch. 6): energy per node per tour and lifetime against N for I1, I2, MASP and MobiCluster in the
hop-count model, and the same ratios under a sweep of M and MobiCluster's aggregation.
Every baseline run is replayed by its ledger; a run whose books do not balance stops the script.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from mobopt import api  # noqa: E402
from mobopt.solvers.cluster_baselines import (  # noqa: E402
    MaspSettings,
    MobiClusterSettings,
    check_run,
    simulate_flow,
)
from mobopt.solvers.cluster_protocol_batch import simulate_runs  # noqa: E402
from mobopt.solvers.cluster_radius import simulate_cluster_radius  # noqa: E402

INSTANCES = {
    "uniform": "cluster-protocol-uniform-250",
    "non-uniform": "cluster-protocol-nonuniform-250",
}


def _stats(v):
    a = np.asarray(v, float)
    return {
        "mean": float(a.mean()),
        "std": float(a.std()),
        "min": float(a.min()),
        "max": float(a.max()),
        "values": [float(x) for x in a],
    }


def _curve(runs):
    """Mean alive nodes per round over the runs, up to the shortest run (every run stops at its
    HND, so a longer mean would mix in padding)."""
    length = min(len(r.alive) for r in runs)
    return np.mean([np.asarray(r.alive[:length], float) for r in runs], axis=0)


def _flow(inst, variant, settings, seeds, until):
    runs = []
    for s in seeds:
        run = simulate_flow(inst, variant, settings, seed=s, until=until)
        ev = check_run(inst, run)
        if not ev.feasible:
            raise SystemExit(f"{variant} seed {s}: ledger rejects the run: {ev.violations[:3]}")
        runs.append(run)
    return runs


def part1(seeds, log):
    out = {}
    for layout, name in INSTANCES.items():
        inst = api.load(name)
        res = {}
        t0 = time.perf_counter()
        for v in ("corrected", "thesis"):
            runs = simulate_runs(inst, v, seeds, until="hnd")
            res[v] = runs
        res["mobicluster"] = _flow(inst, "mobicluster", MobiClusterSettings(), seeds, "hnd")
        res["masp"] = _flow(inst, "masp", MaspSettings(), seeds[:1], "hnd")  # deterministic
        out[layout] = {
            v: {
                "fnd": _stats([r.fnd for r in rs]),
                "hnd": _stats([r.hnd for r in rs]),
                "curve": [round(x, 2) for x in _curve(rs).tolist()],
            }
            for v, rs in res.items()
        }
        info = res["masp"][0].infos[0]
        out[layout]["masp"]["assignment"] = info
        out[layout]["seconds"] = time.perf_counter() - t0
        log(f"{layout}: " + ", ".join(f"{v} FND {out[layout][v]['fnd']['mean']:.0f}" for v in res))
    return out


def part1_sweep(seeds, log):
    base = MobiClusterSettings()
    grid = {
        "default (20/30 m, 0.3, RN 100 m, k 30)": base,
        "radii 30/45 m": dataclasses.replace(base, radius_near=30.0, radius_far=45.0),
        "radii 40/60 m": dataclasses.replace(base, radius_near=40.0, radius_far=60.0),
        "aggregation 0.7": dataclasses.replace(base, aggregation=0.7),
        "aggregation 1.0 (none)": dataclasses.replace(base, aggregation=1.0),
        "one packet per cluster (aggregation 1/(m+1))": None,
        "RN range 30 m": dataclasses.replace(base, rn_range=30.0),
        "RN range 60 m": dataclasses.replace(base, rn_range=60.0),
        "recluster every round (k 1)": dataclasses.replace(base, rounds_per_cycle=1),
        "recluster every 10 rounds": dataclasses.replace(base, rounds_per_cycle=10),
        "candidate p 0.1": dataclasses.replace(base, candidate_p=0.1),
        "candidate p 0.4": dataclasses.replace(base, candidate_p=0.4),
    }
    out = {}
    for layout, name in INSTANCES.items():
        inst = api.load(name)
        out[layout] = {}
        for label, s in grid.items():
            if s is None:
                continue
            runs = _flow(inst, "mobicluster", s, seeds, "fnd")
            out[layout][label] = _stats([r.fnd for r in runs])
            log(f"  {layout} mobicluster {label}: FND {out[layout][label]['mean']:.0f}")
        for label, s in {
            "MASP exact assignment": MaspSettings(),
            "MASP greedy assignment": MaspSettings(assignment="greedy"),
            "MASP bus 20 m/s": MaspSettings(speed=20.0),
            "MASP bus 40 m/s (contact time binds; IP limited to 30 s)": MaspSettings(
                speed=40.0, time_limit=30.0
            ),
            "MASP slack 1 hop": MaspSettings(slack=1),
        }.items():
            run = _flow(inst, "masp", s, [0], "fnd")[0]
            out[layout][label] = {"fnd": run.fnd, "assignment": run.infos[0]}
            log(f"  {layout} {label}: FND {run.fnd}, {run.infos[0]}")
    return out


def part1_more(seeds, log):
    """MobiCluster's FND over more seeds: the default and the radii that order the layouts."""
    out = {}
    settings = {
        "default": MobiClusterSettings(),
        "radii 30/45 m": MobiClusterSettings(radius_near=30.0, radius_far=45.0),
    }
    for layout, name in INSTANCES.items():
        inst = api.load(name)
        out[layout] = {}
        for label, s in settings.items():
            runs = _flow(inst, "mobicluster", s, seeds, "fnd")
            out[layout][label] = _stats([r.fnd for r in runs])
            st = out[layout][label]
            log(
                f"  {layout} mobicluster {label}, {len(seeds)} seeds: FND {st['mean']:.0f} ± "
                f"{st['std']:.0f} (standard error {st['std'] / np.sqrt(len(seeds)):.0f})"
            )
    return out


def part2(trials, log, measurements=None, aggregation_note=""):
    out = {}
    for n in (200, 400, 600, 800):
        inst = api.load(f"cluster-radius-n{n}")
        if measurements is not None:
            inst = dataclasses.replace(inst, measurements=measurements)
        rep = simulate_cluster_radius(inst, trials=trials, seed=0, schemes="I1,I2,masp,mobicluster")
        row = {}
        for s in ("I1", "I2", "masp", "mobicluster"):
            row[s] = {
                "energy_per_node": rep[s]["energy_per_node"],
                "lifetime": rep[s]["lifetime"],
                "max_node_energy": rep[s]["max_node_energy"],
                "clusters": rep[s]["clusters"],
            }
            if s in ("masp", "mobicluster") and not rep[s]["books_balance"]:
                raise SystemExit(f"ch. 6 {s} N={n}: the books do not balance")
        row["analytic_energy_per_node"] = rep["analytic"]["energy_per_node"]
        out[n] = row
        log(
            f"  ch6 N={n} M={inst.measurements}: "
            + ", ".join(
                f"{s} E {row[s]['energy_per_node']['mean']:.1f} L {row[s]['lifetime']['mean']:.1f}"
                for s in ("I1", "I2", "masp", "mobicluster")
            )
        )
    return out


def part2_sweep(trials, log):
    """MobiCluster's open choices in ch. 6 on the same deployments as ``simulate``'s seeds."""
    from mobopt.solvers.cluster_radius import deploy
    from mobopt.solvers.cluster_radius_baselines import mobicluster_tours

    grid = {
        "default (radii 2/3, aggregation 0.3)": {},
        "aggregation 0.7": {"aggregation": 0.7},
        "aggregation 1.0 (none)": {"aggregation": 1.0},
        "radii 3/4": {"radius_near": 3.0, "radius_far": 4.0},
        "radii 4/6": {"radius_near": 4.0, "radius_far": 6.0},
        "candidate p 0.1": {"candidate_p": 0.1},
    }
    out = {}
    for n in (200, 400, 600, 800):
        inst = api.load(f"cluster-radius-n{n}")
        children = np.random.SeedSequence(0).spawn(trials)
        deps = []
        for child in children:
            s_dep, _, _, _, s_mc = child.spawn(5)
            deps.append((deploy(inst, np.random.default_rng(s_dep)), s_mc))
        out[n] = {}
        for label, kw in grid.items():
            rows = [mobicluster_tours(inst, d, np.random.default_rng(sm), **kw) for d, sm in deps]
            out[n][label] = {
                "energy_per_node": _stats([r["energy_per_node"] for r in rows]),
                "lifetime": _stats([r["lifetime"] for r in rows]),
            }
            log(
                f"  ch6 N={n} mobicluster {label}: E {out[n][label]['energy_per_node']['mean']:.1f}"
                f" L {out[n][label]['lifetime']['mean']:.1f}"
            )
    return out


def figure(res, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    names = {
        "corrected": "corrected",
        "thesis": "literal",
        "masp": "MASP",
        "mobicluster": "MobiCluster",
    }
    for ax, layout in zip(axes[0], INSTANCES):
        for v, lab in names.items():
            c = res["ch5"][layout][v]["curve"]
            ax.plot(
                np.arange(1, len(c) + 1),
                c,
                label=f"{lab} (FND {res['ch5'][layout][v]['fnd']['mean']:.0f})",
            )
        ax.axvline(
            960 if layout == "uniform" else 740,
            color="k",
            ls=":",
            lw=1,
            label=f"thesis MobiCluster FND {960 if layout == 'uniform' else 740}",
        )
        ax.set_title(f"ch. 5, {layout}, 250 nodes: alive nodes")
        ax.set_xlabel("round")
        ax.set_ylabel("alive nodes")
        ax.legend(fontsize=7)
    ns = sorted(int(n) for n in res["ch6"])
    for ax, key, lab in (
        (axes[1][0], "energy_per_node", "energy per node per tour (P units)"),
        (axes[1][1], "lifetime", "lifetime (tours to first death)"),
    ):
        for s in ("I1", "I2", "masp", "mobicluster"):
            y = [res["ch6"][n][s][key]["mean"] for n in ns]
            ax.plot(ns, y, marker="o", label=s + (" (M = 40)" if s in ("I1", "I2") else ""))
        for m, style in ((10, ":"), (20, "-.")):
            if f"ch6_M{m}" in res:
                y = [res[f"ch6_M{m}"][n]["I2"][key]["mean"] for n in ns]
                ax.plot(ns, y, style, color="C1", marker=".", label=f"I2, M = {m}")
        if key == "energy_per_node":
            ax.plot(
                ns,
                [res["ch6"][n]["analytic_energy_per_node"] for n in ns],
                "k--",
                label="analytic E*/N (M = 40)",
            )
        ax.set_xlabel("N")
        ax.set_title(f"ch. 6: {lab}")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--sweep-seeds", type=int, default=5)
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--more-seeds", type=int, default=30)
    ap.add_argument("--out", default="docs/benchmarks")
    ap.add_argument(
        "--parts", default="all", help="all, or a list of ch5,ch5_sweep,ch6,ch6_M,ch6_sweep"
    )
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()

    def log(msg):
        print(f"[{time.perf_counter() - t0:7.1f} s] {msg}", flush=True)

    raw = out / "baselines_raw.json"
    parts = set(args.parts.split(","))
    res = {"settings": vars(args)}
    if parts != {"all"} and raw.exists():  # add to an earlier run's results
        res = json.loads(raw.read_text())
        for key in ("ch6", "ch6_M10", "ch6_M20", "ch6_M30", "ch6_sweep"):
            if key in res:
                res[key] = {int(k): v for k, v in res[key].items()}
    if parts & {"all", "ch5"}:
        res["ch5"] = part1(list(range(args.seeds)), log)
    if parts & {"all", "ch5_sweep"}:
        res["ch5_sweep"] = part1_sweep(list(range(args.sweep_seeds)), log)
    if parts & {"all", "ch5_more"}:
        res["ch5_more"] = part1_more(list(range(args.more_seeds)), log)
    if parts & {"all", "ch6"}:
        res["ch6"] = part2(args.trials, log)
        res["ch6_M10"] = part2(args.trials, log, measurements=10)
    if parts & {"all", "ch6_M"}:
        for m in (20, 30):
            res[f"ch6_M{m}"] = part2(args.trials, log, measurements=m)
    if parts & {"all", "ch6_sweep"}:
        res["ch6_sweep"] = part2_sweep(args.trials, log)
    res["seconds_" + args.parts] = time.perf_counter() - t0
    raw.write_text(json.dumps(res, indent=1, default=str))
    figure(res, out / "baselines.png")
    log(f"wrote {out / 'baselines_raw.json'} and {out / 'baselines.png'}")


if __name__ == "__main__":
    main()
