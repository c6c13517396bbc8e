r"""Minimum-threat navigation (thesis ch. 4 §4.7) as data: the critical levels and the extreme graph.

There is no LP/MIP: the exact method is a proven combinatorial enumeration (critical levels, one
connectivity sweep) followed by Dijkstra. :func:`build_min_threat` returns a plain description of
the instance's bottleneck problem (its candidate levels and the binding one); its docstring is
the formulation ``mobopt show --formulation`` prints. :func:`build_min_threat_lp` explains why
``export`` has nothing to write.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.lazy import lazy_attr
from mobopt.instances.min_threat import MinThreatInstance, threat_at

cKDTree = lazy_attr("scipy.spatial", "cKDTree")

__all__ = [
    "Links",
    "crossings",
    "obstacle_links",
    "MinThreatModel",
    "build_min_threat",
    "build_min_threat_lp",
    "formulation_builders",
]


# --- links -----------------------------------------------------------------------------------------
def crossings(a, b, s, t) -> np.ndarray:
    r"""Signed crossing number of each segment ``[a_k, b_k]`` with the segment ``[s, t]``.

    +1 when the segment passes from the right of :math:`t - s` to its left inside ``[s, t]``, -1 the
    other way, 0 otherwise. A point exactly on the line counts as left (a consistent symbolic
    shift of the reference segment), so collinear pieces never cross.
    """
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    s = np.asarray(s, dtype=float)
    d = np.asarray(t, dtype=float) - s
    oa = d[0] * (a[:, 1] - s[1]) - d[1] * (a[:, 0] - s[0])
    ob = d[0] * (b[:, 1] - s[1]) - d[1] * (b[:, 0] - s[0])
    la, lb = oa >= 0, ob >= 0
    diff = la != lb
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = np.where(diff, oa / np.where(diff, oa - ob, 1.0), 0.0)
    x = a + lam[:, None] * (b - a)
    tau = ((x - s) @ d) / float(d @ d)
    hit = diff & (tau >= 0) & (tau <= 1)
    return np.where(hit, np.where(lb, 1, -1), 0).astype(np.int64)


@dataclass(frozen=True)
class Links:
    """The obstacle links of an instance (see the module docstring).

    Nodes ``0..n-1`` are agents, ``n..n+K-1`` the exterior seen through boundary piece ``k``,
    ``n+K`` the exterior of agents lying outside ``M``; these exterior copies are joined by
    permanent links (level 2). ``kind``: 0 permanent, 1 agent–boundary, 2 agent–agent,
    3 agent outside the region. ``point`` is the critical point of the level.
    """

    n_nodes: int
    u: np.ndarray
    v: np.ndarray
    level: np.ndarray
    crossing: np.ndarray
    kind: np.ndarray
    point: np.ndarray


def obstacle_links(inst: MinThreatInstance) -> Links:
    """Every link with a positive level, vectorised (k-d tree for the agent pairs)."""
    P, R = inst.positions, inst.radii
    n = inst.n
    K = inst.region.n_edges
    s, t = np.asarray(inst.start), np.asarray(inst.destination)
    us, vs, lv, cr, kd, pt = [], [], [], [], [], []
    # permanent links between the exterior copies
    ext = np.arange(n, n + K)
    us.append(ext)
    vs.append(np.full(K, n + K))
    lv.append(np.full(K, 2.0))
    cr.append(np.zeros(K, dtype=np.int64))
    kd.append(np.zeros(K, dtype=np.int8))
    pt.append(np.full((K, 2), np.nan))
    if n:
        # agent - boundary: the closest point of every edge
        Q, d = inst.region.edge_closest_points(P)
        ii, kk = np.nonzero(d < R[:, None])
        if ii.size:
            us.append(ii)
            vs.append(n + kk)
            lv.append(1.0 - d[ii, kk] / R[ii])
            cr.append(crossings(P[ii], Q[ii, kk], s, t))
            kd.append(np.full(ii.size, 1, dtype=np.int8))
            pt.append(Q[ii, kk])
        # agents outside the region touch the exterior at any level
        out = np.flatnonzero(inst.region.signed_distance(P) > 0)
        if out.size:
            us.append(out)
            vs.append(np.full(out.size, n + K))
            lv.append(np.ones(out.size))
            cr.append(np.zeros(out.size, dtype=np.int64))
            kd.append(np.full(out.size, 3, dtype=np.int8))
            pt.append(P[out])
        # agent - agent
        if n > 1:
            pairs = cKDTree(P).query_pairs(2.0 * float(R.max()), output_type="ndarray")
            if len(pairs):
                i, j = pairs[:, 0], pairs[:, 1]
                D = np.hypot(P[j, 0] - P[i, 0], P[j, 1] - P[i, 1])
                ok = D < R[i] + R[j]
                i, j, D = i[ok], j[ok], D[ok]
                us.append(i)
                vs.append(j)
                lv.append(1.0 - D / (R[i] + R[j]))
                cr.append(crossings(P[i], P[j], s, t))
                kd.append(np.full(i.size, 2, dtype=np.int8))
                pt.append(P[i] + (R[i] / (R[i] + R[j]))[:, None] * (P[j] - P[i]))
    return Links(n + K + 1, *(np.concatenate(x) for x in (us, vs, lv, cr, kd, pt)))


@dataclass(frozen=True)
class MinThreatModel:
    """The candidate levels of an instance: agent–agent, agent–boundary (per edge) and the
    start/destination threats, with the sizes of the sweep."""

    agents: int
    boundary_pieces: int
    pair_levels: np.ndarray
    boundary_levels: np.ndarray
    start_threat: float
    destination_threat: float


def build_min_threat(inst: MinThreatInstance) -> MinThreatModel:
    r"""Lexicographic bottleneck path (thesis §4.7, Theorem 1).

    Data: convex region :math:`M`, start :math:`p_0` (heading :math:`\alpha_0` or free),
    destination :math:`F`, turn radius :math:`R_{min}`, agents :math:`P_i` with radii
    :math:`R_i > R_{min}` and threat :math:`f_i(d) = \max(0, 1 - d/R_i)`.

    Problem::

        lexmin  ( max_{t, i} f_i(|p(t) - P_i|) ,  length(p) )
        over    curves p: [0, t_f] -> M,  p(0) = p0,  p'(0) = (cos a0, sin a0),  p(t_f) = F,
                |p'| = 1,  curvature <= 1 / R_min.

    Sublevel sets. With :math:`R_i(\theta) = R_i(1 - \theta)`,

        M(theta) = M  minus  the open disks B(P_i, R_i(theta)),

    is the set of points of threat :math:`\le \theta`; it grows with :math:`\theta`.

    Critical levels (where the connectivity of M(theta) can change):

        0;
        agent–agent   1 - D_ij / (R_i + R_j)   at  P_i + R_i/(R_i+R_j) (P_j - P_i),  if D_ij < R_i + R_j;
        agent–wall    1 - d(P_i, q) / R_i      at every local minimum q of the distance
                                               from P_i to the boundary of M (for a polygon the
                                               foot point on each edge, for a disk the nearest point);
        endpoints     T(p0), T(F)              when the start or the destination lies in a disk.

    Theorem 1 (part 1): the minimum threat theta* is the least critical level at which p0 and F
    are connected in M(theta*). mobopt finds it by one sweep: links between overlapping disks and
    between disks and the exterior, each with its signed crossing number with [p0, F]; theta* is
    the largest level of a link closing a cycle of non-zero crossing (a barrier).

    Theorem 1 (part 2): an optimal path is a shortest viable (heading-consistent) path in the
    extreme graph G(theta*): nodes are tangent points on the circles of radius R_i(theta*) and on
    the two initial turning circles of radius R_min, plus p0 and F; edges are the common tangent
    segments and the arcs between consecutive tangent points, all inside M(theta*). mobopt runs
    Dijkstra on a graph whose nodes carry the travel direction, so every path it finds is
    heading-consistent.
    """
    L = obstacle_links(inst)
    ts, tf = threat_at(inst, [inst.start, inst.destination])
    return MinThreatModel(
        inst.n,
        inst.region.n_edges,
        np.sort(L.level[L.kind == 2]),
        np.sort(L.level[L.kind == 1]),
        float(ts),
        float(tf),
    )


def formulation_builders(inst: MinThreatInstance):
    """The builder whose docstring ``show --formulation`` prints."""
    return [build_min_threat]


def build_min_threat_lp(inst: MinThreatInstance):
    """No LP/MPS model exists: the exact method enumerates critical levels and runs Dijkstra.

    Raises
    ------
    InstanceError
        Always, pointing to ``show --formulation`` and ``solve``.
    """
    raise InstanceError(
        "min-threat has no LP/MPS model to export: its exact method is a proven enumeration of critical "
        "threat levels (one connectivity sweep) followed by Dijkstra in the tangent graph; see "
        "`mobopt show INSTANCE --formulation` and `mobopt solve INSTANCE`",
        "export",
    )
