r"""Convex polygonal obstacles grown by a safety distance: :class:`RoundedPolygon`.

An obstacle is a convex polygon :math:`P` with vertices :math:`v_0, \dots, v_{m-1}` in
counter-clockwise order, grown by a safety distance :math:`d \ge 0`:

.. math:: P_d = P \oplus B(0, d) = \{x : \operatorname{dist}(x, P) \le d\}.

Its boundary consists of the edges of :math:`P` pushed outwards by :math:`d` (along the outward
unit normal :math:`\nu_i` of edge :math:`v_i v_{i+1}`) and arcs of radius :math:`d` around each
vertex (the *corner circles*), spanning the exterior angle between :math:`\nu_{i-1}` and
:math:`\nu_i`. Every grown edge is the common outer tangent of two consecutive corner circles
travelled counter-clockwise, so a path hugging :math:`\partial P_d` is made of the same pieces
(tangents and arcs) as any other path of the tangent graph.

With the edge functions :math:`f_i(x) = \nu_i\cdot(x - v_i)` the signed distance to :math:`P` is

.. math:: \operatorname{sd}_P(x) = \begin{cases} \max_i f_i(x) & x \in P \ (\text{all } f_i \le 0)\\
          \min_i \operatorname{dist}(x, [v_i, v_{i+1}]) & \text{otherwise,}\end{cases}

and the signed distance to the grown region is :math:`\operatorname{sd}_P(x) - d`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mobopt.geometry.distances import point_segment_distances
from mobopt.geometry.primitives import EPS, TWO_PI, Point, length_tol

__all__ = ["RoundedPolygon"]


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


@dataclass(frozen=True, eq=False)
class RoundedPolygon:
    r"""A convex polygon (CCW vertices) grown by ``offset`` (Minkowski sum with a disk).

    Parameters
    ----------
    vertices : array_like, shape (m, 2), m >= 3
        Counter-clockwise, strictly convex (no three consecutive vertices collinear), no
        repeated points, simple (total turning exactly :math:`2\pi`).
    offset : float
        Safety distance :math:`d \ge 0`. With :math:`d = 0` the corner circles are points.

    Raises
    ------
    ValueError
        Naming the problem: too few vertices, non-finite values, a repeated point, collinear or
        reflex vertex (non-convex), clockwise orientation, self-intersection, negative offset.

    Attributes
    ----------
    vertices : numpy.ndarray, shape (m, 2), read-only
    offset : float
    normals : numpy.ndarray, shape (m, 2)
        Outward unit normal :math:`\nu_i` of edge :math:`v_i \to v_{i+1}`.
    """

    vertices: np.ndarray
    offset: float = 0.0
    normals: np.ndarray = field(init=False, repr=False)
    _b: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        v = np.array(self.vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2:
            raise ValueError(f"RoundedPolygon vertices must have shape (m, 2), got {v.shape}")
        m = v.shape[0]
        if m < 3:
            raise ValueError(f"RoundedPolygon needs at least 3 vertices, got {m}")
        if not np.all(np.isfinite(v)):
            raise ValueError("RoundedPolygon vertices must be finite")
        off = float(self.offset)
        if not (math.isfinite(off) and off >= 0):
            raise ValueError(f"RoundedPolygon offset must be finite and >= 0, got {self.offset!r}")
        scale = max(1.0, float(np.abs(v).max()), off)
        tol = EPS * scale
        for i in range(m):
            for j in range(i + 1, m):
                if np.hypot(*(v[i] - v[j])) <= tol:
                    raise ValueError(
                        f"RoundedPolygon has a repeated point: vertices {i} and {j} coincide"
                    )
        e = np.roll(v, -1, axis=0) - v  # edge i: v_i -> v_{i+1}
        cr = _cross(e, np.roll(e, -1, axis=0))  # turn at vertex i+1
        lens = np.hypot(e[:, 0], e[:, 1])
        sin_turn = cr / (lens * np.roll(lens, -1))
        if np.all(sin_turn < 0):
            raise ValueError(
                "RoundedPolygon vertices are in clockwise order; give them counter-clockwise"
            )
        for i in range(m):
            if abs(sin_turn[i]) <= EPS:
                raise ValueError(
                    f"RoundedPolygon vertex {(i + 1) % m} is collinear with its neighbours"
                )
            if sin_turn[i] < 0:
                raise ValueError(
                    f"RoundedPolygon is not convex: reflex turn at vertex {(i + 1) % m}"
                )
        ang = np.arctan2(cr, np.sum(e * np.roll(e, -1, axis=0), axis=1))
        if abs(ang.sum() - TWO_PI) > 1e-6:
            raise ValueError(
                "RoundedPolygon is self-intersecting (its boundary winds more than once)"
            )
        v.setflags(write=False)
        nrm = np.stack([e[:, 1], -e[:, 0]], axis=1) / lens[:, None]
        nrm.setflags(write=False)
        b = np.sum(nrm * v, axis=1)
        b.setflags(write=False)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "offset", off)
        object.__setattr__(self, "normals", nrm)
        object.__setattr__(self, "_b", b)

    def __repr__(self):
        return f"RoundedPolygon(vertices={self.vertices.tolist()}, offset={self.offset})"

    @property
    def n_vertices(self) -> int:
        return int(self.vertices.shape[0])

    @property
    def scale(self) -> float:
        r"""Size used for default tolerances: :math:`\max(1, \max|v|, d)`."""
        return max(1.0, float(np.abs(self.vertices).max()), self.offset)

    def corner_circles(self) -> list[tuple[Point, float]]:
        r"""The corner circles ``[(v_i, d), ...]`` (centres = vertices, radius = offset)."""
        return [((float(x), float(y)), self.offset) for x, y in self.vertices]

    def edges(self) -> list[tuple[Point, Point]]:
        r"""The polygon's own edges :math:`(v_i, v_{i+1})` (not pushed out)."""
        v = self.vertices
        m = len(v)
        return [(tuple(v[i]), tuple(v[(i + 1) % m])) for i in range(m)]

    def grown_edges(self) -> list[tuple[Point, Point]]:
        r"""The straight parts of :math:`\partial P_d`: :math:`(v_i + d\nu_i,\; v_{i+1} + d\nu_i)`."""
        v, n, d = self.vertices, self.normals, self.offset
        m = len(v)
        return [(tuple(v[i] + d * n[i]), tuple(v[(i + 1) % m] + d * n[i])) for i in range(m)]

    def edge_values(self, points) -> np.ndarray:
        r""":math:`f_i(x) = \nu_i\cdot x - \nu_i\cdot v_i` for points of shape ``(..., 2)``: shape ``(..., m)``."""
        p = np.asarray(points, dtype=float)
        return p @ self.normals.T - self._b

    def polygon_signed_distance(self, points):
        r"""Signed distance :math:`\operatorname{sd}_P` to the *un-grown* polygon (negative inside)."""
        p = np.asarray(points, dtype=float)
        f = self.edge_values(p)
        inside_val = f.max(axis=-1)
        v = self.vertices
        w = np.roll(v, -1, axis=0)
        dist = point_segment_distances(p[..., None, :], v, w).min(axis=-1)
        out = np.where(inside_val <= 0, inside_val, dist)
        if np.ndim(out) == 0:
            return float(out)
        return out

    def distance(self, points):
        r"""Signed distance to the grown region :math:`P_d`: :math:`\operatorname{sd}_P(x) - d`.

        Negative inside :math:`P_d`, zero on its boundary, positive outside (the Euclidean
        distance to :math:`P_d` there). Use ``max(0, .)`` for the unsigned distance.
        Broadcasts over points of shape ``(..., 2)``.
        """
        out = np.asarray(self.polygon_signed_distance(points)) - self.offset
        if np.ndim(out) == 0:
            return float(out)
        return out

    def contains(self, point, strict: bool = True, tol: float | None = None):
        r"""Whether ``point`` lies in the grown region.

        ``strict=True``: in the open region, beyond the tolerance,
        :math:`\operatorname{sd}_P(x) - d < -\mathrm{tol}` (a boundary point is *not* contained).
        ``strict=False``: in the closed region, :math:`\operatorname{sd}_P(x) - d \le \mathrm{tol}`.
        ``tol`` defaults to ``EPS * scale``.
        """
        t = length_tol(tol, self.scale)
        dist = np.asarray(self.distance(point))
        out = dist < -t if strict else dist <= t
        if np.ndim(out) == 0:
            return bool(out)
        return out
