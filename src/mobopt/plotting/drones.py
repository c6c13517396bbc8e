"""Picture of a drone deployment: street graph, UE weights, chosen sites and what they cover."""

from __future__ import annotations

import numpy as np

from mobopt.plotting import pyplot


def _axis_label(axis: str, origin: float) -> str:
    return f"{axis} (m)" if abs(origin) < 0.5 else f"{axis} - {origin:,.0f} (m)"


def _sites(result, inst):
    sol = result.solution or {}
    if "sites" in sol:
        return sol["sites"]
    slots = sol.get("slots") or []
    if slots:  # every slot solved: draw the slot with the most UE weight
        peak = max(slots, key=lambda e: float(inst.weights(e["slot"]).sum()))
        return peak["sites"]
    return []


def _frame(xy: np.ndarray, pad: float) -> tuple[float, float, float, float]:
    """Axis limits around ``xy`` with equal aspect in mind: each side at least a fifth of the
    other (a street graph on one line gets a readable band, not a flat line), and ``pad`` metres
    (the coverage radius) around every point."""
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    span = np.maximum(hi - lo, 1e-9)
    need = max(float(span.max()) / 5.0, 2.0 * pad, 1.0)
    grow = np.maximum(need - span, 0.0) / 2.0 + pad
    return lo[0] - grow[0], hi[0] + grow[0], lo[1] - grow[1], hi[1] + grow[1]


def plot_drones(inst, results, path, *, max_panels: int = 4, dpi: int = 130):
    """One panel per result (or the bare instance): streets in grey, street points coloured by UE
    weight, covered street points outlined, drones as stars, recharging poles as triangles.

    Coordinates are drawn relative to the graph's south-west corner (projected coordinates of a
    real street map run to millions of metres; the corner is named on the axis labels), and the
    frame keeps a readable height for a graph whose points lie on one line."""
    plt = pyplot()
    from matplotlib.collections import LineCollection

    g = inst.graph
    results = [r for r in results if r.solution][:max_panels] or [None]
    n = len(results)
    cols = min(n, 2)
    rows = (n + cols - 1) // cols
    origin = g.xy.min(axis=0)
    xy = g.xy - origin
    segs = xy[g.edges]
    x0, x1, y0, y1 = _frame(xy, float(getattr(inst, "radius_m", 0.0) or 0.0) * 0.5)
    panel_h = min(max(5.0 * (y1 - y0) / (x1 - x0) + 1.4, 2.6), 5.4)  # a flat graph: a low panel
    fig, axes = plt.subplots(
        rows, cols, figsize=(6.2 * cols, panel_h * rows + 0.6), squeeze=False, layout="constrained"
    )
    slot = inst.slots[0]
    weights = inst.weights(slot)
    vmax = float(weights.max()) if len(weights) and weights.max() > 0 else 1.0
    for ax, res in zip(axes.ravel(), results):
        ax.add_collection(LineCollection(segs, colors="0.75", linewidths=0.8, zorder=1))
        sc = ax.scatter(
            xy[:, 0],
            xy[:, 1],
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
                    xy[covered, 0],
                    xy[covered, 1],
                    facecolors="none",
                    edgecolors="tab:red",
                    s=30,
                    linewidths=0.7,
                    zorder=3,
                    label="covered",
                )
                ax.scatter(
                    xy[idx, 0],
                    xy[idx, 1],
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
                xy[r, 0],
                xy[r, 1],
                marker="^",
                s=120,
                c="tab:orange",
                edgecolors="k",
                zorder=6,
                label="recharging poles",
            )
            elig = inst.eligible
            ax.scatter(
                xy[elig, 0], xy[elig, 1], marker=".", s=4, c="tab:orange", zorder=2, alpha=0.6
            )
        ax.set_title(title, fontsize=10)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.ticklabel_format(useOffset=False, style="plain")
        ax.set_xlabel(_axis_label("x", origin[0]))
        ax.set_ylabel(_axis_label("y", origin[1]))
        if res is not None or inst.problem == "ekdd":
            ax.legend(loc="best", fontsize=8, framealpha=0.8)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.colorbar(sc, ax=axes.ravel().tolist(), shrink=0.8, label=f"UE weight (slot {slot})")
    fig.suptitle(
        f"{inst.problem}: g_max = {inst.radius_m:.1f} m, beta = {inst.beta_m:g} m", fontsize=11
    )
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
