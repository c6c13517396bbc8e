r"""The maximal breach path on the Voronoi diagram: an independent :math:`\theta^*` for identical radii.

With identical radii :math:`R`, the threat :math:`T(x) = \max(0, 1 - \delta(x)/R)` depends only on
the distance :math:`\delta(x)` to the nearest agent, so the least maximum threat is
:math:`1 - \delta^*/R` for the *maximal breach* distance :math:`\delta^*`: the largest
:math:`\delta` such that some path from :math:`p_0` to :math:`F` in :math:`M` keeps at least
:math:`\delta` from every agent.

Inside one Voronoi cell (clipped to the convex :math:`M`, so convex) a point pushed along the ray
from its site moves away from the site until it reaches the cell's boundary, made of Voronoi
edges and pieces of :math:`\partial M`. Retracting a path this way never lowers its distance, so
:math:`\delta^*` is a bottleneck (maximin) path value in the graph of

* Voronoi edges clipped to :math:`M` -- bottleneck: the distance from either site to the edge;
* boundary pieces between consecutive clipped-edge end points and polygon vertices, each inside
  one cell -- bottleneck: the distance from that cell's site to the piece (segment or arc);
* the radial segments from :math:`p_0` and :math:`F` to where their rays leave their cells --
  bottleneck :math:`|p_0 - P_k|`, :math:`|F - P_{k'}|`.

Nothing here shares code with the link sweep of :mod:`mobopt.solvers.min_threat` beyond the
region's geometry: it is the cross-check the tests run.
"""

from __future__ import annotations

import math

import numpy as np

from mobopt.core.lazy import lazy_attr
from mobopt.geometry.distances import point_arc_distances as _pad
from mobopt.geometry.distances import point_segment_distances as _psd

Voronoi = lazy_attr("scipy.spatial", "Voronoi")
cKDTree = lazy_attr("scipy.spatial", "cKDTree")
DisjointSet = lazy_attr("scipy.cluster.hierarchy", "DisjointSet")

__all__ = ["breach_distance"]


def _boundary_param(region, x):
    """Position of a boundary point along the boundary: edge index + fraction, or the angle."""
    if region.is_polygon:
        V = region.vertices
        W = np.roll(V, -1, axis=0)
        res = np.abs(region.normals @ x - region.offsets)
        best, k_best = math.inf, 0
        for k in np.argsort(res)[:2]:
            ab = W[k] - V[k]
            mu = float(np.clip((x - V[k]) @ ab / (ab @ ab), 0.0, 1.0))
            d = float(np.hypot(*(V[k] + mu * ab - x)))
            if d < best:
                best, k_best, mu_best = d, int(k), mu
        return k_best + min(mu_best, 1.0 - 1e-15)
    c = np.asarray(region.center)
    return math.atan2(x[1] - c[1], x[0] - c[0]) % (2 * math.pi)


def _param_point(region, u):
    if region.is_polygon:
        V = region.vertices
        k = int(math.floor(u)) % len(V)
        mu = u - math.floor(u)
        return V[k] + mu * (V[(k + 1) % len(V)] - V[k])
    c = np.asarray(region.center)
    return c + region.radius * np.array([math.cos(u), math.sin(u)])


def breach_distance(inst) -> float:
    """The maximal breach distance :math:`\\delta^*` between start and destination (see the module
    docstring); ``inf`` without agents that reach the region."""
    region = inst.region
    P_all, R_all = inst.positions, inst.radii
    s, t = np.asarray(inst.start, dtype=float), np.asarray(inst.destination, dtype=float)
    if inst.n == 0:
        return math.inf
    meets = region.signed_distance(P_all) < R_all
    P = np.unique(P_all[meets], axis=0)
    if len(P) == 0:
        return math.inf
    graph = _BreachGraph(region, P, float(R_all.max()))
    graph.add_voronoi_edges()
    graph.add_boundary_edges()
    sid = graph.attach(s)
    tid = graph.attach(t)
    return _bottleneck([e for e in graph.edges if e is not None], sid, tid)


def _bottleneck(edges, sid: int, tid: int) -> float:
    """The widest path's narrowest edge from ``sid`` to ``tid``: Kruskal from the widest edge
    down, the first edge that joins the two is the bottleneck (0 if none does)."""
    uf = DisjointSet([sid, tid])
    for a, b, w, _, _ in sorted(edges, key=lambda e: -e[2]):
        uf.add(a)
        uf.add(b)
        uf.merge(a, b)
        if uf.connected(sid, tid):
            return w
    return 0.0


class _BreachGraph:
    """The Voronoi edges of the sites clipped to the region, the boundary pieces between them, and
    the nodes they join. An edge is ``(a, b, weight, kind, data)``: kind ``"v"`` (a Voronoi edge
    between sites ``i, j``), ``"b"`` (a boundary piece, nearest site ``k``) or ``"x"`` (a start
    or destination joined to its cell); the weight is the piece's distance to its site."""

    def __init__(self, region, P: np.ndarray, max_radius: float) -> None:
        self.region, self.P = region, P
        x0, y0, x1, y1 = region.bounds
        span = max(x1 - x0, y1 - y0) + max_radius
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        G = 1e3 * span  # four far ghosts: every real site's cell is bounded
        ghosts = np.array([[cx - G, cy - G], [cx + G, cy - G], [cx + G, cy + G], [cx - G, cy + G]])
        self.vor = Voronoi(np.vstack([P, ghosts]))
        self.tol = 1e-9 * max(1.0, region.scale)
        self.tree = cKDTree(P)
        self.nodes: list[np.ndarray] = []  # coordinates
        self.boundary: list[tuple[float, int]] = []  # (boundary parameter, node)
        self.edges: list = []  # split edges are replaced by None

    def new_node(self, x) -> int:
        self.nodes.append(np.asarray(x, dtype=float))
        return len(self.nodes) - 1

    def add_voronoi_edges(self) -> None:
        """The finite Voronoi edges between real sites, clipped to the region; their ends on the
        boundary are remembered for the boundary pieces."""
        region, P, vor, tol, n = self.region, self.P, self.vor, self.tol, len(self.P)
        node_of_vertex: dict[int, int] = {}
        for (i, j), rv in zip(vor.ridge_points, vor.ridge_vertices):
            if i >= n or j >= n or -1 in rv:
                continue
            A, B = vor.vertices[rv[0]], vor.vertices[rv[1]]
            clip = region.clip_segment(A, B)
            if clip is None:
                continue
            p, q = clip
            ids = []
            for end, vid, orig in ((p, rv[0], A), (q, rv[1], B)):
                if np.hypot(*(end - orig)) <= tol and vid in node_of_vertex:
                    ids.append(node_of_vertex[vid])
                    continue
                nid = self.new_node(end)
                if np.hypot(*(end - orig)) <= tol:
                    node_of_vertex[vid] = nid
                if abs(float(region.signed_distance([end])[0])) <= 1e3 * tol:
                    self.boundary.append((_boundary_param(region, end), nid))
                ids.append(nid)
            w = float(_psd(P[i], p, q))
            self.edges.append((ids[0], ids[1], w, "v", (int(i), int(j), p, q)))

    def add_boundary_edges(self) -> None:
        """The boundary pieces between consecutive boundary nodes (and polygon corners), each
        weighted by its distance to the site nearest its middle."""
        region, P, boundary = self.region, self.P, self.boundary
        if region.is_polygon:
            for k in range(len(region.vertices)):
                boundary.append((float(k), self.new_node(region.vertices[k])))
        elif not boundary:
            boundary.append((0.0, self.new_node(_param_point(region, 0.0))))
        boundary.sort()
        period = float(len(region.vertices)) if region.is_polygon else 2 * math.pi
        for m, (u, a) in enumerate(boundary):
            v, b = boundary[(m + 1) % len(boundary)]
            if m + 1 == len(boundary):
                v += period
            mid = _param_point(region, 0.5 * (u + v))
            _, site = self.tree.query(mid)
            if region.is_polygon:
                p, q = (
                    _param_point(region, u),
                    _param_point(region, v if v < period else v - period),
                )
                w = float(_psd(P[site], p, q))
                self.edges.append((a, b, w, "b", (int(site), "seg", p, q)))
            else:
                c = np.asarray(region.center)
                w = float(_pad(P[site], c, region.radius, u, v - u))
                self.edges.append((a, b, w, "b", (int(site), "arc", u, v - u)))

    def _exit(self, k: int, direction: np.ndarray, lam0: float):
        """The first edge of site ``k``'s cell that the ray from the site along ``direction``
        crosses beyond ``lam0``: ``(lam, edge index, fraction along the edge)`` or None."""
        region, P, tol = self.region, self.P, self.tol
        best = None
        for e, rec in enumerate(self.edges):
            if rec is None or rec[3] == "x":
                continue
            kind, data = rec[3], rec[4]
            if kind == "v":
                if k not in (data[0], data[1]):
                    continue
                hit = _ray_segment(P[k], direction, data[2], data[3])
            else:
                if data[0] != k:
                    continue
                if data[1] == "seg":
                    hit = _ray_segment(P[k], direction, data[2], data[3])
                else:
                    c = np.asarray(region.center)
                    hit = _ray_arc(P[k], direction, c, region.radius, data[2], data[3])
            if hit is not None and hit[0] >= lam0 - tol and (best is None or hit[0] < best[0]):
                best = (hit[0], e, hit[1])
        return best

    def attach(self, x) -> int:
        """Node for point ``x``: the radial exit from its nearest site onto its cell boundary,
        the crossed edge split there."""
        P, region = self.P, self.region
        d, k = self.tree.query(x)
        direction = x - P[k]
        if np.hypot(*direction) <= self.tol:
            direction = np.array([1.0, 0.0])
        direction = direction / np.hypot(*direction)
        best = self._exit(k, direction, float((x - P[k]) @ direction))
        xid = self.new_node(x)
        if best is None:  # numerically on the boundary already: join every edge end of the cell
            return xid
        lam, e, frac = best
        a, b, w, kind, data = self.edges[e]
        exit_pt = P[k] + lam * direction
        eid = self.new_node(exit_pt)
        self.edges[e] = None  # split edge e at the exit point
        add = self.edges.append
        if kind == "v":
            i, j, p, q = data
            add((a, eid, float(_psd(P[i], p, exit_pt)), "v", (i, j, p, exit_pt)))
            add((eid, b, float(_psd(P[i], exit_pt, q)), "v", (i, j, exit_pt, q)))
        elif data[1] == "seg":
            site, _, p, q = data
            add((a, eid, float(_psd(P[site], p, exit_pt)), "b", (site, "seg", p, exit_pt)))
            add((eid, b, float(_psd(P[site], exit_pt, q)), "b", (site, "seg", exit_pt, q)))
        else:
            c = np.asarray(region.center)
            site, _, u0, sw = data
            d1, d2 = (u0, frac * sw), (u0 + frac * sw, (1 - frac) * sw)
            add((a, eid, float(_pad(P[site], c, region.radius, *d1)), "b", (site, "arc", *d1)))
            add((eid, b, float(_pad(P[site], c, region.radius, *d2)), "b", (site, "arc", *d2)))
        add((xid, eid, float(d), "x", None))
        return xid


def _ray_segment(o, d, p, q):
    """Ray ``o + lam d`` against segment ``[p, q]``: ``(lam, mu)`` or None."""
    e = q - p
    den = d[0] * (-e[1]) - d[1] * (-e[0])
    if abs(den) < 1e-15:
        return None
    r = p - o
    lam = (r[0] * (-e[1]) - r[1] * (-e[0])) / den
    mu = (d[0] * r[1] - d[1] * r[0]) / den
    if -1e-12 <= mu <= 1 + 1e-12:
        return float(lam), float(min(max(mu, 0.0), 1.0))
    return None


def _ray_arc(o, d, c, rho, u0, sw):
    """Ray against the arc of circle ``(c, rho)`` from angle ``u0`` sweeping ``sw`` (> 0): the far
    crossing ``(lam, fraction)`` or None."""
    w = o - c
    b = float(w @ d)
    cc = float(w @ w) - rho * rho
    disc = b * b - cc
    if disc < 0:
        return None
    lam = -b + math.sqrt(disc)
    x = o + lam * d - c
    ang = math.atan2(x[1], x[0])
    off = (ang - u0) % (2 * math.pi)
    if off <= sw + 1e-12:
        return float(lam), float(off / sw) if sw > 0 else 0.0
    return None
