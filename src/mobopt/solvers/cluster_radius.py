r"""Methods for the cluster radius (thesis ch. 6): exact enumeration, grid and local searches, and
the Monte-Carlo simulation of the two distributed clusterings.

Methods (``mobopt methods cluster-radius``):

``exact`` (default, exact)
    Continuous model: every stationary point (closed-form roots of the cubic
    :math:`a_1R^3 - a_2R - 2a_3 = 0`) and both domain ends are compared -- a proof of global
    optimality for a smooth function on a compact interval. Exact-hop model: the energy is
    strictly decreasing on every hop band, so the upper ends of the bands are enumerated.
``grid`` (heuristic)
    Energy on a uniform grid of ``points`` radii over the domain.
``numeric`` (heuristic)
    ``scipy.optimize.minimize_scalar`` (bounded Brent), or L-BFGS-B from ``start``: a local method
    that can stop at a non-global point (the exact-hop energy is a saw tooth).

``mobopt simulate`` runs :func:`simulate_cluster_radius`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mobopt import __version__
from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop
from mobopt.instances.cluster_radius import (
    ClusterRadiusInstance,
    evaluate_cluster_radius,
    hop_count,
)
from mobopt.models.cluster_radius import (
    ContinuousEnergyModel,
    ExactHopEnergyModel,
    build_cluster_radius,
    build_cluster_radius_continuous,
)

__all__ = [
    "cubic_real_roots",
    "stationary_points",
    "solve_continuous",
    "solve_exact_hop",
    "exact_cluster_radius",
    "grid_cluster_radius",
    "numeric_cluster_radius",
    "Deployment",
    "deploy",
    "deployment_from_xy",
    "elect_i1",
    "elect_i2",
    "tour_load",
    "simulate_cluster_radius",
]

PROBLEM = "cluster-radius"


# --- exact ----------------------------------------------------------------------------------------
def cubic_real_roots(a: float, b: float, c: float) -> np.ndarray:
    r"""Real roots of the depressed cubic :math:`a x^3 + b x + c = 0` in closed form (sorted).

    With :math:`p = b/a,\ q = c/a` and :math:`D = (q/2)^2 + (p/3)^3`: ``D > 0`` gives Cardano's
    single real root :math:`\sqrt[3]{-q/2+\sqrt D} + \sqrt[3]{-q/2-\sqrt D}`; ``D <= 0`` the three
    real roots of Viete's trigonometric form
    :math:`2\sqrt{-p/3}\cos\big(\tfrac13\arccos(\tfrac{3q}{2p}\sqrt{-3/p}) - \tfrac{2\pi k}{3}\big)`,
    ``k = 0, 1, 2``. Each root is polished by up to three Newton steps. O(1). (The stationarity
    condition :math:`a_1R^3 - a_2R - 2a_3 = 0` has no quadratic term, so no shift -- and none of
    its cancellation -- is needed.)
    """
    if a == 0:
        raise ValueError("leading coefficient is zero")
    p, q = b / a, c / a
    disc = (q / 2.0) ** 2 + (p / 3.0) ** 3
    scale = max(abs(p / 3.0) ** 3, (q / 2.0) ** 2, 1e-300)
    if disc > 1e-13 * scale:
        s = math.sqrt(disc)
        roots = [float(np.cbrt(-q / 2.0 + s) + np.cbrt(-q / 2.0 - s))]
    elif p == 0.0:
        roots = [float(np.cbrt(-q))]
    else:
        m = 2.0 * math.sqrt(-p / 3.0)
        arg = max(-1.0, min(1.0, 3.0 * q / (p * m)))
        theta = math.acos(arg) / 3.0
        roots = [m * math.cos(theta - 2.0 * math.pi * k / 3.0) for k in range(3)]
    out = []
    for x in roots:
        for _ in range(3):  # Newton polish
            f, df = (x * x + p) * x + q, 3.0 * x * x + p
            if df == 0.0 or f == 0.0:
                break
            x_new = x - f / df
            if abs((x_new * x_new + p) * x_new + q) >= abs(f):
                break
            x = x_new
        out.append(x)
    return np.sort(np.array(out))


def stationary_points(model: ContinuousEnergyModel) -> np.ndarray:
    """Positive roots of ``a1 R^3 - a2 R - 2 a3`` (the stationary points of the continuous energy)."""
    a, _, b, c = model.stationary_cubic
    roots = cubic_real_roots(a, b, c)
    return roots[roots > 0]


@dataclass(frozen=True)
class Optimum:
    """An exact optimum with its certificate: every candidate radius and its energy."""

    radius: float
    hops: int
    energy: float
    candidates: tuple[tuple[str, float, float], ...]  # (kind, radius, energy)


def solve_continuous(model: ContinuousEnergyModel, hop_range: float) -> Optimum:
    r"""Global minimum of the continuous energy on ``[r_min, r_max]`` (proof in the model docstring).

    Candidates: both ends and every stationary point strictly inside; ties go to the smaller
    radius. O(1).
    """
    cands = [("r_min", model.r_min), ("r_max", model.r_max)]
    for _i, r in enumerate(stationary_points(model)):
        if model.r_min < r < model.r_max:
            kind = "local_min" if model.derivative(r * (1 + 1e-7)) > 0 else "local_max"
            cands.append((f"stationary:{kind}", float(r)))
    rows = tuple((k, r, float(model.energy(r))) for k, r in cands)
    best = min(rows, key=lambda row: (row[2], row[1]))
    return Optimum(best[1], hop_count(best[1], hop_range), best[2], rows)


def solve_exact_hop(model: ExactHopEnergyModel) -> Optimum:
    r"""Global minimum of the exact-hop energy: the best upper band end ``min(h R0, R_max)``.

    Exact by the band argument of :func:`build_cluster_radius_exact_hop` (energy strictly
    decreasing on each band). O(number of bands) = O(R_max / R0).
    """
    rows = tuple(
        (f"band_end:h={b.hops}", b.hi, float(model.energy(b.hi, hops=b.hops))) for b in model.bands
    )
    best_i = min(range(len(rows)), key=lambda i: (rows[i][2], rows[i][1]))
    return Optimum(rows[best_i][1], model.bands[best_i].hops, rows[best_i][2], rows)


def _solution(inst: ClusterRadiusInstance, radius: float, hops: int) -> dict:
    return {"radius": float(radius), "clusters": float(inst.clusters(radius)), "hops": int(hops)}


def _result(
    inst,
    method,
    status,
    objective,
    bound,
    solution,
    t0,
    params,
    metrics,
    seed=None,
    solver="mobopt",
    version=__version__,
):
    return Result(
        PROBLEM,
        inst.name,
        method,
        status,
        Stop.COMPLETED,
        objective,
        bound,
        solution,
        time.perf_counter() - t0,
        sense="min",
        seed=seed,
        solver=solver,
        solver_version=version,
        params=params,
        metrics=metrics,
    )


def exact_cluster_radius(
    inst: ClusterRadiusInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    **options: Any,
) -> Result:
    r"""Proven global optimum of the instance's energy model.

    Continuous models: compares ``E`` at ``R_min``, ``R_max`` and the stationary points inside
    (closed-form cubic roots). Exact-hop: compares the band ends ``min(h R0, R_max)``; the
    continuous optimum is reported as a lower bound (``E_hop >= E_cont`` pointwise).

    Notes
    -----
    Guarantee: optimal (``bound = objective``); ``metrics["candidates"]`` lists the full
    certificate. Complexity O(1) for the continuous model, O(R_max/R0) for exact-hop.
    ``time_limit`` is accepted and irrelevant (microseconds).
    """
    if options:
        raise ValueError(f"unknown option(s) for exact: {', '.join(options)}")
    t0 = time.perf_counter()
    model = build_cluster_radius(inst)
    metrics: dict[str, Any] = {}
    if isinstance(model, ExactHopEnergyModel):
        opt = solve_exact_hop(model)
        cont = solve_continuous(build_cluster_radius_continuous(inst), inst.hop_range)
        metrics.update(
            {
                "continuous_radius": cont.radius,
                "continuous_energy": cont.energy,
                "at_multiple_of_hop_range": bool(
                    math.isclose(opt.radius, opt.hops * inst.hop_range, rel_tol=1e-12)
                ),
                "bands": len(model.bands),
            }
        )
        method_note = "hop-band enumeration"
    else:
        opt = solve_continuous(model, inst.hop_range)
        metrics.update(
            {
                "a1": model.a1,
                "a2": model.a2,
                "a3": model.a3,
                "a4": model.a4,
                "a4_variant": model.a4_variant,
                "stationary_points": [float(r) for r in stationary_points(model)],
            }
        )
        method_note = "cubic stationary points + domain ends"
    metrics["candidates"] = [{"kind": k, "radius": r, "energy": e} for k, r, e in opt.candidates]
    return _result(
        inst,
        "exact",
        Status.OPTIMAL,
        opt.energy,
        opt.energy,
        _solution(inst, opt.radius, opt.hops),
        t0,
        {"model": inst.model, "certificate": method_note},
        metrics,
        seed,
    )


def _energy_fn(inst):
    model = build_cluster_radius(inst)
    return model, (lambda r: model.energy(r))


def grid_cluster_radius(
    inst: ClusterRadiusInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    points: int = 2001,
) -> Result:
    """Best radius on a uniform grid of ``points`` radii over ``[R_min, R_max]`` (ends included).

    Notes
    -----
    Guarantee: none beyond the grid (for the continuous model the error in ``R`` is at most the
    spacing; for the exact-hop model the grid generally misses the band ends where the optimum
    lies, so it is slightly worse). Complexity O(points).
    """
    if not isinstance(points, int) or points < 2:
        raise ValueError(f"points must be an integer >= 2, got {points!r}")
    t0 = time.perf_counter()
    _, fn = _energy_fn(inst)
    grid = np.linspace(inst.r_min, inst.r_max, points)
    values = fn(grid)
    i = int(np.argmin(values))
    r = float(grid[i])
    return _result(
        inst,
        "grid",
        Status.FEASIBLE,
        float(values[i]),
        None,
        _solution(inst, r, hop_count(r, inst.hop_range)),
        t0,
        {"points": points},
        {},
        seed,
    )


def numeric_cluster_radius(
    inst: ClusterRadiusInstance,
    *,
    time_limit: float | None = None,
    seed: int | None = None,
    start_radius: float | None = None,
) -> Result:
    """A local scalar minimiser from scipy, for comparison with ``exact``.

    Without ``start_radius``: ``minimize_scalar(method="bounded")`` (Brent's method on the domain).
    With ``start_radius``: ``minimize(method="L-BFGS-B")`` from that radius within the domain bounds.

    Notes
    -----
    Guarantee: a local minimum at best. Brent assumes unimodality; the exact-hop energy is
    discontinuous at every band end and decreasing inside each band, so a local method can stop
    at the end of a non-optimal band, and L-BFGS-B (numerical gradient) stops at the first band
    end it meets. Complexity: O(iterations) energy evaluations.
    """
    import scipy
    from scipy import optimize

    t0 = time.perf_counter()
    _, fn = _energy_fn(inst)
    lo, hi = inst.r_min, inst.r_max
    params: dict[str, Any] = {}
    if lo == hi:
        r, it = lo, 0
        params["algorithm"] = "none (single-point domain)"
    elif start_radius is None:
        res = optimize.minimize_scalar(
            lambda x: float(fn(x)),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-10 * hi, "maxiter": 1000},
        )
        r, it = float(res.x), int(res.nfev)
        params["algorithm"] = "minimize_scalar(bounded)"
    else:
        x0 = min(max(float(start_radius), lo), hi)
        res = optimize.minimize(
            lambda x: float(fn(x[0])), [x0], method="L-BFGS-B", bounds=[(lo, hi)]
        )
        r, it = float(res.x[0]), int(res.nfev)
        params.update({"algorithm": "minimize(L-BFGS-B)", "start": x0})
    r = min(max(r, lo), hi)
    return _result(
        inst,
        "numeric",
        Status.FEASIBLE,
        float(fn(r)),
        None,
        _solution(inst, r, hop_count(r, inst.hop_range)),
        t0,
        params,
        {"evaluations": it},
        seed,
        solver="scipy",
        version=scipy.__version__,
    )


# --- simulation --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Deployment:
    """One random deployment with its unit-disk graph (range ``R0``), precomputed once.

    ``hops[i, j]`` is the BFS hop count between sensors (``inf`` across components), ``pred[i, j]``
    the predecessor of ``j`` on a shortest path from ``i`` (so the next hop from ``j`` towards
    ``i``). ``sink_hops[j]`` counts the hops from ``j`` to the MS, the upload hop included
    (sensors within ``R0`` of the path side ``y = 0`` have 1); ``sink_next[j]`` is the next node
    towards the MS (``N`` = the MS itself).
    """

    xy: np.ndarray
    hops: np.ndarray
    pred: np.ndarray
    sink_hops: np.ndarray
    sink_next: np.ndarray
    energy0: np.ndarray

    @property
    def n(self) -> int:
        return len(self.xy)


def deploy(
    inst: ClusterRadiusInstance,
    rng: np.random.Generator,
    *,
    initial_energy: float = 5000.0,
    energy_spread: float = 0.1,
) -> Deployment:
    """Uniform random deployment with its unit-disk graph (see :func:`deployment_from_xy`).

    Initial energies are uniform in ``initial_energy * [1 - spread, 1 + spread]`` (the thesis:
    "around 5000 units, not necessarily identical").
    """
    xy = rng.uniform((0.0, 0.0), (inst.length, inst.width), size=(inst.nodes, 2))
    energy0 = initial_energy * rng.uniform(
        1.0 - energy_spread, 1.0 + energy_spread, size=inst.nodes
    )
    return deployment_from_xy(inst, xy, energy0)


def deployment_from_xy(
    inst: ClusterRadiusInstance, xy: np.ndarray, energy0: np.ndarray | None = None
) -> Deployment:
    """Unit-disk graph of range ``R0`` on positions ``xy`` (cKDTree), all-pairs BFS and BFS to the MS
    (scipy.sparse.csgraph). O(N^2) memory for the hop matrix; the MS is not a relay between sensors."""
    from scipy.sparse import coo_array
    from scipy.sparse.csgraph import shortest_path
    from scipy.spatial import cKDTree

    xy = np.asarray(xy, dtype=float)
    n, r0 = len(xy), inst.hop_range
    energy0 = np.full(n, 5000.0) if energy0 is None else np.asarray(energy0, dtype=float)
    pairs = cKDTree(xy).query_pairs(r0, output_type="ndarray")
    strip = np.flatnonzero(xy[:, 1] <= r0)
    i = np.concatenate([pairs[:, 0], np.full(len(strip), n)]).astype(np.int64)
    j = np.concatenate([pairs[:, 1], strip]).astype(np.int64)
    full = coo_array((np.ones(len(i)), (i, j)), shape=(n + 1, n + 1)).tocsr()
    sensors = full[:n, :n]
    hops, pred = shortest_path(
        sensors, method="D", directed=False, unweighted=True, return_predecessors=True
    )
    sink_d, sink_p = shortest_path(
        full, method="D", directed=False, unweighted=True, indices=n, return_predecessors=True
    )
    return Deployment(
        xy, hops, pred.astype(np.int32), sink_d[:n], sink_p[:n].astype(np.int64), energy0
    )


def elect_i1(
    n: int, clusters: float, rng: np.random.Generator, max_draws: int = 10000
) -> tuple[np.ndarray, int]:
    """I1: every node becomes a head with probability ``p* = C*/N`` (LEACH-style).

    When nobody volunteers the draw is repeated (the thesis leaves this case open); returns the
    head ids and the number of draws. O(N) per draw.
    """
    p = min(1.0, clusters / n)
    for draw in range(1, max_draws + 1):
        heads = np.flatnonzero(rng.random(n) < p)
        if heads.size:
            return heads, draw
    return np.array([int(rng.integers(n))]), max_draws


def elect_i2(energy: np.ndarray, neighbours: Sequence[np.ndarray]) -> np.ndarray:
    """I2: competition on residual energy within ``2 R*`` (Algorithm "CH election by a node").

    With unique ids and an election timer long enough, the distributed rules (win when richest
    among the remaining competitors, quit on hearing a win) end in the greedy maximal independent
    set of the conflict graph taken in decreasing residual energy (ties: smaller id): every head
    is out of the ``2 R*`` range of every other head. O(N + sum of conflict degrees of the heads).
    """
    order = np.lexsort((np.arange(len(energy)), -energy))
    blocked = np.zeros(len(energy), dtype=bool)
    heads = []
    for v in order:
        if not blocked[v]:
            heads.append(v)
            blocked[neighbours[v]] = True
    return np.array(sorted(heads), dtype=np.int64)


def _walk(pred_of, src: np.ndarray, dst: np.ndarray, counts: np.ndarray) -> None:
    """Add one transmission at every node on the paths ``src -> dst`` (``dst`` excluded)."""
    cur, tgt = src.copy(), dst.copy()
    keep = cur != tgt
    cur, tgt = cur[keep], tgt[keep]
    while cur.size:
        np.add.at(counts, cur, 1)
        cur = pred_of(tgt, cur)
        keep = cur != tgt
        cur, tgt = cur[keep], tgt[keep]


@dataclass(frozen=True)
class TourLoad:
    """Transmissions of one tour: raw-reading packets and measurement packets per node."""

    raw: np.ndarray
    meas: np.ndarray
    member_hops: np.ndarray  # hop count of every member to its head
    bridged_raw: int  # member -> head pairs not connected in the unit-disk graph
    bridged_meas: int  # head -> next pairs not connected
    uploaders: int  # heads sending straight to the MS


def tour_load(
    inst: ClusterRadiusInstance,
    dep: Deployment,
    heads: np.ndarray,
    radius: float,
    rng: np.random.Generator,
    *,
    hops_mode: str = "graph",
) -> TourLoad:
    r"""Who transmits what in one tour, for heads ``heads`` and design radius ``radius``.

    * attachment: every member joins the nearest head (the strongest Invitation; isolated nodes
      widen their Joining request to ``a R*``, which again reaches the nearest head first);
    * intra-cluster: every member's ``T`` readings travel its BFS path to the head, one
      transmission per node on the path;
    * association: a head's closer neighbours are the heads with a smaller MS hop count found in
      the smallest Association range ``b R*`` holding any; the head sends its single ``M T``
      packet to one of them at random along the BFS path, or, with none, to the MS along its BFS
      path (the upload hop included);
    * pairs in different components of the unit-disk graph (the model assumes a connected
      network) are bridged: the sender pays ``ceil(d/R0)`` hops alone; ``hops_mode="euclidean"``
      uses this ring-model hop count for every pair (the ring model's idealisation; no relays).
    """
    from scipy.spatial import cKDTree

    n, r0 = dep.n, inst.hop_range
    euclid = hops_mode == "euclidean"
    raw = np.zeros(n, dtype=np.int64)
    meas = np.zeros(n, dtype=np.int64)
    if heads.size <= 64:  # a few heads: one (N, C) distance matrix beats building a tree
        d2 = ((dep.xy[:, None, :] - dep.xy[heads][None, :, :]) ** 2).sum(axis=2)
        idx = np.argmin(d2, axis=1)
    else:
        _, idx = cKDTree(dep.xy[heads]).query(dep.xy)
    assign = heads[idx]
    is_head = np.zeros(n, dtype=bool)
    is_head[heads] = True
    members = np.flatnonzero(~is_head)
    owner = assign[members]
    dist = np.linalg.norm(dep.xy[members] - dep.xy[owner], axis=1)
    ring = np.maximum(1, np.ceil(dist / r0 - 1e-9))
    g = dep.hops[owner, members]
    conn = np.isfinite(g) & (not euclid)
    member_hops = np.where(conn, g, ring)
    _walk(lambda t, c: dep.pred[t, c], members[conn], owner[conn], raw)
    np.add.at(raw, members[~conn], ring[~conn].astype(np.int64))

    # heads: MS hop counts (bridged: ceil(y/R0)), closer neighbours, next hop
    y = dep.xy[heads, 1]
    ring_sink = np.maximum(1, np.ceil(y / r0 - 1e-9))
    hh = (
        ring_sink
        if euclid
        else np.where(np.isfinite(dep.sink_hops[heads]), dep.sink_hops[heads], ring_sink)
    )
    dmat = np.linalg.norm(dep.xy[heads][:, None, :] - dep.xy[heads][None, :, :], axis=2)
    nxt = np.full(len(heads), -1, dtype=np.int64)
    for a in range(len(heads)):
        closer = np.flatnonzero(hh < hh[a])
        if closer.size == 0:
            continue
        dmin = dmat[a, closer].min()
        b = max(1.0, math.ceil(dmin / radius - 1e-12))
        pool = closer[dmat[a, closer] <= b * radius + 1e-12]
        nxt[a] = pool[int(rng.integers(pool.size))]
    up = nxt < 0
    bridged_meas = 0
    # to the next head
    src, dst = heads[~up], heads[nxt[~up]]
    if src.size:
        g2 = dep.hops[dst, src]
        c2 = np.isfinite(g2) & (not euclid)
        _walk(lambda t, c: dep.pred[t, c], src[c2], dst[c2], meas)
        d2 = np.linalg.norm(dep.xy[src[~c2]] - dep.xy[dst[~c2]], axis=1)
        np.add.at(meas, src[~c2], np.maximum(1, np.ceil(d2 / r0 - 1e-9)).astype(np.int64))
        bridged_meas += int((~c2).sum())
    # to the MS
    src = heads[up]
    if src.size:
        c3 = np.isfinite(dep.sink_hops[src]) & (not euclid)
        _walk(lambda t, c: dep.sink_next[c], src[c3], np.full(int(c3.sum()), n), meas)
        np.add.at(meas, src[~c3], ring_sink[up][~c3].astype(np.int64))
        bridged_meas += int((~c3).sum())
    return TourLoad(raw, meas, member_hops, int((~conn).sum()), bridged_meas, int(up.sum()))


def _stats(values) -> dict:
    a = np.asarray(values, dtype=float)
    if a.size == 0:
        return {"mean": None, "std": None, "min": None, "max": None}
    return {
        "mean": float(a.mean()),
        "std": float(a.std(ddof=1)) if a.size > 1 else 0.0,
        "min": float(a.min()),
        "max": float(a.max()),
    }


def _one_seed(
    inst,
    dep,
    scheme,
    radius,
    clusters,
    rng,
    *,
    hops_mode,
    compete,
    neighbours,
    lifetime,
    max_rounds,
):
    t, p, m = inst.tour_time, inst.hop_power, inst.measurements
    residual = dep.energy0.copy()
    first = None
    rounds = 0
    draws_total = 0
    while True:
        if scheme == "I1":
            heads, draws = elect_i1(dep.n, clusters, rng)
            draws_total += draws - 1
        else:
            heads = elect_i2(residual, neighbours)
        load = tour_load(inst, dep, heads, radius, rng, hops_mode=hops_mode)
        spent = p * t * (load.raw + m * load.meas)
        if first is None:
            first = {
                "clusters": float(heads.size),
                "ahd": float(load.member_hops.mean()) if load.member_hops.size else 0.0,
                "energy_per_node": float(spent.sum() / dep.n),
                "intra_per_node": float(p * t * load.raw.sum() / dep.n),
                "inter_per_node": float(p * t * m * load.meas.sum() / dep.n),
                "max_node_energy": float(spent.max()),
                "bridged_share": float(load.bridged_raw / max(1, load.member_hops.size)),
                "uploaders": float(load.uploaders),
            }
        if not lifetime or np.any(spent > residual) or rounds >= max_rounds:
            break
        residual -= spent
        rounds += 1
    first["lifetime"] = float(rounds) if lifetime else None
    first["empty_draws"] = float(draws_total)
    return first


#: Clusterings ``simulate`` can run: the thesis's two, and the two baselines it compares with.
SCHEMES = ("I1", "I2", "masp", "mobicluster")


def _options(options: Mapping[str, Any]) -> dict:
    opts = dict(options)
    out = {
        "radius": opts.pop("radius", None),
        "schemes": opts.pop("schemes", "I1,I2"),
        "hops": opts.pop("hops", "graph"),
        "compete": opts.pop("compete", "range"),
        "initial_energy": opts.pop("initial_energy", 5000.0),
        "energy_spread": opts.pop("energy_spread", 0.1),
        "lifetime": opts.pop("lifetime", True),
        "max_rounds": opts.pop("max_rounds", 100000),
    }
    if opts:
        raise InstanceError(
            f"unknown option(s) {', '.join(sorted(opts))}; known: {', '.join(out)}", "simulate"
        )
    schemes = out["schemes"]
    schemes = [s.strip() for s in schemes.split(",")] if isinstance(schemes, str) else list(schemes)
    if not schemes or any(s not in SCHEMES for s in schemes):
        raise InstanceError(
            f"schemes must be a subset of {','.join(SCHEMES)}, got {out['schemes']!r}",
            "simulate.schemes",
        )
    out["schemes"] = schemes
    if out["hops"] not in ("graph", "euclidean"):
        raise InstanceError(
            f"hops must be graph or euclidean, got {out['hops']!r}", "simulate.hops"
        )
    if out["compete"] not in ("range", "hops"):
        raise InstanceError(
            f"compete must be range or hops, got {out['compete']!r}", "simulate.compete"
        )
    for key, lo in (("initial_energy", 0.0), ("energy_spread", 0.0)):
        v = out[key]
        if (
            isinstance(v, bool)
            or not isinstance(v, (int, float))
            or not (v > lo or (key == "energy_spread" and v == 0))
        ):
            raise InstanceError(f"must be a number > {lo:g}, got {v!r}", f"simulate.{key}")
    if not 0 <= out["energy_spread"] < 1:
        raise InstanceError("must be in [0, 1)", "simulate.energy_spread")
    if not isinstance(out["lifetime"], bool):
        raise InstanceError("must be true or false", "simulate.lifetime")
    if not isinstance(out["max_rounds"], int) or out["max_rounds"] < 0:
        raise InstanceError("must be an integer >= 0", "simulate.max_rounds")
    return out


def _fmt_stats(s: Mapping[str, Any], nd: int = 4) -> str:
    if s["mean"] is None:
        return "-"
    return f"{s['mean']:.{nd}g} ± {s['std']:.2g} [{s['min']:.{nd}g}, {s['max']:.{nd}g}]"


def simulate_cluster_radius(
    inst: ClusterRadiusInstance,
    results: Sequence[Result] = (),
    *,
    trials: int = 30,
    seed: int | None = 0,
    **options: Any,
) -> dict:
    r"""Monte-Carlo check of the analytic model with the two distributed clusterings I1 and I2.

    For each of ``trials`` seeds: a uniform deployment of ``N`` nodes, its unit-disk graph
    (range ``R0``) and BFS hop counts; then I1 (heads with probability ``C*/N``) and I2
    (competition on residual energy within ``2R*``, or within ``2h*`` hops with
    ``compete=hops``) with the design radius ``R*`` (from the first result given, else the exact
    optimum of the instance's model, or the option ``radius``), routed as in :func:`tour_load`.
    Measured per seed on the first tour: head count, AHD (mean member-to-head hops), energy per
    node (intra / inter), and, with reclustering before every tour, the lifetime = tours completed
    before the first node would run out of energy. Reported against the analytic ``C*``, mean
    member hops ``E_intra / (TP (N - C))`` and ``E*/N``.

    Options: ``radius``, ``schemes`` ("I1,I2"; also ``masp``, ``mobicluster``: :mod:`mobopt.solvers.cluster_radius_baselines`), ``hops`` ("graph" | "euclidean"), ``compete``
    ("range" | "hops"), ``initial_energy`` (5000), ``energy_spread`` (0.1), ``lifetime`` (true),
    ``max_rounds`` (100000).

    Returns
    -------
    dict
        ``text`` (a table), ``analytic``, one entry per scheme with mean/std/min/max of every
        metric, and ``per_seed`` lists.
    """
    from scipy.spatial import cKDTree

    opts = _options(options)
    if not isinstance(trials, int) or trials < 1:
        raise InstanceError(f"trials must be an integer >= 1, got {trials!r}", "simulate.trials")
    t_start = time.perf_counter()
    radius = opts["radius"]
    source = "option radius"
    if radius is None:
        for r in results:
            if r.solution and r.solution.get("radius") is not None:
                radius, source = float(r.solution["radius"]), f"result {r.method}"
                break
    if radius is None:
        res = exact_cluster_radius(inst)
        radius, source = res.solution["radius"], f"exact optimum ({inst.model})"
    radius = float(radius)
    ev = evaluate_cluster_radius(inst, {"radius": radius})
    if not ev.feasible:
        raise InstanceError("; ".join(ev.violations), "simulate.radius")
    clusters = ev.metrics["clusters"]
    h_star = hop_count(radius, inst.hop_range)
    root = np.random.SeedSequence(seed if seed is not None else 0)
    children = root.spawn(trials)
    per_seed: dict[str, list[dict]] = {s: [] for s in opts["schemes"]}
    isolated = []
    from mobopt.solvers.cluster_radius_baselines import masp_tours, mobicluster_tours

    for child in children:
        s_dep, s_i1, s_i2, _, s_mc = child.spawn(5)
        dep = deploy(
            inst,
            np.random.default_rng(s_dep),
            initial_energy=float(opts["initial_energy"]),
            energy_spread=float(opts["energy_spread"]),
        )
        isolated.append(float(np.mean(~np.isfinite(dep.sink_hops))))
        neighbours = None
        if "I2" in opts["schemes"]:
            if opts["compete"] == "range":
                lists = cKDTree(dep.xy).query_ball_point(dep.xy, 2.0 * radius)
                neighbours = [np.asarray(lst, dtype=np.int64) for lst in lists]
            else:
                neighbours = [np.flatnonzero(dep.hops[v] <= 2 * h_star) for v in range(dep.n)]
        for scheme, ss in (("I1", s_i1), ("I2", s_i2)):
            if scheme in opts["schemes"]:
                per_seed[scheme].append(
                    _one_seed(
                        inst,
                        dep,
                        scheme,
                        radius,
                        clusters,
                        np.random.default_rng(ss),
                        hops_mode=opts["hops"],
                        compete=opts["compete"],
                        neighbours=neighbours,
                        lifetime=opts["lifetime"],
                        max_rounds=opts["max_rounds"],
                    )
                )
        if "masp" in opts["schemes"]:
            per_seed["masp"].append(
                masp_tours(inst, dep, lifetime=opts["lifetime"], max_rounds=opts["max_rounds"])
            )
        if "mobicluster" in opts["schemes"]:
            per_seed["mobicluster"].append(
                mobicluster_tours(
                    inst,
                    dep,
                    np.random.default_rng(s_mc),
                    lifetime=opts["lifetime"],
                    max_rounds=opts["max_rounds"],
                )
            )
    analytic = {
        "clusters": clusters,
        "ahd": ev.metrics["avg_member_hops"],
        "energy_per_node": ev.objective / inst.nodes,
        "intra_per_node": ev.metrics["energy_intra"] / inst.nodes,
        "inter_per_node": ev.metrics["energy_inter"] / inst.nodes,
    }
    keys = [
        "clusters",
        "ahd",
        "energy_per_node",
        "intra_per_node",
        "inter_per_node",
        "max_node_energy",
        "lifetime",
        "bridged_share",
        "uploaders",
        "empty_draws",
    ]
    report: dict[str, Any] = {
        "problem": PROBLEM,
        "instance": inst.name,
        "model": inst.model,
        "radius": radius,
        "radius_source": source,
        "clusters_model": clusters,
        "hops_model": h_star,
        "trials": trials,
        "seed": seed,
        "options": {k: v for k, v in opts.items()},
        "analytic": analytic,
        "disconnected_from_sink_share": _stats(isolated),
    }
    for scheme, rows in per_seed.items():
        report[scheme] = {k: _stats([r[k] for r in rows if r.get(k) is not None]) for k in keys}
        if scheme in ("masp", "mobicluster"):
            report[scheme]["books_balance"] = all(r["books_balance"] for r in rows)
    report["per_seed"] = {s: rows for s, rows in per_seed.items()}
    report["runtime_s"] = time.perf_counter() - t_start
    # text table
    labels = [
        ("clusters", "CH number"),
        ("ahd", "AHD (member hops)"),
        ("energy_per_node", "energy/node/tour"),
        ("intra_per_node", "  intra-cluster"),
        ("inter_per_node", "  inter-cluster"),
        ("max_node_energy", "max node energy/tour"),
        ("lifetime", "lifetime (tours)"),
        ("bridged_share", "bridged member links"),
    ]
    head = ["metric", "analytic"] + [f"{s} mean ± sd [min, max]" for s in per_seed]
    rows = [head]
    for key, label in labels:
        a = analytic.get(key)
        rows.append(
            [label, f"{a:.4g}" if a is not None else "-"]
            + [_fmt_stats(report[s][key]) for s in per_seed]
        )
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    title = (
        f"cluster-radius simulation: {inst.name}, N = {inst.nodes}, field {inst.length:g} x {inst.width:g}, "
        f"R* = {radius:.4g} ({source}), C* = {clusters:.3g}, h* = {h_star}; {trials} seeds from seed {seed}, "
        f"hops = {opts['hops']}, I2 competition = {opts['compete']}"
    )
    foot = (
        f"nodes without a unit-disk path to the MS: {100 * report['disconnected_from_sink_share']['mean']:.1f}% "
        f"(mean); lifetime = tours completed before the first node runs out "
        f"(initial energy {opts['initial_energy']:g} ± {100 * opts['energy_spread']:g}%); "
        f"{report['runtime_s']:.1f} s"
    )
    masp_rows = per_seed.get("masp") or []
    if masp_rows:
        ties = sum(r["assignment_exact"] == r["assignment_greedy"] for r in masp_rows)
        foot += (
            f"\nmasp assignment (IP, HiGHS, vs greedy): equal objective in {ties} of "
            f"{len(masp_rows)} deployments; largest subsink load "
            f"{np.mean([r['max_load_exact'] for r in masp_rows]):.2f} vs "
            f"{np.mean([r['max_load_greedy'] for r in masp_rows]):.2f} (mean)"
        )
    report["text"] = "\n".join([title, *lines, foot])
    return report


def simulation_seconds(inst: ClusterRadiusInstance, trials: int, runs: int) -> float:
    """A low estimate of :func:`simulate_cluster_radius`'s time, read by the CLI before it starts.

    A trial's cost grows as N³ (all-pairs hop counts); measured on the 2-core development
    machine under load: 0.011 s per trial at N = 200 and 0.095 s at N = 400. Half of that is
    used, so that only requests clearly beyond the time cap are refused. ``runs`` (the results
    compared) does not change the cost: the schemes are simulated once per trial.
    """
    return trials * 0.0055 * (inst.nodes / 200.0) ** 3
