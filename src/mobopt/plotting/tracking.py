"""Sink tracking pictures: the field with its nodes and anchors, the true and estimated
trajectories, the nodes that detect the sink; and the same in the topology-preserving map."""

from __future__ import annotations

import numpy as np

from mobopt.plotting import pyplot


def plot_tracking(inst, results, path, *, seed: int | None = None) -> None:
    """Left: the physical field (nodes grey, anchors red, the nodes that ever detect the sink
    blue), the truth (black) and every result's estimates (back-mapped for the TPM domain).
    Right: the topology-preserving map with the sink's map trajectory (eq. 8) and the TPM
    estimates of the results run in that domain. Without results, the corrected robust EKF is
    run in both domains (noise ``seed``, default 0)."""
    from mobopt.solvers.tracking import filter_config, run_filter

    plt = pyplot()
    truth = inst.default_truth
    runs = []
    for res in results:
        if res.solution and res.solution.get("estimates") is not None:
            est = np.asarray(res.solution["estimates"], float)
            est_t = (
                np.asarray(res.solution["estimates_tpm"], float)
                if res.solution.get("estimates_tpm")
                else None
            )
            runs.append((f"{res.method} ({res.solution.get('domain', inst.domain)})", est, est_t))
    if not runs:
        for dom in ("physical", "tpm"):
            run = run_filter(
                inst, filter_config(inst, domain=dom), seed=0 if seed is None else seed
            )
            runs.append(
                (f"rekf ({dom})", run.estimates_xy, run.estimates if dom == "tpm" else None)
            )
    tree = inst.tpm.tree_xy
    det = sorted({i for p in truth.pos for i in tree.query_ball_point(p, inst.d0)})
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 6))
    ax.scatter(inst.xy[:, 0], inst.xy[:, 1], s=6, c="0.75", label=f"{inst.n} nodes")
    ax.scatter(inst.xy[det, 0], inst.xy[det, 1], s=10, c="C0", label="nodes that detect the sink")
    anc = inst.anchors
    ax.scatter(
        inst.xy[anc, 0], inst.xy[anc, 1], s=60, marker="^", c="C3", label="anchors", zorder=4
    )
    ax.plot(truth.pos[:, 0], truth.pos[:, 1], "k-", lw=2, label="truth")
    for i, (label, est, _) in enumerate(runs):
        ax.plot(est[:, 0], est[:, 1], "-", lw=1.2, color=f"C{i + 1}", label=label)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{inst.name}: physical field, {inst.motion['model']} motion", fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
    tc = inst.tpm.tc
    ax2.scatter(tc[:, 0], tc[:, 1], s=6, c="0.75")
    ax2.scatter(tc[anc, 0], tc[anc, 1], s=60, marker="^", c="C3", zorder=4)
    tt = inst.truth_tpm(truth)
    ax2.plot(tt[:, 0], tt[:, 1], "k-", lw=2, label="truth in the map (eq. 8)")
    for i, (label, _, est_t) in enumerate(runs):
        if est_t is not None:
            ax2.plot(est_t[:, 0], est_t[:, 1], "-", lw=1.2, color=f"C{i + 1}", label=label)
    ax2.set_aspect("equal")
    ax2.set_xlabel("TC 1")
    ax2.set_ylabel("TC 2")
    ax2.set_title(
        f"topology-preserving map ({len(anc)} anchors, scale {inst.tpm.scale:.3g})", fontsize=10
    )
    ax2.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
