r"""Drone deployment on a street graph (thesis ch. 8): instances, derived data and the evaluator.

Problems ``sdd`` (one drone), ``kdd`` (k drones, separation beta), ``ekdd`` (k drones that must stay
within :math:`g_R` of a recharging pole) and ``mindd`` (fewest drones serving a share gamma of the UEs).

Derived data are computed once per instance, sparsely:

* coverage radius :math:`g_{max}` from the radio model (:class:`mobopt.physics.radio.RadioModel`)
  unless ``coverage_radius`` is given;
* ``coverage`` (sites x street points, every street point is a candidate site):
  :math:`S(v)=\{w: g(v,w)\le g_{max}\}` by one Dijkstra per site stopped at the cutoff;
* ``conflicts``: pairs with :math:`g(u,v)\le\beta` (two drones must be more than beta apart);
* ``cliques``: for each street point p, the sites within beta/2 of p are pairwise in conflict;
* EkDD ``eligible`` sites: :math:`\min_{r\in V_R} g(v,r)\le g_R`,
  :math:`g_R = s\,\lambda_F\,T_{slot}/2 + h_R - h`.

The evaluator (:func:`evaluate_drones`) recomputes distances from the chosen sites with
:func:`scipy.sparse.csgraph.dijkstra` (not the Dijkstra used to build the model data), checks
every constraint and reports the thesis metrics.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse as sp

from mobopt.core.errors import InstanceError
from mobopt.core.results import Evaluation
from mobopt.instances.schema import Fields
from mobopt.instances.streets import DIST_TOL, StreetGraph, read_graphml
from mobopt.physics.radio import RadioModel

__all__ = ["DroneInstance", "evaluate_drones", "drone_metrics", "DRONE_PROBLEMS", "recharge_groups"]

DRONE_PROBLEMS = ("sdd", "kdd", "ekdd", "mindd")
OBJECTIVES = ("coverage", "thesis-literal")


def recharge_groups(energy_use: float, recharge_rate: float) -> dict:
    r"""Recharging rotation from the energy balance :math:`p(k-n)\le q n`.

    At least :math:`n \ge p/(p+q)\,k` drones recharge at any time, so the fleet rotates in
    :math:`\lfloor (p+q)/p \rfloor` groups. The thesis prints :math:`q/(q+p)` and
    :math:`\lfloor (q+p)/q \rfloor` (p and q swapped, erratum); its evaluation uses p = q, where both
    give 2 groups. Both are returned.
    """
    p, q = float(energy_use), float(recharge_rate)
    return {
        "recharging_share": p / (p + q),
        "groups": int(math.floor((p + q) / p + 1e-12)),
        "recharging_share_thesis": q / (p + q),
        "groups_thesis": int(math.floor((p + q) / q + 1e-12)),
    }


def _first_distinct_rows(m: sp.csr_array) -> np.ndarray:
    """Indices (increasing) of the rows of ``m`` whose stored index sequence has not occurred in
    an earlier row: the first row of each group of identical rows, vectorised per row length."""
    sizes = np.diff(m.indptr)
    keep = []
    for size in np.unique(sizes).tolist():
        rows = np.flatnonzero(sizes == size)
        if size == 0:
            keep.append(rows[:1])
            continue
        block = m.indices[m.indptr[rows][:, None] + np.arange(size)]
        _, first = np.unique(block, axis=0, return_index=True)
        keep.append(rows[first])
    return np.sort(np.concatenate(keep)) if keep else np.zeros(0, dtype=np.int64)


class _PairBuild:
    """Block-by-block reduction of one bounded Dijkstra to the pairs within several radii.

    ``limits`` maps a name to ``(radius, keep the diagonal)``. :meth:`advance` consumes blocks of
    consecutive sources (in index order) until the deadline or the end; :attr:`done` sources
    have complete rows so far."""

    def __init__(self, adjacency, limits: dict):
        from mobopt.instances.streets import bounded_distance_blocks

        self.n = n = adjacency.shape[0]
        self.limits = dict(limits)
        cutoff = max(lim for lim, _ in self.limits.values())
        self.idx = np.int32 if n < 2**31 else np.int64
        self.cols: dict[str, list] = {key: [] for key in self.limits}
        self.counts = {key: np.zeros(n, dtype=np.int64) for key in self.limits}
        self.blocks = bounded_distance_blocks(adjacency, cutoff, ordered=False)
        self.done = 0  # sources 0..done-1 have every pair
        self.finished = n == 0

    def advance(self, deadline: float | None) -> bool:
        """Reduce blocks until all are done (True) or ``time.perf_counter() >= deadline`` (False)."""
        import time

        while not self.finished:
            block = next(self.blocks, None)
            if block is None:
                self.finished, self.done = True, self.n
                break
            r, c, d = block
            if r.size:
                lo, hi = int(r[0]), int(r[-1])  # a block is a run of consecutive sources
                for key, (lim, diagonal) in self.limits.items():
                    keep = d <= lim * (1 + DIST_TOL) + DIST_TOL
                    if not diagonal:
                        keep &= r != c
                    self.cols[key].append(c[keep].astype(self.idx))
                    self.counts[key][lo : hi + 1] += np.bincount(
                        r[keep] - lo, minlength=hi - lo + 1
                    )
                self.done = hi + 1
            if deadline is not None and time.perf_counter() >= deadline:
                return self.finished
        return True

    def prefix(self, key: str, rows: int, cols: int | None = None) -> sp.csr_array:
        """The first ``rows`` complete rows of matrix ``key`` (columns < ``cols`` only, if given)."""
        counts = self.counts[key][:rows]
        indptr = np.zeros(rows + 1, dtype=np.int64)
        np.cumsum(counts, out=indptr[1:])
        if indptr[-1] < 2**31 and self.idx == np.int32:
            indptr = indptr.astype(np.int32)
        parts = self.cols[key]
        ind = np.concatenate(parts)[: indptr[-1]] if parts else np.zeros(0, dtype=self.idx)
        m = sp.csr_array((np.ones(ind.size, dtype=bool), ind, indptr), shape=(rows, self.n))
        m.sort_indices()
        if cols is not None:
            m = sp.csr_array(m[:, :cols])
            m.sort_indices()
        return m

    def matrices(self) -> dict:
        """The full matrices (after :meth:`advance` returned True); the state is consumed."""
        n, out = self.n, {}
        for key in list(self.limits):
            indptr = np.zeros(n + 1, dtype=np.int64)
            np.cumsum(self.counts.pop(key), out=indptr[1:])
            if indptr[-1] < 2**31 and self.idx == np.int32:
                # int32 row pointers too: scipy keeps one index type for both arrays, so an int64
                # indptr would widen the indices as well (a third more memory, slower products)
                indptr = indptr.astype(np.int32)
            parts = self.cols.pop(key)
            ind = np.concatenate(parts) if parts else np.zeros(0, dtype=self.idx)
            del parts
            m = sp.csr_array((np.ones(ind.size, dtype=bool), ind, indptr), shape=(n, n))
            m.sort_indices()
            out[key] = m
        return out


@dataclass(frozen=True, eq=False)
class DroneInstance:
    """A drone-deployment instance (one of ``sdd``, ``kdd``, ``ekdd``, ``mindd``).

    Attributes
    ----------
    problem : str
    name : str
    graph : StreetGraph
    radio : RadioModel
    coverage_radius_given_m : float or None
        ``coverage_radius`` from the file; ``None`` derives it from ``radio``.
    k : int or None
        Number of drones (kdd, ekdd; 1 for sdd).
    beta_m : float
        Two drones must be more than ``beta_m`` apart in graph distance (0: no constraint).
    gamma : float or None
        MinDD share of UE weight to serve, in (0, 1].
    recharge_nodes : tuple
        EkDD recharging positions (node ids).
    speed_mps, lambda_s, lambda_f, pole_height_m, slot_seconds : float
        EkDD duty-cycle data (thesis defaults 4 m/s, 45 %, 5 %, 10 m, 3600 s).
    energy_use, recharge_rate : float
        p and q of the recharging rotation (default p = q).
    slot : int or "all"
        Which UE time slot to solve; ``"all"`` solves every slot.
    objective : {"coverage", "thesis-literal"}
        kDD/EkDD objective; the thesis's literal one counts a UE once per covering drone.
    exactly_k : bool
        Require exactly k drones (thesis) instead of at most k.
    area_km2 : float or None
        Area for the network-capacity metric (default: bounding box of the node coordinates).
    """

    problem: str
    name: str
    graph: StreetGraph
    radio: RadioModel = field(default_factory=RadioModel)
    coverage_radius_given_m: float | None = None
    k: int | None = None
    beta_m: float = 0.0
    gamma: float | None = None
    recharge_nodes: tuple = ()
    speed_mps: float = 4.0
    lambda_s: float = 0.45
    lambda_f: float = 0.05
    pole_height_m: float = 10.0
    slot_seconds: float = 3600.0
    energy_use: float = 1.0
    recharge_rate: float = 1.0
    slot: Any = 0
    objective: str = "coverage"
    exactly_k: bool = False
    area_km2: float | None = None
    radio_overrides: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""

    def __post_init__(self):
        if self.problem not in DRONE_PROBLEMS:
            raise InstanceError(f"not a drone problem: {self.problem!r}", "problem")
        if self.problem in ("kdd", "ekdd"):
            if self.k is None:
                raise InstanceError("required key is missing", "k")
            if self.k < 1:
                raise InstanceError(f"must be >= 1, got {self.k}", "k")
            if self.k > self.graph.n:
                raise InstanceError(
                    f"k = {self.k} is larger than the number of sites ({self.graph.n})", "k"
                )
        if self.beta_m < 0 or not math.isfinite(self.beta_m):
            raise InstanceError(f"must be >= 0, got {self.beta_m}", "beta")
        if self.problem == "mindd":
            if self.gamma is None:
                raise InstanceError("required key is missing", "gamma")
            if not (0.0 < self.gamma <= 1.0):
                raise InstanceError(f"must be in (0, 1], got {self.gamma}", "gamma")
        if self.problem == "ekdd" and not self.recharge_nodes:
            raise InstanceError("EkDD needs at least one recharging node", "recharge_nodes")
        if self.coverage_radius_given_m is not None and not (self.coverage_radius_given_m > 0):
            raise InstanceError(
                f"must be > 0, got {self.coverage_radius_given_m}", "coverage_radius"
            )
        if self.objective not in OBJECTIVES:
            raise InstanceError(
                f"must be one of {', '.join(OBJECTIVES)}; got {self.objective!r}", "objective"
            )
        if self.slot != "all" and not (0 <= int(self.slot) < self.graph.n_slots):
            raise InstanceError(
                f"slot {self.slot} out of range (the UE weights have {self.graph.n_slots} slots)",
                "slot",
            )
        for r in self.recharge_nodes:
            if self.graph.index_of(r) is None:
                raise InstanceError(f"unknown node id {r!r}", "recharge_nodes")

    # ----------------------------------------------------------------- derived data
    @property
    def k_drones(self) -> int | None:
        return 1 if self.problem == "sdd" else self.k

    @cached_property
    def radius_m(self) -> float:
        """Coverage radius g_max (m): given, or from the radio model."""
        if self.coverage_radius_given_m is not None:
            return float(self.coverage_radius_given_m)
        try:
            return self.radio.g_max_m
        except ValueError as exc:
            raise InstanceError(str(exc), "radio") from None

    @property
    def beta_active(self) -> bool:
        return self.beta_m > 0 and self.problem != "sdd"

    @cached_property
    def _pairs(self):
        """(source, node, distance) within max(g_max, beta), sorted by source (int32 indices).

        Not used by the derived data any more (:attr:`_pair_matrices` reduces the same Dijkstra
        block by block); kept for inspection and the benchmarks."""
        cutoff = max(self.radius_m, self.beta_m if self.beta_active else 0.0)
        return self.graph.within(cutoff, compact=True)

    def _pair_build(self) -> _PairBuild:
        """The (resumable) state of the bounded Dijkstra behind :attr:`_pair_matrices`."""
        state = self.__dict__.get("_pair_build_state")
        if state is None:
            limits = {"coverage": (self.radius_m, True)}
            if self.beta_active:
                limits.update(conflicts=(self.beta_m, False), half_beta=(0.5 * self.beta_m, True))
            state = self.__dict__["_pair_build_state"] = _PairBuild(self.graph.adjacency, limits)
        return state

    @cached_property
    def _pair_matrices(self) -> dict:
        """Boolean canonical CSR matrices of the pairs within g_max (``coverage``), within beta
        without the diagonal (``conflicts``) and within beta/2 (``half_beta``), from one bounded
        Dijkstra whose blocks are reduced as they come: the (source, node, distance) triples are
        never all held at once, and the indices are int32. A build stopped by
        :meth:`build_derived`'s deadline is resumed where it stopped."""
        state = self._pair_build()
        state.advance(None)
        out = state.matrices()
        self.__dict__.pop("_pair_build_state", None)
        return out

    def build_derived(self, deadline: float | None = None) -> bool:
        """Build the derived data (pairs, coverage, conflicts, cliques, eligibility, the validated
        structure) unless ``time.perf_counter()`` passes ``deadline`` first.

        The bounded Dijkstra checks the deadline after every block of sources, the other stages
        between each other. Returns True when everything is built; False when the deadline came
        first: what was built is kept and the next call (or any use of the data) resumes there,
        and :meth:`partial_coverage` gives the sites whose rows are complete so far.
        """
        import time

        def late() -> bool:
            return deadline is not None and time.perf_counter() >= deadline

        have = self.__dict__
        if "coverage_structure" in have:
            return True
        if "_pair_matrices" not in have and "coverage" not in have:
            if not self._pair_build().advance(deadline):
                return False
        for stage in ("coverage", "conflicts", "cliques", "eligible", "coverage_structure"):
            if late():
                return False
            getattr(self, stage)
        return True

    def partial_coverage(self, weights):
        """After :meth:`build_derived` stopped early: ``(data, p)`` with ``data`` the coverage data
        (these weights, unvalidated arrays built here) of the first ``p`` sites, whose coverage
        and conflict rows are complete (conflicts restricted to those p sites, so a placement
        among them that ``data`` calls compatible is compatible in the full instance), or
        ``(None, 0)`` when no block is done. Once the pairs are complete, the full structure."""
        from mobopt.instances.coverage_data import CoverageData

        w = np.asarray(weights, dtype=float).reshape(-1)
        if "_pair_matrices" in self.__dict__ or "coverage" in self.__dict__:
            return self.coverage_for(w), self.graph.n
        state = self.__dict__.get("_pair_build_state")
        if state is None or state.done == 0:
            return None, 0
        p = state.done
        cov = state.prefix("coverage", p)
        as_float = sp.csr_array((np.ones(cov.nnz), cov.indices, cov.indptr), shape=cov.shape)
        conf = None
        if self.beta_active:
            conf = state.prefix("conflicts", p, cols=p)
            conf = sp.csr_array(conf + conf.T)  # symmetric as the full matrix is (rounding ties)
            conf.sort_indices()
        elig = np.ones(p, dtype=bool) if self.eligible is None else self.eligible[:p].copy()
        return CoverageData(as_float, w, elig, np.ones(p), conf, None), p

    def _release_pairs(self) -> None:
        """Forget the intermediate pair data once everything derived from it is cached."""
        have = self.__dict__
        if "coverage" in have and (
            not self.beta_active or ("conflicts" in have and "cliques" in have)
        ):
            have.pop("_pairs", None)
            have.pop("_pair_matrices", None)

    @cached_property
    def coverage(self) -> sp.csr_array:
        """Boolean sites x street points matrix: ``coverage[v, w]`` iff g(v, w) <= g_max."""
        return self._pair_matrices["coverage"]

    @cached_property
    def conflicts(self) -> sp.csr_array | None:
        """Boolean symmetric sites x sites matrix of pairs with g(u, v) <= beta (None if beta = 0).

        Symmetric as built: a pair whose two Dijkstra distances fall on either side of beta
        (rounding) is made a conflict both ways."""
        if not self.beta_active:
            return None
        m = self._pair_matrices["conflicts"]
        t = sp.csr_array(m.T)
        t.sort_indices()
        if (
            t.nnz == m.nnz
            and np.array_equal(t.indptr, m.indptr)
            and np.array_equal(t.indices, m.indices)
        ):
            return m
        m = sp.csr_array(m + t)  # pragma: no cover - rounding on a knife's edge
        m.sort_indices()
        return m

    @cached_property
    def coverage_structure(self):
        """Coverage, conflicts, cliques and eligibility once, as a
        :class:`mobopt.models.coverage.CoverageData` with unit weights (see :meth:`coverage_for`).

        The arrays are those built here, canonical by construction, so they are not validated
        again: the float coverage shares the index arrays of :attr:`coverage` (every entry 1.0),
        the conflicts are :attr:`conflicts` itself (symmetric, no diagonal, checked there) and
        the cliques :attr:`cliques` (boolean, canonical)."""
        from mobopt.instances.coverage_data import CoverageData

        cov = self.coverage
        as_float = sp.csr_array((np.ones(cov.nnz), cov.indices, cov.indptr), shape=cov.shape)
        n = self.graph.n
        elig = (
            np.ones(n, dtype=bool)
            if self.eligible is None
            else np.asarray(self.eligible, dtype=bool)
        )
        out = CoverageData(as_float, np.ones(n), elig, np.ones(n), self.conflicts, self.cliques)
        self._release_pairs()
        return out

    def coverage_for(self, weights, *, beta: bool = True):
        """The coverage data with these UE weights (conflicts and cliques dropped when ``beta``
        is False). The arrays, and the weight-independent caches computed on them (transposed
        coverage, the Lagrangian conflict rows), are shared across calls and slots."""
        import dataclasses

        w = np.asarray(weights, dtype=float).reshape(-1)
        if w.shape != (self.graph.n,):
            raise ValueError(f"weights must have shape ({self.graph.n},), got {w.shape}")
        base = self.coverage_structure
        extra = {} if beta else {"conflicts": None, "cliques": None}
        out = dataclasses.replace(base, weights=w, **extra)
        out.__dict__["_cache_owner"] = base  # CoverageData keeps its weight-free caches there
        return out

    @cached_property
    def cliques(self) -> sp.csr_array | None:
        """Rows = street points p; the sites within beta/2 of p are pairwise in conflict.

        Only rows with at least three sites and not contained in an identical earlier row are kept
        (a pair is already a conflict row).
        """
        if not self.beta_active:
            return None
        m = self._pair_matrices["half_beta"]
        sizes = np.diff(m.indptr)
        rows = np.flatnonzero(sizes >= 3)
        if len(rows) == 0:
            return None
        m = m[rows]
        return m[_first_distinct_rows(m)]

    @cached_property
    def g_r_m(self) -> float | None:
        """EkDD operating radius around the recharging poles: s lambda_F T_slot / 2 + h_R - h."""
        if self.problem != "ekdd":
            return None
        return (
            self.speed_mps * self.lambda_f * self.slot_seconds / 2.0
            + self.pole_height_m
            - self.radio.altitude_m
        )

    @cached_property
    def recharge_index(self) -> np.ndarray:
        return np.asarray([self.graph.index_of(r) for r in self.recharge_nodes], dtype=np.int64)

    @cached_property
    def eligible(self) -> np.ndarray | None:
        """EkDD: sites within g_R of some recharging node (None for the other problems)."""
        if self.problem != "ekdd":
            return None
        out = np.zeros(self.graph.n, dtype=bool)
        if self.g_r_m < 0:
            return out
        r, c, d = self.graph.within(self.g_r_m, self.recharge_index)
        out[c] = True
        return out

    @property
    def objective_scale(self) -> float:
        """lambda_S for EkDD (only that share of the slot serves UEs), else 1."""
        return self.lambda_s if self.problem == "ekdd" else 1.0

    @property
    def slots(self) -> list[int]:
        return list(range(self.graph.n_slots)) if self.slot == "all" else [int(self.slot)]

    def weights(self, slot: int | None = None) -> np.ndarray:
        """UE weight per street point in ``slot`` (default: the instance's slot)."""
        t = self.slots[0] if slot is None else slot
        return self.graph.ue[:, t]

    @cached_property
    def recharge(self) -> dict | None:
        return (
            recharge_groups(self.energy_use, self.recharge_rate) if self.problem == "ekdd" else None
        )

    def with_changes(self, **changes) -> DroneInstance:
        """A copy with fields replaced (derived data recomputed)."""
        return replace(self, **changes)

    def site_ids(self, idx) -> list:
        return [self.graph.node_ids[int(i)] for i in idx]

    def _repr_html_(self) -> str:  # Jupyter: the cheap facts (no coverage is computed here)
        from mobopt.core.display import instance_html

        g = self.graph
        skip = {"graph", "radio", "radio_overrides", "description"}
        facts = {
            f"{k}": getattr(self, k)
            for k in ("problem", "name", "k", "beta_m", "gamma", "objective", "slot")
            if getattr(self, k) is not None and k not in skip
        }
        facts.update(
            {
                "street points": g.n,
                "edges": len(g.edges),
                "street km": round(float(g.lengths.sum()) / 1000, 3),
                "time slots": g.n_slots,
                "UE weight (slot)": float(self.weights().sum()) if self.slot != "all" else None,
                "coverage radius m": self.radius_m,
                "graph source": g.source or "inline",
            }
        )
        if self.problem == "ekdd":
            facts["recharge nodes"] = list(self.recharge_nodes)
        if self.radio_overrides:
            facts["radio"] = dict(self.radio_overrides)
        return instance_html(
            None,
            {k: v for k, v in facts.items() if v is not None},
            caption=f"{self.problem} instance {self.name}",
        )


# -------------------------------------------------------------------- evaluation
#: Drones whose distance rows the evaluator holds at once.
_EVAL_CHUNK = 16


def _distances_from(inst: DroneInstance, idx: np.ndarray, limit: float) -> np.ndarray:
    """Dense (len(idx), n) distance rows from scipy's Dijkstra, limited to ``limit`` (inf beyond)."""
    from scipy.sparse.csgraph import dijkstra

    if len(idx) == 0:
        return np.full((0, inst.graph.n), np.inf)
    # the adjacency is symmetric by construction: directed=True gives the same distances without
    # scipy building the transposed graph on every call
    return np.atleast_2d(
        dijkstra(
            inst.graph.adjacency,
            directed=True,
            indices=idx,
            limit=limit * (1 + DIST_TOL) + DIST_TOL,
        )
    )


def drone_metrics(inst: DroneInstance, idx: np.ndarray, weights: np.ndarray) -> dict:
    """Thesis metrics for drones at site indices ``idx`` (one slot).

    served UE ratio; served UEs per drone; average spectral efficiency over served UEs
    (weighted mean of log2(1 + SINR), serving drone = strongest, interference = every other drone,
    powers in mW; drones farther than the interference range, where a drone's power is 30 dB
    below the noise floor, are neglected); network capacity
    sum_j sum_{i in U_j} SE_i min(W / M_j, W_max) per km^2 (Mbps/km^2).
    """
    radio = inst.radio
    total = float(weights.sum())
    k = len(idx)
    out = {"drones": k, "total_ue": total}
    if k == 0:
        out.update(
            served_ue=0.0,
            served_ratio=0.0,
            ue_per_drone=0.0,
            avg_spectral_efficiency=0.0,
            capacity_mbps_per_km2=0.0,
        )
        return out
    n = inst.graph.n
    limit = max(radio.interference_range_m(), inst.radius_m)
    best_d = np.full(n, np.inf)
    serving = np.full(n, -1, dtype=np.int64)
    total_p = np.zeros(n)
    best_p = np.zeros(n)
    for start in range(0, k, _EVAL_CHUNK):
        chunk = idx[start : start + _EVAL_CHUNK]
        dist = _distances_from(inst, chunk, limit)
        # only the (drone, point) pairs within reach: a few thousand per drone, not n
        rr, cc = np.nonzero(np.isfinite(dist))
        dd = dist[rr, cc]
        del dist
        power = radio.received_power_mw(dd)
        total_p += np.bincount(cc, weights=power, minlength=n)
        order = np.lexsort((rr, dd, cc))  # per point: nearest drone first, lowest index on ties
        first = order[np.r_[True, cc[order][1:] != cc[order][:-1]]] if order.size else order
        col, dmin = cc[first], dd[first]
        better = dmin < best_d[col]
        col, first = col[better], first[better]
        best_d[col] = dd[first]
        serving[col] = start + rr[first]
        best_p[col] = power[first]
    covered = best_d <= inst.radius_m * (1 + DIST_TOL) + DIST_TOL
    served_w = np.where(covered, weights, 0.0)
    served = float(served_w.sum())
    sinr = best_p / (total_p - best_p + radio.noise_mw)
    se = np.log2(1.0 + sinr)
    ase = float((se * served_w).sum() / served) if served > 0 else 0.0
    m_j = np.bincount(serving[covered], weights=weights[covered], minlength=k)
    w_i = np.zeros(n)
    cj = serving[covered]
    with np.errstate(divide="ignore"):
        per_ue_bw = np.minimum(
            np.where(m_j > 0, radio.bandwidth_mhz / np.maximum(m_j, 1e-300), 0.0),
            radio.max_ue_bandwidth_mhz,
        )
    w_i[covered] = per_ue_bw[cj]
    capacity = float((se * w_i * served_w).sum())
    area = inst.area_km2 or inst.graph.bbox_area_km2
    out.update(
        served_ue=served,
        served_ratio=served / total if total > 0 else 0.0,
        ue_per_drone=served / k,
        avg_spectral_efficiency=ase,
        capacity_mbps=capacity,
        capacity_mbps_per_km2=capacity / area if area > 0 else None,
        area_km2=area,
    )
    return out


def _evaluate_slot(inst: DroneInstance, sites: Any, weights: np.ndarray, label: str):
    """Objective, violations and metrics of one placement in one slot."""
    violations: list[str] = []
    if not isinstance(sites, (list, tuple)):
        return None, [f"{label}: 'sites' must be a list of node ids"], {}
    idx = []
    for s in sites:
        i = inst.graph.index_of(s)
        if i is None:
            violations.append(f"{label}: unknown node id {s!r}")
        else:
            idx.append(i)
    idx_arr = np.asarray(idx, dtype=np.int64)
    if len(set(idx)) != len(idx):
        violations.append(f"{label}: a site is chosen twice")
    k = inst.k_drones
    if inst.problem == "sdd" and len(idx) != 1:
        violations.append(f"{label}: SDD places exactly one drone, got {len(idx)}")
    elif k is not None and inst.problem != "sdd":
        if len(idx) > k or (inst.exactly_k and len(idx) != k):
            violations.append(f"{label}: {len(idx)} drones placed, k = {k}")
    limit = max(inst.radius_m, inst.beta_m)
    radius = inst.radius_m * (1 + DIST_TOL) + DIST_TOL
    covered = np.zeros(inst.graph.n, dtype=bool)
    per_site = np.zeros(len(idx))
    close_pairs: list[tuple[int, int, float]] = []
    # distances from a few drones at a time: memory O(16 n), never a dense k x n array
    for start in range(0, len(idx), _EVAL_CHUNK):
        dist = _distances_from(inst, idx_arr[start : start + _EVAL_CHUNK], limit)
        rr, cc = np.nonzero(dist <= radius)  # sparse: the points each drone of the chunk covers
        covered[cc] = True
        per_site[start : start + dist.shape[0]] = np.bincount(
            rr, weights=weights[cc], minlength=dist.shape[0]
        )
        if inst.beta_active and len(idx) > 1 and len(close_pairs) < 3:
            sub = dist[:, idx_arr]
            for a, b in np.argwhere(sub <= inst.beta_m * (1 + DIST_TOL) + DIST_TOL):
                if start + a < b:
                    close_pairs.append((start + int(a), int(b), float(sub[a, b])))
    for a, b, d in close_pairs[:3]:
        violations.append(
            f"{label}: drones at {inst.graph.node_ids[idx[a]]!r} and "
            f"{inst.graph.node_ids[idx[b]]!r} are {d:.2f} m apart (beta = {inst.beta_m})"
        )
    if inst.problem == "ekdd" and len(idx):
        from scipy.sparse.csgraph import dijkstra

        dr = dijkstra(
            inst.graph.adjacency, directed=False, indices=inst.recharge_index, min_only=True
        )
        far = [i for i in idx if not (dr[i] <= inst.g_r_m * (1 + DIST_TOL) + DIST_TOL)]
        for i in far[:3]:
            violations.append(
                f"{label}: site {inst.graph.node_ids[i]!r} is {dr[i]:.1f} m from the nearest "
                f"recharging node (g_R = {inst.g_r_m:.1f} m)"
            )
    served = float(weights[covered].sum())
    total = float(weights.sum())
    if inst.problem == "mindd":
        objective = float(len(idx))
        if served < inst.gamma * total * (1 - 1e-9) - 1e-9:
            violations.append(
                f"{label}: serves {served:.6g} of {total:.6g} UE weight, below gamma = {inst.gamma}"
            )
    elif inst.objective == "thesis-literal" and inst.problem in ("kdd", "ekdd"):
        objective = float(per_site.sum()) * inst.objective_scale
    else:
        objective = served * inst.objective_scale
    metrics = drone_metrics(inst, idx_arr, weights) if not violations or idx else {}
    return objective, violations, metrics


def evaluate_drones(inst: DroneInstance, solution: Mapping[str, Any]) -> Evaluation:
    """Independent judge of a drone placement.

    ``solution`` is ``{"sites": [node ids]}`` for one slot, or ``{"slots": [{"slot": t, "sites":
    [...]}, ...]}`` when the instance solves every slot (objective = sum over slots).
    """
    if not isinstance(solution, Mapping):
        return Evaluation(False, None, ("solution must be a mapping",))
    if inst.slot == "all" or "slots" in solution:
        entries = solution.get("slots")
        if not isinstance(entries, (list, tuple)):
            return Evaluation(False, None, ("solution needs 'slots': [{slot, sites}, ...]",))
        seen = [e.get("slot") for e in entries if isinstance(e, Mapping)]
        violations: list[str] = []
        if sorted(seen) != inst.slots:
            violations.append(
                f"slots solved {sorted(map(str, seen))} differ from the instance's {inst.slots}"
            )
        total = 0.0
        per_slot = []
        for e in entries:
            if not isinstance(e, Mapping) or e.get("slot") not in inst.slots:
                continue
            obj, viol, met = _evaluate_slot(
                inst, e.get("sites"), inst.weights(e["slot"]), f"slot {e['slot']}"
            )
            violations += viol
            total += obj or 0.0
            per_slot.append(
                {
                    "slot": e["slot"],
                    "objective": obj,
                    **{
                        k: met.get(k) for k in ("served_ratio", "avg_spectral_efficiency", "drones")
                    },
                }
            )
        ratios = [p["served_ratio"] for p in per_slot if p.get("served_ratio") is not None]
        metrics = {
            "per_slot": per_slot,
            "mean_served_ratio": float(np.mean(ratios)) if ratios else None,
        }
        return Evaluation(not violations, total, tuple(violations), metrics)
    obj, viol, met = _evaluate_slot(inst, solution.get("sites"), inst.weights(), "placement")
    if inst.recharge:
        met = {**met, "recharge_groups": inst.recharge["groups"], "g_r_m": inst.g_r_m}
    met = {**met, "coverage_radius_m": inst.radius_m}
    return Evaluation(not viol, obj, tuple(viol), met)


# -------------------------------------------------------------------- YAML
_DRONE_KEYS_ALL = ("street_graph", "coverage_radius", "radio", "beta", "slot", "area_km2")


def _read_graph(f: Fields, base_dir: Path) -> StreetGraph:
    g = f.sub("street_graph")
    where = g.path
    if g.has("npz") or g.has("arrays"):
        return _read_graph_arrays(g, base_dir)
    if g.has("file"):
        fname = g.req("file", str)
        length_attr = g.opt("length_attribute", str, "length")
        ue_attr = g.opt("ue_attribute", str, None)
        x_attr = g.opt("x_attribute", str, "x")
        y_attr = g.opt("y_attribute", str, "y")
        lonlat = g.opt("lonlat", bool, None)
        path = Path(fname)
        if not path.is_absolute():
            path = base_dir / path
        ids, xy, edges, ue_col = read_graphml(
            path,
            length_attribute=length_attr,
            ue_attribute=ue_attr,
            x_attribute=x_attr,
            y_attribute=y_attr,
            lonlat=lonlat,
            where=where,
        )
        ue = _read_ue_overrides(g, ids, ue_col)
        source = {
            "file": fname,
            "length_attribute": length_attr,
            "x_attribute": x_attr,
            "y_attribute": y_attr,
        }
        if ue_attr:
            source["ue_attribute"] = ue_attr
        if lonlat is not None:
            source["lonlat"] = lonlat
        g.done()
        return StreetGraph.build(ids, xy, edges, ue, source, where=where)
    nodes = g.items("nodes")
    ids, xy, ue_rows = [], [], []
    n_slots = None
    seen: dict[str, int] = {}
    for k, nf in enumerate(nodes):
        nid = nf.req("id")
        if not isinstance(nid, (int, str)) or isinstance(nid, bool):
            raise nf.error("id", f"node id must be an integer or a string, got {nid!r}")
        if str(nid) in seen:  # edges name nodes by id: a second node of that id is ambiguous
            raise nf.error("id", f"duplicate node id {nid!r} (node {seen[str(nid)]} has it too)")
        seen[str(nid)] = k
        ids.append(nid)
        xy.append((nf.req("x", float), nf.req("y", float)))
        raw = nf.raw("ue", 0.0)
        vals = raw if isinstance(raw, (list, tuple)) else [raw]
        row = []
        for _t, v in enumerate(vals):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise nf.error("ue", f"UE weight must be a number, got {v!r}")
            if v < 0:
                raise nf.error("ue", f"UE weight must be >= 0, got {v!r}")
            row.append(float(v))
        if n_slots is None:
            n_slots = len(row)
        elif len(row) != n_slots and len(row) != 1:
            raise nf.error("ue", f"{len(row)} time slots here, {n_slots} at the first node")
        ue_rows.append(row)
        nf.done()
    n_slots = n_slots or 1
    ue = np.array([r * n_slots if len(r) == 1 else r for r in ue_rows], dtype=float).reshape(
        len(ids), n_slots
    )
    index = {str(i): j for j, i in enumerate(ids)}
    edges = []
    for ef in g.items("edges", []):
        u, v = ef.req("u"), ef.req("v")
        for key, val in (("u", u), ("v", v)):
            if str(val) not in index:
                raise ef.error(key, f"edge names unknown node {val!r}")
        length = ef.req("length", float)
        if length <= 0:
            raise ef.error("length", f"edge length must be > 0, got {length}")
        edges.append((index[str(u)], index[str(v)], length))
        ef.done()
    g.done()
    return StreetGraph.build(ids, xy, edges, ue, None, where=where)


def _read_graph_arrays(g: Fields, base_dir: Path) -> StreetGraph:
    """``street_graph: {npz: FILE}`` (a binary companion file, :mod:`mobopt.instances.binary`), or
    ``{arrays: {...}}`` (the same arrays in memory, as a generator returns them)."""
    from mobopt.instances.binary import check_graph_arrays, read_npz

    where = g.path
    if g.has("npz") and g.has("arrays"):
        raise g.error("arrays", "give either npz (a file) or arrays, not both")
    if g.has("npz"):
        fname = g.req("npz", str)
        path = Path(fname)
        if not path.is_absolute():
            path = base_dir / path
        arrays = read_npz(path, where=where, file=g.file)
        source = {"npz": fname}
    else:
        raw = g.raw("arrays")
        arrays = check_graph_arrays(raw, where=f"{where}.arrays", file=g.file)
        source = None
    g.done()
    return StreetGraph.from_arrays(
        arrays["node_ids"].tolist(),
        arrays["xy"],
        arrays["edges"],
        arrays["lengths"],
        arrays["ue"],
        source,
    )


def _read_ue_overrides(g: Fields, ids, ue_col):
    """UE weights for a graphml graph: the ue_attribute column, then a ``ue:`` mapping {id: w or [w...]}."""
    n = len(ids)
    ue_map = g.opt("ue", dict, None)
    default = g.opt("ue_default", float, 0.0, min=0.0)
    if ue_map is None:
        base = ue_col if ue_col is not None else np.full(n, default)
        return np.asarray(base, dtype=float)[:, None]
    index = {str(i): j for j, i in enumerate(ids)}
    lengths = {len(v) if isinstance(v, (list, tuple)) else 1 for v in ue_map.values()}
    t = max(lengths) if lengths else 1
    ue = np.tile((ue_col if ue_col is not None else np.full(n, default))[:, None], (1, t)).astype(
        float
    )
    for key, val in ue_map.items():
        j = index.get(str(key))
        if j is None:
            raise g.error("ue", f"UE weight given for unknown node {key!r}")
        vals = val if isinstance(val, (list, tuple)) else [val] * t
        if len(vals) != t:
            raise g.error("ue", f"node {key!r} has {len(vals)} slots, others {t}")
        for s, v in enumerate(vals):
            if (
                isinstance(v, bool)
                or not isinstance(v, (int, float))
                or not math.isfinite(v)
                or v < 0
            ):
                raise g.error("ue", f"UE weight of node {key!r} must be a number >= 0, got {v!r}")
            ue[j, s] = float(v)
    return ue


def read_drones(f: Fields, *, name: str, base_dir: Path, problem: str) -> DroneInstance:
    graph = _read_graph(f, base_dir)
    rf = f.sub("radio", {})
    overrides = {}
    for key in RadioModel.keys():
        if rf.has(key):
            if key == "environment":
                overrides[key] = rf.req(key, str, choices=("nlos", "los"))
            else:
                lo, hi, lo_open = RadioModel.RANGES.get(key, (None, None, False))
                overrides[key] = rf.req(key, float, min=lo, max=hi, min_exclusive=lo_open)
    rf.done()
    radio = RadioModel(**overrides)
    if radio.max_ue_bandwidth_mhz > radio.bandwidth_mhz:
        raise rf.error(
            "max_ue_bandwidth_mhz",
            f"must be <= bandwidth_mhz = {radio.bandwidth_mhz:g}, "
            f"got {radio.max_ue_bandwidth_mhz:g}",
        )
    try:
        _ = radio.d_max_m  # the reach must stay finite even when coverage_radius is given
    except ValueError as exc:
        raise rf.error(None, str(exc)) from None
    kw: dict[str, Any] = {}
    kw["coverage_radius_given_m"] = f.opt(
        "coverage_radius", float, None, min=0.0, min_exclusive=True
    )
    kw["beta_m"] = f.opt("beta", float, 0.0, min=0.0)
    kw["area_km2"] = f.opt("area_km2", float, None, min=0.0, min_exclusive=True)
    slot = f.raw("slot", None)
    if slot is None:
        slot = 0 if graph.n_slots == 1 else "all"
    elif slot != "all":
        slot = f.req("slot", int, min=0, max=graph.n_slots - 1)
    kw["slot"] = slot
    if problem in ("kdd", "ekdd"):
        kw["k"] = f.req("k", int, min=1)
        kw["objective"] = f.opt("objective", str, "coverage", choices=OBJECTIVES)
        kw["exactly_k"] = f.opt("exactly_k", bool, False)
    elif problem == "sdd":
        k = f.opt("k", int, 1)
        if k != 1:
            raise f.error("k", f"SDD places one drone; got k = {k}")
    if problem == "mindd":
        kw["gamma"] = f.req("gamma", float, min=0.0, min_exclusive=True, max=1.0)
    if problem == "ekdd":
        rn = f.req("recharge_nodes", list)
        kw["recharge_nodes"] = tuple(rn)
        for i, r in enumerate(rn):
            if graph.index_of(r) is None:
                raise f.error(f"recharge_nodes[{i}]", f"unknown node id {r!r}")
        kw["speed_mps"] = f.opt("speed", float, 4.0, min=0.0, min_exclusive=True)
        kw["lambda_s"] = f.opt("lambda_s", float, 0.45, min=0.0, max=1.0)
        kw["lambda_f"] = f.opt("lambda_f", float, 0.05, min=0.0, max=1.0)
        kw["pole_height_m"] = f.opt("pole_height", float, 10.0, min=0.0)
        kw["slot_seconds"] = f.opt("slot_seconds", float, 3600.0, min=0.0, min_exclusive=True)
        kw["energy_use"] = f.opt("energy_use", float, 1.0, min=0.0, min_exclusive=True)
        kw["recharge_rate"] = f.opt("recharge_rate", float, 1.0, min=0.0, min_exclusive=True)
        if kw["lambda_s"] + kw["lambda_f"] > 1.0 + 1e-12:
            raise f.error("lambda_f", "lambda_s + lambda_f must not exceed 1")
    inst = DroneInstance(
        problem=problem, name=name, graph=graph, radio=radio, radio_overrides=overrides, **kw
    )
    try:
        _ = inst.radius_m
    except InstanceError as exc:
        raise InstanceError(
            exc.message, "radio" if kw["coverage_radius_given_m"] is None else "coverage_radius"
        ) from None
    return inst


def write_drones(inst: DroneInstance) -> dict:
    g = inst.graph
    doc: dict[str, Any] = {}
    if g.source and "npz" in g.source:
        doc["street_graph"] = dict(g.source)  # the arrays stay in their file (as a graphml's do)
    elif g.source and "file" in g.source:
        sg = dict(g.source)
        ue = g.ue
        if ue.shape[1] == 1:
            sg["ue"] = {
                str(nid): float(ue[i, 0]) for i, nid in enumerate(g.node_ids) if ue[i, 0] != 0
            }
        else:
            sg["ue"] = {
                str(nid): [float(x) for x in ue[i]]
                for i, nid in enumerate(g.node_ids)
                if np.any(ue[i])
            }
        doc["street_graph"] = sg
    else:
        nodes = []
        for i, nid in enumerate(g.node_ids):
            w = g.ue[i]
            nodes.append(
                {
                    "id": nid,
                    "x": float(g.xy[i, 0]),
                    "y": float(g.xy[i, 1]),
                    "ue": float(w[0]) if len(w) == 1 else [float(x) for x in w],
                }
            )
        edges = [
            {"u": g.node_ids[int(a)], "v": g.node_ids[int(b)], "length": float(ln)}
            for (a, b), ln in zip(g.edges, g.lengths)
        ]
        doc["street_graph"] = {"nodes": nodes, "edges": edges}
    if inst.coverage_radius_given_m is not None:
        doc["coverage_radius"] = inst.coverage_radius_given_m
    if inst.radio_overrides:
        doc["radio"] = dict(inst.radio_overrides)
    if inst.problem in ("kdd", "ekdd"):
        doc["k"] = inst.k
        if inst.objective != "coverage":
            doc["objective"] = inst.objective
        if inst.exactly_k:
            doc["exactly_k"] = True
    if inst.problem != "sdd" or inst.beta_m:
        doc["beta"] = inst.beta_m
    if inst.problem == "mindd":
        doc["gamma"] = inst.gamma
    if inst.problem == "ekdd":
        doc.update(
            recharge_nodes=list(inst.recharge_nodes),
            speed=inst.speed_mps,
            lambda_s=inst.lambda_s,
            lambda_f=inst.lambda_f,
            pole_height=inst.pole_height_m,
            slot_seconds=inst.slot_seconds,
            energy_use=inst.energy_use,
            recharge_rate=inst.recharge_rate,
        )
    doc["slot"] = inst.slot
    if inst.area_km2 is not None:
        doc["area_km2"] = inst.area_km2
    return doc


def split_binary(
    doc: Mapping[str, Any], npz_name: str, mode: str = "auto"
) -> tuple[dict, dict | None]:
    """How :func:`mobopt.problems.dump_instance` writes a drone document: ``(YAML document,
    graph arrays for the companion file npz_name or None)``.

    ``mode`` ``auto`` moves an inline (or in-memory ``arrays``) street graph of at least
    :data:`~mobopt.instances.binary.BINARY_THRESHOLD` points into ``npz_name`` and refers to it
    (``street_graph: {npz: npz_name}``); ``npz`` does so at any size; ``yaml`` writes every node
    and edge inline. A graph given by a file (graphml, npz) keeps its reference.
    """
    from mobopt.instances.binary import (
        BINARY_THRESHOLD,
        check_graph_arrays,
        graph_arrays_from_nodes,
        nodes_from_graph_arrays,
    )

    sg = doc.get("street_graph")
    if not isinstance(sg, Mapping) or not ("arrays" in sg or "nodes" in sg):
        return dict(doc), None
    if "arrays" in sg:
        arrays = check_graph_arrays(sg["arrays"], where="street_graph.arrays")
    elif mode == "yaml" or (mode == "auto" and len(sg.get("nodes") or ()) < BINARY_THRESHOLD):
        return dict(doc), None
    else:
        arrays = graph_arrays_from_nodes(sg)
        if arrays is None:
            if mode == "npz":
                raise InstanceError(
                    "this street graph cannot be stored in an npz file (node ids of mixed kinds, "
                    "or extra node keys); write it as YAML",
                    "street_graph",
                )
            return dict(doc), None
    out = dict(doc)
    if mode == "yaml" or (mode == "auto" and len(arrays["node_ids"]) < BINARY_THRESHOLD):
        out["street_graph"] = nodes_from_graph_arrays(arrays)
        return out, None
    out["street_graph"] = {"npz": npz_name}
    return out, arrays


def summarize_drones(inst: DroneInstance) -> str:
    g = inst.graph
    from mobopt.instances.streets import bfs_connected

    lines = [
        f"street graph: {g.n} street points, {len(g.edges)} edges, {g.lengths.sum() / 1000:.2f} km of street, "
        f"{bfs_connected(g.adjacency)} component(s), {g.n_slots} time slot(s)",
        (
            f"UE weight (slot {inst.slot}): total {float(inst.weights().sum()):.6g}, "
            f"{int((inst.weights() > 0).sum())} points with UEs"
        )
        if inst.slot != "all"
        else (
            "UE weight per slot (solving every slot): "
            + ", ".join(f"{float(inst.weights(t).sum()):.4g}" for t in inst.slots)
        ),
        f"coverage radius g_max: {inst.radius_m:.2f} m"
        + (
            ""
            if inst.coverage_radius_given_m is not None
            else f" (radio model, {inst.radio.environment.upper()}: d_max = {inst.radio.d_max_m:.2f} m, h = {inst.radio.altitude_m} m)"
        ),
    ]
    if inst.problem in ("kdd", "ekdd"):
        lines.append(
            f"k = {inst.k} drones ({'exactly' if inst.exactly_k else 'at most'}), objective: {inst.objective}"
        )
    if inst.problem != "sdd":
        lines.append(f"beta = {inst.beta_m} m (two drones must be farther apart)")
    if inst.problem == "mindd":
        lines.append(f"gamma = {inst.gamma}")
    if inst.problem == "ekdd":
        rg = inst.recharge
        lines.append(
            f"recharging nodes: {list(inst.recharge_nodes)}; g_R = {inst.g_r_m:.1f} m "
            f"(s = {inst.speed_mps} m/s); {int(inst.eligible.sum())} eligible sites; objective scaled by "
            f"lambda_S = {inst.lambda_s}; rotation in {rg['groups']} groups (p/(p+q) = {rg['recharging_share']:.3g} "
            f"of the fleet recharging; thesis formula: {rg['groups_thesis']} groups)"
        )
    cov = inst.coverage
    lines.append(f"coverage: {cov.nnz} (site, point) pairs, {cov.nnz / g.n:.1f} points per site")
    if inst.conflicts is not None:
        lines.append(
            f"conflicts: {inst.conflicts.nnz // 2} pairs; cliques: "
            f"{0 if inst.cliques is None else inst.cliques.shape[0]}"
        )
    return "\n".join(lines)


def drone_instance(doc: Mapping[str, Any], *, base_dir: Path | None = None) -> DroneInstance:
    """A validated drone instance from an instance document (``problem`` one of the four ids)."""
    f = Fields(doc)
    problem = f.req("problem", str, choices=("sdd", "kdd", "ekdd", "mindd"))
    for key in ("name", "seed", "schema_version", "best_known", "description"):
        f.raw(key, None)
    inst = read_drones(
        f, name=str(doc.get("name") or "unnamed"), base_dir=base_dir or Path.cwd(), problem=problem
    )
    f.done()
    return inst
