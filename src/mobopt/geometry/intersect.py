r"""Exact distances and "does this piece enter that region" tests (closed forms).

Every test asks whether a path piece (segment or arc) enters an **open** region *beyond a
tolerance*: a disk :math:`\{x : |x - c| < r\}` or a grown polygon
:math:`\{x : \operatorname{sd}_P(x) < d\}`. The piece *hits* the region when

.. math:: \min_{x \in \text{piece}} \bigl(\operatorname{dist}(x) - \rho\bigr) < -\mathrm{tol},

so a tangent that touches a circle (distance exactly :math:`r` up to rounding) is **not** an
intersection. ``tol`` defaults to ``EPS * scale`` (:func:`~mobopt.geometry.primitives.length_tol`).

Distances, all exact:

* point–segment: project :math:`t = \operatorname{clip}\bigl((p-a)\cdot(b-a)/|b-a|^2, 0, 1\bigr)`,
  distance :math:`|p - a - t(b-a)|`;
* point–arc: with :math:`\rho = |p - c|` and :math:`\varphi` the polar angle of :math:`p`, the
  distance to the circle point at angle :math:`\theta` is
  :math:`\sqrt{\rho^2 + r^2 - 2\rho r\cos(\theta-\varphi)}`, increasing in
  :math:`|\theta - \varphi|`; so it is :math:`|\rho - r|` if :math:`\varphi` lies within the arc
  (always when :math:`|\Delta| \ge 2\pi`), else the distance to the nearer end point;
* segment–segment: 0 if they cross, else the least of the four end-point-to-segment distances;
* arc–segment: the minimum over the rectangle (arc angle) × (segment parameter) is attained at an
  intersection (distance 0), on an edge of the rectangle (an end point of one piece against the
  other piece) or at an interior critical point, where the connecting line is perpendicular to
  the segment and radial on the circle: :math:`Q = c \pm r\,\hat n` (:math:`\hat n` the
  segment's unit normal), counted when :math:`Q` is on the arc and its foot is on the segment.

Grown polygons: for :math:`d - \mathrm{tol} > 0` the piece hits iff its distance to the solid
polygon :math:`P` is :math:`< d - \mathrm{tol}` (0 if it touches or enters :math:`P`). For
:math:`d \le \mathrm{tol}` it hits iff it meets the open convex set
:math:`Q = \{x : f_i(x) < d - \mathrm{tol}\ \forall i\}` (:math:`f_i` the edge functions): a
segment by clipping its parameter interval against each half-plane (Cyrus–Beck), an arc by
cutting it at its crossings with the lines :math:`f_i = d - \mathrm{tol}` (membership of
:math:`Q` is constant between crossings) and testing the middle of every sub-arc.
"""

from __future__ import annotations

import numpy as np

from mobopt.geometry.arcs import Arc
from mobopt.geometry.distances import arc_end_points as _arc_points
from mobopt.geometry.distances import arc_segment_distances as _asd
from mobopt.geometry.distances import point_arc_distances as _pad
from mobopt.geometry.distances import point_segment_distances as _psd
from mobopt.geometry.distances import segment_segment_distances as _ssd
from mobopt.geometry.polygons import RoundedPolygon
from mobopt.geometry.primitives import TWO_PI, length_tol

__all__ = [
    "point_segment_distance",
    "point_arc_distance",
    "segment_segment_distance",
    "arc_segment_distance",
    "segment_hits_disk",
    "arc_hits_disk",
    "segment_hits_polygon",
    "arc_hits_polygon",
]


def _f(x):
    x = np.asarray(x)
    return float(x) if x.ndim == 0 else x


def point_segment_distance(p, a, b):
    r"""Distance from point ``p`` to segment :math:`[a, b]` (broadcasts over ``(..., 2)`` arrays).

    .. math:: t^* = \operatorname{clip}\Bigl(\frac{(p-a)\cdot(b-a)}{|b-a|^2}, 0, 1\Bigr),\quad
              \operatorname{dist} = |p - a - t^*(b-a)| .
    """
    return _f(_psd(p, a, b))


def point_arc_distance(p, arc: Arc):
    r"""Minimum distance from ``p`` to the arc (closed form).

    :math:`|\rho - r|` when the polar angle :math:`\varphi` of ``p`` falls within the arc (or
    :math:`|\Delta| \ge 2\pi`), else :math:`\min(|p - \text{start}|, |p - \text{end}|)`.
    """
    return _f(_pad(p, arc.center, arc.radius, arc.start_angle, arc.sweep))


def segment_segment_distance(a, b, c, d):
    r"""Distance between segments :math:`[a, b]` and :math:`[c, d]`: 0 if they meet, else
    :math:`\min\{\operatorname{dist}(a,[c,d]), \operatorname{dist}(b,[c,d]),
    \operatorname{dist}(c,[a,b]), \operatorname{dist}(d,[a,b])\}`."""
    return _f(_ssd(a, b, c, d))


def arc_segment_distance(arc: Arc, a, b):
    r"""Distance between an arc and the segment :math:`[a, b]` (exact; see module docstring)."""
    return _f(_asd(arc.center, arc.radius, arc.start_angle, arc.sweep, a, b))


def segment_hits_disk(a, b, center, radius, tol: float | None = None) -> bool:
    r"""Whether segment :math:`[a, b]` enters the open disk :math:`|x - c| < r` beyond ``tol``:
    :math:`\operatorname{dist}(c, [a, b]) < r - \mathrm{tol}`. Touching is not hitting."""
    t = length_tol(tol, a, b, center, radius)
    return bool(_psd(center, a, b) < float(radius) - t)


def arc_hits_disk(arc: Arc, center, radius, tol: float | None = None) -> bool:
    r"""Whether the arc enters the open disk beyond ``tol``:
    :math:`\operatorname{dist}(c, \text{arc}) < r - \mathrm{tol}`."""
    t = length_tol(tol, arc.center, arc.radius, center, radius)
    return bool(
        _pad(center, arc.center, arc.radius, arc.start_angle, arc.sweep) < float(radius) - t
    )


# ---------------------------------------------------------------------------------------------
# polygons (vectorised over pieces; the public functions call these with one piece)


def _poly_edges(poly):
    v = poly.vertices
    return v, np.roll(v, -1, axis=0)


def _segments_hit_polygon(A, B, poly: RoundedPolygon, t: float) -> np.ndarray:
    """Vectorised segment test: A, B of shape (N, 2) -> bool (N,)."""
    A = np.asarray(A, dtype=float).reshape(-1, 2)
    B = np.asarray(B, dtype=float).reshape(-1, 2)
    h = poly.offset - t
    if h > 0:
        v, w = _poly_edges(poly)
        inside = poly.edge_values(A).max(axis=1) <= 0
        dist = _ssd(A[:, None, :], B[:, None, :], v[None], w[None]).min(axis=1)
        return inside | (dist < h)
    # Cyrus-Beck against f_i(x) < h
    g = poly.edge_values(A)  # (N, m)
    q = (B - A) @ poly.normals.T  # (N, m)
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = (h - g) / q
    lo = np.where(q < 0, bound, -np.inf).max(axis=1)
    hi = np.where(q > 0, bound, np.inf).min(axis=1)
    flat_bad = np.any((q == 0) & (g >= h), axis=1)
    return (~flat_bad) & (lo < hi) & (lo < 1.0) & (hi > 0.0)


def _arcs_hit_polygon(C, r, a0, sw, poly: RoundedPolygon, t: float) -> np.ndarray:
    """Vectorised arc test: C (N, 2), r, a0, sw (N,) -> bool (N,)."""
    C = np.asarray(C, dtype=float).reshape(-1, 2)
    r = np.broadcast_to(np.asarray(r, dtype=float), C.shape[:1])
    a0 = np.broadcast_to(np.asarray(a0, dtype=float), C.shape[:1])
    sw = np.broadcast_to(np.asarray(sw, dtype=float), C.shape[:1])
    h = poly.offset - t
    S, _ = _arc_points(C, r, a0, sw)
    if h > 0:
        v, w = _poly_edges(poly)
        inside = poly.edge_values(S).max(axis=1) <= 0
        dist = _asd(C[:, None, :], r[:, None], a0[:, None], sw[:, None], v[None], w[None]).min(
            axis=1
        )
        return inside | (dist < h)
    # crossings of the circle with the lines f_i = h: r cos(theta - beta_i) = b_i + h - nu_i . C
    nrm = poly.normals
    beta = np.arctan2(nrm[:, 1], nrm[:, 0])  # (m,)
    rhs = (poly._b + h)[None, :] - C @ nrm.T  # (N, m)
    with np.errstate(divide="ignore", invalid="ignore"):
        cosv = rhs / r[:, None]
    okc = np.abs(cosv) <= 1.0
    acc = np.arccos(np.clip(cosv, -1.0, 1.0))
    thetas = np.concatenate([beta[None] + acc, beta[None] - acc], axis=1)  # (N, 2m)
    okc = np.concatenate([okc, okc], axis=1)
    s = np.where(sw >= 0, 1.0, -1.0)
    span = np.minimum(np.abs(sw), TWO_PI)
    off = np.mod(s[:, None] * (thetas - a0[:, None]), TWO_PI)
    off = np.where(okc & (off < span[:, None]), off, span[:, None])
    off = np.concatenate([np.zeros((len(C), 1)), off, span[:, None]], axis=1)
    off.sort(axis=1)
    mid = 0.5 * (off[:, 1:] + off[:, :-1])  # (N, 2m+1)
    ang = a0[:, None] + s[:, None] * mid
    pts = C[:, None, :] + r[:, None, None] * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    inside = (poly.edge_values(pts) < h).all(axis=-1)  # (N, 2m+1)
    return inside.any(axis=1)


def segment_hits_polygon(a, b, poly: RoundedPolygon, tol: float | None = None) -> bool:
    r"""Whether segment :math:`[a, b]` enters the open grown polygon beyond ``tol``.

    For :math:`d > \mathrm{tol}`: :math:`\operatorname{dist}([a,b], P) < d - \mathrm{tol}`
    (distance 0 when the segment starts inside or crosses an edge of :math:`P`). For
    :math:`d \le \mathrm{tol}`: the segment meets :math:`\{f_i < d - \mathrm{tol}\ \forall i\}`
    (parameter interval clipped against every half-plane). A supporting segment that touches a
    corner circle or runs along a grown edge does not hit.
    """
    t = length_tol(tol, a, b, poly.scale)
    return bool(
        _segments_hit_polygon(np.asarray(a, float)[None], np.asarray(b, float)[None], poly, t)[0]
    )


def arc_hits_polygon(arc: Arc, poly: RoundedPolygon, tol: float | None = None) -> bool:
    r"""Whether the arc enters the open grown polygon beyond ``tol`` (closed form, see module
    docstring): an arc riding a corner circle over its exterior angle does not hit."""
    t = length_tol(tol, arc.center, arc.radius, poly.scale)
    return bool(
        _arcs_hit_polygon(
            np.asarray(arc.center)[None], arc.radius, arc.start_angle, arc.sweep, poly, t
        )[0]
    )
