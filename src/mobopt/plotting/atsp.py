"""Pictures of ATSP instances and results.

With coordinates: the cities and, for each result with a tour, the directed tour (one panel per
result). Without coordinates (TSPLIB matrices): a gap / time chart of the results of ``compare``;
with no results at all, a heat map of the cost matrix.
"""

from __future__ import annotations

import math

import numpy as np

from mobopt.plotting import pyplot


def _label(r) -> str:
    obj = "-" if r.objective is None else f"{r.objective:g}"
    return f"{r.method}: {obj} ({r.status.value}, {r.runtime_s:.2f} s)"


def _draw_tour(ax, xy, tour, color):
    t = list(tour) + [tour[0]]
    for a, b in zip(t[:-1], t[1:]):
        ax.annotate(
            "",
            xy=xy[b],
            xytext=xy[a],
            arrowprops=dict(
                arrowstyle="-|>", color=color, lw=1.2, shrinkA=4, shrinkB=4, mutation_scale=9
            ),
        )


def plot_atsp(inst, results, path, **options):
    """Draw ``inst`` with the tours (coordinates) or a gap/time chart (matrix only) into ``path``."""
    plt = pyplot()
    results = [r for r in results if r.problem == "atsp"]
    with_tours = [r for r in results if r.solution and r.solution.get("tour")]
    if inst.coordinates is not None:
        xy = np.asarray(inst.coordinates, dtype=float)
        panels = with_tours or [None]
        k = len(panels)
        cols = min(k, 3)
        rows = math.ceil(k / cols)
        fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 5.0 * rows), squeeze=False)
        for ax in axes.flat[k:]:
            ax.set_visible(False)
        for ax, r in zip(axes.flat, panels):
            ax.scatter(xy[:, 0], xy[:, 1], s=22, color="black", zorder=3)
            ax.scatter(
                xy[0, 0], xy[0, 1], s=80, marker="s", color="tab:red", zorder=4, label="city 0"
            )
            if inst.n <= 40:
                for i, (x, y) in enumerate(xy):
                    ax.annotate(
                        str(i), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7
                    )
            if r is not None:
                _draw_tour(ax, xy, r.solution["tour"], "tab:blue")
                ax.set_title(_label(r), fontsize=9)
            else:
                ax.set_title(f"{inst.name}: {inst.n} cities", fontsize=9)
            ax.set_aspect("equal", adjustable="datalim")
            ax.legend(loc="best", fontsize=7)
        fig.suptitle(
            f"ATSP {inst.name} (arc costs are asymmetric; arrows give the direction)", fontsize=10
        )
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return
    if not results:
        fig, ax = plt.subplots(figsize=(6, 5))
        c = np.array(inst.cost, dtype=float)
        np.fill_diagonal(c, np.nan)
        im = ax.imshow(c, cmap="viridis")
        fig.colorbar(im, ax=ax, label="cost of arc i -> j")
        ax.set_xlabel("to city j")
        ax.set_ylabel("from city i")
        ax.set_title(f"ATSP {inst.name}: cost matrix ({inst.n} cities)")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return
    bounds = [r.bound for r in results if r.bound is not None]
    objs = [r.objective for r in results if r.objective is not None and r.verified is not False]
    ref_bound = max(bounds) if bounds else None
    ref = ref_bound if ref_bound is not None else (min(objs) if objs else None)
    ref_name = "best proven bound" if ref_bound is not None else "best tour found"
    names = [r.method for r in results]
    gaps = [
        (r.objective - ref) / max(abs(ref), 1e-9) * 100
        if (r.objective is not None and ref is not None)
        else np.nan
        for r in results
    ]
    times = [max(r.runtime_s, 1e-4) for r in results]
    colours = [
        "tab:green"
        if r.status.value == "optimal"
        else "tab:blue"
        if r.status.value == "feasible"
        else "tab:gray"
        for r in results
    ]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 0.5 * len(results) + 2.2))
    y = np.arange(len(results))
    a1.barh(y, np.nan_to_num(gaps), color=colours)
    for yi, g in zip(y, gaps):
        a1.annotate(
            "no tour" if np.isnan(g) else f"{g:.2f} %",
            (0 if np.isnan(g) else g, yi),
            textcoords="offset points",
            xytext=(3, -3),
            fontsize=8,
        )
    a1.set_yticks(y, names)
    a1.invert_yaxis()
    a1.set_xlabel(f"gap to {ref_name} ({ref:g}) [%]" if ref is not None else "gap [%]")
    a2.barh(y, times, color=colours)
    a2.set_xscale("log")
    a2.set_yticks(y, names)
    a2.invert_yaxis()
    a2.set_xlabel("wall time [s] (log scale)")
    fig.suptitle(f"ATSP {inst.name} ({inst.n} cities): green = proven optimal", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
