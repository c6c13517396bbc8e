"""Minimum-threat pictures: the region, the threat disks (full radius and at the level reached),
the start pose and destination, and the path of every result."""

from __future__ import annotations

import math

import numpy as np

from mobopt.plotting import pyplot

__all__ = ["plot_min_threat"]


def plot_min_threat(inst, results, path, *, theta: float | None = None) -> None:
    """Draw ``inst`` and the paths of ``results``. Disks: dotted at ``R_i``, filled at
    ``R_i (1 - theta)`` with ``theta`` the first result's bound (or threat), or the given one."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10, 10 * _aspect(inst)))
    reg = inst.region
    if reg.is_polygon:
        V = np.vstack([reg.vertices, reg.vertices[:1]])
        ax.plot(V[:, 0], V[:, 1], color="k", lw=1.5)
    else:
        ax.add_patch(plt.Circle(reg.center, reg.radius, fill=False, color="k", lw=1.5))
    if theta is None:
        for r in results:
            if r.bound is not None:
                theta = float(r.bound)
                break
            if r.objective is not None:
                theta = float(r.objective)
                break
    th = 0.0 if theta is None else theta
    for (x, y, R), aid in zip(inst.agents, inst.agent_ids):
        ax.add_patch(plt.Circle((x, y), R, fill=False, ls=":", color="C3", lw=0.8))
        ax.add_patch(plt.Circle((x, y), R * (1 - th), color="C3", alpha=0.25, lw=0))
        ax.plot([x], [y], "x", color="C3", ms=5)
        ax.annotate(
            str(aid), (x, y), textcoords="offset points", xytext=(3, 3), fontsize=7, color="C3"
        )
    sx, sy = inst.start
    ax.plot([sx], [sy], "o", color="C2", ms=7, label="start")
    if inst.heading is not None:
        ax.arrow(
            sx,
            sy,
            4 * inst.turn_radius * math.cos(inst.heading) / 2,
            4 * inst.turn_radius * math.sin(inst.heading) / 2,
            head_width=inst.turn_radius / 2,
            color="C2",
        )
    ax.plot(
        [inst.destination[0]], [inst.destination[1]], "*", color="C1", ms=12, label="destination"
    )
    for k, r in enumerate(results):
        sol = r.solution or {}
        pts = _polyline(sol.get("path") or [])
        if len(pts):
            label = f"{r.method}: threat {r.objective:.4g}" if r.objective is not None else r.method
            if sol.get("length") is not None:
                label += f", length {float(sol['length']):.1f} m"
            ax.plot(pts[:, 0], pts[:, 1], color=f"C{k % 3}", lw=1.8 - 0.4 * k, label=label)
    ax.set_aspect("equal")
    x0, y0, x1, y1 = reg.bounds
    pad = 0.03 * max(x1 - x0, y1 - y0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_title(
        f"{inst.name}: {inst.n} agents, disks shown at theta = {th:.4g} (dotted: full radius)",
        fontsize=10,
    )
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _aspect(inst) -> float:
    x0, y0, x1, y1 = inst.region.bounds
    return min(1.2, max(0.35, (y1 - y0) / max(x1 - x0, 1e-9)))


def _polyline(path, step: float = 0.05) -> np.ndarray:
    pts = []
    for pc in path:
        if pc.get("type") == "line":
            pts += [pc["from"], pc["to"]]
        elif pc.get("type") == "arc":
            c, r, a, s = pc["center"], pc["radius"], pc["start_angle"], pc["sweep"]
            k = max(2, int(abs(s) / step) + 1)
            ang = a + np.linspace(0, s, k)
            pts += np.column_stack([c[0] + r * np.cos(ang), c[1] + r * np.sin(ang)]).tolist()
    return np.array(pts, dtype=float).reshape(-1, 2)
