r"""Unequal-cluster routing with a bus-mounted mobile sink (thesis ch. 5): the data.

``n`` static sensors lie in a rectangular field; a mobile sink (MS) rides a bus along a fixed
polyline and hears a sensor within ``ms_range`` of it. The protocol (simulated one layer up, in
:mod:`mobopt.solvers.cluster_protocol`) floods hop counts once, then re-clusters the network every
``rounds_per_cycle`` data rounds. This module holds the validated instance, the quantities every
method derives from it the same way (hop counts, neighbour counts, relative densities, cover
ranges, distances to the route), the seeded layouts, the YAML reader and writer, and the
independent energy ledger :func:`evaluate_cluster_protocol`.

Instance YAML::

    problem: cluster-protocol
    field: {width: 100, height: 100}
    nodes: [{id: 0, x: 12.5, y: 40.0}, ...]      # or
    generate: {count: 250, layout: uniform, seed: 1}   # uniform | non-uniform | two-blobs
    route: [[0, 0], [100, 0]]                    # the bus route (polyline)
    ms_range: 30
    protocol: {alpha: 0.4, R0: 30, beta: 0.1, gamma: 2, rounds_per_cycle: 30,
               cover_range: corrected, tie_break: id,
               data_bits: 4000, control_bits: 400, initial_energy: 1.0, max_rounds: 20000}
    radio: {e_elec: 5.0e-8, e_fs: 1.0e-11, e_mp: 1.3e-15, e_sens: 1.0e-9, e_aggr: 5.0e-9,
            d0: crossover}                        # or thesis (87 m) or a number

Route default. The thesis does not give the bus route in its 100 m x 100 m field. mobopt's
default is the bottom edge, ``[[0, 0], [100, 0]]``, with ``ms_range`` 30 m (the thesis's MS
range): nodes are then 1 to 4 hops from the MS at R0 = 30 m, so the hop term of the cover range
has several levels to act on. A route through the middle would leave only 1 or 2 levels.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Evaluation
from mobopt.instances.schema import Fields
from mobopt.physics.energy import D0_THESIS, RadioEnergy

__all__ = [
    "PROBLEM_ID",
    "LAYOUTS",
    "COVER_RULES",
    "TIE_BREAKS",
    "Protocol",
    "ClusterProtocolInstance",
    "generate_layout",
    "point_polyline_distance",
    "cover_ranges",
    "competition_ranges",
    "read_cluster_protocol",
    "write_cluster_protocol",
    "generate_cluster_protocol",
    "summarize_cluster_protocol",
    "evaluate_cluster_protocol",
    "ledger",
    "VARIANTS",
    "MS",
]

PROBLEM_ID = "cluster-protocol"
LAYOUTS = ("uniform", "non-uniform", "two-blobs")
COVER_RULES = ("corrected", "thesis")
TIE_BREAKS = ("id", "strict")
#: Protocols whose runs the ledger can replay.
VARIANTS = ("corrected", "thesis", "eeuc", "leach")
#: The index that stands for the mobile sink in ``next`` lists.
MS = -1
#: Probability of becoming a tentative head in the EEUC baseline (Li et al. 2005 leave it free).
EEUC_PROBABILITY = 0.4
#: Share of cluster heads per cycle in the LEACH baseline.
LEACH_P = 0.05
#: Relative tolerance of the ledger's energy comparisons.
ENERGY_RTOL = 1e-9


@dataclass(frozen=True)
class Protocol:
    """Protocol parameters (thesis Table of parameters and §5.4 defaults).

    ``cover_range`` is ``"corrected"`` (default), ``"thesis"`` (eq. cover_range as printed) or a
    number (one fixed range in m for every node). ``tie_break`` is ``"id"`` (equal energies: the
    lower index wins) or ``"strict"`` (Algorithm 1 as printed: ``e_j < e_i`` strictly).
    """

    alpha: float = 0.4
    R0: float = 30.0
    beta: float = 0.1
    gamma: float = 2.0
    rounds_per_cycle: int = 30
    cover_range: Any = "corrected"
    tie_break: str = "id"
    data_bits: float = 4000.0
    control_bits: float = 400.0
    initial_energy: float = 1.0
    max_rounds: int = 20000

    def __post_init__(self):
        def bad(key, msg):
            return InstanceError(msg, f"protocol.{key}")

        if not (0.0 <= self.alpha <= 1.0):
            raise bad("alpha", f"must lie in [0, 1], got {self.alpha!r}")
        if not (self.R0 > 0 and math.isfinite(self.R0)):
            raise bad("R0", f"must be a positive finite number, got {self.R0!r}")
        if not (self.beta >= 0 and math.isfinite(self.beta)):
            raise bad("beta", f"must be >= 0, got {self.beta!r}")
        if not (self.gamma >= 1 and math.isfinite(self.gamma)):
            raise bad("gamma", f"must be >= 1 (the thesis's range factor), got {self.gamma!r}")
        if not (isinstance(self.rounds_per_cycle, int) and self.rounds_per_cycle >= 1):
            raise bad("rounds_per_cycle", f"must be an integer >= 1, got {self.rounds_per_cycle!r}")
        if isinstance(self.cover_range, str):
            if self.cover_range not in COVER_RULES:
                raise bad(
                    "cover_range",
                    f"must be corrected, thesis or a number > 0; got {self.cover_range!r}",
                )
        elif not (
            isinstance(self.cover_range, (int, float))
            and not isinstance(self.cover_range, bool)
            and math.isfinite(self.cover_range)
            and self.cover_range > 0
        ):
            raise bad(
                "cover_range",
                f"must be corrected, thesis or a number > 0; got {self.cover_range!r}",
            )
        if self.tie_break not in TIE_BREAKS:
            raise bad("tie_break", f"must be id or strict; got {self.tie_break!r}")
        for key in ("data_bits", "control_bits", "initial_energy"):
            v = getattr(self, key)
            if not (v > 0 and math.isfinite(v)):
                raise bad(key, f"must be a positive finite number, got {v!r}")
        if not (isinstance(self.max_rounds, int) and 1 <= self.max_rounds <= 10_000_000):
            raise bad("max_rounds", f"must be an integer in [1, 10000000], got {self.max_rounds!r}")

    def to_dict(self) -> dict:
        return {
            k: getattr(self, k)
            for k in (
                "alpha",
                "R0",
                "beta",
                "gamma",
                "rounds_per_cycle",
                "cover_range",
                "tie_break",
                "data_bits",
                "control_bits",
                "initial_energy",
                "max_rounds",
            )
        }


def point_polyline_distance(xy: np.ndarray, route: np.ndarray) -> np.ndarray:
    """Distance (m) of every point of ``xy`` (n, 2) to the polyline ``route`` (k, 2)."""
    xy = np.asarray(xy, float).reshape(-1, 2)
    a, b = route[:-1], route[1:]
    ab = b - a
    L2 = np.einsum("ij,ij->i", ab, ab)
    best = np.full(len(xy), np.inf)
    for s in range(len(a)):
        if L2[s] == 0.0:
            d = np.hypot(*(xy - a[s]).T)
        else:
            t = np.clip(((xy - a[s]) @ ab[s]) / L2[s], 0.0, 1.0)
            d = np.hypot(*(xy - (a[s] + t[:, None] * ab[s])).T)
        best = np.minimum(best, d)
    return best


#: Bytes per unordered pair of nodes within range while the unit-disk graph is built (the pair
#: array, both directions, the COO and CSR copies): 4.5 GB peak for 5.6e7 pairs at 20,000 nodes.
BYTES_PER_PAIR = 100.0


def pairs_within_bound(xy: np.ndarray, r: float) -> float:
    """An upper bound on the number of unordered pairs of points closer than ``r``, in O(n):
    the points binned into r x r cells, every pair within ``r`` lies in one cell or two touching
    ones, so it is at most sum_c n_c (n_c - 1) / 2 + sum over touching cells n_c n_d."""
    xy = np.asarray(xy, float)
    n = len(xy)
    if n < 2 or not (r > 0):
        return 0.0
    lo = xy.min(axis=0)
    span = xy.max(axis=0) - lo
    if not np.isfinite(span).all():
        return float(n) * (n - 1) / 2
    side = max(float(r), float(span.max()) / 1e6)  # larger cells keep the bound valid
    if not np.isfinite(side):
        return float(n) * (n - 1) / 2
    cells = np.floor((xy - lo) / side).astype(np.int64)
    width = int(cells[:, 1].max()) + 3
    key = (cells[:, 0] + 1) * width + (cells[:, 1] + 1)
    uniq, counts = np.unique(key, return_counts=True)
    c = counts.astype(float)
    total = float((c * (c - 1) / 2).sum())
    for dx, dy in ((1, -1), (1, 0), (1, 1), (0, 1)):  # each touching pair of cells once
        other = uniq + dx * width + dy
        pos = np.searchsorted(uniq, other)
        pos[pos >= len(uniq)] = 0
        hit = uniq[pos] == other
        total += float((c[hit] * c[pos[hit]]).sum())
    return min(total, float(n) * (n - 1) / 2)


def check_pair_memory(n: int, pairs: float, r: float, field: str = "nodes") -> None:
    """Refuse (exit 2, with the estimate) a unit-disk graph whose pair lists cannot fit."""
    from mobopt.core.limits import check_memory

    check_memory(
        BYTES_PER_PAIR * pairs,
        f"the neighbour lists of {n:,} nodes (up to ~{pairs:.3g} pairs within {r:g} m)",
        field,
    )


def generate_layout(count: int, layout: str, width: float, height: float, seed) -> np.ndarray:
    """Seeded node positions (count, 2).

    ``uniform``: uniform on the field. ``non-uniform``: the left half twice as dense as the right
    (2/3 of the nodes uniform on the left half, 1/3 on the right), the thesis's Scenario 2 in
    words. ``two-blobs``: two Gaussian groups (sigma = 1/8 of the width) centred at 1/4 and 3/4 of
    the width, mid height, redrawn until inside the field.
    """
    rng = np.random.default_rng(seed)
    if layout == "uniform":
        return np.column_stack([rng.uniform(0, width, count), rng.uniform(0, height, count)])
    if layout == "non-uniform":
        left = int(round(2 * count / 3))
        xl = rng.uniform(0, width / 2, left)
        xr = rng.uniform(width / 2, width, count - left)
        x = np.concatenate([xl, xr])
        y = rng.uniform(0, height, count)
        order = rng.permutation(count)
        return np.column_stack([x[order], y[order]])
    if layout == "two-blobs":
        out = np.empty((0, 2))
        sigma = width / 8
        centres = np.array([[width / 4, height / 2], [3 * width / 4, height / 2]])
        while len(out) < count:
            c = centres[rng.integers(0, 2, 2 * count)]
            p = c + rng.normal(0, sigma, (2 * count, 2))
            ok = (p[:, 0] >= 0) & (p[:, 0] <= width) & (p[:, 1] >= 0) & (p[:, 1] <= height)
            out = np.vstack([out, p[ok]])
        return out[:count]
    raise InstanceError(f"must be one of {', '.join(LAYOUTS)}; got {layout!r}", "generate.layout")


@dataclass(frozen=True, eq=False)
class ClusterProtocolInstance:
    """A validated cluster-protocol instance.

    Attributes
    ----------
    xy : ndarray (n, 2)
        Node positions (m).
    ids : tuple
        Node ids as given (ints or strings); ``range(n)`` for generated layouts.
    width, height : float
        The field (m); every node lies inside ``[0, width] x [0, height]``.
    route : ndarray (k, 2)
        The bus route, k >= 2 points, positive length.
    ms_range : float
        Range of the mobile sink (m).
    protocol : Protocol
    radio : RadioEnergy
    generated : mapping or None
        ``{count, layout, seed}`` when the nodes came from a layout (written back as such).
    """

    xy: np.ndarray
    ids: tuple
    width: float
    height: float
    route: np.ndarray
    ms_range: float
    protocol: Protocol = field(default_factory=Protocol)
    radio: RadioEnergy = field(default_factory=RadioEnergy)
    generated: Mapping[str, Any] | None = None
    name: str = "unnamed"
    seed: int | None = None
    problem: str = field(default=PROBLEM_ID, init=False)

    def __post_init__(self):
        for key, v in (
            ("field.width", self.width),
            ("field.height", self.height),
            ("ms_range", self.ms_range),
        ):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InstanceError(f"must be a positive finite number, got {v!r}", key)
        xy = np.asarray(self.xy, float)
        if xy.ndim != 2 or xy.shape[1] != 2 or len(xy) == 0:
            raise InstanceError("at least one node is needed", "nodes")
        if len(self.ids) != len(xy):
            raise InstanceError("one id per node", "nodes")
        if len(set(self.ids)) != len(self.ids):
            raise InstanceError("node ids must be unique", "nodes")
        outside = np.flatnonzero(
            ~np.isfinite(xy).all(1)
            | (xy[:, 0] < 0)
            | (xy[:, 0] > self.width)
            | (xy[:, 1] < 0)
            | (xy[:, 1] > self.height)
        )
        if outside.size:
            i = int(outside[0])
            raise InstanceError(
                f"node {self.ids[i]!r} at ({xy[i, 0]:g}, {xy[i, 1]:g}) lies outside the field "
                f"[0, {self.width:g}] x [0, {self.height:g}]",
                f"nodes[{i}]",
            )
        route = np.asarray(self.route, float)
        if route.ndim != 2 or route.shape[1] != 2 or len(route) < 2:
            raise InstanceError("the route needs at least two [x, y] points", "route")
        if not np.isfinite(route).all():
            raise InstanceError("route points must be finite", "route")
        if float(np.hypot(*np.diff(route, axis=0).T).sum()) <= 0:
            raise InstanceError("the route has zero length (all its points coincide)", "route")
        object.__setattr__(self, "xy", xy)
        object.__setattr__(self, "route", route)
        reach = max(self.protocol.R0, self.ms_range)
        check_pair_memory(len(xy), pairs_within_bound(xy, reach), reach)
        if not self.reachable.any():
            raise InstanceError(
                f"no node is within ms_range = {self.ms_range:g} m of the route, so the MS "
                "hears nobody",
                "route",
            )

    # -- derived data, computed once ------------------------------------------------------------
    @property
    def n(self) -> int:
        return len(self.xy)

    @cached_property
    def route_distance(self) -> np.ndarray:
        """Each node's closest approach to the bus route (m): the length of a link to the MS."""
        return point_polyline_distance(self.xy, self.route)

    @cached_property
    def route_length(self) -> float:
        return float(np.hypot(*np.diff(self.route, axis=0).T).sum())

    @cached_property
    def neighbours(self):
        """Symmetric CSR adjacency of the unit-disk graph of range R0 (scipy.sparse)."""
        from scipy.sparse import coo_matrix
        from scipy.spatial import cKDTree

        pairs = cKDTree(self.xy).query_pairs(self.protocol.R0, output_type="ndarray")
        n = self.n
        i = np.concatenate([pairs[:, 0], pairs[:, 1]]) if len(pairs) else np.zeros(0, int)
        j = np.concatenate([pairs[:, 1], pairs[:, 0]]) if len(pairs) else np.zeros(0, int)
        return coo_matrix((np.ones(len(i)), (i, j)), shape=(n, n)).tocsr()

    @cached_property
    def neighbour_count(self) -> np.ndarray:
        """n_i: nodes within R0 (the Initial-Msg copies a node hears in trip 1)."""
        return np.asarray(self.neighbours.getnnz(axis=1), dtype=np.int64)

    @cached_property
    def hops(self) -> np.ndarray:
        """Hop distance to the route (BFS from the nodes within ms_range); 0 = unreachable."""
        from scipy.sparse import csr_matrix, hstack, vstack
        from scipy.sparse.csgraph import shortest_path

        n = self.n
        first = (self.route_distance <= self.ms_range).astype(float)
        row = csr_matrix(first.reshape(1, n))
        g = vstack([hstack([csr_matrix((1, 1)), row]), hstack([row.T, self.neighbours])]).tocsr()
        d = shortest_path(g, directed=False, unweighted=True, indices=0)[1:]
        return np.where(np.isfinite(d), d, 0).astype(np.int64)

    @cached_property
    def reachable(self) -> np.ndarray:
        """Nodes with a multi-hop path to the route; the others never hear the MS and sit idle."""
        return self.hops > 0

    @cached_property
    def parent(self) -> np.ndarray:
        """Trip-1 parent: the nearest neighbour one hop closer (MS for hop 1, -2 when unreachable)."""
        par = np.full(self.n, -2, dtype=np.int64)
        par[self.hops == 1] = MS
        A = self.neighbours.tocoo()
        h = self.hops
        ok = (h[A.row] > 1) & (h[A.col] == h[A.row] - 1)
        r, c = A.row[ok], A.col[ok]
        d = np.hypot(*(self.xy[r] - self.xy[c]).T)
        order = np.lexsort((c, d, r))
        r, c = r[order], c[order]
        first = np.unique(r, return_index=True)[1]
        par[r[first]] = c[first]
        return par

    @cached_property
    def h_max(self) -> int:
        return int(self.hops[self.reachable].max())

    @cached_property
    def h_min(self) -> int:
        return int(self.hops[self.reachable].min())

    @cached_property
    def relative_density(self) -> np.ndarray:
        r"""ρ_i = n_i / (π R0²) / ρ̄ with ρ̄ = n / (width · height)."""
        mean = self.n / (self.width * self.height)
        return self.neighbour_count / (math.pi * self.protocol.R0**2) / mean

    def cover_ranges(self, rule: Any = None) -> np.ndarray:
        """Cover ranges R_i under ``rule`` (default the instance's ``protocol.cover_range``)."""
        return cover_ranges(self, self.protocol.cover_range if rule is None else rule)

    @cached_property
    def initial_energy_spent(self) -> np.ndarray:
        """Energy (J) of the initial stage, per node (0 for unreachable nodes).

        Trip 1: one Initial-Msg broadcast over R0, one copy received from every neighbour (and from
        the MS for hop-1 nodes). Trip 2: one Return-Msg to the parent (its distance; hop-1 nodes
        to the route), one received from every child. Trip 3: as trip 1 with Hop-Msg.
        """
        p, r = self.protocol, self.radio
        lc = p.control_bits
        on = self.reachable
        rx = self.neighbour_count.astype(float) + (self.hops == 1)
        if on.all():
            rx_used = rx
        else:  # messages come from reachable neighbours only
            rx_used = np.asarray(self.neighbours @ on.astype(float)).ravel() + (self.hops == 1)
        par = self.parent
        dpar = np.where(
            par >= 0, np.hypot(*(self.xy - self.xy[np.maximum(par, 0)]).T), self.route_distance
        )
        children = np.bincount(par[par >= 0], minlength=self.n).astype(float)
        e = (
            2 * r.transmit(lc, p.R0)
            + 2 * rx_used * r.receive(lc)
            + r.transmit(lc, dpar)
            + children * r.receive(lc)
        )
        return np.where(on, e, 0.0)

    @property
    def initial_messages(self) -> int:
        """Messages of the initial stage: 3 per reachable node (the thesis's 3n)."""
        return 3 * int(self.reachable.sum())


def cover_ranges(inst: ClusterProtocolInstance, rule: Any) -> np.ndarray:
    r"""Cover range of every node (m); 0 for unreachable nodes.

    ``thesis``: :math:`R_i = (1 - \alpha\,\rho_i^{-1/2}\,x_i)\,R_0` with
    :math:`x_i = (h_{max}-h_i)/(h_{max}-h_{min})`, as printed; it can be negative (such a node
    reaches nobody); :math:`h_{max} = h_{min}` gives :math:`x_i = 0`, and :math:`\rho_i = 0`
    with :math:`x_i > 0` gives :math:`-\infty`.
    ``corrected``: :math:`R_i = \min(R_0,\ (1-\alpha x_i)\,R_0/\sqrt{\rho_i})` (dense areas
    get smaller ranges, nodes near the route too; never negative; :math:`\rho_i = 0` gives R0).
    A number: that range for every node.
    """
    p = inst.protocol
    on = inst.reachable
    h = inst.hops.astype(float)
    span = inst.h_max - inst.h_min
    x = (inst.h_max - h) / span if span > 0 else np.zeros(inst.n)
    rho = inst.relative_density
    with np.errstate(divide="ignore", invalid="ignore"):
        if rule == "thesis":
            term = np.where(x == 0, 0.0, p.alpha * x / np.sqrt(rho))
            R = (1.0 - term) * p.R0
        elif rule == "corrected":
            R = np.where(rho > 0, np.minimum(p.R0, (1.0 - p.alpha * x) * p.R0 / np.sqrt(rho)), p.R0)
            R = np.maximum(R, 0.0)
        elif isinstance(rule, (int, float)) and not isinstance(rule, bool):
            R = np.full(inst.n, float(rule))
        else:
            raise InstanceError(f"unknown cover range rule {rule!r}", "protocol.cover_range")
    return np.where(on, R, 0.0)


def competition_ranges(inst: ClusterProtocolInstance) -> np.ndarray:
    r"""EEUC's competition radius with Euclidean distance to the route:
    :math:`R_i = (1 - c\,(d_{max}-d_i)/(d_{max}-d_{min}))\,R_0` with c = alpha (Li et al. 2005)."""
    p = inst.protocol
    on = inst.reachable
    d = inst.route_distance
    dmax, dmin = float(d[on].max()), float(d[on].min())
    x = (dmax - d) / (dmax - dmin) if dmax > dmin else np.zeros(inst.n)
    return np.where(on, (1.0 - p.alpha * x) * p.R0, 0.0)


# --------------------------------------------------------------------------------------------- YAML
def _read_radio(f: Fields) -> RadioEnergy:
    kw = {}
    for key in ("e_elec", "e_fs", "e_mp", "e_sens", "e_aggr"):
        v = f.opt(key, float, None, min=0)
        if v is not None:
            kw[key] = v
    raw = f.raw("d0", None)
    if raw is None or raw == "crossover":
        d0 = None
    elif raw == "thesis":
        d0 = D0_THESIS
    else:
        d0 = f.opt("d0", float, None, min=0, min_exclusive=True)
    f.done()
    try:
        radio = RadioEnergy(**kw, d0=d0)
    except ValueError as exc:
        raise f.error(None, str(exc)) from None
    if all(getattr(radio, k) == 0 for k in ("e_elec", "e_fs", "e_mp", "e_sens", "e_aggr")):
        raise f.error(
            None,
            "every radio energy is 0: no node ever spends energy, so the lifetime is unbounded "
            "(give at least one of e_elec, e_fs, e_mp, e_sens, e_aggr > 0)",
        )
    return radio


def _read_protocol(f: Fields) -> Protocol:
    d = Protocol()
    cr = f.raw("cover_range", None)
    if cr is None:
        cover = d.cover_range
    elif isinstance(cr, str) and cr in COVER_RULES:
        cover = cr
    else:
        try:
            cover = f.opt("cover_range", float, None, min=0, min_exclusive=True)
        except InstanceError:
            raise f.error(
                "cover_range", f"must be corrected, thesis or a number > 0; got {cr!r}"
            ) from None
    p = Protocol(
        alpha=f.opt("alpha", float, d.alpha, min=0, max=1),
        R0=f.opt("R0", float, d.R0, min=0, min_exclusive=True),
        beta=f.opt("beta", float, d.beta, min=0),
        gamma=f.opt("gamma", float, d.gamma, min=1),
        rounds_per_cycle=f.opt("rounds_per_cycle", int, d.rounds_per_cycle, min=1),
        cover_range=cover,
        tie_break=f.opt("tie_break", str, d.tie_break, choices=TIE_BREAKS),
        data_bits=f.opt("data_bits", float, d.data_bits, min=0, min_exclusive=True),
        control_bits=f.opt("control_bits", float, d.control_bits, min=0, min_exclusive=True),
        initial_energy=f.opt("initial_energy", float, d.initial_energy, min=0, min_exclusive=True),
        max_rounds=f.opt("max_rounds", int, d.max_rounds, min=1, max=10_000_000),
    )
    f.done()
    return p


def read_cluster_protocol(f: Fields, *, name: str, base_dir: Path) -> ClusterProtocolInstance:
    ff = f.sub("field", {"width": 100.0, "height": 100.0})
    width = ff.opt("width", float, 100.0, min=0, min_exclusive=True)
    height = ff.opt("height", float, 100.0, min=0, min_exclusive=True)
    ff.done()
    generated = None
    if f.has("nodes") and f.has("generate"):
        raise f.error("generate", "give either nodes or generate, not both")
    if f.has("generate"):
        g = f.sub("generate")
        count = g.req("count", int, min=1, max=1_000_000)
        layout = g.opt("layout", str, "uniform", choices=LAYOUTS)
        gseed = g.opt("seed", int, 0, min=0)
        g.done()
        xy = generate_layout(count, layout, width, height, gseed)
        ids = tuple(range(count))
        generated = {"count": count, "layout": layout, "seed": gseed}
    else:
        items = f.items("nodes")
        if not items:
            raise f.error("nodes", "at least one node is needed")
        xy = np.empty((len(items), 2))
        ids = []
        for k, it in enumerate(items):
            raw = it.raw("id", k)
            if isinstance(raw, bool) or not isinstance(raw, (int, str)):
                raise it.error("id", f"expected an integer or a string, got {raw!r}")
            ids.append(raw)
            xy[k] = (it.req("x", float), it.req("y", float))
            it.done()
        ids = tuple(ids)
    route_raw = f.req("route", list)
    try:
        route = np.asarray(route_raw, dtype=float)
    except (TypeError, ValueError):
        raise f.error("route", "expected a list of [x, y] points") from None
    ms_range = f.opt("ms_range", float, 30.0, min=0, min_exclusive=True)
    protocol = _read_protocol(f.sub("protocol", {}))
    radio = _read_radio(f.sub("radio", {}))
    seed = f.opt("seed", int, None)
    return ClusterProtocolInstance(
        xy=xy,
        ids=ids,
        width=width,
        height=height,
        route=route,
        ms_range=ms_range,
        protocol=protocol,
        radio=radio,
        generated=generated,
        name=name,
        seed=seed,
    )


def write_cluster_protocol(inst: ClusterProtocolInstance) -> dict:
    doc: dict[str, Any] = {"field": {"width": inst.width, "height": inst.height}}
    if inst.generated is not None:
        doc["generate"] = dict(inst.generated)
    else:
        doc["nodes"] = [
            {"id": i, "x": float(x), "y": float(y)} for i, (x, y) in zip(inst.ids, inst.xy)
        ]
    doc["route"] = [[float(x), float(y)] for x, y in inst.route]
    doc["ms_range"] = inst.ms_range
    doc["protocol"] = inst.protocol.to_dict()
    r = inst.radio
    doc["radio"] = {
        "e_elec": r.e_elec,
        "e_fs": r.e_fs,
        "e_mp": r.e_mp,
        "e_sens": r.e_sens,
        "e_aggr": r.e_aggr,
        "d0": "crossover" if r.d0 is None else r.d0,
    }
    return doc


def generate_cluster_protocol(
    seed=0,
    *,
    count: int = 250,
    layout: str = "uniform",
    width: float = 100.0,
    height: float = 100.0,
    route: str = "bottom",
    ms_range: float = 30.0,
    alpha: float = 0.4,
    R0: float = 30.0,
    explicit: bool = True,
    name: str | None = None,
) -> dict:
    """An instance document: ``count`` nodes of ``layout`` (written out as explicit nodes unless
    ``explicit`` is false), the route ``bottom`` (along y = 0), ``middle`` (y = height/2) or
    ``loop`` (a rectangle 10 % inside the field)."""
    routes = {
        "bottom": [[0.0, 0.0], [width, 0.0]],
        "middle": [[0.0, height / 2], [width, height / 2]],
        "loop": [
            [0.1 * width, 0.1 * height],
            [0.9 * width, 0.1 * height],
            [0.9 * width, 0.9 * height],
            [0.1 * width, 0.9 * height],
            [0.1 * width, 0.1 * height],
        ],
    }
    if route not in routes:
        raise InstanceError(f"must be one of {', '.join(routes)}; got {route!r}", "generate.route")
    # before drawing anything: the expected pairs within R0 of a uniform layout (a clustered one
    # is checked on its points when the instance is built)
    area = min(math.pi * R0 * R0 / (width * height), 1.0)
    check_pair_memory(count, count * (count - 1) / 2 * area, R0, "count")
    doc: dict[str, Any] = {
        "problem": PROBLEM_ID,
        "name": name or f"cluster-protocol-{layout}-{count}-s{seed}",
        "field": {"width": width, "height": height},
    }
    if explicit:
        xy = generate_layout(count, layout, width, height, seed)
        doc["nodes"] = [
            {"id": i, "x": round(float(x), 6), "y": round(float(y), 6)}
            for i, (x, y) in enumerate(xy)
        ]
    else:
        doc["generate"] = {"count": count, "layout": layout, "seed": int(seed)}
    doc["route"] = routes[route]
    doc["ms_range"] = ms_range
    doc["protocol"] = {"alpha": alpha, "R0": R0}
    return doc


def summarize_cluster_protocol(inst: ClusterProtocolInstance) -> str:
    p = inst.protocol
    on = inst.reachable
    return (
        f"{inst.name}: {inst.n} nodes ({int(on.sum())} reach the route) in {inst.width:g} x {inst.height:g} m; "
        f"route {len(inst.route)} points, {inst.route_length:.1f} m, MS range {inst.ms_range:g} m; hops "
        f"{inst.h_min}..{inst.h_max}; mean neighbours {inst.neighbour_count[on].mean():.1f}; alpha {p.alpha:g}, "
        f"R0 {p.R0:g} m, beta {p.beta:g}, gamma {p.gamma:g}, k {p.rounds_per_cycle}, cover range "
        f"{p.cover_range}, ties {p.tie_break}; d0 {inst.radio.threshold:.2f} m"
    )


# -------------------------------------------------------------------------------- the energy ledger
class _Distances:
    """Node-to-node distances computed when asked, never as an n x n matrix: ``D[i, j]`` (scalars
    or index arrays, element by element) and ``D.rows(s)`` (a block of rows)."""

    def __init__(self, xy: np.ndarray):
        self.xy = xy

    def __getitem__(self, key):
        a, b = key
        d = self.xy[a] - self.xy[b]
        return np.hypot(d[..., 0], d[..., 1])

    def rows(self, s: np.ndarray) -> np.ndarray:
        d = self.xy[s][:, None, :] - self.xy[None, :, :]
        return np.hypot(d[..., 0], d[..., 1])


#: Entries (rows x nodes) of one block of distance rows in the ledger's broadcasts.
_BLOCK = 1 << 22


def _distance_matrix(inst) -> np.ndarray:
    """The dense n x n distance matrix (for callers that need one; the ledger does not)."""
    from mobopt.core.limits import check_memory

    check_memory(40.0 * inst.n * inst.n, f"the distance matrices of {inst.n:,} nodes", "nodes")
    xy = inst.xy
    return np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])


def _control_and_round_energy(inst, cyc, alive, R, variant, D):
    """Energy of one cycle's clustering messages and of one data round, per node, from the
    recorded structure alone (plain loops over nodes; O(n^2) distances)."""
    p, r = inst.protocol, inst.radio
    n = inst.n
    lc, ld = p.control_bits, p.data_bits
    head = np.asarray(cyc["head"], dtype=np.int64)
    nxt = np.asarray(cyc["next"], dtype=np.int64)
    cand = np.zeros(n, bool)
    cand[np.asarray(cyc.get("candidates", []), dtype=np.int64)] = True
    blocked = np.zeros(n, bool)
    blocked[np.asarray(cyc.get("blocked", []), dtype=np.int64)] = True
    ch = alive & (head == np.arange(n))
    cm = alive & ~ch
    ctrl = np.zeros(n)
    msgs = 0
    tx = r.transmit
    rx = float(r.receive(lc))
    idx = np.arange(n)

    def broadcast(senders, radius, listeners):
        """Each sender broadcasts once within its radius; the listeners in range receive it."""
        nonlocal msgs
        s = np.flatnonzero(senders)
        if s.size == 0:
            return
        rad = np.broadcast_to(np.asarray(radius, float), (n,))[s]
        ctrl[s] += tx(lc, np.maximum(rad, 0.0))
        step = max(_BLOCK // max(n, 1), 1)  # blocks of senders: memory O(block), not O(n^2)
        for lo in range(0, s.size, step):
            sb, rb = s[lo : lo + step], rad[lo : lo + step]
            hear = (D.rows(sb) <= rb[:, None]) & listeners[None, :]
            hear[np.arange(sb.size), sb] = False
            ctrl[:] += rx * hear.sum(axis=0)
        msgs += int(s.size)

    def unicast(src, dst):
        nonlocal msgs
        src = np.asarray(src, dtype=np.int64)
        dst = np.asarray(dst, dtype=np.int64)
        np.add.at(ctrl, src, tx(lc, D[src, dst]))
        np.add.at(ctrl, dst, rx)
        msgs += int(src.size)

    cms = np.flatnonzero(cm)
    if variant == "leach":
        diag = math.hypot(inst.width, inst.height)
        broadcast(ch, diag, alive)  # ADV heard by everyone
        unicast(cms, head[cms])  # join request
        far = np.zeros(n)
        np.maximum.at(far, head[cms], D[cms, head[cms]])
        sched = ch & np.isin(idx, head[cms])
        ctrl[sched] += tx(lc, far[sched])  # TDMA schedule, heard by the
        ctrl[cms] += rx  # head's own members only
        msgs += int(sched.sum())
    else:
        quit_ = cand & ~ch & ~blocked
        broadcast(cand, R, cand)  # CH-Compete
        broadcast(ch, R, cand)  # CH-Win
        broadcast(quit_, R, cand)  # CH-Quit
        broadcast(ch, R, cm)  # CM-CH-Offer
        unicast(cms, head[cms])  # CM-CH-Request
        unicast(head[cms], cms)  # CM-CH-Confirm
        broadcast(ch, p.gamma * p.R0, ch)  # CH-CH-Offer
        conf = np.flatnonzero(ch & (nxt >= 0))
        unicast(conf, nxt[conf])  # CH-CH-Confirm
    # one data round
    e = np.zeros(n)
    e[alive] += float(r.sense(ld))
    for i in np.flatnonzero(cm):
        e[i] += float(tx(ld, D[i, head[i]]))
    sent = np.zeros(n)
    got = np.zeros(n)
    delivered = 0
    lost = 0
    for c in np.flatnonzero(ch):
        members = int((cm & (head == c)).sum())
        e[c] += members * float(r.receive(ld)) + float(r.aggregate(ld, members + 1))
        v, seen = c, set()
        while True:  # follow the packet of CH c; drop it at a repeated node
            seen.add(v)
            sent[v] += 1
            w = nxt[v]
            if w == MS:
                delivered += 1
                break
            got[w] += 1
            if w in seen:
                lost += 1
                break
            v = w
    for c in np.flatnonzero(ch):
        d = inst.route_distance[c] if nxt[c] == MS else D[c, nxt[c]]
        e[c] += sent[c] * float(tx(ld, d)) + got[c] * float(r.receive(ld))
    return ctrl, e, msgs, delivered, lost


def _check_structure(inst, cyc, alive, variant, k, R):
    """Violations of one clustering: membership, routing towards the MS, loops."""
    out = []
    n = inst.n
    head = np.asarray(cyc["head"], dtype=np.int64)
    nxt = np.asarray(cyc["next"], dtype=np.int64)
    if head.shape != (n,) or nxt.shape != (n,):
        return [f"cycle {k}: head and next need one entry per node"]
    idx = np.arange(n)
    if np.any(head[alive] < 0) or np.any(head[alive] >= n):
        return [f"cycle {k}: an alive node has no cluster"]
    if np.any(head[~alive] != -1):
        out.append(f"cycle {k}: a dead or idle node is in a cluster")
    ch = alive & (head == idx)
    if not np.all(ch[head[alive]]):
        out.append(f"cycle {k}: a node's head is not an alive cluster head")
    if np.any(nxt[ch] < MS) or np.any(nxt[ch] >= n) or not np.all(ch[nxt[ch][nxt[ch] >= 0]]):
        out.append(f"cycle {k}: a cluster head forwards to a node that is not an alive head")
        return out
    if variant != "leach":
        cand = np.zeros(n, bool)
        cand[np.asarray(cyc.get("candidates", []), dtype=np.int64)] = True
        blocked = np.zeros(n, bool)
        blocked[np.asarray(cyc.get("blocked", []), dtype=np.int64)] = True
        if (
            np.any(ch & ~cand)
            or np.any(cand & ~alive)
            or np.any(blocked & ~cand)
            or np.any(blocked & ch)
        ):
            out.append(f"cycle {k}: heads, candidates and blocked candidates are inconsistent")
    if variant in ("corrected", "eeuc"):
        key = inst.hops if variant == "corrected" else inst.route_distance
        c = np.flatnonzero(ch & (nxt >= 0))
        if np.any(key[nxt[c]] >= key[c]):
            out.append(
                f"cycle {k}: a head forwards to a head that is not strictly closer to the MS"
            )
    if variant in ("corrected", "thesis"):
        c1 = np.flatnonzero(ch & (inst.hops == 1))
        if np.any(nxt[c1] != MS):
            out.append(f"cycle {k}: a hop-1 head does not send to the MS")
    return out


def ledger(inst: ClusterProtocolInstance, solution: Mapping[str, Any]) -> dict:
    """Replay a recorded run and recompute every node's energy, round by round.

    Returns ``{"energy": residual per node, "death_round": per node (0 = alive), "alive":
    per round, "violations": [...], "messages": per cycle, "spent": {role: J}, ...}``. A death
    is accepted when the node could not afford the round it is recorded to die in; a node
    recorded alive must afford every round.
    """
    p = inst.protocol
    n = inst.n
    variant = solution.get("variant", "corrected")
    violations: list[str] = []
    if variant not in VARIANTS:
        return {"violations": [f"unknown variant {variant!r}"]}
    rule = solution.get("cover_rule", p.cover_range)
    R = competition_ranges(inst) if variant == "eeuc" else cover_ranges(inst, rule)
    E = p.initial_energy - inst.initial_energy_spent  # out-of-reach nodes keep theirs
    spent = {
        "initial": float(inst.initial_energy_spent.sum()),
        "control": 0.0,
        "head": 0.0,
        "member": 0.0,
    }
    death = np.zeros(n, dtype=np.int64)
    dead_now = E < -ENERGY_RTOL * p.initial_energy
    if dead_now.any():
        violations.append("a node cannot afford the initial stage")
    alive = inst.reachable & ~dead_now
    curve: list[int] = []
    messages: list[int] = []
    delivered_total = lost_total = 0
    frozen = bool(solution.get("frozen", False))
    cycles = solution.get("cycles") or []
    rnd = 0
    tol = ENERGY_RTOL * p.initial_energy
    D = _Distances(inst.xy) if cycles else None
    for k, cyc in enumerate(cycles):
        if int(cyc.get("start_round", rnd + 1)) != rnd + 1:
            violations.append(
                f"cycle {k}: starts at round {cyc.get('start_round')}, expected {rnd + 1}"
            )
        bad = _check_structure(inst, cyc, alive, variant, k, R)
        if bad:
            violations.extend(bad)
            break
        ctrl, e, msgs, delivered, lost = _control_and_round_energy(inst, cyc, alive, R, variant, D)
        messages.append(msgs)
        recorded = set(int(i) for i in cyc.get("deaths", []))
        E = E - ctrl
        spent["control"] += float(ctrl.sum())
        died_ctrl = alive & (E < -tol)
        rounds = int(cyc.get("rounds", 0))
        if died_ctrl.any():
            start = int(cyc.get("start_round", rnd + 1))
            death[died_ctrl] = max(start, 1)
            spent["control"] += float(E[died_ctrl].sum())  # a dying node spends only what it had
            E[died_ctrl] = 0.0
            alive = alive & ~died_ctrl
            if set(np.flatnonzero(died_ctrl).tolist()) != recorded or rounds != 0:
                violations.append(f"cycle {k}: deaths during clustering differ from the record")
            continue
        if rounds < 1:
            violations.append(
                f"cycle {k}: no data round although every node afforded the clustering"
            )
            break
        if rounds > p.rounds_per_cycle and not frozen:
            violations.append(f"cycle {k}: {rounds} rounds > rounds_per_cycle {p.rounds_per_cycle}")
        ch = alive & (np.asarray(cyc["head"]) == np.arange(n))
        full = rounds if not recorded else rounds - 1
        if np.any(E[alive] - full * e[alive] < -tol * max(1, full)):
            violations.append(f"cycle {k}: a node recorded alive runs out of energy")
        E[alive] -= full * e[alive]
        spent["head"] += float(full * e[ch].sum())
        spent["member"] += float(full * e[alive & ~ch].sum())
        for _ in range(full):
            curve.append(int(alive.sum()))
        delivered_total += full * delivered
        lost_total += full * lost
        rnd += full
        if recorded:
            rnd += 1
            dying = np.zeros(n, bool)
            dying[list(recorded)] = True
            if np.any(~alive[dying]):
                violations.append(f"cycle {k}: a recorded death is not an alive node")
            if np.any(E[dying] >= e[dying] * (1 + 1e-9) + tol):
                violations.append(f"cycle {k}: a node recorded dead could afford round {rnd}")
            if np.any(E[alive & ~dying] < e[alive & ~dying] - tol):
                violations.append(
                    f"cycle {k}: a node that could not afford round {rnd} is recorded alive"
                )
            survivors = alive & ~dying
            spent["head"] += float(e[ch & survivors].sum() + E[ch & dying].sum())
            spent["member"] += float(e[~ch & survivors].sum() + E[~ch & dying].sum())
            E[survivors] -= e[survivors]
            E[dying] = 0.0
            death[dying] = rnd
            alive = survivors
            curve.append(int(alive.sum()))
    reach = int(inst.reachable.sum())
    arr = np.asarray(curve, dtype=np.int64)
    full_alive = np.flatnonzero(arr < reach)
    fnd = int(full_alive[0]) if full_alive.size else len(arr)
    half = np.flatnonzero(arr < reach / 2.0)
    hnd = None if frozen else (int(half[0]) if half.size else len(arr))  # a frozen run stops at FND
    return {
        "energy": E,
        "death_round": death,
        "alive": curve,
        "violations": violations,
        "messages": messages,
        "spent": spent,
        "fnd": fnd,
        "hnd": hnd,
        "rounds": len(arr),
        "delivered": delivered_total,
        "lost": lost_total,
        "ended_by_death": bool(full_alive.size),
    }


def evaluate_cluster_protocol(
    inst: ClusterProtocolInstance, solution: Mapping[str, Any]
) -> Evaluation:
    """Independent judge of a recorded run: replays the energy ledger and returns FND (rounds
    completed with every reachable node alive) as the objective.

    A run that stops before any node dies (``max_rounds`` reached) is feasible with
    FND = the rounds run, a lower bound. The claimed ``fnd`` / ``hnd`` / ``death_round`` must agree
    with the ledger. MASP and MobiCluster runs go to their flow ledger
    (:func:`mobopt.instances.cluster_baselines.evaluate_flow_run`).
    """
    if isinstance(solution, Mapping) and solution.get("variant") in ("masp", "mobicluster"):
        from mobopt.instances.cluster_baselines import evaluate_flow_run

        return evaluate_flow_run(inst, solution)
    try:
        led = ledger(inst, solution)
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        return Evaluation(False, None, (f"unreadable run ({exc.__class__.__name__}: {exc})",))
    violations = list(led["violations"])
    if "energy" not in led:
        return Evaluation(False, None, tuple(violations))
    if solution.get("fnd") is not None and int(solution["fnd"]) != led["fnd"]:
        violations.append(f"claimed fnd {solution['fnd']} != ledger {led['fnd']}")
    if solution.get("death_round") is not None:
        claimed = np.asarray(solution["death_round"], dtype=np.int64)
        if claimed.shape != led["death_round"].shape or np.any(claimed != led["death_round"]):
            violations.append("claimed death rounds differ from the ledger")
    if solution.get("alive") is not None and list(solution["alive"]) != list(led["alive"]):
        violations.append("claimed alive curve differs from the ledger")
    metrics = {
        "fnd": led["fnd"],
        "hnd": led["hnd"],
        "rounds": led["rounds"],
        "cycles": len(led["messages"]),
        "energy_initial": led["spent"]["initial"],
        "energy_control": led["spent"]["control"],
        "energy_heads": led["spent"]["head"],
        "energy_members": led["spent"]["member"],
        "delivered_packets": led["delivered"],
        "lost_packets": led["lost"],
        "reachable": int(inst.reachable.sum()),
        "ended_by_death": led["ended_by_death"],
    }
    return Evaluation(not violations, float(led["fnd"]), tuple(violations), metrics)
