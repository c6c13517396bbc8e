r"""Convex regions (rectangle, convex polygon, disk) in which a whole path must stay.

A :class:`ConvexRegion` :math:`M` is closed and convex, so

* a segment lies in :math:`M` iff both its end points do;
* an arc of the circle :math:`(c, r)` lies in a polygon :math:`\{x : n_k\cdot x \le b_k\}` iff for
  every edge :math:`\max_{\varphi \in \text{arc}} n_k\cdot(c + r(\cos\varphi, \sin\varphi)) \le b_k`;
  the maximum is :math:`n_k\cdot c + r` when the polar angle of :math:`n_k` lies on the arc, else
  it is attained at an end point;
* an arc lies in the disk :math:`|x - C| \le \rho` iff its farthest point from :math:`C` does; that
  is :math:`|c - C| + r` when the polar angle of :math:`c - C` lies on the arc, else an end point.

All tests accept a length tolerance (touching the boundary is inside). Polygons are stored
counter-clockwise with outward unit normals :math:`n_k` and offsets :math:`b_k`.

For the critical levels of minimum-threat navigation, :meth:`ConvexRegion.edge_closest_points`
gives, for every point and every edge, the closest point of that edge (clamped to the edge) --
the local minima of the distance from a point to :math:`\partial M` are among them -- and
:func:`restrict_to_region` removes from a tangent graph every edge whose piece leaves the region.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_array

from mobopt.geometry.distances import in_arc as _in_arc
from mobopt.geometry.primitives import EPS

__all__ = ["ConvexRegion", "restrict_to_region", "convexity_defect"]


def convexity_defect(points) -> str | None:
    """Why ``points`` is not the vertex list of a strictly convex polygon (None when it is).

    Accepts either orientation; consecutive duplicate points and collinear vertices are refused
    (a vertex must turn), as is a polygon that winds more than once.
    """
    P = np.asarray(points, dtype=float)
    if P.ndim != 2 or P.shape[1] != 2:
        return "expected a list of [x, y] points"
    if len(P) < 3:
        return f"a polygon needs at least 3 vertices, got {len(P)}"
    if not np.all(np.isfinite(P)):
        return "vertices must be finite numbers"
    E = np.roll(P, -1, axis=0) - P
    scale = max(1.0, float(np.abs(P).max()))
    if np.any(np.hypot(E[:, 0], E[:, 1]) <= EPS * scale):
        k = int(np.flatnonzero(np.hypot(E[:, 0], E[:, 1]) <= EPS * scale)[0])
        return f"vertices {k} and {(k + 1) % len(P)} coincide"
    cr = E[:, 0] * np.roll(E, -1, axis=0)[:, 1] - E[:, 1] * np.roll(E, -1, axis=0)[:, 0]
    tol = EPS * scale * scale
    if np.all(cr > tol) or np.all(cr < -tol):
        turn = np.sum(np.arctan2(cr, np.einsum("ij,ij->i", E, np.roll(E, -1, axis=0))))
        if abs(abs(turn) - 2 * math.pi) > 1e-6:
            return "the polygon winds around more than once (self-intersecting)"
        return None
    bad = int(np.flatnonzero(np.abs(cr) <= tol)[0]) if np.any(np.abs(cr) <= tol) else None
    if bad is not None and (np.all(cr >= -tol) or np.all(cr <= tol)):
        return f"vertex {(bad + 1) % len(P)} is collinear with its neighbours"
    return "the polygon is not convex (its vertices turn both ways)"


@dataclass(frozen=True, eq=False)
class ConvexRegion:
    r"""A closed convex region: ``kind`` is ``"rectangle"``, ``"polygon"`` or ``"circle"``.

    Build with :meth:`rectangle`, :meth:`polygon` or :meth:`circle`. ``vertices`` (counter-
    clockwise), ``normals`` and ``offsets`` are set for rectangles and polygons; ``center`` and
    ``radius`` for disks.
    """

    kind: str
    vertices: np.ndarray | None = None
    normals: np.ndarray | None = None
    offsets: np.ndarray | None = None
    center: tuple[float, float] | None = None
    radius: float | None = None

    # ------------------------------------------------------------------ constructors
    @classmethod
    def rectangle(cls, x_min: float, y_min: float, x_max: float, y_max: float) -> ConvexRegion:
        if not (x_max > x_min and y_max > y_min):
            raise ValueError(
                f"a rectangle needs x_min < x_max and y_min < y_max, got "
                f"[{x_min}, {y_min}, {x_max}, {y_max}]"
            )
        V = [(x_min, y_min), (x_max, y_min), (x_max, y_max), (x_min, y_max)]
        return cls._from_vertices("rectangle", V)

    @classmethod
    def polygon(cls, points: Sequence[Sequence[float]]) -> ConvexRegion:
        why = convexity_defect(points)
        if why is not None:
            raise ValueError(why)
        return cls._from_vertices("polygon", points)

    @classmethod
    def circle(cls, x: float, y: float, r: float) -> ConvexRegion:
        if not (math.isfinite(r) and r > 0):
            raise ValueError(f"the radius must be > 0, got {r!r}")
        return cls("circle", center=(float(x), float(y)), radius=float(r))

    @classmethod
    def _from_vertices(cls, kind, points):
        V = np.asarray(points, dtype=float).reshape(-1, 2)
        area2 = float(np.sum(V[:, 0] * np.roll(V[:, 1], -1) - np.roll(V[:, 0], -1) * V[:, 1]))
        if area2 < 0:
            V = V[::-1].copy()
        E = np.roll(V, -1, axis=0) - V
        L = np.hypot(E[:, 0], E[:, 1])
        N = np.stack([E[:, 1] / L, -E[:, 0] / L], axis=1)  # outward for a counter-clockwise polygon
        b = np.einsum("ij,ij->i", N, V)
        for a in (V, N, b):
            a.setflags(write=False)
        return cls(kind, vertices=V, normals=N, offsets=b)

    # ------------------------------------------------------------------ basic facts
    @property
    def is_polygon(self) -> bool:
        return self.vertices is not None

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(x_min, y_min, x_max, y_max)``."""
        if self.is_polygon:
            lo, hi = self.vertices.min(axis=0), self.vertices.max(axis=0)
            return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])
        cx, cy = self.center
        r = self.radius
        return cx - r, cy - r, cx + r, cy + r

    @property
    def scale(self) -> float:
        """Largest absolute coordinate (at least 1), for default tolerances."""
        return max(1.0, *map(abs, self.bounds))

    @property
    def n_edges(self) -> int:
        """Polygon edges (a disk counts as one boundary piece)."""
        return len(self.vertices) if self.is_polygon else 1

    def _tol(self, tol):
        return 1e3 * EPS * self.scale if tol is None else float(tol)

    def signed_distance(self, points) -> np.ndarray:
        r"""Signed distance to :math:`\partial M` (negative inside, exact for inside points and
        for the disk; outside a polygon the largest edge violation, a lower bound)."""
        P = np.asarray(points, dtype=float).reshape(-1, 2)
        if self.is_polygon:
            return (P @ self.normals.T - self.offsets[None, :]).max(axis=1)
        return np.hypot(P[:, 0] - self.center[0], P[:, 1] - self.center[1]) - self.radius

    def contains(self, points, tol: float | None = None) -> np.ndarray:
        """Whether each point lies in the closed region (within ``tol``)."""
        return self.signed_distance(points) <= self._tol(tol)

    # ------------------------------------------------------------------ boundary
    def edge_closest_points(self, points) -> tuple[np.ndarray, np.ndarray]:
        r"""For every point and boundary piece, the closest point of that piece and its distance.

        Returns ``(Q, d)`` with shapes ``(n, K, 2)`` and ``(n, K)``: for a polygon ``K`` edges and
        the foot point clamped to each edge; for a disk ``K = 1`` and the nearest boundary point
        :math:`C + \rho\,(p - C)/|p - C|` (any boundary point when :math:`p = C`). Every local
        minimum of the distance from ``p`` to :math:`\partial M` is one of these points.
        """
        P = np.asarray(points, dtype=float).reshape(-1, 2)
        if self.is_polygon:
            A = self.vertices
            B = np.roll(A, -1, axis=0)
            AB = B - A
            l2 = np.einsum("ij,ij->i", AB, AB)
            t = np.einsum("nkj,kj->nk", P[:, None, :] - A[None], AB) / l2[None]
            t = np.clip(t, 0.0, 1.0)
            Q = A[None] + t[..., None] * AB[None]
        else:
            C = np.asarray(self.center)
            D = P - C
            n = np.hypot(D[:, 0], D[:, 1])
            U = np.where(n[:, None] > 0, D / np.where(n > 0, n, 1.0)[:, None], np.array([1.0, 0.0]))
            Q = (C + self.radius * U)[:, None, :]
        d = np.hypot(Q[..., 0] - P[:, None, 0], Q[..., 1] - P[:, None, 1])
        return Q, d

    def nearest_boundary_point(self, points) -> tuple[np.ndarray, np.ndarray]:
        """The single nearest point of :math:`\\partial M` to each point and its distance."""
        Q, d = self.edge_closest_points(points)
        k = np.argmin(d, axis=1)
        idx = np.arange(len(d))
        return Q[idx, k], d[idx, k]

    # ------------------------------------------------------------------ pieces inside
    def segments_inside(self, a, b, tol: float | None = None) -> np.ndarray:
        """Whether each segment ``[a, b]`` lies in the region (both end points, by convexity)."""
        return self.contains(a, tol) & self.contains(b, tol)

    def arcs_inside(self, c, r, a0, sw, tol: float | None = None) -> np.ndarray:
        r"""Whether each arc (centre ``c``, radius ``r``, start angle ``a0``, signed sweep ``sw``)
        lies in the region (closed forms of the module docstring)."""
        t = self._tol(tol)
        c = np.asarray(c, dtype=float).reshape(-1, 2)
        r = np.asarray(r, dtype=float).reshape(-1)
        a0 = np.asarray(a0, dtype=float).reshape(-1)
        sw = np.asarray(sw, dtype=float).reshape(-1)
        ends = [c + r[:, None] * np.stack([np.cos(a), np.sin(a)], axis=1) for a in (a0, a0 + sw)]
        if self.is_polygon:
            ang = np.arctan2(self.normals[:, 1], self.normals[:, 0])  # (K,)
            top = c @ self.normals.T + r[:, None]  # (n, K)
            e = np.maximum(ends[0] @ self.normals.T, ends[1] @ self.normals.T)
            on = _in_arc(ang[None, :], a0[:, None], sw[:, None])
            m = np.where(on, top, e)
            return np.all(m <= self.offsets[None, :] + t, axis=1)
        C = np.asarray(self.center)
        D = c - C
        dc = np.hypot(D[:, 0], D[:, 1])
        phi = np.arctan2(D[:, 1], D[:, 0])
        far_in = (dc == 0) | _in_arc(phi, a0, sw)
        e = np.maximum(np.hypot(*(ends[0] - C).T), np.hypot(*(ends[1] - C).T))
        m = np.where(far_in, dc + r, e)
        return m <= self.radius + t

    def clip_segment(self, a, b, tol: float = 0.0):
        """The part of segment ``[a, b]`` inside the region, as ``(p, q)``, or None if empty."""
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        d = b - a
        lo, hi = 0.0, 1.0
        if self.is_polygon:
            for n, off in zip(self.normals, self.offsets):
                num = off + tol - n @ a
                den = n @ d
                if abs(den) < 1e-300:
                    if num < 0:
                        return None
                    continue
                tt = num / den
                if den > 0:
                    hi = min(hi, tt)
                else:
                    lo = max(lo, tt)
                if lo > hi:
                    return None
        else:
            C = np.asarray(self.center)
            w = a - C
            A = d @ d
            B = 2 * w @ d
            Cc = w @ w - (self.radius + tol) ** 2
            if A == 0:
                return (a, b) if Cc <= 0 else None
            disc = B * B - 4 * A * Cc
            if disc < 0:
                return None
            s = math.sqrt(disc)
            lo = max(lo, (-B - s) / (2 * A))
            hi = min(hi, (-B + s) / (2 * A))
            if lo > hi:
                return None
        return a + lo * d, a + hi * d


def restrict_to_region(
    graph, region: ConvexRegion, tol: float | None = None, min_arc_radius: float | None = None
):
    """A copy of a :class:`~mobopt.geometry.tangent_graph.TangentGraph` without the edges whose
    piece (tangent segment or arc) leaves ``region``.

    Segments are tested by their end points, arcs by :meth:`ConvexRegion.arcs_inside`; the
    tolerance defaults to the graph's own length tolerance times 10. With ``min_arc_radius``,
    arcs of non-zero sweep on circles smaller than it are dropped too (a curvature bound). Nodes
    are kept (an isolated node is harmless for Dijkstra).
    """
    t = 10 * graph.tol if tol is None else float(tol)
    eu, ev = graph._edge_u, graph._edge_v
    if eu is None or len(eu) == 0:
        return graph
    kind = graph._edge_kind
    A, B = graph._edge_a, graph._edge_b
    keep = np.ones(len(eu), dtype=bool)
    seg = kind == 0
    if seg.any():
        keep[seg] = region.segments_inside(A[seg], B[seg], t)
    arc = ~seg
    if arc.any():
        e = graph.node_element[eu[arc]]
        ok = region.arcs_inside(graph.centers[e], graph.radii[e], A[arc, 0], A[arc, 1], t)
        if min_arc_radius is not None:
            ok &= (graph.radii[e] >= float(min_arc_radius) - graph.tol) | (
                np.abs(A[arc, 1]) * graph.radii[e] <= graph.tol
            )
        keep[arc] = ok
    # the CSR data are in edge order (edges sorted by (u, v))
    w = graph.matrix.data if graph.matrix.nnz == len(eu) else graph.matrix[eu, ev]
    w = np.asarray(w).reshape(-1)
    sel = np.flatnonzero(keep)
    mat = csr_array((w[sel], (eu[sel], ev[sel])), shape=graph.matrix.shape)
    return dataclasses.replace(
        graph,
        matrix=mat,
        _edge_u=eu[sel],
        _edge_v=ev[sel],
        _edge_kind=kind[sel],
        _edge_a=A[sel],
        _edge_b=B[sel],
    )
