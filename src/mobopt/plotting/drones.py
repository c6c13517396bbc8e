"""Picture of a drone deployment: street graph, UE weights, chosen sites and what they cover."""

from __future__ import annotations

import numpy as np

from mobopt.plotting import pyplot


def _sites(result, inst):
    sol = result.solution or {}
    if "sites" in sol:
        return sol["sites"]
    slots = sol.get("slots") or []
    if slots:  # every slot solved: draw the slot with the most UE weight
        peak = max(slots, key=lambda e: float(inst.weights(e["slot"]).sum()))
        return peak["sites"]
    return []


def plot_drones(inst, results, path, *, max_panels: int = 4, dpi: int = 130):
    """One panel per result (or the bare instance): streets in grey, street points coloured by UE
    weight, covered street points outlined, drones as stars, recharging poles as triangles."""
    plt = pyplot()
    from matplotlib.collections import LineCollection

    g = inst.graph
    results = [r for r in results if r.solution][:max_panels] or [None]
    n = len(results)
    cols = min(n, 2)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 5.4 * rows), squeeze=False)
    segs = g.xy[g.edges]
    slot = inst.slots[0]
    weights = inst.weights(slot)
    vmax = float(weights.max()) if len(weights) and weights.max() > 0 else 1.0
    for ax, res in zip(axes.ravel(), results):
        ax.add_collection(LineCollection(segs, colors="0.75", linewidths=0.8, zorder=1))
        sc = ax.scatter(
            g.xy[:, 0],
            g.xy[:, 1],
            c=weights,
            cmap="viridis",
            vmin=0,
            vmax=vmax,
            s=8 + 40 * weights / vmax,
            zorder=2,
            linewidths=0,
        )
        title = f"{inst.name}"
        if res is not None:
            sites = _sites(res, inst)
            idx = np.asarray(
                [g.index_of(s) for s in sites if g.index_of(s) is not None], dtype=np.int64
            )
            if len(idx):
                covered = np.asarray(inst.coverage[idx].sum(axis=0)).ravel() > 0
                ax.scatter(
                    g.xy[covered, 0],
                    g.xy[covered, 1],
                    facecolors="none",
                    edgecolors="tab:red",
                    s=30,
                    linewidths=0.7,
                    zorder=3,
                    label="covered",
                )
                ax.scatter(
                    g.xy[idx, 0],
                    g.xy[idx, 1],
                    marker="*",
                    s=260,
                    c="tab:red",
                    edgecolors="k",
                    linewidths=0.8,
                    zorder=5,
                    label=f"drones ({len(idx)})",
                )
            obj = "-" if res.objective is None else f"{res.objective:.4g}"
            served = res.metrics.get("served_ratio") if res.metrics else None
            title = f"{res.method}: objective {obj}" + (
                f", served {100 * served:.1f} %" if served is not None else ""
            )
        if inst.problem == "ekdd":
            r = inst.recharge_index
            ax.scatter(
                g.xy[r, 0],
                g.xy[r, 1],
                marker="^",
                s=120,
                c="tab:orange",
                edgecolors="k",
                zorder=6,
                label="recharging poles",
            )
            elig = inst.eligible
            ax.scatter(
                g.xy[elig, 0], g.xy[elig, 1], marker=".", s=4, c="tab:orange", zorder=2, alpha=0.6
            )
        ax.set_title(title, fontsize=10)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        if res is not None or inst.problem == "ekdd":
            ax.legend(loc="upper right", fontsize=8, framealpha=0.8)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.colorbar(sc, ax=axes.ravel().tolist(), shrink=0.8, label=f"UE weight (slot {slot})")
    fig.suptitle(
        f"{inst.problem}: g_max = {inst.radius_m:.1f} m, beta = {inst.beta_m:g} m", fontsize=11
    )
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
