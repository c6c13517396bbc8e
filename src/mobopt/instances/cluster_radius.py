r"""Optimal cluster radius for compressive data collection with a path-fixed mobile sink (thesis ch. 6).

``N`` sensors lie uniformly on an ``L x W`` field; a mobile sink (MS) drives along the edge of
length ``L`` once per tour of ``T`` time units. The network is cut into clusters of radius ``R``
(``C = LW / (pi R^2)`` of them); cluster members (CMs) send their ``T`` raw readings to the cluster
head (CH) over single hops of range ``R0`` at power ``P``; each CH sends one packet of ``M x T``
compressive-sensing measurements towards the MS. The decision is the radius ``R``; the
objective is the energy one tour costs the whole network (minimise).

This module holds the data (:class:`ClusterRadiusInstance`), the YAML reader and writer, a
generator, and the independent evaluator :func:`evaluate_cluster_radius`, which recomputes the
energy from the physical ring sums (not from the polynomial coefficients the models use), so the
two are checked against each other.

Instance YAML (``docs/contract.md``)::

    problem: cluster-radius
    field: {length: 20, width: 10}
    nodes: 400
    tour_time: 20
    measurements: 40
    hop_range: 1
    hop_power: 1
    model: continuous          # or exact-hop; continuous-thesis = the printed (wrong) a4

Lengths, times and powers are in any consistent units (the thesis uses abstract units).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from mobopt.core.errors import InstanceError
from mobopt.core.results import Evaluation
from mobopt.instances.schema import Fields

__all__ = [
    "PROBLEM_ID",
    "MODELS",
    "ClusterRadiusInstance",
    "ring_hop_sum",
    "hop_count",
    "band_of",
    "intra_energy",
    "inter_energy",
    "evaluate_cluster_radius",
    "RADIUS_RTOL",
]

PROBLEM_ID = "cluster-radius"
#: Energy models: ``h = R/R0`` (the thesis's approximation), ``h = ceil(R/R0)`` (the ring model
#: itself), and the continuous model with the thesis's printed constant ``a4`` (literal variant).
MODELS = ("continuous", "exact-hop", "continuous-thesis")
#: Relative tolerance on radii: a radius within it of ``h R0`` counts as the end of band ``h``, and
#: a radius within it of the domain ends counts as inside the domain.
RADIUS_RTOL = 1e-9


@dataclass(frozen=True)
class ClusterRadiusInstance:
    """One cluster-radius instance (all fields validated in ``__post_init__``).

    Attributes
    ----------
    length, width : float
        Field sides ``L`` and ``W``; the MS path runs along the side of length ``L``.
    nodes : int
        Number of sensors ``N``.
    tour_time : float
        ``T``: time units per MS tour = readings per node per tour.
    measurements : int
        ``M``: compressive-sensing measurements per time unit.
    hop_range : float
        ``R0``: single-hop range.
    hop_power : float
        ``P``: energy per single-hop transmission of one reading.
    model : {"continuous", "exact-hop", "continuous-thesis"}
        Which energy model the instance is judged by.
    """

    length: float
    width: float
    nodes: int
    tour_time: float = 20.0
    measurements: int = 40
    hop_range: float = 1.0
    hop_power: float = 1.0
    model: str = "continuous"
    name: str = "unnamed"
    seed: int | None = None
    problem: str = field(default=PROBLEM_ID, init=False)

    def __post_init__(self):
        for key, val in (
            ("field.length", self.length),
            ("field.width", self.width),
            ("tour_time", self.tour_time),
            ("hop_range", self.hop_range),
            ("hop_power", self.hop_power),
        ):
            if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
                raise InstanceError(f"must be a positive finite number, got {val!r}", key)
        if not isinstance(self.nodes, int) or self.nodes < 1:
            raise InstanceError(f"must be an integer >= 1, got {self.nodes!r}", "nodes")
        if not isinstance(self.measurements, int) or self.measurements < 1:
            raise InstanceError(
                f"must be an integer >= 1, got {self.measurements!r}", "measurements"
            )
        if self.model not in MODELS:
            raise InstanceError(f"must be one of {', '.join(MODELS)}; got {self.model!r}", "model")
        self._check_physics()

    def _check_physics(self) -> None:
        """Limits that follow from the model: a finite field, a hop count the ring model can
        enumerate, and a non-negative energy at the smallest radius (one node per cluster)."""
        area = self.length * self.width
        if not (math.isfinite(area) and area > 0 and math.isfinite(self.nodes / area)):
            raise InstanceError(
                f"the field area L x W = {self.length:g} x {self.width:g} is not a finite "
                "positive number (or makes the node density overflow)",
                "field",
            )
        bands = math.sqrt(area / math.pi) / self.hop_range
        if not bands <= MAX_HOP_BANDS:
            raise InstanceError(
                f"one cluster covering the field has R_max / R0 = {bands:.3g} hops; at most {MAX_HOP_BANDS:,} "
                f"(the ring model enumerates every hop band): raise hop_range to at least "
                f"{math.sqrt(area / math.pi) / MAX_HOP_BANDS:.3g} or shrink the field",
                "hop_range",
            )
        energy = _energy_at(self, self.r_min)
        if not (math.isfinite(energy) and energy >= 0):
            most = _max_nodes(self)
            raise InstanceError(
                f"the {self.model} energy model gives {energy:.6g} (negative or not finite) at R_min = "
                f"{self.r_min:.3g} (one node per cluster): the ring approximation breaks down when nodes are "
                f"much denser than one per hop disc; with this field, hop range, T and M it holds up to "
                f"N = {most:,} nodes",
                "nodes",
            )

    # -- derived data -------------------------------------------------------------------------
    @cached_property
    def area(self) -> float:
        return self.length * self.width

    @cached_property
    def density(self) -> float:
        r"""Node density :math:`\rho = N / (LW)`."""
        return self.nodes / self.area

    @cached_property
    def r_max(self) -> float:
        r"""Largest radius, one cluster: :math:`R_{max} = \sqrt{LW/\pi}`."""
        return math.sqrt(self.area / math.pi)

    @cached_property
    def r_min(self) -> float:
        r"""Smallest radius, one node per cluster (``C = N``): :math:`R_{min} = \sqrt{LW/(\pi N)}`.

        Below it the model would have more clusters than nodes and a negative member count
        :math:`\pi R^2 \rho - 1`; and the continuous energy tends to minus infinity as
        ``R -> 0`` (its ``a3 / R^2`` term is negative), so a lower end is needed for the
        minimum to exist at all.
        """
        return math.sqrt(self.area / (math.pi * self.nodes))

    def clusters(self, radius: float) -> float:
        r"""Cluster count :math:`C = LW / (\pi R^2)` (a real number, as in the thesis)."""
        return self.area / (math.pi * radius * radius)


# --- the ring model, written from the physics (independent of the a1..a4 coefficients) -----------
def ring_hop_sum(h: float) -> float:
    r""":math:`S(h) = \sum_{k=1}^{h} k\,(k^2-(k-1)^2) = h(h+1)(4h-1)/6`.

    ``pi R0^2 rho S(h)`` is the number of hops all nodes of ``h`` full rings need to reach the
    centre (ring ``k`` holds ``pi R0^2 rho (k^2 - (k-1)^2)`` nodes at ``k`` hops). For a real
    ``h`` this is the polynomial the continuous model substitutes ``h = R / R0`` into.
    """
    return h * (h + 1.0) * (4.0 * h - 1.0) / 6.0


def hop_count(radius: float, hop_range: float) -> int:
    r"""Ring count :math:`h = \lceil R/R_0 \rceil`, with ``R`` within :data:`RADIUS_RTOL` of
    ``h R0`` counted as ``h`` (so ``3 * 0.1`` is 3 hops of ``0.1``, not 4); at least 1."""
    x = radius / hop_range
    return max(1, math.ceil(x - RADIUS_RTOL * max(1.0, x)))


def band_of(radius: float, hops: int, hop_range: float) -> bool:
    """Whether ``radius`` lies in hop band ``hops``: ``(h-1) R0 < R <= h R0`` (with tolerance)."""
    tol = RADIUS_RTOL * max(radius, hop_range)
    return hops >= 1 and (hops - 1) * hop_range < radius - tol and radius <= hops * hop_range + tol


def intra_energy(inst: ClusterRadiusInstance, radius: float, hops: float) -> float:
    r"""Energy of all members sending ``T`` readings to their heads over ``hops`` rings.

    :math:`E_{intra} = TP\,(\pi R_0^2 \rho\, S(h) - 1)\, LW/(\pi R^2)`; ``hops`` may be real
    (the continuous model passes ``R / R0``).
    """
    tp = inst.tour_time * inst.hop_power
    per_cluster = tp * (math.pi * inst.hop_range**2 * inst.density * ring_hop_sum(hops) - 1.0)
    return per_cluster * inst.clusters(radius)


def inter_energy(
    inst: ClusterRadiusInstance, radius: float, *, thesis_constant: bool = False
) -> float:
    r"""Energy of the heads' ``M x T`` packets travelling to the MS.

    ``C (1 - 2R/W)`` heads send ``2R/R0`` hops to the next head, the ``C 2R/W`` heads in the strip
    of width ``2R`` along the path send ``R/R0`` hops to the MS:

    .. math:: E_{inter} = MTP\Big(\big(C-\tfrac{2RL}{LW}C\big)\tfrac{2R}{R_0}
              + \tfrac{2RL}{LW}C\,\tfrac{R}{R_0}\Big)
              = MTP\Big(\frac{2LW}{\pi R_0 R} - \frac{2L}{\pi R_0}\Big).

    With ``thesis_constant`` the second term lacks its factor ``MTP`` as printed in the thesis.
    """
    mtp = inst.measurements * inst.tour_time * inst.hop_power
    c = inst.clusters(radius)
    strip = 2.0 * radius * inst.length / inst.area * c  # heads next to the path
    r0 = inst.hop_range
    value = mtp * ((c - strip) * 2.0 * radius / r0 + strip * radius / r0)
    if thesis_constant:  # printed: 2LWMTP/(pi R0 R) - 2L/(pi R0)
        value += (mtp - 1.0) * 2.0 * inst.length / (math.pi * r0)
    return value


#: Most hop bands R_max / R0 an instance may span (the exact-hop enumeration visits each, ~30 us
#: apiece: 100,000 bands is about 3 s).
MAX_HOP_BANDS = 100_000


def _energy_at(inst: ClusterRadiusInstance, radius: float) -> float:
    """The instance model's energy at ``radius`` (NaN when it cannot be computed)."""
    try:
        if inst.model == "exact-hop":
            hops = hop_count(radius, inst.hop_range)
        else:
            hops = radius / inst.hop_range
        return intra_energy(inst, radius, hops) + inter_energy(
            inst, radius, thesis_constant=inst.model == "continuous-thesis"
        )
    except (OverflowError, ZeroDivisionError, ValueError):
        return math.nan


def _max_nodes(inst: ClusterRadiusInstance) -> int:
    """Largest N (<= inst.nodes) whose energy at its own R_min is >= 0 (bisection, closed forms)."""
    import dataclasses

    def ok(n: int) -> bool:
        other = object.__new__(ClusterRadiusInstance)  # unvalidated copy (validation calls this)
        for f in dataclasses.fields(inst):
            object.__setattr__(other, f.name, getattr(inst, f.name))
        object.__setattr__(other, "nodes", int(n))
        e = _energy_at(other, other.r_min)
        return math.isfinite(e) and e >= 0

    lo, hi = 1, int(inst.nodes)
    while hi - lo > max(1, lo // 1000):
        mid = (lo + hi) // 2
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return lo


def _num(solution: Mapping[str, Any], key: str):
    v = solution.get(key)
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise TypeError(key)
    return float(v)


def evaluate_cluster_radius(inst: ClusterRadiusInstance, solution: Mapping[str, Any]) -> Evaluation:
    """Independent judge of a solution ``{"radius": R, "clusters": C, "hops": h}``.

    Feasible when ``R_min <= R <= R_max`` and the optional ``clusters`` / ``hops`` agree with ``R``
    (``C = LW/(pi R^2)`` within 1e-6 relative; for the exact-hop model ``hops`` must be the band
    of ``R``, for the continuous models ``ceil(R/R0)``). The objective is the network energy of
    one tour under the instance's model, recomputed from the ring sums.
    """
    violations: list[str] = []
    try:
        radius = _num(solution, "radius")
        clusters = _num(solution, "clusters")
        hops = _num(solution, "hops")
    except TypeError as exc:
        return Evaluation(False, None, (f"solution field {exc} is not a finite number",))
    if radius is None:
        return Evaluation(False, None, ("solution has no 'radius'",))
    if radius <= 0:
        return Evaluation(False, None, (f"radius {radius} is not positive",))
    tol = RADIUS_RTOL * inst.r_max
    if radius < inst.r_min - tol:
        violations.append(
            f"radius {radius:.6g} < R_min = {inst.r_min:.6g} (more clusters than nodes)"
        )
    if radius > inst.r_max + tol:
        violations.append(
            f"radius {radius:.6g} > R_max = {inst.r_max:.6g} (fewer than one cluster)"
        )
    c_true = inst.clusters(radius)
    if clusters is not None and not math.isclose(clusters, c_true, rel_tol=1e-6):
        violations.append(f"clusters {clusters:.6g} != LW/(pi R^2) = {c_true:.6g}")
    h_ceil = hop_count(radius, inst.hop_range)
    if hops is not None:
        if not float(hops).is_integer() or not band_of(radius, int(hops), inst.hop_range):
            violations.append(
                f"hops {hops:g} is not the ring count of R = {radius:.6g} (ceil(R/R0) = {h_ceil})"
            )
        else:
            h_ceil = int(hops)
    r0 = inst.hop_range
    if inst.model == "exact-hop":
        e_intra = intra_energy(inst, radius, h_ceil)
    else:
        e_intra = intra_energy(inst, radius, radius / r0)
    e_inter = inter_energy(inst, radius, thesis_constant=inst.model == "continuous-thesis")
    total = e_intra + e_inter
    members = inst.nodes - c_true
    tp = inst.tour_time * inst.hop_power
    metrics = {
        "energy_intra": e_intra,
        "energy_inter": e_inter,
        "energy_per_node": total / inst.nodes,
        "clusters": c_true,
        "hops": h_ceil,
        "nodes_per_cluster": inst.nodes / c_true,
        "avg_member_hops": e_intra / (tp * members) if members > 1e-12 else 0.0,
        "strip_fraction": 2.0 * radius / inst.width,
        "r_min": inst.r_min,
        "r_max": inst.r_max,
    }
    return Evaluation(not violations, total, tuple(violations), metrics)


# --- YAML ----------------------------------------------------------------------------------------
def read_cluster_radius(f: Fields, *, name: str, base_dir: Path) -> ClusterRadiusInstance:
    ff = f.sub("field")
    length = ff.req("length", float, min=0, min_exclusive=True)
    width = ff.req("width", float, min=0, min_exclusive=True)
    ff.done()
    nodes = f.req("nodes", int, min=1)
    tour_time = f.opt("tour_time", float, 20.0, min=0, min_exclusive=True)
    measurements = f.opt("measurements", int, 40, min=1)
    hop_range = f.opt("hop_range", float, 1.0, min=0, min_exclusive=True)
    hop_power = f.opt("hop_power", float, 1.0, min=0, min_exclusive=True)
    model = f.opt("model", str, "continuous", choices=MODELS)
    seed = f.data.get("seed")
    return ClusterRadiusInstance(
        length,
        width,
        nodes,
        tour_time,
        measurements,
        hop_range,
        hop_power,
        model,
        name=name,
        seed=seed if isinstance(seed, int) else None,
    )


def write_cluster_radius(inst: ClusterRadiusInstance) -> dict:
    doc: dict[str, Any] = {}
    if inst.seed is not None:
        doc["seed"] = inst.seed
    doc.update(
        {
            "field": {"length": inst.length, "width": inst.width},
            "nodes": inst.nodes,
            "tour_time": inst.tour_time,
            "measurements": inst.measurements,
            "hop_range": inst.hop_range,
            "hop_power": inst.hop_power,
            "model": inst.model,
        }
    )
    return doc


def summarize_cluster_radius(inst: ClusterRadiusInstance) -> str:
    return (
        f"field {inst.length:g} x {inst.width:g} (MS along the side of length {inst.length:g}), "
        f"N = {inst.nodes} nodes (density {inst.density:.4g}), T = {inst.tour_time:g}, "
        f"M = {inst.measurements}, R0 = {inst.hop_range:g}, P = {inst.hop_power:g}\n"
        f"model: {inst.model}; radius domain [R_min, R_max] = [{inst.r_min:.4g}, {inst.r_max:.4g}] "
        f"(N clusters .. one cluster)"
    )


def generate_cluster_radius(
    seed: int = 0,
    *,
    nodes: int = 400,
    length: float = 20.0,
    width: float = 10.0,
    tour_time: float = 20.0,
    measurements: int = 40,
    hop_range: float = 1.0,
    hop_power: float = 1.0,
    model: str = "continuous",
    name: str | None = None,
) -> dict:
    """A cluster-radius instance document; the seed is recorded for ``simulate`` (the analytic
    model itself is deterministic)."""
    return {
        "problem": PROBLEM_ID,
        "name": name or f"cluster-radius-n{nodes}-{model}",
        "seed": seed,
        "field": {"length": length, "width": width},
        "nodes": nodes,
        "tour_time": tour_time,
        "measurements": measurements,
        "hop_range": hop_range,
        "hop_power": hop_power,
        "model": model,
    }
