"""Picture of a target-selection instance: sensor graph, bus lines, stops, source, chosen targets."""

from __future__ import annotations

import math

import numpy as np

from mobopt.plotting import pyplot


def _panel(ax, inst, result=None, *, edges=None):
    s = inst.sensors
    if s is not None:
        if edges is not None and len(edges):
            from matplotlib.collections import LineCollection

            ax.add_collection(LineCollection(edges, colors="0.85", linewidths=0.4, zorder=1))
        ax.scatter(s.positions[:, 0], s.positions[:, 1], s=4, c="0.55", zorder=2, label="sensor")
        src = s.positions[s.source]
        ax.scatter(
            [src[0]],
            [src[1]],
            marker="*",
            s=220,
            c="crimson",
            edgecolors="k",
            zorder=6,
            label="source",
        )
    lines = sorted({str(c.line) for c in inst.candidates}, key=str)
    cmap = pyplot().get_cmap("tab10")
    colour = {ln: cmap(k % 10) for k, ln in enumerate(lines)}
    for _k, bl in enumerate(inst.lines):
        if bl.path:
            pts = np.array(bl.path)
            ax.plot(
                pts[:, 0],
                pts[:, 1],
                "-",
                lw=1.2,
                alpha=0.5,
                c=colour.get(str(bl.id), "0.4"),
                zorder=3,
            )
    xy = _positions(inst)
    pe, _ = inst.success("exact")
    for ln in lines:
        m = np.array([str(c.line) == ln for c in inst.candidates])
        ax.scatter(
            xy[m, 0],
            xy[m, 1],
            marker="s",
            s=18 + 60 * pe[m],
            c=[colour[ln]],
            edgecolors="k",
            linewidths=0.4,
            zorder=4,
            label=f"line {ln}",
        )
    late = ~inst.eligible
    if late.any():
        ax.scatter(
            xy[late, 0],
            xy[late, 1],
            marker="x",
            s=30,
            c="k",
            zorder=5,
            label="too far (tau > delta)",
        )
    title = inst.name
    if result is not None:
        sel = (result.solution or {}).get("selected") or []
        idx = [inst.index[s] if s in inst.index else inst.index.get(str(s)) for s in sel]
        idx = [i for i in idx if i is not None]
        if idx:
            ax.scatter(
                xy[idx, 0],
                xy[idx, 1],
                marker="o",
                s=240,
                facecolors="none",
                edgecolors="crimson",
                linewidths=1.8,
                zorder=7,
                label="target",
            )
        p = (result.solution or {}).get("probability")
        cost = result.objective
        title = (
            f"{result.method}: {len(idx)} targets"
            + (f", cost {cost:.4g} J" if cost is not None else "")
            + (f", P = {p:.5f}" if p is not None else "")
            + f"\n({result.status.value})"
        )
    ax.set_title(title, fontsize=9)
    if _has_xy(inst):
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    else:
        for c, (px, py) in zip(inst.candidates, xy):
            ax.annotate(
                str(c.id),
                (px, py),
                textcoords="offset points",
                xytext=(0, 9),
                ha="center",
                fontsize=7,
            )
        ax.set_xticks(range(int(xy[:, 0].max()) + 1))
        ax.set_xlabel("stop (input order within its line)")
        ax.set_yticks(range(len(lines)), [f"line {ln}" for ln in lines])
        ax.margins(0.15)


def _has_xy(inst) -> bool:
    return all(c.x is not None for c in inst.candidates)


def _positions(inst) -> np.ndarray:
    """Candidate coordinates, or (order within line, line row) when the file has none."""
    if _has_xy(inst):
        return np.array([[c.x, c.y] for c in inst.candidates], dtype=float)
    rows = {ln: k for k, ln in enumerate(sorted({str(c.line) for c in inst.candidates}))}
    count: dict[str, int] = {}
    out = []
    for c in inst.candidates:
        ln = str(c.line)
        out.append([count.get(ln, 0), rows[ln]])
        count[ln] = count.get(ln, 0) + 1
    return np.array(out, dtype=float)


def plot_target_selection(inst, results, path, **options):
    """One panel per result (or the instance alone): stops coloured by line, sized by P exact.

    Without ``x, y`` on the candidates the stops are laid out by line (one row per line).
    """
    plt = pyplot()
    edges = None
    if inst.sensors is not None:
        from scipy.spatial import cKDTree

        pos = inst.sensors.positions
        pairs = np.array(sorted(cKDTree(pos).query_pairs(inst.sensors.radius)), dtype=int).reshape(
            -1, 2
        )
        edges = np.stack([pos[pairs[:, 0]], pos[pairs[:, 1]]], axis=1) if len(pairs) else None
    panels = list(results) or [None]
    cols = min(len(panels), 2)
    rows = math.ceil(len(panels) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 5.6 * rows), squeeze=False)
    for ax, res in zip(axes.ravel(), panels):
        _panel(ax, inst, res, edges=edges)
    for ax in axes.ravel()[len(panels) :]:
        ax.axis("off")
    handles, labels = axes.ravel()[0].get_legend_handles_labels()
    fig.legend(
        handles, labels, loc="lower center", ncol=min(len(labels), 5), fontsize=8, frameon=False
    )
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(path, dpi=110, format="png")
    plt.close(fig)
