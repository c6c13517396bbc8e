r"""Vectorised 2-D distances: point, segment and arc, broadcasting over ``(..., 2)`` arrays.

The closed forms are those of :mod:`mobopt.geometry.intersect` (its docstring derives them):
point-segment by clipped projection, point-arc by the polar angle against the arc's span,
segment-segment as zero when they cross and the least end-point distance otherwise, arc-segment
over the end points, the line-circle crossings and the interior critical points. The polygon,
intersection and tangent-graph modules, the instance evaluators and the oracles of the tests all
measure with these functions, so each distance has one implementation.
"""

from __future__ import annotations

import numpy as np

from mobopt.geometry.primitives import TWO_PI

__all__ = [
    "dot2",
    "cross2",
    "point_segment_distances",
    "in_arc",
    "arc_end_points",
    "point_arc_distances",
    "segment_segment_distances",
    "arc_segment_distances",
]


def dot2(a, b):
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def cross2(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def point_segment_distances(p, a, b):
    """Point-segment distance, broadcasting over (..., 2) arrays."""
    p = np.asarray(p, dtype=float)
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    ab = b - a
    l2 = dot2(ab, ab)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(l2 > 0, dot2(p - a, ab) / np.where(l2 > 0, l2, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    q = a + t[..., None] * ab
    return np.hypot(p[..., 0] - q[..., 0], p[..., 1] - q[..., 1])


def in_arc(phi, a0, sw):
    """Whether polar angle phi lies on the arc (a0, sw) (broadcast); |sw| >= 2 pi: always."""
    s = np.where(sw >= 0, 1.0, -1.0)
    off = np.mod(s * (phi - a0), TWO_PI)
    return (np.abs(sw) >= TWO_PI) | (off <= np.abs(sw))


def arc_end_points(c, r, a0, sw):
    c = np.asarray(c, dtype=float)
    r = np.asarray(r, dtype=float)
    a1 = a0 + sw
    s = c + r[..., None] * np.stack([np.cos(a0), np.sin(a0)], axis=-1)
    e = c + r[..., None] * np.stack([np.cos(a1), np.sin(a1)], axis=-1)
    return s, e


def point_arc_distances(p, c, r, a0, sw):
    """Point-arc distance, broadcasting."""
    p = np.asarray(p, dtype=float)
    c = np.asarray(c, dtype=float)
    r = np.asarray(r, dtype=float)
    a0 = np.asarray(a0, dtype=float)
    sw = np.asarray(sw, dtype=float)
    d = p - c
    rho = np.hypot(d[..., 0], d[..., 1])
    phi = np.arctan2(d[..., 1], d[..., 0])
    inside = in_arc(phi, a0, sw)
    s, e = arc_end_points(c, r, a0, sw)
    de = np.minimum(np.hypot(*np.moveaxis(p - s, -1, 0)), np.hypot(*np.moveaxis(p - e, -1, 0)))
    return np.where(inside, np.abs(rho - r), de)


def segment_segment_distances(a, b, c, d):
    """Segment-segment distance, broadcasting."""
    a, b, c, d = (np.asarray(x, dtype=float) for x in (a, b, c, d))
    o1 = cross2(b - a, c - a)
    o2 = cross2(b - a, d - a)
    o3 = cross2(d - c, a - c)
    o4 = cross2(d - c, b - c)
    cross = (o1 * o2 < 0) & (o3 * o4 < 0)
    m = np.minimum(
        np.minimum(point_segment_distances(a, c, d), point_segment_distances(b, c, d)),
        np.minimum(point_segment_distances(c, a, b), point_segment_distances(d, a, b)),
    )
    return np.where(cross, 0.0, m)


def arc_segment_distances(c, r, a0, sw, a, b):
    """Arc-segment distance, broadcasting (see the module docstring for the candidates)."""
    c, a, b = (np.asarray(x, dtype=float) for x in (c, a, b))
    r, a0, sw = (np.asarray(x, dtype=float) for x in (r, a0, sw))
    best = np.minimum(point_arc_distances(a, c, r, a0, sw), point_arc_distances(b, c, r, a0, sw))
    s, e = arc_end_points(c, r, a0, sw)
    best = np.minimum(
        best, np.minimum(point_segment_distances(s, a, b), point_segment_distances(e, a, b))
    )
    ab = b - a
    L = np.hypot(ab[..., 0], ab[..., 1])
    okL = L > 0
    Ls = np.where(okL, L, 1.0)
    ex = np.stack([ab[..., 0] / Ls, ab[..., 1] / Ls], axis=-1)
    nx = np.stack([-ex[..., 1], ex[..., 0]], axis=-1)
    w = a - c
    t0 = -dot2(w, ex)
    h = dot2(w, nx)  # signed distance of the centre's line offset
    disc = r * r - h * h
    root = np.sqrt(np.maximum(disc, 0.0))
    for sg in (1.0, -1.0):
        # line-circle intersections: A + t e with t = t0 +- root
        t = t0 + sg * root
        q = a + t[..., None] * ex
        phi = np.arctan2(q[..., 1] - c[..., 1], q[..., 0] - c[..., 0])
        hit = okL & (disc >= 0) & (t >= 0) & (t <= L) & in_arc(phi, a0, sw)
        best = np.where(hit, 0.0, best)
        # interior critical points Q = c +- r n
        qc = c + (sg * r)[..., None] * nx
        tq = dot2(qc - a, ex)
        phiq = np.arctan2(sg * nx[..., 1], sg * nx[..., 0])
        ok = okL & (tq >= 0) & (tq <= L) & in_arc(phiq, a0, sw)
        dq = np.abs(dot2(qc - a, nx))
        best = np.where(ok, np.minimum(best, dq), best)
    return best
