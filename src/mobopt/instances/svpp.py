r"""Viable paths for a data-collecting Dubins car (thesis ch. 4): SVPP and k-SVPP instances.

A robot of minimum turning radius :math:`R` (``turn_radius``, or ``speed / max_turn_rate``) must
ride the *visiting circle* :math:`C_i` (centre: sensor :math:`i`, radius :math:`R`) of every sensor
and come back; the first sensor is the base. Sensor :math:`i` is read only on :math:`C_i` and needs
an arc of at least :math:`\ell_i` there (``reading_length`` in m, or ``data`` in MB turned into a
length by the thesis's rate staircase, :func:`reading_length_of`). A *viable* path is smooth
(one heading at every junction), closed, enters no visiting circle (touching is allowed) and no
obstacle (disks or convex polygons grown by ``safety_distance``), and reads every sensor.

YAML (``docs/contract.md``)::

    problem: svpp               # or k-svpp (then k: number of tours from the base)
    turn_radius: 3.0            # or speed: 3.0 and max_turn_rate: 1.0 (rad/s)
    sensors:
      - {id: 0, x: 12.1, y: 19.7}
      - {id: 1, x: 59.2, y: 47.0, reading_length: 13.8}   # or data: 0.2 (MB)
    obstacles: [{x: 100, y: 100, radius: 8}, {points: [[0, 0], [10, 0], [5, 8]]}]
    safety_distance: 2.0
    start: periodic             # or {x, y, heading} on the base's circle (heading in rad)

Solution (``svpp``): ``{"order": [ids from the base], "directions": [+1 | -1], "length": L,
"path": [pieces]}``; the evaluator (:func:`evaluate_svpp`) judges the *path* alone: it recomputes
the length from the pieces and checks every condition of a viable path. ``k-svpp``:
``{"tours": [svpp solutions], "max_length": L}``, objective the longest tour.

This module also holds the tangent data every method shares (:meth:`SvppInstance.tangents`): the
four directed common tangents of every ordered pair of visiting circles (closed form of
:func:`mobopt.geometry.tangents.circle_tangent`), the polar angles of their tangent points, and
whether a tangent is *clear* (enters no other visiting circle and no obstacle).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Evaluation
from mobopt.geometry import Arc, Line, RoundedPolygon, heading_gaps, path_from_json, path_length
from mobopt.geometry.intersect import (
    _arcs_hit_polygon,
    _pad,
    _psd,
    _segments_hit_polygon,
)
from mobopt.geometry.primitives import EPS, TWO_PI, angle_diff
from mobopt.instances.schema import Fields

__all__ = [
    "SvppInstance",
    "LegOptions",
    "OPTIONS_MAX_N",
    "Obstacle",
    "read_svpp",
    "read_ksvpp",
    "write_svpp",
    "evaluate_svpp",
    "evaluate_ksvpp",
    "multihop_energy",
    "summarize_svpp",
    "generate_svpp",
    "generate_ksvpp",
    "reading_length_of",
    "pair_tangents",
    "Tangents",
    "DEFAULT_RATES",
    "reading_vec",
    "arc_cost",
    "mod_angle",
    "ANGLE_SNAP",
]

#: The thesis's rate staircase (§4.5.3): (upper distance in m, rate in KB/s); beyond the last step
#: nothing is transmitted.
DEFAULT_RATES: tuple[tuple[float, float], ...] = ((20.0, 250.0), (50.0, 19.2))
KB_PER_MB = 1000.0  # SI megabyte


def reading_length_of(
    data_mb: float,
    speed: float,
    turn_radius: float,
    rates: Sequence[tuple[float, float]] = DEFAULT_RATES,
) -> float:
    r"""The thesis's eq. (rlength): :math:`\ell = g\,v / r(R)`.

    ``data_mb`` :math:`g` in MB (1 MB = 1000 KB), ``speed`` :math:`v` in m/s, :math:`r(d)` the rate
    staircase in KB/s at the distance :math:`d = R` between sensor and robot on :math:`C_i`.
    """
    for dmax, rate in rates:
        if turn_radius <= dmax:
            return float(data_mb) * KB_PER_MB * float(speed) / float(rate)
    raise ValueError(
        f"no transmission at distance {turn_radius} m (the last rate step ends at {rates[-1][0]} m)"
    )


def reading_vec(arc, ell, R):
    r"""Vectorised reading rule (same as :func:`mobopt.geometry.arcs.reading_arc_length`):
    :math:`a + 2\pi R\max(0, \lceil(\ell - a)/2\pi R\rceil)` with the same rounding slack."""
    arc = np.asarray(arc, dtype=float)
    ell = np.asarray(ell, dtype=float)
    loop = TWO_PI * R
    x = (ell - arc) / loop
    slack = EPS * np.maximum(1.0, np.maximum(ell / loop, arc / loop))
    m = np.maximum(0.0, np.ceil(x - slack))
    return np.where(ell <= arc, arc, arc + loop * m)


#: An arc whose angle is within this of 0 or 2 pi (rounding) counts as 0: no spurious full loop.
ANGLE_SNAP = 1e-9
_SIGN = np.array([1.0, -1.0])


def mod_angle(x):
    r""":math:`x \bmod 2\pi` in :math:`[0, 2\pi)`, with values within :data:`ANGLE_SNAP` of 0 or
    :math:`2\pi` set to 0 (broadcast)."""
    m = np.mod(x, TWO_PI)
    return np.where((m < ANGLE_SNAP) | (m > TWO_PI - ANGLE_SNAP), 0.0, m)


def arc_cost(R, ell, phi_in, phi_out, d, alpha0=None, is_base=False):
    r"""The reading-adjusted arc on a visiting circle (broadcast).

    Entered at polar angle ``phi_in``, left at ``phi_out``, direction index ``d`` (0: +1
    counter-clockwise, 1: -1): :math:`a = R((s(\varphi^{out}-\varphi^{in}))\bmod 2\pi)`; where
    ``is_base`` and a fixed start at polar angle ``alpha0``, the part after the start plus the part
    before it, :math:`R((s(\varphi^{out}-\alpha_0))\bmod 2\pi+(s(\alpha_0-\varphi^{in}))\bmod 2\pi)`.
    Then the reading rule (:func:`reading_vec`).
    """
    s = _SIGN[np.asarray(d)]
    a = R * mod_angle(s * (phi_out - phi_in))
    if alpha0 is not None:
        fixed = R * (mod_angle(s * (phi_out - alpha0)) + mod_angle(s * (alpha0 - phi_in)))
        a = np.where(is_base, fixed, a)
    return reading_vec(a, ell, R)


@dataclass(frozen=True)
class Obstacle:
    """A disk (``center``, ``radius``) or a convex polygon (``points``, CCW after reading); the
    forbidden region is it grown by the safety distance (:attr:`region`)."""

    kind: str  # "disk" | "polygon"
    center: tuple[float, float] | None = None
    radius: float | None = None
    points: tuple[tuple[float, float], ...] | None = None
    given: tuple[tuple[float, float], ...] | None = None  # the points as written (orientation kept)
    safety: float = 0.0

    @property
    def grown_radius(self) -> float:
        return float(self.radius) + self.safety

    @cached_property
    def region(self) -> RoundedPolygon | None:
        return (
            RoundedPolygon(np.array(self.points), self.safety) if self.kind == "polygon" else None
        )

    def distance(self, pts) -> np.ndarray:
        """Signed distance of points (..., 2) to the grown region (negative inside)."""
        p = np.asarray(pts, dtype=float)
        if self.kind == "disk":
            return (
                np.hypot(p[..., 0] - self.center[0], p[..., 1] - self.center[1]) - self.grown_radius
            )
        return np.asarray(self.region.distance(p))

    def segments_hit(self, A, B, tol) -> np.ndarray:
        A = np.asarray(A, dtype=float).reshape(-1, 2)
        B = np.asarray(B, dtype=float).reshape(-1, 2)
        if self.kind == "disk":
            return _psd(np.asarray(self.center), A, B) < self.grown_radius - tol
        return _segments_hit_polygon(A, B, self.region, tol)

    def arc_hits(self, arc: Arc, tol) -> bool:
        if self.kind == "disk":
            return bool(
                _pad(np.asarray(self.center), arc.center, arc.radius, arc.start_angle, arc.sweep)
                < self.grown_radius - tol
            )
        return bool(
            _arcs_hit_polygon(
                np.asarray(arc.center)[None],
                arc.radius,
                arc.start_angle,
                arc.sweep,
                self.region,
                tol,
            )[0]
        )

    def to_doc(self) -> dict:
        if self.kind == "disk":
            return {"x": self.center[0], "y": self.center[1], "radius": self.radius}
        return {"points": [list(p) for p in self.given]}


@dataclass(frozen=True)
class Tangents:
    r"""Directed tangents of ordered pairs of visiting circles, direction pair first.

    Axis 0 runs over :data:`~mobopt.geometry.tangents.DIRECTION_PAIRS` ``(s_i, s_j)`` =
    ``(+,+), (+,-), (-,+), (-,-)``; the other axes over the pairs asked for.

    ``length`` :math:`L`, ``phi_out`` the polar angle of the tangent point on the tail circle,
    ``phi_in`` on the head circle, ``start``/``end`` the points, ``clear`` whether the segment
    enters no other visiting circle and no obstacle (``length`` is ``inf`` where not clear).
    """

    length: np.ndarray
    phi_out: np.ndarray
    phi_in: np.ndarray
    start: np.ndarray
    end: np.ndarray
    clear: np.ndarray


def pair_tangents(c1, c2, R: float) -> tuple[np.ndarray, ...]:
    r"""The four directed tangents from circles ``c1`` to ``c2`` (arrays (m, 2)), radius ``R``.

    Same closed form as :func:`mobopt.geometry.tangents.circle_tangent` (checked against it in
    the tests), vectorised over pairs: :math:`D = c_2 - c_1`, :math:`k = (s_2 - s_1)R`,
    :math:`L = \sqrt{d^2 - k^2}`, :math:`u = (L D - k\,n(D))/d^2`, :math:`P_1 = c_1 - s_1 R\,n(u)`,
    :math:`P_2 = P_1 + L u`. Returns ``L, P1, P2`` of shapes (4, m), (4, m, 2), (4, m, 2); a pair
    closer than :math:`2R` has no inner tangents (NaN).
    """
    c1 = np.asarray(c1, dtype=float).reshape(-1, 2)
    c2 = np.asarray(c2, dtype=float).reshape(-1, 2)
    s = np.array([(1, 1), (1, -1), (-1, 1), (-1, -1)], dtype=float)
    s1 = s[:, 0][:, None]
    s2 = s[:, 1][:, None]
    D = c2 - c1
    d2 = np.einsum("ij,ij->i", D, D)
    k = (s2 - s1) * R  # (4, 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        L = np.sqrt(d2[None] - k * k)  # NaN when d < |k|
        nD = np.stack([-D[:, 1], D[:, 0]], axis=-1)
        u = (L[..., None] * D[None] - k[..., None] * nD[None]) / d2[None, :, None]
        u = u / np.linalg.norm(u, axis=-1, keepdims=True)
        nu = np.stack([-u[..., 1], u[..., 0]], axis=-1)
        p1 = c1[None] - (s1 * R)[..., None] * nu
        p2 = p1 + L[..., None] * u
    return L, p1, p2


def _default_tol(scale: float) -> float:
    return 1e-9 * max(1.0, scale)


#: Up to this many (tangent, circle) pairs the clearance test is one vectorised bounding-box pass
#: (all pairs at once, in blocks); beyond it a k-d tree finds the nearby circles of each tangent.
_DENSE_CLEARANCE = 1 << 23
_BLOCK = 1 << 20


def _blocked_dense(c, R, tol, P1, P2, tails, heads):
    r"""Whether each segment ``P1[t] P2[t]`` enters a circle of radius ``R`` round ``c`` other than
    its own two (``tails[t]``, ``heads[t]``): centre closer than :math:`R - tol` to the segment.
    Candidates are the centres in the segment's bounding box grown by :math:`R` (every centre
    within :math:`R` of the segment is in it), then the exact point–segment distance."""
    M, n = len(P1), len(c)
    lo = np.minimum(P1, P2) - R
    hi = np.maximum(P1, P2) + R
    bad = np.zeros(M, dtype=bool)
    cx, cy = c[None, :, 0], c[None, :, 1]
    cols = np.arange(n)[None, :]
    step = max(1, _BLOCK // max(n, 1))
    for k0 in range(0, M, step):
        k1 = min(M, k0 + step)
        cand = (
            (cx >= lo[k0:k1, None, 0])
            & (cx <= hi[k0:k1, None, 0])
            & (cy >= lo[k0:k1, None, 1])
            & (cy <= hi[k0:k1, None, 1])
            & (cols != tails[k0:k1, None])
            & (cols != heads[k0:k1, None])
        )
        a_, b_ = np.nonzero(cand)
        if a_.size:
            seg = k0 + a_
            hit = _psd(c[b_], P1[seg], P2[seg]) < R - tol
            bad[seg[hit]] = True
    return bad


def _blocked_kdtree(c, R, tol, P1, P2, tails, heads):
    """As :func:`_blocked_dense`, candidates from a k-d tree (balls round the segments' midpoints)."""
    from scipy.spatial import cKDTree

    tree = cKDTree(c)
    mid = 0.5 * (P1 + P2)
    rad = 0.5 * np.hypot(*(P2 - P1).T) + R
    lists = tree.query_ball_point(mid, rad, return_sorted=False)
    bad = np.zeros(len(P1), dtype=bool)
    counts = np.fromiter((len(x) for x in lists), dtype=np.int64, count=len(lists))
    if counts.sum():
        seg = np.repeat(np.arange(len(lists)), counts)
        cand = np.concatenate([np.asarray(x, dtype=np.int64) for x in lists if len(x)])
        own = (cand == tails[seg]) | (cand == heads[seg])
        seg, cand = seg[~own], cand[~own]
        hit = _psd(c[cand], P1[seg], P2[seg]) < R - tol
        bad[seg[hit]] = True
    return bad


#: Up to this many circles :attr:`SvppInstance.leg_options` lists every leg that can be part of an
#: optimum (one Dijkstra per departure tangent: about 0.4 s at n = 15, 18 s at n = 50).
OPTIONS_MAX_N = 60


@dataclass(frozen=True)
class LegOptions:
    r"""Parallel legs per ordered pair of circles (:attr:`SvppInstance.leg_options`).

    Arrays of shape (Q, n, n), ``Q = 4 K``: slot ``q`` is option ``q // 4`` of direction pair
    ``q % 4``; ``length`` is ``inf`` where a slot is unused. ``nodes[q, i, j]`` = the route's
    nodes ``(u, w, x, v)`` in :attr:`SvppInstance.tangent_graph` (first tangent ``u -> w``, last
    tangent ``x -> v``, ``x = -1`` when they are the same); -1 for option 0.
    """

    length: np.ndarray
    phi_out: np.ndarray
    phi_in: np.ndarray
    nodes: np.ndarray
    K: int


@dataclass(frozen=True, eq=False)
class SvppInstance:
    r"""An SVPP (or k-SVPP) instance: visiting circles of radius :math:`R`, reading lengths,
    obstacles and the start variant.

    Attributes
    ----------
    ids : tuple
        Sensor ids as given (ints or strings); ``ids[0]`` is the base.
    centers : ndarray (n, 2)
    ell : ndarray (n,)
        Reading lengths :math:`\ell_i` in m (0 where nothing is read).
    turn_radius : float
        :math:`R > 0`.
    start : None or (x, y, heading)
        ``None`` is the periodic variant (a closed tour, no fixed start configuration).
    k : int or None
        Number of tours (k-SVPP only).
    """

    ids: tuple
    centers: np.ndarray
    ell: np.ndarray
    turn_radius: float
    name: str = "unnamed"
    speed: float | None = None
    max_turn_rate: float | None = None
    data: tuple | None = None  # per sensor: MB or None (as given)
    given_ell: tuple | None = None  # per sensor: reading_length or None (as given)
    rates: tuple = DEFAULT_RATES
    obstacles: tuple[Obstacle, ...] = ()
    safety_distance: float = 0.0
    start: tuple[float, float, float] | None = None
    k: int | None = None
    problem: str = "svpp"
    description: str = ""
    radius_given: bool = True  # written back as turn_radius (else speed/max_turn_rate only)
    PROBLEMS: ClassVar[tuple[str, str]] = ("svpp", "k-svpp")

    @property
    def n(self) -> int:
        return int(len(self.ids))

    @property
    def R(self) -> float:
        return float(self.turn_radius)

    @cached_property
    def scale(self) -> float:
        s = max(1.0, float(np.abs(self.centers).max()) + self.R)
        for o in self.obstacles:
            s = max(
                s,
                float(np.abs(o.center).max()) + o.grown_radius
                if o.kind == "disk"
                else float(np.abs(np.array(o.points)).max()) + o.safety,
            )
        return s

    @cached_property
    def tol(self) -> float:
        """Length tolerance of clearance tests (touching a circle is allowed)."""
        return 1e-7 * self.scale

    @property
    def start_direction(self) -> int | None:
        r"""The base's direction forced by a fixed start heading (+1 CCW), or None (periodic)."""
        if self.start is None:
            return None
        x, y, h = self.start
        a = math.atan2(y - self.centers[0, 1], x - self.centers[0, 0])
        return 1 if angle_diff(h, a + math.pi / 2) < angle_diff(h, a - math.pi / 2) else -1

    @property
    def start_angle(self) -> float | None:
        """Polar angle of the start point on the base's circle."""
        if self.start is None:
            return None
        x, y, _ = self.start
        return math.atan2(y - self.centers[0, 1], x - self.centers[0, 0])

    def index_of(self, sid) -> int:
        try:
            return self._index[sid]
        except KeyError:
            raise KeyError(f"unknown sensor id {sid!r}") from None

    @cached_property
    def _index(self) -> dict:
        return {s: i for i, s in enumerate(self.ids)}

    # --------------------------------------------------------------------- tangents
    def legs(self, tails, heads) -> Tangents:
        r"""The four directed tangents of the legs ``tails[m] -> heads[m]`` with clearance.

        A tangent is *clear* when its segment enters no other visiting circle (distance from a
        centre below :math:`R` beyond :attr:`tol`) and no obstacle. The exact distance test runs
        only on the candidate circles: for up to 2^23 (tangent, circle) pairs those whose centre
        lies in the tangent's bounding box grown by :math:`R`, found by one vectorised pass over
        all pairs; beyond, those a k-d tree finds near the tangent (about O(m log n) for short
        legs). Both candidate sets hold every circle the tangent can enter, so they agree.
        """
        tails = np.asarray(tails, dtype=np.int64).reshape(-1)
        heads = np.asarray(heads, dtype=np.int64).reshape(-1)
        c = self.centers
        R = self.R
        L, p1, p2 = pair_tangents(c[tails], c[heads], R)
        valid = np.isfinite(L)
        clear = valid.copy()
        m = len(tails)
        if m and self.n > 2:
            P1 = np.nan_to_num(p1.reshape(-1, 2))
            P2 = np.nan_to_num(p2.reshape(-1, 2))
            if 4 * m * self.n <= _DENSE_CLEARANCE:
                bad = _blocked_dense(c, R, self.tol, P1, P2, np.tile(tails, 4), np.tile(heads, 4))
            else:
                bad = _blocked_kdtree(c, R, self.tol, P1, P2, np.tile(tails, 4), np.tile(heads, 4))
            clear &= ~bad.reshape(4, m)
        for o in self.obstacles:
            hit = o.segments_hit(
                np.nan_to_num(p1.reshape(-1, 2)), np.nan_to_num(p2.reshape(-1, 2)), self.tol
            )
            clear &= ~hit.reshape(4, m)
        phi_out = np.arctan2(p1[..., 1] - c[tails][None, :, 1], p1[..., 0] - c[tails][None, :, 0])
        phi_in = np.arctan2(p2[..., 1] - c[heads][None, :, 1], p2[..., 0] - c[heads][None, :, 0])
        length = np.where(clear, L, np.inf)
        return Tangents(length, phi_out, phi_in, p1, p2, clear)

    @cached_property
    def tangents(self) -> Tangents:
        r"""All ordered pairs: arrays of shape (4, n, n) (and (4, n, n, 2)); the diagonal is
        not a tangent (``inf``). Refused (exit 2, with the estimate) before anything is built
        when the tables cannot fit (:func:`check_tangent_memory`)."""
        n = self.n
        check_tangent_memory(n, "sensors")
        ii, jj = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        off = ii != jj
        t = self.legs(ii[off], jj[off])

        def fill(a, val):
            shape = (4, n, n) + a.shape[2:]
            out = np.full(shape, val, dtype=a.dtype)
            out[:, off] = a
            return out

        out = Tangents(
            fill(t.length, np.inf),
            fill(t.phi_out, 0.0),
            fill(t.phi_in, 0.0),
            fill(t.start, np.nan),
            fill(t.end, np.nan),
            fill(t.clear, False),
        )
        blocked = ~out.clear
        blocked[:, np.arange(n), np.arange(n)] = False
        if blocked.any() and n <= 400:
            self._route_blocked(out, blocked)
        return out

    @property
    def routes(self) -> dict:
        r"""Legs that are not a single tangent, ``{(p, i, j): (search, node)}`` (computed with
        :attr:`tangents` for n <= 400; empty beyond); :meth:`route_pieces` turns one into pieces."""
        if self.n <= 400:
            _ = self.tangents
        return self._routes

    @cached_property
    def _routes(self) -> dict:
        return {}

    @cached_property
    def _searches(self) -> list:
        return []

    def route_pieces(self, key) -> list:
        """The pieces of a routed leg (tangents and arcs round other elements)."""
        ref = self.routes[key]
        if ref[0] == "reverse":
            return [pc.reversed() for pc in reversed(self.route_pieces(ref[1]))]
        g, pred = self._searches[ref[0]]
        k = ref[1]
        chain = [k]
        while pred[chain[-1]] >= 0:
            chain.append(int(pred[chain[-1]]))
        chain.reverse()
        pieces = []
        for u, v in zip(chain[:-1], chain[1:]):
            pc = g.edge_piece(u, v)
            if pc is None:
                continue
            if (
                isinstance(pc, Arc)
                and pieces
                and isinstance(pieces[-1], Arc)
                and pieces[-1].center == pc.center
                and pieces[-1].direction == pc.direction
            ):
                prev = pieces.pop()
                pc = Arc(prev.center, prev.radius, prev.start_angle, prev.sweep + pc.sweep)
            pieces.append(pc)
        return pieces

    def _route_blocked(self, t: Tangents, blocked: np.ndarray) -> None:
        r"""Replace every blocked direct tangent by the shortest heading-consistent route in the
        tangent graph of all visiting circles and obstacles (errata 5: a leg may have to ride
        round another visiting circle or an obstacle). The route leaves :math:`C_i` in direction
        :math:`s_i` (at the node where it starts: a multi-source Dijkstra from every node of
        :math:`C_i` in that direction) and arrives on :math:`C_j` in :math:`s_j`.

        One search per (circle, direction) with a blocked leg to a later circle serves all of
        them: the nearest node of every (circle, direction) comes out of the distance array in
        one vectorised pass (the first node of least distance, as a per-target ``argmin``). The
        leg :math:`j\to i` with both directions flipped is the same route backwards."""
        from scipy.sparse.csgraph import dijkstra

        n = self.n
        g = self.tangent_graph
        routes = self._routes
        searches = self._searches
        sign = np.array([1, 1, -1, -1])  # direction of the tail in pair p
        head_sign = np.array([1, -1, 1, -1])  # direction of the head
        rev = np.array([3, 1, 2, 0])  # pair of the reversed leg: (s_i, s_j) -> (-s_j, -s_i)
        # nodes grouped by (element, direction), each group in increasing node id
        key = g.node_element.astype(np.int64) * 3 + (g.node_direction.astype(np.int64) + 1)
        order = np.argsort(key, kind="stable")
        ks = key[order]
        starts = (
            np.flatnonzero(np.r_[True, ks[1:] != ks[:-1]])
            if len(ks)
            else np.zeros(0, dtype=np.int64)
        )
        ends = np.r_[starts[1:], len(ks)]
        slot = np.full(3 * (int(ks.max()) + 1) if len(ks) else 0, -1, dtype=np.int64)
        slot[ks[starts]] = np.arange(len(starts))
        circ = np.asarray(g.circle_element, dtype=np.int64)

        # group of (visiting circle i, direction s) at index 3 i + s + 1 (-1: no node there)
        ck = (circ[:, None] * 3 + np.array([0, 1, 2])[None, :]).reshape(-1)
        slot_of_circle = np.full(len(ck), -1, dtype=np.int64)
        inside = ck < len(slot)
        slot_of_circle[inside] = slot[ck[inside]]

        def group(i, s):
            return int(slot_of_circle[3 * i + s + 1])

        pos = np.arange(len(ks))
        gid_of_pos = np.repeat(np.arange(len(starts)), ends - starts)
        C = g.centers
        rad = g.radii
        later = np.triu(np.ones((n, n), dtype=bool), 1)
        for i in range(n):
            for si in (1, -1):
                ps = np.flatnonzero((sign == si) & (blocked[:, i, :] & later[i]).any(axis=1))
                gs = group(i, si)
                if not len(ps) or gs < 0:
                    continue
                src = order[starts[gs] : ends[gs]]
                dist, pred, source = dijkstra(
                    g.matrix, directed=True, indices=src, return_predecessors=True, min_only=True
                )
                searches.append((g, pred))
                sid = len(searches) - 1
                # the first node of least distance of every (element, direction) group
                vals = dist[order]
                mins = np.minimum.reduceat(vals, starts)
                at_min = np.flatnonzero(vals == mins[gid_of_pos])
                first = np.full(len(starts), -1, dtype=np.int64)
                gsel, idx = np.unique(gid_of_pos[at_min], return_index=True)
                first[gsel] = order[pos[at_min[idx]]]
                P, J = np.nonzero(blocked[ps, i, :] & later[i][None, :])
                P = ps[P]
                G = slot_of_circle[J * 3 + head_sign[P] + 1]
                ok = G >= 0
                P, J, G = P[ok], J[ok], G[ok]
                K = first[G]
                ok = np.isfinite(dist[K])
                P, J, K = P[ok], J[ok], K[ok]
                if not len(K):
                    continue
                S0 = source[K]
                end_pt = np.stack(
                    [
                        C[g.node_element[K], 0] + rad[g.node_element[K]] * np.cos(g.node_angle[K]),
                        C[g.node_element[K], 1] + rad[g.node_element[K]] * np.sin(g.node_angle[K]),
                    ],
                    -1,
                )
                start_pt = np.stack(
                    [
                        C[g.node_element[S0], 0]
                        + rad[g.node_element[S0]] * np.cos(g.node_angle[S0]),
                        C[g.node_element[S0], 1]
                        + rad[g.node_element[S0]] * np.sin(g.node_angle[S0]),
                    ],
                    -1,
                )
                t.length[P, i, J] = dist[K]
                t.phi_out[P, i, J] = g.node_angle[S0]
                t.phi_in[P, i, J] = g.node_angle[K]
                t.start[P, i, J] = start_pt
                t.end[P, i, J] = end_pt
                t.clear[P, i, J] = True
                for p, j, k in zip(P.tolist(), J.tolist(), K.tolist()):
                    routes[(p, i, j)] = (sid, k)
                # the same route backwards is the leg j -> i with both directions flipped
                # (so the leg set is closed under reversing a tour)
                Q = rev[P]
                back = blocked[Q, J, i]
                Q, Jb, Pb = Q[back], J[back], P[back]
                t.length[Q, Jb, i] = t.length[Pb, i, Jb]
                t.phi_out[Q, Jb, i] = t.phi_in[Pb, i, Jb]
                t.phi_in[Q, Jb, i] = t.phi_out[Pb, i, Jb]
                t.start[Q, Jb, i] = t.end[Pb, i, Jb]
                t.end[Q, Jb, i] = t.start[Pb, i, Jb]
                t.clear[Q, Jb, i] = True
                for q, j, p in zip(Q.tolist(), Jb.tolist(), Pb.tolist()):
                    routes[(q, j, i)] = ("reverse", (p, i, j))

    @cached_property
    def tangent_graph(self):
        """The heading-consistent tangent graph of all visiting circles and obstacle hulls
        (:func:`mobopt.geometry.build_tangent_graph`, every visiting circle forbidden inside)."""
        from mobopt.geometry import build_tangent_graph

        obst = [
            (o.center, o.grown_radius) if o.kind == "disk" else o.region for o in self.obstacles
        ]
        return build_tangent_graph(
            [(tuple(c), self.R) for c in self.centers], obst, forbidden="all"
        )

    @cached_property
    def _tangent_edges(self):
        """Tangent edges of :attr:`tangent_graph` as arrays ``(tail, head, length)``."""
        g = self.tangent_graph
        coo = g.matrix.tocoo()
        r, c, w = coo.row.astype(np.int64), coo.col.astype(np.int64), coo.data
        kind = g._edge_kind  # the CSR data, hence the COO entries, are in edge order
        tan = kind == 0
        return r[tan], c[tan], w[tan]

    def _leg_search(self, i: int, si: int, *, min_only: bool, limit: float = np.inf):
        r"""Shortest routes out of :math:`C_i` in direction :math:`s_i`: every route leaves
        :math:`C_i` by a tangent at a node ``u`` (to ``w``) and arrives on a visiting circle by a
        tangent (from ``x``) at a node ``v``. Returns ``(U, W, A, X)``: the departure nodes, their
        tangents' heads, the route lengths ``A[u, v]`` (``inf`` where none; with ``min_only`` one
        row, the least over ``u``) and the last tangents' tails ``X`` (-1: the first tangent
        arrives at ``v`` itself)."""
        from scipy.sparse import csr_array
        from scipy.sparse.csgraph import dijkstra

        g = self.tangent_graph
        tu, tv, tw = self._tangent_edges
        el, dr = g.node_element, g.node_direction
        N = g.n_nodes
        sel = np.flatnonzero((el[tu] == i) & (dr[tu] == si))
        U, W, LW = tu[sel], tv[sel], tw[sel]
        if not len(U):
            return U, W, np.full((0, N), np.inf), None
        if min_only:
            # one search from a super-source joined to every w by its first tangent
            coo = g.matrix.tocoo()
            rows = np.r_[coo.row, np.full(len(W), N)]
            cols = np.r_[coo.col, W]
            data = np.r_[coo.data, LW]
            M = csr_array((data, (rows, cols)), shape=(N + 1, N + 1))
            D = dijkstra(M, directed=True, indices=[N])[:, :N]
            first = np.zeros(1)
            direct = np.full((1, N), np.inf)
            np.minimum.at(direct[0], W, LW)
        else:
            D = dijkstra(g.matrix, directed=True, indices=W, limit=limit)
            first = LW
            direct = np.full((len(W), N), np.inf)
            direct[np.arange(len(W)), W] = 0.0
            direct += LW[:, None]
        arr = np.flatnonzero((el[tv] < self.n) & (el[tv] != i))
        heads = tv[arr]
        o = np.argsort(heads, kind="stable")
        arr, heads = arr[o], heads[o]
        vals = D[:, tu[arr]] + tw[arr][None, :] + np.asarray(first)[:, None]
        A = direct.copy()
        X = np.full(A.shape, -1, dtype=np.int64)
        if len(arr):
            starts = np.flatnonzero(np.r_[True, heads[1:] != heads[:-1]])
            mins = np.minimum.reduceat(vals, starts, axis=1)
            # the tail of the best last tangent into each head (first of the least)
            grp = np.repeat(np.arange(len(starts)), np.diff(np.r_[starts, len(arr)]))
            best = np.full(mins.shape, -1, dtype=np.int64)
            hit = (vals == mins[:, grp]) & np.isfinite(vals)
            rr, cc = np.nonzero(hit[:, ::-1])
            cc = len(arr) - 1 - cc
            best[rr, grp[cc]] = tu[arr[cc]]
            hv = heads[starts]
            better = mins < A[:, hv]
            A[:, hv] = np.where(better, mins, A[:, hv])
            X[:, hv] = np.where(better, best, -1)
        return U, W, A, X

    @cached_property
    def leg_min(self) -> np.ndarray:
        r"""The shortest viable leg from :math:`C_i` (direction :math:`s_i`) to :math:`C_j`
        (direction :math:`s_j`) over *every* route of tangents and arcs (any departure and arrival
        point), shape (4, n, n), ``inf`` on the diagonal and where none exists; n <= 400 (one
        Dijkstra per circle and direction). A route round other elements can be shorter than the
        clear direct tangent of the same directions, so this is what a bound valid for the
        problem itself needs (:attr:`tangents` keeps the direct tangent when it is clear)."""
        n = self.n
        out = np.full((4, n, n), np.inf)
        g = self.tangent_graph
        el, dr = g.node_element, g.node_direction
        for i in range(n):
            for a, si in enumerate((1, -1)):
                U, _, A, _ = self._leg_search(i, si, min_only=True)
                if not len(U):
                    continue
                for b, sj in enumerate((1, -1)):
                    m = np.full(n, np.inf)
                    ok = (el < n) & (dr == sj)
                    np.minimum.at(m, el[ok], A[0, ok])
                    out[2 * a + b, i] = m
        for p in range(4):
            np.fill_diagonal(out[p], np.inf)
        return out

    @cached_property
    def leg_options(self) -> LegOptions | None:
        r"""Every leg that can be part of an optimal tour, as parallel slots (n <= 60; else None).

        Slot :math:`q = 4k + p` is option :math:`k` of direction pair :math:`p`; option 0 is the
        leg of :attr:`tangents` (the direct tangent when clear, else the shortest route).

        *Which routes can matter.* A leg of a tour leaves :math:`C_i` at some point :math:`u` and
        arrives on :math:`C_j` at some :math:`v`; the tour's other costs depend on the leg only
        through :math:`u` (the arc on :math:`C_i`) and :math:`v` (the arc on :math:`C_j`), so for
        each :math:`(u, v)` only the shortest route :math:`D(u, v)` matters. The reading-adjusted
        arc :math:`f(a) = a + 2\pi R\max(0,\lceil(\ell-a)/2\pi R\rceil)` of a raw arc
        :math:`a\in[0, 2\pi R)` satisfies :math:`f(a') \le f(a) + R\delta` whenever the end of the
        arc moves forward by :math:`R\delta` (so :math:`a' = a + R\delta` or, past a full turn,
        :math:`a + R\delta - 2\pi R`): :math:`f(a)=a+2\pi Rk\ge\ell` gives
        :math:`a'+2\pi R k\ge\ell` or :math:`a' + 2\pi R(k+1) \ge \ell`. The same holds for the
        base's split arc with a fixed start. Hence leg :math:`e=(u,v)` can be replaced by
        :math:`e'=(u',v')` without lengthening any tour when

        .. math:: R\,\mathrm{fwd}_i(u\to u') + D(u',v') + R\,\mathrm{fwd}_j(v'\to v) \le D(u,v),

        with :math:`\mathrm{fwd}` the angle travelled forward on the circle (both terms
        :math:`< 2\pi R`). In particular every route at least :math:`4\pi R` longer than the
        shortest one of its direction pair is replaced by that one: the window. Kept: the routes
        inside the window that no other route replaces in this sense, plus option 0. Every route
        is a shortest path in :attr:`tangent_graph` whose first piece is a tangent leaving
        :math:`C_i` and whose last piece is a tangent arriving on :math:`C_j`; its interior may
        ride any element. So the exact methods over these slots are exact for the thesis's
        problem: a cyclic order of the circles, each read on its own visit, and between
        consecutive circles any viable path of tangents and arcs.
        """
        if self.n > OPTIONS_MAX_N:
            return None
        return self._slots_of(self._options(None))

    def near_leg_options(self, k: int = 10):
        r"""The options of :attr:`leg_options` (without option 0's special place) of the legs from
        every circle to its ``k`` nearest by :attr:`leg_bound` only, each search stopped beyond
        the window of its farthest such leg (fast: for bounds that price the other legs without
        their end points). Flat arrays ``(tail, head, pair, length, phi_out, phi_in)`` and the
        (n, n) mask of the pairs covered."""
        n = self.n
        w = self.leg_bound.copy()
        np.fill_diagonal(w, np.inf)
        kk = min(k, n - 1)
        near = np.zeros((n, n), dtype=bool)
        if kk > 0:
            idx = np.argpartition(w, kk - 1, axis=1)[:, :kk]
            near[np.repeat(np.arange(n), kk), idx.reshape(-1)] = True
        near &= np.isfinite(w)
        found = self._options(near)
        parts = [[], [], [], [], [], []]
        for (p, i, j), (Lk, po, pi, _) in found.items():
            m = len(Lk)
            for lst, val in zip(parts, (np.full(m, i), np.full(m, j), np.full(m, p), Lk, po, pi)):
                lst.append(val)
        if not parts[0]:
            return tuple(np.zeros(0) for _ in range(6)), near
        out = tuple(np.concatenate(x) for x in parts)
        out = (out[0].astype(np.int64), out[1].astype(np.int64), out[2].astype(np.int64)) + out[3:]
        return out, near

    def _options(self, near):
        n = self.n
        R = self.R
        t = self.tangents
        g = self.tangent_graph
        el, dr, an = g.node_element, g.node_direction, g.node_angle
        win = 2.0 * TWO_PI * R
        tol = 1e-9 * max(1.0, self.scale)
        found: dict = {}
        lm = self.leg_min if near is not None else None
        for i in range(n):
            for a, si in enumerate((1, -1)):
                if near is not None:
                    if not near[i].any():
                        continue
                    lim = float(np.max(lm[2 * a : 2 * a + 2, i][:, near[i]])) + win
                    U, W, A, X = self._leg_search(i, si, min_only=False, limit=lim)
                else:
                    U, W, A, X = self._leg_search(i, si, min_only=False)
                if not len(U):
                    continue
                for b, sj in enumerate((1, -1)):
                    p = 2 * a + b
                    for j in range(n):
                        if j == i or (near is not None and not near[i, j]):
                            continue
                        V = np.flatnonzero((el == j) & (dr == sj))
                        if not len(V):
                            continue
                        M = A[:, V]
                        dmin = float(M.min())
                        if not math.isfinite(dmin):
                            continue
                        r_, c_ = np.nonzero(M < dmin + win - tol)
                        Lk = M[r_, c_]
                        uu, vv = U[r_], V[c_]
                        if len(Lk) > 1:
                            po, pi = an[uu], an[vv]
                            fo = np.mod(si * (po[None, :] - po[:, None]), TWO_PI)
                            fi = np.mod(sj * (pi[:, None] - pi[None, :]), TWO_PI)
                            cost = R * fo + Lk[None, :] + R * fi
                            np.fill_diagonal(cost, np.inf)
                            # replaced by a strictly better one, or by an equal one listed first
                            idx = np.arange(len(Lk))
                            strict = cost < Lk[:, None] - tol
                            tie = (cost <= Lk[:, None] + tol) & (idx[None, :] < idx[:, None])
                            keep = ~(strict | tie).any(axis=1)
                            r_, c_, Lk, uu, vv = r_[keep], c_[keep], Lk[keep], uu[keep], vv[keep]
                        if near is not None:
                            found[(p, i, j)] = (Lk, an[uu], an[vv], None)
                            continue
                        # option 0 (the leg the heuristics use) is kept apart
                        L0 = t.length[p, i, j]
                        same = (
                            (np.abs(Lk - L0) <= 1e-7 * max(1.0, L0))
                            & (np.abs(np.sin(0.5 * (an[uu] - t.phi_out[p, i, j]))) < 1e-7)
                            & (np.abs(np.sin(0.5 * (an[vv] - t.phi_in[p, i, j]))) < 1e-7)
                            if math.isfinite(L0)
                            else np.zeros(len(Lk), dtype=bool)
                        )
                        rest = np.flatnonzero(~same)
                        if len(rest):
                            found[(p, i, j)] = (
                                Lk[rest],
                                an[uu[rest]],
                                an[vv[rest]],
                                np.stack(
                                    [uu[rest], W[r_[rest]], X[r_[rest], vv[rest]], vv[rest]], -1
                                ),
                            )
        return found

    def _slots_of(self, found) -> LegOptions:
        n = self.n
        t = self.tangents
        K = 1 + max((len(v[0]) for v in found.values()), default=0)
        Q = 4 * K
        length = np.full((Q, n, n), np.inf)
        phi_out = np.zeros((Q, n, n))
        phi_in = np.zeros((Q, n, n))
        nodes = np.full((Q, n, n, 4), -1, dtype=np.int64)
        length[:4] = t.length
        phi_out[:4] = t.phi_out
        phi_in[:4] = t.phi_in
        for (p, i, j), (Lk, po, pi, nd) in found.items():
            q = 4 * np.arange(1, len(Lk) + 1) + p
            length[q, i, j] = Lk
            phi_out[q, i, j] = po
            phi_in[q, i, j] = pi
            nodes[q, i, j] = nd
        return LegOptions(length, phi_out, phi_in, nodes, K)

    def leg_slots(self, routes: bool = True):
        r"""``(length, phi_out, phi_in)`` of shape (Q, n, n) over leg *slots*: with ``routes``
        and n <= :data:`OPTIONS_MAX_N` every leg that can be part of an optimum
        (:attr:`leg_options`; slot ``q`` = option ``q // 4`` of direction pair ``q % 4``);
        otherwise the four legs of :attr:`tangents` (Q = 4)."""
        lo = self.leg_options if routes else None
        if lo is not None:
            return lo.length, lo.phi_out, lo.phi_in
        t = self.tangents
        return t.length, t.phi_out, t.phi_in

    def option_pieces(self, q: int, i: int, j: int) -> list:
        """The pieces of slot ``q`` of the leg ``i -> j`` (:attr:`leg_options`)."""
        if q < 4:
            key = (q, i, j)
            if key in self.routes:
                return self.route_pieces(key)
            t = self.tangents
            P1, P2 = t.start[q, i, j], t.end[q, i, j]
            return [Line(tuple(P1), tuple(P2))] if float(np.hypot(*(P2 - P1))) > 0 else []
        from scipy.sparse.csgraph import dijkstra

        g = self.tangent_graph
        u, w, x, v = (int(a) for a in self.leg_options.nodes[q, i, j])
        chain = [u, w]
        if x >= 0:
            _, pred = dijkstra(g.matrix, directed=True, indices=w, return_predecessors=True)
            back = [x]
            while back[-1] != w:
                back.append(int(pred[back[-1]]))
            chain = [u] + back[::-1] + [v]
        pieces = []
        for a, b in zip(chain[:-1], chain[1:]):
            pc = g.edge_piece(a, b)
            if pc is None:
                continue
            if (
                isinstance(pc, Arc)
                and pieces
                and isinstance(pieces[-1], Arc)
                and pieces[-1].center == pc.center
                and pieces[-1].direction == pc.direction
            ):
                prev = pieces.pop()
                pc = Arc(prev.center, prev.radius, prev.start_angle, prev.sweep + pc.sweep)
            pieces.append(pc)
        return pieces

    @cached_property
    def leg_bound(self) -> np.ndarray:
        r"""A lower bound on every viable leg from :math:`C_i` to :math:`C_j` (any directions,
        any route): the least of :attr:`leg_min` over the four direction pairs for n <= 400,
        beyond that the span :math:`\max(d_{ij} - 2R, 0)` between the circles; ``inf`` on the
        diagonal (and where no leg exists)."""
        if self.n > 400:
            c = self.centers
            d = np.sqrt(((c[:, None, :] - c[None, :, :]) ** 2).sum(-1))
            w = np.maximum(d - 2 * self.R, 0.0)
        else:
            w = np.min(self.leg_min, axis=0)
        np.fill_diagonal(w, np.inf)
        return w

    @cached_property
    def shortest_tangent(self) -> np.ndarray:
        r""":math:`w_{ij}=\sqrt{d_{ij}^2-4R^2}` (the inner tangent, the shortest of the four),
        ``inf`` on the diagonal; :math:`d_{ij}-2R` for a pair with a routed leg (:attr:`routes`).
        A lower bound on every leg from :math:`C_i` to :math:`C_j`; used by the lower bounds."""
        c = self.centers
        d2 = ((c[:, None, :] - c[None, :, :]) ** 2).sum(-1)
        w = np.sqrt(np.maximum(d2 - 4 * self.R**2, 0.0))
        if self.n <= 400 and self.routes:
            # a routed leg rides round other elements: only its Euclidean span d - 2R is certain
            for _, i, j in self.routes:
                w[i, j] = min(w[i, j], max(math.sqrt(d2[i, j]) - 2 * self.R, 0.0))
        np.fill_diagonal(w, np.inf)
        return w


# ----------------------------------------------------------------------------------------------
# reading


def _number(f: Fields, key: str, **checks) -> float:
    return f.req(key, float, **checks)


#: Largest length (m) accepted for a turning radius or a field side: products of two such
#: lengths stay far from overflow.
MAX_LENGTH = 1e9


#: Peak bytes of the all-pairs tangent tables per n^3 (every tangent of every pair checked
#: against every circle): 534 MB at n = 150 and 4.3 GB at n = 300, measured. Methods that only
#: follow one order (the DP on a given order) never build them.
TANGENT_BYTES_PER_N3 = 160.0


def check_tangent_memory(n: int, field: str) -> None:
    """Refuse (exit 2, with the estimate) an instance whose tangent tables cannot fit."""
    from mobopt.core.limits import check_memory

    check_memory(
        TANGENT_BYTES_PER_N3 * float(n) ** 3, f"the tangent tables of {n:,} visiting circles", field
    )


def _read_common(f: Fields, *, name: str, problem: str) -> SvppInstance:
    speed = f.opt("speed", float, None, min=0.0, min_exclusive=True)
    rate = f.opt("max_turn_rate", float, None, min=0.0, min_exclusive=True)
    has_r = f.has("turn_radius")
    if has_r:
        R = f.req("turn_radius", float)
        if not R > 0:
            raise f.error("turn_radius", f"the turning radius must be > 0, got {R!r}")
    if (speed is None) != (rate is None) and not has_r:
        raise f.error(
            "max_turn_rate" if rate is None else "speed",
            "give turn_radius, or both speed and max_turn_rate (R = speed / max_turn_rate)",
        )
    if not has_r:
        if speed is None:
            raise f.error("turn_radius", "required: give turn_radius, or speed with max_turn_rate")
        R = speed / rate
    elif speed is not None and rate is not None and not math.isclose(R, speed / rate, rel_tol=1e-9):
        raise f.error(
            "turn_radius",
            f"turn_radius {R} disagrees with speed / max_turn_rate = {speed / rate:g}",
        )
    if not (math.isfinite(R) and R <= MAX_LENGTH):
        key = "turn_radius" if has_r else "speed"
        raise f.error(
            key,
            f"the turning radius {'' if has_r else 'speed / max_turn_rate '}= {R:g} m is not "
            f"usable (at most {MAX_LENGTH:g} m)",
        )
    rates = DEFAULT_RATES
    if f.has("rates"):
        raw = f.req("rates", list)
        try:
            rates = tuple((float(d), float(r)) for d, r in raw)
        except (TypeError, ValueError):
            raise f.error("rates", "expected a list of [distance_m, rate_KB_per_s] pairs") from None
        if (
            not rates
            or any(not (d > 0 and r > 0) for d, r in rates)
            or any(a[0] >= b[0] for a, b in zip(rates[:-1], rates[1:]))
        ):
            raise f.error("rates", "steps need increasing distances > 0 and rates > 0")
    items = f.items("sensors")
    if len(items) < 2:
        raise f.error("sensors", f"need the base and at least one sensor, got {len(items)} entries")
    ids, xy, ells, datas, givens = [], [], [], [], []
    seen = {}
    for i, s in enumerate(items):
        sid = s.raw("id")
        if isinstance(sid, bool) or not isinstance(sid, (int, str)):
            raise s.error("id", f"expected an integer or a string, got {sid!r}")
        if sid in seen:
            raise s.error("id", f"sensor id {sid!r} repeats sensors[{seen[sid]}]")
        seen[sid] = i
        x, y = s.req("x", float), s.req("y", float)
        ell = s.opt("reading_length", float, None, min=0.0)
        data = s.opt("data", float, None, min=0.0)
        if ell is not None and data is not None:
            raise s.error("data", "give reading_length (m) or data (MB), not both")
        if data is not None:
            if speed is None:
                raise s.error(
                    "data", "data (MB) needs the robot's speed: give speed and max_turn_rate"
                )
            try:
                value = reading_length_of(data, speed, R, rates)
            except ValueError as exc:
                raise s.error("data", str(exc)) from None
        else:
            value = ell or 0.0
        if not (math.isfinite(value) and value <= MAX_LENGTH):
            raise s.error(
                "data" if data is not None else "reading_length",
                f"a reading length of {value:g} m is not usable (at most {MAX_LENGTH:g} m)",
            )
        for key, v in (("x", x), ("y", y)):
            if not abs(v) <= MAX_LENGTH:
                raise s.error(key, f"must be at most {MAX_LENGTH:g} m in size, got {v:g}")
        s.done()
        ids.append(sid)
        xy.append((x, y))
        ells.append(value)
        datas.append(data)
        givens.append(ell)
    centers = np.array(xy, dtype=float)
    sd = f.opt("safety_distance", float, 0.0, min=0.0)
    obstacles = []
    for o in f.items("obstacles", []):
        if o.has("points"):
            pts = o.req("points", list)
            try:
                P = np.array(pts, dtype=float)
            except (TypeError, ValueError):
                raise o.error("points", "expected a list of [x, y] pairs") from None
            if P.ndim != 2 or P.shape[1] != 2 or not np.all(np.isfinite(P)):
                raise o.error("points", "expected a list of [x, y] pairs of finite numbers")
            area = 0.5 * float(
                np.sum(P[:, 0] * np.roll(P[:, 1], -1) - np.roll(P[:, 0], -1) * P[:, 1])
            )
            ccw = P if area >= 0 else P[::-1]
            try:
                RoundedPolygon(ccw, sd)
            except ValueError as exc:
                raise o.error("points", str(exc).replace("RoundedPolygon", "the polygon")) from None
            obstacles.append(
                Obstacle(
                    "polygon",
                    points=tuple(map(tuple, ccw.tolist())),
                    given=tuple(map(tuple, P.tolist())),
                    safety=sd,
                )
            )
        else:
            cx, cy = o.req("x", float), o.req("y", float)
            r = o.req("radius", float, min=0.0)
            obstacles.append(Obstacle("disk", center=(cx, cy), radius=r, safety=sd))
        o.done()
    start_raw = f.raw("start", "periodic")
    start = None
    if isinstance(start_raw, str):
        if start_raw != "periodic":
            raise f.error(
                "start", f"must be 'periodic' or a mapping {{x, y, heading}}, got {start_raw!r}"
            )
    elif isinstance(start_raw, Mapping):
        st = f.sub("start")
        sx, sy, sh = st.req("x", float), st.req("y", float), st.req("heading", float)
        st.done()
        c0 = centers[0]
        r0 = math.hypot(sx - c0[0], sy - c0[1])
        if abs(r0 - R) > 1e-6 * max(1.0, R):
            raise f.error(
                "start",
                f"the start point must lie on the base's visiting circle (distance {r0:g} "
                f"from the base, R = {R:g})",
            )
        a = math.atan2(sy - c0[1], sx - c0[0])
        if min(angle_diff(sh, a + math.pi / 2), angle_diff(sh, a - math.pi / 2)) > 1e-6:
            raise f.error(
                "start.heading",
                "the heading must be tangent to the base's circle at the start point "
                f"({(a + math.pi / 2) % TWO_PI:.6f} counter-clockwise or "
                f"{(a - math.pi / 2) % TWO_PI:.6f} clockwise)",
            )
        start = (sx, sy, sh)
    else:
        raise f.error(
            "start",
            f"must be 'periodic' or a mapping {{x, y, heading}}, got {type(start_raw).__name__}",
        )
    k = None
    if problem == "k-svpp":
        k = f.req("k", int)
        if k < 1 or k > len(ids) - 1:
            raise f.error(
                "k", f"need 1 <= k <= {len(ids) - 1} (the sensors besides the base), got {k}"
            )
    description = f.opt("description", str, "")
    inst = SvppInstance(
        tuple(ids),
        centers,
        np.array(ells),
        float(R),
        name=name,
        speed=speed,
        max_turn_rate=rate,
        data=tuple(datas),
        given_ell=tuple(givens),
        rates=rates,
        obstacles=tuple(obstacles),
        safety_distance=sd,
        start=start,
        k=k,
        problem=problem,
        description=description,
        radius_given=has_r,
    )
    _validate(inst, f)
    return inst


def _validate(inst: SvppInstance, f: Fields) -> None:
    """The thesis's assumptions: no two elements intersect."""
    from scipy.spatial import cKDTree

    c = inst.centers
    R = inst.R
    tol = 1e-9 * inst.scale
    pairs = cKDTree(c).query_pairs(2 * R - tol, output_type="ndarray")
    if len(pairs):
        d = np.hypot(*(c[pairs[:, 0]] - c[pairs[:, 1]]).T)
        a, b = sorted(pairs[int(np.argmin(d))])
        raise InstanceError(
            f"sensors {inst.ids[a]!r} and {inst.ids[b]!r} are {d.min():.6g} m apart, closer than "
            f"2R = {2 * R:g} m: their visiting circles overlap",
            f"sensors[{b}]",
            f.file,
        )
    for k, o in enumerate(inst.obstacles):
        bend = o.grown_radius if o.kind == "disk" else o.safety
        if bend < R * (1 - 1e-9):
            what = (
                "radius + safety distance"
                if o.kind == "disk"
                else "safety distance (its corner radius)"
            )
            raise InstanceError(
                f"obstacle {k}: its {what} {bend:g} m is below the turning radius {R:g} m, so its "
                "hull is curved more tightly than the robot can turn (the thesis's Assumption 1)",
                f"obstacles[{k}]",
                f.file,
            )
        dist = o.distance(c)
        bad = np.nonzero(dist < R - tol)[0]
        if len(bad):
            i = int(bad[0])
            where = "inside" if dist[i] < 0 else "too close to"
            raise InstanceError(
                f"sensor {inst.ids[i]!r} is {where} obstacle {k} (clearance {dist[i]:.6g} m, its "
                f"visiting circle needs R = {R:g} m beyond the safety distance)",
                f"sensors[{i}]",
                f.file,
            )
        for k2 in range(k):
            o2 = inst.obstacles[k2]
            if _obstacles_overlap(o, o2, tol):
                raise InstanceError(
                    f"obstacles {k2} and {k} overlap once grown by the safety distance "
                    f"({inst.safety_distance:g} m)",
                    f"obstacles[{k}]",
                    f.file,
                )


def _obstacles_overlap(a: Obstacle, b: Obstacle, tol: float) -> bool:
    if a.kind == "disk" and b.kind == "disk":
        return (
            math.hypot(a.center[0] - b.center[0], a.center[1] - b.center[1])
            < a.grown_radius + b.grown_radius - tol
        )
    if a.kind == "disk":
        a, b = b, a
    if b.kind == "disk":
        return float(a.distance(np.array(b.center))) < b.grown_radius - tol
    # two polygons: convex, grown by the same d: overlap iff the solid polygons are closer than 2d
    from mobopt.geometry.intersect import segment_segment_distance

    pa, pb = a.region, b.region
    if np.any(pa.polygon_signed_distance(pb.vertices) <= 0) or np.any(
        pb.polygon_signed_distance(pa.vertices) <= 0
    ):
        return True
    dmin = min(
        segment_segment_distance(e[0], e[1], g[0], g[1]) for e in pa.edges() for g in pb.edges()
    )
    return dmin < a.safety + b.safety - tol


def read_svpp(f: Fields, *, name: str, base_dir: Path) -> SvppInstance:
    """Read an ``svpp`` document (see the module docstring)."""
    return _read_common(f, name=name, problem="svpp")


def read_ksvpp(f: Fields, *, name: str, base_dir: Path) -> SvppInstance:
    """Read a ``k-svpp`` document (an svpp document plus ``k``)."""
    return _read_common(f, name=name, problem="k-svpp")


def write_svpp(inst: SvppInstance) -> dict:
    """The YAML document (without problem/name); :func:`read_svpp` reads it back unchanged."""
    doc: dict[str, Any] = {}
    if inst.description:
        doc["description"] = inst.description
    if inst.radius_given or inst.speed is None:
        doc["turn_radius"] = inst.turn_radius
    if inst.speed is not None:
        doc["speed"] = inst.speed
        doc["max_turn_rate"] = inst.max_turn_rate
    if inst.rates != DEFAULT_RATES:
        doc["rates"] = [list(r) for r in inst.rates]
    sensors = []
    for i, sid in enumerate(inst.ids):
        s: dict[str, Any] = {
            "id": sid,
            "x": float(inst.centers[i, 0]),
            "y": float(inst.centers[i, 1]),
        }
        data = inst.data[i] if inst.data else None
        given = inst.given_ell[i] if inst.given_ell else float(inst.ell[i]) or None
        if data is not None:
            s["data"] = data
        elif given is not None:
            s["reading_length"] = given
        sensors.append(s)
    doc["sensors"] = sensors
    if inst.obstacles:
        doc["obstacles"] = [o.to_doc() for o in inst.obstacles]
    if inst.safety_distance:
        doc["safety_distance"] = inst.safety_distance
    doc["start"] = (
        "periodic"
        if inst.start is None
        else {"x": inst.start[0], "y": inst.start[1], "heading": inst.start[2]}
    )
    if inst.k is not None:
        doc["k"] = inst.k
    return doc


def summarize_svpp(inst: SvppInstance) -> str:
    c = inst.centers
    lo, hi = c.min(0), c.max(0)
    lines = [
        f"{inst.problem}: {inst.n} visiting circles (base {inst.ids[0]!r}), R = {inst.R:g} m"
        + (f" (v = {inst.speed:g} m/s, u_M = {inst.max_turn_rate:g} rad/s)" if inst.speed else ""),
        f"field: x {lo[0]:g}..{hi[0]:g}, y {lo[1]:g}..{hi[1]:g} m; obstacles: {len(inst.obstacles)}"
        f" (safety distance {inst.safety_distance:g} m)",
        f"reading lengths: total {inst.ell.sum():.4g} m, max {inst.ell.max():.4g} m "
        f"(one loop = 2 pi R = {TWO_PI * inst.R:.4g} m)",
        "start: "
        + (
            "periodic (closed tour, free start)"
            if inst.start is None
            else f"fixed at ({inst.start[0]:g}, {inst.start[1]:g}), heading {inst.start[2]:g} rad "
            f"({'counter-clockwise' if inst.start_direction == 1 else 'clockwise'} on the base)"
        ),
    ]
    if inst.k is not None:
        lines.append(f"tours: k = {inst.k}")
    return "\n".join(lines)


# ----------------------------------------------------------------------------------------------
# evaluator


def _parse_path(sol: Mapping[str, Any], violations: list[str]):
    raw = sol.get("path") if isinstance(sol, Mapping) else None
    if raw is None:
        violations.append("solution has no 'path'")
        return None
    try:
        return path_from_json(raw)
    except ValueError as exc:
        violations.append(f"path: {exc}")
        return None


def evaluate_path(
    inst: SvppInstance, pieces, sensors: Sequence[int] | None = None, fixed_start: bool = True
) -> tuple[float, list[str], dict]:
    r"""Judge one closed path: length and the list of violated conditions.

    Checks (tolerances relative to the instance's scale): every junction (and last → first)
    joins in position and heading; no arc is tighter than :math:`R`; no piece enters a visiting
    circle (touching allowed) or an obstacle; each sensor in ``sensors`` (default: all) is met by
    the path and has arcs on its circle of total length :math:`\ge\ell_i`; with a fixed start the
    path begins at :math:`X_0` with its heading.
    """
    v: list[str] = []
    R = inst.R
    c = inst.centers
    pos_tol = 1e-6 * inst.scale
    ang_tol = 1e-6
    tol = inst.tol
    sensors = list(range(inst.n)) if sensors is None else list(sensors)
    if not pieces:
        return 0.0, ["the path is empty"], {}
    length = path_length(pieces)
    for k, (dp, dh) in enumerate(heading_gaps(pieces, closed=True)):
        if dp > pos_tol:
            v.append(f"junction {k}: pieces do not meet (gap {dp:.3g} m)")
        elif dh > ang_tol:
            v.append(f"junction {k}: heading jumps by {dh:.3g} rad")
    lines = [p for p in pieces if isinstance(p, Line)]
    arcs = [p for p in pieces if isinstance(p, Arc)]
    for a in arcs:
        if a.length > 0 and a.radius < R - pos_tol:
            v.append(f"an arc of radius {a.radius:g} m is tighter than the turning radius {R:g} m")
    from scipy.spatial import cKDTree

    tree = cKDTree(c)
    own = [[] for _ in range(inst.n)]
    if arcs:
        dd, jj = tree.query(np.array([a.center for a in arcs]))
        for a, d, j in zip(arcs, dd, jj):
            if d <= pos_tol and abs(a.radius - R) <= pos_tol:
                own[int(j)].append(a)
    # clearance of every visiting circle: candidates from the k-d tree, exact distances
    mind = np.full(inst.n, np.inf)
    reach = R + 10 * pos_tol
    if lines:
        A = np.array([p.start for p in lines])
        B = np.array([p.end for p in lines])
        mid = 0.5 * (A + B)
        rad = 0.5 * np.hypot(*(B - A).T) + reach
        cand = tree.query_ball_point(mid, rad, return_sorted=False)
        cnt = np.fromiter((len(x) for x in cand), dtype=np.int64, count=len(cand))
        seg = np.repeat(np.arange(len(cand)), cnt)
        cj = np.fromiter((j for x in cand for j in x), dtype=np.int64, count=int(cnt.sum()))
        dist = _psd(c[cj], A[seg], B[seg])
        np.minimum.at(mind, cj, dist)
        bad = np.nonzero(dist < R - tol)[0]
        for q in bad[:5]:
            v.append(
                f"a line piece enters the visiting circle of sensor {inst.ids[cj[q]]!r} "
                f"(distance {dist[q]:.6g} m < R)"
            )
    if arcs:
        AC = np.array([a.center for a in arcs])
        Ar = np.array([a.radius for a in arcs])
        A0 = np.array([a.start_angle for a in arcs])
        Asw = np.array([a.sweep for a in arcs])
        cand = tree.query_ball_point(AC, Ar + reach, return_sorted=False)
        cnt = np.fromiter((len(x) for x in cand), dtype=np.int64, count=len(cand))
        arc_i = np.repeat(np.arange(len(cand)), cnt)
        cj = np.fromiter((j for x in cand for j in x), dtype=np.int64, count=int(cnt.sum()))
        d = _pad(c[cj], AC[arc_i], Ar[arc_i], A0[arc_i], Asw[arc_i])
        np.minimum.at(mind, cj, d)
        for q in np.nonzero(d < R - tol)[0][:3]:
            v.append(f"an arc piece enters the visiting circle of sensor {inst.ids[cj[q]]!r}")
    for k, o in enumerate(inst.obstacles):
        if lines and np.any(o.segments_hit(A, B, tol)):
            v.append(f"a line piece enters obstacle {k}")
        if any(o.arc_hits(a, tol) for a in arcs):
            v.append(f"an arc piece enters obstacle {k}")
    read = np.zeros(inst.n)
    for j in sensors:
        read[j] = sum(a.length for a in own[j])
        if mind[j] > R + pos_tol and not own[j]:
            v.append(f"the path never reaches the visiting circle of sensor {inst.ids[j]!r}")
        elif read[j] < inst.ell[j] - pos_tol:
            v.append(
                f"sensor {inst.ids[j]!r}: arc on its circle {read[j]:.6g} m < reading length "
                f"{inst.ell[j]:.6g} m"
            )
    if fixed_start and inst.start is not None:
        x, y, h = inst.start
        p0 = pieces[0].start_point
        if math.hypot(p0[0] - x, p0[1] - y) > pos_tol:
            v.append(f"the path does not begin at the start configuration ({x:g}, {y:g})")
        first = next((p for p in pieces if p.length > 0), None)
        if first is not None and angle_diff(first.start_heading, h) > ang_tol:
            v.append("the path does not leave the start with its heading")
    return length, v, {"read": read}


# §4.5.3's energy accounting: e1 / e2 J per bit at the two rates of the staircase, lambda per m of
# robot path (the thesis gives 0.035 without a unit; J/m assumed), 1 MB = 8e6 bit
ENERGY_PER_BIT = (6.8e-6, 1.1e-5)
ROBOT_ENERGY_PER_M = 0.035
BITS_PER_MB = 8.0e6


def multihop_energy(inst: SvppInstance, d_max: float = 50.0) -> dict[str, float] | None:
    r"""§4.5.3: the sensors' energy with shortest-path routing to the base and with the robot.

    :math:`E_{multihop} = \sum_i e_2 h_i g_i` (hops :math:`h_i` to the base on the unit-disk graph
    of range :math:`d_{max}`; every hop at the rate :math:`e_2`, the thesis's assumption for links
    longer than :math:`d_1`) against :math:`E_{node} = \sum_i e_1 g_i` (one hop to the robot).
    ``None`` without data loads (MB) or when a sensor cannot reach the base.
    """
    if inst.data is None or any(d is None for d in inst.data[1:]):
        return None
    g = np.array([0.0] + [float(d) for d in inst.data[1:]]) * BITS_PER_MB
    c = np.asarray(inst.centers, dtype=float)
    adj = np.hypot(*(c[:, None, :] - c[None, :, :]).transpose(2, 0, 1)) <= d_max + 1e-9
    hops = np.full(inst.n, -1)
    hops[0] = 0
    frontier = [0]
    while frontier:
        nxt = []
        for u in frontier:
            for v in np.flatnonzero(adj[u] & (hops < 0)):
                hops[v] = hops[u] + 1
                nxt.append(int(v))
        frontier = nxt
    if np.any(hops[1:] < 0):
        return None
    e1, e2 = ENERGY_PER_BIT
    multi = float(e2 * np.sum(hops * g))
    node = float(e1 * np.sum(g))
    return {
        "node_energy_multihop_J": multi,
        "node_energy_robot_J": node,
        "node_energy_saving": 1.0 - node / multi if multi > 0 else 0.0,
        "data_weighted_hops": float(np.sum(hops * g) / np.sum(g)) if np.sum(g) > 0 else 0.0,
    }


def evaluate_svpp(inst: SvppInstance, solution: Mapping[str, Any]) -> Evaluation:
    r"""Independent judge of an SVPP solution; the objective is the length of ``path``.

    The path alone decides: :func:`evaluate_path` checks closure, heading continuity, turning
    radius, clearance of every visiting circle and obstacle, reading (arcs on :math:`C_i` of total
    length :math:`\ge\ell_i`) and the fixed start. ``order``/``directions`` are checked for form
    (a permutation of the ids from the base; one ±1 per sensor), and a stated ``length`` must
    equal the recomputed one.
    """
    v: list[str] = []
    if not isinstance(solution, Mapping):
        return Evaluation(False, None, ("solution is not a mapping",))
    pieces = _parse_path(solution, v)
    order = solution.get("order")
    if order is not None:
        try:
            idx = [inst.index_of(s) for s in order]
        except (KeyError, TypeError) as exc:
            v.append(f"order: {exc}")
            idx = None
        if idx is not None and (sorted(idx) != list(range(inst.n)) or idx[0] != 0):
            v.append("order must list every sensor id once, starting with the base")
        dirs = solution.get("directions")
        if dirs is not None and (len(dirs) != len(order) or any(d not in (1, -1) for d in dirs)):
            v.append("directions must hold one +1 or -1 per entry of order")
    if pieces is None:
        return Evaluation(False, None, tuple(v))
    length, pv, extra = evaluate_path(inst, pieces)
    v += pv
    stated = solution.get("length")
    if isinstance(stated, (int, float)) and not math.isclose(
        stated, length, rel_tol=1e-7, abs_tol=1e-6
    ):
        v.append(f"stated length {stated} differs from the length of the pieces {length}")
    metrics = {
        "n": inst.n,
        "pieces": len(pieces),
        "loops": int(sum(1 for p in pieces if isinstance(p, Arc) and abs(p.sweep) > TWO_PI + 1e-9)),
    }
    energy = multihop_energy(inst)
    if energy is not None:
        energy["robot_energy_J"] = ROBOT_ENERGY_PER_M * length
        energy["total_energy_robot_J"] = energy["node_energy_robot_J"] + energy["robot_energy_J"]
        metrics.update(energy)
    return Evaluation(not v, length if not v else length, tuple(v), metrics)


def evaluate_ksvpp(inst: SvppInstance, solution: Mapping[str, Any]) -> Evaluation:
    r"""Independent judge of a k-SVPP solution: ``k`` closed viable tours, each starting at the base
    (at :math:`X_0` with a fixed start), every other sensor read by exactly one tour; objective the
    longest tour."""
    v: list[str] = []
    tours = solution.get("tours") if isinstance(solution, Mapping) else None
    if not isinstance(tours, (list, tuple)):
        return Evaluation(False, None, ("solution has no list 'tours'",))
    if len(tours) != inst.k:
        v.append(f"{len(tours)} tours, the instance asks for k = {inst.k}")
    owner: dict[int, int] = {}
    lengths = []
    for t, tour in enumerate(tours):
        tv: list[str] = []
        if not isinstance(tour, Mapping):
            v.append(f"tour {t}: not a mapping")
            continue
        pieces = _parse_path(tour, tv)
        order = tour.get("order") or []
        try:
            idx = [inst.index_of(s) for s in order]
        except (KeyError, TypeError) as exc:
            v.append(f"tour {t}: order: {exc}")
            continue
        if not idx or idx[0] != 0:
            v.append(f"tour {t}: order must start with the base")
        for j in idx[1:]:
            if j in owner:
                v.append(f"sensor {inst.ids[j]!r} is in tours {owner[j]} and {t}")
            owner[j] = t
        if pieces is None:
            v += [f"tour {t}: {x}" for x in tv]
            continue
        length, pv, _ = evaluate_path(inst, pieces, sensors=sorted(set(idx)))
        v += [f"tour {t}: {x}" for x in tv + pv]
        stated = tour.get("length")
        if isinstance(stated, (int, float)) and not math.isclose(
            stated, length, rel_tol=1e-7, abs_tol=1e-6
        ):
            v.append(f"tour {t}: stated length {stated} differs from the pieces' {length}")
        lengths.append(length)
    missing = [inst.ids[j] for j in range(1, inst.n) if j not in owner]
    if missing:
        v.append(f"sensors in no tour: {missing[:5]}")
    if not lengths:
        return Evaluation(False, None, tuple(v) or ("no tours",))
    obj = max(lengths)
    stated = solution.get("max_length")
    if isinstance(stated, (int, float)) and not math.isclose(
        stated, obj, rel_tol=1e-7, abs_tol=1e-6
    ):
        v.append(f"stated max_length {stated} differs from the longest tour {obj}")
    return Evaluation(not v, obj, tuple(v), {"tour_lengths": lengths, "k": inst.k})


# ----------------------------------------------------------------------------------------------
# generator


def _gen_obstacles(rng, count, side, sd, rmin=4.0, rmax=12.0):
    obs = []
    for _ in range(2000 * max(count, 1)):
        if len(obs) >= count:
            break
        r = float(rng.uniform(rmin, rmax))
        x, y = rng.uniform(r + sd, side - r - sd, size=2)
        if all(math.hypot(x - ox, y - oy) >= r + orr + 2 * sd for ox, oy, orr in obs):
            obs.append((float(x), float(y), r))
    if len(obs) < count:
        raise InstanceError(f"could not place {count} obstacles in the field", "obstacles")
    return obs


def generate_svpp(
    seed: int | None = 0,
    *,
    n: int = 20,
    speed: float = 3.0,
    max_turn_rate: float = 1.0,
    side: float = 200.0,
    load: str = "uniform",
    data: float = 0.02,
    obstacles: int = 0,
    safety_distance: float = 2.0,
    connected: bool = True,
    start: str = "periodic",
    base: str = "random",
    k: int | None = None,
    problem: str = "svpp",
) -> dict:
    r"""A seeded instance on the thesis's field (§4.5.1).

    ``n`` visiting circles (the base first) uniform in a ``side`` × ``side`` square, every pair at
    least :math:`2R` apart (:math:`R` = ``speed / max_turn_rate``), at least :math:`R + d_{safe}`
    clear of every obstacle (disks of radius 4–12 m, at least :math:`R - d_{safe}`, grown by
    ``safety_distance``, pairwise
    :math:`2 d_{safe}` apart); with ``connected`` every new sensor lies within :math:`d_{max} = 50`
    m of an earlier one (the thesis's connected network). Data loads (MB; the base reads nothing):
    ``uniform`` (every sensor ``data``), ``central`` / ``southwest`` (a Gaussian event at (100,
    100) / (50, 50) scaled to the field, covariance :math:`400 I`, the nearest sensor 1 MB),
    ``r-low`` :math:`U(0, 0.5)`, ``r-high`` :math:`U(0.5, 1)`, ``none``. ``start: south`` /
    ``north`` fixes :math:`X_0` at the base's westmost point heading south / north. ``base:
    centre`` puts the base at the field's centre (the thesis's figures show it there) instead of at
    a random point.
    """
    if base not in ("random", "centre"):
        raise InstanceError(f"base must be random or centre, got {base!r}", "base")
    rng = np.random.default_rng(seed)
    R = speed / max_turn_rate
    if n < 2:
        raise InstanceError(f"n must be >= 2, got {n}", "n")
    if not (math.isfinite(R) and R <= MAX_LENGTH):
        raise InstanceError(
            f"speed / max_turn_rate = {R:g} m is not a usable turning radius (at most "
            f"{MAX_LENGTH:g} m)",
            "speed",
        )
    if not (math.isfinite(side) and side <= MAX_LENGTH):
        raise InstanceError(f"must be at most {MAX_LENGTH:g} m, got {side:g}", "side")
    if side <= 2 * R:
        raise InstanceError(
            f"a {side:g} m field cannot hold a visiting circle of radius R = {R:g} m "
            "(side must exceed 2R)",
            "side",
        )
    rmin = max(4.0, R - safety_distance)  # a hull the robot can ride (Assumption 1)
    obs = (
        _gen_obstacles(rng, obstacles, side, safety_distance, rmin, max(12.0, rmin + 4.0))
        if obstacles
        else []
    )
    pts: list[tuple[float, float]] = []
    tries = 0
    while len(pts) < n:
        tries += 1
        if tries > 200000:
            raise InstanceError(
                f"could not place {n} sensors {2 * R:g} m apart in a {side:g} m field", "n"
            )
        x, y = rng.uniform(R, side - R, size=2)
        if not pts and base == "centre":
            x, y = side / 2, side / 2
        if pts:
            d = np.hypot(*(np.array(pts) - (x, y)).T)
            if d.min() < 2 * R * (1 + 1e-6):
                continue
            if connected and d.min() > 50.0:
                continue
        if any(
            math.hypot(x - ox, y - oy) < orr + safety_distance + R * (1 + 1e-6)
            for ox, oy, orr in obs
        ):
            continue
        pts.append((round(float(x), 3), round(float(y), 3)))
    P = np.array(pts)
    scale = side / 200.0
    if load == "uniform":
        g = np.full(n, float(data))
    elif load in ("central", "southwest"):
        mu = np.array([100.0, 100.0] if load == "central" else [50.0, 50.0]) * scale
        e = np.exp(-((P - mu) ** 2).sum(1) / (2 * 400.0))
        g = e / e[1:].max()
    elif load == "r-low":
        g = rng.uniform(0.0, 0.5, size=n)
    elif load == "r-high":
        g = rng.uniform(0.5, 1.0, size=n)
    elif load == "none":
        g = np.zeros(n)
    else:
        raise InstanceError(f"unknown load {load!r}", "load")
    g[0] = 0.0
    sensors = [
        {"id": i, "x": float(P[i, 0]), "y": float(P[i, 1]), "data": round(float(g[i]), 6)}
        for i in range(n)
    ]
    for s in sensors[:1]:
        del s["data"]
    doc: dict[str, Any] = {
        "problem": problem,
        "name": f"{problem}-{load}-n{n}-v{speed:g}-s{seed}",
        "seed": seed,
        "speed": float(speed),
        "max_turn_rate": float(max_turn_rate),
        "sensors": sensors,
    }
    if obs:
        doc["obstacles"] = [{"x": x, "y": y, "radius": round(r, 3)} for x, y, r in obs]
        doc["safety_distance"] = float(safety_distance)
    if start == "periodic":
        doc["start"] = "periodic"
    elif start in ("south", "north"):
        x0, y0 = P[0]
        doc["start"] = {
            "x": float(x0 - R),
            "y": float(y0),
            "heading": 1.5 * math.pi if start == "south" else 0.5 * math.pi,
        }
    else:
        raise InstanceError(f"start must be periodic, south or north, got {start!r}", "start")
    if problem == "k-svpp":
        doc["k"] = int(k if k is not None else 3)
    return doc


def generate_ksvpp(
    seed: int | None = 0,
    *,
    n: int = 20,
    speed: float = 3.0,
    max_turn_rate: float = 1.0,
    side: float = 200.0,
    load: str = "uniform",
    data: float = 0.02,
    obstacles: int = 0,
    safety_distance: float = 2.0,
    connected: bool = True,
    start: str = "periodic",
    base: str = "random",
    k: int = 3,
) -> dict:
    """As :func:`generate_svpp`, with ``k`` tours."""
    return generate_svpp(
        seed,
        n=n,
        speed=speed,
        max_turn_rate=max_turn_rate,
        side=side,
        load=load,
        data=data,
        obstacles=obstacles,
        safety_distance=safety_distance,
        connected=connected,
        start=start,
        base=base,
        k=k,
        problem="k-svpp",
    )
