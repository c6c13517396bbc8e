r"""Methods for minimum-threat navigation (thesis ch. 4 §4.7).

``exact`` (default, exact)
    1. The least threat level :math:`\theta^*` at which start and destination are connected in
       :math:`M(\theta) = M \setminus \bigcup_i B^\circ(P_i, R_i(1-\theta))`, found by one sweep over
       the *obstacle links* (:func:`min_threat_level`); every link level is a critical level of the
       thesis (agent–agent :math:`1 - D_{ij}/(R_i+R_j)`, agent–boundary :math:`f_i` at the closest
       point of every boundary edge, so at every local minimum of the distance to
       :math:`\partial M`), and the start/destination threats :math:`T(p_0)`, :math:`T(F)` are
       levels too.
    2. The shortest heading-consistent path at :math:`\theta^*` by Dijkstra in the tangent graph of
       the disks of radius :math:`R_i(1-\theta^*)`, the two initial turning circles and :math:`F`
       (:func:`viable_path`), with every piece kept inside :math:`M`.

    What is proven: :math:`\theta^*` is a lower bound on the maximum threat of *every* continuous
    path from :math:`p_0` to :math:`F` in :math:`M` (curvature or not), so a path with threat
    :math:`\theta^*` is optimal in the objective; its length is the shortest in the tangent graph
    at :math:`\theta^*`, which Theorem 1 makes the shortest curvature-constrained path when its
    assumptions hold (they are checked and reported in ``metrics["assumptions_violated"]``).

``thesis`` (heuristic, as printed)
    Levels 0, the *nearest* boundary point of each agent (two for a single agent, as the thesis
    modifies its Algorithm 1 for n = 1) and the agent–agent levels; a linear scan in ascending
    order; at each level a breadth-first search (fewest edges) in the undirected extreme graph and
    the heading check *after* the search. Errata it shows: a far-wall level is missed (a higher
    θ); with the destination inside a disk no level works below :math:`T(F)` and the literal
    method may find none; BFS paths are not the shortest and often fail the heading check.

``voronoi`` (exact for identical radii)
    The maximal breach path: the bottleneck (maximin distance to the nearest agent) path on the
    Voronoi diagram of the agents clipped to :math:`M` plus the boundary pieces of each cell
    (:func:`voronoi_threat_level`); for equal :math:`R` it is an independent computation of
    :math:`\theta^*`. The path is then the same Dijkstra step as ``exact``.

Obstacle links and the sweep
----------------------------
Let the obstacle set be :math:`O(\theta) = (\mathbb{R}^2 \setminus M) \cup \bigcup_i B^\circ_i(\theta)`.
Start and destination (both free) are disconnected in :math:`M(\theta)` iff some closed curve in
:math:`O(\theta)` winds around them differently, i.e. crosses the segment :math:`[p_0, F]` (which lies
in :math:`M`) a non-zero net number of times. Every such curve is homotopic inside
:math:`O(\theta)` to a cycle of links realised by straight segments: agent–agent links
:math:`[P_i, P_j]` (inside :math:`B_i \cup B_j` when the disks overlap), agent–exterior links
:math:`[P_i, q]` with :math:`q` the closest point of a boundary edge (one per component of
:math:`B_i \cap \partial M`, each of which contains such a point), and a zero-length link for an agent
outside :math:`M`; the exterior itself is one node (its loops wind equally around both points). Each
link carries its signed crossing number with :math:`[p_0, F]` (points on the line count as left of it)
and exists for :math:`\theta <` its level. So :math:`\theta^*` is the largest level of a link that
closes a cycle of non-zero net crossing with links of higher level: computed with a maximum
spanning forest by level (scipy), potentials along the forest, and one vectorised test of every
non-forest link -- :math:`O(m \log m)` for :math:`m` links (a k-d tree finds the overlapping pairs).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from mobopt import __version__
from mobopt.core.lazy import lazy_attr
from mobopt.core.results import Result, Status, Stop
from mobopt.geometry.paths import is_smooth, path_length, path_to_json
from mobopt.geometry.primitives import Pose, angle_diff
from mobopt.geometry.regions import restrict_to_region
from mobopt.geometry.tangent_graph import build_tangent_graph, shortest_path
from mobopt.instances.min_threat import MinThreatInstance, piece_threats, threat_at
from mobopt.models.min_threat import Links, crossings, obstacle_links

coo_array = lazy_attr("scipy.sparse", "coo_array")
breadth_first_order = lazy_attr("scipy.sparse.csgraph", "breadth_first_order")
connected_components = lazy_attr("scipy.sparse.csgraph", "connected_components")
minimum_spanning_tree = lazy_attr("scipy.sparse.csgraph", "minimum_spanning_tree")

__all__ = [
    "Links",
    "obstacle_links",
    "crossings",
    "ThreatLevel",
    "min_threat_level",
    "critical_levels",
    "thesis_levels",
    "viable_path",
    "check_assumptions",
    "voronoi_threat_level",
    "exact_min_threat",
    "thesis_min_threat",
    "voronoi_min_threat",
]

PROBLEM = "min-threat"
#: threat tolerance: a path whose threat is within it of the lower bound is optimal
THETA_TOL = 1e-7


@dataclass(frozen=True)
class ThreatLevel:
    r"""The least connected level and why.

    ``theta`` is :math:`\theta^*`; ``kind`` names what binds: ``"zero"``, ``"boundary"`` (agent
    ``i`` and a wall), ``"pair"`` (agents ``i``, ``j``), ``"outside"``, ``"start"`` or
    ``"destination"`` (inside a disk); ``point`` is the critical point; ``links`` the number of
    links swept.
    """

    theta: float
    kind: str
    i: int = -1
    j: int = -1
    point: tuple | None = None
    links: int = 0


_KIND = {1: "boundary", 2: "pair", 3: "outside"}


def min_threat_level(inst: MinThreatInstance, links: Links | None = None) -> ThreatLevel:
    r""":math:`\theta^*` by a maximum spanning forest of the links (see the module docstring)."""
    L = obstacle_links(inst) if links is None else links
    N = L.n_nodes
    ts, tf = (float(x) for x in threat_at(inst, [inst.start, inst.destination]))
    best = ThreatLevel(0.0, "zero", links=len(L.u))
    m = len(L.u)
    if m:
        w = 3.0 - L.level  # levels <= 2  ->  weights >= 1 (positive: scipy drops zeros)
        g = coo_array((w, (L.u, L.v)), shape=(N, N)).tocsr()
        tree = minimum_spanning_tree(g).tocoo()
        key = L.u.astype(np.int64) * N + L.v
        pos = {int(k): e for e, k in enumerate(key.tolist())}
        tree_edges = np.array(
            [
                pos[int(a) * N + int(b)] if int(a) * N + int(b) in pos else pos[int(b) * N + int(a)]
                for a, b in zip(tree.row.tolist(), tree.col.tolist())
            ],
            dtype=np.int64,
        )
        is_tree = np.zeros(m, dtype=bool)
        is_tree[tree_edges] = True
        # potentials along the forest: a super-root joined to one node of every component
        ncomp, lab = connected_components(
            coo_array((np.ones(len(tree_edges)), (L.u[tree_edges], L.v[tree_edges])), shape=(N, N)),
            directed=False,
        )
        roots = np.unique(lab, return_index=True)[1]
        uu = np.concatenate([L.u[tree_edges], np.full(ncomp, N)])
        vv = np.concatenate([L.v[tree_edges], roots])
        adj = coo_array((np.ones(len(uu)), (uu, vv)), shape=(N + 1, N + 1)).tocsr()
        order, pred = breadth_first_order(adj, N, directed=False, return_predecessors=True)
        cmap = {}
        for e in tree_edges.tolist():
            a, b, c = int(L.u[e]), int(L.v[e]), int(L.crossing[e])
            cmap[(a, b)] = c
            cmap[(b, a)] = -c
        phi = [0] * (N + 1)
        predl = pred.tolist()
        for node in order.tolist()[1:]:
            p = predl[node]
            phi[node] = phi[p] + (cmap.get((p, node), 0) if p != N else 0)
        phi = np.array(phi[:N], dtype=np.int64)
        bad = (~is_tree) & (phi[L.v] - phi[L.u] != L.crossing)
        if bad.any():
            e = int(np.flatnonzero(bad)[np.argmax(L.level[bad])])
            lam = float(L.level[e])
            if lam > 0:
                kind = _KIND.get(int(L.kind[e]), "boundary")
                j = int(L.v[e]) if kind == "pair" else -1
                best = ThreatLevel(lam, kind, int(L.u[e]), j, tuple(map(float, L.point[e])), m)
    if ts > best.theta or tf > best.theta:
        if tf >= ts:
            best = ThreatLevel(
                tf,
                "destination",
                int(np.argmax(1 - np.hypot(*(inst.positions - inst.destination).T) / inst.radii)),
                -1,
                tuple(inst.destination),
                m,
            )
        else:
            best = ThreatLevel(
                ts,
                "start",
                int(np.argmax(1 - np.hypot(*(inst.positions - inst.start).T) / inst.radii)),
                -1,
                tuple(inst.start),
                m,
            )
    return best


def critical_levels(inst: MinThreatInstance, links: Links | None = None) -> np.ndarray:
    """Every critical level of the exact method, sorted and unique: 0, the link levels in
    (0, 1] and the start/destination threats."""
    L = obstacle_links(inst) if links is None else links
    vals = L.level[(L.kind > 0) & (L.level <= 1.0)]
    ts, tf = threat_at(inst, [inst.start, inst.destination])
    return np.unique(np.concatenate([[0.0], vals, [ts, tf]]))


def thesis_levels(inst: MinThreatInstance) -> np.ndarray:
    """The levels of the thesis's Algorithm 1: 0; for each agent the *nearest* boundary point
    (for a single agent also the nearest point of a second edge, the thesis's n = 1 remark), when
    closer than ``R_i``; every overlapping pair. Sorted, unique."""
    P, R = inst.positions, inst.radii
    vals = [0.0]
    if inst.n:
        Q, d = inst.region.edge_closest_points(P)
        order = np.argsort(d, axis=1)
        take = 2 if (inst.n == 1 and d.shape[1] > 1) else 1
        for c in range(take):
            dd = d[np.arange(inst.n), order[:, c]]
            ok = dd < R
            vals += (1.0 - dd[ok] / R[ok]).tolist()
        if inst.n > 1:
            i, j = np.triu_indices(inst.n, 1)
            D = np.hypot(P[j, 0] - P[i, 0], P[j, 1] - P[i, 1])
            ok = D < R[i] + R[j]
            vals += (1.0 - D[ok] / (R[i][ok] + R[j][ok])).tolist()
    return np.unique(np.array(vals))


# --- paths -----------------------------------------------------------------------------------------
def _graph(inst: MinThreatInstance, theta: float):
    r"""The tangent graph at level ``theta`` restricted to the region, with the disks that meet it."""
    r = inst.radii * (1.0 - theta)
    keep = (
        np.flatnonzero((r > 1e-9 * inst.scale) & (inst.region.signed_distance(inst.positions) < r))
        if inst.n
        else np.zeros(0, dtype=int)
    )
    circles = [(tuple(inst.positions[i]), float(r[i])) for i in keep]
    start = (
        Pose(inst.start[0], inst.start[1], inst.heading)
        if inst.heading is not None
        else tuple(inst.start)
    )
    g = build_tangent_graph(
        circles,
        start=start,
        goal=tuple(inst.destination),
        turning_radius=inst.turn_radius,
        forbidden="all",
        region=inst.region,
    )
    g = restrict_to_region(g, inst.region, min_arc_radius=inst.turn_radius)
    return g, keep


def viable_path(inst: MinThreatInstance, theta: float):
    """The shortest heading-consistent path at level ``theta``: ``(length, pieces, graph)``;
    ``(inf, None, graph)`` when the tangent graph has none."""
    g, _ = _graph(inst, theta)
    length, pieces = shortest_path(g)
    return length, pieces, g


def _path_threat(inst, pieces) -> float:
    th = piece_threats(inst, pieces)
    return float(th.max()) if th.size else 0.0


def check_assumptions(inst: MinThreatInstance, theta: float) -> list[str]:
    """The assumptions of Theorem 1 that fail at level ``theta`` (empty list: all hold)."""
    out = []
    Rm = inst.turn_radius
    r = inst.radii * (1.0 - theta)
    meets = inst.region.signed_distance(inst.positions) < r if inst.n else np.zeros(0, dtype=bool)
    small = np.flatnonzero(meets & (r < Rm * (1 - 1e-12)))
    if small.size:
        out.append(
            f"R_i(theta*) = {r[small].min():.4g} < R_min = {Rm:g} for agent(s) "
            f"{[inst.agent_ids[i] for i in small[:5]]} (Assumption 3)"
        )
    s = np.asarray(inst.start)
    for c, _ in inst.start_circles():
        hit = (
            np.flatnonzero(np.hypot(*(inst.positions - np.asarray(c)).T) < r + Rm) if inst.n else []
        )
        if len(hit):
            out.append(
                f"the disk of agent(s) {[inst.agent_ids[i] for i in hit[:5]]} at theta* overlaps an initial "
                "turning circle"
            )
            break
    if math.hypot(*(s - inst.destination)) <= 8 * Rm:
        out.append("d(F, p0) <= 8 R_min (Assumption 4)")
    if inst.n:
        near = np.flatnonzero(np.hypot(*(inst.positions - s).T) <= 8 * Rm + inst.radii)
        if near.size:
            out.append(
                f"agent(s) {[inst.agent_ids[i] for i in near[:5]]} within 8 R_min + R_i of p0 (Assumption 4)"
            )
    if -float(inst.region.signed_distance([s])[0]) <= 8 * Rm:
        out.append("p0 within 8 R_min of the boundary (Assumption 4)")
    return out


def _solution(inst, theta, pieces):
    return {"threat": theta, "length": path_length(pieces), "path": path_to_json(pieces)}


def _result(inst, method, status, objective, bound, solution, t0, metrics, message=""):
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
        solver="mobopt",
        solver_version=__version__,
        metrics=metrics,
        message=message,
    )


def _path_at_or_above(inst, theta, levels):
    """Try ``theta``, a hair above it, every larger candidate level, then 20 even steps up to 1:
    ``(level, length, pieces)``."""
    tries = [theta, theta + 1e-9, theta + 1e-6]
    tries += [float(x) for x in levels if x > theta + 1e-6]
    # then a ladder up to 1, where every disk has shrunk to its centre (e.g. a start heading into a disk)
    tries += sorted(set(np.linspace(theta, 1.0, 21)[1:].tolist()) - set(tries))
    for lev in tries:
        if lev > 1.0:
            break
        length, pieces, _ = viable_path(inst, lev)
        if pieces is not None:
            return lev, length, pieces
    return None, math.inf, None


def _solve_at(inst, method, lvl: ThreatLevel, levels, t0, extra_metrics):
    theta = lvl.theta
    metrics = {
        "theta_star": theta,
        "binding": lvl.kind,
        "critical_point": lvl.point,
        "binding_agents": [inst.agent_ids[k] for k in (lvl.i, lvl.j) if k >= 0],
        "radius_at_theta": (inst.radii * (1 - theta)).tolist() if inst.n else [],
        "links": lvl.links,
        "critical_levels": int(len(levels)),
    }
    metrics.update(extra_metrics)
    viol = check_assumptions(inst, theta)
    metrics["assumptions_violated"] = viol
    lev, length, pieces = _path_at_or_above(inst, theta, levels)
    if pieces is None:
        return _result(
            inst,
            method,
            Status.NO_SOLUTION,
            None,
            theta,
            None,
            t0,
            metrics,
            f"theta* = {theta:.6g} is proven, but the tangent graph has no heading-consistent path "
            "at or above it" + (f"; assumptions violated: {'; '.join(viol)}" if viol else ""),
        )
    got = _path_threat(inst, pieces)
    metrics["path_level"] = lev
    exact_here = lev == theta
    metrics["length_optimality"] = (
        (
            "shortest curvature-constrained path (Theorem 1; its assumptions hold)"
            if not viol
            else "shortest heading-consistent path in the tangent graph at theta* (Theorem 1's assumptions fail)"
        )
        if exact_here
        else f"none (path found only at level {lev:.6g} > theta*)"
    )
    sol = _solution(inst, got, pieces)
    if got <= theta + THETA_TOL:
        msg = "" if not viol else "assumption violated: " + "; ".join(viol)
        return _result(inst, method, Status.OPTIMAL, got, theta, sol, t0, metrics, msg)
    return _result(
        inst,
        method,
        Status.FEASIBLE,
        got,
        theta,
        sol,
        t0,
        metrics,
        f"path threat {got:.6g} above the proven bound theta* = {theta:.6g}"
        + (f"; assumptions violated: {'; '.join(viol)}" if viol else ""),
    )


def exact_min_threat(inst: MinThreatInstance) -> Result:
    """θ* by the link sweep, then Dijkstra in the tangent graph at θ* (module docstring)."""
    t0 = time.perf_counter()
    links = obstacle_links(inst)
    lvl = min_threat_level(inst, links)
    t_theta = time.perf_counter() - t0
    levels = critical_levels(inst, links)
    return _solve_at(inst, "exact", lvl, levels, t0, {"theta_time_s": t_theta})


# --- the thesis's algorithm, literally ---------------------------------------------------------------
def _bfs_path(g):
    """Fewest-edges path in the undirected extreme graph (directions forgotten), as pieces."""
    from scipy.sparse.csgraph import breadth_first_order as bfo

    eu, ev = g._edge_u, g._edge_v  # the edges, in edge order
    if eu is None or not len(eu):
        return None
    keys = list(zip(eu.tolist(), ev.tolist()))
    # collapse (element, direction, angle) to (element, angle)
    ang = np.round(g.node_angle / max(g.tol, 1e-12)).astype(np.int64)
    lab = {}
    col = np.array(
        [lab.setdefault((int(e), int(a)), len(lab)) for e, a in zip(g.node_element, ang)],
        dtype=np.int64,
    )
    M = len(lab)
    S, T = M, M + 1
    rows = np.concatenate([col[eu], np.full(len(g.start_nodes), S), col[g.goal_nodes]])
    cols = np.concatenate([col[ev], col[g.start_nodes], np.full(len(g.goal_nodes), T)])
    adj = coo_array((np.ones(len(rows)), (rows, cols)), shape=(M + 2, M + 2)).tocsr()
    order, pred = bfo(adj, S, directed=False, return_predecessors=True)
    if pred[T] < 0:
        return None
    chain = [T]
    while pred[chain[-1]] >= 0:
        chain.append(int(pred[chain[-1]]))
    chain = chain[::-1][1:-1]  # drop S and T
    by_pair: dict = {}
    for _k, (u, v) in enumerate(keys):
        by_pair.setdefault((int(col[u]), int(col[v])), []).append((u, v, False))
        by_pair.setdefault((int(col[v]), int(col[u])), []).append((u, v, True))
    pieces = []
    for a, b in zip(chain[:-1], chain[1:]):
        best = None
        for u, v, rev in by_pair.get((a, b), []):
            pc = g.edge_piece(u, v)
            if pc is None:
                continue
            pc = pc.reversed() if rev else pc
            if best is None or pc.length < best.length:
                best = pc
        if best is not None:
            pieces.append(best)
    return pieces


def _viable_bfs_path(g):
    """Fewest-edges path in the directed (heading-consistent) tangent graph."""
    from scipy.sparse.csgraph import breadth_first_order as bfo

    N = g.n_nodes
    eu, ev = g._edge_u, g._edge_v
    if eu is None or not len(eu) or not len(g.start_nodes) or not len(g.goal_nodes):
        return None
    S, T = N, N + 1
    rows = np.concatenate([eu, np.full(len(g.start_nodes), S), g.goal_nodes]).astype(int)
    cols = np.concatenate([ev, g.start_nodes, np.full(len(g.goal_nodes), T)]).astype(int)
    adj = coo_array((np.ones(len(rows)), (rows, cols)), shape=(N + 2, N + 2)).tocsr()
    _, pred = bfo(adj, S, directed=True, return_predecessors=True)
    if pred[T] < 0:
        return None
    chain = [T]
    while pred[chain[-1]] >= 0:
        chain.append(int(pred[chain[-1]]))
    chain = chain[::-1][1:-1]
    pieces = []
    for u, v in zip(chain[:-1], chain[1:]):
        pc = g.edge_piece(u, v)
        if pc is not None:
            pieces.append(pc)
    return pieces


def thesis_min_threat(inst: MinThreatInstance, *, search: str = "bfs") -> Result:
    """The printed procedure: nearest-point levels, ascending scan, a breadth-first search and the
    heading check after it. ``search="viable-bfs"`` runs the BFS on the heading-consistent graph
    instead (the levels and the fewest-edges rule stay literal)."""
    t0 = time.perf_counter()
    levels = thesis_levels(inst)
    tried = 0
    first_connected = None
    for lev in levels.tolist():
        if lev >= 1.0:
            break
        tried += 1
        g, _ = _graph(inst, lev)
        pieces = _bfs_path(g) if search == "bfs" else _viable_bfs_path(g)
        if pieces is None:
            continue
        if first_connected is None:
            first_connected = lev
        ok = is_smooth(pieces, tol=1e-6 * inst.scale, angle_tol=1e-6)
        if ok and inst.heading is not None and pieces:
            ok = angle_diff(pieces[0].start_heading, inst.heading) <= 1e-6
        if not ok:
            continue  # the thesis moves on to the next critical level
        got = _path_threat(inst, pieces)
        metrics = {
            "thesis_level": lev,
            "levels_tried": tried,
            "thesis_levels": levels.tolist(),
            "first_connected_level": first_connected,
            "search": search,
        }
        return _result(
            inst, "thesis", Status.FEASIBLE, got, None, _solution(inst, got, pieces), t0, metrics
        )
    msg = "no thesis level gave a BFS path that passes the heading check"
    if first_connected is not None:
        msg += f" (the extreme graph is first connected at level {first_connected:.6g})"
    return _result(
        inst,
        "thesis",
        Status.NO_SOLUTION,
        None,
        None,
        None,
        t0,
        {
            "levels_tried": tried,
            "thesis_levels": levels.tolist(),
            "first_connected_level": first_connected,
            "search": search,
        },
        msg,
    )


# --- the maximal breach path (identical radii) ---------------------------------------------------------
def voronoi_threat_level(inst: MinThreatInstance) -> float:
    r""":math:`\theta^*` for identical radii from the maximal breach path.

    The graph: Voronoi edges of the agents clipped to :math:`M`, and the boundary of :math:`M` cut
    at the clipped edges' end points and at its vertices, each piece lying in one cell. An edge's
    bottleneck is the least distance from its site(s) along it (point–segment / point–arc). Start
    and destination join their cell's boundary along the ray from their nearest site, on which the
    distance only grows, so they cost :math:`|p - P_k|`. The maximin distance :math:`\delta^*`
    between them (maximum spanning tree) gives :math:`\theta^* = \max(0, 1 - \delta^*/R)`.
    """
    from mobopt.solvers.min_threat_voronoi import breach_distance

    if inst.n == 0:
        return 0.0
    R = float(inst.radii[0])
    delta = breach_distance(inst)
    return max(0.0, 1.0 - delta / R)


def voronoi_min_threat(inst: MinThreatInstance) -> Result:
    """θ* from the maximal breach path (identical radii only), then the same path step as exact."""
    t0 = time.perf_counter()
    if not inst.identical_radii:
        return _result(
            inst,
            "voronoi",
            Status.NO_SOLUTION,
            None,
            None,
            None,
            t0,
            {},
            "the Voronoi (maximal breach) method needs identical threat radii",
        )
    theta = voronoi_threat_level(inst)
    t_theta = time.perf_counter() - t0
    lvl = ThreatLevel(theta, "voronoi")
    levels = critical_levels(inst)
    res = _solve_at(inst, "voronoi", lvl, levels, t0, {"theta_time_s": t_theta})
    return res
