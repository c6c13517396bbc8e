"""Pictures of viable paths (SVPP / k-SVPP): the field, visiting circles, obstacles and the tours.

Each result with a solution gets a panel: the tour(s) drawn from their path pieces, arrows along
the tangents for the direction of travel, arcs that read data drawn thicker (loops marked by their
count), the base as a square. Without results the instance alone is drawn.
"""

from __future__ import annotations

import math

import numpy as np

from mobopt.plotting import pyplot

_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink")


def _pieces(sol):
    from mobopt.geometry import path_from_json

    return path_from_json(sol.get("path") or [])


def _draw_field(ax, inst):
    from matplotlib.patches import Circle, Polygon

    c = inst.centers
    R = inst.R
    for i, (x, y) in enumerate(c):
        ax.add_patch(Circle((x, y), R, fill=False, lw=0.6, color="0.55", zorder=1))
        ax.plot(
            [x],
            [y],
            marker="s" if i == 0 else "o",
            ms=6 if i == 0 else 3,
            color="tab:red" if i == 0 else "black",
            zorder=4,
        )
        if inst.n <= 40:
            ax.annotate(
                str(inst.ids[i]), (x, y), textcoords="offset points", xytext=(3, 3), fontsize=6
            )
    for o in inst.obstacles:
        if o.kind == "disk":
            ax.add_patch(Circle(o.center, o.radius, color="0.3", alpha=0.6, zorder=2))
            if o.safety:
                ax.add_patch(
                    Circle(o.center, o.grown_radius, fill=False, ls="--", color="0.3", lw=0.6)
                )
        else:
            ax.add_patch(Polygon(np.array(o.points), closed=True, color="0.3", alpha=0.6, zorder=2))
    if inst.start is not None:
        x, y, h = inst.start
        ax.annotate(
            "",
            xy=(x + 2 * R * math.cos(h), y + 2 * R * math.sin(h)),
            xytext=(x, y),
            arrowprops=dict(arrowstyle="-|>", color="tab:red", lw=1.2),
            zorder=6,
        )


def _draw_path(ax, inst, pieces, color):
    from matplotlib.patches import Arc as ArcPatch

    reading: dict[int, float] = {}
    for p in pieces:
        if hasattr(p, "sweep"):
            j = int(np.argmin(np.hypot(*(inst.centers - np.array(p.center)).T)))
            reading[j] = reading.get(j, 0.0) + p.length
    for p in pieces:
        if hasattr(p, "sweep"):
            a0 = math.degrees(p.start_angle)
            a1 = math.degrees(p.start_angle + p.sweep)
            lo, hi = (a0, a1) if p.sweep >= 0 else (a1, a0)
            j = int(np.argmin(np.hypot(*(inst.centers - np.array(p.center)).T)))
            reads = inst.ell[j] > 0
            full = abs(p.sweep) >= 2 * math.pi - 1e-9
            ax.add_patch(
                ArcPatch(
                    p.center,
                    2 * p.radius,
                    2 * p.radius,
                    theta1=lo if not full else 0,
                    theta2=hi if not full else 360,
                    color=color,
                    lw=2.4 if reads else 1.0,
                    zorder=3,
                )
            )
            loops = int(abs(p.sweep) // (2 * math.pi))
            if loops:
                ax.annotate(
                    f"x{loops}",
                    p.center,
                    textcoords="offset points",
                    xytext=(-4, -9),
                    fontsize=6,
                    color=color,
                )
        else:
            (x0, y0), (x1, y1) = p.start, p.end
            ax.plot([x0, x1], [y0, y1], color=color, lw=1.0, zorder=3)
            if p.length > 3 * inst.R:
                xm, ym = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
                dx, dy = (x1 - x0) / p.length, (y1 - y0) / p.length
                ax.annotate(
                    "",
                    xy=(xm + dx, ym + dy),
                    xytext=(xm - dx, ym - dy),
                    arrowprops=dict(arrowstyle="-|>", color=color, lw=0.8, mutation_scale=8),
                    zorder=5,
                )


def plot_svpp(inst, results, path, **options):
    """Draw ``inst`` and, per result with a solution, its tour(s) into ``path`` (PNG)."""
    plt = pyplot()
    results = [r for r in results if r.problem == inst.problem and r.solution]
    panels = results or [None]
    k = len(panels)
    cols = min(k, 3)
    rows = math.ceil(k / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.6 * cols, 5.4 * rows), squeeze=False)
    for ax in axes.flat[k:]:
        ax.set_visible(False)
    for ax, r in zip(axes.flat, panels):
        _draw_field(ax, inst)
        if r is not None:
            sols = r.solution.get("tours") or [r.solution]
            for t, sol in enumerate(sols):
                _draw_path(ax, inst, _pieces(sol), _COLORS[t % len(_COLORS)])
            obj = "-" if r.objective is None else f"{r.objective:.1f} m"
            ax.set_title(f"{r.method}: {obj} ({r.status.value}, {r.wall_time:.2f} s)", fontsize=9)
        else:
            ax.set_title(f"{inst.name}: {inst.n} circles, R = {inst.R:g} m", fontsize=9)
        ax.set_aspect("equal", adjustable="datalim")
        ax.autoscale_view()
    fig.suptitle(
        f"{inst.problem} {inst.name} (thick arcs read data; arrows give the direction)", fontsize=10
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
