r"""Topology-preserving maps (TPM) from hop counts (thesis ch. 3, eqs. 1-3, 8, 26-27).

A node knows only how many hops it is from each of :math:`m` anchors: its virtual coordinates
(VC), the row of the :math:`n \times m` matrix :math:`P`. With the anchors' own rows
:math:`AN = U_A S_A V_A^T` (an :math:`m \times m` SVD), the topology coordinates (TC) of every
node are the second and third columns of :math:`P V_A` (the first is close to constant: it is
the direction of the all-ones vector, the "size" of a VC row, and carries no direction).

The sink is no node: its VC is the mean of the VCs of the nodes around it (eq. 8), so its TC is
that mean times :math:`V_A`, columns 2-3. A point of the map is sent back to the field by the
mean physical position of its :math:`k` nearest nodes in the map (eqs. 26-27).

Functions here take plain arrays: ``xy`` (n, 2) positions (used only to build the radio graph
and for the back-map), ``radio_range`` in the unit of ``xy``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "radio_graph",
    "hop_counts",
    "connected",
    "ens_anchors",
    "topology_coordinates",
    "TopologyMap",
    "build_tpm",
    "sink_virtual_coordinates",
]


def radio_graph(xy, radio_range: float):
    """The unit-disk graph: an edge between every two nodes at most ``radio_range`` apart.

    Returns a symmetric ``scipy.sparse.csr_array`` of ones (n x n), built with a k-d tree in
    O(n log n + edges)."""
    from scipy.sparse import coo_array
    from scipy.spatial import cKDTree

    xy = np.asarray(xy, dtype=float)
    n = len(xy)
    pairs = cKDTree(xy).query_pairs(float(radio_range), output_type="ndarray")
    i = np.concatenate([pairs[:, 0], pairs[:, 1]]) if len(pairs) else np.zeros(0, dtype=np.int64)
    j = np.concatenate([pairs[:, 1], pairs[:, 0]]) if len(pairs) else np.zeros(0, dtype=np.int64)
    return coo_array((np.ones(len(i)), (i, j)), shape=(n, n)).tocsr()


def hop_counts(graph, sources) -> np.ndarray:
    """Breadth-first hop counts from each source: an array (len(sources), n), ``inf`` where a
    node cannot be reached (``scipy.sparse.csgraph.shortest_path`` with ``unweighted=True``)."""
    from scipy.sparse.csgraph import shortest_path

    src = np.atleast_1d(np.asarray(sources, dtype=np.int64))
    return np.atleast_2d(shortest_path(graph, method="D", unweighted=True, indices=src))


def connected(graph) -> tuple[int, np.ndarray]:
    """(number of connected components, component label of every node)."""
    from scipy.sparse.csgraph import connected_components

    return connected_components(graph, directed=False)


def ens_anchors(graph, count: int, *, start: int = 0) -> np.ndarray:
    r"""``count`` anchors chosen at the extremes of the network, by hop distance only.

    The rule (an extreme-node search in the spirit of the thesis's ENS reference): from the
    node ``start``, the first anchor is the node farthest from it in hops; every next anchor is
    the node whose hop distance to the nearest anchor chosen so far is largest (farthest-point
    traversal; ties go to the largest sum of hop distances to the chosen anchors, the more
    extreme node, then to the lowest index). On a connected graph this puts the first anchors at
    the ends of the network's diameter and the following ones in its other extreme corners, as
    ENS does, and uses only what the nodes know (hop counts): ``count`` breadth-first searches.
    """
    n = graph.shape[0]
    if not 1 <= count <= n:
        raise ValueError(f"anchor count must be in 1..{n}, got {count}")
    d = hop_counts(graph, [start])[0]
    if not np.all(np.isfinite(d)):
        raise ValueError("the radio graph is disconnected: hop counts cannot reach every node")
    first = int(np.argmax(d))
    anchors = [first]
    nearest = hop_counts(graph, [first])[0]
    total = nearest.copy()
    while len(anchors) < count:
        best = nearest.max()
        if best == 0:
            raise ValueError(f"only {len(anchors)} distinct anchors exist")
        tied = np.flatnonzero(nearest == best)
        nxt = int(tied[np.argmax(total[tied])])
        anchors.append(nxt)
        row = hop_counts(graph, [nxt])[0]
        nearest = np.minimum(nearest, row)
        total = total + row
    return np.asarray(anchors, dtype=np.int64)


def topology_coordinates(vc, anchors) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""TCs of all nodes from their VCs (eqs. 1-3).

    ``vc`` is (n, m) (hop counts to the m anchors, columns in anchor order), ``anchors`` the
    node indices of the anchors. Returns ``(tc (n, 2), V (m, m), singular_values (m,))`` with
    :math:`AN = vc[anchors] = U S V^T` and ``tc = (vc V)[:, 1:3]``. ``m >= 3`` is needed.

    The SVD fixes each singular vector only up to sign, and a repeated singular value only up to
    a rotation of its subspace; the map is then defined up to that rotation or reflection, which
    keeps every distance. Signs are made deterministic here (largest entry of each column of V
    positive).
    """
    vc = np.asarray(vc, dtype=float)
    anchors = np.asarray(anchors, dtype=np.int64)
    m = vc.shape[1]
    if m < 3:
        raise ValueError(f"topology coordinates need at least 3 anchors, got {m}")
    an = vc[anchors]
    _, s, vt = np.linalg.svd(an)
    v = vt.T.copy()
    flip = np.sign(v[np.argmax(np.abs(v), axis=0), np.arange(m)])
    v *= np.where(flip == 0, 1.0, flip)
    return (vc @ v)[:, 1:3], v, s


def sink_virtual_coordinates(vc, neighbours) -> np.ndarray:
    """The sink's VC (eq. 8): the mean VC row of the nodes that surround it."""
    idx = np.asarray(neighbours, dtype=np.int64)
    if idx.size == 0:
        raise ValueError("the sink has no neighbour to take virtual coordinates from")
    return np.asarray(vc, dtype=float)[idx].mean(axis=0)


@dataclass
class TopologyMap:
    """A built TPM of one deployment.

    Attributes
    ----------
    xy : (n, 2) physical positions; ``tc`` : (n, 2) topology coordinates (after ``scale``)
    vc : (n, m) hop counts to the anchors; ``anchors`` : (m,) node indices
    v : (m, m) right singular vectors of the anchors' VC matrix; ``singular_values`` : (m,)
    scale : factor applied to the raw TCs (1 for the thesis's raw map)
    """

    xy: np.ndarray
    vc: np.ndarray
    anchors: np.ndarray
    v: np.ndarray
    singular_values: np.ndarray
    tc: np.ndarray
    scale: float = 1.0

    def __post_init__(self):
        from scipy.spatial import cKDTree

        self._tree_tc = cKDTree(self.tc)
        self._tree_xy = cKDTree(self.xy)

    @property
    def tree_tc(self):
        """k-d tree over the topology coordinates."""
        return self._tree_tc

    @property
    def tree_xy(self):
        """k-d tree over the physical positions."""
        return self._tree_xy

    def tc_of_vc(self, vc_row) -> np.ndarray:
        """TC of a (possibly non-integer) VC row: ``scale * (row V)[1:3]``."""
        return self.scale * (np.asarray(vc_row, dtype=float) @ self.v)[1:3]

    def sink_tc(self, point, radius: float) -> tuple[np.ndarray, int]:
        """The sink's TC at physical ``point`` (eq. 8): the mean VC of the nodes within ``radius``
        of it (the nearest node alone when there is none). Returns ``(tc (2,), neighbours)``."""
        idx = self._tree_xy.query_ball_point(np.asarray(point, dtype=float), float(radius))
        if not idx:
            idx = [int(self._tree_xy.query(np.asarray(point, dtype=float))[1])]
        return self.tc_of_vc(sink_virtual_coordinates(self.vc, idx)), len(idx)

    def back_map(self, points, k: int = 3) -> np.ndarray:
        """Physical positions of map points (eqs. 26-27): the mean position of the ``k`` nearest
        nodes in the map. ``points`` (2,) or (q, 2); returns the same shape."""
        pts = np.asarray(points, dtype=float)
        one = pts.ndim == 1
        pts = np.atleast_2d(pts)
        k = int(min(max(k, 1), len(self.tc)))
        _, idx = self._tree_tc.query(pts, k=k)
        idx = np.asarray(idx).reshape(len(pts), k)
        out = self.xy[idx].mean(axis=1)
        return out[0] if one else out


def build_tpm(
    xy, radio_range: float, anchors, *, scale: str | float = "raw", graph=None
) -> TopologyMap:
    r"""Build the TPM of a deployment.

    Parameters
    ----------
    xy : (n, 2) positions; radio_range : unit-disk radius of the radio graph
    anchors : node indices (m >= 3)
    scale : ``"raw"`` (the thesis: TCs as the SVD gives them, in "hop-like" units),
        ``"links"`` (TCs multiplied so that the mean TC length of a radio link equals
        ``radio_range``, which puts the map in metres-like units so that a sensing range in metres
        means about as much in the map; uses only the radio range, no position), or a number.
    graph : the radio graph when already built.
    """
    xy = np.asarray(xy, dtype=float)
    g = radio_graph(xy, radio_range) if graph is None else graph
    anchors = np.asarray(anchors, dtype=np.int64)
    vc = hop_counts(g, anchors).T
    if not np.all(np.isfinite(vc)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(vc), axis=1))[0])
        raise ValueError(f"node {bad} cannot reach every anchor (the radio graph is disconnected)")
    tc, v, s = topology_coordinates(vc, anchors)
    if scale == "raw":
        factor = 1.0
    elif scale == "links":
        coo = g.tocoo()
        mask = coo.row < coo.col
        lengths = np.hypot(*(tc[coo.row[mask]] - tc[coo.col[mask]]).T)
        mean = float(lengths.mean()) if lengths.size else 0.0
        factor = float(radio_range) / mean if mean > 0 else 1.0
    else:
        factor = float(scale)
    return TopologyMap(xy, vc, anchors, v, s, tc * factor, factor)
