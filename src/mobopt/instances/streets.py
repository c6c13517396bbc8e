"""Street graphs: validated node/edge arrays, graphml reading, bounded shortest-path distances.

A street graph holds node ids (kept exactly as given), planar coordinates in metres, undirected
edges with positive lengths (m) and UE weights per node and time slot. Parallel and opposite edges
collapse to one edge with the shortest length; self-loops are dropped.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.lazy import lazy_import

sp = lazy_import("scipy.sparse")

__all__ = [
    "StreetGraph",
    "bounded_distances",
    "bounded_distance_blocks",
    "read_graphml",
    "DIST_TOL",
]

#: relative tolerance used when comparing a graph distance with a radius or beta
DIST_TOL = 1e-9


def _le(d, r):
    """d <= r with the shared tolerance (works on arrays)."""
    return d <= r * (1.0 + DIST_TOL) + DIST_TOL


@dataclass(frozen=True, eq=False)
class StreetGraph:
    """An undirected street graph with UE weights.

    Attributes
    ----------
    node_ids : tuple
        Node ids as given (int or str); index ``i`` of every array refers to ``node_ids[i]``.
    xy : ndarray, shape (n, 2)
        Planar coordinates in metres (projected when the source was longitude/latitude).
    edges : ndarray of int, shape (m, 2)
        Node indices of each undirected edge (u < v, no duplicates, no self-loops).
    lengths : ndarray, shape (m,)
        Edge lengths in metres (> 0).
    ue : ndarray, shape (n, T)
        UE weight of each node in each of T time slots (>= 0, may be fractional densities).
    source : dict, optional
        How the graph was given in YAML (``{"file": ..., ...}``), kept for round trips.
    """

    node_ids: tuple
    xy: np.ndarray
    edges: np.ndarray
    lengths: np.ndarray
    ue: np.ndarray
    source: dict | None = None

    @property
    def n(self) -> int:
        return len(self.node_ids)

    @property
    def n_slots(self) -> int:
        return int(self.ue.shape[1])

    @cached_property
    def index(self) -> dict:
        return {nid: i for i, nid in enumerate(self.node_ids)}

    def index_of(self, node_id) -> int | None:
        """Index of a node id; ids compare as given, then by their string form (YAML 3 vs '3')."""
        i = self.index.get(node_id)
        if i is None:
            i = self._str_index.get(str(node_id))
        return i

    @cached_property
    def _str_index(self) -> dict:
        return {str(nid): i for i, nid in enumerate(self.node_ids)}

    @cached_property
    def adjacency(self) -> sp.csr_array:
        """Symmetric sparse matrix of edge lengths."""
        u, v = self.edges[:, 0], self.edges[:, 1]
        rows = np.concatenate([u, v])
        cols = np.concatenate([v, u])
        vals = np.concatenate([self.lengths, self.lengths])
        return sp.csr_array((vals, (rows, cols)), shape=(self.n, self.n))

    @cached_property
    def bbox_area_km2(self) -> float:
        if self.n < 2:
            return 0.0
        span = self.xy.max(axis=0) - self.xy.min(axis=0)
        return float(span[0] * span[1] / 1e6)

    def within(
        self,
        cutoff_m: float,
        sources: Sequence[int] | np.ndarray | None = None,
        *,
        compact: bool = False,
    ):
        """All (source, node, distance) with graph distance <= cutoff, see :func:`bounded_distances`."""
        return bounded_distances(self.adjacency, cutoff_m, sources, compact=compact)

    @classmethod
    def build(
        cls, node_ids, xy, edge_list, ue, source=None, *, where: str = "street_graph"
    ) -> StreetGraph:
        """Validate raw arrays and collapse duplicate edges (shortest length kept)."""
        node_ids = tuple(node_ids)
        n = len(node_ids)
        if n == 0:
            raise InstanceError("the street graph has no nodes", f"{where}.nodes")
        if len(set(map(str, node_ids))) != n:
            seen = set()
            for nid in node_ids:
                if str(nid) in seen:
                    raise InstanceError(f"duplicate node id {nid!r}", f"{where}.nodes")
                seen.add(str(nid))
        xy = np.asarray(xy, dtype=float).reshape(n, 2)
        ue = np.asarray(ue, dtype=float)
        if ue.ndim == 1:
            ue = ue[:, None]
        e = np.asarray([(a, b) for a, b, _ in edge_list], dtype=np.int64).reshape(-1, 2)
        w = np.asarray([ln for _, _, ln in edge_list], dtype=float)
        return cls._collapse(node_ids, xy, e, w, ue, source)

    @classmethod
    def from_arrays(cls, node_ids, xy, edges, lengths, ue, source=None) -> StreetGraph:
        """:meth:`build` from validated arrays (node ids unique, ``edges`` an (m, 2) index array):
        the same collapse of duplicate edges, without per-edge Python objects."""
        ue = np.asarray(ue, dtype=float)
        return cls._collapse(
            tuple(node_ids),
            np.asarray(xy, dtype=float).reshape(-1, 2),
            np.asarray(edges, dtype=np.int64).reshape(-1, 2),
            np.asarray(lengths, dtype=float),
            ue[:, None] if ue.ndim == 1 else ue,
            source,
        )

    @classmethod
    def _collapse(cls, node_ids, xy, e, w, ue, source) -> StreetGraph:
        keep = e[:, 0] != e[:, 1]
        e, w = e[keep], w[keep]
        e = np.sort(e, axis=1)
        if len(e):
            order = np.lexsort((w, e[:, 1], e[:, 0]))
            e, w = e[order], w[order]
            first = np.ones(len(e), dtype=bool)
            first[1:] = np.any(e[1:] != e[:-1], axis=1)
            e, w = e[first], w[first]
        return cls(node_ids, xy, e, w, ue, source)


def bounded_distances(
    adjacency: sp.csr_array,
    cutoff_m: float,
    sources=None,
    *,
    chunk_pairs: int = 20_000,
    compact: bool = False,
):
    r"""Graph distances up to a cutoff from each source, without all-pairs work.

    Exactly what one Dijkstra per source stopped at ``cutoff_m`` (with the shared tolerance)
    returns, computed for a block of sources at a time with vectorised numpy label correcting:
    every round relaxes the out-edges of the (source, node) labels improved in the previous
    round, keeps candidates within the cutoff, the smallest one per (source, node), and the
    labels that improve. With positive edge lengths the rounded distances
    :math:`d(v)=\min_u \mathrm{fl}(d(u)+\ell_{uv})`, :math:`d(s)=0`, have a unique fixed point,
    so the labels end bit for bit equal to Dijkstra's, and the output is sorted as Dijkstra
    settles nodes (by source in the given order, then distance, then node index).

    Parameters
    ----------
    adjacency : sparse (n, n)
        Edge lengths (> 0); row u holds the edges leaving u.
    cutoff_m : float
    sources : sequence of int, optional
        Default: every node, in index order. Repeated sources give repeated blocks.
    chunk_pairs : int
        Aim for about this many (source, node) labels per block (memory and cache size;
        the result does not depend on it).
    compact : bool
        Return ``rows`` and ``cols`` as int32 when the graph has fewer than 2**31 nodes (each
        block is narrowed before the blocks are joined: a third less memory at the peak).

    Returns
    -------
    rows, cols : ndarray of int64 (int32 with ``compact``)
        Source index and reached node index (each source reaches itself at distance 0).
    dist : ndarray of float64

    Notes
    -----
    Work is that of Bellman-Ford restricted to the balls of radius ``cutoff_m``: a label is
    re-expanded only when it improves, which on street graphs happens a few times at most. It
    holds numpy arrays instead of Python lists; its speed against a per-source heap Dijkstra and
    SciPy's is measured in docs/benchmarks/drones.md.
    """
    n = adjacency.shape[0]
    index_dtype = np.int32 if compact and n < 2**31 else np.int64
    out_r, out_c, out_d = [], [], []
    for rows, cols, dist in bounded_distance_blocks(
        adjacency, cutoff_m, sources, chunk_pairs=chunk_pairs
    ):
        out_r.append(rows.astype(index_dtype, copy=False))
        out_c.append(cols.astype(index_dtype, copy=False))
        out_d.append(dist)
    if not out_r:
        return (
            np.zeros(0, dtype=index_dtype),
            np.zeros(0, dtype=index_dtype),
            np.zeros(0, dtype=float),
        )
    if len(out_r) == 1:
        return out_r[0], out_c[0], out_d[0]
    rows = np.concatenate(out_r)
    out_r.clear()
    cols = np.concatenate(out_c)
    out_c.clear()
    dist = np.concatenate(out_d)
    return rows, cols, dist


def bounded_distance_blocks(
    adjacency: sp.csr_array,
    cutoff_m: float,
    sources=None,
    *,
    chunk_pairs: int = 20_000,
    ordered: bool = True,
):
    """:func:`bounded_distances` one block of consecutive sources at a time: yields ``(rows, cols,
    dist)`` (int64, int64, float64) per block, in source order; joined, the blocks are exactly
    what :func:`bounded_distances` returns. A caller that reduces each block (to the pairs within
    several radii, say) never holds every triple at once. ``ordered=False`` leaves each source's
    labels by node index instead of in Dijkstra's settling order (the same labels; no sort)."""
    a = sp.csr_array(adjacency)
    n = a.shape[0]
    indptr = a.indptr.astype(np.int64)
    indices = a.indices.astype(np.int64)
    weights = a.data.astype(float)
    degree = np.diff(indptr)
    limit = cutoff_m * (1.0 + DIST_TOL) + DIST_TOL
    if sources is None:
        srcs = np.arange(n, dtype=np.int64)
    else:
        srcs = np.asarray([int(s) for s in sources], dtype=np.int64).reshape(-1)
        if srcs.size and (srcs.min() < 0 or srcs.max() >= n):
            raise IndexError(f"source index out of range for a graph of {n} nodes")
    pos, per_source = 0, 64.0
    while pos < srcs.size:
        size = int(max(1, min(srcs.size - pos, chunk_pairs // max(per_source, 1.0))))
        block = srcs[pos : pos + size]
        p, v, d = _bounded_block(block, n, indptr, indices, weights, degree, limit, ordered)
        per_source = max(1.0, p.size / size)
        yield block[p], v, d
        pos += size


def _bounded_block(block, n, indptr, indices, weights, degree, limit, ordered: bool = True):
    """Labels of one block of sources: (position in block, node, distance), Dijkstra order
    (``ordered``) or by node index."""
    m = block.size
    pos = np.arange(m, dtype=np.int64)
    # labels keyed by position * n + node, kept sorted by key
    key_all = pos * n + block  # sorted: positions increase and nodes are < n
    d_all = np.zeros(m)
    f_pos, f_node, f_d = pos, block, np.zeros(m)
    while f_pos.size:
        deg = degree[f_node]
        total = int(deg.sum())
        if total == 0:
            break
        owner = np.repeat(np.arange(f_pos.size), deg)
        offset = np.arange(total) - np.repeat(np.cumsum(deg) - deg, deg)
        j = indptr[f_node][owner] + offset
        nd = f_d[owner] + weights[j]
        ok = nd <= limit
        key = (f_pos[owner] * n + indices[j])[ok]
        nd = nd[ok]
        if key.size == 0:
            break
        o = np.argsort(key)
        key, nd = key[o], nd[o]
        first = np.ones(key.size, dtype=bool)
        first[1:] = key[1:] != key[:-1]
        starts = np.flatnonzero(first)
        nd = np.minimum.reduceat(nd, starts)
        key = key[starts]
        at = np.searchsorted(key_all, key)
        atc = np.minimum(at, key_all.size - 1)
        known = key_all[atc] == key
        better = ~known | (nd < d_all[atc])
        upd = known & better
        d_all[atc[upd]] = nd[upd]
        new = ~known
        if new.any():
            key_all = np.insert(key_all, at[new], key[new])
            d_all = np.insert(d_all, at[new], nd[new])
        key, nd = key[better], nd[better]
        f_pos, f_node, f_d = key // n, key % n, nd
    p, v = key_all // n, key_all % n
    if not ordered:  # by source, then node index (the order the labels are kept in)
        return p, v, d_all
    o = np.lexsort((v, d_all, p))
    return p[o], v[o], d_all[o]


def _lonlat_to_xy(lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
    """Equirectangular projection to metres around the centroid (for plots and Euclidean checks)."""
    r = 6_371_008.8
    lat0 = math.radians(float(np.mean(lat)))
    x = np.radians(lon - np.mean(lon)) * r * math.cos(lat0)
    y = np.radians(lat - np.mean(lat)) * r
    return np.column_stack([x, y])


def _graphml_duplicate_ids(path: Path, where: str) -> None:
    """networkx merges two ``<node>`` elements of one id into one node: refuse that instead."""
    import xml.etree.ElementTree as ET

    seen: set[str] = set()
    try:
        for _, el in ET.iterparse(path, events=("end",)):
            if el.tag.rsplit("}", 1)[-1] == "node":
                nid = el.get("id")
                if nid in seen:
                    raise InstanceError(
                        f"graphml {path.name}: duplicate node id {nid!r}", f"{where}.file"
                    )
                seen.add(nid)
            el.clear()
    except ET.ParseError:
        return  # networkx reports the XML error itself


def read_graphml(
    path: str | os.PathLike,
    *,
    length_attribute: str = "length",
    ue_attribute: str | None = None,
    x_attribute: str = "x",
    y_attribute: str = "y",
    lonlat: bool | None = None,
    where: str,
):
    """Read an (OSMnx-style) graphml street network.

    Returns node ids, planar xy (m), edge list (u_idx, v_idx, length) and the UE column (or None).
    Longitude/latitude coordinates (detected from the graph's ``crs`` or the value ranges, or forced
    with ``lonlat``) are projected to metres; lengths always come from ``length_attribute``.
    """
    import networkx as nx

    path = Path(path)
    try:
        g = nx.read_graphml(path)
    except FileNotFoundError:
        raise InstanceError(f"graphml file not found: {path}", f"{where}.file") from None
    except Exception as exc:  # XML or graphml structure errors
        raise InstanceError(
            f"unreadable graphml {path.name}: {exc.__class__.__name__}: {exc}", f"{where}.file"
        ) from None
    _graphml_duplicate_ids(path, where)
    ids = list(g.nodes())
    if not ids:
        raise InstanceError(
            f"graphml {path.name} has no nodes (a street graph needs at least one)", f"{where}.file"
        )
    index = {nid: i for i, nid in enumerate(ids)}

    def num(value, what, key):
        try:
            out = float(value)
        except (TypeError, ValueError):
            raise InstanceError(
                f"{what} {value!r} is not a number in {path.name}", f"{where}.{key}"
            ) from None
        if not math.isfinite(out):
            raise InstanceError(f"{what} {value!r} is not finite in {path.name}", f"{where}.{key}")
        return out

    try:
        x = np.array(
            [num(g.nodes[v][x_attribute], f"node {v} {x_attribute}", "x_attribute") for v in ids]
        )
        y = np.array(
            [num(g.nodes[v][y_attribute], f"node {v} {y_attribute}", "y_attribute") for v in ids]
        )
    except KeyError as exc:
        raise InstanceError(
            f"a node has no attribute {exc.args[0]!r} in {path.name}", f"{where}.x_attribute"
        ) from None
    if lonlat is None:
        crs = str(g.graph.get("crs", "")).lower().replace(" ", "")
        if "utm" in crs or "'units':'m'" in crs or "+units=m" in crs:
            lonlat = False  # projected (a WGS84 datum does not make it geographic)
        elif "4326" in crs or "longlat" in crs or "latlong" in crs:
            lonlat = True
        else:  # no usable crs: degrees only if every value is a plausible longitude/latitude
            lonlat = bool(
                np.all(np.abs(x) <= 180)
                and np.all(np.abs(y) <= 90)
                and np.ptp(x) < 5
                and np.ptp(y) < 5
            )
    xy = _lonlat_to_xy(x, y) if lonlat else np.column_stack([x, y])
    edges = []
    for u, v, data in g.edges(data=True):
        if length_attribute not in data:
            raise InstanceError(
                f"edge {u}-{v} has no attribute {length_attribute!r} in {path.name}",
                f"{where}.length_attribute",
            )
        ln = num(data[length_attribute], f"edge {u}-{v} length", "length_attribute")
        if u == v:
            continue
        if ln <= 0:
            raise InstanceError(
                f"edge {u}-{v} has length {ln} (must be > 0) in {path.name}",
                f"{where}.length_attribute",
            )
        edges.append((index[u], index[v], ln))
    ue = None
    if ue_attribute:
        try:
            ue = np.array(
                [
                    num(g.nodes[v].get(ue_attribute, 0.0), f"node {v} UE weight", "ue_attribute")
                    for v in ids
                ]
            )
        except InstanceError:
            raise
        if np.any(ue < 0):
            raise InstanceError(f"negative UE weight in {path.name}", f"{where}.ue_attribute")
    return ids, xy, edges, ue


def bfs_connected(adjacency: sp.csr_array) -> int:
    """Number of connected components (for summaries)."""
    from scipy.sparse.csgraph import connected_components

    return int(connected_components(adjacency, directed=False)[0])
