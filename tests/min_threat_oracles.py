"""Brute-force oracles and random instances for minimum-threat navigation (tests and
:mod:`benchmarks.min_threat_speed`).

* :func:`grid_threat` -- a minimax Dijkstra on an 8-neighbour grid of spacing ``h`` over the region.
  Every grid edge is a real segment inside the convex region and its weight is the *exact* maximum
  threat along it (closed-form point-segment distances), so the value is the threat of a real path:
  an upper bound on theta* that converges to it from above as ``h -> 0`` (the threat field is
  Lipschitz with constant 1 / min R_i).
* :func:`shapely_connected` -- whether start and destination lie in one component of the region
  minus the threat disks at a level, with the disks drawn as inscribed polygons (``outer=False``:
  smaller obstacles, so "disconnected" is a proof) or circumscribed ones (``outer=True``: larger
  obstacles, so "connected" is a proof).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_array
from scipy.sparse.csgraph import breadth_first_order, minimum_spanning_tree

from mobopt.geometry.distances import point_segment_distances as _psd
from mobopt.geometry.regions import ConvexRegion
from mobopt.instances.min_threat import MinThreatInstance, generate_min_threat
from mobopt.problems import instance_from_dict

__all__ = ["segment_threat", "grid_threat", "shapely_connected", "random_instances"]


def segment_threat(inst, A, B) -> np.ndarray:
    """Exact maximum threat along each segment [A_k, B_k]."""
    out = np.zeros(len(A))
    if inst.n == 0:
        return out
    P, R = inst.positions, inst.radii
    step = max(1, 4_000_000 // inst.n)
    for k in range(0, len(A), step):
        a, b = A[k : k + step], B[k : k + step]
        d = _psd(P[None, :, :], a[:, None, :], b[:, None, :])
        out[k : k + step] = np.maximum(0.0, 1.0 - d / R[None, :]).max(axis=1)
    return out


def grid_threat(inst, h: float) -> float:
    """Minimax (bottleneck) threat of the best grid path from start to destination."""
    x0, y0, x1, y1 = inst.region.bounds
    xs = np.arange(x0, x1 + 1e-9, h)
    ys = np.arange(y0, y1 + 1e-9, h)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    nx, ny = X.shape
    pts = np.column_stack([X.ravel(), Y.ravel()])
    inside = inst.region.contains(pts, tol=1e-9)
    idx = np.arange(nx * ny).reshape(nx, ny)
    us, vs = [], []
    for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
        a = idx[0 : nx - dx, max(0, -dy) : ny - max(0, dy)]
        b = idx[dx:nx, max(0, dy) : ny - max(0, -dy)]
        us.append(a.ravel())
        vs.append(b.ravel())
    u = np.concatenate(us)
    v = np.concatenate(vs)
    ok = inside[u] & inside[v]
    u, v = u[ok], v[ok]
    N = nx * ny
    S, T = N, N + 1
    allp = np.vstack([pts, [inst.start, inst.destination]])
    extra_u, extra_v = [], []
    for node, p in ((S, inst.start), (T, inst.destination)):
        near = np.flatnonzero(inside & (np.hypot(pts[:, 0] - p[0], pts[:, 1] - p[1]) <= 1.5 * h))
        extra_u.append(np.full(len(near), node))
        extra_v.append(near)
    u = np.concatenate([u] + extra_u)
    v = np.concatenate([v] + extra_v)
    w = segment_threat(inst, allp[u], allp[v])
    g = coo_array((w + 1.0, (u, v)), shape=(N + 2, N + 2)).tocsr()
    tree = minimum_spanning_tree(g)
    tree = tree + tree.T
    order, pred = breadth_first_order(tree, S, directed=False, return_predecessors=True)
    if pred[T] < 0:
        return math.inf
    best, x = 0.0, T
    while x != S:
        p = pred[x]
        best = max(best, float(tree[p, x]) - 1.0)
        x = p
    return best


def shapely_connected(inst, theta: float, *, outer: bool, quad_segs: int = 64) -> bool:
    """Start and destination in one component of M minus the disks of radius R_i (1 - theta)."""
    import shapely
    from shapely.geometry import Point, Polygon

    grow = 1.0 / math.cos(math.pi / (4 * quad_segs)) if outer else 1.0
    reg = inst.region
    if reg.is_polygon:
        M = Polygon(reg.vertices)
    else:  # the region too: inscribed when proving connection, circumscribed when proving a cut
        rr = reg.radius * (1.0 if outer else 1.0 / math.cos(math.pi / (4 * quad_segs)))
        M = Point(reg.center).buffer(rr, quad_segs=quad_segs)
    disks = [
        Point(x, y).buffer(r * (1 - theta) * grow, quad_segs=quad_segs)
        for (x, y, r) in inst.agents
        if r * (1 - theta) > 0
    ]
    free = M.difference(shapely.union_all(disks)) if disks else M
    s, t = Point(inst.start), Point(inst.destination)
    parts = list(getattr(free, "geoms", [free]))
    for part in parts:
        if part.distance(s) <= 1e-9 and part.distance(t) <= 1e-9:
            return True
    return False


def random_instances(count: int, *, identical: bool | None = None, seed0: int = 100):
    """Corridors, disks and polygons with 2-50 agents (seeded)."""
    out = []
    for k in range(count):
        rng = np.random.default_rng(seed0 + k)
        n = int(rng.integers(2, 51))
        spread = 0.0 if identical or (identical is None and k % 2 == 0) else 0.4
        shape = k % 3
        if shape == 0:
            doc = generate_min_threat(
                seed0 + k, agents=n, width=160.0, height=50.0, radius=10.0, radius_spread=spread
            )
            out.append(instance_from_dict(doc))
            continue
        if shape == 1:
            region = ConvexRegion.circle(50.0, 50.0, 50.0)
        else:
            region = ConvexRegion.polygon([(0, 0), (110, -5), (120, 60), (40, 95), (-10, 60)])
        s, f = (90.0, 50.0), (12.0, 45.0)
        agents = []
        while len(agents) < n:
            x, y = rng.uniform(-10, 120), rng.uniform(-10, 100)
            r = 10.0 * (1 + rng.uniform(-spread, spread)) if spread else 10.0
            if math.hypot(x - s[0], y - s[1]) > r + 1 and math.hypot(x - f[0], y - f[1]) > r + 1:
                agents.append((float(x), float(y), float(r)))
        out.append(
            MinThreatInstance(
                region,
                s,
                None if k % 4 == 1 else math.pi,
                f,
                3.0,
                tuple(agents),
                name=f"random-{k}",
            )
        )
    return out


def visibility_length(inst, theta: float, *, outer: bool, quad_segs: int = 8) -> float:
    """Euclidean shortest path from start to destination in M minus polygonal disks of radius
    R_i (1 - theta): inscribed polygons (``outer=False``, a lower bound on the length among the
    true disks) or circumscribed ones (``outer=True``, an upper bound). Visibility graph on the
    polygon vertices inside M, Dijkstra. For a free heading and R_i (1 - theta) >= R_min the true
    value is the tangent-graph length, so the two bracket it."""
    import shapely
    from scipy.sparse.csgraph import dijkstra
    from shapely.geometry import Point

    grow = 1.0 / math.cos(math.pi / (4 * quad_segs)) if outer else 1.0
    polys = [
        Point(x, y).buffer(r * (1 - theta) * grow, quad_segs=quad_segs)
        for (x, y, r) in inst.agents
        if r * (1 - theta) > 0
    ]
    U = shapely.union_all(polys) if polys else None
    V = [np.asarray(inst.start, float), np.asarray(inst.destination, float)]
    for p in polys:
        V += [np.asarray(c) for c in list(p.exterior.coords)[:-1]]
    V = np.array(V)
    keep = inst.region.contains(V, tol=1e-9)
    if U is not None:
        shapely.prepare(U)
        keep &= ~shapely.contains_xy(U, V[:, 0], V[:, 1]) | (np.arange(len(V)) < 2)
    V = V[keep]
    i, j = np.triu_indices(len(V), 1)
    lines = shapely.linestrings(np.stack([V[i], V[j]], axis=1))
    ok = np.ones(len(i), dtype=bool) if U is None else shapely.relate_pattern(U, lines, "F********")
    w = np.hypot(*(V[j[ok]] - V[i[ok]]).T)
    g = coo_array((w + 1e-300, (i[ok], j[ok])), shape=(len(V), len(V))).tocsr()
    d = dijkstra(g, directed=False, indices=0)
    return float(d[1])
