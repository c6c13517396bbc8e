r"""Directed common tangents between circles, points and rounded polygons (closed forms).

Let circle :math:`i` have centre :math:`c_i`, radius :math:`r_i \ge 0` and be travelled in
direction :math:`s_i \in \{+1, -1\}`. A *directed common tangent* leaves circle 1 at
:math:`P_1` and arrives on circle 2 at :math:`P_2` with one heading :math:`u` (a unit vector) that
equals the travel heading of circle 1 at :math:`P_1` and of circle 2 at :math:`P_2`; a path can
then ride circle 1, take the segment and ride circle 2 without a kink.

With :math:`n(v) = (-v_y, v_x)` (turn by :math:`+90^\circ`), :math:`D = c_2 - c_1`,
:math:`d = |D|` and :math:`k = s_2 r_2 - s_1 r_1`:

.. math::
    L &= \sqrt{d^2 - k^2} \quad (\text{exists iff } d \ge |k|,\ d > 0),\\
    u &= \frac{L\,D - k\,n(D)}{d^2}, \qquad
    P_1 = c_1 - s_1 r_1\,n(u), \qquad P_2 = P_1 + L\,u .

*Derivation / sign check.* On a circle travelled in direction :math:`s` the velocity at the
point with unit radius vector :math:`\rho` is :math:`s\,n(\rho)`. At :math:`P_1`,
:math:`\rho_1 = -s_1 n(u)`, so the velocity is :math:`s_1 n(-s_1 n(u)) = -n(n(u)) = u`. The end
point must satisfy :math:`P_2 - c_2 = -s_2 r_2 n(u)`, i.e. :math:`D = L u + k\, n(u)`; with the
:math:`u` above, :math:`n(u) = (L\,n(D) + k D)/d^2` and :math:`L u + k n(u) = (L^2+k^2) D/d^2 = D`,
and :math:`|u| = 1`. So the formula's signs are right as printed: the heading :math:`u` is the
travel heading of both circles at their tangent points. :math:`s_1 = s_2` with equal radii
gives an *outer* tangent (:math:`k = 0`, :math:`L = d`), :math:`s_1 \ne s_2` an *inner* one
(:math:`L = \sqrt{d^2 - (r_1 + r_2)^2}`), which exists only if the disks do not overlap.

A point is a circle of radius 0: its direction is irrelevant (:math:`s r = 0`).

Rounded polygons (:class:`~mobopt.geometry.polygons.RoundedPolygon`): a tangent to the grown
region :math:`P_d` is a tangent to one of its corner circles :math:`(v_i, d)` whose line
*supports* :math:`P_d`: every vertex :math:`w` lies on the corner circle's side at distance
:math:`\ge d`. If the path arrives on corner :math:`i` travelling in direction :math:`s'`, the
centre :math:`v_i` lies at signed left-offset :math:`s' d` from the line, and support reads

.. math:: s'\, n(u)\cdot(w - P) \ge d - \mathrm{tol} \quad \forall w,

with :math:`P` any point of the line. For :math:`d = 0` the "direction" :math:`s'` only names
the side of the line the polygon lies on (+1: left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from mobopt.geometry.polygons import RoundedPolygon
from mobopt.geometry.primitives import Point, Pose, as_point, length_tol, wrap_angle
from mobopt.geometry.segments import Line

__all__ = [
    "Tangent",
    "circle_tangent",
    "point_circle_tangent",
    "circle_point_tangent",
    "point_point_tangent",
    "pose_circles",
    "all_circle_tangents",
    "DIRECTION_PAIRS",
    "TangentMatrix",
    "tangent_matrix",
    "supports_polygon",
    "circle_polygon_tangents",
    "polygon_circle_tangents",
    "polygon_polygon_tangents",
]

#: The four direction combinations (s1, s2), in the order of :func:`tangent_matrix`'s first axis.
DIRECTION_PAIRS: tuple[tuple[int, int], ...] = ((1, 1), (1, -1), (-1, 1), (-1, -1))


@dataclass(frozen=True)
class Tangent:
    r"""A directed tangent segment from ``start`` (on circle 1) to ``end`` (on circle 2).

    Attributes
    ----------
    start, end : (float, float)
        Tangent points :math:`P_1`, :math:`P_2`.
    length : float
        :math:`L = |P_2 - P_1|`.
    heading : float
        Angle of :math:`u` in :math:`[0, 2\pi)` (the heading along the whole segment).
    """

    start: Point
    end: Point
    length: float
    heading: float

    @property
    def line(self) -> Line:
        r"""The tangent as a :class:`~mobopt.geometry.segments.Line` piece."""
        return Line(self.start, self.end)


def _check_s(s, name="s"):
    if s not in (1, -1):
        raise ValueError(f"direction {name} must be +1 or -1, got {s!r}")


def circle_tangent(c1, r1, s1, c2, r2, s2, tol: float | None = None) -> Tangent | None:
    r"""Directed common tangent from circle 1 (direction ``s1``) to circle 2 (direction ``s2``).

    .. math::
        D = c_2 - c_1,\ d = |D|,\ k = s_2 r_2 - s_1 r_1,\ L = \sqrt{d^2 - k^2},\\
        u = (L D - k\,n(D))/d^2,\ P_1 = c_1 - s_1 r_1 n(u),\ P_2 = P_1 + L u .

    The signs were checked (see the module docstring): :math:`u` is the travel heading of circle
    :math:`i` at :math:`P_i` in direction :math:`s_i`, for both circles.

    Parameters
    ----------
    c1, c2 : (float, float)
        Centres.
    r1, r2 : float
        Radii, :math:`\ge 0` (0: a point, whose direction is then irrelevant).
    s1, s2 : {+1, -1}
        Travel directions (+1 counter-clockwise).
    tol : float, optional
        Length tolerance for the existence test :math:`d \ge |k| - \mathrm{tol}` (touching
        circles give :math:`L = 0`); default ``EPS * scale``.

    Returns
    -------
    Tangent or None
        None when :math:`d \le \mathrm{tol}` (concentric) or :math:`d < |k| - \mathrm{tol}`.
    """
    _check_s(s1, "s1")
    _check_s(s2, "s2")
    c1 = np.array(as_point(c1))
    c2 = np.array(as_point(c2))
    r1, r2 = float(r1), float(r2)
    if r1 < 0 or r2 < 0:
        raise ValueError(f"radii must be >= 0, got {r1}, {r2}")
    t = length_tol(tol, c1, c2, r1, r2)
    D = c2 - c1
    d2 = float(D @ D)
    d = math.sqrt(d2)
    k = s2 * r2 - s1 * r1
    if d <= t or d < abs(k) - t:
        return None
    L = math.sqrt(max(d2 - k * k, 0.0))
    nD = np.array([-D[1], D[0]])
    u = (L * D - k * nD) / d2
    u = u / math.hypot(u[0], u[1])
    nu = np.array([-u[1], u[0]])
    p1 = c1 - s1 * r1 * nu
    p2 = p1 + L * u
    return Tangent(
        (float(p1[0]), float(p1[1])),
        (float(p2[0]), float(p2[1])),
        L,
        wrap_angle(math.atan2(u[1], u[0])),
    )


def point_circle_tangent(p, c, r, s, tol: float | None = None) -> Tangent | None:
    r"""Tangent from a point ``p`` onto circle ``(c, r)`` arriving in direction ``s``.

    Length :math:`\sqrt{|c - p|^2 - r^2}`; None if ``p`` is strictly inside the circle.
    """
    return circle_tangent(p, 0.0, 1, c, r, s, tol=tol)


def circle_point_tangent(c, r, s, p, tol: float | None = None) -> Tangent | None:
    r"""Tangent leaving circle ``(c, r)`` travelled in direction ``s`` towards the point ``p``."""
    return circle_tangent(c, r, s, p, 0.0, 1, tol=tol)


def point_point_tangent(p, q, tol: float | None = None) -> Tangent | None:
    r"""The segment from ``p`` to ``q`` as a :class:`Tangent` (None if the points coincide)."""
    return circle_tangent(p, 0.0, 1, q, 0.0, 1, tol=tol)


def pose_circles(pose: Pose, r: float) -> tuple[tuple[Point, int], tuple[Point, int]]:
    r"""The two turning circles of a pose: ``((c_left, +1), (c_right, -1))``.

    With heading :math:`\psi` and :math:`n = (-\sin\psi, \cos\psi)`:
    :math:`c_{\mathrm{left}} = p + r n` (travelled counter-clockwise) and
    :math:`c_{\mathrm{right}} = p - r n` (clockwise). On either, the pose's point has travel
    heading :math:`\psi`.
    """
    r = float(r)
    if not r > 0:
        raise ValueError(f"turning radius must be > 0, got {r!r}")
    x, y = float(pose.x), float(pose.y)
    nx, ny = -math.sin(pose.heading), math.cos(pose.heading)
    return ((x + r * nx, y + r * ny), 1), ((x - r * nx, y - r * ny), -1)


def all_circle_tangents(c1, r1, c2, r2, tol: float | None = None) -> dict[tuple[int, int], Tangent]:
    r"""The (up to) four directed tangents ``{(s1, s2): Tangent}`` from circle 1 to circle 2.

    Keys whose tangent does not exist are absent. For a point (radius 0) the two values of its
    direction give the same segment; both keys are reported.
    """
    out = {}
    for s1, s2 in DIRECTION_PAIRS:
        t = circle_tangent(c1, r1, s1, c2, r2, s2, tol=tol)
        if t is not None:
            out[(s1, s2)] = t
    return out


class TangentMatrix(NamedTuple):
    r"""All directed tangents of a set of circles, as arrays (NaN where none exists).

    Axis 0 runs over :data:`DIRECTION_PAIRS` ``(s1, s2)``; axes 1, 2 over ordered pairs
    ``(i, j)``: the tangent leaves circle ``i`` in direction ``s1`` and arrives on ``j`` in ``s2``.

    Attributes
    ----------
    length : ndarray, shape (4, n, n)
    start : ndarray, shape (4, n, n, 2)
        Tangent point on circle ``i``.
    end : ndarray, shape (4, n, n, 2)
        Tangent point on circle ``j``.
    heading : ndarray, shape (4, n, n)
        Heading in :math:`[0, 2\pi)`.
    """

    length: np.ndarray
    start: np.ndarray
    end: np.ndarray
    heading: np.ndarray


def tangent_matrix(centers, radii, tol: float | None = None) -> TangentMatrix:
    r"""Vectorised :func:`circle_tangent` for all ordered pairs and the four direction pairs.

    Same closed form, evaluated with numpy on :math:`(4, n, n)` arrays; the diagonal and pairs
    with :math:`d < |k|` (or :math:`d \le \mathrm{tol}`) are NaN.

    Parameters
    ----------
    centers : array_like, shape (n, 2)
    radii : array_like, shape (n,)
        :math:`\ge 0`.
    tol : float, optional
        As in :func:`circle_tangent`.
    """
    c = np.asarray(centers, dtype=float).reshape(-1, 2)
    r = np.asarray(radii, dtype=float).reshape(-1)
    if r.shape[0] != c.shape[0]:
        raise ValueError(f"{c.shape[0]} centres but {r.shape[0]} radii")
    if np.any(r < 0):
        raise ValueError("radii must be >= 0")
    t = length_tol(tol, c, r)
    s = np.array(DIRECTION_PAIRS, dtype=float)  # (4, 2)
    s1 = s[:, 0][:, None, None]
    s2 = s[:, 1][:, None, None]
    D = c[None, :, :] - c[:, None, :]  # D[i, j] = c_j - c_i, shape (n, n, 2)
    d2 = np.einsum("ijk,ijk->ij", D, D)
    d = np.sqrt(d2)
    k = s2 * r[None, None, :] - s1 * r[None, :, None]  # (4, n, n)
    ok = (d[None] > t) & (d[None] >= np.abs(k) - t)
    with np.errstate(invalid="ignore", divide="ignore"):
        L = np.sqrt(np.maximum(d2[None] - k * k, 0.0))
        nD = np.stack([-D[..., 1], D[..., 0]], axis=-1)
        u = (L[..., None] * D[None] - k[..., None] * nD[None]) / d2[None, :, :, None]
        u = u / np.linalg.norm(u, axis=-1, keepdims=True)
        nu = np.stack([-u[..., 1], u[..., 0]], axis=-1)
        p1 = c[None, :, None, :] - (s1 * r[None, :, None])[..., None] * nu
        p2 = p1 + L[..., None] * u
        head = np.mod(np.arctan2(u[..., 1], u[..., 0]), 2 * math.pi)
    head = np.where(head >= 2 * math.pi, 0.0, head)
    L = np.where(ok, L, np.nan)
    p1 = np.where(ok[..., None], p1, np.nan)
    p2 = np.where(ok[..., None], p2, np.nan)
    head = np.where(ok, head, np.nan)
    return TangentMatrix(L, p1, p2, head)


# ----------------------------------------------------------------------------------------------
# rounded polygons


def supports_polygon(
    tangent: Tangent, poly: RoundedPolygon, side: int, tol: float | None = None
) -> bool:
    r"""Whether the tangent's line supports ``poly`` with the polygon on ``side`` (+1 left, -1 right).

    .. math:: \mathrm{side}\cdot n(u)\cdot(w - P_1) \ge d - \mathrm{tol}\quad\text{for every vertex } w.
    """
    _check_s(side, "side")
    t = length_tol(tol, poly.scale, tangent.start, tangent.end)
    u = np.array([math.cos(tangent.heading), math.sin(tangent.heading)])
    nu = np.array([-u[1], u[0]])
    off = side * ((poly.vertices - np.asarray(tangent.start)) @ nu)
    return bool(np.all(off >= poly.offset - t))


def _corner_dirs(poly):
    return (1, -1)


def circle_polygon_tangents(
    c, r, s, poly: RoundedPolygon, tol: float | None = None
) -> list[tuple[int, int, Tangent]]:
    r"""Tangents from circle ``(c, r)`` travelled in ``s`` onto the rounded polygon ``poly``.

    Returns ``[(corner index i, direction s' on corner circle i, Tangent), ...]``: every
    :func:`circle_tangent` from the circle to a corner circle :math:`(v_i, d)` whose line supports
    the grown polygon with the polygon on the :math:`s'` side (so the path can continue along
    :math:`\partial P_d` in direction :math:`s'`). Generically at most one corner per
    :math:`s'`; a point (``r = 0``) ignores ``s``.
    """
    return _supporting_tangents(
        poly, lambda v, d, sp: circle_tangent(c, r, s, v, d, sp, tol=tol), tol
    )


def polygon_circle_tangents(
    poly: RoundedPolygon, c, r, s, tol: float | None = None
) -> list[tuple[int, int, Tangent]]:
    r"""Tangents leaving the rounded polygon (corner ``i``, direction ``s'``) onto circle ``(c, r, s)``.

    The reverse of :func:`circle_polygon_tangents`: ``[(i, s', Tangent), ...]`` with the line
    supporting the polygon on the :math:`s'` side.
    """
    return _supporting_tangents(
        poly, lambda v, d, sp: circle_tangent(v, d, sp, c, r, s, tol=tol), tol
    )


def _supporting_tangents(poly, tangent_to_corner, tol):
    """``[(i, s', Tangent)]`` over the corner circles ``i`` and directions ``s'`` whose tangent (made
    by ``tangent_to_corner(vertex, offset, s')``) supports the polygon on the ``s'`` side."""
    out = []
    for i, (v, d) in enumerate(poly.corner_circles()):
        for sp in _corner_dirs(poly):
            tg = tangent_to_corner(v, d, sp)
            if tg is not None and supports_polygon(tg, poly, sp, tol=tol):
                out.append((i, sp, tg))
    return _dedupe_point(out, poly)


def _dedupe_point(out, poly):
    # with offset 0 both "directions" give the same segment; keep the one whose side is supported
    # (supports_polygon already filters), and never report a segment twice
    if poly.offset > 0:
        return out
    seen, res = set(), []
    for i, sp, tg in out:
        key = (i, round(tg.heading, 12), round(tg.length, 12))
        if key not in seen:
            seen.add(key)
            res.append((i, sp, tg))
    return res


def polygon_polygon_tangents(
    p1: RoundedPolygon, p2: RoundedPolygon, tol: float | None = None
) -> list[tuple[int, int, int, int, Tangent]]:
    r"""Tangents from rounded polygon ``p1`` to ``p2`` supporting both.

    Returns ``[(i, s1, j, s2, Tangent), ...]``: from corner ``i`` of ``p1`` (direction ``s1``) to
    corner ``j`` of ``p2`` (direction ``s2``). For disjoint polygons these are the four common
    support lines (outer and inner), each in its heading-consistent direction.
    """
    out = []
    for i, (v, d) in enumerate(p1.corner_circles()):
        for j, (w, e) in enumerate(p2.corner_circles()):
            for sa, sb in DIRECTION_PAIRS:
                tg = circle_tangent(v, d, sa, w, e, sb, tol=tol)
                if tg is None:
                    continue
                if supports_polygon(tg, p1, sa, tol=tol) and supports_polygon(tg, p2, sb, tol=tol):
                    out.append((i, sa, j, sb, tg))
    if p1.offset == 0 or p2.offset == 0:
        seen, res = set(), []
        for rec in out:
            key = (rec[0], rec[2], round(rec[4].heading, 12))
            if key not in seen:
                seen.add(key)
                res.append(rec)
        out = res
    return out
