"""Lifetimes, speed and LP gaps of the cluster protocol (the numbers of docs/benchmarks/cluster_protocol.md).

Run ``python -m benchmarks.cluster_protocol_bench PART [--seeds N] [--workers W] [--json OUT]``:

``compare``
    FND and HND of corrected, thesis, EEUC and LEACH over ``--seeds`` election seeds on the
    bundled 250-node uniform and non-uniform instances, and on 200 / 300-node layouts (seed 1);
``timing``
    seconds per simulated run of 250 nodes (to FND and to HND) per variant, median of the seeds;
    for corrected and thesis also the batched simulator's seconds per run (100 seeds at once, to FND);
``lp``
    per variant, the first cycle's clustering frozen: the variant's own routing (its FND) against
    the maximum-lifetime LP bound of the same clustering;
``sweep``
    the thesis's sweep: alpha in {0.2, ..., 0.6} x R0 in {10, ..., 50} x two layouts, ``--seeds``
    election seeds each (the thesis used 100), the ``--variants`` (default corrected and thesis)
    to FND, each variant timed on its own over ``--workers`` processes; every setting's seeds
    run as one batch (:mod:`mobopt.solvers.cluster_protocol_batch`, the structural checks on);
    mean FND and clusters per setting, and the wall time per variant;
``large``
    one corrected run of ``--nodes`` (default 10,000) uniform nodes at the 250-node density, to FND.

The machine may be shared: timings are wall-clock medians of this run only.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np

from mobopt.instances.cluster_protocol import ClusterProtocolInstance, Protocol, generate_layout

VARIANTS = ("corrected", "thesis", "eeuc", "leach")


def make(
    count=250,
    layout="uniform",
    seed=1,
    alpha=0.4,
    R0=30.0,
    width=100.0,
    height=100.0,
    ms_range=30.0,
):
    xy = generate_layout(count, layout, width, height, seed)
    return ClusterProtocolInstance(
        xy=xy,
        ids=tuple(range(count)),
        width=width,
        height=height,
        route=np.array([[0.0, 0.0], [width, 0.0]]),
        ms_range=ms_range,
        protocol=Protocol(alpha=alpha, R0=R0),
        name=f"{layout}-{count}",
    )


def _runs(inst, variant, seeds, until):
    from mobopt.solvers.cluster_protocol import Network, simulate_run

    net = Network.build(inst, variant)
    return [
        simulate_run(inst, variant, seed=s, until=until, record=False, net=net)
        for s in range(seeds)
    ]


def part_compare(seeds: int) -> dict:
    out = {}
    cases = [
        ("uniform", 250),
        ("non-uniform", 250),
        ("uniform", 200),
        ("non-uniform", 200),
        ("uniform", 300),
        ("non-uniform", 300),
    ]
    for layout, count in cases:
        inst = make(count, layout)
        row = {}
        for v in VARIANTS:
            runs = _runs(inst, v, seeds, "hnd")
            f = [r.fnd for r in runs]
            h = [r.hnd for r in runs]
            row[v] = {
                "fnd_mean": float(np.mean(f)),
                "fnd_std": float(np.std(f)),
                "fnd_min": int(min(f)),
                "hnd_mean": float(np.mean(h)),
                "hnd_std": float(np.std(h)),
                "clusters": float(np.mean([np.mean(r.clusters) for r in runs])),
            }
        out[f"{layout}-{count}"] = row
        print(layout, count, {v: round(row[v]["fnd_mean"]) for v in VARIANTS}, flush=True)
    return out


def part_timing(seeds: int, batch: int = 100) -> dict:
    """Single runs (median of ``seeds``) and, for corrected and thesis, one batch of ``batch``
    seeds (its wall time per run), all to FND, on the default 250-node uniform setting."""
    from mobopt.solvers.cluster_protocol_batch import BATCH_VARIANTS, simulate_batch

    inst = make(250, "uniform")
    out = {}
    for v in VARIANTS:
        to_fnd = [r.wall_time for r in _runs(inst, v, seeds, "fnd")]
        to_hnd = [r.wall_time for r in _runs(inst, v, seeds, "hnd")]
        out[v] = {"to_fnd_s": statistics.median(to_fnd), "to_hnd_s": statistics.median(to_hnd)}
        if v in BATCH_VARIANTS:
            t0 = time.perf_counter()
            simulate_batch(inst, v, list(range(batch)), until="fnd", energy_by_role=False)
            out[v]["batched_to_fnd_s"] = (time.perf_counter() - t0) / batch
            out[v]["batch"] = batch
        print(v, out[v], flush=True)
    return out


def part_lp(seeds: int) -> dict:
    from mobopt.solvers.cluster_protocol import first_cycle, frozen_lifetime, lifetime_bound

    out = {}
    for layout in ("uniform", "non-uniform"):
        inst = make(250, layout)
        for v in ("corrected", "thesis", "eeuc", "leach"):
            gaps, etas, lps = [], [], []
            for s in range(seeds):
                cyc, E1, _ = first_cycle(inst, s, v)
                if cyc is None:
                    continue
                eta = frozen_lifetime(E1, cyc.e, cyc.head >= 0)
                res, model = lifetime_bound(inst, cyc.head, E1, cyc.next)
                lp = float(model.T.value)
                etas.append(eta)
                lps.append(lp)
                gaps.append((np.floor(lp + 1e-9) - eta) / max(np.floor(lp + 1e-9), 1))
            out[f"{layout}/{v}"] = {
                "own_routing_fnd": float(np.mean(etas)),
                "lp_bound": float(np.mean(lps)),
                "mean_gap": float(np.mean(gaps)),
                "max_gap": float(np.max(gaps)),
            }
            print(layout, v, out[f"{layout}/{v}"], flush=True)
    return out


SWEEP_ALPHAS = (0.2, 0.3, 0.4, 0.5, 0.6)
SWEEP_R0 = (10.0, 20.0, 30.0, 40.0, 50.0)
SWEEP_LAYOUTS = ("uniform", "non-uniform")


def _sweep_cell(args):
    """One setting of the sweep, all its seeds in one batch (the structural checks on)."""
    import resource

    from mobopt.solvers.cluster_protocol_batch import simulate_runs

    layout, alpha, R0, variant, seeds = args
    t0 = time.perf_counter()
    inst = make(250, layout, alpha=alpha, R0=R0)
    runs = simulate_runs(
        inst, variant, list(range(seeds)), until="fnd", checks=True, energy_by_role=False
    )
    f = [r.fnd for r in runs]
    row = {
        "fnd": float(np.mean(f)),
        "fnd_std": float(np.std(f)),
        "fnd_min": int(min(f)),
        "clusters": float(np.mean([r.clusters[0] for r in runs if r.clusters] or [0])),
        "cycles": float(np.mean([len(r.clusters) for r in runs])),
        "stopped": sum(bool(r.stopped) for r in runs),
        "reachable": int(inst.reachable.sum()),
        "cell_s": time.perf_counter() - t0,
        "worker_peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }
    return (layout, alpha, R0, variant), row


def _warm(_):
    """Load what every cell needs (numpy, scipy's k-d tree and sparse code) before the clock matters."""
    from mobopt.solvers.cluster_protocol_batch import simulate_runs

    simulate_runs(make(40, "uniform"), "corrected", [0, 1], until="fnd", energy_by_role=False)


def part_sweep(seeds: int, workers: int, variants=("corrected", "thesis")) -> dict:
    """The sweep, one variant after the other, each timed on its own (pool start-up included)."""
    from concurrent.futures import ProcessPoolExecutor

    out = {"seeds": seeds, "workers": workers, "wall_s": {}, "runs": {}, "cells": {}}
    for v in variants:
        cells = [
            (lay, a, r, v, seeds) for lay in SWEEP_LAYOUTS for a in SWEEP_ALPHAS for r in SWEEP_R0
        ]
        cells.sort(key=lambda c: abs(c[2] - 30.0))  # the slowest settings (R0 near 30 m) first
        t0 = time.perf_counter()
        with ProcessPoolExecutor(max_workers=workers) as ex:
            list(ex.map(_warm, range(workers)))
            rows = list(ex.map(_sweep_cell, cells))
        wall = time.perf_counter() - t0
        out["wall_s"][v] = wall
        out["runs"][v] = len(cells) * seeds
        for (lay, a, r, _), row in rows:
            cell = out["cells"].setdefault(
                f"{lay}/alpha={a}/R0={r:g}", {"reachable": row["reachable"]}
            )
            cell[v] = row
        out.setdefault("cpu_s", {})[v] = sum(row["cell_s"] for _, row in rows)
        out.setdefault("worker_peak_mb", {})[v] = max(row["worker_peak_mb"] for _, row in rows)
        print(
            f"sweep {v}: {len(cells) * seeds} runs in {wall:.1f} s on {workers} workers "
            f"({wall / (len(cells) * seeds) * 1e3:.2f} ms per run)",
            flush=True,
        )
    return out


def part_large(nodes: int) -> dict:
    from mobopt.solvers.cluster_protocol import simulate_run

    side = 100.0 * (nodes / 250) ** 0.5
    t0 = time.perf_counter()
    inst = make(nodes, "uniform", width=side, height=side)
    _ = inst.hops
    setup = time.perf_counter() - t0
    run = simulate_run(inst, "corrected", seed=0, until="fnd", record=False)
    out = {
        "nodes": nodes,
        "side_m": side,
        "reachable": int(inst.reachable.sum()),
        "h_max": inst.h_max,
        "setup_s": setup,
        "run_s": run.wall_time,
        "fnd": run.fnd,
        "cycles": len(run.clusters),
        "mean_clusters": float(np.mean(run.clusters)),
    }
    print(out, flush=True)
    return out


def plot_sweep(sweep: dict, path: str) -> None:
    """FND and first-cycle clusters against R0, one line per alpha, per layout and variant."""
    from mobopt.plotting import pyplot

    plt = pyplot()
    alphas = (0.2, 0.3, 0.4, 0.5, 0.6)
    r0s = (10.0, 20.0, 30.0, 40.0, 50.0)
    pairs = [(l, v) for l in ("uniform", "non-uniform") for v in ("corrected", "thesis")]
    pairs = [(l, v) for l, v in pairs if v in sweep["cells"][f"{l}/alpha=0.2/R0=10"]]
    fig, axes = plt.subplots(2, len(pairs), figsize=(4 * len(pairs), 7), sharex=True, squeeze=False)
    for col, (layout, variant) in enumerate(pairs):
        for a in alphas:
            cells = [sweep["cells"][f"{layout}/alpha={a}/R0={r:g}"][variant] for r in r0s]
            axes[0, col].plot(r0s, [c["fnd"] for c in cells], marker="o", label=f"alpha {a}")
            axes[1, col].plot(r0s, [c["clusters"] for c in cells], marker="o", label=f"alpha {a}")
        axes[0, col].set_title(f"{layout}, {variant}", fontsize=10)
        axes[1, col].set_xlabel("R0 (m)")
    axes[0, 0].set_ylabel("FND (rounds)")
    axes[1, 0].set_ylabel("clusters (first cycle)")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.cluster_protocol_bench")
    ap.add_argument("part", choices=["compare", "timing", "lp", "sweep", "large", "all"])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--nodes", type=int, default=10_000)
    ap.add_argument("--json", default=None)
    ap.add_argument(
        "--variants", default="corrected,thesis", help="sweep: the variants, each timed on its own"
    )
    ap.add_argument(
        "--plot", default=None, metavar="PNG", help="sweep: draw FND and clusters against R0"
    )
    a = ap.parse_args(argv)
    parts = ["compare", "timing", "lp", "sweep", "large"] if a.part == "all" else [a.part]
    out = {}
    for p in parts:
        t0 = time.perf_counter()
        if p == "compare":
            out[p] = part_compare(a.seeds)
        elif p == "timing":
            out[p] = part_timing(a.seeds)
        elif p == "lp":
            out[p] = part_lp(a.seeds)
        elif p == "sweep":
            out[p] = part_sweep(
                a.seeds, a.workers, tuple(v.strip() for v in a.variants.split(",") if v.strip())
            )
            if a.plot:
                plot_sweep(out[p], a.plot)
        else:
            out[p] = part_large(a.nodes)
        print(f"[{p}: {time.perf_counter() - t0:.1f} s]", flush=True)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
