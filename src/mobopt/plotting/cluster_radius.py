"""Cluster radius pictures: E(R) of both energy models with their optima, and one I2 clustering."""

from __future__ import annotations

import numpy as np

from mobopt.plotting import pyplot


def plot_cluster_radius(
    inst, results, path, *, seed: int | None = None, points: int = 1500
) -> None:
    """Left: ``E(R)`` for the continuous and exact-hop models (continuous split into intra and
    inter), optima marked, band ends dotted, radii of ``results`` as crosses. Right: a random
    deployment (``seed``, default the instance's or 0) clustered by I2 at the optimum of the
    instance's model, heads ringed, the MS path along the bottom edge."""
    from scipy.spatial import cKDTree

    from mobopt.models.cluster_radius import (
        build_cluster_radius_continuous,
        build_cluster_radius_exact_hop,
    )
    from mobopt.solvers.cluster_radius import (
        deploy,
        elect_i2,
        exact_cluster_radius,
        solve_continuous,
        solve_exact_hop,
    )

    plt = pyplot()
    cont = build_cluster_radius_continuous(inst)
    hop = build_cluster_radius_exact_hop(inst)
    opt_c = solve_continuous(cont, inst.hop_range)
    opt_h = solve_exact_hop(hop)
    lo = max(inst.r_min, 0.5 * inst.hop_range) if inst.r_max > 0.5 * inst.hop_range else inst.r_min
    r = np.linspace(lo, inst.r_max, points)
    # include the band ends so the saw tooth is drawn exactly
    ends = np.array([b.hi for b in hop.bands if lo <= b.hi <= inst.r_max])
    r = np.unique(np.concatenate([r, ends]))
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 5), gridspec_kw={"width_ratios": [1.1, 1]})
    ax.plot(r, cont.energy(r), color="C0", lw=2, label="continuous  E(R)  (h = R/R0)")
    ax.plot(r, cont.energy_intra(r), color="C0", lw=1, ls="--", label="  intra-cluster part")
    ax.plot(r, cont.energy_inter(r), color="C0", lw=1, ls=":", label="  inter-cluster part")
    # exact-hop: draw band by band (discontinuous at every band end)
    for i, b in enumerate(hop.bands):
        seg = (
            r[(r > b.lo - 1e-12) & (r <= b.hi + 1e-12)]
            if not b.lo_closed
            else r[(r >= b.lo) & (r <= b.hi + 1e-12)]
        )
        if seg.size:
            ax.plot(
                seg,
                hop.energy(seg, hops=b.hops),
                color="C3",
                lw=1.6,
                label="exact-hop  E(R)  (h = ceil(R/R0))" if i == 0 else None,
            )
    for e in ends:
        ax.axvline(e, color="0.85", lw=0.6, zorder=0)
    ax.plot(
        [opt_c.radius],
        [opt_c.energy],
        "*",
        ms=16,
        color="C0",
        mec="k",
        label=f"continuous optimum R* = {opt_c.radius:.3f}, E* = {opt_c.energy:.4g}",
    )
    ax.plot(
        [opt_h.radius],
        [opt_h.energy],
        "D",
        ms=9,
        color="C3",
        mec="k",
        label=f"exact-hop optimum R* = {opt_h.radius:.3f} (h = {opt_h.hops}), E* = {opt_h.energy:.4g}",
    )
    for i, res in enumerate(results):
        if res.solution and res.solution.get("radius") is not None:
            rr = float(res.solution["radius"])
            ax.plot(
                [rr],
                [res.objective if res.objective is not None else cont.energy(rr)],
                "x",
                ms=10,
                mew=2,
                color="k",
            )
            ax.annotate(
                res.method,
                (rr, res.objective or float(cont.energy(rr))),
                textcoords="offset points",
                xytext=(5, 6 + 10 * i),
                fontsize=8,
            )
    e_best = min(opt_c.energy, opt_h.energy)
    vals = np.concatenate([cont.energy_intra(r), cont.energy_inter(r)])
    ax.set_ylim(min(0.0, float(vals.min())) * 1.05, 3.0 * abs(e_best))
    ax.set_xlim(lo, inst.r_max)
    ax.set_xlabel("cluster radius R")
    ax.set_ylabel("network energy per tour")
    ax.set_title(
        f"{inst.name}: N = {inst.nodes}, {inst.length:g} x {inst.width:g}, M = {inst.measurements}, "
        f"T = {inst.tour_time:g}",
        fontsize=10,
    )
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)

    # right: one deployment clustered by I2 at the instance model's optimum
    best = exact_cluster_radius(inst).solution
    if best is None:  # the enumeration is exact and always returns its optimum
        raise RuntimeError(f"{inst.name}: the exact cluster radius returned no solution")
    radius = float(best["radius"])
    s = seed if seed is not None else (inst.seed if inst.seed is not None else 0)
    rng = np.random.default_rng(s)
    dep = deploy(inst, rng)
    nb = [
        np.asarray(x, dtype=np.int64) for x in cKDTree(dep.xy).query_ball_point(dep.xy, 2 * radius)
    ]
    heads = elect_i2(dep.energy0, nb)
    _, idx = cKDTree(dep.xy[heads]).query(dep.xy)
    ax2.scatter(dep.xy[:, 0], dep.xy[:, 1], c=idx % 10, cmap="tab10", s=10, vmin=0, vmax=9)
    ax2.scatter(
        dep.xy[heads, 0],
        dep.xy[heads, 1],
        s=140,
        facecolors="none",
        edgecolors="k",
        lw=1.5,
        label=f"I2 heads ({heads.size}; C* = {inst.clusters(radius):.2f})",
    )
    for h in heads:
        ax2.add_patch(
            plt.Circle(tuple(dep.xy[h]), radius, fill=False, ls="--", lw=0.7, color="0.4")
        )
    ax2.plot(
        [0, inst.length], [0, 0], color="k", lw=4, solid_capstyle="butt", label="mobile sink path"
    )
    ax2.set_xlim(-0.5, inst.length + 0.5)
    ax2.set_ylim(-0.8, inst.width + 0.5)
    ax2.set_aspect("equal")
    ax2.set_title(
        f"one deployment (seed {s}), I2 clustering at R* = {radius:.3f} (dashed)", fontsize=10
    )
    ax2.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


__all__ = ["plot_cluster_radius"]
