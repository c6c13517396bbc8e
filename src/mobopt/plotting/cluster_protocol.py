"""Cluster protocol pictures: one cycle's clustering on the field, and the alive-nodes curves."""

from __future__ import annotations

import numpy as np

from mobopt.plotting import pyplot


def plot_cluster_protocol(
    inst,
    results,
    path,
    *,
    seed: int = 0,
    variants: str = "corrected,thesis,eeuc,leach",
    ranges: bool = True,
) -> None:
    """Left: the first cycle of the first result that carries a run (else a corrected run with
    ``seed``): members coloured by their head, heads as stars with their cover ranges, the
    head-to-head links and the links to the MS, the bus route. Right: the alive-nodes curve of every
    result (else of ``variants`` simulated with ``seed``), FND marked."""
    from mobopt.instances.cluster_protocol import MS
    from mobopt.solvers.cluster_protocol import Network, simulate_run

    plt = pyplot()
    runs = []
    for res in results:
        sol = res.solution or {}
        if sol.get("cycles"):
            runs.append((res.method, sol))
    if not runs:
        for v in [s.strip() for s in variants.split(",") if s.strip()]:
            runs.append((v, simulate_run(inst, v, seed=seed, until="hnd").solution()))
    label, sol = runs[0]
    cyc = sol["cycles"][0]
    head = np.asarray(cyc["head"])
    nxt = np.asarray(cyc["next"])
    xy = inst.xy
    n = inst.n
    ch = head == np.arange(n)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(14, 6.2), gridspec_kw={"width_ratios": [1, 1.1]})
    ax.add_patch(plt.Rectangle((0, 0), inst.width, inst.height, fill=False, ec="0.6", lw=0.8))
    ax.plot(
        inst.route[:, 0],
        inst.route[:, 1],
        color="goldenrod",
        lw=5,
        alpha=0.5,
        solid_capstyle="round",
        label=f"bus route (MS range {inst.ms_range:g} m)",
    )
    heads = np.flatnonzero(ch)
    cmap = plt.get_cmap("tab20")
    colour = {h: cmap(k % 20) for k, h in enumerate(heads)}
    part = head >= 0
    mem = part & ~ch
    ax.scatter(
        xy[mem, 0],
        xy[mem, 1],
        s=14,
        c=[colour[h] for h in head[mem]],
        edgecolors="none",
        label="cluster members",
    )
    for i in np.flatnonzero(mem):
        ax.plot(
            [xy[i, 0], xy[head[i], 0]],
            [xy[i, 1], xy[head[i], 1]],
            color=colour[head[i]],
            lw=0.4,
            alpha=0.6,
        )
    idle = ~part
    if idle.any():
        ax.scatter(xy[idle, 0], xy[idle, 1], s=12, marker="x", color="0.5", label="out of reach")
    ax.scatter(
        xy[heads, 0],
        xy[heads, 1],
        s=120,
        marker="*",
        c=[colour[h] for h in heads],
        edgecolors="k",
        linewidths=0.7,
        zorder=4,
        label=f"cluster heads ({len(heads)})",
    )
    if ranges:
        variant = sol.get("variant", "corrected")
        R = Network.build(inst, variant).R
        for h in heads:
            if R[h] > 0:
                ax.add_patch(plt.Circle(xy[h], R[h], fill=False, ec=colour[h], lw=0.6, ls="--"))
    for h in heads:
        if nxt[h] >= 0:
            ax.annotate("", xy[nxt[h]], xy[h], arrowprops=dict(arrowstyle="->", color="k", lw=1.2))
        elif nxt[h] == MS:
            # the closest point of the route
            best, point = np.inf, None
            for a, b in zip(inst.route[:-1], inst.route[1:]):
                ab = b - a
                t = (
                    0.0
                    if not ab.any()
                    else float(np.clip(np.dot(xy[h] - a, ab) / np.dot(ab, ab), 0, 1))
                )
                q = a + t * ab
                dd = float(np.hypot(*(xy[h] - q)))
                if dd < best:
                    best, point = dd, q
            ax.annotate(
                "", point, xy[h], arrowprops=dict(arrowstyle="->", color="darkred", lw=1.0, ls=":")
            )
    ax.set_xlim(-5, inst.width + 5)
    ax.set_ylim(-5, inst.height + 5)
    ax.set_aspect("equal")
    ax.set_title(f"{inst.name}: {label}, cycle 1 ({len(heads)} clusters)", fontsize=10)
    ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    reach = int(inst.reachable.sum())
    for _k, (lab, s) in enumerate(runs):
        alive = np.asarray(s.get("alive") or [], dtype=float)
        if alive.size == 0:
            continue
        (line,) = ax2.plot(
            np.arange(1, alive.size + 1),
            alive,
            lw=1.6,
            label=f"{lab}: FND {s.get('fnd')}, HND {s.get('hnd')}",
        )
        ax2.axvline(s.get("fnd", 0), color=line.get_color(), lw=0.7, ls=":")
    ax2.axhline(reach / 2, color="0.7", lw=0.7, ls="--")
    ax2.set_xlabel("round")
    ax2.set_ylabel("alive nodes")
    ax2.set_ylim(0, reach * 1.05)
    ax2.set_title("alive nodes per round", fontsize=10)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
