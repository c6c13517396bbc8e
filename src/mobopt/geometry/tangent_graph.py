r"""The heading-consistent tangent graph and its shortest paths (Dijkstra).

*Elements* are circles (centre, radius; radius 0 is a point): the input circles (visiting circles
or threat disks), obstacle disks, the corner circles of rounded polygons, and the start/goal
elements (a point, or the two turning circles of a pose). A **node** is a point on an element
*together with the direction* :math:`s` in which the element is travelled there:
``(element, s, polar angle)``; on a point the direction is 0 (free heading). Because the
direction is part of the node, every path in the graph is heading-consistent by construction
(the heading check lives in the graph, not after the search).

**Edges**

(a) *tangent edges*: every directed common tangent (:func:`~mobopt.geometry.tangents.circle_tangent`,
    all four direction pairs) between two elements whose segment does not enter an obstacle or the
    interior of a forbidden circle (touching is allowed). Tangents that end on a corner circle of
    a rounded polygon must support that polygon.
(b) *arc edges*: along each element, in its direction, from each node to the next node on that
    (element, direction), with length :math:`r|\Delta|`; arcs that enter an obstacle (e.g. the
    part of a corner circle inside its grown polygon) or a forbidden circle are dropped.

Start and goal: a :class:`~mobopt.geometry.primitives.Pose` is represented by its two turning
circles (:func:`~mobopt.geometry.tangents.pose_circles`, radius ``turning_radius``); the source
nodes are the pose's point on each, with directions +1 (left) and -1 (right), so a path leaves
with the pose's heading and arrives at a goal pose with its heading. A plain point has a free
heading. Turning circles are never forbidden (a Dubins path may cross them); a turning circle that
coincides with an existing element (e.g. a pose on a visiting circle) *is* that element.

Shortest paths: :func:`shortest_path` runs Dijkstra (:func:`scipy.sparse.csgraph.dijkstra`,
multi-source) on the non-negative edge lengths — the fewest-edges path of a BFS is not the
shortest. A point element in the *middle* of a path (an input circle of radius 0, or a corner of a
polygon with offset 0) is a free-heading waypoint: the path may turn sharply there.

Cost: the all-pairs tangents are one vectorised :func:`~mobopt.geometry.tangents.tangent_matrix`
call; the obstacle checks are vectorised over (tangents × obstacles) and (arcs × obstacles).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.sparse import csr_array
from scipy.sparse.csgraph import dijkstra

from mobopt.geometry.arcs import Arc
from mobopt.geometry.distances import point_arc_distances
from mobopt.geometry.intersect import _arcs_hit_polygon, _segments_hit_polygon
from mobopt.geometry.paths import Piece
from mobopt.geometry.polygons import RoundedPolygon
from mobopt.geometry.primitives import EPS, TWO_PI, Pose, as_point
from mobopt.geometry.segments import Line
from mobopt.geometry.tangents import DIRECTION_PAIRS, pose_circles, tangent_matrix
from mobopt.geometry.visibility import candidate_tangents, overlap_pairs, segment_hits

__all__ = ["TangentGraph", "build_tangent_graph", "shortest_path"]


@dataclass(eq=False)
class TangentGraph:
    r"""A built tangent graph (see the module docstring). Build with :func:`build_tangent_graph`.

    Attributes
    ----------
    centers, radii : ndarray, shapes (E, 2), (E,)
        The elements.
    labels : list
        Where each element comes from: ``("circle", i)``, ``("disk", k)``, ``("corner", p, v)``,
        ``("start", s)`` / ``("goal", s)`` (turning circles), ``("start",)`` / ``("goal",)`` (points).
        An element shared by several roles keeps its first label.
    forbidden : ndarray of bool, shape (E,)
        Elements whose open interior no piece may enter.
    circle_element : list of int
        Element index of input circle ``i``.
    node_element, node_direction, node_angle : ndarray, shape (N,)
        The nodes: element, direction (+1, -1, or 0 on a point) and polar angle.
    matrix : scipy.sparse.csr_array, shape (N, N)
        Edge lengths (explicit entries are edges, zero-length ones included).
    start_nodes, goal_nodes : ndarray of int
        Source / target nodes of ``"start"`` / ``"goal"``.
    tol : float
        The length tolerance used.
    """

    centers: np.ndarray
    radii: np.ndarray
    labels: list
    forbidden: np.ndarray
    circle_element: list[int]
    node_element: np.ndarray
    node_direction: np.ndarray
    node_angle: np.ndarray
    matrix: csr_array
    start_nodes: np.ndarray
    goal_nodes: np.ndarray
    tol: float
    polygons: list[RoundedPolygon] = field(default_factory=list)
    # edge k runs _edge_u[k] -> _edge_v[k]; edges are sorted by (u, v), the order of the CSR data
    _edge_u: np.ndarray = field(default=None, repr=False)
    _edge_v: np.ndarray = field(default=None, repr=False)
    _edge_kind: np.ndarray = field(default=None, repr=False)
    _edge_a: np.ndarray = field(default=None, repr=False)  # tangent start point or arc (a0, sweep)
    _edge_b: np.ndarray = field(default=None, repr=False)  # tangent end point

    @property
    def _edge_index(self) -> dict[tuple[int, int], int]:
        """``{(u, v): k}`` of every edge (built on first use)."""
        cached = self.__dict__.get("_edge_index_cache")
        if cached is not None:
            return cached
        self.__dict__["_edge_index_cache"] = cached = {
            (int(a), int(b)): k
            for k, (a, b) in enumerate(zip(self._edge_u.tolist(), self._edge_v.tolist()))
        }
        return cached

    def _edge_id(self, u: int, v: int) -> int:
        """Index of edge ``u -> v`` (its place in the CSR data)."""
        m = self.matrix
        lo, hi = int(m.indptr[u]), int(m.indptr[u + 1])
        k = lo + int(np.searchsorted(m.indices[lo:hi], v))
        if k >= hi or int(m.indices[k]) != v:
            raise KeyError((u, v))
        return k

    @property
    def n_nodes(self) -> int:
        return int(self.node_element.shape[0])

    @property
    def n_edges(self) -> int:
        return int(self.matrix.nnz)

    def node_point(self, node: int) -> tuple[float, float]:
        r"""Position of a node: :math:`c_e + r_e(\cos\theta, \sin\theta)`."""
        e = int(self.node_element[node])
        a = float(self.node_angle[node])
        c, r = self.centers[e], float(self.radii[e])
        return (float(c[0] + r * math.cos(a)), float(c[1] + r * math.sin(a)))

    def nodes_of(self, element: int, direction: int | None = None) -> np.ndarray:
        r"""Node ids on ``element`` (optionally only those travelled in ``direction``)."""
        m = self.node_element == element
        if direction is not None:
            m &= self.node_direction == direction
        return np.flatnonzero(m)

    def edge_piece(self, u: int, v: int) -> Piece | None:
        r"""The piece of edge ``u -> v`` (a :class:`Line`, an :class:`Arc`, or None for a
        zero-length tangent between touching elements)."""
        k = self._edge_id(int(u), int(v))
        if self._edge_kind[k] == 0:
            a, b = self._edge_a[k], self._edge_b[k]
            if math.hypot(b[0] - a[0], b[1] - a[1]) <= self.tol:
                return None
            return Line((a[0], a[1]), (b[0], b[1]))
        e = int(self.node_element[u])
        return Arc(
            tuple(self.centers[e]),
            float(self.radii[e]),
            float(self._edge_a[k][0]),
            float(self._edge_a[k][1]),
        )


def _boxes_overlap(lo1, hi1, lo2, hi2):
    """(N, M) mask of overlapping axis-aligned boxes (closed)."""
    return (
        (lo1[:, None, 0] <= hi2[None, :, 0])
        & (lo2[None, :, 0] <= hi1[:, None, 0])
        & (lo1[:, None, 1] <= hi2[None, :, 1])
        & (lo2[None, :, 1] <= hi1[:, None, 1])
    )


def _poly_box(poly):
    v = poly.vertices
    return v.min(axis=0) - poly.offset, v.max(axis=0) + poly.offset


def _element_index(centers, radii, c, r, tol):
    for e, (cc, rr) in enumerate(zip(centers, radii)):
        if abs(rr - r) <= tol and math.hypot(cc[0] - c[0], cc[1] - c[1]) <= tol:
            return e
    return -1


def _center_radius(item, label: str, expected: str):
    """``(center point, float radius)`` from a pair, or a ValueError naming ``label``."""
    try:
        c, r = item
        return as_point(c), float(r)
    except (TypeError, ValueError):
        raise ValueError(f"{label}: expected {expected}, got {item!r}") from None


def _parse_obstacles(obstacles):
    disks, polys = [], []
    for k, ob in enumerate(obstacles):
        if isinstance(ob, RoundedPolygon):
            polys.append(ob)
            continue
        c, r = _center_radius(ob, f"obstacle {k}", "a RoundedPolygon or (center, radius)")
        if not r > 0:
            raise ValueError(f"obstacle {k}: disk radius must be > 0, got {r!r}")
        disks.append((c, r))
    return disks, polys


def build_tangent_graph(
    circles: Sequence[tuple[Any, float]] = (),
    obstacles: Iterable = (),
    start: Pose | tuple[float, float] | None = None,
    goal: Pose | tuple[float, float] | None = None,
    turning_radius: float | None = None,
    forbidden: str | Iterable[int] = "all",
    tol: float | None = None,
    candidates: str = "visible",
    region=None,
) -> TangentGraph:
    r"""Build the heading-consistent tangent graph.

    Parameters
    ----------
    circles : sequence of (center, radius)
        The elements to ride (visiting circles, threat disks); radius 0 is a point.
    obstacles : iterable of RoundedPolygon or (center, radius)
        Regions no piece may enter. A disk obstacle is also an element (paths go around it along
        its boundary); so are the corner circles of a rounded polygon.
    start, goal : Pose or (x, y), optional
        A pose needs ``turning_radius``; a point has a free heading.
    turning_radius : float, optional
        Radius of the turning circles of start/goal poses.
    forbidden : "all", "none" or iterable of int
        Which input circles have a forbidden open interior (obstacle disks and polygons always do;
        turning circles never).
    tol : float, optional
        Length tolerance; default ``EPS * scale`` with ``scale`` the largest coordinate/radius.
    candidates : "visible" or "all"
        Which ordered pairs of elements get their tangents computed and tested. ``"all"``: every
        pair (:func:`~mobopt.geometry.tangents.tangent_matrix`, quadratic memory). ``"visible"``
        (default): only the pairs :func:`~mobopt.geometry.visibility.candidate_tangents` cannot prove
        blocked; the free tangents are the same.
    region : ConvexRegion, optional
        With ``"visible"``: the polygon every edge must end in (the graph is meant for
        :func:`~mobopt.geometry.regions.restrict_to_region`); its walls help prove long tangents
        blocked, so tangents that leave it may be left out. The graph is not restricted here.

    Returns
    -------
    TangentGraph
    """
    circles = list(circles)
    cs, rs = [], []
    for i, item in enumerate(circles):
        c, r = _center_radius(item, f"circle {i}", "(center, radius)")
        if not (math.isfinite(r) and r >= 0):
            raise ValueError(f"circle {i}: radius must be finite and >= 0, got {r!r}")
        cs.append(c)
        rs.append(r)
    disks, polys = _parse_obstacles(list(obstacles))
    n = len(cs)
    if isinstance(forbidden, str):
        if forbidden not in ("all", "none"):
            raise ValueError(
                f"forbidden must be 'all', 'none' or a list of circle indices, got {forbidden!r}"
            )
        forb_in = set(range(n)) if forbidden == "all" else set()
    else:
        forb_in = {int(i) for i in forbidden}
        bad = [i for i in forb_in if not 0 <= i < n]
        if bad:
            raise ValueError(f"forbidden: circle indices {sorted(bad)} out of range 0..{n - 1}")

    # scale and tolerance
    coords = (
        [abs(v) for c in cs for v in c]
        + rs
        + [abs(v) for c, _ in disks for v in c]
        + [r for _, r in disks]
    )
    for p in polys:
        coords.append(p.scale)
    R = None
    if turning_radius is not None:
        R = float(turning_radius)
        if not R > 0:
            raise ValueError(f"turning_radius must be > 0, got {turning_radius!r}")
        coords.append(R)
    for end in (start, goal):
        if isinstance(end, Pose):
            coords += [abs(end.x), abs(end.y)]
        elif end is not None:
            coords += [abs(v) for v in as_point(end)]
    scale = max([1.0] + [float(v) for v in coords])
    t = float(tol) if tol is not None else EPS * scale

    centers = list(cs)
    radii = list(rs)
    labels: list = [("circle", i) for i in range(n)]
    forb = [i in forb_in for i in range(n)]
    poly_of = [-1] * n
    for k, (c, r) in enumerate(disks):
        centers.append(c)
        radii.append(r)
        labels.append(("disk", k))
        forb.append(True)
        poly_of.append(-1)
    for p, poly in enumerate(polys):
        for v, (c, r) in enumerate(poly.corner_circles()):
            centers.append(c)
            radii.append(r)
            labels.append(("corner", p, v))
            forb.append(False)  # the polygon itself is checked, not its corner disks
            poly_of.append(p)

    special = []  # (element, direction, angle, role)

    def add_end(obj, role):
        if obj is None:
            return
        if isinstance(obj, Pose):
            if R is None:
                raise ValueError(f"{role} is a Pose: turning_radius is required")
            for c, s in pose_circles(obj, R):
                e = _element_index(centers, radii, c, R, t)
                if e < 0:
                    centers.append(c)
                    radii.append(R)
                    labels.append((role, s))
                    forb.append(False)
                    poly_of.append(-1)
                    e = len(centers) - 1
                ang = math.atan2(obj.y - c[1], obj.x - c[0])
                special.append((e, s, ang % TWO_PI, role))
        else:
            pnt = as_point(obj)
            centers.append(pnt)
            radii.append(0.0)
            labels.append((role,))
            forb.append(False)
            poly_of.append(-1)
            special.append((len(centers) - 1, 0, 0.0, role))

    add_end(start, "start")
    add_end(goal, "goal")

    C = np.array(centers, dtype=float).reshape(-1, 2)
    Rr = np.array(radii, dtype=float)
    Rr[Rr <= t] = 0.0
    is_pt = Rr == 0.0
    forb = np.array(forb, dtype=bool) & ~is_pt
    poly_of = np.array(poly_of, dtype=int)

    # ---- (a) tangent edges -------------------------------------------------------------------
    if candidates not in ("visible", "all"):
        raise ValueError(f"candidates must be 'visible' or 'all', got {candidates!r}")
    sp = np.array(DIRECTION_PAIRS)
    q, I, J, L, P1, P2, H = _tangent_candidates(C, Rr, forb, t, sp, candidates, region)
    valid = ~((sp[q, 0] == -1) & is_pt[I]) & ~((sp[q, 1] == -1) & is_pt[J])
    q, I, J, L, P1, P2, H = (x[valid] for x in (q, I, J, L, P1, P2, H))
    S1 = np.where(is_pt[I], 0, sp[q, 0])
    S2 = np.where(is_pt[J], 0, sp[q, 1])
    keep = np.ones(len(q), dtype=bool)
    U = np.stack([np.cos(H), np.sin(H)], axis=1)
    NU = np.stack([-U[:, 1], U[:, 0]], axis=1)
    # support of rounded polygons at their corners
    for p, poly in enumerate(polys):
        V = poly.vertices
        for end_elem, end_dir in ((I, S1), (J, S2)):
            sel = np.flatnonzero(keep & (poly_of[end_elem] == p))
            if sel.size == 0:
                continue
            off = np.einsum("tmk,tk->tm", V[None, :, :] - P1[sel, None, :], NU[sel])
            if poly.offset > 0:
                ok = np.all(end_dir[sel, None] * off >= poly.offset - t, axis=1)
            else:
                ok = np.all(off >= -t, axis=1) | np.all(off <= t, axis=1)
            keep[sel[~ok]] = False
    # forbidden disks (input circles marked forbidden, obstacle disks)
    F = np.flatnonzero(forb)
    if F.size:
        sel = np.flatnonzero(keep)
        hit = segment_hits(C, Rr, forb, P1[sel], P2[sel], I[sel], J[sel], t)
        keep[sel[hit]] = False
    for p, poly in enumerate(polys):
        plo, phi = _poly_box(poly)
        sel = np.flatnonzero(keep & (poly_of[I] != p) & (poly_of[J] != p))
        sel = sel[
            _boxes_overlap(
                np.minimum(P1[sel], P2[sel]), np.maximum(P1[sel], P2[sel]), plo[None], phi[None]
            )[:, 0]
        ]
        if sel.size:
            hit = _segments_hit_polygon(P1[sel], P2[sel], poly, t)
            keep[sel[hit]] = False
    q, I, J, L, P1, P2, S1, S2 = (x[keep] for x in (q, I, J, L, P1, P2, S1, S2))
    T = len(q)

    # ---- nodes ------------------------------------------------------------------------------
    TH1 = np.where(
        is_pt[I], 0.0, np.mod(np.arctan2(P1[:, 1] - C[I, 1], P1[:, 0] - C[I, 0]), TWO_PI)
    )
    TH2 = np.where(
        is_pt[J], 0.0, np.mod(np.arctan2(P2[:, 1] - C[J, 1], P2[:, 0] - C[J, 0]), TWO_PI)
    )
    sp_e = np.array([x[0] for x in special], dtype=int)
    sp_s = np.array([x[1] for x in special], dtype=int)
    sp_a = np.array([x[2] for x in special], dtype=float)
    occ_e = np.concatenate([I, J, sp_e]).astype(int)
    occ_s = np.concatenate([S1, S2, sp_s]).astype(int)
    occ_a = np.mod(np.concatenate([TH1, TH2, sp_a]), TWO_PI)
    occ_a[occ_a >= TWO_PI] = 0.0
    key = occ_e * 3 + (occ_s + 1)
    order = np.lexsort((occ_a, key))
    ks, as_ = key[order], occ_a[order]
    with np.errstate(divide="ignore"):
        atol_e = np.where(is_pt, np.inf, t / np.where(is_pt, 1.0, Rr))
    atol = atol_e[ks // 3]
    new = np.ones(len(ks), dtype=bool)
    if len(ks) > 1:
        new[1:] = (ks[1:] != ks[:-1]) | ((as_[1:] - as_[:-1]) > atol[1:])
    gid = np.cumsum(new) - 1
    # wrap-around merge: last group of a key joins the first if within tolerance across 2 pi
    if len(ks):
        bounds = np.flatnonzero(np.r_[True, ks[1:] != ks[:-1]])
        ends = np.r_[bounds[1:], len(ks)]
        for b0, b1 in zip(bounds, ends):
            g0, g1 = gid[b0], gid[b1 - 1]
            if g1 != g0 and (as_[b0] + TWO_PI - as_[b1 - 1]) <= atol[b0]:
                gid[b0:b1][gid[b0:b1] == g1] = g0
    _, node_of_sorted = np.unique(gid, return_inverse=True)
    node_of = np.empty(len(ks), dtype=int)
    node_of[order] = node_of_sorted
    N = int(node_of.max()) + 1 if len(node_of) else 0
    # representative of each node: its first occurrence in sorted order
    rep_sorted = np.full(N, -1, dtype=int)
    ns = node_of_sorted
    idx_first = np.unique(ns, return_index=True)[1]
    rep_sorted[ns[idx_first]] = idx_first
    node_element = (ks[rep_sorted] // 3).astype(int)
    node_direction = (ks[rep_sorted] % 3 - 1).astype(int)
    node_angle = as_[rep_sorted]
    t_u = node_of[:T]
    t_v = node_of[T : 2 * T]
    special_nodes = node_of[2 * T :]
    # a start/goal point is kept exactly: it represents its node (tangent points merged into it
    # lie within the tolerance)
    node_angle[special_nodes] = np.mod(sp_a, TWO_PI) if len(sp_a) else node_angle[special_nodes]

    # ---- (b) arc edges ----------------------------------------------------------------------
    nkey = node_element * 3 + (node_direction + 1)
    nord = np.lexsort((node_angle, nkey))
    nk = nkey[nord]
    na = node_angle[nord]
    arc_u, arc_v, arc_a0, arc_sw = [], [], [], []
    if N:
        bounds = np.flatnonzero(np.r_[True, nk[1:] != nk[:-1]])
        ends = np.r_[bounds[1:], N]
        for b0, b1 in zip(bounds, ends):
            s = int(nk[b0] % 3) - 1
            if s == 0 or b1 - b0 < 2:
                continue
            ids = nord[b0:b1]
            ang = na[b0:b1]
            nxt = np.roll(np.arange(b1 - b0), -1)
            gap = np.mod(ang[nxt] - ang, TWO_PI)
            gap[-1] = ang[0] + TWO_PI - ang[-1]
            if s == 1:
                arc_u.append(ids)
                arc_v.append(ids[nxt])
                arc_a0.append(ang)
                arc_sw.append(gap)
            else:
                arc_u.append(ids[nxt])
                arc_v.append(ids)
                arc_a0.append(ang[nxt])
                arc_sw.append(-gap)
    if arc_u:
        arc_u = np.concatenate(arc_u)
        arc_v = np.concatenate(arc_v)
        arc_a0 = np.concatenate(arc_a0)
        arc_sw = np.concatenate(arc_sw)
    else:
        arc_u = arc_v = np.zeros(0, dtype=int)
        arc_a0 = arc_sw = np.zeros(0)
    arc_e = node_element[arc_u] if len(arc_u) else np.zeros(0, dtype=int)
    akeep = np.ones(len(arc_u), dtype=bool)
    if F.size and len(arc_u):
        akeep &= ~_arcs_hit_disks(C, Rr, forb, arc_e, arc_a0, arc_sw, t)
    for poly in polys:
        plo, phi = _poly_box(poly)
        sel = np.flatnonzero(akeep)
        e_ = arc_e[sel]
        sel = sel[
            _boxes_overlap(C[e_] - Rr[e_, None], C[e_] + Rr[e_, None], plo[None], phi[None])[:, 0]
        ]
        if sel.size:
            e_ = arc_e[sel]
            hit = _arcs_hit_polygon(C[e_], Rr[e_], arc_a0[sel], arc_sw[sel], poly, t)
            akeep[sel[hit]] = False
    arc_u, arc_v, arc_a0, arc_sw, arc_e = (x[akeep] for x in (arc_u, arc_v, arc_a0, arc_sw, arc_e))
    arc_w = Rr[arc_e] * np.abs(arc_sw)

    # ---- assemble: keep the shortest of parallel edges -----------------------------------------
    eu = np.concatenate([t_u, arc_u]).astype(int)
    ev = np.concatenate([t_v, arc_v]).astype(int)
    ew = np.concatenate([L, arc_w])
    kind = np.concatenate([np.zeros(T, dtype=np.int8), np.ones(len(arc_u), dtype=np.int8)])
    ea = np.concatenate([P1, np.stack([arc_a0, arc_sw], axis=1)]) if len(eu) else np.zeros((0, 2))
    eb = np.concatenate([P2, np.zeros((len(arc_u), 2))]) if len(eu) else np.zeros((0, 2))
    loop = eu == ev  # a tangent from a node to itself cannot occur; drop defensively
    o = np.lexsort((ew, ev, eu))
    o = o[~loop[o]]
    if len(o):
        firsts = np.r_[True, (eu[o][1:] != eu[o][:-1]) | (ev[o][1:] != ev[o][:-1])]
        o = o[firsts]
    eu, ev, ew, kind, ea, eb = eu[o], ev[o], ew[o], kind[o], ea[o], eb[o]
    mat = csr_array((ew, (eu, ev)), shape=(N, N))

    roles = [x[3] for x in special]
    start_nodes = np.array(
        sorted({int(special_nodes[k]) for k, r in enumerate(roles) if r == "start"}), dtype=int
    )
    goal_nodes = np.array(
        sorted({int(special_nodes[k]) for k, r in enumerate(roles) if r == "goal"}), dtype=int
    )
    return TangentGraph(
        centers=C,
        radii=Rr,
        labels=labels,
        forbidden=forb,
        circle_element=list(range(n)),
        node_element=node_element,
        node_direction=node_direction,
        node_angle=node_angle,
        matrix=mat,
        start_nodes=start_nodes,
        goal_nodes=goal_nodes,
        tol=t,
        polygons=polys,
        _edge_u=eu,
        _edge_v=ev,
        _edge_kind=kind,
        _edge_a=ea,
        _edge_b=eb,
    )


def _tangent_candidates(C, Rr, forb, t, sp, candidates, region):
    """``(q, I, J, L, P1, P2, H)`` of the tangents of the candidate pairs (all, or visible)."""
    E = C.shape[0]
    if candidates == "all" or E < 3:
        tm = tangent_matrix(C, Rr, tol=t)
        q, I, J = np.nonzero(np.isfinite(tm.length))
        return (
            q,
            I,
            J,
            tm.length[q, I, J],
            tm.start[q, I, J],
            tm.end[q, I, J],
            tm.heading[q, I, J],
        )
    walls = None
    if region is not None and getattr(region, "is_polygon", False):
        walls = (np.asarray(region.normals), np.asarray(region.offsets), 20 * t)
    return candidate_tangents(C, Rr, forb, sp, t, walls)


def _arcs_hit_disks(C, Rr, forb, arc_e, arc_a0, arc_sw, t):
    """Whether each arc (on element ``arc_e``) comes closer than ``R_f - t`` to the centre of a
    forbidden disk ``f``: only disks overlapping the arc's circle are tested."""
    hit = np.zeros(len(arc_e), dtype=bool)
    ee, ff = overlap_pairs(C, Rr, np.unique(arc_e), forb)
    if ee.size == 0:
        return hit
    # arcs of each element, grouped: expand (arc, disk overlapping its element)
    o = np.argsort(arc_e, kind="stable")
    first = np.searchsorted(arc_e[o], np.arange(C.shape[0] + 1))
    cnt = first[ee + 1] - first[ee]
    pair_f = np.repeat(ff, cnt)
    pos = np.arange(pair_f.size) - np.repeat(np.cumsum(cnt) - cnt, cnt) + np.repeat(first[ee], cnt)
    a_ = o[pos]
    e_ = arc_e[a_]
    bad = point_arc_distances(C[pair_f], C[e_], Rr[e_], arc_a0[a_], arc_sw[a_]) < Rr[pair_f] - t
    hit[a_[bad]] = True
    return hit


def _resolve(graph: TangentGraph, spec, what: str) -> np.ndarray:
    if isinstance(spec, str):
        if spec == "start":
            nodes = graph.start_nodes
        elif spec == "goal":
            nodes = graph.goal_nodes
        else:
            raise ValueError(
                f"{what}: unknown name {spec!r} (use 'start', 'goal', a node id or a tuple)"
            )
        if nodes.size == 0:
            raise ValueError(f"{what}: the graph was built without a {spec}")
        return nodes
    if isinstance(spec, (int, np.integer)):
        if not 0 <= int(spec) < graph.n_nodes:
            raise ValueError(f"{what}: node {spec} out of range 0..{graph.n_nodes - 1}")
        return np.array([int(spec)])
    if isinstance(spec, tuple) and len(spec) in (2, 3) and spec[0] in ("circle", "element"):
        e = int(spec[1])
        if spec[0] == "circle":
            if not 0 <= e < len(graph.circle_element):
                raise ValueError(f"{what}: circle {e} out of range")
            e = graph.circle_element[e]
        nodes = graph.nodes_of(e, spec[2] if len(spec) == 3 else None)
        if nodes.size == 0:
            raise ValueError(f"{what}: no node on {spec!r}")
        return nodes
    raise ValueError(f"{what}: cannot interpret {spec!r}")


def shortest_path(
    graph: TangentGraph, source="start", target="goal"
) -> tuple[float, list[Piece] | None]:
    r"""Shortest heading-consistent path by Dijkstra.

    Parameters
    ----------
    graph : TangentGraph
    source, target :
        ``"start"`` / ``"goal"``, a node id, ``("circle", i)`` / ``("circle", i, s)`` (any node on
        input circle ``i``, optionally with direction ``s``) or ``("element", e[, s])``. Sets of
        nodes are handled as a multi-source search and the nearest target.

    Returns
    -------
    (float, list of pieces) or (inf, None)
        The length (sum of edge lengths) and the pieces (consecutive arcs on one circle merged,
        zero-length tangents omitted); ``(inf, None)`` when no target is reachable.
    """
    src = _resolve(graph, source, "source")
    dst = _resolve(graph, target, "target")
    common = np.intersect1d(src, dst)
    if common.size:
        return 0.0, []
    dist, pred, _ = dijkstra(
        graph.matrix, directed=True, indices=src, return_predecessors=True, min_only=True
    )
    k = int(dst[np.argmin(dist[dst])])
    if not np.isfinite(dist[k]):
        return math.inf, None
    chain = [k]
    while pred[chain[-1]] >= 0:
        chain.append(int(pred[chain[-1]]))
    chain.reverse()
    pieces: list[Piece] = []
    for u, v in zip(chain[:-1], chain[1:]):
        pc = graph.edge_piece(u, v)
        if pc is None:
            continue
        if (
            isinstance(pc, Arc)
            and pieces
            and isinstance(pieces[-1], Arc)
            and pieces[-1].center == pc.center
            and pieces[-1].radius == pc.radius
            and pieces[-1].direction == pc.direction
        ):
            prev = pieces.pop()
            pc = Arc(prev.center, prev.radius, prev.start_angle, prev.sweep + pc.sweep)
        pieces.append(pc)
    return float(dist[k]), pieces
